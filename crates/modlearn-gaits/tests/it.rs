//! Integration tests of the gaits: pattern expansion, speed, shape and robustness.

use modlearn_gaits::{CellPattern, Gait, Pattern, Rule, expand, hand_fast, hand_shape, measure};
use modlearn_sim::{
    Action, GroundMode, MotionModel, Observation, ObservationMode, Pos, World, WorldConfig, default_shape,
    rng_from_seed,
};

fn obs(picture: &str, mode: ObservationMode) -> Observation {
    // A concrete neighbourhood: '.' 0, 'o' 1, '#' 2 (binary: '#' reads 1).
    let p: Vec<char> = picture.chars().filter(|c| !c.is_whitespace() && *c != '/').collect();
    let at = |r: usize, c: usize| p[r * 3 + c];
    let cells = [at(0, 1), at(0, 2), at(1, 2), at(2, 2), at(2, 1), at(2, 0), at(1, 0), at(0, 0)];
    let digits = cells.map(|c| match (c, mode) {
        ('.', _) => 0,
        ('o', _) => 1,
        ('#', ObservationMode::Binary) => 1,
        ('#', ObservationMode::Ternary) => 2,
        _ => panic!("bad cell {c}"),
    });
    Observation::from_digits(digits, mode)
}

#[test]
fn pattern_round_trips_through_its_picture() {
    let p = Pattern::parse("?.x / o@# / ..?").unwrap();
    assert_eq!(p.picture('@'), ["?.x".to_string(), "o@#".to_string(), "..?".to_string()]);
    assert_eq!(p.0[0], CellPattern::Empty); // N
    assert_eq!(p.0[1], CellPattern::Occupied); // NE
    assert_eq!(p.0[2], CellPattern::Solid); // E
    assert_eq!(p.0[6], CellPattern::Module); // W
    assert!(Pattern::parse("?.x / o@#").is_err());
    assert!(Pattern::parse("?.z / o@# / ...").is_err());
}

#[test]
fn expansion_counts_and_first_match_wins() {
    let rules =
        vec![Rule::new("??? / ?@. / ???", Action::E, "east"), Rule::new("??? / ???/ ???", Action::N, "else north")];
    for mode in [ObservationMode::Binary, ObservationMode::Ternary] {
        let t = expand(&rules, mode);
        assert_eq!(t.len(), mode.size());
        let e_count = t.rules().filter(|&(_, a)| a == Action::E).count();
        let per_cell = if mode == ObservationMode::Binary { 2 } else { 3 };
        assert_eq!(e_count, mode.size() / per_cell, "one cell fixed empty");
        assert_eq!(t.action(obs("... / .@. / ...", mode)), Action::E);
        assert_eq!(t.action(obs("... / .@o / ...", mode)), Action::N);
    }
}

#[test]
fn module_solid_and_occupied_by_mode() {
    let only = |p: &str| vec![Rule::new(p, Action::S, "")];
    let b = ObservationMode::Binary;
    let t = ObservationMode::Ternary;
    // Binary: 'o', '#', 'x' all mean occupied.
    for p in ["??? / ?@? / ?o?", "??? / ?@? / ?#?", "??? / ?@? / ?x?"] {
        assert_eq!(expand(&only(p), b).action(obs("... / .@. / .#.", b)), Action::S, "{p}");
    }
    // Ternary tells modules from ground.
    assert_eq!(expand(&only("??? / ?@? / ?o?"), t).action(obs("... / .@. / .#.", t)), Action::Nop);
    assert_eq!(expand(&only("??? / ?@? / ?#?"), t).action(obs("... / .@. / .#.", t)), Action::S);
    assert_eq!(expand(&only("??? / ?@? / ?x?"), t).action(obs("... / .@. / .o.", t)), Action::S);
    // Unmatched observations have no rule.
    assert!(expand(&only("... / .@. / ..."), b).get(obs("o.. / .@. / ...", b)).is_none());
}

#[test]
fn hand_fast_free_reaches_85_percent_at_nine_modules() {
    let mut table = hand_fast(MotionModel::Free, ObservationMode::Binary);
    let config = WorldConfig::default();
    for seed in [11, 12, 13] {
        let m = measure(&mut table, config, 9, 150, seed).unwrap();
        assert!(m.percent_of_t >= 85.0, "seed {seed}: {:.2} ({:.1}% of T)", m.mean, m.percent_of_t);
    }
}

#[test]
fn hand_shape_stays_compact() {
    for motion in [MotionModel::Free, MotionModel::Sliding] {
        let mut table = hand_shape(motion, ObservationMode::Binary);
        let config = WorldConfig { motion, ..WorldConfig::default() };
        let m = measure(&mut table, config, 9, 100, 5).unwrap();
        assert!(m.mean_area_ratio <= 1.6, "{motion}: mean area / N {:.2}", m.mean_area_ratio);
        assert!(m.max_area_ratio <= 3.5, "{motion}: max area / N {:.2}", m.max_area_ratio);
        assert!(m.mean > 0.0, "{motion}: the shape gait must move east, got {:.2}", m.mean);
    }
}

#[test]
fn every_gait_runs_for_every_size_model_and_mode() {
    for motion in [MotionModel::Free, MotionModel::Sliding] {
        for observation in [ObservationMode::Binary, ObservationMode::Ternary] {
            let config = WorldConfig { motion, observation, ground: GroundMode::Solid, ..WorldConfig::default() };
            for gait in Gait::ALL {
                let mut table = gait.table(motion, observation);
                assert_eq!(table.mode(), observation);
                for n in 2..=30 {
                    let mut world = World::new(config, &[], &default_shape(n, Pos::new(0, 0))).unwrap();
                    let mut rng = rng_from_seed(n as u64);
                    for _ in 0..2 {
                        let s = world.run_episode(&mut table, &mut rng, &mut ());
                        assert!(s.reward.abs() <= 50.0, "{gait} {motion} {observation} n={n}: {}", s.reward);
                        assert!(world.is_settled());
                    }
                }
            }
        }
    }
}

#[test]
fn gait_names_parse() {
    for g in Gait::ALL {
        assert_eq!(g.name().parse::<Gait>().unwrap(), g);
    }
    assert!("hand-slow".parse::<Gait>().is_err());
}
