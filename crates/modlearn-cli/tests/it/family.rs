//! World families on the command line: single worlds unchanged, families
//! deterministic and resumable, configs that train again, per-world
//! evaluation, generated courses and policy conversion.

use super::*;
use serde_json::Value;

fn summary(dir: &Path) -> Value {
    let mut v: Value = serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
    for r in v["runs"].as_array_mut().unwrap() {
        let r = r.as_object_mut().unwrap();
        r.remove("wall_seconds");
        r.remove("actions_per_sec");
    }
    v
}

fn final_reward(dir: &Path) -> f64 {
    summary(dir)["runs"][0]["final_mean_reward"].as_f64().unwrap()
}

/// Single-world runs are bit for bit what they are without world families:
/// the final rewards of main at b397afe (before families were merged), for
/// every learner; `--preset best` with its per-world baselines included.
#[test]
fn single_world_runs_are_unchanged() {
    let base = temp_dir("golden");
    std::fs::write(base.join("course.txt"), "modules = 6\n........#...##....\n").unwrap();
    let course = base.join("course.txt");
    let cases: [(&str, &[&str], f64); 6] = [
        ("gaps", &[], 2.868148148148151),
        ("best", &["--preset", "best"], 5.55851851851852),
        ("dgaps", &["--preset", "best", "--algo", "dgaps", "--modules", "6"], 7.85111111111111),
        ("q", &["--algo", "qlearn", "--modules", "5"], 16.744666666666667),
        ("igaps", &["--algo", "igaps", "--modules", "4", "--stage-budget", "200"], 7.00833333333333),
        ("course", &["--preset", "best", "--scenario", p(&course)], 5.294722222222224),
    ];
    for (name, extra, expected) in cases {
        let dir = base.join(name);
        let mut args = vec!["train", "--episodes", "600", "--seed", "3", "-q", "--out", p(&dir)];
        args.extend_from_slice(extra);
        ok(&args);
        assert_eq!(final_reward(&dir).to_bits(), expected.to_bits(), "{name}: {}", final_reward(&dir));
        assert!(summary(&dir).get("family").is_none());
    }
}

/// Two courses and flat ground, for the family tests.
fn courses(base: &Path) -> PathBuf {
    let dir = base.join("courses");
    ok(&["course", "--kind", "steps", "--seeds", "1..2", "--modules", "4", "--width", "30", "--out", p(&dir)]);
    ok(&["course", "--kind", "flat", "--modules", "4", "--width", "30", "--out", p(&dir.join("flat.txt"))]);
    dir
}

fn family_args<'a>(courses: &'a str, out: &'a str) -> Vec<&'a str> {
    vec![
        "train",
        "--preset",
        "best",
        "--scenario",
        courses,
        "--modules",
        "3..4",
        "--turns",
        "20",
        "--episodes",
        "400",
        "--seeds",
        "1..2",
        "--checkpoint-every",
        "100",
        "-q",
        "--out",
        out,
    ]
}

#[test]
fn a_family_run_is_the_same_at_any_thread_count_and_resumes_exactly() {
    let base = temp_dir("family-run");
    let c = courses(&base);
    let (a, b, r) = (base.join("a"), base.join("b"), base.join("r"));
    let mut args = family_args(p(&c), p(&a));
    args.extend(["--threads", "1"]);
    ok(&args);
    let mut args = family_args(p(&c), p(&b));
    args.extend(["--threads", "2"]);
    ok(&args);
    assert_eq!(summary(&a), summary(&b));
    let family = summary(&a)["family"].as_array().unwrap().clone();
    // Every scenario × every size, scenario-major; files sorted by name.
    let worlds: Vec<(String, u64)> = family
        .iter()
        .map(|w| {
            (w["scenario"].as_str().unwrap().rsplit('/').next().unwrap().to_string(), w["modules"].as_u64().unwrap())
        })
        .collect();
    let expected: Vec<(String, u64)> = ["flat.txt", "steps-001.txt", "steps-002.txt"]
        .iter()
        .flat_map(|f| [(f.to_string(), 3), (f.to_string(), 4)])
        .collect();
    assert_eq!(worlds, expected);
    let config = std::fs::read_to_string(a.join("config.toml")).unwrap();
    assert!(config.contains("modules = \"3..4\"") && config.contains("observation = \"ternary\""), "{config}");
    assert!(config.contains("[[family]]"), "{config}");
    // Interrupted and resumed.
    let mut args = family_args(p(&c), p(&r));
    args.extend(["--stop-after", "200"]);
    assert_eq!(modlearn(&args).status.code(), Some(130));
    ok(&["train", "--resume", p(&r), "-q"]);
    assert_eq!(summary(&a), summary(&r));
    assert_eq!(std::fs::read(a.join("policy.json")).unwrap(), std::fs::read(r.join("policy.json")).unwrap());
}

#[test]
fn a_written_family_config_trains_again_from_anywhere() {
    let base = temp_dir("family-config");
    let c = courses(&base);
    let a = base.join("runs/a");
    ok(&family_args(p(&c), p(&a)));
    // The config names its scenarios relative to its own folder.
    let config = std::fs::read_to_string(a.join("config.toml")).unwrap();
    assert!(config.contains("\"../../courses/flat.txt\""), "{config}");
    let b = base.join("b");
    ok(&["train", "--config", p(&a.join("config.toml")), "-q", "--out", p(&b)]);
    assert_eq!(summary(&a)["runs"], summary(&b)["runs"]);
    // `[world]` lists written by hand.
    std::fs::write(
        base.join("c.toml"),
        "[world]\nmodules = [3, 4]\nturns = 20\nscenario = [\"courses\"]\n[learn]\nalpha = 0.01\n[run]\nepisodes = 200\n",
    )
    .unwrap();
    let d = base.join("d");
    ok(&["train", "--config", p(&base.join("c.toml")), "-q", "--out", p(&d)]);
    assert_eq!(summary(&d)["family"].as_array().unwrap().len(), 6);
}

#[test]
fn shards_of_a_family_merge_into_the_unsharded_run() {
    let base = temp_dir("family-shards");
    let c = courses(&base);
    let (a, s0, s1, m) = (base.join("a"), base.join("s0"), base.join("s1"), base.join("m"));
    ok(&family_args(p(&c), p(&a)));
    for (dir, shard) in [(&s0, "0/2"), (&s1, "1/2")] {
        let mut args = family_args(p(&c), p(dir));
        args.extend(["--shard", shard]);
        ok(&args);
    }
    ok(&["merge", p(&s0), p(&s1), "--out", p(&m)]);
    assert_eq!(summary(&a)["runs"], summary(&m)["runs"]);
    let config = std::fs::read_to_string(m.join("config.toml")).unwrap();
    assert!(config.contains("\"../courses/flat.txt\""), "{config}");
}

#[test]
fn families_are_refused_where_they_cannot_work() {
    let base = temp_dir("family-refusals");
    let c = courses(&base);
    let err =
        fails(&["train", "--algo", "igaps", "--modules", "3..5", "--episodes", "10", "--out", p(&base.join("x"))]);
    assert!(err.contains("IGAPS") && err.contains("size"), "{err}");
    std::fs::write(base.join("long.txt"), "turns = 80\nmodules = 4\n......#...\n").unwrap();
    let err = fails(&[
        "train",
        "--scenario",
        p(&c.join("flat.txt")),
        "--scenario",
        p(&base.join("long.txt")),
        "--out",
        p(&base.join("y")),
    ]);
    assert!(err.contains("turns = 50") && err.contains("turns = 80") && err.contains("--turns"), "{err}");
    std::fs::create_dir_all(base.join("empty")).unwrap();
    let err = fails(&["train", "--scenario", p(&base.join("empty")), "--out", p(&base.join("z"))]);
    assert!(err.contains("no scenario"), "{err}");
    let err = fails(&["show", "--modules", "3..4", "--svg", p(&base.join("a.svg"))]);
    assert!(err.contains("one world"), "{err}");
    let err = fails(&["run", "--modules", "3..4", "--trace", p(&base.join("t.jsonl"))]);
    assert!(err.contains("--trace"), "{err}");
    for bad in ["0", "5..3", "x"] {
        let err = fails(&["run", "--modules", bad]);
        assert!(err.contains(bad), "{err}");
    }
}

#[test]
fn eval_and_run_report_every_world_and_the_mean() {
    let base = temp_dir("family-eval");
    let c = courses(&base);
    let dir = base.join("t");
    ok(&["train", "--scenario", p(&c), "--turns", "20", "--episodes", "200", "-q", "--out", p(&dir)]);
    let policy = dir.join("policy.json");
    let out =
        ok(&["eval", "--policy", p(&policy), "--scenario", p(&c), "--modules", "3,4", "--episodes", "20", "--json"]);
    let rows: Value = serde_json::from_str(&out).unwrap();
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 3 * 2 + 1);
    for r in &rows[..6] {
        assert_eq!(r["row"], "world");
        for k in ["mean_reward", "std_reward", "percent_of_t"] {
            assert!(r[k].as_f64().unwrap().is_finite(), "{k}: {r}");
        }
        assert!(r["scenario"].is_string() && r["modules"].is_u64());
        assert_eq!(r["observation"], "ternary");
    }
    let mean = &rows[6];
    assert_eq!((mean["row"].as_str(), mean["worlds"].as_u64()), (Some("mean"), Some(6)));
    let avg = rows[..6].iter().map(|r| r["mean_reward"].as_f64().unwrap()).sum::<f64>() / 6.0;
    assert!((mean["mean_reward"].as_f64().unwrap() - avg).abs() < 1e-9);
    // A world's row is the single-world result for that world.
    let one: Value = serde_json::from_str(&ok(&[
        "eval",
        "--policy",
        p(&policy),
        "--scenario",
        p(&c.join("steps-002.txt")),
        "--modules",
        "4",
        "--episodes",
        "20",
        "--json",
    ]))
    .unwrap();
    assert_eq!(one["mean_reward"], rows[5]["mean_reward"]);
    let text = ok(&["run", "--controller", "hand-fast", "--modules", "4..6", "--episodes", "10"]);
    assert!(text.contains("mean of 3 worlds") && text.contains("flat ground"), "{text}");
}

#[test]
fn course_writes_valid_scenarios_and_refuses_impossible_options() {
    let base = temp_dir("course");
    let one = base.join("one.txt");
    ok(&["course", "--kind", "mixed", "--seed", "5", "--out", p(&one)]);
    let text = std::fs::read_to_string(&one).unwrap();
    assert!(text.starts_with("// A generated mixed course") && text.contains("modules = 9"), "{text}");
    assert_eq!(ok(&["course", "--kind", "mixed", "--seed", "5"]), text, "printed = written, and deterministic");
    ok(&["run", "--scenario", p(&one), "--episodes", "5"]);
    let dir = base.join("many");
    ok(&["course", "--kind", "overhang", "--seeds", "3..5", "--out", p(&dir)]);
    let mut names: Vec<String> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    assert_eq!(names, ["overhang-003.txt", "overhang-004.txt", "overhang-005.txt"]);
    for (args, why) in [
        (&["--width", "5"][..], "at least 8"),
        (&["--min-step", "3", "--max-step", "2"], "step 3..2"),
        (&["--gap", "4..2"], "gap 4..2"),
        (&["--kind", "hills"], "hills"),
        (&["--seeds", "1..3"], "--out"),
    ] {
        let mut a = vec!["course"];
        a.extend_from_slice(args);
        let err = fails(&a);
        assert!(err.contains(why), "{args:?}: {err}");
    }
}

/// Reach courses (issue 23): one per seed into a folder, each a reach world
/// that `run` and `show` take; flags of the other family are refused.
#[test]
fn course_writes_reach_courses_that_run_and_show() {
    let base = temp_dir("reach-course");
    let dir = base.join("reach");
    ok(&["course", "--kind", "reach", "--seeds", "1..20", "--out", p(&dir)]);
    let mut names: Vec<String> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    assert_eq!(names, (1..=20).map(|s| format!("reach-{s:03}.txt")).collect::<Vec<_>>());
    let mut kinds = std::collections::BTreeSet::new();
    for name in &names {
        let text = std::fs::read_to_string(dir.join(name)).unwrap();
        assert!(text.contains("\ntask = reach\nturns = 80\nmodules = 9\n") && text.contains('*'), "{text}");
        let seed = name[6..9].trim_start_matches('0');
        assert_eq!(ok(&["course", "--kind", "reach", "--seed", seed]), text, "printed = written, and deterministic");
        kinds.insert(text.split(", on ").nth(1).unwrap().split(['(', '\n']).next().unwrap().trim().to_string());
    }
    assert_eq!(kinds.len(), 4, "ledge, step, wall and flat: {kinds:?}");
    let out = ok(&["run", "--scenario", p(&dir), "--controller", "hand-fast", "--episodes", "1", "--json"]);
    let rows: Vec<serde_json::Value> = serde_json::from_str(&out).unwrap();
    assert_eq!(rows.len(), 21, "20 worlds and their mean");
    let one = dir.join("reach-004.txt");
    let html = base.join("reach.html");
    let shown = modlearn(&["show", "--scenario", p(&one), "--controller", "hand-fast", "--html", p(&html)]);
    assert!(shown.status.success(), "{}", String::from_utf8_lossy(&shown.stderr));
    let said = String::from_utf8_lossy(&shown.stderr);
    assert!(said.contains("the reach episode "), "{said}");
    assert!(std::fs::read_to_string(&html).unwrap().contains("\"task\":\"reach\""));
    for (args, why) in [
        (&["--kind", "reach-step", "--goal-up", "0"][..], "reach-step: the goal stands at least 1 row up"),
        (&["--kind", "reach-wall", "--goal-east", "2"], "at least 3 columns east"),
        (&["--kind", "reach", "--width", "30"], "--width shapes terrain courses"),
        (&["--kind", "walls", "--goal-up", "1..2"], "--goal-up is for reach courses"),
    ] {
        let mut a = vec!["course"];
        a.extend_from_slice(args);
        let err = fails(&a);
        assert!(err.contains(why), "{args:?}: {err}");
    }
}

/// `policy convert`: a binary policy, converted, gives the same rewards on
/// a course as the binary one reading the course in binary.
#[test]
fn a_converted_policy_evaluates_as_the_binary_one() {
    let base = temp_dir("convert");
    let c = courses(&base);
    let dir = base.join("flat");
    ok(&["train", "--preset", "best", "--modules", "4", "--turns", "20", "--episodes", "300", "-q", "--out", p(&dir)]);
    let (bin, ter) = (dir.join("policy.json"), base.join("ternary.json"));
    ok(&["policy", "convert", "--to", "ternary", p(&bin), p(&ter)]);
    let course = c.join("steps-001.txt");
    let eval = |policy: &Path, observation: &str| -> Value {
        serde_json::from_str(&ok(&[
            "eval",
            "--policy",
            p(policy),
            "--scenario",
            p(&course),
            "--observation",
            observation,
            "--episodes",
            "50",
            "--json",
        ]))
        .unwrap()
    };
    let (b, t) = (eval(&bin, "binary"), eval(&ter, "ternary"));
    assert_eq!(
        (b["mean_reward"].clone(), b["std_reward"].clone()),
        (t["mean_reward"].clone(), t["std_reward"].clone())
    );
    let err = fails(&["eval", "--policy", p(&bin), "--scenario", p(&course), "--observation", "ternary"]);
    assert!(err.contains("binary"), "{err}");
    let err = fails(&["policy", "convert", "--to", "ternary", p(&ter), p(&base.join("again.json"))]);
    assert!(err.contains("already"), "{err}");
    let err = fails(&["policy", "convert", "--to", "binary", p(&ter), p(&base.join("back.json"))]);
    assert!(err.contains("256"), "{err}");
}
