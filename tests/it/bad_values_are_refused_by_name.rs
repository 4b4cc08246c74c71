//! Values that serde or the physics would accept but that make no sense are
//! refused up front with one line naming the dotted key and the value:
//! arrays of the wrong length, a friction curve rising with speed, a force
//! reference pulling away from the surface, impedance constants whose K, C
//! or M overflow, a wall tilt beyond a right angle, a huge integer, a
//! duplicate key, an inertia no rigid body has, and an unwritable `--out`.

use dynimp::builtins;
use dynimp::model::{Arm, ModelError};

use crate::support;

/// The longest error line accepted (characters): the value is cut to ~80.
const MAX_ERROR_LINE_CHARS: usize = 400;

/// The nominal wipe's task and wall, the controller at its defaults (a
/// test may add its own `[controller]`) and the dynamic impedance at its
/// defaults (a test may add keys under `[impedance]`).
fn nominal() -> String {
    let text = builtins::scenario_text("wipe_dynamic").unwrap();
    let end = text.find("\n[controller]").unwrap_or(text.len());
    format!("{}\n[impedance]\nmode = \"dynamic\"\n", &text[..end])
}

/// (exit code, stderr, whether --out exists) of `dynimp run` on `text`.
fn run(text: &str, out: Option<&str>) -> (i32, String, bool) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.toml"), text).unwrap();
    let out_dir = out.map_or(dir.path().join("out"), Into::into);
    let o = support::dynimp()
        .current_dir(dir.path())
        .arg("run")
        .arg("s.toml")
        .arg("--out")
        .arg(&out_dir)
        .args(["--quiet", "--no-plots"])
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        out_dir.exists(),
    )
}

fn assert_refused(text: &str, needles: &[&str]) {
    let (code, stderr, exists) = run(text, None);
    assert_eq!(code, 2, "{stderr}");
    let line = stderr.trim();
    assert_eq!(line.lines().count(), 1, "{stderr}");
    assert!(line.len() <= MAX_ERROR_LINE_CHARS, "{line}");
    for n in needles {
        assert!(line.contains(n), "'{line}' should contain '{n}'");
    }
    assert!(!exists);
}

fn with(section: &str, extra: &str) -> String {
    nominal().replacen(
        &format!("[{section}]\n"),
        &format!("[{section}]\n{extra}\n"),
        1,
    )
}

#[test]
fn arrays_of_the_wrong_length_are_refused() {
    let text = nominal().replace(
        "force_n = [0.0, 10.0, 0.0]",
        "force_n = [0.0, 10.0, 0.0, 5.0]",
    );
    assert_refused(&text, &["task.force_n", "length 4", "length 3"]);
    let long = format!("[{}]", vec!["1.0"; 103].join(", "));
    let text = nominal().replace("force_n = [0.0, 10.0, 0.0]", &format!("force_n = {long}"));
    assert_refused(&text, &["task.force_n", "length 103"]);
    let text = format!(
        "{}\n[controller]\nkd = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]\n",
        nominal()
    );
    assert_refused(&text, &["controller.kd", "length 7", "length 6"]);
}

#[test]
fn kinetic_friction_above_static_is_refused() {
    let text = with("wall", "friction = { mu_static = 0.2, mu_kinetic = 0.5 }");
    assert_refused(&text, &["wall.friction.mu_kinetic", "0.5", "mu_static"]);
}

#[test]
fn a_force_reference_pulling_away_is_refused() {
    let text = nominal().replace("force_n = [0.0, 10.0, 0.0]", "force_n = [0.0, -10.0, 0.0]");
    assert_refused(&text, &["task.force_n[1]", "-10", "pull away"]);
}

#[test]
fn impedance_constants_with_overflowing_k_c_m_are_refused() {
    assert_refused(
        &with("impedance", "omega_n = 1e-200"),
        &["impedance.omega_n", "1e-200", "M ="],
    );
    assert_refused(
        &with("impedance", "design_gain = 1e308\ns_floor = 1e10"),
        &["impedance.design_gain", "1e308", "K ="],
    );
}

#[test]
fn the_tilt_is_blamed_on_the_tilt() {
    assert_refused(
        &with("wall", "tilt_deg = 1e9"),
        &["wall.tilt_deg", "1000000000"],
    );
}

#[test]
fn parse_errors_name_the_key_and_the_whole_value() {
    let text = nominal().replace("duration_s = 0.8", "duration_s = 99999999999999999999999");
    assert_refused(&text, &["task.duration_s", "99999999999999999999999"]);
    let text = nominal().replace("duration_s = 0.8", "duration_s = 0.8\nduration_s = 0.9");
    assert_refused(&text, &["task.duration_s", "duration_s = 0.9", "duplicate"]);
    let huge = format!("description = \"{}\"\n", "y".repeat(10_000_000));
    let text = nominal().replace("description = ", &format!("{huge}description = "));
    assert_refused(&text, &["description"]);
}

#[test]
fn an_inertia_breaking_the_triangle_inequality_is_refused() {
    let first = "ixx=\"0.00863213542\" ixy=\"0\" ixz=\"0\" iyy=\"0.00863213542\" iyz=\"0\" izz=\"0.00339625\"";
    assert!(builtins::ARM_URDF.contains(first));
    let bad = builtins::ARM_URDF.replacen(
        first,
        "ixx=\"0.001\" ixy=\"0\" ixz=\"0\" iyy=\"0.001\" iyz=\"0\" izz=\"0.005\"",
        1,
    );
    let e = Arm::from_urdf_str(&bad).unwrap_err();
    assert!(matches!(e, ModelError::InertiaTriangle { .. }), "{e}");
    let m = e.to_string();
    assert!(m.contains("link '") && m.contains("triangle"), "{m}");
    // A flat plate meets it with equality and is a rigid body.
    let plate = builtins::ARM_URDF.replacen(
        first,
        "ixx=\"0.001\" ixy=\"0\" ixz=\"0\" iyy=\"0.002\" iyz=\"0\" izz=\"0.003\"",
        1,
    );
    Arm::from_urdf_str(&plate).unwrap();
}

#[test]
fn an_unwritable_out_is_refused_before_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("file");
    std::fs::write(&file, "").unwrap();
    // A folder under a regular file can never be created.
    let out = file.join("sub").join("out");
    let (code, stderr, _) = run(&nominal(), Some(out.to_str().unwrap()));
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("--out") && stderr.trim().lines().count() == 1,
        "{stderr}"
    );
}
