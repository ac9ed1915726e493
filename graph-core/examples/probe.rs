//! Prints where a volume is air: for a grid of columns (object-space x, z: samples over the
//! largest axis, as meshes and simulations use them), the y intervals where the density is
//! below the threshold. A helper for placing cameras, emitters and anchors in cave samples.
//!
//! `cargo run -p grotto-graph --example probe -- FILE.json NODE_NAME THRESHOLD [COLUMNS | X,Z…]`
//! (a number: that many columns a side; pairs such as `0.4,0.6`: those columns)

#![allow(clippy::print_stdout)] // reason: a command-line example reports on stdout

use std::path::Path;

use grotto_graph::{Evaluator, project};
use grotto_runtime::sample::Sampler;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [file, name, threshold, rest @ ..] = args.as_slice() else {
        return Err("usage: probe FILE.json NODE_NAME THRESHOLD [COLUMNS]".into());
    };
    let threshold: f32 = threshold.parse()?;
    let pairs: Vec<[f32; 2]> = rest
        .iter()
        .filter_map(|a| a.split_once(','))
        .map(|(x, z)| Ok::<_, std::num::ParseFloatError>([x.parse()?, z.parse()?]))
        .collect::<Result<_, _>>()?;
    let columns: usize = match rest.first() {
        Some(c) if pairs.is_empty() => c.parse()?,
        _ => 16,
    };
    let g = project::load(Path::new(file))?.graph;
    let (&id, _) = g
        .nodes
        .iter()
        .find(|(_, n)| n.name.as_deref() == Some(name.as_str()))
        .ok_or("no node of that name")?;
    let mut evaluator = Evaluator::new(1 << 30, 2);
    let v = evaluator.evaluate(&g, id, None, None, &mut |_, _| {})?;
    let field = v.value.field().ok_or("not a field")?;
    let size = field.shape().size;
    let n = size.iter().copied().max().unwrap_or(1) as f32;
    let s = Sampler::new(field, 0);
    println!(
        "size {size:?}; y spans 0..{:.4} in object space",
        size[1] as f32 / n
    );
    let grid: Vec<[f32; 2]> = (0..columns * columns)
        .map(|k| {
            let (i, j) = (k % columns, k / columns);
            [
                (i as f32 + 0.5) / columns as f32 * size[0] as f32 / n,
                (j as f32 + 0.5) / columns as f32 * size[2] as f32 / n,
            ]
        })
        .collect();
    {
        for [x, z] in if pairs.is_empty() { grid } else { pairs } {
            let mut line = format!("x {x:.3} z {z:.3}:");
            let mut start: Option<f32> = None;
            let steps = size[1] * 4;
            for k in 0..=steps {
                let y = k as f32 / 4.0 / n;
                let air = k < steps && s.value(s.from_mesh([x, y, z])) < threshold;
                match (air, start) {
                    (true, None) => start = Some(y),
                    (false, Some(y0)) => {
                        line += &format!(" [{y0:.3}, {y:.3}]");
                        start = None;
                    }
                    _ => {}
                }
            }
            println!("{line}");
        }
    }
    Ok(())
}
