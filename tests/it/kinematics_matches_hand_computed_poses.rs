//! Forward kinematics against poses computed by hand from the rpy6 geometry
//! (Table 3: axes z, x, x, z, x, y; links along +z, L = 0.175, 0.2, 0.18,
//! 0.105, 0.07, 0.174 m; tool = tip of link 6 rotated Rx(+90 deg)), the tool
//! frame convention at a flush posture, and the Jacobian against central
//! finite differences of FK.

use std::f64::consts::{FRAC_PI_2, PI};

use dynimp::kinematics::{forward_kinematics, tool_jacobian, tool_pose};
use dynimp::math::{Mat3, SplitMix64, Vec3, log_so3, rot_x, rot_y, rot_z};
use dynimp::model::{Arm, JointVec};

use crate::support::arm;

/// Agreement of FK with a hand-computed pose (m for positions, entries of
/// rotation matrices for orientations).
const FK_TOL: f64 = 1e-12;
/// Central-difference step (rad).
const FD_STEP_RAD: f64 = 1e-6;
/// Agreement of the Jacobian with central differences (m/rad, rad/rad).
const FD_TOL: f64 = 1e-8;

/// Link lengths L1..L6 (m), Table 3.
const L: [f64; 6] = [0.175, 0.2, 0.18, 0.105, 0.07, 0.174];

fn q(values: [f64; 6]) -> JointVec<6> {
    JointVec::from_row_slice(&values)
}

fn assert_pose(model: &Arm, joints: [f64; 6], p: Vec3, r: Mat3) {
    let x = tool_pose(model, &q(joints));
    assert!(
        (x.translation - p).norm() < FK_TOL,
        "q = {joints:?}: tool at {:?}, expected {:?}",
        x.translation.as_slice(),
        p.as_slice()
    );
    assert!(
        (x.rotation - r).norm() < FK_TOL,
        "q = {joints:?}: R_WT = {}, expected {r}",
        x.rotation
    );
}

#[test]
fn zero_pose_points_straight_up_with_tool_rotated_about_x() {
    let total: f64 = L.iter().sum();
    assert!((total - 0.904).abs() < FK_TOL);
    assert_pose(
        &arm(),
        [0.0; 6],
        Vec3::new(0.0, 0.0, 0.904),
        rot_x(FRAC_PI_2),
    );
}

#[test]
fn shoulder_at_90_degrees_lays_the_arm_along_minus_y() {
    // Rx(pi/2) turns +z into -y: everything beyond joint 2 (at z = L1) lies
    // along -y, the tool rotated by Rx(pi/2) Rx(pi/2) = Rx(pi).
    let beyond: f64 = L[1..].iter().sum();
    assert_pose(
        &arm(),
        [0.0, FRAC_PI_2, 0.0, 0.0, 0.0, 0.0],
        Vec3::new(0.0, -beyond, L[0]),
        rot_x(PI),
    );
    // Base turned by +90 deg: -y becomes +x.
    assert_pose(
        &arm(),
        [FRAC_PI_2, FRAC_PI_2, 0.0, 0.0, 0.0, 0.0],
        Vec3::new(beyond, 0.0, L[0]),
        rot_z(FRAC_PI_2) * rot_x(PI),
    );
}

#[test]
fn joint6_swings_link6_about_its_y_axis() {
    // Joint 6 sits at z = L1 + .. + L5; Ry(pi/2) turns link 6 (+z) into +x.
    let z6: f64 = L[..5].iter().sum();
    assert_pose(
        &arm(),
        [0.0, 0.0, 0.0, 0.0, 0.0, FRAC_PI_2],
        Vec3::new(L[5], 0.0, z6),
        rot_y(FRAC_PI_2) * rot_x(FRAC_PI_2),
    );
    // Wrist bent by q5 = pi/2 at joint 5 (z = L1 + .. + L4): links 5-6 along -y.
    let z5: f64 = L[..4].iter().sum();
    assert_pose(
        &arm(),
        [0.0, 0.0, 0.0, 0.0, FRAC_PI_2, 0.0],
        Vec3::new(0.0, -(L[4] + L[5]), z5),
        rot_x(PI),
    );
}

#[test]
fn tool_axes_equal_world_axes_when_link6_points_along_world_y() {
    // q2 + q3 + q5 = -pi/2 (q1 = q4 = q6 = 0) turns link 6's +z into world +y:
    // the flush wiping posture, where tool +y (the pad normal) = link 6's +z
    // and the tool axes are the world axes.
    let model = arm();
    for joints in [
        [0.0, -FRAC_PI_2, 0.0, 0.0, 0.0, 0.0],
        [0.0, -0.3, -0.9, 0.0, 1.2 - FRAC_PI_2, 0.0],
    ] {
        let poses = forward_kinematics(&model, &q(joints));
        let link6_z = poses.bodies[5].rotation * Vec3::z();
        assert!((link6_z - Vec3::y()).norm() < FK_TOL, "q = {joints:?}");
        let r = poses.tool.rotation;
        assert!(
            (r - Mat3::identity()).norm() < FK_TOL,
            "q = {joints:?}: R_WT = {r}"
        );
        assert!((r * Vec3::y() - link6_z).norm() < FK_TOL);
    }
    // The straight posture of the first case, by hand: tool at (0, L2 + .. + L6, L1).
    let beyond: f64 = L[1..].iter().sum();
    assert_pose(
        &model,
        [0.0, -FRAC_PI_2, 0.0, 0.0, 0.0, 0.0],
        Vec3::new(0.0, beyond, L[0]),
        Mat3::identity(),
    );
}

#[test]
fn jacobian_matches_central_differences_of_fk() {
    let model = arm();
    let mut rng = SplitMix64::new(11);
    for _ in 0..50 {
        let q0 = JointVec::<6>::from_fn(|_, _| rng.range(-PI, PI));
        let j = tool_jacobian(&model, &q0);
        for i in 0..6 {
            let mut plus = q0;
            let mut minus = q0;
            plus[i] += FD_STEP_RAD;
            minus[i] -= FD_STEP_RAD;
            let (xp, xm) = (tool_pose(&model, &plus), tool_pose(&model, &minus));
            let v = (xp.translation - xm.translation) / (2.0 * FD_STEP_RAD);
            let w = log_so3(&(xp.rotation * xm.rotation.transpose())) / (2.0 * FD_STEP_RAD);
            let col = j.column(i);
            let lin_err = (col.fixed_rows::<3>(0) - v).norm();
            let ang_err = (col.fixed_rows::<3>(3) - w).norm();
            assert!(
                lin_err < FD_TOL && ang_err < FD_TOL,
                "q = {:?}, column {i}: linear error {lin_err:e}, angular error {ang_err:e}",
                q0.as_slice()
            );
        }
    }
}
