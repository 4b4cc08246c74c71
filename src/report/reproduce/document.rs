//! The reproduction report assembled: the rows, the runs' headline
//! numbers, the convergence check, the paper's figures against ours, the
//! cases in words, the parameters and the readings ([`Report`], written as
//! `report.json`, and as `report.md` by [`super::write`]).

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::control::impedance::ImpedanceParams;
use crate::scenario::ScenarioFile;

use super::super::Provenance;
use super::super::figures::FigureKind;
use super::RunRecord;
use super::cases::{Case, Config, ROWS, TILTS};
use super::claims::{Claim, claims};
use super::measure::{
    Convergence, RULE, Row, RunLine, Verdict, convergence, find, measure_row, run_line,
    unmeasured_row,
};
use super::prose::{case_paragraph, readings};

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

/// How many rows of one configuration got each verdict.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VerdictCounts {
    /// The configuration.
    pub config: Config,
    /// Rows.
    pub rows: usize,
    /// Reproduced rows.
    pub reproduced: usize,
    /// Better rows.
    pub better: usize,
    /// Worse rows.
    pub worse: usize,
    /// Failed rows.
    pub failed: usize,
    /// Not comparable rows.
    pub not_comparable: usize,
}

impl VerdictCounts {
    /// The counts of `config`'s rows among `rows`.
    fn of(config: Config, rows: &[Row]) -> Self {
        let mine: Vec<&Row> = rows.iter().filter(|r| r.config == config).collect();
        let n = |v: Verdict| mine.iter().filter(|r| r.verdict == v).count();
        Self {
            config,
            rows: mine.len(),
            reproduced: n(Verdict::Reproduced),
            better: n(Verdict::Better),
            worse: n(Verdict::Worse),
            failed: n(Verdict::Failed),
            not_comparable: n(Verdict::NotComparable),
        }
    }
}

/// A case in words.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseText {
    /// The case (its key: `wipe_dynamic`, `tuned/wipe_dynamic`).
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
    /// The ambiguous point of the paper.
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
    /// The paper's Section 6 results table against ours, both configurations.
    pub rows: Vec<Row>,
    /// The verdict counts per configuration.
    pub counts: Vec<VerdictCounts>,
    /// The paper's claim, case by case, in both configurations.
    pub claims: Vec<Claim>,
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

/// Every scalar of a scenario file as `(dotted key, JSON text)`.
fn flat_file(file: &ScenarioFile) -> Vec<(String, String)> {
    let mut out = Vec::new();
    flatten(
        "",
        &serde_json::to_value(file).expect("a scenario serialises"),
        &mut out,
    );
    out
}

impl Report {
    /// The report of `runs` (in plan order) of `cases`; `horizon_s` is the
    /// horizon override (s), `wall_time_s` the wall-clock time of all the
    /// runs (s) and `threads` the threads they used.
    pub fn build(
        cases: &[Case],
        runs: &[RunRecord],
        horizon_s: Option<f64>,
        wall_time_s: f64,
        threads: usize,
    ) -> Report {
        let provenance = Provenance::current("");
        let mut rows = Vec::new();
        for config in Config::ALL {
            for spec in &ROWS {
                for stem in spec.cases {
                    match find(runs, &config.key(stem), spec.mode, false) {
                        Some(record) => rows.push(measure_row(spec, config, stem, record)),
                        None => rows.push(unmeasured_row(spec, config, stem)),
                    }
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
                    _ => "none, fixed, dynamic and matched impedance overlaid".into(),
                };
                figures.push(FigureLink {
                    paper_figure: f.number,
                    caption: f.caption.into(),
                    case: case.key(),
                    ours: Some(format!("{}/{}", case.key(), f.kind.file_name())),
                    note,
                });
            }
            if case.spec.stem == TILTS[0] && case.config == Config::Paper {
                figures.push(FigureLink {
                    paper_figure: 19,
                    caption: "Three-dimensional model of a wall at a 30° angle".into(),
                    case: case.key(),
                    ours: None,
                    note: "a drawing of the setup, no data: the walls are tilted_wall_30.toml and tilted_wall_30_about_z.toml".into(),
                });
            }
        }
        figures.sort_by_key(|f| f.paper_figure);
        let case_texts = cases
            .iter()
            .map(|c| CaseText {
                case: c.key(),
                title: format!("{}, {} configuration", c.spec.title, c.config),
                file: c.scenario.origin.to_string(),
                paragraph: case_paragraph(c, runs, &rows),
            })
            .collect();
        let (parameters, case_differences) = match cases.first() {
            Some(nominal) => {
                let base = flat_file(nominal.scenario.file());
                let parameters = base
                    .iter()
                    .filter(|(k, _)| k != "description")
                    .map(|(k, v)| Parameter {
                        key: k.clone(),
                        value: v.clone(),
                    })
                    .collect();
                let mut diffs = Vec::new();
                for case in cases[1..].iter().filter(|c| c.config == nominal.config) {
                    for (k, v) in flat_file(case.scenario.file()) {
                        let nominal_value = base.iter().find(|(bk, _)| *bk == k).map(|(_, v)| v);
                        if k != "description" && nominal_value != Some(&v) {
                            diffs.push(CaseDifference {
                                case: case.key(),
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
            counts: Config::ALL.map(|c| VerdictCounts::of(c, &rows)).to_vec(),
            claims: claims(runs),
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
}
