//! Geometry (SPEC G1–G8, thesis §3.6, §3.14, §4.2.3): volumes and the operators that turn them
//! and height maps into meshes, in the same operator list as the textures, so one program can
//! make both.
//!
//! - `volume.rs`: threshold, the cave's radial falloff, the tunnel's painted tube (G1, G8).
//! - `mc.rs`, `mt.rs`, `tables.rs`: marching cubes and marching tetrahedra case tables, both
//!   generated at compile time (G2, G3).
//! - `extract.rs`: the one cell loop both tables run through — sign bit words to skip empty
//!   cells, edge interpolation (G4), welding by edge-index arrays (G5), gradient normals (G6),
//!   z slabs on any number of threads; `weld.rs` joins the slabs.
//! - `normals.rs`: the face, average and area-weighted normal modes (G6).
//! - `terrain.rs`: height map to grid mesh (G7).
//!
//! Conventions, stated once: inside is density ≥ T; mesh positions are sample coordinates divided
//! by the source's largest axis (so the volume spans [0, 1) on that axis); triangles wind
//! counter-clockwise seen from outside and normals point out of the solid; volume cells do not
//! wrap (a solid touching the boundary gives an open mesh) while gradients do (eq. 3.6). A mesh's
//! static type is a bound — cells × the table's most triangles per cell, clamped to
//! [`crate::Limits::max_triangles`] — and a mesh that would exceed it stops with
//! [`crate::ExecErrorKind::TooManyTriangles`].

mod batch;
mod bits;
mod extract;
mod mc;
mod mt;
mod normals;
mod tables;
mod terrain;
mod volume;
mod weld;

use alloc::borrow::Cow;
use alloc::vec::Vec;

use crate::exec::{ExecError, ExecErrorKind};
use crate::field::{Field, Value, ValueType};

use super::def::{InferCtx, Inferred, OpCtx, Params, TypeError, oom};

pub use extract::{Extract, extract};
pub use mc::MC;
pub use mt::MT;
pub use normals::NormalMode;
pub use tables::Scheme;
pub use terrain::terrain;
pub use volume::{falloff, noise_1d, threshold, tunnel, tunnel_curve};

/// Bit `d − 1` set: `d` dimensions allowed.
const ONLY_2D: u8 = 0b010;
const ONLY_3D: u8 = 0b100;

/// The neighbours of index `i` on an axis of `n` samples, with wrap: `(i − 1, i + 1) mod n`.
#[inline(always)]
fn around(i: usize, n: usize) -> (usize, usize) {
    (
        if i == 0 { n - 1 } else { i - 1 },
        if i + 1 == n { 0 } else { i + 1 },
    )
}

fn require_dims(ty: &ValueType, allowed: u8) -> Result<(), TypeError> {
    let found = ty.shape.dims;
    if allowed >> (found.saturating_sub(1)) & 1 == 1 {
        Ok(())
    } else {
        Err(TypeError::Dims {
            input: 0,
            allowed,
            found,
        })
    }
}

/// Volume operators keep their input's type. Work 12 per sample: the falloff's `powf` (the
/// threshold is far cheaper; both share this bound).
pub fn infer_volume(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    Ok(Inferred::new(ctx.input(0)?, 12))
}

pub fn infer_tunnel(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let t = ctx.input(0)?;
    require_dims(&t, ONLY_3D)?;
    // Per sample: the points of a few curves near its row.
    let count = ctx.params.get(1).copied().unwrap_or(1.0);
    let radius = ctx.params.get(2).copied().unwrap_or(0.0);
    let depth = t.shape.depth();
    let mut inferred = Inferred::new(t, 16 * (count as u64).max(1));
    inferred.scratch_bytes = volume::tunnel_scratch(count as u32, radius, depth);
    Ok(inferred)
}

/// Threshold (G1): every colour channel becomes `v ≥ T ? 1 : 0`; alpha is kept.
pub fn run_threshold(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let level = Params::new(ctx.params).f32();
    let mut f = ctx.take_field(0)?;
    threshold(&mut f, level, &ctx.par)?;
    Ok(ctx.wrap(f))
}

/// Radial falloff (G8, the cave of §4.2.3): `v·k(r)` with `r` the distance from the field's centre
/// in normalised coordinates (½ at a face's middle), `k = 1` for `r ≤ inner`, `0` for
/// `r ≥ outer`, `(1 − (r − inner)/(outer − inner))^exponent` between — the volume closes, so the
/// cave's walls have no holes.
pub fn run_falloff(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let mut p = Params::new(ctx.params);
    let (inner, outer, exponent) = (p.f32(), p.f32(), p.f32());
    let mut f = ctx.take_field(0)?;
    falloff(&mut f, inner, outer, exponent, &ctx.par)?;
    Ok(ctx.wrap(f))
}

/// Tunnel (G8, §4.2.3): `v ± max(0, 1 − dist/radius)`, the distance to the nearest of `count`
/// lightning-like curves from corner (0, 0, 0) to corner (1, 1, 1), each turned about the
/// diagonal and pushed off it by two 1D noises (see `volume.rs`); *paint* adds, *carve* subtracts.
pub fn run_tunnel(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let mut p = Params::new(ctx.params);
    let (seed, count, radius, wiggle, frequency) = (p.u32(), p.u32(), p.f32(), p.f32(), p.f32());
    let carve = p.u32() == 0;
    let mut f = ctx.take_field(0)?;
    tunnel(
        &mut f, seed, count, radius, wiggle, frequency, carve, &ctx.par,
    )?;
    Ok(ctx.wrap(f))
}

/// The mesh bound of a surface extracted from a `size` volume with `scheme`.
fn surface_bound(
    size: [u32; 3],
    scheme: &Scheme,
    mode: NormalMode,
    max_triangles: u32,
) -> ValueType {
    let [w, h, d] = size.map(u64::from);
    let cells = w.saturating_sub(1) * h.saturating_sub(1) * d.saturating_sub(1);
    let tris = cells
        .saturating_mul(u64::from(scheme.max_triangles))
        .min(u64::from(max_triangles));
    // Welded: one vertex per crossing edge, each edge owned by one sample; and never more than
    // three per triangle (every vertex is on some triangle of a cell that has its edge).
    let edges = (scheme.in_layer.len() + scheme.cross.len()) as u64 * w * h * d;
    let verts = if mode == NormalMode::Face {
        3 * tris
    } else {
        edges.min(3 * tris)
    };
    ValueType::mesh(tris as u32, verts.min(u64::from(u32::MAX)) as u32)
}

/// Bytes that replacing a mesh's normals by `mode` needs besides the mesh of type `ty`: for face
/// normals the welded mesh `welded` (of at most `welded_vertices`) lives on while its unwelded
/// copy (`ty`) is built; the smooth modes sum into one vector per vertex.
fn normals_scratch(mode: NormalMode, ty: &ValueType, welded: ValueType) -> u64 {
    match mode {
        NormalMode::Face => welded.bytes().unwrap_or(u64::MAX),
        NormalMode::Average | NormalMode::Area => 12 * u64::from(ty.max_vertices()),
        NormalMode::Gradient => 0,
    }
}

fn infer_surface(ctx: &InferCtx<'_>, scheme: &Scheme) -> Result<Inferred, TypeError> {
    let t = ctx.input(0)?;
    require_dims(&t, ONLY_3D)?;
    let mode = NormalMode::from_lane(ctx.params.get(2).copied().unwrap_or(3.0));
    let ty = surface_bound(t.shape.size, scheme, mode, ctx.max_triangles);
    let voxels = t.shape.samples().ok_or(TypeError::Overflow)?;
    // Fuel: a mesh counts as one sample, so its work is the whole grid's: the scan of every
    // voxel, and each triangle the bound allows (an operator stops at the bound), its vertices and
    // normals (measured by the `fuel` bench on white noise, where every cell holds surface).
    let per_triangle = if scheme.max_triangles > 5 { 24 } else { 16 };
    let work = voxels
        .saturating_mul(8)
        .saturating_add(u64::from(ty.max_triangles()).saturating_mul(per_triangle));
    let mut inferred = Inferred::new(ty, work);
    // The sign words (a bit per sample), a few words per slab, a grey copy of a colour volume,
    // and each thread's vertex-index arrays (pass 2) or extra layer of sign words (pass 1).
    let [w, h, d] = t.shape.size.map(u64::from);
    let signs = w.div_ceil(64) * 8 * h * d;
    let slabs = 96 * d.div_ceil(weld::SLAB as u64);
    let arrays = (2 * scheme.in_layer.len() + scheme.cross.len()) as u64;
    let offsets = 8 * scheme.tri_edges.len() as u64;
    let ids = (arrays * w * h * 4 + offsets).max(w.div_ceil(64) * 8 * h);
    let grey = if t.shape.channels > 1 { voxels * 4 } else { 0 };
    let welded = surface_bound(
        t.shape.size,
        scheme,
        NormalMode::Gradient,
        ctx.max_triangles,
    );
    let normals = normals_scratch(mode, &ty, welded);
    // The index arrays are freed before the normals are replaced.
    inferred.scratch_bytes = signs + slabs + grey + ids.max(normals);
    inferred.scratch_per_thread = ids;
    Ok(inferred)
}

pub fn infer_mc(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    infer_surface(ctx, &MC)
}

pub fn infer_mt(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    infer_surface(ctx, &MT)
}

/// Channel 0 of a one-channel field as it is, otherwise the grey (luma) of each sample.
fn grey(field: &Field) -> Result<Cow<'_, [f32]>, ExecError> {
    let ch = usize::from(field.shape().channels);
    if ch == 1 {
        return Ok(Cow::Borrowed(field.data()));
    }
    let n = field.data().len() / ch;
    let mut out = Vec::new();
    out.try_reserve_exact(n).map_err(|_| oom())?;
    out.extend((0..n).map(|i| field.grey_at(i * ch)));
    Ok(Cow::Owned(out))
}

fn run_surface(ctx: &mut OpCtx<'_>, scheme: &'static Scheme) -> Result<Value, ExecError> {
    let mut p = Params::new(ctx.params);
    let level = p.f32();
    let smooth = p.u32() == 1;
    let mode = NormalMode::from_lane(p.f32());
    let field = ctx.field(0);
    let density = grey(field)?;
    let job = Extract {
        density: &density,
        size: field.shape().size.map(|n| n as usize),
        threshold: level,
        smooth,
        scheme,
        max_triangles: ctx.out.max_triangles(),
        // Face normals unweld to three vertices per triangle, within the triangle bound.
        max_vertices: u32::MAX,
    };
    let mut mesh = extract(&job, &ctx.par)?;
    normals::apply(&mut mesh, mode)?;
    if mesh.vertex_count() > ctx.out.max_vertices() as usize {
        return Err(ExecError {
            offset: 0,
            kind: ExecErrorKind::TooManyTriangles,
        });
    }
    Ok(Value::Mesh(mesh))
}

/// Marching cubes (G2, §3.6.2): the iso-surface `density = T` of a 3D volume (grey), from the
/// crack-free table of `mc.rs`; vertices at `(1 − t)·Sa + t·Sb`, `t = (T − Ha)/(Hb − Ha)`, or
/// edge midpoints without smoothing (G4); welded (G5); normals per the `normals` mode (G6).
pub fn run_mc(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    run_surface(ctx, &MC)
}

/// Marching tetrahedra (G3, §3.6.3): as marching cubes, with each cube cut into six tetrahedra
/// around its main diagonal (16 cases each, at most 2 triangles; no ambiguous cases).
pub fn run_mt(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    run_surface(ctx, &MT)
}

pub fn infer_terrain(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let t = ctx.input(0)?;
    require_dims(&t, ONLY_2D)?;
    let (w, h) = (u64::from(t.shape.width()), u64::from(t.shape.height()));
    let tris = terrain::triangle_count(w, h).min(u64::from(ctx.max_triangles));
    let mode = NormalMode::from_lane(ctx.params.get(1).copied().unwrap_or(3.0));
    let verts = if mode == NormalMode::Face {
        3 * tris
    } else {
        w * h
    };
    let ty = ValueType::mesh(tris as u32, verts.min(u64::from(u32::MAX)) as u32);
    // Per sample: a vertex and two triangles; unwelding for face normals costs four times that.
    let per_sample = if mode == NormalMode::Face { 64 } else { 16 };
    let mut inferred = Inferred::new(ty, w * h * per_sample);
    let welded = ValueType::mesh(tris as u32, (w * h).min(u64::from(u32::MAX)) as u32);
    inferred.scratch_bytes = normals_scratch(mode, &ty, welded);
    Ok(inferred)
}

/// Terrain (G7, §3.14): a `w × h` height map (grey) becomes a grid of `2·(w − 1)·(h − 1)`
/// triangles, vertex `(i/n, scale·H(i, j), j/n)` with `n = max(w, h)`, UV `(i/w, j/h)`; normals
/// per the `normals` mode, the gradient one from central differences of the map with wrap.
pub fn run_terrain(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let mut p = Params::new(ctx.params);
    let (scale, mode) = (p.f32(), NormalMode::from_lane(p.f32()));
    let map = ctx.field(0);
    let s = map.shape();
    let tris = terrain::triangle_count(u64::from(s.width()), u64::from(s.height()));
    if tris > u64::from(ctx.out.max_triangles()) {
        return Err(ExecError {
            offset: 0,
            kind: ExecErrorKind::TooManyTriangles,
        });
    }
    Ok(Value::Mesh(terrain(map, scale, mode, &ctx.par)?))
}
