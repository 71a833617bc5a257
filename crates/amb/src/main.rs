//! `amb` — the command-line program of the amb toolkit. See `amb --help`.

mod cin_commands;
mod cli;
mod commands;
mod config;
mod fe_commands;
mod ident_commands;
mod nominal_commands;
mod nominal_findings;
mod output;
mod plot;
mod report;
mod reproduce;
mod reproduce_fe;
mod reproduce_ident;
mod reproduce_nominal;
mod reproduce_rig;
mod reproduce_uncertainty;
mod rig_commands;
mod synth_commands;
mod uncertainty_commands;
mod uncertainty_study;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    let res = match &cli.command {
        cli::Command::Model(m) => commands::model(m),
        cli::Command::Lti(l) => commands::lti_cmd(l),
        cli::Command::Rig(cli::RigCommand::Run {
            controller,
            speed_rpm,
            ramp_to_rpm,
            speed_table,
            duration,
            imbalance_g,
            excitation_a,
            out,
            plot,
            config,
            json,
        }) => rig_commands::run(&rig_commands::RunArgs {
            controller,
            speed_rpm: *speed_rpm,
            ramp_to_rpm: *ramp_to_rpm,
            speed_table: speed_table.as_deref(),
            duration: *duration,
            imbalance_g: *imbalance_g,
            excitation_a: *excitation_a,
            out: out.as_deref(),
            plot: plot.as_deref(),
            config: config.as_deref(),
            json: *json,
        }),
        cli::Command::Rig(cli::RigCommand::Sweep {
            controller,
            from_rpm,
            to_rpm,
            step_rpm,
            imbalance_g,
            settle_s,
            cycles,
            plot,
            config,
            json,
        }) => rig_commands::sweep_cmd(&rig_commands::SweepArgs {
            controller,
            from_rpm: *from_rpm,
            to_rpm: *to_rpm,
            step_rpm: *step_rpm,
            imbalance_g: *imbalance_g,
            settle_s: *settle_s,
            cycles: *cycles,
            plot: plot.as_deref(),
            config: config.as_deref(),
            json: *json,
        }),
        cli::Command::Campbell {
            rotor,
            from_rpm,
            to_rpm,
            steps,
            modes,
            plot,
            json,
        } => fe_commands::campbell(
            rotor.as_deref(),
            *from_rpm,
            *to_rpm,
            *steps,
            *modes,
            plot.as_deref(),
            *json,
        ),
        cli::Command::Identify {
            data,
            inputs,
            outputs,
            order,
            ar,
            x,
            method,
            decimation,
            reduction,
            max_delay,
            speed_rpm,
            out,
            json,
        } => ident_commands::identify_cmd(&ident_commands::IdentifyArgs {
            data,
            inputs: inputs.clone(),
            outputs: outputs.clone(),
            order: *order,
            ar: *ar,
            x: *x,
            method: *method,
            decimation: *decimation,
            reduction: *reduction,
            max_delay: *max_delay,
            sync_hz: speed_rpm.map(|r| r / 60.0),
            out: out.as_deref(),
            json: *json,
        }),
        cli::Command::Validate {
            model,
            data,
            k,
            lowpass_hz,
            speed_rpm,
            plot,
            json,
        } => ident_commands::validate_cmd(&ident_commands::ValidateArgs {
            model,
            data,
            k: k.clone(),
            lowpass_hz: *lowpass_hz,
            sync_hz: speed_rpm.map(|r| r / 60.0),
            plot: plot.as_deref(),
            json: *json,
        }),
        cli::Command::Cin(cli::CinCommand::Train {
            data,
            x,
            y,
            quantile,
            train_quantile,
            neurons,
            method,
            calibrate,
            seed,
            out,
            json,
        }) => cin_commands::train(&cin_commands::TrainArgs {
            data,
            x: x.clone(),
            y: y.clone(),
            quantile: *quantile,
            train_quantile: *train_quantile,
            neurons: *neurons,
            method: *method,
            calibrate: *calibrate,
            seed: *seed,
            out,
            json: *json,
        }),
        cli::Command::Cin(cli::CinCommand::Predict { model, data, json }) => cin_commands::predict(model, data, *json),
        cli::Command::Uncertainty(cli::UncertaintyCommand::Identify {
            model,
            runs,
            quantile,
            order,
            form,
            out,
            plot,
            config,
            json,
        }) => uncertainty_commands::identify(
            *model,
            *runs,
            *quantile,
            *order,
            *form,
            out.as_deref(),
            plot.as_deref(),
            config.as_deref(),
            *json,
        ),
        cli::Command::Synth(cli::SynthCommand::Hinf {
            plant,
            method,
            gamma_tol,
            suboptimality,
            gamma,
            out,
            json,
        }) => synth_commands::hinf(&synth_commands::HinfArgs {
            plant,
            method: *method,
            gamma_tol: *gamma_tol,
            suboptimality: *suboptimality,
            gamma: *gamma,
            out: out.as_deref(),
            json: *json,
        }),
        cli::Command::Synth(cli::SynthCommand::Nominal {
            model,
            weights,
            order,
            out,
            config,
            json,
        }) => nominal_commands::nominal_cmd(
            *model,
            weights.as_deref(),
            *order,
            out.as_deref(),
            config.as_deref(),
            *json,
        ),
        cli::Command::Certify {
            controller,
            plant,
            gamma,
            json,
        } => synth_commands::certify_cmd(controller, plant, *gamma, *json),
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
