//! Voronoi distance fields (V1–V3) beside noise-rs `Worley` and simdnoise `cellular_2d`.
//! Throughput is in samples (pixels or voxels).
//!
//! `cargo bench -p grotto-runtime-bench --bench voronoi`

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use grotto_runtime_bench::{Call, cube, label, samples, square};

#[path = "../common/crit.rs"]
mod crit;
#[path = "../common/peers.rs"]
mod peers;

/// `mode`: 0 = F1, 1 = F2, 2 = F2 − F1.
fn voronoi(count: u32, mode: u32) -> Call {
    Call::new("voronoi")
        .num("seed", 1.0)
        .num("count", count as f32)
        .num("mode", mode as f32)
}

/// F1 with 256 cells at every size, on one and two threads.
fn sizes_and_threads(c: &mut Criterion) {
    let call = voronoi(256, 0);
    let mut g = c.benchmark_group("voronoi_f1_256");
    for shape in [square(256, 1), square(1024, 1), cube(64), cube(128)] {
        g.throughput(Throughput::Elements(samples(shape)));
        for threads in [1, 2] {
            g.bench_with_input(
                BenchmarkId::new(label(shape), format!("t{threads}")),
                &shape,
                |b, &shape| b.iter_with_large_drop(|| call.generate(threads, shape)),
            );
        }
    }
    g.finish();
}

/// Cell counts and distance modes at 1024², one thread.
fn counts_and_modes(c: &mut Criterion) {
    let shape = square(1024, 1);
    let mut g = c.benchmark_group("voronoi_1024²");
    g.throughput(Throughput::Elements(samples(shape)));
    for (name, count, mode) in [
        ("F1 16 cells", 16, 0),
        ("F1 256 cells", 256, 0),
        ("F1 4096 cells", 4096, 0),
        ("F2-F1 256 cells", 256, 2),
        ("F2-F1 4096 cells", 4096, 2),
    ] {
        let call = voronoi(count, mode);
        g.bench_function(name, |b| b.iter_with_large_drop(|| call.generate(1, shape)));
    }
    g.finish();
}

/// About 256 cells over the same 1024² grid, F1 distance, one thread.
fn voronoi_vs_peers(c: &mut Criterion) {
    const N: usize = 1024;
    const CELLS: u32 = 256;
    let shape = square(N as u32, 1);
    let call = voronoi(CELLS, 0);
    let mut g = c.benchmark_group("voronoi_vs_peers_1024²");
    g.throughput(Throughput::Elements(samples(shape)));
    g.bench_function("grotto F1 256 cells", |b| {
        b.iter_with_large_drop(|| call.generate(1, shape))
    });
    g.bench_function("noise-rs Worley 16×16", |b| {
        b.iter_with_large_drop(|| peers::noise_rs_worley(black_box(N), CELLS))
    });
    g.bench_function("simdnoise cellular_2d 16×16", |b| {
        b.iter_with_large_drop(|| peers::simdnoise_cellular(black_box(N), CELLS))
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = crit::config();
    targets = sizes_and_threads, counts_and_modes, voronoi_vs_peers
}
criterion_main!(benches);
