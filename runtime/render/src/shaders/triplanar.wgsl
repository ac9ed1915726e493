// The plain triplanar material (S1): one surface, lit, fogged. A surface whose albedo texture has
// transparent texels is a cutout (`fs_cutout`): the texture's opacity becomes the fragment's
// sample mask, so the holes show what is behind and write no depth.
#include "common.wgsl"
#include "mesh.wgsl"
#include "surface.wgsl"

@group(2) @binding(0) var<uniform> surface: Surface;
@group(2) @binding(1) var albedo_tex: texture_2d<f32>;
@group(2) @binding(2) var normal_tex: texture_2d<f32>;

fn shade(in: MeshOut, n0: vec3<f32>, w: vec3<f32>) -> vec4<f32> {
    let n = surface_normal(surface, normal_tex, in.world, n0, w);
    let albedo = surface_albedo(surface, albedo_tex, in.world, w);
    let colour = lit(albedo, n, in.world, surface.params.z);
    return vec4<f32>(fogged(colour, in.world), 1.0);
}

@fragment
fn fs_main(in: MeshOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let n0 = facing_normal(in.normal, front);
    return shade(in, n0, triplanar_weights(n0, surface.params.w));
}

@fragment
fn fs_cutout(in: MeshOut, @builtin(front_facing) front: bool) -> CutoutOut {
    let n0 = facing_normal(in.normal, front);
    let w = triplanar_weights(n0, surface.params.w);
    var out: CutoutOut;
    out.colour = shade(in, n0, w);
    out.mask = coverage(surface_alpha(surface, albedo_tex, in.world, w));
    return out;
}
