//! The C interface from C: the example intro gives `grotto run`'s pixels bit for bit, the scene
//! example gives `grotto frame`'s frames bit for bit, the misuse program survives everything C
//! can do wrong, from one thread and from several (under AddressSanitizer where `cc` has it),
//! and a library built with only the rock sample's operators runs rock and refuses cave. All of
//! them link the one static library built once per test process.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::print_stderr)] // reason: tests

mod common;

use std::path::Path;
use std::process::Command;

use common::*;
use grotto_runtime::digest::Fnv;
use grotto_runtime::scene::{MaterialDesc, ResourceId};
use grotto_runtime::{Encoder, Executor, Intro, Kind, Limits, Program, ops};

/// Runs the example intro built from `sample` against `lib` and compares its image with
/// `grotto run`'s first output.
fn intro_matches_grotto_run(sample: &str, lib: &Path, dir: &Path) {
    let (gbc, header) = program_and_header(sample, dir);
    let exe = dir.join(format!("intro-{sample}"));
    build_intro(&header, lib, &exe);
    let image = dir.join(format!("{sample}.ppm"));
    check(Command::new(&exe).arg(&image).arg("2"));
    let out = dir.join(format!("{sample}-run"));
    grotto(&[&"run", &gbc, &"--out", &out, &"--threads", &"1"]);
    assert_same_pixels(&image, &out.join("output0.png"));
}

#[test]
fn the_example_intro_writes_grotto_runs_pixels() {
    let dir = scratch("intro");
    // Rock's first output is RGBA, seaside's a grey height map, cells' an RGB texture.
    for sample in ["rock", "seaside_height", "cells"] {
        intro_matches_grotto_run(sample, staticlib(), &dir);
    }
}

/// A program with a 2D field as output 0 and a mesh as output 1, small enough for tight limits.
fn field_and_mesh() -> Vec<u8> {
    let by_name = |n: &str| ops::by_name(n).unwrap();
    let mut e = Encoder::new();
    e.size(2, [32, 32, 1]);
    e.op_defaults(by_name("perlin"), 0).unwrap();
    e.output();
    e.size(3, [12, 12, 12]);
    e.op_defaults(by_name("perlin"), 0).unwrap();
    e.op_defaults(by_name("marching_cubes"), 0).unwrap();
    e.output();
    e.finish()
}

#[test]
fn misuse_from_c_returns_errors_and_never_crashes() {
    let dir = scratch("misuse");
    let program = dir.join("field_and_mesh.gbc");
    std::fs::write(&program, field_and_mesh()).unwrap();
    let (scene, _) = scene_program_and_header(&dir);
    let exe = dir.join("misuse");
    let mut build = cc();
    let asan = asan_available();
    if asan {
        eprintln!("misuse.c runs under AddressSanitizer and LeakSanitizer");
        build.args(["-fsanitize=address", "-fno-omit-frame-pointer"]);
    } else {
        eprintln!("cc has no AddressSanitizer here: the misuse test runs without it");
    }
    check(
        build
            .arg(crate_dir().join("tests/misuse.c"))
            .arg(staticlib())
            .args(SYSTEM_LIBS)
            .arg("-o")
            .arg(&exe),
    );
    let out = check(
        Command::new(&exe)
            .arg(&program)
            .arg(&scene)
            // Leak checking too: every handle the program made, it freed.
            .env("ASAN_OPTIONS", "detect_leaks=1:abort_on_error=0"),
    );
    let report = String::from_utf8(out.stdout).unwrap();
    eprintln!("{}", report.trim());
    assert!(report.contains(", 0 failed"), "{report}");
    let checked: u64 = report
        .split_whitespace()
        .nth(1)
        .and_then(|n| n.parse().ok())
        .unwrap();
    // Hundreds of direct checks, every prefix and mutation of both programs, 2,000 random
    // times, 20,000 random inputs.
    assert!(checked > 25_000, "{report}");
    // Four C threads played frames (their count is fixed by misuse.c's loops; at least one
    // round each).
    let threaded: u64 = report
        .split(", ")
        .find_map(|part| part.strip_suffix(" frames played on threads"))
        .and_then(|n| n.parse().ok())
        .unwrap();
    assert!(threaded >= 4 * 24, "{report}");
    // Most mutations of the scene program still load, run and play.
    let played: u64 = report
        .trim()
        .rsplit(", ")
        .next()
        .and_then(|last| last.strip_suffix(" random intros played"))
        .and_then(|n| n.parse().ok())
        .unwrap();
    assert!(played > 300, "{report}");
}

/// The first operator of `program`, in program order, that `set` lacks.
fn first_missing(program: &Program, set: &[&str]) -> Option<(u8, u32)> {
    program
        .instrs
        .iter()
        .zip(&program.offsets)
        .find_map(|(instr, &offset)| {
            let def = instr.op_def()?;
            (!set.contains(&def.name)).then_some((def.opcode, offset))
        })
}

/// `grotto features` → a library with only those operators → the intro: rock runs with the
/// same bits as the full runtime's `grotto run`; cave is refused at its first missing operator.
#[test]
fn a_library_with_only_rocks_operators_runs_rock_and_refuses_cave() {
    let dir = scratch("rock-only");
    let (rock, _) = program_and_header("rock", &dir);
    let features = grotto(&[&"features", &rock]);
    let names = grotto(&[&"features", &rock, &"--format", &"names"]);
    let names: Vec<&str> = names.lines().collect();
    assert!(
        names.contains(&"voronoi") || names.contains(&"midpoint"),
        "{names:?}"
    );

    // The intro build: no `meta`, no `fast`, only rock's operators, in its own target folder.
    let target = profile_dir().join("../capi-rock-only");
    check(
        Command::new(env!("CARGO"))
            .current_dir(root())
            .env_remove("RUSTFLAGS")
            .env_remove("CARGO_ENCODED_RUSTFLAGS")
            .args([
                "build",
                "--quiet",
                "--locked",
                "--offline",
                "-p",
                "grotto-capi",
                "--lib",
                "--no-default-features",
                "--features",
                features.trim(),
            ])
            .arg("--target-dir")
            .arg(&target),
    );
    let lib = target.join("debug/libgrotto_capi.a");
    intro_matches_grotto_run("rock", &lib, &dir);

    let (cave, header) = program_and_header("rock_lump", &dir);
    let cave_program = Program::decode(&std::fs::read(&cave).unwrap()).unwrap();
    let (opcode, offset) = first_missing(&cave_program, &names).expect("cave uses more");
    let exe = dir.join("intro-cave");
    build_intro(&header, &lib, &exe);
    let out = Command::new(&exe)
        .arg(dir.join("cave.ppm"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    let name = ops::by_opcode(opcode).unwrap().name;
    assert!(
        err.contains(&format!(
            "byte {offset}: operator {opcode:#04x} is not compiled"
        )),
        "cave's first operator outside rock's set is {name} ({opcode:#04x}) at byte {offset}: {err}"
    );
    assert!(err.contains("code 9"), "GROTTO_ERR_NOT_COMPILED: {err}");
}

/// One `kind key=value …` line of the scene example's output.
#[derive(Debug)]
struct Line {
    kind: String,
    fields: std::collections::BTreeMap<String, String>,
}

impl Line {
    fn parse(text: &str) -> Line {
        let mut words = text.split(' ');
        let kind = words.next().unwrap().to_string();
        let fields = words
            .map(|w| {
                let (k, v) = w.split_once('=').unwrap_or_else(|| panic!("{w} in {text}"));
                (k.to_string(), v.to_string())
            })
            .collect();
        Line { kind, fields }
    }

    fn get(&self, key: &str) -> &str {
        self.fields
            .get(key)
            .unwrap_or_else(|| panic!("{key} missing from {self:?}"))
    }

    fn u64(&self, key: &str) -> u64 {
        self.get(key).parse().unwrap()
    }

    /// The float printed as the hex of its bits.
    fn f32(&self, key: &str) -> f32 {
        f32::from_bits(u32::from_str_radix(self.get(key), 16).unwrap())
    }

    fn floats(&self, key: &str) -> Vec<f32> {
        self.get(key)
            .split(',')
            .map(|h| f32::from_bits(u32::from_str_radix(h, 16).unwrap()))
            .collect()
    }

    /// An id, as JSON writes it: a number, or null for `GROTTO_NONE`.
    fn id(&self, key: &str) -> serde_json::Value {
        match self.u64(key) {
            0xFFFF_FFFF => serde_json::Value::Null,
            n => n.into(),
        }
    }
}

/// A JSON number as the `f32` it was written from.
fn json_f32(v: &serde_json::Value) -> f32 {
    v.as_f64().unwrap_or_else(|| panic!("{v} is not a number")) as f32
}

fn json_floats(v: &serde_json::Value) -> Vec<f32> {
    v.as_array().unwrap().iter().map(json_f32).collect()
}

/// Bits of each float, so `-0.0 != 0.0` and NaN equals itself.
fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// The example intro in C plays the example scene project: every frame it prints (the camera,
/// lists, fade, projection, and the digest of everything it copied out) has the bits `grotto
/// frame --json` gives at the same times, and the resources and materials it read are the
/// runtime's own.
#[test]
fn the_scene_example_prints_grotto_frames_bits() {
    let dir = scratch("scene");
    let (gbc, header) = scene_program_and_header(&dir);
    let exe = dir.join("scene-intro");
    build_example("scene.c", &header, staticlib(), &exe);
    // Before, in and after the caption; both scenes, their cut, a fade, and past the end.
    let times = [
        "0", "0.5", "1.25", "2.3", "3.99", "4", "4.2", "5.75", "7", "1000",
    ];
    // The C intro on two threads, the command line on one: the same bits either way.
    let out = check(Command::new(&exe).arg("2").args(times));
    let lines: Vec<Line> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(Line::parse)
        .collect();
    let mut args: Vec<&dyn AsRef<std::ffi::OsStr>> =
        vec![&"frame", &gbc, &"--json", &"--threads", &"1"];
    for t in &times {
        args.extend([&"--time" as &dyn AsRef<std::ffi::OsStr>, t]);
    }
    let doc: serde_json::Value = serde_json::from_str(&grotto(&args)).unwrap();

    let intro = lines.iter().find(|l| l.kind == "intro").unwrap();
    assert_eq!(intro.f32("duration"), json_f32(&doc["duration"]));
    assert_eq!(intro.f32("bpm"), json_f32(&doc["bpm"]));
    assert_eq!(intro.u64("resources"), doc["resources"].as_u64().unwrap());
    assert_eq!(intro.u64("materials"), doc["materials"].as_u64().unwrap());
    let spans: Vec<&Line> = lines.iter().filter(|l| l.kind == "scene").collect();
    let json_spans = doc["scenes"].as_array().unwrap();
    assert_eq!(spans.len(), json_spans.len());
    assert_eq!(intro.u64("scenes"), spans.len() as u64);
    for (c, j) in spans.iter().zip(json_spans) {
        assert_eq!(c.f32("start"), json_f32(&j["start"]));
        assert_eq!(c.f32("duration"), json_f32(&j["duration"]));
    }

    // Frames, each followed by its objects.
    let frames: Vec<(usize, &Line)> = lines
        .iter()
        .enumerate()
        .filter(|(_, l)| l.kind == "frame")
        .collect();
    let json_frames = doc["frames"].as_array().unwrap();
    assert_eq!(frames.len(), times.len());
    let mut glyphs_seen = 0;
    for (&(at, c), j) in frames.iter().zip(json_frames) {
        let at_time = format!("frame at {}", j["time"]);
        for key in ["time", "beat", "scene_time", "fade"] {
            assert_eq!(
                c.f32(key).to_bits(),
                json_f32(&j[key]).to_bits(),
                "{key}, {at_time}"
            );
        }
        assert_eq!(c.id("scene"), j["scene"], "{at_time}");
        assert_eq!(
            c.u64("ended") == 1,
            j["ended"].as_bool().unwrap(),
            "{at_time}"
        );
        let cam = &j["camera"];
        for (key, json) in [
            ("position", "position"),
            ("forward", "forward"),
            ("up", "up"),
        ] {
            assert_eq!(
                bits(&c.floats(key)),
                bits(&json_floats(&cam[json])),
                "{key}, {at_time}"
            );
        }
        // The command line prints the field of view in degrees: the C radians, converted the
        // same way, give its bits.
        let fov = c.f32("fov_y");
        assert_eq!(
            fov.to_degrees(),
            json_f32(&cam["fov_y_degrees"]),
            "{at_time}"
        );
        let (near, far) = (c.f32("near"), c.f32("far"));
        assert_eq!(near, json_f32(&cam["near"]), "{at_time}");
        assert_eq!(far, json_f32(&cam["far"]), "{at_time}");
        assert_eq!(
            bits(&c.floats("projection")),
            bits(&grotto_runtime::scene::math::perspective(
                fov,
                16.0 / 9.0,
                near,
                far
            )),
            "the projection helper, {at_time}"
        );
        assert_eq!(c.id("sky"), j["sky"], "{at_time}");
        assert_eq!(c.id("capture"), j["capture"]["key"], "{at_time}");
        for (key, json) in [
            ("particles", "particles"),
            ("batches", "particle_batches"),
            ("moving", "moving_meshes"),
            ("vertices", "moving_vertices"),
            ("glyphs", "glyphs"),
        ] {
            assert_eq!(c.u64(key), j[json].as_u64().unwrap(), "{key}, {at_time}");
        }
        assert_eq!(
            c.u64("updates"),
            j["texture_updates"].as_array().unwrap().len() as u64
        );
        let objects = j["objects"].as_array().unwrap();
        assert_eq!(c.u64("objects"), objects.len() as u64, "{at_time}");
        for (k, o) in objects.iter().enumerate() {
            let line = &lines[at + 1 + k];
            assert_eq!(line.kind, "object", "{at_time}");
            for key in ["mesh", "material", "triangles"] {
                assert_eq!(line.u64(key), o[key].as_u64().unwrap(), "{key}, {at_time}");
            }
        }
        // Everything else the C intro copied out, through its digest.
        assert_eq!(
            c.get("checksum"),
            j["checksum"].as_str().unwrap(),
            "{at_time}"
        );
        assert_eq!(
            c.get("positions"),
            j["positions_checksum"].as_str().unwrap(),
            "{at_time}"
        );
        glyphs_seen += c.u64("glyphs");
    }
    assert!(glyphs_seen > 0, "some frame shows the caption");
    assert_ne!(
        frames[0].1.get("checksum"),
        frames[2].1.get("checksum"),
        "the frames move"
    );

    // Resources and materials, against the runtime's own tables for the same program.
    let program = Program::load(&std::fs::read(&gbc).unwrap(), &Limits::default()).unwrap();
    let outputs = Executor::with_threads(1).run(&program).unwrap();
    let tables = Intro::new(&outputs).unwrap();
    let resources: Vec<&Line> = lines.iter().filter(|l| l.kind == "resource").collect();
    assert_eq!(resources.len(), tables.resources().len());
    for (id, (line, value)) in resources.iter().zip(tables.resources()).enumerate() {
        let mut sum = Fnv::default();
        let (kind, vertices, triangles) = match value.mesh() {
            Some(m) => {
                for p in m.positions.iter().chain(&m.normals) {
                    p.iter().for_each(|x| sum.f32(*x));
                }
                m.uvs.iter().flatten().for_each(|x| sum.f32(*x));
                m.indices.iter().for_each(|i| sum.u32(*i));
                (3, m.positions.len(), m.triangle_count())
            }
            None => {
                let f = value.field().unwrap();
                f.data().iter().for_each(|x| sum.f32(*x));
                let kind = if value.kind() == Kind::Cube { 2 } else { 1 };
                (kind, 0, 0)
            }
        };
        assert_eq!(line.u64("id"), id as u64);
        assert_eq!(line.u64("kind"), kind, "resource {id}");
        assert_eq!(line.u64("vertices"), vertices as u64, "resource {id}");
        assert_eq!(line.u64("triangles"), triangles as u64, "resource {id}");
        assert_eq!(
            line.get("sum"),
            format!("{:016x}", sum.finish()),
            "resource {id}'s data"
        );
    }
    assert_eq!(
        intro.id("font"),
        serde_json::json!(tables.font().unwrap().0),
        "the font atlas"
    );
    let materials: Vec<&Line> = lines.iter().filter(|l| l.kind == "material").collect();
    assert_eq!(materials.len(), tables.materials().len());
    let hex = |v: f32| format!("{:08x}", v.to_bits());
    let none = |r: Option<ResourceId>| r.map_or(u32::MAX, |r| r.0);
    for (line, m) in materials.iter().zip(tables.materials()) {
        match m {
            MaterialDesc::Terrain(t) => {
                assert_eq!(line.u64("kind"), 3);
                assert_eq!(
                    line.get("gradients"),
                    format!("{},{}", t.altitude.0, t.steep.0)
                );
                assert_eq!(
                    line.get("heights"),
                    format!("{},{}", hex(t.low), hex(t.high))
                );
            }
            MaterialDesc::Triplanar(s) => {
                assert_eq!(line.u64("kind"), 1);
                assert_eq!(
                    line.get("surface"),
                    format!("{},{},{}", none(s.albedo), none(s.normal), hex(s.scale))
                );
            }
            MaterialDesc::Water(w) => {
                assert_eq!(line.u64("kind"), 4);
                assert_eq!(line.u64("ripples"), u64::from(none(w.ripples)));
                assert_eq!(line.u64("reflection"), 3, "the pond reflects the capture");
                assert_eq!(line.get("reflectivity"), hex(w.reflectivity));
            }
            MaterialDesc::Cave(_) => panic!("the example has no cave"),
        }
    }
}
