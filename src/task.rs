//! The task reference: what the controller is asked to do at time t.
//!
//! A [`Reference`] gives, at each instant, the task frame (the pose of the
//! reference frame in world), its twist, and the force and moment references
//! in that frame. [`StraightPath`] is the paper's wipe (Table 4): the tool
//! origin moves along a straight line from a start to an end point at
//! constant speed (after an optional smooth speed ramp, [`path_progress`]), with a fixed
//! posture, pressing a constant force along the tool axes.
//! [`SurfacePath`] follows a curved surface, its frame turning with the
//! surface normal.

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
/// to `end_w` (m, world) over `duration_s` at constant speed (after the
/// velocity ramp `ramp_s`, [`path_progress`]) and then stays;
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
    /// Ramp time of the path's speed (s, in [0, `duration_s`]; 0: the
    /// paper's velocity step at t = 0), [`path_progress`].
    pub ramp_s: f64,
}

/// The path's progress at `t` (s): the fraction of the path covered, in
/// [0, 1], and its rate (1/s). The speed ramps up from 0 over `ramp_s`
/// (s, >= 0; a wipe shorter than its ramp ramps over its whole duration) as
/// a raised cosine, `rate = cruise (1 - cos(pi t / ramp_s)) / 2`, so the
/// acceleration is continuous at both ends of the ramp (no jerk impulse),
/// then stays at the cruise rate `1 / (duration_s - ramp_s / 2)`: the ramp
/// covers half the distance a cruise would, so the path still ends at
/// `duration_s`. `ramp_s` = 0 is the paper's constant speed from t = 0 (a
/// velocity step). Before 0 and after `duration_s` the path is at rest.
pub fn path_progress(t: f64, duration_s: f64, ramp_s: f64) -> (f64, f64) {
    let ramp_s = ramp_s.min(duration_s);
    if t < 0.0 {
        return (0.0, 0.0);
    }
    if t >= duration_s {
        return (1.0, 0.0);
    }
    let cruise = 1.0 / (duration_s - ramp_s / 2.0);
    if t < ramp_s {
        let phase = std::f64::consts::PI * t / ramp_s;
        (
            cruise * (t - ramp_s * phase.sin() / std::f64::consts::PI) / 2.0,
            cruise * (1.0 - phase.cos()) / 2.0,
        )
    } else {
        ((cruise * (t - ramp_s / 2.0)).min(1.0), cruise)
    }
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
        let (s, rate) = path_progress(t, self.duration_s, self.ramp_s);
        let p = self.start_w + (self.end_w - self.start_w) * s;
        let ramp = force_ramp(t, self.force_ramp_s);
        TaskTarget {
            pose: Pose::new(self.rotation, p),
            velocity_w: (self.end_w - self.start_w) * rate,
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

/// A wipe that follows a surface: the polyline `waypoints_w`
/// (m, world) is traversed over `duration_s` at constant speed after the
/// velocity ramp `ramp_s` ([`path_progress`]) and then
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
    /// Ramp time of the path's speed (s; [`StraightPath::ramp_s`]).
    pub ramp_s: f64,
}

impl SurfacePath {
    /// The path point (m, world) and unit tangent at time `t` (s).
    fn path_at(&self, t: f64) -> (Vec3, Vec3) {
        let w = &self.waypoints_w;
        let lengths: Vec<f64> = w.windows(2).map(|s| (s[1] - s[0]).norm()).collect();
        let total: f64 = lengths.iter().sum();
        let mut s = total * path_progress(t, self.duration_s, self.ramp_s).0;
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

#[cfg(test)]
mod tests {
    use super::path_progress;

    /// Tolerance of the integrated progress against the closed form: the
    /// trapezoid rule's error on the smooth rate, h^2 / 12 x the rate's
    /// curvature (pi^2 / ramp^2 x cruise / 2) x the ramp, is below 1e-9.
    const PROGRESS_TOL: f64 = 1e-6;
    /// Probe interval at the ramp's ends, as a fraction of the ramp.
    const END_PROBE: f64 = 1e-6;
    /// The speed's slope over that interval at the ramp's ends, as a
    /// fraction of a linear ramp's slope cruise / ramp: the raised cosine's
    /// is pi^2 / 4 x END_PROBE (2.5e-6); a linear ramp's is 1.
    const END_SLOPE_TOL: f64 = 1e-4;

    #[test]
    fn progress_is_the_integral_of_its_rate_and_ends_on_time() {
        for ramp in [0.0, 0.1, 0.4, 0.8] {
            let (d, n) = (0.8, 80_000);
            let h = d / n as f64;
            let mut integral = 0.0;
            for k in 0..n {
                let (t0, t1) = (k as f64 * h, (k + 1) as f64 * h);
                // Rates just inside the step, so the end's jump to rest is not sampled.
                let r0 = path_progress(t0, d, ramp).1;
                let r1 = path_progress(t1.min(d - 1e-12), d, ramp).1;
                integral += 0.5 * (r0 + r1) * h;
                let u = path_progress(t1.min(d - 1e-12), d, ramp).0;
                assert!((u - integral).abs() < PROGRESS_TOL, "ramp {ramp}: t {t1}");
            }
            assert_eq!(path_progress(d, d, ramp), (1.0, 0.0));
            assert_eq!(path_progress(0.0, d, ramp).0, 0.0);
            // The ramp starts from rest; the step (ramp 0) at cruise 1/d.
            let start_rate = path_progress(0.0, d, ramp).1;
            if ramp > 0.0 {
                assert_eq!(start_rate, 0.0);
                // Continuous acceleration: the speed leaves rest and reaches
                // cruise with zero slope.
                let cruise = 1.0 / (d - ramp / 2.0);
                let dt = END_PROBE * ramp;
                let start_slope = (path_progress(dt, d, ramp).1 - start_rate) / dt;
                let end_t = ramp.min(d - 1e-12);
                let end_slope =
                    (path_progress(end_t, d, ramp).1 - path_progress(end_t - dt, d, ramp).1) / dt;
                for slope in [start_slope, end_slope] {
                    assert!(
                        slope.abs() < END_SLOPE_TOL * cruise / ramp,
                        "ramp {ramp}: {slope}"
                    );
                }
            } else {
                assert_eq!(start_rate, 1.0 / d);
            }
        }
    }
}
