//! `dynimp compare`'s two runs, made by the executor (in parallel: they are
//! independent, so the results are those of running them one after the
//! other), and tabulated ([`crate::report::compare`]).

use std::sync::atomic::AtomicBool;

use crate::report::RunStatus;
use crate::report::compare::{CompareOutput, CompareSide, Comparison, resolved_differences};
use crate::scenario::Scenario;
use crate::sim::{RunError, RunOptions, RunOutcome};

use super::executor::{ExecuteError, ExecuteOptions, Plan, execute};
use super::run::{failure_message, run};

/// Why [`compare`] gave no comparison.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// A run could not start (or panicked, [`RunError::Panicked`]).
    #[error("{scenario}: the run could not start: {error}")]
    NotStarted {
        /// The scenario's name.
        scenario: String,
        /// Why.
        error: RunError,
    },
    /// The comparison was stopped (Ctrl-C).
    #[error("{scenario}: interrupted")]
    Interrupted {
        /// The first scenario stopped.
        scenario: String,
    },
    /// The executor could not run.
    #[error(transparent)]
    Execute(#[from] ExecuteError),
}

impl CompareError {
    /// Whether the comparison was stopped (Ctrl-C).
    pub fn interrupted(&self) -> bool {
        matches!(self, CompareError::Interrupted { .. })
    }
}

/// Runs `a` and `b` (in parallel) and tabulates them. A run that fails at
/// run time is tabulated up to its failure, its health `failed` and its
/// error in [`Comparison::errors`]; one that cannot start, or a `stop`
/// (Ctrl-C), is an error.
pub fn compare(
    a: &Scenario,
    b: &Scenario,
    stop: Option<&AtomicBool>,
) -> Result<CompareOutput, CompareError> {
    let plan: Plan<&Scenario> = [a, b].into_iter().collect();
    let options = ExecuteOptions {
        stop,
        ..ExecuteOptions::default()
    };
    let executed = execute(&plan, &options, None, |s, _| {
        let run_options = RunOptions {
            stop,
            ..RunOptions::default()
        };
        run(s, &run_options, &mut [])
    })?;
    let mut ended = Vec::new();
    for (s, outcome) in [a, b].into_iter().zip(executed.outcomes) {
        ended.push(match outcome {
            RunOutcome::Completed(output) => (output, None),
            RunOutcome::Failed {
                error,
                partial: Some(output),
            } => (*output, Some(failure_message(s, &error))),
            RunOutcome::Failed {
                error,
                partial: None,
            } => {
                return Err(CompareError::NotStarted {
                    scenario: s.name.clone(),
                    error,
                });
            }
            RunOutcome::NotStarted | RunOutcome::Interrupted => {
                return Err(CompareError::Interrupted {
                    scenario: s.name.clone(),
                });
            }
        });
    }
    let [(ra, ea), (rb, eb)]: [_; 2] = ended.try_into().expect("two runs");
    let side = |s: &Scenario| CompareSide {
        label: s.name.clone(),
        file: s.origin.to_string(),
    };
    let mut comparison = Comparison::new(side(a), &ra.summary, side(b), &rb.summary);
    comparison.differences = resolved_differences(a, b);
    for (i, e) in [&ea, &eb].into_iter().enumerate() {
        if e.is_some() {
            comparison.health[i] = RunStatus::Failed.to_string();
        }
    }
    comparison.errors = [ea, eb];
    Ok(CompareOutput {
        a: ra,
        b: rb,
        comparison,
    })
}
