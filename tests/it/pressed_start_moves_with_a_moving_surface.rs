//! A pressed start against a moving `[[surface]]` (here the vibrating
//! wall's plane written as a surface entry, not as `[wall]`) starts the tool
//! moving with that surface, as it does with a moving `[wall]`: the pad
//! presses it at rest relative to it, and the sensor reads the reference
//! force at t = 0, not the contact damper's kick.

use dynimp::kinematics::tool_pose;
use dynimp::math::Vec3;
use dynimp::model::JointVec;
use dynimp::scenario::Scenario;
use dynimp::sim::{RunOptions, run};

use crate::support;

/// Time step of the central difference of the forward kinematics along
/// q0 +- v0 h (s): truncation (h^2 |d^3 p/dt^3| / 6) and round-off
/// (1e-16 m / h) are both far below the tolerance.
const FD_STEP_S: f64 = 1e-6;
/// Tool velocity against the surface's (m/s): a millionth of its 0.31 m/s.
const VELOCITY_TOL_M_PER_S: f64 = 3e-7;
/// |Fy - reference| at t = 0 (N): a tenth of the 10 N reference; a pad at
/// rest in the world would read the damper's C |v| (about 94 N) on top.
const START_FORCE_TOL_N: f64 = 1.0;
/// The board's motion: A sin(2 pi f t) along its outward normal.
const AMPLITUDE_M: f64 = 0.05;
const FREQUENCY_HZ: f64 = 1.0;

/// The vibrating wall's case with its plane as a `[[surface]]` named
/// `board`: through the wall's point, its +z (the outward normal) turned
/// to world -y by a quarter roll, a short run.
fn vibrating_board() -> Scenario {
    let text = format!(
        "extends = \"base/paper.toml\"\n\
         [task]\nduration_s = 0.001\nforce_n = [0.0, 10.0, 0.0]\n\
         [[surface]]\nname = \"board\"\nshape = \"plane\"\n\
         position_m = [0.0, 0.37, 0.6]\nrpy_deg = [90.0, 0.0, 0.0]\n\
         [surface.motion]\namplitude_m = {AMPLITUDE_M:?}\nfrequency_hz = {FREQUENCY_HZ:?}\n"
    );
    let origin = support::repo().join("scenarios/vibrating_board.toml");
    Scenario::from_text(&text, "vibrating_board".into(), &origin).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_tool_starts_with_the_surfaces_velocity() {
    let s = vibrating_board();
    // d'(0) n = A 2 pi f cos(0) n, with n = -y.
    let v_board = Vec3::new(
        0.0,
        -AMPLITUDE_M * std::f64::consts::TAU * FREQUENCY_HZ,
        0.0,
    );
    let ahead: JointVec<6> = s.q0 + s.v0 * FD_STEP_S;
    let behind: JointVec<6> = s.q0 - s.v0 * FD_STEP_S;
    let (a, b) = (tool_pose(&s.arm, &ahead), tool_pose(&s.arm, &behind));
    let v_tool = (a.translation - b.translation) / (2.0 * FD_STEP_S);
    let turn = a.rotation * b.rotation.transpose();
    let skew = (turn - turn.transpose()) / 2.0;
    let w_tool = Vec3::new(skew[(2, 1)], skew[(0, 2)], skew[(1, 0)]) / (2.0 * FD_STEP_S);
    assert!(
        (v_tool - v_board).norm() < VELOCITY_TOL_M_PER_S,
        "tool {v_tool:?} against board {v_board:?} (m/s)"
    );
    assert!(
        w_tool.norm() < VELOCITY_TOL_M_PER_S,
        "tool rotates: {w_tool:?} rad/s"
    );
}

#[test]
fn the_sensor_reads_the_reference_force_at_the_start() {
    let s = vibrating_board();
    let board = s.surface("board").unwrap();
    let kick = board.material().damping_n_s_per_m * AMPLITUDE_M * std::f64::consts::TAU;
    assert!(
        kick > 10.0 * START_FORCE_TOL_N,
        "the check can fail: kick {kick} N"
    );
    let out = run(&s, &RunOptions::default()).unwrap();
    let fy = out.trace.column("Fy").unwrap()[0];
    let f_ref = s.task().force_n[1];
    assert!(
        (fy - f_ref).abs() < START_FORCE_TOL_N,
        "Fy at t = 0 is {fy} N; at rest in the world it would be about {} N",
        f_ref + kick
    );
}
