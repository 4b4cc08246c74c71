//! The links' collision shapes, read from the URDF's `<collision>` blocks.
//!
//! Each shape is given in the frame of the body that carries it (the root
//! link's frame for the fixed base, else the child frame of a revolute
//! joint), fixed links folded in like their inertias, as a [`Shape`] (half
//! sizes; cylinders and capsules along the shape frame's z axis, as URDF
//! defines them). A `<mesh>` collision is refused (no link check would
//! cover it).

use super::ModelError;
use crate::math::Pose;
use crate::shape::{NoMesh, Shape};

/// The shape of a URDF `<visual>` or `<collision>` geometry in the one
/// size convention ([`Shape`]: URDF's full box sizes and cylinder and
/// capsule lengths halved); `None` for a `<mesh>`, whose file is not read.
pub fn urdf_shape(geometry: &urdf_rs::Geometry) -> Option<Shape<NoMesh>> {
    Some(match geometry {
        urdf_rs::Geometry::Box { size } => Shape::Box {
            half_extents_m: size.0.map(|s| s / 2.0),
        },
        urdf_rs::Geometry::Cylinder { radius, length } => Shape::Cylinder {
            radius_m: *radius,
            half_height_m: length / 2.0,
        },
        urdf_rs::Geometry::Capsule { radius, length } => Shape::Capsule {
            radius_m: *radius,
            half_height_m: length / 2.0,
        },
        urdf_rs::Geometry::Sphere { radius } => Shape::Sphere { radius_m: *radius },
        urdf_rs::Geometry::Mesh { .. } => return None,
    })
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
    /// The shape in the shape frame (never a plane: URDF has none).
    pub geometry: Shape<NoMesh>,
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
            let Some(geometry) = urdf_shape(&c.geometry) else {
                return Err(bad(format!(
                    "<collision> mesh '{}' is not supported (use a box, cylinder, capsule or sphere)",
                    match &c.geometry {
                        urdf_rs::Geometry::Mesh { filename, .. } => filename.as_str(),
                        _ => "",
                    }
                )));
            };
            let sizes: &[f64] = match &geometry {
                Shape::Box { half_extents_m } => half_extents_m,
                Shape::Cylinder {
                    radius_m,
                    half_height_m,
                }
                | Shape::Capsule {
                    radius_m,
                    half_height_m,
                } => &[*radius_m, *half_height_m],
                Shape::Sphere { radius_m } => std::slice::from_ref(radius_m),
                Shape::Plane {} => &[],
                Shape::Mesh(never) => match *never {},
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
