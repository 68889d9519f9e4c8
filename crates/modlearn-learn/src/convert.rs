//! Converting a learned policy from binary to ternary observations
//! (`modlearn policy convert --to ternary`), so that flat-ground learning
//! carries over to worlds with obstacles and to mixed families.
//!
//! The mapping. A ternary observation reads each neighbour cell as empty (0),
//! module (1) or obstacle-or-ground (2); binary mode reads module and
//! obstacle-or-ground alike as occupied (1) (SPEC section 3). So every ternary
//! observation `t` has exactly one binary observation `b(t)`, the one binary
//! mode reads in the same situation: its digit `i` is 1 where `t`'s is 1 or 2.
//! The converted table's row `t` is the binary table's row `b(t)`.
//!
//! Hence the converted policy, in a world read in ternary, acts exactly as the
//! binary policy does in the same world read in binary, with or without
//! obstacles: it samples from the same row, so with the same generator the
//! episodes are identical (tested). Only a new learner can then tell a module
//! from an obstacle. Visit counts are copied the same way: row `t` gets the
//! visits of `b(t)` (how often training saw that binary situation).
//!
//! Ternary to binary would merge up to 256 ternary rows into one, so it is refused.

use modlearn_sim::{Observation, ObservationMode};

use crate::error::LearnError;
use crate::policy_file::{PolicyFile, PolicyTable};

/// The binary observation that binary mode reads where ternary mode reads `t`.
pub fn binary_of_ternary(t: Observation) -> Observation {
    let digits = t.digits(ObservationMode::Ternary).map(|d| u8::from(d != 0));
    Observation::from_digits(digits, ObservationMode::Binary)
}

/// `policy` with its tables indexed by `to` observations. Binary to ternary
/// as the module documentation says; the same mode returns the policy
/// unchanged; ternary to binary is refused.
pub fn convert_policy(policy: &PolicyFile, to: ObservationMode) -> Result<PolicyFile, LearnError> {
    policy.validate()?;
    match (policy.observation, to) {
        (from, to) if from == to => Ok(policy.clone()),
        (ObservationMode::Ternary, ObservationMode::Binary) => Err(LearnError::BadPolicy(
            "a ternary policy cannot become binary: one binary observation stands for up to 256 ternary ones, \
             which may want different actions"
                .to_string(),
        )),
        _ => {
            let map: Vec<usize> = (0..ObservationMode::Ternary.size())
                .map(|t| binary_of_ternary(Observation(t as u32)).index())
                .collect();
            let tables = policy
                .tables
                .iter()
                .map(|table| PolicyTable {
                    theta: map.iter().map(|&b| table.theta[b]).collect(),
                    visits: map.iter().map(|&b| table.visits[b]).collect(),
                })
                .collect();
            Ok(PolicyFile {
                observation: ObservationMode::Ternary,
                obs_size: ObservationMode::Ternary.size(),
                tables,
                ..policy.clone()
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_binary_observation_is_its_own_image() {
        // A ternary observation with no 2 reads the same cells as the binary one.
        for b in 0..256u32 {
            let digits = Observation(b).digits(ObservationMode::Binary);
            let t = Observation::from_digits(digits, ObservationMode::Ternary);
            assert_eq!(binary_of_ternary(t), Observation(b));
        }
        // Obstacle or ground (2) reads as occupied.
        let t = Observation::from_digits([2, 0, 1, 0, 2, 2, 0, 0], ObservationMode::Ternary);
        assert_eq!(binary_of_ternary(t), Observation::from_digits([1, 0, 1, 0, 1, 1, 0, 0], ObservationMode::Binary));
    }
}
