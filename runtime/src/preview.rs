//! An 8-bit RGBA picture of a value, for people to look at (golden reviews, sample renders, the
//! editor's thumbnails): 2D fields as they are; 1D fields as a strip 32 rows high; 3D fields as up
//! to 8 of their slices side by side; cube maps as the six faces side by side (+X −X +Y −Y +Z −Z).
//! Grey repeats into R, G and B, two channels show as red and green, values are clamped to [0, 1]
//! and rounded to the nearest byte. Meshes have no picture.

use alloc::vec::Vec;

use crate::field::{Kind, Value};

/// Width, height and `width·height·4` bytes of RGBA.
pub fn to_rgba8(value: &Value) -> Option<(u32, u32, Vec<u8>)> {
    let f = value.field()?;
    let s = f.shape();
    let (w, h, d) = (s.width(), s.height(), s.depth());
    let ch = s.channels as usize;
    let (tiles, rows) = match (value.kind(), s.dims) {
        (Kind::Cube, _) => (6, h),
        (_, 1) => (1, 32),
        (_, 3) => (d.min(8), h),
        _ => (1, h),
    };
    let q = |x: f32| (x.clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
    let mut px = Vec::with_capacity((w * tiles * rows * 4) as usize);
    for y in 0..rows {
        for t in 0..tiles {
            let (sy, sz) = match s.dims {
                1 => (0, 0),
                3 => (y, t * d / tiles),
                _ => (y, 0),
            };
            for x in 0..w {
                let i = f.index_wrapped(i64::from(x), i64::from(sy), i64::from(sz));
                let v = &f.data()[i..i + ch];
                px.extend_from_slice(&match ch {
                    1 => [q(v[0]), q(v[0]), q(v[0]), 255],
                    2 => [q(v[0]), q(v[1]), 0, 255],
                    3 => [q(v[0]), q(v[1]), q(v[2]), 255],
                    _ => [q(v[0]), q(v[1]), q(v[2]), q(v[3])],
                });
            }
        }
    }
    Some((w * tiles, rows, px))
}
