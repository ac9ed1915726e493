//! The 2D viewer: the viewed node's value at preview resolution, with zoom (scroll), pan (drag),
//! a 3×3 tiling toggle (every Grotto texture tiles), a channel selector, a histogram, 1D textures
//! as a strip and 3D textures and cube maps by slice. The picture is rebuilt only when the value,
//! channel or slice changes.

use std::sync::Arc;

use egui::{Color32, Rect, TextureHandle, TextureOptions, Ui, Vec2, pos2, vec2};
use grotto_runtime::{Kind, Value};

/// Which channels the viewer shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Channel {
    Rgb,
    R,
    G,
    B,
    A,
}

impl Channel {
    pub const ALL: [Channel; 5] = [Channel::Rgb, Channel::R, Channel::G, Channel::B, Channel::A];

    pub fn label(self) -> &'static str {
        match self {
            Channel::Rgb => "RGB",
            Channel::R => "R",
            Channel::G => "G",
            Channel::B => "B",
            Channel::A => "A",
        }
    }
}

/// Rows a 1D texture is drawn with.
const STRIP_ROWS: usize = 32;
const BINS: usize = 64;

/// The viewer's settings and its cached picture.
pub struct Viewer2d {
    pub zoom: f32,
    pub pan: Vec2,
    pub tile: bool,
    pub channel: Channel,
    pub histogram: bool,
    pub slice: u32,
    cached: Option<Cached>,
    /// Fit the picture to the view in the next frame (a value of another size arrived).
    fit: bool,
}

struct Cached {
    value: Arc<Value>,
    channel: Channel,
    slice: u32,
    texture: TextureHandle,
    /// Per R, G, B: counts per bin.
    histogram: [Vec<u32>; 3],
    /// Width, height, depth (slices) of the value.
    dims: (u32, u32, u32, u8),
}

impl std::fmt::Debug for Viewer2d {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Viewer2d")
            .field("zoom", &self.zoom)
            .field("tile", &self.tile)
            .field("channel", &self.channel)
            .finish()
    }
}

impl Default for Viewer2d {
    fn default() -> Self {
        Viewer2d {
            zoom: 1.0,
            pan: Vec2::ZERO,
            tile: false,
            channel: Channel::Rgb,
            histogram: true,
            slice: 0,
            cached: None,
            fit: true,
        }
    }
}

impl Viewer2d {
    /// The toolbar and the picture of `value` (`None`: nothing to show yet).
    pub fn ui(&mut self, ui: &mut Ui, value: Option<&Arc<Value>>, error: Option<&str>) {
        ui.horizontal(|ui| {
            egui::ComboBox::from_id_salt("channel")
                .selected_text(self.channel.label())
                .width(60.0)
                .show_ui(ui, |ui| {
                    for c in Channel::ALL {
                        ui.selectable_value(&mut self.channel, c, c.label());
                    }
                });
            ui.checkbox(&mut self.tile, "Tile 3×3");
            ui.checkbox(&mut self.histogram, "Histogram");
            if ui
                .button("1:1")
                .on_hover_text("One texel per point")
                .clicked()
            {
                self.zoom = 1.0;
                self.pan = Vec2::ZERO;
            }
            if ui
                .button("Fit")
                .on_hover_text("Fit the picture to the view")
                .clicked()
            {
                self.fit = true;
            }
        });
        let Some(value) = value else {
            match error {
                Some(e) => ui.colored_label(Color32::from_rgb(235, 110, 90), e),
                None => ui.weak("Nothing to show yet: select a node."),
            };
            return;
        };
        if value.field().is_none() {
            ui.weak(match value.kind() {
                Kind::Mesh => "A mesh: see the 3D tab.",
                Kind::Scene | Kind::Timeline => "A scene: play it in the Scene tab.",
                _ => "A scene part: it shows in the scene that uses it (Scene tab).",
            });
            return;
        }
        let depth = value.field().map_or(1, |f| {
            let s = f.shape();
            if s.dims == 3 { s.depth() } else { 1 }
        });
        if depth > 1 {
            let label = if value.kind() == Kind::Cube {
                "Face"
            } else {
                "Slice"
            };
            ui.add(egui::Slider::new(&mut self.slice, 0..=depth - 1).text(label));
        }
        self.slice = self.slice.min(depth.saturating_sub(1));
        self.refresh(ui.ctx(), value);
        let Some(c) = &self.cached else {
            return;
        };
        ui.weak(format!(
            "{}×{}{} · {} channel{}",
            c.dims.0,
            c.dims.1,
            if depth > 1 {
                format!("×{depth}")
            } else {
                String::new()
            },
            c.dims.3,
            if c.dims.3 == 1 { "" } else { "s" }
        ));
        if self.histogram {
            histogram_ui(ui, &c.histogram);
        }
        let (rect, response) = ui.allocate_exact_size(
            ui.available_size().max(vec2(64.0, 64.0)),
            egui::Sense::drag(),
        );
        if response.dragged() {
            self.pan += response.drag_delta();
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                let old = self.zoom;
                self.zoom = (self.zoom * (scroll / 200.0).exp()).clamp(0.05, 32.0);
                // Zoom about the pointer.
                if let Some(p) = response.hover_pos() {
                    let from_centre = p - rect.center() - self.pan;
                    self.pan -= from_centre * (self.zoom / old - 1.0);
                }
            }
        }
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 0.0, Color32::from_gray(20));
        if self.fit {
            self.fit = false;
            let t = c.texture.size_vec2();
            // Whole steps of magnification keep the pixels square and sharp.
            let z = (rect.width() / t.x).min(rect.height() / t.y);
            self.zoom = if z >= 1.0 { z.floor() } else { z };
            self.pan = Vec2::ZERO;
        }
        let size = c.texture.size_vec2() * self.zoom;
        let centre = rect.center() + self.pan;
        let copies: &[(f32, f32)] = if self.tile {
            &[
                (-1.0, -1.0),
                (0.0, -1.0),
                (1.0, -1.0),
                (-1.0, 0.0),
                (0.0, 0.0),
                (1.0, 0.0),
                (-1.0, 1.0),
                (0.0, 1.0),
                (1.0, 1.0),
            ]
        } else {
            &[(0.0, 0.0)]
        };
        for (dx, dy) in copies {
            let r = Rect::from_center_size(centre + vec2(dx * size.x, dy * size.y), size);
            painter.image(
                c.texture.id(),
                r,
                Rect::from_min_max(pos2(0.0, 0.0), pos2(1.0, 1.0)),
                Color32::WHITE,
            );
        }
    }

    /// Rebuilds the picture if the value, channel or slice changed.
    fn refresh(&mut self, ctx: &egui::Context, value: &Arc<Value>) {
        if let Some(c) = &self.cached
            && Arc::ptr_eq(&c.value, value)
            && c.channel == self.channel
            && c.slice == self.slice
        {
            return;
        }
        let Some(pic) = picture(value, self.channel, self.slice) else {
            self.cached = None;
            return;
        };
        let image = egui::ColorImage::from_rgba_unmultiplied([pic.width, pic.height], &pic.rgba);
        if self.cached.as_ref().is_none_or(|c| c.dims != pic.dims) {
            self.fit = true;
        }
        let texture = match self.cached.take() {
            Some(mut c) => {
                c.texture.set(image, TextureOptions::NEAREST);
                c.texture
            }
            None => ctx.load_texture("viewer2d", image, TextureOptions::NEAREST),
        };
        self.cached = Some(Cached {
            value: value.clone(),
            channel: self.channel,
            slice: self.slice,
            texture,
            histogram: pic.histogram,
            dims: pic.dims,
        });
    }
}

/// A picture of one slice, ready to upload.
#[derive(Debug)]
pub struct Picture {
    pub width: usize,
    pub height: usize,
    pub rgba: Vec<u8>,
    pub histogram: [Vec<u32>; 3],
    pub dims: (u32, u32, u32, u8),
}

/// The picture of slice `slice` of a field with the given channel selection (`None` for meshes).
pub fn picture(value: &Value, channel: Channel, slice: u32) -> Option<Picture> {
    let f = value.field()?;
    let s = f.shape();
    let ch = usize::from(s.channels.clamp(1, 4));
    let (w, h) = (s.width() as usize, s.height() as usize);
    let rows = if s.dims == 1 { STRIP_ROWS } else { h };
    let z = if s.dims == 3 {
        slice.min(s.depth().saturating_sub(1))
    } else {
        0
    };
    let q = |x: f32| (x.clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
    let mut rgba = Vec::with_capacity(w * rows * 4);
    let mut histogram = [vec![0u32; BINS], vec![0u32; BINS], vec![0u32; BINS]];
    let bin = |x: f32| ((x.clamp(0.0, 1.0) * (BINS - 1) as f32).round() as usize).min(BINS - 1);
    let data = f.data();
    for y in 0..rows {
        let sy = if s.dims == 1 { 0 } else { y };
        for x in 0..w {
            let i = f.index_wrapped(x as i64, sy as i64, i64::from(z));
            let v = data.get(i..i + ch).unwrap_or(&[0.0; 4][..ch]);
            let (r, g, b, a) = match ch {
                1 => (v[0], v[0], v[0], 1.0),
                2 => (v[0], v[1], 0.0, 1.0),
                3 => (v[0], v[1], v[2], 1.0),
                _ => (v[0], v[1], v[2], v[3]),
            };
            if y == sy || s.dims != 1 {
                histogram[0][bin(r)] += 1;
                histogram[1][bin(g)] += 1;
                histogram[2][bin(b)] += 1;
            }
            let px = match channel {
                Channel::Rgb => [q(r), q(g), q(b), 255],
                Channel::R => [q(r), q(r), q(r), 255],
                Channel::G => [q(g), q(g), q(g), 255],
                Channel::B => [q(b), q(b), q(b), 255],
                Channel::A => [q(a), q(a), q(a), 255],
            };
            rgba.extend_from_slice(&px);
        }
    }
    Some(Picture {
        width: w,
        height: rows,
        rgba,
        histogram,
        dims: (s.width(), s.height(), s.depth(), s.channels),
    })
}

fn histogram_ui(ui: &mut Ui, h: &[Vec<u32>; 3]) {
    let (rect, _) = ui.allocate_exact_size(
        vec2(ui.available_width().min(320.0), 48.0),
        egui::Sense::hover(),
    );
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 2.0, Color32::from_gray(25));
    let max = h
        .iter()
        .flat_map(|c| c.iter())
        .copied()
        .max()
        .unwrap_or(1)
        .max(1) as f32;
    let colours = [
        Color32::from_rgba_unmultiplied(240, 80, 80, 200),
        Color32::from_rgba_unmultiplied(80, 220, 80, 200),
        Color32::from_rgba_unmultiplied(90, 140, 255, 200),
    ];
    for (c, counts) in h.iter().enumerate() {
        let points: Vec<egui::Pos2> = counts
            .iter()
            .enumerate()
            .map(|(i, n)| {
                let x = rect.left() + rect.width() * i as f32 / (BINS - 1) as f32;
                // Square root so small peaks stay visible next to a big one.
                let y = rect.bottom() - rect.height() * (*n as f32 / max).sqrt();
                pos2(x, y)
            })
            .collect();
        painter.add(egui::Shape::line(
            points,
            egui::Stroke::new(1.0, colours[c]),
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use grotto_runtime::{Field, Shape};

    #[test]
    fn one_d_fields_become_strips_and_slices_pick_z() {
        let f = Field::from_vec(Shape::new(1, [8, 1, 1], 1), vec![0.5; 8]).unwrap();
        let p = picture(&Value::Field(f), Channel::Rgb, 0).unwrap();
        assert_eq!((p.width, p.height), (8, STRIP_ROWS));
        let data: Vec<f32> = (0..4 * 4 * 2)
            .map(|i| if i < 16 { 0.0 } else { 1.0 })
            .collect();
        let f = Field::from_vec(Shape::new(3, [4, 4, 2], 1), data).unwrap();
        let v = Value::Field(f);
        assert_eq!(picture(&v, Channel::R, 0).unwrap().rgba[0], 0);
        assert_eq!(picture(&v, Channel::R, 1).unwrap().rgba[0], 255);
        assert_eq!(picture(&v, Channel::A, 0).unwrap().rgba[0], 255);
    }
}
