// The cave material (S1 cave variant, thesis §4.2.3): ceiling, floor and wall surfaces chosen by
// the normal, the 1D geological layers along world y, caustics from a 3D texture animated through
// its third axis, and moisture that darkens the rock and makes it shine. All nine textures are
// always sampled (dummies where the program has none) and mixed by weights and flags.
#include "common.wgsl"
#include "mesh.wgsl"
#include "surface.wgsl"

struct Cave {
    ceiling: Surface,
    floor: Surface,
    wall: Surface,
    // x: strength; y: repeats per unit of height; z: 1 with a layers texture; w: `flat`.
    layers: vec4<f32>,
    // x: strength; y: repeats per unit; z: 1 with a caustics texture.
    caustics: vec4<f32>,
    // x: strength; z: 1 with a moisture volume.
    moisture: vec4<f32>,
};

// How much brighter than the sun's own light a caustic line is at full strength.
const CAUSTICS_GAIN: f32 = 6.0;

@group(2) @binding(0) var<uniform> cave: Cave;
@group(2) @binding(1) var ceiling_albedo: texture_2d<f32>;
@group(2) @binding(2) var ceiling_normal: texture_2d<f32>;
@group(2) @binding(3) var floor_albedo: texture_2d<f32>;
@group(2) @binding(4) var floor_normal: texture_2d<f32>;
@group(2) @binding(5) var wall_albedo: texture_2d<f32>;
@group(2) @binding(6) var wall_normal: texture_2d<f32>;
@group(2) @binding(7) var layers_tex: texture_2d<f32>;
@group(2) @binding(8) var caustics_tex: texture_3d<f32>;
@group(2) @binding(9) var moisture_tex: texture_3d<f32>;

// The ceiling, floor and wall weights of a surface facing `n0`: floor where the normal points up
// past `flat`, ceiling where it points down past it, walls between; the blend is 0.2 wide around
// the threshold.
fn part_weights(n0: vec3<f32>) -> vec3<f32> {
    let flat_y = cave.layers.w;
    let floor_w = smoothstep(flat_y - 0.1, flat_y + 0.1, n0.y);
    let ceiling_w = smoothstep(flat_y - 0.1, flat_y + 0.1, -n0.y);
    return vec3<f32>(ceiling_w, floor_w, max(1.0 - floor_w - ceiling_w, 0.0));
}

fn shade(in: MeshOut, n0: vec3<f32>) -> vec4<f32> {
    let parts = part_weights(n0);
    let ceiling_w = parts.x;
    let floor_w = parts.y;
    let wall_w = parts.z;

    let wc = triplanar_weights(n0, cave.ceiling.params.w);
    let wf = triplanar_weights(n0, cave.floor.params.w);
    let ww = triplanar_weights(n0, cave.wall.params.w);
    var albedo = ceiling_w * surface_albedo(cave.ceiling, ceiling_albedo, in.world, wc)
        + floor_w * surface_albedo(cave.floor, floor_albedo, in.world, wf)
        + wall_w * surface_albedo(cave.wall, wall_albedo, in.world, ww);
    let n = safe_normalise(
        ceiling_w * surface_normal(cave.ceiling, ceiling_normal, in.world, n0, wc)
        + floor_w * surface_normal(cave.floor, floor_normal, in.world, n0, wf)
        + wall_w * surface_normal(cave.wall, wall_normal, in.world, n0, ww));
    let specular = ceiling_w * cave.ceiling.params.z + floor_w * cave.floor.params.z
        + wall_w * cave.wall.params.z;

    // The layers: a 1D colour along world y, multiplied in by their strength.
    let layer = textureSample(layers_tex, repeat_sampler, vec2<f32>(in.world.y * cave.layers.y, 0.5)).rgb;
    albedo = albedo * mix(vec3<f32>(1.0), layer, cave.layers.x * cave.layers.z);

    // Moisture over the cave's own volume (object space): darker, and shinier.
    let wet = textureSample(moisture_tex, repeat_sampler, in.object).r * cave.moisture.x * cave.moisture.z;
    albedo = albedo * (1.0 - 0.5 * clamp(wet, 0.0, 1.0));

    var colour = lit(albedo, n, in.world, specular + 2.0 * wet);
    // Caustics: sunlight focused by the water's surface into bright lines, projected along y and
    // moving through the third axis. Focused light is several times what falls on the water, so
    // at full strength a line's core is CAUSTICS_GAIN times the sun's light (not shaded by the sun's
    // angle: it comes through the water); it lands on rock facing up (the floor around and under
    // the water), fading out toward steep walls (where the projection along y would streak).
    let c = textureSample(caustics_tex, repeat_sampler,
        vec3<f32>(in.world.xz * cave.caustics.y, draw.phase.x)).r;
    let receives = smoothstep(0.0, 0.7, n0.y);
    // Cubed, so the texture's soft bands become thin lines with bright cores.
    let line = clamp(c, 0.0, 1.0);
    let focused = CAUSTICS_GAIN * line * line * line * receives * cave.caustics.x * cave.caustics.z;
    colour = colour + albedo * view.sun_colour.rgb * focused;
    return vec4<f32>(fogged(colour, in.world), 1.0);
}

@fragment
fn fs_main(in: MeshOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    return shade(in, facing_normal(in.normal, front));
}

// A cave whose surfaces' albedo has transparent texels (a cutout): their opacity, blended like
// their colours, is the fragment's sample mask.
@fragment
fn fs_cutout(in: MeshOut, @builtin(front_facing) front: bool) -> CutoutOut {
    let n0 = facing_normal(in.normal, front);
    let parts = part_weights(n0);
    let alpha = parts.x * surface_alpha(cave.ceiling, ceiling_albedo, in.world,
            triplanar_weights(n0, cave.ceiling.params.w))
        + parts.y * surface_alpha(cave.floor, floor_albedo, in.world,
            triplanar_weights(n0, cave.floor.params.w))
        + parts.z * surface_alpha(cave.wall, wall_albedo, in.world,
            triplanar_weights(n0, cave.wall.params.w));
    var out: CutoutOut;
    out.colour = shade(in, n0);
    out.mask = coverage(alpha);
    return out;
}
