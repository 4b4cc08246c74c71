//! A batch of independent scenario runs: a plan ([`RunSpec`]s), run one
//! after another or in parallel (rayon), and the result of every run in plan
//! order ([`Batch`]).
//!
//! The runs share nothing and each is deterministic, so running them in
//! parallel gives bit for bit the results of running them one by one, and
//! the results come back in the order of the plan whatever order the runs
//! finish in. A run that fails (divergence, quarantine) is recorded with its
//! error and its output up to the failure, and the others carry on.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use rayon::prelude::*;

use std::sync::atomic::AtomicBool;

use crate::scenario::Scenario;
use crate::sim::{self, RunOptions, RunOutput, RunStop};

/// One run of a plan: a validated scenario and a name for it.
#[derive(Debug, Clone)]
pub struct RunSpec {
    /// The run's name, for the caller (e.g. `case/mode`); the batch does not
    /// interpret it.
    pub name: String,
    /// The scenario to run, with every override already applied.
    pub scenario: Scenario,
}

/// Options of a batch.
#[derive(Clone, Copy, Default)]
pub struct BatchOptions<'a> {
    /// Run one after another instead of in parallel.
    pub sequential: bool,
    /// Called with the fraction of runs done (0..1) as runs finish.
    pub progress: Option<&'a (dyn Fn(f64) + Sync)>,
    /// When set (Ctrl-C), every run stops before its next step with
    /// [`RunStop::Interrupted`] and the runs not started yet are not run.
    pub stop: Option<&'a AtomicBool>,
}

/// A run of a batch that did not reach its end.
#[derive(Debug, thiserror::Error)]
#[error("{error}")]
pub struct RunFailure {
    /// Why it stopped.
    pub error: RunStop,
    /// Its output up to the stop (None when the simulation could not even
    /// be built); boxed, so that a result stays small.
    pub partial: Option<Box<RunOutput>>,
}

impl RunFailure {
    /// Whether the run was stopped by [`BatchOptions::stop`].
    pub fn interrupted(&self) -> bool {
        matches!(self.error, RunStop::Interrupted { .. })
    }
}

/// One finished run.
#[derive(Debug)]
pub struct RunResult {
    /// The run as planned.
    pub spec: RunSpec,
    /// Its output, or why it stopped (with its output up to there).
    pub result: Result<RunOutput, RunFailure>,
}

/// Every run of a batch, in plan order.
#[derive(Debug)]
pub struct Batch {
    /// The runs, in the order of the plan.
    pub runs: Vec<RunResult>,
    /// Wall-clock time of all the runs together (s).
    pub wall_time_s: f64,
    /// Threads the runs used (1 when sequential).
    pub threads: usize,
}

/// One run with the default [`RunOptions`] and `stop`.
fn run_one_attempt(
    scenario: &Scenario,
    stop: Option<&AtomicBool>,
) -> Result<RunOutput, RunFailure> {
    if stop.is_some_and(|s| s.load(std::sync::atomic::Ordering::Relaxed)) {
        // Not started: not even built (a matched run would run its twin first).
        return Err(RunFailure {
            error: RunStop::Interrupted { t_s: 0.0, step: 0 },
            partial: None,
        });
    }
    let options = RunOptions {
        stop,
        ..RunOptions::default()
    };
    match sim::run_attempt(scenario, &options, &mut [], None) {
        Ok(sim::RunAttempt {
            output,
            error: None,
        }) => Ok(output),
        Ok(sim::RunAttempt {
            output,
            error: Some(error),
        }) => Err(RunFailure {
            error,
            partial: Some(Box::new(output)),
        }),
        Err(e) => Err(RunFailure {
            error: e.into(),
            partial: None,
        }),
    }
}

/// Runs every scenario of `plan` with the default [`RunOptions`] and
/// returns the results in plan order.
pub fn run_batch(plan: Vec<RunSpec>, options: &BatchOptions) -> Batch {
    let started = Instant::now();
    let runs = run_each(plan, options, |spec| {
        let result = run_one_attempt(&spec.scenario, options.stop);
        RunResult { spec, result }
    });
    let wall_time_s = started.elapsed().as_secs_f64();
    let threads = if options.sequential {
        1
    } else {
        rayon::current_num_threads()
    };
    Batch {
        runs,
        wall_time_s,
        threads,
    }
}

/// The engine under [`run_batch`]: calls `run` on every item of `plan`, one
/// after another or in parallel on the current rayon pool, reports the
/// fraction done as items finish, and returns what `run` returned in plan
/// order. A caller that writes each run out as it finishes and returns a
/// small record (a sweep) keeps no run's trace in memory past its item.
pub fn run_each<S: Send, T: Send>(
    plan: Vec<S>,
    options: &BatchOptions,
    run: impl Fn(S) -> T + Sync,
) -> Vec<T> {
    let total = plan.len();
    let done = AtomicUsize::new(0);
    let run_one = |item: S| {
        let out = run(item);
        let n = done.fetch_add(1, Ordering::Relaxed) + 1;
        if let Some(progress) = options.progress {
            progress(n as f64 / total as f64);
        }
        out
    };
    if options.sequential {
        plan.into_iter().map(run_one).collect()
    } else {
        plan.into_par_iter().map(run_one).collect()
    }
}
