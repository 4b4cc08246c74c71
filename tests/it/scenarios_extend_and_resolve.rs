//! The scenario pipeline's `extends`: tables merge key by key, arrays and
//! scalars replace, a mode switch starts from the new mode's defaults,
//! cycles and deep chains are refused by name, paths are relative to the
//! extending file, an error in a base names the base; the shipped paper and
//! tuned scenarios differ only in `[controller]` and `[impedance]`, and the
//! resolved TOML that `dynimp scenarios show NAME --resolved` prints runs
//! to the same trace.

use std::path::{Path, PathBuf};

use dynimp::control::impedance::{ImpedanceMode, ImpedanceParams};
use dynimp::scenario::{MAX_EXTENDS_DEPTH, Origin, Scenario, load_builtin};
use dynimp::sim::{self, RunOptions};

use crate::support;

/// Writes `files` (relative path, text) under a new temporary folder.
fn folder(files: &[(&str, &str)]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in files {
        let path = dir.path().join(name);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, text).unwrap();
    }
    dir
}

fn load(dir: &Path, name: &str) -> Result<Scenario, String> {
    Scenario::load(&dir.join(name)).map_err(|e| e.to_string())
}

/// A short base: a surface-free default wall, 0.2 s, its own gains.
const BASE: &str = "description = \"base\"\n\
    [task]\nduration_s = 0.2\nforce_n = [0.0, 8.0, 0.0]\nstart_m = [0.10, 0.37, 0.6]\nend_m = [0.05, 0.37, 0.6]\n\
    [controller]\nforce_kp = 12.0\nkp = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]\n[controller.moment]\nki = 3000.0\n\
    [impedance]\nmode = \"dynamic\"\ndesign_gain = 2e5\nomega_n = 50.0\n";

#[test]
fn tables_merge_key_by_key_and_arrays_and_scalars_replace() {
    let child = "extends = \"base.toml\"\n\
        [task]\nduration_s = 0.3\nend_m = [0.0, 0.37, 0.6]\n\
        [controller]\nkp = [6.0, 5.0, 4.0, 3.0, 2.0, 1.0]\n";
    let dir = folder(&[("base.toml", BASE), ("child.toml", child)]);
    let s = load(dir.path(), "child.toml").unwrap();
    let f = s.file();
    // The child's scalars and arrays replace the base's...
    assert_eq!(f.task.duration_s, 0.3);
    assert_eq!(f.task.end_m, [0.0, 0.37, 0.6]);
    assert_eq!(f.controller.kp, [6.0, 5.0, 4.0, 3.0, 2.0, 1.0]);
    // ...and the keys it does not write are the base's.
    assert_eq!(f.task.force_n, [0.0, 8.0, 0.0]);
    assert_eq!(f.controller.force_kp, 12.0);
    assert_eq!(f.controller.moment.ki, 3000.0);
    assert_eq!(f.description, "base");
    assert_eq!(f.extends, None, "a resolved file names no base");
    let ImpedanceParams::Dynamic(d) = &f.impedance else {
        panic!("the base's mode is kept: {:?}", f.impedance)
    };
    assert_eq!((d.design_gain, d.omega_n), (2e5, 50.0));
    // A [[surface]] array replaces the base's whole array.
    let two = "[[surface]]\nname = \"a\"\nshape = \"sphere\"\nradius_m = 0.3\nposition_m = [0.0, 0.67, 0.6]\n\
               [[surface]]\nname = \"b\"\nshape = \"sphere\"\nradius_m = 0.1\nposition_m = [0.0, 2.0, 0.6]\n\
               [task]\nstart = \"touching\"\nduration_s = 0.2\n";
    let one = "extends = \"two.toml\"\n[[surface]]\nname = \"c\"\nshape = \"sphere\"\nradius_m = 0.3\nposition_m = [0.0, 0.67, 0.6]\n";
    let dir = folder(&[("two.toml", two), ("one.toml", one)]);
    let s = load(dir.path(), "one.toml").unwrap();
    let names: Vec<&str> = s.file().surface.iter().map(|x| x.name.as_str()).collect();
    assert_eq!(names, ["c"]);
}

#[test]
fn another_mode_starts_from_its_defaults_and_the_same_mode_merges() {
    let fixed = "extends = \"base.toml\"\n[impedance]\nmode = \"fixed\"\n";
    let same = "extends = \"base.toml\"\n[impedance]\nmode = \"dynamic\"\nzeta = 0.5\n";
    let bare = "extends = \"base.toml\"\n[impedance]\nzeta = 0.5\n";
    let back = "extends = \"fixed.toml\"\n[impedance]\nmode = \"dynamic\"\nzeta = 0.5\n";
    let dir = folder(&[
        ("base.toml", BASE),
        ("fixed.toml", fixed),
        ("same.toml", same),
        ("bare.toml", bare),
        ("back.toml", back),
    ]);
    let imp = |name: &str| load(dir.path(), name).unwrap().impedance().clone();
    assert_eq!(
        imp("fixed.toml"),
        ImpedanceParams::defaults_of(ImpedanceMode::Fixed)
    );
    let ImpedanceParams::Dynamic(d) = imp("same.toml") else {
        panic!("dynamic")
    };
    assert_eq!((d.design_gain, d.omega_n, d.zeta), (2e5, 50.0, 0.5));
    // No mode named: the keys apply to the base's mode.
    assert_eq!(imp("bare.toml"), imp("same.toml"));
    // Back to dynamic over a fixed base: the dynamic defaults, not the
    // grandparent's constants, plus the key written.
    let ImpedanceParams::Dynamic(mut expected) =
        ImpedanceParams::defaults_of(ImpedanceMode::Dynamic)
    else {
        panic!("dynamic")
    };
    expected.zeta = 0.5;
    assert_eq!(imp("back.toml"), ImpedanceParams::Dynamic(expected));
}

/// An error of the chain is one line naming the file, the key `extends`
/// and the value.
fn assert_extends_error(e: &str, file: &str, value: &str, what: &str) {
    assert!(!e.contains('\n'), "{e}");
    assert!(e.contains(file), "{e}");
    assert!(e.contains(&format!("extends = \"{value}\"")), "{e}");
    assert!(e.contains(what), "{e}");
}

#[test]
fn a_cycle_is_refused_by_name() {
    let dir = folder(&[
        ("a.toml", "extends = \"b.toml\"\n"),
        ("b.toml", "extends = \"a.toml\"\n"),
        ("self.toml", "extends = \"self.toml\"\n"),
    ]);
    let e = load(dir.path(), "a.toml").unwrap_err();
    assert_extends_error(&e, "b.toml", "a.toml", "cycle");
    let e = load(dir.path(), "self.toml").unwrap_err();
    assert_extends_error(&e, "self.toml", "self.toml", "cycle");
}

#[test]
fn the_chain_is_bounded() {
    // f0 extends f1 ... extends f(N): N bases below f0.
    let texts: Vec<(String, String)> = (0..=MAX_EXTENDS_DEPTH + 1)
        .map(|i| {
            let text = if i == MAX_EXTENDS_DEPTH + 1 {
                BASE.to_string()
            } else {
                format!("extends = \"f{}.toml\"\n", i + 1)
            };
            (format!("f{i}.toml"), text)
        })
        .collect();
    let refs: Vec<(&str, &str)> = texts
        .iter()
        .map(|(n, t)| (n.as_str(), t.as_str()))
        .collect();
    let dir = folder(&refs);
    let e = load(dir.path(), "f0.toml").unwrap_err();
    let last = format!("f{MAX_EXTENDS_DEPTH}.toml");
    let next = format!("f{}.toml", MAX_EXTENDS_DEPTH + 1);
    assert_extends_error(&e, &last, &next, &format!("at most {MAX_EXTENDS_DEPTH}"));
    // One base fewer is within the bound.
    load(dir.path(), "f1.toml").unwrap();
}

#[test]
fn a_base_is_found_relative_to_the_file_that_names_it() {
    let dir = folder(&[
        (
            "top/child.toml",
            "extends = \"../bases/mid.toml\"\n[task]\nduration_s = 0.3\n",
        ),
        (
            "bases/mid.toml",
            "extends = \"deep/root.toml\"\n[controller]\nforce_kp = 9.0\n",
        ),
        ("bases/deep/root.toml", BASE),
    ]);
    let s = load(dir.path(), "top/child.toml").unwrap();
    assert_eq!(s.task().duration_s, 0.3);
    assert_eq!(s.controller().force_kp, 9.0);
    assert_eq!(s.controller().moment.ki, 3000.0);
    // No file there: a built-in base by name.
    let dir = folder(&[("x.toml", "extends = \"base/tuned\"\n")]);
    let s = load(dir.path(), "x.toml").unwrap();
    assert_eq!(
        s.controller(),
        load_builtin("tuned/wipe_dynamic").unwrap().controller()
    );
    let dir = folder(&[("x.toml", "extends = \"nowhere.toml\"\n")]);
    let e = load(dir.path(), "x.toml").unwrap_err();
    assert_extends_error(&e, "x.toml", "nowhere.toml", "base/tuned");
}

#[test]
fn an_error_in_a_base_names_the_base() {
    let bad_type = BASE.replace("duration_s = 0.2", "duration_s = \"long\"");
    let bad_value = BASE.replace("duration_s = 0.2", "duration_s = -1.0");
    let dir = folder(&[
        ("type.toml", &bad_type),
        ("value.toml", &bad_value),
        (
            "a.toml",
            "extends = \"type.toml\"\n[controller]\nforce_kp = 1.0\n",
        ),
        ("b.toml", "extends = \"value.toml\"\n"),
        (
            "c.toml",
            "extends = \"value.toml\"\n[task]\nduration_s = 0.3\n",
        ),
    ]);
    let e = load(dir.path(), "a.toml").unwrap_err();
    assert!(
        e.starts_with(&dir.path().join("type.toml").display().to_string()),
        "{e}"
    );
    // The key's line in the base that wrote it.
    assert!(e.contains("task.duration_s (line 3)"), "{e}");
    let e = load(dir.path(), "b.toml").unwrap_err();
    assert!(
        e.starts_with(&dir.path().join("value.toml").display().to_string()),
        "{e}"
    );
    assert!(e.contains("task.duration_s = -1"), "{e}");
    // The extending file fixes it: no error.
    load(dir.path(), "c.toml").unwrap();
}

/// The paper cases as the shipped scenarios name them.
const PAPER: [&str; 7] = [
    "stiffer_wall_5pct",
    "tilted_wall_30",
    "tilted_wall_30_about_z",
    "vibrating_wall",
    "vibrating_wall_cos",
    "wipe_dynamic",
    "wipe_fixed",
];

#[test]
fn paper_and_tuned_differ_only_in_controller_and_impedance() {
    let table = |name: &str| {
        let mut t = toml::Table::try_from(load_builtin(name).unwrap().file()).unwrap();
        for key in ["description", "name"] {
            t.remove(key);
        }
        t
    };
    for name in PAPER {
        let mut paper = table(name);
        let mut tuned = table(&format!("tuned/{name}"));
        for key in ["controller", "impedance"] {
            let (p, t) = (paper.remove(key), tuned.remove(key));
            assert!(p.is_some() && t.is_some(), "{name}: {key}");
            if key == "controller" {
                assert_ne!(p, t, "{name}: the two configurations' gains");
            }
        }
        assert_eq!(
            paper, tuned,
            "{name}: only [controller] and [impedance] differ"
        );
    }
    // Each configuration's gains are the same in every case: written once.
    let controller = |name: &str| load_builtin(name).unwrap().controller().clone();
    for name in PAPER {
        assert_eq!(controller(name), controller("wipe_dynamic"), "{name}");
        assert_eq!(
            controller(&format!("tuned/{name}")),
            controller("tuned/wipe_dynamic"),
            "{name}"
        );
    }
    assert_eq!(
        controller("surfaces/sphere"),
        controller("tuned/wipe_dynamic")
    );
}

/// `dynimp scenarios show NAME --resolved`'s output.
fn shown_resolved(name: &str) -> String {
    let out = support::dynimp()
        .args(["scenarios", "show", name, "--resolved"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn the_resolved_toml_lists_every_key_and_runs_to_the_same_trace() {
    for name in dynimp::builtins::names() {
        let text = shown_resolved(name);
        let table: toml::Table = text.parse().unwrap();
        assert!(!table.contains_key("urdf"), "{name}: the built-in arm");
        assert!(!table.contains_key("extends"), "{name}: merged");
        for key in [
            "task",
            "controller",
            "impedance",
            "physics",
            "contact",
            "metrics",
            "health",
        ] {
            assert!(table.contains_key(key), "{name}: {key}");
        }
        let again = Scenario::from_text(&text, name.to_string(), Origin::BuiltIn(name.into()));
        let again = again.unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(again.file(), load_builtin(name).unwrap().file(), "{name}");
    }
    // A mesh path as the scenario wrote it.
    let mesh = shown_resolved("surfaces/mesh_panel");
    let written = dynimp::builtins::scenario_text("surfaces/mesh_panel").unwrap();
    let file_line = mesh.lines().find(|l| l.starts_with("file = ")).unwrap();
    assert!(written.contains(file_line), "{file_line}");
    // From a file of its own: the same trace, bit for bit.
    let name = "tilted_wall_30";
    let dir = folder(&[("resolved.toml", &shown_resolved(name))]);
    let path: PathBuf = dir.path().join("resolved.toml");
    let from_file = Scenario::load(&path).unwrap();
    let a = sim::run(&load_builtin(name).unwrap(), &RunOptions::default()).unwrap();
    let b = sim::run(&from_file, &RunOptions::default()).unwrap();
    assert_eq!(a.trace.values.len(), b.trace.values.len());
    assert!(
        a.trace
            .values
            .iter()
            .zip(&b.trace.values)
            .all(|(x, y)| x.to_bits() == y.to_bits()),
        "the resolved file runs to another trace"
    );
}

/// The force the pad presses with along its normal at t = 0 (N): the
/// trace's first `Fy`.
fn start_force(text: &str) -> f64 {
    let name = "surfaces/sphere";
    let s = Scenario::from_text(text, "pressed".into(), Origin::BuiltIn(name.into())).unwrap();
    let out = sim::run(&s, &RunOptions::default()).unwrap();
    out.trace.column("Fy").unwrap()[0]
}

/// A pressed start works against a surface that is not a `[wall]`: the
/// tool starts moved into the sphere along its normal until the pad's
/// points, each with its share of the sphere's 1e5 N/m, press the
/// reference force (10 N) along the pad's normal; touching, it presses
/// nothing.
#[test]
fn a_pressed_start_presses_a_sphere_with_the_reference_force() {
    let touching = dynimp::builtins::scenario_text("surfaces/sphere").unwrap();
    assert!(touching.contains("start = \"touching\""));
    let pressed = touching.replace("start = \"touching\"", "start = \"pressed\"");
    let f = start_force(&pressed);
    assert!(
        (f - 10.0).abs() < 1e-3 * 10.0,
        "pressed start: Fy(0) = {f} N"
    );
    let f = start_force(touching);
    assert!(f.abs() < 0.5, "touching start: Fy(0) = {f} N");
}
