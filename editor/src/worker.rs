//! Evaluation off the UI thread.
//!
//! The UI sends an immutable snapshot of the graph (an `Arc<Graph>`) with its revision; a worker
//! thread compiles the size map, then evaluates every node through graph-core's cached
//! [`Evaluator`] (the viewed node first), and streams results back over a channel. A newer
//! snapshot cancels the one in flight through the evaluator's cancel flag, so stale work stops
//! within one instruction. The UI never waits: it drains whatever has arrived each frame.
//!
//! Thumbnails are made on the worker (the runtime's `to_rgba8`, then a nearest-neighbour
//! reduction), so the UI thread only uploads small textures.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use grotto_graph::{EvalError, Evaluator, Graph, NodeId, SizeMap, compile, size_map};
use grotto_runtime::Value;

/// Thumbnails are at most this many pixels on a side.
pub const THUMB_PX: u32 = 96;
/// Generators run at most this many samples per axis in the editor.
pub const PREVIEW_MAX: u32 = 512;

/// What to evaluate.
#[derive(Debug)]
pub struct Job {
    pub revision: u64,
    pub graph: Arc<Graph>,
    /// Evaluated first (the node in the viewer).
    pub focus: Option<NodeId>,
    pub cancel: Arc<AtomicBool>,
}

/// An 8-bit RGBA picture.
#[derive(Clone, Debug, PartialEq)]
pub struct Rgba {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<u8>,
}

/// What the worker reports.
#[derive(Debug)]
pub enum Report {
    /// The size map of the graph's outputs (or why it does not compile).
    Sizes {
        revision: u64,
        sizes: Result<SizeMap, String>,
    },
    /// One node's result.
    Node {
        revision: u64,
        node: NodeId,
        result: Result<NodeResult, String>,
    },
    /// Progress of the node being computed.
    Progress {
        revision: u64,
        node: NodeId,
        done: usize,
        total: usize,
    },
    /// Everything of this revision is done (or it was cancelled).
    Finished { revision: u64, cancelled: bool },
}

impl Report {
    /// The job this report belongs to.
    pub fn revision(&self) -> u64 {
        match self {
            Report::Sizes { revision, .. }
            | Report::Node { revision, .. }
            | Report::Progress { revision, .. }
            | Report::Finished { revision, .. } => *revision,
        }
    }
}

/// One node's evaluated result.
#[derive(Debug)]
pub struct NodeResult {
    pub value: Arc<Value>,
    pub thumb: Option<Rgba>,
    /// Seconds per node computed in this evaluation (cached ones are absent).
    pub seconds: Vec<(NodeId, f64)>,
}

/// The worker thread and its channels.
#[derive(Debug)]
pub struct Worker {
    jobs: Option<Sender<Job>>,
    reports: Receiver<Report>,
    current: Option<Arc<AtomicBool>>,
    /// Jobs sent but not finished.
    pending: Arc<AtomicUsize>,
    thread: Option<JoinHandle<()>>,
    /// Set when the thread could not be started: evaluation then runs on the calling thread.
    inline: Option<Mutex<InlineWorker>>,
}

#[derive(Debug)]
struct InlineWorker {
    evaluator: Evaluator,
    out: Sender<Report>,
}

impl Worker {
    pub fn start() -> Self {
        let (job_tx, job_rx) = channel::<Job>();
        let (report_tx, report_rx) = channel::<Report>();
        let pending = Arc::new(AtomicUsize::new(0));
        let pending_worker = pending.clone();
        let out = report_tx.clone();
        let spawned = std::thread::Builder::new()
            .name("grotto-eval".into())
            .spawn(move || run(job_rx, report_tx, pending_worker));
        match spawned {
            Ok(thread) => Worker {
                jobs: Some(job_tx),
                reports: report_rx,
                current: None,
                pending,
                thread: Some(thread),
                inline: None,
            },
            Err(_) => Worker {
                jobs: None,
                reports: report_rx,
                current: None,
                pending,
                thread: None,
                inline: Some(Mutex::new(InlineWorker {
                    evaluator: evaluator(),
                    out,
                })),
            },
        }
    }

    /// Sends a snapshot, cancelling the one in flight.
    pub fn submit(&mut self, revision: u64, graph: Arc<Graph>, focus: Option<NodeId>) {
        if let Some(old) = self.current.take() {
            old.store(true, Ordering::Relaxed);
        }
        let cancel = Arc::new(AtomicBool::new(false));
        self.current = Some(cancel.clone());
        let job = Job {
            revision,
            graph,
            focus,
            cancel,
        };
        self.pending.fetch_add(1, Ordering::SeqCst);
        if let Some(tx) = &self.jobs {
            if let Err(err) = tx.send(job) {
                // The thread is gone (it never panics on user data; this is a last resort).
                self.pending.fetch_sub(1, Ordering::SeqCst);
                drop(err);
            }
        } else if let Some(inline) = &self.inline
            && let Ok(mut w) = inline.lock()
        {
            let w = &mut *w;
            evaluate_job(&mut w.evaluator, &job, &w.out);
            self.pending.fetch_sub(1, Ordering::SeqCst);
        }
    }

    /// Reports that have arrived, without waiting.
    pub fn drain(&self) -> Vec<Report> {
        let mut out = Vec::new();
        while let Ok(r) = self.reports.try_recv() {
            out.push(r);
        }
        out
    }

    /// Whether jobs are still being evaluated.
    pub fn busy(&self) -> bool {
        self.pending.load(Ordering::SeqCst) > 0
    }

    /// Blocks until every job sent so far has finished (tests and benchmarks only; the UI never
    /// calls this).
    pub fn wait_idle(&self, timeout: std::time::Duration) -> bool {
        let start = std::time::Instant::now();
        while self.busy() {
            if start.elapsed() > timeout {
                return false;
            }
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
        true
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        if let Some(c) = &self.current {
            c.store(true, Ordering::Relaxed);
        }
        self.jobs = None;
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn evaluator() -> Evaluator {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get().clamp(1, 8));
    Evaluator::new(768 << 20, threads)
}

fn run(jobs: Receiver<Job>, out: Sender<Report>, pending: Arc<AtomicUsize>) {
    let mut evaluator = evaluator();
    while let Ok(mut job) = jobs.recv() {
        // Skip to the newest snapshot: the older ones are stale.
        while let Ok(newer) = jobs.try_recv() {
            let _ = out.send(Report::Finished {
                revision: job.revision,
                cancelled: true,
            });
            pending.fetch_sub(1, Ordering::SeqCst);
            job = newer;
        }
        evaluate_job(&mut evaluator, &job, &out);
        pending.fetch_sub(1, Ordering::SeqCst);
    }
}

/// Evaluates one snapshot: size map, then the focus node, then every other node.
fn evaluate_job(evaluator: &mut Evaluator, job: &Job, out: &Sender<Report>) {
    let revision = job.revision;
    let graph = &*job.graph;
    let cancelled = || job.cancel.load(Ordering::Relaxed);
    let sizes = match compile(graph) {
        Ok(c) => Ok(size_map(&c)),
        Err(e) => Err(e.describe(graph)),
    };
    let _ = out.send(Report::Sizes { revision, sizes });
    let order = job
        .focus
        .filter(|f| graph.nodes.contains_key(f))
        .into_iter()
        .chain(
            graph
                .nodes
                .keys()
                .copied()
                .filter(|n| Some(*n) != job.focus),
        );
    for node in order {
        if cancelled() {
            let _ = out.send(Report::Finished {
                revision,
                cancelled: true,
            });
            return;
        }
        let mut last_sent = std::time::Instant::now();
        let mut progress = |done: usize, total: usize| {
            if last_sent.elapsed().as_millis() >= 50 {
                last_sent = std::time::Instant::now();
                let _ = out.send(Report::Progress {
                    revision,
                    node,
                    done,
                    total,
                });
            }
        };
        let result = evaluator.evaluate(
            graph,
            node,
            Some(PREVIEW_MAX),
            Some(&job.cancel),
            &mut progress,
        );
        let result = match result {
            Ok(e) => Ok(NodeResult {
                thumb: thumbnail(&e.value),
                value: e.value,
                seconds: e.seconds,
            }),
            Err(EvalError::Cancelled) => {
                let _ = out.send(Report::Finished {
                    revision,
                    cancelled: true,
                });
                return;
            }
            Err(e) => Err(e.to_string()),
        };
        let _ = out.send(Report::Node {
            revision,
            node,
            result,
        });
    }
    let _ = out.send(Report::Finished {
        revision,
        cancelled: false,
    });
}

/// A small picture of a value (`None` for meshes): 3D fields show their middle slice, everything
/// else the runtime's preview picture.
pub fn thumbnail(value: &Value) -> Option<Rgba> {
    if let Value::Field(f) = value
        && f.shape().dims == 3
    {
        let middle = f.shape().depth() / 2;
        let p = crate::viewer2d::picture(value, crate::viewer2d::Channel::Rgb, middle)?;
        return Some(reduce(
            &Rgba {
                width: p.width as u32,
                height: p.height as u32,
                pixels: p.rgba,
            },
            THUMB_PX,
        ));
    }
    let (w, h, px) = grotto_runtime::preview::to_rgba8(value)?;
    Some(reduce(
        &Rgba {
            width: w,
            height: h,
            pixels: px,
        },
        THUMB_PX,
    ))
}

/// Nearest-neighbour reduction so that no side exceeds `max` (aspect kept).
pub fn reduce(img: &Rgba, max: u32) -> Rgba {
    let scale = (img.width.max(img.height) as f32 / max as f32).max(1.0);
    let w = ((img.width as f32 / scale).round() as u32).max(1);
    let h = ((img.height as f32 / scale).round() as u32).max(1);
    let mut pixels = Vec::with_capacity((w * h * 4) as usize);
    for y in 0..h {
        let sy = ((y as f32 + 0.5) * scale) as u32;
        let sy = sy.min(img.height.saturating_sub(1));
        for x in 0..w {
            let sx = (((x as f32 + 0.5) * scale) as u32).min(img.width.saturating_sub(1));
            let i = ((sy * img.width + sx) * 4) as usize;
            pixels.extend_from_slice(img.pixels.get(i..i + 4).unwrap_or(&[0, 0, 0, 255]));
        }
    }
    Rgba {
        width: w,
        height: h,
        pixels,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::document::Document;

    #[test]
    fn worker_evaluates_every_node_of_the_starter() {
        let doc = Document::starter();
        let mut w = Worker::start();
        w.submit(1, Arc::new(doc.graph.clone()), None);
        assert!(w.wait_idle(std::time::Duration::from_secs(60)));
        let reports = w.drain();
        let nodes = reports
            .iter()
            .filter(|r| matches!(r, Report::Node { result: Ok(_), .. }))
            .count();
        assert_eq!(nodes, doc.graph.nodes.len());
        assert!(reports.iter().any(|r| matches!(
            r,
            Report::Finished {
                cancelled: false,
                ..
            }
        )));
    }

    #[test]
    fn reduce_keeps_aspect() {
        let img = Rgba {
            width: 256,
            height: 32,
            pixels: vec![7; 256 * 32 * 4],
        };
        let r = reduce(&img, 64);
        assert_eq!((r.width, r.height), (64, 8));
        assert!(r.pixels.iter().all(|p| *p == 7));
    }
}
