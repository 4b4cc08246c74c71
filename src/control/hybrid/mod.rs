//! The paper's hybrid controller in typed stages.
//!
//! [`HybridController`]: the paper's hybrid position / posture / force /
//! moment control through inverse kinematics (Sections 3.1-3.3), with the
//! impedance of Section 4 on the force- and moment-controlled axes:
//!
//! ```text
//! e_p     = R^T (p_ref - p)                          position error, tool axes
//! p_hat   = p + R (S_p e_p + S_f x_e,lin)             virtual target position
//! E       = R_ref^T R = R_free R_ctrl                 posture decomposition (posture.rs)
//! R_hat   = R_ref R_free(angles_free + S_m x_e,rot)   virtual target posture
//! q_hat   = IK(p_hat, R_hat)                          warm-started at the last q_hat
//! tau_po  = Kp e + Ki int(e) + Kd (q_f' - q')        joint PID (Section 3.1), e = q_hat - q
//! q_f'    = J^-1 [R S_p R^T p_ref' + R S_f R^T J_v q';   reference twist (p_ref', w_ref)
//!                 R (S_o R^T w_ref + w_m)]            fed forward, force-axis motion left
//!                                                     undamped while the sensor feels contact
//! w_m     = LPF(W clamp(A m_err, +-w_max))            moment admittance: the rate the
//!                                                     moment axes are damped toward
//! w(cop)  cop = (-Mx/Fy, ., Mz/Fy)                    centre-of-pressure weight, 1 on an
//!                                                     edge, 0 flush
//! W       = diag(w) with the gate, I without          centre-of-pressure gate
//! w_max,i = w_max - w_i (w_max - clamp(k |e_i|, w_floor, w_max))  with the alignment gain k
//!                                                     (gate or not): e the tilt felt through
//!                                                     the force's direction (alignment.rs),
//!                                                     so an edge turn slows near flush
//! f_err   = S_f (f_ref - f),  m_err = S_m (m_ref - m) tool axes
//! tau_f   = J_v^T R (Kfp f_err + Kfi int(f_err) + Kfd LPF(f_err'))  Section 3.3 (integral
//!                                                     clamped; the derivative a project addition)
//! tau_m   = J_w^T R (Kmp (I - W) m_err + Kmi int(m_err))  int held while w_m is at its
//!                                                     bound (gate: while W_i > 0)
//! tau     = tau_po + tau_f + tau_m + g(q)
//! ```
//!
//! `R_ref` is the reference posture of the tool. All switches act in one
//! frame, the compliance frame: the measured tool frame `R` (y = pad
//! normal). `S_f`, `S_p = I - S_f` select tool axes of the force and
//! position errors, so position and force control never act on the same
//! axis, even on a tilted wall; `S_m`, `S_o` select rotations about the axes
//! of `R_ref^T R` (posture.rs). `R`, `p` are the measured tool posture and position (forward
//! kinematics of the measured joints), `f`, `m`
//! the sensor's reading (the wrench the pad exerts on the surface, about the
//! tool origin, tool axes), and `J_v`, `J_w` the linear and angular rows of
//! the tool Jacobian in world axes. `g(q)` is the nominal gravity torque: a
//! project addition (the paper's Equation for tau has no gravity term), on
//! by default and switchable.
//!
//! Project choices that differ from the paper's literal law (the first and
//! the last because the literal form is unstable here):
//! - The PID's derivative acts on the measured joint rates with the
//!   reference's twist fed forward, `Kd (q_f' - q')`, instead of on
//!   `d/dt (q_hat - q)`. With the free axes following the measurement,
//!   `q_hat - q` is an oblique projection of the joint error: the literal
//!   derivative leaves the free directions undamped and, together with the
//!   non-symmetric joint-space stiffness `Kp J^-1 S J`, made the arm flutter
//!   and diverge within 20 ms even in free space (the kinematic instability
//!   of joint-space hybrid control). Here only the translation along the
//!   force axes is left undamped, as in the paper (joint damping there
//!   would resist following a moving wall); the free rotations are damped.
//! - Gravity compensation (above).
//! - Anti-windup: each integral's contribution is clamped
//!   (`force_integral_limit_n`, `moment.integral_limit_n_m`).
//! - A guarded approach: until the sensor reads more than
//!   `contact_force_threshold_n` along the force axes (a gap at the start,
//!   or contact lost), the force axes are damped like the others and the
//!   force integral is held; otherwise the free force axis runs away. The
//!   moment loop is off and its integral held likewise.
//!
//! Dynamic impedance schedules on a joint quantity `u`
//! (`impedance.s_source`): the measured joint rates q' (`velocity`, the
//! default, the ramp of the paper's final-value derivation, Section 4.2) or
//! the joint accelerations (`acceleration`), estimated from the measured
//! rates by a backward difference at the control period, low-passed by a
//! first-order filter of cut-off `accel_filter_hz`. `impedance.s_map` maps
//! it to task axes ([`impedance_filter::schedule_s`]): `inverse_transpose` (default),
//! s = J^-T D u expressed in the tool frame (with u = q' the joint viscous
//! torque seen at the tool, N and N m; then x_e(inf) = 1/K,
//! docs/paper-config.md), or `literal`, component i of D J^T u driving task
//! axis i (the paper's `K_i = K (D J^T a)` read component-wise; no physical
//! basis, kept for the tuned configuration). `D` is the model's viscous
//! joint friction (diagonal).
//!
//! The law is a composition of typed stages, one file each, each with its
//! own state and `update` and its equation in its module docs:
//! [`start_hold`] (a pressed start in static balance), [`impedance_filter`]
//! (x_e from the errors, s from the joints), [`virtual_target`] (p_hat,
//! R_hat, q_hat), [`joint_pid`] (tau_po with the twist fed forward),
//! [`force_loop`] (tau_f) and [`moment_law`] (tau_m and w_m; its switches a
//! [`moment_law::MomentLaw`] read from `[controller.moment]`
//! ([`moment_params`]), whose shape is the law's, so an invalid
//! combination cannot be held), with [`centre_of_pressure`] and
//! [`alignment`] the moment law's readings of the contact. [`HybridParams`]
//! is the `[controller]` table they are built from.

pub mod alignment;
pub mod centre_of_pressure;
pub mod force_loop;
pub mod impedance_filter;
pub mod joint_pid;
pub mod moment_law;
pub mod moment_params;
mod params;
pub mod start_hold;
pub mod virtual_target;

pub use params::HybridParams;

use serde::{Deserialize, Serialize};

use crate::columns::ColumnGroup;
use crate::control::impedance::{ImpedanceParams, TASK_AXES, TASK_AXIS_NAMES};
use crate::control::posture::{AxisMask, select};
use crate::control::{Controller, ControllerDiagnostics, ControllerStats, JointTorques, Sensors};
use crate::dynamics::gravity_torque_from;
use crate::kinematics::{ChainPoses, tool_jacobian_from};
use crate::math::Vec3;
use crate::model::{Arm, JointVec};
use crate::task::TaskTarget;

use force_loop::ForceLoop;
use impedance_filter::ImpedanceFilter;
use joint_pid::{JointPid, reference_rates};
use moment_law::MomentLoop;
use start_hold::StartHold;
use virtual_target::{VirtualTarget, target_pose};

/// Which task axes are force- and moment-controlled (tool axes x, y, z).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HybridAxes {
    /// Diagonal of S_f: force-controlled translation axes.
    pub force: AxisMask,
    /// Diagonal of S_m: moment-controlled rotation axes.
    pub moment: AxisMask,
}

/// The paper's hybrid controller (see the module docs for the law).
#[derive(Debug, Clone)]
pub struct HybridController {
    model: Arm,
    axes: HybridAxes,
    gravity_w: Vec3,
    gravity_compensation: bool,
    /// Force (N) along the force axes above which the sensor counts as touching.
    contact_threshold_n: f64,
    /// Control period (s).
    dt: f64,
    start_hold: StartHold,
    impedance: ImpedanceFilter,
    virtual_target: VirtualTarget,
    joint_pid: JointPid,
    force: ForceLoop,
    moment: MomentLoop,
    /// Control updates made.
    updates: u64,
}

impl HybridController {
    /// A controller at rest, updated every `params.control_dt_s`.
    /// `gravity_w` is the gravity it compensates (m/s^2, world);
    /// `matched_stiffness` is the constant K_i of mode `matched` (see
    /// [`crate::control::impedance::Impedance::new`]). Parameters must have
    /// passed their `validate`.
    pub fn new(
        model: &Arm,
        params: HybridParams,
        impedance: ImpedanceParams,
        axes: HybridAxes,
        gravity_w: Vec3,
        matched_stiffness: Option<[f64; TASK_AXES]>,
    ) -> Self {
        let active = std::array::from_fn(|i| {
            if i < 3 {
                axes.force[i]
            } else {
                axes.moment[i - 3]
            }
        });
        Self {
            model: model.clone(),
            axes,
            gravity_w,
            gravity_compensation: params.gravity_compensation,
            contact_threshold_n: params.contact_force_threshold_n,
            dt: params.control_dt_s,
            start_hold: StartHold::new(false),
            impedance: ImpedanceFilter::new(
                impedance,
                active,
                matched_stiffness,
                params.accel_filter_hz,
            ),
            virtual_target: VirtualTarget::new(params.ik_method),
            joint_pid: JointPid::new(params.kp, params.ki, params.kd),
            force: ForceLoop::new(
                params.force_kp,
                params.force_ki,
                params.force_kd_s,
                params.force_integral_limit_n,
                params.force_rate_filter_hz,
            ),
            moment: MomentLoop::new(&params.moment, params.contact_force_threshold_n),
            updates: 0,
        }
    }

    /// The same controller holding, if `armed`, the wrench felt at the first
    /// update (a pressed start at rest; [`start_hold`]). Joints with
    /// ki = 0 get no preload.
    pub fn with_start_hold(mut self, armed: bool) -> Self {
        self.start_hold = StartHold::new(armed);
        self
    }
}

/// The step weight of a first-order low-pass of cut-off `hz` (Hz) updated
/// every `dt` (s): `y += (x - y) * alpha`.
fn lowpass_alpha(hz: f64, dt: f64) -> f64 {
    let tau = 1.0 / (std::f64::consts::TAU * hz);
    dt / (tau + dt)
}

/// Clamps an integral state so that each component of `gain * integral`
/// stays within `+-limit` (anti-windup).
fn clamp_integral(integral: Vec3, gain: f64, limit: f64) -> Vec3 {
    if gain <= 0.0 {
        return integral;
    }
    let bound = limit / gain;
    integral.map(|v| v.clamp(-bound, bound))
}

impl Controller for HybridController {
    fn step(
        &mut self,
        sensors: &Sensors,
        poses: &ChainPoses<6>,
        target: &TaskTarget,
    ) -> JointTorques {
        self.updates += 1;
        let jacobian = tool_jacobian_from(poses);
        let r = poses.tool.rotation;
        let wrench = &sensors.wrench_tool;
        let hold = self.start_hold.update(
            &jacobian,
            &r,
            wrench,
            &target.moment_tool,
            &self.axes.moment,
        );
        if let Some(hold) = hold {
            self.joint_pid.preload(&hold);
        }

        // Force and moment errors (tool axes), Section 3.3.
        let f_err = select(&self.axes.force, &(target.force_tool - wrench.force));
        let m_err = select(&self.axes.moment, &(target.moment_tool - wrench.moment));
        // Until the sensor feels the surface, the force axes are damped like
        // the others and the force integral is held: a guarded approach.
        let touching = select(&self.axes.force, &wrench.force).norm() > self.contact_threshold_n;

        let (x_lin, x_rot) = self.impedance.update(
            &self.model,
            &sensors.v,
            &jacobian,
            &r,
            (&f_err, &m_err),
            self.dt,
        );
        let pose = target_pose(
            &poses.tool,
            &target.pose,
            (&x_lin, &x_rot),
            touching,
            &self.axes,
        );
        let q_hat = self.virtual_target.update(&self.model, &pose, &sensors.q);

        // The tool's measured velocity (world) and, for the moment law, its
        // velocity and angular velocity in tool axes.
        let v_tool = jacobian.fixed_rows::<3>(0) * sensors.v;
        let omega_tool = r.transpose() * (jacobian.fixed_rows::<3>(3) * sensors.v);
        let moment = self.moment.update(
            &m_err,
            wrench,
            (&(r.transpose() * v_tool), &omega_tool),
            touching,
            &r,
            self.dt,
        );
        let q_ref_rate = reference_rates(
            &jacobian,
            &r,
            &self.axes,
            target,
            &v_tool,
            touching,
            &moment.rate,
        );
        let tau_po = self
            .joint_pid
            .update(&q_hat, &sensors.q, &sensors.v, &q_ref_rate, self.dt);

        // Force and moment through J^T (Section 3.3).
        let f_cmd_w = self.force.update(&f_err, touching, &r, self.dt);
        let j_v = jacobian.fixed_rows::<3>(0);
        let j_w = jacobian.fixed_rows::<3>(3);
        let tau_fm = j_v.transpose() * f_cmd_w + j_w.transpose() * moment.command_w;

        let tau_g = if self.gravity_compensation {
            gravity_torque_from(&self.model, poses, &self.gravity_w)
        } else {
            JointVec::zeros()
        };
        tau_po + tau_fm + tau_g
    }

    fn trace_columns(&self) -> Vec<ColumnGroup> {
        let group = |prefix: &str, unit: &'static str, meaning: &str| {
            ColumnGroup::new(
                TASK_AXIS_NAMES.iter().map(|a| format!("{prefix}_{a}")),
                unit,
                "task axes",
                meaning,
            )
        };
        vec![
            group(
                "K",
                "N/m or N m/rad",
                "impedance stiffness K_i per task axis (0 where inactive)",
            ),
            group(
                "C",
                "N s/m or N m s/rad",
                "impedance damping C_i per task axis (0 where inactive)",
            ),
            group(
                "M",
                "kg or kg m^2",
                "impedance inertia M_i per task axis (0 where inactive)",
            ),
        ]
    }

    fn trace_values(&self, out: &mut Vec<f64>) {
        let (stiffness, damping, inertia) = self.impedance.impedance().coefficients();
        out.extend(stiffness);
        out.extend(damping);
        out.extend(inertia);
    }

    fn diagnostics(&self) -> ControllerDiagnostics {
        let ik = self.virtual_target.counts();
        ControllerDiagnostics {
            stats: ControllerStats {
                updates: self.updates,
                ik_failures: ik.failures,
                ik_mean_iterations: ik.iterations as f64 / self.updates.max(1) as f64,
                ik_max_iterations: ik.max_iterations,
            },
            impedance: self.impedance.impedance().stats(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::hybrid::centre_of_pressure::tests::point_forces;
    use crate::control::hybrid::moment_params::{AdmittanceParams, GateParams, MomentParams};
    use crate::control::{JointTorques, Sensors};
    use crate::kinematics::forward_kinematics;
    use crate::math::{Mat3, Pose, Wrench};

    /// Agreement of the derivative term with its hand formula (N m).
    const TORQUE_TOL_NM: f64 = 1e-9;

    fn arm() -> Arm {
        Arm::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/rpy6.urdf")).unwrap()
    }

    /// The wall-wiping task's axes: force along the pad normal (tool y),
    /// moments about tool x and z.
    const AXES: HybridAxes = HybridAxes {
        force: [false, true, false],
        moment: [true, false, true],
    };

    fn controller(arm: &Arm, params: HybridParams) -> HybridController {
        let g = Vec3::new(0.0, 0.0, -9.81);
        HybridController::new(arm, params, ImpedanceParams::None, AXES, g, None)
    }

    /// A posture of the arm at the wiping task's start, its chain poses, and
    /// a target there pressing 10 N along the pad normal.
    fn pressing(arm: &Arm) -> (JointVec<6>, ChainPoses<6>, TaskTarget) {
        let q = JointVec::<6>::from([-0.4718, 0.1160, -0.7691, 0.0, -0.9177, -0.4718]);
        let poses = forward_kinematics(arm, &q);
        let target = TaskTarget {
            pose: Pose::new(Mat3::identity(), poses.tool.translation),
            velocity_w: Vec3::zeros(),
            angular_velocity_w: Vec3::zeros(),
            force_tool: Vec3::new(0.0, 10.0, 0.0),
            moment_tool: Vec3::zeros(),
        };
        (q, poses, target)
    }

    /// The torques of two controllers fed the same two updates of `wrench`.
    fn two_updates(
        arm: &Arm,
        a: HybridParams,
        b: HybridParams,
        wrench: Wrench,
    ) -> [(JointTorques, JointTorques); 2] {
        let (mut ca, mut cb) = (controller(arm, a), controller(arm, b));
        let (q, poses, target) = pressing(arm);
        let sensors = Sensors {
            q,
            v: JointVec::zeros(),
            wrench_tool: wrench,
        };
        std::array::from_fn(|_| {
            (
                ca.step(&sensors, &poses, &target),
                cb.step(&sensors, &poses, &target),
            )
        })
    }

    /// A flush contact (the centre of pressure within f0 a): the gated
    /// controller, admittance and all, commands exactly the torques of the
    /// ungated moment PI without an admittance.
    #[test]
    fn on_a_flush_contact_the_gated_law_is_the_moment_pi() {
        let arm = arm();
        let pi = HybridParams::default();
        let gated = HybridParams {
            moment: MomentParams {
                admittance: Some(AdmittanceParams::Fixed {
                    gain_rad_per_n_m_s: [5.333, 0.0, 16.0],
                    rate_limit_rad_s: 1.6,
                    filter_hz: 10.0,
                    gate: Some(GateParams {
                        cop_fraction: [0.1, 0.3],
                    }),
                }),
                ..pi.moment.clone()
            },
            ..pi.clone()
        };
        // cop 3 mm about x (0.05 a), 0.6 mm about z (0.03 a): w = 0.
        let flush = point_forces(&[(0.0006, -0.003, 9.0)]);
        for (k, (a, b)) in two_updates(&arm, gated, pi, flush).iter().enumerate() {
            assert_eq!(a, b, "update {k}");
        }
    }

    /// An edge contact (w = 1 about x and z): the gated moment PI is off, its
    /// proportional term scaled to 0 and its integral held, so the torques
    /// are those of a controller without moment gains.
    #[test]
    fn on_an_edge_contact_the_gated_moment_pi_is_off() {
        let arm = arm();
        // A gate on an admittance of zero gains (the gate's default fractions).
        let gated = HybridParams {
            moment: MomentParams {
                admittance: Some(AdmittanceParams::Fixed {
                    gain_rad_per_n_m_s: [0.0; 3],
                    rate_limit_rad_s: 0.0,
                    filter_hz: 10.0,
                    gate: Some(GateParams {
                        cop_fraction: [0.5, 0.8],
                    }),
                }),
                ..MomentParams::default()
            },
            ..HybridParams::default()
        };
        let none = HybridParams {
            moment: MomentParams {
                kp: 0.0,
                ki: 0.0,
                ..MomentParams::default()
            },
            ..HybridParams::default()
        };
        let edge = point_forces(&[(0.02, -0.06, 9.0)]);
        for (k, (a, b)) in two_updates(&arm, gated, none, edge).iter().enumerate() {
            assert_eq!(a, b, "update {k}");
        }
    }

    /// Two controllers alike but for `force_kd_s` see the same two updates;
    /// their torques differ by `J_v^T R (0, Kfd alpha (f_err,2 - f_err,1) / dt, 0)`:
    /// the first update has no previous error (no derivative), the second a
    /// first-order low-pass step `alpha = dt / (1 / (2 pi f_c) + dt)` from 0.
    /// Only the force axis (tool y) counts: the x and z force changes are
    /// position-controlled axes.
    #[test]
    fn the_force_derivative_adds_its_low_passed_rate_on_the_force_axes() {
        let arm = arm();
        let kfd = 0.04;
        let f_c = 300.0;
        let base = HybridParams::default();
        let with = HybridParams {
            force_kd_s: kfd,
            force_rate_filter_hz: f_c,
            ..base.clone()
        };
        let mut c0 = controller(&arm, base.clone());
        let mut c1 = controller(&arm, with);
        let (q, poses, target) = pressing(&arm);
        let forces = [Vec3::new(0.5, 9.0, -0.3), Vec3::new(-0.2, 9.4, 0.6)];
        let dt = base.control_dt_s;
        for (k, f) in forces.iter().enumerate() {
            let sensors = Sensors {
                q,
                v: JointVec::zeros(),
                wrench_tool: Wrench {
                    force: *f,
                    moment: Vec3::zeros(),
                },
            };
            let diff = c1.step(&sensors, &poses, &target) - c0.step(&sensors, &poses, &target);
            let rate_y = if k == 0 {
                0.0
            } else {
                let alpha = dt / (1.0 / (std::f64::consts::TAU * f_c) + dt);
                // f_err = f_ref - f, so its change is minus the force's.
                alpha * -(forces[1].y - forces[0].y) / dt
            };
            let j = tool_jacobian_from(&poses);
            let expected = j.fixed_rows::<3>(0).transpose()
                * (poses.tool.rotation * Vec3::new(0.0, kfd * rate_y, 0.0));
            assert!(
                (diff - expected).amax() < TORQUE_TOL_NM,
                "update {k}: {diff:?} against {expected:?}"
            );
        }
    }
}
