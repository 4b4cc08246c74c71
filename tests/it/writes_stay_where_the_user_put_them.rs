//! Writes stay where the user put them: a scenario's `name` (which decides
//! the default folder `runs/<name>/`) never leaves `runs/` nor is `runs/`
//! itself; a command replaces only a folder the same command wrote; the
//! staging clean-up removes only this output's own marked leftovers;
//! `replay --out` and `init` never replace a file dynimp did not write;
//! a table's staging file never outlives its writer.

use std::path::Path;
use std::process::Output;

use dynimp::report::host_name;

use crate::support::{dynimp_in as dynimp, stderr};

/// A PID above Linux's largest `pid_max` (2^22): never a live process.
const DEAD_PID: u32 = 4_194_305;

/// A 30 ms wipe (9 mm at the shipped 0.3 m/s), as `--set`s.
const SHORT: [&str; 4] = [
    "--set",
    "task.duration_s=0.03",
    "--set",
    "task.end_m=[0.091,0.37,0.6]",
];

/// Runs `args` with the short wipe's `--set`s and no figures.
fn run_short(cwd: &Path, args: &[&str]) -> Output {
    let mut all: Vec<&str> = args.to_vec();
    all.extend(SHORT);
    all.extend(["--quiet", "--no-plots", "--no-replay"]);
    dynimp(cwd, &all)
}

/// A scenario file that is the built-in `wipe_dynamic` with `name = NAME`.
fn named(dir: &Path, file: &str, name_toml: &str) {
    let text = dynimp::builtins::scenario_text("wipe_dynamic").unwrap();
    std::fs::write(dir.join(file), format!("name = {name_toml}\n{text}")).unwrap();
}

/// Every entry under `dir`, recursively, as paths relative to it.
fn tree(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            out.push(p.strip_prefix(dir).unwrap().display().to_string());
            if p.is_dir() {
                stack.push(p);
            }
        }
    }
    out.sort();
    out
}

#[test]
fn a_name_that_would_leave_runs_is_refused_naming_name_before_any_work() {
    let root = tempfile::tempdir().unwrap();
    let cwd = root.path().join("a/b/c");
    std::fs::create_dir_all(&cwd).unwrap();
    let outside = root.path().join("escaped");
    let absolute = format!("{:?}", outside.display().to_string());
    for name in [
        "\"../../../escaped\"",
        absolute.as_str(),
        "\"\"",
        "\"a/../../escaped\"",
        "\"with space\"",
    ] {
        named(&cwd, "e.toml", name);
        let o = run_short(&cwd, &["run", "e.toml"]);
        assert_eq!(o.status.code(), Some(2), "name = {name}: {}", stderr(&o));
        let err = stderr(&o);
        assert!(err.contains("e.toml: name = "), "{err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        // The same from `compare`, whose default folder joins two names.
        let o = dynimp(&cwd, &["compare", "e.toml", "wipe_dynamic", "--quiet"]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains("name = "), "{}", stderr(&o));
    }
    // From `--set` too.
    for name in ["name=\"../../escaped\"", "name=\"\"", "name=\"/tmp/x\""] {
        let o = run_short(&cwd, &["run", "wipe_dynamic", "--set", name]);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        assert!(stderr(&o).contains("name = "), "{}", stderr(&o));
    }
    assert!(!outside.exists());
    assert_eq!(tree(&cwd), ["e.toml"], "nothing written");
}

#[test]
fn an_empty_name_cannot_make_runs_its_folder_and_delete_another_run() {
    // Before: `name = ""` made `runs/` the run folder, so the second run of
    // e.toml replaced `runs/` and with it `runs/wipe_dynamic/`.
    let dir = tempfile::tempdir().unwrap();
    named(dir.path(), "e.toml", "\"\"");
    assert_eq!(
        run_short(dir.path(), &["run", "e.toml"]).status.code(),
        Some(2)
    );
    let o = run_short(dir.path(), &["run", "wipe_dynamic"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        run_short(dir.path(), &["run", "e.toml"]).status.code(),
        Some(2)
    );
    assert!(dir.path().join("runs/wipe_dynamic/trace.csv").is_file());
}

#[test]
fn the_builtin_names_with_folders_still_make_their_default_folder() {
    let dir = tempfile::tempdir().unwrap();
    let o = run_short(dir.path(), &["run", "tuned/wipe_dynamic"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        dir.path()
            .join("runs/tuned/wipe_dynamic/summary.json")
            .is_file()
    );
}

/// A one-run sweep of the short wipe.
const SWEEP: &str = r#"
base = "wipe_dynamic"
[grid]
"task.duration_s" = [0.03]
"task.end_m" = [[0.091, 0.37, 0.6]]
"#;

#[test]
fn a_run_never_replaces_a_sweep_and_a_sweep_never_replaces_a_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir_all(d.join("sweeps")).unwrap();
    std::fs::write(d.join("sweeps/study.toml"), SWEEP).unwrap();
    let o = dynimp(d, &["sweep", "sweeps/study.toml", "--quiet", "--jobs", "1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let before = tree(&d.join("runs/study"));
    assert!(before.contains(&"results.csv".to_string()), "{before:?}");
    // `dynimp run study.toml` has the same default folder, runs/study/.
    named(d, "study.toml", "\"study\"");
    let o = run_short(d, &["run", "study.toml"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("`dynimp sweep`"), "{}", stderr(&o));
    let o = run_short(d, &["run", "wipe_dynamic", "--out", "runs/study"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    // Nor does a comparison or a reproduction (refused before running).
    let o = dynimp(
        d,
        &[
            "compare",
            "wipe_dynamic",
            "wipe_fixed",
            "--out",
            "runs/study",
            "--quiet",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let o = dynimp(d, &["reproduce", "--out", "runs/study", "--quiet"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(tree(&d.join("runs/study")), before, "the sweep is intact");

    // The other way: a sweep into a run's folder is refused too.
    let o = run_short(d, &["run", "wipe_dynamic", "--out", "one"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = dynimp(
        d,
        &["sweep", "sweeps/study.toml", "--out", "one", "--quiet"],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("`dynimp run`"), "{}", stderr(&o));
    assert!(d.join("one/trace.csv").is_file());
    // A run still replaces its own earlier run.
    let o = run_short(d, &["run", "wipe_dynamic", "--out", "one"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn staging_clean_up_never_deletes_a_folder_dynimp_did_not_make() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("D");
    let host = host_name();
    // A user's folder named like a dead process's
    // backup beside the output.
    let photos = d.join(format!(".photos.old-{host}-{DEAD_PID}"));
    let unmarked = d.join(format!(".myrun.tmp-{host}-{DEAD_PID}"));
    for f in [&photos, &unmarked] {
        std::fs::create_dir_all(f).unwrap();
        std::fs::write(f.join("keep.jpg"), "x").unwrap();
    }
    let o = run_short(dir.path(), &["run", "wipe_dynamic", "--out", "D/myrun"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(photos.join("keep.jpg").is_file());
    assert!(unmarked.join("keep.jpg").is_file());
    // And the run left no staging marker in its output.
    assert!(
        !d.join("myrun")
            .join(dynimp::report::out_dir::STAGING_MARKER)
            .exists()
    );
}

#[test]
fn stale_table_temporaries_of_a_sweep_are_cleaned() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("s.toml"), SWEEP).unwrap();
    let out = d.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join(".dynimp-output"), "written by dynimp sweep\n").unwrap();
    let host = host_name();
    let stale = out.join(format!(".results.jsonl.tmp-{host}-{DEAD_PID}"));
    std::fs::write(&stale, "half a table").unwrap();
    // Not a table's staging file: kept.
    let other = out.join(format!(".notes.txt.tmp-{host}-{DEAD_PID}"));
    std::fs::write(&other, "mine").unwrap();
    let o = dynimp(
        d,
        &["sweep", "s.toml", "--out", "out", "--quiet", "--jobs", "1"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.join("results.jsonl").is_file());
    assert!(!stale.exists(), "the dead writer's staging file is removed");
    assert!(other.exists());
}

#[test]
fn replay_out_never_replaces_a_file_it_did_not_write() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = run_short(d, &["run", "wipe_dynamic", "--out", "r"]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::write(d.join("thesis.tex"), "three years").unwrap();
    let o = dynimp(d, &["replay", "r", "--out", "thesis.tex", "--quiet"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("thesis.tex"), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(d.join("thesis.tex")).unwrap(),
        "three years"
    );
    // A page it wrote is replaced; a new path is written.
    let o = dynimp(d, &["replay", "r", "--out", "page.html", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = dynimp(d, &["replay", "r", "--out", "page.html", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        std::fs::read_to_string(d.join("page.html"))
            .unwrap()
            .starts_with("<!DOCTYPE html>")
    );
    // No staging file is left beside it.
    let hidden: Vec<String> = tree(d).into_iter().filter(|n| n.starts_with('.')).collect();
    assert!(hidden.is_empty(), "{hidden:?}");
}

#[test]
fn init_refuses_a_file_name_that_would_not_parse_or_not_name_a_scenario() {
    let dir = tempfile::tempdir().unwrap();
    for bad in [
        "my file.toml",
        "line\nbreak.toml",
        "semi;colon.toml",
        "a|b.toml",
    ] {
        let o = dynimp(dir.path(), &["init", bad]);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {}", stderr(&o));
        assert_eq!(stderr(&o).trim().lines().count(), 1, "{}", stderr(&o));
    }
    assert!(tree(dir.path()).is_empty(), "{:?}", tree(dir.path()));
    let o = dynimp(dir.path(), &["init", "ok_name.toml"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run_short(dir.path(), &["run", "ok_name.toml"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.path().join("runs/ok_name/summary.json").is_file());
}
