//! Build-time provenance: the git commit the binary was built from and
//! whether the tree was dirty, fixed by `build.rs` when the crate is
//! compiled (never looked up at run time, so a run from inside some other
//! repository records this build's commit, not that repository's).
//!
//! The commit is known only when the crate's manifest directory is itself
//! the top of a git work tree (see [`rule::is_own_work_tree`]), or, for a
//! crate packaged by `cargo package`, from its `.cargo_vcs_info.json`;
//! otherwise it is `unknown`.

pub mod rule;

/// What the build knows of its own source.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BuildProvenance {
    /// The crate version (`CARGO_PKG_VERSION`).
    pub version: &'static str,
    /// The full git commit hash, if known.
    pub git_hash: Option<&'static str>,
    /// Whether the work tree had uncommitted changes, if known.
    pub git_dirty: Option<bool>,
    /// The label written as `git_commit` in summaries and reports: the
    /// hash, `<hash>-dirty`, or `unknown`.
    pub git_commit: &'static str,
}

include!(concat!(env!("OUT_DIR"), "/provenance.rs"));

/// This build's provenance.
pub const PROVENANCE: BuildProvenance = BuildProvenance {
    version: env!("CARGO_PKG_VERSION"),
    git_hash: GIT_HASH,
    git_dirty: GIT_DIRTY,
    git_commit: env!("DYNIMP_GIT_COMMIT"),
};

/// The `--version` text: `0.1.0 (git <hash>[-dirty])` or `0.1.0 (git unknown)`.
pub const VERSION: &str = concat!(
    env!("CARGO_PKG_VERSION"),
    " (git ",
    env!("DYNIMP_GIT_COMMIT"),
    ")"
);

#[cfg(test)]
mod tests {
    use super::rule::*;
    use super::*;
    use std::path::Path;

    #[test]
    fn a_parent_repository_is_not_the_crates_own() {
        let dir = tempfile::tempdir().unwrap();
        let crate_dir = dir.path().join("vendor").join("dynimp-0.1.0");
        std::fs::create_dir_all(&crate_dir).unwrap();
        assert!(!is_own_work_tree(&crate_dir, dir.path()));
        assert!(is_own_work_tree(&crate_dir, &crate_dir));
        // The same folder spelled differently is still the same.
        assert!(is_own_work_tree(
            &crate_dir,
            &crate_dir.join("..").join("dynimp-0.1.0")
        ));
    }

    #[test]
    fn labels_say_dirty_and_unknown() {
        let h = "0123456789abcdef0123456789abcdef01234567";
        assert_eq!(commit_label(Some((h, false))), h);
        assert_eq!(commit_label(Some((h, true))), format!("{h}-dirty"));
        assert_eq!(commit_label(None), "unknown");
        assert!(is_commit_hash(h));
        assert!(!is_commit_hash("HEAD"));
    }

    #[test]
    fn cargo_vcs_info_gives_the_packaged_commit() {
        let h = "0123456789abcdef0123456789abcdef01234567";
        let clean =
            format!("{{\n  \"git\": {{\n    \"sha1\": \"{h}\"\n  }},\n  \"path_in_vcs\": \"\"\n}}");
        assert_eq!(vcs_info_commit(&clean), Some((h.to_string(), false)));
        let dirty = format!("{{\"git\": {{\"sha1\": \"{h}\", \"dirty\": true}}}}");
        assert_eq!(vcs_info_commit(&dirty), Some((h.to_string(), true)));
        assert_eq!(vcs_info_commit("{\"git\": {\"sha1\": \"nope\"}}"), None);
    }

    #[test]
    fn the_build_constants_agree() {
        let p = PROVENANCE;
        match p.git_hash {
            Some(h) => {
                assert!(is_commit_hash(h));
                assert!(p.git_commit.starts_with(h));
                assert_eq!(p.git_commit.ends_with("-dirty"), p.git_dirty == Some(true));
            }
            None => assert_eq!(p.git_commit, "unknown"),
        }
        assert!(VERSION.contains(p.git_commit));
        assert!(Path::new(env!("CARGO_MANIFEST_DIR")).is_dir());
    }
}
