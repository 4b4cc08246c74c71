//! Controllers: sensors in, joint torques out. No Rapier here.
//!
//! A controller sees what a real arm's controller sees: joint angles and
//! rates, the force/torque sensor's reading in tool axes, and the time, plus
//! the task's targets. It may use the nominal [`Arm`] model (kinematics,
//! gravity). It knows nothing of the wall.
//!
//! This module is the seam: the [`Controller`] trait, what it measures
//! ([`Sensors`]) and reports ([`ControllerDiagnostics`]), and the one place
//! a controller is registered ([`ControllerSpec`], [`build`]). The paper's
//! hybrid controller is [`hybrid`] (its law in typed stages);
//! [`impedance`] is the impedance filter and its `[impedance]` table, and
//! [`posture`] the switch matrices and the posture decomposition, which
//! the scenario reads too.

pub mod hybrid;
pub mod impedance;
pub mod posture;

pub use hybrid::{HybridAxes, HybridController, HybridParams};

use serde::{Deserialize, Serialize};

use crate::columns::ColumnGroup;
use crate::kinematics::ChainPoses;
use crate::math::{Vec3, Wrench};
use crate::model::{Arm, JointVec};
use crate::task::TaskTarget;

use impedance::{ImpedanceParams, ImpedanceStats, TASK_AXES};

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
        /// ([`HybridController::with_start_hold`]; `task.start = "pressed"`).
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
        } => Box::new(
            HybridController::new(
                model,
                params.clone(),
                impedance.clone(),
                *axes,
                gravity_w,
                *matched_stiffness,
            )
            .with_start_hold(*hold_start_wrench),
        ),
    }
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
