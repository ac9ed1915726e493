//! What a unit of fuel costs: for every operator of the list, at its defaults and with each
//! numeric parameter at its minimum and maximum, the time of one run divided by the fuel the
//! validator charges for it (output samples × work per sample). The largest figure is what
//! `Limits::default()`'s fuel bound is derived from (see `runtime/BENCHMARKS.md`).
//!
//! ```text
//! cargo bench -p grotto-runtime-bench --bench fuel [-- --cpu-time]
//! ```
//!
//! Inputs are fields of fixed values in [0, 1) (512² for 2D operators, 64³ for volumes, 256²
//! faces for cube maps), each run on one thread through `Executor::run_op`; a run's time is the
//! best of three. `--cpu-time` times by the thread's CPU clock (for a shared machine).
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

use grotto_runtime::ops::{InferCtx, ParamDefault};
use grotto_runtime::{Kind, OPS, Shape, Value, ValueType};
use grotto_runtime_bench::{Call, executor, input_field};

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

struct Row {
    what: String,
    fuel: u64,
    seconds: f64,
}

fn main() {
    let cpu_time = std::env::args().any(|a| a == "--cpu-time");
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    let mut rows = Vec::new();
    for def in &OPS {
        if def.output.is_scene_part() {
            continue;
        }
        let base = Call::new(def.name);
        let mut variants = vec![("defaults".to_string(), base.clone())];
        for p in def.params {
            if let ParamDefault::Num(_) = p.default {
                for (what, v) in [("min", p.min), ("max", p.max)] {
                    variants.push((format!("{} {what}", p.name), base.clone().num(p.name, v)));
                }
            }
        }
        for (what, call) in variants {
            if let Some(row) = measure(&call, &what, cpu_time) {
                eprintln!(
                    "  {:<40} {:>8.3} ms  {:>7.3} ns/fuel",
                    row.what,
                    row.seconds * 1e3,
                    row.seconds * 1e9 / row.fuel as f64
                );
                rows.push(row);
            }
        }
    }
    rows.sort_by(|a, b| {
        let per = |r: &Row| r.seconds / r.fuel as f64;
        per(b).total_cmp(&per(a))
    });
    println!(
        "One thread, best of 3, {} clock; load average {}.",
        if cpu_time { "thread CPU" } else { "wall" },
        load.split_whitespace().next().unwrap_or("?")
    );
    println!("\n| operator (parameters) | fuel | ms | ns per fuel |");
    println!("| --- | ---: | ---: | ---: |");
    for r in rows.iter().take(12) {
        println!(
            "| {} | {} | {:.2} | {:.3} |",
            r.what,
            r.fuel,
            r.seconds * 1e3,
            r.seconds * 1e9 / r.fuel as f64
        );
    }
    let median = rows[rows.len() / 2].seconds / rows[rows.len() / 2].fuel as f64;
    println!(
        "\n{} cases; median {:.3} ns per fuel; the worst is {:.1}× the median.",
        rows.len(),
        median * 1e9,
        rows[0].seconds / rows[0].fuel as f64 / median
    );
}

/// One operator run on fixed inputs; `None` if the operator refuses them.
fn measure(call: &Call, what: &str, cpu_time: bool) -> Option<Row> {
    let def = call.def;
    let cube = def.output == Kind::Cube || def.inputs.iter().any(|i| i.kind == Kind::Cube);
    let shapes = if cube {
        vec![Shape::d2(256, 256, 1)]
    } else {
        vec![Shape::d2(512, 512, 1), Shape::new(3, [64, 64, 64], 1)]
    };
    let lanes = call.lanes()?;
    for shape in shapes {
        let input_of = |kind: Kind, k: usize| -> Option<Value> {
            match kind {
                Kind::Field => Some(Value::Field(input_field(shape, k as u32 + 1))),
                Kind::Cube => {
                    let n = shape.width();
                    Some(Value::Cube(input_field(Shape::new(3, [n, n, 6], 4), 7)))
                }
                // Meshes and scene parts as inputs: not a texture operator's fuel.
                _ => None,
            }
        };
        let inputs: Option<Vec<Value>> = def
            .inputs
            .iter()
            .enumerate()
            .map(|(k, i)| input_of(i.kind, k))
            .collect();
        let Some(inputs) = inputs else { continue };
        let types: Vec<Option<ValueType>> = inputs.iter().map(|v| Some(v.value_type())).collect();
        let ctx = InferCtx {
            size: Some(shape),
            max_triangles: grotto_runtime::Limits::default().max_triangles,
            limits: &grotto_runtime::Limits::default(),
            inputs: &types,
            params: &lanes,
        };
        let Ok(inferred) = (def.infer)(&ctx) else {
            continue;
        };
        let samples = if inferred.ty.kind == Kind::Mesh {
            1
        } else {
            inferred.ty.shape.samples()?
        };
        let fuel = samples * inferred.work_per_sample.max(1);
        let size = def.inputs.is_empty().then_some(shape);
        let vals = call.values();
        let run = || {
            let inputs: Vec<Option<Arc<Value>>> =
                inputs.iter().map(|v| Some(Arc::new(v.clone()))).collect();
            let e = executor(1);
            let (wall, cpu) = (Instant::now(), thread_cpu_s());
            let out = e.run_op(def, &vals, size, inputs);
            let s = if cpu_time {
                thread_cpu_s() - cpu
            } else {
                wall.elapsed().as_secs_f64()
            };
            out.ok().map(|_| s)
        };
        run()?;
        let seconds = (0..3).filter_map(|_| run()).fold(f64::INFINITY, f64::min);
        let label = match shape.dims {
            3 => format!("{}³", shape.width()),
            _ => format!("{}²", shape.width()),
        };
        return Some(Row {
            what: format!("{} ({what}, {label})", def.name),
            fuel,
            seconds,
        });
    }
    None
}
