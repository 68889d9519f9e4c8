//! The softmax stays finite and normalised for any parameters up to ±1e6.

use modlearn_learn::{BoltzmannTable, softmax};
use modlearn_sim::{ActionSet, rng_from_seed};
use proptest::prelude::*;

proptest! {
    #[test]
    fn softmax_is_a_distribution(
        theta in proptest::array::uniform9(-1e6f64..1e6),
        tau in 0.01f64..100.0,
        legal_bits in 0u16..512,
        seed in 0u64..1000,
    ) {
        let p = softmax(&theta, tau);
        prop_assert!(p.iter().all(|x| x.is_finite() && *x >= 0.0));
        prop_assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        let mut table = BoltzmannTable::from_theta(vec![theta], tau);
        prop_assert_eq!(table.probabilities(0), p);
        // Any mask that holds Nop.
        let legal = ActionSet::from_bits(legal_bits | 1 << 8);
        let q = table.masked_probabilities(0, legal);
        prop_assert!(q.iter().all(|x| x.is_finite() && *x >= 0.0));
        prop_assert!((q.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        let mut rng = rng_from_seed(seed);
        for _ in 0..20 {
            let a = table.sample(0, &mut rng);
            prop_assert!(p[a.index()] > 0.0);
            let (b, _) = table.sample_masked(0, legal, &mut rng);
            prop_assert!(legal.contains(b) && q[b.index()] > 0.0);
        }
    }
}
