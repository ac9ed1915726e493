//! Adapters for the peer crates, each sampling the same `n × n` grid as grotto's operator with
//! the same feature size: fBm with 6 octaves, lacunarity 2, gain 0.5 and 4 base cells across
//! the grid; cellular noise with about `cells` feature points over the grid, returning the
//! distance to the nearest one (F1). Every adapter allocates its output, as grotto's generators
//! do, and runs on one thread (none of the peers splits work itself).
//!
//! Included with `#[path]` by the benchmark targets that compare against peers (they
//! are dev-dependencies, which a `src/` module could not use).
#![allow(
    dead_code,
    reason = "each target that includes this module uses a subset"
)]

use fastnoise_lite::{FastNoiseLite, FractalType, NoiseType};
use noise::core::worley::ReturnType;
use noise::{Fbm, MultiFractal, NoiseFn, Perlin, Worley};

pub const OCTAVES: u8 = 6;
/// Lattice cells across the grid for the first octave (grotto's `frequency`).
pub const FREQUENCY: f32 = 4.0;

/// noise-rs `Fbm<Perlin>` (f64, scalar), sampled at `(x/n, y/n)` with frequency 4.
pub fn noise_rs_fbm(n: usize) -> Vec<f32> {
    let fbm = Fbm::<Perlin>::new(1)
        .set_octaves(usize::from(OCTAVES))
        .set_frequency(f64::from(FREQUENCY))
        .set_lacunarity(2.0)
        .set_persistence(0.5);
    let inv = 1.0 / n as f64;
    let mut out = vec![0.0f32; n * n];
    for (y, row) in out.chunks_exact_mut(n).enumerate() {
        for (x, v) in row.iter_mut().enumerate() {
            *v = fbm.get([x as f64 * inv, y as f64 * inv]) as f32;
        }
    }
    out
}

/// FastNoiseLite Perlin with FBm fractal (f32, scalar), frequency `4/n` per pixel.
pub fn fastnoise_fbm(n: usize) -> Vec<f32> {
    let mut fnl = FastNoiseLite::with_seed(1);
    fnl.set_noise_type(Some(NoiseType::Perlin));
    fnl.set_fractal_type(Some(FractalType::FBm));
    fnl.set_fractal_octaves(Some(i32::from(OCTAVES)));
    fnl.set_fractal_lacunarity(Some(2.0));
    fnl.set_fractal_gain(Some(0.5));
    fnl.set_frequency(Some(FREQUENCY / n as f32));
    let mut out = vec![0.0f32; n * n];
    for (y, row) in out.chunks_exact_mut(n).enumerate() {
        for (x, v) in row.iter_mut().enumerate() {
            *v = fnl.get_noise_2d(x as f32, y as f32);
        }
    }
    out
}

/// simdnoise `fbm_2d` (simplex fBm, runtime-dispatched SIMD: AVX2 here), frequency `4/n`.
/// simdnoise's defaults swap lacunarity and gain (0.5 and 2.0); they are set explicitly.
pub fn simdnoise_fbm(n: usize) -> Vec<f32> {
    simdnoise::NoiseBuilder::fbm_2d(n, n)
        .with_seed(1)
        .with_freq(FREQUENCY / n as f32)
        .with_octaves(OCTAVES)
        .with_lacunarity(2.0)
        .with_gain(0.5)
        .generate()
        .0
}

/// Cells along each axis for about `cells` cells over the grid (both peers place one jittered
/// point per lattice cell).
pub fn cells_per_axis(cells: u32) -> f32 {
    (cells as f32).sqrt()
}

/// noise-rs `Worley` returning the distance to the nearest point, `sqrt(cells)` lattice cells
/// across the grid (sampled at `(x/n, y/n)`).
pub fn noise_rs_worley(n: usize, cells: u32) -> Vec<f32> {
    let worley = Worley::new(1)
        .set_frequency(f64::from(cells_per_axis(cells)))
        .set_return_type(ReturnType::Distance);
    let inv = 1.0 / n as f64;
    let mut out = vec![0.0f32; n * n];
    for (y, row) in out.chunks_exact_mut(n).enumerate() {
        for (x, v) in row.iter_mut().enumerate() {
            *v = worley.get([x as f64 * inv, y as f64 * inv]) as f32;
        }
    }
    out
}

/// simdnoise `cellular_2d` (distance return, Euclidean), `sqrt(cells)` cells across the grid.
pub fn simdnoise_cellular(n: usize, cells: u32) -> Vec<f32> {
    simdnoise::NoiseBuilder::cellular_2d(n, n)
        .with_seed(1)
        .with_freq(cells_per_axis(cells) / n as f32)
        .generate()
        .0
}
