//! Why an analysis could not be done.

/// Why an analysis could not be done: a world or controller outside its
/// reach, or a state space larger than allowed.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum VerifyError {
    /// The world has obstacles.
    #[error(
        "the world has {0} obstacle cell(s): obstacles break translation invariance (SPEC section 12), so the exact analysis needs flat ground without obstacles"
    )]
    Obstacles(usize),
    /// Decision timing `turn-start`, which the analysis does not model.
    #[error(
        "decision timing turn-start is not analysed: the exact analysis follows SPEC section 12's sequential turns (observe just before acting); use --timing sequential"
    )]
    TurnStart,
    /// Too many or too few modules.
    #[error("the exact analysis handles 1 to {max} modules, not {0}", max = crate::MAX_MODULES)]
    Modules(usize),
    /// The controller cannot be analysed.
    #[error("{0}")]
    Controller(String),
    /// The state space is larger than allowed.
    #[error(
        "more than {limit} states (reached {reached} and still exploring): raise --max-states (under random order a turn-boundary state costs 2–5 KB of memory with its transitions) or analyse a smaller robot"
    )]
    TooManyStates {
        /// The limit.
        limit: usize,
        /// How many states were met when it was exceeded.
        reached: usize,
    },
    /// A robot spread over more than 16 columns or rows.
    #[error("the robot spread over more than 16 columns or rows, beyond the analysis's cell encoding")]
    TooWide,
    /// The simulator refused a shape (a defect: every analysed shape comes from the simulator).
    #[error("the simulator refused a shape: {0}")]
    Simulator(String),
    /// A defect of the analysis: its prediction and the simulator disagree.
    #[error("internal error of the analysis (please report it): {0}")]
    Internal(String),
}
