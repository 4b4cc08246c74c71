//! The run: sense -> control -> actuate -> integrate, watched by recorders.
//!
//! [`Simulation::step`] is the one seam (MuJoCo's `mj_step1`/`mj_step2`
//! idea): it reads the state and the contact of the current physics step
//! (the true wrench), asks the [`Reference`] for the targets, lets the
//! [`Controller`] compute torques at control instants (held in between:
//! zero-order hold), shows everything to the [`Recorder`]s, and then lets
//! the [`World`] integrate one step with those torques. Physics never calls
//! control, control never touches Rapier, and nothing here names a concrete
//! controller or surface. The trace ([`trace`]) and the metrics
//! ([`summary`]) are recorders.

pub mod health;
pub mod matched;
pub mod outcome;
pub mod summary;
pub mod trace;

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use crate::control::impedance::{ImpedanceParams, TASK_AXES};
use crate::control::{self, Controller, ControllerSpec, JointTorques, Sensors};
use crate::kinematics::ChainPoses;
use crate::math::{Vec3, log_so3};
use crate::model::JointVec;
use crate::params::ParamError;
use crate::physics::{ContactState, PhysicsError, World};
use crate::scenario::Scenario;
use crate::task::{Reference, TaskTarget};

pub use outcome::{RunError, RunOutcome};
pub use summary::{ChannelTable, MetricsRecorder, RunSummary};
pub use trace::{Trace, TraceRecorder, TraceSink};

/// The twelve channels of one state (order of [`crate::metrics::Channel::ALL`]):
/// position (m, world), posture (deg, rotation vector of `R_ref^T R`),
/// force (N) and moment (N m) in tool axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// Measured values.
    pub measured: [f64; 12],
    /// Their references.
    pub reference: [f64; 12],
    /// Errors: value minus reference; for the posture the rotation vector
    /// of `R_ref^T R` (deg), not a difference of angles.
    pub error: [f64; 12],
}

impl Observation {
    /// The channels of the tool pose `poses.tool`, the true wrench of
    /// `contact` and the `target`.
    pub fn new(poses: &ChainPoses<6>, contact: &ContactState, target: &TaskTarget) -> Self {
        let r_ref_t = target.pose.rotation.transpose();
        let p = poses.tool.translation;
        let posture_deg = log_so3(&(r_ref_t * poses.tool.rotation)).map(f64::to_degrees);
        let posture_ref_deg = log_so3(&(r_ref_t * target.pose.rotation)).map(f64::to_degrees);
        let wrench = contact.wrench_tool;
        let measured = stack([p, posture_deg, wrench.force, wrench.moment]);
        let reference = stack([
            target.pose.translation,
            posture_ref_deg,
            target.force_tool,
            target.moment_tool,
        ]);
        let error = std::array::from_fn(|i| {
            if (3..6).contains(&i) {
                posture_deg[i - 3]
            } else {
                measured[i] - reference[i]
            }
        });
        Self {
            measured,
            reference,
            error,
        }
    }
}

/// Four 3-vectors laid end to end.
fn stack(parts: [Vec3; 4]) -> [f64; 12] {
    std::array::from_fn(|i| parts[i / 3][i % 3])
}

/// What a recorder sees at one physics step, before it is integrated.
pub struct StepView<'a> {
    /// Index of the physics step (0 = the initial state).
    pub step: u64,
    /// Time (s).
    pub t: f64,
    /// The world at this state: q, v, poses, contact, surfaces, pad.
    pub world: &'a World,
    /// The torques commanded for the step from this state (N m, before the clip).
    pub tau_cmd: &'a JointTorques,
    /// The targets at `t`.
    pub target: &'a TaskTarget,
    /// The channels of this state.
    pub observation: &'a Observation,
    /// The controller (its trace columns and diagnostics).
    pub controller: &'a dyn Controller,
}

impl StepView<'_> {
    /// The joint torques the step applies (N m): the command clipped to the
    /// effort limits, minus the joint friction at the current rates.
    pub fn tau_applied(&self) -> JointVec<6> {
        self.world.clip_torque(self.tau_cmd) - self.world.friction_torque()
    }
}

/// An observer of the loop: the trace, the metrics, a viewer's recording.
pub trait Recorder {
    /// Called once per physics step, after control and before integration,
    /// and once more for the final state.
    fn record(&mut self, view: &StepView);

    /// Whether the recorder can no longer do its job (its output failed):
    /// the run then stops before the next step.
    fn failed(&self) -> bool {
        false
    }

    /// Writes the recorder's own output file, if it has one, into `dir`:
    /// the run's staging folder, after a run that completed, so the file is
    /// renamed into place with the rest of the run or not at all.
    fn write_output(&mut self, _dir: &std::path::Path) -> std::io::Result<()> {
        Ok(())
    }

    /// Writes the recorder's output for a run that failed at run time with
    /// the message `failure` (up to the failure), into the staging folder
    /// like [`Self::write_output`]. The default writes nothing: an output
    /// that is only meaningful for a whole run leaves this alone.
    fn write_failed_output(
        &mut self,
        _dir: &std::path::Path,
        _failure: &str,
    ) -> std::io::Result<()> {
        Ok(())
    }
}

/// The simulation: a world, a controller and a reference, stepped together.
pub struct Simulation {
    world: World,
    controller: Box<dyn Controller>,
    reference: Box<dyn Reference>,
    control_every: u64,
    step: u64,
    tau: JointTorques,
}

impl Simulation {
    /// A simulation at the world's current state; the controller runs every
    /// `control_every` physics steps (>= 1).
    pub fn new(
        world: World,
        controller: Box<dyn Controller>,
        reference: Box<dyn Reference>,
        control_every: u64,
    ) -> Self {
        Self {
            world,
            controller,
            reference,
            control_every: control_every.max(1),
            step: 0,
            tau: JointTorques::zeros(),
        }
    }

    /// The world.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The controller.
    pub fn controller(&self) -> &dyn Controller {
        self.controller.as_ref()
    }

    /// One physics step: sense, control (at control instants), show the
    /// recorders, integrate.
    pub fn step(&mut self, recorders: &mut [&mut dyn Recorder]) -> Result<(), PhysicsError> {
        let target = self.reference.at(self.world.time());
        if self.step.is_multiple_of(self.control_every) {
            let sensors = Sensors {
                q: self.world.q(),
                v: self.world.v(),
                wrench_tool: self.world.sensor_reading(),
            };
            self.tau = self.controller.step(&sensors, self.world.poses(), &target);
        }
        self.notify(&target, recorders);
        self.world.step(&self.tau)?;
        self.step += 1;
        Ok(())
    }

    /// Shows the recorders the current state without stepping (the final
    /// state of a run).
    pub fn observe(&self, recorders: &mut [&mut dyn Recorder]) {
        let target = self.reference.at(self.world.time());
        self.notify(&target, recorders);
    }

    fn notify(&self, target: &TaskTarget, recorders: &mut [&mut dyn Recorder]) {
        let observation = Observation::new(self.world.poses(), self.world.contact(), target);
        let view = StepView {
            step: self.step,
            t: self.world.time(),
            world: &self.world,
            tau_cmd: &self.tau,
            target,
            observation: &observation,
            controller: self.controller.as_ref(),
        };
        for r in recorders.iter_mut() {
            r.record(&view);
        }
    }
}

/// Options of one run.
#[derive(Clone, Copy)]
pub struct RunOptions<'a> {
    /// Keep every N-th physics step in the trace (1 = all).
    pub trace_every: usize,
    /// Called with the fraction done (0..1) now and then.
    pub progress: Option<&'a dyn Fn(f64)>,
    /// When set (by a Ctrl-C handler, say), the run stops before its next
    /// step: [`RunOutcome::Interrupted`].
    pub stop: Option<&'a AtomicBool>,
    /// Most rows of the trace's in-memory copy ([`trace::MAX_MEMORY_ROWS`]
    /// by default; the rule that thins it is documented there); the trace
    /// sink gets every kept row whatever this is.
    pub memory_rows: u64,
    /// The constant K_i per task axis of a run with impedance `matched`
    /// (N/m on the translational task axes, N m/rad on the rotational ones,
    /// compliance-frame axes): the mean |K_i| of its dynamic twin run ([`matched::StiffnessMean`]),
    /// which the study layer runs first (`None` for the other modes).
    pub matched_stiffness: Option<[f64; TASK_AXES]>,
}

impl Default for RunOptions<'_> {
    fn default() -> Self {
        Self {
            trace_every: 1,
            progress: None,
            stop: None,
            memory_rows: trace::MAX_MEMORY_ROWS,
            matched_stiffness: None,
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

/// The number of physics steps of a scenario's run.
pub fn steps(scenario: &Scenario) -> u64 {
    (scenario.task().duration_s / scenario.physics().dt).round() as u64
}

/// Builds a scenario's simulation: its world at the start state, its
/// controller and its reference. A scenario with impedance `matched` is
/// refused: it needs its twin's stiffness ([`build_with`]).
pub fn build(scenario: &Scenario) -> Result<Simulation, PhysicsError> {
    build_with(scenario, None)
}

/// [`build`], with the mean stiffness of a `matched` scenario's dynamic
/// twin run (`matched_stiffness`, see [`RunOptions::matched_stiffness`]);
/// a `matched` scenario without it is refused.
pub fn build_with(
    scenario: &Scenario,
    matched_stiffness: Option<[f64; TASK_AXES]>,
) -> Result<Simulation, PhysicsError> {
    let mut spec = scenario.controller_spec();
    if let ControllerSpec::Hybrid {
        impedance: ImpedanceParams::Matched(_),
        matched_stiffness: k,
        ..
    } = &mut spec
    {
        *k = Some(matched_stiffness.ok_or_else(|| {
            ParamError::new(
                "impedance.mode",
                "matched",
                "needs the mean stiffness of its dynamic twin run (run it through dynimp::study)",
            )
        })?);
    }
    let world = World::new(
        &scenario.arm,
        &scenario.q0,
        &scenario.v0,
        scenario.physics(),
        scenario.surfaces()?,
        scenario.contact(),
    )?;
    let gravity_w = Vec3::new(0.0, 0.0, -scenario.physics().gravity);
    let controller = control::build(&scenario.arm, &spec, gravity_w);
    let control_every = scenario.control_every();
    Ok(Simulation::new(
        world,
        controller,
        Box::new(scenario.reference()),
        control_every,
    ))
}

/// Runs a validated scenario to its end, with the trace and metrics recorders.
pub fn run(scenario: &Scenario, options: &RunOptions) -> Result<RunOutput, RunError> {
    run_with(scenario, options, &mut [])
}

/// [`run`], with `extra` recorders watching the loop beside the trace and
/// the metrics (a viewer's recording, for example).
pub fn run_with(
    scenario: &Scenario,
    options: &RunOptions,
    extra: &mut [&mut dyn Recorder],
) -> Result<RunOutput, RunError> {
    match run_attempt(scenario, options, extra, None) {
        RunOutcome::Completed(output) => Ok(output),
        RunOutcome::Failed { error, .. } => Err(error),
        RunOutcome::NotStarted | RunOutcome::Interrupted => Err(RunError::Stopped),
    }
}

/// Runs a validated scenario to its end or to its first run-time failure
/// (or [`RunOptions::stop`]): [`RunOutcome::Completed`] with its output,
/// [`RunOutcome::Failed`] with the summary and the in-memory trace up to
/// the failure (none when the simulation cannot even be built), or
/// [`RunOutcome::Interrupted`]. Every kept trace row also goes to `sink` as
/// it is recorded, and `extra` recorders watch beside the trace and the
/// metrics.
pub fn run_attempt(
    scenario: &Scenario,
    options: &RunOptions,
    extra: &mut [&mut dyn Recorder],
    sink: Option<&mut dyn TraceSink>,
) -> RunOutcome<RunOutput> {
    let mut sim = match build_with(scenario, options.matched_stiffness) {
        Ok(sim) => sim,
        Err(e) => {
            return RunOutcome::Failed {
                error: RunError::Build(e),
                partial: None,
            };
        }
    };
    let steps = steps(scenario);
    let trace = TraceRecorder::with_memory_rows(
        sim.controller(),
        options.trace_every,
        steps,
        options.memory_rows,
    );
    let mut trace = match sink {
        Some(sink) => trace.with_sink(sink),
        None => trace,
    };
    let mut metrics = MetricsRecorder::for_scenario(steps, scenario);
    let progress_every = (steps / 50).max(1);

    let started = Instant::now();
    let mut recorders: Vec<&mut dyn Recorder> = vec![&mut trace, &mut metrics];
    recorders.extend(extra.iter_mut().map(|r| &mut **r as &mut dyn Recorder));
    let mut error = None;
    for step in 0..steps {
        if options.stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
            return RunOutcome::Interrupted;
        }
        if let Err(e) = sim.step(&mut recorders) {
            error = Some(RunError::Physics(e));
            break;
        }
        if recorders.iter().any(|r| r.failed()) {
            // The trace's sink failed: its error is reported below.
            break;
        }
        if let Some(progress) = options.progress
            && step.is_multiple_of(progress_every)
        {
            progress(step as f64 / steps as f64);
        }
    }
    if error.is_none() {
        sim.observe(&mut recorders);
    }
    let wall_time_s = started.elapsed().as_secs_f64();
    drop(recorders);

    let mut summary = metrics.finish(&sim, scenario, wall_time_s);
    let (trace, error) = match trace.finish() {
        Ok(trace) => (trace, error),
        Err(e) => (Trace::default(), Some(RunError::Trace(e))),
    };
    match error {
        None => RunOutcome::Completed(RunOutput { trace, summary }),
        Some(error) => {
            summary
                .health
                .fail(error.to_string(), Some(sim.world().time()));
            RunOutcome::Failed {
                error,
                partial: Some(Box::new(RunOutput { trace, summary })),
            }
        }
    }
}
