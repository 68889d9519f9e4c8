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
