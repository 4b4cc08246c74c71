//! `dynimp scenarios`, `dynimp sweeps`, `dynimp init` and
//! `dynimp completions`: what is built in, a file to start from, shell
//! completions and the man page.

use crate::*;

pub(crate) fn cmd_scenarios(action: Option<ScenariosAction>) -> Result<(), Failure> {
    match action {
        None => {
            let width = builtins::names().map(str::len).max().unwrap_or(0);
            for (name, text) in builtins::SCENARIOS {
                outln!("{name:width$}  {}", builtins::description(text));
            }
        }
        Some(ScenariosAction::Show { name, resolved }) => {
            let text = builtins::scenario_text(&name).ok_or_else(|| {
                Failure::input(anyhow!(
                    "no built-in scenario named '{name}' (built-ins: {})",
                    builtins::names().collect::<Vec<_>>().join(", ")
                ))
            })?;
            if resolved {
                let scenario =
                    dynimp::scenario::load_builtin(&name).map_err(|e| Failure::input(e.into()))?;
                out!("{}", scenario.resolved_toml());
            } else {
                out!("{text}");
            }
        }
    }
    Ok(())
}

pub(crate) fn cmd_sweeps(action: Option<ScenariosAction>) -> Result<(), Failure> {
    let text = match action {
        None => sweep::builtin::listing(),
        Some(ScenariosAction::Show { resolved: true, .. }) => {
            return Err(Failure::input(anyhow!(
                "--resolved: a sweep has no resolved form (it is for `dynimp scenarios show`)"
            )));
        }
        Some(ScenariosAction::Show { name, .. }) => sweep::builtin::show(&name)
            .map_err(|e| Failure::input(anyhow!(e)))?
            .to_string(),
    };
    out!("{text}");
    Ok(())
}

pub(crate) fn cmd_init(file: &Path, from: &str) -> Result<(), Failure> {
    use std::io::Write;
    let shown = file.display().to_string();
    // Line breaks shown as `\n`: an error stays one line.
    let one_line = dynimp::params::clip_text(&shown, 200);
    // The file's stem becomes the scenario's name, and its name is written
    // into the file's first comment: both must survive being read back.
    let stem = file.file_stem().unwrap_or_default().to_string_lossy();
    names::check_name("name", &stem).map_err(|e| {
        Failure::input(anyhow!(
            "{one_line}: not a scenario file name: its stem is the scenario's name, and {e}"
        ))
    })?;
    if shown.chars().any(char::is_control) {
        return Err(Failure::input(anyhow!(
            "{one_line}: a file name with a control character (a line break) would not parse"
        )));
    }
    let text = dynimp::scenario::init_text(&shown, from)
        .map_err(|e| Failure::input(anyhow!("--from {from}: {e}")))?;
    Scenario::from_text(&text, stem.into_owned(), file).map_err(|e| {
        Failure::input(anyhow!(
            "{shown}: the file `init` would write does not parse: {e}"
        ))
    })?;
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(file)
        .map_err(|e| {
            let why = if e.kind() == std::io::ErrorKind::AlreadyExists {
                "exists; refusing to overwrite it".to_string()
            } else {
                e.to_string()
            };
            Failure::input(anyhow!("{}: {why}", file.display()))
        })?;
    f.write_all(text.as_bytes())
        .with_context(|| format!("writing {}", file.display()))
        .map_err(Failure::run)?;
    outln!(
        "{}: from the built-in '{from}'; run it with `dynimp run {}`",
        file.display(),
        file.display()
    );
    Ok(())
}

pub(crate) fn cmd_completions(target: CompletionTarget) -> Result<(), Failure> {
    use clap_complete::Shell;
    let mut command = Cli::command();
    // Written into memory first: the generators panic on a failed write.
    let mut out = Vec::new();
    let shell = match target {
        CompletionTarget::Bash => Shell::Bash,
        CompletionTarget::Zsh => Shell::Zsh,
        CompletionTarget::Fish => Shell::Fish,
        CompletionTarget::Elvish => Shell::Elvish,
        CompletionTarget::Powershell => Shell::PowerShell,
        CompletionTarget::Man => {
            clap_mangen::Man::new(command)
                .render(&mut out)
                .context("writing the man page")
                .map_err(Failure::run)?;
            out!("{}", String::from_utf8_lossy(&out));
            return Ok(());
        }
    };
    clap_complete::generate(shell, &mut command, "dynimp", &mut out);
    out!("{}", String::from_utf8_lossy(&out));
    Ok(())
}
