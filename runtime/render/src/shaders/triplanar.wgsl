// The plain triplanar material (S1): one surface, lit, fogged.
#include "common.wgsl"
#include "mesh.wgsl"
#include "surface.wgsl"

@group(2) @binding(0) var<uniform> surface: Surface;
@group(2) @binding(1) var albedo_tex: texture_2d<f32>;
@group(2) @binding(2) var normal_tex: texture_2d<f32>;

@fragment
fn fs_main(in: MeshOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let n0 = facing_normal(in.normal, front);
    let w = triplanar_weights(n0, surface.params.w);
    let n = surface_normal(surface, normal_tex, in.world, n0, w);
    let albedo = surface_albedo(surface, albedo_tex, in.world, w);
    let colour = lit(albedo, n, in.world, surface.params.z);
    return vec4<f32>(fogged(colour, in.world), 1.0);
}
