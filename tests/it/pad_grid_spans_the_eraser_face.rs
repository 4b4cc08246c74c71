//! The eraser's 35 contact points: a 5 x 7 grid over the 4 cm x 12 cm face.

use dynimp::physics::pad::{N_PAD_POINTS, pad_points_tool};

/// Coordinate agreement (m).
const POS_TOL_M: f64 = 1e-15;

#[test]
fn grid_is_5_by_7_edge_to_edge_in_the_tool_xz_plane() {
    let pts = pad_points_tool();
    assert_eq!(N_PAD_POINTS, 35);
    let xs = [-0.02, -0.01, 0.0, 0.01, 0.02];
    let zs = [-0.06, -0.04, -0.02, 0.0, 0.02, 0.04, 0.06];
    for (iz, z) in zs.iter().enumerate() {
        for (ix, x) in xs.iter().enumerate() {
            let p = pts[iz * 5 + ix];
            assert!((p.x - x).abs() < POS_TOL_M, "{p:?}");
            assert!((p.z - z).abs() < POS_TOL_M, "{p:?}");
            assert_eq!(p.y, 0.0, "the face is the tool x-z plane");
        }
    }
    // Corners included, centre on the tool origin.
    assert!(
        pts.iter()
            .any(|p| (p.x + 0.02).abs() < POS_TOL_M && (p.z - 0.06).abs() < POS_TOL_M)
    );
    assert!(pts[17].norm() < POS_TOL_M);
}
