//! Local transforms (T3) and normal maps from height (T5).

use crate::exec::ExecError;
use crate::field::{Value, ValueType};

use super::def::{InferCtx, Inferred, OpCtx, Params, TypeError};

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
    Ok(Inferred::new(ValueType::field(t.shape.with_channels(3)), 8))
}

/// PLACEHOLDER
pub fn run_warp(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let f = ctx.take_field(0)?;
    Ok(ctx.wrap(f))
}

/// PLACEHOLDER
pub fn run_displace(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let f = ctx.take_field(0)?;
    Ok(ctx.wrap(f))
}

/// PLACEHOLDER
pub fn run_normal_map(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let _ = Params::new(ctx.params);
    Ok(ctx.wrap(ctx.alloc_out()?))
}
