//! Noise generators: white noise (R1), Perlin fBm (R2, in [`super::perlin`]) and midpoint
//! displacement (R3, in [`super::midpoint`]).
//!
//! All three read the size register (1, 2 or 3 dimensions, one channel out), draw every random
//! number from [`crate::rng::hash3`] keyed by the seed and a lattice or sample position (never
//! from a sequential generator, so any sample can be computed alone and rows can run on any
//! thread), and tile: Perlin's lattice and midpoint's interval tree wrap at the tile's edge.
//! Perlin and midpoint place their features at fractions of the tile, so a 256² preview samples
//! the same function as the 1024² result.

use crate::exec::ExecError;
use crate::field::{Value, ValueType};
use crate::rng::{mix32, unit_f32};

use super::def::{InferCtx, Inferred, OpCtx, Params, TypeError};
use super::midpoint::midpoint_field;
use super::perlin::PerlinParams;
#[cfg(feature = "fast")]
use super::perlin_rows::perlin_field;

pub fn infer_white(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    Ok(Inferred::new(ValueType::field(ctx.size()?), 8))
}

pub fn infer_perlin(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let mut p = Params::new(ctx.params);
    let (_seed, _freq, octaves) = (p.u32(), p.u32(), p.u32());
    let size = ctx.size()?;
    let mut inferred = Inferred::new(ValueType::field(size), 4 * u64::from(octaves));
    // Per octave and x: u, fade(u) and a run; and each thread's cache of the corner hashes.
    let corners = 1u64 << size.dims.min(3);
    let per_x = u64::from(octaves) * u64::from(size.width());
    inferred.scratch_per_thread = per_x * 4 * corners;
    inferred.scratch_bytes = per_x * 24 + inferred.scratch_per_thread;
    Ok(inferred)
}

pub fn infer_midpoint(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let size = ctx.size()?;
    let mut inferred = Inferred::new(ValueType::field(size), 16);
    let axes = size.size.iter().map(|&n| u64::from(n)).sum::<u64>();
    // The three axis trees, the index lists of a level, and one level's new rows
    // (`midpoint::fresh_bytes`).
    inferred.scratch_bytes =
        axes * 29 + u64::from(size.width()) * 4 + super::midpoint::fresh_bytes(size);
    Ok(inferred)
}

/// White noise (R1): sample `(x, y, z)` is `unit_f32(hash3(seed, x, y, z))`, uniform in [0, 1)
/// and independent of its neighbours (thesis §3.1.1, fig 3.1 left).
pub fn run_white(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let seed = Params::new(ctx.params).u32();
    let h = ctx.out.shape.height().max(1) as usize;
    // hash3(seed, x, y, z) = mix32(x + mix32(y + mix32(z + mix32(seed)))), hoisted per row.
    let ms = mix32(seed);
    let out = ctx.fill_out_rows(|r, row| {
        let (y, z) = ((r % h) as u32, (r / h) as u32);
        let hyz = mix32(y.wrapping_add(mix32(z.wrapping_add(ms))));
        for (x, v) in row.iter_mut().enumerate() {
            *v = unit_f32(mix32((x as u32).wrapping_add(hyz)));
        }
    })?;
    Ok(ctx.wrap(out))
}

/// Perlin fBm (R2, thesis §3.1.2): `clamp(0.5 + Σ_o n_o, 0, 1)` where octave `o` is tileable
/// gradient noise on a lattice of `frequency·2^o` cells per tile, weighted by
/// `persistence^o · ½·amplitude / Σ persistence^o` (see [`super::perlin`] for the exact formula).
pub fn run_perlin(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let mut p = Params::new(ctx.params);
    let params = PerlinParams {
        seed: p.u32(),
        frequency: p.u32(),
        octaves: p.u32(),
        persistence: p.f32(),
        amplitude: p.f32(),
    };
    #[cfg(feature = "fast")]
    let field = perlin_field(ctx.out.shape, &params, ctx.par)?;
    #[cfg(not(feature = "fast"))]
    let field = {
        // The plain reference, one sample at a time: same bits, far less code.
        let shape = ctx.out.shape;
        let h = shape.height() as usize;
        ctx.fill_out_rows(|r, row| {
            for (x, v) in row.iter_mut().enumerate() {
                *v = super::perlin_reference(
                    shape,
                    &params,
                    x as u32,
                    (r % h) as u32,
                    (r / h) as u32,
                );
            }
        })?
    };
    Ok(ctx.wrap(field))
}

/// Midpoint-displacement noise (R3, thesis §3.2): each sample the distance-weighted average of
/// its 2, 4 or 8 parents in the per-axis interval tree plus a random offset in `⟨−d_L, d_L⟩`,
/// `d_L = smoothing^−L`; then min–max normalised and scaled by `range` around 0.5 (see
/// [`super::midpoint`]).
pub fn run_midpoint(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let mut p = Params::new(ctx.params);
    let (seed, smoothing, range) = (p.u32(), p.f32(), p.f32());
    let field = midpoint_field(ctx.out.shape, seed, smoothing, range, ctx.par)?;
    Ok(ctx.wrap(field))
}

#[cfg(test)]
mod tests_support {
    use alloc::vec::Vec;

    use crate::encode::{Encoder, ParamValue};
    use crate::field::Field;
    use crate::{Executor, Limits, Program, Value, ops};

    /// Runs one generator through the bytecode path: `params` as given, or the defaults.
    pub fn run(
        opcode: u8,
        dims: u8,
        size: [u32; 3],
        params: Option<&[f32]>,
        threads: usize,
    ) -> Field {
        let def = ops::by_opcode(opcode).unwrap();
        let mut e = Encoder::new();
        e.size(dims, size);
        match params {
            Some(p) => {
                let p: Vec<ParamValue<'_>> = p.iter().map(|&v| ParamValue::Num(v)).collect();
                e.op(def, 0, &p).unwrap();
            }
            None => e.op_defaults(def, 0).unwrap(),
        }
        e.output();
        let program = Program::load(&e.finish(), &Limits::default()).unwrap();
        let mut out = Executor::with_threads(threads).run(&program).unwrap();
        let Some(Value::Field(f)) = out.pop() else {
            panic!("no field")
        };
        assert_eq!(f.shape().size, crate::field::Shape::new(dims, size, 1).size);
        assert_eq!(f.shape().channels, 1);
        f
    }
}

#[cfg(test)]
mod tests {
    use alloc::vec::Vec;

    use super::tests_support::run;
    use crate::field::Field;
    use crate::rng::hash3;

    const WHITE: u8 = 0x10;
    const PERLIN: u8 = 0x11;
    const MIDPOINT: u8 = 0x12;

    /// Mean |f(first) − f(last)| across the seam of `axis` and mean |f(i+1) − f(i)| inside.
    fn seam_and_interior(f: &Field, axis: usize) -> (f64, f64) {
        let size = f.shape().size.map(|n| n as usize);
        let stride = [1, size[0], size[0] * size[1]][axis];
        let n = size[axis];
        let (mut seam, mut inner, mut lines) = (0.0f64, 0.0f64, 0usize);
        for start in 0..f.data().len() {
            if (start / stride) % n != 0 {
                continue;
            }
            let at = |i: usize| f64::from(f.data()[start + i * stride]);
            seam += (at(0) - at(n - 1)).abs();
            for i in 0..n - 1 {
                inner += (at(i + 1) - at(i)).abs();
            }
            lines += 1;
        }
        (seam / lines as f64, inner / (lines * (n - 1)) as f64)
    }

    #[test]
    fn white_noise_is_the_hash_of_each_sample() {
        let f = run(WHITE, 3, [5, 4, 3], Some(&[17.0]), 1);
        for (i, &v) in f.data().iter().enumerate() {
            let (x, y, z) = (i % 5, i / 5 % 4, i / 20);
            let want = crate::rng::unit_f32(hash3(17, x as u32, y as u32, z as u32));
            assert_eq!(v, want);
        }
    }

    #[test]
    fn white_noise_is_uniform_and_uncorrelated() {
        let f = run(WHITE, 2, [512, 512, 1], None, 2);
        let d: Vec<f64> = f.data().iter().map(|&v| f64::from(v)).collect();
        let n = d.len() as f64;
        let mean = d.iter().sum::<f64>() / n;
        let var = d.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
        assert!((mean - 0.5).abs() < 0.005, "mean {mean}");
        assert!((var - 1.0 / 12.0).abs() < 0.002, "variance {var}");
        for (dx, dy) in [(1usize, 0usize), (0, 1), (1, 1)] {
            let mut c = 0.0;
            for y in 0..511 {
                for x in 0..511 {
                    c += (d[y * 512 + x] - mean) * (d[(y + dy) * 512 + x + dx] - mean);
                }
            }
            let corr = c / (511.0 * 511.0) / var;
            assert!(corr.abs() < 0.01, "correlation at ({dx}, {dy}): {corr}");
        }
        let mut histogram = [0u32; 16];
        for v in &d {
            histogram[(v * 16.0) as usize] += 1;
        }
        assert!(
            histogram.iter().all(|&h| (15_700..17_100).contains(&h)),
            "{histogram:?}"
        );
    }

    #[test]
    fn generators_give_the_same_bits_on_any_thread_count() {
        let cases: [(u8, u8, [u32; 3]); 7] = [
            (WHITE, 2, [100, 60, 1]),
            (PERLIN, 1, [1000, 1, 1]),
            (PERLIN, 2, [300, 200, 1]),
            (PERLIN, 3, [24, 20, 18]),
            (MIDPOINT, 1, [1000, 1, 1]),
            (MIDPOINT, 2, [300, 200, 1]),
            (MIDPOINT, 3, [24, 20, 18]),
        ];
        for (op, dims, size) in cases {
            let one = run(op, dims, size, None, 1);
            for threads in [2, 3] {
                assert!(
                    one == run(op, dims, size, None, threads),
                    "op {op:#x} {size:?}"
                );
            }
        }
    }

    #[test]
    fn generators_stay_in_the_unit_range() {
        let params: [(u8, &[f32]); 5] = [
            (WHITE, &[3.0]),
            (PERLIN, &[1.0, 4.0, 6.0, 0.5, 2.0]),
            (PERLIN, &[2.0, 1.0, 12.0, 1.0, 16.0]),
            (MIDPOINT, &[4.0, 2.0, 1.0]),
            (MIDPOINT, &[5.0, 1.0, 0.5]),
        ];
        for (op, p) in params {
            for (dims, size) in [(1u8, [777u32, 1, 1]), (2, [65, 130, 1]), (3, [17, 9, 33])] {
                let f = run(op, dims, size, Some(p), 2);
                assert!(
                    f.data().iter().all(|v| (0.0..=1.0).contains(v)),
                    "{op:#x} {p:?}"
                );
                let lo = f.data().iter().copied().fold(1.0f32, f32::min);
                let hi = f.data().iter().copied().fold(0.0f32, f32::max);
                assert!(hi - lo > 0.3, "{op:#x} {p:?} {dims}D: flat [{lo}, {hi}]");
            }
        }
    }

    /// The seam between the last and the first sample of every axis is no rougher than the inside
    /// (summed over 8 seeds: a seam is one column, too few samples of a smooth field on its own).
    #[test]
    fn perlin_and_midpoint_tile() {
        let sizes: [(u8, [u32; 3]); 8] = [
            (1, [300, 1, 1]),
            (2, [256, 256, 1]),
            (2, [100, 60, 1]),
            (2, [64, 200, 1]),
            (2, [37, 45, 1]),
            (2, [129, 33, 1]),
            (3, [32, 24, 20]),
            (3, [40, 33, 17]),
        ];
        for op in [PERLIN, MIDPOINT] {
            for (dims, size) in sizes {
                let (mut seam, mut inner) = ([0.0; 3], [0.0; 3]);
                for seed in 0..8 {
                    let params: &[f32] = if op == PERLIN {
                        &[seed as f32, 4.0, 6.0, 0.5, 2.0]
                    } else {
                        &[seed as f32, 2.0, 1.0]
                    };
                    let f = run(op, dims, size, Some(params), 2);
                    for axis in 0..dims as usize {
                        let (s, i) = seam_and_interior(&f, axis);
                        seam[axis] += s;
                        inner[axis] += i;
                    }
                }
                for axis in 0..dims as usize {
                    let ratio = seam[axis] / inner[axis];
                    assert!(
                        ratio <= 1.5,
                        "op {op:#x} {size:?} axis {axis}: seam/inner {ratio}"
                    );
                }
            }
        }
    }
}

/// Pictures to look at: `cargo test -p grotto-runtime render_noise_pngs -- --ignored`, written to
/// `/tmp/grotto-noise/`.
#[cfg(test)]
mod pictures {
    extern crate std;
    use alloc::vec;
    use alloc::vec::Vec;

    use super::tests_support::run;

    fn write(name: &str, w: usize, h: usize, grey: &[f32]) {
        let dir = std::path::Path::new("/tmp/grotto-noise");
        std::fs::create_dir_all(dir).unwrap();
        let file = std::fs::File::create(dir.join(name)).unwrap();
        let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w as u32, h as u32);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Eight);
        let bytes: Vec<u8> = grey
            .iter()
            .map(|v| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8)
            .collect();
        enc.write_header()
            .unwrap()
            .write_image_data(&bytes)
            .unwrap();
    }

    /// `field` (w × h) repeated 2 × 2, to show the seams.
    fn tiled(field: &[f32], w: usize, h: usize) -> Vec<f32> {
        let mut out = vec![0.0; 4 * w * h];
        for y in 0..2 * h {
            for x in 0..2 * w {
                out[y * 2 * w + x] = field[(y % h) * w + x % w];
            }
        }
        out
    }

    /// A 1D field drawn as a curve, two periods side by side.
    fn plot(field: &[f32], height: usize) -> Vec<f32> {
        let w = field.len();
        let mut out = vec![1.0; 2 * w * height];
        for x in 0..2 * w {
            let y = ((1.0 - field[x % w]) * (height - 1) as f32) as usize;
            for yy in y.saturating_sub(1)..=(y + 1).min(height - 1) {
                out[yy * 2 * w + x] = 0.0;
            }
        }
        out
    }

    #[test]
    #[ignore]
    fn render_noise_pngs() {
        let (white, perlin, midpoint) = (0x10, 0x11, 0x12);
        for (op, name) in [(white, "white"), (perlin, "perlin"), (midpoint, "midpoint")] {
            let f = run(op, 2, [256, 256, 1], None, 2);
            write(&std::format!("{name}_256.png"), 256, 256, f.data());
            let f = run(op, 2, [100, 60, 1], None, 2);
            write(
                &std::format!("{name}_100x60_tiled.png"),
                200,
                120,
                &tiled(f.data(), 100, 60),
            );
            let f = run(op, 1, [256, 1, 1], None, 1);
            write(
                &std::format!("{name}_1d.png"),
                512,
                128,
                &plot(f.data(), 128),
            );
            let f = run(op, 3, [64, 64, 64], None, 2);
            let mut slices = vec![0.0; 128 * 64];
            for y in 0..64 {
                for x in 0..64 {
                    slices[y * 128 + x] = f.data()[y * 64 + x];
                    slices[y * 128 + 64 + x] = f.data()[(37 * 64 + y) * 64 + x];
                }
            }
            write(&std::format!("{name}_3d_slices.png"), 128, 64, &slices);
        }
        let f = run(
            perlin,
            2,
            [256, 256, 1],
            Some(&[3.0, 2.0, 8.0, 0.6, 2.0]),
            2,
        );
        write("perlin_f2_o8_p06.png", 256, 256, f.data());
        let f = run(
            perlin,
            2,
            [256, 256, 1],
            Some(&[3.0, 8.0, 1.0, 0.5, 2.0]),
            2,
        );
        write("perlin_one_octave.png", 256, 256, f.data());
        for m in [1.5f32, 3.0] {
            let f = run(midpoint, 2, [256, 256, 1], Some(&[0.0, m, 1.0]), 2);
            write(&std::format!("midpoint_m{m}.png"), 256, 256, f.data());
        }
        let f = run(midpoint, 2, [129, 33, 1], None, 2);
        write(
            "midpoint_129x33_tiled.png",
            258,
            66,
            &tiled(f.data(), 129, 33),
        );
    }
}
