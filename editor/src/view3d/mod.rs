//! The editor's 3D viewer: meshes and height maps, lit, with the node's texture applied
//! triplanar (SPEC S1), an orbit/pan/zoom camera, a wireframe toggle and the triangle count.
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
//! **Offscreen target.** The scene needs a depth buffer, and the render pass egui-wgpu hands to a
//! paint callback has none by default (its depth format is the application's choice, as are its
//! sample count and colour format — a pipeline drawing straight into that pass would have to
//! match all three). So the viewer draws into its own 4× multisampled `Rgba8Unorm` colour +
//! `Depth32Float` target, resolved into a texture registered with egui
//! (`register_native_texture`), and egui draws that texture as an ordinary image. The drawing
//! still goes through egui-wgpu's paint callback ([`egui_wgpu::CallbackTrait`]): `prepare()`
//! records the scene's render pass on egui's own encoder, ahead of egui's pass that samples the
//! result, so nothing is rendered for a viewer that is not painted, there is one submit per
//! frame, and the result is independent of how the host configured egui's pass. Pipelines are
//! created once per device and shared through egui-wgpu's `callback_resources`; a viewer's
//! buffers, target and texture are its own. The rejected alternative, drawing into egui's pass
//! with a depth attachment configured by the host, would tie this module to `NativeOptions`.
//!
//! **Wireframe.** A separate line-list index buffer of the mesh's unique edges (sorted `(lo, hi)`
//! pairs, so shared edges are drawn once and open borders are kept), drawn over the shaded
//! surface with the same depth buffer; the surface is pushed back by a slope-scaled depth bias so
//! the visible edges win. This needs no device feature (`PolygonMode::Line` needs
//! `POLYGON_MODE_LINE`) and no vertex duplication (a barycentric wireframe would need three
//! vertices per triangle: 48 MB instead of 6 MB for a 500k-triangle mesh). Lines are one pixel
//! wide, antialiased by the multisampling. The edge list is built the first time the wireframe is
//! switched on for a mesh.
//!
//! **Upload policy.** [`View3d::set_mesh`] only stores the `Arc` and bumps a revision (the same
//! `Arc` again is a no-op); the next [`View3d::ui`] checks and interleaves the mesh and uploads it
//! once. Per frame only the 144-byte uniform block is written. Textures likewise upload once per
//! [`View3d::set_texture`], with a CPU-built mip chain.
//!
//! **Shading.** One directional light from over the viewer's left shoulder plus 18 % ambient,
//! two-sided (open meshes show their inside), on the mesh's normals. The texture is projected
//! along x, y and z and blended by `|n|^k` (eq. 3.7 for `k = 1`; default 4 for narrower seams);
//! without a texture the albedo is a plain grey. See `shader.wgsl`.
//!
//! Files: `camera.rs` (the orbit camera, pure glam), `geometry.rs` (height map → grid mesh, mesh
//! checks, edge list: pure functions), `renderer.rs` (pipelines, target, mesh buffers, the paint
//! callback), `material.rs` (texture, mip chain, uniform buffer), `viewer.rs` (the widget),
//! `shader.wgsl`. Rendered tests with snapshots: `editor/tests/view3d.rs` (egui_kittest on wgpu,
//! lavapipe headless). By hand:
//! `cargo run --example view3d -- [--ball|--big] [--stats]`.

mod camera;
mod geometry;
mod material;
mod renderer;
mod viewer;

pub use camera::{Aabb, MAX_PITCH, OrbitCamera};
pub use geometry::{
    HEIGHT_MAP_SCALE, MeshError, PreparedMesh, Vertex, edge_indices, height_map_mesh, lumpy_ball,
    prepare_mesh, uv_sphere,
};
pub use material::TextureError;
pub use viewer::{View3d, View3dOptions, View3dStats};
