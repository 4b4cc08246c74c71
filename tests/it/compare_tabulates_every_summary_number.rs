//! `dynimp compare A B` writes `compare.json` and `compare.md` holding every
//! number of every channel of the two runs' `summary.json` (as `dynimp run`
//! writes them; a statistic null in both is left out), with B/A, and the
//! figures overlaying both runs.

use std::path::{Path, PathBuf};

use dynimp::report::compare::Comparison;

use crate::support::{self, summary};

const A: &str = "scenarios/wipe_fixed.toml";
const B: &str = "scenarios/wipe_dynamic.toml";

/// B/A is computed from the two values in double precision: it must agree
/// to the last bits.
const RATIO_REL_TOL: f64 = 1e-15;

fn dynimp(args: &[&str], out: &Path) {
    let status = support::dynimp()
        .args(args)
        .arg("--quiet")
        .arg("--out")
        .arg(out)
        .status()
        .unwrap();
    assert!(status.success(), "dynimp {args:?}");
}

#[test]
fn the_table_holds_both_summaries_and_their_ratio() {
    let base: PathBuf = support::temp_path("compare");
    let (dir_a, dir_b, dir_c) = (base.join("a"), base.join("b"), base.join("c"));
    dynimp(&["run", A, "--no-plots"], &dir_a);
    dynimp(&["run", B, "--no-plots"], &dir_b);
    dynimp(&["compare", A, B], &dir_c);
    let (sa, sb) = (summary(&dir_a), summary(&dir_b));
    let cmp: Comparison =
        serde_json::from_str(&std::fs::read_to_string(dir_c.join("compare.json")).unwrap())
            .unwrap();
    assert_eq!(cmp.a.label, "wipe_fixed");
    assert_eq!(cmp.b.label, "wipe_dynamic");
    let md = std::fs::read_to_string(dir_c.join("compare.md")).unwrap();

    // Every numeric (or null) statistic of every channel, from the runs' own files.
    let mut checked = 0;
    for (channel, stats) in sa["metrics"].as_object().unwrap() {
        for (key, va) in stats.as_object().unwrap() {
            if !(va.is_number() || va.is_null()) {
                continue;
            }
            let vb = &sb["metrics"][channel][key];
            if va.is_null() && vb.is_null() {
                // A percentage without a target: nothing to compare.
                assert!(
                    !cmp.rows
                        .iter()
                        .any(|r| &r.channel == channel && &r.statistic == key)
                );
                continue;
            }
            let row = cmp
                .rows
                .iter()
                .find(|r| r.section == "metrics" && &r.channel == channel && &r.statistic == key)
                .unwrap_or_else(|| panic!("no row for {channel}.{key}"));
            assert_eq!(row.a, va.as_f64(), "{channel}.{key}: A");
            assert_eq!(row.b, vb.as_f64(), "{channel}.{key}: B");
            match (va.as_f64(), vb.as_f64()) {
                (Some(a), Some(b))
                    if a != 0.0 && dynimp::report::compare::ratio_is_meaningful(key) =>
                {
                    let r = row.b_over_a.unwrap();
                    assert!(
                        (r - b / a).abs() <= RATIO_REL_TOL * (b / a).abs(),
                        "{channel}.{key}: B/A {r} vs {}",
                        b / a
                    );
                }
                _ => assert_eq!(row.b_over_a, None, "{channel}.{key}: no ratio"),
            }
            assert!(
                md.lines()
                    .any(|l| l.starts_with(&format!("| {channel} | {key} |"))),
                "compare.md lacks {channel}.{key}"
            );
            checked += 1;
        }
    }
    // 12 channels with their 7 statistics, and the 5 percentages of Fy.
    assert_eq!(checked, 12 * 7 + 5, "statistics checked");
    // The run-level numbers too.
    for key in [
        "contact_loss_fraction",
        "torque_saturation_fraction",
        "min_manipulability",
    ] {
        let row = cmp
            .rows
            .iter()
            .find(|r| r.section == "run" && r.statistic == key)
            .unwrap_or_else(|| panic!("no row for {key}"));
        assert_eq!(row.a, sa[key].as_f64());
        assert_eq!(row.b, sb[key].as_f64());
    }

    // It opens with the resolved keys that differ, every row has its unit,
    // and the meaningless ratios are left out.
    assert!(
        cmp.differences
            .iter()
            .any(|d| d.key.starts_with("impedance.")),
        "{:?}",
        cmp.differences
    );
    assert!(
        !cmp.differences
            .iter()
            .any(|d| d.key == "name" || d.key == "description")
    );
    assert!(md.contains("Resolved keys that differ"));
    assert!(md.find("Resolved keys that differ") < md.find("| channel | statistic |"));
    for row in &cmp.rows {
        assert!(
            !row.unit.is_empty(),
            "{} {} has no unit",
            row.channel,
            row.statistic
        );
        if row.statistic.starts_with("t_of")
            || row.statistic.starts_with("final_error")
            || row.statistic == "wall_time_s"
        {
            assert_eq!(row.b_over_a, None, "{} {}", row.channel, row.statistic);
        }
    }

    // The figures overlay both runs, each labelled with its file stem.
    for figure in ["position", "posture", "force", "moment", "impedance"] {
        let svg = std::fs::read_to_string(dir_c.join(format!("{figure}.svg"))).unwrap();
        assert!(svg.contains(">wipe_fixed</text>") && svg.contains(">wipe_dynamic</text>"));
        assert!(svg.contains(&format!(">wipe_fixed vs wipe_dynamic: {figure}</text>")));
    }
    let _ = std::fs::remove_dir_all(&base);
}
