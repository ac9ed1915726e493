//! Simulation through bytecode (S3–S5): particles, elastic systems and boxes as operators in
//! scenes, played by `Intro`. Determinism in any query order and thread count, snapshots that
//! never change an answer, the emitter's bound, validation of huge requests, collisions in the
//! cave sample's volume over 60 s, a bouncing particle, and moisture written by a waterfall.

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test code; a failure is a test failure

mod common;

use std::sync::Arc;

use common::*;
use grotto_runtime::codec::CodecError;
use grotto_runtime::encode::ParamValue as P;
use grotto_runtime::ops::{Counted, TypeError};
use grotto_runtime::scene::frame::{Blend, Facing};
use grotto_runtime::scene::math;
use grotto_runtime::scene::parts::{Item, Objects};
use grotto_runtime::scene::sim::{Collider, Emitter, Simulated};
use grotto_runtime::{
    DecodeErrorKind, Encoder, Executor, Field, Intro, Limits, Program, Shape, ValidateErrorKind,
    Value, digest,
};

/// The cave sample's volume graph (`samples/rock_lump.json`): 3D midpoint noise (seed 71, smoothing
/// 1.6), a box blur (radius 0.03), a radial falloff (0.2 to 0.48), at `n³`; meshed there at 0.45.
fn cave_density(e: &mut Encoder, n: u32) {
    e.size(3, [n, n, n]);
    op_set(
        e,
        "midpoint",
        0,
        &[("seed", P::Num(71.0)), ("smoothing", P::Num(1.6))],
    );
    op_set(e, "blur", 0, &[("radius", P::Num(0.03))]);
    op_set(
        e,
        "falloff",
        0,
        &[("inner", P::Num(0.2)), ("outer", P::Num(0.48))],
    );
}

const CAVE_T: f32 = 0.45;

/// Slots of the cave program.
const DENSITY: u8 = 0;
const MOISTURE: u8 = 1;

/// A 60 s scene in the cave: its mesh as an object, and every simulated system colliding with
/// its volume — a waterfall wetting a moisture volume, a carpet draped over the rock, a liana,
/// a cobweb, a heap of boxes that explodes at 2 s, and (`ballistic`) a spray that collides with
/// nothing. Outputs: the timeline, the density, the moisture as the program made it.
fn cave_program(ballistic: bool) -> Vec<u8> {
    let mut e = Encoder::new();
    // The cave's mesh with its material (the moisture is the material's too). `store` keeps the
    // value on the stack for its first consumer.
    cave_density(&mut e, 32);
    e.store(DENSITY);
    op_set(
        &mut e,
        "marching_tetrahedra",
        0,
        &[("threshold", P::Num(CAVE_T))],
    );
    for _ in 0..3 {
        e.op_defaults(op("surface"), 0).unwrap();
    }
    e.size(3, [16, 16, 16]);
    op_set(
        &mut e,
        "constant",
        0,
        &[("colour", P::Rgba([0.0, 0.0, 0.0, 1.0]))],
    );
    e.store(MOISTURE);
    // Cave material inputs: ceiling, floor, wall, layers, caustics, moisture (bit 2 of the three
    // optional ones).
    op_set(&mut e, "cave_material", 0b100, &[]);
    e.op_defaults(op("object"), 0).unwrap();
    // Waterfall: volume + moisture (optional inputs 0 and 3).
    e.load(DENSITY);
    e.load(MOISTURE);
    op_set(
        &mut e,
        "particles",
        0b1001,
        &[
            ("count", P::Num(600.0)),
            ("rate", P::Num(120.0)),
            ("lifetime", P::Num(5.0)),
            ("x", P::Num(0.45)),
            ("y", P::Num(0.95)),
            ("z", P::Num(0.5)),
            ("dx", P::Num(0.1)),
            ("spread", P::Num(0.05)),
            ("threshold", P::Num(CAVE_T)),
            ("wetting", P::Num(0.2)),
        ],
    );
    // A carpet hung above the rock (it drapes over it), a liana and a cobweb.
    e.load(DENSITY);
    e.op_defaults(op("surface"), 0).unwrap();
    op_set(
        &mut e,
        "carpet",
        0b1,
        &[
            ("columns", P::Num(10.0)),
            ("rows", P::Num(10.0)),
            ("width", P::Num(0.3)),
            ("height", P::Num(0.4)),
            ("y", P::Num(0.97)),
            ("pitch", P::Num(-60.0)),
            ("threshold", P::Num(CAVE_T)),
        ],
    );
    e.load(DENSITY);
    e.op_defaults(op("surface"), 0).unwrap();
    op_set(
        &mut e,
        "liana",
        0b01,
        &[
            ("x", P::Num(0.3)),
            ("y", P::Num(0.95)),
            ("segments", P::Num(12.0)),
            ("threshold", P::Num(CAVE_T)),
        ],
    );
    e.load(DENSITY);
    e.op_defaults(op("surface"), 0).unwrap();
    op_set(
        &mut e,
        "cobweb",
        0b1,
        &[
            ("y", P::Num(0.9)),
            ("x", P::Num(0.7)),
            ("pitch", P::Num(-90.0)),
            ("threshold", P::Num(CAVE_T)),
        ],
    );
    e.load(DENSITY);
    e.op_defaults(op("surface"), 0).unwrap();
    op_set(
        &mut e,
        "boxes",
        0b1,
        &[
            ("y", P::Num(0.92)),
            ("explode_at", P::Num(2.0)),
            ("threshold", P::Num(CAVE_T)),
        ],
    );
    let mut inputs = 6;
    if ballistic {
        op_set(
            &mut e,
            "particles",
            0,
            &[
                ("vy", P::Num(0.5)),
                ("gravity", P::Num(1.0)),
                ("drag", P::Num(0.5)),
                ("blend", P::Num(1.0)),
            ],
        );
        inputs += 1;
    }
    op_set(&mut e, "group", ((1u16 << inputs) - 1) as u8, &[]);
    op_set(
        &mut e,
        "orbit",
        0,
        &[
            ("x", P::Num(0.5)),
            ("y", P::Num(0.5)),
            ("z", P::Num(0.5)),
            ("radius", P::Num(1.5)),
        ],
    );
    op_set(&mut e, "scene", 0b1, &[("duration", P::Num(60.0))]);
    op_set(&mut e, "timeline", 0, &[]);
    e.output();
    // The density and the moisture as made, for the checks.
    e.take(DENSITY);
    e.output();
    e.take(MOISTURE);
    e.output();
    e.finish()
}

fn intro_and_outputs(bytes: &[u8], threads: usize) -> (Intro, Vec<Value>) {
    let p = Program::load(bytes, &Limits::default()).unwrap_or_else(|e| panic!("{e}"));
    let out = Executor::with_threads(threads).run(&p).unwrap();
    (Intro::new(&out).unwrap(), out)
}

#[test]
fn no_particle_node_or_box_ends_a_step_inside_the_cave_over_sixty_seconds() {
    let (mut intro, out) = intro_and_outputs(&cave_program(false), 1);
    let collider = Collider {
        volume: Arc::new(out[1].clone()),
        threshold: CAVE_T,
        bounce: 0.0,
    };
    let probe = collider.probe().unwrap();
    let counts = intro.sim_counts(0).unwrap();
    assert_eq!(counts.systems, 5);
    assert_eq!(counts.boxes, 20);
    let (mut particles, mut vertices, mut bounced) = (0usize, 0usize, 0usize);
    // Per box: its height a step ago and whether it was last seen falling.
    let mut boxes: Vec<(f32, bool)> = Vec::new();
    for n in 0..=7200u32 {
        let f = intro.frame(n as f32 / 120.0);
        for (i, p) in f.particles.iter().enumerate() {
            assert!(
                !probe.inside(p.position),
                "step {n}: particle {i} inside at {:?}",
                p.position
            );
        }
        for (i, v) in f.vertices.iter().enumerate() {
            assert!(
                !probe.inside(v.position),
                "step {n}: node {i} inside at {:?}",
                v.position
            );
        }
        // The cave itself is object 0; the boxes follow it.
        for (i, o) in f.objects.iter().enumerate().skip(1) {
            let centre = [o.model[12], o.model[13], o.model[14]];
            assert!(
                !probe.inside(centre),
                "step {n}: box {i} inside at {centre:?}"
            );
        }
        particles = particles.max(f.particles.len());
        vertices = vertices.max(f.vertices.len());
        // The boxes do bounce off the rock: falling, then rising again after the blast.
        let heights: Vec<f32> = f.objects.iter().skip(1).map(|o| o.model[13]).collect();
        if boxes.is_empty() {
            boxes = heights.iter().map(|h| (*h, false)).collect();
        }
        for (b, h) in boxes.iter_mut().zip(&heights) {
            let dy = h - b.0;
            if n > 300 && b.1 && dy > 1e-5 {
                bounced += 1;
            }
            if dy.abs() > 1e-5 {
                b.1 = dy < 0.0;
            }
            b.0 = *h;
        }
    }
    println!(
        "cave, 60 s: up to {particles} particles and {vertices} moving vertices; {bounced} box bounces seen"
    );
    assert!(particles > 300, "the waterfall runs: {particles}");
    assert_eq!(vertices, 100 + 49 + 73, "carpet, liana and cobweb nodes");
    assert!(bounced > 0, "the boxes must hit the rock");
}

fn digests(intro: &mut Intro, times: &[f32]) -> Vec<u64> {
    times
        .iter()
        .map(|t| digest::frame(&intro.frame(*t)))
        .collect()
}

#[test]
fn frames_depend_on_t_alone_in_any_order_at_one_and_two_threads_with_or_without_snapshots() {
    let bytes = cave_program(true);
    let times: Vec<f32> = (0..=150).map(|i| i as f32 * 0.1).collect();
    let (mut forward, _) = intro_and_outputs(&bytes, 1);
    let expected = digests(&mut forward, &times);
    // The simulation moves: most frames differ.
    let distinct: std::collections::BTreeSet<_> = expected.iter().collect();
    assert!(distinct.len() > 140);
    // Backwards, the content made on two threads and the systems stepped on two.
    let (mut back, _) = intro_and_outputs(&bytes, 2);
    back.set_threads(2);
    for (i, t) in times.iter().enumerate().rev() {
        assert_eq!(
            digest::frame(&back.frame(*t)),
            expected[i],
            "backwards at {t}"
        );
    }
    // Seeking around, with and without snapshots, and at 60 fps in between.
    for snapshots in [true, false] {
        let (mut seek, _) = intro_and_outputs(&bytes, if snapshots { 1 } else { 2 });
        seek.set_snapshots(snapshots);
        seek.set_threads(if snapshots { 3 } else { 1 });
        for i in [120, 3, 80, 80, 0, 150, 47, 46, 149] {
            assert_eq!(
                digest::frame(&seek.frame(times[i])),
                expected[i],
                "seek to {} (snapshots {snapshots})",
                times[i]
            );
        }
        let (_, kept) = seek.sim_status(0).unwrap();
        assert_eq!(kept > 0, snapshots, "snapshots kept: {kept}");
    }
    let (mut fps, _) = intro_and_outputs(&bytes, 1);
    for k in 0..=600 {
        let t = if k % 6 == 0 {
            times[k / 6]
        } else {
            k as f32 / 60.0
        };
        let d = digest::frame(&fps.frame(t));
        if k % 6 == 0 {
            assert_eq!(d, expected[k / 6], "at 60 fps, t = {t}");
        }
    }
}

#[test]
fn the_live_particle_count_never_exceeds_the_emitters_bound() {
    // 50 slots, 400 births a second living 3 s: the bound is what limits them, closed-form and
    // stepped (against a volume that is all air).
    for stepped in [false, true] {
        let mut e = Encoder::new();
        if stepped {
            e.size(3, [8, 8, 8]);
            op_set(
                &mut e,
                "constant",
                0,
                &[("colour", P::Rgba([0.0, 0.0, 0.0, 1.0]))],
            );
        }
        op_set(
            &mut e,
            "particles",
            u8::from(stepped),
            &[
                ("count", P::Num(50.0)),
                ("rate", P::Num(400.0)),
                ("lifetime", P::Num(3.0)),
                ("start", P::Num(0.5)),
            ],
        );
        e.output();
        let out = run(&e.finish(), 1);
        let mut intro = play_objects(&out[0]);
        let mut most = 0;
        for n in 0..=960 {
            let f = intro.frame(n as f32 / 120.0);
            let live = f.particles.len();
            assert!(live <= 50, "{live} alive at step {n} (stepped: {stepped})");
            assert_eq!(f.batches.len(), 1);
            assert_eq!(f.batches[0].count as usize, live);
            if n < 60 {
                assert_eq!(live, 0, "nothing before the start");
            }
            most = most.max(live);
        }
        assert_eq!(most, 50, "the bound is reached (stepped: {stepped})");
    }
    // Without respawn, a burst of 30 that lives 1 s, then nothing.
    let mut e = Encoder::new();
    op_set(
        &mut e,
        "particles",
        0,
        &[
            ("count", P::Num(30.0)),
            ("rate", P::Num(0.0)),
            ("lifetime", P::Num(1.0)),
            ("lifetime_spread", P::Num(0.0)),
            ("respawn", P::Num(0.0)),
        ],
    );
    e.output();
    let mut intro = play_objects(&run(&e.finish(), 1)[0]);
    assert_eq!(intro.frame(0.0).particles.len(), 30);
    assert_eq!(intro.frame(0.99).particles.len(), 30);
    assert_eq!(intro.frame(1.0).particles.len(), 0);
    assert_eq!(intro.frame(5.0).particles.len(), 0);
}

fn refused(bytes: &[u8]) -> grotto_runtime::ValidateError {
    Program::load(bytes, &Limits::default()).expect_err("must be refused")
}

#[test]
fn a_billion_particles_or_a_million_seconds_of_simulation_are_refused_with_the_offset() {
    // 10⁹ particles in one emitter: the count's codec refuses it, at the parameter.
    let mut e = Encoder::new();
    e.op_defaults(op("particles"), 0).unwrap();
    e.output();
    let mut bytes = e.finish();
    // Opcode, presence byte, seed, then the count (a varint).
    let at = 5 + 3;
    let mut huge = Vec::new();
    grotto_runtime::codec::write_varint(&mut huge, 1_000_000_000);
    let mut old = 1;
    while bytes[at + old - 1] & 0x80 != 0 {
        old += 1;
    }
    bytes.splice(at..at + old, huge);
    let err = refused(&bytes);
    assert_eq!(err.offset as usize, at);
    assert!(matches!(
        err.kind,
        ValidateErrorKind::Decode(DecodeErrorKind::BadParam {
            param: 1,
            error: CodecError::OutOfRange
        })
    ));

    // 10⁹ particles over many emitters (8 groups of 8 × 2²⁰, then more): the group that first
    // passes `max_points` is refused.
    let mut e = Encoder::new();
    for _ in 0..2 {
        op_set(&mut e, "particles", 0, &[("count", P::Num(1_048_576.0))]);
    }
    let at = e.len() + 5;
    op_set(&mut e, "group", 0b11, &[]);
    e.output();
    let err = refused(&e.finish());
    assert_eq!(err.offset as usize, at);
    assert!(matches!(
        err.kind,
        ValidateErrorKind::Type(TypeError::TooMany {
            what: Counted::Points,
            found: 2_097_152,
            limit: 1_048_576
        })
    ));

    // An hour-long scene of a million points (4.3·10¹¹ point-steps): refused at the scene.
    let mut e = Encoder::new();
    op_set(&mut e, "particles", 0, &[("count", P::Num(1_000_000.0))]);
    e.op_defaults(op("orbit"), 0).unwrap();
    let at = e.len() + 5;
    op_set(&mut e, "scene", 0b1, &[("duration", P::Num(3600.0))]);
    e.output();
    let err = refused(&e.finish());
    assert_eq!(err.offset as usize, at);
    assert!(matches!(
        err.kind,
        ValidateErrorKind::Type(TypeError::TooMany {
            what: Counted::SimSteps,
            limit: 4_294_967_296,
            ..
        })
    ));
    // The same scene of 30 s fits.
    let mut e = Encoder::new();
    op_set(&mut e, "particles", 0, &[("count", P::Num(1_000_000.0))]);
    e.op_defaults(op("orbit"), 0).unwrap();
    op_set(&mut e, "scene", 0b1, &[("duration", P::Num(30.0))]);
    e.output();
    assert!(Program::load(&e.finish(), &Limits::default()).is_ok());
    // (10⁶ s of scene time cannot be written at all: a scene's duration is at most an hour,
    // which `tests/scenes.rs` checks.)
}

/// A floor: solid below y = 0.25 (a density ramp between samples 3 and 4 of 16).
fn floor() -> Arc<Value> {
    let n = 16usize;
    let data: Vec<f32> = (0..n * n * n)
        .map(|i| if (i / n) % n < 4 { 1.0 } else { 0.0 })
        .collect();
    Arc::new(Value::Field(
        Field::from_vec(Shape::new(3, [16, 16, 16], 1), data).unwrap(),
    ))
}

#[test]
fn a_particle_dropped_on_a_floor_bounces_lower_each_time() {
    let bounce = 0.8f32;
    let emitter = Emitter {
        seed: 0,
        count: 1,
        rate: 0.0,
        lifetime: 0.0,
        lifetime_spread: 0.0,
        start: 0.0,
        respawn: false,
        origin: [0.5, 0.75, 0.5],
        extent: [0.0; 3],
        surface: None,
        velocity: [0.0; 3],
        spread: 0.0,
        gravity: 1.0,
        drag: 0.0,
        size: [0.01; 2],
        colour: [[1.0; 4]; 2],
        spin: 0.0,
        texture: None,
        facing: Facing::Camera,
        blend: Blend::Alpha,
        collider: Some(Collider {
            volume: floor(),
            threshold: 0.5,
            bounce,
        }),
        moisture: None,
        wetting: 0.0,
    };
    let objects = Value::Object(Objects {
        items: vec![Item::Particles(Simulated {
            system: Arc::new(emitter),
            parent: math::IDENTITY,
        })],
    });
    let mut intro = play_objects(&objects);
    // The surface: where the density crosses ½, between samples 3 and 4.
    let surface = 3.5 / 16.0;
    let heights: Vec<f32> = (0..=960)
        .map(|n| intro.frame(n as f32 / 120.0).particles[0].position[1] - surface)
        .collect();
    assert!(heights.iter().all(|h| *h > -1e-3), "below the floor");
    // The tops of the bounces (local maxima after the first impact).
    let apexes: Vec<f32> = heights
        .windows(3)
        .filter(|w| w[1] > w[0] && w[1] >= w[2] && w[1] > 1e-3)
        .map(|w| w[1])
        .collect();
    println!("bounce heights above the floor: {apexes:?}");
    assert!(apexes.len() >= 3, "{apexes:?}");
    for w in apexes.windows(2) {
        assert!(w[1] < w[0], "each bounce lower: {apexes:?}");
        // The height goes with the square of the speed kept.
        let ratio = w[1] / w[0];
        assert!(
            (ratio - bounce * bounce).abs() < 0.08,
            "ratio {ratio}, expected ≈ {}",
            bounce * bounce
        );
    }
}

#[test]
fn a_waterfall_wets_the_moisture_volume_and_seeking_back_restores_it() {
    let (mut intro, out) = intro_and_outputs(&cave_program(false), 1);
    let original = out[2].field().unwrap().data().to_vec();
    let f = intro.frame(0.0);
    assert_eq!(f.updates.len(), 1);
    let id = f.updates[0].resource;
    assert_eq!(f.updates[0].version, 0, "untouched at the start");
    // The cave's material names the same resource as its moisture.
    let uses = intro.materials().iter().any(|m| match m {
        grotto_runtime::scene::MaterialDesc::Cave(c) => c.moisture == Some(id),
        _ => false,
    });
    assert!(uses, "the material reads the texture the waterfall writes");
    let f = intro.frame(10.0);
    let v10 = f.updates[0].version;
    assert_ne!(v10, 0);
    let wet = intro.resource(id).unwrap().field().unwrap().data().to_vec();
    let wetted = wet.iter().zip(&original).filter(|(a, b)| a > b).count();
    assert!(wetted > 0, "the waterfall wets some samples");
    assert!(wet.iter().all(|v| (0.0..=1.0).contains(v)));
    // Later it is wetter, with another version; going back gives the same data and version.
    let f = intro.frame(20.0);
    assert_ne!(f.updates[0].version, v10);
    let f = intro.frame(10.0);
    assert_eq!(f.updates[0].version, v10);
    assert_eq!(
        intro.resource(id).unwrap().field().unwrap().data(),
        &wet[..]
    );
    let f = intro.frame(0.0);
    assert_eq!(f.updates[0].version, 0);
    assert_eq!(
        intro.resource(id).unwrap().field().unwrap().data(),
        &original[..]
    );
}

#[test]
fn systems_under_a_transform_move_with_it() {
    let mut e = Encoder::new();
    op_set(
        &mut e,
        "particles",
        0,
        &[
            ("rate", P::Num(0.0)),
            ("lifetime", P::Num(0.0)),
            ("gravity", P::Num(0.0)),
            ("spread", P::Num(0.0)),
            // Additive: not sorted by depth, so both lists keep one order.
            ("blend", P::Num(1.0)),
        ],
    );
    e.op_defaults(op("surface"), 0).unwrap();
    e.op_defaults(op("carpet"), 0).unwrap();
    e.op_defaults(op("surface"), 0).unwrap();
    e.op_defaults(op("boxes"), 0).unwrap();
    op_set(&mut e, "group", 0b111, &[]);
    e.store(0);
    e.output();
    e.take(0);
    op_set(
        &mut e,
        "transform",
        0,
        &[("x", P::Num(10.0)), ("scale", P::Num(2.0))],
    );
    e.output();
    let out = run(&e.finish(), 1);
    let (mut plain, mut moved) = (play_objects(&out[0]), play_objects(&out[1]));
    for t in [0.0, 1.0, 6.0] {
        let (a, b) = (plain.frame(t), moved.frame(t));
        assert_eq!(a.particles.len(), b.particles.len());
        for (p, q) in a.particles.iter().zip(&b.particles) {
            let expect = [
                10.0 + 2.0 * p.position[0],
                2.0 * p.position[1],
                2.0 * p.position[2],
            ];
            assert!(math::length(math::sub(q.position, expect)) < 1e-4);
            assert!((q.size - 2.0 * p.size).abs() < 1e-6);
        }
        for (v, w) in a.vertices.iter().zip(&b.vertices) {
            let expect = [
                10.0 + 2.0 * v.position[0],
                2.0 * v.position[1],
                2.0 * v.position[2],
            ];
            assert!(math::length(math::sub(w.position, expect)) < 1e-4);
        }
        assert_eq!(a.objects.len(), 20);
        for (o, p) in a.objects.iter().zip(&b.objects) {
            assert!((p.model[12] - (10.0 + 2.0 * o.model[12])).abs() < 1e-4);
        }
    }
}
