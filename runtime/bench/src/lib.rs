//! The harness shared by grotto-runtime's benchmarks (`benches/`: the criterion ones and
//! `ratios`): operator calls with named parameters, deterministic input fields, the memcpy
//! baseline, and the programs the end-to-end benchmarks run.
//!
//! Everything goes through the runtime's public API ([`Executor::run_op`] for one operator,
//! [`Encoder`] → [`Program::load`] → [`Executor::run`] for programs), so the numbers are what an
//! editor or an intro gets. Peer crates (noise-rs, FastNoiseLite, simdnoise) are dev-dependencies
//! of this crate only; their adapters live in `common/peers.rs`, included by the targets that need
//! them, so nothing that links the runtime links them.
//!
//! Benchmark code may panic on a harness bug (an operator renamed, a parameter refused): that is
//! a failed benchmark, not user data.
#![allow(
    clippy::expect_used,
    reason = "a benchmark whose setup fails should stop loudly"
)]

use std::sync::Arc;

use grotto_runtime::ops::ParamDefault;
use grotto_runtime::par::{Par, Workers};
use grotto_runtime::{
    Encoder, Executor, Field, Limits, OpDef, ParamValue, Program, Shape, ValidatedProgram, Value,
    codec, ops,
};

thread_local! {
    /// One worker pool per thread count, started once: as an editor or a command line keeps
    /// one executor's threads for all its work, so the benchmarks do not time thread start-up.
    static WORKERS: std::cell::RefCell<Vec<Workers>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// An executor on `threads` threads: persistent worker threads shared by every call, and a fresh
/// (empty) buffer pool, so each call faults in the memory it allocates as a first call would.
pub fn executor(threads: usize) -> Executor {
    Executor::with_workers(&workers(threads))
}

/// The persistent worker threads for loops on `threads` threads (started on first use).
pub fn workers(threads: usize) -> Workers {
    WORKERS.with(|w| {
        let mut pools = w.borrow_mut();
        match pools.iter().find(|p| p.threads() == threads) {
            Some(p) => p.clone(),
            None => {
                let p = Workers::new(threads);
                pools.push(p.clone());
                p
            }
        }
    })
}

/// A 2D shape `n × n` with `channels` channels.
pub fn square(n: u32, channels: u8) -> Shape {
    Shape::d2(n, n, channels)
}

/// A 3D shape `n × n × n` with one channel.
pub fn cube(n: u32) -> Shape {
    Shape::new(3, [n, n, n], 1)
}

/// A human-readable size label: `1024²` or `64³`.
pub fn label(shape: Shape) -> String {
    match shape.dims {
        3 => format!("{}³", shape.width()),
        2 => format!("{}²", shape.width()),
        _ => format!("{}", shape.width()),
    }
}

/// Samples (pixels or voxels) of a shape: what throughput is reported in.
pub fn samples(shape: Shape) -> u64 {
    shape.samples().expect("bench shapes are small")
}

/// A field of `shape` filled with values in [0, 1) from the runtime's R1 generator: not constant,
/// so no kernel can take a shortcut, and the same for every run.
pub fn input_field(shape: Shape, seed: u32) -> Field {
    let mut rng = grotto_runtime::rng::Lcg::new(seed);
    let len = shape.values().expect("bench shapes are small") as usize;
    let data = (0..len).map(|_| rng.next_f32()).collect();
    Field::from_vec(shape, data).expect("length matches the shape")
}

/// A fresh, unshared value holding a copy of `field`: an operator given it takes its in-place
/// path (`Arc::try_unwrap` succeeds), as inside a program where the value has no other user.
pub fn fresh(field: &Field) -> Arc<Value> {
    Arc::new(Value::Field(field.clone()))
}

/// The field behind a field or cube-map value. Matched by hand rather than through
/// `Value::field`, whose signature changes when other value kinds (meshes) join the enum; the
/// benchmarks make none of those.
pub fn field_of(value: &Value) -> &Field {
    match value {
        Value::Field(f) | Value::Cube(f) => f,
        #[allow(
            unreachable_patterns,
            reason = "reachable once Value has kinds without a field"
        )]
        _ => panic!("the benchmarks only make fields and cube maps"),
    }
}

/// A parameter value the harness owns (gradients and kernels borrow slices in [`ParamValue`]).
#[derive(Clone, Debug, PartialEq)]
enum Owned {
    Num(f32),
    Rgba([f32; 4]),
    Stops(Vec<[f32; 5]>),
    Kernel {
        dims: u8,
        taps: u8,
        weights: Vec<f32>,
    },
    Keys(&'static [[f32; 11]]),
    Text(&'static str),
}

/// One operator with its parameters: defaults from the operator list, overridden by name.
#[derive(Clone, Debug)]
pub struct Call {
    pub def: &'static OpDef,
    params: Vec<Owned>,
}

impl Call {
    /// The operator named `name` at its default parameters.
    pub fn new(name: &str) -> Self {
        let def = ops::by_name(name).unwrap_or_else(|| panic!("no operator named {name}"));
        let params = def
            .params
            .iter()
            .map(|p| match p.default {
                ParamDefault::Num(v) => Owned::Num(v),
                ParamDefault::Rgba(c) => Owned::Rgba(c.map(codec::unorm8)),
                ParamDefault::Stops(s) => {
                    Owned::Stops(s.iter().map(|s| s.map(codec::unorm8)).collect())
                }
                ParamDefault::Kernel {
                    dims,
                    taps,
                    weights,
                } => Owned::Kernel {
                    dims,
                    taps,
                    weights: weights.to_vec(),
                },
                ParamDefault::Keys(k) => Owned::Keys(k),
                ParamDefault::Text(t) => Owned::Text(t),
            })
            .collect();
        Call { def, params }
    }

    fn index(&self, name: &str) -> usize {
        self.def
            .params
            .iter()
            .position(|p| p.name == name)
            .unwrap_or_else(|| panic!("{} has no parameter {name}", self.def.name))
    }

    /// Sets a scalar parameter (quantised by its codec when the call runs).
    pub fn num(mut self, name: &str, value: f32) -> Self {
        let i = self.index(name);
        self.params[i] = Owned::Num(value);
        self
    }

    /// Sets a colour parameter.
    pub fn rgba(mut self, name: &str, value: [f32; 4]) -> Self {
        let i = self.index(name);
        self.params[i] = Owned::Rgba(value);
        self
    }

    /// Sets a gradient parameter: stops `[position, r, g, b, a]`.
    pub fn stops(mut self, name: &str, stops: &[[f32; 5]]) -> Self {
        let i = self.index(name);
        self.params[i] = Owned::Stops(stops.to_vec());
        self
    }

    /// Sets a kernel parameter.
    pub fn kernel(mut self, name: &str, dims: u8, taps: u8, weights: &[f32]) -> Self {
        let i = self.index(name);
        self.params[i] = Owned::Kernel {
            dims,
            taps,
            weights: weights.to_vec(),
        };
        self
    }

    /// The decoded parameter lanes, as the validator sees them (`None` if a value does not fit).
    pub fn lanes(&self) -> Option<Vec<f32>> {
        let mut out = Vec::new();
        for (p, v) in self.def.params.iter().zip(self.values()) {
            out.extend(grotto_runtime::encode::quantise(p, &v)?);
        }
        Some(out)
    }

    /// The parameter values as the executor takes them.
    pub fn values(&self) -> Vec<ParamValue<'_>> {
        self.params
            .iter()
            .map(|p| match p {
                Owned::Num(v) => ParamValue::Num(*v),
                Owned::Rgba(c) => ParamValue::Rgba(*c),
                Owned::Stops(s) => ParamValue::Stops(s),
                Owned::Kernel {
                    dims,
                    taps,
                    weights,
                } => ParamValue::Kernel {
                    dims: *dims,
                    taps: *taps,
                    weights,
                },
                Owned::Keys(k) => ParamValue::Keys(k),
                Owned::Text(t) => ParamValue::Text(t),
            })
            .collect()
    }

    /// Runs the operator on `threads` threads. `size` is the size register (generators);
    /// `inputs` has one entry per declared input.
    pub fn run(
        &self,
        threads: usize,
        size: Option<Shape>,
        inputs: Vec<Option<Arc<Value>>>,
    ) -> Value {
        executor(threads)
            .run_op(self.def, &self.values(), size, inputs)
            .unwrap_or_else(|e| panic!("{} refused the benchmark's call: {e:?}", self.def.name))
    }

    /// Runs the operator on `executor` (whose pool may hold a buffer for the output).
    pub fn run_on(
        &self,
        executor: &Executor,
        size: Option<Shape>,
        inputs: Vec<Option<Arc<Value>>>,
    ) -> Value {
        executor
            .run_op(self.def, &self.values(), size, inputs)
            .unwrap_or_else(|e| panic!("{} refused the benchmark's call: {e:?}", self.def.name))
    }

    /// Runs a generator (no inputs) producing a field of `shape`'s grid.
    pub fn generate(&self, threads: usize, shape: Shape) -> Value {
        self.run(threads, Some(shape), Vec::new())
    }

    /// Appends the operator to a program.
    pub fn encode(&self, e: &mut Encoder) {
        e.op(self.def, 0, &self.values())
            .unwrap_or_else(|err| panic!("{} does not encode: {err:?}", self.def.name));
    }
}

/// Box-blur radius parameter (a fraction of the size) for a radius of `px` samples on an axis of
/// `n` samples. The Q8 codec stores `0.25·b/255`, so the stored radius is within 0.4 % of `px`
/// at 1024 (1 → 1.004, 4 → 4.016, 16 → 16.06, 64 → 64.25 samples).
pub fn blur_radius(px: u32, n: u32) -> f32 {
    px as f32 / n as f32
}

/// The memcpy baseline: copies `bytes` bytes into a preallocated buffer, what a kernel that only
/// moved its output would cost.
#[derive(Debug)]
pub struct Memcpy {
    src: Vec<f32>,
    dst: Vec<f32>,
}

impl Memcpy {
    /// A copy of the bytes of a field of `shape`.
    pub fn new(shape: Shape) -> Self {
        let src = input_field(shape, 99).into_vec();
        let dst = vec![0.0; src.len()];
        Memcpy { src, dst }
    }

    pub fn bytes(&self) -> usize {
        self.src.len() * 4
    }

    /// One copy; returns a value derived from the destination so it is not optimised away.
    pub fn run(&mut self) -> f32 {
        self.dst.copy_from_slice(std::hint::black_box(&self.src));
        std::hint::black_box(self.dst[self.dst.len() / 2])
    }

    /// One copy cut into the blocks an operator's row loop uses (about 64 KiB each), on
    /// `threads` of the persistent worker threads: the most that two threads can gain on a loop
    /// that only moves memory, on this machine.
    pub fn run_on_threads(&mut self, threads: usize) -> f32 {
        let workers = workers(threads);
        let par = Par {
            threads,
            cancel: None,
            workers: Some(&workers),
        };
        let (src, row) = (std::hint::black_box(&self.src), 4096);
        par.rows(&mut self.dst, row, |r, out| {
            out.copy_from_slice(&src[r * row..r * row + out.len()]);
        })
        .expect("nothing cancels the copy");
        std::hint::black_box(self.dst[self.dst.len() / 2])
    }
}

/// A loop that only computes: every value of a 1024² grey field is a 16-step polynomial of its
/// position (vectorised multiply-adds, no table, no input), on `threads` of the persistent
/// worker threads in an operator's blocks. What two threads can gain on compute-bound work on
/// this machine at the moment it runs (on a shared host the second core is not always a whole
/// core).
pub fn compute_on_threads(out: &mut [f32], threads: usize) -> f32 {
    let workers = workers(threads);
    let par = Par {
        threads,
        cancel: None,
        workers: Some(&workers),
    };
    par.rows(out, 1024, |r, row| {
        for (x, v) in row.iter_mut().enumerate() {
            let t = (x as f32 + r as f32 * 0.25) * 1e-3;
            let mut acc = t;
            for k in 0..16 {
                acc = acc * 0.999 + t * (k as f32 * 1e-3);
            }
            *v = acc;
        }
    })
    .expect("nothing cancels the loop");
    std::hint::black_box(out[out.len() / 2])
}

/// Validates a program the harness built.
pub fn load(bytes: &[u8]) -> ValidatedProgram {
    Program::load(bytes, &Limits::default()).expect("bench programs are valid")
}

/// Runs a program, returning its outputs.
pub fn run_program(program: &ValidatedProgram, threads: usize) -> Vec<Value> {
    executor(threads).run(program).expect("bench programs run")
}

/// The sky of §3.9 on a cube map of `face × face` faces: sky gradient → sun → cloud layer.
pub fn sky_program(face: u32) -> Vec<u8> {
    let mut e = Encoder::new();
    e.size(2, [face, face, 1]);
    Call::new("sky").encode(&mut e);
    Call::new("sun").encode(&mut e);
    Call::new("clouds").encode(&mut e);
    e.output();
    e.finish()
}

/// A small texture tree, end to end: a Perlin height field coloured by a gradient, multiplied by
/// blurred Voronoi cracks, displaced by the height; and the height's normal map. Two outputs
/// (colour RGBA, normal RGB), seven operators, with a slot shared between two users.
pub fn texture_program(n: u32) -> Vec<u8> {
    let mut e = Encoder::new();
    e.size(2, [n, n, 1]);
    Call::new("perlin")
        .num("seed", 1.0)
        .num("frequency", 4.0)
        .num("octaves", 6.0)
        .encode(&mut e);
    e.store(0);
    Call::new("gradient")
        .stops(
            "stops",
            &[
                [0.0, 0.20, 0.12, 0.06, 1.0],
                [0.5, 0.55, 0.42, 0.30, 1.0],
                [1.0, 0.90, 0.85, 0.75, 1.0],
            ],
        )
        .encode(&mut e);
    Call::new("voronoi")
        .num("seed", 2.0)
        .num("count", 64.0)
        .num("mode", 2.0)
        .encode(&mut e);
    Call::new("blur")
        .num("radius", blur_radius(2, 1024))
        .encode(&mut e);
    Call::new("multiply").encode(&mut e);
    e.load(0);
    Call::new("displace").encode(&mut e);
    e.output();
    e.take(0);
    Call::new("normal_map").num("strength", 4.0).encode(&mut e);
    e.output();
    e.finish()
}

/// The per-sample operators the targets name, each with its inputs for a grid of `n × n`:
/// `(name, call, inputs)`. Every case outputs RGBA (`n × n × 4`); input 0 is the one an operator
/// writes in place, so callers pass [`case_inputs`] (fresh copies) to each run.
pub fn per_sample_cases(n: u32) -> Vec<(&'static str, Call, Vec<Field>)> {
    let rgba = |seed| input_field(square(n, 4), seed);
    let grey = |seed| input_field(square(n, 1), seed);
    vec![
        ("add", Call::new("add"), vec![rgba(1), rgba(2)]),
        ("multiply", Call::new("multiply"), vec![rgba(1), rgba(2)]),
        (
            "blend",
            Call::new("blend").num("opacity", 0.5),
            vec![rgba(1), rgba(2)],
        ),
        ("mix", Call::new("mix"), vec![rgba(1), rgba(2), grey(3)]),
        (
            "gradient",
            Call::new("gradient").stops(
                "stops",
                &[
                    [0.0, 0.0, 0.0, 0.2, 1.0],
                    [0.3, 0.8, 0.2, 0.1, 1.0],
                    [0.7, 1.0, 0.9, 0.3, 1.0],
                    [1.0, 1.0, 1.0, 1.0, 1.0],
                ],
            ),
            vec![grey(1)],
        ),
        (
            "remap",
            Call::new("remap")
                .num("in_min", 0.25)
                .num("in_max", 0.75)
                .num("out_min", -1.0)
                .num("out_max", 2.0),
            vec![rgba(1)],
        ),
        ("invert", Call::new("invert"), vec![rgba(1)]),
        (
            "clamp",
            Call::new("clamp").num("min", 0.25).num("max", 0.75),
            vec![rgba(1)],
        ),
    ]
}

/// Inputs for one run of a per-sample case: fresh, unshared copies (input 0 is written in place;
/// the others are only read, and copying them keeps the setup uniform).
pub fn case_inputs(fields: &[Field]) -> Vec<Option<Arc<Value>>> {
    fields.iter().map(|f| Some(fresh(f))).collect()
}

/// The 3×3 kernel of the convolve benchmarks (a sharpen: the default Laplacian plus identity).
pub const SHARPEN_3X3: [f32; 9] = [0.0, -1.0, 0.0, -1.0, 5.0, -1.0, 0.0, -1.0, 0.0];

/// Runs every kind of call the benchmarks make, on tiny sizes, and checks the blur radii: a
/// harness that no longer matches the operator list (a renamed parameter, a changed type) fails
/// here in a second rather than minutes into a benchmark run. Called by the `ratios` bench and
/// by this crate's unit test. Plain library code, so CI's clippy compiles it.
pub fn check_harness() {
    for (name, call, fields) in per_sample_cases(8) {
        let out = call.run(1, None, case_inputs(&fields));
        assert_eq!(field_of(&out).shape(), square(8, 4), "{name}");
    }
    let grey = input_field(square(16, 1), 1);
    let rgba = input_field(square(16, 4), 2);
    for (call, inputs) in [
        (
            Call::new("blur").num("radius", blur_radius(4, 16)),
            vec![&rgba],
        ),
        (Call::new("edges"), vec![&grey]),
        (
            Call::new("convolve").kernel("kernel", 2, 3, &SHARPEN_3X3),
            vec![&rgba],
        ),
        (Call::new("warp"), vec![&grey]),
        (Call::new("displace"), vec![&rgba, &grey]),
        (Call::new("normal_map").num("strength", 4.0), vec![&grey]),
    ] {
        let inputs: Vec<_> = inputs.into_iter().map(|f| Some(fresh(f))).collect();
        for threads in [1, 2] {
            call.run(threads, None, inputs.clone());
        }
    }
    let volume = input_field(cube(8), 3);
    Call::new("blur")
        .num("radius", blur_radius(2, 8))
        .run(2, None, vec![Some(fresh(&volume))]);
    for call in [
        Call::new("perlin")
            .num("frequency", 4.0)
            .num("octaves", 6.0),
        Call::new("midpoint").num("seed", 1.0),
        Call::new("white_noise").num("seed", 1.0),
        Call::new("voronoi").num("count", 4096.0).num("mode", 2.0),
    ] {
        for shape in [square(16, 1), cube(8)] {
            assert_eq!(field_of(&call.generate(2, shape)).shape(), shape);
        }
    }
    let outs = run_program(&load(&texture_program(32)), 2);
    assert_eq!(outs.len(), 2);
    assert_eq!(field_of(&outs[0]).shape(), square(32, 4));
    assert_eq!(field_of(&outs[1]).shape(), square(32, 3));
    let sky = run_program(&load(&sky_program(16)), 1);
    assert_eq!(field_of(&sky[0]).shape(), Shape::new(3, [16, 16, 6], 4));

    // The radii the blur benchmarks name are the radii the runtime gets.
    let radius = &Call::new("blur").def.params[0];
    for px in [1, 4, 16, 64] {
        let q = grotto_runtime::encode::quantise(radius, &ParamValue::Num(blur_radius(px, 1024)))
            .expect("a Q8 radius");
        let got = q[0] * 1024.0;
        assert!(
            (got - px as f32).abs() <= 0.01 * px as f32,
            "blur radius {px} px is stored as {got} px"
        );
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_call_the_benchmarks_make_is_accepted() {
        super::check_harness();
    }
}
