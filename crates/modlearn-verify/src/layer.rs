//! One layer of a random-order turn (every (shape, acted set) state after the
//! same number of actions), for the shared-table turn of `chain.rs`.
//!
//! The states are found again by an open-addressing index on (acted set,
//! shape), and visited grouped by acted set, the sets in the order they first
//! appeared and the shapes of a set in the order they were added: the order
//! in which the probabilities of the next layer are summed, which keeps every
//! floating-point sum of the analysis the same as with one list per acted set.

use crate::physics::ShapeId;

const NONE: u32 = u32::MAX;

/// A (shape, acted set) state with its probability and smallest Σx change.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Entry {
    pub shape: ShapeId,
    pub acted: u32,
    pub p: f64,
    pub m: i32,
    /// The next state of the same acted set.
    next: u32,
}

pub(crate) struct Layer {
    entries: Vec<Entry>,
    /// Per acted set: its first and last state, or `NONE`.
    head: Vec<u32>,
    tail: Vec<u32>,
    /// The acted sets present, in order of first appearance.
    masks: Vec<u32>,
    /// The index: per slot the stamp it was written under (high half) and
    /// an entry number (low half); a slot of another stamp is empty.
    slots: Vec<u64>,
    stamp: u32,
}

impl Layer {
    pub fn new(n: usize) -> Layer {
        Layer {
            entries: Vec::new(),
            head: vec![NONE; 1 << n],
            tail: vec![NONE; 1 << n],
            masks: Vec::new(),
            slots: vec![0; 1024],
            stamp: 1,
        }
    }

    #[cfg(test)]
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn clear(&mut self) {
        for &a in &self.masks {
            self.head[a as usize] = NONE;
        }
        self.masks.clear();
        self.entries.clear();
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            self.slots.fill(0);
            self.stamp = 1;
        }
    }

    #[inline]
    fn slot_of(&self, acted: u32, shape: ShapeId) -> usize {
        let key = (shape as u64) << 32 | acted as u64;
        let bits = self.slots.len().trailing_zeros();
        (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> (64 - bits)) as usize
    }

    /// Adds probability `p` (and smallest Σx change `m`) to state (`acted`,
    /// `shape`); returns whether the state is new to the layer.
    #[inline]
    pub fn add(&mut self, acted: u32, shape: ShapeId, p: f64, m: i32) -> bool {
        if 2 * (self.entries.len() + 1) > self.slots.len() {
            self.grow();
        }
        let wrap = self.slots.len() - 1;
        let mut h = self.slot_of(acted, shape);
        loop {
            let slot = self.slots[h];
            if (slot >> 32) as u32 != self.stamp {
                break;
            }
            let e = &mut self.entries[slot as u32 as usize];
            if e.shape == shape && e.acted == acted {
                e.p += p;
                e.m = e.m.min(m);
                return false;
            }
            h = (h + 1) & wrap;
        }
        let i = self.entries.len() as u32;
        self.entries.push(Entry { shape, acted, p, m, next: NONE });
        self.slots[h] = (self.stamp as u64) << 32 | i as u64;
        let a = acted as usize;
        if self.head[a] == NONE {
            self.head[a] = i;
            self.masks.push(acted);
        } else {
            self.entries[self.tail[a] as usize].next = i;
        }
        self.tail[a] = i;
        true
    }

    fn grow(&mut self) {
        let size = self.slots.len() * 2;
        self.slots = vec![0; size];
        self.stamp = 1;
        let wrap = size - 1;
        for (i, e) in self.entries.iter().enumerate() {
            let mut h = self.slot_of(e.acted, e.shape);
            while (self.slots[h] >> 32) as u32 == self.stamp {
                h = (h + 1) & wrap;
            }
            self.slots[h] = (self.stamp as u64) << 32 | i as u64;
        }
    }

    /// The states in visiting order (see the module docs) into `out`.
    pub fn ordered(&self, out: &mut Vec<Entry>) {
        out.clear();
        for &a in &self.masks {
            let mut i = self.head[a as usize];
            while i != NONE {
                let e = self.entries[i as usize];
                out.push(e);
                i = e.next;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn states_merge_and_come_back_grouped_by_acted_set_in_first_appearance_order() {
        let mut layer = Layer::new(4);
        let mut out = Vec::new();
        for round in 0..3 {
            layer.clear();
            assert!(layer.add(0b0011, 7, 0.25, 3));
            assert!(layer.add(0b0101, 7, 0.25, 1));
            assert!(layer.add(0b0011, 9, 0.125, 2));
            assert!(!layer.add(0b0011, 7, 0.25, -1));
            // Enough states to grow the index (1,024 slots) and wrap the probes.
            for s in 0..2000 {
                assert!(layer.add(0b1000, 100 + s, 1.0, 0));
            }
            assert!(!layer.add(0b0101, 7, 0.5, 4));
            assert_eq!(layer.len(), 2003, "round {round}");
            layer.ordered(&mut out);
            let head: Vec<(u32, ShapeId, f64, i32)> = out[..3].iter().map(|e| (e.acted, e.shape, e.p, e.m)).collect();
            assert_eq!(head, vec![(0b0011, 7, 0.5, -1), (0b0011, 9, 0.125, 2), (0b0101, 7, 0.75, 1)]);
            assert!(out[3..].iter().enumerate().all(|(i, e)| e.acted == 0b1000 && e.shape == 100 + i as u32));
        }
    }
}
