//! Convolutions with wrap (T2, thesis §3.5.2): box blur, edge detection, general kernels.
//!
//! Every index wraps, so a filtered texture still tiles. Channel rule: the box blur averages every
//! channel (alpha too: a blurred mask is what a soft shape wants); edge detection and general
//! kernels work on every channel of 1–3-channel fields and on the colour channels of RGBA, whose
//! alpha they keep (a Laplacian or Sobel of coverage would make the image transparent).
//!
//! Derivatives (edges here, normal maps in `warp.rs`) are taken with respect to the normalised
//! coordinates `u = x/w` (and `v = y/h`, `s = z/d`), so a 256² preview and a 1024² final of the same
//! smooth input give the same result; [`SLOPE_UNIT`] scales them so strength 1 suits typical noise.
//! A hard one-sample step is the exception: its derivative grows with the resolution (blur it first
//! to give it a width relative to the texture). Per-pixel derivatives were rejected because then
//! every smooth input would come out four times darker at 1024² than in a 256² preview.

mod blur;
#[cfg(target_arch = "x86_64")]
mod blur_sse2;
mod fused;

pub use blur::{blur_radii, box_blur, box_blur_axis, box_blur_reference, run_length};

use crate::exec::ExecError;
use crate::field::{Field, Shape, Value};

use super::def::{InferCtx, Inferred, OpCtx, Params, TypeError};

/// What a derivative with respect to a normalised coordinate is multiplied by before `strength`:
/// 1/16, so a height range of 1 reads as a relief of 1/16 of the texture's size.
pub const SLOPE_UNIT: f32 = 0.0625;

pub fn infer_blur(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let t = ctx.input(0)?;
    let mut p = Params::new(ctx.params);
    let (radius, passes) = (p.f32(), p.u32());
    let mut inferred = Inferred::new(t, 4 * u64::from(passes) * u64::from(t.shape.dims));
    #[cfg(feature = "fast")]
    {
        (inferred.scratch_bytes, inferred.scratch_per_thread) = blur::blur_scratch(t.shape, radius);
    }
    // The reference keeps the field of the current axis beside the next one's.
    #[cfg(not(feature = "fast"))]
    {
        let _ = radius;
        inferred.scratch_bytes = t.shape.bytes().ok_or(TypeError::Overflow)?;
    }
    Ok(inferred)
}

pub fn infer_edges(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    Ok(Inferred::new(ctx.input(0)?, 12))
}

pub fn infer_convolve(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let t = ctx.input(0)?;
    let (dims, taps, _) = Params::new(ctx.params).kernel();
    if dims != t.shape.dims {
        return Err(TypeError::KernelDims {
            kernel: dims,
            input: t.shape.dims,
        });
    }
    Ok(Inferred::new(t, u64::from(taps).pow(u32::from(dims))))
}

/// Box blur (T2): `passes` times, every axis `k` of `n_k > 1` samples is replaced by the mean of
/// the `2r_k + 1` samples around each sample, `r_k = min(round(radius·n_k), ⌊(n_k − 1)/2⌋)`, with
/// wrap; every channel. The exact arithmetic (running sums restarted every `max(64, 2r + 1)`
/// samples) is in the docs of `blur.rs`.
pub fn run_blur(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let mut p = Params::new(ctx.params);
    let (radius, passes) = (p.f32(), p.u32());
    // Without `fast`: the plain reference, the same bits (tested) in far less code.
    #[cfg(not(feature = "fast"))]
    {
        let out = blur::try_box_blur_reference(ctx.field(0), radius, passes)?;
        Ok(ctx.wrap(out))
    }
    #[cfg(feature = "fast")]
    {
        let src = ctx.take_field(0)?;
        // A scratch field (3D, the largest radii) comes from the executor's pool: every value of
        // it is written before it is read. It is freed afterwards rather than pooled, so that the
        // pool only ever holds buffers of freed values (what validation accounts for).
        let out = blur::blur_owned(src, radius, passes, ctx.par, || {
            ctx.alloc_out_for_overwrite()
        })?;
        Ok(ctx.wrap(out))
    }
}

/// Edge detection (T2): `strength · SLOPE_UNIT · |∇v|` per channel (alpha of RGBA kept), with the
/// gradient taken with respect to the normalised coordinates and wrap. 2D: Sobel,
/// `∂v/∂u = w/8 · Σ_{dy} c_dy·(v[x+1, y+dy] − v[x−1, y+dy])` with `c = (1, 2, 1)`, likewise `∂v/∂v`;
/// 1D and 3D: central differences `n/2 · (v[i+1] − v[i−1])` along each axis (eq. 3.6).
pub fn run_edges(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let strength = Params::new(ctx.params).f32();
    let src = ctx.field(0);
    let shape = src.shape();
    let scale = strength * SLOPE_UNIT;
    let [w, h, d] = shape.size.map(|s| s as f32);
    // Every value is written: `along_row` visits each one.
    let out = ctx.fill_out_rows(|row, o| {
        let rows = neighbour_rows(src, row);
        if shape.dims == 2 {
            sobel_row(o, rows, shape, w / 8.0, h / 8.0, scale);
        } else {
            central_row(o, rows, shape, [w / 2.0, h / 2.0, d / 2.0], scale);
        }
        keep_alpha(o, src.row(row), shape);
    })?;
    Ok(ctx.wrap(out))
}

/// The rows around `row`: `[y−1, y, y+1]` of the same slice, then `[z−1, z+1]` of the same y,
/// all wrapped.
fn neighbour_rows(src: &Field, row: usize) -> [&[f32]; 5] {
    let shape = src.shape();
    let (h, d) = (shape.height() as usize, shape.depth() as usize);
    let (y, z) = (row % h, row / h);
    let at = |y: usize, z: usize| src.row(y % h + (z % d) * h);
    [
        at(y + h - 1, z),
        at(y, z),
        at(y + 1, z),
        at(y, z + d - 1),
        at(y, z + 1),
    ]
}

/// `o[i] = f(i − ch, i, i + ch)` over a row of `ch`-channel samples, the neighbours one sample to
/// each side wrapped: interior values without any wrapping (so the loop stays simple), then the
/// first and last sample.
#[inline]
fn along_row(o: &mut [f32], ch: usize, f: impl Fn(usize, usize, usize) -> f32) {
    let len = o.len();
    for i in ch..len.saturating_sub(ch) {
        o[i] = f(i - ch, i, i + ch);
    }
    for i in (0..ch).chain(len.saturating_sub(ch)..len) {
        o[i] = f((i + len - ch) % len, i, (i + ch) % len);
    }
}

/// 2D Sobel on one row (see [`run_edges`]).
fn sobel_row(o: &mut [f32], rows: [&[f32]; 5], shape: Shape, sx: f32, sy: f32, scale: f32) {
    let [up, mid, down, ..] = rows;
    along_row(o, usize::from(shape.channels), |l, i, r| {
        let gx = ((up[r] - up[l]) + 2.0 * (mid[r] - mid[l]) + (down[r] - down[l])) * sx;
        let gy = ((down[l] - up[l]) + 2.0 * (down[i] - up[i]) + (down[r] - up[r])) * sy;
        libm::sqrtf(gx * gx + gy * gy) * scale
    });
}

/// Central differences along every axis on one row (see [`run_edges`]).
fn central_row(o: &mut [f32], rows: [&[f32]; 5], shape: Shape, s: [f32; 3], scale: f32) {
    let [up, mid, down, back, front] = rows;
    along_row(o, usize::from(shape.channels), |l, i, r| {
        let gx = (mid[r] - mid[l]) * s[0];
        let gy = (down[i] - up[i]) * s[1];
        let gz = (front[i] - back[i]) * s[2];
        libm::sqrtf(gx * gx + gy * gy + gz * gz) * scale
    });
}

/// Copies alpha back from `src` for RGBA rows.
fn keep_alpha(o: &mut [f32], src: &[f32], shape: Shape) {
    if shape.channels == 4 {
        for (o, s) in o.chunks_exact_mut(4).zip(src.chunks_exact(4)) {
            o[3] = s[3];
        }
    }
}

/// General convolution (T2): `out[I] = Σ_q w_q · in[I + o_q]` per channel (alpha of RGBA kept),
/// with wrap and no clamping. The kernel has `taps` samples per axis (odd, so it is centred),
/// weights x fastest, and tap `j` of an axis reads offset `j − (taps − 1)/2`. The sum starts at 0
/// and adds `w_q · v` in kernel order, skipping zero weights. Cost: taps^dims per sample.
///
/// The values of a row are computed [`CONVOLVE_CHUNK`] at a time, every tap added into the chunk
/// in turn, so the sums and the pieces of input they read stay in the first-level cache (the same
/// operations per value in the same order as tap by tap over whole rows, which kept a 16 KiB
/// RGBA row of sums and three input rows in flight: about 10 % slower at 1024², one thread).
/// Summing a chunk of 32 values in registers over all taps was tried: the compiler unrolled it
/// to scalar code, 2–4× slower.
pub fn run_convolve(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let (dims, taps, weights) = Params::new(ctx.params).kernel();
    let src = ctx.field(0);
    let shape = src.shape();
    let ch = usize::from(shape.channels);
    let (w, h, d) = (
        shape.width() as usize,
        shape.height() as usize,
        shape.depth() as usize,
    );
    let t = usize::from(taps).min(usize::from(crate::codec::MAX_KERNEL_TAPS));
    let half = t.saturating_sub(1) / 2;
    // Kernel axes past the field's are never present (infer checks the dimensions).
    let span = |axis: u8| if axis < dims { t } else { 1 };
    let (tx, ty, tz) = (span(0), span(1), span(2));
    // Tap j of an axis of n samples reads offset (j − half) mod n.
    let offset = |j: usize, n: usize| (j as i64 - half as i64).rem_euclid(n as i64) as usize;
    // Value i of a row reads value (i + shifts[kx]) mod row_len of its input row.
    let mut shifts = [0usize; crate::codec::MAX_KERNEL_TAPS as usize];
    for (kx, s) in shifts.iter_mut().enumerate().take(tx) {
        *s = offset(kx, w) * ch;
    }
    let out = ctx.fill_out_rows(|row, o| {
        let (y, z) = (row % h, row / h);
        // The input row of every (kz, ky) of the kernel, in kernel order.
        let mut inputs: [&[f32]; MAX_ROWS] = [&[]; MAX_ROWS];
        for kz in 0..tz {
            let sz = (z + offset(kz, d)) % d;
            for ky in 0..ty {
                let sy = (y + offset(ky, h)) % h;
                inputs[kz * ty + ky] = src.row(sy + sz * h);
            }
        }
        let inputs = &inputs[..tz * ty];
        for (c, values) in o.chunks_mut(CONVOLVE_CHUNK).enumerate() {
            values.fill(0.0);
            for (pair, input) in inputs.iter().enumerate() {
                for (kx, shift) in shifts.iter().enumerate().take(tx) {
                    // Validation guarantees taps^dims weights; a missing one counts as 0.
                    let wq = weights.get(pair * tx + kx).copied().unwrap_or(0.0);
                    if wq != 0.0 {
                        add_tap(values, input, c * CONVOLVE_CHUNK + shift, wq);
                    }
                }
            }
        }
        keep_alpha(o, src.row(row), shape);
    })?;
    Ok(ctx.wrap(out))
}

/// Values of a row that [`run_convolve`] sums together: 1 KiB, which stays in the first-level
/// cache with the pieces of input rows it reads.
pub const CONVOLVE_CHUNK: usize = 256;

/// Input rows a kernel reads per output row: `taps²` for the largest kernel.
const MAX_ROWS: usize = (crate::codec::MAX_KERNEL_TAPS as usize).pow(2);

/// `sums[i] += wq · input[(start + i) mod input.len()]` for every `i` (`start < 2·input.len()`,
/// `sums` no longer than the input): at most two contiguous pieces of the input.
#[inline]
fn add_tap(sums: &mut [f32], input: &[f32], start: usize, wq: f32) {
    let n = input.len();
    let start = if start >= n { start - n } else { start };
    let (head, tail) = sums.split_at_mut((n - start).min(sums.len()));
    for (s, v) in head.iter_mut().zip(&input[start..]) {
        *s += wq * *v;
    }
    for (s, v) in tail.iter_mut().zip(input) {
        *s += wq * *v;
    }
}

#[cfg(test)]
pub(crate) mod tests;
