//! Studies: many runs of scenarios, made by one executor, between the loop
//! ([`crate::sim`]) and the writers ([`crate::report`]).
//!
//! - [`executor`]: a [`Plan`] of runs, run one after another or in
//!   parallel with a stop flag, progress and an optional resume, giving one
//!   [`RunOutcome`] per run in plan order, bit for bit the same on any
//!   number of threads;
//! - [`run`]: one run, a `matched` scenario's dynamic twin first
//!   ([`twin_stiffness`]), or one run streamed into its folder
//!   ([`run_into`], what `dynimp run` and every sweep run do);
//! - [`compare`]: `dynimp compare`'s two runs;
//! - [`reproduce`](mod@reproduce): `dynimp reproduce`'s runs, each `matched` run handed
//!   the mean stiffness of its case's dynamic run;
//! - [`replay`](mod@replay): `dynimp replay`'s re-run of a run folder, its page
//!   written by [`crate::report::replay`].
//!
//! `dynimp sweep` ([`crate::sweep`]) plans its runs and makes them through
//! the same executor.

pub mod compare;
pub mod executor;
pub mod replay;
pub mod reproduce;
pub mod run;

pub use crate::sim::{RunError, RunOutcome};
pub use compare::{CompareError, compare};
pub use executor::{ExecuteError, ExecuteOptions, Executed, Plan, execute};
pub use replay::{ReplayRunError, WrittenReplay, replay_run_dir};
pub use reproduce::{ReproduceError, ReproduceOptions, reproduce};
pub use run::{failure_message, run, run_into, twin_stiffness};
