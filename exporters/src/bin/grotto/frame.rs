//! `grotto frame`: what the runtime says is on screen at given times — the frame description a
//! renderer draws, printed for people or as JSON for tests and scripts.

use std::path::Path;

use grotto_runtime::digest::{self, Fnv};
use grotto_runtime::scene::{Frame, Intro};
use grotto_runtime::{Executor, Limits, MAGIC, Value};

use crate::commands::{compile_graph, load_program, load_project};
use crate::{CliError, Result};

/// Runs the project or program and prints the frame at each of `times`.
pub fn frame(
    path: &Path,
    times: &[f32],
    threads: usize,
    json: bool,
    limits: &Limits,
) -> Result<()> {
    let mut head = [0u8; 3];
    let bytecode = std::fs::File::open(path)
        .and_then(|mut f| std::io::Read::read_exact(&mut f, &mut head))
        .is_ok()
        && head == MAGIC;
    let program = if bytecode {
        load_program(path, limits)?.1
    } else {
        let graph = load_project(path)?;
        compile_graph(path, &graph, limits)?.program
    };
    let outputs = Executor::with_threads(threads)
        .run(&program)
        .map_err(|e| CliError::at(path, e))?;
    let mut intro = Intro::new(&outputs).map_err(|e| CliError::at(path, e))?;
    for t in times {
        if !t.is_finite() {
            return Err(CliError(format!(
                "--time {t}: not a finite number of seconds"
            )));
        }
    }
    let frames: Vec<Frame> = times.iter().map(|t| intro.frame(*t)).collect();
    if json {
        let doc = serde_json::json!({
            "input": path.display().to_string(),
            "threads": threads,
            "duration": intro.duration(),
            "bpm": intro.bpm(),
            "scenes": intro.scene_spans().map(|(start, duration)| {
                serde_json::json!({ "start": start, "duration": duration })
            }).collect::<Vec<_>>(),
            "resources": intro.resources().len(),
            "materials": intro.materials().len(),
            "frames": frames.iter().map(|f| frame_json(&intro, f)).collect::<Vec<_>>(),
        });
        println!("{doc}");
        return Ok(());
    }
    println!(
        "{}: {:.2} s in {} scene{}, {} resources, {} materials",
        path.display(),
        intro.duration(),
        intro.scene_count(),
        if intro.scene_count() == 1 { "" } else { "s" },
        intro.resources().len(),
        intro.materials().len()
    );
    for f in &frames {
        let c = &f.camera.view;
        let scene = f.scene.map_or("no scene".to_string(), |s| {
            format!("scene {s} at {:.2} s", f.scene_time)
        });
        println!(
            "t = {:.2} s: {scene}, camera at ({:.3}, {:.3}, {:.3}) looking ({:.3}, {:.3}, {:.3}), fov {:.1}°, {} objects, {} particles, {} moving vertices, {} glyphs, fade {:.2}{}  [{:016x}]",
            f.time,
            c.position[0],
            c.position[1],
            c.position[2],
            c.forward[0],
            c.forward[1],
            c.forward[2],
            c.fov_y.to_degrees(),
            f.objects.len(),
            f.particles.len(),
            f.vertices.len(),
            f.glyphs.len(),
            f.fade,
            if f.ended { " (ended)" } else { "" },
            digest::frame(f)
        );
    }
    Ok(())
}

/// A digest of where everything that moves is: particle positions and moving-mesh vertices
/// (spring nodes).
fn positions_checksum(f: &Frame) -> u64 {
    let mut h = Fnv::default();
    for p in &f.particles {
        h.floats(&p.position);
    }
    for v in &f.vertices {
        h.floats(&v.position);
    }
    h.finish()
}

fn triangles(intro: &Intro, mesh: grotto_runtime::scene::ResourceId) -> Option<usize> {
    intro
        .resource(mesh)
        .and_then(Value::mesh)
        .map(|m| m.triangle_count())
}

fn frame_json(intro: &Intro, f: &Frame) -> serde_json::Value {
    let c = &f.camera;
    serde_json::json!({
        "time": f.time,
        "beat": f.beat,
        "scene": f.scene,
        "scene_time": f.scene_time,
        "ended": f.ended,
        "fade": f.fade,
        "camera": {
            "position": c.view.position,
            "forward": c.view.forward,
            "up": c.view.up,
            "fov_y_degrees": c.view.fov_y.to_degrees(),
            "near": c.near,
            "far": c.far,
            "view_matrix": c.view_matrix,
        },
        "sky": f.sky.map(|s| s.0),
        "background": f.background,
        "light": {
            "direction": f.light.direction,
            "colour": f.light.colour,
            "ambient": f.light.ambient,
        },
        "fog": {
            "colour": f.fog.colour,
            "density": f.fog.density,
            "falloff": f.fog.falloff,
            "base": f.fog.base,
        },
        "capture": f.capture.map(|c| serde_json::json!({ "key": c.key, "centre": c.centre })),
        "objects": f.objects.iter().map(|o| serde_json::json!({
            "mesh": o.mesh.0,
            "material": o.material.0,
            "triangles": triangles(intro, o.mesh),
            "model": o.model,
            "phase": o.phase,
        })).collect::<Vec<_>>(),
        "particles": f.particles.len(),
        "particle_batches": f.batches.len(),
        "moving_meshes": f.moving.len(),
        "moving_vertices": f.vertices.len(),
        "texture_updates": f.updates.iter().map(|u| serde_json::json!({
            "resource": u.resource.0, "version": u.version,
        })).collect::<Vec<_>>(),
        "glyphs": f.glyphs.len(),
        "simulation": f.scene.and_then(|s| intro.sim_counts(s as usize)).map(|c| serde_json::json!({
            "systems": c.systems,
            "particle_slots": c.particles,
            "spring_nodes": c.nodes,
            "springs": c.springs,
            "boxes": c.boxes,
        })),
        "positions_checksum": format!("{:016x}", positions_checksum(f)),
        "checksum": format!("{:016x}", digest::frame(f)),
    })
}
