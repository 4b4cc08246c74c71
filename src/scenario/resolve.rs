//! Resolve: where a scenario came from ([`Origin`]), the files it names
//! (the URDF; meshes are read by [`super::surfaces`]) and its `extends`
//! chain, merged into the one TOML table the later stages read.
//!
//! `extends = "NAME"` names a base: a path relative to the extending
//! file's folder (`../base/tuned.toml`), or, when no file is there, a
//! built-in scenario or base by name (`base/tuned`, `wipe_dynamic`; a
//! trailing `.toml` and leading `../` and `./` dropped, as for a built-in's
//! mesh files). A built-in extends relative to its own place in the
//! `scenarios/` tree. The extending file's table is laid over the base's:
//! tables merge key by key; arrays (also `[[surface]]`) and scalars
//! replace. Where the extending file sets `impedance.mode` to another mode
//! than the base's, its `[impedance]` starts from that mode's defaults, as
//! `--set impedance.mode=MODE` does (`overrides::mode_base`); where it sets
//! `controller.moment.admittance.rate = "fixed"`, the base's keys of the
//! aligned rate are dropped (`overrides::rate_base`).
//! Relative paths inside a base (`urdf`, a mesh's `file`) resolve against
//! the extending file's folder: the one the run names.

use std::path::{Path, PathBuf};

use toml::{Table, Value};

use super::ScenarioError;
use crate::builtins;
use crate::params::ParamError;

/// Most files an `extends` chain may hold below the scenario itself.
pub const MAX_EXTENDS_DEPTH: usize = 8;

/// The key that names a base.
pub const EXTENDS_KEY: &str = "extends";

/// Where a scenario (or a base it extends) was read from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Origin {
    /// A file on disk.
    File(PathBuf),
    /// A built-in by name ([`crate::builtins`]): `tuned/wipe_dynamic`, `base/tuned`.
    BuiltIn(String),
}

impl std::fmt::Display for Origin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Origin::File(p) => write!(f, "{}", p.display()),
            Origin::BuiltIn(name) => write!(f, "built-in:{name}"),
        }
    }
}

impl Origin {
    /// The folder relative paths resolve against: the file's own folder;
    /// `None` for a built-in, which has none (its files are looked for in
    /// the working directory, then among the embedded ones).
    pub fn folder(&self) -> Option<&Path> {
        match self {
            Origin::File(p) => Some(p.parent().unwrap_or(Path::new("."))),
            Origin::BuiltIn(_) => None,
        }
    }

    /// Whether this is a built-in.
    pub fn is_builtin(&self) -> bool {
        matches!(self, Origin::BuiltIn(_))
    }
}

impl From<&Path> for Origin {
    fn from(p: &Path) -> Self {
        Origin::File(p.to_path_buf())
    }
}

impl From<&PathBuf> for Origin {
    fn from(p: &PathBuf) -> Self {
        Origin::File(p.clone())
    }
}

impl From<PathBuf> for Origin {
    fn from(p: PathBuf) -> Self {
        Origin::File(p)
    }
}

impl From<&Origin> for Origin {
    fn from(o: &Origin) -> Self {
        o.clone()
    }
}

/// One file of an `extends` chain: where it came from, its text and its
/// own table (without `extends`).
#[derive(Debug, Clone)]
pub(super) struct Layer {
    pub origin: Origin,
    pub text: String,
    pub table: Table,
}

/// A scenario's text resolved: the merged TOML text and the chain's files,
/// the scenario's own first. A text without `extends` is kept as written
/// (so its errors keep their line numbers).
pub(super) struct Resolved {
    pub text: String,
    pub layers: Vec<Layer>,
}

/// The error naming `origin`, key `extends` and `value`.
fn extends_error(origin: &Origin, value: &str, message: String) -> ScenarioError {
    ScenarioError {
        file: origin.to_string(),
        key: EXTENDS_KEY.into(),
        value: format!("{value:?}"),
        message,
    }
}

/// Resolves the `extends` chain of `text` read from `origin`. A TOML syntax
/// error is left for the diagnose stage (the text is returned as is); an
/// error in a base names that base.
pub(super) fn resolve(text: &str, origin: &Origin) -> Result<Resolved, ScenarioError> {
    let Ok(mut table) = text.parse::<Table>() else {
        return Ok(Resolved {
            text: text.to_string(),
            layers: Vec::new(),
        });
    };
    if !table.contains_key(EXTENDS_KEY) {
        return Ok(Resolved {
            text: text.to_string(),
            layers: Vec::new(),
        });
    }
    let mut layers = Vec::new();
    let mut at = origin.clone();
    let mut at_text = text.to_string();
    loop {
        let Some(value) = table.remove(EXTENDS_KEY) else {
            layers.push(Layer {
                origin: at,
                text: at_text,
                table,
            });
            break;
        };
        let Value::String(name) = value else {
            return Err(extends_error(
                &at,
                &value.to_string(),
                "a string: the name or relative path of the base".into(),
            ));
        };
        layers.push(Layer {
            origin: at.clone(),
            text: std::mem::take(&mut at_text),
            table,
        });
        if layers.len() > MAX_EXTENDS_DEPTH {
            return Err(extends_error(
                &at,
                &name,
                format!("a chain of at most {MAX_EXTENDS_DEPTH} bases"),
            ));
        }
        let (base, base_text) = locate(&name, &at)?;
        if let Some(seen) = layers.iter().find(|l| l.origin == base) {
            return Err(extends_error(
                &at,
                &name,
                format!(
                    "a base that does not extend back: {} is already in the chain (a cycle)",
                    seen.origin
                ),
            ));
        }
        table = base_text.parse::<Table>().map_err(|e| ScenarioError {
            file: base.to_string(),
            key: "(file)".into(),
            value: String::new(),
            message: e.message().replace('\n', " "),
        })?;
        at = base;
        at_text = base_text;
    }
    let mut merged = Table::new();
    for layer in layers.iter().rev() {
        merge_top(&mut merged, layer.table.clone());
    }
    let text = toml::to_string(&merged).map_err(|e| extends_error(origin, "", e.to_string()))?;
    Ok(Resolved { text, layers })
}

/// The base `name` that a file at `from` extends, and its text.
fn locate(name: &str, from: &Origin) -> Result<(Origin, String), ScenarioError> {
    let built_in = |n: &str| {
        let n = n.strip_suffix(".toml").unwrap_or(n);
        builtins::extendable_text(n).map(|t| (Origin::BuiltIn(n.to_string()), t.to_string()))
    };
    match from {
        Origin::File(path) => {
            let folder = path.parent().unwrap_or(Path::new("."));
            let candidate = folder.join(name);
            if candidate.is_file() {
                let text = crate::params::read_limited(&candidate)
                    .map_err(|e| extends_error(from, name, format!("a readable file ({e})")))?;
                return Ok((Origin::File(candidate), text));
            }
            built_in(strip_up(name)).ok_or_else(|| {
                extends_error(
                    from,
                    name,
                    format!(
                        "an existing file (looked at {}) or a built-in scenario or base ({})",
                        candidate.display(),
                        known()
                    ),
                )
            })
        }
        Origin::BuiltIn(own) => {
            let folder = own.rsplit_once('/').map_or("", |(f, _)| f);
            let joined = normalise(&format!("{folder}/{name}"));
            built_in(&joined)
                .or_else(|| built_in(strip_up(name)))
                .ok_or_else(|| {
                    extends_error(
                        from,
                        name,
                        format!("a built-in scenario or base ({})", known()),
                    )
                })
        }
    }
}

/// The built-in scenarios and bases `extends` may name.
fn known() -> String {
    let bases = builtins::BASES
        .iter()
        .map(|(n, _)| format!("{}{n}", builtins::BASE_PREFIX));
    builtins::names()
        .map(str::to_string)
        .chain(bases)
        .collect::<Vec<_>>()
        .join(", ")
}

/// `name` without leading `../` and `./`.
fn strip_up(mut name: &str) -> &str {
    while let Some(r) = name.strip_prefix("../").or_else(|| name.strip_prefix("./")) {
        name = r;
    }
    name
}

/// A `/`-separated path with `.` and `..` folded (`tuned/../base/x` is
/// `base/x`); a `..` above the root is dropped.
fn normalise(path: &str) -> String {
    let mut parts: Vec<&str> = Vec::new();
    for part in path.split('/') {
        match part {
            "" | "." => {}
            ".." => {
                parts.pop();
            }
            p => parts.push(p),
        }
    }
    parts.join("/")
}

/// Lays the top-level table `over` on `base`: tables merge key by key,
/// arrays and scalars replace; an `[impedance]` naming another mode starts
/// from that mode's defaults, and a moment admittance set to `rate = "fixed"`
/// drops the base's aligned keys.
fn merge_top(base: &mut Table, over: Table) {
    for (key, value) in over {
        match (base.get_mut(&key), value) {
            (Some(Value::Table(b)), Value::Table(o)) => {
                if key == super::overrides::MODE_TABLE {
                    *b = super::overrides::mode_base(b, &o);
                }
                if key == "controller" {
                    super::overrides::rate_base(b, &o);
                }
                merge(b, o);
            }
            (_, value) => {
                base.insert(key, value);
            }
        }
    }
}

/// Lays table `over` on `base` key by key (tables merge, the rest replaces).
fn merge(base: &mut Table, over: Table) {
    for (key, value) in over {
        match (base.get_mut(&key), value) {
            (Some(Value::Table(b)), Value::Table(o)) => merge(b, o),
            (_, value) => {
                base.insert(key, value);
            }
        }
    }
}

/// The file of the chain that wrote dotted `key` (`task.force_n`,
/// `surface[1].radius_m`): the first layer, from the scenario itself down,
/// whose own table holds it.
pub(super) fn owner<'a>(layers: &'a [Layer], key: &str) -> Option<&'a Layer> {
    let holds = |table: &Table| {
        let mut at = Value::Table(table.clone());
        for part in key.split('.') {
            let (name, index) = match part.strip_suffix(']').and_then(|p| p.split_once('[')) {
                Some((n, i)) => (n, i.parse::<usize>().ok()),
                None => (part, None),
            };
            let Some(next) = at.get(name) else {
                return false;
            };
            at = match index {
                Some(i) => match next.get(i) {
                    Some(v) => v.clone(),
                    None => return false,
                },
                None => next.clone(),
            };
        }
        true
    };
    layers.iter().find(|l| holds(&l.table))
}

/// The URDF file a scenario from `origin` names (see
/// [`super::ScenarioFile::urdf`]): relative to its folder, then to the
/// working directory; `None` for the built-in arm.
pub(super) fn resolve_urdf(urdf: Option<&str>, origin: &Origin) -> Option<String> {
    let u = urdf?;
    let folder = origin.folder().unwrap_or(Path::new("."));
    let candidates = [folder.join(u), PathBuf::from(u)];
    let found = candidates
        .iter()
        .find(|c| c.is_file())
        .unwrap_or(&candidates[0]);
    Some(found.display().to_string())
}

/// The URDF text at the resolved path `urdf`, the built-in arm's without one.
pub(super) fn read_urdf(urdf: Option<&str>) -> Result<String, ParamError> {
    match urdf {
        Some(urdf) => crate::params::read_limited(Path::new(urdf))
            .map_err(|e| ParamError::new("urdf", urdf, format!("a readable file ({e})"))),
        None => Ok(crate::builtins::ARM_URDF.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_fold_their_dots() {
        assert_eq!(normalise("tuned/../base/tuned"), "base/tuned");
        assert_eq!(normalise("./a/./b"), "a/b");
        assert_eq!(normalise("../x"), "x");
        assert_eq!(strip_up("../../base/paper.toml"), "base/paper.toml");
    }

    #[test]
    fn the_owner_of_a_key_is_the_first_layer_holding_it() {
        let t = |s: &str| s.parse::<Table>().unwrap();
        let layers = vec![
            Layer {
                origin: Origin::BuiltIn("top".into()),
                text: String::new(),
                table: t("[task]\nduration_s = 1.0\n"),
            },
            Layer {
                origin: Origin::BuiltIn("base".into()),
                text: String::new(),
                table: t("[task]\nforce_n = [0, 1, 0]\n[[surface]]\nname = \"a\"\n"),
            },
        ];
        let at = |key: &str| owner(&layers, key).map(|l| l.origin.to_string());
        assert_eq!(at("task.duration_s").as_deref(), Some("built-in:top"));
        assert_eq!(at("task.force_n").as_deref(), Some("built-in:base"));
        assert_eq!(at("surface[0].name").as_deref(), Some("built-in:base"));
        assert_eq!(at("surface[1].name"), None);
    }
}
