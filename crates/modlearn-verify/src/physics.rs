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
use rayon::prelude::*;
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
    /// The mover's cell index before and after. Only the mover changes its
    /// place in the sorted order (a fall and the shift to `x = 0` move every
    /// cell alike), so the other cells keep their order around it.
    pub from: u8,
    /// See `from`.
    pub to: u8,
}

impl Outcome {
    /// The index in the new shape of the old shape's cell `k`.
    #[inline]
    pub fn new_index(&self, k: usize) -> usize {
        let (a, b) = (self.from as usize, self.to as usize);
        if k == a {
            b
        } else if a < b && k > a && k <= b {
            k - 1
        } else if b < a && k >= b && k < a {
            k + 1
        } else {
            k
        }
    }

    /// Moves bit `from` of `mask` to `to`, the bits between shifting by one.
    #[inline]
    pub fn move_mask(&self, mask: u32) -> u32 {
        move_field(mask as u64, self.from as u32, self.to as u32, 1) as u32
    }

    /// Moves nibble `from` of `labels` to `to`, the nibbles between shifting by one.
    #[inline]
    pub fn move_labels(&self, labels: u64) -> u64 {
        move_field(labels, self.from as u32, self.to as u32, 4)
    }
}

/// Moves field `a` (of `width` bits) of `v` to place `b`, shifting the fields between.
#[inline]
fn move_field(v: u64, a: u32, b: u32, width: u32) -> u64 {
    if a == b {
        return v;
    }
    let field = |i: u32| if i >= 64 / width { u64::MAX } else { (1u64 << (i * width)) - 1 };
    let item = (v >> (a * width)) & ((1u64 << width) - 1);
    let (lo, hi) = (a.min(b), a.max(b));
    let below = v & field(lo);
    let above = v & !field(hi + 1);
    let between = (v & field(hi + 1) & !field(lo)) & !(((1u64 << width) - 1) << (a * width));
    let shifted = if a < b { between >> width } else { between << width };
    below | above | shifted | item << (b * width)
}

/// The identity permutation of 16 nibbles.
pub(crate) const IDENTITY: u64 = 0xFEDC_BA98_7654_3210;

/// Nibble `i` of `v`.
#[inline]
pub(crate) fn nibble(v: u64, i: usize) -> usize {
    ((v >> (4 * i)) & 0xF) as usize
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

    /// The number of tables each cell has an outcome for.
    pub fn tables(&self) -> usize {
        self.controller.table_count()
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

    /// The outcomes of every cell of shape `s` (`n × tables`, cell-major), if
    /// the shape has been expanded: the read-only lookup of the parallel
    /// exploration.
    #[inline]
    pub fn outcomes_ready(&self, s: ShapeId) -> Option<&[Outcome]> {
        let first = self.first[s as usize];
        if first == u32::MAX {
            return None;
        }
        let len = self.n * self.controller.table_count();
        Some(&self.outcomes[first as usize..first as usize + len])
    }

    /// Asks the processor to fetch shape `s`'s outcomes (if known) into the
    /// cache: the turn's next layer reads them, and that read is the
    /// exploration's main cache miss.
    #[inline]
    pub fn prefetch(&self, s: ShapeId) {
        let first = self.first[s as usize];
        if first == u32::MAX {
            return;
        }
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
            let at = self.outcomes[first as usize..].as_ptr() as *const i8;
            let len = self.n * self.controller.table_count() * std::mem::size_of::<Outcome>();
            // SAFETY: a prefetch is only a hint; it never faults, and both
            // addresses lie inside (or one line past) the outcomes array.
            unsafe {
                _mm_prefetch(at, _MM_HINT_T0);
                if len > 64 {
                    _mm_prefetch(at.wrapping_add(64), _MM_HINT_T0);
                }
            }
        }
    }

    /// Whether shape `s`'s outcomes are known.
    #[inline]
    pub fn is_expanded(&self, s: ShapeId) -> bool {
        self.first[s as usize] != u32::MAX
    }

    /// Runs the simulator on shape `s`: every module's action by every table and its outcome.
    #[cold]
    fn expand(&mut self, s: ShapeId) -> Result<u32, VerifyError> {
        let raw = self.simulate(self.keys[s as usize])?;
        Ok(self.store(s, &raw))
    }

    /// Expands the shapes `shapes` (those not yet expanded), running the
    /// simulator on them in parallel; the new shapes they lead to are
    /// numbered in the order of `shapes`, as expanding them one by one would.
    pub fn expand_all(&mut self, shapes: &[ShapeId]) -> Result<(), VerifyError> {
        let todo: Vec<ShapeId> = shapes.iter().copied().filter(|&s| !self.is_expanded(s)).collect();
        let view: &Physics<'_> = self;
        let raws: Vec<Result<Vec<Raw>, VerifyError>> =
            todo.par_iter().map(|&s| view.simulate(view.keys[s as usize])).collect();
        for (&s, raw) in todo.iter().zip(raws) {
            if !self.is_expanded(s) {
                self.store(s, &raw?);
            }
        }
        Ok(())
    }

    /// What every module's action by every table does to the shape `key`
    /// (cell-major), by the simulator.
    fn simulate(&self, key: u128) -> Result<Vec<Raw>, VerifyError> {
        let n = self.n;
        let cells = decode(key, n);
        let mut world = World::new(self.config, &[], &cells).map_err(|e| VerifyError::Simulator(e.to_string()))?;
        debug_assert_eq!(world.positions(), &cells[..], "a shape of the analysis is always settled");
        let tables = self.controller.table_count();
        let sum0: i64 = cells.iter().map(|p| p.x as i64).sum();
        let mut out = Vec::with_capacity(n * tables);
        // Outcomes of this shape by (cell, action), shared by tables that agree.
        let mut done: Vec<(usize, Action, Raw)> = Vec::new();
        for j in 0..n {
            for t in 0..tables {
                let action = self.controller.decide(&mut world, ModuleId(j as u32), t);
                if let Some(&(_, _, raw)) = done.iter().find(|&&(dj, da, _)| dj == j && da == action) {
                    out.push(raw);
                    continue;
                }
                let moved = world.try_move(ModuleId(j as u32), action).moved;
                let raw = if moved {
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
                    let to = order.iter().position(|&(_, i)| i == j).expect("the mover is in the shape");
                    let bytes: Vec<u8> = order.iter().map(|&(b, _)| b).collect();
                    world.reset_to(&cells).map_err(|e| VerifyError::Simulator(e.to_string()))?;
                    let probe = Outcome { shape: 0, dsum, from: j as u8, to: to as u8 };
                    debug_assert!(order.iter().enumerate().all(|(rank, &(_, i))| probe.new_index(i) == rank));
                    Raw::Moved { key: pack(&bytes), dsum, to: to as u8 }
                } else {
                    Raw::Stayed
                };
                out.push(raw);
                done.push((j, action, raw));
            }
        }
        Ok(out)
    }

    /// Records the outcomes `raw` of shape `s`, numbering the shapes they lead to.
    fn store(&mut self, s: ShapeId, raw: &[Raw]) -> u32 {
        let first = self.outcomes.len() as u32;
        let tables = self.controller.table_count();
        for (i, &r) in raw.iter().enumerate() {
            let j = (i / tables) as u8;
            let outcome = match r {
                Raw::Stayed => Outcome { shape: s, dsum: 0, from: j, to: j },
                Raw::Moved { key, dsum, to } => Outcome { shape: self.intern(key), dsum, from: j, to },
            };
            self.outcomes.push(outcome);
        }
        self.first[s as usize] = first;
        first
    }
}

/// One action's outcome before the shape it leads to is numbered.
#[derive(Clone, Copy, Debug)]
enum Raw {
    Stayed,
    Moved { key: u128, dsum: i32, to: u8 },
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
    fn moving_one_field_shifts_the_ones_between() {
        // Cell 0 moves to place 2: cells 1 and 2 step down.
        let o = Outcome { shape: 0, dsum: 0, from: 0, to: 2 };
        assert_eq!((o.new_index(0), o.new_index(1), o.new_index(2), o.new_index(3)), (2, 0, 1, 3));
        assert_eq!(o.move_mask(0b0001), 0b0100);
        assert_eq!(o.move_mask(0b1110), 0b1011);
        assert_eq!(o.move_labels(0x3210), 0x3021);
        // Cell 3 moves to place 1: cells 1 and 2 step up.
        let o = Outcome { shape: 0, dsum: 0, from: 3, to: 1 };
        assert_eq!(o.move_mask(0b1000), 0b0010);
        assert_eq!(o.move_labels(0x3210), 0x2130);
        // Every move agrees with the index map, for 16 fields too.
        for (a, b) in [(0u8, 15u8), (15, 0), (7, 9), (9, 7), (4, 4)] {
            let o = Outcome { shape: 0, dsum: 0, from: a, to: b };
            let labels = IDENTITY;
            let moved = o.move_labels(labels);
            for k in 0..16 {
                assert_eq!(nibble(moved, o.new_index(k)), k, "{a} → {b}, field {k}");
            }
            let m = o.move_mask(0xFFFF ^ (1 << a));
            assert_eq!(m, 0xFFFF ^ (1 << b));
        }
    }
}
