//! The paper's "excluding spikes" as a documented rule.
//!
//! A *spike* is an excursion of |e| above a level L that lasts less than
//! [`SPIKE_MAX_S`]; the spikes together may take at most
//! [`SPIKE_MAX_FRACTION`] of the run. The max |e| excluding spikes is the
//! smallest level L at which every excursion above L is a spike and they
//! take at most that fraction in total; the excursions above it are the
//! spikes, each listed with its time and height beside the row. Durations
//! count samples: an excursion of n samples lasts n h, with h the sample
//! spacing (the physics step in a full trace). The condition holds at the
//! signal's max (no excursion) and only gets easier as L rises, so the
//! smallest such L is found by bisection over the sorted |e| samples.

use serde::{Deserialize, Serialize};

/// Longest excursion that still counts as a spike (s).
pub const SPIKE_MAX_S: f64 = 0.020;
/// Largest fraction of the run the spikes may take together.
pub const SPIKE_MAX_FRACTION: f64 = 0.05;

/// One spike: an excursion above the spike-free level.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Spike {
    /// Time of its largest |e| (s).
    pub t_s: f64,
    /// Its length (s).
    pub duration_s: f64,
    /// e at its largest |e| (signed, the row's unit).
    pub height: f64,
}

/// The spike-free maximum of a signal and the spikes left out.
#[derive(Debug, Clone, PartialEq)]
pub struct SpikeFree {
    /// max |e| outside the spikes.
    pub max_abs: f64,
    /// The spikes, in time order.
    pub spikes: Vec<Spike>,
}

/// The excursions of |e| above `level` as index ranges `[start, end)`.
fn excursions(e: &[f64], level: f64) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, v) in e.iter().enumerate() {
        match (v.abs() > level, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                out.push((s, i));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((s, e.len()));
    }
    out
}

/// Whether every excursion above `level` is a spike, within the total.
fn only_spikes_above(e: &[f64], level: f64, max_samples: usize, total_samples: usize) -> bool {
    let mut total = 0;
    for (s, end) in excursions(e, level) {
        if end - s > max_samples {
            return false;
        }
        total += end - s;
    }
    total <= total_samples
}

/// The spike-free maximum of `e` sampled at times `t` (s, uniformly
/// spaced); None for fewer than two samples or a non-finite sample.
pub fn excluding_spikes(t: &[f64], e: &[f64]) -> Option<SpikeFree> {
    let n = e.len();
    if n < 2 || t.len() != n || e.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let h = (t[n - 1] - t[0]) / (n - 1) as f64;
    // Shorter than SPIKE_MAX_S: at most this many samples (the small
    // margin keeps an exact multiple of h on the short side).
    let max_samples = ((SPIKE_MAX_S / h) * (1.0 - 1e-9)).floor() as usize;
    let total_samples = (SPIKE_MAX_FRACTION * n as f64).floor() as usize;
    let mut levels: Vec<f64> = e.iter().map(|v| v.abs()).collect();
    levels.sort_by(f64::total_cmp);
    let (mut lo, mut hi) = (0usize, n - 1);
    while lo < hi {
        let mid = (lo + hi) / 2;
        if only_spikes_above(e, levels[mid], max_samples, total_samples) {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    let level = levels[lo];
    let spikes = excursions(e, level)
        .into_iter()
        .map(|(s, end)| {
            // The first sample of the largest |e|.
            let peak = (s..end).fold(
                s,
                |best, i| {
                    if e[i].abs() > e[best].abs() { i } else { best }
                },
            );
            Spike {
                t_s: t[peak],
                duration_s: (end - s) as f64 * h,
                height: e[peak],
            }
        })
        .collect();
    Some(SpikeFree {
        max_abs: level,
        spikes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 1 ms samples over 1 s.
    fn signal(f: impl Fn(f64) -> f64) -> (Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..=1000).map(|k| k as f64 * 1e-3).collect();
        let e = t.iter().map(|&t| f(t)).collect();
        (t, e)
    }

    #[test]
    fn a_short_spike_is_left_out_and_listed() {
        // A 10 ms spike of 5 at 0.3 s over a 0.1 background.
        let (t, e) = signal(|t| if (0.3..0.31).contains(&t) { 5.0 } else { 0.1 });
        let r = excluding_spikes(&t, &e).unwrap();
        assert_eq!(r.max_abs, 0.1);
        assert_eq!(r.spikes.len(), 1);
        assert_eq!(r.spikes[0].height, 5.0);
        assert!((r.spikes[0].t_s - 0.3).abs() < 1e-12);
    }

    #[test]
    fn a_long_excursion_is_not_a_spike() {
        // 30 ms at 5: longer than 20 ms, so it is the maximum.
        let (t, e) = signal(|t| if (0.3..0.33).contains(&t) { 5.0 } else { 0.1 });
        let r = excluding_spikes(&t, &e).unwrap();
        assert_eq!(r.max_abs, 5.0);
        assert!(r.spikes.is_empty());
    }

    #[test]
    fn spikes_may_take_at_most_five_percent_in_total() {
        // Eleven 10 ms spikes: 11 % of the run, too much; the level rises until
        // what sticks out fits (here: nothing, the spikes are flat).
        let (t, e) = signal(|t| if (t * 10.0).fract() < 0.1 { 2.0 } else { 0.1 });
        let r = excluding_spikes(&t, &e).unwrap();
        assert_eq!(r.max_abs, 2.0);
        // Four of them (4 %) fit.
        let (t, e) = signal(|t| {
            if t < 0.35 && (t * 10.0).fract() < 0.1 {
                2.0
            } else {
                0.1
            }
        });
        let r = excluding_spikes(&t, &e).unwrap();
        assert_eq!(r.max_abs, 0.1);
        assert_eq!(r.spikes.len(), 4);
    }

    #[test]
    fn a_smooth_signal_has_no_spikes_to_leave_out_beyond_its_top() {
        // A sine: the excursions near its crests are shorter than 20 ms, so
        // the rule trims the crest a little, never more than to where an
        // excursion reaches 20 ms: |sin| > cos(pi f 0.02) over 20 ms at 1 Hz.
        let f = 1.0;
        let (t, e) = signal(|t| (2.0 * std::f64::consts::PI * f * t).sin());
        let r = excluding_spikes(&t, &e).unwrap();
        let floor = (std::f64::consts::PI * f * SPIKE_MAX_S).cos();
        assert!(
            r.max_abs <= 1.0 && r.max_abs >= floor - 1e-3,
            "{}",
            r.max_abs
        );
    }

    #[test]
    fn degenerate_inputs_have_no_answer() {
        assert!(excluding_spikes(&[0.0], &[1.0]).is_none());
        assert!(excluding_spikes(&[0.0, 1.0], &[1.0, f64::NAN]).is_none());
    }
}
