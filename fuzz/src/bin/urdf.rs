//! Fuzz target: URDF loading.
//!
//! Any input must either give an arm or a `ModelError`; never a panic. A
//! loaded arm's forward kinematics, mass matrix and gravity torque at the
//! zero pose are computed too, so that a model that loads but breaks the
//! dynamics is found as well.

use dynimp::dynamics::{gravity_torque, mass_matrix};
use dynimp::kinematics::forward_kinematics;
use dynimp::math::Vec3;
use dynimp::model::{Arm, JointVec};

fn main() {
    afl::fuzz!(|data: &[u8]| {
        let Ok(text) = std::str::from_utf8(data) else {
            return;
        };
        if let Ok(arm) = Arm::from_urdf_str(text) {
            let q = JointVec::zeros();
            let _ = forward_kinematics(&arm, &q);
            let _ = mass_matrix(&arm, &q);
            let _ = gravity_torque(&arm, &q, &Vec3::new(0.0, 0.0, -9.81));
        }
    });
}
