//! `grotto frame`: the frame description of a scene project at given times, through the real
//! binary — as text and JSON, the same at any thread count, and one clear line on bad input.

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test code

use std::path::PathBuf;

use grotto_graph::value::Key;
use grotto_graph::{Graph, Node, Output, ParamValue, Size, project};
use grotto_tests::*;

/// A two-scene project: a terrain under a camera path with a caption, then an orbit around it.
fn scene_project(dir: &std::path::Path) -> PathBuf {
    let mut g = Graph::new();
    g.size = Size::d2(64, 64);
    let height = g.add(Node::new("voronoi").with("count", 9.0));
    let terrain = g.add(Node::new("terrain"));
    g.connect(height, terrain, 0);
    let material = g.add(Node::new("terrain_material"));
    let object = g.add(Node::new("object").with("x", -0.5).with("z", -0.5));
    g.connect(terrain, object, 0);
    g.connect(material, object, 1);
    let keys = vec![
        Key {
            time: 0.0,
            position: [0.0, 0.5, 1.5],
            view: [0.0, -0.3, -1.0],
            up: [0.0, 1.0, 0.0],
            fov: 60.0,
        },
        Key {
            time: 5.0,
            position: [0.25, 0.75, 1.0],
            view: [0.0, -0.5, -1.0],
            up: [0.0, 1.0, 0.0],
            fov: 45.0,
        },
    ];
    let path = g.add(Node::new("camera_path").with("keys", ParamValue::Keys(keys)));
    let sky = g.add(Node::new("sky").sized(Size::d2(32, 32)));
    let first = g.add(Node::new("scene").with("duration", 5.0));
    g.connect(object, first, 0);
    g.connect(path, first, 1);
    g.connect(sky, first, 2);
    let orbit = g.add(Node::new("orbit").with("radius", 2.0));
    let second = g.add(Node::new("scene").with("duration", 4.0));
    g.connect(object, second, 0);
    g.connect(orbit, second, 1);
    let both = g.add(Node::new("sequence"));
    g.connect(first, both, 0);
    g.connect(second, both, 1);
    let caption = g.add(
        Node::new("text")
            .with("text", ParamValue::Text("Hory".into()))
            .with("start", 1.0)
            .with("duration", 2.0),
    );
    let timeline = g.add(Node::new("timeline"));
    g.connect(both, timeline, 0);
    g.connect(caption, timeline, 1);
    g.outputs.push(Output {
        name: "intro".into(),
        node: timeline,
    });
    let file = dir.join("scene.json");
    project::save(&g, &file).unwrap();
    file
}

fn frames(o: &std::process::Output) -> serde_json::Value {
    serde_json::from_str(&ok(o)).unwrap()
}

#[test]
fn frame_prints_the_camera_objects_captions_and_fade_at_each_time() {
    let dir = scratch("frame/basic");
    let file = scene_project(&dir);
    let doc = frames(&grotto(&[
        &"frame", &file, &"--json", &"--time", &"0", &"--time", &"5", &"--time", &"2", &"--time",
        &"7", &"--time", &"100",
    ]));
    assert_eq!(doc["duration"], 9.0);
    assert_eq!(doc["scenes"].as_array().unwrap().len(), 2);
    let f = doc["frames"].as_array().unwrap();
    // At 0 s: the first key's position, black (fade in), no caption yet.
    assert_eq!(
        f[0]["camera"]["position"],
        serde_json::json!([0.0, 0.5, 1.5])
    );
    assert_eq!(f[0]["fade"], 1.0);
    assert_eq!(f[0]["glyphs"], 0);
    assert_eq!(f[0]["objects"][0]["triangles"], 2 * 63 * 63);
    // At 5 s the second scene starts (an orbit at distance 2 with a 20° view).
    assert_eq!(f[1]["scene"], 1);
    assert_eq!(f[1]["scene_time"], 0.0);
    let p = f[1]["camera"]["position"].as_array().unwrap();
    let r = (p[0].as_f64().unwrap().powi(2) + p[2].as_f64().unwrap().powi(2)).sqrt();
    assert!((r - 2.0).abs() < 1e-4, "{p:?}");
    assert!((f[1]["camera"]["fov_y_degrees"].as_f64().unwrap() - 20.0).abs() < 1e-3);
    // At 2 s the caption shows its four letters, the first scene in full light.
    assert_eq!(
        (f[2]["glyphs"].as_u64(), f[2]["fade"].as_f64()),
        (Some(4), Some(0.0))
    );
    assert!(f[2]["sky"].is_u64(), "the first scene has a sky");
    // The second scene has no sky: its background is the fog colour.
    assert!(f[3]["sky"].is_null());
    // Past the end: held and marked ended.
    assert_eq!(
        (f[4]["time"].as_f64(), f[4]["ended"].as_bool()),
        (Some(9.0), Some(true))
    );
    // The text form says the same in a line per time.
    let text = ok(&grotto(&[&"frame", &file, &"--time", &"2"]));
    assert!(
        text.contains("scene 0 at 2.00 s") && text.contains("4 glyphs"),
        "{text}"
    );
}

#[test]
fn frames_are_the_same_at_any_thread_count() {
    let dir = scratch("frame/threads");
    let file = scene_project(&dir);
    let times: Vec<String> = (0..20).map(|i| format!("{}", i as f32 * 0.45)).collect();
    let mut args: Vec<&dyn AsRef<std::ffi::OsStr>> = vec![&"frame", &file, &"--json"];
    for t in &times {
        args.push(&"--time");
        args.push(t);
    }
    let mut one = args.clone();
    one.extend([&"--threads" as &dyn AsRef<std::ffi::OsStr>, &"1"]);
    let mut two = args.clone();
    two.extend([&"--threads" as &dyn AsRef<std::ffi::OsStr>, &"2"]);
    let (a, b) = (frames(&grotto(&one)), frames(&grotto(&two)));
    assert_eq!(a["frames"], b["frames"]);
    let sums: std::collections::BTreeSet<_> = a["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["checksum"].as_str().unwrap().to_string())
        .collect();
    assert!(sums.len() > 15, "the frames change over time");
}

#[test]
fn bad_inputs_are_one_line_naming_the_file() {
    let dir = scratch("frame/bad");
    // No timeline: a texture project.
    let rock = root().join("samples/rock.json");
    let o = grotto(&[&"frame", &rock]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains("rock.json") && e.contains("no timeline or scene"),
        "{e}"
    );
    assert_eq!(e.lines().count(), 1, "{e}");
    // A missing file.
    let o = grotto(&[&"frame", &dir.join("nope.json")]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("nope.json"));
    // Truncated bytecode of a scene program.
    let file = scene_project(&dir);
    let gbc = dir.join("scene.gbc");
    ok(&grotto(&[&"compile", &file, &"-o", &gbc]));
    let bytes = std::fs::read(&gbc).unwrap();
    let cut = dir.join("cut.gbc");
    std::fs::write(&cut, &bytes[..bytes.len() - 3]).unwrap();
    let o = grotto(&[&"frame", &cut]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.contains("cut.gbc") && e.contains("byte "), "{e}");
    // And the whole program plays from bytecode just as from the project.
    let a = frames(&grotto(&[&"frame", &gbc, &"--json", &"--time", &"3.3"]));
    let b = frames(&grotto(&[&"frame", &file, &"--json", &"--time", &"3.3"]));
    assert_eq!(a["frames"], b["frames"]);
    // A time that is not a number.
    let o = grotto(&[&"frame", &file, &"--time", &"soon"]);
    assert_eq!(o.status.code(), Some(1));
}
