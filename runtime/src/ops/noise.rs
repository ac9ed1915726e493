//! Noise generators: white noise (R1), Perlin fBm (R2) and midpoint displacement (R3).

use crate::exec::ExecError;
use crate::field::{Value, ValueType};

use super::def::{InferCtx, Inferred, OpCtx, Params, TypeError};

pub fn infer_white(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    Ok(Inferred::new(ValueType::field(ctx.size()?), 8))
}

pub fn infer_perlin(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let mut p = Params::new(ctx.params);
    let (_seed, _freq, octaves) = (p.u32(), p.u32(), p.u32());
    Ok(Inferred::new(
        ValueType::field(ctx.size()?),
        4 * u64::from(octaves),
    ))
}

pub fn infer_midpoint(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    Ok(Inferred::new(ValueType::field(ctx.size()?), 16))
}

/// PLACEHOLDER — implemented by the noise work.
pub fn run_white(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    Ok(ctx.wrap(ctx.alloc_out()?))
}

/// PLACEHOLDER — implemented by the noise work.
pub fn run_perlin(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    Ok(ctx.wrap(ctx.alloc_out()?))
}

/// PLACEHOLDER — implemented by the noise work.
pub fn run_midpoint(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    Ok(ctx.wrap(ctx.alloc_out()?))
}

/// PLACEHOLDER — Perlin fBm at one point of a tile with period `period` lattice cells per axis.
pub fn perlin_point(
    _seed: u32,
    _octaves: u32,
    _persistence: f32,
    _pos: [f32; 3],
    _period: u32,
) -> f32 {
    0.0
}

/// PLACEHOLDER — one row of a Perlin fBm field.
pub fn perlin_row() {}
