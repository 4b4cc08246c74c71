//! Ctrl-C (SIGINT) and SIGTERM end `run`, `reproduce` and `compare`
//! cleanly: the stepping stops, exit 130 with one line on stderr, no
//! staging folder is left, and an earlier output folder is left as it was.

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use crate::support::{self, entries};

/// Longest wait (s) for a signalled process to exit: it stops before its
/// next physics step, and removing the staging folder is quick.
const EXIT_WAIT_S: f64 = 30.0;
/// Longest wait (s) for a run to start writing its staging folder (the
/// scenario loads and the first steps run in well under a second).
const START_WAIT_S: f64 = 60.0;

fn spawn(dir: &Path, args: &[&str]) -> Child {
    support::dynimp()
        .current_dir(dir)
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits until a `.tmp-` staging folder appears in `dir`.
fn wait_for_staging(dir: &Path, child: &mut Child) {
    let start = Instant::now();
    while !entries(dir).iter().any(|n| n.contains(".tmp-")) {
        assert!(child.try_wait().unwrap().is_none(), "exited before staging");
        assert!(start.elapsed().as_secs_f64() < START_WAIT_S, "no staging");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Sends `signal` to the child, waits for it, and returns (exit code, stderr).
fn signal_and_wait(mut child: Child, signal: &str) -> (i32, String) {
    let status = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed().as_secs_f64() > EXIT_WAIT_S {
            child.kill().unwrap();
            panic!("still running {EXIT_WAIT_S} s after {signal}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn assert_clean_end(code: i32, stderr: &str) {
    assert_eq!(code, 130, "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("interrupted"), "{stderr}");
}

/// A run of the nominal wipe stretched to 60 s (minutes of stepping).
const LONG_RUN: [&str; 8] = [
    "run",
    "wipe_dynamic",
    "--set",
    "task.duration_s=60",
    "--out",
    "out",
    "--quiet",
    "--no-plots",
];

#[test]
fn sigint_stops_a_run_and_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let mut child = spawn(dir.path(), &LONG_RUN);
    wait_for_staging(dir.path(), &mut child);
    let (code, stderr) = signal_and_wait(child, "INT");
    assert_clean_end(code, &stderr);
    assert!(entries(dir.path()).is_empty(), "{:?}", entries(dir.path()));
}

#[test]
fn sigterm_stops_a_run_and_keeps_the_earlier_output() {
    let dir = tempfile::tempdir().unwrap();
    // An earlier output of the same folder.
    let earlier = support::dynimp()
        .current_dir(dir.path())
        .args([
            "run",
            "wipe_dynamic",
            "--set",
            "task.duration_s=0.01",
            "--out",
            "out",
            "--quiet",
            "--no-plots",
            "--no-replay",
        ])
        .output()
        .unwrap();
    assert_eq!(earlier.status.code(), Some(0));
    let before = std::fs::read(dir.path().join("out/summary.json")).unwrap();

    let mut child = spawn(dir.path(), &LONG_RUN);
    wait_for_staging(dir.path(), &mut child);
    let (code, stderr) = signal_and_wait(child, "TERM");
    assert_clean_end(code, &stderr);
    assert_eq!(entries(dir.path()), ["out"]);
    assert_eq!(
        std::fs::read(dir.path().join("out/summary.json")).unwrap(),
        before
    );
}

#[test]
fn sigint_stops_reproduce_and_compare() {
    for args in [
        vec![
            "reproduce",
            "--set",
            "task.duration_s=60",
            "--out",
            "rep",
            "--quiet",
        ],
        vec![
            "compare",
            "wipe_dynamic",
            "wipe_fixed",
            "--set",
            "task.duration_s=60",
            "--out",
            "cmp",
            "--quiet",
        ],
    ] {
        let dir = tempfile::tempdir().unwrap();
        let child = spawn(dir.path(), &args);
        // Neither stages anything before its runs end: give them time to
        // load and start stepping (the 60 s runs take minutes).
        std::thread::sleep(Duration::from_secs(2));
        let (code, stderr) = signal_and_wait(child, "INT");
        assert_clean_end(code, &stderr);
        assert!(
            entries(dir.path()).is_empty(),
            "{args:?}: {:?}",
            entries(dir.path())
        );
    }
}
