//! Bad input: a clear error, no panic, nothing half-written.

use super::*;

#[test]
fn bad_learning_parameters() {
    let dir = temp_dir("bad");
    let out = dir.join("out");
    let o = p(&out);
    assert!(fails(&["train", "--algo", "sarsa", "--out", o]).contains("sarsa"));
    assert!(fails(&["train", "--alpha", "0", "--out", o]).contains("alpha"));
    assert!(fails(&["train", "--alpha", "-1", "--out", o]).contains("alpha"));
    assert!(fails(&["train", "--algo", "igaps", "--schedule", "2,5,4,9", "--out", o]).contains("increase"));
    assert!(fails(&["train", "--algo", "igaps", "--schedule", "2,3", "--out", o]).contains("end"));
    assert!(fails(&["train", "--seeds", "5..2", "--out", o]).contains("seed"));
    assert!(fails(&["train", "--shard", "2/2", "--out", o]).contains("shard"));
    assert!(!out.exists(), "nothing is written for a refused run");
}

#[test]
fn bad_config_file_names_file_line_and_field() {
    let dir = temp_dir("badcfg");
    let cfg = dir.join("c.toml");
    std::fs::write(&cfg, "[learn]\nalpha = 0.01\nalhpa = 3\n").unwrap();
    let err = fails(&["train", "--config", p(&cfg), "--out", p(&dir.join("o"))]);
    assert!(err.contains("c.toml:3:") && err.contains("alhpa"), "{err}");
    std::fs::write(&cfg, "[learn]\nalpha = \"fast\"\n").unwrap();
    let err = fails(&["train", "--config", p(&cfg), "--out", p(&dir.join("o"))]);
    assert!(err.contains("c.toml:2:"), "{err}");
}

#[test]
fn bad_policy_files() {
    let dir = temp_dir("badpolicy");
    let corrupt = dir.join("corrupt.json");
    std::fs::write(&corrupt, "{\"format\": \"modlearn-policy\", \"tables\": [").unwrap();
    let err = fails(&["eval", "--policy", p(&corrupt)]);
    assert!(err.contains("corrupt.json:1:"), "{err}");
    let out = dir.join("train");
    ok(&["train", "--episodes", "100", "-q", "--out", p(&out)]);
    let err = fails(&["eval", "--policy", p(&out.join("policy.json")), "--observation", "ternary"]);
    assert!(err.contains("binary") && err.contains("ternary"), "{err}");
    assert!(fails(&["run", "--controller", "telepathy"]).contains("telepathy"));
}

#[test]
fn impossible_robots_and_bad_scenarios_are_refused() {
    let dir = temp_dir("scen");
    let s = dir.join("s.txt");
    std::fs::write(&s, "o.o\n").unwrap();
    let err = fails(&["run", "--scenario", p(&s)]);
    assert!(err.contains("s.txt:1:") && err.contains("disconnected"), "{err}");
    std::fs::write(&s, "motion = walking\noo\n").unwrap();
    let err = fails(&["run", "--scenario", p(&s)]);
    assert!(err.contains("s.txt:1:") && err.contains("walking"), "{err}");
    std::fs::write(&s, "o.\n.o\n").unwrap();
    ok(&["run", "--scenario", p(&s), "--episodes", "2"]);
    let err = fails(&["run", "--scenario", p(&s), "--motion", "sliding"]);
    assert!(err.contains("4-neighbour"), "{err}");
    assert!(fails(&["run", "--modules", "0"]).contains("modules"));
    assert!(fails(&["run", "--scenario", p(&dir.join("missing.txt"))]).contains("missing.txt"));
}

#[test]
fn existing_output_is_never_overwritten() {
    let dir = temp_dir("exists");
    ok(&["train", "--episodes", "100", "-q", "--out", p(&dir)]);
    let before = std::fs::read(dir.join("summary.json")).unwrap();
    assert!(fails(&["train", "--episodes", "100", "--out", p(&dir)]).contains("--resume"));
    assert_eq!(before, std::fs::read(dir.join("summary.json")).unwrap());
}

/// Negative numbers reach the project's own checks (issue 26: `--modules -3`
/// used to be "unexpected argument '-3'").
#[test]
fn negative_numbers_reach_the_checks() {
    for (args, want) in [
        (&["run", "--modules", "-3"][..], "`-3` is not a robot size"),
        (&["run", "--turns", "-3"][..], "`-3` is not a number of turns"),
        (&["run", "--episodes", "-3"][..], "`-3` is not a number of episodes"),
        (&["train", "--episodes", "-3", "--out", "/nonexistent/x"][..], "`-3` is not a whole number of episodes"),
        (&["train", "--alpha-decay", "-3", "--out", "/nonexistent/x"][..], "`-3` is not a whole number"),
    ] {
        let err = fails(args);
        assert!(err.contains(want) && !err.contains("unexpected argument"), "{args:?}: {err}");
    }
    assert!(fails(&["train", "--alpha", "-1", "--out", "/nonexistent/x"]).contains("invalid alpha = -1"));
}

/// `run` says which controller ran in which world (issue 26: it named neither
/// the scenario nor the observations).
#[test]
fn run_names_the_controller_and_the_world() {
    let dir = temp_dir("names");
    let s = dir.join("course.txt");
    std::fs::write(&s, "turns = 20\nooo...#\nooo...#\n").unwrap();
    let out = ok(&["run", "--scenario", p(&s), "--episodes", "3"]);
    assert!(out.contains("of `random` on ") && out.contains("course.txt"), "{out}");
    assert!(out.contains("ternary observations"), "{out}");
    assert!(ok(&["run", "--episodes", "3"]).contains("on flat ground"));
}

/// A binary policy on an obstacle course names the way out (issue 26).
#[test]
fn a_binary_policy_on_a_ternary_world_names_the_conversion() {
    let dir = temp_dir("convert");
    let out = dir.join("train");
    ok(&["train", "--episodes", "100", "-q", "--out", p(&out)]);
    let s = dir.join("course.txt");
    std::fs::write(&s, "ooo...#\nooo...#\n").unwrap();
    let policy = format!("policy:{}", p(&out.join("policy.json")));
    let err = fails(&["run", "--controller", &policy, "--scenario", p(&s)]);
    assert!(err.contains("modlearn policy convert --to ternary"), "{err}");
}

/// Task worlds that cannot be (SPEC v3 section 13): each a clear error with
/// the file, line and column where there is one, and nothing written.
#[test]
fn bad_task_worlds_are_refused_and_nothing_is_written() {
    let dir = temp_dir("tasks");
    let s = dir.join("shape.txt");
    std::fs::write(&s, "task = shape\n......\nooo.++\nooo...\nooo...\n").unwrap();
    let out = dir.join("out");
    let err = fails(&["train", "--scenario", p(&s), "--out", p(&out)]);
    assert!(err.contains("shape.txt:3:5") && err.contains("2 target cells for 9 modules"), "{err}");
    assert!(!out.exists(), "nothing is written for a refused run");
    std::fs::write(&s, "..*..*\nooo...\n").unwrap();
    assert!(fails(&["run", "--scenario", p(&s)]).contains("shape.txt:1:6: a second goal"));
    assert!(fails(&["run", "--task", "reach"]).contains("needs a goal cell"));
    assert!(fails(&["run", "--sensors", "target"]).contains("only the `shape` task has"));
    assert!(fails(&["run", "--task", "reach", "--goal", "4,-1"]).contains("inside the ground"));
    let course = dir.join("reach.txt");
    std::fs::write(&course, "task = reach\n.....*\nooo...\n").unwrap();
    let trained = dir.join("reach");
    ok(&["train", "--scenario", p(&course), "--sensors", "gradient8", "-k", "100", "-q", "--out", p(&trained)]);
    let policy = p(&trained.join("policy.json")).to_string();
    let err = fails(&["eval", "--policy", &policy, "--task", "tower"]);
    assert!(err.contains("trained for the `reach` task") && err.contains("--task reach"), "{err}");
    let err = fails(&["eval", "--policy", &policy, "--scenario", p(&course), "--sensors", "none"]);
    assert!(err.contains("sensors gradient8") && err.contains("--sensors gradient8"), "{err}");
    let verify = fails(&["verify", "--controller", "hand-fast", "--task", "tower", "-n", "4"]);
    assert!(verify.contains("exact analysis is of locomotion"), "{verify}");
}
