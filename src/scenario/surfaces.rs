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
use super::file::{ScenarioFile, SurfaceFile, SurfaceShapeKind};
use crate::math::{Pose, rpy_deg_to_rot};
use crate::params::{ParamError, check_nonneg, check_positive, check_vector};
use crate::physics::{
    ContactMaterial, MeshData, MeshSurface, Placement, PrimitiveShape, PrimitiveSurface, Side,
    Surface, Wall, WallParams,
};

/// A built surface, cheap to clone (a mesh shares its BVH).
#[derive(Debug, Clone)]
pub enum BuiltSurface {
    /// A plane (`[wall]` or `shape = "plane"`).
    Plane(Wall),
    /// A sphere, box, cylinder or capsule.
    Primitive(PrimitiveSurface),
    /// A triangle mesh.
    Mesh(MeshSurface),
}

impl BuiltSurface {
    /// The surface.
    pub fn surface(&self) -> &dyn Surface {
        match self {
            BuiltSurface::Plane(s) => s,
            BuiltSurface::Primitive(s) => s,
            BuiltSurface::Mesh(s) => s,
        }
    }

    /// The surface as the physics queries it (a clone).
    pub fn boxed(&self) -> Box<dyn Surface> {
        match self {
            BuiltSurface::Plane(s) => Box::new(s.clone()),
            BuiltSurface::Primitive(s) => Box::new(s.clone()),
            BuiltSurface::Mesh(s) => Box::new(s.clone()),
        }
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
        built.push(BuiltSurface::Plane(Wall::new(w)?));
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

/// Fails with `surface[i].KEY` when a size key is given that `shape` does not take.
pub(super) fn only_for(i: usize, s: &SurfaceFile) -> Result<(), ParamError> {
    use SurfaceShapeKind as K;
    let given: [(&str, bool, &[K]); 5] = [
        ("half_extents_m", s.half_extents_m.is_some(), &[K::Box]),
        (
            "radius_m",
            s.radius_m.is_some(),
            &[K::Sphere, K::Cylinder, K::Capsule],
        ),
        (
            "half_height_m",
            s.half_height_m.is_some(),
            &[K::Cylinder, K::Capsule],
        ),
        ("file", s.file.is_some(), &[K::Mesh]),
        ("normals", s.normals.is_some(), &[K::Mesh]),
    ];
    for (name, present, shapes) in given {
        if present && !shapes.contains(&s.shape) {
            return Err(ParamError::new(
                key(i, name),
                "(given)",
                format!("omitted for shape {:?}", s.shape).to_lowercase(),
            ));
        }
    }
    Ok(())
}

/// `value` of required key `name` of surface `i`.
fn required<T: Copy>(i: usize, name: &str, value: Option<T>) -> Result<T, ParamError> {
    value.ok_or_else(|| ParamError::new(key(i, name), "(missing)", "given for this shape"))
}

fn build_one(
    i: usize,
    s: &SurfaceFile,
    origin: &Origin,
) -> Result<(BuiltSurface, Option<MeshFile>), ParamError> {
    let under = |e: ParamError| e.under(&format!("surface[{i}]"));
    only_for(i, s)?;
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
    let shape = match s.shape {
        SurfaceShapeKind::Plane => {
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
                BuiltSurface::Plane(Wall::named(&s.name, &wall).map_err(under)?),
                None,
            ));
        }
        SurfaceShapeKind::Mesh => {
            let file = s.file.as_deref().ok_or_else(|| {
                ParamError::new(key(i, "file"), "(missing)", "given for shape mesh")
            })?;
            let (shown, bytes) =
                read_mesh(file, origin).map_err(|e| ParamError::new(key(i, "file"), file, e))?;
            let data = MeshData::from_bytes(&bytes, file)
                .and_then(|d| MeshSurface::new(&s.name, &d, placement, material))
                .map(|m| m.with_normals(s.normals.unwrap_or_default()))
                .map_err(|e| {
                    ParamError::new(key(i, "file"), &shown, format!("a valid mesh: {e}"))
                })?;
            return Ok((
                BuiltSurface::Mesh(data),
                Some(MeshFile {
                    surface: i,
                    bytes: Arc::new(bytes),
                }),
            ));
        }
        SurfaceShapeKind::Sphere => PrimitiveShape::Sphere {
            radius_m: required(i, "radius_m", s.radius_m)?,
        },
        SurfaceShapeKind::Box => PrimitiveShape::Box {
            half_extents_m: required(i, "half_extents_m", s.half_extents_m)?,
        },
        SurfaceShapeKind::Cylinder => PrimitiveShape::Cylinder {
            radius_m: required(i, "radius_m", s.radius_m)?,
            half_height_m: required(i, "half_height_m", s.half_height_m)?,
        },
        SurfaceShapeKind::Capsule => PrimitiveShape::Capsule {
            radius_m: required(i, "radius_m", s.radius_m)?,
            half_height_m: required(i, "half_height_m", s.half_height_m)?,
        },
    };
    let surface = PrimitiveSurface::new(&s.name, shape, pose0, s.side, motion, direction, material)
        .map_err(under)?;
    Ok((BuiltSurface::Primitive(surface), None))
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
