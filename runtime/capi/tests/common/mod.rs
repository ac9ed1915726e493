//! What the C tests share: the built libraries, the `grotto` binary, the C compiler and
//! scratch folders.

#![allow(dead_code, reason = "each test file uses a different part")]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

/// The workspace root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

/// This crate's folder.
pub fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The profile folder the tests were built into (`target/debug`).
pub fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    // target/<profile dir>/deps/<test>
    exe.parent().unwrap().parent().unwrap().to_path_buf()
}

/// The static library with every operator, built once per test process by the same cargo
/// that runs the tests (`cargo test` does not build a library's `staticlib` output itself).
pub fn staticlib() -> &'static Path {
    static LIB: OnceLock<PathBuf> = OnceLock::new();
    LIB.get_or_init(|| {
        check(Command::new(env!("CARGO")).current_dir(root()).args([
            "build",
            "--quiet",
            "-p",
            "grotto-capi",
            "--lib",
            "--profile",
            "test",
        ]));
        let lib = profile_dir().join("libgrotto_capi.a");
        assert!(lib.exists(), "{} is missing", lib.display());
        lib
    })
}

/// A fresh scratch folder under cargo's temporary folder.
pub fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("capi-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The libraries a Rust static library needs from the system on Linux.
pub const SYSTEM_LIBS: &[&str] = &["-lpthread", "-ldl", "-lm", "-lrt", "-lutil", "-lgcc_s"];

/// Runs a command and asserts it succeeded, showing its output otherwise.
pub fn check(cmd: &mut Command) -> Output {
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("{cmd:?} did not start: {e}"));
    assert!(
        out.status.success(),
        "{cmd:?} failed ({:?}):\n{}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// `cc` with the flags every C file here is built with: C99, warnings as errors, and no fused
/// multiply-add (the example quantises as Rust does, one rounding per operation).
pub fn cc() -> Command {
    let mut c = Command::new("cc");
    c.args([
        "-std=c99",
        "-Wall",
        "-Wextra",
        "-Werror",
        "-O1",
        "-g",
        "-ffp-contract=off",
    ]);
    c.arg("-I").arg(crate_dir().join("include"));
    c
}

/// Whether `cc -fsanitize=address` builds and runs a program here.
pub fn asan_available() -> bool {
    static AVAILABLE: OnceLock<bool> = OnceLock::new();
    *AVAILABLE.get_or_init(|| {
        let dir = scratch("asan-probe");
        let src = dir.join("probe.c");
        std::fs::write(&src, "int main(void) { return 0; }\n").unwrap();
        let exe = dir.join("probe");
        let built = Command::new("cc")
            .arg("-fsanitize=address")
            .arg(&src)
            .arg("-o")
            .arg(&exe)
            .output()
            .is_ok_and(|o| o.status.success());
        built && Command::new(&exe).status().is_ok_and(|s| s.success())
    })
}

/// The `grotto` binary, built once per test process by the same cargo that runs the tests, in
/// the test profile and with the workspace's features, so it reuses the built libraries.
pub fn grotto_bin() -> &'static Path {
    static BIN: OnceLock<PathBuf> = OnceLock::new();
    BIN.get_or_init(|| {
        if let Some(bin) = std::env::var_os("GROTTO_BIN") {
            return PathBuf::from(bin);
        }
        check(Command::new(env!("CARGO")).current_dir(root()).args([
            "build",
            "--workspace",
            "--bin",
            "grotto",
            "--profile",
            "test",
            "--quiet",
        ]));
        profile_dir().join(format!("grotto{}", std::env::consts::EXE_SUFFIX))
    })
}

/// Runs `grotto` with `args` and returns its stdout.
pub fn grotto(args: &[&dyn AsRef<std::ffi::OsStr>]) -> String {
    let out = check(Command::new(grotto_bin()).args(args.iter().map(|a| a.as_ref())));
    String::from_utf8(out.stdout).unwrap()
}

/// Compiles `samples/NAME.json` into `dir/NAME.gbc` and writes the `export-c` header
/// `dir/NAME/program.h` (array `program`), returning both paths.
pub fn program_and_header(name: &str, dir: &Path) -> (PathBuf, PathBuf) {
    let project = root().join("samples").join(format!("{name}.json"));
    project_program_and_header(&project, name, dir)
}

/// The example scene project, `examples/scene.json`, compiled as [`program_and_header`] does.
pub fn scene_program_and_header(dir: &Path) -> (PathBuf, PathBuf) {
    project_program_and_header(&crate_dir().join("examples/scene.json"), "scene", dir)
}

/// Compiles `project` into `dir/NAME.gbc` and writes its `export-c` header
/// `dir/NAME/program.h` (array `program`), returning both paths.
pub fn project_program_and_header(project: &Path, name: &str, dir: &Path) -> (PathBuf, PathBuf) {
    let gbc = dir.join(format!("{name}.gbc"));
    grotto(&[&"compile", &project, &"-o", &gbc]);
    let include = dir.join(name);
    std::fs::create_dir_all(&include).unwrap();
    let header = include.join("program.h");
    grotto(&[&"export-c", &gbc, &"-o", &header, &"--name", &"program"]);
    (gbc, header)
}

/// Builds the example intro against `lib` with the program header `header`.
pub fn build_intro(header: &Path, lib: &Path, exe: &Path) {
    build_example("intro.c", header, lib, exe);
}

/// Builds `examples/SOURCE` against `lib` with the program header `header`.
pub fn build_example(source: &str, header: &Path, lib: &Path, exe: &Path) {
    check(
        cc().arg("-I")
            .arg(header.parent().unwrap())
            .arg(crate_dir().join("examples").join(source))
            .arg(lib)
            .args(SYSTEM_LIBS)
            .arg("-o")
            .arg(exe),
    );
}

/// The samples of a 16-bit Netpbm file (P5, P6 or P7) as big-endian bytes, with its width,
/// height and channel count.
pub fn read_netpbm(path: &Path) -> (u32, u32, u32, Vec<u8>) {
    let bytes = std::fs::read(path).unwrap();
    let (header, data) = if bytes.starts_with(b"P7") {
        let end = bytes
            .windows(7)
            .position(|w| w == b"ENDHDR\n")
            .expect("a PAM header ends with ENDHDR");
        (
            std::str::from_utf8(&bytes[..end]).unwrap().to_string(),
            &bytes[end + 7..],
        )
    } else {
        // Magic, width, height, maxval: four tokens, then one whitespace byte.
        let mut tokens = 0;
        let mut i = 0;
        while tokens < 4 {
            while bytes[i].is_ascii_whitespace() {
                i += 1;
            }
            while !bytes[i].is_ascii_whitespace() {
                i += 1;
            }
            tokens += 1;
        }
        (
            std::str::from_utf8(&bytes[..i]).unwrap().to_string(),
            &bytes[i + 1..],
        )
    };
    let words: Vec<&str> = header.split_ascii_whitespace().collect();
    let (w, h, channels, maxval) = match words[0] {
        "P5" | "P6" => (
            words[1].parse().unwrap(),
            words[2].parse().unwrap(),
            if words[0] == "P5" { 1 } else { 3 },
            words[3],
        ),
        "P7" => {
            let field = |k: &str| words[words.iter().position(|w| *w == k).unwrap() + 1];
            (
                field("WIDTH").parse().unwrap(),
                field("HEIGHT").parse().unwrap(),
                field("DEPTH").parse().unwrap(),
                field("MAXVAL"),
            )
        }
        other => panic!("{}: not Netpbm ({other})", path.display()),
    };
    assert_eq!(maxval, "65535", "{}: 16-bit", path.display());
    assert_eq!(
        data.len(),
        (w * h * channels * 2) as usize,
        "{}",
        path.display()
    );
    (w, h, channels, data.to_vec())
}

/// A 16-bit PNG's samples as big-endian bytes (no transformation), width, height, channels.
pub fn read_png16(path: &Path) -> (u32, u32, u32, Vec<u8>) {
    let mut decoder =
        png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    decoder.set_transformations(png::Transformations::IDENTITY);
    let mut reader = decoder.read_info().unwrap();
    let mut data = vec![0; reader.output_buffer_size().unwrap()];
    let frame = reader.next_frame(&mut data).unwrap();
    assert_eq!(
        frame.bit_depth,
        png::BitDepth::Sixteen,
        "{}",
        path.display()
    );
    data.truncate(frame.buffer_size());
    (
        frame.width,
        frame.height,
        frame.color_type.samples() as u32,
        data,
    )
}

/// Asserts the example's image equals `grotto run`'s PNG sample for sample.
pub fn assert_same_pixels(netpbm: &Path, png: &Path) {
    let (w, h, c, ours) = read_netpbm(netpbm);
    let (pw, ph, pc, theirs) = read_png16(png);
    assert_eq!(
        (w, h, c),
        (pw, ph, pc),
        "{} vs {}",
        netpbm.display(),
        png.display()
    );
    if let Some(i) = ours.iter().zip(&theirs).position(|(a, b)| a != b) {
        let sample = i / 2;
        panic!(
            "{} differs from {} at pixel ({}, {}) channel {}",
            netpbm.display(),
            png.display(),
            sample as u32 / c % w,
            sample as u32 / c / w,
            sample as u32 % c
        );
    }
}
