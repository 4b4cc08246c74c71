//! `rk4_step` is the classical fourth-order Runge-Kutta method, including its
//! time argument: with a torque that varies in time and with the state, the
//! error after a fixed time falls 16-fold when the step is halved. A stage
//! evaluated at the wrong time or state would drop the order to 1 or 2.
//! Joint friction is off: its smoothed sign (slope N / 0.01 rad/s) on the
//! light wrist is stiff at the coarse steps, outside RK4's asymptotic regime.

use dynimp::dynamics::{JointState, rk4_step};
use dynimp::math::Vec3;
use dynimp::model::{Arm, JointVec};

use crate::support;

/// Simulated time (s).
const DURATION_S: f64 = 0.2;
/// Coarsest step (s); the others are halvings of it.
const COARSE_DT_S: f64 = 2e-3;
/// Step (s) of the reference solution.
const REFERENCE_DT_S: f64 = 5e-5;
/// Allowed deviation of the observed order from 4.
const ORDER_TOL: f64 = 0.3;

fn integrate(arm: &Arm, dt: f64) -> JointState<6> {
    let gravity = Vec3::new(0.0, 0.0, -9.81);
    // A smooth torque depending on time and state: a drive plus joint damping.
    let tau = |t: f64, q: &JointVec<6>, v: &JointVec<6>| {
        JointVec::<6>::from_fn(|i, _| 3.0 * (5.0 * t + i as f64).sin() - 0.5 * q[i] - 0.2 * v[i])
    };
    let mut state = JointState {
        q: JointVec::from_column_slice(&[0.3, 0.8, -1.2, 0.5, 0.9, -0.4]),
        v: JointVec::from_column_slice(&[0.5, -0.4, 0.3, 1.0, -0.6, 0.8]),
    };
    let steps = (DURATION_S / dt).round() as usize;
    for k in 0..steps {
        state = rk4_step(arm, k as f64 * dt, &state, tau, &gravity, false, dt).unwrap();
    }
    state
}

/// Observed convergence orders `log2(e(dt) / e(dt / 2))` of successive halvings.
fn orders(errors: &[f64]) -> Vec<f64> {
    errors.windows(2).map(|p| (p[0] / p[1]).log2()).collect()
}

#[test]
fn rk4_error_falls_with_the_fourth_power_of_the_step() {
    let arm = support::arm();
    let reference = integrate(&arm, REFERENCE_DT_S);
    let runs: Vec<JointState<6>> = [COARSE_DT_S, COARSE_DT_S / 2.0, COARSE_DT_S / 4.0]
        .iter()
        .map(|&dt| integrate(&arm, dt))
        .collect();
    let q_errors: Vec<f64> = runs.iter().map(|s| (s.q - reference.q).amax()).collect();
    let v_errors: Vec<f64> = runs.iter().map(|s| (s.v - reference.v).amax()).collect();
    println!("q errors (rad) {q_errors:?}, v errors (rad/s) {v_errors:?}");
    for (name, errors) in [("q", &q_errors), ("v", &v_errors)] {
        for order in orders(errors) {
            assert!(
                (order - 4.0).abs() < ORDER_TOL,
                "{name}: observed order {order:.2}, errors {errors:?}"
            );
        }
    }
}
