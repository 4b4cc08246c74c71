//! Every bad scenario input gets a one-line error naming the file, the key
//! and the value, and exit code 2; no output folder is left behind.

use crate::support;

/// Runs `dynimp run FILE --out DIR --quiet` on a scenario text; returns the
/// exit code, stderr, and whether the output folder exists afterwards.
fn run_scenario(name: &str, text: Option<&str>) -> (i32, String, bool) {
    let dir = support::temp_path(&format!("bad-{name}"));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("{name}.toml"));
    if let Some(text) = text {
        std::fs::write(&file, text).unwrap();
    }
    let out = dir.join("out");
    let result = support::dynimp()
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

#[test]
fn negative_gravity() {
    assert_rejected(
        "neg_gravity",
        Some("[physics]\ngravity = -9.81\n"),
        &["physics.gravity", "-9.81"],
    );
}

#[test]
fn zero_solver_iterations() {
    assert_rejected(
        "zero_iterations",
        Some("[physics]\nsolver_iterations = 0\n"),
        &["physics.solver_iterations"],
    );
}

#[test]
fn negative_penetration_bound() {
    assert_rejected(
        "neg_penetration",
        Some("[contact]\nmax_penetration_m = -1.0\n"),
        &["contact.max_penetration_m", "-1"],
    );
}

#[test]
fn negative_sensor_noise() {
    assert_rejected(
        "neg_noise",
        Some("[contact.sensor]\nnoise_force_std_n = -1.0\n"),
        &["contact.sensor.noise_force_std_n", "-1"],
    );
}

#[test]
fn a_wall_already_inside_the_pad() {
    assert_rejected(
        "neg_offset",
        Some("[wall]\noffset_m = -0.02\n"),
        &["wall.offset_m", "-0.02"],
    );
}

#[test]
fn unknown_key_in_a_tagged_table_is_one_line() {
    assert_rejected(
        "tagged",
        Some("[impedance]\nmode = \"fixed\"\nfoo = 1\n"),
        &["foo"],
    );
}

#[test]
fn zero_damping_ratio_says_positive() {
    assert_rejected(
        "zeta",
        Some("[impedance]\nmode = \"dynamic\"\nzeta = 0.0\n"),
        &["impedance.zeta", "positive"],
    );
}

#[test]
fn a_foreign_output_folder_is_never_replaced() {
    let dir = support::temp_path("foreign");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("notes.txt"), "precious").unwrap();
    let out = support::dynimp()
        .args(["run", "scenarios/wipe_dynamic.toml", "--quiet", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    let kept = std::fs::read_to_string(dir.join("notes.txt")).ok();
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("not written by dynimp"));
    assert_eq!(kept.as_deref(), Some("precious"));
}
