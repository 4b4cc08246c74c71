//! The paper's cases and its results table: which scenario files the
//! reproduction runs, in which impedance modes, which of the paper's
//! figures answer each case, and every number of the paper's Section 6
//! results with how ours is measured against it (the numbering of the
//! table is the `notes_row` field of the report; `docs/paper-readings.md`
//! describes the table under its heading on the Section 6 results).

use std::path::Path;

use crate::control::impedance::ImpedanceMode;
use crate::scenario::{Scenario, ScenarioError};

use super::super::figures::FigureKind;

/// The impedance modes every case runs with, in order.
pub const MODES: [ImpedanceMode; 4] = ImpedanceMode::ALL;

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
pub(super) enum Measure {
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
    /// The measure in words, for the report's `measure` column.
    pub(super) fn describe(self) -> &'static str {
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
pub(super) struct RowSpec {
    /// Row of the results table (1-based; several figures share a row).
    pub(super) notes_row: usize,
    /// The cases (scenario file stems) the figure applies to.
    pub(super) cases: &'static [&'static str],
    /// The impedance mode of the run it is measured on.
    pub(super) mode: ImpedanceMode,
    /// The quantity as the paper's table names it.
    pub(super) quantity: &'static str,
    /// The channel (`x` .. `Mz`).
    pub(super) channel: &'static str,
    /// How our number is measured.
    pub(super) measure: Measure,
    /// The paper's figure (signed as the paper gives it), in `unit`.
    pub(super) paper: f64,
    /// The paper's figure as written.
    pub(super) paper_text: &'static str,
    /// Unit of `paper` and of our number.
    pub(super) unit: &'static str,
}

/// The paper's end of the wipe (s), where the position errors are quoted.
pub(super) const PAPER_END_S: f64 = 0.8;

/// The nominal case.
const NOMINAL: &[&str] = &["wipe_dynamic"];
/// The two readings of the 30-degree wall (paper Figure 19).
pub(super) const TILTS: &[&str] = &["tilted_wall_30", "tilted_wall_30_about_z"];
/// The two phases of the vibrating wall (paper Section 6.2).
pub(super) const VIBRATIONS: &[&str] = &["vibrating_wall", "vibrating_wall_cos"];

/// The paper's Section 6 results table, one entry per number.
pub(super) const ROWS: [RowSpec; 16] = [
    RowSpec {
        notes_row: 1,
        cases: NOMINAL,
        mode: ImpedanceMode::Dynamic,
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
        mode: ImpedanceMode::Dynamic,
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
        mode: ImpedanceMode::Dynamic,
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
        mode: ImpedanceMode::Dynamic,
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
        mode: ImpedanceMode::Dynamic,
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
        mode: ImpedanceMode::Dynamic,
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
        mode: ImpedanceMode::Dynamic,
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
        mode: ImpedanceMode::Fixed,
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
        mode: ImpedanceMode::Dynamic,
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
        mode: ImpedanceMode::Dynamic,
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
        mode: ImpedanceMode::Dynamic,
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
        mode: ImpedanceMode::Dynamic,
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
        mode: ImpedanceMode::Dynamic,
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
        mode: ImpedanceMode::Dynamic,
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
        mode: ImpedanceMode::Dynamic,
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
        mode: ImpedanceMode::Dynamic,
        quantity: "Fy max error",
        channel: "Fy",
        measure: Measure::MaxAfterTransientPct,
        paper: 3.5,
        paper_text: "3.5 % (at 0.14 s)",
        unit: "%",
    },
];

/// Number of rows of the paper's Section 6 results table (the `notes_row`
/// numbers run from 1 to this).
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
