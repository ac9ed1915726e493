//! The scene half: the cost of one frame description (`Intro::frame_into`) for a scene of 20
//! objects with a camera path and a caption, and of building the `Intro` from a program's
//! outputs. Neither depends on the content's size (meshes and textures are only referenced).
//!
//! The simulation (issue 11): one step + frame description of a cave-like scene — 5,000
//! particles and three 32 × 32 carpets colliding with the cave sample's 64³ volume — on one and
//! two threads, the frame description alone, and seeking to 60 s from a cold start or back and
//! forth, with and without snapshots.
//!
//! `cargo bench -p grotto-runtime-bench --bench scene`
//! (`-- simulation` for the simulation's only; the cold seeks take about a minute each.)

use criterion::{Criterion, criterion_group, criterion_main};
use grotto_runtime::encode::ParamValue as P;
use grotto_runtime::{Encoder, Executor, Frame, Intro, Limits, OpDef, Program, ops};

#[path = "../common/crit.rs"]
mod crit;

fn op(name: &str) -> &'static OpDef {
    ops::by_name(name).unwrap_or_else(|| panic!("no operator {name}"))
}

/// `name` with `set` parameters (by name), the rest at their defaults.
fn op_with(e: &mut Encoder, name: &str, present: u8, set: &[(&str, P<'_>)]) {
    e.op_with(op(name), present, set)
        .unwrap_or_else(|err| panic!("{name}: {err}"));
}

/// A scene of 20 spinning terrain objects (three groups), a five-key camera path, a sky and a
/// caption, 30 s long.
fn twenty_objects() -> Intro {
    let mut e = Encoder::new();
    for group in [8usize, 8, 4] {
        for k in 0..group {
            e.size(2, [16, 16, 1]);
            e.op_defaults(op("perlin"), 0)
                .unwrap_or_else(|err| panic!("{err}"));
            e.op_defaults(op("terrain"), 0)
                .unwrap_or_else(|err| panic!("{err}"));
            op_with(&mut e, "surface", 0, &[]);
            op_with(
                &mut e,
                "object",
                0,
                &[("x", P::Num(k as f32)), ("spin", P::Num(0.25))],
            );
        }
        op_with(&mut e, "group", ((1u16 << group) - 1) as u8, &[]);
    }
    op_with(&mut e, "group", 0b111, &[]);
    let keys: Vec<[f32; 11]> = (0..5)
        .map(|i| {
            let f = i as f32;
            [
                f * 7.0,
                f,
                1.0 + 0.1 * f,
                3.0 - f * 0.5,
                0.0,
                -0.3,
                -1.0,
                0.0,
                1.0,
                0.0,
                60.0 - f,
            ]
        })
        .collect();
    op_with(&mut e, "camera_path", 0, &[("keys", P::Keys(&keys))]);
    e.size(2, [16, 16, 1]);
    e.op_defaults(op("sky"), 0)
        .unwrap_or_else(|err| panic!("{err}"));
    op_with(&mut e, "scene", 0b11, &[("duration", P::Num(30.0))]);
    op_with(
        &mut e,
        "text",
        0,
        &[
            ("text", P::Text("TWENTY OBJECTS")),
            ("duration", P::Num(30.0)),
        ],
    );
    op_with(&mut e, "timeline", 1, &[]);
    e.output();
    let program =
        Program::load(&e.finish(), &Limits::default()).unwrap_or_else(|err| panic!("{err}"));
    let out = Executor::new()
        .run(&program)
        .unwrap_or_else(|err| panic!("{err}"));
    Intro::new(&out).unwrap_or_else(|err| panic!("{err}"))
}

fn scene(c: &mut Criterion) {
    let mut intro = twenty_objects();
    let mut frame = Frame::default();
    intro.frame_into(1.0, &mut frame);
    assert_eq!((frame.objects.len(), frame.glyphs.len()), (20, 13));
    let mut g = c.benchmark_group("scene");
    let mut t = 0.0f32;
    g.bench_function("frame_into, 20 objects + caption", |b| {
        b.iter(|| {
            t = (t + 1.0 / 60.0) % 30.0;
            intro.frame_into(t, &mut frame);
            frame.objects.len()
        })
    });
    g.finish();
}

/// The cave sample's volume (`samples/rock_lump.json`: midpoint noise, blur, falloff) at 64³, its
/// marching-tetrahedra mesh as an object, a waterfall of 5,000 particles (1,000 born a second,
/// living 5 s) and three 32 × 32 carpets hung over the rock, all colliding with the volume;
/// 600 s long.
fn cave_scene() -> Intro {
    let mut e = Encoder::new();
    e.size(3, [64, 64, 64]);
    op_with(
        &mut e,
        "midpoint",
        0,
        &[
            ("seed", P::Num(71.0)),
            ("smoothing", P::Num(1.6)),
            ("range", P::Num(1.0)),
        ],
    );
    op_with(
        &mut e,
        "blur",
        0,
        &[("radius", P::Num(0.03)), ("passes", P::Num(1.0))],
    );
    op_with(
        &mut e,
        "falloff",
        0,
        &[
            ("inner", P::Num(0.2)),
            ("outer", P::Num(0.48)),
            ("exponent", P::Num(1.0)),
        ],
    );
    e.store(0);
    op_with(
        &mut e,
        "marching_tetrahedra",
        0,
        &[("threshold", P::Num(0.45)), ("smoothing", P::Num(1.0))],
    );
    op_with(&mut e, "surface", 0, &[]);
    op_with(&mut e, "object", 0, &[]);
    e.load(0);
    op_with(
        &mut e,
        "particles",
        0b1,
        &[
            ("count", P::Num(5000.0)),
            ("rate", P::Num(1000.0)),
            ("lifetime", P::Num(5.0)),
            ("lifetime_spread", P::Num(0.0)),
            ("x", P::Num(0.35)),
            ("y", P::Num(0.95)),
            ("dx", P::Num(0.3)),
            ("threshold", P::Num(0.45)),
        ],
    );
    for (k, x) in [0.25f32, 0.5, 0.75].into_iter().enumerate() {
        e.load(0);
        op_with(&mut e, "surface", 0, &[]);
        op_with(
            &mut e,
            "carpet",
            0b1,
            &[
                ("columns", P::Num(32.0)),
                ("rows", P::Num(32.0)),
                ("width", P::Num(0.2)),
                ("height", P::Num(0.35)),
                ("x", P::Num(x)),
                ("y", P::Num(0.97)),
                ("z", P::Num(0.4 + 0.1 * k as f32)),
                ("pitch", P::Num(-60.0)),
                ("threshold", P::Num(0.45)),
            ],
        );
    }
    e.take(0);
    e.output();
    op_with(&mut e, "group", 0b11111, &[]);
    op_with(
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
    op_with(&mut e, "scene", 0b1, &[("duration", P::Num(600.0))]);
    e.output();
    let program =
        Program::load(&e.finish(), &Limits::default()).unwrap_or_else(|err| panic!("{err}"));
    let out = Executor::with_threads(2)
        .run(&program)
        .unwrap_or_else(|err| panic!("{err}"));
    Intro::new(&out).unwrap_or_else(|err| panic!("{err}"))
}

fn simulation(c: &mut Criterion) {
    let pristine = cave_scene();
    let counts = pristine.sim_counts(0).unwrap_or_default();
    assert_eq!((counts.particles, counts.nodes), (5000, 3 * 1024));
    let mut g = c.benchmark_group("simulation");
    for threads in [1, 2] {
        let mut intro = pristine.clone();
        intro.set_snapshots(false);
        intro.set_threads(threads);
        let mut frame = Frame::default();
        // Past the first seconds: every slot full, the carpets on the rock.
        let mut step = 1200u32;
        intro.frame_into(step as f32 / 120.0, &mut frame);
        assert_eq!(frame.particles.len(), 5000);
        assert_eq!(frame.vertices.len(), 3 * 1024);
        g.bench_function(
            format!("step + frame, 5000 particles + 3 carpets 32², {threads} thread(s)"),
            |b| {
                b.iter(|| {
                    step += 1;
                    intro.frame_into(step as f32 / 120.0, &mut frame);
                    frame.particles.len()
                })
            },
        );
        if threads == 1 {
            g.bench_function("frame only (no step), same scene", |b| {
                b.iter(|| {
                    intro.frame_into(step as f32 / 120.0, &mut frame);
                    frame.particles.len()
                })
            });
        }
    }
    for snapshots in [true, false] {
        let label = if snapshots { "with" } else { "without" };
        g.bench_function(
            format!("seek to 60 s from a cold start, {label} snapshots"),
            |b| {
                b.iter_batched(
                    || {
                        let mut intro = pristine.clone();
                        intro.set_snapshots(snapshots);
                        (intro, Frame::default())
                    },
                    |(mut intro, mut frame)| {
                        intro.frame_into(60.0, &mut frame);
                        frame.particles.len()
                    },
                    criterion::BatchSize::PerIteration,
                )
            },
        );
    }
    for snapshots in [true, false] {
        let label = if snapshots { "with" } else { "without" };
        let mut intro = pristine.clone();
        intro.set_snapshots(snapshots);
        let mut frame = Frame::default();
        intro.frame_into(60.0, &mut frame);
        g.bench_function(
            format!("seek 60 s → 30.5 s → 60 s, {label} snapshots"),
            |b| {
                b.iter(|| {
                    intro.frame_into(30.5, &mut frame);
                    intro.frame_into(60.0, &mut frame);
                    frame.particles.len()
                })
            },
        );
    }
    g.finish();
}

criterion_group! { name = benches; config = crit::config(); targets = scene, simulation }
criterion_main!(benches);
