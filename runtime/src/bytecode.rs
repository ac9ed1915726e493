//! Bytecode v1: decoding `&[u8]` into a [`Program`]. The format is specified in `BYTECODE.md`.
//!
//! Decoding is context-free: it checks the header, that every opcode exists, and that every
//! parameter is well-formed and within its range. Types, stack depth and sizes are
//! [`Program::validate`]'s job. Decoding never panics; every error carries the byte offset of the
//! first byte it could not accept, and it allocates at most a small multiple of the input length.

use alloc::vec::Vec;

use crate::codec::{self, Codec, CodecError, Reader};
use crate::ops::{self, OpDef};

/// The first bytes of every program.
pub const MAGIC: [u8; 3] = *b"GRT";
/// The bytecode version this runtime reads and writes.
pub const VERSION: u8 = 1;

/// Control opcodes (below [`ops::FIRST_OPCODE`]).
pub mod opcode {
    /// Pops the top value and emits it as the next output.
    pub const OUTPUT: u8 = 0x01;
    /// `store s`: copies the top value into slot `s` (the value stays on the stack).
    pub const STORE: u8 = 0x02;
    /// `load s`: pushes the value in slot `s` (the slot keeps it).
    pub const LOAD: u8 = 0x03;
    /// `take s`: pushes the value in slot `s` and empties the slot (its last use).
    pub const TAKE: u8 = 0x04;
    /// `size1 w`, `size2 w h`, `size3 w h d`: sets the size register read by generators.
    pub const SIZE1: u8 = 0x05;
    pub const SIZE2: u8 = 0x06;
    pub const SIZE3: u8 = 0x07;
}

/// One decoded instruction. Parameters live in the program's shared lane pool.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Instr {
    /// An operator: its index in [`ops::OPS`], which optional inputs are present, and its
    /// parameter lanes `params.0 .. params.1` in [`Program::lanes`].
    Op {
        op: u8,
        present: u8,
        params: (u32, u32),
    },
    Output,
    Store(u8),
    Load(u8),
    Take(u8),
    Size {
        dims: u8,
        size: [u32; 3],
    },
}

impl Instr {
    /// The operator definition, for `Op` instructions.
    pub fn op_def(&self) -> Option<&'static OpDef> {
        match self {
            Instr::Op { op, .. } => ops::OPS.get(usize::from(*op)),
            _ => None,
        }
    }
}

/// A decoded (not yet validated) program.
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    /// Number of outputs the header declares.
    pub outputs: u32,
    pub instrs: Vec<Instr>,
    /// Byte offset of each instruction.
    pub offsets: Vec<u32>,
    /// Decoded parameter lanes of all instructions.
    pub lanes: Vec<f32>,
    /// Byte offset of each lane's parameter (for error messages).
    pub lane_offsets: Vec<u32>,
    /// Length of the bytecode.
    pub len: u32,
}

/// Why bytecode could not be decoded, and where.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DecodeError {
    /// Byte offset of the first byte that could not be accepted.
    pub offset: u32,
    pub kind: DecodeErrorKind,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DecodeErrorKind {
    /// The first three bytes are not `GRT`.
    BadMagic,
    /// A version this runtime does not read.
    UnsupportedVersion(u8),
    /// The bytes end inside the header or an instruction.
    Truncated,
    /// No operator or control instruction has this opcode.
    UnknownOpcode(u8),
    /// A presence byte with bits beyond the operator's optional inputs.
    BadPresence(u8),
    /// Parameter `param` of the instruction is malformed or out of range.
    BadParam { param: u8, error: CodecError },
    /// A size-register dimension is malformed.
    BadSize(CodecError),
    /// The program is longer than 2^32 − 1 bytes.
    TooLong,
}

impl core::fmt::Display for DecodeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "byte {}: {}", self.offset, self.kind)
    }
}

impl core::fmt::Display for DecodeErrorKind {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            DecodeErrorKind::BadMagic => write!(f, "not Grotto bytecode (no GRT magic)"),
            DecodeErrorKind::UnsupportedVersion(v) => {
                write!(f, "bytecode version {v}, this runtime reads {VERSION}")
            }
            DecodeErrorKind::Truncated => write!(f, "the program ends inside an instruction"),
            DecodeErrorKind::UnknownOpcode(op) => write!(f, "unknown opcode {op:#04x}"),
            DecodeErrorKind::BadPresence(b) => {
                write!(f, "presence byte {b:#04x} names inputs the operator lacks")
            }
            DecodeErrorKind::BadParam { param, error } => write!(
                f,
                "the instruction's {} parameter: {error}",
                Ordinal(u32::from(param) + 1)
            ),
            DecodeErrorKind::BadSize(e) => write!(f, "a size instruction: {e}"),
            DecodeErrorKind::TooLong => write!(f, "program longer than 4 GiB"),
        }
    }
}

/// `n` as an English ordinal (1st, 2nd, 3rd, 4th, 11th, 21st), for messages.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ordinal(pub u32);

impl core::fmt::Display for Ordinal {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let n = self.0;
        let suffix = match (n % 10, n % 100) {
            (_, 11..=13) => "th",
            (1, _) => "st",
            (2, _) => "nd",
            (3, _) => "rd",
            _ => "th",
        };
        write!(f, "{n}{suffix}")
    }
}

#[cfg(feature = "std")]
impl std::error::Error for DecodeError {}

impl Program {
    /// Decodes bytecode. Never panics; errors name the byte offset.
    pub fn decode(bytes: &[u8]) -> Result<Program, DecodeError> {
        let len = u32::try_from(bytes.len()).map_err(|_| DecodeError {
            offset: u32::MAX,
            kind: DecodeErrorKind::TooLong,
        })?;
        let err = |offset: usize, kind| DecodeError {
            offset: offset as u32,
            kind,
        };
        for (i, m) in MAGIC.iter().enumerate() {
            match bytes.get(i) {
                None => return Err(err(i, DecodeErrorKind::Truncated)),
                Some(b) if b != m => return Err(err(i, DecodeErrorKind::BadMagic)),
                Some(_) => {}
            }
        }
        let mut r = Reader::new(bytes, MAGIC.len());
        let version = r
            .u8()
            .map_err(|_| err(r.pos(), DecodeErrorKind::Truncated))?;
        if version != VERSION {
            return Err(err(
                MAGIC.len(),
                DecodeErrorKind::UnsupportedVersion(version),
            ));
        }
        let at = r.pos();
        let outputs = r.varint().map_err(|e| {
            err(
                at,
                if e == CodecError::Truncated {
                    DecodeErrorKind::Truncated
                } else {
                    DecodeErrorKind::BadSize(e)
                },
            )
        })?;
        let mut p = Program {
            outputs,
            instrs: Vec::new(),
            offsets: Vec::new(),
            lanes: Vec::new(),
            lane_offsets: Vec::new(),
            len,
        };
        while !r.at_end() {
            let at = r.pos();
            let instr = p
                .decode_instr(&mut r)
                .map_err(|(offset, kind)| err(offset, kind))?;
            p.instrs.push(instr);
            p.offsets.push(at as u32);
        }
        Ok(p)
    }

    fn decode_instr(&mut self, r: &mut Reader<'_>) -> Result<Instr, (usize, DecodeErrorKind)> {
        let at = r.pos();
        let trunc = |r: &Reader<'_>| (r.pos(), DecodeErrorKind::Truncated);
        let code = r.u8().map_err(|_| trunc(r))?;
        let slot = |r: &mut Reader<'_>| r.u8().map_err(|_| (r.pos(), DecodeErrorKind::Truncated));
        Ok(match code {
            opcode::OUTPUT => Instr::Output,
            opcode::STORE => Instr::Store(slot(r)?),
            opcode::LOAD => Instr::Load(slot(r)?),
            opcode::TAKE => Instr::Take(slot(r)?),
            opcode::SIZE1..=opcode::SIZE3 => {
                let dims = code - opcode::SIZE1 + 1;
                let mut size = [1u32; 3];
                for s in size.iter_mut().take(usize::from(dims)) {
                    let at = r.pos();
                    *s = codec::read_dim(r).map_err(|e| match e {
                        CodecError::Truncated => (r.pos(), DecodeErrorKind::Truncated),
                        e => (at, DecodeErrorKind::BadSize(e)),
                    })?;
                }
                Instr::Size { dims, size }
            }
            _ => {
                let Some(def) = ops::by_opcode(code) else {
                    return Err((at, DecodeErrorKind::UnknownOpcode(code)));
                };
                let optional = def.optional_inputs();
                let present = if optional > 0 {
                    let p_at = r.pos();
                    let b = r.u8().map_err(|_| trunc(r))?;
                    if u32::from(b) >> optional != 0 {
                        return Err((p_at, DecodeErrorKind::BadPresence(b)));
                    }
                    b
                } else {
                    0
                };
                let start = self.lanes.len() as u32;
                for (i, param) in def.params.iter().enumerate() {
                    let p_at = r.pos();
                    let lanes_before = self.lanes.len();
                    decode_param(r, param.codec, param.min, param.max, &mut self.lanes).map_err(
                        |error| match error {
                            CodecError::Truncated => (r.pos(), DecodeErrorKind::Truncated),
                            error => (
                                p_at,
                                DecodeErrorKind::BadParam {
                                    param: i as u8,
                                    error,
                                },
                            ),
                        },
                    )?;
                    self.lane_offsets.resize(self.lanes.len(), p_at as u32);
                    debug_assert!(self.lanes.len() > lanes_before);
                }
                Instr::Op {
                    op: code - ops::FIRST_OPCODE,
                    present,
                    params: (start, self.lanes.len() as u32),
                }
            }
        })
    }

    /// The parameter lanes of an `Op` instruction.
    pub fn params(&self, instr: &Instr) -> &[f32] {
        match instr {
            Instr::Op { params: (a, b), .. } => {
                self.lanes.get(*a as usize..*b as usize).unwrap_or(&[])
            }
            _ => &[],
        }
    }
}

/// Decodes one parameter into `lanes`. The encoder's quantisation calls this too, so the value
/// the editor shows is the value the runtime uses.
pub fn decode_param(
    r: &mut Reader<'_>,
    codec: Codec,
    min: f32,
    max: f32,
    lanes: &mut Vec<f32>,
) -> Result<(), CodecError> {
    let in_range = |v: f32| {
        if v >= min && v <= max {
            Ok(v)
        } else {
            Err(CodecError::OutOfRange)
        }
    };
    match codec {
        Codec::U8 => lanes.push(in_range(f32::from(r.u8()?))?),
        Codec::Seed => lanes.push(f32::from(r.u8()?)),
        Codec::UVar => {
            let v = r.varint()?;
            // Ranges of UVar parameters are far below 2^24, so the comparison is exact.
            if (v as f32) < min || v as f32 > max || v > 1 << 24 {
                return Err(CodecError::OutOfRange);
            }
            lanes.push(v as f32);
        }
        Codec::Q8 => lanes.push(codec::decode_q8(r.u8()?, min, max)),
        Codec::Q16 => lanes.push(codec::decode_q16(r.u16_le()?, min, max)),
        Codec::Small => lanes.push(in_range(r.small()?)?),
        Codec::Enum(n) => {
            let b = r.u8()?;
            if b >= n {
                return Err(CodecError::OutOfRange);
            }
            lanes.push(f32::from(b));
        }
        Codec::Rgba8 => {
            for _ in 0..4 {
                lanes.push(codec::unorm8(r.u8()?));
            }
        }
        Codec::Gradient => {
            let header = r.u8()?;
            let (n, opaque) = (header & 0x1F, header & codec::GRADIENT_OPAQUE != 0);
            if n == 0 || usize::from(n) > codec::MAX_GRADIENT_STOPS || header & 0x60 != 0 {
                return Err(CodecError::BadGradient);
            }
            lanes.push(f32::from(n));
            let mut last = 0u8;
            for _ in 0..n {
                let pos = r.u8()?;
                if pos < last {
                    return Err(CodecError::BadGradient);
                }
                last = pos;
                lanes.push(codec::unorm8(pos));
                for _ in 0..3 {
                    lanes.push(codec::unorm8(r.u8()?));
                }
                lanes.push(if opaque { 1.0 } else { codec::unorm8(r.u8()?) });
            }
        }
        Codec::Kernel => {
            let header = r.u8()?;
            let (dims, taps) = (header >> 4, header & 0x0F);
            if !(1..=3).contains(&dims) || taps % 2 == 0 || taps > codec::MAX_KERNEL_TAPS {
                return Err(CodecError::BadKernel);
            }
            lanes.push(f32::from(dims));
            lanes.push(f32::from(taps));
            for _ in 0..u32::from(taps).pow(u32::from(dims)) {
                lanes.push(in_range(r.small()?)?);
            }
        }
        Codec::Time => {
            let cs = r.varint()?;
            if cs > codec::MAX_CENTISECONDS {
                return Err(CodecError::OutOfRange);
            }
            lanes.push(in_range(cs as f32 / 100.0)?);
        }
        Codec::Keys => {
            // The count is checked before anything is read or pushed, so a huge count costs
            // nothing; every key needs at least 11 bytes, so lanes stay within 11× the input.
            let n = r.varint()?;
            if n == 0 || n > codec::MAX_KEYS {
                return Err(CodecError::BadLength);
            }
            lanes.push(n as f32);
            let mut cs: u32 = 0;
            for _ in 0..n {
                cs = cs.saturating_add(r.varint()?);
                if cs > codec::MAX_CENTISECONDS {
                    return Err(CodecError::OutOfRange);
                }
                lanes.push(cs as f32 / 100.0);
                for _ in 0..10 {
                    lanes.push(in_range(r.small()?)?);
                }
            }
        }
        Codec::Text => {
            let n = r.varint()?;
            if n == 0 || n > codec::MAX_TEXT_CHARS {
                return Err(CodecError::BadLength);
            }
            lanes.push(n as f32);
            for _ in 0..n {
                let g = r.u8()?;
                if usize::from(g) >= crate::scene::font::COUNT {
                    return Err(CodecError::BadGlyph);
                }
                lanes.push(f32::from(g));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn instr_is_sixteen_bytes() {
        // The decoded program is a flat array of these; keep it small (wasmi pins its `Op` too).
        assert_eq!(size_of::<Instr>(), 16);
    }

    #[test]
    fn header_errors_name_their_offset() {
        assert_eq!(
            Program::decode(b""),
            Err(DecodeError {
                offset: 0,
                kind: DecodeErrorKind::Truncated
            })
        );
        assert_eq!(
            Program::decode(b"GRX"),
            Err(DecodeError {
                offset: 2,
                kind: DecodeErrorKind::BadMagic
            })
        );
        assert_eq!(
            Program::decode(b"GRT"),
            Err(DecodeError {
                offset: 3,
                kind: DecodeErrorKind::Truncated
            })
        );
        assert_eq!(
            Program::decode(b"GRT\x02\x00"),
            Err(DecodeError {
                offset: 3,
                kind: DecodeErrorKind::UnsupportedVersion(2)
            })
        );
        assert_eq!(
            Program::decode(b"GRT\x01"),
            Err(DecodeError {
                offset: 4,
                kind: DecodeErrorKind::Truncated
            })
        );
        assert_eq!(
            Program::decode(b"GRT\x01\x00\x00"),
            Err(DecodeError {
                offset: 5,
                kind: DecodeErrorKind::UnknownOpcode(0)
            })
        );
        assert!(Program::decode(b"GRT\x01\x00").is_ok());
    }

    #[test]
    fn parameters_are_range_checked_at_their_offset() {
        // perlin (0x11): seed, frequency U8 1..=64 — 0 is out of range.
        let bytes = b"GRT\x01\x01\x06\x08\x08\x11\x05\x00";
        let e = Program::decode(bytes).unwrap_err();
        assert_eq!(
            e,
            DecodeError {
                offset: 10,
                kind: DecodeErrorKind::BadParam {
                    param: 1,
                    error: CodecError::OutOfRange
                }
            }
        );
    }
}
