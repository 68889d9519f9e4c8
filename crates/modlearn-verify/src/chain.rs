//! The random-order chain (SPEC section 12) and the adversary's graph, at
//! turn boundaries.
//!
//! Inside a turn the state is (shape, acted set), plus, for per-module
//! tables, which module stands on which cell (`labels`: nibble `j` is the id
//! on the shape's cell `j`). The next actor is uniform among the cells not yet
//! acted. From every state at a turn boundary the turn is propagated layer by
//! layer (the acted set grows by one each action), which gives in one pass the
//! distribution over the next turn's boundary states, the expected change of
//! `Σ x`, and for every next state the smallest change of `Σ x` any turn order
//! reaches it with (the adversary's edge).

use crate::VerifyError;
use crate::layer::{Entry, Layer};
use crate::physics::{Physics, ShapeId, nibble};
use rayon::prelude::*;
use rustc_hash::FxHashMap;
use std::sync::Mutex;

/// A state inside a turn, packed: shape (bits 0–31), acted set (32–47), labels (48–111).
#[inline]
pub(crate) fn pack(shape: ShapeId, acted: u32, labels: u64) -> u128 {
    shape as u128 | (acted as u128) << 32 | (labels as u128) << 48
}

#[inline]
pub(crate) fn unpack(key: u128) -> (ShapeId, u32, u64) {
    (key as u32, (key >> 32) as u32 & 0xFFFF, (key >> 48) as u64)
}

/// The turn-boundary graph of the random-order chain.
pub(crate) struct TurnGraph {
    /// Boundary states (acted set empty), packed as by [`pack`].
    pub keys: Vec<u128>,
    /// Per state: the expected change of `Σ x` over one random-order turn.
    pub expected: Vec<f64>,
    /// CSR: the edges of state `b` are `start[b]..start[b + 1]`.
    pub start: Vec<u32>,
    /// Edge targets.
    pub target: Vec<u32>,
    /// Edge probabilities under random order.
    pub prob: Vec<f64>,
    /// The smallest change of `Σ x` over a turn from the edge's source to its target.
    pub min_dsum: Vec<i32>,
    /// The start states (equally likely).
    pub starts: Vec<u32>,
    /// Distinct (shape, acted set[, labels]) states met, turn boundaries included.
    pub intra_states: usize,
}

impl TurnGraph {
    pub fn len(&self) -> usize {
        self.keys.len()
    }

    pub fn edges(&self, b: usize) -> std::ops::Range<usize> {
        self.start[b] as usize..self.start[b + 1] as usize
    }
}

/// How far an exploration has got, for progress bars.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    /// Which part of the analysis.
    pub stage: &'static str,
    /// Items done.
    pub done: u64,
    /// Items known so far (grows while exploring).
    pub known: u64,
    /// States met so far.
    pub states: u64,
}

/// Explores every turn-boundary state reachable from `starts` (each given
/// as (shape, labels)), breadth first, the turns of each chunk of states in
/// parallel on the current rayon pool (see [`turns_of`]); the graph is the
/// same at any thread count. `labeled`: per-module tables, the labels are
/// module ids.
pub(crate) fn explore(
    physics: &mut Physics<'_>,
    n: usize,
    starts: &[(ShapeId, u64)],
    labeled: bool,
    max_states: usize,
    progress: &mut dyn FnMut(Progress),
) -> Result<TurnGraph, VerifyError> {
    let mut boundary: FxHashMap<u128, u32> = FxHashMap::default();
    let mut g = TurnGraph {
        keys: Vec::new(),
        expected: Vec::new(),
        start: vec![0],
        target: Vec::new(),
        prob: Vec::new(),
        min_dsum: Vec::new(),
        starts: Vec::new(),
        intra_states: 0,
    };
    if starts.len() > max_states {
        return Err(VerifyError::TooManyStates { limit: max_states, reached: starts.len() });
    }
    for &(s, labels) in starts {
        let key = pack(s, 0, labels);
        let next = g.keys.len() as u32;
        let id = *boundary.entry(key).or_insert(next);
        if id == next {
            g.keys.push(key);
        }
        g.starts.push(id);
    }
    let threads = rayon::current_num_threads();
    // One scratch per worker thread, kept across chunks (its buffers keep their capacity).
    let scratches: Vec<Mutex<TurnScratch>> = (0..threads).map(|_| Mutex::new(TurnScratch::new(n))).collect();
    let mut visited: u64 = 0;
    let mut b = 0;
    while b < g.keys.len() {
        progress(Progress { stage: "exploring", done: b as u64, known: g.keys.len() as u64, states: visited });
        // A fixed chunk (not one per thread), so that what is expanded when,
        // and so every number, does not depend on the thread count.
        let chunk = b..g.keys.len().min(b + CHUNK);
        let turns = turns_of(physics, labeled, &g.keys[chunk.clone()], &scratches)?;
        for (expected, count, turn_ends) in turns {
            visited += count;
            for &(key2, p, m) in &turn_ends {
                let fresh = g.keys.len() as u32;
                let target = *boundary.entry(key2).or_insert(fresh);
                if target == fresh {
                    g.keys.push(key2);
                    if g.keys.len() > max_states {
                        return Err(VerifyError::TooManyStates { limit: max_states, reached: g.keys.len() });
                    }
                }
                g.target.push(target);
                g.prob.push(p);
                g.min_dsum.push(m);
            }
            g.start.push(g.target.len() as u32);
            g.expected.push(expected);
        }
        b = chunk.end;
    }
    g.intra_states = visited as usize;
    progress(Progress { stage: "exploring", done: b as u64, known: g.keys.len() as u64, states: visited });
    Ok(g)
}

/// Turn-boundary states whose turns are computed in one parallel pass.
const CHUNK: usize = 2048;

/// One turn's result: the expected Σx change, the states visited, the end states.
type TurnResult = (f64, u64, Vec<(u128, f64, i32)>);

/// The turns from the boundary states `keys`, in parallel over the shapes
/// expanded so far: a turn that meets a shape not yet expanded names the
/// shapes it lacks and is run again after they are (in order, so that shape
/// ids do not depend on the threads).
fn turns_of(
    physics: &mut Physics<'_>,
    labeled: bool,
    keys: &[u128],
    scratches: &[Mutex<TurnScratch>],
) -> Result<Vec<TurnResult>, VerifyError> {
    let mut results: Vec<Option<TurnResult>> = vec![None; keys.len()];
    let mut turns: Vec<PendingTurn> = keys
        .iter()
        .map(|&key| {
            let (shape, _, labels) = unpack(key);
            PendingTurn::start(shape, labels)
        })
        .collect();
    let per_task = keys.len().div_ceil(scratches.len() * 8).max(1);
    loop {
        let view: &Physics<'_> = physics;
        let mut waiting: Vec<(usize, &mut PendingTurn)> =
            turns.iter_mut().enumerate().filter(|(i, _)| results[*i].is_none()).collect();
        let outs: Vec<Result<TurnResult, Vec<ShapeId>>> = waiting
            .par_chunks_mut(per_task)
            .flat_map_iter(|part| {
                let worker = rayon::current_thread_index().unwrap_or(0) % scratches.len();
                let mut scratch = scratches[worker].lock().expect("a scratch is never poisoned");
                let mut ends = Vec::new();
                part.iter_mut()
                    .map(|(_, turn)| {
                        let run = if labeled {
                            scratch.labeled(view, turn, &mut ends)
                        } else {
                            scratch.shared(view, turn, &mut ends)
                        };
                        run.map(|(expected, count)| (expected, count, ends.clone()))
                    })
                    .collect::<Vec<_>>()
            })
            .collect();
        let pending: Vec<usize> = waiting.iter().map(|(i, _)| *i).collect();
        let mut missing: Vec<ShapeId> = Vec::new();
        for (&i, out) in pending.iter().zip(outs) {
            match out {
                Ok(r) => results[i] = Some(r),
                Err(lacking) => missing.extend(lacking),
            }
        }
        if missing.is_empty() {
            break;
        }
        missing.sort_unstable();
        missing.dedup();
        physics.expand_all(&missing)?;
    }
    Ok(results.into_iter().map(|r| r.expect("every turn ran")).collect())
}

/// A turn in progress: the layer it has reached (`k` actions done), that
/// layer's states (packed as by [`pack`]) with their probability and
/// smallest Σx change, and what has been summed so far. A turn that meets a
/// shape not yet expanded stops at the start of that layer and goes on
/// from there once the shape is.
struct PendingTurn {
    k: usize,
    layer: Vec<(u128, f64, i32)>,
    expected: f64,
    visited: u64,
}

impl PendingTurn {
    fn start(shape: ShapeId, labels: u64) -> PendingTurn {
        PendingTurn { k: 0, layer: vec![(pack(shape, 0, labels), 1.0, 0)], expected: 0.0, visited: 0 }
    }
}

/// Reusable buffers for the turns of [`explore`].
struct TurnScratch {
    n: usize,
    full: u32,
    /// Shared tables: this layer and the next, and this layer in visiting order.
    current: Layer,
    next: Layer,
    order: Vec<Entry>,
    /// Per-module tables: the next layer as a list, with an index by key.
    index: FxHashMap<u128, u32>,
    labeled_next: Vec<(u128, f64, i32)>,
}

impl TurnScratch {
    fn new(n: usize) -> TurnScratch {
        TurnScratch {
            n,
            full: (1u32 << n) - 1,
            current: Layer::new(n),
            next: Layer::new(n),
            order: Vec::new(),
            index: FxHashMap::default(),
            labeled_next: Vec::new(),
        }
    }

    /// The shapes of a layer not yet expanded (with repeats).
    fn lacking(physics: &Physics<'_>, layer: &[(u128, f64, i32)]) -> Vec<ShapeId> {
        layer.iter().map(|e| unpack(e.0).0).filter(|&s| physics.outcomes_ready(s).is_none()).collect()
    }

    /// Runs `turn` on with one shared table, to its end states (their
    /// probability and smallest Σx change, into `ends`), returning the
    /// expected Σx change and the number of states visited; or stops at a
    /// layer with shapes not yet expanded and names them.
    ///
    /// The states of a layer are kept per acted set, each a short list of
    /// shapes, so that no hashing is needed.
    fn shared(
        &mut self,
        physics: &Physics<'_>,
        turn: &mut PendingTurn,
        ends: &mut Vec<(u128, f64, i32)>,
    ) -> Result<(f64, u64), Vec<ShapeId>> {
        let n = self.n;
        let lacking = Self::lacking(physics, &turn.layer);
        if !lacking.is_empty() {
            return Err(lacking);
        }
        ends.clear();
        self.current.clear();
        for &(key, p, m) in &turn.layer {
            let (shape, acted, _) = unpack(key);
            self.current.add(acted, shape, p, m);
        }
        let mut lacking = Vec::new();
        for k in turn.k..n {
            self.current.ordered(&mut self.order);
            if !lacking.is_empty() {
                // The layer is whole, but some of its shapes are not expanded yet.
                turn.k = k;
                turn.layer.clear();
                turn.layer.extend(self.order.iter().map(|e| (pack(e.shape, e.acted, 0), e.p, e.m)));
                return Err(lacking);
            }
            let share = 1.0 / (n - k) as f64;
            let last = k + 1 == n;
            self.next.clear();
            for e in &self.order {
                let (shape, acted, m) = (e.shape, e.acted, e.m);
                let q = e.p * share;
                let outcomes = physics.outcomes_ready(shape).expect("checked at the layer's start");
                let mut free = self.full & !acted;
                let mut dsum_total = 0i32;
                while free != 0 {
                    let j = free.trailing_zeros() as usize;
                    free &= free - 1;
                    let o = outcomes[j];
                    let low = m + o.dsum;
                    dsum_total += o.dsum;
                    if last {
                        // The turn's ends, merged by shape in order of first appearance.
                        self.next.add(0, o.shape, q, low);
                        continue;
                    }
                    let acted2 = o.move_mask(acted | 1 << j);
                    if self.next.add(acted2, o.shape, q, low) {
                        if physics.is_expanded(o.shape) {
                            physics.prefetch(o.shape);
                        } else {
                            lacking.push(o.shape);
                        }
                    }
                }
                turn.expected += q * dsum_total as f64;
            }
            turn.visited += self.order.len() as u64;
            std::mem::swap(&mut self.current, &mut self.next);
        }
        self.current.ordered(&mut self.order);
        ends.extend(self.order.iter().map(|e| (pack(e.shape, 0, 0), e.p, e.m)));
        Ok((turn.expected, turn.visited + ends.len() as u64))
    }

    /// [`TurnScratch::shared`] with one table per module (labels: the module on each cell).
    fn labeled(
        &mut self,
        physics: &Physics<'_>,
        turn: &mut PendingTurn,
        ends: &mut Vec<(u128, f64, i32)>,
    ) -> Result<(f64, u64), Vec<ShapeId>> {
        let n = self.n;
        let tables = physics.tables();
        let mut lacking = Self::lacking(physics, &turn.layer);
        for k in turn.k..n {
            if !lacking.is_empty() {
                turn.k = k;
                return Err(lacking);
            }
            self.index.clear();
            self.labeled_next.clear();
            let share = 1.0 / (n - k) as f64;
            for &(key, p, m) in &turn.layer {
                let (shape, acted, labels) = unpack(key);
                let q = p * share;
                let outcomes = physics.outcomes_ready(shape).expect("checked at the layer's start");
                let mut free = self.full & !acted;
                while free != 0 {
                    let j = free.trailing_zeros() as usize;
                    free &= free - 1;
                    let o = outcomes[j * tables + nibble(labels, j)];
                    let acted2 = if k + 1 == n { 0 } else { o.move_mask(acted | 1 << j) };
                    let key2 = pack(o.shape, acted2, o.move_labels(labels));
                    let fresh = self.labeled_next.len() as u32;
                    let slot = *self.index.entry(key2).or_insert(fresh) as usize;
                    if slot == self.labeled_next.len() {
                        self.labeled_next.push((key2, q, m + o.dsum));
                        if k + 1 < n && !physics.is_expanded(o.shape) {
                            lacking.push(o.shape);
                        }
                    } else {
                        let e = &mut self.labeled_next[slot];
                        e.1 += q;
                        e.2 = e.2.min(m + o.dsum);
                    }
                    turn.expected += q * o.dsum as f64;
                }
            }
            turn.visited += self.labeled_next.len() as u64;
            std::mem::swap(&mut turn.layer, &mut self.labeled_next);
        }
        ends.clear();
        ends.extend_from_slice(&turn.layer);
        Ok((turn.expected, turn.visited))
    }
}

/// The exact expected change of `Σ x` over `turns` turns from the uniform
/// distribution over `g.starts`, and the distribution after the last turn.
pub(crate) fn propagate(g: &TurnGraph, turns: u32) -> (f64, Vec<f64>) {
    let mut p = vec![0.0; g.len()];
    let w = 1.0 / g.starts.len() as f64;
    for &s in &g.starts {
        p[s as usize] += w;
    }
    let mut q = vec![0.0; g.len()];
    let mut total = 0.0;
    for _ in 0..turns {
        q.iter_mut().for_each(|x| *x = 0.0);
        for b in 0..g.len() {
            let pb = p[b];
            if pb == 0.0 {
                continue;
            }
            total += pb * g.expected[b];
            for e in g.edges(b) {
                q[g.target[e] as usize] += pb * g.prob[e];
            }
        }
        std::mem::swap(&mut p, &mut q);
    }
    (total, p)
}
