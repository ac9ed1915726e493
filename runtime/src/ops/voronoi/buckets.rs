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
    /// The points of bucket `i` are `start[i] .. start[i + 1]` of `points`.
    start: Vec<u32>,
    points: Cands,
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
        let mut sorted = Cands {
            x: buffer(points.len(), 0.0)?,
            y: buffer(points.len(), 0.0)?,
            z: buffer(points.len(), 0.0)?,
        };
        for p in points {
            let b = bucket_of(p);
            let i = cursor[b] as usize;
            cursor[b] += 1;
            (sorted.x[i], sorted.y[i], sorted.z[i]) = (p[0], p[1], p[2]);
        }
        Ok(Buckets {
            count,
            extent,
            size: shape.size,
            start,
            points: sorted,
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

    /// Puts into `dst` the points of every bucket within `r` buckets of `b` along each axis
    /// (wrapping; each bucket once). Returns a lower bound, in samples, of the toroidal distance
    /// from bucket `b` to any point outside that window along some axis, or `None` when the
    /// window holds every bucket.
    pub fn gather(&self, b: [u32; 3], r: u32, dst: &mut Cands) -> Option<u32> {
        dst.clear();
        let mut first = [0u32; 3];
        let mut len = self.count;
        let mut sep = u32::MAX;
        for k in 0..3 {
            let g = self.count[k];
            if 2 * r + 1 < g {
                first[k] = b[k] + g - r;
                len[k] = 2 * r + 1;
                // A point beyond the window is past `r` whole buckets on either side.
                let right: u32 = (1..=r).map(|i| self.width(k, (b[k] + i) % g)).sum();
                let left: u32 = (1..=r).map(|i| self.width(k, (b[k] + g - i) % g)).sum();
                sep = sep.min(left).min(right);
            }
        }
        let [gx, gy, gz] = self.count;
        for oz in 0..len[2] {
            let bz = (first[2] + oz) % gz;
            for oy in 0..len[1] {
                let by = (first[1] + oy) % gy;
                for ox in 0..len[0] {
                    let bx = (first[0] + ox) % gx;
                    let i = ((bz * gy + by) * gx + bx) as usize;
                    let range = self.start[i] as usize..self.start[i + 1] as usize;
                    dst.x.extend_from_slice(&self.points.x[range.clone()]);
                    dst.y.extend_from_slice(&self.points.y[range.clone()]);
                    dst.z.extend_from_slice(&self.points.z[range]);
                }
            }
        }
        (sep != u32::MAX).then_some(sep)
    }
}
