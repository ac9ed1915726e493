//! Tests of the filters, and helpers the warp tests share: run one operator on given fields, make
//! test patterns, and write PNGs to look at (set `GROTTO_PNG=1`; files go to `/tmp/grotto-*.png`).

extern crate std;

use alloc::sync::Arc;
use alloc::vec;
use alloc::vec::Vec;

use crate::encode::ParamValue;
use crate::field::{Field, Shape, Value, ValueType};
use crate::ops::def::{InferCtx, OpCtx};
use crate::ops::{OpDef, by_opcode};
use crate::par::Par;
use crate::{Encoder, Executor, Limits, Program};

use super::SLOPE_UNIT;

/// Runs operator `opcode` on `inputs` with decoded parameter lanes, as the executor would.
pub(crate) fn apply(opcode: u8, lanes: &[f32], inputs: &[&Field], threads: usize) -> Field {
    let def = by_opcode(opcode).unwrap();
    let types: Vec<Option<ValueType>> = inputs
        .iter()
        .map(|f| Some(ValueType::field(f.shape())))
        .collect();
    let ictx = InferCtx {
        size: None,
        max_triangles: u32::MAX,
        limits: &Limits::default(),
        inputs: &types,
        params: lanes,
    };
    let inferred = (def.infer)(&ictx).unwrap();
    let mut slots: Vec<Option<Arc<Value>>> = inputs
        .iter()
        .map(|f| Some(Arc::new(Value::Field((*f).clone()))))
        .collect();
    let mut ctx = OpCtx {
        params: lanes,
        inputs: &mut slots,
        out: inferred.ty,
        par: Par::new(threads),
        pool: &crate::exec::Pool::default(),
    };
    let value = (def.run)(&mut ctx).unwrap();
    assert_eq!(value.value_type(), inferred.ty);
    match value {
        Value::Field(f) | Value::Cube(f) => f,
        _ => panic!("a filter made something other than a field"),
    }
}

/// A field from a function of (x, y, z, channel).
pub(crate) fn from_fn(shape: Shape, f: impl Fn(usize, usize, usize, usize) -> f32) -> Field {
    let [w, h, _] = shape.size.map(|s| s as usize);
    let ch = usize::from(shape.channels);
    let n = shape.values().unwrap() as usize;
    let data = (0..n)
        .map(|i| {
            let s = i / ch;
            f(s % w, s / w % h, s / (w * h), i % ch)
        })
        .collect();
    Field::from_vec(shape, data).unwrap()
}

/// White noise in [0, 1) from the R1 generator. (Not `hash3` per index: LLVM 22's loop vectoriser
/// recurses exponentially on that chain of multiplies and the build never ends.)
pub(crate) fn noise(shape: Shape, seed: u32) -> Field {
    let mut g = crate::rng::Lcg::new(seed);
    let data = (0..shape.values().unwrap()).map(|_| g.next_f32()).collect();
    Field::from_vec(shape, data).unwrap()
}

/// Writes slice 0 of `f` as an 8-bit PNG (values clamped to [0, 1]) when `GROTTO_PNG` is set.
pub(crate) fn save_png(name: &str, f: &Field) {
    if std::env::var_os("GROTTO_PNG").is_none() {
        return;
    }
    let s = f.shape();
    let (w, h, ch) = (s.width(), s.height(), usize::from(s.channels));
    let (colour, out_ch) = match ch {
        1 => (png::ColorType::Grayscale, 1),
        4 => (png::ColorType::Rgba, 4),
        _ => (png::ColorType::Rgb, 3),
    };
    let mut bytes = Vec::new();
    for px in f.data()[..(w * h) as usize * ch].chunks_exact(ch) {
        for c in 0..out_ch {
            let v = px.get(c).copied().unwrap_or(0.0);
            bytes.push((v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8);
        }
    }
    let path = std::format!("/tmp/grotto-{name}.png");
    let file = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
    let mut enc = png::Encoder::new(file, w, h);
    enc.set_color(colour);
    enc.set_depth(png::BitDepth::Eight);
    enc.write_header()
        .unwrap()
        .write_image_data(&bytes)
        .unwrap();
    std::println!("wrote {path}");
}

const BLUR: u8 = 0x22;
const EDGES: u8 = 0x23;
const CONVOLVE: u8 = 0x24;

fn op(opcode: u8) -> &'static OpDef {
    by_opcode(opcode).unwrap()
}

#[test]
fn edges_of_a_constant_are_zero_and_alpha_is_kept() {
    for shape in [
        Shape::d2(17, 9, 4),
        Shape::new(1, [33, 1, 1], 1),
        Shape::new(3, [8, 6, 5], 2),
    ] {
        let f = from_fn(shape, |_, _, _, c| [0.3, 0.6, 0.9, 0.7][c]);
        let out = apply(EDGES, &[4.0], &[&f], 2);
        for px in out.data().chunks_exact(usize::from(shape.channels)) {
            assert_eq!(&px[..3.min(px.len())], &[0.0, 0.0, 0.0][..3.min(px.len())]);
            if px.len() == 4 {
                assert_eq!(px[3], 0.7);
            }
        }
    }
}

#[test]
fn edges_measure_the_slope_per_unit_of_texture() {
    // v = A·sin(2πx/w): |dv/du| = 2πA·|cos|; Sobel's difference over two samples sees
    // sin(2π/w)/(2π/w) of it. The same field at two resolutions gives the same values.
    for w in [64, 256] {
        let a = 0.4;
        let f = from_fn(Shape::d2(w, 8, 1), |x, _, _, _| {
            a * libm::sinf(core::f32::consts::TAU * x as f32 / w as f32)
        });
        let out = apply(EDGES, &[2.0], &[&f], 1);
        let step = core::f32::consts::TAU / w as f32;
        for x in 0..w {
            let slope = core::f32::consts::TAU * a * libm::cosf(step * x as f32);
            let want = 2.0 * SLOPE_UNIT * libm::fabsf(slope) * libm::sinf(step) / step;
            let got = out.at(x as i64, 3, 0, 0);
            assert!((got - want).abs() < 1e-4, "w {w} x {x}: {got} vs {want}");
        }
    }
}

#[test]
fn edges_in_1d_and_3d_are_central_differences() {
    let f = from_fn(Shape::new(3, [8, 8, 8], 1), |x, y, z, _| {
        (x * x + 2 * y + 3 * z * z) as f32 * 0.01
    });
    let out = apply(EDGES, &[1.0], &[&f], 1);
    let v = |x: i64, y: i64, z: i64| f.at(x, y, z, 0);
    let (x, y, z) = (3, 4, 5);
    let g = [
        (v(x + 1, y, z) - v(x - 1, y, z)) * 4.0,
        (v(x, y + 1, z) - v(x, y - 1, z)) * 4.0,
        (v(x, y, z + 1) - v(x, y, z - 1)) * 4.0,
    ];
    let want = libm::sqrtf(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]) * SLOPE_UNIT;
    assert!((out.at(x, y, z, 0) - want).abs() < 1e-6);
    let line = from_fn(Shape::new(1, [16, 1, 1], 1), |x, _, _, _| (x % 4) as f32);
    let out = apply(EDGES, &[1.0], &[&line], 1);
    // x = 0: (v[1] − v[15]) = 1 − 3 = −2, times 16/2, magnitude 16·SLOPE_UNIT.
    assert_eq!(out.data()[0], 16.0 * SLOPE_UNIT);
}

fn kernel_lanes(dims: u8, taps: u8, weights: &[f32]) -> Vec<f32> {
    let mut lanes = vec![f32::from(dims), f32::from(taps)];
    lanes.extend_from_slice(weights);
    lanes
}

#[test]
fn the_identity_kernel_is_the_identity() {
    let f = noise(Shape::d2(31, 17, 3), 1);
    let mut w = [0.0; 9];
    w[4] = 1.0;
    assert_eq!(apply(CONVOLVE, &kernel_lanes(2, 3, &w), &[&f], 2), f);
}
#[test]
fn the_identity_kernel_is_the_identity_b() {
    let f = noise(Shape::new(3, [6, 5, 4], 1), 2);
    let mut w = [0.0; 27];
    w[13] = 1.0;
    assert_eq!(apply(CONVOLVE, &kernel_lanes(3, 3, &w), &[&f], 1), f);
}

#[test]
fn a_shifted_delta_is_a_wrapped_shift() {
    let f = noise(Shape::d2(13, 7, 2), 3);
    // Tap (x = 2, y = 0) of a 5×5 kernel reads offset (0, −2).
    let mut w = [0.0; 25];
    w[2] = 1.0;
    let out = apply(CONVOLVE, &kernel_lanes(2, 5, &w), &[&f], 3);
    for y in 0..7 {
        for x in 0..13 {
            for c in 0..2 {
                assert_eq!(out.at(x, y, 0, c), f.at(x, y - 2, 0, c));
            }
        }
    }
    // Tap 6 of a 7-tap 1D kernel reads offset +3; on a 4-sample line that wraps.
    let line = noise(Shape::new(1, [4, 1, 1], 1), 4);
    let mut w = [0.0; 7];
    w[6] = 1.0;
    let out = apply(CONVOLVE, &kernel_lanes(1, 7, &w), &[&line], 1);
    for x in 0..4 {
        assert_eq!(out.at(x, 0, 0, 0), line.at(x + 3, 0, 0, 0));
    }
}

#[test]
fn convolution_sums_in_kernel_order_and_keeps_alpha() {
    let f = noise(Shape::d2(9, 6, 4), 5);
    let w = [0.5, -1.0, 0.25, 2.0, 0.0, 1.0, -0.5, 0.125, 3.0];
    let out = apply(CONVOLVE, &kernel_lanes(2, 3, &w), &[&f], 2);
    for (x, y) in [(0, 0), (8, 5), (4, 2)] {
        for c in 0..3 {
            let mut want = 0.0f32;
            for (q, wq) in w.iter().enumerate() {
                if *wq != 0.0 {
                    let (dx, dy) = (q as i64 % 3 - 1, q as i64 / 3 - 1);
                    want += wq * f.at(x + dx, y + dy, 0, c);
                }
            }
            assert_eq!(out.at(x, y, 0, c), want);
        }
        assert_eq!(out.at(x, y, 0, 3), f.at(x, y, 0, 3));
    }
}

#[test]
fn blur_runs_through_the_operator() {
    let f = noise(Shape::d2(64, 32, 1), 9);
    let out = apply(BLUR, &[0.0625, 3.0], &[&f], 2);
    assert_eq!(out, super::box_blur_reference(&f, 0.0625, 3));
}

/// Encodes `size`, white noise, then `ops` (each at defaults except the given parameters).
fn program(dims: u8, size: [u32; 3], ops: &[(u8, &[ParamValue<'_>])]) -> Vec<u8> {
    let mut e = Encoder::new();
    e.size(dims, size);
    e.op_defaults(op(0x10), 0).unwrap();
    for (code, params) in ops {
        if params.is_empty() {
            e.op_defaults(op(*code), 0).unwrap();
        } else {
            e.op(op(*code), 0, params).unwrap();
        }
    }
    e.output();
    e.finish()
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let num = ParamValue::Num;
    let kernel = ParamValue::Kernel {
        dims: 2,
        taps: 3,
        weights: &[1.0, 2.0, 1.0, 0.0, 0.0, 0.0, -1.0, -2.0, -1.0],
    };
    let cases = [
        program(2, [256, 200, 1], &[(BLUR, &[num(0.1), num(3.0)])]),
        program(3, [32, 24, 70], &[(BLUR, &[num(0.25), num(2.0)])]),
        program(2, [64, 64, 1], &[(EDGES, &[]), (CONVOLVE, &[kernel])]),
    ];
    for bytes in &cases {
        let program = Program::load(bytes, &Limits::default()).unwrap();
        let one = Executor::with_threads(1).run(&program).unwrap();
        for threads in [2, 5] {
            assert_eq!(Executor::with_threads(threads).run(&program).unwrap(), one);
        }
    }
}

#[test]
fn a_blurred_constant_is_the_constant_end_to_end() {
    let mut e = Encoder::new();
    e.size(2, [64, 64, 1]);
    e.op_defaults(op(0x14), 0).unwrap();
    e.op(op(BLUR), 0, &[ParamValue::Num(0.2), ParamValue::Num(3.0)])
        .unwrap();
    e.output();
    let program = Program::load(&e.finish(), &Limits::default()).unwrap();
    let out = Executor::with_threads(2).run(&program).unwrap();
    let c = crate::codec::unorm8(128);
    for px in out[0].field().unwrap().data().chunks_exact(4) {
        assert_eq!(px, &[c, c, c, 1.0]);
    }
}

fn mean_and_deviation(values: &[f32]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().map(|v| f64::from(*v)).sum::<f64>() / n;
    let var = values
        .iter()
        .map(|v| (f64::from(*v) - mean).powi(2))
        .sum::<f64>()
        / n;
    (mean, var.sqrt())
}

/// What the pictures of blurred noise show, checked (set `GROTTO_PNG=1` to look at them:
/// blurred white noise, 1 and 3 passes, grey and colour, and the edges of a blurred noise):
/// a box blur keeps the mean (its weights sum to 1 and it wraps), each pass smooths more, colour
/// channels blur independently, and edges grow with contrast.
#[test]
fn blurred_noise_keeps_its_mean_smooths_per_pass_and_edges_follow_contrast() {
    let grey = noise(Shape::d2(256, 256, 1), 7);
    save_png("noise", &grey);
    let once = apply(BLUR, &[0.02, 1.0], &[&grey], 2);
    save_png("blur1", &once);
    let smooth = apply(BLUR, &[0.02, 3.0], &[&grey], 2);
    save_png("blur3", &smooth);
    let (m0, d0) = mean_and_deviation(grey.data());
    let (m1, d1) = mean_and_deviation(once.data());
    let (m3, d3) = mean_and_deviation(smooth.data());
    for m in [m1, m3] {
        assert!((m - m0).abs() < 1e-4, "the mean moved: {m0} → {m}");
    }
    assert!(
        d0 > 2.0 * d1 && d1 > d3 && d3 > 0.0,
        "deviations {d0} {d1} {d3}"
    );

    let colour = noise(Shape::d2(256, 256, 4), 8);
    let blurred = apply(BLUR, &[0.05, 3.0], &[&colour], 2);
    save_png("blur_rgba", &blurred);
    for c in 0..4 {
        let channel = from_fn(Shape::d2(256, 256, 1), |x, y, _, _| {
            colour.at(x as i64, y as i64, 0, c)
        });
        let alone = apply(BLUR, &[0.05, 3.0], &[&channel], 2);
        for (i, v) in alone.data().iter().enumerate() {
            let w = blurred.data()[i * 4 + c];
            assert!(
                (v - w).abs() < 1e-5,
                "channel {c} sample {i}: {v} alone, {w} in colour"
            );
        }
    }

    // Stretch the blurred noise's contrast so its edges show: 8× the contrast, stronger edges.
    let wide = from_fn(smooth.shape(), |x, y, _, _| {
        (smooth.at(x as i64, y as i64, 0, 0) - 0.5) * 8.0 + 0.5
    });
    let edges_wide = apply(EDGES, &[1.0], &[&wide], 2);
    save_png("edges", &edges_wide);
    let edges_smooth = apply(EDGES, &[1.0], &[&smooth], 2);
    let (e_wide, _) = mean_and_deviation(edges_wide.data());
    let (e_smooth, _) = mean_and_deviation(edges_smooth.data());
    assert!(
        e_smooth > 0.0 && e_wide > 2.0 * e_smooth,
        "edges {e_smooth} → {e_wide}"
    );
}
