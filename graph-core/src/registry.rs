//! The operator registry: what the editor and files know about operators, derived entirely from
//! the runtime's operator list. Nothing here is written per operator.

use std::sync::OnceLock;

use grotto_runtime::codec::Codec;
use grotto_runtime::ops::{Category, OpDef, ParamDef};
use grotto_runtime::{Kind, OPS};

use crate::value::ParamValue;

/// How the editor shows a parameter: one widget per kind, never per operator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Widget {
    /// An integer with a die button for a fresh random value.
    Seed,
    /// An integer slider/drag.
    Int,
    /// A float slider moving in the codec's steps.
    Slider,
    /// A combo box of labels.
    Choice(&'static [&'static str]),
    Colour,
    Gradient,
    Kernel,
    /// Seconds, in steps of 0.01.
    Time,
    /// A list of camera keys.
    Keys,
    /// A line of text in the bitmap font's characters.
    Text,
}

/// An operator category as people say it (and the command line's class names).
pub fn category_name(category: Category) -> &'static str {
    match category {
        Category::Generator => "generator",
        Category::Filter => "filter",
        Category::Warp => "warp",
        Category::Color => "color",
        Category::Combine => "combine",
        Category::Sky => "sky",
        Category::Geometry => "geometry",
        Category::Material => "material",
        Category::Scene => "scene",
    }
}

/// One parameter as the editor sees it.
#[derive(Clone, Debug)]
pub struct ParamInfo {
    pub def: &'static ParamDef,
    pub name: &'static str,
    pub label: &'static str,
    pub widget: Widget,
    pub min: f32,
    pub max: f32,
    /// The smallest change the codec can store, where it is uniform (`None` for half floats,
    /// whose steps grow with the value: snap with [`crate::quantised`]).
    pub step: Option<f32>,
    pub default: ParamValue,
}

/// One input pin.
#[derive(Clone, Copy, Debug)]
pub struct PinInfo {
    pub name: &'static str,
    pub kind: Kind,
    pub optional: bool,
}

/// One operator as the editor, files and the compiler see it.
#[derive(Clone, Debug)]
pub struct OperatorInfo {
    pub def: &'static OpDef,
    pub name: &'static str,
    pub label: &'static str,
    pub category: Category,
    pub doc: &'static str,
    pub inputs: Vec<PinInfo>,
    pub output: Kind,
    pub params: Vec<ParamInfo>,
    /// Generators run at a size (the graph's, or the node's own).
    pub sized: bool,
}

impl OperatorInfo {
    pub fn param(&self, name: &str) -> Option<&ParamInfo> {
        self.params.iter().find(|p| p.name == name)
    }

    pub fn input(&self, name: &str) -> Option<usize> {
        self.inputs.iter().position(|p| p.name == name)
    }
}

/// Every operator, in opcode order.
#[derive(Debug)]
pub struct Registry {
    pub operators: Vec<OperatorInfo>,
}

impl Registry {
    pub fn get(&self, name: &str) -> Option<&OperatorInfo> {
        self.operators.iter().find(|o| o.name == name)
    }

    /// Operators whose output can feed an input of kind `kind` (the editor's "drag from a pin"
    /// menu), in opcode order.
    pub fn producing(&self, kind: Kind) -> impl Iterator<Item = &OperatorInfo> {
        self.operators.iter().filter(move |o| o.output == kind)
    }

    /// Operators with an input that takes `kind`.
    pub fn consuming(&self, kind: Kind) -> impl Iterator<Item = &OperatorInfo> {
        self.operators
            .iter()
            .filter(move |o| o.inputs.iter().any(|i| i.kind == kind))
    }

    /// Operators whose name, label or category contains every word of `query` (case-insensitive),
    /// best matches first: label prefix, then name prefix, then the rest, each in opcode order.
    pub fn search(&self, query: &str) -> Vec<&OperatorInfo> {
        let q = query.to_lowercase();
        let words: Vec<&str> = q.split_whitespace().collect();
        let mut hits: Vec<(u8, &OperatorInfo)> = self
            .operators
            .iter()
            .filter_map(|o| {
                let hay = format!("{} {} {:?}", o.name, o.label, o.category).to_lowercase();
                if !words.iter().all(|w| hay.contains(w)) {
                    return None;
                }
                let label = o.label.to_lowercase();
                let rank = if label.starts_with(&q) {
                    0
                } else if o.name.starts_with(&q) {
                    1
                } else {
                    2
                };
                Some((rank, o))
            })
            .collect();
        hits.sort_by_key(|(rank, o)| (*rank, o.def.opcode));
        hits.into_iter().map(|(_, o)| o).collect()
    }
}

fn widget(p: &ParamDef) -> Widget {
    match p.codec {
        Codec::Seed => Widget::Seed,
        Codec::U8 | Codec::UVar => Widget::Int,
        Codec::Q8 | Codec::Q16 | Codec::Small => Widget::Slider,
        Codec::Enum(_) => Widget::Choice(p.labels),
        Codec::Rgba8 => Widget::Colour,
        Codec::Gradient => Widget::Gradient,
        Codec::Kernel => Widget::Kernel,
        Codec::Time => Widget::Time,
        Codec::Keys => Widget::Keys,
        Codec::Text => Widget::Text,
    }
}

fn step(p: &ParamDef) -> Option<f32> {
    match p.codec {
        Codec::Q8 => Some((p.max - p.min) / 255.0),
        Codec::Q16 => Some((p.max - p.min) / 65535.0),
        Codec::U8 | Codec::UVar | Codec::Seed | Codec::Enum(_) => Some(1.0),
        Codec::Rgba8 | Codec::Gradient => Some(1.0 / 255.0),
        Codec::Time => Some(0.01),
        Codec::Small | Codec::Kernel | Codec::Keys | Codec::Text => None,
    }
}

/// The registry, built once from the operator list.
pub fn registry() -> &'static Registry {
    static REGISTRY: OnceLock<Registry> = OnceLock::new();
    REGISTRY.get_or_init(|| Registry {
        operators: OPS
            .iter()
            .map(|def| OperatorInfo {
                def,
                name: def.name,
                label: def.label,
                category: def.category,
                doc: def.doc,
                inputs: def
                    .inputs
                    .iter()
                    .map(|i| PinInfo {
                        name: i.name,
                        kind: i.kind,
                        optional: i.optional,
                    })
                    .collect(),
                output: def.output,
                params: def
                    .params
                    .iter()
                    .map(|p| ParamInfo {
                        def: p,
                        name: p.name,
                        label: p.label,
                        widget: widget(p),
                        min: p.min,
                        max: p.max,
                        step: step(p),
                        default: ParamValue::default_for(p),
                    })
                    .collect(),
                sized: def.sized,
            })
            .collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_operator_is_registered_with_its_parameters() {
        let r = registry();
        assert_eq!(r.operators.len(), OPS.len());
        for (info, def) in r.operators.iter().zip(OPS.iter()) {
            assert_eq!(info.name, def.name);
            assert_eq!(info.params.len(), def.params.len());
            for p in &info.params {
                assert!(p.default.fits(p.def), "{}.{}", info.name, p.name);
            }
        }
    }

    #[test]
    fn search_finds_by_label_and_ranks_prefixes_first() {
        let r = registry();
        let hits = r.search("per");
        assert_eq!(hits.first().map(|o| o.name), Some("perlin"));
        assert!(r.search("blur").iter().any(|o| o.name == "blur"));
        assert!(r.search("zzzz").is_empty());
        assert!(
            r.search("colour gradient")
                .iter()
                .any(|o| o.name == "gradient")
        );
    }

    #[test]
    fn pins_filter_compatible_operators() {
        let r = registry();
        assert!(r.producing(Kind::Cube).all(|o| o.output == Kind::Cube));
        assert!(r.producing(Kind::Cube).any(|o| o.name == "sky"));
        assert!(r.consuming(Kind::Cube).any(|o| o.name == "sun"));
        assert!(!r.producing(Kind::Field).any(|o| o.name == "sun"));
    }
}
