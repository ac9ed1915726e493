//! One pass of the 1D or 2D box blur in place: the x pass and the y pass fused through a ring of
//! rows, so the field is read and written once per pass and no scratch field is needed.
//!
//! The arithmetic is that of `blur.rs`, unchanged: `L` is the field blurred along x (each row on
//! its own), and output row `i` of a run starting at `b` is `c + S·k` with `c = L[b]` and the
//! running sum `S` over rows of `L`, restarted at every run start. Only *where* `L` lives
//! changes: instead of a whole field, the rows of `L` that the y sums still need are kept in a
//! ring of `2r + 10` rows (rounded up to 8), computed from the input rows just before the y sums
//! reach them. Output row `i` overwrites input row `i`, whose `L` row was computed earlier, so the
//! operator writes in place.
//!
//! Two things need `L` rows whose input rows are overwritten by then: the wrap (the last rows
//! need `L` of the first ones) and, with several threads, the neighbours of each chunk of rows.
//! So the rows are cut into chunks at run starts (their count depends on the thread count; the
//! result does not, since every output row is computed by the same operations whatever the
//! chunk), and a first phase computes the `2r + 1` rows of `L` around every chunk boundary (the
//! first chunk's start stands for the end, too) into a halo buffer before any row is written.
//! The second phase runs the chunks: `L` rows within `r` of the chunk's ends come from the halos,
//! the others from the ring. Each row of `L` is computed exactly once.
//!
//! Memory per thread: the ring, a centre row and a row of sums, and a halo (`2r + 1` rows) per
//! chunk (one chunk on one thread, two per thread on several), ring and halo rows each padded by
//! one cache line ([`row_stride`]; 7 % faster on 4 KiB rows); [`ring_fits`] sends radii whose
//! ring would outgrow half the field to the scratch-field passes of `blur.rs`.
//!
//! Why: as two separate passes the operator read and wrote the whole field twice and needed a
//! fresh field of scratch, which (page faults for 16 MiB at 1024² RGBA) cost as much as the
//! passes themselves; the ring stays in the core's cache.

use alloc::vec::Vec;

use crate::exec::ExecError;
use crate::field::try_zeroed;
use crate::ops::def::oom;
use crate::par::Par;

use super::blur::{XScratch, run_length, weight, x_block_rows, x_rows_any};

/// Rows of the ring for y radius `ry` (see [`chunk`] for why this many).
fn ring_rows(ry: usize) -> usize {
    (2 * ry + 10).next_multiple_of(8)
}

/// Values between the starts of two rows of the ring or a halo: a row and one cache line, so
/// that rows are not all 4 KiB apart (a row of 1024 grey samples is exactly 4 KiB). Rows on one
/// 4 KiB grid map to the same set of the first-level cache, whose 8 ways are then shared by
/// every stream of the y sums (two output rows, two entering and two leaving rows, centre and
/// sums), and a load after a store to another row's same offset waits for it (4K aliasing).
fn row_stride(row_len: usize) -> usize {
    row_len + 16
}

/// Rows each thread holds: ring, centre, sums, two halos.
fn rows_per_thread(ry: usize) -> usize {
    ring_rows(ry) + 2 + 2 * (2 * ry + 1)
}

/// Whether a 2D pass with y radius `ry` on `h` rows runs here (else through a scratch field):
/// when one thread's rows are at most half the field.
pub fn ring_fits(h: usize, ry: usize) -> bool {
    ry == 0 || 2 * rows_per_thread(ry) <= h
}

/// Scratch bytes of [`pass`] on rows of `w` samples of `ch` channels: `(one thread, each
/// further thread)`.
#[cfg(feature = "fast")]
pub fn scratch(w: usize, ch: usize, rx: usize, ry: usize) -> (u64, u64) {
    let row = (w * ch * 4) as u64;
    let padded = (row_stride(w * ch) * 4) as u64;
    let xs = XScratch::bytes(w, ch, rx);
    if ry == 0 {
        let t = x_block_rows(w * ch) as u64 * row + xs;
        return (t, t);
    }
    let halo = (2 * ry + 1) as u64 * padded;
    let own = ring_rows(ry) as u64 * padded + 2 * row + xs;
    // A halo per chunk: one for one thread; `2t` for `t ≥ 2` threads, within `1 + 3(t − 1)`.
    (own + halo, own + 3 * halo)
}

/// One pass in place over `h` rows of `w` samples of `ch` channels: x with radius `rx`, then y
/// with radius `ry` (either may be 0; `ry` at most `(h − 1)/2`).
pub fn pass(
    data: &mut [f32],
    w: usize,
    h: usize,
    ch: usize,
    rx: usize,
    ry: usize,
    par: Par<'_>,
) -> Result<(), ExecError> {
    let row_len = w * ch;
    if ry == 0 {
        // Along x only: each block is copied aside and blurred back into place.
        let block_rows = x_block_rows(row_len);
        return par.blocks_with(
            data,
            row_len,
            block_rows,
            || {
                Ok((
                    XScratch::new(w, ch, rx)?,
                    try_zeroed(block_rows * row_len).map_err(|_| oom())?,
                ))
            },
            |(xs, copy), _, rows| {
                let copy = &mut copy[..rows.len()];
                copy.copy_from_slice(rows);
                x_rows_any(copy, rows, row_len, w, ch, rx, xs);
            },
        );
    }
    let stride = row_stride(row_len);
    let g = Geometry {
        w,
        ch,
        rx,
        ry,
        row_len,
        stride,
        run: run_length(ry),
    };
    let runs = h.div_ceil(g.run);
    let threads = par.participants(runs);
    // One chunk for one thread; otherwise two per thread, so that the runs split evenly (with
    // `2t − 1` chunks, 8 runs on 2 threads made chunks of 3, 3 and 2 runs: one thread did 5) and a
    // thread that the machine slows still leaves work to the other.
    let wanted = if threads == 1 { 1 } else { 2 * threads };
    let chunk_rows = runs.div_ceil(wanted.min(runs)) * g.run;
    let chunks = h.div_ceil(chunk_rows);
    let halo_rows = 2 * ry + 1;
    let halo_len = halo_rows * stride;
    let mut halo = try_zeroed(chunks * halo_len).map_err(|_| oom())?;

    // Phase 1: the L rows b − ry ..= b + ry around each chunk start b, wrapped, before any input
    // row is overwritten.
    let src: &[f32] = data;
    par.blocks_with(
        &mut halo,
        stride,
        halo_rows,
        || XScratch::new(w, ch, rx),
        |xs, first, out| {
            let b = first / halo_rows * chunk_rows;
            let mut j = 0;
            while j < halo_rows {
                let row = (b + h + j - ry) % h;
                let count = (halo_rows - j).min(h - row);
                x_rows_any(
                    &src[row * row_len..(row + count) * row_len],
                    &mut out[j * stride..(j + count) * stride],
                    stride,
                    w,
                    ch,
                    rx,
                    xs,
                );
                j += count;
            }
        },
    )?;

    // Phase 2: every chunk, in place.
    let halo = &halo;
    par.blocks_with(
        data,
        row_len,
        chunk_rows,
        || Ring::new(&g),
        |ring, a, rows| {
            let k = a / chunk_rows;
            let next = if k + 1 == chunks { 0 } else { k + 1 };
            let halos = [
                &halo[k * halo_len..(k + 1) * halo_len],
                &halo[next * halo_len..(next + 1) * halo_len],
            ];
            chunk(&g, ring, rows, a, halos);
        },
    )
}

#[derive(Clone, Copy, Debug)]
struct Geometry {
    w: usize,
    ch: usize,
    rx: usize,
    ry: usize,
    row_len: usize,
    /// Between rows of the ring and the halos.
    stride: usize,
    run: usize,
}

/// A thread's buffers.
#[derive(Debug)]
struct Ring {
    /// `ring_rows(ry)` rows of L.
    lines: Vec<f32>,
    /// L at the current run's start.
    centre: Vec<f32>,
    /// The running sums of a row.
    sums: Vec<f32>,
    xs: XScratch,
}

impl Ring {
    fn new(g: &Geometry) -> Result<Self, ExecError> {
        Ok(Ring {
            lines: try_zeroed(ring_rows(g.ry) * g.stride).map_err(|_| oom())?,
            centre: try_zeroed(g.row_len).map_err(|_| oom())?,
            sums: try_zeroed(g.row_len).map_err(|_| oom())?,
            xs: XScratch::new(g.w, g.ch, g.rx)?,
        })
    }
}

/// Where the L rows of the chunk `a..e` are. Rows are named by `j + ry` for the unwrapped row
/// number `j` (`a − ry ≤ j ≤ e + ry`), so that none is negative.
#[derive(Clone, Copy)]
struct Rows<'a> {
    a: usize,
    e: usize,
    ry: usize,
    row_len: usize,
    stride: usize,
    /// L rows `a − ry ..= a + ry` and `e − ry ..= e + ry`.
    halos: [&'a [f32]; 2],
    /// The ring holds L rows `first..e − ry`, row `j` at slot `(j − first) mod slots`.
    ring: &'a [f32],
    first: usize,
    slots: usize,
}

impl<'a> Rows<'a> {
    /// L row `jr − ry`.
    #[inline]
    fn get(&self, jr: usize) -> &'a [f32] {
        let (len, ry) = (self.stride, self.ry);
        let (start, rows) = if jr <= self.a + 2 * ry {
            (jr - self.a, self.halos[0])
        } else if jr >= self.e {
            (jr - self.e, self.halos[1])
        } else {
            ((jr - ry - self.first) % self.slots, self.ring)
        };
        &rows[start * len..start * len + self.row_len]
    }
}

/// The output rows `a..a + rows.len()/row_len` of one chunk, written over its input rows.
///
/// Ring size: when output rows `i, i + 1` are computed, L rows `i − ry ..= i + ry + 2` are read
/// and rows are computed ahead in groups of up to 8 until `i + ry + 2` is there, so at most
/// `2·ry + 10` rows are needed at once; the initial sum of a run needs `b − ry ..= b + ry`.
fn chunk(g: &Geometry, ring: &mut Ring, rows: &mut [f32], a: usize, halos: [&[f32]; 2]) {
    let Geometry {
        w,
        ch,
        rx,
        ry,
        row_len,
        stride,
        run,
    } = *g;
    let e = a + rows.len() / row_len;
    let k = weight(ry);
    let slots = ring_rows(ry);
    let first = a + ry + 1;
    let last = e.saturating_sub(ry).max(first);
    let mut computed = first;
    let Ring {
        lines,
        centre,
        sums,
        xs,
    } = ring;
    // L rows up to (not including) `upto`, in groups of 8 aligned with the ring's slots.
    let mut compute = |upto: usize, rows: &[f32], lines: &mut [f32]| {
        while computed < upto.min(last) {
            let count = (last - computed).min(8);
            let slot = (computed - first) % slots;
            x_rows_any(
                &rows[(computed - a) * row_len..(computed - a + count) * row_len],
                &mut lines[slot * stride..(slot + count) * stride],
                stride,
                w,
                ch,
                rx,
                xs,
            );
            computed += count;
        }
    };
    let template = Rows {
        a,
        e,
        ry,
        row_len,
        stride,
        halos,
        ring: &[],
        first,
        slots,
    };
    let mut b = a;
    while b < e {
        let end = (b + run).min(e);
        // The run's start: its centre row and the initial sum over L rows b − ry ..= b + ry.
        compute(b + ry + 1, rows, lines);
        let l = Rows {
            ring: lines,
            ..template
        };
        centre.copy_from_slice(l.get(b + ry));
        sums.fill(0.0);
        for jr in b..=b + 2 * ry {
            for ((s, v), c) in sums.iter_mut().zip(l.get(jr)).zip(centre.iter()) {
                *s += *v - *c;
            }
        }
        let mut i = b;
        while i < end {
            compute(i + ry + 3, rows, lines);
            let l = Rows {
                ring: lines,
                ..template
            };
            // Output row i adds L row i + ry + 1 and drops L row i − ry.
            let (plus, minus) = (|i: usize| l.get(i + 2 * ry + 1), |i: usize| l.get(i));
            let out = &mut rows[(i - a) * row_len..];
            if i + 2 <= end {
                let (o0, rest) = out.split_at_mut(row_len);
                let o1 = &mut rest[..row_len];
                two_steps(
                    o0,
                    o1,
                    sums,
                    centre,
                    [plus(i), minus(i)],
                    [plus(i + 1), minus(i + 1)],
                    k,
                );
                i += 2;
            } else {
                one_step(&mut out[..row_len], sums, centre, plus(i), minus(i), k);
                i += 1;
            }
        }
        b = end;
    }
}

/// Output rows `i` and `i + 1`: `o = c + S·k`, then `S += plus − minus`, twice (the sums and
/// centres are read once for both).
#[inline]
fn two_steps(
    o0: &mut [f32],
    o1: &mut [f32],
    sums: &mut [f32],
    c: &[f32],
    [p0, m0]: [&[f32]; 2],
    [p1, m1]: [&[f32]; 2],
    k: f32,
) {
    let n = sums.len();
    let (o0, o1, c, p0, m0, p1, m1) = (
        &mut o0[..n],
        &mut o1[..n],
        &c[..n],
        &p0[..n],
        &m0[..n],
        &p1[..n],
        &m1[..n],
    );
    for (j, s) in sums.iter_mut().enumerate() {
        // Every load before any store: output rows, ring rows and halos are whole rows 4 KiB
        // apart, so a load issued after a store to the same offset of another row is taken for
        // one that depends on it (4K aliasing) and waits.
        let (cj, s0, a0, b0, a1, b1) = (c[j], *s, p0[j], m0[j], p1[j], m1[j]);
        let s1 = s0 + (a0 - b0);
        o0[j] = cj + s0 * k;
        o1[j] = cj + s1 * k;
        *s = s1 + (a1 - b1);
    }
}

/// One output row (the last of an odd-length run).
#[inline]
fn one_step(o: &mut [f32], sums: &mut [f32], c: &[f32], plus: &[f32], minus: &[f32], k: f32) {
    for ((((o, s), p), m), c) in o
        .iter_mut()
        .zip(sums.iter_mut())
        .zip(plus)
        .zip(minus)
        .zip(c)
    {
        // Loads before stores, as in `two_steps`.
        let (cj, s0, p, m) = (*c, *s, *p, *m);
        *o = cj + s0 * k;
        *s = s0 + (p - m);
    }
}
