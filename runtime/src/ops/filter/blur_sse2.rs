//! The x pass of the box blur for grey fields, eight rows at a time with SSE2.
//!
//! Along x the running sum of a row is a chain of dependent additions, and the samples of one
//! row are side by side in memory, so they cannot share a vector. Instead eight rows are
//! transposed, 4×4 tile by tile, into a buffer `t` where `t[i]` holds column `i − r` (wrapped) of
//! all eight rows; the running sums of the eight rows then advance together in two vectors, and
//! each tile of four results is transposed back into the rows. Per sample this is exactly the
//! arithmetic of `blur.rs` (same operations, same order); `fast_path_equals_reference_bit_for_bit`
//! checks it.
//!
//! Portable Rust compiled the transposes to scalar moves (1.2 Gpx/s at 1024², a third of a copy);
//! with these intrinsics the pass runs at 57–61 % of a copy for r ≤ 64. Three details are worth
//! about a fifth of the pass together: while a group is blurred, the next group's rows (the
//! 32 KiB after it) are prefetched two cache lines per tile, since the hardware prefetcher sees
//! only the current group's eight streams; the wrapped columns of `t` are filled by two block
//! copies, not a modulo per column; and the destination is split into its eight rows once per
//! group, so the stores index plain slices. `unsafe` is confined to
//! this module: the call into the `#[target_feature]` function (sound because SSE2 is part of the
//! x86_64 baseline) and the unaligned 4-float loads and stores on bounds-checked slices (setting
//! lanes one by one compiled to two 8-byte moves and a shuffle per load, 7–11 % slower).
#![allow(unsafe_code)]

use alloc::vec::Vec;
use core::arch::x86_64::{
    __m128, _MM_HINT_T1, _mm_add_ps, _mm_cvtss_f32, _mm_loadu_ps, _mm_movehl_ps, _mm_movelh_ps,
    _mm_mul_ps, _mm_prefetch, _mm_set1_ps, _mm_setr_ps, _mm_setzero_ps, _mm_shuffle_ps,
    _mm_storeu_ps, _mm_sub_ps, _mm_unpackhi_ps, _mm_unpacklo_ps,
};

/// Rows per group: two vectors of four.
const G: usize = 8;

/// One column of a group: rows 0–3 and 4–7.
#[derive(Clone, Copy)]
struct Column(__m128, __m128);

/// The transposed columns of a group of eight rows, kept by the caller so that a pass allocates
/// them once per thread, not once per group.
#[derive(Default)]
pub struct Columns(Vec<Column>);

impl core::fmt::Debug for Columns {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_tuple("Columns").field(&self.0.len()).finish()
    }
}

impl Columns {
    /// Columns −r .. w + r, and 4 more so the last tile may read past the row's end.
    pub fn len_for(w: usize, r: usize) -> usize {
        w + 2 * r + 5
    }

    /// Bytes of the buffer for rows of `w` samples and radius `r`.
    #[cfg(feature = "fast")]
    pub fn bytes(w: usize, r: usize) -> u64 {
        (Self::len_for(w, r) * size_of::<Column>()) as u64
    }

    /// Makes room for rows of `w` samples and radius `r`; `false` if the allocation failed.
    pub fn reserve(&mut self, w: usize, r: usize) -> bool {
        let len = Self::len_for(w, r);
        if self.0.len() < len {
            if self.0.try_reserve_exact(len - self.0.len()).is_err() {
                return false;
            }
            self.0.resize(len, Column(zero(), zero()));
        }
        true
    }
}

fn zero() -> __m128 {
    // SAFETY: SSE2 is part of the x86_64 baseline (see `x_rows_grey8`).
    unsafe { _mm_setzero_ps() }
}

/// Blurs the leading groups of eight rows of `src` (rows of `w` values) into `dst` (rows every
/// `stride ≥ w` values) along x with radius `r` and runs of `run` samples (a multiple of 8),
/// using `cols` as its buffer. Returns how many rows it did: a multiple of 8, or 0 if the buffer
/// could not be allocated (the caller does the rest).
pub fn x_rows_grey8(
    src: &[f32],
    dst: &mut [f32],
    stride: usize,
    w: usize,
    r: usize,
    run: usize,
    cols: &mut Columns,
) -> usize {
    // SAFETY: `x_rows_grey8_sse2` only needs SSE2, which every x86_64 CPU has (it is part of the
    // target's baseline features, so this module is never compiled for a CPU without it).
    unsafe { x_rows_grey8_sse2(src, dst, stride, w, r, run, cols) }
}

#[target_feature(enable = "sse2")]
fn x_rows_grey8_sse2(
    src: &[f32],
    dst: &mut [f32],
    stride: usize,
    w: usize,
    r: usize,
    run: usize,
    cols: &mut Columns,
) -> usize {
    let stride = stride.max(w);
    // Rows of `dst`: the last one needs only `w` values.
    let dst_rows = match dst.len().checked_sub(w) {
        Some(rest) => rest / stride + 1,
        None => 0,
    };
    let groups = dst_rows.min(src.len() / w.max(1)) / G;
    if groups == 0 || !cols.reserve(w, r) {
        return 0;
    }
    let t = &mut cols.0[..Columns::len_for(w, r)];
    for (gi, s) in src.chunks_exact(G * w).take(groups).enumerate() {
        fill(t, s, w, r);
        let start = gi * G * stride;
        let d = &mut dst[start..start + (G - 1) * stride + w];
        // The next eight rows follow these in memory.
        let next = s.as_ptr().wrapping_add(G * w).cast::<i8>();
        blur_group(t, d, stride, w, r, run, next);
    }
    groups * G
}

/// `t[i]` = column `(i − r) mod w` of the eight rows of `src`.
#[target_feature(enable = "sse2")]
fn fill(t: &mut [Column], src: &[f32], w: usize, r: usize) {
    let rows: [&[f32]; G] = core::array::from_fn(|g| &src[g * w..(g + 1) * w]);
    let mut x = 0;
    while x + 4 <= w {
        let a = transpose(
            load(&rows[0][x..]),
            load(&rows[1][x..]),
            load(&rows[2][x..]),
            load(&rows[3][x..]),
        );
        let b = transpose(
            load(&rows[4][x..]),
            load(&rows[5][x..]),
            load(&rows[6][x..]),
            load(&rows[7][x..]),
        );
        for i in 0..4 {
            t[r + x + i] = Column(a[i], b[i]);
        }
        x += 4;
    }
    for x in x..w {
        let v = |g: usize| rows[g][x];
        t[r + x] = Column(
            _mm_setr_ps(v(0), v(1), v(2), v(3)),
            _mm_setr_ps(v(4), v(5), v(6), v(7)),
        );
    }
    // The wrapped columns: `t[i] = t[i + w]` before the row, `t[i] = t[i − w]` after it while
    // that is within the row (always the `r` columns the sums need, as `r < w`). The remainder,
    // read only by the lanes of a last tile past the row's end, is wrapped with a division.
    t.copy_within(w..w + r, 0);
    let after = (t.len() - r - w).min(w);
    t.copy_within(r..r + after, r + w);
    for i in r + w + after..t.len() {
        t[i] = t[r + (i + w - r) % w];
    }
}

/// The running sums of eight rows: runs of `run` samples, four samples per step.
#[target_feature(enable = "sse2")]
fn blur_group(
    t: &[Column],
    dst: &mut [f32],
    stride: usize,
    w: usize,
    r: usize,
    run: usize,
    next: *const i8,
) {
    let mut ahead = 0usize;
    let ahead_end = G * w * 4;
    let k = _mm_set1_ps(1.0 / (2 * r + 1) as f32);
    let win = 2 * r + 1;
    // The eight output rows (`dst` holds seven strides and one row).
    let mut rest = dst;
    let mut rows: [&mut [f32]; G] = core::array::from_fn(|g| {
        let at = if g + 1 < G { stride } else { w }.min(rest.len());
        let (row, tail) = core::mem::take(&mut rest).split_at_mut(at);
        rest = tail;
        row.get_mut(..w).unwrap_or_default()
    });
    let mut b0 = 0;
    while b0 < w {
        let b1 = (b0 + run).min(w);
        let c = t[b0 + r];
        let (mut s0, mut s1) = (_mm_setzero_ps(), _mm_setzero_ps());
        for v in &t[b0..b0 + win] {
            s0 = _mm_add_ps(s0, _mm_sub_ps(v.0, c.0));
            s1 = _mm_add_ps(s1, _mm_sub_ps(v.1, c.1));
        }
        let mut x = b0;
        while x < b1 {
            let mut o0 = [_mm_setzero_ps(); 4];
            let mut o1 = [_mm_setzero_ps(); 4];
            let (plus, minus) = (&t[x + win..x + win + 4], &t[x..x + 4]);
            for i in 0..4 {
                o0[i] = _mm_add_ps(c.0, _mm_mul_ps(s0, k));
                o1[i] = _mm_add_ps(c.1, _mm_mul_ps(s1, k));
                s0 = _mm_add_ps(s0, _mm_sub_ps(plus[i].0, minus[i].0));
                s1 = _mm_add_ps(s1, _mm_sub_ps(plus[i].1, minus[i].1));
            }
            if ahead < ahead_end {
                _mm_prefetch::<_MM_HINT_T1>(next.wrapping_add(ahead));
                _mm_prefetch::<_MM_HINT_T1>(next.wrapping_add(ahead + 64));
                ahead += 128;
            }
            let a = transpose(o0[0], o0[1], o0[2], o0[3]);
            let b = transpose(o1[0], o1[1], o1[2], o1[3]);
            let (top, bottom) = rows.split_at_mut(4);
            if x + 4 <= b1 {
                for g in 0..4 {
                    store(&mut top[g][x..x + 4], a[g]);
                    store(&mut bottom[g][x..x + 4], b[g]);
                }
            } else {
                for g in 0..4 {
                    store_part(&mut top[g][x..b1], a[g]);
                    store_part(&mut bottom[g][x..b1], b[g]);
                }
            }
            x += 4;
        }
        b0 = b1;
    }
}

/// The first four values of `s` (which must have them).
#[inline]
#[target_feature(enable = "sse2")]
fn load(s: &[f32]) -> __m128 {
    let s = &s[..4];
    // SAFETY: `s` holds four floats (the slice above is bounds-checked); `loadu` has no
    // alignment requirement.
    unsafe { _mm_loadu_ps(s.as_ptr()) }
}

/// Stores `v` into the first four values of `d` (which must have them).
#[inline]
#[target_feature(enable = "sse2")]
fn store(d: &mut [f32], v: __m128) {
    let d = &mut d[..4];
    // SAFETY: `d` holds four floats (bounds-checked above); `storeu` has no alignment requirement.
    unsafe { _mm_storeu_ps(d.as_mut_ptr(), v) }
}

/// Stores the first `d.len()` (< 4) lanes of `v`: the end of a row.
#[target_feature(enable = "sse2")]
fn store_part(d: &mut [f32], v: __m128) {
    let lanes = [
        _mm_cvtss_f32(v),
        _mm_cvtss_f32(_mm_shuffle_ps::<0b01_01_01_01>(v, v)),
        _mm_cvtss_f32(_mm_movehl_ps(v, v)),
    ];
    for (d, l) in d.iter_mut().zip(lanes) {
        *d = l;
    }
}

/// Rows `a, b, c, d` of a 4×4 tile to its columns.
#[inline]
#[target_feature(enable = "sse2")]
fn transpose(a: __m128, b: __m128, c: __m128, d: __m128) -> [__m128; 4] {
    let (ab_lo, cd_lo) = (_mm_unpacklo_ps(a, b), _mm_unpacklo_ps(c, d));
    let (ab_hi, cd_hi) = (_mm_unpackhi_ps(a, b), _mm_unpackhi_ps(c, d));
    [
        _mm_movelh_ps(ab_lo, cd_lo),
        _mm_movehl_ps(cd_lo, ab_lo),
        _mm_movelh_ps(ab_hi, cd_hi),
        _mm_movehl_ps(cd_hi, ab_hi),
    ]
}
