//! The scenario file as written: raw serde types with every field
//! documented with its unit and default, unknown keys rejected. [`super`]
//! turns it into a validated [`super::Scenario`].

use serde::{Deserialize, Serialize};

use crate::control::HybridParams;
use crate::control::impedance::ImpedanceParams;
use crate::control::posture::AxisMask;
use crate::health_limits::HealthParams;
use crate::metrics::MetricsParams;
use crate::physics::{
    ContactParams, FrictionParams, MeshNormals, PhysicsParams, Side, WallMotion, WallParams,
};
use crate::shape::Shape;

/// The task: `[task]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TaskParams {
    /// Path start, the tool origin at t = 0 (m, world; default (0.10, 0.37, 0.6)).
    pub start_m: [f64; 3],
    /// Path end, reached at `duration_s` (m, world; default (-0.14, 0.37, 0.6)).
    pub end_m: [f64; 3],
    /// Duration of the wipe and of the run (s; default 0.8).
    pub duration_s: f64,
    /// Force reference: the force the pad exerts on the wall (N, tool axes; default (0, 10, 0)).
    pub force_n: [f64; 3],
    /// Moment reference about the tool origin (N m, tool axes; default 0).
    pub moment_n_m: [f64; 3],
    /// Time over which the force reference ramps linearly from 0 (s; default
    /// 0: a step at t = 0, the paper's case).
    pub force_ramp_s: f64,
    /// Time over which the wipe's speed ramps up from 0 as a raised cosine (s, >= 0; a
    /// wipe shorter than it ramps over its whole duration; default 0: the
    /// paper's velocity step at t = 0). The
    /// path still ends at `duration_s` (`task::path_progress`). A departure
    /// from the paper where set (the tuned configuration).
    pub ramp_s: f64,
    /// Diagonal of S_f, force-controlled tool axes (default y).
    pub force_axes: AxisMask,
    /// Diagonal of S_m, moment-controlled tool rotation axes (default x, z).
    pub moment_axes: AxisMask,
    /// IK seed for the start configuration: picks the arm's branch (rad;
    /// default (0, 0.2, -0.85, 0, -0.95, 0): upper arm leaning back, forearm forward, wrist bent -54 deg, away from the wrist singularity q2 + q3 = 0).
    pub start_seed_rad: [f64; 6],
    /// Reference posture (deg): roll, pitch, yaw of the tool about world
    /// x, y, z (`math::rpy_to_rot`) applied to the untilted flush posture
    /// (default (0, 0, 0), Table 4). It never follows a wall's tilt: a tilted
    /// wall is a disturbance that moment control must absorb.
    pub rpy_ref_deg: [f64; 3],
    /// Turn the reference posture with the wall's tilt (default false, the
    /// paper's reading). A departure kept for comparison; no shipped file
    /// sets it: moment control turns the pad flush (docs/paper-config.md).
    pub rpy_ref_follows_wall: bool,
    /// The surface to follow (`[[surface]]` name or `wall`): the reference
    /// then follows `path_m` projected onto it, its y axis the inward normal
    /// ([`crate::task::SurfacePath`]); omitted, the straight wipe from
    /// `start_m` to `end_m`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub surface: Option<String>,
    /// Waypoints of the followed path (m, world; at least 2, with
    /// `surface`), traversed at constant speed over `duration_s`.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub path_m: Vec<[f64; 3]>,
    /// How the run starts (default `pressed`, what the paper's figures imply).
    pub start: StartMode,
}

/// How a run starts: `task.start`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StartMode {
    /// At rest in the reference posture, the pad pressing the surface with
    /// the reference force along its normal at t = 0 (edge-first on a
    /// tilted wall), the controller initialised to hold it.
    #[default]
    Pressed,
    /// At rest, the pad's deepest point just touching: zero force at t = 0.
    Touching,
}

impl TaskParams {
    /// Length of the task's path (m): the straight wipe's `|end_m - start_m|`,
    /// or, following a surface, the polyline through `path_m` (the path
    /// before its projection onto the surface).
    pub fn path_length_m(&self) -> f64 {
        let dist = |a: &[f64; 3], b: &[f64; 3]| {
            a.iter()
                .zip(b)
                .map(|(x, y)| (x - y) * (x - y))
                .sum::<f64>()
                .sqrt()
        };
        if self.surface.is_some() {
            self.path_m.windows(2).map(|w| dist(&w[0], &w[1])).sum()
        } else {
            dist(&self.start_m, &self.end_m)
        }
    }
}

impl Default for TaskParams {
    fn default() -> Self {
        Self {
            start_m: [0.10, 0.37, 0.6],
            end_m: [-0.14, 0.37, 0.6],
            duration_s: 0.8,
            force_n: [0.0, 10.0, 0.0],
            moment_n_m: [0.0; 3],
            force_ramp_s: 0.0,
            ramp_s: 0.0,
            force_axes: [false, true, false],
            moment_axes: [true, false, true],
            start_seed_rad: [0.0, 0.2, -0.85, 0.0, -0.95, 0.0],
            rpy_ref_deg: [0.0; 3],
            rpy_ref_follows_wall: false,
            start: StartMode::Pressed,
            surface: None,
            path_m: Vec::new(),
        }
    }
}

/// The wall: `[wall]`. Its surface passes through the path's start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WallFile {
    /// Distance (m) from the path's start to the wall's surface along the
    /// inward normal (default 0: the pad just touches at t = 0).
    pub offset_m: f64,
    /// Outward normal before the tilt (world; default (0, -1, 0): facing the arm).
    pub normal: [f64; 3],
    /// Tilt angle (deg; default 0).
    pub tilt_deg: f64,
    /// Tilt axis through the path's start (world; default x, the wiping direction).
    pub tilt_axis: [f64; 3],
    /// Total normal stiffness of the whole pad (N/m; default 1e5).
    pub stiffness_n_per_m: f64,
    /// Total normal damping of the whole pad (N s/m; default 300, half critical for the pad link).
    pub damping_n_s_per_m: f64,
    /// Motion along the outward normal: `A (sin(2 pi f t + phi) - sin phi)`.
    pub motion: WallMotion,
    /// Friction curve.
    pub friction: FrictionParams,
}

impl Default for WallFile {
    fn default() -> Self {
        let w = WallParams::default();
        Self {
            offset_m: 0.0,
            normal: w.normal,
            tilt_deg: 0.0,
            tilt_axis: w.tilt_axis,
            stiffness_n_per_m: w.stiffness_n_per_m,
            damping_n_s_per_m: w.damping_n_s_per_m,
            motion: w.motion,
            friction: w.friction,
        }
    }
}

/// The name of the `[wall]`'s surface (`task.surface`, messages).
pub const WALL_NAME: &str = "wall";

impl WallFile {
    /// The `[wall]` as the `plane` entry it stands for: named
    /// [`WALL_NAME`], its material and its motion (along its normal, after
    /// the tilt). Its frame keys are unused: the wall is placed by its
    /// own rule through the task's start, from its other keys (`offset_m`,
    /// `normal`, `tilt_deg`, `tilt_axis`; the scenario's place stage).
    pub fn plane(&self) -> SurfaceFile {
        SurfaceFile {
            name: WALL_NAME.into(),
            shape: Shape::Plane {},
            position_m: [0.0; 3],
            rpy_deg: [0.0; 3],
            side: Side::Outside,
            motion: SurfaceMotionFile {
                amplitude_m: self.motion.amplitude_m,
                frequency_hz: self.motion.frequency_hz,
                phase_rad: self.motion.phase_rad,
                direction: None,
            },
            stiffness_n_per_m: self.stiffness_n_per_m,
            damping_n_s_per_m: self.damping_n_s_per_m,
            friction: self.friction,
        }
    }
}

/// A `[[surface]]` entry's mesh as written: `shape = "mesh"` with these keys.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshSource {
    /// The mesh file (STL or OBJ), relative to the scenario file's folder.
    pub file: String,
    /// The normal a mesh reports (`facets`, default: the mesh is the
    /// surface; `smooth`: interpolated vertex normals for a mesh standing
    /// for a smooth surface).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normals: Option<MeshNormals>,
}

/// Motion of a `[[surface]]`: the wall's law
/// `A (sin(2 pi f t + phi) - sin phi)` along `direction`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SurfaceMotionFile {
    /// Signed amplitude A (m; default 0: static).
    pub amplitude_m: f64,
    /// Frequency f (Hz; default 0).
    pub frequency_hz: f64,
    /// Phase phi (rad; default 0).
    pub phase_rad: f64,
    /// Direction of the motion (world; normalised; default the surface
    /// frame's +z after `rpy_deg`: a plane's outward normal).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub direction: Option<[f64; 3]>,
}

impl SurfaceMotionFile {
    /// The motion law without its direction.
    pub fn law(&self) -> WallMotion {
        WallMotion {
            amplitude_m: self.amplitude_m,
            frequency_hz: self.frequency_hz,
            phase_rad: self.phase_rad,
        }
    }
}

/// One `[[surface]]` entry: a named surface the pad can touch. Errors name
/// its keys as `surface[I].KEY`, I counted from 0 in file order. Unknown
/// keys are refused by [`Shape`]'s serde form, which receives every key
/// this struct does not name (serde cannot deny unknown keys on a struct
/// with a flattened field).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SurfaceFile {
    /// Its name (messages, `task.surface`, the link check); unique.
    pub name: String,
    /// Its shape and sizes in its frame S: the key `shape` and the size
    /// keys of that shape ([`Shape`]'s fields: `half_extents_m` for a box,
    /// `radius_m`, `half_height_m`; `file` and `normals` for a mesh). A key
    /// of another shape is refused by name.
    #[serde(flatten)]
    pub shape: Shape<MeshSource>,
    /// Origin of the surface frame S (m, world; default 0).
    #[serde(default)]
    pub position_m: [f64; 3],
    /// Orientation of S: URDF roll, pitch, yaw about world x, y, z (deg,
    /// `Rz(yaw) Ry(pitch) Rx(roll)`; default 0). Multiples of 90 deg are exact.
    #[serde(default)]
    pub rpy_deg: [f64; 3],
    /// The side the pad touches (`outside`, default, or `inside`: a pipe, a
    /// bowl); not for `plane`.
    #[serde(default)]
    pub side: Side,
    /// Motion along a direction.
    #[serde(default)]
    pub motion: SurfaceMotionFile,
    /// Total normal stiffness of the whole pad (N/m; default 1e5).
    #[serde(default = "default_stiffness")]
    pub stiffness_n_per_m: f64,
    /// Total normal damping of the whole pad (N s/m; default 300).
    #[serde(default = "default_damping")]
    pub damping_n_s_per_m: f64,
    /// Friction curve.
    #[serde(default)]
    pub friction: FrictionParams,
}

impl SurfaceFile {
    /// The mesh file of a `mesh` entry (`file`), as written.
    pub fn mesh_file(&self) -> Option<&str> {
        match &self.shape {
            Shape::Mesh(m) => Some(&m.file),
            _ => None,
        }
    }

    /// [`Self::mesh_file`], to rewrite (a run folder names its own copy).
    pub fn mesh_file_mut(&mut self) -> Option<&mut String> {
        match &mut self.shape {
            Shape::Mesh(m) => Some(&mut m.file),
            _ => None,
        }
    }
}

fn default_stiffness() -> f64 {
    WallParams::default().stiffness_n_per_m
}

fn default_damping() -> f64 {
    WallParams::default().damping_n_s_per_m
}

/// The scenario file as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct ScenarioFile {
    /// The base this file extends: a path relative to this file's folder,
    /// or a built-in scenario or base by name (`base/tuned`); its tables
    /// merge key by key under this file's, arrays and scalars replace
    /// ([`super::resolve`]). Omitted, none. A resolved scenario has none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub extends: Option<String>,
    /// The scenario's name (run folder `runs/<name>/`, `scenario` in
    /// `summary.json`); default the file stem (the built-in's name).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Free text describing the case.
    pub description: String,
    /// URDF of the arm. A relative path is taken relative to the scenario
    /// file's folder (then to the working directory); omitted, the built-in
    /// arm (`assets/rpy6.urdf` embedded in the binary, [`crate::builtins::arm`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub urdf: Option<String>,
    /// The task.
    pub task: TaskParams,
    /// The wall: a plane named `wall` through the path's start. Omitted,
    /// the default wall when there is no `[[surface]]`, no wall otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wall: Option<WallFile>,
    /// Further surfaces (`[[surface]]`), beside the wall if there is one.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub surface: Vec<SurfaceFile>,
    /// Physics integration.
    pub physics: PhysicsParams,
    /// Contact-wide settings: the penetration bound and the F/T sensor model
    /// (ideal by default).
    pub contact: ContactParams,
    /// Controller gains and rate.
    pub controller: HybridParams,
    /// Impedance mode and constants.
    pub impedance: ImpedanceParams,
    /// Metric windows.
    pub metrics: MetricsParams,
    /// Thresholds of the health verdict.
    pub health: HealthParams,
}
