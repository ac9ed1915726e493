//! Volume operators (G1, G8, thesis §4.2.3): threshold, the cave's radial falloff and the
//! tunnel's painted tube. They work on fields of any channel count; threshold and falloff in any
//! dimension (a 2D falloff is a vignette), the tunnel in 3D. Alpha (channel 3 of 4) is kept, as
//! by the other per-sample operators.
//!
//! **Tunnel.** The thesis paints a tube along "a curve like one strand of lightning" between
//! opposite corners of the cube, the curve driven by two 1D noises: one turns the offset about the
//! corner-to-corner axis, the other sets its distance from the axis. Here curve `k` is
//! `A(s) + ρ(s)·(cos θ(s)·e₁ + sin θ(s)·e₂)` for `s ∈ [0, 1]`, with `A(s) = (s, s, s)` in
//! normalised coordinates, `e₁, e₂` an orthonormal pair across the axis, `θ = 4π·n₁(s)`,
//! `ρ = wiggle·n₂(s)·4s(1 − s)` (the envelope pins both ends to the corners). `n₁, n₂` are 1D
//! fractal value noises in [0, 1): four octaves of hashed lattice values (R1's `hash3`, seeded by
//! the seed, the curve and the noise), smoothstep-interpolated, frequency doubling and amplitude
//! halving per octave — the jagged-but-continuous look of lightning. They live here because the
//! runtime's noise module is 2D/3D-field shaped; a 1D point evaluator is a dozen lines.
//!
//! The tube's profile is `p = max(0, 1 − dist / radius)`, the maximum over all curves and points
//! (a maximum is exact and order-free, so rows can run on any thread). *Paint* adds it to the
//! volume (the thesis: noise scaled below the threshold, then the tunnel painted in: the tube is
//! solid); *carve* subtracts it (noise above the threshold, the tunnel is empty space: the mesh
//! faces into the tunnel, which is what a camera flying through it wants). Distances are measured
//! in normalised coordinates (each axis `i / n`) inside the cube, *not* on the torus: on the
//! torus all eight corners are one point, and the tube's ends would leave a piece of ball at
//! every corner of the mesh instead of two mouths. So this one operator's output does not tile —
//! a tunnel is meant for marching, whose cells do not wrap either.

use alloc::vec::Vec;

use crate::exec::ExecError;
use crate::field::Field;
use crate::ops::def::{new_vec, rows};
use crate::par::Par;
use crate::rng::{hash3, unit_f32};

/// Applies `f(v, sample index)` to every colour channel of every sample, in place (alpha kept).
fn per_sample(
    field: &mut Field,
    par: &Par<'_>,
    f: impl Fn(f32, [usize; 3]) -> f32 + Sync,
) -> Result<(), ExecError> {
    // Without `fast`, one loop for every operator, calling `f` through a `dyn` reference.
    #[cfg(not(feature = "fast"))]
    let f: &(dyn Fn(f32, [usize; 3]) -> f32 + Sync) = &f;
    per_sample_with(field, par, f)
}

fn per_sample_with(
    field: &mut Field,
    par: &Par<'_>,
    f: impl Fn(f32, [usize; 3]) -> f32 + Sync,
) -> Result<(), ExecError> {
    let s = field.shape();
    let h = s.height() as usize;
    let ch = usize::from(s.channels);
    let colour = if ch == 4 { 3 } else { ch };
    let row_len = s.row_len();
    rows(par, field.data_mut(), row_len, |r, row| {
        let (y, z) = (r % h, r / h);
        for (x, sample) in row.chunks_exact_mut(ch).enumerate() {
            for v in &mut sample[..colour] {
                *v = f(*v, [x, y, z]);
            }
        }
    })?;
    Ok(())
}

/// Threshold (G1): `v ≥ T → 1`, else 0.
pub fn threshold(field: &mut Field, level: f32, par: &Par<'_>) -> Result<(), ExecError> {
    per_sample(field, par, |v, _| if v >= level { 1.0 } else { 0.0 })
}

/// The falloff factor at distance `r` from the centre: 1 up to `inner`, 0 from `outer`,
/// `(1 − s)^exponent` between, `s = (r − inner)/(outer − inner)`.
pub fn falloff_factor(r: f32, inner: f32, outer: f32, exponent: f32) -> f32 {
    if r <= inner {
        1.0
    } else if r >= outer {
        0.0
    } else {
        libm::powf(1.0 - (r - inner) / (outer - inner), exponent)
    }
}

/// Radial falloff (G8 cave): `v·k(r)`, `r` the distance of the sample's normalised coordinate
/// `(i / n − ½, …)` from the centre over the field's axes, so `r = ½` at the middle of a face.
pub fn falloff(
    field: &mut Field,
    inner: f32,
    outer: f32,
    exponent: f32,
    par: &Par<'_>,
) -> Result<(), ExecError> {
    let s = field.shape();
    let dims = usize::from(s.dims);
    let size = s.size.map(|n| n as f32);
    per_sample(field, par, |v, i| {
        let mut r2 = 0.0;
        for a in 0..dims {
            let u = i[a] as f32 / size[a] - 0.5;
            r2 += u * u;
        }
        v * falloff_factor(libm::sqrtf(r2), inner, outer, exponent)
    })
}

/// Octaves of the tunnel's 1D noises.
const OCTAVES: u32 = 4;

/// 1D fractal value noise in [0, 1) at `s`, `frequency` lattice cells per unit at the first octave.
pub fn noise_1d(seed: u32, stream: u32, frequency: f32, s: f32) -> f32 {
    let (mut sum, mut norm, mut amp, mut f) = (0.0, 0.0, 1.0, frequency);
    for o in 0..OCTAVES {
        let u = s * f;
        let cell = libm::floorf(u);
        let t = u - cell;
        let t = t * t * (3.0 - 2.0 * t);
        let i = cell as i32 as u32;
        let a = unit_f32(hash3(seed, i, stream, o));
        let b = unit_f32(hash3(seed, i.wrapping_add(1), stream, o));
        sum += amp * (a + (b - a) * t);
        norm += amp;
        amp *= 0.5;
        f *= 2.0;
    }
    sum / norm
}

/// Point `s ∈ [0, 1]` of tunnel curve `k`, in normalised coordinates (see the module docs): from
/// corner (0, 0, 0) at `s = 0` to corner (1, 1, 1) at `s = 1`. Public so a camera can follow it.
pub fn tunnel_curve(seed: u32, k: u32, frequency: f32, wiggle: f32, s: f32) -> [f32; 3] {
    const R2: f32 = core::f32::consts::FRAC_1_SQRT_2;
    // 1/√6 and 2/√6.
    const R6: f32 = 0.408_248_3;
    const E1: [f32; 3] = [R2, -R2, 0.0];
    const E2: [f32; 3] = [R6, R6, -2.0 * R6];
    let theta = 4.0 * core::f32::consts::PI * noise_1d(seed, 2 * k, frequency, s);
    let rho = wiggle * noise_1d(seed, 2 * k + 1, frequency, s) * 4.0 * s * (1.0 - s);
    let (c, sn) = (libm::cosf(theta), libm::sinf(theta));
    [
        s + rho * (c * E1[0] + sn * E2[0]),
        s + rho * (c * E1[1] + sn * E2[1]),
        s + rho * (c * E1[2] + sn * E2[2]),
    ]
}

/// Samples of a curve before thinning.
const FINE: u32 = 4096;

/// Samples of a row whose profile is built at a time (on the stack).
const CHUNK: usize = 512;

/// The points of all curves, at most `radius / 4` apart along each curve. The `FINE + 1`
/// samples of every curve are evaluated in parallel (two 1D noises and a rotation each: most of
/// a tunnel's time on one thread), then thinned in order.
fn tunnel_points(
    seed: u32,
    count: u32,
    frequency: f32,
    wiggle: f32,
    radius: f32,
    par: &Par<'_>,
) -> Result<Vec<[f32; 3]>, ExecError> {
    let per_curve = FINE as usize + 1;
    let fine = new_vec(
        par,
        count as usize * per_curve,
        256,
        [0.0; 3],
        |b, block| {
            for (j, p) in (b * 256..).zip(block.iter_mut()) {
                let (k, i) = ((j / per_curve) as u32, (j % per_curve) as u32);
                *p = tunnel_curve(seed, k, frequency, wiggle, i as f32 / FINE as f32);
            }
        },
    )?;
    // At most every fine sample is kept.
    let mut points = Vec::new();
    points
        .try_reserve_exact(fine.len())
        .map_err(|_| super::super::def::oom())?;
    let spacing2 = (radius * 0.25) * (radius * 0.25);
    for curve in fine.chunks(per_curve) {
        let mut last: Option<[f32; 3]> = None;
        for (i, &p) in curve.iter().enumerate() {
            let keep = match last {
                None => true,
                Some(q) => {
                    let d = [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
                    i == FINE as usize || d[0] * d[0] + d[1] * d[1] + d[2] * d[2] >= spacing2
                }
            };
            if keep {
                points.push(p);
                last = Some(p);
            }
        }
    }
    Ok(points)
}

/// Scratch bytes of a tunnel of `count` curves of `radius` through `depth` layers: every curve's
/// fine samples, the points kept of them (at most as many, reserved exactly), and each layer's
/// list of the points whose ball reaches it (a point reaches at most `2·radius·depth + 1`
/// layers; a list grows by doubling from 4, so it holds at most twice its length plus 4).
pub fn tunnel_scratch(count: u32, radius: f32, depth: u32) -> u64 {
    let fine = u64::from(count) * (u64::from(FINE) + 1);
    // `as` truncates (and saturates): + 2 covers the rounding up.
    let reach = (2.0 * radius.clamp(0.0, 1.0) * depth as f32) as u64 + 2;
    let entries = fine * reach.min(u64::from(depth));
    fine * 12 * 2 + 2 * entries * 4 + u64::from(depth) * (24 + 16)
}

/// Tunnel (G8): adds (`carve = false`) or subtracts the tube profile of `count` curves.
/// Samples are never wrapped: the tube is clipped at the cube's faces.
pub fn tunnel(
    field: &mut Field,
    seed: u32,
    count: u32,
    radius: f32,
    wiggle: f32,
    frequency: f32,
    carve: bool,
    par: &Par<'_>,
) -> Result<(), ExecError> {
    if radius <= 0.0 {
        return Ok(());
    }
    let points = tunnel_points(seed, count, frequency, wiggle, radius, par)?;
    let s = field.shape();
    let (w, h, d) = (s.width() as usize, s.height() as usize, s.depth() as usize);
    let (wf, hf, df) = (w as f32, h as f32, d as f32);
    // Per z layer, the points whose ball reaches it.
    let mut layers: Vec<Vec<u32>> = Vec::new();
    layers
        .try_reserve_exact(d)
        .map_err(|_| super::super::def::oom())?;
    layers.resize(d, Vec::new());
    for (i, p) in points.iter().enumerate() {
        let lo = (libm::ceilf((p[2] - radius) * df) as i64).max(0);
        let hi = (libm::floorf((p[2] + radius) * df) as i64).min(d as i64 - 1);
        for z in lo..=hi {
            let layer = &mut layers[z as usize];
            layer.try_reserve(1).map_err(|_| super::super::def::oom())?;
            layer.push(i as u32);
        }
    }
    let ch = usize::from(s.channels);
    let colour = if ch == 4 { 3 } else { ch };
    let sign = if carve { -1.0 } else { 1.0 };
    let inv_r = 1.0 / radius;
    let row_len = s.row_len();
    rows(par, field.data_mut(), row_len, |r, row| {
        let (y, z) = (r % h, r / h);
        let (v, wz) = (y as f32 / hf, z as f32 / df);
        // The row's profile, a chunk of samples at a time in a stack buffer.
        for x0 in (0..w).step_by(CHUNK) {
            let n = CHUNK.min(w - x0);
            let mut prof = [0.0f32; CHUNK];
            for &i in &layers[z] {
                let p = points[i as usize];
                let (dy, dz) = (v - p[1], wz - p[2]);
                let rest = radius * radius - dy * dy - dz * dz;
                if rest <= 0.0 {
                    continue;
                }
                let half = libm::sqrtf(rest);
                let lo = (libm::ceilf((p[0] - half) * wf) as i64).max(x0 as i64);
                let hi = (libm::floorf((p[0] + half) * wf) as i64).min((x0 + n) as i64 - 1);
                for x in lo.max(0) as usize..(hi + 1).max(0) as usize {
                    let dx = x as f32 / wf - p[0];
                    let dist = libm::sqrtf(dx * dx + dy * dy + dz * dz);
                    let q = 1.0 - dist * inv_r;
                    if q > prof[x - x0] {
                        prof[x - x0] = q;
                    }
                }
            }
            let samples = row[x0 * ch..(x0 + n) * ch].chunks_exact_mut(ch);
            for (sample, &q) in samples.zip(&prof[..n]) {
                if q > 0.0 {
                    for c in &mut sample[..colour] {
                        *c += sign * q;
                    }
                }
            }
        }
    })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::field::Shape;

    #[test]
    fn the_falloff_factor_is_one_inside_zero_outside_and_falls_between() {
        assert_eq!(falloff_factor(0.1, 0.25, 0.5, 1.0), 1.0);
        assert_eq!(falloff_factor(0.5, 0.25, 0.5, 1.0), 0.0);
        assert_eq!(falloff_factor(0.375, 0.25, 0.5, 1.0), 0.5);
        assert_eq!(falloff_factor(0.375, 0.25, 0.5, 2.0), 0.25);
        // Inner beyond outer: 1 up to inner, 0 after, never a division by zero.
        assert_eq!(falloff_factor(0.3, 0.4, 0.2, 1.0), 1.0);
        assert_eq!(falloff_factor(0.45, 0.4, 0.2, 1.0), 0.0);
    }

    #[test]
    fn the_curve_joins_opposite_corners_and_stays_continuous() {
        let a = tunnel_curve(7, 0, 4.0, 0.2, 0.0);
        let b = tunnel_curve(7, 0, 4.0, 0.2, 1.0);
        assert_eq!(a, [0.0; 3]);
        assert_eq!(b, [1.0; 3]);
        let mut prev = a;
        let mut off_axis = 0.0f32;
        for i in 1..=1000 {
            let p = tunnel_curve(7, 0, 4.0, 0.2, i as f32 / 1000.0);
            let step = (0..3).map(|k| (p[k] - prev[k]).abs()).fold(0.0, f32::max);
            assert!(step < 0.02, "jump of {step} at {i}");
            // Distance from the axis: the component across (1,1,1).
            let m = (p[0] + p[1] + p[2]) / 3.0;
            off_axis = off_axis.max(libm::sqrtf((0..3).map(|k| (p[k] - m) * (p[k] - m)).sum()));
            prev = p;
        }
        assert!(off_axis > 0.02 && off_axis <= 0.2, "{off_axis}");
    }

    #[test]
    fn painting_raises_the_volume_along_the_curve_only() {
        let (r, n) = (0.1, 32);
        let mut f = Field::try_new(Shape::new(3, [n, n, n], 1)).unwrap();
        tunnel(&mut f, 3, 1, r, 0.0, 4.0, false, &Par::SERIAL).unwrap();
        // Wiggle 0: the tube is around the diagonal, drawn as balls at most r/4 apart, so the
        // profile is between 1 − (dist + r/8)/r and 1 − dist/r, dist the distance to the axis.
        for (x, y, z) in [
            (16, 16, 16),
            (17, 16, 15),
            (18, 16, 16),
            (16, 14, 17),
            (10, 12, 11),
        ] {
            let p = [x, y, z].map(|i| i as f32 / n as f32);
            let m = (p[0] + p[1] + p[2]) / 3.0;
            let dist = libm::sqrtf((0..3).map(|k| (p[k] - m) * (p[k] - m)).sum());
            let v = f.at(x, y, z, 0);
            let (lo, hi) = (
                (1.0 - (dist + r / 8.0) / r).max(0.0),
                (1.0 - dist / r).max(0.0),
            );
            assert!(
                v >= lo - 1e-6 && v <= hi + 1e-6,
                "{x} {y} {z}: {v} not in [{lo}, {hi}]"
            );
        }
        assert_eq!(f.at(16, 0, 16, 0), 0.0);
        let mut g = Field::try_new(Shape::new(3, [n, n, n], 1)).unwrap();
        tunnel(&mut g, 3, 1, r, 0.0, 4.0, true, &Par::SERIAL).unwrap();
        assert_eq!(g.at(17, 16, 15, 0), -f.at(17, 16, 15, 0));
    }
}
