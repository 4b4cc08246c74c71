//! `[wall]` is a shorthand for one `[[surface]]` plane named `wall`: the
//! nominal tuned wipe written either way gives a byte-identical trace.csv
//!. The plane's `rpy_deg = [90, 0, 0]` turns its +z
//! normal to world -y exactly (quarter turns are exact).

use std::path::Path;

use crate::support;

/// A short run: 0.1 s of the wipe.
const SHORT: [&str; 4] = [
    "--set",
    "task.duration_s=0.1",
    "--set",
    "task.end_m=[0.07, 0.37, 0.6]",
];

fn trace_of(dir: &Path, scenario: &Path) -> Vec<u8> {
    let mut args = vec![
        "run".to_string(),
        scenario.display().to_string(),
        "--out".into(),
        "out".into(),
        "--quiet".into(),
        "--no-plots".into(),
    ];
    args.extend(SHORT.iter().map(|s| s.to_string()));
    let out = support::dynimp()
        .current_dir(dir)
        .args(&args)
        .output()
        .expect("dynimp runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::read(dir.join("out/trace.csv")).expect("a trace")
}

#[test]
fn a_wall_and_the_same_plane_surface_give_identical_traces() {
    // Both from the touching start: the pressed start moves a [wall], never
    // a [[surface]] (without a [wall] it moves the tool into the surface).
    let text = dynimp::builtins::scenario_text("tuned/wipe_dynamic")
        .expect("built-in")
        .replace("[task]\n", "[task]\nstart = \"touching\"\n");
    let wall_table = "[wall]\n# Default wall: 1e5 N/m in total (10 N -> 0.1 mm), 300 N s/m.";
    assert!(
        text.contains(wall_table),
        "the built-in's [wall] table moved"
    );
    let as_surface = text.replace(
        wall_table,
        "[[surface]]\nname = \"wall\"\nshape = \"plane\"\nposition_m = [0.10, 0.37, 0.6]\nrpy_deg = [90.0, 0.0, 0.0]",
    );
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    for (dir, body) in [(&a, text.clone()), (&b, as_surface)] {
        std::fs::create_dir_all(dir).unwrap();
        std::fs::write(dir.join("s.toml"), body).unwrap();
    }
    let ta = trace_of(&a, &a.join("s.toml"));
    let tb = trace_of(&b, &b.join("s.toml"));
    assert!(ta.len() > 1000, "a real trace");
    assert!(ta == tb, "the traces differ");
}

/// The error of loading the tuned nominal scenario with `surfaces` (TOML)
/// appended, from a file named `bad.toml`; it must be one line.
fn load_error(surfaces: &str) -> String {
    let text = dynimp::builtins::scenario_text("tuned/wipe_dynamic").expect("built-in");
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("bad.toml");
    std::fs::write(&path, format!("{text}\n{surfaces}")).unwrap();
    let e = dynimp::scenario::Scenario::load(&path)
        .unwrap_err()
        .to_string();
    assert!(!e.contains('\n'), "{e}");
    e
}

#[test]
fn a_bad_surface_key_is_named_with_its_index() {
    let e = load_error(
        "[[surface]]\nname = \"ball\"\nshape = \"sphere\"\nradius_m = 0.1\nposition_m = [0.0, 1.0, 0.6]\n\n[[surface]]\nname = \"post\"\nshape = \"cylinder\"\nradius_m = -0.2\nhalf_height_m = 0.3\n",
    );
    assert!(e.contains("bad.toml"), "{e}");
    assert!(e.contains("surface[1].radius_m = -0.2"), "{e}");
}

#[test]
fn mesh_normals_on_another_shape_are_refused_by_name() {
    let e = load_error(
        "[[surface]]\nname = \"ball\"\nshape = \"sphere\"\nradius_m = 0.1\nposition_m = [0.0, 1.0, 0.6]\nnormals = \"smooth\"\n",
    );
    assert!(e.contains("surface[0].normals"), "{e}");
    assert!(e.contains("omitted for shape sphere"), "{e}");
}

/// Agreement of the two-triangle mesh wall with `[wall]` (N): 1e-6 N,
/// far above rounding. The mesh's projection rounds differently from the half-space's
/// dot product, by ~1e-17 m, i.e. ~1e-12 N per point at 1e5 N/m.
const PLANE_AS_MESH_FY_TOL_N: f64 = 1e-6;

#[test]
fn the_plane_as_mesh_scenario_presses_like_the_tuned_wipe() {
    // plane_as_mesh starts touching (no [wall] to press); so does its twin here.
    let fy = |name: &str| -> Vec<f64> {
        let s = dynimp::scenario::load_builtin(name).unwrap();
        let mut file = s.file().clone();
        file.task.start = dynimp::scenario::StartMode::Touching;
        let s = dynimp::scenario::Scenario::from_file(file, s.name, &s.origin).unwrap();
        let out = dynimp::sim::run(&s, &dynimp::sim::RunOptions::default()).unwrap();
        out.trace.column("Fy").expect("an Fy column")
    };
    let (a, b) = (fy("tuned/wipe_dynamic"), fy("surfaces/plane_as_mesh"));
    assert_eq!(a.len(), b.len());
    assert!(a.iter().any(|f| *f > 5.0), "the wipe presses");
    let worst = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(worst <= PLANE_AS_MESH_FY_TOL_N, "Fy differs by {worst} N");
}
