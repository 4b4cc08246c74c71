//! `dynimp reproduce`'s runs: every paper case in every impedance mode and
//! the nominal dynamic case at half the step (see
//! [`crate::report::reproduce`] for the report), as one [`Plan`] on the
//! executor. Each `matched` run waits for the dynamic run of its case and
//! is handed that run's mean stiffness ([`StiffnessMean`], recorded while
//! it ran), so no dynamic run is made twice.

use std::sync::atomic::AtomicBool;

use crate::control::impedance::{ImpedanceMode, TASK_AXES};
use crate::report::reproduce::{
    Case, Config, MODES, PAPER_CASES, Report, Reproduction, RunRecord, with_mode,
};
use crate::scenario::{Scenario, ScenarioError, ScenarioFile};
use crate::sim::matched::StiffnessMean;
use crate::sim::{self, Recorder, RunOptions, RunOutcome, RunOutput};

use super::executor::{ExecuteError, ExecuteOptions, Plan, execute};

/// Options of a reproduction.
#[derive(Clone, Copy, Default)]
pub struct ReproduceOptions<'a> {
    /// Run every case over this horizon (s) instead of its own duration: the
    /// path is cut short at the same speed (the start and the speed of the
    /// wipe are kept). For quick checks; rows that need the full run are
    /// then "not measurable".
    pub horizon_s: Option<f64>,
    /// Run one after another instead of in parallel.
    pub sequential: bool,
    /// Called with the fraction of runs done (0..1) as runs finish.
    pub progress: Option<&'a (dyn Fn(f64) + Sync)>,
    /// When set (Ctrl-C), the runs stop and [`reproduce`] returns
    /// [`ReproduceError::Interrupted`].
    pub stop: Option<&'a AtomicBool>,
}

/// Why [`reproduce`] gave no reproduction.
#[derive(Debug, thiserror::Error)]
pub enum ReproduceError {
    /// A case's scenario does not validate after the overrides.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// [`ReproduceOptions::stop`] was set: the runs were stopped.
    #[error("interrupted; nothing written")]
    Interrupted,
    /// The executor could not run.
    #[error(transparent)]
    Execute(#[from] ExecuteError),
}

/// `file` cut to `horizon_s` (s) at the same wiping speed.
fn with_horizon(file: &ScenarioFile, horizon_s: f64) -> ScenarioFile {
    let mut f = file.clone();
    let s = horizon_s / file.task.duration_s;
    for i in 0..3 {
        f.task.end_m[i] = file.task.start_m[i] + (file.task.end_m[i] - file.task.start_m[i]) * s;
    }
    f.task.duration_s = horizon_s;
    f
}

/// `file` with the physics and control steps halved (their ratio kept).
fn with_half_step(file: &ScenarioFile) -> ScenarioFile {
    let mut f = file.clone();
    f.physics.dt /= 2.0;
    f.controller.control_dt_s /= 2.0;
    f
}

/// A planned run: what it is in the reproduction, and its scenario.
struct Planned {
    case: String,
    stem: &'static str,
    config: Config,
    mode: ImpedanceMode,
    half_step: bool,
    scenario: Scenario,
}

/// The scenarios to run: every case in every mode, then the nominal dynamic
/// case at half the step.
/// A `matched` run waits for the dynamic run of its case (planned before it:
/// [`MODES`] lists `dynamic` before `matched`).
fn plan(cases: &[Case], horizon_s: Option<f64>) -> Result<Plan<Planned>, ScenarioError> {
    let mut plan = Plan::default();
    for case in cases {
        let base = match horizon_s {
            Some(h) => with_horizon(case.scenario.file(), h),
            None => case.scenario.file().clone(),
        };
        let mut variants: Vec<(ImpedanceMode, bool, ScenarioFile)> = MODES
            .iter()
            .map(|&m| (m, false, with_mode(&base, m)))
            .collect();
        if case.spec.stem == PAPER_CASES[0].stem && case.config == Config::Paper {
            variants.push((
                ImpedanceMode::Dynamic,
                true,
                with_half_step(&with_mode(&base, ImpedanceMode::Dynamic)),
            ));
        }
        let mut dynamic = None;
        for (mode, half_step, file) in variants {
            let scenario =
                Scenario::from_file(file, case.scenario.name.clone(), &case.scenario.origin)?;
            let planned = Planned {
                case: case.key(),
                stem: case.spec.stem,
                config: case.config,
                mode,
                half_step,
                scenario,
            };
            match (mode, half_step, dynamic) {
                (ImpedanceMode::Matched, _, Some(twin)) => {
                    plan.push_after(planned, twin);
                }
                (ImpedanceMode::Dynamic, false, _) => dynamic = Some(plan.push(planned)),
                _ => {
                    plan.push(planned);
                }
            }
        }
    }
    Ok(plan)
}

/// What one run of the plan gave: its output and, for a dynamic run, the
/// mean stiffness a `matched` run of the same case is handed.
struct Ran {
    output: RunOutput,
    stiffness: Option<[f64; TASK_AXES]>,
}

/// Makes the run `p`: a dynamic run with the stiffness mean watching, a
/// matched run with the stiffness of `twin` (its case's dynamic run).
fn run_planned(
    p: &Planned,
    twin: Option<&RunOutcome<Ran>>,
    stop: Option<&AtomicBool>,
) -> RunOutcome<Ran> {
    let mut options = RunOptions {
        stop,
        ..RunOptions::default()
    };
    match twin {
        None => {}
        Some(RunOutcome::Completed(ran)) => options.matched_stiffness = ran.stiffness,
        // The twin's failure is this run's: it could not be built.
        Some(RunOutcome::Failed { error, .. }) => {
            return RunOutcome::Failed {
                error: sim::RunError::Build(match error {
                    sim::RunError::Build(e) | sim::RunError::Physics(e) => e.clone(),
                    e => crate::params::ParamError::new("impedance.mode", "matched", e.to_string())
                        .into(),
                }),
                partial: None,
            };
        }
        Some(RunOutcome::NotStarted) => return RunOutcome::NotStarted,
        Some(RunOutcome::Interrupted) => return RunOutcome::Interrupted,
    }
    let mut mean = (p.mode == ImpedanceMode::Dynamic && !p.half_step)
        .then(|| StiffnessMean::new(p.scenario.task().duration_s));
    let mut extra: Vec<&mut dyn Recorder> = Vec::new();
    if let Some(m) = mean.as_mut() {
        extra.push(m);
    }
    let outcome = sim::run_attempt(&p.scenario, &options, &mut extra, None);
    drop(extra);
    let stiffness = mean.map(|m| m.mean());
    outcome.map(|output| Ran { output, stiffness })
}

/// Runs every case in every mode and builds the report. Fails only on a
/// scenario that does not validate after the overrides, or when stopped; a
/// run failing at run time is recorded in the report.
pub fn reproduce(
    cases: &[Case],
    options: &ReproduceOptions,
) -> Result<Reproduction, ReproduceError> {
    let plan = plan(cases, options.horizon_s)?;
    let executed = execute(
        &plan,
        &ExecuteOptions {
            jobs: options.sequential.then_some(1),
            progress: options.progress,
            stop: options.stop,
        },
        None,
        |p, twin| run_planned(p, twin, options.stop),
    )?;
    let mut runs = Vec::with_capacity(plan.len());
    for (p, outcome) in plan.specs().iter().zip(executed.outcomes) {
        if outcome.stopped() {
            return Err(ReproduceError::Interrupted);
        }
        runs.push(RunRecord {
            case: p.case.clone(),
            stem: p.stem,
            config: p.config,
            mode: p.mode,
            half_step: p.half_step,
            scenario: p.scenario.clone(),
            outcome: outcome.map(|ran| ran.output),
        });
    }

    let report = Report::build(
        cases,
        &runs,
        options.horizon_s,
        executed.wall_time_s,
        executed.threads,
    );
    Ok(Reproduction { runs, report })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_shorter_horizon_keeps_the_start_and_the_speed() {
        let file = ScenarioFile::default();
        let cut = with_horizon(&file, 0.2);
        assert_eq!(cut.task.duration_s, 0.2);
        assert_eq!(cut.task.start_m, file.task.start_m);
        for i in 0..3 {
            let speed = (file.task.end_m[i] - file.task.start_m[i]) / file.task.duration_s;
            let cut_speed = (cut.task.end_m[i] - cut.task.start_m[i]) / cut.task.duration_s;
            assert!((speed - cut_speed).abs() < 1e-12, "axis {i}");
        }
        let half = with_half_step(&file);
        assert_eq!(half.physics.dt * 2.0, file.physics.dt);
        assert_eq!(
            half.controller.control_dt_s * 2.0,
            file.controller.control_dt_s
        );
    }
}
