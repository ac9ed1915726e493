//! `--frames DIR`: the timeline rendered offscreen, without a window, into numbered PNGs
//! (`frame_00000.png`, …) written through `grotto-exporters`'s PNG encoder, atomically. Frame `i`
//! shows `t = from + i / fps`, up to and including `to`; the same program and options give the
//! same files on every run.

use std::path::{Path, PathBuf};
use std::time::Instant;

use grotto_exporters::texture::{Image, encode_png};
use grotto_render::{Renderer, Target, msaa_samples, setup, wgpu};
use grotto_runtime::Frame;

use crate::args::Args;
use crate::load::{Progress, load};
use crate::stats::FrameLog;

/// Most frames one `--frames` run writes (an hour at 30 fps is 108,000).
pub const MAX_FRAMES: u64 = 1_000_000;

/// The times of the frames: `from + i/fps` for `i = 0, 1, …` while not past `to`.
pub fn frame_times(from: f64, to: f64, fps: f64) -> Result<Vec<f64>, String> {
    let valid = fps > 0.0 && fps.is_finite() && from.is_finite() && to.is_finite() && to >= from;
    if !valid {
        return Err(format!("no frames from {from} s to {to} s at {fps} fps"));
    }
    // A small slack so that `to` itself counts when it lands on a frame (1/3 s at 3 fps).
    let count = ((to - from) * fps + 1e-6).floor() as u64 + 1;
    if count > MAX_FRAMES {
        return Err(format!(
            "{count} frames from {from} s to {to} s at {fps} fps; at most {MAX_FRAMES}"
        ));
    }
    Ok((0..count).map(|i| from + i as f64 / fps).collect())
}

/// The file of frame `index` of `count`.
pub fn frame_path(dir: &Path, index: usize, count: usize) -> PathBuf {
    let digits = count.saturating_sub(1).to_string().len().max(5);
    dir.join(format!("frame_{index:0digits$}.png"))
}

/// Renders the frames; returns how many were written, and the frame log of `--stats` (the time
/// to draw and read back each frame, without the PNG encoding).
pub fn run(args: &Args, dir: &Path) -> Result<(usize, Option<FrameLog>), String> {
    let started = Instant::now();
    let mut loaded = load(&args.path, &Progress::default(), None)?;
    let intro = &mut loaded.intro;
    let from = args.from.unwrap_or(0.0);
    let to = args.to.unwrap_or(f64::from(intro.duration())).max(from);
    let times = frame_times(from, to, args.fps)?;
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let gpu = setup::headless().map_err(|e| e.to_string())?;
    let format = wgpu::TextureFormat::Rgba8UnormSrgb;
    let samples = msaa_samples(&gpu.adapter, format);
    if samples == 1 {
        eprintln_warning(&format!(
            "{} has no 4× multisampling for {format:?}: frames are drawn without it",
            gpu.describe()
        ));
    }
    let target = Target::new(&gpu.device, args.size, format, samples, None);
    let mut renderer = Renderer::new(&gpu.device, &gpu.queue);
    renderer.sync(&*intro);
    for w in renderer.take_warnings() {
        eprintln_warning(&w);
    }
    let mut frame = Frame::default();
    let mut log = args.stats.as_ref().map(|_| FrameLog::default());
    let [w, h] = target.size();
    for (i, t) in times.iter().enumerate() {
        let start = Instant::now();
        intro.frame_into(*t as f32, &mut frame);
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        renderer.draw(&mut encoder, &target.views(), intro, &frame, None);
        gpu.queue.submit([encoder.finish()]);
        let rgba = target.read_rgba8(&gpu.device, &gpu.queue)?;
        let drawn = start.elapsed();
        if let Some(log) = &mut log {
            log.record(frame.time, frame.scene, drawn.as_secs_f64() * 1e3);
            if i == 0 {
                log_startup(started.elapsed(), loaded.timings);
            }
        }
        let image = Image {
            width: w,
            height: h,
            channels: 4,
            data: rgba.iter().map(|b| f32::from(*b) / 255.0).collect(),
        };
        let path = frame_path(dir, i, times.len());
        let png = encode_png(&image, false).map_err(|e| format!("{}: {e}", path.display()))?;
        grotto_exporters::write_atomic(&path, &png).map_err(|e| e.to_string())?;
    }
    for w in renderer.take_warnings() {
        eprintln_warning(&w);
    }
    Ok((times.len(), log))
}

#[allow(clippy::print_stderr)] // reason: the player's warnings go to stderr
fn eprintln_warning(message: &str) {
    eprintln!("grotto-player: warning: {message}");
}

#[allow(clippy::print_stderr)] // reason: --stats reports on stderr
fn log_startup(total: std::time::Duration, timings: crate::load::Timings) {
    eprintln!(
        "start-up: {:.1} ms to the first frame (compile/validate {:.1} ms, run {:.1} ms)",
        total.as_secs_f64() * 1e3,
        timings.compile.as_secs_f64() * 1e3,
        timings.run.as_secs_f64() * 1e3
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_cover_the_span_inclusively() {
        assert_eq!(frame_times(0.0, 2.0, 1.0).unwrap(), [0.0, 1.0, 2.0]);
        assert_eq!(frame_times(1.0, 1.0, 30.0).unwrap(), [1.0]);
        let t = frame_times(0.0, 1.0, 3.0).unwrap();
        assert_eq!(t.len(), 4);
        assert!((t[3] - 1.0).abs() < 1e-12);
        assert_eq!(frame_times(0.0, 10.0, 30.0).unwrap().len(), 301);
        assert!(frame_times(0.0, 1e9, 30.0).unwrap_err().contains("at most"));
        assert!(frame_times(2.0, 1.0, 30.0).is_err());
        assert!(frame_times(0.0, f64::NAN, 30.0).is_err());
    }

    #[test]
    fn frame_names_sort_in_order() {
        let dir = Path::new("out");
        assert_eq!(frame_path(dir, 7, 10), dir.join("frame_00007.png"));
        assert_eq!(frame_path(dir, 7, 1_000_000), dir.join("frame_000007.png"));
    }
}
