//! Writing bytecode: the inverse of the decoder, driven by the same operator list.
//!
//! graph-core's compiler emits programs through [`Encoder`]; tests build programs with it too.
//! [`quantise`] reports the value a parameter will have after a round trip through its codec,
//! which is what the editor displays (what you see is what the intro computes).

use alloc::vec::Vec;

use crate::bytecode::{self, MAGIC, VERSION, opcode};
use crate::codec::{self, Codec, Reader};
use crate::ops::{OpDef, ParamDef, ParamDefault};

/// A parameter value to encode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParamValue<'a> {
    /// Scalars, integers, seeds and enum indices.
    Num(f32),
    /// A colour with channels in [0, 1].
    Rgba([f32; 4]),
    /// Gradient stops `[position, r, g, b, a]`, each in [0, 1]; sorted by position when written.
    Stops(&'a [[f32; 5]]),
    /// A kernel of `taps^dims` weights, x fastest.
    Kernel {
        dims: u8,
        taps: u8,
        weights: &'a [f32],
    },
    /// Camera key points `[time, position (3), view (3), up (3), fov]`; sorted by time when
    /// written (keys with equal times keep their order).
    Keys(&'a [[f32; 11]]),
    /// A string of characters the bitmap font has (lower case is written as upper case).
    Text(&'a str),
}

/// Why a value cannot be written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EncodeError {
    /// The operator takes a different number of parameters.
    ParamCount { expected: u8, found: u8 },
    /// Parameter `param` has the wrong shape for its codec (a colour for a scalar, ...).
    ParamShape { param: u8 },
    /// A gradient with no or too many stops, or a kernel with a bad size.
    ParamSize { param: u8 },
    /// A presence mask names inputs the operator lacks.
    Presence,
    /// A text parameter holds a character the font does not have.
    UnknownChar { param: u8, ch: char },
    /// [`Encoder::op_with`] was given a parameter name the operator does not have (names are
    /// known only with the `meta` feature).
    NoSuchParam,
}

impl core::fmt::Display for EncodeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            EncodeError::ParamCount { expected, found } => {
                write!(f, "{found} parameters given, the operator takes {expected}")
            }
            EncodeError::ParamShape { param } => write!(
                f,
                "parameter {param} has the wrong kind of value for its codec"
            ),
            EncodeError::ParamSize { param } => write!(
                f,
                "parameter {param} has a bad number of stops or kernel taps"
            ),
            EncodeError::Presence => write!(f, "presence mask names inputs the operator lacks"),
            EncodeError::UnknownChar { param, ch } => write!(
                f,
                "parameter {param}: the font has no character {ch:?} (it has A-Z, 0-9, the Czech capitals and ! ? . : \" , - ')"
            ),
            EncodeError::NoSuchParam => write!(f, "the operator has no parameter of that name"),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for EncodeError {}

/// Builds a program instruction by instruction.
#[derive(Clone, Debug, Default)]
pub struct Encoder {
    body: Vec<u8>,
    outputs: u32,
}

impl Encoder {
    pub fn new() -> Self {
        Self::default()
    }

    /// Bytes of the body written so far (without the header).
    pub fn len(&self) -> usize {
        self.body.len()
    }

    pub fn is_empty(&self) -> bool {
        self.body.is_empty()
    }

    /// Sets the size register: `dims` axes of `size` (unused axes ignored).
    pub fn size(&mut self, dims: u8, size: [u32; 3]) {
        let dims = dims.clamp(1, 3);
        self.body.push(opcode::SIZE1 + dims - 1);
        for s in size.iter().take(usize::from(dims)) {
            codec::write_dim(&mut self.body, *s);
        }
    }

    pub fn output(&mut self) {
        self.body.push(opcode::OUTPUT);
        self.outputs += 1;
    }

    pub fn store(&mut self, slot: u8) {
        self.body.extend_from_slice(&[opcode::STORE, slot]);
    }

    pub fn load(&mut self, slot: u8) {
        self.body.extend_from_slice(&[opcode::LOAD, slot]);
    }

    pub fn take(&mut self, slot: u8) {
        self.body.extend_from_slice(&[opcode::TAKE, slot]);
    }

    /// Writes an operator with its parameters, quantised by their codecs. `present` is the
    /// presence mask of optional inputs (ignored for operators without any).
    pub fn op(
        &mut self,
        def: &OpDef,
        present: u8,
        params: &[ParamValue<'_>],
    ) -> Result<(), EncodeError> {
        if params.len() != def.params.len() {
            return Err(EncodeError::ParamCount {
                expected: def.params.len() as u8,
                found: params.len() as u8,
            });
        }
        let mut bytes = Vec::new();
        bytes.push(def.opcode);
        let optional = def.optional_inputs();
        if optional > 0 {
            if u32::from(present) >> optional != 0 {
                return Err(EncodeError::Presence);
            }
            bytes.push(present);
        }
        for (i, (p, v)) in def.params.iter().zip(params).enumerate() {
            write_param(&mut bytes, p, v, i as u8)?;
        }
        self.body.extend_from_slice(&bytes);
        Ok(())
    }

    /// Writes an operator at its default parameters.
    pub fn op_defaults(&mut self, def: &OpDef, present: u8) -> Result<(), EncodeError> {
        self.op_with(def, present, &[])
    }

    /// Writes an operator with the parameters in `set` (by name) and the rest at their defaults.
    /// A name the operator lacks is [`EncodeError::NoSuchParam`].
    pub fn op_with(
        &mut self,
        def: &OpDef,
        present: u8,
        set: &[(&str, ParamValue<'_>)],
    ) -> Result<(), EncodeError> {
        if set
            .iter()
            .any(|(name, _)| !def.params.iter().any(|p| p.name == *name))
        {
            return Err(EncodeError::NoSuchParam);
        }
        // Default gradients as the encoder takes them (stored bytes → [0, 1]).
        let stops: Vec<Vec<[f32; 5]>> = def
            .params
            .iter()
            .filter_map(|p| match p.default {
                ParamDefault::Stops(s) => Some(s.iter().map(|s| s.map(codec::unorm8)).collect()),
                _ => None,
            })
            .collect();
        let mut si = 0;
        let mut values = Vec::with_capacity(def.params.len());
        for p in def.params {
            let default = match p.default {
                ParamDefault::Num(v) => ParamValue::Num(v),
                ParamDefault::Rgba(c) => ParamValue::Rgba(c.map(codec::unorm8)),
                ParamDefault::Stops(_) => {
                    si += 1;
                    ParamValue::Stops(&stops[si - 1])
                }
                ParamDefault::Kernel {
                    dims,
                    taps,
                    weights,
                } => ParamValue::Kernel {
                    dims,
                    taps,
                    weights,
                },
                ParamDefault::Keys(k) => ParamValue::Keys(k),
                ParamDefault::Text(t) => ParamValue::Text(t),
            };
            let given = set
                .iter()
                .find(|(name, _)| *name == p.name)
                .map(|(_, v)| *v);
            values.push(given.unwrap_or(default));
        }
        self.op(def, present, &values)
    }

    /// The finished program: header (magic, version, output count) and body.
    pub fn finish(self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.body.len() + 8);
        out.extend_from_slice(&MAGIC);
        out.push(VERSION);
        codec::write_varint(&mut out, self.outputs);
        out.extend_from_slice(&self.body);
        out
    }
}

/// Appends one parameter in its codec.
pub fn write_param(
    out: &mut Vec<u8>,
    def: &ParamDef,
    value: &ParamValue<'_>,
    index: u8,
) -> Result<(), EncodeError> {
    let shape = EncodeError::ParamShape { param: index };
    let clamp = |v: f32| {
        if v.is_nan() {
            def.min
        } else {
            v.clamp(def.min, def.max)
        }
    };
    match (def.codec, value) {
        (Codec::U8 | Codec::Seed | Codec::Enum(_), ParamValue::Num(v)) => {
            out.push(libm::roundf(clamp(*v)) as u8)
        }
        (Codec::UVar, ParamValue::Num(v)) => {
            codec::write_varint(out, libm::roundf(clamp(*v)) as u32)
        }
        (Codec::Q8, ParamValue::Num(v)) => {
            out.push(codec::quantise_steps(*v, def.min, def.max, 255) as u8)
        }
        (Codec::Q16, ParamValue::Num(v)) => out.extend_from_slice(
            &(codec::quantise_steps(*v, def.min, def.max, 65535) as u16).to_le_bytes(),
        ),
        (Codec::Small, ParamValue::Num(v)) => {
            write_small_in_range(out, clamp(*v), def.min, def.max)
        }
        (Codec::Rgba8, ParamValue::Rgba(c)) => out.extend(c.map(unorm8_byte)),
        (Codec::Gradient, ParamValue::Stops(stops)) => {
            if stops.is_empty() || stops.len() > codec::MAX_GRADIENT_STOPS {
                return Err(EncodeError::ParamSize { param: index });
            }
            let mut bytes: Vec<[u8; 5]> = stops.iter().map(|s| s.map(unorm8_byte)).collect();
            bytes.sort_by_key(|s| s[0]);
            // Opaque gradients (the common case) leave out every stop's alpha byte.
            let opaque = bytes.iter().all(|s| s[4] == 255);
            out.push(bytes.len() as u8 | if opaque { codec::GRADIENT_OPAQUE } else { 0 });
            for s in bytes {
                out.extend_from_slice(if opaque { &s[..4] } else { &s });
            }
        }
        (
            Codec::Kernel,
            ParamValue::Kernel {
                dims,
                taps,
                weights,
            },
        ) => {
            let n = u32::from(*taps)
                .checked_pow(u32::from(*dims))
                .unwrap_or(u32::MAX);
            if !(1..=3).contains(dims)
                || taps % 2 == 0
                || *taps > codec::MAX_KERNEL_TAPS
                || weights.len() as u32 != n
            {
                return Err(EncodeError::ParamSize { param: index });
            }
            out.push(dims << 4 | taps);
            for w in weights.iter() {
                write_small_in_range(out, clamp(*w), def.min, def.max);
            }
        }
        (Codec::Time, ParamValue::Num(v)) => {
            let cs = libm::roundf(clamp(*v) * 100.0) as u32;
            codec::write_varint(out, cs.min(codec::MAX_CENTISECONDS))
        }
        (Codec::Keys, ParamValue::Keys(keys)) => {
            if keys.is_empty() || keys.len() > codec::MAX_KEYS as usize {
                return Err(EncodeError::ParamSize { param: index });
            }
            let mut order: Vec<&[f32; 11]> = keys.iter().collect();
            order.sort_by(|a, b| a[0].total_cmp(&b[0]));
            codec::write_varint(out, keys.len() as u32);
            let mut previous = 0u32;
            for k in order {
                let t = if k[0].is_finite() { k[0].max(0.0) } else { 0.0 };
                let cs = (libm::roundf(t * 100.0) as u32)
                    .min(codec::MAX_CENTISECONDS)
                    .max(previous);
                codec::write_varint(out, cs - previous);
                previous = cs;
                for v in &k[1..] {
                    write_small_in_range(out, clamp(*v), def.min, def.max);
                }
            }
        }
        (Codec::Text, ParamValue::Text(text)) => {
            let mut glyphs = Vec::new();
            for ch in text.chars() {
                let g = crate::scene::font::index_of(ch)
                    .ok_or(EncodeError::UnknownChar { param: index, ch })?;
                glyphs.push(g);
            }
            if glyphs.is_empty() || glyphs.len() > codec::MAX_TEXT_CHARS as usize {
                return Err(EncodeError::ParamSize { param: index });
            }
            codec::write_varint(out, glyphs.len() as u32);
            out.extend_from_slice(&glyphs);
        }
        _ => return Err(shape),
    }
    Ok(())
}

/// A small float that decodes inside `[min, max]` (rounding to half may step outside a bound).
fn write_small_in_range(out: &mut Vec<u8>, v: f32, min: f32, max: f32) {
    let mut buf = Vec::new();
    codec::write_small(&mut buf, v);
    let decoded = Reader::new(&buf, 0).small().unwrap_or(v);
    if decoded < min || decoded > max {
        buf.clear();
        codec::write_small(&mut buf, if decoded < min { min } else { max });
    }
    out.extend_from_slice(&buf);
}

fn unorm8_byte(v: f32) -> u8 {
    codec::quantise_steps(v, 0.0, 1.0, 255) as u8
}

/// The lanes a parameter value decodes to after quantisation: what the runtime will compute
/// with. `None` if the value does not fit the codec.
pub fn quantise(def: &ParamDef, value: &ParamValue<'_>) -> Option<Vec<f32>> {
    let mut bytes = Vec::new();
    write_param(&mut bytes, def, value, 0).ok()?;
    let mut lanes = Vec::new();
    bytecode::decode_param(
        &mut Reader::new(&bytes, 0),
        def.codec,
        def.min,
        def.max,
        &mut lanes,
    )
    .ok()?;
    Some(lanes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ops::OPS;

    #[test]
    fn every_default_is_stored_exactly() {
        for op in &OPS {
            for p in op.params {
                let lanes = match p.default {
                    ParamDefault::Num(v) => {
                        let q = quantise(p, &ParamValue::Num(v)).unwrap();
                        assert_eq!(
                            q[0], v,
                            "{}.{}: default {v} is stored as {}",
                            op.name, p.name, q[0]
                        );
                        q
                    }
                    _ => continue,
                };
                assert_eq!(lanes.len(), 1);
            }
        }
    }

    #[test]
    fn defaults_encode_and_decode_for_every_operator() {
        for op in &OPS {
            let mut e = Encoder::new();
            e.op_defaults(op, 0).unwrap();
            let bytes = e.finish();
            let p = bytecode::Program::decode(&bytes)
                .unwrap_or_else(|err| panic!("{}: {err}", op.name));
            assert_eq!(p.instrs.len(), 1);
        }
    }
}
