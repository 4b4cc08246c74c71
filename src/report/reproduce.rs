//! `dynimp reproduce`: every paper case with every impedance mode, and a
//! report a researcher can cite.
//!
//! The cases are the paper's scenario files other than
//! `wipe_fixed.toml` (which is `wipe_dynamic.toml` in fixed mode): the
//! nominal wipe, the wall tilted 30 degrees about x and about z, the stiffer
//! wall and the two vibration phases. Each runs with the impedance mode
//! overridden to `none`, `fixed` (the paper's Table 5) and `dynamic` (the
//! case file's own constants): 18 runs; the nominal dynamic case runs once
//! more with the physics and control steps halved, to show how far the
//! headline metrics are from converged in the step.
//!
//! The runs are independent, so they run in parallel (rayon); each run is
//! deterministic and shares nothing, so the results are bit-identical to
//! running them one by one. A run that fails (divergence, quarantine) is
//! recorded with its error and the others carry on.
//!
//! The report ([`Report`], written as `report.md` and `report.json`) holds,
//! for every row of the paper's results table (paper Section 6;
//! docs/paper-readings.md, 'Paper results table'), the paper's figure, ours and
//! a verdict computed from the two numbers: **met** when
//! |ours| <= |paper's|. Where the paper's figure is a maximum error we use
//! the maximum after the transient window (`metrics.transient_s` after first
//! contact), where it says "excluding spikes" the 99th percentile after the
//! transient, and where it gives a spike's height the peak of the signal;
//! the whole run's maximum is shown beside. A row the runs cannot measure
//! (a shortened horizon, a failed run) says so.

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::control::impedance::{ImpedanceParams, TASK_AXIS_NAMES};
use crate::metrics::Channel;
use crate::scenario::{Scenario, ScenarioError, ScenarioFile};
use crate::sim::{self, RunOptions, RunOutput, RunSummary};
use crate::task::Reference;

use super::figures::{self, FigureKind, PlotRun};
use super::{Provenance, fmt_number, summary_json};

/// The impedance modes every case runs with, in order.
pub const MODES: [&str; 3] = ["none", "fixed", "dynamic"];

/// A paper figure of Section 6 and the figure of ours that answers it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperFigure {
    /// The paper's figure number.
    pub number: u8,
    /// The paper's caption.
    pub caption: &'static str,
    /// Our counterpart.
    pub kind: FigureKind,
}

/// One paper case: a scenario file and the paper's figures of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CaseSpec {
    /// The scenario file's stem: the case's name in the report.
    pub stem: &'static str,
    /// What the case is, in words.
    pub title: &'static str,
    /// The paper's figures of this case.
    pub figures: &'static [PaperFigure],
}

const fn fig(number: u8, caption: &'static str, kind: FigureKind) -> PaperFigure {
    PaperFigure {
        number,
        caption,
        kind,
    }
}

const TILT_FIGURES: [PaperFigure; 2] = [
    fig(
        20,
        "Force waveform at a 30° angle to the wall",
        FigureKind::Force,
    ),
    fig(
        21,
        "Waveform of the moment at a 30° wall angle",
        FigureKind::Moment,
    ),
];

const VIBRATION_FIGURES: [PaperFigure; 2] = [
    fig(
        24,
        "Force waveform when the wall is vibrating",
        FigureKind::Force,
    ),
    fig(
        25,
        "Waveform of the moment when the wall is vibrating",
        FigureKind::Moment,
    ),
];

/// The paper's cases, in report order; the first is the nominal case.
pub const PAPER_CASES: [CaseSpec; 6] = [
    CaseSpec {
        stem: "wipe_dynamic",
        title: "Nominal wall wiping (Table 4)",
        figures: &[
            fig(
                12,
                "Comparison of positions before and after dynamic impedance adaptation",
                FigureKind::Position,
            ),
            fig(
                13,
                "Comparison of posture before and after applying dynamic impedance",
                FigureKind::Posture,
            ),
            fig(
                14,
                "Comparison of force before and after applying dynamic impedance",
                FigureKind::Force,
            ),
            fig(
                15,
                "Comparison of moments before and after applying dynamic impedance",
                FigureKind::Moment,
            ),
            fig(16, "Dynamized K_i", FigureKind::Impedance),
            fig(17, "Dynamized C_i", FigureKind::Impedance),
            fig(18, "Dynamized M_i", FigureKind::Impedance),
        ],
    },
    CaseSpec {
        stem: "tilted_wall_30",
        title: "Wall inclined 30 degrees about x, the wiping direction (Figure 19)",
        figures: &TILT_FIGURES,
    },
    CaseSpec {
        stem: "tilted_wall_30_about_z",
        title: "Wall inclined 30 degrees about z, the vertical (Figure 19, the other reading)",
        figures: &TILT_FIGURES,
    },
    CaseSpec {
        stem: "stiffer_wall_5pct",
        title: "Wall stiffness +5 %",
        figures: &[
            fig(
                22,
                "Force waveform when stiffness is increased by 5%",
                FigureKind::Force,
            ),
            fig(
                23,
                "Moment waveform when stiffness is increased by 5%",
                FigureKind::Moment,
            ),
        ],
    },
    CaseSpec {
        stem: "vibrating_wall",
        title: "Wall vibrating at 1 Hz, 0.05 m, sine phase (first toward the pad)",
        figures: &VIBRATION_FIGURES,
    },
    CaseSpec {
        stem: "vibrating_wall_cos",
        title: "Wall vibrating at 1 Hz, 0.05 m, cosine phase (starts at rest, first away)",
        figures: &VIBRATION_FIGURES,
    },
];

/// How our number of a row is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Measure {
    /// |e| at the run's end as % of |reference| there; the run must end at
    /// the paper's 0.8 s.
    FinalPctOfReference,
    /// max |e| after the transient.
    MaxAfterTransient,
    /// max |e| after the transient, % of the target.
    MaxAfterTransientPct,
    /// max |e| over `metrics.late_window_s`, % of the target; the run must
    /// reach the window's end.
    LateMaxPct,
    /// 99th percentile of |e| after the transient ("excluding spikes").
    P99AfterTransient,
    /// The same, % of the target.
    P99AfterTransientPct,
    /// The largest value of the signal itself over the run (a spike's height).
    Peak,
}

impl Measure {
    fn describe(self) -> &'static str {
        match self {
            Measure::FinalPctOfReference => "|error| at the end (0.8 s), % of |reference|",
            Measure::MaxAfterTransient => "max |error| after the transient",
            Measure::MaxAfterTransientPct => "max |error| after the transient, % of target",
            Measure::LateMaxPct => "max |error| in metrics.late_window_s, % of target",
            Measure::P99AfterTransient => "99th percentile |error| after the transient",
            Measure::P99AfterTransientPct => {
                "99th percentile |error| after the transient, % of target"
            }
            Measure::Peak => "largest value over the run",
        }
    }
}

/// One figure of the paper's results table.
struct RowSpec {
    notes_row: usize,
    cases: &'static [&'static str],
    mode: &'static str,
    quantity: &'static str,
    channel: &'static str,
    measure: Measure,
    paper: f64,
    paper_text: &'static str,
    unit: &'static str,
}

/// The paper's end of the wipe (s), where the position errors are quoted.
const PAPER_END_S: f64 = 0.8;

const NOMINAL: &[&str] = &["wipe_dynamic"];
const TILTS: &[&str] = &["tilted_wall_30", "tilted_wall_30_about_z"];
const VIBRATIONS: &[&str] = &["vibrating_wall", "vibrating_wall_cos"];

/// The paper's results table (docs/paper-readings.md, 'Paper results table'),
/// one entry per number.
const ROWS: [RowSpec; 16] = [
    RowSpec {
        notes_row: 1,
        cases: NOMINAL,
        mode: "dynamic",
        quantity: "position error at 0.8 s",
        channel: "x",
        measure: Measure::FinalPctOfReference,
        paper: 2.14e-3,
        paper_text: "2.14e-3 %",
        unit: "%",
    },
    RowSpec {
        notes_row: 1,
        cases: NOMINAL,
        mode: "dynamic",
        quantity: "position error at 0.8 s",
        channel: "y",
        measure: Measure::FinalPctOfReference,
        paper: 5.35e-7,
        paper_text: "5.35e-7 %",
        unit: "%",
    },
    RowSpec {
        notes_row: 1,
        cases: NOMINAL,
        mode: "dynamic",
        quantity: "position error at 0.8 s",
        channel: "z",
        measure: Measure::FinalPctOfReference,
        paper: 3.07e-5,
        paper_text: "3.07e-5 %",
        unit: "%",
    },
    RowSpec {
        notes_row: 2,
        cases: NOMINAL,
        mode: "dynamic",
        quantity: "posture error max",
        channel: "roll",
        measure: Measure::MaxAfterTransient,
        paper: 1e-2,
        paper_text: "~1e-2 deg",
        unit: "deg",
    },
    RowSpec {
        notes_row: 2,
        cases: NOMINAL,
        mode: "dynamic",
        quantity: "posture error max",
        channel: "pitch",
        measure: Measure::MaxAfterTransient,
        paper: 2.29e-2,
        paper_text: "2.29e-2 deg",
        unit: "deg",
    },
    RowSpec {
        notes_row: 2,
        cases: NOMINAL,
        mode: "dynamic",
        quantity: "posture error max",
        channel: "yaw",
        measure: Measure::MaxAfterTransient,
        paper: 1.81e-2,
        paper_text: "1.81e-2 deg",
        unit: "deg",
    },
    RowSpec {
        notes_row: 3,
        cases: NOMINAL,
        mode: "dynamic",
        quantity: "Fy max error",
        channel: "Fy",
        measure: Measure::MaxAfterTransientPct,
        paper: 2.05,
        paper_text: "2.05 % (at 0.17 s)",
        unit: "%",
    },
    RowSpec {
        notes_row: 4,
        cases: NOMINAL,
        mode: "fixed",
        quantity: "Fy oscillation 0.5-0.8 s",
        channel: "Fy",
        measure: Measure::LateMaxPct,
        paper: 1.0,
        paper_text: "~1 %",
        unit: "%",
    },
    RowSpec {
        notes_row: 5,
        cases: NOMINAL,
        mode: "dynamic",
        quantity: "Mx, Mz max error",
        channel: "Mx",
        measure: Measure::MaxAfterTransient,
        paper: 1.0e-4,
        paper_text: "1.0e-4 N m",
        unit: "N m",
    },
    RowSpec {
        notes_row: 5,
        cases: NOMINAL,
        mode: "dynamic",
        quantity: "Mx, Mz max error",
        channel: "Mz",
        measure: Measure::MaxAfterTransient,
        paper: 1.0e-2,
        paper_text: "1.0e-2 N m",
        unit: "N m",
    },
    RowSpec {
        notes_row: 6,
        cases: TILTS,
        mode: "dynamic",
        quantity: "Fy start spike",
        channel: "Fy",
        measure: Measure::Peak,
        paper: 11.0,
        paper_text: "~11 N",
        unit: "N",
    },
    RowSpec {
        notes_row: 6,
        cases: TILTS,
        mode: "dynamic",
        quantity: "Fy max error excluding spikes",
        channel: "Fy",
        measure: Measure::P99AfterTransientPct,
        paper: 1.0,
        paper_text: "1 %",
        unit: "%",
    },
    RowSpec {
        notes_row: 7,
        cases: TILTS,
        mode: "dynamic",
        quantity: "Mx / Mz max error excluding spikes",
        channel: "Mx",
        measure: Measure::P99AfterTransient,
        paper: -0.0058,
        paper_text: "-0.0058 N m",
        unit: "N m",
    },
    RowSpec {
        notes_row: 7,
        cases: TILTS,
        mode: "dynamic",
        quantity: "Mx / Mz max error excluding spikes",
        channel: "Mz",
        measure: Measure::P99AfterTransient,
        paper: 0.0007,
        paper_text: "0.0007 N m",
        unit: "N m",
    },
    RowSpec {
        notes_row: 8,
        cases: &["stiffer_wall_5pct"],
        mode: "dynamic",
        quantity: "Fy largest spike",
        channel: "Fy",
        measure: Measure::MaxAfterTransientPct,
        paper: 4.0,
        paper_text: "4 %",
        unit: "%",
    },
    RowSpec {
        notes_row: 9,
        cases: VIBRATIONS,
        mode: "dynamic",
        quantity: "Fy max error",
        channel: "Fy",
        measure: Measure::MaxAfterTransientPct,
        paper: 3.5,
        paper_text: "3.5 % (at 0.14 s)",
        unit: "%",
    },
];

/// Number of rows in the paper's results table (docs/paper-readings.md,
/// 'Paper results table').
pub const N_PAPER_ROWS: usize = 9;

/// A case with its validated scenario.
#[derive(Debug, Clone)]
pub struct Case {
    /// The case.
    pub spec: CaseSpec,
    /// Its scenario as the file gives it.
    pub scenario: Scenario,
}

/// Loads every paper case from `dir` (`dir/<stem>.toml`).
pub fn load_cases(dir: &Path) -> Result<Vec<Case>, ScenarioError> {
    PAPER_CASES
        .iter()
        .map(|spec| {
            Ok(Case {
                spec: *spec,
                scenario: Scenario::load(&dir.join(format!("{}.toml", spec.stem)))?,
            })
        })
        .collect()
}

/// Options of a reproduction.
#[derive(Clone, Copy, Default)]
pub struct ReproduceOptions<'a> {
    /// Run every case over this horizon (s) instead of its own duration: the
    /// path is cut short at the same speed (the start and the speed of the
    /// wipe are kept). For quick checks; rows that need the full run are
    /// then "not measurable".
    pub horizon_s: Option<f64>,
    /// Run one after another instead of in parallel.
    pub sequential: bool,
    /// Called with the fraction of runs done (0..1) as runs finish.
    pub progress: Option<&'a (dyn Fn(f64) + Sync)>,
}

/// One run of the reproduction.
#[derive(Debug, Clone)]
pub struct RunRecord {
    /// The case's stem.
    pub case: String,
    /// The impedance mode.
    pub mode: String,
    /// Whether this is the convergence run at half the step.
    pub half_step: bool,
    /// The scenario as run (mode, horizon and step applied).
    pub scenario: Scenario,
    /// The output, or the run's error message.
    pub result: Result<RunOutput, String>,
}

impl RunRecord {
    fn summary(&self) -> Option<&RunSummary> {
        self.result.as_ref().ok().map(|o| &o.summary)
    }
}

/// `file` with its impedance mode replaced by `mode`: `none`; `fixed` with
/// the file's constants if it is fixed, else Table 5; `dynamic` with the
/// file's constants if it is dynamic, else the documented defaults.
fn with_mode(file: &ScenarioFile, mode: &str) -> ScenarioFile {
    let mut f = file.clone();
    f.impedance = match (mode, &file.impedance) {
        ("none", _) => ImpedanceParams::None,
        ("fixed", p @ ImpedanceParams::Fixed { .. }) => p.clone(),
        ("fixed", _) => ImpedanceParams::default(),
        (_, p @ ImpedanceParams::Dynamic { .. }) => p.clone(),
        // The dynamic defaults are the ones serde fills in for `mode = "dynamic"`.
        _ => serde_json::from_value(serde_json::json!({ "mode": "dynamic" }))
            .expect("the dynamic mode has defaults for every constant"),
    };
    f
}

/// `file` cut to `horizon_s` (s) at the same wiping speed.
fn with_horizon(file: &ScenarioFile, horizon_s: f64) -> ScenarioFile {
    let mut f = file.clone();
    let s = horizon_s / file.task.duration_s;
    for i in 0..3 {
        f.task.end_m[i] = file.task.start_m[i] + (file.task.end_m[i] - file.task.start_m[i]) * s;
    }
    f.task.duration_s = horizon_s;
    f
}

/// `file` with the physics and control steps halved (their ratio kept).
fn with_half_step(file: &ScenarioFile) -> ScenarioFile {
    let mut f = file.clone();
    f.physics.dt /= 2.0;
    f.controller.control_dt_s /= 2.0;
    f
}

/// The scenarios to run: every case in every mode, then the nominal dynamic
/// case at half the step.
fn plan(
    cases: &[Case],
    horizon_s: Option<f64>,
) -> Result<Vec<(String, String, bool, Scenario)>, ScenarioError> {
    let mut plan = Vec::new();
    for case in cases {
        let base = match horizon_s {
            Some(h) => with_horizon(&case.scenario.file, h),
            None => case.scenario.file.clone(),
        };
        let mut variants: Vec<(String, bool, ScenarioFile)> = MODES
            .iter()
            .map(|m| (m.to_string(), false, with_mode(&base, m)))
            .collect();
        if case.spec.stem == PAPER_CASES[0].stem {
            variants.push((
                "dynamic".into(),
                true,
                with_half_step(&with_mode(&base, "dynamic")),
            ));
        }
        for (mode, half, file) in variants {
            let scenario =
                Scenario::from_file(file, case.scenario.name.clone(), &case.scenario.path)?;
            plan.push((case.spec.stem.to_string(), mode, half, scenario));
        }
    }
    Ok(plan)
}

/// Every run of a reproduction and its report.
#[derive(Debug, Clone)]
pub struct Reproduction {
    /// The runs, in plan order (case by case, modes in [`MODES`] order, the
    /// half-step run after the nominal case's modes).
    pub runs: Vec<RunRecord>,
    /// The report.
    pub report: Report,
}

/// Runs every case in every mode and builds the report. Fails only on a
/// scenario that does not validate after the overrides; a failing run is
/// recorded in the report.
pub fn reproduce(
    cases: &[Case],
    options: &ReproduceOptions,
) -> Result<Reproduction, ScenarioError> {
    let plan = plan(cases, options.horizon_s)?;
    let total = plan.len();
    let done = AtomicUsize::new(0);
    let started = Instant::now();
    let run_one = |(case, mode, half_step, scenario): &(String, String, bool, Scenario)| {
        let result = sim::run(scenario, &RunOptions::default()).map_err(|e| e.to_string());
        let n = done.fetch_add(1, Ordering::Relaxed) + 1;
        if let Some(progress) = options.progress {
            progress(n as f64 / total as f64);
        }
        RunRecord {
            case: case.clone(),
            mode: mode.clone(),
            half_step: *half_step,
            scenario: scenario.clone(),
            result,
        }
    };
    let runs: Vec<RunRecord> = if options.sequential {
        plan.iter().map(run_one).collect()
    } else {
        plan.par_iter().map(run_one).collect()
    };
    let wall_time_s = started.elapsed().as_secs_f64();
    let threads = if options.sequential {
        1
    } else {
        rayon::current_num_threads()
    };
    let report = Report::build(cases, &runs, options.horizon_s, wall_time_s, threads);
    Ok(Reproduction { runs, report })
}

/// One number of the paper's results table against ours.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Row of the paper's results table (docs/paper-readings.md,
    /// 'Paper results table'; 1-based).
    pub notes_row: usize,
    /// The case (scenario file stem).
    pub case: String,
    /// The impedance mode of the run.
    pub mode: String,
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
    /// `met` (|ours| <= |paper|), `not met`, or `not measurable`.
    pub verdict: String,
    /// Why it is not met or not measurable, when it is not a plain comparison.
    pub reason: Option<String>,
}

/// The headline numbers of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunLine {
    /// The case.
    pub case: String,
    /// The impedance mode.
    pub mode: String,
    /// Physics step (s).
    pub dt: f64,
    /// `ok` or `failed`.
    pub status: String,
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

/// A paper figure and our counterpart.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FigureLink {
    /// The paper's figure number.
    pub paper_figure: u8,
    /// The paper's caption.
    pub caption: String,
    /// The case.
    pub case: String,
    /// Our figure, relative to the report's folder (null when none).
    pub ours: Option<String>,
    /// What to look at.
    pub note: String,
}

/// A case in words.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseText {
    /// The case.
    pub case: String,
    /// Its title.
    pub title: String,
    /// The scenario file.
    pub file: String,
    /// What the runs show, generated from the numbers.
    pub paragraph: String,
}

/// A parameter of the runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Parameter {
    /// The scenario key (dotted), or a name.
    pub key: String,
    /// Its value, as JSON text.
    pub value: String,
}

/// Where a case's scenario differs from the nominal one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseDifference {
    /// The case.
    pub case: String,
    /// The scenario key.
    pub key: String,
    /// The nominal value.
    pub nominal: String,
    /// The case's value.
    pub value: String,
}

/// The reading the project adopted for an ambiguous point of the paper.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reading {
    /// The point (see docs/paper-readings.md).
    pub point: String,
    /// The reading, with the values used.
    pub reading: String,
}

/// The reproduction report: `report.json`, and `report.md` in words.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// The dynimp version.
    pub dynimp_version: String,
    /// The git commit of the source tree, or null.
    pub git_commit: Option<String>,
    /// The horizon override (s), null for the scenarios' own durations.
    pub horizon_s: Option<f64>,
    /// Wall-clock time of all the runs (s).
    pub wall_time_s: f64,
    /// Threads the runs used.
    pub threads: usize,
    /// How the verdicts are decided.
    pub rule: String,
    /// The paper's table against ours.
    pub rows: Vec<Row>,
    /// Every run's headline numbers.
    pub runs: Vec<RunLine>,
    /// The half-step check.
    pub convergence: Convergence,
    /// Section 6's figures and ours.
    pub figures: Vec<FigureLink>,
    /// Each case in words.
    pub cases: Vec<CaseText>,
    /// The nominal case's parameters (every key of the resolved scenario).
    pub parameters: Vec<Parameter>,
    /// Table 5: the constants of mode `fixed`.
    pub fixed_impedance: Vec<Parameter>,
    /// What each case changes relative to the nominal one.
    pub case_differences: Vec<CaseDifference>,
    /// The readings of the ambiguous points.
    pub readings: Vec<Reading>,
}

/// A statistic of a channel, read from the summary's JSON form.
fn stat(summary: &RunSummary, channel: &str, statistic: &str) -> Option<f64> {
    let channel = Channel::from_name(channel)?;
    summary.metrics.get(channel).and_then(|m| {
        serde_json::to_value(m)
            .ok()?
            .get(statistic)
            .and_then(Value::as_f64)
    })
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

/// The peak of a trace channel and its time.
fn peak(output: &RunOutput, channel: &str) -> Option<(f64, f64)> {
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

/// `met` when |ours| <= |paper|.
pub fn verdict(ours: f64, paper: f64) -> &'static str {
    if ours.is_finite() && ours.abs() <= paper.abs() {
        "met"
    } else {
        "not met"
    }
}

/// The rule the verdicts follow, for the report.
const RULE: &str = "A row is met when |ours| <= |paper's figure| (a '~' figure taken at face value). \
Paper maxima are compared with our max |error| after the transient window (the first \
metrics.transient_s = 0.05 s of contact; the whole run's max is shown beside), 'excluding spikes' \
with the 99th percentile of |error| after the transient, a spike's height with the signal's \
peak, and position errors at 0.8 s with |error| / |reference| at the end of the run.";

fn find<'r>(runs: &'r [RunRecord], case: &str, mode: &str, half: bool) -> Option<&'r RunRecord> {
    runs.iter()
        .find(|r| r.case == case && r.mode == mode && r.half_step == half)
}

/// Our number of one row in one run.
fn measure_row(spec: &RowSpec, record: &RunRecord) -> Row {
    let mut row = Row {
        notes_row: spec.notes_row,
        case: record.case.clone(),
        mode: spec.mode.to_string(),
        quantity: spec.quantity.to_string(),
        channel: spec.channel.to_string(),
        measure: spec.measure.describe().to_string(),
        unit: spec.unit.to_string(),
        paper: spec.paper,
        paper_text: spec.paper_text.to_string(),
        ours: None,
        at_s: None,
        whole_run_max: None,
        verdict: "not met".into(),
        reason: None,
    };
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
    let pct = spec.unit == "%";
    let whole = |key: &str| stat(s, spec.channel, key);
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
                let e = whole("final_error").unwrap_or(f64::NAN);
                Ok((e.abs() / reference[idx].abs() * 100.0, Some(s.sim_time_s)))
            }
        }
        Measure::MaxAfterTransient | Measure::MaxAfterTransientPct => {
            let key = if pct {
                "max_abs_error_after_transient_pct"
            } else {
                "max_abs_error_after_transient"
            };
            row.whole_run_max = whole(if pct {
                "max_abs_error_pct"
            } else {
                "max_abs_error"
            });
            whole(key)
                .map(|v| {
                    (
                        v,
                        time_of_max_error(output, spec.channel, transient_end, f64::INFINITY),
                    )
                })
                .ok_or_else(|| format!("summary.json has no {key} for {}", spec.channel))
        }
        Measure::LateMaxPct => {
            if s.sim_time_s + 1e-9 < m.late_window_s[1] {
                Err(format!(
                    "the run ends at {} s, before the late window {:?} s ends",
                    s.sim_time_s, m.late_window_s
                ))
            } else {
                whole("max_abs_error_late_pct")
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
        Measure::P99AfterTransient | Measure::P99AfterTransientPct => {
            let key = if pct {
                "p99_abs_error_after_transient_pct"
            } else {
                "p99_abs_error_after_transient"
            };
            row.whole_run_max = whole(if pct {
                "max_abs_error_pct"
            } else {
                "max_abs_error"
            });
            whole(key)
                .map(|v| (v, None))
                .ok_or_else(|| format!("summary.json has no {key} for {}", spec.channel))
        }
        Measure::Peak => peak(output, spec.channel)
            .map(|(t, v)| (v, Some(t)))
            .ok_or_else(|| format!("the trace has no {} column", spec.channel)),
    };
    match measured {
        Ok((v, at)) => {
            row.ours = Some(v);
            row.at_s = at;
            row.verdict = verdict(v, spec.paper).into();
        }
        Err(reason) => {
            row.verdict = "not measurable".into();
            row.reason = Some(reason);
        }
    }
    row
}

/// Every scalar of a JSON value as `(dotted key, JSON text)`.
fn flatten(prefix: &str, v: &Value, out: &mut Vec<(String, String)>) {
    match v {
        Value::Object(map) => {
            for (k, v) in map {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&key, v, out);
            }
        }
        other => out.push((prefix.to_string(), other.to_string())),
    }
}

fn flat_file(file: &ScenarioFile) -> Vec<(String, String)> {
    let mut out = Vec::new();
    flatten(
        "",
        &serde_json::to_value(file).expect("a scenario serialises"),
        &mut out,
    );
    out
}

/// A number for the prose: four significant digits.
fn num(v: f64) -> String {
    fmt_number(Some(v))
}

/// The headline numbers of a run.
fn run_line(r: &RunRecord) -> RunLine {
    let s = r.summary();
    let g = |c: &str, k: &str| s.and_then(|s| stat(s, c, k));
    RunLine {
        case: r.case.clone(),
        mode: if r.half_step {
            format!("{} (dt/2)", r.mode)
        } else {
            r.mode.clone()
        },
        dt: r.scenario.file.physics.dt,
        status: if r.result.is_ok() { "ok" } else { "failed" }.into(),
        error: r.result.as_ref().err().cloned(),
        sim_time_s: s.map(|s| s.sim_time_s),
        wall_time_s: s.map(|s| s.wall_time_s),
        fy_max_after_transient_pct: g("Fy", "max_abs_error_after_transient_pct"),
        fy_p99_after_transient_pct: g("Fy", "p99_abs_error_after_transient_pct"),
        fy_late_max_pct: g("Fy", "max_abs_error_late_pct"),
        mx_max_after_transient: g("Mx", "max_abs_error_after_transient"),
        mz_max_after_transient: g("Mz", "max_abs_error_after_transient"),
        x_final_error: g("x", "final_error"),
        contact_loss_fraction: s.and_then(|s| s.contact_loss_fraction),
        torque_saturation_fraction: s.map(|s| s.torque_saturation_fraction),
    }
}

/// The headline metrics of the convergence check.
const HEADLINE: [(&str, &str); 9] = [
    ("x", "final_error"),
    ("Fy", "max_abs_error_after_transient_pct"),
    ("Fy", "p99_abs_error_after_transient_pct"),
    ("Fy", "max_abs_error_late_pct"),
    ("Mx", "max_abs_error_after_transient"),
    ("Mz", "max_abs_error_after_transient"),
    ("roll", "max_abs_error_after_transient"),
    ("pitch", "max_abs_error_after_transient"),
    ("yaw", "max_abs_error_after_transient"),
];

fn convergence(runs: &[RunRecord]) -> Convergence {
    let nominal = PAPER_CASES[0].stem;
    let a = find(runs, nominal, "dynamic", false);
    let b = find(runs, nominal, "dynamic", true);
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
        .map(|(c, k)| {
            let va = sa.and_then(|s| stat(s, c, k));
            let vb = sb.and_then(|s| stat(s, c, k));
            let change = va.zip(vb).map(|(a, b)| b - a);
            let unit = if k.ends_with("_pct") {
                "%".to_string()
            } else {
                sa.or(sb)
                    .and_then(|s| s.metrics.get(Channel::from_name(c)?))
                    .map(|m| m.unit.clone())
                    .unwrap_or_default()
            };
            ConvergenceRow {
                channel: c.to_string(),
                statistic: k.to_string(),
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

/// The paragraph of one case, from its runs' numbers and its rows.
fn case_paragraph(spec: &CaseSpec, runs: &[RunRecord], rows: &[Row]) -> String {
    let mut p = Vec::new();
    let by_mode: Vec<(&str, Option<&RunRecord>)> = MODES
        .iter()
        .map(|m| (*m, find(runs, spec.stem, m, false)))
        .collect();
    for (mode, r) in &by_mode {
        if let Some(RunRecord { result: Err(e), .. }) = r {
            p.push(format!("The {mode}-impedance run failed: {e}."));
        }
    }
    let fy = |mode: &str, key: &str| {
        by_mode
            .iter()
            .find(|(m, _)| *m == mode)
            .and_then(|(_, r)| r.and_then(RunRecord::summary))
            .and_then(|s| stat(s, "Fy", key))
    };
    if let Some(RunRecord {
        result: Ok(out),
        scenario,
        ..
    }) = find(runs, spec.stem, "dynamic", false)
    {
        let s = &out.summary;
        let target = scenario.file.task.force_n[1];
        let mut text = format!(
            "With dynamic impedance the pad touches the wall at t = {} s",
            num(s.first_contact_s.unwrap_or(f64::NAN))
        );
        if let Some((t, v)) = peak(out, "Fy") {
            text += &format!("; Fy peaks at {} N at t = {} s", num(v), num(t));
        }
        if let (Some(max), Some(p99)) = (
            stat(s, "Fy", "max_abs_error_after_transient_pct"),
            stat(s, "Fy", "p99_abs_error_after_transient_pct"),
        ) {
            text += &format!(
                "; after the {} s transient Fy stays within {} % of the {} N target (99 % of the samples within {} %)",
                num(scenario.file.metrics.transient_s),
                num(max),
                num(target),
                num(p99)
            );
        }
        if let (Some(mx), Some(mz)) = (
            stat(s, "Mx", "max_abs_error_after_transient"),
            stat(s, "Mz", "max_abs_error_after_transient"),
        ) {
            text += &format!(", and Mx, Mz within {} N m and {} N m", num(mx), num(mz));
        }
        text += ".";
        p.push(text);
        p.push(match s.contact_loss_fraction {
            None => "The pad never touches the wall.".to_string(),
            Some(lost) if lost > 0.0 => format!(
                "Contact is lost on {} % of the steps after first contact.",
                num(100.0 * lost)
            ),
            Some(_) => "Contact is never lost after first contact.".to_string(),
        });
        // What the dynamic impedance did, so that it cannot pass for fixed.
        let imp = &s.impedance;
        let axes: Vec<usize> = (0..TASK_AXIS_NAMES.len())
            .filter(|&i| imp.stiffness_range[i] != [0.0, 0.0])
            .collect();
        if !axes.is_empty() {
            let parts: Vec<String> = axes
                .iter()
                .map(|&i| {
                    format!(
                        "K_{} {} .. {} (floor active on {} % of updates)",
                        TASK_AXIS_NAMES[i],
                        num(imp.stiffness_range[i][0]),
                        num(imp.stiffness_range[i][1]),
                        num(100.0 * imp.floor_active_fraction[i])
                    )
                })
                .collect();
            p.push(format!(
                "The dynamic stiffness ranged over {}.",
                parts.join(", ")
            ));
        }
    }
    // The modes against each other.
    let key = "max_abs_error_after_transient_pct";
    let values: Vec<(&str, f64)> = MODES
        .iter()
        .filter_map(|m| fy(m, key).map(|v| (*m, v)))
        .collect();
    if values.len() > 1 {
        let best = values
            .iter()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .expect("two values");
        let list: Vec<String> = values
            .iter()
            .map(|(m, v)| format!("{m} {} %", num(*v)))
            .collect();
        p.push(format!(
            "Fy max error after the transient by impedance mode: {}; the lowest is {}.",
            list.join(", "),
            best.0
        ));
    }
    let late = "max_abs_error_late_pct";
    if let (Some(f), Some(d)) = (fy("fixed", late), fy("dynamic", late)) {
        let cmp = if d < f {
            "lower than"
        } else if d > f {
            "higher than"
        } else {
            "equal to"
        };
        p.push(format!(
            "In the late window the Fy error is {} % with dynamic impedance, {cmp} the {} % of fixed impedance (the paper reports dynamic improving on fixed).",
            num(d),
            num(f)
        ));
    }
    // Against the paper.
    let mine: Vec<&Row> = rows.iter().filter(|r| r.case == spec.stem).collect();
    if !mine.is_empty() {
        let met = mine.iter().filter(|r| r.verdict == "met").count();
        let misses: Vec<String> = mine
            .iter()
            .filter(|r| r.verdict != "met")
            .map(|r| match (r.ours, &r.reason) {
                (Some(v), _) => format!(
                    "{} ({}) is {} {} against the paper's {}",
                    r.quantity,
                    r.channel,
                    num(v),
                    r.unit,
                    r.paper_text
                ),
                (None, Some(why)) => format!("{} ({}): {why}", r.quantity, r.channel),
                (None, None) => format!("{} ({})", r.quantity, r.channel),
            })
            .collect();
        let mut text = format!("Against the paper: {met} of {} figures met", mine.len());
        if !misses.is_empty() {
            text += &format!("; not met: {}", misses.join("; "));
        }
        text += ".";
        p.push(text);
    }
    p.join(" ")
}

/// Text for a Markdown table cell: `|` escaped.
fn md_cell(text: &str) -> String {
    text.replace('|', "\\|")
}

/// The readings of the ambiguous points, with the values used.
fn readings(cases: &[Case], runs: &[RunRecord]) -> Vec<Reading> {
    let file_of = |stem: &str| {
        cases
            .iter()
            .find(|c| c.spec.stem == stem)
            .map(|c| &c.scenario)
    };
    let mut out = Vec::new();
    if let Some(nominal) = cases.first().map(|c| &c.scenario) {
        let d: Vec<String> = nominal.arm.joints.iter().map(|j| num(j.damping)).collect();
        out.push(Reading {
            point: "D J^T a mapped to task axes (Section 4.2)".into(),
            reading: format!(
                "s = D J^T a, read literally: component i of the joint-indexed vector drives task axis i (x, y, z, roll, pitch, yaw). \
                 D = diag({}) N m s/rad is the URDF's viscous joint damping, J the tool Jacobian in world axes, and a the joint \
                 accelerations estimated by a backward difference of the measured joint rates at the control period, low-passed at \
                 controller.accel_filter_hz = {} Hz (src/control/mod.rs).",
                d.join(", "),
                num(nominal.file.controller.accel_filter_hz)
            ),
        });
        let imp = with_mode(&nominal.file, "dynamic").impedance;
        if let ImpedanceParams::Dynamic {
            design_gain,
            zeta,
            omega_n,
            s_floor,
        } = imp
        {
            let floor = find(runs, PAPER_CASES[0].stem, "dynamic", false)
                .and_then(RunRecord::summary)
                .map(|s| {
                    let parts: Vec<String> = (0..TASK_AXIS_NAMES.len())
                        .filter(|&i| s.impedance.stiffness_range[i] != [0.0, 0.0])
                        .map(|i| {
                            format!(
                                "{} {} %",
                                TASK_AXIS_NAMES[i],
                                num(100.0 * s.impedance.floor_active_fraction[i])
                            )
                        })
                        .collect();
                    format!(
                        " In the nominal dynamic run the floor was active on {} of the updates.",
                        parts.join(", ")
                    )
                })
                .unwrap_or_default();
            out.push(Reading {
                point: "Regularisation of K_i = K (D J^T a) (Sections 4.2-4.3)".into(),
                reading: format!(
                    "s_i is replaced by max(|s_i|, s_floor): a floor on the magnitude, the sign dropped, so K_i >= K s_floor = {} > 0 \
                     and M_i, C_i never vanish. K = impedance.design_gain = {}, zeta = {}, w_n = {} rad/s, s_floor = {}; \
                     M_i = K_i / w_n^2, C_i = 2 zeta K_i / w_n.{floor}",
                    num(design_gain * s_floor),
                    num(design_gain),
                    num(zeta),
                    num(omega_n),
                    num(s_floor)
                ),
            });
        }
    }
    let tilts: Vec<String> = TILTS
        .iter()
        .filter_map(|stem| {
            file_of(stem).map(|s| {
                format!(
                    "{stem}: {} deg about {:?}",
                    num(s.file.wall.tilt_deg),
                    s.file.wall.tilt_axis
                )
            })
        })
        .collect();
    out.push(Reading {
        point: "Tilt axis of the 30-degree wall (Figure 19)".into(),
        reading: format!(
            "The paper does not name it; both readings run: {}. The tilt pivots about an axis through the path's start; the \
             position references do not tilt, the posture reference is flush with the tilted wall.",
            tilts.join("; ")
        ),
    });
    let phases: Vec<String> = VIBRATIONS
        .iter()
        .filter_map(|stem| {
            file_of(stem).map(|s| {
                let m = s.file.wall.motion;
                format!(
                    "{stem}: A = {} m, f = {} Hz, phi = {} rad",
                    num(m.amplitude_m),
                    num(m.frequency_hz),
                    num(m.phase_rad)
                )
            })
        })
        .collect();
    out.push(Reading {
        point: "Phase of the wall vibration (Section 6.2)".into(),
        reading: format!(
            "The wall moves along its outward normal by w(t) = A (sin(2 pi f t + phi) - sin phi); both phases run: {}. \
             phi = 0 moves first toward the pad at full speed from t = 0; phi = pi/2 is A (cos(2 pi f t) - 1): it starts at rest \
             and first moves away.",
            phases.join("; ")
        ),
    });
    if let ImpedanceParams::Fixed { inertia, .. } = ImpedanceParams::default() {
        out.push(Reading {
            point: "Table 5's flattened inertia row \"0100101\"".into(),
            reading: format!(
                "Read as M_i = {inertia:?} (x, y, z, roll, pitch, yaw); mode fixed in this report uses Table 5."
            ),
        });
    }
    out.push(Reading {
        point: "Which of our statistics answers the paper's figures".into(),
        reading: RULE.into(),
    });
    out
}

impl Report {
    fn build(
        cases: &[Case],
        runs: &[RunRecord],
        horizon_s: Option<f64>,
        wall_time_s: f64,
        threads: usize,
    ) -> Report {
        let provenance = Provenance::current("");
        let mut rows = Vec::new();
        for spec in &ROWS {
            for case in spec.cases {
                match find(runs, case, spec.mode, false) {
                    Some(record) => rows.push(measure_row(spec, record)),
                    None => rows.push(Row {
                        notes_row: spec.notes_row,
                        case: case.to_string(),
                        mode: spec.mode.into(),
                        quantity: spec.quantity.into(),
                        channel: spec.channel.into(),
                        measure: spec.measure.describe().into(),
                        unit: spec.unit.into(),
                        paper: spec.paper,
                        paper_text: spec.paper_text.into(),
                        ours: None,
                        at_s: None,
                        whole_run_max: None,
                        verdict: "not measurable".into(),
                        reason: Some("the case was not run".into()),
                    }),
                }
            }
        }
        let mut figures = vec![];
        for case in cases {
            for f in case.spec.figures {
                let note = match f.kind {
                    FigureKind::Impedance => format!(
                        "panels {} of the fixed and dynamic runs",
                        match f.number {
                            16 => "K_*",
                            17 => "C_*",
                            _ => "M_*",
                        }
                    ),
                    _ => "none, fixed and dynamic impedance overlaid".into(),
                };
                figures.push(FigureLink {
                    paper_figure: f.number,
                    caption: f.caption.into(),
                    case: case.spec.stem.into(),
                    ours: Some(format!("{}/{}", case.spec.stem, f.kind.file_name())),
                    note,
                });
            }
            if case.spec.stem == TILTS[0] {
                figures.push(FigureLink {
                    paper_figure: 19,
                    caption: "Three-dimensional model of a wall at a 30° angle".into(),
                    case: case.spec.stem.into(),
                    ours: None,
                    note: "a drawing of the setup, no data: the walls are tilted_wall_30.toml and tilted_wall_30_about_z.toml".into(),
                });
            }
        }
        figures.sort_by_key(|f| f.paper_figure);
        let case_texts = cases
            .iter()
            .map(|c| CaseText {
                case: c.spec.stem.into(),
                title: c.spec.title.into(),
                file: c.scenario.path.display().to_string(),
                paragraph: case_paragraph(&c.spec, runs, &rows),
            })
            .collect();
        let (parameters, case_differences) = match cases.first() {
            Some(nominal) => {
                let base = flat_file(&nominal.scenario.file);
                let parameters = base
                    .iter()
                    .filter(|(k, _)| k != "description")
                    .map(|(k, v)| Parameter {
                        key: k.clone(),
                        value: v.clone(),
                    })
                    .collect();
                let mut diffs = Vec::new();
                for case in &cases[1..] {
                    for (k, v) in flat_file(&case.scenario.file) {
                        let nominal_value = base.iter().find(|(bk, _)| *bk == k).map(|(_, v)| v);
                        if k != "description" && nominal_value != Some(&v) {
                            diffs.push(CaseDifference {
                                case: case.spec.stem.into(),
                                key: k,
                                nominal: nominal_value.cloned().unwrap_or_else(|| "-".into()),
                                value: v,
                            });
                        }
                    }
                }
                (parameters, diffs)
            }
            None => (Vec::new(), Vec::new()),
        };
        let mut fixed = Vec::new();
        flatten(
            "impedance",
            &serde_json::to_value(ImpedanceParams::default()).expect("serialises"),
            &mut fixed,
        );
        Report {
            dynimp_version: provenance.dynimp_version,
            git_commit: provenance.git_commit,
            horizon_s,
            wall_time_s,
            threads,
            rule: RULE.into(),
            rows,
            runs: runs.iter().map(run_line).collect(),
            convergence: convergence(runs),
            figures,
            cases: case_texts,
            parameters,
            fixed_impedance: fixed
                .into_iter()
                .map(|(key, value)| Parameter { key, value })
                .collect(),
            case_differences,
            readings: readings(cases, runs),
        }
    }

    /// The table of the paper's figures against ours, as Markdown.
    pub fn rows_markdown(&self) -> String {
        let o = |v: Option<f64>| fmt_number(v);
        let mut s = String::new();
        s += "| paper row | case | mode | quantity | channel | paper | ours | unit | at t (s) | whole-run max | verdict |\n";
        s += "| ---: | --- | --- | --- | --- | ---: | ---: | --- | ---: | ---: | --- |\n";
        for r in &self.rows {
            let verdict = match &r.reason {
                Some(why) => format!("{} ({})", r.verdict, md_cell(why)),
                None => r.verdict.clone(),
            };
            s += &format!(
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | **{verdict}** |\n",
                r.notes_row,
                r.case,
                r.mode,
                r.quantity,
                r.channel,
                r.paper_text,
                o(r.ours),
                r.unit,
                o(r.at_s),
                o(r.whole_run_max)
            );
        }
        let met = self.rows.iter().filter(|r| r.verdict == "met").count();
        s += &format!("\n{met} of {} figures met.\n", self.rows.len());
        s
    }

    /// The report as Markdown (`report.md`).
    pub fn to_markdown(&self) -> String {
        let o = |v: Option<f64>| fmt_number(v);
        let mut s = String::new();
        s += "# dynimp reproduction of Hosoyama & Huang (2026), Section 6\n\n";
        s += &format!(
            "dynimp {}, commit {}. {} runs in {:.2} s on {} thread(s){}.\n\n",
            self.dynimp_version,
            self.git_commit.as_deref().unwrap_or("unknown"),
            self.runs.len(),
            self.wall_time_s,
            self.threads,
            match self.horizon_s {
                Some(h) => format!(", every case cut to a {h} s horizon"),
                None => String::new(),
            }
        );
        s += "## The paper's figures against ours\n\n";
        s += &self.rule;
        s += "\n\n";
        s += &self.rows_markdown();
        s += "\n";

        s += "## The cases\n\n";
        for c in &self.cases {
            s += &format!("### {} ({})\n\n{}\n\n", c.title, c.file, c.paragraph);
        }

        s += "## Section 6's figures and ours\n\n| paper | caption | ours | note |\n| --- | --- | --- | --- |\n";
        for f in &self.figures {
            let ours = f
                .ours
                .as_ref()
                .map_or("-".to_string(), |p| format!("[{p}]({p})"));
            s += &format!(
                "| Figure {} | {} | {ours} | {} |\n",
                f.paper_figure, f.caption, f.note
            );
        }

        s += "\n## Every run\n\n| case | mode | dt (s) | status | Fy max after transient (%) | Fy p99 (%) | Fy late max (%) | Mx max (N m) | Mz max (N m) | x final error (m) | contact loss | torque saturation | wall time (s) |\n";
        s += "| --- | --- | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
        for r in &self.runs {
            let status = match &r.error {
                Some(e) => format!("failed: {}", md_cell(e)),
                None => r.status.clone(),
            };
            s += &format!(
                "| {} | {} | {} | {status} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                r.case,
                r.mode,
                o(Some(r.dt)),
                o(r.fy_max_after_transient_pct),
                o(r.fy_p99_after_transient_pct),
                o(r.fy_late_max_pct),
                o(r.mx_max_after_transient),
                o(r.mz_max_after_transient),
                o(r.x_final_error),
                o(r.contact_loss_fraction),
                o(r.torque_saturation_fraction),
                o(r.wall_time_s)
            );
        }

        let c = &self.convergence;
        s += &format!(
            "\n## Convergence in the step ({}: dt = {} s against dt/2 = {} s, control period halved with it)\n\n",
            c.case,
            o(Some(c.dt)),
            o(Some(c.half_dt))
        );
        for e in &c.errors {
            s += &format!("- {e}\n");
        }
        s += "| channel | statistic | unit | at dt | at dt/2 | change | relative change |\n| --- | --- | --- | ---: | ---: | ---: | ---: |\n";
        for r in &c.rows {
            s += &format!(
                "| {} | {} | {} | {} | {} | {} | {} |\n",
                r.channel,
                r.statistic,
                r.unit,
                o(r.at_dt),
                o(r.at_half_dt),
                o(r.change),
                o(r.relative_change)
            );
        }

        s += "\n## Readings of the ambiguous points\n\n";
        for r in &self.readings {
            s += &format!("- **{}**: {}\n", r.point, r.reading);
        }
        s += "\n## Parameters (the nominal case, every key of its resolved scenario)\n\n| key | value |\n| --- | --- |\n";
        for p in &self.parameters {
            s += &format!("| {} | `{}` |\n", p.key, p.value);
        }
        s += "\nMode `fixed` (Table 5):\n\n| key | value |\n| --- | --- |\n";
        for p in &self.fixed_impedance {
            s += &format!("| {} | `{}` |\n", p.key, p.value);
        }
        s += "\nWhat each case changes:\n\n| case | key | nominal | case |\n| --- | --- | --- | --- |\n";
        for d in &self.case_differences {
            s += &format!(
                "| {} | {} | `{}` | `{}` |\n",
                d.case, d.key, d.nominal, d.value
            );
        }
        s
    }
}

/// Writes `report.md`, `report.json`, each case's overlaid figures
/// (`<case>/<figure>.svg`) and each run's `scenario.resolved.toml` and
/// `summary.json` (or `error.txt`) under `<case>/<mode>/`, atomically.
pub fn write_reproduction(dir: &Path, reproduction: &Reproduction) -> std::io::Result<()> {
    super::write_atomically(dir, |tmp| {
        let report = &reproduction.report;
        std::fs::write(tmp.join("report.md"), report.to_markdown())?;
        let json = serde_json::to_string_pretty(report).map_err(std::io::Error::other)?;
        std::fs::write(tmp.join("report.json"), json + "\n")?;
        let mut stems: Vec<&str> = Vec::new();
        for r in &reproduction.runs {
            if !stems.contains(&r.case.as_str()) {
                stems.push(&r.case);
            }
            let sub = if r.half_step {
                format!("{}_dt_half", r.mode)
            } else {
                r.mode.clone()
            };
            let run_dir = tmp.join(&r.case).join(sub);
            std::fs::create_dir_all(&run_dir)?;
            std::fs::write(
                run_dir.join("scenario.resolved.toml"),
                r.scenario.resolved_toml(),
            )?;
            match &r.result {
                Ok(out) => std::fs::write(
                    run_dir.join("summary.json"),
                    summary_json(out, &Provenance::current(&r.scenario.name)),
                )?,
                Err(e) => std::fs::write(run_dir.join("error.txt"), format!("{e}\n"))?,
            }
        }
        for stem in stems {
            let ok: Vec<(&str, &RunRecord, &RunOutput)> = MODES
                .iter()
                .filter_map(|m| {
                    let r = find(&reproduction.runs, stem, m, false)?;
                    r.result.as_ref().ok().map(|o| (*m, r, o))
                })
                .collect();
            let title = format!("{stem}, impedance {}", MODES.join(" / "));
            for kind in FigureKind::ALL {
                let plot_runs: Vec<PlotRun> = ok
                    .iter()
                    .filter(|(m, _, _)| kind != FigureKind::Impedance || *m != "none")
                    .map(|(m, r, o)| PlotRun {
                        label: m,
                        style: MODES.iter().position(|x| x == m).unwrap_or(0),
                        scenario: &r.scenario,
                        output: o,
                    })
                    .collect();
                std::fs::write(
                    tmp.join(stem).join(kind.file_name()),
                    figures::figure(kind, &plot_runs, &title).to_svg(),
                )?;
            }
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn modes_are_overridden_with_their_constants() {
        let fixed_file = ScenarioFile::default();
        assert_eq!(fixed_file.impedance, ImpedanceParams::default());
        assert_eq!(
            with_mode(&fixed_file, "none").impedance,
            ImpedanceParams::None
        );
        assert_eq!(
            with_mode(&fixed_file, "fixed").impedance,
            ImpedanceParams::default()
        );
        // From fixed to dynamic: the documented defaults.
        let dynamic = with_mode(&fixed_file, "dynamic").impedance;
        let expected: ImpedanceParams = toml::from_str("mode = \"dynamic\"").unwrap();
        assert_eq!(dynamic, expected);
        // A dynamic file keeps its own constants, and gets Table 5 for fixed.
        let mut own = fixed_file.clone();
        own.impedance = ImpedanceParams::Dynamic {
            design_gain: 1.0,
            zeta: 0.5,
            omega_n: 10.0,
            s_floor: 0.1,
        };
        assert_eq!(with_mode(&own, "dynamic").impedance, own.impedance);
        assert_eq!(
            with_mode(&own, "fixed").impedance,
            ImpedanceParams::default()
        );
    }

    #[test]
    fn a_shorter_horizon_keeps_the_start_and_the_speed() {
        let file = ScenarioFile::default();
        let cut = with_horizon(&file, 0.2);
        assert_eq!(cut.task.duration_s, 0.2);
        assert_eq!(cut.task.start_m, file.task.start_m);
        for i in 0..3 {
            let speed = (file.task.end_m[i] - file.task.start_m[i]) / file.task.duration_s;
            let cut_speed = (cut.task.end_m[i] - cut.task.start_m[i]) / cut.task.duration_s;
            assert!((speed - cut_speed).abs() < 1e-12, "axis {i}");
        }
        let half = with_half_step(&file);
        assert_eq!(half.physics.dt * 2.0, file.physics.dt);
        assert_eq!(
            half.controller.control_dt_s * 2.0,
            file.controller.control_dt_s
        );
    }

    #[test]
    fn verdicts_compare_magnitudes() {
        assert_eq!(verdict(0.005, -0.0058), "met");
        assert_eq!(verdict(-0.006, -0.0058), "not met");
        assert_eq!(verdict(2.05, 2.05), "met");
        assert_eq!(verdict(f64::NAN, 1.0), "not met");
    }
}
