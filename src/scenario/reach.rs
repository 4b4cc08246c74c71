//! Before a run: the start configuration and rates, and the check that the
//! arm reaches its reference along the whole run and the wall from the start.

use super::{Geometry, ScenarioFile, StartMode};
use crate::ik::{self, IkOptions};
use crate::math::{Pose, Vec3};
use crate::model::{Arm, JointVec};
use crate::params::ParamError;
use crate::physics::{Wall, WallParams};
use crate::task::Reference;

/// Samples of the path checked with IK before a run.
const PATH_CHECK_SAMPLES: usize = 81;

/// The joint rates at t = 0 (rad/s): on a pressed start against a `[wall]`
/// that moves, those that give the tool the wall's velocity at t = 0 and no
/// rotation (the wall translates), so the pad presses it at rest relative to
/// it, as a steady contact would; otherwise zero. The paper's vibrating-wall
/// figure (Section 6.3) has no start spike, which a pad at rest in the world
/// against a wall moving at full speed would give (the contact damper alone:
/// C_w |v_w|, about 94 N at 0.31 m/s and 300 N s/m).
pub(super) fn start_rates(
    file: &ScenarioFile,
    arm: &Arm,
    wall: Option<&WallParams>,
    q0: &JointVec<6>,
) -> Result<JointVec<6>, ParamError> {
    let Some(wall) = wall.filter(|_| file.task.start == StartMode::Pressed) else {
        return Ok(JointVec::zeros());
    };
    let v_wall = Wall::new(wall)?.velocity_w(0.0);
    if v_wall == Vec3::zeros() {
        return Ok(JointVec::zeros());
    }
    let mut twist = JointVec::<6>::zeros();
    twist.fixed_rows_mut::<3>(0).copy_from(&v_wall);
    crate::kinematics::tool_jacobian(arm, q0)
        .lu()
        .solve(&twist)
        .ok_or_else(|| {
            ParamError::new(
                "task.start",
                "\"pressed\"",
                "a start configuration away from a singularity: the tool cannot move with the moving wall there",
            )
        })
}

/// IK of the reference's pose along the whole run, warm-started along it,
/// and of the wall's surface from the start; returns the start
/// configuration q0 (rad).
pub(super) fn check_reachable(
    file: &ScenarioFile,
    arm: &Arm,
    g: &Geometry,
    reference: &dyn Reference,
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
    let start_pose = reference.at(0.0).pose;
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
    let Some(w) = &file.wall else {
        return Ok(q0);
    };
    let contact_point = g.start - g.tilt * g.normal * w.offset_m;
    ik::solve(
        arm,
        &Pose::new(g.task_rotation, contact_point),
        &q0,
        method,
        &options,
    )
    .map_err(|e| {
        ParamError::new(
            "wall.offset_m",
            w.offset_m,
            format!("within reach: the pad never reaches the wall: {e}"),
        )
    })?;
    Ok(q0)
}
