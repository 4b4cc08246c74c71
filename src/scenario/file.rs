//! The scenario file as written: raw serde types with every field
//! documented with its unit and default, unknown keys rejected. [`super`]
//! turns it into a validated [`super::Scenario`].

use serde::{Deserialize, Serialize};

use crate::control::HybridParams;
use crate::control::impedance::ImpedanceParams;
use crate::control::posture::AxisMask;
use crate::metrics::MetricsParams;
use crate::physics::{ContactParams, FrictionParams, PhysicsParams, WallMotion, WallParams};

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
    /// paper's reading). A stop-gap kept for the tilted cases: with the
    /// nominal posture the pad's edge-first start on a 30 degree wall is not
    /// yet held by either configuration (docs/paper-config.md).
    pub rpy_ref_follows_wall: bool,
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

impl Default for TaskParams {
    fn default() -> Self {
        Self {
            start_m: [0.10, 0.37, 0.6],
            end_m: [-0.14, 0.37, 0.6],
            duration_s: 0.8,
            force_n: [0.0, 10.0, 0.0],
            moment_n_m: [0.0; 3],
            force_ramp_s: 0.0,
            force_axes: [false, true, false],
            moment_axes: [true, false, true],
            start_seed_rad: [0.0, 0.2, -0.85, 0.0, -0.95, 0.0],
            rpy_ref_deg: [0.0; 3],
            rpy_ref_follows_wall: false,
            start: StartMode::Pressed,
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

/// The scenario file as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct ScenarioFile {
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
    /// The wall.
    pub wall: WallFile,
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
}

/// The key of `[impedance]` that does not deserialize, as (dotted key,
/// value text, message), if one does not: serde reads the tagged
/// [`ImpedanceParams`] from a buffer, so the TOML parser's own error names
/// only the table. Each key is tried alone beside `mode` (`mode` itself
/// first), so the one named is the one that is wrong. None when the TOML
/// does not parse or `[impedance]` deserializes.
pub fn impedance_key_error(text: &str) -> Option<(String, String, String)> {
    let doc: toml::Table = toml::from_str(text).ok()?;
    let table = doc.get("impedance")?.as_table()?;
    if ImpedanceParams::deserialize(toml::Value::Table(table.clone())).is_ok() {
        return None;
    }
    let alone = |key: &str| {
        let mut t = toml::Table::new();
        if let Some(mode) = table.get("mode") {
            t.insert("mode".into(), mode.clone());
        }
        if let Some(v) = table.get(key) {
            t.insert(key.into(), v.clone());
        }
        ImpedanceParams::deserialize(toml::Value::Table(t)).err()
    };
    let keys =
        std::iter::once("mode").chain(table.keys().map(String::as_str).filter(|k| *k != "mode"));
    for key in keys {
        if let Some(e) = alone(key) {
            let value = table
                .get(key)
                .map_or_else(|| "(missing)".to_string(), |v| v.to_string());
            return Some((
                format!("impedance.{key}"),
                crate::params::clip_value(&value),
                crate::params::clip_text(&e.message().replace('\n', " "), MAX_MESSAGE_CHARS),
            ));
        }
    }
    None
}

/// Most characters of a serde message kept in an error line: serde quotes
/// the offending value in it, which may be megabytes long.
const MAX_MESSAGE_CHARS: usize = 4 * crate::params::MAX_VALUE_CHARS;
