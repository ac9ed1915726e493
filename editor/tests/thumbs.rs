//! Rendered thumbnails (`thumbs.rs`): meshes, cube maps, materials, objects, scenes and
//! timelines drawn by grotto-render on the thumbnail thread, checked by their pixels, and on the
//! canvas of a sample scene.

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test code; a failure is a test failure

mod common;

use std::sync::Arc;
use std::time::Duration;

use common::*;
use grotto_editor::thumbs::{Done, Thumbnailer, is_rendered};
use grotto_editor::view3d::{BACKGROUND, uv_sphere, wgpu_setup};
use grotto_editor::{Document, EditorApp};
use grotto_graph::NodeId;
use grotto_runtime::field::{Field, Shape};
use grotto_runtime::scene::{Material, Surface};
use grotto_runtime::{Kind, Value};

fn render_state() -> egui_wgpu::RenderState {
    egui_kittest::wgpu::create_render_state(wgpu_setup(), egui_wgpu::RendererOptions::PREDICTABLE)
}

/// Draws `value` as node 1's thumbnail and waits for it.
fn draw(thumbs: &mut Thumbnailer, value: Value) -> Done {
    let value = Arc::new(value);
    thumbs.ask(NodeId(1), &value);
    assert!(thumbs.wait_idle(Duration::from_secs(120)));
    let mut done = thumbs.drain();
    assert_eq!(done.len(), 1);
    let d = done.pop().unwrap();
    assert!(Arc::ptr_eq(&d.value, &value));
    d
}

fn pixel(d: &Done, x: u32, y: u32) -> [u8; 3] {
    let p = d.picture.as_ref().unwrap();
    let i = ((y * p.width + x) * 4) as usize;
    [p.pixels[i], p.pixels[i + 1], p.pixels[i + 2]]
}

#[test]
fn meshes_materials_and_cube_maps_are_drawn() {
    let rs = render_state();
    let mut thumbs = Thumbnailer::start(&rs).unwrap();

    // A sphere: framed in the middle, grey and lit, with the 3D view's background around it.
    let sphere = draw(&mut thumbs, Value::Mesh(uv_sphere(16, 32)));
    let p = sphere.picture.as_ref().unwrap();
    assert_eq!((p.width, p.height), (96, 96));
    let bg = BACKGROUND.map(|c| (c * 255.0).round() as u8);
    for c in pixel(&sphere, 1, 1).iter().zip(bg) {
        assert!(
            c.0.abs_diff(c.1) <= 2,
            "corner {:?}, background {bg:?}",
            pixel(&sphere, 1, 1)
        );
    }
    let centre = pixel(&sphere, 48, 48);
    assert!(
        centre[0] > 60 && centre[0].abs_diff(centre[2]) < 20,
        "centre {centre:?}"
    );

    // A red material on the sphere.
    let red = Material::Triplanar(Surface {
        albedo: None,
        normal: None,
        colour: [0.8, 0.05, 0.05, 1.0],
        scale: 1.0,
        bump: 0.0,
        specular: 0.0,
        sharpness: 4.0,
    });
    let ball = draw(&mut thumbs, Value::Material(red));
    let c = pixel(&ball, 48, 48);
    assert!(c[0] > 2 * c[1].max(c[2]) && c[0] > 60, "centre {c:?}");
    let corner = pixel(&ball, 1, 1);
    assert!(
        corner[0] < 40,
        "the ball fills the picture: corner {corner:?}"
    );

    // A cube map whose faces are pure blue: the sky is blue everywhere, 16:9.
    let n = 8;
    let mut data = Vec::new();
    for _ in 0..n * n * 6 {
        data.extend_from_slice(&[0.0, 0.0, 1.0, 1.0]);
    }
    let cube = Field::from_vec(Shape::new(3, [n, n, 6], 4), data).unwrap();
    let sky = draw(&mut thumbs, Value::Cube(cube));
    let p = sky.picture.as_ref().unwrap();
    assert_eq!((p.width, p.height), (96, 54));
    for (x, y) in [(0, 0), (48, 27), (95, 53)] {
        let c = pixel(&sky, x, y);
        assert!(
            c[2] > 200 && c[0] < 30 && c[1] < 30,
            "sky at ({x}, {y}): {c:?}"
        );
    }

    // What cannot be drawn says why and draws nothing.
    let field = Value::Field(Field::from_vec(Shape::d2(2, 2, 1), vec![0.5; 4]).unwrap());
    assert!(!is_rendered(&field));
}

#[test]
fn the_seaside_canvas_shows_a_rendered_thumbnail_for_every_scene_part() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../samples/seaside.json");
    let graph = grotto_graph::project::load(&path).unwrap().graph;
    let rs = render_state();
    let mut app = EditorApp::new(Document::new(graph), None);
    app.attach(&rs);
    let mut h = egui_kittest::Harness::builder()
        .with_size(SIZE)
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(rs))
        .build_ui_state(|ui, app: &mut EditorApp| app.ui(ui), app);
    settle(&mut h);
    let app = h.state();
    let mut kinds = std::collections::BTreeSet::new();
    for (id, f) in &app.feedback.nodes {
        let Some(v) = &f.value else { continue };
        if is_rendered(v) {
            assert!(
                f.thumb.is_some(),
                "node {id} ({:?}) has no thumbnail",
                v.kind()
            );
            kinds.insert(format!("{:?}", v.kind()));
        }
    }
    for k in [
        Kind::Mesh,
        Kind::Cube,
        Kind::Material,
        Kind::Object,
        Kind::Scene,
    ] {
        assert!(
            kinds.contains(&format!("{k:?}")),
            "no {k:?} node: {kinds:?}"
        );
    }
    if let Ok(out) = std::env::var("GROTTO_THUMBS_PNG") {
        h.render().unwrap().save(out).unwrap();
    }
}
