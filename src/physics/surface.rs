//! Surfaces the pad can touch: the seam between obstacle geometry and the
//! contact law.
//!
//! A [`Surface`] answers one question for a world point at a time t: is the
//! point inside, how deep, which way is out, and how fast is the surface
//! moving there. The contact code ([`super::contact`]) only asks that
//! question, so spheres, cylinders, boxes or triangle meshes can be added as
//! further `Surface` implementations (each backed by its parry shape) without
//! touching it. Surfaces are never inserted into Rapier's collider set: the
//! pad's contact forces come from the paper's penalty law, not from Rapier's
//! contact solver.

use rapier3d_f64::parry::query::PointQuery;
use rapier3d_f64::parry::shape::HalfSpace;
use serde::{Deserialize, Serialize};

use super::contact::N_PAD_POINTS;
use super::{PhysicsError, check_finite, check_nonneg, check_vector, to_glam};
use crate::math::{Vec3, exp_so3};

/// What a surface reports for a point inside it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceContact {
    /// Penetration depth (m), positive inside the surface.
    pub depth_m: f64,
    /// Outward unit normal (world axes): out of the surface, toward the pad.
    pub normal_w: Vec3,
    /// Velocity of the surface material at the point (m/s, world axes).
    pub velocity_w: Vec3,
}

/// Dry and viscous friction of a surface against the pad, the paper's
/// Stribeck-type curve (NOTES section 5, paper Section 5.2):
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
    /// linearly from 0 (not given by the paper; project default 0.01 m/s, at
    /// most 1 cm/s per issue 3 so that it cannot stand in for a softer wall).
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
    pub fn validate(&self, prefix: &str) -> Result<(), PhysicsError> {
        check_nonneg(&format!("{prefix}.mu_static"), self.mu_static)?;
        check_nonneg(&format!("{prefix}.mu_kinetic"), self.mu_kinetic)?;
        check_nonneg(
            &format!("{prefix}.mu_viscous_s_per_m"),
            self.mu_viscous_s_per_m,
        )?;
        check_nonneg(
            &format!("{prefix}.stribeck_decay_s_per_m"),
            self.stribeck_decay_s_per_m,
        )?;
        if !(self.v_dry_m_per_s.is_finite() && self.v_dry_m_per_s > 0.0) {
            return Err(PhysicsError::InvalidScalar {
                quantity: format!("{prefix}.v_dry_m_per_s"),
                value: self.v_dry_m_per_s,
                requirement: "finite and > 0",
            });
        }
        Ok(())
    }
}

/// The pad-surface material: the penalty law's stiffness and damping and the
/// friction curve.
///
/// Stiffness and damping are TOTALS for the whole pad with all
/// [`N_PAD_POINTS`] points pressed in equally; each point gets
/// `total / N_PAD_POINTS` (see [`ContactMaterial::per_point`]). So a flat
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
    /// The coefficients of one of the pad's [`N_PAD_POINTS`] points.
    pub fn per_point(&self) -> PointLaw {
        let n = N_PAD_POINTS as f64;
        PointLaw {
            stiffness_n_per_m: self.stiffness_n_per_m / n,
            damping_n_s_per_m: self.damping_n_s_per_m / n,
            friction: self.friction,
        }
    }
}

/// A body the pad can press against.
///
/// Implementations must be cheap: the arm queries every pad point every
/// physics step.
pub trait Surface: Send + Sync {
    /// The contact at world point `p_w` (m) at time `t` (s): `None` when the
    /// point is outside the surface or exactly on it (depth <= 0).
    fn query(&self, p_w: &Vec3, t: f64) -> Option<SurfaceContact>;

    /// [`Surface::query`] for many points at one time; implementations may
    /// override it to share per-time work (for example a wall's motion).
    fn query_many(&self, points_w: &[Vec3], t: f64, out: &mut [Option<SurfaceContact>]) {
        for (p, o) in points_w.iter().zip(out.iter_mut()) {
            *o = self.query(p, t);
        }
    }

    /// The pad-surface material.
    fn material(&self) -> &ContactMaterial;
}

/// Sinusoidal motion of a wall along its outward normal n:
/// `d(t) = A (sin(2 pi f t + phi) - sin(phi))` (m, positive toward the pad),
/// so the wall starts at its rest position at t = 0 and its surface velocity
/// is `d'(t) n = A 2 pi f cos(2 pi f t + phi) n`.
///
/// - `phi = 0`: `A sin(2 pi f t)`, first moves at full speed toward the pad
///   when A > 0 (away when A < 0).
/// - `phi = pi/2`: `A (cos(2 pi f t) - 1)`, starts at rest and first moves
///   away from the pad when A > 0.
///
/// Static when A = 0 (or f = 0).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WallMotion {
    /// Signed amplitude A (m); the sign of the sine term along the outward normal.
    pub amplitude_m: f64,
    /// Frequency f (Hz), >= 0.
    pub frequency_hz: f64,
    /// Phase phi (rad).
    pub phase_rad: f64,
}

impl WallMotion {
    /// Displacement d(t) along the outward normal (m).
    pub fn displacement_m(&self, t: f64) -> f64 {
        if self.amplitude_m == 0.0 {
            return 0.0;
        }
        let w = std::f64::consts::TAU * self.frequency_hz;
        self.amplitude_m * ((w * t + self.phase_rad).sin() - self.phase_rad.sin())
    }

    /// Rate d'(t) along the outward normal (m/s).
    pub fn rate_m_per_s(&self, t: f64) -> f64 {
        if self.amplitude_m == 0.0 {
            return 0.0;
        }
        let w = std::f64::consts::TAU * self.frequency_hz;
        self.amplitude_m * w * (w * t + self.phase_rad).cos()
    }
}

/// Default total wall stiffness (N/m): a firm eraser on a rigid wall, 10 N
/// presses it in by 0.1 mm (issue 3: at least 1e5 N/m).
pub const DEFAULT_WALL_STIFFNESS_N_PER_M: f64 = 1e5;

/// Mass (kg) of the pad's link (link 6 with sensor and eraser, URDF), the
/// mass the default damping is sized against.
pub const PAD_LINK_MASS_KG: f64 = 0.9;

/// Default total wall damping (N s/m): half of critical damping of the pad
/// link alone on the default stiffness, `0.5 * 2 sqrt(K m)` = 300 N s/m.
pub const DEFAULT_WALL_DAMPING_N_S_PER_M: f64 = 300.0;

/// A flat wall: a parry `HalfSpace`, optionally tilted about a pivot and
/// moving along its normal (paper Section 6 cases).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WallParams {
    /// A point on the wall's surface before the tilt (m, world).
    pub point_m: [f64; 3],
    /// Outward normal before the tilt (world axes, out of the wall toward the
    /// pad; normalised on build, must not be zero).
    pub normal: [f64; 3],
    /// Tilt angle (rad) about `tilt_axis` through `tilt_pivot_m`.
    pub tilt_rad: f64,
    /// Tilt axis (world axes; normalised; must not be zero when the tilt is not 0).
    pub tilt_axis: [f64; 3],
    /// Tilt pivot (m, world); `None` tilts about `point_m`.
    pub tilt_pivot_m: Option<[f64; 3]>,
    /// Motion along the (tilted) normal.
    pub motion: WallMotion,
    /// Total normal stiffness K_w for the whole pad (N/m); per point `/ 35`.
    pub stiffness_n_per_m: f64,
    /// Total normal damping C_w for the whole pad (N s/m); per point `/ 35`.
    pub damping_n_s_per_m: f64,
    /// Friction curve of the pad on this wall.
    pub friction: FrictionParams,
}

impl Default for WallParams {
    /// The paper's wall: the plane y = 0.37 m facing -y (the pad presses
    /// along world +y in the wiping posture), static, untilted.
    fn default() -> Self {
        Self {
            point_m: [0.0, 0.37, 0.6],
            normal: [0.0, -1.0, 0.0],
            tilt_rad: 0.0,
            tilt_axis: [1.0, 0.0, 0.0],
            tilt_pivot_m: None,
            motion: WallMotion::default(),
            stiffness_n_per_m: DEFAULT_WALL_STIFFNESS_N_PER_M,
            damping_n_s_per_m: DEFAULT_WALL_DAMPING_N_S_PER_M,
            friction: FrictionParams::default(),
        }
    }
}

/// A validated wall, ready to be queried.
#[derive(Debug, Clone)]
pub struct Wall {
    shape: HalfSpace,
    point0_w: Vec3,
    normal_w: Vec3,
    motion: WallMotion,
    material: ContactMaterial,
}

impl Wall {
    /// Validates `params` and places the wall (tilt applied once here).
    pub fn new(params: &WallParams) -> Result<Self, PhysicsError> {
        let point = check_vector("wall.point_m", params.point_m, false)?;
        let normal = check_vector("wall.normal", params.normal, true)?.normalize();
        let tilt = check_finite("wall.tilt_rad", params.tilt_rad)?;
        let pivot = match params.tilt_pivot_m {
            Some(p) => check_vector("wall.tilt_pivot_m", p, false)?,
            None => point,
        };
        let rotation = if tilt == 0.0 {
            crate::math::Mat3::identity()
        } else {
            let axis = check_vector("wall.tilt_axis", params.tilt_axis, true)?.normalize();
            exp_so3(&(axis * tilt))
        };
        let m = &params.motion;
        check_finite("wall.motion.amplitude_m", m.amplitude_m)?;
        check_nonneg("wall.motion.frequency_hz", m.frequency_hz)?;
        check_finite("wall.motion.phase_rad", m.phase_rad)?;
        check_nonneg("wall.stiffness_n_per_m", params.stiffness_n_per_m)?;
        check_nonneg("wall.damping_n_s_per_m", params.damping_n_s_per_m)?;
        params.friction.validate("wall.friction")?;
        let normal_w = rotation * normal;
        Ok(Self {
            shape: HalfSpace::new(to_glam(&normal_w)),
            point0_w: pivot + rotation * (point - pivot),
            normal_w,
            motion: params.motion,
            material: ContactMaterial {
                stiffness_n_per_m: params.stiffness_n_per_m,
                damping_n_s_per_m: params.damping_n_s_per_m,
                friction: params.friction,
            },
        })
    }

    /// Outward unit normal after the tilt (world axes).
    pub fn normal_w(&self) -> Vec3 {
        self.normal_w
    }

    /// The surface point `point_m` (after the tilt) at time `t` (s), moved by
    /// the wall's motion (m, world).
    pub fn surface_point_w(&self, t: f64) -> Vec3 {
        self.point0_w + self.normal_w * self.motion.displacement_m(t)
    }

    /// The surface velocity (m/s, world), the same at every point.
    pub fn velocity_w(&self, t: f64) -> Vec3 {
        self.normal_w * self.motion.rate_m_per_s(t)
    }

    /// Depth of `p_w` below the plane whose surface point is `s_w`.
    fn depth(&self, s_w: &Vec3, p_w: &Vec3) -> f64 {
        // The half-space sits at `s_w` with world axes: its local point is
        // `p - s`, and its signed distance is negative inside.
        -self
            .shape
            .distance_to_local_point(to_glam(&(p_w - s_w)), false)
    }
}

impl Surface for Wall {
    fn query(&self, p_w: &Vec3, t: f64) -> Option<SurfaceContact> {
        let depth_m = self.depth(&self.surface_point_w(t), p_w);
        (depth_m > 0.0).then(|| SurfaceContact {
            depth_m,
            normal_w: self.normal_w,
            velocity_w: self.velocity_w(t),
        })
    }

    fn query_many(&self, points_w: &[Vec3], t: f64, out: &mut [Option<SurfaceContact>]) {
        let s_w = self.surface_point_w(t);
        let velocity_w = self.velocity_w(t);
        for (p, o) in points_w.iter().zip(out.iter_mut()) {
            let depth_m = self.depth(&s_w, p);
            *o = (depth_m > 0.0).then_some(SurfaceContact {
                depth_m,
                normal_w: self.normal_w,
                velocity_w,
            });
        }
    }

    fn material(&self) -> &ContactMaterial {
        &self.material
    }
}
