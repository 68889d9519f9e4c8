//! The gaits.

use crate::pattern::{Rule, expand};
use modlearn_sim::{Action, MotionModel, ObservationMode, RuleTable};
use std::fmt;
use std::str::FromStr;

/// A hand-designed gait.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Gait {
    /// `hand-fast`: the fastest eastward gait, no shape constraint.
    HandFast,
    /// `hand-shape`: keeps a near-rectangle while moving east.
    HandShape,
}

/// A gait name that is not one of [`Gait::ALL`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownGait(pub String);

impl fmt::Display for UnknownGait {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "unknown gait `{}` (expected one of: hand-fast, hand-shape)", self.0)
    }
}

impl std::error::Error for UnknownGait {}

impl Gait {
    /// Every gait.
    pub const ALL: [Gait; 2] = [Gait::HandFast, Gait::HandShape];

    /// The gait's name, as the command line spells it.
    pub const fn name(self) -> &'static str {
        match self {
            Gait::HandFast => "hand-fast",
            Gait::HandShape => "hand-shape",
        }
    }

    /// The gait's ordered rule list for a motion model and observation mode
    /// (first match wins; unmatched observations do `Nop`).
    pub fn rules(self, motion: MotionModel, observation: ObservationMode) -> Vec<Rule> {
        // The patterns use only `x`, `.` and `?`, so they mean the same in both
        // observation modes; the mode only sets the table's size.
        let _ = observation;
        match (self, motion) {
            (Gait::HandFast, MotionModel::Free) => fast_free(),
            (Gait::HandFast, MotionModel::Sliding) => fast_sliding(),
            (Gait::HandShape, MotionModel::Free) => shape_free(),
            (Gait::HandShape, MotionModel::Sliding) => shape_sliding(),
        }
    }

    /// The gait as a deterministic rule table.
    pub fn table(self, motion: MotionModel, observation: ObservationMode) -> RuleTable {
        expand(&self.rules(motion, observation), observation)
    }
}

impl fmt::Display for Gait {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Gait {
    type Err = UnknownGait;

    fn from_str(s: &str) -> Result<Gait, UnknownGait> {
        Gait::ALL.into_iter().find(|g| g.name() == s).ok_or_else(|| UnknownGait(s.to_string()))
    }
}

/// The fastest eastward gait for `motion`, as a rule table over `observation`.
///
/// `free`: modules step east (E, or NE/SE when blocked) and pairs side by side
/// turn into columns, so the robot stretches into a tall, narrow tower that
/// translates one column per turn in any module order; about 94% of `T` at
/// 9 modules. `sliding`: a tread over the robot's back (climb the back face,
/// slide along the top, pivot down the front); about a third of `T`.
/// Every pattern uses `x` (occupied by anything) rather than `o`, so in ternary
/// mode with solid ground and no obstacles the gait does exactly what it does
/// in binary mode; an obstacle is treated like a module or the ground.
pub fn hand_fast(motion: MotionModel, observation: ObservationMode) -> RuleTable {
    Gait::HandFast.table(motion, observation)
}

/// The shape-keeping gait for `motion`, as a rule table over `observation`.
///
/// In the spirit of Butler, Kotay, Rus and Tomita's compliant locomotion: the
/// back column rises, the top row shifts east, the front column's top steps
/// over the edge and slides down the front face, so the robot rolls east as a
/// compact block (bounding-box area / `N` stays near 1.3). Slower than
/// [`hand_fast`]. Ternary mode behaves as binary (see [`hand_fast`]).
pub fn hand_shape(motion: MotionModel, observation: ObservationMode) -> RuleTable {
    Gait::HandShape.table(motion, observation)
}

fn fast_free() -> Vec<Rule> {
    vec![
        Rule::new(".x. / .@. / ...", Action::NE, "tuned exception"),
        Rule::new("..x / .@x / ..x", Action::N, "tuned exception"),
        Rule::new("..x / .@x / .x.", Action::N, "tuned exception"),
        Rule::new(".xx / .@x / .x.", Action::N, "tuned exception"),
        Rule::new("... / .@. / .xx", Action::NE, "tuned exception"),
        Rule::new(".x. / .@. / .xx", Action::NE, "tuned exception"),
        Rule::new("... / .@. / x..", Action::SE, "tuned exception"),
        Rule::new(".x. / .@. / x..", Action::NE, "tuned exception"),
        Rule::new("..x / .@x / xxx", Action::N, "tuned exception"),
        Rule::new("... / x@. / ...", Action::N, "tuned exception"),
        Rule::new(".x. / x@. / ...", Action::NE, "tuned exception"),
        Rule::new("... / x@x / ...", Action::N, "tuned exception"),
        Rule::new(".x. / x@. / .x.", Action::NE, "tuned exception"),
        Rule::new("..x / x@. / .x.", Action::N, "tuned exception"),
        Rule::new("..x / x@x / .x.", Action::NE, "tuned exception"),
        Rule::new(".x. / x@. / .xx", Action::NE, "tuned exception"),
        Rule::new("... / x@. / x..", Action::N, "tuned exception"),
        Rule::new(".x. / x@. / x..", Action::NE, "tuned exception"),
        Rule::new("..x / x@. / x..", Action::N, "tuned exception"),
        Rule::new("... / x@. / x.x", Action::E, "tuned exception"),
        Rule::new(".x. / x@. / x.x", Action::NE, "tuned exception"),
        Rule::new(".x. / x@. / xx.", Action::NE, "tuned exception"),
        Rule::new("..x / x@x / xx.", Action::N, "tuned exception"),
        Rule::new("... / x@. / xxx", Action::E, "tuned exception"),
        Rule::new(".x. / x@. / xxx", Action::NE, "tuned exception"),
        Rule::new("..x / x@. / xxx", Action::N, "tuned exception"),
        Rule::new("x.. / .@. / ...", Action::N, "tuned exception"),
        Rule::new("xx. / .@. / ...", Action::NE, "tuned exception"),
        Rule::new("x.x / .@x / ..x", Action::N, "tuned exception"),
        Rule::new("xx. / .@. / .x.", Action::NE, "tuned exception"),
        Rule::new("x.. / .@. / x..", Action::N, "tuned exception"),
        Rule::new("xx. / .@. / x..", Action::NE, "tuned exception"),
        Rule::new("xx. / .@. / xxx", Action::N, "tuned exception"),
        Rule::new("x.. / x@. / ...", Action::N, "tuned exception"),
        Rule::new("xx. / x@. / ...", Action::NE, "tuned exception"),
        Rule::new("x.. / x@x / ...", Action::N, "tuned exception"),
        Rule::new("x.. / x@. / ..x", Action::E, "tuned exception"),
        Rule::new("x.. / x@. / .x.", Action::N, "tuned exception"),
        Rule::new("xx. / x@. / .x.", Action::NE, "tuned exception"),
        Rule::new("x.x / x@. / .x.", Action::N, "tuned exception"),
        Rule::new("xx. / x@. / .xx", Action::NE, "tuned exception"),
        Rule::new("x.. / x@. / x..", Action::N, "tuned exception"),
        Rule::new("xx. / x@. / x..", Action::NE, "tuned exception"),
        Rule::new("x.x / x@. / x..", Action::N, "tuned exception"),
        Rule::new("x.. / x@x / x..", Action::N, "tuned exception"),
        Rule::new("x.x / x@x / x..", Action::N, "tuned exception"),
        Rule::new("xx. / x@. / xx.", Action::NE, "tuned exception"),
        Rule::new("xx. / x@. / xxx", Action::NE, "tuned exception"),
        Rule::new("x.x / x@. / xxx", Action::N, "tuned exception"),
        Rule::new("?.. / x@? / ???", Action::NE, "front of a pair: step up so the pair becomes a column"),
        Rule::new("??? / ?@. / ???", Action::E, "east when the way is free"),
        Rule::new("??. / ?@x / ???", Action::NE, "blocked: climb"),
        Rule::new("??? / ?@x / ??.", Action::SE, "blocked: descend"),
    ]
}

fn fast_sliding() -> Vec<Rule> {
    let mut rules = vec![
        Rule::new("... / .@x / ..x", Action::S, "tuned exception"),
        Rule::new(".xx / .@x / ..x", Action::S, "tuned exception"),
        Rule::new(".xx / .@. / .xx", Action::E, "tuned exception"),
        Rule::new("... / .@x / .xx", Action::N, "tuned exception"),
        Rule::new("..x / .@x / .xx", Action::NE, "tuned exception"),
        Rule::new(".xx / .@x / .xx", Action::N, "tuned exception"),
        Rule::new("..x / .@x / xxx", Action::NE, "tuned exception"),
        Rule::new("... / x@. / ...", Action::SW, "tuned exception"),
        Rule::new("... / x@. / x..", Action::S, "tuned exception"),
        Rule::new("... / x@x / x..", Action::SE, "tuned exception"),
        Rule::new("... / x@. / x.x", Action::S, "tuned exception"),
        Rule::new("... / x@x / x.x", Action::S, "tuned exception"),
        Rule::new("..x / x@x / x.x", Action::S, "tuned exception"),
        Rule::new("... / x@x / xxx", Action::NE, "tuned exception"),
        Rule::new("..x / x@x / xxx", Action::NE, "tuned exception"),
        Rule::new("xx. / .@. / xxx", Action::N, "tuned exception"),
        Rule::new("xx. / x@. / x..", Action::S, "tuned exception"),
        Rule::new("x.. / x@x / x.x", Action::S, "tuned exception"),
        Rule::new("x.x / x@x / x.x", Action::S, "tuned exception"),
        Rule::new("xx. / x@. / xx.", Action::SE, "tuned exception"),
        Rule::new("xxx / x@. / xx.", Action::SE, "tuned exception"),
        Rule::new("x.. / x@. / xxx", Action::E, "tuned exception"),
        Rule::new("xx. / x@. / xxx", Action::E, "tuned exception"),
        Rule::new("xxx / x@. / xxx", Action::E, "tuned exception"),
        Rule::new("x.. / x@x / xxx", Action::NE, "tuned exception"),
    ];
    rules.extend(tread_sliding());
    rules
}

fn tread_sliding() -> Vec<Rule> {
    vec![
        Rule::new("... / ?@. / ?xx", Action::E, "slide east along the top"),
        Rule::new("?.. / ?@. / ?x.", Action::SE, "over the front edge"),
        Rule::new("x.. / x@. / ?.?", Action::S, "down the front face"),
        Rule::new("?.. / .@x / ??x", Action::NE, "top of the back: roll over"),
        Rule::new("?.x / .@x / ???", Action::N, "up the back face"),
    ]
}

fn shape_free() -> Vec<Rule> {
    vec![
        Rule::new(".x. / .@. / ..x", Action::E, "tuned exception"),
        Rule::new("... / .@x / ..x", Action::SW, "tuned exception"),
        Rule::new("..x / .@x / ..x", Action::S, "tuned exception"),
        Rule::new(".xx / .@x / ..x", Action::S, "tuned exception"),
        Rule::new("... / .@. / .x.", Action::SE, "tuned exception"),
        Rule::new(".x. / .@x / .x.", Action::SE, "tuned exception"),
        Rule::new("..x / .@x / .x.", Action::NE, "tuned exception"),
        Rule::new("..x / .@x / .xx", Action::NE, "tuned exception"),
        Rule::new("... / .@x / x..", Action::S, "tuned exception"),
        Rule::new("... / .@. / x.x", Action::S, "tuned exception"),
        Rule::new("... / .@. / xx.", Action::SE, "tuned exception"),
        Rule::new("... / .@x / xx.", Action::SE, "tuned exception"),
        Rule::new(".x. / .@. / xxx", Action::E, "tuned exception"),
        Rule::new(".xx / .@. / xxx", Action::E, "tuned exception"),
        Rule::new("... / .@x / xxx", Action::NE, "tuned exception"),
        Rule::new(".x. / .@x / xxx", Action::NE, "tuned exception"),
        Rule::new("... / x@. / ...", Action::SW, "tuned exception"),
        Rule::new(".x. / x@. / ...", Action::SW, "tuned exception"),
        Rule::new("..x / x@. / ...", Action::N, "tuned exception"),
        Rule::new(".xx / x@. / ...", Action::SW, "tuned exception"),
        Rule::new(".x. / x@x / ...", Action::S, "tuned exception"),
        Rule::new(".xx / x@x / .x.", Action::SE, "tuned exception"),
        Rule::new(".x. / x@x / x..", Action::S, "tuned exception"),
        Rule::new("..x / x@x / x..", Action::S, "tuned exception"),
        Rule::new("... / x@. / xx.", Action::SE, "tuned exception"),
        Rule::new(".x. / x@. / xx.", Action::N, "tuned exception"),
        Rule::new("... / x@x / xx.", Action::SE, "tuned exception"),
        Rule::new("..x / x@x / xx.", Action::SE, "tuned exception"),
        Rule::new("..x / x@. / xxx", Action::E, "tuned exception"),
        Rule::new("x.. / .@x / .xx", Action::W, "tuned exception"),
        Rule::new("x.x / .@x / .xx", Action::W, "tuned exception"),
        Rule::new("x.. / .@. / xxx", Action::E, "tuned exception"),
        Rule::new("x.. / x@. / xx.", Action::E, "tuned exception"),
        Rule::new("xx. / x@. / xx.", Action::E, "tuned exception"),
        Rule::new("x.. / x@x / xx.", Action::SE, "tuned exception"),
        Rule::new("x.. / x@. / xxx", Action::E, "tuned exception"),
        Rule::new("??? / ?@. / x..", Action::S, "slide down the front face"),
        Rule::new("... / ?@. / ?x.", Action::E, "front column top: step over the edge"),
        Rule::new("... / ?@. / ?xx", Action::E, "the top row shifts east"),
        Rule::new("... / .@. / ?.x", Action::E, "top-back corner follows the row"),
        Rule::new("..x / .@x / ???", Action::N, "the back column rises"),
    ]
}

fn shape_sliding() -> Vec<Rule> {
    let mut rules = vec![
        Rule::new("... / .@x / ..x", Action::S, "tuned exception"),
        Rule::new("..x / .@x / ..x", Action::NE, "tuned exception"),
        Rule::new("... / .@x / .xx", Action::N, "tuned exception"),
        Rule::new("..x / .@x / .xx", Action::NE, "tuned exception"),
        Rule::new(".xx / .@x / .xx", Action::N, "tuned exception"),
        Rule::new("..x / .@x / xxx", Action::NE, "tuned exception"),
        Rule::new(".xx / .@x / xxx", Action::W, "tuned exception"),
        Rule::new("... / x@. / ...", Action::SW, "tuned exception"),
        Rule::new("... / x@. / x..", Action::S, "tuned exception"),
        Rule::new("xxx / .@. / xx.", Action::W, "tuned exception"),
        Rule::new("xx. / .@. / xxx", Action::W, "tuned exception"),
        Rule::new("xx. / x@. / x..", Action::S, "tuned exception"),
        Rule::new("xx. / x@. / xx.", Action::SE, "tuned exception"),
        Rule::new("x.. / x@. / xxx", Action::E, "tuned exception"),
        Rule::new("x.. / x@x / xxx", Action::NE, "tuned exception"),
    ];
    rules.extend(tread_sliding());
    rules
}
