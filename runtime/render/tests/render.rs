//! The renderer drawing real frames offscreen (lavapipe on CI), checked by pixels against what
//! the frame says should be where — the sky behind the terrain, fades, glyphs, particles in front
//! of a wall, water reflecting the sky, moving meshes, texture updates — and by counters (a
//! thousand frames upload each resource once). Snapshots are in `snapshots.rs`.

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test code; a failure is a test failure

mod common;

use std::sync::Arc;

use common::*;
use glam::{Mat4, Vec3, Vec4};
use grotto_render::{Overlay, Tables, wgpu};
use grotto_runtime::encode::ParamValue as P;
use grotto_runtime::field::Mesh;
use grotto_runtime::ops::cube::cube_face_coords;
use grotto_runtime::ops::srgb_to_linear;
use grotto_runtime::scene::{
    Blend, CameraDesc, Capture, DrawObject, Facing, Fog, Light, MaterialDesc, MaterialId,
    MovingMesh, Particle, ParticleBatch, Reflection, ResourceId, SurfaceDesc, TextureUpdate,
    Vertex, View, WaterDesc, math,
};
use grotto_runtime::{Encoder, Field, Frame, Shape, Value};

/// A terrain scene: a 32² Perlin height map meshed, scaled to 6 × 6 units, a camera above it
/// looking at it and at the horizon, the default sky; optionally a caption.
fn terrain_program(caption: Option<(&str, f32, f32)>) -> Vec<u8> {
    let mut e = Encoder::new();
    e.size(2, [32, 32, 1]);
    e.op_defaults(op("perlin"), 0).unwrap();
    e.op_defaults(op("terrain"), 0).unwrap();
    op_with(
        &mut e,
        "surface",
        0,
        &[("colour", P::Rgba([0.1, 0.95, 0.1, 1.0]))],
    );
    op_with(&mut e, "object", 0, &[("scale", P::Num(6.0))]);
    let keys = [[0.0, 2.9, 2.5, 5.5, 0.0, -0.45, -1.0, 0.0, 1.0, 0.0, 60.0]];
    op_with(&mut e, "camera_path", 0, &[("keys", P::Keys(&keys))]);
    e.size(2, [32, 32, 1]);
    e.op_defaults(op("sky"), 0).unwrap();
    // Presence bits name the optional inputs: objects, sky.
    op_with(&mut e, "scene", 0b11, &[("duration", P::Num(10.0))]);
    let present = match caption {
        Some((text, x, y)) => {
            op_with(
                &mut e,
                "text",
                0,
                &[
                    ("text", P::Text(text)),
                    ("x", P::Num(x)),
                    ("y", P::Num(y)),
                    ("size", P::Num(0.3)),
                    ("align", P::Num(0.0)),
                    ("start", P::Num(0.0)),
                    ("duration", P::Num(10.0)),
                    ("fade", P::Num(0.0)),
                ],
            );
            1
        }
        None => 0,
    };
    op_with(&mut e, "timeline", present, &[]);
    e.output();
    e.finish()
}

/// The direction through the centre of pixel `(x, y)` of a `w × h` target.
fn ray(frame: &Frame, x: u32, y: u32, [w, h]: [u32; 2]) -> Vec3 {
    let proj = Mat4::from_cols_array(&frame.camera.projection(w as f32 / h as f32));
    let view = Mat4::from_cols_array(&frame.camera.view_matrix);
    let inv = (proj * view).inverse();
    let ndc = Vec4::new(
        (x as f32 + 0.5) / w as f32 * 2.0 - 1.0,
        1.0 - (y as f32 + 0.5) / h as f32 * 2.0,
        1.0,
        1.0,
    );
    let far = inv * ndc;
    (far.truncate() / far.w - Vec3::from(frame.camera.view.position)).normalize()
}

/// The sky cube's texel along `dir` (nearest), as sRGB bytes.
fn sky_texel(cube: &Field, dir: Vec3) -> [u8; 3] {
    let (face, s, t) = cube_face_coords(dir.to_array());
    let n = cube.shape().width();
    let x = ((s * n as f32) as i64).clamp(0, n as i64 - 1);
    let y = ((t * n as f32) as i64).clamp(0, n as i64 - 1);
    let i = cube.index_wrapped(x, y, face as i64);
    let d = &cube.data()[i..i + 3];
    [0, 1, 2].map(|c| (d[c].clamp(0.0, 1.0) * 255.0 + 0.5) as u8)
}

fn close(a: [u8; 3], b: [u8; 3], tolerance: u8) -> bool {
    a.iter().zip(b).all(|(x, y)| x.abs_diff(y) <= tolerance)
}

#[test]
fn the_sky_is_behind_the_terrain() {
    let bytes = terrain_program(None);
    let mut intro = intro(&bytes);
    let frame = intro.frame(5.0);
    assert_eq!(frame.fade, 0.0);
    let sky = intro
        .resource(frame.sky.unwrap())
        .and_then(Value::field)
        .unwrap()
        .clone();
    let mut r = renderer();
    let size = [96, 64];
    let img = render(&mut r, &mut intro, &frame, None, size);
    // The top rows look up into the sky: the cube's colour along each pixel's ray.
    for x in (0..96).step_by(7) {
        let expected = sky_texel(&sky, ray(&frame, x, 1, size));
        let got = px(&img, x, 1);
        assert!(
            close(got, expected, 8),
            "sky at ({x}, 1): {got:?}, cube {expected:?}"
        );
    }
    // The bottom rows look down at the terrain, which hides the sky behind it.
    let mut terrain = 0;
    for x in 0..96 {
        for y in 48..64 {
            let sky_there = sky_texel(&sky, ray(&frame, x, y, size));
            terrain += usize::from(!close(px(&img, x, y), sky_there, 12));
        }
    }
    assert!(
        terrain > 96 * 16 * 98 / 100,
        "only {terrain} terrain pixels"
    );
    // Every pixel is terrain or sky: none shows the target's clear colour (the depth pre-pass
    // and the shading pass cover the same pixels, so no holes open along silhouettes).
    let holes: Vec<(u32, u32)> = img
        .enumerate_pixels()
        .filter(|(_, _, p)| p.0[..3] == [0, 0, 0])
        .map(|(x, y, _)| (x, y))
        .collect();
    assert!(
        holes.is_empty(),
        "{} holes, e.g. {:?}",
        holes.len(),
        &holes[..holes.len().min(8)]
    );
    // Green: the surface's tint, lit.
    let c = px(&img, 48, 58);
    assert!(c[1] > c[0] + 40 && c[1] > c[2] + 40, "terrain colour {c:?}");
}

#[test]
fn a_fade_at_half_halves_the_light() {
    let bytes = terrain_program(None);
    let mut intro = intro(&bytes);
    let mut frame = intro.frame(5.0);
    let mut r = renderer();
    let clear = render(&mut r, &mut intro, &frame, None, [64, 48]);
    frame.fade = 0.5;
    let half = render(&mut r, &mut intro, &frame, None, [64, 48]);
    frame.fade = 1.0;
    let black = render(&mut r, &mut intro, &frame, None, [64, 48]);
    let mut checked = 0;
    for (a, b) in clear.pixels().zip(half.pixels()) {
        for c in 0..3 {
            let (la, lb) = (linear(a.0[c]), linear(b.0[c]));
            if la > 0.05 {
                // 8-bit quantisation of the result: half a step of the sRGB curve around it.
                assert!((lb / la - 0.5).abs() < 0.03, "{la} → {lb}");
                checked += 1;
            }
        }
    }
    assert!(
        checked > 64 * 48,
        "{checked} channels bright enough to check"
    );
    assert!(black.pixels().all(|p| p.0[..3] == [0, 0, 0]));
}

#[test]
fn glyphs_appear_where_the_layout_places_them() {
    let bytes = terrain_program(Some(("I", 0.25, 0.5)));
    let mut intro = intro(&bytes);
    let frame = intro.frame(5.0);
    assert_eq!(frame.glyphs.len(), 1);
    let g = frame.glyphs[0];
    let mut r = renderer();
    let size = [120, 80];
    let with = render(&mut r, &mut intro, &frame, None, size);
    let mut plain_frame = frame.clone();
    plain_frame.glyphs.clear();
    let without = render(&mut r, &mut intro, &plain_frame, None, size);
    // The glyph's box in pixels: anchor·(w, h) + offset·h.
    let (w, h) = (size[0] as f32, size[1] as f32);
    let x0 = g.anchor[0] * w + g.min[0] * h;
    let x1 = g.anchor[0] * w + g.max[0] * h;
    let y0 = g.anchor[1] * h + g.min[1] * h;
    let y1 = g.anchor[1] * h + g.max[1] * h;
    let mut inside = 0;
    for (x, y, p) in with.enumerate_pixels() {
        let changed = p.0 != without.get_pixel(x, y).0;
        let (fx, fy) = (x as f32 + 0.5, y as f32 + 0.5);
        let in_box = fx > x0 - 1.0 && fx < x1 + 1.0 && fy > y0 - 1.0 && fy < y1 + 1.0;
        if changed {
            assert!(in_box, "pixel ({x}, {y}) changed outside the glyph box");
            inside += 1;
            // Ink is white: brighter than the scene under it.
            if p.0[..3].iter().all(|&v| v > 240) {
                continue;
            }
        }
    }
    // The I is a bar of 3 font pixels over 5 body rows plus serifs: a good part of its box.
    let area = (x1 - x0) * (y1 - y0);
    assert!(
        inside as f32 > 0.15 * area,
        "{inside} of {area} pixels inked"
    );
    // White ink along the stem, at the glyph's centre column.
    let cx = ((x0 + x1) / 2.0) as u32;
    let cy = (g.anchor[1] * h) as u32;
    assert!(
        px(&with, cx, cy).iter().all(|&v| v > 240),
        "{:?}",
        px(&with, cx, cy)
    );
}

// --- Hand-built frames ------------------------------------------------------------------------

fn view(eye: [f32; 3], forward: [f32; 3]) -> CameraDesc {
    let v = View {
        position: eye,
        forward: math::normalise_or(forward, [0.0, 0.0, -1.0]),
        up: [0.0, 1.0, 0.0],
        fov_y: 60f32.to_radians(),
    };
    CameraDesc {
        view: v,
        view_matrix: v.view_matrix(),
        near: 0.05,
        far: 200.0,
    }
}

fn frame(camera: CameraDesc) -> Frame {
    Frame {
        camera,
        background: [0.0; 3],
        light: Light {
            direction: math::normalise_or([0.3, 0.8, 0.5], [0.0, 1.0, 0.0]),
            colour: [0.8; 3],
            ambient: [0.2; 3],
        },
        fog: Fog {
            colour: [0.0; 3],
            density: 0.0,
            falloff: 0.0,
            base: 0.0,
        },
        scene: Some(0),
        ..Frame::default()
    }
}

/// A square of side `2·half` centred on `centre`, facing +z (or +y when `up`).
fn square(centre: [f32; 3], half: f32, up: bool) -> Mesh {
    let [cx, cy, cz] = centre;
    let corners: Vec<[f32; 3]> = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
        .iter()
        .map(|(a, b)| {
            if up {
                [cx + a * half, cy, cz - b * half]
            } else {
                [cx + a * half, cy + b * half, cz]
            }
        })
        .collect();
    let normal = if up { [0.0, 1.0, 0.0] } else { [0.0, 0.0, 1.0] };
    Mesh {
        positions: corners,
        normals: vec![normal; 4],
        uvs: vec![],
        indices: vec![0, 1, 2, 0, 2, 3],
    }
}

fn plain(colour: [f32; 4]) -> MaterialDesc {
    MaterialDesc::Triplanar(SurfaceDesc {
        albedo: None,
        normal: None,
        colour,
        scale: 1.0,
        bump: 0.0,
        specular: 0.0,
        sharpness: 4.0,
    })
}

fn object(mesh: u32, material: u32) -> DrawObject {
    DrawObject {
        mesh: ResourceId(mesh),
        material: MaterialId(material),
        model: math::IDENTITY,
        phase: [0.0; 2],
    }
}

/// A cube map of one sRGB colour on every face.
fn solid_cube(rgb: [f32; 3]) -> Value {
    let n = 4;
    let data = (0..n * n * 6).flat_map(|_| rgb).collect();
    Value::Cube(Field::from_vec(Shape::new(3, [n, n, 6], 3), data).unwrap())
}

fn particle(position: [f32; 3], colour: [f32; 4]) -> Particle {
    Particle {
        position,
        size: 1.2,
        colour,
        normal: [0.0, 0.0, 1.0],
        angle: 0.0,
    }
}

#[test]
fn particles_are_drawn_in_front_of_the_wall_they_are_in_front_of() {
    // A grey wall at z = −5; a red particle in front of it (z = −3, left), a green one behind
    // it (z = −7, right). Two blue/yellow half-transparent particles overlap in front, given far
    // one last: sorting far to near draws the near one over the far one.
    let mut tables = Tables {
        resources: vec![Arc::new(Value::Mesh(square([0.0, 0.0, -5.0], 4.0, false)))],
        materials: vec![plain([0.3, 0.3, 0.3, 1.0])],
        font: None,
    };
    let mut f = frame(view([0.0, 0.0, 0.0], [0.0, 0.0, -1.0]));
    f.objects.push(object(0, 0));
    f.particles = vec![
        particle([-1.5, 0.8, -3.0], [1.0, 0.0, 0.0, 1.0]),
        particle([1.5, 0.8, -7.0], [0.0, 1.0, 0.0, 1.0]),
        // Near (z = −2) yellow, then far (z = −2.5) blue, at the same place below.
        particle([0.0, -1.0, -2.0], [1.0, 1.0, 0.0, 0.5]),
        particle([0.0, -1.0, -2.5], [0.0, 0.0, 1.0, 0.5]),
    ];
    f.batches.push(ParticleBatch {
        texture: None,
        facing: Facing::Camera,
        blend: Blend::Alpha,
        first: 0,
        count: 4,
    });
    let mut r = renderer();
    let size = [96, 96];
    let img = render(&mut r, &mut tables, &f, None, size);
    let project = |p: [f32; 3]| {
        let proj = Mat4::from_cols_array(&f.camera.projection(1.0));
        let clip = proj * Mat4::from_cols_array(&f.camera.view_matrix) * Vec3::from(p).extend(1.0);
        let ndc = clip.truncate() / clip.w;
        (
            ((ndc.x + 1.0) * 0.5 * 96.0) as u32,
            ((1.0 - ndc.y) * 0.5 * 96.0) as u32,
        )
    };
    let (rx, ry) = project([-1.5, 0.8, -3.0]);
    let red = px(&img, rx, ry);
    assert!(
        red[0] > 200 && red[1] < 40 && red[2] < 40,
        "in front: {red:?}"
    );
    let (gx, gy) = project([1.5, 0.8, -7.0]);
    let hidden = px(&img, gx, gy);
    let wall = px(&img, 48, 20);
    assert!(
        close(hidden, wall, 2),
        "behind the wall: {hidden:?}, wall {wall:?}"
    );
    assert!(
        hidden[1] < 120,
        "the green particle shows through: {hidden:?}"
    );
    // Yellow (near) over blue (far): more red+green than blue at the overlap.
    let (ox, oy) = project([0.0, -1.0, -2.0]);
    let o = px(&img, ox, oy);
    assert!(
        u32::from(o[0]) > u32::from(o[2]) + 40,
        "near particle not on top: {o:?}"
    );
    // Additive particles add light: the same red one additive over the wall is brighter than
    // the wall and never darker in any channel.
    let mut f2 = f.clone();
    f2.batches[0].blend = Blend::Additive;
    let add = render(&mut r, &mut tables, &f2, None, size);
    let a = px(&add, gx, gy);
    assert!(close(a, wall, 2), "additive behind the wall: {a:?}");
    let a = px(&add, rx, ry);
    assert!(
        a[0] > wall[0] && a[1] >= wall[1] && a[2] >= wall[2],
        "{a:?} over {wall:?}"
    );
}

/// Water at y = 0 seen from above at an angle, reflecting the scene captured around it: with
/// full reflectivity its colour is the sky's, whatever the sky is.
#[test]
fn water_reflects_the_sky_colour() {
    let water = MaterialDesc::Water(WaterDesc {
        ripples: None,
        reflection: Reflection::Capture,
        colour: [0.0, 0.3, 0.05, 0.9],
        reflectivity: 1.0,
        ripple_scale: 1.0,
        ripple_strength: 0.0,
    });
    let mut r = renderer();
    let mut captured = Vec::new();
    for sky in [[0.9, 0.2, 0.6], [0.2, 0.7, 0.95]] {
        let mut tables = Tables {
            resources: vec![
                Arc::new(Value::Mesh(square([0.0, 0.0, -6.0], 5.0, true))),
                Arc::new(solid_cube(sky)),
            ],
            materials: vec![water],
            font: None,
        };
        let mut f = frame(view([0.0, 2.0, 0.0], [0.0, -0.6, -1.0]));
        f.sky = Some(ResourceId(1));
        // The sun behind the camera, so its glint does not land in view.
        f.light.direction = math::normalise_or([0.0, 0.3, 1.0], [0.0, 1.0, 0.0]);
        f.objects.push(object(0, 0));
        f.capture = Some(Capture {
            key: 0,
            centre: [0.0, 0.5, -6.0],
        });
        let img = render(&mut r, &mut tables, &f, None, [64, 64]);
        let water_px = px(&img, 32, 48);
        let expected = sky.map(|c| (c * 255.0 + 0.5) as u8);
        assert!(
            close(water_px, expected, 6),
            "water {water_px:?}, sky {expected:?}"
        );
        // The sky itself above the horizon.
        assert!(close(px(&img, 32, 2), expected, 2));
        captured.push(r.stats().captures);
        // More frames of the same content capture nothing more.
        render(&mut r, &mut tables, &f, None, [64, 64]);
        assert_eq!(r.stats().captures, *captured.last().unwrap());
    }
    // New content (the second sky) was captured anew.
    assert_eq!(captured, [1, 2]);
}

#[test]
fn moving_meshes_are_drawn_where_their_vertices_are() {
    // The topology is a square at the left; this frame's vertices put it at the right.
    let topology = square([-1.5, 0.0, -5.0], 1.0, false);
    let moved: Vec<Vertex> = topology
        .positions
        .iter()
        .map(|p| Vertex {
            position: [p[0] + 3.0, p[1], p[2]],
            normal: [0.0, 0.0, 1.0],
            uv: [0.0; 2],
        })
        .collect();
    let mut tables = Tables {
        resources: vec![Arc::new(Value::Mesh(topology))],
        materials: vec![plain([1.0, 1.0, 1.0, 1.0])],
        font: None,
    };
    let mut f = frame(view([0.0, 0.0, 0.0], [0.0, 0.0, -1.0]));
    f.vertices = moved;
    f.moving.push(MovingMesh {
        topology: ResourceId(0),
        material: MaterialId(0),
        first: 0,
        count: 4,
    });
    let mut r = renderer();
    let img = render(&mut r, &mut tables, &f, None, [96, 64]);
    let bright = |x: u32| luminance(px(&img, x, 32));
    assert!(bright(72) > 0.2, "right: {}", bright(72));
    assert!(bright(24) < 0.01, "left: {}", bright(24));
    // A vertex count that does not match the topology is refused, not drawn out of bounds.
    f.moving[0].count = 3;
    let img = render(&mut r, &mut tables, &f, None, [96, 64]);
    assert!(img.pixels().all(|p| p.0[..3] == [0, 0, 0]));
}

fn checker(n: u32, a: f32, b: f32) -> Value {
    let data = (0..n * n)
        .map(|i| {
            if (i % n + i / n).is_multiple_of(2) {
                a
            } else {
                b
            }
        })
        .collect();
    Value::Field(Field::from_vec(Shape::d2(n, n, 1), data).unwrap())
}

#[test]
fn texture_updates_rewrite_only_when_the_version_changes() {
    let textured = MaterialDesc::Triplanar(SurfaceDesc {
        albedo: Some(ResourceId(1)),
        normal: None,
        colour: [1.0; 4],
        scale: 1.0,
        bump: 0.0,
        specular: 0.0,
        sharpness: 4.0,
    });
    let mut tables = Tables {
        resources: vec![
            Arc::new(Value::Mesh(square([0.0, 0.0, -3.0], 2.0, false))),
            Arc::new(checker(4, 0.2, 0.2)),
        ],
        materials: vec![textured],
        font: None,
    };
    let mut f = frame(view([0.0, 0.0, 0.0], [0.0, 0.0, -1.0]));
    f.objects.push(object(0, 0));
    let mut r = renderer();
    let dark = render(&mut r, &mut tables, &f, None, [32, 32]);
    let before = r.stats();
    // New data under the same version: not rewritten (the renderer trusts the version).
    tables.resources[1] = Arc::new(checker(4, 0.9, 0.9));
    f.updates.push(TextureUpdate {
        resource: ResourceId(1),
        version: 1,
    });
    let bright = render(&mut r, &mut tables, &f, None, [32, 32]);
    let after = r.stats();
    assert_eq!(after.texture_updates, before.texture_updates + 1);
    assert_eq!(
        after.texture_uploads, before.texture_uploads,
        "rewritten in place"
    );
    assert_eq!(after.material_builds, before.material_builds);
    assert!(luminance(px(&bright, 16, 16)) > 2.0 * luminance(px(&dark, 16, 16)));
    // The same version again: nothing to do.
    render(&mut r, &mut tables, &f, None, [32, 32]);
    assert_eq!(r.stats().texture_updates, after.texture_updates);
}

#[test]
fn a_thousand_frames_upload_each_mesh_and_texture_once() {
    let bytes = terrain_program(Some(("GROTTO", 0.5, 0.2)));
    let mut intro = intro(&bytes);
    let meshes = intro
        .resources()
        .iter()
        .filter(|v| matches!(***v, Value::Mesh(_)))
        .count();
    let g = gpu();
    let mut r = renderer();
    let target = grotto_render::Target::new(&g.device, [32, 24], FORMAT, 1, None);
    let mut frame = Frame::default();
    let mut first = None;
    for i in 0..1000 {
        intro.frame_into(i as f32 * 0.01, &mut frame);
        let mut encoder = g.device.create_command_encoder(&Default::default());
        r.draw(&mut encoder, &target.views(), &mut intro, &frame, None);
        g.queue.submit([encoder.finish()]);
        if i % 100 == 99 {
            g.device.poll(wgpu::PollType::wait_indefinitely()).unwrap();
        }
        if i == 0 {
            first = Some(r.stats());
        }
    }
    let first = first.unwrap();
    let last = r.stats();
    assert_eq!(last.frames, 1000);
    assert_eq!(last.mesh_uploads, meshes as u64);
    // The surface has no textures; the sky (as a cube) and the font (as coverage).
    assert_eq!(last.texture_uploads, 2);
    assert_eq!(last.material_builds, intro.materials().len() as u64);
    // Nothing grows after the first frame: no buffer, pipeline or upload per frame.
    assert_eq!(last.buffer_creations, first.buffer_creations);
    assert_eq!(last.pipelines, first.pipelines);
    assert_eq!(last.texture_uploads, first.texture_uploads);
}

#[test]
fn a_broken_mesh_is_reported_and_left_out() {
    let mut broken = square([0.0, 0.0, -3.0], 1.0, false);
    broken.indices[4] = 77;
    let mut tables = Tables {
        resources: vec![Arc::new(Value::Mesh(broken))],
        materials: vec![plain([1.0; 4])],
        font: None,
    };
    let mut f = frame(view([0.0, 0.0, 0.0], [0.0, 0.0, -1.0]));
    f.objects.push(object(0, 0));
    // An object naming a mesh and a material that do not exist is left out too.
    f.objects.push(object(9, 9));
    let mut r = renderer();
    let img = render(&mut r, &mut tables, &f, None, [32, 32]);
    assert!(img.pixels().all(|p| p.0[..3] == [0, 0, 0]));
    let error = r.mesh_error(ResourceId(0)).unwrap().to_string();
    assert!(error.contains("77"), "{error}");
    let warnings = r.take_warnings();
    assert!(
        warnings.iter().any(|w| w.contains("mesh 0")),
        "{warnings:?}"
    );
}

#[test]
fn overlay_lines_and_rectangles_are_drawn_over_the_frame() {
    let mut tables = Tables {
        resources: vec![Arc::new(Value::Mesh(square([0.0, 0.0, -4.0], 3.0, false)))],
        materials: vec![plain([0.2, 0.2, 0.2, 1.0])],
        font: None,
    };
    let mut f = frame(view([0.0, 0.0, 0.0], [0.0, 0.0, -1.0]));
    f.objects.push(object(0, 0));
    let mut overlay = Overlay::default();
    // A red line across the wall, just in front of it; a green one behind it (hidden).
    overlay.line([-2.0, 0.0, -3.9], [2.0, 0.0, -3.9], [1.0, 0.0, 0.0, 1.0]);
    overlay.line([-2.0, 1.0, -6.0], [2.0, 1.0, -6.0], [0.0, 1.0, 0.0, 1.0]);
    overlay.rect([0.0, 0.9], [0.5, 1.0], [0.0, 0.0, 1.0, 1.0]);
    let mut r = renderer();
    let img = render(&mut r, &mut tables, &f, Some(&overlay), [64, 64]);
    // The line runs along y = 0, between pixel rows 31 and 32.
    let red = (0..64)
        .filter(|x| px(&img, *x, 31)[0] > 200 || px(&img, *x, 32)[0] > 200)
        .count();
    assert!(red > 20, "{red} red pixels on the line");
    let green = img
        .pixels()
        .filter(|p| p.0[1] > 150 && p.0[0] < 100)
        .count();
    assert_eq!(green, 0, "the line behind the wall shows");
    // The rectangle covers the bottom-left 32 × 6 pixels, and nothing else is blue.
    assert!(px(&img, 5, 62)[2] > 250 && px(&img, 30, 59)[2] > 250);
    assert!(px(&img, 34, 62)[2] < 100 && px(&img, 5, 56)[2] < 100);
}

#[test]
fn the_same_frame_gives_the_same_bytes() {
    let bytes = terrain_program(Some(("SAME", 0.5, 0.5)));
    let mut intro = intro(&bytes);
    let frame = intro.frame(3.3);
    let mut a = renderer();
    let mut b = renderer();
    let one = render(&mut a, &mut intro, &frame, None, [80, 60]);
    let other = render(&mut b, &mut intro, &frame, None, [80, 60]);
    let again = render(&mut a, &mut intro, &frame, None, [80, 60]);
    assert_eq!(one, other);
    assert_eq!(one, again);
    let _ = srgb_to_linear;
}

/// An 8 × 8 grey + alpha texture: white, opaque in texel columns 0–1 and 4–5, transparent in
/// 2–3 and 6–7 (vertical stripes, each a quarter of the texture wide).
fn striped_alpha() -> Value {
    let data = (0..64)
        .flat_map(|i| [1.0, if (i % 8 / 2) % 2 == 0 { 1.0 } else { 0.0 }])
        .collect();
    Value::Field(Field::from_vec(Shape::d2(8, 8, 2), data).unwrap())
}

/// The pixel where world point `p` lands in a `w × w` target seen by `camera`.
fn pixel_of(camera: &CameraDesc, p: [f32; 3], w: u32) -> (u32, u32) {
    let proj = Mat4::from_cols_array(&camera.projection(1.0));
    let clip = proj * Mat4::from_cols_array(&camera.view_matrix) * Vec3::from(p).extend(1.0);
    let ndc = clip.truncate() / clip.w;
    let n = w as f32;
    (
        ((ndc.x + 1.0) * 0.5 * n) as u32,
        ((1.0 - ndc.y) * 0.5 * n) as u32,
    )
}

/// A mesh whose albedo has transparent texels is a cutout: through its holes the red wall behind
/// it shows (it is left out of the depth pre-pass, and its holes write no depth), on its opaque
/// stripes its own white; a particle between it and the wall shows through the holes and is
/// hidden by the stripes, one in front of it is drawn over it.
#[test]
fn cutout_meshes_show_what_is_behind_their_holes() {
    // The texture repeats every 2 units (scale ½) and is projected along z: at world x the
    // stripe is that of u = fract(x / 2): opaque for u in [0, ¼) and [½, ¾).
    let cutout = MaterialDesc::Triplanar(SurfaceDesc {
        albedo: Some(ResourceId(2)),
        normal: None,
        colour: [1.0; 4],
        scale: 0.5,
        bump: 0.0,
        specular: 0.0,
        sharpness: 4.0,
    });
    let mut tables = Tables {
        resources: vec![
            Arc::new(Value::Mesh(square([0.0, 0.0, -6.0], 5.0, false))),
            Arc::new(Value::Mesh(square([0.0, 0.0, -3.0], 1.6, false))),
            Arc::new(striped_alpha()),
        ],
        materials: vec![plain([0.8, 0.02, 0.02, 1.0]), cutout],
        font: None,
    };
    let mut f = frame(view([0.0, 0.0, 0.0], [0.0, 0.0, -1.0]));
    // The cutout first, so a wrong depth pre-pass would hide the wall behind its holes.
    f.objects.push(object(1, 1));
    f.objects.push(object(0, 0));
    let mut r = renderer();
    let size = [128, 128];
    let img = render(&mut r, &mut tables, &f, None, size);
    let mut wall_only = f.clone();
    wall_only.objects.remove(0);
    let wall = render(&mut r, &mut tables, &wall_only, None, size);
    let camera = f.camera;
    let at = |img: &image::RgbaImage, x: f32| {
        let (px_x, px_y) = pixel_of(&camera, [x, 0.0, -3.0], size[0]);
        px(img, px_x, px_y)
    };
    // Stripe centres: opaque at u = ⅛ and ⅝, holes at u = ⅜ and ⅞.
    for x in [0.25, 1.25, -0.75] {
        let c = at(&img, x);
        assert!(
            c.iter().all(|&v| v > 150),
            "opaque stripe at x = {x}: {c:?}"
        );
    }
    for x in [0.75, -0.25, -1.25] {
        let (c, behind) = (at(&img, x), at(&wall, x));
        assert!(
            close(c, behind, 2) && c[0] > 150 && c[1] < 60,
            "hole at x = {x}: {c:?}, the wall alone {behind:?}"
        );
    }
    // Beside the mesh: the wall.
    assert!(close(at(&img, 1.7), at(&wall, 1.7), 2));

    // A large green particle at z = −4.5 centred behind the opaque stripe at x = ¼ (on the
    // eye's ray through it); a small yellow one in front of that stripe.
    f.particles = vec![
        particle([0.375, 0.0, -4.5], [0.0, 1.0, 0.0, 1.0]),
        particle([0.25, 0.5, -2.0], [1.0, 1.0, 0.0, 1.0]),
    ];
    f.particles[0].size = 3.0;
    f.particles[1].size = 0.3;
    f.batches.push(ParticleBatch {
        texture: None,
        facing: Facing::Camera,
        blend: Blend::Alpha,
        first: 0,
        count: 2,
    });
    let with = render(&mut r, &mut tables, &f, None, size);
    let (sx, sy) = pixel_of(&camera, [0.25, 0.0, -3.0], size[0]);
    assert!(
        close(px(&with, sx, sy), px(&img, sx, sy), 2),
        "the particle shows through the opaque stripe: {:?} over {:?}",
        px(&with, sx, sy),
        px(&img, sx, sy)
    );
    for x in [0.75, -0.25] {
        let (c, before) = (at(&with, x), at(&img, x));
        assert!(
            c[1] > before[1] + 60,
            "the particle is not seen through the hole at x = {x}: {c:?}, before {before:?}"
        );
    }
    let (yx, yy) = pixel_of(&camera, [0.25, 0.5, -2.0], size[0]);
    let y = px(&with, yx, yy);
    assert!(y[0] > 200 && y[1] > 200 && y[2] < 80, "in front: {y:?}");

    // Multisampled, the holes are the same: the first round(alpha·n) samples are kept.
    let g = gpu();
    let target = grotto_render::Target::new(&g.device, size, FORMAT, 4, None);
    let mut encoder = g.device.create_command_encoder(&Default::default());
    r.draw(&mut encoder, &target.views(), &mut tables, &wall_only, None);
    g.queue.submit([encoder.finish()]);
    let wall4 = image::RgbaImage::from_raw(
        size[0],
        size[1],
        target.read_rgba8(&g.device, &g.queue).unwrap(),
    )
    .unwrap();
    f.particles.clear();
    f.batches.clear();
    let mut encoder = g.device.create_command_encoder(&Default::default());
    r.draw(&mut encoder, &target.views(), &mut tables, &f, None);
    g.queue.submit([encoder.finish()]);
    let msaa = image::RgbaImage::from_raw(
        size[0],
        size[1],
        target.read_rgba8(&g.device, &g.queue).unwrap(),
    )
    .unwrap();
    for x in [0.75, -0.25] {
        assert!(
            close(at(&msaa, x), at(&wall4, x), 3),
            "MSAA hole at x = {x}"
        );
    }
    for x in [0.25, 1.25] {
        assert!(
            at(&msaa, x).iter().all(|&v| v > 150),
            "MSAA stripe at x = {x}"
        );
    }
}

/// S2 method 1 with a sea around an island: a 40 × 40 water plane at y = 0 with a red
/// flat-topped island 5 high at its centre, the camera out at sea looking down. The runtime
/// captures the scene over the water nearest the camera's start, not at the water's centre
/// (which is inside the island): the reflection right under the camera is the sky's colour along
/// the reflected ray, not the island's inside.
#[test]
fn water_around_an_island_reflects_the_sky_under_the_camera() {
    let mut e = Encoder::new();
    // The sea: a flat 32² grid, 40 units wide, centred on the origin.
    e.size(2, [32, 32, 1]);
    op_with(
        &mut e,
        "constant",
        0,
        &[("colour", P::Rgba([0.0, 0.0, 0.0, 1.0]))],
    );
    op_with(&mut e, "terrain", 0, &[("scale", P::Num(0.0))]);
    op_with(
        &mut e,
        "water_material",
        0,
        &[
            ("reflectivity", P::Num(1.0)),
            ("ripple_strength", P::Num(0.0)),
            ("capture_height", P::Num(1.0)),
        ],
    );
    op_with(
        &mut e,
        "object",
        0,
        &[
            ("scale", P::Num(40.0)),
            ("x", P::Num(-20.0)),
            ("z", P::Num(-20.0)),
        ],
    );
    // The island: a disc of radius 0.3 of 20 units raised to 6 (its foot 1 under the water).
    e.size(2, [32, 32, 1]);
    op_with(&mut e, "constant", 0, &[("colour", P::Rgba([1.0; 4]))]);
    op_with(
        &mut e,
        "falloff",
        0,
        &[("inner", P::Num(0.3)), ("outer", P::Num(0.32))],
    );
    op_with(&mut e, "threshold", 0, &[("level", P::Num(0.5))]);
    op_with(&mut e, "terrain", 0, &[("scale", P::Num(0.3))]);
    op_with(
        &mut e,
        "surface",
        0,
        &[("colour", P::Rgba([0.9, 0.05, 0.05, 1.0]))],
    );
    op_with(
        &mut e,
        "object",
        0,
        &[
            ("scale", P::Num(20.0)),
            ("x", P::Num(-10.0)),
            ("y", P::Num(-1.0)),
            ("z", P::Num(-10.0)),
        ],
    );
    op_with(&mut e, "group", 0b11, &[]);
    let keys = [[0.0, 14.0, 3.0, 0.0, 0.0, -1.0, -1.0, 0.0, 1.0, 0.0, 60.0]];
    op_with(&mut e, "camera_path", 0, &[("keys", P::Keys(&keys))]);
    e.size(2, [32, 32, 1]);
    e.op_defaults(op("sky"), 0).unwrap();
    op_with(&mut e, "scene", 0b11, &[("duration", P::Num(10.0))]);
    op_with(&mut e, "timeline", 0, &[]);
    e.output();
    let mut intro = intro(&e.finish());
    let frame = intro.frame(2.0);
    let capture = frame.capture.expect("the water captures the scene");
    // Over the water under the camera, 1 above the surface, outside the island.
    assert_eq!(capture.centre, [14.0, 1.0, 0.0]);
    let sky = intro
        .resource(frame.sky.unwrap())
        .and_then(Value::field)
        .unwrap()
        .clone();
    let mut r = renderer();
    let size = [64, 64];
    let img = render(&mut r, &mut intro, &frame, None, size);
    // The bottom rows look steeply down at the water just ahead of the camera.
    for (x, y) in [(32, 60), (16, 56), (48, 56)] {
        let d = ray(&frame, x, y, size);
        let reflected = Vec3::new(d.x, -d.y, d.z);
        let expected = sky_texel(&sky, reflected);
        let got = px(&img, x, y);
        assert!(
            close(got, expected, 12),
            "water at ({x}, {y}): {got:?}, the sky along the reflection {expected:?}"
        );
        assert!(
            u32::from(got[2]) > u32::from(got[0]),
            "red (the island) in the reflection at ({x}, {y}): {got:?}"
        );
    }
}

/// S1 cave caustics at full strength are bright lines, not a tint: where the pattern is 1 a floor
/// is several times brighter than without caustics, and a vertical wall (which the pattern,
/// projected along y, would only streak) is left as it is.
#[test]
fn full_caustics_light_floors_several_times_and_leave_walls() {
    let grey = SurfaceDesc {
        albedo: None,
        normal: None,
        colour: [0.1, 0.1, 0.1, 1.0],
        scale: 1.0,
        bump: 0.0,
        specular: 0.0,
        sharpness: 4.0,
    };
    let cave = |caustics| {
        MaterialDesc::Cave(grotto_runtime::scene::CaveDesc {
            ceiling: grey,
            floor: grey,
            wall: grey,
            layers: None,
            layers_strength: 0.0,
            layers_scale: 1.0,
            caustics,
            caustics_strength: 1.0,
            caustics_scale: 1.0,
            moisture: None,
            moisture_strength: 0.0,
            flat: 0.6,
        })
    };
    let ones = Field::from_vec(Shape::new(3, [4, 4, 4], 1), vec![1.0; 64]).unwrap();
    let mut r = renderer();
    let mut mean = |mesh: Mesh, caustics| {
        let mut tables = Tables {
            resources: vec![
                Arc::new(Value::Mesh(mesh)),
                Arc::new(Value::Field(ones.clone())),
            ],
            materials: vec![cave(caustics)],
            font: None,
        };
        let mut f = frame(view([0.0, 0.0, 0.0], [0.0, -0.5, -1.0]));
        f.objects.push(object(0, 0));
        let img = render(&mut r, &mut tables, &f, None, [48, 48]);
        let lit: Vec<f32> = img
            .pixels()
            .filter(|p| p.0[..3] != [0, 0, 0])
            .map(|p| luminance([p.0[0], p.0[1], p.0[2]]))
            .collect();
        assert!(lit.len() > 200, "{} pixels drawn", lit.len());
        lit.iter().sum::<f32>() / lit.len() as f32
    };
    let floor = || square([0.0, -1.5, -4.0], 3.0, true);
    let wall = || square([0.0, -1.0, -5.0], 3.0, false);
    let (plain, lit) = (mean(floor(), None), mean(floor(), Some(ResourceId(1))));
    assert!(lit > 3.0 * plain, "floor {plain} → {lit} with caustics");
    let (plain, lit) = (mean(wall(), None), mean(wall(), Some(ResourceId(1))));
    assert!((lit - plain).abs() < 0.01 * plain, "wall {plain} → {lit}");
}
