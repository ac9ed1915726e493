//! Every sample renders through the real `grotto` binary, and every file it writes is read back
//! by an independent reader (`image`, `exr`, `gltf`, the Khronos validator) and compared with what
//! the runtime computed in this process.

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: tests

use std::path::{Path, PathBuf};

use grotto_graph::{compile, project};
use grotto_runtime::{Executor, Value};
use grotto_tests::*;

/// The outputs of a project as the runtime computes them, in order, with their file stems.
fn reference(path: &Path) -> Vec<(String, Value)> {
    let graph = project::load(path).unwrap().graph;
    let program = compile(&graph).unwrap().program;
    let values = Executor::with_threads(1).run(&program).unwrap();
    let outputs: Vec<(String, grotto_runtime::ValueType)> = graph
        .outputs
        .iter()
        .map(|o| o.name.clone())
        .zip(program.outputs().iter().copied())
        .collect();
    let plan = grotto_exporters::render::plan_outputs(
        &outputs,
        Path::new("."),
        &grotto_exporters::ExportOptions::default(),
    );
    plan.into_iter().map(|p| p.stem).zip(values).collect()
}

fn q16(v: f32) -> u16 {
    (v.clamp(0.0, 1.0) * 65535.0 + 0.5).floor() as u16
}

/// The 16-bit PNG of one 2D (or 1D) image equals the field, sample for sample.
fn check_png16(file: &Path, data: &[f32], w: u32, h: u32, channels: u8) {
    let img = image::open(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    assert_eq!((img.width(), img.height()), (w, h), "{}", file.display());
    let ch = usize::from(channels);
    let (px, out): (Vec<u16>, usize) = match channels {
        1 => (img.to_luma16().into_raw(), 1),
        4 => (img.to_rgba16().into_raw(), 4),
        _ => (img.to_rgb16().into_raw(), 3),
    };
    assert!(
        matches!(
            img.color(),
            image::ColorType::L16 | image::ColorType::Rgb16 | image::ColorType::Rgba16
        ),
        "{}: {:?} is not 16-bit",
        file.display(),
        img.color()
    );
    for (i, sample) in data.chunks_exact(ch).enumerate() {
        for c in 0..out {
            let want = if c < ch { q16(sample[c]) } else { 0 };
            assert_eq!(
                px[i * out + c],
                want,
                "{} sample {i} channel {c}",
                file.display()
            );
        }
    }
}

#[test]
fn every_sample_renders_and_reads_back_as_the_runtime_computed_it() {
    let mut glbs = Vec::new();
    for sample in samples() {
        let name = sample.file_stem().unwrap().to_string_lossy().to_string();
        let out = scratch(&format!("samples/{name}"));
        let o = grotto(&[&"render", &sample, &"--out", &out, &"--threads", &"2"]);
        ok(&o);
        assert!(
            stderr(&o).is_empty(),
            "{name}: quiet when piped: {}",
            stderr(&o)
        );
        for (stem, value) in reference(&sample) {
            match &value {
                Value::Mesh(mesh) => {
                    let file = out.join(format!("{stem}.glb"));
                    let (doc, buffers, _) = gltf::import(&file).unwrap();
                    let prim = doc.meshes().next().unwrap().primitives().next().unwrap();
                    let reader = prim.reader(|b| Some(&buffers[b.index()]));
                    let positions: Vec<[f32; 3]> = reader.read_positions().unwrap().collect();
                    let indices: Vec<u32> = reader.read_indices().unwrap().into_u32().collect();
                    assert_eq!(positions, mesh.positions, "{name}/{stem}");
                    assert_eq!(indices, mesh.indices, "{name}/{stem}");
                    assert_eq!(reader.read_normals().unwrap().count(), mesh.positions.len());
                    assert_eq!(
                        reader.read_tex_coords(0).unwrap().into_f32().count(),
                        mesh.positions.len()
                    );
                    glbs.push(file);
                }
                Value::Cube(f) => {
                    let n = f.shape().width();
                    let len = (n * n) as usize * usize::from(f.shape().channels);
                    for (face, suffix) in ["px", "nx", "py", "ny", "pz", "nz"].iter().enumerate() {
                        let file = out.join(format!("{stem}_{suffix}.png"));
                        let data = &f.data()[face * len..(face + 1) * len];
                        check_png16(&file, data, n, n, f.shape().channels);
                    }
                }
                Value::Field(f) => {
                    let s = f.shape();
                    if s.dims == 3 {
                        let len = (s.width() * s.height()) as usize * usize::from(s.channels);
                        let digits = (s.depth() - 1).to_string().len().max(3);
                        for z in 0..s.depth() as usize {
                            let file = out.join(format!("{stem}_z{z:0digits$}.png"));
                            check_png16(
                                &file,
                                &f.data()[z * len..(z + 1) * len],
                                s.width(),
                                s.height(),
                                s.channels,
                            );
                        }
                    } else {
                        let file = out.join(format!("{stem}.png"));
                        check_png16(&file, f.data(), s.width(), s.height(), s.channels);
                    }
                }
                // Scene parts are played, not exported as files.
                _ => {}
            }
        }
    }
    assert!(glbs.len() >= 3, "the samples include meshes");
    for v in validate_gltf(&glbs) {
        assert_eq!(
            (v.errors, v.warnings),
            (0, 0),
            "{}: {:?}",
            v.file,
            v.messages
        );
    }
}

#[test]
fn exr_holds_the_exact_floats_and_half_floats_round_to_nearest() {
    let sample = root().join("samples/mountains_height.json");
    let reference = reference(&sample);
    let (stem, value) = reference.iter().find(|(_, v)| v.field().is_some()).unwrap();
    let f = value.field().unwrap();
    let s = f.shape();
    for (format, half) in [("exr", false), ("exr16", true)] {
        let out = scratch(&format!("exr-{format}"));
        ok(&grotto(&[
            &"render",
            &sample,
            &"--out",
            &out,
            &"--format",
            &format,
        ]));
        let file = out.join(format!("{stem}.exr"));
        let image = exr::prelude::read_all_flat_layers_from_file(&file).unwrap();
        let layer = &image.layer_data[0];
        assert_eq!(layer.size.0 as u32, s.width());
        assert_eq!(layer.size.1 as u32, s.height());
        assert_eq!(layer.channel_data.list.len(), usize::from(s.channels));
        let read: Vec<f32> = layer.channel_data.list[0]
            .sample_data
            .values_as_f32()
            .collect();
        let want: Vec<f32> = f
            .data()
            .iter()
            .step_by(usize::from(s.channels))
            .map(|&v| {
                if half {
                    exr::prelude::f16::from_f32(v).to_f32()
                } else {
                    v
                }
            })
            .collect();
        assert_eq!(read, want, "{format}");
        assert!(
            want.iter().any(|&v| v > 0.0 && v < 1.0),
            "a real height map"
        );
    }
}

#[test]
fn run_and_render_write_identical_files_at_any_thread_count() {
    let sample = root().join("samples/rock_lump.json");
    let dir = scratch("repro");
    let gbc = dir.join("cave.gbc");
    ok(&grotto(&[&"compile", &sample, &"-o", &gbc]));
    let contents = |out: &Path| -> Vec<Vec<u8>> {
        files_in(out)
            .iter()
            .map(|f| std::fs::read(f).unwrap())
            .collect()
    };
    let mut runs = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.join(format!("run{threads}"));
        ok(&grotto(&[
            &"run",
            &gbc,
            &"--out",
            &out,
            &"--threads",
            &threads,
        ]));
        runs.push(contents(&out));
        let out = dir.join(format!("render{threads}"));
        ok(&grotto(&[
            &"render",
            &sample,
            &"--out",
            &out,
            &"--threads",
            &threads,
        ]));
        runs.push(contents(&out));
    }
    // run names files output0…, render by output name; the sorted orders agree for this sample
    // (cave → output0, density → output1).
    assert!(runs[0].len() > 10);
    for r in &runs[1..] {
        assert!(r == &runs[0], "files differ between runs");
    }
}

#[test]
fn cube_cross_and_volume_stack_have_the_documented_layouts() {
    let out = scratch("layouts");
    let clouds = root().join("samples/clouds.json");
    ok(&grotto(&[
        &"render",
        &clouds,
        &"--out",
        &out,
        &"--cube",
        &"cross",
        &"--format",
        &"png8",
    ]));
    let skies = reference(&clouds);
    let (stem, cube) = skies
        .iter()
        .find(|(_, v)| matches!(v, Value::Cube(_)))
        .unwrap();
    let n = cube.field().unwrap().shape().width();
    let cross = image::open(out.join(format!("{stem}.png")))
        .unwrap()
        .to_rgba8();
    assert_eq!(cross.dimensions(), (4 * n, 3 * n));
    // +Z sits at column 1, row 1; the corner cells are empty.
    let f = cube.field().unwrap();
    let q = |v: f32| (v.clamp(0.0, 1.0) * 255.0 + 0.5).floor() as u8;
    let pz = 4 * (n * n) as usize * 4;
    assert_eq!(
        cross.get_pixel(n, n).0,
        [
            q(f.data()[pz]),
            q(f.data()[pz + 1]),
            q(f.data()[pz + 2]),
            q(f.data()[pz + 3])
        ]
    );
    assert_eq!(cross.get_pixel(0, 0).0, [0, 0, 0, 0]);

    let caustics = root().join("samples/caustics_3d.json");
    ok(&grotto(&[
        &"render",
        &caustics,
        &"--out",
        &out,
        &"--volume",
        &"stack",
    ]));
    let volumes = reference(&caustics);
    let (stem, vol) = &volumes[0];
    let s = vol.field().unwrap().shape();
    let stack = image::open(out.join(format!("{stem}.png"))).unwrap();
    assert_eq!(
        (stack.width(), stack.height()),
        (s.width(), s.height() * s.depth())
    );
}

#[test]
fn gltf_with_bin_and_an_embedded_texture_passes_the_validator() {
    let out = scratch("gltf-material");
    let sample = root().join("samples/mountains_height.json");
    ok(&grotto(&[
        &"render",
        &sample,
        &"--out",
        &out,
        &"--gltf",
        &"--mesh-texture",
        &"height",
    ]));
    ok(&grotto(&[
        &"render",
        &sample,
        &"--out",
        &out,
        &"--mesh-texture",
        &"height",
    ]));
    let files: Vec<PathBuf> = ["terrain.gltf", "terrain.glb"]
        .iter()
        .map(|f| out.join(f))
        .collect();
    for v in validate_gltf(&files) {
        assert_eq!(
            (v.errors, v.warnings, v.infos),
            (0, 0, 0),
            "{}: {:?}",
            v.file,
            v.messages
        );
    }
    for file in &files {
        let (doc, _, images) = gltf::import(file).unwrap();
        let material = doc.materials().next().unwrap();
        let tex = material
            .pbr_metallic_roughness()
            .base_color_texture()
            .unwrap();
        let img = &images[tex.texture().source().index()];
        assert_eq!((img.width, img.height), (256, 256), "{}", file.display());
        assert!(matches!(
            tex.texture().source().source(),
            gltf::image::Source::View { .. }
        ));
    }
}

#[test]
fn an_empty_mesh_and_a_mesh_with_its_own_uvs_pass_the_validator() {
    use grotto_exporters::gltf::{Container, export_mesh};
    use grotto_runtime::field::Mesh;
    let out = scratch("validator-edge-cases");
    let mut files = export_mesh(
        &Mesh::default(),
        &out.join("empty"),
        None,
        Container::Binary,
    )
    .unwrap();
    let quad = Mesh {
        positions: vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 0.0, 1.0],
            [0.0, 0.0, 1.0],
        ],
        normals: vec![[0.0, 1.0, 0.0]; 4],
        uvs: vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
        indices: vec![0, 2, 1, 0, 3, 2],
    };
    files.extend(export_mesh(&quad, &out.join("quad"), None, Container::Separate).unwrap());
    files.retain(|f| f.extension().is_some_and(|e| e != "bin"));
    for v in validate_gltf(&files) {
        assert_eq!(
            (v.errors, v.warnings),
            (0, 0),
            "{}: {:?}",
            v.file,
            v.messages
        );
    }
}
