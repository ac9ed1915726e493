//! The validator's memory figure is what the executor really holds.
//!
//! `ValidatedProgram::peak_bytes_at(threads)` must bound every byte the executor allocates while
//! it runs a program — live values, outputs kept to the end, copies of values output twice,
//! operator scratch, the buffer pool's spares, each thread's scratch — up to a few kilobytes of
//! bookkeeping. Two checks:
//!
//! - **Heap, exactly.** A counting global allocator records the peak of live heap bytes while
//!   `Executor::run` runs. Every operator of the list (a loop over `OPS`, so a new operator is
//!   covered for free), fed by fixture generators, at its defaults and with each numeric
//!   parameter at its minimum and maximum, in 2D and 3D, on 1, 2 and 3 threads; plus programs
//!   written to defeat the accounting (outputs of one value, slots that outlive outputs, chains
//!   that fill the pool). The count is deterministic: the test cannot flake.
//! - **Resident memory, in a child process** (Linux): the program — twelve outputs of one
//!   `constant` — and others run in a fresh process of this test binary, which reports its peak
//!   RSS (`VmHWM`); it must stay within the reported peak plus a fixed slack. And under an
//!   address-space limit below what the program needs, the run must end with an out-of-memory
//!   error, not an abort.
#![allow(
    unsafe_code,
    reason = "a counting global allocator is an `unsafe impl GlobalAlloc`"
)]
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::print_stdout,
    clippy::print_stderr,
    reason = "test code: a failure is a test failure; the child reports on stdout"
)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use grotto_runtime::ops::ParamDefault;
use grotto_runtime::{
    Encoder, ExecErrorKind, Executor, Kind, Limits, OPS, OpDef, ParamValue, Program, codec,
};

// --- The counting allocator --------------------------------------------------------------------

struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

fn grew(bytes: usize) {
    let now = LIVE.fetch_add(bytes, Ordering::SeqCst) + bytes;
    PEAK.fetch_max(now, Ordering::SeqCst);
}

// SAFETY: every call is forwarded to the system allocator unchanged; the counters only observe.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded as is.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded as is.
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::SeqCst);
        // SAFETY: forwarded as is.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: forwarded as is.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            // Old and new blocks may both exist during the move: count the new one first.
            grew(new_size);
            LIVE.fetch_sub(layout.size(), Ordering::SeqCst);
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Bookkeeping the executor holds besides what the validator accounts: the slot bank (256
/// pointers), the stack, the output list. (The count is of the whole process: this binary has a
/// single test, [`memory`], so no other test allocates while it measures.)
const BOOKKEEPING: u64 = 4 << 10;

/// The heap peak of running `program` on `threads` threads, above what was live before.
fn measured_peak(bytes: &[u8], threads: usize) -> (u64, u64) {
    let program = Program::load(bytes, &Limits::default()).unwrap();
    let executor = Executor::with_threads(threads);
    let base = LIVE.load(Ordering::SeqCst);
    PEAK.store(base, Ordering::SeqCst);
    let outputs = executor.run(&program).unwrap();
    let peak = PEAK.load(Ordering::SeqCst) - base;
    drop(outputs);
    (peak as u64, program.peak_bytes_at(threads))
}

// --- Programs ------------------------------------------------------------------------------------

/// A parameter value with its storage.
#[derive(Clone, Debug)]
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

fn defaults(def: &OpDef) -> Vec<Owned> {
    def.params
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
        .collect()
}

fn encode_op(e: &mut Encoder, def: &OpDef, present: u8, params: &[Owned]) -> bool {
    let values: Vec<ParamValue<'_>> = params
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
        .collect();
    e.op(def, present, &values).is_ok()
}

fn op(name: &str) -> &'static OpDef {
    grotto_runtime::ops::by_name(name).unwrap()
}

/// The generator that feeds input `k` of an operator (of the input's kind); `None` for scene
/// parts as inputs (their operators are measured where they take content only).
fn fixture(kind: Kind, k: usize) -> Option<&'static OpDef> {
    match kind {
        Kind::Cube => Some(op("sky")),
        Kind::Field => Some(op(["perlin", "voronoi", "constant"][k % 3])),
        Kind::Mesh => Some(op("marching_cubes")),
        Kind::Material
        | Kind::Object
        | Kind::Camera
        | Kind::Text
        | Kind::Scene
        | Kind::Timeline => None,
    }
}

/// `def` with `params`, every input (optional ones too) fed by a fixture, at `size`; `None` if
/// the program does not validate (an operator that takes no such size).
fn with_fixtures(def: &OpDef, dims: u8, size: [u32; 3], params: &[Owned]) -> Option<Vec<u8>> {
    let mut e = Encoder::new();
    e.size(dims, size);
    let mut present = 0u8;
    let mut optional = 0;
    for (k, input) in def.inputs.iter().enumerate() {
        if input.optional {
            present |= 1 << optional;
            optional += 1;
        }
        let f = fixture(input.kind, k)?;
        if f.inputs.is_empty() {
            e.op_defaults(f, 0).ok()?;
        } else {
            // A mesh from a fixture volume.
            e.op_defaults(op("perlin"), 0).ok()?;
            e.op_defaults(f, 0).ok()?;
        }
    }
    if !encode_op(&mut e, def, present, params) {
        return None;
    }
    e.output();
    let bytes = e.finish();
    Program::load(&bytes, &Limits::default())
        .is_ok()
        .then_some(bytes)
}

/// Every operator at its defaults and with each numeric parameter at its minimum and maximum,
/// at the first of the sizes its inputs accept.
fn operator_cases(sizes: &[(u8, [u32; 3])]) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    for def in &OPS {
        let base = defaults(def);
        let mut variants = vec![("defaults".to_string(), base.clone())];
        for (i, p) in def.params.iter().enumerate() {
            if let Owned::Num(_) = base[i] {
                for (what, v) in [("min", p.min), ("max", p.max)] {
                    let mut params = base.clone();
                    params[i] = Owned::Num(v);
                    variants.push((format!("{} {what}", p.name), params));
                }
            }
            if let Owned::Stops(_) = base[i] {
                let mut params = base.clone();
                params[i] = Owned::Stops(
                    (0..16)
                        .map(|k| [k as f32 / 15.0, 0.5, k as f32 / 15.0, 1.0, 1.0])
                        .collect(),
                );
                variants.push((format!("{} 16", p.name), params));
            }
        }
        for (what, params) in variants {
            // Cube maps are sized by a square 2D size.
            let cube = def.output == Kind::Cube || def.inputs.iter().any(|i| i.kind == Kind::Cube);
            let program = sizes.iter().find_map(|&(dims, size)| {
                if cube {
                    with_fixtures(def, 2, [size[0], size[0], 1], &params)
                } else {
                    with_fixtures(def, dims, size, &params)
                }
            });
            if let Some(bytes) = program {
                out.push((format!("{} ({what})", def.name), bytes));
            }
        }
    }
    out
}

/// Programs written against the accounting.
fn adversarial(n: u32) -> Vec<(String, Vec<u8>)> {
    let constant = op("constant");
    let mut cases = Vec::new();

    // The program: one constant, output twelve times (stored, loaded, taken).
    let mut e = Encoder::new();
    e.size(2, [n, n, 1]);
    e.op_defaults(constant, 0).unwrap();
    e.store(0);
    e.output();
    for _ in 0..10 {
        e.load(0);
        e.output();
    }
    e.take(0);
    e.output();
    cases.push(("twelve outputs of one constant".to_string(), e.finish()));

    // Outputs that a slot outlives, and a chain that fills the pool with freed buffers.
    let mut e = Encoder::new();
    e.size(2, [n, n, 1]);
    e.op_defaults(op("perlin"), 0).unwrap();
    e.store(1);
    e.op_defaults(op("invert"), 0).unwrap();
    e.output();
    for name in ["voronoi", "perlin", "white_noise"] {
        e.op_defaults(op(name), 0).unwrap();
        e.op_defaults(op("gradient"), 0).unwrap();
        e.load(1);
        e.op_defaults(op("multiply"), 0).unwrap();
        e.op_defaults(op("blur"), 0).unwrap();
        e.output();
    }
    e.take(1);
    e.op_defaults(op("edges"), 0).unwrap();
    e.output();
    cases.push(("slot outliving outputs, pool churn".to_string(), e.finish()));

    // Mixed sizes: the pool holds buffers of one size while another is allocated.
    let mut e = Encoder::new();
    e.size(2, [n, n, 1]);
    e.op_defaults(op("perlin"), 0).unwrap();
    e.op_defaults(op("gradient"), 0).unwrap();
    e.size(2, [n / 2, n / 2, 1]);
    e.op_defaults(op("constant"), 0).unwrap();
    e.op_defaults(op("invert"), 0).unwrap();
    e.output();
    e.op_defaults(op("blur"), 0).unwrap();
    e.output();
    cases.push(("two sizes".to_string(), e.finish()));
    cases
}

// --- Heap checks ---------------------------------------------------------------------------------

/// Failures of every check, reported together at the end.
static FAILURES: std::sync::Mutex<Vec<String>> = std::sync::Mutex::new(Vec::new());

fn check(cases: &[(String, Vec<u8>)], threads: &[usize]) {
    let mut failures = FAILURES.lock().unwrap();
    for (name, bytes) in cases {
        for &t in threads {
            let (measured, accounted) = measured_peak(bytes, t);
            if measured > accounted + BOOKKEEPING {
                failures.push(format!(
                    "{name}, {t} threads: holds {measured} B, accounted {accounted} B (+{} B)",
                    measured - accounted
                ));
            }
        }
    }
}

fn every_operator_stays_within_its_accounted_memory() {
    let cases = operator_cases(&[(2, [128, 96, 1]), (3, [24, 20, 18])]);
    // Every content operator has at least its defaults case. Scene parts are measured where
    // the fixtures make them valid (cameras, text); what a material or an object keeps alive is
    // accounted by the validator's holds, tested in tests/scenes.rs.
    for def in OPS.iter().filter(|d| !d.output.is_scene_part()) {
        assert!(
            cases
                .iter()
                .any(|(n, _)| n.starts_with(&format!("{} (", def.name))),
            "no case validates for {}",
            def.name
        );
    }
    check(&cases, &[1, 2, 3]);
}

fn larger_fields_stay_within_their_accounted_memory() {
    let cases: Vec<_> = operator_cases(&[(2, [512, 512, 1]), (3, [64, 64, 64])])
        .into_iter()
        .filter(|(n, _)| n.contains("(defaults)"))
        .collect();
    check(&cases, &[1, 2]);
}

fn adversarial_programs_stay_within_their_accounted_memory() {
    check(&adversarial(256), &[1, 2]);
}

/// The peak counts every output, and only once per buffer while it is shared.
fn twelve_outputs_of_one_value_are_counted_as_twelve_values() {
    let (_, bytes) = &adversarial(64)[0];
    let program = Program::load(bytes, &Limits::default()).unwrap();
    let one = 64 * 64 * 4 * 4;
    assert_eq!(program.peak_bytes(), 12 * one);
    let small = Limits {
        max_bytes: 12 * one - 1,
        ..Limits::default()
    };
    assert!(Program::load(bytes, &small).is_err());
}

// --- Resident memory, in a child process -----------------------------------------------------

/// Set in the child: which adversarial case to run, and at what size.
#[cfg(target_os = "linux")]
const CHILD: &str = "GROTTO_MEMORY_CHILD";

#[cfg(target_os = "linux")]
fn status_kib(field: &str) -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    status
        .lines()
        .find_map(|l| l.strip_prefix(field))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap()
}

/// The child's side (called by [`memory`] when the parent set [`CHILD`]): runs one case and prints `vm <KiB> peak <accounted> rss <before> <hwm>`
/// (KiB for the last two) or `vm <KiB> error <message>`, where `vm` is the address space in
/// use before the run. Does nothing unless started by a parent test.
#[cfg(target_os = "linux")]
fn child_runs_one_case(spec: &str) {
    let (index, n) = spec.split_once(' ').unwrap();
    let (_, bytes) = &adversarial(n.parse().unwrap())[index.parse::<usize>().unwrap()];
    let program = Program::load(bytes, &Limits::default()).unwrap();
    let executor = Executor::with_threads(2);
    let vm = status_kib("VmSize:");
    let before = status_kib("VmRSS:");
    match executor.run(&program) {
        Ok(outputs) => {
            let hwm = status_kib("VmHWM:");
            drop(outputs);
            println!(
                "GROTTO vm {vm} peak {} rss {before} {hwm}",
                program.peak_bytes_at(2)
            );
        }
        Err(e) => {
            assert_eq!(e.kind, ExecErrorKind::OutOfMemory);
            println!("GROTTO vm {vm} error {e}");
        }
    }
}

/// Runs [`child_runs_one_case`] in a new process, under `ulimit -v` when given; returns its report.
#[cfg(target_os = "linux")]
fn child(case: usize, n: u32, ulimit_kib: Option<u64>) -> String {
    let exe = std::env::current_exe().unwrap();
    let args = "--exact memory --nocapture --test-threads 1";
    let script = match ulimit_kib {
        Some(kib) => format!("ulimit -v {kib} && exec \"$0\" {args}"),
        None => format!("exec \"$0\" {args}"),
    };
    let out = std::process::Command::new("sh")
        .arg("-c")
        .arg(script)
        .arg(exe)
        .env(CHILD, format!("{case} {n}"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "child exited with {:?}\n{stdout}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
        .lines()
        .find_map(|l| l.split_once("GROTTO ").map(|(_, r)| r))
        .unwrap_or_else(|| panic!("no report in {stdout}"))
        .to_string()
}

/// Peak resident memory of the adversarial programs at 1024² stays within the reported peak
/// plus a fixed slack (the allocator's and the threads' own pages).
#[cfg(target_os = "linux")]
fn resident_memory_stays_within_the_reported_peak() {
    const SLACK_KIB: u64 = 8 << 10;
    for case in 0..adversarial(16).len() {
        let report = child(case, 1024, None);
        let v: Vec<u64> = report
            .split_whitespace()
            .filter_map(|w| w.parse().ok())
            .collect();
        let [_, accounted, before, hwm] = v[..] else {
            panic!("bad report {report}")
        };
        let used = hwm.saturating_sub(before);
        assert!(
            used <= accounted / 1024 + SLACK_KIB,
            "case {case}: resident grew by {used} KiB, the reported peak is {} KiB",
            accounted / 1024
        );
        // Not vacuous: the child really ran the program at that size. (The reported peak is an
        // upper bound: an operator that writes in place is counted with a fresh output.)
        assert!(used * 1024 >= accounted / 4, "case {case}: {report}");
    }
}

/// The program under an address-space limit below what it needs ends with an
/// out-of-memory error at a byte offset, not an abort.
#[cfg(target_os = "linux")]
fn a_run_over_the_address_space_limit_fails_cleanly() {
    // 12 × 64 MiB needed; the limit leaves room for the child process as it starts (measured
    // by a first run) and a few of them.
    let probe = child(0, 16, None);
    let vm: u64 = probe.split_whitespace().nth(1).unwrap().parse().unwrap();
    let report = child(0, 2048, Some(vm + (320 << 10)));
    let message = report.split_once(" error ").map(|(_, m)| m);
    assert!(
        message.is_some_and(|m| m.starts_with("byte ") && m.contains("out of memory")),
        "{report}"
    );
}

/// The one test of this binary (see [`BOOKKEEPING`]): every check in turn.
#[test]
fn memory() {
    #[cfg(target_os = "linux")]
    if let Ok(spec) = std::env::var(CHILD) {
        return child_runs_one_case(&spec);
    }
    twelve_outputs_of_one_value_are_counted_as_twelve_values();
    adversarial_programs_stay_within_their_accounted_memory();
    every_operator_stays_within_its_accounted_memory();
    larger_fields_stay_within_their_accounted_memory();
    let failures = FAILURES.lock().unwrap();
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
    #[cfg(target_os = "linux")]
    {
        resident_memory_stays_within_the_reported_peak();
        a_run_over_the_address_space_limit_fails_cleanly();
    }
}
