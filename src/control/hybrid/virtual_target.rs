//! The virtual target (paper Section 3.2): the pose the joint PID tracks,
//! and its joint angles by inverse kinematics.
//!
//! ```text
//! e_p   = R^T (p_ref - p)                                  position error, tool axes
//! p_hat = p + R (I - S_f) e_p + R S_f x_e,lin              free axes follow the measurement
//! R_hat = R_ref R_free(angles_free(R_ref^T R) + S_m x_e,rot)   while touching
//! R_hat = R_ref                                            without contact
//! q_hat = IK(p_hat, R_hat)                                 warm-started at the last q_hat
//! ```
//!
//! Every switch acts in the compliance frame, the measured tool frame `R`
//! (y = pad normal): the position error is expressed there before
//! `S_p = I - S_f` selects it, and `x_e` acts along its force axes. Without
//! contact the moment axes are guarded like the force axes: they hold the
//! reference posture instead of following the measurement (nothing else
//! would stop a free rotation). `angles_free` and `R_free` are the posture
//! decomposition of [`crate::control::posture`]. A failed IK holds the
//! last `q_hat` (the measured q before the first).

use super::HybridAxes;
use crate::control::posture::{free_angles, free_rotation, select, select_complement};
use crate::ik::{self, IkMethod, IkOptions};
use crate::math::{Mat3, Pose, Vec3};
use crate::model::{Arm, JointVec};

/// The virtual target pose `(R_hat, p_hat)` (world) of the module docs, for
/// the measured tool pose `tool` (world), the reference pose `reference`
/// (world), the impedance displacement `x_lin` (m), `x_rot` (rad) in tool
/// axes, whether the sensor feels contact (`touching`) and the `axes`.
pub fn target_pose(
    tool: &Pose,
    reference: &Pose,
    (x_lin, x_rot): (&Vec3, &Vec3),
    touching: bool,
    axes: &HybridAxes,
) -> Pose {
    let (p, r) = (tool.translation, tool.rotation);
    let r_ref: Mat3 = reference.rotation;
    let e_p = reference.translation - p;
    let p_hat = p
        + r * select_complement(&axes.force, &(r.transpose() * e_p))
        + r * select(&axes.force, x_lin);
    let r_hat = if touching {
        let free = free_angles(&(r_ref.transpose() * r), &axes.moment);
        r_ref * free_rotation(&(free + select(&axes.moment, x_rot)), &axes.moment)
    } else {
        r_ref
    };
    Pose::new(r_hat, p_hat)
}

/// The IK statistics of the virtual target over a run.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct IkCounts {
    /// Solves that failed (the last q_hat held).
    pub failures: u64,
    /// Iterations summed over the successful solves.
    pub iterations: u64,
    /// The largest iteration count of a solve.
    pub max_iterations: usize,
}

/// The virtual target's state: the last `q_hat` (the IK's warm start) and
/// the IK statistics.
#[derive(Debug, Clone)]
pub struct VirtualTarget {
    method: IkMethod,
    options: IkOptions,
    q_hat: Option<JointVec<6>>,
    counts: IkCounts,
}

impl VirtualTarget {
    /// A target solved by `method` with the default IK options, not yet solved.
    pub fn new(method: IkMethod) -> Self {
        Self {
            method,
            options: IkOptions::default(),
            q_hat: None,
            counts: IkCounts::default(),
        }
    }

    /// The IK statistics so far.
    pub fn counts(&self) -> IkCounts {
        self.counts
    }

    /// `q_hat` (rad) for the target `pose` of `model`, warm-started at the
    /// last `q_hat` or, at the first update, the measured `q`.
    pub fn update(&mut self, model: &Arm, pose: &Pose, q: &JointVec<6>) -> JointVec<6> {
        let seed = self.q_hat.unwrap_or(*q);
        let q_hat = match ik::solve(model, pose, &seed, self.method, &self.options) {
            Ok(sol) => {
                self.counts.iterations += sol.iterations as u64;
                self.counts.max_iterations = self.counts.max_iterations.max(sol.iterations);
                sol.q
            }
            Err(_) => {
                self.counts.failures += 1;
                seed
            }
        };
        self.q_hat = Some(q_hat);
        q_hat
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::forward_kinematics;
    use crate::math::{rot_x, rot_y, rot_z};

    /// Agreement of the target with its hand value (m, or rad-sized entries).
    const POSE_TOL: f64 = 1e-12;
    /// How near the IK solution's tool lands on its target (m).
    const IK_TOL_M: f64 = 1e-6;

    const AXES: HybridAxes = HybridAxes {
        force: [false, true, false],
        moment: [true, false, true],
    };

    /// A tool turned 0.3 rad about world z: the position error's tool-y part
    /// is dropped and x_e,lin's tool-y part taken, both along R's second
    /// column; the posture follows the measurement about tool x and z and
    /// holds the reference about tool y, offset by S_m x_e,rot.
    #[test]
    fn the_target_follows_the_measurement_on_the_free_axes() {
        let r = rot_z(0.3);
        let tool = Pose::new(r * rot_x(0.1), Vec3::new(0.4, 0.1, 0.3));
        let reference = Pose::new(Mat3::identity(), Vec3::new(0.45, 0.2, 0.25));
        let x_lin = Vec3::new(0.5, 0.002, -0.7);
        let x_rot = Vec3::new(0.01, 0.9, -0.02);
        let target = target_pose(&tool, &reference, (&x_lin, &x_rot), true, &AXES);
        let rt = tool.rotation;
        let (tx, ty, tz) = (rt.column(0), rt.column(1), rt.column(2));
        let e = reference.translation - tool.translation;
        let expected = tool.translation + tx * tx.dot(&e) + tz * tz.dot(&e) + ty * x_lin.y;
        assert!((target.translation - expected).norm() < POSE_TOL);
        // R_ref^T R = rot_z(0.3) rot_x(0.1): free order (x, z, y), so
        // R_hat = rot_x(a + 0.01) rot_z(c - 0.02) with (a, c) its angles.
        let angles = free_angles(&(rt), &AXES.moment);
        let hand = rot_x(angles.x + 0.01) * rot_z(angles.z - 0.02);
        assert!((target.rotation - hand).amax() < POSE_TOL);
        // Without contact the reference posture, the position as before.
        let free = target_pose(&tool, &reference, (&x_lin, &x_rot), false, &AXES);
        assert_eq!(free.rotation, reference.rotation);
        assert_eq!(free.translation, target.translation);
        // A rotation about the controlled y alone is not followed.
        let about_y = Pose::new(rot_y(0.2), tool.translation);
        let held = target_pose(
            &about_y,
            &reference,
            (&Vec3::zeros(), &Vec3::zeros()),
            true,
            &AXES,
        );
        assert!((held.rotation - Mat3::identity()).amax() < POSE_TOL);
    }

    /// The target of a reachable pose is its IK solution, and the next solve
    /// starts from it.
    #[test]
    fn the_ik_solves_the_target_and_counts_its_iterations() {
        let arm =
            Arm::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/rpy6.urdf")).unwrap();
        let q = JointVec::<6>::from([-0.4718, 0.1160, -0.7691, 0.0, -0.9177, -0.4718]);
        let pose = forward_kinematics(&arm, &q).tool;
        let mut stage = VirtualTarget::new(IkMethod::Search);
        let q_hat = stage.update(&arm, &pose, &q);
        let reached = forward_kinematics(&arm, &q_hat).tool;
        assert!((reached.translation - pose.translation).norm() < IK_TOL_M);
        assert_eq!(stage.counts().failures, 0);
        assert!(stage.counts().max_iterations as u64 <= stage.counts().iterations);
    }
}
