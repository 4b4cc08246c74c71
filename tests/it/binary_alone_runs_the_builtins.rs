//! The built binary, copied alone into an empty folder (what `cargo install`
//! gives a user), lists and runs the built-in scenarios, prefers a file to a
//! built-in of the same name, names both places when neither exists, names
//! its commit in `--version`, and writes `init` files that run.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use dynimp::PROVENANCE;

use crate::support::{self, ok, stderr, stdout, summary};

/// An empty temporary folder holding nothing but a copy of the binary.
fn lonely_binary() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let bin = dir
        .path()
        .join(format!("dynimp{}", std::env::consts::EXE_SUFFIX));
    std::fs::copy(env!("CARGO_BIN_EXE_dynimp"), &bin).unwrap();
    (dir, bin)
}

/// Runs the binary in `dir` with `args`. Retries while the kernel says the
/// fresh copy is busy (ETXTBSY: another test thread forked while this copy
/// was still open for writing).
fn run_in(dir: &Path, bin: &Path, args: &[&str]) -> Output {
    for _ in 0..100 {
        match Command::new(bin).args(args).current_dir(dir).output() {
            Err(e) if e.raw_os_error() == Some(26) => {
                std::thread::sleep(std::time::Duration::from_millis(20))
            }
            result => return result.unwrap(),
        }
    }
    panic!("{} stayed busy", bin.display())
}

/// `wipe_dynamic` cut to its first `duration_s` (same start, same speed),
/// with `description`.
fn short_wipe(duration_s: f64, description: &str) -> String {
    let text = dynimp::builtins::scenario_text("wipe_dynamic").unwrap();
    let mut table: toml::Table = text.parse().unwrap();
    table.insert("description".into(), description.into());
    let task = table["task"].as_table_mut().unwrap();
    let point = |v: &toml::Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_float().unwrap())
            .collect()
    };
    let (start, end) = (point(&task["start_m"]), point(&task["end_m"]));
    let full = task["duration_s"].as_float().unwrap();
    let s = duration_s / full;
    let cut: Vec<f64> = start
        .iter()
        .zip(&end)
        .map(|(a, b)| a + (b - a) * s)
        .collect();
    task.insert("end_m".into(), cut.into());
    task.insert("duration_s".into(), duration_s.into());
    // Keep the metric windows inside the shortened run.
    table.insert(
        "metrics".into(),
        toml::toml! { transient_s = 0.005
        late_window_s = [0.01, 0.02] }
        .into(),
    );
    toml::to_string(&table).unwrap()
}

#[test]
fn scenarios_lists_and_shows_the_built_ins() {
    let (dir, bin) = lonely_binary();
    let list = stdout(&ok(run_in(dir.path(), &bin, &["scenarios"])));
    let line = list
        .lines()
        .find(|l| l.split_whitespace().next() == Some("wipe_dynamic"))
        .unwrap_or_else(|| panic!("no wipe_dynamic in\n{list}"));
    assert!(line.contains("dynamic impedance"), "{line}");
    for name in dynimp::builtins::names() {
        assert!(
            list.lines().any(|l| l.starts_with(name)),
            "{name} not listed"
        );
    }
    let shown = stdout(&ok(run_in(
        dir.path(),
        &bin,
        &["scenarios", "show", "wipe_dynamic"],
    )));
    let file = support::repo().join("scenarios/wipe_dynamic.toml");
    assert_eq!(shown, std::fs::read_to_string(file).unwrap());
    let bad = run_in(dir.path(), &bin, &["scenarios", "show", "nope"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(stderr(&bad).contains("wipe_dynamic"), "{}", stderr(&bad));
}

#[test]
fn a_built_in_runs_with_nothing_beside_the_binary_and_matches_the_urdf_on_disk() {
    let (dir, bin) = lonely_binary();
    let args = ["--quiet", "--no-plots"];
    ok(run_in(
        dir.path(),
        &bin,
        &[&["run", "wipe_dynamic", "--out", "x"][..], &args].concat(),
    ));
    let x = dir.path().join("x");
    let s = summary(&x);
    assert_eq!(s["scenario"], "wipe_dynamic");
    // The build's commit, not whatever repository the folder is in.
    assert_eq!(s["git_commit"], PROVENANCE.git_commit);
    let resolved = std::fs::read_to_string(x.join("scenario.resolved.toml")).unwrap();
    // The run folder holds the URDF it ran with and names it relatively.
    assert!(resolved.contains("urdf = \"robot.urdf\""), "{resolved}");
    assert_eq!(
        std::fs::read_to_string(x.join("robot.urdf")).unwrap(),
        dynimp::builtins::ARM_URDF
    );

    // The same scenario naming the repository's URDF file: the same trace.
    let urdf = support::repo().join("assets/rpy6.urdf");
    let text = dynimp::builtins::scenario_text("wipe_dynamic").unwrap();
    let with_urdf = format!("urdf = {:?}\n{text}", urdf.to_str().unwrap());
    std::fs::write(dir.path().join("on_disk.toml"), with_urdf).unwrap();
    ok(run_in(
        dir.path(),
        &bin,
        &[&["run", "on_disk.toml", "--out", "y"][..], &args].concat(),
    ));
    let trace = |d: &str| std::fs::read(dir.path().join(d).join("trace.csv")).unwrap();
    assert!(trace("x") == trace("y"), "traces differ");
}

#[test]
fn a_file_beats_a_built_in_of_the_same_name() {
    let (dir, bin) = lonely_binary();
    std::fs::write(
        dir.path().join("wipe_dynamic"),
        short_wipe(0.02, "the local file"),
    )
    .unwrap();
    ok(run_in(
        dir.path(),
        &bin,
        &["run", "wipe_dynamic", "--out", "x", "--quiet", "--no-plots"],
    ));
    let resolved = std::fs::read_to_string(dir.path().join("x/scenario.resolved.toml")).unwrap();
    assert!(resolved.contains("the local file"), "{resolved}");
}

#[test]
fn a_run_inside_another_repository_records_the_builds_commit() {
    let (dir, bin) = lonely_binary();
    let git = |args: &[&str]| {
        Command::new("git")
            .args(["-c", "user.name=t", "-c", "user.email=t@example.com"])
            .args(args)
            .current_dir(dir.path())
            .env_remove("GIT_DIR")
            .env_remove("GIT_WORK_TREE")
            .output()
    };
    let Ok(init) = git(&["init", "-q"]) else {
        eprintln!("no git: skipped");
        return;
    };
    assert!(init.status.success());
    assert!(
        git(&["commit", "-q", "--allow-empty", "-m", "other"])
            .unwrap()
            .status
            .success()
    );
    let foreign = String::from_utf8(git(&["rev-parse", "HEAD"]).unwrap().stdout).unwrap();
    std::fs::write(dir.path().join("short.toml"), short_wipe(0.02, "short")).unwrap();
    ok(run_in(
        dir.path(),
        &bin,
        &["run", "short.toml", "--out", "x", "--quiet", "--no-plots"],
    ));
    let s = summary(&dir.path().join("x"));
    assert_eq!(s["git_commit"], PROVENANCE.git_commit);
    assert_ne!(s["git_commit"], foreign.trim());
}

#[test]
fn a_missing_scenario_names_the_file_and_the_built_ins() {
    let (dir, bin) = lonely_binary();
    let o = run_in(dir.path(), &bin, &["run", "nope.toml", "--quiet"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    let looked = dir.path().canonicalize().unwrap().join("nope.toml");
    let cwd_spelling = dir.path().join("nope.toml");
    assert!(
        e.contains(&*looked.to_string_lossy()) || e.contains(&*cwd_spelling.to_string_lossy()),
        "{e}"
    );
    assert!(e.contains("built-in scenario named 'nope'"), "{e}");
    assert!(e.contains("wipe_dynamic"), "{e}");
}

#[test]
fn version_names_the_builds_commit() {
    let (dir, bin) = lonely_binary();
    let v = stdout(&ok(run_in(dir.path(), &bin, &["--version"])));
    assert!(v.contains(env!("CARGO_PKG_VERSION")), "{v}");
    assert!(v.contains(PROVENANCE.git_commit), "{v}");
    match PROVENANCE.git_hash {
        Some(h) => assert!(h.len() == 40 && h.bytes().all(|b| b.is_ascii_hexdigit())),
        None => assert!(v.contains("unknown"), "{v}"),
    }
}

#[test]
fn init_writes_a_file_that_runs_and_never_overwrites() {
    let (dir, bin) = lonely_binary();
    ok(run_in(
        dir.path(),
        &bin,
        &["init", "my.toml", "--from", "wipe_fixed"],
    ));
    let text = std::fs::read_to_string(dir.path().join("my.toml")).unwrap();
    assert!(text.starts_with("# my.toml: a dynimp scenario"), "{text}");
    assert!(text.contains("mode = \"fixed\""), "{text}");
    let again = run_in(dir.path(), &bin, &["init", "my.toml"]);
    assert_eq!(again.status.code(), Some(2));
    assert!(stderr(&again).contains("refusing to overwrite"));
    assert_eq!(
        std::fs::read_to_string(dir.path().join("my.toml")).unwrap(),
        text
    );
    ok(run_in(
        dir.path(),
        &bin,
        &["run", "my.toml", "--out", "x", "--quiet", "--no-plots"],
    ));
    assert_eq!(summary(&dir.path().join("x"))["scenario"], "my");
}

#[test]
fn reproduce_runs_the_built_ins_with_nothing_beside_the_binary() {
    let (dir, bin) = lonely_binary();
    ok(run_in(
        dir.path(),
        &bin,
        &["reproduce", "--out", "r", "--quiet"],
    ));
    let report = std::fs::read_to_string(dir.path().join("r/report.md")).unwrap();
    assert!(
        report.contains(PROVENANCE.git_commit),
        "no commit in the report"
    );
    // --scenarios DIR reads the folder instead: a folder without the cases fails.
    std::fs::create_dir(dir.path().join("empty")).unwrap();
    let o = run_in(
        dir.path(),
        &bin,
        &["reproduce", "--out", "s", "--quiet", "--scenarios", "empty"],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("wipe_dynamic.toml"), "{}", stderr(&o));
}

#[test]
fn completions_and_the_man_page_are_printed() {
    let (dir, bin) = lonely_binary();
    let bash = stdout(&ok(run_in(dir.path(), &bin, &["completions", "bash"])));
    assert!(
        bash.contains("dynimp") && bash.contains("scenarios"),
        "{bash}"
    );
    let man = stdout(&ok(run_in(dir.path(), &bin, &["completions", "man"])));
    assert!(man.contains(".TH") && man.contains("dynimp"), "{man}");
}

/// Every command of the README's tour is one the binary has, with flags it
/// takes and built-in names it knows: each line, given `--help` at its end,
/// parses (clap refuses an unknown subcommand or flag before it reaches
/// `--help`), and every built-in name the tour uses is listed by
/// `dynimp scenarios` or `dynimp sweeps`.
#[test]
fn the_readme_tour_is_what_the_binary_does() {
    let readme = std::fs::read_to_string(support::repo().join("README.md")).unwrap();
    let tour = readme
        .split("## A ten-line tour")
        .nth(1)
        .and_then(|s| s.split("```sh").nth(1))
        .and_then(|s| s.split("```").next())
        .expect("the README has a tour");
    let (dir, bin) = lonely_binary();
    let listed = stdout(&run_in(dir.path(), &bin, &["scenarios"]))
        + &stdout(&run_in(dir.path(), &bin, &["sweeps"]));
    let mut lines = 0;
    for line in tour.lines().filter(|l| l.starts_with("dynimp ")) {
        let command = line.split(" #").next().unwrap();
        let mut args: Vec<&str> = command.split_whitespace().skip(1).collect();
        args.push("--help");
        let o = run_in(dir.path(), &bin, &args);
        assert!(o.status.success(), "{command}: {}", stderr(&o));
        // The built-in the line names (the argument after the subcommand).
        if let ["run" | "compare" | "sweep", name, ..] = args.as_slice()
            && !name.starts_with('-')
            && !name.contains('.')
        {
            assert!(listed.contains(name), "{command}: no built-in {name}");
        }
        lines += 1;
    }
    assert!(lines >= 8, "{lines} tour lines");
}
