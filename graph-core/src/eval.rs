//! The cached evaluator: any node, at a preview resolution, through the runtime.
//!
//! To evaluate a node, the evaluator compiles the subgraph that feeds it (with every size scaled to
//! the preview resolution) and runs that bytecode on the runtime — the same code the command line
//! and the intro run, so a preview is what the intro computes. An [`grotto_runtime::Observer`]
//! substitutes cached results: each instruction's key hashes its operator, its parameter bytes
//! exactly as encoded (so quantisation is part of the key), the size register, and the keys of its
//! inputs. Changing one parameter changes the key of that node and of everything downstream, and
//! nothing else: only they are recomputed. Keys are 128-bit (two independent 64-bit FNV-1a hashes),
//! so a collision is not a practical concern.
//!
//! The thread count never changes a result (the runtime guarantees it), so the cache is shared
//! by evaluations at any thread count.

use std::collections::HashMap;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use grotto_runtime::{Executor, Instr, Observer, Value};

use crate::check::GraphError;
use crate::compile::{CompileOptions, Compiled, compile_with};
use crate::model::{Graph, NodeId};

/// A cache key: two independent FNV-1a hashes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Key(pub u64, pub u64);

impl Key {
    fn of(parts: &[&[u8]]) -> Key {
        let mut a: u64 = 0xcbf2_9ce4_8422_2325;
        let mut b: u64 = 0x8422_2325_cbf2_9ce4;
        for part in parts {
            for &byte in part.iter().chain(&(part.len() as u32).to_le_bytes()) {
                a = (a ^ u64::from(byte)).wrapping_mul(0x0000_0100_0000_01b3);
                b = (b ^ u64::from(byte))
                    .wrapping_mul(0x0000_0100_0000_01b3)
                    .rotate_left(5);
            }
        }
        Key(a, b)
    }

    fn bytes(&self) -> [u8; 16] {
        let mut out = [0; 16];
        out[..8].copy_from_slice(&self.0.to_le_bytes());
        out[8..].copy_from_slice(&self.1.to_le_bytes());
        out
    }
}

/// Counters, for tests and the editor's statistics.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CacheStats {
    /// Operators whose result came from the cache.
    pub hits: u64,
    /// Operators that ran.
    pub computed: u64,
    /// Entries dropped to stay within the memory budget.
    pub evicted: u64,
}

/// Why an evaluation produced nothing.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EvalError {
    #[error(transparent)]
    Graph(#[from] GraphError),
    #[error("evaluation was cancelled")]
    Cancelled,
    /// The runtime stopped (out of memory, a mesh over the triangle limit); the byte offset is
    /// mapped to the node.
    #[error("node {node}: {}", source.kind)]
    Runtime {
        node: NodeId,
        #[source]
        source: grotto_runtime::ExecError,
    },
    /// The program ran but produced no value (a bug: the compiler emits one output).
    #[error("node {node}: the evaluation produced no value")]
    NoOutput { node: NodeId },
}

struct Entry {
    value: Arc<Value>,
    last_used: u64,
}

/// A result and what it cost.
#[derive(Clone, Debug)]
pub struct Evaluation {
    pub value: Arc<Value>,
    /// Per node of the evaluated subgraph: seconds spent computing it in this evaluation (0 for
    /// cached ones).
    pub seconds: Vec<(NodeId, f64)>,
}

/// Evaluates nodes of graphs, reusing results whose inputs and parameters are unchanged.
pub struct Evaluator {
    cache: HashMap<Key, Entry>,
    budget_bytes: usize,
    used_bytes: usize,
    clock: u64,
    stats: CacheStats,
    threads: usize,
}

impl std::fmt::Debug for Evaluator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Evaluator")
            .field("entries", &self.cache.len())
            .field("used_bytes", &self.used_bytes)
            .field("stats", &self.stats)
            .finish()
    }
}

impl Default for Evaluator {
    fn default() -> Self {
        Self::new(1 << 30, 1)
    }
}

impl Evaluator {
    /// An evaluator that keeps at most `budget_bytes` of cached results and runs on `threads`.
    pub fn new(budget_bytes: usize, threads: usize) -> Self {
        Evaluator {
            cache: HashMap::new(),
            budget_bytes,
            used_bytes: 0,
            clock: 0,
            stats: CacheStats::default(),
            threads: threads.max(1),
        }
    }

    pub fn stats(&self) -> CacheStats {
        self.stats
    }

    pub fn reset_stats(&mut self) {
        self.stats = CacheStats::default();
    }

    pub fn clear(&mut self) {
        self.cache.clear();
        self.used_bytes = 0;
    }

    /// Evaluates `node` with its generators at most `preview_max` samples per axis (`None` =
    /// the sizes in the graph). `progress(done, total)` is called after each instruction; setting
    /// `cancel` stops early with [`EvalError::Cancelled`].
    pub fn evaluate(
        &mut self,
        graph: &Graph,
        node: NodeId,
        preview_max: Option<u32>,
        cancel: Option<&AtomicBool>,
        progress: &mut dyn FnMut(usize, usize),
    ) -> Result<Evaluation, EvalError> {
        let options = CompileOptions {
            roots: Some(vec![node]),
            preview_max,
            ..CompileOptions::default()
        };
        let compiled = compile_with(graph, &options)?;
        let keys = instruction_keys(&compiled);
        self.clock += 1;
        // The node itself is cached: nothing to run.
        if let Some(root) = keys.iter().rev().flatten().next()
            && let Some(e) = self.cache.get_mut(root)
        {
            e.last_used = self.clock;
            self.stats.hits += 1;
            return Ok(Evaluation {
                value: e.value.clone(),
                seconds: Vec::new(),
            });
        }
        let mut observer = CacheObserver {
            evaluator: self,
            keys: &keys,
            progress,
            timings: Vec::new(),
            started: None,
        };
        let outputs = Executor::with_threads(observer.evaluator.threads)
            .run_observed(&compiled.program, &mut observer, cancel)
            .map_err(|e| match e.kind {
                grotto_runtime::ExecErrorKind::Cancelled => EvalError::Cancelled,
                _ => EvalError::Runtime {
                    node: compiled.node_at(e.offset).unwrap_or(node),
                    source: e,
                },
            })?;
        let timings = std::mem::take(&mut observer.timings);
        let value = outputs
            .into_iter()
            .next()
            .map(Arc::new)
            .ok_or(EvalError::NoOutput { node })?;
        let mut seconds: Vec<(NodeId, f64)> = Vec::new();
        for (index, s) in timings {
            let id = op_node(&compiled, index).unwrap_or(node);
            match seconds.iter_mut().find(|(n, _)| *n == id) {
                Some(e) => e.1 += s,
                None => seconds.push((id, s)),
            }
        }
        self.evict();
        Ok(Evaluation { value, seconds })
    }

    fn evict(&mut self) {
        while self.used_bytes > self.budget_bytes {
            let Some((&key, _)) = self.cache.iter().min_by_key(|(k, e)| (e.last_used, **k)) else {
                break;
            };
            if let Some(e) = self.cache.remove(&key) {
                self.used_bytes -= e.value.bytes();
                self.stats.evicted += 1;
            }
        }
    }
}

/// The node an operator instruction belongs to.
fn op_node(compiled: &Compiled, index: usize) -> Option<NodeId> {
    let offset = *compiled.program.program().offsets.get(index)?;
    compiled.node_at(offset)
}

/// The cache key of every operator instruction (`None` for control instructions).
fn instruction_keys(compiled: &Compiled) -> Vec<Option<Key>> {
    let p = compiled.program.program();
    let mut stack: Vec<Key> = Vec::new();
    let mut slots: Vec<Option<Key>> = vec![None; 256];
    let mut size = [0u8; 13];
    let mut keys = Vec::with_capacity(p.instrs.len());
    for (i, instr) in p.instrs.iter().enumerate() {
        let start = p.offsets[i] as usize;
        let end = p
            .offsets
            .get(i + 1)
            .map_or(compiled.bytes.len(), |o| *o as usize);
        let encoded = compiled.bytes.get(start..end).unwrap_or(&[]);
        let mut key = None;
        match *instr {
            Instr::Size { dims, size: s } => {
                size[0] = dims;
                for (k, v) in s.iter().enumerate() {
                    size[1 + 4 * k..5 + 4 * k].copy_from_slice(&v.to_le_bytes());
                }
            }
            Instr::Store(s) => slots[usize::from(s)] = stack.last().copied(),
            Instr::Load(s) => stack.extend(slots[usize::from(s)]),
            Instr::Take(s) => stack.extend(slots[usize::from(s)].take()),
            Instr::Output => {
                stack.pop();
            }
            Instr::Op { present, .. } => {
                let Some(def) = instr.op_def() else { continue };
                let (_, count) = def.present_inputs(present);
                let inputs = stack.split_off(stack.len().saturating_sub(count));
                let input_bytes: Vec<u8> = inputs.iter().flat_map(Key::bytes).collect();
                let size_part: &[u8] = if def.sized { &size } else { &[] };
                let k = Key::of(&[encoded, size_part, &input_bytes]);
                stack.push(k);
                key = Some(k);
            }
        }
        keys.push(key);
    }
    keys
}

struct CacheObserver<'a> {
    evaluator: &'a mut Evaluator,
    keys: &'a [Option<Key>],
    progress: &'a mut dyn FnMut(usize, usize),
    timings: Vec<(usize, f64)>,
    started: Option<(usize, std::time::Instant)>,
}

impl Observer for CacheObserver<'_> {
    fn cached(&mut self, index: usize) -> Option<Arc<Value>> {
        let key = self.keys.get(index).copied().flatten()?;
        let clock = self.evaluator.clock;
        match self.evaluator.cache.get_mut(&key) {
            Some(e) => {
                e.last_used = clock;
                self.evaluator.stats.hits += 1;
                Some(e.value.clone())
            }
            None => {
                self.started = Some((index, std::time::Instant::now()));
                None
            }
        }
    }

    fn produced(&mut self, index: usize, value: &Arc<Value>) {
        if let Some((i, t)) = self.started.take()
            && i == index
        {
            self.timings.push((index, t.elapsed().as_secs_f64()));
            self.evaluator.stats.computed += 1;
        }
        let Some(key) = self.keys.get(index).copied().flatten() else {
            return;
        };
        let clock = self.evaluator.clock;
        if let std::collections::hash_map::Entry::Vacant(v) = self.evaluator.cache.entry(key) {
            self.evaluator.used_bytes += value.bytes();
            v.insert(Entry {
                value: value.clone(),
                last_used: clock,
            });
        }
    }

    fn progress(&mut self, done: usize, total: usize) {
        (self.progress)(done, total);
    }
}
