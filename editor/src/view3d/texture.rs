//! The viewer's texture: RGBA8 bytes handed over by a caller (sRGB-encoded, as
//! `grotto_runtime::preview::to_rgba8` gives them) checked and turned into the field the renderer
//! uploads, or a field of the graph used as it is.

use std::sync::Arc;

use grotto_runtime::{Field, Shape, Value};

/// Why a texture was not used.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum TextureError {
    /// `bytes` is not `width · height · 4`.
    Length {
        width: u32,
        height: u32,
        bytes: usize,
    },
    /// A side is 0 or larger than the device allows (`max`).
    Size { width: u32, height: u32, max: u32 },
}

impl core::fmt::Display for TextureError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            TextureError::Length {
                width,
                height,
                bytes,
            } => write!(
                f,
                "a {width} × {height} RGBA8 texture needs {} bytes, not {bytes}",
                { u64::from(*width) * u64::from(*height) * 4 }
            ),
            TextureError::Size { width, height, max } => {
                write!(f, "a {width} × {height} texture is outside 1 ..= {max}")
            }
        }
    }
}

impl std::error::Error for TextureError {}

/// The field of an RGBA8 picture (each byte `/ 255`, so the renderer's 8-bit upload gives the
/// same bytes back), checked against the device's largest texture side `max`.
pub fn rgba8_field(
    width: u32,
    height: u32,
    bytes: &[u8],
    max: u32,
) -> Result<Arc<Value>, TextureError> {
    if width == 0 || height == 0 || width > max || height > max {
        return Err(TextureError::Size { width, height, max });
    }
    if u64::from(width) * u64::from(height) * 4 != bytes.len() as u64 {
        return Err(TextureError::Length {
            width,
            height,
            bytes: bytes.len(),
        });
    }
    let data = bytes.iter().map(|b| f32::from(*b) / 255.0).collect();
    Field::from_vec(Shape::d2(width, height, 4), data)
        .map(|f| Arc::new(Value::Field(f)))
        .ok_or(TextureError::Length {
            width,
            height,
            bytes: bytes.len(),
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bytes_become_unit_values_and_bad_sizes_are_refused() {
        let v = rgba8_field(1, 1, &[0, 51, 255, 255], 16).unwrap();
        assert_eq!(v.field().unwrap().data(), &[0.0, 0.2, 1.0, 1.0]);
        assert_eq!(
            rgba8_field(4, 4, &[255; 3], 16),
            Err(TextureError::Length {
                width: 4,
                height: 4,
                bytes: 3
            })
        );
        assert!(matches!(
            rgba8_field(32, 1, &[0; 128], 16),
            Err(TextureError::Size { .. })
        ));
        assert!(matches!(
            rgba8_field(0, 1, &[], 16),
            Err(TextureError::Size { .. })
        ));
    }
}
