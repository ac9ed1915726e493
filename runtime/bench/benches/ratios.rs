//! The performance targets, measured side by side in one run, printed as markdown tables.
//!
//! ```text
//! cargo bench -p grotto-runtime-bench --bench ratios [-- ROUNDS] [-- WORD...]
//! ```
//!
//! Absolute times on a shared machine drift by 15–40 % over minutes, so a ratio of two criterion
//! runs taken minutes apart says little. Here every case is measured once per round, rounds
//! interleave all cases (each round starts one case further on, so no case always runs first),
//! and a ratio is the median over rounds of the two cases' times *in the same round*. A
//! measurement repeats a case enough times to last about 10 ms and averages; each run is timed on
//! its own, so building its inputs (fresh copies for in-place operators) and dropping its output
//! are not timed, as in the criterion benchmarks. Allocating an operator's output is timed: a
//! program pays it too. Every call gets a fresh executor (an empty buffer pool, as a program's
//! first operator has) on worker threads started once (as an editor's or a command's executor
//! keeps them).
//!
//! Words (any argument that is not a number or a flag) keep only the targets whose description
//! contains one of them (`-- blur gradient`), and only the cases those need.
//!
//! `--cpu-time` times one-thread cases by the measuring thread's CPU clock instead of the wall
//! clock, for a shared machine: a case then counts only the time it ran, not the time other
//! processes held its core (it still shares caches and memory bandwidth with them). Two-thread
//! cases, and ratios between one and two threads, always use the wall clock.
//!
//! A grotto case whose output is constant, or equal to its input, is flagged: on a branch where an
//! operator is still a placeholder its ratios are meaningless and are reported as pending.
#![allow(
    clippy::print_stdout,
    clippy::print_stderr,
    reason = "a command-line report"
)]
#![allow(
    clippy::expect_used,
    clippy::unwrap_used,
    reason = "a benchmark whose setup fails should stop loudly"
)]

use std::sync::Arc;
use std::time::Instant;

use grotto_runtime::encode::ParamValue;
use grotto_runtime::{Field, Shape, Value, ops};
use grotto_runtime_bench::{
    Call, Memcpy, SHARPEN_3X3, blur_radius, case_inputs, check_harness, compute_on_threads, cube,
    executor, field_of, input_field, load, per_sample_cases, run_program, samples, sky_program,
    square, texture_program,
};

#[path = "../common/peers.rs"]
mod peers;
#[path = "../common/volumes.rs"]
mod volumes;

const N: u32 = 1024;
/// Volumes of the geometry cases.
const V: usize = 128;
/// How long one measurement should last.
const MEASUREMENT_S: f64 = 0.010;
const MAX_REPEATS: usize = 32;

/// Runs a case once; returns the seconds of the timed part by the wall clock and by the
/// thread's CPU clock.
type Timer = Box<dyn FnMut() -> Secs>;

#[derive(Clone, Copy, Default)]
struct Secs {
    wall: f64,
    cpu: f64,
}

/// A wall-clock and a thread-CPU-clock reading.
#[derive(Clone, Copy)]
struct Stamp {
    wall: Instant,
    cpu: f64,
}

/// Seconds of CPU time the calling thread has used.
fn thread_cpu_s() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; the clock id is a constant the kernel knows.
    #[allow(unsafe_code, reason = "the thread CPU clock has no std API")]
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID)");
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

impl Stamp {
    fn now() -> Stamp {
        Stamp {
            wall: Instant::now(),
            cpu: thread_cpu_s(),
        }
    }

    /// Seconds since `self`, by both clocks.
    fn elapsed(&self) -> Secs {
        Secs {
            wall: self.wall.elapsed().as_secs_f64(),
            cpu: thread_cpu_s() - self.cpu,
        }
    }
}

struct Case {
    name: String,
    samples: u64,
    /// Threads it runs on (1: its time may be taken by the CPU clock).
    threads: usize,
    timer: Timer,
    /// Runs per measurement, set by the first measurement.
    repeats: usize,
    /// Seconds per run, one entry per round.
    times: Vec<Secs>,
    /// Why this case's numbers cannot be trusted yet (a placeholder operator).
    warning: Option<&'static str>,
}

fn constant(f: &Field) -> bool {
    let d = f.data();
    d.iter().all(|v| v.to_bits() == d[0].to_bits())
}

/// A generator (no inputs). Dropping the output is not timed.
fn generator(name: &str, call: Call, threads: usize, shape: Shape) -> Pending {
    let check = call.clone();
    Case::pending(
        name,
        threads,
        samples(shape),
        Box::new(move || {
            let start = Stamp::now();
            let out = call.generate(threads, shape);
            let s = start.elapsed();
            drop(out);
            s
        }),
        Box::new(move || {
            constant(field_of(&check.generate(threads, shape))).then_some("output is constant")
        }),
    )
}

/// An operator on fresh copies of `fields` (input 0 written in place). Each run gets copies made
/// just before it, outside the timing, so every run starts from the same cache state.
fn in_place(name: &str, call: Call, threads: usize, fields: Vec<Field>) -> Pending {
    let samples = samples(fields[0].shape());
    let (check, check_fields) = (call.clone(), fields.clone());
    Case::pending(
        name,
        threads,
        samples,
        Box::new(move || {
            let inputs = case_inputs(&fields);
            let start = Stamp::now();
            let out = call.run(threads, None, inputs);
            let s = start.elapsed();
            drop(out);
            s
        }),
        Box::new(move || {
            let out = check.run(threads, None, case_inputs(&check_fields));
            let out = out.field()?;
            if out == &check_fields[0] {
                Some("output equals input")
            } else if constant(out) {
                Some("output is constant")
            } else {
                None
            }
        }),
    )
}

/// [`in_place`] with a freed buffer of the output's size in the executor's pool, as an operator
/// inside a chain of fields of one size gets (the buffer is made and faulted in untimed).
fn pooled(name: &str, call: Call, fields: Vec<Field>, out: Shape) -> Pending {
    let samples = samples(fields[0].shape());
    Case::pending(
        name,
        1,
        samples,
        Box::new(move || {
            let inputs = case_inputs(&fields);
            let e = executor(1);
            e.recycle(Value::Field(input_field(out, 5)));
            let start = Stamp::now();
            let out = call.run_on(&e, None, inputs);
            let s = start.elapsed();
            drop(out);
            s
        }),
        Box::new(|| None),
    )
}

/// A mesh operator (marching cubes or tetrahedra at their defaults: smoothed, gradient normals)
/// on a shared volume, which it only reads.
fn surface(name: &str, op: &'static str, threads: usize, n: usize, data: &[f32]) -> Pending {
    let shape = Shape::new(3, [n as u32; 3], 1);
    let volume = Arc::new(Value::Field(Field::from_vec(shape, data.to_vec()).unwrap()));
    let def = ops::by_name(op).unwrap();
    let params = [
        ParamValue::Num(volumes::THRESHOLD),
        ParamValue::Num(1.0),
        ParamValue::Num(3.0),
    ];
    Case::pending(
        name,
        threads,
        (n * n * n) as u64,
        Box::new(move || {
            let start = Stamp::now();
            let out = executor(threads)
                .run_op(def, &params, None, vec![Some(volume.clone())])
                .unwrap();
            let s = start.elapsed();
            drop(out);
            s
        }),
        Box::new(|| None),
    )
}

/// A peer's run over `samples` samples.
fn peer(name: &str, samples: u64, mut f: impl FnMut() -> usize + 'static) -> Pending {
    Case::pending(
        name,
        1,
        samples,
        Box::new(move || {
            let start = Stamp::now();
            std::hint::black_box(f());
            start.elapsed()
        }),
        Box::new(|| None),
    )
}

/// A peer crate's generator on an `n × n` grid.
fn peer_noise(name: &str, n: u32, f: impl Fn(usize) -> Vec<f32> + 'static) -> Pending {
    peer(name, u64::from(n) * u64::from(n), move || {
        f(std::hint::black_box(n as usize)).len()
    })
}

/// A case that times `run` on `threads` threads, on data it made beforehand.
fn timed(name: &str, threads: usize, samples: u64, mut run: impl FnMut() + 'static) -> Pending {
    Case::pending(
        name,
        threads,
        samples,
        Box::new(move || {
            let start = Stamp::now();
            run();
            start.elapsed()
        }),
        Box::new(|| None),
    )
}

/// Pure computation in an operator's blocks on `threads` persistent threads (1024² values).
fn compute_threads(name: &str, threads: usize) -> Pending {
    let mut out = vec![0.0f32; 1024 * 1024];
    timed(name, threads, 1024 * 1024, move || {
        compute_on_threads(&mut out, threads);
    })
}

/// memcpy of a field of `shape` in an operator's blocks on `threads` persistent threads.
fn memcpy_threads(name: &str, shape: Shape, threads: usize) -> Pending {
    let mut m = Memcpy::new(shape);
    timed(name, threads, samples(shape), move || {
        m.run_on_threads(threads);
    })
}

/// A copy of the bytes of a field of `shape` into a preallocated buffer.
fn memcpy(name: &str, shape: Shape) -> Pending {
    let mut m = Memcpy::new(shape);
    timed(name, 1, samples(shape), move || {
        m.run();
    })
}

/// A whole program (loaded once, outside the timing).
fn program(name: &str, bytes: &[u8], threads: usize, samples: u64) -> Pending {
    let p = Arc::new(load(bytes));
    let check = Arc::clone(&p);
    Case::pending(
        name,
        threads,
        samples,
        Box::new(move || {
            let start = Stamp::now();
            let outs = run_program(&p, threads);
            let s = start.elapsed();
            drop(outs);
            s
        }),
        Box::new(move || {
            run_program(&check, threads)
                .iter()
                .any(|v| v.field().is_some_and(constant))
                .then_some("an output is constant")
        }),
    )
}

/// Checks a case's output once it is known to be measured (placeholders, constant outputs).
type Check = Box<dyn FnOnce() -> Option<&'static str>>;

struct Pending {
    case: Case,
    check: Option<Check>,
}

impl Case {
    fn pending(name: &str, threads: usize, samples: u64, timer: Timer, check: Check) -> Pending {
        Pending {
            case: Case {
                name: name.to_string(),
                samples,
                threads,
                timer,
                repeats: 0,
                times: Vec::new(),
                warning: None,
            },
            check: Some(check),
        }
    }

    /// Warms up (page faults, lazy tables, the worker threads) and sizes a measurement to
    /// `MEASUREMENT_S`.
    fn calibrate(&mut self) {
        (self.timer)();
        let once = (0..3)
            .map(|_| (self.timer)().wall)
            .fold(f64::INFINITY, f64::min)
            .max(1e-7);
        self.repeats = ((MEASUREMENT_S / once).ceil() as usize).clamp(1, MAX_REPEATS);
    }

    fn measure(&mut self) {
        let mut sum = Secs::default();
        for _ in 0..self.repeats {
            let s = (self.timer)();
            sum.wall += s.wall;
            sum.cpu += s.cpu;
        }
        let n = self.repeats as f64;
        self.times.push(Secs {
            wall: sum.wall / n,
            cpu: sum.cpu / n,
        });
    }
}

/// The median and the quartiles of `v`.
fn quartiles(mut v: Vec<f64>) -> (f64, f64, f64) {
    v.sort_by(f64::total_cmp);
    let at = |q: f64| {
        let x = q * (v.len() - 1) as f64;
        let (lo, hi) = (x.floor() as usize, x.ceil() as usize);
        v[lo] + (v[hi] - v[lo]) * (x - lo as f64)
    };
    (at(0.25), at(0.5), at(0.75))
}

/// A stated target: `time(slow) / time(fast)` should reach `target`.
struct Ratio {
    what: String,
    /// Case whose time is the numerator (the baseline or the peer).
    slow: usize,
    /// Case whose time is the denominator (grotto).
    fast: usize,
    target: f64,
    percent: bool,
    /// A ratio between thread counts: always by the wall clock.
    threads: bool,
}

#[derive(Default)]
struct Plan {
    cases: Vec<Pending>,
    ratios: Vec<Ratio>,
}

impl Plan {
    fn add(&mut self, case: Pending) -> usize {
        self.cases.push(case);
        self.cases.len() - 1
    }

    fn ratio(&mut self, what: impl Into<String>, slow: usize, fast: usize, target: f64) {
        self.ratios.push(Ratio {
            what: what.into(),
            slow,
            fast,
            target,
            percent: false,
            threads: false,
        });
    }

    /// [`Plan::ratio`] of a one-thread and a two-thread case (reported with the run's steal time).
    fn two_threads(&mut self, what: impl Into<String>, one: usize, two: usize, target: f64) {
        self.ratio(what, one, two, target);
        if let Some(r) = self.ratios.last_mut() {
            r.threads = true;
        }
    }

    fn percent(&mut self, what: impl Into<String>, slow: usize, fast: usize, target: f64) {
        self.ratios.push(Ratio {
            what: what.into(),
            slow,
            fast,
            target,
            percent: true,
            threads: false,
        });
    }

    /// Two threads against one: both cases from `make(threads)`.
    fn threads(&mut self, what: &str, make: impl Fn(usize) -> Pending) -> usize {
        let one = self.add(make(1));
        let two = self.add(make(2));
        self.two_threads(format!("{what}: 2 threads vs 1"), one, two, 1.8);
        one
    }
}

/// The machine's CPU time counters (Linux `/proc/stat`, all CPUs): `(steal, total)` in ticks.
/// Steal is time the hypervisor gave this virtual machine's CPUs to someone else: while it
/// grows, a two-thread case is not running on two whole cores.
fn cpu_ticks() -> Option<(u64, u64)> {
    let stat = std::fs::read_to_string("/proc/stat").ok()?;
    let line = stat.lines().find(|l| l.starts_with("cpu "))?;
    let ticks: Vec<u64> = line
        .split_whitespace()
        .skip(1)
        .filter_map(|t| t.parse().ok())
        .collect();
    Some((*ticks.get(7)?, ticks.iter().take(8).sum()))
}

/// The 1-minute load average (Linux), to tell whether other work shared the machine.
fn load_average() -> Option<f64> {
    std::fs::read_to_string("/proc/loadavg")
        .ok()?
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

/// Every case and target.
fn plan() -> Plan {
    let grey = square(N, 1);
    let rgba = square(N, 4);
    let mut p = Plan::default();

    // Noise: 6 octaves, 4 base cells across, the same grid.
    let perlin = || {
        Call::new("perlin")
            .num("seed", 1.0)
            .num("frequency", peers::FREQUENCY)
            .num("octaves", f32::from(peers::OCTAVES))
    };
    let perlin1 = p.threads("perlin fBm", |t| {
        generator(&format!("grotto perlin fBm t{t}"), perlin(), t, grey)
    });
    let fnl = p.add(peer_noise(
        "FastNoiseLite Perlin FBm",
        N,
        peers::fastnoise_fbm,
    ));
    let simd_fbm = p.add(peer_noise("simdnoise fbm_2d", N, peers::simdnoise_fbm));
    let noise_rs_fbm = p.add(peer_noise("noise-rs Fbm<Perlin>", N, peers::noise_rs_fbm));
    p.ratio("perlin fBm vs FastNoiseLite", fnl, perlin1, 4.0);
    p.ratio("perlin fBm vs simdnoise fbm_2d", simd_fbm, perlin1, 1.0);
    p.ratio(
        "perlin fBm vs noise-rs Fbm<Perlin> (no target)",
        noise_rs_fbm,
        perlin1,
        0.0,
    );
    p.threads("white noise", |t| {
        generator(
            &format!("grotto white noise t{t}"),
            Call::new("white_noise"),
            t,
            grey,
        )
    });
    p.threads("midpoint", |t| {
        generator(
            &format!("grotto midpoint t{t}"),
            Call::new("midpoint"),
            t,
            grey,
        )
    });

    // Voronoi: ~256 cells over the grid, F1.
    const CELLS: u32 = 256;
    let voronoi = || {
        Call::new("voronoi")
            .num("seed", 1.0)
            .num("count", CELLS as f32)
    };
    let voronoi1 = p.threads("voronoi F1 256", |t| {
        generator(&format!("grotto voronoi F1 256 t{t}"), voronoi(), t, grey)
    });
    let worley = p.add(peer_noise("noise-rs Worley 16×16", N, |n| {
        peers::noise_rs_worley(n, CELLS)
    }));
    let cellular = p.add(peer_noise("simdnoise cellular_2d 16×16", N, |n| {
        peers::simdnoise_cellular(n, CELLS)
    }));
    p.ratio("voronoi F1 vs noise-rs Worley", worley, voronoi1, 4.0);
    p.ratio(
        "voronoi F1 vs simdnoise cellular_2d",
        cellular,
        voronoi1,
        0.5,
    );

    // Blur, one pass, the whole operator, against memcpy of the same bytes.
    let memcpy_grey = p.add(memcpy("memcpy grey (4 MiB)", grey));
    let memcpy_rgba = p.add(memcpy("memcpy rgba (16 MiB)", rgba));
    // A 1024² grey copy (8 MiB of source and destination) fits this machine's L3, which it
    // shares with other machines: its time swings 3× between runs. The 2048² grey field has the
    // RGBA field's bytes and is compared with a copy that is always in main memory.
    let grey_big = square(2 * N, 1);
    let memcpy_grey_big = p.add(memcpy("memcpy grey 2048² (16 MiB)", grey_big));
    // What two threads can gain on a loop that only moves memory: the ceiling of every
    // memory-bound operator's two-thread ratio on this machine.
    let copy1 = p.add(memcpy_threads("memcpy rgba in blocks t1", rgba, 1));
    let copy2 = p.add(memcpy_threads("memcpy rgba in blocks t2", rgba, 2));
    p.two_threads(
        "memcpy rgba in an operator's blocks: 2 threads vs 1 (no target: the memory-bound ceiling)",
        copy1,
        copy2,
        0.0,
    );
    let compute1 = p.add(compute_threads("compute-only loop t1", 1));
    let compute2 = p.add(compute_threads("compute-only loop t2", 2));
    p.two_threads(
        "a compute-only loop: 2 threads vs 1 (no target: the compute-bound ceiling)",
        compute1,
        compute2,
        0.0,
    );
    for (shape, copy, name, radii) in [
        (grey, memcpy_grey, "grey", &[1, 4, 16, 64][..]),
        (rgba, memcpy_rgba, "rgba", &[1, 4, 16, 64]),
        // (The radius parameter has 255 steps up to a quarter of the size, about 1/1020 each: 1 px
        // does not exist at 2048².)
        (grey_big, memcpy_grey_big, "grey 2048²", &[4, 16, 64]),
    ] {
        let field = input_field(shape, 1);
        for &px in radii {
            let call = || {
                Call::new("blur")
                    .num("radius", blur_radius(px, shape.width()))
                    .num("passes", 1.0)
            };
            let make = |t| {
                in_place(
                    &format!("grotto blur r{px}px {name} t{t}"),
                    call(),
                    t,
                    vec![field.clone()],
                )
            };
            let one = if px == 16 {
                p.threads(&format!("blur r{px}px {name}"), make)
            } else {
                p.add(make(1))
            };
            p.percent(
                format!("blur r{px}px {name}, one pass, vs memcpy"),
                copy,
                one,
                0.5,
            );
        }
    }
    // The other filters.
    p.threads("edges grey", |t| {
        in_place(
            &format!("grotto edges grey t{t}"),
            Call::new("edges"),
            t,
            vec![input_field(grey, 1)],
        )
    });
    p.threads("convolve 3×3 rgba", |t| {
        in_place(
            &format!("grotto convolve 3×3 rgba t{t}"),
            Call::new("convolve").kernel("kernel", 2, 3, &SHARPEN_3X3),
            t,
            vec![input_field(rgba, 1)],
        )
    });

    // Per-sample operators against memcpy of the same output bytes (RGBA).
    for (name, call, fields) in per_sample_cases(N) {
        let make = |t| {
            in_place(
                &format!("grotto {name} rgba t{t}"),
                call.clone(),
                t,
                fields.clone(),
            )
        };
        let one = if matches!(name, "add" | "gradient" | "mix") {
            p.threads(&format!("{name} rgba"), make)
        } else {
            p.add(make(1))
        };
        p.percent(
            format!("{name} vs memcpy of its output"),
            memcpy_rgba,
            one,
            0.5,
        );
        if name == "gradient" {
            let i = p.add(pooled(
                "grotto gradient rgba, output from the pool",
                call.clone(),
                fields.clone(),
                rgba,
            ));
            p.percent(
                "gradient vs memcpy of its output, output buffer from the pool (no target)",
                memcpy_rgba,
                i,
                0.0,
            );
        }
    }

    // Warps and normal maps.
    p.threads("warp grey", |t| {
        in_place(
            &format!("grotto warp grey t{t}"),
            Call::new("warp"),
            t,
            vec![input_field(grey, 1)],
        )
    });
    p.threads("displace rgba by grey", |t| {
        in_place(
            &format!("grotto displace rgba t{t}"),
            Call::new("displace"),
            t,
            vec![input_field(rgba, 1), input_field(grey, 2)],
        )
    });
    p.threads("normal map grey → rgb", |t| {
        in_place(
            &format!("grotto normal_map t{t}"),
            Call::new("normal_map").num("strength", 4.0),
            t,
            vec![input_field(grey, 1)],
        )
    });

    // Volumes and meshes (128³).
    let volume = input_field(cube(V as u32), 1);
    for name in ["threshold", "falloff", "tunnel"] {
        p.threads(&format!("{name} 128³"), |t| {
            in_place(
                &format!("grotto {name} 128³ t{t}"),
                Call::new(name),
                t,
                vec![volume.clone()],
            )
        });
    }
    p.threads("terrain 1024²", |t| {
        in_place(
            &format!("grotto terrain 1024² t{t}"),
            Call::new("terrain"),
            t,
            vec![input_field(grey, 1)],
        )
    });
    for (shape, data) in [("sphere", volumes::sphere(V)), ("noise", volumes::noise(V))] {
        let voxels = (V * V * V) as u64;
        let mut nets = volumes::SurfaceNets::new(V, &data);
        let fsn = p.add(peer(
            &format!("fast-surface-nets {shape} 128³, buffer reused"),
            voxels,
            move || nets.run(),
        ));
        let mut nets = volumes::SurfaceNets::new(V, &data);
        let fsn_fresh = p.add(peer(
            &format!("fast-surface-nets {shape} 128³, fresh buffer"),
            voxels,
            move || nets.run_fresh(),
        ));
        for (op, short) in [("marching_cubes", "MC"), ("marching_tetrahedra", "MT")] {
            let one = p.threads(&format!("{short} {shape} 128³"), |t| {
                surface(
                    &format!("grotto {short} {shape} 128³ t{t}"),
                    op,
                    t,
                    V,
                    &data,
                )
            });
            p.ratio(
                format!("{short} {shape} 128³ vs fast-surface-nets reusing its buffer (voxels/s)"),
                fsn,
                one,
                1.0,
            );
            p.ratio(
                format!(
                    "{short} {shape} 128³ vs fast-surface-nets, a fresh buffer per call (voxels/s)"
                ),
                fsn_fresh,
                one,
                1.0,
            );
        }
    }

    // Whole programs: the texture tree at 1024², the sky of §3.9 on 256² and 512² cube maps.
    let tree = texture_program(N);
    p.threads("texture tree 1024²", |t| {
        program(&format!("texture tree t{t}"), &tree, t, samples(grey))
    });
    for face in [256, 512] {
        let sky = sky_program(face);
        let texels = 6 * u64::from(face) * u64::from(face);
        p.threads(&format!("sky→sun→clouds 6×{face}²"), |t| {
            program(&format!("sky→sun→clouds 6×{face}² t{t}"), &sky, t, texels)
        });
    }
    p
}

fn main() {
    let load_before = load_average();
    let ticks_before = cpu_ticks();
    // `cargo bench` passes `--bench` (and criterion-style flags): the first number is ROUNDS.
    // Without `--bench` (`cargo test --benches`) one round only checks that every case runs.
    let args: Vec<String> = std::env::args().skip(1).collect();
    let benching = args.iter().any(|a| a == "--bench");
    let rounds: usize = args
        .iter()
        .find_map(|a| a.parse().ok())
        .unwrap_or(if benching { 21 } else { 1 })
        .max(1);
    let cpu_time = args.iter().any(|a| a == "--cpu-time");
    let words: Vec<String> = args
        .iter()
        .filter(|a| !a.starts_with('-') && a.parse::<f64>().is_err())
        .map(|a| a.to_lowercase())
        .collect();
    check_harness();

    eprintln!("preparing cases (1024², one thread unless t2):");
    let Plan { cases, ratios } = plan();
    let ratios: Vec<Ratio> = ratios
        .into_iter()
        .filter(|r| {
            let what = r.what.to_lowercase();
            words.is_empty() || words.iter().any(|w| what.contains(w.as_str()))
        })
        .collect();
    // Only the cases the chosen targets need; their indices are remapped.
    let mut index = vec![usize::MAX; cases.len()];
    let mut chosen = Vec::new();
    for (i, mut pending) in cases.into_iter().enumerate() {
        if ratios.iter().any(|r| r.slow == i || r.fast == i) {
            if let Some(check) = pending.check.take() {
                pending.case.warning = check();
            }
            pending.case.calibrate();
            eprintln!(
                "  {:<44} {:>3} runs per measurement",
                pending.case.name, pending.case.repeats
            );
            index[i] = chosen.len();
            chosen.push(pending.case);
        }
    }
    let mut cases = chosen;

    eprintln!("measuring {} cases × {rounds} rounds", cases.len());
    let start = Instant::now();
    for r in 0..rounds {
        let n = cases.len();
        for k in 0..n {
            cases[(r + k) % n].measure();
        }
    }
    let elapsed = start.elapsed().as_secs_f64();
    let load_after = load_average();
    let ticks_after = cpu_ticks();

    println!(
        "Measured by `ratios` in one run: {rounds} interleaved rounds over {} cases ({elapsed:.0} s), \
         {} hardware threads; 1024² unless noted.",
        cases.len(),
        std::thread::available_parallelism().map_or(0, |n| n.get()),
    );
    let show = |l: Option<f64>| l.map_or("?".to_string(), |l| format!("{l:.2}"));
    println!(
        "Load average (1 min) before: {}, after: {} (this run adds about 1).",
        show(load_before),
        show(load_after)
    );
    if let (Some((s0, t0)), Some((s1, t1))) = (ticks_before, ticks_after) {
        let steal = 100.0 * s1.saturating_sub(s0) as f64 / t1.saturating_sub(t0).max(1) as f64;
        println!(
            "Steal time during the run: {steal:.1} % of all CPU time (time the hypervisor gave \
             these CPUs to other machines; above about 1 % the two-thread ratios are pessimistic)."
        );
    }
    if cpu_time {
        println!(
            "One-thread cases are timed by the thread's CPU clock (`--cpu-time`); two-thread \
             cases and thread ratios by the wall clock."
        );
    }
    if load_before.is_some_and(|l| l > 0.5) {
        println!(
            "**Other work was running**: two-thread ratios are not meaningful; rerun on an idle machine."
        );
    }
    println!();
    println!("| target | measured (quartiles) | target | met |");
    println!("| --- | --- | --- | --- |");
    for r in &ratios {
        let (slow, fast) = (index[r.slow], index[r.fast]);
        // The CPU clock only where asked for and both cases run on one thread.
        let cpu = cpu_time && !r.threads && cases[slow].threads == 1 && cases[fast].threads == 1;
        let clock = |t: &Secs| if cpu { t.cpu } else { t.wall };
        let per_round = cases[slow]
            .times
            .iter()
            .zip(&cases[fast].times)
            .map(|(s, f)| clock(s) / clock(f))
            .collect();
        let (q1, med, q3) = quartiles(per_round);
        let fmt = |v: f64| {
            if r.percent {
                format!("{:.0} %", v * 100.0)
            } else {
                format!("{v:.2}×")
            }
        };
        let pending = [slow, fast]
            .iter()
            .find_map(|&i| cases[i].warning.map(|w| (&cases[i].name, w)));
        let measured = if pending.is_some() {
            "—".to_string()
        } else {
            format!("{} ({}–{})", fmt(med), fmt(q1), fmt(q3))
        };
        let met = match pending {
            Some((name, why)) => format!("pending ({name}: {why})"),
            None if r.target == 0.0 => "—".into(),
            None if med >= r.target => "yes".into(),
            None => "**no**".into(),
        };
        let target = if r.target == 0.0 {
            "—".into()
        } else {
            format!("≥ {}", fmt(r.target))
        };
        println!("| {} | {measured} | {target} | {met} |", r.what);
    }

    println!("\n| case | median ms | M samples/s | runs per measurement | note |");
    println!("| --- | ---: | ---: | ---: | --- |");
    for case in &cases {
        let clock = |t: &Secs| {
            if cpu_time && case.threads == 1 {
                t.cpu
            } else {
                t.wall
            }
        };
        let (_, med, _) = quartiles(case.times.iter().map(clock).collect());
        println!(
            "| {} | {:.3} | {:.1} | {} | {} |",
            case.name,
            med * 1e3,
            case.samples as f64 / med / 1e6,
            case.repeats,
            case.warning.unwrap_or("")
        );
    }
}
