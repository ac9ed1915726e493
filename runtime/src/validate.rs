//! Validation: the type, stack and size checks that stand between bytes and execution.
//!
//! WebAssembly's model rather than Lua's: the validator simulates the whole program on types —
//! the stack, the slots, the size register — infers the exact shape of every value, and checks
//! every size, the peak of live bytes and the total fuel against [`Limits`] with overflow-checked
//! arithmetic, all before a single buffer is allocated. [`ValidatedProgram`] can only be built
//! here, so the executor never sees a program that has not passed.

use alloc::vec;
use alloc::vec::Vec;

use crate::bytecode::{DecodeError, Instr, Program};
use crate::field::{Kind, Shape, ValueType};
use crate::ops::{self, Counted, InferCtx, TypeError};

/// Whether values of this build can be scene parts or meshes: only kinds that a compiled operator
/// outputs reach the checks, so the others' bookkeeping is left out of an intro that has none.
const SCENE_PARTS: bool = ops::outputs_scene_parts();
const MESHES: bool = ops::outputs(Kind::Mesh);

/// Resource limits a program must fit before it runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    pub max_width: u32,
    pub max_height: u32,
    pub max_depth: u32,
    /// Peak bytes the executor may hold on one thread: live values (outputs until the end), the
    /// running operator's scratch, and the freed buffers its pool keeps for reuse. Each further
    /// thread adds its operator's per-thread scratch; an executor with more threads than fit
    /// runs the program on fewer ([`ValidatedProgram::threads_within_limit`]), with the same result.
    pub max_bytes: u64,
    /// Total work: the sum over operators of output samples × work per sample.
    pub max_fuel: u64,
    pub max_stack: u32,
    /// Slots are numbered `0..max_slots` (at most 256).
    pub max_slots: u32,
    pub max_outputs: u32,
    /// Most triangles one mesh may have; a mesh operator that would exceed it stops with
    /// [`crate::ExecErrorKind::TooManyTriangles`].
    pub max_triangles: u32,
    /// Longest accepted bytecode.
    pub max_program_bytes: u32,
    /// Most things one objects value (a group, a scene's world) may hold.
    pub max_objects: u32,
    /// Most key points one camera path may have.
    pub max_camera_keys: u32,
    /// Most characters all the captions joined into one text value may have.
    pub max_text_chars: u32,
    /// Longest a scene list or timeline may last, in seconds.
    pub max_seconds: u32,
    /// Most simulated points (particle slots, spring nodes × substeps, boxes) one objects value
    /// may hold.
    pub max_points: u32,
    /// Most simulated points × steps (120 per second) one scene may cost: the work of the
    /// coldest seek within it.
    pub max_sim_steps: u64,
}

impl Default for Limits {
    /// Limits for what a preview or an intro could want: up to 16384² textures and 4 GiB, and
    /// 2³¹ fuel — about half a minute on one thread at worst. The fuel figure comes from the
    /// `fuel` benchmark (`runtime/BENCHMARKS.md`): the slowest fuel of any operator at any
    /// parameter, measured on a shared two-core machine, was 13 ns (warp and displace at their
    /// largest offsets, clouds at 8 octaves), and 2³¹ · 13 ns ≈ 28 s; most operators run their
    /// fuel ten times faster. A program of a minute of work or more is batch work: see
    /// [`Limits::batch`].
    fn default() -> Self {
        Limits {
            max_width: 16_384,
            max_height: 16_384,
            max_depth: 1_024,
            max_bytes: 4 << 30,
            max_fuel: 1 << 31,
            max_stack: 64,
            max_slots: 64,
            max_outputs: 256,
            max_triangles: 1 << 24,
            max_program_bytes: 1 << 20,
            max_objects: 4096,
            max_camera_keys: 1024,
            max_text_chars: 4096,
            max_seconds: 3600,
            max_points: 1 << 20,
            max_sim_steps: 1 << 32,
        }
    }
}

impl Limits {
    /// Limits for batch work asked for explicitly (a render farm, an overnight export): 128 times
    /// the default fuel (2³⁸, up to about an hour on one thread at worst, measured as for
    /// [`Limits::default`]) and 16 GiB of memory; every other limit as the default.
    pub fn batch() -> Self {
        Limits {
            max_bytes: 16 << 30,
            max_fuel: 1 << 38,
            ..Limits::default()
        }
    }
}

/// Why a decoded program may not run, and at which instruction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ValidateError {
    /// Byte offset of the offending instruction (the program's length for end-of-program errors).
    pub offset: u32,
    pub kind: ValidateErrorKind,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ValidateErrorKind {
    /// The bytes did not decode.
    Decode(crate::bytecode::DecodeErrorKind),
    /// The operator with this opcode is not compiled into this runtime (its cargo feature
    /// `op-<name>` was off when the runtime was built; `grotto features` lists a program's).
    NotCompiled {
        opcode: u8,
    },
    ProgramTooLong {
        len: u32,
        limit: u32,
    },
    /// An instruction needs more values than the stack holds.
    StackUnderflow,
    StackOverflow {
        limit: u32,
    },
    /// Input `input` is a different kind of value than the operator takes.
    WrongKind {
        input: u8,
        expected: Kind,
        found: Kind,
    },
    /// The operator refused its input types or parameters.
    Type(TypeError),
    SlotOutOfRange {
        slot: u8,
        limit: u32,
    },
    /// `store` into a slot that still holds a value.
    SlotInUse {
        slot: u8,
    },
    /// `load` or `take` of an empty slot.
    SlotEmpty {
        slot: u8,
    },
    /// A size of 0 or above the limit for its axis (0 = x, 1 = y, 2 = z).
    BadSize {
        axis: u8,
        size: u32,
        limit: u32,
    },
    /// A size instruction no generator reads before the next one or the end.
    DeadSize,
    /// A value of more bytes than `usize` or `u64` can count.
    Overflow,
    TooManyBytes {
        needed: u64,
        limit: u64,
    },
    OutOfFuel {
        needed: u64,
        limit: u64,
    },
    TooManyOutputs {
        limit: u32,
    },
    /// A mesh operator declared a triangle bound above the limit (mesh operators clamp their
    /// bound to the limit, so this is an operator bug, reported rather than trusted).
    TooManyTriangles {
        bound: u32,
        limit: u32,
    },
    /// The program emits a different number of outputs than its header declares.
    OutputCount {
        declared: u32,
        found: u32,
    },
    /// Values left on the stack at the end.
    LeftOnStack {
        count: u32,
    },
    /// A slot still full at the end (the last use of a slot must be `take`).
    SlotLeftFull {
        slot: u8,
    },
}

impl core::fmt::Display for ValidateError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "byte {}: {}", self.offset, self.kind)
    }
}

/// What went wrong, without where (the graph compiler names the node instead of the byte).
impl core::fmt::Display for ValidateErrorKind {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        use crate::bytecode::Ordinal;
        use ValidateErrorKind as K;
        match *self {
            K::Decode(kind) => kind.fmt(f),
            K::ProgramTooLong { len, limit } => {
                write!(f, "program of {len} bytes exceeds the limit of {limit}")
            }
            K::StackUnderflow => write!(f, "an instruction takes more values than the stack holds"),
            K::StackOverflow { limit } => write!(f, "more than {limit} values on the stack"),
            K::WrongKind {
                input,
                expected,
                found,
            } => write!(
                f,
                "the {} input must be {}, but it is {}",
                Ordinal(u32::from(input) + 1),
                expected.text(),
                found.text()
            ),
            K::NotCompiled { opcode } => {
                let name = ops::by_opcode(opcode).map_or("", |d| d.name);
                if name.is_empty() {
                    write!(
                        f,
                        "operator {opcode:#04x} is not compiled into this runtime"
                    )
                } else {
                    write!(
                        f,
                        "operator {name} ({opcode:#04x}) is not compiled into this runtime \
                         (cargo feature op-{name})"
                    )
                }
            }
            K::Type(t) => type_error_text(t, f),
            K::SlotOutOfRange { slot, limit } => {
                write!(
                    f,
                    "slot {slot} is out of range (slots 0 to {})",
                    limit.saturating_sub(1)
                )
            }
            K::SlotInUse { slot } => write!(f, "store into slot {slot}, which is in use"),
            K::SlotEmpty { slot } => write!(f, "slot {slot} is empty"),
            K::BadSize { axis, size, limit } => write!(
                f,
                "size {size} along {} is outside 1 to {limit}",
                ["x", "y", "z"]
                    .get(usize::from(axis))
                    .copied()
                    .unwrap_or("an axis")
            ),
            K::DeadSize => write!(f, "a size instruction that no generator uses"),
            K::Overflow => write!(f, "a size computation overflows"),
            K::TooManyBytes { needed, limit } => write!(
                f,
                "needs {} of memory at its peak, over the limit of {}",
                Bytes(needed),
                Bytes(limit)
            ),
            K::OutOfFuel { needed, limit } => write!(
                f,
                "needs {needed} units of work (fuel), over the limit of {limit}"
            ),
            K::TooManyOutputs { limit } => write!(f, "more than {limit} outputs"),
            K::TooManyTriangles { bound, limit } => write!(
                f,
                "a mesh bound of {bound} triangles exceeds the limit of {limit}"
            ),
            K::OutputCount { declared, found } => write!(
                f,
                "the header declares {declared} outputs, the program emits {found}"
            ),
            K::LeftOnStack { count } => write!(f, "{count} values left on the stack at the end"),
            K::SlotLeftFull { slot } => write!(f, "slot {slot} still full at the end"),
        }
    }
}

/// A byte count: exact below 1 MiB, else in MiB to a tenth, with the exact count.
struct Bytes(u64);

impl core::fmt::Display for Bytes {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        if self.0 < 1 << 20 {
            write!(f, "{} bytes", self.0)
        } else {
            let mib = self.0 as f64 / f64::from(1u32 << 20);
            write!(f, "{mib:.1} MiB ({} bytes)", self.0)
        }
    }
}

/// An operator's refusal in words (`TypeError` lives with the operator list; its text here).
fn type_error_text(t: TypeError, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
    use crate::bytecode::Ordinal;
    let input = |i: u8| Ordinal(u32::from(i) + 1);
    match t {
        TypeError::NoSize => write!(f, "a generator runs before any size instruction"),
        TypeError::MissingInput { input: i } => write!(f, "the {} input is missing", input(i)),
        TypeError::GridMismatch { input: i } => write!(
            f,
            "the {} input's size differs from the first input's",
            input(i)
        ),
        TypeError::ChannelMismatch { input: i } => write!(
            f,
            "the {} input's channel count cannot be combined with the others'",
            input(i)
        ),
        TypeError::Dims {
            input: i,
            allowed,
            found,
        } => {
            if i == 255 {
                write!(f, "the size is {found}D, but this operator takes ")?;
            } else {
                write!(
                    f,
                    "the {} input is {found}D, but this operator takes ",
                    input(i)
                )?;
            }
            let dims: [u8; 3] = [1, 2, 3];
            let mut first = true;
            for d in dims.iter().filter(|d| allowed & (1 << (*d - 1)) != 0) {
                if !first {
                    f.write_str(" or ")?;
                }
                write!(f, "{d}D")?;
                first = false;
            }
            if first {
                f.write_str("no fields")?;
            }
            Ok(())
        }
        TypeError::NotSquare => write!(f, "a cube map needs a square size"),
        TypeError::KernelDims { kernel, input: d } => {
            write!(f, "the kernel is {kernel}D, but its input is {d}D")
        }
        TypeError::Overflow => write!(f, "a size computation overflows"),
        TypeError::TooMany { what, found, limit } => write!(
            f,
            "{found} {}, more than the limit of {limit}",
            match what {
                Counted::Objects => "objects",
                Counted::CameraKeys => "camera keys",
                Counted::TextChars => "caption characters",
                Counted::Seconds => "seconds",
                Counted::Points => "simulated points",
                Counted::SimSteps => "simulation steps (points × steps)",
            }
        ),
        TypeError::NotCompiled => write!(f, "the operator is not compiled into this runtime"),
    }
}

#[cfg(feature = "std")]
impl std::error::Error for ValidateError {}

impl From<DecodeError> for ValidateError {
    fn from(e: DecodeError) -> Self {
        ValidateError {
            offset: e.offset,
            kind: ValidateErrorKind::Decode(e.kind),
        }
    }
}

/// A program that passed validation: the only thing [`crate::Executor`] runs.
#[derive(Clone, Debug)]
pub struct ValidatedProgram {
    program: Program,
    /// The inferred output type of each `Op`, `Load` and `Take` instruction.
    types: Vec<Option<ValueType>>,
    outputs: Vec<ValueType>,
    peak_bytes: u64,
    /// The most per-thread scratch of any operator: each thread past the first adds at most this.
    per_thread_bytes: u64,
    /// The limit `peak_bytes` was checked against.
    max_bytes: u64,
    /// The deepest the stack gets.
    stack_depth: u32,
    fuel: u64,
}

impl ValidatedProgram {
    pub fn program(&self) -> &Program {
        &self.program
    }

    /// The type of each output, in order.
    pub fn outputs(&self) -> &[ValueType] {
        &self.outputs
    }

    /// The type the instruction at `index` produces, if it produces one.
    pub fn instr_type(&self, index: usize) -> Option<ValueType> {
        self.types.get(index).copied().flatten()
    }

    /// Peak bytes the executor holds while running the program on one thread, as validated
    /// against [`Limits::max_bytes`]: every live value (outputs are kept to the end; a value in a
    /// slot and on the stack is one buffer), the running operator's scratch, and the freed
    /// buffers the executor's pool may keep (bounded by the largest [`Pool::CAPACITY`] values
    /// freed so far). Besides these the executor holds a few kilobytes of bookkeeping.
    ///
    /// [`Pool::CAPACITY`]: crate::exec::Pool::CAPACITY
    pub fn peak_bytes(&self) -> u64 {
        self.peak_bytes
    }

    /// [`ValidatedProgram::peak_bytes`] for a run on `threads` threads: each thread past the
    /// first adds at most the largest per-thread scratch of any operator.
    pub fn peak_bytes_at(&self, threads: usize) -> u64 {
        let extra = threads.saturating_sub(1) as u64;
        self.peak_bytes
            .saturating_add(extra.saturating_mul(self.per_thread_bytes))
    }

    /// The most threads, up to `threads`, on which the program stays within the memory limit it
    /// was validated against (at least 1: the one-thread peak was checked).
    pub fn threads_within_limit(&self, threads: usize) -> usize {
        let threads = threads.max(1);
        if self.per_thread_bytes == 0 {
            return threads;
        }
        let spare = self.max_bytes.saturating_sub(self.peak_bytes) / self.per_thread_bytes;
        threads.min(usize::try_from(spare.saturating_add(1)).unwrap_or(usize::MAX))
    }

    /// The deepest the stack gets while the program runs.
    pub fn stack_depth(&self) -> u32 {
        self.stack_depth
    }

    pub fn fuel(&self) -> u64 {
        self.fuel
    }
}

/// A value in the simulation: an id shared by its stack and slot references.
#[derive(Clone, Copy, Debug)]
struct Sim {
    id: usize,
    ty: ValueType,
}

impl Program {
    /// Decodes and validates in one step.
    pub fn load(bytes: &[u8], limits: &Limits) -> Result<ValidatedProgram, ValidateError> {
        if bytes.len() as u64 > u64::from(limits.max_program_bytes) {
            let len = u32::try_from(bytes.len()).unwrap_or(u32::MAX);
            return Err(ValidateError {
                offset: 0,
                kind: ValidateErrorKind::ProgramTooLong {
                    len,
                    limit: limits.max_program_bytes,
                },
            });
        }
        Program::decode(bytes)?.validate(limits)
    }

    /// Checks the program against `limits` without allocating any field.
    pub fn validate(self, limits: &Limits) -> Result<ValidatedProgram, ValidateError> {
        use ValidateErrorKind as K;
        if self.len > limits.max_program_bytes {
            return Err(ValidateError {
                offset: 0,
                kind: K::ProgramTooLong {
                    len: self.len,
                    limit: limits.max_program_bytes,
                },
            });
        }
        let max_slots = limits.max_slots.min(256);
        let mut stack: Vec<Sim> = Vec::new();
        let mut slots: Vec<Option<Sim>> = vec![None; max_slots as usize];
        // Reference counts and sizes of live values, by id, and what each value keeps alive.
        let mut refs: Vec<(u32, u64)> = Vec::new();
        let mut holds = Holds::default();
        let mut pooled: Vec<bool> = Vec::new();
        let mut live: u64 = 0;
        let mut peak: u64 = 0;
        let mut per_thread: u64 = 0;
        let mut pool = PoolBound::default();
        let mut stack_depth = 0usize;
        let mut fuel: u64 = 0;
        let mut size: Option<Shape> = None;
        let mut size_unused_at: Option<u32> = None;
        let mut outputs = Vec::new();
        let mut types = Vec::with_capacity(self.instrs.len());

        for (index, instr) in self.instrs.iter().enumerate() {
            let offset = self.offsets[index];
            let fail = |kind| ValidateError { offset, kind };
            let mut produced = None;
            match *instr {
                Instr::Size { dims, size: s } => {
                    if size_unused_at.is_some() {
                        return Err(fail(K::DeadSize));
                    }
                    let caps = [limits.max_width, limits.max_height, limits.max_depth];
                    for axis in 0..usize::from(dims) {
                        if s[axis] == 0 || s[axis] > caps[axis] {
                            return Err(fail(K::BadSize {
                                axis: axis as u8,
                                size: s[axis],
                                limit: caps[axis],
                            }));
                        }
                    }
                    size = Some(Shape::new(dims, s, 1));
                    size_unused_at = Some(offset);
                }
                Instr::Op { op, present, .. } => {
                    let Some(def) = ops::OPS.get(usize::from(op)) else {
                        return Err(fail(K::Decode(
                            crate::bytecode::DecodeErrorKind::UnknownOpcode(op),
                        )));
                    };
                    if !ops::compiled(def.opcode) {
                        return Err(fail(K::NotCompiled { opcode: def.opcode }));
                    }
                    // Which declared inputs are on the stack, in order (the last one on top).
                    let (here, wanted) = def.present_inputs(present);
                    let mut inputs: [Option<ValueType>; 8] = [None; 8];
                    if stack.len() < wanted {
                        return Err(fail(K::StackUnderflow));
                    }
                    // The inputs are the top `wanted` values; they leave the stack once the
                    // output is accounted for.
                    let base = stack.len() - wanted;
                    let mut popped = stack[base..].iter();
                    for (i, input) in def.inputs.iter().enumerate() {
                        if here[i] {
                            let Some(v) = popped.next() else {
                                return Err(fail(K::StackUnderflow));
                            };
                            if v.ty.kind != input.kind {
                                return Err(fail(K::WrongKind {
                                    input: i as u8,
                                    expected: input.kind,
                                    found: v.ty.kind,
                                }));
                            }
                            inputs[i] = Some(v.ty);
                        }
                    }
                    if def.sized {
                        size_unused_at = None;
                    }
                    let ctx = InferCtx {
                        size,
                        max_triangles: limits.max_triangles,
                        limits,
                        inputs: &inputs[..def.inputs.len()],
                        params: self.params(instr),
                    };
                    let inferred = (def.infer)(&ctx).map_err(|t| fail(K::Type(t)))?;
                    let ty = inferred.ty;
                    check_type(&ty, limits).map_err(fail)?;
                    let out_bytes = ty.bytes().ok_or(fail(K::Overflow))?;
                    // Fuel counts output samples; for a mesh, its source grid is in the work.
                    let samples = if ty.kind == Kind::Mesh || ty.kind.is_scene_part() {
                        1
                    } else {
                        ty.shape.samples().ok_or(fail(K::Overflow))?
                    };
                    // While the operator runs, its inputs, its output, its scratch and the buffers
                    // the pool keeps are all alive.
                    let during = live
                        .checked_add(out_bytes)
                        .and_then(|b| b.checked_add(inferred.scratch_bytes))
                        .and_then(|b| b.checked_add(pool.bytes()))
                        .ok_or(fail(K::Overflow))?;
                    peak = peak.max(during);
                    per_thread = per_thread.max(inferred.scratch_per_thread);
                    if peak > limits.max_bytes {
                        return Err(fail(K::TooManyBytes {
                            needed: peak,
                            limit: limits.max_bytes,
                        }));
                    }
                    let work = samples
                        .checked_mul(inferred.work_per_sample.max(1))
                        .ok_or(fail(K::Overflow))?;
                    fuel = fuel.checked_add(work).ok_or(fail(K::Overflow))?;
                    if fuel > limits.max_fuel {
                        return Err(fail(K::OutOfFuel {
                            needed: fuel,
                            limit: limits.max_fuel,
                        }));
                    }
                    refs.push((1, out_bytes));
                    // The executor hands the buffer of a field it frees to its pool (not a mesh's
                    // or a scene part's).
                    pooled.push(ty.kind != Kind::Mesh && !ty.kind.is_scene_part());
                    // (Now `live + pool` is at most `during − scratch`: the freed inputs moved
                    // from `live` to the pool, so the peak needs no second check here.)
                    live += out_bytes;
                    let holder = refs.len() - 1;
                    let scene_part = SCENE_PARTS && ty.kind.is_scene_part();
                    for v in stack.drain(base..) {
                        if scene_part {
                            // A scene part keeps its inputs (meshes, textures): they stay live
                            // as long as it does, and are released with it.
                            holds.keep(holder, core::iter::once(v.id));
                        } else {
                            release(&mut refs, &holds, &mut live, v.id, |id, bytes| {
                                if pooled[id] {
                                    pool.freed(bytes);
                                }
                            });
                        }
                    }
                    push(
                        &mut stack,
                        Sim {
                            id: refs.len() - 1,
                            ty,
                        },
                        limits,
                    )
                    .map_err(fail)?;
                    produced = Some(ty);
                }
                Instr::Output => {
                    let v = stack.pop().ok_or(fail(K::StackUnderflow))?;
                    if outputs.len() as u32 >= limits.max_outputs {
                        return Err(fail(K::TooManyOutputs {
                            limit: limits.max_outputs,
                        }));
                    }
                    // The executor keeps every output to the end: its bytes stay live (and a
                    // slot that still holds it shares the buffer, counted once).
                    outputs.push(v.ty);
                }
                Instr::Store(s) => {
                    let slot = slots
                        .get_mut(usize::from(s))
                        .ok_or(fail(K::SlotOutOfRange {
                            slot: s,
                            limit: max_slots,
                        }))?;
                    if slot.is_some() {
                        return Err(fail(K::SlotInUse { slot: s }));
                    }
                    let top = *stack.last().ok_or(fail(K::StackUnderflow))?;
                    refs[top.id].0 += 1;
                    *slot = Some(top);
                }
                Instr::Load(s) | Instr::Take(s) => {
                    let slot = slots
                        .get_mut(usize::from(s))
                        .ok_or(fail(K::SlotOutOfRange {
                            slot: s,
                            limit: max_slots,
                        }))?;
                    let v = slot.ok_or(fail(K::SlotEmpty { slot: s }))?;
                    if matches!(instr, Instr::Take(_)) {
                        *slot = None;
                    } else {
                        refs[v.id].0 += 1;
                    }
                    push(&mut stack, v, limits).map_err(fail)?;
                    produced = Some(v.ty);
                }
            }
            types.push(produced);
            stack_depth = stack_depth.max(stack.len());
        }

        let end = |kind| ValidateError {
            offset: self.len,
            kind,
        };
        if let Some(at) = size_unused_at {
            return Err(ValidateError {
                offset: at,
                kind: K::DeadSize,
            });
        }
        if !stack.is_empty() {
            return Err(end(K::LeftOnStack {
                count: stack.len() as u32,
            }));
        }
        if let Some(s) = slots.iter().position(Option::is_some) {
            return Err(end(K::SlotLeftFull { slot: s as u8 }));
        }
        // The run returns one owned value per output: a value output several times (or by a
        // slot and the stack) is copied once per further output at the end.
        let returned = outputs
            .iter()
            .try_fold(0u64, |sum, t| sum.checked_add(t.bytes()?))
            .ok_or(end(K::Overflow))?;
        peak = peak.max(returned);
        if peak > limits.max_bytes {
            return Err(end(K::TooManyBytes {
                needed: peak,
                limit: limits.max_bytes,
            }));
        }
        if outputs.len() as u32 != self.outputs {
            return Err(end(K::OutputCount {
                declared: self.outputs,
                found: outputs.len() as u32,
            }));
        }
        Ok(ValidatedProgram {
            program: self,
            types,
            outputs,
            peak_bytes: peak,
            per_thread_bytes: per_thread,
            max_bytes: limits.max_bytes,
            stack_depth: stack_depth as u32,
            fuel,
        })
    }
}

fn push(stack: &mut Vec<Sim>, v: Sim, limits: &Limits) -> Result<(), ValidateErrorKind> {
    if stack.len() as u32 >= limits.max_stack {
        return Err(ValidateErrorKind::StackOverflow {
            limit: limits.max_stack,
        });
    }
    stack.push(v);
    Ok(())
}

/// Which values each scene part keeps alive, by id.
#[derive(Default)]
struct Holds {
    /// `(holder, held)` pairs, sorted by holder because holders are created in id order.
    pairs: Vec<(usize, usize)>,
}

impl Holds {
    fn keep(&mut self, holder: usize, held: impl Iterator<Item = usize>) {
        self.pairs.extend(held.map(|h| (holder, h)));
    }

    fn held_by(&self, holder: usize) -> impl Iterator<Item = usize> + '_ {
        let start = self.pairs.partition_point(|(h, _)| *h < holder);
        self.pairs[start..]
            .iter()
            .take_while(move |(h, _)| *h == holder)
            .map(|(_, held)| *held)
    }
}

/// Drops one reference to value `id`; a value with none left is no longer live, and neither is
/// what it kept (iteratively, so deep nesting cannot overflow the stack). `freed` sees the id and
/// size of every value whose bytes this frees.
fn release(
    refs: &mut [(u32, u64)],
    holds: &Holds,
    live: &mut u64,
    id: usize,
    mut freed: impl FnMut(usize, u64),
) {
    let mut pending = vec![id];
    while let Some(id) = pending.pop() {
        let r = &mut refs[id];
        r.0 -= 1;
        if r.0 == 0 {
            *live -= r.1;
            freed(id, r.1);
            if SCENE_PARTS {
                pending.extend(holds.held_by(id));
            }
        }
    }
}

/// What the executor's buffer pool may hold: it keeps at most [`Pool::CAPACITY`] freed field
/// buffers, each the buffer of a value freed earlier and reused only by an allocation of exactly
/// its size, so the largest `CAPACITY` values freed so far bound it.
///
/// [`Pool::CAPACITY`]: crate::exec::Pool::CAPACITY
#[derive(Default)]
struct PoolBound {
    largest: [u64; crate::exec::Pool::CAPACITY],
}

impl PoolBound {
    fn freed(&mut self, bytes: u64) {
        // `largest` is kept in descending order.
        if let Some(i) = self.largest.iter().position(|&b| bytes > b) {
            self.largest[i..].rotate_right(1);
            self.largest[i] = bytes;
        }
    }

    fn bytes(&self) -> u64 {
        self.largest.iter().fold(0u64, |a, &b| a.saturating_add(b))
    }
}

/// Every axis within its limit (a mesh within its triangle bound) and the byte count
/// representable on this machine.
fn check_type(ty: &ValueType, limits: &Limits) -> Result<(), ValidateErrorKind> {
    if SCENE_PARTS && ty.kind.is_scene_part() {
        // Operators bound their parts' counts against the limits in `infer`.
        ty.bytes().ok_or(ValidateErrorKind::Overflow)?;
        return Ok(());
    }
    if MESHES && ty.kind == Kind::Mesh {
        if ty.max_triangles() > limits.max_triangles {
            return Err(ValidateErrorKind::TooManyTriangles {
                bound: ty.max_triangles(),
                limit: limits.max_triangles,
            });
        }
        let bytes = ty.bytes().ok_or(ValidateErrorKind::Overflow)?;
        usize::try_from(bytes).map_err(|_| ValidateErrorKind::Overflow)?;
        return Ok(());
    }
    let shape = &ty.shape;
    let caps = [limits.max_width, limits.max_height, limits.max_depth];
    for axis in 0..3 {
        let s = shape.size[axis];
        // Cube maps are n × n × 6: their third axis is the face index, not a depth.
        let cap = if axis == 2 && s == 6 {
            caps[axis].max(6)
        } else {
            caps[axis]
        };
        if s == 0 || s > cap {
            return Err(ValidateErrorKind::BadSize {
                axis: axis as u8,
                size: s,
                limit: cap,
            });
        }
    }
    let bytes = shape.bytes().ok_or(ValidateErrorKind::Overflow)?;
    usize::try_from(bytes).map_err(|_| ValidateErrorKind::Overflow)?;
    Ok(())
}
