//! The uniform blocks the shaders read (each mirrors a WGSL struct; a naga test checks the sizes)
//! and the grow-only buffers that per-frame data goes into.
//!
//! Per-frame data — one [`ViewUniform`] per view (the six faces of a capture and the main view
//! each get their own slot: `write_buffer` lands at submit, so a shared slot would end with the
//! last write), one [`DrawUniform`] per draw, instance and vertex data — is written into
//! [`GrowBuffer`]s at dynamic offsets. A buffer grows (to the next power of two) only when a
//! frame needs more than any frame before, so playing an intro creates no buffer per frame.

use bytemuck::{Pod, Zeroable};
use grotto_runtime::scene::math::Mat4;

/// `@group(0)`: one view (common.wgsl `View`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct ViewUniform {
    pub view_proj: [f32; 16],
    pub inv_view_proj: [f32; 16],
    pub view: [f32; 16],
    /// xyz the eye, w +1 or −1 (mirrored view).
    pub camera: [f32; 4],
    pub sun_dir: [f32; 4],
    pub sun_colour: [f32; 4],
    pub ambient: [f32; 4],
    /// rgb colour, w density.
    pub fog_colour: [f32; 4],
    /// falloff, base, sky distance, 0.
    pub fog: [f32; 4],
    /// rgb, w 1 with a sky.
    pub background: [f32; 4],
    /// width, height, fade, 0.
    pub screen: [f32; 4],
}

/// `@group(1)`: one draw (common.wgsl `Draw`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct DrawUniform {
    pub model: Mat4,
    pub normal: Mat4,
    pub phase: [f32; 4],
    pub params: [f32; 4],
}

/// surface.wgsl `Surface`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct SurfaceUniform {
    pub colour: [f32; 4],
    /// scale, bump, specular, sharpness.
    pub params: [f32; 4],
    /// has albedo, has normal map.
    pub flags: [f32; 4],
}

/// cave.wgsl `Cave`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct CaveUniform {
    pub ceiling: SurfaceUniform,
    pub floor: SurfaceUniform,
    pub wall: SurfaceUniform,
    pub layers: [f32; 4],
    pub caustics: [f32; 4],
    pub moisture: [f32; 4],
}

/// terrain.wgsl `Terrain`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct TerrainUniform {
    pub range: [f32; 4],
    pub flags: [f32; 4],
    pub detail: SurfaceUniform,
}

/// water.wgsl `Water`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct WaterUniform {
    pub colour: [f32; 4],
    /// reflectivity, ripple scale, ripple strength, mode (0 still, 1 heights, 2 normal maps).
    pub params: [f32; 4],
}

/// One particle instance (particles.wgsl `ParticleIn`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct ParticleInstance {
    pub position: [f32; 3],
    pub size: f32,
    pub colour: [f32; 4],
    pub normal: [f32; 3],
    pub angle: f32,
}

/// One screen quad instance (screen.wgsl `QuadIn`): a glyph or a solid rectangle.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct QuadInstance {
    pub anchor: [f32; 2],
    pub min: [f32; 2],
    pub max: [f32; 2],
    pub uv_min: [f32; 2],
    pub uv_max: [f32; 2],
    pub colour: [f32; 4],
    /// x: 1 for a solid rectangle.
    pub solid: [f32; 4],
}

/// One vertex of an overlay line (lines.wgsl `vs_line`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct LineVertex {
    pub position: [f32; 3],
    pub colour: [f32; 4],
}

/// A mesh vertex as the shaders read it: position then normal (`Float32x3` twice).
pub type MeshVertex = [f32; 6];

/// Dynamic offsets are multiples of this (WebGPU's default `min_uniform_buffer_offset_alignment`).
pub const UNIFORM_ALIGN: usize = 256;

/// The stride of a uniform slot of `T`: its size rounded up to [`UNIFORM_ALIGN`].
pub const fn slot_size<T>() -> usize {
    size_of::<T>().div_ceil(UNIFORM_ALIGN) * UNIFORM_ALIGN
}

/// A GPU buffer that only grows, written once per frame from a CPU staging vector that also
/// keeps its memory.
#[derive(Debug)]
pub struct GrowBuffer {
    label: &'static str,
    usage: wgpu::BufferUsages,
    buffer: wgpu::Buffer,
    /// Bytes of this frame, written at [`GrowBuffer::upload`].
    pub staging: Vec<u8>,
    /// How many times the buffer was (re)created.
    pub creations: u64,
}

impl GrowBuffer {
    pub fn new(device: &wgpu::Device, label: &'static str, usage: wgpu::BufferUsages) -> Self {
        let usage = usage | wgpu::BufferUsages::COPY_DST;
        GrowBuffer {
            label,
            usage,
            buffer: Self::create(device, label, usage, 4096),
            staging: Vec::new(),
            creations: 1,
        }
    }

    fn create(
        device: &wgpu::Device,
        label: &'static str,
        usage: wgpu::BufferUsages,
        size: u64,
    ) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size,
            usage,
            mapped_at_creation: false,
        })
    }

    pub fn buffer(&self) -> &wgpu::Buffer {
        &self.buffer
    }

    /// Appends `value` at the next multiple of `align` bytes; returns its offset.
    pub fn push<T: Pod>(&mut self, value: &T, align: usize) -> u32 {
        let at = self.staging.len().next_multiple_of(align);
        self.staging.resize(at, 0);
        self.staging.extend_from_slice(bytemuck::bytes_of(value));
        at as u32
    }

    /// Appends `values` tightly; returns the offset of the first.
    pub fn extend<T: Pod>(&mut self, values: &[T]) -> u32 {
        let at = self.staging.len();
        self.staging.extend_from_slice(bytemuck::cast_slice(values));
        at as u32
    }

    /// Writes this frame's bytes, growing the buffer first if they do not fit; `true` if the
    /// buffer was replaced (bind groups naming it must be rebuilt). Fails only if the bytes are
    /// more than the device allows in one buffer.
    pub fn upload(&mut self, device: &wgpu::Device, queue: &wgpu::Queue) -> Result<bool, u64> {
        // Uniform bindings read a whole slot past the last offset.
        let needed = (self.staging.len() + UNIFORM_ALIGN) as u64;
        let mut grew = false;
        if needed > self.buffer.size() {
            let size = needed.next_power_of_two();
            if size > device.limits().max_buffer_size {
                return Err(needed);
            }
            self.buffer = Self::create(device, self.label, self.usage, size);
            self.creations += 1;
            grew = true;
        }
        if !self.staging.is_empty() {
            // `write_buffer` needs a multiple of 4 bytes.
            let len = self.staging.len().next_multiple_of(4);
            self.staging.resize(len, 0);
            queue.write_buffer(&self.buffer, 0, &self.staging);
        }
        Ok(grew)
    }
}
