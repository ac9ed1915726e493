//! The fast path of Perlin fBm (R2): whole rows of the field defined in [`super::perlin`].
//!
//! `u` and `fade(u)` depend only on `x` and the octave, so they are tabulated once per field; the
//! four coefficients are computed once per cell per row; the inner loop over the pixels of a cell is
//! `acc += (P0 + P1·u) + fu·(Q0 + Q1·u)` over contiguous slices, which the compiler vectorises
//! with plain SSE2. Gradient hashes of the cells a row touches are cached per octave and reused while
//! the row stays in the same lattice row, with `hash3`'s nesting hoisted (one `mix32` per corner).
//! The cache lives in a block of rows, so results do not depend on how rows are split over threads.
//!
//! Rejected: evaluating each sample on its own (a hash per corner, 4–8 dot products and 3 lerps per
//! sample and octave; the per-sample [`super::perlin::perlin_reference`], which also runs the full
//! `hash3` per corner, does 0.6 Mpx/s where these rows do about 300 at 1024², 6 octaves, one
//! thread), and a precomputed lattice of gradients per octave (memory grows with `p_o²` or `p_o³`).
//! A `#[target_feature(enable = "avx2")]` copy of the row loop was not written: the SSE2 loop
//! already beats the targets (43 Mpx/s for simdnoise's AVX2 fBm, 52 for 4× FastNoiseLite) six
//! times over; see the `perlin_speed` test.

use alloc::vec::Vec;
use core::sync::atomic::{AtomicBool, Ordering};

use crate::exec::ExecError;
use crate::field::{Field, Shape};
use crate::par::Par;
use crate::rng::mix32;

use super::def::{new_field, oom};
use super::perlin::{
    MAX_OCTAVES, PerlinParams, RowPos, axis_pos, cell_coeffs, eval, fade, gradient, octave_seed,
    octave_weights, period,
};

/// The pixels of one lattice cell along x in one octave: cell `i`, its right neighbour `i1`, and
/// samples `start..end`.
#[derive(Clone, Copy, Debug)]
struct Run {
    i: u32,
    i1: u32,
    start: u32,
    end: u32,
}

/// What every row shares: per octave, `u` and `fade(u)` for each x, and the runs of x per cell.
#[derive(Debug)]
struct Tables {
    width: usize,
    u: Vec<f32>,
    fu: Vec<f32>,
    runs: Vec<Run>,
    /// Octave `o`'s runs are `runs[run_start[o]..run_start[o + 1]]`.
    run_start: [usize; MAX_OCTAVES as usize + 1],
}

impl Tables {
    fn new(width: u32, frequency: u32, count: usize) -> Option<Self> {
        let n = width as usize;
        let mut t = Tables {
            width: n,
            u: Vec::new(),
            fu: Vec::new(),
            runs: Vec::new(),
            run_start: [0; MAX_OCTAVES as usize + 1],
        };
        t.u.try_reserve_exact(n * count).ok()?;
        t.fu.try_reserve_exact(n * count).ok()?;
        let run_count: usize = (0..count)
            .map(|o| (period(frequency, o as u32) as usize).min(n))
            .sum();
        t.runs.try_reserve_exact(run_count).ok()?;
        for o in 0..count {
            let p = period(frequency, o as u32);
            for x in 0..width {
                let (i, i1, u) = axis_pos(x, p, width);
                t.u.push(u);
                t.fu.push(fade(u));
                let this_octave = t.runs.len() > t.run_start[o];
                match t.runs.last_mut() {
                    Some(run) if this_octave && run.i == i => run.end = x + 1,
                    _ => t.runs.push(Run {
                        i,
                        i1,
                        start: x,
                        end: x + 1,
                    }),
                }
            }
            t.run_start[o + 1] = t.runs.len();
        }
        Some(t)
    }
}

/// A Perlin fBm field of `shape` (1, 2 or 3 dimensions; the output has one channel): the fast
/// path of the `perlin` operator, and the function benchmarks call
/// (`perlin_field(Shape::d2(1024, 1024, 1), &PerlinParams::default(), Par::SERIAL)`).
pub fn perlin_field(shape: Shape, params: &PerlinParams, par: Par<'_>) -> Result<Field, ExecError> {
    let shape = Shape::new(shape.dims.clamp(1, 3), shape.size, 1);
    match shape.dims {
        1 => fill::<1>(shape, params, par),
        2 => fill::<2>(shape, params, par),
        _ => fill::<3>(shape, params, par),
    }
}

fn fill<const D: usize>(
    shape: Shape,
    params: &PerlinParams,
    par: Par<'_>,
) -> Result<Field, ExecError> {
    let [w, h, d] = shape.size;
    let (weight, count) = octave_weights(params);
    let tables = Tables::new(w, params.frequency, count).ok_or_else(oom)?;
    let rows = shape.rows();
    // Blocks of rows share a gradient cache; their size depends only on the shape.
    let block_rows = rows.div_ceil(32).max(1);
    let (weight, size) = (&weight[..count], [h, d]);
    let failed = AtomicBool::new(false);
    let field = new_field(&par, shape, block_rows, |first, block| {
        if fill_block::<D>(&tables, params, weight, size, first, block).is_none() {
            failed.store(true, Ordering::Relaxed);
        }
    })?;
    if failed.load(Ordering::Relaxed) {
        return Err(oom());
    }
    Ok(field)
}

/// Fills whole rows `first_row..` of the field; `None` if the gradient cache cannot be allocated.
fn fill_block<const D: usize>(
    tables: &Tables,
    params: &PerlinParams,
    weight: &[f32],
    [h, d]: [u32; 2],
    first_row: usize,
    block: &mut [f32],
) -> Option<()> {
    let corners = 1usize << D;
    let mut hashes: Vec<u32> = Vec::new();
    hashes.try_reserve_exact(tables.runs.len() * corners).ok()?;
    hashes.resize(tables.runs.len() * corners, 0);
    let mut cached = [u64::MAX; MAX_OCTAVES as usize];
    for (ri, row) in block.chunks_exact_mut(tables.width).enumerate() {
        let r = (first_row + ri) as u32;
        let (y, z) = (r % h.max(1), r / h.max(1));
        row.fill(0.5);
        for (o, &c) in weight.iter().enumerate() {
            let p = period(params.frequency, o as u32);
            let (j, j1, v) = if D >= 2 {
                axis_pos(y, p, h)
            } else {
                (0, 0, 0.0)
            };
            let (k, k1, wz) = if D >= 3 {
                axis_pos(z, p, d)
            } else {
                (0, 0, 0.0)
            };
            let rp = RowPos::new(v, wz);
            let runs = &tables.runs[tables.run_start[o]..tables.run_start[o + 1]];
            let hs = &mut hashes[tables.run_start[o] * corners..tables.run_start[o + 1] * corners];
            let key = u64::from(j) << 32 | u64::from(k);
            if cached[o] != key {
                let seed = octave_seed(params.seed, o as u32);
                corner_hashes::<D>(hs, runs, seed, [j, j1], [k, k1]);
                cached[o] = key;
            }
            let base = o * tables.width;
            let us = &tables.u[base..base + tables.width];
            let fus = &tables.fu[base..base + tables.width];
            for (run, hc) in runs.iter().zip(hs.chunks_exact(corners)) {
                let mut g = [[0.0f32; 3]; 8];
                for (g, &hash) in g.iter_mut().zip(hc) {
                    *g = gradient::<D>(hash);
                }
                let coeffs = cell_coeffs::<D>(&g, &rp, c);
                let (a, b) = (run.start as usize, run.end as usize);
                accumulate(&mut row[a..b], &us[a..b], &fus[a..b], &coeffs);
            }
        }
        for v in row.iter_mut() {
            *v = v.clamp(0.0, 1.0);
        }
    }
    Some(())
}

/// `hash3(seed, i, j, k)` of every corner of every run, with the hash's nesting hoisted.
fn corner_hashes<const D: usize>(
    out: &mut [u32],
    runs: &[Run],
    seed: u32,
    j: [u32; 2],
    k: [u32; 2],
) {
    let ms = mix32(seed);
    let hk = k.map(|k| mix32(k.wrapping_add(ms)));
    let hjk = hk.map(|hk| j.map(|j| mix32(j.wrapping_add(hk))));
    for (run, out) in runs.iter().zip(out.chunks_exact_mut(1 << D)) {
        for (corner, o) in out.iter_mut().enumerate() {
            let i = if corner & 1 == 0 { run.i } else { run.i1 };
            *o = mix32(i.wrapping_add(hjk[corner >> 2 & 1][corner >> 1 & 1]));
        }
    }
}

/// The inner loop: `acc += (P0 + P1·u) + fu·(Q0 + Q1·u)` over one cell's pixels.
#[inline(always)]
fn accumulate(acc: &mut [f32], u: &[f32], fu: &[f32], k: &[f32; 4]) {
    for ((a, &u), &fu) in acc.iter_mut().zip(u).zip(fu) {
        *a += eval(k, u, fu);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ops::perlin_reference;
    extern crate std;
    use std::println;

    fn field(dims: u8, size: [u32; 3], p: &PerlinParams, threads: usize) -> Field {
        let par = Par::new(threads);
        perlin_field(Shape::new(dims, size, 1), p, par).unwrap()
    }

    /// The tabulated, cached, vectorised rows compute exactly the per-sample definition.
    #[test]
    fn fast_path_matches_the_reference_bit_for_bit() {
        let sizes: [(u8, [u32; 3]); 12] = [
            (1, [1, 1, 1]),
            (1, [7, 1, 1]),
            (1, [300, 1, 1]),
            (2, [1, 1, 1]),
            (2, [3, 5, 1]),
            (2, [100, 60, 1]),
            (2, [64, 64, 1]),
            (2, [257, 33, 1]),
            (3, [1, 1, 1]),
            (3, [5, 7, 3]),
            (3, [16, 16, 16]),
            (3, [20, 9, 11]),
        ];
        let params = [
            PerlinParams::default(),
            PerlinParams {
                seed: 77,
                frequency: 3,
                octaves: 12,
                persistence: 0.9,
                amplitude: 7.5,
            },
            PerlinParams {
                seed: 255,
                frequency: 64,
                octaves: 3,
                persistence: 1.0,
                amplitude: 1.0,
            },
            PerlinParams {
                seed: 1,
                frequency: 1,
                octaves: 1,
                persistence: 0.25,
                amplitude: 16.0,
            },
        ];
        for (dims, size) in sizes {
            for p in &params {
                let f = field(dims, size, p, 2);
                let shape = f.shape();
                let mut i = 0;
                for z in 0..size[2] {
                    for y in 0..size[1] {
                        for x in 0..size[0] {
                            let want = perlin_reference(shape, p, x, y, z);
                            assert_eq!(
                                f.data()[i].to_bits(),
                                want.to_bits(),
                                "{dims}D {size:?} {p:?} at ({x}, {y}, {z}): {} vs {want}",
                                f.data()[i]
                            );
                            i += 1;
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn a_quarter_resolution_field_is_every_fourth_sample() {
        let p = PerlinParams {
            frequency: 3,
            octaves: 8,
            seed: 9,
            ..Default::default()
        };
        for p in [PerlinParams::default(), p] {
            let small = field(2, [256, 256, 1], &p, 1);
            let big = field(2, [1024, 1024, 1], &p, 1);
            for y in 0..256 {
                for x in 0..256 {
                    let (a, b) = (small.data()[y * 256 + x], big.data()[y * 4 * 1024 + x * 4]);
                    assert_eq!(a.to_bits(), b.to_bits(), "({x}, {y}): {a} vs {b}");
                }
            }
            let small = field(1, [256, 1, 1], &p, 1);
            let big = field(1, [1024, 1, 1], &p, 1);
            for x in 0..256 {
                assert_eq!(small.data()[x].to_bits(), big.data()[x * 4].to_bits());
            }
            let small = field(3, [12, 8, 16], &p, 1);
            let big = field(3, [48, 32, 64], &p, 1);
            for (i, &a) in small.data().iter().enumerate() {
                let (x, y, z) = (i % 12, i / 12 % 8, i / 96);
                let b = big.data()[(z * 4 * 32 + y * 4) * 48 + x * 4];
                assert_eq!(a.to_bits(), b.to_bits(), "({x}, {y}, {z})");
            }
        }
    }

    /// "Full contrast but little clipping" at the defaults, in every dimension.
    #[test]
    fn the_default_field_has_full_contrast_and_little_clipping() {
        for (dims, size) in [
            (1u8, [1 << 16, 1, 1]),
            (2, [512, 512, 1]),
            (3, [64, 64, 64]),
        ] {
            let p = PerlinParams::default();
            let f = field(dims, size, &p, 1);
            let d = f.data();
            let n = d.len() as f64;
            let mean = d.iter().map(|&v| f64::from(v)).sum::<f64>() / n;
            let var = d
                .iter()
                .map(|&v| (f64::from(v) - mean).powi(2))
                .sum::<f64>()
                / n;
            let clipped = d.iter().filter(|&&v| v == 0.0 || v == 1.0).count() as f64 / n;
            let lo = d.iter().copied().fold(1.0f32, f32::min);
            let hi = d.iter().copied().fold(0.0f32, f32::max);
            println!(
                "{dims}D: mean {mean:.3} std {:.3} range [{lo:.3}, {hi:.3}] clipped {clipped:.4}",
                var.sqrt()
            );
            assert!((mean - 0.5).abs() < 0.05, "{dims}D mean {mean}");
            assert!(
                (0.1..0.2).contains(&var.sqrt()),
                "{dims}D std {}",
                var.sqrt()
            );
            assert!(clipped < 0.005, "{dims}D clipped {clipped}");
            assert!(lo < 0.2 && hi > 0.8, "{dims}D range [{lo}, {hi}]");
        }
    }

    /// Single-thread speed of the default 1024² field:
    /// `cargo test --release -p grotto-runtime perlin_speed -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn perlin_speed() {
        let p = PerlinParams::default();
        let shape = Shape::d2(1024, 1024, 1);
        let mut best = f64::MAX;
        for _ in 0..20 {
            let t = std::time::Instant::now();
            let f = perlin_field(shape, &p, Par::SERIAL).unwrap();
            best = best.min(t.elapsed().as_secs_f64());
            assert!(f.data()[12345] > 0.0);
        }
        println!(
            "perlin 1024² × 6 octaves, 1 thread: {:.1} Mpx/s ({:.2} ms)",
            1.048_576 / best,
            best * 1e3
        );
        let t = std::time::Instant::now();
        let mut sum = 0.0f32;
        for y in 0..1024 {
            for x in 0..1024 {
                sum += perlin_reference(shape, &p, x, y, 0);
            }
        }
        let reference = t.elapsed().as_secs_f64();
        println!(
            "per-sample reference: {:.1} Mpx/s ({sum})",
            1.048_576 / reference
        );
    }
}
