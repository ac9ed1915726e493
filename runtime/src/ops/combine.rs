//! Per-sample operators: combining fields (T4), the colour gradient (T1) and the value utilities.
//!
//! Channel rules, stated once. A field with four channels is RGBA, and its alpha is not a colour:
//! invert and remap leave it alone, and the arithmetic operators (add, subtract, multiply, min,
//! max) take their output alpha from the first input that has one. When two inputs have different
//! channel counts the output has the larger one; a grey input applies to every colour channel and a
//! missing alpha is 1 (see [`expand`]). Inputs that are read as grey (masks, compose) take the
//! Rec. 709 luma of a colour field.
//!
//! Every kernel writes into its first input's buffer when no other value shares it, so a chain of
//! per-sample operators allocates nothing.

#[cfg(test)]
use crate::codec;
use crate::exec::ExecError;
use crate::field::{Field, Value, ValueType, luma};

use super::def::{InferCtx, Inferred, OpCtx, Params, TypeError, rows};

/// Channel `c` of sample `s` of a field with `channels` channels, seen as a field of more
/// channels: grey repeats into every colour channel, a missing alpha (channel 3) is 1, any other
/// missing channel is 0.
#[inline]
pub fn expand(s: &[f32], channels: usize, c: usize) -> f32 {
    if c < channels {
        s[c]
    } else if c == 3 {
        1.0
    } else if channels == 1 {
        s[0]
    } else {
        0.0
    }
}

fn same_grid(a: &ValueType, b: &ValueType, input: u8) -> Result<(), TypeError> {
    if a.shape.same_grid(&b.shape) {
        Ok(())
    } else {
        Err(TypeError::GridMismatch { input })
    }
}

pub fn infer_constant(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    Ok(Inferred::new(
        ValueType::field(ctx.size()?.with_channels(4)),
        1,
    ))
}

pub fn infer_same(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    Ok(Inferred::new(ctx.input(0)?, 1))
}

pub fn infer_gradient(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let t = ctx.input(0)?;
    // The lookup table (1021 RGBA nodes), and 1020 intervals of a node and its slope.
    let mut inferred = Inferred::new(ValueType::field(t.shape.with_channels(4)), 2);
    inferred.scratch_bytes = (LUT_SIZE as u64 + 1) * 16 + LUT_SIZE as u64 * 32;
    Ok(inferred)
}

pub fn infer_extract(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    Ok(Inferred::new(
        ValueType::field(ctx.input(0)?.shape.with_channels(1)),
        1,
    ))
}

pub fn infer_compose(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let present: alloc::vec::Vec<(usize, ValueType)> = ctx
        .inputs
        .iter()
        .enumerate()
        .filter_map(|(i, t)| t.map(|t| (i, t)))
        .collect();
    let Some(&(_, first)) = present.first() else {
        return Err(TypeError::MissingInput { input: 0 });
    };
    for &(i, t) in &present {
        same_grid(&first, &t, i as u8)?;
    }
    let channels = present.last().map_or(1, |(i, _)| i + 1) as u8;
    Ok(Inferred::new(
        ValueType::field(first.shape.with_channels(channels)),
        4,
    ))
}

pub fn infer_binary(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let (a, b) = (ctx.input(0)?, ctx.input(1)?);
    same_grid(&a, &b, 1)?;
    let channels = a.shape.channels.max(b.shape.channels);
    Ok(Inferred::new(
        ValueType::field(a.shape.with_channels(channels)),
        1,
    ))
}

pub fn infer_mix(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let inferred = infer_binary(ctx)?;
    same_grid(&ctx.input(0)?, &ctx.input(2)?, 2)?;
    Ok(inferred)
}

/// Constant colour: every sample is the RGBA colour (T4 utility).
pub fn run_constant(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let colour = Params::new(ctx.params).rgba();
    let out = ctx.fill_out_rows(|_, row| {
        for s in row.chunks_exact_mut(4) {
            s.copy_from_slice(&colour);
        }
    })?;
    Ok(ctx.wrap(out))
}

/// Applies `f` to every colour channel in place; alpha (channel 3 of 4) is kept.
fn per_colour_channel(
    ctx: &mut OpCtx<'_>,
    f: impl Fn(f32) -> f32 + Sync,
) -> Result<Value, ExecError> {
    // Without `fast`, one copy of the loops for every operator, calling `f` through `dyn`.
    #[cfg(not(feature = "fast"))]
    let f: &(dyn Fn(f32) -> f32 + Sync) = &f;
    per_colour_channel_with(ctx, f)
}

fn per_colour_channel_with(
    ctx: &mut OpCtx<'_>,
    f: impl Fn(f32) -> f32 + Sync,
) -> Result<Value, ExecError> {
    let mut out = ctx.take_field(0)?;
    let shape = out.shape();
    let row_len = shape.row_len();
    // Without `fast`, one loop over the colour channels of any channel count.
    #[cfg(not(feature = "fast"))]
    {
        let ch = usize::from(shape.channels);
        let colour = if ch == 4 { 3 } else { ch };
        rows(&ctx.par, out.data_mut(), row_len, |_, row| {
            for s in row.chunks_exact_mut(ch) {
                for v in &mut s[..colour] {
                    *v = f(*v);
                }
            }
        })?;
    }
    #[cfg(feature = "fast")]
    if shape.channels == 4 {
        rows(&ctx.par, out.data_mut(), row_len, |_, row| {
            for s in row.chunks_exact_mut(4) {
                s[0] = f(s[0]);
                s[1] = f(s[1]);
                s[2] = f(s[2]);
            }
        })?;
    } else {
        rows(&ctx.par, out.data_mut(), row_len, |_, row| {
            for v in row.iter_mut() {
                *v = f(*v);
            }
        })?;
    }
    Ok(ctx.wrap(out))
}

/// Invert: `1 − v` on colour channels (T4 utility).
pub fn run_invert(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    per_colour_channel(ctx, |v| 1.0 - v)
}

/// Range remap: `out_min + (v − in_min)·(out_max − out_min)/(in_max − in_min)`, and `out_min` when
/// the input range is empty (T4 utility).
pub fn run_remap(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let mut p = Params::new(ctx.params);
    let (in_min, in_max, out_min, out_max) = (p.f32(), p.f32(), p.f32(), p.f32());
    let scale = if in_max == in_min {
        0.0
    } else {
        (out_max - out_min) / (in_max - in_min)
    };
    per_colour_channel(ctx, move |v| out_min + (v - in_min) * scale)
}

/// Clamp: `min(max(v, lo), hi)` on every channel; `lo` wins if `lo > hi` (T4 utility).
pub fn run_clamp(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let mut p = Params::new(ctx.params);
    let (lo, hi) = (p.f32(), p.f32());
    let mut out = ctx.take_field(0)?;
    let row_len = out.shape().row_len();
    rows(&ctx.par, out.data_mut(), row_len, |_, row| {
        for v in row.iter_mut() {
            *v = v.min(hi).max(lo);
        }
    })?;
    Ok(ctx.wrap(out))
}

/// Extract channel: R, G, B, A or luma as grey. A channel the input lacks reads as [`expand`]
/// says (grey is its own R, G and B; a missing alpha is 1).
pub fn run_extract(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let which = Params::new(ctx.params).u32() as usize;
    let src = ctx.field(0);
    let ch = src.shape().channels as usize;
    let out = ctx.fill_out_rows(|r, row| {
        let input = src.row(r);
        for (o, s) in row.iter_mut().zip(input.chunks_exact(ch)) {
            *o = if which == 4 {
                luma(expand(s, ch, 0), expand(s, ch, 1), expand(s, ch, 2))
            } else {
                expand(s, ch, which)
            };
        }
    })?;
    Ok(ctx.wrap(out))
}

/// Compose: present inputs become channels 0..4, each read as grey; absent channels are 0 (T4).
pub fn run_compose(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let mut out = ctx.alloc_out()?;
    let shape = out.shape();
    let channels = shape.channels as usize;
    let inputs: [Option<&Field>; 4] = core::array::from_fn(|i| ctx.opt_field(i));
    rows(&ctx.par, out.data_mut(), shape.row_len(), |r, row| {
        for (c, input) in inputs.iter().enumerate().take(channels) {
            let Some(f) = input else { continue };
            let src = f.row(r);
            let ch = f.shape().channels as usize;
            for (x, s) in src.chunks_exact(ch).enumerate() {
                row[x * channels + c] = if ch >= 3 {
                    luma(s[0], s[1], s[2])
                } else {
                    s[0]
                };
            }
        }
    })?;
    Ok(ctx.wrap(out))
}

/// The shared body of add, subtract, multiply, min and max: `f(a, b)` per colour channel, alpha
/// from the first input that has one.
fn binary(
    ctx: &mut OpCtx<'_>,
    f: impl Fn(f32, f32) -> f32 + Sync + Copy,
) -> Result<Value, ExecError> {
    let (ca, cb) = (
        ctx.field(0).shape().channels as usize,
        ctx.field(1).shape().channels as usize,
    );
    let out_channels = ctx.out.shape.channels as usize;
    // Inputs of one channel count: written into the first input's buffer, which saves an
    // allocation and a pass (`fast` only; the general loop below gives the same bits, since
    // `expand` reads such samples as they are and alpha comes from the first input).
    #[cfg(feature = "fast")]
    if ca == cb {
        let mut out = ctx.take_field(0)?;
        let b = ctx.field(1);
        let row_len = out.shape().row_len();
        if ca == 4 {
            rows(&ctx.par, out.data_mut(), row_len, |r, row| {
                for (o, s) in row.chunks_exact_mut(4).zip(b.row(r).chunks_exact(4)) {
                    o[0] = f(o[0], s[0]);
                    o[1] = f(o[1], s[1]);
                    o[2] = f(o[2], s[2]);
                }
            })?;
        } else {
            rows(&ctx.par, out.data_mut(), row_len, |r, row| {
                for (o, s) in row.iter_mut().zip(b.row(r)) {
                    *o = f(*o, *s);
                }
            })?;
        }
        return Ok(ctx.wrap(out));
    }
    let (a, b) = (ctx.field(0), ctx.field(1));
    let alpha_from_a = ca == 4 || cb != 4;
    let out = ctx.fill_out_rows(|r, row| {
        let (ra, rb) = (a.row(r), b.row(r));
        for (x, o) in row.chunks_exact_mut(out_channels).enumerate() {
            let (sa, sb) = (&ra[x * ca..], &rb[x * cb..]);
            for (c, v) in o.iter_mut().enumerate() {
                *v = if c == 3 {
                    if alpha_from_a {
                        expand(sa, ca, 3)
                    } else {
                        sb[3]
                    }
                } else {
                    f(expand(sa, ca, c), expand(sb, cb, c))
                };
            }
        }
    })?;
    Ok(ctx.wrap(out))
}

/// `binary` with the per-channel function: a closure of its own (one specialised copy of the loops
/// per operator) with `fast`, a plain function pointer without it (one copy shared by all five).
macro_rules! arith {
    ($ctx:expr, $f:expr) => {{
        #[cfg(feature = "fast")]
        let r = binary($ctx, $f);
        #[cfg(not(feature = "fast"))]
        let r = binary($ctx, $f as fn(f32, f32) -> f32);
        r
    }};
}

/// Add: `a + b` (T4).
pub fn run_add(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    arith!(ctx, |a, b| a + b)
}

/// Subtract: `a − b` (T4).
pub fn run_subtract(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    arith!(ctx, |a, b| a - b)
}

/// Multiply: `a · b` (T4).
pub fn run_multiply(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    arith!(ctx, |a, b| a * b)
}

/// Minimum: `min(a, b)`.
pub fn run_min(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    arith!(ctx, f32::min)
}

/// Maximum: `max(a, b)`.
pub fn run_max(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    arith!(ctx, f32::max)
}

/// Alpha blend (T4 "add with respect to alpha", eq. 3.8): with `α = top.a · opacity` (top's alpha
/// is 1 when it has none), colour `α·top + (1 − α)·base`, and alpha `α + base.a·(1 − α)`.
pub fn run_blend(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let opacity = Params::new(ctx.params).f32();
    let sample = move |sb: &[f32], cb: usize, st: &[f32], ct: usize, o: &mut [f32]| {
        let alpha = if ct == 4 { st[3] * opacity } else { opacity };
        for (c, v) in o.iter_mut().enumerate() {
            *v = if c == 3 {
                alpha + expand(sb, cb, 3) * (1.0 - alpha)
            } else {
                alpha * expand(st, ct, c) + (1.0 - alpha) * expand(sb, cb, c)
            };
        }
    };
    // RGBA over RGBA, the common case: the same expressions in a loop that needs no channel
    // expansion (so the same bits as the general path).
    #[cfg(feature = "fast")]
    if ctx.field(0).shape().channels == 4 && ctx.field(1).shape().channels == 4 {
        let mut out = ctx.take_field(0)?;
        let top = ctx.field(1);
        let row_len = out.shape().row_len();
        rows(&ctx.par, out.data_mut(), row_len, |r, row| {
            for (o, t) in row.chunks_exact_mut(4).zip(top.row(r).chunks_exact(4)) {
                let alpha = t[3] * opacity;
                let b = [o[0], o[1], o[2], o[3]];
                o[0] = alpha * t[0] + (1.0 - alpha) * b[0];
                o[1] = alpha * t[1] + (1.0 - alpha) * b[1];
                o[2] = alpha * t[2] + (1.0 - alpha) * b[2];
                o[3] = alpha + b[3] * (1.0 - alpha);
            }
        })?;
        return Ok(ctx.wrap(out));
    }
    // Grey, two- or three-channel over the same: no alpha anywhere, so `α = opacity` (the same
    // expressions as the general path, without channel expansion).
    #[cfg(feature = "fast")]
    {
        let (cb, ct) = (ctx.field(0).shape().channels, ctx.field(1).shape().channels);
        if cb == ct && cb < 4 {
            let mut out = ctx.take_field(0)?;
            let top = ctx.field(1);
            let row_len = out.shape().row_len();
            let alpha = opacity;
            rows(&ctx.par, out.data_mut(), row_len, |r, row| {
                for (o, t) in row.iter_mut().zip(top.row(r)) {
                    *o = alpha * *t + (1.0 - alpha) * *o;
                }
            })?;
            return Ok(ctx.wrap(out));
        }
    }
    per_sample_2(ctx, sample)
}

/// Mix by mask: `a + (b − a)·m` on every channel, `m` the mask's grey.
pub fn run_mix(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    // Hold the mask by its own reference, so the first input can still be written in place.
    let Some(mask_value) = ctx.inputs[2].clone() else {
        unreachable!("validation guarantees the mask")
    };
    let Some(m) = mask_value.field() else {
        unreachable!("validation guarantees the mask is a field")
    };
    let cm = m.shape().channels as usize;
    // The mask as grey, one value per sample, read by sample index across the whole field.
    let mask = |i: usize| {
        let s = &m.data()[i * cm..];
        if cm >= 3 {
            luma(s[0], s[1], s[2])
        } else {
            s[0]
        }
    };
    // Colour mixed with colour of the same channel count: the same expression without expansion,
    // a row of each input at a time (the mask's row read as grey beside them).
    #[cfg(feature = "fast")]
    {
        let (ca, cb) = (ctx.field(0).shape().channels, ctx.field(1).shape().channels);
        if ca == cb && ca == ctx.out.shape.channels {
            let mut out = ctx.take_field(0)?;
            let b = ctx.field(1);
            let row_len = out.shape().row_len();
            rows(&ctx.par, out.data_mut(), row_len, |r, row| {
                let (b, m) = (b.row(r), m.row(r));
                match (ca, cm) {
                    (4, 1) => mix_row::<4>(row, b, m.iter().copied()),
                    (1, 1) => mix_row::<1>(row, b, m.iter().copied()),
                    (_, 1) => mix_row_any(row, b, usize::from(ca), m.iter().copied()),
                    (_, 2) => mix_row_any(row, b, usize::from(ca), m.chunks_exact(2).map(|s| s[0])),
                    _ => mix_row_any(
                        row,
                        b,
                        usize::from(ca),
                        m.chunks_exact(cm).map(|s| luma(s[0], s[1], s[2])),
                    ),
                }
            })?;
            return Ok(ctx.wrap(out));
        }
    }
    per_sample_3(
        ctx,
        move |sa: &[f32], ca: usize, sb: &[f32], cb: usize, i: usize, o: &mut [f32]| {
            let t = mask(i);
            for (c, v) in o.iter_mut().enumerate() {
                let (va, vb) = (expand(sa, ca, c), expand(sb, cb, c));
                *v = va + (vb - va) * t;
            }
        },
    )
}

/// One row of mix, `CH` channels in both inputs: `a + (b − a)·t` per channel, `t` from `mask`.
#[cfg(feature = "fast")]
#[inline]
fn mix_row<const CH: usize>(a: &mut [f32], b: &[f32], mask: impl Iterator<Item = f32>) {
    for ((o, b), t) in a.chunks_exact_mut(CH).zip(b.chunks_exact(CH)).zip(mask) {
        for c in 0..CH {
            o[c] = o[c] + (b[c] - o[c]) * t;
        }
    }
}

/// [`mix_row`] for any channel count.
#[cfg(feature = "fast")]
fn mix_row_any(a: &mut [f32], b: &[f32], ch: usize, mask: impl Iterator<Item = f32>) {
    for ((o, b), t) in a.chunks_exact_mut(ch).zip(b.chunks_exact(ch)).zip(mask) {
        for (v, vb) in o.iter_mut().zip(b) {
            *v = *v + (vb - *v) * t;
        }
    }
}

/// Runs `f(first, first_channels, second, second_channels, out)` for every sample, writing into
/// the first input's buffer when it already has the output's channel count (so nothing is
/// allocated), else into a new field. Both paths compute the same operations per sample.
fn per_sample_2(
    ctx: &mut OpCtx<'_>,
    f: impl Fn(&[f32], usize, &[f32], usize, &mut [f32]) + Sync,
) -> Result<Value, ExecError> {
    per_sample_3(ctx, move |a, ca, b, cb, _, o| f(a, ca, b, cb, o))
}

/// The per-sample function of [`per_sample_3`], called through `dyn` without `fast`.
#[cfg(not(feature = "fast"))]
type SampleFn<'a> = dyn Fn(&[f32], usize, &[f32], usize, usize, &mut [f32]) + Sync + 'a;

/// [`per_sample_2`] that also passes the sample's index (for a third input read by the caller).
fn per_sample_3(
    ctx: &mut OpCtx<'_>,
    f: impl Fn(&[f32], usize, &[f32], usize, usize, &mut [f32]) + Sync,
) -> Result<Value, ExecError> {
    // Without `fast`, one copy of the loops for blend and mix, calling `f` through `dyn`.
    #[cfg(not(feature = "fast"))]
    let f: &SampleFn<'_> = &f;
    per_sample_3_with(ctx, f)
}

fn per_sample_3_with(
    ctx: &mut OpCtx<'_>,
    f: impl Fn(&[f32], usize, &[f32], usize, usize, &mut [f32]) + Sync,
) -> Result<Value, ExecError> {
    let channels = ctx.out.shape.channels as usize;
    let (ca, cb) = (
        ctx.field(0).shape().channels as usize,
        ctx.field(1).shape().channels as usize,
    );
    let width = ctx.out.shape.width() as usize;
    // Into the first input's buffer when it has the output's channels (`fast` only: the loop
    // below reads the same samples, so it gives the same bits, with one more allocation).
    #[cfg(feature = "fast")]
    if ca == channels {
        let mut out = ctx.take_field(0)?;
        let b = ctx.field(1);
        let row_len = out.shape().row_len();
        rows(&ctx.par, out.data_mut(), row_len, |r, row| {
            let rb = b.row(r);
            for (x, o) in row.chunks_exact_mut(channels).enumerate() {
                let mut sa = [0.0f32; 4];
                sa[..channels].copy_from_slice(o);
                f(&sa[..channels], ca, &rb[x * cb..], cb, r * width + x, o);
            }
        })?;
        return Ok(ctx.wrap(out));
    }
    let (a, b) = (ctx.field(0), ctx.field(1));
    let out = ctx.fill_out_rows(|r, row| {
        let (ra, rb) = (a.row(r), b.row(r));
        for (x, o) in row.chunks_exact_mut(channels).enumerate() {
            f(&ra[x * ca..], ca, &rb[x * cb..], cb, r * width + x, o);
        }
    })?;
    Ok(ctx.wrap(out))
}

/// Intervals of the gradient lookup table. Stop positions are multiples of 1/255 and 1020 = 4·255,
/// so every stop falls on a table node and linear interpolation between nodes is the exact
/// piecewise-linear gradient; smooth interpolation is sampled at 1021 nodes.
pub const LUT_SIZE: usize = 1020;

/// Colour gradient (T1): the RGBA colour at position `v ∈ [0, 1]` of the stops (before the first
/// stop its colour, after the last stop its colour), linear or smoothstep between stops; evaluated
/// through a 1021-node table, `lut[i] + f·(lut[i+1] − lut[i])` with `t = clamp(v)·1020`, `i = ⌊t⌋`.
pub fn run_gradient(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let mut p = Params::new(ctx.params);
    let stops = p.stops();
    let smooth = p.u32() == 1;
    let lut = gradient_lut(stops, smooth).ok_or_else(super::def::oom)?;
    #[cfg(feature = "fast")]
    return gradient_fast(ctx, lut);
    // The reference: one sample at a time, straight from the table (`lut[i + 1] − lut[i]` is the
    // subtraction the fast path makes once per interval, so the same bits).
    #[cfg(not(feature = "fast"))]
    {
        let src = ctx.field(0);
        let ch = src.shape().channels as usize;
        let out = ctx.fill_out_rows(|r, row| {
            for (o, s) in row.chunks_exact_mut(4).zip(src.row(r).chunks_exact(ch)) {
                let v = if ch >= 3 {
                    luma(s[0], s[1], s[2])
                } else {
                    s[0]
                };
                let t = v.clamp(0.0, 1.0) * LUT_SIZE as f32;
                // `as` saturates and maps NaN to 0, like the `usize` conversion of the definition.
                let i = (t as i32).min(LUT_SIZE as i32 - 1) as usize;
                let f = t - i as f32;
                let (a, b) = (&lut[i], &lut[i + 1]);
                for c in 0..4 {
                    o[c] = a[c] + f * (b[c] - a[c]);
                }
            }
        })?;
        Ok(ctx.wrap(out))
    }
}

/// [`run_gradient`] in chunks of samples, from a table of intervals.
#[cfg(feature = "fast")]
fn gradient_fast(ctx: &mut OpCtx<'_>, lut: alloc::vec::Vec<[f32; 4]>) -> Result<Value, ExecError> {
    // Interval i: its first node and the difference to the next, `b − a` computed once here
    // rather than per sample (the same subtraction, so the same bits).
    let mut intervals: alloc::vec::Vec<[[f32; 4]; 2]> = alloc::vec::Vec::new();
    intervals
        .try_reserve_exact(LUT_SIZE)
        .map_err(|_| super::def::oom())?;
    intervals.extend(
        lut.windows(2)
            .map(|w| [w[0], core::array::from_fn(|c| w[1][c] - w[0][c])]),
    );
    drop(lut);
    let src = ctx.field(0);
    let ch = src.shape().channels as usize;
    let out = ctx.push_out_rows(|r, row| {
        let input = src.row(r);
        match ch {
            1 => gradient_row(row, &intervals, |k, v| {
                v.copy_from_slice(&input[k..k + v.len()]);
            }),
            2 => gradient_row(row, &intervals, |k, v| {
                for (v, s) in v.iter_mut().zip(input[2 * k..].chunks_exact(2)) {
                    *v = s[0];
                }
            }),
            _ => gradient_row(row, &intervals, |k, v| {
                for (v, s) in v.iter_mut().zip(input[ch * k..].chunks_exact(ch)) {
                    *v = luma(s[0], s[1], s[2]);
                }
            }),
        }
    })?;
    Ok(ctx.wrap(out))
}

/// One row of the gradient: `lut[i] + f·(lut[i+1] − lut[i])` per grey value `v`, with
/// `t = clamp(v)·1020`, `i = min(⌊t⌋, 1019)`, `f = t − i`. Chunks of 64 samples: first every
/// `(i, f)`, then the table lookups, pushed to the row as they are computed (so the output's
/// memory is written once, interleaved with the work). `grey(k, v)` writes the
/// grey values of samples `k..k + v.len()`.
#[cfg(feature = "fast")]
#[inline]
fn gradient_row(
    row: &mut super::def::Push<'_, f32>,
    intervals: &[[[f32; 4]; 2]],
    grey: impl Fn(usize, &mut [f32]),
) {
    const CHUNK: usize = 64;
    let samples = row.len() / 4;
    let mut v = [0.0f32; CHUNK];
    let (mut index, mut frac) = ([0i32; CHUNK], [0.0f32; CHUNK]);
    for c in 0..samples.div_ceil(CHUNK) {
        let n = CHUNK.min(samples - c * CHUNK);
        grey(c * CHUNK, &mut v[..n]);
        for k in 0..CHUNK {
            let t = v[k].clamp(0.0, 1.0) * LUT_SIZE as f32;
            // `as` saturates and maps NaN to 0, like the `usize` conversion of the definition.
            let i = (t as i32).min(LUT_SIZE as i32 - 1);
            index[k] = i;
            frac[k] = t - i as f32;
        }
        row.push_each(n, |k| {
            let (f, [a, d]) = (frac[k], &intervals[index[k] as usize]);
            [
                a[0] + f * d[0],
                a[1] + f * d[1],
                a[2] + f * d[2],
                a[3] + f * d[3],
            ]
        });
    }
}

/// The gradient's colour at the table nodes `j / 1020` (`None` if the table cannot be allocated).
pub(crate) fn gradient_lut(stops: &[f32], smooth: bool) -> Option<alloc::vec::Vec<[f32; 4]>> {
    let stop = |k: usize| -> (f32, [f32; 4]) {
        let s = &stops[k * 5..k * 5 + 5];
        (s[0], [s[1], s[2], s[3], s[4]])
    };
    let n = stops.len() / 5;
    let mut lut = alloc::vec::Vec::new();
    lut.try_reserve_exact(LUT_SIZE + 1).ok()?;
    lut.extend((0..=LUT_SIZE).map(|j| {
        let t = j as f32 / LUT_SIZE as f32;
        let mut k = 0;
        while k < n && stop(k).0 <= t {
            k += 1;
        }
        if k == 0 {
            return stop(0).1;
        }
        if k == n {
            return stop(n - 1).1;
        }
        let ((p0, c0), (p1, c1)) = (stop(k - 1), stop(k));
        let mut f = (t - p0) / (p1 - p0);
        if smooth {
            f = f * f * (3.0 - 2.0 * f);
        }
        core::array::from_fn(|c| c0[c] + f * (c1[c] - c0[c]))
    }));
    Some(lut)
}

/// The colour of `stops` at `t`, exactly (tests compare the table with it).
#[cfg(test)]
fn gradient_exact(stops: &[[u8; 5]], t: f32) -> [f32; 4] {
    let pos = |k: usize| codec::unorm8(stops[k][0]);
    let col = |k: usize| -> [f32; 4] { core::array::from_fn(|c| codec::unorm8(stops[k][c + 1])) };
    let k = stops
        .iter()
        .position(|s| codec::unorm8(s[0]) > t)
        .unwrap_or(stops.len());
    if k == 0 {
        return col(0);
    }
    if k == stops.len() {
        return col(k - 1);
    }
    let f = (t - pos(k - 1)) / (pos(k) - pos(k - 1));
    core::array::from_fn(|c| col(k - 1)[c] + f * (col(k)[c] - col(k - 1)[c]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec::Vec;

    #[test]
    fn gradient_table_reproduces_the_piecewise_linear_gradient() {
        let stops: [[u8; 5]; 3] = [
            [0, 0, 0, 0, 255],
            [100, 255, 0, 0, 255],
            [255, 0, 0, 255, 128],
        ];
        let lanes: Vec<f32> = stops.iter().flat_map(|s| s.map(codec::unorm8)).collect();
        let lut = gradient_lut(&lanes, false).unwrap();
        for i in 0..=1000 {
            let v = i as f32 / 1000.0;
            let t = v * LUT_SIZE as f32;
            let j = (t as usize).min(LUT_SIZE - 1);
            let f = t - j as f32;
            let exact = gradient_exact(&stops, v);
            for c in 0..4 {
                let got = lut[j][c] + f * (lut[j + 1][c] - lut[j][c]);
                assert!(
                    (got - exact[c]).abs() < 1e-5,
                    "v {v} c {c}: {got} vs {}",
                    exact[c]
                );
            }
        }
    }

    #[test]
    fn expand_follows_the_channel_rules() {
        assert_eq!(expand(&[0.3], 1, 2), 0.3);
        assert_eq!(expand(&[0.3], 1, 3), 1.0);
        assert_eq!(expand(&[0.1, 0.2, 0.3], 3, 3), 1.0);
        assert_eq!(expand(&[0.1, 0.2], 2, 2), 0.0);
    }
}
