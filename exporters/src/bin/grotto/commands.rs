//! The subcommands other than `info`.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::time::Instant;

use grotto_graph::{Compiled, Graph, project, sizemap};
use grotto_runtime::{Executor, Kind, Limits, Program, ValidatedProgram, Value, ValueType};

use grotto_exporters::render::{export_value, output_stems, resize};
use grotto_exporters::texture::images;
use grotto_exporters::{
    Container, ExportOptions, ImageFormat, Material, TextureOptions, intro, write_atomic,
};

use crate::progress::Progress;
use crate::{CliError, Layout, Result};

/// Largest project file read (a project of 100,000 nodes is about 20 MB).
const MAX_PROJECT_BYTES: u64 = 256 << 20;

/// Reads a whole file, refusing one longer than `max` bytes before allocating for it.
pub fn read_limited(path: &Path, max: u64) -> Result<Vec<u8>> {
    let file = std::fs::File::open(path).map_err(|e| CliError::at(path, e))?;
    let mut bytes = Vec::new();
    file.take(max + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| CliError::at(path, e))?;
    if bytes.len() as u64 > max {
        return Err(CliError::at(
            path,
            format!("longer than the {max} bytes accepted"),
        ));
    }
    Ok(bytes)
}

/// Loads a project, printing what was kept without being understood.
pub fn load_project(path: &Path) -> Result<Graph> {
    let bytes = read_limited(path, MAX_PROJECT_BYTES)?;
    if bytes.starts_with(&grotto_runtime::MAGIC) {
        return Err(CliError::at(
            path,
            "this is compiled bytecode, not a project; use `grotto run` or `grotto disasm`",
        ));
    }
    let name = path.display().to_string();
    let loaded = project::from_bytes(&bytes, &name).map_err(|e| CliError(e.to_string()))?;
    for w in &loaded.warnings {
        eprintln!("grotto: warning: {name}: {w}");
    }
    Ok(loaded.graph)
}

/// Compiles a loaded project; errors name the file and the node.
pub fn compile_graph(path: &Path, graph: &Graph) -> Result<Compiled> {
    grotto_graph::compile(graph).map_err(|e| CliError::at(path, e.describe(graph)))
}

/// Reads and validates a program; errors name the file and the byte offset.
pub fn load_program(path: &Path) -> Result<(Vec<u8>, ValidatedProgram)> {
    let limits = Limits::default();
    let bytes = read_limited(path, u64::from(limits.max_program_bytes))?;
    let program = Program::load(&bytes, &limits).map_err(|e| CliError::at(path, e))?;
    Ok((bytes, program))
}

pub fn compile(project_path: &Path, output: &Path, json: bool) -> Result<()> {
    let graph = load_project(project_path)?;
    let compiled = compile_graph(project_path, &graph)?;
    write_atomic(output, &compiled.bytes)?;
    let raw = compiled.bytes.len();
    let packed = sizemap::packed_len(&compiled.bytes);
    if json {
        println!(
            "{}",
            serde_json::json!({
                "project": project_path.display().to_string(),
                "program": output.display().to_string(),
                "bytes": raw,
                "packed_bytes": packed,
                "outputs": graph.outputs.iter().map(|o| &o.name).collect::<Vec<_>>(),
            })
        );
    } else {
        println!(
            "{}: {raw} bytes ({packed} packed with LZMA), {} output{}",
            output.display(),
            graph.outputs.len(),
            if graph.outputs.len() == 1 { "" } else { "s" },
        );
    }
    Ok(())
}

/// A value's type for people: `2D 1024×1024, 3 channels`, `mesh`.
pub fn describe(ty: &ValueType) -> String {
    let s = ty.shape;
    let ch = format!(
        "{} channel{}",
        s.channels,
        if s.channels == 1 { "" } else { "s" }
    );
    match ty.kind {
        Kind::Field => {
            let axes: Vec<String> = s.size[..usize::from(s.dims)]
                .iter()
                .map(u32::to_string)
                .collect();
            format!("{}D {}, {ch}", s.dims, axes.join("×"))
        }
        Kind::Cube => format!("cube map 6×{}², {ch}", s.width()),
        Kind::Mesh => format!("mesh (at most {} triangles)", ty.max_triangles()),
        Kind::Material => "material".to_string(),
        Kind::Object => plural(ty.count(), "object"),
        Kind::Camera => format!("camera ({})", plural(ty.count(), "key")),
        Kind::Text => format!(
            "{} ({})",
            plural(ty.extra(), "caption"),
            plural(ty.count(), "character")
        ),
        Kind::Scene => format!(
            "{} ({:.2} s)",
            plural(ty.count(), "scene"),
            f64::from(ty.extra()) / 100.0
        ),
        Kind::Timeline => format!(
            "timeline of {} ({:.2} s)",
            plural(ty.count(), "scene"),
            f64::from(ty.extra()) / 100.0
        ),
    }
}

fn plural(n: u32, what: &str) -> String {
    format!("{n} {what}{}", if n == 1 { "" } else { "s" })
}

fn type_json(ty: &ValueType) -> serde_json::Value {
    let s = ty.shape;
    match ty.kind {
        Kind::Mesh => serde_json::json!({ "kind": "mesh", "max_triangles": ty.max_triangles() }),
        Kind::Cube => {
            serde_json::json!({ "kind": "cube", "face": s.width(), "channels": s.channels })
        }
        Kind::Field => serde_json::json!({
            "kind": "field",
            "size": &s.size[..usize::from(s.dims)],
            "channels": s.channels,
        }),
        Kind::Material => serde_json::json!({ "kind": "material" }),
        Kind::Object => serde_json::json!({ "kind": "objects", "count": ty.count() }),
        Kind::Camera => serde_json::json!({ "kind": "camera", "keys": ty.count() }),
        Kind::Text => serde_json::json!({
            "kind": "text",
            "captions": ty.extra(),
            "characters": ty.count(),
        }),
        Kind::Scene | Kind::Timeline => serde_json::json!({
            "kind": if ty.kind == Kind::Scene { "scenes" } else { "timeline" },
            "scenes": ty.count(),
            "seconds": f64::from(ty.extra()) / 100.0,
        }),
    }
}

/// What one output became.
struct Written {
    name: String,
    ty: ValueType,
    triangles: Option<usize>,
    files: Vec<PathBuf>,
}

fn run_program(program: &ValidatedProgram, threads: usize, quiet: bool) -> Result<Vec<Value>> {
    let mut progress = Progress::new(quiet, program);
    let result = Executor::with_threads(threads).run_observed(program, &mut progress, None);
    progress.finish();
    result.map_err(|e| CliError(format!("{e}")))
}

fn export_all(
    values: &[Value],
    program: &ValidatedProgram,
    out: &Path,
    stems: &[String],
    options: &ExportOptions,
) -> Result<Vec<Written>> {
    std::fs::create_dir_all(out).map_err(|e| CliError::at(out, e))?;
    let mut written = Vec::new();
    for ((value, stem), ty) in values.iter().zip(stems).zip(program.outputs()) {
        // Scene parts are played (`grotto frame`, the player), not written as files.
        let files = if value.kind().is_scene_part() {
            Vec::new()
        } else {
            export_value(value, &out.join(stem), options)?
        };
        written.push(Written {
            name: stem.clone(),
            ty: *ty,
            triangles: value.mesh().map(|m| m.triangle_count()),
            files,
        });
    }
    Ok(written)
}

fn report(written: &[Written], json: bool, extra: serde_json::Value, elapsed: f64) {
    if json {
        let outputs: Vec<_> = written
            .iter()
            .map(|w| {
                serde_json::json!({
                    "name": w.name,
                    "type": type_json(&w.ty),
                    "triangles": w.triangles,
                    "files": w.files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>(),
                })
            })
            .collect();
        let mut doc = serde_json::json!({ "outputs": outputs, "seconds": elapsed });
        if let (Some(doc), serde_json::Value::Object(extra)) = (doc.as_object_mut(), extra) {
            doc.extend(extra);
        }
        println!("{doc}");
        return;
    }
    for w in written {
        let what = match w.triangles {
            Some(t) => format!("mesh, {t} triangles"),
            None => describe(&w.ty),
        };
        let first = w.files.first().map(|f| f.display().to_string());
        let files = match (first, w.files.len()) {
            (Some(f), 1) => f,
            (Some(f), n) => format!("{f} and {} more", n - 1),
            (None, _) if w.ty.kind.is_scene_part() => {
                "played, not written (see `grotto frame`)".to_string()
            }
            (None, _) => String::new(),
        };
        println!("{}: {what} → {files}", w.name);
    }
    println!("{} output(s) in {elapsed:.2} s", written.len());
}

pub fn run(path: &Path, out: &Path, threads: usize, layout: &Layout, json: bool) -> Result<()> {
    let start = Instant::now();
    let (_, program) = load_program(path)?;
    let values = run_program(&program, threads, json)?;
    let stems: Vec<String> = (0..values.len()).map(|i| format!("output{i}")).collect();
    let options = ExportOptions {
        texture: TextureOptions {
            format: ImageFormat::Png16,
            cube: layout.cube(),
            volume: layout.volume(),
        },
        mesh: if layout.gltf {
            Container::Separate
        } else {
            Container::Binary
        },
        material: None,
    };
    let written = export_all(&values, &program, out, &stems, &options)?;
    let extra = serde_json::json!({ "program": path.display().to_string(), "threads": threads });
    report(&written, json, extra, start.elapsed().as_secs_f64());
    Ok(())
}

/// Arguments of `render`.
pub struct RenderArgs {
    pub out: PathBuf,
    pub size: Option<u32>,
    pub format: ImageFormat,
    pub threads: usize,
    pub mesh_texture: Option<String>,
    pub layout: Layout,
    pub json: bool,
}

pub fn render(path: &Path, args: &RenderArgs) -> Result<()> {
    let start = Instant::now();
    let mut graph = load_project(path)?;
    if let Some(n) = args.size {
        let limits = Limits::default();
        let max = limits.max_width.max(limits.max_height);
        if n == 0 || n > max {
            return Err(CliError(format!("--size {n}: must be 1 to {max}")));
        }
        resize(&mut graph, n);
    }
    let compiled = compile_graph(path, &graph)?;
    let values = run_program(&compiled.program, args.threads, args.json)?;
    let stems = output_stems(&graph);
    let material = match &args.mesh_texture {
        None => None,
        Some(name) => {
            let index = graph
                .outputs
                .iter()
                .position(|o| &o.name == name)
                .ok_or_else(|| {
                    CliError::at(path, format!("--mesh-texture: no output named \"{name}\""))
                })?;
            let image = values
                .get(index)
                .and_then(|v| images(v, Default::default(), Default::default()))
                .and_then(|mut list| (list.len() == 1).then(|| list.remove(0).1))
                .ok_or_else(|| {
                    CliError::at(
                        path,
                        format!("--mesh-texture: output \"{name}\" is not a 1D or 2D texture"),
                    )
                })?;
            Some(Material {
                name: name.clone(),
                base_color: Some(image),
                ..Material::default()
            })
        }
    };
    let options = ExportOptions {
        texture: TextureOptions {
            format: args.format,
            cube: args.layout.cube(),
            volume: args.layout.volume(),
        },
        mesh: if args.layout.gltf {
            Container::Separate
        } else {
            Container::Binary
        },
        material,
    };
    let written = export_all(&values, &compiled.program, &args.out, &stems, &options)?;
    let extra = serde_json::json!({
        "project": path.display().to_string(),
        "threads": args.threads,
        "format": args.format,
        "bytes": compiled.bytes.len(),
    });
    report(&written, args.json, extra, start.elapsed().as_secs_f64());
    Ok(())
}

pub fn disasm(path: &Path) -> Result<()> {
    let bytes = read_limited(path, u64::from(Limits::default().max_program_bytes))?;
    let program = Program::decode(&bytes).map_err(|e| CliError::at(path, e))?;
    // A program that decodes is listed even when it may not run (the listing is how one finds
    // the fault); the status still says it is invalid.
    print!("{}", grotto_runtime::disasm::disassemble(&program));
    program
        .validate(&Limits::default())
        .map(|_| ())
        .map_err(|e| CliError::at(path, e))
}

#[derive(Clone, Copy, Debug)]
pub enum Language {
    C,
    Rust,
}

pub fn export_source(
    path: &Path,
    output: &Path,
    name: Option<String>,
    language: Language,
) -> Result<()> {
    let (bytes, _) = load_program(path)?;
    let name = name.unwrap_or_else(|| {
        path.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "program".into())
    });
    let id = intro::identifier(&name);
    let (text, id) = match language {
        Language::C => (intro::c_header(&bytes, &name), id),
        Language::Rust => (intro::rust_snippet(&bytes, &name), id.to_ascii_uppercase()),
    };
    write_atomic(output, text.as_bytes())?;
    println!("{}: {} bytes as `{id}`", output.display(), bytes.len(),);
    Ok(())
}
