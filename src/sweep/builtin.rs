//! The sweep a command-line argument names: a sweep file, or one of the
//! built-in sweeps ([`crate::builtins::SWEEPS`], the shipped `sweeps/*.toml`
//! embedded in the binary), so that `dynimp sweep robustness_envelope`
//! runs with nothing beside the binary. A file at that path wins, as for
//! scenarios. A built-in sweep's bases are the built-in scenarios.

use std::path::Path;

use super::SweepError;
use super::file::SweepFile;
use crate::builtins;
use crate::scenario::Origin;
use crate::scenario::builtin::{Named, named};

/// The sweep `arg` names: the file at that path if there is one, else the
/// built-in of that name (a trailing `.toml` is ignored). The error for
/// neither is one line naming both places looked in and the built-ins.
pub fn resolve(arg: &Path) -> Result<SweepFile, SweepError> {
    let (name, looked) = match named(arg, builtins::SWEEPS) {
        Named::File(path) => return SweepFile::load(path),
        Named::BuiltIn(name, text) => {
            return SweepFile::parse(text, Origin::BuiltIn(name.to_string()));
        }
        Named::Neither { name, looked } => (name, looked),
    };
    Err(SweepError::new(
        &crate::params::one_line(&arg.to_string_lossy()),
        "(file)",
        &crate::params::one_line(&looked.display().to_string()),
        format!(
            "no such file, and no built-in sweep named '{}' (built-ins: {}; `dynimp sweeps` lists them)",
            crate::params::clip_value(name),
            builtins::sweep_names().collect::<Vec<_>>().join(", ")
        ),
    ))
}

/// Whether `file` is a built-in sweep (its bases are then built-in
/// scenarios, never files).
pub fn is_builtin(file: &SweepFile) -> bool {
    file.origin.is_builtin()
}

/// What `dynimp sweeps` prints: one line per built-in sweep, its name and
/// what it plans (runs, bases, swept keys), read from the file itself.
pub fn listing() -> String {
    let width = builtins::sweep_names().map(str::len).max().unwrap_or(0);
    let mut out = String::new();
    for (name, text) in builtins::SWEEPS {
        let what = match SweepFile::parse(text, Origin::BuiltIn(name.to_string())) {
            Ok(file) => file.outline(),
            Err(e) => format!("(does not parse: {e})"),
        };
        out.push_str(&format!("{name:width$}  {what}\n"));
    }
    out
}

/// A name that is no built-in sweep's; the message lists the built-ins.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "no built-in sweep named '{}' (built-ins: {})",
    crate::params::clip_value(.name),
    builtins::sweep_names().collect::<Vec<_>>().join(", ")
)]
pub struct UnknownSweep {
    /// The name asked for.
    pub name: String,
}

/// The TOML text of the built-in sweep `name` (`dynimp sweeps show NAME`).
pub fn show(name: &str) -> Result<&'static str, UnknownSweep> {
    builtins::sweep_text(name).ok_or_else(|| UnknownSweep {
        name: name.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_built_in_is_found_by_name_and_a_file_wins() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("robustness_envelope");
        // No file there: the path's text is not a built-in's name.
        assert!(resolve(&missing).is_err());
        let file = resolve(Path::new("robustness_envelope")).unwrap();
        assert!(is_builtin(&file));
        assert_eq!(file.bases, ["tuned/wipe_dynamic"]);
        let named = resolve(Path::new("impedance_ablation.toml")).unwrap();
        assert!(is_builtin(&named));
        let path = dir.path().join("impedance_ablation.toml");
        std::fs::write(&path, "base = \"wipe_dynamic\"\n").unwrap();
        let own = resolve(&path).unwrap();
        assert!(!is_builtin(&own));
        assert_eq!(own.bases, ["wipe_dynamic"]);
    }

    /// `dynimp sweep robustness_envelope` and `dynimp sweep
    /// sweeps/robustness_envelope.toml` plan the same runs under the same
    /// ids, so either resumes the other's folder.
    #[test]
    fn the_built_in_and_the_shipped_file_plan_the_same_runs() {
        let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/robustness_envelope.toml");
        let ids = |file: &SweepFile| -> Vec<String> {
            let plan = super::super::plan(file).unwrap();
            plan.runs.into_iter().map(|r| r.run_id).collect()
        };
        let from_file = ids(&resolve(&shipped).unwrap());
        assert_eq!(from_file.len(), 48);
        assert_eq!(
            ids(&resolve(Path::new("robustness_envelope")).unwrap()),
            from_file
        );
    }

    #[test]
    fn a_missing_name_is_one_line_listing_the_built_ins() {
        let e = resolve(Path::new("nope")).unwrap_err().to_string();
        assert!(!e.contains('\n'), "{e}");
        for want in ["nope", "robustness_envelope", "impedance_ablation"] {
            assert!(e.contains(want), "{e}");
        }
        let e = show("nope").unwrap_err().to_string();
        assert!(e.contains("robustness_envelope"), "{e}");
    }

    #[test]
    fn the_listing_says_what_each_plans() {
        let text = listing();
        assert_eq!(text.lines().count(), builtins::SWEEPS.len());
        let line = |name: &str| {
            text.lines()
                .find(|l| l.starts_with(name))
                .unwrap()
                .to_string()
        };
        assert!(line("robustness_envelope").contains("48 runs"), "{text}");
        assert!(line("impedance_ablation").contains("24 runs"), "{text}");
    }
}
