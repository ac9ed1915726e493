//! What the renderer draws *with*: the resource and material tables a [`grotto_runtime::Frame`]
//! points into. An [`Intro`] is one such content; the editor's 3D view, which shows one mesh with
//! one material, builds its own [`Tables`].
//!
//! The renderer compares the tables with what it uploaded on every draw (by `Arc` identity for
//! resources, by value for materials), so a caller simply hands over its current content: nothing
//! is uploaded again while it stays the same, and only what changed is uploaded after an edit or
//! a hot reload.

use grotto_runtime::Intro;
use grotto_runtime::scene::{Frame, MaterialDesc, ResourceId, Shared};

/// Resources and materials a frame refers to.
pub trait Content {
    /// Meshes, textures and cube maps, by [`ResourceId`].
    fn resources(&self) -> &[Shared];
    /// Materials, by `MaterialId`.
    fn materials(&self) -> &[MaterialDesc];
    /// The font atlas captions are drawn from, if there are captions.
    fn font(&self) -> Option<ResourceId>;
    /// The frame the capture `key` shows (S2 method 1): the thesis's reflection skybox is static,
    /// captured once, so it must not depend on which frame happened to be drawn first. Writes it
    /// into `frame` and returns `true`, or returns `false` if this content cannot say (the frame
    /// being drawn is captured then).
    fn capture_frame(&mut self, key: u32, frame: &mut Frame) -> bool {
        let _ = (key, frame);
        false
    }
}

impl Content for Intro {
    fn resources(&self) -> &[Shared] {
        Intro::resources(self)
    }

    fn materials(&self) -> &[MaterialDesc] {
        Intro::materials(self)
    }

    fn font(&self) -> Option<ResourceId> {
        Intro::font(self)
    }

    /// The capture of scene `key` shows that scene at its first moment.
    fn capture_frame(&mut self, key: u32, frame: &mut Frame) -> bool {
        let Some((start, _)) = self.scene_spans().nth(key as usize) else {
            return false;
        };
        self.frame_into(start, frame);
        frame.scene == Some(key)
    }
}

/// Tables built by hand (the editor's 3D view, tests).
#[derive(Clone, Debug, Default)]
pub struct Tables {
    pub resources: Vec<Shared>,
    pub materials: Vec<MaterialDesc>,
    pub font: Option<ResourceId>,
}

impl Content for Tables {
    fn resources(&self) -> &[Shared] {
        &self.resources
    }

    fn materials(&self) -> &[MaterialDesc] {
        &self.materials
    }

    fn font(&self) -> Option<ResourceId> {
        self.font
    }
}
