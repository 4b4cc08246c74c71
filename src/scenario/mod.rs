//! Scenario files (`scenarios/*.toml`) in two stages: the raw serde file type
//! [`ScenarioFile`] ([`mod@file`]: every field documented with its unit and
//! default, unknown keys rejected), then the validated [`Scenario`] the run
//! uses. This module assembles the stages, each in its own file with a
//! typed output:
//!
//! 1. [`resolve`]: where the text came from ([`Origin`]), its `extends`
//!    chain merged into one table, the URDF's path (built-ins: [`builtin`]);
//! 2. `diagnose`: the merged text to a [`ScenarioFile`], serde's errors as
//!    one line naming the key (and the file of the chain that wrote it);
//! 3. `check`: every number in range, the task's surface and path;
//! 4. `place`: the surfaces as one list of entries, the `[wall]` a
//!    `plane` entry whose placement rule puts it through the task's start
//!    ([`surfaces`]), the task frame and that plane (`place::Geometry`),
//!    then every surface built; the surface a pressed start presses;
//! 5. `check` again: the start configuration and rates, and reachability.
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

pub mod builtin;
mod check;
mod diagnose;
pub mod file;
pub mod keys;
pub mod overrides;
mod place;
pub mod resolve;
pub mod surfaces;

use std::path::Path;
use std::sync::Arc;

use crate::control::impedance::ImpedanceParams;
use crate::control::{ControllerSpec, HybridAxes, HybridParams};
use crate::math::{Mat3, Vec3, rpy_deg_to_rot};
use crate::metrics::MetricsParams;
use crate::model::{Arm, JointVec};
use crate::params::ParamError;
use crate::physics::{ContactParams, Surface};
use crate::task::{Projection, Reference, ScenarioReference, StraightPath, SurfacePath};

pub use builtin::{ScenarioSource, init_text, load_builtin, resolve_arg};
pub use check::{MAX_DT_S, MAX_STEPS, MAX_TILT_DEG, MIN_CONTROL_PERIODS, MIN_DT_S};
pub use file::{MeshSource, ScenarioFile, StartMode, SurfaceFile, TaskParams, WallFile};
pub use overrides::{Override, OverrideError, TableError};
pub use resolve::{MAX_EXTENDS_DEPTH, Origin};
pub use surfaces::{BuiltSurface, MeshFile};

/// The file name of the URDF in a run folder, which its
/// `scenario.resolved.toml` names.
pub const RUN_URDF: &str = "robot.urdf";

/// A bad scenario: names the file, the key and the value.
pub type ScenarioError = crate::params::FileKeyError;

/// A validated scenario.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The scenario's name: its `name` key, default its file stem.
    pub name: String,
    /// Where it was read from.
    pub origin: Origin,
    /// The file with every default filled in and its `extends` chain
    /// merged (`extends` itself is then unset), read through the accessors
    /// ([`Self::file`], [`Self::dt`], [`Self::task`], ...).
    file: ScenarioFile,
    /// The arm, shared by every scenario derived from this one with the
    /// same URDF ([`Self::with_overrides`]): a sweep parses its URDF once.
    pub arm: Arc<Arm>,
    /// The URDF text the arm was built from (the built-in's when `urdf` is
    /// omitted), shared like [`Self::arm`].
    pub urdf_text: Arc<str>,
    /// Every surface, built: the `[wall]`'s plane first (if any), then
    /// `[[surface]]` in order.
    pub built_surfaces: Vec<BuiltSurface>,
    /// The mesh files the surfaces were read from.
    pub meshes: Vec<MeshFile>,
    /// The task frame `R_ref`: the flush posture (tool axes in world).
    pub task_rotation: Mat3,
    /// Joint angles at t = 0 (rad): IK of the start pose.
    pub q0: JointVec<6>,
    /// Joint rates at t = 0 (rad/s): zero, except on a pressed start against
    /// a moving surface, where the tool moves with it
    /// (`J(q0) v0 = [v_surface(0); 0]`, world axes), so the pad starts at
    /// rest relative to the surface it presses (`check::start_rates`).
    pub v0: JointVec<6>,
    /// Force- and moment-controlled axes.
    pub axes: HybridAxes,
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

    /// Parses and validates scenario TOML `text` as if read from `origin`
    /// (a path or an [`Origin`]: relative paths and `extends` resolve
    /// against it), named `name`.
    pub fn from_text(
        text: &str,
        name: String,
        origin: impl Into<Origin>,
    ) -> Result<Scenario, ScenarioError> {
        let origin = origin.into();
        let resolved = resolve::resolve(text, &origin)?;
        // In a merged chain, an error names the file of the chain that
        // wrote the key (and its line there).
        let owner = |key: &str| -> (String, Option<usize>) {
            match resolve::owner(&resolved.layers, key) {
                Some(layer) => (
                    layer.origin.to_string(),
                    diagnose::line_of(&layer.text, key),
                ),
                None => (origin.to_string(), None),
            }
        };
        let file = diagnose::parse(&resolved.text).map_err(
            |diagnose::KeyError {
                 key,
                 value,
                 message,
             }| {
                let (file, key) = if resolved.layers.is_empty() {
                    (origin.to_string(), key)
                } else {
                    let bare = key.split(" (line").next().unwrap_or(&key).to_string();
                    match owner(&bare) {
                        (file, Some(line)) => (file, format!("{bare} (line {line})")),
                        (file, None) => (file, bare),
                    }
                };
                ScenarioError {
                    file,
                    key,
                    value,
                    message,
                }
            },
        )?;
        Self::from_file(file, name, &origin).map_err(|mut e| {
            if !resolved.layers.is_empty() {
                e.file = owner(&e.key).0;
            }
            e
        })
    }

    /// Validates a parsed scenario read from `origin` (which relative paths
    /// are resolved against): check -> place -> surfaces -> reachability.
    /// Its `extends` must be unset: a chain is merged from the text
    /// ([`Self::from_text`], [`Self::load`]).
    pub fn from_file(
        file: ScenarioFile,
        name: String,
        origin: impl Into<Origin>,
    ) -> Result<Scenario, ScenarioError> {
        Self::from_file_sharing(file, name, &origin.into(), None)
    }

    /// [`Self::from_file`], reusing `known`'s URDF text and arm when the
    /// file's resolved `urdf` is the one `known` was built from (so
    /// overrides that leave `urdf` alone never re-read or re-parse it).
    fn from_file_sharing(
        mut file: ScenarioFile,
        name: String,
        origin: &Origin,
        known: Option<&Scenario>,
    ) -> Result<Scenario, ScenarioError> {
        let bad = |e: ParamError| ScenarioError::param(origin, e);
        if let Some(base) = &file.extends {
            return Err(bad(ParamError::new(
                resolve::EXTENDS_KEY,
                format!("{base:?}"),
                "unset in a parsed file: a chain is merged from the text (Scenario::load, Scenario::from_text)",
            )));
        }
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
        let urdf = resolve::resolve_urdf(file.urdf.as_deref(), origin);
        file.urdf.clone_from(&urdf);
        if file.wall.is_none() && file.surface.is_empty() {
            file.wall = Some(WallFile::default());
        }
        check::check_numbers(&file).map_err(bad)?;
        let entries = surfaces::entries(&file);
        let geometry = place::place(&file, &entries).map_err(bad)?;
        let (built_surfaces, meshes) = surfaces::build(&entries, &geometry, origin).map_err(bad)?;
        check::check_task_surface(&file.task, &built_surfaces).map_err(bad)?;
        let name = file.name.clone().unwrap_or(name);
        file.name = Some(name.clone());
        let (urdf_text, arm) = match known.filter(|k| k.file.urdf == urdf) {
            Some(k) => (Arc::clone(&k.urdf_text), Arc::clone(&k.arm)),
            None => {
                let text = resolve::read_urdf(urdf.as_deref()).map_err(bad)?;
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
        let start = reference.at(0.0).pose;
        let pressed = place::pressed(&file, &entries, &built_surfaces, &start.translation);
        let start_shift =
            place::press_into(&file, &entries, &built_surfaces, pressed, &start).map_err(bad)?;
        let q0 = check::check_reachable(&file, &arm, &geometry, &reference, &start_shift)
            .map_err(bad)?;
        let v0 = check::start_rates(
            &arm,
            pressed.map(|k| &built_surfaces[k]),
            &(start.translation + start_shift),
            &q0,
        )
        .map_err(bad)?;
        let t = &file.task;
        Ok(Scenario {
            name,
            origin: origin.clone(),
            axes: HybridAxes {
                force: t.force_axes,
                moment: t.moment_axes,
            },
            arm,
            urdf_text,
            built_surfaces,
            meshes,
            task_rotation: geometry.task_rotation,
            q0,
            v0,
            file,
        })
    }

    /// The resolved file (every default filled in, the `extends` chain
    /// merged): what a variant of this scenario starts from
    /// ([`Self::from_file`]).
    pub fn file(&self) -> &ScenarioFile {
        &self.file
    }

    /// The task (`[task]`).
    pub fn task(&self) -> &TaskParams {
        &self.file.task
    }

    /// Physics integration (`[physics]`).
    pub fn physics(&self) -> &crate::physics::PhysicsParams {
        &self.file.physics
    }

    /// Contact-wide settings (`[contact]`): the penetration bound and the
    /// F/T sensor model.
    pub fn contact(&self) -> &ContactParams {
        &self.file.contact
    }

    /// The controller's gains and rate (`[controller]`).
    pub fn controller(&self) -> &HybridParams {
        &self.file.controller
    }

    /// The impedance mode and constants (`[impedance]`).
    pub fn impedance(&self) -> &ImpedanceParams {
        &self.file.impedance
    }

    /// Replaces the impedance as given, without validating it again: for a
    /// twin run of this validated scenario whose constants come from its
    /// own validated `[impedance]` (the `matched` mode's dynamic twin).
    pub fn set_impedance(&mut self, impedance: ImpedanceParams) {
        self.file.impedance = impedance;
    }

    /// The metric windows (`[metrics]`).
    pub fn metrics(&self) -> &MetricsParams {
        &self.file.metrics
    }

    /// The thresholds of the health verdict (`[health]`).
    pub fn health(&self) -> &crate::health_limits::HealthParams {
        &self.file.health
    }

    /// The resolved path of the arm's URDF; `None` for the built-in arm.
    pub fn urdf(&self) -> Option<&str> {
        self.file.urdf.as_deref()
    }

    /// The physics step `physics.dt` (s).
    pub fn dt(&self) -> f64 {
        self.file.physics.dt
    }

    /// The control period `controller.control_dt_s` (s).
    pub fn control_dt_s(&self) -> f64 {
        self.file.controller.control_dt_s
    }

    /// Physics steps per control period (>= 1; the check made the period
    /// a whole multiple of the step).
    pub fn control_every(&self) -> u64 {
        (self.control_dt_s() / self.dt()).round().max(1.0) as u64
    }

    /// The scenario's `description` (one line, for listings and pages).
    pub fn description(&self) -> &str {
        &self.file.description
    }

    /// The number of physics steps of a run: `task.duration_s / physics.dt`,
    /// rounded.
    pub fn steps(&self) -> u64 {
        (self.file.task.duration_s / self.file.physics.dt).round() as u64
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

    /// The surface named `name` (`wall` for the `[wall]`), as built.
    pub fn surface(&self, name: &str) -> Option<&dyn Surface> {
        surfaces::find(&self.built_surfaces, name).map(BuiltSurface::surface)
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

    /// The scenario with every default filled in and its `extends` chain
    /// merged, as TOML (`dynimp scenarios show NAME --resolved`): no `urdf`
    /// with the built-in arm, mesh files as the scenario wrote them.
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
            file: self.origin.to_string(),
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
        Scenario::from_file_sharing(file, self.name.clone(), &self.origin, Some(self))
    }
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
