//! The layers of docs/architecture.md hold in the code: every `crate::`
//! path in a library module's code (doc comments, comments and
//! `#[cfg(test)]` modules aside) names a module on its own layer's line or
//! on a line above it, and every top-level module of `src/` is on exactly
//! one line.

use std::collections::BTreeMap;
use std::path::Path;

use crate::support;

/// The layers of docs/architecture.md's first code block: module name ->
/// its line's index (0 at the top).
fn layers() -> BTreeMap<String, usize> {
    let doc = std::fs::read_to_string(support::repo().join("docs/architecture.md")).unwrap();
    let block = doc
        .split("```")
        .nth(1)
        .expect("docs/architecture.md has a code block of layers");
    let mut layers = BTreeMap::new();
    for (rank, line) in block.lines().filter(|l| !l.trim().is_empty()).enumerate() {
        // The modules, then two or more spaces, then the layer's job.
        let modules = line.split("  ").next().unwrap();
        for module in modules.split(',').map(str::trim) {
            let previous = layers.insert(module.to_string(), rank);
            assert!(previous.is_none(), "{module} is on two lines");
        }
    }
    layers
}

/// The code of a source file: before its first `#[cfg(test)]`, without
/// comment lines.
fn code(text: &str) -> String {
    text.split("#[cfg(test)]")
        .next()
        .unwrap()
        .lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The top-level modules `crate::` paths in `code` name (`crate::a::b`
/// and `crate::{a, b::{c, d}, e}`: the group's items at its top level).
fn imported(code: &str) -> Vec<String> {
    let mut names = Vec::new();
    for (i, _) in code.match_indices("crate::") {
        let rest = &code[i + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let (mut depth, mut item_start) = (0usize, true);
            for (k, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => item_start = true,
                    c if item_start && !c.is_whitespace() => {
                        names.push(head(&group[k..]));
                        item_start = false;
                    }
                    _ => {}
                }
            }
        } else {
            names.push(head(rest));
        }
    }
    names.retain(|n| !n.is_empty());
    names
}

fn head(path: &str) -> String {
    path.chars()
        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
        .collect()
}

/// Every `.rs` file under `dir`.
fn sources(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn every_import_points_down_the_layers() {
    let layers = layers();
    let src = support::repo().join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    let mut upward = Vec::new();
    let mut checked = 0;
    for file in files {
        let relative = file.strip_prefix(&src).unwrap();
        let top = relative.components().next().unwrap().as_os_str();
        let module = top.to_string_lossy().trim_end_matches(".rs").to_string();
        // The binary and the crate root are above every layer.
        if ["main", "cli", "lib"].contains(&module.as_str()) {
            continue;
        }
        let Some(&rank) = layers.get(&module) else {
            panic!(
                "src/{} is in no layer of docs/architecture.md",
                relative.display()
            );
        };
        for name in imported(&code(&std::fs::read_to_string(&file).unwrap())) {
            checked += 1;
            // `crate::PROVENANCE` and other re-exports of the root.
            let Some(&to) = layers.get(&name) else {
                continue;
            };
            if to > rank {
                upward.push(format!("src/{} imports {name}", relative.display()));
            }
        }
    }
    assert!(checked > 100, "only {checked} crate:: paths found");
    assert!(upward.is_empty(), "imports up the layers: {upward:#?}");
}

#[test]
fn every_module_of_the_crate_is_in_a_layer() {
    let layers = layers();
    let lib = std::fs::read_to_string(support::repo().join("src/lib.rs")).unwrap();
    let modules: Vec<&str> = lib
        .lines()
        .filter_map(|l| l.strip_prefix("pub mod "))
        .map(|m| m.trim_end_matches(';'))
        .collect();
    assert!(modules.len() > 20, "{modules:?}");
    for m in &modules {
        assert!(layers.contains_key(*m), "{m} is in no layer");
    }
    for m in layers.keys() {
        assert!(
            modules.contains(&m.as_str()),
            "{m} is a layer but no module"
        );
    }
}

#[test]
fn an_upward_import_is_found() {
    // The check itself: a physics file naming the study layer is caught.
    let layers = layers();
    let names = imported(&code(
        "//! see crate::report\nuse crate::{math::{Mat3, Vec3}, study::run};\nfn f() { crate::sim::x(); }",
    ));
    assert_eq!(names, ["math", "study", "sim"]);
    assert!(layers["study"] > layers["physics"]);
}
