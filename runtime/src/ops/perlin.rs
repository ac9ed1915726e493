//! R2 — tileable Perlin gradient noise summed over octaves (fBm), thesis §3.1.2.
//!
//! # The definition
//!
//! Octave `o` (0-based) has a lattice of `p_o = frequency·2^o` cells per axis over the whole tile and
//! the weight `c_o = persistence^o · ½·amplitude / W` with `W = Σ_o persistence^o` (powers taken by
//! repeated `f32` multiplication). Lattice indices wrap modulo `p_o`, so every octave — and the sum —
//! tiles for any texture size, power of two or not. Sample `x` of an axis of `n` samples lies in cell
//! `i = ⌊x·p_o / n⌋` at `u = ((x·p_o) mod n) / n`, computed in integers and one `f32` division: a
//! field at a quarter of the resolution is, bit for bit, every fourth sample of the larger one.
//!
//! Corner gradients come from `hash3(seed ^ mix32(0x5045524C ^ o), i, j, k)` (unused axes 0):
//! in 2D one of the 8 directions (±1, ±1), (±1, 0), (0, ±1) by the top 3 bits; in 3D one of the 12
//! cube-edge vectors; in 1D a slope uniform in [−2, 2) (±1 alone makes every cell one of four
//! shapes). With these sets a single octave stays within about [−1, 1] in every dimension.
//!
//! Within a cell, along one row (fixed `v`, `w`), each corner's dot product is affine in `u`, and
//! the interpolation in `w` and then `v` (by `fade(t) = t³(t(6t − 15) + 10)`) is a constant mix of
//! them, so each of the cell's two x-edges is a line `T_a + S_a·(u − a)`. Interpolating those by
//! `fade(u)` gives the noise as
//!
//! `n(u) = (P0 + P1·u) + fade(u)·(Q0 + Q1·u)`, with `P0 = T0`, `P1 = S0`, `Q0 = (T1 − S1) − T0`,
//! `Q1 = S1 − S0`,
//!
//! all four scaled by `c_o` ([`cell_coeffs`] gives the exact operation order). This factored formula
//! *is* the definition: the field is `clamp(0.5 + Σ_o n_o, 0, 1)`, summed in octave order, and
//! [`perlin_reference`] computes it per sample while [`perlin_field`](super::perlin_rows::perlin_field)
//! computes the same IEEE operations row by row; a test there compares them bit for bit.
//!
//! # Contrast
//!
//! The ½ in `c_o` maps a value of ±1 of the weighted mean `S/W` to 0 and 1. Octaves are independent,
//! so the mean's spread shrinks as octaves are added (by √(Σp^{2o})/Σp^o, 0.59 for the defaults):
//! the default amplitude 2 gives full contrast with little clipping at 6 octaves, persistence ½.

use crate::field::Shape;
use crate::rng::{hash3, mix32};

/// Most octaves (more are ignored): `frequency·2^o` then stays below 2^31.
pub const MAX_OCTAVES: u32 = 16;
/// Largest lattice frequency (larger ones are clamped).
pub const MAX_FREQUENCY: u32 = 1 << 15;

/// The parameters of the `perlin` operator, as decoded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PerlinParams {
    pub seed: u32,
    /// Lattice cells per tile in octave 0 (clamped to `1..=MAX_FREQUENCY`).
    pub frequency: u32,
    /// Number of octaves (at most 16, `MAX_OCTAVES`); 0 gives a flat 0.5.
    pub octaves: u32,
    /// Amplitude ratio between successive octaves.
    pub persistence: f32,
    /// Contrast: the weighted mean `S/W` is scaled by `amplitude/2` around 0.5.
    pub amplitude: f32,
}

impl Default for PerlinParams {
    /// The operator's defaults (a test checks them against the operator list).
    fn default() -> Self {
        PerlinParams {
            seed: 0,
            frequency: 4,
            octaves: 6,
            persistence: 0.5,
            amplitude: 2.0,
        }
    }
}

/// Lattice cells per tile in octave `o`.
#[inline]
pub(super) fn period(frequency: u32, o: u32) -> u32 {
    frequency.clamp(1, MAX_FREQUENCY) << o
}

/// The seed of octave `o`'s gradients (octaves are independent, and octave 0 is not white noise's
/// hash of the same seed).
#[inline]
pub(super) fn octave_seed(seed: u32, o: u32) -> u32 {
    seed ^ mix32(0x5045_524C ^ o)
}

/// The octave weights `c_o` and their count.
pub(super) fn octave_weights(p: &PerlinParams) -> ([f32; MAX_OCTAVES as usize], usize) {
    let count = p.octaves.min(MAX_OCTAVES) as usize;
    let mut weight = [0.0f32; MAX_OCTAVES as usize];
    let mut amp = 1.0f32;
    let mut total = 0.0f32;
    for w in weight.iter_mut().take(count) {
        *w = amp;
        total += amp;
        amp *= p.persistence;
    }
    let scale = if total > 0.0 {
        0.5 * p.amplitude / total
    } else {
        0.0
    };
    for w in weight.iter_mut().take(count) {
        *w *= scale;
    }
    (weight, count)
}

/// Perlin's quintic fade `t³(t(6t − 15) + 10)`.
#[inline(always)]
pub(super) fn fade(t: f32) -> f32 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

/// Cell `i`, the next cell `i + 1 mod p`, and the offset `u ∈ [0, 1)` of sample `x` of `n` in a
/// lattice of `p` cells (exact integer arithmetic, one division).
#[inline]
pub(super) fn axis_pos(x: u32, p: u32, n: u32) -> (u32, u32, f32) {
    let n = n.max(1);
    let t = u64::from(x) * u64::from(p);
    let i = (t / u64::from(n)) as u32;
    let r = (t % u64::from(n)) as u32;
    let i1 = if i.wrapping_add(1) >= p { 0 } else { i + 1 };
    (i, i1, r as f32 / n as f32)
}

/// The 8 directions of the 2D gradients.
const G2: [[f32; 3]; 8] = [
    [1.0, 1.0, 0.0],
    [-1.0, 1.0, 0.0],
    [1.0, -1.0, 0.0],
    [-1.0, -1.0, 0.0],
    [1.0, 0.0, 0.0],
    [-1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, -1.0, 0.0],
];

/// The 12 cube-edge vectors of the 3D gradients (Perlin's improved noise).
const G3: [[f32; 3]; 12] = [
    [1.0, 1.0, 0.0],
    [-1.0, 1.0, 0.0],
    [1.0, -1.0, 0.0],
    [-1.0, -1.0, 0.0],
    [1.0, 0.0, 1.0],
    [-1.0, 0.0, 1.0],
    [1.0, 0.0, -1.0],
    [-1.0, 0.0, -1.0],
    [0.0, 1.0, 1.0],
    [0.0, -1.0, 1.0],
    [0.0, 1.0, -1.0],
    [0.0, -1.0, -1.0],
];

/// The gradient a lattice hash selects, in `D` dimensions.
#[inline(always)]
pub(super) fn gradient<const D: usize>(h: u32) -> [f32; 3] {
    match D {
        1 => [(h >> 8) as f32 * (4.0 / 16_777_216.0) - 2.0, 0.0, 0.0],
        2 => G2[(h >> 29) as usize],
        _ => G3[(((h >> 8) * 12) >> 24) as usize],
    }
}

/// What a row fixes: its offsets `v`, `w` in their cells, `v − 1`, `w − 1`, and their fades.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct RowPos {
    v: f32,
    v1: f32,
    fv: f32,
    w: f32,
    w1: f32,
    fw: f32,
}

impl RowPos {
    pub(super) fn new(v: f32, w: f32) -> Self {
        RowPos {
            v,
            v1: v - 1.0,
            fv: fade(v),
            w,
            w1: w - 1.0,
            fw: fade(w),
        }
    }
}

/// The coefficients `[P0, P1, Q0, Q1]`, scaled by `c`, of one cell along one row, from its corner
/// gradients `g[a | b<<1 | c<<2]` (`a`, `b`, `c` the corner's x, y, z side). Lerps run in z, then
/// y; each x-edge `a` becomes the line `T_a + S_a·(u − a)`.
#[inline(always)]
pub(super) fn cell_coeffs<const D: usize>(g: &[[f32; 3]; 8], r: &RowPos, c: f32) -> [f32; 4] {
    let edge = |a: usize| -> (f32, f32) {
        match D {
            1 => (g[a][0], 0.0),
            2 => {
                let (g0, g1) = (g[a], g[a | 2]);
                let (e0, e1) = (g0[1] * r.v, g1[1] * r.v1);
                (g0[0] + r.fv * (g1[0] - g0[0]), e0 + r.fv * (e1 - e0))
            }
            _ => {
                let along_z = |b: usize| -> (f32, f32) {
                    let (g0, g1) = (g[a | b << 1], g[a | b << 1 | 4]);
                    let vb = if b == 0 { r.v } else { r.v1 };
                    let e0 = g0[1] * vb + g0[2] * r.w;
                    let e1 = g1[1] * vb + g1[2] * r.w1;
                    (g0[0] + r.fw * (g1[0] - g0[0]), e0 + r.fw * (e1 - e0))
                };
                let ((s0, t0), (s1, t1)) = (along_z(0), along_z(1));
                (s0 + r.fv * (s1 - s0), t0 + r.fv * (t1 - t0))
            }
        }
    };
    let ((s0, t0), (s1, t1)) = (edge(0), edge(1));
    [c * t0, c * s0, c * ((t1 - s1) - t0), c * (s1 - s0)]
}

/// `n(u) = (P0 + P1·u) + fu·(Q0 + Q1·u)`.
#[inline(always)]
pub(super) fn eval(k: &[f32; 4], u: f32, fu: f32) -> f32 {
    (k[0] + k[1] * u) + fu * (k[2] + k[3] * u)
}

/// The field's value at sample `(x, y, z)` of `shape` (coordinates past `shape.dims` are ignored),
/// computed from scratch: the plain reference the fast path must match bit for bit.
///
/// One evaluator serves every dimension count: it always runs the 3D cell formula, with the
/// unused axes at cell 0 and fraction 0, so their fade weight is exactly 0 and every term they
/// add is `x + 0·(…) = x`. Only the gradient set depends on the dimension count. The terms it
/// adds can differ from a dedicated 1D or 2D formula only in the sign of a zero, which the sum
/// starting at 0.5 erases, so the result is the same bits (tested against the fast row kernel,
/// which has one formula per dimension count); in an intro build it is one copy of the code
/// instead of three.
pub fn perlin_reference(shape: Shape, params: &PerlinParams, x: u32, y: u32, z: u32) -> f32 {
    let dims = usize::from(shape.dims.clamp(1, 3));
    let pos = [x, y, z];
    let (weight, count) = octave_weights(params);
    let mut acc = 0.5f32;
    for o in 0..count {
        let p = period(params.frequency, o as u32);
        let s = octave_seed(params.seed, o as u32);
        let mut cells = [[0u32; 2]; 3];
        let mut frac = [0.0f32; 3];
        for axis in 0..dims {
            let (i, i1, u) = axis_pos(pos[axis], p, shape.size[axis]);
            cells[axis] = [i, i1];
            frac[axis] = u;
        }
        let mut g = [[0.0f32; 3]; 8];
        for (corner, g) in g.iter_mut().enumerate() {
            let h = hash3(
                s,
                cells[0][corner & 1],
                cells[1][corner >> 1 & 1],
                cells[2][corner >> 2 & 1],
            );
            *g = match dims {
                1 => gradient::<1>(h),
                2 => gradient::<2>(h),
                _ => gradient::<3>(h),
            };
        }
        let k = cell_coeffs::<3>(&g, &RowPos::new(frac[1], frac[2]), weight[o]);
        acc += eval(&k, frac[0], fade(frac[0]));
    }
    acc.clamp(0.0, 1.0)
}

/// Perlin fBm at a continuous point, for the sky's clouds (S2): the same 3D gradients, fade and
/// factored cell formula, with `pos` in octave-0 lattice units, octave `o` at `pos·2^o` on a lattice
/// of period `period·2^o` per axis (so it tiles with period `period` in `pos`), amplitudes
/// `persistence^o`. Returns `S/W = Σ_o persistence^o·n_o / Σ_o persistence^o`, within about
/// [−1, 1]; 0 for no octaves.
pub fn perlin_point(seed: u32, period: u32, octaves: u32, persistence: f32, pos: [f32; 3]) -> f32 {
    let mut amp = 1.0f32;
    let mut total = 0.0f32;
    let mut sum = 0.0f32;
    let mut scale = 1.0f32;
    for o in 0..octaves.min(MAX_OCTAVES) {
        let p = i64::from(self::period(period, o));
        let mut cells = [[0u32; 2]; 3];
        let mut frac = [0.0f32; 3];
        for axis in 0..3 {
            let q = pos[axis] * scale;
            let f = libm::floorf(q);
            let i = (f as i64).rem_euclid(p);
            cells[axis] = [i as u32, ((i + 1) % p) as u32];
            frac[axis] = q - f;
        }
        let s = octave_seed(seed, o);
        // `hash3(s, x, y, z) = mix(x + mix(y + mix(z + mix(s))))`: the inner levels are shared by
        // corners, so compute each once (the same values, 14 mixes instead of 32).
        let hs = mix32(s);
        let hz = cells[2].map(|z| mix32(z.wrapping_add(hs)));
        let mut g = [[0.0f32; 3]; 8];
        for (corner, g) in g.iter_mut().enumerate() {
            let hyz = mix32(cells[1][corner >> 1 & 1].wrapping_add(hz[corner >> 2 & 1]));
            let h = mix32(cells[0][corner & 1].wrapping_add(hyz));
            debug_assert_eq!(
                h,
                hash3(
                    s,
                    cells[0][corner & 1],
                    cells[1][corner >> 1 & 1],
                    cells[2][corner >> 2 & 1]
                )
            );
            *g = gradient::<3>(h);
        }
        let k = cell_coeffs::<3>(&g, &RowPos::new(frac[1], frac[2]), amp);
        sum += eval(&k, frac[0], fade(frac[0]));
        total += amp;
        amp *= persistence;
        scale *= 2.0;
    }
    if total > 0.0 { sum / total } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_operator_lists() {
        let op = crate::ops::OPS.iter().find(|op| op.opcode == 0x11).unwrap();
        let d = PerlinParams::default();
        let want = [
            d.seed as f32,
            d.frequency as f32,
            d.octaves as f32,
            d.persistence,
            d.amplitude,
        ];
        for (param, want) in op.params.iter().zip(want) {
            let super::super::ParamDefault::Num(v) = param.default else {
                panic!()
            };
            assert_eq!(v, want);
        }
    }

    #[test]
    fn gradients_are_drawn_evenly_from_their_sets() {
        let mut count2 = [0u32; 8];
        let mut count3 = [0u32; 12];
        let mut sum1 = 0.0f64;
        for i in 0..120_000u32 {
            let h = hash3(3, i, 0, 0);
            let g2 = gradient::<2>(h);
            count2[G2.iter().position(|g| *g == g2).unwrap()] += 1;
            let g3 = gradient::<3>(h);
            count3[G3.iter().position(|g| *g == g3).unwrap()] += 1;
            let g1 = gradient::<1>(h)[0];
            assert!((-2.0..2.0).contains(&g1));
            sum1 += f64::from(g1);
        }
        assert!(
            count2.iter().all(|&c| (14_000..16_000).contains(&c)),
            "{count2:?}"
        );
        assert!(
            count3.iter().all(|&c| (9_400..10_600).contains(&c)),
            "{count3:?}"
        );
        assert!((sum1 / 120_000.0).abs() < 0.02);
    }

    /// The factored formula is Perlin's: at the lattice points the noise is 0 and its slope along x
    /// is the corner gradient's x component.
    #[test]
    fn the_factored_cell_is_gradient_noise() {
        let g = [
            [1.0, 1.0, 0.0],
            [-1.0, 0.0, 1.0],
            [0.0, -1.0, 1.0],
            [1.0, 0.0, -1.0],
            [0.0, 1.0, -1.0],
            [-1.0, -1.0, 0.0],
            [1.0, -1.0, 0.0],
            [0.0, 1.0, 1.0],
        ];
        // On the corner row v = w = 0: n(0) = 0, n(1) = 0, n'(0) = g000.x, n'(1) = g100.x.
        let k = cell_coeffs::<3>(&g, &RowPos::new(0.0, 0.0), 1.0);
        let n = |u: f32| eval(&k, u, fade(u));
        assert_eq!(n(0.0), 0.0);
        assert!(n(1.0).abs() < 1e-6);
        let e = 1e-3;
        assert!((n(e) / e - g[0][0]).abs() < 1e-2);
        assert!(((n(1.0) - n(1.0 - e)) / e - g[1][0]).abs() < 1e-2);
        // Classic trilinear-of-dots at an interior point.
        let (u, v, w) = (0.3f32, 0.6f32, 0.8f32);
        let dot = |c: usize| {
            let (a, b, cc) = ((c & 1) as f32, (c >> 1 & 1) as f32, (c >> 2 & 1) as f32);
            g[c][0] * (u - a) + g[c][1] * (v - b) + g[c][2] * (w - cc)
        };
        let lerp = |a: f32, b: f32, t: f32| a + t * (b - a);
        let (fu, fv, fw) = (fade(u), fade(v), fade(w));
        let x00 = lerp(dot(0), dot(1), fu);
        let x10 = lerp(dot(2), dot(3), fu);
        let x01 = lerp(dot(4), dot(5), fu);
        let x11 = lerp(dot(6), dot(7), fu);
        let classic = lerp(lerp(x00, x10, fv), lerp(x01, x11, fv), fw);
        let k = cell_coeffs::<3>(&g, &RowPos::new(v, w), 1.0);
        assert!((eval(&k, u, fu) - classic).abs() < 1e-5);
    }

    #[test]
    fn perlin_point_tiles_and_follows_the_3d_field() {
        let (seed, period, octaves, persistence) = (5, 3, 5, 0.5);
        let mut lo = 0.0f32;
        let mut hi = 0.0f32;
        for i in 0..2000 {
            let t = i as f32 * 0.0137;
            let pos = [t * 1.3, 2.0 - t * 0.7, t * 0.4 + 0.25];
            let a = perlin_point(seed, period, octaves, persistence, pos);
            let shifted = pos.map(|c| c + period as f32);
            let b = perlin_point(seed, period, octaves, persistence, shifted);
            assert!((a - b).abs() < 1e-3, "{pos:?}: {a} vs {b}");
            lo = lo.min(a);
            hi = hi.max(a);
        }
        assert!(lo > -1.0 && hi < 1.0 && hi - lo > 0.5, "[{lo}, {hi}]");
        // S/W of the 3D field at a sample is perlin_point at that sample's lattice position.
        let p = PerlinParams {
            seed,
            frequency: period,
            octaves,
            persistence,
            amplitude: 1.0,
        };
        let shape = Shape::new(3, [24, 24, 24], 1);
        for (x, y, z) in [(0, 0, 0), (5, 7, 11), (23, 1, 17), (12, 12, 12)] {
            let s_w = (perlin_reference(shape, &p, x, y, z) - 0.5) * 2.0;
            let pos = [x, y, z].map(|c| c as f32 * period as f32 / 24.0);
            let point = perlin_point(seed, period, octaves, persistence, pos);
            assert!(
                (s_w - point).abs() < 1e-4,
                "({x}, {y}, {z}): {s_w} vs {point}"
            );
        }
        assert_eq!(perlin_point(seed, period, 0, 0.5, [0.3, 0.2, 0.1]), 0.0);
    }
}
