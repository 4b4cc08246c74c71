//! Scenario TOML text to a [`ScenarioFile`]: serde's errors as one line
//! naming the key and its line, and every array checked for its length at
//! every depth (serde reads the first N elements of a longer array and
//! drops the rest).

use serde::Deserialize;

use super::file::{MeshSource, ScenarioFile, SurfaceFile};
use crate::control::hybrid::moment_params::moved_message;
use crate::control::impedance::ImpedanceParams;
use crate::physics::MeshNormals;
use crate::shape::Shape;

/// A key of scenario TOML that does not parse: what its error line names.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct KeyError {
    /// The dotted key (`KEY (line N)` where the line is known), or `(file)`.
    pub key: String,
    /// The offending text as written (clipped).
    pub value: String,
    /// What is wrong with it.
    pub message: String,
}

/// Parses scenario TOML; an error names the key (`KEY (line N)` or
/// `(file)`), the offending text and the message. Arrays must have exactly the length the
/// file's field has: serde reads the first N elements of a longer array and
/// drops the rest, so that is checked against the parsed file.
pub(super) fn parse(text: &str) -> Result<ScenarioFile, KeyError> {
    let file: ScenarioFile = toml::from_str(text).map_err(|e: toml::de::Error| {
        // An error in a `[[surface]]` entry's flattened shape is located on
        // the entry as a whole: its key is found by trying the entry alone.
        if let Some(mut named) = shape_key_error(text) {
            let at = (1..=text.lines().count())
                .find(|&l| key_on_line(text, l).as_deref() == Some(named.key.as_str()));
            if let Some(l) = at {
                named.key = format!("{} (line {l})", named.key);
            }
            return named;
        }
        let start = e.span().map(|s| s.start.min(text.len()));
        let line = start.map(|s| text[..s].matches('\n').count() + 1);
        let key = match line {
            Some(l) => match key_on_line(text, l) {
                Some(k) => format!("{k} (line {l})"),
                None => {
                    // An error inside the tagged `[impedance]` names no key.
                    if let Some(named) = impedance_key_error(text) {
                        return named;
                    }
                    // An unknown key inside another tagged table (the moment
                    // admittance) is located on the table's header.
                    match unknown_under_header(text, l, e.message()) {
                        Some(k) => format!("{k} (line {l})"),
                        None => format!("(line {l})"),
                    }
                }
            },
            None => "(file)".to_string(),
        };
        // The offending text from the error's start to the end of its line
        // (a span may cover one character only), at most 60 characters.
        let snippet: String = start
            .and_then(|s| text[s..].lines().next().map(|l| l.trim().to_string()))
            .unwrap_or_default()
            .chars()
            .take(60)
            .collect();
        KeyError {
            key,
            value: snippet,
            message: moved_message(e.message()).unwrap_or_else(|| e.message().replace('\n', " ")),
        }
    })?;
    let whole = |message: String| KeyError {
        key: "(file)".into(),
        value: String::new(),
        message,
    };
    let given: toml::Value =
        toml::from_str(text).map_err(|e: toml::de::Error| whole(e.message().replace('\n', " ")))?;
    let parsed = toml::Value::try_from(&file).map_err(|e| whole(e.to_string()))?;
    check_lengths("", &given, &parsed)?;
    Ok(file)
}

/// `TABLE.FIELD` when line `line` of `text` is the header `[TABLE]` and
/// serde's `message` refuses `FIELD` as unknown.
fn unknown_under_header(text: &str, line: usize, message: &str) -> Option<String> {
    let header = text.lines().nth(line.checked_sub(1)?)?;
    let header = header.split('#').next()?.trim();
    let table = header.strip_prefix('[')?.strip_suffix(']')?.trim();
    if table.starts_with('[') {
        return None;
    }
    let field = message.strip_prefix("unknown field `")?.split('`').next()?;
    Some(format!("{table}.{field}"))
}

/// The dotted key written on line `line` (1-based) of `text`: the last
/// table header above it and the name before its `=`. Inside an array of
/// tables the entry is named by its index from 0, as `--set` names it:
/// `surface[1].radius_m` under the second `[[surface]]`, and
/// `surface[1].motion.amplitude_m` under a `[surface.motion]` that follows it.
pub(super) fn key_on_line(text: &str, line: usize) -> Option<String> {
    let lines: Vec<&str> = text.lines().collect();
    let here = lines.get(line.checked_sub(1)?)?.trim();
    // Each header line above: (its index, the name, whether `[[...]]`).
    let header = |l: &str| -> Option<(String, bool)> {
        let l = l.split('#').next()?.trim();
        let array = l.starts_with("[[") && l.ends_with("]]");
        (l.starts_with('[') && l.ends_with(']')).then(|| {
            let name = l.trim_matches(|c| c == '[' || c == ']').trim().to_string();
            (name, array)
        })
    };
    let headers: Vec<(usize, String, bool)> = lines[..line - 1]
        .iter()
        .enumerate()
        .filter_map(|(i, l)| header(l).map(|(n, a)| (i, n, a)))
        .collect();
    // The entry index of the array of tables `name` as of header `upto`.
    let entry = |name: &str, upto: usize| {
        headers
            .iter()
            .filter(|(i, n, a)| *a && n == name && *i <= upto)
            .count()
            .checked_sub(1)
    };
    let table = headers.last().map(|(i, name, array)| {
        let (head, rest) = name.split_once('.').unwrap_or((name, ""));
        match entry(head, *i) {
            Some(k) if *array || !rest.is_empty() => {
                let tail = if rest.is_empty() {
                    String::new()
                } else {
                    format!(".{rest}")
                };
                format!("{head}[{k}]{tail}")
            }
            _ => name.clone(),
        }
    });
    let name = here.split_once('=')?.0.trim();
    if name.is_empty() || name.starts_with('#') || name.starts_with('[') {
        return None;
    }
    Some(match table {
        Some(t) if !t.is_empty() => format!("{t}.{name}"),
        _ => name.to_string(),
    })
}

/// The line (1-based) of `text` that writes dotted `key`, if one does.
pub(super) fn line_of(text: &str, key: &str) -> Option<usize> {
    // Only the lines that write the key's last part are looked at whole.
    let last = key.rsplit('.').next().unwrap_or(key);
    text.lines()
        .enumerate()
        .filter(|(_, l)| {
            l.split_once('=')
                .is_some_and(|(name, _)| name.trim() == last)
        })
        .map(|(i, _)| i + 1)
        .find(|&l| key_on_line(text, l).as_deref() == Some(key))
}

/// Every array `given` holds, at every depth, has the length of the same
/// key in `parsed`; the error names `KEY` or `KEY[I]...` and the array given.
pub(super) fn check_lengths(
    key: &str,
    given: &toml::Value,
    parsed: &toml::Value,
) -> Result<(), KeyError> {
    match (given, parsed) {
        (toml::Value::Table(g), toml::Value::Table(p)) => {
            for (k, gv) in g {
                if let Some(pv) = p.get(k) {
                    let dotted = if key.is_empty() {
                        k.clone()
                    } else {
                        format!("{key}.{k}")
                    };
                    check_lengths(&dotted, gv, pv)?;
                }
            }
            Ok(())
        }
        // Arrays of tables (`[[surface]]`) and of arrays (`task.path_m`):
        // each element as `key[i]`, at every depth.
        (toml::Value::Array(g), toml::Value::Array(p)) if g.len() == p.len() => {
            for (i, (gv, pv)) in g.iter().zip(p).enumerate() {
                check_lengths(&format!("{key}[{i}]"), gv, pv)?;
            }
            Ok(())
        }
        (toml::Value::Array(g), toml::Value::Array(p)) if g.len() != p.len() => {
            let shown: String = given.to_string().chars().take(60).collect();
            Err(KeyError {
                key: key.to_string(),
                value: shown,
                message: format!(
                    "invalid length {}, expected an array of length {}",
                    g.len(),
                    p.len()
                ),
            })
        }
        _ => Ok(()),
    }
}

/// The key of `[impedance]` that does not deserialize (its dotted key),
/// if one does not: serde reads the tagged
/// [`ImpedanceParams`] from a buffer, so the TOML parser's own error names
/// only the table. Each key is tried alone beside `mode` (`mode` itself
/// first), so the one named is the one that is wrong. None when the TOML
/// does not parse or `[impedance]` deserializes.
fn impedance_key_error(text: &str) -> Option<KeyError> {
    let doc: toml::Table = toml::from_str(text).ok()?;
    let table = doc.get("impedance")?.as_table()?;
    if ImpedanceParams::deserialize(toml::Value::Table(table.clone())).is_ok() {
        return None;
    }
    let alone = |key: &str| {
        let mut t = toml::Table::new();
        if let Some(mode) = table.get("mode") {
            t.insert("mode".into(), mode.clone());
        }
        if let Some(v) = table.get(key) {
            t.insert(key.into(), v.clone());
        }
        ImpedanceParams::deserialize(toml::Value::Table(t)).err()
    };
    let keys =
        std::iter::once("mode").chain(table.keys().map(String::as_str).filter(|k| *k != "mode"));
    for key in keys {
        if let Some(e) = alone(key) {
            let value = table
                .get(key)
                .map_or_else(|| "(missing)".to_string(), |v| v.to_string());
            return Some(KeyError {
                key: format!("impedance.{key}"),
                value: crate::params::clip_value(&value),
                message: crate::params::clip_text(
                    &e.message().replace('\n', " "),
                    MAX_MESSAGE_CHARS,
                ),
            });
        }
    }
    None
}

/// The `[[surface]]` key that does not deserialize (`surface[I].KEY`), if
/// one does not: serde reads an entry's flattened
/// [`Shape`] from a buffer, so the TOML parser's own error names only the
/// entry. The key named is `shape` when it names no shape, else the key
/// serde reports unknown (a key of another shape: omitted for this one) or
/// missing, else the one whose removal leaves the entry short of that key
/// alone (a bad value). None when the TOML does not parse or every entry
/// deserializes.
fn shape_key_error(text: &str) -> Option<KeyError> {
    let doc: toml::Table = toml::from_str(text).ok()?;
    let entries = doc.get("surface")?.as_array()?;
    let read = |t: toml::Table| SurfaceFile::deserialize(toml::Value::Table(t));
    let every = Shape::every(MeshSource {
        file: String::new(),
        normals: Some(MeshNormals::default()),
    });
    // The keys some shape takes (to say a key belongs to another shape).
    let shape_keys: Vec<String> = every
        .iter()
        .filter_map(|s| toml::Table::try_from(s).ok())
        .flat_map(|t| t.keys().cloned().collect::<Vec<_>>())
        .collect();
    for (i, entry) in entries.iter().enumerate() {
        let table = entry.as_table()?;
        let Err(error) = read(table.clone()) else {
            continue;
        };
        let named = |key: &str, value: String, message: String| {
            Some(KeyError {
                key: format!("surface[{i}].{key}"),
                value: crate::params::clip_value(&value),
                message: crate::params::clip_text(&message.replace('\n', " "), MAX_MESSAGE_CHARS),
            })
        };
        let given = table.get("shape");
        let shape = given.and_then(|v| v.as_str()).unwrap_or_default();
        if !every.iter().any(|s| s.name() == shape) {
            let value = given.map_or_else(|| "(missing)".into(), |v| v.to_string());
            return named("shape", value, error.message().to_string());
        }
        // serde names an unknown key and a missing one itself.
        let quoted = |prefix: &str| {
            let rest = error.message().strip_prefix(prefix)?;
            Some(rest.split('`').next()?.to_string())
        };
        if let Some(key) = quoted("unknown field `") {
            let value = table.get(&key).map_or_else(String::new, |v| v.to_string());
            let message = if shape_keys.contains(&key) {
                format!("it must be omitted for shape {shape}")
            } else {
                error.message().to_string()
            };
            return named(&key, value, message);
        }
        if let Some(key) = quoted("missing field `") {
            return named(
                &key,
                "(missing)".into(),
                format!("it must be given for shape {shape}"),
            );
        }
        // A bad value: the key of the shape whose removal leaves the entry
        // short of that key alone (the entry's own keys are located by the
        // parser).
        let alone = |k: &String| {
            let mut t = table.clone();
            t.remove(k);
            shape_keys.contains(k)
                && read(t).is_err_and(|e| e.message() == format!("missing field `{k}`"))
        };
        if let Some((key, value)) = table.iter().find(|(k, _)| alone(k)) {
            return named(key, value.to_string(), error.message().to_string());
        }
    }
    None
}

/// Most characters of a serde message kept in an error line: serde quotes
/// the offending value in it, which may be megabytes long.
const MAX_MESSAGE_CHARS: usize = 4 * crate::params::MAX_VALUE_CHARS;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_key_inside_an_array_of_tables_is_named_by_its_entry() {
        let text = "name = \"x\"\n[task]\nforce_n = 1\n[[surface]]\nshape = \"plane\"\n\
                    [[surface]] # the ball\nshape = \"cone\"\n[surface.motion]\namplitude_m = 1\n\
                    [wall]\nstiffness_n_per_m = 1\n";
        let at = |l| key_on_line(text, l);
        assert_eq!(at(1).as_deref(), Some("name"));
        assert_eq!(at(3).as_deref(), Some("task.force_n"));
        assert_eq!(at(5).as_deref(), Some("surface[0].shape"));
        assert_eq!(at(7).as_deref(), Some("surface[1].shape"));
        assert_eq!(at(9).as_deref(), Some("surface[1].motion.amplitude_m"));
        assert_eq!(at(11).as_deref(), Some("wall.stiffness_n_per_m"));
    }
}
