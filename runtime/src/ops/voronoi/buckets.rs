//! A uniform grid of buckets holding the points, for the first candidate lists of the search.
//!
//! Buckets are leaves scaled by a power of two, as large as keeps about one point per bucket, so
//! the candidates of a bucket are found by scanning the few buckets around it instead of every
//! point.

use alloc::vec::Vec;

use crate::field::Shape;

use super::accel::{Cands, Oom, Region};

/// The points sorted into buckets, each bucket's points contiguous.
#[derive(Debug)]
pub(super) struct Buckets {
    /// Buckets per axis.
    pub count: [u32; 3],
    /// Samples per bucket along each axis (the last bucket of an axis may be shorter).
    pub extent: [u32; 3],
    size: [u32; 3],
    /// The points of bucket `i` are `start[i] .. start[i + 1]` of `x`, `y` and `z`.
    start: Vec<u32>,
    x: Vec<f32>,
    y: Vec<f32>,
    z: Vec<f32>,
}

/// Bucket extents for `count` points on `shape` with leaves of `leaf` samples: the leaf doubled
/// along every axis while a bucket holds at most one point on average.
pub(super) fn bucket_extent(shape: Shape, leaf: [u32; 3], count: u32) -> [u32; 3] {
    let size = shape.size;
    let volume = |e: [u32; 3]| e.iter().map(|&v| u64::from(v)).product::<u64>();
    let per_point = volume(size) / u64::from(count.max(1));
    let mut extent: [u32; 3] = core::array::from_fn(|k| leaf[k].min(size[k]));
    loop {
        let next: [u32; 3] = core::array::from_fn(|k| extent[k].saturating_mul(2).min(size[k]));
        if next == extent || volume(next) > per_point {
            return extent;
        }
        extent = next;
    }
}

/// Buckets per axis for these extents.
pub(super) fn bucket_count(shape: Shape, extent: [u32; 3]) -> [u32; 3] {
    core::array::from_fn(|k| shape.size[k].div_ceil(extent[k].max(1)))
}

/// A zeroed buffer, allocated without aborting.
pub(super) fn buffer<T: Copy>(n: usize, zero: T) -> Result<Vec<T>, Oom> {
    let mut v = Vec::new();
    v.try_reserve_exact(n).map_err(|_| Oom)?;
    v.resize(n, zero);
    Ok(v)
}

impl Buckets {
    /// Sorts `points` (valid for `shape`) into buckets (a counting sort).
    pub fn new(shape: Shape, leaf: [u32; 3], points: &[[f32; 3]]) -> Result<Self, Oom> {
        let extent = bucket_extent(shape, leaf, points.len() as u32);
        let count = bucket_count(shape, extent);
        let total = count.iter().map(|&c| c as usize).product::<usize>();
        let bucket_of = |p: &[f32; 3]| {
            // A point at `p` lies in bucket ⌊p / e⌋ = ⌊⌊p⌋ / e⌋; `p < n` keeps it below `count`.
            let b: [u32; 3] =
                core::array::from_fn(|k| ((p[k] as u32) / extent[k]).min(count[k] - 1));
            ((b[2] * count[1] + b[1]) * count[0] + b[0]) as usize
        };
        let mut start = buffer(total + 1, 0u32)?;
        for p in points {
            start[bucket_of(p) + 1] += 1;
        }
        for i in 0..total {
            start[i + 1] += start[i];
        }
        let mut cursor = buffer(total, 0u32)?;
        cursor.copy_from_slice(&start[..total]);
        let (mut x, mut y, mut z) = (
            buffer(points.len(), 0.0)?,
            buffer(points.len(), 0.0)?,
            buffer(points.len(), 0.0)?,
        );
        for p in points {
            let b = bucket_of(p);
            let i = cursor[b] as usize;
            cursor[b] += 1;
            (x[i], y[i], z[i]) = (p[0], p[1], p[2]);
        }
        Ok(Buckets {
            count,
            extent,
            size: shape.size,
            start,
            x,
            y,
            z,
        })
    }

    /// The samples of bucket `b`.
    pub fn region(&self, b: [u32; 3]) -> Region {
        Region {
            lo: core::array::from_fn(|k| b[k] * self.extent[k]),
            hi: core::array::from_fn(|k| ((b[k] + 1) * self.extent[k]).min(self.size[k])),
        }
    }

    /// Samples of bucket `j` along axis `k`.
    fn width(&self, k: usize, j: u32) -> u32 {
        self.extent[k].min(self.size[k] - j * self.extent[k])
    }

    /// A lower bound, in samples, of the toroidal distance from bucket `b` to any point outside
    /// the window of buckets within `r` of it along each axis, or `None` when that window holds
    /// every bucket.
    pub fn separation(&self, b: [u32; 3], r: u32) -> Option<u32> {
        let mut sep = None;
        for k in 0..3 {
            let g = self.count[k];
            if 2 * r + 1 < g {
                // A point beyond the window is past `r` whole buckets on either side.
                let right: u32 = (1..=r).map(|i| self.width(k, (b[k] + i) % g)).sum();
                let left: u32 = (1..=r).map(|i| self.width(k, (b[k] + g - i) % g)).sum();
                sep = Some(sep.unwrap_or(u32::MAX).min(left).min(right));
            }
        }
        sep
    }

    /// Puts into `dst` the points of every bucket within `r` buckets of `b` along each axis
    /// (wrapping; each bucket once).
    pub fn gather(&self, b: [u32; 3], r: u32, dst: &mut Cands) -> Result<(), Oom> {
        dst.reset(self.x.len())?;
        let mut first = [0u32; 3];
        let mut len = self.count;
        for k in 0..3 {
            let g = self.count[k];
            if 2 * r + 1 < g {
                first[k] = b[k] + g - r;
                len[k] = 2 * r + 1;
            }
        }
        let [gx, gy, gz] = self.count;
        let mut copy = |a: u32, b: u32| {
            // Buckets of a row are contiguous, so a run of them is one range of points.
            let range = self.start[a as usize] as usize..self.start[b as usize] as usize;
            let (x, y, z) = (
                &self.x[range.clone()],
                &self.y[range.clone()],
                &self.z[range],
            );
            dst.extend(x, y, z);
        };
        for oz in 0..len[2] {
            let bz = (first[2] + oz) % gz;
            for oy in 0..len[1] {
                let row = (bz * gy + (first[1] + oy) % gy) * gx;
                let x0 = first[0] % gx;
                let x1 = x0 + len[0];
                if x1 <= gx {
                    copy(row + x0, row + x1);
                } else {
                    copy(row + x0, row + gx);
                    copy(row, row + x1 - gx);
                }
            }
        }
        Ok(())
    }
}
