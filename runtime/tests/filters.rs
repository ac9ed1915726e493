//! Convolutions (T2), local transforms (T3) and normal maps (T5): invariants that any correct
//! implementation keeps, and the fast blur against its plain reference, bit for bit.

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test code

mod common;

use std::sync::Arc;

use common::op;
use grotto_runtime::encode::ParamValue as P;
use grotto_runtime::ops::{box_blur, box_blur_reference};
use grotto_runtime::par::Par;
use grotto_runtime::{Executor, Field, Shape, Value};

fn field(shape: Shape, f: impl Fn(usize, usize, usize, usize) -> f32) -> Field {
    let [w, h, _] = shape.size.map(|s| s as usize);
    let ch = usize::from(shape.channels);
    let n = shape.values().unwrap() as usize;
    let data = (0..n).map(|i| {
        let s = i / ch;
        f(s % w, s / w % h, s / (w * h), i % ch)
    });
    Field::from_vec(shape, data.collect()).unwrap()
}

/// A deterministic pseudo-random field in [0, 1).
fn noise(shape: Shape, seed: u32) -> Field {
    field(shape, |x, y, z, c| {
        grotto_runtime::rng::unit_f32(grotto_runtime::rng::hash3(
            seed + c as u32,
            x as u32,
            y as u32,
            z as u32,
        ))
    })
}

fn run(name: &str, params: &[P<'_>], inputs: &[&Field], threads: usize) -> Field {
    let inputs = inputs
        .iter()
        .map(|f| Some(Arc::new(Value::Field((*f).clone()))))
        .collect();
    let v = Executor::with_threads(threads)
        .run_op(op(name), params, None, inputs)
        .unwrap();
    v.field().unwrap().clone()
}

/// Whether two fields hold the same bits.
fn same_bits(a: &Field, b: &Field) -> bool {
    a.shape() == b.shape()
        && a.data()
            .iter()
            .zip(b.data())
            .all(|(a, b)| a.to_bits() == b.to_bits())
}

fn blur(radius: f32, passes: f32) -> [P<'static>; 2] {
    [P::Num(radius), P::Num(passes)]
}

#[test]
fn fast_blur_equals_its_reference_bit_for_bit() {
    let shapes = [
        Shape::d2(64, 48, 1),
        Shape::d2(37, 29, 4),
        Shape::new(1, [300, 1, 1], 2),
        Shape::new(3, [20, 18, 16], 1),
    ];
    for shape in shapes {
        for radius in [0.0, 0.02, 0.1, 0.25] {
            for passes in [1, 3] {
                let src = noise(shape, 3);
                let fast = box_blur(src.clone(), radius, passes, Par::new(2)).unwrap();
                let reference = box_blur_reference(&src, radius, passes);
                assert!(
                    same_bits(&fast, &reference),
                    "{:?} radius {radius} passes {passes}",
                    shape.size
                );
            }
        }
    }
}

#[test]
fn blur_keeps_constants_and_the_mean_and_wraps() {
    let shape = Shape::d2(64, 64, 1);
    let flat = field(shape, |_, _, _, _| 0.375);
    assert!(
        run("blur", &blur(0.1, 2.0), &[&flat], 1)
            .data()
            .iter()
            .all(|v| (v - 0.375).abs() < 1e-6)
    );
    let src = noise(shape, 9);
    let out = run("blur", &blur(0.05, 1.0), &[&src], 1);
    let mean =
        |f: &Field| f.data().iter().map(|v| f64::from(*v)).sum::<f64>() / f.data().len() as f64;
    assert!((mean(&out) - mean(&src)).abs() < 1e-5);
    // A single bright sample at the corner spreads to all four corners.
    let dot = field(shape, |x, y, _, _| if x == 0 && y == 0 { 1.0 } else { 0.0 });
    let out = run("blur", &blur(0.05, 1.0), &[&dot], 1);
    for (x, y) in [(0, 0), (63, 0), (0, 63), (63, 63)] {
        assert!(out.at(x, y, 0, 0) > 0.0, "corner ({x}, {y})");
    }
    assert_eq!(out.at(32, 32, 0, 0), 0.0);
    // Radius 0 is the identity; two threads give the same bits.
    assert_eq!(run("blur", &blur(0.0, 1.0), &[&src], 1), src);
    assert_eq!(
        run("blur", &blur(0.05, 3.0), &[&src], 1),
        run("blur", &blur(0.05, 3.0), &[&src], 2)
    );
}

#[test]
fn edges_of_a_constant_are_zero_and_of_a_step_are_not() {
    let shape = Shape::d2(32, 32, 1);
    let flat = field(shape, |_, _, _, _| 0.7);
    assert!(
        run("edges", &[P::Num(1.0)], &[&flat], 1)
            .data()
            .iter()
            .all(|v| *v == 0.0)
    );
    let step = field(shape, |x, _, _, _| if x < 16 { 0.0 } else { 1.0 });
    let out = run("edges", &[P::Num(1.0)], &[&step], 1);
    assert!(out.at(16, 5, 0, 0) > 0.0 && out.at(8, 5, 0, 0) == 0.0);
}

#[test]
fn convolve_with_a_delta_is_a_wrapped_shift() {
    let shape = Shape::d2(16, 12, 2);
    let src = noise(shape, 4);
    const IDENTITY: [f32; 9] = [0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0];
    let k = |w: &'static [f32]| {
        [P::Kernel {
            dims: 2,
            taps: 3,
            weights: w,
        }]
    };
    assert_eq!(run("convolve", &k(&IDENTITY), &[&src], 1), src);
    // Weight at kernel position (dx, dy) = (+1, 0): out(x) = in(x + 1) or in(x − 1); either way a
    // wrapped shift by one sample along x.
    const SHIFT: [f32; 9] = [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0];
    let out = run("convolve", &k(&SHIFT), &[&src], 1);
    let right = (0..16).all(|x| (0..12).all(|y| out.at(x, y, 0, 1) == src.at(x + 1, y, 0, 1)));
    let left = (0..16).all(|x| (0..12).all(|y| out.at(x, y, 0, 1) == src.at(x - 1, y, 0, 1)));
    assert!(right || left);
}

/// The convolution sample by sample, as its documentation defines it: a sum from 0 of
/// `w_q · in[I + o_q]` (wrapped) over the nonzero weights in kernel order (x fastest), tap `j` of
/// an axis at offset `j − (taps − 1)/2`, alpha of RGBA kept.
fn convolve_by_definition(src: &Field, dims: u8, taps: u8, weights: &[f32]) -> Field {
    let shape = src.shape();
    let half = i64::from(taps / 2);
    let span = |axis: u8| if axis < dims { i64::from(taps) } else { 1 };
    let (tx, ty, tz) = (span(0), span(1), span(2));
    field(shape, |x, y, z, c| {
        if shape.channels == 4 && c == 3 {
            return src.at(x as i64, y as i64, z as i64, c);
        }
        let mut sum = 0.0f32;
        for kz in 0..tz {
            for ky in 0..ty {
                for kx in 0..tx {
                    let wq = weights[((kz * ty + ky) * tx + kx) as usize];
                    if wq == 0.0 {
                        continue;
                    }
                    let off = |k: i64, t: i64| if t > 1 { k - half } else { 0 };
                    let v = src.at(
                        x as i64 + off(kx, tx),
                        y as i64 + off(ky, ty),
                        z as i64 + off(kz, tz),
                        c,
                    );
                    sum += wq * v;
                }
            }
        }
        sum
    })
}

#[test]
fn convolve_equals_its_definition_bit_for_bit() {
    // Rows of one chunk (256 values) exactly, of several with a short last one, rows shorter than
    // a chunk and than the kernel (offsets wrapping more than once), every channel count, 1D to
    // 3D kernels.
    let cases: &[(Shape, u8, u8)] = &[
        (Shape::d2(64, 40, 4), 2, 3),
        (Shape::d2(300, 6, 3), 2, 5),
        (Shape::d2(37, 29, 1), 2, 5),
        (Shape::d2(13, 9, 3), 2, 7),
        (Shape::d2(3, 5, 2), 2, 7),
        (Shape::d2(1, 6, 1), 2, 3),
        (Shape::new(1, [100, 1, 1], 4), 1, 7),
        (Shape::new(1, [2, 1, 1], 1), 1, 5),
        (Shape::new(3, [9, 7, 6], 1), 3, 3),
        (Shape::new(3, [5, 4, 11], 4), 3, 5),
        (Shape::new(3, [17, 6, 5], 2), 3, 3),
    ];
    let def = &op("convolve").params[0];
    for (i, &(shape, dims, taps)) in cases.iter().enumerate() {
        let n = usize::from(taps).pow(u32::from(dims));
        // Weights of both signs with some zeros (skipped), through the codec's quantisation.
        let raw: Vec<f32> = (0..n)
            .map(|q| match (q * 7 + i) % 5 {
                0 => 0.0,
                k => (k as f32 - 2.5) * 0.37,
            })
            .collect();
        let kernel = [P::Kernel {
            dims,
            taps,
            weights: &raw,
        }];
        let lanes = grotto_runtime::encode::quantise(def, &kernel[0]).unwrap();
        assert_eq!(lanes.len(), 2 + n, "case {i}: dims, taps, then the weights");
        let src = noise(shape, 60 + i as u32);
        let want = convolve_by_definition(&src, dims, taps, &lanes[2..]);
        for threads in [1, 3] {
            let got = run("convolve", &kernel, &[&src], threads);
            assert!(
                same_bits(&got, &want),
                "case {i} {shape:?} dims {dims} taps {taps} threads {threads}"
            );
        }
    }
}

#[test]
fn warps_of_radius_zero_are_the_identity_and_a_constant_map_shifts() {
    let shape = Shape::d2(32, 32, 3);
    let src = noise(shape, 5);
    assert_eq!(run("warp", &[P::Num(0.0), P::Num(3.0)], &[&src], 1), src);
    // A map of (r, g) = (1, 0.5) is the vector (+1, 0): the source read `strength·width` samples
    // along x (8 samples here: 0.25 · 32; 0.25 is the codec's top step, stored exactly).
    let map = field(
        Shape::d2(32, 32, 2),
        |_, _, _, c| if c == 0 { 1.0 } else { 0.5 },
    );
    let out = run("displace", &[P::Num(0.25)], &[&src, &map], 1);
    let q = grotto_runtime::encode::quantise(&op("displace").params[0], &P::Num(0.25)).unwrap()[0]
        * 32.0;
    assert_eq!(q, 8.0, "strength quantises to exactly 8 samples");
    let shifted = (0..32).all(|x| {
        (0..32).all(|y| (0..3).all(|c| (out.at(x, y, 0, c) - src.at(x + 8, y, 0, c)).abs() < 1e-6))
    });
    assert!(shifted);
    assert_eq!(
        run("warp", &[P::Num(0.05), P::Num(2.0)], &[&src], 1),
        run("warp", &[P::Num(0.05), P::Num(2.0)], &[&src], 2)
    );
}

#[test]
fn normal_maps_of_flat_and_sloped_heights() {
    let shape = Shape::d2(32, 32, 1);
    let flat = field(shape, |_, _, _, _| 0.5);
    let n = run("normal_map", &[P::Num(1.0)], &[&flat], 1);
    assert_eq!(n.shape().channels, 3);
    for s in n.data().chunks_exact(3) {
        assert_eq!(s, &[0.5, 0.5, 1.0]);
    }
    // Height rising along x (away from the seam): the normal leans toward −x.
    let ramp = field(shape, |x, _, _, _| {
        (x as f32 / 32.0 * std::f32::consts::TAU).sin() * 0.1
    });
    let n = run("normal_map", &[P::Num(1.0)], &[&ramp], 1);
    let at = |x: i64| n.at(x, 10, 0, 0);
    assert!(
        at(2) < 0.5 && at(14) > 0.5,
        "x slope up at 2 ({}), down at 14 ({})",
        at(2),
        at(14)
    );
    assert!(
        n.data()
            .chunks_exact(3)
            .all(|s| s.iter().all(|v| (0.0..=1.0).contains(v)))
    );
}
