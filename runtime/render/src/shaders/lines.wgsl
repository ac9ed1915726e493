// Overlay lines for the editor (wireframes, the camera path, axes), depth-tested against the
// scene: world-space segments with a colour each, and a mesh's edges drawn from its own vertex
// buffer with an edge index list (no vertex duplication; the colour is the draw's).
#include "common.wgsl"

@group(1) @binding(0) var<uniform> draw: Draw;

struct LineOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) colour: vec4<f32>,
};

@vertex
fn vs_line(@location(0) position: vec3<f32>, @location(1) colour: vec4<f32>) -> LineOut {
    var out: LineOut;
    out.clip = view.view_proj * vec4<f32>(position, 1.0);
    out.colour = colour;
    return out;
}

@vertex
fn vs_edge(@location(0) position: vec3<f32>, @location(1) normal: vec3<f32>) -> LineOut {
    var out: LineOut;
    out.clip = view.view_proj * (draw.model * vec4<f32>(position, 1.0));
    out.colour = vec4<f32>(draw.params.rgb, 1.0);
    return out;
}

@fragment
fn fs_line(in: LineOut) -> @location(0) vec4<f32> {
    return in.colour;
}
