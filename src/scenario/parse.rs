//! Scenario TOML text to a [`ScenarioFile`]: serde's errors as one line
//! naming the key and its line, and every array checked for its length at
//! every depth (serde reads the first N elements of a longer array and
//! drops the rest).

use super::{ScenarioFile, file};

/// Parses scenario TOML; an error is (`KEY (line N)` or `(file)`, the
/// offending text, the message). Arrays must have exactly the length the
/// file's field has: serde reads the first N elements of a longer array and
/// drops the rest, so that is checked against the parsed file.
pub(crate) fn parse(text: &str) -> Result<ScenarioFile, (String, String, String)> {
    let file: ScenarioFile = toml::from_str(text).map_err(|e: toml::de::Error| {
        let start = e.span().map(|s| s.start.min(text.len()));
        let line = start.map(|s| text[..s].matches('\n').count() + 1);
        let key = match line {
            Some(l) => match key_on_line(text, l) {
                Some(k) => format!("{k} (line {l})"),
                None => {
                    // An error inside the tagged `[impedance]` names no key.
                    if let Some(named) = file::impedance_key_error(text) {
                        return named;
                    }
                    format!("(line {l})")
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
        (key, snippet, e.message().replace('\n', " "))
    })?;
    let given: toml::Value = toml::from_str(text).map_err(|e: toml::de::Error| {
        (
            "(file)".into(),
            String::new(),
            e.message().replace('\n', " "),
        )
    })?;
    let parsed = toml::Value::try_from(&file)
        .map_err(|e| ("(file)".into(), String::new(), e.to_string()))?;
    check_lengths("", &given, &parsed)?;
    Ok(file)
}

/// The dotted key written on line `line` (1-based) of `text`: the last
/// `[table]` header above it and the name before its `=`.
fn key_on_line(text: &str, line: usize) -> Option<String> {
    let lines: Vec<&str> = text.lines().collect();
    let here = lines.get(line.checked_sub(1)?)?.trim();
    let table = lines[..line - 1]
        .iter()
        .rev()
        .map(|l| l.trim())
        .find(|l| l.starts_with('[') && !l.starts_with("[["))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim().to_string());
    let name = here.split_once('=')?.0.trim();
    if name.is_empty() || name.starts_with('#') || name.starts_with('[') {
        return None;
    }
    Some(match table {
        Some(t) if !t.is_empty() => format!("{t}.{name}"),
        _ => name.to_string(),
    })
}

/// Every array `given` holds, at every depth, has the length of the same
/// key in `parsed`; the error is (`KEY` or `KEY[I]...`, the array given, the message).
pub(super) fn check_lengths(
    key: &str,
    given: &toml::Value,
    parsed: &toml::Value,
) -> Result<(), (String, String, String)> {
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
            Err((
                key.to_string(),
                shown,
                format!(
                    "invalid length {}, expected an array of length {}",
                    g.len(),
                    p.len()
                ),
            ))
        }
        _ => Ok(()),
    }
}
