//! A pressed start against a moving wall (`scenarios/vibrating_wall.toml`,
//! sine phase: the wall starts at full speed toward the pad) starts the tool
//! moving with the wall, so the pad presses it at rest relative to it and the
//! sensor reads the reference force at t = 0, not the contact damper's kick.

use dynimp::kinematics::tool_pose;
use dynimp::model::JointVec;
use dynimp::scenario::{Override, Scenario};
use dynimp::sim::{RunOptions, run};

use crate::support;

/// Time step of the central difference of the forward kinematics along
/// q0 +- v0 h (s): its truncation error (h^2 |d^3 p/dt^3| / 6, below 1e-12
/// m/s here) and round-off (1e-16 m / h) are both far below the tolerance.
const FD_STEP_S: f64 = 1e-6;
/// Tool velocity against the wall's (m/s): a millionth of the wall's
/// 0.31 m/s, far above the difference's error.
const VELOCITY_TOL_M_PER_S: f64 = 3e-7;
/// |Fy - reference| at t = 0 (N): a tenth of the 10 N reference. A pad at
/// rest in the world would read the contact damper's C_w |v_w| (about 94 N)
/// on top of it.
const START_FORCE_TOL_N: f64 = 1.0;

fn vibrating_wall() -> Scenario {
    let path = support::repo().join("scenarios/vibrating_wall.toml");
    Scenario::load(&path).unwrap()
}

#[test]
fn the_tool_starts_with_the_walls_velocity_and_no_rotation() {
    let s = vibrating_wall();
    let arm = &s.arm;
    let p0 = tool_pose(arm, &s.q0).translation;
    let v_wall = s
        .surface("wall")
        .unwrap()
        .signed_distance(&p0, 0.0)
        .velocity_w;
    assert!(v_wall.norm() > 0.3, "the wall moves at t = 0: {v_wall:?}");
    let ahead: JointVec<6> = s.q0 + s.v0 * FD_STEP_S;
    let behind: JointVec<6> = s.q0 - s.v0 * FD_STEP_S;
    let (a, b) = (tool_pose(arm, &ahead), tool_pose(arm, &behind));
    let v_tool = (a.translation - b.translation) / (2.0 * FD_STEP_S);
    // The turn over 2h is tiny: read its axis-angle from the skew part,
    // (R - R^T) / 2 = sin(theta) [k]x, not from acos of the trace.
    let turn = a.rotation * b.rotation.transpose();
    let skew = (turn - turn.transpose()) / 2.0;
    let w_tool =
        nalgebra::Vector3::new(skew[(2, 1)], skew[(0, 2)], skew[(1, 0)]) / (2.0 * FD_STEP_S);
    assert!(
        (v_tool - v_wall).norm() < VELOCITY_TOL_M_PER_S,
        "tool {v_tool:?} against wall {v_wall:?} (m/s)"
    );
    assert!(
        w_tool.norm() < VELOCITY_TOL_M_PER_S,
        "tool rotates: {w_tool:?} rad/s"
    );
}

#[test]
fn the_sensor_reads_the_reference_force_at_the_start() {
    let s = vibrating_wall()
        .with_overrides(&["task.duration_s=0.001".parse::<Override>().unwrap()])
        .unwrap();
    let wall = s.surface("wall").unwrap();
    let p0 = tool_pose(&s.arm, &s.q0).translation;
    let v_wall = wall.signed_distance(&p0, 0.0).velocity_w;
    let kick = wall.material().damping_n_s_per_m * v_wall.norm();
    assert!(
        kick > 10.0 * START_FORCE_TOL_N,
        "the check can fail: kick {kick} N"
    );
    let out = run(&s, &RunOptions::default()).unwrap();
    let fy = out.trace.column("Fy").unwrap()[0];
    assert!(
        (fy - s.task().force_n[1]).abs() < START_FORCE_TOL_N,
        "Fy at t = 0 is {fy} N; at rest in the world it would be about {} N",
        s.task().force_n[1] + kick
    );
}

#[test]
fn a_still_wall_or_a_touching_start_starts_at_rest() {
    let still = Scenario::load(&support::repo().join("scenarios/wipe_dynamic.toml")).unwrap();
    assert_eq!(still.v0, JointVec::<6>::zeros());
    let touching = vibrating_wall()
        .with_overrides(&["task.start=\"touching\"".parse::<Override>().unwrap()])
        .unwrap();
    assert_eq!(touching.v0, JointVec::<6>::zeros());
}
