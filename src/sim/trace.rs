//! The trace: one row per kept physics step, its columns described once.
//!
//! [`base_groups`] is the loop's own part of the table: each group names its
//! columns (with unit, frame and meaning) and fills their values from a
//! [`StepView`], so the header, the rows, the trace columns table of docs/outputs.md and
//! `trace.columns.json` cannot disagree. The controller's columns follow
//! ([`crate::control::Controller::trace_columns`]).

use super::{Recorder, StepView};
use crate::columns::{Column, ColumnGroup};
use crate::control::Controller;

/// Fills one group's values from a step, in the group's column order.
type Fill = fn(&StepView, &mut Vec<f64>);

/// The pose and wrench channel names, in the order of the observation,
/// in groups of one unit each.
const POSITION: [&str; 3] = ["x", "y", "z"];
const ROTATION: [&str; 3] = ["roll", "pitch", "yaw"];
const FORCE: [&str; 3] = ["Fx", "Fy", "Fz"];
const MOMENT: [&str; 3] = ["Mx", "My", "Mz"];

/// The loop's own trace columns with the function that fills each group.
pub fn base_groups() -> Vec<(ColumnGroup, Fill)> {
    let refs = |names: [&str; 3]| names.map(|n| format!("{n}_ref"));
    vec![
        (ColumnGroup::new(["t"], "s", "-", "time"), |v, out| {
            out.push(v.t)
        }),
        (
            ColumnGroup::numbered("q", 6, "rad", "joint", "joint angles"),
            |v, out| out.extend(v.world.q().iter()),
        ),
        (
            ColumnGroup::numbered("qd", 6, "rad/s", "joint", "joint rates"),
            |v, out| out.extend(v.world.v().iter()),
        ),
        (
            ColumnGroup::numbered(
                "tau",
                6,
                "N m",
                "joint",
                "commanded joint torques (before the effort-limit clip)",
            ),
            |v, out| out.extend(v.tau_cmd.iter()),
        ),
        (
            ColumnGroup::new(
                POSITION,
                "m",
                "world",
                "tool origin (centre of the pad's face)",
            ),
            |v, out| out.extend(&v.observation.measured[..3]),
        ),
        (
            ColumnGroup::new(
                ROTATION,
                "deg",
                "tool axes",
                "the rotation vector of `R_ref^T R` in deg (tool axes x, y = pad normal, z), not roll-pitch-yaw angles (`ik --rpy` takes RPY angles)",
            ),
            |v, out| out.extend(&v.observation.measured[3..6]),
        ),
        (
            ColumnGroup::new(refs(POSITION), "m", "world", "the references of `x y z`"),
            |v, out| out.extend(&v.observation.reference[..3]),
        ),
        (
            ColumnGroup::new(
                refs(ROTATION),
                "deg",
                "tool axes",
                "the references of `roll pitch yaw`",
            ),
            |v, out| out.extend(&v.observation.reference[3..6]),
        ),
        (
            ColumnGroup::new(
                FORCE,
                "N",
                "tool axes",
                "true force the pad exerts on the surface",
            ),
            |v, out| out.extend(&v.observation.measured[6..9]),
        ),
        (
            ColumnGroup::new(
                MOMENT,
                "N m",
                "tool axes",
                "true moment the pad exerts on the surface, about the tool origin",
            ),
            |v, out| out.extend(&v.observation.measured[9..]),
        ),
        (
            ColumnGroup::new(refs(FORCE), "N", "tool axes", "force references"),
            |v, out| out.extend(&v.observation.reference[6..9]),
        ),
        (
            ColumnGroup::new(
                refs(MOMENT),
                "N m",
                "tool axes",
                "moment references (about the tool origin)",
            ),
            |v, out| out.extend(&v.observation.reference[9..]),
        ),
        (
            ColumnGroup::new(
                ["n_contact"],
                "-",
                "-",
                "pad points (of 35) inside a surface",
            ),
            |v, out| out.push(v.world.contact().n_contact as f64),
        ),
        (
            ColumnGroup::numbered(
                "tau_applied",
                6,
                "N m",
                "joint",
                "joint torques the step applies: the command clipped to the effort limits, minus the joint friction",
            ),
            |v, out| out.extend(v.tau_applied().iter()),
        ),
        (
            ColumnGroup::new(
                FORCE.map(|n| format!("{n}_meas")),
                "N",
                "tool axes",
                "the F/T sensor's reading of the force (bias, noise and low-pass of `[contact.sensor]`; the true force when ideal)",
            ),
            |v, out| out.extend(v.world.sensor_reading().force.iter()),
        ),
        (
            ColumnGroup::new(
                MOMENT.map(|n| format!("{n}_meas")),
                "N m",
                "tool axes",
                "the F/T sensor's reading of the moment about the tool origin (as `Fx_meas`)",
            ),
            |v, out| out.extend(v.world.sensor_reading().moment.iter()),
        ),
        (
            ColumnGroup::new(
                ["max_penetration"],
                "m",
                "-",
                "deepest penetration of a pad point into a surface (0 with no contact)",
            ),
            |v, out| out.push(v.world.contact().max_penetration_m),
        ),
    ]
}

/// Every column group of the trace of a run with `controller`: the loop's,
/// then the controller's.
pub fn column_groups(controller: &dyn Controller) -> Vec<ColumnGroup> {
    base_groups()
        .into_iter()
        .map(|(g, _)| g)
        .chain(controller.trace_columns())
        .collect()
}

/// The recorded trace: one row per kept step.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trace {
    /// The columns, in order.
    pub columns: Vec<Column>,
    /// Row-major values, `columns.len()` per row.
    pub values: Vec<f64>,
}

impl Trace {
    /// The rows.
    pub fn rows(&self) -> impl Iterator<Item = &[f64]> {
        self.values.chunks_exact(self.columns.len().max(1))
    }

    /// One column by name, if it exists.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let idx = self.columns.iter().position(|c| c.name == name)?;
        Some(self.rows().map(|r| r[idx]).collect())
    }

    /// The header names, in order.
    pub fn names(&self) -> Vec<&str> {
        self.columns.iter().map(|c| c.name.as_str()).collect()
    }
}

/// Where a run's kept trace rows go as they are recorded, so that the
/// whole trace never has to be held in memory (the run folder's
/// `trace.csv`: [`crate::report::trace_csv::CsvTraceSink`]).
pub trait TraceSink {
    /// Called once, before any row, with the trace's columns.
    fn begin(&mut self, columns: &[Column]) -> std::io::Result<()>;
    /// One kept row: one value per column, in column order.
    fn row(&mut self, values: &[f64]) -> std::io::Result<()>;
    /// Called once after the last row: flushes what is buffered.
    fn finish(&mut self) -> std::io::Result<()>;
}

/// Most rows the in-memory copy of a trace holds (2^15 rows, ~20 MB at
/// the nominal run's 80 columns); the rest of the rows only go to the
/// [`TraceSink`].
///
/// The rule, fixed up front from the run's known step count: of the
/// `R = steps / every + 1` kept rows, the copy holds every `k`-th,
/// `k = ceil(R / MAX_MEMORY_ROWS)`, i.e. the steps that are multiples of
/// `every * k`. Every run of up to `MAX_MEMORY_ROWS` rows (3.2 s at
/// dt = 1e-4 s, so every shipped scenario, 0.8 s) keeps all of its rows;
/// a longer one keeps an evenly thinned copy of at most `MAX_MEMORY_ROWS`
/// rows for the figures and the reproduction's peak times.
pub const MAX_MEMORY_ROWS: u64 = 1 << 15;

/// Records every N-th step: streams each kept row to a [`TraceSink`] (if
/// any) and keeps a bounded copy ([`MAX_MEMORY_ROWS`]) as a [`Trace`].
pub struct TraceRecorder<'s> {
    fills: Vec<Fill>,
    every: u64,
    memory_every: u64,
    row: Vec<f64>,
    trace: Trace,
    sink: Option<&'s mut dyn TraceSink>,
    error: Option<std::io::Error>,
}

impl<'s> TraceRecorder<'s> {
    /// A recorder of every `every`-th step (0 counts as 1) of a run of
    /// `steps` physics steps with `controller`, keeping the in-memory copy
    /// only (no sink), of at most [`MAX_MEMORY_ROWS`] rows.
    pub fn new(controller: &dyn Controller, every: usize, steps: u64) -> Self {
        Self::with_memory_rows(controller, every, steps, MAX_MEMORY_ROWS)
    }

    /// [`Self::new`] with an in-memory copy of at most `max_rows` rows
    /// (at least 1), thinned by the rule of [`MAX_MEMORY_ROWS`].
    pub fn with_memory_rows(
        controller: &dyn Controller,
        every: usize,
        steps: u64,
        max_rows: u64,
    ) -> Self {
        let every = every.max(1) as u64;
        let max_rows = max_rows.max(1);
        let (groups, fills): (Vec<ColumnGroup>, Vec<Fill>) = base_groups().into_iter().unzip();
        let columns: Vec<Column> = groups
            .iter()
            .chain(controller.trace_columns().iter())
            .flat_map(|g| g.columns().collect::<Vec<_>>())
            .collect();
        let rows = u128::from(steps / every) + 1;
        let thin = rows.div_ceil(u128::from(max_rows));
        let memory_every = every.saturating_mul(u64::try_from(thin).unwrap_or(u64::MAX));
        let memory_rows = (steps / memory_every).saturating_add(1);
        let values = memory_rows.min(max_rows) as usize * columns.len();
        Self {
            fills,
            every,
            memory_every,
            row: Vec::with_capacity(columns.len()),
            trace: Trace {
                values: Vec::with_capacity(values),
                columns,
            },
            sink: None,
            error: None,
        }
    }

    /// This recorder, also streaming every kept row to `sink` (whose
    /// [`TraceSink::begin`] is called now).
    pub fn with_sink<'t>(self, sink: &'t mut dyn TraceSink) -> TraceRecorder<'t> {
        let error = sink.begin(&self.trace.columns).err();
        TraceRecorder {
            fills: self.fills,
            every: self.every,
            memory_every: self.memory_every,
            row: self.row,
            trace: self.trace,
            sink: Some(sink),
            error,
        }
    }

    /// Physics steps between two rows of the in-memory copy (a multiple of
    /// the trace's own `every`; see [`MAX_MEMORY_ROWS`]).
    pub fn memory_every(&self) -> u64 {
        self.memory_every
    }

    /// The in-memory copy of the trace recorded so far, once the sink (if
    /// any) is finished; the sink's first error otherwise.
    pub fn finish(mut self) -> std::io::Result<Trace> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        if let Some(sink) = self.sink.as_mut() {
            sink.finish()?;
        }
        Ok(self.trace)
    }
}

impl Recorder for TraceRecorder<'_> {
    fn record(&mut self, view: &StepView) {
        if !view.step.is_multiple_of(self.every) || self.error.is_some() {
            return;
        }
        self.row.clear();
        for fill in &self.fills {
            fill(view, &mut self.row);
        }
        view.controller.trace_values(&mut self.row);
        debug_assert_eq!(
            self.row.len(),
            self.trace.columns.len(),
            "a trace group filled a different number of values than it names"
        );
        if let Some(sink) = self.sink.as_mut()
            && let Err(e) = sink.row(&self.row)
        {
            self.error = Some(e);
        }
        if view.step.is_multiple_of(self.memory_every) {
            self.trace.values.extend_from_slice(&self.row);
        }
    }

    fn failed(&self) -> bool {
        self.error.is_some()
    }
}
