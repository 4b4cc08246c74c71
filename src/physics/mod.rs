//! The simulated world: the arm as a Rapier multibody, the surfaces it can
//! touch, the eraser's 35-point contact and the F/T sensor.
//!
//! This module is the only user of rapier3d-f64 / parry3d-f64 and their glam
//! types; everything crossing its boundary is the project's nalgebra types.
//! The simulation loop calls it as sense ([`World::sensor_reading`],
//! [`World::q`], [`World::v`]) -> control (elsewhere) -> actuate and
//! integrate ([`World::step`]). Physics never calls control.
//!
//! Dependencies inside: `material` <- `pad`, `surface` <- `wall`,
//! `placement` <- `primitive`, `mesh`; `contact`, `links` <- `world`;
//! `bounds` (the workspace's sizes) <- `wall`, `placement`, `primitive`; no cycle.

pub mod bounds;
pub mod contact;
pub mod links;
pub mod material;
pub mod mesh;
pub mod pad;
pub mod placement;
pub mod primitive;
pub mod sensor;
pub mod surface;
pub mod wall;
mod world;

pub use contact::{ContactState, QueryHints};
pub use links::{LinkCheck, LinkHit};
pub use material::{ContactMaterial, FrictionParams, PointLaw};
pub use mesh::{MeshData, MeshError, MeshNormals, MeshSurface};
pub use pad::{N_PAD_POINTS, Pad, pad_points_tool};
pub use placement::Placement;
pub use primitive::{PrimitiveSurface, Side};
pub use sensor::SensorParams;
pub use surface::{CollisionView, QueryHint, SignedDistance, Surface, SurfaceContact};
pub use wall::{Wall, WallMotion, WallParams};
pub use world::{StepReport, World};

use rapier3d_f64::math::{Pose as GPose, Rotation as GRot, Vector as GVec};
use serde::{Deserialize, Serialize};

use crate::math::{Mat3, Pose, Vec3};
use crate::params::{ParamError, check_nonneg, check_positive};

/// Default physics time step (s).
pub const DEFAULT_DT_S: f64 = 1e-4;

/// Default bound on any pad point's penetration (m): beyond 1 cm (100x the
/// 0.1 mm of a nominal 10 N press) the penalty contact is meaningless and
/// the run stops with [`PhysicsError::Penetration`].
pub const DEFAULT_MAX_PENETRATION_M: f64 = 0.01;

/// Bound on any joint rate (rad/s): 33x the URDF's 3 rad/s limit. A faster
/// joint means the simulation has run away.
pub const MAX_JOINT_SPEED_RAD_S: f64 = 100.0;

/// Integrator settings of the Rapier world.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PhysicsParams {
    /// Time step (s), default 1e-4.
    pub dt: f64,
    /// Gravitational acceleration (m/s^2) along world -z, default 9.81.
    pub gravity: f64,
    /// Rapier's `num_solver_iterations` (its substeps), default 1. With no
    /// Rapier contacts and no joint limits there is no constraint to iterate
    /// on: 1 is exact for this arm (one-step accelerations match M^-1 (tau - h)
    /// to 2e-14 at rest, 5.5e-7 with Rapier's default 4; docs/rapier-facts.md,
    /// "Joint torques and external forces").
    pub solver_iterations: usize,
}

impl Default for PhysicsParams {
    fn default() -> Self {
        Self {
            dt: DEFAULT_DT_S,
            gravity: 9.81,
            solver_iterations: 1,
        }
    }
}

impl PhysicsParams {
    /// Checks `dt > 0`, gravity finite and non-negative, iterations >= 1.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_positive("physics.dt", self.dt)?;
        check_nonneg("physics.gravity", self.gravity)?;
        if self.solver_iterations == 0 || self.solver_iterations > MAX_SOLVER_ITERATIONS {
            return Err(ParamError::new(
                "physics.solver_iterations",
                self.solver_iterations,
                format!("between 1 and {MAX_SOLVER_ITERATIONS}"),
            ));
        }
        Ok(())
    }
}

/// Most Rapier solver iterations per step: the cost grows linearly (100
/// already took 28 s for a 0.8 s wipe), and the default 1 suffices.
pub const MAX_SOLVER_ITERATIONS: usize = 64;

/// Contact-wide settings: the penetration bound and the sensor model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactParams {
    /// Penetration (m) of any pad point beyond which the run stops (> 0:
    /// the penalty contact pushes back only from some depth on).
    pub max_penetration_m: f64,
    /// The F/T sensor model (ideal by default).
    pub sensor: SensorParams,
}

impl ContactParams {
    /// Checks the penetration bound and the sensor model (names the key and value).
    pub fn validate(&self) -> Result<(), ParamError> {
        check_positive("contact.max_penetration_m", self.max_penetration_m)?;
        sensor::ForceTorqueSensor::new(&self.sensor).map(|_| ())
    }
}

impl Default for ContactParams {
    fn default() -> Self {
        Self {
            max_penetration_m: DEFAULT_MAX_PENETRATION_M,
            sensor: SensorParams::default(),
        }
    }
}

/// Why the physics could not be built or stepped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PhysicsError {
    /// A parameter or input outside its domain.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// Rapier found a non-finite state and quarantined (disabled) a body.
    #[error(
        "Rapier quarantined body '{body}' (its state became non-finite) at t = {time_s} s, step {step}"
    )]
    Quarantined {
        /// Simulated time after the failed step (s).
        time_s: f64,
        /// Index of the failed step (1 = the first).
        step: u64,
        /// URDF link names of the quarantined bodies, comma-separated.
        body: String,
    },
    /// A joint angle or rate became non-finite, or a rate exceeded
    /// [`MAX_JOINT_SPEED_RAD_S`] (a run-away that would otherwise overflow
    /// inside Rapier, whose multibody step silently zeroes non-finite
    /// accelerations: a frozen arm).
    #[error(
        "{quantity} = {} is out of bounds (finite, |rate| <= {MAX_JOINT_SPEED_RAD_S} rad/s) at t = {time_s} s, step {step}",
        crate::params::number_text(*value)
    )]
    StateOutOfBounds {
        /// Simulated time (s).
        time_s: f64,
        /// Index of the step that produced the state (0 = the initial state).
        step: u64,
        /// Which state entry (e.g. `v[3]`).
        quantity: String,
        /// Its value.
        value: f64,
    },
    /// A pad point went deeper into a surface than the bound.
    #[error(
        "the pad penetrates a surface by {depth_m} m (limit {limit_m} m) at t = {time_s} s, step {step}"
    )]
    Penetration {
        /// Simulated time (s).
        time_s: f64,
        /// Index of the step that produced the state (0 = the initial state).
        step: u64,
        /// Deepest penetration (m).
        depth_m: f64,
        /// The bound (m).
        limit_m: f64,
    },
    /// `step` was called after an earlier error stopped the simulation.
    #[error("the simulation stopped at step {step}: {reason}")]
    Halted {
        /// The step that failed.
        step: u64,
        /// The earlier error.
        reason: String,
    },
    /// Rapier refused the multibody (should not happen for a serial chain).
    #[error("cannot build the Rapier arm: {0}")]
    Build(String),
}

/// nalgebra -> glam.
pub(crate) fn to_glam(v: &Vec3) -> GVec {
    GVec::new(v.x, v.y, v.z)
}

/// glam -> nalgebra.
pub(crate) fn from_glam(v: GVec) -> Vec3 {
    Vec3::new(v.x, v.y, v.z)
}

/// nalgebra 3x3 -> glam.
pub(crate) fn to_glam_mat(m: &Mat3) -> rapier3d_f64::math::Matrix {
    rapier3d_f64::math::Matrix::from_cols(
        to_glam(&m.column(0).into_owned()),
        to_glam(&m.column(1).into_owned()),
        to_glam(&m.column(2).into_owned()),
    )
}

/// The project's pose -> glam.
pub(crate) fn to_glam_pose(x: &Pose) -> GPose {
    let r = to_glam_mat(&x.rotation);
    GPose::from_parts(to_glam(&x.translation), GRot::from_mat3(&r))
}
