//! Shared helpers of the UI tests: a harness over the real editor UI, and waiting for the worker.
#![allow(dead_code)] // reason: each test binary uses a different subset

use egui_kittest::Harness;
use grotto_editor::{Document, EditorApp};
use grotto_graph::{Graph, Node, NodeId, Output};

pub const SIZE: [f32; 2] = [1280.0, 800.0];

/// The real editor UI on `app`, rendered with wgpu (lavapipe without a GPU).
pub fn harness(app: EditorApp) -> Harness<'static, EditorApp> {
    Harness::builder()
        .with_size(SIZE)
        .wgpu()
        .build_ui_state(|ui, app: &mut EditorApp| app.ui(ui), app)
}

/// The same without a renderer (fast: for many steps).
pub fn harness_no_render(app: EditorApp) -> Harness<'static, EditorApp> {
    Harness::builder()
        .with_size(SIZE)
        .build_ui_state(|ui, app: &mut EditorApp| app.ui(ui), app)
}

/// Runs frames until the worker has evaluated the current graph and the UI shows it.
pub fn settle(h: &mut Harness<'_, EditorApp>) {
    for _ in 0..3 {
        h.step();
        let ctx = h.ctx.clone();
        h.state_mut().settle(&ctx);
    }
    // The Scene tab prepares a new intro off the UI thread: wait for it, then show it.
    h.step();
    let ctx = h.ctx.clone();
    h.state_mut().settle(&ctx);
    h.step();
    h.step();
}

/// A perlin node and an unconnected invert node.
pub fn two_nodes() -> (EditorApp, NodeId, NodeId) {
    let mut g = Graph::new();
    g.size = grotto_graph::Size::d2(64, 64);
    let a = g.add(Node::new("perlin").at(0.0, 0.0));
    let b = g.add(Node::new("invert").at(320.0, 40.0));
    g.outputs.push(Output {
        name: "out".into(),
        node: b,
    });
    (EditorApp::new(Document::new(g), None), a, b)
}

/// Fixed times, so snapshots do not depend on how fast this machine was.
pub fn freeze_times(app: &mut EditorApp) {
    for f in app.feedback.nodes.values_mut() {
        if f.seconds.is_some() {
            f.seconds = Some(0.0012);
        }
    }
}

/// Ready for a snapshot: times fixed and the canvas framed again with the nodes' final sizes
/// (their footers show the times, so their widths and the framing depend on them).
pub fn steady(h: &mut Harness<'_, EditorApp>) {
    freeze_times(h.state_mut());
    h.state_mut().canvas.frame_all();
    h.run_steps(4);
}

/// Presses the primary button at `from`, moves to `to` in eight steps and releases there, one
/// frame per event, holding `modifiers` throughout.
pub fn drag(
    h: &mut Harness<'_, EditorApp>,
    from: egui::Pos2,
    to: egui::Pos2,
    modifiers: egui::Modifiers,
) {
    h.hover_at(from);
    h.step();
    h.event(egui::Event::ModifiersChanged(modifiers));
    h.drag_at(from);
    h.step();
    for i in 1..=8 {
        h.hover_at(from + (to - from) * (i as f32 / 8.0));
        h.step();
    }
    h.drop_at(to);
    h.event(egui::Event::ModifiersChanged(egui::Modifiers::NONE));
    h.step();
}

/// Types text into whatever has keyboard focus.
pub fn type_text(h: &mut Harness<'_, EditorApp>, text: &str) {
    h.event(egui::Event::Text(text.into()));
    h.step();
}

/// Picks `menu` → `item`, replaces the path the dialog suggests with `path`, and confirms.
pub fn choose_path(h: &mut Harness<'_, EditorApp>, menu: &str, item: &str, path: &std::path::Path) {
    use egui::{Key, Modifiers};
    use egui_kittest::kittest::Queryable;
    h.get_by_label(menu).click();
    h.step();
    h.get_by_label(item).click();
    h.step();
    h.step();
    assert!(h.state().dialog.is_some(), "{item} opens the path dialog");
    h.key_press_modifiers(Modifiers::COMMAND, Key::A);
    h.step();
    type_text(h, &path.display().to_string());
    h.key_press(Key::Enter);
    h.step();
}

/// Runs a frame, waits for the Scene tab's preparation (an edited intro, or a far seek stepped
/// off the UI thread), and runs a frame that shows it.
pub fn scene_ready(h: &mut Harness<'_, EditorApp>) {
    h.step();
    assert!(
        h.state_mut()
            .scene_tab
            .wait_prepared(std::time::Duration::from_secs(120))
    );
    h.step();
}

/// Scrubs to `t` and waits until the tab shows it.
pub fn show(h: &mut Harness<'_, EditorApp>, t: f32) {
    h.state_mut().scene_tab.time = t;
    scene_ready(h);
    assert_eq!(h.state().scene_tab.frame().time, t);
}
