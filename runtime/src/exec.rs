//! Execution of validated programs.
//!
//! The executor is a loop over instructions with a stack of shared values (`Arc`, so a stored
//! value and its loads share one buffer) and a bank of slots. Values are freed as soon as their
//! last reference goes: `take` empties a slot, an operator consumes its inputs, and an operator
//! whose input is not shared writes into that input's buffer instead of allocating a new one.
//! Outputs are kept, shared, to the end (an output still in a slot is not copied: validation
//! guarantees every slot is empty at the end, so each output is then unique).
//!
//! Memory: what the executor holds is what [`ValidatedProgram::peak_bytes_at`] accounts — live
//! values, the running operator's scratch, the pool's spare buffers — plus a few kilobytes of
//! bookkeeping. Every allocation whose size comes from the program is fallible and fails as
//! [`ExecErrorKind::OutOfMemory`] at the instruction's byte offset; the runtime never aborts on
//! out-of-memory. The pool is emptied when a run ends, so nothing is held between runs.
//!
//! An [`Observer`] sees every instruction: graph-core's cached evaluator uses it to substitute
//! cached results for unchanged nodes and to report progress; the intro player uses none.

use alloc::sync::Arc;
use alloc::vec;
use alloc::vec::Vec;
use core::sync::atomic::AtomicBool;

use crate::bytecode::Instr;
use crate::field::{Field, Kind, Mesh, Value};
use crate::ops::outputs;
use crate::ops::{self, OpCtx};
use crate::par::{Par, Workers};
use crate::validate::ValidatedProgram;

/// Why execution stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ExecError {
    /// Byte offset of the instruction that failed.
    pub offset: u32,
    pub kind: ExecErrorKind,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExecErrorKind {
    /// The allocator refused a buffer (the runtime never aborts on out-of-memory).
    OutOfMemory,
    /// The cancellation flag was set.
    Cancelled,
    /// A mesh operator produced more triangles than its bound ([`crate::Limits::max_triangles`]).
    TooManyTriangles,
}

impl core::fmt::Display for ExecError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "byte {}: {}", self.offset, self.kind)
    }
}

impl core::fmt::Display for ExecErrorKind {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            ExecErrorKind::OutOfMemory => "out of memory (the allocator refused a buffer)",
            ExecErrorKind::Cancelled => "cancelled",
            ExecErrorKind::TooManyTriangles => "the mesh exceeds the triangle limit",
        })
    }
}

#[cfg(feature = "std")]
impl std::error::Error for ExecError {}

impl From<crate::par::Cancelled> for ExecError {
    fn from(_: crate::par::Cancelled) -> Self {
        ExecError {
            offset: 0,
            kind: ExecErrorKind::Cancelled,
        }
    }
}

/// Watches (and may short-cut) execution, instruction by instruction.
pub trait Observer {
    /// Before operator instruction `index` runs: a value to use instead of computing it. It must
    /// be what the instruction would compute (graph-core keys its cache on everything that can
    /// change the result).
    fn cached(&mut self, index: usize) -> Option<Arc<Value>> {
        let _ = index;
        None
    }

    /// After operator instruction `index` produced `value` (computed or cached).
    fn produced(&mut self, index: usize, value: &Arc<Value>) {
        let _ = (index, value);
    }

    /// After each instruction: `done` of `total` instructions have run.
    fn progress(&mut self, done: usize, total: usize) {
        let _ = (done, total);
    }
}

/// Why [`Executor::run_op`] could not run an operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunOpError {
    /// A parameter does not fit its codec.
    Param(crate::encode::EncodeError),
    /// The operator refused the inputs or parameters (as validation would).
    Type(ops::TypeError),
    /// An input of the wrong kind, or the wrong number of inputs.
    Inputs,
    Exec(ExecError),
}

/// An observer that does nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoObserver;

impl Observer for NoObserver {}

/// Freed buffers kept for reuse, so a chain of operators writes into memory that is already
/// mapped instead of faulting in fresh pages for every output (for a 1024² RGBA field that costs
/// more than the operator itself). It holds at most [`Pool::CAPACITY`] buffers, each reused only
/// by an allocation of exactly its length, so the validator can bound what it holds by the
/// largest values freed so far (a buffer reused for a shorter field would hold more bytes than
/// that field is accounted for). Used only on the executor's thread.
///
/// Without the `fast` feature the pool keeps nothing (every output is a fresh allocation, the
/// same bits in less code): it then holds less than the validator accounts for it.
#[derive(Debug, Default)]
pub struct Pool {
    #[cfg(feature = "fast")]
    buffers: core::cell::RefCell<Vec<Vec<f32>>>,
}

impl Pool {
    pub const CAPACITY: usize = 2;

    /// A buffer of `len` values with unspecified contents, if one fits.
    pub fn take(&self, len: usize) -> Option<Vec<f32>> {
        #[cfg(feature = "fast")]
        {
            let mut buffers = self.buffers.try_borrow_mut().ok()?;
            let i = buffers.iter().position(|b| b.capacity() == len)?;
            let mut v = buffers.remove(i);
            v.resize(len, 0.0);
            Some(v)
        }
        #[cfg(not(feature = "fast"))]
        {
            let _ = len;
            None
        }
    }

    /// Keeps a buffer for reuse (the oldest is dropped when the pool is full).
    pub fn give(&self, buffer: Vec<f32>) {
        #[cfg(feature = "fast")]
        if let Ok(mut buffers) = self.buffers.try_borrow_mut() {
            if buffers.len() == Self::CAPACITY {
                buffers.remove(0);
            }
            buffers.push(buffer);
        }
        #[cfg(not(feature = "fast"))]
        drop(buffer);
    }

    /// Drops every kept buffer.
    pub fn clear(&self) {
        #[cfg(feature = "fast")]
        if let Ok(mut buffers) = self.buffers.try_borrow_mut() {
            buffers.clear();
        }
    }

    /// Keeps a value's buffer for reuse.
    pub fn recycle(&self, value: Value) {
        match value {
            Value::Field(f) | Value::Cube(f) => self.give(f.into_vec()),
            _ => {}
        }
    }
}

/// Runs validated programs. Results do not depend on the thread count.
///
/// An executor on several threads owns a pool of worker threads ([`Workers`], with the `std`
/// feature), started when it is made and ended when it is dropped: make one and keep it (an
/// editor's evaluation thread, a command's run) rather than one per program.
#[derive(Debug)]
pub struct Executor {
    threads: usize,
    workers: Workers,
    pool: Pool,
}

impl Default for Executor {
    fn default() -> Self {
        Executor::with_workers(&Workers::new(1))
    }
}

/// Empties the pool when a run ends, however it ends.
struct ClearOnDrop<'a>(&'a Pool);

impl Drop for ClearOnDrop<'_> {
    fn drop(&mut self) {
        self.0.clear();
    }
}

fn oom() -> ExecError {
    ExecError {
        offset: 0,
        kind: ExecErrorKind::OutOfMemory,
    }
}

/// A copy of a value whose buffers are allocated fallibly.
fn try_clone(value: &Value) -> Result<Value, ExecError> {
    fn copy<T: Copy>(src: &[T]) -> Result<Vec<T>, ExecError> {
        let mut v = Vec::new();
        v.try_reserve_exact(src.len()).map_err(|_| oom())?;
        v.extend_from_slice(src);
        Ok(v)
    }
    let field = |f: &Field| Field::from_vec(f.shape(), copy(f.data())?).ok_or_else(oom);
    Ok(match value {
        Value::Field(f) => Value::Field(field(f)?),
        Value::Cube(f) => Value::Cube(field(f)?),
        Value::Mesh(m) if const { outputs(Kind::Mesh) } => Value::Mesh(Mesh {
            positions: copy(&m.positions)?,
            normals: copy(&m.normals)?,
            uvs: copy(&m.uvs)?,
            indices: copy(&m.indices)?,
        }),
        // Scene parts share their content through `Arc`s; what a clone copies is bounded by
        // validation (objects, keys, characters) and small. A kind that no operator of this
        // build outputs cannot be here, and its copy is not linked (an intro without scenes).
        Value::Material(v) if const { outputs(Kind::Material) } => Value::Material(v.clone()),
        Value::Object(v) if const { outputs(Kind::Object) } => Value::Object(v.clone()),
        Value::Camera(v) if const { outputs(Kind::Camera) } => Value::Camera(v.clone()),
        Value::Text(v) if const { outputs(Kind::Text) } => Value::Text(v.clone()),
        Value::Scene(v) if const { outputs(Kind::Scene) } => Value::Scene(v.clone()),
        Value::Timeline(v) if const { outputs(Kind::Timeline) } => Value::Timeline(v.clone()),
        _ => unreachable!("only operators of this build make values"),
    })
}

impl Executor {
    /// An executor on one thread.
    pub fn new() -> Self {
        Self::default()
    }

    /// An executor that splits operators over `threads` threads: it starts `threads − 1` worker
    /// threads, kept until it is dropped (with the `std` feature; without it everything runs on
    /// the calling thread).
    pub fn with_threads(threads: usize) -> Self {
        Executor {
            threads: threads.max(1),
            workers: Workers::new(threads),
            pool: Pool::default(),
        }
    }

    /// An executor on the threads of an existing pool (shared with other executors: while one
    /// runs a parallel loop on it, another's loops run on their own calling thread).
    pub fn with_workers(workers: &Workers) -> Self {
        Executor {
            threads: workers.threads(),
            workers: workers.clone(),
            pool: Pool::default(),
        }
    }

    /// The worker threads this executor runs on.
    pub fn workers(&self) -> &Workers {
        &self.workers
    }

    /// Hands a value's buffer back for reuse by later operators (for callers that run operators
    /// one at a time with [`Executor::run_op`]).
    pub fn recycle(&self, value: Value) {
        self.pool.recycle(value);
    }

    pub fn threads(&self) -> usize {
        self.threads
    }

    /// Runs one operator outside a program, on inputs the caller owns: for benchmarks and tools.
    /// Parameters are quantised as the encoder would; the output type is inferred and checked as
    /// validation would (limits excepted). Inputs not shared elsewhere are written in place.
    pub fn run_op(
        &self,
        def: &ops::OpDef,
        params: &[crate::encode::ParamValue<'_>],
        size: Option<crate::field::Shape>,
        mut inputs: Vec<Option<Arc<Value>>>,
    ) -> Result<Value, RunOpError> {
        if params.len() != def.params.len() || inputs.len() != def.inputs.len() {
            return Err(RunOpError::Inputs);
        }
        let mut lanes = Vec::new();
        for (p, v) in def.params.iter().zip(params) {
            let mut bytes = Vec::new();
            crate::encode::write_param(&mut bytes, p, v, 0).map_err(RunOpError::Param)?;
            crate::bytecode::decode_param(
                &mut crate::codec::Reader::new(&bytes, 0),
                p.codec,
                p.min,
                p.max,
                &mut lanes,
            )
            .map_err(|_| RunOpError::Inputs)?;
        }
        let mut types = [None; 8];
        for (i, (d, v)) in def.inputs.iter().zip(&inputs).enumerate() {
            match v {
                Some(v) if v.kind() == d.kind => types[i] = Some(v.value_type()),
                None if d.optional => {}
                _ => return Err(RunOpError::Inputs),
            }
        }
        let limits = crate::validate::Limits::default();
        let ctx = ops::InferCtx {
            size,
            max_triangles: limits.max_triangles,
            limits: &limits,
            inputs: &types[..def.inputs.len()],
            params: &lanes,
        };
        let out = (def.infer)(&ctx).map_err(RunOpError::Type)?.ty;
        let par = Par {
            threads: self.threads,
            cancel: None,
            workers: Some(&self.workers),
        };
        let mut ctx = OpCtx {
            params: &lanes,
            inputs: &mut inputs,
            out,
            par,
            pool: &self.pool,
        };
        let value = (def.run)(&mut ctx).map_err(RunOpError::Exec)?;
        self.recycle_inputs(&mut inputs);
        Ok(value)
    }

    fn recycle_inputs(&self, inputs: &mut [Option<Arc<Value>>]) {
        for input in inputs.iter_mut() {
            if let Some(v) = input.take().and_then(|a| Arc::try_unwrap(a).ok()) {
                self.pool.recycle(v);
            }
        }
    }

    /// Runs the program and returns its outputs in order.
    pub fn run(&self, program: &ValidatedProgram) -> Result<Vec<Value>, ExecError> {
        self.run_observed(program, &mut NoObserver, None)
    }

    /// Runs the program under an observer, stopping early when `cancel` is set.
    pub fn run_observed(
        &self,
        program: &ValidatedProgram,
        observer: &mut dyn Observer,
        cancel: Option<&AtomicBool>,
    ) -> Result<Vec<Value>, ExecError> {
        let p = program.program();
        let _clear = ClearOnDrop(&self.pool);
        let par = Par {
            // Fewer threads if each thread's scratch would not fit the validated memory limit.
            threads: program.threads_within_limit(self.threads),
            cancel,
            workers: Some(&self.workers),
        };
        let oom_at_start = ExecError {
            offset: 0,
            kind: ExecErrorKind::OutOfMemory,
        };
        let mut stack: Vec<Arc<Value>> = Vec::new();
        stack
            .try_reserve_exact(program.stack_depth() as usize)
            .map_err(|_| oom_at_start)?;
        let mut slots: Vec<Option<Arc<Value>>> = vec![None; 256];
        let mut outputs: Vec<Arc<Value>> = Vec::new();
        outputs
            .try_reserve_exact(program.outputs().len())
            .map_err(|_| oom_at_start)?;
        let total = p.instrs.len();
        for (index, instr) in p.instrs.iter().enumerate() {
            let offset = p.offsets[index];
            let at = |mut e: ExecError| {
                e.offset = offset;
                e
            };
            if par.is_cancelled() {
                return Err(ExecError {
                    offset,
                    kind: ExecErrorKind::Cancelled,
                });
            }
            match *instr {
                Instr::Size { .. } => {}
                Instr::Output => {
                    // Validation guarantees the stack is not empty here. Kept shared: a slot may
                    // still hold the value (it is unwrapped at the end, when no slot does).
                    if let Some(v) = stack.pop() {
                        outputs.push(v);
                    }
                }
                Instr::Store(s) => slots[usize::from(s)] = stack.last().cloned(),
                Instr::Load(s) => stack.extend(slots[usize::from(s)].clone()),
                Instr::Take(s) => stack.extend(slots[usize::from(s)].take()),
                Instr::Op { op, present, .. } => {
                    let def = &ops::OPS[usize::from(op)];
                    let (here, wanted) = def.present_inputs(present);
                    let mut inputs: [Option<Arc<Value>>; 8] = Default::default();
                    let mut popped = stack.drain(stack.len() - wanted..);
                    for (slot, here) in inputs.iter_mut().zip(here) {
                        if here {
                            *slot = popped.next();
                        }
                    }
                    drop(popped);
                    let value = match observer.cached(index) {
                        Some(v) => v,
                        None => {
                            let Some(out) = program.instr_type(index) else {
                                unreachable!("validated op has a type")
                            };
                            let mut ctx = OpCtx {
                                params: p.params(instr),
                                inputs: &mut inputs[..def.inputs.len()],
                                out,
                                par,
                                pool: &self.pool,
                            };
                            let value = (def.run)(&mut ctx).map_err(at)?;
                            // A mesh's inferred type is a bound its value must fit.
                            debug_assert!(
                                out.admits(&value.value_type()),
                                "{} returned another type than it inferred",
                                def.name
                            );
                            Arc::new(value)
                        }
                    };
                    // Inputs whose last use this was: their buffers serve later outputs (with
                    // `fast`; without it the pool keeps nothing, and they are simply dropped).
                    #[cfg(feature = "fast")]
                    self.recycle_inputs(&mut inputs);
                    #[cfg(not(feature = "fast"))]
                    drop(inputs);
                    observer.produced(index, &value);
                    stack.push(value);
                }
            }
            observer.progress(index + 1, total);
        }
        drop((stack, slots));
        self.pool.clear();
        let end = ExecError {
            offset: p.len,
            kind: ExecErrorKind::OutOfMemory,
        };
        let mut values = Vec::new();
        values.try_reserve_exact(outputs.len()).map_err(|_| end)?;
        for v in outputs {
            // Unique unless the observer kept a reference (a cache) or the same value was output
            // twice; then it is copied, fallibly.
            values.push(match Arc::try_unwrap(v) {
                Ok(v) => v,
                Err(shared) => try_clone(&shared).map_err(|_| end)?,
            });
        }
        Ok(values)
    }
}
