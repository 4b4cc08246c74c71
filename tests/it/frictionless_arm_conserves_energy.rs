//! RK4 integration of the analytic forward dynamics:
//! without friction or torque the arm's total energy stays constant; with the
//! URDF's joint friction it can only decrease.

use dynimp::dynamics::{JointState, kinetic_energy, potential_energy, rk4_step};
use dynimp::math::Vec3;
use dynimp::model::{Arm, JointVec};

use crate::support::arm;

/// Integration step (s).
const DT_S: f64 = 1e-4;
/// Simulated time (s).
const DURATION_S: f64 = 1.0;
/// Allowed drift of the total energy, as a fraction of the peak kinetic energy.
const ENERGY_DRIFT_REL_TOL: f64 = 1e-8;
/// Round-off allowance (J) on "energy never increases" with friction.
const ENERGY_ROUND_OFF_J: f64 = 1e-12;

fn gravity() -> Vec3 {
    Vec3::new(0.0, 0.0, -9.81)
}

/// A bent pose away from singularities and limits (rad).
fn bent_pose() -> JointVec<6> {
    JointVec::from_column_slice(&[0.3, 0.8, -1.2, 0.5, 0.9, -0.4])
}

fn total_energy(arm: &Arm, s: &JointState<6>) -> f64 {
    kinetic_energy(arm, &s.q, &s.v) + potential_energy(arm, &s.q, &gravity())
}

/// Integrates from rest at the bent pose with zero torque; returns the energy
/// at every step and the peak kinetic energy (J).
fn fall(arm: &Arm, friction: bool) -> (Vec<f64>, f64) {
    let zero_torque = |_: f64, _: &JointVec<6>, _: &JointVec<6>| JointVec::<6>::zeros();
    let mut state = JointState {
        q: bent_pose(),
        v: JointVec::zeros(),
    };
    let steps = (DURATION_S / DT_S).round() as usize;
    let mut energies = vec![total_energy(arm, &state)];
    let mut peak_kinetic = 0.0f64;
    for k in 0..steps {
        state = rk4_step(
            arm,
            k as f64 * DT_S,
            &state,
            zero_torque,
            &gravity(),
            friction,
            DT_S,
        )
        .unwrap();
        energies.push(total_energy(arm, &state));
        peak_kinetic = peak_kinetic.max(kinetic_energy(arm, &state.q, &state.v));
    }
    (energies, peak_kinetic)
}

#[test]
fn frictionless_arm_falling_from_a_bent_pose_conserves_energy() {
    let arm = arm();
    let (energies, peak_kinetic) = fall(&arm, false);
    let drift = energies
        .iter()
        .map(|e| (e - energies[0]).abs())
        .fold(0.0, f64::max);
    println!(
        "peak kinetic energy {peak_kinetic:.4} J, max energy drift {drift:.3e} J ({:.2e} of peak)",
        drift / peak_kinetic
    );
    // The arm really falls: a conserved energy of a resting arm proves nothing.
    assert!(peak_kinetic > 1.0, "peak kinetic energy {peak_kinetic} J");
    assert!(
        drift < ENERGY_DRIFT_REL_TOL * peak_kinetic,
        "drift {drift:e} J vs peak kinetic {peak_kinetic} J"
    );
}

#[test]
fn joint_friction_only_dissipates_energy() {
    let arm = arm();
    let (energies, _) = fall(&arm, true);
    for (k, w) in energies.windows(2).enumerate() {
        assert!(
            w[1] <= w[0] + ENERGY_ROUND_OFF_J,
            "energy rose at step {k}: {} -> {} J",
            w[0],
            w[1]
        );
    }
    let lost = energies[0] - energies.last().unwrap();
    println!("energy dissipated by joint friction in {DURATION_S} s: {lost:.4} J");
    assert!(lost > 0.0);
}
