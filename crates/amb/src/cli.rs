//! Command-line interface definitions (clap).

use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// amb: robust control of rotors on active magnetic bearings.
#[derive(Parser)]
#[command(name = "amb", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Subcommand)]
pub enum Command {
    /// Rotor models.
    #[command(subcommand)]
    Model(ModelCommand),
    /// Linear-systems tools on JSON files.
    #[command(subcommand)]
    Lti(LtiCommand),
    /// The virtual MBRotor rig (closed-loop simulation).
    #[command(subcommand)]
    Rig(RigCommand),
    /// Robust controller synthesis (seed Sec. 3.1-3.3).
    #[command(subcommand)]
    Synth(SynthCommand),
    /// Independent check of a controller on a generalized plant: closed-loop poles and
    /// ||F_l(P, K)||_inf <= gamma (1 + 1e-6). Exits with status 2 when it fails.
    Certify {
        /// Controller file from `amb synth hinf --out`, or a state-space JSON (then --gamma).
        #[arg(long)]
        controller: PathBuf,
        /// Generalized plant JSON {"A","B1","B2","C1","C2","D11","D12","D21","D22","nmeas","ncon"}.
        #[arg(long)]
        plant: PathBuf,
        /// The bound to check (default: the controller file's design gamma).
        #[arg(long)]
        gamma: Option<f64>,
        /// JSON output (gamma, norm, peak_rad_s, spectral_abscissa, order).
        #[arg(long)]
        json: bool,
    },
    /// Campbell diagram of the FE rotor on its (PID-equivalent) bearings, with critical speeds.
    Campbell {
        /// Rig config TOML with an [fe] section (default: the embedded rigs/mbrotor.toml).
        #[arg(long)]
        rotor: Option<PathBuf>,
        /// First speed (rpm).
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        from_rpm: f64,
        /// Last speed (rpm).
        #[arg(long, default_value_t = 10000.0, allow_negative_numbers = true)]
        to_rpm: f64,
        /// Number of speeds.
        #[arg(long, default_value_t = 21)]
        steps: usize,
        /// Number of modes to track.
        #[arg(long, default_value_t = 8)]
        modes: usize,
        /// Write the diagram as SVG.
        #[arg(long)]
        plot: Option<PathBuf>,
        /// JSON output.
        #[arg(long)]
        json: bool,
    },
    /// Identify a state-space model from a CSV log (seed Sec. 2.3: MIMO ARX, realisation,
    /// reduction with the unstable poles kept, input delay).
    Identify {
        /// CSV log: the rig's format (t,u1..,y1..[,r1..]) or any CSV with named columns.
        #[arg(long)]
        data: PathBuf,
        /// Input columns, comma separated (default: every u<k>).
        #[arg(long, value_delimiter = ',')]
        inputs: Vec<String>,
        /// Output columns, comma separated (default: every y<k>).
        #[arg(long, value_delimiter = ',')]
        outputs: Vec<String>,
        /// Order of the reduced model (the seed's: 8).
        #[arg(long, default_value_t = 8)]
        order: usize,
        /// ARX output lags p.
        #[arg(long, default_value_t = 12)]
        ar: usize,
        /// ARX input lags q.
        #[arg(long, default_value_t = 12)]
        x: usize,
        /// Estimator.
        #[arg(long, value_enum, default_value = "batch")]
        method: crate::ident_commands::MethodArg,
        /// Decimation before estimation (anti-alias filtered; 1 = none).
        #[arg(long, default_value_t = 5)]
        decimation: usize,
        /// Reduction of the ARX realisation: the lowest-frequency modes (modal truncation) or
        /// balanced truncation; unstable poles are kept either way.
        #[arg(long, value_enum, default_value = "modal")]
        reduction: crate::ident_commands::ReductionArg,
        /// Largest input delay tried (samples at the data's rate; 0 = none), chosen by the
        /// 10-step prediction error on the data.
        #[arg(long, default_value_t = 5)]
        max_delay: usize,
        /// Rotor speed (rpm) of the log: adds once-per-revolution disturbance terms.
        #[arg(long, allow_negative_numbers = true)]
        speed_rpm: Option<f64>,
        /// Write the model (discrete, the data's sample time, with its input delay) as JSON.
        #[arg(long)]
        out: Option<PathBuf>,
        /// JSON output.
        #[arg(long)]
        json: bool,
    },
    /// k-step-ahead validation of a model on a CSV log (seed Figs. 3.1-3.2).
    Validate {
        /// Model JSON {"a","b","c","d","dt"} (continuous models are sampled at the data's rate).
        #[arg(long)]
        model: PathBuf,
        /// CSV log.
        #[arg(long)]
        data: PathBuf,
        /// Horizons, comma separated.
        #[arg(long, value_delimiter = ',', default_value = "10,20")]
        k: Vec<usize>,
        /// Low-pass both signals at this frequency first (Hz), to validate in the model's band.
        #[arg(long)]
        lowpass_hz: Option<f64>,
        /// Rotor speed (rpm) of the log: the predictor estimates 1x disturbances.
        #[arg(long, allow_negative_numbers = true)]
        speed_rpm: Option<f64>,
        /// Folder for the orbit plot (measured vs predicted).
        #[arg(long)]
        plot: Option<PathBuf>,
        /// JSON output.
        #[arg(long)]
        json: bool,
    },
    /// Uncertainty identification on the rig (seed Ch. 4).
    #[command(subcommand)]
    Uncertainty(UncertaintyCommand),
    /// Confidence Interval Networks (seed Ch. 4): quantile bounds learned from data.
    #[command(subcommand)]
    Cin(CinCommand),
    /// Run every stage of the study and write the HTML report.
    Reproduce {
        /// Report folder (replaced atomically when the run completes).
        #[arg(long, default_value = "amb-report")]
        out: PathBuf,
        /// Rig config TOML (default: the embedded rigs/mbrotor.toml).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Print a JSON summary of what was written.
        #[arg(long)]
        json: bool,
    },
}

/// `amb model ...`.
#[derive(Subcommand)]
pub enum ModelCommand {
    /// The seed's analytic rigid-rotor model (Eq. 2.1-2.2): A, B, C, D and eigenvalues.
    Analytic {
        /// Rotor speed in rpm (default: the rig's design speed).
        #[arg(long, allow_negative_numbers = true)]
        speed_rpm: Option<f64>,
        /// Rig config TOML (default: the embedded rigs/mbrotor.toml).
        #[arg(long)]
        config: Option<PathBuf>,
        /// JSON output (keys a, b, c, d, dt, eigenvalues as [re, im]).
        #[arg(long)]
        json: bool,
    },
    /// The finite-element rotor: free-free modes, supported modes at speed, reduced plant.
    Fe {
        /// Rig config TOML with an [fe] section (default: the embedded rigs/mbrotor.toml).
        #[arg(long)]
        rotor: Option<PathBuf>,
        /// Target number of shaft elements (default: the config's).
        #[arg(long)]
        elements: Option<usize>,
        /// Rotor speed in rpm for the supported modes and the reduced model (default: design speed).
        #[arg(long, allow_negative_numbers = true)]
        speed_rpm: Option<f64>,
        /// Modes kept in the reduced model (4 = the seed's eighth-order model).
        #[arg(long, default_value_t = 6)]
        modes: usize,
        /// JSON output (free_free_hz, modes, a, b, c, d).
        #[arg(long)]
        json: bool,
    },
}

/// `amb synth ...`.
#[derive(Subcommand)]
pub enum SynthCommand {
    /// H-infinity output-feedback synthesis on a generalized plant JSON
    /// {"A","B1","B2","C1","C2","D11","D12","D21","D22","nmeas","ncon"} (inputs [w; u],
    /// outputs [z; y], u = K y). The controller is always certified before it is written.
    Hinf {
        /// The generalized plant file (e.g. ../shared/problems/p1-amb-mixsyn.json).
        #[arg(long)]
        plant: PathBuf,
        /// Method.
        #[arg(long, value_enum, default_value = "riccati")]
        method: crate::synth_commands::MethodArg,
        /// Relative width of the final gamma bracket.
        #[arg(long, default_value_t = 1e-4)]
        gamma_tol: f64,
        /// Design the controller at gamma_opt (1 + this) (well-conditioned; 0 = at the optimum).
        #[arg(long, default_value_t = 0.01)]
        suboptimality: f64,
        /// Design at this gamma instead (error with the optimum's bracket if not achievable).
        #[arg(long)]
        gamma: Option<f64>,
        /// Write the controller (JSON with its certificate).
        #[arg(long)]
        out: Option<PathBuf>,
        /// JSON output (gamma, gamma_opt, certified_norm, elapsed_s, controller_order, ...).
        #[arg(long)]
        json: bool,
    },
    /// The seed's nominal H-infinity controller (Sec. 3.2, Fig. 3.3) on one design model at
    /// the design speed: synthesis, Tustin discretisation at the rig's sample time, and the
    /// check of the sampled loop on the rig's linearisation (with its computation delay) at
    /// the design speed and at 0, 1000, ..., 10000 rpm (spectral radius, ISO 14839-3 zone).
    /// A controller that destabilises the rig at the design speed is not written.
    Nominal {
        /// Design model.
        #[arg(long, value_enum, default_value = "analytic")]
        model: crate::uncertainty_study::DesignModel,
        /// Weights TOML: wp, win, wdelta as {num = [...], den = [...]} and form =
        /// "additive" | "multiplicative" (default: the documented nominal weights).
        #[arg(long)]
        weights: Option<PathBuf>,
        /// Reduce the controller to this order by balanced truncation (unstable part kept).
        #[arg(long)]
        order: Option<usize>,
        /// Write the rig-ready discrete controller (state-space JSON, u = K y) for
        /// `amb rig run --controller` / `amb rig sweep --controller`.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Rig config TOML (default: the embedded rigs/mbrotor.toml).
        #[arg(long)]
        config: Option<PathBuf>,
        /// JSON output.
        #[arg(long)]
        json: bool,
    },
}

/// `amb lti ...`.
#[derive(Subcommand)]
pub enum LtiCommand {
    /// H-infinity norm of a stable system given as JSON {"a","b","c","d","dt"}.
    Hinfnorm {
        /// The system file.
        #[arg(long)]
        system: PathBuf,
        /// JSON output {"norm", "peak_rad_s"}.
        #[arg(long)]
        json: bool,
    },
    /// Continuous algebraic Riccati equation from JSON {"a","b","q","r"}.
    Care {
        /// The problem file.
        #[arg(long)]
        problem: PathBuf,
        /// JSON output {"x", "residual", "closed_loop_eigenvalues"}.
        #[arg(long)]
        json: bool,
    },
}

/// `amb rig ...`.
#[derive(Subcommand)]
pub enum RigCommand {
    /// One closed-loop run (constant speed or a ramp): SSE per cycle, peak displacement and
    /// ISO 14839-2 zone, RMS current, touchdowns; optional CSV log and orbit plot. With
    /// --excitation-a this is the seed's identification experiment (Sec. 2.3).
    Run {
        /// `pid` (the seed's decentralised PID) or a discrete state-space controller JSON file.
        #[arg(long, default_value = "pid")]
        controller: String,
        /// Rotor speed (rpm); the start speed of a ramp.
        #[arg(long, allow_negative_numbers = true, required_unless_present = "speed_table")]
        speed_rpm: Option<f64>,
        /// Ramp linearly from --speed-rpm to this speed over the run (rpm).
        #[arg(long, allow_negative_numbers = true, conflicts_with = "speed_table")]
        ramp_to_rpm: Option<f64>,
        /// Speed profile as CSV lines `t_s,rpm` (piecewise linear; `#` comments and a header
        /// line allowed); replaces --speed-rpm.
        #[arg(long)]
        speed_table: Option<PathBuf>,
        /// Simulated time (s).
        #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
        duration: f64,
        /// Test mass (g) on the balancing disk at its radius ([virtual_rig]; the seed's robustness test uses 1 g).
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        imbalance_g: f64,
        /// Amplitude (A) of uniform random noise added to every control current (identification excitation).
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        excitation_a: f64,
        /// Write the log as CSV (t, u1..u4, y1..y4 [, r1..r4]; header with units and config hash).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write the orbit of the last cycles as SVG.
        #[arg(long)]
        plot: Option<PathBuf>,
        /// Rig config TOML (default: the embedded rigs/mbrotor.toml).
        #[arg(long)]
        config: Option<PathBuf>,
        /// JSON summary.
        #[arg(long)]
        json: bool,
    },
    /// Speed sweep (seed Sec. 3.3): SSE per cycle per bearing at each speed (Table 3.1),
    /// peak displacement, ISO zone, RMS current, touchdowns; speeds run in parallel and the
    /// result does not depend on the thread count.
    Sweep {
        /// `pid` or a discrete state-space controller JSON file.
        #[arg(long, default_value = "pid")]
        controller: String,
        /// First speed (rpm).
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        from_rpm: f64,
        /// Last speed (rpm).
        #[arg(long, default_value_t = 10000.0, allow_negative_numbers = true)]
        to_rpm: f64,
        /// Speed step (rpm).
        #[arg(long, default_value_t = 500.0, allow_negative_numbers = true)]
        step_rpm: f64,
        /// Test mass (g) on the balancing disk.
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        imbalance_g: f64,
        /// Settling time at each speed before recording (s).
        #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
        settle_s: f64,
        /// Rotor cycles recorded per speed.
        #[arg(long, default_value_t = 20)]
        cycles: usize,
        /// Folder for plots (SSE vs speed, orbits, 3-D orbit vs speed).
        #[arg(long)]
        plot: Option<PathBuf>,
        /// Rig config TOML (default: the embedded rigs/mbrotor.toml).
        #[arg(long)]
        config: Option<PathBuf>,
        /// JSON output (one object per speed).
        #[arg(long)]
        json: bool,
    },
}

/// `amb cin ...`.
#[derive(Subcommand)]
pub enum CinCommand {
    /// Train a CIN bound on CSV columns (RBF network, bilinear cost, optional conformal calibration).
    Train {
        /// CSV file with a header.
        #[arg(long)]
        data: PathBuf,
        /// Input columns, comma separated.
        #[arg(long, value_delimiter = ',', required = true)]
        x: Vec<String>,
        /// Target column.
        #[arg(long)]
        y: String,
        /// Quantile of the bound (above 0.5: upper bound; below: lower bound).
        #[arg(long)]
        quantile: f64,
        /// Train the network at this quantile and calibrate to --quantile (e.g. 0.95 for a 0.999 bound).
        #[arg(long)]
        train_quantile: Option<f64>,
        /// Number of RBF neurons.
        #[arg(long, default_value_t = 12)]
        neurons: usize,
        /// Training method.
        #[arg(long, value_enum, default_value = "batch")]
        method: crate::cin_commands::CinMethod,
        /// Fraction of the data held out for split-conformal calibration (0 = none).
        #[arg(long, default_value_t = 0.0)]
        calibrate: f64,
        /// Seed (centres, split, sample order).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Output model file (JSON).
        #[arg(long)]
        out: PathBuf,
        /// JSON output.
        #[arg(long)]
        json: bool,
    },
    /// Evaluate a CIN on the rows of a CSV file: one `lower,upper` line per row.
    Predict {
        /// CIN model file.
        #[arg(long)]
        model: PathBuf,
        /// CSV file with the model's input columns.
        #[arg(long)]
        data: PathBuf,
        /// JSON output.
        #[arg(long)]
        json: bool,
    },
}

/// `amb uncertainty ...`.
#[derive(Subcommand)]
pub enum UncertaintyCommand {
    /// Repeat the identification experiment, estimate the model error over frequency against a
    /// design model, bound it with a CIN (99.9% by default) and fit W_delta.
    Identify {
        /// Design model the error is measured against.
        #[arg(long, value_enum, default_value = "analytic")]
        model: crate::uncertainty_study::DesignModel,
        /// Identification runs (a quarter is held out to check coverage).
        #[arg(long, default_value_t = 40)]
        runs: usize,
        /// Quantile of the bound.
        #[arg(long, default_value_t = 0.999)]
        quantile: f64,
        /// Order of the fitted W_delta.
        #[arg(long, default_value_t = 3)]
        order: usize,
        /// Error form written to --out.
        #[arg(long, value_enum, default_value = "additive")]
        form: crate::uncertainty_commands::Form,
        /// Write W_delta (SISO state space JSON).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Folder for the plots (seed Figs. 4.3, 4.5, 5.1).
        #[arg(long)]
        plot: Option<PathBuf>,
        /// Rig config TOML (default: the embedded rigs/mbrotor.toml).
        #[arg(long)]
        config: Option<PathBuf>,
        /// JSON output.
        #[arg(long)]
        json: bool,
    },
}
