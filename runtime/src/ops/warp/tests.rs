use crate::field::Shape;
use crate::ops::filter::tests::{apply, from_fn, noise, save_png};

const WARP: u8 = 0x25;
const DISPLACE: u8 = 0x26;
const NORMAL_MAP: u8 = 0x27;

#[test]
fn warp_with_radius_zero_is_the_identity() {
    for shape in [
        Shape::d2(23, 11, 4),
        Shape::new(1, [40, 1, 1], 1),
        Shape::new(3, [7, 6, 5], 3),
    ] {
        let f = noise(shape, 1);
        assert_eq!(apply(WARP, &[0.0, 5.0], &[&f], 2), f);
    }
}

#[test]
fn warp_reads_at_the_angle_of_the_grey() {
    // Grey 0.25 everywhere: every step moves +R along y (sin 2π·¼ = 1, cos = −4e-8).
    let shape = Shape::d2(32, 32, 2);
    let f = from_fn(
        shape,
        |x, y, _, c| {
            if c == 0 { 0.25 } else { (x + 100 * y) as f32 }
        },
    );
    // R = 0.125·32 = 4 pixels, three steps: 12 rows down.
    let out = apply(WARP, &[0.125, 3.0], &[&f], 1);
    for (x, y) in [(0, 0), (5, 25), (31, 31)] {
        let want = f.at(x, y + 12, 0, 1);
        assert!((out.at(x, y, 0, 1) - want).abs() < 0.01, "({x}, {y})");
        assert_eq!(out.at(x, y, 0, 0), 0.25);
    }
    // In 1D the step is R·cos: grey 0 moves +R along x.
    let line = from_fn(Shape::new(1, [16, 1, 1], 2), |x, _, _, c| {
        if c == 0 { 0.0 } else { x as f32 }
    });
    let out = apply(WARP, &[0.125, 1.0], &[&line], 1);
    for x in 0..16 {
        assert_eq!(out.at(x, 0, 0, 1), ((x + 2) % 16) as f32);
    }
}

#[test]
fn displacing_by_a_constant_vector_is_a_wrapped_shift() {
    let source = noise(Shape::d2(16, 12, 3), 2);
    // strength ¼ · width 16 = 4 pixels per unit; (2r − 1, 2g − 1) = (0.5, −0.5): (+2, −2).
    let map = from_fn(Shape::d2(16, 12, 2), |_, _, _, c| [0.75, 0.25][c]);
    let out = apply(DISPLACE, &[0.25], &[&source, &map], 2);
    for y in 0..12 {
        for x in 0..16 {
            for c in 0..3 {
                assert_eq!(out.at(x, y, 0, c), source.at(x + 2, y - 2, 0, c));
            }
        }
    }
    // A grey map is an angle: ½ turn is (−1, 0), so 4 pixels to the left (sin π ≈ −9e-8).
    let grey = from_fn(Shape::d2(16, 12, 1), |_, _, _, _| 0.5);
    let out = apply(DISPLACE, &[0.25], &[&source, &grey], 1);
    for (x, y) in [(0, 0), (3, 7), (15, 11)] {
        let want = source.at(x - 4, y, 0, 1);
        assert!((out.at(x, y, 0, 1) - want).abs() < 1e-5);
    }
}

#[test]
fn normal_map_of_a_flat_field_points_straight_out() {
    for shape in [
        Shape::d2(9, 7, 1),
        Shape::d2(9, 7, 4),
        Shape::new(1, [5, 1, 1], 1),
        Shape::new(3, [4, 4, 3], 1),
    ] {
        let f = from_fn(shape, |_, _, _, _| 0.37);
        let out = apply(NORMAL_MAP, &[8.0], &[&f], 1);
        assert_eq!(out.shape().channels, 3);
        for px in out.data().chunks_exact(3) {
            assert_eq!(px, &[0.5, 0.5, 1.0]);
        }
    }
}

#[test]
fn normal_map_of_a_ramp_tilts_away_from_the_rise() {
    // Height rising to the right (x) leans the normal left: red < ½. Height rising down the
    // rows leans it toward the top of the image: green > ½ (OpenGL).
    let n = 64;
    let bump = |t: usize| libm::sinf(core::f32::consts::TAU * t as f32 / n as f32) * 0.5;
    let hx = from_fn(Shape::d2(n, n, 1), |x, _, _, _| bump(x));
    let hy = from_fn(Shape::d2(n, n, 1), |_, y, _, _| bump(y));
    let (ox, oy) = (
        apply(NORMAL_MAP, &[1.0], &[&hx], 2),
        apply(NORMAL_MAP, &[1.0], &[&hy], 2),
    );
    // At t = 0 the height rises fastest: slope = ½·2π per unit, times SLOPE_UNIT.
    let slope = 0.5 * core::f32::consts::TAU * super::SLOPE_UNIT;
    let discrete =
        libm::sinf(core::f32::consts::TAU / n as f32) / (core::f32::consts::TAU / n as f32);
    let lean = slope * discrete / libm::sqrtf(1.0 + (slope * discrete).powi(2));
    assert!((ox.at(0, 5, 0, 0) - (0.5 - lean * 0.5)).abs() < 1e-5);
    assert_eq!(ox.at(0, 5, 0, 1), 0.5);
    assert!((oy.at(7, 0, 0, 1) - (0.5 + lean * 0.5)).abs() < 1e-5);
    assert_eq!(oy.at(7, 0, 0, 0), 0.5);
    // Every normal has unit length.
    for px in ox.data().chunks_exact(3) {
        let v = px.iter().map(|c| (c * 2.0 - 1.0).powi(2)).sum::<f32>();
        assert!((v - 1.0).abs() < 1e-5);
    }
}

#[test]
fn warps_do_not_depend_on_the_thread_count() {
    let f = noise(Shape::d2(64, 70, 3), 4);
    let map = noise(Shape::d2(64, 70, 1), 5);
    for threads in [2, 7] {
        assert_eq!(
            apply(WARP, &[0.1, 4.0], &[&f], threads),
            apply(WARP, &[0.1, 4.0], &[&f], 1)
        );
        assert_eq!(
            apply(DISPLACE, &[0.2], &[&f, &map], threads),
            apply(DISPLACE, &[0.2], &[&f, &map], 1)
        );
        assert_eq!(
            apply(NORMAL_MAP, &[3.0], &[&f], threads),
            apply(NORMAL_MAP, &[3.0], &[&f], 1)
        );
    }
}

/// Pictures to look at: a warped ramp (fig. 3.10-style), a repeated warp of smooth noise, and a
/// normal map of smooth noise.
#[test]
fn pictures() {
    let n = 256;
    let blur = |f: &crate::field::Field, r: f32| apply(0x22, &[r, 3.0], &[f], 2);
    // Smooth noise with its contrast stretched to [0, 1].
    let smooth = blur(&noise(Shape::d2(n, n, 1), 3), 0.03);
    let (lo, hi) = smooth
        .data()
        .iter()
        .fold((1.0f32, 0.0f32), |(a, b), v| (a.min(*v), b.max(*v)));
    let height = from_fn(smooth.shape(), |x, y, _, _| {
        (smooth.at(x as i64, y as i64, 0, 0) - lo) / (hi - lo)
    });
    save_png("height", &height);
    // A diagonal ramp with stripes to see the displacement, angle from the noise.
    let ramp = from_fn(Shape::d2(n, n, 3), |x, y, _, c| match c {
        0 => height.at(x as i64, y as i64, 0, 0),
        1 => ((x + y) % 32) as f32 / 32.0,
        _ => (x as f32) / n as f32,
    });
    save_png("ramp", &ramp);
    save_png("warp", &apply(WARP, &[0.03, 1.0], &[&ramp], 2));
    save_png("warp8", &apply(WARP, &[0.01, 8.0], &[&ramp], 2));
    save_png("normal", &apply(NORMAL_MAP, &[1.0], &[&height], 2));
    // Octaves of smooth noise as a stand-in for the default fBm.
    let mut fbm = from_fn(Shape::d2(n, n, 1), |_, _, _, _| 0.5);
    for (octave, r) in [0.08f32, 0.04, 0.02, 0.01, 0.005].iter().enumerate() {
        let o = blur(&noise(Shape::d2(n, n, 1), 10 + octave as u32), *r);
        let amp = 0.5f32.powi(octave as i32) * 6.0;
        fbm = from_fn(fbm.shape(), |x, y, _, _| {
            fbm.at(x as i64, y as i64, 0, 0) + (o.at(x as i64, y as i64, 0, 0) - 0.5) * amp
        });
    }
    save_png("fbm", &fbm);
    // A dome in the middle: lit from the top right in OpenGL convention (red right, green up).
    let dome = from_fn(Shape::d2(n, n, 1), |x, y, _, _| {
        let (dx, dy) = (x as f32 / n as f32 - 0.5, y as f32 / n as f32 - 0.5);
        libm::expf(-(dx * dx + dy * dy) * 40.0)
    });
    let dn = apply(NORMAL_MAP, &[1.0], &[&dome], 1);
    save_png("dome_normal", &dn);
    let c = n as i64 / 2;
    assert!(dn.at(c + 30, c, 0, 0) > 0.6 && dn.at(c - 30, c, 0, 0) < 0.4);
    assert!(dn.at(c, c - 30, 0, 1) > 0.6 && dn.at(c, c + 30, 0, 1) < 0.4);
    save_png("fbm_normal", &apply(NORMAL_MAP, &[1.0], &[&fbm], 2));
}
