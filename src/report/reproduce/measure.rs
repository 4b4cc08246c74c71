//! Measurement: our number for every row of the paper's results table, its
//! verdict, the headline numbers of every run and the convergence check,
//! all read from the runs' summaries and traces.

use serde::{Deserialize, Serialize};

use crate::control::impedance::ImpedanceMode;
use crate::metrics::{Channel, ChannelMetrics};
use crate::sim::{RunOutput, RunSummary};
use crate::task::Reference;

use super::RunRecord;
use super::cases::{Measure, PAPER_CASES, PAPER_END_S, RowSpec};

/// How a row of the paper's table compares with ours, on magnitudes
/// (issue 9): within a factor 3 either way is a reproduction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Verdict {
    /// |paper|/3 <= |ours| <= 3 |paper|.
    #[serde(rename = "reproduced")]
    Reproduced,
    /// |ours| < |paper|/3: a different (better) regime, not a reproduction.
    #[serde(rename = "better")]
    Better,
    /// |ours| > 3 |paper|.
    #[serde(rename = "worse")]
    Worse,
    /// The run failed, the window is empty, or our number is not finite.
    #[serde(rename = "failed")]
    Failed,
    /// The two numbers measure different things (the row says why).
    #[serde(rename = "not comparable")]
    NotComparable,
}

/// The factor either way within which a number is reproduced.
pub const REPRODUCED_FACTOR: f64 = 3.0;

impl Verdict {
    /// The verdict as the report writes it.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Reproduced => "reproduced",
            Verdict::Better => "better",
            Verdict::Worse => "worse",
            Verdict::Failed => "failed",
            Verdict::NotComparable => "not comparable",
        }
    }

    /// Whether the row reaches the paper's figure (reproduced or better).
    pub fn reaches(self) -> bool {
        matches!(self, Verdict::Reproduced | Verdict::Better)
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl PartialEq<&str> for Verdict {
    fn eq(&self, other: &&str) -> bool {
        self.as_str() == *other
    }
}

/// Whether a run finished.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RunStatus {
    /// The run reached the end of its scenario.
    Ok,
    /// The run stopped with an error.
    Failed,
}

impl RunStatus {
    /// The status as the report writes it.
    pub fn as_str(self) -> &'static str {
        match self {
            RunStatus::Ok => "ok",
            RunStatus::Failed => "failed",
        }
    }
}

impl std::fmt::Display for RunStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl PartialEq<&str> for RunStatus {
    fn eq(&self, other: &&str) -> bool {
        self.as_str() == *other
    }
}

/// One number of the paper's results table against ours.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Row of the paper's Section 6 results table (1-based).
    pub notes_row: usize,
    /// The case (scenario file stem).
    pub case: String,
    /// The impedance mode of the run.
    pub mode: ImpedanceMode,
    /// The quantity as the paper's table names it.
    pub quantity: String,
    /// The channel (`x` .. `Mz`).
    pub channel: String,
    /// How our number is measured.
    pub measure: String,
    /// Unit of `paper` and `ours`.
    pub unit: String,
    /// The paper's figure (signed as the paper gives it).
    pub paper: f64,
    /// The paper's figure as written.
    pub paper_text: String,
    /// Our number (null when not measured).
    pub ours: Option<f64>,
    /// When our number occurs (s), where defined.
    pub at_s: Option<f64>,
    /// The whole run's max |error| in the same unit, for comparison (null
    /// where it does not apply).
    pub whole_run_max: Option<f64>,
    /// `reproduced`, `better`, `worse`, `failed` or `not comparable`.
    pub verdict: Verdict,
    /// Why it is not met or not measurable, when it is not a plain comparison.
    pub reason: Option<String>,
}

/// The headline numbers of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunLine {
    /// The case.
    pub case: String,
    /// The impedance mode, with ` (dt/2)` for the half-step run.
    pub mode: String,
    /// Physics step (s).
    pub dt: f64,
    /// `ok` or `failed`.
    pub status: RunStatus,
    /// The health verdict: `ok` or the problem kinds (null for a failed run).
    #[serde(default)]
    pub health: Option<String>,
    /// The failure's message.
    pub error: Option<String>,
    /// Simulated time (s).
    pub sim_time_s: Option<f64>,
    /// Wall-clock time of the run's loop (s).
    pub wall_time_s: Option<f64>,
    /// Fy max |error| after the transient (% of target).
    pub fy_max_after_transient_pct: Option<f64>,
    /// Fy 99th percentile |error| after the transient (% of target).
    pub fy_p99_after_transient_pct: Option<f64>,
    /// Fy max |error| in the late window (% of target).
    pub fy_late_max_pct: Option<f64>,
    /// Mx max |error| after the transient (N m).
    pub mx_max_after_transient: Option<f64>,
    /// Mz max |error| after the transient (N m).
    pub mz_max_after_transient: Option<f64>,
    /// x error at the end (m).
    pub x_final_error: Option<f64>,
    /// Fraction of steps after first contact with no contact.
    pub contact_loss_fraction: Option<f64>,
    /// Fraction of steps with clipped torques.
    pub torque_saturation_fraction: Option<f64>,
}

/// One headline metric at the step and at half the step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConvergenceRow {
    /// Channel.
    pub channel: String,
    /// Statistic key of `summary.json`.
    pub statistic: String,
    /// Unit.
    pub unit: String,
    /// At the scenario's step.
    pub at_dt: Option<f64>,
    /// At half the step.
    pub at_half_dt: Option<f64>,
    /// `at_half_dt - at_dt`.
    pub change: Option<f64>,
    /// `change / |at_dt|`.
    pub relative_change: Option<f64>,
}

/// The convergence check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Convergence {
    /// The case and mode.
    pub case: String,
    /// Physics step of the reference run (s).
    pub dt: f64,
    /// Physics step of the refined run (s).
    pub half_dt: f64,
    /// Failure messages of either run.
    pub errors: Vec<String>,
    /// The headline metrics.
    pub rows: Vec<ConvergenceRow>,
}

/// A statistic of a channel's error, as `summary.json` names it (the fields
/// of [`ChannelMetrics`] the report reads).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Statistic {
    /// `max_abs_error`.
    MaxAbsError,
    /// `max_abs_error_pct`.
    MaxAbsErrorPct,
    /// `final_error`.
    FinalError,
    /// `max_abs_error_after_transient`.
    MaxAfterTransient,
    /// `max_abs_error_after_transient_pct`.
    MaxAfterTransientPct,
    /// `p99_abs_error_after_transient`.
    P99AfterTransient,
    /// `p99_abs_error_after_transient_pct`.
    P99AfterTransientPct,
    /// `max_abs_error_late_pct`.
    MaxLatePct,
}

impl Statistic {
    /// The statistic's key in `summary.json`.
    pub(super) fn key(self) -> &'static str {
        match self {
            Statistic::MaxAbsError => "max_abs_error",
            Statistic::MaxAbsErrorPct => "max_abs_error_pct",
            Statistic::FinalError => "final_error",
            Statistic::MaxAfterTransient => "max_abs_error_after_transient",
            Statistic::MaxAfterTransientPct => "max_abs_error_after_transient_pct",
            Statistic::P99AfterTransient => "p99_abs_error_after_transient",
            Statistic::P99AfterTransientPct => "p99_abs_error_after_transient_pct",
            Statistic::MaxLatePct => "max_abs_error_late_pct",
        }
    }

    /// Whether the statistic is a percentage of the target.
    fn is_pct(self) -> bool {
        match self {
            Statistic::MaxAbsErrorPct
            | Statistic::MaxAfterTransientPct
            | Statistic::P99AfterTransientPct
            | Statistic::MaxLatePct => true,
            Statistic::MaxAbsError
            | Statistic::FinalError
            | Statistic::MaxAfterTransient
            | Statistic::P99AfterTransient => false,
        }
    }

    /// The statistic of `m`; null, as in `summary.json`, when it is absent
    /// or not finite.
    fn of(self, m: &ChannelMetrics) -> Option<f64> {
        match self {
            Statistic::MaxAbsError => Some(m.max_abs_error),
            Statistic::MaxAbsErrorPct => m.max_abs_error_pct,
            Statistic::FinalError => Some(m.final_error),
            Statistic::MaxAfterTransient => m.max_abs_error_after_transient,
            Statistic::MaxAfterTransientPct => m.max_abs_error_after_transient_pct,
            Statistic::P99AfterTransient => m.p99_abs_error_after_transient,
            Statistic::P99AfterTransientPct => m.p99_abs_error_after_transient_pct,
            Statistic::MaxLatePct => m.max_abs_error_late_pct,
        }
        .filter(|v| v.is_finite())
    }
}

/// A statistic of a channel of a summary (null for an unknown channel).
pub(super) fn stat(summary: &RunSummary, channel: &str, statistic: Statistic) -> Option<f64> {
    summary
        .metrics
        .get(Channel::from_name(channel)?)
        .and_then(|m| statistic.of(m))
}

/// Time (s) of the largest |value - reference| of a trace channel from
/// `from_s` to `to_s`, for channels whose error is that difference
/// (positions, forces, moments; not the posture angles, whose error is a
/// rotation vector).
fn time_of_max_error(output: &RunOutput, channel: &str, from_s: f64, to_s: f64) -> Option<f64> {
    if ["roll", "pitch", "yaw"].contains(&channel) {
        return None;
    }
    let t = output.trace.column("t")?;
    let v = output.trace.column(channel)?;
    let r = output.trace.column(&format!("{channel}_ref"))?;
    let mut best: Option<(f64, f64)> = None;
    for k in 0..t.len() {
        if t[k] < from_s || t[k] > to_s {
            continue;
        }
        let e = (v[k] - r[k]).abs();
        if best.is_none_or(|(_, b)| e > b) {
            best = Some((t[k], e));
        }
    }
    best.map(|(t, _)| t)
}

/// The peak of a trace channel and its time: `(t (s), value)`.
pub(super) fn peak(output: &RunOutput, channel: &str) -> Option<(f64, f64)> {
    let t = output.trace.column("t")?;
    let v = output.trace.column(channel)?;
    t.iter()
        .zip(&v)
        .fold(None, |best: Option<(f64, f64)>, (&t, &v)| {
            if best.is_none_or(|(_, b)| v > b) {
                Some((t, v))
            } else {
                best
            }
        })
}

/// [`Verdict::Reproduced`] when |paper|/3 <= |ours| <= 3 |paper|,
/// [`Verdict::Better`] below, [`Verdict::Worse`] above, [`Verdict::Failed`]
/// when either number is not finite.
pub fn verdict(ours: f64, paper: f64) -> Verdict {
    if !ours.is_finite() || !paper.is_finite() {
        return Verdict::Failed;
    }
    let (a, p) = (ours.abs(), paper.abs());
    if a < p / REPRODUCED_FACTOR {
        Verdict::Better
    } else if a > p * REPRODUCED_FACTOR {
        Verdict::Worse
    } else {
        Verdict::Reproduced
    }
}

/// The rule the verdicts follow, for the report.
pub(super) const RULE: &str = "A row is reproduced when |paper|/3 <= |ours| <= 3 |paper| (a '~' figure taken at face value), \
better below, worse above, failed when the run failed or the window is empty. \
Paper maxima are compared with our max |error| after the transient window (the first \
metrics.transient_s = 0.05 s of contact; the whole run's max is shown beside), 'excluding spikes' \
with the 99th percentile of |error| after the transient, a spike's height with the signal's \
peak, and position errors at 0.8 s with |error| / |reference| at the end of the run.";

/// The run of `case` in `mode` (at half the step when `half`).
pub(super) fn find<'r>(
    runs: &'r [RunRecord],
    case: &str,
    mode: ImpedanceMode,
    half: bool,
) -> Option<&'r RunRecord> {
    runs.iter()
        .find(|r| r.case == case && r.mode == mode && r.half_step == half)
}

/// A row of `spec` for `case` with no number yet: verdict `verdict`.
fn blank_row(spec: &RowSpec, case: &str, verdict: Verdict, reason: Option<String>) -> Row {
    Row {
        notes_row: spec.notes_row,
        case: case.to_string(),
        mode: spec.mode,
        quantity: spec.quantity.to_string(),
        channel: spec.channel.to_string(),
        measure: spec.measure.describe().to_string(),
        unit: spec.unit.to_string(),
        paper: spec.paper,
        paper_text: spec.paper_text.to_string(),
        ours: None,
        at_s: None,
        whole_run_max: None,
        verdict,
        reason,
    }
}

/// The row of `spec` for a case that was not run.
pub(super) fn unmeasured_row(spec: &RowSpec, case: &str) -> Row {
    blank_row(
        spec,
        case,
        Verdict::Failed,
        Some("the case was not run".into()),
    )
}

/// Our number of one row in one run.
pub(super) fn measure_row(spec: &RowSpec, record: &RunRecord) -> Row {
    let mut row = blank_row(spec, &record.case, Verdict::Failed, None);
    let output = match &record.result {
        Ok(o) => o,
        Err(e) => {
            row.reason = Some(format!("run failed: {e}"));
            return row;
        }
    };
    let s = &output.summary;
    let m = &record.scenario.file.metrics;
    let transient_end = s.first_contact_s.unwrap_or(0.0) + m.transient_s;
    let whole = |statistic: Statistic| stat(s, spec.channel, statistic);
    let missing = |statistic: Statistic| {
        format!(
            "summary.json has no {} for {}",
            statistic.key(),
            spec.channel
        )
    };
    // After the transient: the statistic, and the whole run's max beside it.
    let mut after_transient = |statistic: Statistic, whole_max: Statistic, timed: bool| {
        row.whole_run_max = whole(whole_max);
        whole(statistic)
            .map(|v| {
                let at = timed
                    .then(|| time_of_max_error(output, spec.channel, transient_end, f64::INFINITY))
                    .flatten();
                (v, at)
            })
            .ok_or_else(|| missing(statistic))
    };
    let measured: Result<(f64, Option<f64>), String> = match spec.measure {
        Measure::FinalPctOfReference => {
            if (s.sim_time_s - PAPER_END_S).abs() > 1e-9 {
                Err(format!(
                    "the run ends at {} s, not at the paper's {PAPER_END_S} s",
                    s.sim_time_s
                ))
            } else {
                let reference = record
                    .scenario
                    .reference()
                    .at(s.sim_time_s)
                    .pose
                    .translation;
                let idx = ["x", "y", "z"]
                    .iter()
                    .position(|c| *c == spec.channel)
                    .expect("a position channel");
                let e = whole(Statistic::FinalError).unwrap_or(f64::NAN);
                Ok((e.abs() / reference[idx].abs() * 100.0, Some(s.sim_time_s)))
            }
        }
        Measure::MaxAfterTransient => {
            after_transient(Statistic::MaxAfterTransient, Statistic::MaxAbsError, true)
        }
        Measure::MaxAfterTransientPct => after_transient(
            Statistic::MaxAfterTransientPct,
            Statistic::MaxAbsErrorPct,
            true,
        ),
        Measure::LateMaxPct => {
            if s.sim_time_s + 1e-9 < m.late_window_s[1] {
                Err(format!(
                    "the run ends at {} s, before the late window {:?} s ends",
                    s.sim_time_s, m.late_window_s
                ))
            } else {
                whole(Statistic::MaxLatePct)
                    .map(|v| {
                        (
                            v,
                            time_of_max_error(
                                output,
                                spec.channel,
                                m.late_window_s[0],
                                m.late_window_s[1],
                            ),
                        )
                    })
                    .ok_or_else(|| format!("{} has no target for a percentage", spec.channel))
            }
        }
        Measure::P99AfterTransient => {
            after_transient(Statistic::P99AfterTransient, Statistic::MaxAbsError, false)
        }
        Measure::P99AfterTransientPct => after_transient(
            Statistic::P99AfterTransientPct,
            Statistic::MaxAbsErrorPct,
            false,
        ),
        Measure::Peak => peak(output, spec.channel)
            .map(|(t, v)| (v, Some(t)))
            .ok_or_else(|| format!("the trace has no {} column", spec.channel)),
    };
    match measured {
        Ok((v, at)) => {
            row.ours = Some(v);
            row.at_s = at;
            row.verdict = verdict(v, spec.paper);
        }
        Err(reason) => {
            row.verdict = Verdict::Failed;
            row.reason = Some(reason);
        }
    }
    row
}

/// The headline numbers of a run.
pub(super) fn run_line(r: &RunRecord) -> RunLine {
    let s = r.summary();
    let g = |c: &str, k: Statistic| s.and_then(|s| stat(s, c, k));
    RunLine {
        case: r.case.clone(),
        mode: if r.half_step {
            format!("{} (dt/2)", r.mode)
        } else {
            r.mode.to_string()
        },
        dt: r.scenario.file.physics.dt,
        status: if r.result.is_ok() {
            RunStatus::Ok
        } else {
            RunStatus::Failed
        },
        error: r.result.as_ref().err().cloned(),
        health: s.map(|s| s.health.verdict()),
        sim_time_s: s.map(|s| s.sim_time_s),
        wall_time_s: s.map(|s| s.wall_time_s),
        fy_max_after_transient_pct: g("Fy", Statistic::MaxAfterTransientPct),
        fy_p99_after_transient_pct: g("Fy", Statistic::P99AfterTransientPct),
        fy_late_max_pct: g("Fy", Statistic::MaxLatePct),
        mx_max_after_transient: g("Mx", Statistic::MaxAfterTransient),
        mz_max_after_transient: g("Mz", Statistic::MaxAfterTransient),
        x_final_error: g("x", Statistic::FinalError),
        contact_loss_fraction: s.and_then(|s| s.contact_loss_fraction),
        torque_saturation_fraction: s.map(|s| s.torque_saturation_fraction),
    }
}

/// The headline metrics of the convergence check.
const HEADLINE: [(&str, Statistic); 9] = [
    ("x", Statistic::FinalError),
    ("Fy", Statistic::MaxAfterTransientPct),
    ("Fy", Statistic::P99AfterTransientPct),
    ("Fy", Statistic::MaxLatePct),
    ("Mx", Statistic::MaxAfterTransient),
    ("Mz", Statistic::MaxAfterTransient),
    ("roll", Statistic::MaxAfterTransient),
    ("pitch", Statistic::MaxAfterTransient),
    ("yaw", Statistic::MaxAfterTransient),
];

/// The nominal dynamic case at its step against half the step.
pub(super) fn convergence(runs: &[RunRecord]) -> Convergence {
    let nominal = PAPER_CASES[0].stem;
    let a = find(runs, nominal, ImpedanceMode::Dynamic, false);
    let b = find(runs, nominal, ImpedanceMode::Dynamic, true);
    let mut errors = Vec::new();
    for (r, what) in [(a, "at dt"), (b, "at dt/2")] {
        match r {
            None => errors.push(format!("no run {what}")),
            Some(r) => {
                if let Err(e) = &r.result {
                    errors.push(format!("the run {what} failed: {e}"));
                }
            }
        }
    }
    let (sa, sb) = (
        a.and_then(RunRecord::summary),
        b.and_then(RunRecord::summary),
    );
    let rows = HEADLINE
        .iter()
        .map(|&(c, k)| {
            let va = sa.and_then(|s| stat(s, c, k));
            let vb = sb.and_then(|s| stat(s, c, k));
            let change = va.zip(vb).map(|(a, b)| b - a);
            let unit = if k.is_pct() {
                "%".to_string()
            } else {
                sa.or(sb)
                    .and_then(|s| s.metrics.get(Channel::from_name(c)?))
                    .map(|m| m.unit.clone())
                    .unwrap_or_default()
            };
            ConvergenceRow {
                channel: c.to_string(),
                statistic: k.key().to_string(),
                unit,
                at_dt: va,
                at_half_dt: vb,
                change,
                relative_change: change
                    .zip(va)
                    .and_then(|(d, a)| (a != 0.0).then(|| d / a.abs())),
            }
        })
        .collect();
    Convergence {
        case: format!("{nominal}, dynamic"),
        dt: a.map_or(f64::NAN, |r| r.scenario.file.physics.dt),
        half_dt: b.map_or(f64::NAN, |r| r.scenario.file.physics.dt),
        errors,
        rows,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verdicts_compare_magnitudes() {
        assert_eq!(verdict(0.005, -0.0058), Verdict::Reproduced);
        assert_eq!(verdict(-0.006, -0.0058), Verdict::Reproduced);
        assert_eq!(verdict(2.05, 2.05), Verdict::Reproduced);
        assert_eq!(verdict(0.6, 2.0), Verdict::Better);
        assert_eq!(verdict(7.0, 2.0), Verdict::Worse);
        assert_eq!(verdict(6.0, 2.0), Verdict::Reproduced);
        assert_eq!(verdict(1e-3, 2.05), Verdict::Better);
        assert_eq!(verdict(f64::NAN, 1.0), Verdict::Failed);
    }

    #[test]
    fn verdicts_and_statuses_serialise_as_written() {
        for (v, text) in [
            (Verdict::Reproduced, "\"reproduced\""),
            (Verdict::Better, "\"better\""),
            (Verdict::Worse, "\"worse\""),
            (Verdict::Failed, "\"failed\""),
            (Verdict::NotComparable, "\"not comparable\""),
        ] {
            assert_eq!(serde_json::to_string(&v).unwrap(), text);
            assert_eq!(format!("\"{v}\""), text);
        }
        for (s, text) in [(RunStatus::Ok, "\"ok\""), (RunStatus::Failed, "\"failed\"")] {
            assert_eq!(serde_json::to_string(&s).unwrap(), text);
            assert_eq!(format!("\"{s}\""), text);
        }
    }
}
