//! grotto-render: the scene renderer. It turns a program's content — meshes, textures with mip
//! chains, 3D textures, cube maps, materials (SPEC S1–S10) — into GPU resources once, and draws
//! the runtime's frame description ([`grotto_runtime::Frame`]) into any colour + depth target: a
//! window surface, the editor's egui viewport, or an offscreen texture read back to pixels. It
//! has no window, no UI, no clock and no physics: it draws what the runtime says is on screen.
//!
//! ```ignore
//! let gpu = grotto_render::setup::headless()?;            // or the editor's / a window's device
//! let mut renderer = Renderer::new(&gpu.device, &gpu.queue);
//! let target = Target::new(&gpu.device, [1280, 720], wgpu::TextureFormat::Rgba8UnormSrgb, 1, None);
//! let frame = intro.frame(t);
//! let mut encoder = gpu.device.create_command_encoder(&Default::default());
//! renderer.draw(&mut encoder, &target.views(), &mut intro, &frame, None);
//! gpu.queue.submit([encoder.finish()]);
//! let rgba = target.read_rgba8(&gpu.device, &gpu.queue)?;
//! ```
//!
//! Modules: [`setup`] (the shared device descriptors), [`content`] (what a frame points into),
//! [`renderer`] (planning and recording a frame), [`store`] (uploads and counters), [`texture`]
//! (fields → texels → textures), [`mesh`] (checked mesh buffers, wireframe edges),
//! [`pipelines`] (layouts and the pipeline cache), [`uniforms`] (uniform blocks and grow-only
//! buffers), [`shaders`] (the WGSL and its include), [`overlay`] (the editor's and player's extra
//! lines and text), [`target`] (targets and read-back).

pub mod content;
pub mod mesh;
pub mod overlay;
pub mod pipelines;
pub mod renderer;
pub mod setup;
pub mod shaders;
pub mod store;
pub mod target;
pub mod texture;
pub mod uniforms;

pub use content::{Content, Tables};
pub use mesh::{Bounds, MeshError, PreparedMesh, edge_indices, prepare_mesh};
pub use overlay::{Overlay, ScreenQuad, Wireframe};
pub use renderer::{CAPTURE_SIZE, Renderer};
pub use store::Stats;
pub use target::{Target, TargetViews, msaa_samples};
pub use texture::Usage;
pub use uniforms::{LineVertex, MeshVertex};

/// The renderer's wgpu, for callers that need its types.
pub use wgpu;
