//! Measurement: our number for every row of the paper's results table, its
//! verdict, the headline numbers of every run and the convergence check,
//! all read from the runs' summaries and traces.

use serde::{Deserialize, Serialize};

use crate::control::impedance::ImpedanceMode;
use crate::metrics::{Channel, ChannelMetrics};
use crate::report::RunStatus;
use crate::sim::health::ProblemKind;
use crate::sim::{RunOutput, RunSummary};
use crate::task::Reference;

use super::RunRecord;
use super::cases::{Config, Measure, PAPER_CASES, PAPER_END_S, RowSpec};
use super::spikes::{Spike, excluding_spikes};

/// How a row of the paper's table compares with ours, on magnitudes
/// (within a factor 3 either way is a reproduction).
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

/// One number of the paper's results table against ours.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Row of the paper's Section 6 results table (1-based).
    pub notes_row: usize,
    /// The case (scenario file stem).
    pub case: String,
    /// The configuration (`paper` or `tuned`).
    pub config: Config,
    /// The impedance mode of the run.
    pub mode: ImpedanceMode,
    /// The quantity as the paper's table names it.
    pub quantity: String,
    /// The channel (`x` .. `Mz`).
    pub channel: String,
    /// The window and statistic our number is measured over.
    pub window: String,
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
    /// The whole run's max |error| in the same unit (for a spike row, the
    /// peak minus the reference), for comparison.
    pub whole_run_peak: Option<f64>,
    /// `reproduced`, `better`, `worse`, `failed` or `not comparable`.
    pub verdict: Verdict,
    /// Why it is not judged or not measurable, when it is not a plain comparison.
    pub reason: Option<String>,
    /// The spikes left out (rows "excluding spikes" only).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub spikes: Vec<Spike>,
}

/// The headline numbers of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunLine {
    /// The case (scenario file stem).
    pub case: String,
    /// The configuration.
    pub config: Config,
    /// The impedance mode, with ` (dt/2)` for the half-step run.
    pub mode: String,
    /// Physics step (s).
    pub dt: f64,
    /// `ok` or `failed`.
    pub status: RunStatus,
    /// The health verdict: `ok` or the problem kinds (`run_failed` first
    /// for a failed run).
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
            Statistic::MaxAbsError | Statistic::FinalError | Statistic::MaxAfterTransient => false,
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

/// A trace channel's times (s) and errors `value - reference` (for the
/// posture the `_ref` columns are 0 and the value is the rotation-vector
/// error itself).
pub(super) fn error_series(output: &RunOutput, channel: &str) -> Option<(Vec<f64>, Vec<f64>)> {
    let t = output.trace.column("t")?;
    let v = output.trace.column(channel)?;
    let r = output.trace.column(&format!("{channel}_ref"))?;
    let e = v.iter().zip(&r).map(|(v, r)| v - r).collect();
    Some((t, e))
}

/// The largest `value - reference` of a trace channel and its time:
/// `(t (s), e)`.
pub(super) fn peak_above_reference(output: &RunOutput, channel: &str) -> Option<(f64, f64)> {
    let (t, e) = error_series(output, channel)?;
    t.into_iter()
        .zip(e)
        .fold(None, |best: Option<(f64, f64)>, (t, e)| {
            if best.is_none_or(|(_, b)| e > b) {
                Some((t, e))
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
better below (a different regime, not a reproduction), worse above, failed when the run failed or the window is empty. \
Each row is measured over the window the paper's sentence implies (docs/paper-readings.md, Section 6): \
its maximum errors over the whole run from t = 0; the fixed impedance's oscillation (Section 6.1) as the max |error| over 0.5-0.8 s; \
'excluding spikes' (Section 6.2) as the max |error| from t = 0 leaving out spikes, excursions shorter than 20 ms that take \
at most 5 % of the run together, each listed beside its row; a spike's height as the peak minus the reference; \
position errors at 0.8 s as |error| / |reference| at the end of the run. The y position at 0.8 s is not comparable: \
ours is the wall's compression F/K_w on the force-controlled axis, the paper's is not.";

/// The run of case `key` ([`Config::key`]) in `mode` (at half the step when `half`).
pub(super) fn find<'r>(
    runs: &'r [RunRecord],
    key: &str,
    mode: ImpedanceMode,
    half: bool,
) -> Option<&'r RunRecord> {
    runs.iter()
        .find(|r| r.case == key && r.mode == mode && r.half_step == half)
}

/// A row of `spec` for `case` in `config` with no number yet: verdict `verdict`.
fn blank_row(
    spec: &RowSpec,
    config: Config,
    case: &str,
    verdict: Verdict,
    reason: Option<String>,
) -> Row {
    Row {
        notes_row: spec.notes_row,
        case: case.to_string(),
        config,
        mode: spec.mode,
        quantity: spec.quantity.to_string(),
        channel: spec.channel.to_string(),
        window: spec.measure.describe().to_string(),
        unit: spec.unit.to_string(),
        paper: spec.paper,
        paper_text: spec.paper_text.to_string(),
        ours: None,
        at_s: None,
        whole_run_peak: None,
        verdict,
        reason,
        spikes: Vec::new(),
    }
}

/// The row of `spec` for a case that was not run.
pub(super) fn unmeasured_row(spec: &RowSpec, config: Config, case: &str) -> Row {
    blank_row(
        spec,
        config,
        case,
        Verdict::Failed,
        Some("the case was not run".into()),
    )
}

/// What a row's measurement found: our number, when it occurs, the spikes
/// left out.
struct Measured {
    value: f64,
    at_s: Option<f64>,
    spikes: Vec<Spike>,
}

/// Why a completed run gives no number for a row (the row's `reason`).
#[derive(Debug, thiserror::Error)]
enum Unmeasurable {
    /// The row is read at the paper's end time, which the run does not end at.
    #[error("the run ends at {end_s} s, not at the paper's {PAPER_END_S} s")]
    EndsOffPaper {
        /// The run's end (s).
        end_s: f64,
    },
    /// The summary has no such statistic for the channel.
    #[error("summary.json has no {key} for {channel}")]
    NoStatistic {
        /// The statistic's key in `summary.json`.
        key: &'static str,
        /// The channel.
        channel: &'static str,
    },
    /// The run ends before the late window does.
    #[error("the run ends at {end_s} s, before the late window {window_s:?} s ends")]
    EndsBeforeLateWindow {
        /// The run's end (s).
        end_s: f64,
        /// `metrics.late_window_s` (s).
        window_s: [f64; 2],
    },
    /// The channel's reference is zero: no percentage of it.
    #[error("{channel} has no target for a percentage")]
    NoTarget {
        /// The channel.
        channel: &'static str,
    },
    /// The trace has no column of the channel.
    #[error("the trace has no {channel} column")]
    NoColumn {
        /// The channel.
        channel: &'static str,
    },
    /// The channel's error series is not finite, or too short for the spike rule.
    #[error("the {channel} error is not finite or too short")]
    NotFinite {
        /// The channel.
        channel: &'static str,
    },
}

/// Our number of one row in one run of case `stem` in `config`.
pub(super) fn measure_row(spec: &RowSpec, config: Config, stem: &str, record: &RunRecord) -> Row {
    let mut row = blank_row(spec, config, stem, Verdict::Failed, None);
    let Some(output) = record.outcome.completed() else {
        row.reason = record.failure().map(|e| format!("run failed: {e}"));
        return row;
    };
    let s = &output.summary;
    let m = &record.scenario.metrics();
    let channel = spec.channel;
    // Percentages are of |reference| at the end, as `summary.json`'s `_pct`.
    let scale = if spec.measure.is_pct() {
        output
            .trace
            .column(&format!("{channel}_ref"))
            .and_then(|r| r.last().copied())
            .filter(|r| *r != 0.0)
            .map(|r| 100.0 / r.abs())
    } else {
        Some(1.0)
    };
    let whole = |statistic: Statistic| stat(s, channel, statistic);
    row.whole_run_peak = if matches!(
        spec.measure,
        Measure::PeakAboveReference | Measure::PeakAboveReferencePct
    ) {
        peak_above_reference(output, channel).map(|(_, e)| e * scale.unwrap_or(f64::NAN))
    } else if spec.measure.is_pct() {
        whole(Statistic::MaxAbsErrorPct)
    } else {
        whole(Statistic::MaxAbsError)
    };
    let measured: Result<Measured, Unmeasurable> = match spec.measure {
        Measure::FinalPctOfReference | Measure::FinalNotComparable => {
            if (s.sim_time_s - PAPER_END_S).abs() > 1e-9 {
                Err(Unmeasurable::EndsOffPaper {
                    end_s: s.sim_time_s,
                })
            } else {
                let reference = record
                    .scenario
                    .reference()
                    .at(s.sim_time_s)
                    .pose
                    .translation;
                let idx = ["x", "y", "z"]
                    .iter()
                    .position(|c| *c == channel)
                    .expect("a position channel");
                let e = whole(Statistic::FinalError).unwrap_or(f64::NAN);
                Ok(Measured {
                    value: e.abs() / reference[idx].abs() * 100.0,
                    at_s: Some(s.sim_time_s),
                    spikes: Vec::new(),
                })
            }
        }
        Measure::MaxWholeRun | Measure::MaxWholeRunPct => {
            let key = if spec.measure.is_pct() {
                Statistic::MaxAbsErrorPct
            } else {
                Statistic::MaxAbsError
            };
            whole(key)
                .map(|value| Measured {
                    value,
                    at_s: s
                        .metrics
                        .get(Channel::from_name(channel).expect("a known channel"))
                        .map(|c| c.t_of_max_abs_error),
                    spikes: Vec::new(),
                })
                .ok_or(Unmeasurable::NoStatistic {
                    key: key.key(),
                    channel,
                })
        }
        Measure::LateMaxPct => {
            if s.sim_time_s + 1e-9 < m.late_window_s[1] {
                Err(Unmeasurable::EndsBeforeLateWindow {
                    end_s: s.sim_time_s,
                    window_s: m.late_window_s,
                })
            } else {
                whole(Statistic::MaxLatePct)
                    .map(|value| Measured {
                        value,
                        at_s: None,
                        spikes: Vec::new(),
                    })
                    .ok_or(Unmeasurable::NoTarget { channel })
            }
        }
        Measure::MaxExcludingSpikes | Measure::MaxExcludingSpikesPct => {
            let k = scale.unwrap_or(f64::NAN);
            match error_series(output, channel) {
                None => Err(Unmeasurable::NoColumn { channel }),
                Some((t, e)) => excluding_spikes(&t, &e)
                    .map(|r| Measured {
                        value: r.max_abs * k,
                        at_s: None,
                        spikes: r
                            .spikes
                            .into_iter()
                            .map(|sp| Spike {
                                height: sp.height * k,
                                ..sp
                            })
                            .collect(),
                    })
                    .ok_or(Unmeasurable::NotFinite { channel }),
            }
        }
        Measure::PeakAboveReference | Measure::PeakAboveReferencePct => {
            peak_above_reference(output, channel)
                .map(|(t, e)| Measured {
                    value: e * scale.unwrap_or(f64::NAN),
                    at_s: Some(t),
                    spikes: Vec::new(),
                })
                .ok_or(Unmeasurable::NoColumn { channel })
        }
    };
    match measured {
        Ok(found) => {
            row.ours = Some(found.value);
            row.at_s = found.at_s;
            row.spikes = found.spikes;
            row.verdict = if spec.measure == Measure::FinalNotComparable {
                row.reason = Some(
                    "ours is the wall's compression F/K_w on the force-controlled axis; the paper's is not".into(),
                );
                Verdict::NotComparable
            } else {
                verdict(found.value, spec.paper)
            };
        }
        Err(reason) => {
            row.verdict = Verdict::Failed;
            row.reason = Some(reason.to_string());
        }
    }
    row
}

/// The headline numbers of a run.
pub(super) fn run_line(r: &RunRecord) -> RunLine {
    let s = r.summary();
    let g = |c: &str, k: Statistic| s.and_then(|s| stat(s, c, k));
    RunLine {
        case: r.stem.to_string(),
        config: r.config,
        mode: if r.half_step {
            format!("{} (dt/2)", r.mode)
        } else {
            r.mode.to_string()
        },
        dt: r.scenario.physics().dt,
        status: if s.is_some() {
            RunStatus::Ok
        } else {
            RunStatus::Failed
        },
        error: r.failure(),
        // A failed run's verdict is its partial summary's (`run_failed` first).
        health: Some(r.outcome.output().map(|o| &o.summary).map_or_else(
            || ProblemKind::RunFailed.name().into(),
            |s| s.health.verdict(),
        )),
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
                if let Some(e) = r.failure() {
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
        dt: a.map_or(f64::NAN, |r| r.scenario.physics().dt),
        half_dt: b.map_or(f64::NAN, |r| r.scenario.physics().dt),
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
