//! The rules that decide the build-time provenance, shared by `build.rs`
//! (which includes this file with `#[path]`) and the library (where it is
//! unit-tested). Pure functions: no git, no environment.

use std::path::Path;

/// Whether the git work tree found from the crate's manifest directory is
/// the crate's own: `toplevel` (what `git rev-parse --show-toplevel` prints
/// there) must be `manifest_dir` itself. A crate unpacked inside another
/// repository (a source tarball in someone's checkout, a home directory kept
/// in git) finds that repository's top instead, and must not record its
/// commit.
pub fn is_own_work_tree(manifest_dir: &Path, toplevel: &Path) -> bool {
    let canonical = |p: &Path| p.canonicalize().unwrap_or_else(|_| p.to_path_buf());
    canonical(manifest_dir) == canonical(toplevel)
}

/// Whether `hash` looks like a full git object name (40 or 64 hex digits).
pub fn is_commit_hash(hash: &str) -> bool {
    matches!(hash.len(), 40 | 64) && hash.bytes().all(|b| b.is_ascii_hexdigit())
}

/// The commit recorded by `cargo package` in `.cargo_vcs_info.json`
/// (`"sha1": "<hash>"`) and whether the packaged tree was dirty, for a
/// build from a published crate; `None` if the text has no valid hash.
pub fn vcs_info_commit(json: &str) -> Option<(String, bool)> {
    let after = &json[json.find("\"sha1\"")? + "\"sha1\"".len()..];
    let start = after.find('"')? + 1;
    let len = after[start..].find('"')?;
    let hash = &after[start..start + len];
    let dirty = json
        .split_once("\"dirty\"")
        .is_some_and(|(_, rest)| rest.trim_start_matches([' ', ':']).starts_with("true"));
    is_commit_hash(hash).then(|| (hash.to_string(), dirty))
}

/// The `git_commit` label of a build: the hash, `<hash>-dirty` when the
/// tree had uncommitted changes, or `unknown`.
pub fn commit_label(commit: Option<(&str, bool)>) -> String {
    match commit {
        Some((hash, false)) => hash.to_string(),
        Some((hash, true)) => format!("{hash}-dirty"),
        None => "unknown".to_string(),
    }
}
