//! The leaf kernel: every candidate of a leaf against every sample of it (V3).
//!
//! Per candidate, `tx²` for the leaf's columns, `ty²` for its rows and `tz²` for its slices go
//! into tables; a row of samples is then `tx² + (ty² + tz²)` and a running minimum (two for F2):
//! one add and one or three min/max per candidate per sample, over 16 (3D: 8) lanes, which the
//! compiler turns into SIMD code. Everything is specialised on the axis count, the lane count
//! and the mode, so no branch is left in the inner loops.

use alloc::vec::Vec;

use super::accel::{Cands, Grid, Oom, Region};
#[cfg(doc)]
use super::cell_value;
use super::simd::sqrt_lanes;
use super::{VoronoiMode, axis_term, insert, max, min, second};

/// The most samples of a leaf along an axis; along x, the width of the vectorised loops.
pub(super) const LANES: usize = 16;

/// Leaf sizes in 1D, 2D and 3D. 3D leaves are narrower: with a third axis, the candidates of a
/// box grow with its extent cubed, and 16×8×8 leaves evaluated twice as many as 8×8×8 ones.
const LEAF_1D: [u32; 3] = [16, 1, 1];
const LEAF_2D: [u32; 3] = [16, 16, 1];
const LEAF_3D: [u32; 3] = [8, 8, 8];

/// Leaf size per axis for a field of `dims` axes.
pub(super) fn leaf_size(dims: u8) -> [u32; 3] {
    match dims {
        1 => LEAF_1D,
        2 => LEAF_2D,
        _ => LEAF_3D,
    }
}

/// Per-candidate axis terms of a leaf, grown to the largest candidate list seen.
#[derive(Debug, Default)]
pub(super) struct Tables {
    x: Vec<[f32; LANES]>,
    y: Vec<[f32; LANES]>,
    z: Vec<[f32; LANES]>,
}

impl Tables {
    /// Makes room for `n` candidates.
    pub fn reserve(&mut self, n: usize) -> Result<(), Oom> {
        for t in [&mut self.x, &mut self.y, &mut self.z] {
            if t.len() < n {
                t.try_reserve_exact(n - t.len()).map_err(|_| Oom)?;
                t.resize(n, [0.0; LANES]);
            }
        }
        Ok(())
    }
}

/// Evaluates the candidates `c` for every sample of the leaf `r`, writing the unnormalised
/// values into `out` (the block's rows, from `first_row`); returns their maximum. The tables
/// must hold at least as many entries as there are candidates.
pub(super) fn evaluate(
    g: &Grid,
    c: &Cands,
    t: &mut Tables,
    r: Region,
    out: &mut [f32],
    first_row: usize,
) -> f32 {
    const F1: u8 = VoronoiMode::F1 as u8;
    const F2: u8 = VoronoiMode::F2 as u8;
    const F21: u8 = VoronoiMode::F2MinusF1 as u8;
    const W1: usize = LEAF_1D[0] as usize;
    const W2: usize = LEAF_2D[0] as usize;
    const W3: usize = LEAF_3D[0] as usize;
    type Kernel = fn(&Grid, &Cands, &mut Tables, Region, &mut [f32], usize) -> f32;
    let kernel: Kernel = match (g.dims, g.mode) {
        (1, VoronoiMode::F1) => leaf_in::<1, W1, F1>,
        (1, VoronoiMode::F2) => leaf_in::<1, W1, F2>,
        (1, VoronoiMode::F2MinusF1) => leaf_in::<1, W1, F21>,
        (2, VoronoiMode::F1) => leaf_in::<2, W2, F1>,
        (2, VoronoiMode::F2) => leaf_in::<2, W2, F2>,
        (2, VoronoiMode::F2MinusF1) => leaf_in::<2, W2, F21>,
        (_, VoronoiMode::F1) => leaf_in::<3, W3, F1>,
        (_, VoronoiMode::F2) => leaf_in::<3, W3, F2>,
        (_, VoronoiMode::F2MinusF1) => leaf_in::<3, W3, F21>,
    };
    kernel(g, c, t, r, out, first_row)
}

/// [`evaluate`] for `D` used axes, leaves `L` samples wide and the mode numbered `M`.
fn leaf_in<const D: usize, const L: usize, const M: u8>(
    g: &Grid,
    c: &Cands,
    t: &mut Tables,
    r: Region,
    out: &mut [f32],
    first_row: usize,
) -> f32 {
    const F1: u8 = VoronoiMode::F1 as u8;
    let nc = c.len();
    let (tx, ty, tz) = (&mut t.x[..nc], &mut t.y[..nc], &mut t.z[..nc]);
    let base: [[f32; LANES]; 3] =
        core::array::from_fn(|k| core::array::from_fn(|l| (r.lo[k] + l as u32) as f32));
    axis_table::<L>(&base[0], c.xs(), g.n[0], tx);
    if D >= 2 {
        axis_table::<L>(&base[1], c.ys(), g.n[1], ty);
    }
    if D >= 3 {
        axis_table::<L>(&base[2], c.zs(), g.n[2], tz);
    }

    let width = (r.hi[0] - r.lo[0]) as usize;
    let (w, h) = (g.size[0] as usize, g.size[1] as usize);
    let mut lane_max = [0.0f32; L];
    for z in r.lo[2]..r.hi[2] {
        let jz = ((z - r.lo[2]) as usize).min(L - 1);
        for y in r.lo[1]..r.hi[1] {
            let jy = ((y - r.lo[1]) as usize).min(L - 1);
            let (d1, d2) = nearest::<D, L>(M != F1, tx, ty, tz, jy, jz);
            let row = y as usize + z as usize * h - first_row;
            let start = row * w + r.lo[0] as usize;
            let dst = &mut out[start..start + width];
            finish::<M, L>(&d1, &d2, dst, &mut lane_max);
        }
    }
    lane_max.iter().fold(0.0, |m, &x| max(m, x))
}

/// `table[i][l]` = the axis term of `base[l]` and `p[i]` for `l < N`: a leaf's per-axis squared
/// distances.
#[inline(always)]
fn axis_table<const N: usize>(base: &[f32; LANES], p: &[f32], n: f32, table: &mut [[f32; LANES]]) {
    for (t, &p) in table.iter_mut().zip(p) {
        for l in 0..N.min(LANES) {
            t[l] = axis_term(base[l], p, n);
        }
    }
}

/// The smallest (and with `second` the second smallest) squared distance for the `L` samples of
/// one leaf row: `tx² + (ty² + tz²)` over the candidates. The terms of unused axes are `+0`, and
/// adding `+0` to a non-negative float changes no bit, so they are left out.
#[inline(always)]
fn nearest<const D: usize, const L: usize>(
    second: bool,
    tx: &[[f32; LANES]],
    ty: &[[f32; LANES]],
    tz: &[[f32; LANES]],
    jy: usize,
    jz: usize,
) -> ([f32; L], [f32; L]) {
    let mut d1 = [f32::INFINITY; L];
    let mut d2 = [f32::INFINITY; L];
    for ((t, y), z) in tx.iter().zip(ty).zip(tz) {
        let r = match D {
            1 => 0.0,
            2 => y[jy],
            _ => y[jy] + z[jz],
        };
        for l in 0..L.min(LANES) {
            let s = if D == 1 { t[l] } else { t[l] + r };
            if second {
                (d1[l], d2[l]) = insert((d1[l], d2[l]), s);
            } else {
                d1[l] = min(d1[l], s);
            }
        }
    }
    (d1, d2)
}

/// Writes the values of one leaf row (as [`cell_value`] computes them), and takes them into the
/// per-lane maxima.
#[inline(always)]
fn finish<const M: u8, const L: usize>(
    d1: &[f32; L],
    d2: &[f32; L],
    out: &mut [f32],
    lane_max: &mut [f32; L],
) {
    let mut v = *d1;
    match VoronoiMode::from_index(u32::from(M)) {
        VoronoiMode::F1 => sqrt_lanes(&mut v),
        VoronoiMode::F2 => {
            v = core::array::from_fn(|l| second(d1[l], d2[l]));
            sqrt_lanes(&mut v);
        }
        VoronoiMode::F2MinusF1 => {
            let mut f2: [f32; L] = core::array::from_fn(|l| second(d1[l], d2[l]));
            sqrt_lanes(&mut f2);
            sqrt_lanes(&mut v);
            v = core::array::from_fn(|l| f2[l] - v[l]);
        }
    }
    if let Ok(full) = <&mut [f32; L]>::try_from(&mut *out) {
        // A whole leaf row: fixed-size moves, where a slice copy would call `memmove`.
        *full = v;
    } else {
        for (o, &x) in out.iter_mut().zip(&v) {
            *o = x;
        }
        // Lanes past the leaf's edge are not samples.
        v = core::array::from_fn(|l| if l < out.len() { v[l] } else { 0.0 });
    }
    // Per lane, so the maximum is vector code rather than a chain of scalar steps.
    for l in 0..L {
        lane_max[l] = max(lane_max[l], v[l]);
    }
}
