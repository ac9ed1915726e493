//! The material of the viewer: the albedo texture with its CPU-built mip chain (or a 1 × 1
//! white one), the uniform buffer, and the bind group joining them with the shared sampler.

use egui_wgpu::wgpu;

use super::renderer::{Pipelines, Uniforms};

/// Why a texture was not uploaded.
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

/// The albedo texture (with its mip chain) or a 1 × 1 white one, the uniform buffer, and the
/// bind group joining them.
#[derive(Debug)]
pub(crate) struct Material {
    pub(super) uniforms: wgpu::Buffer,
    pub(super) bind_group: wgpu::BindGroup,
    pub has_texture: bool,
}

impl Material {
    /// A material with the sRGB-encoded RGBA8 texture `rgba` (`None`: white, unused).
    pub(crate) fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        pipelines: &Pipelines,
        rgba: Option<(u32, u32, &[u8])>,
    ) -> Result<Self, TextureError> {
        let white = (1, 1, &[255u8; 4][..]);
        let (width, height, bytes) = rgba.unwrap_or(white);
        let max = device.limits().max_texture_dimension_2d;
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
        let mips = mip_chain(width, height, bytes.to_vec());
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("view3d albedo"),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: mips.len() as u32,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            // The bytes are display values: sampling decodes them to linear light for shading.
            format: wgpu::TextureFormat::Rgba8UnormSrgb,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        for (level, (w, h, data)) in mips.iter().enumerate() {
            queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &texture,
                    mip_level: level as u32,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                data,
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(w * 4),
                    rows_per_image: Some(*h),
                },
                wgpu::Extent3d {
                    width: *w,
                    height: *h,
                    depth_or_array_layers: 1,
                },
            );
        }
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("view3d uniforms"),
            size: size_of::<Uniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("view3d"),
            layout: &pipelines.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: uniforms.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&view),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(&pipelines.sampler),
                },
            ],
        });
        Ok(Material {
            uniforms,
            bind_group,
            has_texture: rgba.is_some(),
        })
    }
}

/// The mip chain of an RGBA8 image down to 1 × 1: each level the 2 × 2 box average of the one
/// above (odd sides clamp their last row/column), rounded to nearest. Averaging the encoded
/// bytes rather than linear light darkens high-contrast detail slightly in the small mips; for
/// a preview that is not worth the conversions.
pub(crate) fn mip_chain(width: u32, height: u32, rgba: Vec<u8>) -> Vec<(u32, u32, Vec<u8>)> {
    let mut levels = vec![(width, height, rgba)];
    while let Some((w, h, above)) = levels.last().filter(|(w, h, _)| *w > 1 || *h > 1) {
        let (w, h) = (*w as usize, *h as usize);
        let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
        let mut next = Vec::with_capacity(nw * nh * 4);
        for y in 0..nh {
            let (y0, y1) = ((2 * y).min(h - 1), (2 * y + 1).min(h - 1));
            for x in 0..nw {
                let (x0, x1) = ((2 * x).min(w - 1), (2 * x + 1).min(w - 1));
                for c in 0..4 {
                    let at = |x: usize, y: usize| u32::from(above[(y * w + x) * 4 + c]);
                    let sum = at(x0, y0) + at(x1, y0) + at(x0, y1) + at(x1, y1);
                    next.push(((sum + 2) / 4) as u8);
                }
            }
        }
        levels.push((nw as u32, nh as u32, next));
    }
    levels
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mip_chain_halves_down_to_one_pixel() {
        let rgba: Vec<u8> = (0..5 * 3)
            .flat_map(|i| [i as u8 * 10, 0, 255, 255])
            .collect();
        let mips = mip_chain(5, 3, rgba);
        let sizes: Vec<_> = mips.iter().map(|(w, h, d)| (*w, *h, d.len())).collect();
        assert_eq!(sizes, vec![(5, 3, 60), (2, 1, 8), (1, 1, 4)]);
        // Level 1, pixel 0: the average of source pixels 0, 1, 5, 6 → (0+10+50+60)/4 = 30.
        assert_eq!(&mips[1].2[..4], &[30, 0, 255, 255]);
    }
}
