//! Fixed and per-episode order (SPEC section 12): given the start, an
//! episode is deterministic, so the turn-boundary states form a functional
//! graph (one successor each), explored from every start.
//!
//! The state is the shape and, on every cell, the rank of its module in the
//! turn order (`labels`); with per-module tables also which table each rank
//! uses (`tables`: nibble `r` is the table, i.e. the module id, of rank `r`).
//! Under fixed order the rank is the id. Under per-episode order with one
//! shared table, a uniformly random id assignment followed by a uniformly
//! random order puts a uniformly random rank on every cell, exactly as fixed
//! order does, so the two are the same chain.

use crate::VerifyError;
use crate::chain::Progress;
use crate::physics::{Physics, ShapeId, nibble};
use rustc_hash::FxHashMap;

/// A turn-boundary state: (shape | labels << 32, tables).
pub(crate) type Key = (u128, u64);

pub(crate) fn key(shape: ShapeId, labels: u64, tables: u64) -> Key {
    (shape as u128 | (labels as u128) << 32, tables)
}

pub(crate) fn parts(k: Key) -> (ShapeId, u64, u64) {
    (k.0 as u32, (k.0 >> 32) as u64, k.1)
}

/// The functional graph of deterministic turns.
pub(crate) struct OrderedGraph {
    pub keys: Vec<Key>,
    /// The state after one turn.
    pub next: Vec<u32>,
    /// The change of `Σ x` over that turn.
    pub dsum: Vec<i32>,
    /// The start states (equally likely).
    pub starts: Vec<u32>,
}

/// Every permutation of `0..n` in lexicographic order, as nibbles (nibble `j` = the value at `j`).
pub(crate) fn permutations(n: usize) -> Vec<u64> {
    let mut p: Vec<usize> = (0..n).collect();
    let mut out = Vec::new();
    loop {
        out.push(p.iter().enumerate().fold(0u64, |acc, (j, &v)| acc | (v as u64) << (4 * j)));
        // Next permutation.
        let Some(i) = (0..n.saturating_sub(1)).rev().find(|&i| p[i] < p[i + 1]) else { break };
        let j = (i + 1..n).rev().find(|&j| p[j] > p[i]).expect("a larger element exists");
        p.swap(i, j);
        p[i + 1..].reverse();
    }
    out
}

/// One deterministic turn from a state: the state after it and the change of `Σ x`.
pub(crate) fn turn(physics: &mut Physics<'_>, n: usize, k: Key, per_module: bool) -> Result<(Key, i32), VerifyError> {
    let (mut shape, mut labels, tables) = parts(k);
    let mut dsum = 0;
    for rank in 0..n {
        let j = (0..n).find(|&j| nibble(labels, j) == rank).expect("every rank is on some cell");
        let table = if per_module { nibble(tables, rank) } else { 0 };
        let o = physics.outcome(shape, j, table)?;
        labels = o.move_labels(labels);
        shape = o.shape;
        dsum += o.dsum;
    }
    Ok((key(shape, labels, tables), dsum))
}

/// Explores the functional graph from every start.
pub(crate) fn explore(
    physics: &mut Physics<'_>,
    n: usize,
    starts: &[Key],
    per_module: bool,
    max_states: usize,
    progress: &mut dyn FnMut(Progress),
) -> Result<OrderedGraph, VerifyError> {
    if starts.len() > max_states {
        return Err(VerifyError::TooManyStates { limit: max_states, reached: starts.len() });
    }
    let mut index: FxHashMap<Key, u32> = FxHashMap::default();
    let mut g = OrderedGraph { keys: Vec::new(), next: Vec::new(), dsum: Vec::new(), starts: Vec::new() };
    for &k in starts {
        let fresh = g.keys.len() as u32;
        let id = *index.entry(k).or_insert(fresh);
        if id == fresh {
            g.keys.push(k);
        }
        g.starts.push(id);
    }
    let mut b = 0;
    while b < g.keys.len() {
        if b % 4096 == 0 {
            progress(Progress {
                stage: "exploring",
                done: b as u64,
                known: g.keys.len() as u64,
                states: g.keys.len() as u64,
            });
        }
        let (k2, d) = turn(physics, n, g.keys[b], per_module)?;
        let fresh = g.keys.len() as u32;
        let id = *index.entry(k2).or_insert(fresh);
        if id == fresh {
            g.keys.push(k2);
            if g.keys.len() > max_states {
                return Err(VerifyError::TooManyStates { limit: max_states, reached: g.keys.len() });
            }
        }
        g.next.push(id);
        g.dsum.push(d);
        b += 1;
    }
    progress(Progress { stage: "exploring", done: b as u64, known: g.keys.len() as u64, states: g.keys.len() as u64 });
    Ok(g)
}

/// The cycles of a functional graph.
pub(crate) struct Cycles {
    /// Per state: the cycle it ends in.
    pub cycle_of: Vec<u32>,
    /// Per state: turns until it is on its cycle (0 on the cycle).
    pub distance: Vec<u32>,
    /// Per cycle: one of its states, its length, and its total change of `Σ x`.
    pub cycles: Vec<(u32, u32, i64)>,
}

pub(crate) fn cycles(g: &OrderedGraph) -> Cycles {
    const NONE: u32 = u32::MAX;
    let n = g.keys.len();
    let mut cycle_of = vec![NONE; n];
    let mut distance = vec![0u32; n];
    let mut on_walk = vec![false; n];
    let mut cycles = Vec::new();
    let mut walk = Vec::new();
    for s in 0..n {
        if cycle_of[s] != NONE {
            continue;
        }
        walk.clear();
        let mut u = s;
        while cycle_of[u] == NONE && !on_walk[u] {
            on_walk[u] = true;
            walk.push(u);
            u = g.next[u] as usize;
        }
        let mut tail = walk.len();
        if on_walk[u] {
            // A new cycle from `u`.
            let pos = walk.iter().position(|&w| w == u).expect("u is on the walk");
            let id = cycles.len() as u32;
            let total: i64 = walk[pos..].iter().map(|&w| g.dsum[w] as i64).sum();
            cycles.push((u as u32, (walk.len() - pos) as u32, total));
            for &w in &walk[pos..] {
                cycle_of[w] = id;
                distance[w] = 0;
            }
            tail = pos;
        }
        for k in (0..tail).rev() {
            let w = walk[k];
            let v = g.next[w] as usize;
            cycle_of[w] = cycle_of[v];
            distance[w] = distance[v] + 1;
        }
        for &w in &walk {
            on_walk[w] = false;
        }
    }
    Cycles { cycle_of, distance, cycles }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permutations_are_all_distinct() {
        let p = permutations(4);
        assert_eq!(p.len(), 24);
        let mut q = p.clone();
        q.sort();
        q.dedup();
        assert_eq!(q.len(), 24);
        assert_eq!(p[0], 0x3210);
        assert_eq!(permutations(1), vec![0]);
    }
}
