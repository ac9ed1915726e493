//! Helpers of the player's tests: scene programs built with the runtime's encoder, temporary
//! folders, and running the real binary.

#![allow(dead_code)] // reason: each test binary uses a different subset
#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test helpers, a failure is a test failure

mod program;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

#[allow(unused_imports)] // reason: not every test binary builds programs
pub use program::*;

/// A fresh folder under the system's temporary one.
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("grotto-player-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs the player with `args`.
pub fn player(args: &[&std::ffi::OsStr]) -> Output {
    let runtime = temp_dir("xdg");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_grotto-player"));
    cmd.args(args).env("XDG_RUNTIME_DIR", &runtime);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let _ = std::fs::set_permissions(&runtime, std::fs::Permissions::from_mode(0o700));
    }
    cmd.output().unwrap()
}

pub fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    out.sort();
    out
}
