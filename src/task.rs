//! The task reference: what the controller is asked to do at time t.
//!
//! A [`Reference`] gives, at each instant, the task frame (the pose of the
//! reference frame in world), its twist, and the force and moment references
//! in that frame. [`StraightPath`] is the paper's wipe (Table 4): the tool
//! origin moves linearly from a start to an end point at constant speed,
//! with a fixed posture, pressing a constant force along the tool axes.
//! [`SurfacePath`] follows a curved surface, its frame turning with the
//! surface normal (issue 10).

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

/// The force reference's ramp factor at `t` (s): linear from 0 at t = 0
/// to 1 at `ramp_s` (s), 1 throughout when `ramp_s` is 0.
fn force_ramp(t: f64, ramp_s: f64) -> f64 {
    if ramp_s > 0.0 {
        (t / ramp_s).clamp(0.0, 1.0)
    } else {
        1.0
    }
}

impl Reference for StraightPath {
    fn at(&self, t: f64) -> TaskTarget {
        let s = (t / self.duration_s).clamp(0.0, 1.0);
        let p = self.start_w + (self.end_w - self.start_w) * s;
        let moving = (0.0..self.duration_s).contains(&t);
        let ramp = force_ramp(t, self.force_ramp_s);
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

/// Where a surface is, as a reference needs it: the nearest surface point
/// (m, world) to a world point `p_w` at time `t` (s), and the outward unit
/// normal there (world axes). Implemented over the physics' surfaces by
/// the scenario, so the task never names a physics type.
pub trait Projection: Send + Sync {
    /// `(closest point (m, world), outward unit normal (world))`.
    fn project(&self, p_w: &Vec3, t: f64) -> (Vec3, Vec3);
}

/// Time step (s) of the central differences that give a [`SurfacePath`]'s
/// twist: 1e-5 s, a tenth of the default physics step; the frame turns by
/// ~1e-6 rad over it on the shipped curves, far above rounding.
const TWIST_STEP_S: f64 = 1e-5;

/// A wipe that follows a surface (issue 10): the polyline `waypoints_w`
/// (m, world) is traversed at constant speed over `duration_s` and then
/// stays at its end; each point is projected onto the surface at that
/// time. The frame R at the projected point has y = the inward surface
/// normal and x = the polyline's tangent (direction of travel) made normal
/// to y, z = x cross y, turned by `rpy_local` (tool axes). The twist is the
/// central difference of that frame over [`TWIST_STEP_S`]. Force and moment
/// references are those of [`StraightPath`].
pub struct SurfacePath {
    /// The followed surface.
    pub surface: Box<dyn Projection>,
    /// Waypoints (m, world; at least 2, consecutive ones distinct).
    pub waypoints_w: Vec<Vec3>,
    /// Duration of the traverse (s, > 0).
    pub duration_s: f64,
    /// Posture offset in the local frame: `R = [x y z] rpy_local`.
    pub rpy_local: Mat3,
    /// Force reference after the ramp (N, tool axes).
    pub force_tool: Vec3,
    /// Moment reference (N m, tool axes).
    pub moment_tool: Vec3,
    /// Ramp time of the force reference (s, >= 0; 0: a step).
    pub force_ramp_s: f64,
}

impl SurfacePath {
    /// The path point (m, world) and unit tangent at time `t` (s).
    fn path_at(&self, t: f64) -> (Vec3, Vec3) {
        let w = &self.waypoints_w;
        let lengths: Vec<f64> = w.windows(2).map(|s| (s[1] - s[0]).norm()).collect();
        let total: f64 = lengths.iter().sum();
        let mut s = total * (t / self.duration_s).clamp(0.0, 1.0);
        for (k, &l) in lengths.iter().enumerate() {
            let last = k + 1 == lengths.len();
            if s <= l || last {
                let d = (w[k + 1] - w[k]) / l;
                return (w[k] + d * s.min(l), d);
            }
            s -= l;
        }
        (w[0], Vec3::x())
    }

    /// `X_WR` at time `t` (s): the projected point and the local frame.
    pub fn frame(&self, t: f64) -> Pose {
        let (p, d) = self.path_at(t);
        let (c, n) = self.surface.project(&p, t);
        let y = -n;
        let x = (d - y * d.dot(&y))
            .try_normalize(1e-12)
            .unwrap_or_else(|| y.cross(&Vec3::z()).normalize());
        let z = x.cross(&y);
        Pose::new(Mat3::from_columns(&[x, y, z]) * self.rpy_local, c)
    }
}

impl Reference for SurfacePath {
    fn at(&self, t: f64) -> TaskTarget {
        let h = TWIST_STEP_S;
        let x = self.frame(t);
        let (before, after) = (self.frame(t - h), self.frame(t + h));
        let ramp = force_ramp(t, self.force_ramp_s);
        TaskTarget {
            pose: x,
            velocity_w: (after.translation - before.translation) / (2.0 * h),
            angular_velocity_w: crate::math::log_so3(
                &(after.rotation * before.rotation.transpose()),
            ) / (2.0 * h),
            force_tool: self.force_tool * ramp,
            moment_tool: self.moment_tool,
        }
    }
}

/// The reference a scenario builds: the straight wipe, or a surface path.
pub enum ScenarioReference {
    /// `task.start_m` to `task.end_m`.
    Straight(StraightPath),
    /// `task.path_m` on `task.surface`.
    Surface(SurfacePath),
}

impl Reference for ScenarioReference {
    fn at(&self, t: f64) -> TaskTarget {
        match self {
            ScenarioReference::Straight(r) => r.at(t),
            ScenarioReference::Surface(r) => r.at(t),
        }
    }
}
