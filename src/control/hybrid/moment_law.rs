//! The moment law about the moment-controlled axes: a PI (paper Section
//! 3.3), optionally with a moment admittance, which may be gated by the
//! centre of pressure and whose rate bound may follow the felt alignment.
//!
//! ```text
//! m_err  = S_m (m_ref - m)                                 tool axes
//! PI:         m_cmd = Kmp m_err + Kmi I,  I <- clamp(I + m_err dt, +-L / Kmi)
//! Admittance: w_m  <- w_m + (W clamp(A m_err, +-b) - w_m) alpha    the rate the joint
//!                                                          damping tracks (joint_pid.rs)
//!             m_cmd = Kmp (I - W) m_err + Kmi I
//!             I is held while some A_i |m_err,i| >= b_i (ungated: an edge turn), or
//!             per axis while W_i > 0 (gated)
//! Gate:       W = diag(w), w = cop_weight(f0, f1) (1 on an edge, 0 flush); ungated W = I
//! Rate bound: b_i = b (fixed), or with the alignment (gain k, floor b_0)
//!             b_i = b - w_i (b - clamp(k |e_i|, b_0, b)), e the felt misalignment
//!             (alignment.rs) and w the centre-of-pressure weight (gate or not)
//! tau_m  = J_w^T R m_cmd while touching, 0 (I held, w_m = 0) without contact
//! ```
//!
//! `alpha = dt / (1 / (2 pi f_c) + dt)` is the low-pass step of the
//! admittance's cut-off `f_c` (its inertia, which keeps its loop gain below
//! the pad's contact modes). The gate weights the rate before the filter, so
//! that the filter's state is never a rate the gate has switched off. The
//! switches are a [`MomentLaw`], read from the table `[controller.moment]`
//! whose shape is the law's ([`super::moment_params`]): an alignment without
//! an admittance, or a floor without a gain, cannot be written.

use super::alignment::{misalignment, pressure_centre_velocity, rate_bound};
use super::centre_of_pressure::cop_weight;
use super::moment_params::MomentParams;
use super::{clamp_integral, lowpass_alpha};
use crate::math::{Mat3, Vec3, Wrench};

/// The centre-of-pressure weight's `[f0, f1]` (fractions of the pad's
/// half-extent, 0 <= f0 < f1 <= 1; [`cop_weight`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgeWeight {
    /// `[f0, f1]`.
    pub cop_fraction: [f64; 2],
}

/// How the admittance's rate is bounded per moment axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RateBound {
    /// The fixed bound b on every axis.
    Fixed,
    /// Slowed as an edge contact nears flush (the module docs).
    Aligned {
        /// The alignment gain k (1/s), > 0.
        gain_per_s: f64,
        /// The bound's floor b_0 (rad/s).
        floor_rad_s: f64,
        /// The weight that blends the aligned bound in.
        edge: EdgeWeight,
    },
}

/// The moment admittance and its options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Admittance {
    /// A_i per tool rotation axis (rad/s per N m).
    pub gain_rad_per_n_m_s: [f64; 3],
    /// The bound b (rad/s).
    pub rate_limit_rad_s: f64,
    /// The low-pass cut-off f_c (Hz).
    pub filter_hz: f64,
    /// The centre-of-pressure gate (None: ungated, W = I).
    pub gate: Option<EdgeWeight>,
    /// The rate bound.
    pub rate: RateBound,
}

/// The moment law's switches: the PI alone, or with an admittance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MomentLaw {
    /// The moment PI alone.
    Pi,
    /// The moment PI with the moment admittance.
    Admittance(Admittance),
}

impl Admittance {
    /// The bound b_i (rad/s) per moment axis for the sensor's `wrench` and
    /// the tool's velocity `v_tool` (m/s) and angular velocity `omega_tool`
    /// (rad/s), tool axes; `threshold_n` (N) the contact threshold.
    fn limits(
        &self,
        wrench: &Wrench,
        (v_tool, omega_tool): (&Vec3, &Vec3),
        threshold_n: f64,
    ) -> Vec3 {
        let limit = self.rate_limit_rad_s;
        let RateBound::Aligned {
            gain_per_s,
            floor_rad_s,
            edge,
        } = self.rate
        else {
            return Vec3::repeat(limit);
        };
        // The weight is 0 unless Fy exceeds the threshold, so the centre of
        // pressure is finite where it is used.
        let w = cop_weight(wrench, edge.cop_fraction, threshold_n);
        if !w.iter().any(|&w| w > 0.0) {
            return Vec3::repeat(limit);
        }
        let slip = pressure_centre_velocity(wrench, v_tool, omega_tool);
        let e = misalignment(&wrench.force, &slip, threshold_n);
        Vec3::from_fn(|i, _| {
            if w[i] > 0.0 {
                let aligned = rate_bound(e[i], gain_per_s, floor_rad_s, limit);
                limit - w[i] * (limit - aligned)
            } else {
                limit
            }
        })
    }
}

/// The moment law's outputs at one update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MomentOutput {
    /// The admittance's rate w_m (rad/s, tool axes; 0 without one).
    pub rate: Vec3,
    /// `R m_cmd` (N m, world axes; 0 without contact).
    pub command_w: Vec3,
}

/// The moment law's gains and state.
#[derive(Debug, Clone)]
pub struct MomentLoop {
    law: MomentLaw,
    /// Kmp (N m per N m).
    kp: f64,
    /// Kmi (N m per N m s).
    ki: f64,
    /// L (N m).
    integral_limit_n_m: f64,
    /// The contact threshold of the gate's weight and the alignment (N).
    threshold_n: f64,
    /// I (N m s, tool axes).
    integral: Vec3,
    /// w_m (rad/s, tool axes).
    rate: Vec3,
}

impl MomentLoop {
    /// The law of `params` at rest, `threshold_n` (N) the contact threshold
    /// of the gate's weight and the alignment.
    pub fn new(params: &MomentParams, threshold_n: f64) -> Self {
        Self {
            law: params.law(),
            kp: params.kp,
            ki: params.ki,
            integral_limit_n_m: params.integral_limit_n_m,
            threshold_n,
            integral: Vec3::zeros(),
            rate: Vec3::zeros(),
        }
    }

    /// Advances the law by `dt` (s) for the moment error `m_err` (N m, tool
    /// axes), the sensor's `wrench` (tool axes), the tool's velocity and
    /// angular velocity in tool axes (m/s, rad/s), whether the sensor feels
    /// contact, and the tool posture `r`.
    pub fn update(
        &mut self,
        m_err: &Vec3,
        wrench: &Wrench,
        tool_velocity: (&Vec3, &Vec3),
        touching: bool,
        r: &Mat3,
        dt: f64,
    ) -> MomentOutput {
        let (gate, turning) = match &self.law {
            MomentLaw::Pi => (None, false),
            MomentLaw::Admittance(a) => {
                let limits = a.limits(wrench, tool_velocity, self.threshold_n);
                // At its bound on some axis: an edge contact.
                let turning = (0..3).any(|i| {
                    let g = a.gain_rad_per_n_m_s[i];
                    g > 0.0 && (g * m_err[i]).abs() >= limits[i]
                });
                let gate = a
                    .gate
                    .map(|edge| cop_weight(wrench, edge.cop_fraction, self.threshold_n));
                self.rate = if touching {
                    let raw = Vec3::from_fn(|i, _| {
                        let bounded =
                            (a.gain_rad_per_n_m_s[i] * m_err[i]).clamp(-limits[i], limits[i]);
                        match gate {
                            Some(w) => w[i] * bounded,
                            None => bounded,
                        }
                    });
                    self.rate + (raw - self.rate) * lowpass_alpha(a.filter_hz, dt)
                } else {
                    Vec3::zeros()
                };
                (gate, turning)
            }
        };
        // Without contact no moment can be felt: the loop is off and its
        // integral held, or the free rotations run away. Nor while the
        // admittance turns the pad at its bound: the PI is for the flush
        // contact (conditional integration). Gated, per axis while the
        // admittance has any weight.
        let m_integrated = match gate {
            Some(w) if touching => Vec3::from_fn(|i, _| if w[i] > 0.0 { 0.0 } else { m_err[i] }),
            None if touching && !turning => *m_err,
            _ => Vec3::zeros(),
        };
        self.integral = clamp_integral(
            self.integral + m_integrated * dt,
            self.ki,
            self.integral_limit_n_m,
        );
        let command_w = if touching {
            let m_p = match gate {
                Some(w) => m_err.component_mul(&w.map(|w| 1.0 - w)),
                None => *m_err,
            };
            r * (m_p * self.kp + self.integral * self.ki)
        } else {
            Vec3::zeros()
        };
        MomentOutput {
            rate: self.rate,
            command_w,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::hybrid::centre_of_pressure::tests::point_forces;
    use crate::control::hybrid::moment_params::{AdmittanceParams, GateParams};

    /// The contact threshold (N) and the admittance's cut-off (Hz).
    const THRESHOLD_N: f64 = 0.05;
    const FILTER_HZ: f64 = 10.0;

    /// A fixed-rate admittance A = (5, 0, 16), b = 1.6 rad/s, with `gate`.
    fn fixed(gate: Option<GateParams>) -> MomentParams {
        MomentParams {
            admittance: Some(AdmittanceParams::Fixed {
                gain_rad_per_n_m_s: [5.0, 0.0, 16.0],
                rate_limit_rad_s: 1.6,
                filter_hz: FILTER_HZ,
                gate,
            }),
            ..MomentParams::default()
        }
    }

    /// Agreement with the hand values (N m or rad/s).
    const TOL: f64 = 1e-12;
    const DT: f64 = 1e-4;

    fn alpha(f_c: f64) -> f64 {
        DT / (1.0 / (std::f64::consts::TAU * f_c) + DT)
    }

    fn update(law: &mut MomentLoop, m_err: Vec3, wrench: &Wrench, touching: bool) -> MomentOutput {
        let still = Vec3::zeros();
        law.update(
            &m_err,
            wrench,
            (&still, &still),
            touching,
            &Mat3::identity(),
            DT,
        )
    }

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).amax() < TOL
    }

    /// The PI: `Kmp m_err + Kmi I`, I clamped to `L / Kmi`, nothing
    /// without contact (I held).
    #[test]
    fn the_pi_is_proportional_plus_clamped_integral() {
        let params = MomentParams {
            integral_limit_n_m: 0.5,
            ..MomentParams::default()
        };
        let (kp, ki) = (params.kp, params.ki);
        let mut law = MomentLoop::new(&params, THRESHOLD_N);
        let wrench = point_forces(&[(0.0, 0.0, 10.0)]);
        let m_err = Vec3::new(0.3, 0.0, -0.8);
        let out = update(&mut law, m_err, &wrench, true);
        let i1 = m_err * DT;
        assert!(close(out.command_w, m_err * kp + i1 * ki), "{out:?}");
        assert_eq!(out.rate, Vec3::zeros());
        // z: 2 (-0.8) dt = -1.6e-4 N m s, beyond L / Kmi = 1.25e-4.
        let out = update(&mut law, m_err, &wrench, true);
        let i2 = Vec3::new(2.0 * 0.3 * DT, 0.0, -0.5 / ki);
        assert!(close(out.command_w, m_err * kp + i2 * ki), "{out:?}");
        assert_eq!(
            update(&mut law, m_err, &wrench, false).command_w,
            Vec3::zeros()
        );
        let out = update(&mut law, Vec3::zeros(), &wrench, true);
        assert!(close(out.command_w, i2 * ki), "{out:?}");
    }

    /// Ungated at the fixed bound: `w_m = alpha clamp(A m_err, +-b)` from
    /// rest, and the integral held while an axis is at its bound.
    #[test]
    fn the_ungated_admittance_low_passes_its_bounded_rate() {
        let params = fixed(None);
        let mut law = MomentLoop::new(&params, THRESHOLD_N);
        let wrench = point_forces(&[(0.0, 0.0, 10.0)]);
        let a = alpha(FILTER_HZ);
        // About z: 16 * 0.2 = 3.2 > 1.6, at the bound: turning.
        let m_err = Vec3::new(0.1, 0.0, 0.2);
        let out = update(&mut law, m_err, &wrench, true);
        assert!(close(out.rate, Vec3::new(0.5 * a, 0.0, 1.6 * a)), "{out:?}");
        assert!(close(out.command_w, m_err * params.kp), "{out:?}");
        // Below the bound: the second step of the filter, the integral on.
        let m_err = Vec3::new(0.1, 0.0, 0.05);
        let out = update(&mut law, m_err, &wrench, true);
        let rate_x = 0.5 * a + (0.5 - 0.5 * a) * a;
        let rate_z = 1.6 * a + (0.8 - 1.6 * a) * a;
        assert!(close(out.rate, Vec3::new(rate_x, 0.0, rate_z)), "{out:?}");
        let expected = m_err * params.kp + m_err * DT * params.ki;
        assert!(close(out.command_w, expected), "{out:?}");
        assert_eq!(update(&mut law, m_err, &wrench, false).rate, Vec3::zeros());
    }

    /// Gated: with the centre of pressure at 0.75 of the half-extent about
    /// x (w = (0.75 - 0.5) / 0.3) and within f0 about z (w = 0), the rate is
    /// `alpha w clamp(A m_err, +-b)` and the PI `Kmp (1 - w) m_err`, its
    /// integral held about x only.
    #[test]
    fn the_gate_weights_the_rate_and_the_pi_by_the_centre_of_pressure() {
        let params = fixed(Some(GateParams {
            cop_fraction: [0.5, 0.8],
        }));
        let mut law = MomentLoop::new(&params, THRESHOLD_N);
        let wrench = point_forces(&[(-0.008, 0.045, 10.0)]);
        let w = 0.25 / 0.3;
        let a = alpha(FILTER_HZ);
        let m_err = Vec3::new(0.1, 0.0, 0.2);
        let out = update(&mut law, m_err, &wrench, true);
        assert!(close(out.rate, Vec3::new(w * 0.5 * a, 0.0, 0.0)), "{out:?}");
        let p = Vec3::new((1.0 - w) * 0.1, 0.0, 0.2) * params.kp;
        let i = Vec3::new(0.0, 0.0, 0.2 * DT) * params.ki;
        assert!(close(out.command_w, p + i), "{out:?}");
    }

    /// Aligned on an edge (w = 1 about x): a force tilted by theta about x,
    /// at rest (no slip), bounds the turn at `clamp(k theta, b_0, b)`.
    #[test]
    fn the_aligned_bound_slows_the_turn_near_flush() {
        let (k, floor, limit) = (8.0, 0.1, 1.6);
        let params = MomentParams {
            admittance: Some(AdmittanceParams::Aligned {
                gain_rad_per_n_m_s: [50.0, 0.0, 0.0],
                rate_limit_rad_s: limit,
                filter_hz: FILTER_HZ,
                gate: None,
                gain_per_s: k,
                floor_rad_s: floor,
                cop_fraction: [0.5, 0.8],
            }),
            ..MomentParams::default()
        };
        let a = alpha(FILTER_HZ);
        for theta in [0.05_f64, 0.001, 0.5] {
            let mut law = MomentLoop::new(&params, THRESHOLD_N);
            // The edge row at tool z = -6 cm: cop_z / a_x = 1.
            let force = Vec3::new(0.0, 10.0 * theta.cos(), 10.0 * theta.sin());
            let wrench = Wrench {
                force,
                moment: Vec3::new(0.0, 0.0, -0.06).cross(&Vec3::new(0.0, force.y, 0.0)),
            };
            let out = update(&mut law, Vec3::new(1.0, 0.0, 0.0), &wrench, true);
            let bound = (k * theta).clamp(floor, limit);
            assert!((out.rate.x - bound * a).abs() < TOL, "{theta}: {out:?}");
        }
    }
}
