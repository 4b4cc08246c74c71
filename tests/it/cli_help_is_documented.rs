//! docs/cli.md shows every command's `--help` as the binary prints it: each
//! `## \`dynimp ...\`` heading followed by a ```text block holds exactly
//! that command's help, and every command has such a block. A changed help
//! text fails here until the doc's block is replaced by the new output.

use crate::support;

/// The (heading, block) pairs of docs/cli.md: a `## \`dynimp ...\``
/// heading, a blank line, then a ```text block.
fn help_blocks(doc: &str) -> Vec<(String, String)> {
    let mut blocks = Vec::new();
    let mut lines = doc.lines().peekable();
    while let Some(line) = lines.next() {
        let Some(title) = line
            .strip_prefix("## `")
            .and_then(|t| t.strip_suffix('`'))
            .filter(|t| t.starts_with("dynimp"))
        else {
            continue;
        };
        if lines.next() != Some("") || lines.peek() != Some(&"```text") {
            continue;
        }
        lines.next();
        let mut body = String::new();
        for l in lines.by_ref().take_while(|l| *l != "```") {
            body.push_str(l);
            body.push('\n');
        }
        blocks.push((title.to_string(), body));
    }
    blocks
}

/// What `dynimp ARGS --help` prints.
fn help(args: &[&str]) -> String {
    let out = support::dynimp().args(args).arg("--help").output().unwrap();
    assert!(out.status.success(), "{args:?}");
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn every_help_block_is_what_the_binary_prints() {
    let doc = std::fs::read_to_string(support::repo().join("docs/cli.md")).unwrap();
    let blocks = help_blocks(&doc);
    for (title, body) in &blocks {
        let args: Vec<&str> = title.split_whitespace().skip(1).collect();
        assert_eq!(
            &help(&args),
            body,
            "docs/cli.md's block under `{title}` differs from `{title} --help`: replace it by the output"
        );
    }
    // Every command the top-level help lists has its block.
    let top = help(&[]);
    let commands: Vec<&str> = top
        .lines()
        .skip_while(|l| *l != "Commands:")
        .skip(1)
        .take_while(|l| !l.is_empty())
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .collect();
    assert_eq!(commands.len(), 13, "{top}");
    for command in commands {
        let title = format!("dynimp {command}");
        assert!(
            blocks.iter().any(|(t, _)| *t == title),
            "docs/cli.md has no help block for `{title}`"
        );
    }
}

/// Every ```text block of docs/cli.md that holds a `Usage: dynimp ...` line
/// (a sub-command's too, such as `scenarios show`) is that command's help.
#[test]
fn every_usage_block_is_what_the_binary_prints() {
    let doc = std::fs::read_to_string(support::repo().join("docs/cli.md")).unwrap();
    let mut checked = 0;
    for block in doc.split("```text\n").skip(1) {
        let body = &block[..block.find("```").unwrap()];
        let Some(usage) = body.lines().find_map(|l| l.strip_prefix("Usage: dynimp")) else {
            continue;
        };
        let args: Vec<&str> = usage
            .split_whitespace()
            .take_while(|w| !w.starts_with(['[', '<']))
            .collect();
        assert_eq!(
            help(&args),
            body,
            "docs/cli.md's block of `dynimp {}` differs from its --help",
            args.join(" ")
        );
        checked += 1;
    }
    assert!(checked > 13, "only {checked} usage blocks");
}
