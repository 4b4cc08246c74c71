//! Closed primitive surfaces the pad can touch or wipe: sphere, box,
//! cylinder and capsule ([`crate::shape::Shape`]), each backed by its parry shape, placed by a pose,
//! optionally moving along a direction like the paper's vibrating wall, and
//! touched from outside (a ball, a post) or from inside (a bowl, a pipe).
//!
//! The signed distance is parry's point projection: outside, the distance
//! to the projected point along `p - proj`; inside, minus the distance to
//! the nearest boundary point, the normal pointing from `p` to it. With
//! `side = inside` the solid is the complement: distance and normal flip.

use rapier3d_f64::parry::query::PointQuery;
use rapier3d_f64::parry::shape::{Ball, Capsule, Cuboid, Cylinder, Shape};
use serde::{Deserialize, Serialize};

use super::bounds::check_size;
use super::material::ContactMaterial;
use super::placement::Placement;
use super::surface::{CollisionView, SignedDistance, Surface};
use super::wall::WallMotion;
use super::{from_glam, to_glam, to_glam_pose};
use crate::math::{Mat3, Pose, Vec3, rot_x};
use crate::params::ParamError;
use crate::shape::{MeshData, NoMesh, Shape as SolidShape};

/// Distance (m) below which a point counts as on the surface, where the
/// projection gives no direction and the normal is taken from the gradient
/// of the distance instead.
const ON_SURFACE_M: f64 = 1e-12;
/// Step (m) of the central differences of that gradient.
const GRADIENT_STEP_M: f64 = 1e-7;

/// Which side of a closed surface is the solid the pad touches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    /// The shape is solid; the pad touches it from outside (a ball, a post).
    #[default]
    Outside,
    /// The shape is a cavity in a solid; the pad works inside it (a bowl, a pipe).
    Inside,
}

/// The parry shape of a primitive, in parry's own axes (cylinders along y).
#[derive(Debug, Clone)]
enum ParryShape {
    Ball(Ball),
    Cuboid(Cuboid),
    Cylinder(Cylinder),
    Capsule(Capsule),
}

impl ParryShape {
    fn as_shape(&self) -> &dyn Shape {
        match self {
            ParryShape::Ball(s) => s,
            ParryShape::Cuboid(s) => s,
            ParryShape::Cylinder(s) => s,
            ParryShape::Capsule(s) => s,
        }
    }

    fn project(&self, p: Vec3) -> (Vec3, bool) {
        let pt = to_glam(&p);
        let proj = match self {
            ParryShape::Ball(s) => s.project_local_point(pt, false),
            ParryShape::Cuboid(s) => s.project_local_point(pt, false),
            ParryShape::Cylinder(s) => s.project_local_point(pt, false),
            ParryShape::Capsule(s) => s.project_local_point(pt, false),
        };
        (from_glam(proj.point), proj.is_inside)
    }

    /// The box (min, max corners, m) holding the shape after the rotation
    /// `r` from parry's axes: the corners of parry's local box, rotated.
    fn aabb_rotated(&self, r: &Mat3) -> (Vec3, Vec3) {
        let aabb = match self {
            ParryShape::Ball(s) => s.local_aabb(),
            ParryShape::Cuboid(s) => s.local_aabb(),
            ParryShape::Cylinder(s) => s.local_aabb(),
            ParryShape::Capsule(s) => s.local_aabb(),
        };
        let corners = aabb.vertices().map(|v| r * from_glam(v));
        let lo = corners.iter().fold(corners[0], |m, c| m.inf(c));
        let hi = corners.iter().fold(corners[0], |m, c| m.sup(c));
        (lo, hi)
    }
}

/// The parry shape of a closed solid and the rotation from parry's axes to
/// S, sizes checked ([`check_size`]; keys relative to the surface's
/// table); a plane is refused (it is [`super::Wall`]).
fn parry_shape(shape: &SolidShape<NoMesh>) -> Result<(ParryShape, Mat3), ParamError> {
    Ok(match *shape {
        SolidShape::Sphere { radius_m } => (
            ParryShape::Ball(Ball::new(check_size("radius_m", radius_m)?)),
            Mat3::identity(),
        ),
        SolidShape::Box { half_extents_m } => {
            for (i, &h) in half_extents_m.iter().enumerate() {
                check_size(&format!("half_extents_m[{i}]"), h)?;
            }
            (
                ParryShape::Cuboid(Cuboid::new(to_glam(&Vec3::from(half_extents_m)))),
                Mat3::identity(),
            )
        }
        SolidShape::Cylinder {
            radius_m,
            half_height_m,
        } => (
            ParryShape::Cylinder(Cylinder::new(
                check_size("half_height_m", half_height_m)?,
                check_size("radius_m", radius_m)?,
            )),
            // Parry's cylinder runs along its y: a quarter turn about x puts it on S's z.
            rot_x(std::f64::consts::FRAC_PI_2),
        ),
        SolidShape::Capsule {
            radius_m,
            half_height_m,
        } => (
            ParryShape::Capsule(Capsule::new_z(
                check_size("half_height_m", half_height_m)?,
                check_size("radius_m", radius_m)?,
            )),
            Mat3::identity(),
        ),
        SolidShape::Plane {} => {
            return Err(ParamError::new(
                "shape",
                "\"plane\"",
                "a closed solid (box, sphere, cylinder or capsule): a plane is a wall",
            ));
        }
        SolidShape::Mesh(never) => match never {},
    })
}

/// Slack (m) added to the ball in [`Surface::may_touch_ball`]: a micrometre,
/// far above the rounding of the pose transform (~1e-16 m at 1 m) and far
/// below any distance that matters to a contact.
const BALL_SLACK_M: f64 = 1e-6;

/// A validated primitive surface.
#[derive(Debug, Clone)]
pub struct PrimitiveSurface {
    name: String,
    shape: ParryShape,
    /// Rotation from parry's axes to S (parry's cylinder axis y to S's z).
    r_s_parry: Mat3,
    /// Box holding the solid in its frame S (min, max corners, m).
    aabb_s: (Vec3, Vec3),
    placement: Placement,
    material: ContactMaterial,
}

impl PrimitiveSurface {
    /// A primitive named `name` with frame `X_WS = pose0` at rest, moving by
    /// `motion` along `direction_w` (world; normalised, must not be zero
    /// when the motion is not static), touched from `side`. Sizes are
    /// bounded ([`super::bounds::MAX_SIZE_M`]). Keys in errors are relative
    /// to the surface's table.
    pub fn new(
        name: &str,
        shape: SolidShape<NoMesh>,
        pose0: Pose,
        side: Side,
        motion: WallMotion,
        direction_w: [f64; 3],
        material: ContactMaterial,
    ) -> Result<Self, ParamError> {
        let (shape, r_s_parry) = parry_shape(&shape)?;
        let placement = Placement::new(pose0, side, motion, direction_w)?;
        Ok(Self {
            name: name.to_string(),
            aabb_s: shape.aabb_rotated(&r_s_parry),
            shape,
            r_s_parry,
            placement,
            material,
        })
    }

    /// The solid as the physics queries it, in its frame S (a viewer draws
    /// this): read back from the parry shape, so it is the physics' own.
    pub fn shape(&self) -> SolidShape<NoMesh> {
        match &self.shape {
            ParryShape::Ball(b) => SolidShape::Sphere { radius_m: b.radius },
            ParryShape::Cuboid(c) => SolidShape::Box {
                half_extents_m: from_glam(c.half_extents).into(),
            },
            ParryShape::Cylinder(c) => SolidShape::Cylinder {
                radius_m: c.radius,
                half_height_m: c.half_height,
            },
            ParryShape::Capsule(c) => SolidShape::Capsule {
                radius_m: c.radius,
                half_height_m: c.half_height(),
            },
        }
    }

    /// Signed distance of `p_s` (m, frame S) from the shape, and the outward
    /// unit normal (frame S), before the side is applied.
    fn solid_distance(&self, p_s: &Vec3) -> (f64, Vec3) {
        let p = self.r_s_parry.transpose() * p_s;
        let (proj, inside) = self.shape.project(p);
        let d = p - proj;
        let dist = d.norm();
        if dist > ON_SURFACE_M {
            let n = if inside { -d / dist } else { d / dist };
            return (if inside { -dist } else { dist }, self.r_s_parry * n);
        }
        // On the surface: the gradient of the signed distance across it
        // (the unsigned distance has a kink there, its central difference 0).
        let h = GRADIENT_STEP_M;
        let signed = |q: Vec3| {
            let (proj, inside) = self.shape.project(q);
            let d = (q - proj).norm();
            if inside { -d } else { d }
        };
        let grad = Vec3::from_fn(|i, _| {
            let e = Vec3::ith(i, h);
            signed(p + e) - signed(p - e)
        });
        let n = grad.try_normalize(0.0).unwrap_or_else(Vec3::z);
        (0.0, self.r_s_parry * n)
    }
}

impl Surface for PrimitiveSurface {
    fn name(&self) -> &str {
        &self.name
    }

    fn signed_distance(&self, p_w: &Vec3, t: f64) -> SignedDistance {
        self.placement
            .signed_distance(p_w, t, |p_s| self.solid_distance(p_s))
    }

    fn may_touch_ball(&self, center_w: &Vec3, radius_m: f64, t: f64) -> bool {
        self.placement
            .ball_may_touch(&self.aabb_s, center_w, radius_m + BALL_SLACK_M, t)
    }

    fn pose(&self, t: f64) -> Pose {
        self.placement.pose(t)
    }

    fn material(&self) -> &ContactMaterial {
        &self.material
    }

    fn collision(&self, t: f64) -> Option<CollisionView<'_>> {
        let x_ws = self.placement.pose(t);
        Some(CollisionView {
            shape: self.shape.as_shape(),
            x_w_shape: to_glam_pose(&Pose::new(x_ws.rotation * self.r_s_parry, x_ws.translation)),
            inside: self.placement.side() == Side::Inside,
        })
    }

    fn shape(&self) -> Option<SolidShape<MeshData>> {
        Some(PrimitiveSurface::shape(self).with_mesh())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Agreement of parry's volumes and boxes with the hand formulas
    /// (relative / m): closed forms in both, so only rounding remains.
    const TOL: f64 = 1e-12;

    #[test]
    fn the_half_sizes_make_the_parry_solid_of_the_hand_formulas() {
        let (r, h) = (0.3, 0.7);
        let a = [0.1, 0.2, 0.4];
        // (shape, volume by hand (m^3), half extent along S's z by hand (m)).
        let cases = [
            (
                SolidShape::Sphere { radius_m: r },
                4.0 / 3.0 * PI * r.powi(3),
                r,
            ),
            (
                SolidShape::Box { half_extents_m: a },
                8.0 * a[0] * a[1] * a[2],
                a[2],
            ),
            (
                SolidShape::Cylinder {
                    radius_m: r,
                    half_height_m: h,
                },
                PI * r * r * 2.0 * h,
                h,
            ),
            (
                SolidShape::Capsule {
                    radius_m: r,
                    half_height_m: h,
                },
                PI * r * r * 2.0 * h + 4.0 / 3.0 * PI * r.powi(3),
                h + r,
            ),
        ];
        for (shape, volume, top) in cases {
            let (parry, r_s_parry) = parry_shape(&shape).unwrap();
            let v = parry.as_shape().mass_properties(1.0).mass();
            assert!((v - volume).abs() < TOL * volume, "{shape:?}: {v} m^3");
            // The axis turn puts cylinders and capsules on S's z.
            let (lo, hi) = parry.aabb_rotated(&r_s_parry);
            assert!(
                (hi.z - top).abs() < TOL && (lo.z + top).abs() < TOL,
                "{shape:?}"
            );
        }
        assert!(parry_shape(&SolidShape::Plane {}).is_err());
    }

    #[test]
    fn a_primitive_reports_the_shape_it_was_built_from() {
        let shape = SolidShape::Cylinder {
            radius_m: 0.5,
            half_height_m: 0.7,
        };
        let material = ContactMaterial {
            stiffness_n_per_m: 1e5,
            damping_n_s_per_m: 0.0,
            friction: Default::default(),
        };
        let s = PrimitiveSurface::new(
            "post",
            shape,
            Pose::identity(),
            Side::Outside,
            WallMotion::default(),
            [0.0, 0.0, 1.0],
            material,
        )
        .unwrap();
        assert_eq!(s.shape(), shape);
        assert_eq!(Surface::shape(&s), Some(shape.with_mesh()));
    }
}
