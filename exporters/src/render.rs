//! What the command line and the editor share above the single-format writers: exporting any
//! value (texture or mesh) under one stem, scaling a graph to a target resolution, and turning
//! output names into file names.

use std::path::{Path, PathBuf};

use grotto_graph::{Graph, Size};
use grotto_runtime::Value;

use crate::ExportError;
use crate::gltf::{Container, Material, export_mesh};
use crate::texture::{TextureOptions, export_texture};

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

/// Unique file stems for the graph's outputs, in order: the output names made safe, with
/// `_2`, `_3`… appended to repeats.
pub fn output_stems(graph: &Graph) -> Vec<String> {
    let mut seen: Vec<String> = Vec::new();
    graph
        .outputs
        .iter()
        .map(|o| {
            let base = file_stem(&o.name);
            let mut stem = base.clone();
            let mut n = 2;
            while seen.iter().any(|s| s.eq_ignore_ascii_case(&stem)) {
                stem = format!("{base}_{n}");
                n += 1;
            }
            seen.push(stem.clone());
            stem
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
    use grotto_graph::{Node, Output};

    #[test]
    fn stems_are_safe_and_unique() {
        assert_eq!(file_stem("a/b:c"), "a_b_c");
        assert_eq!(file_stem(".."), "output");
        assert_eq!(file_stem("  "), "output");
        let mut g = Graph::new();
        let n = g.add(Node::new("perlin"));
        for name in ["rock", "Rock", "rock", "x/y"] {
            g.outputs.push(Output {
                name: name.into(),
                node: n,
            });
        }
        assert_eq!(output_stems(&g), ["rock", "Rock_2", "rock_3", "x_y"]);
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
