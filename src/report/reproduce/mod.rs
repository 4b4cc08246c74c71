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
//! The runs are made by [`crate::study::reproduce`] (one plan on the
//! executor, each `matched` run after the dynamic run of its case, whose
//! mean stiffness it is handed); this module holds the cases and writes the
//! report. A run that fails (divergence, quarantine) is recorded with its
//! error and the others carry on.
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
use crate::scenario::{Scenario, ScenarioFile};
use crate::sim::{RunError, RunOutcome, RunOutput, RunSummary};

pub use cases::{
    Case, CaseSpec, Config, MODES, N_PAPER_ROWS, PAPER_CASES, PaperFigure, load_cases,
};
pub use claims::{BEATS_RATIO, Claim};
pub use document::{CaseDifference, CaseText, FigureLink, Parameter, Reading, Report};
pub use measure::{Convergence, ConvergenceRow, Row, RunLine, Verdict, verdict};
pub use write::write_reproduction;

/// One run of the reproduction.
#[derive(Debug)]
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
    /// How the run ended: its output, or its error with the output up to
    /// a run-time failure.
    pub outcome: RunOutcome<RunOutput>,
}

impl RunRecord {
    /// The run's summary, if it succeeded.
    pub fn summary(&self) -> Option<&RunSummary> {
        self.outcome.completed().map(|o| &o.summary)
    }

    /// Why the run did not complete (`None` for a run that did): its
    /// error's message.
    pub fn failure(&self) -> Option<String> {
        match &self.outcome {
            RunOutcome::Completed(_) => None,
            RunOutcome::Failed { error, .. } => Some(error.to_string()),
            RunOutcome::NotStarted | RunOutcome::Interrupted => Some(RunError::Stopped.to_string()),
        }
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
pub fn with_mode(file: &ScenarioFile, mode: ImpedanceMode) -> ScenarioFile {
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

/// Every run of a reproduction and its report.
#[derive(Debug)]
pub struct Reproduction {
    /// The runs, in plan order (case by case, modes in [`MODES`] order, the
    /// half-step run after the nominal case's modes).
    pub runs: Vec<RunRecord>,
    /// The report.
    pub report: Report,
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
}
