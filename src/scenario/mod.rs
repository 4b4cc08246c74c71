//! Scenario files (`scenarios/*.toml`) in two stages: the raw serde file type
//! [`ScenarioFile`] ([`file`]: every field documented with its unit and
//! default, unknown keys rejected), then the validated [`Scenario`] the run
//! uses, in four steps: parse -> resolve paths -> validate -> reachability
//! check.
//!
//! Geometry of the paper's task (Table 4), world = task axes: the tool moves
//! linearly from `task.start_m` to `task.end_m` over `task.duration_s`,
//! pressing `task.force_n` (tool axes) with the pad flush on the wall. The
//! wall's surface passes through the path's start point (moved by
//! `wall.offset_m` along the inward normal); a tilt pivots about an axis
//! through that start point. The posture reference is `task.rpy_ref_deg`
//! (default (0, 0, 0), Table 4) applied to the untilted flush posture (tool
//! +y along the untilted inward normal, the 4 cm side along the path); it
//! never follows the tilt. On a tilted wall the pad therefore starts in the
//! nominal posture and meets the wall edge-first: the tilted wall is shifted
//! along its normal so that the pad's deepest corner just touches at t = 0
//! (plus `wall.offset_m`), and moment control must turn the pad flush.
//! `task.rpy_ref_follows_wall = true` turns the reference with the tilt
//! instead (the pad then starts flush; a departure no shipped file uses,
//! see docs/paper-config.md).
//! Position references do not tilt.

pub mod file;
pub mod keys;
pub mod overrides;
mod parse;
mod reach;
pub mod surfaces;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::control::impedance::{ImpedanceParams, ScheduleParams};
use crate::control::{ControllerSpec, HybridAxes};
use crate::math::{Mat3, Vec3, exp_so3, rpy_deg_to_rot, rpy_to_rot};
use crate::model::{Arm, JointVec};
use crate::params::{ParamError, check_all_finite, check_nonneg, check_positive, check_vector};
use crate::physics::{Surface, Wall, WallParams, bounds, pad_points_tool};
use crate::task::{Projection, ScenarioReference, StraightPath, SurfacePath};

pub use file::{MeshSource, ScenarioFile, StartMode, SurfaceFile, TaskParams, WallFile};
pub use overrides::{Override, OverrideError};
pub use surfaces::{BuiltSurface, MeshFile};

/// The file name of the URDF in a run folder, which its
/// `scenario.resolved.toml` names.
pub const RUN_URDF: &str = "robot.urdf";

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

/// A bad scenario: names the file, the key and the value.
pub type ScenarioError = crate::params::FileKeyError;

/// A validated scenario.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The scenario's name: its `name` key, default its file stem.
    pub name: String,
    /// Where it was read from.
    pub path: PathBuf,
    /// The file with every default filled in.
    pub file: ScenarioFile,
    /// The arm, shared by every scenario derived from this one with the
    /// same URDF ([`Self::with_overrides`]): a sweep parses its URDF once.
    pub arm: Arc<Arm>,
    /// The URDF text the arm was built from (the built-in's when `urdf` is
    /// omitted), shared like [`Self::arm`].
    pub urdf_text: Arc<str>,
    /// The wall as the physics builds it, if the scenario has one.
    pub wall: Option<WallParams>,
    /// Every surface, built: the wall first (if any), then `[[surface]]` in order.
    pub built_surfaces: Vec<BuiltSurface>,
    /// The mesh files the surfaces were read from.
    pub meshes: Vec<MeshFile>,
    /// The task frame `R_ref`: the flush posture (tool axes in world).
    pub task_rotation: Mat3,
    /// Joint angles at t = 0 (rad): IK of the start pose.
    pub q0: JointVec<6>,
    /// Joint rates at t = 0 (rad/s): zero, except on a pressed start against
    /// a moving `[wall]`, where the tool moves with the wall
    /// (`J(q0) v0 = [v_wall(0); 0]`, world axes), so the pad starts at rest
    /// relative to the surface it presses ([`reach::start_rates`]).
    pub v0: JointVec<6>,
    /// Force- and moment-controlled axes.
    pub axes: HybridAxes,
}

/// The scenario's geometry once its numbers are checked.
struct Geometry {
    start: Vec3,
    wall: Option<WallParams>,
    /// The wall's tilt rotation.
    tilt: Mat3,
    /// The untilted outward normal (unit).
    normal: Vec3,
    task_rotation: Mat3,
}

impl Scenario {
    /// Reads, parses and validates a scenario file.
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        let file_name = path.display().to_string();
        let text = crate::params::read_limited(path).map_err(|e| ScenarioError {
            file: file_name.clone(),
            key: "(file)".into(),
            value: file_name.clone(),
            message: e.to_string(),
        })?;
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scenario".into());
        Self::from_text(&text, name, path)
    }

    /// Parses and validates scenario TOML `text` as if read from `path`
    /// (relative paths resolve against it), named `name`.
    pub fn from_text(text: &str, name: String, path: &Path) -> Result<Scenario, ScenarioError> {
        let file = parse::parse(text).map_err(|(key, value, message)| ScenarioError {
            file: path.display().to_string(),
            key,
            value,
            message,
        })?;
        Self::from_file(file, name, path)
    }

    /// Validates a parsed scenario read from `path` (which relative paths
    /// are resolved against): resolve paths -> validate -> reachability.
    pub fn from_file(
        file: ScenarioFile,
        name: String,
        path: &Path,
    ) -> Result<Scenario, ScenarioError> {
        Self::from_file_sharing(file, name, path, None)
    }

    /// [`Self::from_file`], reusing `known`'s URDF text and arm when the
    /// file's resolved `urdf` is the one `known` was built from (so
    /// overrides that leave `urdf` alone never re-read or re-parse it).
    fn from_file_sharing(
        mut file: ScenarioFile,
        name: String,
        path: &Path,
        known: Option<&Scenario>,
    ) -> Result<Scenario, ScenarioError> {
        let bad = |e: ParamError| ScenarioError::param(path, e);
        // The name decides the default run folder: checked before any work.
        match &file.name {
            Some(given) => crate::names::check_name("name", given).map_err(bad)?,
            None => crate::names::check_name("name", &name).map_err(|mut e| {
                e.requirement = format!(
                    "{} (the file's stem is the name when `name` is not set: set `name`)",
                    e.requirement
                );
                bad(e)
            })?,
        }
        let urdf = resolve_urdf(file.urdf.as_deref(), path);
        file.urdf.clone_from(&urdf);
        if file.wall.is_none() && file.surface.is_empty() {
            file.wall = Some(WallFile::default());
        }
        let geometry = validate(&file).map_err(bad)?;
        let (built_surfaces, meshes) =
            surfaces::build(&file, geometry.wall.as_ref(), path).map_err(bad)?;
        check_task_surface(&file.task, &built_surfaces).map_err(bad)?;
        let name = file.name.clone().unwrap_or(name);
        file.name = Some(name.clone());
        let (urdf_text, arm) = match known.filter(|k| k.file.urdf == urdf) {
            Some(k) => (Arc::clone(&k.urdf_text), Arc::clone(&k.arm)),
            None => {
                let text = read_urdf(urdf.as_deref()).map_err(bad)?;
                let arm = Arm::from_urdf_str(&text).map_err(|e| {
                    let shown = urdf.as_deref().unwrap_or("(built-in)");
                    bad(ParamError::new(
                        "urdf",
                        shown,
                        format!("a valid arm URDF ({e})"),
                    ))
                })?;
                (Arc::from(text), Arc::new(arm))
            }
        };
        let reference = make_reference(&file.task, geometry.task_rotation, &built_surfaces);
        let q0 = reach::check_reachable(&file, &arm, &geometry, &reference).map_err(bad)?;
        let v0 = reach::start_rates(&file, &arm, geometry.wall.as_ref(), &q0).map_err(bad)?;
        let t = &file.task;
        Ok(Scenario {
            name,
            path: path.to_path_buf(),
            axes: HybridAxes {
                force: t.force_axes,
                moment: t.moment_axes,
            },
            arm,
            urdf_text,
            wall: geometry.wall,
            built_surfaces,
            meshes,
            task_rotation: geometry.task_rotation,
            q0,
            v0,
            file,
        })
    }

    /// The task reference: the straight wipe of `[task]`, or the path
    /// following `task.surface`.
    pub fn reference(&self) -> ScenarioReference {
        make_reference(&self.file.task, self.task_rotation, &self.built_surfaces)
    }

    /// The `[wall]` table as resolved (the default when there is no wall).
    pub fn wall_file(&self) -> WallFile {
        self.file.wall.clone().unwrap_or_default()
    }

    /// The surfaces of the scenario, as the physics queries them.
    pub fn surfaces(&self) -> Result<Vec<Box<dyn Surface>>, ParamError> {
        Ok(self
            .built_surfaces
            .iter()
            .map(BuiltSurface::boxed)
            .collect())
    }

    /// The controller of `[controller]` and `[impedance]`.
    pub fn controller_spec(&self) -> ControllerSpec {
        ControllerSpec::Hybrid {
            params: self.file.controller.clone(),
            impedance: self.file.impedance.clone(),
            axes: self.axes,
            matched_stiffness: None,
            hold_start_wrench: self.file.task.start == StartMode::Pressed,
        }
    }

    /// The scenario with every default filled in, as TOML.
    pub fn resolved_toml(&self) -> String {
        toml::to_string_pretty(&self.file).unwrap_or_else(|e| format!("# cannot serialise: {e}\n"))
    }

    /// The `scenario.resolved.toml` of a run folder: [`Self::resolved_toml`]
    /// with `urdf` naming the folder's own copy of the URDF ([`RUN_URDF`],
    /// relative, so the folder re-runs from anywhere).
    pub fn run_folder_toml(&self) -> String {
        let mut file = self.file.clone();
        file.urdf = Some(RUN_URDF.to_string());
        for m in &self.meshes {
            let s = &mut file.surface[m.surface];
            if let Some(f) = s.mesh_file_mut() {
                *f = m.run_folder_name(f);
            }
        }
        toml::to_string_pretty(&file).unwrap_or_else(|e| format!("# cannot serialise: {e}\n"))
    }

    /// Writes the scenario's run-folder files into `dir`:
    /// `scenario.resolved.toml` ([`Self::run_folder_toml`]), the URDF it
    /// ran with ([`RUN_URDF`]) and its mesh files ([`MeshFile::run_folder_name`]).
    pub fn write_run_folder_files(&self, dir: &Path) -> std::io::Result<()> {
        std::fs::write(dir.join(RUN_URDF), self.urdf_text.as_bytes())?;
        for m in &self.meshes {
            if let Some(f) = self.file.surface[m.surface].mesh_file() {
                std::fs::write(dir.join(m.run_folder_name(f)), m.bytes.as_slice())?;
            }
        }
        std::fs::write(dir.join("scenario.resolved.toml"), self.run_folder_toml())
    }

    /// This scenario with `overrides` (`--set KEY=VALUE`) applied to its
    /// resolved table and validated again, like a file.
    pub fn with_overrides(&self, overrides: &[Override]) -> Result<Scenario, ScenarioError> {
        if overrides.is_empty() {
            return Ok(self.clone());
        }
        let table = toml::Table::try_from(&self.file).map_err(|e| ScenarioError {
            file: self.path.display().to_string(),
            key: "(file)".into(),
            value: String::new(),
            message: e.to_string(),
        })?;
        let file = overrides::file_with_overrides(table, overrides).map_err(|e| ScenarioError {
            file: "--set".into(),
            key: e.key,
            value: e.value,
            message: e.message,
        })?;
        Scenario::from_file_sharing(file, self.name.clone(), &self.path, Some(self))
    }
}

/// The URDF text at the resolved path `urdf`, the built-in arm's without one.
fn read_urdf(urdf: Option<&str>) -> Result<String, ParamError> {
    match urdf {
        Some(urdf) => crate::params::read_limited(Path::new(urdf))
            .map_err(|e| ParamError::new("urdf", urdf, format!("a readable file ({e})"))),
        None => Ok(crate::builtins::ARM_URDF.to_string()),
    }
}

/// The dynamic impedance's K, C and M at the floor `s = s_floor` (where
/// they are smallest) must be finite and > 0: `K = design_gain s_floor`,
/// `M = K / omega_n^2`, `C = 2 zeta K / omega_n`.
fn check_impedance_range(imp: &ImpedanceParams) -> Result<(), ParamError> {
    if let Some(&ScheduleParams {
        design_gain,
        zeta,
        omega_n,
        s_floor,
        ..
    }) = imp.schedule()
    {
        let k = design_gain * s_floor;
        let m = k / (omega_n * omega_n);
        let c = 2.0 * zeta * k / omega_n;
        let ok = |v: f64| v.is_finite() && v > 0.0;
        let bad = if !ok(k) {
            Some((
                "impedance.design_gain",
                design_gain,
                format!("K = design_gain * s_floor = {k:e}"),
            ))
        } else if !ok(m) {
            Some((
                "impedance.omega_n",
                omega_n,
                format!("M = K / omega_n^2 = {m:e}"),
            ))
        } else if !ok(c) {
            Some((
                "impedance.zeta",
                zeta,
                format!("C = 2 zeta K / omega_n = {c:e}"),
            ))
        } else {
            None
        };
        if let Some((key, value, what)) = bad {
            return Err(ParamError::new(
                key,
                format!("{value:?}"),
                format!(
                    "such that K, C and M are finite and > 0 at s = s_floor = {s_floor:?} (here {what})"
                ),
            ));
        }
    }
    Ok(())
}

/// Smallest physics step (s): below it a run's step count explodes and
/// Rapier's solver works at rounding level.
pub const MIN_DT_S: f64 = 1e-7;
/// Largest physics step (s): the contact law (1e5 N/m on a ~1 kg pad link,
/// ~50 Hz) and the joint servo need steps well below 10 ms.
pub const MAX_DT_S: f64 = 1e-2;
/// Most physics steps a run may ask for (`task.duration_s / physics.dt`):
/// 1e8 steps are about 3 h of simulation at ~10 kHz; the ratio must be finite.
pub const MAX_STEPS: f64 = 1e8;
/// Fewest control periods a run may last: a run of fewer updates has no
/// controlled motion to judge (one or none at all).
pub const MIN_CONTROL_PERIODS: f64 = 10.0;
/// Largest wall tilt (deg): beyond a right angle the wall faces away.
pub const MAX_TILT_DEG: f64 = 90.0;

/// Checks every number of `file` and places the wall and the task frame.
fn validate(file: &ScenarioFile) -> Result<Geometry, ParamError> {
    let t = &file.task;
    check_positive("task.duration_s", t.duration_s)?;
    check_nonneg("task.force_ramp_s", t.force_ramp_s)?;
    check_nonneg("task.ramp_s", t.ramp_s)?;
    let start = Vec3::from(bounds::check_position("task.start_m", t.start_m)?);
    bounds::check_position("task.end_m", t.end_m)?;
    check_vector("task.force_n", t.force_n, false)?;
    for (i, &f) in t.force_n.iter().enumerate() {
        if t.force_axes[i] && f < 0.0 {
            return Err(ParamError::new(
                format!("task.force_n[{i}]"),
                f,
                ">= 0 on a force-controlled axis (the force the pad presses on the surface with; < 0 would pull away from it)",
            ));
        }
    }
    check_vector("task.moment_n_m", t.moment_n_m, false)?;
    check_all_finite("task.start_seed_rad", &t.start_seed_rad)?;
    let dt = check_positive("physics.dt", file.physics.dt)?;
    if !(MIN_DT_S..=MAX_DT_S).contains(&dt) {
        return Err(ParamError::new(
            "physics.dt",
            format!("{dt:?}"),
            format!("between {MIN_DT_S:e} and {MAX_DT_S:e} s"),
        ));
    }
    let steps = t.duration_s / dt;
    if !(steps.is_finite() && steps <= MAX_STEPS) {
        return Err(ParamError::new(
            "task.duration_s",
            format!("{:?}", t.duration_s),
            format!("at most {MAX_STEPS:e} steps of physics.dt = {dt} s (here {steps:e})"),
        ));
    }
    check_positive("controller.control_dt_s", file.controller.control_dt_s)?;
    let ratio = file.controller.control_dt_s / file.physics.dt;
    if ratio.round() < 1.0 || (ratio - ratio.round()).abs() > 1e-6 {
        return Err(ParamError::new(
            "controller.control_dt_s",
            file.controller.control_dt_s,
            "a whole multiple of physics.dt",
        ));
    }
    let shortest = MIN_CONTROL_PERIODS * file.controller.control_dt_s;
    if t.duration_s < shortest {
        return Err(ParamError::new(
            "task.duration_s",
            format!("{:e}", t.duration_s),
            format!(
                "at least {MIN_CONTROL_PERIODS} control periods ({MIN_CONTROL_PERIODS} x controller.control_dt_s = {shortest} s)"
            ),
        ));
    }
    check_nonneg("metrics.transient_s", file.metrics.transient_s)?;
    for (i, &w) in file.metrics.late_window_s.iter().enumerate() {
        check_nonneg(&format!("metrics.late_window_s[{i}]"), w)?;
    }
    if file.metrics.late_window_s[0] > file.metrics.late_window_s[1] {
        return Err(ParamError::new(
            "metrics.late_window_s",
            format!("{:?}", file.metrics.late_window_s),
            "a window whose start is not after its end",
        ));
    }
    file.controller.validate()?;
    file.impedance.validate()?;
    check_impedance_range(&file.impedance)?;
    file.physics.validate()?;
    file.contact.validate()?;
    file.health.validate()?;

    // The wall through the path's start, tilted about an axis through it
    // (without `[wall]`, its default fixes the flush posture only).
    let w = &file.wall.clone().unwrap_or_default();
    if file.wall.is_none() && t.start == StartMode::Pressed {
        return Err(ParamError::new(
            "task.start",
            "\"pressed\"",
            "\"touching\" without a [wall]: the pressed start places the [wall] (a [[surface]] is not moved)",
        ));
    }
    check_nonneg("wall.offset_m", w.offset_m)?;
    bounds::check_offset("wall.offset_m", w.offset_m)?;
    w.motion.check().map_err(|e| e.under("wall"))?;
    let normal = check_vector("wall.normal", w.normal, true)?.normalize();
    let tilt_axis = check_vector("wall.tilt_axis", w.tilt_axis, false)?;
    if !(w.tilt_deg.is_finite() && w.tilt_deg.abs() <= MAX_TILT_DEG) {
        return Err(ParamError::new(
            "wall.tilt_deg",
            w.tilt_deg,
            format!("finite, between -{MAX_TILT_DEG} and {MAX_TILT_DEG} deg"),
        ));
    }
    if w.tilt_deg != 0.0 && tilt_axis.norm() < 1e-9 {
        return Err(ParamError::new(
            "wall.tilt_axis",
            format!("{:?}", w.tilt_axis),
            "non-zero when the wall is tilted",
        ));
    }
    let tilt_rad = w.tilt_deg.to_radians();
    let tilt = if tilt_rad == 0.0 {
        Mat3::identity()
    } else {
        exp_so3(&(tilt_axis.normalize() * tilt_rad))
    };
    check_vector("task.rpy_ref_deg", t.rpy_ref_deg, false)?;
    // The reference posture: the untilted flush posture (tool +y = -normal,
    // tool x = world x projected) turned by rpy_ref_deg; never by the tilt.
    let y_t = -normal;
    let x_t = (Vec3::x() - y_t * y_t.x)
        .try_normalize(1e-9)
        .unwrap_or_else(|| Vec3::z().cross(&y_t).normalize());
    let flush = Mat3::from_columns(&[x_t, y_t, x_t.cross(&y_t)]);
    let rpy = Vec3::from(t.rpy_ref_deg).map(f64::to_radians);
    let task_rotation = if t.rpy_ref_follows_wall {
        tilt * rpy_to_rot(&rpy) * flush
    } else {
        rpy_to_rot(&rpy) * flush
    };
    // Edge-first: shift the tilted surface outward along its normal until the
    // deepest pad corner in the reference posture at the start just touches.
    let n_tilted = tilt * normal;
    let depth = pad_points_tool()
        .iter()
        .map(|c| -(task_rotation * c).dot(&n_tilted))
        .fold(0.0_f64, f64::max);
    let stiffness = check_positive("wall.stiffness_n_per_m", w.stiffness_n_per_m)?;
    let press = match t.start {
        StartMode::Touching => 0.0,
        StartMode::Pressed => press_depth(&task_rotation, &n_tilted, stiffness, t.force_n[1]),
    };
    let limit = file.contact.max_penetration_m;
    if press > limit {
        return Err(ParamError::new(
            "contact.max_penetration_m",
            format!("{limit:?}"),
            format!(
                "at least the pressed start's depth {press:.3e} m (task.force_n[1] = {} N on wall.stiffness_n_per_m = {} N/m, wall.tilt_deg = {}): the start cannot hold; press less, stiffen the wall or start touching",
                t.force_n[1], w.stiffness_n_per_m, w.tilt_deg
            ),
        ));
    }
    let shift = -n_tilted * (depth - press);
    let surface_point = start - normal * w.offset_m + shift;
    let wall = WallParams {
        point_m: surface_point.into(),
        normal: normal.into(),
        tilt_rad,
        tilt_axis: w.tilt_axis,
        tilt_pivot_m: Some((start + shift).into()),
        motion: w.motion,
        motion_direction_w: None,
        stiffness_n_per_m: w.stiffness_n_per_m,
        damping_n_s_per_m: w.damping_n_s_per_m,
        friction: w.friction,
    };
    Wall::new(&wall).map_err(|e| match e.key.as_str() {
        // Derived from what the user wrote: name that instead.
        "wall.point_m" | "wall.tilt_pivot_m" => {
            let (key, value) = if w.offset_m == 0.0 {
                ("task.start_m", format!("{:?}", t.start_m))
            } else {
                ("wall.offset_m", format!("{:e}", w.offset_m))
            };
            ParamError::new(
                key,
                value,
                format!("such that the wall's surface point, task.start_m - wall.normal * wall.offset_m, is finite (here {})", e.value),
            )
        }
        _ => e,
    })?;
    let wall = file.wall.is_some().then_some(wall);

    Ok(Geometry {
        start,
        wall,
        tilt,
        normal,
        task_rotation,
    })
}

/// The depth (m) the pad's deepest point must press into a wall of outward
/// normal `n` (unit, world) and total stiffness `stiffness_n_per_m`, in the
/// posture `rotation`, for the static contact force along the pad's normal
/// (tool y) to be `force_n` (N): each of the pad's points carries the
/// stiffness split equally ([`crate::physics::ContactMaterial::per_point`]),
/// at rest there is no damping or friction, and the force grows piecewise
/// linearly with the depth as more points touch, so bisection finds it.
fn press_depth(rotation: &Mat3, n: &Vec3, stiffness_n_per_m: f64, force_n: f64) -> f64 {
    /// Bisection steps: 2^-80 of the bracket, far below f64 resolution of it.
    const STEPS: usize = 80;
    let points = pad_points_tool();
    let k = stiffness_n_per_m / points.len() as f64;
    // Height of each point above the deepest one, along the normal.
    let h: Vec<f64> = points.iter().map(|c| -(rotation * c).dot(n)).collect();
    let top = h.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let along_normal = (rotation * Vec3::y()).dot(n).abs();
    let force = |d: f64| {
        h.iter()
            .map(|&hi| k * (d - (top - hi)).max(0.0))
            .sum::<f64>()
            * along_normal
    };
    if force_n <= 0.0 || along_normal == 0.0 {
        return 0.0;
    }
    let spread = top - h.iter().copied().fold(f64::INFINITY, f64::min);
    let (mut lo, mut hi) = (
        0.0,
        spread + force_n / (k * points.len() as f64 * along_normal),
    );
    for _ in 0..STEPS {
        let mid = 0.5 * (lo + hi);
        if force(mid) < force_n {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// `task.surface` names a surface and `task.path_m` has at least two
/// distinct consecutive finite waypoints, or neither is given.
fn check_task_surface(t: &TaskParams, built: &[BuiltSurface]) -> Result<(), ParamError> {
    let Some(name) = &t.surface else {
        if !t.path_m.is_empty() {
            return Err(ParamError::new(
                "task.path_m",
                format!("{:?}", t.path_m),
                "omitted without task.surface (the straight wipe uses start_m and end_m)",
            ));
        }
        return Ok(());
    };
    if surfaces::find(built, name).is_none() {
        let names: Vec<&str> = built.iter().map(|s| s.surface().name()).collect();
        return Err(ParamError::new(
            "task.surface",
            format!("{name:?}"),
            format!("the name of a surface (here: {})", names.join(", ")),
        ));
    }
    if t.path_m.len() < 2 {
        return Err(ParamError::new(
            "task.path_m",
            format!("{:?}", t.path_m),
            "at least two waypoints with task.surface",
        ));
    }
    for (i, p) in t.path_m.iter().enumerate() {
        let p = Vec3::from(bounds::check_position(&format!("task.path_m[{i}]"), *p)?);
        if i > 0 && (p - Vec3::from(t.path_m[i - 1])).norm() < 1e-9 {
            return Err(ParamError::new(
                format!("task.path_m[{i}]"),
                format!("{:?}", t.path_m[i]),
                "distinct from the waypoint before it",
            ));
        }
    }
    Ok(())
}

/// The physics surface as the task's [`Projection`].
struct SurfaceProjection(Box<dyn Surface>);

impl Projection for SurfaceProjection {
    fn project(&self, p_w: &Vec3, t: f64) -> (Vec3, Vec3) {
        let d = self.0.signed_distance(p_w, t);
        (d.closest_w, d.normal_w)
    }
}

/// The reference of a checked `[task]` ([`check_task_surface`]): the
/// straight wipe with posture `task_rotation`, or the path projected onto
/// `task.surface`, its frame turned by `task.rpy_ref_deg` in local axes.
fn make_reference(
    t: &TaskParams,
    task_rotation: Mat3,
    built: &[BuiltSurface],
) -> ScenarioReference {
    match t.surface.as_deref().and_then(|n| surfaces::find(built, n)) {
        Some(surface) => ScenarioReference::Surface(SurfacePath {
            surface: Box::new(SurfaceProjection(surface.boxed())),
            waypoints_w: t.path_m.iter().map(|p| Vec3::from(*p)).collect(),
            duration_s: t.duration_s,
            rpy_local: rpy_deg_to_rot(&Vec3::from(t.rpy_ref_deg)),
            force_tool: Vec3::from(t.force_n),
            moment_tool: Vec3::from(t.moment_n_m),
            force_ramp_s: t.force_ramp_s,
            ramp_s: t.ramp_s,
        }),
        None => ScenarioReference::Straight(StraightPath {
            start_w: Vec3::from(t.start_m),
            end_w: Vec3::from(t.end_m),
            duration_s: t.duration_s,
            rotation: task_rotation,
            force_tool: Vec3::from(t.force_n),
            moment_tool: Vec3::from(t.moment_n_m),
            force_ramp_s: t.force_ramp_s,
            ramp_s: t.ramp_s,
        }),
    }
}
