//! Sphere, box, cylinder and capsule surfaces answer the signed-distance
//! question as their closed-form geometry says, outside and inside, from
//! both sides, posed and moving.

use dynimp::math::{Mat3, Pose, Vec3, rot_x, rot_z};
use dynimp::physics::{PrimitiveSurface, Side, Surface, WallMotion};

use dynimp::shape::{NoMesh, Shape};

use crate::support::material;

/// Agreement with the hand formulas (m, and unit-vector components): parry
/// projects primitives in closed form, so only rounding remains.
const GEOMETRY_TOL: f64 = 1e-12;
/// Radius (m) used by the round shapes.
const R: f64 = 0.25;
/// Half height (m) of the cylinder and capsule.
const H: f64 = 0.3;

fn surface(shape: Shape<NoMesh>, pose: Pose, side: Side) -> PrimitiveSurface {
    PrimitiveSurface::new(
        "s",
        shape,
        pose,
        side,
        WallMotion::default(),
        [0.0; 3],
        material(),
    )
    .unwrap()
}

fn close(a: &Vec3, b: &Vec3) -> bool {
    (a - b).norm() < GEOMETRY_TOL
}

#[test]
fn sphere_distance_is_the_radial_gap() {
    let c = Vec3::new(0.1, 0.37, 0.6);
    let s = surface(
        Shape::Sphere { radius_m: R },
        Pose::new(Mat3::identity(), c),
        Side::Outside,
    );
    for p in [
        c + Vec3::new(0.4, 0.0, 0.0),
        c + Vec3::new(0.1, -0.2, 0.05),
        c + Vec3::new(-0.3, 0.3, -0.3),
    ] {
        let d = s.signed_distance(&p, 0.0);
        let r = (p - c).norm();
        let n = (p - c) / r;
        assert!((d.distance_m - (r - R)).abs() < GEOMETRY_TOL, "{p:?}");
        assert!(close(&d.normal_w, &n));
        assert!(close(&d.closest_w, &(c + n * R)));
        // Inside it is a contact of depth R - r; outside there is none.
        assert_eq!(s.query(&p, 0.0).is_some(), r < R);
    }
}

#[test]
fn inside_a_bowl_the_solid_is_outside_the_sphere() {
    let c = Vec3::zeros();
    let bowl = surface(
        Shape::Sphere { radius_m: R },
        Pose::new(Mat3::identity(), c),
        Side::Inside,
    );
    let p = Vec3::new(0.0, 0.0, -0.2);
    let d = bowl.signed_distance(&p, 0.0);
    // Free inside the cavity, 5 cm from its wall, normal pointing back inward.
    assert!((d.distance_m - (R - 0.2)).abs() < GEOMETRY_TOL);
    assert!(close(&d.normal_w, &Vec3::z()));
    let beyond = Vec3::new(0.0, 0.0, -0.26);
    let c = bowl
        .query(&beyond, 0.0)
        .expect("beyond the bowl's wall is inside the solid");
    assert!((c.depth_m - 0.01).abs() < GEOMETRY_TOL);
}

#[test]
fn box_distance_to_faces_edges_and_corners() {
    let half = Vec3::new(0.1, 0.2, 0.3);
    let rotation = rot_z(0.4) * rot_x(-0.3);
    let center = Vec3::new(0.5, -0.1, 0.2);
    let s = surface(
        Shape::Box {
            half_extents_m: half.into(),
        },
        Pose::new(rotation, center),
        Side::Outside,
    );
    // Hand formula in the box frame: outside, the norm of the excess over
    // the half extents; inside, minus the smallest gap to a face.
    let hand = |q: Vec3| -> f64 {
        let excess = Vec3::from_fn(|i, _| (q[i].abs() - half[i]).max(0.0));
        if excess.norm() > 0.0 {
            excess.norm()
        } else {
            -(0..3)
                .map(|i| half[i] - q[i].abs())
                .fold(f64::INFINITY, f64::min)
        }
    };
    for q in [
        Vec3::new(0.15, 0.0, 0.0),  // off a face
        Vec3::new(0.15, 0.25, 0.0), // off an edge
        Vec3::new(-0.2, 0.3, -0.4), // off a corner
        Vec3::new(0.05, 0.1, 0.28), // inside, nearest the +z face
        Vec3::new(-0.09, 0.0, 0.0), // inside, nearest the -x face
    ] {
        let p = center + rotation * q;
        let d = s.signed_distance(&p, 0.0);
        assert!(
            (d.distance_m - hand(q)).abs() < GEOMETRY_TOL,
            "{q:?}: {}",
            d.distance_m
        );
        // The nearest point lies the signed distance back along the normal.
        assert!(close(&(d.closest_w + d.normal_w * d.distance_m), &p));
    }
    let inside = s.signed_distance(&(center + rotation * Vec3::new(0.05, 0.1, 0.28)), 0.0);
    assert!(close(&inside.normal_w, &(rotation * Vec3::z())));
}

#[test]
fn cylinder_and_capsule_run_along_their_frame_z() {
    let rotation = rot_x(0.7);
    let base = Vec3::new(0.0, 0.4, 0.6);
    let cylinder = surface(
        Shape::Cylinder {
            radius_m: R,
            half_height_m: H,
        },
        Pose::new(rotation, base),
        Side::Outside,
    );
    let capsule = surface(
        Shape::Capsule {
            radius_m: R,
            half_height_m: H,
        },
        Pose::new(rotation, base),
        Side::Outside,
    );
    // A point beside the side wall, within the height: radial gap for both.
    let q = Vec3::new(0.3, 0.1, 0.2);
    let rho = (q.x * q.x + q.y * q.y).sqrt();
    let radial = Vec3::new(q.x, q.y, 0.0) / rho;
    for s in [&cylinder, &capsule] {
        let d = s.signed_distance(&(base + rotation * q), 0.0);
        assert!((d.distance_m - (rho - R)).abs() < GEOMETRY_TOL);
        assert!(close(&d.normal_w, &(rotation * radial)));
    }
    // Above the top: the cylinder's flat cap, the capsule's hemisphere.
    let q = Vec3::new(0.1, 0.0, H + 0.2);
    let d_cyl = cylinder.signed_distance(&(base + rotation * q), 0.0);
    assert!((d_cyl.distance_m - 0.2).abs() < GEOMETRY_TOL);
    assert!(close(&d_cyl.normal_w, &(rotation * Vec3::z())));
    let top = Vec3::new(0.0, 0.0, H);
    let d_cap = capsule.signed_distance(&(base + rotation * q), 0.0);
    assert!((d_cap.distance_m - ((q - top).norm() - R)).abs() < GEOMETRY_TOL);
    // Inside a pipe: the solid is beyond the radius.
    let pipe = surface(
        Shape::Cylinder {
            radius_m: R,
            half_height_m: H,
        },
        Pose::new(rotation, base),
        Side::Inside,
    );
    let q = Vec3::new(0.2, 0.0, 0.0);
    let d = pipe.signed_distance(&(base + rotation * q), 0.0);
    assert!((d.distance_m - (R - 0.2)).abs() < GEOMETRY_TOL);
    assert!(close(&d.normal_w, &(rotation * -Vec3::x())));
}

#[test]
fn a_moving_sphere_carries_its_surface_velocity() {
    let motion = WallMotion {
        amplitude_m: 0.05,
        frequency_hz: 1.0,
        phase_rad: 0.0,
    };
    let c0 = Vec3::new(0.0, 0.5, 0.5);
    let s = PrimitiveSurface::new(
        "ball",
        Shape::Sphere { radius_m: R },
        Pose::new(Mat3::identity(), c0),
        Side::Outside,
        motion,
        [0.0, 2.0, 0.0],
        material(),
    )
    .unwrap();
    let t = 0.1;
    let w = std::f64::consts::TAU;
    let c = c0 + Vec3::y() * (0.05 * (w * t).sin());
    let p = Vec3::new(0.0, 0.2, 0.5);
    let d = s.signed_distance(&p, t);
    assert!((d.distance_m - ((p - c).norm() - R)).abs() < GEOMETRY_TOL);
    assert!(close(
        &d.velocity_w,
        &(Vec3::y() * (0.05 * w * (w * t).cos()))
    ));
    assert!(close(&s.pose(t).translation, &c));
}

#[test]
fn bad_sizes_are_refused_with_their_key() {
    let e = PrimitiveSurface::new(
        "s",
        Shape::Cylinder {
            radius_m: 0.1,
            half_height_m: -1.0,
        },
        Pose::identity(),
        Side::Outside,
        WallMotion::default(),
        [0.0; 3],
        material(),
    )
    .unwrap_err();
    assert_eq!(e.key, "half_height_m");
    let e = PrimitiveSurface::new(
        "s",
        Shape::Sphere { radius_m: 0.1 },
        Pose::identity(),
        Side::Outside,
        WallMotion {
            amplitude_m: 0.01,
            frequency_hz: 1.0,
            phase_rad: 0.0,
        },
        [0.0; 3],
        material(),
    )
    .unwrap_err();
    assert_eq!(e.key, "motion.direction");
}
