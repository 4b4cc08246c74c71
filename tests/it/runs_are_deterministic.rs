//! The same scenario gives the same trace, bit for bit, in two separate
//! processes.

use crate::support;

#[test]
fn two_processes_write_identical_traces() {
    let base = support::temp_path("determinism");
    let mut traces = Vec::new();
    for k in 0..2 {
        let out = base.join(format!("run{k}"));
        let status = support::dynimp()
            .args(["run", "scenarios/wipe_dynamic.toml", "--quiet", "--out"])
            .arg(&out)
            .status()
            .unwrap();
        assert!(status.success());
        traces.push(std::fs::read(out.join("trace.csv")).unwrap());
    }
    let _ = std::fs::remove_dir_all(&base);
    assert!(traces[0].len() > 1000, "the trace has content");
    assert!(traces[0] == traces[1], "the two traces differ");
}
