//! Build script: fixes the build's provenance (git commit and dirty flag)
//! and lists the shipped scenarios and sweeps to embed.
//!
//! - `$OUT_DIR/provenance.rs` and the `DYNIMP_GIT_COMMIT` environment
//!   variable (see `src/provenance.rs`). git is asked only when the manifest
//!   directory is itself the top of a git work tree, so a crate unpacked
//!   inside another repository never records that repository's commit; a
//!   packaged crate falls back to its `.cargo_vcs_info.json`; else "unknown".
//! - `$OUT_DIR/builtin_scenarios.rs`: one `(name, include_str!(..))` per
//!   `scenarios/**/*.toml`, the name being the path under `scenarios/`
//!   without `.toml`. Generated here rather than with a crate such as
//!   `include_dir` so that no dependency is added and a new file in any
//!   subfolder is picked up (`rerun-if-changed` on the folder scans it).
//! - `$OUT_DIR/builtin_bases.rs`: the same for the bases the scenarios
//!   extend, `scenarios/base/*.toml` (left out of the list above), named
//!   by their path under `scenarios/base/`.
//! - `$OUT_DIR/builtin_sweeps.rs`: the same for the shipped sweep files,
//!   `sweeps/**/*.toml`.
//! - `$OUT_DIR/builtin_meshes.rs`: one `(path, include_bytes!(..))` per
//!   `assets/meshes/*`, the path relative to the crate root, for the
//!   built-in scenarios' mesh surfaces.

use std::path::{Path, PathBuf};
use std::process::Command;

#[path = "src/provenance/rule.rs"]
mod rule;

fn main() {
    let manifest_dir = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo"));
    let out_dir = PathBuf::from(std::env::var("OUT_DIR").expect("set by cargo"));
    println!("cargo:rerun-if-changed=build.rs");
    provenance(&manifest_dir, &out_dir);
    builtin_tomls(
        &manifest_dir,
        &out_dir,
        "scenarios",
        "builtin_scenarios.rs",
        true,
    );
    builtin_tomls(
        &manifest_dir,
        &out_dir,
        "scenarios/base",
        "builtin_bases.rs",
        false,
    );
    builtin_tomls(
        &manifest_dir,
        &out_dir,
        "sweeps",
        "builtin_sweeps.rs",
        false,
    );
    builtin_meshes(&manifest_dir, &out_dir);
}

/// `git -C dir ARGS` with no inherited repository override; its trimmed
/// stdout when it succeeds.
fn git(dir: &Path, args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        .arg("-C")
        .arg(dir)
        .args(args)
        .env_remove("GIT_DIR")
        .env_remove("GIT_WORK_TREE")
        .env_remove("GIT_INDEX_FILE")
        .env_remove("GIT_COMMON_DIR")
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// Watches a file for the build script's rerun, if it exists (cargo reruns
/// on every build for a path that does not).
fn watch(path: &Path) {
    if path.exists() {
        println!("cargo:rerun-if-changed={}", path.display());
    }
}

fn provenance(manifest_dir: &Path, out_dir: &Path) {
    let own_tree = git(manifest_dir, &["rev-parse", "--show-toplevel"])
        .is_some_and(|top| rule::is_own_work_tree(manifest_dir, Path::new(&top)));
    let commit = if own_tree {
        // HEAD, the branch it points to, packed refs and the index (commits,
        // checkouts, staging), and the sources for the dirty flag.
        let git_path = |p: &str| git(manifest_dir, &["rev-parse", "--git-path", p]);
        let mut watched = vec!["HEAD".to_string(), "packed-refs".into(), "index".into()];
        if let Some(r) = git(manifest_dir, &["rev-parse", "--symbolic-full-name", "HEAD"])
            && r.starts_with("refs/")
        {
            watched.push(r);
        }
        for p in watched.iter().filter_map(|p| git_path(p)) {
            watch(&manifest_dir.join(p));
        }
        for p in [
            "src",
            "scenarios",
            "sweeps",
            "assets",
            "Cargo.toml",
            "Cargo.lock",
        ] {
            watch(&manifest_dir.join(p));
        }
        git(manifest_dir, &["rev-parse", "HEAD"])
            .filter(|h| rule::is_commit_hash(h))
            .map(|h| {
                let dirty =
                    git(manifest_dir, &["status", "--porcelain"]).is_none_or(|s| !s.is_empty());
                (h, dirty)
            })
    } else {
        let info = manifest_dir.join(".cargo_vcs_info.json");
        watch(&info);
        std::fs::read_to_string(&info)
            .ok()
            .and_then(|t| rule::vcs_info_commit(&t))
    };
    let label = rule::commit_label(commit.as_ref().map(|(h, d)| (h.as_str(), *d)));
    println!("cargo:rustc-env=DYNIMP_GIT_COMMIT={label}");
    let (hash, dirty) = match &commit {
        Some((h, d)) => (format!("Some({h:?})"), format!("Some({d})")),
        None => ("None".to_string(), "None".to_string()),
    };
    let code = format!(
        "/// The full git commit hash of the build, if known.\n\
         const GIT_HASH: Option<&str> = {hash};\n\
         /// Whether the build's tree was dirty, if known.\n\
         const GIT_DIRTY: Option<bool> = {dirty};\n"
    );
    std::fs::write(out_dir.join("provenance.rs"), code).expect("write provenance.rs");
}

/// Every `*.toml` under `dir`, recursively, as (name, absolute path).
fn toml_files(root: &Path, dir: &Path, found: &mut Vec<(String, PathBuf)>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            toml_files(root, &path, found);
        } else if path.extension().is_some_and(|e| e == "toml") {
            let rel = path
                .strip_prefix(root)
                .expect("under root")
                .with_extension("");
            let name = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect::<Vec<_>>()
                .join("/");
            found.push((name, path));
        }
    }
}

/// Writes `out_dir/out_name`: one `(name, include_str!(..))` per
/// `folder/**/*.toml` of the crate, sorted by name.
fn builtin_tomls(
    manifest_dir: &Path,
    out_dir: &Path,
    folder: &str,
    out_name: &str,
    skip_bases: bool,
) {
    let root = manifest_dir.join(folder);
    watch(&root);
    let mut found = Vec::new();
    toml_files(&root, &root, &mut found);
    // The bases (`scenarios/base/`) are listed apart: they are extended,
    // never run.
    found.retain(|(name, _)| !(skip_bases && name.starts_with("base/")));
    found.sort();
    let mut code = String::from("&[\n");
    for (name, path) in &found {
        let path = path.to_str().expect("built-in paths are UTF-8");
        code.push_str(&format!("    ({name:?}, include_str!({path:?})),\n"));
    }
    code.push_str("]\n");
    std::fs::write(out_dir.join(out_name), code).expect("write the list of built-ins");
}

fn builtin_meshes(manifest_dir: &Path, out_dir: &Path) {
    let root = manifest_dir.join("assets/meshes");
    watch(&root);
    let mut found: Vec<PathBuf> = std::fs::read_dir(&root)
        .map(|entries| {
            entries
                .flatten()
                .map(|e| e.path())
                .filter(|p| p.is_file())
                .collect()
        })
        .unwrap_or_default();
    found.sort();
    let mut code = String::from("&[\n");
    for path in &found {
        let name = path.file_name().expect("a file").to_string_lossy();
        let path = path.to_str().expect("mesh paths are UTF-8");
        code.push_str(&format!(
            "    ({:?}, include_bytes!({path:?})),\n",
            format!("assets/meshes/{name}")
        ));
    }
    code.push_str("]\n");
    std::fs::write(out_dir.join("builtin_meshes.rs"), code).expect("write builtin_meshes.rs");
}
