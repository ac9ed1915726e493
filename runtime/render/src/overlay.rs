//! What a tool draws over a frame: world-space lines and mesh wireframes, depth-tested against
//! the scene (the editor's wireframe, a camera path, axes), and screen quads over everything —
//! text in the runtime's bitmap font and solid rectangles (the player's loading bar and messages).
//! An overlay is plain data, cleared and refilled by its owner, so its memory is reused.

use grotto_runtime::scene::ResourceId;
use grotto_runtime::scene::font::{self, Align, GlyphQuad};
use grotto_runtime::scene::math::Mat4;

use crate::uniforms::LineVertex;

/// A mesh resource's edges, drawn as lines.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wireframe {
    pub mesh: ResourceId,
    /// Object → world, column-major.
    pub model: Mat4,
    /// Linear RGB.
    pub colour: [f32; 3],
}

/// Extra things to draw over a frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overlay {
    /// Segments: vertices in pairs, world space.
    pub lines: Vec<LineVertex>,
    pub wireframes: Vec<Wireframe>,
    /// Screen quads, drawn last: glyphs of the renderer's own font atlas, and rectangles.
    pub quads: Vec<ScreenQuad>,
}

/// A glyph of the built-in atlas, or a solid rectangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ScreenQuad {
    Glyph(GlyphQuad),
    /// From `min` to `max` in normalised screen coordinates (`[0, 1]²`, y down), linear RGBA.
    Rect {
        min: [f32; 2],
        max: [f32; 2],
        colour: [f32; 4],
    },
}

impl Overlay {
    pub fn clear(&mut self) {
        self.lines.clear();
        self.wireframes.clear();
        self.quads.clear();
    }

    pub fn is_empty(&self) -> bool {
        self.lines.is_empty() && self.wireframes.is_empty() && self.quads.is_empty()
    }

    /// A segment from `a` to `b`, linear RGBA.
    pub fn line(&mut self, a: [f32; 3], b: [f32; 3], colour: [f32; 4]) {
        self.lines.push(LineVertex {
            position: a,
            colour,
        });
        self.lines.push(LineVertex {
            position: b,
            colour,
        });
    }

    /// A rectangle from `min` to `max` in normalised screen coordinates (`[0, 1]²`, y down).
    pub fn rect(&mut self, min: [f32; 2], max: [f32; 2], colour: [f32; 4]) {
        self.quads.push(ScreenQuad::Rect { min, max, colour });
    }

    /// `text` in the bitmap font (characters it lacks show as spaces), a capital `size` screen
    /// heights tall, centred vertically on `anchor` (normalised, y down).
    pub fn text(
        &mut self,
        text: &str,
        anchor: [f32; 2],
        size: f32,
        align: Align,
        colour: [f32; 4],
    ) {
        let glyphs: Vec<u8> = text
            .chars()
            .map(|c| font::index_of(c).unwrap_or(0))
            .collect();
        let mut quads = Vec::new();
        font::layout(&glyphs, anchor, size, align, colour, &mut quads);
        self.quads.extend(quads.into_iter().map(ScreenQuad::Glyph));
    }
}
