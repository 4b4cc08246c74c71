//! `dynimp keys`: every scenario key with its unit, default, allowed values
//! or range and meaning, as text or as the Markdown of
//! `docs/scenario-keys.md`.
//!
//! The key names and defaults are not written here: they are read from the
//! serde file types by serialising their defaults ([`ScenarioFile`] with the
//! default `[wall]`, [`ImpedanceParams::defaults_of`] for each mode, a
//! `[[surface]]` entry of each shape) and walking the tables. A key given
//! only when set (`extends`, `name`, `urdf`, `task.surface`, `surface[I].normals`)
//! is found by serialising a file with every optional field filled; the
//! shapes a surface key belongs to are those whose [`Shape`] arm names it. The unit, range and meaning of each key are
//! the hand-written [`registry`], one entry per key; a unit test fails when
//! the two differ.

mod registry;

use serde::Deserialize;
use toml::{Table, Value};

use super::file::{MeshSource, ScenarioFile, SurfaceFile, SurfaceMotionFile, TaskParams};
use crate::control::HybridParams;
use crate::control::hybrid::moment_params::{AdmittanceParams, GateParams, MomentParams};
use crate::control::impedance::{ImpedanceMode, ImpedanceParams};
use crate::physics::{FrictionParams, MeshNormals, Side};
use crate::shape::Shape;

/// One scenario key as `dynimp keys` lists it.
#[derive(Debug, Clone, PartialEq)]
pub struct Key {
    /// The dotted key as `--set` and sweep files name it (`task.start_m`,
    /// `surface[I].radius_m`: I the entry's index from 0).
    pub name: String,
    /// Its default.
    pub default: KeyDefault,
    /// Its unit and frame (`-` for none).
    pub unit: String,
    /// The values it may take, as validated.
    pub range: String,
    /// What it is, in one line.
    pub meaning: String,
    /// The `[impedance]` modes or `[[surface]]` shapes it belongs to; empty
    /// when it belongs to every one (and for keys of other tables).
    pub only_for: Vec<String>,
}

/// A key's default.
#[derive(Debug, Clone, PartialEq)]
pub enum KeyDefault {
    /// The value it takes when left out, as TOML.
    Value(String),
    /// What leaving it out means, for a key written only when set
    /// (`required` for one that must be given).
    Omitted(String),
}

impl std::fmt::Display for KeyDefault {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            KeyDefault::Value(v) | KeyDefault::Omitted(v) => f.write_str(v),
        }
    }
}

/// A key as found in the serialised defaults: its name, its default (None
/// when it is written only when set) and the modes or shapes it belongs to.
#[derive(Debug, Clone, PartialEq)]
struct Found {
    name: String,
    default: Option<Value>,
    only_for: Vec<String>,
}

/// Every leaf of `table` as (dotted name under `prefix`, value): a table's
/// own keys first, then its sub-tables', each in key order.
fn leaves(prefix: &str, table: &Table, out: &mut Vec<(String, Value)>) {
    let dotted = |k: &str| {
        if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}.{k}")
        }
    };
    for (k, v) in table.iter().filter(|(_, v)| !v.is_table()) {
        out.push((dotted(k), v.clone()));
    }
    for (k, v) in table {
        if let Value::Table(t) = v {
            leaves(&dotted(k), t, out);
        }
    }
}

fn table_of<T: serde::Serialize>(value: &T) -> Table {
    Table::try_from(value).expect("the scenario file types serialise to a table")
}

/// The scenario with the default `[wall]`: what a file without
/// `[[surface]]` resolves to.
fn default_file() -> ScenarioFile {
    ScenarioFile {
        wall: Some(Default::default()),
        ..ScenarioFile::default()
    }
}

/// The default scenario with every optional key outside `[impedance]` and
/// `[[surface]]` given (their values are placeholders, never shown).
fn filled_file() -> ScenarioFile {
    ScenarioFile {
        extends: Some(String::new()),
        name: Some(String::new()),
        urdf: Some(String::new()),
        task: TaskParams {
            surface: Some(String::new()),
            path_m: vec![[0.0; 3]; 2],
            ..TaskParams::default()
        },
        controller: HybridParams {
            moment: filled_moment(),
            ..HybridParams::default()
        },
        ..default_file()
    }
}

/// The moment law with every optional key given: an aligned, gated
/// admittance (placeholders; the keys of `rate = "fixed"` are a subset).
pub(super) fn filled_moment() -> MomentParams {
    MomentParams {
        admittance: Some(AdmittanceParams::Aligned {
            gain_rad_per_n_m_s: [0.0; 3],
            rate_limit_rad_s: 0.0,
            filter_hz: 0.0,
            gate: Some(GateParams {
                cop_fraction: [0.0; 2],
            }),
            gain_per_s: 0.0,
            floor_rad_s: 0.0,
            cop_fraction: [0.0; 2],
        }),
        ..MomentParams::default()
    }
}

/// The keys of every table but `[impedance]` and `[[surface]]`.
fn plain_keys() -> Vec<Found> {
    let mut defaults = Vec::new();
    leaves("", &table_of(&default_file()), &mut defaults);
    let mut all = Vec::new();
    leaves("", &table_of(&filled_file()), &mut all);
    all.into_iter()
        .filter(|(name, _)| !name.starts_with("impedance."))
        .map(|(name, _)| Found {
            default: defaults
                .iter()
                .find(|(n, _)| *n == name)
                .map(|(_, v)| v.clone()),
            name,
            only_for: Vec::new(),
        })
        .collect()
}

/// Merges `(name, default, owner)` into `found`: a key met again gains the
/// owner; owners that are all of `every` are dropped (the key is common).
fn merge(found: &mut Vec<Found>, keys: impl IntoIterator<Item = (String, Option<Value>, String)>) {
    for (name, default, owner) in keys {
        match found.iter_mut().find(|f| f.name == name) {
            Some(f) => f.only_for.push(owner),
            None => found.push(Found {
                name,
                default,
                only_for: vec![owner],
            }),
        }
    }
}

/// Empties the owner lists that name every one of `count` owners.
fn drop_common(found: &mut [Found], count: usize) {
    for f in found {
        if f.only_for.len() == count {
            f.only_for.clear();
        }
    }
}

/// The keys of `[impedance]` over every mode; a key's default is the
/// default scenario's (so `mode` defaults to the scenario's mode), else its
/// mode's.
fn impedance_keys() -> Vec<Found> {
    let mut scenario_default = Vec::new();
    leaves(
        "impedance",
        &table_of(&ScenarioFile::default().impedance),
        &mut scenario_default,
    );
    let mut found = Vec::new();
    for mode in ImpedanceMode::ALL {
        let mut keys = Vec::new();
        leaves(
            "impedance",
            &table_of(&ImpedanceParams::defaults_of(mode)),
            &mut keys,
        );
        merge(
            &mut found,
            keys.into_iter().map(|(name, v)| {
                let default = scenario_default
                    .iter()
                    .find(|(n, _)| *n == name)
                    .map_or(v, |(_, d)| d.clone());
                (name, Some(default), mode.as_str().to_string())
            }),
        );
    }
    drop_common(&mut found, ImpedanceMode::ALL.len());
    found
}

/// The mesh of a `[[surface]]` entry with every optional key given (placeholders).
fn filled_mesh() -> MeshSource {
    MeshSource {
        file: String::new(),
        normals: Some(MeshNormals::default()),
    }
}

/// A `[[surface]]` entry of `shape` with every optional key given (placeholders).
fn filled_surface(shape: Shape<MeshSource>) -> SurfaceFile {
    SurfaceFile {
        name: String::new(),
        shape,
        position_m: [0.0; 3],
        rpy_deg: [0.0; 3],
        side: Side::default(),
        motion: SurfaceMotionFile {
            direction: Some([0.0; 3]),
            ..SurfaceMotionFile::default()
        },
        stiffness_n_per_m: 0.0,
        damping_n_s_per_m: 0.0,
        friction: FrictionParams::default(),
    }
}

/// The keys of a `[[surface]]` entry over every shape: for each shape, the
/// keys an entry giving only `name` and the shape's own keys resolves to
/// (their defaults), then every further optional key. `name` and the
/// shape's own keys (`shape` and its sizes) have no default.
fn surface_keys() -> Vec<Found> {
    let mut found = Vec::new();
    let every = Shape::every(filled_mesh());
    for shape in every.iter().cloned() {
        let mut seed = table_of(&shape);
        let name = shape_name(&seed["shape"]);
        seed.insert("name".into(), Value::String(String::new()));
        let resolved = SurfaceFile::deserialize(Value::Table(seed.clone()))
            .expect("a seed entry deserialises");
        let mut defaults = Vec::new();
        leaves("", &table_of(&resolved), &mut defaults);
        let mut all = Vec::new();
        leaves("", &table_of(&filled_surface(shape)), &mut all);
        let mut keys: Vec<(String, Option<Value>, String)> = defaults
            .into_iter()
            .map(|(key, v)| {
                let default = (!seed.contains_key(&key)).then_some(v);
                (key, default, name.clone())
            })
            .collect();
        for (key, _) in all {
            if !keys.iter().any(|(n, _, _)| *n == key) {
                keys.push((key, None, name.clone()));
            }
        }
        merge(
            &mut found,
            keys.into_iter()
                .map(|(n, d, s)| (format!("surface[I].{n}"), d, s)),
        );
    }
    drop_common(&mut found, every.len());
    found
}

fn shape_name(shape: &Value) -> String {
    shape.as_str().unwrap_or_default().to_string()
}

/// The table a key belongs to: its first component (`""` at the top level).
fn section(name: &str) -> &str {
    if !name.contains(['.', '[']) {
        return "";
    }
    name.split(['.', '[']).next().unwrap_or_default()
}

/// The tables in the order `scenario.resolved.toml` writes them (the top
/// level first).
fn section_order() -> Vec<String> {
    let file = ScenarioFile {
        surface: vec![filled_surface(Shape::Plane {})],
        ..filled_file()
    };
    let text = toml::to_string_pretty(&file).expect("the scenario file serialises");
    let mut order = vec![String::new()];
    for line in text.lines().filter(|l| l.starts_with('[')) {
        let name = line.trim_matches(['[', ']']);
        let name = name
            .split(['.', '['])
            .next()
            .unwrap_or_default()
            .to_string();
        if !order.contains(&name) {
            order.push(name);
        }
    }
    order
}

/// Every key as found in the serialised defaults, in the order of
/// [`section_order`], without its documentation.
fn found_keys() -> Vec<Found> {
    let mut all = plain_keys();
    all.extend(impedance_keys());
    all.extend(surface_keys());
    let order = section_order();
    let rank = |f: &Found| order.iter().position(|s| s == section(&f.name));
    all.sort_by_key(|f| rank(f).unwrap_or(order.len()));
    all
}

/// Every scenario key with its documentation, tables in the order
/// `scenario.resolved.toml` writes them.
pub fn keys() -> Vec<Key> {
    let docs = registry::registry();
    found_keys()
        .into_iter()
        .map(|f| {
            let doc = docs.iter().find(|d| d.key == f.name);
            let missing = || format!("(undocumented: {})", f.name);
            Key {
                default: match (&f.default, doc.and_then(|d| d.omitted)) {
                    (Some(v), _) => KeyDefault::Value(v.to_string()),
                    (None, Some(omitted)) => KeyDefault::Omitted(omitted.to_string()),
                    (None, None) => KeyDefault::Omitted(missing()),
                },
                unit: doc.map_or_else(missing, |d| d.unit.to_string()),
                range: doc.map_or_else(missing, |d| d.range.clone()),
                meaning: doc.map_or_else(missing, |d| d.meaning.to_string()),
                only_for: f.only_for,
                name: f.name,
            }
        })
        .collect()
}

/// What `dynimp keys` prints: [`text`], or with `markdown` [`markdown`],
/// of every key.
pub fn listing(markdown: bool) -> String {
    let keys = keys();
    if markdown {
        self::markdown(&keys)
    } else {
        text(&keys)
    }
}

/// What a key's owner list says: `-` when it belongs to every mode or
/// shape of its table.
fn owners(key: &Key) -> String {
    if key.only_for.is_empty() {
        "-".to_string()
    } else {
        key.only_for.join(", ")
    }
}

/// The text of `dynimp keys`: a header, then one line per key (grep
/// finds a key with everything about it): `KEY | UNIT | DEFAULT | RANGE |
/// FOR | MEANING`, FOR the modes or shapes the key belongs to (`-`: all).
pub fn text(keys: &[Key]) -> String {
    let width = keys.iter().map(|k| k.name.len()).max().unwrap_or(0);
    let mut out = format!(
        "{:width$} | unit | default | allowed values or range | for (mode or shape; - all) | meaning\n",
        "key"
    );
    for k in keys {
        out.push_str(&format!(
            "{:width$} | {} | {} | {} | {} | {}\n",
            k.name,
            k.unit,
            k.default,
            k.range,
            owners(k),
            k.meaning
        ));
    }
    out
}

/// `text` as a Markdown table cell: `|` escaped, code spans kept.
fn cell(text: &str) -> String {
    text.replace('|', "\\|")
}

/// The Markdown of `docs/scenario-keys.md` (`dynimp keys --markdown`): one
/// table per scenario table, in the order `scenario.resolved.toml` writes
/// them.
pub fn markdown(keys: &[Key]) -> String {
    let mut out = String::from(
        "# Scenario keys\n\n\
         Generated by `dynimp keys --markdown > docs/scenario-keys.md`; do not edit \
         (a test fails when this file differs from what the binary prints). \
         `dynimp keys` prints the same list, one line per key.\n\n\
         Every key can be written in a scenario file, given by `--set KEY=VALUE` \
         (VALUE is TOML) and swept. A key of `[[surface]]` is written \
         `surface[I].KEY`, I the entry's index from 0 in file order. \
         \"for\" names the `[impedance]` modes or `[[surface]]` shapes a key \
         belongs to (- : every one); `--set impedance.mode=MODE` resets the \
         table to that mode's defaults. A default in code is the value the key \
         takes when left out, as TOML; in words, what leaving it out means.\n",
    );
    let mut current = None;
    for k in keys {
        let s = section(&k.name);
        if current != Some(s) {
            current = Some(s);
            let title = match s {
                "" => "Top level".to_string(),
                "surface" => "`[[surface]]`".to_string(),
                s => format!("`[{s}]`"),
            };
            out.push_str(&format!(
                "\n## {title}\n\n| key | unit | default | allowed values or range | for | meaning |\n| --- | --- | --- | --- | --- | --- |\n"
            ));
        }
        let default = match &k.default {
            KeyDefault::Value(v) => format!("`{}`", cell(v)),
            KeyDefault::Omitted(text) => cell(text),
        };
        out.push_str(&format!(
            "| `{}` | {} | {default} | {} | {} | {} |\n",
            k.name,
            cell(&k.unit),
            cell(&k.range),
            cell(&owners(k)),
            cell(&k.meaning)
        ));
    }
    out
}

#[cfg(test)]
mod tests;
