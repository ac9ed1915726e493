//! The scene half: the cost of one frame description (`Intro::frame_into`) for a scene of 20
//! objects with a camera path and a caption, and of building the `Intro` from a program's
//! outputs. Neither depends on the content's size (meshes and textures are only referenced).
//!
//! `cargo bench -p grotto-runtime-bench --bench scene`

use criterion::{Criterion, criterion_group, criterion_main};
use grotto_runtime::encode::ParamValue as P;
use grotto_runtime::{Encoder, Executor, Frame, Intro, Limits, OpDef, Program, ops};

#[path = "../common/crit.rs"]
mod crit;

fn op(name: &str) -> &'static OpDef {
    ops::by_name(name).unwrap_or_else(|| panic!("no operator {name}"))
}

/// `name` with `set` parameters (by name), the rest at their defaults (only scalar defaults are
/// needed here).
fn op_with(e: &mut Encoder, name: &str, present: u8, set: &[(&str, P<'_>)]) {
    let def = op(name);
    let values: Vec<P<'_>> = def
        .params
        .iter()
        .map(|p| {
            set.iter().find(|(n, _)| *n == p.name).map_or_else(
                || match p.default {
                    ops::ParamDefault::Num(v) => P::Num(v),
                    ops::ParamDefault::Rgba(c) => P::Rgba(c.map(grotto_runtime::codec::unorm8)),
                    ops::ParamDefault::Keys(k) => P::Keys(k),
                    ops::ParamDefault::Text(t) => P::Text(t),
                    _ => panic!("{name}.{}: set it", p.name),
                },
                |(_, v)| *v,
            )
        })
        .collect();
    e.op(def, present, &values)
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

criterion_group! { name = benches; config = crit::config(); targets = scene }
criterion_main!(benches);
