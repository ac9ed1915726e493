//! The colour and combine operators give exactly the formulas of their docs, bit for bit, on
//! every path (CI runs this with and without the `fast` feature): blend and mix on colour fields,
//! invert, remap, clamp, extract and subtract on every channel count.

#![allow(clippy::unwrap_used)] // reason: test code

mod common;

use std::sync::Arc;

use common::op;
use grotto_runtime::encode::ParamValue as P;
use grotto_runtime::{Executor, Field, Shape, Value};

/// Pseudo-random values from the LCG. (Not `hash3` in an iterator: rustc 1.95's LLVM optimiser
/// does not terminate on `(0..n).map(|i| hash3(..))` at opt-level 2.)
fn random(shape: Shape, seed: u32) -> Field {
    let n = shape.values().unwrap() as usize;
    let mut rng = grotto_runtime::rng::Lcg::new(seed);
    Field::from_vec(shape, (0..n).map(|_| rng.next_f32()).collect()).unwrap()
}

fn run(name: &str, params: &[P<'_>], inputs: &[&Field]) -> Field {
    let inputs = inputs
        .iter()
        .map(|f| Some(Arc::new(Value::Field((*f).clone()))))
        .collect();
    Executor::with_threads(2)
        .run_op(op(name), params, None, inputs)
        .unwrap()
        .field()
        .unwrap()
        .clone()
}

#[test]
fn blend_of_colour_over_colour_is_eq_3_8() {
    for (cb, ct) in [(4u8, 4u8), (3, 4), (4, 1), (1, 4)] {
        let (base, top) = (
            random(Shape::d2(33, 17, cb), 1),
            random(Shape::d2(33, 17, ct), 2),
        );
        let opacity = 0.6;
        let q =
            grotto_runtime::encode::quantise(&op("blend").params[0], &P::Num(opacity)).unwrap()[0];
        let out = run("blend", &[P::Num(opacity)], &[&base, &top]);
        let ch = usize::from(cb.max(ct));
        let get = |f: &Field, i: usize, c: usize| {
            let n = usize::from(f.shape().channels);
            let s = &f.data()[i * n..];
            if c < n {
                s[c]
            } else if c == 3 {
                1.0
            } else if n == 1 {
                s[0]
            } else {
                0.0
            }
        };
        for i in 0..33 * 17 {
            let alpha = if ct == 4 { get(&top, i, 3) * q } else { q };
            for c in 0..ch {
                let expected = if c == 3 {
                    alpha + get(&base, i, 3) * (1.0 - alpha)
                } else {
                    alpha * get(&top, i, c) + (1.0 - alpha) * get(&base, i, c)
                };
                assert_eq!(
                    out.data()[i * ch + c].to_bits(),
                    expected.to_bits(),
                    "{cb}/{ct} sample {i} channel {c}"
                );
            }
        }
    }
}

#[test]
fn mix_of_colours_is_a_plus_b_minus_a_times_the_mask() {
    for (ca, cm) in [(4u8, 1u8), (3, 1), (4, 3)] {
        let (a, b, m) = (
            random(Shape::d2(20, 9, ca), 3),
            random(Shape::d2(20, 9, ca), 4),
            random(Shape::d2(20, 9, cm), 5),
        );
        let out = run("mix", &[], &[&a, &b, &m]);
        let ch = usize::from(ca);
        for i in 0..20 * 9 {
            let s = &m.data()[i * usize::from(cm)..];
            let t = if cm >= 3 {
                grotto_runtime::field::luma(s[0], s[1], s[2])
            } else {
                s[0]
            };
            for c in 0..ch {
                let (va, vb) = (a.data()[i * ch + c], b.data()[i * ch + c]);
                assert_eq!(
                    out.data()[i * ch + c].to_bits(),
                    (va + (vb - va) * t).to_bits()
                );
            }
        }
    }
}

/// The value a parameter holds once quantised by its codec (what the operator computes with).
fn q(name: &str, param: usize, v: f32) -> f32 {
    grotto_runtime::encode::quantise(&op(name).params[param], &P::Num(v)).unwrap()[0]
}

/// `f` on the colour channels of every sample of `input`, alpha (channel 3 of 4) kept.
fn per_colour(input: &Field, f: impl Fn(f32) -> f32) -> Vec<f32> {
    let ch = usize::from(input.shape().channels);
    input
        .data()
        .iter()
        .enumerate()
        .map(|(i, v)| if ch == 4 && i % 4 == 3 { *v } else { f(*v) })
        .collect()
}

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn invert_is_one_minus_v_on_colour_channels() {
    for ch in [1u8, 2, 3, 4] {
        let input = random(Shape::d2(21, 13, ch), 10 + u32::from(ch));
        let out = run("invert", &[], &[&input]);
        assert_eq!(out.shape(), input.shape());
        assert_eq!(
            bits(out.data()),
            bits(&per_colour(&input, |v| 1.0 - v)),
            "{ch}"
        );
    }
}

#[test]
fn remap_maps_the_in_range_linearly_onto_the_out_range() {
    let cases = [
        [0.25, 0.75, 1.0, -0.5],
        [0.0, 1.0, 0.0, 1.0],
        [-2.0, 4.0, 0.5, 0.25],
        // An empty input range gives out min.
        [0.5, 0.5, 0.75, 2.0],
    ];
    for ch in [1u8, 4] {
        let input = random(Shape::d2(17, 9, ch), 20 + u32::from(ch));
        for case in cases {
            let [a, b, c, d] = [0, 1, 2, 3].map(|i| q("remap", i, case[i]));
            let params = case.map(P::Num);
            let out = run("remap", &params, &[&input]);
            let scale = if a == b { 0.0 } else { (d - c) / (b - a) };
            let expected = per_colour(&input, |v| c + (v - a) * scale);
            assert_eq!(bits(out.data()), bits(&expected), "{ch} {case:?}");
        }
    }
}

#[test]
fn clamp_is_min_max_on_every_channel_and_lo_wins() {
    for ch in [1u8, 3, 4] {
        let input = random(Shape::d2(19, 7, ch), 30 + u32::from(ch));
        for (lo, hi) in [(0.25, 0.5), (0.0, 1.0), (0.75, 0.25)] {
            let (lo, hi) = (q("clamp", 0, lo), q("clamp", 1, hi));
            let out = run("clamp", &[P::Num(lo), P::Num(hi)], &[&input]);
            let expected: Vec<f32> = input.data().iter().map(|v| v.min(hi).max(lo)).collect();
            assert_eq!(bits(out.data()), bits(&expected), "{ch} {lo} {hi}");
            assert!(out.data().iter().all(|v| *v >= lo));
        }
    }
}

#[test]
fn extract_takes_one_channel_or_the_luma_as_grey() {
    for ch in [1u8, 2, 3, 4] {
        let input = random(Shape::d2(15, 11, ch), 40 + u32::from(ch));
        let n = usize::from(ch);
        for which in 0..5u8 {
            let out = run("extract", &[P::Num(f32::from(which))], &[&input]);
            assert_eq!(out.shape(), input.shape().with_channels(1));
            // A channel the input lacks: grey is its own R, G and B; a missing alpha is 1;
            // other missing channels are 0.
            let channel = |s: &[f32], c: usize| {
                if c < n {
                    s[c]
                } else if c == 3 {
                    1.0
                } else if n == 1 {
                    s[0]
                } else {
                    0.0
                }
            };
            let expected: Vec<f32> = input
                .data()
                .chunks_exact(n)
                .map(|s| match which {
                    4 => 0.2126 * channel(s, 0) + 0.7152 * channel(s, 1) + 0.0722 * channel(s, 2),
                    c => channel(s, usize::from(c)),
                })
                .collect();
            assert_eq!(
                bits(out.data()),
                bits(&expected),
                "{ch} channels, choice {which}"
            );
        }
    }
}

#[test]
fn subtract_is_a_minus_b_per_channel_with_grey_spread_and_alpha_kept() {
    for (ca, cb) in [(1u8, 1u8), (4, 4), (3, 1), (1, 3), (4, 1), (1, 4)] {
        let (a, b) = (
            random(Shape::d2(13, 10, ca), 50),
            random(Shape::d2(13, 10, cb), 51),
        );
        let out = run("subtract", &[], &[&a, &b]);
        let ch = usize::from(ca.max(cb));
        assert_eq!(out.shape(), a.shape().with_channels(ca.max(cb)));
        let get = |f: &Field, i: usize, c: usize| {
            let n = usize::from(f.shape().channels);
            let s = &f.data()[i * n..];
            if c < n {
                s[c]
            } else if c == 3 {
                1.0
            } else if n == 1 {
                s[0]
            } else {
                0.0
            }
        };
        for i in 0..13 * 10 {
            for c in 0..ch {
                let expected = if c == 3 {
                    // Alpha is a's, unless only b has one.
                    if ca == 4 || cb != 4 {
                        get(&a, i, 3)
                    } else {
                        get(&b, i, 3)
                    }
                } else {
                    get(&a, i, c) - get(&b, i, c)
                };
                assert_eq!(
                    out.data()[i * ch + c].to_bits(),
                    expected.to_bits(),
                    "{ca}/{cb} sample {i} channel {c}"
                );
            }
        }
    }
}
