//! The per-point contact law (paper Section 5.2; docs/paper-readings.md,
//! 'Contact model') against hand-computed values.

use dynimp::math::Vec3;
use dynimp::physics::SurfaceContact;
use dynimp::physics::contact::{friction_coefficient, point_force};
use dynimp::physics::{FrictionParams, PointLaw};

/// Agreement of a force with its hand value (N).
const FORCE_TOL_N: f64 = 1e-12;
/// Agreement of a friction coefficient with its hand value.
const MU_TOL: f64 = 1e-12;

fn law() -> PointLaw {
    PointLaw {
        stiffness_n_per_m: 2000.0,
        damping_n_s_per_m: 10.0,
        friction: FrictionParams::default(),
    }
}

fn contact(depth_m: f64, normal_w: Vec3, velocity_w: Vec3) -> SurfaceContact {
    SurfaceContact {
        depth_m,
        normal_w,
        velocity_w,
    }
}

/// Jump of the friction coefficient across v_dry +- 1e-12 m/s (dimensionless).
const CONTINUITY_TOL: f64 = 1e-9;

#[test]
fn normal_force_is_stiffness_times_depth_plus_damping_times_rate() {
    let n = Vec3::new(0.0, -1.0, 0.0);
    // Pad point moving into the wall (along -n) at 1 mm/s: delta' = +1e-3 m/s.
    let f = point_force(
        &law(),
        &contact(1e-4, n, Vec3::zeros()),
        &Vec3::new(0.0, 1e-3, 0.0),
    );
    // 2000 * 1e-4 + 10 * 1e-3 = 0.21 N along n.
    assert!((f - n * 0.21).norm() < FORCE_TOL_N, "{f:?}");
    // Moving out at 1 mm/s: 0.2 - 0.01 = 0.19 N.
    let f = point_force(
        &law(),
        &contact(1e-4, n, Vec3::zeros()),
        &Vec3::new(0.0, -1e-3, 0.0),
    );
    assert!((f - n * 0.19).norm() < FORCE_TOL_N, "{f:?}");
}

#[test]
fn the_surface_never_pulls() {
    let n = Vec3::new(0.0, 0.0, 1.0);
    // Leaving fast: K delta + C delta' = 0.2 - 10 * 0.1 < 0 -> no force, no friction.
    let f = point_force(
        &law(),
        &contact(1e-4, n, Vec3::zeros()),
        &Vec3::new(0.5, 0.0, 0.1),
    );
    assert_eq!(f, Vec3::zeros());
    // Outside (depth <= 0): nothing, whatever the velocity.
    let f = point_force(
        &law(),
        &contact(0.0, n, Vec3::zeros()),
        &Vec3::new(0.5, 0.0, -1.0),
    );
    assert_eq!(f, Vec3::zeros());
}

#[test]
fn friction_curve_values() {
    let p = FrictionParams::default();
    // At rest: 0. Below v_dry = 0.01: linear ramp 0.4 v / 0.01 plus 0.2 v.
    assert_eq!(friction_coefficient(&p, 0.0), 0.0);
    assert!((friction_coefficient(&p, 0.005) - (0.2 + 0.001)).abs() < MU_TOL);
    // At v_dry: the static value 0.4 (+ 0.2 * 0.01).
    assert!((friction_coefficient(&p, 0.01) - 0.402).abs() < MU_TOL);
    // Stribeck region, v = 0.05: 0.3 + 0.1 exp(-1.6) + 0.01, exp(-1.6) = 0.201_896_517_994_655_4.
    assert!((friction_coefficient(&p, 0.05) - (0.31 + 0.020_189_651_799_465_54)).abs() < MU_TOL);
    // Fast: the kinetic value plus the viscous term, 0.3 + 0.2 * 1 (exp(-39.6) ~ 6e-18).
    assert!((friction_coefficient(&p, 1.0) - 0.5).abs() < MU_TOL);
    // Continuous through v_dry.
    let jump = friction_coefficient(&p, 0.01 + 1e-12) - friction_coefficient(&p, 0.01 - 1e-12);
    assert!(jump.abs() < CONTINUITY_TOL, "jump {jump}");
}

#[test]
fn friction_opposes_sliding_relative_to_a_moving_surface() {
    let l = law();
    let n = Vec3::new(0.0, -1.0, 0.0);
    let depth = 1e-4;
    let f_n = l.stiffness_n_per_m * depth; // no normal relative motion below
    // Surface moving along +x at 3 cm/s, pad point at +z 4 cm/s (and the same
    // normal velocity as the surface): sliding = (-0.03, 0, 0.04), |s| = 0.05.
    let v_surface = Vec3::new(0.03, 0.02, 0.0);
    let v_point = Vec3::new(0.0, 0.02, 0.04);
    let f = point_force(&l, &contact(depth, n, v_surface), &v_point);
    let mu = 0.31 + 0.020_189_651_799_465_54; // mu(0.05), as above
    let expected_t = -Vec3::new(-0.03, 0.0, 0.04) / 0.05 * (f_n * mu);
    assert!((f - (n * f_n + expected_t)).norm() < FORCE_TOL_N, "{f:?}");
    // A pad at rest on a surface sliding along +x is dragged along +x.
    let f = point_force(
        &l,
        &contact(depth, n, Vec3::new(0.03, 0.0, 0.0)),
        &Vec3::zeros(),
    );
    assert!(f.x > 0.0 && f.z.abs() < FORCE_TOL_N);
    // Moving with the surface: no friction at all.
    let f = point_force(&l, &contact(depth, n, v_surface), &v_surface);
    assert!((f - n * f_n).norm() < FORCE_TOL_N);
}
