//! The one executor: a [`Plan`] of independent runs (a run may wait for one
//! earlier run, a `matched` run for its dynamic twin), run one after
//! another or in parallel (rayon), with a stop flag (Ctrl-C), a progress
//! callback and an optional resume, returning every run's [`RunOutcome`]
//! in plan order ([`Executed`]).
//!
//! The runs share nothing and each is deterministic, so the outcomes are
//! bit for bit the same on any number of threads, and they come back in
//! the order of the plan whatever order the runs finish in. A run that
//! waits for another starts only once that one has ended, and is handed its
//! outcome; runs are started in waves (first those that wait for nothing,
//! then those that wait for a run of the first wave, ...). A run that
//! panics (a bug) fails alone, [`RunError::Panicked`], whoever called the
//! executor.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use rayon::prelude::*;

use crate::sim::{RunError, RunOutcome};

/// The runs of a study, in a fixed order: specifications `S`, each maybe
/// waiting for an earlier one.
#[derive(Debug, Clone)]
pub struct Plan<S> {
    specs: Vec<S>,
    after: Vec<Option<usize>>,
}

impl<S> Default for Plan<S> {
    fn default() -> Self {
        Self {
            specs: Vec::new(),
            after: Vec::new(),
        }
    }
}

impl<S> FromIterator<S> for Plan<S> {
    fn from_iter<I: IntoIterator<Item = S>>(iter: I) -> Self {
        let specs: Vec<S> = iter.into_iter().collect();
        let after = vec![None; specs.len()];
        Self { specs, after }
    }
}

impl<S> Plan<S> {
    /// Adds a run that waits for nothing; returns its index.
    pub fn push(&mut self, spec: S) -> usize {
        self.specs.push(spec);
        self.after.push(None);
        self.specs.len() - 1
    }

    /// Adds a run that starts after the run `first` (an index returned
    /// earlier, so the plan has no cycle) and is handed its outcome;
    /// returns its index.
    ///
    /// # Panics
    /// When `first` is not the index of a run already in the plan.
    pub fn push_after(&mut self, spec: S, first: usize) -> usize {
        assert!(first < self.specs.len(), "a run waits for an earlier run");
        self.specs.push(spec);
        self.after.push(Some(first));
        self.specs.len() - 1
    }

    /// The runs' specifications, in plan order.
    pub fn specs(&self) -> &[S] {
        &self.specs
    }

    /// The number of runs.
    pub fn len(&self) -> usize {
        self.specs.len()
    }

    /// Whether the plan has no run.
    pub fn is_empty(&self) -> bool {
        self.specs.is_empty()
    }

    /// The wave of every run: 0 for a run that waits for nothing, one more
    /// than its first run's otherwise.
    fn waves(&self) -> Vec<usize> {
        let mut wave = Vec::with_capacity(self.after.len());
        for after in &self.after {
            let w = after.map_or(0, |j: usize| wave[j] + 1);
            wave.push(w);
        }
        wave
    }
}

/// How [`execute`] runs a plan.
#[derive(Clone, Copy, Default)]
pub struct ExecuteOptions<'a> {
    /// Threads: `None` uses the current rayon pool; `Some(1)` runs one
    /// after another.
    pub jobs: Option<usize>,
    /// Called with the fraction of the plan's runs ended (0..1) as they end.
    pub progress: Option<&'a (dyn Fn(f64) + Sync)>,
    /// When set (Ctrl-C), the runs not started yet are
    /// [`RunOutcome::NotStarted`]; the runner passes the flag on to the
    /// running ones (`RunOptions::stop`), which end
    /// [`RunOutcome::Interrupted`].
    pub stop: Option<&'a AtomicBool>,
}

/// Every run of an executed plan.
#[derive(Debug)]
pub struct Executed<T> {
    /// The outcomes, in plan order.
    pub outcomes: Vec<RunOutcome<T>>,
    /// Runs found already completed by the resume check (not run again).
    pub resumed: usize,
    /// Wall-clock time of the whole plan (s).
    pub wall_time_s: f64,
    /// Threads the runs used.
    pub threads: usize,
}

/// Why [`execute`] ran nothing.
#[derive(Debug, thiserror::Error)]
pub enum ExecuteError {
    /// The thread pool of [`ExecuteOptions::jobs`] could not be made.
    #[error("jobs = {jobs}: the thread pool could not be made: {error}")]
    Pool {
        /// The threads asked for.
        jobs: usize,
        /// Rayon's error.
        error: rayon::ThreadPoolBuildError,
    },
}

/// The resume check of [`execute`]: what a run already completed gave, or
/// `None` for a run still to make.
pub type Resume<'a, S, T> = dyn Fn(&S) -> Option<T> + Sync + 'a;

/// `run()`, isolated: a run that panics (a bug) is
/// [`RunOutcome::Failed`] with [`RunError::Panicked`] and the panic's
/// message, and nothing else. The runs of a plan share nothing (each its
/// own scenario, simulation and folder), so nothing a panicking run leaves
/// half-updated is seen by another.
fn isolated<T>(run: impl FnOnce() -> RunOutcome<T>) -> RunOutcome<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(run)).unwrap_or_else(|payload| {
        RunOutcome::Failed {
            error: RunError::Panicked(panic_message(payload.as_ref()).to_string()),
            partial: None,
        }
    })
}

/// The text a panic was raised with (`panic!("...")`), or a placeholder
/// for a payload that is not text.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> &str {
    payload
        .downcast_ref::<&str>()
        .copied()
        .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
        .unwrap_or("(a panic without a message)")
}

/// Runs every run of `plan` with `run` (handed the spec and, for a run
/// that waits, the outcome of the run it waits for), and returns the
/// outcomes in plan order. A run for which `resume` gives a value is
/// [`RunOutcome::Completed`] with it and not run. A run that panics is
/// [`RunOutcome::Failed`] with [`RunError::Panicked`], and the others go
/// on ([`isolated`]).
pub fn execute<S, T>(
    plan: &Plan<S>,
    options: &ExecuteOptions,
    resume: Option<&Resume<'_, S, T>>,
    run: impl Fn(&S, Option<&RunOutcome<T>>) -> RunOutcome<T> + Sync,
) -> Result<Executed<T>, ExecuteError>
where
    S: Sync,
    T: Send + Sync,
{
    let started = Instant::now();
    let pool = match options.jobs {
        Some(jobs) => Some(
            rayon::ThreadPoolBuilder::new()
                .num_threads(jobs.max(1))
                .build()
                .map_err(|error| ExecuteError::Pool { jobs, error })?,
        ),
        None => None,
    };
    let threads = pool
        .as_ref()
        .map_or_else(rayon::current_num_threads, |p| p.current_num_threads());
    let total = plan.len();
    let ended = AtomicUsize::new(0);
    let resumed = AtomicUsize::new(0);
    let waves = plan.waves();
    let mut outcomes: Vec<Option<RunOutcome<T>>> = (0..total).map(|_| None).collect();
    for wave in 0..=waves.iter().copied().max().unwrap_or(0) {
        let indices: Vec<usize> = (0..total).filter(|&i| waves[i] == wave).collect();
        let done = &outcomes;
        let one = |&i: &usize| {
            let spec = &plan.specs[i];
            let outcome = if options.stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
                RunOutcome::NotStarted
            } else if let Some(t) = resume.and_then(|r| r(spec)) {
                resumed.fetch_add(1, Ordering::Relaxed);
                RunOutcome::Completed(t)
            } else {
                let first = plan.after[i].map(|j| done[j].as_ref().expect("an earlier wave"));
                isolated(|| run(spec, first))
            };
            let n = ended.fetch_add(1, Ordering::Relaxed) + 1;
            if let Some(progress) = options.progress {
                progress(n as f64 / total as f64);
            }
            (i, outcome)
        };
        let results: Vec<(usize, RunOutcome<T>)> = match &pool {
            Some(pool) => pool.install(|| indices.par_iter().map(one).collect()),
            None => indices.par_iter().map(one).collect(),
        };
        for (i, outcome) in results {
            outcomes[i] = Some(outcome);
        }
    }
    Ok(Executed {
        outcomes: outcomes
            .into_iter()
            .map(|o| o.expect("every wave ran"))
            .collect(),
        resumed: resumed.into_inner(),
        wall_time_s: started.elapsed().as_secs_f64(),
        threads,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic "run": a few thousand steps of a logistic map from
    /// the spec, plus the waited-for run's value.
    fn chaotic(x0: f64, first: Option<&RunOutcome<f64>>) -> RunOutcome<f64> {
        let mut x = x0;
        for _ in 0..5000 {
            x = 3.9 * x * (1.0 - x);
        }
        match first {
            None => RunOutcome::Completed(x),
            Some(RunOutcome::Completed(y)) => RunOutcome::Completed(x + y),
            Some(_) => RunOutcome::Failed {
                error: RunError::Panicked("its first run did not complete".into()),
                partial: None,
            },
        }
    }

    fn plan() -> Plan<f64> {
        let mut plan = Plan::default();
        for k in 0..12 {
            let i = plan.push(0.1 + 0.05 * k as f64);
            if k % 3 == 0 {
                plan.push_after(0.7 - 0.01 * k as f64, i);
            }
        }
        plan
    }

    fn values(executed: &Executed<f64>) -> Vec<u64> {
        executed
            .outcomes
            .iter()
            .map(|o| o.completed().expect("completed").to_bits())
            .collect()
    }

    #[test]
    fn one_and_two_threads_give_the_same_outcomes_in_plan_order() {
        let plan = plan();
        let run = |x: &f64, first: Option<&RunOutcome<f64>>| chaotic(*x, first);
        let one = ExecuteOptions {
            jobs: Some(1),
            ..Default::default()
        };
        let two = ExecuteOptions {
            jobs: Some(2),
            ..Default::default()
        };
        let a = execute(&plan, &one, None, run).unwrap();
        let b = execute(&plan, &two, None, run).unwrap();
        assert_eq!((a.threads, b.threads), (1, 2));
        assert_eq!(values(&a), values(&b));
        // Computed independently, one run after another.
        let mut expected = Vec::new();
        for (i, x) in plan.specs().iter().enumerate() {
            let first = plan.after[i].map(|j| RunOutcome::Completed(f64::from_bits(expected[j])));
            expected.push(chaotic(*x, first.as_ref()).completed().unwrap().to_bits());
        }
        assert_eq!(values(&a), expected);
    }

    #[test]
    fn a_stop_mid_plan_leaves_the_rest_not_started() {
        let plan: Plan<usize> = (0..8).collect();
        let stop = AtomicBool::new(false);
        let options = ExecuteOptions {
            jobs: Some(1),
            stop: Some(&stop),
            ..Default::default()
        };
        let executed = execute(&plan, &options, None, |&i, _| {
            if i == 3 {
                // Ctrl-C during the fourth run: it ends interrupted.
                stop.store(true, Ordering::Relaxed);
                return RunOutcome::Interrupted;
            }
            RunOutcome::Completed(i)
        })
        .unwrap();
        let kinds: Vec<&str> = executed
            .outcomes
            .iter()
            .map(|o| match o {
                RunOutcome::Completed(_) => "completed",
                RunOutcome::Interrupted => "interrupted",
                RunOutcome::NotStarted => "not started",
                RunOutcome::Failed { .. } => "failed",
            })
            .collect();
        assert_eq!(
            kinds,
            [
                "completed",
                "completed",
                "completed",
                "interrupted",
                "not started",
                "not started",
                "not started",
                "not started"
            ]
        );
    }

    #[test]
    fn resume_skips_the_runs_already_completed() {
        let plan: Plan<usize> = (0..6).collect();
        let ran = AtomicUsize::new(0);
        let resume = |&i: &usize| (i % 2 == 0).then_some(100 + i);
        let executed = execute(
            &plan,
            &ExecuteOptions {
                jobs: Some(2),
                ..Default::default()
            },
            Some(&resume),
            |&i, _| {
                ran.fetch_add(1, Ordering::Relaxed);
                RunOutcome::Completed(i)
            },
        )
        .unwrap();
        let got: Vec<usize> = executed
            .outcomes
            .iter()
            .map(|o| *o.completed().unwrap())
            .collect();
        assert_eq!(got, [100, 1, 102, 3, 104, 5]);
        assert_eq!((executed.resumed, ran.into_inner()), (3, 3));
    }

    #[test]
    fn a_run_that_panics_fails_alone_and_the_others_go_on() {
        let mut plan: Plan<usize> = (0..5).collect();
        // A run that waits for the panicking one is handed its failure.
        plan.push_after(5, 2);
        for jobs in [1, 2] {
            let options = ExecuteOptions {
                jobs: Some(jobs),
                ..Default::default()
            };
            let executed = execute(&plan, &options, None, |&i, first| {
                if i == 2 {
                    panic!("a bug met by run {i}");
                }
                match first {
                    None => RunOutcome::Completed(10 * i),
                    Some(o) => RunOutcome::Completed(o.error().unwrap().to_string().len()),
                }
            })
            .unwrap();
            let o = &executed.outcomes;
            let done: Vec<Option<&usize>> = o.iter().map(RunOutcome::completed).collect();
            let message = "the run panicked: a bug met by run 2";
            assert_eq!(
                done,
                [
                    Some(&0),
                    Some(&10),
                    None,
                    Some(&30),
                    Some(&40),
                    Some(&message.len())
                ],
                "{jobs} threads"
            );
            assert!(matches!(
                &o[2],
                RunOutcome::Failed {
                    error: RunError::Panicked(m),
                    partial: None
                } if m == "a bug met by run 2"
            ));
            assert_eq!(o[2].error().unwrap().to_string(), message);
        }
    }

    #[test]
    fn a_waiting_run_is_handed_its_first_runs_outcome() {
        let mut plan = Plan::default();
        let first = plan.push(0usize);
        plan.push_after(1, first);
        let executed = execute(&plan, &ExecuteOptions::default(), None, |&i, first| {
            if i == 0 {
                RunOutcome::Failed {
                    error: RunError::Panicked("boom".into()),
                    partial: None,
                }
            } else {
                let message = first.and_then(RunOutcome::error).unwrap().to_string();
                RunOutcome::Completed(message.len())
            }
        })
        .unwrap();
        assert_eq!(
            executed.outcomes[1].completed(),
            Some(&"the run panicked: boom".len())
        );
    }
}
