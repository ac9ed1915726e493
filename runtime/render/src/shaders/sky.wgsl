// The sky (S2): one triangle over the whole target at the far plane, drawn after the opaque
// meshes with `LessEqual`, so it shows only where nothing else was drawn. Each pixel looks up the
// cube map along its view ray (the cube's faces are stored as the GPU samples them, see the
// runtime's `ops/sky/cube.rs`), or shows the background colour without a sky; the fog covers
// it as it would a wall at the far distance.
#include "common.wgsl"

@group(1) @binding(0) var sky: texture_cube<f32>;

struct SkyOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) ndc: vec2<f32>,
};

// The full-screen triangle: (−1, −1), (3, −1), (−1, 3).
fn fullscreen(index: u32) -> vec2<f32> {
    return vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u)) * 2.0 - 1.0;
}

@vertex
fn vs_sky(@builtin(vertex_index) index: u32) -> SkyOut {
    var out: SkyOut;
    let p = fullscreen(index);
    out.clip = vec4<f32>(p, 1.0, 1.0);
    out.ndc = p;
    return out;
}

@fragment
fn fs_sky(in: SkyOut) -> @location(0) vec4<f32> {
    let far = view.inv_view_proj * vec4<f32>(in.ndc, 1.0, 1.0);
    let dir = safe_normalise(far.xyz / far.w - view.camera.xyz);
    let sky_colour = textureSample(sky, clamp_sampler, dir).rgb;
    let colour = mix(view.background.rgb, sky_colour, view.background.w);
    let t = exp(-fog_depth(view.camera.xyz, dir, view.fog.z));
    return vec4<f32>(mix(view.fog_colour.rgb, colour, t), 1.0);
}
