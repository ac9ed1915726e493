//! The thesis's scene samples through the real player, headless: each compiles, runs and renders
//! frames at several times of its timeline, and the frames are pictures (many colours, not the
//! fade's black), different from one time to the next. What the frames look like is reviewed
//! by eye (`samples/stills/`); this is what CI can check without a GPU.

#![allow(clippy::unwrap_used, clippy::expect_used)] // reason: test code; a failure is a test failure

mod common;

use std::collections::BTreeSet;
use std::ffi::OsStr;

use common::*;

/// (sample, times to render: from, to, frames per second).
const SCENES: [(&str, &str, &str, &str); 5] = [
    ("mountains.json", "2", "12", "0.2"),
    ("seaside.json", "2", "12", "0.2"),
    ("tunnel.json", "2", "17", "0.2"),
    ("cave.json", "2", "17", "0.2"),
    ("intro.json", "3", "63", "0.05"),
];

#[test]
fn every_scene_sample_renders_frames_at_several_times() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../samples");
    for (sample, from, to, fps) in SCENES {
        let dir = temp_dir(&format!("sample-{sample}"));
        let out = player(&[
            root.join(sample).as_os_str(),
            OsStr::new("--frames"),
            dir.as_os_str(),
            OsStr::new("--from"),
            OsStr::new(from),
            OsStr::new("--to"),
            OsStr::new(to),
            OsStr::new("--fps"),
            OsStr::new(fps),
            OsStr::new("--size"),
            OsStr::new("96x54"),
        ]);
        assert!(
            out.status.success(),
            "{sample}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let frames = files(&dir);
        assert!(frames.len() >= 3, "{sample}: {} frames", frames.len());
        let mut pictures = Vec::new();
        for (name, png) in &frames {
            let img = image::load_from_memory(png).unwrap().to_rgb8();
            let colours: BTreeSet<[u8; 3]> = img.pixels().map(|p| p.0).collect();
            assert!(
                colours.len() > 100,
                "{sample}/{name}: only {} colours",
                colours.len()
            );
            let mean = img.pixels().map(|p| u32::from(p.0[1])).sum::<u32>() / (96 * 54);
            assert!(mean > 8, "{sample}/{name}: black (mean green {mean})");
            pictures.push(img.into_raw());
        }
        for pair in pictures.windows(2) {
            assert_ne!(pair[0], pair[1], "{sample}: two times gave the same frame");
        }
    }
}
