//! What the UI knows about each node's evaluation: thumbnail texture, time, bytes, errors,
//! progress. Filled from the worker's reports; read by the canvas, the viewers and the status
//! bar. Results of an older revision stay on screen until a newer one replaces them, so the canvas
//! never flickers while the worker catches up.

use std::collections::HashMap;
use std::sync::Arc;

use egui::{Color32, TextureHandle, TextureOptions};
use grotto_graph::{NodeId, SizeMap};
use grotto_runtime::Value;

use crate::worker::{Report, Rgba};

/// The budget a whole intro has; the status bar measures the graph's packed bytes against it.
pub const BUDGET_BYTES: u32 = 64 * 1024;

/// One node's latest evaluation.
#[derive(Default)]
pub struct NodeFeedback {
    pub thumb: Option<TextureHandle>,
    pub value: Option<Arc<Value>>,
    /// Seconds it took the last time it was computed (not when it came from the cache).
    pub seconds: Option<f64>,
    pub error: Option<String>,
    pub progress: Option<(usize, usize)>,
    /// The revision this result belongs to.
    pub revision: u64,
}

impl std::fmt::Debug for NodeFeedback {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NodeFeedback")
            .field("seconds", &self.seconds)
            .field("error", &self.error)
            .field("revision", &self.revision)
            .finish()
    }
}

/// Everything the worker told us, per node and for the graph.
#[derive(Debug, Default)]
pub struct Feedback {
    pub nodes: HashMap<NodeId, NodeFeedback>,
    pub sizes: Option<SizeMap>,
    pub sizes_error: Option<String>,
    /// The newest revision whose evaluation finished.
    pub finished_revision: Option<u64>,
    /// Bumped whenever a node's value changes (the 2D viewer rebuilds its picture then).
    pub generation: u64,
    /// Reports of jobs older than this belong to a document that was replaced: ignored.
    pub min_job: u64,
}

impl Feedback {
    /// Takes in a batch of reports.
    pub fn absorb(&mut self, ctx: &egui::Context, reports: Vec<Report>) {
        for r in reports {
            if r.revision() < self.min_job {
                continue;
            }
            match r {
                Report::Sizes { sizes, .. } => match sizes {
                    Ok(s) => {
                        self.sizes = Some(s);
                        self.sizes_error = None;
                    }
                    Err(e) => {
                        self.sizes = None;
                        self.sizes_error = Some(e);
                    }
                },
                Report::Node {
                    revision,
                    node,
                    result,
                } => {
                    let entry = self.nodes.entry(node).or_default();
                    entry.progress = None;
                    entry.revision = revision;
                    self.generation += 1;
                    match result {
                        Ok(res) => {
                            entry.error = None;
                            for (n, s) in &res.seconds {
                                if *n == node {
                                    entry.seconds = Some(*s);
                                }
                            }
                            // A rendered thumbnail stays until the new value's is drawn
                            // (`thumbs.rs`), so an edit does not flash the node's text.
                            let keep =
                                crate::thumbs::is_rendered(&res.value) && entry.thumb.is_some();
                            if !keep {
                                entry.thumb = res.thumb.as_ref().map(|t| texture(ctx, node, t));
                            }
                            entry.value = Some(res.value);
                            for (n, s) in res.seconds {
                                if n != node {
                                    self.nodes.entry(n).or_default().seconds = Some(s);
                                }
                            }
                        }
                        Err(e) => {
                            entry.error = Some(e);
                            entry.thumb = None;
                            entry.value = None;
                        }
                    }
                }
                Report::Progress {
                    node, done, total, ..
                } => {
                    self.nodes.entry(node).or_default().progress = Some((done, total));
                }
                Report::Finished {
                    revision,
                    cancelled,
                } => {
                    if !cancelled {
                        self.finished_revision = Some(revision);
                    }
                    for n in self.nodes.values_mut() {
                        n.progress = None;
                    }
                }
            }
        }
    }

    /// Forgets everything (the document was replaced); reports of jobs before `min_job` are
    /// ignored from now on.
    pub fn clear(&mut self, min_job: u64) {
        *self = Feedback {
            min_job,
            ..Feedback::default()
        };
    }

    /// Forgets nodes that no longer exist.
    pub fn retain(&mut self, keep: impl Fn(&NodeId) -> bool) {
        self.nodes.retain(|k, _| keep(k));
    }

    pub fn node(&self, id: NodeId) -> Option<&NodeFeedback> {
        self.nodes.get(&id)
    }
}

/// A thumbnail as an egui texture (one per node: a new picture replaces the old).
pub(crate) fn texture(ctx: &egui::Context, node: NodeId, img: &Rgba) -> TextureHandle {
    let image = egui::ColorImage::from_rgba_unmultiplied(
        [img.width as usize, img.height as usize],
        &img.pixels,
    );
    ctx.load_texture(format!("thumb-{}", node.0), image, TextureOptions::NEAREST)
}

/// Green, yellow or red for a time in seconds.
pub fn time_colour(seconds: f64) -> Color32 {
    if seconds < 0.005 {
        Color32::from_rgb(110, 200, 110)
    } else if seconds < 0.05 {
        Color32::from_rgb(220, 200, 90)
    } else {
        Color32::from_rgb(235, 110, 90)
    }
}

/// Green, yellow or red for a node's packed bytes.
pub fn bytes_colour(packed: i64) -> Color32 {
    if packed <= 8 {
        Color32::from_rgb(110, 200, 110)
    } else if packed <= 32 {
        Color32::from_rgb(220, 200, 90)
    } else {
        Color32::from_rgb(235, 110, 90)
    }
}

/// "1.2 ms", "340 µs", "2.1 s".
pub fn format_seconds(s: f64) -> String {
    if s >= 1.0 {
        format!("{s:.1} s")
    } else if s >= 0.001 {
        format!("{:.1} ms", s * 1e3)
    } else {
        format!("{:.0} µs", s * 1e6)
    }
}
