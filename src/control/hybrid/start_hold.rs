//! The start hold: a pressed start at rest begins in static balance.
//!
//! At the first update only (`task.start = "pressed"`), the joint torque that
//! holds the wrench felt then is
//!
//! ```text
//! tau_hold = J_v^T R F + J_w^T R ((I - S_m) M + S_m m_ref)
//! ```
//!
//! (`F`, `M` the sensor's force and moment, tool axes; `m_ref` the reference
//! moment; `J_v`, `J_w` the tool Jacobian's rows, world axes). The joint PID
//! preloads its integral with it ([`super::joint_pid::JointPid::preload`]), so
//! with e = 0 and q' = 0 the first command is `g(q) + tau_hold`: a bumpless
//! transfer. About the moment-controlled axes the reference moment is held,
//! not the felt one: an edge-first start on a tilted wall is out of balance
//! by the edge moment, which moment control turns flush.

use crate::control::posture::{AxisMask, select, select_complement};
use crate::kinematics::Jacobian;
use crate::math::{Mat3, Vec3, Wrench};
use crate::model::JointVec;

/// The start hold's state: whether the first update is still to come.
#[derive(Debug, Clone)]
pub struct StartHold {
    armed: bool,
}

impl StartHold {
    /// A hold that acts at the first update if `armed` (a pressed start).
    pub fn new(armed: bool) -> Self {
        Self { armed }
    }

    /// At the first update of an armed hold, `tau_hold` (N m, the module
    /// docs) for the tool Jacobian `jacobian` (world axes), the tool posture
    /// `r`, the sensor's `wrench` (tool axes), the reference moment
    /// `moment_ref` (N m, tool axes) and the moment-controlled axes
    /// `moment_axes`; None at every other update.
    pub fn update(
        &mut self,
        jacobian: &Jacobian<6>,
        r: &Mat3,
        wrench: &Wrench,
        moment_ref: &Vec3,
        moment_axes: &AxisMask,
    ) -> Option<JointVec<6>> {
        if !std::mem::take(&mut self.armed) {
            return None;
        }
        let moment =
            select_complement(moment_axes, &wrench.moment) + select(moment_axes, moment_ref);
        Some(
            jacobian.fixed_rows::<3>(0).transpose() * (r * wrench.force)
                + jacobian.fixed_rows::<3>(3).transpose() * (r * moment),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::rot_z;

    /// Agreement of the hold torque with its hand sum (N m).
    const TORQUE_TOL_NM: f64 = 1e-12;

    /// The hold against `tau_i = sum_k J_ki (R F)_k + sum_k J_(3+k)i (R M')_k`
    /// written out, with M' the felt moment about y and the reference's about
    /// x and z; only the first update holds.
    #[test]
    fn the_first_update_holds_the_felt_force_and_the_reference_moment() {
        let jacobian = Jacobian::<6>::from_fn(|i, j| ((i * 6 + j) as f64 * 0.37).sin());
        let r = rot_z(0.3);
        let wrench = Wrench {
            force: Vec3::new(0.5, 9.0, -0.3),
            moment: Vec3::new(0.2, -0.1, 0.4),
        };
        let moment_ref = Vec3::new(-0.05, 7.0, 0.02);
        let mut hold = StartHold::new(true);
        let tau = hold
            .update(&jacobian, &r, &wrench, &moment_ref, &[true, false, true])
            .unwrap();
        let rf = r * wrench.force;
        let rm = r * Vec3::new(-0.05, -0.1, 0.02);
        for i in 0..6 {
            let expected: f64 = (0..3)
                .map(|k| jacobian[(k, i)] * rf[k] + jacobian[(3 + k, i)] * rm[k])
                .sum();
            assert!((tau[i] - expected).abs() < TORQUE_TOL_NM, "joint {i}");
        }
        let again = hold.update(&jacobian, &r, &wrench, &moment_ref, &[true, false, true]);
        assert_eq!(again, None);
        let mut off = StartHold::new(false);
        assert_eq!(
            off.update(&jacobian, &r, &wrench, &moment_ref, &[true, false, true]),
            None
        );
    }
}
