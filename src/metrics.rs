//! Error metrics of a run, computed at every physics step from the true
//! (unfiltered) wrench, for `summary.json`.

use serde::{Deserialize, Serialize};

/// The twelve metric channels: the tool's position and posture and the
/// pad's force and moment, each measured against its reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Channel {
    /// Tool position x (m, world).
    X,
    /// Tool position y (m, world).
    Y,
    /// Tool position z (m, world).
    Z,
    /// Posture error about tool x (deg).
    Roll,
    /// Posture error about tool y (deg).
    Pitch,
    /// Posture error about tool z (deg).
    Yaw,
    /// Force along tool x (N).
    Fx,
    /// Force along tool y (N).
    Fy,
    /// Force along tool z (N).
    Fz,
    /// Moment about tool x (N m).
    Mx,
    /// Moment about tool y (N m).
    My,
    /// Moment about tool z (N m).
    Mz,
}

impl Channel {
    /// Every channel, in the order of `summary.json` and the trace.
    pub const ALL: [Channel; 12] = [
        Channel::X,
        Channel::Y,
        Channel::Z,
        Channel::Roll,
        Channel::Pitch,
        Channel::Yaw,
        Channel::Fx,
        Channel::Fy,
        Channel::Fz,
        Channel::Mx,
        Channel::My,
        Channel::Mz,
    ];

    /// Its name in `summary.json` and `trace.csv` (`Fy`).
    pub fn name(self) -> &'static str {
        match self {
            Channel::X => "x",
            Channel::Y => "y",
            Channel::Z => "z",
            Channel::Roll => "roll",
            Channel::Pitch => "pitch",
            Channel::Yaw => "yaw",
            Channel::Fx => "Fx",
            Channel::Fy => "Fy",
            Channel::Fz => "Fz",
            Channel::Mx => "Mx",
            Channel::My => "My",
            Channel::Mz => "Mz",
        }
    }

    /// The unit of its errors.
    pub fn unit(self) -> &'static str {
        match self {
            Channel::X | Channel::Y | Channel::Z => "m",
            Channel::Roll | Channel::Pitch | Channel::Yaw => "deg",
            Channel::Fx | Channel::Fy | Channel::Fz => "N",
            Channel::Mx | Channel::My | Channel::Mz => "N m",
        }
    }

    /// Its index in [`Channel::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// Whether it is a force or moment (its errors also get percentages).
    pub fn is_wrench(self) -> bool {
        self.index() >= 6
    }

    /// The channel named `name`, if any.
    pub fn from_name(name: &str) -> Option<Channel> {
        Channel::ALL.into_iter().find(|c| c.name() == name)
    }
}

impl std::fmt::Display for Channel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Metric windows: the scenario's `[metrics]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MetricsParams {
    /// Length of the transient window after first contact that the
    /// `_after_transient` statistics leave out (s, default 0.05).
    pub transient_s: f64,
    /// The late window `[start, end]` of `max_abs_error_late` (s, default [0.5, 0.8]).
    pub late_window_s: [f64; 2],
}

impl Default for MetricsParams {
    fn default() -> Self {
        Self {
            transient_s: 0.05,
            late_window_s: [0.5, 0.8],
        }
    }
}

/// The statistics of one channel's error `e(t) = value - reference`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelMetrics {
    /// Whether the controller controls this channel (position/posture on its
    /// position axes, force/moment on its force axes).
    pub controlled: bool,
    /// Unit of the errors below.
    pub unit: String,
    /// max |e| over the run.
    pub max_abs_error: f64,
    /// sqrt(mean e^2) over the run.
    pub rms_error: f64,
    /// e at the last step.
    pub final_error: f64,
    /// Time of max |e| (s).
    pub t_of_max_abs_error: f64,
    /// max |e| after the transient window (from first contact + transient_s);
    /// null when the run ends inside the window.
    pub max_abs_error_after_transient: Option<f64>,
    /// 99th percentile of |e| after the transient window.
    pub p99_abs_error_after_transient: Option<f64>,
    /// max |e| over the late window; null when the run does not reach it.
    pub max_abs_error_late: Option<f64>,
    /// The same five statistics as a percentage of |reference| (forces and
    /// moments with a non-zero target only; null otherwise).
    pub max_abs_error_pct: Option<f64>,
    /// See `max_abs_error_pct`.
    pub final_error_pct: Option<f64>,
    /// See `max_abs_error_pct`.
    pub max_abs_error_after_transient_pct: Option<f64>,
    /// See `max_abs_error_pct`.
    pub p99_abs_error_after_transient_pct: Option<f64>,
    /// See `max_abs_error_pct`.
    pub max_abs_error_late_pct: Option<f64>,
}

/// Collects one channel's samples.
#[derive(Debug, Clone, Default)]
pub struct ChannelRecorder {
    t: Vec<f64>,
    e: Vec<f64>,
    target: f64,
}

impl ChannelRecorder {
    /// An empty recorder with room for `samples` samples.
    pub fn with_capacity(samples: usize) -> Self {
        Self {
            t: Vec::with_capacity(samples),
            e: Vec::with_capacity(samples),
            target: 0.0,
        }
    }

    /// Records the error `e` at time `t` (s); `target` is the reference value
    /// (only its magnitude at the last sample is used for `_pct`).
    pub fn push(&mut self, t: f64, e: f64, target: f64) {
        self.t.push(t);
        self.e.push(e);
        self.target = target;
    }

    /// The first time (s) at or after `from_t` where |e| exceeds `pct` % of
    /// |reference| (the last reference, as `_pct` uses); None if never.
    pub fn first_time_above_pct(&self, pct: f64, from_t: f64) -> Option<f64> {
        let limit = self.target.abs() * pct / 100.0;
        self.t
            .iter()
            .zip(&self.e)
            .find(|&(&t, &e)| t >= from_t && (e.is_nan() || e.abs() > limit))
            .map(|(&t, _)| t)
    }

    /// The statistics. `transient_end` is the first time (s) counted as after
    /// the transient; `pct` says whether percentages are reported.
    pub fn finish(
        &self,
        controlled: bool,
        unit: &str,
        transient_end: f64,
        late: [f64; 2],
        pct: bool,
    ) -> ChannelMetrics {
        let abs: Vec<f64> = self.e.iter().map(|e| e.abs()).collect();
        let (mut imax, mut max) = (0usize, 0.0f64);
        for (i, &a) in abs.iter().enumerate() {
            if a > max {
                max = a;
                imax = i;
            }
        }
        let rms = (self.e.iter().map(|e| e * e).sum::<f64>() / self.e.len().max(1) as f64).sqrt();
        let after: Vec<f64> = self
            .t
            .iter()
            .zip(&abs)
            .filter(|&(&t, _)| t >= transient_end)
            .map(|(_, &a)| a)
            .collect();
        // Empty windows (a run shorter than them) give None: null in JSON.
        let max_of = |it: &mut dyn Iterator<Item = f64>| it.reduce(f64::max);
        let late_max = max_of(
            &mut self
                .t
                .iter()
                .zip(&abs)
                .filter(|&(&t, _)| t >= late[0] && t <= late[1])
                .map(|(_, &a)| a),
        );
        let after_max = max_of(&mut after.iter().copied());
        let p99 = percentile(after, 0.99);
        let final_error = self.e.last().copied().unwrap_or(0.0);
        let scale = if pct && self.target != 0.0 {
            Some(100.0 / self.target.abs())
        } else {
            None
        };
        let p = |v: f64| scale.map(|s| v * s);
        let po = |v: Option<f64>| v.and_then(p);
        ChannelMetrics {
            controlled,
            unit: unit.to_string(),
            max_abs_error: max,
            rms_error: rms,
            final_error,
            t_of_max_abs_error: self.t.get(imax).copied().unwrap_or(0.0),
            max_abs_error_after_transient: after_max,
            p99_abs_error_after_transient: p99,
            max_abs_error_late: late_max,
            max_abs_error_pct: p(max),
            final_error_pct: p(final_error),
            max_abs_error_after_transient_pct: po(after_max),
            p99_abs_error_after_transient_pct: po(p99),
            max_abs_error_late_pct: po(late_max),
        }
    }
}

/// The `q`-quantile of `values` (nearest rank; None for an empty set).
fn percentile(mut values: Vec<f64>, q: f64) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let rank = ((q * values.len() as f64).ceil() as usize).clamp(1, values.len());
    Some(*values.select_nth_unstable_by(rank - 1, f64::total_cmp).1)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RMS against its closed form (N).
    const RMS_TOL_N: f64 = 1e-15;

    #[test]
    fn statistics_of_a_known_signal() {
        let mut rec = ChannelRecorder::default();
        // e = 1 for t < 0.1 (transient), then 0.5, with one late spike of -0.7 at t = 0.6.
        for k in 0..=80 {
            let t = k as f64 * 0.01;
            let e = if t < 0.1 {
                1.0
            } else if (t - 0.6).abs() < 1e-9 {
                -0.7
            } else {
                0.5
            };
            rec.push(t, e, 10.0);
        }
        let m = rec.finish(true, "N", 0.1, [0.5, 0.8], true);
        assert_eq!(m.max_abs_error, 1.0);
        assert_eq!(m.t_of_max_abs_error, 0.0);
        assert_eq!(m.max_abs_error_after_transient, Some(0.7));
        assert_eq!(m.max_abs_error_late, Some(0.7));
        assert_eq!(m.p99_abs_error_after_transient, Some(0.7));
        assert_eq!(m.final_error, 0.5);
        assert_eq!(m.max_abs_error_pct, Some(10.0));
        assert_eq!(m.final_error_pct, Some(5.0));
        let n: f64 = 81.0;
        let expected_rms = ((10.0 * 1.0 + 0.49 + 70.0 * 0.25) / n).sqrt();
        assert!((m.rms_error - expected_rms).abs() < RMS_TOL_N);
    }

    #[test]
    fn windows_the_run_never_reaches_are_null() {
        let mut rec = ChannelRecorder::default();
        rec.push(0.0, 0.1, 10.0);
        rec.push(0.1, 0.2, 10.0);
        let m = rec.finish(true, "N", 5.0, [0.5, 0.8], true);
        assert_eq!(m.max_abs_error_after_transient, None);
        assert_eq!(m.p99_abs_error_after_transient, None);
        assert_eq!(m.max_abs_error_late, None);
        assert_eq!(m.max_abs_error_late_pct, None);
        assert_eq!(m.max_abs_error, 0.2);
    }

    #[test]
    fn percent_is_null_without_a_target() {
        let mut rec = ChannelRecorder::default();
        rec.push(0.0, 0.1, 0.0);
        assert_eq!(
            rec.finish(true, "N m", 0.0, [0.5, 0.8], true)
                .max_abs_error_pct,
            None
        );
    }

    #[test]
    fn nearest_rank_percentile() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(percentile(v, 0.99), Some(99.0));
        assert_eq!(percentile(Vec::new(), 0.99), None);
    }
}
