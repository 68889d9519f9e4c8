//! Data-driven snapshots of every rule of SPEC sections 3–5: a picture in
//! (a scenario map, the mover drawn `@`), an action, a picture out.
//!
//! Pictures out are [`World::picture`]: `o` module, `@` the mover, `#`
//! obstacle, `.` empty, one cell of border, `=` the ground under `y = 0`.
//! Run with `UPDATE_EXPECT=1` to rewrite the expectations after a deliberate
//! change, then read the diff.

use crate::support::{picture_marking, ref_observe, ref_step, world_from_picture};
use expect_test::{Expect, expect};
use modlearn_sim::{Action, GroundMode, ModuleId, ObservationMode, Pos, World};
use std::collections::HashSet;

/// Module `@` of `before` tries `action`; the result, as a line and a picture.
/// Also checks that `is_possible` predicted the outcome and that the plain
/// reference model agrees.
fn outcome(before: &str, action: Action) -> String {
    let mut world = world_from_picture(before);
    let mover = ModuleId(0);
    let obstacles: HashSet<Pos> = world.obstacles().iter().copied().collect();
    let cells = world.positions().to_vec();
    let predicted = world.is_possible(mover, action);
    let ((ref_moved, _, ref_fall), _) = ref_step(world.config().motion, &obstacles, &cells, 0, action);
    let out = world.try_move(mover, action);
    assert_eq!(predicted, out.moved || action == Action::Nop, "is_possible disagrees with try_move");
    assert_eq!((out.moved, out.fall), (ref_moved, ref_fall), "the reference model disagrees");
    let verdict = match (action, out.moved, out.fall) {
        (Action::Nop, ..) => "nothing to do".to_string(),
        (_, false, _) => "refused".to_string(),
        (_, true, 0) => format!("moved {} -> {}", out.from, out.to),
        (_, true, f) => format!("moved {} -> {}, then the robot fell {f} row(s)", out.from, out.to),
    };
    format!("{} {action}: {verdict}\n{}", world.config().motion, picture_marking(&world, mover))
}

/// A snapshot: [`outcome`] against an `expect!` literal.
fn check(before: &str, action: Action, expect: Expect) {
    expect.assert_eq(&outcome(before, action));
}

// --- sliding: straight moves need a substrate ------------------------------

#[test]
fn sliding_straight_along_modules_below() {
    check(
        "
        motion = sliding
        @..
        oo.
        ",
        Action::E,
        expect![[r#"
            sliding E: moved (0, 1) -> (1, 1)
            ....
            ..@.
            .oo.
            ====
        "#]],
    );
    check(
        "
        motion = sliding
        ..@
        .oo
        ",
        Action::W,
        expect![[r#"
            sliding W: moved (2, 1) -> (1, 1)
            ....
            .@..
            .oo.
            ====
        "#]],
    );
}

#[test]
fn sliding_straight_along_modules_above() {
    check(
        "
        motion = sliding
        ooo.
        o@..
        ",
        Action::E,
        expect![[r#"
            sliding E: moved (1, 0) -> (2, 0)
            .....
            .ooo.
            .o.@.
            =====
        "#]],
    );
}

#[test]
fn sliding_straight_up_a_wall_on_either_side() {
    check(
        "
        motion = sliding
        .o
        @o
        ",
        Action::N,
        expect![[r#"
            sliding N: moved (0, 0) -> (0, 1)
            ....
            .@o.
            ..o.
            ====
        "#]],
    );
    check(
        "
        motion = sliding
        o.
        o@
        ",
        Action::N,
        expect![[r#"
            sliding N: moved (1, 0) -> (1, 1)
            ....
            .o@.
            .o..
            ====
        "#]],
    );
}

#[test]
fn sliding_straight_without_substrate_is_refused() {
    // Above the mover a module, above the target none; below both the
    // ground, which is never a substrate. The robot would stay connected,
    // so only the missing substrate refuses the move; `free` allows it.
    let picture = "
        motion = sliding
        ooo
        o.o
        @.o
    ";
    check(
        picture,
        Action::E,
        expect![[r#"
            sliding E: refused
            .....
            .ooo.
            .o.o.
            .@.o.
            =====
        "#]],
    );
    check(
        &picture.replace("sliding", "free"),
        Action::E,
        expect![[r#"
            free E: moved (0, 0) -> (1, 0)
            .....
            .ooo.
            .o.o.
            ..@o.
            =====
        "#]],
    );
}

#[test]
fn sliding_straight_along_obstacles_is_refused() {
    // An obstacle wall east of the mover and target is no substrate; the
    // west side has a module beside the mover only.
    let picture = "
        motion = sliding
        ooo.
        o..#
        oo@#
    ";
    check(
        picture,
        Action::N,
        expect![[r#"
            sliding N: refused
            ......
            .ooo..
            .o..#.
            .oo@#.
            ======
        "#]],
    );
    check(
        &picture.replace("sliding", "free"),
        Action::N,
        expect![[r#"
            free N: moved (2, 0) -> (2, 1)
            ......
            .ooo..
            .o.@#.
            .oo.#.
            ======
        "#]],
    );
}

// --- sliding: diagonal moves are convex transitions around a pivot ---------

#[test]
fn sliding_convex_transition_around_a_pivot() {
    check(
        "
        motion = sliding
        @o.
        ",
        Action::NE,
        expect![[r#"
            sliding NE: moved (0, 0) -> (1, 1)
            ...
            .@.
            .o.
            ===
        "#]],
    );
    check(
        "
        motion = sliding
        .@.
        oo.
        ",
        Action::SE,
        expect![[r#"
            sliding SE: moved (1, 1) -> (2, 0)
            .....
            .oo@.
            =====
        "#]],
    );
}

#[test]
fn sliding_convex_transition_without_pivot_is_refused() {
    // Neither cell beside both ends holds a module; the robot would stay
    // connected through the target's east neighbour, and `free` allows it.
    let picture = "
        motion = sliding
        oooo
        o..o
        o@.o
    ";
    check(
        picture,
        Action::NE,
        expect![[r#"
            sliding NE: refused
            ......
            .oooo.
            .o..o.
            .o@.o.
            ======
        "#]],
    );
    check(
        &picture.replace("sliding", "free"),
        Action::NE,
        expect![[r#"
            free NE: moved (1, 0) -> (2, 1)
            ......
            .oooo.
            .o.@o.
            .o..o.
            ======
        "#]],
    );
}

#[test]
fn sliding_convex_transition_cannot_squeeze() {
    // Both cells beside both ends are full: no squeezing between them,
    // whether the second is a module or an obstacle.
    check(
        "
        motion = sliding
        o.
        @o
        ",
        Action::NE,
        expect![[r#"
            sliding NE: refused
            ....
            .o..
            .@o.
            ====
        "#]],
    );
    check(
        "
        motion = sliding
        #.
        @o
        ",
        Action::NE,
        expect![[r#"
            sliding NE: refused
            ....
            .#..
            .@o.
            ====
        "#]],
    );
    // The ground can only be beside both ends of a move into the ground,
    // which no model allows (the target is not empty).
    check(
        "
        motion = sliding
        @o
        ",
        Action::SE,
        expect![[r#"
            sliding SE: refused
            ....
            .@o.
            ====
        "#]],
    );
}

// --- free: any move that keeps the robot one piece -------------------------

#[test]
fn free_move_that_would_disconnect_is_refused() {
    check(
        "
        oo@oo
        ",
        Action::NE,
        expect![[r#"
            free NE: refused
            .......
            .oo@oo.
            =======
        "#]],
    );
    // The same module may go up: its new cell touches both halves at a corner.
    check(
        "
        oo@oo
        ",
        Action::N,
        expect![[r#"
            free N: moved (2, 0) -> (2, 1)
            .......
            ...@...
            .oo.oo.
            =======
        "#]],
    );
}

#[test]
fn free_mover_must_stay_attached() {
    check(
        "
        o@.
        ",
        Action::E,
        expect![[r#"
            free E: refused
            ....
            .o@.
            ====
        "#]],
    );
    // A robot of one module cannot move at all.
    for a in Action::ALL {
        let mut world = world_from_picture("@");
        assert!(!world.try_move(ModuleId(0), a).moved, "{a}");
    }
}

// --- both models: the target must be empty ----------------------------------

#[test]
fn move_into_a_module_an_obstacle_or_the_ground_is_refused() {
    for motion in ["free", "sliding"] {
        let module = format!("motion = {motion}\no.\n@o\n");
        let obstacle = format!("motion = {motion}\no.\n@#\n");
        let refused = |action: Action, picture: &str| format!("{motion} {action}: refused\n{picture}");
        assert_eq!(outcome(&module, Action::E), refused(Action::E, "....\n.o..\n.@o.\n====\n"));
        assert_eq!(outcome(&obstacle, Action::E), refused(Action::E, "....\n.o..\n.@#.\n====\n"));
        for a in [Action::S, Action::SE, Action::SW] {
            assert_eq!(outcome(&module, a), refused(a, "....\n.o..\n.@o.\n====\n"));
        }
    }
}

// --- gravity ----------------------------------------------------------------

#[test]
fn robot_falls_after_the_move_that_removed_its_last_support() {
    // Onto the obstacle again, one row down.
    check(
        "
        oo.
        o@.
        .#.
        ...
        ",
        Action::E,
        expect![[r#"
            free E: moved (1, 2) -> (2, 2), then the robot fell 1 row(s)
            .....
            .oo..
            .o#@.
            .....
            =====
        "#]],
    );
    // All the way to the ground.
    check(
        "
        @o
        #.
        ..
        ",
        Action::NE,
        expect![[r#"
            free NE: moved (0, 2) -> (1, 3), then the robot fell 2 row(s)
            ....
            .#@.
            ..o.
            ====
        "#]],
    );
    // Sliding: climbing off the ledge lifts the last module off it.
    check(
        "
        motion = sliding
        .o
        @o
        #.
        ..
        ",
        Action::N,
        expect![[r#"
            sliding N: moved (0, 2) -> (0, 3), then the robot fell 1 row(s)
            ....
            .@o.
            .#o.
            ....
            ====
        "#]],
    );
}

#[test]
fn scenario_robot_in_the_air_falls_before_the_first_turn() {
    let check_start = |scenario: &str, expect: Expect| {
        let world = world_from_picture(scenario);
        expect.assert_eq(&world.picture());
    };
    check_start(
        "
        .oo.
        .oo.
        ....
        ....
        ",
        expect![[r#"
            ....
            .oo.
            .oo.
            ====
        "#]],
    );
    check_start(
        "
        ooo..
        .o...
        .....
        ..#..
        .....
        ",
        expect![[r#"
            .....
            .ooo.
            ..o#.
            .....
            =====
        "#]],
    );
}

// --- NOP ----------------------------------------------------------------------

#[test]
fn nop_always_succeeds_and_changes_nothing() {
    check(
        "
        oo
        @o
        ",
        Action::Nop,
        expect![[r#"
            free NOP: nothing to do
            ....
            .oo.
            .@o.
            ====
        "#]],
    );
    let mut single = world_from_picture("@");
    assert!(single.is_possible(ModuleId(0), Action::Nop));
    assert_eq!(single.try_move(ModuleId(0), Action::Nop).to, Pos::new(0, 0));
}

// --- observations (SPEC section 3) ----------------------------------------

/// Module `@`'s observation in every mode, with its digits N, NE, …, NW.
fn check_obs(picture: &str, expect: Expect) {
    let mut out = String::new();
    for observation in [ObservationMode::Binary, ObservationMode::Ternary] {
        for ground in [GroundMode::Solid, GroundMode::Hidden] {
            let base = world_from_picture(picture);
            let config = modlearn_sim::WorldConfig { observation, ground, ..*base.config() };
            let mut world = World::new(config, base.obstacles(), base.start_cells()).unwrap();
            world.reset_to(base.positions()).unwrap();
            let o = world.observe(ModuleId(0));
            let obstacles: HashSet<Pos> = world.obstacles().iter().copied().collect();
            assert_eq!(o.0, ref_observe(world.positions(), &obstacles, 0, observation, ground));
            let digits = o.digits(observation);
            let named: Vec<String> = digits
                .iter()
                .zip(["N", "NE", "E", "SE", "S", "SW", "W", "NW"])
                .map(|(d, n)| format!("{n}{d}"))
                .collect();
            out += &format!("{:<7} {:<6} {:>4} = {}\n", observation.name(), ground.name(), o.0, named.join(" "));
        }
    }
    expect.assert_eq(&out);
}

#[test]
fn ground_reads_as_one_in_binary_two_in_ternary_zero_when_hidden() {
    check_obs(
        "
        @o
        ",
        expect![[r#"
            binary  solid    60 = N0 NE0 E1 SE1 S1 SW1 W0 NW0
            binary  hidden    4 = N0 NE0 E1 SE0 S0 SW0 W0 NW0
            ternary solid   711 = N0 NE0 E1 SE2 S2 SW2 W0 NW0
            ternary hidden    9 = N0 NE0 E1 SE0 S0 SW0 W0 NW0
        "#]],
    );
}

#[test]
fn obstacles_read_like_ground_but_are_never_hidden() {
    check_obs(
        "
        o.#
        o@o
        ooo
        ",
        expect![[r#"
            binary  solid   254 = N0 NE1 E1 SE1 S1 SW1 W1 NW1
            binary  hidden  254 = N0 NE1 E1 SE1 S1 SW1 W1 NW1
            ternary solid  3282 = N0 NE2 E1 SE1 S1 SW1 W1 NW1
            ternary hidden 3282 = N0 NE2 E1 SE1 S1 SW1 W1 NW1
        "#]],
    );
}

// --- a new world is ready to use ----------------------------------------------

#[test]
fn a_new_world_holds_its_robot_before_any_reset() {
    // `World::new` places module `i` at the `i`-th start cell; observing and
    // moving must see the robot before the first `reset`.
    let mut world =
        World::new(modlearn_sim::WorldConfig::default(), &[], &modlearn_sim::default_shape(2, Pos::new(0, 0))).unwrap();
    let expect_obs = ref_observe(world.positions(), &HashSet::new(), 0, ObservationMode::Binary, GroundMode::Solid);
    assert_eq!(world.observe(ModuleId(0)).0, expect_obs, "module 1 east of module 0 is not seen");
    assert_eq!(world.lattice().cell(Pos::new(1, 0)), modlearn_sim::Cell::Module);
    assert!(world.try_move(ModuleId(0), Action::N).moved, "module 0 can climb onto module 1's corner");
    assert!(world.is_settled());
}
