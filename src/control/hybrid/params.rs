//! The hybrid controller's parameters, the scenario's `[controller]`
//! table (the moment law's in its own table, [`super::moment_params`]),
//! and their validation. [`super::HybridController::new`] turns them
//! into its typed stages once; nothing reads them during a step.

use serde::{Deserialize, Serialize};

use super::moment_params::MomentParams;
use crate::ik::IkMethod;
use crate::params::{ParamError, check_nonneg, check_positive};

/// Gains of the hybrid controller: the scenario's `[controller]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HybridParams {
    /// Joint PID proportional gains (N m/rad).
    pub kp: [f64; 6],
    /// Joint PID integral gains (N m/(rad s)).
    pub ki: [f64; 6],
    /// Joint PID derivative gains (N m s/rad).
    pub kd: [f64; 6],
    /// Force proportional gain Kfp (N per N).
    pub force_kp: f64,
    /// Force integral gain Kfi (N per N s).
    pub force_ki: f64,
    /// Force derivative gain Kfd (s, N per N/s): `Kfd d(f_err)/dt` along the
    /// force axes (tool axes), the derivative low-passed at
    /// `force_rate_filter_hz`. With the contact's stiffness k it is a damping
    /// `Kfd k` relative to the surface, which the force integral needs on a
    /// soft, lightly damped contact (an edge). 0 (default) turns it off.
    pub force_kd_s: f64,
    /// Cut-off (Hz) of the first-order low-pass on the force error's
    /// derivative (`force_kd_s`).
    pub force_rate_filter_hz: f64,
    /// Anti-windup: bound on each component of the force integral's
    /// contribution `Kfi int(f_err)` (N). A project addition: without it
    /// the integral winds up whenever contact is lost.
    pub force_integral_limit_n: f64,
    /// Force (N) along the force axes above which the sensor counts as
    /// touching. Below it (a gap, or contact lost) the approach is guarded:
    /// the force axes are damped like the others and the force integral is
    /// held. A project addition: without it the free force axis runs away.
    pub contact_force_threshold_n: f64,
    /// Add the nominal gravity torque g(q) (a project addition).
    pub gravity_compensation: bool,
    /// Cut-off of the joint-acceleration estimate's low-pass filter (Hz).
    pub accel_filter_hz: f64,
    /// IK method for the virtual target.
    pub ik_method: IkMethod,
    /// Control period (s; default 1e-4, every physics step); a whole
    /// multiple of the physics step, torques held in between (zero-order hold).
    pub control_dt_s: f64,
    /// The moment law (`[controller.moment]`: the PI, optionally with an
    /// admittance, its gate and its rate bound; [`MomentParams`]).
    pub moment: MomentParams,
}

impl Default for HybridParams {
    fn default() -> Self {
        Self {
            kp: [6000.0, 6000.0, 4000.0, 600.0, 600.0, 400.0],
            ki: [2.25e5, 2.25e5, 1.5e5, 2.25e4, 2.25e4, 1.5e4],
            kd: [180.0, 120.0, 80.0, 12.0, 12.0, 9.0],
            force_kp: 16.0,
            force_ki: 50000.0,
            force_kd_s: 0.0,
            force_rate_filter_hz: 300.0,
            force_integral_limit_n: 300.0,
            contact_force_threshold_n: 0.05,
            gravity_compensation: true,
            accel_filter_hz: 100.0,
            ik_method: IkMethod::Search,
            control_dt_s: 1e-4,
            moment: MomentParams::default(),
        }
    }
}

impl HybridParams {
    /// Checks every gain is finite and non-negative and the filter cut-off
    /// and control period positive. Keys are dotted scenario keys.
    pub fn validate(&self) -> Result<(), ParamError> {
        for (name, gains) in [("kp", &self.kp), ("ki", &self.ki), ("kd", &self.kd)] {
            for (i, &g) in gains.iter().enumerate() {
                check_nonneg(&format!("controller.{name}[{i}]"), g)?;
            }
        }
        for (name, g) in [
            ("force_kp", self.force_kp),
            ("force_ki", self.force_ki),
            ("force_kd_s", self.force_kd_s),
            ("force_integral_limit_n", self.force_integral_limit_n),
            ("contact_force_threshold_n", self.contact_force_threshold_n),
        ] {
            check_nonneg(&format!("controller.{name}"), g)?;
        }
        for (name, v) in [
            ("accel_filter_hz", self.accel_filter_hz),
            ("force_rate_filter_hz", self.force_rate_filter_hz),
            ("control_dt_s", self.control_dt_s),
        ] {
            check_positive(&format!("controller.{name}"), v)?;
        }
        self.moment.validate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn force_derivative_keys_are_validated_by_name() {
        let mut p = HybridParams {
            force_kd_s: -1.0,
            ..HybridParams::default()
        };
        assert_eq!(p.validate().unwrap_err().key, "controller.force_kd_s");
        p.force_kd_s = 0.04;
        p.force_rate_filter_hz = 0.0;
        assert_eq!(
            p.validate().unwrap_err().key,
            "controller.force_rate_filter_hz"
        );
        p.force_rate_filter_hz = 300.0;
        assert!(p.validate().is_ok());
    }
}
