//! Per-sample operators (T1, T4) beside a memcpy of the same output bytes (RGBA, 16 bytes per
//! pixel). Throughput is in pixels.
//!
//! `cargo bench -p grotto-runtime-bench --bench per_sample`

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use grotto_runtime_bench::{label, per_sample_cases, samples, square};

#[path = "../common/crit.rs"]
mod crit;

fn per_sample(c: &mut Criterion) {
    for n in [256, 1024] {
        let out = square(n, 4);
        let mut g = c.benchmark_group(format!("per_sample_{}_rgba", label(out)));
        g.throughput(Throughput::Elements(samples(out)));
        crit::memcpy(&mut g, BenchmarkId::new("memcpy", "t1"), out);
        for (name, call, fields) in per_sample_cases(n) {
            for threads in [1, 2] {
                let id = BenchmarkId::new(name, format!("t{threads}"));
                crit::in_place(&mut g, id, &call, &fields, threads);
            }
        }
        g.finish();
    }
}

criterion_group! {
    name = benches;
    config = crit::config();
    targets = per_sample
}
criterion_main!(benches);
