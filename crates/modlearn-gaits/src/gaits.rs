//! The gaits.

use crate::pattern::{Rule, expand};
use crate::rulefile::RuleSet;
use modlearn_sim::{MotionModel, ObservationMode, RuleTable};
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
        self.rule_set(motion).rules
    }

    /// The gait's rule file for a motion model (`crates/modlearn-gaits/rules/`,
    /// embedded in the crate): the text `modlearn rules` prints and `rules:FILE` reads.
    pub const fn rule_file(self, motion: MotionModel) -> &'static str {
        match (self, motion) {
            (Gait::HandFast, MotionModel::Free) => include_str!("../rules/hand-fast-free.rules"),
            (Gait::HandFast, MotionModel::Sliding) => include_str!("../rules/hand-fast-sliding.rules"),
            (Gait::HandShape, MotionModel::Free) => include_str!("../rules/hand-shape-free.rules"),
            (Gait::HandShape, MotionModel::Sliding) => include_str!("../rules/hand-shape-sliding.rules"),
        }
    }

    /// The gait's rule file, parsed.
    pub fn rule_set(self, motion: MotionModel) -> RuleSet {
        match RuleSet::parse(self.rule_file(motion)) {
            Ok(set) => set,
            // The embedded files are read by the tests; a bad one is a build defect.
            Err(e) => panic!("the embedded rule file of {self}, {motion} is broken: {e}"),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::built_gaits;

    #[test]
    fn the_embedded_rule_files_are_the_code_built_gaits() {
        for gait in Gait::ALL {
            for motion in [MotionModel::Free, MotionModel::Sliding] {
                let built = built_gaits::rules(gait, motion);
                let set = gait.rule_set(motion);
                assert_eq!(set.motion, Some(motion));
                assert_eq!(set.rules, built, "{gait}, {motion}");
                for mode in [ObservationMode::Binary, ObservationMode::Ternary] {
                    assert_eq!(gait.table(motion, mode), expand(&built, mode), "{gait}, {motion}, {mode}");
                }
            }
        }
    }
}
