//! Pictures of meshes for people to look at: a tiny orthographic rasteriser with a z-buffer that
//! shows normals as colours. `GEOMETRY_PNG=1 cargo test -p grotto-runtime --test geometry
//! pictures` writes them to `/tmp/grotto-geometry/`.

use super::*;

/// Renders a mesh orthographically along −z after rotating it (yaw, pitch), normals as colours,
/// with a z-buffer. Returns RGBA8.
fn render(m: &Mesh, size: usize, yaw: f32, pitch: f32) -> Vec<u8> {
    let (cy, sy, cp, sp) = (yaw.cos(), yaw.sin(), pitch.cos(), pitch.sin());
    let rot = |v: [f32; 3]| {
        let (x, z) = (cy * v[0] + sy * v[2], -sy * v[0] + cy * v[2]);
        let (y, z) = (cp * v[1] - sp * z, sp * v[1] + cp * z);
        [x, y, z]
    };
    let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
    for p in &m.positions {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let c = [0, 1, 2].map(|k| (lo[k] + hi[k]) / 2.0);
    let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f32::max) * 0.9;
    let s = size as f32;
    let to_screen = |p: [f32; 3]| {
        let q = rot([p[0] - c[0], p[1] - c[1], p[2] - c[2]]);
        [(q[0] / extent + 0.5) * s, (0.5 - q[1] / extent) * s, q[2]]
    };
    let mut depth = vec![f32::MIN; size * size];
    let mut px = vec![0u8; size * size * 4];
    for chunk in px.chunks_exact_mut(4) {
        chunk.copy_from_slice(&[24, 24, 32, 255]);
    }
    for t in m.indices.chunks_exact(3) {
        let v = [0, 1, 2].map(|k| to_screen(m.positions[t[k] as usize]));
        let n = [0, 1, 2].map(|k| rot(m.normals[t[k] as usize]));
        let (x0, x1) = (
            v.iter().map(|p| p[0]).fold(s, f32::min),
            v.iter().map(|p| p[0]).fold(0.0, f32::max),
        );
        let (y0, y1) = (
            v.iter().map(|p| p[1]).fold(s, f32::min),
            v.iter().map(|p| p[1]).fold(0.0, f32::max),
        );
        let area =
            (v[1][0] - v[0][0]) * (v[2][1] - v[0][1]) - (v[2][0] - v[0][0]) * (v[1][1] - v[0][1]);
        if area.abs() < 1e-12 {
            continue;
        }
        for y in (y0.floor().max(0.0) as usize)..(y1.ceil().min(s) as usize) {
            for x in (x0.floor().max(0.0) as usize)..(x1.ceil().min(s) as usize) {
                let (fx, fy) = (x as f32 + 0.5, y as f32 + 0.5);
                let e = |a: [f32; 3], b: [f32; 3]| {
                    (b[0] - a[0]) * (fy - a[1]) - (fx - a[0]) * (b[1] - a[1])
                };
                let w = [
                    e(v[1], v[2]) / area,
                    e(v[2], v[0]) / area,
                    e(v[0], v[1]) / area,
                ];
                if w.iter().any(|&w| w < 0.0) {
                    continue;
                }
                let z = w[0] * v[0][2] + w[1] * v[1][2] + w[2] * v[2][2];
                let i = y * size + x;
                if z <= depth[i] {
                    continue;
                }
                depth[i] = z;
                let nrm = [0, 1, 2].map(|k| w[0] * n[0][k] + w[1] * n[1][k] + w[2] * n[2][k]);
                let l = (nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2])
                    .sqrt()
                    .max(1e-9);
                let shade = (nrm[2] / l).max(0.0) * 0.6 + 0.4;
                let q = |v: f32| ((v / l * 0.5 + 0.5) * shade * 255.0).clamp(0.0, 255.0) as u8;
                px[i * 4..i * 4 + 4].copy_from_slice(&[q(nrm[0]), q(nrm[1]), q(nrm[2]), 255]);
            }
        }
    }
    px
}

#[test]
fn pictures_for_people() {
    if std::env::var_os("GEOMETRY_PNG").is_none() {
        return;
    }
    let dir = std::path::Path::new("/tmp/grotto-geometry");
    let save = |name: &str, m: &Mesh, yaw: f32, pitch: f32| {
        let size = 400;
        let px = render(m, size, yaw, pitch);
        common::write_png(
            &dir.join(format!("{name}.png")),
            size as u32,
            size as u32,
            &px,
        );
    };
    save(
        "sphere_mc",
        &surface("marching_cubes", &sphere(32, [16.0, 16.0, 16.0], 11.0)),
        0.5,
        0.4,
    );
    save(
        "torus_mc",
        &surface("marching_cubes", &torus(48, 13.0, 5.0)),
        0.3,
        0.9,
    );
    let noise = noise_blob([64, 64, 64], 3);
    for (name, mode) in [("gradient", GRADIENT), ("face", FACE), ("average", AVERAGE)] {
        for s in SURFACES {
            let m = surface_with(s, &noise, 0.5, true, mode, 1).unwrap();
            save(&format!("noise_{s}_{name}"), &m, 0.6, 0.5);
        }
    }
    let rough = surface_with("marching_tetrahedra", &noise, 0.5, false, AVERAGE, 1).unwrap();
    save("noise_mt_unsmoothed_average", &rough, 0.6, 0.5);
    let hills = map(96, 96, |x, y| {
        0.5 + 0.3 * value_noise(2, x, y, 0.0, 16.0) + 0.2 * value_noise(5, x, y, 0.0, 5.0)
    });
    save("terrain", &terrain(hills, 0.3, GRADIENT), 0.4, 0.5);
    let solid = volume([64, 64, 64], |x, y, z| {
        0.55 + 0.3 * value_noise(8, x, y, z, 8.0)
    });
    let carved = run_field(
        "tunnel",
        &[
            4.0,
            2.0,
            0.25 * (82.0 / 255.0),
            0.5 * (102.0 / 255.0),
            4.0,
            0.0,
        ]
        .map(ParamValue::Num),
        solid,
    );
    save("tunnel_mc", &surface("marching_cubes", &carved), 0.8, -0.6);
}
