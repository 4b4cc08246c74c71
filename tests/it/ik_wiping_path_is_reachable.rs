//! The wiping task of Table 4 (x from +0.10 m to -0.14 m, y = 0.37 m,
//! z = 0.6 m, the pad flush with the wall: tool axes = world axes) is
//! reachable within the joint limits along the whole path, warm-starting each
//! point from the previous one as the controller does, and stays far from
//! singular. The numbers print with `-- --nocapture`.

use dynimp::ik::{IkMethod, IkOptions, solve};
use dynimp::kinematics::{manipulability, tool_jacobian, tool_pose};
use dynimp::math::{Mat3, Pose, Vec3, log_so3};
use dynimp::model::JointVec;

use crate::support::arm;

/// Path start and end x (m), and the fixed y, z (m).
const X_START_M: f64 = 0.10;
const X_END_M: f64 = -0.14;
const Y_M: f64 = 0.37;
const Z_M: f64 = 0.6;
/// Points along the path (1 mm apart).
const POINTS: usize = 241;
/// Round-trip tolerances (m, rad).
const POSITION_TOL_M: f64 = 1e-9;
const ORIENTATION_TOL_RAD: f64 = 1e-9;
/// "Far from singular": manipulability (m^3/rad^3) above this along the
/// path; the arm's median over random joints is about 3e-3.
const MIN_PATH_MANIPULABILITY: f64 = 1e-3;
/// Largest joint change between neighbouring path points (rad): a warm start
/// stays on one branch.
const MAX_JOINT_STEP_RAD: f64 = 0.02;

#[test]
fn wiping_path_is_reachable_within_limits_and_far_from_singular() {
    let model = arm();
    let q_seed = JointVec::<6>::new(0.0, -0.3, -0.9, 0.0, -0.4, 0.0);
    for method in [IkMethod::Search, IkMethod::Dls] {
        let mut q = q_seed;
        let mut min_manipulability = f64::INFINITY;
        let mut max_iterations = 0;
        for k in 0..POINTS {
            let x = X_START_M + (X_END_M - X_START_M) * k as f64 / (POINTS - 1) as f64;
            let target = Pose::new(Mat3::identity(), Vec3::new(x, Y_M, Z_M));
            let s = solve(&model, &target, &q, method, &IkOptions::default())
                .unwrap_or_else(|e| panic!("{method}: x = {x} m: {e}"));
            let pose = tool_pose(&model, &s.q);
            assert!((pose.translation - target.translation).norm() < POSITION_TOL_M);
            assert!(log_so3(&pose.rotation).norm() < ORIENTATION_TOL_RAD);
            assert!(model.within_limits(&s.q));
            if k == 0 {
                println!("{method}: path start q = {:.6?} rad", s.q.as_slice());
            } else {
                let step = (s.q - q).amax();
                assert!(
                    step < MAX_JOINT_STEP_RAD,
                    "{method}: joint jump {step} rad at x = {x}"
                );
            }
            min_manipulability =
                min_manipulability.min(manipulability(&tool_jacobian(&model, &s.q)));
            max_iterations = max_iterations.max(s.iterations);
            q = s.q;
        }
        println!(
            "{method}: min manipulability along the path {min_manipulability:.3e}, max iterations {max_iterations}"
        );
        assert!(min_manipulability > MIN_PATH_MANIPULABILITY);
    }
}
