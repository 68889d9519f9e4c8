//! Recurrent classes of the random-order chain at turn boundaries and their
//! speeds (SPEC section 12): a class is a strongly connected component no
//! edge leaves; its speed is the expected change of `X` per turn under its
//! stationary distribution.

use crate::chain::TurnGraph;
use crate::graph::{Csr, components};

/// A recurrent class of the random-order chain.
#[derive(Clone, Debug)]
pub(crate) struct Class {
    /// Its states (turn-boundary state indices).
    pub states: Vec<u32>,
    /// The expected change of `Σ x` per turn under the stationary distribution.
    pub speed_sum: f64,
    /// How far the stationary distribution is from solving `π = πP` (L1).
    pub residual: f64,
}

/// Every recurrent class, with `class_of[b]` = its index for states in one.
pub(crate) fn recurrent_classes(g: &TurnGraph) -> (Vec<Class>, Vec<u32>) {
    let csr = Csr { start: &g.start, target: &g.target };
    let (comp, count) = components(&csr);
    let mut closed = vec![true; count];
    for u in 0..g.len() {
        for e in g.edges(u) {
            if comp[g.target[e] as usize] != comp[u] {
                closed[comp[u] as usize] = false;
            }
        }
    }
    let mut index = vec![u32::MAX; count];
    let mut classes: Vec<Class> = Vec::new();
    for u in 0..g.len() {
        let c = comp[u] as usize;
        if !closed[c] {
            continue;
        }
        if index[c] == u32::MAX {
            index[c] = classes.len() as u32;
            classes.push(Class { states: Vec::new(), speed_sum: 0.0, residual: 0.0 });
        }
        classes[index[c] as usize].states.push(u as u32);
    }
    let class_of: Vec<u32> = comp.iter().map(|&c| index[c as usize]).collect();
    for class in &mut classes {
        let pi = stationary(g, &class.states);
        class.speed_sum = class.states.iter().zip(&pi).map(|(&b, &p)| p * g.expected[b as usize]).sum();
        class.residual = residual(g, &class.states, &pi);
    }
    (classes, class_of)
}

/// The stationary distribution of a closed class (in the order of `states`):
/// Gaussian elimination for small classes, power iteration of the lazy chain
/// `(I + P) / 2` (same stationary distribution, aperiodic) for large ones.
fn stationary(g: &TurnGraph, states: &[u32]) -> Vec<f64> {
    let m = states.len();
    let local: rustc_hash::FxHashMap<u32, usize> = states.iter().enumerate().map(|(i, &b)| (b, i)).collect();
    if m <= 600 {
        // Solve πᵀ (P − I) = 0 with Σ π = 1: rows of A = (P − I)ᵀ, the last replaced by ones.
        let mut a = vec![vec![0.0f64; m + 1]; m];
        for (i, &b) in states.iter().enumerate() {
            for e in g.edges(b as usize) {
                let j = local[&g.target[e]];
                a[j][i] += g.prob[e];
            }
            a[i][i] -= 1.0;
        }
        for (j, row) in a.iter_mut().enumerate().take(m) {
            let _ = j;
            row[m] = 0.0;
        }
        a[m - 1] = vec![1.0; m + 1];
        if let Some(x) = solve(a) {
            return x;
        }
    }
    let mut pi = vec![1.0 / m as f64; m];
    let mut next = vec![0.0; m];
    for round in 0..200_000 {
        next.iter_mut().zip(&pi).for_each(|(n, &p)| *n = 0.5 * p);
        for (i, &b) in states.iter().enumerate() {
            let half = 0.5 * pi[i];
            for e in g.edges(b as usize) {
                next[local[&g.target[e]]] += half * g.prob[e];
            }
        }
        let change: f64 = pi.iter().zip(&next).map(|(a, b)| (a - b).abs()).sum();
        std::mem::swap(&mut pi, &mut next);
        if change < 1e-15 && round > 10 {
            break;
        }
    }
    let total: f64 = pi.iter().sum();
    pi.iter_mut().for_each(|p| *p /= total);
    pi
}

/// `|π − πP|₁` over a closed class.
fn residual(g: &TurnGraph, states: &[u32], pi: &[f64]) -> f64 {
    let local: rustc_hash::FxHashMap<u32, usize> = states.iter().enumerate().map(|(i, &b)| (b, i)).collect();
    let mut image = vec![0.0; states.len()];
    for (i, &b) in states.iter().enumerate() {
        for e in g.edges(b as usize) {
            image[local[&g.target[e]]] += pi[i] * g.prob[e];
        }
    }
    image.iter().zip(pi).map(|(a, b)| (a - b).abs()).sum()
}

/// Solves the square system of augmented rows `a` by Gaussian elimination
/// with partial pivoting; `None` if it is singular.
pub(crate) fn solve(mut a: Vec<Vec<f64>>) -> Option<Vec<f64>> {
    let m = a.len();
    for col in 0..m {
        let pivot = (col..m).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[pivot][col].abs() < 1e-300 {
            return None;
        }
        a.swap(col, pivot);
        let (top, rest) = a.split_at_mut(col + 1);
        let p = &top[col];
        for row in rest {
            let f = row[col] / p[col];
            if f != 0.0 {
                for k in col..=m {
                    row[k] -= f * p[k];
                }
            }
        }
    }
    let mut x = vec![0.0; m];
    for i in (0..m).rev() {
        let s: f64 = (i + 1..m).map(|k| a[i][k] * x[k]).sum();
        x[i] = (a[i][m] - s) / a[i][i];
    }
    Some(x)
}

/// The expected number of turns from the uniform start distribution until the
/// chain is in a recurrent class: `t = (I − Q)⁻¹ 1` over the transient
/// states, solved directly; `None` if there are more than `limit` of them.
pub(crate) fn mean_turns_to_class(g: &TurnGraph, class_of: &[u32], limit: usize) -> Option<f64> {
    let transient: Vec<u32> = (0..g.len() as u32).filter(|&b| class_of[b as usize] == u32::MAX).collect();
    if transient.len() > limit {
        return None;
    }
    let t = transient.len();
    let local: rustc_hash::FxHashMap<u32, usize> = transient.iter().enumerate().map(|(i, &b)| (b, i)).collect();
    let mut a = vec![vec![0.0f64; t + 1]; t];
    for (i, &b) in transient.iter().enumerate() {
        a[i][i] += 1.0;
        a[i][t] = 1.0;
        for e in g.edges(b as usize) {
            if let Some(&j) = local.get(&g.target[e]) {
                a[i][j] -= g.prob[e];
            }
        }
    }
    let turns = if t == 0 { Vec::new() } else { solve(a)? };
    let total: f64 = g.starts.iter().map(|s| local.get(s).map_or(0.0, |&i| turns[i])).sum();
    Some(total / g.starts.len() as f64)
}
