//! Grotto's runtime: the code an intro links to regenerate its content at start-up, and the same
//! code the editor and the command line run for previews and exports (DESIGN.md, "one evaluator").
//!
//! The pipeline is `&[u8]` → [`Program::decode`] → [`Program::validate`] → [`ValidatedProgram`] →
//! [`Executor::run`]. Decoding never panics and every error names its byte offset; validation checks
//! opcodes, operand types, stack depth and every size against [`Limits`] before anything is allocated;
//! only a [`ValidatedProgram`] can be executed.
//!
//! Every operator is declared once, in [`ops::OPS`]: opcode, inputs, output, parameters with their
//! codec, default and range, and the function that runs it. Decoding, validation, dispatch, the
//! encoder, the disassembler and graph-core's registry are all derived from that table.
//!
//! Conventions, stated once (in the spirit of OpenKTG): a field is a 1D, 2D or 3D array of samples with
//! 1–4 interleaved `f32` channels, row-major with the first axis fastest (thesis eq. 3.1). Sample `i`
//! of an axis of `n` samples sits at the normalised coordinate `i / n`, so a field at a lower resolution
//! samples the same function as one at a higher resolution wherever their grids meet; every index
//! wraps (thesis §3.5.3), so every field tiles. Transcendental functions come from `libm`, so results
//! are the same bits on every platform, and parallel work is split into rows whose results do not
//! depend on how many threads computed them.
#![no_std]
#![cfg_attr(docsrs, feature(doc_cfg))]

extern crate alloc;
#[cfg(feature = "std")]
extern crate std;

/// Text that only the editor and tools need: present with the `meta` feature, `""` without it, so
/// a size-optimised intro build links none of it.
#[macro_export]
#[doc(hidden)]
macro_rules! meta {
    ($text:expr) => {
        if cfg!(feature = "meta") { $text } else { "" }
    };
}

pub mod bytecode;
pub mod codec;
pub mod digest;
#[cfg(feature = "meta")]
pub mod disasm;
pub mod encode;
pub mod exec;
pub mod field;
pub mod ops;
pub mod par;
pub mod preview;
pub mod rng;
pub mod sample;
pub mod scene;
pub mod validate;

pub use bytecode::{DecodeError, DecodeErrorKind, Instr, MAGIC, Program, VERSION};
pub use codec::Codec;
pub use encode::{EncodeError, Encoder, ParamValue};
pub use exec::{ExecError, ExecErrorKind, Executor, NoObserver, Observer, RunOpError};
pub use field::{Field, Kind, Shape, Value, ValueType};
pub use ops::{Category, InputDef, OPS, OpDef, ParamDef};
pub use scene::{Frame, Intro, SceneError};
pub use validate::{Limits, ValidateError, ValidateErrorKind, ValidatedProgram};
