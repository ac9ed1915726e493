//! The size map: the bytes each node contributes to the program, raw and after LZMA.
//!
//! Raw bytes are exact (the source map's spans). Packed bytes are the increase in the LZMA-packed
//! size as each instruction is appended to the program (`packed(prefix ∪ instr) − packed(prefix)`),
//! summed per node: the cost of a node in context, which is what a packer charges for it. The sum
//! over nodes plus the header's share is the whole program's packed size. The packer is `lzma-rs`,
//! pure Rust, with its default settings — a stand-in for the packers intros use (kkrunchy, crinkler),
//! which compress better; the relative costs are what the editor's byte budget shows.
//!
//! Packing every prefix again would cost O(n²) (a 100,000-node chain took minutes). Instead
//! [`Packer`] runs `lzma-rs`'s encoder once over the program, counting the bytes its range coder
//! emits instead of storing them, and gets the packed size of the prefix so far by finishing a
//! copy of the coder's few registers (the end marker and the flush touch nothing else). `lzma-rs`
//! 0.3's encoder codes every byte as a literal with adaptive probabilities, so this model is the
//! whole encoder, and its sizes are exactly `lzma-rs`'s (a test packs every prefix of many inputs
//! with both). The rejected alternative, packing bounded windows, is near-linear too but only
//! approximates the cost in context.

use std::collections::BTreeMap;

use crate::compile::Compiled;
use crate::model::NodeId;

/// Bytes of one node.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NodeBytes {
    pub raw: u32,
    /// May be 0 (or even negative in rare cases of LZMA's adaptive coding); summed over nodes it
    /// is exact.
    pub packed: i64,
}

/// Bytes per node and in total.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SizeMap {
    pub nodes: BTreeMap<NodeId, NodeBytes>,
    pub header_raw: u32,
    pub total_raw: u32,
    /// LZMA-packed size of the whole program (including LZMA's own 13-byte header).
    pub total_packed: u32,
}

/// LZMA-packed length of `bytes` (`lzma-rs` itself, at its defaults).
pub fn packed_len(bytes: &[u8]) -> u32 {
    let mut out = Vec::new();
    // Writing into a Vec cannot fail.
    if lzma_rs::lzma_compress(&mut std::io::Cursor::new(bytes), &mut out).is_err() {
        return bytes.len() as u32;
    }
    out.len() as u32
}

/// What a [`Packer`] did: each input byte is coded once, and each size query finishes a copy of
/// the coder once, so the work is linear in the program plus the number of queries.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PackerWork {
    /// Bytes fed to the model.
    pub bytes_coded: u64,
    /// Packed sizes asked for.
    pub sizes_taken: u64,
}

/// The byte-counting range coder of `lzma-rs` 0.3 (`encode/rangecoder.rs`): the same registers
/// and the same carry handling, with a count where the encoder writes a byte.
#[derive(Clone, Copy, Debug)]
struct RangeCount {
    range: u32,
    low: u64,
    cache_size: u32,
    written: u64,
}

impl RangeCount {
    const fn new() -> Self {
        RangeCount {
            range: 0xFFFF_FFFF,
            low: 0,
            cache_size: 1,
            written: 0,
        }
    }

    fn shift_low(&mut self) {
        if self.low < 0xFF00_0000 || self.low > 0xFFFF_FFFF {
            // The cached byte and every pending 0xFF are written.
            self.written += u64::from(self.cache_size);
            self.cache_size = 0;
        }
        self.cache_size += 1;
        self.low = (self.low << 8) & 0xFFFF_FFFF;
    }

    fn bit(&mut self, prob: &mut u16, bit: bool) {
        let bound = (self.range >> 11) * u32::from(*prob);
        if bit {
            *prob -= *prob >> 5;
            self.low += u64::from(bound);
            self.range -= bound;
        } else {
            *prob += (0x800 - *prob) >> 5;
            self.range = bound;
        }
        while self.range < 0x0100_0000 {
            self.range <<= 8;
            self.shift_low();
        }
    }

    fn finish(&mut self) {
        for _ in 0..5 {
            self.shift_low();
        }
    }
}

/// LZMA's header: properties (1 byte), dictionary size (4), unpacked size (8).
const LZMA_HEADER: u64 = 13;

/// `lzma-rs`'s encoder (`encode/dumbencoder.rs`: literals only, lc = 3, lp = 0, pb = 2, an
/// end-of-stream marker), fed incrementally: [`Packer::packed_len`] is what `lzma_compress` would
/// return for the bytes pushed so far.
#[derive(Clone, Debug)]
pub struct Packer {
    coder: RangeCount,
    literal_probs: Box<[[u16; 0x300]; 8]>,
    is_match: [u16; 4],
    previous: u8,
    len: u64,
    work: PackerWork,
}

impl Default for Packer {
    fn default() -> Self {
        Self::new()
    }
}

impl Packer {
    pub fn new() -> Self {
        Packer {
            coder: RangeCount::new(),
            literal_probs: Box::new([[0x400; 0x300]; 8]),
            is_match: [0x400; 4],
            previous: 0,
            len: 0,
            work: PackerWork::default(),
        }
    }

    /// Appends bytes to the stream.
    pub fn push(&mut self, bytes: &[u8]) {
        for &byte in bytes {
            let pos_state = (self.len & 3) as usize;
            self.coder.bit(&mut self.is_match[pos_state], false);
            let probs = &mut self.literal_probs[usize::from(self.previous >> 5)];
            let mut at = 1usize;
            for i in (0..8).rev() {
                let bit = (byte >> i) & 1 != 0;
                self.coder.bit(&mut probs[at], bit);
                at = (at << 1) | usize::from(bit);
            }
            self.previous = byte;
            self.len += 1;
        }
        self.work.bytes_coded += bytes.len() as u64;
    }

    /// The packed length of everything pushed so far, LZMA header included.
    pub fn packed_len(&mut self) -> u64 {
        self.work.sizes_taken += 1;
        let mut coder = self.coder;
        // `lzma-rs` passes `last index + 1` as the length, which is 1 for an empty input.
        let pos_state = if self.len == 0 { 1 } else { self.len & 3 } as usize;
        let mut is_match = self.is_match[pos_state];
        // The end marker: a match, a new distance, length 0 (4 bits), pos slot 63 (6 bits) and
        // 30 direct bits, each of the fresh probabilities with a fresh probability.
        coder.bit(&mut is_match, true);
        coder.bit(&mut 0x400, false);
        for _ in 0..4 {
            coder.bit(&mut 0x400, false);
        }
        for _ in 0..36 {
            coder.bit(&mut 0x400, true);
        }
        coder.finish();
        LZMA_HEADER + coder.written
    }

    pub fn work(&self) -> PackerWork {
        self.work
    }
}

/// The size map of a compiled program.
pub fn size_map(compiled: &Compiled) -> SizeMap {
    size_map_counted(compiled).0
}

/// The size map and the packer's work, which is linear in the program's length (tested).
pub fn size_map_counted(compiled: &Compiled) -> (SizeMap, PackerWork) {
    let bytes = &compiled.bytes;
    let header = (compiled.header_len as usize).min(bytes.len());
    let mut packer = Packer::new();
    packer.push(&bytes[..header]);
    let mut fed = header;
    let mut before = packer.packed_len() as i64;
    let mut map = SizeMap {
        header_raw: compiled.header_len,
        total_raw: bytes.len() as u32,
        ..SizeMap::default()
    };
    for span in &compiled.spans {
        let end = (span.end as usize).clamp(fed, bytes.len());
        packer.push(&bytes[fed..end]);
        fed = end;
        let after = packer.packed_len() as i64;
        let entry = map.nodes.entry(span.node).or_default();
        entry.raw += span.end.saturating_sub(span.start);
        entry.packed += after - before;
        before = after;
    }
    packer.push(&bytes[fed..]);
    map.total_packed = u32::try_from(packer.packed_len()).unwrap_or(u32::MAX);
    (map, packer.work())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Inputs that exercise the coder: empty, runs that make the range coder carry, text,
    /// pseudo-random bytes and a real program.
    fn inputs() -> Vec<Vec<u8>> {
        let mut seed = 0x2545_f491_u32;
        let mut random = |n: usize| -> Vec<u8> {
            (0..n)
                .map(|_| {
                    seed ^= seed << 13;
                    seed ^= seed >> 17;
                    seed ^= seed << 5;
                    seed as u8
                })
                .collect()
        };
        vec![
            Vec::new(),
            vec![0; 700],
            vec![0xff; 700],
            b"GRT\x01 the quick brown fox jumps over the lazy dog ".repeat(12),
            random(900),
            random(3),
            (0..=255u8).cycle().take(1500).collect(),
        ]
    }

    #[test]
    fn the_model_packs_every_prefix_to_exactly_lzma_rs_length() {
        for input in inputs() {
            let mut packer = Packer::new();
            for n in 0..=input.len() {
                if n > 0 {
                    packer.push(&input[n - 1..n]);
                }
                assert_eq!(
                    packer.packed_len(),
                    u64::from(packed_len(&input[..n])),
                    "prefix of {n} bytes of a {}-byte input",
                    input.len()
                );
            }
        }
    }

    #[test]
    fn pushing_in_pieces_or_at_once_gives_the_same_length() {
        for input in inputs() {
            let mut whole = Packer::new();
            whole.push(&input);
            let mut pieces = Packer::new();
            for chunk in input.chunks(7) {
                pieces.push(chunk);
            }
            assert_eq!(whole.packed_len(), pieces.packed_len());
        }
    }
}
