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
use crate::physics::{Physics, ShapeId, nibble, permute_labels, permute_mask};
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
    let full: u32 = (1u32 << n) - 1;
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
    for &(s, labels) in starts {
        let key = pack(s, 0, labels);
        let next = g.keys.len() as u32;
        let id = *boundary.entry(key).or_insert(next);
        if id == next {
            g.keys.push(key);
        }
        g.starts.push(id);
    }
    // One layer of a turn: the states with `k` modules acted, their
    // probability and smallest Σx change so far.
    let mut index: FxHashMap<u128, u32> = FxHashMap::default();
    let mut layer: Vec<(u128, f64, i32)> = Vec::new();
    let mut next: Vec<(u128, f64, i32)> = Vec::new();
    let mut visited: u64 = 0;
    let mut b = 0;
    while b < g.keys.len() {
        if b % 1024 == 0 {
            progress(Progress { stage: "exploring", done: b as u64, known: g.keys.len() as u64, states: visited });
        }
        layer.clear();
        layer.push((g.keys[b], 1.0, 0));
        let mut expected = 0.0;
        for k in 0..n {
            index.clear();
            next.clear();
            let share = 1.0 / (n - k) as f64;
            for &(key, p, m) in &layer {
                let (shape, acted, labels) = unpack(key);
                let q = p * share;
                let mut free = full & !acted;
                while free != 0 {
                    let j = free.trailing_zeros() as usize;
                    free &= free - 1;
                    let table = if labeled { nibble(labels, j) } else { 0 };
                    let o = physics.outcome(shape, j, table)?;
                    let acted2 = if k + 1 == n { 0 } else { permute_mask(acted | 1 << j, o.perm) };
                    let labels2 = if labeled { permute_labels(labels, o.perm, n) } else { 0 };
                    let key2 = pack(o.shape, acted2, labels2);
                    let fresh = next.len() as u32;
                    let slot = *index.entry(key2).or_insert(fresh) as usize;
                    if slot == next.len() {
                        next.push((key2, q, m + o.dsum));
                    } else {
                        let e = &mut next[slot];
                        e.1 += q;
                        e.2 = e.2.min(m + o.dsum);
                    }
                    expected += q * o.dsum as f64;
                }
            }
            visited += next.len() as u64;
            std::mem::swap(&mut layer, &mut next);
        }
        for &(key2, p, m) in &layer {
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
