//! Surface vertices in batches: the edge crossings of a layer are gathered first (the densities
//! and gradients at both ends of each edge: scalar loads), then positions and normals are computed
//! for the whole batch — four vertices at a time with SSE on x86_64 with the `fast` feature.
//!
//! Per vertex this is exactly the arithmetic of the module docs of `extract.rs` (the same IEEE
//! operations in the same order; SSE's division and square root are correctly rounded like the
//! scalar ones), so the mesh is the same bits whichever path computes it; a test compares the two
//! on random, degenerate and non-finite inputs. Why: a vertex costs seven divisions and a square
//! root, which dominated marching tetrahedra (about three vertices per surface cell); four at a
//! time they cost about what one did.

/// Vertices per batch.
pub const BATCH: usize = 64;

/// The gathered inputs of up to [`BATCH`] vertices, one array per quantity (so that four
/// consecutive vertices load as one vector).
#[derive(Clone, Debug)]
pub struct Batch {
    pub len: usize,
    /// Sample coordinates of the edge's lower end.
    pub at: [[f32; BATCH]; 3],
    /// The edge's direction per axis: 0 or 1.
    pub dir: [[f32; BATCH]; 3],
    /// Densities at both ends.
    pub ha: [f32; BATCH],
    pub hb: [f32; BATCH],
    /// Central-difference gradients at both ends.
    pub ga: [[f32; BATCH]; 3],
    pub gb: [[f32; BATCH]; 3],
    /// Where the vertex goes in the slab's output.
    pub slot: [u32; BATCH],
}

impl Default for Batch {
    fn default() -> Self {
        Batch {
            len: 0,
            at: [[0.0; BATCH]; 3],
            dir: [[0.0; BATCH]; 3],
            ha: [0.0; BATCH],
            hb: [0.0; BATCH],
            ga: [[0.0; BATCH]; 3],
            gb: [[0.0; BATCH]; 3],
            slot: [0; BATCH],
        }
    }
}

/// What every vertex of an extraction shares.
#[derive(Clone, Copy, Debug)]
pub struct Consts {
    pub threshold: f32,
    pub smooth: bool,
    /// The volume's largest axis, as f32.
    pub n: f32,
    /// Edge fractions are kept within `[t_min, 1 − t_min]`.
    pub t_min: f32,
}

impl Batch {
    #[cfg(feature = "fast")]
    pub fn is_full(&self) -> bool {
        self.len == BATCH
    }

    /// Position and normal of vertex `k`, one at a time (the definition).
    #[inline]
    pub fn vertex(&self, k: usize, c: &Consts) -> ([f32; 3], [f32; 3]) {
        let (ha, hb) = (self.ha[k], self.hb[k]);
        let mut t = 0.5;
        if c.smooth {
            t = (c.threshold - ha) / (hb - ha);
            // A sample exactly at T would give t = 0 or 1 and put the vertices of all its edges on
            // it (zero-area triangles); keeping t inside the edge costs under 0.1 % of a cell.
            // Only non-finite densities make t NaN.
            t = if t.is_nan() {
                0.5
            } else {
                t.clamp(c.t_min, 1.0 - c.t_min)
            };
        }
        let d = [self.dir[0][k], self.dir[1][k], self.dir[2][k]];
        let position: [f32; 3] = core::array::from_fn(|i| (self.at[i][k] + d[i] * t) / c.n);
        let g: [f32; 3] = core::array::from_fn(|i| self.ga[i][k] * (1.0 - t) + self.gb[i][k] * t);
        let l2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
        let normal = if l2 > 0.0 && l2.is_finite() {
            let l = libm::sqrtf(l2);
            [-g[0] / l, -g[1] / l, -g[2] / l]
        } else {
            // No usable gradient: along the edge, from its inside end to its outside end.
            let s = if ha >= c.threshold { 1.0 } else { -1.0 };
            let l = libm::sqrtf(d[0] + d[1] + d[2]);
            [s * d[0] / l, s * d[1] / l, s * d[2] / l]
        };
        (position, normal)
    }

    /// Computes every vertex of the batch and hands each to `put(slot, position, normal)`, then
    /// empties the batch.
    pub fn finish(&mut self, c: &Consts, mut put: impl FnMut(usize, [f32; 3], [f32; 3])) {
        let mut k = 0;
        #[cfg(all(feature = "fast", target_arch = "x86_64"))]
        while k + 4 <= self.len {
            let (p, nrm) = sse::four(self, k, c);
            for i in 0..4 {
                put(self.slot[k + i] as usize, p[i], nrm[i]);
            }
            k += 4;
        }
        while k < self.len {
            let (p, nrm) = self.vertex(k, c);
            put(self.slot[k] as usize, p, nrm);
            k += 1;
        }
        self.len = 0;
    }
}

#[cfg(all(feature = "fast", target_arch = "x86_64"))]
mod sse {
    #![allow(
        unsafe_code,
        reason = "unaligned SSE loads from bounds-checked four-element slices"
    )]

    use core::arch::x86_64::{
        __m128, _mm_add_ps, _mm_and_ps, _mm_andnot_ps, _mm_cmpge_ps, _mm_cmpgt_ps, _mm_cmplt_ps,
        _mm_cmpunord_ps, _mm_div_ps, _mm_loadu_ps, _mm_max_ps, _mm_min_ps, _mm_mul_ps, _mm_or_ps,
        _mm_set1_ps, _mm_sqrt_ps, _mm_storeu_ps, _mm_sub_ps, _mm_xor_ps,
    };

    use super::{BATCH, Batch, Consts};

    #[inline]
    #[target_feature(enable = "sse2")]
    fn load(a: &[f32; BATCH], k: usize) -> __m128 {
        let s = &a[k..k + 4];
        // SAFETY: `s` holds four floats (bounds-checked above); `loadu` needs no alignment.
        unsafe { _mm_loadu_ps(s.as_ptr()) }
    }

    #[inline]
    #[target_feature(enable = "sse2")]
    fn lanes(v: __m128) -> [f32; 4] {
        let mut out = [0.0f32; 4];
        // SAFETY: `out` holds four floats; `storeu` needs no alignment.
        unsafe { _mm_storeu_ps(out.as_mut_ptr(), v) };
        out
    }

    /// `mask ? a : b` per lane.
    #[inline]
    #[target_feature(enable = "sse2")]
    fn select(mask: __m128, a: __m128, b: __m128) -> __m128 {
        _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b))
    }

    /// Vertices `k..k + 4`: [`Batch::vertex`] on four lanes.
    #[inline]
    pub fn four(b: &Batch, k: usize, c: &Consts) -> ([[f32; 3]; 4], [[f32; 3]; 4]) {
        // SAFETY: SSE2 is part of the x86_64 baseline, so every x86_64 CPU runs it.
        unsafe { four_sse2(b, k, c) }
    }

    #[target_feature(enable = "sse2")]
    fn four_sse2(b: &Batch, k: usize, c: &Consts) -> ([[f32; 3]; 4], [[f32; 3]; 4]) {
        let one = _mm_set1_ps(1.0);
        let half = _mm_set1_ps(0.5);
        let threshold = _mm_set1_ps(c.threshold);
        let (ha, hb) = (load(&b.ha, k), load(&b.hb, k));
        let t = if c.smooth {
            let t = _mm_div_ps(_mm_sub_ps(threshold, ha), _mm_sub_ps(hb, ha));
            // For a number, max-then-min is `clamp`; NaN lanes take 0.5.
            let clamped = _mm_min_ps(
                _mm_max_ps(t, _mm_set1_ps(c.t_min)),
                _mm_set1_ps(1.0 - c.t_min),
            );
            select(_mm_cmpunord_ps(t, t), half, clamped)
        } else {
            half
        };
        let n = _mm_set1_ps(c.n);
        let d = [load(&b.dir[0], k), load(&b.dir[1], k), load(&b.dir[2], k)];
        let u = _mm_sub_ps(one, t);
        let mut pos = [_mm_set1_ps(0.0); 3];
        let mut g = [_mm_set1_ps(0.0); 3];
        for i in 0..3 {
            pos[i] = _mm_div_ps(_mm_add_ps(load(&b.at[i], k), _mm_mul_ps(d[i], t)), n);
            g[i] = _mm_add_ps(
                _mm_mul_ps(load(&b.ga[i], k), u),
                _mm_mul_ps(load(&b.gb[i], k), t),
            );
        }
        let l2 = _mm_add_ps(
            _mm_add_ps(_mm_mul_ps(g[0], g[0]), _mm_mul_ps(g[1], g[1])),
            _mm_mul_ps(g[2], g[2]),
        );
        let usable = _mm_and_ps(
            _mm_cmpgt_ps(l2, _mm_set1_ps(0.0)),
            _mm_cmplt_ps(l2, _mm_set1_ps(f32::INFINITY)),
        );
        let l = _mm_sqrt_ps(l2);
        let sign = _mm_set1_ps(-0.0);
        let s = select(_mm_cmpge_ps(ha, threshold), one, _mm_set1_ps(-1.0));
        let fl = _mm_sqrt_ps(_mm_add_ps(_mm_add_ps(d[0], d[1]), d[2]));
        let mut nrm = [_mm_set1_ps(0.0); 3];
        for i in 0..3 {
            let from_gradient = _mm_div_ps(_mm_xor_ps(g[i], sign), l);
            let along_edge = _mm_div_ps(_mm_mul_ps(s, d[i]), fl);
            nrm[i] = select(usable, from_gradient, along_edge);
        }
        let (p0, p1, p2) = (lanes(pos[0]), lanes(pos[1]), lanes(pos[2]));
        let (q0, q1, q2) = (lanes(nrm[0]), lanes(nrm[1]), lanes(nrm[2]));
        let mut out = ([[0.0f32; 3]; 4], [[0.0f32; 3]; 4]);
        for j in 0..4 {
            out.0[j] = [p0[j], p1[j], p2[j]];
            out.1[j] = [q0[j], q1[j], q2[j]];
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The batched path (SSE where it is compiled) gives the bits of the one-at-a-time
    /// definition, also for degenerate and non-finite inputs.
    #[test]
    fn batched_vertices_equal_the_definition_bit_for_bit() {
        let mut rng = crate::rng::Lcg::new(7);
        let specials = [
            0.0,
            -0.0,
            0.5,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            1e-30,
            -1e30,
        ];
        for smooth in [true, false] {
            let c = Consts {
                threshold: 0.5,
                smooth,
                n: 37.0,
                t_min: 1.0 / 1024.0,
            };
            for round in 0..50 {
                let mut b = Batch::default();
                for k in 0..BATCH - round % 5 {
                    let mut r = || {
                        let v = rng.next_f32();
                        if round % 3 == 0 && v < 0.15 {
                            specials[(v * 53.0) as usize % specials.len()]
                        } else {
                            v * 2.0 - 0.5
                        }
                    };
                    let dir = 1 + (k % 7) as u8;
                    b.at = b.at.map(|mut a| {
                        a[k] = (k * 3 % 37) as f32;
                        a
                    });
                    for i in 0..3 {
                        b.dir[i][k] = f32::from(dir >> i & 1);
                        b.ga[i][k] = r();
                        b.gb[i][k] = r();
                    }
                    b.ha[k] = r();
                    b.hb[k] = r();
                    if round % 7 == 0 {
                        b.hb[k] = b.ha[k];
                        b.ga[0][k] = 0.0;
                        b.gb[0][k] = 0.0;
                    }
                    b.slot[k] = k as u32;
                    b.len = k + 1;
                }
                let want: alloc::vec::Vec<_> = (0..b.len).map(|k| b.vertex(k, &c)).collect();
                let mut seen = 0;
                b.finish(&c, |slot, p, n| {
                    let bits = |v: [f32; 3]| v.map(f32::to_bits);
                    assert_eq!(bits(p), bits(want[slot].0), "position {slot}");
                    assert_eq!(bits(n), bits(want[slot].1), "normal {slot}");
                    seen += 1;
                });
                assert_eq!(seen, want.len());
            }
        }
    }
}
