//! `dynimp replay RUN_DIR` of a `matched` run: the re-run measures the
//! dynamic twin's stiffness first, as the run did, so the replayed page
//! holds the very frames `dynimp run` recorded.

use std::path::Path;

use dynimp::report::replay::{self, ReplayData};

use crate::support;

fn dynimp(dir: &Path, args: &[&str]) {
    let out = support::dynimp_in(dir, args);
    assert!(
        out.status.success(),
        "dynimp {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn read_page(path: &Path) -> ReplayData {
    replay::read_html_data(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn a_matched_run_folder_replays_the_frames_of_its_run() {
    let dir = tempfile::tempdir().unwrap();
    dynimp(
        dir.path(),
        &[
            "run",
            "wipe_dynamic",
            "--set",
            "impedance.mode=matched",
            "--set",
            "task.duration_s=0.1",
            "--out",
            "matched",
            "--quiet",
            "--no-plots",
        ],
    );
    let summary = std::fs::read_to_string(dir.path().join("matched/summary.json")).unwrap();
    assert!(summary.contains("\"matched_stiffness\": ["), "{summary}");
    dynimp(
        dir.path(),
        &["replay", "matched", "--out", "again.html", "--quiet"],
    );
    let ran = read_page(&dir.path().join("matched/replay.html"));
    let again = read_page(&dir.path().join("again.html"));
    assert_eq!(ran.frames.len(), 11, "0.1 s at 100 Hz, both ends");
    assert_eq!(again.scene, ran.scene);
    assert_eq!(again.frames, ran.frames, "the re-run's frames differ");
}
