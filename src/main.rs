//! The `eyelight` command line.

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    // No arguments: the default walkthrough (`eyelight run`).
    let parsed = if std::env::args_os().len() <= 1 {
        eyelight::cli::Cli::try_parse_from(["eyelight", "run"])
    } else {
        eyelight::cli::Cli::try_parse()
    };
    let cli = match parsed {
        Ok(cli) => cli,
        // --help and --version print to stdout and succeed.
        Err(e) if !e.use_stderr() => e.exit(),
        // A usage error is one line too (`cli::usage_line`), exit status 2.
        Err(e) => {
            eprintln!("{}", eyelight::cli::usage_line(&e));
            return ExitCode::from(2);
        }
    };
    match eyelight::cli::run(cli) {
        Ok(code) => code,
        Err(e) => {
            // One line, each cause once: the rule is at `cli::error_line`.
            eprintln!("error: {}", eyelight::cli::error_line(&e));
            ExitCode::FAILURE
        }
    }
}
