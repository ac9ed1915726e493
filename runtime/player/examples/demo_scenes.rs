//! Writes a demo program of three scenes at the thesis's sizes — a 256² terrain (130,050
//! triangles) with altitude/steepness gradients, a sky and height fog; a seaside terrain with
//! water reflecting the captured scene, rippled; the inside of a marching-cubes cave with the cave
//! material (bump-mapped ceiling, floor and walls, layers, caustics, moisture) — joined with fades
//! and a caption. For measuring the player (frame times per scene, start-up), not an artistic
//! sample (issue 13 makes those):
//!
//!     cargo run --release -p grotto-player --example demo_scenes -- target/demo.gbc
//!     target/release/grotto-player target/demo.gbc --frames target/demo --fps 5 --stats target/demo.csv

#![allow(clippy::print_stdout, clippy::unwrap_used, clippy::expect_used)] // reason: a tool example

#[path = "../tests/common/program.rs"]
mod program;

use grotto_runtime::Encoder;
use grotto_runtime::encode::ParamValue as P;
use program::*;

/// A 256² terrain object of the given noise, material already on the stack.
fn terrain(e: &mut Encoder, scale: f32, seed: f32, height: f32) {
    e.size(2, [256, 256, 1]);
    op_with(
        e,
        "perlin",
        0,
        &[("scale", P::Num(scale)), ("seed", P::Num(seed))],
    );
    op_with(e, "terrain", 0, &[("scale", P::Num(height))]);
}

fn surface(e: &mut Encoder, seed: f32, colour: [f32; 4]) {
    e.size(2, [256, 256, 1]);
    op_with(
        e,
        "perlin",
        0,
        &[("scale", P::Num(8.0)), ("seed", P::Num(seed))],
    );
    op_with(
        e,
        "perlin",
        0,
        &[("scale", P::Num(16.0)), ("seed", P::Num(seed + 1.0))],
    );
    e.op_defaults(op("normal_map"), 0).unwrap();
    op_with(
        e,
        "surface",
        0b11,
        &[("colour", P::Rgba(colour)), ("scale", P::Num(0.5))],
    );
}

fn scene(e: &mut Encoder, duration: f32, keys: &[[f32; 11]], fog: f32, far: f32) {
    op_with(e, "camera_path", 0, &[("keys", P::Keys(keys))]);
    e.size(2, [128, 128, 1]);
    e.op_defaults(op("sky"), 0).unwrap();
    op_with(
        e,
        "scene",
        0b11,
        &[
            ("duration", P::Num(duration)),
            ("fog_density", P::Num(fog)),
            ("fog_falloff", P::Num(1.5)),
            ("far", P::Num(far)),
        ],
    );
}

fn main() {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "target/demo.gbc".into());
    let mut e = Encoder::new();

    // Mountains: terrain material, sky, fog, a bird's-eye path.
    terrain(&mut e, 4.0, 1.0, 0.25);
    op_with(&mut e, "terrain_material", 0, &[("high", P::Num(0.25))]);
    op_with(&mut e, "object", 0, &[("scale", P::Num(16.0))]);
    let keys = [
        [0.0, 2.0, 6.0, 20.0, 0.3, -0.3, -1.0, 0.0, 1.0, 0.0, 60.0],
        [6.0, 14.0, 5.0, 18.0, -0.2, -0.35, -1.0, 0.0, 1.0, 0.0, 60.0],
    ];
    scene(&mut e, 6.0, &keys, 0.05, 64.0);

    // Seaside: low hills and a sea plane reflecting the captured scene, rippled.
    terrain(&mut e, 2.0, 7.0, 0.15);
    surface(&mut e, 20.0, [0.45, 0.55, 0.3, 1.0]);
    op_with(
        &mut e,
        "object",
        0,
        &[("scale", P::Num(16.0)), ("y", P::Num(-0.6))],
    );
    e.size(2, [2, 2, 1]);
    e.op_defaults(op("constant"), 0).unwrap();
    e.op_defaults(op("terrain"), 0).unwrap();
    e.size(3, [64, 64, 16]);
    op_with(&mut e, "perlin", 0, &[("scale", P::Num(4.0))]);
    op_with(
        &mut e,
        "water_material",
        0b01,
        &[("ripple_scale", P::Num(0.5))],
    );
    op_with(
        &mut e,
        "object",
        0,
        &[
            ("scale", P::Num(40.0)),
            ("x", P::Num(-12.0)),
            ("z", P::Num(-12.0)),
        ],
    );
    op_with(&mut e, "group", 0b11, &[]);
    let keys = [
        [0.0, 8.0, 3.0, 22.0, 0.0, -0.25, -1.0, 0.0, 1.0, 0.0, 60.0],
        [6.0, 6.0, 1.5, 12.0, 0.2, -0.3, -1.0, 0.0, 1.0, 0.0, 50.0],
    ];
    scene(&mut e, 6.0, &keys, 0.02, 64.0);

    // Cave: the inside of a lumpy ball carved from noise, seen from its middle.
    e.size(3, [96, 96, 96]);
    op_with(
        &mut e,
        "perlin",
        0,
        &[("scale", P::Num(3.0)), ("seed", P::Num(4.0))],
    );
    op_with(
        &mut e,
        "falloff",
        0,
        &[("inner", P::Num(0.2)), ("outer", P::Num(0.48))],
    );
    e.op_defaults(op("invert"), 0).unwrap();
    op_with(&mut e, "marching_cubes", 0, &[("threshold", P::Num(0.75))]);
    surface(&mut e, 30.0, [0.35, 0.4, 0.5, 1.0]);
    surface(&mut e, 40.0, [0.6, 0.45, 0.3, 1.0]);
    surface(&mut e, 50.0, [0.55, 0.55, 0.5, 1.0]);
    e.size(1, [256, 1, 1]);
    op_with(&mut e, "perlin", 0, &[("scale", P::Num(16.0))]);
    e.size(3, [64, 64, 32]);
    op_with(&mut e, "perlin", 0, &[("scale", P::Num(4.0))]);
    e.size(3, [32, 32, 32]);
    op_with(&mut e, "perlin", 0, &[("scale", P::Num(2.0))]);
    op_with(&mut e, "cave_material", 0b111, &[]);
    op_with(&mut e, "object", 0, &[("scale", P::Num(12.0))]);
    let keys = [
        [0.0, 6.0, 6.0, 6.0, 1.0, -0.1, -0.3, 0.0, 1.0, 0.0, 75.0],
        [6.0, 6.0, 6.2, 6.0, -0.5, -0.2, -1.0, 0.0, 1.0, 0.0, 75.0],
    ];
    scene(&mut e, 6.0, &keys, 0.03, 32.0);

    op_with(&mut e, "sequence", 0b111, &[]);
    op_with(
        &mut e,
        "text",
        0,
        &[
            ("text", P::Text("GROTTO")),
            ("start", P::Num(1.0)),
            ("duration", P::Num(3.0)),
        ],
    );
    op_with(&mut e, "timeline", 1, &[]);
    e.output();
    let bytes = e.finish();
    std::fs::write(&out, &bytes).unwrap();
    println!("{out}: {} bytes", bytes.len());
}
