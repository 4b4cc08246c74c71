//! In the paper configuration (`scenarios/*.toml`, docs/paper-config.md) the
//! impedance carries the force regulation, so switching from dynamic to
//! another impedance mode changes the late-window (0.5-0.8 s) Fy max error by
//! at least 20 %; and the
//! dynamic schedule K_i = K |s_i| holds exactly for a hand-set joint velocity.

use dynimp::control::hybrid::impedance_filter::schedule_s;
use dynimp::control::impedance::{
    Impedance, ImpedanceParams, ScheduleMap, ScheduleParams, ScheduleSource, TASK_AXES,
};
use dynimp::kinematics::{tool_jacobian, tool_pose};
use dynimp::metrics::Channel;
use dynimp::model::JointVec;
use dynimp::scenario::Scenario;
use dynimp::sim::{RunOptions, run};

use crate::support;

/// "Changes": the smaller late error is at most this fraction of the larger.
const CHANGE_RATIO: f64 = 0.8;
/// K_i against K |s_i| (relative).
const SCHEDULE_REL_TOL: f64 = 1e-12;

fn late_fy_pct(file: &str, mode: Option<ImpedanceParams>) -> f64 {
    let path = support::repo().join("scenarios").join(file);
    let mut scenario = Scenario::load(&path).unwrap();
    if let Some(m) = mode {
        scenario.set_impedance(m);
    }
    let s = run(&scenario, &RunOptions::default()).unwrap().summary;
    s.metrics
        .get(Channel::Fy)
        .unwrap()
        .max_abs_error_late_pct
        .unwrap()
        .abs()
}

fn differ(a: f64, b: f64) -> bool {
    a.min(b) <= CHANGE_RATIO * a.max(b)
}

#[test]
fn switching_the_impedance_mode_changes_the_late_force_error() {
    let none = late_fy_pct("wipe_dynamic.toml", Some(ImpedanceParams::None));
    let fixed = late_fy_pct("wipe_fixed.toml", None);
    let dynamic = late_fy_pct("wipe_dynamic.toml", None);
    eprintln!("late Fy max error (%): none {none}, fixed {fixed}, dynamic {dynamic}");
    // Table 5's fixed impedance and none differ less (3.42 % against
    // 2.54 %): the claim is about dynamic.
    assert!(differ(none, dynamic), "none {none} vs dynamic {dynamic}");
    assert!(differ(fixed, dynamic), "fixed {fixed} vs dynamic {dynamic}");
}

#[test]
fn dynamic_stiffness_is_design_gain_times_abs_s() {
    let arm = dynimp::builtins::arm().unwrap();
    let q = JointVec::<6>::from([-0.47, 0.12, -0.77, 0.01, -0.92, -0.47]);
    let qd = JointVec::<6>::from([0.3, -0.2, 0.25, 0.1, -0.15, 0.05]);
    let j = tool_jacobian(&arm, &q);
    let r = tool_pose(&arm, &q).rotation;
    // By hand: w = (J^T)^-1 D q', then tool axes.
    let d = JointVec::<6>::from_fn(|i, _| arm.joints[i].damping);
    let w = j.transpose().try_inverse().unwrap() * d.component_mul(&qd);
    let lin = r.transpose() * nalgebra::Vector3::new(w[0], w[1], w[2]);
    let ang = r.transpose() * nalgebra::Vector3::new(w[3], w[4], w[5]);
    let s_hand = [lin.x, lin.y, lin.z, ang.x, ang.y, ang.z];
    let s = schedule_s(&arm, &j, &r, &qd, ScheduleMap::InverseTranspose);
    let k = 1e5;
    let params = ImpedanceParams::Dynamic(ScheduleParams {
        design_gain: k,
        zeta: 0.7,
        omega_n: 60.0,
        s_floor: 1e-12,
        s_source: ScheduleSource::Velocity,
        s_map: ScheduleMap::InverseTranspose,
    });
    let mut imp = Impedance::new(params, [true; TASK_AXES], None);
    imp.update(&[0.0; TASK_AXES], &s, 1e-4);
    let (ki, _, _) = imp.coefficients();
    for i in 0..TASK_AXES {
        assert!(s_hand[i].abs() > 1e-6, "axis {i}: s too small to test");
        let expected = k * s_hand[i].abs();
        assert!(
            (ki[i] - expected).abs() <= SCHEDULE_REL_TOL * expected,
            "axis {i}: K_i {} vs K |s_i| {expected}",
            ki[i]
        );
    }
}
