//! R3 — tileable midpoint-displacement noise in 1, 2 and 3 dimensions (thesis §3.2, figs 3.1–3.2).
//!
//! # The per-axis tree
//!
//! Along an axis of `n` samples, index 0 is the root (depth 0) and the interval `[0, n]` — index `n`
//! is index 0 again, which makes the noise tile — is split recursively: an interval `[a, b]` with
//! `b − a > 1` gets its midpoint at `m = a + ⌊(b − a)/2⌋`, one level deeper than the interval,
//! with the distance weights `w_a = (b − m)/(b − a)` and `w_b = (m − a)/(b − a)`. For power-of-two
//! sizes this is the thesis's exact halving.
//!
//! The thesis splits at `a` + the largest power of two below `b − a` instead; that rule was tried
//! and rejected for other sizes: it leaves short tails whose samples are close to coarse ones. For
//! `n = 33` sample 32 is split off at depth 1, a single sample from the root, so rows 32 and 0 of a
//! 2D field are refined along x independently from depth 2 on and differ as much as distant rows:
//! a visible seam. Measured with the tiling test's statistic (mean |seam step| over mean |inner
//! step|), that rule gives about 4 at 100×60, 15 along the 33-sample axis of 40×33×17 and 6 in 1D
//! at 300 samples; balanced halving stays near 1 (at most 1.1 in those cases). It keeps every
//! interval of a depth within one sample of `n/2^L`, so the axes of a field refine in step and the
//! seam is like any other column, for every size. (Rounding the midpoint down puts the shorter half
//! of an odd interval first; rounding up would put it last in every interval ending at `n`, so the
//! seam pair would always be a short one: 1.5 at 100×60.)
//!
//! # Levels in d dimensions
//!
//! A sample's level `L` is the largest depth of its coordinates. Its value is the multilinear
//! weighted average of its `2^k` parents — along the `k` axes at depth `L` the ends `a`, `b` of the
//! interval it splits, along the others its own coordinate — plus a random offset in `⟨−d_L, d_L)`,
//! `d_L = d_0 / m^L` (`m` the smoothing factor, `d_0 = 1`, divided level by level in `f32`); the root
//! is the offset alone. So the midpoint of an edge averages 2 corners, of a face 4, of a cube 8, as
//! the thesis describes. The samples below level `L` form a tensor grid, every parent lies in it,
//! so the field is computed level by level. The average is nested with x innermost:
//! `w_za·(w_ya·(w_xa·f(a,a,a) + w_xb·f(b,a,a)) + …)`, an axis not at depth `L` contributing one term.
//!
//! The offset is `(2·unit_f32(hash3(s_L, X, Y, Z)) − 1)·d_L`, `s_L = seed ^ mix32(0x4D494450 ^ L)`,
//! with `X = ⌊x·2^24 / n_x⌋` the position in the tile (likewise `Y`, `Z`): a sample of a 256² field
//! sits at the same level, position and parents as its counterpart in the 1024² field, so for
//! power-of-two sizes the raw values ([`midpoint_raw`]) agree exactly wherever the grids meet.
//! [`midpoint_field`] then normalises: min–max to `t ∈ [0, 1]`, and `0.5 + (t − 0.5)·range`.
//!
//! A level's samples depend only on samples of lower levels, so (with `fast`) each level is
//! computed in parallel over rows (about one `mix32` and a few multiply-adds per sample): first the rows whose
//! y or z is at the level, into a scratch buffer (they read other rows), then the new samples of
//! the older rows in place (they read only their own row), then the scratch rows are copied in.
//! Every sample is the same expression of the same parents whichever thread computes it, so the
//! field does not depend on the thread count. The normalisation runs over rows in parallel too. Also rejected: the classic diamond–square
//! algorithm (its diamond step reads samples of the same level, so it cannot be stated per axis
//! for arbitrary sizes and 3D, and the thesis asks for the square/cube averages).

use alloc::vec::Vec;

use crate::exec::ExecError;
use crate::field::{Field, Shape};
use crate::par::Par;
use crate::rng::{hash3, mix32, unit_f32};

use super::def::{oom, rows};

/// The midpoint tree of one axis: each sample's depth, its interval ends (`lo`, `hi`, with `n`
/// wrapped to 0) and their weights, and its position in the tile in `2^-24` units.
#[derive(Debug)]
struct Tree {
    depth: Vec<u8>,
    lo: Vec<u32>,
    hi: Vec<u32>,
    w_lo: Vec<f32>,
    w_hi: Vec<f32>,
    pos: Vec<u32>,
    max_depth: u8,
}

fn filled<T: Clone>(len: usize, value: T) -> Option<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(len).ok()?;
    v.resize(len, value);
    Some(v)
}

impl Tree {
    fn new(n: u32) -> Option<Tree> {
        let n = n.max(1);
        let len = n as usize;
        let mut pos = filled(len, 0)?;
        for (x, p) in pos.iter_mut().enumerate() {
            *p = (((x as u64) << 24) / u64::from(n)) as u32;
        }
        let mut t = Tree {
            depth: filled(len, 0)?,
            lo: filled(len, 0)?,
            hi: filled(len, 0)?,
            w_lo: filled(len, 0.0)?,
            w_hi: filled(len, 0.0)?,
            pos,
            max_depth: 0,
        };
        t.split(0, n, 0, n);
        Some(t)
    }

    /// Splits `[a, b]`, an interval at depth `depth`, and its halves (recursion depth ≤ 15).
    fn split(&mut self, a: u32, b: u32, depth: u8, n: u32) {
        if b - a < 2 {
            return;
        }
        let m = a + (b - a) / 2;
        let (i, depth) = (m as usize, depth + 1);
        let len = (b - a) as f32;
        self.depth[i] = depth;
        self.lo[i] = a;
        self.hi[i] = if b == n { 0 } else { b };
        self.w_lo[i] = (b - m) as f32 / len;
        self.w_hi[i] = (m - a) as f32 / len;
        self.max_depth = self.max_depth.max(depth);
        self.split(a, m, depth, n);
        self.split(m, b, depth, n);
    }

    /// The indices at depth `≤ level`, ascending.
    fn up_to(&self, level: u8, out: &mut Vec<u32>) {
        out.clear();
        out.extend((0..self.depth.len() as u32).filter(|&x| self.depth[x as usize] <= level));
    }
}

/// The seed of level `level`'s offsets.
#[inline]
fn level_seed(seed: u32, level: u8) -> u32 {
    seed ^ mix32(0x4D49_4450 ^ u32::from(level))
}

/// The multilinear average of the parents of sample `(x, y, z)`; `new[a]` says whether axis `a`
/// is at the sample's level. Nested with x innermost (see the module docs).
#[inline(always)]
fn parents_average(
    v: &[f32],
    t: &[Tree; 3],
    [nx, ny]: [usize; 2],
    [x, y, z]: [usize; 3],
    new: [bool; 3],
) -> f32 {
    let (tx, ty, tz) = (&t[0], &t[1], &t[2]);
    let along_x = |yy: usize, zz: usize| -> f32 {
        let row = (zz * ny + yy) * nx;
        if new[0] {
            tx.w_lo[x] * v[row + tx.lo[x] as usize] + tx.w_hi[x] * v[row + tx.hi[x] as usize]
        } else {
            v[row + x]
        }
    };
    let along_y = |zz: usize| -> f32 {
        if new[1] {
            ty.w_lo[y] * along_x(ty.lo[y] as usize, zz)
                + ty.w_hi[y] * along_x(ty.hi[y] as usize, zz)
        } else {
            along_x(y, zz)
        }
    };
    if new[2] {
        tz.w_lo[z] * along_y(tz.lo[z] as usize) + tz.w_hi[z] * along_y(tz.hi[z] as usize)
    } else {
        along_y(z)
    }
}

/// Bound on the new rows of one level (rows whose y or z is at that level), over all levels: in
/// 2D the samples of a depth are midpoints of disjoint intervals of at least 2, so at most
/// `⌈h/2⌉` rows; in 3D every row is bounded by all of them.
fn fresh_rows(shape: Shape) -> usize {
    let (h, d) = (shape.height() as usize, shape.depth() as usize);
    if d <= 1 { h.div_ceil(2) } else { h * d }
}

/// Scratch bytes of a midpoint field of `shape`'s grid beyond the trees and index lists: one
/// level's new rows and their list (validation accounts for them).
pub fn fresh_bytes(shape: Shape) -> u64 {
    if cfg!(feature = "fast") {
        fresh_rows(shape) as u64 * (u64::from(shape.width()) * 4 + 8)
    } else {
        0
    }
}

/// What computing one level's samples needs.
#[cfg(feature = "fast")]
struct Level<'a> {
    trees: &'a [Tree; 3],
    dims: [usize; 2],
    level: u8,
    amp: f32,
    /// `mix32` of the level's seed.
    ms: u32,
    /// The x indices at depth ≤ the level, and those at the level.
    xs: &'a [u32],
    xs_new: &'a [u32],
}

#[cfg(feature = "fast")]
impl Level<'_> {
    fn is_new(&self, axis: usize, i: u32) -> bool {
        self.trees[axis].depth[i as usize] == self.level
    }

    /// The hash of row `(y, z)` that each sample's offset continues.
    fn row_hash(&self, y: u32, z: u32) -> u32 {
        let hz = mix32(self.trees[2].pos[z as usize].wrapping_add(self.ms));
        mix32(self.trees[1].pos[y as usize].wrapping_add(hz))
    }

    /// The sample at `x` of row `(y, z)`: its parents' average `avg` plus its offset.
    fn value(&self, avg: f32, x: usize, hyz: u32) -> f32 {
        let r = unit_f32(mix32(self.trees[0].pos[x].wrapping_add(hyz))) * 2.0 - 1.0;
        avg + r * self.amp
    }

    /// A new row `(y, z)` (y or z at the level) into `out`: every sample at `xs`, reading the
    /// field `read` (samples of lower levels only), and 0 for the samples of deeper levels.
    fn row(&self, read: &[f32], out: &mut [f32], y: u32, z: u32) {
        let (y_new, z_new) = (self.is_new(1, y), self.is_new(2, z));
        let hyz = self.row_hash(y, z);
        out.fill(0.0);
        for &x in self.xs {
            let x = x as usize;
            let new = [self.trees[0].depth[x] == self.level, y_new, z_new];
            let at = [x, y as usize, z as usize];
            let avg = parents_average(read, self.trees, self.dims, at, new);
            out[x] = self.value(avg, x, hyz);
        }
    }

    /// An older row `(y, z)`: its samples whose x is at the level, from its own samples.
    fn row_in_place(&self, row: &mut [f32], y: u32, z: u32) {
        let hyz = self.row_hash(y, z);
        for &x in self.xs_new {
            let x = x as usize;
            // The average along x alone (the row is the whole field as `parents_average` sees
            // it: row 0 of slice 0), the same terms as in the field.
            let avg = parents_average(row, self.trees, self.dims, [x, 0, 0], [true, false, false]);
            row[x] = self.value(avg, x, hyz);
        }
    }
}

/// The displaced values before normalisation (one channel). `smoothing` below 1 (or NaN) is
/// taken as 1. With `fast`, each level in parallel; without it, on one thread in place (the
/// same values: a test compares them).
pub fn midpoint_raw(
    shape: Shape,
    seed: u32,
    smoothing: f32,
    par: Par<'_>,
) -> Result<Field, ExecError> {
    #[cfg(feature = "fast")]
    return midpoint_raw_parallel(shape, seed, smoothing, par);
    #[cfg(not(feature = "fast"))]
    midpoint_raw_serial(shape, seed, smoothing, par)
}

/// What both level loops start from.
struct Start {
    /// One channel of the field's grid: zeros but for sample 0, the root: its offset alone.
    field: Field,
    trees: [Tree; 3],
    /// Width and height.
    dims: [usize; 2],
    /// The deepest level of any axis.
    max_level: u8,
    /// The index lists of a level (see [`level_lists`]), reserved.
    lists: [Vec<u32>; 4],
    /// The smoothing factor, at least 1.
    smoothing: f32,
}

fn start(shape: Shape, seed: u32, smoothing: f32) -> Result<Start, ExecError> {
    let shape = Shape::new(shape.dims.clamp(1, 3), shape.size, 1);
    let mut field = Field::try_new(shape).map_err(|_| oom())?;
    let [w, h, d] = shape.size;
    let smoothing = if smoothing >= 1.0 { smoothing } else { 1.0 };
    let trees = [
        Tree::new(w).ok_or_else(oom)?,
        Tree::new(h).ok_or_else(oom)?,
        Tree::new(d).ok_or_else(oom)?,
    ];
    let dims = [w as usize, h as usize];
    let max_level = trees.iter().map(|t| t.max_depth).max().unwrap_or(0);
    let mut lists: [Vec<u32>; 4] = Default::default();
    for (l, t) in lists.iter_mut().zip([w, h, d, w]) {
        l.try_reserve_exact(t as usize).map_err(|_| oom())?;
    }
    let root_hash = hash3(level_seed(seed, 0), 0, 0, 0);
    field.data_mut()[0] = (unit_f32(root_hash) * 2.0 - 1.0) * 1.0;
    Ok(Start {
        field,
        trees,
        dims,
        max_level,
        lists,
        smoothing,
    })
}

/// `lists` = the x, y and z indices at depth ≤ `level`, and the x indices at `level`.
fn level_lists(trees: &[Tree; 3], level: u8, lists: &mut [Vec<u32>; 4]) {
    let [xs, ys, zs, xs_new] = lists;
    trees[0].up_to(level, xs);
    trees[1].up_to(level, ys);
    trees[2].up_to(level, zs);
    xs_new.clear();
    xs_new.extend(xs.iter().filter(|&&x| trees[0].depth[x as usize] == level));
}

/// [`midpoint_raw`] level by level on one thread, in place, in row order.
#[cfg(any(test, not(feature = "fast")))]
fn midpoint_raw_serial(
    shape: Shape,
    seed: u32,
    smoothing: f32,
    par: Par<'_>,
) -> Result<Field, ExecError> {
    let Start {
        mut field,
        trees,
        dims,
        max_level,
        mut lists,
        smoothing,
    } = start(shape, seed, smoothing)?;
    let data = field.data_mut();
    let mut amp = 1.0f32;
    for level in 1..=max_level {
        amp /= smoothing;
        level_lists(&trees, level, &mut lists);
        let [xs, ys, zs, xs_new] = &mut lists;
        let ms = mix32(level_seed(seed, level));
        for &z in zs.iter() {
            if par.is_cancelled() {
                return Err(crate::par::Cancelled.into());
            }
            let z_new = trees[2].depth[z as usize] == level;
            let hz = mix32(trees[2].pos[z as usize].wrapping_add(ms));
            for &y in ys.iter() {
                let y_new = trees[1].depth[y as usize] == level;
                let hyz = mix32(trees[1].pos[y as usize].wrapping_add(hz));
                let row = (z as usize * dims[1] + y as usize) * dims[0];
                let xs_here = if y_new || z_new { &*xs } else { &*xs_new };
                for &x in xs_here {
                    let x = x as usize;
                    let new = [trees[0].depth[x] == level, y_new, z_new];
                    let avg = parents_average(data, &trees, dims, [x, y as usize, z as usize], new);
                    let r = unit_f32(mix32(trees[0].pos[x].wrapping_add(hyz))) * 2.0 - 1.0;
                    data[row + x] = avg + r * amp;
                }
            }
        }
    }
    Ok(field)
}

/// [`midpoint_raw`] with each level computed over rows on `par`'s threads.
#[cfg(feature = "fast")]
fn midpoint_raw_parallel(
    shape: Shape,
    seed: u32,
    smoothing: f32,
    par: Par<'_>,
) -> Result<Field, ExecError> {
    let Start {
        mut field,
        trees,
        dims,
        max_level,
        mut lists,
        smoothing,
    } = start(shape, seed, smoothing)?;
    let shape = field.shape();
    // A level's new rows (those whose y or z is at the level) are computed into `fresh`, then
    // copied into place.
    let mut fresh: Vec<f32> = Vec::new();
    fresh
        .try_reserve_exact(fresh_rows(shape) * dims[0])
        .map_err(|_| oom())?;
    let mut new_rows: Vec<usize> = Vec::new();
    new_rows
        .try_reserve_exact(fresh_rows(shape))
        .map_err(|_| oom())?;
    let data = field.data_mut();
    let mut amp = 1.0f32;
    for level in 1..=max_level {
        amp /= smoothing;
        level_lists(&trees, level, &mut lists);
        let [xs, ys, zs, xs_new] = &mut lists;
        let lv = Level {
            trees: &trees,
            dims,
            level,
            amp,
            ms: mix32(level_seed(seed, level)),
            xs,
            xs_new,
        };
        // A small level is not worth waking the other threads for (the values are the same).
        let work = xs.len() * ys.len() * zs.len();
        let par = if work < 1 << 15 {
            Par { threads: 1, ..par }
        } else {
            par
        };
        // Which rows this level touches: `Some(true)` for a new row (y or z at the level),
        // `Some(false)` for an older row (both below it), `None` for rows of deeper levels.
        let h = dims[1];
        let kind = |r: usize| {
            let (dy, dz) = (trees[1].depth[r % h], trees[2].depth[r / h]);
            (dy <= level && dz <= level).then_some(dy == level || dz == level)
        };
        new_rows.clear();
        new_rows.extend((0..data.len() / dims[0]).filter(|&r| kind(r) == Some(true)));
        // 1. The new rows, into `fresh` (each row clears its own): they read only samples of
        // lower levels. `resize` writes only where `fresh` grows.
        fresh.resize(new_rows.len() * dims[0], 0.0);
        let read: &[f32] = data;
        par.each(
            fresh.chunks_mut(dims[0]).zip(new_rows.iter()),
            new_rows.len(),
            || Ok(()),
            |_, (out, &r)| {
                lv.row(read, out, (r % h) as u32, (r / h) as u32);
                Ok::<(), ExecError>(())
            },
        )?;
        // 2. The new samples of the older rows, in place: they read only their own row's
        // samples of lower levels.
        let old = data
            .chunks_mut(dims[0])
            .enumerate()
            .filter(|&(r, _)| kind(r) == Some(false));
        let old_count = ys.len() * zs.len() - new_rows.len();
        par.each(
            old,
            old_count,
            || Ok(()),
            |_, (r, row)| {
                lv.row_in_place(row, (r % h) as u32, (r / h) as u32);
                Ok::<(), ExecError>(())
            },
        )?;
        // 3. The new rows into place (`new_rows` is in row order, like the rows of `data`).
        let targets = data
            .chunks_mut(dims[0])
            .enumerate()
            .filter(|&(r, _)| kind(r) == Some(true))
            .map(|(_, row)| row);
        par.each(
            targets.zip(fresh.chunks(dims[0])),
            new_rows.len(),
            || Ok(()),
            |_, (row, src)| {
                row.copy_from_slice(src);
                Ok::<(), ExecError>(())
            },
        )?;
    }
    Ok(field)
}

/// Midpoint noise normalised: `t = (v − min)/(max − min)` (0.5 for a constant field), then
/// `0.5 + (t − 0.5)·range`. The fast path of the `midpoint` operator.
pub fn midpoint_field(
    shape: Shape,
    seed: u32,
    smoothing: f32,
    range: f32,
    par: Par<'_>,
) -> Result<Field, ExecError> {
    let mut field = midpoint_raw(shape, seed, smoothing, par)?;
    let (lo, hi) = min_max(field.data(), &par)?;
    let span = hi - lo;
    let row_len = field.shape().row_len();
    rows(&par, field.data_mut(), row_len, |_, row| {
        for v in row.iter_mut() {
            let t = if span > 0.0 { (*v - lo) / span } else { 0.5 };
            *v = 0.5 + (t - 0.5) * range;
        }
    })?;
    Ok(field)
}

/// The smallest and largest value of `data` (finite, as the raw values are): with `fast`, per
/// block on `par`'s threads and then combined (min and max do not depend on the order).
fn min_max(data: &[f32], par: &Par<'_>) -> Result<(f32, f32), ExecError> {
    let fold = |d: &[f32]| {
        d.iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            })
    };
    #[cfg(feature = "fast")]
    {
        use core::sync::atomic::{AtomicU32, Ordering};
        // Float bits mapped to integers of the same order (negative values reversed).
        let key = |v: f32| {
            let b = v.to_bits();
            if b >> 31 == 1 { !b } else { b | 1 << 31 }
        };
        let unkey = |k: u32| f32::from_bits(if k >> 31 == 1 { k & !(1 << 31) } else { !k });
        let (lo, hi) = (
            AtomicU32::new(key(f32::INFINITY)),
            AtomicU32::new(key(f32::NEG_INFINITY)),
        );
        par.each(
            data.chunks(1 << 16),
            data.len().div_ceil(1 << 16),
            || Ok(()),
            |_, d| {
                let (l, h) = fold(d);
                lo.fetch_min(key(l), Ordering::Relaxed);
                hi.fetch_max(key(h), Ordering::Relaxed);
                Ok::<(), ExecError>(())
            },
        )?;
        Ok((unkey(lo.into_inner()), unkey(hi.into_inner())))
    }
    #[cfg(not(feature = "fast"))]
    {
        let _ = par;
        Ok(fold(data))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec;

    fn raw(dims: u8, size: [u32; 3], seed: u32, smoothing: f32) -> Field {
        midpoint_raw(Shape::new(dims, size, 1), seed, smoothing, Par::SERIAL).unwrap()
    }

    /// The offset of a sample as the module docs define it, from `hash3` directly.
    fn offset(seed: u32, level: u8, pos: [u32; 3], n: [u32; 3]) -> f32 {
        let p = [0, 1, 2].map(|a| ((u64::from(pos[a]) << 24) / u64::from(n[a])) as u32);
        unit_f32(hash3(level_seed(seed, level), p[0], p[1], p[2])) * 2.0 - 1.0
    }

    #[test]
    fn the_tree_halves_every_interval() {
        let t = Tree::new(8).unwrap();
        assert_eq!(t.depth, [0, 3, 2, 3, 1, 3, 2, 3]);
        assert_eq!((t.lo[4], t.hi[4], t.w_lo[4], t.w_hi[4]), (0, 0, 0.5, 0.5));
        assert_eq!((t.lo[6], t.hi[6]), (4, 0));
        // 100: [0, 100] splits at 50, [0, 50] at 25, [0, 25] at 12 (the shorter half first).
        let t = Tree::new(100).unwrap();
        assert_eq!((t.depth[50], t.lo[50], t.hi[50]), (1, 0, 0));
        assert_eq!((t.depth[25], t.lo[25], t.hi[25]), (2, 0, 50));
        assert_eq!((t.depth[75], t.lo[75], t.hi[75]), (2, 50, 0));
        assert_eq!((t.depth[12], t.lo[12], t.hi[12]), (3, 0, 25));
        assert_eq!((t.w_lo[12], t.w_hi[12]), (13.0 / 25.0, 12.0 / 25.0));
        assert_eq!((t.depth[99], t.lo[99], t.hi[99]), (7, 98, 0));
        for n in [1u32, 2, 3, 5, 17, 33, 60, 100, 129, 1000] {
            let t = Tree::new(n).unwrap();
            let mut gaps = [(u32::MAX, 0u32); 16];
            for x in 1..n as usize {
                // Every sample but the root has a depth, and its parents are shallower.
                let (d, lo, hi) = (t.depth[x], t.lo[x] as usize, t.hi[x] as usize);
                assert!(d > 0, "n {n} x {x}");
                assert!(t.depth[lo] < d && t.depth[hi] < d, "n {n} x {x}");
                assert_eq!(t.w_lo[x] + t.w_hi[x], 1.0);
                let hi = if hi == 0 { n } else { hi as u32 };
                let g = &mut gaps[usize::from(d)];
                *g = (g.0.min(hi - lo as u32), g.1.max(hi - lo as u32));
            }
            // The intervals split at one depth are within one sample of each other's length.
            for (d, &(lo, hi)) in gaps.iter().enumerate() {
                assert!(
                    lo == u32::MAX || hi - lo <= 1,
                    "n {n} depth {d}: {lo}..{hi}"
                );
            }
        }
    }

    /// The 1D field is the thesis's recursion (§3.2, steps 1–4), written independently.
    #[test]
    fn one_dimension_is_the_thesis_recursion() {
        fn recurse(v: &mut [f32], a: usize, b: usize, depth: u8, d: f32, m: f32, seed: u32) {
            let n = v.len();
            if b - a < 2 {
                return;
            }
            let mid = (a + b) / 2;
            let d = d / m;
            let right = v[b % n];
            let (wa, wb) = (
                (b - mid) as f32 / (b - a) as f32,
                (mid - a) as f32 / (b - a) as f32,
            );
            let off = offset(seed, depth + 1, [mid as u32, 0, 0], [n as u32, 1, 1]);
            v[mid] = wa * v[a] + wb * right + off * d;
            recurse(v, a, mid, depth + 1, d, m, seed);
            recurse(v, mid, b, depth + 1, d, m, seed);
        }
        for n in [1usize, 2, 3, 7, 64, 100, 333] {
            for (seed, m) in [(0, 2.0), (9, 1.5), (200, 3.0)] {
                let mut want = vec![0.0f32; n];
                want[0] = offset(seed, 0, [0; 3], [n as u32, 1, 1]);
                recurse(&mut want, 0, n, 0, 1.0, m, seed);
                let got = raw(1, [n as u32, 1, 1], seed, m);
                assert_eq!(got.data(), &want[..], "n {n} seed {seed} m {m}");
            }
        }
    }

    /// In 2D and 3D, edge midpoints average 2 corners, face centres 4 and cube centres 8.
    #[test]
    fn centres_average_their_corners() {
        let f = raw(3, [8, 8, 8], 4, 2.0);
        let v = |x: usize, y: usize, z: usize| f.data()[(z * 8 + y) * 8 + x];
        let d1 = 0.5f32;
        let off = |p: [u32; 3]| offset(4, 1, p, [8; 3]) * d1;
        // Level 1: the corners of the first cell are all the root (index 8 wraps to 0).
        let root = v(0, 0, 0);
        assert_eq!(v(4, 0, 0), 0.5 * root + 0.5 * root + off([4, 0, 0]));
        let edge = 0.5 * root + 0.5 * root;
        assert_eq!(v(4, 4, 0), 0.5 * edge + 0.5 * edge + off([4, 4, 0]));
        let face = 0.5 * edge + 0.5 * edge;
        assert_eq!(v(4, 4, 4), 0.5 * face + 0.5 * face + off([4, 4, 4]));
        // Level 2, the face centre (2, 2, 4) of cell [0,4]²×{4}: four level-1 corners.
        let d2 = 0.25f32;
        let along_x = |y, z| 0.5 * v(0, y, z) + 0.5 * v(4, y, z);
        let want = 0.5 * along_x(0, 4) + 0.5 * along_x(4, 4) + offset(4, 2, [2, 2, 4], [8; 3]) * d2;
        assert_eq!(v(2, 2, 4), want);
        // Level 2 cube centre (2, 6, 2): 8 corners.
        let along_x = |y: usize, z: usize| 0.5 * v(0, y, z) + 0.5 * v(4, y, z);
        let along_y = |z: usize| 0.5 * along_x(4, z) + 0.5 * along_x(0, z);
        let want = 0.5 * along_y(0) + 0.5 * along_y(4) + offset(4, 2, [2, 6, 2], [8; 3]) * d2;
        assert_eq!(v(2, 6, 2), want);
    }

    /// Power-of-two sizes agree exactly before normalisation, wherever the grids meet.
    #[test]
    fn raw_values_do_not_depend_on_resolution() {
        let (small, big) = (
            raw(2, [256, 256, 1], 3, 2.0),
            raw(2, [1024, 1024, 1], 3, 2.0),
        );
        for y in 0..256 {
            for x in 0..256 {
                let (a, b) = (small.data()[y * 256 + x], big.data()[y * 4 * 1024 + x * 4]);
                assert_eq!(a.to_bits(), b.to_bits(), "({x}, {y})");
            }
        }
        let (small, big) = (raw(2, [128, 32, 1], 8, 1.7), raw(2, [256, 64, 1], 8, 1.7));
        for y in 0..32 {
            for x in 0..128 {
                assert_eq!(small.data()[y * 128 + x], big.data()[y * 2 * 256 + x * 2]);
            }
        }
        let (small, big) = (raw(1, [64, 1, 1], 1, 2.0), raw(1, [512, 1, 1], 1, 2.0));
        for x in 0..64 {
            assert_eq!(small.data()[x], big.data()[x * 8]);
        }
        let (small, big) = (raw(3, [8, 16, 4], 2, 2.5), raw(3, [32, 64, 16], 2, 2.5));
        for (i, &a) in small.data().iter().enumerate() {
            let (x, y, z) = (i % 8, i / 8 % 16, i / 128);
            assert_eq!(
                a,
                big.data()[(z * 4 * 64 + y * 4) * 32 + x * 4],
                "({x}, {y}, {z})"
            );
        }
    }

    #[test]
    fn normalisation_spans_the_range_around_one_half() {
        for range in [1.0f32, 0.5, 0.0] {
            let f = midpoint_field(Shape::d2(64, 48, 1), 1, 2.0, range, Par::SERIAL).unwrap();
            let lo = f.data().iter().copied().fold(f32::INFINITY, f32::min);
            let hi = f.data().iter().copied().fold(f32::NEG_INFINITY, f32::max);
            assert_eq!((lo, hi), (0.5 - range / 2.0, 0.5 + range / 2.0));
        }
        let one = midpoint_field(Shape::d2(1, 1, 1), 1, 2.0, 1.0, Par::SERIAL).unwrap();
        assert_eq!(one.data(), &[0.5]);
    }

    /// Single-thread speed: `cargo test --release -p grotto-runtime midpoint_speed -- --ignored
    /// --nocapture`.
    #[test]
    #[ignore]
    fn midpoint_speed() {
        extern crate std;
        for (dims, size) in [(2u8, [1024u32, 1024, 1]), (3, [128, 128, 128])] {
            let shape = Shape::new(dims, size, 1);
            let mut best = f64::MAX;
            for _ in 0..5 {
                let t = std::time::Instant::now();
                let f = midpoint_field(shape, 0, 2.0, 1.0, Par::SERIAL).unwrap();
                best = best.min(t.elapsed().as_secs_f64());
                assert!(f.data()[1] >= 0.0);
            }
            let mpx = shape.samples().unwrap() as f64 / best / 1e6;
            std::println!(
                "midpoint {size:?}, 1 thread: {mpx:.1} Msamples/s ({:.1} ms)",
                best * 1e3
            );
        }
    }

    #[cfg(feature = "fast")]
    #[test]
    fn parallel_levels_give_the_serial_bits_at_any_thread_count() {
        let workers = crate::par::Workers::new(3);
        for (dims, size) in [
            (2u8, [256u32, 256, 1]),
            (2, [300, 77, 1]),
            (3, [48, 40, 33]),
            (1, [70_000, 1, 1]),
        ] {
            let shape = Shape::new(dims, size, 1);
            let want = midpoint_raw_serial(shape, 7, 1.7, Par::SERIAL).unwrap();
            for threads in [1, 2, 3] {
                let par = Par {
                    threads,
                    cancel: None,
                    workers: Some(&workers),
                };
                let got = midpoint_raw(shape, 7, 1.7, par).unwrap();
                let same = got
                    .data()
                    .iter()
                    .zip(want.data())
                    .all(|(a, b)| a.to_bits() == b.to_bits());
                assert!(same, "{size:?} on {threads} threads");
            }
        }
    }

    #[test]
    fn min_and_max_are_the_folds_whatever_the_threads() {
        let workers = crate::par::Workers::new(2);
        let par = Par {
            threads: 2,
            cancel: None,
            workers: Some(&workers),
        };
        let data: Vec<f32> = (0..300_000u32)
            .map(|i| (unit_f32(mix32(i)) - 0.6) * 3.0)
            .collect();
        for d in [&data[..], &data[..1], &data[..0], &data[70_000..200_000]] {
            let want = d
                .iter()
                .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &v| {
                    (lo.min(v), hi.max(v))
                });
            assert_eq!(min_max(d, &par).unwrap(), want);
            assert_eq!(min_max(d, &Par::SERIAL).unwrap(), want);
        }
    }
}
