//! `amb` — the command-line program of the amb toolkit: parses, calls the libraries, prints
//! or writes. See `amb --help`.

mod commands;
mod output;

use clap::{Parser, Subcommand};
use commands::{cin, export, fe, ident, lti, model, reproduce, response, rig, synth, uncertainty};
use std::process::ExitCode;

/// amb: robust control of rotors on active magnetic bearings.
#[derive(Parser)]
#[command(name = "amb", version, about, long_about = None, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Rotor models.
    #[command(subcommand)]
    Model(model::ModelCommand),
    /// Linear-systems tools on JSON files.
    #[command(subcommand)]
    Lti(lti::LtiCommand),
    /// The virtual MBRotor rig (closed-loop simulation).
    #[command(subcommand)]
    Rig(rig::RigCommand),
    /// Robust controller synthesis (seed Sec. 3.1-3.3).
    #[command(subcommand)]
    Synth(synth::SynthCommand),
    /// Independent check of a controller on a generalized plant: closed-loop poles and
    /// ||F_l(P, K)||_inf <= gamma (1 + 1e-6). Exits with status 2 when it fails.
    Certify(synth::CertifyArgs),
    /// Campbell diagram of the FE rotor on its (PID-equivalent) bearings, with critical speeds.
    Campbell(fe::CampbellArgs),
    /// Steady-state response to unbalances over a speed range at named nodes (amplitude and
    /// phase; Bode and polar plots).
    Unbalance(response::UnbalanceArgs),
    /// Frequency response between two nodes' x or y at a fixed rotor speed (Bode plot).
    FreqResponse(response::FreqResponseArgs),
    /// Identify a state-space model from a CSV log (seed Sec. 2.3: MIMO ARX, realisation,
    /// reduction with the unstable poles kept, input delay).
    Identify(ident::IdentifyArgs),
    /// k-step-ahead validation of a model on a CSV log (seed Figs. 3.1-3.2).
    Validate(ident::ValidateArgs),
    /// Uncertainty identification on the rig (seed Ch. 4).
    #[command(subcommand)]
    Uncertainty(uncertainty::UncertaintyCommand),
    /// Confidence Interval Networks (seed Ch. 4): quantile bounds learned from data.
    #[command(subcommand)]
    Cin(cin::CinCommand),
    /// Export a discrete controller for the machine: C99 source (no malloc, static state),
    /// a MATLAB MAT file, or JSON; saturation and observer anti-windup as the rig's runtime.
    Export(export::ExportArgs),
    /// Run every stage of the study and write the HTML report.
    Reproduce(reproduce::ReproduceArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let res = match &cli.command {
        Command::Model(c) => model::model(c),
        Command::Lti(c) => lti::lti_cmd(c),
        Command::Rig(c) => rig::rig(c),
        Command::Synth(c) => synth::synth(c),
        Command::Certify(a) => synth::certify_cmd(a),
        Command::Export(a) => export::export(a),
        Command::Campbell(a) => fe::campbell(a),
        Command::Unbalance(a) => response::unbalance(a),
        Command::FreqResponse(a) => response::freq_response(a),
        Command::Identify(a) => ident::identify(a),
        Command::Validate(a) => ident::validate(a),
        Command::Uncertainty(c) => uncertainty::uncertainty(c),
        Command::Cin(c) => cin::cin(c),
        Command::Reproduce(a) => reproduce::reproduce(a),
    };
    match res {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // One line naming the problem and its causes, never a panic trace.
            eprintln!("error: {}", output::describe(&e));
            ExitCode::from(2)
        }
    }
}
