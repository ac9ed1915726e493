//! Parameter codecs: how a parameter's value is quantised into bytecode and read back.
//!
//! A codec turns a parameter into one or more `f32` *lanes* (a colour has four, a gradient a count
//! and five per stop). The decoder and the encoder call the same `decode_*` functions, so the value
//! an editor shows after quantising ([`crate::encode::quantise`]) is the exact `f32` the runtime
//! computes with (DESIGN.md: "the editor snaps a value to what the bytecode can store").
//!
//! | codec        | bytes          | value                                                        |
//! |--------------|----------------|--------------------------------------------------------------|
//! | `U8`         | 1              | integer in `[min, max]`                                      |
//! | `Seed`       | 1              | integer 0..=255, shown with a die in the editor              |
//! | `UVar`       | 1–5 (LEB128)   | integer in `[min, max]`                                      |
//! | `Q8`         | 1              | `min + (max − min)·b/255`                                    |
//! | `Q16`        | 2 (LE)         | `min + (max − min)·u/65535`                                  |
//! | `Small`      | 1 or 2         | IEEE half float, big-endian; first bytes F8–FF are shortcuts |
//! | `Enum(n)`    | 1              | index `< n`                                                  |
//! | `Rgba8`      | 4              | four lanes `b/255`                                           |
//! | `Gradient`   | 1 + 4·n or 5·n | header `n` (1..=16) with bit 7 = opaque, then per stop position, r, g, b and — unless opaque — a (all `/255`) |
//! | `Kernel`     | 1 + taps^dims small floats | header `dims << 4 \| taps` (taps odd, 1..=7)     |
//! | `Time`       | 1–4 (LEB128)   | whole centiseconds, decoded as seconds, in `[min, max]`      |
//! | `Keys`       | varint `n` + per key a time step (varint centiseconds) and 10 small floats | camera key points (1..=1024) |
//! | `Text`       | varint `n` + `n` bytes | glyph indices of the bitmap font (1..=256 characters) |
//!
//! Small-float shortcuts (one byte): F8 = 0, F9 = 1, FA = −1, FB = ½, FC = −½, FD = 2, FE = ¼, FF = 4.
//! The half-float patterns they replace (high byte F8–FF) are negative numbers below −32768, −∞ and
//! NaN, which no parameter can hold, so no value is lost.

use alloc::vec::Vec;

/// How a parameter is stored; see the module docs for the byte layout of each.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Codec {
    U8,
    Seed,
    UVar,
    Q8,
    Q16,
    Small,
    /// An enumeration with this many values.
    Enum(u8),
    Rgba8,
    Gradient,
    Kernel,
    /// Seconds, stored as whole centiseconds.
    Time,
    /// Camera key points: per key a time and ten numbers (position, view, up, field of view).
    Keys,
    /// A short string of the bitmap font's glyphs.
    Text,
}

/// Bit 7 of a gradient's header: every stop is opaque and its alpha byte is left out.
pub const GRADIENT_OPAQUE: u8 = 0x80;

/// Most stops a gradient may have.
pub const MAX_GRADIENT_STOPS: usize = 16;
/// Most taps per axis of a general convolution kernel.
pub const MAX_KERNEL_TAPS: u8 = 7;

/// Most key points one `Keys` parameter may hold.
pub const MAX_KEYS: u32 = 1024;
/// Most characters one `Text` parameter may hold.
pub const MAX_TEXT_CHARS: u32 = 256;
/// Largest time a `Time` or `Keys` parameter may reach, in centiseconds (about 46 hours, where
/// an `f32` still counts every centisecond exactly).
pub const MAX_CENTISECONDS: u32 = 1 << 24;

/// The one-byte small-float shortcuts, indexed by `byte − 0xF8`.
pub const SMALL_SHORTCUTS: [f32; 8] = [0.0, 1.0, -1.0, 0.5, -0.5, 2.0, 0.25, 4.0];

/// Why a parameter could not be decoded (the byte offset is added by the caller).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CodecError {
    /// The bytes ended inside the parameter.
    Truncated,
    /// An integer or small float outside the parameter's range, or an enum index past its count.
    OutOfRange,
    /// A varint longer than 5 bytes or above `u32::MAX`.
    BadVarint,
    /// A small float that is ∞ or NaN.
    NotFinite,
    /// A gradient with 0 or more than 16 stops, or stop positions that decrease.
    BadGradient,
    /// A kernel header with even or too many taps, or dims outside 1..=3.
    BadKernel,
    /// A key list or text with no entries or more than its codec allows ([`MAX_KEYS`],
    /// [`MAX_TEXT_CHARS`]).
    BadLength,
    /// A text byte that is no glyph of the font.
    BadGlyph,
}

impl core::fmt::Display for CodecError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            CodecError::Truncated => "the bytes end inside it",
            CodecError::OutOfRange => "a value outside its range",
            CodecError::BadVarint => {
                "a malformed number (a varint longer than 5 bytes or above 4294967295)"
            }
            CodecError::NotFinite => "a number that is infinite or not a number",
            CodecError::BadGradient => {
                "a gradient with no stops, more than 16, or stop positions that decrease"
            }
            CodecError::BadKernel => {
                "a kernel with an even number of taps, more than 7, or dimensions other than 1 to 3"
            }
            CodecError::BadLength => {
                "a key list or text with no entries, or more than the codec allows (1024 keys, 256 characters)"
            }
            CodecError::BadGlyph => "a character the font does not have",
        })
    }
}

/// A cursor over bytecode bytes that never reads past the end.
#[derive(Clone, Debug)]
pub struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    pub fn new(bytes: &'a [u8], pos: usize) -> Self {
        Reader { bytes, pos }
    }

    pub fn pos(&self) -> usize {
        self.pos
    }

    pub fn at_end(&self) -> bool {
        self.pos >= self.bytes.len()
    }

    pub fn u8(&mut self) -> Result<u8, CodecError> {
        let b = *self.bytes.get(self.pos).ok_or(CodecError::Truncated)?;
        self.pos += 1;
        Ok(b)
    }

    pub fn u16_le(&mut self) -> Result<u16, CodecError> {
        Ok(u16::from_le_bytes([self.u8()?, self.u8()?]))
    }

    /// LEB128, at most 5 bytes, no bits above `u32::MAX`.
    pub fn varint(&mut self) -> Result<u32, CodecError> {
        let mut value = 0u32;
        for i in 0..5 {
            let b = self.u8()?;
            if i == 4 && b > 0x0F {
                return Err(CodecError::BadVarint);
            }
            value |= u32::from(b & 0x7F) << (7 * i);
            if b & 0x80 == 0 {
                return Ok(value);
            }
        }
        Err(CodecError::BadVarint)
    }

    /// A small float (see the module docs).
    pub fn small(&mut self) -> Result<f32, CodecError> {
        let hi = self.u8()?;
        if hi >= 0xF8 {
            return Ok(SMALL_SHORTCUTS[usize::from(hi - 0xF8)]);
        }
        let lo = self.u8()?;
        let v = f16_to_f32(u16::from_be_bytes([hi, lo]));
        if v.is_finite() {
            Ok(v)
        } else {
            Err(CodecError::NotFinite)
        }
    }
}

/// Appends a LEB128 varint.
pub fn write_varint(out: &mut Vec<u8>, mut value: u32) {
    loop {
        let b = (value & 0x7F) as u8;
        value >>= 7;
        if value == 0 {
            out.push(b);
            return;
        }
        out.push(b | 0x80);
    }
}

/// `Q8` decode: `min + (max − min)·b/255`.
#[inline]
pub fn decode_q8(b: u8, min: f32, max: f32) -> f32 {
    min + (max - min) * (f32::from(b) / 255.0)
}

/// `Q16` decode: `min + (max − min)·u/65535`.
#[inline]
pub fn decode_q16(u: u16, min: f32, max: f32) -> f32 {
    min + (max - min) * (f32::from(u) / 65535.0)
}

/// `b/255`, the value of one byte of a colour or gradient stop.
#[inline]
pub fn unorm8(b: u8) -> f32 {
    f32::from(b) / 255.0
}

/// The nearest quantisation step of `Q8`/`Q16` for `value` (clamped into the range).
pub fn quantise_steps(value: f32, min: f32, max: f32, steps: u32) -> u32 {
    if max <= min || value.is_nan() {
        return 0;
    }
    let t = ((value - min) / (max - min)).clamp(0.0, 1.0);
    let s = libm::roundf(t * steps as f32) as u32;
    // Rounding in `t` can land one step off the nearest decoded value; pick the closer neighbour.
    let decode = |s: u32| min + (max - min) * (s as f32 / steps as f32);
    let mut best = s.min(steps);
    for cand in [best.saturating_sub(1), (best + 1).min(steps)] {
        if libm::fabsf(decode(cand) - value) < libm::fabsf(decode(best) - value) {
            best = cand;
        }
    }
    best
}

/// IEEE 754 binary16 → binary32, exactly.
pub fn f16_to_f32(h: u16) -> f32 {
    let sign = u32::from(h >> 15) << 31;
    let exp = u32::from((h >> 10) & 0x1F);
    let man = u32::from(h & 0x3FF);
    let bits = match (exp, man) {
        (0, 0) => sign,
        (0, _) => {
            // Subnormal: normalise.
            let shift = man.leading_zeros() - 21; // bring the leading 1 to bit 10
            let man = (man << shift) & 0x3FF;
            let exp = 127 - 15 + 1 - shift;
            sign | (exp << 23) | (man << 13)
        }
        (0x1F, 0) => sign | 0x7F80_0000,
        (0x1F, _) => sign | 0x7FC0_0000 | (man << 13),
        _ => sign | ((exp + 127 - 15) << 23) | (man << 13),
    };
    f32::from_bits(bits)
}

/// binary32 → binary16 with round-to-nearest-even; values beyond the half range become ±∞.
pub fn f32_to_f16(v: f32) -> u16 {
    let bits = v.to_bits();
    let sign = ((bits >> 16) & 0x8000) as u16;
    let exp = ((bits >> 23) & 0xFF) as i32;
    let man = bits & 0x7F_FFFF;
    if exp == 0xFF {
        return sign | 0x7C00 | if man != 0 { 0x200 } else { 0 };
    }
    let e = exp - 127 + 15;
    if e >= 0x1F {
        return sign | 0x7C00;
    }
    if e <= 0 {
        if e < -10 {
            return sign;
        }
        // Subnormal half: shift the full mantissa (with its implicit 1) into place, rounding.
        let full = man | 0x80_0000;
        let shift = (14 - e) as u32;
        let half = full >> shift;
        let rest = full & ((1 << shift) - 1);
        let halfway = 1 << (shift - 1);
        let round = rest > halfway || (rest == halfway && half & 1 == 1);
        return sign | (half as u16 + u16::from(round));
    }
    let half_man = man >> 13;
    let rest = man & 0x1FFF;
    let round = rest > 0x1000 || (rest == 0x1000 && half_man & 1 == 1);
    // A carry out of the mantissa correctly bumps the exponent (and may give ∞).
    sign | ((((e as u32) << 10) | half_man) as u16 + u16::from(round))
}

/// Appends `value` as a small float: a one-byte shortcut when it is one, else the nearest half.
pub fn write_small(out: &mut Vec<u8>, value: f32) {
    if let Some(i) = SMALL_SHORTCUTS
        .iter()
        .position(|s| s.to_bits() == value.to_bits())
    {
        out.push(0xF8 + i as u8);
        return;
    }
    // -0.0 and values that round to a shortcut still take the shortcut.
    let h = f32_to_f16(value);
    let rounded = f16_to_f32(h);
    if let Some(i) = SMALL_SHORTCUTS.iter().position(|s| *s == rounded) {
        out.push(0xF8 + i as u8);
        return;
    }
    out.extend_from_slice(&h.to_be_bytes());
}

/// Size-register dimensions: one byte `c < 0x80` means `2^c` (c < 32), `0x80` is followed by a
/// varint with the exact size. Anything else is an error.
pub fn read_dim(r: &mut Reader<'_>) -> Result<u32, CodecError> {
    match r.u8()? {
        c @ 0..=31 => Ok(1u32 << c),
        0x80 => r.varint(),
        _ => Err(CodecError::OutOfRange),
    }
}

/// Appends a size-register dimension in its shortest form.
pub fn write_dim(out: &mut Vec<u8>, size: u32) {
    if size.is_power_of_two() {
        out.push(size.trailing_zeros() as u8);
    } else {
        out.push(0x80);
        write_varint(out, size);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec;

    #[test]
    fn varints_round_trip_and_reject_overlong() {
        for v in [0, 1, 127, 128, 300, 16_383, 16_384, u32::MAX - 1, u32::MAX] {
            let mut buf = Vec::new();
            write_varint(&mut buf, v);
            let mut r = Reader::new(&buf, 0);
            assert_eq!(r.varint(), Ok(v));
            assert!(r.at_end());
        }
        assert_eq!(
            Reader::new(&[0xFF, 0xFF, 0xFF, 0xFF, 0x1F], 0).varint(),
            Err(CodecError::BadVarint)
        );
        assert_eq!(
            Reader::new(&[0x80, 0x80, 0x80, 0x80, 0x80, 0x00], 0).varint(),
            Err(CodecError::BadVarint)
        );
        assert_eq!(
            Reader::new(&[0x80, 0x80], 0).varint(),
            Err(CodecError::Truncated)
        );
    }

    #[test]
    fn f16_conversion_matches_known_values() {
        assert_eq!(f32_to_f16(1.0), 0x3C00);
        assert_eq!(f32_to_f16(-2.0), 0xC000);
        assert_eq!(f32_to_f16(65504.0), 0x7BFF);
        assert_eq!(f32_to_f16(1e6), 0x7C00);
        assert_eq!(f32_to_f16(5.960_464_5e-8), 0x0001);
        assert_eq!(f16_to_f32(0x0001), 5.960_464_5e-8);
        assert_eq!(f16_to_f32(0x3555), 0.333_251_95);
        // Round to nearest even at the halfway point between 1 and the next half (1 + 2^-10).
        assert_eq!(f32_to_f16(1.0 + 2f32.powi(-11)), 0x3C00);
        assert_eq!(f32_to_f16(1.0 + 3.0 * 2f32.powi(-11)), 0x3C02);
        // Every finite half survives the round trip.
        for h in 0..=u16::MAX {
            let v = f16_to_f32(h);
            if v.is_finite() {
                assert_eq!(
                    f16_to_f32(f32_to_f16(v)).to_bits(),
                    v.to_bits(),
                    "h = {h:#06x}"
                );
            }
        }
    }

    #[test]
    fn small_floats_use_shortcuts_and_reject_non_finite() {
        for (i, s) in SMALL_SHORTCUTS.iter().enumerate() {
            let mut buf = Vec::new();
            write_small(&mut buf, *s);
            assert_eq!(buf, vec![0xF8 + i as u8]);
        }
        let mut buf = Vec::new();
        write_small(&mut buf, 0.3);
        assert_eq!(buf.len(), 2);
        assert!((Reader::new(&buf, 0).small().unwrap() - 0.3).abs() < 1e-3);
        assert_eq!(
            Reader::new(&[0x7C, 0x00], 0).small(),
            Err(CodecError::NotFinite)
        );
        assert_eq!(Reader::new(&[0x7E], 0).small(), Err(CodecError::Truncated));
    }

    #[test]
    fn quantisation_picks_the_nearest_step() {
        assert_eq!(quantise_steps(0.25, 0.0, 1.0, 255), 64);
        assert_eq!(quantise_steps(-3.0, 0.0, 1.0, 255), 0);
        assert_eq!(quantise_steps(9.0, 0.0, 1.0, 255), 255);
        for i in 0..=255u8 {
            let v = decode_q8(i, -1.0, 3.0);
            assert_eq!(quantise_steps(v, -1.0, 3.0, 255), u32::from(i));
        }
    }

    #[test]
    fn dims_use_log2_bytes_for_powers_of_two() {
        for v in [1, 2, 256, 1 << 31, 3, 1000, u32::MAX] {
            let mut buf = Vec::new();
            write_dim(&mut buf, v);
            assert_eq!(buf.len() == 1, v.is_power_of_two());
            assert_eq!(read_dim(&mut Reader::new(&buf, 0)), Ok(v));
        }
        assert_eq!(
            read_dim(&mut Reader::new(&[32], 0)),
            Err(CodecError::OutOfRange)
        );
    }
}
