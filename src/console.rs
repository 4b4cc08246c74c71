//! The command line's text output: every write to stdout and stderr goes
//! through here, so that no state of the reader makes dynimp panic.
//!
//! - A closed reader (a broken pipe: `dynimp scenarios | head -1`) ends the
//!   output quietly, the Unix convention: stdout is marked closed, this and
//!   every later write is skipped, and [`stdout_closed`] tells a long
//!   listing to stop. What the command wrote to disk is unaffected.
//! - Any other error writing stdout (a full disk, `> /dev/full`) is
//!   returned, for the caller to report on stderr with a non-zero exit.
//! - An error writing stderr is dropped: there is nowhere left to report it.

use std::io::{self, Write};
use std::sync::atomic::{AtomicBool, Ordering};

/// Set once a write to stdout found its reader gone.
static STDOUT_CLOSED: AtomicBool = AtomicBool::new(false);

/// Whether stdout's reader has gone (a write met a broken pipe): output
/// from here on is skipped, so a command that only prints may stop.
pub fn stdout_closed() -> bool {
    STDOUT_CLOSED.load(Ordering::Relaxed)
}

/// Writes `text` to stdout and flushes it. A broken pipe marks stdout
/// closed and is not an error; nothing is written once it is closed.
/// Any other write error is returned.
pub fn print(text: &str) -> io::Result<()> {
    if stdout_closed() {
        return Ok(());
    }
    let mut out = io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == io::ErrorKind::BrokenPipe => {
            STDOUT_CLOSED.store(true, Ordering::Relaxed);
            Ok(())
        }
        result => result,
    }
}

/// [`print`] of `text` and a line break.
pub fn println(text: &str) -> io::Result<()> {
    print(&format!("{text}\n"))
}

/// Writes `text` and a line break to stderr; an error is dropped (stderr
/// is where errors would go).
pub fn eprintln(text: &str) {
    let _ = writeln!(io::stderr().lock(), "{text}");
}
