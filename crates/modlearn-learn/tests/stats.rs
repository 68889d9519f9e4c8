//! The statistics over seeds against values worked by hand (and by numpy /
//! scipy / rliable's definitions, quoted in each test).

use modlearn_learn::stats::{
    iqm, linspace, median, performance_profile, performance_profile_ci, probability_of_improvement,
    probability_of_improvement_ci, probability_of_improvement_tasks, quantile, stratified_bootstrap_ci,
};

#[test]
fn iqm_cuts_a_quarter_from_each_end() {
    // scipy.stats.trim_mean(range(1, 11), 0.25) == 5.5 (cuts 2 from each end).
    let ten: Vec<f64> = (1..=10).map(f64::from).collect();
    assert_eq!(iqm(&ten), Some(5.5));
    // An outlier in the outer quarter does not move the IQM.
    let mut spoiled = ten.clone();
    spoiled[9] = 1e9;
    assert_eq!(iqm(&spoiled), Some(5.5));
    // n < 4 cuts nothing: the plain mean.
    assert_eq!(iqm(&[1.0, 2.0, 6.0]), Some(3.0));
    // n = 5 cuts one from each end.
    assert_eq!(iqm(&[0.0, 1.0, 2.0, 3.0, 100.0]), Some(2.0));
    assert_eq!(iqm(&[]), None);
    assert!(iqm(&[1.0, f64::NAN]).unwrap().is_nan());
}

#[test]
fn median_and_quantile_follow_numpy() {
    assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
    assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), Some(2.5));
    // numpy.quantile([1, 2, 3, 4], 0.25) == 1.75, 0.5 == 2.5, 1.0 == 4.
    let v = [4.0, 2.0, 1.0, 3.0];
    assert_eq!(quantile(&v, 0.25), Some(1.75));
    assert_eq!(quantile(&v, 0.5), Some(2.5));
    assert_eq!(quantile(&v, 1.0), Some(4.0));
    assert_eq!(quantile(&v, 0.0), Some(1.0));
    assert_eq!(quantile(&v, 1.5), None);
    assert_eq!(quantile(&[], 0.5), None);
}

#[test]
fn probability_of_improvement_counts_pairs_and_half_ties() {
    assert_eq!(probability_of_improvement(&[2.0, 3.0], &[0.0, 1.0]), 1.0);
    assert_eq!(probability_of_improvement(&[0.0, 1.0], &[2.0, 3.0]), 0.0);
    assert_eq!(probability_of_improvement(&[1.0, 2.0], &[1.0, 2.0]), 0.5);
    // Pairs (1,0) win, (1,1) tie, (1,3) lose, (2,0) win, (2,1) win, (2,3) lose: (3 + ½) / 6.
    assert_eq!(probability_of_improvement(&[1.0, 2.0], &[0.0, 1.0, 3.0]), 3.5 / 6.0);
    assert!(probability_of_improvement(&[], &[1.0]).is_nan());
    // Over tasks: the mean of the per-task probabilities.
    let got = probability_of_improvement_tasks(&[&[2.0], &[0.0]], &[&[1.0], &[1.0]]);
    assert_eq!(got, Some(0.5));
    assert_eq!(probability_of_improvement_tasks(&[&[2.0]], &[]), None);
}

#[test]
fn bootstrap_intervals_bracket_the_point_and_are_reproducible() {
    let runs = [46.7, 46.8, 46.9, 46.7, 46.5, 46.6, 46.6, 46.9, 47.0, 46.7];
    let point = iqm(&runs).unwrap();
    let ci = |seed| stratified_bootstrap_ci(&[&runs], |x| iqm(x).unwrap(), 2000, 0.95, seed).unwrap();
    let (lo, hi) = ci(7);
    assert!(lo <= point && point <= hi && lo < hi, "{lo} {point} {hi}");
    assert!(lo >= 46.5 && hi <= 47.0);
    assert_eq!(ci(7), ci(7), "same seed, same bits");
    assert_ne!(ci(7), ci(8));
    // A wider confidence gives a wider interval from the same resamples.
    let (lo99, hi99) = stratified_bootstrap_ci(&[&runs], |x| iqm(x).unwrap(), 2000, 0.99, 7).unwrap();
    assert!(lo99 <= lo && hi <= hi99);
    // Constant scores: a point interval.
    assert_eq!(stratified_bootstrap_ci(&[&[3.0; 5]], |x| iqm(x).unwrap(), 100, 0.95, 1), Some((3.0, 3.0)));
    // Refusals.
    assert_eq!(stratified_bootstrap_ci(&[], |x| x[0], 100, 0.95, 1), None);
    assert_eq!(stratified_bootstrap_ci(&[&runs], |x| x[0], 0, 0.95, 1), None);
    assert_eq!(stratified_bootstrap_ci(&[&runs], |x| x[0], 10, 1.0, 1), None);
    assert_eq!(stratified_bootstrap_ci(&[&[1.0, f64::NAN]], |x| x[0], 10, 0.95, 1), None);
}

#[test]
fn strata_are_resampled_on_their_own() {
    // Two tasks of constant scores: every stratified resample has the same
    // pooled mean, so the interval is a point (a plain bootstrap would not be).
    let low = [0.0; 4];
    let high = [10.0; 4];
    let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
    assert_eq!(stratified_bootstrap_ci(&[&low, &high], mean, 500, 0.95, 3), Some((5.0, 5.0)));
}

#[test]
fn performance_profiles_step_down_at_each_score() {
    let scores = [1.0, 2.0, 3.0, 4.0];
    let thresholds = [0.0, 1.0, 2.5, 4.0];
    assert_eq!(performance_profile(&scores, &thresholds), vec![1.0, 0.75, 0.5, 0.0]);
    let bands = performance_profile_ci(&[&scores], &thresholds, 500, 0.95, 5).unwrap();
    assert_eq!(bands.len(), thresholds.len());
    assert_eq!(bands[0], (1.0, 1.0));
    assert_eq!(bands[3], (0.0, 0.0));
    for w in bands.windows(2) {
        assert!(w[1].0 <= w[0].0 && w[1].1 <= w[0].1, "bands do not increase: {bands:?}");
    }
    for ((lo, hi), p) in bands.iter().zip(performance_profile(&scores, &thresholds)) {
        assert!(*lo <= p && p <= *hi);
    }
}

#[test]
fn improvement_intervals_are_certain_for_separated_samples() {
    let better = [5.0, 6.0, 7.0];
    let worse = [1.0, 2.0, 3.0];
    assert_eq!(probability_of_improvement_ci(&[&better], &[&worse], 500, 0.95, 9), Some((1.0, 1.0)));
    let (lo, hi) = probability_of_improvement_ci(&[&[1.0, 3.0]], &[&[2.0, 2.5]], 500, 0.95, 9).unwrap();
    assert!(lo < 0.5 && hi > 0.5, "{lo} {hi}");
}

#[test]
fn linspace_includes_both_ends() {
    assert_eq!(linspace(0.0, 1.0, 5), vec![0.0, 0.25, 0.5, 0.75, 1.0]);
    assert_eq!(linspace(2.0, 3.0, 1), vec![2.0]);
    assert!(linspace(0.0, 1.0, 0).is_empty());
}
