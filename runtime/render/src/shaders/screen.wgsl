// What is drawn over the finished picture, with the depth test off: caption glyphs from the font
// atlas (S8) and solid rectangles (the player's loading bar) as instanced quads placed in screen
// heights from an anchor (the runtime's `font::GlyphQuad`), and the fade (S9): one black
// triangle over everything with the frame's fade as its opacity.
#include "common.wgsl"

@group(1) @binding(0) var atlas: texture_2d<f32>;

struct QuadIn {
    @location(0) anchor: vec2<f32>,
    @location(1) min: vec2<f32>,
    @location(2) max: vec2<f32>,
    @location(3) uv_min: vec2<f32>,
    @location(4) uv_max: vec2<f32>,
    @location(5) colour: vec4<f32>,
    // x: 1 for a solid rectangle (no atlas).
    @location(6) solid: vec4<f32>,
};

struct QuadOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) colour: vec4<f32>,
    @location(2) solid: f32,
};

@vertex
fn vs_quad(@builtin(vertex_index) index: u32, q: QuadIn) -> QuadOut {
    let i = index % 6u;
    let right = i == 1u || i == 2u || i == 4u;
    let bottom = i == 2u || i == 4u || i == 5u;
    let offset = vec2<f32>(select(q.min.x, q.max.x, right), select(q.min.y, q.max.y, bottom));
    let uv = vec2<f32>(select(q.uv_min.x, q.uv_max.x, right), select(q.uv_min.y, q.uv_max.y, bottom));
    // Pixels: anchor·(w, h) + offset·h, y down; then normalised device coordinates, y up.
    let px = q.anchor * view.screen.xy + offset * view.screen.y;
    let ndc = vec2<f32>(px.x / view.screen.x * 2.0 - 1.0, 1.0 - px.y / view.screen.y * 2.0);
    var out: QuadOut;
    out.clip = vec4<f32>(ndc, 0.0, 1.0);
    out.uv = uv;
    out.colour = q.colour;
    out.solid = q.solid.x;
    return out;
}

@fragment
fn fs_quad(in: QuadOut) -> @location(0) vec4<f32> {
    let ink = textureSample(atlas, clamp_sampler, in.uv).r;
    return vec4<f32>(in.colour.rgb, in.colour.a * mix(ink, 1.0, in.solid));
}

@vertex
fn vs_fade(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    let p = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u)) * 2.0 - 1.0;
    return vec4<f32>(p, 0.0, 1.0);
}

@fragment
fn fs_fade() -> @location(0) vec4<f32> {
    return vec4<f32>(0.0, 0.0, 0.0, view.screen.z);
}
