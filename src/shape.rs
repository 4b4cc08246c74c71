//! The one shape vocabulary: what a surface, a link's collision shape and
//! the replay's drawing are, with one size convention.
//!
//! Sizes are half sizes about the shape frame's origin, as parry takes
//! them: a box's half extents, a cylinder's and a capsule's half height
//! (of a capsule: of its core segment) along the frame's z axis, radii.
//! Every size is in metres, in the shape's own frame S (its pose places it:
//! a surface's [`crate::physics::Surface::pose`], a link's collision
//! origin). URDF's full lengths are halved where the URDF is read
//! ([`crate::model::urdf_shape`]).
//!
//! The mesh arm carries what the stage that holds the shape knows of a
//! mesh: a scenario file names its file, a built surface holds its
//! triangles, a link never has one ([`NoMesh`]). The scenario file reads a
//! `[[surface]]` entry's `shape` key and its size keys through this enum's
//! serde form (flattened into the entry: `shape = "box"` with
//! `half_extents_m`), so the keys a shape takes are its arm's fields.

use serde::{Deserialize, Serialize};

use crate::math::Vec3;

/// A solid's shape in its frame S (sizes in m; cylinders and capsules run
/// along S's z), with `M` standing for a mesh.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "lowercase", deny_unknown_fields)]
pub enum Shape<M> {
    /// The half-space below S's z = 0: its outward normal is S's +z, its
    /// surface through S's origin.
    Plane {},
    /// A box centred on S's origin.
    Box {
        /// Half extents along S's x, y, z (m).
        half_extents_m: [f64; 3],
    },
    /// A ball about S's origin.
    Sphere {
        /// Radius (m).
        radius_m: f64,
    },
    /// A solid cylinder centred on S's origin, its axis S's z.
    Cylinder {
        /// Radius about S's z (m).
        radius_m: f64,
        /// Half height along S's z (m).
        half_height_m: f64,
    },
    /// A capsule: the segment from `-half_height_m` to `+half_height_m` on
    /// S's z, swept by a ball of `radius_m`.
    Capsule {
        /// Radius (m).
        radius_m: f64,
        /// Half length of the core segment along S's z (m).
        half_height_m: f64,
    },
    /// A triangle mesh, vertices in S (what `M` is depends on the stage).
    Mesh(M),
}

/// A triangle mesh in its frame S: vertices (m) and triangles
/// (counter-clockwise seen from outside). The physics reads one from a
/// file ([`crate::physics::MeshData::from_bytes`]) and reports the one it
/// queries ([`crate::physics::Surface::shape`]).
#[derive(Debug, Clone, PartialEq)]
pub struct MeshData {
    /// Vertex positions (m, frame S).
    pub vertices: Vec<Vec3>,
    /// Vertex indices of each triangle.
    pub triangles: Vec<[u32; 3]>,
}

/// The mesh of a shape that cannot be a mesh (a link's collision shape, a
/// parry primitive): no value exists.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum NoMesh {}

impl<M> Shape<M> {
    /// The shape's name as a scenario file writes it (`box`).
    pub fn name(&self) -> &'static str {
        match self {
            Shape::Plane {} => "plane",
            Shape::Box { .. } => "box",
            Shape::Sphere { .. } => "sphere",
            Shape::Cylinder { .. } => "cylinder",
            Shape::Capsule { .. } => "capsule",
            Shape::Mesh(_) => "mesh",
        }
    }

    /// One shape of each kind, sizes 0, the mesh `mesh`: the kinds a
    /// scenario may name, in the order plane, box, sphere, cylinder,
    /// capsule, mesh (`dynimp keys` lists their keys).
    pub fn every(mesh: M) -> [Shape<M>; 6] {
        [
            Shape::Plane {},
            Shape::Box {
                half_extents_m: [0.0; 3],
            },
            Shape::Sphere { radius_m: 0.0 },
            Shape::Cylinder {
                radius_m: 0.0,
                half_height_m: 0.0,
            },
            Shape::Capsule {
                radius_m: 0.0,
                half_height_m: 0.0,
            },
            Shape::Mesh(mesh),
        ]
    }

    /// The same shape with its mesh replaced by `f(mesh)` (sizes unchanged).
    pub fn map_mesh<N, E>(self, f: impl FnOnce(M) -> Result<N, E>) -> Result<Shape<N>, E> {
        Ok(match self {
            Shape::Plane {} => Shape::Plane {},
            Shape::Box { half_extents_m } => Shape::Box { half_extents_m },
            Shape::Sphere { radius_m } => Shape::Sphere { radius_m },
            Shape::Cylinder {
                radius_m,
                half_height_m,
            } => Shape::Cylinder {
                radius_m,
                half_height_m,
            },
            Shape::Capsule {
                radius_m,
                half_height_m,
            } => Shape::Capsule {
                radius_m,
                half_height_m,
            },
            Shape::Mesh(m) => Shape::Mesh(f(m)?),
        })
    }

    /// The shape as a solid without a mesh, or its mesh when it is one.
    pub fn solid(self) -> Result<Shape<NoMesh>, M> {
        self.map_mesh(Err)
    }
}

impl Shape<NoMesh> {
    /// The same shape for any mesh type (it has none).
    pub fn with_mesh<M>(self) -> Shape<M> {
        match self.map_mesh::<M, NoMesh>(|never| match never {}) {
            Ok(s) => s,
            Err(never) => match never {},
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_shape_reads_the_keys_a_scenario_writes() {
        let read = |text: &str| toml::from_str::<Shape<NoMesh>>(text);
        assert_eq!(
            read("shape = \"cylinder\"\nradius_m = 0.5\nhalf_height_m = 0.7\n").unwrap(),
            Shape::Cylinder {
                radius_m: 0.5,
                half_height_m: 0.7
            }
        );
        assert_eq!(read("shape = \"plane\"\n").unwrap(), Shape::Plane {});
        // A key of another shape, or none at all, is refused by name.
        let e = read("shape = \"plane\"\nradius_m = 0.5\n").unwrap_err();
        assert!(e.message().contains("radius_m"), "{e}");
        let e = read("shape = \"box\"\n").unwrap_err();
        assert!(e.message().contains("half_extents_m"), "{e}");
    }

    #[test]
    fn every_kind_is_listed_once_under_its_own_name() {
        let names: Vec<&str> = Shape::<()>::every(()).iter().map(Shape::name).collect();
        assert_eq!(
            names,
            ["plane", "box", "sphere", "cylinder", "capsule", "mesh"]
        );
        for s in Shape::<()>::every(()) {
            let table = toml::Table::try_from(s).unwrap();
            assert_eq!(table["shape"].as_str(), Some(s.name()));
        }
    }
}
