//! The report writer: `report.md` (Markdown), `report.json`, and every
//! run's files and each case's overlaid figures in the output folder.

use std::path::Path;

use crate::control::impedance::ImpedanceMode;
use crate::sim::RunOutput;

use super::super::figures::{self, FigureKind, PlotRun};
use super::super::{Provenance, fmt_number, summary_json, summary_json_with_error};
use super::cases::MODES;
use super::document::Report;
use super::measure::{Verdict, find};
use super::{Reproduction, RunRecord};

/// Text for a Markdown table cell: `|` escaped.
fn md_cell(text: &str) -> String {
    text.replace('|', "\\|")
}

impl Report {
    /// The table of the paper's figures against ours, as Markdown.
    pub fn rows_markdown(&self) -> String {
        let o = |v: Option<f64>| fmt_number(v);
        let mut s = String::new();
        // The first column is `notes_row`: the row of the paper's Section 6
        // results table (the header is kept as the report has always had it).
        s += "| paper row | case | mode | quantity | channel | paper | ours | unit | at t (s) | whole-run max | verdict |\n";
        s += "| ---: | --- | --- | --- | --- | ---: | ---: | --- | ---: | ---: | --- |\n";
        for r in &self.rows {
            let verdict = match &r.reason {
                Some(why) => format!("{} ({})", r.verdict, md_cell(why)),
                None => r.verdict.to_string(),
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
        let met = self.rows.iter().filter(|r| r.verdict.reaches()).count();
        let count = |v: Verdict| self.rows.iter().filter(|r| r.verdict == v).count();
        s += &format!(
            "\n{met} of {} figures reproduced or better: {} reproduced, {} better, {} worse, {} failed, {} not comparable.\n",
            self.rows.len(),
            count(Verdict::Reproduced),
            count(Verdict::Better),
            count(Verdict::Worse),
            count(Verdict::Failed),
            count(Verdict::NotComparable)
        );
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

        s += "\n## Every run\n\n| case | mode | dt (s) | status | health | Fy max after transient (%) | Fy p99 (%) | Fy late max (%) | Mx max (N m) | Mz max (N m) | x final error (m) | contact loss | torque saturation | wall time (s) |\n";
        s += "| --- | --- | ---: | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
        for r in &self.runs {
            let status = match &r.error {
                Some(e) => format!("failed: {}", md_cell(e)),
                None => r.status.to_string(),
            };
            s += &format!(
                "| {} | {} | {} | {status} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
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
/// (`<case>/<figure>.svg`) and each run's `scenario.resolved.toml` and
/// `summary.json` (with `status: "failed"` and the error for a run that
/// failed at run time; `error.txt` for one that could not start) under
/// `<case>/<mode>/`, atomically.
pub fn write_reproduction(dir: &Path, reproduction: &Reproduction) -> std::io::Result<()> {
    super::super::write_atomically(dir, |tmp| {
        let report = &reproduction.report;
        std::fs::write(tmp.join("report.md"), report.to_markdown())?;
        let json = serde_json::to_string_pretty(report).map_err(std::io::Error::other)?;
        std::fs::write(tmp.join("report.json"), json + "\n")?;
        let mut stems: Vec<&str> = Vec::new();
        for r in &reproduction.runs {
            if !stems.contains(&r.case.as_str()) {
                stems.push(&r.case);
            }
            let run_dir = tmp.join(&r.case).join(r.folder());
            std::fs::create_dir_all(&run_dir)?;
            std::fs::write(
                run_dir.join("scenario.resolved.toml"),
                r.scenario.resolved_toml(),
            )?;
            let provenance = Provenance::current(&r.scenario.name);
            match (&r.result, &r.partial) {
                (Ok(out), _) => {
                    std::fs::write(run_dir.join("summary.json"), summary_json(out, &provenance))?
                }
                // Failed at run time: the summary up to the failure, `status: "failed"`.
                (Err(e), Some(out)) => std::fs::write(
                    run_dir.join("summary.json"),
                    summary_json_with_error(out, &provenance, Some(e)),
                )?,
                (Err(e), None) => std::fs::write(run_dir.join("error.txt"), format!("{e}\n"))?,
            }
        }
        for stem in stems {
            let ok: Vec<(ImpedanceMode, &RunRecord, &RunOutput)> = MODES
                .iter()
                .filter_map(|&m| {
                    let r = find(&reproduction.runs, stem, m, false)?;
                    r.result.as_ref().ok().map(|o| (m, r, o))
                })
                .collect();
            let title = format!(
                "{stem}, impedance {}",
                MODES.map(ImpedanceMode::as_str).join(" / ")
            );
            for kind in FigureKind::ALL {
                let plot_runs: Vec<PlotRun> = ok
                    .iter()
                    .filter(|(m, _, _)| kind != FigureKind::Impedance || *m != ImpedanceMode::None)
                    .map(|(m, r, o)| PlotRun {
                        label: m.as_str(),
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
