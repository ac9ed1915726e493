//! The size map: the bytes each node contributes to the program, raw and after LZMA.
//!
//! Raw bytes are exact (the source map's spans). Packed bytes are the increase in the LZMA-packed
//! size as each instruction is appended to the program (`packed(prefix ∪ instr) − packed(prefix)`),
//! summed per node: the cost of a node in context, which is what a packer charges for it. The sum
//! over nodes plus the header's share is the whole program's packed size. The packer is `lzma-rs`,
//! pure Rust, with its default settings — a stand-in for the packers intros use (kkrunchy, crinkler),
//! which compress better; the relative costs are what the editor's byte budget shows.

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

/// LZMA-packed length of `bytes`.
pub fn packed_len(bytes: &[u8]) -> u32 {
    let mut out = Vec::new();
    // Writing into a Vec cannot fail.
    if lzma_rs::lzma_compress(&mut std::io::Cursor::new(bytes), &mut out).is_err() {
        return bytes.len() as u32;
    }
    out.len() as u32
}

/// The size map of a compiled program.
pub fn size_map(compiled: &Compiled) -> SizeMap {
    let bytes = &compiled.bytes;
    let header = compiled.header_len as usize;
    let mut map = SizeMap {
        header_raw: compiled.header_len,
        total_raw: bytes.len() as u32,
        total_packed: packed_len(bytes),
        ..SizeMap::default()
    };
    let mut before = i64::from(packed_len(&bytes[..header.min(bytes.len())]));
    for span in &compiled.spans {
        let after = i64::from(packed_len(&bytes[..(span.end as usize).min(bytes.len())]));
        let entry = map.nodes.entry(span.node).or_default();
        entry.raw += span.end - span.start;
        entry.packed += after - before;
        before = after;
    }
    map
}
