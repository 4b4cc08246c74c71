//! The run figures, in the spirit of the paper's Figures 12-18: position,
//! posture, force, moment and the impedance K_i, C_i, M_i, for one run or
//! several overlaid (compare, reproduce).
//!
//! Each figure has one panel per axis against time, the references drawn
//! dotted, the transient window (the first `metrics.transient_s` seconds of
//! contact) shaded, and the scenario's name in the title. When a spike
//! inside the transient would flatten everything after it, the y range is
//! fitted to the data after the transient and the clipped extremes are
//! written in the panel.

use std::path::Path;

use crate::control::impedance::TASK_AXIS_NAMES;
use crate::scenario::Scenario;
use crate::sim::RunOutput;

use super::fmt_number;
use super::plot::{Figure, Panel, Series, Shade, Style, data_range};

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
}

impl FigureKind {
    /// Every figure, in file order.
    pub const ALL: [FigureKind; 5] = [
        FigureKind::Position,
        FigureKind::Posture,
        FigureKind::Force,
        FigureKind::Moment,
        FigureKind::Impedance,
    ];

    /// The figure's name: also its file stem.
    pub fn name(self) -> &'static str {
        match self {
            FigureKind::Position => "position",
            FigureKind::Posture => "posture",
            FigureKind::Force => "force",
            FigureKind::Moment => "moment",
            FigureKind::Impedance => "impedance",
        }
    }

    /// The file name, `<name>.svg`.
    pub fn file_name(self) -> String {
        format!("{}.svg", self.name())
    }
}

/// Line styles of the runs, by [`PlotRun::style`] (modulo their number).
const RUN_STYLES: [Style; 3] = [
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
];

/// Line style of the references.
const REFERENCE_STYLE: Style = Style {
    color: "#000000",
    dash: "1 3",
    width: 1.2,
};

/// A panel's y range is fitted to the data after the transient when the
/// whole run's range is more than this many times wider.
const CLIP_SPAN_RATIO: f64 = 4.0;

/// The transient window `[start, end]` (s): from the earliest first contact
/// over the runs to the latest end of its `metrics.transient_s`.
fn transient_window(runs: &[PlotRun]) -> Option<[f64; 2]> {
    let windows: Vec<[f64; 2]> = runs
        .iter()
        .filter_map(|r| {
            r.output
                .summary
                .first_contact_s
                .map(|t0| [t0, t0 + r.scenario.file.metrics.transient_s])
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

/// A trace column (empty if the trace lacks it).
fn column(run: &PlotRun, name: &str) -> Vec<f64> {
    run.output.trace.column(name).unwrap_or_default()
}

/// A panel of channel `name` (unit `unit`) for every run, with its
/// reference column `<name>_ref` when `reference` is set.
fn channel_panel(runs: &[PlotRun], name: &str, unit: &str, reference: bool, after: f64) -> Panel {
    let mut series: Vec<Series> = Vec::new();
    for run in runs {
        series.push(Series {
            label: run.label.to_string(),
            style: RUN_STYLES[run.style % RUN_STYLES.len()].clone(),
            x: column(run, "t"),
            y: column(run, name),
        });
    }
    if reference {
        let refs: Vec<Vec<f64>> = runs
            .iter()
            .map(|r| column(r, &format!("{name}_ref")))
            .collect();
        let all_equal = refs.windows(2).all(|w| w[0] == w[1]);
        for (k, run) in runs.iter().enumerate() {
            if all_equal && k > 0 {
                break;
            }
            let label = if all_equal {
                "reference".to_string()
            } else {
                format!("reference ({})", run.label)
            };
            series.push(Series {
                label,
                style: REFERENCE_STYLE.clone(),
                x: column(run, "t"),
                y: refs[k].clone(),
            });
        }
    }
    let mut panel = Panel {
        title: name.to_string(),
        x_label: "t (s)".into(),
        y_label: format!("{name} ({unit})"),
        series,
        y_range: None,
        notes: Vec::new(),
    };
    fit_after_transient(&mut panel, after, unit);
    panel
}

/// Fits the y range to the data from time `after` on when the whole run's
/// range is much wider, noting the clipped extremes.
fn fit_after_transient(panel: &mut Panel, after: f64, unit: &str) {
    let Some(full) = data_range(panel.series.iter().map(|s| s.y.as_slice())) else {
        return;
    };
    let late: Vec<Vec<f64>> = panel
        .series
        .iter()
        .map(|s| {
            s.x.iter()
                .zip(&s.y)
                .filter(|(t, _)| **t >= after)
                .map(|(_, y)| *y)
                .collect()
        })
        .collect();
    let Some(late_range) = data_range(late.iter().map(Vec::as_slice)) else {
        return;
    };
    let (full_span, late_span) = (full[1] - full[0], late_range[1] - late_range[0]);
    if late_span > 0.0 && full_span > CLIP_SPAN_RATIO * late_span {
        let pad = 0.08 * late_span;
        panel.y_range = Some([late_range[0] - pad, late_range[1] + pad]);
        panel.notes.push(format!(
            "clipped; whole run {} .. {} {unit}",
            fmt_number(Some(full[0])),
            fmt_number(Some(full[1]))
        ));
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

/// Builds one figure of `runs` titled `<title>: <figure name>`.
pub fn figure(kind: FigureKind, runs: &[PlotRun], title: &str) -> Figure {
    let window = transient_window(runs);
    let after = window.map_or(f64::NEG_INFINITY, |w| w[1]);
    let shade = window.map(|x| Shade {
        x,
        label: "transient (first contact + metrics.transient_s)".into(),
    });
    let (panels, columns) = match kind {
        FigureKind::Position => (
            ["x", "y", "z"]
                .iter()
                .map(|n| channel_panel(runs, n, "m", true, after))
                .collect(),
            1,
        ),
        FigureKind::Posture => (
            ["roll", "pitch", "yaw"]
                .iter()
                .map(|n| channel_panel(runs, n, "deg", true, after))
                .collect(),
            1,
        ),
        FigureKind::Force => (
            ["Fx", "Fy", "Fz"]
                .iter()
                .map(|n| channel_panel(runs, n, "N", true, after))
                .collect(),
            1,
        ),
        FigureKind::Moment => (
            ["Mx", "My", "Mz"]
                .iter()
                .map(|n| channel_panel(runs, n, "N m", true, after))
                .collect(),
            1,
        ),
        FigureKind::Impedance => {
            let axes = runs.first().map(|r| r.scenario.axes);
            let active: Vec<usize> = (0..TASK_AXIS_NAMES.len())
                .filter(|&i| axes.is_some_and(|a| if i < 3 { a.force[i] } else { a.moment[i - 3] }))
                .collect();
            let mut panels = Vec::new();
            for q in ['K', 'C', 'M'] {
                for &i in &active {
                    let name = format!("{q}_{}", TASK_AXIS_NAMES[i]);
                    panels.push(channel_panel(
                        runs,
                        &name,
                        impedance_unit(q, i),
                        false,
                        after,
                    ));
                }
            }
            (panels, active.len().max(1))
        }
    };
    Figure {
        title: format!("{title}: {}", kind.name()),
        shade,
        panels,
        columns,
    }
}

/// Writes every figure of `runs` into `dir` as `<name>.svg`.
pub fn write_figures(dir: &Path, runs: &[PlotRun], title: &str) -> std::io::Result<()> {
    for kind in FigureKind::ALL {
        std::fs::write(
            dir.join(kind.file_name()),
            figure(kind, runs, title).to_svg(),
        )?;
    }
    Ok(())
}
