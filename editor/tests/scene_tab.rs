//! The Scene tab inside the real editor: a sample scene played, paused, scrubbed and edited
//! while it plays, rendered headless (kittest + wgpu on lavapipe).

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test code; a failure is a test failure

mod common;

use common::*;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use grotto_editor::{Document, EditorApp, ViewTab};
use grotto_graph::{Edit, Graph, NodeId};

fn load(sample: &str) -> Graph {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../samples")
        .join(sample);
    grotto_graph::project::load(&path).unwrap().graph
}

/// The editor on `sample`, viewing its output `output` in the Scene tab, with the renderer.
fn editor_on(sample: &str, output: &str) -> Harness<'static, EditorApp> {
    let graph = load(sample);
    let render_state = egui_kittest::wgpu::create_render_state(
        grotto_editor::view3d::wgpu_setup(),
        egui_wgpu::RendererOptions::PREDICTABLE,
    );
    let mut app = EditorApp::new(Document::new(graph), None);
    app.mesh_tab.attach(&render_state);
    app.scene_tab.attach(&render_state);
    let viewed = app
        .doc
        .graph
        .outputs
        .iter()
        .find(|o| o.name == output)
        .unwrap()
        .node;
    app.viewed = Some(viewed);
    app.tab = ViewTab::Scene;
    let mut h = Harness::builder()
        .with_size(SIZE)
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(
            render_state,
        ))
        .build_ui_state(|ui, app: &mut EditorApp| app.ui(ui), app);
    settle(&mut h);
    h
}

/// The frame the runtime gives at `t` for the compiled project: the path the player takes
/// (bytecode → executor → intro), not the editor's evaluator.
fn player_frame(graph: &Graph, t: f32) -> grotto_runtime::Frame {
    let compiled = grotto_graph::compile(graph).unwrap();
    let outputs = grotto_runtime::Executor::new()
        .run(&compiled.program)
        .unwrap();
    let mut intro = grotto_runtime::Intro::new(&outputs).unwrap();
    intro.frame(t)
}

/// The Scene tab's picture, as RGBA pixels of the panel's viewer area.
fn picture(h: &mut Harness<'_, EditorApp>) -> Vec<u8> {
    let img = h.render().unwrap();
    let mut px = Vec::new();
    for y in 140..330 {
        for x in 910..1270 {
            px.extend_from_slice(&img.get_pixel(x, y).0);
        }
    }
    px
}

#[test]
fn play_advances_pause_stops_and_scrubbing_shows_the_players_frame() {
    let mut h = editor_on("seaside.json", "seaside");
    let tab = &h.state().scene_tab;
    assert!(tab.error().is_none(), "{:?}", tab.error());
    assert_eq!(tab.duration(), 16.0, "the seaside scene lasts 16 s");
    // It opens where its one-second fade from black has cleared, not on black.
    assert!(tab.time > 0.9 && tab.time <= 1.01, "opened at {}", tab.time);
    assert!(tab.frame().fade <= 0.02, "fade {}", tab.frame().fade);

    h.get_by_label("▶ Play").click();
    for _ in 0..10 {
        h.step();
    }
    let t = h.state().scene_tab.time;
    assert!(h.state().scene_tab.playing && t > 0.0, "playing: t = {t}");

    h.get_by_label("⏸ Pause").click();
    h.step();
    let paused = h.state().scene_tab.time;
    for _ in 0..10 {
        h.step();
    }
    assert_eq!(h.state().scene_tab.time, paused, "paused time moved");

    // Scrub to 9.5 s: the tab shows the frame the player computes for that time.
    h.state_mut().scene_tab.time = 9.5;
    h.step();
    h.step();
    let shown = h.state().scene_tab.frame().clone();
    let expected = player_frame(&h.state().doc.graph, 9.5);
    assert_eq!(shown.time, expected.time);
    assert_eq!(shown.camera, expected.camera, "camera at 9.5 s");
    assert_eq!(shown.objects.len(), expected.objects.len());
    // And a picture: the viewer area is not the panel's background.
    if let Ok(path) = std::env::var("GROTTO_SCENE_TAB_PNG") {
        h.render().unwrap().save(path).unwrap();
    }
    let px = picture(&mut h);
    let distinct: std::collections::BTreeSet<[u8; 3]> =
        px.chunks_exact(4).map(|p| [p[0], p[1], p[2]]).collect();
    assert!(
        distinct.len() > 200,
        "{} colours in the picture",
        distinct.len()
    );
}

#[test]
fn editing_while_playing_keeps_the_time_and_changes_the_picture() {
    let mut h = editor_on("seaside.json", "seaside");
    h.state_mut().scene_tab.time = 6.0;
    h.step();
    h.step();
    let before = picture(&mut h);
    h.state_mut().scene_tab.playing = true;
    // The hills' material: a brighter, redder altitude gradient.
    let material: NodeId = h
        .state()
        .doc
        .graph
        .nodes
        .iter()
        .find(|(_, n)| n.op == "terrain_material")
        .map(|(id, _)| *id)
        .unwrap();
    let def = grotto_graph::registry()
        .get("terrain_material")
        .unwrap()
        .param("altitude")
        .unwrap()
        .def;
    let stops = grotto_graph::value::ParamValue::from_json_text(
        Some(def),
        r##"[{"at": 0.0, "color": "#ff2020ff"}, {"at": 1.0, "color": "#ffe0e0ff"}]"##,
    )
    .unwrap();
    h.state_mut().apply(
        Edit::SetParam {
            node: material,
            param: "altitude".into(),
            value: Some(stops),
        },
        false,
    );
    settle(&mut h);
    let tab = &h.state().scene_tab;
    assert!(tab.time >= 6.0, "the edit reset the time to {}", tab.time);
    assert!(tab.error().is_none(), "{:?}", tab.error());
    h.state_mut().scene_tab.playing = false;
    h.state_mut().scene_tab.time = 6.0;
    h.step();
    h.step();
    let after = picture(&mut h);
    let changed = before
        .chunks_exact(4)
        .zip(after.chunks_exact(4))
        .filter(|(a, b)| (0..3).any(|c| a[c].abs_diff(b[c]) > 24))
        .count();
    assert!(
        changed > before.len() / 4 / 20,
        "only {changed} pixels changed after recolouring the hills"
    );
}

#[test]
fn a_texture_node_is_not_playable_and_says_so() {
    let graph = load("rock.json");
    let mut app = EditorApp::new(Document::new(graph), None);
    app.viewed = app.doc.graph.outputs.first().map(|o| o.node);
    app.tab = ViewTab::Scene;
    let mut h = harness_no_render(app);
    settle(&mut h);
    h.get_by_label("Select a scene or timeline node to play it.");
    assert_eq!(h.state().scene_tab.duration(), 0.0);
}

#[test]
fn play_in_the_player_saves_first_and_says_what_is_missing() {
    // Never saved: a Save As dialog opens and nothing starts.
    let mut app = EditorApp::new(Document::new(load("rock.json")), None);
    app.play_in_player();
    assert!(app.dialog.is_some(), "no Save As dialog");
    assert!(app.player.is_none());
    assert!(app.status.as_ref().is_some_and(|s| s.error));

    // Saved: the player is started on the file with --watch, or the status says how to build
    // it (in this test the player may not be beside the test binary or on PATH).
    let dir = std::env::temp_dir().join(format!("grotto-play-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("rock.json");
    let mut doc = Document::new(load("rock.json"));
    doc.path = Some(path.clone());
    let mut app = EditorApp::new(doc, None);
    app.play_in_player();
    assert!(path.is_file(), "the project was not saved before playing");
    let status = app.status.as_ref().unwrap();
    match &mut app.player {
        Some(child) => {
            assert!(status.text.starts_with("Playing"), "{}", status.text);
            let _ = child.kill();
            let _ = child.wait();
        }
        None => assert!(
            status.error
                && status
                    .text
                    .contains("cargo build --release -p grotto-player"),
            "{}",
            status.text
        ),
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn add_key_from_this_view_then_undo_restores_the_path() {
    let mut h = editor_on("seaside.json", "seaside");
    let scene = h.state().viewed.unwrap();
    let (_, before) =
        grotto_editor::scene_tab::camera_path_of(&h.state().doc.graph, scene).unwrap();
    h.state_mut().scene_tab.time = 7.25;
    h.step();
    h.step();
    // A free camera somewhere else, looking down the beach.
    h.get_by_label("Free camera").click();
    h.step();
    let view = {
        let tab = &mut h.state_mut().scene_tab;
        let v = tab.free.as_mut().unwrap();
        v.position = [3.0, 4.0, 20.0];
        v.forward = [0.0, -0.2, -1.0];
        *v
    };
    h.step();
    // The path is untouched by the free camera.
    assert_eq!(
        grotto_editor::scene_tab::camera_path_of(&h.state().doc.graph, scene)
            .unwrap()
            .1,
        before
    );
    h.get_by_label("Add key from this view").click();
    h.step();
    settle(&mut h);
    let after = grotto_editor::scene_tab::camera_path_of(&h.state().doc.graph, scene)
        .unwrap()
        .1;
    assert_eq!(after.len(), before.len() + 1, "one key more");
    let added = after
        .iter()
        .find(|k| (k.time - 7.25).abs() < 0.01)
        .expect("a key at the current scene time");
    for c in 0..3 {
        assert!(
            (added.position[c] - view.position[c]).abs() < 0.05,
            "{added:?}"
        );
    }
    // The path now passes through the new key: without the free camera, the frame at 7.25 s
    // looks from there.
    h.get_by_label("Free camera").click();
    h.step();
    h.step();
    let p = h.state().scene_tab.frame().camera.view.position;
    assert!(
        (p[0] - 3.0).abs() < 0.1 && (p[2] - 20.0).abs() < 0.1,
        "{p:?}"
    );
    // Undo gives the old path back.
    h.state_mut().undo();
    settle(&mut h);
    assert_eq!(
        grotto_editor::scene_tab::camera_path_of(&h.state().doc.graph, scene)
            .unwrap()
            .1,
        before
    );
}

#[test]
fn keys_are_added_in_time_order_and_moved_to_the_nearest() {
    use grotto_editor::scene_tab::with_key;
    use grotto_runtime::scene::Key;
    let k = |t: f32, x: f32| Key {
        time: t,
        position: [x, 0.0, 0.0],
        view: [0.0, 0.0, -1.0],
        up: [0.0, 1.0, 0.0],
        fov: 60.0,
    };
    let keys = [k(0.0, 0.0), k(4.0, 1.0), k(8.0, 2.0)];
    let added = with_key(&keys, k(5.0, 9.0), false);
    assert_eq!(
        added.iter().map(|k| k.time).collect::<Vec<_>>(),
        [0.0, 4.0, 5.0, 8.0]
    );
    let replaced = with_key(&keys, k(4.001, 9.0), false);
    assert_eq!(replaced.len(), 3);
    assert_eq!(replaced[1].position[0], 9.0);
    let moved = with_key(&keys, k(6.5, 9.0), true);
    assert_eq!(moved.len(), 3);
    assert_eq!((moved[2].time, moved[2].position[0]), (8.0, 9.0));
    assert_eq!(with_key(&[], k(1.0, 1.0), true).len(), 1);
}

#[test]
fn the_free_camera_shows_the_camera_path_over_the_scene() {
    let mut h = editor_on("seaside.json", "seaside");
    h.state_mut().scene_tab.time = 8.0;
    h.step();
    assert_eq!(
        h.state().scene_tab.overlay_segments(),
        0,
        "path shown without the free camera"
    );
    h.get_by_label("Free camera").click();
    h.step();
    {
        let v = h.state_mut().scene_tab.free.as_mut().unwrap();
        v.position = [0.0, 30.0, 60.0];
        v.forward = [0.0, -0.45, -1.0];
    }
    h.step();
    h.step();
    // 16 s at 20 samples a second, three lines a cross for each key and for the camera now.
    let keys =
        grotto_editor::scene_tab::camera_path_of(&h.state().doc.graph, h.state().viewed.unwrap())
            .unwrap()
            .1
            .len();
    assert_eq!(h.state().scene_tab.overlay_segments(), 320 + 3 * (keys + 1));
    if let Ok(path) = std::env::var("GROTTO_SCENE_TAB_PNG") {
        h.render().unwrap().save(path).unwrap();
    }
}

/// The cave's perlin at the root of its wall texture (seed 43).
fn cave_wall_perlin(graph: &Graph) -> NodeId {
    graph
        .nodes
        .iter()
        .find(|(_, n)| n.op == "perlin")
        .map(|(id, _)| *id)
        .unwrap()
}

#[test]
fn an_edit_is_prepared_off_the_ui_thread_while_the_last_intro_plays() {
    let mut h = editor_on("cave.json", "cave");
    assert!(h.state().scene_tab.error().is_none());
    show(&mut h, 8.0);
    let before = h.state().scene_tab.frame().clone();
    assert_eq!(before.time, 8.0);
    assert_eq!(before.scene, Some(0));

    // A new seed for the wall texture: the worker re-evaluates it, then the tab rebuilds the
    // intro and replays the cave's particles, lianas and carpets to 8 s on its own thread.
    let perlin = cave_wall_perlin(&h.state().doc.graph);
    h.state_mut().apply(
        Edit::SetParam {
            node: perlin,
            param: "seed".into(),
            value: Some(grotto_graph::value::ParamValue::Num(44.0)),
        },
        false,
    );
    let ctx = h.ctx.clone();
    h.state_mut().settle(&ctx);
    h.step();
    let tab = &h.state().scene_tab;
    assert!(
        tab.is_preparing(),
        "replaying 8 s of the cave's simulation finished within one UI frame"
    );
    // Meanwhile the last good intro is on screen, at the same time.
    assert_eq!(tab.frame().time, 8.0);
    assert_eq!(tab.frame().camera, before.camera);
    assert_eq!(tab.frame().particles.len(), before.particles.len());

    assert!(
        h.state_mut()
            .scene_tab
            .wait_prepared(std::time::Duration::from_secs(120))
    );
    h.step();
    let tab = &h.state().scene_tab;
    assert!(tab.error().is_none(), "{:?}", tab.error());
    assert_eq!(tab.time, 8.0, "the edit moved the time");
    assert!(tab.last_prepare_seconds().is_some());
    // The new intro is the edited program's: its frame at 8 s is the player's.
    let expected = player_frame(&h.state().doc.graph, 8.0);
    assert_eq!(tab.frame().camera, expected.camera);
    assert_eq!(tab.frame().particles.len(), expected.particles.len());
}

/// What `grotto-player PROJECT --frames DIR --fps 1 --from t --to t --size WxH` writes for `graph`
/// at `t`: the player's own headless path (compile, run the bytecode, draw), as RGBA8.
fn player_picture(graph: &Graph, t: f32, size: [u32; 2]) -> Vec<u8> {
    let dir = std::env::temp_dir().join(format!("grotto-scene-tab-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let project = dir.join("scene.json");
    grotto_graph::project::save(graph, &project).unwrap();
    let frames = dir.join("frames");
    let args = grotto_player::args::Args::parse(
        [
            project.display().to_string(),
            "--frames".into(),
            frames.display().to_string(),
            "--fps".into(),
            "1".into(),
            "--from".into(),
            t.to_string(),
            "--to".into(),
            t.to_string(),
            "--size".into(),
            format!("{}x{}", size[0], size[1]),
        ]
        .map(std::ffi::OsString::from),
    )
    .unwrap();
    let (written, _) = grotto_player::headless::run(&args, &frames).unwrap();
    assert_eq!(written, 1);
    let png = std::fs::read_dir(&frames)
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let img = image::open(&png).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (size[0], size[1]));
    let _ = std::fs::remove_dir_all(&dir);
    img.into_raw()
}

#[test]
fn the_scene_tab_shows_the_players_picture_for_the_same_time() {
    // A still scene, and one with simulations (the cave's particles, lianas, carpets, moisture).
    for (sample, output, t) in [("seaside.json", "seaside", 9.5), ("cave.json", "cave", 8.0)] {
        let mut h = editor_on(sample, output);
        show(&mut h, t);
        h.render().unwrap();
        let (size, shown) = h.state().scene_tab.read_picture().unwrap();
        assert!(size[0] > 200 && size[1] > 100, "{size:?}");
        let expected = player_picture(&h.state().doc.graph, t, size);
        let diff: Vec<u32> = shown
            .chunks_exact(4)
            .zip(expected.chunks_exact(4))
            .map(|(a, b)| {
                (0..3)
                    .map(|c| u32::from(a[c].abs_diff(b[c])))
                    .max()
                    .unwrap()
            })
            .collect();
        let mean = diff.iter().sum::<u32>() as f64 / diff.len() as f64;
        let off = diff.iter().filter(|d| **d > 8).count();
        if std::env::var_os("GROTTO_SCENE_TAB_PNG").is_some() {
            let save = |name: &str, px: &[u8]| {
                image::RgbaImage::from_raw(size[0], size[1], px.to_vec())
                    .unwrap()
                    .save(std::env::temp_dir().join(format!("{output}-{name}")))
                    .unwrap();
            };
            save("scene-tab.png", &shown);
            save("player.png", &expected);
        }
        // The same renderer on the same program: equal but for rounding at edges.
        assert!(
            mean < 1.0 && off * 200 < diff.len(),
            "{sample} at {t} s: mean difference {mean:.2} levels, {off} of {} pixels off by more than 8",
            diff.len()
        );
    }
}

#[test]
fn scrubbing_far_into_a_simulated_scene_steps_it_off_the_ui_thread() {
    let mut h = editor_on("cave.json", "cave");
    let opened = h.state().scene_tab.frame().time;
    assert!(opened < 1.5, "opened at {opened}");
    // 12 s of the cave's particles, lianas and carpets: replayed on the scene thread.
    h.state_mut().scene_tab.time = 12.0;
    h.step();
    let tab = &h.state().scene_tab;
    assert!(tab.is_preparing(), "the seek ran on the UI thread");
    assert_eq!(
        tab.frame().time,
        opened,
        "the last frame stays while the seek runs"
    );
    // The controls stay up meanwhile.
    h.get_by_label("▶ Play");
    assert!(
        h.state_mut()
            .scene_tab
            .wait_prepared(std::time::Duration::from_secs(120))
    );
    h.step();
    let shown = h.state().scene_tab.frame().clone();
    let expected = player_frame(&h.state().doc.graph, 12.0);
    assert_eq!(shown.time, 12.0);
    assert_eq!(shown.camera, expected.camera);
    assert_eq!(
        shown.particles, expected.particles,
        "the simulation at 12 s"
    );
    // A small step (playing) is computed at once.
    h.state_mut().scene_tab.time = 12.2;
    h.step();
    assert!(!h.state().scene_tab.is_preparing());
    assert_eq!(h.state().scene_tab.frame().time, 12.2);
}

#[test]
fn viewing_a_scene_from_the_2d_tab_opens_the_scene_tab_once() {
    let mut h = editor_on("seaside.json", "seaside");
    h.state_mut().tab = ViewTab::TwoD;
    // A new node to view: the scene node again counts only once, so view the hills, then it.
    let hills = h
        .state()
        .doc
        .graph
        .nodes
        .iter()
        .find(|(_, n)| n.op == "terrain")
        .map(|(id, _)| *id)
        .unwrap();
    h.state_mut().viewed = Some(hills);
    h.run_steps(2);
    assert_eq!(h.state().tab, ViewTab::ThreeD, "a mesh opens the 3D tab");
    h.state_mut().tab = ViewTab::TwoD;
    h.run_steps(2);
    assert_eq!(h.state().tab, ViewTab::TwoD, "choosing 2D again is kept");
    let scene = h.state().doc.graph.outputs[0].node;
    h.state_mut().viewed = Some(scene);
    h.run_steps(2);
    assert_eq!(h.state().tab, ViewTab::Scene, "a scene opens the Scene tab");
}
