//! The editor driven through its real UI (egui_kittest): adding, connecting, editing, undoing,
//! saving and reopening, and a snapshot of the main window.

mod common;

use common::*;
use egui::{Key, Modifiers};
use egui_kittest::kittest::Queryable;
use grotto_editor::EditorApp;

#[test]
fn add_a_node_through_the_search_menu() {
    let mut h = harness(EditorApp::starter());
    settle(&mut h);
    let before = h.state().doc.graph.nodes.len();
    let centre = h.state().canvas.rect.center();
    h.hover_at(centre);
    h.step();
    h.key_press(Key::Space);
    h.step();
    assert!(h.state().add_popup.is_some(), "Space opens the add menu");
    type_text(&mut h, "perl");
    h.step();
    h.key_press(Key::Enter);
    h.step();
    h.step();
    let g = &h.state().doc.graph;
    assert_eq!(g.nodes.len(), before + 1);
    let (id, node) = g.nodes.iter().next_back().unwrap();
    assert_eq!(node.op, "perlin");
    assert!(h.state().add_popup.is_none());
    // The new node is where the menu opened, and it is being viewed.
    assert_eq!(h.state().viewed, Some(*id));
    let on_screen = h.state().canvas.to_global * egui::pos2(node.pos[0], node.pos[1]);
    assert!((on_screen - centre).length() < 2.0);
    // One undo removes it.
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.step();
    assert_eq!(h.state().doc.graph.nodes.len(), before);
}

#[test]
fn connect_two_nodes_by_dragging_between_pins() {
    let (app, a, b) = two_nodes();
    let mut h = harness(app);
    settle(&mut h);
    assert!(h.state().doc.graph.input_link(b, 0).is_none());
    let from = h.state().canvas.pin_screen_pos(a, true, 0).unwrap();
    let to = h.state().canvas.pin_screen_pos(b, false, 0).unwrap();
    drag(&mut h, from, to, Modifiers::NONE);
    h.step();
    let link = h.state().doc.graph.input_link(b, 0);
    assert_eq!(link.map(|l| l.from), Some(a), "the drag made a link");
    settle(&mut h);
    assert!(h.state().feedback.node(b).unwrap().thumb.is_some());
    // Undo takes the link away again.
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.step();
    assert!(h.state().doc.graph.input_link(b, 0).is_none());
}

#[test]
fn changing_a_parameter_changes_the_thumbnail_and_undo_restores_it() {
    let (app, a, _) = two_nodes();
    let mut h = harness(app);
    settle(&mut h);
    h.state_mut().viewed = Some(a);
    settle(&mut h);
    let original = h.state().doc.graph.clone();
    let thumb = |h: &egui_kittest::Harness<'_, EditorApp>| {
        let v = h.state().feedback.node(a).unwrap().value.clone().unwrap();
        grotto_editor::worker::thumbnail(&v).unwrap()
    };
    let before = thumb(&h);
    // The die button gives the seed a fresh value.
    h.get_by_label("🎲").click();
    h.step();
    assert_ne!(h.state().doc.graph, original);
    settle(&mut h);
    let after = thumb(&h);
    assert_ne!(before, after, "a new seed draws a new texture");
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.step();
    assert_eq!(h.state().doc.graph, original);
    settle(&mut h);
    assert_eq!(thumb(&h), before);
    // Redo brings the change back.
    h.key_press_modifiers(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z);
    h.step();
    assert_ne!(h.state().doc.graph, original);
}

#[test]
fn save_as_then_reopen_through_the_file_dialog() {
    let dir = std::env::temp_dir().join(format!("grotto-ui-save-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("saved.json");
    let mut h = harness(EditorApp::starter());
    settle(&mut h);
    // An edit, so there is something unsaved.
    h.state_mut().duplicate(&[grotto_graph::NodeId(1)]);
    h.step();
    assert!(h.state().doc.is_dirty());
    let edited = h.state().doc.graph.clone();
    choose_path(&mut h, "File", "Save As…", &path);
    assert!(
        path.is_file(),
        "{} {:?} {:?}",
        path.display(),
        h.state().status,
        h.state().dialog
    );
    assert!(!h.state().doc.is_dirty());
    // New, then Open the saved file.
    h.get_by_label("File").click();
    h.step();
    h.get_by_label("New").click();
    h.step();
    assert!(h.state().doc.graph.nodes.is_empty());
    choose_path(&mut h, "File", "Open…", &path);
    assert_eq!(h.state().doc.graph, edited);
    assert_eq!(h.state().recent.first(), Some(&path));
    // A broken file is an error in the status bar, not a crash.
    std::fs::write(dir.join("broken.json"), "{ not json").unwrap();
    h.state_mut().open(dir.join("broken.json"));
    h.step();
    let status = h.state().status.clone().unwrap();
    assert!(
        status.error && status.text.contains("broken.json"),
        "{status:?}"
    );
    assert_eq!(h.state().doc.graph, edited);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn quitting_with_unsaved_changes_asks_first() {
    let mut h = harness(EditorApp::starter());
    settle(&mut h);
    h.state_mut().duplicate(&[grotto_graph::NodeId(1)]);
    h.step();
    h.input_mut()
        .viewports
        .entry(egui::ViewportId::ROOT)
        .or_default()
        .events
        .push(egui::ViewportEvent::Close);
    h.step();
    h.step();
    assert_eq!(h.state().pending, Some(grotto_editor::Pending::Quit));
    h.get_by_label("Cancel").click();
    h.step();
    assert_eq!(h.state().pending, None);
    assert!(h.state().doc.is_dirty());
}

#[test]
fn main_window_snapshot() {
    let mut h = harness(EditorApp::starter());
    settle(&mut h);
    steady(&mut h);
    // The canvas draws nodes that arrive together in id order (canvas.rs, `order_new_nodes`), so
    // the picture no longer depends on a hash seed; what is left is anti-aliasing (the default
    // per-pixel threshold) and lavapipe's differences between CPUs (a few pixels, as in the 3D
    // tests). It was 1500 pixels at threshold 1.5 for the draw-order flake.
    h.snapshot_options(
        "main_window",
        &egui_kittest::SnapshotOptions::new().max_failed_pixels(8),
    );
}

#[test]
fn export_png_exr_bytecode_and_c_header_through_the_menu() {
    let dir = std::env::temp_dir().join(format!("grotto-ui-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut h = harness(EditorApp::starter());
    settle(&mut h);
    for (item, name) in [
        ("PNG of the selected node…", "rock.png"),
        ("EXR of the selected node…", "rock.exr"),
        ("Bytecode of the graph…", "rock.gbc"),
        ("C header of the graph…", "rock.h"),
    ] {
        let path = dir.join(name);
        choose_path(&mut h, "Export", item, &path);
        h.state_mut().finish_export();
        let status = h.state().status.clone().unwrap();
        assert!(!status.error, "{status:?}");
        assert!(path.is_file(), "{status:?}");
    }
    // The PNG is the viewed node (the albedo output) at full size, read back by the png crate.
    let png = image::open(dir.join("rock.png")).unwrap();
    assert_eq!((png.width(), png.height()), (256, 256));
    let exr = std::fs::read(dir.join("rock.exr")).unwrap();
    assert_eq!(&exr[..4], &[0x76, 0x2f, 0x31, 0x01], "OpenEXR magic");
    // The bytecode is what the command line compiles: the graph's program, which runs.
    let gbc = std::fs::read(dir.join("rock.gbc")).unwrap();
    let compiled = grotto_graph::compile(&h.state().doc.graph).unwrap();
    assert_eq!(gbc, compiled.bytes);
    let header = std::fs::read_to_string(dir.join("rock.h")).unwrap();
    assert!(
        header.contains("static const unsigned char rock[ROCK_SIZE]"),
        "{header}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn ctrl_dragging_a_wire_off_an_input_disconnects_it() {
    let (mut app, a, b) = two_nodes();
    app.doc.graph.connect(a, b, 0);
    let mut h = harness(app);
    settle(&mut h);
    assert!(h.state().doc.graph.input_link(b, 0).is_some());
    let from = h.state().canvas.pin_screen_pos(b, false, 0).unwrap();
    let away = from + egui::vec2(-40.0, 220.0);
    drag(&mut h, from, away, Modifiers::COMMAND);
    h.key_press(Key::Escape);
    h.step();
    h.step();
    assert!(
        h.state().doc.graph.input_link(b, 0).is_none(),
        "the taken wire is gone from the graph, not only from the canvas"
    );
    // One undo brings it back.
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.step();
    h.step();
    assert_eq!(
        h.state().doc.graph.input_link(b, 0).map(|l| l.from),
        Some(a)
    );
}

#[test]
fn dragging_a_gradient_handle_moves_its_stop_in_codec_steps() {
    let mut h = harness(EditorApp::starter());
    settle(&mut h);
    let id = h.state().viewed.unwrap();
    assert_eq!(h.state().doc.graph.nodes[&id].op, "gradient");
    let stops = |h: &egui_kittest::Harness<'_, EditorApp>| match h.state().doc.graph.nodes[&id]
        .params
        .get("stops")
    {
        Some(grotto_graph::ParamValue::Stops(s)) => s.clone(),
        other => panic!("{other:?}"),
    };
    let before = stops(&h);
    let original = h.state().doc.graph.clone();
    let bar = h.get_by_label("Gradient stops").rect();
    let x = |t: f32| bar.left() + t * bar.width();
    let y = bar.top() + 18.0; // on the handles, below the 14-point bar
    let from = egui::pos2(x(before[1].at), y);
    let to = egui::pos2(x(0.5), y);
    drag(&mut h, from, to, Modifiers::NONE);
    let after = stops(&h);
    assert_eq!(after.len(), before.len());
    assert_eq!(
        after[1].at,
        128.0 / 255.0,
        "snapped to the codec's 1/255 steps"
    );
    assert_eq!(after[0], before[0]);
    assert_eq!(after[2], before[2]);
    // The whole drag is one undo step.
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.step();
    assert_eq!(h.state().doc.graph, original);
}
