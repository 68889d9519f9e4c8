//! Hand-designed gaits for the modlearn world (SPEC section 8,
//! "hand-designed controllers"): deterministic rule tables that move a robot
//! east, to compare the learners against.
//!
//! A gait is written as an ordered list of readable [`Rule`]s: a 3×3
//! [`Pattern`] of the acting module's neighbourhood with wildcards (`o`
//! module, `.` empty, `#` obstacle or ground, `x` occupied by anything, `?`
//! anything) and an action. [`expand`] turns the list into a
//! [`modlearn_sim::RuleTable`] over every observation (first match wins;
//! unmatched observations do `Nop`), and [`draw_rules`] prints it as pictures.
//!
//! Two gaits, for both motion models and both observation modes ([`Gait`]):
//! [`hand_fast`], the fastest eastward gait we found with no shape constraint,
//! and [`hand_shape`], which keeps the robot a compact near-rectangle while it
//! moves east, in the spirit of the cellular-automaton locomotion rules of
//! Butler, Kotay, Rus and Tomita. [`measure`] runs a controller over many
//! episodes and reports the mean reward and how rectangular the robot stayed.
//! `docs/gaits.md` shows every rule and the measured rewards.
//!
//! ```
//! use modlearn_gaits::{hand_fast, measure};
//! use modlearn_sim::{MotionModel, ObservationMode, WorldConfig};
//!
//! let mut gait = hand_fast(MotionModel::Free, ObservationMode::Binary);
//! let m = measure(&mut gait, WorldConfig::default(), 9, 20, 1)?;
//! assert!(m.percent_of_t > 80.0);
//! # Ok::<(), modlearn_sim::SetupError>(())
//! ```
#![warn(missing_docs)]

#[cfg(test)]
mod built_gaits;
mod gaits;
mod measure;
mod pattern;
mod rulefile;

pub use gaits::{Gait, UnknownGait, hand_fast, hand_shape};
pub use measure::{Measurement, ShapeObserver, measure};
pub use pattern::{CellPattern, Pattern, PatternError, Rule, draw_rules, expand};
pub use rulefile::{RuleFileError, RuleSet, exact_pattern, parse};
