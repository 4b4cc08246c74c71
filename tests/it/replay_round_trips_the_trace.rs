//! The replay's embedded data round-trip: `dynimp run` writes replay.html
//! whose link and tool poses, parsed back out of the page, equal the
//! forward kinematics of the trace's joint angles; `dynimp replay RUN_DIR`
//! writes the same data again; `--no-replay` writes none; the page loads
//! nothing from the network.

use std::path::{Path, PathBuf};

use dynimp::kinematics::forward_kinematics;
use dynimp::model::JointVec;
use dynimp::report::replay::{self, ReplayData, pose_from7};

use crate::support;

/// Agreement (m) of every embedded link and tool position with the FK of
/// the trace's q1..q6 at the same step. The trace's angles are exact (Rust
/// prints f64 round-trip), Rapier's link frames agree with the analytic FK
/// of the same angles to ~1e-15 m and the page rounds positions to
/// `POSE_RESOLUTION_M` = 1e-10 m: 1e-9 m leaves a 10x margin over the
/// rounding, while a wrong frame, link or time is off by millimetres.
const FK_TOLERANCE_M: f64 = 1e-9;

/// Agreement of the rotation matrices' entries (dimensionless, ~rad): the
/// quaternions are rounded to 1e-10 per component.
const FK_ROTATION_TOLERANCE: f64 = 1e-9;

fn dynimp(args: &[&str], out: &Path) {
    let status = support::dynimp().args(args).arg(out).status().unwrap();
    assert!(status.success(), "dynimp {args:?} {} failed", out.display());
}

fn temp(name: &str) -> PathBuf {
    support::temp_path(&format!("replay-{name}"))
}

/// The trace's rows as numbers, with the column names.
fn read_trace(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

fn read_page(path: &Path) -> (String, ReplayData) {
    let page = std::fs::read_to_string(path).unwrap();
    let data = replay::read_html_data(&page).unwrap();
    (page, data)
}

#[test]
fn embedded_poses_equal_the_fk_of_the_trace() {
    let base = temp("roundtrip");
    let run = base.join("wipe_dynamic");
    dynimp(
        &[
            "run",
            "scenarios/wipe_dynamic.toml",
            "--quiet",
            "--no-plots",
            "--out",
        ],
        &run,
    );
    let (page, data) = read_page(&run.join("replay.html"));
    let arm = support::arm();
    let (header, rows) = read_trace(&run.join("trace.csv"));
    let col = |name: &str| header.iter().position(|c| c == name).unwrap();
    let (t_col, q_col, fy_col, n_col) = (col("t"), col("q1"), col("Fy"), col("n_contact"));
    let dt = rows[1][t_col] - rows[0][t_col];

    // One frame per display interval, from 0 to the end.
    let scene = &data.scene;
    let expected = (scene.duration_s * replay::DISPLAY_RATE_HZ).round() as usize + 1;
    assert_eq!(data.frames.len(), expected, "frames");
    assert_eq!(scene.bodies.len(), 6);
    assert_eq!(scene.pad.points_tool_m.len(), 35);
    assert!(
        scene.links.iter().filter(|l| l.body.is_some()).count() >= 6,
        "a visual per moving link"
    );

    let mut worst = (0.0f64, 0.0f64);
    for frame in &data.frames {
        let step = (frame.t / dt).round() as usize;
        let row = &rows[step];
        assert!(
            (row[t_col] - frame.t).abs() < 1e-9,
            "t {} vs {}",
            row[t_col],
            frame.t
        );
        let q = JointVec::<6>::from_column_slice(&row[q_col..q_col + 6]);
        let fk = forward_kinematics(&arm, &q);
        let pairs = fk
            .bodies
            .iter()
            .zip(&frame.links)
            .chain([(&fk.tool, &frame.tool)]);
        for (want, got) in pairs {
            let got = pose_from7(got);
            worst.0 = worst.0.max((want.translation - got.translation).amax());
            worst.1 = worst.1.max((want.rotation - got.rotation).amax());
        }
        // The readout's numbers are the trace's (rounded to 1e-4 N).
        assert!(
            (frame.wrench[1] - row[fy_col]).abs() <= 0.6e-4,
            "Fy at t = {}",
            frame.t
        );
        assert_eq!(
            frame.n_contact as f64, row[n_col],
            "n_contact at t = {}",
            frame.t
        );
        let in_contact = frame.pad_forces_n.iter().filter(|&&f| f > 0.0).count();
        assert!(
            in_contact <= frame.n_contact,
            "forces on points out of contact"
        );
        assert_eq!(frame.pad_points_m.len(), 35);
        assert_eq!(frame.surfaces.len(), scene.surfaces.len());
    }
    assert!(
        worst.0 <= FK_TOLERANCE_M,
        "a pose is {:.3e} m from the FK",
        worst.0
    );
    assert!(
        worst.1 <= FK_ROTATION_TOLERANCE,
        "a rotation is {:.3e} from the FK",
        worst.1
    );

    // Pressing at 10 N: the summed point normal forces are the wrench's Fy.
    let last = data.frames.last().unwrap();
    let sum: f64 = last.pad_forces_n.iter().sum();
    assert!(
        (sum - last.wrench[1]).abs() < 0.05 * last.wrench[1].abs() + 1e-3,
        "point forces sum to {sum} N, Fy {} N",
        last.wrench[1]
    );

    // Nothing from the network: no external script, stylesheet or import.
    for needle in ["<script src", "<link", "<img", "<iframe"] {
        assert!(!page.contains(needle), "the page has {needle}");
    }
    for quote in ["\"", "'", "`", ""] {
        for prefix in ["src=", "href=", "from", "import(", "url("] {
            for scheme in ["http:", "https:"] {
                let needle = format!("{prefix}{quote}{scheme}");
                assert!(!page.contains(&needle), "the page has {needle}");
                let spaced = format!("{prefix} {quote}{scheme}");
                assert!(!page.contains(&spaced), "the page has {spaced}");
            }
        }
    }

    // `dynimp replay RUN_DIR` re-runs the resolved scenario: the same data.
    let again = base.join("again.html");
    let status = support::dynimp()
        .args(["replay", "--quiet"])
        .arg(&run)
        .arg("--out")
        .arg(&again)
        .status()
        .unwrap();
    assert!(status.success(), "dynimp replay failed");
    let (_, data_again) = read_page(&again);
    assert_eq!(data_again.frames, data.frames, "the re-run's frames differ");

    // --no-replay writes none.
    let bare = base.join("bare");
    dynimp(
        &[
            "run",
            "scenarios/wipe_dynamic.toml",
            "--quiet",
            "--no-plots",
            "--no-replay",
            "--out",
        ],
        &bare,
    );
    assert!(bare.join("trace.csv").is_file());
    assert!(
        !bare.join("replay.html").exists(),
        "--no-replay wrote replay.html"
    );
    let _ = std::fs::remove_dir_all(&base);
}

/// A run that fails at run time (its pad sinks past a penetration bound
/// 5 % above the pressed start's 1e-4 m) gets a replay up to its failure,
/// from `dynimp run` and from `dynimp replay`; the page says it failed.
#[test]
fn a_failed_run_gets_a_replay_up_to_its_failure() {
    let base = temp("failed");
    let run = base.join("run");
    let o = support::dynimp()
        .args(["run", "wipe_dynamic", "--quiet", "--no-plots"])
        .args(["--set", "contact.max_penetration_m=1.05e-4", "--out"])
        .arg(&run)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let (_, data) = read_page(&run.join("replay.html"));
    let failure = data
        .scene
        .failure
        .clone()
        .expect("the page says the run failed");
    assert!(failure.contains("penetrates"), "{failure}");
    let (header, rows) = read_trace(&run.join("trace.csv"));
    let t = header.iter().position(|h| h == "t").unwrap();
    let last_t = rows.last().unwrap()[t];
    let last_frame = data.frames.last().unwrap().t;
    assert!(
        last_frame <= last_t + 1e-9,
        "{last_frame} after the trace's end {last_t}"
    );
    assert!(last_t < data.scene.duration_s);
    // `dynimp replay` of the failed folder: the same frames, exit 0.
    let page = base.join("again.html");
    let o = support::dynimp()
        .arg("replay")
        .arg(&run)
        .arg("--out")
        .arg(&page)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("the run failed"));
    let (_, again) = read_page(&page);
    assert_eq!(again.frames, data.frames);
    let _ = std::fs::remove_dir_all(&base);
}

/// Text that would end or comment out the page's data element, in a
/// description and a surface name, stays inside it as `\u003c`.
#[test]
fn markup_in_names_and_descriptions_stays_data() {
    let base = temp("markup");
    let out = base.join("run");
    let o = support::dynimp()
        .args(["run", "wipe_dynamic", "--quiet", "--no-plots"])
        .args(["--set", "description=\"<!--<script></script>\"", "--out"])
        .arg(&out)
        .args(["--set", "task.duration_s=0.03"])
        .args(["--set", "task.end_m=[0.091,0.37,0.6]"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (page, data) = read_page(&out.join("replay.html"));
    assert_eq!(data.scene.description, "<!--<script></script>");
    let start = page.find("id=\"replay-data\">").unwrap();
    let end = start + page[start..].find("</script>").unwrap();
    assert!(!page[start + "id=\"replay-data\">".len()..end].contains('<'));
    let _ = std::fs::remove_dir_all(&base);
}
