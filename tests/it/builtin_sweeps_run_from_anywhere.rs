//! The shipped sweep files are built into the binary: `dynimp sweep NAME`
//! runs from a folder with no `sweeps/` beside it, its default output
//! folder is `runs/NAME/`, a file of that name wins, `dynimp sweeps` lists
//! them, and a name that is neither is refused in one line listing the
//! built-ins.

use std::path::Path;

use crate::support::{self, dynimp_in as dynimp};

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The run folders a sweep wrote under `dir/runs/`.
fn runs_in(dir: &Path) -> usize {
    std::fs::read_dir(dir.join("runs")).map_or(0, |d| d.count())
}

#[test]
fn a_built_in_sweep_plans_and_runs_with_no_sweeps_folder() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    assert!(!d.join("sweeps").exists());
    // The last of the 24 runs only (one matched run and its twin): the
    // whole plan is validated, one run made.
    let o = dynimp(
        d,
        &[
            "sweep",
            "impedance_ablation",
            "--out",
            "D",
            "--shard",
            "24/24",
            "--jobs",
            "1",
        ],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert!(
        out.contains("24 runs (shard 24/24: 1 runs); ran 1"),
        "{out}"
    );
    assert_eq!(runs_in(&d.join("D")), 1);
}

#[test]
fn a_built_in_sweeps_default_folder_is_runs_slash_its_name() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A folder dynimp did not write is refused before anything is planned:
    // the message names the default folder.
    let taken = d.join("runs/robustness_envelope");
    std::fs::create_dir_all(&taken).unwrap();
    std::fs::write(taken.join("notes.txt"), "mine").unwrap();
    let o = dynimp(d, &["sweep", "robustness_envelope", "--quiet"]);
    assert_eq!(o.status.code(), Some(2));
    let err = text(&o.stderr);
    assert!(err.contains("runs/robustness_envelope"), "{err}");
    assert!(err.contains("not written by dynimp"), "{err}");
}

#[test]
fn a_file_of_that_name_wins() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("impedance_ablation.toml"),
        "base = \"wipe_dynamic\"\n[grid]\n\"task.duration_s\" = [0.02]\n",
    )
    .unwrap();
    let o = dynimp(
        d,
        &["sweep", "impedance_ablation.toml", "--out", "E", "--quiet"],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(
        runs_in(&d.join("E")),
        1,
        "the file's one run, not the built-in's 24"
    );
    assert!(d.join("E/results.csv").is_file());
}

#[test]
fn a_missing_name_is_refused_in_one_line_listing_the_built_ins() {
    let dir = tempfile::tempdir().unwrap();
    let o = dynimp(dir.path(), &["sweep", "no_such_sweep", "--quiet"]);
    assert_eq!(o.status.code(), Some(2));
    let err = text(&o.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    for want in [
        "no_such_sweep",
        "impedance_ablation",
        "robustness_envelope",
        "dynimp sweeps",
    ] {
        assert!(err.contains(want), "{want}: {err}");
    }
    assert!(!dir.path().join("runs").exists(), "nothing is written");
}

#[test]
fn dynimp_sweeps_lists_and_shows_the_built_ins() {
    let dir = tempfile::tempdir().unwrap();
    let o = dynimp(dir.path(), &["sweeps"]);
    assert!(o.status.success());
    let list = text(&o.stdout);
    assert!(
        list.lines()
            .any(|l| l.starts_with("impedance_ablation") && l.contains("24 runs")),
        "{list}"
    );
    assert!(
        list.lines()
            .any(|l| l.starts_with("robustness_envelope") && l.contains("48 runs")),
        "{list}"
    );
    let o = dynimp(dir.path(), &["sweeps", "show", "robustness_envelope"]);
    assert!(o.status.success());
    let shipped = support::repo().join("sweeps/robustness_envelope.toml");
    assert_eq!(text(&o.stdout), std::fs::read_to_string(shipped).unwrap());
    let o = dynimp(dir.path(), &["sweeps", "show", "nope"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("robustness_envelope"));
}
