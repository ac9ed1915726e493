//! The pruned search behind [`super::voronoi_field`] (V3).
//!
//! Points are sorted into a grid of buckets of about one point each (`buckets.rs`). The field is
//! cut into parallel blocks (bands of 64 rows in 2D, slabs of 8 slices in 3D, the whole row in
//! 1D); each block is taken bucket by bucket, and each bucket's box is halved along every axis
//! longer than a leaf (16, 16×16 or 8×8×8 samples) down to leaves. Every box keeps the
//! candidates of its parent that may still be among the `k` nearest (k = 1 for F1, 2 otherwise)
//! of some sample in it:
//!
//! * for each candidate, per axis, the smallest and largest toroidal distance to the box (the
//!   distance along a circle is a tent: 0 at the point, `n/2` at its antipode, so both bounds come
//!   from the box ends unless the point or its antipode lies inside);
//! * `U` = the k-th smallest of the largest distances: every sample of the box has at least `k`
//!   points within `U`;
//! * candidates whose smallest distance exceeds `U` cannot be among the k nearest anywhere in
//!   the box, and are dropped.
//!
//! A bucket's first list comes from a window of buckets around it, grown until every point
//! outside the window is farther than `U` from the bucket.
//!
//! Both bounds are widened by a relative margin of 2⁻¹⁶ and an absolute one of `Σ n_k² · 2⁻²⁰`,
//! far more than the rounding of the per-sample formula (each axis term is within `n_k² · 2⁻²²` of
//! the exact value) and of the bounds themselves, so a dropped point is never one of the k nearest,
//! and the minimum over the kept points is the same float as over all points. Extra candidates
//! only cost time.
//!
//! Leaves are then evaluated by `leaf.rs`.
//!
//! Rejected: filtering the whole block's points down a box hierarchy without buckets (a box much
//! larger than the cells has a large `U` and keeps nearly every point, so 4096 points cost more
//! to prune than to evaluate), and per-sample searches (the thesis's tree of point pairs, or
//! buckets scanned in rings per sample), which prune better per sample but walk branchy code for
//! every sample and do not vectorise.

use alloc::vec::Vec;
use core::sync::atomic::{AtomicBool, AtomicU32, Ordering};

use crate::exec::ExecError;
use crate::field::{Field, Shape};
use crate::ops::def::{new_field, oom, rows};
use crate::par::Par;

use super::buckets::{Buckets, bucket_count, bucket_extent, buffer};
use super::leaf::{self, LANES, Tables, leaf_size};
use super::{VoronoiMode, axis_distance, insert, max, min, normalise};

/// Relative widening of the pruning bounds (see the module docs).
const MARGIN_REL: f32 = 1.0 / 65_536.0;

/// Rows (`y + z·h`) per parallel block; whole slabs in 3D.
fn block_rows(shape: Shape) -> usize {
    match shape.dims {
        1 => 1,
        2 => 64,
        _ => shape.height() as usize * 8,
    }
}

/// Temporary bytes for `count` points on `shape`: `(all, per_thread)`. All: the points, the
/// buckets (start offsets, a cursor per bucket while sorting, the sorted coordinates), and one
/// thread's share; each thread computing a block holds the candidate lists of every level (and
/// the list of levels), two bound buffers and the leaf's axis tables.
pub(super) fn scratch_bytes(shape: Shape, count: u32) -> (u64, u64) {
    let leaf = leaf_size(shape.dims);
    let extent = bucket_extent(shape, leaf, count);
    let buckets: u64 = bucket_count(shape, extent)
        .iter()
        .map(|&c| u64::from(c))
        .product();
    let depth = (0..3)
        .map(|k| {
            let leaves = extent[k].div_ceil(leaf[k]).max(1);
            u64::from(leaves.next_power_of_two().trailing_zeros())
        })
        .max()
        .unwrap_or(0);
    let count = u64::from(count);
    let levels = (depth + 2).max(16) * size_of::<Cands>() as u64;
    let per_thread = levels + count * (12 * (depth + 2) + 8 + 3 * 4 * LANES as u64);
    let shared = 12 * count + 4 * (buckets + 1) + 4 * buckets + 12 * count;
    (shared + per_thread, per_thread)
}

/// An allocation failed inside a block.
#[derive(Clone, Copy, Debug)]
pub(super) struct Oom;

/// A box of samples, half-open per axis.
#[derive(Clone, Copy, Debug)]
pub(super) struct Region {
    pub lo: [u32; 3],
    pub hi: [u32; 3],
}

impl Region {
    fn intersect(&self, other: &Region) -> Region {
        Region {
            lo: core::array::from_fn(|k| self.lo[k].max(other.lo[k])),
            hi: core::array::from_fn(|k| self.hi[k].min(other.hi[k])),
        }
    }
}

/// What every block shares.
#[derive(Debug)]
pub(super) struct Grid {
    /// Axis sizes as floats (1 on unused axes).
    pub n: [f32; 3],
    half: [f32; 3],
    pub size: [u32; 3],
    pub dims: u8,
    leaf: [u32; 3],
    /// Absolute widening of the bounds, in squared samples.
    margin: f32,
    /// Nearest points each sample needs.
    k: usize,
    pub mode: VoronoiMode,
}

impl Grid {
    fn new(shape: Shape, mode: VoronoiMode) -> Self {
        let n = super::size_f32(shape);
        Grid {
            n,
            half: n.map(|v| v * 0.5),
            size: shape.size,
            dims: shape.dims,
            leaf: leaf_size(shape.dims),
            margin: (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]) * (1.0 / 1_048_576.0),
            k: mode.nearest(),
            mode,
        }
    }

    /// The box of the block whose first row is `first_row` (rows are `y + z·h`).
    fn block_region(&self, first_row: usize, rows: usize) -> Region {
        let [w, h, d] = self.size;
        if self.dims == 3 {
            let h = h as usize;
            Region {
                lo: [0, 0, (first_row / h) as u32],
                hi: [w, h as u32, ((first_row + rows) / h).min(d as usize) as u32],
            }
        } else {
            Region {
                lo: [0, first_row as u32, 0],
                hi: [w, (first_row + rows).min(h as usize) as u32, 1],
            }
        }
    }
}

/// Candidate points, structure of arrays: the first `len` entries of each buffer. Buffers only
/// grow, so after the first few boxes of a block nothing is allocated.
#[derive(Debug, Default)]
pub(super) struct Cands {
    x: Vec<f32>,
    y: Vec<f32>,
    z: Vec<f32>,
    len: usize,
}

impl Cands {
    /// Empties the list and makes room for `n` points.
    pub fn reset(&mut self, n: usize) -> Result<(), Oom> {
        self.len = 0;
        for v in [&mut self.x, &mut self.y, &mut self.z] {
            if v.len() < n {
                v.try_reserve_exact(n - v.len()).map_err(|_| Oom)?;
                v.resize(n, 0.0);
            }
        }
        Ok(())
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn xs(&self) -> &[f32] {
        &self.x[..self.len]
    }

    pub fn ys(&self) -> &[f32] {
        &self.y[..self.len]
    }

    pub fn zs(&self) -> &[f32] {
        &self.z[..self.len]
    }

    /// Appends points, within the room [`Cands::reset`] made.
    pub fn extend(&mut self, x: &[f32], y: &[f32], z: &[f32]) {
        let (a, b) = (self.len, self.len + x.len());
        self.x[a..b].copy_from_slice(x);
        self.y[a..b].copy_from_slice(y);
        self.z[a..b].copy_from_slice(z);
        self.len = b;
    }
}

/// One block's working memory.
struct Search<'g> {
    grid: &'g Grid,
    buckets: &'g Buckets,
    /// Candidates per level of the box hierarchy: level 0 holds the points gathered around a
    /// bucket, level 1 those its samples may need, each further level those of a half box.
    levels: Vec<Cands>,
    lo: Vec<f32>,
    hi: Vec<f32>,
    tables: Tables,
}

impl<'g> Search<'g> {
    fn new(grid: &'g Grid, buckets: &'g Buckets, points: usize) -> Result<Self, Oom> {
        let mut levels = Vec::new();
        levels.try_reserve(16).map_err(|_| Oom)?;
        levels.push(Cands::default());
        levels.push(Cands::default());
        Ok(Search {
            grid,
            buckets,
            levels,
            lo: buffer(points, 0.0)?,
            hi: buffer(points, 0.0)?,
            tables: Tables::default(),
        })
    }

    /// Computes the unnormalised values of the block `region` into `out` (its rows, from
    /// `first_row`), bucket by bucket; returns their maximum.
    fn block(&mut self, region: Region, out: &mut [f32], first_row: usize) -> Result<f32, Oom> {
        let e = self.buckets.extent;
        let first: [u32; 3] = core::array::from_fn(|k| region.lo[k] / e[k]);
        let last: [u32; 3] = core::array::from_fn(|k| (region.hi[k] - 1) / e[k]);
        let mut m = 0.0f32;
        for bz in first[2]..=last[2] {
            for by in first[1]..=last[1] {
                for bx in first[0]..=last[0] {
                    let b = [bx, by, bz];
                    let t = self.buckets.region(b).intersect(&region);
                    self.start(b, &t)?;
                    m = max(m, self.descend(1, t, out, first_row)?);
                }
            }
        }
        Ok(m)
    }

    /// Fills level 1 with the candidates of `t`, a part of bucket `b`: gathers the buckets within
    /// a growing window around `b` until no point outside it can be among the k nearest of `t`.
    fn start(&mut self, b: [u32; 3], t: &Region) -> Result<(), Oom> {
        let (gathered, kept) = self.levels.split_at_mut(1);
        let (gathered, kept) = (&mut gathered[0], &mut kept[0]);
        let bk = self.buckets;
        let separated = |r: u32, bound: f32| match bk.separation(b, r) {
            Some(s) => (s as f32) * (s as f32) * (1.0 - 2.0 * MARGIN_REL) > bound,
            None => true,
        };
        // The 3×3 window gives a first bound (if it holds k points), from which the window that
        // surely holds every candidate follows; that window's bound is then only smaller.
        let mut r = 1;
        let bound = loop {
            bk.gather(b, r, gathered)?;
            let bound = bounds(self.grid, gathered, t, &mut self.lo, &mut self.hi);
            if separated(r, bound) {
                break bound;
            }
            r += 1;
            if bound < f32::INFINITY {
                while !separated(r, bound) {
                    r += 1;
                }
            }
        };
        select(gathered, &self.lo, bound, kept)
    }

    /// Computes the unnormalised values of `r`, whose candidates are in `level`, into `out`;
    /// returns their maximum.
    fn descend(
        &mut self,
        level: usize,
        r: Region,
        out: &mut [f32],
        first_row: usize,
    ) -> Result<f32, Oom> {
        let leaf = self.grid.leaf;
        let mut parts = [[(0u32, 0u32); 2]; 3];
        let mut count = [1usize; 3];
        for k in 0..3 {
            let (lo, hi) = (r.lo[k], r.hi[k]);
            let extent = hi - lo;
            if extent > leaf[k] {
                let left = extent.div_ceil(leaf[k]).div_ceil(2) * leaf[k];
                parts[k] = [(lo, lo + left), (lo + left, hi)];
                count[k] = 2;
            } else {
                parts[k][0] = (lo, hi);
            }
        }
        if count == [1, 1, 1] {
            let c = &self.levels[level];
            self.tables.reserve(c.len())?;
            return Ok(leaf::evaluate(
                self.grid,
                c,
                &mut self.tables,
                r,
                out,
                first_row,
            ));
        }
        if self.levels.len() <= level + 1 {
            self.levels.try_reserve_exact(1).map_err(|_| Oom)?;
            self.levels.push(Cands::default());
        }
        let mut m = 0.0f32;
        for iz in 0..count[2] {
            for iy in 0..count[1] {
                for ix in 0..count[0] {
                    let child = Region {
                        lo: [parts[0][ix].0, parts[1][iy].0, parts[2][iz].0],
                        hi: [parts[0][ix].1, parts[1][iy].1, parts[2][iz].1],
                    };
                    let (head, tail) = self.levels.split_at_mut(level + 1);
                    let bound = bounds(self.grid, &head[level], &child, &mut self.lo, &mut self.hi);
                    select(&head[level], &self.lo, bound, &mut tail[0])?;
                    m = max(m, self.descend(level + 1, child, out, first_row)?);
                }
            }
        }
        Ok(m)
    }
}

/// The smallest and largest toroidal distance along one axis from `p` to the samples `a ..= b`.
#[inline(always)]
fn axis_bounds(a: f32, b: f32, p: f32, n: f32, half: f32) -> (f32, f32) {
    let ta = axis_distance(a, p, n);
    let tb = axis_distance(b, p, n);
    let near = if (a <= p) & (p <= b) {
        0.0
    } else {
        min(ta, tb)
    };
    let q = p + half;
    let q = if q >= n { q - n } else { q };
    let far = if (a <= q) & (q <= b) {
        half
    } else {
        max(ta, tb)
    };
    (near, far)
}

/// Computes into `lo` and `hi` the smallest and largest squared distance from each point of
/// `src` to the box `r`, and returns the pruning bound: the k-th smallest `hi`, widened (infinite
/// with fewer than k points).
fn bounds(g: &Grid, src: &Cands, r: &Region, lo: &mut [f32], hi: &mut [f32]) -> f32 {
    match g.dims {
        1 => bounds_in::<1>(g, src, r, lo, hi),
        2 => bounds_in::<2>(g, src, r, lo, hi),
        _ => bounds_in::<3>(g, src, r, lo, hi),
    }
}

/// [`bounds`] for `D` used axes (the others contribute 0).
#[inline(always)]
fn bounds_in<const D: usize>(
    g: &Grid,
    src: &Cands,
    r: &Region,
    lo: &mut [f32],
    hi: &mut [f32],
) -> f32 {
    let n = src.len();
    let (xs, ys, zs) = (src.xs(), src.ys(), src.zs());
    let (lo, hi) = (&mut lo[..n], &mut hi[..n]);
    let a = r.lo.map(|v| v as f32);
    let b = r.hi.map(|v| (v - 1) as f32);
    for i in 0..n {
        let (nx, fx) = axis_bounds(a[0], b[0], xs[i], g.n[0], g.half[0]);
        let (mut l, mut h) = (nx * nx, fx * fx);
        if D >= 2 {
            let (ny, fy) = axis_bounds(a[1], b[1], ys[i], g.n[1], g.half[1]);
            (l, h) = (l + ny * ny, h + fy * fy);
        }
        if D >= 3 {
            let (nz, fz) = axis_bounds(a[2], b[2], zs[i], g.n[2], g.half[2]);
            (l, h) = (l + nz * nz, h + fz * fz);
        }
        lo[i] = l;
        hi[i] = h;
    }
    let mut best = (f32::INFINITY, f32::INFINITY);
    for &h in hi.iter() {
        best = insert(best, h);
    }
    let u = if g.k == 1 { best.0 } else { best.1 };
    u * (1.0 + MARGIN_REL) + 2.0 * g.margin
}

/// Keeps in `dst` the points of `src` whose smallest squared distance `lo` (from [`bounds`]) may
/// be within `bound`.
fn select(src: &Cands, lo: &[f32], bound: f32, dst: &mut Cands) -> Result<(), Oom> {
    let n = src.len();
    dst.reset(n)?;
    let (xs, ys, zs) = (src.xs(), src.ys(), src.zs());
    let (dx, dy, dz) = (&mut dst.x[..n], &mut dst.y[..n], &mut dst.z[..n]);
    // Branch-free compaction: every point is written, and the next one overwrites it unless
    // it is kept.
    let mut kept = 0;
    for i in 0..n {
        dx[kept] = xs[i];
        dy[kept] = ys[i];
        dz[kept] = zs[i];
        kept += usize::from(lo[i] * (1.0 - MARGIN_REL) <= bound);
    }
    dst.len = kept;
    Ok(())
}

/// The normalised field (see [`super::voronoi_field`]); points must be valid and not empty.
pub(super) fn field(
    shape: Shape,
    points: &[[f32; 3]],
    mode: VoronoiMode,
    par: Par<'_>,
) -> Result<Field, ExecError> {
    let grid = Grid::new(shape, mode);
    let buckets = Buckets::new(shape, grid.leaf, points).map_err(|_| oom())?;
    let failed = AtomicBool::new(false);
    let max_bits = AtomicU32::new(0);
    let w = shape.width() as usize;
    let mut field = new_field(&par, shape, block_rows(shape), |first_row, out| {
        let region = grid.block_region(first_row, out.len() / w);
        let result = Search::new(&grid, &buckets, points.len())
            .and_then(|mut s| s.block(region, out, first_row));
        match result {
            // Values are ≥ +0, whose bit patterns order like the numbers.
            Ok(m) => {
                max_bits.fetch_max(max(m, 0.0).to_bits(), Ordering::Relaxed);
            }
            Err(Oom) => failed.store(true, Ordering::Relaxed),
        }
    })?;
    if failed.load(Ordering::Relaxed) {
        return Err(oom());
    }
    let max_value = f32::from_bits(max_bits.load(Ordering::Relaxed));
    rows(&par, field.data_mut(), w, |_, row| {
        for v in row {
            *v = normalise(*v, max_value);
        }
    })?;
    Ok(field)
}
