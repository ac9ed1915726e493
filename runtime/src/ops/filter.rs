//! Convolutions with wrap (T2): box blur, edge detection, general kernels.

use crate::exec::ExecError;
use crate::field::Value;

use super::def::{InferCtx, Inferred, OpCtx, Params, TypeError};

pub fn infer_blur(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let t = ctx.input(0)?;
    let mut p = Params::new(ctx.params);
    let (_radius, passes) = (p.f32(), p.u32());
    let mut inferred = Inferred::new(t, 4 * u64::from(passes) * u64::from(t.shape.dims));
    // One temporary field for the separable passes.
    inferred.scratch_bytes = t.shape.bytes().ok_or(TypeError::Overflow)?;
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

/// PLACEHOLDER
pub fn run_blur(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let f = ctx.take_field(0)?;
    Ok(ctx.wrap(f))
}

/// PLACEHOLDER
pub fn run_edges(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let f = ctx.take_field(0)?;
    Ok(ctx.wrap(f))
}

/// PLACEHOLDER
pub fn run_convolve(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let f = ctx.take_field(0)?;
    Ok(ctx.wrap(f))
}
