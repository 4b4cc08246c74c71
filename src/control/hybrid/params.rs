//! The hybrid controller's flat parameters, the scenario's `[controller]`
//! table, and their validation. [`super::HybridController::new`] turns them
//! into its typed stages once; nothing reads them during a step.

use serde::{Deserialize, Serialize};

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
    /// Moment proportional gain Kmp (N m per N m).
    pub moment_kp: f64,
    /// Moment integral gain Kmi (N m per N m s).
    pub moment_ki: f64,
    /// Moment admittance A_i per tool rotation axis (rad/s per N m): while
    /// the sensor feels contact, the moment error drives a rotation-rate
    /// reference `w_cmd,i = A_i m_err,i` about each moment-controlled axis,
    /// clamped to `moment_rate_limit_rad_s`, which the joint damping tracks
    /// (the posture's free axes have no stiffness). Moment control through
    /// the posture target, like the force through x_e; 0 turns it off.
    /// Rule (docs/paper-config.md, "Tilted walls"): `A_i = w_max / (F a_i)`,
    /// the edge moment of the reference force F on the pad's half-extent a_i
    /// commands the rate bound.
    pub moment_admittance_rad_per_n_m_s: [f64; 3],
    /// Bound on each component of the moment admittance's rate (rad/s).
    pub moment_rate_limit_rad_s: f64,
    /// Alignment gain k (1/s): per moment axis, the admittance's rate bound
    /// becomes `clamp(k |e_i|, moment_rate_floor_rad_s, moment_rate_limit_rad_s)`,
    /// with `e_i` the misalignment between the pad's normal and the contact
    /// force ([`super::alignment::misalignment`]). The turn then slows as the pad
    /// nears flush and its far edge lands at the floor's rate, not the
    /// limit's. 0 (default) turns it off.
    pub moment_rate_alignment_gain_per_s: f64,
    /// The rate bound's floor (rad/s) with `moment_rate_alignment_gain_per_s`:
    /// the rate at which a turn still finishes when the felt misalignment is
    /// about 0.
    pub moment_rate_floor_rad_s: f64,
    /// Cut-off (Hz) of the first-order low-pass through which the moment
    /// admittance's rate reference passes: the admittance's inertia, which
    /// keeps its loop gain below the pad's contact modes.
    pub moment_rate_filter_hz: f64,
    /// Gate the moment admittance by the contact's centre of pressure
    /// (`moment_admittance_cop_fraction`). Off (default): the admittance and
    /// the moment PI act together, ungated.
    pub moment_admittance_cop_gate: bool,
    /// The centre-of-pressure weight's `[f0, f1]` (fractions of the pad's
    /// half-extent, 0 <= f0 < f1 <= 1), used with `moment_admittance_cop_gate`
    /// and with `moment_rate_alignment_gain_per_s` (whose bound it blends in:
    /// `w_max - w (w_max - b)`, b the aligned bound).
    /// From the sensor's reading (tool axes, moments about the tool origin at
    /// the pad face's centre, tool y the pad normal) the centre of pressure is
    /// `cop_z = -Mx / Fy` (m, the lever of the moment about tool x) and
    /// `cop_x = Mz / Fy` (m, about tool z); the half-extents are
    /// `a_x = PAD_LENGTH_M / 2` (6 cm, across tool x) and
    /// `a_z = PAD_WIDTH_M / 2` (2 cm, across tool z). Per moment axis the
    /// weight [`super::centre_of_pressure::cop_weight`] is `w = clamp((|cop| / a - f0) / (f1 - f0), 0, 1)`,
    /// 0 while `Fy <= contact_force_threshold_n`: 1 on an edge contact, 0 on
    /// a flush one. The admittance's rate is `LPF(w clamp(A m_err, +-w_max))`
    /// (weighted before the filter, so that the filter's state is never a
    /// rate the gate has switched off: weighted after it, an overshoot past
    /// flush met the far edge with the old rate still turning into the wall),
    /// the moment PI's proportional term is scaled by `1 - w` and its
    /// integral held while `w > 0`; with `w = 0` the law is the moment PI alone.
    pub moment_admittance_cop_fraction: [f64; 2],
    /// Anti-windup: bound on each component of the force integral's
    /// contribution `Kfi int(f_err)` (N). A project addition: without it
    /// the integral winds up whenever contact is lost.
    pub force_integral_limit_n: f64,
    /// Anti-windup: bound on each component of `Kmi int(m_err)` (N m).
    pub moment_integral_limit_n_m: f64,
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
            moment_kp: 160.0,
            moment_ki: 4000.0,
            moment_admittance_rad_per_n_m_s: [0.0; 3],
            moment_rate_limit_rad_s: 0.0,
            moment_rate_alignment_gain_per_s: 0.0,
            moment_rate_floor_rad_s: 0.0,
            moment_rate_filter_hz: 10.0,
            moment_admittance_cop_gate: false,
            moment_admittance_cop_fraction: [0.5, 0.8],
            force_integral_limit_n: 300.0,
            moment_integral_limit_n_m: 10.0,
            contact_force_threshold_n: 0.05,
            gravity_compensation: true,
            accel_filter_hz: 100.0,
            ik_method: IkMethod::Search,
            control_dt_s: 1e-4,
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
        for (i, &a) in self.moment_admittance_rad_per_n_m_s.iter().enumerate() {
            check_nonneg(
                &format!("controller.moment_admittance_rad_per_n_m_s[{i}]"),
                a,
            )?;
        }
        for (name, g) in [
            ("force_kp", self.force_kp),
            ("force_ki", self.force_ki),
            ("force_kd_s", self.force_kd_s),
            ("moment_kp", self.moment_kp),
            ("moment_ki", self.moment_ki),
            ("force_integral_limit_n", self.force_integral_limit_n),
            ("moment_integral_limit_n_m", self.moment_integral_limit_n_m),
            ("contact_force_threshold_n", self.contact_force_threshold_n),
            ("moment_rate_limit_rad_s", self.moment_rate_limit_rad_s),
            (
                "moment_rate_alignment_gain_per_s",
                self.moment_rate_alignment_gain_per_s,
            ),
            ("moment_rate_floor_rad_s", self.moment_rate_floor_rad_s),
        ] {
            check_nonneg(&format!("controller.{name}"), g)?;
        }
        let [f0, f1] = self.moment_admittance_cop_fraction;
        if !(f0.is_finite() && f1.is_finite() && 0.0 <= f0 && f0 < f1 && f1 <= 1.0) {
            return Err(ParamError::new(
                "controller.moment_admittance_cop_fraction",
                format!("[{f0}, {f1}]"),
                "[f0, f1] with 0 <= f0 < f1 <= 1",
            ));
        }
        for (name, v) in [
            ("accel_filter_hz", self.accel_filter_hz),
            ("moment_rate_filter_hz", self.moment_rate_filter_hz),
            ("force_rate_filter_hz", self.force_rate_filter_hz),
            ("control_dt_s", self.control_dt_s),
        ] {
            check_positive(&format!("controller.{name}"), v)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gate_fractions_are_validated_by_name() {
        for bad in [[0.8, 0.5], [-0.1, 0.5], [0.5, 1.5], [0.5, f64::NAN]] {
            let p = HybridParams {
                moment_admittance_cop_fraction: bad,
                ..HybridParams::default()
            };
            assert_eq!(
                p.validate().unwrap_err().key,
                "controller.moment_admittance_cop_fraction",
                "{bad:?}"
            );
        }
    }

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

    #[test]
    fn alignment_keys_are_validated_by_name() {
        for (key, params) in [
            (
                "controller.moment_rate_alignment_gain_per_s",
                HybridParams {
                    moment_rate_alignment_gain_per_s: -8.0,
                    ..HybridParams::default()
                },
            ),
            (
                "controller.moment_rate_floor_rad_s",
                HybridParams {
                    moment_rate_floor_rad_s: f64::NAN,
                    ..HybridParams::default()
                },
            ),
        ] {
            assert_eq!(params.validate().unwrap_err().key, key);
        }
    }
}
