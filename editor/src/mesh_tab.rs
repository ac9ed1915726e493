//! The viewer panel's "3D" tab.
//!
//! THE 3D VIEWER PLUGS IN HERE. The 3D view (a wgpu paint callback with an orbit camera,
//! triplanar textures and wireframe) is built in its own module, `editor/src/view3d/`, on another
//! branch. When it is merged, [`ui`] hands it the mesh and the rest of the rect below the stats;
//! until then this tab shows the selected mesh node's statistics. The app keeps eframe's wgpu
//! renderer so the paint callback can work.

use egui::Ui;
use grotto_runtime::Value;

/// The tab for the viewed node's value.
pub fn ui(ui: &mut Ui, value: Option<&Value>) {
    let Some(value) = value else {
        ui.weak("Select a mesh node to see it in 3D.");
        return;
    };
    let Some(mesh) = value.mesh() else {
        ui.weak("The viewed node is not a mesh: select a mesh node (green output pin).");
        return;
    };
    egui::Grid::new("mesh-stats").num_columns(2).show(ui, |ui| {
        ui.label("Triangles");
        ui.label(mesh.triangle_count().to_string());
        ui.end_row();
        ui.label("Vertices");
        ui.label(mesh.vertex_count().to_string());
        ui.end_row();
        ui.label("Bytes");
        ui.label(mesh.bytes().to_string());
        ui.end_row();
    });
    let rect = ui.available_rect_before_wrap();
    ui.painter().rect_stroke(
        rect,
        4.0,
        ui.visuals().widgets.noninteractive.bg_stroke,
        egui::StrokeKind::Inside,
    );
    ui.painter().text(
        rect.center(),
        egui::Align2::CENTER_CENTER,
        "3D viewport: editor/src/view3d/ plugs in here",
        egui::FontId::proportional(13.0),
        ui.visuals().weak_text_color(),
    );
}
