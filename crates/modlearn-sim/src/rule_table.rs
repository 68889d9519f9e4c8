//! Deterministic controllers: one action per observation.

use crate::config::ObservationMode;
use crate::episode::{Controller, Decision};
use crate::geometry::Action;
use crate::random::SimRng;
use crate::world::Observation;

/// A deterministic rule set `o ↦ a`; observations without a rule do `Nop`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RuleTable {
    mode: ObservationMode,
    actions: Vec<Option<Action>>,
}

impl RuleTable {
    /// A table with no rules for the given observation space.
    pub fn new(mode: ObservationMode) -> RuleTable {
        RuleTable { mode, actions: vec![None; mode.size()] }
    }

    /// The observation space.
    pub fn mode(&self) -> ObservationMode {
        self.mode
    }

    /// Sets the rule for `o` (panics if `o` is outside the observation space).
    pub fn set(&mut self, o: Observation, a: Action) {
        self.actions[o.index()] = Some(a);
    }

    /// The rule for `o`, if any.
    pub fn get(&self, o: Observation) -> Option<Action> {
        self.actions.get(o.index()).copied().flatten()
    }

    /// The action for `o`: its rule, or `Nop`.
    #[inline]
    pub fn action(&self, o: Observation) -> Action {
        self.get(o).unwrap_or(Action::Nop)
    }

    /// The rules, in observation order.
    pub fn rules(&self) -> impl Iterator<Item = (Observation, Action)> + '_ {
        self.actions.iter().enumerate().filter_map(|(i, a)| a.map(|a| (Observation(i as u32), a)))
    }

    /// The number of rules.
    pub fn len(&self) -> usize {
        self.actions.iter().filter(|a| a.is_some()).count()
    }

    /// Whether there are no rules.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl Controller for RuleTable {
    #[inline]
    fn act(&mut self, decision: &mut Decision<'_>, _rng: &mut SimRng) -> Action {
        self.action(decision.observation())
    }
}

/// A 3×3 picture of an observation: the module in the centre (`@`), its
/// neighbours as `o` module, `#` obstacle or ground, `.` empty (binary mode
/// cannot tell them apart and writes any occupied cell as `x`), and optionally the action's arrow in the
/// centre instead of `@`.
pub fn observation_picture(o: Observation, mode: ObservationMode, action: Option<Action>) -> [String; 3] {
    let d = o.digits(mode);
    let ch = |i: usize| match (d[i], mode) {
        (0, _) => '.',
        (_, ObservationMode::Binary) => 'x',
        (1, _) => 'o',
        _ => '#',
    };
    let centre = action.map(|a| a.arrow()).unwrap_or('@');
    // Rows from the top: NW N NE / W @ E / SW S SE.
    [
        [ch(7), ch(0), ch(1)].iter().collect(),
        [ch(6), centre, ch(2)].iter().collect(),
        [ch(5), ch(4), ch(3)].iter().collect(),
    ]
}
