//! `reproduce` (on a shortened horizon, to keep the suite fast) runs every
//! paper case in every impedance mode in both configurations, writes a
//! `report.json` that parses back to the same report and holds a row for
//! every figure of the paper's results table (docs/paper-readings.md,
//! 'Paper results table') per configuration, each row's verdict follows
//! from the two numbers beside it, each claim from its two numbers, and a
//! failing run is reported as such without stopping the others.

use std::path::PathBuf;

use dynimp::report::reproduce::{
    self, BEATS_RATIO, Case, Config, MODES, N_PAPER_ROWS, PAPER_CASES, Report,
};
use dynimp::scenario::Scenario;
use dynimp::study::ReproduceOptions;

use crate::support;

/// Long enough to pass the transient window and the force spikes, short
/// enough for the suite.
const HORIZON_S: f64 = 0.25;

/// Rows per configuration: one per scalar quantity per case.
const ROWS_PER_CONFIG: usize = 21;
/// Claims per case: dynamic against fixed, none and matched.
const CLAIMS_PER_CASE: usize = 3;

/// The (case, channel) pairs of the paper's results table
/// (docs/paper-readings.md, 'Paper results table'), row by row.
const EXPECTED: [(usize, &[&str], &[&str]); N_PAPER_ROWS] = [
    (1, &["wipe_dynamic"], &["x", "y", "z"]),
    (2, &["wipe_dynamic"], &["roll", "pitch", "yaw"]),
    (3, &["wipe_dynamic"], &["Fy"]),
    (4, &["wipe_dynamic"], &["Fy"]),
    (5, &["wipe_dynamic"], &["Mx", "Mz"]),
    (6, &["tilted_wall_30", "tilted_wall_30_about_z"], &["Fy"]),
    (
        7,
        &["tilted_wall_30", "tilted_wall_30_about_z"],
        &["Mx", "Mz"],
    ),
    (8, &["stiffer_wall_5pct"], &["Fy"]),
    (9, &["vibrating_wall", "vibrating_wall_cos"], &["Fy"]),
];

fn cases() -> Vec<Case> {
    reproduce::load_cases(&support::repo().join("scenarios")).unwrap()
}

fn options() -> ReproduceOptions<'static> {
    ReproduceOptions {
        horizon_s: Some(HORIZON_S),
        ..ReproduceOptions::default()
    }
}

/// Every row's verdict against its numbers: the verdict names the band the
/// ratio |ours| / |paper| falls in (reproduced within a factor 3 either
/// way, better below, worse above), and a row without a number failed and
/// says why. At least one row must carry a number, so a report in which
/// every run failed does not pass.
fn check_verdicts(report: &Report) {
    let mut numbers = 0;
    for r in &report.rows {
        let what = format!("{} {} {} {}", r.config, r.case, r.channel, r.quantity);
        match r.ours {
            Some(ours) => {
                numbers += 1;
                // Spikes left out stick out above the spike-free maximum,
                // which the whole-run peak bounds.
                for sp in &r.spikes {
                    assert!(sp.height.abs() > ours.abs(), "{what}: spike {sp:?}");
                }
                if let (false, Some(peak)) = (r.spikes.is_empty(), r.whole_run_peak) {
                    assert!(
                        ours.abs() <= peak.abs(),
                        "{what}: {ours} above the peak {peak}"
                    );
                }
                let ratio = ours.abs() / r.paper.abs();
                let band_holds = match r.verdict.as_str() {
                    "reproduced" => (1.0 / 3.0..=3.0).contains(&ratio),
                    "better" => ratio < 1.0 / 3.0,
                    "worse" => ratio > 3.0,
                    "not comparable" => r.reason.is_some(),
                    other => panic!("{what}: verdict {other} beside a number"),
                };
                assert!(
                    band_holds,
                    "{what}: ours {ours} against {} (ratio {ratio}) is not {}",
                    r.paper, r.verdict
                );
            }
            None => {
                let why = r.reason.as_deref().unwrap_or_default();
                assert_eq!(
                    r.verdict,
                    reproduce::Verdict::Failed,
                    "{what}: no number ({why})"
                );
                assert!(!why.is_empty(), "{what}: a row without a number says why");
            }
        }
    }
    assert!(numbers > 0, "every row failed: no run gave a number");
    // Each claim holds exactly when dynamic's number is at most 80 % of the
    // other's, and needs both numbers.
    for c in &report.claims {
        let expected = match (c.numbers.dynamic_pct, c.numbers.other_pct) {
            (Some(d), Some(o)) => d <= BEATS_RATIO * o,
            _ => false,
        };
        assert_eq!(c.holds, expected, "{} {} {}", c.config, c.case, c.claim);
    }
}

#[test]
fn the_report_holds_every_row_and_parses_back() {
    let dir: PathBuf = support::temp_path("reproduce");
    let cases = cases();
    let result = dynimp::study::reproduce(&cases, &options()).unwrap();
    reproduce::write_reproduction(&dir, &result).unwrap();

    // 2 configurations x 6 cases x 4 modes + the half-step run.
    assert_eq!(
        result.runs.len(),
        Config::ALL.len() * PAPER_CASES.len() * MODES.len() + 1
    );
    assert!(
        result.runs.iter().any(|r| r.summary().is_some()),
        "every run failed"
    );
    let report: Report =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    assert_eq!(report, result.report, "report.json round-trips");
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();

    for config in Config::ALL {
        let mine = report.rows.iter().filter(|r| r.config == config).count();
        assert_eq!(mine, ROWS_PER_CONFIG, "{config} rows");
        for (notes_row, cases, channels) in EXPECTED {
            for case in cases {
                for channel in channels {
                    let row = report
                        .rows
                        .iter()
                        .find(|r| {
                            r.config == config
                                && r.notes_row == notes_row
                                && r.case == *case
                                && r.channel == *channel
                        })
                        .unwrap_or_else(|| {
                            panic!("no {config} row {notes_row} for {case} {channel}")
                        });
                    assert!(
                        md.contains(&format!(
                            "| {config} | {notes_row} | {case} | {} | {} | {channel} |",
                            row.mode, row.quantity
                        )),
                        "report.md lacks {config} row {notes_row} {case} {channel}"
                    );
                }
            }
        }
    }
    assert_eq!(
        report.claims.len(),
        Config::ALL.len() * PAPER_CASES.len() * CLAIMS_PER_CASE
    );
    // report.md opens with the claims, then the counts.
    let claims_at = md.find("the paper's claim").expect("a claims section");
    let counts_at = md.find("## Verdict counts").expect("a counts section");
    let rows_at = md.find("## The paper's figures against ours").unwrap();
    assert!(claims_at < counts_at && counts_at < rows_at);
    check_verdicts(&report);
    // The rows that need the full 0.8 s say so on the short horizon.
    for r in report.rows.iter().filter(|r| [1, 4].contains(&r.notes_row)) {
        assert_eq!(
            r.verdict,
            reproduce::Verdict::Failed,
            "row {} {}",
            r.notes_row,
            r.channel
        );
    }
    // The rest are measured when their run succeeded.
    for r in report
        .rows
        .iter()
        .filter(|r| ![1, 4].contains(&r.notes_row))
    {
        let failed = r
            .reason
            .as_deref()
            .is_some_and(|w| w.starts_with("run failed"));
        assert!(
            r.ours.is_some() || failed,
            "row {} {} {}",
            r.notes_row,
            r.case,
            r.channel
        );
    }

    // Every paper figure of Section 6 is listed; each counterpart exists.
    for n in (12..=18).chain(20..=25) {
        let links: Vec<_> = report
            .figures
            .iter()
            .filter(|f| f.paper_figure == n)
            .collect();
        assert!(!links.is_empty(), "Figure {n} is listed");
        for f in links {
            let ours = f.ours.as_ref().expect("a counterpart");
            assert!(dir.join(ours).is_file(), "{ours} exists");
        }
    }
    // A paragraph per case; the parameters and the ambiguous readings.
    assert_eq!(report.cases.len(), Config::ALL.len() * PAPER_CASES.len());
    assert!(report.cases.iter().all(|c| !c.paragraph.is_empty()));
    for key in [
        "controller.kp",
        "wall.stiffness_n_per_m",
        "wall.friction.mu_static",
        "impedance.design_gain",
        "impedance.s_floor",
    ] {
        assert!(
            report.parameters.iter().any(|p| p.key == key),
            "parameter {key}"
        );
    }
    for point in ["D J^T a", "Regularisation", "Tilt axis", "vibration"] {
        assert!(
            report.readings.iter().any(|r| r.point.contains(point)),
            "reading of {point}"
        );
    }
    assert_eq!(report.dynimp_version, env!("CARGO_PKG_VERSION"));
    // The convergence check compares the two steps.
    let c = &report.convergence;
    assert_eq!(c.half_dt * 2.0, c.dt);
    // Every statistic is measured at both steps, except those of the late
    // window, which the shortened horizon does not reach (null, not 0).
    for r in &c.rows {
        let late = r.statistic.contains("late");
        assert_eq!(r.at_dt.is_some(), !late, "{} {}", r.channel, r.statistic);
        assert_eq!(
            r.at_half_dt.is_some(),
            !late,
            "{} {}",
            r.channel,
            r.statistic
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_failing_run_is_reported_and_the_others_carry_on() {
    let mut cases = cases();
    // The stiffer-wall case with a penetration bound its pressed start
    // (10 N on 1.05e5 N/m is 0.095 mm) leaves room for, but the wipe's start
    // (Fy above 10.5 N within milliseconds) exceeds: its runs stop with a
    // physics error at run time.
    let k = cases
        .iter()
        .position(|c| c.spec.stem == "stiffer_wall_5pct")
        .unwrap();
    let s = &cases[k].scenario;
    let mut file = s.file().clone();
    file.contact.max_penetration_m = 1e-4;
    cases[k].scenario = Scenario::from_file(file, s.name.clone(), &s.origin).unwrap();
    let options = ReproduceOptions {
        horizon_s: Some(0.06),
        ..ReproduceOptions::default()
    };
    let result = dynimp::study::reproduce(&cases, &options).unwrap();
    for r in &result.runs {
        assert_eq!(
            r.failure().is_some(),
            r.case == "stiffer_wall_5pct",
            "{} {}: {:?}",
            r.case,
            r.mode,
            r.failure()
        );
    }
    let row = result
        .report
        .rows
        .iter()
        .find(|r| r.notes_row == 8 && r.config == Config::Paper)
        .unwrap();
    assert_eq!(row.verdict, reproduce::Verdict::Failed);
    assert!(row.reason.as_deref().unwrap().starts_with("run failed: "));
    assert!(row.ours.is_none());
    let line = result
        .report
        .runs
        .iter()
        .find(|r| r.case == "stiffer_wall_5pct" && r.config == Config::Paper && r.mode == "dynamic")
        .unwrap();
    assert_eq!(line.status, dynimp::report::RunStatus::Failed);
    // A failed run is never healthy: its verdict starts with the failure.
    assert!(
        line.health.as_deref().unwrap().starts_with("run_failed"),
        "{line:?}"
    );
    check_verdicts(&result.report);

    // Written out, the failed run's folder holds its summary up to the
    // failure with `status: "failed"` and the error; a good run's has no status.
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("rep");
    reproduce::write_reproduction(&dir, &result).unwrap();
    let summary = |case: &str| -> serde_json::Value {
        let text = std::fs::read_to_string(dir.join(case).join("dynamic/summary.json")).unwrap();
        serde_json::from_str(&text).unwrap()
    };
    let failed = summary("stiffer_wall_5pct");
    assert_eq!(failed["status"], "failed", "{failed}");
    assert!(
        failed["error"].as_str().unwrap().contains("penetrates"),
        "{failed}"
    );
    // It stopped before the horizon's steps.
    let horizon_steps = (0.06 / cases[k].scenario.dt()).round() as u64;
    assert!(
        failed["steps"].as_u64().unwrap() < horizon_steps,
        "{failed}"
    );
    assert!(summary(PAPER_CASES[0].stem).get("status").is_none());
}
