//! `dynimp scenarios`, `dynimp sweeps`, `dynimp keys`, `dynimp init` and
//! `dynimp completions`: what is built in, every key, a file to start
//! from, shell completions and the man page.

use std::path::PathBuf;

use clap::{Args, CommandFactory, Subcommand, ValueEnum};
use dynimp::builtins;
use dynimp::names;
use dynimp::scenario::Scenario;
use dynimp::sweep;

use super::error::{CliError, InitError};

/// What `dynimp scenarios` does besides listing.
#[derive(Subcommand)]
pub(crate) enum ScenariosAction {
    /// Print a built-in's TOML.
    Show {
        /// The built-in's name, e.g. `wipe_dynamic`.
        name: String,
        /// A scenario's every key as the run uses it (its `extends` chain
        /// merged, every default filled in), as `scenario.resolved.toml`.
        #[arg(long)]
        resolved: bool,
    },
}

/// What `dynimp sweeps` does besides listing.
#[derive(Subcommand)]
pub(crate) enum SweepsAction {
    /// Print a built-in's TOML.
    Show {
        /// The built-in's name, e.g. `robustness_envelope`.
        name: String,
    },
}

/// `dynimp scenarios`.
#[derive(Args)]
pub(crate) struct ScenariosArgs {
    #[command(subcommand)]
    action: Option<ScenariosAction>,
}

/// `dynimp sweeps`.
#[derive(Args)]
pub(crate) struct SweepsArgs {
    #[command(subcommand)]
    action: Option<SweepsAction>,
}

/// `dynimp keys`.
#[derive(Args)]
pub(crate) struct KeysArgs {
    /// As Markdown (`dynimp keys --markdown > docs/scenario-keys.md`).
    #[arg(long)]
    markdown: bool,
}

/// `dynimp init`.
#[derive(Args)]
pub(crate) struct InitArgs {
    /// The file to write, e.g. `my.toml`.
    file: PathBuf,
    /// The built-in scenario to start from.
    #[arg(long, default_value = "wipe_dynamic")]
    from: String,
}

/// `dynimp completions`.
#[derive(Args)]
pub(crate) struct CompletionsArgs {
    /// bash, zsh, fish, elvish, powershell, or man (a roff man page).
    shell: CompletionTarget,
}

/// What `dynimp completions` prints.
#[derive(Clone, Copy, ValueEnum)]
enum CompletionTarget {
    /// Bash completions.
    Bash,
    /// Zsh completions.
    Zsh,
    /// Fish completions.
    Fish,
    /// Elvish completions.
    Elvish,
    /// PowerShell completions.
    Powershell,
    /// The man page (roff), e.g. `dynimp completions man > dynimp.1`.
    Man,
}

/// `dynimp scenarios [show NAME]`.
pub(crate) fn scenarios(args: ScenariosArgs) -> Result<(), CliError> {
    match args.action {
        None => {
            let width = builtins::names().map(str::len).max().unwrap_or(0);
            for (name, text) in builtins::SCENARIOS {
                outln!("{name:width$}  {}", builtins::description(text));
            }
        }
        Some(ScenariosAction::Show { name, resolved }) => {
            let Some(text) = builtins::scenario_text(&name) else {
                return Err(CliError::UnknownScenario {
                    name,
                    names: builtins::names().collect::<Vec<_>>().join(", "),
                });
            };
            if resolved {
                out!("{}", dynimp::scenario::load_builtin(&name)?.resolved_toml());
            } else {
                out!("{text}");
            }
        }
    }
    Ok(())
}

/// `dynimp sweeps [show NAME]`.
pub(crate) fn sweeps(args: SweepsArgs) -> Result<(), CliError> {
    let text = match args.action {
        None => sweep::builtin::listing(),
        Some(SweepsAction::Show { name }) => sweep::builtin::show(&name)?.to_string(),
    };
    out!("{text}");
    Ok(())
}

/// `dynimp keys [--markdown]`.
pub(crate) fn keys(args: KeysArgs) -> Result<(), CliError> {
    out!("{}", dynimp::scenario::keys::listing(args.markdown));
    Ok(())
}

/// `dynimp init FILE [--from NAME]`: the built-in's commented text in a
/// new file, checked to load back under the file's name.
pub(crate) fn init(args: InitArgs) -> Result<(), CliError> {
    use std::io::Write;
    let InitArgs { file, from } = args;
    let shown = file.display().to_string();
    // Line breaks shown as `\n`: an error stays one line.
    let one_line = dynimp::params::clip_text(&shown, 200);
    // The file's stem becomes the scenario's name, and its name is written
    // into the file's first comment: both must survive being read back.
    let stem = file.file_stem().unwrap_or_default().to_string_lossy();
    names::check_name("name", &stem).map_err(|error| InitError::Name {
        file: one_line.clone(),
        error,
    })?;
    if shown.chars().any(char::is_control) {
        return Err(InitError::ControlCharacter { file: one_line }.into());
    }
    let text = dynimp::scenario::init_text(&shown, &from).map_err(|error| InitError::From {
        from: from.clone(),
        error,
    })?;
    Scenario::from_text(&text, stem.into_owned(), &file).map_err(|error| {
        InitError::DoesNotParse {
            file: shown.clone(),
            error,
        }
    })?;
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&file)
        .map_err(|error| {
            if error.kind() == std::io::ErrorKind::AlreadyExists {
                InitError::Exists { file: file.clone() }
            } else {
                InitError::Create {
                    file: file.clone(),
                    error,
                }
            }
        })?;
    f.write_all(text.as_bytes())
        .map_err(|error| CliError::Write {
            path: file.clone(),
            error,
        })?;
    outln!(
        "{}: from the built-in '{from}'; run it with `dynimp run {}`",
        file.display(),
        file.display()
    );
    Ok(())
}

/// `dynimp completions SHELL`: the script (or the man page) of the
/// command line as clap describes it.
pub(crate) fn completions(args: CompletionsArgs) -> Result<(), CliError> {
    use clap_complete::Shell;
    let mut command = crate::Cli::command();
    // Written into memory first: the generators panic on a failed write.
    let mut out = Vec::new();
    let shell = match args.shell {
        CompletionTarget::Bash => Shell::Bash,
        CompletionTarget::Zsh => Shell::Zsh,
        CompletionTarget::Fish => Shell::Fish,
        CompletionTarget::Elvish => Shell::Elvish,
        CompletionTarget::Powershell => Shell::PowerShell,
        CompletionTarget::Man => {
            clap_mangen::Man::new(command)
                .render(&mut out)
                .map_err(CliError::Man)?;
            out!("{}", String::from_utf8_lossy(&out));
            return Ok(());
        }
    };
    clap_complete::generate(shell, &mut command, "dynimp", &mut out);
    out!("{}", String::from_utf8_lossy(&out));
    Ok(())
}
