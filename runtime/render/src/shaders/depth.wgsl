// The depth pre-pass (S10): every opaque mesh's depth, before any expensive shading runs. The
// shading pass then draws with depth writes off and `LessEqual`, so each pixel is shaded once.
// Its vertex stage is `vs_mesh` itself (mesh.wgsl), not a slimmer copy: `@invariant` alone did
// not keep lavapipe's two compilations of the clip position identical, and where they differed
// by a hair at a silhouette the shading pass missed pixels the pre-pass had covered (holes in
// the clear colour along ridges).
#include "common.wgsl"
#include "mesh.wgsl"

@fragment
fn fs_depth() {
}
