// Particles (S3): instanced quads, six vertices each, facing the camera or fixed in the world
// (their own normal, up toward the world's up), rotated about their normal, textured with a
// sprite (or a soft round dot), drawn over the scene with the depth test on and depth writes
// off: alpha batches far to near, additive ones in any order.
#include "common.wgsl"

@group(1) @binding(0) var<uniform> draw: Draw;
@group(2) @binding(0) var sprite: texture_2d<f32>;

struct ParticleIn {
    @location(0) position: vec3<f32>,
    @location(1) size: f32,
    @location(2) colour: vec4<f32>,
    @location(3) normal: vec3<f32>,
    @location(4) angle: f32,
};

struct ParticleOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) colour: vec4<f32>,
    @location(2) world: vec3<f32>,
    @location(3) light: vec3<f32>,
};

// Corners of the two triangles, in [−½, ½]².
fn corner(index: u32) -> vec2<f32> {
    let i = index % 6u;
    let x = select(-0.5, 0.5, i == 1u || i == 2u || i == 4u);
    let y = select(-0.5, 0.5, i == 2u || i == 4u || i == 5u);
    return vec2<f32>(x, y);
}

@vertex
fn vs_particle(@builtin(vertex_index) index: u32, p: ParticleIn) -> ParticleOut {
    let c = corner(index);
    let cs = cos(p.angle);
    let sn = sin(p.angle);
    let r = vec2<f32>(c.x * cs - c.y * sn, c.x * sn + c.y * cs);
    // Camera-facing: the view's right and up (rows of the view matrix).
    let cam_right = vec3<f32>(view.view[0].x, view.view[1].x, view.view[2].x);
    let cam_up = vec3<f32>(view.view[0].y, view.view[1].y, view.view[2].y);
    // Fixed: the particle's normal, up toward the world's up (or +z where the normal is ±y).
    let n = safe_normalise(p.normal);
    let vertical = step(0.999, abs(n.y));
    let reference = mix(vec3<f32>(0.0, 1.0, 0.0), vec3<f32>(0.0, 0.0, 1.0), vertical);
    let fixed_up = safe_normalise(reference - n * dot(n, reference));
    let fixed_right = cross(fixed_up, n);
    let fixed = draw.params.x;
    let right = mix(cam_right, fixed_right, fixed);
    let up = mix(cam_up, fixed_up, fixed);
    let world = p.position + (right * r.x + up * r.y) * p.size;
    var out: ParticleOut;
    out.clip = view.view_proj * vec4<f32>(world, 1.0);
    out.uv = vec2<f32>(c.x + 0.5, 0.5 - c.y);
    out.colour = p.colour;
    out.world = world;
    // Fixed particles (moss) are lit by the sun on both sides; camera-facing ones glow as given.
    let lit_fixed = view.ambient.rgb + view.sun_colour.rgb * abs(dot(n, view.sun_dir.xyz));
    out.light = mix(vec3<f32>(1.0), lit_fixed, fixed);
    return out;
}

fn sprite_colour(in: ParticleOut) -> vec4<f32> {
    let texel = textureSample(sprite, repeat_sampler, in.uv);
    let r = length(in.uv - vec2<f32>(0.5)) * 2.0;
    let dot_alpha = 1.0 - smoothstep(0.2, 1.0, r);
    let has = draw.params.y;
    let rgb = in.colour.rgb * mix(vec3<f32>(1.0), texel.rgb, has) * in.light;
    return vec4<f32>(rgb, in.colour.a * mix(dot_alpha, texel.a, has));
}

@fragment
fn fs_alpha(in: ParticleOut) -> @location(0) vec4<f32> {
    let c = sprite_colour(in);
    return vec4<f32>(fogged(c.rgb, in.world), c.a);
}

@fragment
fn fs_additive(in: ParticleOut) -> @location(0) vec4<f32> {
    let c = sprite_colour(in);
    return vec4<f32>(c.rgb * fog_transmittance(in.world), c.a);
}
