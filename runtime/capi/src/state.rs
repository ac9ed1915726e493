//! The safe core of the C interface: the handle tables behind one lock, and what each function
//! of the content API does once its pointers have been checked and turned into Rust values
//! (`ffi/` does that; `intro.rs` is the scene half's core).
//!
//! A run holds the lock only to look its program up and to store its outputs, so runs on
//! several C threads proceed side by side; a program freed while it runs lives until the run
//! ends (it is shared).

use std::sync::{Arc, Mutex, MutexGuard};

use grotto_runtime::scene::Intro;
use grotto_runtime::{
    ExecError, ExecErrorKind, Executor, Limits, Program, SceneError, ValidateError,
    ValidateErrorKind, ValidatedProgram, Value,
};

use crate::handles::Table;
use crate::intro::Bound;
use crate::types::*;

/// What an index names, for messages.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Item {
    Output,
    Resource,
    Material,
}

impl Item {
    fn name(self) -> &'static str {
        match self {
            Item::Output => "output",
            Item::Resource => "resource",
            Item::Material => "material",
        }
    }
}

/// Why a function failed; [`Failure::code`] is the status it returns.
#[derive(Clone, Copy, Debug)]
pub enum Failure {
    /// This pointer argument is NULL.
    Null(&'static str),
    /// This handle argument is not live.
    Handle(&'static str),
    Index {
        what: Item,
        index: u32,
        count: usize,
    },
    /// The output (or resource) is `found`, not what the function reads.
    Kind {
        what: Item,
        index: u32,
        found: u32,
    },
    Buffer {
        needed: usize,
        capacity: usize,
    },
    Threads(u32),
    /// A length C can pass but no slice can have (above `isize::MAX` bytes).
    Length(usize),
    /// A time that is NaN.
    Time,
    /// An aspect ratio that is not a finite positive number.
    Aspect(f32),
    Validate(ValidateError),
    Exec(ExecError),
    /// The outputs cannot be played.
    Scene(SceneError),
    /// The frame was made for another intro.
    Mismatch,
    /// The handle table could not grow.
    Handles,
}

impl Failure {
    pub fn code(&self) -> grotto_status {
        match self {
            Failure::Null(_) => GROTTO_ERR_NULL,
            Failure::Handle(_) => GROTTO_ERR_HANDLE,
            Failure::Index { .. } => GROTTO_ERR_INDEX,
            Failure::Kind { .. } => GROTTO_ERR_KIND,
            Failure::Buffer { .. } => GROTTO_ERR_BUFFER,
            Failure::Threads(_) | Failure::Length(_) | Failure::Time | Failure::Aspect(_) => {
                GROTTO_ERR_ARGUMENT
            }
            Failure::Validate(e) => match e.kind {
                ValidateErrorKind::Decode(_) => GROTTO_ERR_DECODE,
                ValidateErrorKind::NotCompiled { .. } => GROTTO_ERR_NOT_COMPILED,
                _ => GROTTO_ERR_INVALID,
            },
            Failure::Exec(e) => match e.kind {
                ExecErrorKind::OutOfMemory => GROTTO_ERR_MEMORY,
                _ => GROTTO_ERR_RUN,
            },
            Failure::Scene(SceneError::NoTimeline) => GROTTO_ERR_NO_SCENE,
            Failure::Scene(SceneError::OutOfMemory) => GROTTO_ERR_MEMORY,
            Failure::Mismatch => GROTTO_ERR_MISMATCH,
            Failure::Handles => GROTTO_ERR_MEMORY,
        }
    }

    /// The byte offset in the program the failure concerns, or [`GROTTO_NO_OFFSET`].
    pub fn offset(&self) -> u32 {
        match self {
            Failure::Validate(e) => e.offset,
            Failure::Exec(e) => e.offset,
            _ => GROTTO_NO_OFFSET,
        }
    }
}

impl core::fmt::Display for Failure {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Failure::Null(what) => write!(f, "{what} is NULL"),
            Failure::Handle(what) => {
                write!(f, "{what} is not a live handle (freed, or never made)")
            }
            Failure::Index { what, index, count } => {
                let what = what.name();
                write!(f, "{what} {index} does not exist ({count} {what}s)")
            }
            Failure::Kind { what, index, found } => {
                let kind = match *found {
                    GROTTO_KIND_MESH => "a mesh",
                    GROTTO_KIND_CUBE => "a cube map",
                    GROTTO_KIND_SCENE => "a scene part",
                    _ => "a field",
                };
                write!(f, "{} {index} is {kind}", what.name())
            }
            Failure::Buffer { needed, capacity } => {
                write!(f, "the buffer holds {capacity} elements, {needed} needed")
            }
            Failure::Threads(n) => {
                write!(f, "threads is {n}, must be 1 to {GROTTO_MAX_THREADS}")
            }
            Failure::Length(n) => write!(f, "length {n} is too large"),
            Failure::Time => write!(f, "the time is NaN (the frame is left as it was)"),
            Failure::Aspect(a) => write!(f, "aspect ratio {a} is not a positive finite number"),
            Failure::Validate(e) => write!(f, "{e}"),
            Failure::Exec(e) => write!(f, "{e}"),
            Failure::Scene(e) => write!(f, "{e}"),
            Failure::Mismatch => write!(f, "the frame was made for another intro"),
            Failure::Handles => write!(f, "out of memory for handles"),
        }
    }
}

pub(crate) struct State {
    programs: Table<Arc<ValidatedProgram>>,
    outputs: Table<Vec<Value>>,
    pub(crate) intros: Table<Shared<Intro>>,
    pub(crate) frames: Table<Shared<Bound>>,
}

static STATE: Mutex<State> = Mutex::new(State {
    programs: Table::new(1),
    outputs: Table::new(2),
    intros: Table::new(3),
    frames: Table::new(4),
});

/// A value several C threads may use: looked up under the table lock, used under its own.
pub(crate) type Shared<T> = Arc<Mutex<T>>;

/// Locks `m`. Nothing panics while holding a lock; if something did, the value is still whole.
pub(crate) fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

pub(crate) fn state() -> MutexGuard<'static, State> {
    lock(&STATE)
}

pub fn load(bytes: &[u8], limits: &Limits) -> Result<grotto_program, Failure> {
    let program = Program::load(bytes, limits).map_err(Failure::Validate)?;
    state()
        .programs
        .insert(Arc::new(program))
        .map_err(|_| Failure::Handles)
}

fn program(handle: grotto_program) -> Result<Arc<ValidatedProgram>, Failure> {
    state()
        .programs
        .get(handle)
        .cloned()
        .ok_or(Failure::Handle("program"))
}

pub fn free_program(handle: grotto_program) -> Result<(), Failure> {
    let program = state().programs.remove(handle);
    // Dropped outside the lock.
    program.map(drop).ok_or(Failure::Handle("program"))
}

pub fn program_output_count(handle: grotto_program) -> Result<u32, Failure> {
    Ok(program(handle)?.outputs().len() as u32)
}

pub fn program_output_info(
    handle: grotto_program,
    index: u32,
) -> Result<grotto_output_info, Failure> {
    let program = program(handle)?;
    let types = program.outputs();
    let ty = types.get(index as usize).ok_or(Failure::Index {
        what: Item::Output,
        index,
        count: types.len(),
    })?;
    Ok(grotto_output_info::of_type(ty))
}

pub fn run(handle: grotto_program, threads: u32) -> Result<grotto_outputs, Failure> {
    if threads == 0 || threads > GROTTO_MAX_THREADS {
        return Err(Failure::Threads(threads));
    }
    let program = program(handle)?;
    let values = Executor::with_threads(threads as usize)
        .run(&program)
        .map_err(Failure::Exec)?;
    state().outputs.insert(values).map_err(|_| Failure::Handles)
}

pub fn free_outputs(handle: grotto_outputs) -> Result<(), Failure> {
    let values = state().outputs.remove(handle);
    values.map(drop).ok_or(Failure::Handle("outputs"))
}

/// Calls `f` with output `index` of `handle`, under the lock.
pub fn with_output<R>(
    handle: grotto_outputs,
    index: u32,
    f: impl FnOnce(&Value) -> Result<R, Failure>,
) -> Result<R, Failure> {
    let state = state();
    let values = state
        .outputs
        .get(handle)
        .ok_or(Failure::Handle("outputs"))?;
    let value = values.get(index as usize).ok_or(Failure::Index {
        what: Item::Output,
        index,
        count: values.len(),
    })?;
    f(value)
}

/// Calls `f` with every output of `handle`, under the lock.
pub fn with_outputs<R>(
    handle: grotto_outputs,
    f: impl FnOnce(&[Value]) -> Result<R, Failure>,
) -> Result<R, Failure> {
    let state = state();
    let values = state
        .outputs
        .get(handle)
        .ok_or(Failure::Handle("outputs"))?;
    f(values)
}

pub fn output_count(handle: grotto_outputs) -> Result<u32, Failure> {
    let state = state();
    let values = state
        .outputs
        .get(handle)
        .ok_or(Failure::Handle("outputs"))?;
    Ok(values.len() as u32)
}

/// Which array of an output a copy reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Array {
    /// A field's or cube map's samples, channels interleaved.
    Samples,
    Positions,
    Normals,
    Uvs,
    Indices,
}

/// The array `which` of `value` (output or resource `index`), as the 4-byte elements C
/// receives (floats, or `u32` indices).
pub fn array(value: &Value, what: Item, index: u32, which: Array) -> Result<Elements<'_>, Failure> {
    let kind = grotto_output_info::of_value(value).kind;
    let wrong = Failure::Kind {
        what,
        index,
        found: kind,
    };
    match (which, value.field(), value.mesh()) {
        (Array::Samples, Some(f), _) => Ok(Elements::F32(f.data())),
        (Array::Positions, _, Some(m)) => Ok(Elements::F32x3(&m.positions)),
        (Array::Normals, _, Some(m)) => Ok(Elements::F32x3(&m.normals)),
        (Array::Uvs, _, Some(m)) => Ok(Elements::F32x2(&m.uvs)),
        (Array::Indices, _, Some(m)) => Ok(Elements::U32(&m.indices)),
        _ => Err(wrong),
    }
}

/// A borrowed array of 4-byte elements.
#[derive(Clone, Copy, Debug)]
pub enum Elements<'a> {
    F32(&'a [f32]),
    F32x2(&'a [[f32; 2]]),
    F32x3(&'a [[f32; 3]]),
    U32(&'a [u32]),
}

impl Elements<'_> {
    /// Number of 4-byte elements.
    pub fn len(&self) -> usize {
        self.bytes() / 4
    }

    /// Size in bytes.
    pub fn bytes(&self) -> usize {
        match self {
            Elements::F32(s) => size_of_val(*s),
            Elements::F32x2(s) => size_of_val(*s),
            Elements::F32x3(s) => size_of_val(*s),
            Elements::U32(s) => size_of_val(*s),
        }
    }

    /// The first byte.
    pub fn as_ptr(&self) -> *const u8 {
        match self {
            Elements::F32(s) => s.as_ptr().cast(),
            Elements::F32x2(s) => s.as_ptr().cast(),
            Elements::F32x3(s) => s.as_ptr().cast(),
            Elements::U32(s) => s.as_ptr().cast(),
        }
    }
}
