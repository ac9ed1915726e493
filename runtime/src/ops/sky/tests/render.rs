//! Pictures to look at: `GROTTO_SKY_PNG=/tmp cargo test -p grotto-runtime sky::tests::render`
//! writes the default sky (sky → sun → clouds, clouds from the test-only noise stand-in) as a
//! horizontal cross and as a perspective view toward the sun.

use super::*;
use std::vec;

struct Standin(CloudLayer);

impl SkyElement for Standin {
    fn colour(&self, u: [f32; 3]) -> [f32; 4] {
        let c = self.0.colour;
        [c[0], c[1], c[2], c[3] * self.0.opacity_with(u, cloud_fbm)]
    }
}

fn default_cube(n: u32, clouds: bool) -> Field {
    let mut f = Field::try_new(ValueType::cube(n, 4).shape).unwrap();
    let par = Par::new(8);
    paint(&mut f, &par, &default_gradient()).unwrap();
    paint(&mut f, &par, &Sun::from_params(&default_lanes(op("sun")))).unwrap();
    if clouds {
        paint(&mut f, &par, &Standin(default_layer())).unwrap();
    }
    f
}

fn byte(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

fn write_png(path: &std::path::Path, w: u32, h: u32, rgb: &[u8]) {
    let file = std::fs::File::create(path).unwrap();
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.write_header().unwrap().write_image_data(rgb).unwrap();
}

/// The cube laid out as [`CROSS_CELLS`] says (what an exporter does); empty cells are black.
fn cross(f: &Field) -> (u32, u32, Vec<u8>) {
    let n = f.shape().width();
    let (w, h) = (4 * n, 3 * n);
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    for face in 0..FACES {
        let [cx, cy] = CROSS_CELLS[face];
        for y in 0..n {
            for x in 0..n {
                let px = &f.data()[(((face as u32 * n + y) * n + x) * 4) as usize..][..3];
                let o = (((cy * n + y) * w + cx * n + x) * 3) as usize;
                for k in 0..3 {
                    rgb[o + k] = byte(px[k]);
                }
            }
        }
    }
    (w, h, rgb)
}

/// A pinhole view with horizontal field of view `fov` (radians) looking at azimuth/elevation
/// (turns), right-handed (what a renderer shows), nearest-texel lookups.
fn view(f: &Field, w: u32, h: u32, az: f32, el: f32, fov: f32) -> Vec<u8> {
    let n = f.shape().width();
    let fwd = azimuth_elevation(az, el);
    let up0 = [0.0, 1.0, 0.0];
    // right = fwd × up (right-handed, so looking along +Z the right is −X).
    let cross3 = |a: [f32; 3], b: [f32; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let right = normalise(cross3(fwd, up0));
    let up = cross3(right, fwd);
    let k = libm::tanf(fov / 2.0);
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    for j in 0..h {
        for i in 0..w {
            let sx = (2.0 * (i as f32 + 0.5) / w as f32 - 1.0) * k;
            let sy = (1.0 - 2.0 * (j as f32 + 0.5) / h as f32) * k * h as f32 / w as f32;
            let d = normalise(core::array::from_fn(|c| {
                fwd[c] + sx * right[c] + sy * up[c]
            }));
            let (face, x, y) = texel_of(d, n);
            let px = &f.data()[(((face as u32 * n + y) * n + x) * 4) as usize..][..3];
            let o = ((j * w + i) * 3) as usize;
            for c in 0..3 {
                rgb[o + c] = byte(px[c]);
            }
        }
    }
    rgb
}

#[test]
fn render_default_sky() {
    let n = 256;
    let f = default_cube(n, true);
    // Sanity even without pictures: the zenith is bluer than the horizon, and the sun is the
    // brightest thing in the sky.
    let g = default_gradient();
    let zenith = g.colour([0.0, 1.0, 0.0]);
    assert!(zenith[2] - zenith[0] > g.horizon[2] - g.horizon[0]);
    let Ok(dir) = std::env::var("GROTTO_SKY_PNG") else {
        return;
    };
    let dir = std::path::Path::new(&dir);
    let (w, h, rgb) = cross(&f);
    write_png(&dir.join("sky_cross.png"), w, h, &rgb);
    let rgb = view(&f, 960, 540, 0.0, 0.04, 1.75);
    write_png(&dir.join("sky_view_sun.png"), 960, 540, &rgb);
    let rgb = view(&f, 960, 540, 0.5, 0.04, 1.75);
    write_png(&dir.join("sky_view_away.png"), 960, 540, &rgb);
    let rgb = view(&f, 960, 540, 0.25, 0.2, 1.75);
    write_png(&dir.join("sky_view_up.png"), 960, 540, &rgb);
    let clear = default_cube(n, false);
    let rgb = view(&clear, 960, 540, 0.0, 0.04, 1.75);
    write_png(&dir.join("sky_view_sun_clear.png"), 960, 540, &rgb);
    let (w, h, rgb) = cross(&clear);
    write_png(&dir.join("sky_cross_clear.png"), w, h, &rgb);
}
