//! Small scenes rendered offscreen (lavapipe on CI) and compared with PNGs in
//! `tests/snapshots/`: a per-pixel threshold plus a capped count of differing pixels, since
//! lavapipe is not bit-exact across CPUs. `UPDATE_SNAPSHOTS=1` rewrites them (look at them before
//! committing); a failure writes `NAME.new.png` and `NAME.diff.png`.

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test code; a failure is a test failure

mod common;

use std::sync::Arc;

use common::*;
use grotto_render::Tables;
use grotto_runtime::encode::ParamValue as P;
use grotto_runtime::field::Mesh;
use grotto_runtime::scene::{
    Blend, CameraDesc, CaveDesc, DrawObject, Facing, Fog, Light, MaterialDesc, MaterialId,
    Particle, ParticleBatch, Reflection, ResourceId, SurfaceDesc, View, WaterDesc, math,
};
use grotto_runtime::{Encoder, Frame, Value};

const SIZE: [u32; 2] = [160, 90];
/// Channel difference a pixel may have, and how many pixels may have more.
const THRESHOLD: u8 = 3;
const MAX_FAILED: usize = 24;

/// Textures from the runtime: a grey albedo, its normal map, 1D layers, 3D caustics and
/// moisture, 3D ripple heights, a sprite, and the default sky.
fn textures() -> Vec<Arc<Value>> {
    let mut e = Encoder::new();
    e.size(2, [64, 64, 1]);
    op_with(&mut e, "perlin", 0, &[]);
    e.output();
    op_with(&mut e, "perlin", 0, &[("seed", P::Num(3.0))]);
    e.op_defaults(op("normal_map"), 0).unwrap();
    e.output();
    e.size(1, [64, 1, 1]);
    op_with(&mut e, "perlin", 0, &[]);
    e.output();
    e.size(3, [32, 32, 16]);
    op_with(&mut e, "perlin", 0, &[]);
    e.output();
    e.size(3, [16, 16, 16]);
    op_with(&mut e, "perlin", 0, &[("seed", P::Num(9.0))]);
    e.output();
    e.size(3, [32, 32, 8]);
    op_with(&mut e, "perlin", 0, &[("seed", P::Num(5.0))]);
    e.output();
    e.size(2, [32, 32, 1]);
    op_with(&mut e, "voronoi", 0, &[]);
    e.output();
    e.size(2, [32, 32, 1]);
    e.op_defaults(op("sky"), 0).unwrap();
    e.output();
    run(&e.finish())
}

/// Texture indices in `textures()`.
const ALBEDO: u32 = 0;
const NORMAL: u32 = 1;
const LAYERS: u32 = 2;
const CAUSTICS: u32 = 3;
const MOISTURE: u32 = 4;
const RIPPLES: u32 = 5;
const SPRITE: u32 = 6;
const SKY: u32 = 7;

fn camera(eye: [f32; 3], forward: [f32; 3]) -> CameraDesc {
    let v = View {
        position: eye,
        forward: math::normalise_or(forward, [0.0, 0.0, -1.0]),
        up: [0.0, 1.0, 0.0],
        fov_y: 70f32.to_radians(),
    };
    CameraDesc {
        view: v,
        view_matrix: v.view_matrix(),
        near: 0.02,
        far: 80.0,
    }
}

fn frame(camera: CameraDesc) -> Frame {
    Frame {
        camera,
        light: Light {
            direction: math::normalise_or([0.4, 0.8, 0.3], [0.0, 1.0, 0.0]),
            colour: [1.0, 0.95, 0.85],
            ambient: [0.15, 0.17, 0.2],
        },
        fog: Fog {
            colour: [0.5, 0.55, 0.6],
            density: 0.0,
            falloff: 0.0,
            base: 0.0,
        },
        scene: Some(0),
        ..Frame::default()
    }
}

fn surface(colour: [f32; 4], textured: bool) -> SurfaceDesc {
    SurfaceDesc {
        albedo: textured.then_some(ResourceId(ALBEDO)),
        normal: textured.then_some(ResourceId(NORMAL)),
        colour,
        scale: 0.6,
        bump: 1.0,
        specular: 0.3,
        sharpness: 4.0,
    }
}

/// The inside of a box `[−w, w] × [0, h] × [−d, d]`: six faces whose normals point inward and
/// whose triangles wind counter-clockwise seen from inside (front faces, as the runtime's meshes
/// wind them seen from the side their normals point to).
fn room(w: f32, h: f32, d: f32) -> Mesh {
    let mut m = Mesh::default();
    let mut quad = |corners: [[f32; 3]; 4], n: [f32; 3]| {
        let base = m.positions.len() as u32;
        m.positions.extend_from_slice(&corners);
        m.normals.extend_from_slice(&[n; 4]);
        m.indices
            .extend_from_slice(&[0, 2, 1, 0, 3, 2].map(|i| base + i));
    };
    quad(
        [[-w, 0.0, -d], [w, 0.0, -d], [w, 0.0, d], [-w, 0.0, d]],
        [0.0, 1.0, 0.0],
    );
    quad(
        [[-w, h, -d], [-w, h, d], [w, h, d], [w, h, -d]],
        [0.0, -1.0, 0.0],
    );
    quad(
        [[-w, 0.0, -d], [-w, h, -d], [w, h, -d], [w, 0.0, -d]],
        [0.0, 0.0, 1.0],
    );
    quad(
        [[-w, 0.0, d], [w, 0.0, d], [w, h, d], [-w, h, d]],
        [0.0, 0.0, -1.0],
    );
    quad(
        [[-w, 0.0, -d], [-w, 0.0, d], [-w, h, d], [-w, h, -d]],
        [1.0, 0.0, 0.0],
    );
    quad(
        [[w, 0.0, -d], [w, h, -d], [w, h, d], [w, 0.0, d]],
        [-1.0, 0.0, 0.0],
    );
    m
}

fn square(y: f32, half: f32) -> Mesh {
    Mesh {
        positions: vec![
            [-half, y, -half],
            [-half, y, half],
            [half, y, half],
            [half, y, -half],
        ],
        normals: vec![[0.0, 1.0, 0.0]; 4],
        uvs: vec![],
        indices: vec![0, 1, 2, 0, 2, 3],
    }
}

fn tables(meshes: Vec<Mesh>, materials: Vec<MaterialDesc>) -> Tables {
    let mut resources = textures();
    resources.extend(meshes.into_iter().map(|m| Arc::new(Value::Mesh(m))));
    Tables {
        resources,
        materials,
        font: None,
    }
}

fn object(mesh: u32, material: u32, phase: [f32; 2]) -> DrawObject {
    DrawObject {
        mesh: ResourceId(mesh),
        material: MaterialId(material),
        model: math::IDENTITY,
        phase,
    }
}

/// S1 cave variant seen from inside: floor, walls and ceiling by the normal, with bump maps,
/// layers, caustics and moisture, in a little fog.
#[test]
fn cave_from_inside() {
    let cave = MaterialDesc::Cave(CaveDesc {
        ceiling: surface([0.35, 0.4, 0.5, 1.0], true),
        floor: surface([0.6, 0.45, 0.3, 1.0], true),
        wall: surface([0.55, 0.55, 0.5, 1.0], true),
        layers: Some(ResourceId(LAYERS)),
        layers_strength: 0.6,
        layers_scale: 0.5,
        caustics: Some(ResourceId(CAUSTICS)),
        caustics_strength: 0.8,
        caustics_scale: 0.4,
        moisture: Some(ResourceId(MOISTURE)),
        moisture_strength: 0.7,
        flat: 0.6,
    });
    let mut t = tables(vec![room(3.0, 2.5, 3.0)], vec![cave]);
    let mut f = frame(camera([-1.5, 1.4, 2.2], [0.8, -0.25, -1.0]));
    f.objects.push(object(8, 0, [0.3, 0.0]));
    f.fog.density = 0.08;
    let mut r = renderer();
    let img = render(&mut r, &mut t, &f, None, SIZE);
    snapshot(&img, "cave_from_inside", THRESHOLD, MAX_FAILED);
    // The caustics move with the phase.
    f.objects[0].phase[0] = 0.7;
    let moved = render(&mut r, &mut t, &f, None, SIZE);
    let changed = img
        .pixels()
        .zip(moved.pixels())
        .filter(|(a, b)| a != b)
        .count();
    assert!(changed > 1000, "caustics did not move ({changed} pixels)");
}

/// S6: rippled water reflecting the scene captured around it (a wall and the sky).
#[test]
fn water_with_ripples_reflects_the_capture() {
    let water = MaterialDesc::Water(WaterDesc {
        ripples: Some(ResourceId(RIPPLES)),
        reflection: Reflection::Capture,
        colour: [0.02, 0.08, 0.1, 0.8],
        reflectivity: 0.3,
        ripple_scale: 0.5,
        ripple_strength: 1.0,
    });
    let wall = MaterialDesc::Triplanar(surface([0.8, 0.5, 0.3, 1.0], true));
    let mut t = tables(
        vec![square(0.0, 8.0), room(4.0, 3.0, 4.0)],
        vec![water, wall],
    );
    let mut f = frame(camera([0.0, 1.2, 3.5], [0.0, -0.3, -1.0]));
    f.sky = Some(ResourceId(SKY));
    // The room's far half only: a wall behind the water, open to the sky.
    f.objects.push(object(8, 0, [0.0, 0.4]));
    let mut wall_object = object(9, 1, [0.0; 2]);
    wall_object.model = math::trs([0.0, -0.5, -9.0], 0.0, 0.0, 0.0, 1.0);
    f.objects.push(wall_object);
    f.capture = Some(grotto_runtime::scene::Capture {
        key: 0,
        centre: [0.0, 0.5, 0.0],
    });
    let mut r = renderer();
    let img = render(&mut r, &mut t, &f, None, SIZE);
    snapshot(&img, "water_with_ripples", THRESHOLD, MAX_FAILED);
    // The ripples move through their third axis.
    f.objects[0].phase[1] = 0.9;
    let moved = render(&mut r, &mut t, &f, None, SIZE);
    let changed = img
        .pixels()
        .zip(moved.pixels())
        .filter(|(a, b)| a != b)
        .count();
    assert!(changed > 500, "ripples did not move ({changed} pixels)");
}

/// S3: sprites facing the camera (alpha), fixed tufts on the floor, additive glints.
#[test]
fn particles_over_a_room() {
    let wall = MaterialDesc::Triplanar(surface([0.4, 0.4, 0.45, 1.0], true));
    let mut t = tables(vec![room(3.0, 2.5, 3.0)], vec![wall]);
    let mut f = frame(camera([0.0, 1.3, 2.5], [0.0, -0.2, -1.0]));
    f.objects.push(object(8, 0, [0.0; 2]));
    let mut add = |p: Particle| f.particles.push(p);
    for i in 0..12 {
        let x = i as f32 * 0.45 - 2.5;
        add(Particle {
            position: [x, 1.6 + 0.2 * (i as f32).sin(), -1.5],
            size: 0.5,
            colour: [0.9, 0.95, 1.0, 0.8],
            normal: [0.0, 0.0, 1.0],
            angle: i as f32,
        });
    }
    for i in 0..10 {
        add(Particle {
            position: [i as f32 * 0.5 - 2.2, 0.15, -0.5 - 0.2 * (i % 3) as f32],
            size: 0.3,
            colour: [0.2, 0.6, 0.15, 1.0],
            normal: [0.3, 0.2, 1.0],
            angle: 0.0,
        });
    }
    for i in 0..8 {
        add(Particle {
            position: [i as f32 * 0.6 - 2.0, 0.8, -2.0],
            size: 0.25,
            colour: [1.0, 0.7, 0.3, 0.7],
            normal: [0.0, 0.0, 1.0],
            angle: 0.0,
        });
    }
    let batch = |texture, facing, blend, first, count| ParticleBatch {
        texture,
        facing,
        blend,
        first,
        count,
    };
    f.batches = vec![
        batch(
            Some(ResourceId(SPRITE)),
            Facing::Camera,
            Blend::Alpha,
            0,
            12,
        ),
        batch(None, Facing::Fixed, Blend::Alpha, 12, 10),
        batch(None, Facing::Camera, Blend::Additive, 22, 8),
    ];
    let mut r = renderer();
    let img = render(&mut r, &mut t, &f, None, SIZE);
    snapshot(&img, "particles_over_a_room", THRESHOLD, MAX_FAILED);
}

/// Terrain coloured by its altitude and steepness gradients, under the sky, in height fog,
/// with a caption: a program run by the runtime, played through its intro.
#[test]
fn terrain_with_gradients_fog_and_a_caption() {
    let mut e = Encoder::new();
    e.size(2, [64, 64, 1]);
    op_with(&mut e, "perlin", 0, &[]);
    op_with(&mut e, "terrain", 0, &[("scale", P::Num(0.3))]);
    op_with(&mut e, "terrain_material", 0, &[("high", P::Num(0.3))]);
    op_with(&mut e, "object", 0, &[("scale", P::Num(8.0))]);
    let keys = [[0.0, 4.0, 2.2, 9.0, 0.0, -0.35, -1.0, 0.0, 1.0, 0.0, 55.0]];
    op_with(&mut e, "camera_path", 0, &[("keys", P::Keys(&keys))]);
    e.size(2, [32, 32, 1]);
    e.op_defaults(op("sky"), 0).unwrap();
    op_with(
        &mut e,
        "scene",
        0b11,
        &[
            ("duration", P::Num(4.0)),
            ("fog_density", P::Num(0.25)),
            ("fog_falloff", P::Num(2.0)),
            ("fog_base", P::Num(0.0)),
        ],
    );
    op_with(
        &mut e,
        "text",
        0,
        &[
            ("text", P::Text("GROTTO")),
            ("y", P::Num(0.2)),
            ("size", P::Num(0.12)),
            ("start", P::Num(0.0)),
            ("duration", P::Num(4.0)),
            ("fade", P::Num(0.0)),
        ],
    );
    op_with(&mut e, "timeline", 1, &[]);
    e.output();
    let mut intro = intro(&e.finish());
    let frame = intro.frame(2.0);
    let mut r = renderer();
    let img = render(&mut r, &mut intro, &frame, None, SIZE);
    // Every pixel is terrain, sky or caption: no holes of the clear colour along the ridges.
    let holes = img.pixels().filter(|p| p.0[..3] == [0, 0, 0]).count();
    assert_eq!(holes, 0, "{holes} pixels show the clear colour");
    snapshot(&img, "terrain_fog_caption", THRESHOLD, MAX_FAILED);
}
