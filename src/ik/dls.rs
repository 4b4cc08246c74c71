//! Damped least squares (module docs of [`super`]): the second method and
//! the search's fallback.

use nalgebra::SMatrix;

use crate::kinematics::{ChainPoses, tool_jacobian_from};
use crate::math::{Pose, log_so3};
use crate::model::{Arm, JointVec};

use super::IkOptions;
use super::chain::Geometry;
use super::driver::{Run, Step, iterate};

/// `dq` scaled down to the norm `max_norm` (rad) if longer.
fn capped<const D: usize>(
    dq: nalgebra::SVector<f64, D>,
    max_norm: f64,
) -> nalgebra::SVector<f64, D> {
    let norm = dq.norm();
    if norm > max_norm {
        dq * (max_norm / norm)
    } else {
        dq
    }
}

/// One damped-least-squares step (module docs) from the chain poses, capped
/// at `max_step_rad`; `None` if the damped system is singular.
pub(super) fn dls_step(poses: &ChainPoses<6>, target: &Pose, o: &IkOptions) -> Option<JointVec<6>> {
    let tool = &poses.tool;
    let j = tool_jacobian_from(poses);
    let mut e = JointVec::<6>::zeros();
    e.fixed_rows_mut::<3>(0)
        .copy_from(&(target.translation - tool.translation));
    e.fixed_rows_mut::<3>(3)
        .copy_from(&log_so3(&(target.rotation * tool.rotation.transpose())));
    // lambda^2 fades with the error below 1 (m ~ rad) so that the last steps
    // are Newton steps (quadratic convergence).
    let lambda2 = o.dls_damping * o.dls_damping * e.norm().min(1.0);
    let damping2 = SMatrix::<f64, 6, 6>::identity() * lambda2;
    let chol = (j * j.transpose() + damping2).cholesky()?;
    Some(capped(j.transpose() * chol.solve(&e), o.max_step_rad))
}

/// Damped least squares (module docs).
pub(super) fn run_dls(
    model: &Arm,
    g: &Geometry,
    target: &Pose,
    seed: &JointVec<6>,
    o: &IkOptions,
) -> Run {
    iterate(model, g, target, seed, o, |poses, _, q| {
        dls_step(poses, target, o).map_or(Step::Stuck, |dq| Step::To(q + dq))
    })
}
