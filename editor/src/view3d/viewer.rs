//! [`View3d`]: the widget. It owns the camera, the options and one `grotto-render` renderer,
//! hands the renderer its content (the mesh, the texture, one triplanar material) when they
//! change, turns pointer input into camera moves, and each frame writes the frame description
//! and adds the paint callback and the image of the offscreen target to the painter.

use std::sync::{Arc, Mutex};
use std::time::Duration;

use egui::{PointerButton, Sense, Ui};
use egui_wgpu::wgpu;
use glam::Vec3;
use grotto_render::{Overlay, Renderer, Tables, Wireframe, msaa_samples};
use grotto_runtime::field::Mesh;
use grotto_runtime::ops::srgb_to_linear;
use grotto_runtime::scene::{
    CameraDesc, DrawObject, Light, MaterialDesc, MaterialId, ResourceId, SurfaceDesc, View, math,
};
use grotto_runtime::{Field, Frame, Value};

use super::callback::{DrawCallback, Shared, ViewTarget};
use super::camera::{Aabb, OrbitCamera};
use super::geometry::{HEIGHT_MAP_SCALE, MeshError, height_map_mesh};
use super::path::PathLines;
use super::texture::rgba8_field;

/// Largest side of the offscreen target, in pixels (a 4K screen's width).
const MAX_TARGET_SIDE: u32 = 4096;
/// Zoom per point of scroll: one 50-point wheel notch zooms by about 16 %.
const ZOOM_PER_SCROLL_POINT: f32 = 0.003;
/// Background of the viewport, sRGB-encoded (egui's dark panel grey, a little darker).
pub const BACKGROUND: [f32; 3] = [0.09, 0.09, 0.10];
/// The wireframe's colour, linear.
const LINE_COLOUR: [f32; 3] = [0.02, 0.02, 0.02];
/// Share of the light that is ambient.
const AMBIENT: f32 = 0.18;
/// The mesh and the texture in the renderer's resource table.
const MESH: ResourceId = ResourceId(0);
const TEXTURE: ResourceId = ResourceId(1);

/// What the user can switch in the toolbar.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View3dOptions {
    /// Draw the triangle edges over the shaded surface.
    pub wireframe: bool,
    /// Texture repeats per world unit (runtime meshes span [0, 1) along their longer axis).
    pub texture_scale: f32,
    /// The exponent k of the triplanar weights `|n|^k` (1 is the thesis' eq. 3.7).
    pub blend_sharpness: f32,
    /// Linear albedo without a texture.
    pub base_colour: [f32; 3],
    /// Draw the camera paths given by [`View3d::set_paths`].
    pub camera_paths: bool,
}

impl Default for View3dOptions {
    fn default() -> Self {
        View3dOptions {
            wireframe: false,
            texture_scale: 1.0,
            blend_sharpness: 4.0,
            base_colour: [0.55, 0.55, 0.58],
            camera_paths: true,
        }
    }
}

/// Counters for a status line and for tests.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct View3dStats {
    /// Triangles of the mesh on the GPU.
    pub triangles: usize,
    /// Meshes uploaded so far (one per [`View3d::set_mesh`] of a new mesh that was then drawn).
    pub mesh_uploads: u64,
    /// Wall time of the last upload of new content (check, interleave, buffers, textures).
    pub last_upload: Duration,
    /// Wall time of the last wireframe edge list (build and upload).
    pub last_edges: Duration,
}

/// The 3D viewer of meshes and height maps (see the module doc of [`super`]).
pub struct View3d {
    render_state: egui_wgpu::RenderState,
    shared: Arc<Mutex<Shared>>,
    samples: u32,
    camera: OrbitCamera,
    options: View3dOptions,
    /// The mesh shown: as given (for identity) and as the renderer's value.
    mesh: Option<Arc<Mesh>>,
    mesh_value: Option<Arc<Value>>,
    texture: Option<Arc<Value>>,
    /// How many times the content changed, and the change the renderer has.
    revision: u64,
    synced: u64,
    bounds: Option<Aabb>,
    stats: View3dStats,
    /// Frame the camera on the next upload (the first mesh, or after [`View3d::frame`]).
    frame_on_upload: bool,
    frame_now: bool,
    texture_id: Option<egui::TextureId>,
    /// Why the mesh and the texture could not be shown, shown in the viewport.
    mesh_error: Option<String>,
    texture_error: Option<String>,
    /// Camera paths over the mesh, in its coordinates.
    paths: Vec<PathLines>,
}

impl core::fmt::Debug for View3d {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("View3d")
            .field("camera", &self.camera)
            .field("options", &self.options)
            .field("revision", &self.revision)
            .field("stats", &self.stats)
            .field("mesh_error", &self.mesh_error)
            .field("texture_error", &self.texture_error)
            .finish_non_exhaustive()
    }
}

impl View3d {
    /// A viewer drawing with `render_state`'s device (`frame.wgpu_render_state()` in eframe).
    pub fn new(render_state: &egui_wgpu::RenderState) -> Self {
        let renderer = Renderer::new(&render_state.device, &render_state.queue);
        let samples = msaa_samples(&render_state.adapter, wgpu::TextureFormat::Rgba8UnormSrgb);
        View3d {
            shared: Arc::new(Mutex::new(Shared {
                renderer,
                tables: Tables::default(),
                frame: Frame::default(),
                overlay: Overlay::default(),
                target: None,
            })),
            render_state: render_state.clone(),
            samples,
            camera: OrbitCamera::default(),
            options: View3dOptions::default(),
            mesh: None,
            mesh_value: None,
            texture: None,
            revision: 0,
            synced: 0,
            bounds: None,
            stats: View3dStats::default(),
            frame_on_upload: true,
            frame_now: false,
            texture_id: None,
            mesh_error: None,
            texture_error: None,
            paths: Vec::new(),
        }
    }

    /// Camera paths to draw over the mesh (in the mesh's own coordinates): where the scenes
    /// that place it fly their cameras. Empty for none.
    pub fn set_paths(&mut self, paths: Vec<PathLines>) {
        self.paths = paths;
    }

    /// The camera paths drawn over the mesh.
    pub fn paths(&self) -> &[PathLines] {
        &self.paths
    }

    /// Line segments drawn over the mesh by the last paint (wireframes aside).
    pub fn overlay_segments(&self) -> usize {
        self.shared.lock().map_or(0, |s| s.overlay.lines.len() / 2)
    }

    /// Shows `mesh`. It is uploaded once, on the next [`View3d::ui`]; setting the same `Arc`
    /// again is free, so a caller may pass its cached mesh every frame. The camera frames the
    /// first mesh; later meshes keep the camera (an edited parameter should not move the view).
    pub fn set_mesh(&mut self, mesh: Arc<Mesh>) {
        if self.mesh.as_ref().is_some_and(|m| Arc::ptr_eq(m, &mesh)) {
            return;
        }
        self.mesh_value = Some(Arc::new(Value::Mesh((*mesh).clone())));
        self.mesh = Some(mesh);
        self.revision += 1;
    }

    /// Shows a mesh value of the graph without copying it (the same `Arc` again is free).
    pub fn set_mesh_value(&mut self, value: Arc<Value>) {
        if !matches!(*value, Value::Mesh(_))
            || self
                .mesh_value
                .as_ref()
                .is_some_and(|m| Arc::ptr_eq(m, &value))
        {
            return;
        }
        self.mesh = None;
        self.mesh_value = Some(value);
        self.revision += 1;
    }

    /// Shows nothing.
    pub fn clear_mesh(&mut self) {
        self.mesh = None;
        if self.mesh_value.take().is_some() {
            self.revision += 1;
        }
    }

    /// Shows a 2D height field as a relief ([`super::height_map_mesh`] with
    /// [`HEIGHT_MAP_SCALE`]). Fields that are not 2D, or smaller than 2 × 2, are refused and the
    /// current mesh stays. This builds the grid now (a 512² map: about 0.5M triangles), so call
    /// it when the field changes, not every frame.
    pub fn set_height_map(&mut self, field: &Field) -> Result<(), MeshError> {
        let mesh = height_map_mesh(field, HEIGHT_MAP_SCALE)?;
        self.set_mesh_value(Arc::new(Value::Mesh(mesh)));
        Ok(())
    }

    /// Sets the albedo texture, sRGB-encoded RGBA8 as [`grotto_runtime::preview::to_rgba8`]
    /// gives it (width, height, `width·height·4` bytes), applied triplanar; `None` shades with
    /// the plain base colour. Uploaded once, on the next [`View3d::ui`].
    pub fn set_texture(&mut self, rgba: Option<(u32, u32, Vec<u8>)>) {
        let max = self.render_state.device.limits().max_texture_dimension_2d;
        let texture = rgba
            .map(|(w, h, bytes)| rgba8_field(w, h, &bytes, max))
            .transpose();
        match texture {
            Ok(t) => {
                self.texture_error = None;
                self.set_texture_value(t);
            }
            Err(e) => {
                // Shade with the plain colour rather than pretend the texture applied.
                self.texture_error = Some(e.to_string());
                self.set_texture_value(None);
            }
        }
    }

    /// Sets the albedo texture to a field of the graph (grey, grey + alpha, RGB or RGBA,
    /// sRGB-encoded; 1D as a strip), read as the intro's renderer reads it; the same `Arc` again
    /// is free.
    pub fn set_texture_value(&mut self, texture: Option<Arc<Value>>) {
        let same = match (&self.texture, &texture) {
            (Some(a), Some(b)) => Arc::ptr_eq(a, b),
            (None, None) => true,
            _ => false,
        };
        if !same {
            self.texture = texture;
            self.revision += 1;
        }
    }

    /// Frames the mesh on the next [`View3d::ui`] (what the Frame button and double-click do).
    pub fn frame(&mut self) {
        self.frame_now = true;
    }

    pub fn camera(&self) -> &OrbitCamera {
        &self.camera
    }

    pub fn camera_mut(&mut self) -> &mut OrbitCamera {
        &mut self.camera
    }

    pub fn options(&self) -> &View3dOptions {
        &self.options
    }

    pub fn options_mut(&mut self) -> &mut View3dOptions {
        &mut self.options
    }

    /// Triangles of the mesh on the GPU.
    pub fn triangle_count(&self) -> usize {
        self.stats.triangles
    }

    pub fn stats(&self) -> View3dStats {
        self.stats
    }

    /// Why the mesh or the texture could not be shown, if one could not (the mesh's first).
    pub fn error(&self) -> Option<&str> {
        self.mesh_error.as_deref().or(self.texture_error.as_deref())
    }

    /// The toolbar (wireframe, frame, texture scale, triangle count) above the viewport, which
    /// takes the rest of the space. Drag orbits; right/middle or shift-drag pans; scroll or
    /// pinch zooms toward the cursor; double-click frames.
    pub fn ui(&mut self, ui: &mut Ui) -> egui::Response {
        self.toolbar_ui(ui);
        // In a layout without a bound (a sizing pass, a scroll area) take a default size.
        let avail = ui.available_size();
        let pick = |s: f32, default: f32| if s.is_finite() { s.max(16.0) } else { default };
        let size = egui::vec2(pick(avail.x, 320.0), pick(avail.y, 240.0));
        let (rect, response) = ui.allocate_exact_size(size, Sense::click_and_drag());
        self.upload();
        self.input(ui, &response, rect);
        self.paint(ui, rect);
        response
    }

    fn toolbar_ui(&mut self, ui: &mut Ui) {
        // Wrapped, so a narrow panel grows the toolbar downward instead of widening the viewer.
        ui.horizontal_wrapped(|ui| {
            let s = &self.stats;
            ui.label(triangle_label(s.triangles)).on_hover_text(format!(
                "{} uploads; the last took {:.1} ms",
                s.mesh_uploads,
                s.last_upload.as_secs_f64() * 1e3
            ));
            ui.checkbox(&mut self.options.wireframe, "Wireframe");
            if !self.paths.is_empty() {
                ui.checkbox(&mut self.options.camera_paths, "Show camera path")
                    .on_hover_text("Where the scenes that place this mesh fly their camera (yellow), and its keys (orange)");
            }
            if ui
                .button("Frame")
                .on_hover_text("Fit the mesh in the view (or double-click the view)")
                .clicked()
            {
                self.frame();
            }
            let textured = self.texture.is_some();
            // Each widget on its own (no nested scope), so each can wrap to the next row.
            let label = egui::Label::new("Texture scale").wrap_mode(egui::TextWrapMode::Extend);
            let hint = "Texture repeats per unit (the mesh spans about one unit)";
            ui.add_enabled(textured, label).on_hover_text(hint);
            ui.add_enabled(
                textured,
                egui::DragValue::new(&mut self.options.texture_scale)
                    .range(0.125..=64.0)
                    .speed(0.02)
                    .max_decimals(3),
            )
            .on_hover_text(hint);
        });
    }

    /// The material: the texture applied triplanar, or the plain base colour.
    fn material(&self) -> MaterialDesc {
        let [r, g, b] = self.options.base_colour;
        let textured = self.texture.is_some();
        MaterialDesc::Triplanar(SurfaceDesc {
            albedo: textured.then_some(TEXTURE),
            normal: None,
            // The texture alone, as it is; the base colour only without one.
            colour: if textured { [1.0; 4] } else { [r, g, b, 1.0] },
            scale: self.options.texture_scale,
            bump: 0.0,
            specular: 0.0,
            sharpness: self.options.blend_sharpness,
        })
    }

    /// Hands the renderer changed content (it uploads only what it has not seen: a new mesh or
    /// texture, once), and builds the wireframe's edges once it is switched on.
    fn upload(&mut self) {
        let material = self.material();
        let Ok(mut guard) = self.shared.lock() else {
            return;
        };
        let shared = &mut *guard;
        let changed = self.synced != self.revision;
        if changed {
            self.synced = self.revision;
            shared.tables.resources.clear();
            // The mesh is resource 0 (an empty mesh without one), the texture resource 1.
            shared.tables.resources.push(
                self.mesh_value
                    .clone()
                    .unwrap_or_else(|| Arc::new(Value::Mesh(Mesh::default()))),
            );
            shared.tables.resources.extend(self.texture.clone());
        }
        if changed || shared.tables.materials.first() != Some(&material) {
            shared.tables.materials.clear();
            shared.tables.materials.push(material);
        }
        let before = shared.renderer.stats().mesh_uploads;
        shared.renderer.sync(&shared.tables);
        let stats = shared.renderer.stats();
        if changed {
            self.mesh_error = shared.renderer.mesh_error(MESH).map(|e| e.to_string());
            self.bounds = shared.renderer.mesh_bounds(MESH).map(|b| Aabb {
                min: b.min,
                max: b.max,
            });
            self.stats.triangles = match (&self.mesh_error, self.mesh_value.as_deref()) {
                (None, Some(Value::Mesh(m))) => m.triangle_count(),
                _ => 0,
            };
            if stats.mesh_uploads > before && self.mesh_value.is_some() {
                self.stats.mesh_uploads += 1;
                self.stats.last_upload = stats.last_upload;
            }
            if self.frame_on_upload && self.bounds.is_some() {
                self.frame_on_upload = false;
                self.frame_now = true;
            }
        }
        if self.options.wireframe && self.stats.triangles > 0 {
            shared.renderer.prepare_wireframe(MESH);
            self.stats.last_edges = shared.renderer.stats().last_edges;
        }
    }

    fn input(&mut self, ui: &Ui, response: &egui::Response, rect: egui::Rect) {
        let shift = ui.input(|i| i.modifiers.shift);
        let delta = response.drag_delta();
        if response.dragged_by(PointerButton::Secondary)
            || response.dragged_by(PointerButton::Middle)
            || (response.dragged_by(PointerButton::Primary) && shift)
        {
            self.camera.pan(delta.x, delta.y, rect.height());
        } else if response.dragged_by(PointerButton::Primary) {
            self.camera.orbit(delta.x, delta.y);
        }
        if let Some(cursor) = response.hover_pos() {
            let (scroll, zoom) = ui.input(|i| (i.smooth_scroll_delta().y, i.zoom_delta()));
            let factor = zoom * (scroll * ZOOM_PER_SCROLL_POINT).exp();
            if factor != 1.0 {
                let from_centre = cursor - rect.center();
                self.camera
                    .zoom_at(factor, from_centre.x, from_centre.y, rect.height());
            }
            if scroll != 0.0 {
                // Ours: a scroll area around the viewer must not scroll as well.
                ui.ctx().input_mut(|i| i.smooth_scroll_delta.y = 0.0);
            }
        }
        if response.double_clicked() {
            self.frame();
        }
        if self.frame_now {
            self.frame_now = false;
            if let Some(bounds) = &self.bounds {
                self.camera.frame(bounds, aspect(rect));
            }
        }
    }

    fn paint(&mut self, ui: &Ui, rect: egui::Rect) {
        let ppp = ui.ctx().pixels_per_point();
        let size = [rect.width(), rect.height()]
            .map(|s| ((s * ppp).round() as u32).clamp(1, MAX_TARGET_SIDE));
        let frame = self.frame_description();
        let wireframe = self.options.wireframe && self.stats.triangles > 0;
        let Ok(mut guard) = self.shared.lock() else {
            return;
        };
        let shared = &mut *guard;
        if shared
            .target
            .as_ref()
            .is_none_or(|t| t.target.size() != size)
        {
            let reuse = shared.target.as_ref().map(|t| t.texture_id);
            shared.target = Some(ViewTarget::new(
                &self.render_state,
                size,
                self.samples,
                reuse,
            ));
        }
        shared.frame = frame;
        shared.overlay.clear();
        if wireframe {
            shared.overlay.wireframes.push(Wireframe {
                mesh: MESH,
                model: math::IDENTITY,
                colour: LINE_COLOUR,
            });
        }
        if self.options.camera_paths {
            let eye = self.camera.eye();
            for path in &self.paths {
                path.draw(&mut shared.overlay, None, |p| {
                    Vec3::from(p).distance(eye) * 0.012
                });
            }
        }
        let Some(texture_id) = shared.target.as_ref().map(|t| t.texture_id) else {
            return;
        };
        drop(guard);
        self.texture_id = Some(texture_id);
        let callback = DrawCallback {
            shared: Arc::clone(&self.shared),
        };
        let painter = ui.painter_at(rect);
        painter.add(egui_wgpu::Callback::new_paint_callback(rect, callback));
        let uv = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
        painter.image(texture_id, rect, uv, egui::Color32::WHITE);
        paint_axes(
            &painter,
            &self.camera,
            rect.left_bottom() + egui::vec2(28.0, -28.0),
        );
        let errors = [&self.mesh_error, &self.texture_error];
        for (row, error) in errors.into_iter().flatten().enumerate() {
            painter.text(
                rect.left_top() + egui::vec2(8.0, 8.0 + 16.0 * row as f32),
                egui::Align2::LEFT_TOP,
                error,
                egui::FontId::proportional(13.0),
                ui.visuals().error_fg_color,
            );
        }
    }

    /// The frame: [`orbit_frame`] with the mesh and its material.
    fn frame_description(&self) -> Frame {
        let mut frame = orbit_frame(&self.camera);
        if self.stats.triangles > 0 {
            frame.objects.push(DrawObject {
                mesh: MESH,
                material: MaterialId(0),
                model: math::IDENTITY,
                phase: [0.0; 2],
            });
        }
        frame
    }
}

/// A frame seen by `camera` with nothing in it yet: one light from over the viewer's left
/// shoulder (so whatever faces the camera is lit) with 18 % ambient, no fog, the viewer's
/// background. The 3D view and the rendered thumbnails draw their objects into it.
pub(crate) fn orbit_frame(camera: &OrbitCamera) -> Frame {
    let (right, up) = camera.right_up();
    let light = (-0.45 * right + 0.6 * up + 0.75 * camera.back()).normalize_or(Vec3::Y);
    let (near, far) = camera.near_far();
    let view = View {
        position: camera.eye().to_array(),
        forward: (-camera.back()).to_array(),
        up: [0.0, 1.0, 0.0],
        fov_y: camera.fov_y,
    };
    Frame {
        camera: CameraDesc {
            view,
            view_matrix: camera.view().to_cols_array(),
            near,
            far,
        },
        background: BACKGROUND.map(srgb_to_linear),
        light: Light {
            direction: light.to_array(),
            colour: [1.0 - AMBIENT; 3],
            ambient: [AMBIENT; 3],
        },
        // No fog: the default frame's.
        ..Frame::default()
    }
}

impl Drop for View3d {
    /// Frees the target's egui texture id (the GPU objects free themselves).
    fn drop(&mut self) {
        if let Some(id) = &self.texture_id {
            self.render_state.renderer.write().free_texture(id);
        }
    }
}

/// The world axes as seen by the camera, 20 points long from `origin`: x red, y green, z blue,
/// the farther ones drawn first.
fn paint_axes(painter: &egui::Painter, camera: &OrbitCamera, origin: egui::Pos2) {
    let view = camera.view();
    let mut axes = [
        (Vec3::X, "x", egui::Color32::from_rgb(230, 80, 70)),
        (Vec3::Y, "y", egui::Color32::from_rgb(110, 200, 80)),
        (Vec3::Z, "z", egui::Color32::from_rgb(80, 140, 240)),
    ]
    .map(|(axis, name, colour)| (view.transform_vector3(axis), name, colour));
    // View space looks down −z: the smallest z is the farthest.
    axes.sort_by(|a, b| a.0.z.total_cmp(&b.0.z));
    for (v, name, colour) in axes {
        let tip = origin + 20.0 * egui::vec2(v.x, -v.y);
        painter.line_segment([origin, tip], egui::Stroke::new(2.0, colour));
        painter.text(
            origin + 27.0 * egui::vec2(v.x, -v.y),
            egui::Align2::CENTER_CENTER,
            name,
            egui::FontId::proportional(11.0),
            colour,
        );
    }
}

fn aspect(rect: egui::Rect) -> f32 {
    rect.width() / rect.height().max(1.0)
}

/// "1 triangle", "523 144 triangles" (thin spaces between thousands).
fn triangle_label(n: usize) -> String {
    let digits = n.to_string();
    let mut grouped = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            grouped.push('\u{2009}');
        }
        grouped.push(c);
    }
    let unit = if n == 1 { "triangle" } else { "triangles" };
    format!("{grouped} {unit}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triangle_labels_group_thousands() {
        assert_eq!(triangle_label(0), "0 triangles");
        assert_eq!(triangle_label(1), "1 triangle");
        assert_eq!(triangle_label(999), "999 triangles");
        assert_eq!(triangle_label(523_144), "523\u{2009}144 triangles");
        assert_eq!(
            triangle_label(1_000_000),
            "1\u{2009}000\u{2009}000 triangles"
        );
    }
}
