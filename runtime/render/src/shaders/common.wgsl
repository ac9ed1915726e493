// Shared by every shader: the per-view and per-draw uniforms, the samplers, and the light and fog
// of the scene. Everything is in linear light; the target's sRGB format (or a float format)
// encodes once at the end. Branch-free (S10): choices are `mix`/`select`/`step` of flags that
// the CPU sets, never `if`.

// One view: the main camera or one face of a capture (renderer.rs `ViewUniform`).
struct View {
    view_proj: mat4x4<f32>,
    inv_view_proj: mat4x4<f32>,
    // World → view; its rows are the camera's right, up and back axes.
    view: mat4x4<f32>,
    // xyz: the eye; w: +1, or −1 for a mirrored view (capture faces), to keep two-sided lighting.
    camera: vec4<f32>,
    // xyz: unit vector toward the sun.
    sun_dir: vec4<f32>,
    sun_colour: vec4<f32>,
    ambient: vec4<f32>,
    // rgb: fog colour; w: density at the base height (per world unit).
    fog_colour: vec4<f32>,
    // x: falloff per unit of height; y: base height; z: distance the sky is fogged at (far).
    fog: vec4<f32>,
    // rgb: behind everything without a sky; w: 1 with a sky cube.
    background: vec4<f32>,
    // x, y: target size in pixels; z: fade opacity; w: samples per pixel (MSAA, 1 without).
    screen: vec4<f32>,
};

// One draw (renderer.rs `DrawUniform`).
struct Draw {
    model: mat4x4<f32>,
    // Inverse transpose of the model's 3 × 3 part, for normals.
    normal: mat4x4<f32>,
    // x: caustics phase; y: ripple phase (through the third axis of the animated textures).
    phase: vec4<f32>,
    // Per kind: particles x = 1 for fixed facing, y = 1 with a sprite; lines rgb = colour.
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var repeat_sampler: sampler;
@group(0) @binding(2) var clamp_sampler: sampler;

// `v / |v|`, or 0 for a zero vector (never NaN).
fn safe_normalise(v: vec3<f32>) -> vec3<f32> {
    return v * inverseSqrt(max(dot(v, v), 1e-20));
}

// The optical depth of exponential height fog along the segment from `eye` in unit direction
// `dir` for `dist` units: ∫₀ᴸ density·exp(−falloff·(y(s) − base)) ds with y(s) = eye.y + s·dir.y,
// which is density·exp(−falloff·(eye.y − base)) · L · (1 − e^(−k))/k for k = falloff·dir.y·L
// (→ L as k → 0, taken from the series 1 − k/2 near 0).
fn fog_depth(eye: vec3<f32>, dir: vec3<f32>, dist: f32) -> f32 {
    let density = view.fog_colour.w;
    let falloff = view.fog.x;
    let k = clamp(falloff * dir.y * dist, -80.0, 80.0);
    let start = density * exp(clamp(-falloff * (eye.y - view.fog.y), -80.0, 80.0));
    let small = abs(k) < 1e-3;
    let ratio = select((1.0 - exp(-k)) / select(k, 1.0, small), 1.0 - 0.5 * k, small);
    return start * dist * ratio;
}

// `colour` seen through the fog between the eye and `world`.
fn fogged(colour: vec3<f32>, world: vec3<f32>) -> vec3<f32> {
    let to = world - view.camera.xyz;
    let dist = length(to);
    let t = exp(-fog_depth(view.camera.xyz, to / max(dist, 1e-12), dist));
    return mix(view.fog_colour.rgb, colour, t);
}

// How much of something at `world` the fog lets through (for additive light).
fn fog_transmittance(world: vec3<f32>) -> f32 {
    let to = world - view.camera.xyz;
    let dist = length(to);
    return exp(-fog_depth(view.camera.xyz, to / max(dist, 1e-12), dist));
}

// One directional light plus ambient, with a Blinn–Phong highlight of `specular` strength.
fn lit(albedo: vec3<f32>, n: vec3<f32>, world: vec3<f32>, specular: f32) -> vec3<f32> {
    let l = view.sun_dir.xyz;
    let v = safe_normalise(view.camera.xyz - world);
    let diffuse = max(dot(n, l), 0.0);
    let h = safe_normalise(l + v);
    let highlight = specular * pow(max(dot(n, h), 0.0), 32.0) * step(0.0, dot(n, l));
    return albedo * (view.ambient.rgb + view.sun_colour.rgb * diffuse)
        + view.sun_colour.rgb * highlight;
}

// The samples of a pixel that a cutout covers at opacity `alpha`: none below ½ without MSAA,
// else the first round(alpha·n) of its n samples (a fixed pattern, so the depth and colour of one
// draw always agree and the resolve turns thin, mip-averaged threads into partial coverage). As a
// fragment's `sample_mask` output it drops the holes without a branch or `discard`.
fn coverage(alpha: f32) -> u32 {
    let n = clamp(view.screen.w, 1.0, 16.0);
    let k = u32(clamp(floor(alpha * n + 0.5), 0.0, n));
    return (1u << k) - 1u;
}

// The interpolated normal turned toward the viewer's side of the triangle (two-sided surfaces:
// open terrain, caves seen from inside), in a mirrored view as well.
fn facing_normal(n: vec3<f32>, front: bool) -> vec3<f32> {
    return safe_normalise(n) * select(-1.0, 1.0, front) * view.camera.w;
}
