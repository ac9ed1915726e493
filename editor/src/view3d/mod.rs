//! The editor's 3D viewer: meshes and height maps, lit, with the node's texture applied
//! triplanar (SPEC S1), an orbit/pan/zoom camera, a wireframe toggle and the triangle count,
//! drawn by `grotto-render` — the intro player's renderer, so the editor shows what the intro
//! will.
//!
//! ```ignore
//! let mut view = View3d::new(frame.wgpu_render_state()?);   // once
//! view.set_mesh(mesh_arc);                                  // or set_height_map(&field)
//! view.set_texture(grotto_runtime::preview::to_rgba8(&value));
//! view.ui(ui);                                              // every frame
//! ```
//!
//! # Design
//!
//! **Content and frame.** The viewer is a tiny scene: its content is one mesh (resource 0), the
//! texture (resource 1) and one triplanar material; its frame is the orbit camera, one
//! directional light from over the viewer's left shoulder with 18 % ambient, and the mesh. The
//! renderer uploads the mesh and the texture once per change (it compares the content by `Arc`
//! identity), so per frame only the frame description goes to the GPU; a change of the texture
//! scale rebuilds only the material's uniforms.
//!
//! **Offscreen target.** egui's render pass has no depth buffer and is not ours to configure, so
//! the viewer draws into its own multisampled colour + depth target from the paint callback's
//! `prepare()`, and egui shows the result as an image (`callback.rs`). The rejected alternative,
//! drawing into egui's pass with a depth attachment configured by the host, would tie this
//! module to `NativeOptions`.
//!
//! **Wireframe.** An overlay of the mesh's unique edges (an index list over its own vertex
//! buffer, built the first time the wireframe is switched on), drawn over the shaded surface with
//! the same depth buffer; the surface is pushed back by a slope-scaled depth bias so the visible
//! edges win. This needs no device feature (`PolygonMode::Line` needs `POLYGON_MODE_LINE`) and no
//! vertex duplication.
//!
//! Files: `camera.rs` (the orbit camera, pure glam), `geometry.rs` (height map → grid mesh, demo
//! meshes), `texture.rs` (RGBA8 bytes → the texture field), `callback.rs` (the renderer, the
//! target, the paint callback), `viewer.rs` (the widget). Rendered tests with snapshots:
//! `editor/tests/view3d.rs` (egui_kittest on wgpu, lavapipe headless). By hand:
//! `cargo run --example view3d -- [--ball|--big] [--stats]`.

mod callback;
mod camera;
mod geometry;
mod path;
mod texture;
mod viewer;

use std::sync::Arc;

pub(crate) use callback::ViewTarget;
pub use camera::{Aabb, MAX_PITCH, OrbitCamera};
pub use geometry::{HEIGHT_MAP_SCALE, MeshError, height_map_mesh, lumpy_ball, uv_sphere};
pub use grotto_render::{MeshError as RenderMeshError, PreparedMesh, edge_indices, prepare_mesh};
pub use path::PathLines;
pub use texture::TextureError;
pub(crate) use viewer::orbit_frame;
pub use viewer::{BACKGROUND, View3d, View3dOptions, View3dStats};

/// How eframe (and the editor's tests) make their wgpu device: `grotto-render`'s descriptors,
/// shared with the player and the headless renders, in eframe's `WgpuSetupCreateNew`.
pub fn wgpu_setup() -> egui_wgpu::WgpuSetup {
    let setup = egui_wgpu::WgpuSetupCreateNew {
        instance_descriptor: grotto_render::setup::instance_descriptor(),
        power_preference: grotto_render::setup::power_preference(),
        device_descriptor: Arc::new(grotto_render::setup::device_descriptor),
        ..egui_wgpu::WgpuSetupCreateNew::without_display_handle()
    };
    egui_wgpu::WgpuSetup::CreateNew(setup)
}
