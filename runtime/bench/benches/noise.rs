//! Noise generators: Perlin fBm (R2) beside noise-rs, FastNoiseLite and simdnoise; midpoint
//! displacement (R3) and white noise (R1). Throughput is in samples (pixels or voxels).
//!
//! `cargo bench -p grotto-runtime-bench --bench noise`

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use grotto_runtime::Shape;
use grotto_runtime_bench::{Call, cube, label, samples, square};

#[path = "../common/crit.rs"]
mod crit;
#[path = "../common/peers.rs"]
mod peers;

const SHAPES: [fn() -> Shape; 4] = [
    || square(256, 1),
    || square(1024, 1),
    || cube(64),
    || cube(128),
];

fn perlin() -> Call {
    Call::new("perlin")
        .num("seed", 1.0)
        .num("frequency", peers::FREQUENCY)
        .num("octaves", f32::from(peers::OCTAVES))
}

/// One generator at every size, on one and two threads.
fn sizes_and_threads(c: &mut Criterion, group: &str, call: &Call, shapes: &[Shape]) {
    let mut g = c.benchmark_group(group);
    for &shape in shapes {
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

fn generators(c: &mut Criterion) {
    let all: Vec<Shape> = SHAPES.iter().map(|s| s()).collect();
    sizes_and_threads(c, "perlin_fbm6_f4", &perlin(), &all);
    sizes_and_threads(c, "midpoint", &Call::new("midpoint").num("seed", 1.0), &all);
    sizes_and_threads(
        c,
        "white_noise",
        &Call::new("white_noise").num("seed", 1.0),
        &all[..2],
    );
}

/// The same 1024² grid, one thread, 6 octaves, 4 base cells across.
fn perlin_vs_peers(c: &mut Criterion) {
    const N: usize = 1024;
    let shape = square(N as u32, 1);
    let call = perlin();
    let mut g = c.benchmark_group("perlin_vs_peers_1024²");
    g.throughput(Throughput::Elements(samples(shape)));
    g.bench_function("grotto", |b| {
        b.iter_with_large_drop(|| call.generate(1, shape))
    });
    g.bench_function("noise-rs Fbm<Perlin>", |b| {
        b.iter_with_large_drop(|| peers::noise_rs_fbm(black_box(N)))
    });
    g.bench_function("FastNoiseLite Perlin FBm", |b| {
        b.iter_with_large_drop(|| peers::fastnoise_fbm(black_box(N)))
    });
    g.bench_function("simdnoise fbm_2d", |b| {
        b.iter_with_large_drop(|| peers::simdnoise_fbm(black_box(N)))
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = crit::config();
    targets = generators, perlin_vs_peers
}
criterion_main!(benches);
