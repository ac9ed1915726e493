//! Rewrites project files in canonical form (what the editor saves, what
//! `tests/samples.rs` requires), refusing any file that loads with warnings.
//!
//! `cargo run -p grotto-graph --example canonical -- FILE.json…` (samples/build/scenes.py runs it)

#![allow(clippy::print_stderr)] // reason: a command-line example reports on stderr

use std::path::Path;

use grotto_graph::project;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let files: Vec<String> = std::env::args().skip(1).collect();
    if files.is_empty() {
        return Err("usage: canonical FILE.json…".into());
    }
    for file in files {
        let path = Path::new(&file);
        let loaded = project::load(path)?;
        if !loaded.warnings.is_empty() {
            return Err(format!("{file}: {:?}", loaded.warnings).into());
        }
        std::fs::write(path, project::to_string(&loaded.graph))?;
        eprintln!("{file}: canonical");
    }
    Ok(())
}
