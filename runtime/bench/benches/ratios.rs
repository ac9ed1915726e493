//! The performance targets, measured side by side in one run, printed as markdown tables.
//!
//! ```text
//! cargo bench -p grotto-runtime-bench --bench ratios [-- ROUNDS]
//! ```
//!
//! Absolute times on a shared machine drift by 15–40 % over minutes, so a ratio of two criterion
//! runs taken minutes apart says little. Here every case is measured once per round, rounds
//! interleave all cases (each round starts one case further on, so no case always runs first),
//! and a ratio is the median over rounds of the two cases' times *in the same round*. A
//! measurement repeats a case enough times to last about 10 ms and averages; each run is timed on
//! its own, so building its inputs (fresh copies for in-place operators) and dropping its output
//! are not timed, as in the criterion benchmarks. Allocating an operator's output is timed: a
//! program pays it too.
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
    reason = "a benchmark whose setup fails should stop loudly"
)]

use std::time::Instant;

use grotto_runtime::{Field, Shape};
use grotto_runtime_bench::{
    Call, Memcpy, blur_radius, case_inputs, check_harness, field_of, input_field, load,
    per_sample_cases, run_program, samples, sky_program, square, texture_program,
};

#[path = "../common/peers.rs"]
mod peers;

const N: u32 = 1024;
/// How long one measurement should last.
const MEASUREMENT_S: f64 = 0.010;
const MAX_REPEATS: usize = 32;

/// Runs a case once; returns the seconds of the timed part.
type Timer = Box<dyn FnMut() -> f64>;

struct Case {
    name: String,
    samples: u64,
    timer: Timer,
    repeats: usize,
    /// Seconds per run, one entry per round.
    times: Vec<f64>,
    /// Why this case's numbers cannot be trusted yet (a placeholder operator).
    warning: Option<&'static str>,
}

fn constant(f: &Field) -> bool {
    let d = f.data();
    d.iter().all(|v| v.to_bits() == d[0].to_bits())
}

/// A generator (no inputs). Dropping the output is not timed.
fn generator(name: &str, call: Call, threads: usize, shape: Shape) -> Case {
    let warning =
        constant(field_of(&call.generate(threads, shape))).then_some("output is constant");
    Case::new(
        name,
        samples(shape),
        warning,
        Box::new(move || {
            let start = Instant::now();
            let out = call.generate(threads, shape);
            let s = start.elapsed().as_secs_f64();
            drop(out);
            s
        }),
    )
}

/// An operator on fresh copies of `fields` (input 0 written in place). Each run gets copies made
/// just before it, outside the timing, so every run starts from the same cache state.
fn in_place(name: &str, call: Call, threads: usize, fields: Vec<Field>) -> Case {
    let out = call.run(threads, None, case_inputs(&fields));
    let warning = if field_of(&out) == &fields[0] {
        Some("output equals input")
    } else if constant(field_of(&out)) {
        Some("output is constant")
    } else {
        None
    };
    Case::new(
        name,
        samples(fields[0].shape()),
        warning,
        Box::new(move || {
            let inputs = case_inputs(&fields);
            let start = Instant::now();
            let out = call.run(threads, None, inputs);
            let s = start.elapsed().as_secs_f64();
            drop(out);
            s
        }),
    )
}

/// A peer crate's generator on an `n × n` grid.
fn peer(name: &str, n: u32, f: impl Fn(usize) -> Vec<f32> + 'static) -> Case {
    Case::new(
        name,
        u64::from(n) * u64::from(n),
        None,
        Box::new(move || {
            let start = Instant::now();
            let out = f(std::hint::black_box(n as usize));
            let s = start.elapsed().as_secs_f64();
            drop(out);
            s
        }),
    )
}

/// A copy of the bytes of a field of `shape` into a preallocated buffer.
fn memcpy(name: &str, shape: Shape) -> Case {
    let mut m = Memcpy::new(shape);
    Case::new(
        name,
        samples(shape),
        None,
        Box::new(move || {
            let start = Instant::now();
            m.run();
            start.elapsed().as_secs_f64()
        }),
    )
}

/// A whole program (loaded once, outside the timing).
fn program(name: &str, bytes: &[u8], threads: usize, samples: u64) -> Case {
    let p = load(bytes);
    let outs = run_program(&p, threads);
    let warning = outs
        .iter()
        .any(|v| constant(field_of(v)))
        .then_some("an output is constant");
    Case::new(
        name,
        samples,
        warning,
        Box::new(move || {
            let start = Instant::now();
            let outs = run_program(&p, threads);
            let s = start.elapsed().as_secs_f64();
            drop(outs);
            s
        }),
    )
}

impl Case {
    fn new(name: &str, samples: u64, warning: Option<&'static str>, mut timer: Timer) -> Case {
        // Warm up (page faults, lazy tables), then size a measurement to MEASUREMENT_S.
        timer();
        let once = (0..3)
            .map(|_| timer())
            .fold(f64::INFINITY, f64::min)
            .max(1e-7);
        let repeats = ((MEASUREMENT_S / once).ceil() as usize).clamp(1, MAX_REPEATS);
        Case {
            name: name.to_string(),
            samples,
            timer,
            repeats,
            times: Vec::new(),
            warning,
        }
    }

    fn measure(&mut self) {
        let s: f64 = (0..self.repeats).map(|_| (self.timer)()).sum();
        self.times.push(s / self.repeats as f64);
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
}

struct Cases(Vec<Case>);

impl Cases {
    fn add(&mut self, case: Case) -> usize {
        eprintln!(
            "  {:<40} {:>3} runs per measurement",
            case.name, case.repeats
        );
        self.0.push(case);
        self.0.len() - 1
    }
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

fn main() {
    let load_before = load_average();
    // `cargo bench` passes `--bench` (and criterion-style flags): the first number is ROUNDS.
    // Without `--bench` (`cargo test --benches`) one round only checks that every case runs.
    let args: Vec<String> = std::env::args().skip(1).collect();
    let benching = args.iter().any(|a| a == "--bench");
    let rounds: usize = args
        .iter()
        .find_map(|a| a.parse().ok())
        .unwrap_or(if benching { 21 } else { 1 })
        .max(1);
    check_harness();
    let grey = square(N, 1);
    let rgba = square(N, 4);
    let mut ratios = Vec::new();
    let mut ratio = |what: String, slow, fast, target, percent| {
        ratios.push(Ratio {
            what,
            slow,
            fast,
            target,
            percent,
        })
    };

    eprintln!("preparing cases (1024², one thread unless t2):");
    let mut c = Cases(Vec::new());

    // Noise: 6 octaves, 4 base cells across, the same grid.
    let perlin = || {
        Call::new("perlin")
            .num("seed", 1.0)
            .num("frequency", peers::FREQUENCY)
            .num("octaves", f32::from(peers::OCTAVES))
    };
    let perlin1 = c.add(generator("grotto perlin fBm", perlin(), 1, grey));
    let perlin2 = c.add(generator("grotto perlin fBm t2", perlin(), 2, grey));
    let fnl = c.add(peer("FastNoiseLite Perlin FBm", N, peers::fastnoise_fbm));
    let simd_fbm = c.add(peer("simdnoise fbm_2d", N, peers::simdnoise_fbm));
    let noise_rs_fbm = c.add(peer("noise-rs Fbm<Perlin>", N, peers::noise_rs_fbm));
    ratio(
        "perlin fBm vs FastNoiseLite".into(),
        fnl,
        perlin1,
        4.0,
        false,
    );
    ratio(
        "perlin fBm vs simdnoise fbm_2d".into(),
        simd_fbm,
        perlin1,
        1.0,
        false,
    );
    ratio(
        "perlin fBm vs noise-rs Fbm<Perlin> (no target)".into(),
        noise_rs_fbm,
        perlin1,
        0.0,
        false,
    );

    // Voronoi: ~256 cells over the grid, F1.
    const CELLS: u32 = 256;
    let voronoi = || {
        Call::new("voronoi")
            .num("seed", 1.0)
            .num("count", CELLS as f32)
    };
    let voronoi1 = c.add(generator("grotto voronoi F1 256", voronoi(), 1, grey));
    let voronoi2 = c.add(generator("grotto voronoi F1 256 t2", voronoi(), 2, grey));
    let worley = c.add(peer("noise-rs Worley 16×16", N, |n| {
        peers::noise_rs_worley(n, CELLS)
    }));
    let cellular = c.add(peer("simdnoise cellular_2d 16×16", N, |n| {
        peers::simdnoise_cellular(n, CELLS)
    }));
    ratio(
        "voronoi F1 vs noise-rs Worley".into(),
        worley,
        voronoi1,
        4.0,
        false,
    );
    ratio(
        "voronoi F1 vs simdnoise cellular_2d".into(),
        cellular,
        voronoi1,
        0.5,
        false,
    );

    // Blur, one pass, against memcpy of the same bytes.
    let memcpy_grey = c.add(memcpy("memcpy grey (4 MiB)", grey));
    let memcpy_rgba = c.add(memcpy("memcpy rgba (16 MiB)", rgba));
    let mut blur16_rgba = 0;
    for (shape, copy, name) in [(grey, memcpy_grey, "grey"), (rgba, memcpy_rgba, "rgba")] {
        let field = input_field(shape, 1);
        for px in [1, 4, 16, 64] {
            let call = Call::new("blur")
                .num("radius", blur_radius(px, N))
                .num("passes", 1.0);
            let i = c.add(in_place(
                &format!("grotto blur r{px}px {name}"),
                call,
                1,
                vec![field.clone()],
            ));
            ratio(
                format!("blur r{px}px {name}, one pass, vs memcpy"),
                copy,
                i,
                0.5,
                true,
            );
            if px == 16 && name == "rgba" {
                blur16_rgba = i;
            }
        }
    }
    let blur_call = || Call::new("blur").num("radius", blur_radius(16, N));
    let blur16_rgba2 = c.add(in_place(
        "grotto blur r16px rgba t2",
        blur_call(),
        2,
        vec![input_field(rgba, 1)],
    ));

    // Per-sample operators against memcpy of the same output bytes (RGBA).
    let mut add1 = 0;
    for (name, call, fields) in per_sample_cases(N) {
        let i = c.add(in_place(&format!("grotto {name} rgba"), call, 1, fields));
        ratio(
            format!("{name} vs memcpy of its output"),
            memcpy_rgba,
            i,
            0.5,
            true,
        );
        if name == "add" {
            add1 = i;
        }
    }
    let add2 = {
        let (_, call, fields) = per_sample_cases(N).swap_remove(0);
        c.add(in_place("grotto add rgba t2", call, 2, fields))
    };

    // The texture tree end to end.
    let tree = texture_program(N);
    let tree1 = c.add(program("texture tree", &tree, 1, samples(grey)));
    let tree2 = c.add(program("texture tree t2", &tree, 2, samples(grey)));
    // The sky of §3.9 on a 256² cube map.
    let sky = sky_program(256);
    let texels = 6 * 256 * 256;
    let sky1 = c.add(program("sky→sun→clouds 6×256²", &sky, 1, texels));
    let sky2 = c.add(program("sky→sun→clouds 6×256² t2", &sky, 2, texels));

    for (what, one, two) in [
        ("perlin fBm", perlin1, perlin2),
        ("voronoi F1 256", voronoi1, voronoi2),
        ("blur r16px rgba", blur16_rgba, blur16_rgba2),
        ("add rgba", add1, add2),
        ("texture tree", tree1, tree2),
        ("sky→sun→clouds 6×256²", sky1, sky2),
    ] {
        ratio(format!("{what}: 2 threads vs 1"), one, two, 1.8, false);
    }

    let mut cases = c.0;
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
    if load_before.is_some_and(|l| l > 0.5) {
        println!(
            "**Other work was running**: two-thread ratios are not meaningful; rerun on an idle machine."
        );
    }
    println!();
    println!("| target | measured (quartiles) | target | met |");
    println!("| --- | --- | --- | --- |");
    for r in &ratios {
        let per_round = cases[r.slow]
            .times
            .iter()
            .zip(&cases[r.fast].times)
            .map(|(s, f)| s / f)
            .collect();
        let (q1, med, q3) = quartiles(per_round);
        let fmt = |v: f64| {
            if r.percent {
                format!("{:.0} %", v * 100.0)
            } else {
                format!("{v:.2}×")
            }
        };
        let pending = [r.slow, r.fast]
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

    println!("\n| case | median ms | Mpx/s | runs per measurement | note |");
    println!("| --- | ---: | ---: | ---: | --- |");
    for case in &cases {
        let (_, med, _) = quartiles(case.times.clone());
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
