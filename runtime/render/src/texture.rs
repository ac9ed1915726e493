//! Fields as GPU textures. A field's meaning depends on where a material uses it, so a resource
//! is uploaded once per [`Usage`]: colour textures hold sRGB-encoded values (the runtime's
//! convention for colour fields) and sample as linear light, normal maps and data stay linear.
//!
//! - 2D fields, and 1D fields as `N × 1` textures, get a full mip chain built on the CPU: each
//!   level the 2 × 2 box average of the one above (an odd side repeats its last row or column),
//!   averaged in linear light for sRGB textures.
//! - 3D fields (caustics, moisture, ripples) are one level: they are sampled near their own
//!   resolution and a 3D chain would cost another seventh of their memory for little.
//! - Cube maps (`n × n × 6` fields) are six layers of one level, in the runtime's face order,
//!   which is the GPU's.
//!
//! A texture larger than the device allows is shrunk — the first mip level that fits, or box
//! halving for 3D textures and cube faces — and reported, never refused.

use grotto_runtime::Field;
use grotto_runtime::ops::srgb_to_linear;

/// How a material reads a field.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Usage {
    /// sRGB-encoded colour (albedo, layers, gradients): grey, grey + alpha, RGB or RGBA.
    Colour,
    /// A tangent-space normal map, `n·½ + ½` (missing channels read as flat).
    Normal,
    /// Linear data in 3D (caustics, moisture, ripple heights or normals), as half floats.
    Data,
    /// A particle sprite: grey is opacity, two channels grey and opacity, RGB(A) colour.
    Sprite,
    /// Coverage (the font atlas): grey, or the luma of colour.
    Coverage,
    /// A cube map of sRGB-encoded colours (the sky, a reflection).
    Cube,
}

impl Usage {
    fn is_srgb(self) -> bool {
        matches!(self, Usage::Colour | Usage::Sprite | Usage::Cube)
    }
}

/// A texture on the GPU.
#[derive(Debug)]
pub struct GpuTexture {
    pub texture: wgpu::Texture,
    pub view: wgpu::TextureView,
    /// Size of level 0 as uploaded (after any shrinking).
    pub size: [u32; 3],
    pub format: wgpu::TextureFormat,
    pub dimension: wgpu::TextureViewDimension,
    /// Some texel of level 0 is less than fully opaque (see [`has_alpha`]): a colour texture
    /// with holes, which makes a material that reads it a cutout.
    pub has_alpha: bool,
}

/// What shrinking a texture to the device's limits did, for a message.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shrunk {
    pub from: [u32; 3],
    pub to: [u32; 3],
}

/// Texel values of one texture before encoding: `channels` per texel (1, 2 or 4), rows of
/// `size[0]`, then `size[1]` rows per layer, `size[2]` layers.
#[derive(Clone, Debug, PartialEq)]
pub struct Texels {
    pub size: [u32; 3],
    pub channels: usize,
    pub data: Vec<f32>,
}

/// The texels of `field` for `usage` (before encoding; sRGB values still encoded).
pub fn texels(field: &Field, usage: Usage) -> Texels {
    let shape = field.shape();
    let ch = usize::from(shape.channels.max(1));
    let [w, h, d] = shape.size;
    // 2D usages read slice 0 of a 3D field.
    let layers = match usage {
        Usage::Data | Usage::Cube => d,
        _ => 1,
    };
    let count = w as usize * h as usize * layers as usize;
    let src = field.data();
    let at = |i: usize, c: usize| src.get(i * ch + c.min(ch - 1)).copied().unwrap_or(0.0);
    let (channels, data) = match usage {
        Usage::Coverage => (1, (0..count).map(|i| grey(&at, i, ch)).collect()),
        Usage::Data => {
            let out = match ch {
                1 => 1,
                2 => 2,
                _ => 4,
            };
            let mut data = Vec::with_capacity(count * out);
            for i in 0..count {
                for c in 0..out {
                    data.push(if c < ch { at(i, c) } else { 0.0 });
                }
            }
            (out, data)
        }
        _ => {
            let mut data = Vec::with_capacity(count * 4);
            for i in 0..count {
                let px = match (usage, ch) {
                    (Usage::Normal, 1) => [0.5, 0.5, 1.0, 1.0],
                    (Usage::Normal, 2) => [at(i, 0), at(i, 1), 1.0, 1.0],
                    (Usage::Sprite, 1) => [1.0, 1.0, 1.0, at(i, 0)],
                    (_, 1) => [at(i, 0), at(i, 0), at(i, 0), 1.0],
                    (_, 2) => [at(i, 0), at(i, 0), at(i, 0), at(i, 1)],
                    (_, 3) => [at(i, 0), at(i, 1), at(i, 2), 1.0],
                    _ => [at(i, 0), at(i, 1), at(i, 2), at(i, 3)],
                };
                data.extend_from_slice(&px);
            }
            (4, data)
        }
    };
    Texels {
        size: [w, h, layers],
        channels,
        data,
    }
}

fn grey(at: &impl Fn(usize, usize) -> f32, i: usize, ch: usize) -> f32 {
    if ch >= 3 {
        grotto_runtime::field::luma(at(i, 0), at(i, 1), at(i, 2))
    } else {
        at(i, 0)
    }
}

/// The sRGB transfer function, linear → encoded.
pub fn linear_to_srgb(c: f32) -> f32 {
    if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// Halves x and y (and z when `halve_z`) by box averaging; an odd side repeats its last texel.
/// `layers_independent` keeps z as separate layers (cube faces) even when not halving it.
pub fn halve(t: &Texels, halve_z: bool) -> Texels {
    let [w, h, d] = t.size.map(|s| s as usize);
    let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
    let nd = if halve_z { (d / 2).max(1) } else { d };
    let ch = t.channels;
    let mut data = Vec::with_capacity(nw * nh * nd * ch);
    let at = |x: usize, y: usize, z: usize, c: usize| t.data[((z * h + y) * w + x) * ch + c];
    for z in 0..nd {
        let zs: [usize; 2] = if halve_z {
            [(2 * z).min(d - 1), (2 * z + 1).min(d - 1)]
        } else {
            [z, z]
        };
        for y in 0..nh {
            let ys = [(2 * y).min(h - 1), (2 * y + 1).min(h - 1)];
            for x in 0..nw {
                let xs = [(2 * x).min(w - 1), (2 * x + 1).min(w - 1)];
                for c in 0..ch {
                    let mut sum = 0.0;
                    for zz in zs {
                        for yy in ys {
                            for xx in xs {
                                sum += at(xx, yy, zz, c);
                            }
                        }
                    }
                    data.push(sum / 8.0);
                }
            }
        }
    }
    Texels {
        size: [nw as u32, nh as u32, nd as u32],
        channels: ch,
        data,
    }
}

/// The mip chain of a 2D texture down to 1 × 1 (each layer on its own), level 0 first.
pub fn mip_chain(level0: Texels, srgb: bool) -> Vec<Texels> {
    // Averaging happens in linear light for sRGB colours (alpha is linear already).
    let decode = |t: &mut Texels| {
        if srgb {
            for px in t.data.chunks_exact_mut(t.channels) {
                for v in px.iter_mut().take(3) {
                    *v = srgb_to_linear(v.clamp(0.0, 1.0));
                }
            }
        }
    };
    let encode = |mut t: Texels| {
        if srgb {
            for px in t.data.chunks_exact_mut(t.channels) {
                for v in px.iter_mut().take(3) {
                    *v = linear_to_srgb(*v);
                }
            }
        }
        t
    };
    let mut linear = level0.clone();
    decode(&mut linear);
    let mut levels = vec![level0];
    while linear.size[0] > 1 || linear.size[1] > 1 {
        linear = halve(&linear, false);
        levels.push(encode(linear.clone()));
    }
    levels
}

/// Whether `t` has a texel whose alpha is below 1 once encoded (four channels, alpha last, under
/// 255 in 8 bits): a grey + alpha or RGBA colour field with any transparency in it. Grey and RGB
/// fields are opaque (their alpha is filled in as 1).
pub fn has_alpha(t: &Texels) -> bool {
    t.channels == 4 && t.data.chunks_exact(4).any(|px| unorm8(px[3]) < 255)
}

/// The GPU format of a usage with `channels` texel values.
pub fn format(usage: Usage, channels: usize) -> wgpu::TextureFormat {
    match usage {
        Usage::Colour | Usage::Sprite | Usage::Cube => wgpu::TextureFormat::Rgba8UnormSrgb,
        Usage::Normal => wgpu::TextureFormat::Rgba8Unorm,
        Usage::Coverage => wgpu::TextureFormat::R8Unorm,
        Usage::Data => match channels {
            1 => wgpu::TextureFormat::R16Float,
            2 => wgpu::TextureFormat::Rg16Float,
            _ => wgpu::TextureFormat::Rgba16Float,
        },
    }
}

/// `v` clamped to [0, 1] and rounded to 8 bits (NaN reads as 0).
pub fn unorm8(v: f32) -> u8 {
    if v.is_nan() {
        0
    } else {
        (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
    }
}

/// The bytes of `t` in `format`.
pub fn encode(t: &Texels, format: wgpu::TextureFormat) -> Vec<u8> {
    match format {
        wgpu::TextureFormat::R16Float
        | wgpu::TextureFormat::Rg16Float
        | wgpu::TextureFormat::Rgba16Float => t
            .data
            .iter()
            .flat_map(|v| {
                // Non-finite data would poison filtering; out-of-range data saturates.
                let v = if v.is_finite() { *v } else { 0.0 };
                half::f16::from_f32(v).to_bits().to_le_bytes()
            })
            .collect(),
        _ => t.data.iter().map(|v| unorm8(*v)).collect(),
    }
}

/// The device's largest side for a texture of `dimension`.
fn max_side(device: &wgpu::Device, dimension: wgpu::TextureViewDimension) -> [u32; 3] {
    let l = device.limits();
    match dimension {
        wgpu::TextureViewDimension::D3 => [l.max_texture_dimension_3d; 3],
        wgpu::TextureViewDimension::Cube => {
            let s = l.max_texture_dimension_2d;
            [s, s, l.max_texture_array_layers.max(6)]
        }
        _ => [l.max_texture_dimension_2d, l.max_texture_dimension_2d, 1],
    }
}

fn fits(size: [u32; 3], max: [u32; 3]) -> bool {
    size.iter().zip(max).all(|(s, m)| *s <= m)
}

/// Uploads `field` for `usage`: returns the texture and, if it had to be shrunk, by how much.
pub fn upload(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    field: &Field,
    usage: Usage,
    label: &str,
) -> (GpuTexture, Option<Shrunk>) {
    let dimension = match usage {
        Usage::Data => wgpu::TextureViewDimension::D3,
        Usage::Cube => wgpu::TextureViewDimension::Cube,
        _ => wgpu::TextureViewDimension::D2,
    };
    let mut t = texels(field, usage);
    let from = t.size;
    let max = max_side(device, dimension);
    let levels = if dimension == wgpu::TextureViewDimension::D2 {
        let mut chain = mip_chain(t, usage.is_srgb());
        while chain.len() > 1 && !fits(chain[0].size, max) {
            chain.remove(0);
        }
        chain
    } else {
        while !fits(t.size, max) && (t.size[0] > 1 || t.size[1] > 1) {
            t = halve(&t, dimension == wgpu::TextureViewDimension::D3);
        }
        vec![t]
    };
    let to = levels[0].size;
    let alpha = has_alpha(&levels[0]);
    let format = format(usage, levels[0].channels);
    let texture = create(device, label, to, levels.len() as u32, format, dimension);
    for (level, texels) in levels.iter().enumerate() {
        write(queue, &texture, level as u32, texels, format);
    }
    let view = texture.create_view(&wgpu::TextureViewDescriptor {
        dimension: Some(dimension),
        ..Default::default()
    });
    let shrunk = (from != to).then_some(Shrunk { from, to });
    (
        GpuTexture {
            texture,
            view,
            size: to,
            format,
            dimension,
            has_alpha: alpha,
        },
        shrunk,
    )
}

/// Writes `field` into `existing` if it has the same size after conversion (a texture update);
/// `false` if it does not, and the texture must be made anew. A change of [`has_alpha`] counts as
/// not fitting too: the materials reading the texture change between opaque and cutout.
pub fn rewrite(queue: &wgpu::Queue, existing: &GpuTexture, field: &Field, usage: Usage) -> bool {
    let t = texels(field, usage);
    if t.size != existing.size
        || format(usage, t.channels) != existing.format
        || has_alpha(&t) != existing.has_alpha
    {
        return false;
    }
    let levels = if existing.dimension == wgpu::TextureViewDimension::D2 {
        mip_chain(t, usage.is_srgb())
    } else {
        vec![t]
    };
    if levels.len() as u32 != existing.texture.mip_level_count() {
        return false;
    }
    for (level, texels) in levels.iter().enumerate() {
        write(
            queue,
            &existing.texture,
            level as u32,
            texels,
            existing.format,
        );
    }
    true
}

fn create(
    device: &wgpu::Device,
    label: &str,
    size: [u32; 3],
    mips: u32,
    format: wgpu::TextureFormat,
    dimension: wgpu::TextureViewDimension,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: size[0].max(1),
            height: size[1].max(1),
            depth_or_array_layers: size[2].max(1),
        },
        mip_level_count: mips.max(1),
        sample_count: 1,
        dimension: if dimension == wgpu::TextureViewDimension::D3 {
            wgpu::TextureDimension::D3
        } else {
            wgpu::TextureDimension::D2
        },
        format,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    })
}

fn write(
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    level: u32,
    t: &Texels,
    format: wgpu::TextureFormat,
) {
    let bytes = encode(t, format);
    let texel = format.block_copy_size(None).unwrap_or(4);
    queue.write_texture(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: level,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        &bytes,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(t.size[0] * texel),
            rows_per_image: Some(t.size[1]),
        },
        wgpu::Extent3d {
            width: t.size[0],
            height: t.size[1],
            depth_or_array_layers: t.size[2],
        },
    );
}

/// A 1 × 1 (× 1, or × 6 for a cube) texture of one texel value, bound where a material has no
/// texture of its own.
pub fn solid(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    label: &str,
    value: [f32; 4],
    usage: Usage,
) -> GpuTexture {
    let dimension = match usage {
        Usage::Data => wgpu::TextureViewDimension::D3,
        Usage::Cube => wgpu::TextureViewDimension::Cube,
        _ => wgpu::TextureViewDimension::D2,
    };
    let layers = if usage == Usage::Cube { 6 } else { 1 };
    let channels = if usage == Usage::Coverage { 1 } else { 4 };
    let data = (0..layers)
        .flat_map(|_| value.iter().take(channels).copied())
        .collect();
    let t = Texels {
        size: [1, 1, layers],
        channels,
        data,
    };
    let format = format(usage, channels);
    let texture = create(device, label, t.size, 1, format, dimension);
    write(queue, &texture, 0, &t, format);
    let view = texture.create_view(&wgpu::TextureViewDescriptor {
        dimension: Some(dimension),
        ..Default::default()
    });
    GpuTexture {
        texture,
        view,
        size: t.size,
        format,
        dimension,
        has_alpha: has_alpha(&t),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use grotto_runtime::Shape;

    /// Grey and RGB colour fields are opaque; grey + alpha and RGBA ones are cutouts as soon as one
    /// texel's alpha encodes below 255, and not while every alpha rounds to 255.
    #[test]
    fn colour_textures_with_transparent_texels_have_alpha() {
        let field = |channels: u8, data: Vec<f32>| {
            let n = data.len() as u32 / u32::from(channels);
            Field::from_vec(Shape::d2(n, 1, channels), data).unwrap()
        };
        let alpha = |f: &Field| has_alpha(&texels(f, Usage::Colour));
        assert!(!alpha(&field(1, vec![0.0, 0.5])));
        assert!(!alpha(&field(3, vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0])));
        assert!(!alpha(&field(2, vec![0.3, 1.0, 0.7, 0.999])));
        assert!(alpha(&field(2, vec![0.3, 1.0, 0.7, 0.99])));
        assert!(alpha(&field(
            4,
            vec![1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0]
        )));
        // Data and normal maps are never cut.
        let two = field(2, vec![0.3, 0.0]);
        assert!(!has_alpha(&texels(&two, Usage::Normal)));
        assert!(!has_alpha(&texels(&two, Usage::Data)));
    }

    #[test]
    fn channels_map_by_usage() {
        let grey = Field::from_vec(Shape::d2(1, 1, 1), vec![0.25]).unwrap();
        assert_eq!(texels(&grey, Usage::Colour).data, [0.25, 0.25, 0.25, 1.0]);
        assert_eq!(texels(&grey, Usage::Sprite).data, [1.0, 1.0, 1.0, 0.25]);
        assert_eq!(texels(&grey, Usage::Normal).data, [0.5, 0.5, 1.0, 1.0]);
        assert_eq!(texels(&grey, Usage::Data).data, [0.25]);
        let two = Field::from_vec(Shape::d2(1, 1, 2), vec![0.5, 0.75]).unwrap();
        assert_eq!(texels(&two, Usage::Colour).data, [0.5, 0.5, 0.5, 0.75]);
        assert_eq!(texels(&two, Usage::Data).data, [0.5, 0.75]);
        let rgb = Field::from_vec(Shape::d2(1, 1, 3), vec![1.0, 0.0, 0.0]).unwrap();
        assert_eq!(texels(&rgb, Usage::Data).data, [1.0, 0.0, 0.0, 0.0]);
        let coverage = texels(&rgb, Usage::Coverage).data;
        assert!((coverage[0] - 0.2126).abs() < 1e-6);
    }

    #[test]
    fn a_volume_keeps_its_slices_for_data_and_gives_slice_zero_otherwise() {
        let data: Vec<f32> = (0..2 * 2 * 3).map(|i| i as f32).collect();
        let v = Field::from_vec(Shape::new(3, [2, 2, 3], 1), data).unwrap();
        assert_eq!(texels(&v, Usage::Data).size, [2, 2, 3]);
        let colour = texels(&v, Usage::Colour);
        assert_eq!(colour.size, [2, 2, 1]);
        assert_eq!(colour.data[12], 3.0, "texel 3 of slice 0");
    }

    #[test]
    fn mips_halve_to_one_texel_averaging_in_linear_light() {
        // 5 × 3: levels 5×3, 2×1, 1×1.
        let f = Field::from_vec(Shape::d2(5, 3, 1), vec![1.0; 15]).unwrap();
        let chain = mip_chain(texels(&f, Usage::Colour), true);
        let sizes: Vec<_> = chain.iter().map(|t| t.size).collect();
        assert_eq!(sizes, [[5, 3, 1], [2, 1, 1], [1, 1, 1]]);
        // Black and white columns average to half the *light*: encoded 0.735, not 0.5.
        let stripes: Vec<f32> = (0..4).map(|i| (i % 2) as f32).collect();
        let f = Field::from_vec(Shape::d2(2, 2, 1), stripes).unwrap();
        let chain = mip_chain(texels(&f, Usage::Colour), true);
        let v = chain[1].data[0];
        assert!((v - linear_to_srgb(0.5)).abs() < 1e-5, "{v}");
        assert!((v - 0.735).abs() < 1e-3);
        // Linear data averages its values.
        let chain = mip_chain(texels(&f, Usage::Normal), false);
        assert!((chain[1].data[0] - 0.5).abs() < 1e-6);
    }

    #[test]
    fn halving_a_volume_averages_eight_texels() {
        let data: Vec<f32> = (0..8).map(|i| i as f32).collect();
        let t = Texels {
            size: [2, 2, 2],
            channels: 1,
            data,
        };
        let h = halve(&t, true);
        assert_eq!((h.size, h.data.clone()), ([1, 1, 1], vec![3.5]));
        // Without halving z, the two layers stay apart.
        let h = halve(&t, false);
        assert_eq!((h.size, h.data), ([1, 1, 2], vec![1.5, 5.5]));
    }

    #[test]
    fn encoding_rounds_clamps_and_survives_nan() {
        assert_eq!(
            [0.0, 0.5, 1.0, 2.0, -1.0, f32::NAN].map(unorm8),
            [0, 128, 255, 255, 0, 0]
        );
        let t = Texels {
            size: [2, 1, 1],
            channels: 1,
            data: vec![1.0, f32::INFINITY],
        };
        let bytes = encode(&t, wgpu::TextureFormat::R16Float);
        assert_eq!(bytes, [0x00, 0x3c, 0x00, 0x00]);
        for v in [0.0f32, 0.2, 0.5, 0.9, 1.0] {
            assert!((srgb_to_linear(linear_to_srgb(v)) - v).abs() < 1e-5);
        }
    }
}
