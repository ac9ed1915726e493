//! Two threads against one on the big cases, side by side in one group per case: Perlin fBm,
//! Voronoi F1, a 16-pixel blur, an add (all 1024²) and the texture tree at 1024².
//! Results are bit-identical whatever the thread count; only the time may change.
//!
//! `cargo bench -p grotto-runtime-bench --bench threads`

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use grotto_runtime_bench::{
    Call, blur_radius, input_field, load, run_program, samples, square, texture_program,
};

#[path = "../common/crit.rs"]
mod crit;

const N: u32 = 1024;

fn threads(c: &mut Criterion) {
    let grey = square(N, 1);
    let rgba = square(N, 4);
    let mut g = c.benchmark_group("threads_1024²");
    g.throughput(Throughput::Elements(samples(grey)));

    let perlin = Call::new("perlin")
        .num("frequency", 4.0)
        .num("octaves", 6.0);
    let voronoi = Call::new("voronoi").num("count", 256.0);
    for threads in [1, 2] {
        g.bench_function(BenchmarkId::new("perlin fbm6", threads), |b| {
            b.iter_with_large_drop(|| perlin.generate(threads, grey))
        });
        g.bench_function(BenchmarkId::new("voronoi F1 256", threads), |b| {
            b.iter_with_large_drop(|| voronoi.generate(threads, grey))
        });
    }

    let blur = Call::new("blur").num("radius", blur_radius(16, N));
    let image = [input_field(rgba, 1)];
    let add = Call::new("add");
    let pair = [input_field(rgba, 1), input_field(rgba, 2)];
    for threads in [1, 2] {
        crit::in_place(
            &mut g,
            BenchmarkId::new("blur r16px rgba", threads),
            &blur,
            &image,
            threads,
        );
        crit::in_place(
            &mut g,
            BenchmarkId::new("add rgba", threads),
            &add,
            &pair,
            threads,
        );
    }

    let program = load(&texture_program(N));
    for threads in [1, 2] {
        g.bench_function(BenchmarkId::new("texture tree", threads), |b| {
            b.iter_with_large_drop(|| run_program(&program, threads))
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = crit::config();
    targets = threads
}
criterion_main!(benches);
