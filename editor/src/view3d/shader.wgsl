// The 3D viewer's shading: one directional light plus ambient, the albedo either a plain colour or
// a texture applied triplanar (SPEC S1, thesis §3.8.1, eq. 3.7), and a flat colour for the
// wireframe's lines. Branch-free (S10): the texture is always bound (1 × 1 white without one) and
// `params.z` mixes between the plain colour and the texture.
//
// Colours are computed in linear light and written sRGB-encoded: the target is `Rgba8Unorm`
// because egui samples its textures as gamma-encoded values.

struct Uniforms {
    view_proj: mat4x4<f32>,
    // xyz: unit vector toward the light; w: ambient fraction.
    light: vec4<f32>,
    // rgb: linear albedo without a texture.
    base_colour: vec4<f32>,
    // rgb: linear colour of the wireframe.
    line_colour: vec4<f32>,
    // x: texture repeats per world unit; y: blend sharpness k; z: 1 with a texture, else 0.
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> u: Uniforms;
@group(0) @binding(1) var albedo_tex: texture_2d<f32>;
@group(0) @binding(2) var albedo_sampler: sampler;

struct MeshOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

@vertex
fn vs_mesh(@location(0) position: vec3<f32>, @location(1) normal: vec3<f32>) -> MeshOut {
    var out: MeshOut;
    out.clip = u.view_proj * vec4<f32>(position, 1.0);
    out.world = position;
    out.normal = normal;
    return out;
}

// Eq. 3.7: C = (|a|^k·Tx(y,z) + |b|^k·Ty(x,z) + |c|^k·Tz(x,y)) / (|a|^k + |b|^k + |c|^k) for the
// normal (a, b, c); k = 1 is the thesis' formula, larger k narrows the seams between projections.
fn triplanar(p: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    let w = pow(abs(n), vec3<f32>(u.params.y));
    let s = u.params.x;
    let tx = textureSample(albedo_tex, albedo_sampler, p.yz * s).rgb;
    let ty = textureSample(albedo_tex, albedo_sampler, p.xz * s).rgb;
    let tz = textureSample(albedo_tex, albedo_sampler, p.xy * s).rgb;
    return (w.x * tx + w.y * ty + w.z * tz) / max(w.x + w.y + w.z, 1e-6);
}

fn srgb_from_linear(c: vec3<f32>) -> vec3<f32> {
    let c1 = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    let lo = c1 * 12.92;
    let hi = 1.055 * pow(c1, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(hi, lo, c1 <= vec3<f32>(0.0031308));
}

@fragment
fn fs_mesh(in: MeshOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    // Two-sided: open meshes show their inside lit as well. A zero normal stays finite.
    let n0 = in.normal * inverseSqrt(max(dot(in.normal, in.normal), 1e-20));
    let n = select(-n0, n0, front);
    let albedo = mix(u.base_colour.rgb, triplanar(in.world, n), u.params.z);
    let diffuse = max(dot(n, u.light.xyz), 0.0);
    let lit = albedo * (u.light.w + (1.0 - u.light.w) * diffuse);
    return vec4<f32>(srgb_from_linear(lit), 1.0);
}

@vertex
fn vs_line(@location(0) position: vec3<f32>, @location(1) normal: vec3<f32>) -> @builtin(position) vec4<f32> {
    return u.view_proj * vec4<f32>(position, 1.0);
}

@fragment
fn fs_line() -> @location(0) vec4<f32> {
    return vec4<f32>(srgb_from_linear(u.line_colour.rgb), 1.0);
}
