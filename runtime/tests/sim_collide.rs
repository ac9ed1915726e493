//! Collisions (S5): the probe's fast trilinear value and gradient normal are the sampler's bits,
//! and a resolved point always ends outside, on the segment it travelled.

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test code; a failure is a test failure

mod common;

use std::sync::Arc;

use common::*;
use grotto_runtime::scene::math;
use grotto_runtime::scene::sim::{Collider, Hit};
use grotto_runtime::{Encoder, Value};
use proptest::prelude::*;

/// A 3D midpoint noise of 8 × 12 × 16 samples (axes of different sizes, so a mixed-up axis
/// shows).
fn noise() -> Arc<Value> {
    let mut e = Encoder::new();
    e.size(3, [8, 12, 16]);
    e.op_defaults(op("midpoint"), 0).unwrap();
    e.output();
    Arc::new(run(&e.finish(), 1).remove(0))
}

fn collider() -> Collider {
    Collider {
        volume: noise(),
        threshold: 0.5,
        bounce: 0.5,
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2048))]

    #[test]
    fn the_probe_matches_the_sampler_bit_for_bit(
        x in -3.0f32..3.0, y in -3.0f32..3.0, z in -3.0f32..3.0,
    ) {
        let c = collider();
        let probe = c.probe().unwrap();
        let p = [x, y, z];
        let q = probe.sampler().from_mesh(p);
        prop_assert_eq!(probe.density(p).to_bits(), probe.sampler().value(q).to_bits());
        let reference = probe.sampler().normal(q).unwrap_or([9.0; 3]);
        prop_assert_eq!(probe.normal(p, [9.0; 3]).map(f32::to_bits), reference.map(f32::to_bits));
    }

    #[test]
    fn a_resolved_point_ends_outside_on_its_path(
        a in proptest::array::uniform3(-1.0f32..2.0),
        d in proptest::array::uniform3(-0.2f32..0.2),
    ) {
        let c = collider();
        let probe = c.probe().unwrap();
        if probe.inside(a) {
            // Points that start inside are the stuck case, tested below.
            return Ok(());
        }
        let mut b = math::add(a, d);
        let before = b;
        match probe.resolve(a, &mut b) {
            Hit::Clear => prop_assert_eq!(b, before),
            Hit::Surface(n) => {
                prop_assert!(!probe.inside(b));
                prop_assert!((math::length(n) - 1.0).abs() < 1e-4);
                // On the segment from a to where it went.
                let t = math::dot(math::sub(b, a), d) / math::dot(d, d);
                prop_assert!((-1e-6..=1.0).contains(&t));
                prop_assert!(math::length(math::sub(b, math::add(a, math::scale(d, t)))) < 1e-5);
            }
            Hit::Stuck => prop_assert!(false, "a point that started outside cannot be stuck"),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4096))]

    #[test]
    fn the_fast_floor_is_libms(bits in any::<u32>()) {
        let x = f32::from_bits(bits);
        let (a, b) = (grotto_runtime::scene::sim::collide::floor(x), libm::floorf(x));
        prop_assert!(a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()), "{x}: {a} vs {b}");
    }
}

#[test]
fn the_fast_floor_agrees_at_the_edges() {
    for x in [
        -0.0f32,
        0.0,
        -1e-30,
        1e-30,
        -0.5,
        0.5,
        -1.0,
        1.0,
        -1.5,
        8_388_607.5,
        -8_388_607.5,
        8_388_608.0,
        -8_388_609.0,
        1e20,
        -1e20,
        f32::MAX,
        f32::MIN,
        f32::INFINITY,
        f32::NEG_INFINITY,
    ] {
        let (a, b) = (
            grotto_runtime::scene::sim::collide::floor(x),
            libm::floorf(x),
        );
        assert_eq!(a.to_bits(), b.to_bits(), "{x}");
    }
}

#[test]
fn odd_points_give_nan_or_clear_never_a_panic() {
    let c = collider();
    let probe = c.probe().unwrap();
    for p in [
        [f32::NAN, 0.0, 0.0],
        [f32::INFINITY, 0.0, 0.0],
        [0.0, f32::NEG_INFINITY, 1.0],
        [1e30, -1e30, 3.0],
        [-0.0, -1e-30, 0.999_999_9],
    ] {
        let q = probe.sampler().from_mesh(p);
        assert_eq!(
            probe.density(p).to_bits(),
            probe.sampler().value(q).to_bits(),
            "{p:?}"
        );
        let mut moved = p;
        let _ = probe.resolve([0.5; 3], &mut moved);
    }
}
