//! What the README and docs/ show a user to type is accepted as typed, checked with the
//! binary's own clap definitions (src/commands/, included below), and nothing run:
//!
//! - a command of a fenced block (`dacr ...`, `cargo run --release -- ...`, after a `$ `
//!   prompt, or wrapped as `sbatch --wrap "dacr ..."`) parses, and what it names is there:
//!   the scenario loads with its `--set` overrides and builds, the sweep file expands, the
//!   plan's section and the kinematics' joint values are valid, a sweep folder is one an
//!   earlier command of the block writes;
//! - a synopsis (`dacr sweep run DIR [--jobs K]`) shows only options its command has, a
//!   value for each that takes one, and every option the command has; every command has
//!   one;
//! - a command in running text parses as far as it goes (it may leave out what it must
//!   give: `dacr plan --check`), what it names is there; one with `...` in it is a sketch,
//!   checked as a synopsis that may leave options out.
//!
//! The lines of command blocks that are not dacr's (`cargo test`, a loop's `done`) are
//! printed (`--nocapture`); one that names dacr where no command is read fails.

mod common;

#[path = "../src/commands/mod.rs"]
#[allow(dead_code)]
mod commands;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use clap::error::ErrorKind;
use clap::{CommandFactory, Parser};
use common::docs::{fenced, pages, running_text, shell_words};
use dacr::sim::model::Model;

/// How a page shows a command.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    /// A line of a fenced block: to be typed as it is.
    Typed,
    /// A synopsis: `dacr scenario FILE [--out DIR]`.
    Synopsis,
    /// A code span of the running text: a command, or the start of one.
    Inline,
}

/// A command a page shows.
struct Shown {
    /// `docs/sweeps.md:139`.
    place: String,
    /// The fenced block it is in (its commands are checked in order: one may name what an
    /// earlier one writes); None in running text.
    block: Option<usize>,
    kind: Kind,
    /// The command as written, then what is checked: itself, or one command for each
    /// value of the `for` loop around it.
    text: String,
    runs: Vec<String>,
}

/// The fenced blocks of these languages hold commands (and their output).
const SHELL: [&str; 6] = ["", "sh", "bash", "shell", "console", "text"];

/// The page's line without its comment (` # ...`, outside quotes).
fn uncomment(line: &str) -> &str {
    let mut quote = None;
    let mut before = ' ';
    for (k, c) in line.char_indices() {
        match (quote, c) {
            (None, '\'' | '"') => quote = Some(c),
            (Some(q), c) if c == q => quote = None,
            (None, '#') if before.is_whitespace() => return &line[..k],
            _ => {}
        }
        before = c;
    }
    line
}

/// The arguments a command line gives dacr: after `dacr` or `cargo run ... --`, past any
/// `NAME=VALUE` of the environment; None for another program.
fn dacr_args(words: &[String]) -> Option<Vec<String>> {
    let start = words.iter().take_while(|w| w.contains('=') && !w.starts_with('-')).count();
    let words = &words[start..];
    match words {
        [first, rest @ ..] if first == "dacr" => Some(rest.to_vec()),
        [cargo, run, rest @ ..] if cargo == "cargo" && run == "run" => {
            Some(rest.iter().skip_while(|w| *w != "--").skip(1).cloned().collect())
        }
        _ => None,
    }
}

/// A `$NAME` or `${NAME}` replaced by `value`.
fn substitute(text: &str, name: &str, value: &str) -> String {
    let braced = text.replace(&format!("${{{name}}}"), value);
    let plain = format!("${name}");
    let mut out = String::new();
    let mut rest = braced.as_str();
    while let Some(k) = rest.find(&plain) {
        let after = &rest[k + plain.len()..];
        out.push_str(&rest[..k]);
        if after.starts_with(|c: char| c.is_alphanumeric() || c == '_') {
            out.push_str(&plain);
        } else {
            out.push_str(value);
        }
        rest = after;
    }
    out.push_str(rest);
    out
}

/// The logical lines of a fenced block, (page line, text): a line ending in `\` joined to
/// the next, a synopsis' indented `[...]` line to the one before; in a block with `$ `
/// prompts, the prompts' commands only (the rest is their output).
fn logical_lines(first: usize, text: &str) -> Vec<(usize, String)> {
    let prompted = text.lines().any(|l| l.trim_start().starts_with("$ "));
    let mut lines: Vec<(usize, String)> = Vec::new();
    let mut continued = false;
    for (k, line) in text.lines().enumerate() {
        let synopsis_rest = line.starts_with(char::is_whitespace) && line.trim_start().starts_with('[');
        let body = if let Some(last) = lines.last_mut().filter(|_| continued || synopsis_rest) {
            last.1.push(' ');
            last.1.push_str(line.trim());
            &mut last.1
        } else {
            let line = match (prompted, line.trim_start().strip_prefix("$ ")) {
                (false, _) => line,
                (true, Some(command)) => command,
                (true, None) => continue,
            };
            lines.push((first + k, line.trim().to_string()));
            &mut lines.last_mut().unwrap().1
        };
        continued = body.ends_with('\\');
        if continued {
            body.pop();
        }
    }
    lines
}

/// The commands a page shows, and the lines of its command blocks that are not dacr's
/// (each with why), so that none is dropped unseen.
fn commands_of(name: &str, page: &str, skipped: &mut Vec<String>) -> Vec<Shown> {
    let mut shown = Vec::new();
    for (b, block) in fenced(page).into_iter().enumerate() {
        if !SHELL.contains(&block.language.as_str()) {
            if block.language != "ron" {
                skipped.push(format!("{name}:{}: a ```{} block", block.line, block.language));
            }
            continue;
        }
        let mut loops: Vec<(String, Vec<String>)> = Vec::new();
        for (line, text) in logical_lines(block.line, &block.text) {
            let text = uncomment(&text).trim().to_string();
            if text.is_empty() {
                continue;
            }
            let place = format!("{name}:{line}");
            let mut add = |kind, text: String| {
                let mut runs = vec![text.clone()];
                for (var, values) in &loops {
                    if text.contains(&format!("${var}")) || text.contains(&format!("${{{var}}}")) {
                        runs = runs.iter().flat_map(|r| values.iter().map(move |v| substitute(r, var, v))).collect();
                    }
                }
                shown.push(Shown { place: place.clone(), block: Some(b), kind, text, runs });
            };
            let Ok(words) = shell_words(&text) else {
                // a line that does not split (an unclosed quote) fails its check
                add(Kind::Typed, text);
                continue;
            };
            if dacr_args(&words).is_some() {
                // a synopsis has its options in brackets
                let kind = if text.contains(" [") { Kind::Synopsis } else { Kind::Typed };
                add(kind, text);
                continue;
            }
            // another program: one that runs a dacr command given as one word (`sbatch --wrap "dacr ..."`)
            let wrapped: Vec<&String> = words
                .iter()
                .skip(1)
                .filter(|w| w.contains(' ') && shell_words(w).is_ok_and(|w| dacr_args(&w).is_some()))
                .collect();
            for command in &wrapped {
                add(Kind::Typed, command.to_string());
            }
            if words.len() > 3 && words[0] == "for" && words[2] == "in" {
                loops.push((words[1].clone(), words[3..].to_vec()));
                skipped.push(format!("{place}: `{text}`: a loop, its values stand for ${}", words[1]));
            } else if !wrapped.is_empty() {
                skipped.push(format!("{place}: `{text}`: runs the dacr command checked above"));
            } else if words.iter().any(|w| w == "dacr") {
                // a line that names dacr but not as this test reads a command fails, not skipped
                add(Kind::Typed, text.clone());
            } else {
                skipped.push(format!("{place}: `{text}`: not a dacr command"));
            }
        }
    }
    // the running text's code spans that are a dacr command, or wrap one
    let text = running_text(page);
    let mut at = 0;
    for (k, span) in text.split('`').enumerate() {
        let line = 1 + text[..at].matches('\n').count();
        at += span.len() + 1;
        let span = span.replace('\n', " ");
        let span = span.trim().strip_prefix("$ ").unwrap_or(span.trim());
        if k % 2 == 0 {
            continue;
        }
        let mut texts = Vec::new();
        if span == "dacr" || span.starts_with("dacr ") || span.starts_with("cargo run ") {
            texts.push(span.to_string());
        } else if let Ok(words) = shell_words(span) {
            // `sbatch --wrap "dacr sweep run DIR --shard 16"`
            texts.extend(words.into_iter().skip(1).filter(|w| w.starts_with("dacr ")));
        }
        for text in texts {
            let place = format!("{name}:{line}");
            shown.push(Shown { place, block: None, kind: Kind::Inline, runs: vec![text.clone()], text });
        }
    }
    shown
}

/// `...`: whatever the reader gives there.
fn is_elision(word: &str) -> bool {
    matches!(word, "..." | "…")
}

/// A placeholder for what the user fills in (`FILE`, `SWEEP.ron`, `<file>`, `...`): not
/// looked up.
fn is_placeholder(text: &str) -> bool {
    let stem = text.split('.').next().unwrap_or(text);
    text.starts_with('<')
        || text.contains("...")
        || text.contains('…')
        || text.contains('$')
        || text.contains("PATH=VALUE")
        || (stem.len() > 1 && stem.chars().all(|c| c.is_ascii_uppercase() || c == '_'))
}

fn error(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// The scenario a command names, loaded as the command loads it (as given, in
/// scenarios/, or shipped) with its overrides, and built; None for a placeholder or a file
/// an earlier command writes.
fn scenario(file: &Path, set: &[String], command: &str, made: &[PathBuf]) -> Result<(), String> {
    if is_placeholder(&file.to_string_lossy()) || made.iter().any(|m| m == file) {
        return Ok(());
    }
    let set: Vec<String> = set.iter().filter(|o| !is_placeholder(o)).cloned().collect();
    let source = commands::scenario::load(file, &set, command).map_err(|e| format!("{e:#}"))?;
    Model::build(&source).map_err(error)?;
    Ok(())
}

/// The sweep file a command names, found and expanded as `dacr sweep plan` does.
fn sweep_file(file: &Path) -> Result<(), String> {
    if is_placeholder(&file.to_string_lossy()) {
        return Ok(());
    }
    let source = dacr::shipped::find(file).map_err(error)?;
    let (planned, _, _) = dacr::sweep::plan::expand_source(&source).map_err(error)?;
    if planned.info.runs == 0 { Err(format!("{}: no runs", file.display())) } else { Ok(()) }
}

/// A sweep folder a command reads: one an earlier command of the block writes.
fn folder(dir: &Path, kind: Kind, made: &[PathBuf]) -> Result<(), String> {
    if kind == Kind::Inline || is_placeholder(&dir.to_string_lossy()) || made.iter().any(|m| m == dir) {
        return Ok(());
    }
    Err(format!("{}: no earlier command of this block writes it", dir.display()))
}

/// What a parsed command names is there; what it writes is added to `made`.
fn names(command: commands::Command, kind: Kind, made: &mut Vec<PathBuf>) -> Result<(), String> {
    use commands::Command;
    use commands::sweep::SweepAction;
    let sweep_dir = |file: &Path, out: &Option<PathBuf>| {
        out.clone().unwrap_or_else(|| Path::new("out").join(file.file_stem().unwrap_or_default()))
    };
    match command {
        Command::Scenario(a) => {
            scenario(&a.file, &a.set, "scenario", made)?;
            made.extend(a.out);
        }
        Command::Workspace(a) => {
            scenario(&a.file, &a.set, "workspace", made)?;
            made.extend(a.out);
        }
        Command::Plan(a) => {
            commands::plan::spec(&a).map_err(|e| format!("{e:#}"))?;
            if let Some(file) = &a.scenario {
                scenario(file, &[], "plan --scenario", made)?;
            }
            made.extend(a.out.into_iter().chain(a.check_out));
        }
        Command::Kinematics(a) => {
            commands::kinematics::robot_and_q(&a).map_err(|e| format!("{e:#}"))?;
        }
        Command::Sweep(a) => match a.action {
            None => match &a.file {
                Some(file) => {
                    sweep_file(file)?;
                    made.push(sweep_dir(file, &a.out));
                }
                None if kind == Kind::Inline => {}
                None => return Err("no sweep file, nor plan, run or merge".into()),
            },
            Some(SweepAction::Plan { file, out }) => {
                sweep_file(&file)?;
                made.push(sweep_dir(&file, &out));
            }
            Some(SweepAction::Run { dir, shard, .. }) => {
                folder(&dir, kind, made)?;
                // `--shard N` takes its index from a Slurm array's task id
                let slurm = |name: &str| (name == "SLURM_ARRAY_TASK_ID").then(|| "0".to_string());
                dacr::sweep::run::Shard::from_args(shard.as_deref(), &slurm)?;
            }
            Some(SweepAction::Merge { dir, .. }) => folder(&dir, kind, made)?,
        },
    }
    Ok(())
}

/// The root of the command line, built (every argument's action known).
fn cli() -> clap::Command {
    let mut cli = commands::Cli::command();
    cli.build();
    cli
}

/// A synopsis against its command: every option it shows is one the command has, with a
/// value if it takes one (one of its values, for `a|b|c`), no more operands than it takes;
/// `complete`: and every option, and every operand it must be given (else it is a sketch
/// of running text). Gives the command's path, `dacr sweep run`.
fn synopsis(text: &str, complete: bool) -> Result<String, String> {
    let spaced = text.replace(['[', ']'], " ");
    let words: Vec<String> = spaced.split_whitespace().map(String::from).collect();
    let mut words = dacr_args(&words).ok_or("not a dacr command")?.into_iter().peekable();
    let mut command = cli();
    let mut path = "dacr".to_string();
    while let Some(sub) = words.peek().and_then(|w| command.find_subcommand(w)).cloned() {
        path = format!("{path} {}", sub.get_name());
        command = sub;
        words.next();
    }
    let (mut shown, mut operands) = (BTreeSet::new(), 0);
    while let Some(word) = words.next() {
        let Some(flag) = word.strip_prefix("--") else {
            // `[--set PATH=VALUE]...`, `[,...]`: more of the same; `...` alone: anything
            if !is_elision(&word) && !word.starts_with(',') {
                operands += 1;
            }
            continue;
        };
        let (flag, value) = match flag.split_once('=') {
            Some((flag, value)) => (flag, Some(value.to_string())),
            None => (flag, None),
        };
        let arg = command
            .get_arguments()
            .find(|a| a.get_long() == Some(flag))
            .ok_or_else(|| format!("`{path}` has no option --{flag}"))?;
        shown.insert(flag.to_string());
        if !arg.get_action().takes_values() {
            continue;
        }
        let value = match value {
            Some(value) => value,
            None if words.peek().is_some_and(|w| !w.starts_with('-')) => words.next().unwrap(),
            None => return Err(format!("`{path} --{flag}` takes a value: show one")),
        };
        let possible: Vec<String> = arg.get_possible_values().iter().map(|v| v.get_name().to_string()).collect();
        if !possible.is_empty() && !is_elision(&value) {
            for choice in value.split([',', '|']).filter(|c| !c.is_empty()) {
                if !possible.iter().any(|p| p == choice) {
                    return Err(format!("`{path} --{flag}` has no value {choice}: it takes {}", possible.join(", ")));
                }
            }
        }
    }
    let positionals: Vec<_> = command.get_positionals().collect();
    let required = if complete { positionals.iter().filter(|a| a.is_required_set()).count() } else { 0 };
    if operands > positionals.len() || operands < required {
        return Err(format!("{operands} operand(s) shown, but `{path}` takes {}", positionals.len()));
    }
    if complete {
        let left_out: Vec<String> = command
            .get_arguments()
            .filter_map(|a| a.get_long().filter(|l| !a.is_hide_set() && !matches!(*l, "help" | "version")))
            .filter(|l| !shown.contains(*l))
            .map(|l| format!("--{l}"))
            .collect();
        if !left_out.is_empty() {
            return Err(format!("the synopsis of `{path}` leaves out {}", left_out.join(", ")));
        }
    }
    Ok(path)
}

/// Checks one command as a page shows it: Ok with the command's path for a synopsis.
/// `made`: what the earlier commands of its block write.
fn check(text: &str, kind: Kind, made: &mut Vec<PathBuf>) -> Result<Option<String>, String> {
    if kind == Kind::Synopsis {
        return synopsis(text, true).map(Some);
    }
    if kind == Kind::Inline && (text.contains(" [") || text.split_whitespace().any(is_elision)) {
        // running text may sketch a command (`dacr plan --section ... --no-loads`): as a synopsis
        return synopsis(text, false).map(|_| None);
    }
    let words = shell_words(text)?;
    let args = dacr_args(&words).ok_or("not a command this test reads as dacr's")?;
    if kind == Kind::Typed
        && let Some(unset) = args.iter().find(|w| w.contains('$'))
    {
        return Err(format!("`{unset}`: a variable no `for` loop of the block sets"));
    }
    let parsed = commands::Cli::try_parse_from(std::iter::once("dacr".to_string()).chain(args));
    match parsed {
        Ok(cli) => names(cli.command, kind, made).map(|()| None),
        // running text may name a command without what it must be given
        Err(e)
            if kind == Kind::Inline
                && matches!(
                    e.kind(),
                    ErrorKind::MissingRequiredArgument
                        | ErrorKind::MissingSubcommand
                        | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
                ) =>
        {
            Ok(None)
        }
        Err(e) => Err(e.to_string().lines().next().unwrap_or_default().to_string()),
    }
}

/// Every leaf of the command line (and `dacr sweep`, which takes a file itself).
fn command_paths(command: &clap::Command, path: &str, out: &mut Vec<String>) {
    for sub in command.get_subcommands().filter(|s| s.get_name() != "help") {
        let path = format!("{path} {}", sub.get_name());
        out.push(path.clone());
        command_paths(sub, &path, out);
    }
}

#[test]
fn every_command_of_the_readme_and_docs_is_accepted_as_typed() {
    let (mut failures, mut skipped, mut synopses) = (Vec::new(), Vec::new(), BTreeSet::new());
    let (mut typed, mut shown_synopses, mut inline, mut runs) = (0, 0, 0, 0);
    for (name, page) in pages() {
        let (mut made, mut block) = (Vec::new(), None);
        for shown in commands_of(&name, &page, &mut skipped) {
            if shown.block != block || shown.block.is_none() {
                made.clear();
                block = shown.block;
            }
            match shown.kind {
                Kind::Typed => typed += 1,
                Kind::Inline => inline += 1,
                Kind::Synopsis => shown_synopses += 1,
            }
            for run in &shown.runs {
                runs += 1;
                match check(run, shown.kind, &mut made) {
                    Ok(Some(path)) => {
                        synopses.insert(path);
                    }
                    Ok(None) => {}
                    Err(e) => failures.push(format!("{}: `{}`: {e}", shown.place, run)),
                }
            }
        }
    }
    eprintln!("not checked, as not dacr's:\n  {}", skipped.join("\n  "));
    assert!(failures.is_empty(), "{} command(s) of the docs refused:\n{}", failures.len(), failures.join("\n"));
    let mut all = Vec::new();
    command_paths(&cli(), "dacr", &mut all);
    let missing: Vec<&String> = all.iter().filter(|p| !synopses.contains(*p)).collect();
    assert!(missing.is_empty(), "no synopsis in the README or docs/ for {missing:?}");
    eprintln!("{typed} commands typed, {shown_synopses} synopses, {inline} in running text: {runs} checks");
    assert!(typed >= 9, "commands in fenced blocks: {typed}");
    assert!(shown_synopses >= 8, "synopses: {shown_synopses}");
    assert!(inline >= 93, "commands in running text: {inline}");
}

#[test]
fn a_command_the_program_would_refuse_is_refused_and_one_it_takes_is_not() {
    let refused = |text: &str, kind: Kind, why: &str| {
        let message = check(text, kind, &mut Vec::new()).expect_err(text);
        assert!(message.contains(why), "`{text}`: `{why}` in: {message}");
    };
    refused("dacr plan --sectoin 5x4", Kind::Typed, "--sectoin");
    refused("dacr plan --sectoin 5x4", Kind::Inline, "--sectoin");
    refused("dacr plan --section 5.2by4", Kind::Typed, "WIDTHxHEIGHT");
    refused("dacr scenario no_such_scenario.ron", Kind::Typed, "no such file");
    refused("dacr scenario mode2.ron --set no_such_field=1", Kind::Typed, "no_such_field");
    refused("dacr scenario sweep_gains.ron", Kind::Typed, "this is a sweep file");
    refused("dacr sweep plan mode2.ron", Kind::Typed, "mode2.ron");
    refused("dacr sweep merge out/never_planned", Kind::Typed, "no earlier command");
    refused("dacr sweep run DIR --shard 3/2", Kind::Typed, "below the count");
    refused("dacr kinematics --q 0,0,0", Kind::Typed, "3 values");
    refused("dacr scenario mode2.ron --set physics_step=$s", Kind::Typed, "no `for` loop");
    refused("cargo run --release -- scenario 'mode2.ron", Kind::Typed, "unclosed");
    refused("dacr sweep run DIR [--jobs K] [--shrad I/N]", Kind::Synopsis, "no option --shrad");
    refused("dacr sweep merge DIR", Kind::Synopsis, "leaves out --accept-mixed");
    refused("dacr scenario FILE [--fail-on collision|overload]", Kind::Synopsis, "no value overload");

    let taken = |text: &str, kind: Kind| check(text, kind, &mut Vec::new()).unwrap_or_else(|e| panic!("{text}: {e}"));
    taken("dacr scenario mode2.ron --set 'robot.joint_limits.left_boom.upper=5.0' --quiet", Kind::Typed);
    taken("dacr plan ... --check", Kind::Inline);
    taken("dacr sweep merge DIR [--accept-mixed]", Kind::Synopsis);
    // what the first command writes, the second reads
    let mut made = Vec::new();
    check("dacr sweep plan sweep_gains.ron --out /shared/sweep", Kind::Typed, &mut made).unwrap();
    check("dacr sweep run /shared/sweep --shard 16 --jobs 4", Kind::Typed, &mut made).unwrap();
}

#[test]
fn a_page_is_read_for_its_commands_as_a_shell_reads_them() {
    let page = "```sh\n\
                cargo run --release -- scenario mode2.ron --set 'name=\"a b\"' | head   # a comment\n\
                for s in 0.01 0.02; do\n  dacr scenario mode2.ron --set physics_step=$s\ndone\n\
                sbatch -o x.log \\\n  --wrap \"dacr sweep run out/x --shard 4\"\n\
                cargo test\n\
                ```\n\n\
                ```console\n$ dacr kinematics --q 0,0,0,4.5,0,0,4.5\nrobot dacr from urdf/dacr.urdf\n```\n\n\
                Run `dacr workspace\nmode2.ron` first, or `sbatch --wrap \"dacr sweep run DIR\"`.\n";
    let mut skipped = Vec::new();
    let shown = commands_of("page.md", page, &mut skipped);
    let read: Vec<(&str, &str, Vec<&str>)> = shown
        .iter()
        .map(|s| (s.place.as_str(), s.text.as_str(), s.runs.iter().map(String::as_str).collect()))
        .collect();
    let sweep = "dacr sweep run out/x --shard 4";
    assert_eq!(
        read,
        [
            (
                "page.md:2",
                "cargo run --release -- scenario mode2.ron --set 'name=\"a b\"' | head",
                vec!["cargo run --release -- scenario mode2.ron --set 'name=\"a b\"' | head"]
            ),
            (
                "page.md:4",
                "dacr scenario mode2.ron --set physics_step=$s",
                vec![
                    "dacr scenario mode2.ron --set physics_step=0.01",
                    "dacr scenario mode2.ron --set physics_step=0.02"
                ]
            ),
            ("page.md:6", sweep, vec![sweep]),
            ("page.md:12", "dacr kinematics --q 0,0,0,4.5,0,0,4.5", vec!["dacr kinematics --q 0,0,0,4.5,0,0,4.5"]),
            ("page.md:16", "dacr workspace mode2.ron", vec!["dacr workspace mode2.ron"]),
            ("page.md:17", "dacr sweep run DIR", vec!["dacr sweep run DIR"]),
        ]
    );
    assert_eq!(shell_words(&shown[0].runs[0]).unwrap()[7], "name=\"a b\"", "quotes as a shell reads them");
    assert_eq!(skipped.len(), 4, "the loop, its `done`, sbatch and cargo test: {skipped:?}");
}
