//! Bad physics input gets an error naming the quantity and its value.

use dynimp::model::JointVec;
use dynimp::physics::WallMotion;
use dynimp::physics::{ContactParams, PhysicsError, PhysicsParams, Wall, WallParams, World};

use crate::support;

fn wall_error(params: WallParams) -> String {
    Wall::new(&params).unwrap_err().to_string()
}

fn assert_names(message: &str, quantity: &str, value: &str) {
    assert!(
        message.contains(quantity) && message.contains(value),
        "'{message}' should name {quantity} and {value}"
    );
}

#[test]
fn negative_stiffness_and_damping() {
    let e = wall_error(WallParams {
        stiffness_n_per_m: -1e5,
        ..WallParams::default()
    });
    assert_names(&e, "wall.stiffness_n_per_m", "-100000");
    let e = wall_error(WallParams {
        damping_n_s_per_m: -3.0,
        ..WallParams::default()
    });
    assert_names(&e, "wall.damping_n_s_per_m", "-3");
}

#[test]
fn zero_normal_and_zero_tilt_axis() {
    let e = wall_error(WallParams {
        normal: [0.0; 3],
        ..WallParams::default()
    });
    assert_names(&e, "wall.normal", "[0.0, 0.0, 0.0]");
    let e = wall_error(WallParams {
        tilt_rad: 0.5,
        tilt_axis: [0.0; 3],
        ..WallParams::default()
    });
    assert_names(&e, "wall.tilt_axis", "[0.0, 0.0, 0.0]");
}

#[test]
fn negative_frequency_and_nan_motion() {
    let motion = |amplitude_m, frequency_hz| WallParams {
        motion: WallMotion {
            amplitude_m,
            frequency_hz,
            phase_rad: 0.0,
        },
        ..WallParams::default()
    };
    assert_names(
        &wall_error(motion(0.05, -1.0)),
        "wall.motion.frequency_hz",
        "-1",
    );
    assert_names(
        &wall_error(motion(f64::NAN, 1.0)),
        "wall.motion.amplitude_m",
        "NaN",
    );
}

#[test]
fn bad_friction_and_physics_settings() {
    let mut p = WallParams::default();
    p.friction.v_dry_m_per_s = 0.0;
    assert_names(&wall_error(p), "wall.friction.v_dry_m_per_s", "0");
    let e = PhysicsParams {
        dt: 0.0,
        ..PhysicsParams::default()
    }
    .validate()
    .unwrap_err()
    .to_string();
    assert_names(&e, "physics.dt", "0");
}

#[test]
fn non_finite_joint_state_and_torque() {
    let model = support::arm();
    let physics = PhysicsParams::default();
    let contact = ContactParams::default();
    let mut q0 = JointVec::<6>::zeros();
    q0[3] = f64::INFINITY;
    let e = World::new(&model, &q0, &JointVec::zeros(), &physics, vec![], &contact)
        .err()
        .unwrap();
    assert_names(&e.to_string(), "q0[3]", "inf");
    // A finite but absurd rate is a run-away, not a state to integrate.
    let mut v0 = JointVec::<6>::zeros();
    v0[2] = 1e3;
    let e = World::new(&model, &JointVec::zeros(), &v0, &physics, vec![], &contact)
        .err()
        .unwrap();
    assert!(matches!(e, PhysicsError::StateOutOfBounds { .. }), "{e}");
    assert_names(&e.to_string(), "v[2]", "1000");

    let q = JointVec::<6>::new(0.1, 0.5, -0.7, 0.3, 0.4, -0.2);
    let mut sim = World::new(&model, &q, &JointVec::zeros(), &physics, vec![], &contact).unwrap();
    let mut tau = JointVec::<6>::zeros();
    tau[4] = f64::NAN;
    assert_names(
        &sim.step(&tau).unwrap_err().to_string(),
        "tau_cmd[4]",
        "NaN",
    );
    // Rejected before reaching Rapier: nothing moved, the next step runs.
    assert_eq!(sim.step_count(), 0);
    assert_eq!(sim.q(), q);
    assert!(sim.step(&JointVec::zeros()).is_ok());
}
