//! Controllers: sensors in, joint torques out. No Rapier here.
//!
//! A controller sees what a real arm's controller sees: joint angles and
//! rates, the force/torque sensor's reading in tool axes, and the time, plus
//! the task's targets. It may use the nominal [`Arm`] model (kinematics,
//! gravity). It knows nothing of the wall.
//!
//! [`HybridController`] is the paper's hybrid position / posture / force /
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
//!   (`force_integral_limit_n`, `moment_integral_limit_n_m`).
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
//! it to task axes ([`schedule_s`]): `inverse_transpose` (default),
//! s = J^-T D u expressed in the tool frame (with u = q' the joint viscous
//! torque seen at the tool, N and N m; then x_e(inf) = 1/K,
//! docs/paper-config.md), or `literal`, component i of D J^T u driving task
//! axis i (the paper's `K_i = K (D J^T a)` read component-wise; no physical
//! basis, kept for the tuned configuration). `D` is the model's viscous
//! joint friction (diagonal).

pub mod alignment;
pub mod impedance;
pub mod posture;

use serde::{Deserialize, Serialize};

use crate::columns::ColumnGroup;
use crate::dynamics::gravity_torque_from;
use crate::ik::{self, IkMethod, IkOptions};
use crate::kinematics::{ChainPoses, tool_jacobian_from};
use crate::math::{Mat3, Pose, Vec3, Wrench, wrap_angle};
use crate::model::{Arm, JointVec};
use crate::params::{ParamError, check_nonneg, check_positive};
use crate::physics::pad::{PAD_LENGTH_M, PAD_WIDTH_M};
use crate::task::TaskTarget;

use impedance::{
    Impedance, ImpedanceParams, ImpedanceStats, ScheduleMap, ScheduleSource, TASK_AXES,
    TASK_AXIS_NAMES,
};
use posture::{AxisMask, free_angles, free_rotation, select, select_complement};

/// What the controller measures at one control instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensors {
    /// Joint angles (rad).
    pub q: JointVec<6>,
    /// Joint rates (rad/s).
    pub v: JointVec<6>,
    /// The F/T sensor reading: the wrench the pad exerts on the surface,
    /// force (N) and moment about the tool origin (N m), in tool axes.
    pub wrench_tool: Wrench,
}

/// Joint torques a controller commands (N m), before the effort-limit clip.
pub type JointTorques = JointVec<6>;

/// Diagnostics a controller reports at the end of a run (`summary.json`).
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerDiagnostics {
    /// Update and IK statistics (`controller`).
    pub stats: ControllerStats,
    /// Impedance statistics (`impedance`); a controller without an
    /// impedance reports mode `none`
    /// (`Impedance::new(ImpedanceParams::None, [false; 6], None).stats()`).
    pub impedance: ImpedanceStats,
}

/// A controller: one call per control period, typed inputs and outputs.
///
/// The simulation loop talks to controllers only through this trait; it
/// also asks each for the trace columns it contributes, which are recorded
/// at every traced step after the loop's own columns.
pub trait Controller: Send {
    /// Joint torques for the measured `sensors`, the chain poses of the
    /// measured joints (`forward_kinematics(model, sensors.q)`, e.g. the
    /// simulation's own link frames of the same state) and the `target`.
    fn step(
        &mut self,
        sensors: &Sensors,
        poses: &ChainPoses<6>,
        target: &TaskTarget,
    ) -> JointTorques;

    /// The trace columns this controller contributes (may be empty).
    fn trace_columns(&self) -> Vec<ColumnGroup>;

    /// Appends this controller's current values of [`Controller::trace_columns`].
    fn trace_values(&self, out: &mut Vec<f64>);

    /// Diagnostics so far.
    fn diagnostics(&self) -> ControllerDiagnostics;
}

/// Which controller to build, with its validated parameters: the
/// registration point of controllers.
#[derive(Debug, Clone, PartialEq)]
pub enum ControllerSpec {
    /// The paper's hybrid controller ([`HybridController`]).
    Hybrid {
        /// Its gains (`[controller]`).
        params: HybridParams,
        /// Its impedance (`[impedance]`).
        impedance: ImpedanceParams,
        /// Force- and moment-controlled axes.
        axes: HybridAxes,
        /// Mode `matched`: the dynamic twin's mean |K_i| per task axis, which
        /// `sim::build` measures before the run (None otherwise).
        matched_stiffness: Option<[f64; TASK_AXES]>,
        /// Start holding the wrench felt at the first update
        /// ([`HybridController::hold_start_wrench`]; `task.start = "pressed"`).
        hold_start_wrench: bool,
    },
}

/// Builds the controller `spec` names for `model`, compensating `gravity_w`
/// (m/s^2, world) where it does.
pub fn build(model: &Arm, spec: &ControllerSpec, gravity_w: Vec3) -> Box<dyn Controller> {
    match spec {
        ControllerSpec::Hybrid {
            params,
            impedance,
            axes,
            matched_stiffness,
            hold_start_wrench,
        } => {
            let mut c = HybridController::new(
                model,
                params.clone(),
                impedance.clone(),
                *axes,
                gravity_w,
                *matched_stiffness,
            );
            c.hold_start_wrench = *hold_start_wrench;
            Box::new(c)
        }
    }
}

/// Gains of the hybrid controller: the scenario's `[controller]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HybridParams {
    /// Joint PID proportional gains (N m/rad).
    pub kp: [f64; 6],
    /// Joint PID integral gains (N m/(rad s)).
    pub ki: [f64; 6],
    /// Joint PID derivative gains (N m s/rad).
    pub kd: [f64; 6],
    /// Force proportional gain Kfp (N per N).
    pub force_kp: f64,
    /// Force integral gain Kfi (N per N s).
    pub force_ki: f64,
    /// Force derivative gain Kfd (s, N per N/s): `Kfd d(f_err)/dt` along the
    /// force axes (tool axes), the derivative low-passed at
    /// `force_rate_filter_hz`. With the contact's stiffness k it is a damping
    /// `Kfd k` relative to the surface, which the force integral needs on a
    /// soft, lightly damped contact (an edge). 0 (default) turns it off.
    pub force_kd_s: f64,
    /// Cut-off (Hz) of the first-order low-pass on the force error's
    /// derivative (`force_kd_s`).
    pub force_rate_filter_hz: f64,
    /// Moment proportional gain Kmp (N m per N m).
    pub moment_kp: f64,
    /// Moment integral gain Kmi (N m per N m s).
    pub moment_ki: f64,
    /// Moment admittance A_i per tool rotation axis (rad/s per N m): while
    /// the sensor feels contact, the moment error drives a rotation-rate
    /// reference `w_cmd,i = A_i m_err,i` about each moment-controlled axis,
    /// clamped to `moment_rate_limit_rad_s`, which the joint damping tracks
    /// (the posture's free axes have no stiffness). Moment control through
    /// the posture target, like the force through x_e; 0 turns it off.
    /// Rule (docs/paper-config.md, "Tilted walls"): `A_i = w_max / (F a_i)`,
    /// the edge moment of the reference force F on the pad's half-extent a_i
    /// commands the rate bound.
    pub moment_admittance_rad_per_n_m_s: [f64; 3],
    /// Bound on each component of the moment admittance's rate (rad/s).
    pub moment_rate_limit_rad_s: f64,
    /// Alignment gain k (1/s): per moment axis, the admittance's rate bound
    /// becomes `clamp(k |e_i|, moment_rate_floor_rad_s, moment_rate_limit_rad_s)`,
    /// with `e_i` the misalignment between the pad's normal and the contact
    /// force ([`alignment::misalignment`]). The turn then slows as the pad
    /// nears flush and its far edge lands at the floor's rate, not the
    /// limit's. 0 (default) turns it off.
    pub moment_rate_alignment_gain_per_s: f64,
    /// The rate bound's floor (rad/s) with `moment_rate_alignment_gain_per_s`:
    /// the rate at which a turn still finishes when the felt misalignment is
    /// about 0.
    pub moment_rate_floor_rad_s: f64,
    /// Cut-off (Hz) of the first-order low-pass through which the moment
    /// admittance's rate reference passes: the admittance's inertia, which
    /// keeps its loop gain below the pad's contact modes.
    pub moment_rate_filter_hz: f64,
    /// Gate the moment admittance by the contact's centre of pressure
    /// (`moment_admittance_cop_fraction`). Off (default): the admittance and
    /// the moment PI act together, ungated.
    pub moment_admittance_cop_gate: bool,
    /// The centre-of-pressure weight's `[f0, f1]` (fractions of the pad's
    /// half-extent, 0 <= f0 < f1 <= 1), used with `moment_admittance_cop_gate`
    /// and with `moment_rate_alignment_gain_per_s` (whose bound it blends in:
    /// `w_max - w (w_max - b)`, b the aligned bound).
    /// From the sensor's reading (tool axes, moments about the tool origin at
    /// the pad face's centre, tool y the pad normal) the centre of pressure is
    /// `cop_z = -Mx / Fy` (m, the lever of the moment about tool x) and
    /// `cop_x = Mz / Fy` (m, about tool z); the half-extents are
    /// `a_x = PAD_LENGTH_M / 2` (6 cm, across tool x) and
    /// `a_z = PAD_WIDTH_M / 2` (2 cm, across tool z). Per moment axis the
    /// weight [`cop_weight`] is `w = clamp((|cop| / a - f0) / (f1 - f0), 0, 1)`,
    /// 0 while `Fy <= contact_force_threshold_n`: 1 on an edge contact, 0 on
    /// a flush one. The admittance's rate is `LPF(w clamp(A m_err, +-w_max))`
    /// (weighted before the filter, so that the filter's state is never a
    /// rate the gate has switched off: weighted after it, an overshoot past
    /// flush met the far edge with the old rate still turning into the wall),
    /// the moment PI's proportional term is scaled by `1 - w` and its
    /// integral held while `w > 0`; with `w = 0` the law is the moment PI alone.
    pub moment_admittance_cop_fraction: [f64; 2],
    /// Anti-windup: bound on each component of the force integral's
    /// contribution `Kfi int(f_err)` (N). A project addition: without it
    /// the integral winds up whenever contact is lost.
    pub force_integral_limit_n: f64,
    /// Anti-windup: bound on each component of `Kmi int(m_err)` (N m).
    pub moment_integral_limit_n_m: f64,
    /// Force (N) along the force axes above which the sensor counts as
    /// touching. Below it (a gap, or contact lost) the approach is guarded:
    /// the force axes are damped like the others and the force integral is
    /// held. A project addition: without it the free force axis runs away.
    pub contact_force_threshold_n: f64,
    /// Add the nominal gravity torque g(q) (a project addition).
    pub gravity_compensation: bool,
    /// Cut-off of the joint-acceleration estimate's low-pass filter (Hz).
    pub accel_filter_hz: f64,
    /// IK method for the virtual target.
    pub ik_method: IkMethod,
    /// Control period (s; default 1e-4, every physics step); a whole
    /// multiple of the physics step, torques held in between (zero-order hold).
    pub control_dt_s: f64,
}

impl Default for HybridParams {
    fn default() -> Self {
        Self {
            kp: [6000.0, 6000.0, 4000.0, 600.0, 600.0, 400.0],
            ki: [2.25e5, 2.25e5, 1.5e5, 2.25e4, 2.25e4, 1.5e4],
            kd: [180.0, 120.0, 80.0, 12.0, 12.0, 9.0],
            force_kp: 16.0,
            force_ki: 50000.0,
            force_kd_s: 0.0,
            force_rate_filter_hz: 300.0,
            moment_kp: 160.0,
            moment_ki: 4000.0,
            moment_admittance_rad_per_n_m_s: [0.0; 3],
            moment_rate_limit_rad_s: 0.0,
            moment_rate_alignment_gain_per_s: 0.0,
            moment_rate_floor_rad_s: 0.0,
            moment_rate_filter_hz: 10.0,
            moment_admittance_cop_gate: false,
            moment_admittance_cop_fraction: [0.5, 0.8],
            force_integral_limit_n: 300.0,
            moment_integral_limit_n_m: 10.0,
            contact_force_threshold_n: 0.05,
            gravity_compensation: true,
            accel_filter_hz: 100.0,
            ik_method: IkMethod::Search,
            control_dt_s: 1e-4,
        }
    }
}

impl HybridParams {
    /// Checks every gain is finite and non-negative and the filter cut-off
    /// and control period positive. Keys are dotted scenario keys.
    pub fn validate(&self) -> Result<(), ParamError> {
        for (name, gains) in [("kp", &self.kp), ("ki", &self.ki), ("kd", &self.kd)] {
            for (i, &g) in gains.iter().enumerate() {
                check_nonneg(&format!("controller.{name}[{i}]"), g)?;
            }
        }
        for (i, &a) in self.moment_admittance_rad_per_n_m_s.iter().enumerate() {
            check_nonneg(
                &format!("controller.moment_admittance_rad_per_n_m_s[{i}]"),
                a,
            )?;
        }
        for (name, g) in [
            ("force_kp", self.force_kp),
            ("force_ki", self.force_ki),
            ("force_kd_s", self.force_kd_s),
            ("moment_kp", self.moment_kp),
            ("moment_ki", self.moment_ki),
            ("force_integral_limit_n", self.force_integral_limit_n),
            ("moment_integral_limit_n_m", self.moment_integral_limit_n_m),
            ("contact_force_threshold_n", self.contact_force_threshold_n),
            ("moment_rate_limit_rad_s", self.moment_rate_limit_rad_s),
            (
                "moment_rate_alignment_gain_per_s",
                self.moment_rate_alignment_gain_per_s,
            ),
            ("moment_rate_floor_rad_s", self.moment_rate_floor_rad_s),
        ] {
            check_nonneg(&format!("controller.{name}"), g)?;
        }
        let [f0, f1] = self.moment_admittance_cop_fraction;
        if !(f0.is_finite() && f1.is_finite() && 0.0 <= f0 && f0 < f1 && f1 <= 1.0) {
            return Err(ParamError::new(
                "controller.moment_admittance_cop_fraction",
                format!("[{f0}, {f1}]"),
                "[f0, f1] with 0 <= f0 < f1 <= 1",
            ));
        }
        for (name, v) in [
            ("accel_filter_hz", self.accel_filter_hz),
            ("moment_rate_filter_hz", self.moment_rate_filter_hz),
            ("force_rate_filter_hz", self.force_rate_filter_hz),
            ("control_dt_s", self.control_dt_s),
        ] {
            check_positive(&format!("controller.{name}"), v)?;
        }
        Ok(())
    }
}

/// Which task axes are force- and moment-controlled (tool axes x, y, z).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HybridAxes {
    /// Diagonal of S_f: force-controlled translation axes.
    pub force: AxisMask,
    /// Diagonal of S_m: moment-controlled rotation axes.
    pub moment: AxisMask,
}

/// Diagnostics of a controller run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerStats {
    /// Control updates made.
    pub updates: u64,
    /// Updates where IK of the virtual target failed (the last q_hat was held).
    pub ik_failures: u64,
    /// Mean IK iterations per update.
    pub ik_mean_iterations: f64,
    /// Largest IK iteration count.
    pub ik_max_iterations: usize,
}

/// The paper's hybrid controller (see the module docs for the law).
#[derive(Debug, Clone)]
pub struct HybridController {
    model: Arm,
    params: HybridParams,
    axes: HybridAxes,
    ik_options: IkOptions,
    gravity_w: Vec3,
    dt: f64,
    impedance: Impedance,
    /// At the first update, preload the joint integral with the torque that
    /// holds the wrench felt then (a pressed start at rest): with e = 0 and
    /// q' = 0 the first command is then the static balance
    /// `g(q) + J^T [R F; R M]`, so the controller starts in equilibrium
    /// (bumpless transfer). About the moment-controlled axes M is the
    /// reference moment, not the felt one: an edge-first start on a tilted
    /// wall is out of balance by the edge moment, which moment control
    /// turns flush. Joints with ki = 0 get no preload.
    pub hold_start_wrench: bool,
    // State.
    q_hat: Option<JointVec<6>>,
    joint_integral: JointVec<6>,
    force_integral: Vec3,
    moment_integral: Vec3,
    /// The moment admittance's filtered rate reference (rad/s, tool axes).
    moment_rate: Vec3,
    /// The force error at the last update (N, tool axes; None before the first).
    prev_f_err: Option<Vec3>,
    /// The force error's low-passed derivative (N/s, tool axes).
    force_rate: Vec3,
    prev_v: Option<JointVec<6>>,
    accel: JointVec<6>,
    // Diagnostics.
    updates: u64,
    ik_failures: u64,
    ik_iterations: u64,
    ik_max_iterations: usize,
}

impl HybridController {
    /// A controller at rest, updated every `params.control_dt_s`.
    /// `gravity_w` is the gravity it compensates (m/s^2, world);
    /// `matched_stiffness` is the constant K_i of mode `matched` (see
    /// [`Impedance::new`]). Parameters must have passed their `validate`.
    pub fn new(
        model: &Arm,
        params: HybridParams,
        impedance: ImpedanceParams,
        axes: HybridAxes,
        gravity_w: Vec3,
        matched_stiffness: Option<[f64; TASK_AXES]>,
    ) -> Self {
        let control_dt = params.control_dt_s;
        let active = std::array::from_fn(|i| {
            if i < 3 {
                axes.force[i]
            } else {
                axes.moment[i - 3]
            }
        });
        Self {
            model: model.clone(),
            params,
            axes,
            ik_options: IkOptions::default(),
            gravity_w,
            dt: control_dt,
            impedance: Impedance::new(impedance, active, matched_stiffness),
            hold_start_wrench: false,
            q_hat: None,
            joint_integral: JointVec::zeros(),
            force_integral: Vec3::zeros(),
            moment_integral: Vec3::zeros(),
            moment_rate: Vec3::zeros(),
            prev_f_err: None,
            force_rate: Vec3::zeros(),
            prev_v: None,
            accel: JointVec::zeros(),
            updates: 0,
            ik_failures: 0,
            ik_iterations: 0,
            ik_max_iterations: 0,
        }
    }

    /// Low-passed backward-difference estimate of the joint accelerations (rad/s^2).
    fn estimate_acceleration(&mut self, v: &JointVec<6>) {
        if let Some(prev) = self.prev_v {
            let raw = (v - prev) / self.dt;
            self.accel += (raw - self.accel) * lowpass_alpha(self.params.accel_filter_hz, self.dt);
        }
        self.prev_v = Some(*v);
    }
}

/// The dynamic impedance's schedule variable s per task axis, from the joint
/// quantity `u` (rates or accelerations), the tool Jacobian `jacobian`
/// (world axes, linear rows first) and the tool posture `r`:
/// - [`ScheduleMap::InverseTranspose`]: the wrench w = J^-T D u (world),
///   expressed in tool axes, (R^T w_lin, R^T w_ang); with u = q' it is the
///   joint viscous torque seen at the tool (N, N m). Zero if J is singular.
/// - [`ScheduleMap::Literal`]: s_i = D_i (J^T u)_i, the paper's `D J^T a`
///   read component-wise.
pub fn schedule_s(
    model: &Arm,
    jacobian: &crate::kinematics::Jacobian<6>,
    r: &Mat3,
    u: &JointVec<6>,
    map: ScheduleMap,
) -> [f64; TASK_AXES] {
    let d = JointVec::<6>::from_fn(|i, _| model.joints[i].damping);
    match map {
        ScheduleMap::Literal => {
            let jt_u = jacobian.tr_mul(u);
            std::array::from_fn(|i| d[i] * jt_u[i])
        }
        ScheduleMap::InverseTranspose => {
            let tau = d.component_mul(u);
            let w = jacobian
                .transpose()
                .lu()
                .solve(&tau)
                .unwrap_or_else(nalgebra::Vector6::zeros);
            let lin = r.transpose() * Vec3::new(w[0], w[1], w[2]);
            let ang = r.transpose() * Vec3::new(w[3], w[4], w[5]);
            [lin.x, lin.y, lin.z, ang.x, ang.y, ang.z]
        }
    }
}

/// The pad's half-extent (m) across each tool rotation axis: the lever an
/// edge contact's moment about that axis has. About x the pad's length
/// (tool z), about z its width (tool x); about the normal y none (0).
const PAD_HALF_EXTENT_M: [f64; 3] = [PAD_LENGTH_M / 2.0, 0.0, PAD_WIDTH_M / 2.0];

/// The centre of pressure's lever (m) per tool rotation axis from the
/// sensor's `wrench` (tool axes, moment about the tool origin at the pad
/// face's centre, tool y the pad normal): for normal point forces f_k at
/// (x_k, 0, z_k), `Mx = -sum z_k f_k` and `Mz = sum x_k f_k`, so about x it
/// is `cop_z = -Mx / Fy` and about z `cop_x = Mz / Fy`; about y 0.
/// Only meaningful while `Fy > 0` (the caller checks).
pub fn cop_lever(wrench: &Wrench) -> Vec3 {
    let fy = wrench.force.y;
    Vec3::new(-wrench.moment.x / fy, 0.0, wrench.moment.z / fy)
}

/// The admittance's weight per tool rotation axis, in [0, 1], from the
/// sensor's `wrench`, the gate `[f0, f1]`
/// (`controller.moment_admittance_cop_fraction`) and the contact threshold
/// `threshold_n` (N): `w_i = clamp((|cop_i| / a_i - f0) / (f1 - f0), 0, 1)`
/// with `cop` from [`cop_lever`] and `a_i` the pad's half-extent across
/// axis i; 0 about the normal y and while `Fy <= threshold_n`.
pub fn cop_weight(wrench: &Wrench, [f0, f1]: [f64; 2], threshold_n: f64) -> Vec3 {
    if wrench.force.y <= threshold_n {
        return Vec3::zeros();
    }
    let cop = cop_lever(wrench);
    Vec3::from_fn(|i, _| {
        let a = PAD_HALF_EXTENT_M[i];
        if a > 0.0 {
            ((cop[i].abs() / a - f0) / (f1 - f0)).clamp(0.0, 1.0)
        } else {
            0.0
        }
    })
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

/// Splits a 6-vector of task axes into its linear and angular parts.
fn split(v: &[f64; TASK_AXES]) -> (Vec3, Vec3) {
    (Vec3::new(v[0], v[1], v[2]), Vec3::new(v[3], v[4], v[5]))
}

impl Controller for HybridController {
    fn step(
        &mut self,
        sensors: &Sensors,
        poses: &ChainPoses<6>,
        target: &TaskTarget,
    ) -> JointTorques {
        self.updates += 1;
        let q = &sensors.q;
        let jacobian = tool_jacobian_from(poses);
        let (p, r) = (poses.tool.translation, poses.tool.rotation);
        if self.hold_start_wrench && self.updates == 1 {
            // The felt force, and the felt moment except about the moment
            // axes, where the reference moment is held: an edge-first start
            // is not held edge-first, moment control turns it flush.
            let w = &sensors.wrench_tool;
            let moment = select_complement(&self.axes.moment, &w.moment)
                + select(&self.axes.moment, &target.moment_tool);
            let hold = jacobian.fixed_rows::<3>(0).transpose() * (r * w.force)
                + jacobian.fixed_rows::<3>(3).transpose() * (r * moment);
            self.joint_integral = JointVec::<6>::from_fn(|i, _| {
                let ki = self.params.ki[i];
                if ki > 0.0 { hold[i] / ki } else { 0.0 }
            });
        }
        let r_ref: Mat3 = target.pose.rotation;

        // Force and moment errors (tool axes), Section 3.3.
        let f_err = select(
            &self.axes.force,
            &(target.force_tool - sensors.wrench_tool.force),
        );
        let m_err = select(
            &self.axes.moment,
            &(target.moment_tool - sensors.wrench_tool.moment),
        );

        // Impedance displacement on the force- and moment-controlled axes.
        self.estimate_acceleration(&sensors.v);
        let s_raw: [f64; TASK_AXES] = match self.impedance.schedule() {
            Some((source, map)) => {
                let u = match source {
                    ScheduleSource::Velocity => sensors.v,
                    ScheduleSource::Acceleration => self.accel,
                };
                schedule_s(&self.model, &jacobian, &r, &u, map)
            }
            None => [0.0; TASK_AXES],
        };
        // Until the sensor feels the surface, the force axes are damped like
        // the others and the force integral is held: a guarded approach.
        let touching = select(&self.axes.force, &sensors.wrench_tool.force).norm()
            > self.params.contact_force_threshold_n;
        let err6 = [f_err.x, f_err.y, f_err.z, m_err.x, m_err.y, m_err.z];
        let (x_lin, x_rot) = split(&self.impedance.update(&err6, &s_raw, self.dt));

        // Virtual target (Section 3.2): free axes follow the measurement.
        // Every switch acts in the compliance frame, the measured tool frame
        // (y = pad normal): the position error is expressed there before
        // S_p = I - S_f selects it, and x_e acts along its force axes.
        let e_p = target.pose.translation - p;
        let p_hat = p
            + r * select_complement(&self.axes.force, &(r.transpose() * e_p))
            + r * select(&self.axes.force, &x_lin);
        // Without contact the moment axes are guarded like the force axes:
        // they hold the reference posture instead of following the
        // measurement (nothing else would stop a free rotation).
        let r_hat = if touching {
            let free = free_angles(&(r_ref.transpose() * r), &self.axes.moment);
            r_ref
                * free_rotation(
                    &(free + select(&self.axes.moment, &x_rot)),
                    &self.axes.moment,
                )
        } else {
            r_ref
        };
        let seed = self.q_hat.unwrap_or(*q);
        let q_hat = match ik::solve(
            &self.model,
            &Pose::new(r_hat, p_hat),
            &seed,
            self.params.ik_method,
            &self.ik_options,
        ) {
            Ok(sol) => {
                self.ik_iterations += sol.iterations as u64;
                self.ik_max_iterations = self.ik_max_iterations.max(sol.iterations);
                sol.q
            }
            Err(_) => {
                self.ik_failures += 1;
                seed
            }
        };
        self.q_hat = Some(q_hat);

        // Joint PID on the virtual target (Section 3.1).
        let e = JointVec::<6>::from_fn(|i, _| wrap_angle(q_hat[i] - q[i]));
        // Derivative on the measured rates, with the reference's twist fed
        // forward and the motion along the force axes left free:
        // e' = J^-1 [R S_p R^T p_ref' + R S_f R^T v_T; R (S_o R^T w_ref + w_m)] - q',
        // v_T = J_v q'.
        let p_ref_dot = target.velocity_w;
        let v_tool = jacobian.fixed_rows::<3>(0) * sensors.v;
        let v_force = if touching {
            r * select(&self.axes.force, &(r.transpose() * v_tool))
        } else {
            Vec3::zeros()
        };
        let v_free =
            r * select_complement(&self.axes.force, &(r.transpose() * p_ref_dot)) + v_force;
        // The centre-of-pressure weight per moment axis: how much of an edge
        // contact the reading is (1) rather than a flush one (0); 0 without
        // contact. It gates the admittance (`moment_admittance_cop_gate`)
        // and the alignment bound.
        let edge = cop_weight(
            &sensors.wrench_tool,
            self.params.moment_admittance_cop_fraction,
            self.params.contact_force_threshold_n,
        );
        // The admittance's rate bound per moment axis: the limit, or with
        // the alignment gain on an edge, slowed as the felt force turns onto
        // the pad's normal (alignment.rs). The weight is 0 unless Fy exceeds
        // the contact threshold, so the centre of pressure is finite here.
        let limit = self.params.moment_rate_limit_rad_s;
        let gain = self.params.moment_rate_alignment_gain_per_s;
        let limits = if gain > 0.0 && edge.iter().any(|&w| w > 0.0) {
            let w = &sensors.wrench_tool;
            let omega_tool = r.transpose() * (jacobian.fixed_rows::<3>(3) * sensors.v);
            let slip =
                alignment::pressure_centre_velocity(w, &(r.transpose() * v_tool), &omega_tool);
            let e = alignment::misalignment(&w.force, &slip, self.params.contact_force_threshold_n);
            Vec3::from_fn(|i, _| {
                if edge[i] > 0.0 {
                    let aligned = alignment::rate_bound(
                        e[i],
                        gain,
                        self.params.moment_rate_floor_rad_s,
                        limit,
                    );
                    limit - edge[i] * (limit - aligned)
                } else {
                    limit
                }
            })
        } else {
            Vec3::repeat(limit)
        };
        // The admittance is at its rate bound on some axis: an edge contact.
        let turning = (0..3).any(|i| {
            let a = self.params.moment_admittance_rad_per_n_m_s[i];
            a > 0.0 && (a * m_err[i]).abs() >= limits[i]
        });
        // With the gate the admittance acts only on an edge and the moment PI
        // only on a flush contact; without it the admittance is all on and
        // the PI unscaled.
        let gate = self.params.moment_admittance_cop_gate.then_some(edge);
        // Moment admittance: while touching, the moment error sets the
        // rotation-rate reference about the moment axes (tool axes), bounded.
        self.moment_rate = if touching {
            let raw = Vec3::from_fn(|i, _| {
                let bounded = (self.params.moment_admittance_rad_per_n_m_s[i] * m_err[i])
                    .clamp(-limits[i], limits[i]);
                match gate {
                    Some(w) => w[i] * bounded,
                    None => bounded,
                }
            });
            self.moment_rate
                + (raw - self.moment_rate)
                    * lowpass_alpha(self.params.moment_rate_filter_hz, self.dt)
        } else {
            Vec3::zeros()
        };
        // The reference's rotation rate on the posture-controlled axes, the
        // admittance's on the moment axes (tool axes).
        let w_ref_posture = select_complement(
            &self.axes.moment,
            &(r.transpose() * target.angular_velocity_w),
        );
        let w_cmd = r * (w_ref_posture + self.moment_rate);
        let twist = nalgebra::Vector6::new(v_free.x, v_free.y, v_free.z, w_cmd.x, w_cmd.y, w_cmd.z);
        let e_dot = jacobian.lu().solve(&twist).unwrap_or_else(JointVec::zeros) - sensors.v;
        self.joint_integral += e * self.dt;
        let pid = |i: usize| {
            self.params.kp[i] * e[i]
                + self.params.ki[i] * self.joint_integral[i]
                + self.params.kd[i] * e_dot[i]
        };
        let tau_po = JointVec::<6>::from_fn(|i, _| pid(i));

        // Force and moment PI through J^T (Section 3.3).
        let f_integrated = if touching { f_err } else { Vec3::zeros() };
        self.force_integral = clamp_integral(
            self.force_integral + f_integrated * self.dt,
            self.params.force_ki,
            self.params.force_integral_limit_n,
        );
        // Without contact no moment can be felt: the moment loop is off and
        // its integral held, or the free rotations run away (an unflush
        // start on a tilted wall bounces off the edge).
        // Nor while the moment admittance turns the pad at its rate bound (an
        // edge-first contact): the moment PI is for the flush contact, and
        // integrating the edge moment would wind it up (conditional
        // integration).
        // With the gate, per axis: held while the admittance has any weight.
        let m_integrated = match gate {
            Some(w) if touching => Vec3::from_fn(|i, _| if w[i] > 0.0 { 0.0 } else { m_err[i] }),
            None if touching && !turning => m_err,
            _ => Vec3::zeros(),
        };
        self.moment_integral = clamp_integral(
            self.moment_integral + m_integrated * self.dt,
            self.params.moment_ki,
            self.params.moment_integral_limit_n_m,
        );
        // The force error's derivative, low-passed; held at 0 without contact.
        if touching {
            let raw = self
                .prev_f_err
                .map_or(Vec3::zeros(), |prev| (f_err - prev) / self.dt);
            self.force_rate +=
                (raw - self.force_rate) * lowpass_alpha(self.params.force_rate_filter_hz, self.dt);
        } else {
            self.force_rate = Vec3::zeros();
        }
        self.prev_f_err = Some(f_err);
        let f_cmd_w = r
            * (f_err * self.params.force_kp
                + self.force_integral * self.params.force_ki
                + self.force_rate * self.params.force_kd_s);
        let m_cmd_w = if touching {
            let m_p = match gate {
                Some(w) => m_err.component_mul(&w.map(|w| 1.0 - w)),
                None => m_err,
            };
            r * (m_p * self.params.moment_kp + self.moment_integral * self.params.moment_ki)
        } else {
            Vec3::zeros()
        };
        let j_v = jacobian.fixed_rows::<3>(0);
        let j_w = jacobian.fixed_rows::<3>(3);
        let tau_fm = j_v.transpose() * f_cmd_w + j_w.transpose() * m_cmd_w;

        let tau_g = if self.params.gravity_compensation {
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
        let (stiffness, damping, inertia) = self.impedance.coefficients();
        out.extend(stiffness);
        out.extend(damping);
        out.extend(inertia);
    }

    fn diagnostics(&self) -> ControllerDiagnostics {
        ControllerDiagnostics {
            stats: ControllerStats {
                updates: self.updates,
                ik_failures: self.ik_failures,
                ik_mean_iterations: self.ik_iterations as f64 / self.updates.max(1) as f64,
                ik_max_iterations: self.ik_max_iterations,
            },
            impedance: self.impedance.stats(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::forward_kinematics;
    use crate::math::Mat3;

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

    /// Normal point forces `fy_k` (N, pad on surface, tool +y) at pad points
    /// `(x_k, 0, z_k)`: their wrench about the tool origin by `r x f`.
    fn point_forces(points: &[(f64, f64, f64)]) -> Wrench {
        let mut w = Wrench {
            force: Vec3::zeros(),
            moment: Vec3::zeros(),
        };
        for &(x, z, fy) in points {
            let f = Vec3::new(0.0, fy, 0.0);
            w.force += f;
            w.moment += Vec3::new(x, 0.0, z).cross(&f);
        }
        w
    }

    /// Agreement of a lever or weight with its hand value (m, or 1).
    const COP_TOL: f64 = 1e-12;

    /// Two rows of normal forces: the centre of pressure is their
    /// force-weighted mean position, (x, z) = (sum f x, sum f z) / sum f;
    /// `cop_lever` reports z about tool x and x about tool z.
    #[test]
    fn the_centre_of_pressure_is_the_force_weighted_mean_of_the_points() {
        let w = point_forces(&[(0.02, -0.06, 6.0), (-0.01, 0.04, 2.0)]);
        let (x, z) = (
            (6.0 * 0.02 - 2.0 * 0.01) / 8.0,
            (-6.0 * 0.06 + 2.0 * 0.04) / 8.0,
        );
        let cop = cop_lever(&w);
        assert!((cop.x - z).abs() < COP_TOL, "{cop:?}: z {z}");
        assert!((cop.z - x).abs() < COP_TOL, "{cop:?}: x {x}");
        assert_eq!(cop.y, 0.0);
    }

    /// The weight against its hand formula: the pad's half-extents are 6 cm
    /// across tool x and 2 cm across tool z.
    #[test]
    fn the_gate_weight_rises_linearly_from_f0_to_f1_of_the_half_extent() {
        let gate = [0.5, 0.8];
        let threshold = 0.05;
        // About x: |cop_z| = 4.5 cm = 0.75 a -> (0.75 - 0.5) / 0.3; about z:
        // |cop_x| = 0.8 cm = 0.4 a -> 0.
        let w = cop_weight(&point_forces(&[(-0.008, 0.045, 10.0)]), gate, threshold);
        assert!((w.x - 0.25 / 0.3).abs() < COP_TOL, "{w:?}");
        assert_eq!((w.y, w.z), (0.0, 0.0));
        // An edge corner: both at 1.
        let w = cop_weight(&point_forces(&[(0.02, -0.06, 10.0)]), gate, threshold);
        assert_eq!(w, Vec3::new(1.0, 0.0, 1.0));
        // Below the contact threshold: none.
        let w = cop_weight(&point_forces(&[(0.02, -0.06, 0.04)]), gate, threshold);
        assert_eq!(w, Vec3::zeros());
    }

    #[test]
    fn the_gate_fractions_are_validated_by_name() {
        for bad in [[0.8, 0.5], [-0.1, 0.5], [0.5, 1.5], [0.5, f64::NAN]] {
            let p = HybridParams {
                moment_admittance_cop_fraction: bad,
                ..HybridParams::default()
            };
            assert_eq!(
                p.validate().unwrap_err().key,
                "controller.moment_admittance_cop_fraction",
                "{bad:?}"
            );
        }
    }

    /// A flush contact (the centre of pressure within f0 a): the gated
    /// controller, admittance and all, commands exactly the torques of the
    /// ungated moment PI without an admittance.
    #[test]
    fn on_a_flush_contact_the_gated_law_is_the_moment_pi() {
        let arm = arm();
        let pi = HybridParams::default();
        let gated = HybridParams {
            moment_admittance_rad_per_n_m_s: [5.333, 0.0, 16.0],
            moment_rate_limit_rad_s: 1.6,
            moment_admittance_cop_gate: true,
            moment_admittance_cop_fraction: [0.1, 0.3],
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
        let gated = HybridParams {
            moment_admittance_cop_gate: true,
            ..HybridParams::default()
        };
        let none = HybridParams {
            moment_kp: 0.0,
            moment_ki: 0.0,
            ..HybridParams::default()
        };
        let edge = point_forces(&[(0.02, -0.06, 9.0)]);
        for (k, (a, b)) in two_updates(&arm, gated, none, edge).iter().enumerate() {
            assert_eq!(a, b, "update {k}");
        }
    }

    #[test]
    fn force_derivative_keys_are_validated_by_name() {
        let mut p = HybridParams {
            force_kd_s: -1.0,
            ..HybridParams::default()
        };
        assert_eq!(p.validate().unwrap_err().key, "controller.force_kd_s");
        p.force_kd_s = 0.04;
        p.force_rate_filter_hz = 0.0;
        assert_eq!(
            p.validate().unwrap_err().key,
            "controller.force_rate_filter_hz"
        );
        p.force_rate_filter_hz = 300.0;
        assert!(p.validate().is_ok());
    }

    #[test]
    fn alignment_keys_are_validated_by_name() {
        for (key, params) in [
            (
                "controller.moment_rate_alignment_gain_per_s",
                HybridParams {
                    moment_rate_alignment_gain_per_s: -8.0,
                    ..HybridParams::default()
                },
            ),
            (
                "controller.moment_rate_floor_rad_s",
                HybridParams {
                    moment_rate_floor_rad_s: f64::NAN,
                    ..HybridParams::default()
                },
            ),
        ] {
            assert_eq!(params.validate().unwrap_err().key, key);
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
