//! The `grotto` command line as a user meets it: the README's walkthrough, machine-readable
//! summaries, and every error path with its exit status and its one-line message.

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: tests

use std::path::Path;
use std::process::Command;

use grotto_tests::*;

#[test]
fn the_readme_walkthrough_compiles_inspects_renders_and_embeds_in_c() {
    let dir = scratch("walkthrough");
    let rock = root().join("samples/rock.json");
    let gbc = dir.join("rock.gbc");
    let line = ok(&grotto(&[&"compile", &rock, &"-o", &gbc]));
    let bytes = std::fs::read(&gbc).unwrap();
    assert!(line.contains(&format!("{} bytes", bytes.len())), "{line}");
    assert!(line.contains("packed"), "{line}");

    let info = ok(&grotto(&[&"info", &gbc]));
    assert!(
        info.contains(&format!("total: {} bytes", bytes.len())),
        "{info}"
    );
    let info = ok(&grotto(&[&"info", &rock]));
    assert!(
        info.contains("midpoint") && info.contains("per class:"),
        "{info}"
    );
    assert!(info.contains("albedo: 2D 256×256, 4 channels"), "{info}");

    let out = dir.join("out");
    ok(&grotto(&[
        &"render",
        &rock,
        &"--out",
        &out,
        &"--size",
        &"512",
        &"--format",
        &"png8",
    ]));
    let albedo = image::open(out.join("albedo.png")).unwrap();
    assert_eq!((albedo.width(), albedo.height()), (512, 512));

    let header = dir.join("rock.h");
    ok(&grotto(&[
        &"export-c",
        &gbc,
        &"-o",
        &header,
        &"--name",
        &"rock",
    ]));
    // A C program that embeds the header and prints its size and an FNV-1a hash of the bytes.
    let c = dir.join("embed.c");
    std::fs::write(
        &c,
        "#include <stdio.h>\n#include \"rock.h\"\nint main(void) {\n  unsigned h = 2166136261u;\n  for (int i = 0; i < ROCK_SIZE; i++) h = (h ^ rock[i]) * 16777619u;\n  printf(\"%d %u\\n\", ROCK_SIZE, h);\n  return 0;\n}\n",
    )
    .unwrap();
    let exe = dir.join("embed");
    let cc = Command::new("cc")
        .args(["-std=c99", "-Wall", "-Werror", "-o"])
        .arg(&exe)
        .arg(&c)
        .output()
        .expect("a C compiler (cc) is needed; Rust's linker is one");
    assert!(
        cc.status.success(),
        "{}",
        String::from_utf8_lossy(&cc.stderr)
    );
    let printed = String::from_utf8(Command::new(&exe).output().unwrap().stdout).unwrap();
    let mut h: u32 = 2166136261;
    for b in &bytes {
        h = (h ^ u32::from(*b)).wrapping_mul(16777619);
    }
    assert_eq!(printed.trim(), format!("{} {h}", bytes.len()));

    // The Rust snippet compiles and holds the same bytes.
    let snippet = dir.join("rock.rs");
    ok(&grotto(&[&"export-rust", &gbc, &"-o", &snippet]));
    let main = dir.join("main.rs");
    std::fs::write(
        &main,
        "include!(\"rock.rs\");\nfn main() { let h = ROCK.iter().fold(2166136261u32, |h, b| (h ^ *b as u32).wrapping_mul(16777619)); println!(\"{} {h}\", ROCK.len()); }\n",
    )
    .unwrap();
    let rustc = Command::new(std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into()))
        .args(["--edition", "2024", "-o"])
        .arg(dir.join("embed-rs"))
        .arg(&main)
        .output()
        .unwrap();
    assert!(
        rustc.status.success(),
        "{}",
        String::from_utf8_lossy(&rustc.stderr)
    );
    let printed =
        String::from_utf8(Command::new(dir.join("embed-rs")).output().unwrap().stdout).unwrap();
    assert_eq!(printed.trim(), format!("{} {h}", bytes.len()));

    let text = ok(&grotto(&[&"disasm", &gbc]));
    assert!(text.starts_with("; grotto bytecode v1"), "{text}");
    assert!(text.contains("voronoi"), "{text}");
}

#[test]
fn json_summaries_parse_and_agree_with_the_files() {
    let dir = scratch("json");
    let cave = root().join("samples/rock_lump.json");
    let gbc = dir.join("cave.gbc");
    let c: serde_json::Value =
        serde_json::from_str(&ok(&grotto(&[&"compile", &cave, &"-o", &gbc, &"--json"]))).unwrap();
    assert_eq!(c["bytes"], std::fs::metadata(&gbc).unwrap().len());
    assert!(c["packed_bytes"].as_u64().unwrap() > 0);

    let i: serde_json::Value =
        serde_json::from_str(&ok(&grotto(&[&"info", &cave, &"--json"]))).unwrap();
    assert_eq!(i["bytes"], c["bytes"]);
    let node_bytes: u64 = i["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n["bytes"].as_u64().unwrap())
        .sum();
    assert_eq!(
        node_bytes + i["header_bytes"].as_u64().unwrap(),
        i["bytes"].as_u64().unwrap()
    );
    let packed: i64 = i["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n["packed"].as_i64().unwrap())
        .sum();
    assert!(packed > 0 && packed as u64 <= i["packed_bytes"].as_u64().unwrap());

    let r: serde_json::Value = serde_json::from_str(&ok(&grotto(&[
        &"run",
        &gbc,
        &"--out",
        &dir.join("run"),
        &"--json",
    ])))
    .unwrap();
    let outputs = r["outputs"].as_array().unwrap();
    let mesh = outputs
        .iter()
        .find(|o| o["type"]["kind"] == "mesh")
        .unwrap();
    let tris = mesh["triangles"].as_u64().unwrap();
    assert!(tris > 1000);
    let from_info = i["outputs"]
        .as_array()
        .unwrap()
        .iter()
        .find_map(|o| o["triangles"].as_u64());
    assert_eq!(
        from_info,
        Some(tris),
        "info runs the program to count triangles"
    );
    for o in outputs {
        for f in o["files"].as_array().unwrap() {
            assert!(Path::new(f.as_str().unwrap()).is_file(), "{f}");
        }
    }

    let r: serde_json::Value = serde_json::from_str(&ok(&grotto(&[
        &"render",
        &cave,
        &"--out",
        &dir.join("render"),
        &"--json",
        &"--format",
        &"exr",
    ])))
    .unwrap();
    assert_eq!(r["format"], "exr");
    assert_eq!(r["outputs"].as_array().unwrap().len(), 2);
}

#[test]
fn missing_files_name_the_file() {
    let dir = scratch("missing");
    let nope = dir.join("nope.json");
    let gbc = dir.join("nope.gbc");
    let out = dir.join("out");
    user_error(&grotto(&[&"compile", &nope, &"-o", &gbc]), &["nope.json"]);
    user_error(&grotto(&[&"render", &nope, &"--out", &out]), &["nope.json"]);
    user_error(&grotto(&[&"info", &nope]), &["nope.json"]);
    user_error(&grotto(&[&"run", &gbc, &"--out", &out]), &["nope.gbc"]);
    user_error(&grotto(&[&"disasm", &gbc]), &["nope.gbc"]);
    user_error(
        &grotto(&[&"export-c", &gbc, &"-o", &dir.join("x.h")]),
        &["nope.gbc"],
    );
    assert!(!gbc.exists() && !out.exists());
}

#[test]
fn garbage_projects_give_the_line_and_column() {
    let dir = scratch("garbage-project");
    let bad = dir.join("bad.json");
    std::fs::write(&bad, "{\n  \"grotto\": 1,\n  \"nodes\": [ oops ]\n}\n").unwrap();
    user_error(
        &grotto(&[&"compile", &bad, &"-o", &dir.join("x.gbc")]),
        &["bad.json:3:"],
    );
    user_error(&grotto(&[&"info", &bad]), &["bad.json:3:"]);
    std::fs::write(&bad, [0xff, 0xfe, 0x00, 0x41]).unwrap();
    user_error(
        &grotto(&[&"render", &bad, &"--out", &dir.join("o")]),
        &["bad.json:1:1", "UTF-8"],
    );
    std::fs::write(&bad, "").unwrap();
    user_error(
        &grotto(&[&"compile", &bad, &"-o", &dir.join("x.gbc")]),
        &["bad.json"],
    );
    assert!(!dir.join("x.gbc").exists(), "nothing written on error");
}

#[test]
fn invalid_graphs_name_the_node() {
    let dir = scratch("invalid-graph");
    let text = std::fs::read_to_string(root().join("samples/rock.json")).unwrap();
    let mut doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    // Drop every link: the operators with inputs lose them.
    doc["links"] = serde_json::json!([]);
    let bad = dir.join("unlinked.json");
    std::fs::write(&bad, doc.to_string()).unwrap();
    let o = grotto(&[&"compile", &bad, &"-o", &dir.join("x.gbc")]);
    user_error(&o, &["unlinked.json", "node", "not connected"]);
}

#[test]
fn bad_bytecode_gives_the_byte_offset() {
    let dir = scratch("bad-bytecode");
    let gbc = dir.join("rock.gbc");
    ok(&grotto(&[
        &"compile",
        &root().join("samples/rock.json"),
        &"-o",
        &gbc,
    ]));
    let bytes = std::fs::read(&gbc).unwrap();
    let out = dir.join("out");

    let garbage = dir.join("garbage.gbc");
    std::fs::write(&garbage, b"hello, world").unwrap();
    user_error(
        &grotto(&[&"run", &garbage, &"--out", &out]),
        &["garbage.gbc", "byte 0", "magic"],
    );
    user_error(&grotto(&[&"disasm", &garbage]), &["garbage.gbc", "byte 0"]);

    let truncated = dir.join("truncated.gbc");
    std::fs::write(&truncated, &bytes[..bytes.len() - 3]).unwrap();
    for cmd in ["run", "info", "export-c", "disasm"] {
        let o = match cmd {
            "run" => grotto(&[&cmd, &truncated, &"--out", &out]),
            "export-c" => grotto(&[&cmd, &truncated, &"-o", &dir.join("t.h")]),
            _ => grotto(&[&cmd, &truncated]),
        };
        user_error(&o, &["truncated.gbc", "byte "]);
    }
    let mut wrong_version = bytes.clone();
    wrong_version[3] = 9;
    let v = dir.join("v9.gbc");
    std::fs::write(&v, &wrong_version).unwrap();
    user_error(
        &grotto(&[&"run", &v, &"--out", &out]),
        &["v9.gbc", "byte 3", "version 9"],
    );
    assert!(
        !out.exists() && !dir.join("t.h").exists(),
        "nothing written on error"
    );
    user_error(
        &grotto(&[&"compile", &gbc, &"-o", &dir.join("again.gbc")]),
        &["rock.gbc", "bytecode, not a project"],
    );
}

#[test]
fn bad_arguments_are_user_errors() {
    let dir = scratch("bad-args");
    let rock = root().join("samples/rock.json");
    let out = dir.join("o");
    user_error(
        &grotto(&[&"render", &rock, &"--out", &out, &"--threads", &"0"]),
        &["--threads"],
    );
    user_error(
        &grotto(&[&"render", &rock, &"--out", &out, &"--size", &"0"]),
        &["--size"],
    );
    user_error(
        &grotto(&[&"render", &rock, &"--out", &out, &"--mesh-texture", &"nope"]),
        &["rock.json", "nope"],
    );
    let cave = root().join("samples/rock_lump.json");
    user_error(
        &grotto(&[
            &"render",
            &cave,
            &"--out",
            &out,
            &"--mesh-texture",
            &"density",
        ]),
        &["rock_lump.json", "\"density\" is not a 1D or 2D texture"],
    );
    assert!(!out.exists(), "refused before anything ran or was written");
    let o = grotto(&[&"render", &rock, &"--out", &out, &"--format", &"jpeg"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let o = grotto(&[&"frobnicate"]);
    assert_eq!(o.status.code(), Some(1));
    let o = grotto(&[&"--help"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(stdout(&o).contains("render"));
    let o = grotto(&[&"--version"]);
    assert!(ok(&o).starts_with("grotto "));
}

#[test]
fn no_input_makes_it_panic_abort_or_crash() {
    // Random bytes and mutations of real files through every subcommand that reads them: the
    // status is always 0 or 1 (never 101 for a panic, never a signal).
    let dir = scratch("never-panics");
    let gbc = dir.join("cave.gbc");
    ok(&grotto(&[
        &"compile",
        &root().join("samples/rock_lump.json"),
        &"-o",
        &gbc,
    ]));
    let program = std::fs::read(&gbc).unwrap();
    let project = std::fs::read(root().join("samples/rock.json")).unwrap();
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    let input = dir.join("input");
    let out = dir.join("out");
    for case in 0..120 {
        let base = if case % 2 == 0 { &program } else { &project };
        let mut bytes = base.clone();
        match case % 3 {
            0 => {
                let n = (next() % 64) as usize;
                bytes = (0..n).map(|_| next() as u8).collect();
                if case % 4 == 0 {
                    bytes.splice(0..0, *b"GRT\x01");
                }
            }
            1 => {
                for _ in 0..1 + next() % 4 {
                    let i = (next() as usize) % bytes.len();
                    bytes[i] = next() as u8;
                }
            }
            _ => bytes.truncate((next() as usize) % bytes.len()),
        }
        std::fs::write(&input, &bytes).unwrap();
        for cmd in ["run", "info", "disasm", "compile"] {
            let o = match cmd {
                "run" => grotto(&[&cmd, &input, &"--out", &out, &"--threads", &"2"]),
                "compile" => grotto(&[&cmd, &input, &"-o", &dir.join("x.gbc")]),
                "info" => grotto(&[&cmd, &"--no-run", &input]),
                _ => grotto(&[&cmd, &input]),
            };
            let code = o.status.code();
            assert!(
                matches!(code, Some(0) | Some(1)),
                "case {case} {cmd}: {code:?} {}\ninput {:02x?}",
                stderr(&o),
                bytes
            );
        }
    }
}

/// No Rust debug names in what a user reads: no braces, no `CamelCase` words such as
/// `GridMismatch`, `OutOfRange`, `BadVarint` or `NoSize` (file names in these tests are lower case).
fn in_words(o: &std::process::Output) {
    let err = stderr(o);
    assert!(!err.contains('{') && !err.contains('}'), "{err}");
    for word in err.split(|c: char| !c.is_alphanumeric()) {
        if ["KiB", "MiB", "GiB"].contains(&word) {
            continue;
        }
        let camel = word
            .chars()
            .zip(word.chars().skip(1))
            .any(|(a, b)| a.is_lowercase() && b.is_uppercase());
        assert!(!camel, "{err:?} has the debug name {word:?}");
    }
}

/// A project made of `nodes`, `links` and `outputs` (JSON lists' contents), written to `path`.
fn project_file(path: &Path, size: &str, nodes: &str, links: &str, outputs: &str) {
    std::fs::write(
        path,
        format!(
            "{{\"format\": \"grotto-project\", \"version\": 1, \"size\": {size}, \"nodes\": [{nodes}], \"links\": [{links}], \"outputs\": [{outputs}]}}"
        ),
    )
    .unwrap();
}

#[test]
fn every_project_error_names_the_file_and_where_in_words() {
    let dir = scratch("project-errors");
    let p = dir.join("p.json");
    let gbc = dir.join("p.gbc");
    let compile = |needles: &[&str]| {
        let o = grotto(&[&"compile", &p, &"-o", &gbc]);
        user_error(&o, needles);
        in_words(&o);
    };
    std::fs::write(&p, "").unwrap();
    compile(&["p.json: the file is empty"]);
    std::fs::write(
        &p,
        "{\"format\": \"grotto-project\", \"version\": 1.0, \"nodes\": []}",
    )
    .unwrap();
    compile(&["p.json: \"version\" must be a whole number such as 1, not 1.0"]);
    std::fs::write(
        &p,
        "{\"format\": \"grotto-project\", \"version\": 1,\n \"nodes\": [{\"id\": 0}]}",
    )
    .unwrap();
    compile(&["p.json:2:", "node id 0 is not from 1"]);
    let node =
        |id: u32, op: &str, extra: &str| format!("{{\"id\": {id}, \"op\": \"{op}\"{extra}}}");
    let two = [
        node(1, "perlin", ""),
        node(2, "voronoi", ""),
        node(3, "invert", ""),
    ]
    .join(",");
    project_file(
        &p,
        "[16, 16]",
        &two,
        r#"{"from": 1, "to": 3, "input": "in"}, {"from": 2, "to": 3, "input": "in"}"#,
        r#"{"name": "o", "node": 3}"#,
    );
    compile(&[
        "p.json: the 2nd link goes into node #3's input \"in\", which already has a link from node #1",
    ]);
    project_file(
        &p,
        "[16, 16]",
        &two,
        r#"{"from": 99, "to": 3, "input": "in"}"#,
        r#"{"name": "o", "node": 3}"#,
    );
    compile(&["p.json: the 1st link comes from node #99, which does not exist"]);
    // Graph errors: the node with its operator and name, numbers in full, kinds in words.
    project_file(
        &p,
        "[16, 16]",
        &node(
            1,
            "voronoi",
            r#", "name": "cells", "params": {"count": 2147483648}"#,
        ),
        "",
        r#"{"name": "o", "node": 1}"#,
    );
    compile(&["p.json: node #1 (voronoi \"cells\"): parameter \"count\" = 2147483648 is outside"]);
    let stops = (0..17)
        .map(|i| {
            format!(
                "{{\"at\": {}, \"color\": \"#000000ff\"}}",
                f64::from(i) / 16.0
            )
        })
        .collect::<Vec<_>>()
        .join(",");
    project_file(
        &p,
        "[16, 16]",
        &[
            node(1, "perlin", ""),
            node(
                2,
                "gradient",
                &format!(", \"params\": {{\"stops\": [{stops}]}}"),
            ),
        ]
        .join(","),
        r#"{"from": 1, "to": 2, "input": "in"}"#,
        r#"{"name": "o", "node": 2}"#,
    );
    compile(&[
        "node #2 (gradient): parameter \"stops\" has 17 gradient stops; a gradient takes 1 to 16",
    ]);
    project_file(
        &p,
        "[8, 8, 8]",
        &[
            node(1, "voronoi", ""),
            node(2, "marching_cubes", ""),
            node(3, "blur", ""),
        ]
        .join(","),
        r#"{"from": 1, "to": 2, "input": "volume"}, {"from": 2, "to": 3, "input": "in"}"#,
        r#"{"name": "o", "node": 3}"#,
    );
    compile(&["node #3 (blur): input \"in\" takes a field, but node #2 gives a mesh"]);
    // The runtime's refusal, mapped to the node: sizes that do not match.
    project_file(
        &p,
        "[16, 16]",
        &[
            node(1, "perlin", ""),
            node(2, "voronoi", r#", "size": [32, 32]"#),
            node(3, "add", ""),
        ]
        .join(","),
        r#"{"from": 1, "to": 3, "input": "a"}, {"from": 2, "to": 3, "input": "b"}"#,
        r#"{"name": "o", "node": 3}"#,
    );
    compile(&["p.json: node #3 (add): the 2nd input's size differs from the first input's"]);
    // Past the limits: the message says how to raise them.
    let rock = root().join("samples/rock.json");
    let o = grotto(&[&"compile", &rock, &"-o", &gbc, &"--max-fuel", &"1000"]);
    user_error(
        &o,
        &[
            "rock.json: node #",
            "units of work (fuel), over the limit of 1000",
            "--limits batch",
        ],
    );
    in_words(&o);
    let o = grotto(&[
        &"compile",
        &rock,
        &"-o",
        &gbc,
        &"--max-memory",
        &"1",
        &"--limits",
        &"batch",
    ]);
    user_error(
        &o,
        &["rock.json: node #", "of memory at its peak", "--max-memory"],
    );
    in_words(&o);
    assert!(!gbc.exists(), "nothing written on error");
    ok(&grotto(&[
        &"compile",
        &rock,
        &"-o",
        &gbc,
        &"--limits",
        &"batch",
    ]));
    user_error(
        &grotto(&[&"compile", &rock, &"-o", &gbc, &"--max-fuel", &"0"]),
        &["--max-fuel"],
    );
    user_error(
        &grotto(&[&"compile", &rock, &"-o", &gbc, &"--max-memory", &"0"]),
        &["--max-memory"],
    );
    // A file over the read limit is refused by its length, before it is read.
    let huge = dir.join("huge.json");
    std::fs::File::create(&huge)
        .unwrap()
        .set_len(grotto_graph::project::MAX_FILE_BYTES + 1)
        .unwrap();
    user_error(
        &grotto(&[&"info", &huge]),
        &["huge.json: the file is", "projects are read up to 32 MiB"],
    );
}

#[test]
fn every_program_error_names_the_file_the_byte_and_the_instruction_in_words() {
    use grotto_runtime::{Limits, Program, ValidateErrorKind as V};
    let dir = scratch("program-errors");
    let gbc = dir.join("rock.gbc");
    ok(&grotto(&[
        &"compile",
        &root().join("samples/rock.json"),
        &"-o",
        &gbc,
    ]));
    let bytes = std::fs::read(&gbc).unwrap();
    let out = dir.join("out");
    // One mutated byte for each kind of error the decoder and validator give: found by trying
    // every byte and some values, classified by the runtime's own error kinds.
    let first = |s: String| {
        s.split([' ', '{', '('])
            .next()
            .unwrap_or_default()
            .to_string()
    };
    let key_of = |m: &[u8]| -> Option<String> {
        match Program::decode(m) {
            Err(e) => Some(format!("decode {}", first(format!("{:?}", e.kind)))),
            Ok(p) => p.validate(&Limits::default()).err().map(|e| match e.kind {
                V::Type(t) => format!("type {}", first(format!("{t:?}"))),
                k => format!("validate {}", first(format!("{k:?}"))),
            }),
        }
    };
    let mut found: Vec<(String, Vec<u8>)> = Vec::new();
    for i in 4..bytes.len() {
        for v in [0u8, 1, 2, 7, 0x40, 0x7f, 0x80, 0xf9, 0xff] {
            let mut m = bytes.clone();
            m[i] = v;
            if let Some(key) = key_of(&m)
                && !found.iter().any(|(k, _)| *k == key)
            {
                found.push((key, m));
            }
        }
    }
    let keys: Vec<&str> = found.iter().map(|(k, _)| k.as_str()).collect();
    for needed in ["decode BadParam", "decode UnknownOpcode"] {
        assert!(
            keys.contains(&needed),
            "no mutation gives {needed}: {keys:?}"
        );
    }
    assert!(
        keys.iter()
            .filter(|k| k.starts_with("type ") || k.starts_with("validate "))
            .count()
            >= 3,
        "{keys:?}"
    );
    for (key, m) in &found {
        let f = dir.join("m.gbc");
        std::fs::write(&f, m).unwrap();
        for cmd in ["run", "disasm", "info", "export-c"] {
            let o = match cmd {
                "run" => grotto(&[&cmd, &f, &"--out", &out]),
                "export-c" => grotto(&[&cmd, &f, &"-o", &dir.join("m.h")]),
                _ => grotto(&[&cmd, &f]),
            };
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(1), "{key} {cmd}: {err}");
            let line = err.lines().last().unwrap_or_default();
            assert!(
                line.starts_with("grotto: ") && line.contains("m.gbc: byte "),
                "{key} {cmd}: {err}"
            );
            in_words(&o);
        }
    }
    assert!(
        !out.exists() && !dir.join("m.h").exists(),
        "nothing written on error"
    );
    // A run that fails names the file and the instruction: fuel is checked before it runs.
    let o = grotto(&[&"run", &gbc, &"--out", &out, &"--max-fuel", &"1000"]);
    user_error(
        &o,
        &["rock.gbc: byte ", "units of work (fuel)", "--limits batch"],
    );
    in_words(&o);
}

#[test]
fn a_run_out_of_memory_names_the_file_and_the_instruction() {
    // 1 GiB of RGBA (8192² constant) passes validation (4 GiB limit) but not a 600 MB address
    // space: the allocator refuses and the runtime says so instead of aborting.
    let dir = scratch("out-of-memory");
    let p = dir.join("big.json");
    project_file(
        &p,
        "[8192, 8192]",
        r#"{"id": 1, "op": "constant"}"#,
        "",
        r#"{"name": "o", "node": 1}"#,
    );
    let gbc = dir.join("big.gbc");
    // Batch limits: the test is about the allocator, whatever the default memory limit is.
    ok(&grotto(&[
        &"compile",
        &p,
        &"-o",
        &gbc,
        &"--limits",
        &"batch",
    ]));
    let o = Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 600000 && exec \"$0\" run \"$1\" --out \"$2\" --threads 1 --limits batch")
        .arg(grotto_bin())
        .arg(&gbc)
        .arg(dir.join("out"))
        .output()
        .unwrap();
    user_error(&o, &["big.gbc: byte ", "(constant): out of memory"]);
    in_words(&o);
}

#[test]
fn info_json_gives_a_nodes_name_its_own_field() {
    let i: serde_json::Value = serde_json::from_str(&ok(&grotto(&[
        &"info",
        &root().join("samples/rock.json"),
        &"--json",
        &"--no-run",
    ])))
    .unwrap();
    let nodes = i["nodes"].as_array().unwrap();
    let height = nodes.iter().find(|n| n["name"] == "height").unwrap();
    assert_eq!(height["operator"], "multiply");
    assert!(
        nodes
            .iter()
            .all(|n| !n["operator"].as_str().unwrap().contains('"'))
    );
    assert!(nodes.iter().any(|n| n["name"].is_null()));
    assert!(nodes.iter().all(|n| {
        n["class"]
            .as_str()
            .unwrap()
            .chars()
            .all(|c| c.is_lowercase())
    }));
}

#[test]
fn info_on_a_100000_node_chain_works() {
    // The size map was quadratic (over a minute here); graph-core counts its work to prove it
    // linear, this only shows the command line finishing with the right total.
    let dir = scratch("long-chain");
    let nodes: Vec<String> = std::iter::once("{\"id\": 1, \"op\": \"constant\"}".to_string())
        .chain((2..=100_001).map(|i| format!("{{\"id\": {i}, \"op\": \"invert\"}}")))
        .collect();
    let links: Vec<String> = (2..=100_001)
        .map(|i| format!("{{\"from\": {}, \"to\": {i}, \"input\": \"in\"}}", i - 1))
        .collect();
    let p = dir.join("chain.json");
    project_file(
        &p,
        "[1, 1]",
        &nodes.join(","),
        &links.join(","),
        r#"{"name": "o", "node": 100001}"#,
    );
    let i: serde_json::Value =
        serde_json::from_str(&ok(&grotto(&[&"info", &p, &"--json"]))).unwrap();
    assert_eq!(i["nodes"].as_array().unwrap().len(), 100_001);
    let packed: i64 = i["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n["packed"].as_i64().unwrap())
        .sum();
    assert!(packed > 0 && packed < i["packed_bytes"].as_i64().unwrap());
}

#[test]
fn ops_lists_every_operator_and_shows_one_as_files_write_it() {
    let list = ok(&grotto(&[&"ops"]));
    for def in grotto_runtime::OPS.iter() {
        assert!(
            list.lines()
                .any(|l| l.split_whitespace().next() == Some(def.name)),
            "{} missing from the list",
            def.name
        );
    }
    let one = ok(&grotto(&[&"ops", &"terrain_material"]));
    assert!(one.starts_with("terrain_material — "), "{one}");
    for needle in [
        "detail",
        "a material, optional",
        "steep_from",
        "0 … 1",
        "default 0.25",
    ] {
        assert!(one.contains(needle), "{one:?} lacks {needle:?}");
    }
    user_error(
        &grotto(&[&"ops", &"no_such_operator"]),
        &["no operator is called \"no_such_operator\""],
    );
}
