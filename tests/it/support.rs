//! The fixtures the test modules share: the one real arm, the built binary's
//! invocation, the repository's files, temporary paths, and the readers of
//! a run's outputs. A fixture used by one module stays in that module.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use dynimp::model::Arm;
use dynimp::physics::{ContactMaterial, FrictionParams};

/// The Slurm array variables `dynimp sweep` reads its shard from; removed
/// from every invocation, so a suite run inside a Slurm job runs whole
/// sweeps (a test that wants a shard sets them on its own command).
const SLURM_VARIABLES: [&str; 5] = [
    "SLURM_ARRAY_TASK_ID",
    "SLURM_ARRAY_TASK_MIN",
    "SLURM_ARRAY_TASK_MAX",
    "SLURM_ARRAY_TASK_COUNT",
    "SLURM_ARRAY_TASK_STEP",
];

/// The repository's root (the crate's manifest folder).
pub fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The paper's arm, read from `assets/rpy6.urdf`.
pub fn arm() -> Arm {
    Arm::from_urdf_file(repo().join("assets/rpy6.urdf")).unwrap()
}

/// The built `dynimp` binary as a command, run in the repository's root
/// (a test sets its own folder with `current_dir`), without the Slurm
/// array variables.
pub fn dynimp() -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_dynimp"));
    command.current_dir(repo());
    for variable in SLURM_VARIABLES {
        command.env_remove(variable);
    }
    command
}

/// The output of `dynimp ARGS` run in `cwd`.
pub fn dynimp_in(cwd: &Path, args: &[&str]) -> Output {
    dynimp().current_dir(cwd).args(args).output().unwrap()
}

/// A command's standard output, as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A command's standard error, as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `o`, after checking that its command succeeded (else both streams).
pub fn ok(o: Output) -> Output {
    assert!(
        o.status.success(),
        "exit {:?}\nstdout: {}\nstderr: {}",
        o.status.code(),
        stdout(&o),
        stderr(&o)
    );
    o
}

/// A path `dynimp-NAME-PID` in the system's temporary folder, with nothing
/// left in it from before. The test modules share one process, so `name`
/// must be unique across them (each module prefixes its own).
pub fn temp_path(name: &str) -> PathBuf {
    let path = std::env::temp_dir().join(format!("dynimp-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&path);
    path
}

/// The names in `dir`, sorted.
pub fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// The `summary.json` of the run folder `dir`, as JSON.
pub fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

/// The default wall's contact material: 1e5 N/m, 300 N s/m in total, the
/// default friction.
pub fn material() -> ContactMaterial {
    ContactMaterial {
        stiffness_n_per_m: 1e5,
        damping_n_s_per_m: 300.0,
        friction: FrictionParams::default(),
    }
}
