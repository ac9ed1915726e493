//! Renders every output of every sample project to 8-bit PNGs, for looking at (scene samples
//! are named, not drawn: `grotto-player` plays them).
//!
//! `cargo run --release -p grotto-graph --example render_samples -- [OUT_DIR]`

#![allow(clippy::print_stdout)] // reason: a command-line example reports on stdout

use std::path::{Path, PathBuf};

use grotto_graph::{Evaluator, project};
use grotto_runtime::Value;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "target/samples".into()),
    );
    std::fs::create_dir_all(&out)?;
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../samples");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    paths.sort();
    let mut evaluator = Evaluator::new(
        1 << 30,
        std::thread::available_parallelism().map_or(1, |n| n.get()),
    );
    for path in paths {
        let g = project::load(&path)?.graph;
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_default();
        for o in &g.outputs {
            let v = evaluator.evaluate(&g, o.node, None, None, &mut |_, _| {})?;
            if let Some(m) = v.value.mesh() {
                println!(
                    "{stem}/{}: mesh of {} triangles, {} vertices",
                    o.name,
                    m.triangle_count(),
                    m.vertex_count()
                );
                continue;
            }
            let kind = v.value.kind();
            if kind.is_scene_part() {
                // Scenes and timelines are played (grotto-player), not drawn as a picture.
                println!(
                    "{stem}/{}: {}, played by grotto-player",
                    o.name,
                    kind.text()
                );
                continue;
            }
            let file = out.join(format!("{stem}_{}.png", o.name));
            write_png(&file, &v.value)?;
            println!("{}", file.display());
        }
    }
    Ok(())
}

/// The runtime's preview layout (2D as is, 1D as a strip, 3D as slices, cubes as six faces).
fn write_png(path: &Path, value: &Value) -> Result<(), Box<dyn std::error::Error>> {
    let (w, h, px) = grotto_runtime::preview::to_rgba8(value).ok_or("meshes have no picture")?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(std::fs::File::create(path)?), w, h);
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    enc.write_header()?.write_image_data(&px)?;
    Ok(())
}
