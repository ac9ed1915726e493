use alloc::vec::Vec;

use super::*;
use crate::encode::ParamValue;
use crate::{Encoder, Executor, Limits, Program};

const MODES: [VoronoiMode; 3] = [VoronoiMode::F1, VoronoiMode::F2, VoronoiMode::F2MinusF1];

fn par(threads: usize) -> Par<'static> {
    Par::new(threads)
}

/// The accelerated field for `points`, checked against the brute force bit for bit.
fn check_same(shape: Shape, points: &[[f32; 3]], mode: VoronoiMode, what: &str) -> Field {
    let fast = voronoi_field(shape, points, mode, Par::SERIAL).unwrap();
    let slow = voronoi_brute_force(shape, points, mode).unwrap();
    let (a, b) = (fast.data(), slow.data());
    assert_eq!(a.len(), b.len());
    if let Some(i) = (0..a.len()).find(|&i| a[i].to_bits() != b[i].to_bits()) {
        panic!(
            "{what} {mode:?}: sample {i} is {} accelerated, {} brute force",
            a[i], b[i]
        );
    }
    fast
}

#[test]
fn accelerated_equals_brute_force_bit_for_bit() {
    let shapes = [
        Shape::d2(64, 64, 1),
        Shape::d2(100, 37, 1),
        Shape::d2(7, 130, 1),
        Shape::d2(1, 1, 1),
        Shape::new(1, [300, 1, 1], 1),
        Shape::new(1, [5, 1, 1], 1),
        Shape::new(3, [24, 20, 16], 1),
        Shape::new(3, [9, 33, 5], 1),
    ];
    for shape in shapes {
        for count in [1u32, 2, 3, 17, 300, 4096] {
            let seeds = if count >= 300 { 0..2 } else { 0..6 };
            for seed in seeds {
                let points = voronoi_points(seed, count, shape).unwrap();
                for mode in MODES {
                    let what = alloc::format!("{shape:?} count {count} seed {seed}");
                    check_same(shape, &points, mode, &what);
                }
            }
        }
    }
}

/// Exact ties everywhere (points on a lattice, duplicates, points on sample positions and at the
/// edges of the torus) must not make the pruning drop a nearest point.
#[test]
fn accelerated_equals_brute_force_on_ties_and_duplicates() {
    let shape = Shape::d2(96, 80, 1);
    let mut points = Vec::new();
    for j in 0..5 {
        for i in 0..6 {
            points.push([i as f32 * 16.0, j as f32 * 16.0, 0.0]);
        }
    }
    points.push([16.0, 16.0, 0.0]);
    points.push([95.999_99, 79.999_99, 0.0]);
    points.push([0.5, 40.0, 0.0]);
    for mode in MODES {
        check_same(shape, &points, mode, "lattice");
        check_same(shape, &points[..2], mode, "two");
        check_same(shape, &[[3.0, 3.0, 0.0]; 2], mode, "duplicate");
    }
    let cube = Shape::new(3, [16, 16, 16], 1);
    let corners: Vec<[f32; 3]> = (0..8)
        .map(|c| {
            [
                (c & 1) as f32 * 8.0,
                (c >> 1 & 1) as f32 * 8.0,
                (c >> 2) as f32 * 8.0,
            ]
        })
        .collect();
    for mode in MODES {
        check_same(cube, &corners, mode, "cube lattice");
    }
}

#[test]
fn thread_count_does_not_change_a_bit() {
    for shape in [Shape::d2(200, 150, 1), Shape::new(3, [20, 12, 40], 1)] {
        let points = voronoi_points(9, 500, shape).unwrap();
        for mode in MODES {
            let one = voronoi_field(shape, &points, mode, par(1)).unwrap();
            let two = voronoi_field(shape, &points, mode, par(2)).unwrap();
            let five = voronoi_field(shape, &points, mode, par(5)).unwrap();
            assert!(one == two && one == five, "{shape:?} {mode:?}");
        }
    }
}

/// The reference against values worked out by hand: one point in 1D gives the tent
/// `min(|x − p|, n − |x − p|)`, normalised by its maximum n/2.
#[test]
fn reference_matches_hand_computed_distances() {
    let shape = Shape::new(1, [8, 1, 1], 1);
    let f1 = voronoi_brute_force(shape, &[[1.0, 0.0, 0.0]], VoronoiMode::F1).unwrap();
    let expected = [1.0, 0.0, 1.0, 2.0, 3.0, 4.0, 3.0, 2.0].map(|v: f32| v / 4.0);
    assert_eq!(f1.data(), &expected);
    // One point: F2 = F1 and F2 − F1 is zero everywhere.
    let f2 = voronoi_brute_force(shape, &[[1.0, 0.0, 0.0]], VoronoiMode::F2).unwrap();
    assert_eq!(f2, f1);
    let d = voronoi_brute_force(shape, &[[1.0, 0.0, 0.0]], VoronoiMode::F2MinusF1).unwrap();
    assert!(d.data().iter().all(|v| *v == 0.0));

    // Two points in 2D on a 10 × 4 torus: at (x, 0), F2 is the larger of the distances to x = 2
    // and x = 5 (wrapping at 10); F2 − F1 is symmetric about both bisectors, x = 3.5 and 8.5.
    let shape = Shape::d2(10, 4, 1);
    let pts = [[2.0, 0.0, 0.0], [5.0, 0.0, 0.0]];
    let f2 = voronoi_brute_force(shape, &pts, VoronoiMode::F2).unwrap();
    let raw_f2: [f32; 10] = core::array::from_fn(|x| {
        let t = |p: f32| (x as f32 - p).abs().min(10.0 - (x as f32 - p).abs());
        t(2.0).max(t(5.0))
    });
    // The largest F2 is at (7, 2) or (0, 2): √(5² + 2²).
    let max_f2 = libm::sqrtf(29.0);
    for x in 0..10 {
        assert_eq!(f2.data()[x], raw_f2[x] / max_f2, "x = {x}");
    }
    let diff = voronoi_brute_force(shape, &pts, VoronoiMode::F2MinusF1).unwrap();
    for row in 0..4 {
        let r = &diff.data()[row * 10..row * 10 + 10];
        assert!(
            r[3] > 0.0 && r[3] == r[4] && r[8] == r[9],
            "row {row}: {r:?}"
        );
    }
    check_same(shape, &pts, VoronoiMode::F2, "two points");
}

#[test]
fn output_lies_in_unit_interval_with_maximum_exactly_one() {
    for (shape, count) in [
        (Shape::d2(128, 96, 1), 40),
        (Shape::new(1, [500, 1, 1], 1), 7),
        (Shape::new(3, [16, 16, 16], 1), 30),
    ] {
        let points = voronoi_points(4, count, shape).unwrap();
        for mode in MODES {
            let f = voronoi_field(shape, &points, mode, Par::SERIAL).unwrap();
            assert!(f.data().iter().all(|v| (0.0..=1.0).contains(v)), "{mode:?}");
            let m = f.data().iter().fold(0.0f32, |a, &b| a.max(b));
            assert_eq!(m, 1.0, "{shape:?} {mode:?}");
            let zeros = f.data().iter().filter(|v| **v == 0.0).count();
            if mode == VoronoiMode::F2 {
                assert_eq!(zeros, 0);
            }
        }
    }
    // A single centre: F2 − F1 is zero everywhere, and the normalisation keeps it zero.
    let shape = Shape::d2(32, 32, 1);
    let points = voronoi_points(1, 1, shape).unwrap();
    let f = voronoi_field(shape, &points, VoronoiMode::F2MinusF1, Par::SERIAL).unwrap();
    assert!(f.data().iter().all(|v| *v == 0.0));
}

/// Mean absolute difference between neighbours along `axis` (stride in samples), split into the
/// wrap-around pair (last → first) and the interior pairs.
fn seam_and_interior(f: &Field, axis: usize) -> (f64, f64) {
    let [w, h, d] = f.shape().size.map(|s| s as usize);
    let n = [w, h, d][axis];
    let (mut seam, mut seams, mut inner, mut inners) = (0.0, 0, 0.0, 0);
    for z in 0..d {
        for y in 0..h {
            for x in 0..w {
                let mut p = [x, y, z];
                let a = f.at(x as i64, y as i64, z as i64, 0);
                p[axis] = (p[axis] + 1) % n;
                let b = f.at(p[0] as i64, p[1] as i64, p[2] as i64, 0);
                let diff = f64::from((a - b).abs());
                if [x, y, z][axis] == n - 1 {
                    seam += diff;
                    seams += 1;
                } else {
                    inner += diff;
                    inners += 1;
                }
            }
        }
    }
    (seam / f64::from(seams), inner / f64::from(inners))
}

/// Averaged over seeds (1D has a single seam pair per field, too few to judge one field by).
#[test]
fn fields_tile_without_a_seam() {
    for (shape, axes, seeds) in [
        (Shape::d2(256, 192, 1), 2, 4),
        (Shape::new(1, [4096, 1, 1], 1), 1, 200),
        (Shape::new(3, [32, 24, 40], 1), 3, 4),
    ] {
        for mode in MODES {
            let (mut seam, mut inner) = ([0.0; 3], [0.0; 3]);
            for seed in 0..seeds {
                let points = voronoi_points(seed, 64, shape).unwrap();
                let f = voronoi_field(shape, &points, mode, Par::SERIAL).unwrap();
                for axis in 0..axes {
                    let (s, i) = seam_and_interior(&f, axis);
                    seam[axis] += s;
                    inner[axis] += i;
                }
            }
            for axis in 0..axes {
                assert!(
                    seam[axis] <= 1.5 * inner[axis],
                    "{shape:?} {mode:?} axis {axis}: seam {} interior {}",
                    seam[axis],
                    inner[axis]
                );
            }
        }
    }
}

#[test]
fn layout_is_resolution_independent() {
    let (small, large) = (Shape::d2(256, 256, 1), Shape::d2(1024, 1024, 1));
    let (ps, pl) = (
        voronoi_points(5, 100, small).unwrap(),
        voronoi_points(5, 100, large).unwrap(),
    );
    // Powers of two scale exactly: the same normalised layout.
    for (a, b) in ps.iter().zip(&pl) {
        assert_eq!([a[0] * 4.0, a[1] * 4.0], [b[0], b[1]]);
    }
    // Where the grids meet, the 1024² distances are 4× the 256² ones, so after normalisation
    // the ratio of the two fields is the same constant (4·max₂₅₆ / max₁₀₂₄ ≤ 1) everywhere.
    let fs = voronoi_field(small, &ps, VoronoiMode::F1, Par::SERIAL).unwrap();
    let fl = voronoi_field(large, &pl, VoronoiMode::F1, Par::SERIAL).unwrap();
    let ratio = |x: usize, y: usize| fl.data()[4 * y * 1024 + 4 * x] / fs.data()[y * 256 + x];
    let (x0, y0) = (0..256 * 256)
        .map(|i| (i % 256, i / 256))
        .find(|&(x, y)| fs.data()[y * 256 + x] > 0.5)
        .unwrap();
    let r0 = ratio(x0, y0);
    assert!((0.98..=1.0 + 1e-6).contains(&r0), "ratio {r0}");
    for y in 0..256 {
        for x in 0..256 {
            if fs.data()[y * 256 + x] > 0.05 {
                let r = ratio(x, y);
                assert!((r - r0).abs() <= 1e-5 * r0, "({x}, {y}): {r} vs {r0}");
            }
        }
    }
}

#[test]
fn points_are_in_range_and_more_cells_keep_the_first() {
    let shape = Shape::new(3, [50, 7, 3], 1);
    let few = voronoi_points(8, 10, shape).unwrap();
    let many = voronoi_points(8, 1000, shape).unwrap();
    assert_eq!(few[..], many[..10]);
    assert!(
        many.iter()
            .all(|p| (0..3).all(|k| (0.0..shape.size[k] as f32).contains(&p[k])))
    );
    let flat = voronoi_points(8, 10, Shape::d2(50, 7, 1)).unwrap();
    assert!(flat.iter().all(|p| p[2] == 0.0));
    assert_ne!(voronoi_points(9, 10, shape).unwrap(), few);
}

#[test]
fn invalid_points_are_refused() {
    let shape = Shape::d2(16, 16, 1);
    for bad in [
        [16.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [f32::NAN, 0.0, 0.0],
        [0.0, 0.0, 0.5],
    ] {
        assert!(voronoi_field(shape, &[bad], VoronoiMode::F1, Par::SERIAL).is_none());
        assert!(voronoi_brute_force(shape, &[bad], VoronoiMode::F1).is_none());
    }
    assert!(voronoi_field(shape, &[], VoronoiMode::F1, Par::SERIAL).is_none());
}

fn run_program(shape: Shape, seed: u8, count: u32, mode: u32, threads: usize) -> Field {
    let mut e = Encoder::new();
    e.size(shape.dims, shape.size);
    let op = crate::ops::by_opcode(0x13).unwrap();
    e.op(
        op,
        0,
        &[
            ParamValue::Num(f32::from(seed)),
            ParamValue::Num(count as f32),
            ParamValue::Num(mode as f32),
        ],
    )
    .unwrap();
    e.output();
    let program = Program::load(&e.finish(), &Limits::default()).unwrap();
    let mut out = Executor::with_threads(threads).run(&program).unwrap();
    let Some(Value::Field(f)) = out.pop() else {
        panic!("no field")
    };
    f
}

#[test]
fn operator_runs_end_to_end_on_any_thread_count() {
    for shape in [
        Shape::d2(120, 64, 1),
        Shape::new(3, [16, 8, 24], 1),
        Shape::new(1, [77, 1, 1], 1),
    ] {
        for mode in 0..3 {
            let one = run_program(shape, 7, 300, mode, 1);
            let two = run_program(shape, 7, 300, mode, 2);
            assert!(one == two, "{shape:?} mode {mode}");
            assert_eq!(one.shape(), shape);
            let points = voronoi_points(7, 300, shape).unwrap();
            let direct = voronoi_brute_force(shape, &points, VoronoiMode::from_index(mode));
            assert!(one == direct.unwrap());
        }
    }
}

/// With `VORONOI_PNG` set, writes F1, F2 and F2 − F1 at 256² (64 cells) to
/// `/tmp/voronoi_{f1,f2,f2-f1}.png` to look at.
#[cfg(feature = "std")]
#[test]
fn write_pngs_when_asked() {
    if std::env::var_os("VORONOI_PNG").is_none() {
        return;
    }
    let shape = Shape::d2(256, 256, 1);
    let points = voronoi_points(3, 64, shape).unwrap();
    for (mode, name) in MODES.iter().zip(["f1", "f2", "f2-f1"]) {
        let f = voronoi_field(shape, &points, *mode, Par::SERIAL).unwrap();
        let bytes: Vec<u8> = f.data().iter().map(|v| (v * 255.0 + 0.5) as u8).collect();
        let file = std::fs::File::create(alloc::format!("/tmp/voronoi_{name}.png")).unwrap();
        let mut enc = png::Encoder::new(std::io::BufWriter::new(file), 256, 256);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Eight);
        enc.write_header()
            .unwrap()
            .write_image_data(&bytes)
            .unwrap();
    }
}

/// The vector square root of the leaves gives `libm::sqrtf`'s bits, across every exponent
/// (subnormals, exact squares and infinity included).
#[test]
fn vector_square_root_matches_libm() {
    let mut bits: Vec<u32> = (0..0x7F80_0000u32).step_by(4099).collect();
    bits.extend([0, 1, 0x7F7F_FFFF, 0x7F80_0000]);
    bits.extend((0..4096u32).map(|i| crate::rng::mix32(i) % 0x7F80_0000));
    bits.extend((0..4096u32).map(|i| ((i * i) as f32).to_bits()));
    for chunk in bits.chunks(16) {
        let mut v = [0.0f32; 16];
        for (x, &b) in v.iter_mut().zip(chunk) {
            *x = f32::from_bits(b);
        }
        let expected = v.map(libm::sqrtf);
        simd::sqrt_lanes(&mut v);
        for l in 0..16 {
            assert_eq!(v[l].to_bits(), expected[l].to_bits(), "√{:e}", expected[l]);
        }
    }
}
