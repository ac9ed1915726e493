// Terrain colouring (G7, thesis §4.2.1): one gradient by altitude, a second one (also read by
// altitude) blended in by the steepness 1 − |n_y|, and an optional detail surface whose normal
// map bumps the terrain and whose albedo modulates the colours.
#include "common.wgsl"
#include "mesh.wgsl"
#include "surface.wgsl"

struct Terrain {
    // x: low; y: high (object-space heights of the gradients' ends); z: steep_from; w: steep_to.
    range: vec4<f32>,
    // x: 1 with a detail surface.
    flags: vec4<f32>,
    detail: Surface,
};

@group(2) @binding(0) var<uniform> terrain: Terrain;
@group(2) @binding(1) var altitude_tex: texture_2d<f32>;
@group(2) @binding(2) var steep_tex: texture_2d<f32>;
@group(2) @binding(3) var detail_albedo: texture_2d<f32>;
@group(2) @binding(4) var detail_normal: texture_2d<f32>;

// Sample i of a 256-sample gradient sits at position i / 255: texel centres at (h·255 + ½)/256.
fn gradient_at(tex: texture_2d<f32>, h: f32) -> vec3<f32> {
    let u = (clamp(h, 0.0, 1.0) * 255.0 + 0.5) / 256.0;
    return textureSample(tex, clamp_sampler, vec2<f32>(u, 0.5)).rgb;
}

@fragment
fn fs_main(in: MeshOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let n0 = facing_normal(in.normal, front);
    let h = (in.object.y - terrain.range.x) / max(terrain.range.y - terrain.range.x, 1e-6);
    let steepness = 1.0 - abs(n0.y);
    let steep_w = smoothstep(terrain.range.z, max(terrain.range.w, terrain.range.z + 1e-4), steepness);
    var albedo = mix(gradient_at(altitude_tex, h), gradient_at(steep_tex, h), steep_w);
    let has = terrain.flags.x;
    let w = triplanar_weights(n0, terrain.detail.params.w);
    albedo = albedo * mix(vec3<f32>(1.0), surface_albedo(terrain.detail, detail_albedo, in.world, w), has);
    let bent = surface_normal(terrain.detail, detail_normal, in.world, n0, w);
    let n = safe_normalise(mix(n0, bent, has));
    let colour = lit(albedo, n, in.world, terrain.detail.params.z * has);
    return vec4<f32>(fogged(colour, in.world), 1.0);
}
