//! `dynimp crosscheck`: the Rapier arm and contact against the analytic
//! dynamics and hand formulas (checks a-g).
//!
//! Each check returns table rows `{check, measured, expected, tolerance,
//! pass}` with `pass = |measured - expected| <= tolerance`. Where Rapier's
//! integrator sets the error (its semi-implicit multibody step, its
//! first-order time stepping) the rows assert the convergence ORDER in dt
//! and, for the trajectory (b) and the energy (c), an error bound `C dt`
//! with C computed from the motion's own speed and acceleration scales
//! ([`trajectory_error_bound`], [`energy_drift_bound`]); the one-step
//! accelerations at speed (a) are reported beside their order. No tolerance
//! here was chosen after seeing a result.

use crate::dynamics::{
    DynamicsError, JointState, forward_dynamics, gravity_torque, kinetic_energy, mass_matrix,
    potential_energy, rk4_step,
};
use crate::kinematics::{Jacobian, tool_jacobian_from};
use crate::math::{SplitMix64, Vec3};
use crate::model::{Arm, JointVec};
use crate::params::{ParamError, check_positive};
use crate::physics::pad_points_tool;
use crate::physics::{
    ContactParams, PhysicsError, PhysicsParams, Surface, Wall, WallParams, World,
};

/// Number of random states and torques in check (a).
pub const N_RANDOM_STATES: usize = 100;
/// (a) at v = 0: max relative error of Rapier's one-step accelerations.
pub const ACCEL_AT_REST_REL_TOL: f64 = 1e-9;
/// (a) at v != 0: joint rates drawn uniformly in +-this (rad/s).
pub const RANDOM_SPEED_RAD_S: f64 = 2.0;
/// Allowed deviation of an observed convergence order from 1 (first order):
/// per decade of dt the error falls 7.9x-12.6x, per halving 1.87x-2.14x.
pub const FIRST_ORDER_TOL: f64 = 0.1;
/// (b) amplitude (rad) of the motion each joint's sinusoidal torque would
/// produce on its own diagonal inertia.
pub const TRAJECTORY_AMPLITUDE_RAD: f64 = 0.1;
/// (b) the reference RK4 step is this many times shorter than the finer Rapier step.
pub const REFERENCE_SUBSTEPS: usize = 10;
/// (b, c) kappa (1/rad): the relative change of the mass matrix per radian,
/// `||M^-1 dM/dq||`, taken as 1. Every entry of a serial arm's M is a sum of
/// `m l l' cos(.)` terms (and constants), whose derivative in any joint angle
/// is at most the term itself, so the sensitivity is of order one per
/// radian. A scale estimate of the arm, not a measured error: the bounds it
/// enters are order-of-magnitude bounds, stated as such.
pub const INERTIA_SENSITIVITY_PER_RAD: f64 = 1.0;
/// (d, e) pressing force (N).
pub const PRESS_FORCE_N: f64 = 10.0;
/// (d, e) tolerance on the sensor force at rest (N).
pub const STATIC_FORCE_TOL_N: f64 = 1e-6;
/// (d, e) "at rest": every joint rate below this (rad/s).
pub const REST_SPEED_RAD_S: f64 = 1e-9;
/// (d, e) give up settling after this long (s); not at rest by then is a
/// failing row.
pub const MAX_SETTLE_S: f64 = 10.0;
/// (e) wall tilt (rad): 30 degrees.
pub const WALL_TILT_RAD: f64 = std::f64::consts::PI / 6.0;
/// (f) sliding speeds (m/s): on the ramp, at v_dry, in the Stribeck dip, at
/// the paper's wiping speed.
pub const SLIDING_SPEEDS_M_PER_S: [f64; 4] = [0.004, 0.01, 0.05, 0.3];
/// (f) relative tolerance on the tangential force.
pub const SLIDING_REL_TOL: f64 = 1e-6;
/// (g) pad tilt (rad); `sin(t) cos(t) / t - 1 = -2.7e-8`, well inside the tolerance.
pub const PAD_TILT_RAD: f64 = 2e-4;
/// (g) relative tolerance on the moment.
pub const TILT_MOMENT_REL_TOL: f64 = 1e-6;
/// Depth (m) of a 10 N press on the default 1e5 N/m wall.
const PRESS_DEPTH_M: f64 = 1e-4;

/// The bent posture (rad) of the contact checks: every joint away from 0,
/// the tool Jacobian well conditioned.
pub const CONTACT_POSE_RAD: [f64; 6] = [0.1, 0.5, -0.7, 0.3, 0.4, -0.2];
/// The bent posture (rad) the trajectory and energy checks start from.
pub const START_POSE_RAD: [f64; 6] = [0.3, -0.6, 1.1, 0.4, -0.8, 0.2];

/// Settings of a crosscheck run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrosscheckParams {
    /// Rapier's time step (s); the convergence checks also run it at
    /// dt/2 (b, c) and dt/10 ... dt/1000 (a).
    pub dt: f64,
    /// Length (s) of the trajectory (b) and energy (c) runs.
    pub duration_s: f64,
    /// Seed of the random states of (a).
    pub seed: u64,
}

impl Default for CrosscheckParams {
    fn default() -> Self {
        Self {
            dt: 1e-4,
            duration_s: 0.5,
            seed: 1,
        }
    }
}

/// One row of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckRow {
    /// What is checked (with its unit).
    pub check: String,
    /// The measured value.
    pub measured: f64,
    /// The value it should have (0 for an error bound, 1 for a first order).
    pub expected: f64,
    /// Allowed `|measured - expected|`; infinite for a reported-only number.
    pub tolerance: f64,
    /// Whether `|measured - expected| <= tolerance`.
    pub pass: bool,
}

impl CheckRow {
    fn new(check: impl Into<String>, measured: f64, expected: f64, tolerance: f64) -> Self {
        Self {
            check: check.into(),
            measured,
            expected,
            tolerance,
            pass: (measured - expected).abs() <= tolerance,
        }
    }

    fn reported(check: impl Into<String>, measured: f64) -> Self {
        Self::new(check, measured, measured, f64::INFINITY)
    }
}

/// The rows as a fixed-width text table (check, measured, expected,
/// tolerance, pass/FAIL), one row per line, with a header.
pub fn format_table(rows: &[CheckRow]) -> String {
    let width = rows.iter().map(|r| r.check.len()).max().unwrap_or(5).max(5);
    let mut out = format!(
        "{:<width$}  {:>12}  {:>12}  {:>10}  result\n",
        "check", "measured", "expected", "tolerance"
    );
    for r in rows {
        out += &format!(
            "{:<width$}  {:>12.4e}  {:>12.4e}  {:>10.2e}  {}\n",
            r.check,
            r.measured,
            r.expected,
            r.tolerance,
            match (r.pass, r.tolerance.is_finite()) {
                (_, false) => "report",
                (true, true) => "pass",
                (false, true) => "FAIL",
            }
        );
    }
    out
}

/// Why a crosscheck could not run.
#[derive(Debug, thiserror::Error)]
pub enum CrosscheckError {
    /// The Rapier side failed.
    #[error("physics: {0}")]
    Physics(#[from] PhysicsError),
    /// The analytic side failed.
    #[error("dynamics: {0}")]
    Dynamics(#[from] DynamicsError),
    /// A bad setting.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The tool Jacobian could not be inverted at the contact pose.
    #[error("the tool Jacobian is singular at q = {0:?} rad")]
    SingularJacobian([f64; 6]),
}

/// All checks a-g, in order.
pub fn run(model: &Arm, params: &CrosscheckParams) -> Result<Vec<CheckRow>, CrosscheckError> {
    let mut rows = accelerations(model, params)?;
    rows.extend(trajectory(model, params)?);
    rows.extend(energy(model, params)?);
    rows.extend(static_contact(model, params)?);
    rows.extend(tilted_wall_contact(model, params)?);
    rows.extend(sliding_friction(model, params)?);
    rows.extend(tilted_pad_moment(model, params)?);
    Ok(rows)
}

fn check_params(params: &CrosscheckParams) -> Result<(), CrosscheckError> {
    check_positive("dt", params.dt)?;
    if !(params.duration_s.is_finite() && params.duration_s >= params.dt) {
        return Err(ParamError::new("duration", params.duration_s, "finite and >= dt").into());
    }
    Ok(())
}

/// Gravity (m/s^2, world) of the default physics.
fn gravity_w() -> Vec3 {
    Vec3::new(0.0, 0.0, -PhysicsParams::default().gravity)
}

fn physics(dt: f64) -> PhysicsParams {
    PhysicsParams {
        dt,
        ..PhysicsParams::default()
    }
}

fn new_sim(
    model: &Arm,
    q: &JointVec<6>,
    v: &JointVec<6>,
    dt: f64,
    surfaces: Vec<Box<dyn Surface>>,
) -> Result<World, PhysicsError> {
    World::new(
        model,
        q,
        v,
        &physics(dt),
        surfaces,
        &ContactParams::default(),
    )
}

/// Observed order of convergence from errors at step `h` and `h / ratio`.
fn order(coarse: f64, fine: f64, ratio: f64) -> f64 {
    (coarse / fine).ln() / ratio.ln()
}

/// `||a - b||_inf / ||b||_inf`.
fn rel_inf(a: &JointVec<6>, b: &JointVec<6>) -> f64 {
    (a - b).amax() / b.amax()
}

/// (a) Rapier's one-step joint accelerations `(v1 - v0) / dt` against the
/// analytic `M^-1 (tau - h - friction)` at N_RANDOM_STATES random states and
/// torques (within the effort limits): at v = 0 to ACCEL_AT_REST_REL_TOL;
/// at random v the error of Rapier's semi-implicit step (it adds
/// `dt d(Coriolis)/dv` to M) must fall first order over three decades of dt.
pub fn accelerations(
    model: &Arm,
    params: &CrosscheckParams,
) -> Result<Vec<CheckRow>, CrosscheckError> {
    check_params(params)?;
    let mut rng = SplitMix64::new(params.seed);
    let dts: [f64; 4] = std::array::from_fn(|k| params.dt / 10f64.powi(k as i32));
    let mut at_rest = 0.0f64;
    let mut moving = [0.0f64; 4];
    for _ in 0..N_RANDOM_STATES {
        let q =
            JointVec::<6>::from_fn(|_, _| rng.range(-std::f64::consts::PI, std::f64::consts::PI));
        let v = JointVec::<6>::from_fn(|_, _| rng.range(-RANDOM_SPEED_RAD_S, RANDOM_SPEED_RAD_S));
        let tau = JointVec::<6>::from_fn(|i, _| {
            let limit = model.joints[i].effort_limit;
            rng.range(-0.5 * limit, 0.5 * limit)
        });
        let zero = JointVec::<6>::zeros();
        let analytic = forward_dynamics(model, &q, &zero, &tau, &gravity_w(), true)?;
        at_rest = at_rest.max(rel_inf(
            &one_step_accel(model, &q, &zero, &tau, params.dt)?,
            &analytic,
        ));
        let analytic = forward_dynamics(model, &q, &v, &tau, &gravity_w(), true)?;
        for (err, dt) in moving.iter_mut().zip(dts) {
            *err = err.max(rel_inf(
                &one_step_accel(model, &q, &v, &tau, dt)?,
                &analytic,
            ));
        }
    }
    let mut rows = vec![CheckRow::new(
        "(a) accelerations at v = 0: max relative error",
        at_rest,
        0.0,
        ACCEL_AT_REST_REL_TOL,
    )];
    for (err, dt) in moving.iter().zip(dts) {
        rows.push(CheckRow::reported(
            format!("(a) accelerations at |v| <= {RANDOM_SPEED_RAD_S} rad/s, dt = {dt:.0e} s: max relative error"),
            *err,
        ));
    }
    for k in 0..3 {
        rows.push(CheckRow::new(
            format!(
                "(a) order in dt of that error, dt {:.0e} -> {:.0e} s",
                dts[k],
                dts[k + 1]
            ),
            order(moving[k], moving[k + 1], 10.0),
            1.0,
            FIRST_ORDER_TOL,
        ));
    }
    Ok(rows)
}

fn one_step_accel(
    model: &Arm,
    q: &JointVec<6>,
    v: &JointVec<6>,
    tau: &JointVec<6>,
    dt: f64,
) -> Result<JointVec<6>, PhysicsError> {
    let mut sim = new_sim(model, q, v, dt, vec![])?;
    sim.step(tau)?;
    Ok((sim.v() - v) / dt)
}

/// (b) Bound (rad) on the max joint error of Rapier's trajectory at step
/// `dt`, from the reference motion's scales: `v_max` its largest joint speed
/// (rad/s, from rest), `a0_t` its initial joint acceleration times the run's
/// length (rad/s) and `vv_a` the double time integral
/// `int_0^T int_0^t |v|_inf |a|_inf ds dt` (rad^2/s). It is `C dt` with
///
/// `C = v_max + a0_t / 2 + 4 kappa vv_a`,
///
/// the sum of the three first-order errors of the step:
/// - semi-implicit Euler advances q with the end-of-step rate, so q leads
///   the exact motion by `(dt / 2) |v(t) - v(0)| <= dt v_max / 2`;
/// - the torque is held over each step, so v lags by `(dt / 2) |a(t) - a(0)|`,
///   which integrates to at most `dt (v_max + a0_t) / 2` in q;
/// - the semi-implicit step adds `dt d(C(q, v) v)/dv` (at most
///   `2 dt kappa |v| M`) to the inertia, an acceleration error up to
///   `2 kappa dt |v| |a|`, which integrates twice to `2 kappa dt vv_a` in q;
///   doubled for the growth of the error through the coupled dynamics.
///
/// kappa is INERTIA_SENSITIVITY_PER_RAD. An order-of-magnitude bound from
/// the motion's scales (a reasonable C for the step, not a proof; the
/// products of inf-norms make it loose by up to the ratio of the largest
/// joint speed to the typical one): a measured error above it means
/// Rapier's step is not the first-order method it is taken to be.
pub fn trajectory_error_bound(dt: f64, v_max: f64, a0_t: f64, vv_a: f64) -> f64 {
    dt * (v_max + a0_t / 2.0 + 4.0 * INERTIA_SENSITIVITY_PER_RAD * vv_a)
}

/// (c) Bound (1/s) on the least-squares slope of `E(t) - E(0)` over the
/// peak kinetic energy, for Rapier's frictionless, torque-free arm at step
/// `dt`: `4 kappa dt P`, with `P = int_0^T w(t) |a(t)|_inf KE(t) dt / KE_peak`
/// (rad/s^2) and `w(t) = 6 t (T - t) / T^3` the least-squares slope's weight
/// on `dE/dt` (a slope over uniform samples is `int w E' dt`, `int w = 1`).
/// Semi-implicit Euler alone keeps the energy error bounded (no drift); the
/// drift is the work of the term the semi-implicit step adds to the
/// inertia, an acceleration error `da = -dt M^-1 D a` with
/// `|D| <= 2 kappa |v| |M|`, whose power `v^T M da` is at most
/// `4 kappa dt |a| KE`. kappa is INERTIA_SENSITIVITY_PER_RAD; an
/// order-of-magnitude bound, like [`trajectory_error_bound`].
pub fn energy_drift_bound(dt: f64, weighted_accel: f64) -> f64 {
    4.0 * INERTIA_SENSITIVITY_PER_RAD * dt * weighted_accel
}

/// The torque profile of (b): gravity compensation plus a distinct sinusoid
/// per joint, `tau_i = g_i(q) + M_ii(q0) (2 pi f_i)^2 A sin(2 pi f_i t + phi_i)`.
struct TorqueProfile {
    amplitude_n_m: JointVec<6>,
    omega_rad_s: JointVec<6>,
    phase_rad: JointVec<6>,
}

impl TorqueProfile {
    fn new(model: &Arm, q0: &JointVec<6>) -> Self {
        let m = mass_matrix(model, q0);
        let freq_hz = JointVec::<6>::new(1.0, 1.3, 1.7, 2.1, 2.6, 3.1);
        let omega_rad_s = freq_hz * std::f64::consts::TAU;
        Self {
            amplitude_n_m: JointVec::from_fn(|i, _| {
                m[(i, i)] * omega_rad_s[i].powi(2) * TRAJECTORY_AMPLITUDE_RAD
            }),
            omega_rad_s,
            phase_rad: JointVec::from_fn(|i, _| 0.4 * i as f64),
        }
    }

    fn torque(&self, model: &Arm, t: f64, q: &JointVec<6>) -> JointVec<6> {
        gravity_torque(model, q, &gravity_w())
            + JointVec::from_fn(|i, _| {
                self.amplitude_n_m[i] * (self.omega_rad_s[i] * t + self.phase_rad[i]).sin()
            })
    }
}

/// (b) A torque profile that moves every joint, run by Rapier at dt and
/// dt/2 (the torque held over each step) and by the analytic model with RK4
/// at dt/(2 REFERENCE_SUBSTEPS), for `duration_s` from rest at
/// START_POSE_RAD. Bounds the max joint error by [`trajectory_error_bound`]
/// at both steps; asserts first order.
pub fn trajectory(
    model: &Arm,
    params: &CrosscheckParams,
) -> Result<Vec<CheckRow>, CrosscheckError> {
    check_params(params)?;
    let q0 = JointVec::<6>::from(START_POSE_RAD);
    let profile = TorqueProfile::new(model, &q0);
    let n = (params.duration_s / params.dt).round() as usize;
    let substeps = 2 * REFERENCE_SUBSTEPS;
    let h = params.dt / substeps as f64;
    // Reference joint angles at t = k dt.
    let mut reference = Vec::with_capacity(n + 1);
    let mut state = JointState {
        q: q0,
        v: JointVec::zeros(),
    };
    reference.push(state.q);
    // The reference motion's scales for trajectory_error_bound: max joint
    // speed (rad/s), initial acceleration (rad/s^2) and the double integral
    // of |v| |a| (rad^2/s), the accelerations as means over each dt.
    let (mut v_max, mut a0, mut v_a, mut vv_a) = (0.0f64, None, 0.0f64, 0.0f64);
    for k in 0..n {
        let v_before = state.v;
        for s in 0..substeps {
            let t = k as f64 * params.dt + s as f64 * h;
            state = rk4_step(
                model,
                t,
                &state,
                |t, q, _| profile.torque(model, t, q),
                &gravity_w(),
                true,
                h,
            )?;
        }
        reference.push(state.q);
        let a = (state.v - v_before).amax() / params.dt;
        a0.get_or_insert(a);
        v_max = v_max.max(state.v.amax());
        v_a += state.v.amax() * a * params.dt;
        vv_a += v_a * params.dt;
    }
    let a0_t = a0.unwrap_or(0.0) * params.duration_s;
    let mut errors = [0.0f64; 2];
    for (level, err) in errors.iter_mut().enumerate() {
        let per_sample = 1 << level;
        let dt = params.dt / per_sample as f64;
        let mut sim = new_sim(model, &q0, &JointVec::zeros(), dt, vec![])?;
        for q_ref in reference.iter().skip(1) {
            for _ in 0..per_sample {
                let tau = profile.torque(model, sim.time(), &sim.q());
                sim.step(&tau)?;
            }
            *err = err.max((sim.q() - q_ref).amax());
        }
    }
    let mut rows: Vec<CheckRow> = errors
        .iter()
        .enumerate()
        .map(|(level, &err)| {
            let dt = params.dt / (1 << level) as f64;
            CheckRow::new(
                format!(
                    "(b) trajectory over {} s: max joint error (rad) at dt = {dt:.1e} s, bound C dt (C = {:.1} rad/s)",
                    params.duration_s,
                    trajectory_error_bound(1.0, v_max, a0_t, vv_a)
                ),
                err,
                0.0,
                trajectory_error_bound(dt, v_max, a0_t, vv_a),
            )
        })
        .collect();
    rows.push(CheckRow::new(
        "(b) trajectory: order in dt of the joint error",
        order(errors[0], errors[1], 2.0),
        1.0,
        FIRST_ORDER_TOL,
    ));
    Ok(rows)
}

/// (c) No friction, no torque, from rest at START_POSE_RAD: the energy
/// drift per second relative to the peak kinetic energy (least-squares slope
/// of `E(t) - E(0)` over `duration_s`), at dt and dt/2, bounded by
/// [`energy_drift_bound`]; asserts first order.
pub fn energy(model: &Arm, params: &CrosscheckParams) -> Result<Vec<CheckRow>, CrosscheckError> {
    check_params(params)?;
    let mut frictionless = model.clone();
    for j in frictionless.joints.iter_mut() {
        j.damping = 0.0;
        j.friction = 0.0;
    }
    let q0 = JointVec::<6>::from(START_POSE_RAD);
    let mut drift = [0.0f64; 2];
    // The motion's slope-weighted |a| KE / KE_peak (rad/s^2) per level, for
    // energy_drift_bound.
    let mut weighted_accel = [0.0f64; 2];
    for (level, (d, weighted)) in drift.iter_mut().zip(weighted_accel.iter_mut()).enumerate() {
        let dt = params.dt / (1 << level) as f64;
        let n = (params.duration_s / dt).round() as usize;
        let mut sim = new_sim(&frictionless, &q0, &JointVec::zeros(), dt, vec![])?;
        let energy = |sim: &World| {
            kinetic_energy(&frictionless, &sim.q(), &sim.v())
                + potential_energy(&frictionless, &sim.q(), &gravity_w())
        };
        let e0 = energy(&sim);
        let (mut st, mut se, mut stt, mut ste, mut peak) = (0.0, 0.0, 0.0, 0.0, 0.0f64);
        let t_end = n as f64 * dt;
        let mut power = 0.0;
        for _ in 0..n {
            let v_before = sim.v();
            sim.step(&JointVec::zeros())?;
            let a = (sim.v() - v_before).amax() / dt;
            let ke = kinetic_energy(&frictionless, &sim.q(), &sim.v());
            let t = sim.time();
            power += 6.0 * t * (t_end - t) / t_end.powi(3) * a * ke * dt;
            let (t, e) = (sim.time(), energy(&sim) - e0);
            st += t;
            se += e;
            stt += t * t;
            ste += t * e;
            peak = peak.max(ke);
        }
        *weighted = power / peak;
        let nf = n as f64;
        let slope = (nf * ste - st * se) / (nf * stt - st * st);
        *d = slope / peak;
    }
    let mut rows: Vec<CheckRow> = (0..2)
        .map(|level| {
            let dt = params.dt / (1 << level) as f64;
            CheckRow::new(
                format!(
                    "(c) energy drift per second / peak kinetic energy (1/s) at dt = {dt:.1e} s, bound C dt (C = {:.1} /s^2)",
                    energy_drift_bound(1.0, weighted_accel[level])
                ),
                drift[level],
                0.0,
                energy_drift_bound(dt, weighted_accel[level]),
            )
        })
        .collect();
    rows.push(CheckRow::new(
        "(c) energy: order in dt of the drift",
        order(drift[0], drift[1], 2.0),
        1.0,
        FIRST_ORDER_TOL,
    ));
    Ok(rows)
}

/// The linear rows of the tool Jacobian, transposed: `J_v^T` (6 x 3).
fn force_to_torque(j: &Jacobian<6>, f_w: &Vec3) -> JointVec<6> {
    j.fixed_rows::<3>(0).transpose() * f_w
}

/// Wall parameters for a wall flush with the pad at `q`, its surface
/// `depth` (m) behind the tool origin along tool +y.
fn flush_wall(model: &Arm, q: &JointVec<6>, depth: f64) -> WallParams {
    let x_wt = crate::kinematics::tool_pose(model, q);
    let y = x_wt.rotation.column(1).into_owned();
    WallParams {
        point_m: (x_wt.translation - y * depth).into(),
        normal: (-y).into(),
        ..WallParams::default()
    }
}

/// Presses the pad into the wall with `tau = g(q) + J_v^T F`, F =
/// PRESS_FORCE_N along minus the wall's normal, until at rest or
/// MAX_SETTLE_S. Returns the rows for coming to rest (a time-out fails),
/// the sensor force and the number of points in contact.
fn settle_press(
    model: &Arm,
    q0: &JointVec<6>,
    wall: &WallParams,
    dt: f64,
    label: &str,
) -> Result<Vec<CheckRow>, CrosscheckError> {
    let wall = Wall::new(wall)?;
    let press_w = -wall.normal_w() * PRESS_FORCE_N;
    let mut sim = new_sim(model, q0, &JointVec::zeros(), dt, vec![Box::new(wall)])?;
    let max_steps = (MAX_SETTLE_S / dt).round() as u64;
    let at_rest = loop {
        let j = tool_jacobian_from(sim.poses());
        let tau = gravity_torque(model, &sim.q(), &gravity_w()) + force_to_torque(&j, &press_w);
        sim.step(&tau)?;
        if sim.v().amax() < REST_SPEED_RAD_S && sim.contact().n_contact > 0 {
            break true;
        }
        if sim.step_count() >= max_steps {
            break false;
        }
    };
    let reading = sim.sensor_reading();
    let expected = Vec3::new(0.0, PRESS_FORCE_N, 0.0);
    let rest = if at_rest {
        format!(
            "{label}: at rest at t = {:.4} s (1), not timed out",
            sim.time()
        )
    } else {
        format!("{label}: NOT at rest, timed out after {MAX_SETTLE_S} s (0)")
    };
    Ok(vec![
        CheckRow::new(rest, f64::from(u8::from(at_rest)), 1.0, 0.0),
        CheckRow::new(
            format!("{label}: |sensor force - 10 N tool +y| (N) at rest"),
            (reading.force - expected).norm(),
            0.0,
            STATIC_FORCE_TOL_N,
        ),
        CheckRow::new(
            format!("{label}: points in contact"),
            sim.contact().n_contact as f64,
            35.0,
            0.0,
        ),
    ])
}

/// (d) The pad flush and just touching a wall at CONTACT_POSE_RAD, at rest;
/// pressed at 10 N until at rest: the sensor reads 10 N along tool +y to
/// STATIC_FORCE_TOL_N with all 35 points in contact.
pub fn static_contact(
    model: &Arm,
    params: &CrosscheckParams,
) -> Result<Vec<CheckRow>, CrosscheckError> {
    check_params(params)?;
    let q = JointVec::<6>::from(CONTACT_POSE_RAD);
    settle_press(
        model,
        &q,
        &flush_wall(model, &q, 0.0),
        params.dt,
        "(d) static contact",
    )
}

/// (e) As (d) with the wall tilted 30 degrees. The wall of (d) is tilted
/// about joint 6's axis through joint 6's origin and the arm starts with
/// joint 6 turned by the same 30 degrees, so the pad is flush with it.
pub fn tilted_wall_contact(
    model: &Arm,
    params: &CrosscheckParams,
) -> Result<Vec<CheckRow>, CrosscheckError> {
    check_params(params)?;
    let q = JointVec::<6>::from(CONTACT_POSE_RAD);
    let poses = crate::kinematics::forward_kinematics(model, &q);
    let wall = WallParams {
        tilt_rad: WALL_TILT_RAD,
        tilt_axis: poses.axes_w[5].into(),
        tilt_pivot_m: Some(poses.bodies[5].translation.into()),
        ..flush_wall(model, &q, 0.0)
    };
    let mut q_tilted = q;
    q_tilted[5] += WALL_TILT_RAD;
    settle_press(model, &q_tilted, &wall, params.dt, "(e) 30 deg wall")
}

/// Joint rates giving the tool the twist `[v_w; w_w]` at `q`.
fn joint_rates_for(
    model: &Arm,
    q: &JointVec<6>,
    v_w: &Vec3,
    w_w: &Vec3,
) -> Result<JointVec<6>, CrosscheckError> {
    let j = crate::kinematics::tool_jacobian(model, q);
    let inv = j
        .try_inverse()
        .ok_or(CrosscheckError::SingularJacobian((*q).into()))?;
    let mut twist = nalgebra::Vector6::zeros();
    twist.fixed_rows_mut::<3>(0).copy_from(v_w);
    twist.fixed_rows_mut::<3>(3).copy_from(w_w);
    Ok(inv * twist)
}

/// (f) The pad pressed 0.1 mm (10 N) and sliding along tool x at each of
/// SLIDING_SPEEDS_M_PER_S (joint rates from the inverse tool Jacobian): the
/// surface's tangential force on the pad must be `mu(v) N` against the
/// motion, to SLIDING_REL_TOL, with mu(v) the documented law written out in
/// the check (not the code under test).
pub fn sliding_friction(
    model: &Arm,
    params: &CrosscheckParams,
) -> Result<Vec<CheckRow>, CrosscheckError> {
    check_params(params)?;
    let q = JointVec::<6>::from(CONTACT_POSE_RAD);
    let wall = flush_wall(model, &q, PRESS_DEPTH_M);
    let normal_force_n = wall.stiffness_n_per_m * PRESS_DEPTH_M;
    let x_wt = crate::kinematics::tool_pose(model, &q);
    let along = x_wt.rotation.column(0).into_owned();
    let mut worst = 0.0f64;
    for speed in SLIDING_SPEEDS_M_PER_S {
        let v = joint_rates_for(model, &q, &(along * speed), &Vec3::zeros())?;
        let sim = new_sim(model, &q, &v, params.dt, vec![Box::new(Wall::new(&wall)?)])?;
        // The surface's force on the pad is minus the sensor's.
        let on_pad = -sim.contact().wrench_world.force;
        let tangential = on_pad - x_wt.rotation.column(1) * on_pad.dot(&x_wt.rotation.column(1));
        // The documented law (docs/paper-readings.md, 'Friction curve'),
        // written out here: mu(v) = min(mu1 v / v_dry, mu2 + (mu1 - mu2)
        // exp(-decay (v - v_dry))) + mu3 v.
        let f = &wall.friction;
        let mu_ramp = f.mu_static * speed / f.v_dry_m_per_s;
        let mu_stribeck = f.mu_kinetic
            + (f.mu_static - f.mu_kinetic)
                * (-f.stribeck_decay_s_per_m * (speed - f.v_dry_m_per_s)).exp();
        let mu = mu_ramp.min(mu_stribeck) + f.mu_viscous_s_per_m * speed;
        let expected = -along * (mu * normal_force_n);
        worst = worst.max((tangential - expected).norm() / expected.norm());
    }
    Ok(vec![CheckRow::new(
        format!(
            "(f) sliding at {SLIDING_SPEEDS_M_PER_S:?} m/s: max relative error of the friction vs mu(v) N"
        ),
        worst,
        0.0,
        SLIDING_REL_TOL,
    )])
}

/// (g) The pad pressed 0.1 mm at its origin against a wall tilted by
/// PAD_TILT_RAD about tool x (then tool z) through the tool origin, static:
/// the sensor moment about the tool origin must be `-K_point theta sum(r^2)`
/// along the tilt axis, r the grid's lever arms perpendicular to it (the
/// exact point sum is `sin(theta) cos(theta)` instead of theta), to
/// TILT_MOMENT_REL_TOL.
pub fn tilted_pad_moment(
    model: &Arm,
    params: &CrosscheckParams,
) -> Result<Vec<CheckRow>, CrosscheckError> {
    check_params(params)?;
    let q = JointVec::<6>::from(CONTACT_POSE_RAD);
    let x_wt = crate::kinematics::tool_pose(model, &q);
    let points = pad_points_tool();
    let mut worst = 0.0f64;
    for (axis_tool, lever) in [(Vec3::x(), 2usize), (Vec3::z(), 0usize)] {
        let flush = flush_wall(model, &q, PRESS_DEPTH_M);
        let axis_w = x_wt.rotation * axis_tool;
        let wall = WallParams {
            tilt_rad: PAD_TILT_RAD,
            tilt_axis: axis_w.into(),
            tilt_pivot_m: Some(x_wt.translation.into()),
            ..flush.clone()
        };
        let k_point = wall.stiffness_n_per_m / points.len() as f64;
        let sum_r2: f64 = points.iter().map(|p| p[lever] * p[lever]).sum();
        let sim = new_sim(
            model,
            &q,
            &JointVec::zeros(),
            params.dt,
            vec![Box::new(Wall::new(&wall)?)],
        )?;
        let expected = -axis_tool * (k_point * PAD_TILT_RAD * sum_r2);
        let measured = sim.contact().wrench_tool.moment;
        worst = worst.max((measured - expected).norm() / expected.norm());
    }
    Ok(vec![CheckRow::new(
        format!(
            "(g) pad tilted {PAD_TILT_RAD} rad about tool x and z: max relative error of the moment vs K theta sum(r^2)"
        ),
        worst,
        0.0,
        TILT_MOMENT_REL_TOL,
    )])
}
