//! The impedance stage: the force and moment errors through the impedance
//! filter of [`crate::control::impedance`], with the dynamic schedule's
//! variable s read from the joints.
//!
//! ```text
//! a     += (a_raw - a) alpha,  a_raw = (q'_k - q'_(k-1)) / dt   (none at the first update)
//! u      = q' (s_source = velocity)  or  a (acceleration)
//! s      = R^T J^-T D u   (inverse_transpose)  or  D (J^T u) (literal)
//! x_e    = impedance filter (f_err, m_err; s)    m or rad per task axis
//! ```
//!
//! `alpha = dt / (1 / (2 pi f_c) + dt)` is the first-order low-pass step of
//! cut-off `f_c = accel_filter_hz`, `D` the model's viscous joint friction
//! (diagonal), `R` the tool posture.

use super::lowpass_alpha;
use crate::control::impedance::{
    Impedance, ImpedanceParams, ScheduleMap, ScheduleSource, TASK_AXES,
};
use crate::kinematics::Jacobian;
use crate::math::{Mat3, Vec3};
use crate::model::{Arm, JointVec};

/// The dynamic impedance's schedule variable s per task axis, from the joint
/// quantity `u` (rates or accelerations), the tool Jacobian `jacobian`
/// (world axes, linear rows first) and the tool posture `r`:
/// - [`ScheduleMap::InverseTranspose`]: the wrench w = J^-T D u (world),
///   expressed in tool axes, (R^T w_lin, R^T w_ang); with u = q' it is the
///   joint viscous torque seen at the tool (N, N m). Zero if J is singular.
/// - [`ScheduleMap::Literal`]: s_i = D_i (J^T u)_i, the paper's `D J^T a`
///   read component-wise.
pub fn schedule_s(
    model: &Arm,
    jacobian: &Jacobian<6>,
    r: &Mat3,
    u: &JointVec<6>,
    map: ScheduleMap,
) -> [f64; TASK_AXES] {
    let d = JointVec::<6>::from_fn(|i, _| model.joints[i].damping);
    match map {
        ScheduleMap::Literal => {
            let jt_u = jacobian.tr_mul(u);
            std::array::from_fn(|i| d[i] * jt_u[i])
        }
        ScheduleMap::InverseTranspose => {
            let tau = d.component_mul(u);
            let w = jacobian
                .transpose()
                .lu()
                .solve(&tau)
                .unwrap_or_else(nalgebra::Vector6::zeros);
            let lin = r.transpose() * Vec3::new(w[0], w[1], w[2]);
            let ang = r.transpose() * Vec3::new(w[3], w[4], w[5]);
            [lin.x, lin.y, lin.z, ang.x, ang.y, ang.z]
        }
    }
}

/// The impedance stage's state: the filter and the acceleration estimate.
#[derive(Debug, Clone)]
pub struct ImpedanceFilter {
    impedance: Impedance,
    /// Cut-off of the acceleration estimate's low-pass (Hz).
    accel_filter_hz: f64,
    /// The joint rates at the last update (rad/s; None before the first).
    prev_v: Option<JointVec<6>>,
    /// The low-passed joint accelerations (rad/s^2).
    accel: JointVec<6>,
}

impl ImpedanceFilter {
    /// A stage at rest with the filter `params` on the `active` task axes
    /// (`matched_stiffness` as in [`Impedance::new`]) and the acceleration
    /// estimate's cut-off `accel_filter_hz` (Hz).
    pub fn new(
        params: ImpedanceParams,
        active: [bool; TASK_AXES],
        matched_stiffness: Option<[f64; TASK_AXES]>,
        accel_filter_hz: f64,
    ) -> Self {
        Self {
            impedance: Impedance::new(params, active, matched_stiffness),
            accel_filter_hz,
            prev_v: None,
            accel: JointVec::zeros(),
        }
    }

    /// The filter (its coefficients and statistics).
    pub fn impedance(&self) -> &Impedance {
        &self.impedance
    }

    /// Advances the stage by `dt` (s) with the measured joint rates `v`
    /// (rad/s), the tool Jacobian `jacobian` (world axes) and posture `r` of
    /// `model`, and the force and moment errors `f_err`, `m_err` (N, N m, tool
    /// axes). Returns the displacement `x_e` split into its translation (m)
    /// and rotation (rad) parts, tool axes.
    pub fn update(
        &mut self,
        model: &Arm,
        v: &JointVec<6>,
        jacobian: &Jacobian<6>,
        r: &Mat3,
        (f_err, m_err): (&Vec3, &Vec3),
        dt: f64,
    ) -> (Vec3, Vec3) {
        if let Some(prev) = self.prev_v {
            let raw = (v - prev) / dt;
            self.accel += (raw - self.accel) * lowpass_alpha(self.accel_filter_hz, dt);
        }
        self.prev_v = Some(*v);
        let s_raw: [f64; TASK_AXES] = match self.impedance.schedule() {
            Some((source, map)) => {
                let u = match source {
                    ScheduleSource::Velocity => *v,
                    ScheduleSource::Acceleration => self.accel,
                };
                schedule_s(model, jacobian, r, &u, map)
            }
            None => [0.0; TASK_AXES],
        };
        let err6 = [f_err.x, f_err.y, f_err.z, m_err.x, m_err.y, m_err.z];
        let x = self.impedance.update(&err6, &s_raw, dt);
        (Vec3::new(x[0], x[1], x[2]), Vec3::new(x[3], x[4], x[5]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::impedance::ScheduleParams;
    use crate::math::rot_z;

    /// Agreement of s and x_e with their hand values (relative).
    const REL_TOL: f64 = 1e-12;

    fn arm() -> Arm {
        Arm::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/rpy6.urdf")).unwrap()
    }

    /// `literal` against `s_i = D_i sum_k J_ki u_k` written out.
    #[test]
    fn the_literal_map_is_the_damped_transpose_product_per_axis() {
        let arm = arm();
        let jacobian = Jacobian::<6>::from_fn(|i, j| ((i * 6 + j) as f64 * 0.29).cos());
        let u = JointVec::<6>::from([0.3, -0.2, 0.1, 0.5, -0.4, 0.25]);
        let s = schedule_s(&arm, &jacobian, &rot_z(0.2), &u, ScheduleMap::Literal);
        for i in 0..6 {
            let jt_u: f64 = (0..6).map(|k| jacobian[(k, i)] * u[k]).sum();
            let expected = arm.joints[i].damping * jt_u;
            assert!(
                (s[i] - expected).abs() <= REL_TOL * expected.abs(),
                "axis {i}"
            );
        }
    }

    /// Mode `dynamic` on the estimated accelerations: the first update has
    /// no estimate (s = 0, the floor), the second reads
    /// `a = alpha (q'_2 - q'_1) / dt`; the displacement is that of a bare
    /// filter fed those s by hand.
    #[test]
    fn the_acceleration_schedule_reads_the_low_passed_backward_difference() {
        let arm = arm();
        let params = ImpedanceParams::Dynamic(ScheduleParams {
            s_source: ScheduleSource::Acceleration,
            s_map: ScheduleMap::Literal,
            ..ScheduleParams::default()
        });
        let active = [false, true, false, true, false, true];
        let (f_c, dt) = (100.0, 1e-4);
        let mut stage = ImpedanceFilter::new(params.clone(), active, None, f_c);
        let mut bare = Impedance::new(params, active, None);
        let jacobian = Jacobian::<6>::from_fn(|i, j| ((i * 6 + j) as f64 * 0.29).cos());
        let r = rot_z(0.2);
        let (f_err, m_err) = (Vec3::new(0.0, 1.5, 0.0), Vec3::new(0.2, 0.0, -0.1));
        let err6 = [0.0, 1.5, 0.0, 0.2, 0.0, -0.1];
        let v1 = JointVec::<6>::from([0.1, 0.0, -0.2, 0.05, 0.0, 0.3]);
        let v2 = JointVec::<6>::from([0.12, 0.01, -0.25, 0.05, 0.02, 0.28]);
        let alpha = dt / (1.0 / (std::f64::consts::TAU * f_c) + dt);
        let a = (v2 - v1) * (alpha / dt);
        for (v, s) in [
            (v1, [0.0; TASK_AXES]),
            (
                v2,
                schedule_s(&arm, &jacobian, &r, &a, ScheduleMap::Literal),
            ),
        ] {
            let (lin, rot) = stage.update(&arm, &v, &jacobian, &r, (&f_err, &m_err), dt);
            let x = bare.update(&err6, &s, dt);
            for i in 0..3 {
                assert!(
                    (lin[i] - x[i]).abs() <= REL_TOL * x[i].abs(),
                    "{lin:?} {x:?}"
                );
                assert!((rot[i] - x[3 + i]).abs() <= REL_TOL * x[3 + i].abs());
            }
        }
        assert!(stage.impedance().coefficients().0[1] > 0.0);
    }
}
