//! Numbers stay finite, and sizes past the counters are refused.

use modlearn_learn::{Algo, LearnConfig, LearnError, Trainer, WorldSpec};
use modlearn_sim::WorldConfig;

#[test]
fn a_step_size_that_overflows_stops_the_run_at_that_episode() {
    let spec = WorldSpec::default_with(WorldConfig::default(), 9);
    for algo in [Algo::Gaps, Algo::Dgaps, Algo::Igaps] {
        let config = LearnConfig { algo, alpha: 1e308, ..LearnConfig::default() };
        let mut t = Trainer::new(&spec, &config, 3).unwrap();
        let ran = t.run(1000, |_| {});
        assert!(ran < 1000, "{algo}: ran all {ran} episodes");
        let Some(LearnError::Diverged { seed, episode, what, cause }) = t.diverged() else {
            panic!("{algo}: no divergence reported");
        };
        assert_eq!((seed, episode), (3, ran), "{algo}");
        assert!(what.contains("θ") && what.contains("observation"), "{what}");
        assert!(cause.contains("alpha = 1e308"), "{cause}");
        assert!(t.check_finite().is_err());
        // It runs no further, and its last good state is the checkpoint of
        // the episode before: that one resumes.
        assert_eq!(t.run(10, |_| {}), 0);
        let mut again = Trainer::new(&spec, &config, 3).unwrap();
        again.run(ran - 1, |_| {});
        assert!(again.diverged().is_none() && again.check_finite().is_ok(), "{algo}");
        let resumed = Trainer::builder(&spec, &config).resume(again.checkpoint()).unwrap();
        assert!(resumed.policy().validate().is_ok());
    }
}

#[test]
fn the_paper_runs_stay_finite_and_report_nothing() {
    let spec = WorldSpec::default_with(WorldConfig::default(), 4);
    for algo in Algo::ALL {
        let mut t = Trainer::new(&spec, &LearnConfig { algo, ..LearnConfig::default() }, 1).unwrap();
        assert_eq!(t.run(200, |_| {}), 200);
        assert!(t.diverged().is_none() && t.check_finite().is_ok(), "{algo}");
    }
}

#[test]
fn gaps_counters_bound_the_robot_times_the_episode() {
    // 2^16 modules × 2^16 turns = 2^32 visits of one table in one episode.
    let config = LearnConfig::default();
    let err = config.validate(1 << 16, 1 << 16).unwrap_err().to_string();
    assert!(err.contains("4294967296 visits") && err.contains("4294967295"), "{err}");
    assert!(config.validate((1 << 16) - 1, 1 << 16).is_ok());
    // DGAPS counts each module's visits apart: fine.
    let dgaps = LearnConfig { algo: Algo::Dgaps, ..LearnConfig::default() };
    assert!(dgaps.validate(1 << 16, 1 << 16).is_ok());
}

#[test]
fn a_table_notes_every_value_that_stops_being_finite() {
    use modlearn_learn::BoltzmannTable;
    let mut t = BoltzmannTable::new(4, 1.0);
    t.add_row(1, &[1e308; 9]);
    assert!(t.is_finite());
    t.add_row(1, &[1e308; 9]);
    assert!(!t.is_finite(), "1e308 + 1e308 overflows");
    let mut t = BoltzmannTable::new(4, 1.0);
    t.set_row(2, [0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    assert!(!t.is_finite());
    let mut theta = vec![[0.0; 9]; 4];
    assert!(BoltzmannTable::from_theta(theta.clone(), 1.0).is_finite());
    theta[3][8] = f64::INFINITY;
    assert!(!BoltzmannTable::from_theta(theta, 1.0).is_finite());
}
