//! What a rig run is asked to do and what it returns: the run's specification, its stop
//! reasons, touchdowns and logs.

use crate::profile::{SpeedProfile, Unbalance};

/// What one run does.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSpec {
    /// Rotor speed over time.
    pub profile: SpeedProfile,
    /// Simulated time (s).
    pub duration_s: f64,
    /// Unbalances (residual and test masses).
    pub unbalance: Vec<Unbalance>,
    /// Amplitude (A) of uniform noise in `[-a, a]` added to every control current (the
    /// seed's identification excitation, Sec. 2.3); 0 = none.
    pub excitation_a: f64,
    /// Noise stream: runs with different streams of the same seed draw independent noise.
    pub stream: u64,
}

impl RunSpec {
    /// A run at constant speed without unbalance or excitation.
    pub fn constant(rpm: f64, duration_s: f64) -> Self {
        RunSpec {
            profile: SpeedProfile::Constant(rpm),
            duration_s,
            unbalance: Vec::new(),
            excitation_a: 0.0,
            stream: 0,
        }
    }
}

/// The rotor entered a touchdown bearing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Touchdown {
    /// Time of first contact (s).
    pub t_s: f64,
    /// Actuator (touchdown bearing) index.
    pub actuator: usize,
    /// Largest radial displacement during this contact (m).
    pub peak_radius_m: f64,
}

/// Why a run ended before its duration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stop {
    /// The rotor left the air gap or the state became non-finite.
    Diverged {
        /// Time (s).
        t_s: f64,
        /// Actuator index.
        actuator: usize,
        /// Radial displacement reached (m), possibly non-finite.
        radius_m: f64,
    },
    /// The controller wrote a non-finite command, or one beyond [`DIVERGED_COMMAND_FACTOR`]
    /// times the amplifier limit (its state diverged; the amplifier would saturate, but the
    /// controller's numbers are no longer meaningful).
    ControllerOutput {
        /// Time (s).
        t_s: f64,
        /// Command channel.
        channel: usize,
        /// The command (A), possibly non-finite.
        value_a: f64,
    },
}

impl std::fmt::Display for Stop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Stop::Diverged {
                t_s,
                actuator,
                radius_m,
            } => write!(
                f,
                "diverged at t = {t_s:.4} s: radial \
                displacement {radius_m:.3e} m at actuator {actuator} left the air gap"
            ),
            Stop::ControllerOutput { t_s, channel, value_a } if value_a.is_finite() => write!(
                f,
                "the controller diverged: command {value_a:.3e} A on channel {channel} at t = {t_s:.4} s \
                 (beyond {DIVERGED_COMMAND_FACTOR:.0e} times the amplifier limit)"
            ),
            Stop::ControllerOutput { t_s, channel, .. } => write!(
                f,
                "the controller diverged: non-finite command on channel \
                {channel} at t = {t_s:.4} s"
            ),
        }
    }
}

/// A command beyond this many times the amplifier limit stops the run as diverged.
pub const DIVERGED_COMMAND_FACTOR: f64 = 1e6;

/// Most touchdown events kept per run (a rotor resting on its touchdown bearings bounces
/// indefinitely; the count goes on in [`RunResult::contact_samples`]).
pub const MAX_TOUCHDOWN_EVENTS: usize = 1000;

/// Logged result of a run: control-rate samples up to the end or the stop.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// Sample time (s).
    pub dt: f64,
    /// Sensor channels per sample.
    pub sensors: usize,
    /// Command channels per sample.
    pub actuators: usize,
    /// Sensor readings, sample-major `[s1 x, s2 x, .., s1 y, ..]` per sample (m).
    pub y: Vec<f64>,
    /// Control currents sent to the amplifiers (controller output plus excitation, before
    /// the delay and the gravity feed-forward), sample-major (A).
    pub u: Vec<f64>,
    /// The excitation part of `u` (empty without excitation).
    pub excitation: Vec<f64>,
    /// Speed at each sample (rpm).
    pub rpm: Vec<f64>,
    /// Touchdown events (first [`MAX_TOUCHDOWN_EVENTS`]).
    pub touchdowns: Vec<Touchdown>,
    /// Control periods during which some journal touched its touchdown bearing.
    pub contact_samples: usize,
    /// Why the run ended early, if it did (the data up to then are kept).
    pub stop: Option<Stop>,
}

impl RunResult {
    /// Number of logged samples.
    pub fn samples(&self) -> usize {
        self.y.len() / self.sensors.max(1)
    }
    /// Whether the run completed without contact.
    pub fn levitated(&self) -> bool {
        self.stop.is_none() && self.touchdowns.is_empty()
    }
}
