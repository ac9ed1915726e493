//! Fields (1D/2D/3D arrays of 1–4 `f32` channels), cube maps, and their static types.
//!
//! Layout: row-major, first axis fastest, channels interleaved per sample, so sample `(x, y, z)`
//! channel `c` is at `((z·h + y)·w + x)·channels + c` (thesis eq. 3.1 with the channel innermost).
//! Interleaved channels were chosen over planar ones because every exporter and the GPU want them,
//! and because most operators treat the channels of a sample together.

use alloc::vec::Vec;

use crate::scene::{Camera, Material, Objects, Scenes, Texts, Timeline};

/// Largest channel count of a field.
pub const MAX_CHANNELS: u8 = 4;

/// The shape of a field: how many axes it has, its size along each axis (1 for unused axes) and
/// its channel count.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Shape {
    /// 1, 2 or 3.
    pub dims: u8,
    /// Samples along x, y, z; the axes past `dims` are 1.
    pub size: [u32; 3],
    /// 1 ..= 4.
    pub channels: u8,
}

impl Shape {
    /// A shape with `dims` axes of the given sizes; sizes of unused axes are forced to 1.
    pub const fn new(dims: u8, size: [u32; 3], channels: u8) -> Self {
        let mut size = size;
        if dims < 3 {
            size[2] = 1;
        }
        if dims < 2 {
            size[1] = 1;
        }
        Shape {
            dims,
            size,
            channels,
        }
    }

    /// A 2D shape.
    pub const fn d2(width: u32, height: u32, channels: u8) -> Self {
        Self::new(2, [width, height, 1], channels)
    }

    /// The same shape with another channel count.
    pub const fn with_channels(self, channels: u8) -> Self {
        Shape { channels, ..self }
    }

    pub const fn width(&self) -> u32 {
        self.size[0]
    }

    pub const fn height(&self) -> u32 {
        self.size[1]
    }

    pub const fn depth(&self) -> u32 {
        self.size[2]
    }

    /// Samples (w·h·d), or `None` on overflow.
    pub fn samples(&self) -> Option<u64> {
        u64::from(self.size[0])
            .checked_mul(u64::from(self.size[1]))?
            .checked_mul(u64::from(self.size[2]))
    }

    /// Values (samples · channels), or `None` on overflow.
    pub fn values(&self) -> Option<u64> {
        self.samples()?.checked_mul(u64::from(self.channels))
    }

    /// Bytes of the `f32` data, or `None` on overflow.
    pub fn bytes(&self) -> Option<u64> {
        self.values()?.checked_mul(4)
    }

    /// Number of rows (h·d): the unit of parallel work.
    pub fn rows(&self) -> usize {
        self.size[1] as usize * self.size[2] as usize
    }

    /// Values in one row (w·channels).
    pub fn row_len(&self) -> usize {
        self.size[0] as usize * self.channels as usize
    }

    /// Whether `self` and `other` have the same axes and sizes (channels may differ).
    pub fn same_grid(&self, other: &Shape) -> bool {
        self.dims == other.dims && self.size == other.size
    }
}

/// What kind of value an operand is. Channel counts and sizes are part of [`ValueType`], not of
/// the kind, so one pin colour serves every field.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Kind {
    /// A 1D, 2D or 3D field.
    Field,
    /// A cube map: six square faces (+X, −X, +Y, −Y, +Z, −Z), stored as a 3D field `n × n × 6`.
    Cube,
    /// An indexed triangle mesh.
    Mesh,
    /// How a surface is shaded: textures, bump maps and their parameters (S1, S6, G7 colouring).
    Material,
    /// Things placed in the world: meshes with a material and a transform, and (later) particle
    /// and elastic systems. One value may hold several (a group).
    Object,
    /// Where the camera is at each moment: a key path, an orbit or a dolly zoom (S7).
    Camera,
    /// Captions: strings drawn with the bitmap font over a time span (S8).
    Text,
    /// One or more scenes played one after another, each with its objects, sky, fog, light,
    /// camera, duration and fades (S9).
    Scene,
    /// The whole show: scenes joined with fades, captions and an optional tempo (S9, S11).
    Timeline,
}

impl Kind {
    /// Whether this is a scene part: a small description that keeps its inputs (meshes,
    /// textures) alive instead of consuming them.
    pub const fn is_scene_part(self) -> bool {
        !matches!(self, Kind::Field | Kind::Cube | Kind::Mesh)
    }

    /// The kind as people say it, for error messages: "a field", "a cube map", "objects"…
    pub const fn text(self) -> &'static str {
        match self {
            Kind::Field => "a field",
            Kind::Cube => "a cube map",
            Kind::Mesh => "a mesh",
            Kind::Material => "a material",
            Kind::Object => "objects",
            Kind::Camera => "a camera",
            Kind::Text => "captions",
            Kind::Scene => "scenes",
            Kind::Timeline => "a timeline",
        }
    }
}

/// The static type of a value: known exactly at validation time, before anything is allocated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ValueType {
    pub kind: Kind,
    pub shape: Shape,
}

impl ValueType {
    pub const fn field(shape: Shape) -> Self {
        ValueType {
            kind: Kind::Field,
            shape,
        }
    }

    /// A cube map whose faces are `face × face` with `channels` channels.
    pub const fn cube(face: u32, channels: u8) -> Self {
        ValueType {
            kind: Kind::Cube,
            shape: Shape::new(3, [face, face, 6], channels),
        }
    }

    /// A mesh of at most `max_triangles` triangles and `max_vertices` vertices. A mesh's size is
    /// only known once it is built, so its static type is a bound: `shape.size` holds
    /// `[max_triangles, max_vertices, 1]` (not axes), and validation accounts memory for the bound.
    pub const fn mesh(max_triangles: u32, max_vertices: u32) -> Self {
        ValueType {
            kind: Kind::Mesh,
            shape: Shape {
                dims: 1,
                size: [max_triangles, max_vertices, 1],
                channels: 1,
            },
        }
    }

    /// For meshes: the triangle bound.
    pub const fn max_triangles(&self) -> u32 {
        self.shape.size[0]
    }

    /// For meshes: the vertex bound.
    pub const fn max_vertices(&self) -> u32 {
        self.shape.size[1]
    }

    /// Bytes a value of this type occupies (for a mesh: at its bound), or `None` on overflow.
    pub fn bytes(&self) -> Option<u64> {
        match self.kind {
            Kind::Field | Kind::Cube => self.shape.bytes(),
            Kind::Mesh => u64::from(self.max_vertices())
                .checked_mul(Mesh::BYTES_PER_VERTEX)?
                .checked_add(u64::from(self.max_triangles()).checked_mul(12)?),
            Kind::Material => Some(u64::from(self.count()) * 256),
            // Objects also count their simulated points (`extra`): the descriptions generators
            // build (nodes, springs, topology meshes) are that large at most.
            Kind::Object => Some(
                (u64::from(self.count()) + 1) * 256
                    + u64::from(self.extra()) * crate::scene::sim::BYTES_PER_POINT,
            ),
            Kind::Scene => Some((u64::from(self.count()) + 1) * 256),
            Kind::Camera => Some((u64::from(self.count()) + 1) * 64),
            Kind::Text => Some(u64::from(self.count()) * 4 + (u64::from(self.extra()) + 1) * 64),
            Kind::Timeline => Some(256),
        }
    }

    /// A scene part. Its static type carries what limits bound instead of axes: `count` is a
    /// material's size in units of 256 bytes, a group's objects, a camera path's keys, captions'
    /// characters, a scene list's scenes; `extra` is the number of captions for text, the
    /// simulated points (particles, spring nodes × substeps, boxes) for objects, and the
    /// total length in centiseconds for scenes and timelines. A part's own bytes follow from
    /// them ([`ValueType::bytes`]); what it keeps of its inputs is accounted by the validator.
    pub const fn part(kind: Kind, count: u32, extra: u32) -> Self {
        ValueType {
            kind,
            shape: Shape {
                dims: 1,
                size: [count, extra, 1],
                channels: 1,
            },
        }
    }

    /// For scene parts: the count (see [`ValueType::part`]).
    pub const fn count(&self) -> u32 {
        self.shape.size[0]
    }

    /// For scene parts: the extra figure (see [`ValueType::part`]).
    pub const fn extra(&self) -> u32 {
        self.shape.size[1]
    }

    /// Whether a value of type `actual` may stand where this type was inferred: the same type,
    /// or for meshes one within the bound.
    pub fn admits(&self, actual: &ValueType) -> bool {
        match self.kind {
            Kind::Mesh => {
                actual.kind == Kind::Mesh
                    && actual.max_triangles() <= self.max_triangles()
                    && actual.max_vertices() <= self.max_vertices()
            }
            k if k.is_scene_part() => {
                actual.kind == k && actual.count() <= self.count() && actual.extra() <= self.extra()
            }
            _ => self == actual,
        }
    }
}

/// An indexed triangle mesh. Triangles wind counter-clockwise seen from outside the solid, and
/// normals point out of it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub positions: Vec<[f32; 3]>,
    /// One per position.
    pub normals: Vec<[f32; 3]>,
    /// Empty, or one per position.
    pub uvs: Vec<[f32; 2]>,
    /// Three per triangle.
    pub indices: Vec<u32>,
}

impl Mesh {
    /// Position, normal and UV.
    pub const BYTES_PER_VERTEX: u64 = 32;

    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Bytes of the buffers.
    pub fn bytes(&self) -> usize {
        self.positions.len() * 12
            + self.normals.len() * 12
            + self.uvs.len() * 8
            + self.indices.len() * 4
    }
}

/// An allocation that the allocator refused (the runtime never aborts on out-of-memory).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AllocError;

/// Allocates `len` zeroed floats, or fails without aborting.
///
/// Through `alloc_zeroed` (calloc) rather than allocate-then-fill: a large block fresh from the
/// operating system is already zero, so it is not written twice (the fill cost a whole extra
/// pass over every freshly allocated field).
#[allow(unsafe_code, reason = "a zeroed allocation handed to Vec; see SAFETY")]
pub fn try_zeroed(len: usize) -> Result<Vec<f32>, AllocError> {
    let layout = core::alloc::Layout::array::<f32>(len).map_err(|_| AllocError)?;
    if layout.size() == 0 {
        return Ok(Vec::new());
    }
    // SAFETY: the layout has a non-zero size.
    let ptr = unsafe { alloc::alloc::alloc_zeroed(layout) }.cast::<f32>();
    if ptr.is_null() {
        return Err(AllocError);
    }
    // SAFETY: `ptr` comes from the global allocator with the layout of `len` floats (the layout
    // a `Vec<f32>` of capacity `len` uses), and all its bytes are zero, which is `0.0f32`.
    Ok(unsafe { Vec::from_raw_parts(ptr, len, len) })
}

/// An owned field.
#[derive(Clone, PartialEq)]
pub struct Field {
    shape: Shape,
    data: Vec<f32>,
}

impl core::fmt::Debug for Field {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Field")
            .field("shape", &self.shape)
            .field("len", &self.data.len())
            .finish()
    }
}

impl Field {
    /// A zero-filled field; `Err` if the size overflows or the allocator refuses.
    pub fn try_new(shape: Shape) -> Result<Self, AllocError> {
        let len = usize::try_from(shape.values().ok_or(AllocError)?).map_err(|_| AllocError)?;
        Ok(Field {
            shape,
            data: try_zeroed(len)?,
        })
    }

    /// Wraps `data`; `None` if its length does not match the shape.
    pub fn from_vec(shape: Shape, data: Vec<f32>) -> Option<Self> {
        (shape.values()? == data.len() as u64).then_some(Field { shape, data })
    }

    pub fn shape(&self) -> Shape {
        self.shape
    }

    pub fn data(&self) -> &[f32] {
        &self.data
    }

    pub fn data_mut(&mut self) -> &mut [f32] {
        &mut self.data
    }

    pub fn into_vec(self) -> Vec<f32> {
        self.data
    }

    /// The values of row `row` (rows are numbered `y + z·h`).
    pub fn row(&self, row: usize) -> &[f32] {
        let len = self.shape.row_len();
        &self.data[row * len..(row + 1) * len]
    }

    /// Index of the first value of sample `(x, y, z)`, each coordinate wrapped into the field.
    #[inline]
    pub fn index_wrapped(&self, x: i64, y: i64, z: i64) -> usize {
        let [w, h, d] = self.shape.size.map(i64::from);
        let (x, y, z) = (x.rem_euclid(w), y.rem_euclid(h), z.rem_euclid(d));
        (((z * h + y) * w + x) as usize) * self.shape.channels as usize
    }

    /// Channel `c` of sample `(x, y, z)`, wrapped (thesis §3.5.3: `i' = ((i % r) + r) % r`).
    #[inline]
    pub fn at(&self, x: i64, y: i64, z: i64, c: usize) -> f32 {
        self.data[self.index_wrapped(x, y, z) + c]
    }

    /// Channel 0 of the field as grey, or the Rec. 709 luma of its RGB when it has 3 or 4 channels.
    /// Inputs that expect a grey field read colour fields this way.
    pub fn grey_at(&self, index: usize) -> f32 {
        let s = &self.data[index..];
        if self.shape.channels >= 3 {
            luma(s[0], s[1], s[2])
        } else {
            s[0]
        }
    }
}

/// Rec. 709 luma, the grey value of a colour.
#[inline]
pub fn luma(r: f32, g: f32, b: f32) -> f32 {
    0.2126 * r + 0.7152 * g + 0.0722 * b
}

/// A runtime value: what sits on the stack, in slots and in the outputs.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Field(Field),
    /// Six faces `n × n`, stored as a field of shape `n × n × 6`.
    Cube(Field),
    Mesh(Mesh),
    Material(Material),
    Object(Objects),
    Camera(Camera),
    Text(Texts),
    Scene(Scenes),
    Timeline(Timeline),
}

impl Value {
    pub fn kind(&self) -> Kind {
        match self {
            Value::Field(_) => Kind::Field,
            Value::Cube(_) => Kind::Cube,
            Value::Mesh(_) => Kind::Mesh,
            Value::Material(_) => Kind::Material,
            Value::Object(_) => Kind::Object,
            Value::Camera(_) => Kind::Camera,
            Value::Text(_) => Kind::Text,
            Value::Scene(_) => Kind::Scene,
            Value::Timeline(_) => Kind::Timeline,
        }
    }

    /// The field behind a field or cube map (a cube map's six faces as one `n × n × 6` field).
    pub fn field(&self) -> Option<&Field> {
        match self {
            Value::Field(f) | Value::Cube(f) => Some(f),
            _ => None,
        }
    }

    pub fn material(&self) -> Option<&Material> {
        match self {
            Value::Material(m) => Some(m),
            _ => None,
        }
    }

    pub fn objects(&self) -> Option<&Objects> {
        match self {
            Value::Object(o) => Some(o),
            _ => None,
        }
    }

    pub fn camera(&self) -> Option<&Camera> {
        match self {
            Value::Camera(c) => Some(c),
            _ => None,
        }
    }

    pub fn texts(&self) -> Option<&Texts> {
        match self {
            Value::Text(t) => Some(t),
            _ => None,
        }
    }

    pub fn scenes(&self) -> Option<&Scenes> {
        match self {
            Value::Scene(s) => Some(s),
            _ => None,
        }
    }

    pub fn timeline(&self) -> Option<&Timeline> {
        match self {
            Value::Timeline(t) => Some(t),
            _ => None,
        }
    }

    pub fn mesh(&self) -> Option<&Mesh> {
        match self {
            Value::Mesh(m) => Some(m),
            _ => None,
        }
    }

    /// The type of this value (a mesh's bound is its actual size).
    pub fn value_type(&self) -> ValueType {
        match self {
            Value::Field(f) => ValueType::field(f.shape()),
            Value::Cube(f) => ValueType {
                kind: Kind::Cube,
                shape: f.shape(),
            },
            Value::Mesh(m) => ValueType::mesh(m.triangle_count() as u32, m.vertex_count() as u32),
            Value::Material(m) => ValueType::part(Kind::Material, m.units(), 0),
            Value::Object(o) => ValueType::part(Kind::Object, o.items.len() as u32, o.points()),
            Value::Camera(c) => ValueType::part(Kind::Camera, c.key_count() as u32, 0),
            Value::Text(t) => {
                ValueType::part(Kind::Text, t.chars() as u32, t.captions.len() as u32)
            }
            Value::Scene(s) => {
                ValueType::part(Kind::Scene, s.scenes.len() as u32, s.centiseconds())
            }
            Value::Timeline(t) => ValueType::part(
                Kind::Timeline,
                t.scenes.scenes.len() as u32,
                t.scenes.centiseconds(),
            ),
        }
    }

    /// Bytes of the data this value holds (for a scene part, its own bytes as its type counts
    /// them, not those of the values it keeps).
    pub fn bytes(&self) -> usize {
        match self {
            Value::Field(f) | Value::Cube(f) => f.data().len() * 4,
            Value::Mesh(m) => m.bytes(),
            _ => self.value_type().bytes().unwrap_or(0) as usize,
        }
    }
}
