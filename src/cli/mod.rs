//! The commands of the `dynimp` binary that are not a single run, one file
//! per group; `main.rs` parses the arguments and dispatches.

pub(crate) mod inspect;
pub(crate) mod listing;
pub(crate) mod study;
