//! A bad sweep file or flag is refused before anything runs, with exit 2
//! and one line naming the file, the key and the value; nothing is written.

use crate::support;

/// Runs `dynimp sweep FILE --out DIR ARGS` on a sweep of `text`; returns
/// the error line and checks the exit code and that DIR was not created.
fn refused(text: &str, args: &[&str]) -> String {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("bad.toml");
    std::fs::write(&file, text).unwrap();
    let out = tmp.path().join("out");
    let o = support::dynimp()
        .arg("sweep")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{text}: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "one line: {stderr}");
    assert!(!out.exists(), "nothing written for {text}");
    stderr
}

const BASE: &str = "base = \"tuned/wipe_dynamic\"\n";

#[test]
fn a_key_in_grid_and_random_is_refused() {
    let e = refused(
        &format!(
            "{BASE}[grid]\n\"wall.tilt_deg\" = [0.0, 5.0]\n[random]\nsamples = 2\nseed = 1\n\
             uniform = {{ \"wall.tilt_deg\" = [0.0, 10.0] }}\n"
        ),
        &[],
    );
    assert!(
        e.contains("bad.toml") && e.contains("wall.tilt_deg") && e.contains("both"),
        "{e}"
    );
}

#[test]
fn an_unknown_key_is_refused() {
    let e = refused(&format!("{BASE}[grid]\n\"wall.stifness\" = [1e5]\n"), &[]);
    assert!(
        e.contains("bad.toml") && e.contains("wall.stifness") && e.contains("unknown key"),
        "{e}"
    );
    let e = refused(&format!("{BASE}samples = 3\n"), &[]);
    assert!(e.contains("samples = 3"), "{e}");
}

#[test]
fn a_bad_shard_is_refused() {
    let ok = format!("{BASE}[grid]\n\"task.duration_s\" = [0.01]\n");
    for shard in ["3/2", "0/4", "two/4"] {
        let e = refused(&ok, &["--shard", shard]);
        assert!(e.contains("--shard") && e.contains(shard), "{e}");
    }
}

#[test]
fn an_invalid_combination_names_its_run() {
    // The second value of physics.dt is negative: run 1 is invalid.
    let e = refused(
        &format!("{BASE}[grid]\n\"physics.dt\" = [1e-4, -1e-4]\n\"task.duration_s\" = [0.01]\n"),
        &[],
    );
    assert!(
        e.contains("bad.toml")
            && e.contains("run 1")
            && e.contains("physics.dt")
            && e.contains("-0.0001"),
        "{e}"
    );
}
