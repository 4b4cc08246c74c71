//! Nothing lost, nothing left: a run that fails at run time (exit 1) writes
//! its folder with `status: "failed"`, the error and the trace up to the
//! failure; invalid input (exit 2) leaves nothing; staging folders carry
//! the host and the PID, and a dead process's of this host for the same
//! output, holding dynimp's staging marker, is removed by the next run
//! beside it, while a live one's, another host's, another output's and an
//! unmarked one stay.

use std::path::Path;

use dynimp::builtins;
use dynimp::report::out_dir::STAGING_MARKER;
use dynimp::report::{host_name, staging_owner};

use crate::support;

/// A PID above Linux's largest `pid_max` (2^22): never a live process.
const DEAD_PID: u32 = 4_194_305;

fn nominal_short() -> String {
    builtins::scenario_text("wipe_dynamic")
        .unwrap()
        .replace("duration_s = 0.8", "duration_s = 0.05")
}

fn run(dir: &Path, text: &str) -> (i32, String) {
    std::fs::write(dir.join("s.toml"), text).unwrap();
    let o = support::dynimp()
        .current_dir(dir)
        .args(["run", "s.toml", "--out", "out", "--quiet", "--no-plots"])
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn hidden(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    names.sort();
    names
}

#[test]
fn a_run_failing_at_run_time_keeps_its_trace_and_says_failed() {
    let dir = tempfile::tempdir().unwrap();
    // A penetration bound the run breaks soon after its pressed start
    // (10 N on the 1e5 N/m wall is 1e-4 m at t = 0; the wipe's start pushes
    // the force above 10.5 N within a millisecond).
    let text = format!(
        "{}\n[contact]\nmax_penetration_m = 1.05e-4\n",
        nominal_short()
    );
    let (code, stderr) = run(dir.path(), &text);
    assert_eq!(code, 1, "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    let out = dir.path().join("out");
    let summary: serde_json::Value = support::summary(&out);
    assert_eq!(summary["status"], "failed");
    assert!(
        summary["error"].as_str().unwrap().contains("penetrates"),
        "{summary}"
    );
    assert!(summary["health"].is_object() && summary["steps"].is_u64());
    let trace = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    assert!(trace.lines().count() > 2, "{trace}");
    assert!(out.join("scenario.resolved.toml").is_file());
    assert!(out.join(".dynimp-output").is_file());
    assert!(hidden(dir.path()).is_empty(), "{:?}", hidden(dir.path()));
}

#[test]
fn a_good_run_has_no_status_key_and_invalid_input_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let (code, stderr) = run(dir.path(), &nominal_short());
    assert_eq!(code, 0, "{stderr}");
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("out/summary.json")).unwrap(),
    )
    .unwrap();
    assert!(summary.get("status").is_none() && summary["health"]["ok"].is_boolean());

    let dir = tempfile::tempdir().unwrap();
    let (code, _) = run(
        dir.path(),
        &format!("{}\n[physics]\ndt = -1\n", nominal_short()),
    );
    assert_eq!(code, 2);
    assert!(!dir.path().join("out").exists());
    assert!(hidden(dir.path()).is_empty());
}

#[test]
fn stale_staging_of_this_host_is_removed_and_others_are_kept() {
    let dir = tempfile::tempdir().unwrap();
    let host = host_name();
    let me = std::process::id();
    let stale = format!(".out.tmp-{host}-{DEAD_PID}");
    let stale_old = format!(".out.old-{host}-{DEAD_PID}");
    let live = format!(".out.tmp-{host}-{me}");
    let foreign = format!(".out.tmp-not{host}x-{DEAD_PID}");
    // Named like staging of another output, or unmarked: not ours to delete.
    let other_output = format!(".other.old-{host}-{DEAD_PID}");
    let unmarked = format!(".out.old-{host}-{}", DEAD_PID + 1);
    for n in [
        &stale,
        &stale_old,
        &live,
        &foreign,
        &other_output,
        &unmarked,
    ] {
        std::fs::create_dir(dir.path().join(n)).unwrap();
        assert!(staging_owner(n).is_some(), "{n}");
        if n != &unmarked {
            std::fs::write(dir.path().join(n).join(STAGING_MARKER), "").unwrap();
        }
    }
    assert_eq!(staging_owner(&stale), Some((host.clone(), DEAD_PID)));
    let (code, stderr) = run(dir.path(), &nominal_short());
    assert_eq!(code, 0, "{stderr}");
    let mut kept = vec![live, foreign, other_output, unmarked];
    kept.sort();
    assert_eq!(hidden(dir.path()), kept);
}

#[test]
fn compare_records_a_run_failing_at_run_time() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("good.toml"), nominal_short()).unwrap();
    let bad = format!(
        "{}\n[contact]\nmax_penetration_m = 1.05e-4\n",
        nominal_short()
    );
    std::fs::write(dir.path().join("bad.toml"), bad).unwrap();
    let o = support::dynimp()
        .current_dir(dir.path())
        .args([
            "compare",
            "good.toml",
            "bad.toml",
            "--out",
            "cmp",
            "--quiet",
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("bad: the run failed"), "{stderr}");
    let out = dir.path().join("cmp");
    let read = |f: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(out.join(f)).unwrap()).unwrap()
    };
    let cmp = read("compare.json");
    assert_eq!(cmp["health"][1], "failed", "{cmp}");
    assert!(cmp["errors"][0].is_null(), "{cmp}");
    assert!(
        cmp["errors"][1].as_str().unwrap().contains("penetrates"),
        "{cmp}"
    );
    let md = std::fs::read_to_string(out.join("compare.md")).unwrap();
    assert!(md.contains("B failed at run time"), "{md}");
    let (a, b) = (read("a/summary.json"), read("b/summary.json"));
    assert!(a.get("status").is_none(), "{a}");
    assert_eq!(b["status"], "failed", "{b}");
    assert!(b["steps"].as_u64().unwrap() < a["steps"].as_u64().unwrap());
    assert!(hidden(dir.path()).is_empty(), "{:?}", hidden(dir.path()));
}
