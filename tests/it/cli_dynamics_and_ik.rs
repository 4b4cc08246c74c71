//! `dynimp dynamics` and `dynimp ik`: the JSON keys other tools read, the
//! numbers against the library, and every bad argument's one-line error
//! with exit code 2.

use std::process::Output;

use dynimp::dynamics::{mass_matrix, rnea};
use dynimp::kinematics::tool_pose;
use dynimp::math::{Vec3, rpy_to_rot};
use dynimp::model::JointVec;
use serde_json::Value;

use crate::support::{self, arm};

/// Agreement between the CLI's printed numbers and the library (printed
/// with round-trip precision, so exact up to the last bit).
const PRINT_TOL: f64 = 1e-12;
/// IK round trip through the CLI: tool position (m) and rotation (rad).
const IK_POSITION_TOL_M: f64 = 1e-9;
/// See `IK_POSITION_TOL_M`.
const IK_ORIENTATION_TOL_RAD: f64 = 1e-9;

fn dynimp(args: &[&str]) -> Output {
    support::dynimp().args(args).output().unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .flat_map(|x| {
            if x.is_array() {
                floats(x)
            } else {
                vec![x.as_f64().unwrap()]
            }
        })
        .collect()
}

#[test]
fn dynamics_prints_every_key_and_matches_the_library() {
    let out = dynimp(&[
        "dynamics",
        "--q",
        "0.3,-0.5,0.8,0.2,-0.4,0.6",
        "--v=-0.1,0.2,0.3,-0.4,0.5,0.6",
        "--a",
        "1,2,3,4,5,6",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "q",
        "v",
        "a",
        "mass_matrix",
        "gravity",
        "bias",
        "tau",
        "friction",
        "tool_position",
        "tool_rotation",
        "jacobian",
    ] {
        assert!(json.get(key).is_some(), "missing key {key}");
    }
    let arm = arm();
    let q = JointVec::<6>::from([0.3, -0.5, 0.8, 0.2, -0.4, 0.6]);
    let v = JointVec::<6>::from([-0.1, 0.2, 0.3, -0.4, 0.5, 0.6]);
    let a = JointVec::<6>::from([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    let g = Vec3::new(0.0, 0.0, -9.81);
    assert_eq!(floats(&json["v"]), v.as_slice());
    let tau = rnea(&arm, &q, &v, &a, &g);
    for (x, y) in floats(&json["tau"]).iter().zip(tau.iter()) {
        assert!((x - y).abs() < PRINT_TOL);
    }
    let m = mass_matrix(&arm, &q);
    let printed = floats(&json["mass_matrix"]);
    for i in 0..6 {
        for j in 0..6 {
            assert!((printed[6 * i + j] - m[(i, j)]).abs() < PRINT_TOL);
        }
    }
    // tool_rotation holds the rows of R_WT.
    let r = tool_pose(&arm, &q).rotation;
    let rows = floats(&json["tool_rotation"]);
    assert!((rows[1] - r[(0, 1)]).abs() < PRINT_TOL && (rows[3] - r[(1, 0)]).abs() < PRINT_TOL);
}

#[test]
fn dynamics_random_prints_one_object_per_line() {
    let out = dynimp(&["dynamics", "--random", "3", "--seed", "7"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 3);
    for line in lines {
        let json: Value = serde_json::from_str(line).unwrap();
        assert!(
            floats(&json["q"])
                .iter()
                .all(|q| q.abs() <= std::f64::consts::PI)
        );
        assert!(floats(&json["v"]).iter().all(|v| v.abs() <= 2.0));
    }
}

#[test]
fn ik_round_trips_through_the_cli() {
    let out = dynimp(&[
        "ik",
        "--position",
        "0.1,0.37,0.6",
        "--rpy",
        "0,0,0",
        "--seed",
        "0,0.2,-0.85,0,-0.95,0",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["method"], "search");
    let q = JointVec::<6>::from_column_slice(&floats(&json["q"]));
    let pose = tool_pose(&arm(), &q);
    assert!((pose.translation - Vec3::new(0.1, 0.37, 0.6)).norm() < IK_POSITION_TOL_M);
    assert!((pose.rotation - rpy_to_rot(&Vec3::zeros())).norm() < IK_ORIENTATION_TOL_RAD);
    assert!(json["position_error"].as_f64().unwrap() < IK_POSITION_TOL_M);
    assert!(json["iterations"].as_u64().is_some());
}

fn assert_input_error(args: &[&str], needle: &str) {
    let out = dynimp(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert_eq!(
        stderr.trim().lines().count(),
        1,
        "{args:?}: not one line: {stderr}"
    );
    assert!(
        stderr.contains(needle),
        "{args:?}: '{needle}' missing from {stderr}"
    );
}

#[test]
fn bad_arguments_exit_2_naming_the_argument() {
    assert_input_error(&["dynamics", "--q", "0.1,0.2"], "--q");
    assert_input_error(&["dynamics", "--q", "0.1,0.2,x,0,0,0"], "'x'");
    assert_input_error(&["dynamics", "--q", "0.1,0.2,NaN,0,0,0"], "--q");
    assert_input_error(&["dynamics", "--q", "0,0,0,0,0,0", "--v", "1,2"], "--v");
    assert_input_error(
        &["dynamics", "--q", "0,0,0,0,0,0", "--urdf", "missing.urdf"],
        "missing.urdf",
    );
    assert_input_error(
        &["ik", "--position", "0.1,0.37", "--rpy", "0,0,0"],
        "--position",
    );
    assert_input_error(
        &[
            "ik",
            "--position",
            "0.1,0.37,0.6",
            "--rpy",
            "0,0,0",
            "--method",
            "magic",
        ],
        "--method",
    );
}

#[test]
fn an_unreachable_pose_exits_2_with_the_residual() {
    assert_input_error(
        &["ik", "--position", "2,0,0.5", "--rpy", "0,0,0"],
        "residual",
    );
}

#[test]
fn negative_numbers_parse_in_both_forms() {
    let a = dynimp(&["dynamics", "--q", "-0.3,0.5,0,0,0,0"]);
    let b = dynimp(&["dynamics", "--q=-0.3,0.5,0,0,0,0"]);
    assert!(a.status.success() && b.status.success());
    assert_eq!(a.stdout, b.stdout);
}
