//! The per-scene frame-time log of `--stats` (the thesis's fig 4.8: frames per second over time,
//! per scene): one row per frame, written as CSV, and a summary per scene — frames, median and
//! 95th-percentile frame time, and the frames per second they mean.
//!
//! The log grows by one row per frame; it exists only when asked for.

use std::fmt::Write as _;

/// One frame: when it was in the timeline, which scene, how long it took.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    pub time: f32,
    pub scene: Option<u32>,
    pub frame_ms: f64,
}

/// A scene's frame times.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneSummary {
    pub scene: Option<u32>,
    pub frames: usize,
    pub median_ms: f64,
    pub p95_ms: f64,
}

impl SceneSummary {
    /// Frames per second at the median frame time.
    pub fn fps(&self) -> f64 {
        if self.median_ms > 0.0 {
            1000.0 / self.median_ms
        } else {
            0.0
        }
    }
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameLog {
    pub rows: Vec<Row>,
}

/// The `q`-quantile of sorted values (nearest rank: the smallest value with at least `q` of the
/// values at or below it).
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let rank = (q * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

impl FrameLog {
    pub fn record(&mut self, time: f32, scene: Option<u32>, frame_ms: f64) {
        self.rows.push(Row {
            time,
            scene,
            frame_ms,
        });
    }

    /// `time_s,scene,frame_ms,fps` per frame (scene empty between scenes).
    pub fn csv(&self) -> String {
        let mut out = String::from("time_s,scene,frame_ms,fps\n");
        for r in &self.rows {
            let scene = r.scene.map(|s| s.to_string()).unwrap_or_default();
            let fps = if r.frame_ms > 0.0 {
                1000.0 / r.frame_ms
            } else {
                0.0
            };
            let _ = writeln!(out, "{:.3},{scene},{:.3},{:.1}", r.time, r.frame_ms, fps);
        }
        out
    }

    /// One summary per scene, in scene order.
    pub fn summary(&self) -> Vec<SceneSummary> {
        let mut scenes: Vec<Option<u32>> = self.rows.iter().map(|r| r.scene).collect();
        scenes.sort_unstable();
        scenes.dedup();
        scenes
            .into_iter()
            .map(|scene| {
                let mut times: Vec<f64> = self
                    .rows
                    .iter()
                    .filter(|r| r.scene == scene)
                    .map(|r| r.frame_ms)
                    .collect();
                times.sort_by(f64::total_cmp);
                SceneSummary {
                    scene,
                    frames: times.len(),
                    median_ms: quantile(&times, 0.5),
                    p95_ms: quantile(&times, 0.95),
                }
            })
            .collect()
    }

    /// The summary as lines of text.
    pub fn report(&self) -> String {
        let mut out = String::new();
        for s in self.summary() {
            let name = s
                .scene
                .map_or("no scene".to_string(), |i| format!("scene {i}"));
            let _ = writeln!(
                out,
                "{name}: {} frames, median {:.2} ms ({:.1} fps), 95th percentile {:.2} ms",
                s.frames,
                s.median_ms,
                s.fps(),
                s.p95_ms
            );
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_are_nearest_rank() {
        let v: Vec<f64> = (1..=20).map(f64::from).collect();
        assert_eq!(quantile(&v, 0.5), 10.0);
        assert_eq!(quantile(&v, 0.95), 19.0);
        assert_eq!(quantile(&v, 1.0), 20.0);
        assert_eq!(quantile(&[7.0], 0.95), 7.0);
        assert_eq!(quantile(&[], 0.5), 0.0);
    }

    #[test]
    fn scenes_are_summarised_apart() {
        let mut log = FrameLog::default();
        for i in 0..10 {
            log.record(i as f32 * 0.1, Some(1), 20.0 + f64::from(i));
            log.record(i as f32 * 0.1, Some(0), 10.0);
        }
        log.record(5.0, None, 1.0);
        let s = log.summary();
        assert_eq!(s.len(), 3);
        assert_eq!((s[0].scene, s[0].frames), (None, 1));
        assert_eq!(
            (s[1].scene, s[1].median_ms, s[1].fps()),
            (Some(0), 10.0, 100.0)
        );
        assert_eq!((s[2].median_ms, s[2].p95_ms), (24.0, 29.0));
        let csv = log.csv();
        assert!(csv.starts_with("time_s,scene,frame_ms,fps\n0.000,1,20.000,50.0\n"));
        assert_eq!(csv.lines().count(), 22);
        assert!(log.report().contains("scene 1: 10 frames, median 24.00 ms"));
    }
}
