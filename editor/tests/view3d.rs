//! The 3D viewer rendered for real (egui_kittest + wgpu; headless on lavapipe): a lit sphere,
//! the wireframe, a triplanar texture, depth order, a height map, camera input. Each test checks
//! pixels in ways that fail when the feature breaks, and keeps a snapshot in `tests/snapshots/`
//! (`UPDATE_SNAPSHOTS=1` regenerates them; look at them before committing).

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test code; a failure is a test failure

use std::f32::consts::PI;
use std::sync::Arc;

use egui::{Pos2, Rect, vec2};
use egui_kittest::kittest::Queryable;
use egui_kittest::{Harness, SnapshotOptions};
use grotto_editor::view3d::{View3d, lumpy_ball, uv_sphere};
use grotto_runtime::field::Mesh;
use grotto_runtime::{Field, Shape};
use image::RgbaImage;

/// What the UI closure sees: the viewer and where its viewport was laid out.
struct App {
    view: View3d,
    viewport: Rect,
}

fn harness(setup: impl FnOnce(&mut View3d)) -> Harness<'static, App> {
    let render_state = egui_kittest::wgpu::create_render_state(
        grotto_editor::view3d::wgpu_setup(),
        egui_wgpu::RendererOptions::PREDICTABLE,
    );
    let mut view = View3d::new(&render_state);
    setup(&mut view);
    let app = App {
        view,
        viewport: Rect::NOTHING,
    };
    let mut harness = Harness::builder()
        .with_size(vec2(320.0, 260.0))
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(
            render_state,
        ))
        .build_ui_state(
            |ui, app: &mut App| {
                app.viewport = app.view.ui(ui).rect;
            },
            app,
        );
    harness.run();
    harness
}

/// The background's sRGB bytes (renderer::BACKGROUND).
const BACKGROUND: [u8; 3] = [23, 23, 26];

fn pixel(img: &RgbaImage, p: Pos2) -> [u8; 3] {
    assert!(
        p.x >= 0.0 && p.y >= 0.0 && (p.x as u32) < img.width() && (p.y as u32) < img.height(),
        "{p:?} outside the {}×{} image",
        img.width(),
        img.height()
    );
    let px = img.get_pixel(p.x as u32, p.y as u32).0;
    [px[0], px[1], px[2]]
}

fn is_background(c: [u8; 3]) -> bool {
    c.iter().zip(BACKGROUND).all(|(&a, b)| a.abs_diff(b) <= 2)
}

fn brightness(c: [u8; 3]) -> u32 {
    c.iter().map(|&v| u32::from(v)).sum::<u32>() / 3
}

/// The viewport's corners, 3 pixels inside.
fn corners(r: Rect) -> [Pos2; 4] {
    let r = r.shrink(3.0);
    [
        r.left_top(),
        r.right_top(),
        r.left_bottom(),
        r.right_bottom(),
    ]
}

fn snapshot(harness: &mut Harness<'_, App>, name: &str) {
    harness.snapshot_options(name, &SnapshotOptions::new().max_failed_pixels(8));
}

#[test]
fn sphere_is_lit_framed_and_counted() {
    let mut harness = harness(|v| v.set_mesh(Arc::new(uv_sphere(24, 48))));
    assert_eq!(harness.state().view.triangle_count(), 2 * 24 * 48);
    harness.get_by_label("2\u{2009}304 triangles");
    snapshot(&mut harness, "view3d_sphere");
    let img = harness.render().unwrap();
    let vp = harness.state().viewport;
    assert!(vp.height() > 150.0, "viewport {vp:?}");
    assert!(
        vp.right() <= 320.0,
        "the toolbar widened the viewer: {vp:?}"
    );
    let centre = pixel(&img, vp.center());
    assert!(
        !is_background(centre) && brightness(centre) > 100,
        "centre {centre:?}"
    );
    for c in corners(vp) {
        assert!(
            is_background(pixel(&img, c)),
            "corner {c:?}: {:?}",
            pixel(&img, c)
        );
    }
    // Lit from the upper left: the upper-left limb is brighter than the lower-right one.
    let r = vp.height().min(vp.width()) * 0.25;
    let ul = brightness(pixel(&img, vp.center() + vec2(-r, -r) * 0.7));
    let lr = brightness(pixel(&img, vp.center() + vec2(r, r) * 0.7));
    assert!(ul > lr + 30, "upper left {ul}, lower right {lr}");
}

#[test]
fn wireframe_draws_dark_edges_over_the_surface() {
    let mut harness = harness(|v| v.set_mesh(Arc::new(uv_sphere(12, 24))));
    let plain = harness.render().unwrap();
    harness.get_by_label("Wireframe").click();
    harness.remove_cursor();
    harness.run();
    assert!(harness.state().view.options().wireframe);
    snapshot(&mut harness, "view3d_sphere_wireframe");
    let wire = harness.render().unwrap();
    let vp = harness.state().viewport;
    // Inside the sphere's silhouette, some pixels got darker (the edges); the background more
    // than two pixels away from the sphere did not change (the lines' antialiasing may spill a
    // pixel over the silhouette).
    let background_around = |x: u32, y: u32| {
        (x - 2..=x + 2).all(|x| {
            (y - 2..=y + 2).all(|y| {
                let p = plain.get_pixel(x, y).0;
                is_background([p[0], p[1], p[2]])
            })
        })
    };
    let mut darker = 0;
    for y in vp.top() as u32 + 2..vp.bottom() as u32 - 2 {
        for x in vp.left() as u32 + 2..vp.right() as u32 - 2 {
            let (a, b) = (plain.get_pixel(x, y).0, wire.get_pixel(x, y).0);
            if background_around(x, y) {
                assert_eq!(a, b, "background changed at {x}, {y}");
            } else if !is_background([a[0], a[1], a[2]])
                && brightness([b[0], b[1], b[2]]) + 40 < brightness([a[0], a[1], a[2]])
            {
                darker += 1;
            }
        }
    }
    assert!(
        darker > 500,
        "only {darker} pixels darker with the wireframe"
    );
    snapshot(&mut harness, "view3d_sphere_wireframe");
}

/// An 8 × 8 checkerboard, black and white, 64 × 64 pixels.
fn checkerboard() -> (u32, u32, Vec<u8>) {
    let px = (0..64 * 64).flat_map(|i| {
        let (x, y) = (i % 64, i / 64);
        let v = if (x / 8 + y / 8) % 2 == 0 { 255 } else { 0 };
        [v, v, v, 255]
    });
    (64, 64, px.collect())
}

#[test]
fn texture_is_applied_triplanar() {
    let mut harness = harness(|v| {
        v.set_mesh(Arc::new(uv_sphere(24, 48)));
        v.set_texture(Some(checkerboard()));
    });
    snapshot(&mut harness, "view3d_sphere_textured");
    let img = harness.render().unwrap();
    let vp = harness.state().viewport;
    // Across the middle of the sphere the checkers alternate: both dark and bright pixels.
    let row: Vec<u32> = (-30..30)
        .map(|dx| brightness(pixel(&img, vp.center() + vec2(dx as f32, 0.0))))
        .collect();
    let (lo, hi) = (row.iter().min().unwrap(), row.iter().max().unwrap());
    assert!(*hi > 120 && *lo < 60, "row brightness {lo} ..= {hi}");
    // Scale 4 instead of 1: four times as many checkers, so more light/dark changes along the row.
    let changes = |img: &RgbaImage| {
        let b: Vec<bool> = (-40..40)
            .map(|dx| brightness(pixel(img, vp.center() + vec2(dx as f32, 0.0))) > 90)
            .collect();
        b.windows(2).filter(|w| w[0] != w[1]).count()
    };
    let before = changes(&img);
    harness.state_mut().view.options_mut().texture_scale = 4.0;
    harness.run();
    let after = changes(&harness.render().unwrap());
    assert!(after > before * 2, "{before} → {after} changes");
}

/// Two quads facing +z, the near one (z = 1) lit, the far one (z = 0, drawn last) with its
/// normal turned away from the light: only a depth test keeps the near one in front.
fn near_and_far_quads() -> Mesh {
    let quad = |z: f32, nz: f32, s: f32| {
        let p = [[-s, -s, z], [s, -s, z], [s, s, z], [-s, s, z]];
        (p, [0.0, 0.0, nz])
    };
    let mut mesh = Mesh::default();
    for (p, n) in [quad(1.0, 1.0, 0.5), quad(0.0, -1.0, 1.0)] {
        let base = mesh.positions.len() as u32;
        mesh.positions.extend_from_slice(&p);
        mesh.normals.extend_from_slice(&[n; 4]);
        mesh.indices
            .extend_from_slice(&[0, 1, 2, 0, 2, 3].map(|i| base + i));
    }
    mesh
}

#[test]
fn depth_test_keeps_the_near_surface_in_front() {
    let mut harness = harness(|v| {
        v.set_mesh(Arc::new(near_and_far_quads()));
        let cam = v.camera_mut();
        (cam.yaw, cam.pitch) = (0.0, 0.0);
    });
    snapshot(&mut harness, "view3d_depth");
    let img = harness.render().unwrap();
    let vp = harness.state().viewport;
    let centre = brightness(pixel(&img, vp.center()));
    // The far quad shows around the near one, unlit (ambient only).
    let around = vp.center() + vec2(0.0, 0.22 * vp.height());
    let far = brightness(pixel(&img, around));
    assert!(!is_background(pixel(&img, around)));
    assert!(centre > far + 60, "near {centre}, far {far}");
}

#[test]
fn height_map_shows_as_a_relief() {
    let (w, h) = (64u32, 48u32);
    let data = (0..w * h).map(|i| {
        let (x, y) = ((i % w) as f32 / w as f32, (i / w) as f32 / h as f32);
        0.5 + 0.5 * (2.0 * PI * x).sin() * (2.0 * PI * y).cos()
    });
    let field = Field::from_vec(Shape::d2(w, h, 1), data.collect()).unwrap();
    let mut harness = harness(|v| {
        v.set_height_map(&field).unwrap();
        let volume = Field::try_new(Shape::new(3, [4, 4, 4], 1)).unwrap();
        assert!(v.set_height_map(&volume).is_err(), "3D fields are refused");
    });
    let triangles = 2 * (w - 1) * (h - 1);
    assert_eq!(harness.state().view.triangle_count(), triangles as usize);
    harness.get_by_label("5\u{2009}922 triangles");
    snapshot(&mut harness, "view3d_height_map");
    let img = harness.render().unwrap();
    let vp = harness.state().viewport;
    assert!(!is_background(pixel(&img, vp.center())));
    for c in corners(vp) {
        assert!(is_background(pixel(&img, c)), "corner {c:?}");
    }
}

#[test]
fn drag_orbits_scroll_zooms_double_click_frames() {
    let mut harness = harness(|v| v.set_mesh(Arc::new(uv_sphere(12, 24))));
    let vp = harness.state().viewport;
    let framed = *harness.state().view.camera();

    // Drag right by 60 points: yaw changes, distance does not.
    let start = vp.center();
    harness.hover_at(start);
    harness.drag_at(start);
    harness.run();
    for step in 1..=6 {
        harness.hover_at(start + vec2(10.0 * step as f32, 0.0));
        harness.run();
    }
    harness.drop_at(start + vec2(60.0, 0.0));
    harness.run();
    let orbited = *harness.state().view.camera();
    assert!(
        (orbited.yaw - framed.yaw).abs() > 0.3,
        "yaw {} → {}",
        framed.yaw,
        orbited.yaw
    );
    assert_eq!(orbited.distance, framed.distance);
    assert_eq!(orbited.target, framed.target);

    // Scroll up over the view: closer.
    harness.hover_at(start);
    harness.event(egui::Event::MouseWheel {
        unit: egui::MouseWheelUnit::Point,
        delta: vec2(0.0, 50.0),
        phase: egui::TouchPhase::Move,
        modifiers: egui::Modifiers::NONE,
    });
    harness.run();
    let zoomed = *harness.state().view.camera();
    assert!(
        zoomed.distance < 0.95 * framed.distance,
        "{} → {}",
        framed.distance,
        zoomed.distance
    );

    // The Frame button restores the framing distance and target (the direction stays).
    harness.remove_cursor();
    harness.get_by_label("Frame").click();
    harness.run();
    let reframed = *harness.state().view.camera();
    assert!((reframed.distance - framed.distance).abs() < 1e-4);
    assert_eq!(reframed.target, framed.target);
}

/// A 512k-triangle mesh (the size of a 128³ marching-cubes cave) uploads once, not per frame,
/// and redrawing it is cheap. Prints the timings (`--nocapture`) for BENCHMARKS-style notes.
#[test]
fn big_mesh_uploads_once() {
    let mesh = Arc::new(uv_sphere(512, 500));
    assert_eq!(mesh.triangle_count(), 512_000);
    let mut harness = harness(|v| v.set_mesh(Arc::clone(&mesh)));
    let stats = harness.state().view.stats();
    assert_eq!(stats.mesh_uploads, 1);
    let t = std::time::Instant::now();
    harness.render().unwrap();
    let first_frame = t.elapsed();
    let t = std::time::Instant::now();
    for _ in 0..5 {
        // Setting the same Arc every frame, as a caller with a cached mesh would, is free.
        harness.state_mut().view.set_mesh(Arc::clone(&mesh));
        harness.state_mut().view.camera_mut().orbit(5.0, 0.0);
        harness.run();
        harness.render().unwrap();
    }
    let per_frame = t.elapsed() / 5;
    assert_eq!(
        harness.state().view.stats().mesh_uploads,
        1,
        "uploaded again"
    );
    harness.get_by_label("Wireframe").click();
    harness.run();
    let edges = harness.state().view.stats().last_edges;
    let t = std::time::Instant::now();
    harness.render().unwrap();
    let wire_frame = t.elapsed();
    eprintln!(
        "512k triangles, {}x{} px: upload {:?}, first frame {first_frame:?}, frame {per_frame:?}, \
         edge list {edges:?}, wireframe frame {wire_frame:?}",
        harness.state().viewport.width(),
        harness.state().viewport.height(),
        stats.last_upload,
    );
}

/// A marching-cubes mesh from the runtime (a lumpy ball, 48³): its winding and normals are the
/// runtime's conventions, so a mismatch with the viewer's (a dark, inside-out surface) shows here.
#[test]
fn runtime_marching_cubes_mesh_is_lit() {
    let mesh = lumpy_ball(48).unwrap();
    assert!(mesh.triangle_count() > 5_000, "{}", mesh.triangle_count());
    let mut harness = harness(|v| {
        v.set_mesh(Arc::new(mesh));
        v.set_texture(Some(checkerboard()));
        v.options_mut().texture_scale = 2.0;
    });
    snapshot(&mut harness, "view3d_marching_cubes");
    let img = harness.render().unwrap();
    let vp = harness.state().viewport;
    let centre = pixel(&img, vp.center() + vec2(-6.0, -6.0));
    assert!(!is_background(centre), "centre {centre:?}");
    for c in corners(vp) {
        assert!(is_background(pixel(&img, c)), "corner {c:?}");
    }
    // Lit: the brightest pixel near the middle is much brighter than the unlit ambient level.
    let brightest = (-20..20)
        .flat_map(|dy| (-20..20).map(move |dx| vec2(dx as f32, dy as f32)))
        .map(|d| brightness(pixel(&img, vp.center() + d)))
        .max()
        .unwrap();
    assert!(brightest > 150, "brightest {brightest}");
}

/// Bad user data is refused with a message in the viewport, never a panic: a texture whose
/// bytes do not match its size, a mesh with an index past its vertices. A good mesh afterwards
/// clears the error.
#[test]
fn broken_inputs_show_an_error_instead_of_panicking() {
    let mut broken = uv_sphere(6, 12);
    broken.indices[7] = 10_000;
    let mut harness = harness(|v| {
        v.set_texture(Some((4, 4, vec![255; 3])));
        v.set_mesh(Arc::new(broken));
    });
    let error = harness.state().view.error().map(str::to_owned);
    assert!(
        error.as_deref().is_some_and(|e| e.contains("10000")),
        "{error:?}"
    );
    assert_eq!(harness.state().view.triangle_count(), 0);
    harness.get_by_label("0 triangles");
    snapshot(&mut harness, "view3d_errors");
    let img = harness.render().unwrap();
    assert!(is_background(pixel(
        &img,
        harness.state().viewport.center()
    )));

    harness
        .state_mut()
        .view
        .set_texture(Some((4, 4, vec![255; 3])));
    harness
        .state_mut()
        .view
        .set_mesh(Arc::new(uv_sphere(6, 12)));
    harness.run();
    // The mesh is fine now; the texture still is not, and the viewer shades with the plain colour.
    let error = harness.state().view.error().map(str::to_owned);
    assert!(
        error.as_deref().is_some_and(|e| e.contains("RGBA8")),
        "{error:?}"
    );
    assert_eq!(harness.state().view.triangle_count(), 144);
    let img = harness.render().unwrap();
    assert!(!is_background(pixel(
        &img,
        harness.state().viewport.center()
    )));
}
