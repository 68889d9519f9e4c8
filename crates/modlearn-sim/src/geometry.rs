//! Cells, directions and actions: the fixed vocabulary of SPEC sections 1, 3 and 4.

use std::fmt;

/// A lattice cell. `x` grows east, `y` grows up; every cell with `y < 0` is ground.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Pos {
    /// Column, growing east.
    pub x: i32,
    /// Row, growing up; `y = 0` stands on the ground.
    pub y: i32,
}

impl Pos {
    /// The cell at `(x, y)`.
    pub const fn new(x: i32, y: i32) -> Pos {
        Pos { x, y }
    }

    /// The neighbour of this cell in direction `d`.
    #[inline]
    pub const fn step(self, d: Direction) -> Pos {
        let (dx, dy) = d.offset();
        Pos::new(self.x + dx, self.y + dy)
    }

    /// Whether this cell is ground (`y < 0`).
    #[inline]
    pub const fn is_ground(self) -> bool {
        self.y < 0
    }
}

impl fmt::Display for Pos {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({}, {})", self.x, self.y)
    }
}

/// One of the 8 neighbour directions, in the observation order of SPEC section 3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[repr(u8)]
pub enum Direction {
    /// North, `(0, 1)`.
    N = 0,
    /// North-east, `(1, 1)`.
    NE = 1,
    /// East, `(1, 0)`.
    E = 2,
    /// South-east, `(1, -1)`.
    SE = 3,
    /// South, `(0, -1)`.
    S = 4,
    /// South-west, `(-1, -1)`.
    SW = 5,
    /// West, `(-1, 0)`.
    W = 6,
    /// North-west, `(-1, 1)`.
    NW = 7,
}

/// The neighbour offsets `(dx, dy)` indexed by [`Direction`] (SPEC section 3).
pub const OFFSETS: [(i32, i32); 8] = [(0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1)];

/// For every set of ring directions (bit `d` = direction `d`), the OR of
/// `bit[d]` over its directions: a ring code's cells as bits of some board.
pub(crate) const fn ring_sets(bit: [u32; 8]) -> [u32; 256] {
    let mut table = [0u32; 256];
    let mut dirs = 0;
    while dirs < 256 {
        let mut d = 0;
        while d < 8 {
            if dirs & (1 << d) != 0 {
                table[dirs] |= bit[d];
            }
            d += 1;
        }
        dirs += 1;
    }
    table
}

impl Direction {
    /// All eight directions in observation order.
    pub const ALL: [Direction; 8] = [
        Direction::N,
        Direction::NE,
        Direction::E,
        Direction::SE,
        Direction::S,
        Direction::SW,
        Direction::W,
        Direction::NW,
    ];

    /// The direction with observation index `i` (`0..8`).
    pub const fn from_index(i: usize) -> Option<Direction> {
        if i < 8 { Some(Direction::ALL[i]) } else { None }
    }

    /// The observation index of this direction.
    #[inline]
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The cell offset `(dx, dy)` of this direction.
    #[inline]
    pub const fn offset(self) -> (i32, i32) {
        OFFSETS[self as usize]
    }

    /// Whether this is a diagonal direction (NE, SE, SW, NW).
    #[inline]
    pub const fn is_diagonal(self) -> bool {
        (self as u8) & 1 == 1
    }

    /// The short name (`"N"`, `"NE"`, ...).
    pub const fn name(self) -> &'static str {
        ["N", "NE", "E", "SE", "S", "SW", "W", "NW"][self as usize]
    }
}

/// One of the nine actions of SPEC section 4: a move in a direction, or `Nop`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[repr(u8)]
pub enum Action {
    /// Move north.
    N = 0,
    /// Move north-east.
    NE = 1,
    /// Move east.
    E = 2,
    /// Move south-east.
    SE = 3,
    /// Move south.
    S = 4,
    /// Move south-west.
    SW = 5,
    /// Move west.
    W = 6,
    /// Move north-west.
    NW = 7,
    /// Do nothing; always succeeds.
    Nop = 8,
}

/// The number of actions.
pub const NUM_ACTIONS: usize = 9;

impl Action {
    /// All nine actions in index order.
    pub const ALL: [Action; NUM_ACTIONS] =
        [Action::N, Action::NE, Action::E, Action::SE, Action::S, Action::SW, Action::W, Action::NW, Action::Nop];

    /// The action with index `i` (`0..9`).
    #[inline]
    pub const fn from_index(i: usize) -> Option<Action> {
        if i < NUM_ACTIONS { Some(Action::ALL[i]) } else { None }
    }

    /// The action's index (`0..9`).
    #[inline]
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The direction of a move, or `None` for `Nop`.
    #[inline]
    pub const fn direction(self) -> Option<Direction> {
        Direction::from_index(self as usize)
    }

    /// The short name (`"N"`, ..., `"NOP"`).
    pub const fn name(self) -> &'static str {
        ["N", "NE", "E", "SE", "S", "SW", "W", "NW", "NOP"][self as usize]
    }

    /// The arrow used in pictures of rules.
    pub const fn arrow(self) -> char {
        ['↑', '↗', '→', '↘', '↓', '↙', '←', '↖', '·'][self as usize]
    }
}

impl From<Direction> for Action {
    fn from(d: Direction) -> Action {
        Action::ALL[d as usize]
    }
}

impl fmt::Display for Action {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.name())
    }
}

/// A set of actions, as a bit mask over action indices.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct ActionSet(u16);

impl ActionSet {
    /// The empty set.
    pub const EMPTY: ActionSet = ActionSet(0);
    /// All nine actions.
    pub const ALL: ActionSet = ActionSet((1 << NUM_ACTIONS) - 1);

    /// A set from its raw bit mask (bit `i` = action `i`).
    pub const fn from_bits(bits: u16) -> ActionSet {
        ActionSet(bits & ((1 << NUM_ACTIONS) - 1))
    }

    /// The raw bit mask.
    #[inline]
    pub const fn bits(self) -> u16 {
        self.0
    }

    /// Whether `a` is in the set.
    #[inline]
    pub const fn contains(self, a: Action) -> bool {
        self.0 & (1 << a as u16) != 0
    }

    /// The set with `a` added.
    #[inline]
    pub const fn with(self, a: Action) -> ActionSet {
        ActionSet(self.0 | (1 << a as u16))
    }

    /// The number of actions in the set.
    #[inline]
    pub const fn len(self) -> usize {
        self.0.count_ones() as usize
    }

    /// Whether the set is empty.
    #[inline]
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The actions in the set, in index order.
    pub fn iter(self) -> impl Iterator<Item = Action> {
        Action::ALL.into_iter().filter(move |&a| self.contains(a))
    }
}
