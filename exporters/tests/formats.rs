//! The writers on small hand-made values, read back with the `image`, `exr` and `gltf` crates.

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: tests

use grotto_exporters::gltf::{Container, Material, box_uvs, document, glb_bytes};
use grotto_exporters::texture::{Image, encode_exr, encode_png, images};
use grotto_exporters::{CubeLayout, ExportError, VolumeLayout, write_atomic};
use grotto_runtime::field::Mesh;
use grotto_runtime::{Field, Shape, Value};

fn image(w: u32, h: u32, channels: u8, data: Vec<f32>) -> Image {
    Image {
        width: w,
        height: h,
        channels,
        data,
    }
}

#[test]
fn png_clamps_rounds_and_maps_nan_to_zero() {
    let img = image(5, 1, 1, vec![-1.0, 0.5, 2.0, f32::NAN, 1.0 / 255.0 * 0.49]);
    let png = image::load_from_memory(&encode_png(&img, false).unwrap()).unwrap();
    assert_eq!(png.color(), image::ColorType::L8);
    assert_eq!(png.to_luma8().into_raw(), [0, 128, 255, 0, 0]);
    let png = image::load_from_memory(&encode_png(&img, true).unwrap()).unwrap();
    assert_eq!(png.color(), image::ColorType::L16);
    assert_eq!(png.to_luma16().into_raw(), [0, 32768, 65535, 0, 126]);
}

#[test]
fn two_channels_are_red_and_green_and_four_keep_alpha() {
    let img = image(1, 1, 2, vec![1.0, 0.5]);
    let png = image::load_from_memory(&encode_png(&img, false).unwrap()).unwrap();
    assert_eq!(png.color(), image::ColorType::Rgb8);
    assert_eq!(png.to_rgb8().into_raw(), [255, 128, 0]);
    let img = image(1, 1, 4, vec![0.0, 0.25, 0.5, 0.75]);
    let png = image::load_from_memory(&encode_png(&img, true).unwrap()).unwrap();
    assert_eq!(png.to_rgba16().into_raw(), [0, 16384, 32768, 49151]);
}

fn read_exr(bytes: Vec<u8>) -> exr::prelude::FlatImage {
    use exr::prelude::*;
    read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .all_layers()
        .all_attributes()
        .from_buffered(std::io::Cursor::new(bytes))
        .unwrap()
}

#[test]
fn exr_keeps_values_outside_zero_one_and_every_channel() {
    let data = vec![-2.5, 0.0, 1.0, 40.0, 0.125, 3.0, f32::MAX, -0.0];
    let img = image(2, 1, 4, data);
    let bytes = encode_exr(&img, false).unwrap();
    assert_eq!(bytes, encode_exr(&img, false).unwrap(), "deterministic");
    let read = read_exr(bytes);
    let layer = &read.layer_data[0];
    let names: Vec<String> = layer
        .channel_data
        .list
        .iter()
        .map(|c| c.name.to_string())
        .collect();
    assert_eq!(names, ["A", "B", "G", "R"], "exr sorts channels by name");
    let plane = |name: &str| -> Vec<f32> {
        let c = layer
            .channel_data
            .list
            .iter()
            .find(|c| c.name.to_string() == name)
            .unwrap();
        c.sample_data.values_as_f32().collect()
    };
    assert_eq!(plane("R"), [-2.5, 0.125]);
    assert_eq!(plane("G"), [0.0, 3.0]);
    assert_eq!(plane("B"), [1.0, f32::MAX]);
    assert_eq!(plane("A"), [40.0, -0.0]);
    let grey = encode_exr(&image(1, 1, 1, vec![0.3]), true).unwrap();
    let read = read_exr(grey);
    assert_eq!(
        read.layer_data[0].channel_data.list[0].name.to_string(),
        "Y"
    );
}

fn field(dims: u8, size: [u32; 3], channels: u8) -> Field {
    let shape = Shape::new(dims, size, channels);
    let n = shape.values().unwrap() as usize;
    Field::from_vec(shape, (0..n).map(|i| i as f32).collect()).unwrap()
}

#[test]
fn shapes_become_the_documented_images() {
    let one = Value::Field(field(1, [7, 1, 1], 1));
    let list = images(&one, CubeLayout::Faces, VolumeLayout::Slices).unwrap();
    assert_eq!(list.len(), 1);
    assert_eq!((list[0].1.width, list[0].1.height), (7, 1));

    let vol = Value::Field(field(3, [2, 3, 4], 1));
    let slices = images(&vol, CubeLayout::Faces, VolumeLayout::Slices).unwrap();
    let suffixes: Vec<&str> = slices.iter().map(|(s, _)| s.as_str()).collect();
    assert_eq!(suffixes, ["_z000", "_z001", "_z002", "_z003"]);
    assert_eq!(
        slices[2].1.data,
        (12..18).map(|i| i as f32).collect::<Vec<_>>()
    );
    let stack = images(&vol, CubeLayout::Faces, VolumeLayout::Stack).unwrap();
    assert_eq!((stack[0].1.width, stack[0].1.height), (2, 12));

    let cube = Value::Cube(field(3, [2, 2, 6], 1));
    let faces = images(&cube, CubeLayout::Faces, VolumeLayout::Slices).unwrap();
    let suffixes: Vec<&str> = faces.iter().map(|(s, _)| s.as_str()).collect();
    assert_eq!(suffixes, ["_px", "_nx", "_py", "_ny", "_pz", "_nz"]);
    let cross = &images(&cube, CubeLayout::Cross, VolumeLayout::Slices).unwrap()[0].1;
    assert_eq!((cross.width, cross.height), (8, 6));
    // +X (face 0, values 0..4) sits at column 2, row 1: pixel (4, 2).
    assert_eq!(cross.data[2 * 8 + 4], 0.0);
    assert_eq!(cross.data[2 * 8 + 5], 1.0);
    assert_eq!(cross.data[3 * 8 + 4], 2.0);
    // +Y (face 2, values 8..12) at column 1, row 0: pixel (2, 0).
    assert_eq!(cross.data[2], 8.0);
    // An empty corner cell.
    assert_eq!(cross.data[0], 0.0);
    assert_eq!(cross.data[5 * 8 + 7], 0.0);

    let mesh = Value::Mesh(Mesh::default());
    assert!(images(&mesh, CubeLayout::Faces, VolumeLayout::Slices).is_none());
}

fn quad() -> Mesh {
    Mesh {
        positions: vec![
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [2.0, 0.0, 1.0],
            [0.0, 0.0, 1.0],
        ],
        normals: vec![
            [0.0, 3.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
        ],
        uvs: Vec::new(),
        indices: vec![0, 2, 1, 0, 3, 2],
    }
}

#[test]
fn glb_reads_back_with_unit_normals_box_uvs_and_bounds() {
    let mesh = quad();
    let doc = document(&mesh, None, None).unwrap();
    let glb = glb_bytes(&doc).unwrap();
    assert_eq!(glb.len() % 4, 0);
    let (doc, buffers, _) = gltf::import_slice(&glb).unwrap();
    let prim = doc.meshes().next().unwrap().primitives().next().unwrap();
    let pos = prim.get(&gltf::Semantic::Positions).unwrap();
    assert_eq!(pos.min().unwrap(), serde_json::json!([0.0, 0.0, 0.0]));
    assert_eq!(pos.max().unwrap(), serde_json::json!([2.0, 0.0, 1.0]));
    let r = prim.reader(|b| Some(&buffers[b.index()]));
    let normals: Vec<[f32; 3]> = r.read_normals().unwrap().collect();
    assert_eq!(
        normals,
        [[0.0, 1.0, 0.0]; 4],
        "scaled and zero normals become unit"
    );
    let uvs: Vec<[f32; 2]> = r.read_tex_coords(0).unwrap().into_f32().collect();
    assert_eq!(uvs, box_uvs(&mesh));
    assert_eq!(uvs, [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
    let indices: Vec<u32> = r.read_indices().unwrap().into_u32().collect();
    assert_eq!(indices, mesh.indices);
}

#[test]
fn a_material_embeds_its_texture_as_png() {
    let pixels = vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0];
    let material = Material {
        base_color: Some(image(2, 2, 3, pixels)),
        ..Material::default()
    };
    let glb = glb_bytes(&document(&quad(), Some(&material), None).unwrap()).unwrap();
    let (doc, _, imgs) = gltf::import_slice(&glb).unwrap();
    let m = doc.materials().next().unwrap();
    assert_eq!(m.pbr_metallic_roughness().metallic_factor(), 0.0);
    assert_eq!(
        imgs[0].pixels,
        [255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255]
    );
}

#[test]
fn an_empty_mesh_is_a_node_without_a_mesh_and_a_broken_one_is_refused() {
    let glb = glb_bytes(&document(&Mesh::default(), None, None).unwrap()).unwrap();
    let (doc, _, _) = gltf::import_slice(&glb).unwrap();
    assert_eq!(doc.meshes().count(), 0);
    assert_eq!(doc.nodes().count(), 1);
    let mut broken = quad();
    broken.indices[4] = 99;
    assert!(matches!(
        document(&broken, None, None).unwrap_err(),
        grotto_exporters::EncodeError::MalformedMesh
    ));
    let mut broken = quad();
    broken.normals.pop();
    assert!(matches!(
        document(&broken, None, None).unwrap_err(),
        grotto_exporters::EncodeError::MalformedMesh
    ));
}

#[test]
fn separate_gltf_refers_to_its_bin_by_an_escaped_uri() {
    let dir = std::env::temp_dir().join(format!("grotto-formats-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let stem = dir.join("my mesh#1");
    let files =
        grotto_exporters::gltf::export_mesh(&quad(), &stem, None, Container::Separate).unwrap();
    assert_eq!(files.len(), 2);
    let text = std::fs::read_to_string(&files[0]).unwrap();
    assert!(text.contains("\"uri\": \"my%20mesh%231.bin\""), "{text}");
    let (doc, buffers, _) = gltf::import(&files[0]).unwrap();
    assert_eq!(doc.meshes().count(), 1);
    assert_eq!(buffers[0].len() % 4, 0);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_write_into_a_missing_folder_names_the_file_and_leaves_nothing() {
    let path = std::env::temp_dir().join("grotto-no-such-dir/sub/x.png");
    let e = write_atomic(&path, b"x").unwrap_err();
    assert!(matches!(e, ExportError::Io { .. }));
    assert!(
        e.to_string().contains("grotto-no-such-dir/sub/x.png"),
        "{e}"
    );
    assert!(!path.exists());
}
