//! Procedural sky elements for cube maps (S2, §3.9).

use crate::exec::ExecError;
use crate::field::{Value, ValueType};

use super::def::{InferCtx, Inferred, OpCtx, TypeError};

pub fn infer_sky(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let size = ctx.size()?;
    if size.dims != 2 || size.width() != size.height() {
        return Err(TypeError::NotSquare);
    }
    Ok(Inferred::new(ValueType::cube(size.width(), 4), 16))
}

pub fn infer_same_cube(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let t = ctx.input(0)?;
    Ok(Inferred::new(ValueType::cube(t.shape.width(), 4), 32))
}

/// PLACEHOLDER
pub fn run_sky(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    Ok(ctx.wrap(ctx.alloc_out()?))
}

/// PLACEHOLDER
pub fn run_sun(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let f = ctx.take_field(0)?;
    Ok(ctx.wrap(f))
}

/// PLACEHOLDER
pub fn run_clouds(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let f = ctx.take_field(0)?;
    Ok(ctx.wrap(f))
}
