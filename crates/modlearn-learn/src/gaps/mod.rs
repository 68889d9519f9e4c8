//! GAPS and distributed GAPS (SPEC section 8; the paper's Algorithms 1 and
//! 2): the update's options ([`options`]), a learner's clock and baseline
//! ([`state`]), the centralised learner ([`central`]) and the distributed one
//! ([`distributed`]).

mod central;
mod distributed;
mod options;
mod state;

pub use central::Gaps;
pub use distributed::{Comm, Dgaps, DgapsReward};
pub use options::GapsOptions;
pub use state::LearnerState;
