//! The paper's cases and its results table: which scenario files the
//! reproduction runs, in which impedance modes, which of the paper's
//! figures answer each case, and every number of the paper's Section 6
//! results with how ours is measured against it (the numbering of the
//! table is the `notes_row` field of the report; `docs/paper-readings.md`
//! describes the table under its heading on the Section 6 results).

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::control::impedance::ImpedanceMode;
use crate::scenario::{Scenario, ScenarioError};

use super::super::figures::FigureKind;

/// The impedance modes every case runs with, in order.
pub const MODES: [ImpedanceMode; 4] = ImpedanceMode::ALL;

/// The two configurations of every case (`docs/paper-config.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Config {
    /// The paper's architecture: the impedance carries the force
    /// regulation (`scenarios/<case>.toml`).
    Paper,
    /// The project's best controller, one gain set for every case
    /// (`scenarios/tuned/<case>.toml`).
    Tuned,
}

impl Config {
    /// Both configurations, in report order.
    pub const ALL: [Config; 2] = [Config::Paper, Config::Tuned];

    /// The configuration as the report writes it (`paper`, `tuned`).
    pub fn as_str(self) -> &'static str {
        match self {
            Config::Paper => "paper",
            Config::Tuned => "tuned",
        }
    }

    /// The folder of its scenario files under `scenarios/` (and of its runs
    /// under the report's folder): empty or `tuned/`.
    pub fn prefix(self) -> &'static str {
        match self {
            Config::Paper => "",
            Config::Tuned => "tuned/",
        }
    }

    /// The built-in name (and report folder) of case `stem` in this
    /// configuration: `wipe_dynamic`, `tuned/wipe_dynamic`.
    pub fn key(self, stem: &str) -> String {
        format!("{}{stem}", self.prefix())
    }
}

impl std::fmt::Display for Config {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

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

/// How our number of a row is measured: the window the paper's sentence
/// implies, from t = 0 unless said.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Measure {
    /// |e| at the run's end as % of |reference| there; the run must end at
    /// the paper's 0.8 s.
    FinalPctOfReference,
    /// The same number, shown but not judged: on the force axis our
    /// position error is the wall's compression F/K_w, the paper's is not.
    FinalNotComparable,
    /// max |e| over the whole run from t = 0 ("maximum error").
    MaxWholeRun,
    /// The same, % of the target.
    MaxWholeRunPct,
    /// max |e| over `metrics.late_window_s` (0.5-0.8 s), % of the target:
    /// the fixed impedance's oscillation; the run must reach the window's end.
    LateMaxPct,
    /// max |e| over the whole run excluding spikes ([`super::spikes`]).
    MaxExcludingSpikes,
    /// The same, % of the target.
    MaxExcludingSpikesPct,
    /// A spike's height: the largest value minus the reference (the
    /// paper's ~11 N on the 10 N reference is ~1 N).
    PeakAboveReference,
    /// The same, % of the reference.
    PeakAboveReferencePct,
}

impl Measure {
    /// The window and statistic in words, for the report's `window` column.
    pub(super) fn describe(self) -> &'static str {
        match self {
            Measure::FinalPctOfReference | Measure::FinalNotComparable => {
                "at 0.8 s: |error| / |reference|"
            }
            Measure::MaxWholeRun | Measure::MaxWholeRunPct => "whole run from t = 0: max |error|",
            Measure::LateMaxPct => "0.5-0.8 s: max |error|",
            Measure::MaxExcludingSpikes | Measure::MaxExcludingSpikesPct => {
                "whole run from t = 0: max |error| excluding spikes (< 20 ms each, <= 5 % of the run)"
            }
            Measure::PeakAboveReference | Measure::PeakAboveReferencePct => {
                "whole run from t = 0: peak minus reference"
            }
        }
    }

    /// Whether the number is a percentage of the target.
    pub(super) fn is_pct(self) -> bool {
        matches!(
            self,
            Measure::FinalPctOfReference
                | Measure::FinalNotComparable
                | Measure::MaxWholeRunPct
                | Measure::LateMaxPct
                | Measure::MaxExcludingSpikesPct
                | Measure::PeakAboveReferencePct
        )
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
        measure: Measure::FinalNotComparable,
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
        measure: Measure::MaxWholeRun,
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
        measure: Measure::MaxWholeRun,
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
        measure: Measure::MaxWholeRun,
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
        measure: Measure::MaxWholeRunPct,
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
        measure: Measure::MaxWholeRun,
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
        measure: Measure::MaxWholeRun,
        paper: 1.0e-2,
        paper_text: "1.0e-2 N m",
        unit: "N m",
    },
    RowSpec {
        notes_row: 6,
        cases: TILTS,
        mode: ImpedanceMode::Dynamic,
        quantity: "Fy start spike above the reference",
        channel: "Fy",
        measure: Measure::PeakAboveReference,
        paper: 1.0,
        paper_text: "~1 N (a ~11 N peak on the 10 N reference)",
        unit: "N",
    },
    RowSpec {
        notes_row: 6,
        cases: TILTS,
        mode: ImpedanceMode::Dynamic,
        quantity: "Fy max error excluding spikes",
        channel: "Fy",
        measure: Measure::MaxExcludingSpikesPct,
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
        measure: Measure::MaxExcludingSpikes,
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
        measure: Measure::MaxExcludingSpikes,
        paper: 0.0007,
        paper_text: "0.0007 N m",
        unit: "N m",
    },
    RowSpec {
        notes_row: 8,
        cases: &["stiffer_wall_5pct"],
        mode: ImpedanceMode::Dynamic,
        quantity: "Fy largest spike above the reference",
        channel: "Fy",
        measure: Measure::PeakAboveReferencePct,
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
        measure: Measure::MaxWholeRunPct,
        paper: 3.5,
        paper_text: "3.5 % (at 0.14 s)",
        unit: "%",
    },
];

/// Number of rows of the paper's Section 6 results table (the `notes_row`
/// numbers run from 1 to this).
pub const N_PAPER_ROWS: usize = 9;

/// A case in one configuration with its validated scenario.
#[derive(Debug, Clone)]
pub struct Case {
    /// The case.
    pub spec: CaseSpec,
    /// The configuration.
    pub config: Config,
    /// Its scenario as the file gives it.
    pub scenario: Scenario,
}

impl Case {
    /// The case's key: its built-in name and report folder
    /// ([`Config::key`]).
    pub fn key(&self) -> String {
        self.config.key(self.spec.stem)
    }
}

/// Loads every paper case in both configurations from `dir`
/// (`dir/<stem>.toml` and `dir/tuned/<stem>.toml`).
pub fn load_cases(dir: &Path) -> Result<Vec<Case>, ScenarioError> {
    let mut cases = Vec::new();
    for config in Config::ALL {
        for spec in &PAPER_CASES {
            let path = dir.join(format!("{}.toml", config.key(spec.stem)));
            cases.push(Case {
                spec: *spec,
                config,
                scenario: Scenario::load(&path)?,
            });
        }
    }
    Ok(cases)
}
