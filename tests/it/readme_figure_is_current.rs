//! The README's figure (`docs/reproduce_wipe_dynamic_force.svg`) is what
//! `scripts/readme-figure.sh` writes today: `dynimp reproduce`'s nominal
//! force figure, regenerated here into a temporary folder and compared byte
//! for byte (the figures are deterministic).

use crate::support;

#[test]
fn the_committed_readme_figure_is_current() {
    let root = support::repo();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("reproduce");
    let status = support::dynimp()
        .current_dir(dir.path())
        .args(["reproduce", "--quiet", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    let fresh = std::fs::read(out.join("wipe_dynamic/force.svg")).unwrap();
    let committed = std::fs::read(root.join("docs/reproduce_wipe_dynamic_force.svg")).unwrap();
    assert!(
        fresh == committed,
        "docs/reproduce_wipe_dynamic_force.svg is stale: run scripts/readme-figure.sh"
    );
}
