//! The shape of an operator declaration, and what an operator's functions receive.

use alloc::sync::Arc;

use crate::codec::Codec;
use crate::exec::{ExecError, ExecErrorKind};
use crate::field::{Field, Kind, Mesh, Shape, Value, ValueType};
use crate::par::{Cancelled, Par};

/// Where an operator sits in the editor's add-node menu.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Category {
    /// Noise, distance fields and constants: no inputs, sized by the size register.
    Generator,
    /// Convolutions (T2).
    Filter,
    /// Local transforms and normal maps (T3, T5).
    Warp,
    /// Per-sample colour and value operators (T1, T4 utilities).
    Color,
    /// Operators of two or more inputs (T4).
    Combine,
    /// Procedural sky elements for cube maps (S2).
    Sky,
    /// Volumes and the operators that make meshes of them and of height maps (G1–G8).
    Geometry,
    /// How surfaces are shaded: triplanar textures, the cave, terrain colouring, water (S1, S6).
    Material,
    /// Objects, cameras, captions, scenes and the timeline (S7–S9).
    Scene,
}

/// One input pin.
#[derive(Clone, Copy, Debug)]
pub struct InputDef {
    pub name: &'static str,
    pub kind: Kind,
    /// Optional inputs cost a presence byte in the bytecode (bit `k` = the `k`-th optional input).
    pub optional: bool,
}

/// The value a parameter has when the user has not touched it.
#[derive(Clone, Copy, Debug)]
pub enum ParamDefault {
    /// A scalar (for integers, enums and seeds too).
    Num(f32),
    /// A colour, as stored bytes.
    Rgba([u8; 4]),
    /// Gradient stops: position, r, g, b, a as stored bytes.
    Stops(&'static [[u8; 5]]),
    /// A kernel: `dims`, taps per axis, and `taps^dims` weights (x fastest).
    Kernel {
        dims: u8,
        taps: u8,
        weights: &'static [f32],
    },
    /// Camera key points `[time, position (3), view (3), up (3), fov]`.
    Keys(&'static [[f32; 11]]),
    /// A string of the font's characters.
    Text(&'static str),
}

/// One parameter: how it is stored, its range and default, and the text the editor shows.
#[derive(Clone, Copy, Debug)]
pub struct ParamDef {
    /// Stable key in project files (and the disassembly).
    pub name: &'static str,
    pub label: &'static str,
    pub codec: Codec,
    /// Range of the value (for kernels: of each weight). Out-of-range values are refused by the
    /// decoder for `U8`, `UVar` and `Small`; `Q8`/`Q16` cannot leave it.
    pub min: f32,
    pub max: f32,
    pub default: ParamDefault,
    /// Labels of an enum's values (empty without the `meta` feature).
    pub labels: &'static [&'static str],
}

/// One operator. Every operator of the runtime is one entry of [`crate::ops::OPS`].
#[derive(Clone, Copy)]
pub struct OpDef {
    /// Stable, append-only; never renumbered (checked against `tests/opcodes.txt`).
    pub opcode: u8,
    /// Stable key in project files and the disassembly.
    pub name: &'static str,
    pub label: &'static str,
    pub category: Category,
    /// One line for the editor's menu and tooltips.
    pub doc: &'static str,
    pub inputs: &'static [InputDef],
    pub output: Kind,
    pub params: &'static [ParamDef],
    /// Whether the operator reads the size register (generators).
    pub sized: bool,
    /// The output type from the input types and parameters, and the work it costs.
    pub infer: fn(&InferCtx<'_>) -> Result<Inferred, TypeError>,
    /// Computes the output. Only called on validated programs, with inputs of the inferred types.
    pub run: fn(&mut OpCtx<'_>) -> Result<Value, ExecError>,
}

impl core::fmt::Debug for OpDef {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("OpDef")
            .field("opcode", &self.opcode)
            .field("name", &self.name)
            .finish()
    }
}

impl OpDef {
    /// Number of optional inputs (and so whether a presence byte is encoded).
    pub fn optional_inputs(&self) -> usize {
        self.inputs.iter().filter(|i| i.optional).count()
    }

    /// Which declared inputs are present for a presence byte (bit `k` = the `k`-th optional
    /// input), and how many values that takes off the stack. Operators have at most 8 inputs.
    pub fn present_inputs(&self, mask: u8) -> ([bool; 8], usize) {
        let mut here = [false; 8];
        let mut optional = 0;
        let mut count = 0;
        for (i, input) in self.inputs.iter().enumerate().take(8) {
            here[i] = !input.optional || {
                optional += 1;
                mask >> (optional - 1) & 1 == 1
            };
            count += usize::from(here[i]);
        }
        (here, count)
    }
}

/// What `infer` sees: the size register, the input types (`None` for an absent optional input)
/// and the decoded parameter lanes.
#[derive(Clone, Copy, Debug)]
pub struct InferCtx<'a> {
    pub size: Option<Shape>,
    /// The most triangles a mesh may have ([`crate::Limits::max_triangles`]); mesh operators
    /// bound their output type by it.
    pub max_triangles: u32,
    /// Every limit the program is validated against (scene operators bound their counts by it).
    pub limits: &'a crate::validate::Limits,
    pub inputs: &'a [Option<ValueType>],
    pub params: &'a [f32],
}

impl InferCtx<'_> {
    /// The type of input `i`; only valid for required inputs, which validation guarantees.
    pub fn input(&self, i: usize) -> Result<ValueType, TypeError> {
        self.inputs
            .get(i)
            .copied()
            .flatten()
            .ok_or(TypeError::MissingInput { input: i as u8 })
    }

    /// The size register, for generators.
    pub fn size(&self) -> Result<Shape, TypeError> {
        self.size.ok_or(TypeError::NoSize)
    }
}

/// The output type of an operator and what computing it costs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Inferred {
    pub ty: ValueType,
    /// Fuel per output sample (a rough count of inner-loop steps).
    pub work_per_sample: u64,
    /// Temporary bytes the operator needs besides its inputs and output, whatever the thread
    /// count.
    pub scratch_bytes: u64,
    /// Temporary bytes each thread computing a part of the output holds on top of
    /// `scratch_bytes` (the first thread's share is in `scratch_bytes`).
    pub scratch_per_thread: u64,
}

impl Inferred {
    pub fn new(ty: ValueType, work_per_sample: u64) -> Self {
        Inferred {
            ty,
            work_per_sample,
            scratch_bytes: 0,
            scratch_per_thread: 0,
        }
    }
}

/// Why an operator cannot take the inputs or parameters it was given.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TypeError {
    /// A generator ran before any size instruction.
    NoSize,
    /// A required input is absent (an operator with only optional inputs got none).
    MissingInput { input: u8 },
    /// Input `input` does not have the same axes and sizes as input 0.
    GridMismatch { input: u8 },
    /// Input `input` has a channel count this operator cannot combine with the others.
    ChannelMismatch { input: u8 },
    /// Input `input` (or the size register, `input = 255`) has a dimension count outside the
    /// operator's set (bit `d − 1` set = `d` dimensions allowed).
    Dims { input: u8, allowed: u8, found: u8 },
    /// A cube map needs a square 2D size.
    NotSquare,
    /// A kernel's dimension count differs from its input's.
    KernelDims { kernel: u8, input: u8 },
    /// A size computation overflowed.
    Overflow,
    /// A scene part would hold more than a limit allows ([`crate::Limits`]'s `max_objects`,
    /// `max_camera_keys`, `max_text_chars`, `max_seconds`, `max_points`, `max_sim_steps`).
    TooMany {
        what: Counted,
        found: u64,
        limit: u64,
    },
    /// The operator is not compiled into this build (its cargo feature `op-<name>` is off).
    NotCompiled,
}

/// What a [`TypeError::TooMany`] counted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Counted {
    Objects,
    CameraKeys,
    TextChars,
    /// Seconds of a scene list or timeline.
    Seconds,
    /// Simulated points of an objects value.
    Points,
    /// Simulated points × steps of a scene.
    SimSteps,
}

/// What an operator's `run` receives.
pub struct OpCtx<'a> {
    pub params: &'a [f32],
    /// One slot per declared input; `None` for absent optional inputs (or once taken).
    pub inputs: &'a mut [Option<Arc<Value>>],
    /// The type validation inferred for the output; `run` must return exactly this.
    pub out: ValueType,
    pub par: Par<'a>,
    /// Buffers freed by earlier operators, for outputs.
    pub pool: &'a crate::exec::Pool,
}

impl core::fmt::Debug for OpCtx<'_> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("OpCtx")
            .field("params", &self.params)
            .field("out", &self.out)
            .finish()
    }
}

impl OpCtx<'_> {
    /// Input `i` as a field (a cube map's faces as an `n × n × 6` field).
    pub fn field(&self, i: usize) -> &Field {
        match self.inputs[i].as_deref().and_then(Value::field) {
            Some(f) => f,
            None => unreachable!("validation guarantees input {i} is a field or cube map"),
        }
    }

    /// Input `i` if present.
    pub fn opt_field(&self, i: usize) -> Option<&Field> {
        self.inputs
            .get(i)
            .and_then(|v| v.as_deref())
            .and_then(Value::field)
    }

    /// Input `i` as a mesh.
    pub fn mesh(&self, i: usize) -> &Mesh {
        match self.inputs[i].as_deref().and_then(Value::mesh) {
            Some(m) => m,
            None => unreachable!("validation guarantees input {i} is a mesh"),
        }
    }

    /// Takes input `i` to write into: moved out when this is its last user, copied otherwise.
    pub fn take_field(&mut self, i: usize) -> Result<Field, ExecError> {
        let Some(arc) = self.inputs[i].take() else {
            unreachable!("validation guarantees input {i} is present")
        };
        match Arc::try_unwrap(arc) {
            Ok(Value::Field(f) | Value::Cube(f)) => Ok(f),
            Ok(_) => unreachable!("validation guarantees input {i} is a field"),
            Err(shared) => {
                let Some(src) = shared.field() else {
                    unreachable!("validation guarantees input {i} is a field")
                };
                let mut data = crate::field::try_zeroed(src.data().len()).map_err(|_| oom())?;
                data.copy_from_slice(src.data());
                Field::from_vec(src.shape(), data).ok_or_else(oom)
            }
        }
    }

    /// A zeroed field of the inferred output shape (a fresh allocation is zero already; only a
    /// reused buffer is cleared).
    pub fn alloc_out(&self) -> Result<Field, ExecError> {
        let shape = self.out.shape;
        match self.pool.take(values_of(shape)?) {
            Some(mut data) => {
                data.fill(0.0);
                Field::from_vec(shape, data).ok_or_else(oom)
            }
            None => Field::try_new(shape).map_err(|_| oom()),
        }
    }

    /// A new field of the inferred output shape whose rows are written by `kernel(row, values)`,
    /// in parallel as `rows` runs them. As with [`OpCtx::alloc_out_for_overwrite`], the kernel
    /// must write every value of its rows: what it finds there is unspecified (zeros, or a
    /// reused buffer's values).
    ///
    /// With `fast`, a fresh buffer is not zeroed up front: each block is cleared by the thread
    /// about to compute it, just before it does, so the clearing is shared by the threads and
    /// done in cache rather than as a serial pass over the whole field (for a 1024² RGBA output
    /// that pass was a quarter of a per-sample operator's time, and all of it on one thread).
    #[inline]
    pub fn fill_out_rows<F>(&self, kernel: F) -> Result<Field, ExecError>
    where
        F: Fn(usize, &mut [f32]) + Sync,
    {
        let row_len = self.out.shape.row_len();
        #[cfg(feature = "fast")]
        return self.fill_out_blocks(crate::par::rows_per_block(row_len), |first, block| {
            for (i, row) in block.chunks_exact_mut(row_len.max(1)).enumerate() {
                kernel(first + i, row);
            }
        });
        #[cfg(not(feature = "fast"))]
        {
            let mut out = self.alloc_out_for_overwrite()?;
            rows(&self.par, out.data_mut(), row_len, kernel)?;
            Ok(out)
        }
    }

    /// [`OpCtx::fill_out_rows`] for a kernel that computes blocks of `block_rows` rows,
    /// `kernel(first_row, values)`, as `blocks` runs them.
    #[inline]
    pub fn fill_out_blocks<F>(&self, block_rows: usize, kernel: F) -> Result<Field, ExecError>
    where
        F: Fn(usize, &mut [f32]) + Sync,
    {
        let shape = self.out.shape;
        match self.pool.take(values_of(shape)?) {
            Some(data) => {
                let mut out = Field::from_vec(shape, data).ok_or_else(oom)?;
                blocks(
                    &self.par,
                    out.data_mut(),
                    shape.row_len(),
                    block_rows,
                    kernel,
                )?;
                Ok(out)
            }
            None => new_field(&self.par, shape, block_rows, kernel),
        }
    }

    /// A new field of the inferred output shape whose rows are pushed front to back by
    /// `kernel(row, push)`, in parallel as `rows` runs them: the memory (fresh, or a reused
    /// buffer) is written once, by the kernel, rather than cleared first; values a kernel does
    /// not push are 0. For kernels that compute a chunk of values at a time anyway.
    #[cfg(feature = "fast")]
    pub fn push_out_rows<F>(&self, kernel: F) -> Result<Field, ExecError>
    where
        F: Fn(usize, &mut Push<'_, f32>) + Sync,
    {
        let shape = self.out.shape;
        let len = values_of(shape)?;
        let row_len = shape.row_len().max(1);
        let block_rows = crate::par::rows_per_block(row_len);
        let data = self.pool.take(len).unwrap_or_default();
        let data = fill_blocks(
            &self.par,
            data,
            len,
            row_len * block_rows,
            0.0,
            |i, block| {
                block.rows(row_len, |r, row| kernel(i * block_rows + r, row));
            },
        )?;
        Field::from_vec(shape, data).ok_or_else(oom)
    }

    /// A field of the inferred output shape whose contents are unspecified (a reused buffer):
    /// only for operators that write every value, so no stale value can reach the output.
    pub fn alloc_out_for_overwrite(&self) -> Result<Field, ExecError> {
        let shape = self.out.shape;
        match self.pool.take(values_of(shape)?) {
            Some(data) => Field::from_vec(shape, data).ok_or_else(oom),
            None => Field::try_new(shape).map_err(|_| oom()),
        }
    }

    /// Wraps a field as the value kind this operator outputs.
    pub fn wrap(&self, field: Field) -> Value {
        match self.out.kind {
            Kind::Cube => Value::Cube(field),
            _ => Value::Field(field),
        }
    }
}

/// An out-of-memory error (the executor fills in the offset).
pub fn oom() -> ExecError {
    ExecError {
        offset: 0,
        kind: ExecErrorKind::OutOfMemory,
    }
}

/// Reads parameter lanes in declaration order.
#[derive(Clone, Debug)]
pub struct Params<'a> {
    lanes: &'a [f32],
}

impl<'a> Params<'a> {
    pub fn new(lanes: &'a [f32]) -> Self {
        Params { lanes }
    }

    fn next(&mut self) -> f32 {
        let (first, rest) = self.lanes.split_first().unwrap_or((&0.0, &[]));
        self.lanes = rest;
        *first
    }

    pub fn f32(&mut self) -> f32 {
        self.next()
    }

    pub fn u32(&mut self) -> u32 {
        self.next() as u32
    }

    pub fn rgba(&mut self) -> [f32; 4] {
        [self.next(), self.next(), self.next(), self.next()]
    }

    /// Gradient stops: `[position, r, g, b, a]` each.
    pub fn stops(&mut self) -> &'a [f32] {
        let n = self.next() as usize;
        let (stops, rest) = self.lanes.split_at((n * 5).min(self.lanes.len()));
        self.lanes = rest;
        stops
    }

    /// Seconds (a `Time` parameter).
    pub fn seconds(&mut self) -> f32 {
        self.next()
    }

    /// Camera key points, [`crate::scene::Key::LANES`] lanes each.
    pub fn keys(&mut self) -> &'a [f32] {
        self.list(crate::scene::Key::LANES)
    }

    /// Glyph indices of a `Text` parameter, one lane each.
    pub fn text(&mut self) -> &'a [f32] {
        self.list(1)
    }

    /// A count lane followed by that many entries of `width` lanes.
    fn list(&mut self, width: usize) -> &'a [f32] {
        let n = self.next() as usize;
        let (items, rest) = self
            .lanes
            .split_at(n.saturating_mul(width).min(self.lanes.len()));
        self.lanes = rest;
        items
    }

    /// A kernel: `(dims, taps, weights)`.
    pub fn kernel(&mut self) -> (u8, u8, &'a [f32]) {
        let dims = self.next() as u8;
        let taps = self.next() as u8;
        let n = (taps as usize).pow(u32::from(dims));
        let (w, rest) = self.lanes.split_at(n.min(self.lanes.len()));
        self.lanes = rest;
        (dims, taps, w)
    }
}

/// A new field of `shape` whose blocks of `block_rows` rows are written by `kernel(first_row,
/// values)`, run as [`blocks`] runs them; the kernel must write every value. With `fast`, each
/// block is zeroed by the thread that computes it, just before it does (see
/// [`OpCtx::fill_out_rows`]); without it, the field is allocated zeroed.
#[inline]
pub fn new_field<F>(
    par: &Par<'_>,
    shape: Shape,
    block_rows: usize,
    kernel: F,
) -> Result<Field, ExecError>
where
    F: Fn(usize, &mut [f32]) + Sync,
{
    #[cfg(feature = "fast")]
    {
        let block_rows = block_rows.max(1);
        let block_len = shape.row_len().max(1).saturating_mul(block_rows);
        let data = new_vec(par, values_of(shape)?, block_len, 0.0, |i, block| {
            kernel(i * block_rows, block);
        })?;
        Field::from_vec(shape, data).ok_or_else(oom)
    }
    #[cfg(not(feature = "fast"))]
    {
        let mut out = Field::try_new(shape).map_err(|_| oom())?;
        blocks(par, out.data_mut(), shape.row_len(), block_rows, kernel)?;
        Ok(out)
    }
}

/// The number of values of a field of `shape`, or out of memory if it does not fit `usize`.
fn values_of(shape: Shape) -> Result<usize, ExecError> {
    usize::try_from(shape.values().ok_or_else(oom)?).map_err(|_| oom())
}

/// `len` new values in blocks of `block_len`, computed in parallel: block `i` (values
/// `i·block_len..`, the last one shorter) is filled with `zero` and then passed to
/// `kernel(i, block)`, on whichever thread computes it. So the clearing is shared by the threads
/// and done in cache just before the kernel writes, rather than as a serial pass over the whole
/// buffer first. Fails on out of memory or cancellation.
pub fn new_vec<T, F>(
    par: &Par<'_>,
    len: usize,
    block_len: usize,
    zero: T,
    kernel: F,
) -> Result<alloc::vec::Vec<T>, ExecError>
where
    T: Copy + Send + Sync,
    F: Fn(usize, &mut [T]) + Sync,
{
    #[cfg(feature = "fast")]
    return fill_blocks(
        par,
        alloc::vec::Vec::new(),
        len,
        block_len,
        zero,
        |i, block| {
            kernel(i, block.zeroed());
        },
    );
    // Without `fast`, the plain loop on this thread (the same blocks, so the same values, in
    // far less code than a parallel loop per value type).
    #[cfg(not(feature = "fast"))]
    {
        let mut data = alloc::vec::Vec::new();
        data.try_reserve_exact(len).map_err(|_| oom())?;
        data.resize(len, zero);
        for (i, block) in data.chunks_mut(block_len.max(1)).enumerate() {
            if par.is_cancelled() {
                return Err(Cancelled.into());
            }
            kernel(i, block);
        }
        Ok(data)
    }
}

/// A block of new values written front to back: what a kernel that produces its values in
/// order (a chunk at a time) writes through, so that the memory is written once, without being
/// cleared first. Values never pushed read as the block's `zero`, so no value is left
/// uninitialised whatever the kernel does.
#[cfg(feature = "fast")]
#[derive(Debug)]
pub struct Push<'a, T> {
    dst: &'a mut [core::mem::MaybeUninit<T>],
    at: usize,
    zero: T,
}

#[cfg(feature = "fast")]
impl<'a, T: Copy> Push<'a, T> {
    /// Appends `values` (those that fit).
    #[inline]
    pub fn push(&mut self, values: &[T]) {
        let free = self.dst.get_mut(self.at..).unwrap_or_default();
        let n = free.len().min(values.len());
        for (d, v) in free[..n].iter_mut().zip(values) {
            d.write(*v);
        }
        self.at += n;
    }

    /// Appends `count` groups of `C` values (those that fit), group `k` being `f(k)`: written
    /// straight into the block, for a kernel that computes one sample's channels at a time.
    #[inline]
    pub fn push_each<const C: usize>(&mut self, count: usize, mut f: impl FnMut(usize) -> [T; C]) {
        let free = self.dst.get_mut(self.at..).unwrap_or_default();
        let n = count.min(free.len() / C.max(1));
        for (k, d) in free[..n * C].chunks_exact_mut(C.max(1)).enumerate() {
            for (d, v) in d.iter_mut().zip(f(k)) {
                d.write(v);
            }
        }
        self.at += n * C;
    }

    /// Values the block holds.
    pub fn len(&self) -> usize {
        self.dst.len()
    }

    /// Whether the block holds no values.
    pub fn is_empty(&self) -> bool {
        self.dst.is_empty()
    }

    /// The rest of the block as rows of `row_len` values, each pushed by `f(r, row)` through a
    /// block of its own (so a row can neither spill into the next nor leave a gap).
    fn rows(&mut self, row_len: usize, mut f: impl FnMut(usize, &mut Push<'_, T>)) {
        let zero = self.zero;
        let rest = self.dst.get_mut(self.at..).unwrap_or_default();
        for (r, dst) in rest.chunks_mut(row_len.max(1)).enumerate() {
            let mut row = Push { dst, at: 0, zero };
            f(r, &mut row);
            row.zeroed();
        }
        self.at = self.dst.len();
    }

    /// The whole block, its unpushed values set to `zero`.
    #[allow(
        unsafe_code,
        reason = "a block of MaybeUninit viewed as initialised once every value is written"
    )]
    pub fn zeroed(&mut self) -> &mut [T] {
        for d in &mut self.dst[self.at..] {
            d.write(self.zero);
        }
        self.at = self.dst.len();
        // SAFETY: every element of `dst` is initialised: `0..at` by `push` (which advances
        // `at` only over values it wrote), the rest just above; `MaybeUninit<T>` has the
        // layout of `T`.
        unsafe { &mut *(core::ptr::from_mut(self.dst) as *mut [T]) }
    }
}

/// `len` values into `data`'s memory (its values are discarded, its capacity reused), in blocks
/// of `block_len` on `par`'s threads: block `i` is passed to `kernel(i, push)` and whatever it
/// did not push is set to `zero`.
#[cfg(feature = "fast")]
#[allow(
    unsafe_code,
    reason = "the vector's length is set once every block is initialised; see SAFETY"
)]
fn fill_blocks<T, F>(
    par: &Par<'_>,
    mut data: alloc::vec::Vec<T>,
    len: usize,
    block_len: usize,
    zero: T,
    kernel: F,
) -> Result<alloc::vec::Vec<T>, ExecError>
where
    T: Copy + Send + Sync,
    F: Fn(usize, &mut Push<'_, T>) + Sync,
{
    data.clear();
    data.try_reserve_exact(len).map_err(|_| oom())?;
    let block_len = block_len.max(1);
    let spare = &mut data.spare_capacity_mut()[..len];
    par.each(
        spare.chunks_mut(block_len).enumerate(),
        len.div_ceil(block_len),
        || Ok(()),
        |_, (i, dst)| {
            let mut block = Push { dst, at: 0, zero };
            kernel(i, &mut block);
            block.zeroed();
            Ok::<(), ExecError>(())
        },
    )?;
    // SAFETY: `each` returned Ok, so it visited every block and `zeroed` initialised all of
    // it, and the blocks cover `0..len` (capacity ≥ len was reserved).
    unsafe { data.set_len(len) };
    Ok(data)
}

/// [`Par::rows`], through one shared copy of the row loop when `fast` is off: the kernel is
/// called through a `dyn` reference (one indirect call per row) instead of monomorphising the
/// loop once per operator. The same rows run in the same order, so the same bits.
#[inline]
pub fn rows<F>(par: &Par<'_>, out: &mut [f32], row_len: usize, kernel: F) -> Result<(), Cancelled>
where
    F: Fn(usize, &mut [f32]) + Sync,
{
    #[cfg(feature = "fast")]
    return par.rows(out, row_len, kernel);
    #[cfg(not(feature = "fast"))]
    shared_rows(par, out, row_len, &kernel)
}

/// [`Par::blocks`], shared like [`rows`].
#[inline]
pub fn blocks<F>(
    par: &Par<'_>,
    out: &mut [f32],
    row_len: usize,
    block_rows: usize,
    kernel: F,
) -> Result<(), Cancelled>
where
    F: Fn(usize, &mut [f32]) + Sync,
{
    #[cfg(feature = "fast")]
    return par.blocks(out, row_len, block_rows, kernel);
    #[cfg(not(feature = "fast"))]
    shared_blocks(par, out, row_len, block_rows, &kernel)
}

/// The one row loop of a build without `fast`.
#[cfg(not(feature = "fast"))]
#[inline(never)]
fn shared_rows(
    par: &Par<'_>,
    out: &mut [f32],
    row_len: usize,
    kernel: &(dyn Fn(usize, &mut [f32]) + Sync),
) -> Result<(), Cancelled> {
    par.rows(out, row_len, kernel)
}

/// The one block loop of a build without `fast`.
#[cfg(not(feature = "fast"))]
#[inline(never)]
fn shared_blocks(
    par: &Par<'_>,
    out: &mut [f32],
    row_len: usize,
    block_rows: usize,
    kernel: &(dyn Fn(usize, &mut [f32]) + Sync),
) -> Result<(), Cancelled> {
    par.blocks(out, row_len, block_rows, kernel)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exec::Pool;
    use crate::par::Workers;
    use alloc::vec;
    use alloc::vec::Vec;
    use core::sync::atomic::AtomicBool;

    /// Every value written by the row kernel, whatever the thread count and wherever the buffer
    /// comes from (fresh, or a pooled buffer full of stale values); a fresh buffer reads as zeros
    /// before the kernel writes.
    #[test]
    fn filled_outputs_are_the_kernels_whatever_the_threads_and_the_buffer() {
        let workers = Workers::new(3);
        let shape = Shape::d2(37, 300, 3);
        let len = 37 * 300 * 3;
        let kernel = |r: usize, row: &mut [f32]| {
            for (x, v) in row.iter_mut().enumerate() {
                *v += (r * 1000 + x) as f32;
            }
        };
        let want: Vec<f32> = (0..len)
            .map(|i| ((i / (37 * 3)) * 1000 + i % (37 * 3)) as f32)
            .collect();
        for threads in [1, 2, 3] {
            let par = Par {
                threads,
                cancel: None,
                workers: Some(&workers),
            };
            let pool = Pool::default();
            let mut inputs: [Option<Arc<Value>>; 0] = [];
            let ctx = OpCtx {
                params: &[],
                inputs: &mut inputs,
                out: ValueType::field(shape),
                par,
                pool: &pool,
            };
            let fresh = ctx.fill_out_rows(kernel).unwrap();
            assert_eq!(fresh.shape(), shape);
            assert_eq!(fresh.data(), &want[..], "fresh, {threads} threads");
            // A stale buffer: an overwriting kernel replaces it all.
            pool.give(vec![7.0; len]);
            let reused = ctx
                .fill_out_rows(|r, row| {
                    row.fill(0.0);
                    kernel(r, row);
                })
                .unwrap();
            assert_eq!(reused.data(), &want[..], "pooled, {threads} threads");
        }
    }

    #[test]
    fn a_cancelled_fill_is_an_error() {
        let flag = AtomicBool::new(true);
        let workers = Workers::new(2);
        for w in [None, Some(&workers)] {
            let par = Par {
                threads: 2,
                cancel: Some(&flag),
                workers: w,
            };
            let got = new_field(&par, Shape::d2(64, 64, 1), 1, |_, b| b.fill(1.0));
            assert_eq!(got.err().map(|e| e.kind), Some(ExecErrorKind::Cancelled));
        }
    }

    #[test]
    fn a_field_too_large_to_allocate_is_out_of_memory() {
        let got = new_field(&Par::SERIAL, Shape::d2(1 << 30, 1 << 30, 4), 1, |_, _| {});
        assert_eq!(got.err().map(|e| e.kind), Some(ExecErrorKind::OutOfMemory));
    }

    /// Rows pushed too short, too long or not at all: each row keeps its place, the missing
    /// values are 0, and nothing spills into the next row, at any thread count and with a stale
    /// pooled buffer.
    #[cfg(feature = "fast")]
    #[test]
    fn pushed_rows_keep_their_place_whatever_the_kernel_pushes() {
        let workers = Workers::new(2);
        let shape = Shape::d2(5, 2000, 2);
        for threads in [1, 2] {
            let pool = Pool::default();
            pool.give(vec![9.0; 5 * 2000 * 2]);
            let mut inputs: [Option<Arc<Value>>; 0] = [];
            let ctx = OpCtx {
                params: &[],
                inputs: &mut inputs,
                out: ValueType::field(shape),
                par: Par {
                    threads,
                    cancel: None,
                    workers: Some(&workers),
                },
                pool: &pool,
            };
            for round in 0..2 {
                let out = ctx
                    .push_out_rows(|r, row| match r % 3 {
                        0 => row.push(&[r as f32; 4]),
                        1 => row.push_each(50, |k| [r as f32, k as f32]),
                        _ => {}
                    })
                    .unwrap();
                for (r, row) in out.data().chunks(10).enumerate() {
                    let want: Vec<f32> = match r % 3 {
                        0 => [[r as f32; 4].as_slice(), &[0.0; 6]].concat(),
                        1 => (0..5).flat_map(|k| [r as f32, k as f32]).collect(),
                        _ => vec![0.0; 10],
                    };
                    assert_eq!(row, &want[..], "row {r}, {threads} threads, round {round}");
                }
            }
        }
    }
}
