//! Graph algorithms on the turn-boundary graph: strongly connected
//! components, the minimum mean cycle (Howard's policy iteration, with
//! Karp's algorithm as the reference in tests), breadth-first paths.

/// A directed graph in compressed rows: the edges of node `u` are
/// `start[u]..start[u + 1]`, their heads in `target`.
pub(crate) struct Csr<'a> {
    pub start: &'a [u32],
    pub target: &'a [u32],
}

impl Csr<'_> {
    pub fn len(&self) -> usize {
        self.start.len() - 1
    }

    pub fn edges(&self, u: usize) -> std::ops::Range<usize> {
        self.start[u] as usize..self.start[u + 1] as usize
    }
}

/// Strongly connected components (Tarjan's algorithm, iterative): the
/// component of every node, numbered in reverse topological order (a
/// component's edges lead only to components of smaller or equal number).
pub(crate) fn components(g: &Csr<'_>) -> (Vec<u32>, usize) {
    const NONE: u32 = u32::MAX;
    let n = g.len();
    let mut index = vec![NONE; n];
    let mut low = vec![0u32; n];
    let mut on_stack = vec![false; n];
    let mut comp = vec![NONE; n];
    let mut stack: Vec<u32> = Vec::new();
    let mut call: Vec<(u32, usize)> = Vec::new();
    let mut next_index = 0u32;
    let mut count = 0usize;
    for root in 0..n {
        if index[root] != NONE {
            continue;
        }
        call.push((root as u32, g.start[root] as usize));
        index[root] = next_index;
        low[root] = next_index;
        next_index += 1;
        stack.push(root as u32);
        on_stack[root] = true;
        while let Some(&mut (u, ref mut e)) = call.last_mut() {
            let u = u as usize;
            if *e < g.start[u + 1] as usize {
                let v = g.target[*e] as usize;
                *e += 1;
                if index[v] == NONE {
                    index[v] = next_index;
                    low[v] = next_index;
                    next_index += 1;
                    stack.push(v as u32);
                    on_stack[v] = true;
                    call.push((v as u32, g.start[v] as usize));
                } else if on_stack[v] {
                    low[u] = low[u].min(index[v]);
                }
            } else {
                call.pop();
                if let Some(&(parent, _)) = call.last() {
                    let p = parent as usize;
                    low[p] = low[p].min(low[u]);
                }
                if low[u] == index[u] {
                    loop {
                        let w = stack.pop().expect("the node is on the stack") as usize;
                        on_stack[w] = false;
                        comp[w] = count as u32;
                        if w == u {
                            break;
                        }
                    }
                    count += 1;
                }
            }
        }
    }
    (comp, count)
}

/// A cycle of least mean weight: its nodes in order (the edge from the last
/// leads back to the first), the chosen edge out of each, and its total weight.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct MeanCycle {
    pub nodes: Vec<u32>,
    pub edges: Vec<u32>,
    pub weight: i64,
}

impl MeanCycle {
    pub fn mean(&self) -> f64 {
        self.weight as f64 / self.nodes.len() as f64
    }

    /// Whether this cycle's mean is below the other's (exactly, as fractions).
    fn below(&self, other: &MeanCycle) -> bool {
        (self.weight as i128) * (other.nodes.len() as i128) < (other.weight as i128) * (self.nodes.len() as i128)
    }
}

/// The minimum mean cycle of `g` with edge weights `weight` (Howard's policy
/// iteration in every strongly connected component), or `None` if `g` has no cycle.
pub(crate) fn min_mean_cycle(g: &Csr<'_>, weight: &[i32]) -> Option<MeanCycle> {
    let (comp, count) = components(g);
    let mut members: Vec<Vec<u32>> = vec![Vec::new(); count];
    for (u, &c) in comp.iter().enumerate() {
        members[c as usize].push(u as u32);
    }
    let mut best: Option<MeanCycle> = None;
    // Each node's number inside its component (set before a component is solved).
    let mut local = vec![0u32; g.len()];
    for (c, nodes) in members.iter().enumerate() {
        let inside = |e: usize| comp[g.target[e] as usize] == c as u32;
        let has_cycle = nodes.iter().any(|&u| g.edges(u as usize).any(inside));
        if !has_cycle {
            continue;
        }
        for (i, &u) in nodes.iter().enumerate() {
            local[u as usize] = i as u32;
        }
        let cycle = howard(g, weight, nodes, &comp, c as u32, &local);
        if best.as_ref().is_none_or(|b| cycle.below(b)) {
            best = Some(cycle);
        }
    }
    best
}

/// Howard's policy iteration for the minimum mean cycle of one strongly
/// connected component (Cochet-Terrasson, Cohen, Gaubert, McGettrick and
/// Quadrat 1998): every node keeps one out-edge (the policy), the policy's
/// cycles give each node a mean `η` and a potential `x`, and an edge that
/// lowers `η`, or at equal `η` lowers `x`, replaces the policy's edge until
/// none does. Means are kept as reduced fractions and compared exactly.
fn howard(g: &Csr<'_>, weight: &[i32], nodes: &[u32], comp: &[u32], c: u32, local: &[u32]) -> MeanCycle {
    let m = nodes.len();
    // Out-edges inside the component, per local node (CSR): (local head, weight, global edge).
    let mut out = Vec::new();
    let mut start = Vec::with_capacity(m + 1);
    start.push(0u32);
    for &u in nodes {
        for e in g.edges(u as usize) {
            let v = g.target[e];
            if comp[v as usize] == c {
                out.push((local[v as usize] as usize, weight[e] as i64, e as u32));
            }
        }
        start.push(out.len() as u32);
    }
    // Start from the lightest edge out of every node.
    let policy = (0..m)
        .map(|i| {
            let edges = &out[start[i] as usize..start[i + 1] as usize];
            (0..edges.len()).min_by_key(|&k| edges[k].1).expect("every node of a cyclic component has an edge")
        })
        .collect();
    let mut h = Howard { nodes, out, start, policy, eta: vec![(0, 1); m], x: vec![0.0; m], best: None };
    for _round in 0..100_000 {
        h.evaluate();
        if !h.improve() {
            break;
        }
    }
    h.best.expect("a cyclic component has a policy cycle")
}

/// The state of Howard's algorithm on one component (local node numbers).
struct Howard<'a> {
    nodes: &'a [u32],
    /// Out-edges of local node `u`: `out[start[u]..start[u + 1]]`.
    out: Vec<(usize, i64, u32)>,
    start: Vec<u32>,
    policy: Vec<usize>,
    /// Each node's cycle mean as a reduced fraction (numerator, denominator > 0).
    eta: Vec<(i64, i64)>,
    x: Vec<f64>,
    best: Option<MeanCycle>,
}

fn reduced(num: i64, den: i64) -> (i64, i64) {
    let g = gcd(num.unsigned_abs(), den.unsigned_abs()).max(1) as i64;
    (num / g, den / g)
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 { a } else { gcd(b, a % b) }
}

fn lower(a: (i64, i64), b: (i64, i64)) -> bool {
    (a.0 as i128) * (b.1 as i128) < (b.0 as i128) * (a.1 as i128)
}

impl Howard<'_> {
    fn out_of(&self, u: usize) -> &[(usize, i64, u32)] {
        &self.out[self.start[u] as usize..self.start[u + 1] as usize]
    }

    fn next(&self, u: usize) -> (usize, i64, u32) {
        self.out_of(u)[self.policy[u]]
    }

    /// The policy's cycles give η (and a candidate best cycle); potentials `x`
    /// run back along the policy's tree from each cycle.
    fn evaluate(&mut self) {
        let m = self.policy.len();
        let mut state = vec![0u8; m]; // 0 unseen, 1 on the current walk, 2 evaluated
        let mut walk: Vec<usize> = Vec::new();
        for s in 0..m {
            if state[s] != 0 {
                continue;
            }
            walk.clear();
            let mut u = s;
            while state[u] == 0 {
                state[u] = 1;
                walk.push(u);
                u = self.next(u).0;
            }
            let tail_end = if state[u] == 1 {
                let pos = walk.iter().position(|&w| w == u).expect("u is on the walk");
                self.close_cycle(&walk[pos..]);
                for &w in &walk[pos..] {
                    state[w] = 2;
                }
                pos
            } else {
                walk.len()
            };
            for k in (0..tail_end).rev() {
                let w = walk[k];
                let (v, wt, _) = self.next(w);
                self.eta[w] = self.eta[v];
                self.x[w] = wt as f64 - self.eta[w].0 as f64 / self.eta[w].1 as f64 + self.x[v];
                state[w] = 2;
            }
        }
    }

    /// A cycle of the policy, from its first node: its mean and potentials.
    fn close_cycle(&mut self, cyc: &[usize]) {
        let total: i64 = cyc.iter().map(|&w| self.next(w).1).sum();
        let cycle = MeanCycle {
            nodes: cyc.iter().map(|&w| self.nodes[w]).collect(),
            edges: cyc.iter().map(|&w| self.next(w).2).collect(),
            weight: total,
        };
        if self.best.as_ref().is_none_or(|b| cycle.below(b)) {
            self.best = Some(cycle);
        }
        let eta = reduced(total, cyc.len() as i64);
        let mean = total as f64 / cyc.len() as f64;
        let u = cyc[0];
        self.x[u] = 0.0;
        for k in (1..cyc.len()).rev() {
            let w = cyc[k];
            let (v, wt, _) = self.next(w);
            self.x[w] = wt as f64 - mean + if v == u { 0.0 } else { self.x[v] };
        }
        for &w in cyc {
            self.eta[w] = eta;
        }
    }

    /// Switches every node to a better edge: first to a lower η, else (at
    /// equal η) to a lower potential. Whether anything changed.
    fn improve(&mut self) -> bool {
        let mut changed = false;
        for u in 0..self.policy.len() {
            let mut pick = self.policy[u];
            let mut eta = self.eta[u];
            for (k, &(v, _, _)) in self.out_of(u).iter().enumerate() {
                if lower(self.eta[v], eta) {
                    eta = self.eta[v];
                    pick = k;
                }
            }
            changed |= pick != self.policy[u];
            self.policy[u] = pick;
        }
        if changed {
            return true;
        }
        for u in 0..self.policy.len() {
            let eta = self.eta[u].0 as f64 / self.eta[u].1 as f64;
            let mut pick = self.policy[u];
            let mut value = self.x[u];
            for (k, &(v, wt, _)) in self.out_of(u).iter().enumerate() {
                if self.eta[v] != self.eta[u] {
                    continue;
                }
                let candidate = wt as f64 - eta + self.x[v];
                if candidate < value - 1e-9 * (1.0 + value.abs()) {
                    value = candidate;
                    pick = k;
                }
            }
            changed |= pick != self.policy[u];
            self.policy[u] = pick;
        }
        changed
    }
}

/// The shortest path (fewest edges) from any of `sources` to any node with
/// `goal(node)`: the edges taken, in order, or `None` if none is reachable.
/// Only edges with `usable(edge)` are followed.
pub(crate) fn shortest_path(
    g: &Csr<'_>,
    sources: &[u32],
    goal: impl Fn(usize) -> bool,
    usable: impl Fn(usize) -> bool,
) -> Option<(u32, Vec<u32>)> {
    const NONE: u32 = u32::MAX;
    let n = g.len();
    let mut via = vec![NONE; n];
    let mut seen = vec![false; n];
    let mut queue = std::collections::VecDeque::new();
    for &s in sources {
        if !seen[s as usize] {
            seen[s as usize] = true;
            queue.push_back(s as usize);
        }
    }
    while let Some(u) = queue.pop_front() {
        if goal(u) {
            let mut path = Vec::new();
            let mut w = u;
            while via[w] != NONE {
                let e = via[w] as usize;
                path.push(e as u32);
                w = source_of(g, e);
            }
            path.reverse();
            return Some((w as u32, path));
        }
        for e in g.edges(u) {
            let v = g.target[e] as usize;
            if usable(e) && !seen[v] {
                seen[v] = true;
                via[v] = e as u32;
                queue.push_back(v);
            }
        }
    }
    None
}

/// The node an edge leaves (a binary search of the rows).
pub(crate) fn source_of(g: &Csr<'_>, e: usize) -> usize {
    g.start.partition_point(|&s| s as usize <= e) - 1
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Karp's minimum mean cycle, O(V·E): the reference.
    fn karp(n: usize, edges: &[(usize, usize, i64)]) -> Option<f64> {
        let inf = i64::MAX / 4;
        let mut d = vec![vec![inf; n]; n + 1];
        // A virtual source reaching every node at cost 0.
        for v in 0..n {
            d[0][v] = 0;
        }
        for k in 1..=n {
            for &(u, v, w) in edges {
                if d[k - 1][u] < inf {
                    d[k][v] = d[k][v].min(d[k - 1][u] + w);
                }
            }
        }
        let mut best: Option<f64> = None;
        for v in 0..n {
            if d[n][v] >= inf {
                continue;
            }
            let mut worst = f64::NEG_INFINITY;
            for k in 0..n {
                if d[k][v] < inf {
                    worst = worst.max((d[n][v] - d[k][v]) as f64 / (n - k) as f64);
                }
            }
            best = Some(best.map_or(worst, |b: f64| b.min(worst)));
        }
        best
    }

    fn csr(n: usize, edges: &[(usize, usize, i64)]) -> (Vec<u32>, Vec<u32>, Vec<i32>) {
        let mut sorted = edges.to_vec();
        sorted.sort_by_key(|e| e.0);
        let mut start = vec![0u32; n + 1];
        for &(u, _, _) in &sorted {
            start[u + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let target = sorted.iter().map(|e| e.1 as u32).collect();
        let weight = sorted.iter().map(|e| e.2 as i32).collect();
        (start, target, weight)
    }

    proptest! {
        #[test]
        fn howard_finds_karps_minimum_mean(
            n in 1usize..9,
            raw in prop::collection::vec((0usize..9, 0usize..9, -6i64..7), 0..30),
        ) {
            let edges: Vec<(usize, usize, i64)> = raw.into_iter().map(|(u, v, w)| (u % n, v % n, w)).collect();
            let (start, target, weight) = csr(n, &edges);
            let g = Csr { start: &start, target: &target };
            let got = min_mean_cycle(&g, &weight);
            let want = karp(n, &edges);
            match (got, want) {
                (None, None) => {}
                (Some(c), Some(w)) => {
                    prop_assert!((c.mean() - w).abs() < 1e-9, "howard {} karp {}", c.mean(), w);
                    // The cycle is real: consecutive nodes joined by its edges.
                    for (i, &e) in c.edges.iter().enumerate() {
                        prop_assert_eq!(source_of(&g, e as usize) as u32, c.nodes[i]);
                        prop_assert_eq!(target[e as usize], c.nodes[(i + 1) % c.nodes.len()]);
                    }
                    let total: i64 = c.edges.iter().map(|&e| weight[e as usize] as i64).sum();
                    prop_assert_eq!(total, c.weight);
                }
                (a, b) => prop_assert!(false, "howard {:?} karp {:?}", a.map(|c| c.mean()), b),
            }
        }
    }

    #[test]
    fn components_of_a_small_graph() {
        // 0 → 1 → 2 → 0, 2 → 3, 3 → 3.
        let (start, target, _) = csr(4, &[(0, 1, 0), (1, 2, 0), (2, 0, 0), (2, 3, 0), (3, 3, 0)]);
        let (comp, count) = components(&Csr { start: &start, target: &target });
        assert_eq!(count, 2);
        assert_eq!(comp[0], comp[1]);
        assert_eq!(comp[1], comp[2]);
        assert!(comp[3] < comp[0], "reverse topological numbering");
    }
}
