//! The trace: one row per kept physics step, its columns described once.
//!
//! [`base_groups`] is the loop's own part of the table: each group names its
//! columns (with unit, frame and meaning) and fills their values from a
//! [`StepView`], so the header, the rows, the README table and
//! `trace.columns.json` cannot disagree. The controller's columns follow
//! ([`crate::control::Controller::trace_columns`]).

use super::{Recorder, StepView};
use crate::columns::{Column, ColumnGroup};
use crate::control::Controller;

/// Fills one group's values from a step, in the group's column order.
type Fill = fn(&StepView, &mut Vec<f64>);

/// The pose and wrench channel names, in the order of the observation.
const POSE: [&str; 6] = ["x", "y", "z", "roll", "pitch", "yaw"];
const WRENCH: [&str; 6] = ["Fx", "Fy", "Fz", "Mx", "My", "Mz"];

/// The loop's own trace columns with the function that fills each group.
pub fn base_groups() -> Vec<(ColumnGroup, Fill)> {
    let refs = |names: [&str; 6]| names.map(|n| format!("{n}_ref"));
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
                POSE,
                "m, deg",
                "world; tool axes",
                "tool origin (centre of the pad's face); `roll pitch yaw`: the rotation vector of `R_ref^T R` in deg (tool axes x, y = pad normal, z), not roll-pitch-yaw angles (`ik --rpy` takes RPY angles)",
            ),
            |v, out| out.extend(&v.observation.measured[..6]),
        ),
        (
            ColumnGroup::new(
                refs(POSE),
                "m, deg",
                "world; tool axes",
                "the references of the six columns above",
            ),
            |v, out| out.extend(&v.observation.reference[..6]),
        ),
        (
            ColumnGroup::new(
                WRENCH,
                "N, N m",
                "tool axes",
                "true wrench the pad exerts on the surface, moment about the tool origin",
            ),
            |v, out| out.extend(&v.observation.measured[6..]),
        ),
        (
            ColumnGroup::new(
                refs(WRENCH),
                "N, N m",
                "tool axes",
                "force and moment references",
            ),
            |v, out| out.extend(&v.observation.reference[6..]),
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
                WRENCH.map(|n| format!("{n}_meas")),
                "N, N m",
                "tool axes",
                "the F/T sensor's reading of the wrench (bias, noise and low-pass of `[contact.sensor]`; the true wrench when ideal)",
            ),
            |v, out| {
                let w = v.world.sensor_reading();
                out.extend(w.force.iter().chain(w.moment.iter()));
            },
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

/// Records every N-th step into a [`Trace`].
pub struct TraceRecorder {
    fills: Vec<Fill>,
    every: u64,
    trace: Trace,
}

/// Most trace values preallocated (2^24 values, 128 MB): the 10 s paper
/// runs fit, longer ones grow their buffer as they go.
pub const MAX_PREALLOCATED_TRACE_VALUES: usize = 1 << 24;

impl TraceRecorder {
    /// A recorder of every `every`-th step (0 counts as 1) of a run of
    /// `steps` physics steps with `controller`.
    pub fn new(controller: &dyn Controller, every: usize, steps: u64) -> Self {
        let every = every.max(1) as u64;
        let (groups, fills): (Vec<ColumnGroup>, Vec<Fill>) = base_groups().into_iter().unzip();
        let columns: Vec<Column> = groups
            .iter()
            .chain(controller.trace_columns().iter())
            .flat_map(|g| g.columns().collect::<Vec<_>>())
            .collect();
        // Preallocate at most MAX_PREALLOCATED_TRACE_VALUES: a huge request
        // grows as it runs instead of reserving its memory up front.
        let rows = (steps / every).saturating_add(1);
        let values = rows
            .saturating_mul(columns.len() as u64)
            .min(MAX_PREALLOCATED_TRACE_VALUES as u64) as usize;
        Self {
            fills,
            every,
            trace: Trace {
                values: Vec::with_capacity(values),
                columns,
            },
        }
    }

    /// The trace recorded so far.
    pub fn finish(self) -> Trace {
        self.trace
    }
}

impl Recorder for TraceRecorder {
    fn record(&mut self, view: &StepView) {
        if view.step % self.every != 0 {
            return;
        }
        let start = self.trace.values.len();
        for fill in &self.fills {
            fill(view, &mut self.trace.values);
        }
        view.controller.trace_values(&mut self.trace.values);
        debug_assert_eq!(
            self.trace.values.len() - start,
            self.trace.columns.len(),
            "a trace group filled a different number of values than it names"
        );
    }
}
