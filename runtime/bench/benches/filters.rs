//! Convolutions (T2) and local transforms (T3, T5), each beside a memcpy of the same image bytes.
//! Throughput is in samples (pixels or voxels), so a filter and its memcpy read the same way.
//!
//! `cargo bench -p grotto-runtime-bench --bench filters`

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use grotto_runtime::Shape;
use grotto_runtime_bench::{
    Call, SHARPEN_3X3, blur_radius, cube, input_field, label, samples, square,
};

#[path = "../common/crit.rs"]
mod crit;

fn channels_name(shape: Shape) -> &'static str {
    match shape.channels {
        1 => "grey",
        4 => "rgba",
        _ => "other",
    }
}

/// One blur pass at radii 1, 4, 16 and 64 samples, grey and RGBA, 256² and 1024², one and two
/// threads; the radius is `px / n` of the size, so at 1024² it is 1, 4, 16 and 64 pixels.
fn blur_2d(c: &mut Criterion) {
    for n in [256, 1024] {
        for channels in [1, 4] {
            let shape = square(n, channels);
            let field = input_field(shape, 1);
            let mut g =
                c.benchmark_group(format!("blur_{}_{}", label(shape), channels_name(shape)));
            g.throughput(Throughput::Elements(samples(shape)));
            crit::memcpy(&mut g, BenchmarkId::new("memcpy", "t1"), shape);
            for px in [1, 4, 16, 64] {
                let call = Call::new("blur")
                    .num("radius", blur_radius(px, n))
                    .num("passes", 1.0);
                for threads in [1, 2] {
                    let id = BenchmarkId::new(format!("r{px}px"), format!("t{threads}"));
                    crit::in_place(&mut g, id, &call, std::slice::from_ref(&field), threads);
                }
            }
            g.finish();
        }
    }
}

/// One blur pass of radius 4 samples on grey volumes.
fn blur_3d(c: &mut Criterion) {
    let mut g = c.benchmark_group("blur_3d_grey_r4");
    for n in [64, 128] {
        let shape = cube(n);
        let field = input_field(shape, 1);
        let call = Call::new("blur")
            .num("radius", blur_radius(4, n))
            .num("passes", 1.0);
        g.throughput(Throughput::Elements(samples(shape)));
        crit::memcpy(
            &mut g,
            BenchmarkId::new(format!("memcpy {}", label(shape)), "t1"),
            shape,
        );
        for threads in [1, 2] {
            let id = BenchmarkId::new(label(shape), format!("t{threads}"));
            crit::in_place(&mut g, id, &call, std::slice::from_ref(&field), threads);
        }
    }
    g.finish();
}

/// Edge detection and a 3×3 convolution, grey and RGBA, beside memcpy.
fn edges_and_convolve(c: &mut Criterion) {
    let edges = Call::new("edges");
    let convolve = Call::new("convolve").kernel("kernel", 2, 3, &SHARPEN_3X3);
    for n in [256, 1024] {
        for channels in [1, 4] {
            let shape = square(n, channels);
            let field = input_field(shape, 1);
            let mut g = c.benchmark_group(format!(
                "edges_convolve3x3_{}_{}",
                label(shape),
                channels_name(shape)
            ));
            g.throughput(Throughput::Elements(samples(shape)));
            crit::memcpy(&mut g, BenchmarkId::new("memcpy", "t1"), shape);
            for threads in [1, 2] {
                for (name, call) in [("edges", &edges), ("convolve 3x3", &convolve)] {
                    let id = BenchmarkId::new(name, format!("t{threads}"));
                    crit::in_place(&mut g, id, call, std::slice::from_ref(&field), threads);
                }
            }
            g.finish();
        }
    }
}

/// Local transform (warp), displace and normal map, beside memcpy of their output bytes.
fn warps(c: &mut Criterion) {
    let warp = Call::new("warp");
    let displace = Call::new("displace");
    let normal = Call::new("normal_map").num("strength", 4.0);
    for n in [256, 1024] {
        let rgba = input_field(square(n, 4), 1);
        let grey = input_field(square(n, 1), 2);
        let mut g = c.benchmark_group(format!("warp_displace_normal_{}", label(rgba.shape())));
        g.throughput(Throughput::Elements(samples(rgba.shape())));
        crit::memcpy(&mut g, BenchmarkId::new("memcpy rgba", "t1"), rgba.shape());
        crit::memcpy(&mut g, BenchmarkId::new("memcpy rgb", "t1"), square(n, 3));
        for threads in [1, 2] {
            let t = format!("t{threads}");
            let warp_in = [grey.clone()];
            crit::in_place(
                &mut g,
                BenchmarkId::new("warp grey", &t),
                &warp,
                &warp_in,
                threads,
            );
            let displace_in = [rgba.clone(), grey.clone()];
            crit::in_place(
                &mut g,
                BenchmarkId::new("displace rgba by grey", &t),
                &displace,
                &displace_in,
                threads,
            );
            crit::in_place(
                &mut g,
                BenchmarkId::new("normal_map grey→rgb", &t),
                &normal,
                &warp_in,
                threads,
            );
        }
        g.finish();
    }
}

criterion_group! {
    name = benches;
    config = crit::config();
    targets = blur_2d, blur_3d, edges_and_convolve, warps
}
criterion_main!(benches);
