//! The links' collision shapes, read from the URDF's `<collision>` blocks.
//!
//! Each shape is given in the frame of the body that carries it (the root
//! link's frame for the fixed base, else the child frame of a revolute
//! joint), fixed links folded in like their inertias. Cylinders and
//! capsules run along the shape frame's z axis, as URDF defines them. A
//! `<mesh>` collision is refused (no link check would cover it).

use super::ModelError;
use crate::math::Pose;

/// A link's collision geometry, URDF conventions (sizes in m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CollisionGeometry {
    /// A box with full edge lengths `size_m` along the shape frame's axes.
    Box {
        /// Edge lengths (m).
        size_m: [f64; 3],
    },
    /// A solid cylinder of radius `radius_m` and full length `length_m` along z.
    Cylinder {
        /// Radius (m).
        radius_m: f64,
        /// Full length (m).
        length_m: f64,
    },
    /// A capsule: a cylinder of radius `radius_m` and length `length_m` along z
    /// with hemispherical caps beyond its ends.
    Capsule {
        /// Radius (m).
        radius_m: f64,
        /// Length of the cylindrical part (m).
        length_m: f64,
    },
    /// A ball of radius `radius_m`.
    Sphere {
        /// Radius (m).
        radius_m: f64,
    },
}

/// One collision shape of the arm.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkCollision {
    /// URDF name of the link the `<collision>` block belongs to.
    pub link: String,
    /// The moving body that carries it: `None` for the fixed root, `Some(i)`
    /// for joint i's child body.
    pub body: Option<usize>,
    /// The shape frame in the body frame (m, rotation).
    pub origin: Pose,
    /// The shape.
    pub geometry: CollisionGeometry,
}

/// The collision shapes of `link`, whose frame is `x_body_link` in the
/// frame of `body`; refuses meshes and sizes that are not finite and positive.
pub(super) fn link_collisions(
    link: &urdf_rs::Link,
    body: Option<usize>,
    x_body_link: &Pose,
) -> Result<Vec<LinkCollision>, ModelError> {
    link.collision
        .iter()
        .map(|c| {
            let bad = |what: String| ModelError::Collision {
                link: link.name.clone(),
                message: what,
            };
            let geometry = match &c.geometry {
                urdf_rs::Geometry::Box { size } => CollisionGeometry::Box { size_m: size.0 },
                urdf_rs::Geometry::Cylinder { radius, length } => CollisionGeometry::Cylinder {
                    radius_m: *radius,
                    length_m: *length,
                },
                urdf_rs::Geometry::Capsule { radius, length } => CollisionGeometry::Capsule {
                    radius_m: *radius,
                    length_m: *length,
                },
                urdf_rs::Geometry::Sphere { radius } => {
                    CollisionGeometry::Sphere { radius_m: *radius }
                }
                urdf_rs::Geometry::Mesh { filename, .. } => {
                    return Err(bad(format!(
                        "<collision> mesh '{filename}' is not supported (use a box, cylinder, capsule or sphere)"
                    )));
                }
            };
            let sizes: &[f64] = match &geometry {
                CollisionGeometry::Box { size_m } => size_m,
                CollisionGeometry::Cylinder { radius_m, length_m }
                | CollisionGeometry::Capsule { radius_m, length_m } => &[*radius_m, *length_m],
                CollisionGeometry::Sphere { radius_m } => std::slice::from_ref(radius_m),
            };
            if !sizes.iter().all(|v| v.is_finite() && *v > 0.0) {
                return Err(bad(format!(
                    "<collision> {geometry:?} needs finite, positive sizes (m)"
                )));
            }
            let origin = super::pose_of(&c.origin);
            if !finite_pose(&origin) {
                return Err(bad("<collision><origin> is not finite".into()));
            }
            Ok(LinkCollision {
                link: link.name.clone(),
                body,
                origin: x_body_link.compose(&origin),
                geometry,
            })
        })
        .collect()
}

/// Whether every entry of `x` is finite.
pub(super) fn finite_pose(x: &Pose) -> bool {
    x.translation
        .iter()
        .chain(x.rotation.iter())
        .all(|v| v.is_finite())
}
