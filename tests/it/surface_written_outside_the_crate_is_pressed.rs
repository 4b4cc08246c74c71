//! A surface the crate does not ship, written here against the public
//! `Surface` trait alone, stands where a scenario's built surfaces stand:
//! the tuned wipe runs against a parabolic trough instead of its wall, every
//! pad point's force at every step is the material law for the depth of
//! the trough's own formula, and the replay leaves out the shape it cannot
//! name.

use dynimp::math::{Mat3, Pose, Vec3};
use dynimp::physics::{ContactMaterial, FrictionParams, N_PAD_POINTS, SignedDistance, Surface};
use dynimp::scenario::BuiltSurface;
use dynimp::sim::{Recorder, RunOptions, StepView};

/// Radius of curvature (m) of the trough's cross-section at its bottom.
const CURVATURE_RADIUS_M: f64 = 2.0;
/// Total stiffness (N/m), the wall's default; no damping, no friction, so
/// the law is the spring alone.
const STIFFNESS_N_PER_M: f64 = 1e5;
/// Agreement of a pad point's force with the law by hand (N): the same
/// product computed twice, up to rounding of ~1e-16 relative on ~1 N.
const POINT_FORCE_TOL_N: f64 = 1e-12;

/// The trough's bottom line runs along world x through (x, y0, z0); its
/// solid lies behind `y = y0 + (z - z0)^2 / (2 R)` (away from the arm,
/// which presses along +y).
struct Trough {
    y0_m: f64,
    z0_m: f64,
    material: ContactMaterial,
}

impl Trough {
    /// The signed distance (m) of `p_w` and the outward unit normal: the
    /// first-order distance `g / |grad g|` of `g = y0 + (z - z0)^2 / (2 R) - y`
    /// (exact on the surface, the depth the contact law reads), outward
    /// along `grad g`.
    fn distance(&self, p_w: &Vec3) -> (f64, Vec3) {
        let dz = p_w.z - self.z0_m;
        let g = self.y0_m + dz * dz / (2.0 * CURVATURE_RADIUS_M) - p_w.y;
        let grad = Vec3::new(0.0, -1.0, dz / CURVATURE_RADIUS_M);
        (g / grad.norm(), grad.normalize())
    }
}

impl Surface for Trough {
    fn name(&self) -> &str {
        "trough"
    }

    fn signed_distance(&self, p_w: &Vec3, _t: f64) -> SignedDistance {
        let (distance_m, normal_w) = self.distance(p_w);
        SignedDistance {
            distance_m,
            closest_w: p_w - normal_w * distance_m,
            normal_w,
            velocity_w: Vec3::zeros(),
        }
    }

    fn pose(&self, _t: f64) -> Pose {
        Pose::new(Mat3::identity(), Vec3::new(0.0, self.y0_m, self.z0_m))
    }

    fn material(&self) -> &ContactMaterial {
        &self.material
    }
}

/// Checks every pad point's force against the law at every step: the
/// largest disagreement (N), the steps seen and those with a point in contact.
struct LawCheck {
    trough: Trough,
    worst_n: f64,
    steps: usize,
    touching_steps: usize,
}

impl Recorder for LawCheck {
    fn record(&mut self, view: &StepView) {
        let tool = view.world.poses().tool;
        let contact = view.world.contact();
        let k_point = STIFFNESS_N_PER_M / N_PAD_POINTS as f64;
        for (k, p_t) in view.world.pad().points_tool.iter().enumerate() {
            let p_w = tool.translation + tool.rotation * p_t;
            let (distance_m, normal_w) = self.trough.distance(&p_w);
            // The law: k / 35 times the depth, along the outward normal, on the pad.
            let expected = if distance_m < 0.0 {
                normal_w * (k_point * -distance_m)
            } else {
                Vec3::zeros()
            };
            let error = (contact.point_forces_w[k] - expected).norm();
            self.worst_n = self.worst_n.max(error);
        }
        self.steps += 1;
        if contact.n_contact > 0 {
            self.touching_steps += 1;
        }
    }
}

#[test]
fn a_trough_written_here_is_pressed_by_the_material_law() {
    let mut scenario = dynimp::scenario::load_builtin("tuned/wipe_dynamic").unwrap();
    // The trough's bottom where the wall was: the pressed start (placed
    // against the wall) starts the pad 0.1 mm deep at its centre line.
    let wall = scenario.built_surfaces[0].surface().pose(0.0).translation;
    let trough = || Trough {
        y0_m: wall.y,
        z0_m: scenario.task().start_m[2],
        material: ContactMaterial {
            stiffness_n_per_m: STIFFNESS_N_PER_M,
            damping_n_s_per_m: 0.0,
            friction: FrictionParams {
                mu_static: 0.0,
                mu_kinetic: 0.0,
                mu_viscous_s_per_m: 0.0,
                ..FrictionParams::default()
            },
        },
    };
    let mut check = LawCheck {
        trough: trough(),
        worst_n: 0.0,
        steps: 0,
        touching_steps: 0,
    };
    scenario.built_surfaces = vec![BuiltSurface::new(trough())];
    let outcome =
        dynimp::sim::run_attempt(&scenario, &RunOptions::default(), &mut [&mut check], None);
    assert!(outcome.completed().is_some(), "{:?}", outcome.error());

    assert!(
        check.worst_n < POINT_FORCE_TOL_N,
        "a point's force is {} N off the law",
        check.worst_n
    );
    // The check is not vacuous: the pad presses the trough most of the run
    // (an undamped, frictionless contact bounces now and then).
    assert!(
        check.touching_steps * 2 > check.steps,
        "the pad touched in {} of {} steps",
        check.touching_steps,
        check.steps
    );

    // The replay has no name for the trough: it is listed, not drawn.
    let replay = dynimp::report::replay::ReplayRecorder::new(&scenario, 100.0).unwrap();
    let surfaces = &replay.scene().surfaces;
    assert_eq!(surfaces.len(), 1);
    assert_eq!(surfaces[0].name, "trough");
    assert_eq!(surfaces[0].shape, None);
}
