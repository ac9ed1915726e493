//! Geometry operators end to end (SPEC G1–G8, S5): meshes from analytic volumes, checked against
//! what the shapes must be — watertight, the right topology, the right area and volume, outward
//! normals — and against a plain reference extractor, bit for bit, on any thread count.
//!
//! `GEOMETRY_PNG=1` also writes pictures of the meshes (normals as colours, a software z-buffer)
//! to `/tmp/grotto-geometry/` for people to look at (`geometry/pictures.rs`).

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test code; a failure is a test failure

mod common;
#[path = "geometry/pictures.rs"]
mod pictures;

use std::collections::{BTreeMap, HashMap};
use std::f32::consts::PI;
use std::sync::Arc;

use grotto_runtime::encode::ParamValue;
use grotto_runtime::field::Mesh;
use grotto_runtime::ops::{MC, MT, Scheme, TypeError};
use grotto_runtime::rng::{hash3, unit_f32};
use grotto_runtime::sample::Sampler;
use grotto_runtime::{
    Encoder, ExecErrorKind, Executor, Field, Limits, Program, RunOpError, Shape, Value,
};

use common::op;

// --- Volumes ------------------------------------------------------------------------------------

/// A 1-channel volume from a function of sample coordinates.
fn volume(size: [u32; 3], f: impl Fn(f32, f32, f32) -> f32) -> Field {
    let [w, h, d] = size;
    let mut data = Vec::with_capacity((w * h * d) as usize);
    for z in 0..d {
        for y in 0..h {
            for x in 0..w {
                data.push(f(x as f32, y as f32, z as f32));
            }
        }
    }
    Field::from_vec(Shape::new(3, size, 1), data).unwrap()
}

/// Density 0.5 at signed distance 0, rising inward one unit per 8 samples, clamped to [0, 1].
fn density(signed_distance: f32) -> f32 {
    (0.5 - signed_distance / 8.0).clamp(0.0, 1.0)
}

fn sphere(n: u32, c: [f32; 3], r: f32) -> Field {
    volume([n, n, n], |x, y, z| {
        density(((x - c[0]).powi(2) + (y - c[1]).powi(2) + (z - c[2]).powi(2)).sqrt() - r)
    })
}

fn torus(n: u32, big: f32, small: f32) -> Field {
    let c = n as f32 / 2.0 - 0.3;
    volume([n, n, n], |x, y, z| {
        let (x, y, z) = (x - c, y - c, z - c);
        let q = (x * x + y * y).sqrt() - big;
        density((q * q + z * z).sqrt() - small)
    })
}

fn two_spheres(n: u32) -> Field {
    let a = [n as f32 * 0.3, n as f32 * 0.5, n as f32 * 0.4375];
    let b = [n as f32 * 0.7, n as f32 * 0.4375, n as f32 * 0.55];
    let r = n as f32 * 0.15;
    volume([n, n, n], |x, y, z| {
        let d = |c: [f32; 3]| ((x - c[0]).powi(2) + (y - c[1]).powi(2) + (z - c[2]).powi(2)).sqrt();
        density((d(a) - r).min(d(b) - r))
    })
}

/// Smooth value noise from R1's hash (trilinear, smoothstep, two octaves), in [0, 1).
fn value_noise(seed: u32, x: f32, y: f32, z: f32, cell: f32) -> f32 {
    let octave = |s: u32, cell: f32| {
        let (u, v, w) = (x / cell, y / cell, z / cell);
        let (i, j, k) = (u.floor(), v.floor(), w.floor());
        let s3 = |t: f32| t * t * (3.0 - 2.0 * t);
        let (fu, fv, fw) = (s3(u - i), s3(v - j), s3(w - k));
        let h = |a: f32, b: f32, c: f32| {
            unit_f32(hash3(
                s,
                (i + a) as i32 as u32,
                (j + b) as i32 as u32,
                (k + c) as i32 as u32,
            ))
        };
        let l = |a: f32, b: f32, t: f32| a + (b - a) * t;
        l(
            l(
                l(h(0., 0., 0.), h(1., 0., 0.), fu),
                l(h(0., 1., 0.), h(1., 1., 0.), fu),
                fv,
            ),
            l(
                l(h(0., 0., 1.), h(1., 0., 1.), fu),
                l(h(0., 1., 1.), h(1., 1., 1.), fu),
                fv,
            ),
            fw,
        )
    };
    (2.0 * octave(seed, cell) + octave(seed + 1, cell / 2.0)) / 3.0
}

/// Noise that fades to 0 toward the boundary, so its surface is closed (the cave's recipe).
fn noise_blob(size: [u32; 3], seed: u32) -> Field {
    let c = size.map(|n| n as f32 / 2.0);
    let r = c[0].min(c[1]).min(c[2]);
    volume(size, |x, y, z| {
        let d =
            (((x - c[0]) / r).powi(2) + ((y - c[1]) / r).powi(2) + ((z - c[2]) / r).powi(2)).sqrt();
        let k = (1.0 - (d - 0.5) / 0.4).clamp(0.0, 1.0);
        value_noise(seed, x, y, z, 6.0) * k + 0.3 * k
    })
}

// --- Running operators --------------------------------------------------------------------------

/// Normals modes, by their enum index.
const FACE: f32 = 0.0;
const AVERAGE: f32 = 1.0;
const AREA: f32 = 2.0;
const GRADIENT: f32 = 3.0;

fn surface_with(
    name: &str,
    field: &Field,
    threshold: f32,
    smooth: bool,
    normals: f32,
    threads: usize,
) -> Result<Mesh, RunOpError> {
    let params = [
        ParamValue::Num(threshold),
        ParamValue::Num(if smooth { 1.0 } else { 0.0 }),
        ParamValue::Num(normals),
    ];
    let out = Executor::with_threads(threads).run_op(
        op(name),
        &params,
        None,
        vec![Some(Arc::new(Value::Field(field.clone())))],
    )?;
    match out {
        Value::Mesh(m) => Ok(m),
        _ => panic!("{name} returned no mesh"),
    }
}

fn surface(name: &str, field: &Field) -> Mesh {
    surface_with(name, field, 0.5, true, GRADIENT, 1).unwrap()
}

const SURFACES: [&str; 2] = ["marching_cubes", "marching_tetrahedra"];

// --- Mesh measures ------------------------------------------------------------------------------

fn sub(a: [f32; 3], b: [f32; 3]) -> [f64; 3] {
    [
        (a[0] - b[0]) as f64,
        (a[1] - b[1]) as f64,
        (a[2] - b[2]) as f64,
    ]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn len(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// The angle between two vectors (well conditioned near 0, unlike `acos` of the dot product).
fn angle(a: [f64; 3], b: [f64; 3]) -> f64 {
    len(cross(a, b)).atan2(dot(a, b))
}

fn tri(m: &Mesh, t: usize) -> [[f32; 3]; 3] {
    [0, 1, 2].map(|k| m.positions[m.indices[3 * t + k] as usize])
}

fn area(m: &Mesh) -> f64 {
    (0..m.triangle_count())
        .map(|t| {
            let p = tri(m, t);
            len(cross(sub(p[1], p[0]), sub(p[2], p[0]))) / 2.0
        })
        .sum()
}

/// Signed enclosed volume (positive when triangles wind counter-clockwise seen from outside).
fn enclosed_volume(m: &Mesh) -> f64 {
    (0..m.triangle_count())
        .map(|t| {
            let p = tri(m, t).map(|q| q.map(f64::from));
            dot(p[0], cross(p[1], p[2])) / 6.0
        })
        .sum()
}

/// Directed edges and how often each occurs.
fn directed_edges(m: &Mesh) -> HashMap<(u32, u32), u32> {
    let mut edges = HashMap::new();
    for t in m.indices.chunks_exact(3) {
        for k in 0..3 {
            *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
        }
    }
    edges
}

/// Watertight and consistently oriented: every edge is used once in each direction (so shared by
/// exactly two triangles, which agree on the winding); no degenerate triangle; no NaN; unit normals.
fn assert_watertight(m: &Mesh, what: &str) {
    assert!(m.triangle_count() > 0, "{what}: empty");
    assert_eq!(m.normals.len(), m.positions.len());
    for (k, (p, n)) in m.positions.iter().zip(&m.normals).enumerate() {
        assert!(
            p.iter().chain(n).all(|v| v.is_finite()),
            "{what}: vertex {k} not finite"
        );
        let l = len(n.map(f64::from));
        assert!((l - 1.0).abs() < 1e-5, "{what}: normal {k} has length {l}");
    }
    for t in 0..m.triangle_count() {
        let i = &m.indices[3 * t..3 * t + 3];
        assert!(
            i[0] != i[1] && i[1] != i[2] && i[0] != i[2],
            "{what}: triangle {t} repeats a vertex"
        );
        assert!(i.iter().all(|&v| (v as usize) < m.positions.len()));
        let p = tri(m, t);
        assert!(
            len(cross(sub(p[1], p[0]), sub(p[2], p[0]))) > 0.0,
            "{what}: triangle {t} has no area"
        );
    }
    let edges = directed_edges(m);
    for (&(a, b), &n) in &edges {
        assert_eq!(
            n, 1,
            "{what}: edge {a}->{b} used {n} times in one direction"
        );
        assert_eq!(
            edges.get(&(b, a)),
            Some(&1),
            "{what}: edge {a}-{b} is a border"
        );
    }
    // Every vertex is used.
    let mut used = vec![false; m.positions.len()];
    for &i in &m.indices {
        used[i as usize] = true;
    }
    assert!(used.iter().all(|&u| u), "{what}: unused vertices");
}

fn euler(m: &Mesh) -> i64 {
    let undirected: std::collections::HashSet<(u32, u32)> = directed_edges(m)
        .keys()
        .map(|&(a, b)| (a.min(b), a.max(b)))
        .collect();
    let e = undirected.len() as i64;
    m.positions.len() as i64 - e + m.triangle_count() as i64
}

// --- Tests --------------------------------------------------------------------------------------

#[test]
fn meshes_of_closed_volumes_are_watertight() {
    let cases: Vec<(&str, Field)> = vec![
        ("sphere", sphere(32, [15.6, 16.2, 15.9], 9.3)),
        ("torus", torus(40, 11.0, 4.5)),
        ("two spheres", two_spheres(36)),
        // Not a cube, wider than one 64-bit word, several slabs, many components and handles.
        ("noise", noise_blob([70, 45, 38], 5)),
    ];
    for name in SURFACES {
        for (what, f) in &cases {
            for smooth in [true, false] {
                let m = surface_with(name, f, 0.5, smooth, GRADIENT, 1).unwrap();
                assert_watertight(&m, &format!("{name} {what} smooth {smooth}"));
            }
        }
    }
}

/// Small random volumes with values exactly at the threshold, ringed by empty samples so they are
/// closed: always watertight, never a degenerate triangle; and NaN or infinite densities never
/// panic or leak into positions.
#[test]
fn random_volumes_with_exact_threshold_hits_stay_watertight() {
    let mut rng = grotto_runtime::rng::Lcg::new(11);
    for round in 0..120 {
        let size = [0, 1, 2].map(|_| 3 + (rng.next_u32() % 8));
        let levels = [0.0, 0.5, 0.5, 1.0, 0.25];
        let values: Vec<f32> = (0..size[0] * size[1] * size[2])
            .map(|_| levels[(rng.next_u32() % 5) as usize])
            .collect();
        let f = volume(size, |x, y, z| {
            let border = [x, y, z]
                .iter()
                .zip(size)
                .any(|(v, n)| *v == 0.0 || *v == (n - 1) as f32);
            let i = ((z as u32 * size[1] + y as u32) * size[0] + x as u32) as usize;
            if border { 0.0 } else { values[i] }
        });
        for name in SURFACES {
            for smooth in [true, false] {
                let m = surface_with(name, &f, 0.5, smooth, GRADIENT, 2).unwrap();
                if m.triangle_count() > 0 {
                    assert_watertight(&m, &format!("{name} round {round} {size:?}"));
                }
            }
        }
        let wild = volume(size, |x, y, z| match (x as u32 + y as u32 + z as u32) % 4 {
            0 => f32::NAN,
            1 => f32::INFINITY,
            2 => 0.7,
            _ => 0.1,
        });
        for name in SURFACES {
            for mode in [FACE, AVERAGE, AREA, GRADIENT] {
                let m = surface_with(name, &wild, 0.5, true, mode, 1).unwrap();
                let finite = |l: &[[f32; 3]]| l.iter().flatten().all(|v| v.is_finite());
                assert!(finite(&m.positions) && finite(&m.normals), "{name} {mode}");
            }
        }
    }
}

#[test]
fn euler_characteristics_match_the_topology() {
    for name in SURFACES {
        assert_eq!(
            euler(&surface(name, &sphere(32, [16.3, 15.8, 16.1], 10.0))),
            2,
            "{name} sphere"
        );
        assert_eq!(
            euler(&surface(name, &torus(48, 13.0, 5.0))),
            0,
            "{name} torus"
        );
        assert_eq!(
            euler(&surface(name, &two_spheres(40))),
            4,
            "{name} two spheres"
        );
    }
}

#[test]
fn a_sphere_at_64_has_the_right_area_and_volume() {
    let (n, r) = (64u32, 22.0f32);
    let f = sphere(n, [31.7, 32.2, 31.9], r);
    let rm = f64::from(r / n as f32);
    for name in SURFACES {
        let m = surface(name, &f);
        let a = area(&m) / (4.0 * std::f64::consts::PI * rm * rm);
        let v = enclosed_volume(&m) / (4.0 / 3.0 * std::f64::consts::PI * rm * rm * rm);
        assert!((a - 1.0).abs() < 0.01, "{name}: area ratio {a}");
        assert!((v - 1.0).abs() < 0.01, "{name}: volume ratio {v}");
    }
}

#[test]
fn gradient_normals_match_the_analytic_sphere_normal() {
    let n = 64u32;
    let c = [31.7, 32.2, 31.9];
    let f = sphere(n, c, 20.0);
    let sampler = Sampler::new(&f, 0);
    for name in SURFACES {
        let m = surface(name, &f);
        let mut worst = 0.0f64;
        let mut worst_sampler = 0.0f64;
        for (p, nrm) in m.positions.iter().zip(&m.normals) {
            let q = sampler.from_mesh(*p);
            let radial = sub(q, c);
            let nrm = nrm.map(f64::from);
            worst = worst.max(angle(radial, nrm));
            let s = sampler.normal(q).unwrap().map(f64::from);
            worst_sampler = worst_sampler.max(angle(s, nrm));
        }
        assert!(
            worst.to_degrees() < 1.0,
            "{name}: worst normal {}°",
            worst.to_degrees()
        );
        // The sampler's gradient (S5) is the same interpolation as the vertex normals on grid
        // edges; on marching tetrahedra's diagonals the vertex interpolates linearly between the
        // diagonal's ends, the sampler trilinearly.
        let bound = if name == "marching_cubes" { 0.001 } else { 0.5 };
        assert!(
            worst_sampler.to_degrees() < bound,
            "{name}: sampler differs by {}°",
            worst_sampler.to_degrees()
        );
    }
}

#[test]
fn triangles_face_outward() {
    for name in SURFACES {
        let m = surface(name, &sphere(32, [16.0, 16.0, 16.0], 10.0));
        for t in 0..m.triangle_count() {
            let p = tri(&m, t);
            let face = cross(sub(p[1], p[0]), sub(p[2], p[0]));
            let i = m.indices[3 * t] as usize;
            assert!(
                dot(face, m.normals[i].map(f64::from)) > 0.0,
                "{name}: triangle {t}"
            );
        }
        assert!(enclosed_volume(&m) > 0.0);
    }
}

/// A plain extractor: every cell, direct comparisons, a hash map keyed by edge. It must give the
/// same triangles at the same positions as the bit-word, slab-parallel one.
fn reference(scheme: &Scheme, f: &Field, threshold: f32) -> Vec<[[u32; 3]; 3]> {
    let [w, h, d] = f.shape().size.map(|n| n as usize);
    let n = w.max(h).max(d) as f32;
    let at = |x: usize, y: usize, z: usize| f.data()[(z * h + y) * w + x];
    let mut vertex: HashMap<(usize, usize, usize, u8), [f32; 3]> = HashMap::new();
    let mut tris = Vec::new();
    for z in 0..d - 1 {
        for y in 0..h - 1 {
            for x in 0..w - 1 {
                let mut case = 0;
                for c in 0..8 {
                    if at(x + (c & 1), y + (c >> 1 & 1), z + (c >> 2 & 1)) >= threshold {
                        case |= 1 << c;
                    }
                }
                for t in scheme.triangles(case).chunks(3) {
                    let p = [0, 1, 2].map(|k| {
                        let e = scheme.edges[t[k] as usize];
                        let c = usize::from(e.corner);
                        let a = (x + (c & 1), y + (c >> 1 & 1), z + (c >> 2 & 1));
                        let dir = e.dir;
                        *vertex.entry((a.0, a.1, a.2, dir)).or_insert_with(|| {
                            let dx = [dir & 1, dir >> 1 & 1, dir >> 2 & 1].map(usize::from);
                            let (ha, hb) =
                                (at(a.0, a.1, a.2), at(a.0 + dx[0], a.1 + dx[1], a.2 + dx[2]));
                            let t = ((threshold - ha) / (hb - ha))
                                .clamp(1.0 / 1024.0, 1.0 - 1.0 / 1024.0);
                            [
                                (a.0 as f32 + dx[0] as f32 * t) / n,
                                (a.1 as f32 + dx[1] as f32 * t) / n,
                                (a.2 as f32 + dx[2] as f32 * t) / n,
                            ]
                        })
                    });
                    tris.push(p.map(|q| q.map(f32::to_bits)));
                }
            }
        }
    }
    tris.sort();
    tris
}

fn triangles_by_position(m: &Mesh) -> Vec<[[u32; 3]; 3]> {
    let mut t: Vec<_> = (0..m.triangle_count())
        .map(|t| tri(m, t).map(|q| q.map(f32::to_bits)))
        .collect();
    t.sort();
    t
}

#[test]
fn the_fast_extractor_matches_a_plain_reference_on_any_thread_count() {
    // 130 wide: three words per row, the last one partial; 37 deep: three slabs, the last short.
    // The threshold is a half float, as the `Small` codec stores it.
    let f = volume([130, 23, 37], |x, y, z| value_noise(9, x, y, z, 5.0));
    for (name, scheme) in [("marching_cubes", &MC), ("marching_tetrahedra", &MT)] {
        let one = surface_with(name, &f, 0.4375, true, GRADIENT, 1).unwrap();
        let (fast, plain) = (triangles_by_position(&one), reference(scheme, &f, 0.4375));
        let missing = plain
            .iter()
            .filter(|t| fast.binary_search(t).is_err())
            .count();
        let extra = fast
            .iter()
            .filter(|t| plain.binary_search(t).is_err())
            .count();
        assert!(
            missing == 0 && extra == 0 && fast.len() == plain.len(),
            "{name}: {} vs {} triangles, {missing} missing, {extra} extra",
            fast.len(),
            plain.len()
        );
        // Welded: no two vertices at one position (positions on distinct edges differ).
        let mut seen = BTreeMap::new();
        for p in &one.positions {
            assert!(
                seen.insert(p.map(f32::to_bits), ()).is_none(),
                "{name}: duplicate vertex"
            );
        }
        for threads in [2, 3, 4] {
            let more = surface_with(name, &f, 0.4375, true, GRADIENT, threads).unwrap();
            assert_eq!(one, more, "{name}: {threads} threads differ");
        }
        for mode in [FACE, AVERAGE, AREA] {
            let a = surface_with(name, &f, 0.4375, true, mode, 1).unwrap();
            let b = surface_with(name, &f, 0.4375, true, mode, 3).unwrap();
            assert_eq!(a, b, "{name}: normals {mode} differ with threads");
        }
    }
}

#[test]
fn without_smoothing_vertices_sit_at_edge_midpoints() {
    let f = sphere(24, [12.0, 11.5, 12.3], 7.0);
    for name in SURFACES {
        let m = surface_with(name, &f, 0.5, false, GRADIENT, 1).unwrap();
        for p in &m.positions {
            let halves = p.iter().filter(|v| (*v * 24.0).fract() == 0.5).count();
            let whole = p.iter().filter(|v| (*v * 24.0).fract() == 0.0).count();
            assert!(halves >= 1 && halves + whole == 3, "{name}: {p:?}");
        }
    }
}

#[test]
fn normal_modes_differ_as_documented() {
    let f = sphere(32, [16.2, 15.7, 16.1], 10.0);
    for name in SURFACES {
        let g = surface_with(name, &f, 0.5, true, GRADIENT, 1).unwrap();
        let flat = surface_with(name, &f, 0.5, true, FACE, 1).unwrap();
        assert_eq!(flat.triangle_count(), g.triangle_count());
        assert_eq!(
            flat.vertex_count(),
            3 * g.triangle_count(),
            "{name}: face mode unwelds"
        );
        for t in 0..flat.triangle_count() {
            let p = tri(&flat, t);
            let face = cross(sub(p[1], p[0]), sub(p[2], p[0]));
            let nrm = flat.normals[3 * t].map(f64::from);
            assert!((dot(face, nrm) / len(face) - 1.0).abs() < 1e-5);
        }
        for mode in [AVERAGE, AREA] {
            let m = surface_with(name, &f, 0.5, true, mode, 1).unwrap();
            assert_eq!(m.positions, g.positions);
            assert_eq!(m.indices, g.indices);
            let mut worst = 0.0f64;
            for (a, b) in m.normals.iter().zip(&g.normals) {
                worst = worst.max(angle(a.map(f64::from), b.map(f64::from)));
            }
            // Close to the gradient normal, but not equal to it.
            assert!(
                worst.to_degrees() < 20.0 && worst > 0.0,
                "{name} {mode}: {}°",
                worst.to_degrees()
            );
        }
    }
}

#[test]
fn volumes_that_touch_the_boundary_give_open_meshes() {
    // A slab of solid across the whole x/y extent: cells do not wrap, so only its two faces.
    let f = volume([16, 16, 16], |_, _, z| {
        if (5.0..10.0).contains(&z) { 1.0 } else { 0.0 }
    });
    for name in SURFACES {
        let m = surface(name, &f);
        // Per cell: marching cubes' case 0xF0 is a quad; the six tetrahedra give 1+1+1+1+2+2.
        let per_cell = if name == "marching_cubes" { 2 } else { 8 };
        assert_eq!(m.triangle_count(), 2 * per_cell * 15 * 15, "{name}");
        assert!(
            m.normals
                .iter()
                .all(|n| n[0] == 0.0 && n[1] == 0.0 && n[2].abs() == 1.0)
        );
    }
}

#[test]
fn marching_tetrahedra_makes_more_triangles_than_cubes() {
    let f = sphere(32, [16.0, 16.0, 16.0], 10.0);
    let (c, t) = (
        surface("marching_cubes", &f),
        surface("marching_tetrahedra", &f),
    );
    assert!(
        t.triangle_count() > 2 * c.triangle_count(),
        "{} vs {}",
        t.triangle_count(),
        c.triangle_count()
    );
}

#[test]
fn only_3d_volumes_make_surfaces_and_only_2d_maps_make_terrain() {
    let flat = Field::try_new(Shape::d2(8, 8, 1)).unwrap();
    let deep = Field::try_new(Shape::new(3, [8, 8, 8], 1)).unwrap();
    for name in SURFACES {
        assert_eq!(
            surface_with(name, &flat, 0.5, true, GRADIENT, 1).unwrap_err(),
            RunOpError::Type(TypeError::Dims {
                input: 0,
                allowed: 0b100,
                found: 2
            })
        );
    }
    let t = Executor::new().run_op(
        op("terrain"),
        &[ParamValue::Num(0.25), ParamValue::Num(GRADIENT)],
        None,
        vec![Some(Arc::new(Value::Field(deep)))],
    );
    assert_eq!(
        t.unwrap_err(),
        RunOpError::Type(TypeError::Dims {
            input: 0,
            allowed: 0b010,
            found: 3
        })
    );
}

/// A program: size, constant white, radial falloff (a ball), a surface operator, output.
fn ball_program(surface: &str) -> Vec<u8> {
    let mut e = Encoder::new();
    e.size(3, [32, 32, 32]);
    e.op(op("constant"), 0, &[ParamValue::Rgba([1.0; 4])])
        .unwrap();
    e.op_defaults(op("falloff"), 0).unwrap();
    e.op_defaults(op(surface), 0).unwrap();
    e.output();
    e.finish()
}

#[test]
fn a_program_makes_a_closed_ball_and_a_small_limit_stops_it_without_aborting() {
    for name in SURFACES {
        let bytes = ball_program(name);
        let program = Program::load(&bytes, &Limits::default()).unwrap();
        let out = Executor::with_threads(2).run(&program).unwrap();
        let Value::Mesh(m) = &out[0] else { panic!() };
        assert_watertight(m, name);
        // k(r) = 1 − (r − ¼)/¼ = ½ at r = 3/8: a sphere of radius 3/8 about (½, ½, ½).
        let rm = 0.375f64;
        let a = area(m) / (4.0 * std::f64::consts::PI * rm * rm);
        assert!((a - 1.0).abs() < 0.02, "{name}: {a}");
        // The bound is clamped to the limit, so validation passes and the run stops.
        let limits = Limits {
            max_triangles: 100,
            ..Limits::default()
        };
        let program = Program::load(&bytes, &limits).unwrap();
        for threads in [1, 2] {
            let err = Executor::with_threads(threads).run(&program).unwrap_err();
            assert_eq!(err.kind, ExecErrorKind::TooManyTriangles, "{name}");
        }
    }
}

// --- Terrain (G7) --------------------------------------------------------------------------------

fn terrain(map: Field, scale: f32, normals: f32) -> Mesh {
    let out = Executor::new()
        .run_op(
            op("terrain"),
            &[ParamValue::Num(scale), ParamValue::Num(normals)],
            None,
            vec![Some(Arc::new(Value::Field(map)))],
        )
        .unwrap();
    let Value::Mesh(m) = out else { panic!() };
    m
}

fn map(w: u32, h: u32, f: impl Fn(f32, f32) -> f32) -> Field {
    let data = (0..w * h)
        .map(|i| f((i % w) as f32, (i / w) as f32))
        .collect();
    Field::from_vec(Shape::d2(w, h, 1), data).unwrap()
}

#[test]
fn terrain_is_a_grid_with_heights_uvs_and_upward_normals() {
    let (w, h) = (20u32, 12u32);
    // A tileable bump: cos in x, so the wrapped gradient is right at the borders too.
    let f = |x: f32, y: f32| 0.5 + 0.25 * (2.0 * PI * x / w as f32).cos() + 0.01 * y;
    let m = terrain(map(w, h, f), 0.5, GRADIENT);
    assert_eq!(m.triangle_count(), 2 * (w as usize - 1) * (h as usize - 1));
    assert_eq!(m.vertex_count(), (w * h) as usize);
    assert_eq!(m.uvs.len(), m.vertex_count());
    let n = w as f32;
    let (i, j) = (7usize, 5usize);
    let k = j * w as usize + i;
    assert_eq!(
        m.positions[k],
        [i as f32 / n, 0.5 * f(i as f32, j as f32), j as f32 / n]
    );
    assert_eq!(m.uvs[k], [i as f32 / w as f32, j as f32 / h as f32]);
    for t in 0..m.triangle_count() {
        let p = tri(&m, t);
        assert!(
            cross(sub(p[1], p[0]), sub(p[2], p[0]))[1] > 0.0,
            "triangle {t} faces down"
        );
    }
    // The gradient normal of y = s·H(x·n, z·n) with H's x slope from central differences.
    let dh = f(i as f32 + 1.0, j as f32) - f(i as f32 - 1.0, j as f32);
    let dz = f(i as f32, j as f32 + 1.0) - f(i as f32, j as f32 - 1.0);
    let g = [-0.5 * n / 2.0 * dh, 1.0, -0.5 * n / 2.0 * dz].map(f64::from);
    let want = g.map(|v| v / len(g));
    let got = m.normals[k].map(f64::from);
    assert!(dot(want, got) > 1.0 - 1e-6, "{got:?} vs {want:?}");
    // Interior edges are shared by two triangles, the border by one.
    let edges = directed_edges(&m);
    let border = edges
        .keys()
        .filter(|(a, b)| !edges.contains_key(&(*b, *a)))
        .count();
    assert_eq!(border, 2 * (w as usize - 1) + 2 * (h as usize - 1));
    assert_eq!(euler(&m), 1, "a disc");
    // Flat shading unwelds; the other modes keep the grid.
    let flat = terrain(map(w, h, f), 0.5, FACE);
    assert_eq!(flat.vertex_count(), 3 * m.triangle_count());
    assert_eq!(flat.uvs.len(), flat.vertex_count());
    for mode in [AVERAGE, AREA] {
        let s = terrain(map(w, h, f), 0.5, mode);
        assert!(s.normals.iter().all(|n| n[1] > 0.0));
    }
}

/// A map of many blocks of rows: every vertex and index is the formula's, and the mesh is the
/// same whatever the thread count.
#[test]
fn terrain_is_the_whole_grid_on_any_thread_count() {
    let (w, h) = (300u32, 57u32);
    let f = |x: f32, y: f32| ((x * 0.37).sin() + (y * 0.21).cos()) * 0.25 + 0.5;
    let on = |threads: usize| {
        let out = Executor::with_threads(threads)
            .run_op(
                op("terrain"),
                &[ParamValue::Num(0.5), ParamValue::Num(GRADIENT)],
                None,
                vec![Some(Arc::new(Value::Field(map(w, h, f))))],
            )
            .unwrap();
        let Value::Mesh(m) = out else { panic!() };
        m
    };
    let one = on(1);
    let n = w as f32;
    for (k, p) in one.positions.iter().enumerate() {
        let (i, j) = ((k % w as usize) as f32, (k / w as usize) as f32);
        assert_eq!(*p, [i / n, 0.5 * f(i, j), j / n], "vertex {k}");
        assert_eq!(one.uvs[k], [i / w as f32, j / h as f32], "uv {k}");
    }
    for (q, idx) in one.indices.chunks(6).enumerate() {
        let (i, j) = (q % (w as usize - 1), q / (w as usize - 1));
        let a = (j * w as usize + i) as u32;
        let b = a + w;
        assert_eq!(idx, [a, b, a + 1, a + 1, b, b + 1], "quad {q}");
    }
    assert_eq!(one.indices.len(), 6 * (w as usize - 1) * (h as usize - 1));
    for threads in [2, 3] {
        assert!(on(threads) == one, "{threads} threads");
    }
}

#[test]
fn a_terrain_over_the_limit_is_an_error() {
    let mut e = Encoder::new();
    e.size(2, [64, 64, 1]);
    e.op_defaults(op("constant"), 0).unwrap();
    e.op_defaults(op("terrain"), 0).unwrap();
    e.output();
    let bytes = e.finish();
    let ok = Executor::new()
        .run(&Program::load(&bytes, &Limits::default()).unwrap())
        .unwrap();
    assert_eq!(ok[0].mesh().unwrap().triangle_count(), 2 * 63 * 63);
    let limits = Limits {
        max_triangles: 1000,
        ..Limits::default()
    };
    let err = Executor::new()
        .run(&Program::load(&bytes, &limits).unwrap())
        .unwrap_err();
    assert_eq!(err.kind, ExecErrorKind::TooManyTriangles);
}

// --- Volume operators (G1, G8) --------------------------------------------------------------------

fn run_field(name: &str, params: &[ParamValue<'_>], f: Field) -> Field {
    let out = Executor::with_threads(2)
        .run_op(
            op(name),
            params,
            None,
            vec![Some(Arc::new(Value::Field(f)))],
        )
        .unwrap();
    let Value::Field(f) = out else { panic!() };
    f
}

#[test]
fn threshold_is_a_step_at_the_level() {
    let f = volume([8, 8, 8], |x, _, _| x / 8.0);
    let t = run_field("threshold", &[ParamValue::Num(0.5)], f);
    for x in 0..8 {
        assert_eq!(t.at(x, 3, 3, 0), if x >= 4 { 1.0 } else { 0.0 });
    }
}

#[test]
fn a_carved_tunnel_is_an_open_tube_around_its_curve() {
    let n = 48u32;
    let solid = volume([n, n, n], |_, _, _| 1.0);
    let (seed, radius, wiggle, frequency) =
        (4u32, 0.25 * (82.0 / 255.0), 0.5 * (102.0 / 255.0), 4.0);
    let params = [
        ParamValue::Num(seed as f32),
        ParamValue::Num(1.0),
        ParamValue::Num(radius),
        ParamValue::Num(wiggle),
        ParamValue::Num(frequency),
        ParamValue::Num(0.0),
    ];
    let carved = run_field("tunnel", &params, solid);
    let m = surface("marching_cubes", &carved);
    assert!(m.triangle_count() > 1000);
    // The wall is where the profile is ½: half the radius from the curve (within a sample, and
    // the ball spacing of r/4).
    let curve: Vec<[f32; 3]> = (0..=2000)
        .map(|i| grotto_runtime::ops::tunnel_curve(seed, 0, frequency, wiggle, i as f32 / 2000.0))
        .collect();
    // Inside the cube, not on the torus (see volume.rs).
    let wrap = |d: f32| d;
    for p in m.positions.iter().step_by(7) {
        let dist = curve
            .iter()
            .map(|c| {
                let d = [wrap(p[0] - c[0]), wrap(p[1] - c[1]), wrap(p[2] - c[2])];
                (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
            })
            .fold(f32::MAX, f32::min);
        assert!(
            (dist - radius / 2.0).abs() < 1.5 / n as f32,
            "{p:?}: {dist}"
        );
    }
    // Carved: the normals face into the tunnel (toward the curve).
    let inward = m
        .positions
        .iter()
        .zip(&m.normals)
        .filter(|(p, nrm)| {
            let c = curve
                .iter()
                .min_by(|a, b| {
                    let da: f32 = (0..3).map(|k| wrap(p[k] - a[k]).powi(2)).sum();
                    let db: f32 = (0..3).map(|k| wrap(p[k] - b[k]).powi(2)).sum();
                    da.total_cmp(&db)
                })
                .unwrap();
            (0..3).map(|k| wrap(c[k] - p[k]) * nrm[k]).sum::<f32>() > 0.0
        })
        .count();
    assert!(
        inward as f32 > 0.98 * m.vertex_count() as f32,
        "{inward} of {}",
        m.vertex_count()
    );
}
