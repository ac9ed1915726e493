//! Sampling a field between its samples (S5, thesis §3.12): trilinear interpolation with wrap, of
//! a value and of the density gradient — what point collisions against the cave need.
//!
//! Coordinates are in samples (sample `i` at `i`, the thesis's convention for this step); a mesh
//! made by marching cubes, tetrahedra or terrain has its positions in samples divided by the
//! source's largest axis, and [`Sampler::from_mesh`] converts. The point is first wrapped into
//! the field, `P₁ = ((P₀ mod r) + r) mod r`, then with `I = ⌊P₁⌋` and `v = P₁ − I`:
//!
//! ```text
//! h0 = (1 − v0)·h(I)   + v0·h(Ix)      h01 = (1 − v1)·h0  + v1·h1
//! h1 = (1 − v0)·h(Iy)  + v0·h(Iyx)     h23 = (1 − v1)·h2  + v1·h3
//! h2 = (1 − v0)·h(Iz)  + v0·h(Izx)     h   = (1 − v2)·h01 + v2·h23
//! h3 = (1 − v0)·h(Izy) + v0·h(Izyx)
//! ```
//!
//! (the subscripts say which axes get `+1`, wrapped). A 2D or 1D field is sampled the same way
//! (its missing axes have one sample, so they interpolate between a sample and itself).
//!
//! The gradient is eq. 3.6's central difference `h(I + x) − h(I − x)` (per axis, with wrap, not
//! divided by the spacing) at the eight neighbours, interpolated by the same formulas — the
//! thesis stores the gradient as a field and samples it like any other. On an edge of the sample
//! grid that is exactly how marching cubes computes its vertex normals, so a vertex's normal and
//! [`Sampler::normal`] at its position agree (marching tetrahedra's vertices on face and main
//! diagonals interpolate linearly between the diagonal's ends, which differs from trilinear by a
//! fraction of a degree). Points with non-finite coordinates give NaN, never a panic.

use crate::field::Field;

/// Reads one channel of a field at fractional sample coordinates, with wrap.
#[derive(Clone, Copy, Debug)]
pub struct Sampler<'a> {
    field: &'a Field,
    channel: usize,
}

impl<'a> Sampler<'a> {
    /// Channel `channel` of `field` (clamped to its last channel).
    pub fn new(field: &'a Field, channel: usize) -> Self {
        let last = usize::from(field.shape().channels.max(1)) - 1;
        Sampler {
            field,
            channel: channel.min(last),
        }
    }

    /// A mesh position (sample coordinates divided by the largest axis) in sample coordinates.
    pub fn from_mesh(&self, p: [f32; 3]) -> [f32; 3] {
        let n = self.field.shape().size.into_iter().max().unwrap_or(1) as f32;
        [p[0] * n, p[1] * n, p[2] * n]
    }

    #[inline]
    fn h(&self, x: i64, y: i64, z: i64) -> f32 {
        self.field.at(x, y, z, self.channel)
    }

    /// `I` and `v` for point `p`: the wrapped integer corner and the fractions.
    #[inline]
    fn corner(&self, p: [f32; 3]) -> ([i64; 3], [f32; 3]) {
        let size = self.field.shape().size;
        let mut i = [0i64; 3];
        let mut v = [0f32; 3];
        for a in 0..3 {
            let r = size[a] as f32;
            let wrapped = p[a] - libm::floorf(p[a] / r) * r;
            let f = libm::floorf(wrapped);
            // `as` saturates (NaN → 0); `at` wraps the index, so I = r is I = 0.
            i[a] = f as i64;
            v[a] = wrapped - f;
        }
        (i, v)
    }

    /// The thesis's seven interpolations over the eight corners of `h`.
    #[inline]
    fn blend(v: [f32; 3], h: impl Fn(i64, i64, i64) -> f32) -> f32 {
        let lerp = |a: f32, b: f32, t: f32| (1.0 - t) * a + t * b;
        let h0 = lerp(h(0, 0, 0), h(1, 0, 0), v[0]);
        let h1 = lerp(h(0, 1, 0), h(1, 1, 0), v[0]);
        let h2 = lerp(h(0, 0, 1), h(1, 0, 1), v[0]);
        let h3 = lerp(h(0, 1, 1), h(1, 1, 1), v[0]);
        let h01 = lerp(h0, h1, v[1]);
        let h23 = lerp(h2, h3, v[1]);
        lerp(h01, h23, v[2])
    }

    /// The value at `p` (sample coordinates), trilinear with wrap.
    pub fn value(&self, p: [f32; 3]) -> f32 {
        let (i, v) = self.corner(p);
        Self::blend(v, |dx, dy, dz| self.h(i[0] + dx, i[1] + dy, i[2] + dz))
    }

    /// The central-difference gradient (eq. 3.6) at sample `(x, y, z)`, with wrap.
    pub fn gradient_at_sample(&self, x: i64, y: i64, z: i64) -> [f32; 3] {
        [
            self.h(x + 1, y, z) - self.h(x - 1, y, z),
            self.h(x, y + 1, z) - self.h(x, y - 1, z),
            self.h(x, y, z + 1) - self.h(x, y, z - 1),
        ]
    }

    /// The gradient at `p`: eq. 3.6 at the eight neighbours, interpolated trilinearly.
    pub fn gradient(&self, p: [f32; 3]) -> [f32; 3] {
        let (i, v) = self.corner(p);
        let g = |dx, dy, dz| self.gradient_at_sample(i[0] + dx, i[1] + dy, i[2] + dz);
        let mut corners = [[0f32; 3]; 8];
        for (c, out) in corners.iter_mut().enumerate() {
            *out = g((c & 1) as i64, (c >> 1 & 1) as i64, (c >> 2 & 1) as i64);
        }
        let axis =
            |a: usize| Self::blend(v, |dx, dy, dz| corners[(dx + 2 * dy + 4 * dz) as usize][a]);
        [axis(0), axis(1), axis(2)]
    }

    /// The outward surface normal at `p` for a solid where density ≥ T: `−g / |g|`, or `None`
    /// where the gradient vanishes.
    pub fn normal(&self, p: [f32; 3]) -> Option<[f32; 3]> {
        let g = self.gradient(p);
        let l2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
        (l2 > 0.0 && l2.is_finite()).then(|| {
            let l = libm::sqrtf(l2);
            [-g[0] / l, -g[1] / l, -g[2] / l]
        })
    }

    /// Whether `p` is inside the solid (density ≥ `threshold`, the marching threshold).
    pub fn inside(&self, p: [f32; 3], threshold: f32) -> bool {
        self.value(p) >= threshold
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::field::Shape;
    use alloc::vec::Vec;

    /// A field whose value is an affine function of the sample index except across the wrap.
    fn ramp() -> Field {
        let s = Shape::new(3, [4, 5, 6], 1);
        let data: Vec<f32> = (0..120)
            .map(|i| {
                let (x, y, z) = (i % 4, i / 4 % 5, i / 20);
                x as f32 + 10.0 * y as f32 + 100.0 * z as f32
            })
            .collect();
        Field::from_vec(s, data).unwrap()
    }

    #[test]
    fn samples_are_hit_exactly_and_between_is_linear() {
        let f = ramp();
        let s = Sampler::new(&f, 0);
        assert_eq!(s.value([1.0, 2.0, 3.0]), 321.0);
        // Affine inside a cell: trilinear interpolation reproduces it.
        let v = s.value([1.25, 2.5, 3.75]);
        assert!((v - (1.25 + 25.0 + 375.0)).abs() < 1e-3, "{v}");
    }

    #[test]
    fn points_wrap_into_the_field() {
        let f = ramp();
        let s = Sampler::new(&f, 0);
        assert_eq!(s.value([1.0 + 4.0, 2.0 - 10.0, 3.0 + 60.0]), 321.0);
        // Between the last and first sample of x: from 3 to 0.
        assert!((s.value([3.5, 0.0, 0.0]) - 1.5).abs() < 1e-6);
        assert!((s.value([-0.5, 0.0, 0.0]) - 1.5).abs() < 1e-6);
    }

    #[test]
    fn the_gradient_is_the_central_difference_interpolated() {
        let f = ramp();
        let s = Sampler::new(&f, 0);
        // Inside (away from the wrap) the central difference of an affine field is 2·slope.
        assert_eq!(s.gradient([1.0, 2.0, 3.0]), [2.0, 20.0, 200.0]);
        let g = s.gradient([1.5, 2.25, 2.5]);
        assert!(
            (g[0] - 2.0).abs() < 1e-4 && (g[1] - 20.0).abs() < 1e-3 && (g[2] - 200.0).abs() < 1e-2
        );
        // At x = 0 the wrap sees 3 on the left: (1 − 3).
        assert_eq!(s.gradient_at_sample(0, 2, 2)[0], -2.0);
        assert_eq!(s.normal([1.0, 2.0, 3.0]).map(|n| n[2] < 0.0), Some(true));
        assert!(s.value([f32::NAN, 0.0, 0.0]).is_nan());
    }
}
