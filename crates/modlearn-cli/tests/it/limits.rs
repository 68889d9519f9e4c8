//! Limits, not crashes: every input and resource limit is one clear error,
//! finite numbers, and write failures that lose nothing (`docs/limits.md`).

use super::*;
use std::process::Command;

/// Runs modlearn under `bash` with `ulimit -f BLOCKS` (1 KiB blocks).
fn modlearn_with_file_limit(blocks: u32, args: &[&str]) -> Output {
    let mut script = format!("ulimit -f {blocks}; exec \"$0\"");
    for i in 1..=args.len() {
        script.push_str(&format!(" \"${{{i}}}\""));
    }
    Command::new("bash")
        .arg("-c")
        .arg(script)
        .arg(env!("CARGO_BIN_EXE_modlearn"))
        .args(args)
        .output()
        .expect("run bash")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// One `error:` line, no panic, exit status 1.
fn one_error(args: &[&str]) -> String {
    let err = fails(args);
    assert_eq!(err.matches("error:").count(), 1, "{err}");
    assert!(!err.contains("memory allocation") && !err.contains("capacity overflow"), "{err}");
    err
}

#[test]
fn the_issue_cases_are_clear_errors() {
    let err = one_error(&["run", "--modules", "1000000000"]);
    assert!(err.contains("1000000000 modules") && err.contains("16777216"), "{err}");
    let err = one_error(&["run", "--turns", "4000000000"]);
    assert!(err.contains("4000000000 turns") && err.contains("67108864"), "{err}");
    // Past the memory limit rather than a cap: the estimate and the limit.
    let err = one_error(&["run", "--modules", "100000", "--turns", "1000000", "--max-memory", "4G"]);
    assert!(err.contains("TiB") && err.contains("4.0 GiB") && err.contains("--max-memory"), "{err}");
    let err = one_error(&["run", "--episodes", "100000000000000"]);
    assert!(err.contains("episodes' rewards") && err.contains("TiB"), "{err}");
    let err = one_error(&["bench", "--turns", "0"]);
    assert!(err.contains("--turns"), "{err}");
    let err = one_error(&["bench", "--modules", "20000000", "--actions", "1", "--repeats", "1"]);
    assert!(err.contains("16777216"), "{err}");
    let err = one_error(&["train", "--seeds", "0..18446744073709551615"]);
    assert!(err.contains("seeds"), "{err}");
    let err = one_error(&["train", "--threads", "100000"]);
    assert!(err.contains("--threads"), "{err}");
    let err = one_error(&["ablate", "--seeds", "10000000000", "--out", "/nonexistent/never"]);
    assert!(err.contains("seeds"), "{err}");
    let err = one_error(&["ablate", "--modules", "1000000000", "--out", "/nonexistent/never"]);
    assert!(err.contains("16777216"), "{err}");
    let err = one_error(&["run", "--controller", "policy:/dev/zero"]);
    assert!(err.contains("/dev/zero") && err.contains("not a regular file"), "{err}");
}

#[test]
fn dgaps_tables_are_counted_before_they_are_allocated() {
    let dir = temp_dir("dgaps-limit");
    let out = dir.join("out");
    let err = one_error(&["train", "--algo", "dgaps", "--modules", "1000000", "--out", p(&out)]);
    assert!(err.contains("DGAPS's one table per module: 1000000 tables of 256 rows"), "{err}");
    assert!(!out.exists(), "a refused run writes nothing");
    // The environment variable sets the limit too, and the flag wins over it.
    let run = |env: Option<&str>, extra: &[&str]| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_modlearn"));
        c.args(["run", "--episodes", "2"]).args(extra);
        if let Some(v) = env {
            c.env("MODLEARN_MAX_MEMORY", v);
        }
        c.output().unwrap()
    };
    let o = run(Some("10K"), &[]);
    assert!(!o.status.success() && stderr(&o).contains("MODLEARN_MAX_MEMORY"), "{}", stderr(&o));
    assert!(run(Some("10K"), &["--max-memory", "1G"]).status.success());
    assert!(one_error(&["run", "--max-memory", "lots"]).contains("not a size"));
}

#[test]
fn bad_numbers_in_files_are_errors() {
    let dir = temp_dir("files-limit");
    let s = dir.join("s.txt");
    std::fs::write(&s, "modules = 4\nstart = 2147483647\n....\n").unwrap();
    let err = one_error(&["run", "--scenario", p(&s)]);
    assert!(err.contains("s.txt:2:") && err.contains("start"), "{err}");
    std::fs::write(&s, "modules = 1000000000\n....\n").unwrap();
    let err = one_error(&["run", "--scenario", p(&s)]);
    assert!(err.contains("s.txt:1:") && err.contains("16777216"), "{err}");
    let c = dir.join("c.toml");
    std::fs::write(&c, "[learn.convergence]\nblock = 10000000000\nplateau_blocks = 10000000000\n").unwrap();
    let err = one_error(&["train", "--config", p(&c), "--out", p(&dir.join("o"))]);
    assert!(err.contains("plateau"), "{err}");
    // A file larger than a quarter of the limit is not read in.
    let err = one_error(&["run", "--scenario", p(&s), "--max-memory", "40"]);
    assert!(err.contains("s.txt") && err.contains("quarter"), "{err}");
    // A trace too tall for a GIF is refused; its SVG is still drawn.
    let t = dir.join("tall.jsonl");
    std::fs::write(
        &t,
        "{\"trace\":\"modlearn-episode\",\"version\":1,\"motion\":\"free\",\"observation\":\"binary\",\"ground\":\"solid\",\"turns\":1,\"order\":\"fixed\",\"obstacles\":[[0,100000000]],\"modules\":[[0,0],[1,0]]}\n",
    )
    .unwrap();
    let err = one_error(&["show", "--trace", p(&t), "--gif", p(&dir.join("t.gif"))]);
    assert!(err.contains("GIF") && err.contains("pixels"), "{err}");
    ok(&["show", "--trace", p(&t), "--svg", p(&dir.join("t.svg"))]);
}

#[test]
fn one_episode_has_no_spread_and_no_nan() {
    let text = ok(&["run", "--episodes", "1"]);
    assert!(!text.contains("NaN") && text.contains("no spread"), "{text}");
    let json = ok(&["run", "--episodes", "1", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert!(v["std_reward"].is_null() && v["std_percent_of_t"].is_null(), "{v}");
    assert!(v["mean_reward"].as_f64().unwrap().is_finite());
    let dir = temp_dir("one-seed");
    let out = ok(&["train", "--episodes", "100", "--block", "1", "-q", "--out", p(&dir)]);
    assert!(!out.contains("NaN") && out.contains("no spread"), "{out}");
    let curve = std::fs::read_to_string(dir.join("curve.csv")).unwrap();
    assert!(!curve.contains("NaN"), "{curve}");
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
    assert!(summary["aggregate"]["final_std_reward"].is_null());
}

#[test]
fn a_diverging_learner_stops_and_keeps_its_last_good_checkpoint() {
    let dir = temp_dir("diverge");
    let args = ["train", "--alpha", "1e308", "--episodes", "200", "--block", "1", "--checkpoint-every", "1", "-q"];
    let err = one_error(&[&args[..], &["--out", p(&dir)]].concat());
    assert!(err.contains("seed 1 diverged at episode 6") && err.contains("alpha = 1e308"), "{err}");
    assert!(err.contains("seed-1.json (episode 5), is kept") && err.contains("no policy"), "{err}");
    assert!(!dir.join("policy.json").exists() && !dir.join("summary.json").exists());
    let ck: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("checkpoints/seed-1.json")).unwrap()).unwrap();
    assert_eq!(ck["trainer"]["episodes_done"], 5);
    // The kept checkpoint is whole: a resume reads it and meets the same divergence.
    let err = one_error(&["train", "--resume", p(&dir), "-q"]);
    assert!(err.contains("diverged at episode 6") && !err.contains("corrupt"), "{err}");
    // Without checkpoints the error says so.
    let err = one_error(&["train", "--alpha", "1e308", "--episodes", "200", "-q", "--out", p(&dir.join("b"))]);
    assert!(err.contains("no checkpoint had been written yet"), "{err}");
}

#[test]
fn a_file_size_limit_is_an_error_and_the_previous_checkpoint_stays() {
    let dir = temp_dir("ulimit");
    let base = ["train", "--episodes", "300", "--checkpoint-every", "100", "-q"];
    let out = modlearn(&[&base[..], &["--out", p(&dir), "--stop-after", "100"]].concat());
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    let ck = dir.join("checkpoints/seed-1.json");
    let before = std::fs::read(&ck).unwrap();
    // The next checkpoint (about 50 KB) cannot be written under an 8 KiB limit.
    let out = modlearn_with_file_limit(8, &["train", "--resume", p(&dir), "-q"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "killed by a signal, or no error: {err}");
    assert!(err.contains("cannot write") && err.contains("seed-1.json") && err.contains("too large"), "{err}");
    assert_eq!(std::fs::read(&ck).unwrap(), before, "the previous checkpoint changed");
    let leftovers: Vec<_> = std::fs::read_dir(dir.join("checkpoints"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    // With room again the run finishes, exactly as an uninterrupted one.
    ok(&["train", "--resume", p(&dir), "-q"]);
    let whole = temp_dir("ulimit-whole");
    ok(&[&base[..], &["--out", p(&whole)]].concat());
    for f in ["curve.csv", "policy.json"] {
        assert_eq!(std::fs::read(dir.join(f)).unwrap(), std::fs::read(whole.join(f)).unwrap(), "{f}");
    }
    // Results too: a trace that does not fit leaves the old one as it was.
    let trace = dir.join("t.jsonl");
    ok(&["run", "--episodes", "1", "--modules", "2", "--turns", "2", "--trace", p(&trace)]);
    let old = std::fs::read(&trace).unwrap();
    let out = modlearn_with_file_limit(4, &["run", "--episodes", "1", "--turns", "500", "--trace", p(&trace)]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stderr(&out).contains("t.jsonl"), "{}", stderr(&out));
    assert_eq!(std::fs::read(&trace).unwrap(), old);
}

#[test]
fn a_corrupt_checkpoint_falls_back_to_the_previous_generation() {
    let dir = temp_dir("corrupt-ck");
    let base = ["train", "--episodes", "300", "--checkpoint-every", "100", "-q"];
    let out = modlearn(&[&base[..], &["--out", p(&dir), "--stop-after", "200"]].concat());
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    let (newest, previous) = (dir.join("checkpoints/seed-1.json"), dir.join("checkpoints/seed-1.prev.json"));
    let prev: serde_json::Value = serde_json::from_slice(&std::fs::read(&previous).unwrap()).unwrap();
    assert_eq!(prev["trainer"]["episodes_done"], 100);
    // Truncated: the run resumes from the previous generation and says so.
    let text = std::fs::read(&newest).unwrap();
    std::fs::write(&newest, &text[..text.len() / 2]).unwrap();
    let out = modlearn(&["train", "--resume", p(&dir), "-q"]);
    let err = stderr(&out);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("seed-1.json") && err.contains("seed-1.prev.json (episode 100)"), "{err}");
    let whole = temp_dir("corrupt-ck-whole");
    ok(&[&base[..], &["--out", p(&whole)]].concat());
    assert_eq!(std::fs::read(dir.join("policy.json")).unwrap(), std::fs::read(whole.join("policy.json")).unwrap());
    // Both generations unusable: refused, naming both files.
    std::fs::write(&newest, "{\"wall_seconds\": 1.0, \"trainer\": {").unwrap();
    std::fs::write(&previous, "not json").unwrap();
    std::fs::remove_file(dir.join("summary.json")).unwrap();
    let err = one_error(&["train", "--resume", p(&dir), "-q"]);
    assert!(err.contains("seed-1.json:") && err.contains("seed-1.prev.json:"), "{err}");
}

#[test]
fn merge_refuses_a_corrupt_shard_and_changes_nothing_in_it() {
    let dir = temp_dir("merge-corrupt");
    let (a, b) = (dir.join("a"), dir.join("b"));
    let base = ["train", "--episodes", "200", "--seeds", "1..2", "--checkpoint-every", "100", "-q"];
    ok(&[&base[..], &["--shard", "0/2", "--out", p(&a)]].concat());
    ok(&[&base[..], &["--shard", "1/2", "--out", p(&b)]].concat());
    let newest = b.join("checkpoints/seed-2.json");
    let text = std::fs::read(&newest).unwrap();
    std::fs::write(&newest, &text[..text.len() / 3]).unwrap();
    let err = one_error(&["merge", p(&a), p(&b), "--out", p(&dir.join("m"))]);
    assert!(err.contains("seed-2.json:1:") && err.contains("truncated"), "{err}");
    assert!(newest.exists() && !b.join("checkpoints/seed-2.unusable.json").exists());
}
