//! The fuzz corpus, replayed on stable: every file of `fuzz/corpus/<target>/`
//! (the committed seeds, and every input that once crashed a target, kept as a
//! regression test) runs through the same check its fuzz target runs
//! (`modlearn_cli::fuzz`; `docs/fuzzing.md`).

use std::path::PathBuf;

fn replay(target: &str, check: fn(&[u8])) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/corpus").join(target);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    assert!(files.len() >= 3, "the {target} corpus has only {} files", files.len());
    for f in &files {
        let data = std::fs::read(f).unwrap();
        let outcome = std::panic::catch_unwind(|| check(&data));
        assert!(outcome.is_ok(), "fuzz target {target} fails on {}", f.display());
    }
}

#[test]
fn scenario_corpus() {
    replay("scenario", modlearn_cli::fuzz::scenario);
}

#[test]
fn config_corpus() {
    replay("config", modlearn_cli::fuzz::config);
}

#[test]
fn policy_corpus() {
    replay("policy", modlearn_cli::fuzz::policy);
}

#[test]
fn trace_corpus() {
    replay("trace", modlearn_cli::fuzz::trace);
}

#[test]
fn world_corpus() {
    replay("world", modlearn_cli::fuzz::world);
}

#[test]
fn rules_corpus() {
    replay("rules", modlearn_cli::fuzz::rules);
}
