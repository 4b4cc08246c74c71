//! `dynimp reproduce`: every paper case with every impedance mode, and a
//! report a researcher can cite.
//!
//! The cases ([`cases`]) are the paper's scenario files other than
//! `wipe_fixed.toml` (which is `wipe_dynamic.toml` in fixed mode): the
//! nominal wipe, the wall tilted 30 degrees about x and about z, the stiffer
//! wall and the two vibration phases. Each runs with the impedance mode
//! overridden to `none`, `fixed` (the paper's Table 5) and `dynamic` (the
//! case file's own constants): 18 runs; the nominal dynamic case runs once
//! more with the physics and control steps halved, to show how far the
//! headline metrics are from converged in the step.
//!
//! The runs are independent, so they run as one parallel batch
//! ([`super::batch`]); each run is deterministic and shares nothing, so the
//! results are bit-identical to running them one by one. A run that fails
//! (divergence, quarantine) is recorded with its error and the others carry
//! on.
//!
//! The report ([`Report`], written as `report.md` and `report.json` by
//! [`write_reproduction`]) holds, for every row of the paper's Section 6
//! results table, the paper's figure, ours and a verdict computed from the
//! two numbers ([`measure`]): **met** when |ours| <= |paper's|. Where the
//! paper's figure is a maximum error we use the maximum after the transient
//! window (`metrics.transient_s` after first contact), where it says
//! "excluding spikes" the 99th percentile after the transient, and where it
//! gives a spike's height the peak of the signal; the whole run's maximum
//! is shown beside. A row the runs cannot measure (a shortened horizon, a
//! failed run) says so. The prose of the report ([`prose`]) is generated
//! from the same numbers.
//!
//! Modules: [`cases`] (the paper's data), [`measure`] (rows, verdicts and
//! the headline numbers from the runs), [`prose`] (the case paragraphs and
//! the readings of the ambiguous points), [`document`] (the report
//! assembled) and [`write`] (Markdown and the output folder).

pub mod cases;
pub mod claims;
pub mod document;
pub mod measure;
pub mod prose;
pub mod spikes;
pub mod write;

use crate::control::impedance::{ImpedanceMode, ImpedanceParams};
use crate::scenario::{Scenario, ScenarioError, ScenarioFile};
use crate::sim::{RunOutput, RunSummary};

use std::sync::atomic::AtomicBool;

use super::batch::{self, BatchOptions, RunFailure, RunSpec};

pub use cases::{
    Case, CaseSpec, Config, MODES, N_PAPER_ROWS, PAPER_CASES, PaperFigure, load_cases,
};
pub use claims::{BEATS_RATIO, Claim};
pub use document::{CaseDifference, CaseText, FigureLink, Parameter, Reading, Report};
pub use measure::{Convergence, ConvergenceRow, Row, RunLine, RunStatus, Verdict, verdict};
pub use write::write_reproduction;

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
}

/// One run of the reproduction.
#[derive(Debug, Clone)]
pub struct RunRecord {
    /// The case's key ([`Config::key`]: `wipe_dynamic`, `tuned/wipe_dynamic`).
    pub case: String,
    /// The case's stem.
    pub stem: &'static str,
    /// The configuration.
    pub config: Config,
    /// The impedance mode.
    pub mode: ImpedanceMode,
    /// Whether this is the convergence run at half the step.
    pub half_step: bool,
    /// The scenario as run (mode, horizon and step applied).
    pub scenario: Scenario,
    /// The output, or the run's error message.
    pub result: Result<RunOutput, String>,
    /// The output up to the failure of a run that failed at run time.
    pub partial: Option<RunOutput>,
}

impl RunRecord {
    /// The run's summary, if it succeeded.
    pub fn summary(&self) -> Option<&RunSummary> {
        self.result.as_ref().ok().map(|o| &o.summary)
    }

    /// The run's folder under its case's: the mode, with `_dt_half` for the
    /// half-step run.
    pub fn folder(&self) -> String {
        if self.half_step {
            format!("{}_dt_half", self.mode)
        } else {
            self.mode.to_string()
        }
    }
}

/// `file` with its impedance mode replaced by `mode`: `none`; `fixed` with
/// the file's constants if it is fixed, else Table 5; `dynamic` with the
/// file's constants if it is dynamic, else the documented defaults.
pub(crate) fn with_mode(file: &ScenarioFile, mode: ImpedanceMode) -> ScenarioFile {
    let mut f = file.clone();
    f.impedance = match (mode, &file.impedance) {
        (ImpedanceMode::None, _) => ImpedanceParams::None,
        (ImpedanceMode::Fixed, p @ ImpedanceParams::Fixed { .. }) => p.clone(),
        (ImpedanceMode::Fixed, _) => ImpedanceParams::default(),
        (ImpedanceMode::Dynamic, p) => {
            ImpedanceParams::Dynamic(p.schedule().copied().unwrap_or_default())
        }
        (ImpedanceMode::Matched, p) => {
            ImpedanceParams::Matched(p.schedule().copied().unwrap_or_default())
        }
    };
    f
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
fn plan(cases: &[Case], horizon_s: Option<f64>) -> Result<Vec<Planned>, ScenarioError> {
    let mut plan = Vec::new();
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
        for (mode, half_step, file) in variants {
            let scenario =
                Scenario::from_file(file, case.scenario.name.clone(), &case.scenario.origin)?;
            plan.push(Planned {
                case: case.key(),
                stem: case.spec.stem,
                config: case.config,
                mode,
                half_step,
                scenario,
            });
        }
    }
    Ok(plan)
}

/// Every run of a reproduction and its report.
#[derive(Debug, Clone)]
pub struct Reproduction {
    /// The runs, in plan order (case by case, modes in [`MODES`] order, the
    /// half-step run after the nominal case's modes).
    pub runs: Vec<RunRecord>,
    /// The report.
    pub report: Report,
}

/// Runs every case in every mode and builds the report. Fails only on a
/// scenario that does not validate after the overrides, or when stopped; a
/// run failing at run time is recorded in the report.
pub fn reproduce(
    cases: &[Case],
    options: &ReproduceOptions,
) -> Result<Reproduction, ReproduceError> {
    let plan = plan(cases, options.horizon_s)?;
    let (labels, specs): (Vec<_>, Vec<_>) = plan
        .into_iter()
        .map(|p| {
            let spec = RunSpec {
                name: format!("{}/{}", p.case, p.mode),
                scenario: p.scenario,
            };
            let label = (p.case, p.stem, p.config, p.mode, p.half_step);
            (label, spec)
        })
        .unzip();
    let batch = batch::run_batch(
        specs,
        &BatchOptions {
            sequential: options.sequential,
            progress: options.progress,
            stop: options.stop,
        },
    );
    if batch
        .runs
        .iter()
        .any(|r| r.result.as_ref().is_err_and(RunFailure::interrupted))
    {
        return Err(ReproduceError::Interrupted);
    }
    let runs: Vec<RunRecord> = labels
        .into_iter()
        .zip(batch.runs)
        .map(|((case, stem, config, mode, half_step), run)| {
            let (result, partial) = match run.result {
                Ok(output) => (Ok(output), None),
                Err(failure) => (Err(failure.error.to_string()), failure.partial.map(|p| *p)),
            };
            RunRecord {
                case,
                stem,
                config,
                mode,
                half_step,
                scenario: run.spec.scenario,
                result,
                partial,
            }
        })
        .collect();

    let report = Report::build(
        cases,
        &runs,
        options.horizon_s,
        batch.wall_time_s,
        batch.threads,
    );
    Ok(Reproduction { runs, report })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::impedance::ScheduleParams;

    #[test]
    fn modes_are_overridden_with_their_constants() {
        let fixed_file = ScenarioFile::default();
        assert_eq!(fixed_file.impedance, ImpedanceParams::default());
        assert_eq!(
            with_mode(&fixed_file, ImpedanceMode::None).impedance,
            ImpedanceParams::None
        );
        assert_eq!(
            with_mode(&fixed_file, ImpedanceMode::Fixed).impedance,
            ImpedanceParams::default()
        );
        // From fixed to dynamic: the documented defaults.
        let dynamic = with_mode(&fixed_file, ImpedanceMode::Dynamic).impedance;
        let expected: ImpedanceParams = toml::from_str("mode = \"dynamic\"").unwrap();
        assert_eq!(dynamic, expected);
        // A dynamic file keeps its own constants, and gets Table 5 for fixed.
        let mut own = fixed_file.clone();
        own.impedance = ImpedanceParams::Dynamic(ScheduleParams {
            design_gain: 1.0,
            zeta: 0.5,
            omega_n: 10.0,
            s_floor: 0.1,
            s_source: Default::default(),
            s_map: Default::default(),
        });
        assert_eq!(
            with_mode(&own, ImpedanceMode::Dynamic).impedance,
            own.impedance
        );
        assert_eq!(
            with_mode(&own, ImpedanceMode::Fixed).impedance,
            ImpedanceParams::default()
        );
        for mode in MODES {
            assert_eq!(with_mode(&own, mode).impedance.mode(), mode);
        }
    }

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
