//! Local transforms (T3, thesis §3.5.3, figs 3.10 and 3.12) and normal maps from height (T5, §3.7).
//!
//! A local transform reads the input at positions computed from other input values. Positions are
//! in pixels, kept in `f32`, and read with bilinear interpolation between the four surrounding
//! samples, every index wrapped (`i' = ((i % n) + n) % n`, §3.5.3), so a warped texture still tiles:
//! `lerp(lerp(v00, v10, fx), lerp(v01, v11, fx), fy)` with `lerp(a, b, t) = a + (b − a)·t`, which
//! returns `v00` exactly at whole positions (radius 0 is the identity). Displacements act in the xy
//! plane: 1D fields move along x only, 3D fields slice by slice (z is kept). Both axes use the
//! same pixel scale (`·width`), so a circle of displacements stays a circle on non-square fields.
//!
//! Nearest-sample reads were rejected: at small radii they snap to whole pixels and the warp
//! steps visibly; bicubic costs four times the reads for little gain on noise inputs.
//!
//! Normal maps follow the OpenGL convention with rows running down the image (row 0 is the top
//! row of an exported PNG): red grows to the right, green toward the top of the image, blue out of
//! the surface.

use core::f32::consts::TAU;

use crate::exec::ExecError;
use crate::field::{Field, Value, ValueType};

use super::def::{InferCtx, Inferred, OpCtx, Params, TypeError, oom, rows};
use super::filter::SLOPE_UNIT;

pub fn infer_warp(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let mut p = Params::new(ctx.params);
    let (_radius, repeat) = (p.f32(), p.u32());
    Ok(Inferred::new(ctx.input(0)?, 8 * u64::from(repeat)))
}

pub fn infer_displace(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let (source, map) = (ctx.input(0)?, ctx.input(1)?);
    if !source.shape.same_grid(&map.shape) {
        return Err(TypeError::GridMismatch { input: 1 });
    }
    Ok(Inferred::new(source, 8))
}

pub fn infer_normal_map(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let t = ctx.input(0)?;
    let mut inferred = Inferred::new(ValueType::field(t.shape.with_channels(3)), 8);
    // A colour input is first turned into one grey field of heights.
    if t.shape.channels > 1 {
        inferred.scratch_bytes = t
            .shape
            .with_channels(1)
            .bytes()
            .ok_or(TypeError::Overflow)?;
    }
    Ok(inferred)
}

/// Bilinear reads of one slice of a field, wrapped.
#[derive(Clone, Copy, Debug)]
struct Sampler<'a> {
    field: &'a Field,
    w: usize,
    h: usize,
    ch: usize,
    /// Index of the slice's first value.
    slice: usize,
}

/// The four samples around a position and the weights between them.
#[derive(Clone, Copy, Debug)]
struct Corners {
    /// Value indices of (x0, y0), (x1, y0), (x0, y1), (x1, y1).
    at: [usize; 4],
    fx: f32,
    fy: f32,
}

#[inline]
fn lerp(a: f32, b: f32, t: f32) -> f32 {
    a + (b - a) * t
}

/// `⌊x⌋`, exactly, for finite `|x| < 2^63` (any larger `f32` is already whole; NaN gives 0). Faster
/// than `libm::floorf`, which has no instruction to use on baseline x86_64.
#[inline]
fn floor(x: f32) -> f32 {
    let t = x as i64 as f32;
    if t > x { t - 1.0 } else { t }
}

/// The whole coordinate `x` wrapped into `0..n`; the division only for positions outside.
#[inline]
fn wrap(x: f32, n: usize) -> usize {
    // `as` saturates, so any coordinate lands in range.
    let i = x as i64;
    if (0..n as i64).contains(&i) {
        i as usize
    } else {
        i.rem_euclid(n as i64) as usize
    }
}

impl<'a> Sampler<'a> {
    fn new(field: &'a Field, z: usize) -> Self {
        let s = field.shape();
        let (w, h, ch) = (
            s.width() as usize,
            s.height() as usize,
            usize::from(s.channels),
        );
        Sampler {
            field,
            w,
            h,
            ch,
            slice: z * w * h * ch,
        }
    }

    #[inline]
    fn corners(&self, px: f32, py: f32) -> Corners {
        let (x0, y0) = (floor(px), floor(py));
        let (ix, iy) = (wrap(x0, self.w), wrap(y0, self.h));
        let ix1 = if ix + 1 == self.w { 0 } else { ix + 1 };
        let iy1 = if iy + 1 == self.h { 0 } else { iy + 1 };
        let at = |x: usize, y: usize| self.slice + (y * self.w + x) * self.ch;
        Corners {
            at: [at(ix, iy), at(ix1, iy), at(ix, iy1), at(ix1, iy1)],
            fx: px - x0,
            fy: py - y0,
        }
    }

    /// Channel `c` at the position.
    #[inline]
    fn value(&self, k: &Corners, c: usize) -> f32 {
        let d = self.field.data();
        let [a, b, e, f] = k.at.map(|i| d[i + c]);
        lerp(lerp(a, b, k.fx), lerp(e, f, k.fx), k.fy)
    }

    /// The grey (luma of colour) at the position: the corners' greys, interpolated.
    #[inline]
    fn grey(&self, k: &Corners) -> f32 {
        let [a, b, e, f] = k.at.map(|i| self.field.grey_at(i));
        lerp(lerp(a, b, k.fx), lerp(e, f, k.fx), k.fy)
    }
}

/// Local transform (T3, §3.5.3, fig. 3.10): with `R = radius·width` pixels and `dir(a) = (cos 2πa,
/// sin 2πa)`, `P₀ = I`, `P_{n+1} = P_n + R·dir(a_n)` where `a_n` is the grey (luma of colour) of the
/// input at `P_n` (bilinear for n ≥ 1); the output at `I` is the input at `P_repeat`, all channels,
/// bilinear, wrapped. 1D fields move along x by `R·cos 2πa`; 3D fields in the xy plane of each slice.
pub fn run_warp(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let mut p = Params::new(ctx.params);
    let (radius, repeat) = (p.f32(), p.u32().max(1));
    let src = ctx.field(0);
    let shape = src.shape();
    let (w, h) = (shape.width() as usize, shape.height() as usize);
    let ch = usize::from(shape.channels);
    let reach = radius * shape.width() as f32;
    let flat = shape.dims == 1;
    let out = ctx.fill_out_rows(|row, o| {
        let (y, z) = (row % h, row / h);
        let s = Sampler::new(src, z);
        for (x, o) in o.chunks_exact_mut(ch).enumerate() {
            let (mut px, mut py) = (x as f32, y as f32);
            for step in 0..repeat {
                let a = if step == 0 {
                    src.grey_at(s.slice + (y * w + x) * ch)
                } else {
                    s.grey(&s.corners(px, py))
                };
                let (sin, cos) = libm::sincosf(TAU * a);
                px += reach * cos;
                if !flat {
                    py += reach * sin;
                }
            }
            let k = s.corners(px, py);
            for (c, o) in o.iter_mut().enumerate() {
                *o = s.value(&k, c);
            }
        }
    })?;
    Ok(ctx.wrap(out))
}

/// Displace (T3): the source read at `I + strength·width·d`, bilinear and wrapped, where `d` is
/// read from the map at `I`: `(cos 2πm, sin 2πm)` for a grey map `m`, and `(2r − 1, 2g − 1)` from
/// the first two channels of a map with 2–4 channels (so a normal map displaces along its slope).
/// 1D fields move along x; 3D fields in the xy plane of each slice.
pub fn run_displace(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let strength = Params::new(ctx.params).f32();
    let (src, map) = (ctx.field(0), ctx.field(1));
    let shape = src.shape();
    let h = shape.height() as usize;
    let (ch, map_ch) = (
        usize::from(shape.channels),
        usize::from(map.shape().channels),
    );
    let reach = strength * shape.width() as f32;
    let flat = shape.dims == 1;
    let out = ctx.fill_out_rows(|row, o| {
        let (y, z) = (row % h, row / h);
        let s = Sampler::new(src, z);
        let m = map.row(row);
        for (x, o) in o.chunks_exact_mut(ch).enumerate() {
            let m = &m[x * map_ch..];
            let (dx, dy) = if map_ch == 1 {
                let (sin, cos) = libm::sincosf(TAU * m[0]);
                (cos, sin)
            } else {
                (2.0 * m[0] - 1.0, 2.0 * m[1] - 1.0)
            };
            let px = x as f32 + reach * dx;
            let py = if flat {
                y as f32
            } else {
                y as f32 + reach * dy
            };
            let k = s.corners(px, py);
            for (c, o) in o.iter_mut().enumerate() {
                *o = s.value(&k, c);
            }
        }
    })?;
    Ok(ctx.wrap(out))
}

/// Normal map (T5, §3.7): the height `h` (grey, luma of colour) as a surface; with central
/// differences per unit of the normalised coordinates, `h_u = (h[x+1] − h[x−1])·w/2` and `h_v =
/// (h[y+1] − h[y−1])·h/2` (wrapped), and `s = strength·SLOPE_UNIT`, the normal is `n =
/// normalize(−s·h_u, s·h_v, 1)` (OpenGL: green toward the top of the image, which is −y), written
/// as `n·½ + ½` in three channels. 1D: `normalize(−s·h_u, 0, 1)`; 3D: every slice on its own (a
/// stack of bump maps, e.g. water animated through z).
pub fn run_normal_map(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let strength = Params::new(ctx.params).f32();
    let src = ctx.field(0);
    let shape = src.shape();
    let (w, h) = (shape.width() as usize, shape.height() as usize);
    let s = strength * SLOPE_UNIT;
    let (su, sv) = (
        s * shape.width() as f32 * 0.5,
        s * shape.height() as f32 * 0.5,
    );
    // The heights as one grey field (the input itself when it is grey).
    let owned = if shape.channels == 1 {
        None
    } else {
        let mut g = Field::try_new(shape.with_channels(1)).map_err(|_| oom())?;
        let ch = usize::from(shape.channels);
        rows(&ctx.par, g.data_mut(), w, |row, o| {
            for (x, o) in o.iter_mut().enumerate() {
                *o = src.grey_at((row * w + x) * ch);
            }
        })?;
        Some(g)
    };
    let heights = owned.as_ref().unwrap_or(src);
    let out = ctx.fill_out_rows(|row, o| {
        let (y, z) = (row % h, row / h);
        let line = |y: usize| heights.row(y % h + z * h);
        let (up, mid, down) = (line(y + h - 1), line(y), line(y + 1));
        let normal = |o: &mut [f32], left: f32, right: f32, above: f32, below: f32| {
            let (nx, ny) = (-(su * (right - left)), sv * (below - above));
            let inv = 1.0 / libm::sqrtf(nx * nx + ny * ny + 1.0);
            o[0] = nx * inv * 0.5 + 0.5;
            o[1] = ny * inv * 0.5 + 0.5;
            o[2] = inv * 0.5 + 0.5;
        };
        // Without `fast`, every sample with wrapping (the same neighbours, so the same bits).
        #[cfg(not(feature = "fast"))]
        for x in 0..w {
            let (l, r) = ((x + w - 1) % w, (x + 1) % w);
            normal(&mut o[x * 3..x * 3 + 3], mid[l], mid[r], up[x], down[x]);
        }
        // Interior samples without wrapping, then the first and last with it.
        #[cfg(feature = "fast")]
        for x in 1..w.saturating_sub(1) {
            normal(
                &mut o[x * 3..x * 3 + 3],
                mid[x - 1],
                mid[x + 1],
                up[x],
                down[x],
            );
        }
        #[cfg(feature = "fast")]
        for x in [0, w - 1] {
            let (l, r) = ((x + w - 1) % w, (x + 1) % w);
            normal(&mut o[x * 3..x * 3 + 3], mid[l], mid[r], up[x], down[x]);
        }
    })?;
    Ok(ctx.wrap(out))
}

#[cfg(test)]
mod tests;
