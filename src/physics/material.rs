//! The pad-surface material: the penalty law's stiffness and damping and the
//! friction curve (paper Section 5.2).

use serde::{Deserialize, Serialize};

use crate::params::{ParamError, check_nonneg, check_positive};

/// Dry and viscous friction of a surface against the pad, the paper's
/// Stribeck-type curve (paper Section 5.2):
/// `mu(v) = min(mu_static v / v_dry, mu_kinetic + (mu_static - mu_kinetic) exp(-decay (v - v_dry))) + mu_viscous v`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FrictionParams {
    /// Static coefficient mu1 (paper: 0.4), reached at the sliding speed `v_dry`.
    pub mu_static: f64,
    /// Kinetic coefficient mu2 (paper: 0.3), the high-speed limit of the dry part.
    pub mu_kinetic: f64,
    /// Viscous coefficient mu3 (s/m; paper: 0.2).
    pub mu_viscous_s_per_m: f64,
    /// Sliding speed v_dry (m/s) below which the dry coefficient ramps
    /// linearly from 0 (not given by the paper; project default 0.01 m/s, kept
    /// at most 1 cm/s so that it cannot stand in for a softer wall).
    pub v_dry_m_per_s: f64,
    /// Decay rate of the Stribeck term (s/m; paper: 40).
    pub stribeck_decay_s_per_m: f64,
}

impl Default for FrictionParams {
    fn default() -> Self {
        Self {
            mu_static: 0.4,
            mu_kinetic: 0.3,
            mu_viscous_s_per_m: 0.2,
            v_dry_m_per_s: 0.01,
            stribeck_decay_s_per_m: 40.0,
        }
    }
}

impl FrictionParams {
    /// Checks every coefficient is finite and non-negative and `v_dry > 0`.
    /// Keys are relative to the friction table.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_nonneg("mu_static", self.mu_static)?;
        check_nonneg("mu_kinetic", self.mu_kinetic)?;
        check_nonneg("mu_viscous_s_per_m", self.mu_viscous_s_per_m)?;
        check_nonneg("stribeck_decay_s_per_m", self.stribeck_decay_s_per_m)?;
        check_positive("v_dry_m_per_s", self.v_dry_m_per_s)?;
        if self.mu_kinetic > self.mu_static {
            return Err(ParamError::new(
                "mu_kinetic",
                self.mu_kinetic,
                format!("at most mu_static = {}", self.mu_static),
            ));
        }
        Ok(())
    }
}

/// The pad-surface material: the penalty law's stiffness and damping and the
/// friction curve.
///
/// Stiffness and damping are TOTALS for the whole pad with all its points
/// pressed in equally; each of n points gets `total / n` (see
/// [`ContactMaterial::per_point`]). So a flat
/// press of 10 N on the default 1e5 N/m sinks the pad 0.1 mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactMaterial {
    /// Total normal stiffness K_w (N/m).
    pub stiffness_n_per_m: f64,
    /// Total normal damping C_w (N s/m).
    pub damping_n_s_per_m: f64,
    /// Friction curve.
    pub friction: FrictionParams,
}

/// The per-point coefficients of the contact law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointLaw {
    /// Normal stiffness of one point (N/m).
    pub stiffness_n_per_m: f64,
    /// Normal damping of one point (N s/m).
    pub damping_n_s_per_m: f64,
    /// Friction curve (dimensionless coefficients, so the same per point).
    pub friction: FrictionParams,
}

impl ContactMaterial {
    /// The coefficients of one of a pad's `n_points` points.
    pub fn per_point(&self, n_points: usize) -> PointLaw {
        let n = n_points as f64;
        PointLaw {
            stiffness_n_per_m: self.stiffness_n_per_m / n,
            damping_n_s_per_m: self.damping_n_s_per_m / n,
            friction: self.friction,
        }
    }
}
