//! The scenario a name or a command-line argument names: a file, or one of
//! the built-ins embedded in the binary ([`crate::builtins`]). Where both
//! exist, a file at that path beats a built-in of the same name.

use std::path::{Path, PathBuf};

use super::{Origin, Scenario, ScenarioError};
use crate::builtins::{self, SCENARIOS};

/// Loads the built-in scenario `name`.
pub fn load_builtin(name: &str) -> Result<Scenario, ScenarioError> {
    let origin = Origin::BuiltIn(name.to_string());
    let text = builtins::scenario_text(name).ok_or_else(|| ScenarioError {
        file: origin.to_string(),
        key: "(file)".into(),
        value: name.to_string(),
        message: format!("no such built-in scenario (built-ins: {})", list_names()),
    })?;
    Scenario::from_text(text, name.to_string(), origin)
}

/// The built-in scenarios' names, comma separated.
fn list_names() -> String {
    builtins::names().collect::<Vec<_>>().join(", ")
}

/// Where a set of scenarios is read from: the built-ins, or a folder of
/// `NAME.toml` files (`reproduce --scenarios DIR`).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum ScenarioSource {
    /// The scenarios embedded in the binary.
    #[default]
    BuiltIn,
    /// A folder: scenario `NAME` is `DIR/NAME.toml`.
    Dir(PathBuf),
}

impl ScenarioSource {
    /// Loads scenario `name` from this source.
    pub fn load(&self, name: &str) -> Result<Scenario, ScenarioError> {
        match self {
            ScenarioSource::BuiltIn => load_builtin(name),
            ScenarioSource::Dir(dir) => Scenario::load(&dir.join(format!("{name}.toml"))),
        }
    }
}

/// The scenario a command-line argument names: the file at that path if
/// there is one, else the built-in of that name (a trailing `.toml` is
/// ignored). The error for neither names both places looked in.
pub fn resolve_arg(arg: &str) -> Result<Scenario, ScenarioError> {
    match named(Path::new(arg), SCENARIOS) {
        Named::File(path) => Scenario::load(path),
        Named::BuiltIn(name, _) => load_builtin(name),
        Named::Neither { name, looked } => Err(ScenarioError {
            file: arg.to_string(),
            key: "(file)".to_string(),
            value: looked.display().to_string(),
            message: format!(
                "no such file, and no built-in scenario named '{name}' \
                 (built-ins: {}; `dynimp scenarios` lists them)",
                list_names()
            ),
        }),
    }
}

/// What a command-line argument names among the files and the built-ins
/// of `table`: a file at that path wins; else the built-in of that name
/// (a trailing `.toml` ignored).
pub enum Named<'a> {
    /// The file at the argument's path.
    File(&'a Path),
    /// The built-in (name, TOML text).
    BuiltIn(&'a str, &'static str),
    /// Neither: the name looked up, and the path looked at (absolute).
    Neither {
        /// The argument less a trailing `.toml`.
        name: &'a str,
        /// The argument's path from the working directory.
        looked: PathBuf,
    },
}

/// The file or built-in of `table` ([`builtins::SCENARIOS`],
/// [`builtins::SWEEPS`]) that `arg` names ([`Named`]).
pub fn named<'a>(arg: &'a Path, table: &'static [(&'static str, &'static str)]) -> Named<'a> {
    if arg.exists() {
        return Named::File(arg);
    }
    let shown = arg.to_str().unwrap_or_default();
    let name = shown.strip_suffix(".toml").unwrap_or(shown);
    match builtins::text_in(table, name) {
        Some(text) => Named::BuiltIn(name, text),
        None => Named::Neither {
            name,
            looked: std::env::current_dir()
                .map(|cwd| cwd.join(arg))
                .unwrap_or_else(|_| arg.to_path_buf()),
        },
    }
}

/// The text `dynimp init FILE --from NAME` writes: a header saying how to
/// use the file, the built-in's own text, then every resolved key with its
/// value, commented out, as a reference.
pub fn init_text(file_name: &str, from: &str) -> Result<String, ScenarioError> {
    let scenario = load_builtin(from)?;
    let text = builtins::scenario_text(from).expect("loaded above");
    let mut out = format!(
        "# {file_name}: a dynimp scenario, started from the built-in '{from}' by\n\
         # `dynimp init` (dynimp {version}). Run it with `dynimp run {file_name}`.\n\
         #\n\
         # Every key not written here takes its documented default. The keys\n\
         # and values the run uses are listed, commented out, at the end of\n\
         # this file (and written to scenario.resolved.toml in the run folder):\n\
         # copy a key into its table above to change it. An omitted `urdf`\n\
         # means the built-in arm; `urdf = \"arm.urdf\"` (relative to this file)\n\
         # names another.\n\
         \n",
        version = env!("CARGO_PKG_VERSION"),
    );
    out.push_str(text.trim_end());
    out.push_str("\n\n# ---- every key with the value the run uses ----\n");
    for line in scenario.resolved_toml().lines() {
        if line.is_empty() {
            out.push_str("#\n");
        } else {
            out.push_str(&format!("# {line}\n"));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::ScenarioFile;

    #[test]
    fn an_init_file_parses_to_the_built_in() {
        let text = init_text("my.toml", "wipe_dynamic").unwrap();
        let a: ScenarioFile = toml::from_str(&text).unwrap();
        let b: ScenarioFile =
            toml::from_str(builtins::scenario_text("wipe_dynamic").unwrap()).unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn an_unknown_built_in_lists_the_others() {
        let e = load_builtin("nope").unwrap_err().to_string();
        assert!(e.contains("nope") && e.contains("wipe_dynamic"), "{e}");
    }
}
