//! Responsiveness with 500 nodes: the time of one UI frame (layout, canvas with 500 nodes and
//! their thumbnails, inspector, viewer) with egui_kittest, after the worker has evaluated the
//! graph. Not a pass/fail test: it prints the figure that editor/README.md quotes.
//!
//!     cargo test --workspace --test frame_time -- --ignored --nocapture
#![allow(clippy::print_stdout)] // reason: this measurement prints its result

mod common;

use common::*;
use grotto_editor::{Document, EditorApp};
use grotto_graph::{Graph, Node, Output, Size};

/// 500 nodes: 100 chains of perlin → blur → invert → remap → gradient, in a grid.
fn big_graph() -> Graph {
    let mut g = Graph::new();
    g.size = Size::d2(64, 64);
    for chain in 0..100 {
        let x0 = (chain % 10) as f32 * 900.0;
        let y = (chain / 10) as f32 * 160.0;
        let mut prev = None;
        for (k, op) in ["perlin", "blur", "invert", "remap", "gradient"]
            .iter()
            .enumerate()
        {
            let mut n = Node::new(op).at(x0 + k as f32 * 170.0, y);
            if *op == "perlin" {
                n = n.with("seed", chain as f32);
            }
            let id = g.add(n);
            if let Some(p) = prev {
                g.connect(p, id, 0);
            }
            prev = Some(id);
        }
        if let Some(p) = prev {
            g.outputs.push(Output {
                name: format!("out{chain}"),
                node: p,
            });
        }
    }
    g
}

#[test]
#[ignore = "a measurement: run with --ignored --nocapture"]
fn frame_time_with_500_nodes() {
    let g = big_graph();
    assert_eq!(g.nodes.len(), 500);
    let app = EditorApp::new(Document::new(g), None);
    let mut h = harness(app);
    let t = std::time::Instant::now();
    settle(&mut h);
    println!(
        "evaluating 500 nodes at 64x64 on the worker: {:.2} s",
        t.elapsed().as_secs_f64()
    );
    let frames = 60;
    // UI frames: everything egui does for a frame (layout, tessellation), no rendering.
    let t = std::time::Instant::now();
    for _ in 0..frames {
        h.step();
    }
    let ui_ms = t.elapsed().as_secs_f64() * 1e3 / frames as f64;
    // Framed out, every node on screen is drawn small; with the view zoomed in, few are.
    h.state_mut().canvas.frame_all();
    h.step();
    h.step();
    let t = std::time::Instant::now();
    for _ in 0..frames {
        h.step();
    }
    let all_ms = t.elapsed().as_secs_f64() * 1e3 / frames as f64;
    // With rendering (wgpu; lavapipe on a machine without a GPU).
    let renders = 10;
    let t = std::time::Instant::now();
    for _ in 0..renders {
        h.step();
        h.render().unwrap();
    }
    let render_ms = t.elapsed().as_secs_f64() * 1e3 / renders as f64;
    println!("500 nodes, mean UI frame: {ui_ms:.1} ms (as opened), {all_ms:.1} ms (all framed)");
    println!("500 nodes, UI frame + wgpu render: {render_ms:.1} ms");
}

/// From a parameter edit of a texture at the root of the cave scene (the wall's perlin) to the
/// edited scene on screen, at the scene's start and 10 s in (where the simulations are replayed
/// up to the current time): the worker's evaluation (only what the edit changes), then the
/// Scene tab's preparation of the new intro. Prints the figures editor/README.md quotes.
#[test]
#[ignore = "a measurement: run with --ignored --nocapture"]
fn edit_to_scene_frame_in_the_cave() {
    use grotto_editor::ViewTab;
    use grotto_graph::Edit;
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../samples/cave.json");
    let graph = grotto_graph::project::load(&path).unwrap().graph;
    let scene = graph
        .outputs
        .iter()
        .find(|o| o.name == "cave")
        .unwrap()
        .node;
    let perlin = graph
        .nodes
        .iter()
        .find(|(_, n)| n.op == "perlin")
        .map(|(id, _)| *id)
        .unwrap();
    let mut app = EditorApp::new(Document::new(graph), None);
    app.viewed = Some(scene);
    app.tab = ViewTab::Scene;
    let mut h = harness_no_render(app);
    settle(&mut h);
    for (i, t) in [0.0, 10.0].into_iter().enumerate() {
        show(&mut h, t);
        let start = std::time::Instant::now();
        h.state_mut().apply(
            Edit::SetParam {
                node: perlin,
                param: "seed".into(),
                value: Some(grotto_graph::value::ParamValue::Num(50.0 + i as f32)),
            },
            false,
        );
        let ctx = h.ctx.clone();
        h.state_mut().settle(&ctx);
        let evaluated = start.elapsed();
        scene_ready(&mut h);
        let shown = start.elapsed();
        assert!(h.state().scene_tab.error().is_none());
        println!(
            "cave, edit at {t:4.1} s: evaluated in {:.0} ms, new frame on screen after {:.0} ms (preparation {:.0} ms)",
            evaluated.as_secs_f64() * 1e3,
            shown.as_secs_f64() * 1e3,
            h.state().scene_tab.last_prepare_seconds().unwrap_or(0.0) * 1e3
        );
    }
}
