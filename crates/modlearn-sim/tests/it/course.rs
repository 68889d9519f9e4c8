//! Generated courses: deterministic per seed, always a valid scenario whose
//! features keep to their options, and impossible options refused.

use expect_test::expect;
use modlearn_sim::{CourseError, CourseKind, CourseOptions, Pos, Scenario, World, WorldConfig, generate_course};
use proptest::prelude::*;

fn range(max: u32) -> impl Strategy<Value = (u32, u32)> {
    (1..=max, 0..=max).prop_map(|(a, d)| (a, a + d))
}

fn options() -> impl Strategy<Value = CourseOptions> {
    (
        prop::sample::select(CourseKind::ALL.to_vec()),
        1usize..40,
        0u32..8,
        range(4),
        range(3),
        range(6),
        range(4),
        0u32..80,
    )
        .prop_map(|(kind, modules, run_up, step, feature_width, gap, clearance, extra)| {
            let robot = CourseOptions { modules, ..CourseOptions::default() }.robot_columns();
            CourseOptions {
                kind,
                modules,
                width: robot + run_up + 1 + extra,
                run_up,
                step,
                feature_width,
                gap,
                clearance,
            }
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn every_course_is_a_valid_scenario_within_its_options(o in options(), seed in any::<u64>()) {
        let c = generate_course(&o, seed).unwrap();
        prop_assert_eq!(&c, &generate_course(&o, seed).unwrap());
        let text = c.to_scenario();
        let sc = Scenario::parse("course.txt", &text).unwrap();
        let mut obstacles = sc.obstacles.clone();
        obstacles.sort_by_key(|p| (p.x, p.y));
        prop_assert_eq!(&obstacles, &c.obstacles);
        prop_assert_eq!(&sc.modules, &c.start_cells());
        prop_assert!(sc.observation.is_none(), "courses leave the encoding to the family");
        World::new(WorldConfig::default(), &sc.obstacles, &sc.modules).unwrap();
        let robot = o.robot_columns() as i32;
        let top = o.step.1.max(o.clearance.1 + 1) as i32;
        for p in &c.obstacles {
            prop_assert!(p.x >= robot + o.run_up as i32 && p.x < o.width as i32, "{:?}", p);
            prop_assert!(p.y >= 0 && p.y < top, "{:?}", p);
        }
        match o.kind {
            CourseKind::Flat => prop_assert!(c.obstacles.is_empty()),
            // The first feature always fits, at least in part.
            _ => prop_assert_eq!(c.obstacles.iter().map(|p| p.x).min(), Some(robot + o.run_up as i32)),
        }
        if matches!(o.kind, CourseKind::Steps | CourseKind::Irregular | CourseKind::Ramps | CourseKind::Walls) {
            // Ground-standing features: every obstacle column is solid from the ground up.
            for p in &c.obstacles {
                prop_assert!(p.y == 0 || c.obstacles.contains(&Pos::new(p.x, p.y - 1)), "{:?}", p);
            }
        }
        if o.kind == CourseKind::Overhang {
            prop_assert!(c.obstacles.iter().all(|p| p.y >= o.clearance.0 as i32 && p.y <= o.clearance.1 as i32));
        }
    }
}

#[test]
fn a_course_is_the_same_on_every_machine() {
    let o = CourseOptions { kind: CourseKind::Mixed, width: 40, ..CourseOptions::default() };
    expect![[r#"
        // A generated mixed course: 10 obstacle cells, at most 4 rows high
        // Made by: modlearn course --kind mixed --seed 7 --modules 9 --width 40 --run-up 4 --min-step 1 --max-step 2 --feature-width 1..2 --gap 3..6 --clearance 2..3
        modules = 9
        ..................................#.....
        .......................#................
        .......#.....#..........................
        .......#....###....#.......#............
    "#]]
    .assert_eq(&generate_course(&o, 7).unwrap().to_scenario());
}

#[test]
fn impossible_options_are_refused_with_the_reason() {
    let d = CourseOptions::default();
    let cases = [
        (CourseOptions { modules: 0, ..d }, "at least 1 module"),
        (CourseOptions { width: 7, ..d }, "the width must be at least 8"),
        (CourseOptions { step: (0, 2), ..d }, "step 0..2"),
        (CourseOptions { step: (3, 2), ..d }, "step 3..2"),
        (CourseOptions { gap: (0, 1), ..d }, "gap 0..1"),
        (CourseOptions { feature_width: (2, 1), ..d }, "feature width 2..1"),
        (CourseOptions { clearance: (0, 0), ..d }, "clearance 0..0"),
        (CourseOptions { step: (1, 500), ..d }, "at most 100 rows"),
        (CourseOptions { width: 20_000, ..d }, "10000 columns"),
    ];
    for (o, why) in cases {
        let e = generate_course(&o, 1).unwrap_err();
        assert!(e.to_string().contains(why), "{o:?}: {e}");
    }
    // Flat ground needs no room for obstacles.
    assert!(generate_course(&CourseOptions { kind: CourseKind::Flat, width: 1, ..d }, 1).is_ok());
    assert!(matches!("hills".parse::<CourseKind>(), Err(CourseError::UnknownKind(_))));
}
