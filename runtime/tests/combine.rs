//! Blend and mix on colour fields give exactly the formulas of their docs, on every path (CI runs
//! this with and without the `fast` feature).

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
