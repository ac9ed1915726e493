//! [`View3d`]: the widget. It owns the camera, the options and the GPU objects of one viewport,
//! uploads what changed, turns pointer input into camera moves, and adds the paint callback and
//! the image of the offscreen target to the painter.

use std::sync::Arc;
use std::time::{Duration, Instant};

use egui::{PointerButton, Sense, Ui};
use glam::Vec3;
use grotto_runtime::Field;
use grotto_runtime::field::Mesh;

use super::camera::{Aabb, OrbitCamera};
use super::geometry::{HEIGHT_MAP_SCALE, MeshError, edge_indices, height_map_mesh, prepare_mesh};
use super::material::Material;
use super::renderer::{DrawCallback, GpuMesh, Pipelines, Target, Uniforms};

/// Largest side of the offscreen target, in pixels (a 4K screen's width).
const MAX_TARGET_SIDE: u32 = 4096;
/// Zoom per point of scroll: one 50-point wheel notch zooms by about 16 %.
const ZOOM_PER_SCROLL_POINT: f32 = 0.003;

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
}

impl Default for View3dOptions {
    fn default() -> Self {
        View3dOptions {
            wireframe: false,
            texture_scale: 1.0,
            blend_sharpness: 4.0,
            base_colour: [0.55, 0.55, 0.58],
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
    /// Wall time of the last mesh upload (check, interleave, buffer creation).
    pub last_upload: Duration,
    /// Wall time of the last wireframe edge list (build and upload).
    pub last_edges: Duration,
}

/// A texture waiting to be uploaded on the next [`View3d::ui`].
type PendingTexture = Option<(u32, u32, Vec<u8>)>;

/// The 3D viewer of meshes and height maps (see the module doc of [`super`]).
pub struct View3d {
    render_state: egui_wgpu::RenderState,
    pipelines: Arc<Pipelines>,
    camera: OrbitCamera,
    options: View3dOptions,
    /// The mesh shown, and how many times it changed.
    mesh: Option<Arc<Mesh>>,
    revision: u64,
    /// The revision on the GPU, its buffers and facts about it.
    uploaded: u64,
    gpu_mesh: Option<GpuMesh>,
    bounds: Option<Aabb>,
    stats: View3dStats,
    /// Frame the camera on the next upload (the first mesh, or after [`View3d::frame`]).
    frame_on_upload: bool,
    frame_now: bool,
    pending_texture: Option<PendingTexture>,
    material: Option<Material>,
    target: Option<Target>,
    /// Why the mesh (or its wireframe) and the texture could not be shown, shown in the viewport.
    mesh_error: Option<String>,
    texture_error: Option<String>,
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
        View3d {
            pipelines: Pipelines::shared(render_state),
            render_state: render_state.clone(),
            camera: OrbitCamera::default(),
            options: View3dOptions::default(),
            mesh: None,
            revision: 0,
            uploaded: 0,
            gpu_mesh: None,
            bounds: None,
            stats: View3dStats::default(),
            frame_on_upload: true,
            frame_now: false,
            pending_texture: Some(None),
            material: None,
            target: None,
            mesh_error: None,
            texture_error: None,
        }
    }

    /// Shows `mesh`. It is uploaded once, on the next [`View3d::ui`]; setting the same `Arc`
    /// again is free, so a caller may pass its cached mesh every frame. The camera frames the
    /// first mesh; later meshes keep the camera (an edited parameter should not move the view).
    pub fn set_mesh(&mut self, mesh: Arc<Mesh>) {
        if self.mesh.as_ref().is_some_and(|m| Arc::ptr_eq(m, &mesh)) {
            return;
        }
        self.mesh = Some(mesh);
        self.revision += 1;
    }

    /// Shows nothing.
    pub fn clear_mesh(&mut self) {
        if self.mesh.take().is_some() {
            self.revision += 1;
        }
    }

    /// Shows a 2D height field as a relief ([`super::height_map_mesh`] with
    /// [`HEIGHT_MAP_SCALE`]). Fields that are not 2D, or smaller than 2 × 2, are refused and the
    /// current mesh stays. This builds the grid now (a 512² map: about 0.5M triangles), so call
    /// it when the field changes, not every frame.
    pub fn set_height_map(&mut self, field: &Field) -> Result<(), MeshError> {
        let mesh = height_map_mesh(field, HEIGHT_MAP_SCALE)?;
        self.set_mesh(Arc::new(mesh));
        Ok(())
    }

    /// Sets the albedo texture, sRGB-encoded RGBA8 as [`grotto_runtime::preview::to_rgba8`]
    /// gives it (width, height, `width·height·4` bytes), applied triplanar; `None` shades with
    /// the plain base colour. Uploaded once, on the next [`View3d::ui`].
    pub fn set_texture(&mut self, rgba: Option<(u32, u32, Vec<u8>)>) {
        self.pending_texture = Some(rgba);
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
            if ui
                .button("Frame")
                .on_hover_text("Fit the mesh in the view (or double-click the view)")
                .clicked()
            {
                self.frame();
            }
            let textured = self.material.as_ref().is_some_and(|m| m.has_texture)
                || matches!(self.pending_texture, Some(Some(_)));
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

    /// Uploads a changed mesh or texture, and the wireframe's edges once it is switched on.
    fn upload(&mut self) {
        let device = &self.render_state.device;
        if let Some(pending) = self.pending_texture.take() {
            let rgba = pending.as_ref().map(|(w, h, d)| (*w, *h, d.as_slice()));
            let queue = &self.render_state.queue;
            self.texture_error = None;
            self.material = match Material::new(device, queue, &self.pipelines, rgba) {
                Ok(m) => Some(m),
                Err(e) => {
                    // Shade with the plain colour rather than pretend the texture applied.
                    self.texture_error = Some(e.to_string());
                    Material::new(device, queue, &self.pipelines, None).ok()
                }
            };
        }
        if self.uploaded != self.revision {
            self.uploaded = self.revision;
            self.mesh_error = None;
            let start = Instant::now();
            let result = match &self.mesh {
                None => Ok(None),
                Some(mesh) => prepare_mesh(mesh).and_then(|prepared| {
                    let gpu = GpuMesh::upload(device, &prepared)?;
                    Ok(Some((gpu, prepared.bounds, mesh.triangle_count())))
                }),
            };
            match result {
                Ok(Some((gpu, bounds, triangles))) => {
                    self.gpu_mesh = Some(gpu);
                    self.bounds = bounds;
                    self.stats.triangles = triangles;
                    self.stats.mesh_uploads += 1;
                    self.stats.last_upload = start.elapsed();
                    if self.frame_on_upload && bounds.is_some() {
                        self.frame_on_upload = false;
                        self.frame_now = true;
                    }
                }
                Ok(None) => {
                    (self.gpu_mesh, self.bounds, self.stats.triangles) = (None, None, 0);
                }
                Err(e) => {
                    (self.gpu_mesh, self.bounds, self.stats.triangles) = (None, None, 0);
                    self.mesh_error = Some(e.to_string());
                }
            }
        }
        if self.options.wireframe
            && let (Some(gpu), Some(mesh)) = (&mut self.gpu_mesh, &self.mesh)
            && !gpu.has_edges()
        {
            let start = Instant::now();
            if let Err(e) = gpu.set_edges(device, &edge_indices(&mesh.indices)) {
                self.mesh_error = Some(e.to_string());
                self.options.wireframe = false;
            }
            self.stats.last_edges = start.elapsed();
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
        if self.target.as_ref().is_none_or(|t| t.size != size) {
            let reuse = self.target.as_ref().map(|t| t.texture_id);
            self.target = Some(Target::new(
                &self.render_state,
                &self.pipelines,
                size,
                reuse,
            ));
        }
        let (Some(target), Some(material)) = (&self.target, &self.material) else {
            return;
        };
        let callback = DrawCallback::new(
            &self.pipelines,
            target,
            material,
            self.gpu_mesh.as_ref(),
            self.options.wireframe,
            self.uniforms(aspect(rect), material.has_texture),
        );
        let painter = ui.painter_at(rect);
        painter.add(egui_wgpu::Callback::new_paint_callback(rect, callback));
        let uv = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
        painter.image(target.texture_id, rect, uv, egui::Color32::WHITE);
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

    /// The shader's uniforms: the light comes from over the viewer's left shoulder, so whatever
    /// faces the camera is lit.
    fn uniforms(&self, aspect: f32, textured: bool) -> Uniforms {
        let (right, up) = self.camera.right_up();
        let light = (-0.45 * right + 0.6 * up + 0.75 * self.camera.back()).normalize_or(Vec3::Y);
        let [r, g, b] = self.options.base_colour;
        Uniforms {
            view_proj: self.camera.view_projection(aspect).to_cols_array_2d(),
            light: light.extend(0.18).to_array(),
            base_colour: [r, g, b, 1.0],
            line_colour: [0.02, 0.02, 0.02, 1.0],
            params: [
                self.options.texture_scale,
                self.options.blend_sharpness,
                if textured { 1.0 } else { 0.0 },
                0.0,
            ],
        }
    }
}

impl Drop for View3d {
    /// Frees the target's egui texture id (the GPU objects free themselves).
    fn drop(&mut self) {
        if let Some(target) = &self.target {
            self.render_state
                .renderer
                .write()
                .free_texture(&target.texture_id);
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
