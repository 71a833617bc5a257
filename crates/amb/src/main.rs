//! `amb` — the command-line program of the amb toolkit. See `amb --help`.

mod cli;
mod commands;
mod config;
mod output;
mod plot;
mod report;
mod reproduce;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    let res = match &cli.command {
        cli::Command::Model(m) => commands::model(m),
        cli::Command::Lti(l) => commands::lti_cmd(l),
        cli::Command::Reproduce { out, config, json } => reproduce::run(out, config.as_deref(), *json),
    };
    match res {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // One line naming the problem and its causes, never a panic trace.
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
