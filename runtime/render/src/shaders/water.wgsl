// Water (S6, thesis §3.13.1): the surface reflects a cube map — the scene captured around it
// (S2 method 1), a cube map of the program, or the sky — with a Fresnel term, rippled by a 3D
// sequence animated through its third axis: grey heights (the normal from their slope) or
// normal maps (three channels, n·½ + ½).
#include "common.wgsl"
#include "mesh.wgsl"

struct Water {
    // Linear RGB and opacity of the water itself.
    colour: vec4<f32>,
    // x: reflectivity looking straight down; y: ripple repeats per unit; z: ripple strength;
    // w: 0 still, 1 height ripples, 2 normal-map ripples.
    params: vec4<f32>,
};

@group(2) @binding(0) var<uniform> water: Water;
@group(2) @binding(1) var ripples_tex: texture_3d<f32>;
@group(3) @binding(0) var environment: texture_cube<f32>;

@fragment
fn fs_main(in: MeshOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let n0 = facing_normal(in.normal, front);
    let q = vec3<f32>(in.world.xz * water.params.y, draw.phase.y);
    let size = vec3<f32>(textureDimensions(ripples_tex));
    let e = 1.0 / max(size.x, 1.0);
    let f = 1.0 / max(size.y, 1.0);
    // Heights: the slope by central differences, in height per texel.
    let gx = 0.5 * (textureSample(ripples_tex, repeat_sampler, q + vec3<f32>(e, 0.0, 0.0)).r
        - textureSample(ripples_tex, repeat_sampler, q - vec3<f32>(e, 0.0, 0.0)).r);
    let gz = 0.5 * (textureSample(ripples_tex, repeat_sampler, q + vec3<f32>(0.0, f, 0.0)).r
        - textureSample(ripples_tex, repeat_sampler, q - vec3<f32>(0.0, f, 0.0)).r);
    let s = water.params.z;
    let from_heights = safe_normalise(vec3<f32>(-s * gx * size.x * 0.125, 1.0, -s * gz * size.y * 0.125));
    // Normal maps: tangent x along world x, tangent y along world z, up along world y.
    let t = textureSample(ripples_tex, repeat_sampler, q).xyz * 2.0 - 1.0;
    let from_map = safe_normalise(vec3<f32>(t.x * s, max(t.z, 1e-3), t.y * s));
    let mode = water.params.w;
    let bent = mix(from_heights, from_map, step(1.5, mode));
    // The ripples bend the surface's own normal (the plane faces up or down).
    let tilt = bent - vec3<f32>(0.0, 1.0, 0.0);
    let n = safe_normalise(n0 + tilt * step(0.5, mode) * sign(n0.y + 1e-6));

    let v = safe_normalise(view.camera.xyz - in.world);
    let cos_v = clamp(dot(n, v), 0.0, 1.0);
    let r0 = water.params.x;
    let fresnel = r0 + (1.0 - r0) * pow(1.0 - cos_v, 5.0);
    // Without a cube map to reflect (draw.params.x = 0), the background colour.
    let sampled = textureSample(environment, clamp_sampler, reflect(-v, n)).rgb;
    let reflected = mix(view.background.rgb, sampled, draw.params.x);
    let body = water.colour.rgb * (view.ambient.rgb + view.sun_colour.rgb * max(dot(n, view.sun_dir.xyz), 0.0));
    let h = safe_normalise(view.sun_dir.xyz + v);
    let glint = view.sun_colour.rgb * pow(max(dot(n, h), 0.0), 64.0) * r0;
    let colour = mix(body, reflected, fresnel) + glint;
    let alpha = mix(water.colour.a, 1.0, fresnel);
    return vec4<f32>(fogged(colour, in.world), alpha);
}
