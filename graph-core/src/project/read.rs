//! Reading a project file straight into a [`Graph`], without a `serde_json::Value` of the whole
//! document in between (that tree took 30–40 times the file's size; this reader takes what the
//! graph itself takes, see [`super::MAX_FILE_BYTES`]).
//!
//! Only a parameter's value passes through a `serde_json::Value`, because a value this build does
//! not understand is kept verbatim. Every problem found while reading is a serde error raised where
//! the reader is, so the message carries the line and column; checks that need the whole file
//! (links to nodes that do not exist, two links into one input) come after, naming the link.
//! Objects are read as maps only: a node written as an array is refused, not read by position.

use std::fmt;

use serde::de::{self, DeserializeSeed, Deserializer, IgnoredAny, MapAccess, SeqAccess, Visitor};
use serde_json::Value as Json;
use serde_json::value::RawValue;

use super::Warning;
use crate::model::{Graph, Node, NodeId, Size};
use crate::registry::registry;
use crate::value::ParamValue;

/// A value whose type is checked by the caller (the `format` and `version` fields).
#[derive(Clone, Debug, PartialEq)]
pub enum Scalar {
    Str(String),
    UInt(u64),
    Float(f64),
    /// A negative number, a boolean, null, a list or an object.
    Other,
}

impl<'de> de::Deserialize<'de> for Scalar {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Scalar;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("any value")
            }
            fn visit_str<E>(self, v: &str) -> Result<Scalar, E> {
                Ok(Scalar::Str(v.to_string()))
            }
            fn visit_u64<E>(self, v: u64) -> Result<Scalar, E> {
                Ok(Scalar::UInt(v))
            }
            fn visit_i64<E>(self, _: i64) -> Result<Scalar, E> {
                Ok(Scalar::Other)
            }
            fn visit_f64<E>(self, v: f64) -> Result<Scalar, E> {
                Ok(Scalar::Float(v))
            }
            fn visit_bool<E>(self, _: bool) -> Result<Scalar, E> {
                Ok(Scalar::Other)
            }
            fn visit_unit<E>(self) -> Result<Scalar, E> {
                Ok(Scalar::Other)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Scalar, A::Error> {
                while seq.next_element::<IgnoredAny>()?.is_some() {}
                Ok(Scalar::Other)
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Scalar, A::Error> {
                while map.next_entry::<IgnoredAny, IgnoredAny>()?.is_some() {}
                Ok(Scalar::Other)
            }
        }
        d.deserialize_any(V)
    }
}

/// The first pass: only `format` and `version` (the rest is skipped, not stored), so a file of
/// a newer version is refused as such before its contents are read as version 1.
#[derive(Debug, Default)]
pub struct Header {
    pub format: Option<Scalar>,
    pub version: Option<Scalar>,
}

impl<'de> de::Deserialize<'de> for Header {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Header;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a Grotto project (a JSON object)")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Header, A::Error> {
                let mut h = Header::default();
                while let Some(key) = map.next_key::<Key>()? {
                    match key {
                        Key::Format => h.format = Some(map.next_value()?),
                        Key::Version => h.version = Some(map.next_value()?),
                        _ => {
                            map.next_value::<IgnoredAny>()?;
                        }
                    }
                }
                Ok(h)
            }
        }
        d.deserialize_map(V)
    }
}

/// Every key the reader knows, at any level; others are skipped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Key {
    Format,
    Version,
    Description,
    Size,
    Nodes,
    Links,
    Outputs,
    Id,
    Op,
    Pos,
    Name,
    Params,
    From,
    To,
    Input,
    Node,
    Other,
}

impl Key {
    fn name(self) -> &'static str {
        match self {
            Key::Format => "format",
            Key::Version => "version",
            Key::Description => "description",
            Key::Size => "size",
            Key::Nodes => "nodes",
            Key::Links => "links",
            Key::Outputs => "outputs",
            Key::Id => "id",
            Key::Op => "op",
            Key::Pos => "pos",
            Key::Name => "name",
            Key::Params => "params",
            Key::From => "from",
            Key::To => "to",
            Key::Input => "input",
            Key::Node => "node",
            Key::Other => "?",
        }
    }
}

impl<'de> de::Deserialize<'de> for Key {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Key;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a field name")
            }
            fn visit_str<E>(self, v: &str) -> Result<Key, E> {
                Ok(match v {
                    "format" => Key::Format,
                    "version" => Key::Version,
                    "description" => Key::Description,
                    "size" => Key::Size,
                    "nodes" => Key::Nodes,
                    "links" => Key::Links,
                    "outputs" => Key::Outputs,
                    "id" => Key::Id,
                    "op" => Key::Op,
                    "pos" => Key::Pos,
                    "name" => Key::Name,
                    "params" => Key::Params,
                    "from" => Key::From,
                    "to" => Key::To,
                    "input" => Key::Input,
                    "node" => Key::Node,
                    _ => Key::Other,
                })
            }
        }
        d.deserialize_identifier(V)
    }
}

/// Stores a field's value, refusing a second one.
fn once<T, E: de::Error>(slot: &mut Option<T>, key: Key, value: T) -> Result<(), E> {
    if slot.is_some() {
        return Err(E::custom(format_args!(
            "\"{}\" appears twice in one object",
            key.name()
        )));
    }
    *slot = Some(value);
    Ok(())
}

fn missing<E: de::Error>(what: &str, key: &str) -> E {
    E::custom(format_args!("{what} without \"{key}\""))
}

/// A node id: a whole number from 1 to 2³² − 1.
#[derive(Clone, Copy, Debug)]
struct IdField(u32);

impl<'de> de::Deserialize<'de> for IdField {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = IdField;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a node id (a whole number from 1 to 4294967295)")
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<IdField, E> {
                u32::try_from(v)
                    .ok()
                    .filter(|v| *v > 0)
                    .map(IdField)
                    .ok_or_else(|| {
                        E::custom(format_args!("node id {v} is not from 1 to 4294967295"))
                    })
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<IdField, E> {
                Err(E::custom(format_args!(
                    "node id {v} is not from 1 to 4294967295"
                )))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<IdField, E> {
                Err(E::custom(format_args!("node id {v} is not a whole number")))
            }
        }
        d.deserialize_any(V)
    }
}

/// A size: 1 to 3 whole numbers from 1.
struct SizeField(Size);

impl<'de> de::Deserialize<'de> for SizeField {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = SizeField;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("\"size\" as 1 to 3 whole numbers from 1, such as [256, 256]")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<SizeField, A::Error> {
                let mut size = [1u32; 3];
                let mut dims = 0usize;
                while let Some(v) = seq.next_element::<Json>()? {
                    let axis = v
                        .as_u64()
                        .and_then(|v| u32::try_from(v).ok())
                        .filter(|v| *v > 0);
                    match (axis, size.get_mut(dims)) {
                        (Some(a), Some(s)) => *s = a,
                        _ => return Err(de::Error::invalid_value(de::Unexpected::Seq, &self)),
                    }
                    dims += 1;
                }
                if dims == 0 {
                    return Err(de::Error::invalid_length(0, &self));
                }
                Ok(SizeField(Size {
                    dims: dims as u8,
                    size,
                }))
            }
        }
        d.deserialize_seq(V)
    }
}

/// A canvas position: two finite numbers.
struct PosField([f32; 2]);

impl<'de> de::Deserialize<'de> for PosField {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = PosField;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("\"pos\" as [x, y], two finite numbers")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<PosField, A::Error> {
                let mut xy = [0.0f32; 2];
                let mut n = 0usize;
                while let Some(v) = seq.next_element::<f64>()? {
                    let v = v as f32;
                    match xy.get_mut(n) {
                        Some(slot) if v.is_finite() => *slot = v,
                        _ => return Err(de::Error::invalid_value(de::Unexpected::Seq, &self)),
                    }
                    n += 1;
                }
                if n != 2 {
                    return Err(de::Error::invalid_length(n, &self));
                }
                Ok(PosField(xy))
            }
        }
        d.deserialize_seq(V)
    }
}

/// A link's destination pin: its name, or (files of older builds) its index.
#[derive(Clone, Debug)]
pub enum Pin {
    Name(String),
    Index(u8),
}

impl<'de> de::Deserialize<'de> for Pin {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Pin;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("\"input\" as a pin name")
            }
            fn visit_str<E>(self, v: &str) -> Result<Pin, E> {
                Ok(Pin::Name(v.to_string()))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Pin, E> {
                u8::try_from(v)
                    .map(Pin::Index)
                    .map_err(|_| E::custom(format_args!("input index {v} is above 255")))
            }
        }
        d.deserialize_any(V)
    }
}

/// One entry of `links`.
#[derive(Clone, Debug)]
pub struct LinkDoc {
    pub from: NodeId,
    pub to: NodeId,
    pub input: Pin,
}

impl<'de> de::Deserialize<'de> for LinkDoc {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = LinkDoc;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a link: {\"from\": id, \"to\": id, \"input\": pin}")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<LinkDoc, A::Error> {
                let (mut from, mut to, mut input) = (None, None, None);
                while let Some(key) = map.next_key::<Key>()? {
                    match key {
                        Key::From => once(&mut from, key, map.next_value::<IdField>()?)?,
                        Key::To => once(&mut to, key, map.next_value::<IdField>()?)?,
                        Key::Input => once(&mut input, key, map.next_value::<Pin>()?)?,
                        _ => {
                            map.next_value::<IgnoredAny>()?;
                        }
                    }
                }
                Ok(LinkDoc {
                    from: NodeId(from.ok_or_else(|| missing("a link", "from"))?.0),
                    to: NodeId(to.ok_or_else(|| missing("a link", "to"))?.0),
                    input: input.ok_or_else(|| missing("a link", "input"))?,
                })
            }
        }
        d.deserialize_map(V)
    }
}

/// One entry of `outputs`.
#[derive(Clone, Debug)]
pub struct OutputDoc {
    pub name: String,
    pub node: NodeId,
}

impl<'de> de::Deserialize<'de> for OutputDoc {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = OutputDoc;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("an output: {\"name\": text, \"node\": id}")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<OutputDoc, A::Error> {
                let (mut name, mut node) = (None, None);
                while let Some(key) = map.next_key::<Key>()? {
                    match key {
                        Key::Name => once(&mut name, key, map.next_value::<String>()?)?,
                        Key::Node => once(&mut node, key, map.next_value::<IdField>()?)?,
                        _ => {
                            map.next_value::<IgnoredAny>()?;
                        }
                    }
                }
                Ok(OutputDoc {
                    name: name.ok_or_else(|| missing("an output", "name"))?,
                    node: NodeId(node.ok_or_else(|| missing("an output", "node"))?.0),
                })
            }
        }
        d.deserialize_map(V)
    }
}

/// A node's parameters as written, in file order, each value as its JSON text.
struct ParamsField(Vec<(String, Box<RawValue>)>);

impl<'de> de::Deserialize<'de> for ParamsField {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = ParamsField;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("\"params\" as an object of named values")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<ParamsField, A::Error> {
                let mut out = Vec::new();
                while let Some(entry) = map.next_entry::<String, Box<RawValue>>()? {
                    out.push(entry);
                }
                Ok(ParamsField(out))
            }
        }
        d.deserialize_map(V)
    }
}

/// One node object, turned into a [`Node`] as soon as it is read.
struct NodeDoc {
    id: NodeId,
    node: Node,
    warnings: Vec<Warning>,
}

impl<'de> de::Deserialize<'de> for NodeDoc {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = NodeDoc;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a node: {\"id\": id, \"op\": operator, …}")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<NodeDoc, A::Error> {
                let (mut id, mut op, mut pos, mut name, mut size, mut params) =
                    (None, None, None, None, None, None);
                while let Some(key) = map.next_key::<Key>()? {
                    match key {
                        Key::Id => once(&mut id, key, map.next_value::<IdField>()?)?,
                        Key::Op => once(&mut op, key, map.next_value::<String>()?)?,
                        Key::Pos => once(&mut pos, key, map.next_value::<PosField>()?)?,
                        Key::Name => once(&mut name, key, map.next_value::<Option<String>>()?)?,
                        Key::Size => once(&mut size, key, map.next_value::<SizeField>()?)?,
                        Key::Params => once(&mut params, key, map.next_value::<ParamsField>()?)?,
                        _ => {
                            map.next_value::<IgnoredAny>()?;
                        }
                    }
                }
                let id = NodeId(id.ok_or_else(|| missing("a node", "id"))?.0);
                let op: String = op.ok_or_else(|| missing("a node", "op"))?;
                let info = registry().get(&op);
                let mut warnings = Vec::new();
                if info.is_none() {
                    warnings.push(Warning::UnknownOperator {
                        node: id,
                        op: op.clone(),
                    });
                }
                let mut node = Node::new(&op);
                node.pos = pos.map_or([0.0, 0.0], |p| p.0);
                node.name = name.flatten();
                node.size = size.map(|s| s.0);
                for (param, value) in params.map(|p| p.0).unwrap_or_default() {
                    let def = info.and_then(|o| o.param(&param)).map(|p| p.def);
                    if info.is_some() && def.is_none() {
                        warnings.push(Warning::UnknownParameter {
                            node: id,
                            param: param.clone(),
                        });
                    }
                    // The text is JSON (the parser just read it), so this is always `Some`.
                    let Some(v) = ParamValue::from_json_text(def, value.get()) else {
                        return Err(de::Error::custom(format_args!(
                            "parameter \"{param}\" could not be read"
                        )));
                    };
                    if def.is_some() && matches!(v, ParamValue::Raw(_)) {
                        warnings.push(Warning::BadValue {
                            node: id,
                            param: param.clone(),
                        });
                    }
                    node.params.insert(param, v);
                }
                Ok(NodeDoc { id, node, warnings })
            }
        }
        d.deserialize_map(V)
    }
}

/// The `nodes` list, read into the graph one node at a time.
struct NodesInto<'a> {
    graph: &'a mut Graph,
    warnings: &'a mut Vec<Warning>,
}

impl<'de> DeserializeSeed<'de> for NodesInto<'_> {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_seq(self)
    }
}

impl<'de> Visitor<'de> for NodesInto<'_> {
    type Value = ();
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("\"nodes\" as a list of nodes")
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        while let Some(n) = seq.next_element::<NodeDoc>()? {
            if self.graph.nodes.contains_key(&n.id) {
                return Err(de::Error::custom(format_args!(
                    "node id {} appears twice",
                    n.id
                )));
            }
            self.warnings.extend(n.warnings);
            self.graph.insert(n.id, n.node);
        }
        Ok(())
    }
}

/// The whole document after the first pass accepted its format and version: the graph with its
/// nodes, and the links and outputs still to be checked against them.
#[derive(Debug, Default)]
pub struct Doc {
    pub graph: Graph,
    pub warnings: Vec<Warning>,
    pub has_nodes: bool,
    pub links: Vec<LinkDoc>,
    pub outputs: Vec<OutputDoc>,
}

impl<'de> de::Deserialize<'de> for Doc {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Doc;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a Grotto project (a JSON object)")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Doc, A::Error> {
                let mut doc = Doc::default();
                let (mut description, mut size, mut links, mut outputs) = (None, None, None, None);
                while let Some(key) = map.next_key::<Key>()? {
                    match key {
                        Key::Description => {
                            once(&mut description, key, map.next_value::<Option<String>>()?)?;
                        }
                        Key::Size => once(&mut size, key, map.next_value::<SizeField>()?)?,
                        Key::Nodes => {
                            if doc.has_nodes {
                                return Err(de::Error::custom(
                                    "\"nodes\" appears twice in one object",
                                ));
                            }
                            doc.has_nodes = true;
                            map.next_value_seed(NodesInto {
                                graph: &mut doc.graph,
                                warnings: &mut doc.warnings,
                            })?;
                        }
                        Key::Links => {
                            once(&mut links, key, map.next_value::<Option<Vec<LinkDoc>>>()?)?;
                        }
                        Key::Outputs => {
                            once(
                                &mut outputs,
                                key,
                                map.next_value::<Option<Vec<OutputDoc>>>()?,
                            )?;
                        }
                        _ => {
                            map.next_value::<IgnoredAny>()?;
                        }
                    }
                }
                doc.graph.description = description.flatten().unwrap_or_default();
                if let Some(s) = size {
                    doc.graph.size = s.0;
                }
                doc.links = links.flatten().unwrap_or_default();
                doc.outputs = outputs.flatten().unwrap_or_default();
                Ok(doc)
            }
        }
        d.deserialize_map(V)
    }
}
