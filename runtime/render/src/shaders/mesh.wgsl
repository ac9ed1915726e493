// The vertex stage of every mesh: static meshes (object → world by the draw's model matrix) and
// moving ones (already in world space, drawn with the identity). The clip position is
// `@invariant` and computed by the one function below in the depth pre-pass and in the shading
// pass, so the shading pass's `LessEqual` test passes exactly where the pre-pass wrote (S10).

@group(1) @binding(0) var<uniform> draw: Draw;

struct MeshOut {
    @invariant @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    // Object space: the terrain's altitude and the cave's moisture volume are read there.
    @location(1) object: vec3<f32>,
    @location(2) normal: vec3<f32>,
};

// What a cutout's fragment writes: its colour, and the samples it covers (`coverage`).
struct CutoutOut {
    @location(0) colour: vec4<f32>,
    @builtin(sample_mask) mask: u32,
};

fn world_of(position: vec3<f32>) -> vec4<f32> {
    return draw.model * vec4<f32>(position, 1.0);
}

@vertex
fn vs_mesh(@location(0) position: vec3<f32>, @location(1) normal: vec3<f32>) -> MeshOut {
    var out: MeshOut;
    let world = world_of(position);
    out.clip = view.view_proj * world;
    out.world = world.xyz;
    out.object = position;
    out.normal = (draw.normal * vec4<f32>(normal, 0.0)).xyz;
    return out;
}
