//! An independent reading of URDF. A small two-joint
//! fixture with rotated joint origins, rotated inertial frames with
//! off-diagonal inertia, a massive link fixed to the world before the first
//! joint (it must not count), and a massive payload fixed after the last
//! joint (it must be lumped into the last body). Its mass matrix and gravity
//! torques are derived here from first principles, with explicit rotation
//! matrices and every body kept separate, and the model must match to 1e-12.
//! RNEA, CRBA and the Rapier arm all read one `RobotModel`, so this is the test
//! that catches a misread URDF.

use dynimp::dynamics::{gravity_torque, mass_matrix};
use dynimp::kinematics::tool_pose;
use dynimp::model::{JointMat, JointVec, RobotModel};
use nalgebra::{Matrix3, Vector3};

/// Agreement (kg m^2 for M, N m for g, m and rad-ish for the tool pose).
const MATCH_TOL: f64 = 1e-12;

const FIXTURE: &str = r#"<?xml version="1.0"?>
<robot name="fixture2">
  <link name="world_base"/>
  <joint name="mount" type="fixed">
    <parent link="world_base"/><child link="mount_link"/>
    <origin xyz="0.05 -0.02 0.1" rpy="0.2 -0.1 0.3"/>
  </joint>
  <link name="mount_link">
    <inertial>
      <origin xyz="0.01 0.02 0.03" rpy="0.1 0.1 0.1"/>
      <mass value="5.0"/>
      <inertia ixx="0.05" ixy="0.001" ixz="0" iyy="0.05" iyz="0" izz="0.05"/>
    </inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="mount_link"/><child link="upper"/>
    <origin xyz="0.1 0.02 0.3" rpy="0.3 -0.2 0.5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="50" velocity="2"/>
  </joint>
  <link name="upper">
    <inertial>
      <origin xyz="0.02 0.03 0.15" rpy="0.1 0.2 -0.3"/>
      <mass value="1.5"/>
      <inertia ixx="0.02" ixy="0.002" ixz="-0.001" iyy="0.03" iyz="0.003" izz="0.025"/>
    </inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="0.0 0.04 0.25" rpy="-0.4 0.1 0.7"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" effort="30" velocity="2"/>
  </joint>
  <link name="fore">
    <inertial>
      <origin xyz="-0.01 0.02 0.12" rpy="0.25 -0.15 0.4"/>
      <mass value="0.8"/>
      <inertia ixx="0.008" ixy="-0.001" ixz="0.0005" iyy="0.006" iyz="0.0008" izz="0.006"/>
    </inertial>
  </link>
  <joint name="payload_joint" type="fixed">
    <parent link="fore"/><child link="payload"/>
    <origin xyz="0.03 -0.02 0.22" rpy="0.5 0.3 0.1"/>
  </joint>
  <link name="payload">
    <inertial>
      <origin xyz="0.01 0.02 -0.03" rpy="-0.3 0.6 0.2"/>
      <mass value="3.0"/>
      <inertia ixx="0.01" ixy="0.001" ixz="-0.002" iyy="0.02" iyz="0.0015" izz="0.015"/>
    </inertial>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="payload"/><child link="tool"/>
    <origin xyz="0 0 0.05" rpy="1.5707963267948966 0 0"/>
  </joint>
  <link name="tool"/>
</robot>
"#;

type V3 = Vector3<f64>;
type M3 = Matrix3<f64>;

fn rx(t: f64) -> M3 {
    let (s, c) = t.sin_cos();
    M3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

fn ry(t: f64) -> M3 {
    let (s, c) = t.sin_cos();
    M3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

fn rz(t: f64) -> M3 {
    let (s, c) = t.sin_cos();
    M3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// URDF fixed-axis roll, pitch, yaw: `Rz(y) Ry(p) Rx(r)`.
fn rpy(r: f64, p: f64, y: f64) -> M3 {
    rz(y) * ry(p) * rx(r)
}

/// A symmetric inertia tensor from the URDF attributes.
/// (The fixture's moments satisfy the triangle inequality, which loading checks.)
fn tensor(ixx: f64, iyy: f64, izz: f64, ixy: f64, ixz: f64, iyz: f64) -> M3 {
    M3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz)
}

/// One rigid body of the fixture in world at joint angles q: mass (kg), CoM
/// (m) and CoM inertia (kg m^2, world axes).
struct WorldBody {
    mass: f64,
    com: V3,
    inertia: M3,
    /// How many joints move it (1: the shoulder only, 2: both).
    moved_by: usize,
}

/// World geometry of the fixture written out from the URDF text: joint axes
/// and origins (world) and the three moving links as separate bodies.
fn fixture_by_hand(q: [f64; 2]) -> ([V3; 2], [V3; 2], [WorldBody; 3], (M3, V3)) {
    // Mount link, fixed to the world.
    let r_m = rpy(0.2, -0.1, 0.3);
    let p_m = V3::new(0.05, -0.02, 0.1);
    // Shoulder: joint frame, then the rotation about its z axis.
    let r_j1 = r_m * rpy(0.3, -0.2, 0.5);
    let o1 = p_m + r_m * V3::new(0.1, 0.02, 0.3);
    let a1 = r_j1 * V3::z();
    let r1 = r_j1 * rz(q[0]);
    // Elbow: joint frame in the upper link, then the rotation about its x axis.
    let r_j2 = r1 * rpy(-0.4, 0.1, 0.7);
    let o2 = o1 + r1 * V3::new(0.0, 0.04, 0.25);
    let a2 = r_j2 * V3::x();
    let r2 = r_j2 * rx(q[1]);
    // Payload, fixed to the forearm; the tool, fixed to the payload.
    let r_p = r2 * rpy(0.5, 0.3, 0.1);
    let p_p = o2 + r2 * V3::new(0.03, -0.02, 0.22);
    let tool = (
        r_p * rpy(std::f64::consts::FRAC_PI_2, 0.0, 0.0),
        p_p + r_p * V3::new(0.0, 0.0, 0.05),
    );

    // Each inertial: CoM = frame origin + R_frame * xyz, I = R R_in I_urdf R_in^T R^T.
    let body = |mass: f64, r: M3, p: V3, xyz: V3, r_in: M3, i: M3, moved_by: usize| {
        let r_total = r * r_in;
        WorldBody {
            mass,
            com: p + r * xyz,
            inertia: r_total * i * r_total.transpose(),
            moved_by,
        }
    };
    let upper = body(
        1.5,
        r1,
        o1,
        V3::new(0.02, 0.03, 0.15),
        rpy(0.1, 0.2, -0.3),
        tensor(0.02, 0.03, 0.025, 0.002, -0.001, 0.003),
        1,
    );
    let fore = body(
        0.8,
        r2,
        o2,
        V3::new(-0.01, 0.02, 0.12),
        rpy(0.25, -0.15, 0.4),
        tensor(0.008, 0.006, 0.006, -0.001, 0.0005, 0.0008),
        2,
    );
    let payload = body(
        3.0,
        r_p,
        p_p,
        V3::new(0.01, 0.02, -0.03),
        rpy(-0.3, 0.6, 0.2),
        tensor(0.01, 0.02, 0.015, 0.001, -0.002, 0.0015),
        2,
    );
    ([a1, a2], [o1, o2], [upper, fore, payload], tool)
}

/// Kinetic energy `0.5 v^T M v` with each body's CoM velocity
/// `sum_j a_j x (c - o_j) v_j` and angular velocity `sum_j a_j v_j` gives
/// `M = sum_b m J_v^T J_v + J_w^T I J_w`. Gravity: `V = -sum_b m g . c`, so
/// `g_j = dV/dq_j = -sum_b m g . (a_j x (c - o_j))`.
fn mass_matrix_and_gravity_by_hand(q: [f64; 2], gravity_w: V3) -> (JointMat<2>, JointVec<2>) {
    let (axes, origins, bodies, _) = fixture_by_hand(q);
    let mut m = JointMat::<2>::zeros();
    let mut g = JointVec::<2>::zeros();
    for b in &bodies {
        let jv = |j: usize| {
            if j < b.moved_by {
                axes[j].cross(&(b.com - origins[j]))
            } else {
                V3::zeros()
            }
        };
        let jw = |j: usize| if j < b.moved_by { axes[j] } else { V3::zeros() };
        for r in 0..2 {
            for c in 0..2 {
                m[(r, c)] += b.mass * jv(r).dot(&jv(c)) + jw(r).dot(&(b.inertia * jw(c)));
            }
            g[r] -= b.mass * gravity_w.dot(&jv(r));
        }
    }
    (m, g)
}

fn fixture() -> RobotModel<2> {
    RobotModel::<2>::from_urdf_str(FIXTURE).unwrap()
}

/// Joint angles (rad) to compare at.
const POSES: [[f64; 2]; 4] = [[0.0, 0.0], [0.7, -1.1], [2.5, 0.4], [-1.9, 1.7]];

#[test]
fn fixture_mass_matrix_matches_hand_derivation() {
    let model = fixture();
    let gravity_w = V3::new(0.0, 0.0, -9.81);
    for q in POSES {
        let (expected, _) = mass_matrix_and_gravity_by_hand(q, gravity_w);
        let got = mass_matrix(&model, &JointVec::<2>::from(q));
        let err = (got - expected).amax();
        assert!(err < MATCH_TOL, "q = {q:?}: M = {got}, by hand {expected}");
    }
}

#[test]
fn fixture_gravity_torque_matches_hand_derivation() {
    let model = fixture();
    // A tilted gravity vector exercises every component of the CoMs.
    for gravity_w in [V3::new(0.0, 0.0, -9.81), V3::new(1.5, -2.0, -9.0)] {
        for q in POSES {
            let (_, expected) = mass_matrix_and_gravity_by_hand(q, gravity_w);
            let got = gravity_torque(&model, &JointVec::<2>::from(q), &gravity_w);
            let err = (got - expected).amax();
            assert!(err < MATCH_TOL, "q = {q:?}: g = {got}, by hand {expected}");
        }
    }
}

#[test]
fn fixture_tool_pose_matches_hand_derivation() {
    let model = fixture();
    for q in POSES {
        let (_, _, _, (r, p)) = fixture_by_hand(q);
        let got = tool_pose(&model, &JointVec::<2>::from(q));
        assert!((got.rotation - r).amax() < MATCH_TOL, "q = {q:?}");
        assert!((got.translation - p).amax() < MATCH_TOL, "q = {q:?}");
    }
}

#[test]
fn fixture_lumps_the_payload_and_ignores_the_mount() {
    let model = fixture();
    assert_eq!(model.root_link, "world_base");
    assert_eq!(model.joints[0].name, "shoulder");
    assert_eq!(model.joints[1].name, "elbow");
    // 0.8 kg forearm + 3.0 kg payload; the 5 kg mount is fixed to the world.
    assert!((model.joints[1].body.mass - 3.8).abs() < MATCH_TOL);
    assert!((model.total_mass() - 5.3).abs() < MATCH_TOL);
}
