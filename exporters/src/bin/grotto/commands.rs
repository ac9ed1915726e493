//! The subcommands other than `info`.
//!
//! Every command that writes plans all its file names first, checks them against its inputs and
//! against projects ([`Guard`]), and only then runs anything; every error is one line naming the
//! file and, where there is one, the position (line and column, the node, or the byte offset and
//! its instruction).

use std::io::Read;
use std::path::{Path, PathBuf};
use std::time::Instant;

use grotto_graph::{CompileOptions, Compiled, Graph, GraphError, project, sizemap};
use grotto_runtime::{
    ExecError, Executor, Kind, Limits, Program, ValidateError, ValidateErrorKind, ValidatedProgram,
    Value, ValueType,
};

use grotto_exporters::guard::Guard;
use grotto_exporters::render::{PlannedOutput, export_value, plan_outputs, resize};
use grotto_exporters::texture::images;
use grotto_exporters::{
    Container, ExportOptions, ImageFormat, Material, TextureOptions, intro, write_atomic,
};

use crate::progress::Progress;
use crate::{CliError, Layout, Result};

/// What to add to a refusal that more generous limits would lift.
fn limit_hint(kind: &ValidateErrorKind) -> &'static str {
    match kind {
        ValidateErrorKind::OutOfFuel { .. } => {
            " (for longer runs: --limits batch, or --max-fuel N)"
        }
        ValidateErrorKind::TooManyBytes { .. } => {
            " (for more memory: --limits batch, or --max-memory MIB)"
        }
        _ => "",
    }
}

/// Reads a whole file, refusing one longer than `max` bytes before reading it.
pub fn read_limited(path: &Path, max: u64) -> Result<Vec<u8>> {
    let file = std::fs::File::open(path).map_err(|e| CliError::at(path, e))?;
    let len = file.metadata().map_err(|e| CliError::at(path, e))?.len();
    let too_long = |len: u64| {
        CliError::at(
            path,
            format!(
                "the file is {len} bytes; programs are read up to {max} bytes (--limits batch does not change that)"
            ),
        )
    };
    if len > max {
        return Err(too_long(len));
    }
    let mut bytes = Vec::new();
    file.take(max + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| CliError::at(path, e))?;
    if bytes.len() as u64 > max {
        return Err(too_long(bytes.len() as u64));
    }
    Ok(bytes)
}

/// Loads a project, printing what was kept without being understood.
pub fn load_project(path: &Path) -> Result<Graph> {
    let bytes = project::read_file(path)?;
    if bytes.starts_with(&grotto_runtime::MAGIC) {
        return Err(CliError::at(
            path,
            "this is compiled bytecode, not a project; use `grotto run` or `grotto disasm`",
        ));
    }
    let name = path.display().to_string();
    let loaded = project::from_bytes(&bytes, &name)?;
    for w in &loaded.warnings {
        eprintln!("grotto: warning: {name}: {w}");
    }
    Ok(loaded.graph)
}

/// Compiles a loaded project; errors name the file and the node.
pub fn compile_graph(path: &Path, graph: &Graph, limits: &Limits) -> Result<Compiled> {
    let options = CompileOptions {
        limits: *limits,
        ..CompileOptions::default()
    };
    grotto_graph::compile_with(graph, &options).map_err(|e| {
        let hint = match &e {
            GraphError::Runtime { source, .. } => limit_hint(&source.kind),
            _ => "",
        };
        CliError::at(path, format!("{}{hint}", e.describe(graph)))
    })
}

/// Where a byte offset of a program is, in words: `byte 12 (blur)`.
pub fn at_byte(program: &Program, offset: u32) -> String {
    at_byte_in(&program.offsets, &program.instrs, offset)
}

fn at_byte_in(offsets: &[u32], instrs: &[grotto_runtime::Instr], offset: u32) -> String {
    let index = offsets.partition_point(|o| *o <= offset);
    let name = index
        .checked_sub(1)
        .and_then(|i| instrs.get(i))
        .map(|instr| instr.op_def().map_or_else(|| instr_name(instr), |d| d.name));
    match name {
        Some(name) => format!("byte {offset} ({name})"),
        None => format!("byte {offset}"),
    }
}

/// A control instruction's name, as the disassembly writes it.
fn instr_name(instr: &grotto_runtime::Instr) -> &'static str {
    use grotto_runtime::Instr;
    match instr {
        Instr::Size { .. } => "size",
        Instr::Store(_) => "store",
        Instr::Load(_) => "load",
        Instr::Take(_) => "take",
        Instr::Output => "output",
        Instr::Op { .. } => "an operator",
    }
}

fn validate_error(path: &Path, program: &Program, e: &ValidateError) -> CliError {
    CliError::at(
        path,
        format!(
            "{}: {}{}",
            at_byte(program, e.offset),
            e.kind,
            limit_hint(&e.kind)
        ),
    )
}

/// Reads and validates a program; errors name the file and the byte offset (and its
/// instruction, once the bytes decode).
pub fn load_program(path: &Path, limits: &Limits) -> Result<(Vec<u8>, ValidatedProgram)> {
    let bytes = read_limited(path, u64::from(limits.max_program_bytes))?;
    let program = Program::decode(&bytes).map_err(|e| CliError::at(path, e))?;
    match program.validate(limits) {
        Ok(validated) => Ok((bytes, validated)),
        // Decoded once more for the message: validation consumed the program.
        Err(e) => Err(match Program::decode(&bytes) {
            Ok(program) => validate_error(path, &program, &e),
            Err(d) => CliError::at(path, d),
        }),
    }
}

pub fn compile(
    project_path: &Path,
    output: &Path,
    json: bool,
    limits: &Limits,
    force: bool,
) -> Result<()> {
    Guard::new(&[project_path], force).check(output)?;
    let graph = load_project(project_path)?;
    let compiled = compile_graph(project_path, &graph, limits)?;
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

/// Runs a program; `at` says where a failure is (a node of the project, or a byte of the
/// program) in words.
fn run_program(
    program: &ValidatedProgram,
    threads: usize,
    quiet: bool,
    at: &dyn Fn(&ExecError) -> String,
) -> Result<Vec<Value>> {
    let mut progress = Progress::new(quiet, program);
    let result = Executor::with_threads(threads).run_observed(program, &mut progress, None);
    progress.finish();
    result.map_err(|e| CliError(format!("{}: {}", at(&e), e.kind)))
}

/// Plans every output's files in `out`, checks them against the inputs (and projects, unless
/// forced), and creates `out`: all before anything runs.
fn plan(
    program: &ValidatedProgram,
    names: Vec<String>,
    out: &Path,
    options: &ExportOptions,
    guard: &Guard,
) -> Result<Vec<PlannedOutput>> {
    let outputs: Vec<(String, ValueType)> = names
        .into_iter()
        .zip(program.outputs().iter().copied())
        .collect();
    let plan = plan_outputs(&outputs, out, options);
    guard.check_all(plan.iter().flat_map(|p| &p.files))?;
    for p in plan.iter().filter(|p| p.renamed()) {
        eprintln!(
            "grotto: warning: output \"{}\" is written as \"{}\": its files would clash with another output's",
            p.name, p.stem
        );
    }
    if out.exists() && !out.is_dir() {
        return Err(CliError::at(out, "is a file, not a folder"));
    }
    std::fs::create_dir_all(out).map_err(|e| CliError::at(out, e))?;
    Ok(plan)
}

fn export_all(
    values: &[Value],
    plan: &[PlannedOutput],
    out: &Path,
    options: &ExportOptions,
) -> Result<Vec<Written>> {
    let mut written = Vec::new();
    for (value, p) in values.iter().zip(plan) {
        // Scene parts are played (`grotto frame`, the player), not written as files.
        let files = if value.kind().is_scene_part() {
            Vec::new()
        } else {
            export_value(value, &out.join(&p.stem), options)?
        };
        written.push(Written {
            name: p.stem.clone(),
            ty: value.value_type(),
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

fn mesh_container(layout: &Layout) -> Container {
    if layout.gltf {
        Container::Separate
    } else {
        Container::Binary
    }
}

/// Arguments of `run`.
pub struct RunArgs {
    pub out: PathBuf,
    pub threads: usize,
    pub layout: Layout,
    pub json: bool,
    pub limits: Limits,
    pub force: bool,
}

pub fn run(path: &Path, args: &RunArgs) -> Result<()> {
    let start = Instant::now();
    let (_, program) = load_program(path, &args.limits)?;
    let options = ExportOptions {
        texture: TextureOptions {
            format: ImageFormat::Png16,
            cube: args.layout.cube(),
            volume: args.layout.volume(),
        },
        mesh: mesh_container(&args.layout),
        material: None,
    };
    let names = (0..program.outputs().len())
        .map(|i| format!("output{i}"))
        .collect();
    let plan = plan(
        &program,
        names,
        &args.out,
        &options,
        &Guard::new(&[path], args.force),
    )?;
    let decoded = program.program();
    let values = run_program(&program, args.threads, args.json, &|e| {
        format!("{}: {}", path.display(), at_byte(decoded, e.offset))
    })?;
    let written = export_all(&values, &plan, &args.out, &options)?;
    let extra =
        serde_json::json!({ "program": path.display().to_string(), "threads": args.threads });
    report(&written, args.json, extra, start.elapsed().as_secs_f64());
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
    pub limits: Limits,
    pub force: bool,
}

pub fn render(path: &Path, args: &RenderArgs) -> Result<()> {
    let start = Instant::now();
    let mut graph = load_project(path)?;
    if let Some(n) = args.size {
        let max = args.limits.max_width.max(args.limits.max_height);
        if n == 0 || n > max {
            return Err(CliError(format!("--size {n}: must be 1 to {max}")));
        }
        resize(&mut graph, n);
    }
    let compiled = compile_graph(path, &graph, &args.limits)?;
    let mesh_texture = match &args.mesh_texture {
        None => None,
        Some(name) => {
            let index = graph
                .outputs
                .iter()
                .position(|o| &o.name == name)
                .ok_or_else(|| {
                    CliError::at(path, format!("--mesh-texture: no output named \"{name}\""))
                })?;
            // Refused before anything runs: only a 1D or 2D texture is one image.
            let flat = compiled
                .program
                .outputs()
                .get(index)
                .is_some_and(|t| t.kind == Kind::Field && t.shape.dims <= 2);
            if !flat {
                return Err(CliError::at(
                    path,
                    format!("--mesh-texture: output \"{name}\" is not a 1D or 2D texture"),
                ));
            }
            Some(index)
        }
    };
    let mut options = ExportOptions {
        texture: TextureOptions {
            format: args.format,
            cube: args.layout.cube(),
            volume: args.layout.volume(),
        },
        mesh: mesh_container(&args.layout),
        material: None,
    };
    let names = graph.outputs.iter().map(|o| o.name.clone()).collect();
    let plan = plan(
        &compiled.program,
        names,
        &args.out,
        &options,
        &Guard::new(&[path], args.force),
    )?;
    let values = run_program(&compiled.program, args.threads, args.json, &|e| {
        let node = compiled
            .node_at(e.offset)
            .map_or_else(|| format!("byte {}", e.offset), |n| graph.node_label(n));
        format!("{}: {node}", path.display())
    })?;
    if let (Some(index), Some(name)) = (mesh_texture, &args.mesh_texture) {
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
        options.material = Some(Material {
            name: name.clone(),
            base_color: Some(image),
            ..Material::default()
        });
    }
    let written = export_all(&values, &plan, &args.out, &options)?;
    let extra = serde_json::json!({
        "project": path.display().to_string(),
        "threads": args.threads,
        "format": args.format,
        "bytes": compiled.bytes.len(),
    });
    report(&written, args.json, extra, start.elapsed().as_secs_f64());
    Ok(())
}

pub fn disasm(path: &Path, limits: &Limits) -> Result<()> {
    let bytes = read_limited(path, u64::from(limits.max_program_bytes))?;
    let program = Program::decode(&bytes).map_err(|e| CliError::at(path, e))?;
    // A program that decodes is listed even when it may not run (the listing is how one finds
    // the fault); the status still says it is invalid.
    print!("{}", grotto_runtime::disasm::disassemble(&program));
    let (offsets, instrs) = (program.offsets.clone(), program.instrs.clone());
    program.validate(limits).map(|_| ()).map_err(|e| {
        let at = at_byte_in(&offsets, &instrs, e.offset);
        CliError::at(path, format!("{at}: {}{}", e.kind, limit_hint(&e.kind)))
    })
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
    limits: &Limits,
    force: bool,
) -> Result<()> {
    let id = match name {
        Some(name) => {
            intro::check(&name).map_err(|e| CliError(format!("--name: {e}")))?;
            name
        }
        None => intro::identifier(
            &path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default(),
        ),
    };
    Guard::new(&[path], force).check(output)?;
    let (bytes, _) = load_program(path, limits)?;
    let (text, id) = match language {
        Language::C => (intro::c_header(&bytes, &id), id),
        Language::Rust => (intro::rust_snippet(&bytes, &id), id.to_ascii_uppercase()),
    };
    write_atomic(output, text.as_bytes())?;
    println!("{}: {} bytes as `{id}`", output.display(), bytes.len());
    Ok(())
}
