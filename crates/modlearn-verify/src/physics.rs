//! Shapes and what one module's action does to them, computed by the simulator.
//!
//! A shape is the robot's set of cells shifted so that its smallest `x` is 0
//! (on flat ground some module always stands at `y = 0`, so `y` needs no
//! shift). It is kept as 16 bytes, one a cell (`x << 4 | y`), sorted, so the
//! `j`-th cell of a shape is well defined. For each shape the simulator is run
//! once per (cell, table): the action the controller picks there and what it
//! does (the next shape, how the cells were renumbered, the change of `Σ x`).

use crate::VerifyError;
use crate::controller::Deterministic;
use modlearn_sim::{Action, ModuleId, Pos, World, WorldConfig};
use rustc_hash::FxHashMap;

/// The largest robot the analysis handles (4-bit cell coordinates and labels).
pub const MAX_MODULES: usize = 16;

/// A shape, interned: an index into [`Physics`].
pub(crate) type ShapeId = u32;

/// What one module's action did.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Outcome {
    /// The shape after the action (and any fall).
    pub shape: ShapeId,
    /// The change of `Σ x` (so of `N · X`).
    pub dsum: i32,
    /// Nibble `j`: the index in the new shape of the old shape's cell `j`.
    pub perm: u64,
}

/// The identity renumbering.
pub(crate) const IDENTITY: u64 = 0xFEDC_BA98_7654_3210;

/// Nibble `i` of `v`.
#[inline]
pub(crate) fn nibble(v: u64, i: usize) -> usize {
    ((v >> (4 * i)) & 0xF) as usize
}

/// Moves every set bit `j` of `mask` to bit `perm[j]`.
#[inline]
pub(crate) fn permute_mask(mask: u32, perm: u64) -> u32 {
    if perm == IDENTITY {
        return mask;
    }
    let mut out = 0;
    let mut m = mask;
    while m != 0 {
        let j = m.trailing_zeros() as usize;
        out |= 1 << nibble(perm, j);
        m &= m - 1;
    }
    out
}

/// Moves every nibble `j` of `labels` (of `n`) to nibble `perm[j]`.
#[inline]
pub(crate) fn permute_labels(labels: u64, perm: u64, n: usize) -> u64 {
    if perm == IDENTITY {
        return labels;
    }
    let mut out = 0;
    for j in 0..n {
        out |= (nibble(labels, j) as u64) << (4 * nibble(perm, j));
    }
    out
}

/// Cells ↔ 16-byte keys.
pub(crate) fn encode(cells: &[Pos]) -> Option<(u128, i32)> {
    let xmin = cells.iter().map(|p| p.x).min()?;
    let mut bytes: Vec<u8> = Vec::with_capacity(cells.len());
    for p in cells {
        let (x, y) = (p.x - xmin, p.y);
        if !(0..16).contains(&x) || !(0..16).contains(&y) {
            return None;
        }
        bytes.push((x << 4 | y) as u8);
    }
    bytes.sort_unstable();
    Some((pack(&bytes), xmin))
}

fn pack(bytes: &[u8]) -> u128 {
    let mut k = u128::MAX;
    for (j, &b) in bytes.iter().enumerate() {
        k &= !(0xFFu128 << (8 * j));
        k |= (b as u128) << (8 * j);
    }
    k
}

/// The cells of a shape key, in key order, with the smallest `x` at 0.
pub(crate) fn decode(key: u128, n: usize) -> Vec<Pos> {
    (0..n)
        .map(|j| {
            let b = (key >> (8 * j)) as u8;
            Pos::new((b >> 4) as i32, (b & 0xF) as i32)
        })
        .collect()
}

/// Every shape met so far, and the outcomes of the actions taken in the ones expanded.
pub(crate) struct Physics<'c> {
    config: WorldConfig,
    n: usize,
    controller: &'c Deterministic,
    keys: Vec<u128>,
    index: FxHashMap<u128, ShapeId>,
    /// Per shape: where its `n × tables` outcomes start in `outcomes`, or `u32::MAX`.
    first: Vec<u32>,
    outcomes: Vec<Outcome>,
}

impl<'c> Physics<'c> {
    pub fn new(config: WorldConfig, n: usize, controller: &'c Deterministic) -> Physics<'c> {
        // Only the lattice window depends on `turns`; a small one is quicker to build.
        let config = WorldConfig { turns: 1, ..config };
        Physics {
            config,
            n,
            controller,
            keys: Vec::new(),
            index: FxHashMap::default(),
            first: Vec::new(),
            outcomes: Vec::new(),
        }
    }

    /// The number of shapes met.
    pub fn len(&self) -> usize {
        self.keys.len()
    }

    /// The shape of `cells` (any position on the ground), and the `x` it was shifted by.
    pub fn intern_cells(&mut self, cells: &[Pos]) -> Result<(ShapeId, i32), VerifyError> {
        let (key, xmin) = encode(cells).ok_or(VerifyError::TooWide)?;
        Ok((self.intern(key), xmin))
    }

    fn intern(&mut self, key: u128) -> ShapeId {
        if let Some(&id) = self.index.get(&key) {
            return id;
        }
        let id = self.keys.len() as ShapeId;
        self.keys.push(key);
        self.first.push(u32::MAX);
        self.index.insert(key, id);
        id
    }

    /// The cells of shape `s`, sorted, smallest `x` at 0.
    pub fn cells(&self, s: ShapeId) -> Vec<Pos> {
        decode(self.keys[s as usize], self.n)
    }

    /// What happens when the module on cell `j` of shape `s` acts by table `table`.
    #[inline]
    pub fn outcome(&mut self, s: ShapeId, j: usize, table: usize) -> Result<Outcome, VerifyError> {
        let mut first = self.first[s as usize];
        if first == u32::MAX {
            first = self.expand(s)?;
        }
        Ok(self.outcomes[first as usize + j * self.controller.table_count() + table])
    }

    /// Runs the simulator on shape `s`: every module's action by every table and its outcome.
    #[cold]
    fn expand(&mut self, s: ShapeId) -> Result<u32, VerifyError> {
        let n = self.n;
        let cells = self.cells(s);
        let mut world = World::new(self.config, &[], &cells).map_err(|e| VerifyError::Simulator(e.to_string()))?;
        debug_assert_eq!(world.positions(), &cells[..], "a shape of the analysis is always settled");
        let tables = self.controller.table_count();
        let first = self.outcomes.len() as u32;
        let sum0: i64 = cells.iter().map(|p| p.x as i64).sum();
        // Outcomes of this shape by (cell, action), shared by tables that agree.
        let mut done: Vec<(usize, Action, Outcome)> = Vec::new();
        for j in 0..n {
            for t in 0..tables {
                let action = self.controller.decide(&mut world, ModuleId(j as u32), t);
                if let Some(&(_, _, outcome)) = done.iter().find(|&&(dj, da, _)| dj == j && da == action) {
                    self.outcomes.push(outcome);
                    continue;
                }
                let moved = world.try_move(ModuleId(j as u32), action).moved;
                let outcome = if moved {
                    let after = world.positions();
                    let dsum = (after.iter().map(|p| p.x as i64).sum::<i64>() - sum0) as i32;
                    let xmin = after.iter().map(|p| p.x).min().unwrap_or(0);
                    let mut order: Vec<(u8, usize)> = Vec::with_capacity(n);
                    for (i, p) in after.iter().enumerate() {
                        let (x, y) = (p.x - xmin, p.y);
                        if !(0..16).contains(&x) || !(0..16).contains(&y) {
                            return Err(VerifyError::TooWide);
                        }
                        order.push(((x << 4 | y) as u8, i));
                    }
                    order.sort_unstable();
                    let mut perm = 0u64;
                    for (rank, &(_, i)) in order.iter().enumerate() {
                        perm |= (rank as u64) << (4 * i);
                    }
                    let bytes: Vec<u8> = order.iter().map(|&(b, _)| b).collect();
                    let shape = self.intern(pack(&bytes));
                    world.reset_to(&cells).map_err(|e| VerifyError::Simulator(e.to_string()))?;
                    Outcome { shape, dsum, perm }
                } else {
                    Outcome { shape: s, dsum: 0, perm: IDENTITY }
                };
                self.outcomes.push(outcome);
                done.push((j, action, outcome));
            }
        }
        self.first[s as usize] = first;
        Ok(first)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_round_trip_and_sort_cells() {
        let cells = [Pos::new(5, 1), Pos::new(3, 0), Pos::new(4, 0)];
        let (key, xmin) = encode(&cells).unwrap();
        assert_eq!(xmin, 3);
        assert_eq!(decode(key, 3), vec![Pos::new(0, 0), Pos::new(1, 0), Pos::new(2, 1)]);
    }

    #[test]
    fn permutations_move_bits_and_nibbles() {
        // perm: 0 → 2, 1 → 0, 2 → 1.
        let perm = 0x102;
        assert_eq!(permute_mask(0b001, perm), 0b100);
        assert_eq!(permute_mask(0b110, perm), 0b011);
        assert_eq!(permute_labels(0x210, perm, 3), 0x021);
        assert_eq!(permute_mask(0b101, IDENTITY), 0b101);
    }
}
