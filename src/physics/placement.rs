//! Where a closed surface is and how it moves: its rest pose, the side the
//! pad touches, and its motion along a direction. Shared by the parry-backed
//! primitives ([`super::primitive`]) and triangle meshes ([`super::mesh`]),
//! which only answer the distance in their own frame.

use super::bounds;
use super::primitive::Side;
use super::surface::SignedDistance;
use super::wall::WallMotion;
use crate::math::{Pose, Vec3};
use crate::params::{ParamError, check_vector};

/// A surface's placement: `X_WS` at rest, the side, the motion.
#[derive(Debug, Clone)]
pub struct Placement {
    /// `X_WS` at rest (t = 0).
    pose0: Pose,
    side: Side,
    motion: WallMotion,
    /// Unit direction of the motion (world axes; zero when static).
    direction_w: Vec3,
}

impl Placement {
    /// A surface with frame `X_WS = pose0` at rest, moving by `motion` along
    /// `direction_w` (world; normalised, must not be zero when the motion is
    /// not static), touched from `side`. Its position and motion are
    /// bounded ([`super::bounds`]). Keys in errors are relative to the
    /// surface's table.
    pub fn new(
        pose0: Pose,
        side: Side,
        motion: WallMotion,
        direction_w: [f64; 3],
    ) -> Result<Self, ParamError> {
        bounds::check_position("position_m", pose0.translation.into())?;
        motion.check()?;
        let direction_w = if motion.amplitude_m == 0.0 {
            Vec3::zeros()
        } else {
            check_vector("motion.direction", direction_w, true)?.normalize()
        };
        Ok(Self {
            pose0,
            side,
            motion,
            direction_w,
        })
    }

    /// `X_WS` at time `t` (s).
    pub fn pose(&self, t: f64) -> Pose {
        Pose::new(
            self.pose0.rotation,
            self.pose0.translation + self.direction_w * self.motion.displacement_m(t),
        )
    }

    /// The signed distance of world point `p_w` at time `t` (s), given the
    /// solid's own answer in frame S: `solid(p_s) = (distance (m), outward
    /// unit normal (S axes))` before the side is applied. With
    /// `side = inside` distance and normal flip.
    pub fn signed_distance(
        &self,
        p_w: &Vec3,
        t: f64,
        solid: impl Fn(&Vec3) -> (f64, Vec3),
    ) -> SignedDistance {
        let x_ws = self.pose(t);
        let p_s = x_ws.rotation.transpose() * (p_w - x_ws.translation);
        let (mut distance_m, mut n_s) = solid(&p_s);
        if self.side == Side::Inside {
            distance_m = -distance_m;
            n_s = -n_s;
        }
        let normal_w = x_ws.rotation * n_s;
        SignedDistance {
            distance_m,
            closest_w: p_w - normal_w * distance_m,
            normal_w,
            velocity_w: self.velocity_w(t),
        }
    }

    /// The surface velocity (m/s, world), the same at every point.
    pub fn velocity_w(&self, t: f64) -> Vec3 {
        self.direction_w * self.motion.rate_m_per_s(t)
    }

    /// The side the pad touches.
    pub fn side(&self) -> Side {
        self.side
    }

    /// [`Surface::may_touch_ball`](super::Surface::may_touch_ball) for a
    /// solid inside the box `aabb_s` (min, max corners, m, frame S): `false`
    /// when the ball of `radius_m` (m) about `center_w` (m, world) misses
    /// the box at its pose at `t` (s). A cavity (`side = inside`) is
    /// unbounded: always `true`.
    pub fn ball_may_touch(
        &self,
        aabb_s: &(Vec3, Vec3),
        center_w: &Vec3,
        radius_m: f64,
        t: f64,
    ) -> bool {
        if self.side == Side::Inside {
            return true;
        }
        let x_ws = self.pose(t);
        let c_s = x_ws.rotation.transpose() * (center_w - x_ws.translation);
        box_distance(aabb_s, &c_s) <= radius_m
    }
}

/// Distance (m) of `p` from the box `aabb` (min, max corners, m, the same
/// frame), 0 inside it.
pub(crate) fn box_distance(aabb: &(Vec3, Vec3), p: &Vec3) -> f64 {
    let (lo, hi) = aabb;
    Vec3::from_fn(|i, _| (lo[i] - p[i]).max(p[i] - hi[i]).max(0.0)).norm()
}
