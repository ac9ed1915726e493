//! The GPU side of the viewer on `grotto-render`: the renderer, the content and frame it draws
//! (shared with the paint callback), the offscreen target registered with egui, and the paint
//! callback that draws into it.
//!
//! egui's render pass is not ours: the scene needs a depth buffer and multisampling that the
//! pass egui-wgpu hands to a callback does not have (its formats are the host's choice). So the
//! frame is drawn in `prepare()`, on egui's encoder, into the viewer's own 4× multisampled
//! `Rgba8UnormSrgb` + depth target, and egui draws the resolved texture as an ordinary image
//! through an `Rgba8Unorm` view of it (egui samples textures as gamma-encoded values, which is
//! what the sRGB target holds). One submit per frame; nothing is drawn for a viewer that is not
//! painted.

use std::sync::{Arc, Mutex};

use egui_wgpu::wgpu;
use grotto_render::{Overlay, Renderer, Tables, Target};
use grotto_runtime::Frame;

/// The target's format, and the plain view egui reads it through.
const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
const EGUI_VIEW: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// What the viewer hands the callback: written by `View3d::ui`, drawn by `prepare()`.
pub(crate) struct Shared {
    pub renderer: Renderer,
    pub tables: Tables,
    pub frame: Frame,
    pub overlay: Overlay,
    pub target: Option<ViewTarget>,
}

/// The offscreen target and its egui texture id.
pub(crate) struct ViewTarget {
    pub target: Target,
    pub texture_id: egui::TextureId,
}

impl ViewTarget {
    /// The target's colour format.
    pub(crate) const FORMAT: wgpu::TextureFormat = FORMAT;

    /// A target of `size` pixels, registered with egui under `reuse` (when given) or a new id.
    pub(crate) fn new(
        render_state: &egui_wgpu::RenderState,
        size: [u32; 2],
        samples: u32,
        reuse: Option<egui::TextureId>,
    ) -> Self {
        let device = &render_state.device;
        let target = Target::new(device, size, FORMAT, samples, Some(EGUI_VIEW));
        let view = target.texture().create_view(&wgpu::TextureViewDescriptor {
            format: Some(EGUI_VIEW),
            ..Default::default()
        });
        let mut renderer = render_state.renderer.write();
        // One target pixel per screen pixel: nearest sampling keeps it sharp.
        let filter = wgpu::FilterMode::Nearest;
        let texture_id = match reuse {
            Some(id) => {
                renderer.update_egui_texture_from_wgpu_texture(device, &view, filter, id);
                id
            }
            None => renderer.register_native_texture(device, &view, filter),
        };
        ViewTarget { target, texture_id }
    }
}

/// One frame of the viewer, handed to egui-wgpu.
pub(crate) struct DrawCallback {
    pub shared: Arc<Mutex<Shared>>,
}

impl egui_wgpu::CallbackTrait for DrawCallback {
    fn prepare(
        &self,
        _device: &wgpu::Device,
        _queue: &wgpu::Queue,
        _screen_descriptor: &egui_wgpu::ScreenDescriptor,
        egui_encoder: &mut wgpu::CommandEncoder,
        _callback_resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Ok(mut guard) = self.shared.lock() else {
            return Vec::new();
        };
        let s = &mut *guard;
        if let Some(t) = &s.target {
            s.renderer.draw(
                egui_encoder,
                &t.target.views(),
                &mut s.tables,
                &s.frame,
                Some(&s.overlay),
            );
        }
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        _render_pass: &mut wgpu::RenderPass<'static>,
        _callback_resources: &egui_wgpu::CallbackResources,
    ) {
    }
}
