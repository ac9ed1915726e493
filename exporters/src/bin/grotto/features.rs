//! `grotto features`: the operators a program uses, as the cargo features of `grotto-runtime`
//! that compile exactly those in, so an intro links only what it runs.
//!
//! The features are derived from the operator list (`op-` + the operator's name, see
//! `grotto_runtime::ops::feature`), so they cannot drift from it; the runtime's tests check that
//! its `Cargo.toml` declares one feature per operator.

use std::io::Read;
use std::path::Path;

use clap::ValueEnum;
use grotto_runtime::{Limits, ValidatedProgram};

use crate::commands::{compile_graph, load_program, load_project};
use crate::{CliError, Result};

/// How the list is printed.
#[derive(Clone, Copy, Debug, Default, ValueEnum)]
pub enum FeaturesFormat {
    /// One line for `cargo build --no-default-features --features "$(grotto features …)"`:
    /// `grotto-runtime/op-perlin,grotto-runtime/op-voronoi`.
    #[default]
    Cargo,
    /// A `features = [...]` line for a `grotto-runtime` dependency in a Cargo.toml.
    Toml,
    /// One operator name per line.
    Names,
}

/// Prints the features of the program in `path` (a project or compiled bytecode).
pub fn features(path: &Path, format: FeaturesFormat, limits: &Limits) -> Result<()> {
    print!("{}", features_text(&load(path, limits)?, format));
    Ok(())
}

fn load(path: &Path, limits: &Limits) -> Result<ValidatedProgram> {
    // The magic decides; the loaders read the whole file themselves.
    let mut magic = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| {
            f.take(grotto_runtime::MAGIC.len() as u64)
                .read_to_end(&mut magic)
        })
        .map_err(|e| CliError::at(path, e))?;
    if magic == grotto_runtime::MAGIC {
        return Ok(load_program(path, limits)?.1);
    }
    let graph = load_project(path)?;
    Ok(compile_graph(path, &graph, limits)?.program)
}

/// The text `grotto features` prints, newline-terminated.
pub fn features_text(program: &ValidatedProgram, format: FeaturesFormat) -> String {
    let used = grotto_runtime::ops::used_by(program.program());
    let features: Vec<String> = used
        .iter()
        .map(|d| grotto_runtime::ops::feature(d))
        .collect();
    match format {
        FeaturesFormat::Cargo => {
            let qualified: Vec<String> = features
                .iter()
                .map(|f| format!("grotto-runtime/{f}"))
                .collect();
            format!("{}\n", qualified.join(","))
        }
        FeaturesFormat::Toml => {
            let quoted: Vec<String> = features.iter().map(|f| format!("{f:?}")).collect();
            format!("features = [{}]\n", quoted.join(", "))
        }
        FeaturesFormat::Names => used.iter().map(|d| format!("{}\n", d.name)).collect(),
    }
}
