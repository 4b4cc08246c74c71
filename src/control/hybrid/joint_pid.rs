//! The joint PID on the virtual target (paper Section 3.1), with the
//! reference's twist fed forward.
//!
//! ```text
//! e      = wrap(q_hat - q)
//! q_f'   = J^-1 [R (I - S_f) R^T p_ref' + v_f;  R ((I - S_m) R^T w_ref + w_m)]
//! v_f    = R S_f R^T J_v q'  while touching, 0 without contact
//! tau_po = Kp e + Ki int(e) + Kd (q_f' - q')      per joint, int(e) by e dt
//! ```
//!
//! `p_ref'`, `w_ref` are the reference's linear and angular velocity
//! (world), `w_m` the moment admittance's rate (tool axes, 0 without one)
//! and `J` the tool Jacobian (world axes; `q_f' = 0` where it is singular).
//! The derivative acts on the measured rates, not on `d/dt (q_hat - q)` (the
//! module docs of [`super`] say why): only the translation along the force
//! axes is left undamped while the sensor feels contact (joint damping there
//! would resist following a moving wall), and without contact those axes
//! are damped like the others (the guarded approach).

use super::HybridAxes;
use crate::control::posture::{select, select_complement};
use crate::kinematics::Jacobian;
use crate::math::{Mat3, Vec3, wrap_angle};
use crate::model::JointVec;
use crate::task::TaskTarget;

/// The reference joint rates `q_f'` (rad/s) of the module docs, for the
/// tool Jacobian `jacobian` (world axes) and posture `r`, the `target`'s
/// twist, the tool's measured velocity `v_tool = J_v q'` (m/s, world),
/// whether the sensor feels contact, and the moment admittance's rate
/// `moment_rate` (rad/s, tool axes).
pub fn reference_rates(
    jacobian: &Jacobian<6>,
    r: &Mat3,
    axes: &HybridAxes,
    target: &TaskTarget,
    v_tool: &Vec3,
    touching: bool,
    moment_rate: &Vec3,
) -> JointVec<6> {
    let v_force = if touching {
        r * select(&axes.force, &(r.transpose() * v_tool))
    } else {
        Vec3::zeros()
    };
    let v_free = r * select_complement(&axes.force, &(r.transpose() * target.velocity_w)) + v_force;
    let w_ref_posture =
        select_complement(&axes.moment, &(r.transpose() * target.angular_velocity_w));
    let w_cmd = r * (w_ref_posture + moment_rate);
    let twist = nalgebra::Vector6::new(v_free.x, v_free.y, v_free.z, w_cmd.x, w_cmd.y, w_cmd.z);
    jacobian.lu().solve(&twist).unwrap_or_else(JointVec::zeros)
}

/// The joint PID's gains and its integral.
#[derive(Debug, Clone)]
pub struct JointPid {
    /// Proportional gains (N m/rad).
    kp: [f64; 6],
    /// Integral gains (N m/(rad s)).
    ki: [f64; 6],
    /// Derivative gains (N m s/rad).
    kd: [f64; 6],
    /// int(e) (rad s).
    integral: JointVec<6>,
}

impl JointPid {
    /// A PID with the gains `kp`, `ki`, `kd` and a zero integral.
    pub fn new(kp: [f64; 6], ki: [f64; 6], kd: [f64; 6]) -> Self {
        Self {
            kp,
            ki,
            kd,
            integral: JointVec::zeros(),
        }
    }

    /// Sets the integral so that `Ki int(e)` is the torque `hold` (N m) on
    /// every joint with `ki > 0`, 0 on the others (the start hold).
    pub fn preload(&mut self, hold: &JointVec<6>) {
        self.integral = JointVec::<6>::from_fn(|i, _| {
            let ki = self.ki[i];
            if ki > 0.0 { hold[i] / ki } else { 0.0 }
        });
    }

    /// `tau_po` (N m) for the virtual target `q_hat`, the measured `q`, `v`
    /// and the reference rates `q_ref_rate` ([`reference_rates`]), the
    /// integral advanced by `e dt` (s) first.
    pub fn update(
        &mut self,
        q_hat: &JointVec<6>,
        q: &JointVec<6>,
        v: &JointVec<6>,
        q_ref_rate: &JointVec<6>,
        dt: f64,
    ) -> JointVec<6> {
        let e = JointVec::<6>::from_fn(|i, _| wrap_angle(q_hat[i] - q[i]));
        let e_dot = q_ref_rate - v;
        self.integral += e * dt;
        JointVec::<6>::from_fn(|i, _| {
            self.kp[i] * e[i] + self.ki[i] * self.integral[i] + self.kd[i] * e_dot[i]
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Pose, rot_z};

    /// Agreement of torques with their hand values (N m).
    const TORQUE_TOL_NM: f64 = 1e-9;
    /// Agreement of rates with their hand values (rad/s).
    const RATE_TOL_RAD_S: f64 = 1e-12;

    /// Two updates against `Kp e + Ki (e_1 + e_2) dt + Kd (q_f' - q')` by
    /// hand, the first angle error wrapped across pi; the preload sets
    /// `Ki int` to the held torque where `ki > 0`.
    #[test]
    fn the_pid_adds_its_three_terms_per_joint() {
        let kp = [6000.0, 6000.0, 4000.0, 600.0, 600.0, 400.0];
        let ki = [2.25e5, 0.0, 1.5e5, 2.25e4, 2.25e4, 1.5e4];
        let kd = [180.0, 120.0, 80.0, 12.0, 12.0, 9.0];
        let mut pid = JointPid::new(kp, ki, kd);
        let hold = JointVec::<6>::from([1.0, 2.0, -3.0, 0.5, 0.0, -0.25]);
        pid.preload(&hold);
        let q = JointVec::<6>::from([3.1, 0.2, -0.1, 0.0, 0.3, -0.2]);
        let q_hat = JointVec::<6>::from([-3.1, 0.21, -0.12, 0.01, 0.3, -0.19]);
        let v = JointVec::<6>::from([0.1, -0.1, 0.0, 0.2, 0.0, 0.05]);
        let q_ref_rate = JointVec::<6>::from([0.0, 0.1, 0.2, 0.0, -0.1, 0.0]);
        let dt = 1e-4;
        let mut e = [0.0; 6];
        for (i, e) in e.iter_mut().enumerate() {
            *e = q_hat[i] - q[i];
        }
        e[0] = -6.2 + std::f64::consts::TAU;
        let held = |i: usize| if ki[i] > 0.0 { hold[i] / ki[i] } else { 0.0 };
        for k in 1..=2 {
            let tau = pid.update(&q_hat, &q, &v, &q_ref_rate, dt);
            for i in 0..6 {
                let expected = kp[i] * e[i]
                    + ki[i] * (held(i) + k as f64 * e[i] * dt)
                    + kd[i] * (q_ref_rate[i] - v[i]);
                assert!(
                    (tau[i] - expected).abs() < TORQUE_TOL_NM,
                    "update {k}, joint {i}: {} against {expected}",
                    tau[i]
                );
            }
        }
    }

    /// With J = I the reference rates are the commanded twist itself: the
    /// reference's velocity without its force-axis part, the tool's own
    /// force-axis velocity while touching, the reference's rotation rate on
    /// the posture axes and the admittance's rate on the moment axes.
    #[test]
    fn the_feed_forward_is_the_selected_reference_twist() {
        let axes = HybridAxes {
            force: [false, true, false],
            moment: [true, false, true],
        };
        let r = rot_z(0.4);
        let target = TaskTarget {
            pose: Pose::new(Mat3::identity(), Vec3::zeros()),
            velocity_w: Vec3::new(0.1, -0.05, 0.02),
            angular_velocity_w: Vec3::new(0.3, -0.2, 0.1),
            force_tool: Vec3::new(0.0, 10.0, 0.0),
            moment_tool: Vec3::zeros(),
        };
        let v_tool = Vec3::new(0.01, 0.03, -0.02);
        let moment_rate = Vec3::new(0.5, 0.0, -0.25);
        let (tx, ty, tz) = (r.column(0), r.column(1), r.column(2));
        for touching in [true, false] {
            let rates = reference_rates(
                &Jacobian::<6>::identity(),
                &r,
                &axes,
                &target,
                &v_tool,
                touching,
                &moment_rate,
            );
            let p = target.velocity_w;
            let w = target.angular_velocity_w;
            let force_part = if touching {
                ty * ty.dot(&v_tool)
            } else {
                Vec3::zeros()
            };
            let lin = tx * tx.dot(&p) + tz * tz.dot(&p) + force_part;
            let ang = ty * ty.dot(&w) + tx * moment_rate.x + tz * moment_rate.z;
            for i in 0..3 {
                assert!(
                    (rates[i] - lin[i]).abs() < RATE_TOL_RAD_S,
                    "{touching}: {rates:?}"
                );
                assert!(
                    (rates[3 + i] - ang[i]).abs() < RATE_TOL_RAD_S,
                    "{touching}: {rates:?}"
                );
            }
        }
    }
}
