//! Box blur with wrap (T2, thesis §3.5.2): separable running sums, bit-identical to a plain
//! reference, at memory speed.
//!
//! # The arithmetic, defined once
//!
//! A blur of radius `radius` (a fraction of the size) uses `r_k = min(round(radius·n_k),
//! ⌊(n_k − 1)/2⌋)` samples along every axis `k` with `n_k > 1` ([`blur_radii`]; `round` is half away
//! from zero). The clamp keeps the window `2r + 1` within the axis, so no sample is counted twice;
//! at the largest radius (¼ of the size) it only bites for axes of 2 samples. Axes with `r_k = 0`
//! are left alone, so radius 0 is the identity. One pass blurs the axes in the order x, z, y
//! (z before y so 3D fields parallelise, see below); `passes` repeats it (3 passes ≈ Gaussian).
//!
//! Along one axis, every channel of every line (the samples that differ only in that axis'
//! coordinate) is cut into runs of `B = run_length(r)` samples starting at positions `0, B, 2B, …`
//! (the last run may be shorter). In `f32`, with `k = 1/(2r+1)` rounded once, a run starting at
//! `b` computes, indices wrapping modulo `n`:
//!
//! ```text
//! c = L[b]
//! S = 0;  for j in −r ..= r:  S = S + (L[b + j] − c)
//! for i in run:  out[i] = c + S·k;   S = S + (L[i + r + 1] − L[i − r])
//! ```
//!
//! `B = max(64, 4(2r + 1))` rounded up to a multiple of 8. Why this shape: summing deviations from
//! `c` keeps `S` small, so a constant field comes back exactly (`S` stays 0) and an offset field
//! (values near 15) loses no precision to its offset. The running sum costs two operations per
//! sample at any radius, and restarting it every `B ≥ 4(2r + 1)` samples bounds both its drift and
//! the restart cost (one window read per run: at most a quarter more reads). Measured against an `f64` direct
//! sum on noise, offset noise, ramps, sines and steps, the error stays below 0.1 of a 16-bit step
//! for `r ≤ 256`, and about half a step at `r = 1024` (a 4096 line; the initial sum of 2049 terms
//! dominates); the test `drift_stays_far_below_a_16_bit_step` checks 1024-sample lines. Runs start
//! at positions fixed by the data, never by the thread count, and parallel work is split only at
//! run starts, so every thread count computes the very same operations.
//!
//! [`box_blur_reference`] computes exactly this, sample by sample, in plain loops. The fast paths
//! perform the same operations in the same order per sample (they only choose which samples to
//! compute side by side), and tests compare them bit for bit.
//!
//! # Fast paths
//!
//! * Along y and z (rows apart in memory) the running sums of a whole row advance together:
//!   `acc[x] += L[y + r + 1][x] − L[y − r][x]` vectorises across the row, two output rows per sweep
//!   (so the accumulators and centres are read once for both), and every stream (entering rows,
//!   leaving rows, output) runs through memory in order.
//! * Along x of a grey field, eight rows are transposed 4×4 tile by tile into a buffer in cache
//!   (SSE2, `blur_sse2`), the running sums advance eight rows at once, and results are transposed
//!   back (other targets run the portable path below, about half as fast). Along x of a field
//!   with 2–4 channels the channels of a sample are already side by side and four rows run
//!   interleaved to hide the addition latency.
//! * A 3D pass runs x, then z writing its rows in (z, y) order so that the z lines of each y form
//!   one contiguous plane (parallel over y), then y reading that order back (parallel over z).
//! * The y loops load every input of a step (centres, sums, entering and leaving rows) before
//!   they store any output. Rows of 1024 grey samples are exactly 4 KiB apart, and a load from
//!   one row after a store to the same offset of another waits for the store to retire (4K
//!   aliasing): storing first cost 15–40 % of the grey pass. The order of the arithmetic is
//!   unchanged, so the results are too.
//!
//! Measured on one thread at 1024² (a timing program calling [`box_blur_axis`], best of 40, a
//! copy of the same image timed alternately): for r = 1…64 every pass runs at 53–91 % of the
//! copy's speed (grey x 56–60 %, grey y 61–74 %, RGBA x 87–91 %, RGBA y 53–72 %). At the largest
//! radius, r = 256 = n/4, the y pass reads the 2r + 1 rows of its wrapped start window twice (once
//! to start, once when the window comes round again) and the x pass spends more on its larger
//! column buffer: 47–50 % there. The whole operator (both passes fused, `fused.rs`) on a 1024²
//! grey field runs at 51–63 % of a copy of its bytes for r = 1…64 (`runtime/BENCHMARKS.md`).
//!
//! # Rejected alternatives
//!
//! * A direct sum of shifted rows for small radii: 2r + 1 operations per sample and a second
//!   definition to keep identical; the running sum is cheaper from r = 1.
//! * `f64` accumulators: exact enough without restarts, but half as many lanes; measured at 46 %
//!   of a copy per pass with SSE2 (the requirement is 50 %).
//! * Fixed-point integer sums (exact, any order): needs the field's maximum first (an extra pass)
//!   and loses low-amplitude detail next to large values.
//! * Transposing the whole image for the x pass: two extra full-image passes.
//! * Column chunks in the y pass (to keep the leaving rows in L2 at large radii): segments shorter
//!   than a row defeat the hardware prefetcher; 25 % slower at 1024² RGBA.
//! * Gathering each run's initial sum from the rows the previous run reads anyway (no second read
//!   of the window): bit-identical, but the extra accumulator made the pass slower.
//! * Software prefetch in the y loops (of the rows entering the window): the hardware prefetcher
//!   already follows those streams, and the extra instructions made the pass slower. (The grey x
//!   pass does prefetch: its next group of rows is a stream the hardware cannot see coming while
//!   the transposes run, see `blur_sse2`.)
//! * Offsetting the centre and sum rows from the ring rows by a few cache lines on top of the
//!   padded ring stride (`fused.rs`): 1–3 %, within the noise of the machine.
//! * An AVX grey x pass (each column of eight rows one 8-lane vector, in-lane 4×4 transposes, a
//!   row pair per load and insert; bit-identical to SSE2, tested): a third fewer instructions,
//!   yet 10–20 % slower on the AMD Zen 3 this was measured on (0.46–0.48 against 0.38–0.41 ns per
//!   sample at 128²–512², x pass alone, three interleaved A/B runs), and it needs a run-time CPU
//!   check. Raw-pointer stores instead of bounds-checked row slices in the SSE2 kernel: no change.
//! * Filling and blurring the grey x pass's column buffer in blocks of whole runs (about 512
//!   columns, 16 KiB, so it stays in the first-level cache; for a 1024-sample row the whole buffer
//!   is 33 KiB): bit-identical, tested, and no faster (blocks 0.656–0.734 ms against 0.646–0.718
//!   ms for the operator at r = 1, 1024², in the three A/B pairs but one run that hit the host's
//!   slow mode). The second-level cache streams the buffer fast enough.

use alloc::vec::Vec;

use crate::exec::ExecError;
use crate::field::{Field, Shape};
use crate::ops::def::oom;
use crate::par::{Cancelled, Par};

/// Shortest run between restarts of a running sum (samples).
const MIN_RUN: usize = 64;

/// Column chunk of the y/z passes (values) when no accumulator row can be allocated.
const FALLBACK_CHUNK: usize = 1024;

/// The blur radius in samples along each axis for a radius given as a fraction of the size:
/// `min(round(radius·n), ⌊(n − 1)/2⌋)`, and 0 for axes the field does not have.
pub fn blur_radii(shape: Shape, radius: f32) -> [usize; 3] {
    core::array::from_fn(|axis| {
        let n = shape.size[axis] as usize;
        if axis >= usize::from(shape.dims) || n <= 1 {
            return 0;
        }
        let r = libm::roundf(radius * n as f32);
        // `as` saturates and maps NaN to 0.
        (r as usize).min((n - 1) / 2)
    })
}

/// Samples between restarts of the running sum for radius `r`: `max(64, 4(2r + 1))` rounded up to a
/// multiple of 8 (the x pass works in tiles of 4).
pub fn run_length(r: usize) -> usize {
    (4 * (2 * r + 1)).max(MIN_RUN).next_multiple_of(8)
}

/// The weight of one sample of a window of radius `r`.
pub(super) fn weight(r: usize) -> f32 {
    1.0 / (2 * r + 1) as f32
}

/// The axes of one pass, in order.
const AXIS_ORDER: [usize; 3] = [0, 2, 1];

/// Box blur of `src` (every channel), `passes` times, with wrap: the arithmetic of the module docs.
/// Writes into `src`'s buffer; 1D and 2D fields need only a few rows of scratch per thread
/// (`fused.rs`), 3D fields and the largest radii one field of scratch.
pub fn box_blur(src: Field, radius: f32, passes: u32, par: Par<'_>) -> Result<Field, ExecError> {
    let shape = src.shape();
    blur_owned(src, radius, passes, par, || {
        Field::try_new(shape).map_err(|_| oom())
    })
}

/// Whether a blur of `shape` with `radius` runs in place (`fused.rs`) rather than through a
/// scratch field: decided by the shape and radius alone, so validation can account for it.
fn in_place(shape: Shape, radii: [usize; 3]) -> bool {
    shape.dims <= 2 && super::fused::ring_fits(shape.height() as usize, radii[1])
}

/// Scratch bytes of a blur of `shape` with `radius`: `(one thread, each further thread)`.
#[cfg(feature = "fast")]
pub fn blur_scratch(shape: Shape, radius: f32) -> (u64, u64) {
    let radii = blur_radii(shape, radius);
    let (w, ch) = (shape.width() as usize, usize::from(shape.channels));
    if radii == [0; 3] {
        return (0, 0);
    }
    if in_place(shape, radii) {
        return super::fused::scratch(w, ch, radii[0], radii[1]);
    }
    // The field, and per thread the x pass's column buffer or a y/z pass's row of sums.
    let per_thread = XScratch::bytes(w, ch, radii[0]).max(shape.row_len() as u64 * 4);
    let field = shape.bytes().unwrap_or(u64::MAX);
    (field.saturating_add(per_thread), per_thread)
}

/// [`box_blur`] with the scratch field, when one is needed, made by `scratch` (the executor takes
/// a recycled buffer from its pool, so the blur faults in no fresh pages).
pub fn blur_owned(
    src: Field,
    radius: f32,
    passes: u32,
    par: Par<'_>,
    scratch: impl FnOnce() -> Result<Field, ExecError>,
) -> Result<Field, ExecError> {
    let shape = src.shape();
    let radii = blur_radii(shape, radius);
    if passes == 0 || radii == [0; 3] {
        return Ok(src);
    }
    if in_place(shape, radii) {
        let mut f = src;
        let (w, h, ch) = (
            shape.width() as usize,
            shape.height() as usize,
            usize::from(shape.channels),
        );
        for _ in 0..passes {
            super::fused::pass(f.data_mut(), w, h, ch, radii[0], radii[1], par)?;
        }
        return Ok(f);
    }
    box_blur_with(src, scratch()?, radius, passes, par).map(|(out, _)| out)
}

/// The blur through a scratch field (any contents, `src`'s shape): separate x, z, y passes, each
/// from one field into the other. Returns the result and the scratch.
pub fn box_blur_with(
    src: Field,
    scratch: Field,
    radius: f32,
    passes: u32,
    par: Par<'_>,
) -> Result<(Field, Field), ExecError> {
    let shape = src.shape();
    let radii = blur_radii(shape, radius);
    if passes == 0 || radii == [0; 3] || scratch.shape() != shape {
        return Ok((src, scratch));
    }
    let mut a = src;
    let mut b = scratch;
    let (h, d) = (shape.height() as usize, shape.depth() as usize);
    let row = shape.row_len();
    for _ in 0..passes {
        if radii[0] > 0 {
            x_pass(&a, &mut b, radii[0], par)?;
            core::mem::swap(&mut a, &mut b);
        }
        if radii[1] > 0 && radii[2] > 0 {
            // z into (z, y) row order, then y back into (y, z) order.
            let z = Lines::new(d, h, row, 1, h, radii[2]);
            vertical_pass(a.data(), b.data_mut(), z, par)?;
            let y = Lines::new(h, d, row, 1, d, radii[1]);
            vertical_pass(b.data(), a.data_mut(), y, par)?;
        } else if radii[1] > 0 || radii[2] > 0 {
            let axis = if radii[1] > 0 { 1 } else { 2 };
            box_blur_axis(&a, &mut b, axis, radii[axis], par)?;
            core::mem::swap(&mut a, &mut b);
        }
    }
    Ok((a, b))
}

/// One axis pass of the box blur: `dst` = `src` blurred along `axis` (0 = x, 1 = y, 2 = z) with
/// radius `r` samples, both in the usual layout (the kernel benchmarks call; [`box_blur`] is a
/// sequence of these). `r` is clamped to `⌊(n − 1)/2⌋` like [`blur_radii`] does; radius 0 copies.
/// Does nothing if `dst` has another shape than `src`.
pub fn box_blur_axis(
    src: &Field,
    dst: &mut Field,
    axis: usize,
    r: usize,
    par: Par<'_>,
) -> Result<(), Cancelled> {
    let shape = src.shape();
    if shape != dst.shape() {
        return Ok(());
    }
    let axis = axis.min(2);
    let r = r.min((shape.size[axis] as usize).saturating_sub(1) / 2);
    if r == 0 {
        dst.data_mut().copy_from_slice(src.data());
        return Ok(());
    }
    let (h, d) = (shape.height() as usize, shape.depth() as usize);
    let row = shape.row_len();
    match axis {
        0 => x_pass(src, dst, r, par),
        // Lines along y: planes are z slices of h rows.
        1 => vertical_pass(
            src.data(),
            dst.data_mut(),
            Lines::new(h, d, row, h, 1, r),
            par,
        ),
        // Lines along z: one plane whose "rows" are whole slices.
        _ => vertical_pass(
            src.data(),
            dst.data_mut(),
            Lines::new(d, 1, row * h, 0, 1, r),
            par,
        ),
    }
}

/// Lines of rows: output row `p·n + i` is position `i` of plane `p`; the input row at position
/// `i` of plane `p` is `p·plane_stride + i·pos_stride`.
#[derive(Clone, Copy, Debug)]
struct Lines {
    n: usize,
    planes: usize,
    row_len: usize,
    plane_stride: usize,
    pos_stride: usize,
    r: usize,
}

impl Lines {
    fn new(
        n: usize,
        planes: usize,
        row_len: usize,
        plane_stride: usize,
        pos_stride: usize,
        r: usize,
    ) -> Self {
        Lines {
            n,
            planes,
            row_len,
            plane_stride,
            pos_stride,
            r,
        }
    }
}

/// A pass along lines of rows (y or z). Parallel blocks are single runs when there is one plane,
/// whole planes otherwise, so every block starts at a run start.
fn vertical_pass(
    src: &[f32],
    dst: &mut [f32],
    lines: Lines,
    par: Par<'_>,
) -> Result<(), Cancelled> {
    let run = run_length(lines.r);
    let block_rows = if lines.planes == 1 { run } else { lines.n };
    par.blocks(dst, lines.row_len, block_rows, |first, rows| {
        let count = rows.len() / lines.row_len;
        let (plane, i0) = (first / lines.n, first % lines.n);
        // Whole rows stream best (the prefetchers follow a row across its pages); if the
        // accumulator row cannot be allocated, chunks of a stack buffer compute the same values.
        let mut heap = Vec::new();
        let mut stack = [0.0f32; FALLBACK_CHUNK];
        let acc: &mut [f32] = if heap.try_reserve_exact(lines.row_len).is_ok() {
            heap.resize(lines.row_len, 0.0);
            &mut heap
        } else {
            &mut stack
        };
        let mut i = i0;
        while i < i0 + count {
            let end = ((i / run + 1) * run).min(i0 + count);
            let out = &mut rows[(i - i0) * lines.row_len..(end - i0) * lines.row_len];
            vertical_run(src, out, lines, plane, i, end, acc);
            i = end;
        }
    })
}

/// Positions `i0..i1` (one run) of plane `plane`, `acc.len()` columns at a time.
fn vertical_run(
    src: &[f32],
    out: &mut [f32],
    lines: Lines,
    plane: usize,
    i0: usize,
    i1: usize,
    acc: &mut [f32],
) {
    let Lines { n, row_len, r, .. } = lines;
    let k = weight(r);
    let row = |i: usize| {
        let start = (plane * lines.plane_stride + (i % n) * lines.pos_stride) * row_len;
        &src[start..start + row_len]
    };
    let centre = row(i0);
    let mut c0 = 0;
    while c0 < row_len {
        let cols = c0..(c0 + acc.len()).min(row_len);
        let acc = &mut acc[..cols.len()];
        acc.fill(0.0);
        let c = &centre[cols.clone()];
        for j in 0..=2 * r {
            let v = &row(i0 + n - r + j)[cols.clone()];
            for ((a, v), c) in acc.iter_mut().zip(v).zip(c) {
                *a += *v - *c;
            }
        }
        // Two steps at a time: the accumulators and centres are read once for both.
        let mut i = i0;
        while i + 2 <= i1 {
            let (o0, o1) = out[(i - i0) * row_len..(i + 2 - i0) * row_len].split_at_mut(row_len);
            let (o0, o1) = (&mut o0[cols.clone()], &mut o1[cols.clone()]);
            let (p0, m0) = (&row(i + r + 1)[cols.clone()], &row(i + n - r)[cols.clone()]);
            let (p1, m1) = (
                &row(i + r + 2)[cols.clone()],
                &row(i + 1 + n - r)[cols.clone()],
            );
            for (j, a) in acc.iter_mut().enumerate() {
                // Every load before any store: the rows are whole rows apart (often a multiple
                // of 4 KiB), and a load issued after a store to the same offset of another row
                // is taken for one that depends on it (4K aliasing) and waits.
                let (cj, s0, a0, b0, a1, b1) = (c[j], *a, p0[j], m0[j], p1[j], m1[j]);
                let s1 = s0 + (a0 - b0);
                o0[j] = cj + s0 * k;
                o1[j] = cj + s1 * k;
                *a = s1 + (a1 - b1);
            }
            i += 2;
        }
        if i < i1 {
            let o = &mut out[(i - i0) * row_len..][cols.clone()];
            let plus = &row(i + r + 1)[cols.clone()];
            let minus = &row(i + n - r)[cols.clone()];
            for ((((o, a), p), m), c) in
                o.iter_mut().zip(acc.iter_mut()).zip(plus).zip(minus).zip(c)
            {
                let (cj, s0, p, m) = (*c, *a, *p, *m);
                *o = cj + s0 * k;
                *a = s0 + (p - m);
            }
        }
        c0 = cols.end;
    }
}

/// Rows per block of the x pass: about 64 KiB, a multiple of the SSE2 kernel's 8.
pub(super) fn x_block_rows(row_len: usize) -> usize {
    (65_536 / row_len.max(1)).next_multiple_of(8).max(8)
}

/// The x pass: rows are independent, so blocks of rows of any size compute the same values.
fn x_pass(src: &Field, dst: &mut Field, r: usize, par: Par<'_>) -> Result<(), Cancelled> {
    let shape = src.shape();
    let (w, ch) = (shape.width() as usize, usize::from(shape.channels));
    let row_len = shape.row_len();
    let src = src.data();
    par.blocks_with(
        dst.data_mut(),
        row_len,
        x_block_rows(row_len),
        || Ok(XScratch::default()),
        |xs, first, rows| {
            let input = &src[first * row_len..first * row_len + rows.len()];
            x_rows_any(input, rows, row_len, w, ch, r, xs);
        },
    )
}

/// What the x kernels keep between calls: the SSE2 kernel's column buffer (grey fields).
#[derive(Debug, Default)]
pub(super) struct XScratch {
    #[cfg(target_arch = "x86_64")]
    cols: super::blur_sse2::Columns,
}

impl XScratch {
    /// Scratch for rows of `w` samples of `ch` channels and radius `r`, allocated now.
    pub fn new(w: usize, ch: usize, r: usize) -> Result<Self, ExecError> {
        let mut xs = XScratch::default();
        #[cfg(target_arch = "x86_64")]
        if ch == 1 && r > 0 && !xs.cols.reserve(w, r) {
            return Err(oom());
        }
        let _ = (w, ch, r);
        Ok(xs)
    }

    /// The bytes [`XScratch::new`] allocates.
    #[cfg(feature = "fast")]
    pub fn bytes(w: usize, ch: usize, r: usize) -> u64 {
        #[cfg(target_arch = "x86_64")]
        if ch == 1 && r > 0 {
            return super::blur_sse2::Columns::bytes(w, r);
        }
        let _ = (w, ch, r);
        0
    }
}

/// `dst` = whole rows of `src` (`w` samples of `ch` channels each) blurred along x with radius
/// `r`, or copied for `r = 0`. Row `i` of `dst` starts at `i·stride` (`stride ≥ w·ch`; the values
/// between rows are left alone), so that a ring of rows can be laid out off the 4 KiB grid.
pub(super) fn x_rows_any(
    src: &[f32],
    dst: &mut [f32],
    stride: usize,
    w: usize,
    ch: usize,
    r: usize,
    xs: &mut XScratch,
) {
    let row_len = w * ch;
    if r == 0 {
        for (d, s) in dst_rows(dst, stride, row_len).zip(src.chunks_exact(row_len)) {
            d.copy_from_slice(s);
        }
        return;
    }
    match ch {
        1 => x_rows_grey(src, dst, stride, w, r, xs),
        2 => x_rows::<2>(src, dst, stride, w, r),
        3 => x_rows::<3>(src, dst, stride, w, r),
        _ => x_rows::<4>(src, dst, stride, w, r),
    }
}

/// The rows of `row_len` values of a buffer whose rows start every `stride` values.
fn dst_rows(dst: &mut [f32], stride: usize, row_len: usize) -> impl Iterator<Item = &mut [f32]> {
    dst.chunks_mut(stride.max(row_len).max(1))
        .filter_map(move |row| row.get_mut(..row_len))
}

/// Grey rows: eight at a time through SSE2 where available, the rest interleaved four by four.
fn x_rows_grey(src: &[f32], dst: &mut [f32], stride: usize, w: usize, r: usize, xs: &mut XScratch) {
    #[cfg(target_arch = "x86_64")]
    let done = super::blur_sse2::x_rows_grey8(src, dst, stride, w, r, run_length(r), &mut xs.cols);
    #[cfg(not(target_arch = "x86_64"))]
    let done = {
        let _ = xs;
        0
    };
    let rest = dst.get_mut(done * stride..).unwrap_or_default();
    x_rows::<1>(&src[done * w..], rest, stride, w, r);
}

/// Rows of `CH`-channel samples: four rows interleaved (independent running sums hide the
/// latency of the additions), then the remaining rows one by one.
fn x_rows<const CH: usize>(src: &[f32], dst: &mut [f32], stride: usize, w: usize, r: usize) {
    let row_len = w * CH;
    let mut rows = src
        .chunks_exact(row_len)
        .zip(dst_rows(dst, stride, row_len));
    loop {
        match core::array::from_fn::<_, 4, _>(|_| rows.next()) {
            [Some(a), Some(b), Some(c), Some(d)] => {
                x_group::<CH, 4>([a.0, b.0, c.0, d.0], [a.1, b.1, c.1, d.1], w, r);
            }
            rest => {
                for (s, d) in rest.into_iter().flatten() {
                    x_group::<CH, 1>([s], [d], w, r);
                }
                return;
            }
        }
    }
}

/// `G` rows of `CH` channels along x, running sums side by side.
#[inline]
fn x_group<const CH: usize, const G: usize>(
    src: [&[f32]; G],
    dst: [&mut [f32]; G],
    w: usize,
    r: usize,
) {
    let k = weight(r);
    let run = run_length(r);
    let px = |g: usize, x: usize| -> [f32; CH] {
        let mut v = [0.0; CH];
        v.copy_from_slice(&src[g][x * CH..x * CH + CH]);
        v
    };
    let next = |x: usize| if x + 1 == w { 0 } else { x + 1 };
    let mut b0 = 0;
    while b0 < w {
        let b1 = (b0 + run).min(w);
        let c: [[f32; CH]; G] = core::array::from_fn(|g| px(g, b0));
        let mut s = [[0.0f32; CH]; G];
        let mut j = (b0 + w - r) % w;
        for _ in 0..=2 * r {
            for g in 0..G {
                let v = px(g, j);
                for l in 0..CH {
                    s[g][l] += v[l] - c[g][l];
                }
            }
            j = next(j);
        }
        let (mut plus, mut minus) = ((b0 + r + 1) % w, (b0 + w - r) % w);
        for x in b0..b1 {
            for g in 0..G {
                let (p, m) = (px(g, plus), px(g, minus));
                let o = &mut dst[g][x * CH..x * CH + CH];
                for l in 0..CH {
                    o[l] = c[g][l] + s[g][l] * k;
                    s[g][l] += p[l] - m[l];
                }
            }
            plus = next(plus);
            minus = next(minus);
        }
        b0 = b1;
    }
}

/// The plain reference: the arithmetic of the module docs, one sample at a time, in the usual
/// layout, axes in the order x, z, y. Slow; for tests.
pub fn box_blur_reference(src: &Field, radius: f32, passes: u32) -> Field {
    let radii = blur_radii(src.shape(), radius);
    let mut cur = src.clone();
    let mut next = src.clone();
    for _ in 0..passes {
        for axis in AXIS_ORDER {
            if radii[axis] > 0 {
                reference_axis(&cur, &mut next, axis, radii[axis]);
                core::mem::swap(&mut cur, &mut next);
            }
        }
    }
    cur
}

/// [`box_blur_reference`] with its two fields allocated fallibly: the operator without `fast`.
#[cfg(any(test, not(feature = "fast")))]
pub(super) fn try_box_blur_reference(
    src: &Field,
    radius: f32,
    passes: u32,
) -> Result<Field, ExecError> {
    let radii = blur_radii(src.shape(), radius);
    let mut cur = Field::try_new(src.shape()).map_err(|_| oom())?;
    cur.data_mut().copy_from_slice(src.data());
    if passes == 0 || radii == [0; 3] {
        return Ok(cur);
    }
    let mut next = Field::try_new(src.shape()).map_err(|_| oom())?;
    for _ in 0..passes {
        for axis in AXIS_ORDER {
            if radii[axis] > 0 {
                reference_axis(&cur, &mut next, axis, radii[axis]);
                core::mem::swap(&mut cur, &mut next);
            }
        }
    }
    Ok(cur)
}

/// One axis of the reference, from `src` into `out` (same shape; every value is written).
fn reference_axis(src: &Field, out: &mut Field, axis: usize, r: usize) {
    let shape = src.shape();
    let [w, h, d] = shape.size.map(|s| s as usize);
    let (n, ch) = (shape.size[axis] as usize, usize::from(shape.channels));
    let (run, k) = (run_length(r), weight(r));
    let index = |p: [usize; 3], c: usize| ((p[2] * h + p[1]) * w + p[0]) * ch + c;
    for start in (0..w * h * d).map(|s| [s % w, s / w % h, s / (w * h)]) {
        if start[axis] != 0 {
            continue;
        }
        for c in 0..ch {
            let at = |i: usize| {
                let mut p = start;
                p[axis] = i % n;
                index(p, c)
            };
            let get = |i: usize| src.data()[at(i)];
            for b in (0..n).step_by(run) {
                let centre = get(b);
                let mut s = 0.0f32;
                for j in 0..=2 * r {
                    s += get(b + n - r + j) - centre;
                }
                for i in b..(b + run).min(n) {
                    out.data_mut()[at(i)] = centre + s * k;
                    s += get(i + r + 1) - get(i + n - r);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ops::filter::tests::noise;
    use alloc::vec;
    use alloc::vec::Vec;

    fn par(threads: usize) -> Par<'static> {
        Par::new(threads)
    }

    #[test]
    fn radii_are_rounded_fractions_clamped_to_the_axis() {
        let s = Shape::new(3, [1024, 100, 2], 1);
        assert_eq!(blur_radii(s, 0.0), [0, 0, 0]);
        // 0.015625·1024 = 16, ·100 = 1.5625 → 2, ·2 = 0.03 → 0.
        assert_eq!(blur_radii(s, 0.015_625), [16, 2, 0]);
        // 0.25·2 = 0.5 rounds to 1 but a 2-sample axis allows no radius.
        assert_eq!(blur_radii(s, 0.25), [256, 25, 0]);
        assert_eq!(blur_radii(Shape::new(1, [8, 1, 1], 1), 0.25), [2, 0, 0]);
        assert_eq!(blur_radii(Shape::new(1, [3, 1, 1], 1), 0.25), [1, 0, 0]);
        // max(64, 4(2r + 1)), rounded up to a multiple of 8.
        let runs: Vec<usize> = [1, 7, 8, 40].map(run_length).to_vec();
        assert_eq!(runs, [64, 64, 72, 328]);
    }

    #[test]
    fn fast_path_equals_reference_bit_for_bit() {
        let cases: &[(Shape, f32, u32)] = &[
            (Shape::d2(64, 48, 1), 0.05, 2),
            (Shape::d2(256, 64, 1), 0.25, 1),
            (Shape::d2(203, 37, 1), 0.1, 1),
            (Shape::d2(128, 40, 2), 0.1, 1),
            (Shape::d2(96, 20, 3), 0.02, 3),
            (Shape::d2(300, 70, 4), 0.2, 1),
            (Shape::d2(9, 5, 1), 0.25, 2),
            // Grey rows shorter than the SSE2 kernel's window of wrapped columns (w < r + 5).
            (Shape::d2(5, 24, 1), 0.4, 2),
            (Shape::d2(7, 16, 1), 0.45, 1),
            (Shape::new(1, [500, 1, 1], 1), 0.1, 2),
            (Shape::new(1, [77, 1, 1], 4), 0.25, 1),
            (Shape::new(3, [24, 16, 20], 1), 0.1, 1),
            (Shape::new(3, [16, 9, 130], 2), 0.25, 1),
            (Shape::new(3, [20, 1, 1], 1), 0.1, 1),
            // Several runs along z in every plane, then y from the (z, y) order.
            (Shape::new(3, [6, 30, 200], 3), 0.04, 2),
            (Shape::new(3, [5, 200, 3], 1), 0.04, 1),
        ];
        for (i, &(shape, radius, passes)) in cases.iter().enumerate() {
            let src = noise(shape, i as u32);
            let want = box_blur_reference(&src, radius, passes);
            for threads in [1, 3] {
                let got = box_blur(src.clone(), radius, passes, par(threads)).unwrap();
                let same = got
                    .data()
                    .iter()
                    .zip(want.data())
                    .all(|(a, b)| a.to_bits() == b.to_bits());
                assert!(same, "case {i} {shape:?} r {radius} threads {threads}");
            }
        }
    }

    /// The in-place passes of `fused.rs` on chunkings with every kind of edge: several runs per
    /// chunk, a last chunk shorter than a run or than the window (all its rows from halos), a
    /// height that is not a multiple of the run; and one radius too large for the ring (the
    /// scratch-field passes).
    #[test]
    fn in_place_passes_equal_the_reference_on_any_chunking() {
        let cases: &[(Shape, f32, bool)] = &[
            (Shape::d2(50, 300, 1), 0.02, true),
            (Shape::d2(33, 200, 4), 0.05, true),
            (Shape::d2(40, 130, 2), 0.03, true),
            (Shape::d2(9, 1000, 1), 0.004, true),
            (Shape::d2(17, 70, 3), 0.1, false),
            (Shape::d2(64, 4, 1), 0.25, false),
            // No y radius: x in place through a copy of each block.
            (Shape::d2(300, 1, 4), 0.1, true),
            (Shape::new(1, [1000, 1, 1], 1), 0.05, true),
        ];
        for (i, &(shape, radius, fits)) in cases.iter().enumerate() {
            let ry = blur_radii(shape, radius)[1];
            assert_eq!(
                super::super::fused::ring_fits(shape.height() as usize, ry),
                fits,
                "case {i}"
            );
            let src = noise(shape, 40 + i as u32);
            let want = box_blur_reference(&src, radius, 2);
            assert_eq!(
                try_box_blur_reference(&src, radius, 2).unwrap().data(),
                want.data()
            );
            for threads in [1, 2, 3, 4, 8] {
                let got = box_blur(src.clone(), radius, 2, par(threads)).unwrap();
                let same = got
                    .data()
                    .iter()
                    .zip(want.data())
                    .all(|(a, b)| a.to_bits() == b.to_bits());
                assert!(same, "case {i} {shape:?} r {radius} threads {threads}");
            }
        }
    }

    #[test]
    fn single_axis_passes_equal_the_reference() {
        let src = noise(Shape::new(3, [40, 30, 140], 1), 7);
        for axis in 0..3 {
            let r = [5, 3, 60][axis];
            let mut want = Field::try_new(src.shape()).unwrap();
            reference_axis(&src, &mut want, axis, r);
            let mut got = Field::try_new(src.shape()).unwrap();
            box_blur_axis(&src, &mut got, axis, r, par(2)).unwrap();
            assert_eq!(got.data(), want.data(), "axis {axis}");
        }
    }

    #[test]
    fn constants_come_back_exactly_and_radius_zero_is_identity() {
        for shape in [Shape::d2(70, 33, 4), Shape::new(3, [12, 10, 9], 1)] {
            let n = shape.values().unwrap() as usize;
            let c = Field::from_vec(shape, vec![0.123_456_79; n]).unwrap();
            let out = box_blur(c.clone(), 0.2, 3, par(2)).unwrap();
            assert!(out.data().iter().all(|v| *v == 0.123_456_79));
            let src = noise(shape, 3);
            assert_eq!(box_blur(src.clone(), 0.0, 3, par(2)).unwrap(), src);
        }
    }

    #[test]
    fn the_mean_is_preserved() {
        let src = noise(Shape::d2(256, 128, 1), 11);
        let mean = |f: &Field| f.data().iter().map(|v| f64::from(*v)).sum::<f64>() / 32768.0;
        for (radius, passes) in [(0.004, 1), (0.05, 3), (0.25, 2)] {
            let out = box_blur(src.clone(), radius, passes, par(1)).unwrap();
            let (a, b) = (mean(&src), mean(&out));
            assert!((a - b).abs() < 1e-6, "{radius} {passes}: {a} vs {b}");
        }
    }

    #[test]
    fn a_corner_pixel_spreads_to_all_four_corners() {
        let shape = Shape::d2(32, 16, 1);
        let mut f = Field::try_new(shape).unwrap();
        f.data_mut()[0] = 1.0;
        let out = box_blur(f, 0.0625, 1, par(1)).unwrap(); // r = 2 along x, 1 along y
        let at = |x: i64, y: i64| out.at(x, y, 0, 0);
        let w = 1.0 / 15.0;
        for (x, y) in [(0, 0), (31, 15), (30, 0), (0, 15), (2, 1)] {
            assert!((at(x, y) - w).abs() < 1e-6, "({x}, {y}) = {}", at(x, y));
        }
        assert!(at(3, 0).abs() < 1e-7 && at(0, 2).abs() < 1e-7 && at(16, 8).abs() < 1e-7);
    }

    /// Drift against an `f64` direct sum, worst case over noise, an offset field and a ramp.
    #[test]
    fn drift_stays_far_below_a_16_bit_step() {
        let shape = Shape::d2(1024, 16, 1);
        let noise = noise(shape, 5);
        let offset: Vec<f32> = noise.data().iter().map(|v| 15.0 + v).collect();
        let ramp: Vec<f32> = (0..16 * 1024)
            .map(|i| 0.3 + (i % 1024) as f32 * 1.237e-4)
            .collect();
        for data in [noise.into_vec(), offset, ramp] {
            let f = Field::from_vec(shape, data).unwrap();
            for radius in [0.001, 0.016, 0.0625, 0.25] {
                let r = blur_radii(shape, radius)[0];
                let mut got = Field::try_new(shape).unwrap();
                box_blur_axis(&f, &mut got, 0, r, par(1)).unwrap();
                let worst = (0..16 * 1024)
                    .map(|i| {
                        let (x, y) = ((i % 1024) as i64, (i / 1024) as i64);
                        let sum: f64 = (-(r as i64)..=r as i64)
                            .map(|j| f64::from(f.at(x + j, y, 0, 0)))
                            .sum();
                        (sum / (2 * r + 1) as f64 - f64::from(got.data()[i])).abs()
                    })
                    .fold(0.0, f64::max);
                assert!(worst * 65535.0 < 0.2, "r {r}: {} steps", worst * 65535.0);
            }
        }
    }
}
