//! Every 2D and 3D generator tiles: across the seam between the last and the first sample of each
//! axis, the field is no rougher than between interior neighbours.
//!
//! Roughness along an axis is the mean absolute difference of neighbouring samples. The bound:
//! `seam ≤ 1.5 · interior + 1e-6`. A field that does not tile has a jump at the seam of the order of
//! its whole range, many times its interior roughness, so the bound separates the two cases with a
//! wide margin (see `the_seam_metric_catches_a_field_that_does_not_tile`).

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test code; a failure is a test failure

mod common;

use common::*;
use grotto_runtime::{Encoder, Field, Kind, OPS, Shape};

const BOUND: f64 = 1.5;

/// (interior, seam) roughness along `axis`, over every line of the field and every channel.
fn roughness(f: &Field, axis: usize) -> (f64, f64) {
    let s = f.shape();
    let n = s.size[axis] as i64;
    let (mut interior, mut seam, mut lines) = (0.0f64, 0.0f64, 0.0f64);
    let [w, h, d] = s.size.map(i64::from);
    for z in 0..d {
        for y in 0..h {
            for x in 0..w {
                let at = [x, y, z];
                if at[axis] != 0 {
                    continue;
                }
                lines += 1.0;
                for c in 0..s.channels as usize {
                    let value = |i: i64| {
                        let mut p = at;
                        p[axis] = i;
                        f64::from(f.at(p[0], p[1], p[2], c))
                    };
                    let mut sum = 0.0;
                    for i in 0..n - 1 {
                        sum += (value(i + 1) - value(i)).abs();
                    }
                    interior += sum / (n - 1) as f64;
                    seam += (value(0) - value(n - 1)).abs();
                }
            }
        }
    }
    (interior / lines, seam / lines)
}

fn assert_tiles(name: &str, f: &Field) {
    for axis in 0..usize::from(f.shape().dims) {
        let (interior, seam) = roughness(f, axis);
        assert!(
            seam <= BOUND * interior + 1e-6,
            "{name} {:?}: seam {seam:.5} vs interior {interior:.5} on axis {axis}",
            f.shape().size
        );
    }
}

#[test]
fn every_generator_tiles_in_2d_and_3d() {
    let sizes: [(u8, [u32; 3]); 4] = [
        (2, [128, 128, 1]),
        (2, [96, 60, 1]),
        (3, [32, 32, 32]),
        (3, [24, 20, 12]),
    ];
    let mut checked = 0;
    for def in OPS
        .iter()
        .filter(|d| d.inputs.is_empty() && d.output == Kind::Field)
    {
        for (dims, size) in sizes {
            let mut e = Encoder::new();
            e.size(dims, size);
            e.op_defaults(def, 0).unwrap();
            e.output();
            let out = run(&e.finish(), 2);
            let field = out[0].field().unwrap();
            if def.name != "constant" {
                assert!(
                    roughness(field, 0).0 > 1e-4,
                    "{}: a flat field proves nothing about tiling",
                    def.name
                );
            }
            assert_tiles(def.name, field);
            checked += 1;
        }
    }
    assert!(checked >= 4 * 4, "the generators were not all checked");
}

#[test]
fn the_seam_metric_catches_a_field_that_does_not_tile() {
    // A smooth ramp 0 → 1 along x: interior steps are 1/n, the seam is a jump of almost 1.
    let shape = Shape::d2(64, 8, 1);
    let data = (0..8)
        .flat_map(|_| (0..64).map(|x| x as f32 / 63.0))
        .collect();
    let ramp = Field::from_vec(shape, data).unwrap();
    let (interior, seam) = roughness(&ramp, 0);
    assert!(seam > BOUND * interior * 10.0);
    let panicked = std::panic::catch_unwind(|| assert_tiles("ramp", &ramp)).is_err();
    assert!(panicked, "a ramp must fail the tiling check");
}
