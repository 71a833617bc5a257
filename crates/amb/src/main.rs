//! `amb` — the command-line program of the amb toolkit. See `amb --help`.

mod cli;
mod commands;
mod config;
mod fe_commands;
mod output;
mod plot;
mod report;
mod reproduce;
mod reproduce_fe;
mod rig_commands;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    let res = match &cli.command {
        cli::Command::Model(m) => commands::model(m),
        cli::Command::Lti(l) => commands::lti_cmd(l),
        cli::Command::Rig(cli::RigCommand::Run { controller, speed_rpm, duration, imbalance_g, out, config, json }) => {
            rig_commands::run(controller, *speed_rpm, *duration, *imbalance_g, out.as_deref(), config.as_deref(), *json)
        }
        cli::Command::Campbell { rotor, from_rpm, to_rpm, steps, modes, plot, json } => {
            fe_commands::campbell(rotor.as_deref(), *from_rpm, *to_rpm, *steps, *modes, plot.as_deref(), *json)
        }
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
