//! Place: the task frame `R_ref`, the flush posture turned by
//! `task.rpy_ref_deg`, and each surface entry's placement rule: the plane
//! placed through the path's start (the `[wall]`: tilted about an axis
//! through it, shifted so the pad's deepest point touches, or presses, at
//! t = 0), and the surface a pressed start presses (see [`super`] for the
//! geometry of the task).

use super::check::MAX_TILT_DEG;
use super::surfaces::{BuiltSurface, PlacementRule, StartPlane, SurfaceEntry};
use super::{ScenarioFile, StartMode};
use crate::math::{Mat3, Pose, Vec3, exp_so3, rpy_to_rot};
use crate::params::{ParamError, check_nonneg, check_positive, check_vector};
use crate::physics::{ContactMaterial, Pad, Wall, WallParams, bounds, pad_points_tool};

/// The scenario's geometry once its numbers are checked.
pub(super) struct Geometry {
    /// The task frame `R_ref`: the flush posture (tool axes in world).
    pub task_rotation: Mat3,
    /// The plane an entry's rule placed through the start (the `[wall]`).
    pub start_plane: Option<PlacedPlane>,
}

/// A plane placed through the start ([`PlacementRule::ThroughStart`]).
pub(super) struct PlacedPlane {
    /// Its index among the surface entries.
    pub entry: usize,
    /// The plane as the physics builds it.
    pub wall: WallParams,
    /// Its `offset_m` (m), which the reach check names.
    pub offset_m: f64,
    /// The point the pad must reach from the start (m, world): the start
    /// moved by `offset_m` along the tilted inward normal.
    pub reach_w: Vec3,
}

/// The entry a pressed start presses, if it is named or placed: the one
/// `task.surface` names, else the one placed through the start (the
/// `[wall]`); `None` for a touching start, or when the nearest surface is
/// pressed ([`pressed`]).
fn pressed_entry(file: &ScenarioFile, entries: &[SurfaceEntry]) -> Option<usize> {
    if file.task.start != StartMode::Pressed {
        return None;
    }
    match &file.task.surface {
        Some(name) => entries.iter().position(|e| &e.file.name == name),
        None => entries
            .iter()
            .position(|e| matches!(e.rule, PlacementRule::ThroughStart(_))),
    }
}

/// The surface a pressed start presses (its index among the entries and
/// the surfaces built from them): [`pressed_entry`], else the surface
/// nearest to the start point `p0_w` (m, world; by
/// [`crate::physics::Surface::signed_distance`]). `None` for a touching start.
pub(super) fn pressed(
    file: &ScenarioFile,
    entries: &[SurfaceEntry],
    built: &[BuiltSurface],
    p0_w: &Vec3,
) -> Option<usize> {
    if file.task.start != StartMode::Pressed {
        return None;
    }
    pressed_entry(file, entries).or_else(|| {
        let d = |s: &BuiltSurface| s.surface().signed_distance(p0_w, 0.0).distance_m.abs();
        (0..built.len()).min_by(|&a, &b| d(&built[a]).total_cmp(&d(&built[b])))
    })
}

/// Places the task frame of `file`, whose other numbers are checked
/// ([`super::check::check_numbers`]), and the plane of the entry placed
/// through the start (without one, the default `[wall]`'s normal fixes
/// the flush posture only).
pub(super) fn place(file: &ScenarioFile, entries: &[SurfaceEntry]) -> Result<Geometry, ParamError> {
    let t = &file.task;
    let start = Vec3::from(t.start_m);
    let through_start = entries.iter().enumerate().find_map(|(i, e)| match &e.rule {
        PlacementRule::ThroughStart(rule) => Some((i, e, rule)),
        PlacementRule::AsWritten => None,
    });
    let default_rule = StartPlane::from(&super::WallFile::default());
    let default_plane = super::WallFile::default().plane();
    let (w, plane) = match through_start {
        Some((_, e, rule)) => (rule, &e.file),
        None => (&default_rule, &default_plane),
    };
    // The plane through the path's start, tilted about an axis through it.
    check_nonneg("wall.offset_m", w.offset_m)?;
    bounds::check_offset("wall.offset_m", w.offset_m)?;
    plane.motion.law().check().map_err(|e| e.under("wall"))?;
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
    let stiffness = check_positive("wall.stiffness_n_per_m", plane.stiffness_n_per_m)?;
    // A pressed start against this plane moves the plane instead of the
    // tool ([`press_into`]); the default wall only fixes the flush posture.
    let pressed_here =
        through_start.is_some_and(|(i, _, _)| pressed_entry(file, entries) == Some(i));
    let press = if pressed_here {
        let material = ContactMaterial {
            stiffness_n_per_m: stiffness,
            damping_n_s_per_m: plane.damping_n_s_per_m,
            friction: plane.friction,
        };
        press_depth(&task_rotation, &n_tilted, &material, t.force_n[1])
    } else {
        0.0
    };
    let limit = file.contact.max_penetration_m;
    if press > limit {
        return Err(ParamError::new(
            "contact.max_penetration_m",
            format!("{limit:?}"),
            format!(
                "at least the pressed start's depth {press:.3e} m (task.force_n[1] = {} N on wall.stiffness_n_per_m = {} N/m, wall.tilt_deg = {}): the start cannot hold; press less, stiffen the wall or start touching",
                t.force_n[1], plane.stiffness_n_per_m, w.tilt_deg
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
        motion: plane.motion.law(),
        motion_direction_w: None,
        stiffness_n_per_m: plane.stiffness_n_per_m,
        damping_n_s_per_m: plane.damping_n_s_per_m,
        friction: plane.friction,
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
    let start_plane = through_start.map(|(entry, _, _)| PlacedPlane {
        entry,
        wall,
        offset_m: w.offset_m,
        reach_w: start - tilt * normal * w.offset_m,
    });
    Ok(Geometry {
        task_rotation,
        start_plane,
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
    let (lo, hi) = (
        0.0,
        spread + force_n / (k * points.len() as f64 * along_normal),
    );
    bisect(lo, hi, STEPS, |d| force(d) < force_n)
}

/// The midpoint after `steps` halvings of `[lo, hi]` around the point where
/// `below` turns false (true at `lo`, false at `hi`, monotone between).
fn bisect(mut lo: f64, mut hi: f64, steps: usize, below: impl Fn(f64) -> bool) -> f64 {
    for _ in 0..steps {
        let mid = 0.5 * (lo + hi);
        if below(mid) {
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

/// The tool's shift (m, world) at t = 0 for a pressed start against the
/// surface `pressed` (its index among `entries` and `built`, [`pressed`])
/// when that surface is placed as written: along its inward normal at the
/// start pose `start` (asked through
/// [`crate::physics::Surface::signed_distance`]), so that the static force
/// the pad's points press with along the pad's normal (tool y) is
/// `task.force_n[1]`: each point carries its share of the surface's
/// material ([`Pad::point_law`]) times its depth, found by bisection as the
/// force grows with the shift. Zero for a touching start, or against a
/// plane placed through the start (which [`place`] moves instead).
pub(super) fn press_into(
    file: &ScenarioFile,
    entries: &[SurfaceEntry],
    built: &[BuiltSurface],
    pressed: Option<usize>,
    start: &Pose,
) -> Result<Vec3, ParamError> {
    let t = &file.task;
    let Some(k) = pressed.filter(|&k| entries[k].rule == PlacementRule::AsWritten) else {
        return Ok(Vec3::zeros());
    };
    if t.force_n[1] <= 0.0 {
        return Ok(Vec3::zeros());
    }
    let p0 = start.translation;
    let surface = built[k].surface();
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
    let (lo, hi) = (-MAX_PRESS_SHIFT_M, MAX_PRESS_SHIFT_M);
    if !(force(lo) < target && force(hi) >= target) {
        return Err(unheld());
    }
    let shift = bisect(lo, hi, PRESS_STEPS, |s| force(s) < target);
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
