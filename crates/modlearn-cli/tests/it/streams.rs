//! Results go to stdout, progress and logs to stderr; a closed stdout (`| head`)
//! ends a command quietly.

use super::*;
use std::io::Read;
use std::process::Stdio;

/// Runs modlearn with stdout piped, reads its first line, closes the pipe and
/// waits: the command must end quietly (status 0, or killed by SIGPIPE as
/// every Unix tool is, 141 in a shell), never panic (status 101).
fn closes_quietly(args: &[&str]) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_modlearn"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run modlearn");
    // One line, a byte at a time (no read-ahead: the rest stays in the
    // pipe, which holds 64 KiB), then the read end is closed, as `head -1` does.
    let mut stdout = child.stdout.take().unwrap();
    let mut first = Vec::new();
    let mut byte = [0u8];
    while stdout.read(&mut byte).unwrap() == 1 && byte[0] != b'\n' {
        first.push(byte[0]);
    }
    assert!(!first.is_empty(), "modlearn {args:?} printed nothing");
    drop(stdout);
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked") && !err.contains("Broken pipe"), "modlearn {args:?} on a closed pipe:\n{err}");
    assert_ne!(out.status.code(), Some(101), "modlearn {args:?} panicked on a closed pipe:\n{err}");
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        assert!(
            out.status.success() || out.status.signal() == Some(libc::SIGPIPE),
            "modlearn {args:?} on a closed pipe: {:?}\n{err}",
            out.status
        );
    }
}

/// The issue's `modlearn rules RUN/policy.json --json | head -1` panicked
/// (`failed printing to stdout: Broken pipe`, status 101); and a course map,
/// far more than a pipe holds.
#[test]
fn a_closed_stdout_ends_a_command_quietly() {
    let dir = temp_dir("pipe");
    let run = dir.join("run");
    ok(&["train", "--episodes", "200", "--observation", "ternary", "-q", "--out", p(&run)]);
    let policy = run.join("policy.json");
    let rules = ok(&["rules", p(&policy), "--json"]);
    assert!(rules.len() > 1 << 16, "the rules' JSON ({} bytes) must overflow a pipe for this test", rules.len());
    closes_quietly(&["rules", p(&policy), "--json"]);
    let course = ["course", "--kind", "steps", "--width", "10000", "--max-step", "30"];
    assert!(ok(&course).len() > 1 << 18);
    closes_quietly(&course);
}

/// The issue: `modlearn bench > f` left `f` empty (the table went to stderr).
#[test]
fn bench_prints_its_table_on_stdout() {
    let out = modlearn(&["bench", "--modules", "9", "--motion", "free", "--actions", "2000", "--repeats", "1"]);
    assert!(out.status.success());
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert_eq!(stdout.lines().count(), 2, "a row per decision on stdout:\n{stdout}");
    assert!(stdout.lines().all(|l| l.contains("free") && l.contains("actions/s")), "{stdout}");
    assert!(!stderr.contains("actions/s"), "the table is not on stderr:\n{stderr}");
}

/// Every command's result is on stdout, its notes ("wrote FILE") on stderr.
#[test]
fn results_on_stdout_logs_on_stderr() {
    let dir = temp_dir("streams");
    let both = |args: &[&str]| {
        let out = modlearn(args);
        assert!(out.status.success(), "modlearn {args:?}: {}", String::from_utf8_lossy(&out.stderr));
        (String::from_utf8(out.stdout).unwrap(), String::from_utf8(out.stderr).unwrap())
    };
    let (o, _) = both(&["run", "--episodes", "5"]);
    assert!(o.contains("reward"), "{o}");
    let (o, _) = both(&["verify", "--controller", "hand-fast", "-n", "4", "--quiet"]);
    assert!(o.contains("E[R]"), "{o}");
    let (o, _) = both(&["rules", "hand-fast"]);
    assert!(!o.is_empty());
    let (o, _) = both(&["course", "--kind", "steps"]);
    assert!(o.contains('#'), "the map is the result: {o}");
    let course = dir.join("c.txt");
    let (o, e) = both(&["course", "--kind", "steps", "--out", p(&course)]);
    assert!(o.is_empty() && e.contains("wrote"), "{o}|{e}");
    let svg = dir.join("e.svg");
    let (o, e) = both(&["show", "--svg", p(&svg)]);
    assert!(o.is_empty() && e.contains("wrote"), "{o}|{e}");
    let run = dir.join("run");
    let (o, _) = both(&["train", "--episodes", "100", "-q", "--out", p(&run)]);
    assert!(o.contains("final reward"), "{o}");
    let (o, _) = both(&["eval", "--policy", p(&run.join("policy.json")), "--episodes", "5"]);
    assert!(o.contains("reward"), "{o}");
}

/// `verify` shows its progress on stderr when stderr is not a terminal too
/// (a line at the start and every few seconds), not on stdout, and not with --quiet.
#[test]
fn verify_progress_is_on_stderr_when_it_is_not_a_terminal() {
    let out = modlearn(&["verify", "--controller", "hand-fast", "-n", "4"]);
    assert!(out.status.success());
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(stderr.lines().any(|l| l.starts_with("verify: exploring")), "{stderr}");
    assert!(!stdout.contains("verify: exploring"), "{stdout}");
    let out = modlearn(&["verify", "--controller", "hand-fast", "-n", "4", "--quiet"]);
    assert!(out.stderr.is_empty(), "{}", String::from_utf8_lossy(&out.stderr));
}
