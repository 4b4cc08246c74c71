//! Forward kinematics and the geometric Jacobian of the `tool` frame.
//!
//! Frames: W is the world (z up, the base at the origin, = the task frame),
//! B_i the body frame of joint i (its child frame, rotated by q_i), T the
//! `tool` frame. All results are expressed in world axes.

use nalgebra::SMatrix;

use crate::math::{Pose, Vec3, rotation_about_axis};
use crate::model::{JointVec, RobotModel};

/// 6xN geometric Jacobian of the tool point: rows 0-2 map joint rates to the
/// tool origin's linear velocity (m/s, world axes), rows 3-5 to the tool's
/// angular velocity (rad/s, world axes).
pub type Jacobian<const N: usize> = SMatrix<f64, 6, N>;

/// Every frame of the chain at one configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainPoses<const N: usize> {
    /// `X_WBi`: each body frame in world (after its joint's rotation).
    pub bodies: [Pose; N],
    /// Each joint's unit axis in world axes.
    pub axes_w: [Vec3; N],
    /// `X_WT`: the tool frame in world.
    pub tool: Pose,
}

/// Forward kinematics of every body frame and of the tool frame at joint
/// angles `q` (rad).
pub fn forward_kinematics<const N: usize>(model: &RobotModel<N>, q: &JointVec<N>) -> ChainPoses<N> {
    let mut bodies = [Pose::identity(); N];
    let mut axes_w = [Vec3::zeros(); N];
    let mut x_wp = Pose::identity();
    for (i, joint) in model.joints.iter().enumerate() {
        let x_wj = x_wp.compose(&joint.origin);
        axes_w[i] = x_wj.rotation * joint.axis;
        let x_wb = Pose::new(
            x_wj.rotation * rotation_about_axis(&joint.axis, q[i]),
            x_wj.translation,
        );
        bodies[i] = x_wb;
        x_wp = x_wb;
    }
    ChainPoses {
        bodies,
        axes_w,
        tool: x_wp.compose(&model.tool),
    }
}

/// `X_WT`: the tool frame in world at joint angles `q` (rad).
pub fn tool_pose<const N: usize>(model: &RobotModel<N>, q: &JointVec<N>) -> Pose {
    forward_kinematics(model, q).tool
}

/// The geometric Jacobian of the tool point from precomputed poses.
///
/// Column i is `[a_i x (p_T - p_i); a_i]`, with `a_i` the joint axis and `p_i`
/// the joint origin, both in world.
pub fn tool_jacobian_from<const N: usize>(poses: &ChainPoses<N>) -> Jacobian<N> {
    let p_t = poses.tool.translation;
    let mut j = Jacobian::<N>::zeros();
    for i in 0..N {
        let a = poses.axes_w[i];
        let lin = a.cross(&(p_t - poses.bodies[i].translation));
        j.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
        j.fixed_view_mut::<3, 1>(3, i).copy_from(&a);
    }
    j
}

/// The geometric Jacobian of the tool point at joint angles `q` (rad).
pub fn tool_jacobian<const N: usize>(model: &RobotModel<N>, q: &JointVec<N>) -> Jacobian<N> {
    tool_jacobian_from(&forward_kinematics(model, q))
}

/// Yoshikawa's manipulability `sqrt(det(J J^T))` of the 6xN tool Jacobian
/// (units mixed: m^3/rad^3 for N = 6; 0 at a singularity).
pub fn manipulability<const N: usize>(jacobian: &Jacobian<N>) -> f64 {
    (jacobian * jacobian.transpose())
        .determinant()
        .max(0.0)
        .sqrt()
}
