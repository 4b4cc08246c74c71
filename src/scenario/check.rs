//! Check: every number of the file within its range, the task's surface
//! and path, and before a run the start configuration and rates and the
//! check that the arm reaches its reference along the whole run and the
//! wall from the start.

use super::ScenarioFile;
use super::file::TaskParams;
use super::place::Geometry;
use super::surfaces::{self, BuiltSurface};
use crate::control::impedance::{ImpedanceParams, ScheduleParams};
use crate::ik::{self, IkOptions};
use crate::math::{Pose, Vec3};
use crate::model::{Arm, JointVec};
use crate::params::{ParamError, check_all_finite, check_nonneg, check_positive, check_vector};
use crate::physics::bounds;
use crate::task::Reference;

/// Smallest physics step (s): below it a run's step count explodes and
/// Rapier's solver works at rounding level.
pub const MIN_DT_S: f64 = 1e-7;
/// Largest physics step (s): the contact law (1e5 N/m on a ~1 kg pad link,
/// ~50 Hz) and the joint servo need steps well below 10 ms.
pub const MAX_DT_S: f64 = 1e-2;
/// Most physics steps a run may ask for (`task.duration_s / physics.dt`):
/// 1e8 steps are about 3 h of simulation at ~10 kHz; the ratio must be finite.
pub const MAX_STEPS: f64 = 1e8;
/// Fewest control periods a run may last: a run of fewer updates has no
/// controlled motion to judge (one or none at all).
pub const MIN_CONTROL_PERIODS: f64 = 10.0;
/// Largest wall tilt (deg): beyond a right angle the wall faces away.
pub const MAX_TILT_DEG: f64 = 90.0;

/// Checks every number of `file` outside the placement of the wall
/// ([`super::place`] checks those).
pub(super) fn check_numbers(file: &ScenarioFile) -> Result<(), ParamError> {
    let t = &file.task;
    check_positive("task.duration_s", t.duration_s)?;
    check_nonneg("task.force_ramp_s", t.force_ramp_s)?;
    check_nonneg("task.ramp_s", t.ramp_s)?;
    bounds::check_position("task.start_m", t.start_m)?;
    bounds::check_position("task.end_m", t.end_m)?;
    check_vector("task.force_n", t.force_n, false)?;
    for (i, &f) in t.force_n.iter().enumerate() {
        if t.force_axes[i] && f < 0.0 {
            return Err(ParamError::new(
                format!("task.force_n[{i}]"),
                f,
                ">= 0 on a force-controlled axis (the force the pad presses on the surface with; < 0 would pull away from it)",
            ));
        }
    }
    check_vector("task.moment_n_m", t.moment_n_m, false)?;
    check_all_finite("task.start_seed_rad", &t.start_seed_rad)?;
    let dt = check_positive("physics.dt", file.physics.dt)?;
    if !(MIN_DT_S..=MAX_DT_S).contains(&dt) {
        return Err(ParamError::new(
            "physics.dt",
            format!("{dt:?}"),
            format!("between {MIN_DT_S:e} and {MAX_DT_S:e} s"),
        ));
    }
    let steps = t.duration_s / dt;
    if !(steps.is_finite() && steps <= MAX_STEPS) {
        return Err(ParamError::new(
            "task.duration_s",
            format!("{:?}", t.duration_s),
            format!("at most {MAX_STEPS:e} steps of physics.dt = {dt} s (here {steps:e})"),
        ));
    }
    check_positive("controller.control_dt_s", file.controller.control_dt_s)?;
    let ratio = file.controller.control_dt_s / file.physics.dt;
    if ratio.round() < 1.0 || (ratio - ratio.round()).abs() > 1e-6 {
        return Err(ParamError::new(
            "controller.control_dt_s",
            file.controller.control_dt_s,
            "a whole multiple of physics.dt",
        ));
    }
    let shortest = MIN_CONTROL_PERIODS * file.controller.control_dt_s;
    if t.duration_s < shortest {
        return Err(ParamError::new(
            "task.duration_s",
            format!("{:e}", t.duration_s),
            format!(
                "at least {MIN_CONTROL_PERIODS} control periods ({MIN_CONTROL_PERIODS} x controller.control_dt_s = {shortest} s)"
            ),
        ));
    }
    check_nonneg("metrics.transient_s", file.metrics.transient_s)?;
    for (i, &w) in file.metrics.late_window_s.iter().enumerate() {
        check_nonneg(&format!("metrics.late_window_s[{i}]"), w)?;
    }
    if file.metrics.late_window_s[0] > file.metrics.late_window_s[1] {
        return Err(ParamError::new(
            "metrics.late_window_s",
            format!("{:?}", file.metrics.late_window_s),
            "a window whose start is not after its end",
        ));
    }
    file.controller.validate()?;
    file.impedance.validate()?;
    check_impedance_range(&file.impedance)?;
    file.physics.validate()?;
    file.contact.validate()?;
    file.health.validate()?;
    Ok(())
}

/// The dynamic impedance's K, C and M at the floor `s = s_floor` (where
/// they are smallest) must be finite and > 0: `K = design_gain s_floor`,
/// `M = K / omega_n^2`, `C = 2 zeta K / omega_n`.
fn check_impedance_range(imp: &ImpedanceParams) -> Result<(), ParamError> {
    if let Some(&ScheduleParams {
        design_gain,
        zeta,
        omega_n,
        s_floor,
        ..
    }) = imp.schedule()
    {
        let k = design_gain * s_floor;
        let m = k / (omega_n * omega_n);
        let c = 2.0 * zeta * k / omega_n;
        let ok = |v: f64| v.is_finite() && v > 0.0;
        let bad = if !ok(k) {
            Some((
                "impedance.design_gain",
                design_gain,
                format!("K = design_gain * s_floor = {k:e}"),
            ))
        } else if !ok(m) {
            Some((
                "impedance.omega_n",
                omega_n,
                format!("M = K / omega_n^2 = {m:e}"),
            ))
        } else if !ok(c) {
            Some((
                "impedance.zeta",
                zeta,
                format!("C = 2 zeta K / omega_n = {c:e}"),
            ))
        } else {
            None
        };
        if let Some((key, value, what)) = bad {
            return Err(ParamError::new(
                key,
                format!("{value:?}"),
                format!(
                    "such that K, C and M are finite and > 0 at s = s_floor = {s_floor:?} (here {what})"
                ),
            ));
        }
    }
    Ok(())
}

/// `task.surface` names a surface and `task.path_m` has at least two
/// distinct consecutive finite waypoints, or neither is given.
pub(super) fn check_task_surface(t: &TaskParams, built: &[BuiltSurface]) -> Result<(), ParamError> {
    let Some(name) = &t.surface else {
        if !t.path_m.is_empty() {
            return Err(ParamError::new(
                "task.path_m",
                format!("{:?}", t.path_m),
                "omitted without task.surface (the straight wipe uses start_m and end_m)",
            ));
        }
        return Ok(());
    };
    if surfaces::find(built, name).is_none() {
        let names: Vec<&str> = built.iter().map(|s| s.surface().name()).collect();
        return Err(ParamError::new(
            "task.surface",
            format!("{name:?}"),
            format!("the name of a surface (here: {})", names.join(", ")),
        ));
    }
    if t.path_m.len() < 2 {
        return Err(ParamError::new(
            "task.path_m",
            format!("{:?}", t.path_m),
            "at least two waypoints with task.surface",
        ));
    }
    for (i, p) in t.path_m.iter().enumerate() {
        let p = Vec3::from(bounds::check_position(&format!("task.path_m[{i}]"), *p)?);
        if i > 0 && (p - Vec3::from(t.path_m[i - 1])).norm() < 1e-9 {
            return Err(ParamError::new(
                format!("task.path_m[{i}]"),
                format!("{:?}", t.path_m[i]),
                "distinct from the waypoint before it",
            ));
        }
    }
    Ok(())
}

/// Samples of the path checked with IK before a run.
const PATH_CHECK_SAMPLES: usize = 81;

/// The joint rates at t = 0 (rad/s): on a pressed start against a surface
/// that moves (`pressed`, [`super::place::pressed`]), those that give the
/// tool the surface's velocity at the start point `p0_w` (m, world) at
/// t = 0 and no rotation (a surface translates), so the pad presses it at
/// rest relative to it, as a steady contact would; otherwise zero. The
/// paper's vibrating-wall figure (Section 6.3) has no start spike, which a
/// pad at rest in the world against a wall moving at full speed would give
/// (the contact damper alone: C_w |v_w|, about 94 N at 0.31 m/s and 300 N s/m).
pub(super) fn start_rates(
    arm: &Arm,
    pressed: Option<&BuiltSurface>,
    p0_w: &Vec3,
    q0: &JointVec<6>,
) -> Result<JointVec<6>, ParamError> {
    let Some(surface) = pressed else {
        return Ok(JointVec::zeros());
    };
    let v_surface = surface.surface().signed_distance(p0_w, 0.0).velocity_w;
    if v_surface == Vec3::zeros() {
        return Ok(JointVec::zeros());
    }
    let mut twist = JointVec::<6>::zeros();
    twist.fixed_rows_mut::<3>(0).copy_from(&v_surface);
    crate::kinematics::tool_jacobian(arm, q0)
        .lu()
        .solve(&twist)
        .ok_or_else(|| {
            ParamError::new(
                "task.start",
                "\"pressed\"",
                "a start configuration away from a singularity: the tool cannot move with the moving surface there",
            )
        })
}

/// IK of the reference's pose along the whole run, warm-started along it,
/// and of the plane placed through the start (the `[wall]`) from the start;
/// returns the start configuration q0 (rad), the start pose moved by
/// `start_shift` (m, world; a pressed start against a surface placed as
/// written, `place::press_into`).
pub(super) fn check_reachable(
    file: &ScenarioFile,
    arm: &Arm,
    g: &Geometry,
    reference: &dyn Reference,
    start_shift: &Vec3,
) -> Result<JointVec<6>, ParamError> {
    let t = &file.task;
    let method = file.controller.ik_method;
    let options = IkOptions::default();
    // The key the user wrote with its value as written; the pose that
    // fails (a point on the way) goes in the message.
    let unreachable =
        |(key, value): &(&str, String), time: f64, p: &Vec3, e: &dyn std::fmt::Display| {
            ParamError::new(
                *key,
                value,
                format!(
                    "reachable: the tool pose at t = {time} s, at {:?} m, is unreachable: {e}",
                    [p.x, p.y, p.z]
                ),
            )
        };
    let (start_key, path_key) = if t.surface.is_some() {
        let path = ("task.path_m", format!("{:?}", t.path_m));
        (path.clone(), path)
    } else {
        (
            ("task.start_m", format!("{:?}", t.start_m)),
            ("task.end_m", format!("{:?}", t.end_m)),
        )
    };
    let seed = JointVec::<6>::from(t.start_seed_rad);
    let mut start_pose = reference.at(0.0).pose;
    start_pose.translation += start_shift;
    let q0 = ik::solve(arm, &start_pose, &seed, method, &options)
        .map_err(|e| unreachable(&start_key, 0.0, &start_pose.translation, &e))?
        .q;
    let mut q = q0;
    for k in 1..PATH_CHECK_SAMPLES {
        let time = t.duration_s * k as f64 / (PATH_CHECK_SAMPLES - 1) as f64;
        let pose = reference.at(time).pose;
        q = ik::solve(arm, &pose, &q, method, &options)
            .map_err(|e| unreachable(&path_key, time, &pose.translation, &e))?
            .q;
    }
    // The wall's surface must be within reach of the pad from the start.
    let Some(plane) = &g.start_plane else {
        return Ok(q0);
    };
    ik::solve(
        arm,
        &Pose::new(g.task_rotation, plane.reach_w),
        &q0,
        method,
        &options,
    )
    .map_err(|e| {
        ParamError::new(
            "wall.offset_m",
            plane.offset_m,
            format!("within reach: the pad never reaches the wall: {e}"),
        )
    })?;
    Ok(q0)
}
