//! The paper's wall: a flat half-space, optionally tilted and vibrating
//! along its normal (paper Section 6 cases).

use rapier3d_f64::parry::query::PointQuery;
use rapier3d_f64::parry::shape::HalfSpace;
use serde::{Deserialize, Serialize};

use super::bounds;
use super::material::{ContactMaterial, FrictionParams};
use super::surface::{CollisionView, QueryHint, SignedDistance, Surface, SurfaceContact};
use super::{to_glam, to_glam_pose};
use crate::math::{Mat3, Pose, Vec3, exp_so3, rotation_from_z};
use crate::params::{ParamError, check_finite, check_nonneg, check_positive, check_vector};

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

    /// Checks the motion against the workspace ([`super::bounds`]): the
    /// amplitude and the frequency bounded, the phase finite. Keys in errors
    /// are `motion.KEY`, relative to the surface's table.
    pub fn check(&self) -> Result<(), ParamError> {
        bounds::check_amplitude("motion.amplitude_m", self.amplitude_m)?;
        bounds::check_frequency("motion.frequency_hz", self.frequency_hz)?;
        check_finite("motion.phase_rad", self.phase_rad)?;
        Ok(())
    }
}

/// Default total wall stiffness (N/m): a firm eraser on a rigid wall, 10 N
/// presses it in by 0.1 mm (a wall that yields less than the pad's
/// 0.1 mm press needs at least 1e5 N/m).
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
    /// Motion along the (tilted) normal, or along `motion_direction_w`.
    pub motion: WallMotion,
    /// Direction of the motion (world axes, after the tilt; normalised, must
    /// not be zero); `None`: along the (tilted) outward normal.
    pub motion_direction_w: Option<[f64; 3]>,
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
            motion_direction_w: None,
            stiffness_n_per_m: DEFAULT_WALL_STIFFNESS_N_PER_M,
            damping_n_s_per_m: DEFAULT_WALL_DAMPING_N_S_PER_M,
            friction: FrictionParams::default(),
        }
    }
}

/// A validated wall, ready to be queried.
#[derive(Debug, Clone)]
pub struct Wall {
    name: String,
    shape: HalfSpace,
    point0_w: Vec3,
    normal_w: Vec3,
    motion: WallMotion,
    /// Unit direction of the motion (world axes).
    direction_w: Vec3,
    material: ContactMaterial,
}

impl Wall {
    /// Validates `params` and places the wall (tilt applied once here),
    /// named `wall`.
    pub fn new(params: &WallParams) -> Result<Self, ParamError> {
        Self::named("wall", params)
    }

    /// [`Wall::new`] with the name `name`.
    pub fn named(name: &str, params: &WallParams) -> Result<Self, ParamError> {
        let point = check_vector("wall.point_m", params.point_m, false)?;
        let normal = check_vector("wall.normal", params.normal, true)?.normalize();
        let tilt = check_finite("wall.tilt_rad", params.tilt_rad)?;
        let pivot = match params.tilt_pivot_m {
            Some(p) => check_vector("wall.tilt_pivot_m", p, false)?,
            None => point,
        };
        let rotation = if tilt == 0.0 {
            Mat3::identity()
        } else {
            let axis = check_vector("wall.tilt_axis", params.tilt_axis, true)?.normalize();
            exp_so3(&(axis * tilt))
        };
        params.motion.check().map_err(|e| e.under("wall"))?;
        check_positive("wall.stiffness_n_per_m", params.stiffness_n_per_m)?;
        check_nonneg("wall.damping_n_s_per_m", params.damping_n_s_per_m)?;
        params
            .friction
            .validate()
            .map_err(|e| e.under("wall.friction"))?;
        let normal_w = rotation * normal;
        let direction_w = match params.motion_direction_w {
            Some(d) => check_vector("wall.motion.direction", d, true)?.normalize(),
            None => normal_w,
        };
        Ok(Self {
            name: name.to_string(),
            shape: HalfSpace::new(to_glam(&normal_w)),
            point0_w: pivot + rotation * (point - pivot),
            normal_w,
            motion: params.motion,
            direction_w,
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
        self.point0_w + self.direction_w * self.motion.displacement_m(t)
    }

    /// The surface velocity (m/s, world), the same at every point.
    pub fn velocity_w(&self, t: f64) -> Vec3 {
        self.direction_w * self.motion.rate_m_per_s(t)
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
    fn name(&self) -> &str {
        &self.name
    }

    fn signed_distance(&self, p_w: &Vec3, t: f64) -> SignedDistance {
        let s_w = self.surface_point_w(t);
        let distance_m = -self.depth(&s_w, p_w);
        SignedDistance {
            distance_m,
            closest_w: p_w - self.normal_w * distance_m,
            normal_w: self.normal_w,
            velocity_w: self.velocity_w(t),
        }
    }

    fn query(&self, p_w: &Vec3, t: f64) -> Option<SurfaceContact> {
        let depth_m = self.depth(&self.surface_point_w(t), p_w);
        (depth_m > 0.0).then(|| SurfaceContact {
            depth_m,
            normal_w: self.normal_w,
            velocity_w: self.velocity_w(t),
        })
    }

    fn query_many(
        &self,
        points_w: &[Vec3],
        t: f64,
        _hints: &mut [QueryHint],
        out: &mut [Option<SurfaceContact>],
    ) {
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

    fn pose(&self, t: f64) -> Pose {
        Pose::new(rotation_from_z(&self.normal_w), self.surface_point_w(t))
    }

    fn material(&self) -> &ContactMaterial {
        &self.material
    }

    fn collision(&self, t: f64) -> Option<CollisionView<'_>> {
        // The half-space's normal is in world axes: only its point moves.
        Some(CollisionView {
            shape: &self.shape,
            x_w_shape: to_glam_pose(&Pose::new(Mat3::identity(), self.surface_point_w(t))),
            inside: false,
        })
    }

    fn shape(&self) -> Option<crate::shape::Shape<crate::shape::MeshData>> {
        Some(crate::shape::Shape::Plane {})
    }
}
