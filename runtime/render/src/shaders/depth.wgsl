// The depth pre-pass (S10): every opaque mesh's depth, before any expensive shading runs. The
// shading pass then draws with depth writes off and `LessEqual`, so each pixel is shaded once.
#include "common.wgsl"
#include "mesh.wgsl"

struct DepthOut {
    @invariant @builtin(position) clip: vec4<f32>,
};

@vertex
fn vs_depth(@location(0) position: vec3<f32>, @location(1) normal: vec3<f32>) -> DepthOut {
    var out: DepthOut;
    out.clip = view.view_proj * world_of(position);
    return out;
}

@fragment
fn fs_depth() {
}
