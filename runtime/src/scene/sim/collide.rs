//! Points against a density field (S5, thesis §3.12).
//!
//! The field is the cave's volume, and the point is in the object space of the cave's mesh (the
//! marching operators put sample `i` at `i / n`, `n` the largest axis), so sample coordinates are
//! the position times `n` ([`crate::sample::Sampler::from_mesh`]). The point is wrapped into the
//! field and the eight neighbours interpolated trilinearly (the thesis's `h0 … h(P0)`); it is
//! inside where the value is at least the threshold `T` — the same `T` marching tetrahedra meshed
//! the surface at. The normal is the density gradient's (eq. 3.6 at the eight neighbours,
//! interpolated the same way), pointing out of the solid.
//!
//! **Response.** A point that ends a step inside is moved back along the segment it travelled
//! this step to a position found outside — a secant step to just short of the crossing, then
//! halving until the bracket is within 1/256 of a sample (at most 10 times) — so it never ends a
//! step inside. The thesis moves the point "to
//! the surface"; going back along the path rather than along the normal is the same within a
//! step's length, and it cannot land the point in another pocket of rock, which a push along an
//! interpolated normal near a thin wall can. The velocity is then reflected about the normal
//! (angle in = angle out) and scaled by the loss factor (see [`super::particles`] and
//! [`super::elastic`] for which part of it). A point whose position before the step was inside
//! too (it was born inside) is pushed along the normal, half a sample at a time, up to four
//! samples; if it is still inside it is [`Hit::Stuck`].

use super::super::math::{self, Vec3};
use super::super::parts::Shared;
use crate::sample::Sampler;

/// Collisions against a density field: the field, its threshold and the loss factor.
#[derive(Clone, Debug, PartialEq)]
pub struct Collider {
    /// A 3D field (channel 0 is the density).
    pub volume: Shared,
    /// Inside where the density is at least this.
    pub threshold: f32,
    /// The factor a bounce scales the velocity by, `[0, 1]` (1 = no loss).
    pub bounce: f32,
}

/// What a collision check found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Hit {
    /// The point is outside.
    Clear,
    /// The point was inside and has been moved back out; the surface's outward normal.
    Surface(Vec3),
    /// The point is inside and could not be moved out (it started inside).
    Stuck,
}

impl Collider {
    /// The sampler for this collider's field (`None` if the volume is not a field, or empty).
    pub fn probe(&self) -> Option<Probe<'_>> {
        let field = self.volume.field()?;
        let shape = field.shape();
        let size = shape.size.map(|n| n as usize);
        if size.contains(&0) {
            return None;
        }
        Some(Probe {
            data: field.data(),
            size,
            channels: usize::from(shape.channels.max(1)),
            scale: shape.size.into_iter().max().unwrap_or(1) as f32,
            threshold: self.threshold,
            reference: Sampler::new(field, 0),
        })
    }
}

/// A collider's field ready to sample: [`Sampler`]'s value and normal computed with the wrap
/// resolved once per axis instead of per lookup (the same IEEE operations in the same order, so
/// the same bits; `tests/sim_collide.rs` compares them).
#[derive(Clone, Copy, Debug)]
pub struct Probe<'a> {
    data: &'a [f32],
    size: [usize; 3],
    channels: usize,
    /// Mesh coordinates × scale = sample coordinates.
    scale: f32,
    threshold: f32,
    reference: Sampler<'a>,
}

/// Along one axis of `r` samples: the wrapped indices of samples `I − 1 … I + 2` and the
/// fraction `v`, as [`Sampler`] computes them.
#[inline]
fn axis(p: f32, r: usize) -> ([usize; 4], f32) {
    let rf = r as f32;
    let wrapped = p - floor(p / rf) * rf;
    let f = floor(wrapped);
    // `f` is a whole number in `0..=r` but for rounding at the ends (−1) and points far out;
    // those take the sampler's own wrap (`as` saturates, NaN → 0, then `rem_euclid`).
    let i = if f >= 0.0 && f < rf {
        f as usize
    } else if f == rf {
        0
    } else {
        (f as i64).rem_euclid(r as i64) as usize
    };
    let prev = if i == 0 { r - 1 } else { i - 1 };
    let next = if i + 1 == r { 0 } else { i + 1 };
    let next2 = if next + 1 == r { 0 } else { next + 1 };
    ([prev, i, next, next2], wrapped - f)
}

/// `libm::floorf`'s result (every bit, the sign of zero included) without its software path
/// for the common case of `|x| < 2²³`, where the conversion to `i32` is exact.
#[inline]
pub fn floor(x: f32) -> f32 {
    if x.abs() < 8_388_608.0 {
        let t = (x as i32) as f32;
        if t == x {
            x
        } else if t > x {
            t - 1.0
        } else {
            t
        }
    } else {
        libm::floorf(x)
    }
}

#[inline]
fn lerp(a: f32, b: f32, t: f32) -> f32 {
    (1.0 - t) * a + t * b
}

impl Probe<'_> {
    /// Halvings of the step when moving a point back out.
    pub const BISECTIONS: u32 = 10;

    fn samples(&self, p: Vec3) -> Vec3 {
        math::scale(p, self.scale)
    }

    /// The plain sampler (the reference the fast path matches).
    pub fn sampler(&self) -> &Sampler<'_> {
        &self.reference
    }

    #[inline]
    fn h(&self, x: usize, y: usize, z: usize) -> f32 {
        let i = ((z * self.size[1] + y) * self.size[0] + x) * self.channels;
        self.data.get(i).copied().unwrap_or(0.0)
    }

    /// Trilinear value at sample coordinates `q` ([`Sampler::value`]).
    fn value_at(&self, q: Vec3) -> f32 {
        let (xs, vx) = axis(q[0], self.size[0]);
        let (ys, vy) = axis(q[1], self.size[1]);
        let (zs, vz) = axis(q[2], self.size[2]);
        let (x0, x1, y0, y1, z0, z1) = (xs[1], xs[2], ys[1], ys[2], zs[1], zs[2]);
        let h0 = lerp(self.h(x0, y0, z0), self.h(x1, y0, z0), vx);
        let h1 = lerp(self.h(x0, y1, z0), self.h(x1, y1, z0), vx);
        let h2 = lerp(self.h(x0, y0, z1), self.h(x1, y0, z1), vx);
        let h3 = lerp(self.h(x0, y1, z1), self.h(x1, y1, z1), vx);
        lerp(lerp(h0, h1, vy), lerp(h2, h3, vy), vz)
    }

    /// The interpolated central-difference gradient at sample coordinates `q`
    /// ([`Sampler::gradient`]).
    fn gradient_at(&self, q: Vec3) -> Vec3 {
        let (xs, vx) = axis(q[0], self.size[0]);
        let (ys, vy) = axis(q[1], self.size[1]);
        let (zs, vz) = axis(q[2], self.size[2]);
        let mut corners = [[0f32; 3]; 8];
        for (c, g) in corners.iter_mut().enumerate() {
            let (dx, dy, dz) = (c & 1, c >> 1 & 1, c >> 2 & 1);
            let (x, y, z) = (xs[1 + dx], ys[1 + dy], zs[1 + dz]);
            *g = [
                self.h(xs[2 + dx], y, z) - self.h(xs[dx], y, z),
                self.h(x, ys[2 + dy], z) - self.h(x, ys[dy], z),
                self.h(x, y, zs[2 + dz]) - self.h(x, y, zs[dz]),
            ];
        }
        let axis_blend = |a: usize| {
            let h0 = lerp(corners[0][a], corners[1][a], vx);
            let h1 = lerp(corners[2][a], corners[3][a], vx);
            let h2 = lerp(corners[4][a], corners[5][a], vx);
            let h3 = lerp(corners[6][a], corners[7][a], vx);
            lerp(lerp(h0, h1, vy), lerp(h2, h3, vy), vz)
        };
        [axis_blend(0), axis_blend(1), axis_blend(2)]
    }

    /// The density at `p` (mesh coordinates).
    pub fn density(&self, p: Vec3) -> f32 {
        self.value_at(self.samples(p))
    }

    /// Whether `p` (mesh coordinates) is inside the solid.
    pub fn inside(&self, p: Vec3) -> bool {
        self.density(p) >= self.threshold
    }

    /// The outward normal at `p` ([`Sampler::normal`]), or `fallback` where the gradient
    /// vanishes.
    pub fn normal(&self, p: Vec3, fallback: Vec3) -> Vec3 {
        let g = self.gradient_at(self.samples(p));
        let l2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
        if l2 > 0.0 && l2.is_finite() {
            let l = libm::sqrtf(l2);
            [-g[0] / l, -g[1] / l, -g[2] / l]
        } else {
            fallback
        }
    }

    /// Checks the point that moved from `old` to `*new` this step and moves it out if it ended
    /// inside (see the module docs).
    pub fn resolve(&self, old: Vec3, new: &mut Vec3) -> Hit {
        let after = self.density(*new);
        // Outside, or not a number (a point that is not finite collides with nothing).
        if after < self.threshold || after.is_nan() {
            return Hit::Clear;
        }
        let back = math::normalise_or(math::sub(old, *new), [0.0, 1.0, 0.0]);
        let normal = self.normal(*new, back);
        let before = self.density(old);
        if before < self.threshold {
            let (mut outside, mut inside) = (old, *new);
            // One secant step to just short of where the density crosses the threshold (it is
            // nearly linear over a step), then halving until the bracket is within 1/256 of a
            // sample (a point resting on the surface moves less than that in a step, and is put
            // back at once).
            let t = 0.99 * (self.threshold - before) / (after - before);
            if t > 0.0 && t < 1.0 {
                let q = [
                    old[0] + (new[0] - old[0]) * t,
                    old[1] + (new[1] - old[1]) * t,
                    old[2] + (new[2] - old[2]) * t,
                ];
                if self.inside(q) {
                    inside = q;
                } else {
                    outside = q;
                }
            }
            let mut span = math::length(math::sub(inside, outside)) * self.scale;
            for _ in 0..Self::BISECTIONS {
                if span.is_nan() || span <= 1.0 / 256.0 {
                    break;
                }
                span *= 0.5;
                let mid = [
                    0.5 * (outside[0] + inside[0]),
                    0.5 * (outside[1] + inside[1]),
                    0.5 * (outside[2] + inside[2]),
                ];
                if self.inside(mid) {
                    inside = mid;
                } else {
                    outside = mid;
                }
            }
            *new = outside;
            return Hit::Surface(normal);
        }
        let half_sample = 0.5 / self.scale;
        for i in 1..=8 {
            let q = math::add(*new, math::scale(normal, half_sample * i as f32));
            if !self.inside(q) {
                *new = q;
                return Hit::Surface(normal);
            }
        }
        Hit::Stuck
    }
}

/// `v` reflected about the plane of unit normal `n`: `v − 2(v·n)n`.
pub fn reflect(v: Vec3, n: Vec3) -> Vec3 {
    math::sub(v, math::scale(n, 2.0 * math::dot(v, n)))
}
