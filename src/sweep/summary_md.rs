//! `DIR/summary.md`: the worst runs per headline metric, the failed or
//! unhealthy runs, and per swept key the values at which every run was
//! healthy.

use std::fmt::Write;

use super::maps::{as_number, dimensions};
use super::plan::Plan;
use super::results::{HEADLINE, Row, Worse, value_text};
use crate::report::{RunStatus, fmt_number};

/// Worst runs listed per metric.
pub const WORST_LISTED: usize = 3;
/// Most failed or unhealthy runs listed one by one (the rest are counted).
pub const BAD_LISTED: usize = 50;

/// `text` as the content of one Markdown table cell: `|` escaped, line
/// breaks written as `\n` (a swept string may hold either).
fn cell(text: &str) -> String {
    crate::params::one_line(text).replace('|', "\\|")
}

/// The run's swept values as `KEY=VALUE, ...` (with its base when there
/// are several), as a table cell.
fn label(plan: &Plan, row: &Row) -> String {
    let mut parts = Vec::new();
    if plan.bases.len() > 1 {
        parts.push(format!("base={}", row.base));
    }
    parts.extend(
        plan.keys
            .iter()
            .zip(&row.values)
            .map(|(k, v)| format!("{k}={}", value_text(v))),
    );
    cell(&parts.join(", "))
}

/// The text of `summary.md`.
pub fn summary_md(plan: &Plan, rows: &[Row]) -> String {
    let mut s = String::new();
    let failed = rows.iter().filter(|r| r.status != RunStatus::Ok).count();
    let unhealthy = rows
        .iter()
        .filter(|r| r.status == RunStatus::Ok && !r.is_good())
        .count();
    let _ = writeln!(
        s,
        "# Sweep summary\n\n{} runs over {}: {failed} failed, {unhealthy} unhealthy, {} healthy.\n",
        rows.len(),
        plan.base_names.join(", "),
        rows.len() - failed - unhealthy
    );
    s.push_str(
        "## Worst runs\n\n| metric | value | run_id | values |\n| --- | --- | --- | --- |\n",
    );
    for (m, (metric, _, worse)) in HEADLINE.iter().enumerate() {
        let mut ranked: Vec<(f64, &Row)> = rows
            .iter()
            .filter_map(|r| Some((r.metrics[m].filter(|v| v.is_finite())?, r)))
            .collect();
        ranked.sort_by(|a, b| match worse {
            Worse::Higher => b.0.total_cmp(&a.0),
            Worse::Lower => a.0.total_cmp(&b.0),
        });
        for (v, r) in ranked.iter().take(WORST_LISTED) {
            let _ = writeln!(
                s,
                "| `{metric}` | {} | `{}` | {} |",
                fmt_number(Some(*v)),
                r.run_id,
                label(plan, r)
            );
        }
    }
    s.push_str("\n## Failed or unhealthy runs\n\n");
    let bad: Vec<&Row> = rows.iter().filter(|r| !r.is_good()).collect();
    if bad.is_empty() {
        s.push_str("None: every run completed with a healthy verdict.\n");
    } else {
        s.push_str("| run_id | status | problems | values |\n| --- | --- | --- | --- |\n");
        for r in bad.iter().take(BAD_LISTED) {
            let _ = writeln!(
                s,
                "| `{}` | {} | {} | {} |",
                r.run_id,
                r.status,
                r.problems.join(", "),
                label(plan, r)
            );
        }
        if bad.len() > BAD_LISTED {
            let _ = writeln!(
                s,
                "\nand {} more (see results.csv).",
                bad.len() - BAD_LISTED
            );
        }
    }
    s.push_str(
        "\n## Healthy range per key\n\n\
         A value is healthy when every run with it completed with a healthy verdict.\n\n\
         | key | healthy values | unhealthy values |\n| --- | --- | --- |\n",
    );
    for dim in dimensions(plan, rows) {
        let (mut good, mut bad): (Vec<&toml::Value>, Vec<&toml::Value>) = (Vec::new(), Vec::new());
        for v in dim.distinct() {
            let all_good = rows
                .iter()
                .zip(&dim.values)
                .filter(|(_, dv)| *dv == v)
                .all(|(r, _)| r.is_good());
            if all_good { &mut good } else { &mut bad }.push(v);
        }
        let _ = writeln!(
            s,
            "| `{}` | {} | {} |",
            dim.name,
            describe_values(&good),
            describe_values(&bad)
        );
    }
    s
}

/// Values as a range `lo .. hi (n values)` when numeric, else a list; as
/// a table cell.
fn describe_values(values: &[&toml::Value]) -> String {
    if values.is_empty() {
        return "none".into();
    }
    let numbers: Option<Vec<f64>> = values.iter().map(|v| as_number(v)).collect();
    match numbers {
        Some(n) if n.len() > 4 => {
            let lo = n.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = n.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            format!(
                "{} .. {} ({} values)",
                fmt_number(Some(lo)),
                fmt_number(Some(hi)),
                n.len()
            )
        }
        _ => cell(
            &values
                .iter()
                .map(|v| value_text(v))
                .collect::<Vec<_>>()
                .join(", "),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::{SweepFile, plan};

    /// Swept strings holding `|` and line breaks stay inside their cell:
    /// every table line keeps its table's cells, and the values are shown.
    #[test]
    fn pipes_and_line_breaks_in_values_stay_inside_their_cell() {
        let text =
            "base = \"wipe_dynamic\"\n[grid]\ndescription = [\"a|b\", \"c\\nd\", \"e\\r\\n|\"]\n";
        let file = SweepFile::parse(text, std::path::Path::new("s.toml")).unwrap();
        let plan = plan::plan(&file).unwrap();
        // Unhealthy rows with only `contact_loss_fraction` = 0.5.
        let rows: Vec<Row> = plan
            .runs
            .iter()
            .map(|r| Row {
                run_id: r.run_id.clone(),
                base: plan.base_names[r.base].clone(),
                values: r.overrides.iter().map(|o| o.value.clone()).collect(),
                status: RunStatus::Ok,
                healthy: Some(false),
                problems: Vec::new(),
                metrics: HEADLINE
                    .iter()
                    .map(|(p, _, _)| (*p == "contact_loss_fraction").then_some(0.5))
                    .collect(),
            })
            .collect();
        let md = summary_md(&plan, &rows);
        // Each line of a table has as many cells as the table's header.
        let (mut header_cells, mut table_lines) = (None, 0);
        for line in md.lines() {
            if !line.starts_with('|') {
                header_cells = None;
                continue;
            }
            let cells = line.replace("\\|", "").matches('|').count() - 1;
            assert_eq!(*header_cells.get_or_insert(cells), cells, "{line}");
            table_lines += 1;
        }
        // Three tables: the worst runs, the unhealthy ones, the healthy range.
        assert!(table_lines >= 3 * 3, "{md}");
        for value in ["a\\|b", "c\\nd", "e\\r\\n\\|"] {
            assert!(md.contains(value), "{value} missing from {md}");
        }
    }
}
