//! The results table (`results.csv`, `results.jsonl`): one row per run in
//! canonical order, read back from each run's `summary.json` (written with
//! round-trip floats), so a row is the same whether its run was made by this
//! process, by another shard or by an earlier, killed sweep.
//!
//! Columns: `run_id`, `base`, every swept key, `status`, `health`,
//! `health.problems`, then the [`HEADLINE`] metrics named by their path in
//! `summary.json` and read through the typed summary ([`SummaryFile`]), so a
//! renamed field is a compile error, not an empty column. No column holds a path, a time stamp, a host or a shard,
//! and `wall_time_s` is left out, so the table of a sweep is bit-identical
//! on every repeat.

use serde_json::Value as Json;

use super::plan::{Plan, PlannedRun};
use crate::metrics::{Channel, ChannelMetrics};
use crate::report::{RunStatus, SummaryFile};
use crate::sim::RunSummary;

/// Which way a metric gets worse.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Worse {
    /// Larger is worse (errors, fractions).
    Higher,
    /// Smaller is worse (manipulability).
    Lower,
}

/// A headline metric's value in a run's summary (`None` when null).
pub type Read = fn(&RunSummary) -> Option<f64>;

/// A statistic of one channel of a summary.
fn channel(s: &RunSummary, c: Channel, stat: fn(&ChannelMetrics) -> Option<f64>) -> Option<f64> {
    s.metrics.get(c).and_then(stat)
}

/// A number of `summary.json` as its reader gets it: null (a NaN or an
/// infinity written) is none.
fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// The headline metrics: the path in `summary.json` (the column's name),
/// how it is read, and which way is worse.
pub const HEADLINE: [(&str, Read, Worse); 6] = [
    (
        "metrics.Fy.max_abs_error_after_transient_pct",
        |s| channel(s, Channel::Fy, |m| m.max_abs_error_after_transient_pct),
        Worse::Higher,
    ),
    (
        "metrics.Fy.max_abs_error_late_pct",
        |s| channel(s, Channel::Fy, |m| m.max_abs_error_late_pct),
        Worse::Higher,
    ),
    (
        "metrics.Mx.max_abs_error_after_transient",
        |s| channel(s, Channel::Mx, |m| m.max_abs_error_after_transient),
        Worse::Higher,
    ),
    (
        "metrics.z.max_abs_error",
        |s| channel(s, Channel::Z, |m| finite(m.max_abs_error)),
        Worse::Higher,
    ),
    (
        "contact_loss_fraction",
        |s| s.contact_loss_fraction,
        Worse::Higher,
    ),
    (
        "min_manipulability",
        |s| finite(s.min_manipulability),
        Worse::Lower,
    ),
];

/// One row of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The run's id.
    pub run_id: String,
    /// The base as written in the sweep file.
    pub base: String,
    /// The swept values, in [`Plan::keys`] order.
    pub values: Vec<toml::Value>,
    /// `ok`, or `failed` for a run stopped by a run-time error.
    pub status: RunStatus,
    /// Whether the health verdict is ok (`None` when the run has none).
    pub healthy: Option<bool>,
    /// The health problems' kinds.
    pub problems: Vec<String>,
    /// The [`HEADLINE`] metrics (`None` when null or absent).
    pub metrics: Vec<Option<f64>>,
}

impl Row {
    /// The row of `run` from its `summary.json`.
    pub fn new(plan: &Plan, run: &PlannedRun, summary: &SummaryFile) -> Row {
        let health = summary.health();
        Row {
            run_id: run.run_id.clone(),
            base: plan.base_names[run.base].clone(),
            values: run.overrides.iter().map(|o| o.value.clone()).collect(),
            status: summary.status(),
            healthy: Some(health.ok),
            problems: health
                .problems
                .iter()
                .map(|p| p.kind.name().to_string())
                .collect(),
            metrics: HEADLINE
                .iter()
                .map(|(_, read, _)| summary.run().and_then(read))
                .collect(),
        }
    }

    /// Whether the run completed with a healthy verdict.
    pub fn is_good(&self) -> bool {
        self.status == RunStatus::Ok && self.healthy == Some(true)
    }

    /// The `health` column: `ok`, `unhealthy`, or empty without a verdict.
    pub fn health_text(&self) -> &'static str {
        match self.healthy {
            Some(true) => "ok",
            Some(false) => "unhealthy",
            None => "",
        }
    }
}

/// The table's header.
pub fn header(plan: &Plan) -> Vec<String> {
    let mut h = vec!["run_id".to_string(), "base".to_string()];
    h.extend(plan.keys.iter().cloned());
    h.extend(["status", "health", "health.problems"].map(String::from));
    h.extend(HEADLINE.iter().map(|(p, _, _)| p.to_string()));
    h
}

/// A swept value as a CSV cell: a string bare, anything else as TOML.
pub fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        v => v.to_string(),
    }
}

/// A number as JSON writes it (shortest round-trip), empty for none.
fn number_text(v: Option<f64>) -> String {
    v.map(|x| Json::from(x).to_string()).unwrap_or_default()
}

/// `results.csv`.
pub fn to_csv(plan: &Plan, rows: &[Row]) -> Result<Vec<u8>, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header(plan))?;
    for r in rows {
        let mut cells = vec![r.run_id.clone(), r.base.clone()];
        cells.extend(r.values.iter().map(value_text));
        cells.push(r.status.to_string());
        cells.push(r.health_text().to_string());
        cells.push(r.problems.join(";"));
        cells.extend(r.metrics.iter().map(|m| number_text(*m)));
        w.write_record(cells)?;
    }
    w.into_inner().map_err(|e| e.into_error().into())
}

/// A TOML value as JSON.
fn toml_to_json(v: &toml::Value) -> Json {
    serde_json::to_value(v).unwrap_or(Json::Null)
}

/// `results.jsonl`: one object per row, keys in the column order.
pub fn to_jsonl(plan: &Plan, rows: &[Row]) -> String {
    let header = header(plan);
    let mut out = String::new();
    for r in rows {
        let mut cells: Vec<Json> = vec![r.run_id.clone().into(), r.base.clone().into()];
        cells.extend(r.values.iter().map(toml_to_json));
        cells.push(r.status.as_str().into());
        cells.push(match r.healthy {
            Some(_) => r.health_text().into(),
            None => Json::Null,
        });
        cells.push(r.problems.clone().into());
        cells.extend(r.metrics.iter().map(|m| m.map_or(Json::Null, Json::from)));
        let fields: Vec<String> = header
            .iter()
            .zip(cells)
            .map(|(k, v)| format!("{}:{}", Json::from(k.as_str()), v))
            .collect();
        out.push('{');
        out.push_str(&fields.join(","));
        out.push_str("}\n");
    }
    out
}
