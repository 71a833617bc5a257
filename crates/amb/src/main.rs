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

/// Negative numbers are values wherever a value is expected (`--suboptimality -0.5` is a
/// value out of range, not an unknown flag `-0`), in every subcommand.
fn negative_numbers_are_values(cmd: clap::Command) -> clap::Command {
    cmd.allow_negative_numbers(true)
        .mut_subcommands(negative_numbers_are_values)
}

/// Parses the command line; a usage error is one line naming the flag, with the subcommand's
/// `--help` to read (help and version requests print as clap prints them).
fn parse() -> Result<Cli, ExitCode> {
    use clap::{error::ErrorKind, CommandFactory, FromArgMatches};
    let one_line = |e: clap::Error| {
        if matches!(
            e.kind(),
            ErrorKind::DisplayHelp | ErrorKind::DisplayVersion | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
        ) {
            e.exit()
        }
        let text = e.render().to_string();
        let first = text.split("\n\n").next().unwrap_or_default();
        // The subcommand typed (every amb argument is a flag, so the words before the first
        // flag name it).
        let mut path: Vec<String> = std::env::args().skip(1).take_while(|a| !a.starts_with('-')).collect();
        if e.kind() == ErrorKind::InvalidSubcommand {
            path.pop();
        }
        let help = std::iter::once("amb".to_string())
            .chain(path)
            .collect::<Vec<_>>()
            .join(" ");
        eprintln!("{} (see `{help} --help`)", output::compact_numbers(first));
        ExitCode::from(2)
    };
    let matches = negative_numbers_are_values(Cli::command())
        .try_get_matches()
        .map_err(one_line)?;
    Cli::from_arg_matches(&matches).map_err(one_line)
}

fn main() -> ExitCode {
    let cli = match parse() {
        Ok(c) => c,
        Err(code) => return code,
    };
    // amb parallelises over tasks (sweeps, grid points) on rayon's pool: OpenBLAS threads
    // inside each task's LAPACK calls only oversubscribe the cores (see
    // `lti::set_blas_threads`). An explicit OPENBLAS_NUM_THREADS is the user's choice and kept.
    if std::env::var_os("OPENBLAS_NUM_THREADS").is_none() {
        ::lti::set_blas_threads(1);
    }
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
