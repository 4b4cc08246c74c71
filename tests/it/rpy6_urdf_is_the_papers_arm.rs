//! `assets/rpy6.urdf` read through `RobotModel` is the paper's arm (Table 3):
//! six revolute joints with axes z, x, x, z, x, y, each link along its own +z
//! with the paper's lengths and masses, and the `tool` frame at the tip of
//! link 6 with tool +y along link 6's +z.

use dynimp::math::{Vec3, rot_x};

use crate::support::arm;

/// Link lengths L_i (m), Table 3.
const LENGTHS_M: [f64; 6] = [0.175, 0.2, 0.18, 0.105, 0.07, 0.174];
/// Link masses m_i (kg), Table 3.
const MASSES_KG: [f64; 6] = [2.717, 1.231, 1.498, 0.821, 0.807, 0.900];
/// Sum of the Table 3 masses (kg).
const TOTAL_MASS_KG: f64 = 7.974;
/// Agreement of values read from the file (exact decimals, so round-off only).
const READ_TOL: f64 = 1e-12;

#[test]
fn six_revolute_joints_with_the_papers_axes() {
    let arm = arm();
    let axes = [
        Vec3::z(),
        Vec3::x(),
        Vec3::x(),
        Vec3::z(),
        Vec3::x(),
        Vec3::y(),
    ];
    for (i, (joint, axis)) in arm.joints.iter().zip(axes).enumerate() {
        assert_eq!(joint.name, format!("joint{}", i + 1));
        assert_eq!(joint.axis, axis, "{}", joint.name);
    }
}

#[test]
fn links_have_the_papers_lengths_along_their_own_z() {
    let arm = arm();
    // Joint 1 at the base origin; joint i + 1 at the tip of link i.
    for i in 0..6 {
        let expected = if i == 0 { 0.0 } else { LENGTHS_M[i - 1] };
        let origin = &arm.joints[i].origin;
        assert!(
            (origin.translation - Vec3::z() * expected).amax() < READ_TOL,
            "joint{}",
            i + 1
        );
        assert_eq!(
            origin.rotation,
            nalgebra::Matrix3::identity(),
            "joint{}",
            i + 1
        );
    }
    // The tool at the tip of link 6, rotated +pi/2 about x so tool +y = link 6's +z.
    assert!((arm.tool.translation - Vec3::z() * LENGTHS_M[5]).amax() < READ_TOL);
    assert!((arm.tool.rotation - rot_x(std::f64::consts::FRAC_PI_2)).amax() < READ_TOL);
    assert!((arm.tool.rotation * Vec3::y() - Vec3::z()).amax() < READ_TOL);
}

#[test]
fn links_have_the_papers_masses_with_the_com_at_mid_length() {
    let arm = arm();
    for i in 0..6 {
        let body = &arm.joints[i].body;
        assert!((body.mass - MASSES_KG[i]).abs() < READ_TOL, "link{}", i + 1);
        assert!(
            (body.com - Vec3::z() * (0.5 * LENGTHS_M[i])).amax() < READ_TOL,
            "link{}",
            i + 1
        );
    }
    assert!(
        (arm.total_mass() - TOTAL_MASS_KG).abs() < READ_TOL,
        "{}",
        arm.total_mass()
    );
}
