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
mod progress;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

use grotto_exporters::{CubeLayout, ImageFormat, VolumeLayout};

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
    },
    /// Print the text disassembly of a program.
    Disasm {
        /// The program (.gbc).
        program: PathBuf,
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
    },
    /// Write a C header with the program as a byte array and its size.
    ExportC {
        /// The program (.gbc).
        program: PathBuf,
        /// The header to write (.h).
        #[arg(short, long)]
        output: PathBuf,
        /// The array's name (default: the program's file stem).
        #[arg(long)]
        name: Option<String>,
    },
    /// Print the operators a program uses as the cargo features of grotto-runtime that compile
    /// only those in: `cargo build --no-default-features --features "$(grotto features P)"`.
    Features {
        /// A project (.json) or a program (.gbc).
        input: PathBuf,
        /// How to print them.
        #[arg(long, value_enum, default_value = "cargo")]
        format: features::FeaturesFormat,
    },
    /// Write a Rust snippet with the program as a static byte array.
    ExportRust {
        /// The program (.gbc).
        program: PathBuf,
        /// The file to write (.rs).
        #[arg(short, long)]
        output: PathBuf,
        /// The static's name (default: the program's file stem).
        #[arg(long)]
        name: Option<String>,
    },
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
        } => commands::compile(&project, &output, json),
        Command::Run {
            program,
            out,
            threads: t,
            layout,
            json,
        } => commands::run(&program, &out, threads(t)?, &layout, json),
        Command::Render {
            project,
            out,
            size,
            format,
            threads: t,
            mesh_texture,
            layout,
            json,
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
            },
        ),
        Command::Disasm { program } => commands::disasm(&program),
        Command::Info {
            input,
            no_run,
            json,
        } => info::info(&input, !no_run, json),
        Command::Frame {
            input,
            times,
            threads: t,
            json,
        } => frame::frame(&input, &times, threads(t)?, json),
        Command::ExportC {
            program,
            output,
            name,
        } => commands::export_source(&program, &output, name, commands::Language::C),
        Command::Features { input, format } => features::features(&input, format),
        Command::ExportRust {
            program,
            output,
            name,
        } => commands::export_source(&program, &output, name, commands::Language::Rust),
    }
}

fn main() -> ExitCode {
    std::panic::set_hook(Box::new(|info| {
        eprintln!("grotto: internal error (a bug; please report it): {info}");
    }));
    let cli = match Cli::try_parse() {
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
