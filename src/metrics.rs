//! Error metrics of a run, computed at every physics step from the true
//! (unfiltered) wrench, for `summary.json`.

use std::cmp::{Ordering, Reverse};
use std::collections::BinaryHeap;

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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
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

/// One channel's error statistics, gathered as the samples stream in.
///
/// Memory is bounded by the run's length known up front, not by what it
/// keeps of the samples: running sums and maxima, plus the largest 1 % of
/// the after-transient |e| (an exact 99th percentile needs exactly those),
/// 8 B x (n / 100 + 1) for a run of at most n samples.
///
/// The recorder does not know when the transient ends: the caller says,
/// per sample, whether it counts as after the transient, and calls
/// [`ChannelRecorder::restart_after`] when that window's start moves (at
/// first contact).
#[derive(Debug, Clone)]
pub struct ChannelRecorder {
    n: usize,
    sum_sq: f64,
    max: f64,
    t_of_max: f64,
    last_e: f64,
    target: f64,
    late: [f64; 2],
    late_max: Option<f64>,
    after: AfterWindow,
}

/// The after-transient part of a [`ChannelRecorder`].
#[derive(Debug, Clone)]
struct AfterWindow {
    max_samples: usize,
    n: usize,
    max: Option<f64>,
    tail: UpperTail,
    alarm_pct: f64,
    first_above: Option<f64>,
    above: usize,
}

impl AfterWindow {
    fn new(max_samples: usize, alarm_pct: f64) -> Self {
        Self {
            max_samples,
            n: 0,
            max: None,
            tail: UpperTail::for_quantile(P99, max_samples),
            alarm_pct,
            first_above: None,
            above: 0,
        }
    }

    fn push(&mut self, t: f64, e: f64, target: f64) {
        let a = e.abs();
        self.n += 1;
        // `f64::max` skips NaN, as a fold of `f64::max` over the window does.
        self.max = Some(self.max.map_or(a, |m| m.max(a)));
        self.tail.push(a);
        if e.is_nan() || a > target.abs() * self.alarm_pct / 100.0 {
            self.above += 1;
            self.first_above.get_or_insert(t);
        }
    }
}

/// The quantile `p99_abs_error_after_transient` reports.
const P99: f64 = 0.99;

/// The nearest-rank position (from 1) of the `q`-quantile among `n` values.
fn nearest_rank(q: f64, n: usize) -> usize {
    ((q * n as f64).ceil() as usize).clamp(1, n)
}

/// The largest values of a stream, enough of them for its exact
/// nearest-rank `q`-quantile at any length up to `max_samples`.
///
/// The `q`-quantile of n values is the (n - rank + 1)-th largest, and
/// n - rank(n) never decreases with n, so keeping the largest
/// `max_samples - rank(max_samples) + 1` values holds it for every
/// n <= `max_samples`. Order is `f64::total_cmp` (NaN above +inf).
#[derive(Debug, Clone)]
struct UpperTail {
    q: f64,
    keep: usize,
    heap: BinaryHeap<Reverse<TotalF64>>,
}

/// An `f64` ordered by `total_cmp`.
#[derive(Debug, Clone, Copy)]
struct TotalF64(f64);

impl PartialEq for TotalF64 {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other).is_eq()
    }
}
impl Eq for TotalF64 {}
impl PartialOrd for TotalF64 {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for TotalF64 {
    fn cmp(&self, other: &Self) -> Ordering {
        self.0.total_cmp(&other.0)
    }
}

impl UpperTail {
    fn for_quantile(q: f64, max_samples: usize) -> Self {
        let max_samples = max_samples.max(1);
        let keep = max_samples - nearest_rank(q, max_samples) + 1;
        Self {
            q,
            keep,
            heap: BinaryHeap::with_capacity(keep.min(MAX_PREALLOCATED_TAIL)),
        }
    }

    fn push(&mut self, v: f64) {
        if self.heap.len() < self.keep {
            self.heap.push(Reverse(TotalF64(v)));
        } else if let Some(mut smallest) = self.heap.peek_mut()
            && TotalF64(v) > smallest.0
        {
            *smallest = Reverse(TotalF64(v));
        }
    }

    /// The `q`-quantile of the `n` values pushed (None for none, or if more
    /// were pushed than the tail was sized for).
    fn quantile(&self, n: usize) -> Option<f64> {
        if n == 0 {
            return None;
        }
        let from_top = n - nearest_rank(self.q, n) + 1;
        if from_top > self.heap.len() {
            return None;
        }
        let mut largest_first: Vec<f64> = self.heap.iter().map(|r| r.0.0).collect();
        largest_first.sort_unstable_by(|a, b| b.total_cmp(a));
        Some(largest_first[from_top - 1])
    }
}

/// Most tail entries allocated before the first push (a huge requested
/// run length costs nothing before it runs).
const MAX_PREALLOCATED_TAIL: usize = 1 << 16;

impl ChannelRecorder {
    /// A recorder for at most `max_samples` samples, whose late window is
    /// `late` (s) and whose after-transient alarm (see
    /// [`ChannelRecorder::first_time_above_alarm`]) is at `alarm_pct` % of
    /// the reference.
    pub fn new(max_samples: usize, late: [f64; 2], alarm_pct: f64) -> Self {
        Self {
            n: 0,
            sum_sq: 0.0,
            max: 0.0,
            t_of_max: 0.0,
            last_e: 0.0,
            target: 0.0,
            late,
            late_max: None,
            after: AfterWindow::new(max_samples, alarm_pct),
        }
    }

    /// Records the error `e` at time `t` (s); `target` is the reference value
    /// (only its magnitude at the last sample is used for `_pct`);
    /// `after_transient` says whether the sample counts as after the
    /// transient window.
    pub fn push(&mut self, t: f64, e: f64, target: f64, after_transient: bool) {
        let a = e.abs();
        if self.n == 0 {
            self.t_of_max = t;
        }
        if a > self.max {
            self.max = a;
            self.t_of_max = t;
        }
        self.n += 1;
        self.sum_sq += e * e;
        self.last_e = e;
        self.target = target;
        if t >= self.late[0] && t <= self.late[1] {
            self.late_max = Some(self.late_max.map_or(a, |m| m.max(a)));
        }
        if after_transient {
            self.after.push(t, e, target);
        }
    }

    /// Forgets the after-transient samples so far (the window's start
    /// moved later, past all of them).
    pub fn restart_after(&mut self) {
        self.after = AfterWindow::new(self.after.max_samples, self.after.alarm_pct);
    }

    /// The first after-transient time (s) where |e| exceeded the alarm
    /// level, `alarm_pct` % of |reference| at that sample, or where e was
    /// NaN; None if never.
    pub fn first_time_above_alarm(&self) -> Option<f64> {
        self.after.first_above
    }

    /// How many after-transient samples were above the alarm level (or
    /// NaN), as [`ChannelRecorder::first_time_above_alarm`] judges them.
    pub fn samples_above_alarm(&self) -> usize {
        self.after.above
    }

    /// The statistics; `pct` says whether percentages are reported.
    pub fn finish(&self, controlled: bool, unit: &str, pct: bool) -> ChannelMetrics {
        let rms = (self.sum_sq / self.n.max(1) as f64).sqrt();
        let after_max = self.after.max;
        let p99 = self.after.tail.quantile(self.after.n);
        let final_error = if self.n == 0 { 0.0 } else { self.last_e };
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
            max_abs_error: self.max,
            rms_error: rms,
            final_error,
            t_of_max_abs_error: self.t_of_max,
            max_abs_error_after_transient: after_max,
            p99_abs_error_after_transient: p99,
            max_abs_error_late: self.late_max,
            max_abs_error_pct: p(self.max),
            final_error_pct: p(final_error),
            max_abs_error_after_transient_pct: po(after_max),
            p99_abs_error_after_transient_pct: po(p99),
            max_abs_error_late_pct: po(self.late_max),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RMS against its closed form (N).
    const RMS_TOL_N: f64 = 1e-15;

    #[test]
    fn statistics_of_a_known_signal() {
        let mut rec = ChannelRecorder::new(81, [0.5, 0.8], 50.0);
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
            rec.push(t, e, 10.0, t >= 0.1);
        }
        let m = rec.finish(true, "N", true);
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
        let mut rec = ChannelRecorder::new(2, [0.5, 0.8], 50.0);
        rec.push(0.0, 0.1, 10.0, false);
        rec.push(0.1, 0.2, 10.0, false);
        let m = rec.finish(true, "N", true);
        assert_eq!(m.max_abs_error_after_transient, None);
        assert_eq!(m.p99_abs_error_after_transient, None);
        assert_eq!(m.max_abs_error_late, None);
        assert_eq!(m.max_abs_error_late_pct, None);
        assert_eq!(m.max_abs_error, 0.2);
    }

    #[test]
    fn percent_is_null_without_a_target() {
        let mut rec = ChannelRecorder::new(1, [0.5, 0.8], 50.0);
        rec.push(0.0, 0.1, 0.0, true);
        assert_eq!(rec.finish(true, "N m", true).max_abs_error_pct, None);
    }

    /// The nearest-rank quantile of all the values, by a full sort: the
    /// definition the streamed tail must agree with exactly.
    fn sorted_quantile(values: &[f64], q: f64) -> Option<f64> {
        if values.is_empty() {
            return None;
        }
        let mut v = values.to_vec();
        v.sort_unstable_by(f64::total_cmp);
        Some(v[nearest_rank(q, v.len()) - 1])
    }

    #[test]
    fn nearest_rank_percentile() {
        let mut tail = UpperTail::for_quantile(P99, 100);
        for v in 1..=100 {
            tail.push(f64::from(v));
        }
        assert_eq!(tail.quantile(100), Some(99.0));
        assert_eq!(tail.quantile(0), None);
    }

    #[test]
    fn streamed_p99_equals_the_sorted_samples_at_every_length() {
        use rand_chacha::rand_core::SeedableRng;
        use rand_distr::{Distribution, Uniform};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let unit = Uniform::new(0.0, 1.0f64).expect("a valid range");
        for max_samples in [1usize, 7, 99, 100, 101, 250, 1000, 4321] {
            let mut tail = UpperTail::for_quantile(P99, max_samples);
            let mut all = Vec::new();
            for n in 1..=max_samples {
                // Heavy ties and a drifting level, so ranks are exercised.
                let v = (unit.sample(&mut rng) * 20.0).floor() + n as f64 * 1e-3;
                tail.push(v);
                all.push(v);
                assert_eq!(
                    tail.quantile(n),
                    sorted_quantile(&all, P99),
                    "n = {n} of {max_samples}"
                );
            }
            assert!(tail.heap.len() <= max_samples / 100 + 1);
        }
    }

    #[test]
    fn restarting_the_window_forgets_earlier_samples() {
        let mut rec = ChannelRecorder::new(10, [0.5, 0.8], 50.0);
        rec.push(0.0, 9.0, 10.0, true);
        rec.restart_after();
        rec.push(0.1, 1.0, 10.0, true);
        rec.push(0.2, -6.0, 10.0, true);
        let m = rec.finish(true, "N", true);
        assert_eq!(m.max_abs_error_after_transient, Some(6.0));
        assert_eq!(m.max_abs_error, 9.0);
        assert_eq!(rec.first_time_above_alarm(), Some(0.2));
        assert_eq!(rec.samples_above_alarm(), 1);
    }

    #[test]
    fn samples_above_the_alarm_are_counted_with_nan() {
        let mut rec = ChannelRecorder::new(10, [0.5, 0.8], 25.0);
        // Alarm at 2.5 of a reference of 10: 3.0, NaN and -2.6 are above, 2.5 is not.
        for (k, e) in [1.0, 3.0, 2.5, f64::NAN, -2.6].into_iter().enumerate() {
            rec.push(k as f64, e, 10.0, true);
        }
        rec.push(9.0, 9.0, 10.0, false);
        assert_eq!(rec.samples_above_alarm(), 3);
        assert_eq!(rec.first_time_above_alarm(), Some(1.0));
    }
}
