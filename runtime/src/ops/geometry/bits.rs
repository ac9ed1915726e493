//! Sign bit words: a volume's `density ≥ T` as one bit per sample, 64 samples to a word, and the
//! word operations that find edge crossings and surface cells without looking at a sample twice.
//!
//! A row of `w` samples takes `⌈w / 64⌉` words; bit `x % 64` of word `x / 64` is sample `x`, and
//! the bits past `w` are 0. Layers are `h` rows, stored one after another.
//!
//! Only the fast extractor uses them; the reference one (without `fast`) reads samples.
#![cfg_attr(not(feature = "fast"), allow(dead_code))]

/// Bit `x` of a row of sign words.
#[cfg(test)]
#[inline]
pub fn bit(row: &[u64], x: usize) -> usize {
    (row[x >> 6] >> (x & 63)) as usize & 1
}

/// Bits `x` and `x + 1` of a row (`bit(x) | bit(x + 1) << 1`).
#[inline(always)]
pub fn pair(row: &[u64], x: usize) -> usize {
    let (i, s) = (x >> 6, x & 63);
    if s < 63 {
        (row[i] >> s) as usize & 3
    } else {
        (row[i] >> 63) as usize | (row.get(i + 1).map_or(0, |w| *w as usize & 1) << 1)
    }
}

/// Word `i` of `row` shifted right by one bit across word boundaries (bit x = old bit x + 1).
#[inline]
pub fn shr1(row: &[u64], i: usize) -> u64 {
    let hi = row.get(i + 1).map_or(0, |w| w << 63);
    (row[i] >> 1) | hi
}

/// Word `i` of the mask of bits `< n`.
#[inline]
pub fn below(n: usize, i: usize) -> u64 {
    let start = i * 64;
    if n >= start + 64 {
        !0
    } else if n <= start {
        0
    } else {
        (1u64 << (n - start)) - 1
    }
}

/// Writes `density ≥ t` of each sample of `row` as bits.
///
/// The comparisons go to bytes first (a loop the compiler turns into vector compares), and eight
/// bytes of 0/1 become eight bits by one multiplication: with `x = Σ bᵢ·2⁸ⁱ`, the product
/// `x·0x0102_0408_1020_4080` has `bᵢ` at bit `56 + i` and no carries (every term is a distinct
/// power of two), so its top byte is the packed byte. A plain bit-by-bit loop was 4× slower.
#[inline]
pub fn signs_of_row(row: &[f32], t: f32, out: &mut [u64]) {
    for (chunk, word) in row.chunks(64).zip(out.iter_mut()) {
        let mut bytes = [0u8; 64];
        for (b, &v) in bytes.iter_mut().zip(chunk) {
            *b = u8::from(v >= t);
        }
        let mut bits = 0u64;
        for (k, eight) in bytes.chunks_exact(8).enumerate() {
            let mut x = [0u8; 8];
            x.copy_from_slice(eight);
            let packed = u64::from_le_bytes(x).wrapping_mul(0x0102_0408_1020_4080) >> 56;
            bits |= packed << (8 * k);
        }
        *word = bits;
    }
}

/// Word `i` of the crossings of the edges in direction `dir` that start in row `near`, whose far
/// ends lie in row `far` (the same row for x, the next row for y, the layer above for z, …), in a
/// row of `w` samples.
#[inline(always)]
pub fn crossings(dir: u8, near: &[u64], far: &[u64], i: usize, w: usize) -> u64 {
    if dir & 1 == 1 {
        (near[i] ^ shr1(far, i)) & below(w - 1, i)
    } else {
        near[i] ^ far[i]
    }
}

/// Word `i` of the cells of a cell row that hold surface (corners not all alike), from the four
/// sample rows at its corners: `r00` (y, z), `r01` (y + 1, z), `r10` (y, z + 1), `r11`.
#[inline(always)]
pub fn mixed(r: [&[u64]; 4], i: usize, w: usize) -> u64 {
    let any = r[0][i] | r[1][i] | r[2][i] | r[3][i];
    let all = r[0][i] & r[1][i] & r[2][i] & r[3][i];
    let (any_next, all_next) = match r[0].get(i + 1) {
        Some(_) => (
            r[0][i + 1] | r[1][i + 1] | r[2][i + 1] | r[3][i + 1],
            r[0][i + 1] & r[1][i + 1] & r[2][i + 1] & r[3][i + 1],
        ),
        None => (0, 0),
    };
    let any_cell = any | (any >> 1) | (any_next << 63);
    let all_cell = all & ((all >> 1) | (all_next << 63));
    any_cell & !all_cell & below(w - 1, i)
}

/// The corner case (bit `c` = corner `c` inside) of cell `x` of a cell row.
#[inline(always)]
pub fn case(r: [&[u64]; 4], x: usize) -> usize {
    pair(r[0], x) | pair(r[1], x) << 2 | pair(r[2], x) << 4 | pair(r[3], x) << 6
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec;
    use alloc::vec::Vec;

    #[test]
    fn signs_pack_one_bit_per_sample_in_order() {
        let row: Vec<f32> = (0..150).map(|i| ((i * 37) % 11) as f32 / 10.0).collect();
        let mut words = vec![0u64; 3];
        signs_of_row(&row, 0.5, &mut words);
        for (x, v) in row.iter().enumerate() {
            assert_eq!(bit(&words, x) == 1, *v >= 0.5, "sample {x}");
        }
        assert_eq!(words[2] >> (150 - 128), 0, "bits past the row stay clear");
        for x in 0..149 {
            assert_eq!(
                pair(&words, x),
                bit(&words, x) | bit(&words, x + 1) << 1,
                "{x}"
            );
        }
    }

    #[test]
    fn word_helpers() {
        assert_eq!(below(70, 0), !0);
        assert_eq!(below(70, 1), (1 << 6) - 1);
        assert_eq!(below(64, 1), 0);
        let row = [0b1010u64, 1];
        assert_eq!(shr1(&row, 0), 0b101 | 1 << 63);
        assert_eq!(shr1(&row, 1), 0);
    }

    /// `mixed` and `crossings` against sample-by-sample definitions on random rows.
    #[test]
    fn masks_match_their_definitions() {
        let w: usize = 130;
        let words = w.div_ceil(64);
        let mut rng = crate::rng::Lcg::new(5);
        let rows: Vec<Vec<u64>> = (0..4)
            .map(|_| {
                let row: Vec<f32> = (0..w).map(|_| rng.next_f32()).collect();
                let mut out = vec![0u64; words];
                signs_of_row(&row, 0.7, &mut out);
                out
            })
            .collect();
        let r = [&rows[0][..], &rows[1][..], &rows[2][..], &rows[3][..]];
        for x in 0..w {
            let m = mixed(r, x / 64, w) >> (x % 64) & 1 == 1;
            let c = if x + 1 < w { case(r, x) } else { 0 };
            let want = x + 1 < w && c != 0 && c != 255;
            assert_eq!(m, want, "cell {x}");
            let cx = crossings(1, r[0], r[0], x / 64, w) >> (x % 64) & 1 == 1;
            assert_eq!(
                cx,
                x + 1 < w && bit(r[0], x) != bit(r[0], x + 1),
                "x edge {x}"
            );
            let cy = crossings(2, r[0], r[1], x / 64, w) >> (x % 64) & 1 == 1;
            assert_eq!(cy, bit(r[0], x) != bit(r[1], x), "y edge {x}");
            let cd = crossings(7, r[0], r[3], x / 64, w) >> (x % 64) & 1 == 1;
            assert_eq!(
                cd,
                x + 1 < w && bit(r[0], x) != bit(r[3], x + 1),
                "diagonal {x}"
            );
        }
    }
}
