//! The scenario's surfaces: the `[wall]` shorthand and every `[[surface]]`
//! entry checked and built once, at load time, so that a run only clones
//! them. Keys in errors are `surface[I].KEY`, I counted from 0 in file order.
//!
//! A mesh file is read relative to the scenario file's folder (then to the
//! working directory); a built-in scenario, which has no folder, reads the
//! mesh embedded under the same path below the crate root
//! ([`crate::builtins::mesh_bytes`]).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::Origin;
use super::file::{ScenarioFile, SurfaceFile};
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

/// The key of field `key` of surface `i`.
fn key(i: usize, key: &str) -> String {
    format!("surface[{i}].{key}")
}

/// Builds the wall (if any) and every `[[surface]]` of `file`, read from
/// `origin`; returns the surfaces and the mesh files read.
pub fn build(
    file: &ScenarioFile,
    wall: Option<&WallParams>,
    origin: &Origin,
) -> Result<(Vec<BuiltSurface>, Vec<MeshFile>), ParamError> {
    let mut built = Vec::new();
    let mut names: Vec<&str> = Vec::new();
    if let Some(w) = wall {
        built.push(BuiltSurface::new(Wall::new(w)?));
        names.push("wall");
    }
    let mut meshes = Vec::new();
    for (i, s) in file.surface.iter().enumerate() {
        if s.name.trim().is_empty() || names.contains(&s.name.as_str()) {
            return Err(ParamError::new(
                key(i, "name"),
                format!("{:?}", s.name),
                "a non-empty name no other surface (nor `[wall]`, named wall) has",
            ));
        }
        names.push(&s.name);
        let (surface, mesh) = build_one(i, s, origin)?;
        built.push(surface);
        meshes.extend(mesh);
    }
    Ok((built, meshes))
}

fn build_one(
    i: usize,
    s: &SurfaceFile,
    origin: &Origin,
) -> Result<(BuiltSurface, Option<MeshFile>), ParamError> {
    let under = |e: ParamError| e.under(&format!("surface[{i}]"));
    let position = check_vector(&key(i, "position_m"), s.position_m, false)?;
    let rpy = check_vector(&key(i, "rpy_deg"), s.rpy_deg, false)?;
    let rotation = rpy_deg_to_rot(&rpy);
    let material = ContactMaterial {
        stiffness_n_per_m: check_positive(&key(i, "stiffness_n_per_m"), s.stiffness_n_per_m)?,
        damping_n_s_per_m: check_nonneg(&key(i, "damping_n_s_per_m"), s.damping_n_s_per_m)?,
        friction: s.friction,
    };
    s.friction
        .validate()
        .map_err(|e| e.under(&key(i, "friction")))?;
    let z_w = rotation.column(2).into_owned();
    let direction: [f64; 3] = match s.motion.direction {
        Some(d) => check_vector(&key(i, "motion.direction"), d, true)?.into(),
        None => z_w.into(),
    };
    let motion = s.motion.law();
    let pose0 = Pose::new(rotation, position);
    let placement = Placement::new(pose0, s.side, motion, direction).map_err(under)?;
    let mesh = match s.shape.clone().solid() {
        Ok(Shape::Plane {}) => {
            if s.side != Side::Outside {
                return Err(ParamError::new(
                    key(i, "side"),
                    "\"inside\"",
                    "\"outside\" for a plane (its solid is behind its +z; turn it with rpy_deg)",
                ));
            }
            let wall = WallParams {
                point_m: position.into(),
                normal: z_w.into(),
                tilt_rad: 0.0,
                motion,
                motion_direction_w: s.motion.direction.map(|_| direction),
                stiffness_n_per_m: material.stiffness_n_per_m,
                damping_n_s_per_m: material.damping_n_s_per_m,
                friction: material.friction,
                ..WallParams::default()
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
    let (shown, bytes) =
        read_mesh(file, origin).map_err(|e| ParamError::new(key(i, "file"), file, e))?;
    let data = MeshData::from_bytes(&bytes, file)
        .and_then(|d| MeshSurface::new(&s.name, &d, placement, material))
        .map(|m| m.with_normals(mesh.normals.unwrap_or_default()))
        .map_err(|e| ParamError::new(key(i, "file"), &shown, format!("a valid mesh: {e}")))?;
    Ok((
        BuiltSurface::new(data),
        Some(MeshFile {
            surface: i,
            bytes: Arc::new(bytes),
        }),
    ))
}

/// The mesh file `file` of a scenario from `origin`: (the path it was
/// found at, its bytes), read within the input-file size limit.
fn read_mesh(file: &str, origin: &Origin) -> Result<(String, Vec<u8>), String> {
    let folder = origin.folder().unwrap_or(Path::new("."));
    for candidate in [folder.join(file), PathBuf::from(file)] {
        if candidate.is_file() {
            let shown = candidate.display().to_string();
            return crate::params::read_limited_bytes(&candidate)
                .map(|b| (shown, b))
                .map_err(|e| format!("a readable mesh file ({e})"));
        }
    }
    if origin.is_builtin()
        && let Some(bytes) = crate::builtins::mesh_bytes(file)
    {
        return Ok((file.to_string(), bytes.to_vec()));
    }
    Err(format!(
        "an existing mesh file (looked in {} and the working directory)",
        folder.display()
    ))
}

/// The surface named `name` among `built` (`task.surface`).
pub fn find<'a>(built: &'a [BuiltSurface], name: &str) -> Option<&'a BuiltSurface> {
    built.iter().find(|s| s.surface().name() == name)
}
