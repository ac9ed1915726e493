//! The WGSL shaders, embedded with `include_str!`, and the tiny include that joins them: a line
//! `#include "name.wgsl"` is replaced by that file (each file at most once per shader, so two
//! files may both include `common.wgsl`). Every shader is validated by naga in a unit test, without
//! a GPU (wgpu would only report a broken shader when a pipeline is made).

use std::borrow::Cow;

/// Every WGSL file, by name.
const FILES: [(&str, &str); 12] = [
    ("common.wgsl", include_str!("shaders/common.wgsl")),
    ("mesh.wgsl", include_str!("shaders/mesh.wgsl")),
    ("surface.wgsl", include_str!("shaders/surface.wgsl")),
    ("depth.wgsl", include_str!("shaders/depth.wgsl")),
    ("triplanar.wgsl", include_str!("shaders/triplanar.wgsl")),
    ("cave.wgsl", include_str!("shaders/cave.wgsl")),
    ("terrain.wgsl", include_str!("shaders/terrain.wgsl")),
    ("water.wgsl", include_str!("shaders/water.wgsl")),
    ("sky.wgsl", include_str!("shaders/sky.wgsl")),
    ("particles.wgsl", include_str!("shaders/particles.wgsl")),
    ("screen.wgsl", include_str!("shaders/screen.wgsl")),
    ("lines.wgsl", include_str!("shaders/lines.wgsl")),
];

/// A shader module the renderer builds pipelines from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Shader {
    Depth,
    Triplanar,
    Cave,
    Terrain,
    Water,
    Sky,
    Particles,
    Screen,
    Lines,
}

impl Shader {
    pub const ALL: [Shader; 9] = [
        Shader::Depth,
        Shader::Triplanar,
        Shader::Cave,
        Shader::Terrain,
        Shader::Water,
        Shader::Sky,
        Shader::Particles,
        Shader::Screen,
        Shader::Lines,
    ];

    pub fn file(self) -> &'static str {
        match self {
            Shader::Depth => "depth.wgsl",
            Shader::Triplanar => "triplanar.wgsl",
            Shader::Cave => "cave.wgsl",
            Shader::Terrain => "terrain.wgsl",
            Shader::Water => "water.wgsl",
            Shader::Sky => "sky.wgsl",
            Shader::Particles => "particles.wgsl",
            Shader::Screen => "screen.wgsl",
            Shader::Lines => "lines.wgsl",
        }
    }

    /// The shader's source with its includes expanded.
    pub fn source(self) -> String {
        let mut out = String::new();
        let mut included = Vec::new();
        expand(self.file(), &mut out, &mut included);
        out
    }

    /// The wgpu module.
    pub fn module(self, device: &wgpu::Device) -> wgpu::ShaderModule {
        device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(self.file()),
            source: wgpu::ShaderSource::Wgsl(Cow::Owned(self.source())),
        })
    }
}

fn file(name: &str) -> &'static str {
    FILES
        .iter()
        .find(|(n, _)| *n == name)
        .map_or("", |(_, text)| text)
}

fn expand(name: &str, out: &mut String, included: &mut Vec<String>) {
    if included.iter().any(|n| n == name) {
        return;
    }
    included.push(name.to_string());
    for line in file(name).lines() {
        match line
            .strip_prefix("#include \"")
            .and_then(|rest| rest.strip_suffix('"'))
        {
            Some(inner) => expand(inner, out, included),
            None => {
                out.push_str(line);
                out.push('\n');
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wgpu::naga;

    fn validate(shader: Shader) -> naga::Module {
        let source = shader.source();
        let module = naga::front::wgsl::parse_str(&source)
            .unwrap_or_else(|e| panic!("{}: {}", shader.file(), e.emit_to_string(&source)));
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{}: {}", shader.file(), e.emit_to_string(&source)));
        module
    }

    #[test]
    fn every_shader_parses_and_validates_without_a_gpu() {
        for shader in Shader::ALL {
            let module = validate(shader);
            assert!(
                !module.entry_points.is_empty(),
                "{} has no entry point",
                shader.file()
            );
        }
    }

    #[test]
    fn includes_are_expanded_once_and_every_file_is_used() {
        let triplanar = Shader::Triplanar.source();
        assert_eq!(triplanar.matches("struct View {").count(), 1);
        assert!(!triplanar.contains("#include"));
        // Every file is a shader or included by one.
        let all: String = Shader::ALL.iter().map(|s| s.source()).collect();
        for (name, text) in FILES {
            let first = text
                .lines()
                .find(|l| !l.starts_with("//") && !l.starts_with("#include") && !l.is_empty());
            let first = first.unwrap_or_default();
            assert!(all.contains(first), "{name} is never used");
        }
    }

    /// The uniform blocks the Rust side writes are as large as the shaders read them.
    #[test]
    fn uniform_blocks_match_the_rust_structs() {
        use crate::uniforms::*;
        let expect = [
            (Shader::Triplanar, "View", size_of::<ViewUniform>()),
            (Shader::Triplanar, "Draw", size_of::<DrawUniform>()),
            (Shader::Triplanar, "Surface", size_of::<SurfaceUniform>()),
            (Shader::Cave, "Cave", size_of::<CaveUniform>()),
            (Shader::Terrain, "Terrain", size_of::<TerrainUniform>()),
            (Shader::Water, "Water", size_of::<WaterUniform>()),
        ];
        for (shader, name, bytes) in expect {
            let module = validate(shader);
            let (_, ty) = module
                .types
                .iter()
                .find(|(_, t)| t.name.as_deref() == Some(name))
                .unwrap_or_else(|| panic!("{name} not in {}", shader.file()));
            assert_eq!(
                ty.inner.size(module.to_ctx()) as usize,
                bytes,
                "{name} in {}",
                shader.file()
            );
        }
    }

    /// S10: no `if`, `loop`, `for`, `while` or `switch` in any shader.
    #[test]
    fn shaders_are_branch_free() {
        for shader in Shader::ALL {
            let source = shader.source();
            for line in source.lines() {
                let code = line.split("//").next().unwrap_or_default();
                for word in ["if", "else", "loop", "for", "while", "switch"] {
                    let found = code
                        .split(|c: char| !c.is_alphanumeric() && c != '_')
                        .any(|w| w == word);
                    assert!(!found, "{}: `{word}` in `{line}`", shader.file());
                }
            }
        }
    }
}
