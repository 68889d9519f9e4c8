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
use crate::physics::{Physics, ShapeId, nibble};
use rustc_hash::FxHashMap;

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
/// as (shape, labels)). `labeled`: per-module tables, the labels are module ids.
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
    let mut turns = TurnScratch::new(n);
    let mut ends: Vec<(u128, f64, i32)> = Vec::new();
    let mut visited: u64 = 0;
    let mut b = 0;
    while b < g.keys.len() {
        if b % 1024 == 0 {
            progress(Progress { stage: "exploring", done: b as u64, known: g.keys.len() as u64, states: visited });
        }
        let (shape, _, labels) = unpack(g.keys[b]);
        let (expected, count) = if labeled {
            turns.labeled(physics, shape, labels, &mut ends)?
        } else {
            turns.shared(physics, shape, &mut ends)?
        };
        visited += count;
        for &(key2, p, m) in &ends {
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
        b += 1;
    }
    g.intra_states = visited as usize;
    progress(Progress { stage: "exploring", done: b as u64, known: g.keys.len() as u64, states: visited });
    Ok(g)
}

/// Reusable buffers for the turns of [`explore`].
struct TurnScratch {
    n: usize,
    full: u32,
    /// Shared tables: per acted set, the (shape, probability, smallest Σx change) of this layer and the next.
    buckets: Vec<Vec<(ShapeId, f64, i32)>>,
    next_buckets: Vec<Vec<(ShapeId, f64, i32)>>,
    masks: Vec<u32>,
    next_masks: Vec<u32>,
    /// Per-module tables: the layer as a list, with an index by key.
    index: FxHashMap<u128, u32>,
    layer: Vec<(u128, f64, i32)>,
    next: Vec<(u128, f64, i32)>,
}

impl TurnScratch {
    fn new(n: usize) -> TurnScratch {
        TurnScratch {
            n,
            full: (1u32 << n) - 1,
            buckets: vec![Vec::new(); 1 << n],
            next_buckets: vec![Vec::new(); 1 << n],
            masks: Vec::new(),
            next_masks: Vec::new(),
            index: FxHashMap::default(),
            layer: Vec::new(),
            next: Vec::new(),
        }
    }

    /// One random-order turn from `shape` with one shared table: the turn's
    /// end states (their probability and smallest Σx change) into `ends`;
    /// returns the expected Σx change and the number of states visited.
    ///
    /// The states of a layer are kept per acted set, each a short list of
    /// shapes, so that no hashing is needed.
    fn shared(
        &mut self,
        physics: &mut Physics<'_>,
        shape: ShapeId,
        ends: &mut Vec<(u128, f64, i32)>,
    ) -> Result<(f64, u64), VerifyError> {
        let n = self.n;
        ends.clear();
        self.masks.clear();
        self.masks.push(0);
        self.buckets[0].clear();
        self.buckets[0].push((shape, 1.0, 0));
        let mut expected = 0.0;
        let mut visited = 0u64;
        for k in 0..n {
            let share = 1.0 / (n - k) as f64;
            let last = k + 1 == n;
            self.next_masks.clear();
            for mi in 0..self.masks.len() {
                let acted = self.masks[mi];
                let entries = std::mem::take(&mut self.buckets[acted as usize]);
                for &(shape, p, m) in &entries {
                    let q = p * share;
                    let outcomes = physics.outcomes_of(shape)?;
                    let mut free = self.full & !acted;
                    let mut dsum_total = 0i32;
                    while free != 0 {
                        let j = free.trailing_zeros() as usize;
                        free &= free - 1;
                        let o = outcomes[j];
                        let low = m + o.dsum;
                        dsum_total += o.dsum;
                        if last {
                            ends.push((pack(o.shape, 0, 0), q, low));
                            continue;
                        }
                        let acted2 = o.move_mask(acted | 1 << j);
                        let bucket = &mut self.next_buckets[acted2 as usize];
                        if bucket.is_empty() {
                            self.next_masks.push(acted2);
                        }
                        match bucket.iter_mut().find(|e| e.0 == o.shape) {
                            Some(e) => {
                                e.1 += q;
                                e.2 = e.2.min(low);
                            }
                            None => bucket.push((o.shape, q, low)),
                        }
                    }
                    expected += q * dsum_total as f64;
                }
                visited += entries.len() as u64;
                // Hand the emptied list back, keeping its capacity.
                let mut entries = entries;
                entries.clear();
                self.buckets[acted as usize] = entries;
            }
            std::mem::swap(&mut self.buckets, &mut self.next_buckets);
            std::mem::swap(&mut self.masks, &mut self.next_masks);
        }
        // The last layer's states, merged by shape (in order of first appearance).
        merge_ends(ends);
        visited += ends.len() as u64;
        Ok((expected, visited))
    }

    /// One random-order turn with one table per module (labels: the module
    /// on each cell), as [`TurnScratch::shared`].
    fn labeled(
        &mut self,
        physics: &mut Physics<'_>,
        shape: ShapeId,
        labels: u64,
        ends: &mut Vec<(u128, f64, i32)>,
    ) -> Result<(f64, u64), VerifyError> {
        let n = self.n;
        self.layer.clear();
        self.layer.push((pack(shape, 0, labels), 1.0, 0));
        let mut expected = 0.0;
        let mut visited = 0u64;
        for k in 0..n {
            self.index.clear();
            self.next.clear();
            let share = 1.0 / (n - k) as f64;
            for &(key, p, m) in &self.layer {
                let (shape, acted, labels) = unpack(key);
                let q = p * share;
                let mut free = self.full & !acted;
                while free != 0 {
                    let j = free.trailing_zeros() as usize;
                    free &= free - 1;
                    let o = physics.outcome(shape, j, nibble(labels, j))?;
                    let acted2 = if k + 1 == n { 0 } else { o.move_mask(acted | 1 << j) };
                    let key2 = pack(o.shape, acted2, o.move_labels(labels));
                    let fresh = self.next.len() as u32;
                    let slot = *self.index.entry(key2).or_insert(fresh) as usize;
                    if slot == self.next.len() {
                        self.next.push((key2, q, m + o.dsum));
                    } else {
                        let e = &mut self.next[slot];
                        e.1 += q;
                        e.2 = e.2.min(m + o.dsum);
                    }
                    expected += q * o.dsum as f64;
                }
            }
            visited += self.next.len() as u64;
            std::mem::swap(&mut self.layer, &mut self.next);
        }
        ends.clear();
        ends.extend_from_slice(&self.layer);
        Ok((expected, visited))
    }
}

/// Merges entries of equal key (summing probabilities, keeping the smallest
/// Σx change), keeping the order in which keys first appear.
fn merge_ends(ends: &mut Vec<(u128, f64, i32)>) {
    let mut order: Vec<usize> = (0..ends.len()).collect();
    order.sort_by_key(|&i| (ends[i].0, i));
    let mut merged: Vec<(usize, (u128, f64, i32))> = Vec::with_capacity(ends.len());
    for i in order {
        match merged.last_mut() {
            Some((_, last)) if last.0 == ends[i].0 => {
                last.1 += ends[i].1;
                last.2 = last.2.min(ends[i].2);
            }
            _ => merged.push((i, ends[i])),
        }
    }
    merged.sort_by_key(|&(first, _)| first);
    ends.clear();
    ends.extend(merged.into_iter().map(|(_, e)| e));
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
