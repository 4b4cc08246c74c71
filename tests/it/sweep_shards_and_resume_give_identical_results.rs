//! `dynimp sweep`: the same results table whether the sweep runs whole, as
//! two shards in separate processes collected afterwards, or killed
//! (SIGKILL) half-way and resumed; finished runs are never rerun, and an
//! edited base never reuses a stale run.

use std::path::{Path, PathBuf};
use std::process::{Output, Stdio};
use std::time::{Duration, SystemTime};

use crate::support::dynimp;

/// A small sweep: 2 stiffnesses x 2 tilts x 2 random frequencies = 8 runs
/// of a 30 ms wipe at the shipped speed (0.3 m/s over 9 mm).
const SWEEP: &str = r#"
base = "tuned/wipe_dynamic"
[grid]
"task.duration_s" = [0.03]
"task.end_m" = [[0.091, 0.37, 0.6]]
"wall.stiffness_n_per_m" = [1e5, 3e5]
"wall.tilt_deg" = [0.0, 10.0]
[random]
samples = 2
seed = 3
uniform = { "wall.motion.frequency_hz" = [0.5, 2.0] }
log_uniform = { "wall.motion.amplitude_m" = [1e-4, 1e-3] }
"#;
const RUNS: usize = 8;

fn sweep(file: &Path, out: &Path, extra: &[&str]) -> Output {
    let o = dynimp()
        .arg("sweep")
        .arg(file)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

/// `(ran, already finished)` from the sweep's report line.
fn counts(o: &Output) -> (usize, usize) {
    let text = String::from_utf8_lossy(&o.stdout);
    let line = text.lines().find(|l| l.contains(" ran ")).expect(&text);
    let ran = line.split(" ran ").nth(1).unwrap();
    let (r, rest) = ran.split_once(", ").unwrap();
    let f = rest.split_whitespace().next().unwrap();
    (r.parse().unwrap(), f.parse().unwrap())
}

fn tables(dir: &Path) -> (Vec<u8>, Vec<u8>) {
    (
        std::fs::read(dir.join("results.csv")).unwrap(),
        std::fs::read(dir.join("results.jsonl")).unwrap(),
    )
}

/// The finished run folders of a sweep and their summary's mtime.
fn finished(dir: &Path) -> Vec<(PathBuf, SystemTime)> {
    let Ok(entries) = std::fs::read_dir(dir.join("runs")) else {
        return Vec::new();
    };
    let mut out: Vec<_> = entries
        .flatten()
        .map(|e| e.path())
        // A staging folder (`.ID.tmp-HOST-PID`) holds the marker just before
        // its rename into place: it is not a finished run yet.
        .filter(|p| !p.file_name().unwrap().to_string_lossy().starts_with('.'))
        .filter(|p| p.join(".dynimp-output").is_file())
        .map(|p| {
            let t = std::fs::metadata(p.join("summary.json"))
                .unwrap()
                .modified()
                .unwrap();
            (p, t)
        })
        .collect();
    out.sort();
    out
}

fn setup() -> (tempfile::TempDir, PathBuf) {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("small.toml");
    std::fs::write(&file, SWEEP).unwrap();
    (tmp, file)
}

#[test]
fn whole_sharded_and_single_threaded_sweeps_give_the_same_table() {
    let (tmp, file) = setup();
    let whole = tmp.path().join("whole");
    let o = sweep(&file, &whole, &["--jobs", "2", "--quiet"]);
    assert!(o.stdout.is_empty(), "--quiet prints nothing");
    let (csv, jsonl) = tables(&whole);
    let text = String::from_utf8(csv.clone()).unwrap();
    assert_eq!(text.lines().count(), RUNS + 1, "{text}");
    assert_eq!(finished(&whole).len(), RUNS);
    assert!(whole.join("summary.md").is_file());
    assert!(std::fs::read_dir(whole.join("maps")).unwrap().count() > 0);
    for forbidden in ["wall_time", "/tmp", "shard", "host"] {
        assert!(!text.contains(forbidden), "{forbidden} in {text}");
    }

    // Two shards at the same time into one folder, then collected.
    let sharded = tmp.path().join("sharded");
    let children: Vec<_> = ["1/2", "2/2"]
        .iter()
        .map(|s| {
            dynimp()
                .arg("sweep")
                .arg(&file)
                .arg("--out")
                .arg(&sharded)
                .args(["--jobs", "1", "--shard", s])
                .stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for c in children {
        let o = c.wait_with_output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert_eq!(counts(&o), (RUNS / 2, 0));
    }
    let collected = sweep(&file, &sharded, &[]);
    assert_eq!(counts(&collected), (0, RUNS), "collecting reruns nothing");
    assert_eq!(tables(&sharded), (csv.clone(), jsonl.clone()));

    let single = tmp.path().join("single");
    sweep(&file, &single, &["--jobs", "1", "--quiet"]);
    assert_eq!(tables(&single), (csv, jsonl));
}

#[test]
fn a_killed_sweep_resumes_without_rerunning_finished_runs() {
    let (tmp, file) = setup();
    let dir = tmp.path().join("killed");
    let mut child = dynimp()
        .arg("sweep")
        .arg(&file)
        .arg("--out")
        .arg(&dir)
        .args(["--jobs", "1", "--quiet"])
        .spawn()
        .unwrap();
    let deadline = std::time::Instant::now() + Duration::from_secs(120);
    while finished(&dir).len() < 2 {
        assert!(std::time::Instant::now() < deadline, "no run finished");
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let before = finished(&dir);
    assert!(
        before.len() < RUNS,
        "the sweep ended before it was killed; the test needs it killed half-way"
    );
    assert!(!dir.join("results.csv").exists());

    let o = sweep(&file, &dir, &["--jobs", "2"]);
    assert_eq!(counts(&o), (RUNS - before.len(), before.len()));
    let after = finished(&dir);
    assert_eq!(after.len(), RUNS);
    for (path, t) in &before {
        let now = after.iter().find(|(p, _)| p == path).expect("kept");
        assert_eq!(now.1, *t, "{} was rewritten", path.display());
    }
    let staging: Vec<_> = std::fs::read_dir(dir.join("runs"))
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(staging.is_empty(), "half-written runs left: {staging:?}");

    let whole = tmp.path().join("whole");
    sweep(&file, &whole, &["--quiet"]);
    assert_eq!(tables(&dir), tables(&whole));
}

#[test]
fn editing_the_base_reruns_every_run() {
    let tmp = tempfile::tempdir().unwrap();
    let base = tmp.path().join("base.toml");
    let text = dynimp()
        .args(["scenarios", "show", "tuned/wipe_dynamic"])
        .output()
        .unwrap()
        .stdout;
    std::fs::write(&base, &text).unwrap();
    let file = tmp.path().join("s.toml");
    std::fs::write(
        &file,
        "base = \"base.toml\"\n[grid]\n\"task.duration_s\" = [0.01]\n\"wall.tilt_deg\" = [0.0, 5.0]\n",
    )
    .unwrap();
    let dir = tmp.path().join("out");
    assert_eq!(counts(&sweep(&file, &dir, &[])), (2, 0));
    assert_eq!(counts(&sweep(&file, &dir, &[])), (0, 2));
    let mut edited = String::from_utf8(text).unwrap();
    edited.push_str("\n[metrics]\ntransient_s = 0.04\n");
    std::fs::write(&base, edited).unwrap();
    assert_eq!(counts(&sweep(&file, &dir, &[])), (2, 0));
    let rows = std::fs::read_to_string(dir.join("results.csv")).unwrap();
    assert_eq!(
        rows.lines().count(),
        3,
        "the table holds this sweep's runs only"
    );
}
