//! Scene programs built with the runtime's encoder (shared by the player's tests and its
//! `demo_scenes` example).

#![allow(dead_code)] // reason: each test binary uses a different subset
#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test helpers, a failure is a test failure

use grotto_runtime::Encoder;
use grotto_runtime::encode::ParamValue as P;

pub fn op(name: &str) -> &'static grotto_runtime::OpDef {
    grotto_runtime::ops::by_name(name).unwrap_or_else(|| panic!("no operator {name}"))
}

/// Writes `name` with the given parameters (by name; the rest at their defaults).
pub fn op_with(e: &mut Encoder, name: &str, present: u8, set: &[(&str, P<'_>)]) {
    e.op_with(op(name), present, set)
        .unwrap_or_else(|err| panic!("{name}: {err}"));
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
