//! Helpers of the renderer's tests: a headless device (lavapipe on CI), rendering a frame to
//! RGBA8, programs built with the runtime's encoder, and snapshots with a tolerance.

#![allow(dead_code)] // reason: each test binary uses a different subset
#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test helpers, a failure is a test failure

use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

use grotto_render::setup::{Gpu, headless};
use grotto_render::{Content, Overlay, Renderer, Target, wgpu};
use grotto_runtime::encode::ParamValue as P;
use grotto_runtime::{Encoder, Executor, Frame, Intro, Limits, OpDef, Program, Value};
use image::RgbaImage;

/// One device for every test of a binary (creating one takes a while on lavapipe).
pub fn gpu() -> &'static Gpu {
    static GPU: OnceLock<Gpu> = OnceLock::new();
    GPU.get_or_init(|| headless().unwrap_or_else(|e| panic!("{e}")))
}

pub fn renderer() -> Renderer {
    let g = gpu();
    Renderer::new(&g.device, &g.queue)
}

/// The colour format of test targets (single-sampled: lavapipe's MSAA is not bit-exact).
pub const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// Draws `frame` into a new `w × h` target and reads it back.
pub fn render(
    renderer: &mut Renderer,
    content: &mut dyn Content,
    frame: &Frame,
    overlay: Option<&Overlay>,
    [w, h]: [u32; 2],
) -> RgbaImage {
    let g = gpu();
    let target = Target::new(&g.device, [w, h], FORMAT, 1, None);
    let mut encoder = g.device.create_command_encoder(&Default::default());
    renderer.draw(&mut encoder, &target.views(), content, frame, overlay);
    g.queue.submit([encoder.finish()]);
    let rgba = target.read_rgba8(&g.device, &g.queue).unwrap();
    let img = RgbaImage::from_raw(w, h, rgba).unwrap();
    if let Some(dir) = std::env::var_os("GROTTO_DUMP") {
        static N: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let n = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let name = std::thread::current()
            .name()
            .unwrap_or("x")
            .replace("::", "_");
        img.save(PathBuf::from(dir).join(format!("{name}_{n}.png")))
            .unwrap();
    }
    img
}

pub fn op(name: &str) -> &'static OpDef {
    grotto_runtime::ops::by_name(name).unwrap_or_else(|| panic!("no operator {name}"))
}

/// Writes `name` with the given parameters (by name; the rest at their defaults).
pub fn op_with(e: &mut Encoder, name: &str, present: u8, set: &[(&str, P<'_>)]) {
    e.op_with(op(name), present, set)
        .unwrap_or_else(|err| panic!("{name}: {err}"));
}

/// Runs `bytes` and makes its intro.
pub fn intro(bytes: &[u8]) -> Intro {
    let p = Program::load(bytes, &Limits::default()).unwrap_or_else(|e| panic!("{e}"));
    let out = Executor::new().run(&p).unwrap();
    Intro::new(&out).unwrap()
}

/// Runs `bytes` and returns its outputs.
pub fn run(bytes: &[u8]) -> Vec<Arc<Value>> {
    let p = Program::load(bytes, &Limits::default()).unwrap_or_else(|e| panic!("{e}"));
    Executor::new()
        .run(&p)
        .unwrap()
        .into_iter()
        .map(Arc::new)
        .collect()
}

pub fn px(img: &RgbaImage, x: u32, y: u32) -> [u8; 3] {
    let p = img.get_pixel(x, y).0;
    [p[0], p[1], p[2]]
}

/// sRGB-encoded byte → linear light.
pub fn linear(v: u8) -> f32 {
    grotto_runtime::ops::srgb_to_linear(f32::from(v) / 255.0)
}

pub fn luminance(c: [u8; 3]) -> f32 {
    0.2126 * linear(c[0]) + 0.7152 * linear(c[1]) + 0.0722 * linear(c[2])
}

/// Compares `img` with `tests/snapshots/NAME.png`: a pixel fails when a channel differs by more
/// than `threshold`, and at most `max_failed` may fail (lavapipe is not bit-exact across CPUs).
/// `UPDATE_SNAPSHOTS=1` writes the snapshot instead; a failure writes `NAME.new.png` and a
/// `NAME.diff.png` (failed pixels red) next to it.
pub fn snapshot(img: &RgbaImage, name: &str, threshold: u8, max_failed: usize) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots");
    let path = dir.join(format!("{name}.png"));
    if std::env::var_os("UPDATE_SNAPSHOTS").is_some() {
        img.save(&path).unwrap();
        return;
    }
    let Ok(old) = image::open(&path) else {
        img.save(dir.join(format!("{name}.new.png"))).unwrap();
        panic!(
            "no snapshot {} (run with UPDATE_SNAPSHOTS=1)",
            path.display()
        );
    };
    let old = old.to_rgba8();
    assert_eq!(old.dimensions(), img.dimensions(), "{name}: size changed");
    let mut diff = RgbaImage::new(img.width(), img.height());
    let mut failed = 0;
    for (x, y, p) in img.enumerate_pixels() {
        let q = old.get_pixel(x, y);
        let bad = (0..4).any(|c| p.0[c].abs_diff(q.0[c]) > threshold);
        failed += usize::from(bad);
        let shade = p.0[0] / 4 + p.0[1] / 4 + p.0[2] / 4;
        diff.put_pixel(
            x,
            y,
            image::Rgba(if bad {
                [255, 0, 0, 255]
            } else {
                [shade, shade, shade, 255]
            }),
        );
    }
    if failed > max_failed {
        img.save(dir.join(format!("{name}.new.png"))).unwrap();
        diff.save(dir.join(format!("{name}.diff.png"))).unwrap();
        panic!(
            "{name}: {failed} pixels differ by more than {threshold} (at most {max_failed} may)"
        );
    }
}
