//! Training: determinism across threads, resume, shards.

use super::*;
use serde_json::Value;

fn summary_without_timing(dir: &Path) -> Value {
    let mut v: Value = serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
    for r in v["runs"].as_array_mut().unwrap() {
        let r = r.as_object_mut().unwrap();
        r.remove("wall_seconds");
        r.remove("actions_per_sec");
    }
    v
}

fn train(dir: &Path, extra: &[&str]) {
    let mut args =
        vec!["train", "--episodes", "600", "--seeds", "1..3", "--checkpoint-every", "200", "-q", "--out", p(dir)];
    args.extend_from_slice(extra);
    ok(&args);
}

#[test]
fn same_results_at_any_thread_count() {
    let base = temp_dir("threads");
    let (a, b) = (base.join("a"), base.join("b"));
    train(&a, &["--threads", "1"]);
    train(&b, &["--threads", "2"]);
    assert_eq!(summary_without_timing(&a), summary_without_timing(&b));
    for f in ["curve.csv", "policy.json", "config.toml"] {
        let (x, y) = (std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap());
        if f == "config.toml" {
            // Only the thread count differs.
            assert_ne!(x, y);
        } else {
            assert_eq!(x, y, "{f}");
        }
    }
}

#[test]
fn resume_equals_an_uninterrupted_run() {
    for algo in ["gaps", "dgaps", "igaps", "qlearn"] {
        let base = temp_dir(&format!("resume-{algo}"));
        let (a, b) = (base.join("a"), base.join("b"));
        let extra: &[&str] = if algo == "igaps" {
            &["--algo", algo, "--modules", "4", "--stage-budget", "200"]
        } else {
            &["--algo", algo]
        };
        train(&a, extra);
        let mut args = vec![
            "train",
            "--episodes",
            "600",
            "--seeds",
            "1..3",
            "--checkpoint-every",
            "200",
            "-q",
            "--out",
            p(&b),
            "--stop-after",
            "300",
        ];
        args.extend_from_slice(extra);
        let out = modlearn(&args);
        assert_eq!(out.status.code(), Some(130), "{}", String::from_utf8_lossy(&out.stderr));
        assert!(!b.join("summary.json").exists(), "an interrupted run writes no summary");
        ok(&["train", "--resume", p(&b), "-q"]);
        assert_eq!(summary_without_timing(&a), summary_without_timing(&b), "{algo}");
        assert_eq!(std::fs::read(a.join("policy.json")).unwrap(), std::fs::read(b.join("policy.json")).unwrap());
        assert_eq!(std::fs::read(a.join("curve.csv")).unwrap(), std::fs::read(b.join("curve.csv")).unwrap());
    }
}

#[test]
fn shards_merge_into_the_unsharded_run() {
    let base = temp_dir("shards");
    let (a, s0, s1, m) = (base.join("a"), base.join("s0"), base.join("s1"), base.join("m"));
    train(&a, &[]);
    train(&s0, &["--shard", "0/2"]);
    train(&s1, &["--shard", "1/2"]);
    ok(&["merge", p(&s1), p(&s0), "--out", p(&m)]);
    assert_eq!(summary_without_timing(&a), summary_without_timing(&m));
    assert_eq!(std::fs::read(a.join("curve.csv")).unwrap(), std::fs::read(m.join("curve.csv")).unwrap());
}

#[test]
fn summary_has_the_issue_fields_and_rules_print() {
    let dir = temp_dir("fields");
    ok(&["train", "--episodes", "300", "--seed", "4", "-q", "--out", p(&dir)]);
    let v = summary_without_timing(&dir);
    let run = &v["runs"][0];
    for k in ["seed", "converged", "episodes_to_convergence", "final_mean_reward", "percent_of_t"] {
        assert!(run.get(k).is_some(), "{k}");
    }
    for k in [
        "seeds",
        "converged",
        "final_mean_reward",
        "final_std_reward",
        "percent_of_t",
        "episodes_to_convergence_mean",
        "episodes_to_convergence_std",
    ] {
        assert!(v["aggregate"].get(k).is_some(), "{k}");
    }
    let curve = std::fs::read_to_string(dir.join("curve.csv")).unwrap();
    assert!(curve.starts_with("episode,mean,std,min,max"));
    assert_eq!(curve.lines().count(), 4);
    let config = std::fs::read_to_string(dir.join("config.toml")).unwrap();
    for k in ["alpha", "tau", "mask", "epsilon", "block", "plateau_blocks", "episodes", "seeds", "turns", "motion"] {
        assert!(config.contains(k), "config.toml lacks {k}:\n{config}");
    }
    let policy = dir.join("policy.json");
    let rules = ok(&["rules", p(&policy), "--limit", "3"]);
    assert!(rules.contains("visits"), "{rules}");
    let json: Value = serde_json::from_str(&ok(&["rules", p(&policy), "--json", "--moving-only"])).unwrap();
    assert!(json.as_array().unwrap().iter().all(|r| r["action"] != "NOP"));
    ok(&["eval", "--policy", p(&policy), "--episodes", "20", "--greedy"]);
    ok(&["run", "--controller", &format!("policy:{}", p(&policy)), "--episodes", "20"]);
}

#[test]
fn config_file_is_read_and_flags_override_it() {
    let dir = temp_dir("config");
    let cfg = dir.join("c.toml");
    std::fs::write(
        &cfg,
        "[world]\nmodules = 4\nturns = 20\n[learn]\nalpha = 0.01\n[run]\nepisodes = 200\nseeds = [7]\n",
    )
    .unwrap();
    let out = dir.join("out");
    ok(&["train", "--config", p(&cfg), "--turns", "30", "-q", "--out", p(&out)]);
    let written = std::fs::read_to_string(out.join("config.toml")).unwrap();
    assert!(
        written.contains("modules = 4") && written.contains("turns = 30") && written.contains("alpha = 0.01"),
        "{written}"
    );
    assert!(written.contains("seeds = [7]"), "{written}");
}

#[test]
fn ctrl_c_writes_a_checkpoint_and_the_run_resumes() {
    let dir = temp_dir("sigint");
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_modlearn"))
        .args(["train", "--modules", "3", "--turns", "10", "--episodes", "50000000", "--checkpoint-every", "100", "-q"])
        .args(["--out", p(&dir)])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let ck = dir.join("checkpoints").join("seed-1.json");
    let started = std::time::Instant::now();
    while !ck.exists() {
        assert!(started.elapsed().as_secs() < 60, "no checkpoint appeared");
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let status = std::process::Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(status.success());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--resume"));
    assert!(!dir.join("summary.json").exists());
    let episodes = |path: &Path| -> u64 {
        let v: Value = serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap();
        v["trainer"]["episodes_done"].as_u64().unwrap()
    };
    let before = episodes(&ck);
    assert!(before >= 100);
    let out = modlearn(&["train", "--resume", p(&dir), "-q", "--stop-after", &(before + 300).to_string()]);
    assert_eq!(out.status.code(), Some(130));
    assert!(episodes(&ck) >= before + 300, "the resumed run went on from its checkpoint");
}

#[test]
fn a_written_config_trains_again_and_resume_takes_no_settings() {
    let base = temp_dir("roundtrip");
    let (a, b) = (base.join("a"), base.join("b"));
    ok(&["train", "--episodes", "300", "--modules", "4", "--alpha", "0.01", "-q", "--out", p(&a)]);
    ok(&["train", "--config", p(&a.join("config.toml")), "-q", "--out", p(&b)]);
    assert_eq!(summary_without_timing(&a), summary_without_timing(&b));
    let err = fails(&["train", "--resume", p(&a), "--episodes", "999"]);
    assert!(err.contains("--episodes"), "{err}");
    ok(&["train", "--resume", p(&a), "--threads", "1", "-q"]);
}

#[test]
fn a_scenario_in_a_config_file_is_found_beside_it() {
    let base = temp_dir("scenario-rel");
    std::fs::create_dir_all(base.join("sub")).unwrap();
    std::fs::write(base.join("sub/course.txt"), "modules = 4\n......#.\n").unwrap();
    std::fs::write(base.join("sub/c.toml"), "[world]\nscenario = \"course.txt\"\n[run]\nepisodes = 100\n").unwrap();
    ok(&["train", "--config", p(&base.join("sub/c.toml")), "-q", "--out", p(&base.join("out"))]);
    let written = std::fs::read_to_string(base.join("out/config.toml")).unwrap();
    assert!(written.contains("observation = \"ternary\""), "{written}");
}

#[test]
fn eval_defaults_to_the_world_the_policy_was_trained_in() {
    let dir = temp_dir("evalworld");
    ok(&[
        "train",
        "--algo",
        "dgaps",
        "--modules",
        "6",
        "--turns",
        "20",
        "--motion",
        "sliding",
        "--episodes",
        "200",
        "-q",
        "--out",
        p(&dir),
    ]);
    let v: Value =
        serde_json::from_str(&ok(&["eval", "--policy", p(&dir.join("policy.json")), "--episodes", "10", "--json"]))
            .unwrap();
    assert_eq!(v["modules"], 6);
    assert_eq!(v["turns"], 20);
    assert_eq!(v["motion"], "sliding");
}
