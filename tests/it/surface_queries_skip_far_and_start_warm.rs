//! The cheap-query machinery ("Queries stay cheap") changes no
//! answer: a mesh query warm-started from each point's last triangle gives
//! exactly (bit for bit) the answer of a fresh search, and a surface that
//! says the pad's bounding ball cannot touch it has no point of that ball
//! inside it.

use dynimp::math::{Pose, SplitMix64, Vec3, rpy_to_rot};
use dynimp::physics::{
    MeshData, MeshSurface, Placement, PrimitiveSurface, QueryHint, Side, Surface, WallMotion,
};
use dynimp::shape::Shape;

use crate::support::material;

/// The shipped panel's front, y = x^2 / (2 RX) + z^2 / (2 RZ) in its frame
/// (tools/make_meshes.py): RX (m).
const PANEL_RX_M: f64 = 0.6;
/// RZ (m).
const PANEL_RZ_M: f64 = 1.0;

fn placed(x_ws: Pose) -> Placement {
    Placement::new(x_ws, Side::Outside, WallMotion::default(), [0.0; 3]).unwrap()
}

fn panel(x_ws: Pose) -> MeshSurface {
    let bytes = std::fs::read("assets/meshes/panel.stl").unwrap();
    let data = MeshData::from_bytes(&bytes, "panel.stl").unwrap();
    MeshSurface::new("panel", &data, placed(x_ws), material()).unwrap()
}

/// A point `offset_m` off the panel's front (positive: into the solid) at
/// (x, z) in the panel's frame.
fn near_front(x: f64, z: f64, offset_m: f64) -> Vec3 {
    Vec3::new(
        x,
        x * x / (2.0 * PANEL_RX_M) + z * z / (2.0 * PANEL_RZ_M) + offset_m,
        z,
    )
}

#[test]
fn warm_started_mesh_queries_equal_fresh_ones_bit_for_bit() {
    let x_ws = Pose::new(
        rpy_to_rot(&Vec3::new(0.1, -0.2, 0.3)),
        Vec3::new(0.0, 0.37, 0.6),
    );
    let m = panel(x_ws);
    let mut rng = SplitMix64::new(11);
    // 35 points wandering over the front, 0.1 to 2 mm per call, from 1 mm
    // outside to 0.5 mm inside (points outside the convex front also fall
    // in the regions where an edge or a vertex is nearest: ties between
    // triangles), with a jump now and then (stale hints).
    let mut xz: Vec<(f64, f64)> = (0..35)
        .map(|_| (rng.range(-0.15, 0.15), rng.range(-0.1, 0.1)))
        .collect();
    let mut hints = [QueryHint::default(); 35];
    let (mut inside, mut outside) = (0, 0);
    for call in 0..400 {
        let points: Vec<Vec3> = xz
            .iter()
            .map(|&(x, z)| x_ws.transform_point(&near_front(x, z, rng.range(-1e-3, 5e-4))))
            .collect();
        let mut warm = [None; 35];
        m.query_many(&points, 0.0, &mut hints, &mut warm);
        for (p, w) in points.iter().zip(warm.iter()) {
            let fresh = m.query(p, 0.0);
            assert_eq!(*w, fresh, "call {call}, point {p:?}");
            if fresh.is_some() {
                inside += 1;
            } else {
                outside += 1;
            }
        }
        for (x, z) in xz.iter_mut() {
            if call % 50 == 49 {
                (*x, *z) = (rng.range(-0.15, 0.15), rng.range(-0.1, 0.1));
            } else {
                let step = rng.range(1e-4, 2e-3);
                let angle = rng.range(0.0, std::f64::consts::TAU);
                *x = (*x + step * angle.cos()).clamp(-0.18, 0.18);
                *z = (*z + step * angle.sin()).clamp(-0.13, 0.13);
            }
        }
    }
    // Both kinds of answer were compared.
    assert!(
        inside > 1000 && outside > 1000,
        "{inside} inside, {outside} outside"
    );
}

/// Uniform point in the ball of `radius_m` about `center`.
fn in_ball(rng: &mut SplitMix64, center: &Vec3, radius_m: f64) -> Vec3 {
    loop {
        let d = Vec3::new(
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
        );
        if d.norm_squared() <= 1.0 {
            return center + d * radius_m;
        }
    }
}

#[test]
fn a_ball_a_surface_cannot_touch_has_no_point_inside_it() {
    let mut rng = SplitMix64::new(5);
    let pose = |rng: &mut SplitMix64| {
        Pose::new(
            rpy_to_rot(&Vec3::new(
                rng.range(-3.0, 3.0),
                rng.range(-1.5, 1.5),
                rng.range(-3.0, 3.0),
            )),
            Vec3::new(
                rng.range(-0.1, 0.1),
                rng.range(-0.1, 0.1),
                rng.range(-0.1, 0.1),
            ),
        )
    };
    let shapes = [
        Shape::Sphere { radius_m: 0.1 },
        Shape::Box {
            half_extents_m: [0.05, 0.1, 0.15],
        },
        Shape::Cylinder {
            radius_m: 0.08,
            half_height_m: 0.12,
        },
        Shape::Capsule {
            radius_m: 0.05,
            half_height_m: 0.1,
        },
    ];
    let mut surfaces: Vec<(Box<dyn Surface>, Side)> = Vec::new();
    for shape in shapes {
        for side in [Side::Outside, Side::Inside] {
            let x_ws = pose(&mut rng);
            let p = PrimitiveSurface::new(
                "s",
                shape,
                x_ws,
                side,
                WallMotion::default(),
                [0.0; 3],
                material(),
            );
            surfaces.push((Box::new(p.unwrap()), side));
        }
    }
    surfaces.push((Box::new(panel(pose(&mut rng))), Side::Outside));
    for (s, side) in &surfaces {
        let (mut skipped, mut kept) = (0, 0);
        for _ in 0..400 {
            // The pad's ball is 6.3 cm; centres up to 0.5 m out.
            let center = Vec3::new(
                rng.range(-0.5, 0.5),
                rng.range(-0.5, 0.5),
                rng.range(-0.5, 0.5),
            );
            let radius_m = rng.range(0.01, 0.1);
            if s.may_touch_ball(&center, radius_m, 0.0) {
                kept += 1;
                continue;
            }
            skipped += 1;
            for _ in 0..50 {
                let p = in_ball(&mut rng, &center, radius_m);
                assert_eq!(
                    s.query(&p, 0.0),
                    None,
                    "{p:?} in the ball at {center:?}, {radius_m} m"
                );
            }
        }
        // A cavity is unbounded: never skipped; a solid is skipped from
        // afar and kept near.
        assert!(kept > 0, "{side:?}: {skipped} skipped");
        match side {
            Side::Inside => assert_eq!(skipped, 0),
            Side::Outside => assert!(skipped > 0, "{kept} kept"),
        }
    }
}
