//! The viewer panel's "3D" tab: the viewed node in [`crate::view3d`] — a mesh as it is, a 2D
//! field as a height map — with any 2D texture of the graph applied triplanar (S1).
//!
//! The 3D view draws with eframe's wgpu device, which the app hands over once it has one
//! ([`MeshTab::attach`]); without it (a test harness with no renderer) the tab shows the mesh's
//! statistics only. Values are handed to the viewer as they are, only when they change (`Arc`
//! identity), so a large mesh is uploaded once per evaluation, not per frame, and never copied.
//!
//! **Camera paths.** A mesh that a scene of the graph places (a terrain, a tunnel) is shown with
//! that scene's camera path over it, in the mesh's own coordinates (the path mapped through the
//! inverse of the object's placement at the scene's start), so the flight can be judged against
//! the geometry while orbiting it. Found by value identity: the scene's objects hold the very
//! `Arc` the mesh node produced.

use std::sync::Arc;

use egui::Ui;
use grotto_graph::{Graph, NodeId};
use grotto_runtime::{Intro, Value};

use crate::feedback::Feedback;
use crate::scene_tab::is_playable;
use crate::view3d::{PathLines, View3d};

/// The 3D tab's state.
#[derive(Default)]
pub struct MeshTab {
    view: Option<View3d>,
    /// The value shown, to notice a new one.
    shown: Option<Arc<Value>>,
    /// The node whose picture is the triplanar texture (`None` = plain colour).
    pub texture_node: Option<NodeId>,
    shown_texture: Option<Arc<Value>>,
    error: Option<String>,
    /// The scene values the camera paths were found in (node, `Arc` address), to notice new ones.
    paths_from: Vec<(NodeId, usize)>,
}

impl std::fmt::Debug for MeshTab {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MeshTab")
            .field("attached", &self.view.is_some())
            .field("texture_node", &self.texture_node)
            .finish()
    }
}

/// Whether two shown values are the same evaluation (`Arc` identity).
pub(crate) fn same(a: Option<&Arc<Value>>, b: Option<&Arc<Value>>) -> bool {
    match (a, b) {
        (Some(a), Some(b)) => Arc::ptr_eq(a, b),
        (None, None) => true,
        _ => false,
    }
}

/// Whether a value can be a triplanar texture: a 2D field or a 1D strip.
fn is_picture(v: &Value) -> bool {
    matches!(v, Value::Field(f) if f.shape().dims <= 2)
}

impl MeshTab {
    /// Gives the tab the renderer's device; the first call creates the 3D view.
    pub fn attach(&mut self, render_state: &egui_wgpu::RenderState) {
        if self.view.is_none() {
            self.view = Some(View3d::new(render_state));
        }
    }

    pub fn is_attached(&self) -> bool {
        self.view.is_some()
    }

    /// The 3D view, once attached (for tests and statistics).
    pub fn view(&self) -> Option<&View3d> {
        self.view.as_ref()
    }

    /// Hands a new value to the viewer; returns what the tab should say instead of a picture.
    fn update(&mut self, value: Option<&Arc<Value>>) -> Option<String> {
        if !same(value, self.shown.as_ref()) {
            self.shown = value.cloned();
            self.error = None;
            if let Some(view) = &mut self.view {
                match value.map(|v| &**v) {
                    Some(Value::Mesh(_)) => {
                        if let Some(v) = value {
                            view.set_mesh_value(Arc::clone(v));
                        }
                    }
                    Some(Value::Field(f)) if f.shape().dims == 2 => {
                        if let Err(e) = view.set_height_map(f) {
                            self.error = Some(e.to_string());
                        }
                    }
                    _ => view.clear_mesh(),
                }
            }
        }
        match value.map(|v| &**v) {
            None => Some("Select a mesh or 2D node to see it in 3D.".into()),
            Some(Value::Mesh(_)) => None,
            Some(Value::Field(f)) if f.shape().dims == 2 => None,
            Some(_) => Some("Only meshes and 2D fields (as height maps) show in 3D.".into()),
        }
    }

    fn update_texture(&mut self, feedback: &Feedback) {
        let texture = self
            .texture_node
            .and_then(|n| feedback.node(n))
            .and_then(|f| f.value.clone())
            .filter(|v| is_picture(v));
        if !same(texture.as_ref(), self.shown_texture.as_ref()) {
            if let Some(view) = &mut self.view {
                // The field itself: the renderer reads it as the intro would.
                view.set_texture_value(texture.clone());
            }
            self.shown_texture = texture;
        }
    }

    /// Finds the camera paths over the shown mesh again when it or a scene value changed.
    fn update_paths(&mut self, feedback: &Feedback) {
        let mesh = self
            .shown
            .as_ref()
            .filter(|v| matches!(***v, Value::Mesh(_)));
        // What the paths depend on, compared every frame without cloning a value.
        let mut key: Vec<(NodeId, usize)> = feedback
            .nodes
            .iter()
            .filter_map(|(id, f)| f.value.as_ref().map(|v| (*id, v)))
            .filter(|(_, v)| is_playable(v))
            .map(|(id, v)| (id, Arc::as_ptr(v) as usize))
            .collect();
        key.sort_unstable();
        key.push((
            NodeId(u32::MAX),
            mesh.map_or(0, |m| Arc::as_ptr(m) as usize),
        ));
        if key == self.paths_from {
            return;
        }
        self.paths_from = key;
        let scenes: Vec<(NodeId, Arc<Value>)> = self.paths_from[..self.paths_from.len() - 1]
            .iter()
            .filter_map(|(id, _)| {
                let v = feedback.node(*id)?.value.as_ref()?;
                Some((*id, Arc::clone(v)))
            })
            .collect();
        let paths = mesh.map_or_else(Vec::new, |m| paths_over(m, &scenes));
        if let Some(view) = &mut self.view {
            view.set_paths(paths);
        }
    }

    /// The tab: a texture choice, the mesh statistics, and the 3D view below them.
    pub fn ui(
        &mut self,
        ui: &mut Ui,
        graph: &Graph,
        feedback: &Feedback,
        value: Option<&Arc<Value>>,
    ) {
        let message = self.update(value);
        ui.horizontal(|ui| {
            ui.label("Texture");
            let label = |id: NodeId| {
                graph.nodes.get(&id).map_or(format!("{id}"), |n| {
                    format!("{id} {}", n.name.as_deref().unwrap_or(&n.op))
                })
            };
            let current = self.texture_node.map_or("none".to_string(), label);
            egui::ComboBox::from_id_salt("triplanar-texture")
                .selected_text(current)
                .show_ui(ui, |ui| {
                    ui.selectable_value(&mut self.texture_node, None, "none");
                    for (id, f) in &feedback.nodes {
                        if f.value.as_deref().is_some_and(is_picture)
                            && graph.nodes.contains_key(id)
                        {
                            ui.selectable_value(&mut self.texture_node, Some(*id), label(*id));
                        }
                    }
                })
                .response
                .on_hover_text("A 2D texture of the graph, applied triplanar (S1)");
            if let Some(Value::Mesh(m)) = value.map(|v| &**v) {
                ui.weak(format!(
                    "{} vertices · {} KiB",
                    m.vertex_count(),
                    m.bytes().div_ceil(1024)
                ));
            }
        });
        self.update_texture(feedback);
        self.update_paths(feedback);
        if let Some(message) = message {
            ui.weak(message);
            return;
        }
        if let Some(e) = &self.error {
            ui.colored_label(egui::Color32::from_rgb(235, 110, 90), e);
        }
        match &mut self.view {
            Some(view) => {
                view.ui(ui);
            }
            None => {
                if let Some(Value::Mesh(m)) = value.map(|v| &**v) {
                    ui.label(format!("{} triangles", m.triangle_count()));
                }
                ui.weak("No wgpu renderer: the 3D view needs eframe's wgpu backend.");
            }
        }
    }
}

/// The camera paths of the scenes in `scenes` that place `mesh`, in its own coordinates (each
/// once, though a scene and the timeline holding it both place it).
pub fn paths_over(mesh: &Arc<Value>, scenes: &[(NodeId, Arc<Value>)]) -> Vec<PathLines> {
    let mut out: Vec<PathLines> = Vec::new();
    for (_, value) in scenes {
        let Ok(mut intro) = Intro::new(std::slice::from_ref(&**value)) else {
            continue;
        };
        let spans: Vec<(f32, f32)> = intro.scene_spans().collect();
        for (i, (start, end)) in spans.into_iter().enumerate() {
            let frame = intro.frame(start);
            if frame.scene != Some(i as u32) {
                continue;
            }
            let Some(camera) = intro.camera(i) else {
                continue;
            };
            for o in &frame.objects {
                let placed_here = intro
                    .resources()
                    .get(o.mesh.0 as usize)
                    .is_some_and(|r| Arc::ptr_eq(r, mesh));
                let model = glam::Mat4::from_cols_array(&o.model);
                if placed_here && model.determinant().abs() > 1e-12 {
                    let path = PathLines::of(camera, end - start).transformed(model.inverse());
                    if !out.contains(&path) {
                        out.push(path);
                    }
                }
            }
        }
    }
    out
}
