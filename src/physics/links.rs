//! The arm's links against the surfaces: each link's URDF `<collision>`
//! shape, at its pose of the current step, checked against every surface
//! at its pose at the step's time with parry shape-shape queries. A link
//! inside a surface is reported ([`LinkHit`]), never pushed back: links get
//! no contact forces (only the pad's 35 points do, by the paper's law, and
//! the pad has no collision shape here).
//!
//! Per link-surface pair, cheapest first:
//! - the world AABBs of the two shapes are disjoint: no hit (a half-space's
//!   AABB is unbounded, so a plane always goes on); for a triangle mesh,
//!   also the signed distance of the link's centre beyond its bounding
//!   ball's radius;
//! - a primitive or a plane touched from outside (`side = "outside"`):
//!   parry's `contact` query between the link's shape and the surface's
//!   (GJK/EPA for convex pairs, the support point for a half-space). The
//!   depth is the penetration depth parry reports: the shortest translation
//!   that frees the link (for a plane, the depth of the link's deepest
//!   point);
//! - a triangle mesh touched from outside: parry's mesh-against-shape
//!   contact visits every triangle the link's box overlaps (25-59 ms for a
//!   link across the 10k-triangle panel), so instead the link's inscribed
//!   capsule is sampled: balls of the link's radius on its axis, at most one
//!   radius apart and kept inside the link (at most [`MAX_CORE_BALLS`]). The depth
//!   is the deepest ball's, radius minus the signed distance of its centre
//!   (one BVH point query each, also inside a closed mesh). Every ball lies
//!   in the link, so this is a lower bound of the link's depth, short by at
//!   most the link's radius at its flat ends;
//! - a surface touched from inside (`side = "inside"`, a pipe or a bowl):
//!   the solid is everything outside the shape, so a link inside the shape
//!   is fine and a link reaching beyond its wall is in the solid. The
//!   link's bounding ball is first tested with the signed distance of its
//!   centre; then the depth is the largest of the surface's own signed
//!   distances at the link's extreme points (a sphere's or capsule's ends
//!   widened by the radius, a box's corners, [`RIM_SAMPLES`] points on each
//!   of a cylinder's rims). The depth of a convex link into the complement
//!   of a convex cavity is largest at an extreme point, so it is exact for
//!   spheres, capsules and boxes and under-estimated by at most
//!   `2 r sin(pi / (2 RIM_SAMPLES))` (1.2 mm for the arm's 5 cm link 1) for
//!   cylinders.

use std::sync::Arc;

use rapier3d_f64::parry::bounding_volume::BoundingVolume;
use rapier3d_f64::parry::query;
use rapier3d_f64::parry::shape::SharedShape;

use super::surface::{CollisionView, Surface};
use super::to_glam_pose;
use crate::kinematics::ChainPoses;
use crate::math::{Pose, Vec3, rot_x};
use crate::model::LinkCollision;
use crate::shape::{NoMesh, Shape};

/// Points on each rim of a cylinder link in the check against a surface
/// touched from inside (see the module doc for the error it implies).
pub const RIM_SAMPLES: usize = 128;

/// A link inside a surface at one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkHit {
    /// Index of the collision shape ([`LinkCheck::link_name`]).
    pub link: usize,
    /// Index of the surface in the world's list.
    pub surface: usize,
    /// How deep (m, > 0; see the module doc).
    pub depth_m: f64,
}

/// One collision shape ready for parry.
struct LinkShape {
    name: String,
    body: Option<usize>,
    /// The parry shape's frame in the body frame (cylinders and capsules:
    /// parry's axis y or z turned onto the URDF's z).
    origin: Pose,
    shape: SharedShape,
    /// Extreme points (shape frame) and the radius that widens them, for
    /// surfaces touched from inside.
    extremes: Vec<Vec3>,
    widen_m: f64,
    /// Radius (m) of the shape's bounding ball about its frame's origin.
    radius_m: f64,
    /// The inscribed capsule for meshes: ball centres (shape frame) and
    /// their radius (m), every ball inside the shape.
    core: (Vec<Vec3>, f64),
}

/// Most balls on a link's axis in the mesh check.
pub const MAX_CORE_BALLS: usize = 64;

/// Ball centres from `a` to `b` (shape frame), at most `spacing_m` apart
/// (fewer if [`MAX_CORE_BALLS`] would be exceeded).
fn segment_balls(a: Vec3, b: Vec3, spacing_m: f64) -> Vec<Vec3> {
    let n = (((b - a).norm() / spacing_m).ceil() as usize).clamp(1, MAX_CORE_BALLS - 1);
    (0..=n)
        .map(|k| a + (b - a) * (k as f64 / n as f64))
        .collect()
}

/// The arm's collision shapes and their check against surfaces.
#[derive(Clone)]
pub struct LinkCheck {
    shapes: Arc<Vec<LinkShape>>,
}

impl LinkCheck {
    /// The shapes of `collisions` (a model's, already validated).
    pub fn new(collisions: &[LinkCollision]) -> Self {
        let shapes = collisions
            .iter()
            .filter_map(|c| {
                let (shape, turn, extremes, widen_m) = match c.geometry {
                    Shape::Box { half_extents_m } => {
                        let h = Vec3::from(half_extents_m);
                        let corners = (0..8)
                            .map(|k| {
                                Vec3::from_fn(|i, _| if k >> i & 1 == 1 { h[i] } else { -h[i] })
                            })
                            .collect();
                        (SharedShape::cuboid(h.x, h.y, h.z), None, corners, 0.0)
                    }
                    Shape::Cylinder {
                        radius_m,
                        half_height_m: h,
                    } => {
                        // Parry's cylinder runs along its y: a quarter turn about x puts it on z.
                        let rims = (0..2 * RIM_SAMPLES)
                            .map(|k| {
                                let a = std::f64::consts::TAU * (k % RIM_SAMPLES) as f64
                                    / RIM_SAMPLES as f64;
                                let z = if k < RIM_SAMPLES { -h } else { h };
                                // In parry's axes (the shape frame after the turn): y is the axis.
                                Vec3::new(radius_m * a.cos(), z, radius_m * a.sin())
                            })
                            .collect();
                        (
                            SharedShape::cylinder(h, radius_m),
                            Some(rot_x(std::f64::consts::FRAC_PI_2)),
                            rims,
                            0.0,
                        )
                    }
                    Shape::Capsule {
                        radius_m,
                        half_height_m: h,
                    } => (
                        SharedShape::capsule_z(h, radius_m),
                        None,
                        vec![Vec3::new(0.0, 0.0, -h), Vec3::new(0.0, 0.0, h)],
                        radius_m,
                    ),
                    Shape::Sphere { radius_m } => (
                        SharedShape::ball(radius_m),
                        None,
                        vec![Vec3::zeros()],
                        radius_m,
                    ),
                    // A link is a closed solid: a plane (no URDF geometry) is not checked.
                    Shape::Plane {} => return None,
                    Shape::Mesh(never) => match never {},
                };
                let origin = match turn {
                    Some(r) => c.origin.compose(&Pose::new(r, Vec3::zeros())),
                    None => c.origin,
                };
                Some(LinkShape {
                    name: c.link.clone(),
                    body: c.body,
                    origin,
                    radius_m: shape.compute_local_bounding_sphere().radius,
                    shape,
                    extremes,
                    widen_m,
                    core: core_balls(&c.geometry),
                })
            })
            .collect();
        Self {
            shapes: Arc::new(shapes),
        }
    }

    /// Number of collision shapes.
    pub fn len(&self) -> usize {
        self.shapes.len()
    }

    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty()
    }

    /// The URDF link name of shape `i`.
    pub fn link_name(&self, i: usize) -> &str {
        &self.shapes[i].name
    }

    /// `X_WL`, shape `i`'s parry frame in world for the arm at `poses` (the
    /// root is fixed at the world origin).
    pub fn shape_pose(&self, i: usize, poses: &ChainPoses<6>) -> Pose {
        let s = &self.shapes[i];
        match s.body {
            Some(b) => poses.bodies[b].compose(&s.origin),
            None => s.origin,
        }
    }

    /// Every link inside a surface for the arm at `poses` among `surfaces` at
    /// time `t` (s), written to `hits` (cleared first).
    pub fn check(
        &self,
        poses: &ChainPoses<6>,
        surfaces: &[Box<dyn Surface>],
        t: f64,
        hits: &mut Vec<LinkHit>,
    ) {
        hits.clear();
        let views: Vec<Option<CollisionView>> = surfaces.iter().map(|s| s.collision(t)).collect();
        for (k, link) in self.shapes.iter().enumerate() {
            let x_wl = self.shape_pose(k, poses);
            let g_wl = to_glam_pose(&x_wl);
            let link_aabb = link.shape.compute_aabb(&g_wl);
            for (j, (surface, view)) in surfaces.iter().zip(&views).enumerate() {
                let Some(view) = view else { continue };
                let depth_m = if view.inside {
                    inside_depth(link, &x_wl, surface.as_ref(), t)
                } else {
                    if !view
                        .shape
                        .compute_aabb(&view.x_w_shape)
                        .intersects(&link_aabb)
                    {
                        continue;
                    }
                    if view.shape.as_composite_shape().is_some() {
                        // A mesh's triangles are many: its distance at the centre first.
                        if surface.signed_distance(&x_wl.translation, t).distance_m > link.radius_m
                        {
                            continue;
                        }
                        mesh_depth(link, &x_wl, surface.as_ref(), t)
                    } else {
                        outside_depth(link, &g_wl, view)
                    }
                };
                if let Some(depth_m) = depth_m.filter(|d| *d > 0.0) {
                    hits.push(LinkHit {
                        link: k,
                        surface: j,
                        depth_m,
                    });
                }
            }
        }
    }
}

/// The balls of a shape's inscribed capsule (shape frame: parry's axes, a
/// cylinder along y, a capsule along z) and their radius (m).
fn core_balls(geometry: &Shape<NoMesh>) -> (Vec<Vec3>, f64) {
    // The balls' axis segment inside the shape by their radius r.
    let along = |axis: Vec3, half_m: f64, r: f64| {
        let h = (half_m - r).max(0.0);
        (segment_balls(-axis * h, axis * h, r), r)
    };
    match *geometry {
        Shape::Box { half_extents_m } => {
            // Along the longest side, the smaller other half-side as radius.
            let h = Vec3::from(half_extents_m);
            let i = h.imax();
            let r = (0..3)
                .filter(|&j| j != i)
                .map(|j| h[j])
                .fold(f64::INFINITY, f64::min);
            along(Vec3::ith(i, 1.0), h[i], r)
        }
        Shape::Cylinder {
            radius_m,
            half_height_m,
        } => along(Vec3::y(), half_height_m, radius_m.min(half_height_m)),
        Shape::Capsule {
            radius_m,
            half_height_m,
        } => {
            // A capsule's core is its own segment: its balls fill it exactly.
            (
                segment_balls(
                    Vec3::z() * -half_height_m,
                    Vec3::z() * half_height_m,
                    radius_m,
                ),
                radius_m,
            )
        }
        Shape::Sphere { radius_m } => (vec![Vec3::zeros()], radius_m),
        // Never a link's (see [`LinkCheck::new`]).
        Shape::Plane {} => (Vec::new(), 0.0),
        Shape::Mesh(never) => match never {},
    }
}

/// Depth of a link in a mesh touched from outside: its core balls'
/// deepest (see the module doc).
fn mesh_depth(link: &LinkShape, x_wl: &Pose, surface: &dyn Surface, t: f64) -> Option<f64> {
    let (centres, r) = &link.core;
    centres
        .iter()
        .map(|p| {
            r - surface
                .signed_distance(&x_wl.transform_point(p), t)
                .distance_m
        })
        .max_by(f64::total_cmp)
}

/// Depth of a link in a primitive or a plane touched from outside (see
/// the module doc).
fn outside_depth(
    link: &LinkShape,
    g_wl: &rapier3d_f64::math::Pose,
    view: &CollisionView,
) -> Option<f64> {
    // The surface first: parry 0.31's support-map-against-half-space
    // branch reuses the pose of the second shape in the first's frame
    // unflipped, which is only right with the half-space first.
    match query::contact(&view.x_w_shape, view.shape, g_wl, link.shape.as_ref(), 0.0) {
        Ok(Some(c)) if c.dist < 0.0 => Some(-c.dist),
        _ => None,
    }
}

/// Depth of a link in a surface touched from inside: its extreme points'
/// deepest (see the module doc); `None` when its bounding ball is clear.
fn inside_depth(link: &LinkShape, x_wl: &Pose, surface: &dyn Surface, t: f64) -> Option<f64> {
    if surface.signed_distance(&x_wl.translation, t).distance_m > link.radius_m {
        return None;
    }
    link.extremes
        .iter()
        .map(|p| {
            link.widen_m
                - surface
                    .signed_distance(&x_wl.transform_point(p), t)
                    .distance_m
        })
        .max_by(f64::total_cmp)
}
