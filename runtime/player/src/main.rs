//! `grotto-player PROGRAM.gbc|PROJECT.json [options]` (see `--help`). Bad input is one line on
//! stderr and exit status 1.

use std::process::ExitCode;

use grotto_player::args::{Args, ArgsError, USAGE};
use grotto_player::stats::FrameLog;
use grotto_player::{headless, window};

#[allow(clippy::print_stdout, clippy::print_stderr)] // reason: a command line prints
fn main() -> ExitCode {
    let args = match Args::parse(std::env::args_os().skip(1)) {
        Ok(a) => a,
        Err(ArgsError::Help) => {
            println!("{USAGE}");
            return ExitCode::SUCCESS;
        }
        Err(ArgsError::Bad(e)) => {
            eprintln!("grotto-player: {e}");
            return ExitCode::from(1);
        }
    };
    let log = match &args.frames {
        Some(dir) => headless::run(&args, dir).map(|(count, log)| {
            println!("{count} frames in {}", dir.display());
            log
        }),
        None => window::run(&args),
    };
    match log {
        Ok(log) => {
            if let (Some(path), Some(log)) = (&args.stats, log) {
                if let Err(e) = write_log(path, &log) {
                    eprintln!("grotto-player: {e}");
                    return ExitCode::from(1);
                }
                print!("{}", log.report());
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("grotto-player: {e}");
            ExitCode::from(1)
        }
    }
}

fn write_log(path: &std::path::Path, log: &FrameLog) -> Result<(), String> {
    grotto_exporters::write_atomic(path, log.csv().as_bytes()).map_err(|e| e.to_string())
}
