//! The wall surface: tilt about a pivot, motion along the normal (both
//! phase conventions), static when the amplitude is 0.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use dynimp::math::Vec3;
use dynimp::physics::WallMotion;
use dynimp::physics::{Surface, Wall, WallParams};

use crate::support;

/// Geometric agreement (m, or unit vectors).
const GEOM_TOL: f64 = 1e-12;
/// Central-difference step (s) for d/dt of the surface point.
const FD_STEP_S: f64 = 1e-6;
/// Agreement of a velocity with its central difference (m/s): O(h^2 A w^3).
const FD_TOL_M_PER_S: f64 = 1e-8;

#[test]
fn tilt_rotates_the_normal_and_the_surface_about_the_pivot() {
    let tilt = PI / 6.0;
    let params = WallParams {
        tilt_rad: tilt,
        tilt_axis: [0.0, 0.0, 2.0],
        tilt_pivot_m: Some([0.1, 0.37, 0.6]),
        ..WallParams::default()
    };
    let wall = Wall::new(&params).unwrap();
    // Rz(30 deg) (0, -1, 0) = (sin 30, -cos 30, 0).
    let n = Vec3::new(tilt.sin(), -tilt.cos(), 0.0);
    assert!((wall.normal_w() - n).norm() < GEOM_TOL);
    // The untilted surface point (0, 0.37, 0.6) swings about the pivot.
    let expected = Vec3::new(0.1 - 0.1 * tilt.cos(), 0.37 - 0.1 * tilt.sin(), 0.6);
    assert!((wall.surface_point_w(0.0) - expected).norm() < GEOM_TOL);
    // The pivot stays on the surface; 1 mm behind it (along -n) is 1 mm deep.
    let pivot = Vec3::new(0.1, 0.37, 0.6);
    assert!(wall.query(&pivot, 0.0).is_none());
    let c = wall.query(&(pivot - n * 1e-3), 0.0).unwrap();
    assert!((c.depth_m - 1e-3).abs() < GEOM_TOL);
    assert!((c.normal_w - n).norm() < GEOM_TOL);
    assert!(wall.query(&(pivot + n * 1e-3), 0.0).is_none());
}

fn moving_wall(phase: f64) -> Wall {
    Wall::new(&WallParams {
        motion: WallMotion {
            amplitude_m: 0.05,
            frequency_hz: 1.0,
            phase_rad: phase,
        },
        ..WallParams::default()
    })
    .unwrap()
}

#[test]
fn surface_velocity_is_the_time_derivative_along_the_normal() {
    for phase in [0.0, FRAC_PI_2, 1.0] {
        let wall = moving_wall(phase);
        for t in [0.0, 0.13, 0.4, 0.77] {
            let fd = (wall.surface_point_w(t + FD_STEP_S) - wall.surface_point_w(t - FD_STEP_S))
                / (2.0 * FD_STEP_S);
            let c = wall.query(&wall.surface_point_w(t), t);
            // Exactly on the surface counts as outside: probe 1 mm inside.
            assert!(c.is_none());
            let inside = wall.surface_point_w(t) - wall.normal_w() * 1e-3;
            let v = wall.query(&inside, t).unwrap().velocity_w;
            assert!(
                (v - fd).norm() < FD_TOL_M_PER_S,
                "phase {phase} t {t}: {v:?} vs {fd:?}"
            );
            assert!(
                v.cross(&wall.normal_w()).norm() < GEOM_TOL,
                "along the normal"
            );
        }
    }
}

#[test]
fn sine_phase_starts_toward_the_pad_at_full_speed() {
    let wall = moving_wall(0.0);
    let n = wall.normal_w();
    let rest = wall.surface_point_w(0.0);
    assert!((rest - Vec3::new(0.0, 0.37, 0.6)).norm() < GEOM_TOL);
    let v0 = wall.query(&(rest - n * 1e-3), 0.0).unwrap().velocity_w;
    assert!((v0 - n * (0.05 * TAU)).norm() < GEOM_TOL, "{v0:?}");
    // A quarter period later it is A toward the pad.
    assert!((wall.surface_point_w(0.25) - (rest + n * 0.05)).norm() < GEOM_TOL);
}

#[test]
fn cosine_phase_starts_at_rest_and_first_moves_away() {
    let wall = moving_wall(FRAC_PI_2);
    let n = wall.normal_w();
    let rest = wall.surface_point_w(0.0);
    let v0 = wall.query(&(rest - n * 1e-3), 0.0).unwrap().velocity_w;
    assert!(v0.norm() < GEOM_TOL, "{v0:?}");
    // A (cos(2 pi f t) - 1): at a quarter period, A behind its rest position.
    assert!((wall.surface_point_w(0.25) - (rest - n * 0.05)).norm() < GEOM_TOL);
    let early = wall.surface_point_w(0.01) - rest;
    assert!(early.dot(&n) < 0.0, "first moves away from the pad");
}

#[test]
fn zero_amplitude_is_static() {
    let wall = Wall::new(&WallParams {
        motion: WallMotion {
            amplitude_m: 0.0,
            frequency_hz: 3.0,
            phase_rad: 0.5,
        },
        ..WallParams::default()
    })
    .unwrap();
    let p = Vec3::new(0.0, 0.3705, 0.6);
    for t in [0.0, 0.1, 0.33] {
        let c = wall.query(&p, t).unwrap();
        assert!((c.depth_m - 5e-4).abs() < GEOM_TOL);
        assert_eq!(c.velocity_w, Vec3::zeros());
    }
}

#[test]
fn default_wall_is_a_firm_eraser_on_a_rigid_wall() {
    use dynimp::physics::wall::PAD_LINK_MASS_KG;
    let model = support::arm();
    assert_eq!(PAD_LINK_MASS_KG, model.joints[5].body.mass);
    let p = WallParams::default();
    // At least 1e5 N/m in total: 10 N presses it in by at most 0.1 mm.
    assert!(p.stiffness_n_per_m >= 1e5);
    assert!(10.0 / p.stiffness_n_per_m <= 1e-4);
    // Damping at most critical for the pad link alone on that stiffness.
    let critical = 2.0 * (p.stiffness_n_per_m * PAD_LINK_MASS_KG).sqrt();
    assert!(
        p.damping_n_s_per_m <= critical,
        "{} > {critical}",
        p.damping_n_s_per_m
    );
    assert!(
        (p.damping_n_s_per_m / critical - 0.5).abs() < 1e-12,
        "half of critical"
    );
    assert!(p.friction.v_dry_m_per_s <= 0.01);
}
