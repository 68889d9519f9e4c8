//! `eval`'s world defaults and `ablate`'s rows (issue 11).

use super::*;
use serde_json::Value;

#[test]
fn eval_of_a_shared_table_defaults_to_the_size_it_learned_at() {
    let dir = temp_dir("eval-size");
    ok(&["train", "--modules", "6", "--turns", "20", "--episodes", "100", "-q", "--out", p(&dir)]);
    let policy = dir.join("policy.json");
    let v: Value = serde_json::from_str(&ok(&["eval", "--policy", p(&policy), "-k", "5", "--json"])).unwrap();
    assert_eq!(v["modules"], 6);
    assert_eq!(v["turns"], 20);
    let v: Value =
        serde_json::from_str(&ok(&["eval", "--policy", p(&policy), "-n", "9", "-k", "5", "--json"])).unwrap();
    assert_eq!(v["modules"], 9, "a size given is the size used");
}

#[test]
fn ablate_has_the_issue_11_ingredients_and_the_igaps_rows() {
    let dir = temp_dir("ablate");
    let args = [
        "ablate",
        "--seeds",
        "1",
        "--episodes",
        "200",
        "--modules",
        "4",
        "--turns",
        "20",
        "--motion",
        "free",
        "--dgaps",
        "false",
        "--schedule",
        "2,4",
        "--eval-episodes",
        "20",
        "-q",
        "--out",
        p(&dir),
    ];
    let md = ok(&args);
    assert!(md.contains("A quick look: 1 seed(s)"), "{md}");
    for row in [
        "best − credit = to-go",
        "best − τ schedule 2 → 1 over 10,000",
        "best − late sharpening to τ = 0.25 (episodes 14,000–18,500)",
        "best + warm start hand-fast × 2",
        "IGAPS, `--preset best`",
        "IGAPS best − normalize = episode",
        "IGAPS best − stage_end = learned",
        "IGAPS best − last_stage = run-on",
        "IGAPS best − stage_soften = 0.5",
        "IGAPS best + stage_restart = schedules",
        "best + baseline_per = observation-offset",
        "paper + baseline_per = observation-offset only",
        "IGAPS best − baseline_per = observation-offset",
        "IGAPS best − baseline β = 0.03 (GAPS best: 0.01)",
    ] {
        assert!(md.contains(&format!("| {row} |")), "no row {row:?} in\n{md}");
    }
    assert!(!md.contains("DGAPS"), "--dgaps false leaves out the DGAPS rows");
    let csv = std::fs::read_to_string(dir.join("ablation.csv")).unwrap();
    assert_eq!(
        csv.lines().count(),
        1 + md.lines().filter(|l| l.starts_with("| ") && !l.starts_with("| configuration")).count()
    );
    let err = fails(&["ablate", "--modules", "4", "--schedule", "2,3", "--out", p(&dir)]);
    assert!(err.contains("--schedule") && err.contains("end at the robot's size"), "{err}");
}
