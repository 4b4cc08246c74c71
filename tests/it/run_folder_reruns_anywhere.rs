//! A run folder is self-contained: it holds `robot.urdf`, and its
//! `scenario.resolved.toml` names it relatively and keeps the scenario's
//! name and the `--set` overrides, so re-running it from another working
//! directory gives a byte-identical trace. A `--set` of an unknown key is
//! a one-line error naming it (exit 2).

use crate::support::{self, dynimp_in as dynimp};

const SHORT: [&str; 4] = [
    "--set",
    "task.duration_s=0.1",
    "--set",
    "task.end_m=[0.07, 0.37, 0.6]",
];

#[test]
fn a_run_folder_reruns_bit_identically_from_elsewhere() {
    let tmp = tempfile::tempdir().unwrap();
    let first = tmp.path().join("first");
    std::fs::create_dir_all(&first).unwrap();
    let mut args = vec!["run", "wipe_dynamic", "--out", "a", "--quiet", "--no-plots"];
    args.extend(SHORT);
    args.extend(["--set", "task.force_n=[0, 12, 0]"]);
    let out = dynimp(&first, &args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let a = first.join("a");
    assert_eq!(
        std::fs::read_to_string(a.join("robot.urdf")).unwrap(),
        dynimp::builtins::ARM_URDF
    );
    let resolved = std::fs::read_to_string(a.join("scenario.resolved.toml")).unwrap();
    assert!(resolved.contains("urdf = \"robot.urdf\""), "{resolved}");
    assert!(resolved.contains("name = \"wipe_dynamic\""), "{resolved}");
    assert!(resolved.contains("duration_s = 0.1"), "{resolved}");
    assert!(resolved.contains("12.0"), "{resolved}");
    assert!(a.join("trace.columns.json").is_file());

    // From another working directory, by a path through a parent folder.
    let elsewhere = tmp.path().join("elsewhere/deeper");
    std::fs::create_dir_all(&elsewhere).unwrap();
    let rerun = a.join("scenario.resolved.toml");
    let out = dynimp(
        &elsewhere,
        &[
            "run",
            rerun.to_str().unwrap(),
            "--out",
            "b",
            "--quiet",
            "--no-plots",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let b = elsewhere.join("b");
    assert!(
        std::fs::read(a.join("trace.csv")).unwrap() == std::fs::read(b.join("trace.csv")).unwrap(),
        "the re-run's trace differs"
    );
    let summary: serde_json::Value = support::summary(&b);
    assert_eq!(summary["scenario"], "wipe_dynamic");
    assert_eq!(
        std::fs::read_to_string(b.join("scenario.resolved.toml")).unwrap(),
        resolved
    );
    // The default output folder keeps the name too.
    let out = dynimp(
        &elsewhere,
        &["run", rerun.to_str().unwrap(), "--quiet", "--no-plots"],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(elsewhere.join("runs/wipe_dynamic/trace.csv").is_file());
}

#[test]
fn an_unknown_set_key_is_one_line_naming_it() {
    let tmp = tempfile::tempdir().unwrap();
    for cmd in [
        vec!["run", "wipe_dynamic", "--set", "wall.stifness_n_per_m=2e5"],
        vec![
            "compare",
            "wipe_fixed",
            "wipe_dynamic",
            "--set",
            "wall.stifness_n_per_m=2e5",
        ],
        vec!["reproduce", "--set", "wall.stifness_n_per_m=2e5"],
    ] {
        let out = dynimp(tmp.path(), &cmd);
        assert_eq!(out.status.code(), Some(2), "{cmd:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains("wall.stifness_n_per_m"), "{err}");
        assert!(
            err.contains("stiffness_n_per_m"),
            "lists the known keys: {err}"
        );
    }
    // A bad value is validated like the file.
    let out = dynimp(
        tmp.path(),
        &["run", "wipe_dynamic", "--set", "task.duration_s=-1"],
    );
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("task.duration_s"), "{err}");
    assert!(!tmp.path().join("runs").exists());
}
