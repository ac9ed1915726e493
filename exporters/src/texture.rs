//! Fields as images: PNG (8 or 16 bits per channel, via `image`) and OpenEXR (32- or 16-bit
//! float, via `exr`).
//!
//! Channels map as the editor shows them: one channel is grey (PNG `L`, EXR `Y`), two are red and
//! green (PNG RGB with blue 0, EXR `R`,`G`), three are RGB and four RGBA. PNG clamps to `[0, 1]` and
//! rounds to the nearest step (NaN reads as 0); EXR stores the samples as they are, so height maps
//! and HDR skies keep their range (16-bit EXR rounds to the nearest half float).
//!
//! Shapes: a 1D field is an image one row high; a 2D field is itself; a 3D field is one image per
//! slice (`_z000`, `_z001`, …) or one stack with the slices top to bottom; a cube map is six files
//! (`_px _nx _py _ny _pz _nz`, OpenGL/DDS orientation: +X looks down −Z with rows going down −Y) or
//! one 4 × 3 horizontal cross (`+Y` above `+Z`, `−X +Z +X −Z` across, `−Y` below; empty cells 0).

use std::io::Cursor;
use std::path::{Path, PathBuf};

use grotto_runtime::ops::cube::CROSS_CELLS;
use grotto_runtime::{Field, Kind, Value, ValueType};

use crate::{EncodeError, ExportError, write_atomic};

/// An image file format.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ImageFormat {
    Png8,
    #[default]
    Png16,
    /// OpenEXR, 32-bit float, ZIP compressed.
    Exr,
    /// OpenEXR, 16-bit (half) float, ZIP compressed.
    Exr16,
}

impl ImageFormat {
    pub const ALL: [ImageFormat; 4] = [
        ImageFormat::Png8,
        ImageFormat::Png16,
        ImageFormat::Exr,
        ImageFormat::Exr16,
    ];

    pub fn extension(self) -> &'static str {
        match self {
            ImageFormat::Png8 | ImageFormat::Png16 => "png",
            ImageFormat::Exr | ImageFormat::Exr16 => "exr",
        }
    }

    /// The name the command line takes (`png8`, `png16`, `exr`, `exr16`).
    pub fn name(self) -> &'static str {
        match self {
            ImageFormat::Png8 => "png8",
            ImageFormat::Png16 => "png16",
            ImageFormat::Exr => "exr",
            ImageFormat::Exr16 => "exr16",
        }
    }
}

/// How a cube map becomes files.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CubeLayout {
    /// Six files, one per face.
    #[default]
    Faces,
    /// One 4n × 3n horizontal cross.
    Cross,
}

/// How a 3D field becomes files.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum VolumeLayout {
    /// One file per slice along z.
    #[default]
    Slices,
    /// One image w × (h·d), slice 0 at the top.
    Stack,
}

/// Everything that decides the files of a texture export.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TextureOptions {
    pub format: ImageFormat,
    pub cube: CubeLayout,
    pub volume: VolumeLayout,
}

/// A 2D image of `f32` samples: channels interleaved, rows top to bottom.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub channels: u8,
    pub data: Vec<f32>,
}

impl Image {
    fn blank(width: u32, height: u32, channels: u8) -> Image {
        Image {
            width,
            height,
            channels,
            data: vec![0.0; width as usize * height as usize * usize::from(channels)],
        }
    }

    /// Slice `z` of `field` (the whole field when it is 1D or 2D), as an image.
    fn slice(field: &Field, z: u32) -> Image {
        let s = field.shape();
        let len = s.row_len() * s.height() as usize;
        let start = z as usize * len;
        Image {
            width: s.width(),
            height: s.height(),
            channels: s.channels,
            data: field.data()[start..start + len].to_vec(),
        }
    }

    /// Copies `src` into this image with its top-left corner at `(x, y)` (same channel count).
    fn paste(&mut self, src: &Image, x: u32, y: u32) {
        let ch = usize::from(self.channels);
        let row = src.width as usize * ch;
        for sy in 0..src.height as usize {
            let d = ((y as usize + sy) * self.width as usize + x as usize) * ch;
            self.data[d..d + row].copy_from_slice(&src.data[sy * row..(sy + 1) * row]);
        }
    }
}

const FACE_SUFFIXES: [&str; 6] = ["_px", "_nx", "_py", "_ny", "_pz", "_nz"];

/// The suffixes of the files a value of type `ty` exports as, in order (`""` for one file);
/// `None` for a mesh. [`images`] gives exactly these, so a render can plan every file name
/// before it computes anything.
pub fn suffixes(ty: &ValueType, cube: CubeLayout, volume: VolumeLayout) -> Option<Vec<String>> {
    let s = ty.shape;
    Some(match (ty.kind, s.dims) {
        (Kind::Mesh, _) => return None,
        (Kind::Cube, _) => match cube {
            CubeLayout::Faces => FACE_SUFFIXES.iter().map(|s| s.to_string()).collect(),
            CubeLayout::Cross => vec![String::new()],
        },
        (_, 3) => match volume {
            VolumeLayout::Slices => {
                let d = s.depth();
                let digits = (d.saturating_sub(1)).to_string().len().max(3);
                (0..d).map(|z| format!("_z{z:0digits$}")).collect()
            }
            VolumeLayout::Stack => vec![String::new()],
        },
        _ => vec![String::new()],
    })
}

/// The images a value exports as, each with the suffix its file name takes; `None` for a mesh.
pub fn images(
    value: &Value,
    cube: CubeLayout,
    volume: VolumeLayout,
) -> Option<Vec<(String, Image)>> {
    let field = value.field()?;
    let suffixes = suffixes(&value.value_type(), cube, volume)?;
    let s = field.shape();
    let (w, h, d) = (s.width(), s.height(), s.depth());
    let whole = || Image {
        width: w,
        height: h * d,
        channels: s.channels,
        data: field.data().to_vec(),
    };
    let images: Vec<Image> = match (value, s.dims) {
        (Value::Cube(_), _) => match cube {
            CubeLayout::Faces => (0..6).map(|f| Image::slice(field, f)).collect(),
            CubeLayout::Cross => {
                let mut img = Image::blank(4 * w, 3 * w, s.channels);
                for (face, [col, row]) in CROSS_CELLS.iter().enumerate() {
                    img.paste(&Image::slice(field, face as u32), col * w, row * w);
                }
                vec![img]
            }
        },
        (_, 3) => match volume {
            VolumeLayout::Slices => (0..d).map(|z| Image::slice(field, z)).collect(),
            VolumeLayout::Stack => vec![whole()],
        },
        _ => vec![whole()],
    };
    Some(suffixes.into_iter().zip(images).collect())
}

/// Samples as PNG channels: grey, or RGB(A) with two channels spread as red and green.
fn png_channels(image: &Image) -> (usize, impl Fn(&[f32], usize) -> f32 + '_) {
    let out = match image.channels {
        1 => 1,
        4 => 4,
        _ => 3,
    };
    let ch = usize::from(image.channels);
    (
        out,
        move |px: &[f32], c: usize| {
            if c < ch { px[c] } else { 0.0 }
        },
    )
}

/// `v` clamped to `[0, 1]` and rounded to the nearest of `max + 1` steps (NaN → 0).
fn quantise(v: f32, max: f32) -> f32 {
    if v.is_nan() {
        0.0
    } else {
        (v.clamp(0.0, 1.0) * max + 0.5).floor()
    }
}

/// The image as a PNG of 8 or 16 bits per channel.
pub fn encode_png(image: &Image, sixteen: bool) -> Result<Vec<u8>, EncodeError> {
    use image::{ExtendedColorType, ImageEncoder, codecs::png::PngEncoder};
    let (out, sample) = png_channels(image);
    let ch = usize::from(image.channels);
    let mut bytes = Vec::with_capacity(image.data.len() / ch * out * if sixteen { 2 } else { 1 });
    for px in image.data.chunks_exact(ch) {
        for c in 0..out {
            let v = sample(px, c);
            if sixteen {
                // PNG stores 16-bit samples big-endian; `image` takes them in native order.
                bytes.extend_from_slice(&(quantise(v, 65535.0) as u16).to_ne_bytes());
            } else {
                bytes.push(quantise(v, 255.0) as u8);
            }
        }
    }
    let colour = match (out, sixteen) {
        (1, false) => ExtendedColorType::L8,
        (1, true) => ExtendedColorType::L16,
        (3, false) => ExtendedColorType::Rgb8,
        (3, true) => ExtendedColorType::Rgb16,
        (_, false) => ExtendedColorType::Rgba8,
        (_, true) => ExtendedColorType::Rgba16,
    };
    let mut file = Vec::new();
    PngEncoder::new(&mut file)
        .write_image(&bytes, image.width, image.height, colour)
        .map_err(EncodeError::Png)?;
    Ok(file)
}

/// The image as an OpenEXR file of 32- or 16-bit float channels, ZIP compressed.
pub fn encode_exr(image: &Image, half: bool) -> Result<Vec<u8>, EncodeError> {
    use exr::prelude::*;
    let ch = usize::from(image.channels);
    let names: &[&str] = match image.channels {
        1 => &["Y"],
        2 => &["R", "G"],
        3 => &["R", "G", "B"],
        _ => &["R", "G", "B", "A"],
    };
    let list: SmallVec<[AnyChannel<FlatSamples>; 4]> = names
        .iter()
        .enumerate()
        .map(|(c, name)| {
            let plane = image.data.iter().skip(c).step_by(ch).copied();
            let samples = if half {
                FlatSamples::F16(plane.map(f16::from_f32).collect())
            } else {
                FlatSamples::F32(plane.collect())
            };
            AnyChannel::new(*name, samples)
        })
        .collect();
    let layer = Layer::new(
        Vec2(image.width as usize, image.height as usize),
        LayerAttributes::default(),
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(list),
    );
    let mut file = Vec::new();
    Image::from_layer(layer)
        .write()
        .non_parallel()
        .to_buffered(Cursor::new(&mut file))
        .map_err(EncodeError::Exr)?;
    Ok(file)
}

/// The image in `format`.
pub fn encode(image: &Image, format: ImageFormat) -> Result<Vec<u8>, EncodeError> {
    match format {
        ImageFormat::Png8 => encode_png(image, false),
        ImageFormat::Png16 => encode_png(image, true),
        ImageFormat::Exr => encode_exr(image, false),
        ImageFormat::Exr16 => encode_exr(image, true),
    }
}

/// Writes a field or cube map to files named `stem` + suffix + extension (`out/rock.png`,
/// `out/cave_z007.exr`, `out/sky_px.png`) and returns their paths in order.
pub fn export_texture(
    value: &Value,
    stem: &Path,
    options: &TextureOptions,
) -> Result<Vec<PathBuf>, ExportError> {
    let Some(list) = images(value, options.cube, options.volume) else {
        return Err(ExportError::Unsupported {
            path: stem.to_path_buf(),
            reason: "a mesh is not an image; export it as glTF",
        });
    };
    let mut written = Vec::with_capacity(list.len());
    for (suffix, image) in list {
        let mut name = stem.as_os_str().to_os_string();
        name.push(format!("{suffix}.{}", options.format.extension()));
        let path = PathBuf::from(name);
        let bytes = encode(&image, options.format).map_err(|source| ExportError::Encode {
            path: path.clone(),
            source,
        })?;
        write_atomic(&path, &bytes)?;
        written.push(path);
    }
    Ok(written)
}
