use super::*;
use crate::control::impedance::DEFAULT_DESIGN_GAIN;
use crate::scenario::overrides::{Override, file_with_overrides};

/// Every leaf of a resolved scenario table, `[[surface]]` entries as
/// `surface[I].KEY`.
fn resolved_leaves(table: &Table) -> Vec<String> {
    let mut out = Vec::new();
    let mut plain = table.clone();
    if let Some(Value::Array(entries)) = plain.remove("surface") {
        for entry in entries {
            let mut keys = Vec::new();
            leaves("surface[I]", entry.as_table().unwrap(), &mut keys);
            out.extend(keys.into_iter().map(|(k, _)| k));
        }
    }
    let mut keys = Vec::new();
    leaves("", &plain, &mut keys);
    out.extend(keys.into_iter().map(|(k, _)| k));
    out
}

#[test]
fn every_key_has_one_entry_and_every_entry_names_a_key() {
    let found: Vec<String> = found_keys().into_iter().map(|f| f.name).collect();
    let docs: Vec<String> = registry::registry().into_iter().map(|d| d.key).collect();
    for d in &docs {
        assert_eq!(
            docs.iter().filter(|x| *x == d).count(),
            1,
            "{d} is documented twice"
        );
        assert!(
            found.contains(d),
            "{d} is documented but is no scenario key"
        );
    }
    for f in &found {
        assert_eq!(
            found.iter().filter(|x| *x == f).count(),
            1,
            "{f} is listed twice"
        );
        assert!(docs.contains(f), "{f} has no entry in the registry");
    }
}

#[test]
fn only_a_key_without_a_written_default_says_what_leaving_it_out_means() {
    let docs = registry::registry();
    for f in found_keys() {
        let doc = docs.iter().find(|d| d.key == f.name).unwrap();
        assert_eq!(
            doc.omitted.is_some(),
            f.default.is_none(),
            "{}: omitted text {:?}, serialised default {:?}",
            f.name,
            doc.omitted,
            f.default
        );
    }
}

#[test]
fn every_key_a_built_in_resolves_to_is_listed_with_its_mode_and_shape() {
    let listed = keys();
    for name in crate::builtins::names() {
        let scenario = crate::scenario::load_builtin(name).unwrap();
        let table: Table = scenario.resolved_toml().parse().unwrap();
        let mode = scenario.file.impedance.mode_name();
        for leaf in resolved_leaves(&table) {
            let key = listed
                .iter()
                .find(|k| k.name == leaf)
                .unwrap_or_else(|| panic!("{name}: {leaf} is not listed"));
            if leaf.starts_with("impedance.") {
                assert!(
                    key.only_for.is_empty() || key.only_for.iter().any(|m| m == mode),
                    "{name}: {leaf} is listed for {:?}, the scenario's mode is {mode}",
                    key.only_for
                );
            }
        }
        for (i, s) in scenario.file.surface.iter().enumerate() {
            let shape = Value::String(s.shape.name().into());
            let entry = table["surface"][i].as_table().unwrap();
            let mut keys = Vec::new();
            leaves("surface[I]", entry, &mut keys);
            for (leaf, _) in keys {
                let key = listed.iter().find(|k| k.name == leaf).unwrap();
                assert!(
                    key.only_for.is_empty()
                        || key
                            .only_for
                            .iter()
                            .any(|k| Some(k.as_str()) == shape.as_str()),
                    "{name}: {leaf} is listed for {:?}, not {shape}",
                    key.only_for
                );
            }
        }
    }
}

#[test]
fn modes_and_shapes_are_read_from_the_file_types() {
    let listed = keys();
    let owners = |name: &str| {
        listed
            .iter()
            .find(|k| k.name == name)
            .unwrap()
            .only_for
            .clone()
    };
    assert!(owners("impedance.mode").is_empty());
    assert_eq!(owners("impedance.stiffness"), ["fixed"]);
    for key in [
        "design_gain",
        "zeta",
        "omega_n",
        "s_floor",
        "s_source",
        "s_map",
    ] {
        assert_eq!(
            owners(&format!("impedance.{key}")),
            ["dynamic", "matched"],
            "{key}"
        );
    }
    assert_eq!(
        owners("surface[I].radius_m"),
        ["sphere", "cylinder", "capsule"]
    );
    assert_eq!(owners("surface[I].half_height_m"), ["cylinder", "capsule"]);
    assert_eq!(owners("surface[I].half_extents_m"), ["box"]);
    assert_eq!(owners("surface[I].file"), ["mesh"]);
    assert_eq!(owners("surface[I].normals"), ["mesh"]);
    assert!(owners("surface[I].stiffness_n_per_m").is_empty());
    assert!(owners("surface[I].motion.direction").is_empty());
    assert!(owners("task.start_m").is_empty());
}

#[test]
fn defaults_are_the_file_types_own() {
    let listed = keys();
    let default = |name: &str| {
        listed
            .iter()
            .find(|k| k.name == name)
            .unwrap()
            .default
            .to_string()
    };
    // Leaving out [impedance] gives fixed impedance.
    assert_eq!(
        default("impedance.mode"),
        Value::from(ImpedanceMode::Fixed.as_str()).to_string()
    );
    assert_eq!(
        default("impedance.design_gain"),
        Value::from(DEFAULT_DESIGN_GAIN).to_string()
    );
    assert_eq!(
        default("task.duration_s"),
        Value::from(TaskParams::default().duration_s).to_string()
    );
    assert_eq!(default("surface[I].radius_m"), "required");
    assert_eq!(
        default("surface[I].stiffness_n_per_m"),
        default("wall.stiffness_n_per_m")
    );
}

/// Each listed key with a default, set to that default (after switching
/// `[impedance]` to a mode the key belongs to), is accepted by `--set`:
/// the list names keys the loader knows.
#[test]
fn every_listed_key_is_accepted_by_set() {
    let base = table_of(&default_file());
    for k in keys().iter().filter(|k| !k.name.starts_with("surface[")) {
        let found = found_keys().into_iter().find(|f| f.name == k.name).unwrap();
        let Some(value) = found.default else { continue };
        let mut overrides = Vec::new();
        if let Some(mode) = k.only_for.first() {
            overrides.push(Override {
                key: "impedance.mode".into(),
                value: Value::from(mode.as_str()),
            });
        }
        overrides.push(Override {
            key: k.name.clone(),
            value,
        });
        if let Err(e) = file_with_overrides(base.clone(), &overrides) {
            panic!("{}: {e}", k.name);
        }
    }
}

#[test]
fn text_has_a_line_per_key_and_markdown_a_row_per_key() {
    let listed = keys();
    let text = text(&listed);
    assert_eq!(text.lines().count(), listed.len() + 1);
    assert!(!text.contains("(undocumented"), "{text}");
    let md = markdown(&listed);
    let rows = md.lines().filter(|l| l.starts_with("| `")).count();
    assert_eq!(rows, listed.len());
    for k in &listed {
        let row = md
            .lines()
            .find(|l| l.starts_with(&format!("| `{}` |", k.name)))
            .unwrap();
        // Six cells: no unescaped `|` inside one.
        let cells = row.replace("\\|", "").matches('|').count();
        assert_eq!(cells, 7, "{row}");
    }
}
