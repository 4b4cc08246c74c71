//! Every bad scenario input gets a one-line error naming the file, the key
//! and the value, and exit code 2; no output folder is left behind.

use std::process::Command;

/// Runs `dynimp run FILE --out DIR --quiet` on a scenario text; returns the
/// exit code, stderr, and whether the output folder exists afterwards.
fn run_scenario(name: &str, text: Option<&str>) -> (i32, String, bool) {
    let dir = std::env::temp_dir().join(format!("dynimp-bad-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("{name}.toml"));
    if let Some(text) = text {
        std::fs::write(&file, text).unwrap();
    }
    let out = dir.join("out");
    let result = Command::new(env!("CARGO_BIN_EXE_dynimp"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .arg("run")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .output()
        .unwrap();
    let exists = out.exists();
    let _ = std::fs::remove_dir_all(&dir);
    (
        result.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&result.stderr).into_owned(),
        exists,
    )
}

fn assert_rejected(name: &str, text: Option<&str>, needles: &[&str]) {
    let (code, stderr, exists) = run_scenario(name, text);
    assert_eq!(code, 2, "{name}: exit code {code}, stderr: {stderr}");
    assert_eq!(
        stderr.trim().lines().count(),
        1,
        "{name}: not one line: {stderr}"
    );
    assert!(
        stderr.contains(&format!("{name}.toml")),
        "{name}: file not named: {stderr}"
    );
    for needle in needles {
        assert!(
            stderr.contains(needle),
            "{name}: '{needle}' missing from: {stderr}"
        );
    }
    assert!(!exists, "{name}: an output folder was left behind");
}

#[test]
fn malformed_toml() {
    assert_rejected("malformed", Some("[task\nduration_s = 0.8\n"), &["line 1"]);
}

#[test]
fn unknown_key() {
    assert_rejected(
        "unknown_key",
        Some("[task]\nduraton_s = 0.8\n"),
        &["duraton_s"],
    );
}

#[test]
fn wrong_type() {
    assert_rejected(
        "wrong_type",
        Some("[task]\nduration_s = \"long\"\n"),
        &["\"long\""],
    );
}

#[test]
fn nan_value() {
    assert_rejected(
        "nan_value",
        Some("[physics]\ndt = nan\n"),
        &["physics.dt", "NaN"],
    );
}

#[test]
fn negative_stiffness() {
    assert_rejected(
        "negative_stiffness",
        Some("[wall]\nstiffness_n_per_m = -5.0\n"),
        &["stiffness_n_per_m", "-5"],
    );
}

#[test]
fn negative_damping() {
    assert_rejected(
        "negative_damping",
        Some("[wall]\ndamping_n_s_per_m = -1.0\n"),
        &["damping_n_s_per_m", "-1"],
    );
}

#[test]
fn negative_duration() {
    assert_rejected(
        "negative_duration",
        Some("[task]\nduration_s = -0.8\n"),
        &["task.duration_s", "-0.8"],
    );
}

#[test]
fn negative_dt() {
    assert_rejected(
        "negative_dt",
        Some("[physics]\ndt = -1e-4\n"),
        &["physics.dt", "-0.0001"],
    );
}

#[test]
fn unreachable_path_pose() {
    assert_rejected(
        "unreachable",
        Some("[task]\nend_m = [-1.5, 0.37, 0.6]\n"),
        &["task.end_m", "t = ", "unreachable"],
    );
}

#[test]
fn wall_never_reached() {
    assert_rejected(
        "far_wall",
        Some("[wall]\noffset_m = 2.0\n"),
        &["wall.offset_m", "2", "never reaches"],
    );
}

#[test]
fn missing_file() {
    assert_rejected("missing", None, &["(file)"]);
}

#[test]
fn a_good_scenario_is_accepted_by_the_same_path() {
    // The harness itself must not reject everything: a minimal valid file
    // (all defaults) runs. A shortened horizon keeps it fast.
    let (code, stderr, exists) = run_scenario(
        "good",
        Some("[task]\nduration_s = 0.02\nend_m = [0.0925, 0.37, 0.6]\n"),
    );
    assert_eq!(code, 0, "{stderr}");
    assert!(exists, "a successful run writes its output folder");
}
