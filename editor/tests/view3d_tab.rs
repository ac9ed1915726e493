//! The 3D tab inside the real editor: a sample's mesh output and a height map shown by the 3D
//! view with the graph's own texture applied, rendered headless (kittest + wgpu on lavapipe).

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test code; a failure is a test failure

mod common;

use common::*;
use egui_kittest::kittest::Queryable;
use egui_kittest::{Harness, SnapshotOptions};
use grotto_editor::{Document, EditorApp, ViewTab};
use grotto_graph::NodeId;

/// The editor on a sample, with the 3D view attached to the harness's wgpu device.
fn editor_on(sample: &str) -> Harness<'static, EditorApp> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../samples")
        .join(sample);
    let graph = grotto_graph::project::load(&path).unwrap().graph;
    let render_state = egui_kittest::wgpu::create_render_state(
        grotto_editor::view3d::wgpu_setup(),
        egui_wgpu::RendererOptions::PREDICTABLE,
    );
    let mut app = EditorApp::new(Document::new(graph), None);
    app.mesh_tab.attach(&render_state);
    let mut h = Harness::builder()
        .with_size(SIZE)
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(
            render_state,
        ))
        .build_ui_state(|ui, app: &mut EditorApp| app.ui(ui), app);
    settle(&mut h);
    h
}

fn output(h: &Harness<'_, EditorApp>, name: &str) -> NodeId {
    h.state()
        .doc
        .graph
        .outputs
        .iter()
        .find(|o| o.name == name)
        .unwrap()
        .node
}

/// Share of pixels in the right-hand viewer area that differ from the panel background.
fn lit_share(img: &image::RgbaImage) -> f32 {
    let (x0, x1, y0, y1) = (900, 1260, 120, 380);
    let bg = img.get_pixel(x1 - 4, y1 - 4).0;
    let mut lit = 0;
    for y in y0..y1 {
        for x in x0..x1 {
            let p = img.get_pixel(x, y).0;
            if (0..3).any(|c| p[c].abs_diff(bg[c]) > 24) {
                lit += 1;
            }
        }
    }
    lit as f32 / ((x1 - x0) * (y1 - y0)) as f32
}

#[test]
fn a_mesh_output_shows_in_the_3d_tab_with_a_texture_of_the_graph() {
    let mut h = editor_on("mountains_height.json");
    let terrain = output(&h, "terrain");
    let height = output(&h, "height");
    h.state_mut().viewed = Some(terrain);
    h.state_mut().tab = ViewTab::ThreeD;
    settle(&mut h);
    let tris = h
        .state()
        .feedback
        .node(terrain)
        .unwrap()
        .value
        .as_ref()
        .unwrap()
        .mesh()
        .unwrap()
        .triangle_count();
    let view = h.state().mesh_tab.view().unwrap();
    assert_eq!(
        view.triangle_count(),
        tris,
        "the viewer shows the evaluated mesh"
    );
    assert!(view.error().is_none(), "{:?}", view.error());
    let plain = h.render().unwrap();
    let share = lit_share(&plain);
    assert!(
        share > 0.08,
        "the terrain covers part of the viewport ({share})"
    );

    h.state_mut().mesh_tab.texture_node = Some(height);
    h.step();
    h.step();
    let textured = h.render().unwrap();
    let changed = plain
        .pixels()
        .zip(textured.pixels())
        .filter(|(a, b)| a != b)
        .count();
    assert!(
        changed > 5000,
        "the texture changes the shading ({changed} pixels)"
    );
    steady(&mut h);
    // The viewer panel only: the node canvas beside it is the main window snapshot's (ui.rs),
    // and its stacked nodes are what once made this snapshot allow 400 differing pixels. The
    // 3D view itself renders the same pixels run after run; the tolerance is for lavapipe on
    // other CPUs, as in view3d.rs.
    let panel = image::imageops::crop_imm(&h.render().unwrap(), 886, 32, 386, 738).to_image();
    egui_kittest::image_snapshot_options(
        &panel,
        "view3d_tab_terrain",
        &SnapshotOptions::new().max_failed_pixels(8),
    );
}

#[test]
fn a_2d_field_shows_as_a_height_map_and_a_volume_is_refused() {
    let mut h = editor_on("mountains_height.json");
    let height = output(&h, "height");
    h.state_mut().viewed = Some(height);
    h.state_mut().tab = ViewTab::ThreeD;
    settle(&mut h);
    assert!(h.state().mesh_tab.view().unwrap().triangle_count() > 1000);

    let mut h = editor_on("caustics_3d.json");
    let first = h.state().doc.graph.outputs[0].node;
    h.state_mut().viewed = Some(first);
    h.state_mut().tab = ViewTab::ThreeD;
    settle(&mut h);
    assert_eq!(h.state().mesh_tab.view().unwrap().triangle_count(), 0);
    assert!(
        lit_share(&h.render().unwrap()) < 0.05,
        "nothing drawn for a 3D field"
    );
}

#[test]
fn a_viewed_mesh_exports_as_gltf_through_the_menu() {
    let dir = std::env::temp_dir().join(format!("grotto-ui-gltf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut h = editor_on("mountains_height.json");
    let terrain = output(&h, "terrain");
    h.state_mut().viewed = Some(terrain);
    settle(&mut h);
    let path = dir.join("terrain.gltf");
    choose_path(&mut h, "Export", "glTF of the selected mesh…", &path);
    h.state_mut().finish_export();
    let status = h.state().status.clone().unwrap();
    assert!(!status.error, "{status:?}");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(doc["asset"]["version"], "2.0");
    let bin = std::fs::metadata(dir.join("terrain.bin")).unwrap().len();
    assert_eq!(doc["buffers"][0]["byteLength"], bin);
    // Full size, as the command line renders it: 256² samples → 2·255² triangles.
    let indices = doc["meshes"][0]["primitives"][0]["indices"]
        .as_u64()
        .unwrap() as usize;
    assert_eq!(doc["accessors"][indices]["count"], 3 * 2 * 255 * 255);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The seaside's hills in the 3D tab carry the scene's camera path, mapped into the mesh's own
/// coordinates through the inverse of the object's placement (scale 64 at (−32, −1.2, −32)).
#[test]
fn a_mesh_a_scene_places_shows_that_scenes_camera_path() {
    let mut h = editor_on("seaside.json");
    let graph = &h.state().doc.graph;
    let hills = graph
        .nodes
        .iter()
        .find(|(_, n)| n.op == "terrain" && n.params.contains_key("scale"))
        .map(|(id, _)| *id)
        .unwrap();
    let scene = output(&h, "seaside");
    let (_, keys) = grotto_editor::scene_tab::camera_path_of(graph, scene).unwrap();
    h.state_mut().viewed = Some(hills);
    h.state_mut().tab = ViewTab::ThreeD;
    settle(&mut h);
    h.run_steps(2);
    let view = h.state().mesh_tab.view().unwrap();
    assert_eq!(view.paths().len(), 1, "one scene places the hills");
    let path = &view.paths()[0];
    assert_eq!(path.keys.len(), keys.len());
    for (local, key) in path.keys.iter().zip(&keys) {
        for axis in 0..3 {
            let offset = [-32.0, -1.2, -32.0][axis];
            let expected = (key.position[axis] - offset) / 64.0;
            assert!(
                (local[axis] - expected).abs() < 1e-4,
                "key {key:?} in mesh coordinates: {local:?}"
            );
        }
    }
    assert!(view.overlay_segments() > path.points.len() - 1);
    if let Ok(out) = std::env::var("GROTTO_PATH3D_PNG") {
        h.render().unwrap().save(out).unwrap();
    }
    // Switched off, no line is drawn; the sea (a mesh of its own, no path of its own) has none.
    h.get_by_label("Show camera path").click();
    h.run_steps(2);
    assert_eq!(h.state().mesh_tab.view().unwrap().overlay_segments(), 0);
}
