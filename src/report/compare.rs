//! `dynimp compare A.toml B.toml`'s table and files: two runs side by side,
//! like the paper's before/after Figures 12-15 (the runs are made by
//! [`crate::study::compare`]).
//!
//! The figures overlay them in two styles labelled with their file stems;
//! the metric table lists every number of every channel of `summary.json`
//! (and the run-level numbers) for A, B and B/A, written to `compare.md`
//! and `compare.json`.

use std::path::Path;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::control::impedance::TASK_AXIS_NAMES;
use crate::scenario::Scenario;
use crate::sim::{RunOutput, RunSummary};

use super::figures::{self, PlotRun};
use super::{Provenance, SummaryFile, fmt_number};

/// One line of the comparison table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CompareRow {
    /// `metrics` for a channel's statistic, `impedance` for a per-axis
    /// impedance number, `run` for a run-level number.
    pub section: String,
    /// The channel (`x` .. `Mz`), the task axis of an impedance number, or `run`.
    pub channel: String,
    /// The statistic's key in `summary.json` (e.g. `max_abs_error_after_transient`).
    pub statistic: String,
    /// Unit of the values (`%` for the `_pct` statistics; empty for counts and fractions).
    pub unit: String,
    /// Run A's value (null where `summary.json` has null).
    pub a: Option<f64>,
    /// Run B's value.
    pub b: Option<f64>,
    /// B / A, null when either is null or A is 0.
    pub b_over_a: Option<f64>,
}

/// One side of a comparison.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CompareSide {
    /// The label: the scenario's file stem.
    pub label: String,
    /// The scenario file.
    pub file: String,
}

/// A comparison of two runs: `compare.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// Run A.
    pub a: CompareSide,
    /// Run B.
    pub b: CompareSide,
    /// The dynimp version.
    pub dynimp_version: String,
    /// The git commit of the source tree, or null.
    pub git_commit: Option<String>,
    /// The resolved scenario keys whose values differ between A and B.
    #[serde(default)]
    pub differences: Vec<KeyDifference>,
    /// The health verdicts of A and B (`ok` or the problem kinds; `failed`
    /// for a run that failed at run time, whose numbers are those up to the
    /// failure).
    #[serde(default)]
    pub health: [String; 2],
    /// The run-time errors of A and B (null for a run that reached its end).
    #[serde(default)]
    pub errors: [Option<String>; 2],
    /// The table.
    pub rows: Vec<CompareRow>,
}

/// One resolved scenario key whose value differs between A and B.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KeyDifference {
    /// The dotted key (`impedance.mode`).
    pub key: String,
    /// A's value as TOML text (`-` where A has none).
    pub a: String,
    /// B's value as TOML text.
    pub b: String,
}

/// The leaves of a resolved scenario table as (dotted key, TOML text).
fn leaves(prefix: &str, table: &toml::Table, out: &mut Vec<(String, String)>) {
    for (k, v) in table {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Table(t) => leaves(&key, t, out),
            v => out.push((key, v.to_string())),
        }
    }
}

/// The resolved keys that differ between two scenarios (`description` and
/// `name` left out: they name the cases, they do not change the run), in
/// A's key order, then B's extra keys.
pub fn resolved_differences(a: &Scenario, b: &Scenario) -> Vec<KeyDifference> {
    let flat = |s: &Scenario| {
        let mut out = Vec::new();
        if let Ok(t) = toml::Table::try_from(s.file()) {
            leaves("", &t, &mut out);
        }
        out.retain(|(k, _)| k != "description" && k != "name");
        out
    };
    let (fa, fb) = (flat(a), flat(b));
    let get = |f: &[(String, String)], k: &str| {
        f.iter()
            .find(|(key, _)| key == k)
            .map_or("-".to_string(), |(_, v)| v.clone())
    };
    let mut keys: Vec<&String> = fa.iter().map(|(k, _)| k).collect();
    keys.extend(
        fb.iter()
            .map(|(k, _)| k)
            .filter(|k| !fa.iter().any(|(ka, _)| ka == *k)),
    );
    keys.into_iter()
        .filter_map(|k| {
            let (va, vb) = (get(&fa, k), get(&fb, k));
            (va != vb).then(|| KeyDifference {
                key: k.clone(),
                a: va,
                b: vb,
            })
        })
        .collect()
}

/// Whether B/A of `statistic` means something: errors, peaks and
/// fractions do; the time of a maximum, a signed final error and the wall
/// time do not.
pub fn ratio_is_meaningful(statistic: &str) -> bool {
    !(statistic.starts_with("t_of")
        || statistic.starts_with("final_error")
        || statistic == "wall_time_s")
}

/// The numbers of a summary as `(section, channel, statistic, unit, value)`,
/// read from its JSON form so that every key is included: each metric
/// channel's numeric statistics, then the run-level numbers.
fn numbers(summary: &RunSummary) -> Vec<(String, String, String, String, Option<f64>)> {
    let mut out = Vec::new();
    for (channel, metrics) in &summary.metrics.0 {
        let unit = metrics.unit.as_str();
        for (key, v) in in_field_order(metrics) {
            if v.is_number() || v.is_null() {
                let u = if key.ends_with("_pct") {
                    "%"
                } else if key.starts_with("t_of") {
                    "s"
                } else {
                    unit
                };
                out.push((
                    "metrics".into(),
                    channel.name().to_string(),
                    key,
                    u.to_string(),
                    v.as_f64(),
                ));
            }
        }
    }
    for (key, v) in in_field_order(summary) {
        if key != "metrics" && key != "health" {
            flatten_run(&key, &v, &mut out);
        }
    }
    out
}

/// The top-level fields of a value's JSON object in their serialisation
/// order (a `serde_json::Map` would sort them).
fn in_field_order<T: Serialize>(value: &T) -> Vec<(String, Value)> {
    struct Ordered(Vec<(String, Value)>);
    impl<'de> Deserialize<'de> for Ordered {
        fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            struct Visit;
            impl<'de> serde::de::Visitor<'de> for Visit {
                type Value = Ordered;
                fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                    f.write_str("a JSON object")
                }
                fn visit_map<A: serde::de::MapAccess<'de>>(
                    self,
                    mut map: A,
                ) -> Result<Ordered, A::Error> {
                    let mut fields = Vec::new();
                    while let Some(entry) = map.next_entry()? {
                        fields.push(entry);
                    }
                    Ok(Ordered(fields))
                }
            }
            d.deserialize_map(Visit)
        }
    }
    let text = serde_json::to_string(value).expect("a summary serialises");
    serde_json::from_str::<Ordered>(&text)
        .map(|o| o.0)
        .unwrap_or_default()
}

/// Appends the numbers under `key` of a summary's run level: nested objects
/// as dotted keys, per-axis arrays under the axis name, `[min, max]` pairs as
/// `.min` / `.max`.
fn flatten_run(key: &str, v: &Value, out: &mut Vec<(String, String, String, String, Option<f64>)>) {
    let unit = |k: &str| {
        if k.ends_with("_s") || k.ends_with("dt") {
            "s"
        } else {
            ""
        }
    };
    match v {
        Value::Object(map) => {
            for (k, v) in map {
                flatten_run(&format!("{key}.{k}"), v, out);
            }
        }
        Value::Array(items) if items.len() == TASK_AXIS_NAMES.len() => {
            for (axis, item) in TASK_AXIS_NAMES.iter().zip(items) {
                let parts: Vec<(String, Option<f64>)> = match item {
                    Value::Array(pair) => ["min", "max"]
                        .iter()
                        .zip(pair)
                        .map(|(m, x)| (format!("{key}.{m}"), x.as_f64()))
                        .collect(),
                    x => vec![(key.to_string(), x.as_f64())],
                };
                for (statistic, value) in parts {
                    out.push((
                        "impedance".into(),
                        axis.to_string(),
                        statistic,
                        String::new(),
                        value,
                    ));
                }
            }
        }
        Value::Number(_) | Value::Null => out.push((
            "run".into(),
            "run".into(),
            key.to_string(),
            unit(key).into(),
            v.as_f64(),
        )),
        _ => {}
    }
}

/// B / A when both are finite and A is not 0.
pub fn ratio(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) if a != 0.0 && a.is_finite() && b.is_finite() => Some(b / a),
        _ => None,
    }
}

impl Comparison {
    /// The table of two summaries. Rows follow A's keys; a key only B has is
    /// appended.
    pub fn new(a: CompareSide, sa: &RunSummary, b: CompareSide, sb: &RunSummary) -> Self {
        let (na, nb) = (numbers(sa), numbers(sb));
        let mut rows: Vec<CompareRow> = na
            .iter()
            .map(|(section, channel, statistic, unit, va)| {
                let vb = nb
                    .iter()
                    .find(|r| &r.0 == section && &r.1 == channel && &r.2 == statistic)
                    .and_then(|r| r.4);
                CompareRow {
                    section: section.clone(),
                    channel: channel.clone(),
                    statistic: statistic.clone(),
                    unit: unit.clone(),
                    a: *va,
                    b: vb,
                    b_over_a: if ratio_is_meaningful(statistic) {
                        ratio(*va, vb)
                    } else {
                        None
                    },
                }
            })
            .collect();
        for (section, channel, statistic, unit, vb) in &nb {
            if !rows.iter().any(|r| {
                &r.section == section && &r.channel == channel && &r.statistic == statistic
            }) {
                rows.push(CompareRow {
                    section: section.clone(),
                    channel: channel.clone(),
                    statistic: statistic.clone(),
                    unit: unit.clone(),
                    a: None,
                    b: *vb,
                    b_over_a: None,
                });
            }
        }
        // Impedance numbers that are 0 in both runs are inactive axes; a
        // statistic null in both runs (a percentage without a target) says nothing.
        let zero = |v: Option<f64>| v.is_none_or(|x| x == 0.0);
        rows.retain(|r| {
            (r.section != "impedance" || !(zero(r.a) && zero(r.b)))
                && (r.a.is_some() || r.b.is_some())
        });
        // Every row has its unit: `-` for counts and fractions.
        for r in &mut rows {
            if r.unit.is_empty() {
                r.unit = "-".into();
            }
        }
        let provenance = Provenance::current("");
        Self {
            a,
            b,
            dynimp_version: provenance.dynimp_version,
            git_commit: provenance.git_commit,
            differences: Vec::new(),
            health: [sa.health.verdict(), sb.health.verdict()],
            errors: [None, None],
            rows,
        }
    }

    /// The table as Markdown (`compare.md`, also printed by the CLI).
    pub fn to_markdown(&self) -> String {
        let mut s = format!(
            "# dynimp compare: A = {} ({}), B = {} ({})\n\n\
             dynimp {}, commit {}\n\n",
            self.a.label,
            self.a.file,
            self.b.label,
            self.b.file,
            self.dynimp_version,
            self.git_commit.as_deref().unwrap_or("unknown"),
        );
        if self.differences.is_empty() {
            s.push_str("A and B resolve to the same scenario keys.\n\n");
        } else {
            s.push_str(&format!(
                "Resolved keys that differ:\n\n| key | A: {} | B: {} |\n| --- | --- | --- |\n",
                self.a.label, self.b.label
            ));
            for d in &self.differences {
                s.push_str(&format!("| `{}` | `{}` | `{}` |\n", d.key, d.a, d.b));
            }
            s.push('\n');
        }
        s.push_str(&format!(
            "B/A is left out (`-`) for times of maxima, signed final errors and the wall time.\n\n\
             | channel | statistic | unit | A: {} | B: {} | B/A |\n| --- | --- | --- | ---: | ---: | ---: |\n",
            self.a.label, self.b.label
        ));
        s.push_str(&format!(
            "| run | health | | {} | {} | |\n",
            self.health[0], self.health[1]
        ));
        for r in &self.rows {
            s.push_str(&format!(
                "| {} | {} | {} | {} | {} | {} |\n",
                r.channel,
                r.statistic,
                r.unit,
                fmt_number(r.a),
                fmt_number(r.b),
                fmt_number(r.b_over_a)
            ));
        }
        for (side, e) in ["A", "B"].iter().zip(&self.errors) {
            if let Some(e) = e {
                s.push_str(&format!(
                    "\n{side} failed at run time (its numbers are up to the failure): {e}\n"
                ));
            }
        }
        s
    }
}

/// Two finished runs and their table.
#[derive(Debug, Clone)]
pub struct CompareOutput {
    /// Run A's output.
    pub a: RunOutput,
    /// Run B's output.
    pub b: RunOutput,
    /// The table.
    pub comparison: Comparison,
}

/// Writes `compare.md`, `compare.json`, the overlaid figures and each
/// run's `a/summary.json` and `b/summary.json` (with `status: "failed"`
/// and the error for a run that failed at run time) into `dir`, atomically.
pub fn write_compare(
    dir: &Path,
    a: &Scenario,
    b: &Scenario,
    out: &CompareOutput,
) -> std::io::Result<()> {
    super::write_atomically(dir, super::OutputKind::Compare, |tmp| {
        std::fs::write(tmp.join("compare.md"), out.comparison.to_markdown())?;
        for ((folder, s), (o, e)) in [("a", a), ("b", b)].into_iter().zip([
            (&out.a, &out.comparison.errors[0]),
            (&out.b, &out.comparison.errors[1]),
        ]) {
            let dir = tmp.join(folder);
            std::fs::create_dir_all(&dir)?;
            let provenance = Provenance::current(&s.name);
            let summary = match e {
                Some(e) => SummaryFile::failed(&provenance, e, &o.summary),
                None => SummaryFile::completed(&provenance, &o.summary),
            };
            std::fs::write(dir.join("summary.json"), summary.to_json())?;
        }
        let json = serde_json::to_string_pretty(&out.comparison).map_err(std::io::Error::other)?;
        std::fs::write(tmp.join("compare.json"), json + "\n")?;
        let runs = [
            PlotRun {
                label: &a.name,
                style: 0,
                scenario: a,
                output: &out.a,
            },
            PlotRun {
                label: &b.name,
                style: 1,
                scenario: b,
                output: &out.b,
            },
        ];
        figures::write_figures(tmp, &runs, &format!("{} vs {}", a.name, b.name))
    })
}
