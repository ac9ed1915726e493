//! Reading a project takes at most `READ_BYTES_PER_FILE_BYTE` times the file's size in memory,
//! on the worst files the format allows: the read limit (`MAX_FILE_BYTES`) is derived from that,
//! so every accepted file is read within `READ_BUDGET_BYTES`. Measured with a counting allocator
//! (this test binary's global allocator), peak bytes held while `from_str` runs.

#![allow(clippy::unwrap_used, clippy::print_stderr)] // reason: test code; the ratios are printed for the record

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use grotto_graph::project::{self, READ_BYTES_PER_FILE_BYTE};

struct Counting;

static HELD: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

#[allow(unsafe_code)] // reason: a global allocator is an unsafe trait; this one only counts
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let held = HELD.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
        PEAK.fetch_max(held, Ordering::Relaxed);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        HELD.fetch_sub(layout.size(), Ordering::Relaxed);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if new_size > layout.size() {
            let held = HELD.fetch_add(new_size - layout.size(), Ordering::Relaxed) + new_size
                - layout.size();
            PEAK.fetch_max(held, Ordering::Relaxed);
        } else {
            HELD.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
        }
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Peak bytes held above what was held before, while reading `text`, per byte of `text`.
fn ratio(text: &str) -> f64 {
    let before = HELD.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    let loaded = project::from_str(text, "memory.json");
    let peak = PEAK.load(Ordering::Relaxed) - before;
    assert!(loaded.is_ok(), "{:?}", loaded.err());
    drop(loaded);
    peak as f64 / text.len() as f64
}

fn file(nodes: &str, links: &str) -> String {
    format!(
        "{{\"format\":\"grotto-project\",\"version\":1,\"nodes\":[{nodes}],\"links\":[{links}],\"outputs\":[]}}"
    )
}

/// The files that cost the most memory per byte: every structure at its tersest.
fn worst_cases(n: usize) -> Vec<(&'static str, String)> {
    let ids = |f: &dyn Fn(usize) -> String| (1..=n).map(f).collect::<Vec<_>>().join(",");
    vec![
        (
            "tiny nodes",
            file(&ids(&|i| format!("{{\"id\":{i},\"op\":\"x\"}}")), ""),
        ),
        (
            "known operators with positions and sizes",
            file(
                &ids(&|i| format!("{{\"id\":{i},\"op\":\"perlin\",\"pos\":[0,0],\"size\":[1]}}")),
                "",
            ),
        ),
        (
            "nodes with one-letter unknown parameters",
            file(
                &ids(&|i| {
                    format!("{{\"id\":{i},\"op\":\"x\",\"params\":{{\"a\":0,\"b\":0,\"c\":0}}}}")
                }),
                "",
            ),
        ),
        (
            "nodes with one empty-named parameter",
            file(
                &ids(&|i| format!("{{\"id\":{i},\"op\":\"\",\"params\":{{\"\":0}}}}")),
                "",
            ),
        ),
        (
            "a parameter kept verbatim: a list of empty lists",
            file(
                &format!(
                    "{{\"id\":1,\"op\":\"x\",\"params\":{{\"a\":[{}]}}}}",
                    vec!["[]"; n * 4].join(",")
                ),
                "",
            ),
        ),
        (
            "a parameter kept verbatim: a list of zeros",
            file(
                &format!(
                    "{{\"id\":1,\"op\":\"x\",\"params\":{{\"a\":[{}]}}}}",
                    vec!["0"; n * 6].join(",")
                ),
                "",
            ),
        ),
        (
            "a parameter kept verbatim: an object of one-letter keys",
            file(
                &format!(
                    "{{\"id\":1,\"op\":\"x\",\"params\":{{\"a\":{{{}}}}}}}",
                    (0..n * 2)
                        .map(|i| format!("\"{}\":0", i))
                        .collect::<Vec<_>>()
                        .join(",")
                ),
                "",
            ),
        ),
        (
            "a chain of links",
            file(
                &ids(&|i| format!("{{\"id\":{i},\"op\":\"invert\"}}")),
                &(1..n)
                    .map(|i| format!("{{\"from\":{i},\"to\":{},\"input\":\"in\"}}", i + 1))
                    .collect::<Vec<_>>()
                    .join(","),
            ),
        ),
    ]
}

/// A file as the editor saves it: a chain of operators with positions and parameters.
fn saved_chain(n: usize) -> String {
    use grotto_graph::{Graph, Node, Output};
    let mut g = Graph::new();
    let mut last = g.add(Node::new("perlin").with("octaves", 5.0));
    for i in 0..n {
        let node = g.add(
            Node::new("remap")
                .with("in_min", 0.25)
                .at(i as f32 * 220.0, 40.0),
        );
        g.connect(last, node, 0);
        last = node;
    }
    g.outputs.push(Output {
        name: "out".into(),
        node: last,
    });
    project::to_string(&g)
}

#[test]
fn reading_takes_at_most_the_stated_bytes_per_file_byte() {
    let mut worst = 0.0f64;
    let mut cases = worst_cases(20_000);
    cases.push(("a saved chain", saved_chain(20_000)));
    for (what, text) in cases {
        let r = ratio(&text);
        eprintln!(
            "{what}: {} bytes, {r:.1} bytes of memory per byte",
            text.len()
        );
        assert!(
            r <= READ_BYTES_PER_FILE_BYTE as f64,
            "{what}: {r:.1} bytes per byte, over the stated {READ_BYTES_PER_FILE_BYTE}"
        );
        worst = worst.max(r);
    }
    // The bound is a measurement, not a guess: it is within a factor of two of the worst case.
    assert!(
        worst > READ_BYTES_PER_FILE_BYTE as f64 / 2.0,
        "the worst case is {worst:.1}: lower READ_BYTES_PER_FILE_BYTE to raise the read limit"
    );
}

#[test]
fn a_file_over_the_limit_is_refused_before_it_is_read() {
    let dir = std::env::temp_dir().join(format!("grotto-too-large-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("huge.json");
    let f = std::fs::File::create(&path).unwrap();
    // A sparse file: its length is over the limit, its blocks are not written.
    f.set_len(project::MAX_FILE_BYTES + 1).unwrap();
    let before = HELD.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    let e = project::load(&path).unwrap_err();
    assert!(
        PEAK.load(Ordering::Relaxed) - before < 1 << 20,
        "nothing was read"
    );
    assert!(matches!(e, project::ProjectError::TooLarge { .. }), "{e}");
    let text = e.to_string();
    let limit = format!("{} MiB", project::MAX_FILE_BYTES >> 20);
    assert!(
        text.contains("huge.json") && text.contains(&limit),
        "{text}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
