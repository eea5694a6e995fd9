//! `dacr`: the command line. Parses arguments, calls the library, prints reports and errors.

mod commands;

use std::process::ExitCode;

use clap::Parser;

use commands::{Cli, Command};

fn main() -> ExitCode {
    let cli = Cli::parse();
    dacr::io::guard::quiet_panics();
    let outcome = dacr::io::guard::catch(|| match cli.command {
        Command::Scenario(args) => commands::scenario::run(&args),
        Command::Sweep(args) => commands::sweep::run(&args),
        Command::Kinematics(args) => commands::kinematics::run(&args),
        Command::Workspace(args) => commands::workspace::run(&args),
        Command::Plan(args) => commands::plan::run(&args),
    })
    .unwrap_or_else(|message| Err(anyhow::anyhow!("internal error: {message}")));
    match outcome {
        Ok(code) => code,
        Err(error) => {
            let mut said = error.to_string();
            eprintln!("error: {said}");
            // a cause that a message above already quotes is not repeated
            for cause in error.chain().skip(1) {
                let cause = cause.to_string();
                if !said.contains(&cause) {
                    eprintln!("  caused by: {cause}");
                    said.push_str(&cause);
                }
            }
            ExitCode::from(2)
        }
    }
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    use crate::commands::Cli;

    /// Every argument of `command` and its subcommands, with the command's name.
    fn arguments(command: &clap::Command, name: String, out: &mut Vec<(String, clap::Arg)>) {
        for arg in command.get_arguments() {
            out.push((name.clone(), arg.clone()));
        }
        for sub in command.get_subcommands() {
            arguments(sub, format!("{name} {}", sub.get_name()), out);
        }
    }

    #[test]
    fn every_argument_of_every_subcommand_says_what_it_is_and_its_default() {
        let mut all = Vec::new();
        arguments(&Cli::command(), "dacr".into(), &mut all);
        assert!(all.len() > 40, "{} arguments found", all.len());
        for (command, arg) in all {
            let id = arg.get_id().as_str();
            if id == "help" || id == "version" {
                continue;
            }
            let help = arg.get_help().map(|h| h.to_string()).unwrap_or_default();
            assert!(help.len() > 10, "{command} {id}: no description");
            // an optional argument that takes a value says what it is when left out
            let takes_value = arg.get_num_args().is_none_or(|n| n.takes_values())
                && !matches!(arg.get_action(), clap::ArgAction::SetTrue | clap::ArgAction::SetFalse);
            let says_default = !arg.get_default_values().is_empty()
                || help.contains("(default: ")
                || help.contains("[default: ")
                || help.contains("; default: ")
                || help.contains("(required");
            if takes_value && !arg.is_required_set() {
                assert!(says_default, "{command} --{id}: `{help}` does not say its default");
            }
        }
    }
}
