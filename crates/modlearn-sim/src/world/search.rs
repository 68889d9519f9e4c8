//! The search of the lattice behind the legality query's last step: the
//! pieces of the robot without the mover that hold its ring pieces, found
//! by one search per ring piece that grows the smallest first (see
//! [`Search::pieces`]).

use crate::lattice::Lattice;

/// The module cells next to a cell, read from its cached ring code, with
/// the model's connectivity, leaving out the mover: the robot without the
/// mover, as a search walks it (the cells themselves are not changed).
pub(super) struct Around<'a> {
    pub(super) lattice: &'a Lattice,
    pub(super) modules: &'a [u8],
    /// Which ring directions connect: all eight, or the four edges.
    pub(super) mask: u8,
    pub(super) mover: usize,
    /// How many modules the robot has (a bound on the search's queue).
    pub(super) modules_count: usize,
}

impl Around<'_> {
    /// The module cells next to `cell` (the mover among them, if it is
    /// next to `cell`: the callers tell it by its mark or its cell).
    #[inline]
    pub(super) fn next_to(&self, cell: usize) -> impl Iterator<Item = usize> + use<'_> {
        let ring = self.lattice.ring();
        let mut dirs = self.modules[self.lattice.ring_code(cell) as usize] & self.mask;
        std::iter::from_fn(move || {
            if dirs == 0 {
                return None;
            }
            let d = dirs.trailing_zeros() as usize & 7;
            dirs &= dirs - 1;
            Some(cell.wrapping_add_signed(ring[d]))
        })
    }
}

/// Scratch space and statistics of the searches, reused across queries.
#[derive(Clone, Debug, Default)]
pub(super) struct Search {
    /// Per lattice cell: `epoch << 8 | 1 << group` once a search of this
    /// epoch reached it (see [`Search::pieces`]).
    mark: Vec<u32>,
    epoch: u32,
    queue: Vec<u32>,
    /// The groups' current roots (searches that met share one).
    root: [u8; 8],
    /// See [`super::LegalityStats`].
    pub(super) open_moves: u64,
    pub(super) cuts: u64,
    pub(super) analyses: u64,
    pub(super) board_analyses: u64,
    pub(super) window9: u64,
}

/// The pieces a [`Search::pieces`] found.
#[derive(Clone, Copy, Debug)]
pub(super) struct Pieces {
    /// The searches that stopped growing (whole pieces), as bits of their roots.
    finished: u8,
    /// The root of the one search still growing: every module cell no
    /// finished search reached belongs to its piece.
    last: u8,
    /// Bits of every piece's root.
    pub(super) all: u8,
}

impl Search {
    /// Forgets the cells' marks (after the lattice was rebuilt).
    pub(super) fn forget_cells(&mut self) {
        // Freed, not cleared: a grown window's marks are allocated when a
        // search next needs them, without the old ones beside them.
        self.mark = Vec::new();
    }

    /// The analyses so far that needed a robot-wide search (board or lattice).
    pub(super) fn robot_searches(&self) -> u64 {
        self.analyses - self.window9
    }

    /// Of [`Search::robot_searches`], those on a small robot's bit board.
    pub(super) fn board_searches(&self) -> u64 {
        self.board_analyses
    }

    /// The pieces of the robot (as `around` walks it) that hold the
    /// `groups` seed groups (`seeds` lists each group's cells as
    /// `(group, cell)`; at most four groups). Each group's search is
    /// breadth-first, and the one with the fewest cells waiting grows
    /// first; groups whose searches meet are one piece; a group with
    /// nothing left to visit has found a whole piece, and the rest go on
    /// until only one still grows.
    ///
    /// A visit handles each module neighbour without a branch on whether it
    /// is new (it is written past the queue's end, and the end advances by
    /// one or zero): that outcome is data no predictor learns, and its
    /// branch was most of the search's cost. A mark is `epoch << 8` and the
    /// bit of the group whose search reached the cell; the mover's cell
    /// carries the epoch and no group, so it is never queued and never
    /// taken for another search's cell.
    pub(super) fn pieces(&mut self, around: &Around<'_>, seeds: &[(u8, usize)], groups: usize) -> Pieces {
        debug_assert!((2..=4).contains(&groups));
        let len = around.lattice.len();
        if self.mark.len() != len {
            self.mark = vec![0; len];
            self.epoch = 0;
        }
        self.epoch += 1;
        if self.epoch >= 1 << 24 {
            self.mark.fill(0);
            self.epoch = 1;
        }
        let epoch = self.epoch;
        // One queue per group, each in its own segment of `queue`. Every
        // module is queued at most once, and a visit writes up to eight
        // cells past its queue's end before it advances.
        let segment = around.modules_count + 8 + seeds.len();
        if self.queue.len() < 4 * segment {
            self.queue.resize(4 * segment, 0);
        }
        // Group and root indices are below 8, so the `& 7` indexing of these
        // eight-slot arrays needs no bounds checks.
        self.root = [0, 1, 2, 3, 4, 5, 6, 7];
        // Per root: the bits of the groups merged into it.
        let mut members = [1u8, 2, 4, 8, 16, 32, 64, 128];
        // Per root: the cells waiting in its members' queues.
        let mut pending = [0u32; 8];
        // Per group: its queue's first waiting cell and its end.
        let mut head = [0usize; 8];
        let mut tail = [0usize; 8];
        for g in 0..groups {
            head[g] = g * segment;
            tail[g] = g * segment;
        }
        self.mark[around.mover] = epoch << 8;
        for &(g, cell) in seeds {
            let gi = g as usize & 7;
            self.mark[cell] = epoch << 8 | 1 << g;
            self.queue[tail[gi]] = cell as u32;
            tail[gi] += 1;
            pending[gi] += 1;
        }
        let mut growing = (1u8 << groups) - 1;
        let mut finished = 0u8;
        let (mark, queue, root) = (&mut self.mark[..], &mut self.queue[..], &mut self.root);
        while growing & (growing - 1) != 0 {
            // The growing search with the fewest cells waiting grows until
            // it has more waiting than the next fewest (or meets another):
            // a small piece is used up at about its own size, while the
            // large one beside it waits.
            let mut g = growing.trailing_zeros() as usize & 7;
            let mut limit = u32::MAX;
            let mut rest = growing & (growing - 1);
            while rest != 0 {
                let r = rest.trailing_zeros() as usize & 7;
                rest &= rest - 1;
                if pending[r] < pending[g] {
                    limit = pending[g];
                    g = r;
                } else {
                    limit = limit.min(pending[r]);
                }
            }
            let label = epoch << 8 | 1 << g;
            loop {
                // Its own queue, or (after a merge) a merged group's.
                let mut q = g;
                if head[q] == tail[q] {
                    let mut merged = members[g] & !(1 << g);
                    q = merged.trailing_zeros() as usize & 7;
                    while head[q] == tail[q] {
                        merged &= merged - 1;
                        q = merged.trailing_zeros() as usize & 7;
                    }
                }
                let cell = queue[head[q]] as usize;
                head[q] += 1;
                let before = tail[g];
                // The groups of the neighbours earlier visits reached.
                let mut met = 0u32;
                for nb in around.next_to(cell) {
                    let m = mark[nb];
                    let fresh = m >> 8 != epoch;
                    met |= if fresh { 0 } else { m };
                    mark[nb] = if fresh { label } else { m };
                    queue[tail[g]] = nb as u32;
                    tail[g] += usize::from(fresh);
                }
                pending[g] += (tail[g] - before) as u32;
                pending[g] -= 1;
                let mut others = met as u8 & !members[g];
                let merging = others != 0;
                while others != 0 {
                    // Another search: it and this one are one piece.
                    let other = root[others.trailing_zeros() as usize & 7];
                    debug_assert!(finished & (1 << other) == 0, "a whole piece met another search");
                    let oi = other as usize & 7;
                    for r in root.iter_mut() {
                        if *r == other {
                            *r = g as u8;
                        }
                    }
                    members[g] |= members[oi];
                    others &= !members[oi];
                    pending[g] += pending[oi];
                    pending[oi] = 0;
                    growing &= !(1 << other);
                }
                if pending[g] == 0 {
                    growing &= !(1 << g);
                    finished |= 1 << g;
                    break;
                }
                if merging || pending[g] > limit {
                    break;
                }
            }
        }
        let all = root[..groups].iter().fold(0u8, |acc, &r| acc | (1 << r));
        Pieces { finished, last: growing.trailing_zeros() as u8, all }
    }

    /// The root of the piece holding the module cell `cell`, after [`Search::pieces`].
    #[inline]
    pub(super) fn piece_of(&self, cell: usize, pieces: &Pieces) -> u8 {
        // Without branches: which cells a search reached is data no
        // predictor learns.
        let m = self.mark[cell];
        let root = self.root[(m & 0xFF).trailing_zeros() as usize & 7];
        let whole = (m >> 8 == self.epoch) & (pieces.finished >> (root & 7) & 1 != 0);
        if whole { root } else { pieces.last }
    }
}
