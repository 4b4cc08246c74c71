//! The run: sense -> control -> actuate -> integrate, with the recorder.
//!
//! Each physics step: the physics reports the contact at the current state
//! (the true wrench); at control instants the controller reads the sensors
//! (joints and the F/T sensor's modelled reading) and computes torques,
//! held until the next control instant (zero-order hold); the recorder logs
//! the state, references, wrench and impedance; then the physics integrates
//! one step with those torques. Physics never calls control and control
//! never touches Rapier.

pub mod metrics;

use std::time::Instant;

use serde::Serialize;

use crate::control::impedance::{ImpedanceStats, TASK_AXIS_NAMES};
use crate::control::{ControllerStats, HybridController, Sensors};
use crate::kinematics::{manipulability, tool_jacobian_from};
use crate::math::{Vec3, log_so3};
use crate::model::JointVec;
use crate::physics::surface::{Surface, Wall};
use crate::physics::{ArmSim, PhysicsError};
use crate::scenario::Scenario;

use metrics::{CHANNEL_UNITS, CHANNELS, ChannelMetrics, ChannelRecorder};

/// Why a run stopped early.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The physics failed (non-finite state, quarantine, deep penetration).
    #[error(transparent)]
    Physics(#[from] PhysicsError),
}

/// Column names of `trace.csv`, in order.
pub fn trace_columns() -> Vec<String> {
    let mut c = vec!["t".to_string()];
    for prefix in ["q", "qd", "tau"] {
        c.extend((1..=6).map(|i| format!("{prefix}{i}")));
    }
    let pose = ["x", "y", "z", "roll", "pitch", "yaw"];
    let wrench = ["Fx", "Fy", "Fz", "Mx", "My", "Mz"];
    for names in [pose, wrench] {
        c.extend(names.iter().map(|n| n.to_string()));
        c.extend(names.iter().map(|n| format!("{n}_ref")));
    }
    c.push("n_contact".into());
    for prefix in ["K", "C", "M"] {
        c.extend(TASK_AXIS_NAMES.iter().map(|a| format!("{prefix}_{a}")));
    }
    c
}

/// Number of columns of `trace.csv`.
pub const TRACE_COLUMNS: usize = 62;

/// The recorded trace: one row of [`TRACE_COLUMNS`] values per kept step.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trace {
    /// Row-major values.
    pub values: Vec<f64>,
}

impl Trace {
    /// The rows.
    pub fn rows(&self) -> impl Iterator<Item = &[f64]> {
        self.values.chunks_exact(TRACE_COLUMNS)
    }

    /// One column by name, if it exists.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let idx = trace_columns().iter().position(|c| c == name)?;
        Some(self.rows().map(|r| r[idx]).collect())
    }
}

/// What a run reports besides its trace (`summary.json` without the
/// provenance keys the CLI adds).
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    /// Physics steps.
    pub steps: u64,
    /// Physics step (s).
    pub dt: f64,
    /// Control period (s).
    pub control_dt: f64,
    /// Simulated time (s).
    pub sim_time_s: f64,
    /// Wall-clock time of the simulation loop alone (s).
    pub wall_time_s: f64,
    /// Time of first contact (s), if any.
    pub first_contact_s: Option<f64>,
    /// Fraction of physics steps after first contact with no point in
    /// contact; null when the pad never touched a surface.
    pub contact_loss_fraction: Option<f64>,
    /// Fraction of physics steps whose commanded torque was clipped to the effort limits.
    pub torque_saturation_fraction: f64,
    /// Smallest `sqrt(det(J J^T))` of the tool Jacobian over the run.
    pub min_manipulability: f64,
    /// Impedance statistics (mode, K/C/M ranges, regulariser activity).
    pub impedance: ImpedanceStats,
    /// Controller diagnostics (IK).
    pub controller: ControllerStats,
    /// Error metrics per channel, in the order of [`CHANNELS`].
    pub metrics: ChannelTable,
}

/// The metrics of every channel, serialised as a JSON object keyed by
/// channel name in the order of [`CHANNELS`].
#[derive(Debug, Clone)]
pub struct ChannelTable(pub Vec<(String, ChannelMetrics)>);

impl ChannelTable {
    /// The metrics of one channel.
    pub fn get(&self, name: &str) -> Option<&ChannelMetrics> {
        self.0.iter().find(|(n, _)| n == name).map(|(_, m)| m)
    }
}

impl Serialize for ChannelTable {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (name, m) in &self.0 {
            map.serialize_entry(name, m)?;
        }
        map.end()
    }
}

/// Four 3-vectors laid end to end, in the order of [`CHANNELS`].
fn stack(parts: [Vec3; 4]) -> [f64; 12] {
    std::array::from_fn(|i| parts[i / 3][i % 3])
}

/// Options of one run.
pub struct RunOptions<'a> {
    /// Keep every N-th physics step in the trace (1 = all).
    pub trace_every: usize,
    /// Called with the fraction done (0..1) now and then.
    pub progress: Option<&'a dyn Fn(f64)>,
}

impl Default for RunOptions<'_> {
    fn default() -> Self {
        Self {
            trace_every: 1,
            progress: None,
        }
    }
}

/// A finished run.
#[derive(Debug, Clone)]
pub struct RunOutput {
    /// The trace.
    pub trace: Trace,
    /// The summary.
    pub summary: RunSummary,
}

/// Runs a validated scenario to its end.
pub fn run(scenario: &Scenario, options: &RunOptions) -> Result<RunOutput, SimError> {
    run_observed(scenario, options, &mut |_| {})
}

/// [`run`], showing `observe` the simulation at every physics step's state
/// (before it is stepped): the replay's hook until the `Recorder` seam.
pub fn run_observed(
    scenario: &Scenario,
    options: &RunOptions,
    observe: &mut dyn FnMut(&ArmSim),
) -> Result<RunOutput, SimError> {
    let file = &scenario.file;
    let arm = &scenario.arm;
    let dt = file.physics.dt;
    let steps = (file.task.duration_s / dt).round() as u64;
    let control_every = (file.controller.control_dt_s / dt).round().max(1.0) as u64;
    let trace_every = options.trace_every.max(1) as u64;
    let gravity_w = Vec3::new(0.0, 0.0, -file.physics.gravity);

    let wall = Wall::new(&scenario.wall)?;
    let surfaces: Vec<Box<dyn Surface>> = vec![Box::new(wall)];
    let mut sim = ArmSim::new(
        arm,
        &scenario.q0,
        &JointVec::zeros(),
        &file.physics,
        surfaces,
        &file.contact,
    )?;
    let mut controller = HybridController::new(
        arm,
        file.controller.clone(),
        file.impedance.clone(),
        scenario.axes,
        gravity_w,
    );

    let r_task_t = scenario.task_rotation.transpose();
    let mut recorders: Vec<ChannelRecorder> = CHANNELS
        .iter()
        .map(|_| ChannelRecorder::with_capacity(steps as usize + 1))
        .collect();
    let mut trace = Trace {
        values: Vec::with_capacity((steps / trace_every + 1) as usize * TRACE_COLUMNS),
    };
    let mut tau = JointVec::<6>::zeros();
    let mut first_contact: Option<f64> = None;
    let (mut after_contact_steps, mut lost_steps) = (0u64, 0u64);
    let mut min_manip = f64::INFINITY;
    let progress_every = (steps / 50).max(1);

    let started = Instant::now();
    for step in 0..=steps {
        let t = sim.time();
        let (q, v) = (sim.q(), sim.v());
        let contact = sim.contact();
        let n_contact = contact.n_contact;
        if n_contact > 0 && first_contact.is_none() {
            first_contact = Some(t);
        }
        if first_contact.is_some() {
            after_contact_steps += 1;
            if n_contact == 0 {
                lost_steps += 1;
            }
        }
        let target = scenario.target(t);
        if step % control_every == 0 && step < steps {
            let sensors = Sensors {
                t,
                q,
                v,
                wrench_tool: sim.sensor_reading(),
            };
            tau = controller.step_with_poses(&sensors, sim.poses(), &target);
        }

        // Measured pose and errors, on the physics' link frames of this state.
        let poses = sim.poses();
        min_manip = min_manip.min(manipulability(&tool_jacobian_from(poses)));
        let p = poses.tool.translation;
        let posture_deg = log_so3(&(r_task_t * poses.tool.rotation)).map(f64::to_degrees);
        let posture_ref_deg = log_so3(&(r_task_t * target.pose.rotation)).map(f64::to_degrees);
        let posture_err_deg =
            log_so3(&(target.pose.rotation.transpose() * poses.tool.rotation)).map(f64::to_degrees);
        let wrench = contact.wrench_tool;
        // Channels in the order of CHANNELS: measured, reference, error.
        let measured = stack([p, posture_deg, wrench.force, wrench.moment]);
        let reference = stack([
            target.pose.translation,
            posture_ref_deg,
            target.force_tool,
            target.moment_tool,
        ]);
        for (i, rec) in recorders.iter_mut().enumerate() {
            // Posture errors are the rotation vector of R_ref^T R, not a difference of angles.
            let e = if (3..6).contains(&i) {
                posture_err_deg[i - 3]
            } else {
                measured[i] - reference[i]
            };
            rec.push(t, e, reference[i]);
        }
        if step % trace_every == 0 {
            let out = controller.output();
            trace.values.push(t);
            trace.values.extend(q.iter());
            trace.values.extend(v.iter());
            trace.values.extend(tau.iter());
            trace.values.extend(&measured[..6]);
            trace.values.extend(&reference[..6]);
            trace.values.extend(&measured[6..]);
            trace.values.extend(&reference[6..]);
            trace.values.push(n_contact as f64);
            trace.values.extend(out.stiffness);
            trace.values.extend(out.damping);
            trace.values.extend(out.inertia);
        }
        observe(&sim);
        if step == steps {
            break;
        }
        sim.step(&tau)?;
        if let Some(progress) = options.progress
            && step % progress_every == 0
        {
            progress(step as f64 / steps as f64);
        }
    }
    let wall_time_s = started.elapsed().as_secs_f64();

    let m = &file.metrics;
    let transient_end = first_contact.unwrap_or(0.0) + m.transient_s;
    let axes = scenario.axes;
    let controlled = [
        !axes.force[0],
        !axes.force[1],
        !axes.force[2],
        !axes.moment[0],
        !axes.moment[1],
        !axes.moment[2],
        axes.force[0],
        axes.force[1],
        axes.force[2],
        axes.moment[0],
        axes.moment[1],
        axes.moment[2],
    ];
    let metrics = ChannelTable(
        recorders
            .iter()
            .enumerate()
            .map(|(i, rec)| {
                (
                    CHANNELS[i].to_string(),
                    rec.finish(
                        controlled[i],
                        CHANNEL_UNITS[i],
                        transient_end,
                        m.late_window_s,
                        i >= 6,
                    ),
                )
            })
            .collect(),
    );
    let controller_stats = controller.stats();
    Ok(RunOutput {
        trace,
        summary: RunSummary {
            steps,
            dt,
            control_dt: file.controller.control_dt_s,
            sim_time_s: steps as f64 * dt,
            wall_time_s,
            first_contact_s: first_contact,
            contact_loss_fraction: first_contact
                .map(|_| lost_steps as f64 / after_contact_steps.max(1) as f64),
            torque_saturation_fraction: sim.clipped_steps() as f64 / steps.max(1) as f64,
            min_manipulability: min_manip,
            impedance: controller.impedance_stats(),
            controller: controller_stats,
            metrics,
        },
    })
}
