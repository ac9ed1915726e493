//! The bitmap font (S8; thesis §3.16, fig 3.31): the thesis's character set — A–Z, 0–9, the Czech
//! capitals Á Č Ď É Ě Í Ň Ó Ř Š Ť Ú Ů Ý Ž and `! ? . : " ,` — plus the space, `-` and `'`.
//!
//! The glyphs are 5 × 7 pixels, written below as ASCII art and packed into bits at compile time,
//! so the program carries 35 bits per glyph (the art is never linked): [`FONT_BYTES`] bytes in
//! all. An accented capital is its base letter under one of three accents (acute, caron, ring)
//! drawn in three rows above it, so the fifteen Czech letters cost two table entries each
//! instead of a bitmap. At start-up [`atlas`] draws every glyph into one grey texture — cells of
//! 6 × 11 font pixels (accent, body, one pixel of spacing right and below), [`SCALE`] texels per
//! font pixel, [`COLUMNS`] cells a row — and [`layout`] turns a caption into textured quads.
//!
//! Text is stored in bytecode as glyph indices ([`GLYPHS`] order), one byte per character; only
//! tools map characters to indices ([`index_of`], [`char_of`]), so an intro needs no character
//! tables.

use alloc::vec::Vec;

use crate::field::{Field, Shape};

/// Every character the font has, in glyph-index order.
pub const GLYPHS: [char; 60] = [
    ' ', 'A', 'B', 'C', 'D', 'E', 'F', 'G', 'H', 'I', 'J', 'K', 'L', 'M', 'N', 'O', 'P', 'Q', 'R',
    'S', 'T', 'U', 'V', 'W', 'X', 'Y', 'Z', '0', '1', '2', '3', '4', '5', '6', '7', '8', '9', 'Á',
    'Č', 'Ď', 'É', 'Ě', 'Í', 'Ň', 'Ó', 'Ř', 'Š', 'Ť', 'Ú', 'Ů', 'Ý', 'Ž', '!', '?', '.', ':', '"',
    ',', '-', '\'',
];

/// Number of glyphs.
pub const COUNT: usize = GLYPHS.len();

/// The glyph index of `c` (lower-case letters map to their capitals), or `None` if the font lacks it.
pub fn index_of(c: char) -> Option<u8> {
    let upper = match c {
        'a'..='z' => c.to_ascii_uppercase(),
        'á' => 'Á',
        'č' => 'Č',
        'ď' => 'Ď',
        'é' => 'É',
        'ě' => 'Ě',
        'í' => 'Í',
        'ň' => 'Ň',
        'ó' => 'Ó',
        'ř' => 'Ř',
        'š' => 'Š',
        'ť' => 'Ť',
        'ú' => 'Ú',
        'ů' => 'Ů',
        'ý' => 'Ý',
        'ž' => 'Ž',
        _ => c,
    };
    GLYPHS.iter().position(|g| *g == upper).map(|i| i as u8)
}

/// The character of glyph `index`.
pub fn char_of(index: u8) -> Option<char> {
    GLYPHS.get(usize::from(index)).copied()
}

/// Font pixels of a glyph body.
pub const BODY_W: u32 = 5;
pub const BODY_H: u32 = 7;
/// Rows above the body that hold accents.
pub const ACCENT_H: u32 = 3;
/// A cell: accent + body, plus one pixel of spacing to the right and below.
pub const CELL_W: u32 = BODY_W + 1;
pub const CELL_H: u32 = ACCENT_H + BODY_H + 1;
/// Texels per font pixel in the atlas.
pub const SCALE: u32 = 4;
/// Cells per atlas row.
pub const COLUMNS: u32 = 16;
/// Rows of cells.
pub const ROWS: u32 = (COUNT as u32).div_ceil(COLUMNS);
/// Atlas size in texels.
pub const ATLAS_W: u32 = COLUMNS * CELL_W * SCALE;
pub const ATLAS_H: u32 = ROWS * CELL_H * SCALE;

/// Bodies: 0 = space, then A–Z, 0–9, `! ? . : " , - '`, each 7 rows of 5 (`#` = ink).
const BODIES: [&str; 45] = [
    concat!(
        ".....", ".....", ".....", ".....", ".....", ".....", "....."
    ), // space
    concat!(
        ".###.", "#...#", "#...#", "#####", "#...#", "#...#", "#...#"
    ), // A
    concat!(
        "####.", "#...#", "#...#", "####.", "#...#", "#...#", "####."
    ), // B
    concat!(
        ".###.", "#...#", "#....", "#....", "#....", "#...#", ".###."
    ), // C
    concat!(
        "####.", "#...#", "#...#", "#...#", "#...#", "#...#", "####."
    ), // D
    concat!(
        "#####", "#....", "#....", "####.", "#....", "#....", "#####"
    ), // E
    concat!(
        "#####", "#....", "#....", "####.", "#....", "#....", "#...."
    ), // F
    concat!(
        ".###.", "#...#", "#....", "#.###", "#...#", "#...#", ".####"
    ), // G
    concat!(
        "#...#", "#...#", "#...#", "#####", "#...#", "#...#", "#...#"
    ), // H
    concat!(
        ".###.", "..#..", "..#..", "..#..", "..#..", "..#..", ".###."
    ), // I
    concat!(
        "..###", "...#.", "...#.", "...#.", "...#.", "#..#.", ".##.."
    ), // J
    concat!(
        "#...#", "#..#.", "#.#..", "##...", "#.#..", "#..#.", "#...#"
    ), // K
    concat!(
        "#....", "#....", "#....", "#....", "#....", "#....", "#####"
    ), // L
    concat!(
        "#...#", "##.##", "#.#.#", "#.#.#", "#...#", "#...#", "#...#"
    ), // M
    concat!(
        "#...#", "#...#", "##..#", "#.#.#", "#..##", "#...#", "#...#"
    ), // N
    concat!(
        ".###.", "#...#", "#...#", "#...#", "#...#", "#...#", ".###."
    ), // O
    concat!(
        "####.", "#...#", "#...#", "####.", "#....", "#....", "#...."
    ), // P
    concat!(
        ".###.", "#...#", "#...#", "#...#", "#.#.#", "#..#.", ".##.#"
    ), // Q
    concat!(
        "####.", "#...#", "#...#", "####.", "#.#..", "#..#.", "#...#"
    ), // R
    concat!(
        ".####", "#....", "#....", ".###.", "....#", "....#", "####."
    ), // S
    concat!(
        "#####", "..#..", "..#..", "..#..", "..#..", "..#..", "..#.."
    ), // T
    concat!(
        "#...#", "#...#", "#...#", "#...#", "#...#", "#...#", ".###."
    ), // U
    concat!(
        "#...#", "#...#", "#...#", "#...#", "#...#", ".#.#.", "..#.."
    ), // V
    concat!(
        "#...#", "#...#", "#...#", "#.#.#", "#.#.#", "#.#.#", ".#.#."
    ), // W
    concat!(
        "#...#", "#...#", ".#.#.", "..#..", ".#.#.", "#...#", "#...#"
    ), // X
    concat!(
        "#...#", "#...#", ".#.#.", "..#..", "..#..", "..#..", "..#.."
    ), // Y
    concat!(
        "#####", "....#", "...#.", "..#..", ".#...", "#....", "#####"
    ), // Z
    concat!(
        ".###.", "#...#", "#..##", "#.#.#", "##..#", "#...#", ".###."
    ), // 0
    concat!(
        "..#..", ".##..", "..#..", "..#..", "..#..", "..#..", ".###."
    ), // 1
    concat!(
        ".###.", "#...#", "....#", "...#.", "..#..", ".#...", "#####"
    ), // 2
    concat!(
        "####.", "....#", "....#", ".###.", "....#", "....#", "####."
    ), // 3
    concat!(
        "...#.", "..##.", ".#.#.", "#..#.", "#####", "...#.", "...#."
    ), // 4
    concat!(
        "#####", "#....", "####.", "....#", "....#", "#...#", ".###."
    ), // 5
    concat!(
        "..##.", ".#...", "#....", "####.", "#...#", "#...#", ".###."
    ), // 6
    concat!(
        "#####", "....#", "...#.", "..#..", ".#...", ".#...", ".#..."
    ), // 7
    concat!(
        ".###.", "#...#", "#...#", ".###.", "#...#", "#...#", ".###."
    ), // 8
    concat!(
        ".###.", "#...#", "#...#", ".####", "....#", "...#.", ".##.."
    ), // 9
    concat!(
        "..#..", "..#..", "..#..", "..#..", "..#..", ".....", "..#.."
    ), // !
    concat!(
        ".###.", "#...#", "....#", "...#.", "..#..", ".....", "..#.."
    ), // ?
    concat!(
        ".....", ".....", ".....", ".....", ".....", ".....", "..#.."
    ), // .
    concat!(
        ".....", "..#..", ".....", ".....", ".....", "..#..", "....."
    ), // :
    concat!(
        ".#.#.", ".#.#.", ".....", ".....", ".....", ".....", "....."
    ), // "
    concat!(
        ".....", ".....", ".....", ".....", ".....", "..#..", ".#..."
    ), // ,
    concat!(
        ".....", ".....", ".....", ".###.", ".....", ".....", "....."
    ), // -
    concat!(
        "..#..", "..#..", ".....", ".....", ".....", ".....", "....."
    ), // '
];

/// Accents, 3 rows of 5 above the body: acute, caron, ring.
const ACCENTS: [&str; 3] = [
    concat!("...#.", "..#..", "....."),
    concat!(".#.#.", "..#..", "....."),
    concat!("..#..", ".#.#.", "..#.."),
];

const BODY_BITS: usize = (BODY_W * BODY_H) as usize;
const ACCENT_BITS: usize = (BODY_W * ACCENT_H) as usize;

/// Bytes of packed glyph bitmaps linked into the runtime.
pub const FONT_BYTES: usize = (BODIES.len() * BODY_BITS + ACCENTS.len() * ACCENT_BITS).div_ceil(8);

/// Bodies then accents, 1 bit per pixel, most significant bit first.
static PACKED: [u8; FONT_BYTES] = pack();

const fn pack() -> [u8; FONT_BYTES] {
    let mut out = [0u8; FONT_BYTES];
    let mut bit = 0;
    let mut g = 0;
    while g < BODIES.len() + ACCENTS.len() {
        let src = if g < BODIES.len() {
            BODIES[g].as_bytes()
        } else {
            ACCENTS[g - BODIES.len()].as_bytes()
        };
        let mut i = 0;
        while i < src.len() {
            if src[i] == b'#' {
                out[bit / 8] |= 0x80 >> (bit % 8);
            }
            bit += 1;
            i += 1;
        }
        g += 1;
    }
    out
}

fn packed_bit(bit: usize) -> bool {
    PACKED
        .get(bit / 8)
        .is_some_and(|b| b & (0x80 >> (bit % 8)) != 0)
}

/// Which body and accent glyph `index` is drawn with: bodies are numbered as [`BODIES`]; accented
/// capitals (indices 37–51) map to their base letter and an accent (0 acute, 1 caron, 2 ring).
fn parts(index: u8) -> (usize, Option<usize>) {
    // Á Č Ď É Ě Í Ň Ó Ř Š Ť Ú Ů Ý Ž: base letter (1 = A) and accent.
    const ACCENTED: [(u8, u8); 15] = [
        (1, 0),
        (3, 1),
        (4, 1),
        (5, 0),
        (5, 1),
        (9, 0),
        (14, 1),
        (15, 0),
        (18, 1),
        (19, 1),
        (20, 1),
        (21, 0),
        (21, 2),
        (25, 0),
        (26, 1),
    ];
    let i = usize::from(index);
    match i {
        0..=36 => (i, None),
        37..=51 => {
            let (base, accent) = ACCENTED[i - 37];
            (usize::from(base), Some(usize::from(accent)))
        }
        52..=59 => (i - 52 + 37, None),
        _ => (0, None),
    }
}

/// Whether font pixel `(x, y)` of glyph `index`'s cell is ink: rows `0..3` are the accent,
/// `3..10` the body.
pub fn ink(index: u8, x: u32, y: u32) -> bool {
    if x >= BODY_W || y >= ACCENT_H + BODY_H {
        return false;
    }
    let (body, accent) = parts(index);
    if y < ACCENT_H {
        return accent.is_some_and(|a| {
            packed_bit(BODIES.len() * BODY_BITS + a * ACCENT_BITS + (y * BODY_W + x) as usize)
        });
    }
    packed_bit(body * BODY_BITS + ((y - ACCENT_H) * BODY_W + x) as usize)
}

/// The font atlas: a grey `ATLAS_W × ATLAS_H` field, ink 1 and paper 0, glyph `g` in cell
/// `(g mod COLUMNS, g / COLUMNS)`. Row 0 is the top.
pub fn atlas() -> Option<Field> {
    let mut field = Field::try_new(Shape::d2(ATLAS_W, ATLAS_H, 1)).ok()?;
    let data = field.data_mut();
    for g in 0..COUNT as u32 {
        let (cx, cy) = (
            (g % COLUMNS) * CELL_W * SCALE,
            (g / COLUMNS) * CELL_H * SCALE,
        );
        for y in 0..CELL_H * SCALE {
            for x in 0..CELL_W * SCALE {
                if ink(g as u8, x / SCALE, y / SCALE) {
                    data[((cy + y) * ATLAS_W + cx + x) as usize] = 1.0;
                }
            }
        }
    }
    Some(field)
}

/// Horizontal placement of a caption relative to its anchor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Align {
    Left,
    Centre,
    Right,
}

/// One glyph on screen. Positions are an anchor in normalised screen coordinates (`[0, 1]²`, x
/// to the right, y down) plus offsets in units of the screen's height, so the layout keeps its
/// proportions at any aspect ratio: a corner is at `anchor·(w, h) + offset·h` pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GlyphQuad {
    pub anchor: [f32; 2],
    /// Top-left and bottom-right corners, in screen heights from the anchor.
    pub min: [f32; 2],
    pub max: [f32; 2],
    /// The glyph's cell in the atlas, in texture coordinates (v down).
    pub uv_min: [f32; 2],
    pub uv_max: [f32; 2],
    /// Linear RGB and opacity.
    pub colour: [f32; 4],
}

/// Appends the quads of `glyphs` (indices) laid out in one line: `size` is the height of a
/// capital's body in screen heights, the line is centred vertically on the anchor, and `align`
/// says where the anchor is horizontally. Spaces make no quad.
pub fn layout(
    glyphs: &[u8],
    anchor: [f32; 2],
    size: f32,
    align: Align,
    colour: [f32; 4],
    out: &mut Vec<GlyphQuad>,
) {
    let px = size / BODY_H as f32;
    let advance = CELL_W as f32 * px;
    // The last glyph's spacing column does not count toward the line's width.
    let width = (glyphs.len() as f32 * advance - px).max(0.0);
    let left = match align {
        Align::Left => 0.0,
        Align::Centre => -0.5 * width,
        Align::Right => -width,
    };
    // The body (rows 3..10 of the cell) is centred on the anchor.
    let top = -0.5 * size - ACCENT_H as f32 * px;
    for (i, &g) in glyphs.iter().enumerate() {
        if g == 0 || usize::from(g) >= COUNT {
            continue;
        }
        let x0 = left + i as f32 * advance;
        let (col, row) = (u32::from(g) % COLUMNS, u32::from(g) / COLUMNS);
        let u0 = (col * CELL_W) as f32 / (COLUMNS * CELL_W) as f32;
        let v0 = (row * CELL_H) as f32 / (ROWS * CELL_H) as f32;
        let (du, dv) = (
            BODY_W as f32 / (COLUMNS * CELL_W) as f32,
            (ACCENT_H + BODY_H) as f32 / (ROWS * CELL_H) as f32,
        );
        out.push(GlyphQuad {
            anchor,
            min: [x0, top],
            max: [
                x0 + BODY_W as f32 * px,
                top + (ACCENT_H + BODY_H) as f32 * px,
            ],
            uv_min: [u0, v0],
            uv_max: [u0 + du, v0 + dv],
            colour,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_character_maps_to_its_glyph_and_back() {
        for (i, c) in GLYPHS.iter().enumerate() {
            assert_eq!(index_of(*c), Some(i as u8));
            assert_eq!(char_of(i as u8), Some(*c));
        }
        assert_eq!(index_of('ů'), index_of('Ů'));
        assert_eq!(index_of('q'), index_of('Q'));
        assert_eq!(index_of('@'), None);
        assert_eq!(index_of('ä'), None);
    }

    #[test]
    fn glyphs_are_drawn_from_their_art() {
        // A's apex row, T's bar and stem, an empty space, the accents in the accent rows.
        let a = index_of('A').unwrap();
        assert!(!ink(a, 0, 3) && ink(a, 1, 3) && ink(a, 3, 3) && !ink(a, 4, 3));
        assert!((0..5).all(|x| ink(a, x, 6)), "A's crossbar");
        let t = index_of('T').unwrap();
        assert!((0..5).all(|x| ink(t, x, 3)));
        assert!((4..10).all(|y| ink(t, 2, y) && !ink(t, 0, y)));
        assert!((0..5).all(|x| (0..10).all(|y| !ink(0, x, y))));
        let (aa, s, ss) = (
            index_of('Á').unwrap(),
            index_of('S').unwrap(),
            index_of('Š').unwrap(),
        );
        assert!(ink(aa, 3, 0) && !ink(a, 3, 0), "acute over Á only");
        for y in 3..10 {
            for x in 0..5 {
                assert_eq!(ink(s, x, y), ink(ss, x, y), "Š has S's body");
            }
        }
        assert!(ink(ss, 1, 0) && ink(ss, 3, 0) && ink(ss, 2, 1), "caron");
        assert!(ink(index_of('Ů').unwrap(), 2, 2), "ring");
        // Every glyph but the space has ink, and no two glyphs look the same.
        let bits = |g: u8| -> u64 {
            let mut b = 0u64;
            for y in 0..10 {
                for x in 0..5 {
                    b = b << 1 | u64::from(ink(g, x, y));
                }
            }
            b
        };
        for g in 1..COUNT as u8 {
            assert_ne!(bits(g), 0, "{:?} is blank", char_of(g));
            for h in 0..g {
                assert_ne!(bits(g), bits(h), "{:?} = {:?}", char_of(g), char_of(h));
            }
        }
    }

    #[test]
    fn the_atlas_holds_each_glyph_in_its_cell() {
        let atlas = atlas().unwrap();
        let at = |x: u32, y: u32| atlas.data()[(y * ATLAS_W + x) as usize];
        let t = u32::from(index_of('T').unwrap());
        let (cx, cy) = (
            (t % COLUMNS) * CELL_W * SCALE,
            (t / COLUMNS) * CELL_H * SCALE,
        );
        // The bar's row, in the middle of a texel block; the spacing column is paper.
        assert_eq!(at(cx + SCALE / 2, cy + ACCENT_H * SCALE + 1), 1.0);
        assert_eq!(at(cx + BODY_W * SCALE + 1, cy + ACCENT_H * SCALE + 1), 0.0);
        let ink_texels = atlas.data().iter().filter(|v| **v == 1.0).count();
        let ink_pixels: u32 = (0..COUNT as u8)
            .map(|g| {
                (0..5)
                    .flat_map(|x| (0..10).map(move |y| (x, y)))
                    .filter(|(x, y)| ink(g, *x, *y))
                    .count() as u32
            })
            .sum();
        assert_eq!(ink_texels as u32, ink_pixels * SCALE * SCALE);
    }

    #[test]
    fn layout_centres_and_skips_spaces() {
        let glyphs: Vec<u8> = "HI THERE".chars().map(|c| index_of(c).unwrap()).collect();
        let mut quads = Vec::new();
        layout(
            &glyphs,
            [0.5, 0.5],
            0.07,
            Align::Centre,
            [1.0; 4],
            &mut quads,
        );
        assert_eq!(quads.len(), 7);
        let (lo, hi) = (quads[0].min[0], quads[6].max[0]);
        assert!((lo + hi).abs() < 1e-6, "centred: {lo} .. {hi}");
        // The body is centred vertically: its top is 3.5 font pixels above the anchor.
        let px = 0.07 / 7.0;
        assert!((quads[0].min[1] + 3.5 * px + 3.0 * px).abs() < 1e-6);
        assert!(
            quads
                .iter()
                .all(|q| q.uv_max[0] > q.uv_min[0] && q.uv_max[1] <= 1.0)
        );
    }
}
