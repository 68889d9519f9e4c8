//! `modlearn verify` and rule files end to end.

use super::*;

fn json(out: &str) -> serde_json::Value {
    serde_json::from_str(out).unwrap_or_else(|e| panic!("not JSON ({e}): {out}"))
}

#[test]
fn verify_json_has_the_issue_fields_and_agrees_with_sampling() {
    let v = json(&ok(&["verify", "--controller", "hand-shape", "-n", "5", "-t", "20", "--json"]));
    for k in [
        "states",
        "expected_reward",
        "percent_of_t",
        "asymptotic_speed",
        "stall",
        "stall_probability",
        "worst_case_speed",
    ] {
        assert!(!v[k].is_null(), "{k} missing: {v}");
    }
    let exact = v["expected_reward"].as_f64().unwrap();
    let r = json(&ok(&["run", "--controller", "hand-shape", "-n", "5", "-t", "20", "-k", "4000", "--json"]));
    let (mean, std) = (r["mean_reward"].as_f64().unwrap(), r["std_reward"].as_f64().unwrap());
    let se = std / 4000f64.sqrt();
    assert!((exact - mean).abs() <= 4.0 * se, "exact {exact}, sampled {mean} ± {se}");
    assert_eq!(v["stall"], false);
}

#[test]
fn learned_rules_round_trip_through_a_rule_file() {
    let dir = temp_dir("roundtrip");
    let out = dir.join("train");
    ok(&["train", "--episodes", "200", "-n", "4", "-q", "--out", p(&out)]);
    let policy = out.join("policy.json");
    let text = ok(&["rules", p(&policy), "--format", "rules"]);
    let file = dir.join("learned.rules");
    std::fs::write(&file, &text).unwrap();
    let rules = format!("rules:{}", p(&file));
    // The same controller as the policy's greedy evaluation: the same episodes.
    let a = json(&ok(&["eval", "--rules", p(&file), "-n", "4", "-k", "200", "--json"]));
    let b = json(&ok(&["eval", "--policy", p(&policy), "--greedy", "-n", "4", "-k", "200", "--json"]));
    assert_eq!(a["mean_reward"], b["mean_reward"], "{a} vs {b}");
    let c = json(&ok(&["run", "--controller", &rules, "-n", "4", "-k", "200", "--json"]));
    let d = json(&ok(&["run", "--controller", &format!("greedy:{}", p(&policy)), "-n", "4", "-k", "200", "--json"]));
    assert_eq!(c["mean_reward"], d["mean_reward"]);
    // And the same analysis.
    let e = json(&ok(&["verify", "--controller", &rules, "-n", "4", "--json"]));
    let f = json(&ok(&["verify", "--controller", &format!("policy:{}", p(&policy)), "-n", "4", "--json"]));
    assert_eq!(e["expected_reward"], f["expected_reward"]);
    assert_eq!(e["states"], f["states"]);
    // Written again, the file is the same.
    let again = ok(&["rules", p(&policy), "--format", "rules"]);
    assert_eq!(again, text);
    // A filtered rule file would be another controller: refused.
    for filter in [&["--min-prob", "0.5"][..], &["--limit", "3"]] {
        let err = fails(&[&["rules", p(&policy), "--format", "rules"][..], filter].concat());
        assert!(err.contains(filter[0]) && err.contains("would leave rules out"), "{err}");
        let err = fails(&[&["rules", "hand-fast"][..], filter].concat());
        assert!(err.contains("`hand-fast` is printed as a rule file") && err.contains(filter[0]), "{err}");
        ok(&[&["rules", p(&policy)][..], filter].concat());
    }
    assert!(fails(&["rules", p(&policy), "--format", "rules", "--json"]).contains("--json"));
}

#[test]
fn the_shipped_gait_files_are_the_gaits() {
    let dir = temp_dir("gaitfiles");
    for motion in ["free", "sliding"] {
        let file = dir.join(format!("fast-{motion}.rules"));
        std::fs::write(&file, ok(&["rules", "hand-fast", "--motion", motion])).unwrap();
        let a = json(&ok(&["verify", "--controller", &format!("rules:{}", p(&file)), "-n", "4", "--json"]));
        let b = json(&ok(&["verify", "--controller", "hand-fast", "-n", "4", "--motion", motion, "--json"]));
        assert_eq!(a["motion"], motion, "the file's header sets the motion model");
        assert_eq!(a["expected_reward"], b["expected_reward"]);
    }
}

#[test]
fn a_witness_is_written_and_shown() {
    let dir = temp_dir("witness");
    let rules = dir.join("rock.rules");
    // Two modules: the back one steps up, then back down: a stall.
    std::fs::write(&rules, "...\n.↑x\nxxx\n\n...\n.↓.\n..x\n").unwrap();
    let witness = dir.join("stall.jsonl");
    let v = json(&ok(&[
        "verify",
        "--controller",
        &format!("rules:{}", p(&rules)),
        "-n",
        "2",
        "--witness",
        p(&witness),
        "--json",
    ]));
    assert_eq!(v["stall"], true);
    assert_eq!(v["stall_probability"], 1.0);
    assert_eq!(v["witness"]["kind"], "stall");
    assert_eq!(v["witness"]["cycle_displacement"], 0.0);
    let svg = dir.join("stall.svg");
    ok(&["show", "--trace", p(&witness), "--svg", p(&svg)]);
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
}

#[test]
fn verify_refuses_what_it_cannot_analyse() {
    let dir = temp_dir("verifybad");
    assert!(fails(&["verify", "--controller", "random"]).contains("stochastic"));
    let scenario = dir.join("wall.txt");
    std::fs::write(&scenario, "oo..#\noo..#\n").unwrap();
    assert!(fails(&["verify", "--scenario", p(&scenario)]).contains("obstacle"));
    let err = fails(&["verify", "-n", "6", "--max-states", "50"]);
    assert!(err.contains("more than 50 states") && err.contains("--max-states"), "{err}");
    let bad = dir.join("bad.rules");
    std::fs::write(&bad, "motion = free\n\n...\n.→.\n..z\n").unwrap();
    let err = fails(&["verify", "--controller", &format!("rules:{}", p(&bad))]);
    assert!(err.contains("bad.rules:5:3:") && err.contains("unknown cell `z`"), "{err}");
    let err = fails(&["run", "--controller", &format!("rules:{}", p(&bad))]);
    assert!(err.contains("bad.rules:5:3:"), "{err}");
}

#[test]
fn a_policy_is_verified_in_the_world_it_was_trained_in() {
    let dir = temp_dir("verifyworld");
    let (seq, turn_start) = (dir.join("seq"), dir.join("turn-start"));
    let train = |out: &std::path::Path, timing: &str| {
        ok(&["train", "-k", "20", "-t", "30", "--timing", timing, "--threads", "1", "-q", "--out", p(out)])
    };
    train(&seq, "sequential");
    train(&turn_start, "turn-start");
    let controller = |out: &std::path::Path| format!("greedy:{}", p(&out.join("policy.json")));
    // The policy's T and timing, and a note saying so.
    let v = json(&ok(&["verify", "--controller", &controller(&seq), "-n", "4", "--json"]));
    assert_eq!((v["turns"].as_u64(), v["timing"].as_str()), (Some(30), Some("sequential")), "{v}");
    assert!(v["world_from_policy"].as_str().unwrap().contains("T = 30"), "{v}");
    let text = ok(&["verify", "--controller", &controller(&seq), "-n", "4", "-t", "20"]);
    assert!(text.contains("T = 20") && text.contains("trained with T = 30 (analysed with T = 20)"), "{text}");
    // Turn-start training is refused, naming the file and the way out.
    let err = fails(&["verify", "--controller", &controller(&turn_start), "-n", "4"]);
    assert!(
        err.contains("policy.json was trained with decision timing turn-start") && err.contains("--timing sequential"),
        "{err}"
    );
    let text = ok(&["verify", "--controller", &controller(&turn_start), "-n", "4", "--timing", "sequential"]);
    assert!(text.contains("trained with turn-start timing (analysed with sequential timing)"), "{text}");
    // Without -n, the size it was trained at (a shared table runs at any size).
    let small = dir.join("small");
    ok(&["train", "-k", "20", "-n", "3", "--threads", "1", "-q", "--out", p(&small)]);
    let v = json(&ok(&["verify", "--controller", &controller(&small), "--json"]));
    assert_eq!(v["modules"].as_u64(), Some(3), "{v}");
}
