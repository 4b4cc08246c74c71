//! The rule for names that become folders: a scenario's `name` (which
//! decides the default run folder `runs/<name>/`), a sweep file's stem and
//! `compare`'s `<a>_vs_<b>`.
//!
//! A name is a relative path of `/`-separated components (the built-ins are
//! named `tuned/wipe_dynamic`, `surfaces/sphere`), each of ASCII letters,
//! digits, `.`, `_` and `-`, 1 to [`MAX_NAME_COMPONENT_CHARS`] characters,
//! and none `.` or `..`. So a name never leaves `runs/` (no leading `/`, no
//! `..`), never is `runs/` itself (not empty), and never holds a character
//! that a shell, a CSV cell or a Markdown table would read differently.

use crate::params::ParamError;

/// Longest component of a name (characters): a file name on every common
/// file system allows 255 bytes; 100 leaves room for the staging suffix
/// (`.NAME.tmp-HOST-PID`) and for `_vs_` joining two names.
pub const MAX_NAME_COMPONENT_CHARS: usize = 100;

/// Largest number of components of a name: the deepest built-in has 2;
/// 8 bounds the folder depth a name can make.
pub const MAX_NAME_COMPONENTS: usize = 8;

/// What [`check_name`] requires, as an error message says it.
pub const NAME_RULE: &str = "a relative path of 1 to 8 `/`-separated components, each of 1 to 100 \
     ASCII letters, digits, `.`, `_` or `-`, none `.` or `..` (built-ins are named like `tuned/wipe_dynamic`)";

/// Checks `value` against the rule of the module documentation; the error
/// names `key` and the value.
pub fn check_name(key: &str, value: &str) -> Result<(), ParamError> {
    let bad = || ParamError::new(key, format!("{value:?}"), NAME_RULE);
    let components: Vec<&str> = value.split('/').collect();
    if components.len() > MAX_NAME_COMPONENTS {
        return Err(bad());
    }
    for c in components {
        let ok = !c.is_empty()
            && c.chars().count() <= MAX_NAME_COMPONENT_CHARS
            && c != "."
            && c != ".."
            && c.chars()
                .all(|ch| ch.is_ascii_alphanumeric() || matches!(ch, '.' | '_' | '-'));
        if !ok {
            return Err(bad());
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepts_the_builtin_names_and_plain_stems() {
        for ok in [
            "wipe_dynamic",
            "tuned/wipe_dynamic",
            "surfaces/cylinder_convex",
            "a.b-c_d",
            "v1.2",
            "..a",
            &"x".repeat(MAX_NAME_COMPONENT_CHARS),
        ] {
            assert!(check_name("name", ok).is_ok(), "{ok} should pass");
        }
    }

    #[test]
    fn refuses_every_name_that_leaves_runs_or_is_runs_itself() {
        for bad in [
            "",
            "/",
            "/etc/x",
            "../../../x",
            "a/../b",
            "a/./b",
            ".",
            "..",
            "a//b",
            "a/",
            "with space",
            "semi;colon",
            "pipe|name",
            "new\nline",
            "<!--<script>",
            "ünïcode",
            "C:\\x",
            &"x".repeat(MAX_NAME_COMPONENT_CHARS + 1),
            &["a"; MAX_NAME_COMPONENTS + 1].join("/"),
        ] {
            let e = check_name("name", bad).expect_err(bad);
            assert_eq!(e.key, "name");
        }
    }
}
