use super::cube::*;
use super::*;
use crate::encode::{ParamValue, quantise};
use crate::ops::{self, OpDef};
use crate::{Encoder, Executor, Limits, Program};
use alloc::vec::Vec;

fn op(name: &str) -> &'static OpDef {
    ops::by_name(name).unwrap()
}

/// The default lanes of an operator, as the decoder will hand them to `run`.
fn default_lanes(def: &OpDef) -> Vec<f32> {
    let mut lanes = Vec::new();
    for p in def.params {
        let v = match p.default {
            ops::ParamDefault::Num(v) => ParamValue::Num(v),
            ops::ParamDefault::Rgba(c) => ParamValue::Rgba(c.map(crate::codec::unorm8)),
            _ => unreachable!(),
        };
        lanes.extend(quantise(p, &v).unwrap());
    }
    lanes
}

/// An operator's default parameters with some replaced by name.
fn params_with<'a>(def: &OpDef, over: &[(&str, ParamValue<'a>)]) -> Vec<ParamValue<'a>> {
    def.params
        .iter()
        .map(|p| {
            if let Some((_, v)) = over.iter().find(|(n, _)| *n == p.name) {
                return *v;
            }
            match p.default {
                ops::ParamDefault::Num(v) => ParamValue::Num(v),
                ops::ParamDefault::Rgba(c) => ParamValue::Rgba(c.map(crate::codec::unorm8)),
                _ => unreachable!(),
            }
        })
        .collect()
}

fn run_program(e: Encoder, threads: usize) -> Vec<Value> {
    let program = Program::load(&e.finish(), &Limits::default()).unwrap();
    Executor::with_threads(threads).run(&program).unwrap()
}

fn angle(a: [f32; 3], b: [f32; 3]) -> f32 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    2.0 * libm::asinf((0.5 * libm::sqrtf(dot(d, d))).min(1.0))
}

// --- Geometry -----------------------------------------------------------------------------------

#[test]
fn directions_are_unit_and_face_centres_are_the_axes() {
    let axes = [
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
    ];
    for (face, axis) in axes.iter().enumerate() {
        assert_eq!(cube_direction(face, 0.5, 0.5), *axis, "face {face}");
        for n in [1, 2, 7, 64] {
            for y in 0..n {
                for x in 0..n {
                    let d = texel_direction(face, x, y, n);
                    assert!((dot(d, d) - 1.0).abs() < 1e-6, "{face} {x} {y} {n}");
                    // Every texel direction lies in its face's quadrant pyramid.
                    assert!(dot(d, *axis) >= 1.0 / 3f32.sqrt() - 1e-6);
                }
            }
        }
    }
}

/// OpenGL 4.6 table 8.19, written out independently of the library's code: direction → (face, s,
/// t).
fn gl_table(d: [f32; 3]) -> (usize, f32, f32) {
    let [rx, ry, rz] = d;
    let (face, sc, tc, ma) = if rx.abs() >= ry.abs() && rx.abs() >= rz.abs() {
        if rx > 0.0 {
            (0, -rz, -ry, rx)
        } else {
            (1, rz, -ry, rx)
        }
    } else if ry.abs() >= rz.abs() {
        if ry > 0.0 {
            (2, rx, rz, ry)
        } else {
            (3, rx, -rz, ry)
        }
    } else if rz > 0.0 {
        (4, rx, -ry, rz)
    } else {
        (5, -rx, -ry, rz)
    };
    (
        face,
        0.5 * (sc / ma.abs() + 1.0),
        0.5 * (tc / ma.abs() + 1.0),
    )
}

#[test]
fn texel_directions_follow_the_opengl_face_table_and_round_trip() {
    let n = 16;
    for face in 0..FACES {
        for y in 0..n {
            for x in 0..n {
                let d = texel_direction(face, x, y, n);
                let (s, t) = ((x as f32 + 0.5) / n as f32, (y as f32 + 0.5) / n as f32);
                let (gf, gs, gt) = gl_table(d);
                assert_eq!(gf, face);
                assert!(
                    (gs - s).abs() < 1e-5 && (gt - t).abs() < 1e-5,
                    "{face} {x} {y}"
                );
                let (lf, ls, lt) = cube_face_coords(d);
                assert_eq!(lf, face);
                assert!((ls - s).abs() < 1e-5 && (lt - t).abs() < 1e-5);
                assert_eq!(texel_of(d, n), (face, x, y));
            }
        }
    }
    // +Y is up: row 0 of each side face is its top.
    for face in [POS_X, NEG_X, POS_Z, NEG_Z] {
        assert!(texel_direction(face, 3, 0, n)[1] > texel_direction(face, 3, n - 1, n)[1]);
    }
}

/// Across each of the 12 edges, the texel on the other side of the seam (found by continuing one
/// texel past the edge on the face's plane) is a different face's edge texel, no farther away than
/// the step between two texels inside a face, and the relation is symmetric.
#[test]
fn neighbouring_faces_meet_continuously_along_all_12_edges() {
    let n = 32u32;
    let nf = n as f32;
    let mut pairs = Vec::new();
    for face in 0..FACES {
        let mut neighbours = Vec::new();
        for side in 0..4 {
            for i in 0..n {
                // The edge texel, its neighbour one texel inward, and the point one texel outward.
                let (x, y, xi, yi, s, t) = match side {
                    0 => (n - 1, i, n - 2, i, (nf + 0.5) / nf, (i as f32 + 0.5) / nf),
                    1 => (0, i, 1, i, -0.5 / nf, (i as f32 + 0.5) / nf),
                    2 => (i, n - 1, i, n - 2, (i as f32 + 0.5) / nf, (nf + 0.5) / nf),
                    _ => (i, 0, i, 1, (i as f32 + 0.5) / nf, -0.5 / nf),
                };
                let here = texel_direction(face, x, y, n);
                let inner = texel_direction(face, xi, yi, n);
                let (of, ox, oy) = texel_of(normalise(cube_point(face, s, t)), n);
                assert_ne!(of, face);
                assert!(ox == 0 || oy == 0 || ox == n - 1 || oy == n - 1);
                let there = texel_direction(of, ox, oy, n);
                let (step, seam) = (angle(here, inner), angle(here, there));
                assert!(
                    seam <= step * 1.05,
                    "face {face} side {side} i {i}: seam {seam} vs step {step}"
                );
                // Symmetric: the nearest texel of `face` to `there` is `(x, y)` again.
                let back = (0..n)
                    .flat_map(|b| [(0, b), (n - 1, b), (b, 0), (b, n - 1)])
                    .min_by(|p, q| {
                        let a = angle(there, texel_direction(face, p.0, p.1, n));
                        let b = angle(there, texel_direction(face, q.0, q.1, n));
                        a.total_cmp(&b)
                    })
                    .unwrap();
                assert_eq!(back, (x, y));
                if !neighbours.contains(&of) {
                    neighbours.push(of);
                }
            }
        }
        // Four sides, four different neighbours, never the opposite face.
        assert_eq!(neighbours.len(), 4, "face {face}: {neighbours:?}");
        assert!(!neighbours.contains(&(face ^ 1)));
        for of in neighbours {
            pairs.push((face.min(of), face.max(of)));
        }
    }
    pairs.sort();
    pairs.dedup();
    assert_eq!(pairs.len(), 12);
}

/// The horizontal cross of [`CROSS_CELLS`] is seamless: wherever two cells touch, the pixels facing
/// each other across the boundary are neighbours on the sphere.
#[test]
fn the_cross_layout_is_seamless_where_cells_touch() {
    let n = 16u32;
    let step = angle(
        texel_direction(POS_Z, 0, 0, n),
        texel_direction(POS_Z, 1, 0, n),
    );
    let mut touching = 0;
    for a in 0..FACES {
        for b in 0..FACES {
            let ([ca, ra], [cb, rb]) = (CROSS_CELLS[a], CROSS_CELLS[b]);
            if ca + 1 == cb && ra == rb {
                touching += 1;
                for y in 0..n {
                    let d = angle(texel_direction(a, n - 1, y, n), texel_direction(b, 0, y, n));
                    assert!(d <= 1.05 * step, "{a}|{b} row {y}");
                }
            }
            if ra + 1 == rb && ca == cb {
                touching += 1;
                for x in 0..n {
                    let d = angle(texel_direction(a, x, n - 1, n), texel_direction(b, x, 0, n));
                    assert!(d <= 1.05 * step, "{a}/{b} column {x}");
                }
            }
        }
    }
    assert_eq!(touching, 5);
}

#[test]
fn azimuth_and_elevation_name_the_axes() {
    let close = |a: [f32; 3], b: [f32; 3]| angle(a, b) < 1e-6;
    assert!(close(azimuth_elevation(0.0, 0.0), [0.0, 0.0, 1.0]));
    assert!(close(azimuth_elevation(0.25, 0.0), [1.0, 0.0, 0.0]));
    assert!(close(azimuth_elevation(0.5, 0.0), [0.0, 0.0, -1.0]));
    assert!(close(azimuth_elevation(0.3, 0.25), [0.0, 1.0, 0.0]));
    assert!(close(
        azimuth_elevation(0.0, -0.125),
        normalise([0.0, -1.0, 1.0])
    ));
}

// --- Blending and elements ----------------------------------------------------------------------

#[test]
fn blending_with_alpha_0_keeps_and_alpha_1_replaces_exactly() {
    for (c, cp) in [
        (0.3f32, 0.7f32),
        (1.0, 0.1),
        (0.123_456_7, 0.987_654_3),
        (5.0, -2.0),
    ] {
        assert_eq!(blend(0.0, c, cp).to_bits(), cp.to_bits());
        assert_eq!(blend(1.0, c, cp).to_bits(), c.to_bits());
        let half = blend(0.5, c, cp);
        assert!((half - 0.5 * (c + cp)).abs() < 1e-6);
    }
}

#[test]
fn pow01_agrees_with_powf_and_is_exact_at_the_ends() {
    for k in [0.0, 0.5, 1.0, 3.0, 4.0, 16.0, 100.0, 256.0] {
        assert_eq!(pow01(1.0, k), 1.0);
        assert_eq!(pow01(0.0, k), if k == 0.0 { 1.0 } else { 0.0 });
        for i in 1..1000 {
            let x = i as f32 / 1000.0;
            let (a, b) = (pow01(x, k), libm::pow(f64::from(x), f64::from(k)));
            assert!(
                ((f64::from(a) - b) / b.max(1e-30)).abs() < 1e-4 || b < 1e-30,
                "{x}^{k}"
            );
        }
    }
}

fn default_gradient() -> SkyGradient {
    SkyGradient::from_params(&default_lanes(op("sky")))
}

#[test]
fn the_horizon_is_the_horizon_colour_at_every_azimuth_and_continuous_below() {
    let g = default_gradient();
    for i in 0..64 {
        let d = azimuth_elevation(i as f32 / 64.0, 0.0);
        let u = [d[0], 0.0, d[2]];
        let c = g.colour(u);
        assert_eq!([c[0], c[1], c[2]], g.horizon, "azimuth {i}/64");
        assert_eq!(c[3], 1.0);
        // Just below and just above, the colour is close to the horizon colour.
        for e in [-1e-4, 1e-4] {
            let c = g.colour(azimuth_elevation(i as f32 / 64.0, e));
            for k in 0..3 {
                assert!((c[k] - g.horizon[k]).abs() < 1e-2, "{i} {e} {k}");
            }
        }
    }
}

#[test]
fn the_gradient_runs_start_base_end_away_from_the_sun() {
    // Exponent 0 would be all horizon; a large one leaves the bare sky gradient above a few
    // degrees.
    let mut g = default_gradient();
    g.exponent = 200.0;
    g.sun = azimuth_elevation(0.1, 0.1);
    let at = |u: [f32; 3]| {
        let c = g.colour(u);
        [c[0], c[1], c[2]]
    };
    let near = |a: [f32; 3], b: [f32; 3]| (0..3).all(|k| (a[k] - b[k]).abs() < 1e-4);
    assert!(near(at(g.sun), g.start));
    // 90° from the sun, above the horizon: the base colour.
    let side = normalise([-g.sun[2], 0.6, g.sun[0]]);
    let ortho = normalise({
        let k = dot(side, g.sun);
        [
            side[0] - k * g.sun[0],
            side[1] - k * g.sun[1],
            side[2] - k * g.sun[2],
        ]
    });
    assert!(near(at(ortho), g.base), "{:?}", at(ortho));
    // The antisolar point is below the horizon; the sky colour there is `end`.
    let anti = [-g.sun[0], -g.sun[1], -g.sun[2]];
    assert!(near(g.sky_colour(anti), g.end));
}

#[test]
fn the_gradient_is_mirror_symmetric_about_the_suns_vertical_plane() {
    let g = default_gradient();
    // Default sun at azimuth 0: the plane x = 0.
    assert!(g.sun[0].abs() < 1e-6);
    let n = 24;
    for face in 0..FACES {
        for y in 0..n {
            for x in 0..n {
                let u = texel_direction(face, x, y, n);
                let (a, b) = (g.colour(u), g.colour([-u[0], u[1], u[2]]));
                for k in 0..4 {
                    assert!((a[k] - b[k]).abs() < 1e-5);
                }
            }
        }
    }
}

#[test]
fn the_horizon_colour_gives_way_faster_with_a_larger_exponent() {
    let mut g = default_gradient();
    let u = azimuth_elevation(0.4, 0.05);
    let dist = |g: &SkyGradient| {
        let c = g.colour(u);
        (0..3).map(|k| (c[k] - g.horizon[k]).abs()).sum::<f32>()
    };
    g.exponent = 1.0;
    let slow = dist(&g);
    g.exponent = 16.0;
    let fast = dist(&g);
    assert!(fast > slow, "{fast} {slow}");
}

#[test]
fn the_sun_disc_has_the_given_solid_angle() {
    let mut lanes = default_lanes(op("sun"));
    lanes[2] = 0.1; // Ω = 0.1 sr
    let sun = Sun::from_params(&lanes);
    // cos θ₀ = 1 − Ω/2π.
    let expected = libm::acos(1.0 - 0.1 / (2.0 * core::f64::consts::PI)) as f32;
    assert!(
        (sun.radius - expected).abs() < 1e-5,
        "{} {expected}",
        sun.radius
    );
}

#[test]
fn the_sun_shape_is_full_at_its_centre_and_vanishes_past_the_glow() {
    let sun = Sun::from_params(&default_lanes(op("sun")));
    assert_eq!(sun.shape(sun.direction), 1.0);
    let far = azimuth_elevation(0.5, 0.0);
    assert_eq!(sun.shape(far), 0.0);
    // Monotone away from the centre.
    let mut last = 1.0;
    for i in 1..200 {
        let u = azimuth_elevation(i as f32 * 0.0005, 0.05);
        let s = sun.shape(u);
        assert!(s <= last + 1e-6, "{i}: {s} > {last}");
        last = s;
    }
    assert_eq!(last, 0.0);
}

#[test]
fn ruling_out_far_directions_does_not_change_the_sun() {
    let base = default_lanes(op("sun"));
    for (size, glow) in [
        (0.0068, 0.5),
        (0.0, 0.0),
        (1.0, 0.0),
        (0.01, 3.0),
        (0.0, 4.0),
        (0.3, 0.05),
    ] {
        let mut lanes = base.clone();
        lanes[2] = size;
        lanes[8] = glow;
        let sun = Sun::from_params(&lanes);
        assert_eq!(sun.glow, glow);
        let n = 64;
        let mut lit = 0;
        for face in 0..FACES {
            for y in 0..n {
                for x in 0..n {
                    let u = texel_direction(face, x, y, n);
                    let full = sun.shape_at_angle(angle_between(u, sun.direction));
                    assert_eq!(
                        sun.shape(u).to_bits(),
                        full.to_bits(),
                        "{size} {glow} {u:?}"
                    );
                    lit += usize::from(full > 0.0);
                }
            }
        }
        assert!(size == 0.0 && glow == 0.0 || lit > 0);
    }
}

// --- Clouds -------------------------------------------------------------------------------------

fn default_layer() -> CloudLayer {
    CloudLayer::from_params(&default_lanes(op("clouds")))
}

#[test]
fn coverage_0_is_a_clear_sky_and_coverage_1_an_overcast_one() {
    let mut layer = default_layer();
    let n = 32;
    for face in 0..FACES {
        for y in 0..n {
            for x in 0..n {
                let u = texel_direction(face, x, y, n);
                layer.coverage = 0.0;
                assert_eq!(layer.opacity_with(u, cloud_fbm), 0.0);
                layer.coverage = 1.0;
                let a = layer.opacity_with(u, cloud_fbm);
                if u[1] >= layer.fade {
                    assert_eq!(a, 1.0);
                }
                if u[1] <= 0.0 {
                    assert_eq!(a, 0.0);
                }
            }
        }
    }
}

#[test]
fn clouds_fade_out_toward_the_horizon() {
    let mut layer = default_layer();
    layer.coverage = 1.0;
    // Inside the fade band the opacity is the smoothstep of the elevation's sine.
    for i in 0..20 {
        let e = i as f32 * 0.002;
        let u = azimuth_elevation(0.3, e);
        let f = (u[1] / layer.fade).clamp(0.0, 1.0);
        let expected = f * f * (3.0 - 2.0 * f);
        let a = layer.opacity_with(u, cloud_fbm);
        assert!((a - expected).abs() < 1e-5, "{e}: {a} vs {expected}");
    }
}

#[test]
fn more_coverage_covers_more_sky() {
    let mut layer = default_layer();
    let n = 32;
    let mut last = -1.0;
    for c in [0.2, 0.4, 0.6, 0.8] {
        layer.coverage = c;
        let mut sum = 0.0;
        for y in 0..n {
            for x in 0..n {
                sum += layer.opacity_with(texel_direction(POS_Y, x, y, n), cloud_fbm);
            }
        }
        assert!(sum > last, "coverage {c}: {sum} <= {last}");
        last = sum;
    }
}

// --- End to end ---------------------------------------------------------------------------------

fn sky_program(n: u32, sun: &[ParamValue<'_>], clouds: Option<&[ParamValue<'_>]>) -> Encoder {
    let mut e = Encoder::new();
    e.size(2, [n, n, 1]);
    e.op_defaults(op("sky"), 0).unwrap();
    e.op(op("sun"), 0, sun).unwrap();
    if let Some(c) = clouds {
        e.op(op("clouds"), 0, c).unwrap();
    }
    e.output();
    e
}

fn cube_of(v: &Value) -> &Field {
    let Value::Cube(f) = v else {
        panic!("not a cube")
    };
    f
}

#[test]
fn the_suns_brightest_texel_is_in_its_direction() {
    let n = 48;
    let sun_def = op("sun");
    for (az, el) in [
        (0.0, 0.05),
        (0.13, 0.2),
        (0.37, 0.01),
        (0.62, 0.12),
        (0.9, -0.03),
        (0.5, 0.24),
    ] {
        // A small hard disc; the sky is black, so only the sun lights texels.
        let black = ParamValue::Rgba([0.0, 0.0, 0.0, 1.0]);
        let mut e = Encoder::new();
        e.size(2, [n, n, 1]);
        let sky = params_with(
            op("sky"),
            &[
                ("horizon", black),
                ("start", black),
                ("base", black),
                ("end", black),
            ],
        );
        e.op(op("sky"), 0, &sky).unwrap();
        let sun = params_with(
            sun_def,
            &[
                ("azimuth", ParamValue::Num(az)),
                ("elevation", ParamValue::Num(el)),
            ],
        );
        e.op(sun_def, 0, &sun).unwrap();
        e.output();
        let out = run_program(e, 1);
        let f = cube_of(&out[0]);
        let (mut best, mut best_i) = (-1.0, 0);
        for (i, px) in f.data().chunks_exact(4).enumerate() {
            let l = px[0] + px[1] + px[2];
            if l > best {
                (best, best_i) = (l, i);
            }
        }
        let (x, r) = ((best_i % n as usize) as u32, best_i / n as usize);
        let dir = texel_direction(r / n as usize, x, (r % n as usize) as u32, n);
        // Where the quantised parameters say the sun is.
        let q = |name: &str, v: f32| {
            let p = sun_def.params.iter().find(|p| p.name == name).unwrap();
            quantise(p, &ParamValue::Num(v)).unwrap()[0]
        };
        let expected = azimuth_elevation(q("azimuth", az), q("elevation", el));
        let texel = core::f32::consts::FRAC_PI_2 / n as f32;
        assert!(
            angle(dir, expected) <= texel,
            "({az}, {el}): brightest at {dir:?}, sun at {expected:?}"
        );
    }
}

#[test]
fn a_transparent_sun_and_a_clear_sky_keep_the_input_exactly() {
    let n = 16;
    let plain = {
        let mut e = Encoder::new();
        e.size(2, [n, n, 1]);
        e.op_defaults(op("sky"), 0).unwrap();
        e.output();
        run_program(e, 1)
    };
    let clear = [("coverage", ParamValue::Num(0.0))];
    let clouds = params_with(op("clouds"), &clear);
    let sun = params_with(
        op("sun"),
        &[("colour", ParamValue::Rgba([1.0, 0.0, 0.0, 0.0]))],
    );
    let out = run_program(sky_program(n, &sun, Some(&clouds)), 1);
    let bits = |v: &Value| {
        cube_of(v)
            .data()
            .iter()
            .map(|v| v.to_bits())
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&out[0]), bits(&plain[0]));
    // And the sky itself is opaque everywhere.
    assert!(
        cube_of(&plain[0])
            .data()
            .chunks_exact(4)
            .all(|p| p[3] == 1.0)
    );
}

#[test]
fn an_opaque_sun_disc_replaces_the_sky_exactly() {
    let n = 32;
    let colour = [1.0, 0.0, crate::codec::unorm8(128), 1.0];
    let sun = params_with(
        op("sun"),
        &[
            ("size", ParamValue::Num(1.0)),
            ("edge", ParamValue::Num(256.0)),
            ("glow", ParamValue::Num(0.0)),
            ("colour", ParamValue::Rgba(colour)),
        ],
    );
    let out = run_program(sky_program(n, &sun, None), 1);
    let f = cube_of(&out[0]);
    let s = Sun::from_params(&default_lanes(op("sun")));
    let mut inside = 0;
    for (i, px) in f.data().chunks_exact(4).enumerate() {
        let (x, r) = ((i % n as usize) as u32, i / n as usize);
        let u = texel_direction(r / n as usize, x, (r % n as usize) as u32, n);
        // θ₀ of 1 sr is about 0.57 rad; well inside, (θ/θ₀)^256 is below f32's resolution.
        if angle(u, s.direction) < 0.4 {
            inside += 1;
            assert_eq!(px, &colour, "texel {i}");
        }
    }
    assert!(inside > 10);
}

#[test]
fn one_two_and_three_threads_give_the_same_bits() {
    let n = 64;
    let sun = params_with(op("sun"), &[]);
    let clouds = params_with(op("clouds"), &[]);
    let bits = |t| {
        let out = run_program(sky_program(n, &sun, Some(&clouds)), t);
        cube_of(&out[0])
            .data()
            .iter()
            .map(|v| v.to_bits())
            .collect::<Vec<_>>()
    };
    let one = bits(1);
    assert_eq!(one, bits(2));
    assert_eq!(one, bits(3));
    // And through `paint` directly with the stand-in noise (perlin may still be a placeholder).
    struct Standin(CloudLayer);
    impl SkyElement for Standin {
        fn colour(&self, u: [f32; 3]) -> [f32; 4] {
            let c = self.0.colour;
            [c[0], c[1], c[2], c[3] * self.0.opacity_with(u, cloud_fbm)]
        }
    }
    let layer = Standin(default_layer());
    let paint_with = |threads| {
        let mut f = Field::try_new(ValueType::cube(n, 4).shape).unwrap();
        let par = Par::new(threads);
        paint(&mut f, &par, &default_gradient()).unwrap();
        paint(&mut f, &par, &layer).unwrap();
        f.into_vec().iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    };
    assert_eq!(paint_with(1), paint_with(2));
    assert_eq!(paint_with(1), paint_with(5));
}

#[test]
fn the_sky_needs_a_square_2d_size() {
    for (dims, size) in [(2, [64, 32, 1]), (3, [16, 16, 16]), (1, [16, 1, 1])] {
        let mut e = Encoder::new();
        e.size(dims, size);
        e.op_defaults(op("sky"), 0).unwrap();
        e.output();
        assert!(
            Program::load(&e.finish(), &Limits::default()).is_err(),
            "{dims} {size:?}"
        );
    }
}

#[cfg(feature = "std")]
mod render;
