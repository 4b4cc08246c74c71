//! The hybrid controller's torque recomputed independently from the paper's
//! equations (Sections 3.1-3.3) and its impedance filter (Section 4), written
//! out here term by term, in every impedance mode: `none`, `fixed` (Table 5),
//! `dynamic` (K_i = K |s_i|, s = J^-T D q' in tool axes) and `matched`.

use dynimp::control::impedance::{ImpedanceParams, ScheduleParams};
use dynimp::control::{Controller, HybridAxes, HybridController, HybridParams, Sensors};
use dynimp::dynamics::gravity_torque;
use dynimp::ik::{self, IkOptions};
use dynimp::kinematics::{forward_kinematics, tool_jacobian_from};
use dynimp::math::{Mat3, Pose, Vec3, Wrench, rot_x, rot_y, rot_z};
use dynimp::model::JointVec;
use dynimp::task::TaskTarget;

use crate::support::arm;

/// Agreement between the controller and the recomputation (N m).
const TORQUE_TOL_NM: f64 = 1e-9;
/// Agreement of the hand posture decomposition with the posture (rotation-matrix norm).
const DECOMPOSITION_TOL: f64 = 1e-12;

/// The paper's task axes: force on tool y, moments about tool x and z.
fn axes() -> HybridAxes {
    HybridAxes {
        force: [false, true, false],
        moment: [true, false, true],
    }
}

/// The impedance of one mode, recomputed: (K, C, M) per task axis for the
/// schedule variable `s` (dynamic only), then the semi-implicit Euler step
/// `x_e'' = (F_err - C x_e' - K x_e) / M`, `x_e' += x_e'' dt`, `x_e += x_e' dt`.
enum Recomputed {
    None,
    Constant([f64; 6], [f64; 6], [f64; 6]),
    Scheduled(ScheduleParams),
}

impl Recomputed {
    fn coefficients(&self, s: &[f64; 6]) -> ([f64; 6], [f64; 6], [f64; 6]) {
        match self {
            Recomputed::None => ([0.0; 6], [0.0; 6], [0.0; 6]),
            Recomputed::Constant(k, c, m) => (*k, *c, *m),
            Recomputed::Scheduled(p) => {
                let k: [f64; 6] =
                    std::array::from_fn(|i| p.design_gain * s[i].abs().max(p.s_floor));
                (
                    k,
                    k.map(|k| 2.0 * p.zeta * k / p.omega_n),
                    k.map(|k| k / (p.omega_n * p.omega_n)),
                )
            }
        }
    }
}

/// Stiffness (N/m; N m/rad) handed to the `matched` mode: any positive set
/// serves, the test checks that the filter uses it with the dynamic poles.
const MATCHED_STIFFNESS: [f64; 6] = [0.0, 2.0e3, 0.0, 5.0, 0.0, 3.0];
/// The impedance must move the torque by at least this (N m) against mode
/// `none`, so that the comparison proves x_e enters the law.
const IMPEDANCE_EFFECT_NM: f64 = 1e3 * TORQUE_TOL_NM;
/// The reference's rotation rate, fed forward, must move the torque by at
/// least this (N m), so that the comparison proves the law reads it.
const FEED_FORWARD_EFFECT_NM: f64 = 1e3 * TORQUE_TOL_NM;

#[test]
fn torque_matches_the_equations_over_two_updates_in_every_mode() {
    let table5 = ImpedanceParams::Fixed {
        stiffness: [0.0, 1e4, 0.0, 1e4, 0.0, 1e4],
        damping: [0.0, 1.0, 0.0, 1.0, 0.0, 1.0],
        inertia: [0.0, 10.0, 0.0, 1.0, 0.0, 1.0],
    };
    let schedule = ScheduleParams::default();
    let poles = |k: f64| {
        (
            2.0 * schedule.zeta * k / schedule.omega_n,
            k / (schedule.omega_n * schedule.omega_n),
        )
    };
    let cases = [
        (ImpedanceParams::None, None, Recomputed::None),
        (
            table5,
            None,
            Recomputed::Constant(
                [0.0, 1e4, 0.0, 1e4, 0.0, 1e4],
                [0.0, 1.0, 0.0, 1.0, 0.0, 1.0],
                [0.0, 10.0, 0.0, 1.0, 0.0, 1.0],
            ),
        ),
        (
            ImpedanceParams::Dynamic(schedule),
            None,
            Recomputed::Scheduled(schedule),
        ),
        (
            ImpedanceParams::Matched(schedule),
            Some(MATCHED_STIFFNESS),
            Recomputed::Constant(
                MATCHED_STIFFNESS,
                MATCHED_STIFFNESS.map(|k| poles(k).0),
                MATCHED_STIFFNESS.map(|k| poles(k).1),
            ),
        ),
    ];
    for (impedance, matched, recomputed) in cases {
        let mode = impedance.mode_name();
        check_two_updates(impedance, matched, &recomputed, mode);
    }
}

fn check_two_updates(
    impedance: ImpedanceParams,
    matched: Option<[f64; 6]>,
    recomputed: &Recomputed,
    mode: &str,
) {
    let arm = arm();
    let g_w = Vec3::new(0.0, 0.0, -9.81);
    let params = HybridParams::default();
    let dt = params.control_dt_s;
    let mut controller =
        HybridController::new(&arm, params.clone(), impedance, axes(), g_w, matched);

    // A flush start pose of the wipe, and a measured state slightly off it.
    let r_ref = Mat3::identity();
    let p_ref = Vec3::new(0.1, 0.37, 0.6);
    let seed = JointVec::<6>::from([0.0, -0.6, 1.6, 0.0, 0.6, 0.0]);
    let q_flush = ik::solve(
        &arm,
        &Pose::new(r_ref, p_ref),
        &seed,
        params.ik_method,
        &IkOptions::default(),
    )
    .unwrap()
    .q;
    let q1 = q_flush + JointVec::<6>::from([0.003, -0.002, 0.004, 0.01, -0.008, 0.006]);
    let q2 = q1 + JointVec::<6>::from([0.0004, 0.0003, -0.0002, 0.001, 0.0007, -0.0005]);
    let v = JointVec::<6>::from([0.1, -0.2, 0.05, 0.3, -0.1, 0.2]);
    let wrench = Wrench {
        force: Vec3::new(1.0, 7.0, -2.0),
        moment: Vec3::new(0.01, 0.02, -0.03),
    };
    // The reference moves along -x at 0.3 m/s between the two updates and
    // turns at `w_ref` (rad/s, world): its twist, which the law feeds forward.
    let v_ref = Vec3::new(-0.3, 0.0, 0.0);
    let w_ref = Vec3::new(0.2, -0.4, 0.1);
    let p_refs = [p_ref, p_ref + v_ref * dt];

    let mut int_e = JointVec::<6>::zeros();
    let mut int_f = Vec3::zeros();
    let mut int_m = Vec3::zeros();
    let mut q_hat_prev = None;
    let mut q_hat_none_prev = None;
    // The impedance filter's state per task axis (m or rad, and its rate).
    let (mut x_e, mut x_e_dot) = ([0.0f64; 6], [0.0f64; 6]);
    for (k, q) in [q1, q2].iter().enumerate() {
        let p_ref = p_refs[k];
        let target = TaskTarget {
            pose: Pose::new(r_ref, p_ref),
            velocity_w: v_ref,
            angular_velocity_w: w_ref,
            force_tool: Vec3::new(0.0, 10.0, 0.0),
            moment_tool: Vec3::zeros(),
        };
        let tau = controller.step(
            &Sensors {
                q: *q,
                v,
                wrench_tool: wrench,
            },
            &forward_kinematics(&arm, q),
            &target,
        );

        // Measured tool pose and Jacobian.
        let poses = forward_kinematics(&arm, q);
        let (p, r) = (poses.tool.translation, poses.tool.rotation);
        let j = tool_jacobian_from(&poses);
        // Virtual target in the compliance (tool) frame: the position error
        // along tool x and z from the reference, along tool y (force) none.
        let (x_tool, z_tool) = (r.column(0).into_owned(), r.column(2).into_owned());
        let y_tool = r.column(1).into_owned();
        // Force on y, moments on x and z (tool axes), the impedance's input.
        let f_err = Vec3::new(0.0, 10.0 - 7.0, 0.0);
        let m_err = Vec3::new(-0.01, 0.0, 0.03);
        // The schedule variable s = J^-T D q' (world), in tool axes.
        let d = JointVec::<6>::from_fn(|i, _| arm.joints[i].damping);
        let w = j.transpose().try_inverse().unwrap() * d.component_mul(&v);
        let s_lin = r.transpose() * Vec3::new(w[0], w[1], w[2]);
        let s_ang = r.transpose() * Vec3::new(w[3], w[4], w[5]);
        let s = [s_lin.x, s_lin.y, s_lin.z, s_ang.x, s_ang.y, s_ang.z];
        let (kk, cc, mm) = recomputed.coefficients(&s);
        let err6 = [f_err.x, f_err.y, f_err.z, m_err.x, m_err.y, m_err.z];
        // Active axes: the force axis y and the moment axes x and z.
        for i in [1, 3, 5] {
            if mm[i] > 0.0 {
                x_e_dot[i] += (err6[i] - cc[i] * x_e_dot[i] - kk[i] * x_e[i]) / mm[i] * dt;
                x_e[i] += x_e_dot[i] * dt;
            }
        }
        let e_p = p_ref - p;
        let p_hat_none = p + x_tool * x_tool.dot(&e_p) + z_tool * z_tool.dot(&e_p);
        // x_e along the force axis (tool y).
        let p_hat = p_hat_none + y_tool * x_e[1];
        // Posture: E = R_ref^T R = Rx(a) Rz(c) Ry(b); keep Rx(a) Rz(c), drop
        // Ry(b), and add x_e to the kept angles (the moment axes).
        let e_rot = r_ref.transpose() * r;
        let a = e_rot[(2, 1)].atan2(e_rot[(1, 1)]);
        let c = (-e_rot[(0, 1)]).asin();
        let r_hat_none = r_ref * rot_x(a) * rot_z(c);
        let r_hat = r_ref * rot_x(a + x_e[3]) * rot_z(c + x_e[5]);
        // Check the split: the residual is a pure rotation about tool y.
        let b = e_rot[(0, 2)].atan2(e_rot[(0, 0)]);
        assert!((rot_x(a) * rot_z(c) * rot_y(b) - e_rot).norm() < DECOMPOSITION_TOL);
        let solve = |r_hat: Mat3, p_hat: Vec3, seed: Option<JointVec<6>>| {
            ik::solve(
                &arm,
                &Pose::new(r_hat, p_hat),
                &seed.unwrap_or(*q),
                params.ik_method,
                &IkOptions::default(),
            )
            .unwrap()
            .q
        };
        let q_hat = solve(r_hat, p_hat, q_hat_prev);
        q_hat_prev = Some(q_hat);
        let q_hat_none = solve(r_hat_none, p_hat_none, q_hat_none_prev);
        q_hat_none_prev = Some(q_hat_none);
        // Joint PID; the derivative acts on the measured rates, with the
        // reference's velocity (tool x and z) and its rotation rate about
        // the posture axis (tool y) fed forward, and the motion along the
        // force axis (tool y) left undamped: all through J^-1. No moment
        // admittance here (its gain is 0 by default).
        let e = q_hat - q;
        int_e += e * dt;
        let v_tool = j.fixed_rows::<3>(0) * v;
        let v_free = x_tool * x_tool.dot(&v_ref)
            + z_tool * z_tool.dot(&v_ref)
            + y_tool * y_tool.dot(&v_tool);
        let w_free = y_tool * y_tool.dot(&w_ref);
        let twist =
            nalgebra::Vector6::new(v_free.x, v_free.y, v_free.z, w_free.x, w_free.y, w_free.z);
        let q_free_dot = j.try_inverse().unwrap() * twist;
        let e_dot = q_free_dot - v;
        let tau_po = JointVec::<6>::from_fn(|i, _| {
            params.kp[i] * e[i] + params.ki[i] * int_e[i] + params.kd[i] * e_dot[i]
        });
        // The rotation feed-forward must move the torque: Kd J^-1 [0; w_free].
        let w_only = nalgebra::Vector6::new(0.0, 0.0, 0.0, w_free.x, w_free.y, w_free.z);
        let w_effect =
            JointVec::<6>::from_fn(|i, _| params.kd[i] * (j.try_inverse().unwrap() * w_only)[i]);
        assert!(
            w_effect.amax() > FEED_FORWARD_EFFECT_NM,
            "{mode}, update {k}: the rotation feed-forward moves the torque by only {}",
            w_effect.amax()
        );
        // The joint error toward the virtual target without x_e.
        let e_none = q_hat_none - q;
        // Force and moment PI through J^T.
        int_f += f_err * dt;
        int_m += m_err * dt;
        let f_w = r * (f_err * params.force_kp + int_f * params.force_ki);
        let m_w = r * (m_err * params.moment.kp + int_m * params.moment.ki);
        let tau_fm =
            j.fixed_rows::<3>(0).transpose() * f_w + j.fixed_rows::<3>(3).transpose() * m_w;
        let expected = tau_po + tau_fm + gravity_torque(&arm, q, &g_w);
        assert!(
            (tau - expected).amax() < TORQUE_TOL_NM,
            "{mode}, update {k}: {tau} vs {expected}"
        );
        // With an impedance, x_e must move the torque: Kp (q_hat - q_hat_none).
        if !matches!(recomputed, Recomputed::None) {
            let effect = JointVec::<6>::from_fn(|i, _| params.kp[i] * (e[i] - e_none[i]));
            assert!(
                effect.amax() > IMPEDANCE_EFFECT_NM,
                "{mode}, update {k}: x_e {x_e:?} moves the torque by only {}",
                effect.amax()
            );
        }
    }
}
