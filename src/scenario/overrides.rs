//! `--set KEY=VALUE` overrides of a scenario (`run`, `compare`,
//! `reproduce`; a future `sweep` reuses [`apply`] and
//! [`super::Scenario::with_overrides`]).
//!
//! KEY is a dotted scenario key (`wall.stiffness_n_per_m`,
//! `contact.sensor.seed`, `surface[0].radius_m`: an entry of an array of
//! tables by its index from 0, which must exist); VALUE is TOML (`2e5`, `[0, 20, 0]`, `"dls"`; a
//! bare word that is not TOML is taken as a string). An override replaces
//! the key's value in the scenario's table before it is deserialised and
//! validated like the file, so a bad value gets the same error as in a
//! file, and the resolved scenario records it.
//!
//! Overrides apply in the order given. A table with modes (`[impedance]`)
//! is checked against its current mode's keys: `impedance.mode=fixed`
//! switches the table to that mode with every key at its default (so
//! `wipe_dynamic --set impedance.mode=fixed` is `wipe_fixed`), later
//! `--set`s of its keys apply on top, and a key of another mode is refused
//! naming the modes it belongs to. The moment admittance's rate switches
//! alike: `controller.moment.admittance.rate=fixed` drops the keys only
//! `aligned` has; a key of the other rate is refused by serde, naming it.

use toml::{Table, Value};

use super::ScenarioFile;
use crate::control::HybridParams;
use crate::control::hybrid::moment_params::{ALIGNED_ONLY_KEYS, moved_key, moved_message};
use crate::control::impedance::{ImpedanceMode, ImpedanceParams};

/// The table with modes, and its mode key.
pub(super) const MODE_TABLE: &str = "impedance";
const MODE_KEY: &str = "impedance.mode";

/// The `[impedance]` table of `mode` with every key at its default.
fn mode_defaults(mode: ImpedanceMode) -> Table {
    Table::try_from(ImpedanceParams::defaults_of(mode)).expect("an impedance table serialises")
}

/// The mode a `mode` value names.
fn mode_named(value: &Value) -> Option<ImpedanceMode> {
    let name = value.as_str()?;
    ImpedanceMode::ALL.into_iter().find(|m| m.as_str() == name)
}

/// The mode an `[impedance]` table names (`fixed` when it names none).
fn mode_of(table: &Table) -> ImpedanceMode {
    table
        .get("mode")
        .and_then(mode_named)
        .unwrap_or(ImpedanceMode::Fixed)
}

/// The `[impedance]` table that a later table `over` (an extending file's)
/// is laid on: `base` itself, or, when `over` names another mode than
/// `base`'s, that mode's table with every key at its default, as
/// `--set impedance.mode=MODE` switches it ([`apply`]). An unknown mode
/// keeps `base` (deserialising then names the bad mode).
pub(super) fn mode_base(base: &Table, over: &Table) -> Table {
    match over.get("mode").and_then(mode_named) {
        Some(mode) if mode != mode_of(base) => mode_defaults(mode),
        _ => base.clone(),
    }
}

/// One `KEY=VALUE` override.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// The dotted key.
    pub key: String,
    /// The TOML value.
    pub value: Value,
}

/// A bad override: the key, the value as given, what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("--set {key}={value}: {message}")]
pub struct OverrideError {
    /// The key as given.
    pub key: String,
    /// The value as given.
    pub value: String,
    /// What is wrong.
    pub message: String,
}

/// Keys that are valid although their default is not written (optional
/// keys).
const OPTIONAL_KEYS: [&str; 4] = ["urdf", "name", "task.surface", "task.path_m"];

impl std::str::FromStr for Override {
    type Err = OverrideError;

    /// Parses `KEY=VALUE`.
    fn from_str(arg: &str) -> Result<Self, OverrideError> {
        let bad = |key: &str, value: &str, message: &str| OverrideError {
            key: key.to_string(),
            value: value.to_string(),
            message: message.to_string(),
        };
        let Some((key, text)) = arg.split_once('=') else {
            return Err(bad(arg, "", "expected KEY=VALUE"));
        };
        let key = key.trim();
        if key.is_empty() || key.split('.').any(|part| part.trim().is_empty()) {
            return Err(bad(key, text, "the key must be a dotted scenario key"));
        }
        // A line break would end the one-line TOML the value is parsed in
        // and start another key (`0.8\nname = "x"`).
        if text.contains(['\n', '\r']) {
            return Err(bad(
                key,
                &crate::params::clip_value(text),
                "the value must be on one line (it holds a line break)",
            ));
        }
        let value = parse_value(text.trim());
        Ok(Override {
            key: key.to_string(),
            value,
        })
    }
}

/// A VALUE as TOML; a bare word that is not TOML is a string.
fn parse_value(text: &str) -> Value {
    format!("v = {text}")
        .parse::<Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| Value::String(text.to_string()))
}

/// The table of every scenario key with its default (the schema a key is
/// checked against).
fn schema() -> Table {
    // With the default `[wall]`, which a file without `[[surface]]` gets,
    // and every key of the moment law (serde refuses one that does not
    // belong to the law written).
    let file = ScenarioFile {
        wall: Some(Default::default()),
        controller: HybridParams {
            moment: super::keys::filled_moment(),
            ..HybridParams::default()
        },
        ..ScenarioFile::default()
    };
    Table::try_from(file).expect("the default scenario serialises")
}

/// Applies `overrides` in order to the scenario table `table`, creating
/// missing tables; a key that is not a scenario key is an error naming it
/// (with the keys its table has).
pub fn apply(table: &mut Table, overrides: &[Override]) -> Result<(), OverrideError> {
    let schema = schema();
    for o in overrides {
        if o.key.trim() == MODE_KEY {
            switch_mode(table, o)?;
            continue;
        }
        if o.key.trim() == RATE_KEY {
            switch_rate(table, o);
        }
        match o.key.trim().strip_prefix("impedance.") {
            Some(key) => check_mode_key(table, key, o)?,
            None => check_key(&schema, o)?,
        }
        let parts: Vec<&str> = o.key.split('.').map(str::trim).collect();
        let (last, parents) = parts.split_last().expect("a non-empty key");
        let bad = |message: String| OverrideError {
            key: o.key.clone(),
            value: o.value.to_string(),
            message,
        };
        if indexed(last).is_some() {
            return Err(bad(format!("name a key inside `{last}`")));
        }
        let mut at = &mut *table;
        for part in parents {
            let entry = match indexed(part) {
                Some((name, index)) => {
                    let index = index.map_err(|()| {
                        bad(format!("the index in `{part}` must be a whole number"))
                    })?;
                    let entries = at.get_mut(name).and_then(Value::as_array_mut);
                    let count = entries.as_ref().map_or(0, |a| a.len());
                    entries.and_then(|a| a.get_mut(index)).ok_or_else(|| {
                        bad(format!(
                            "`{part}` does not exist: the scenario has {count} [[{name}]] entr{}",
                            if count == 1 { "y" } else { "ies" }
                        ))
                    })?
                }
                None => at
                    .entry(part.to_string())
                    .or_insert_with(|| Value::Table(Table::new())),
            };
            at = entry
                .as_table_mut()
                .ok_or_else(|| bad(format!("`{part}` is not a table in the scenario")))?;
        }
        at.insert(last.to_string(), o.value.clone());
    }
    Ok(())
}

/// The moment admittance's rate key, which switches like a mode.
const RATE_KEY: &str = "controller.moment.admittance.rate";

/// `controller.moment.admittance.rate=fixed` drops the keys only
/// `aligned` has (the value itself is then set like any key, and a bad one
/// refused by serde).
fn switch_rate(table: &mut Table, o: &Override) {
    if o.value.as_str() != Some("fixed") {
        return;
    }
    if let Some(controller) = table.get_mut("controller").and_then(Value::as_table_mut) {
        drop_aligned_keys(controller);
    }
}

/// The rate an extending file's `[controller]` table `over` names for the
/// moment admittance, if any.
fn rate_of(over: &Table) -> Option<&str> {
    over.get("moment")?.get("admittance")?.get("rate")?.as_str()
}

/// The `[controller]` table `base` that a later `[controller]` `over` (an
/// extending file's) is laid on: when `over` sets the moment admittance's
/// rate to `fixed`, the keys only `aligned` has are dropped from `base`, as
/// `--set controller.moment.admittance.rate=fixed` drops them ([`apply`]).
pub(super) fn rate_base(base: &mut Table, over: &Table) {
    if rate_of(over) == Some("fixed") {
        drop_aligned_keys(base);
    }
}

/// Drops the keys only `rate = "aligned"` has from the moment admittance
/// of the `[controller]` table `controller`.
fn drop_aligned_keys(controller: &mut Table) {
    let admittance = ["moment", "admittance"]
        .iter()
        .try_fold(controller, |t, k| t.get_mut(*k)?.as_table_mut());
    if let Some(a) = admittance {
        for key in ALIGNED_ONLY_KEYS {
            a.remove(key);
        }
    }
}

/// `impedance.mode=MODE`: the table becomes `MODE`'s, every key at its
/// default.
fn switch_mode(table: &mut Table, o: &Override) -> Result<(), OverrideError> {
    let mode = mode_named(&o.value).ok_or_else(|| OverrideError {
        key: o.key.clone(),
        value: o.value.to_string(),
        message: format!(
            "the mode must be one of {}",
            ImpedanceMode::ALL.map(ImpedanceMode::as_str).join(", ")
        ),
    })?;
    table.insert(MODE_TABLE.into(), Value::Table(mode_defaults(mode)));
    Ok(())
}

/// Checks that `key` (inside `[impedance]`) is a key of the table's current
/// mode (`fixed` when the table names none); a key of another mode is
/// refused naming the modes it belongs to.
fn check_mode_key(table: &Table, key: &str, o: &Override) -> Result<(), OverrideError> {
    let current = table
        .get(MODE_TABLE)
        .and_then(Value::as_table)
        .map_or(ImpedanceMode::Fixed, mode_of);
    let bad = |message: String| OverrideError {
        key: o.key.clone(),
        value: o.value.to_string(),
        message,
    };
    let defaults = mode_defaults(current);
    if defaults.contains_key(key) && !key.contains('.') {
        return Ok(());
    }
    let owners: Vec<&str> = ImpedanceMode::ALL
        .into_iter()
        .filter(|&m| mode_defaults(m).contains_key(key))
        .map(ImpedanceMode::as_str)
        .collect();
    let keys = defaults.keys().cloned().collect::<Vec<_>>().join(", ");
    Err(bad(if owners.is_empty() {
        format!(
            "unknown key `{}` ([impedance] mode {} has: {keys})",
            o.key,
            current.as_str()
        )
    } else {
        format!(
            "`{}` belongs to [impedance] mode {}, and this scenario's mode is {} (it has: {keys}); set {MODE_KEY} first: a mode switch resets the table to that mode's defaults",
            o.key,
            owners.join(" and "),
            current.as_str()
        )
    }))
}

/// `NAME[I]` as (NAME, I), I `Err` when not a whole number; `None` for a plain key.
fn indexed(part: &str) -> Option<(&str, Result<usize, ()>)> {
    let (name, rest) = part.strip_suffix(']')?.split_once('[')?;
    Some((name.trim(), rest.trim().parse().map_err(|_| ())))
}

/// Checks that `o.key` names a scenario key. Past an indexed part
/// (`surface[0]`) the entry's own keys are checked when it is deserialised
/// (its `deny_unknown_fields` names the key).
fn check_key(schema: &Table, o: &Override) -> Result<(), OverrideError> {
    if OPTIONAL_KEYS.contains(&o.key.as_str()) {
        return Ok(());
    }
    if let Some(to) = o.key.trim().strip_prefix("controller.").and_then(moved_key) {
        return Err(OverrideError {
            key: o.key.clone(),
            value: o.value.to_string(),
            message: format!("`{}` moved to `{to}`", o.key.trim()),
        });
    }
    let mut at = schema;
    let mut path = String::new();
    let parts: Vec<&str> = o.key.split('.').map(str::trim).collect();
    for (i, part) in parts.iter().enumerate() {
        if indexed(part).is_some() {
            return Ok(());
        }
        let last = i + 1 == parts.len();
        let known = |t: &Table| t.keys().cloned().collect::<Vec<_>>().join(", ");
        let unknown = |t: &Table, path: &str| OverrideError {
            key: o.key.clone(),
            value: o.value.to_string(),
            message: format!(
                "unknown key `{}` ({} has: {})",
                o.key,
                if path.is_empty() {
                    "the scenario".to_string()
                } else {
                    format!("[{path}]")
                },
                known(t)
            ),
        };
        match at.get(*part) {
            Some(Value::Table(t)) => at = t,
            Some(_) if last => return Ok(()),
            _ => return Err(unknown(at, &path)),
        }
        if !path.is_empty() {
            path.push('.');
        }
        path.push_str(part);
    }
    Ok(())
}

/// Deserialises `table` after applying `overrides`; a value of the wrong
/// type is reported with the override that set it.
pub fn file_with_overrides(
    mut table: Table,
    overrides: &[Override],
) -> Result<ScenarioFile, OverrideError> {
    let original = table.clone();
    apply(&mut table, overrides)?;
    match ScenarioFile::deserialize_table(table) {
        Ok(file) => Ok(file),
        Err(error) => {
            // Find the override that breaks it, to name its key.
            for o in overrides {
                let mut one = original.clone();
                apply(&mut one, std::slice::from_ref(o))?;
                if let Err(e) = ScenarioFile::deserialize_table(one) {
                    return Err(OverrideError {
                        key: o.key.clone(),
                        value: o.value.to_string(),
                        message: e.to_string(),
                    });
                }
            }
            Err(OverrideError {
                key: overrides
                    .iter()
                    .map(|o| o.key.as_str())
                    .collect::<Vec<_>>()
                    .join(","),
                value: String::new(),
                message: error.to_string(),
            })
        }
    }
}

/// Why a scenario table does not deserialise
/// ([`ScenarioFile::deserialize_table`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TableError {
    /// serde refused it: its one-line message (it names the key).
    #[error("{0}")]
    Serde(String),
    /// An array of the wrong length: the dotted key, the array as given,
    /// what is wrong.
    #[error("{key} = {shown}: {message}")]
    Length {
        /// The dotted key (`task.force_n`, `task.path_m[1]`).
        key: String,
        /// The array given (clipped).
        shown: String,
        /// What is wrong.
        message: String,
    },
}

impl ScenarioFile {
    /// Deserialises a scenario table, every array checked for its length
    /// at every depth as in a file.
    pub fn deserialize_table(table: Table) -> Result<ScenarioFile, TableError> {
        use serde::Deserialize;
        let given = Value::Table(table);
        let file = ScenarioFile::deserialize(given.clone()).map_err(|e| {
            TableError::Serde(
                moved_message(e.message()).unwrap_or_else(|| e.message().replace('\n', " ")),
            )
        })?;
        let parsed = Value::try_from(&file).map_err(|e| TableError::Serde(e.to_string()))?;
        super::diagnose::check_lengths("", &given, &parsed).map_err(|e| TableError::Length {
            key: e.key,
            shown: e.value,
            message: e.message,
        })?;
        Ok(file)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_toml_and_bare_words_strings() {
        let o: Override = "task.force_n=[0,20,0]".parse().unwrap();
        assert_eq!(o.key, "task.force_n");
        assert_eq!(o.value.as_array().unwrap().len(), 3);
        let o: Override = "wall.stiffness_n_per_m=2e5".parse().unwrap();
        assert_eq!(o.value.as_float(), Some(2e5));
        let o: Override = "controller.ik_method=dls".parse().unwrap();
        assert_eq!(o.value.as_str(), Some("dls"));
        assert!("novalue".parse::<Override>().is_err());
    }

    #[test]
    fn unknown_keys_are_named() {
        let mut t = Table::new();
        let o: Override = "wall.stifness=1".parse().unwrap();
        let e = apply(&mut t, &[o]).unwrap_err();
        assert!(e.to_string().contains("unknown key `wall.stifness`"), "{e}");
        assert!(e.to_string().contains("stiffness_n_per_m"), "{e}");
        let o: Override = "task.force_n.x=1".parse().unwrap();
        assert!(apply(&mut t, &[o]).is_err());
    }

    #[test]
    fn surface_entries_are_reached_by_index_and_errors_name_them() {
        let mut t: Table = "[[surface]]\nname = \"ball\"\nshape = \"sphere\"\nradius_m = 0.3\n"
            .parse()
            .unwrap();
        let set = |s: &str| -> Override { s.parse().unwrap() };
        let file = file_with_overrides(t.clone(), &[set("surface[0].radius_m=0.4")]).unwrap();
        assert_eq!(
            file.surface[0].shape,
            crate::shape::Shape::Sphere { radius_m: 0.4 }
        );
        let e = apply(&mut t, &[set("surface[1].radius_m=0.4")]).unwrap_err();
        assert_eq!(e.key, "surface[1].radius_m");
        assert!(e.message.contains("1 [[surface]] entry"), "{e}");
        let e = apply(&mut t, &[set("surface[x].radius_m=0.4")]).unwrap_err();
        assert!(e.message.contains("whole number"), "{e}");
        let e = file_with_overrides(t.clone(), &[set("surface[0].radus_m=0.4")]).unwrap_err();
        assert_eq!(e.key, "surface[0].radus_m");
        assert!(e.message.contains("radus_m"), "{e}");
        assert!(apply(&mut t, &[set("surface[0]=1")]).is_err());
    }

    #[test]
    fn a_wrong_type_names_its_key() {
        let overrides: Vec<Override> = ["task.duration_s=0.5", "wall.offset_m=[1]"]
            .iter()
            .map(|s| s.parse().unwrap())
            .collect();
        let e = file_with_overrides(Table::new(), &overrides).unwrap_err();
        assert_eq!(e.key, "wall.offset_m");
        let file = file_with_overrides(Table::new(), &overrides[..1]).unwrap();
        assert_eq!(file.task.duration_s, 0.5);
    }
}
