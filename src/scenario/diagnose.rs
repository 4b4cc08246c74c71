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
        // An error in a `[[surface]]` entry's flattened shape is located on
        // the entry as a whole: its key is found by trying the entry alone.
        if let Some((key, value, message)) = file::shape_key_error(text) {
            let at = (1..=text.lines().count())
                .find(|&l| key_on_line(text, l).as_deref() == Some(key.as_str()));
            let key = match at {
                Some(l) => format!("{key} (line {l})"),
                None => key,
            };
            return (key, value, message);
        }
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
