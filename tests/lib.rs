//! Helpers for Grotto's end-to-end tests: the real `grotto` binary, the samples, scratch folders
//! and the Khronos glTF validator.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::print_stderr)] // reason: test support: a failure here is a test failure

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

/// The workspace root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// Every sample project, sorted by name.
pub fn samples() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join("samples"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    v.sort();
    v
}

/// The `grotto` binary, built once per test process by the same cargo that runs the tests (in
/// the test profile, so it shares the already-built libraries), or `$GROTTO_BIN` if set.
pub fn grotto_bin() -> &'static Path {
    static BIN: OnceLock<PathBuf> = OnceLock::new();
    BIN.get_or_init(|| {
        if let Some(bin) = std::env::var_os("GROTTO_BIN") {
            return PathBuf::from(bin);
        }
        let status = Command::new(env!("CARGO"))
            .current_dir(root())
            .args([
                "build",
                "--workspace",
                "--bin",
                "grotto",
                "--profile",
                "test",
                "--quiet",
            ])
            .status()
            .expect("run cargo build");
        assert!(status.success(), "cargo build --bin grotto failed");
        let exe = std::env::current_exe().unwrap();
        // target/<profile dir>/deps/<test> → target/<profile dir>/grotto
        let dir = exe.parent().unwrap().parent().unwrap();
        dir.join(format!("grotto{}", std::env::consts::EXE_SUFFIX))
    })
}

/// Runs `grotto` with `args` (stdout and stderr captured, so never on a terminal).
pub fn grotto(args: &[&dyn AsRef<std::ffi::OsStr>]) -> Output {
    Command::new(grotto_bin())
        .args(args.iter().map(|a| a.as_ref()))
        .output()
        .expect("start grotto")
}

/// stdout as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// stderr as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A user error: status 1, and exactly one line on stderr that starts `grotto: ` and contains
/// every one of `needles`.
pub fn user_error(o: &Output, needles: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(1), "status of {err}");
    assert_eq!(err.lines().count(), 1, "one line: {err:?}");
    assert!(err.starts_with("grotto: "), "{err}");
    for n in needles {
        assert!(err.contains(n), "{err:?} lacks {n:?}");
    }
}

/// Asserts success and returns stdout.
pub fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "grotto failed ({:?}): {}",
        o.status,
        stderr(o)
    );
    stdout(o)
}

/// A fresh scratch folder under the target directory, removed first if it exists.
pub fn scratch(name: &str) -> PathBuf {
    let dir = root().join("target").join("e2e").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// One file's report from the Khronos glTF validator.
#[derive(Debug, serde::Deserialize)]
pub struct Validation {
    pub file: String,
    pub errors: u64,
    pub warnings: u64,
    pub infos: u64,
    pub hints: u64,
    pub messages: Vec<String>,
}

/// Runs the Khronos glTF validator (npm `gltf-validator`, pinned in tests/package.json) on
/// `files`. Installs it with `npm ci` first if `tests/node_modules` lacks it; needs Node.js.
pub fn validate_gltf(files: &[PathBuf]) -> Vec<Validation> {
    static INSTALLED: OnceLock<()> = OnceLock::new();
    let dir = root().join("tests");
    INSTALLED.get_or_init(|| {
        if !dir.join("node_modules/gltf-validator").exists() {
            let status = Command::new("npm")
                .current_dir(&dir)
                .args(["ci", "--no-audit", "--no-fund", "--silent"])
                .status()
                .expect("run npm (Node.js and npm are needed for the glTF validator)");
            assert!(status.success(), "npm ci in tests/ failed");
        }
    });
    let out = Command::new("node")
        .arg(dir.join("validate-gltf.mjs"))
        .args(files)
        .output()
        .expect("run node (Node.js is needed for the glTF validator)");
    assert!(
        out.status.success(),
        "validator failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// Every file under `dir`, sorted.
pub fn files_in(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    v.sort();
    v
}
