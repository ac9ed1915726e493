//! The command line never loses or damages a file: an output that is an input is refused, a
//! project is not replaced without `--force`, links are followed and modes kept, temporary files
//! never outlive a write, every file name of a render is planned before anything is written, and
//! the names of embedded arrays are valid C.

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: tests

use std::path::Path;
use std::process::Command;

use grotto_tests::*;

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn an_output_that_is_an_input_is_refused_by_any_name() {
    let dir = scratch("same-path");
    let project = dir.join("p.json");
    std::fs::copy(root().join("samples/rock.json"), &project).unwrap();
    let before = std::fs::read(&project).unwrap();
    for (output, force) in [
        ("p.json", false),
        ("./p.json", true),
        ("sub/../p.json", true),
    ] {
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        let out = dir.join(output);
        let mut args: Vec<&dyn AsRef<std::ffi::OsStr>> = vec![&"compile", &project, &"-o", &out];
        if force {
            args.push(&"--force");
        }
        user_error(&grotto(&args), &["p.json", "is the input file"]);
    }
    assert_eq!(
        std::fs::read(&project).unwrap(),
        before,
        "the project is untouched"
    );

    let gbc = dir.join("p.gbc");
    ok(&grotto(&[&"compile", &project, &"-o", &gbc]));
    let program = std::fs::read(&gbc).unwrap();
    for cmd in ["export-c", "export-rust"] {
        user_error(
            &grotto(&[&cmd, &gbc, &"-o", &gbc, &"--force"]),
            &["p.gbc", "is the input file"],
        );
    }
    #[cfg(unix)]
    {
        // A hard link to the input is the input.
        let hard = dir.join("hard.h");
        std::fs::hard_link(&gbc, &hard).unwrap();
        user_error(
            &grotto(&[&"export-c", &gbc, &"-o", &hard]),
            &["hard.h", "is the input file"],
        );
    }
    assert_eq!(std::fs::read(&gbc).unwrap(), program);

    // A project whose file name is one of its own outputs' files: render refuses before running.
    let named = dir.join("albedo.png");
    std::fs::copy(root().join("samples/rock.json"), &named).unwrap();
    user_error(
        &grotto(&[&"render", &named, &"--out", &dir, &"--format", &"png8"]),
        &["albedo.png", "is the input file"],
    );
    assert_eq!(std::fs::read(&named).unwrap(), before);
    assert!(!dir.join("normal.png").exists(), "nothing was written");
}

#[test]
fn a_project_is_replaced_only_with_force() {
    let dir = scratch("force");
    let rock = root().join("samples/rock.json");
    let other = dir.join("other.json");
    std::fs::copy(root().join("samples/rock_lump.json"), &other).unwrap();
    user_error(
        &grotto(&[&"compile", &rock, &"-o", &other]),
        &["other.json", "is a Grotto project", "--force"],
    );
    assert!(grotto_graph::project::load(&other).is_ok());
    ok(&grotto(&[&"compile", &rock, &"-o", &other, &"--force"]));
    assert!(std::fs::read(&other).unwrap().starts_with(b"GRT"));
    // Any other file is replaced as always.
    let old = dir.join("old.gbc");
    std::fs::write(&old, b"not a project").unwrap();
    ok(&grotto(&[&"compile", &rock, &"-o", &old]));
}

#[test]
fn writes_follow_links_keep_modes_and_leave_no_temporary_files() {
    let dir = scratch("atomic");
    let rock = root().join("samples/rock.json");
    // An output naming a folder: refused before anything is written, nothing left behind.
    std::fs::create_dir(dir.join("folder.gbc")).unwrap();
    user_error(
        &grotto(&[&"compile", &rock, &"-o", &dir.join("folder.gbc")]),
        &["folder.gbc", "is a folder"],
    );
    assert_eq!(names(&dir), ["folder.gbc"]);
    assert!(names(&dir.join("folder.gbc")).is_empty());
    // A temporary file a killed grotto left (its process is gone) is reclaimed by the next
    // write of that file.
    let stale = dir.join(".rock.gbc.grotto-4294967295-7.tmp");
    std::fs::write(&stale, vec![0u8; 4096]).unwrap();
    ok(&grotto(&[&"compile", &rock, &"-o", &dir.join("rock.gbc")]));
    assert_eq!(names(&dir), ["folder.gbc", "rock.gbc"]);
    // A file where a render's folder should be is refused before anything runs.
    user_error(
        &grotto(&[&"render", &rock, &"--out", &dir.join("rock.gbc")]),
        &["rock.gbc", "is a file, not a folder"],
    );
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let target = dir.join("folder.gbc/real.gbc");
        std::fs::write(&target, b"old").unwrap();
        std::fs::set_permissions(&target, std::fs::Permissions::from_mode(0o640)).unwrap();
        let link = dir.join("link.gbc");
        std::os::unix::fs::symlink("folder.gbc/real.gbc", &link).unwrap();
        ok(&grotto(&[&"compile", &rock, &"-o", &link]));
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert!(std::fs::read(&target).unwrap().starts_with(b"GRT"));
        let mode = std::fs::metadata(&target).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o640, "the file keeps its mode");
        let dangling = dir.join("dangling.gbc");
        std::os::unix::fs::symlink("nowhere/x.gbc", &dangling).unwrap();
        user_error(
            &grotto(&[&"compile", &rock, &"-o", &dangling]),
            &[
                "dangling.gbc",
                "symbolic link to a file that does not exist",
            ],
        );
    }
}

#[test]
fn every_file_of_a_render_is_planned_so_no_output_overwrites_another() {
    let dir = scratch("plan");
    // A 3D output "c" writes c_z000 … c_z007; a 2D output "c_z005" would overwrite slice 5.
    let project = dir.join("clash.json");
    std::fs::write(
        &project,
        r#"{"format": "grotto-project", "version": 1, "size": [8, 8, 8],
            "nodes": [{"id": 1, "op": "voronoi"}, {"id": 2, "op": "constant", "size": [8, 8]}],
            "outputs": [{"name": "c", "node": 1}, {"name": "c_z005", "node": 2}]}"#,
    )
    .unwrap();
    let out = dir.join("out");
    let o = grotto(&[&"render", &project, &"--out", &out, &"--format", &"png16"]);
    let summary = ok(&o);
    let warning = stderr(&o);
    assert_eq!(warning.lines().count(), 1, "{warning}");
    assert!(
        warning.starts_with("grotto: warning: output \"c_z005\" is written as \"c_z005_2\""),
        "{warning}"
    );
    assert!(summary.contains("c_z005_2"), "{summary}");
    let mut expected: Vec<String> = (0..8).map(|z| format!("c_z{z:03}.png")).collect();
    expected.push("c_z005_2.png".into());
    expected.sort();
    assert_eq!(names(&out), expected);
    // Slice 5 is the volume's (8 channels… 1 channel, 8×8), not the constant's RGBA.
    let slice = image::open(out.join("c_z005.png")).unwrap();
    assert_eq!(slice.color().channel_count(), 1);
}

#[test]
fn embedded_arrays_have_valid_unreserved_c_names() {
    let dir = scratch("c-names");
    let gbc = dir.join("int.gbc");
    ok(&grotto(&[
        &"compile",
        &root().join("samples/sphere.json"),
        &"-o",
        &gbc,
    ]));
    for bad in ["int", "__x", "_Bool", "my prog", "3d", ""] {
        user_error(
            &grotto(&[&"export-c", &gbc, &"-o", &dir.join("x.h"), &"--name", &bad]),
            &["--name"],
        );
    }
    assert!(!dir.join("x.h").exists());
    // A file stem that is a keyword or starts with a digit is made a valid name.
    let header = dir.join("int.h");
    let line = ok(&grotto(&[&"export-c", &gbc, &"-o", &header]));
    assert!(line.contains("`grotto_int`"), "{line}");
    let c = dir.join("use.c");
    std::fs::write(
        &c,
        "#include \"int.h\"\nint main(void) { return grotto_int[0] == 'G' && GROTTO_INT_SIZE > 0 ? 0 : 1; }\n",
    )
    .unwrap();
    let exe = dir.join("use");
    let cc = Command::new("cc")
        .args(["-std=c99", "-Wall", "-Werror", "-pedantic", "-o"])
        .arg(&exe)
        .arg(&c)
        .output()
        .expect("a C compiler (cc)");
    assert!(
        cc.status.success(),
        "{}",
        String::from_utf8_lossy(&cc.stderr)
    );
    assert!(Command::new(&exe).status().unwrap().success());
}
