//! The report writer: `report.md` (Markdown), `report.json`, and every
//! run's files and each case's overlaid figures in the output folder.

use std::path::Path;

use rayon::prelude::*;

use crate::control::impedance::ImpedanceMode;
use crate::sim::RunOutcome;

use super::super::figures::{self, FigureKind, PlotRun};
use super::super::{Provenance, SummaryFile, fmt_number};
use super::Reproduction;
use super::cases::{Config, MODES, PAPER_CASES};
use super::claims::BEATS_RATIO;
use super::document::Report;
use super::measure::find;

/// Text for a Markdown table cell: `|` escaped.
fn md_cell(text: &str) -> String {
    text.replace('|', "\\|")
}

/// A spike list for a table cell: `t s: height` each, at most a few.
fn spikes_cell(row: &super::measure::Row) -> String {
    /// Spikes listed in the cell; the rest are counted (all are in report.json).
    const LISTED: usize = 3;
    let mut parts: Vec<String> = row
        .spikes
        .iter()
        .take(LISTED)
        .map(|sp| {
            format!(
                "{} s: {}",
                fmt_number(Some(sp.t_s)),
                fmt_number(Some(sp.height))
            )
        })
        .collect();
    if row.spikes.len() > LISTED {
        parts.push(format!("{} more", row.spikes.len() - LISTED));
    }
    parts.join("; ")
}

impl Report {
    /// The claims table, as Markdown.
    pub fn claims_markdown(&self) -> String {
        let o = |v: Option<f64>| fmt_number(v);
        let mut s = String::new();
        s += &format!(
            "Each claim is judged on the late-window (0.5-0.8 s) Fy max error; \"beats\" means at least {:.0} % smaller.\n\n",
            100.0 * (1.0 - BEATS_RATIO)
        );
        s += "| config | case | claim | holds | dynamic (%) | other (%) | ratio |\n| --- | --- | --- | --- | ---: | ---: | ---: |\n";
        for c in &self.claims {
            s += &format!(
                "| {} | {} | {} | **{}** | {} | {} | {} |\n",
                c.config,
                c.case,
                c.claim,
                if c.holds { "yes" } else { "no" },
                o(c.numbers.dynamic_pct),
                o(c.numbers.other_pct),
                o(c.numbers.ratio)
            );
        }
        s += "\n";
        for config in Config::ALL {
            let mine: Vec<_> = self.claims.iter().filter(|c| c.config == config).collect();
            let mut names: Vec<&str> = Vec::new();
            for c in &mine {
                if !names.contains(&c.claim.as_str()) {
                    names.push(&c.claim);
                }
            }
            let parts: Vec<String> = names
                .iter()
                .map(|name| {
                    let of: Vec<_> = mine.iter().filter(|c| c.claim == *name).collect();
                    let held = of.iter().filter(|c| c.holds).count();
                    let fails: Vec<&str> = of
                        .iter()
                        .filter(|c| !c.holds)
                        .map(|c| c.case.as_str())
                        .collect();
                    let mut t = format!("{name}: holds in {held} of {} cases", of.len());
                    if !fails.is_empty() {
                        t += &format!(" (not in {})", fails.join(", "));
                    }
                    t
                })
                .collect();
            if !parts.is_empty() {
                s += &format!("- **{config} configuration**: {}.\n", parts.join("; "));
            }
        }
        s
    }

    /// The verdict counts per configuration, as Markdown.
    pub fn counts_markdown(&self) -> String {
        let mut s = String::new();
        for c in &self.counts {
            s += &format!(
                "- **{} configuration**: {} rows: {} reproduced, {} better, {} worse, {} failed, {} not comparable.\n",
                c.config, c.rows, c.reproduced, c.better, c.worse, c.failed, c.not_comparable
            );
        }
        s
    }

    /// The table of the paper's figures against ours, as Markdown.
    pub fn rows_markdown(&self) -> String {
        let o = |v: Option<f64>| fmt_number(v);
        let mut s = String::new();
        s += "| config | paper row | case | mode | quantity | channel | window | paper | ours | unit | at t (s) | whole-run peak | spikes left out (t: height) | verdict |\n";
        s += "| --- | ---: | --- | --- | --- | --- | --- | ---: | ---: | --- | ---: | ---: | --- | --- |\n";
        for r in &self.rows {
            let verdict = match &r.reason {
                Some(why) => format!("{} ({})", r.verdict, md_cell(why)),
                None => r.verdict.to_string(),
            };
            s += &format!(
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | **{verdict}** |\n",
                r.config,
                r.notes_row,
                r.case,
                r.mode,
                r.quantity,
                r.channel,
                md_cell(&r.window),
                r.paper_text,
                o(r.ours),
                r.unit,
                o(r.at_s),
                o(r.whole_run_peak),
                spikes_cell(r)
            );
        }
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
        s += "## Does dynamic impedance beat the others? (the paper's claim)\n\n";
        s += &self.claims_markdown();
        s += "\n## Verdict counts\n\n";
        s += &self.counts_markdown();
        s += "\n## The paper's figures against ours\n\n";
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

        s += "\n## Every run\n\n| config | case | mode | dt (s) | status | health | Fy max after transient (%) | Fy p99 (%) | Fy late max (%) | Mx max (N m) | Mz max (N m) | x final error (m) | contact loss | torque saturation | wall time (s) |\n";
        s += "| --- | --- | --- | ---: | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
        for r in &self.runs {
            let status = match &r.error {
                Some(e) => format!("failed: {}", md_cell(e)),
                None => r.status.to_string(),
            };
            s += &format!(
                "| {} | {} | {} | {} | {status} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                r.config,
                r.case,
                r.mode,
                o(Some(r.dt)),
                r.health.as_deref().unwrap_or("-"),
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
/// (`<case>/<figure>.svg` and `.png`) and each run's `scenario.resolved.toml` and
/// `summary.json` (with `status: "failed"` and the error for a run that
/// failed at run time; `error.txt` for one that could not start) under
/// `<case>/<mode>/`, atomically.
pub fn write_reproduction(dir: &Path, reproduction: &Reproduction) -> std::io::Result<()> {
    super::super::write_atomically(dir, super::super::OutputKind::Reproduce, |tmp| {
        let report = &reproduction.report;
        std::fs::write(tmp.join("report.md"), report.to_markdown())?;
        let json = serde_json::to_string_pretty(report).map_err(std::io::Error::other)?;
        std::fs::write(tmp.join("report.json"), json + "\n")?;
        // Each case's folder (its key) and the paper's figure kinds of it.
        let mut cases: Vec<(&str, &'static str)> = Vec::new();
        for r in &reproduction.runs {
            if !cases.iter().any(|(key, _)| *key == r.case) {
                cases.push((&r.case, r.stem));
            }
            let run_dir = tmp.join(&r.case).join(r.folder());
            std::fs::create_dir_all(&run_dir)?;
            std::fs::write(
                run_dir.join("scenario.resolved.toml"),
                r.scenario.resolved_toml(),
            )?;
            let provenance = Provenance::current(&r.scenario.name);
            match &r.outcome {
                RunOutcome::Completed(out) => std::fs::write(
                    run_dir.join("summary.json"),
                    SummaryFile::completed(&provenance, &out.summary).to_json(),
                )?,
                // Failed at run time: the summary up to the failure, `status: "failed"`.
                RunOutcome::Failed {
                    error,
                    partial: Some(out),
                } => std::fs::write(
                    run_dir.join("summary.json"),
                    SummaryFile::failed(&provenance, &error.to_string(), &out.summary).to_json(),
                )?,
                _ => std::fs::write(
                    run_dir.join("error.txt"),
                    format!("{}\n", r.failure().unwrap_or_default()),
                )?,
            }
        }
        // Figures in parallel (PNG encoding dominates); each is its own file,
        // so the bytes do not depend on the order.
        // Only the kinds the paper shows for the case (the report links
        // them), which keeps reproduce's PNG encoding bounded.
        let jobs: Vec<(&str, FigureKind)> = cases
            .iter()
            .flat_map(|&(key, stem)| {
                let mut kinds: Vec<FigureKind> = PAPER_CASES
                    .iter()
                    .filter(|c| c.stem == stem)
                    .flat_map(|c| c.figures.iter().map(|f| f.kind))
                    .collect();
                kinds.dedup();
                kinds.into_iter().map(move |kind| (key, kind))
            })
            .collect();
        jobs.par_iter().try_for_each(|&(stem, kind)| {
            let plot_runs: Vec<PlotRun> = MODES
                .iter()
                .filter(|&&m| kind != FigureKind::Impedance || m != ImpedanceMode::None)
                .filter_map(|&m| {
                    let r = find(&reproduction.runs, stem, m, false)?;
                    r.outcome.completed().map(|o| PlotRun {
                        label: m.as_str(),
                        style: MODES.iter().position(|x| *x == m).unwrap_or(0),
                        scenario: &r.scenario,
                        output: o,
                    })
                })
                .collect();
            let title = format!(
                "{stem}, impedance {}",
                MODES.map(ImpedanceMode::as_str).join(" / ")
            );
            figures::write_figure(&tmp.join(stem), kind, &plot_runs, &title)
        })?;
        Ok(())
    })
}
