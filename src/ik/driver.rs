//! The iteration driver shared by the search and DLS: forward kinematics,
//! the residual test, the method's step and the joint limits, until
//! convergence or the iteration budget runs out.

use std::f64::consts::TAU;

use crate::kinematics::ChainPoses;
use crate::math::{Pose, Vec3, log_so3};
use crate::model::{Arm, JointVec};

use super::IkOptions;
use super::chain::{Geometry, SinCos, chain_poses_from, joint_sin_cos};

/// `angle` shifted by a multiple of 2 pi into `[lower, upper]` (rad), if possible.
pub(super) fn into_limits(angle: f64, lower: f64, upper: f64) -> Option<f64> {
    if (lower..=upper).contains(&angle) {
        return Some(angle);
    }
    let shifted = angle + ((lower - angle) / TAU).ceil() * TAU;
    (shifted <= upper).then_some(shifted)
}

/// Position (m) and orientation (rad) residuals of `tool` against the target.
pub(super) fn residual(tool: &Pose, target: &Pose) -> (f64, f64) {
    (
        (target.translation - tool.translation).norm(),
        log_so3(&(tool.rotation.transpose() * target.rotation)).norm(),
    )
}

/// Both [`residual`]s (m, rad) if they are below tolerance, the
/// orientation's logarithm taken only when the cheaper bounds leave it open:
/// the angle `t` of `R_WT^T R_ref` is at least `sin t = |R - R^T| / (2 sqrt 2)`
/// (Frobenius norm of the skew part, `|d| / 2` below).
fn within_tolerance(tool: &Pose, target: &Pose, o: &IkOptions) -> Option<(f64, f64)> {
    let e_p = (target.translation - tool.translation).norm();
    if e_p >= o.position_tolerance_m {
        return None;
    }
    let r = tool.rotation.transpose() * target.rotation;
    let d = Vec3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    );
    let tol_r = o.orientation_tolerance_rad;
    if 0.25 * d.norm_squared() >= tol_r * tol_r {
        return None;
    }
    let e_r = log_so3(&r).norm();
    (e_r < tol_r).then_some((e_p, e_r))
}

/// The outcome of one method's iteration.
pub(super) struct Run {
    pub(super) q: JointVec<6>,
    pub(super) iterations: usize,
    pub(super) position_error_m: f64,
    pub(super) orientation_error_rad: f64,
    pub(super) converged: bool,
    /// The search's last Process 1 had to clamp (target out of reach).
    pub(super) clamped: bool,
    /// A branch could not be brought within the limits, or the last step was
    /// clamped to one: (joint, angle wanted).
    pub(super) limit_violation: Option<(usize, f64)>,
}

/// What one iteration of a method decided.
pub(super) enum Step {
    /// Move to these joints (rad; brought within the limits by the driver).
    To(JointVec<6>),
    /// No step is possible (a singular linear system).
    Stuck,
    /// No branch within the limits: (joint, angle).
    Limit((usize, f64)),
}

/// The iteration driver shared by both methods: FK, residual test, the
/// method's step, the limits, until convergence or the budget runs out.
pub(super) fn iterate(
    model: &Arm,
    g: &Geometry,
    target: &Pose,
    seed: &JointVec<6>,
    o: &IkOptions,
    mut step: impl FnMut(&ChainPoses<6>, &[SinCos; 6], &JointVec<6>) -> Step,
) -> Run {
    let (lower, upper) = (model.lower_limits(), model.upper_limits());
    let mut q = *seed;
    let mut iterations = 0;
    // The last joint a step clamped to a limit (and the angle it wanted).
    let mut clamped_joint: Option<(usize, f64)> = None;
    loop {
        let sc = joint_sin_cos(&q);
        let poses = chain_poses_from(g, &sc);
        let within = within_tolerance(&poses.tool, target, o);
        let converged = within.is_some();
        // The run as it stands, returned when the iteration stops here.
        let run = |iterations| {
            let (e_p, e_r) = within.unwrap_or_else(|| residual(&poses.tool, target));
            Run {
                q,
                iterations,
                position_error_m: e_p,
                orientation_error_rad: e_r,
                converged,
                clamped: false,
                // Reported if that joint still sits on its limit.
                limit_violation: clamped_joint
                    .filter(|&(i, _)| !converged && (q[i] == lower[i] || q[i] == upper[i])),
            }
        };
        if converged || iterations == o.max_iterations {
            return run(iterations);
        }
        match step(&poses, &sc, &q) {
            Step::To(next) => {
                if let Some(i) =
                    (0..6).find(|&i| into_limits(next[i], lower[i], upper[i]).is_none())
                {
                    clamped_joint = Some((i, next[i]));
                }
                iterations += 1;
                q = bring_within_limits(&next, &lower, &upper);
            }
            Step::Stuck => return run(iterations),
            Step::Limit(violation) => {
                return Run {
                    limit_violation: Some(violation),
                    ..run(iterations + 1)
                };
            }
        }
    }
}

/// Each angle (rad) shifted by 2 pi into its limits where that is possible,
/// clamped to them otherwise.
pub(super) fn bring_within_limits(
    q: &JointVec<6>,
    lower: &JointVec<6>,
    upper: &JointVec<6>,
) -> JointVec<6> {
    JointVec::from_fn(|i, _| {
        into_limits(q[i], lower[i], upper[i]).unwrap_or(q[i].clamp(lower[i], upper[i]))
    })
}
