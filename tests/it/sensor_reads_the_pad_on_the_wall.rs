//! The F/T sensor's sign and moment convention against hand formulas, and the
//! optional sensor model (bias, seeded noise, low-pass).

use dynimp::math::{Pose, Vec3, Wrench, rot_x};
use dynimp::physics::contact::pad_contact;
use dynimp::physics::pad::{N_PAD_POINTS, Pad};
use dynimp::physics::sensor::{ForceTorqueSensor, SensorParams};
use dynimp::physics::{QueryHints, Surface, Wall, WallParams};

/// Relative agreement of a wrench component with its hand formula.
const REL_TOL: f64 = 1e-12;

fn default_wall() -> Vec<Box<dyn Surface>> {
    vec![Box::new(Wall::new(&WallParams::default()).unwrap())]
}

/// Sum of z^2 over the grid (m^2): 5 columns x 2 x (0.02^2 + 0.04^2 + 0.06^2).
const SUM_Z2_M2: f64 = 0.056;

/// Agreement of the reported penetration with the set depth (m).
const DEPTH_TOL_M: f64 = 1e-15;
/// Agreement of the low-pass step response with its closed form (fraction of the step).
const FILTER_TOL: f64 = 1e-12;

#[test]
fn pressing_reads_plus_force_along_tool_y() {
    // Wiping posture: tool axes = world axes, tool +y into the wall at y = 0.37.
    let depth = 1e-4;
    let x_wt = Pose::new(rot_x(0.0), Vec3::new(0.01, 0.37 + depth, 0.6));
    let c = pad_contact(
        &default_wall(),
        &Pad::default(),
        &x_wt,
        &Vec3::zeros(),
        &Vec3::zeros(),
        0.0,
        &mut QueryHints::default(),
    );
    assert_eq!(c.n_contact, N_PAD_POINTS);
    // Total stiffness 1e5 N/m x 0.1 mm = 10 N.
    let expected = Vec3::new(0.0, 10.0, 0.0);
    assert!(
        (c.wrench_tool.force - expected).norm() < 10.0 * REL_TOL,
        "{:?}",
        c.wrench_tool
    );
    assert!(c.wrench_tool.moment.norm() < 10.0 * REL_TOL);
    assert!((c.max_penetration_m - depth).abs() < DEPTH_TOL_M);
    // Each point pushes the pad out of the wall (world -y), 10/35 N.
    for f in &c.point_forces_w {
        assert!((f - Vec3::new(0.0, -10.0 / 35.0, 0.0)).norm() < REL_TOL);
    }
}

#[test]
fn tilted_pad_moment_is_the_point_sum() {
    // Pad rotated by theta about tool x, origin pressed in by d0: point z has
    // depth d0 - z sin(theta), so (about the tool origin, world axes)
    // M_x = K_point sin(theta) cos(theta) sum(z^2), F_y = K_total d0.
    let (theta, d0, k_total) = (1e-3, 1e-4, 1e5);
    let k_point = k_total / 35.0;
    let x_wt = Pose::new(rot_x(theta), Vec3::new(0.0, 0.37 + d0, 0.6));
    let c = pad_contact(
        &default_wall(),
        &Pad::default(),
        &x_wt,
        &Vec3::zeros(),
        &Vec3::zeros(),
        0.0,
        &mut QueryHints::default(),
    );
    assert_eq!(c.n_contact, N_PAD_POINTS);
    let m_x = k_point * theta.sin() * theta.cos() * SUM_Z2_M2;
    let f_y = k_total * d0;
    let w = &c.wrench_world;
    assert!((w.moment.x - m_x).abs() < m_x * REL_TOL, "{w:?} vs {m_x}");
    assert!(w.moment.y.abs() < m_x * REL_TOL && w.moment.z.abs() < m_x * REL_TOL);
    assert!((w.force - Vec3::new(0.0, f_y, 0.0)).norm() < f_y * REL_TOL);
    // Tool axes: the same vectors seen from the rotated frame.
    let t = &c.wrench_tool;
    assert!((t.moment - Vec3::new(m_x, 0.0, 0.0)).norm() < m_x * REL_TOL);
    let f_tool = Vec3::new(0.0, f_y * theta.cos(), -f_y * theta.sin());
    assert!((t.force - f_tool).norm() < f_y * REL_TOL);
    // The small-angle form: K theta sum(r^2).
    assert!((m_x / (k_point * theta * SUM_Z2_M2) - 1.0).abs() < theta * theta);
}

#[test]
fn ideal_sensor_reads_the_true_wrench_and_bias_adds() {
    let w = Wrench {
        force: Vec3::new(0.5, 10.0, -0.2),
        moment: Vec3::new(1e-3, -2e-3, 3e-3),
    };
    let mut ideal = ForceTorqueSensor::new(&SensorParams::default()).unwrap();
    assert_eq!(ideal.sample(&w, 1e-4), w);
    let params = SensorParams {
        bias_force_n: [0.1, -0.2, 0.3],
        bias_moment_n_m: [0.01, 0.0, -0.01],
        ..SensorParams::default()
    };
    let mut biased = ForceTorqueSensor::new(&params).unwrap();
    let r = biased.sample(&w, 1e-4);
    assert_eq!(r.force, w.force + Vec3::new(0.1, -0.2, 0.3));
    assert_eq!(r.moment, w.moment + Vec3::new(0.01, 0.0, -0.01));
}

#[test]
fn noise_is_seeded_and_has_the_set_spread() {
    let params = SensorParams {
        noise_force_std_n: 0.05,
        noise_moment_std_n_m: 1e-3,
        seed: 42,
        ..SensorParams::default()
    };
    let w = Wrench::zero();
    let mut a = ForceTorqueSensor::new(&params).unwrap();
    let mut b = ForceTorqueSensor::new(&params).unwrap();
    let mut other = ForceTorqueSensor::new(&SensorParams { seed: 43, ..params }).unwrap();
    let n = 20_000;
    let (mut sum2_f, mut sum2_m, mut differs) = (0.0, 0.0, false);
    for _ in 0..n {
        let ra = a.sample(&w, 1e-4);
        assert_eq!(ra, b.sample(&w, 1e-4), "same seed, same readings");
        differs |= ra != other.sample(&w, 1e-4);
        sum2_f += ra.force.norm_squared() / 3.0;
        sum2_m += ra.moment.norm_squared() / 3.0;
    }
    assert!(differs);
    // Sample std of 60 000 normals is within 2 % of the set value (6 sigma).
    let (std_f, std_m) = ((sum2_f / n as f64).sqrt(), (sum2_m / n as f64).sqrt());
    assert!((std_f / 0.05 - 1.0).abs() < 0.02, "{std_f}");
    assert!((std_m / 1e-3 - 1.0).abs() < 0.02, "{std_m}");
}

#[test]
fn lowpass_step_response_is_first_order() {
    let (fc, dt) = (50.0, 1e-4);
    let params = SensorParams {
        lowpass_cutoff_hz: fc,
        ..SensorParams::default()
    };
    let mut s = ForceTorqueSensor::new(&params).unwrap();
    s.sample(&Wrench::zero(), dt);
    let step = Wrench {
        force: Vec3::new(0.0, 10.0, 0.0),
        moment: Vec3::new(0.0, 0.0, 1.0),
    };
    for k in 1..=400 {
        let r = s.sample(&step, dt);
        let expected = 1.0 - (-std::f64::consts::TAU * fc * k as f64 * dt).exp();
        assert!((r.force.y / 10.0 - expected).abs() < FILTER_TOL, "k = {k}");
        assert!((r.moment.z - expected).abs() < FILTER_TOL);
    }
}
