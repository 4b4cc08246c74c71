//! The geometry the closed forms read from the model, checked against the
//! structure they need (module docs of [`super`]), and a forward kinematics
//! specialised to that structure on which the iterations run.

use crate::kinematics::ChainPoses;
use crate::math::{Mat3, Pose, Vec3};
use crate::model::{Arm, JointVec};

use super::IkError;

/// Tolerance (dimensionless, on unit axes and rotation-matrix entries) of the
/// structure check of the closed forms.
const STRUCTURE_TOL: f64 = 1e-12;

/// Below this length (m) a planar quantity of Process 1 counts as zero.
pub(super) const PLANAR_ZERO_M: f64 = 1e-12;

/// The geometry the closed forms read from the model.
#[derive(Debug, Clone, Copy)]
pub(super) struct Geometry {
    /// Joint origins `d_i` (m): joint 1's in world, joint i's in body i-1.
    pub(super) d: [Vec3; 6],
    /// `X_B6T`: the tool frame in body 6.
    pub(super) tool: Pose,
    /// Sum of the translation lengths from joint 2 to the tool (m): no
    /// reachable tool point is farther than this from joint 1's origin.
    pub(super) reach_bound_m: f64,
}

/// Checks the structure of the closed forms (module docs) and reads the
/// geometry.
pub(super) fn geometry(model: &Arm) -> Result<Geometry, IkError> {
    const AXES: [(Vec3, &str); 6] = [
        (Vec3::new(0.0, 0.0, 1.0), "z"),
        (Vec3::new(1.0, 0.0, 0.0), "x"),
        (Vec3::new(1.0, 0.0, 0.0), "x"),
        (Vec3::new(0.0, 0.0, 1.0), "z"),
        (Vec3::new(1.0, 0.0, 0.0), "x"),
        (Vec3::new(0.0, 1.0, 0.0), "y"),
    ];
    for (joint, (axis, name)) in model.joints.iter().zip(AXES) {
        if (joint.axis - axis).norm_squared() > STRUCTURE_TOL * STRUCTURE_TOL {
            return Err(IkError::UnsupportedModel(format!(
                "joint '{}' has axis {:?}, the closed forms need +{name}",
                joint.name,
                joint.axis.as_slice()
            )));
        }
        if (joint.origin.rotation - Mat3::identity()).norm_squared() > STRUCTURE_TOL * STRUCTURE_TOL
        {
            return Err(IkError::UnsupportedModel(format!(
                "joint '{}' has a rotated origin, the closed forms need a pure translation",
                joint.name
            )));
        }
    }
    let d3 = model.joints[2].origin.translation;
    if d3.y.hypot(d3.z) < PLANAR_ZERO_M {
        return Err(IkError::UnsupportedModel(format!(
            "link 2 has no length in its y-z plane (joint 3 origin {:?} m)",
            d3.as_slice()
        )));
    }
    let reach_bound_m = model.joints[1..]
        .iter()
        .map(|j| j.origin.translation.norm())
        .sum::<f64>()
        + model.tool.translation.norm();
    Ok(Geometry {
        d: std::array::from_fn(|i| model.joints[i].origin.translation),
        tool: model.tool,
        reach_bound_m,
    })
}

/// Sine and cosine of an angle, `(sin, cos)`.
pub(super) type SinCos = (f64, f64);

/// `(sin, cos)` of each joint angle.
pub(super) fn joint_sin_cos(q: &JointVec<6>) -> [SinCos; 6] {
    std::array::from_fn(|i| q[i].sin_cos())
}

/// `(sin, cos)` of `a + b` from those of `a` and `b`.
pub(super) fn sum_sin_cos((sa, ca): SinCos, (sb, cb): SinCos) -> SinCos {
    (sa * cb + ca * sb, ca * cb - sa * sb)
}

/// `(sin, cos)` of `a - b` from those of `a` and `b`.
pub(super) fn diff_sin_cos((sa, ca): SinCos, (sb, cb): SinCos) -> SinCos {
    (sa * cb - ca * sb, ca * cb + sa * sb)
}

/// `R * R_axis(angle)` for a coordinate axis (0 = x, 1 = y, 2 = z), the
/// angle given by its `(sin, cos)`: only two columns of `R` change.
fn rotate_columns<const AXIS: usize>(r: &Mat3, (s, c): SinCos) -> Mat3 {
    // Columns (i, j) turn as (c ci + s cj, -s ci + c cj) with (i, j) cyclic after the axis.
    let (i, j) = ((AXIS + 1) % 3, (AXIS + 2) % 3);
    let mut out = *r;
    for k in 0..3 {
        let (a, b) = (r[(k, i)], r[(k, j)]);
        out[(k, i)] = c * a + s * b;
        out[(k, j)] = c * b - s * a;
    }
    out
}

/// `R_W3 = Rz(q1) Rx(q2 + q3)` from `(sin, cos)` of q1 and of q2 + q3.
pub(super) fn arm_rotation((s1, c1): SinCos, (s23, c23): SinCos) -> Mat3 {
    Mat3::new(
        c1,
        -s1 * c23,
        s1 * s23,
        s1,
        c1 * c23,
        -c1 * s23,
        0.0,
        s23,
        c23,
    )
}

/// Joint axis of each joint as a coordinate-axis index (z, x, x, z, x, y).
const AXIS_INDEX: [usize; 6] = [2, 0, 0, 2, 0, 1];

/// Forward kinematics for the structure [`geometry`] has checked (joint
/// origins pure translations, coordinate joint axes): the same
/// [`ChainPoses`] as [`crate::kinematics::forward_kinematics`] for a fraction of its cost, each
/// joint rotation applied to two columns. The search and DLS iterate on it.
pub(super) fn chain_poses(g: &Geometry, q: &JointVec<6>) -> ChainPoses<6> {
    chain_poses_from(g, &joint_sin_cos(q))
}

/// [`chain_poses`] from the `(sin, cos)` of the joint angles, each joint
/// written out so that its axis is a constant.
pub(super) fn chain_poses_from(g: &Geometry, sc: &[SinCos; 6]) -> ChainPoses<6> {
    // Body i: joint i's translation from body i-1, then its rotation.
    fn body<const AXIS: usize>(parent: &Pose, d: &Vec3, sc: SinCos) -> Pose {
        Pose::new(
            rotate_columns::<AXIS>(&parent.rotation, sc),
            parent.transform_point(d),
        )
    }
    let b0 = body::<{ AXIS_INDEX[0] }>(&Pose::identity(), &g.d[0], sc[0]);
    let b1 = body::<{ AXIS_INDEX[1] }>(&b0, &g.d[1], sc[1]);
    let b2 = body::<{ AXIS_INDEX[2] }>(&b1, &g.d[2], sc[2]);
    let b3 = body::<{ AXIS_INDEX[3] }>(&b2, &g.d[3], sc[3]);
    let b4 = body::<{ AXIS_INDEX[4] }>(&b3, &g.d[4], sc[4]);
    let b5 = body::<{ AXIS_INDEX[5] }>(&b4, &g.d[5], sc[5]);
    let bodies = [b0, b1, b2, b3, b4, b5];
    ChainPoses {
        axes_w: std::array::from_fn(|i| bodies[i].rotation.column(AXIS_INDEX[i]).into_owned()),
        tool: b5.compose(&g.tool),
        bodies,
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use super::*;
    use crate::kinematics::forward_kinematics;
    use crate::math::SplitMix64;

    /// Agreement of the fast chain poses with the generic FK (m, and
    /// rotation-matrix entries).
    const SAME_FK_TOL: f64 = 1e-14;

    #[test]
    fn chain_poses_equal_the_generic_forward_kinematics() {
        let model =
            Arm::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/rpy6.urdf")).unwrap();
        let g = geometry(&model).unwrap();
        let mut rng = SplitMix64::new(5);
        for _ in 0..1000 {
            let q = JointVec::<6>::from_fn(|_, _| rng.range(-PI, PI));
            let (a, b) = (chain_poses(&g, &q), forward_kinematics(&model, &q));
            for i in 0..6 {
                assert!((a.bodies[i].rotation - b.bodies[i].rotation).norm() < SAME_FK_TOL);
                assert!((a.bodies[i].translation - b.bodies[i].translation).norm() < SAME_FK_TOL);
                assert!((a.axes_w[i] - b.axes_w[i]).norm() < SAME_FK_TOL);
            }
            assert!((a.tool.rotation - b.tool.rotation).norm() < SAME_FK_TOL);
            assert!((a.tool.translation - b.tool.translation).norm() < SAME_FK_TOL);
        }
    }
}
