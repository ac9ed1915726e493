//! Per-program operator sets: which operators this build compiles in.
//!
//! Every operator has a cargo feature `op-<name>` (`op-perlin`, `op-marching_cubes`, …), and
//! `all-ops` (a default feature) enables every one. `build.rs` turns the enabled features into
//! a mask by opcode, and [`compiled_only`] applies it to the whole operator list at compile
//! time: an operator left out keeps its declaration (opcode, inputs, parameters — the decoder
//! still reads its instruction, so errors keep their byte offsets) but its `infer` and `run`
//! become [`not_compiled_infer`] and [`not_compiled_run`]. Its code is then referenced by
//! nothing in the final table and is not linked. The validator refuses such an operator with
//! [`crate::ValidateErrorKind::NotCompiled`], naming it by opcode (and by name with `meta`).
//!
//! The alternative, a `#[cfg(feature = …)]` on each entry of the list, was rejected: it is one
//! more line per entry to keep right, and a table with holes would shift every opcode.

use alloc::vec::Vec;

use crate::bytecode::{Instr, Program};
use crate::exec::ExecError;
use crate::field::{Kind, Value};

use super::def::{InferCtx, Inferred, OpCtx, OpDef, TypeError};

include!(concat!(env!("OUT_DIR"), "/compiled_ops.rs"));

/// Operator `name`'s cargo feature is `op-<name>`.
pub const FEATURE_PREFIX: &str = "op-";

/// The cargo feature that compiles `def` in (names need `meta`).
#[cfg(feature = "meta")]
pub fn feature(def: &OpDef) -> alloc::string::String {
    alloc::format!("{FEATURE_PREFIX}{}", def.name)
}

/// The operators `program` uses, each once, in opcode order: what an intro must compile in.
pub fn used_by(program: &Program) -> Vec<&'static OpDef> {
    let mut used: Vec<&'static OpDef> = program.instrs.iter().filter_map(Instr::op_def).collect();
    used.sort_by_key(|d| d.opcode);
    used.dedup_by_key(|d| d.opcode);
    used
}

/// Whether the operator with this opcode is compiled into this build.
pub const fn compiled(opcode: u8) -> bool {
    in_mask(&COMPILED, opcode)
}

/// Whether an operator compiled into this build outputs values of `kind`: values of any other
/// kind cannot exist in a run, so code that only handles them (the executor's copy of a scene
/// part, say) can be left out of builds without such an operator.
pub const fn outputs(kind: Kind) -> bool {
    let mut i = 0;
    while i < super::DECLARED.len() {
        let def = &super::DECLARED[i];
        if compiled(def.opcode) && def.output as u8 == kind as u8 {
            return true;
        }
        i += 1;
    }
    false
}

/// Whether an operator compiled into this build outputs a scene part (a material, objects, a
/// camera, captions, scenes or a timeline).
pub const fn outputs_scene_parts() -> bool {
    outputs(Kind::Material)
        || outputs(Kind::Object)
        || outputs(Kind::Camera)
        || outputs(Kind::Text)
        || outputs(Kind::Scene)
        || outputs(Kind::Timeline)
}

const fn in_mask(mask: &[u64; 4], opcode: u8) -> bool {
    mask[(opcode >> 6) as usize] >> (opcode & 63) & 1 == 1
}

/// The operator list with the operators outside `mask` (bit `o` = opcode `o`) cut off from
/// their code. Evaluated at compile time for [`super::OPS`].
pub(super) const fn compiled_only<const N: usize>(
    mut ops: [OpDef; N],
    mask: &[u64; 4],
) -> [OpDef; N] {
    let mut i = 0;
    while i < N {
        if !in_mask(mask, ops[i].opcode) {
            ops[i].infer = not_compiled_infer;
            ops[i].run = not_compiled_run;
        }
        i += 1;
    }
    ops
}

/// The mask of this build, for [`compiled_only`].
pub(super) const MASK: &[u64; 4] = &COMPILED;

/// `infer` of an operator that is not compiled in: refuses, so neither the validator nor
/// [`crate::Executor::run_op`] ever reaches its `run`.
pub fn not_compiled_infer(_: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    Err(TypeError::NotCompiled)
}

/// `run` of an operator that is not compiled in.
pub fn not_compiled_run(_: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    unreachable!("validation refuses operators that are not compiled in")
}

#[cfg(test)]
mod tests {
    use super::*;

    type InferFn = fn(&InferCtx<'_>) -> Result<Inferred, TypeError>;
    type RunFn = fn(&mut OpCtx<'_>) -> Result<Value, ExecError>;

    fn is_stub(op: &OpDef) -> bool {
        let stub: InferFn = not_compiled_infer;
        core::ptr::fn_addr_eq(op.infer, stub)
    }

    #[test]
    fn operators_outside_the_mask_lose_their_code_and_keep_their_declaration() {
        let mut mask = [0u64; 4];
        let keep = super::super::OPS[0].opcode;
        mask[usize::from(keep >> 6)] |= 1 << (keep & 63);
        let gated = compiled_only(super::super::OPS, &mask);
        for (op, full) in gated.iter().zip(&super::super::OPS) {
            assert_eq!(op.opcode, full.opcode);
            assert_eq!(op.params.len(), full.params.len());
            let stub = is_stub(op);
            assert_eq!(stub, op.opcode != keep, "{}", full.name);
            let run: RunFn = not_compiled_run;
            assert_eq!(core::ptr::fn_addr_eq(op.run, run), stub);
        }
        let ctx = InferCtx {
            size: None,
            max_triangles: 0,
            limits: &crate::Limits::default(),
            inputs: &[],
            params: &[],
        };
        assert_eq!((gated[1].infer)(&ctx), Err(TypeError::NotCompiled));
    }

    #[test]
    fn the_default_build_compiles_every_operator() {
        for op in &super::super::OPS {
            assert!(compiled(op.opcode), "{} is not compiled in", op.name);
            assert!(!is_stub(op));
        }
    }
}
