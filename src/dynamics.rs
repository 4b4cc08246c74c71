//! Analytic rigid-body dynamics of the serial arm, independent of Rapier
//! (the paper's equations of motion, Section 5.1):
//!
//! ```text
//! M(q) a + C(q, v) v + g(q) + D v + N sgn(v) = tau
//! ```
//!
//! with `q`, `v`, `a` the joint angles (rad), rates (rad/s) and accelerations
//! (rad/s^2), `tau` the joint torques (N m), `M` the mass matrix (kg m^2),
//! `h = C v + g` the bias (N m, no friction) and `D v + N sgn(v)` the joint
//! friction, which [`RobotModel::friction_torque`] reports separately. The
//! sign is regularised as `sgn(v) ~ tanh(v / FRICTION_SIGN_VELOCITY_RAD_S)`
//! with [`crate::model::FRICTION_SIGN_VELOCITY_RAD_S`] = 0.01 rad/s, so the dry
//! torque is smooth through v = 0 (no stick phase is modelled).
//!
//! Two independent algorithms, both on fixed-size nalgebra types without heap
//! allocation, read the same immutable [`RobotModel`]:
//! - [`rnea`], recursive Newton-Euler (`tau = M a + h`), from which [`bias`]
//!   follows with `a = 0`; [`gravity_torque`], its `v = a = 0` case, has
//!   its own cheaper pass over the subtrees' centres of mass;
//! - [`mass_matrix`], the composite-rigid-body algorithm.
//!
//! Both work in world axes on the poses of [`forward_kinematics`], so no
//! per-joint frame changes are needed: joint i's axis `a_i` passes through
//! body i's origin `o_i`. Gravity enters as the world acceleration vector
//! `gravity_w` (m/s^2, e.g. `(0, 0, -9.81)`), not as a magnitude.

use crate::kinematics::{ChainPoses, forward_kinematics};
use crate::math::{Mat3, Vec3};
use crate::model::{JointMat, JointVec, RobotModel};

/// Joint position and velocity of the arm at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointState<const N: usize> {
    /// Joint angles (rad).
    pub q: JointVec<N>,
    /// Joint rates (rad/s).
    pub v: JointVec<N>,
}

/// Why forward dynamics could not be evaluated.
#[derive(Debug, thiserror::Error)]
pub enum DynamicsError {
    /// An input entry that is NaN or infinite.
    #[error("{quantity}[{index}] = {value} is not finite")]
    NonFinite {
        /// Which input (`q`, `v`, `tau`, `gravity_w`).
        quantity: &'static str,
        /// Entry index.
        index: usize,
        /// The value given.
        value: f64,
    },
    /// The mass matrix has no Cholesky factor (a degenerate model, e.g. two
    /// coaxial joints with nothing between them).
    #[error("the mass matrix at q = {q:?} rad is not positive-definite")]
    MassMatrixNotPositiveDefinite {
        /// The joint angles (rad).
        q: Vec<f64>,
    },
}

/// Recursive Newton-Euler inverse dynamics: `tau = M(q) a + C(q, v) v + g(q)`
/// (N m), without friction.
///
/// Forward pass (world axes, base at rest, gravity as a fictitious upward
/// acceleration `-gravity_w` of the base): `w_i = w_p + a_i v_i`,
/// `w'_i = w'_p + a_i a_i + w_p x a_i v_i`, origin acceleration
/// `o''_i = o''_p + w'_p x r + w_p x (w_p x r)` with `r = o_i - o_p`.
/// Each body needs the force `f = m c''` and the moment about its origin
/// `n = I w' + w x I w + c x f` (`c` the CoM offset). Backward pass: each
/// joint carries its subtree's `f` and `n` (about `o_i`); `tau_i = a_i . n_i`.
pub fn rnea<const N: usize>(
    model: &RobotModel<N>,
    q: &JointVec<N>,
    v: &JointVec<N>,
    a: &JointVec<N>,
    gravity_w: &Vec3,
) -> JointVec<N> {
    rnea_from(model, &forward_kinematics(model, q), v, a, gravity_w)
}

/// [`rnea`] on the poses `forward_kinematics(model, q)` already computed.
pub fn rnea_from<const N: usize>(
    model: &RobotModel<N>,
    poses: &ChainPoses<N>,
    v: &JointVec<N>,
    a: &JointVec<N>,
    gravity_w: &Vec3,
) -> JointVec<N> {
    let mut force = [Vec3::zeros(); N];
    let mut moment = [Vec3::zeros(); N];

    // Forward pass: body velocities and accelerations, and each body's own wrench.
    let mut w = Vec3::zeros();
    let mut w_dot = Vec3::zeros();
    let mut acc_origin = -gravity_w;
    let mut o_prev = Vec3::zeros();
    for i in 0..N {
        let axis = poses.axes_w[i];
        let o = poses.bodies[i].translation;
        let r = o - o_prev;
        acc_origin += w_dot.cross(&r) + w.cross(&w.cross(&r));
        let w_joint = axis * v[i];
        w_dot += axis * a[i] + w.cross(&w_joint);
        w += w_joint;

        // Newton in world axes; Euler in body axes, where the inertia is constant.
        let rotation = &poses.bodies[i].rotation;
        let body = &model.joints[i].body;
        let c = rotation * body.com;
        let acc_com = acc_origin + w_dot.cross(&c) + w.cross(&w.cross(&c));
        force[i] = acc_com * body.mass;
        let w_b = rotation.tr_mul(&w);
        let w_dot_b = rotation.tr_mul(&w_dot);
        let euler_b = body.inertia_com * w_dot_b + w_b.cross(&(body.inertia_com * w_b));
        moment[i] = rotation * euler_b + c.cross(&force[i]);
        o_prev = o;
    }

    // Backward pass: subtree wrenches about each joint origin, projected on the axis.
    let mut tau = JointVec::<N>::zeros();
    let mut f_child = Vec3::zeros();
    let mut n_child = Vec3::zeros();
    let mut o_child = Vec3::zeros();
    for i in (0..N).rev() {
        let o = poses.bodies[i].translation;
        let n = moment[i] + n_child + (o_child - o).cross(&f_child);
        f_child += force[i];
        n_child = n;
        o_child = o;
        tau[i] = poses.axes_w[i].dot(&n);
    }
    tau
}

/// Joint-space mass matrix `M(q)` (kg m^2, symmetric positive-definite) by
/// the composite-rigid-body algorithm.
///
/// The composite of bodies i..N is kept about the world origin as mass `m`,
/// first moment `h = sum m_k c_k` (kg m) and rotational inertia
/// `I_O = sum R I_k R^T - m_k [c_k]x^2` (kg m^2), which simply add. A unit
/// rate of joint i moves it with the twist `w = a_i`, `v_O = o_i x a_i`, so
/// its momentum is `p = m v_O + w x h` and its angular momentum about the
/// origin `L_O = h x v_O + I_O w`. Joint j <= i carries the moment about
/// its axis `M_ji = a_j . (L_O - o_j x p) = a_j . L_O + (o_j x a_j) . p`,
/// the power product of joint j's unit twist with that momentum.
pub fn mass_matrix<const N: usize>(model: &RobotModel<N>, q: &JointVec<N>) -> JointMat<N> {
    mass_matrix_from(model, &forward_kinematics(model, q))
}

/// [`mass_matrix`] on the poses `forward_kinematics(model, q)` already computed.
pub fn mass_matrix_from<const N: usize>(
    model: &RobotModel<N>,
    poses: &ChainPoses<N>,
) -> JointMat<N> {
    // Linear part at the origin of each joint's unit twist, v_O = o_j x a_j (m/rad).
    let twist_v: [Vec3; N] =
        std::array::from_fn(|j| poses.bodies[j].translation.cross(&poses.axes_w[j]));
    let mut m = 0.0;
    let mut h = Vec3::zeros();
    let mut inertia_o = Mat3::zeros();
    let mut mass_matrix = JointMat::<N>::zeros();
    for i in (0..N).rev() {
        let x = &poses.bodies[i];
        let body = &model.joints[i].body;
        let c = x.transform_point(&body.com);
        m += body.mass;
        h += c * body.mass;
        // Parallel axis to the origin: -m [c]x^2 = m (|c|^2 I - c c^T).
        inertia_o += x.rotation * body.inertia_com * x.rotation.transpose()
            + (Mat3::identity() * c.norm_squared() - c * c.transpose()) * body.mass;

        let a_i = poses.axes_w[i];
        let v_o = twist_v[i];
        let p = v_o * m + a_i.cross(&h);
        let l_o = h.cross(&v_o) + inertia_o * a_i;
        for j in 0..=i {
            let m_ji = poses.axes_w[j].dot(&l_o) + twist_v[j].dot(&p);
            mass_matrix[(j, i)] = m_ji;
            mass_matrix[(i, j)] = m_ji;
        }
    }
    mass_matrix
}

/// Bias torques `h(q, v) = C(q, v) v + g(q)` (N m), without friction.
pub fn bias<const N: usize>(
    model: &RobotModel<N>,
    q: &JointVec<N>,
    v: &JointVec<N>,
    gravity_w: &Vec3,
) -> JointVec<N> {
    rnea(model, q, v, &JointVec::zeros(), gravity_w)
}

/// Gravity torques `g(q) = dV/dq` (N m): the torques that hold the arm at
/// rest at `q` (equal to [`rnea`] with `v = a = 0`).
pub fn gravity_torque<const N: usize>(
    model: &RobotModel<N>,
    q: &JointVec<N>,
    gravity_w: &Vec3,
) -> JointVec<N> {
    gravity_torque_from(model, &forward_kinematics(model, q), gravity_w)
}

/// [`gravity_torque`] on the poses `forward_kinematics(model, q)` already
/// computed.
///
/// At rest each body only carries its weight `m_k gravity_w` at its CoM
/// `c_k` (world), so joint i holds the moment of its subtree's weight about
/// its origin `o_i`: with the subtree's mass `m = sum_{k>=i} m_k` and first
/// moment `h = sum_{k>=i} m_k c_k` (kg m),
/// `g_i = -a_i . ((h - m o_i) x gravity_w)`. One backward pass, no
/// velocities or inertias (a fraction of the cost of [`rnea`]).
pub fn gravity_torque_from<const N: usize>(
    model: &RobotModel<N>,
    poses: &ChainPoses<N>,
    gravity_w: &Vec3,
) -> JointVec<N> {
    let mut tau = JointVec::<N>::zeros();
    let mut m = 0.0;
    let mut h = Vec3::zeros();
    for i in (0..N).rev() {
        let x = &poses.bodies[i];
        let body = &model.joints[i].body;
        m += body.mass;
        h += x.transform_point(&body.com) * body.mass;
        tau[i] = -poses.axes_w[i].dot(&(h - x.translation * m).cross(gravity_w));
    }
    tau
}

fn check_finite<const N: usize>(
    quantity: &'static str,
    x: &JointVec<N>,
) -> Result<(), DynamicsError> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(DynamicsError::NonFinite {
            quantity,
            index,
            value: x[index],
        }),
        None => Ok(()),
    }
}

/// Forward dynamics `a = M^-1 (tau - h - friction)` (rad/s^2) by Cholesky,
/// with the joint friction of [`RobotModel::friction_torque`] when `friction`
/// is true and none otherwise.
pub fn forward_dynamics<const N: usize>(
    model: &RobotModel<N>,
    q: &JointVec<N>,
    v: &JointVec<N>,
    tau: &JointVec<N>,
    gravity_w: &Vec3,
    friction: bool,
) -> Result<JointVec<N>, DynamicsError> {
    check_finite("q", q)?;
    check_finite("v", v)?;
    check_finite("tau", tau)?;
    check_finite("gravity_w", gravity_w)?;
    let poses = forward_kinematics(model, q);
    let mut rhs = tau - rnea_from(model, &poses, v, &JointVec::zeros(), gravity_w);
    if friction {
        rhs -= model.friction_torque(v);
    }
    let cholesky = mass_matrix_from(model, &poses).cholesky().ok_or_else(|| {
        DynamicsError::MassMatrixNotPositiveDefinite {
            q: q.iter().copied().collect(),
        }
    })?;
    Ok(cholesky.solve(&rhs))
}

/// Kinetic energy (J) summed body by body, `0.5 m |v_c|^2 + 0.5 w . I w`,
/// from the velocity recursion `w_i = w_p + a_i v_i`,
/// `o'_i = o'_p + w_p x (o_i - o_p)` (equal to `0.5 v^T M v`).
pub fn kinetic_energy<const N: usize>(
    model: &RobotModel<N>,
    q: &JointVec<N>,
    v: &JointVec<N>,
) -> f64 {
    let poses = forward_kinematics(model, q);
    let mut w = Vec3::zeros();
    let mut v_origin = Vec3::zeros();
    let mut o_prev = Vec3::zeros();
    let mut energy = 0.0;
    for i in 0..N {
        let o = poses.bodies[i].translation;
        v_origin += w.cross(&(o - o_prev));
        w += poses.axes_w[i] * v[i];
        let rotation = &poses.bodies[i].rotation;
        let body = &model.joints[i].body;
        let v_com = v_origin + w.cross(&(rotation * body.com));
        let w_b = rotation.tr_mul(&w);
        energy += 0.5 * body.mass * v_com.norm_squared() + 0.5 * w_b.dot(&(body.inertia_com * w_b));
        o_prev = o;
    }
    energy
}

/// Gravitational potential energy (J), `V = -sum m_i gravity_w . c_i` with
/// `c_i` the bodies' CoMs in world (zero at the world origin).
pub fn potential_energy<const N: usize>(
    model: &RobotModel<N>,
    q: &JointVec<N>,
    gravity_w: &Vec3,
) -> f64 {
    let poses = forward_kinematics(model, q);
    (0..N)
        .map(|i| {
            let c = poses.bodies[i].transform_point(&model.joints[i].body.com);
            -model.joints[i].body.mass * gravity_w.dot(&c)
        })
        .sum()
}

/// One classical fourth-order Runge-Kutta step of length `dt` (s) of the
/// forward dynamics from `state` at time `t` (s).
///
/// `tau(t, q, v)` gives the joint torques (N m) at each stage, so a
/// time-varying or state-feedback torque is integrated consistently; a
/// zero-order-hold command is a closure that ignores its arguments.
pub fn rk4_step<const N: usize, F>(
    model: &RobotModel<N>,
    t: f64,
    state: &JointState<N>,
    tau: F,
    gravity_w: &Vec3,
    friction: bool,
    dt: f64,
) -> Result<JointState<N>, DynamicsError>
where
    F: Fn(f64, &JointVec<N>, &JointVec<N>) -> JointVec<N>,
{
    let accel = |t: f64, q: &JointVec<N>, v: &JointVec<N>| {
        forward_dynamics(model, q, v, &tau(t, q, v), gravity_w, friction)
    };
    let (q, v) = (state.q, state.v);
    let half = 0.5 * dt;
    let a1 = accel(t, &q, &v)?;
    let (q2, v2) = (q + v * half, v + a1 * half);
    let a2 = accel(t + half, &q2, &v2)?;
    let (q3, v3) = (q + v2 * half, v + a2 * half);
    let a3 = accel(t + half, &q3, &v3)?;
    let (q4, v4) = (q + v3 * dt, v + a3 * dt);
    let a4 = accel(t + dt, &q4, &v4)?;
    let sixth = dt / 6.0;
    Ok(JointState {
        q: q + (v + (v2 + v3) * 2.0 + v4) * sixth,
        v: v + (a1 + (a2 + a3) * 2.0 + a4) * sixth,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::SplitMix64;
    use crate::model::Arm;

    /// Agreement of the two gravity algorithms (N m).
    const GRAVITY_TOL_NM: f64 = 1e-10;

    #[test]
    fn gravity_pass_matches_rnea_at_rest() {
        let arm =
            Arm::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/rpy6.urdf")).unwrap();
        let mut rng = SplitMix64::new(7);
        // A tilted gravity vector exercises every component of the CoMs.
        let gravity_w = Vec3::new(1.5, -2.0, -9.0);
        for _ in 0..50 {
            let q = JointVec::<6>::from_fn(|_, _| rng.range(-3.0, 3.0));
            let zero = JointVec::zeros();
            let by_rnea = rnea(&arm, &q, &zero, &zero, &gravity_w);
            let by_pass = gravity_torque(&arm, &q, &gravity_w);
            assert!(
                (by_pass - by_rnea).amax() < GRAVITY_TOL_NM,
                "q = {q}: {by_pass} vs RNEA {by_rnea}"
            );
        }
    }
}
