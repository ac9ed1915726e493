//! The thesis's four scenes as sample projects (issue 13): `samples/mountains.json`,
//! `seaside.json`, `tunnel.json`, `cave.json` and `intro.json`, which joins them. Every figure a
//! test expects is read from the projects themselves (sizes, durations, fades, thresholds), or is
//! a requirement of the issue (130,050 triangles, 4 KB raw, 2.5 KB packed).

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test code

use std::collections::HashMap;
use std::path::Path;

use grotto_graph::{Evaluator, Graph, NodeId, ParamValue, project, size_map};
use grotto_runtime::sample::Sampler;
use grotto_runtime::scene::{Frame, Intro, MaterialDesc};
use grotto_runtime::{Executor, Field, Value};
use grotto_tests::root;

/// The four scenes, in the intro's order.
const SCENES: [&str; 4] = ["mountains", "seaside", "tunnel", "cave"];

fn load(name: &str) -> Graph {
    let path = root().join(format!("samples/{name}.json"));
    let loaded = project::load(&path).unwrap_or_else(|e| panic!("{e}"));
    assert!(loaded.warnings.is_empty(), "{name}: {:?}", loaded.warnings);
    loaded.graph
}

/// The project's program, run, as an intro.
fn play(g: &Graph) -> Intro {
    let compiled = grotto_graph::compile(g).unwrap();
    let outputs = Executor::with_threads(2).run(&compiled.program).unwrap();
    Intro::new(&outputs).unwrap()
}

/// A parameter of a node as a number (its default where the file leaves it out).
fn num(g: &Graph, id: NodeId, name: &str) -> f32 {
    let node = &g.nodes[&id];
    let value = match node.params.get(name) {
        Some(v) => v.clone(),
        None => {
            let def = node.def().unwrap().params.iter().find(|p| p.name == name);
            ParamValue::default_for(def.unwrap_or_else(|| panic!("{} has no {name}", node.op)))
        }
    };
    match value {
        ParamValue::Num(v) => v,
        other => panic!("{}.{name} is {other:?}", node.op),
    }
}

fn nodes_of<'a>(g: &'a Graph, op: &'a str) -> impl Iterator<Item = NodeId> + 'a {
    g.nodes
        .iter()
        .filter(move |(_, n)| n.op == op)
        .map(|(id, _)| *id)
}

fn named(g: &Graph, name: &str) -> NodeId {
    let (id, _) = g
        .nodes
        .iter()
        .find(|(_, n)| n.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no node named {name}"));
    *id
}

fn mesh<'a>(intro: &'a Intro, frame: &Frame, object: usize) -> &'a grotto_runtime::field::Mesh {
    intro
        .resource(frame.objects[object].mesh)
        .and_then(Value::mesh)
        .unwrap()
}

fn material<'a>(intro: &'a Intro, frame: &Frame, object: usize) -> &'a MaterialDesc {
    &intro.materials()[frame.objects[object].material.0 as usize]
}

#[test]
fn every_scene_sample_compiles_validates_runs_and_plays() {
    for name in SCENES.iter().chain(&["intro"]) {
        let g = load(name);
        assert!(grotto_graph::validate(&g).is_empty(), "{name}");
        assert!(!g.description.is_empty() && !g.description.contains('\n'));
        let mut intro = play(&g);
        assert!(intro.duration() > 0.0, "{name}");
        let scenes: Vec<_> = intro.scene_spans().collect();
        for k in 0..=8 {
            let t = intro.duration() * k as f32 / 8.0;
            let f = intro.frame(t);
            assert!(f.scene.is_some(), "{name} at {t}");
            let c = &f.camera.view;
            assert!(
                c.position.iter().chain(&c.forward).all(|v| v.is_finite()),
                "{name} at {t}"
            );
            assert!(!f.objects.is_empty(), "{name} at {t}: nothing to draw");
            assert!((0.0..=1.0).contains(&f.fade));
            assert!(
                f.particles
                    .iter()
                    .all(|p| p.position.iter().all(|v| v.is_finite()))
            );
            assert!(
                f.vertices
                    .iter()
                    .all(|v| v.position.iter().all(|x| x.is_finite()))
            );
        }
        // What each scene simulates is there: the tunnel's moss and cobweb; the cave's
        // waterfalls, bubbles, lianas, carpets and boxes.
        for (i, _) in scenes.iter().enumerate() {
            let counts = intro.sim_counts(i).unwrap();
            let g_systems = |op: &str| nodes_of(&g, op).count() as u32;
            if *name != "intro" {
                assert_eq!(
                    counts.systems,
                    g_systems("particles")
                        + g_systems("carpet")
                        + g_systems("liana")
                        + g_systems("cobweb")
                        + g_systems("boxes"),
                    "{name}"
                );
            }
        }
    }
    let cave = play(&load("cave")).sim_counts(0).unwrap();
    assert!(cave.particles > 0 && cave.nodes > 0 && cave.springs > 0 && cave.boxes > 0);
    let tunnel = play(&load("tunnel")).sim_counts(0).unwrap();
    assert!(tunnel.particles > 0 && tunnel.springs > 0);
}

#[test]
fn the_two_terrains_have_exactly_130050_triangles() {
    for name in ["mountains", "seaside"] {
        let g = load(name);
        // The height map's size, from the project: 2 (w - 1)(h - 1) triangles.
        let terrain = nodes_of(&g, "terrain")
            .max_by_key(|&t| {
                let h = g.inputs_of(t)[0].unwrap();
                g.size_of(h).size[0] * g.size_of(h).size[1]
            })
            .unwrap();
        let height = g.inputs_of(terrain)[0].unwrap();
        let [w, h, _] = g.size_of(height).size;
        let expected = 2 * (w as usize - 1) * (h as usize - 1);
        assert_eq!(expected, 130_050, "{name}: a 256 x 256 height map");
        let mut intro = play(&g);
        let f = intro.frame(1.0);
        let counts: Vec<usize> = (0..f.objects.len())
            .filter(|&o| matches!(material(&intro, &f, o), MaterialDesc::Terrain(_)))
            .map(|o| mesh(&intro, &f, o).triangle_count())
            .collect();
        assert!(
            counts.contains(&expected),
            "{name}: terrains of {counts:?} triangles"
        );
    }
}

/// The cave-material object of a scene: its mesh, and the object → world placement as a
/// translation and a uniform scale (asserted to be one).
fn cave_object<'a>(
    intro: &'a Intro,
    f: &Frame,
) -> (&'a grotto_runtime::field::Mesh, [f32; 3], f32) {
    let o = (0..f.objects.len())
        .find(|&o| matches!(material(intro, f, o), MaterialDesc::Cave(_)))
        .expect("a cave-material object");
    let m = f.objects[o].model;
    let s = m[0];
    for (i, v) in m.iter().enumerate() {
        let want = match i {
            0 | 5 | 10 => s,
            12..=14 => *v,
            15 => 1.0,
            _ => 0.0,
        };
        assert!(
            (v - want).abs() < 1e-5,
            "placement is not a uniform scale: {m:?}"
        );
    }
    (mesh(intro, f, o), [m[12], m[13], m[14]], s)
}

/// The scene's volume (the node named `density_name`), at full size, and the threshold its
/// marching tetrahedra use.
fn volume(g: &Graph, density_name: &str) -> (Field, f32) {
    let density = named(g, density_name);
    let marching = nodes_of(g, "marching_tetrahedra")
        .find(|&m| g.inputs_of(m)[0] == Some(density))
        .expect("the volume is meshed");
    let v = Evaluator::new(1 << 30, 2)
        .evaluate(g, density, None, None, &mut |_, _| {})
        .unwrap();
    (
        v.value.field().unwrap().clone(),
        num(g, marching, "threshold"),
    )
}

/// For the tunnel and the cave: every camera position, every thirtieth of a second, is in the
/// air of the scene's volume (with a margin around it) and above the water; the mesh is closed,
/// consistently wound, and its normals point into the air.
fn check_cave_scene(name: &str, density_name: &str) {
    let g = load(name);
    let (field, threshold) = volume(&g, density_name);
    let sampler = Sampler::new(&field, 0);
    let size = field.shape().size;
    let n = *size.iter().max().unwrap() as f32;
    let mut intro = play(&g);
    let f = intro.frame(0.0);
    let (mesh, at, scale) = cave_object(&intro, &f);
    let mesh = mesh.clone();
    // Water: flat quads (terrains of height scale 0) placed at a height.
    let water: Vec<([f32; 3], f32)> = (0..f.objects.len())
        .filter(|&o| matches!(material(&intro, &f, o), MaterialDesc::Water(_)))
        .map(|o| {
            let m = f.objects[o].model;
            ([m[12], m[13], m[14]], m[0])
        })
        .collect();
    assert!(!water.is_empty(), "{name} has water");
    let density = |world: [f32; 3]| {
        let object = [0, 1, 2].map(|a| (world[a] - at[a]) / scale);
        for a in 0..3 {
            assert!(
                object[a] >= 0.0 && object[a] * n < size[a] as f32 - 1.0,
                "{name}: {world:?} is outside the volume"
            );
        }
        sampler.value(sampler.from_mesh(object))
    };
    let margin = 0.25; // world units around the camera that must be air as well
    let steps = (intro.duration() * 30.0).ceil() as usize;
    let mut lowest = f32::INFINITY;
    for k in 0..=steps {
        let t = intro.duration() * k as f32 / steps as f32;
        let p = intro.frame(t).camera.view.position;
        let mut probes = vec![p];
        for a in 0..3 {
            for d in [-margin, margin] {
                let mut q = p;
                q[a] += d;
                probes.push(q);
            }
        }
        for q in probes {
            let v = density(q);
            assert!(
                v < threshold,
                "{name} at {t:.2} s: the camera at {p:?} is in rock (density {v} at {q:?}, threshold {threshold})"
            );
        }
        for (w, s) in &water {
            // A quad covers x, z in [w, w + s/2] (a 2 x 2 terrain's vertices at 0 and 1/2).
            let over =
                p[0] >= w[0] && p[0] <= w[0] + s / 2.0 && p[2] >= w[2] && p[2] <= w[2] + s / 2.0;
            if over {
                lowest = lowest.min(p[1] - w[1]);
            }
        }
    }
    assert!(
        lowest > margin,
        "{name}: the camera goes {lowest} above the water"
    );

    // Closed and consistently wound: every directed edge once, and its reverse once.
    let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
    for t in mesh.indices.chunks_exact(3) {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            *edges.entry((a, b)).or_default() += 1;
        }
    }
    let open = edges
        .iter()
        .filter(|((a, b), c)| **c != 1 || edges.get(&(*b, *a)) != Some(&1))
        .count();
    assert_eq!(
        open,
        0,
        "{name}: {open} of {} edges are open or doubled",
        edges.len()
    );
    assert!(mesh.triangle_count() > 1000, "{name}: a real cave");

    // Facing the air: every vertex normal points down the density's gradient (the runtime's
    // central differences, interpolated: `Sampler::normal`, the outward normal of the solid),
    // and a step of half a sample along it goes toward lower density almost everywhere (not
    // quite everywhere: where the rock is flatter than the trilinear interpolation's error, as
    // on the nearly level floor, the two can disagree).
    let eps = 0.5 / n; // half a sample, in object space
    let (mut against_gradient, mut uphill, mut checked) = (0, 0, 0);
    for (p, nrm) in mesh.positions.iter().zip(&mesh.normals) {
        let g = sampler
            .normal(sampler.from_mesh(*p))
            .expect("a gradient at the surface");
        if g[0] * nrm[0] + g[1] * nrm[1] + g[2] * nrm[2] <= 0.0 {
            against_gradient += 1;
        }
        let out = [0, 1, 2].map(|a| p[a] + eps * nrm[a]);
        let inn = [0, 1, 2].map(|a| p[a] - eps * nrm[a]);
        if sampler.value(sampler.from_mesh(out)) >= sampler.value(sampler.from_mesh(inn)) {
            uphill += 1;
        }
        checked += 1;
    }
    assert!(checked > 1000, "{name}: {checked} vertices");
    assert_eq!(
        against_gradient, 0,
        "{name}: {against_gradient} of {checked} normals point into the rock"
    );
    assert!(
        uphill * 100 < checked,
        "{name}: {uphill} of {checked} normals step toward denser rock"
    );
    // And the triangles are wound so that they face the way their vertex normals do (by area:
    // a sliver's face normal says little), so back-face culling would keep what faces the air.
    let (mut along, mut total) = (0.0f64, 0.0f64);
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|i| mesh.positions[t[i] as usize]);
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let face = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        let area = f64::from((face[0] * face[0] + face[1] * face[1] + face[2] * face[2]).sqrt());
        let nrm = [0, 1, 2].map(|a| t.iter().map(|&i| mesh.normals[i as usize][a]).sum::<f32>());
        total += area;
        if face[0] * nrm[0] + face[1] * nrm[1] + face[2] * nrm[2] > 0.0 {
            along += area;
        }
    }
    assert!(
        along > 0.99 * total,
        "{name}: {:.2} % of the surface is wound against its normals",
        100.0 * (1.0 - along / total)
    );
}

#[test]
fn the_tunnel_camera_stays_in_the_air_and_the_walls_face_it() {
    check_cave_scene("tunnel", "tunnel_density");
}

#[test]
fn the_cave_camera_stays_in_the_air_and_the_walls_face_it() {
    check_cave_scene("cave", "cave_density");
}

/// Follows the links from the timeline to its scene nodes, in playing order.
fn scene_nodes(g: &Graph, from: NodeId) -> Vec<NodeId> {
    match g.nodes[&from].op.as_str() {
        "scene" => vec![from],
        "sequence" | "timeline" => g
            .inputs_of(from)
            .into_iter()
            .take(if g.nodes[&from].op == "timeline" {
                1
            } else {
                8
            })
            .flatten()
            .flat_map(|i| scene_nodes(g, i))
            .collect(),
        op => panic!("{op} in the scene list"),
    }
}

#[test]
fn the_intro_timeline_plays_the_four_scenes_with_the_fades_the_project_says() {
    let g = load("intro");
    let timeline = g.outputs[0].node;
    assert_eq!(g.nodes[&timeline].op, "timeline");
    let scenes = scene_nodes(&g, timeline);
    assert_eq!(scenes.len(), 4);
    let mut intro = play(&g);
    let spans: Vec<(f32, f32)> = intro.scene_spans().collect();
    assert_eq!(spans.len(), scenes.len());
    let mut start = 0.0;
    for (k, (&s, &(at, length))) in scenes.iter().zip(&spans).enumerate() {
        let (duration, fade_in, fade_out) = (
            num(&g, s, "duration"),
            num(&g, s, "fade_in"),
            num(&g, s, "fade_out"),
        );
        assert!(
            (at - start).abs() < 1e-3,
            "scene {k} starts at {at}, not {start}"
        );
        assert!((length - duration).abs() < 1e-3, "scene {k}: {length} s");
        assert!(fade_in > 0.0 && fade_out > 0.0 && fade_in + fade_out < duration);
        let fade = |intro: &mut Intro, t: f32| {
            let f = intro.frame(t);
            assert_eq!(f.scene, Some(k as u32), "at {t}");
            f.fade
        };
        assert!(
            (fade(&mut intro, start) - 1.0).abs() < 1e-3,
            "scene {k} fades in from black"
        );
        assert!((fade(&mut intro, start + fade_in / 2.0) - 0.5).abs() < 0.02);
        assert_eq!(fade(&mut intro, start + fade_in + 0.05), 0.0);
        assert_eq!(fade(&mut intro, start + duration - fade_out - 0.05), 0.0);
        assert!((fade(&mut intro, start + duration - fade_out / 2.0) - 0.5).abs() < 0.02);
        assert!(fade(&mut intro, start + duration - 0.01) > 0.95);
        start += duration;
    }
    assert!(
        (intro.duration() - start).abs() < 1e-3,
        "{} s",
        intro.duration()
    );
    assert!(intro.frame(start + 1.0).ended);

    // Each scene is its sample: the same length and the same camera at the same moments.
    for (k, name) in SCENES.iter().enumerate() {
        let mut alone = play(&load(name));
        assert!((alone.duration() - spans[k].1).abs() < 1e-3, "{name}");
        for u in [0.1f32, 0.5, 0.9] {
            let t = spans[k].1 * u;
            let a = alone.frame(t).camera.view.position;
            let b = intro.frame(spans[k].0 + t).camera.view.position;
            assert!(
                a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-3),
                "{name} at {t}: {a:?} alone, {b:?} in the intro"
            );
        }
    }

    // The captions show over their spans and not before.
    let texts: Vec<NodeId> = nodes_of(&g, "text").collect();
    assert!(!texts.is_empty());
    for t in texts {
        let (from, length, fade) = (
            num(&g, t, "start"),
            num(&g, t, "duration"),
            num(&g, t, "fade"),
        );
        let glyphs = |intro: &mut Intro, at: f32| intro.frame(at).glyphs.len();
        assert!(
            glyphs(&mut intro, from + fade + 0.05) > 0,
            "caption at {from}"
        );
        assert!(
            glyphs(&mut intro, from + length / 2.0) > 0,
            "caption at {from}"
        );
    }
    let first = nodes_of(&g, "text")
        .map(|t| num(&g, t, "start"))
        .fold(f32::INFINITY, f32::min);
    assert_eq!(
        intro.frame(first - 0.1).glyphs.len(),
        0,
        "no caption before the first"
    );
}

/// The budget: the four scenes together at most 4 KB of bytecode, and the intro that
/// joins them at most 4 KB raw and 2.5 KB packed with LZMA (camera keys and captions included).
#[test]
fn the_four_scenes_fit_in_4_kb() {
    let mut raw = 0;
    for name in SCENES {
        let c = grotto_graph::compile(&load(name)).unwrap();
        raw += c.bytes.len();
    }
    assert!(raw <= 4096, "the four scenes take {raw} bytes");
    let intro = grotto_graph::compile(&load("intro")).unwrap();
    let map = size_map(&intro);
    assert!(
        map.total_raw <= 4096,
        "the intro takes {} bytes",
        map.total_raw
    );
    assert!(
        map.total_packed <= 2560,
        "the intro packs to {} bytes",
        map.total_packed
    );
    assert!(
        (map.total_raw as usize) < raw,
        "the intro shares what the scenes have in common"
    );
}

#[test]
fn the_readme_names_every_scene_and_its_stills_exist() {
    let readme = std::fs::read_to_string(root().join("samples/README.md")).unwrap();
    for name in SCENES.iter().chain(&["intro"]) {
        assert!(readme.contains(&format!("{name}.json")), "{name}");
    }
    let stills: Vec<_> = std::fs::read_dir(root().join("samples/stills"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .collect();
    assert!((3..=5).contains(&stills.len()), "{} stills", stills.len());
    for still in stills {
        let name = still.file_name().unwrap().to_string_lossy().to_string();
        assert!(readme.contains(&name), "samples/README.md shows {name}");
        assert!(std::fs::metadata(&still).unwrap().len() < 200_000, "{name}");
        let (w, h) = image::image_dimensions(Path::new(&still)).unwrap();
        assert!(w <= 640 && h <= 360, "{name} is {w}x{h}");
    }
}
