//! `grotto`: compile, run, render, inspect and embed Grotto programs without the editor.
//!
//! Exit status 0 on success and 1 on any user error (a missing or bad file, an invalid graph,
//! invalid bytecode, a bad argument), with one line on stderr naming the file and, where there is
//! one, the line and column or the byte offset.

#![allow(clippy::print_stdout, clippy::print_stderr)] // reason: a command line reports on stdout and stderr

mod commands;
mod features;
mod frame;
mod info;
mod ops;
mod progress;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand, ValueEnum};

use grotto_exporters::{CubeLayout, ImageFormat, VolumeLayout};
use grotto_runtime::Limits;

/// A user error: one line, already naming the file it concerns.
#[derive(Debug)]
pub struct CliError(pub String);

impl CliError {
    pub fn at(path: &Path, message: impl std::fmt::Display) -> Self {
        CliError(format!("{}: {message}", path.display()))
    }
}

impl From<grotto_exporters::ExportError> for CliError {
    fn from(e: grotto_exporters::ExportError) -> Self {
        CliError(e.to_string())
    }
}

impl From<grotto_graph::ProjectError> for CliError {
    fn from(e: grotto_graph::ProjectError) -> Self {
        CliError(e.to_string())
    }
}

pub type Result<T> = std::result::Result<T, CliError>;

#[derive(Parser, Debug)]
#[command(
    name = "grotto",
    version,
    about = "Compile, run, render, inspect and embed Grotto procedural-content programs",
    after_help = "Projects are the editor's .json files; programs are compiled bytecode (.gbc)."
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum FormatArg {
    Png8,
    Png16,
    Exr,
    Exr16,
}

impl From<FormatArg> for ImageFormat {
    fn from(f: FormatArg) -> Self {
        match f {
            FormatArg::Png8 => ImageFormat::Png8,
            FormatArg::Png16 => ImageFormat::Png16,
            FormatArg::Exr => ImageFormat::Exr,
            FormatArg::Exr16 => ImageFormat::Exr16,
        }
    }
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum CubeArg {
    /// Six files, one per face (_px _nx _py _ny _pz _nz).
    Faces,
    /// One 4×3 horizontal cross.
    Cross,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum VolumeArg {
    /// One file per z slice (_z000, _z001, …).
    Slices,
    /// One image with the slices stacked top to bottom.
    Stack,
}

/// Options shared by `run` and `render` for how results become files.
#[derive(clap::Args, Debug, Clone)]
pub struct Layout {
    /// How cube maps are written.
    #[arg(long, value_enum, default_value = "faces")]
    cube: CubeArg,
    /// How 3D textures are written.
    #[arg(long, value_enum, default_value = "slices")]
    volume: VolumeArg,
    /// Write meshes as .gltf + .bin instead of .glb.
    #[arg(long)]
    gltf: bool,
}

impl Layout {
    fn cube(&self) -> CubeLayout {
        match self.cube {
            CubeArg::Faces => CubeLayout::Faces,
            CubeArg::Cross => CubeLayout::Cross,
        }
    }

    fn volume(&self) -> VolumeLayout {
        match self.volume {
            VolumeArg::Slices => VolumeLayout::Slices,
            VolumeArg::Stack => VolumeLayout::Stack,
        }
    }
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum LimitsArg {
    /// What a preview or an intro could want.
    Default,
    /// Larger, for offline (batch) renders.
    Batch,
}

/// The resource limits a program must fit (checked before it runs), for every command that
/// compiles, validates or runs one.
#[derive(clap::Args, Debug, Clone)]
pub struct LimitArgs {
    /// Resource limits: `default` bounds a run to what a preview or an intro could want,
    /// `batch` allows long offline runs (figures below).
    #[arg(long, value_enum, default_value = "default")]
    limits: LimitsArg,
    /// Most work a program may need (fuel: output samples × work per sample), instead of the
    /// preset's.
    #[arg(long, value_name = "N")]
    max_fuel: Option<u64>,
    /// Most memory a program may hold at once, in MiB, instead of the preset's.
    #[arg(long, value_name = "MIB")]
    max_memory: Option<u64>,
}

impl LimitArgs {
    pub fn limits(&self) -> Result<Limits> {
        let mut limits = match self.limits {
            LimitsArg::Default => Limits::default(),
            LimitsArg::Batch => Limits::batch(),
        };
        if let Some(fuel) = self.max_fuel {
            if fuel == 0 {
                return Err(CliError("--max-fuel: must be at least 1".into()));
            }
            limits.max_fuel = fuel;
        }
        if let Some(mib) = self.max_memory {
            limits.max_bytes = mib.checked_mul(1 << 20).filter(|b| *b > 0).ok_or_else(|| {
                CliError(format!(
                    "--max-memory {mib}: must be 1 to {} MiB",
                    u64::MAX >> 20
                ))
            })?;
        }
        Ok(limits)
    }
}

/// The figures of the presets, for `--help`.
fn limits_help() -> String {
    let line = |name: &str, l: &Limits| {
        format!(
            "  {name:<8} fuel {}, memory {} MiB, sizes up to {}×{}×{}, programs up to {} bytes",
            l.max_fuel,
            l.max_bytes >> 20,
            l.max_width,
            l.max_height,
            l.max_depth,
            l.max_program_bytes
        )
    };
    format!(
        "Limits (--limits; a program over them is refused before it runs):\n{}\n{}",
        line("default", &Limits::default()),
        line("batch", &Limits::batch())
    )
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Compile a project to bytecode and print its size, raw and packed.
    Compile {
        /// The project (.json).
        project: PathBuf,
        /// The bytecode file to write (.gbc).
        #[arg(short, long)]
        output: PathBuf,
        /// Print a machine-readable summary.
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        limits: LimitArgs,
        #[command(flatten)]
        force: Force,
    },
    /// Run bytecode with the runtime alone and write every output: 16-bit PNGs for textures,
    /// one PNG per slice for 3D textures, six faces for cube maps, .glb for meshes.
    Run {
        /// The program (.gbc).
        program: PathBuf,
        /// The folder to write into (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// Threads to run on (default: all cores); results never depend on it.
        #[arg(long)]
        threads: Option<usize>,
        #[command(flatten)]
        layout: Layout,
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        limits: LimitArgs,
        #[command(flatten)]
        force: Force,
    },
    /// Compile a project, run it and export its outputs under their names.
    Render {
        /// The project (.json).
        project: PathBuf,
        /// The folder to write into (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// Scale the graph so its largest axis is N samples (every node's size scales alike).
        #[arg(long, value_name = "N")]
        size: Option<u32>,
        /// Image format of textures.
        #[arg(long, value_enum, default_value = "png16")]
        format: FormatArg,
        /// Threads to run on (default: all cores); results never depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Embed this texture output as the base colour of every mesh output.
        #[arg(long, value_name = "OUTPUT")]
        mesh_texture: Option<String>,
        #[command(flatten)]
        layout: Layout,
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        limits: LimitArgs,
        #[command(flatten)]
        force: Force,
    },
    /// Print the text disassembly of a program.
    Disasm {
        /// The program (.gbc).
        program: PathBuf,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// Print bytes per node (raw and packed), per operator class and in total, and each
    /// output's size and triangle count.
    Info {
        /// A project (.json) or a program (.gbc).
        input: PathBuf,
        /// Report meshes' triangle bounds instead of running the program to count them.
        #[arg(long)]
        no_run: bool,
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// Print what is on screen at the given times: camera, objects, particles, captions, fade
    /// (the frame description the renderer draws), for a project or program with a timeline or
    /// scene output.
    Frame {
        /// A project (.json) or a program (.gbc).
        input: PathBuf,
        /// Seconds from the start; repeat for several frames.
        #[arg(
            long = "time",
            value_name = "SECONDS",
            default_value = "0",
            num_args = 1
        )]
        times: Vec<f32>,
        /// Threads to run the program on; frames never depend on it.
        #[arg(long)]
        threads: Option<usize>,
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// Write a C header with the program as a byte array and its size.
    ExportC {
        /// The program (.gbc).
        program: PathBuf,
        /// The header to write (.h).
        #[arg(short, long)]
        output: PathBuf,
        /// The array's name, a C identifier (default: made from the program's file stem).
        #[arg(long)]
        name: Option<String>,
        #[command(flatten)]
        limits: LimitArgs,
        #[command(flatten)]
        force: Force,
    },
    /// Print the operators a program uses as the cargo features of grotto-runtime that compile
    /// only those in: `cargo build --no-default-features --features "$(grotto features P)"`.
    Features {
        /// A project (.json) or a program (.gbc).
        input: PathBuf,
        /// How to print them.
        #[arg(long, value_enum, default_value = "cargo")]
        format: features::FeaturesFormat,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// List the operators a project's nodes may be, or show one: its inputs, and its parameters
    /// with their ranges and defaults as project files write them.
    Ops {
        /// An operator's name (e.g. `perlin`, `terrain_material`); without it, all of them.
        name: Option<String>,
    },
    /// Write a Rust snippet with the program as a static byte array.
    ExportRust {
        /// The program (.gbc).
        program: PathBuf,
        /// The file to write (.rs).
        #[arg(short, long)]
        output: PathBuf,
        /// The static's name, an identifier (default: made from the program's file stem).
        #[arg(long)]
        name: Option<String>,
        #[command(flatten)]
        limits: LimitArgs,
        #[command(flatten)]
        force: Force,
    },
}

/// Whether existing projects may be overwritten.
#[derive(clap::Args, Debug, Clone, Copy)]
pub struct Force {
    /// Overwrite output files that are Grotto projects (an input is never overwritten).
    #[arg(long)]
    force: bool,
}

fn threads(n: Option<usize>) -> Result<usize> {
    match n {
        Some(0) => Err(CliError("--threads: must be at least 1".into())),
        Some(n) => Ok(n.min(256)),
        None => Ok(std::thread::available_parallelism().map_or(1, |n| n.get())),
    }
}

fn dispatch(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Compile {
            project,
            output,
            json,
            limits,
            force,
        } => commands::compile(&project, &output, json, &limits.limits()?, force.force),
        Command::Run {
            program,
            out,
            threads: t,
            layout,
            json,
            limits,
            force,
        } => commands::run(
            &program,
            &commands::RunArgs {
                out,
                threads: threads(t)?,
                layout,
                json,
                limits: limits.limits()?,
                force: force.force,
            },
        ),
        Command::Render {
            project,
            out,
            size,
            format,
            threads: t,
            mesh_texture,
            layout,
            json,
            limits,
            force,
        } => commands::render(
            &project,
            &commands::RenderArgs {
                out,
                size,
                format: format.into(),
                threads: threads(t)?,
                mesh_texture,
                layout,
                json,
                limits: limits.limits()?,
                force: force.force,
            },
        ),
        Command::Disasm { program, limits } => commands::disasm(&program, &limits.limits()?),
        Command::Info {
            input,
            no_run,
            json,
            limits,
        } => info::info(&input, !no_run, json, &limits.limits()?),
        Command::Frame {
            input,
            times,
            threads: t,
            json,
            limits,
        } => frame::frame(&input, &times, threads(t)?, json, &limits.limits()?),
        Command::ExportC {
            program,
            output,
            name,
            limits,
            force,
        } => commands::export_source(
            &program,
            &output,
            name,
            commands::Language::C,
            &limits.limits()?,
            force.force,
        ),
        Command::Ops { name } => ops::ops(name.as_deref()),
        Command::Features {
            input,
            format,
            limits,
        } => features::features(&input, format, &limits.limits()?),
        Command::ExportRust {
            program,
            output,
            name,
            limits,
            force,
        } => commands::export_source(
            &program,
            &output,
            name,
            commands::Language::Rust,
            &limits.limits()?,
            force.force,
        ),
    }
}

fn main() -> ExitCode {
    std::panic::set_hook(Box::new(|info| {
        eprintln!("grotto: internal error (a bug; please report it): {info}");
    }));
    let mut command = Cli::command().after_long_help(limits_help());
    for name in [
        "compile",
        "run",
        "render",
        "disasm",
        "info",
        "export-c",
        "export-rust",
    ] {
        command = command.mut_subcommand(name, |c| c.after_long_help(limits_help()));
    }
    let cli = match command
        .try_get_matches()
        .and_then(|m| Cli::from_arg_matches(&m))
    {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            let code = match e.kind() {
                ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => 0,
                _ => 1,
            };
            // Printing the usage can only fail on a closed stream; the exit status still tells.
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    match dispatch(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(CliError(message)) => {
            eprintln!("grotto: {message}");
            ExitCode::from(1)
        }
    }
}
