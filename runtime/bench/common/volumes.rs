//! Volumes for the geometry benchmarks (a sphere and smooth value noise) and the
//! fast-surface-nets adapter, shared by `geometry` (criterion) and `ratios`.
//!
//! Included with `#[path]` by the benchmark targets (fast-surface-nets is a dev-dependency,
//! which a `src/` module could not use).
#![allow(
    dead_code,
    reason = "each target that includes this module uses a subset"
)]

use grotto_runtime::rng::{hash3, unit_f32};

pub const THRESHOLD: f32 = 0.5;

/// Density ≥ 0.5 inside a sphere of radius 0.35·n, falling one unit per 8 samples.
pub fn sphere(n: usize) -> Vec<f32> {
    let c = n as f32 / 2.0 - 0.25;
    let r = 0.35 * n as f32;
    grid(n, |x, y, z| {
        let d = ((x - c).powi(2) + (y - c).powi(2) + (z - c).powi(2)).sqrt();
        (0.5 - (d - r) / 8.0).clamp(0.0, 1.0)
    })
}

/// Smooth value noise in [0, 1), cells of n/8 and n/16 samples (the same features at every n).
pub fn noise(n: usize) -> Vec<f32> {
    let octave = |seed: u32, cell: f32, x: f32, y: f32, z: f32| {
        let (u, v, w) = (x / cell, y / cell, z / cell);
        let (i, j, k) = (u.floor(), v.floor(), w.floor());
        let s = |t: f32| t * t * (3.0 - 2.0 * t);
        let (fu, fv, fw) = (s(u - i), s(v - j), s(w - k));
        let h = |a: f32, b: f32, c: f32| {
            unit_f32(hash3(seed, (i + a) as u32, (j + b) as u32, (k + c) as u32))
        };
        let l = |a: f32, b: f32, t: f32| a + (b - a) * t;
        l(
            l(
                l(h(0., 0., 0.), h(1., 0., 0.), fu),
                l(h(0., 1., 0.), h(1., 1., 0.), fu),
                fv,
            ),
            l(
                l(h(0., 0., 1.), h(1., 0., 1.), fu),
                l(h(0., 1., 1.), h(1., 1., 1.), fu),
                fv,
            ),
            fw,
        )
    };
    let cell = n as f32 / 8.0;
    grid(n, |x, y, z| {
        (2.0 * octave(1, cell, x, y, z) + octave(2, cell / 2.0, x, y, z)) / 3.0
    })
}

fn grid(n: usize, f: impl Fn(f32, f32, f32) -> f32) -> Vec<f32> {
    let mut v = Vec::with_capacity(n * n * n);
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                v.push(f(x as f32, y as f32, z as f32));
            }
        }
    }
    v
}

/// fast-surface-nets on the signed distance `T − density` (negative inside), buffer reused.
pub struct SurfaceNets {
    n: u32,
    sdf: Vec<f32>,
    buffer: fast_surface_nets::SurfaceNetsBuffer,
}

impl SurfaceNets {
    pub fn new(n: usize, data: &[f32]) -> Self {
        SurfaceNets {
            n: n as u32,
            sdf: data.iter().map(|d| THRESHOLD - d).collect(),
            buffer: Default::default(),
        }
    }

    pub fn run(&mut self) -> usize {
        use fast_surface_nets::ndshape::RuntimeShape;
        let shape = RuntimeShape::<u32, 3>::new([self.n; 3]);
        fast_surface_nets::surface_nets(
            &self.sdf,
            &shape,
            [0; 3],
            [self.n - 1; 3],
            &mut self.buffer,
        );
        self.buffer.indices.len() / 3
    }

    /// [`SurfaceNets::run`] into a fresh buffer, dropped afterwards: the output allocated per
    /// call, as grotto's operators (and the noise peers) allocate theirs.
    pub fn run_fresh(&mut self) -> usize {
        self.buffer = Default::default();
        let triangles = self.run();
        self.buffer = Default::default();
        triangles
    }
}
