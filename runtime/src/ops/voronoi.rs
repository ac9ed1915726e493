//! Voronoi distance fields (V1–V3, thesis §3.4): cells around random centres, each sample storing
//! its normalised toroidal distance to the nearest (F1) or second nearest (F2) centre, or the
//! difference F2 − F1, which is 0 on the cell borders.
//!
//! # The definition, stated once
//! * Centres: `count` points; point `i` has coordinate `unit_f32(hash3(seed, i, k, 0)) · n_k` on
//!   each used axis `k` (size `n_k`), 0 on unused axes ([`voronoi_points`]). The layout lives in
//!   normalised coordinates, so a 256² preview has its cells where the 1024² final has them, and a
//!   larger `count` keeps the first cells and adds new ones.
//! * Samples sit at integer pixel positions. Per axis, the toroidal distance is
//!   `t = min(|x − p|, n − |x − p|)` (eq. 3.3), and the squared distance is
//!   `tx² + (ty² + tz²)` in exactly that order, in `f32` (unused axes contribute `+0`).
//! * F1 and F2 are the square roots of the smallest and second smallest squared distance; with a
//!   single centre F2 = F1 (so F2 − F1 is 0). The field is divided by its maximum (a zero field stays
//!   zero), so it lies in [0, 1] and its maximum is exactly 1.
//!
//! A minimum over squared distances is exact and independent of the order the points are visited
//! in, so any search that never discards one of the two nearest points returns the same bits as
//! the brute force [`voronoi_brute_force`], which tests check.
//!
//! # Acceleration (V3)
//! The thesis builds a binary tree of point pairs with per-node radii and searches it per sample.
//! A per-sample tree walk is branchy and does not vectorise; here the pruning is done per *box of
//! samples* instead (`accel.rs`): the points sit in a grid of buckets (`buckets.rs`), each
//! bucket's box gets its candidates from the buckets around it, and boxes are halved down to
//! 16×16 (2D), 8×8×8 (3D) or 16 (1D) leaves, each keeping only its parent's candidates that can
//! still be among the two nearest anywhere in it (a conservative bound, with margins for
//! rounding). A leaf then evaluates its few candidates for all its samples with loops that
//! vectorise across x, reusing per-axis terms across rows (`leaf.rs`). On one core of the
//! development machine (baseline x86-64, SSE2) a 1024² field with 256 cells takes about 1.2 ms
//! (F1) to 1.7 ms (F2 − F1), against 0.9–1.4 s for the brute force.
//!
//! AVX2 was tried (the whole crate built with it, as a `#[target_feature]` copy would be): at
//! 1024² F2 − F1 gained 6–10% but F1 lost about 25%, so the runtime keeps the baseline code and
//! needs no feature detection.

use alloc::vec::Vec;

use crate::exec::ExecError;
use crate::field::{Field, Shape, Value, ValueType};
use crate::par::Par;
use crate::rng::{hash3, unit_f32};

use super::def::{InferCtx, Inferred, OpCtx, Params, TypeError, oom};

mod accel;
mod buckets;
mod leaf;
mod simd;
#[cfg(test)]
mod tests;

/// Which distance a Voronoi field stores.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VoronoiMode {
    /// Distance to the nearest centre: dark dots at the centres, bright far from them.
    F1,
    /// Distance to the second nearest centre.
    F2,
    /// F2 − F1: 0 on the cell borders, bright inside the cells.
    F2MinusF1,
}

impl VoronoiMode {
    /// The mode of the operator's enum parameter (0 = F1, 1 = F2, 2 = F2 − F1; larger is F2 − F1).
    pub const fn from_index(index: u32) -> Self {
        match index {
            0 => VoronoiMode::F1,
            1 => VoronoiMode::F2,
            _ => VoronoiMode::F2MinusF1,
        }
    }

    /// How many nearest points a sample needs: 1 for F1, 2 otherwise.
    pub(crate) const fn nearest(self) -> usize {
        match self {
            VoronoiMode::F1 => 1,
            _ => 2,
        }
    }
}

pub fn infer(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let mut p = Params::new(ctx.params);
    let (_seed, count, mode) = (p.u32(), p.u32(), p.u32());
    let shape = ctx.size()?.with_channels(1);
    // A leaf evaluates about 10–30 candidates per sample with two operations each.
    let work = if mode == 0 { 24 } else { 48 };
    let mut inferred = Inferred::new(ValueType::field(shape), work);
    (inferred.scratch_bytes, inferred.scratch_per_thread) = accel::scratch_bytes(shape, count);
    Ok(inferred)
}

/// Voronoi distance field (V1–V3, §3.4): for each sample `x`, with the centres `p` of
/// [`voronoi_points`] and the toroidal squared distance `ρ'(x, p)² = Σ_k min(|x_k − p_k|,
/// n_k − |x_k − p_k|)²` (eq. 3.3), `F1 = √min_p ρ'²`, `F2` the second smallest, and the output
/// `v / max(v)` for `v` = F1, F2 or F2 − F1. Computed by the pruned search of [`voronoi_field`],
/// bit for bit equal to [`voronoi_brute_force`].
pub fn run(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let mut p = Params::new(ctx.params);
    let (seed, count, mode) = (p.u32(), p.u32(), p.u32());
    let shape = field_shape(ctx.out.shape);
    let points = voronoi_points(seed, count.max(1), shape).ok_or_else(oom)?;
    #[cfg(feature = "fast")]
    let field = accel::field(shape, &points, VoronoiMode::from_index(mode), ctx.par)?;
    // The brute-force reference: the same bits (a test compares them), far less code.
    #[cfg(not(feature = "fast"))]
    let field =
        voronoi_brute_force(shape, &points, VoronoiMode::from_index(mode)).ok_or_else(oom)?;
    Ok(ctx.wrap(field))
}

/// The `count` cell centres of a seed, in pixel units of `shape`: coordinate `k` of point `i` is
/// `unit_f32(hash3(seed, i, k, 0)) · n_k` on the used axes, in `[0, n_k)`, and 0 on the others.
/// `None` if the allocation fails.
pub fn voronoi_points(seed: u32, count: u32, shape: Shape) -> Option<Vec<[f32; 3]>> {
    let mut points = Vec::new();
    points.try_reserve_exact(count as usize).ok()?;
    for i in 0..count {
        let mut p = [0.0f32; 3];
        for (k, c) in p
            .iter_mut()
            .enumerate()
            .take(usize::from(shape.dims.min(3)))
        {
            *c = unit_f32(hash3(seed, i, k as u32, 0)) * shape.size[k] as f32;
        }
        points.push(p);
    }
    Some(points)
}

/// The Voronoi field of `points` on `shape` (one channel; `shape.channels` is ignored), computed by
/// the pruned, vectorised search; `par` sets the threads (the result does not depend on them).
///
/// Each point's coordinates must lie in `[0, n_k)` for the size `n_k` of each used axis `k`, and
/// be 0 on the unused axes, as [`voronoi_points`] makes them. `None` if there are no points, a point is
/// out of range, the allocation fails or `par` is cancelled. The result equals
/// [`voronoi_brute_force`] bit for bit.
pub fn voronoi_field(
    shape: Shape,
    points: &[[f32; 3]],
    mode: VoronoiMode,
    par: Par<'_>,
) -> Option<Field> {
    let shape = field_shape(shape);
    if !points_valid(shape, points) {
        return None;
    }
    accel::field(shape, points, mode, par).ok()
}

/// The reference: every sample against every point, serially, with the same operations as
/// [`voronoi_field`] (see the module docs for the definition). Same arguments and `None` cases
/// (except cancellation).
pub fn voronoi_brute_force(shape: Shape, points: &[[f32; 3]], mode: VoronoiMode) -> Option<Field> {
    let shape = field_shape(shape);
    if !points_valid(shape, points) {
        return None;
    }
    let mut field = Field::try_new(shape).ok()?;
    let n = size_f32(shape);
    let [w, h, _] = shape.size.map(|s| s as usize);
    let mut max_value = 0.0f32;
    for (i, v) in field.data_mut().iter_mut().enumerate() {
        let pos = [(i % w) as f32, (i / w % h) as f32, (i / (w * h)) as f32];
        let mut d = (f32::INFINITY, f32::INFINITY);
        for p in points {
            d = insert(d, squared_distance(pos, *p, n));
        }
        *v = cell_value(d.0, d.1, mode);
        max_value = max(max_value, *v);
    }
    for v in field.data_mut() {
        *v = normalise(*v, max_value);
    }
    Some(field)
}

/// The one-channel shape of the field (unused axes forced to size 1, dims into 1..=3).
fn field_shape(shape: Shape) -> Shape {
    Shape::new(shape.dims.clamp(1, 3), shape.size, 1)
}

/// The sizes of the axes as floats (1 on unused axes).
pub(crate) fn size_f32(shape: Shape) -> [f32; 3] {
    shape.size.map(|s| s as f32)
}

/// Whether the public functions can take these points: at least one, every coordinate of a used
/// axis in `[0, n_k)` (which also rules out NaN), the others 0.
fn points_valid(shape: Shape, points: &[[f32; 3]]) -> bool {
    let n = size_f32(shape);
    let dims = usize::from(shape.dims);
    !points.is_empty()
        && points.iter().all(|p| {
            (0..3).all(|k| {
                if k < dims {
                    p[k] >= 0.0 && p[k] < n[k]
                } else {
                    p[k] == 0.0
                }
            })
        })
}

/// `min` without NaN handling (compiles to one `minps`); no NaN reaches these kernels.
#[inline(always)]
pub(crate) fn min(a: f32, b: f32) -> f32 {
    if a < b { a } else { b }
}

#[inline(always)]
pub(crate) fn max(a: f32, b: f32) -> f32 {
    if a > b { a } else { b }
}

#[inline(always)]
pub(crate) fn abs(a: f32) -> f32 {
    f32::from_bits(a.to_bits() & 0x7FFF_FFFF)
}

/// One axis of the toroidal distance, `t = min(|x − p|, n − |x − p|)` (eq. 3.3).
#[inline(always)]
pub(crate) fn axis_distance(x: f32, p: f32, n: f32) -> f32 {
    let d = abs(x - p);
    min(d, n - d)
}

/// `t²` of one axis.
#[inline(always)]
pub(crate) fn axis_term(x: f32, p: f32, n: f32) -> f32 {
    let t = axis_distance(x, p, n);
    t * t
}

/// The squared toroidal distance, `tx² + (ty² + tz²)`: the one order every kernel uses.
#[inline(always)]
pub(crate) fn squared_distance(pos: [f32; 3], p: [f32; 3], n: [f32; 3]) -> f32 {
    axis_term(pos[0], p[0], n[0]) + (axis_term(pos[1], p[1], n[1]) + axis_term(pos[2], p[2], n[2]))
}

/// Folds squared distance `s` into the two smallest so far `(d1, d2)`, `d1 ≤ d2`. The result is
/// the two smallest of the multiset seen, whatever the order.
#[inline(always)]
pub(crate) fn insert(d: (f32, f32), s: f32) -> (f32, f32) {
    (min(d.0, s), min(d.1, max(d.0, s)))
}

/// The second smallest squared distance: `d2`, or `d1` when there is a single point (then `d2`
/// is still infinite and F2 = F1).
#[inline(always)]
pub(crate) fn second(d1: f32, d2: f32) -> f32 {
    if d2 == f32::INFINITY { d1 } else { d2 }
}

/// The unnormalised value from the two smallest squared distances.
#[inline(always)]
pub(crate) fn cell_value(d1: f32, d2: f32, mode: VoronoiMode) -> f32 {
    let d2 = second(d1, d2);
    match mode {
        VoronoiMode::F1 => libm::sqrtf(d1),
        VoronoiMode::F2 => libm::sqrtf(d2),
        VoronoiMode::F2MinusF1 => libm::sqrtf(d2) - libm::sqrtf(d1),
    }
}

/// `v / max`, or 0 when the whole field is 0.
#[inline(always)]
pub(crate) fn normalise(v: f32, max_value: f32) -> f32 {
    if max_value > 0.0 { v / max_value } else { 0.0 }
}
