//! Scene programs built with the runtime's encoder (shared by the player's tests and its
//! `demo_scenes` example).

#![allow(dead_code)] // reason: each test binary uses a different subset
#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test helpers, a failure is a test failure

use grotto_runtime::Encoder;
use grotto_runtime::encode::ParamValue as P;
use grotto_runtime::ops::ParamDefault;

pub fn op(name: &str) -> &'static grotto_runtime::OpDef {
    grotto_runtime::ops::by_name(name).unwrap_or_else(|| panic!("no operator {name}"))
}

/// Writes `name` with the given parameters (by name; the rest at their defaults).
pub fn op_with(e: &mut Encoder, name: &str, present: u8, set: &[(&str, P<'_>)]) {
    let def = op(name);
    let stops: Vec<Vec<[f32; 5]>> = def
        .params
        .iter()
        .filter_map(|p| match p.default {
            ParamDefault::Stops(s) => Some(
                s.iter()
                    .map(|s| s.map(grotto_runtime::codec::unorm8))
                    .collect(),
            ),
            _ => None,
        })
        .collect();
    let mut si = 0;
    let values: Vec<P<'_>> = def
        .params
        .iter()
        .map(|p| {
            let stop = matches!(p.default, ParamDefault::Stops(_));
            if let Some((_, v)) = set.iter().find(|(n, _)| *n == p.name) {
                si += usize::from(stop);
                return *v;
            }
            match p.default {
                ParamDefault::Num(v) => P::Num(v),
                ParamDefault::Rgba(c) => P::Rgba(c.map(grotto_runtime::codec::unorm8)),
                ParamDefault::Stops(_) => {
                    si += 1;
                    P::Stops(&stops[si - 1])
                }
                ParamDefault::Keys(k) => P::Keys(k),
                ParamDefault::Text(t) => P::Text(t),
                ParamDefault::Kernel {
                    dims,
                    taps,
                    weights,
                } => P::Kernel {
                    dims,
                    taps,
                    weights,
                },
            }
        })
        .collect();
    e.op(def, present, &values).unwrap();
}

/// A small intro: a spinning terrain under a sky, a moving camera, a caption, 3 s long, fading
/// in over its first second.
pub fn scene_program(colour: [f32; 4]) -> Vec<u8> {
    let mut e = Encoder::new();
    e.size(2, [24, 24, 1]);
    e.op_defaults(op("perlin"), 0).unwrap();
    e.op_defaults(op("terrain"), 0).unwrap();
    op_with(&mut e, "surface", 0, &[("colour", P::Rgba(colour))]);
    op_with(
        &mut e,
        "object",
        0,
        &[("scale", P::Num(4.0)), ("spin", P::Num(0.1))],
    );
    let keys = [
        [0.0, 2.0, 2.0, 6.0, 0.0, -0.4, -1.0, 0.0, 1.0, 0.0, 60.0],
        [3.0, 3.0, 2.5, 5.0, -0.2, -0.5, -1.0, 0.0, 1.0, 0.0, 50.0],
    ];
    op_with(&mut e, "camera_path", 0, &[("keys", P::Keys(&keys))]);
    e.size(2, [16, 16, 1]);
    e.op_defaults(op("sky"), 0).unwrap();
    op_with(
        &mut e,
        "scene",
        0b11,
        &[
            ("duration", P::Num(3.0)),
            ("fade_in", P::Num(1.0)),
            ("fade_out", P::Num(0.0)),
        ],
    );
    op_with(
        &mut e,
        "text",
        0,
        &[
            ("text", P::Text("GROTTO")),
            ("start", P::Num(0.5)),
            ("duration", P::Num(2.0)),
        ],
    );
    op_with(&mut e, "timeline", 1, &[]);
    e.output();
    e.finish()
}
