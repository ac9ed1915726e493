//! Parameter values as the graph holds them, their file form, and their quantisation.
//!
//! The graph holds what the user set; the bytecode holds that value quantised by the parameter's
//! codec. [`quantised`] gives the value the bytecode will store, so the editor can show exactly
//! what the intro computes. Values that do not fit their parameter (the wrong kind of value, or a
//! parameter this build does not know) are kept as [`ParamValue::Raw`] so nothing in a file is lost.

use grotto_runtime::codec::Codec;
use grotto_runtime::encode;
use grotto_runtime::ops::{ParamDef, ParamDefault, Params};
pub use grotto_runtime::scene::Key;
use serde_json::{Value as Json, json};

/// One gradient stop: position in [0, 1] and RGBA colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stop {
    pub at: f32,
    pub color: [f32; 4],
}

/// A parameter value.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamValue {
    /// Scalars, integers, seeds and enum indices.
    Num(f32),
    /// RGBA in [0, 1].
    Rgba([f32; 4]),
    Stops(Vec<Stop>),
    /// `taps^dims` weights, x fastest.
    Kernel {
        dims: u8,
        taps: u8,
        weights: Vec<f32>,
    },
    /// Camera key points, in time order.
    Keys(Vec<Key>),
    /// A caption's text, in the characters the bitmap font has.
    Text(String),
    /// A value this build cannot interpret, kept verbatim from the file.
    Raw(RawJson),
}

/// A JSON value kept as its compact text: what a file held where this build understood nothing.
/// Text, not a `serde_json::Value` tree, which takes up to 40 times the text's size.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RawJson(Box<str>);

impl RawJson {
    /// The value of valid JSON text, kept without its whitespace; `None` if it is not JSON.
    pub fn from_text(text: &str) -> Option<RawJson> {
        serde_json::from_str::<serde::de::IgnoredAny>(text).ok()?;
        Some(RawJson(compact(text).into()))
    }

    pub fn from_value(value: &Json) -> RawJson {
        RawJson(value.to_string().into())
    }

    /// The compact JSON text.
    pub fn text(&self) -> &str {
        &self.0
    }

    pub fn to_value(&self) -> Json {
        serde_json::from_str(&self.0).unwrap_or(Json::Null)
    }
}

/// Valid JSON text without the whitespace between its tokens (strings are kept as they are).
fn compact(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let (mut in_string, mut escaped) = (false, false);
    for c in text.chars() {
        if in_string {
            out.push(c);
            if escaped {
                escaped = false;
            } else if c == '\\' {
                escaped = true;
            } else if c == '"' {
                in_string = false;
            }
        } else if c == '"' {
            in_string = true;
            out.push(c);
        } else if !c.is_whitespace() {
            out.push(c);
        }
    }
    out
}

/// A gradient stop as files write it.
#[derive(serde::Deserialize)]
struct StopText {
    at: f64,
    color: String,
}

/// A camera key as files write it (`up` defaults to +y).
#[derive(serde::Deserialize)]
struct KeyText {
    t: f64,
    position: [f64; 3],
    view: [f64; 3],
    up: Option<[f64; 3]>,
    fov: f64,
}

/// A kernel as files write it.
#[derive(serde::Deserialize)]
struct KernelText {
    dims: u8,
    taps: u8,
    weights: Vec<f32>,
}

impl From<f32> for ParamValue {
    fn from(v: f32) -> Self {
        ParamValue::Num(v)
    }
}

impl From<[f32; 4]> for ParamValue {
    fn from(v: [f32; 4]) -> Self {
        ParamValue::Rgba(v)
    }
}

impl From<Vec<Stop>> for ParamValue {
    fn from(v: Vec<Stop>) -> Self {
        ParamValue::Stops(v)
    }
}

impl ParamValue {
    /// The default value of a parameter.
    pub fn default_for(def: &ParamDef) -> ParamValue {
        let u = grotto_runtime::codec::unorm8;
        match def.default {
            ParamDefault::Num(v) => ParamValue::Num(v),
            ParamDefault::Rgba(c) => ParamValue::Rgba(c.map(u)),
            ParamDefault::Stops(s) => ParamValue::Stops(
                s.iter()
                    .map(|s| Stop {
                        at: u(s[0]),
                        color: [u(s[1]), u(s[2]), u(s[3]), u(s[4])],
                    })
                    .collect(),
            ),
            ParamDefault::Kernel {
                dims,
                taps,
                weights,
            } => ParamValue::Kernel {
                dims,
                taps,
                weights: weights.to_vec(),
            },
            ParamDefault::Keys(k) => {
                ParamValue::Keys(k.iter().map(|k| Key::from_lanes(k)).collect())
            }
            ParamDefault::Text(t) => ParamValue::Text(t.to_string()),
        }
    }

    /// Whether this value has the shape `def`'s codec takes (a colour for a colour, ...).
    pub fn fits(&self, def: &ParamDef) -> bool {
        matches!(
            (def.codec, self),
            (Codec::Rgba8, ParamValue::Rgba(_))
                | (Codec::Gradient, ParamValue::Stops(_))
                | (Codec::Kernel, ParamValue::Kernel { .. })
                | (Codec::Keys, ParamValue::Keys(_))
                | (Codec::Text, ParamValue::Text(_))
                | (
                    Codec::U8
                        | Codec::Seed
                        | Codec::UVar
                        | Codec::Q8
                        | Codec::Q16
                        | Codec::Small
                        | Codec::Time
                        | Codec::Enum(_),
                    ParamValue::Num(_)
                )
        )
    }

    /// Every number in the value is finite.
    pub fn is_finite(&self) -> bool {
        match self {
            ParamValue::Num(v) => v.is_finite(),
            ParamValue::Rgba(c) => c.iter().all(|v| v.is_finite()),
            ParamValue::Stops(s) => s
                .iter()
                .all(|s| s.at.is_finite() && s.color.iter().all(|v| v.is_finite())),
            ParamValue::Kernel { weights, .. } => weights.iter().all(|v| v.is_finite()),
            ParamValue::Keys(keys) => keys
                .iter()
                .all(|k| key_lanes(k).iter().all(|v| v.is_finite())),
            ParamValue::Text(_) | ParamValue::Raw(_) => true,
        }
    }

    /// Calls `f` with this value as the runtime's encoder takes it.
    pub fn with_runtime<R>(&self, f: impl FnOnce(&encode::ParamValue<'_>) -> R) -> Option<R> {
        Some(match self {
            ParamValue::Num(v) => f(&encode::ParamValue::Num(*v)),
            ParamValue::Rgba(c) => f(&encode::ParamValue::Rgba(*c)),
            ParamValue::Stops(s) => {
                let stops: Vec<[f32; 5]> = s
                    .iter()
                    .map(|s| [s.at, s.color[0], s.color[1], s.color[2], s.color[3]])
                    .collect();
                f(&encode::ParamValue::Stops(&stops))
            }
            ParamValue::Kernel {
                dims,
                taps,
                weights,
            } => f(&encode::ParamValue::Kernel {
                dims: *dims,
                taps: *taps,
                weights,
            }),
            ParamValue::Keys(keys) => {
                let lanes: Vec<[f32; 11]> = keys.iter().map(key_lanes).collect();
                f(&encode::ParamValue::Keys(&lanes))
            }
            ParamValue::Text(t) => f(&encode::ParamValue::Text(t)),
            ParamValue::Raw(_) => return None,
        })
    }

    /// The value as decoded lanes say (the inverse of encoding; used by the decompiler).
    pub fn from_lanes(def: &ParamDef, lanes: &mut Params<'_>) -> ParamValue {
        match def.codec {
            Codec::Rgba8 => ParamValue::Rgba(lanes.rgba()),
            Codec::Gradient => ParamValue::Stops(
                lanes
                    .stops()
                    .chunks_exact(5)
                    .map(|s| Stop {
                        at: s[0],
                        color: [s[1], s[2], s[3], s[4]],
                    })
                    .collect(),
            ),
            Codec::Kernel => {
                let (dims, taps, w) = lanes.kernel();
                ParamValue::Kernel {
                    dims,
                    taps,
                    weights: w.to_vec(),
                }
            }
            Codec::Keys => ParamValue::Keys(
                lanes
                    .keys()
                    .chunks_exact(Key::LANES)
                    .map(Key::from_lanes)
                    .collect(),
            ),
            Codec::Text => ParamValue::Text(
                lanes
                    .text()
                    .iter()
                    .filter_map(|g| grotto_runtime::scene::font::char_of(*g as u8))
                    .collect(),
            ),
            _ => ParamValue::Num(lanes.f32()),
        }
    }

    /// The file form: numbers as numbers, colours as `"#rrggbbaa"`, stops as
    /// `[{"at": 0.5, "color": "#…"}]`, kernels as `{"dims", "taps", "weights"}`.
    pub fn to_json(&self) -> Json {
        match self {
            ParamValue::Num(v) => num(*v),
            ParamValue::Rgba(c) => json!(hex(c)),
            ParamValue::Stops(s) => Json::Array(
                s.iter()
                    .map(|s| json!({"at": s.at, "color": hex(&s.color)}))
                    .collect(),
            ),
            ParamValue::Kernel {
                dims,
                taps,
                weights,
            } => json!({"dims": dims, "taps": taps, "weights": weights}),
            ParamValue::Keys(keys) => Json::Array(
                keys.iter()
                    .map(|k| {
                        json!({
                            "t": num(k.time),
                            "position": k.position.map(num),
                            "view": k.view.map(num),
                            "up": k.up.map(num),
                            "fov": num(k.fov),
                        })
                    })
                    .collect(),
            ),
            ParamValue::Text(t) => json!(t),
            ParamValue::Raw(j) => j.to_value(),
        }
    }

    /// Reads the file form for parameter `def`; a value of the wrong shape is kept raw.
    pub fn from_json(def: Option<&ParamDef>, j: &Json) -> ParamValue {
        Self::from_json_text(def, &j.to_string()).unwrap_or(ParamValue::Raw(RawJson::from_value(j)))
    }

    /// Reads the file form for parameter `def` from its JSON text, typed, with no JSON tree in
    /// between; a value of the wrong shape is kept raw. `None` if the text is not JSON.
    pub fn from_json_text(def: Option<&ParamDef>, text: &str) -> Option<ParamValue> {
        let parsed = def.and_then(|def| match def.codec {
            Codec::Rgba8 => serde_json::from_str::<String>(text)
                .ok()
                .and_then(|s| parse_hex(&s))
                .map(ParamValue::Rgba),
            Codec::Gradient => serde_json::from_str::<Vec<StopText>>(text)
                .ok()?
                .into_iter()
                .map(|s| {
                    Some(Stop {
                        at: s.at as f32,
                        color: parse_hex(&s.color)?,
                    })
                })
                .collect::<Option<Vec<_>>>()
                .map(ParamValue::Stops),
            Codec::Kernel => {
                serde_json::from_str::<KernelText>(text)
                    .ok()
                    .map(|k| ParamValue::Kernel {
                        dims: k.dims,
                        taps: k.taps,
                        weights: k.weights,
                    })
            }
            Codec::Keys => serde_json::from_str::<Vec<KeyText>>(text).ok().map(|keys| {
                ParamValue::Keys(
                    keys.into_iter()
                        .map(|k| Key {
                            time: k.t as f32,
                            position: k.position.map(|v| v as f32),
                            view: k.view.map(|v| v as f32),
                            up: k.up.unwrap_or([0.0, 1.0, 0.0]).map(|v| v as f32),
                            fov: k.fov as f32,
                        })
                        .collect(),
                )
            }),
            Codec::Text => serde_json::from_str::<String>(text)
                .ok()
                .map(ParamValue::Text),
            _ => serde_json::from_str::<f64>(text)
                .ok()
                .map(|v| ParamValue::Num(v as f32)),
        });
        match parsed {
            Some(v) => Some(v),
            None => RawJson::from_text(text).map(ParamValue::Raw),
        }
    }
}

/// A key as the encoder's lanes: time, position, view, up, field of view.
pub fn key_lanes(k: &Key) -> [f32; 11] {
    let (p, v, u) = (k.position, k.view, k.up);
    [
        k.time, p[0], p[1], p[2], v[0], v[1], v[2], u[0], u[1], u[2], k.fov,
    ]
}

/// The value `value` will have in the bytecode (and so in every evaluation): quantised by the
/// parameter's codec. `None` if the value does not fit the parameter.
pub fn quantised(def: &ParamDef, value: &ParamValue) -> Option<ParamValue> {
    let lanes = value.with_runtime(|v| encode::quantise(def, v))??;
    Some(ParamValue::from_lanes(def, &mut Params::new(&lanes)))
}

/// A number for a file: integral values as integers (seeds, counts, positions), others as the
/// shortest decimal that reads back as the same `f32`.
pub fn num(v: f32) -> Json {
    if v.fract() == 0.0 && v.abs() < 16_777_216.0 {
        json!(v as i64)
    } else {
        json!(v)
    }
}

fn hex(c: &[f32; 4]) -> String {
    // The encoder's own quantiser, so the file holds the byte the bytecode will.
    let b = c.map(|v| grotto_runtime::codec::quantise_steps(v, 0.0, 1.0, 255) as u8);
    format!("#{:02x}{:02x}{:02x}{:02x}", b[0], b[1], b[2], b[3])
}

fn parse_hex(s: &str) -> Option<[f32; 4]> {
    let h = s.strip_prefix('#')?;
    if !(h.len() == 8 || h.len() == 6) || !h.is_ascii() {
        return None;
    }
    let byte = |i: usize| u8::from_str_radix(h.get(i..i + 2)?, 16).ok();
    let a = if h.len() == 8 { byte(6)? } else { 255 };
    Some([byte(0)?, byte(2)?, byte(4)?, a].map(grotto_runtime::codec::unorm8))
}

#[cfg(test)]
mod tests {
    use super::*;
    use grotto_runtime::ops;

    #[test]
    fn colours_round_trip_through_hex() {
        let c = [0.1, 0.5, 1.0, 0.25];
        let back = parse_hex(&hex(&c)).unwrap();
        for i in 0..4 {
            assert!((back[i] - c[i]).abs() <= 0.5 / 255.0 + 1e-6);
        }
        assert_eq!(parse_hex("#ff000080"), Some([1.0, 0.0, 0.0, 128.0 / 255.0]));
        assert_eq!(parse_hex("#ff0000"), Some([1.0, 0.0, 0.0, 1.0]));
        assert_eq!(parse_hex("ff0000"), None);
        assert_eq!(parse_hex("#ff00zz"), None);
        assert_eq!(parse_hex("#ééé"), None);
    }

    #[test]
    fn quantised_values_are_what_the_runtime_computes_with() {
        let perlin = ops::by_name("perlin").unwrap();
        let persistence = &perlin.params[3];
        let q = quantised(persistence, &ParamValue::Num(0.3)).unwrap();
        let ParamValue::Num(v) = q else { panic!() };
        assert_ne!(v, 0.3, "0.3 is not a half float");
        assert!((v - 0.3).abs() < 1e-3);
        // Quantising twice changes nothing.
        assert_eq!(quantised(persistence, &q), Some(q));
        // The wrong kind of value does not fit.
        assert_eq!(quantised(persistence, &ParamValue::Rgba([0.0; 4])), None);
    }

    #[test]
    fn wrong_shapes_in_files_are_kept_raw() {
        let perlin = ops::by_name("perlin").unwrap();
        let v = ParamValue::from_json(Some(&perlin.params[1]), &json!("four"));
        assert_eq!(v, ParamValue::Raw(RawJson::from_value(&json!("four"))));
        let raw = RawJson::from_text("[ 1, {\"a b\" : \"c \\\" d\"} ]").unwrap();
        assert_eq!(raw.text(), "[1,{\"a b\":\"c \\\" d\"}]");
        assert_eq!(raw.to_value(), json!([1, {"a b": "c \" d"}]));
        assert_eq!(RawJson::from_text("[1,"), None);
        assert_eq!(v.to_json(), json!("four"));
    }
}
