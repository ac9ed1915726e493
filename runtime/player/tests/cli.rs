//! The real `grotto-player` binary: headless frames (identical on two runs, the same from a
//! project as from its bytecode), and every kind of bad input as one line on stderr and exit
//! status 1. Rendering runs on lavapipe where there is no GPU.

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test code; a failure is a test failure

mod common;

use std::ffi::OsStr;

use common::*;

fn os(s: &str) -> &OsStr {
    OsStr::new(s)
}

#[test]
fn frames_at_0_1_2_seconds_are_the_same_on_two_runs() {
    let dir = temp_dir("frames");
    let program = dir.join("intro.gbc");
    std::fs::write(&program, scene_program([0.4, 0.6, 0.3, 1.0])).unwrap();
    let mut runs = Vec::new();
    for run in ["a", "b"] {
        let out_dir = dir.join(run);
        let out = player(&[
            program.as_os_str(),
            os("--frames"),
            out_dir.as_os_str(),
            os("--fps"),
            os("1"),
            os("--to"),
            os("2"),
            os("--size"),
            os("64x36"),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert_eq!(
            String::from_utf8_lossy(&out.stdout).trim(),
            format!("3 frames in {}", out_dir.display())
        );
        runs.push(files(&out_dir));
    }
    let names: Vec<&str> = runs[0].iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        ["frame_00000.png", "frame_00001.png", "frame_00002.png"]
    );
    assert_eq!(runs[0], runs[1], "two runs gave different frames");
    // The frames are real pictures of the right size, and they differ over time.
    for (name, png) in &runs[0] {
        let img = image::load_from_memory(png).unwrap().to_rgba8();
        assert_eq!(img.dimensions(), (64, 36), "{name}");
    }
    let first = image::load_from_memory(&runs[0][0].1).unwrap().to_rgba8();
    let second = image::load_from_memory(&runs[0][1].1).unwrap().to_rgba8();
    // t = 0 is the fade-in's black; t = 1 shows the scene.
    assert!(
        first.pixels().all(|p| p.0[..3] == [0, 0, 0]),
        "t = 0 is not black"
    );
    let lit = second
        .pixels()
        .filter(|p| p.0[..3].iter().any(|&v| v > 40))
        .count();
    assert!(lit > 64 * 36 / 2, "t = 1 shows little: {lit} lit pixels");
    assert_ne!(runs[0][1].1, runs[0][2].1);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_project_plays_as_its_bytecode_does() {
    let dir = temp_dir("project");
    let bytes = scene_program([0.7, 0.5, 0.3, 1.0]);
    let graph = grotto_graph::decompile(&bytes).unwrap();
    let project = dir.join("intro.json");
    std::fs::write(&project, grotto_graph::project::to_string(&graph)).unwrap();
    let gbc = dir.join("intro.gbc");
    std::fs::write(&gbc, &bytes).unwrap();
    let mut runs = Vec::new();
    for (input, out) in [(&project, "p"), (&gbc, "g")] {
        let out_dir = dir.join(out);
        let result = player(&[
            input.as_os_str(),
            os("--frames"),
            out_dir.as_os_str(),
            os("--fps"),
            os("2"),
            os("--from"),
            os("1"),
            os("--to"),
            os("1.5"),
            os("--size"),
            os("48x32"),
        ]);
        assert!(
            result.status.success(),
            "{}",
            String::from_utf8_lossy(&result.stderr)
        );
        runs.push(files(&out_dir));
    }
    assert_eq!(runs[0].len(), 2);
    assert_eq!(runs[0], runs[1], "the project and its bytecode differ");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Runs the player expecting failure: exit status 1 and exactly one line on stderr.
fn fails(args: &[&OsStr]) -> String {
    let out = player(args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{args:?}: not one line: {err}");
    assert!(err.starts_with("grotto-player: "), "{err}");
    err
}

#[test]
fn bad_input_is_one_line_and_exit_status_1() {
    let dir = temp_dir("bad");
    let frames = dir.join("out");
    let headless =
        |path: &std::path::Path| fails(&[path.as_os_str(), os("--frames"), frames.as_os_str()]);
    // A missing file names it.
    let missing = dir.join("nowhere.gbc");
    let err = headless(&missing);
    assert!(err.contains("nowhere.gbc"), "{err}");
    // A truncated program names the file and the byte.
    let bytes = scene_program([0.5; 4]);
    let truncated = dir.join("cut.gbc");
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
    let err = headless(&truncated);
    assert!(err.contains("cut.gbc") && err.contains("byte"), "{err}");
    // A program with no timeline.
    let mut e = grotto_runtime::Encoder::new();
    e.size(2, [8, 8, 1]);
    e.op_defaults(op("perlin"), 0).unwrap();
    e.output();
    let texture_only = dir.join("texture.gbc");
    std::fs::write(&texture_only, e.finish()).unwrap();
    let err = headless(&texture_only);
    assert!(
        err.contains("texture.gbc") && err.contains("no timeline"),
        "{err}"
    );
    // A project that is not JSON names its line and column.
    let broken = dir.join("broken.json");
    std::fs::write(&broken, "{ \"nodes\": [ oops ] }").unwrap();
    let err = headless(&broken);
    assert!(err.contains("broken.json"), "{err}");
    // Bad options.
    let err = fails(&[truncated.as_os_str(), os("--size"), os("big")]);
    assert!(err.contains("--size"), "{err}");
    let err = fails(&[]);
    assert!(err.contains("no program"), "{err}");
    // No window without a display: one line that says what to do instead.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_grotto-player"))
        .arg(&truncated)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    // Help is not an error.
    let out = player(&[os("--help")]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("--frames DIR"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn stats_log_frame_times_per_scene() {
    let dir = temp_dir("stats");
    let program = dir.join("intro.gbc");
    std::fs::write(&program, scene_program([0.5; 4])).unwrap();
    let csv = dir.join("times.csv");
    let out = player(&[
        program.as_os_str(),
        os("--frames"),
        dir.join("f").as_os_str(),
        os("--fps"),
        os("4"),
        os("--size"),
        os("32x18"),
        os("--stats"),
        csv.as_os_str(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<&str> = text.lines().collect();
    assert_eq!(rows[0], "time_s,scene,frame_ms,fps");
    // 0 … 3 s at 4 fps: 13 frames, all in scene 0.
    assert_eq!(rows.len(), 1 + 13);
    assert!(
        rows[1..].iter().all(|r| r.split(',').nth(1) == Some("0")),
        "{text}"
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("scene 0: 13 frames, median"), "{stdout}");
    assert!(String::from_utf8_lossy(&out.stderr).contains("start-up:"));
    let _ = std::fs::remove_dir_all(&dir);
}
