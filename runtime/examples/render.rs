//! Renders a small texture tree with the runtime alone and writes the results as PNGs.
//!
//! `cargo run --release -p grotto-runtime --example render -- [OUT_DIR] [SIZE]`
//!
//! The tree is a thesis-style stone texture: midpoint noise and a Voronoi distance field,
//! combined, coloured by a gradient, with a normal map of the same height; and a procedural sky.
//! It prints the program's disassembly and size, so you can see what an intro would embed.

#![allow(clippy::print_stdout)] // reason: a command-line example reports on stdout

use std::path::PathBuf;
use std::time::Instant;

use grotto_runtime::disasm::disassemble;
use grotto_runtime::{Encoder, Executor, Limits, ParamValue, Program, Value, ops};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out_dir = PathBuf::from(args.next().unwrap_or_else(|| "target/render".into()));
    let size: u32 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(512);
    let op = |name: &str| ops::by_name(name).ok_or_else(|| format!("no operator {name}"));

    let mut e = Encoder::new();
    e.size(2, [size, size, 1]);
    e.op(
        op("midpoint")?,
        0,
        &[
            ParamValue::Num(7.0),
            ParamValue::Num(1.75),
            ParamValue::Num(1.0),
        ],
    )?;
    e.op(
        op("voronoi")?,
        0,
        &[
            ParamValue::Num(3.0),
            ParamValue::Num(24.0),
            ParamValue::Num(2.0),
        ],
    )?;
    // Height: midpoint noise shaped by the Voronoi cells.
    e.op_defaults(op("multiply")?, 0)?;
    e.store(0);
    let stops = [
        [0.0, 0.10, 0.09, 0.08, 1.0],
        [0.35, 0.35, 0.31, 0.27, 1.0],
        [0.7, 0.62, 0.58, 0.52, 1.0],
        [1.0, 0.9, 0.88, 0.84, 1.0],
    ];
    e.op(
        op("gradient")?,
        0,
        &[ParamValue::Stops(&stops), ParamValue::Num(1.0)],
    )?;
    e.output();
    e.take(0);
    e.op(op("normal_map")?, 0, &[ParamValue::Num(2.0)])?;
    e.output();
    e.size(2, [size / 2, size / 2, 1]);
    e.op_defaults(op("sky")?, 0)?;
    e.op_defaults(op("sun")?, 0)?;
    e.op_defaults(op("clouds")?, 0)?;
    e.output();
    let bytes = e.finish();

    let program = Program::load(&bytes, &Limits::default())?;
    print!("{}", disassemble(program.program()));
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let start = Instant::now();
    let outputs = Executor::with_threads(threads).run(&program)?;
    println!(
        "; ran in {:.1} ms on {threads} threads",
        start.elapsed().as_secs_f64() * 1e3
    );

    std::fs::create_dir_all(&out_dir)?;
    for (i, (value, name)) in outputs
        .iter()
        .zip(["stone", "stone_normal", "sky"])
        .enumerate()
    {
        let path = out_dir.join(format!("{i}_{name}.png"));
        write_png(&path, value)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

/// 8-bit RGBA; cube maps as the six faces side by side (+X −X +Y −Y +Z −Z).
fn write_png(path: &std::path::Path, value: &Value) -> Result<(), Box<dyn std::error::Error>> {
    let (w, h, px) = grotto_runtime::preview::to_rgba8(value).ok_or("meshes have no picture")?;
    let file = std::io::BufWriter::new(std::fs::File::create(path)?);
    let mut enc = png::Encoder::new(file, w, h);
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    enc.write_header()?.write_image_data(&px)?;
    Ok(())
}
