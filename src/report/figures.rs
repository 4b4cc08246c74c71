//! The run figures, in the spirit of the paper's Figures 12-18: position,
//! posture, force, moment and the impedance K_i, C_i, M_i, plus the joint
//! angles, the joint torques and the contact, for one run or several
//! overlaid (compare, reproduce).
//!
//! Each channel gets two panels side by side: the start (from just before
//! the first contact to [`START_SPAN_S`] after it), so start spikes are
//! visible in full, and the whole run. A reference is drawn dotted only
//! where the run's switch matrices control the channel (the position of a
//! force-controlled axis, or the force along a position-controlled one
//! such as the wiping direction x, has no reference). With a non-ideal F/T
//! sensor the sensor's reading is drawn (light) beside the true wrench.
//! The transient window (the first `[metrics] transient_s` seconds of
//! contact) is shaded. When a spike inside the transient would flatten the
//! whole-run panel, its y range is fitted to the data outside the
//! transient (so the approach and the settled run both show) and the
//! clipped extremes are written below the panel.

use std::path::Path;

use rayon::prelude::*;

use crate::control::HybridAxes;
use crate::control::impedance::TASK_AXIS_NAMES;
use crate::physics::sensor::SensorParams;
use crate::scenario::Scenario;
use crate::sim::RunOutput;

use super::fmt_number;
use super::plot::{self, Figure, Panel, Series, Shade, Style, data_range};

/// One run to draw, with the label its lines carry in the legend.
#[derive(Debug, Clone, Copy)]
pub struct PlotRun<'a> {
    /// Legend label (a scenario's file stem, or an impedance mode).
    pub label: &'a str,
    /// Index of its line style (0 solid blue, 1 dashed red, 2 dotted green).
    pub style: usize,
    /// The scenario that was run.
    pub scenario: &'a Scenario,
    /// Its output (the trace must hold every column).
    pub output: &'a RunOutput,
}

/// The figures a run writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FigureKind {
    /// x, y, z (m) and their references.
    Position,
    /// roll, pitch, yaw (deg, the task frame) and their references.
    Posture,
    /// Fx, Fy, Fz (N, tool axes) and their references.
    Force,
    /// Mx, My, Mz (N m, tool axes) and their references.
    Moment,
    /// K_i, C_i, M_i of every force- and moment-controlled axis.
    Impedance,
    /// q1..q6 (rad).
    Joints,
    /// Commanded and applied joint torques (N m) with the effort limits.
    Torques,
    /// Pad points in contact and the deepest penetration (mm).
    Contact,
}

impl FigureKind {
    /// Every figure, in file order.
    pub const ALL: [FigureKind; 8] = [
        FigureKind::Position,
        FigureKind::Posture,
        FigureKind::Force,
        FigureKind::Moment,
        FigureKind::Impedance,
        FigureKind::Joints,
        FigureKind::Torques,
        FigureKind::Contact,
    ];

    /// The figure's name: also its file stem.
    pub fn name(self) -> &'static str {
        match self {
            FigureKind::Position => "position",
            FigureKind::Posture => "posture",
            FigureKind::Force => "force",
            FigureKind::Moment => "moment",
            FigureKind::Impedance => "impedance",
            FigureKind::Joints => "joints",
            FigureKind::Torques => "torques",
            FigureKind::Contact => "contact",
        }
    }

    /// The SVG file's name, `<name>.svg` (the PNG is `<name>.png`).
    pub fn file_name(self) -> String {
        format!("{}.svg", self.name())
    }
}

/// Line styles of the runs, by [`PlotRun::style`] (modulo their number):
/// each its own colour and dash, so that every run of a figure (the
/// reproduction overlays its four impedance modes) is told apart in the
/// legend, in colour and in grey.
pub const RUN_STYLES: [Style; 6] = [
    Style {
        color: "#1f77b4",
        dash: "",
        width: 1.4,
    },
    Style {
        color: "#d62728",
        dash: "7 4",
        width: 1.4,
    },
    Style {
        color: "#2ca02c",
        dash: "2 2",
        width: 1.6,
    },
    Style {
        color: "#9467bd",
        dash: "10 3 2 3",
        width: 1.4,
    },
    Style {
        color: "#8c564b",
        dash: "4 2 1 2",
        width: 1.4,
    },
    Style {
        color: "#e377c2",
        dash: "12 2",
        width: 1.4,
    },
];

/// Light solid lines of the runs' second signal (the sensor's reading, the
/// torque before the clip), drawn under the run's own line.
const LIGHT_STYLES: [Style; 6] = [
    Style {
        color: "#9ecae1",
        dash: "",
        width: 1.0,
    },
    Style {
        color: "#f4a6a6",
        dash: "",
        width: 1.0,
    },
    Style {
        color: "#a1d99b",
        dash: "",
        width: 1.0,
    },
    Style {
        color: "#c5b0d5",
        dash: "",
        width: 1.0,
    },
    Style {
        color: "#c49c94",
        dash: "",
        width: 1.0,
    },
    Style {
        color: "#f7b6d2",
        dash: "",
        width: 1.0,
    },
];

/// Line style of the references.
const REFERENCE_STYLE: Style = Style {
    color: "#000000",
    dash: "1 3",
    width: 1.2,
};

/// Line style of the effort limits.
const LIMIT_STYLE: Style = Style {
    color: "#7f7f7f",
    dash: "5 3",
    width: 1.0,
};

/// A whole-run panel's y range is fitted to the data outside the transient
/// when the whole run's range is more than this many times wider.
const CLIP_SPAN_RATIO: f64 = 4.0;

/// The start panel shows this long after the first contact (s): the paper's
/// start spikes settle within its 0.05 s transient.
const START_SPAN_S: f64 = 0.1;

/// ... and this long before it (s), to show the approach reaching the wall.
const START_LEAD_S: f64 = 0.02;

/// Millimetres per metre (the penetration is plotted in mm).
const MM_PER_M: f64 = 1e3;

/// The transient window `[start, end]` (s): from the earliest first contact
/// over the runs to the latest end of its transient.
fn transient_window(runs: &[PlotRun]) -> Option<[f64; 2]> {
    let windows: Vec<[f64; 2]> = runs
        .iter()
        .filter_map(|r| {
            r.output
                .summary
                .first_contact_s
                .map(|t0| [t0, t0 + r.scenario.metrics().transient_s])
        })
        .collect();
    if windows.is_empty() {
        return None;
    }
    Some([
        windows.iter().map(|w| w[0]).fold(f64::INFINITY, f64::min),
        windows
            .iter()
            .map(|w| w[1])
            .fold(f64::NEG_INFINITY, f64::max),
    ])
}

/// The legend label of the shaded transient, in words.
fn transient_label(runs: &[PlotRun]) -> String {
    let lengths: Vec<f64> = runs
        .iter()
        .map(|r| r.scenario.metrics().transient_s)
        .collect();
    match lengths.first() {
        Some(&t) if lengths.iter().all(|&u| u == t) => {
            format!("transient: the first {t} s after first contact")
        }
        _ => "transient after first contact".into(),
    }
}

/// The start panels' time window (s): around the earliest first contact,
/// or the run's first [`START_SPAN_S`] without contact.
fn start_window(runs: &[PlotRun]) -> [f64; 2] {
    let first = runs
        .iter()
        .filter_map(|r| r.output.summary.first_contact_s)
        .fold(f64::INFINITY, f64::min);
    if first.is_finite() {
        [(first - START_LEAD_S).max(0.0), first + START_SPAN_S]
    } else {
        [0.0, START_SPAN_S]
    }
}

/// A trace column times `scale` (empty if the trace lacks it).
fn column(run: &PlotRun, name: &str, scale: f64) -> Vec<f64> {
    let mut v = run.output.trace.column(name).unwrap_or_default();
    if scale != 1.0 {
        v.iter_mut().for_each(|x| *x *= scale);
    }
    v
}

/// A series of trace column `name` of `run`.
fn series(run: &PlotRun, name: &str, label: String, style: &Style) -> Series {
    Series {
        label,
        style: style.clone(),
        x: column(run, "t", 1.0),
        y: column(run, name, 1.0),
        markers: false,
    }
}

/// The run's own line style.
fn run_style(run: &PlotRun) -> &'static Style {
    &RUN_STYLES[run.style % RUN_STYLES.len()]
}

/// The run's light line style.
fn light_style(run: &PlotRun) -> &'static Style {
    &LIGHT_STYLES[run.style % LIGHT_STYLES.len()]
}

/// The reference series `<name>_ref` of the runs that control `name`
/// (`controls`): one shared "reference" when they all have the same.
fn references(runs: &[PlotRun], name: &str, controls: &dyn Fn(&HybridAxes) -> bool) -> Vec<Series> {
    let ref_name = format!("{name}_ref");
    let controlled: Vec<&PlotRun> = runs.iter().filter(|r| controls(&r.scenario.axes)).collect();
    let refs: Vec<Vec<f64>> = controlled
        .iter()
        .map(|r| column(r, &ref_name, 1.0))
        .collect();
    let shared = refs.windows(2).all(|w| w[0] == w[1]);
    controlled
        .iter()
        .take(if shared { 1 } else { controlled.len() })
        .map(|r| {
            let label = if shared {
                "reference".to_string()
            } else {
                format!("reference ({})", r.label)
            };
            series(r, &ref_name, label, &REFERENCE_STYLE)
        })
        .collect()
}

/// Whether a sensor model differs from the ideal sensor.
fn sensor_is_ideal(p: &SensorParams) -> bool {
    p.noise_force_std_n == 0.0
        && p.noise_moment_std_n_m == 0.0
        && p.bias_force_n == [0.0; 3]
        && p.bias_moment_n_m == [0.0; 3]
        && p.lowpass_cutoff_hz == 0.0
}

/// A whole-run panel of `series` for channel `title` (y label with `unit`),
/// its y range fitted outside the transient `window` when a spike would
/// flatten it.
fn panel(title: &str, unit: &str, series: Vec<Series>, window: Option<[f64; 2]>) -> Panel {
    let mut panel = Panel {
        title: title.to_string(),
        x_label: "t (s)".into(),
        y_label: format!("{title} ({unit})"),
        series,
        y_range: None,
        notes: Vec::new(),
        y_floor: y_floor(unit),
    };
    if let Some(w) = window {
        fit_outside_transient(&mut panel, w, unit);
    }
    panel
}

/// The panel of one channel (unit `unit`): every run's line, the sensor's
/// reading where `measured` and the sensor is not ideal, the references of
/// the runs whose switch matrices control it (`controls`).
fn channel_panel(
    runs: &[PlotRun],
    name: &str,
    unit: &str,
    controls: &dyn Fn(&HybridAxes) -> bool,
    measured: bool,
    window: Option<[f64; 2]>,
) -> Panel {
    let mut lines = Vec::new();
    if measured {
        for run in runs {
            if !sensor_is_ideal(&run.scenario.contact().sensor) {
                let label = format!("{}, sensor reading", run.label);
                lines.push(series(
                    run,
                    &format!("{name}_meas"),
                    label,
                    light_style(run),
                ));
            }
        }
    }
    for run in runs {
        lines.push(series(run, name, run.label.to_string(), run_style(run)));
    }
    lines.extend(references(runs, name, controls));
    panel(name, unit, lines, window)
}

/// Fits the y range to the data outside `window` (before the first contact
/// and after the transient) when the whole run's range is much wider,
/// noting the clipped extremes.
fn fit_outside_transient(panel: &mut Panel, window: [f64; 2], unit: &str) {
    let Some(full) = data_range(panel.series.iter().map(|s| s.y.as_slice())) else {
        return;
    };
    let outside: Vec<Vec<f64>> = panel
        .series
        .iter()
        .map(|s| {
            s.x.iter()
                .zip(&s.y)
                .filter(|(t, _)| **t < window[0] || **t > window[1])
                .map(|(_, y)| *y)
                .collect()
        })
        .collect();
    let Some(kept) = data_range(outside.iter().map(Vec::as_slice)) else {
        return;
    };
    let (full_span, kept_span) = (full[1] - full[0], kept[1] - kept[0]);
    if kept_span > 0.0 && full_span > CLIP_SPAN_RATIO * kept_span {
        let pad = 0.08 * kept_span;
        panel.y_range = Some([kept[0] - pad, kept[1] + pad]);
        panel.notes.push(format!(
            "clipped in the transient; whole run {} .. {} {unit}",
            fmt_number(Some(full[0])),
            fmt_number(Some(full[1]))
        ));
    }
}

/// The start panel of a whole-run panel: its data inside `window` (s),
/// never clipped, so the start spikes show in full.
fn start_panel(whole: &Panel, window: [f64; 2]) -> Panel {
    let series = whole
        .series
        .iter()
        .map(|s| {
            let (x, y) =
                s.x.iter()
                    .zip(&s.y)
                    .filter(|(t, _)| (window[0]..=window[1]).contains(*t))
                    .unzip();
            Series { x, y, ..s.clone() }
        })
        .collect();
    Panel {
        title: format!("{}: start", whole.title),
        series,
        y_range: None,
        notes: Vec::new(),
        ..whole.clone()
    }
}

/// The smallest y span (in `unit`) a figure draws: below it a channel is
/// drawn as "constant" ([`Panel::y_floor`]). Each is far below anything the
/// paper's figures resolve (their finest scales are 1e-4 N m and 0.01 N,
/// 0.01 deg and 0.1 mm) and far above the rounding noise an uncontrolled
/// axis carries (Fz about 1e-12 N, roll about 5e-14 deg on the nominal run).
fn y_floor(unit: &str) -> f64 {
    match unit {
        "N" => 1e-6,
        "N m" => 1e-8,
        "m" => 1e-9,
        "mm" => 1e-6,
        "deg" => 1e-6,
        "rad" | "rad/s" => 1e-9,
        _ => 0.0,
    }
}

/// Units of K, C, M on a translation (index < 3) or rotation axis.
fn impedance_unit(quantity: char, axis: usize) -> &'static str {
    match (quantity, axis < 3) {
        ('K', true) => "N/m",
        ('K', false) => "N m/rad",
        ('C', true) => "N s/m",
        ('C', false) => "N m s/rad",
        (_, true) => "kg",
        (_, false) => "kg m^2",
    }
}

/// The torque panel of joint `j` (0-based): commanded (light) and applied
/// torques of every run and the +- effort-limit lines of the first run's arm.
fn torque_panel(runs: &[PlotRun], j: usize, window: Option<[f64; 2]>) -> Panel {
    let mut lines = Vec::new();
    for run in runs {
        let label = format!("{}, commanded", run.label);
        lines.push(series(
            run,
            &format!("tau{}", j + 1),
            label,
            light_style(run),
        ));
    }
    for run in runs {
        let label = format!("{}, applied", run.label);
        lines.push(series(
            run,
            &format!("tau_applied{}", j + 1),
            label,
            run_style(run),
        ));
    }
    if let Some(run) = runs.first() {
        let limit = run.scenario.arm.joints[j].effort_limit;
        let t = column(run, "t", 1.0);
        if let (Some(&t0), Some(&t1)) = (t.first(), t.last()) {
            for sign in [1.0, -1.0] {
                lines.push(Series {
                    label: "effort limit".into(),
                    style: LIMIT_STYLE,
                    x: vec![t0, t1],
                    y: vec![sign * limit; 2],
                    markers: false,
                });
            }
        }
    }
    panel(&format!("joint {} torque", j + 1), "N m", lines, window)
}

/// The whole-run panels of figure `kind`.
fn whole_panels(kind: FigureKind, runs: &[PlotRun], window: Option<[f64; 2]>) -> Vec<Panel> {
    let never = |_: &HybridAxes| false;
    match kind {
        FigureKind::Position => (0..3)
            .map(|i| {
                let free = move |a: &HybridAxes| !a.force[i];
                channel_panel(runs, TASK_AXIS_NAMES[i], "m", &free, false, window)
            })
            .collect(),
        FigureKind::Posture => (0..3)
            .map(|i| {
                let free = move |a: &HybridAxes| !a.moment[i];
                channel_panel(runs, TASK_AXIS_NAMES[3 + i], "deg", &free, false, window)
            })
            .collect(),
        FigureKind::Force => ["Fx", "Fy", "Fz"]
            .iter()
            .enumerate()
            .map(|(i, n)| {
                let on = move |a: &HybridAxes| a.force[i];
                channel_panel(runs, n, "N", &on, true, window)
            })
            .collect(),
        FigureKind::Moment => ["Mx", "My", "Mz"]
            .iter()
            .enumerate()
            .map(|(i, n)| {
                let on = move |a: &HybridAxes| a.moment[i];
                channel_panel(runs, n, "N m", &on, true, window)
            })
            .collect(),
        FigureKind::Impedance => {
            let axes = runs.first().map(|r| r.scenario.axes);
            let active: Vec<usize> = (0..TASK_AXIS_NAMES.len())
                .filter(|&i| axes.is_some_and(|a| if i < 3 { a.force[i] } else { a.moment[i - 3] }))
                .collect();
            let mut panels = Vec::new();
            for q in ['K', 'C', 'M'] {
                for &i in &active {
                    let name = format!("{q}_{}", TASK_AXIS_NAMES[i]);
                    let unit = impedance_unit(q, i);
                    panels.push(channel_panel(runs, &name, unit, &never, false, window));
                }
            }
            panels
        }
        FigureKind::Joints => (1..=6)
            .map(|j| channel_panel(runs, &format!("q{j}"), "rad", &never, false, window))
            .collect(),
        FigureKind::Torques => (0..6).map(|j| torque_panel(runs, j, window)).collect(),
        FigureKind::Contact => {
            let points = runs
                .iter()
                .map(|r| series(r, "n_contact", r.label.to_string(), run_style(r)))
                .collect();
            let depth = runs
                .iter()
                .map(|r| Series {
                    y: column(r, "max_penetration", MM_PER_M),
                    ..series(r, "t", r.label.to_string(), run_style(r))
                })
                .collect();
            vec![
                Panel {
                    y_label: "points (of 35)".into(),
                    ..panel("points in contact", "", points, window)
                },
                panel("max penetration", "mm", depth, window),
            ]
        }
    }
}

/// Builds one figure of `runs` titled `<title>: <figure name>`: one row per
/// channel, its start on the left and the whole run on the right.
pub fn figure(kind: FigureKind, runs: &[PlotRun], title: &str) -> Figure {
    let window = transient_window(runs);
    let shade = window.map(|x| Shade {
        x,
        label: transient_label(runs),
    });
    let start = start_window(runs);
    let panels = whole_panels(kind, runs, window)
        .into_iter()
        .flat_map(|whole| [start_panel(&whole, start), whole])
        .collect();
    Figure {
        title: format!("{title}: {}", kind.name()),
        shade,
        panels,
        columns: 2,
    }
}

/// Writes figure `kind` of `runs` into `dir` as `<name>.svg` and `<name>.png`.
pub fn write_figure(
    dir: &Path,
    kind: FigureKind,
    runs: &[PlotRun],
    title: &str,
) -> std::io::Result<()> {
    plot::write_figure(&figure(kind, runs, title), dir, kind.name())
}

/// Writes every figure of `runs` into `dir` ([`write_figure`]), in
/// parallel (each is its own file, so the bytes do not depend on the order).
pub fn write_figures(dir: &Path, runs: &[PlotRun], title: &str) -> std::io::Result<()> {
    FigureKind::ALL
        .par_iter()
        .try_for_each(|&kind| write_figure(dir, kind, runs, title))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_run_of_a_reproduction_figure_has_its_own_colour_and_dash() {
        let n = crate::report::reproduce::MODES.len();
        assert!(
            RUN_STYLES.len() >= n,
            "{n} modes, {} styles",
            RUN_STYLES.len()
        );
        let others = [&REFERENCE_STYLE, &LIMIT_STYLE];
        for (i, a) in RUN_STYLES.iter().enumerate() {
            for b in &RUN_STYLES[i + 1..] {
                assert_ne!(a.color, b.color);
                assert_ne!(a.dash, b.dash);
            }
            for o in others {
                assert!(
                    a.color != o.color && a.dash != o.dash,
                    "{a:?} looks like {o:?}"
                );
            }
        }
        for (i, a) in LIGHT_STYLES.iter().enumerate() {
            assert!(LIGHT_STYLES[i + 1..].iter().all(|b| b.color != a.color));
        }
    }

    #[test]
    fn the_floors_sit_between_rounding_noise_and_the_papers_scales() {
        // The rounding noise of the nominal run's uncontrolled Fz and roll,
        // and the finest scale of the paper's force and posture figures.
        for (unit, noise, paper) in [("N", 1e-12, 1e-2), ("deg", 5e-14, 1e-2)] {
            let f = y_floor(unit);
            assert!(f > 1e3 * noise && f < 1e-3 * paper, "{unit}: floor {f}");
        }
    }
}
