//! What the command line and the editor share above the single-format writers: exporting any
//! value (texture or mesh) under one stem, scaling a graph to a target resolution, and turning
//! output names into file names.

use std::path::{Path, PathBuf};

use std::collections::BTreeSet;

use grotto_graph::{Graph, Size};
use grotto_runtime::{Value, ValueType};

use crate::ExportError;
use crate::gltf::{Container, Material, export_mesh};
use crate::texture::{TextureOptions, export_texture, suffixes};

/// How values become files.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportOptions {
    pub texture: TextureOptions,
    pub mesh: Container,
    /// The material meshes get (with its optional texture); `None` = no material.
    pub material: Option<Material>,
}

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions {
            texture: TextureOptions::default(),
            mesh: Container::Binary,
            material: None,
        }
    }
}

/// Writes a value under `stem` (textures as images, meshes as glTF) and returns the paths.
pub fn export_value(
    value: &Value,
    stem: &Path,
    options: &ExportOptions,
) -> Result<Vec<PathBuf>, ExportError> {
    match value {
        Value::Mesh(mesh) => export_mesh(mesh, stem, options.material.as_ref(), options.mesh),
        _ => export_texture(value, stem, &options.texture),
    }
}

/// A file-name stem for an output name: path separators, control characters and characters
/// that some file systems refuse become `_`; never empty, never `.` or `..`.
pub fn file_stem(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_control() || "/\\:*?\"<>|".contains(c) {
                '_'
            } else {
                c
            }
        })
        .collect();
    let s = s.trim().to_string();
    if s.is_empty() || s.chars().all(|c| c == '.') {
        "output".into()
    } else {
        s
    }
}

/// The files [`export_value`] writes for a value of type `ty` under `stem`, in order. For a mesh
/// as `.gltf`, the `.bin` is listed even though a mesh without triangles needs none.
pub fn planned_files(ty: &ValueType, stem: &Path, options: &ExportOptions) -> Vec<PathBuf> {
    let with = |suffix: &str, ext: &str| {
        let mut s = stem.as_os_str().to_os_string();
        s.push(suffix);
        s.push(".");
        s.push(ext);
        PathBuf::from(s)
    };
    if ty.kind.is_scene_part() {
        // Scene parts are played (`grotto frame`, the player), not written as files.
        return Vec::new();
    }
    match suffixes(ty, options.texture.cube, options.texture.volume) {
        Some(list) => list
            .iter()
            .map(|s| with(s, options.texture.format.extension()))
            .collect(),
        None => match options.mesh {
            Container::Binary => vec![with("", "glb")],
            Container::Separate => vec![with("", "gltf"), with("", "bin")],
        },
    }
}

/// One output of a render, planned before anything is computed or written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PlannedOutput {
    /// The output's name in the graph.
    pub name: String,
    /// The file stem it is written under (its name made safe, and unique).
    pub stem: String,
    /// Every file it will write, in order.
    pub files: Vec<PathBuf>,
}

impl PlannedOutput {
    /// Whether the stem differs from the output's name made safe (a clash made it unique).
    pub fn renamed(&self) -> bool {
        self.stem != file_stem(&self.name)
    }
}

/// Every file of every output, planned together so no two outputs write the same file: an
/// output whose files would clash with an earlier output's gets `_2`, `_3`, … appended to its
/// stem. That covers two outputs of one name and suffix clashes — a 3D output `caustics` writes
/// `caustics_z005.png`, which an output named `caustics_z005` would overwrite. File names are
/// compared ignoring case, as some file systems do.
pub fn plan_outputs(
    outputs: &[(String, ValueType)],
    dir: &Path,
    options: &ExportOptions,
) -> Vec<PlannedOutput> {
    let mut taken: BTreeSet<String> = BTreeSet::new();
    let key = |p: &Path| {
        p.file_name()
            .map(|n| n.to_string_lossy().to_lowercase())
            .unwrap_or_default()
    };
    outputs
        .iter()
        .map(|(name, ty)| {
            let base = file_stem(name);
            let mut stem = base.clone();
            let mut n = 2u64;
            let files = loop {
                let files = planned_files(ty, &dir.join(&stem), options);
                if files.iter().all(|f| !taken.contains(&key(f))) {
                    break files;
                }
                stem = format!("{base}_{n}");
                n += 1;
            };
            taken.extend(files.iter().map(|f| key(f)));
            PlannedOutput {
                name: name.clone(),
                stem,
                files,
            }
        })
        .collect()
}

/// Scales every size in the graph (its default size and the nodes' own) by the factor that makes
/// the largest axis of the graph's default size `target`. Operators take sizes as fractions of
/// the texture, so the result is the same picture at another resolution. Axes stay at least 1;
/// `None` when `target` is 0.
pub fn resize(graph: &mut Graph, target: u32) -> Option<()> {
    if target == 0 {
        return None;
    }
    let largest = graph.size.axes().iter().copied().max().unwrap_or(1).max(1);
    graph.size = scale_size(graph.size, target, largest);
    for node in graph.nodes.values_mut() {
        node.size = node.size.map(|s| scale_size(s, target, largest));
    }
    Some(())
}

/// `s` with each axis scaled by `target / largest`, rounded, at least 1.
fn scale_size(s: Size, target: u32, largest: u32) -> Size {
    let mut out = s;
    for a in out.size.iter_mut().take(usize::from(s.dims.clamp(1, 3))) {
        let v = (u64::from(*a) * u64::from(target) + u64::from(largest) / 2) / u64::from(largest);
        *a = v.clamp(1, u64::from(u32::MAX)) as u32;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::texture::{CubeLayout, VolumeLayout};
    use grotto_graph::Node;
    use grotto_runtime::Shape;

    fn planned(outputs: &[(&str, ValueType)], options: &ExportOptions) -> Vec<PlannedOutput> {
        let list: Vec<(String, ValueType)> =
            outputs.iter().map(|(n, t)| (n.to_string(), *t)).collect();
        plan_outputs(&list, Path::new("out"), options)
    }

    fn file_names(plan: &[PlannedOutput]) -> Vec<String> {
        plan.iter()
            .flat_map(|p| &p.files)
            .map(|f| f.file_name().unwrap().to_string_lossy().into_owned())
            .collect()
    }

    #[test]
    fn stems_are_safe_and_unique() {
        assert_eq!(file_stem("a/b:c"), "a_b_c");
        assert_eq!(file_stem(".."), "output");
        assert_eq!(file_stem("  "), "output");
        let grey = ValueType::field(Shape::d2(4, 4, 1));
        let plan = planned(
            &[
                ("rock", grey),
                ("Rock", grey),
                ("rock", grey),
                ("x/y", grey),
            ],
            &ExportOptions::default(),
        );
        let stems: Vec<&str> = plan.iter().map(|p| p.stem.as_str()).collect();
        assert_eq!(stems, ["rock", "Rock_2", "rock_3", "x_y"]);
        assert_eq!(
            plan.iter().map(PlannedOutput::renamed).collect::<Vec<_>>(),
            [false, true, true, false]
        );
    }

    #[test]
    fn suffixed_files_never_clash_with_other_outputs() {
        let volume = ValueType::field(Shape::new(3, [8, 8, 32], 1));
        let grey = ValueType::field(Shape::d2(8, 8, 1));
        let cube = ValueType::cube(8, 3);
        let mesh = ValueType::mesh(1, 3);
        let outputs = [
            ("caustics", volume),
            ("caustics_z005", grey),
            ("sky", cube),
            ("SKY_px", grey),
            ("cave", mesh),
            ("cave", grey),
        ];
        for mesh_container in [Container::Binary, Container::Separate] {
            let options = ExportOptions {
                mesh: mesh_container,
                ..ExportOptions::default()
            };
            let plan = planned(&outputs, &options);
            let names = file_names(&plan);
            let mut lower: Vec<String> = names.iter().map(|n| n.to_lowercase()).collect();
            lower.sort();
            lower.dedup();
            assert_eq!(lower.len(), names.len(), "no file planned twice: {names:?}");
            assert_eq!(plan[0].files.len(), 32);
            assert!(names.contains(&"caustics_z005.png".to_string()));
            assert_eq!(plan[1].stem, "caustics_z005_2");
            assert_eq!(plan[3].stem, "SKY_px_2");
            // A mesh's .glb or .gltf does not clash with a texture's .png of the same stem.
            assert_eq!(plan[5].stem, "cave");
        }
    }

    #[test]
    fn export_writes_exactly_the_planned_files() {
        let dir = std::env::temp_dir().join(format!("grotto-plan-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let field = |dims: u8, size: [u32; 3], channels: u8| {
            let shape = Shape::new(dims, size, channels);
            let n = shape.values().unwrap() as usize;
            grotto_runtime::Field::from_vec(shape, (0..n).map(|i| (i % 7) as f32 / 7.0).collect())
                .unwrap()
        };
        let quad = grotto_runtime::field::Mesh {
            positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            normals: vec![[0.0, 0.0, 1.0]; 3],
            indices: vec![0, 1, 2],
            ..Default::default()
        };
        let values = [
            Value::Field(field(1, [16, 1, 1], 1)),
            Value::Field(field(2, [4, 4, 1], 3)),
            Value::Field(field(3, [4, 4, 12], 2)),
            Value::Cube(field(3, [4, 4, 6], 4)),
            Value::Mesh(quad),
            Value::Mesh(Default::default()),
        ];
        for value in &values {
            for (cube, volume, mesh) in [
                (CubeLayout::Faces, VolumeLayout::Slices, Container::Binary),
                (CubeLayout::Cross, VolumeLayout::Stack, Container::Separate),
            ] {
                let options = ExportOptions {
                    texture: TextureOptions {
                        cube,
                        volume,
                        ..TextureOptions::default()
                    },
                    mesh,
                    material: None,
                };
                let stem = dir.join("v");
                let written = export_value(value, &stem, &options).unwrap();
                let plan = planned_files(&value.value_type(), &stem, &options);
                assert!(!written.is_empty());
                assert_eq!(
                    written[..],
                    plan[..written.len()],
                    "{:?}",
                    value.value_type()
                );
                // Only a mesh without triangles leaves its planned .bin unwritten.
                let empty_mesh = value.mesh().is_some_and(|m| m.indices.is_empty());
                assert_eq!(
                    written.len() == plan.len(),
                    !(empty_mesh && mesh == Container::Separate)
                );
                for f in &written {
                    std::fs::remove_file(f).unwrap();
                }
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn resize_scales_every_size_by_one_factor() {
        let mut g = Graph::new();
        g.size = Size::d2(512, 256);
        let n = g.add(Node::new("perlin").sized(Size::d2(128, 64)));
        resize(&mut g, 1024).unwrap();
        assert_eq!(g.size, Size::d2(1024, 512));
        assert_eq!(g.nodes[&n].size, Some(Size::d2(256, 128)));
        resize(&mut g, 1).unwrap();
        assert_eq!(g.size, Size::d2(1, 1));
        assert!(resize(&mut g, 0).is_none());
    }
}
