//! The task reference: what the controller is asked to do at time t.
//!
//! A [`Reference`] gives, at each instant, the task frame (the pose of the
//! reference frame in world), its twist, and the force and moment references
//! in that frame. [`StraightPath`] is the paper's wipe (Table 4): the tool
//! origin moves linearly from a start to an end point at constant speed,
//! with a fixed posture, pressing a constant force along the tool axes.

use crate::math::{Mat3, Pose, Vec3};

/// The task's targets at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskTarget {
    /// `X_WR` wanted: tool position (m, world) and posture (the task frame).
    pub pose: Pose,
    /// Linear velocity of the task frame's origin (m/s, world axes).
    pub velocity_w: Vec3,
    /// Angular velocity of the task frame (rad/s, world axes).
    pub angular_velocity_w: Vec3,
    /// Force reference (N, tool axes): the force the pad should exert.
    pub force_tool: Vec3,
    /// Moment reference about the tool origin (N m, tool axes).
    pub moment_tool: Vec3,
}

/// A task reference: the targets as a function of time.
pub trait Reference: Send + Sync {
    /// The targets at time `t` (s).
    fn at(&self, t: f64) -> TaskTarget;
}

/// The paper's straight wipe (Table 4): the tool origin moves from `start_w`
/// to `end_w` (m, world) over `duration_s` at constant speed and then stays;
/// the posture is `rotation` (tool axes in world) throughout; the force
/// reference `force_tool` (N, tool axes) ramps linearly from 0 over
/// `force_ramp_s` (a step at t = 0 when 0); the moment reference
/// `moment_tool` (N m, tool axes) is constant.
#[derive(Debug, Clone, PartialEq)]
pub struct StraightPath {
    /// Path start (m, world).
    pub start_w: Vec3,
    /// Path end (m, world).
    pub end_w: Vec3,
    /// Duration of the wipe (s, > 0).
    pub duration_s: f64,
    /// Reference posture `R_WR` (tool axes in world).
    pub rotation: Mat3,
    /// Force reference after the ramp (N, tool axes).
    pub force_tool: Vec3,
    /// Moment reference (N m, tool axes).
    pub moment_tool: Vec3,
    /// Ramp time of the force reference (s, >= 0; 0: a step).
    pub force_ramp_s: f64,
}

impl Reference for StraightPath {
    fn at(&self, t: f64) -> TaskTarget {
        let s = (t / self.duration_s).clamp(0.0, 1.0);
        let p = self.start_w + (self.end_w - self.start_w) * s;
        let moving = (0.0..self.duration_s).contains(&t);
        let ramp = if self.force_ramp_s > 0.0 {
            (t / self.force_ramp_s).clamp(0.0, 1.0)
        } else {
            1.0
        };
        TaskTarget {
            pose: Pose::new(self.rotation, p),
            velocity_w: if moving {
                (self.end_w - self.start_w) / self.duration_s
            } else {
                Vec3::zeros()
            },
            angular_velocity_w: Vec3::zeros(),
            force_tool: self.force_tool * ramp,
            moment_tool: self.moment_tool,
        }
    }
}
