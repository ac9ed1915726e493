//! Elastic systems (S4, thesis §3.11): a single spring's frequency, energy under RK4 and explicit
//! Euler, the thesis's comparison of Euler at dt against RK4 at 4·dt, a carpet draped against a
//! wall, and a liana that swings down to hang. Numbers that are measured rather than asserted are
//! printed (`cargo test -p grotto-runtime --test sim_elastic -- --nocapture`) and written down in
//! `BENCHMARKS.md`.

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test code; a failure is a test failure

mod common;

use std::sync::Arc;

use common::*;
use grotto_runtime::encode::ParamValue as P;
use grotto_runtime::scene::math::{self, Vec3};
use grotto_runtime::scene::parts::{Item, Objects};
use grotto_runtime::scene::sim::shapes::{self, Anchors};
use grotto_runtime::scene::sim::{
    Collider, DT, Elastic, Integrator, NetState, Network, Scratch, Simulated, Spring,
};
use grotto_runtime::{Encoder, Field, Shape, Value};

/// One spring from an anchored node to a free one, `l0` long, stretched by `stretch`.
fn single_spring(k: f32, m: f32, l0: f32, stretch: f32) -> (Network, NetState) {
    let net = Network {
        rest: vec![[0.0; 3], [l0, 0.0, 0.0]],
        anchored: vec![true, false],
        springs: vec![Spring {
            a: 0,
            b: 1,
            rest: l0,
            k,
        }],
        mass: m,
        gravity: 0.0,
        damping: 0.0,
    };
    let mut state = net.initial().unwrap();
    state.p[1][0] += stretch;
    (net, state)
}

/// Upward zero crossings of `x(t)` sampled every `dt`, linearly interpolated.
fn crossings(xs: &[f32], dt: f32) -> Vec<f32> {
    xs.windows(2)
        .enumerate()
        .filter(|(_, w)| w[0] < 0.0 && w[1] >= 0.0)
        .map(|(i, w)| (i as f32 + w[0] / (w[0] - w[1])) * dt)
        .collect()
}

#[test]
fn a_single_spring_oscillates_at_sqrt_k_over_m() {
    for (k, m) in [(4.0f32, 0.01f32), (40.0, 0.05), (16.0, 1.0 / 1024.0)] {
        let omega = (k / m).sqrt();
        // The runtime's step, with substeps enough for ω·dt ≤ 0.2 (as the operators allow).
        let substeps = ((omega * DT / 0.2).ceil() as u32).max(1);
        let dt = DT / substeps as f32;
        let (net, mut state) = single_spring(k, m, 0.1, 0.01);
        let mut scratch = Scratch::try_new(2, net.springs.len()).unwrap();
        let mut xs = Vec::new();
        let steps = (10.0 / dt) as usize;
        for _ in 0..steps {
            assert!(net.step(Integrator::Rk4, &mut state, dt, &mut scratch));
            xs.push(state.p[1][0] - 0.1);
        }
        let c = crossings(&xs, dt);
        assert!(c.len() >= 5, "{k}/{m}: only {} periods", c.len());
        let period = (c[c.len() - 1] - c[0]) / (c.len() - 1) as f32;
        let measured = std::f32::consts::TAU / period;
        let error = (measured / omega - 1.0).abs();
        println!(
            "spring k = {k}, m = {m}: ω measured {measured:.4} rad/s, √(k/m) = {omega:.4} ({:.4} % off, dt = 1/{})",
            100.0 * error,
            120 * substeps
        );
        assert!(error < 0.01, "ω = {measured}, √(k/m) = {omega}");
    }
}

/// A small carpet with no gravity and no damping, every free node given a velocity.
fn free_carpet(k: f32, m: f32) -> (Network, NetState) {
    let b = shapes::carpet(math::IDENTITY, 6, 6, 0.25, 0.25, Anchors::TopEdge, k, 0.5).unwrap();
    let net = Network {
        mass: m,
        gravity: 0.0,
        damping: 0.0,
        ..b.network
    };
    let mut state = net.initial().unwrap();
    for (i, v) in state.v.iter_mut().enumerate() {
        if !net.anchored[i] {
            let f = i as f32;
            *v = [0.02 * (f * 0.7).sin(), 0.02 * (f * 1.3).cos(), 0.05];
        }
    }
    (net, state)
}

/// Relative energy change over 10 s, or ∞ once the state went non-finite.
fn energy_drift(
    net: &Network,
    mut state: NetState,
    integrator: Integrator,
    dt: f32,
    seconds: f32,
) -> f64 {
    let mut scratch = Scratch::try_new(state.p.len(), net.springs.len()).unwrap();
    let e0 = net.energy(&state);
    for _ in 0..(seconds / dt).round() as usize {
        if !net.step(integrator, &mut state, dt, &mut scratch) {
            return f64::INFINITY;
        }
    }
    (net.energy(&state) - e0) / e0
}

#[test]
fn rk4_keeps_the_energy_within_one_percent_over_ten_seconds_while_euler_drifts() {
    // A single spring at the runtime's step (ω·dt = 0.17).
    let (net, state) = single_spring(4.0, 0.01, 0.1, 0.01);
    let rk4 = energy_drift(&net, state.clone(), Integrator::Rk4, DT, 10.0);
    let euler = energy_drift(&net, state, Integrator::Euler, DT, 10.0);
    println!(
        "single spring, dt = 1/120, 10 s: RK4 energy {:+.5} %, explicit Euler {:+.3e} %",
        100.0 * rk4,
        100.0 * euler
    );
    assert!(rk4.abs() < 0.01, "RK4 drifted {rk4}");
    assert!(euler > 1.0, "Euler should gain energy, got {euler}");
    // A 6 × 6 carpet, two substeps (ω_max·dt ≈ 0.16).
    let (net, state) = free_carpet(0.5, 1.0 / 256.0);
    let rk4 = energy_drift(&net, state.clone(), Integrator::Rk4, DT / 2.0, 10.0);
    let euler = energy_drift(&net, state.clone(), Integrator::Euler, DT / 2.0, 10.0);
    let euler_1s = energy_drift(&net, state, Integrator::Euler, DT / 2.0, 1.0);
    println!(
        "6×6 carpet, dt = 1/240, 10 s: RK4 energy {:+.5} %, explicit Euler {:+.3e} % (after 1 s: {:+.1} %)",
        100.0 * rk4,
        100.0 * euler,
        100.0 * euler_1s
    );
    assert!(rk4.abs() < 0.01, "RK4 drifted {rk4}");
    assert!(euler > 1.0 && euler_1s > 0.05, "Euler: {euler}, {euler_1s}");
}

/// Whether the 8 × 8 carpet of stiffness `k` stays bounded for 10 s with `integrator` at `dt`.
fn stays_together(k: f32, integrator: Integrator, dt: f32) -> bool {
    let b = shapes::carpet(math::IDENTITY, 8, 8, 0.25, 0.25, Anchors::TopEdge, k, 0.5).unwrap();
    let net = Network {
        mass: 1.0 / 1024.0,
        gravity: 0.5,
        damping: 1.0,
        ..b.network
    };
    let mut state = net.initial().unwrap();
    let mut scratch = Scratch::try_new(state.p.len(), net.springs.len()).unwrap();
    for _ in 0..(10.0 / dt).round() as usize {
        if !net.step(integrator, &mut state, dt, &mut scratch) {
            return false;
        }
    }
    // Fallen apart: a node thrown far beyond any sag (at the softest stiffness searched the
    // carpet hangs about 25 units long).
    state
        .p
        .iter()
        .zip(&net.rest)
        .all(|(p, r)| math::length(math::sub(*p, *r)) < 1000.0)
}

/// The largest stiffness (to 2 %) at which the carpet stays together, between 2⁻¹⁰ and 2¹⁶.
fn critical_stiffness(integrator: Integrator, dt: f32) -> f32 {
    let (mut lo, mut hi) = (-10.0f32, 16.0f32);
    assert!(stays_together(lo.exp2(), integrator, dt));
    assert!(!stays_together(hi.exp2(), integrator, dt));
    while hi - lo > 0.03 {
        let mid = 0.5 * (lo + hi);
        if stays_together(mid.exp2(), integrator, dt) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo.exp2()
}

/// The thesis (§3.11.3) compared Euler at dt with RK4 at 4·dt — the same work per second, four
/// evaluations of the forces either way — by the stiffness at which the system starts to
/// oscillate and fall apart, and found RK4 slightly better.
#[test]
fn euler_at_dt_against_rk4_at_four_dt() {
    let dt = DT / 4.0;
    let euler = critical_stiffness(Integrator::Euler, dt);
    let rk4 = critical_stiffness(Integrator::Rk4, 4.0 * dt);
    println!(
        "8×8 carpet (m = 1/1024, damping 1/s, gravity 0.5): largest stable stiffness — explicit Euler at dt = 1/480 s: k = {euler:.4}; RK4 at 4·dt = 1/120 s: k = {rk4:.4} ({:.0}× Euler's)",
        rk4 / euler
    );
    assert!(
        rk4 >= euler,
        "the thesis found RK4 at 4·dt at least as stable: {rk4} < {euler}"
    );
}

/// A 32³ wall: solid where `z < 0.35 + 0.8·(0.8 − y)` (it leans out below y = 0.8), with a
/// density ramp of ½ per sample across the surface.
fn wall() -> Arc<Value> {
    let n = 32usize;
    let mut data = vec![0.0f32; n * n * n];
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                let (yf, zf) = (y as f32 / n as f32, z as f32 / n as f32);
                let surface = 0.35 + 0.8 * (0.8 - yf).max(0.0);
                data[(z * n + y) * n + x] = (0.5 + (surface - zf) * n as f32 * 0.5).clamp(0.0, 1.0);
            }
        }
    }
    Arc::new(Value::Field(
        Field::from_vec(Shape::new(3, [32, 32, 32], 1), data).unwrap(),
    ))
}

fn material() -> Arc<Value> {
    let mut e = Encoder::new();
    e.op_defaults(op("surface"), 0).unwrap();
    e.output();
    Arc::new(run(&e.finish(), 1).remove(0))
}

fn tri_tri(a: [Vec3; 3], b: [Vec3; 3]) -> bool {
    let seg_tri = |p: Vec3, q: Vec3, t: [Vec3; 3]| {
        // Möller–Trumbore on the segment p → q.
        let d = math::sub(q, p);
        let (e1, e2) = (math::sub(t[1], t[0]), math::sub(t[2], t[0]));
        let h = math::cross(d, e2);
        let det = math::dot(e1, h);
        if det.abs() < 1e-12 {
            return false;
        }
        let s = math::sub(p, t[0]);
        let u = math::dot(s, h) / det;
        let qv = math::cross(s, e1);
        let v = math::dot(d, qv) / det;
        let w = math::dot(e2, qv) / det;
        u > 0.0 && v > 0.0 && u + v < 1.0 && w > 0.0 && w < 1.0
    };
    (0..3).any(|i| seg_tri(a[i], a[(i + 1) % 3], b) || seg_tri(b[i], b[(i + 1) % 3], a))
}

/// Pairs of triangles sharing no vertex that intersect.
fn self_intersections(positions: &[Vec3], indices: &[u32]) -> usize {
    let tris: Vec<[u32; 3]> = indices
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .collect();
    let corners = |t: &[u32; 3]| t.map(|i| positions[i as usize]);
    let mut hits = 0;
    for (i, a) in tris.iter().enumerate() {
        for b in &tris[i + 1..] {
            if a.iter().any(|v| b.contains(v)) {
                continue;
            }
            if tri_tri(corners(a), corners(b)) {
                hits += 1;
            }
        }
    }
    hits
}

#[test]
fn an_anchored_carpet_settles_against_a_wall_stays_finite_and_never_passes_through() {
    let volume = wall();
    // Hung 0.15 in front of the wall's top, tilted 40° away from it: it swings back and comes
    // to rest on the wall, which leans out under it.
    let placement = math::trs([0.5, 0.8, 0.5], 0.0, (-40.0f32).to_radians(), 0.0, 1.0);
    let built = shapes::carpet(placement, 12, 12, 0.3, 0.4, Anchors::TopEdge, 16.0, 0.5).unwrap();
    let indices = built.mesh.indices.clone();
    let collider = Collider {
        volume: volume.clone(),
        threshold: 0.5,
        bounce: 0.3,
    };
    let elastic = Elastic {
        network: Network {
            mass: 1.0 / 1024.0,
            gravity: 0.5,
            damping: 1.0,
            ..built.network
        },
        integrator: Integrator::Rk4,
        substeps: 2,
        mesh: Arc::new(Value::Mesh(built.mesh)),
        material: material(),
        collider: Some(collider.clone()),
        leaves: None,
    };
    let objects = Value::Object(Objects {
        items: vec![Item::Elastic(Simulated {
            system: Arc::new(elastic),
            parent: math::IDENTITY,
        })],
    });
    let mut intro = play_objects(&objects);
    let probe = collider.probe().unwrap();
    let mut touching = 0;
    let mut last = Vec::new();
    for n in 0..=960 {
        let f = intro.frame(n as f32 / 120.0);
        assert_eq!(f.moving.len(), 1);
        let verts: Vec<Vec3> = f.vertices.iter().map(|v| v.position).collect();
        for (i, p) in verts.iter().enumerate() {
            assert!(
                p.iter().all(|x| x.is_finite()),
                "step {n}: node {i} not finite"
            );
            assert!(
                !probe.inside(*p),
                "step {n}: node {i} inside the wall at {p:?}"
            );
        }
        assert!(
            f.vertices
                .iter()
                .all(|v| (math::length(v.normal) - 1.0).abs() < 1e-3)
        );
        if n % 240 == 0 || n == 960 {
            assert_eq!(
                self_intersections(&verts, &indices),
                0,
                "the carpet passes through itself at step {n}"
            );
        }
        if n == 960 {
            // Resting on the wall: nodes within a sample of its surface.
            touching = verts.iter().filter(|p| probe.density(**p) > 0.25).count();
        }
        if n == 950 {
            last = verts;
        }
    }
    let end: Vec<Vec3> = intro
        .frame(8.0)
        .vertices
        .iter()
        .map(|v| v.position)
        .collect();
    let moved = last
        .iter()
        .zip(&end)
        .map(|(a, b)| math::length(math::sub(*a, *b)))
        .fold(0.0f32, f32::max);
    println!(
        "carpet: {touching} of 144 nodes rest on the wall; moved at most {moved:.2e} in the last 1/12 s"
    );
    assert!(
        touching >= 12,
        "the carpet should lean on the wall ({touching} nodes)"
    );
    assert!(
        moved < 2e-3,
        "not settled: moved {moved} in the last 10 steps"
    );
}

#[test]
fn a_liana_swings_down_and_hangs() {
    // Through the operator: 10 segments of 1/64, laid out horizontally (rolled 90°) at the
    // start, hanging from (0.5, 0.9, 0.5).
    let mut e = Encoder::new();
    e.op_defaults(op("surface"), 0).unwrap();
    op_set(
        &mut e,
        "liana",
        0,
        &[
            ("segments", P::Num(10.0)),
            ("x", P::Num(0.5)),
            ("y", P::Num(0.9)),
            ("z", P::Num(0.5)),
            ("roll", P::Num(90.0)),
        ],
    );
    e.output();
    let out = run(&e.finish(), 1);
    let mut intro = play_objects(&out[0]);
    let start = intro.frame(0.0);
    let first_bottom = start.vertices[40].position;
    assert!(
        (first_bottom[1] - 0.9).abs() < 1e-3,
        "starts level: {first_bottom:?}"
    );
    let f = intro.frame(8.0);
    let top = f.vertices[0].position;
    let bottom = f.vertices[40].position;
    let length = 10.0 / 64.0;
    println!("liana: top {top:?}, bottom {bottom:?} after 8 s");
    assert_eq!(top, start.vertices[0].position, "the anchor holds");
    assert!(math::length(math::sub(top, [0.5, 0.9, 0.5])) < 1e-3);
    let drop = top[1] - bottom[1];
    let sideways = ((bottom[0] - top[0]).powi(2) + (bottom[2] - top[2]).powi(2)).sqrt();
    assert!(
        drop > 0.9 * length && drop < 1.3 * length,
        "hangs {drop} below its anchor, length {length}"
    );
    assert!(sideways < 0.1 * length, "{sideways} off the vertical");
    // Every node below the one above it along the axis.
    for s in 0..10 {
        assert!(f.vertices[4 * s + 4].position[1] < f.vertices[4 * s].position[1]);
    }
    // Leaves: one per segment, at ring nodes.
    assert_eq!(f.batches.len(), 1);
    assert_eq!(f.batches[0].count, 10);
}
