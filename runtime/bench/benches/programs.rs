//! Whole programs through `Encoder` → `Program::load` → `Executor::run`: the sky of §3.9
//! (sky → sun → clouds on a 256² cube map) and a small texture tree (perlin, gradient, voronoi,
//! blur, multiply, displace, normal map). Throughput is in output samples of one output
//! (cube-map texels for the sky, pixels for the texture). Loading is not timed.
//!
//! `cargo bench -p grotto-runtime-bench --bench programs`

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use grotto_runtime_bench::{load, run_program, sky_program, texture_program};

#[path = "../common/crit.rs"]
mod crit;

fn sky(c: &mut Criterion) {
    let face = 256u32;
    let program = load(&sky_program(face));
    let mut g = c.benchmark_group("sky_sun_clouds_6×256²");
    g.throughput(Throughput::Elements(6 * u64::from(face) * u64::from(face)));
    for threads in [1, 2] {
        g.bench_function(BenchmarkId::new("program", format!("t{threads}")), |b| {
            b.iter_with_large_drop(|| run_program(&program, threads))
        });
    }
    g.finish();
}

fn texture(c: &mut Criterion) {
    let mut g = c.benchmark_group("texture_tree");
    for n in [256u32, 1024] {
        let program = load(&texture_program(n));
        g.throughput(Throughput::Elements(u64::from(n) * u64::from(n)));
        for threads in [1, 2] {
            g.bench_function(
                BenchmarkId::new(format!("{n}²"), format!("t{threads}")),
                |b| b.iter_with_large_drop(|| run_program(&program, threads)),
            );
        }
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = crit::config();
    targets = sky, texture
}
criterion_main!(benches);
