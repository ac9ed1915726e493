// One textured surface applied triplanar (S1, thesis §3.8.1, eq. 3.7) with its normal map
// (renderer `SurfaceUniform`). Every texture is always bound — a 1 × 1 white albedo or a flat
// normal map without one — and the flags mix it in, so there is no branch.

struct Surface {
    // Linear RGB and opacity; multiplies the albedo texture.
    colour: vec4<f32>,
    // x: repeats per world unit; y: bump strength; z: specular strength; w: blend exponent k.
    params: vec4<f32>,
    // x: 1 with an albedo texture; y: 1 with a normal map.
    flags: vec4<f32>,
};

// Eq. 3.7's weights |n|^k / Σ|n|^k (k = 1 is the thesis's formula; larger k narrows the seams).
fn triplanar_weights(n: vec3<f32>, k: f32) -> vec3<f32> {
    let w = pow(abs(n), vec3<f32>(max(k, 1e-3)));
    return w / max(w.x + w.y + w.z, 1e-6);
}

// The albedo: the texture projected along x (onto zy), y (xz) and z (xy), blended by `w`.
fn surface_albedo(s: Surface, tex: texture_2d<f32>, p: vec3<f32>, w: vec3<f32>) -> vec3<f32> {
    let q = p * s.params.x;
    let tx = textureSample(tex, repeat_sampler, q.zy).rgb;
    let ty = textureSample(tex, repeat_sampler, q.xz).rgb;
    let tz = textureSample(tex, repeat_sampler, q.xy).rgb;
    let texture = w.x * tx + w.y * ty + w.z * tz;
    return s.colour.rgb * mix(vec3<f32>(1.0), texture, s.flags.x);
}

// The albedo texture's opacity, blended like the albedo (1 without a texture): what a cutout
// keeps (`coverage`).
fn surface_alpha(s: Surface, tex: texture_2d<f32>, p: vec3<f32>, w: vec3<f32>) -> f32 {
    let q = p * s.params.x;
    let ax = textureSample(tex, repeat_sampler, q.zy).a;
    let ay = textureSample(tex, repeat_sampler, q.xz).a;
    let az = textureSample(tex, repeat_sampler, q.xy).a;
    return mix(1.0, w.x * ax + w.y * ay + w.z * az, s.flags.x);
}

// The normal bent by the normal map in each projection ("whiteout" blending of the three
// tangent-space normals with the surface normal), `n` unit and facing the viewer.
fn surface_normal(s: Surface, tex: texture_2d<f32>, p: vec3<f32>, n: vec3<f32>, w: vec3<f32>) -> vec3<f32> {
    let q = p * s.params.x;
    let bump = s.params.y * s.flags.y;
    let ax = (textureSample(tex, repeat_sampler, q.zy).xyz * 2.0 - 1.0) * vec3<f32>(bump, bump, 1.0);
    let ay = (textureSample(tex, repeat_sampler, q.xz).xyz * 2.0 - 1.0) * vec3<f32>(bump, bump, 1.0);
    let az = (textureSample(tex, repeat_sampler, q.xy).xyz * 2.0 - 1.0) * vec3<f32>(bump, bump, 1.0);
    // Each projection's tangent normal, added to the surface normal's matching components, with
    // the sign of the axis the surface faces (so both sides of the object bend the same way).
    let sx = vec3<f32>(ax.xy + n.zy, abs(ax.z) * n.x);
    let sy = vec3<f32>(ay.xy + n.xz, abs(ay.z) * n.y);
    let sz = vec3<f32>(az.xy + n.xy, abs(az.z) * n.z);
    return safe_normalise(sx.zyx * w.x + sy.xzy * w.y + sz.xyz * w.z);
}
