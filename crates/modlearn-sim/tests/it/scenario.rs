//! Scenario files: what parses, and every refusal with its
//! `file:line:column: reason`.

use expect_test::{Expect, expect};
use modlearn_sim::{
    GroundMode, ModuleOrder, MotionModel, ObservationMode, Pos, Scenario, ScenarioError, ScenarioProblem, World,
    WorldConfig,
};

fn error(text: &str) -> ScenarioError {
    Scenario::parse("maps/bad.txt", text).expect_err("the scenario should be refused")
}

/// The refusal of `text`: its position, and its whole message.
fn check_error(text: &str, line: usize, column: usize, expect: Expect) -> ScenarioProblem {
    let e = error(text);
    assert_eq!((e.name.as_str(), e.line, e.column), ("maps/bad.txt", line, column), "{e}");
    expect.assert_eq(&e.to_string());
    e.problem
}

#[test]
fn a_full_scenario_parses() {
    let text = "// A wall east of a 3x2 robot.\n\
                motion = sliding\n\
                turns = 80\n\
                observation = ternary\n\
                ground = hidden\n\
                order = per-episode\n\
                \n\
                .........\n\
                ooo...#..\n\
                ooo...#..\n";
    let sc = Scenario::parse("wall.txt", text).unwrap();
    assert_eq!(sc.motion, Some(MotionModel::Sliding));
    assert_eq!(sc.turns, Some(80));
    assert_eq!(sc.observation, Some(ObservationMode::Ternary));
    assert_eq!(sc.ground, Some(GroundMode::Hidden));
    assert_eq!(sc.order, Some(ModuleOrder::PerEpisode));
    let mut modules = sc.modules.clone();
    modules.sort();
    let want: Vec<Pos> = [(0, 0), (0, 1), (1, 0), (1, 1), (2, 0), (2, 1)].map(|(x, y)| Pos::new(x, y)).to_vec();
    assert_eq!(modules, want);
    assert_eq!(sc.obstacles, vec![Pos::new(6, 1), Pos::new(6, 0)]);
    let world = World::new(WorldConfig::default(), &sc.obstacles, &sc.modules).unwrap();
    assert_eq!(world.picture(), ".........\n.ooo...#.\n.ooo...#.\n=========\n");

    // Settings left out stay `None`; `modules = N` places the default shape at `start`.
    let sc = Scenario::parse("course.txt", "modules = 5\nstart = 2\n......#\n").unwrap();
    assert_eq!((sc.motion, sc.turns), (None, None));
    let want: Vec<Pos> = [(2, 0), (3, 0), (4, 0), (2, 1), (3, 1)].map(|(x, y)| Pos::new(x, y)).to_vec();
    assert_eq!(sc.modules, want);
}

#[test]
fn unknown_character() {
    let p = check_error(
        "oo\nox\n",
        2,
        2,
        expect![
            "maps/bad.txt:2:2: unknown character 'x' (a map uses `o` module, `#` obstacle, `.` empty, `*` goal, `+` target, `@` module on a target)"
        ],
    );
    assert_eq!(p, ScenarioProblem::UnknownCharacter('x'));
}

#[test]
fn no_modules() {
    let p =
        check_error("...\n.#.\n", 1, 1, expect!["maps/bad.txt:1:1: no modules: draw some `o` or give `modules = N`"]);
    assert_eq!(p, ScenarioProblem::NoModules);
    check_error("motion = free\n", 1, 1, expect!["maps/bad.txt:1:1: no map lines"]);
}

#[test]
fn disconnected_robot_names_the_connectivity() {
    let p = check_error(
        "o.o\n",
        1,
        3,
        expect![
            "maps/bad.txt:1:3: the robot is disconnected: 2 pieces under the 8-neighbour (edge or corner) connectivity of the `free` model; this module is not in the largest"
        ],
    );
    assert_eq!(p, ScenarioProblem::Disconnected { motion: MotionModel::Free, pieces: 2 });
    // Touching at a corner is connected for `free`, not for `sliding`.
    assert!(Scenario::parse("ok.txt", "o.\n.o\n").is_ok());
    let p = check_error(
        "motion = sliding\no.\n.o\n",
        3,
        2,
        expect![
            "maps/bad.txt:3:2: the robot is disconnected: 2 pieces under the 4-neighbour (shared edge) connectivity of the `sliding` model; this module is not in the largest"
        ],
    );
    assert_eq!(p, ScenarioProblem::Disconnected { motion: MotionModel::Sliding, pieces: 2 });
    // A caller that overrides the model re-checks under its own.
    let sc = Scenario::parse("ok.txt", "o.\n.o\n").unwrap();
    assert_eq!(sc.check_connected(MotionModel::Sliding).unwrap_err().line, 2);
}

#[test]
fn module_overlapping_an_obstacle() {
    let p = check_error(
        "modules = 4\n\n.#..\n....\n",
        3,
        2,
        expect!["maps/bad.txt:3:2: a module of `modules = N` overlaps this obstacle"],
    );
    assert_eq!(p, ScenarioProblem::ModuleOnObstacle);
}

#[test]
fn ragged_rows() {
    let p = check_error(
        "ooo\noo\n",
        2,
        3,
        expect!["maps/bad.txt:2:3: ragged map: this row has 2 cells, the first row has 3"],
    );
    assert_eq!(p, ScenarioProblem::RaggedRow { width: 2, expected: 3 });
    check_error(
        "ooo\noooo\n",
        2,
        4,
        expect!["maps/bad.txt:2:4: ragged map: this row has 4 cells, the first row has 3"],
    );
}

#[test]
fn unknown_key() {
    let p = check_error(
        "speed = 3\noo\n",
        1,
        1,
        expect![
            "maps/bad.txt:1:1: unknown key `speed` (known: motion, turns, observation, ground, order, timing, task, sensors, modules, start)"
        ],
    );
    assert_eq!(p, ScenarioProblem::UnknownKey("speed".into()));
    check_error(
        "turns = 5\n  speed = 3\noo\n",
        2,
        3,
        expect![
            "maps/bad.txt:2:3: unknown key `speed` (known: motion, turns, observation, ground, order, timing, task, sensors, modules, start)"
        ],
    );
}

#[test]
fn bad_values() {
    check_error(
        "motion = diagonal\noo\n",
        1,
        10,
        expect!["maps/bad.txt:1:10: unknown motion model `diagonal` (expected one of: free, sliding)"],
    );
    check_error("turns = 0\noo\n", 1, 9, expect!["maps/bad.txt:1:9: turns must be a positive whole number, not `0`"]);
    check_error(
        "order =   shuffled\noo\n",
        1,
        11,
        expect!["maps/bad.txt:1:11: unknown module order `shuffled` (expected one of: random, fixed, per-episode)"],
    );
    check_error(
        "ground = glass\noo\n",
        1,
        10,
        expect!["maps/bad.txt:1:10: unknown ground mode `glass` (expected one of: solid, hidden)"],
    );
    check_error(
        "modules = many\n",
        1,
        11,
        expect!["maps/bad.txt:1:11: modules must be a positive whole number, not `many`"],
    );
}

#[test]
fn other_refusals() {
    check_error("turns = 5\nturns = 6\noo\n", 2, 1, expect!["maps/bad.txt:2:1: key `turns` given twice"]);
    check_error("oo\nturns = 6\n", 2, 1, expect!["maps/bad.txt:2:1: a `key = value` line after the map began"]);
    check_error(
        "modules = 2\noo\n",
        1,
        11,
        expect!["maps/bad.txt:1:11: the map draws modules and `modules = N` places a robot too"],
    );
}

/// The task cells of SPEC v3 section 13 in a map: `*` goal, `+` target,
/// `@` a module on a target; and the `task` and `sensors` header keys.
#[test]
fn task_cells_and_header_parse() {
    let text = "task = shape\nsensors = target,gradient8\n+++\n@@o\n";
    let sc = Scenario::parse("shape.txt", text).unwrap();
    assert_eq!(sc.task, Some(modlearn_sim::TaskKind::Shape));
    assert_eq!(sc.sensors.unwrap().to_string(), "target,gradient8");
    assert_eq!(sc.targets, [(0, 0), (0, 1), (1, 0), (1, 1), (2, 1)].map(|(x, y)| Pos::new(x, y)).to_vec());
    assert_eq!(sc.modules.len(), 3);
    let sc = Scenario::parse("reach.txt", "....*\nooo..\n").unwrap();
    assert_eq!((sc.goal, sc.task), (Some(Pos::new(4, 1)), None));
    check_error("..*\n*oo\n", 2, 1, expect!["maps/bad.txt:2:1: a second goal `*`: a `reach` world has one goal cell"]);
}

/// Target shapes a robot cannot hold, a goal inside an obstacle, and the
/// `target` sensor without the `shape` task: each refused, naming the cell.
#[test]
fn task_cells_that_do_not_fit_are_refused_with_their_cell() {
    use modlearn_sim::{Sensors, TaskCells, TaskKind};
    let check = |text: &str, task: TaskKind, sensors: &str| {
        let sc = Scenario::parse("maps/task.txt", text).unwrap();
        let config = WorldConfig { task, sensors: sensors.parse::<Sensors>().unwrap(), ..WorldConfig::default() };
        let cells = TaskCells { goal: sc.goal, targets: sc.targets.clone() };
        sc.check_task(&config, &cells, sc.modules.len()).map(|()| String::new()).unwrap_or_else(|e| e.to_string())
    };
    expect!["maps/task.txt:3:1: the `shape` task needs one target cell per module: 2 target cells for 3 modules"]
        .assert_eq(&check(".....\n.....\n++ooo\n", TaskKind::Shape, ""));
    expect!["maps/task.txt:1:4: the target shape is disconnected: 2 pieces under the 8-neighbour (edge or corner) connectivity of the `free` model, so no robot can hold it"]
        .assert_eq(&check("...+.\n.....\n++ooo\n", TaskKind::Shape, ""));
    expect!["maps/task.txt:1:1: the target shape is not stable under gravity: none of its cells rests on the ground or an obstacle"]
        .assert_eq(&check("+++\n...\nooo\n", TaskKind::Shape, ""));
    expect!["maps/task.txt:1:1: the `target` sensor senses target cells, which only the `shape` task has (this world's task is `reach`)"]
        .assert_eq(&check("...*\nooo.\n", TaskKind::Reach, "target"));
    expect!["maps/task.txt:1:1: the `reach` task needs a goal cell (`*` in the map, or a goal given)"]
        .assert_eq(&check("....\nooo.\n", TaskKind::Reach, ""));
    assert_eq!(check("++.\n@oo\n", TaskKind::Shape, "target,gradient4"), "");
}
