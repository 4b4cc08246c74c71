//! Scenario files (`scenarios/*.toml`) in two stages: the raw serde file type
//! [`ScenarioFile`] (every field documented with its unit and default,
//! unknown keys rejected), then the validated [`Scenario`] the run uses.
//!
//! Geometry of the paper's task (Table 4), world = task axes: the tool moves
//! linearly from `task.start_m` to `task.end_m` over `task.duration_s`,
//! pressing `task.force_n` (tool axes) with the pad flush on the wall. The
//! wall's surface passes through the path's start point (moved by
//! `wall.offset_m` along the inward normal); a tilt pivots about an axis
//! through that start point. The posture reference is the flush orientation:
//! the world axes rotated by the wall's tilt (tool +y along the inward
//! normal, the 4 cm side along the path for the untilted wall). Position
//! references do not tilt.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::control::impedance::ImpedanceParams;
use crate::control::posture::AxisMask;
use crate::control::{HybridAxes, HybridParams};
use crate::ik::{self, IkOptions};
use crate::math::{Mat3, Pose, Vec3, exp_so3};
use crate::model::{Arm, JointVec};
use crate::physics::surface::{FrictionParams, Wall, WallMotion, WallParams};
use crate::physics::{ContactParams, PhysicsParams};
use crate::sim::metrics::MetricsParams;

/// Samples of the path checked with IK before a run.
const PATH_CHECK_SAMPLES: usize = 81;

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
    /// Free text describing the case.
    pub description: String,
    /// URDF of the arm. A relative path is taken relative to the scenario
    /// file's folder (then to the working directory); omitted, the built-in
    /// arm (`assets/rpy6.urdf` embedded in the binary, [`crate::builtins::arm`]).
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

/// The URDF file a scenario at `scenario_path` names (see
/// [`ScenarioFile::urdf`]); `None` for the built-in arm.
fn resolve_urdf(urdf: Option<&str>, scenario_path: &Path) -> Option<String> {
    let u = urdf?;
    let folder = scenario_path.parent().unwrap_or(Path::new("."));
    let candidates = [folder.join(u), PathBuf::from(u)];
    let found = candidates
        .iter()
        .find(|c| c.is_file())
        .unwrap_or(&candidates[0]);
    Some(found.display().to_string())
}

/// A bad scenario: names the file, the key and the value (a message that
/// already names them, e.g. from the physics' own validation, leaves `key`
/// empty).
#[derive(Debug, thiserror::Error)]
#[error("{file}: {}{message}", if key.is_empty() { String::new() } else { format!("{key} = {value}: ") })]
pub struct ScenarioError {
    /// The scenario file.
    pub file: String,
    /// The offending key (dotted path) or `(file)`.
    pub key: String,
    /// The offending value, as text.
    pub value: String,
    /// What is wrong.
    pub message: String,
}

/// A validated scenario.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The scenario's name: its file stem.
    pub name: String,
    /// Where it was read from.
    pub path: PathBuf,
    /// The file with every default filled in.
    pub file: ScenarioFile,
    /// The arm.
    pub arm: Arm,
    /// The wall as the physics builds it.
    pub wall: WallParams,
    /// The task frame `R_ref`: the flush posture (tool axes in world).
    pub task_rotation: Mat3,
    /// Joint angles at t = 0 (rad): IK of the start pose.
    pub q0: JointVec<6>,
    /// Force- and moment-controlled axes.
    pub axes: HybridAxes,
}

impl Scenario {
    /// Reads, parses and validates a scenario file.
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        let file_name = path.display().to_string();
        let err = |key: &str, value: String, message: String| ScenarioError {
            file: file_name.clone(),
            key: key.to_string(),
            value,
            message,
        };
        let text = std::fs::read_to_string(path)
            .map_err(|e| err("(file)", file_name.clone(), e.to_string()))?;
        let file: ScenarioFile = toml::from_str(&text).map_err(|e| {
            let line = e.span().map(|s| text[..s.start].matches('\n').count() + 1);
            let key = line.map_or("(file)".to_string(), |l| format!("(line {l})"));
            // The offending text, first line only, at most 60 characters.
            let snippet: String = e
                .span()
                .and_then(|s| text[s].trim().lines().next().map(str::to_string))
                .unwrap_or_default()
                .chars()
                .take(60)
                .collect();
            err(&key, snippet, e.message().replace('\n', " "))
        })?;
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scenario".into());
        Self::from_file(file, name, path)
    }

    /// Validates a parsed scenario.
    pub fn from_file(
        mut file: ScenarioFile,
        name: String,
        path: &Path,
    ) -> Result<Scenario, ScenarioError> {
        let file_name = path.display().to_string();
        let err = |key: &str, value: String, message: &str| ScenarioError {
            file: file_name.clone(),
            key: key.to_string(),
            value,
            message: message.to_string(),
        };
        let num = |key: &str, v: f64, positive: bool| -> Result<(), ScenarioError> {
            if !v.is_finite() {
                return Err(err(key, v.to_string(), "must be a finite number"));
            }
            if v < 0.0 || (positive && v == 0.0) {
                return Err(err(
                    key,
                    v.to_string(),
                    if positive {
                        "must be positive"
                    } else {
                        "must not be negative"
                    },
                ));
            }
            Ok(())
        };
        let vec3 = |key: &str, v: [f64; 3]| -> Result<Vec3, ScenarioError> {
            if v.iter().all(|x| x.is_finite()) {
                Ok(Vec3::from(v))
            } else {
                Err(err(key, format!("{v:?}"), "must be finite"))
            }
        };

        let t = &file.task;
        num("task.duration_s", t.duration_s, true)?;
        num("task.force_ramp_s", t.force_ramp_s, false)?;
        let start = vec3("task.start_m", t.start_m)?;
        let end = vec3("task.end_m", t.end_m)?;
        vec3("task.force_n", t.force_n)?;
        vec3("task.moment_n_m", t.moment_n_m)?;
        if !t.start_seed_rad.iter().all(|x| x.is_finite()) {
            return Err(err(
                "task.start_seed_rad",
                format!("{:?}", t.start_seed_rad),
                "must be finite",
            ));
        }
        num("physics.dt", file.physics.dt, true)?;
        num(
            "controller.control_dt_s",
            file.controller.control_dt_s,
            true,
        )?;
        let ratio = file.controller.control_dt_s / file.physics.dt;
        if ratio.round() < 1.0 || (ratio - ratio.round()).abs() > 1e-6 {
            return Err(err(
                "controller.control_dt_s",
                file.controller.control_dt_s.to_string(),
                "must be a whole multiple of physics.dt",
            ));
        }
        num("metrics.transient_s", file.metrics.transient_s, false)?;
        for (i, &w) in file.metrics.late_window_s.iter().enumerate() {
            num(&format!("metrics.late_window_s[{i}]"), w, false)?;
        }
        if file.metrics.late_window_s[0] > file.metrics.late_window_s[1] {
            return Err(err(
                "metrics.late_window_s",
                format!("{:?}", file.metrics.late_window_s),
                "start after end",
            ));
        }
        file.controller
            .validate()
            .map_err(|(k, v, requirement)| err(&k, v.to_string(), requirement))?;
        file.impedance
            .validate()
            .map_err(|(k, v, requirement)| err(&k, v.to_string(), requirement))?;
        // The physics' own checks name the key and the value.
        file.physics
            .validate()
            .map_err(|e| err("", String::new(), &e.to_string()))?;
        file.contact
            .validate()
            .map_err(|e| err("", String::new(), &e.to_string()))?;

        let arm = match resolve_urdf(file.urdf.as_deref(), path) {
            Some(urdf) => {
                file.urdf = Some(urdf.clone());
                Arm::from_urdf_file(&urdf).map_err(|e| err("urdf", urdf, &e.to_string()))?
            }
            None => crate::builtins::arm()
                .map_err(|e| err("urdf", "(built-in)".into(), &e.to_string()))?,
        };

        // The wall through the path's start, tilted about an axis through it.
        let w = &file.wall;
        num("wall.offset_m", w.offset_m, false)?;
        let normal = vec3("wall.normal", w.normal)?;
        if normal.norm() < 1e-9 {
            return Err(err(
                "wall.normal",
                format!("{:?}", w.normal),
                "must not be zero",
            ));
        }
        let normal = normal.normalize();
        let tilt_axis = vec3("wall.tilt_axis", w.tilt_axis)?;
        num("wall.tilt_deg", w.tilt_deg.abs(), false)?;
        if w.tilt_deg != 0.0 && tilt_axis.norm() < 1e-9 {
            return Err(err(
                "wall.tilt_axis",
                format!("{:?}", w.tilt_axis),
                "must not be zero when the wall is tilted",
            ));
        }
        let tilt_rad = w.tilt_deg.to_radians();
        let tilt = if tilt_rad == 0.0 {
            Mat3::identity()
        } else {
            exp_so3(&(tilt_axis.normalize() * tilt_rad))
        };
        let surface_point = start - normal * w.offset_m;
        let wall = WallParams {
            point_m: surface_point.into(),
            normal: normal.into(),
            tilt_rad,
            tilt_axis: w.tilt_axis,
            tilt_pivot_m: Some(start.into()),
            motion: w.motion,
            stiffness_n_per_m: w.stiffness_n_per_m,
            damping_n_s_per_m: w.damping_n_s_per_m,
            friction: w.friction,
        };
        Wall::new(&wall).map_err(|e| err("", String::new(), &e.to_string()))?;

        // The flush posture: the untilted flush posture (tool +y = -normal,
        // tool x = world x projected) rotated with the wall.
        let y_t = -normal;
        let x_t = (Vec3::x() - y_t * y_t.x)
            .try_normalize(1e-9)
            .unwrap_or_else(|| Vec3::z().cross(&y_t).normalize());
        let flush = Mat3::from_columns(&[x_t, y_t, x_t.cross(&y_t)]);
        let task_rotation = tilt * flush;

        // IK along the whole path, warm-started along it.
        let options = IkOptions::default();
        let seed = JointVec::<6>::from(t.start_seed_rad);
        let start_pose = Pose::new(task_rotation, start);
        let unreachable = |key: &str, time: f64, p: &Vec3, e: &dyn std::fmt::Display| {
            err(
                key,
                format!("{:?}", [p.x, p.y, p.z]),
                &format!("tool pose at t = {time} s is unreachable: {e}"),
            )
        };
        let q0 = ik::solve(
            &arm,
            &start_pose,
            &seed,
            file.controller.ik_method,
            &options,
        )
        .map_err(|e| unreachable("task.start_m", 0.0, &start, &e))?
        .q;
        let mut q = q0;
        for k in 1..PATH_CHECK_SAMPLES {
            let s = k as f64 / (PATH_CHECK_SAMPLES - 1) as f64;
            let p = start + (end - start) * s;
            q = ik::solve(
                &arm,
                &Pose::new(task_rotation, p),
                &q,
                file.controller.ik_method,
                &options,
            )
            .map_err(|e| unreachable("task.end_m", s * t.duration_s, &p, &e))?
            .q;
        }
        // The wall's surface must be within reach of the pad from the start.
        let contact_point = start - tilt * normal * w.offset_m;
        ik::solve(
            &arm,
            &Pose::new(task_rotation, contact_point),
            &q0,
            file.controller.ik_method,
            &options,
        )
        .map_err(|e| {
            err(
                "wall.offset_m",
                w.offset_m.to_string(),
                &format!("the pad never reaches the wall: {e}"),
            )
        })?;

        Ok(Scenario {
            name,
            path: path.to_path_buf(),
            axes: HybridAxes {
                force: t.force_axes,
                moment: t.moment_axes,
            },
            file,
            arm,
            wall,
            task_rotation,
            q0,
        })
    }

    /// The task's targets at time `t` (s).
    pub fn target(&self, t: f64) -> crate::control::TaskTarget {
        let task = &self.file.task;
        let s = (t / task.duration_s).clamp(0.0, 1.0);
        let start = Vec3::from(task.start_m);
        let p = start + (Vec3::from(task.end_m) - start) * s;
        let ramp = if task.force_ramp_s > 0.0 {
            (t / task.force_ramp_s).clamp(0.0, 1.0)
        } else {
            1.0
        };
        crate::control::TaskTarget {
            pose: Pose::new(self.task_rotation, p),
            force_tool: Vec3::from(task.force_n) * ramp,
            moment_tool: Vec3::from(task.moment_n_m),
        }
    }

    /// The scenario with every default filled in, as TOML.
    pub fn resolved_toml(&self) -> String {
        toml::to_string_pretty(&self.file).unwrap_or_else(|e| format!("# cannot serialise: {e}\n"))
    }
}
