//! Voronoi distance fields (V1–V3).

use alloc::vec::Vec;

use crate::exec::ExecError;
use crate::field::{Field, Shape, Value, ValueType};

use super::def::{InferCtx, Inferred, OpCtx, Params, TypeError};

pub fn infer(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let mut p = Params::new(ctx.params);
    let (_seed, count) = (p.u32(), p.u32());
    let mut inferred = Inferred::new(ValueType::field(ctx.size()?), 16);
    inferred.scratch_bytes = u64::from(count) * 16;
    Ok(inferred)
}

/// PLACEHOLDER — implemented by the Voronoi work.
pub fn run(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    Ok(ctx.wrap(ctx.alloc_out()?))
}

/// PLACEHOLDER — the accelerated field.
pub fn voronoi_field(shape: Shape, _points: &[[f32; 3]], _mode: u32) -> Option<Field> {
    Field::try_new(shape).ok()
}

/// PLACEHOLDER — the brute-force reference.
pub fn voronoi_brute_force(shape: Shape, _points: &[[f32; 3]], _mode: u32) -> Option<Field> {
    let _: Vec<f32> = Vec::new();
    Field::try_new(shape).ok()
}
