//! The Rapier multibody arm against hand statics and its own force API:
//! gravity held by the virtual-work torque, joint torques equivalent to the
//! tool wrench through J^T, effort clipping, joint friction, and the failure
//! checks (quarantine, penetration).

use dynimp::kinematics::{forward_kinematics, tool_jacobian};
use dynimp::math::{Pose, SplitMix64, Vec3};
use dynimp::model::{Arm, JointVec};
use dynimp::physics::{ContactMaterial, FrictionParams};
use dynimp::physics::{
    ContactParams, PhysicsError, PhysicsParams, SignedDistance, Surface, Wall, WallParams, World,
};

use crate::support::arm as model;

/// Residual joint acceleration when holding gravity, relative to the free-fall one.
const HOLD_REL_TOL: f64 = 1e-9;
/// Agreement of two one-step accelerations reached by different force paths (relative).
const SAME_STEP_REL_TOL: f64 = 1e-10;

const G: f64 = 9.81;

/// Holding torque by virtual work: tau_i = sum_{j >= i} m_j g (a_i x (c_j - p_i)).z.
fn hand_gravity_torque(model: &Arm, q: &JointVec<6>) -> JointVec<6> {
    let poses = forward_kinematics(model, q);
    JointVec::from_fn(|i, _| {
        (i..6)
            .map(|j| {
                let body = &model.joints[j].body;
                let c = poses.bodies[j].transform_point(&body.com);
                let lever = c - poses.bodies[i].translation;
                body.mass * G * poses.axes_w[i].cross(&lever).z
            })
            .sum()
    })
}

fn sim(model: &Arm, q: &JointVec<6>, v: &JointVec<6>, surfaces: Vec<Box<dyn Surface>>) -> World {
    World::new(
        model,
        q,
        v,
        &PhysicsParams::default(),
        surfaces,
        &ContactParams::default(),
    )
    .unwrap()
}

/// The one-step joint acceleration (v1 - v0) / dt (rad/s^2).
fn one_step_accel(sim: &mut World, tau: &JointVec<6>) -> JointVec<6> {
    let v0 = sim.v();
    sim.step(tau).unwrap();
    (sim.v() - v0) / sim.params().dt
}

fn random_q(rng: &mut SplitMix64) -> JointVec<6> {
    JointVec::from_fn(|_, _| rng.range(-2.5, 2.5))
}

/// Agreement of a reported time with the step's time (s).
const TIME_TOL_S: f64 = 1e-15;
/// Agreement of a reported penetration with the set depth (m).
const DEPTH_TOL_M: f64 = 1e-12;

#[test]
fn virtual_work_gravity_torque_holds_the_arm() {
    let m = model();
    let mut rng = SplitMix64::new(11);
    for _ in 0..20 {
        let q = random_q(&mut rng);
        let free = one_step_accel(
            &mut sim(&m, &q, &JointVec::zeros(), vec![]),
            &JointVec::zeros(),
        );
        let held = one_step_accel(
            &mut sim(&m, &q, &JointVec::zeros(), vec![]),
            &hand_gravity_torque(&m, &q),
        );
        assert!(free.norm() > 1.0, "gravity must act: {free:?}");
        assert!(
            held.norm() < HOLD_REL_TOL * free.norm(),
            "q {q:?}: held {held:?}"
        );
    }
}

/// A wall the pad is pressed into by `depth` at the tool origin (its surface
/// `depth` before the tool origin along tool +y), tilted by `tilt` about tool x,
/// so the contact has a force and a moment.
fn wall_at_pad(m: &Arm, q: &JointVec<6>, depth: f64, tilt: f64) -> Wall {
    let x_wt = forward_kinematics(m, q).tool;
    let y = x_wt.rotation.column(1).into_owned();
    let x = x_wt.rotation.column(0).into_owned();
    let p = x_wt.translation - y * depth;
    Wall::new(&WallParams {
        point_m: p.into(),
        normal: (-y).into(),
        tilt_rad: tilt,
        tilt_axis: x.into(),
        tilt_pivot_m: Some(p.into()),
        ..WallParams::default()
    })
    .unwrap()
}

#[test]
fn contact_wrench_and_joint_torques_agree_through_the_jacobian() {
    let m = model();
    let mut rng = SplitMix64::new(5);
    for _ in 0..10 {
        let q = random_q(&mut rng);
        let g = hand_gravity_torque(&m, &q);
        let mut pressed = sim(
            &m,
            &q,
            &JointVec::zeros(),
            vec![Box::new(wall_at_pad(&m, &q, 1e-4, 1e-3))],
        );
        let c = pressed.contact().clone();
        assert_eq!(c.n_contact, 35);
        assert!(
            c.wrench_world.moment.norm() > 1e-3,
            "a tilted press has a moment"
        );
        // The surfaces' wrench on the pad about the tool origin is minus the sensor's.
        let mut w = nalgebra::Vector6::zeros();
        w.fixed_rows_mut::<3>(0).copy_from(&(-c.wrench_world.force));
        w.fixed_rows_mut::<3>(3)
            .copy_from(&(-c.wrench_world.moment));
        let tau_equiv = tool_jacobian(&m, &q).transpose() * w;
        let a_contact = one_step_accel(&mut pressed, &g);
        let a_torque = one_step_accel(
            &mut sim(&m, &q, &JointVec::zeros(), vec![]),
            &(g + tau_equiv),
        );
        assert!(
            (a_contact - a_torque).norm() < SAME_STEP_REL_TOL * a_torque.norm(),
            "{a_contact:?} vs {a_torque:?}"
        );
    }
}

#[test]
fn commands_are_clipped_to_the_effort_limits() {
    let m = model();
    let q = JointVec::<6>::new(0.2, 0.4, -0.3, 0.1, 0.5, 0.0);
    let mut over = sim(&m, &q, &JointVec::zeros(), vec![]);
    let cmd = JointVec::<6>::new(100.0, -1.0, 2.0, 0.0, -25.0, 0.5);
    let v0 = over.v();
    let report = over.step(&cmd).unwrap();
    assert!(report.clipped);
    assert_eq!(
        report.tau_clipped,
        JointVec::<6>::new(60.0, -1.0, 2.0, 0.0, -20.0, 0.5)
    );
    let a_over = (over.v() - v0) / over.params().dt;
    let a_limit = one_step_accel(
        &mut sim(&m, &q, &JointVec::zeros(), vec![]),
        &report.tau_clipped,
    );
    assert_eq!(a_over, a_limit);
    assert!(!over.step(&JointVec::zeros()).unwrap().clipped);
    assert_eq!(over.clipped_steps(), 1);
}

#[test]
fn joint_friction_is_the_models_torque() {
    let m = model();
    let mut frictionless = m.clone();
    for j in frictionless.joints.iter_mut() {
        j.damping = 0.0;
        j.friction = 0.0;
    }
    let q = JointVec::<6>::new(0.3, -0.6, 1.1, 0.4, -0.8, 0.2);
    let v = JointVec::<6>::new(0.5, -1.0, 0.005, 2.0, -0.3, 1.5);
    let tau = hand_gravity_torque(&m, &q);
    let friction = m.friction_torque(&v);
    assert!(friction.norm() > 0.05);
    let a_with = one_step_accel(&mut sim(&m, &q, &v, vec![]), &(tau + friction));
    let a_without = one_step_accel(&mut sim(&frictionless, &q, &v, vec![]), &tau);
    assert!(
        (a_with - a_without).norm() < SAME_STEP_REL_TOL * a_without.norm(),
        "{a_with:?} vs {a_without:?}"
    );
}

/// A broken surface whose velocity is NaN: its contact forces are NaN.
struct NanSurface(ContactMaterial);

impl Surface for NanSurface {
    fn name(&self) -> &str {
        "nan"
    }

    fn signed_distance(&self, p_w: &Vec3, _t: f64) -> SignedDistance {
        SignedDistance {
            distance_m: -1e-4,
            closest_w: *p_w,
            normal_w: Vec3::y(),
            velocity_w: Vec3::new(f64::NAN, 0.0, 0.0),
        }
    }

    fn pose(&self, _t: f64) -> Pose {
        Pose::identity()
    }

    fn material(&self) -> &ContactMaterial {
        &self.0
    }
}

#[test]
fn rapier_quarantine_stops_the_run_instead_of_freezing_the_arm() {
    let m = model();
    let material = ContactMaterial {
        stiffness_n_per_m: 1e5,
        damping_n_s_per_m: 300.0,
        friction: FrictionParams::default(),
    };
    let q = JointVec::<6>::new(0.1, 0.5, -0.7, 0.3, 0.4, -0.2);
    let mut s = sim(
        &m,
        &q,
        &JointVec::zeros(),
        vec![Box::new(NanSurface(material))],
    );
    let e = s.step(&JointVec::zeros()).unwrap_err();
    match &e {
        PhysicsError::Quarantined { time_s, step, body } => {
            assert_eq!(*step, 1);
            assert!((time_s - 1e-4).abs() < TIME_TOL_S);
            assert!(body.contains("link6"), "{body}");
        }
        other => panic!("expected a quarantine, got {other}"),
    }
    assert!(matches!(
        s.step(&JointVec::zeros()),
        Err(PhysicsError::Halted { .. })
    ));
    assert!(s.q().iter().all(|x| x.is_finite()));
}

#[test]
fn deep_penetration_stops_the_run() {
    let m = model();
    let q = JointVec::<6>::new(0.1, 0.5, -0.7, 0.3, 0.4, -0.2);
    let e = World::new(
        &m,
        &q,
        &JointVec::zeros(),
        &PhysicsParams::default(),
        vec![Box::new(wall_at_pad(&m, &q, 0.02, 0.0))],
        &ContactParams::default(),
    )
    .err()
    .unwrap();
    match e {
        PhysicsError::Penetration {
            depth_m,
            limit_m,
            step,
            ..
        } => {
            assert!((depth_m - 0.02).abs() < DEPTH_TOL_M);
            assert_eq!(limit_m, 0.01);
            assert_eq!(step, 0);
        }
        other => panic!("expected a penetration error, got {other}"),
    }
}

/// Agreement of Rapier's link frames with the model's forward kinematics (m, or rad).
const FRAME_TOL: f64 = 1e-12;

#[test]
fn rapier_link_frames_are_the_models_body_frames() {
    let m = model();
    let q = JointVec::<6>::new(0.3, -0.6, 1.1, 0.4, -0.8, 0.2);
    let v = JointVec::<6>::new(0.5, -1.0, 0.7, 2.0, -0.3, 1.5);
    let mut s = sim(&m, &q, &v, vec![]);
    for _ in 0..300 {
        s.step(&JointVec::from_element(0.5)).unwrap();
    }
    let fk = forward_kinematics(&m, &s.q());
    let rapier = s.poses();
    for i in 0..6 {
        assert!((rapier.bodies[i].rotation - fk.bodies[i].rotation).norm() < FRAME_TOL);
        assert!((rapier.bodies[i].translation - fk.bodies[i].translation).norm() < FRAME_TOL);
        assert!((rapier.axes_w[i] - fk.axes_w[i]).norm() < FRAME_TOL);
    }
    assert!((rapier.tool.translation - fk.tool.translation).norm() < FRAME_TOL);
    assert!((s.q() - q).norm() > 0.1, "the arm moved");
}
