//! Output folders: which folder a command may replace, and how it is
//! replaced without ever leaving half of it behind.
//!
//! Every folder dynimp writes holds the marker [`OUTPUT_MARKER`], whose
//! first line names the command that wrote it ([`OutputKind`]). A command
//! replaces only a missing folder, an empty one, or one that the same
//! command wrote: a run never replaces a sweep or a reproduction.
//!
//! A folder `D` is filled in a staging sibling `.D.tmp-HOST-PID`, which
//! holds the staging marker [`STAGING_MARKER`] from its creation; the old
//! `D` is moved aside to `.D.old-HOST-PID` (marked the same way first), the
//! staging folder is renamed onto `D`, and the old one is removed. A later
//! write of the same `D` removes such siblings left by dead processes of
//! this host: only those named for `D` that carry the staging marker, so a
//! user's `.photos.old-HOST-123` is never touched.

use std::fs;
use std::path::{Path, PathBuf};

/// Name of the marker file in every folder dynimp writes: only a folder
/// holding it (or an empty one) is ever replaced, and only by the command
/// its first line names.
pub const OUTPUT_MARKER: &str = ".dynimp-output";

/// Name of the marker file in a staging folder (and in an old output moved
/// aside): only a folder holding it is ever removed as a stale leftover. It
/// is removed from the output once the output is in place.
pub const STAGING_MARKER: &str = ".dynimp-staging";

/// The command that wrote an output folder, as its marker records it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutputKind {
    /// `dynimp run` (also each run folder of a sweep, `DIR/runs/<id>/`).
    Run,
    /// `dynimp compare`.
    Compare,
    /// `dynimp reproduce`.
    Reproduce,
    /// `dynimp sweep` (the sweep folder and its `maps/`).
    Sweep,
}

impl OutputKind {
    /// Every kind.
    pub const ALL: [OutputKind; 4] = [Self::Run, Self::Compare, Self::Reproduce, Self::Sweep];

    /// The command's name (`run`, `compare`, `reproduce`, `sweep`).
    pub fn command(self) -> &'static str {
        match self {
            Self::Run => "run",
            Self::Compare => "compare",
            Self::Reproduce => "reproduce",
            Self::Sweep => "sweep",
        }
    }

    /// The marker's text for this kind.
    pub fn marker_text(self) -> String {
        format!(
            "written by dynimp {}; only `dynimp {}` replaces this folder\n",
            self.command(),
            self.command()
        )
    }

    /// The kind a marker's text names. A marker of an older dynimp (which
    /// named no command, or only `sweep`) is read from the folder's
    /// contents: `report.md` is a reproduction, `compare.md` a comparison,
    /// `results.csv` or `runs/` a sweep, anything else a run.
    fn of_marker(text: &str, dir: &Path) -> Self {
        let named = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("written by dynimp "))
            .map(|rest| rest.split([';', ' ']).next().unwrap_or(""));
        if let Some(kind) = named.and_then(|c| Self::ALL.into_iter().find(|k| k.command() == c)) {
            return kind;
        }
        if dir.join("report.md").exists() {
            Self::Reproduce
        } else if dir.join("compare.md").exists() {
            Self::Compare
        } else if dir.join("results.csv").exists() || dir.join("runs").is_dir() {
            Self::Sweep
        } else {
            Self::Run
        }
    }
}

/// The command that wrote `dir`, if `dir` holds an [`OUTPUT_MARKER`].
pub fn written_by(dir: &Path) -> Option<OutputKind> {
    let text = fs::read_to_string(dir.join(OUTPUT_MARKER)).ok()?;
    Some(OutputKind::of_marker(&text, dir))
}

/// Why an output folder may not be written; each message names `--out`
/// and the folder.
#[derive(Debug, thiserror::Error)]
pub enum OutDirError {
    /// The path exists and is a file (or something else that is no folder).
    #[error("--out {}: exists and is not a folder", .dir.display())]
    NotAFolder {
        /// The output folder given.
        dir: PathBuf,
    },
    /// The folder is the working directory or one of its parents.
    #[error("--out {}: is the working directory or one of its parents", .dir.display())]
    HoldsTheWorkingDirectory {
        /// The output folder given.
        dir: PathBuf,
    },
    /// The folder holds another command's output.
    #[error(
        "--out {}: holds the output of `dynimp {}`; `dynimp {}` replaces only its own output: choose another --out or remove it",
        .dir.display(),
        .found.command(),
        .kind.command()
    )]
    AnotherCommands {
        /// The output folder given.
        dir: PathBuf,
        /// The command whose output it holds.
        found: OutputKind,
        /// The command that would write it.
        kind: OutputKind,
    },
    /// The folder is not empty and holds no [`OUTPUT_MARKER`].
    #[error(
        "--out {}: exists and was not written by dynimp (no {OUTPUT_MARKER} in it); refusing to replace it",
        .dir.display()
    )]
    NotOurs {
        /// The output folder given.
        dir: PathBuf,
    },
    /// The nearest existing ancestor of the folder is not a folder.
    #[error("--out {}: {} is not a folder", .dir.display(), .base.display())]
    AncestorNotAFolder {
        /// The output folder given.
        dir: PathBuf,
        /// Its nearest existing ancestor.
        base: PathBuf,
    },
    /// The nearest existing ancestor of the folder takes no file.
    #[error("--out {}: cannot write in {}: {error}", .dir.display(), .base.display())]
    NotWritable {
        /// The output folder given.
        dir: PathBuf,
        /// Its nearest existing ancestor, where the probe file failed.
        base: PathBuf,
        /// Why the probe file could not be created.
        error: std::io::Error,
    },
}

/// Checks that `dir` may be (re)written by `kind`'s command: it does not
/// exist, or it is an empty folder, or a folder the same command wrote
/// before (its [`OUTPUT_MARKER`] names it); and it is neither the working
/// directory nor one of its parents.
pub fn check_output_dir(dir: &Path, kind: OutputKind) -> Result<(), OutDirError> {
    if !dir.exists() {
        return Ok(());
    }
    let dir_buf = || dir.to_path_buf();
    if !dir.is_dir() {
        return Err(OutDirError::NotAFolder { dir: dir_buf() });
    }
    if let (Ok(d), Ok(cwd)) = (
        dir.canonicalize(),
        std::env::current_dir().and_then(|c| c.canonicalize()),
    ) && cwd.starts_with(&d)
    {
        return Err(OutDirError::HoldsTheWorkingDirectory { dir: dir_buf() });
    }
    let empty = fs::read_dir(dir)
        .map(|mut it| it.next().is_none())
        .unwrap_or(false);
    if empty {
        return Ok(());
    }
    match written_by(dir) {
        Some(k) if k == kind => Ok(()),
        Some(found) => Err(OutDirError::AnotherCommands {
            dir: dir_buf(),
            found,
            kind,
        }),
        None => Err(OutDirError::NotOurs { dir: dir_buf() }),
    }
}

/// Checks before a run that `dir` can be written: its nearest existing
/// ancestor (the folder the staging folder goes into, or the one it will be
/// created under) takes a probe file. Creates nothing that stays.
pub fn check_writable(dir: &Path) -> Result<(), OutDirError> {
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let mut base = parent.as_path();
    while !base.exists() {
        match base.parent() {
            Some(p) if !p.as_os_str().is_empty() => base = p,
            _ => {
                base = Path::new(".");
                break;
            }
        }
    }
    if !base.is_dir() {
        return Err(OutDirError::AncestorNotAFolder {
            dir: dir.to_path_buf(),
            base: base.to_path_buf(),
        });
    }
    let probe = base.join(format!(
        ".dynimp-write-probe-{}-{}",
        host_name(),
        std::process::id()
    ));
    match fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
    {
        Ok(_) => {
            let _ = fs::remove_file(&probe);
            Ok(())
        }
        Err(error) => Err(OutDirError::NotWritable {
            dir: dir.to_path_buf(),
            base: base.to_path_buf(),
            error,
        }),
    }
}

/// This host's name (`/proc/sys/kernel/hostname`, `$HOSTNAME`, or
/// `localhost`), with anything but `[A-Za-z0-9_-]` replaced by `_` so that it
/// can sit in a folder name.
pub fn host_name() -> String {
    let raw = fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_default();
    let name: String = raw
        .trim()
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if name.is_empty() {
        "localhost".into()
    } else {
        name
    }
}

/// Fills a fresh staging sibling of `dir` with `fill`, then puts it in
/// place of `dir` as `kind`'s output: the old `dir` (allowed by
/// [`check_output_dir`]) is moved aside first and removed only once the
/// new one is in place. On an error the sibling is removed and `dir` is
/// left as it was.
pub fn write_atomically(
    dir: &Path,
    kind: OutputKind,
    fill: impl FnOnce(&Path) -> std::io::Result<()>,
) -> std::io::Result<()> {
    stage(dir, kind, |tmp| fill(tmp).map(Staged::Keep))
}

/// What a [`stage`] closure decided about the staging folder it filled.
#[derive(Debug)]
pub enum Staged<T> {
    /// Rename it onto the output folder.
    Keep(T),
    /// Remove it and leave the output folder as it was.
    Discard(T),
}

/// [`write_atomically`], where `fill` decides whether its staging folder
/// replaces `dir` ([`Staged::Keep`]) or is thrown away
/// ([`Staged::Discard`]); returns what `fill` returned.
pub fn stage<T>(
    dir: &Path,
    kind: OutputKind,
    fill: impl FnOnce(&Path) -> std::io::Result<Staged<T>>,
) -> std::io::Result<T> {
    check_output_dir(dir, kind).map_err(std::io::Error::other)?;
    remove_stale_staging(dir);
    let tmp = temporary_sibling(dir, "tmp");
    let result = (|| {
        if tmp.exists() {
            fs::remove_dir_all(&tmp)?;
        }
        fs::create_dir_all(&tmp)?;
        fs::write(tmp.join(STAGING_MARKER), staging_text(dir))?;
        let value = match fill(&tmp)? {
            Staged::Keep(value) => value,
            Staged::Discard(value) => {
                fs::remove_dir_all(&tmp)?;
                return Ok(value);
            }
        };
        fs::write(tmp.join(OUTPUT_MARKER), kind.marker_text())?;
        let old = temporary_sibling(dir, "old");
        if dir.exists() {
            fs::write(dir.join(STAGING_MARKER), staging_text(dir))?;
            fs::rename(dir, &old)?;
        }
        fs::rename(&tmp, dir)?;
        let _ = fs::remove_file(dir.join(STAGING_MARKER));
        if old.exists() {
            fs::remove_dir_all(&old)?;
        }
        Ok(value)
    })();
    if result.is_err() {
        let _ = fs::remove_dir_all(&tmp);
    }
    result
}

/// The staging marker's text for the output `dir`.
fn staging_text(dir: &Path) -> String {
    format!(
        "staging folder of dynimp (process {} on {}) for {}\n",
        std::process::id(),
        host_name(),
        dir.display()
    )
}

/// A not-yet-existing folder beside `dir` for staging its contents:
/// `.NAME.KIND-HOST-PID`, so that a later run can tell a dead run's leftover
/// of this host from a live one's (or another host's, on a shared folder).
fn temporary_sibling(dir: &Path, kind: &str) -> PathBuf {
    dir.with_file_name(format!(
        ".{}.{kind}-{}-{}",
        output_name(dir),
        host_name(),
        std::process::id()
    ))
}

/// The file name of the output `dir` (`out` when it has none).
fn output_name(dir: &Path) -> String {
    dir.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into())
}

/// The host and the PID of a staging folder's name (`.NAME.tmp-HOST-PID`
/// or `.NAME.old-HOST-PID`), if it is one.
pub fn staging_owner(file_name: &str) -> Option<(String, u32)> {
    let rest = file_name.strip_prefix('.')?;
    let at = rest.rfind(".tmp-").or_else(|| rest.rfind(".old-"))?;
    let (host, pid) = rest[at + 5..].rsplit_once('-')?;
    if host.is_empty() {
        return None;
    }
    Some((host.to_string(), pid.parse().ok()?))
}

/// Whether the process `pid` of this host is gone (`None` when `/proc` is
/// absent and it cannot be told).
pub fn process_is_gone(pid: u32) -> Option<bool> {
    let proc = Path::new("/proc");
    if !proc.join("self").exists() {
        return None;
    }
    Some(pid != std::process::id() && !proc.join(pid.to_string()).exists())
}

/// Removes the staging folders of `dir` (`.NAME.tmp-HOST-PID` and
/// `.NAME.old-HOST-PID`, with NAME `dir`'s own name) left by dead dynimp
/// processes of this host: only those holding [`STAGING_MARKER`]. Another
/// host's are never touched (the folder may be shared), nor anything when
/// `/proc` is absent.
fn remove_stale_staging(dir: &Path) {
    remove_stale_siblings(dir, &["tmp", "old"], |entry| {
        let marked = entry.file_type().is_ok_and(|t| t.is_dir())
            && entry.path().join(STAGING_MARKER).is_file();
        if marked {
            let _ = fs::remove_dir_all(entry.path());
        }
    });
}

/// Calls `remove` on each sibling of `path` named `.NAME.KIND-HOST-PID`
/// (NAME `path`'s own name, KIND one of `kinds`) whose HOST is this host
/// and whose PID is gone.
fn remove_stale_siblings(path: &Path, kinds: &[&str], remove: impl Fn(&fs::DirEntry)) {
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let Ok(entries) = fs::read_dir(parent) else {
        return;
    };
    let host = host_name();
    let name = output_name(path);
    for entry in entries.flatten() {
        let file_name = entry.file_name().to_string_lossy().into_owned();
        let Some((h, pid)) = staging_owner(&file_name) else {
            continue;
        };
        let named = kinds
            .iter()
            .any(|kind| file_name == format!(".{name}.{kind}-{h}-{pid}"));
        if named && h == host && process_is_gone(pid) == Some(true) {
            remove(&entry);
        }
    }
}

/// Writes `bytes` to `path` through a staging file beside it
/// (`.NAME.tmp-HOST-PID`) renamed onto `path`, so a reader sees the old
/// file or the new one, never a part. The staging file is removed on any
/// error (a full disk leaves nothing behind), and so are the staging files
/// of `path` left by dead processes of this host.
pub fn write_file_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    remove_stale_staging_files(path);
    let tmp = temporary_sibling(path, "tmp");
    let result = fs::write(&tmp, bytes).and_then(|()| fs::rename(&tmp, path));
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Removes the staging files `.NAME.tmp-HOST-PID` of the file `path` (NAME
/// its own name) left by dead processes of this host. Only regular files
/// named exactly so are removed.
fn remove_stale_staging_files(path: &Path) {
    remove_stale_siblings(path, &["tmp"], |entry| {
        if entry.file_type().is_ok_and(|t| t.is_file()) {
            let _ = fs::remove_file(entry.path());
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_file_write_leaves_no_staging_file() {
        let dir = tempfile::tempdir().unwrap();
        // The rename onto a non-empty folder fails, as a full disk fails
        // the write: either way nothing is left beside the target.
        let target = dir.path().join("results.csv");
        std::fs::create_dir(&target).unwrap();
        std::fs::write(target.join("x"), "").unwrap();
        assert!(write_file_atomically(&target, b"a,b\n").is_err());
        let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().flatten().collect();
        assert_eq!(left.len(), 1, "{left:?}");
    }

    #[test]
    fn a_marker_names_the_command_and_old_markers_are_read_from_the_folder() {
        let dir = tempfile::tempdir().unwrap();
        for kind in OutputKind::ALL {
            assert_eq!(OutputKind::of_marker(&kind.marker_text(), dir.path()), kind);
        }
        let legacy = "written by dynimp; this folder may be replaced by the next run\n";
        assert_eq!(OutputKind::of_marker(legacy, dir.path()), OutputKind::Run);
        std::fs::write(dir.path().join("report.md"), "").unwrap();
        assert_eq!(
            OutputKind::of_marker(legacy, dir.path()),
            OutputKind::Reproduce
        );
        assert_eq!(
            OutputKind::of_marker("written by dynimp sweep\n", dir.path()),
            OutputKind::Sweep
        );
    }
}
