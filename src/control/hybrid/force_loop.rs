//! The force loop (paper Section 3.3) along the force-controlled axes.
//!
//! ```text
//! f_err  = S_f (f_ref - f)                          tool axes
//! I     <- clamp(I + f_err dt, +-L / Kfi)           while touching (held otherwise)
//! r     <- r + (r_raw - r) alpha, r_raw = (f_err - f_err,prev) / dt
//!                                                   while touching (0 at the first update; r = 0 otherwise)
//! f_cmd  = Kfp f_err + Kfi I + Kfd r                tool axes; tau_f = J_v^T R f_cmd
//! ```
//!
//! `L` is `force_integral_limit_n` (anti-windup, a project addition; no
//! clamp with `Kfi = 0`), `alpha = dt / (1 / (2 pi f_c) + dt)` the low-pass
//! step of cut-off `f_c = force_rate_filter_hz`. The derivative is a project
//! addition: with the contact's stiffness k it is a damping `Kfd k` relative
//! to the surface.

use super::{clamp_integral, lowpass_alpha};
use crate::math::{Mat3, Vec3};

/// The force loop's gains and state.
#[derive(Debug, Clone)]
pub struct ForceLoop {
    /// Kfp (N per N).
    kp: f64,
    /// Kfi (N per N s).
    ki: f64,
    /// Kfd (s).
    kd_s: f64,
    /// L (N).
    integral_limit_n: f64,
    /// f_c (Hz).
    rate_filter_hz: f64,
    /// I (N s, tool axes).
    integral: Vec3,
    /// The force error at the last update (N, tool axes; None before the first).
    prev_err: Option<Vec3>,
    /// r (N/s, tool axes).
    rate: Vec3,
}

impl ForceLoop {
    /// A loop at rest with the gains `kp`, `ki`, `kd_s`, the integral's
    /// bound `integral_limit_n` (N) and the derivative's cut-off
    /// `rate_filter_hz` (Hz).
    pub fn new(kp: f64, ki: f64, kd_s: f64, integral_limit_n: f64, rate_filter_hz: f64) -> Self {
        Self {
            kp,
            ki,
            kd_s,
            integral_limit_n,
            rate_filter_hz,
            integral: Vec3::zeros(),
            prev_err: None,
            rate: Vec3::zeros(),
        }
    }

    /// `R f_cmd` (N, world axes) for the force error `f_err` (N, tool axes)
    /// and the tool posture `r`, the state advanced by `dt` (s) first.
    pub fn update(&mut self, f_err: &Vec3, touching: bool, r: &Mat3, dt: f64) -> Vec3 {
        let f_integrated = if touching { *f_err } else { Vec3::zeros() };
        self.integral = clamp_integral(
            self.integral + f_integrated * dt,
            self.ki,
            self.integral_limit_n,
        );
        if touching {
            let raw = self
                .prev_err
                .map_or(Vec3::zeros(), |prev| (f_err - prev) / dt);
            self.rate += (raw - self.rate) * lowpass_alpha(self.rate_filter_hz, dt);
        } else {
            self.rate = Vec3::zeros();
        }
        self.prev_err = Some(*f_err);
        r * (f_err * self.kp + self.integral * self.ki + self.rate * self.kd_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Agreement with the hand values (N).
    const FORCE_TOL_N: f64 = 1e-9;

    /// Three updates in contact and one without, against the module's
    /// equations written out: the second update's integral reaches the
    /// clamp `L / Kfi`, the derivative starts at 0 and then low-passes.
    #[test]
    fn the_loop_is_p_plus_clamped_i_plus_filtered_d() {
        let (kp, ki, kd, limit, f_c, dt) = (16.0, 5e4, 0.04, 300.0, 300.0, 1e-4);
        let mut force = ForceLoop::new(kp, ki, kd, limit, f_c);
        let alpha = dt / (1.0 / (std::f64::consts::TAU * f_c) + dt);
        let bound = limit / ki;
        let errs = [40.0, 45.0, -1.0];
        let mut integral = 0.0_f64;
        let mut rate = 0.0;
        for (k, &e) in errs.iter().enumerate() {
            let f = force.update(&Vec3::new(0.0, e, 0.0), true, &Mat3::identity(), dt);
            integral = (integral + e * dt).clamp(-bound, bound);
            if k == 1 {
                // (40 + 45) dt = 8.5e-3 > L / Kfi = 6e-3: clamped.
                assert_eq!(integral, bound);
            }
            if k > 0 {
                rate += ((e - errs[k - 1]) / dt - rate) * alpha;
            }
            let expected = kp * e + ki * integral + kd * rate;
            assert!(
                (f.y - expected).abs() < FORCE_TOL_N,
                "update {k}: {f:?} {expected}"
            );
            assert_eq!((f.x, f.z), (0.0, 0.0));
        }
        // Without contact: the integral held, the derivative reset.
        let f = force.update(&Vec3::new(0.0, 2.0, 0.0), false, &Mat3::identity(), dt);
        assert!(
            (f.y - (kp * 2.0 + ki * integral)).abs() < FORCE_TOL_N,
            "{f:?}"
        );
    }
}
