//! Place: the wall through the path's start (tilted about an axis through
//! it, shifted so the pad's deepest point touches, or presses, at t = 0)
//! and the task frame `R_ref`, the flush posture turned by
//! `task.rpy_ref_deg` (see [`super`] for the geometry of the task).

use super::check::MAX_TILT_DEG;
use super::surfaces::{self, BuiltSurface};
use super::{ScenarioFile, StartMode};
use crate::math::{Mat3, Pose, Vec3, exp_so3, rpy_to_rot};
use crate::params::{ParamError, check_nonneg, check_positive, check_vector};
use crate::physics::{ContactMaterial, Pad, Wall, WallParams, bounds, pad_points_tool};

/// The scenario's geometry once its numbers are checked.
pub(super) struct Geometry {
    /// The path's start (m, world).
    pub start: Vec3,
    /// The wall as the physics builds it, if the scenario has one.
    pub wall: Option<WallParams>,
    /// The wall's tilt rotation.
    pub tilt: Mat3,
    /// The untilted outward normal (unit).
    pub normal: Vec3,
    /// The task frame `R_ref`: the flush posture (tool axes in world).
    pub task_rotation: Mat3,
}

/// Places the wall and the task frame of `file`, whose other numbers are
/// checked ([`super::check::check_numbers`]).
pub(super) fn place(file: &ScenarioFile) -> Result<Geometry, ParamError> {
    let t = &file.task;
    let start = Vec3::from(t.start_m);
    // The wall through the path's start, tilted about an axis through it
    // (without `[wall]`, its default fixes the flush posture only).
    let w = &file.wall.clone().unwrap_or_default();
    check_nonneg("wall.offset_m", w.offset_m)?;
    bounds::check_offset("wall.offset_m", w.offset_m)?;
    w.motion.check().map_err(|e| e.under("wall"))?;
    let normal = check_vector("wall.normal", w.normal, true)?.normalize();
    let tilt_axis = check_vector("wall.tilt_axis", w.tilt_axis, false)?;
    if !(w.tilt_deg.is_finite() && w.tilt_deg.abs() <= MAX_TILT_DEG) {
        return Err(ParamError::new(
            "wall.tilt_deg",
            w.tilt_deg,
            format!("finite, between -{MAX_TILT_DEG} and {MAX_TILT_DEG} deg"),
        ));
    }
    if w.tilt_deg != 0.0 && tilt_axis.norm() < 1e-9 {
        return Err(ParamError::new(
            "wall.tilt_axis",
            format!("{:?}", w.tilt_axis),
            "non-zero when the wall is tilted",
        ));
    }
    let tilt_rad = w.tilt_deg.to_radians();
    let tilt = if tilt_rad == 0.0 {
        Mat3::identity()
    } else {
        exp_so3(&(tilt_axis.normalize() * tilt_rad))
    };
    check_vector("task.rpy_ref_deg", t.rpy_ref_deg, false)?;
    // The reference posture: the untilted flush posture (tool +y = -normal,
    // tool x = world x projected) turned by rpy_ref_deg; never by the tilt.
    let y_t = -normal;
    let x_t = (Vec3::x() - y_t * y_t.x)
        .try_normalize(1e-9)
        .unwrap_or_else(|| Vec3::z().cross(&y_t).normalize());
    let flush = Mat3::from_columns(&[x_t, y_t, x_t.cross(&y_t)]);
    let rpy = Vec3::from(t.rpy_ref_deg).map(f64::to_radians);
    let task_rotation = if t.rpy_ref_follows_wall {
        tilt * rpy_to_rot(&rpy) * flush
    } else {
        rpy_to_rot(&rpy) * flush
    };
    // Edge-first: shift the tilted surface outward along its normal until the
    // deepest pad corner in the reference posture at the start just touches.
    let n_tilted = tilt * normal;
    let depth = pad_points_tool()
        .iter()
        .map(|c| -(task_rotation * c).dot(&n_tilted))
        .fold(0.0_f64, f64::max);
    let stiffness = check_positive("wall.stiffness_n_per_m", w.stiffness_n_per_m)?;
    // Without a [wall] the pressed start moves the tool instead
    // ([`press_into`]); the default wall only fixes the flush posture.
    let press = match t.start {
        StartMode::Pressed if file.wall.is_some() => {
            let material = ContactMaterial {
                stiffness_n_per_m: stiffness,
                damping_n_s_per_m: w.damping_n_s_per_m,
                friction: w.friction,
            };
            press_depth(&task_rotation, &n_tilted, &material, t.force_n[1])
        }
        _ => 0.0,
    };
    let limit = file.contact.max_penetration_m;
    if press > limit {
        return Err(ParamError::new(
            "contact.max_penetration_m",
            format!("{limit:?}"),
            format!(
                "at least the pressed start's depth {press:.3e} m (task.force_n[1] = {} N on wall.stiffness_n_per_m = {} N/m, wall.tilt_deg = {}): the start cannot hold; press less, stiffen the wall or start touching",
                t.force_n[1], w.stiffness_n_per_m, w.tilt_deg
            ),
        ));
    }
    let shift = -n_tilted * (depth - press);
    let surface_point = start - normal * w.offset_m + shift;
    let wall = WallParams {
        point_m: surface_point.into(),
        normal: normal.into(),
        tilt_rad,
        tilt_axis: w.tilt_axis,
        tilt_pivot_m: Some((start + shift).into()),
        motion: w.motion,
        motion_direction_w: None,
        stiffness_n_per_m: w.stiffness_n_per_m,
        damping_n_s_per_m: w.damping_n_s_per_m,
        friction: w.friction,
    };
    Wall::new(&wall).map_err(|e| match e.key.as_str() {
        // Derived from what the user wrote: name that instead.
        "wall.point_m" | "wall.tilt_pivot_m" => {
            let (key, value) = if w.offset_m == 0.0 {
                ("task.start_m", format!("{:?}", t.start_m))
            } else {
                ("wall.offset_m", format!("{:e}", w.offset_m))
            };
            ParamError::new(
                key,
                value,
                format!("such that the wall's surface point, task.start_m - wall.normal * wall.offset_m, is finite (here {})", e.value),
            )
        }
        _ => e,
    })?;
    let wall = file.wall.is_some().then_some(wall);

    Ok(Geometry {
        start,
        wall,
        tilt,
        normal,
        task_rotation,
    })
}

/// The depth (m) the pad's deepest point must press into a wall of outward
/// normal `n` (unit, world) and contact material `material`, in the
/// posture `rotation`, for the static contact force along the pad's normal
/// (tool y) to be `force_n` (N): each of the pad's points carries the
/// stiffness the pad's law gives it ([`Pad::point_law`]),
/// at rest there is no damping or friction, and the force grows piecewise
/// linearly with the depth as more points touch, so bisection finds it.
fn press_depth(rotation: &Mat3, n: &Vec3, material: &ContactMaterial, force_n: f64) -> f64 {
    /// Bisection steps: 2^-80 of the bracket, far below f64 resolution of it.
    const STEPS: usize = 80;
    let pad = Pad::default();
    let points = &pad.points_tool;
    let k = pad.point_law(material).stiffness_n_per_m;
    // Height of each point above the deepest one, along the normal.
    let h: Vec<f64> = points.iter().map(|c| -(rotation * c).dot(n)).collect();
    let top = h.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let along_normal = (rotation * Vec3::y()).dot(n).abs();
    let force = |d: f64| {
        h.iter()
            .map(|&hi| k * (d - (top - hi)).max(0.0))
            .sum::<f64>()
            * along_normal
    };
    if force_n <= 0.0 || along_normal == 0.0 {
        return 0.0;
    }
    let spread = top - h.iter().copied().fold(f64::INFINITY, f64::min);
    let (mut lo, mut hi) = (
        0.0,
        spread + force_n / (k * points.len() as f64 * along_normal),
    );
    for _ in 0..STEPS {
        let mid = 0.5 * (lo + hi);
        if force(mid) < force_n {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Bisection steps of [`press_into`]: 2^-60 of a bracket of centimetres.
const PRESS_STEPS: usize = 60;
/// Largest shift (m) a pressed start may move the tool into a surface.
const MAX_PRESS_SHIFT_M: f64 = 0.05;

/// The tool's shift (m, world) at t = 0 for a pressed start without a
/// `[wall]`: along the inward normal of the surface at the start pose
/// `start` (`task.surface`, else the surface nearest to it, asked through
/// [`crate::physics::Surface::signed_distance`]), so that the static force
/// the pad's points press with along the pad's normal (tool y) is
/// `task.force_n[1]`: each point carries its share of the surface's
/// material ([`Pad::point_law`]) times its depth, found by bisection as the
/// force grows with the shift. Zero for a touching start or with a `[wall]`
/// (which [`place`] moves instead).
pub(super) fn press_into(
    file: &ScenarioFile,
    built: &[BuiltSurface],
    start: &Pose,
) -> Result<Vec3, ParamError> {
    let t = &file.task;
    if t.start != StartMode::Pressed || file.wall.is_some() || t.force_n[1] <= 0.0 {
        return Ok(Vec3::zeros());
    }
    let p0 = start.translation;
    let surface = match t.surface.as_deref().and_then(|n| surfaces::find(built, n)) {
        Some(s) => s.surface(),
        None => built
            .iter()
            .map(BuiltSurface::surface)
            .min_by(|a, b| {
                let d =
                    |s: &dyn crate::physics::Surface| s.signed_distance(&p0, 0.0).distance_m.abs();
                d(*a).total_cmp(&d(*b))
            })
            .ok_or_else(|| ParamError::new("task.start", "\"pressed\"", "a surface to press"))?,
    };
    let inward = -surface.signed_distance(&p0, 0.0).normal_w;
    let pad = Pad::default();
    let k = pad.point_law(surface.material()).stiffness_n_per_m;
    let y_tool = start.rotation * Vec3::y();
    // The force along the pad's normal with the tool moved by `s` inward.
    let force = |s: f64| -> f64 {
        pad.points_tool
            .iter()
            .map(|c| {
                let p = p0 + start.rotation * c + inward * s;
                let d = surface.signed_distance(&p, 0.0);
                if d.distance_m < 0.0 {
                    -k * d.distance_m * (-d.normal_w).dot(&y_tool)
                } else {
                    0.0
                }
            })
            .sum()
    };
    let target = t.force_n[1];
    let unheld = || {
        ParamError::new(
            "task.start",
            "\"pressed\"",
            format!(
                "a start that presses task.force_n[1] = {target} N within {MAX_PRESS_SHIFT_M} m of the surface {}: start touching",
                surface.name()
            ),
        )
    };
    // Bracket the shift: lo below the force, hi at or above it.
    let (mut lo, mut hi) = (-MAX_PRESS_SHIFT_M, MAX_PRESS_SHIFT_M);
    if !(force(lo) < target && force(hi) >= target) {
        return Err(unheld());
    }
    for _ in 0..PRESS_STEPS {
        let mid = 0.5 * (lo + hi);
        if force(mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let shift = 0.5 * (lo + hi);
    let depth = pad
        .points_tool
        .iter()
        .map(|c| {
            -surface
                .signed_distance(&(p0 + start.rotation * c + inward * shift), 0.0)
                .distance_m
        })
        .fold(0.0_f64, f64::max);
    let limit = file.contact.max_penetration_m;
    if depth > limit {
        return Err(ParamError::new(
            "contact.max_penetration_m",
            format!("{limit:?}"),
            format!(
                "at least the pressed start's depth {depth:.3e} m into the surface {} (task.force_n[1] = {target} N): the start cannot hold; press less or start touching",
                surface.name()
            ),
        ));
    }
    Ok(inward * shift)
}
