//! Volume to mesh (G2–G6) beside peer crates, side by side in one run. Throughput is in voxels
//! (Mvox/s), since fast-surface-nets is another algorithm (one vertex per surface cell) and
//! triangle counts differ.
//!
//! - ours: `marching_cubes` and `marching_tetrahedra` through `Executor::run_op`, at their
//!   defaults: smoothed, welded, gradient normals (unit length), one and two threads;
//! - `fast-surface-nets` 0.2: welded, with its (unnormalised) normals, reusing its buffer;
//! - `mcubes` 0.1 (marching cubes, a triangle soup with normals), timing `generate` only;
//! - `isosurface` 0.0.4 (marching cubes, welded by its index cache, normals from a grid
//!   central difference we provide as its `HermiteSource`).
//!
//! Volumes: a sphere (radius 0.35 of the side) and smooth value noise (hash3, two octaves), at
//! 64³ and 128³; ours also at 32³ and 256³ to show the cost is linear in voxels.
//!
//! `cargo bench -p grotto-runtime-bench --bench geometry`

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: benchmark code

use std::sync::Arc;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use grotto_runtime::encode::ParamValue;
use grotto_runtime::{Field, Shape, Value, ops};

#[path = "../common/volumes.rs"]
mod volumes;
use volumes::{SurfaceNets, THRESHOLD, noise, sphere};

/// Ours, through the operator list, as a program would run it.
struct Ours {
    volume: Arc<Value>,
}

impl Ours {
    fn new(n: usize, data: &[f32]) -> Self {
        let shape = Shape::new(3, [n as u32; 3], 1);
        let field = Field::from_vec(shape, data.to_vec()).unwrap();
        Ours {
            volume: Arc::new(Value::Field(field)),
        }
    }

    fn run(&self, name: &str, threads: usize) -> usize {
        let def = ops::by_name(name).unwrap();
        let params = [
            ParamValue::Num(THRESHOLD),
            ParamValue::Num(1.0),
            ParamValue::Num(3.0),
        ];
        let out = grotto_runtime_bench::executor(threads)
            .run_op(def, &params, None, vec![Some(self.volume.clone())])
            .unwrap();
        out.mesh().unwrap().triangle_count()
    }
}

/// mcubes: its `MarchingCubes` holds the volume; `generate` is timed.
fn mcubes_of(n: usize, data: &[f32]) -> mcubes::MarchingCubes {
    let s = n as f32;
    mcubes::MarchingCubes::new(
        (n, n, n),
        (s, s, s),
        (s, s, s),
        Default::default(),
        data.to_vec(),
        THRESHOLD,
    )
    .unwrap()
}

/// isosurface 0.0.4 samples a `Source` at `i / (n − 1)`: the grid, negated so inside is
/// negative, and a central difference of the grid as its normals.
struct Grid {
    n: usize,
    sdf: Vec<f32>,
}

impl Grid {
    fn at(&self, x: f32, y: f32, z: f32) -> f32 {
        let m = (self.n - 1) as f32;
        let i = |v: f32| ((v * m).round().max(0.0) as usize).min(self.n - 1);
        self.sdf[(i(z) * self.n + i(y)) * self.n + i(x)]
    }
}

impl isosurface::source::Source for Grid {
    fn sample(&self, x: f32, y: f32, z: f32) -> f32 {
        self.at(x, y, z)
    }
}

impl isosurface::source::HermiteSource for Grid {
    fn sample_normal(&self, x: f32, y: f32, z: f32) -> isosurface::math::Vec3 {
        let e = 1.0 / (self.n - 1) as f32;
        isosurface::math::Vec3::new(
            self.at(x + e, y, z) - self.at(x - e, y, z),
            self.at(x, y + e, z) - self.at(x, y - e, z),
            self.at(x, y, z + e) - self.at(x, y, z - e),
        )
    }
}

fn compare(c: &mut Criterion) {
    for n in [64usize, 128] {
        for (shape, data) in [("sphere", sphere(n)), ("noise", noise(n))] {
            let mut g = c.benchmark_group(format!("surface_{shape}_{n}"));
            g.throughput(Throughput::Elements((n * n * n) as u64));
            let ours = Ours::new(n, &data);
            for name in ["marching_cubes", "marching_tetrahedra"] {
                for threads in [1, 2] {
                    g.bench_function(BenchmarkId::new(name, format!("t{threads}")), |b| {
                        b.iter(|| ours.run(name, threads))
                    });
                }
            }
            let mut nets = SurfaceNets::new(n, &data);
            g.bench_function(BenchmarkId::new("fast_surface_nets", "t1"), |b| {
                b.iter(|| nets.run())
            });
            let mc = mcubes_of(n, &data);
            g.bench_function(BenchmarkId::new("mcubes", "t1"), |b| {
                b.iter(|| mc.generate(mcubes::MeshSide::OutsideOnly).indices.len())
            });
            let source = Grid {
                n,
                sdf: data.iter().map(|d| THRESHOLD - d).collect(),
            };
            let mut iso = isosurface::marching_cubes::MarchingCubes::new(n);
            g.bench_function(BenchmarkId::new("isosurface", "t1"), |b| {
                b.iter(|| {
                    let (mut vertices, mut indices) = (Vec::new(), Vec::new());
                    iso.extract_with_normals(&source, &mut vertices, &mut indices);
                    indices.len()
                })
            });
            g.finish();
        }
    }
}

/// Ours from 32³ to 256³: Mvox/s should stay flat (cost linear in voxels).
fn scaling(c: &mut Criterion) {
    for (shape, make) in [
        ("sphere", sphere as fn(usize) -> Vec<f32>),
        ("noise", noise),
    ] {
        let mut g = c.benchmark_group(format!("surface_scaling_{shape}"));
        for n in [32usize, 64, 128, 256] {
            let ours = Ours::new(n, &make(n));
            g.throughput(Throughput::Elements((n * n * n) as u64));
            for threads in [1, 2] {
                g.bench_function(
                    BenchmarkId::new(format!("mc_{n}"), format!("t{threads}")),
                    |b| b.iter(|| ours.run("marching_cubes", threads)),
                );
            }
        }
        g.finish();
    }
}

fn config() -> Criterion {
    Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
}

criterion_group! {
    name = benches;
    config = config();
    targets = compare, scaling
}
criterion_main!(benches);
