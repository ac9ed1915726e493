//! Where a frame is drawn: any colour + depth pair of views ([`TargetViews`]) — a window's surface
//! texture, the editor's texture shown by egui — or an owned offscreen [`Target`] that can be read
//! back to RGBA8 (tests, `--frames`, thumbnails).
//!
//! The shaders write linear light; the colour format encodes it. Targets are therefore sRGB
//! formats (`Rgba8UnormSrgb`, `Bgra8UnormSrgb`) or float ones. A consumer that wants the encoded
//! bytes in a plain `Rgba8Unorm` texture (egui samples its textures as gamma-encoded values) asks
//! for that view format too ([`Target::new`]'s `plain_view`) and reads through it.

use crate::pipelines::DEPTH_FORMAT;

/// The views a frame is drawn into.
#[derive(Clone, Copy, Debug)]
pub struct TargetViews<'a> {
    /// The colour attachment (multisampled when `samples > 1`).
    pub colour: &'a wgpu::TextureView,
    /// Where a multisampled colour is resolved to (`None` without multisampling).
    pub resolve: Option<&'a wgpu::TextureView>,
    /// A [`DEPTH_FORMAT`] view with `samples` samples.
    pub depth: &'a wgpu::TextureView,
    pub format: wgpu::TextureFormat,
    pub samples: u32,
    /// Width and height in pixels.
    pub size: [u32; 2],
}

/// Multisampling the adapter supports for a colour format and the depth format: 4 where both
/// allow it (WebGPU guarantees 4 for the usual formats), else 1.
pub fn msaa_samples(adapter: &wgpu::Adapter, format: wgpu::TextureFormat) -> u32 {
    let supports = |f| {
        adapter
            .get_texture_format_features(f)
            .flags
            .sample_count_supported(4)
    };
    if supports(format) && supports(DEPTH_FORMAT) {
        4
    } else {
        1
    }
}

/// An offscreen colour + depth target, multisampled or not, resolved into a texture that can be
/// sampled (the editor) or copied out ([`Target::read_rgba8`]).
#[derive(Debug)]
pub struct Target {
    size: [u32; 2],
    format: wgpu::TextureFormat,
    samples: u32,
    msaa: Option<wgpu::TextureView>,
    depth: wgpu::TextureView,
    resolved: wgpu::Texture,
    resolved_view: wgpu::TextureView,
}

impl Target {
    /// A target of `size` pixels (each side clamped to 1 ..= the device's largest texture).
    /// `plain_view`: also allow viewing the resolved texture in this format (an sRGB format's
    /// plain twin, for egui).
    pub fn new(
        device: &wgpu::Device,
        size: [u32; 2],
        format: wgpu::TextureFormat,
        samples: u32,
        plain_view: Option<wgpu::TextureFormat>,
    ) -> Self {
        let max = device.limits().max_texture_dimension_2d;
        let size = size.map(|s| s.clamp(1, max));
        let samples = samples.max(1);
        let extent = wgpu::Extent3d {
            width: size[0],
            height: size[1],
            depth_or_array_layers: 1,
        };
        let attachment = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let texture = |label, format, samples, usage, views: &[wgpu::TextureFormat]| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: extent,
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: views,
            })
        };
        let view = |t: &wgpu::Texture| t.create_view(&wgpu::TextureViewDescriptor::default());
        let msaa = (samples > 1)
            .then(|| view(&texture("grotto colour", format, samples, attachment, &[])));
        let depth = view(&texture(
            "grotto depth",
            DEPTH_FORMAT,
            samples,
            attachment,
            &[],
        ));
        let views: Vec<wgpu::TextureFormat> = plain_view.into_iter().collect();
        let resolved = texture(
            "grotto resolved",
            format,
            1,
            attachment | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC,
            &views,
        );
        let resolved_view = view(&resolved);
        Target {
            size,
            format,
            samples,
            msaa,
            depth,
            resolved,
            resolved_view,
        }
    }

    pub fn size(&self) -> [u32; 2] {
        self.size
    }

    pub fn samples(&self) -> u32 {
        self.samples
    }

    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// The single-sampled result.
    pub fn texture(&self) -> &wgpu::Texture {
        &self.resolved
    }

    /// The views to draw into.
    pub fn views(&self) -> TargetViews<'_> {
        TargetViews {
            colour: self.msaa.as_ref().unwrap_or(&self.resolved_view),
            resolve: self.msaa.as_ref().map(|_| &self.resolved_view),
            depth: &self.depth,
            format: self.format,
            samples: self.samples,
            size: self.size,
        }
    }

    /// The result as RGBA8 rows, top first (the encoded bytes of an sRGB target; BGRA targets
    /// swizzled). Submits a copy and waits for it.
    pub fn read_rgba8(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Vec<u8>, String> {
        let [w, h] = self.size;
        let texel = self
            .format
            .block_copy_size(None)
            .filter(|b| *b == 4)
            .ok_or_else(|| format!("cannot read back {:?} as RGBA8", self.format))?;
        // Rows of a texture-to-buffer copy are padded to 256 bytes.
        let row = w * texel;
        let padded = row.next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("grotto read-back"),
            size: u64::from(padded) * u64::from(h),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let mut encoder = device.create_command_encoder(&Default::default());
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.resolved,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded),
                    rows_per_image: Some(h),
                },
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        queue.submit([encoder.finish()]);
        let slice = buffer.slice(..);
        let (send, receive) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = send.send(r);
        });
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| format!("waiting for the GPU: {e}"))?;
        receive
            .recv()
            .map_err(|e| format!("read-back: {e}"))?
            .map_err(|e| format!("read-back: {e}"))?;
        let mapped = slice
            .get_mapped_range()
            .map_err(|e| format!("read-back: {e}"))?;
        let mut out = Vec::with_capacity((row * h) as usize);
        for y in 0..h as usize {
            let start = y * padded as usize;
            out.extend_from_slice(&mapped[start..start + row as usize]);
        }
        drop(mapped);
        buffer.unmap();
        if matches!(
            self.format,
            wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
        ) {
            for px in out.chunks_exact_mut(4) {
                px.swap(0, 2);
            }
        }
        Ok(out)
    }
}
