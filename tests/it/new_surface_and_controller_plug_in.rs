//! The seams hold: a sphere `Surface`, a joint-space hold `Controller`, a
//! fixed `Reference` and a counting `Recorder`, all written here against the
//! public API alone, run a short simulation, and the world's contact with
//! the sphere equals the penalty law summed by hand over the pad's points.

use dynimp::columns::ColumnGroup;
use dynimp::control::impedance::{Impedance, ImpedanceParams};
use dynimp::control::{Controller, ControllerDiagnostics, ControllerStats, JointTorques, Sensors};
use dynimp::dynamics::gravity_torque_from;
use dynimp::kinematics::{ChainPoses, forward_kinematics};
use dynimp::math::{Mat3, Pose, Vec3};
use dynimp::model::{Arm, JointVec};
use dynimp::physics::{
    ContactMaterial, ContactParams, FrictionParams, N_PAD_POINTS, PhysicsParams, SignedDistance,
    Surface, World,
};
use dynimp::sim::{Recorder, Simulation, StepView};
use dynimp::task::{Reference, TaskTarget};

use crate::support;

/// Agreement of the world's contact force with the hand sum (N): both sum
/// the same 35 products in possibly different order, ~1e-15 relative.
const FORCE_TOL_N: f64 = 1e-10;
/// Physics steps of the short run (10 ms at 1e-4 s).
const STEPS: u64 = 100;
/// Sphere radius (m) and how deep the pad's centre starts inside it (m).
const RADIUS_M: f64 = 0.25;
const START_DEPTH_M: f64 = 2e-4;
/// Total sphere stiffness (N/m), the wall's default.
const STIFFNESS_N_PER_M: f64 = 1e5;

/// A static sphere, written from its formula.
struct Sphere {
    center_w: Vec3,
    radius_m: f64,
    material: ContactMaterial,
}

impl Surface for Sphere {
    fn name(&self) -> &str {
        "sphere"
    }

    fn signed_distance(&self, p_w: &Vec3, _t: f64) -> SignedDistance {
        let d = p_w - self.center_w;
        let normal_w = d.normalize();
        SignedDistance {
            distance_m: d.norm() - self.radius_m,
            closest_w: self.center_w + normal_w * self.radius_m,
            normal_w,
            velocity_w: Vec3::zeros(),
        }
    }

    fn pose(&self, _t: f64) -> Pose {
        Pose::new(Mat3::identity(), self.center_w)
    }

    fn material(&self) -> &ContactMaterial {
        &self.material
    }
}

/// Holds the start configuration: gravity compensation plus a joint PD.
struct Hold {
    model: Arm,
    q0: JointVec<6>,
    updates: u64,
}

impl Controller for Hold {
    fn step(&mut self, sensors: &Sensors, poses: &ChainPoses<6>, _: &TaskTarget) -> JointTorques {
        self.updates += 1;
        let g = gravity_torque_from(&self.model, poses, &Vec3::new(0.0, 0.0, -9.81));
        g + (self.q0 - sensors.q) * 200.0 - sensors.v * 5.0
    }

    fn trace_columns(&self) -> Vec<ColumnGroup> {
        Vec::new()
    }

    fn trace_values(&self, _out: &mut Vec<f64>) {}

    fn diagnostics(&self) -> ControllerDiagnostics {
        ControllerDiagnostics {
            stats: ControllerStats {
                updates: self.updates,
                ik_failures: 0,
                ik_mean_iterations: 0.0,
                ik_max_iterations: 0,
            },
            impedance: Impedance::new(ImpedanceParams::None, [false; 6], None).stats(),
        }
    }
}

/// Stand still.
struct Still(Pose);

impl Reference for Still {
    fn at(&self, _t: f64) -> TaskTarget {
        TaskTarget {
            pose: self.0,
            velocity_w: Vec3::zeros(),
            angular_velocity_w: Vec3::zeros(),
            force_tool: Vec3::zeros(),
            moment_tool: Vec3::zeros(),
        }
    }
}

/// Counts steps and keeps the first state's contact force (N, world).
#[derive(Default)]
struct Log {
    steps: Vec<u64>,
    first_force_w: Option<Vec3>,
    in_contact: Vec<usize>,
}

impl Recorder for Log {
    fn record(&mut self, view: &StepView) {
        self.steps.push(view.step);
        self.in_contact.push(view.world.contact().n_contact);
        self.first_force_w
            .get_or_insert(view.world.contact().wrench_world.force);
    }
}

#[test]
fn a_sphere_and_a_hold_controller_run_through_the_public_api() {
    let model = support::arm();
    let q0 = JointVec::<6>::new(0.0, 0.2, -0.85, 0.0, -0.95, 0.0);
    let tool = forward_kinematics(&model, &q0).tool;
    let normal_t = tool.rotation.column(1).into_owned();
    // The sphere's surface lies START_DEPTH_M beyond the pad's centre along the tool's +y.
    let sphere = Sphere {
        center_w: tool.translation + normal_t * (RADIUS_M - START_DEPTH_M),
        radius_m: RADIUS_M,
        material: ContactMaterial {
            stiffness_n_per_m: STIFFNESS_N_PER_M,
            damping_n_s_per_m: 0.0,
            friction: FrictionParams::default(),
        },
    };
    // The penalty law by hand at rest: each point inside pushes k/35 * depth along its normal.
    let k_point = STIFFNESS_N_PER_M / N_PAD_POINTS as f64;
    let center = sphere.center_w;
    let points = dynimp::physics::pad_points_tool();
    let mut expected_on_pad_w = Vec3::zeros();
    let mut expected_inside = 0;
    for p_t in points.iter() {
        let p_w = tool.translation + tool.rotation * p_t;
        let depth = RADIUS_M - (p_w - center).norm();
        if depth > 0.0 {
            expected_inside += 1;
            expected_on_pad_w += (p_w - center).normalize() * (k_point * depth);
        }
    }
    assert!(
        expected_inside > 0 && expected_inside < N_PAD_POINTS,
        "a flat pad on a sphere touches with some points only ({expected_inside})"
    );

    let world = World::new(
        &model,
        &q0,
        &JointVec::zeros(),
        &PhysicsParams::default(),
        vec![Box::new(sphere)],
        &ContactParams::default(),
    )
    .expect("a valid world");
    let hold = Hold {
        model: model.clone(),
        q0,
        updates: 0,
    };
    let mut sim = Simulation::new(world, Box::new(hold), Box::new(Still(tool)), 1);
    let mut log = Log::default();
    for _ in 0..STEPS {
        sim.step(&mut [&mut log]).expect("the hold is stable");
    }
    sim.observe(&mut [&mut log]);

    assert_eq!(log.steps, (0..=STEPS).collect::<Vec<_>>());
    assert_eq!(log.in_contact[0], expected_inside);
    // The sensor's convention: the wrench the pad exerts on the surface.
    let measured = log.first_force_w.expect("recorded");
    assert!(
        (measured + expected_on_pad_w).norm() < FORCE_TOL_N,
        "{measured:?} vs {:?}",
        -expected_on_pad_w
    );
    assert!(log.in_contact.iter().all(|&n| n > 0), "contact held");
    assert_eq!(sim.controller().diagnostics().stats.updates, STEPS);
}
