//! The analytic dynamics of `assets/rpy6.urdf` checked against identities
//! and independent formulas: CRBA against RNEA, forward
//! against inverse dynamics, the mass matrix against body-by-body kinetic
//! energy, the Coriolis terms against derivatives of M, gravity against the
//! potential energy, and hand-computed gravity torques.

use dynimp::dynamics::{
    DynamicsError, bias, forward_dynamics, gravity_torque, kinetic_energy, mass_matrix,
    potential_energy, rnea,
};
use dynimp::kinematics::forward_kinematics;
use dynimp::math::{SplitMix64, Vec3};
use dynimp::model::{Arm, JointMat, JointVec};

use crate::support::arm;

/// Gravity acceleration (m/s^2), along world -z.
const G_M_S2: f64 = 9.81;
/// Relative agreement of RNEA with `M a + h`, relative to the torque scale
/// `max(|M a|_inf, |h|_inf, 1 N m)`.
const RNEA_VS_CRBA_REL_TOL: f64 = 1e-12;
/// Relative agreement of forward-then-inverse dynamics with the torque given.
const ROUND_TRIP_REL_TOL: f64 = 1e-10;
/// Relative agreement of `0.5 v^T M v` with the body-by-body kinetic energy.
const KINETIC_ENERGY_REL_TOL: f64 = 1e-12;
/// Absolute tolerance (N m) of torques exactly zero or computed by hand.
const TORQUE_ABS_TOL_NM: f64 = 1e-12;
/// Step (rad) of the central differences of M and V.
const FD_STEP_RAD: f64 = 1e-6;
/// Tolerance (N m) of quantities derived by central differences.
const FD_TOL_NM: f64 = 1e-8;
/// Random states checked per test.
const SAMPLES: usize = 500;

fn gravity() -> Vec3 {
    Vec3::new(0.0, 0.0, -G_M_S2)
}

fn random_vec(rng: &mut SplitMix64, bound: f64) -> JointVec<6> {
    JointVec::from_fn(|_, _| rng.range(-bound, bound))
}

fn inf_norm(x: &JointVec<6>) -> f64 {
    x.amax()
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    let arm = arm();
    let mut rng = SplitMix64::new(1);
    let mut min_eig = f64::INFINITY;
    for _ in 0..SAMPLES {
        let q = random_vec(&mut rng, std::f64::consts::PI);
        let m = mass_matrix(&arm, &q);
        assert_eq!(m, m.transpose(), "M not symmetric at q = {q:?}");
        let eig = m.symmetric_eigenvalues().min();
        assert!(eig > 0.0, "M not positive-definite at q = {q:?}: {eig}");
        min_eig = min_eig.min(eig);
    }
    println!("smallest eigenvalue of M over {SAMPLES} samples: {min_eig:.3e} kg m^2");
}

#[test]
fn rnea_equals_mass_matrix_times_acceleration_plus_bias() {
    let arm = arm();
    let mut rng = SplitMix64::new(2);
    let mut worst = 0.0f64;
    for _ in 0..SAMPLES {
        let q = random_vec(&mut rng, std::f64::consts::PI);
        let v = random_vec(&mut rng, 2.0);
        let a = random_vec(&mut rng, 5.0);
        let ma = mass_matrix(&arm, &q) * a;
        let h = bias(&arm, &q, &v, &gravity());
        let tau = rnea(&arm, &q, &v, &a, &gravity());
        let scale = inf_norm(&ma).max(inf_norm(&h)).max(1.0);
        let err = inf_norm(&(tau - ma - h)) / scale;
        worst = worst.max(err);
        assert!(
            err < RNEA_VS_CRBA_REL_TOL,
            "q = {q:?}: relative error {err:e}"
        );
    }
    println!("rnea vs M a + h: worst relative error {worst:.2e}");
}

#[test]
fn forward_then_inverse_dynamics_round_trips() {
    let arm = arm();
    let mut rng = SplitMix64::new(3);
    let mut worst = 0.0f64;
    for k in 0..SAMPLES {
        let q = random_vec(&mut rng, std::f64::consts::PI);
        let v = random_vec(&mut rng, 2.0);
        let tau = random_vec(&mut rng, 20.0);
        let with_friction = k % 2 == 1;
        let a = forward_dynamics(&arm, &q, &v, &tau, &gravity(), with_friction).unwrap();
        let mut back = rnea(&arm, &q, &v, &a, &gravity());
        if with_friction {
            back += arm.friction_torque(&v);
        }
        let err = inf_norm(&(back - tau)) / inf_norm(&tau).max(1.0);
        worst = worst.max(err);
        assert!(
            err < ROUND_TRIP_REL_TOL,
            "q = {q:?}: relative error {err:e}"
        );
    }
    println!("forward then inverse dynamics: worst relative error {worst:.2e}");
}

#[test]
fn forward_dynamics_rejects_non_finite_input() {
    let arm = arm();
    let mut v = JointVec::<6>::zeros();
    v[3] = f64::NAN;
    let err = forward_dynamics(
        &arm,
        &JointVec::zeros(),
        &v,
        &JointVec::zeros(),
        &gravity(),
        true,
    )
    .unwrap_err();
    assert!(matches!(
        err,
        DynamicsError::NonFinite {
            quantity: "v",
            index: 3,
            ..
        }
    ));
    assert!(err.to_string().contains("v[3] = NaN"), "{err}");
}

/// Kinetic energy body by body from the world poses: body i's angular velocity
/// is `sum_{j<=i} a_j v_j` and its CoM velocity `sum_{j<=i} a_j x (c_i - o_j) v_j`.
fn body_kinetic_energy(arm: &Arm, q: &JointVec<6>, v: &JointVec<6>) -> f64 {
    let poses = forward_kinematics(arm, q);
    let mut energy = 0.0;
    for i in 0..6 {
        let x = poses.bodies[i];
        let body = &arm.joints[i].body;
        let c = x.rotation * body.com + x.translation;
        let mut w = Vec3::zeros();
        let mut v_c = Vec3::zeros();
        for j in 0..=i {
            w += poses.axes_w[j] * v[j];
            v_c += poses.axes_w[j].cross(&(c - poses.bodies[j].translation)) * v[j];
        }
        let w_body = x.rotation.transpose() * w;
        energy +=
            0.5 * body.mass * v_c.norm_squared() + 0.5 * w_body.dot(&(body.inertia_com * w_body));
    }
    energy
}

#[test]
fn mass_matrix_gives_the_body_by_body_kinetic_energy() {
    let arm = arm();
    let mut rng = SplitMix64::new(4);
    for _ in 0..SAMPLES {
        let q = random_vec(&mut rng, std::f64::consts::PI);
        let v = random_vec(&mut rng, 2.0);
        let expected = body_kinetic_energy(&arm, &q, &v);
        let from_m = 0.5 * v.dot(&(mass_matrix(&arm, &q) * v));
        let from_library = kinetic_energy(&arm, &q, &v);
        for (name, got) in [("0.5 v^T M v", from_m), ("kinetic_energy", from_library)] {
            let err = (got - expected).abs() / expected;
            assert!(
                err < KINETIC_ENERGY_REL_TOL,
                "{name} at q = {q:?}: {got} vs {expected} J"
            );
        }
    }
}

/// `dM/dq_k` by central differences.
fn mass_matrix_derivative(arm: &Arm, q: &JointVec<6>, k: usize) -> JointMat<6> {
    let mut dq = JointVec::<6>::zeros();
    dq[k] = FD_STEP_RAD;
    (mass_matrix(arm, &(q + dq)) - mass_matrix(arm, &(q - dq))) / (2.0 * FD_STEP_RAD)
}

#[test]
fn coriolis_terms_match_derivatives_of_the_mass_matrix() {
    // Lagrange: C(q, v) v = dM/dt v - 0.5 d/dq (v^T M v), with dM/dt = sum_k dM/dq_k v_k.
    let arm = arm();
    let mut rng = SplitMix64::new(5);
    for _ in 0..50 {
        let q = random_vec(&mut rng, std::f64::consts::PI);
        let v = random_vec(&mut rng, 2.0);
        let dm: Vec<JointMat<6>> = (0..6)
            .map(|k| mass_matrix_derivative(&arm, &q, k))
            .collect();
        let m_dot: JointMat<6> = (0..6).map(|k| dm[k] * v[k]).sum();
        let grad = JointVec::<6>::from_fn(|k, _| 0.5 * v.dot(&(dm[k] * v)));
        let expected = m_dot * v - grad;
        let coriolis = bias(&arm, &q, &v, &gravity()) - gravity_torque(&arm, &q, &gravity());
        let err = inf_norm(&(coriolis - expected));
        assert!(err < FD_TOL_NM, "q = {q:?}: C v off by {err:e} N m");
    }
}

#[test]
fn gravity_torque_is_the_gradient_of_potential_energy() {
    let arm = arm();
    let mut rng = SplitMix64::new(6);
    for _ in 0..100 {
        let q = random_vec(&mut rng, std::f64::consts::PI);
        let g = gravity_torque(&arm, &q, &gravity());
        for k in 0..6 {
            let mut dq = JointVec::<6>::zeros();
            dq[k] = FD_STEP_RAD;
            let dv = (potential_energy(&arm, &(q + dq), &gravity())
                - potential_energy(&arm, &(q - dq), &gravity()))
                / (2.0 * FD_STEP_RAD);
            assert!(
                (g[k] - dv).abs() < FD_TOL_NM,
                "q = {q:?}, joint {k}: {} vs {dv}",
                g[k]
            );
        }
    }
}

#[test]
fn gravity_torque_vanishes_with_the_arm_upright() {
    let arm = arm();
    let g = gravity_torque(&arm, &JointVec::zeros(), &gravity());
    assert!(inf_norm(&g) < TORQUE_ABS_TOL_NM, "g(0) = {g:?}");
}

#[test]
fn gravity_torque_with_the_upper_arm_horizontal_matches_hand_computation() {
    // Table 3: link lengths (m) and masses (kg); the URDF puts each CoM at mid-length.
    const L: [f64; 6] = [0.175, 0.2, 0.18, 0.105, 0.07, 0.174];
    const M: [f64; 6] = [2.717, 1.231, 1.498, 0.821, 0.807, 0.900];
    // q2 = pi/2 turns links 2..6 about +x from +z to -y: every joint from 2 on
    // lies on a horizontal line, CoM k at distance d_k(j) from joint j. A weight
    // m g at horizontal lever d about an x axis gives dV/dq = -m g d.
    let lever = |j: usize, k: usize| L[j..k].iter().sum::<f64>() + 0.5 * L[k];
    let x_axis_torque = |j: usize| -G_M_S2 * (j..6).map(|k| M[k] * lever(j, k)).sum::<f64>();
    // Joints 1 and 6 have vertical axes and joint 4's axis runs through the
    // CoMs of links 4..6: no torque about them.
    let expected = JointVec::<6>::from_column_slice(&[
        0.0,
        x_axis_torque(1),
        x_axis_torque(2),
        0.0,
        x_axis_torque(4),
        0.0,
    ]);
    let mut q = JointVec::<6>::zeros();
    q[1] = std::f64::consts::FRAC_PI_2;
    let g = gravity_torque(&arm(), &q, &gravity());
    assert!(
        inf_norm(&(g - expected)) < TORQUE_ABS_TOL_NM,
        "g = {g:?}, expected {expected:?}"
    );
    // The shoulder's lever sum written out by hand: 18.7375 N m.
    let shoulder =
        -G_M_S2 * (1.231 * 0.1 + 1.498 * 0.29 + 0.821 * 0.4325 + 0.807 * 0.52 + 0.9 * 0.642);
    assert!(
        (expected[1] - shoulder).abs() < TORQUE_ABS_TOL_NM,
        "{}",
        expected[1]
    );
}
