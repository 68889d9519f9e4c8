//! End-to-end tests of the `modlearn` binary.

mod corpus;
mod errors;
mod family;
mod learning;
mod limits;
mod streams;
mod train;
mod verify;
mod version;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn modlearn(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_modlearn")).args(args).output().expect("run modlearn")
}

/// Runs modlearn, asserting success, and returns stdout.
pub fn ok(args: &[&str]) -> String {
    let out = modlearn(args);
    assert!(
        out.status.success(),
        "modlearn {args:?} failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// Runs modlearn, asserting failure, and returns stderr.
pub fn fails(args: &[&str]) -> String {
    let out = modlearn(args);
    assert!(!out.status.success(), "modlearn {args:?} should have failed");
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(!err.contains("panicked"), "modlearn {args:?} panicked:\n{err}");
    err
}

pub fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("modlearn-it-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

pub fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

#[test]
fn run_json_has_the_issue_fields() {
    let out = ok(&["run", "--episodes", "50", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["episodes"], 50);
    for k in ["mean_reward", "std_reward", "percent_of_t"] {
        assert!(v[k].as_f64().unwrap().is_finite(), "{k}");
    }
}

#[test]
fn run_hand_fast_is_fast() {
    let out = ok(&["run", "--episodes", "100", "--controller", "hand-fast", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["percent_of_t"].as_f64().unwrap() > 85.0, "{v}");
}

#[test]
fn trace_file_is_spec_jsonl_and_deterministic() {
    let dir = temp_dir("trace");
    let a = dir.join("a.jsonl");
    let b = dir.join("b.jsonl");
    ok(&["run", "--episodes", "3", "--seed", "5", "--trace", p(&a)]);
    ok(&["run", "--episodes", "1", "--seed", "5", "--trace", p(&b)]);
    let ta = std::fs::read_to_string(&a).unwrap();
    assert_eq!(ta, std::fs::read_to_string(&b).unwrap());
    let lines: Vec<&str> = ta.lines().collect();
    assert_eq!(lines.len(), 1 + 9 * 50 + 1);
    assert!(lines[0].starts_with(
        r#"{"trace":"modlearn-episode","version":1,"motion":"free","observation":"binary","ground":"solid","turns":50,"order":"random","obstacles":[],"modules":[["#
    ));
    assert!(lines[1].starts_with(r#"{"turn":0,"module":"#));
    assert!(lines[lines.len() - 1].starts_with(r#"{"end":true,"reward":"#));
    for l in &lines {
        let _: serde_json::Value = serde_json::from_str(l).unwrap();
    }
}

#[test]
fn bench_json_rows() {
    let out = ok(&["bench", "--modules", "9,100", "--actions", "20000", "--repeats", "1", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let rows = v.as_array().unwrap();
    // Two models × two decisions (plain, masked) × two sizes.
    assert_eq!(rows.len(), 8);
    for r in rows {
        assert!(r["actions_per_sec"].as_f64().unwrap() > 0.0);
        assert!(r["motion"].is_string() && r["modules"].is_u64());
        assert!(r["mask"] == "none" || r["mask"] == "illegal", "{r}");
    }
    assert_eq!(rows.iter().filter(|r| r["mask"] == "illegal").count(), 4);
}

#[test]
fn help_explains_flags_and_defaults() {
    for cmd in ["run", "bench", "train", "eval", "rules", "merge", "course", "policy"] {
        let out = ok(&[cmd, "--help"]);
        assert!(out.contains("Usage"), "{cmd}");
    }
    let out = ok(&["train", "--help"]);
    assert!(out.contains("--alpha") && out.contains("default"));
}
