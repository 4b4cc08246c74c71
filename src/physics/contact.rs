//! The eraser's 35-point contact: the paper's per-point penalty and friction
//! law (paper Section 5.2) and its sum over the pad.
//!
//! Everything here is the force OF THE SURFACE ON THE PAD, applied at the pad
//! point (one body, one sign). The law is a pure function of the point's
//! state and the surface's answer, testable without Rapier.

use super::material::{FrictionParams, PointLaw};
use super::pad::{N_PAD_POINTS, Pad};
use super::surface::{QueryHint, Surface, SurfaceContact};
use crate::math::{Pose, Vec3, Wrench};

/// The friction coefficient at sliding speed `v` (m/s, >= 0), the reading of
/// paper Section 5.2 in docs/paper-readings.md:
/// `mu(v) = min(mu1 v / v_dry, mu2 + (mu1 - mu2) exp(-decay (v - v_dry))) + mu3 v`.
/// Continuous, 0 at rest, `mu1` at `v_dry`, tending to `mu2 + mu3 v`.
pub fn friction_coefficient(f: &FrictionParams, v: f64) -> f64 {
    let ramp = f.mu_static * v / f.v_dry_m_per_s;
    let stribeck = f.mu_kinetic
        + (f.mu_static - f.mu_kinetic) * (-f.stribeck_decay_s_per_m * (v - f.v_dry_m_per_s)).exp();
    ramp.min(stribeck) + f.mu_viscous_s_per_m * v
}

/// `mu(s) / s` (s/m) for a sliding speed `s > 0` given as `s2 = s^2`.
///
/// Below v_dry (with mu1 >= mu2) the Stribeck term is >= mu1 >= the ramp, so
/// `mu(s) = (mu1 / v_dry + mu3) s` exactly: the ratio is a constant and needs
/// neither the square root nor the exponential.
fn friction_per_speed(f: &FrictionParams, s2: f64) -> f64 {
    if s2 <= f.v_dry_m_per_s * f.v_dry_m_per_s && f.mu_static >= f.mu_kinetic {
        f.mu_static / f.v_dry_m_per_s + f.mu_viscous_s_per_m
    } else {
        let s = s2.sqrt();
        friction_coefficient(f, s) / s
    }
}

/// The force of the surface on one pad point (N, world axes), paper Section 5.2.
///
/// With `delta = contact.depth_m`, `n = contact.normal_w`, relative velocity
/// `u = v_point_w - contact.velocity_w`, `delta' = -u.n`:
/// - normal `f_N = (K delta + C delta') n`, only while `delta > 0` and
///   `K delta + C delta' > 0` (the surface never pulls), else no force at all;
/// - friction `f_T = -|f_N| mu(|s|) s / |s|` with `s = u - (u.n) n`, the
///   sliding velocity relative to the (possibly moving) surface; none at `s = 0`.
pub fn point_force(law: &PointLaw, contact: &SurfaceContact, v_point_w: &Vec3) -> Vec3 {
    if contact.depth_m <= 0.0 {
        return Vec3::zeros();
    }
    let n = contact.normal_w;
    let u = v_point_w - contact.velocity_w;
    let un = u.dot(&n);
    let f_n = law.stiffness_n_per_m * contact.depth_m - law.damping_n_s_per_m * un;
    if f_n <= 0.0 {
        return Vec3::zeros();
    }
    let sliding = u - n * un;
    let s2 = sliding.norm_squared();
    if s2 == 0.0 {
        return n * f_n;
    }
    n * f_n - sliding * (f_n * friction_per_speed(&law.friction, s2))
}

/// The pad's contact with every surface at one state and time.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactState {
    /// The wrench the pad exerts on the surfaces (minus the summed point
    /// forces), moment about the tool origin, tool axes (N, N m): what an
    /// ideal F/T sensor reads; pressing reads +F along tool +y.
    pub wrench_tool: Wrench,
    /// The same wrench in world axes (still about the tool origin).
    pub wrench_world: Wrench,
    /// Number of pad points inside at least one surface.
    pub n_contact: usize,
    /// Force of the surfaces on the pad at each point (N, world axes),
    /// indexed as [`Pad::points_tool`].
    pub point_forces_w: [Vec3; N_PAD_POINTS],
    /// Deepest penetration over all points and surfaces (m; 0 with no contact).
    pub max_penetration_m: f64,
}

impl ContactState {
    /// No contact.
    pub fn none() -> Self {
        Self {
            wrench_tool: Wrench::zero(),
            wrench_world: Wrench::zero(),
            n_contact: 0,
            point_forces_w: [Vec3::zeros(); N_PAD_POINTS],
            max_penetration_m: 0.0,
        }
    }
}

/// What the pad's points keep between steps to start their queries from:
/// one [`QueryHint`] per surface and point. Speed only: the contact is the
/// same with a fresh one. A run's own (in its `World`), never shared.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct QueryHints(Vec<[QueryHint; N_PAD_POINTS]>);

/// The contact of the pad against `surfaces` at time `t` (s).
///
/// `x_wt` is the tool frame in world; `v_tool_w` (m/s) and `w_tool_w` (rad/s)
/// are the tool origin's linear and angular velocity, world axes. Each pad
/// point `p = X_WT p_T` moves at `v_tool + w x (p - p_tool)`. A point inside
/// several surfaces takes the one it is deepest in (the first of equal
/// depths): its force is [`point_force`] with that surface's material, so
/// overlapping surfaces never press one point twice; the sensor sums the
/// points.
///
/// A surface the pad's bounding ball cannot touch
/// ([`Surface::may_touch_ball`]) is skipped without a point query.
/// `hints` holds each point's last answer per surface (see [`QueryHints`]),
/// passed the same from step to step with the same `surfaces`.
pub fn pad_contact(
    surfaces: &[Box<dyn Surface>],
    pad: &Pad,
    x_wt: &Pose,
    v_tool_w: &Vec3,
    w_tool_w: &Vec3,
    t: f64,
    hints: &mut QueryHints,
) -> ContactState {
    let mut state = ContactState::none();
    if surfaces.is_empty() {
        return state;
    }
    let p_tool = x_wt.translation;
    let lever_w: [Vec3; N_PAD_POINTS] = std::array::from_fn(|k| x_wt.rotation * pad.points_tool[k]);
    let points_w: [Vec3; N_PAD_POINTS] = std::array::from_fn(|k| p_tool + lever_w[k]);
    let (center_t, radius_m) = pad.bounding_ball_tool();
    let center_w = x_wt.transform_point(&center_t);
    hints
        .0
        .resize(surfaces.len(), [QueryHint::default(); N_PAD_POINTS]);
    // Each point's deepest contact and the surface it is in.
    let mut deepest: [Option<(SurfaceContact, usize)>; N_PAD_POINTS] = [None; N_PAD_POINTS];
    let mut answers = [None; N_PAD_POINTS];
    for (i, (surface, surface_hints)) in surfaces.iter().zip(hints.0.iter_mut()).enumerate() {
        if !surface.may_touch_ball(&center_w, radius_m, t) {
            continue;
        }
        surface.query_many(&points_w, t, surface_hints, &mut answers);
        for (best, answer) in deepest.iter_mut().zip(answers.iter()) {
            let Some(contact) = answer else { continue };
            if best.is_none_or(|(b, _)| contact.depth_m > b.depth_m) {
                *best = Some((*contact, i));
            }
        }
    }
    for (k, best) in deepest.iter().enumerate() {
        let Some((contact, i)) = best else { continue };
        state.n_contact += 1;
        state.max_penetration_m = state.max_penetration_m.max(contact.depth_m);
        let law = pad.point_law(surfaces[*i].material());
        let v_point = v_tool_w + w_tool_w.cross(&lever_w[k]);
        state.point_forces_w[k] = point_force(&law, contact, &v_point);
    }
    let mut force = Vec3::zeros();
    let mut moment = Vec3::zeros();
    for (f, r) in state.point_forces_w.iter().zip(lever_w.iter()) {
        force += f;
        moment += r.cross(f);
    }
    state.wrench_world = Wrench {
        force: -force,
        moment: -moment,
    };
    state.wrench_tool = state.wrench_world.rotated(&x_wt.rotation.transpose());
    state
}
