//! Surfaces the pad can touch: the seam between obstacle geometry and the
//! contact law.
//!
//! A [`Surface`] answers one question for a world point at a time t: its
//! signed distance (negative inside), the nearest surface point, the outward
//! normal there and the surface's velocity, valid outside the surface too
//! (in the spirit of Drake's `SignedDistanceToPoint`), so a reference
//! generator or a viewer can ask where a surface is before contact. The
//! contact code ([`super::contact`]) asks only the inside part of it
//! ([`Surface::query`]), so spheres, cylinders, boxes or triangle meshes are
//! further `Surface` implementations (each backed by its parry shape) that
//! need no change there. Surfaces are never inserted into Rapier's collider
//! set: the pad's contact forces come from the paper's penalty law, not from
//! Rapier's contact solver.

use rapier3d_f64::math::Pose as GPose;
use rapier3d_f64::parry::shape::Shape;

use std::sync::Arc;

use super::material::ContactMaterial;
use crate::math::{Pose, Vec3};
use crate::shape::{MeshData, Shape as SurfaceShape};

/// A surface's parry shape where it is at one time, for the check of the
/// arm's links against it ([`super::links`]). Only this crate's surfaces
/// can make one (its fields are the physics module's own, parry types).
pub struct CollisionView<'a> {
    /// The shape (a half-space, a primitive or a triangle mesh).
    pub(crate) shape: &'a dyn Shape,
    /// The shape's frame in world.
    pub(crate) x_w_shape: GPose,
    /// Whether the solid is the shape's complement (`side = "inside"`).
    pub(crate) inside: bool,
}

/// What a surface reports for a point inside it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceContact {
    /// Penetration depth (m), positive inside the surface.
    pub depth_m: f64,
    /// Outward unit normal (world axes): out of the surface, toward the pad.
    pub normal_w: Vec3,
    /// Velocity of the surface material at the point (m/s, world axes).
    pub velocity_w: Vec3,
}

/// Where a point is relative to a surface, inside or out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SignedDistance {
    /// Signed distance from the surface (m): positive outside, negative inside.
    pub distance_m: f64,
    /// The nearest point on the surface (m, world).
    pub closest_w: Vec3,
    /// Outward unit normal at the nearest point (world axes).
    pub normal_w: Vec3,
    /// Velocity of the surface material at the nearest point (m/s, world axes).
    pub velocity_w: Vec3,
}

impl SignedDistance {
    /// The contact this answer implies: `None` outside or exactly on the
    /// surface (depth <= 0).
    pub fn contact(&self) -> Option<SurfaceContact> {
        let depth_m = -self.distance_m;
        (depth_m > 0.0).then_some(SurfaceContact {
            depth_m,
            normal_w: self.normal_w,
            velocity_w: self.velocity_w,
        })
    }
}

/// What a surface keeps of one pad point's last query to start the next
/// one from: for a mesh, the triangle it found (the pad moves little in a
/// step). It only speeds a query up, never changes its answer. The default
/// remembers nothing.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct QueryHint(pub Option<u32>);

/// A body the pad can press against.
///
/// Implementations must be cheap: the world queries every pad point every
/// physics step.
pub trait Surface: Send + Sync {
    /// A short name for messages and viewers (`wall`).
    fn name(&self) -> &str;

    /// The signed distance of world point `p_w` (m) at time `t` (s).
    fn signed_distance(&self, p_w: &Vec3, t: f64) -> SignedDistance;

    /// The contact at world point `p_w` (m) at time `t` (s): `None` when the
    /// point is outside the surface or exactly on it (depth <= 0).
    fn query(&self, p_w: &Vec3, t: f64) -> Option<SurfaceContact> {
        self.signed_distance(p_w, t).contact()
    }

    /// [`Surface::query`] for many points at one time; implementations may
    /// override it to share per-time work (for example a wall's motion).
    ///
    /// `hints[k]` is what the last call left for point `k` (the default at
    /// first); an implementation may start point `k`'s search from it and
    /// leave there what the next call should start from, but the answers
    /// must be exactly those of default hints. The default ignores them.
    fn query_many(
        &self,
        points_w: &[Vec3],
        t: f64,
        hints: &mut [QueryHint],
        out: &mut [Option<SurfaceContact>],
    ) {
        let _ = hints;
        for (p, o) in points_w.iter().zip(out.iter_mut()) {
            *o = self.query(p, t);
        }
    }

    /// Whether a point within `radius_m` (m) of `center_w` (m, world) can be
    /// inside the surface at time `t` (s): `false` only when none can, so
    /// the pad can skip a far surface with one test. The default (always
    /// `true`) suits unbounded surfaces such as the wall.
    fn may_touch_ball(&self, center_w: &Vec3, radius_m: f64, t: f64) -> bool {
        let _ = (center_w, radius_m, t);
        true
    }

    /// `X_WS`, the surface's own frame in world at time `t` (s): where a
    /// viewer draws it (for a plane: origin on the surface, +z the outward
    /// normal).
    fn pose(&self, t: f64) -> Pose;

    /// The pad-surface material.
    fn material(&self) -> &ContactMaterial;

    /// The surface's parry shape at time `t` (s), for the check of the
    /// arm's links against it; `None` (the default): links are not checked
    /// against this surface.
    fn collision(&self, _t: f64) -> Option<CollisionView<'_>> {
        None
    }

    /// The solid in the surface's frame S ([`Surface::pose`]), as the
    /// physics queries it, for a viewer to draw; `None` (the default): a
    /// shape the crate has no name for, which viewers leave out.
    fn shape(&self) -> Option<SurfaceShape<MeshData>> {
        None
    }
}

/// A shared surface is the surface: a scenario builds each surface once
/// and every run queries the same one.
impl<S: Surface + ?Sized> Surface for Arc<S> {
    fn name(&self) -> &str {
        (**self).name()
    }

    fn signed_distance(&self, p_w: &Vec3, t: f64) -> SignedDistance {
        (**self).signed_distance(p_w, t)
    }

    fn query(&self, p_w: &Vec3, t: f64) -> Option<SurfaceContact> {
        (**self).query(p_w, t)
    }

    fn query_many(
        &self,
        points_w: &[Vec3],
        t: f64,
        hints: &mut [QueryHint],
        out: &mut [Option<SurfaceContact>],
    ) {
        (**self).query_many(points_w, t, hints, out)
    }

    fn may_touch_ball(&self, center_w: &Vec3, radius_m: f64, t: f64) -> bool {
        (**self).may_touch_ball(center_w, radius_m, t)
    }

    fn pose(&self, t: f64) -> Pose {
        (**self).pose(t)
    }

    fn material(&self) -> &ContactMaterial {
        (**self).material()
    }

    fn collision(&self, t: f64) -> Option<CollisionView<'_>> {
        (**self).collision(t)
    }

    fn shape(&self) -> Option<SurfaceShape<MeshData>> {
        (**self).shape()
    }
}
