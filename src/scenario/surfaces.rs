//! The scenario's surfaces as one list: every `[[surface]]` entry, and the
//! `[wall]` shorthand turned into a `plane` entry plus a placement rule
//! (`entries`), checked and built once, at load time, so that a run only
//! clones them. Keys in errors are `surface[I].KEY`, I counted from 0 in
//! file order (`wall.KEY` for the wall).
//!
//! A mesh file is read relative to the scenario file's folder (then to the
//! working directory); a built-in scenario, which has no folder, reads the
//! mesh embedded under the same path below the crate root
//! ([`crate::builtins::mesh_bytes`]).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::Origin;
use super::file::{ScenarioFile, SurfaceFile, WallFile};
use super::place::Geometry;
use crate::math::{Pose, rpy_deg_to_rot};
use crate::params::{ParamError, check_nonneg, check_positive, check_vector};
use crate::physics::{
    ContactMaterial, MeshData, MeshSurface, Placement, PrimitiveSurface, Side, Surface, Wall,
    WallParams,
};
use crate::shape::Shape;

/// A built surface: any [`Surface`] as a shared trait object, cheap to
/// clone (every run of the scenario queries the same one; a mesh shares
/// its BVH). A surface made outside the crate is one too.
#[derive(Clone)]
pub struct BuiltSurface(pub Arc<dyn Surface>);

impl BuiltSurface {
    /// `surface`, shared.
    pub fn new(surface: impl Surface + 'static) -> Self {
        Self(Arc::new(surface))
    }

    /// The surface.
    pub fn surface(&self) -> &dyn Surface {
        self.0.as_ref()
    }

    /// The surface as the physics world takes it (the shared surface, boxed).
    pub fn boxed(&self) -> Box<dyn Surface> {
        Box::new(Arc::clone(&self.0))
    }
}

impl std::fmt::Debug for BuiltSurface {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_tuple("BuiltSurface").field(&self.0.name()).finish()
    }
}

/// A mesh file a scenario read: which `[[surface]]` entry, its path as
/// found, and its bytes (copied into run folders).
#[derive(Debug, Clone)]
pub struct MeshFile {
    /// Index of the `[[surface]]` entry.
    pub surface: usize,
    /// The bytes read.
    pub bytes: Arc<Vec<u8>>,
}

impl MeshFile {
    /// The file name a run folder stores it under (`mesh<I>.<ext>`), which
    /// its `scenario.resolved.toml` names.
    pub fn run_folder_name(&self, file: &str) -> String {
        let ext = Path::new(file)
            .extension()
            .map(|e| e.to_string_lossy().to_lowercase())
            .unwrap_or_else(|| "stl".into());
        format!("mesh{}.{ext}", self.surface)
    }
}

/// One surface of the resolved scenario: a `[[surface]]` entry as
/// written, or the `[wall]` as its `plane` entry ([`WallFile::plane`]).
#[derive(Debug, Clone)]
pub(super) struct SurfaceEntry {
    /// The entry.
    pub file: SurfaceFile,
    /// The table it was written in, which its keys are named under in errors.
    pub table: Table,
    /// How it is placed.
    pub rule: PlacementRule,
}

/// The table a surface entry was written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Table {
    /// `[wall]`.
    Wall,
    /// The `[[surface]]` entry of this index (from 0, in file order).
    Surface(usize),
}

impl std::fmt::Display for Table {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Table::Wall => f.write_str("wall"),
            Table::Surface(i) => write!(f, "surface[{i}]"),
        }
    }
}

impl SurfaceEntry {
    /// The dotted key of its field `key`.
    fn key(&self, key: &str) -> String {
        format!("{}.{key}", self.table)
    }
}

/// How a surface entry is placed in the world.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum PlacementRule {
    /// By its `position_m` and `rpy_deg` (a `[[surface]]` entry).
    AsWritten,
    /// Through the task's start (the `[wall]`): [`super::place`] puts the
    /// plane through `task.start_m` moved by `offset_m` along the inward
    /// `normal`, tilts it by `tilt_deg` about `tilt_axis` through the
    /// start, and shifts it along its normal so that the pad's deepest
    /// point touches (or, on a pressed start, presses) at t = 0.
    ThroughStart(StartPlane),
}

/// The placement keys of `[wall]` ([`PlacementRule::ThroughStart`]).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct StartPlane {
    /// Distance (m) from the start to the surface along the inward normal.
    pub offset_m: f64,
    /// Outward normal before the tilt (world).
    pub normal: [f64; 3],
    /// Tilt angle (deg).
    pub tilt_deg: f64,
    /// Tilt axis through the start (world).
    pub tilt_axis: [f64; 3],
}

impl From<&WallFile> for StartPlane {
    fn from(w: &WallFile) -> Self {
        Self {
            offset_m: w.offset_m,
            normal: w.normal,
            tilt_deg: w.tilt_deg,
            tilt_axis: w.tilt_axis,
        }
    }
}

/// The surfaces of `file` as one list: the `[wall]` first (if any), then
/// every `[[surface]]` in order.
pub(super) fn entries(file: &ScenarioFile) -> Vec<SurfaceEntry> {
    let wall = file.wall.iter().map(|w| SurfaceEntry {
        file: w.plane(),
        table: Table::Wall,
        rule: PlacementRule::ThroughStart(StartPlane::from(w)),
    });
    let written = file.surface.iter().enumerate().map(|(i, s)| SurfaceEntry {
        file: s.clone(),
        table: Table::Surface(i),
        rule: PlacementRule::AsWritten,
    });
    wall.chain(written).collect()
}

/// Builds every entry of `entries`, placed by its rule (`geometry` holds
/// the plane placed through the start); returns the surfaces, in the
/// entries' order, and the mesh files read.
pub(super) fn build(
    entries: &[SurfaceEntry],
    geometry: &Geometry,
    origin: &Origin,
) -> Result<(Vec<BuiltSurface>, Vec<MeshFile>), ParamError> {
    let mut built = Vec::new();
    let mut names: Vec<&str> = Vec::new();
    let mut meshes = Vec::new();
    for (i, entry) in entries.iter().enumerate() {
        let s = &entry.file;
        if s.name.trim().is_empty() || names.contains(&s.name.as_str()) {
            return Err(ParamError::new(
                entry.key("name"),
                format!("{:?}", s.name),
                "a non-empty name no other surface (nor `[wall]`, named wall) has",
            ));
        }
        names.push(&s.name);
        let placed = geometry
            .start_plane
            .as_ref()
            .filter(|p| p.entry == i)
            .map(|p| &p.wall);
        let (surface, mesh) = build_one(entry, placed, origin)?;
        built.push(surface);
        if let (Some(bytes), Table::Surface(surface)) = (mesh, entry.table) {
            meshes.push(MeshFile {
                surface,
                bytes: Arc::new(bytes),
            });
        }
    }
    Ok((built, meshes))
}

/// Builds `entry`; `placed` is its plane as its rule placed it (a
/// [`PlacementRule::ThroughStart`] entry), else it is placed as written.
/// Returns the surface and the bytes of its mesh file, if it is a mesh.
fn build_one(
    entry: &SurfaceEntry,
    placed: Option<&WallParams>,
    origin: &Origin,
) -> Result<(BuiltSurface, Option<Vec<u8>>), ParamError> {
    let s = &entry.file;
    let key = |k: &str| entry.key(k);
    let under = |e: ParamError| e.under(&entry.table.to_string());
    let position = check_vector(&key("position_m"), s.position_m, false)?;
    let rpy = check_vector(&key("rpy_deg"), s.rpy_deg, false)?;
    let rotation = rpy_deg_to_rot(&rpy);
    let material = ContactMaterial {
        stiffness_n_per_m: check_positive(&key("stiffness_n_per_m"), s.stiffness_n_per_m)?,
        damping_n_s_per_m: check_nonneg(&key("damping_n_s_per_m"), s.damping_n_s_per_m)?,
        friction: s.friction,
    };
    s.friction
        .validate()
        .map_err(|e| e.under(&key("friction")))?;
    let z_w = rotation.column(2).into_owned();
    let direction: [f64; 3] = match s.motion.direction {
        Some(d) => check_vector(&key("motion.direction"), d, true)?.into(),
        None => z_w.into(),
    };
    let motion = s.motion.law();
    let pose0 = Pose::new(rotation, position);
    let placement = Placement::new(pose0, s.side, motion, direction).map_err(under)?;
    let mesh = match s.shape.clone().solid() {
        Ok(Shape::Plane {}) => {
            if s.side != Side::Outside {
                return Err(ParamError::new(
                    key("side"),
                    "\"inside\"",
                    "\"outside\" for a plane (its solid is behind its +z; turn it with rpy_deg)",
                ));
            }
            let wall = match placed {
                Some(wall) => wall.clone(),
                None => WallParams {
                    point_m: position.into(),
                    normal: z_w.into(),
                    tilt_rad: 0.0,
                    motion,
                    motion_direction_w: s.motion.direction.map(|_| direction),
                    stiffness_n_per_m: material.stiffness_n_per_m,
                    damping_n_s_per_m: material.damping_n_s_per_m,
                    friction: material.friction,
                    ..WallParams::default()
                },
            };
            return Ok((
                BuiltSurface::new(Wall::named(&s.name, &wall).map_err(under)?),
                None,
            ));
        }
        Ok(solid) => {
            let surface =
                PrimitiveSurface::new(&s.name, solid, pose0, s.side, motion, direction, material)
                    .map_err(under)?;
            return Ok((BuiltSurface::new(surface), None));
        }
        Err(mesh) => mesh,
    };
    let file = mesh.file.as_str();
    let (shown, bytes) = read_mesh(&key("file"), file, origin)?;
    let data = MeshData::from_bytes(&bytes, file)
        .and_then(|d| MeshSurface::new(&s.name, &d, placement, material))
        .map(|m| m.with_normals(mesh.normals.unwrap_or_default()))
        .map_err(|e| ParamError::new(key("file"), &shown, format!("a valid mesh: {e}")))?;
    Ok((BuiltSurface::new(data), Some(bytes)))
}

/// The mesh file `file` (the value of `key`) of a scenario from `origin`:
/// (the path it was found at, its bytes), read within the input-file size
/// limit.
fn read_mesh(key: &str, file: &str, origin: &Origin) -> Result<(String, Vec<u8>), ParamError> {
    let folder = origin.folder().unwrap_or(Path::new("."));
    for candidate in [folder.join(file), PathBuf::from(file)] {
        if candidate.is_file() {
            let shown = candidate.display().to_string();
            return crate::params::read_limited_bytes(&candidate)
                .map(|b| (shown, b))
                .map_err(|e| ParamError::new(key, file, format!("a readable mesh file ({e})")));
        }
    }
    if origin.is_builtin()
        && let Some(bytes) = crate::builtins::mesh_bytes(file)
    {
        return Ok((file.to_string(), bytes.to_vec()));
    }
    Err(ParamError::new(
        key,
        file,
        format!(
            "an existing mesh file (looked in {} and the working directory)",
            folder.display()
        ),
    ))
}

/// The surface named `name` among `built` (`task.surface`).
pub fn find<'a>(built: &'a [BuiltSurface], name: &str) -> Option<&'a BuiltSurface> {
    built.iter().find(|s| s.surface().name() == name)
}
