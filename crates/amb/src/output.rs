//! What every command shares: the rig-config and JSON options, printing, reading JSON files,
//! writing outputs atomically, progress bars, and errors that name the flag.

use anyhow::{Context, Result};
use clap::Args;
use std::io::Write;
use std::path::{Path, PathBuf};
use study::{RigConfig, Study, StudyError};

/// `--config FILE`: the rig description.
#[derive(Args, Debug, Clone)]
pub struct ConfigOpt {
    /// Rig config TOML (default: the embedded rigs/mbrotor.toml).
    #[arg(long, alias = "rotor")]
    pub config: Option<PathBuf>,
}

impl ConfigOpt {
    /// The config, read and checked.
    pub fn load(&self) -> Result<RigConfig> {
        Ok(RigConfig::load(self.config.as_deref())?)
    }

    /// A study on the config's rig.
    pub fn study(&self) -> Result<Study> {
        Ok(Study::new(self.load()?))
    }

    /// How the config is named in reports.
    pub fn label(&self) -> String {
        self.config
            .as_ref()
            .map_or("embedded default rigs/mbrotor.toml".to_string(), |p| {
                p.display().to_string()
            })
    }
}

/// `--json`.
#[derive(Args, Debug, Clone, Copy)]
pub struct JsonOpt {
    /// JSON output on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Prints a value as pretty JSON on stdout.
pub fn print_json<T: serde::Serialize>(v: &T) -> Result<()> {
    say(&serde_json::to_string_pretty(v)?)
}

/// Prints a line on stdout; a closed pipe (`amb ... | head`) ends output quietly.
pub fn say(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    match writeln!(out, "{text}") {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => Ok(other?),
    }
}

/// Reads and parses a JSON file, naming the file in errors.
pub fn read_json<T: serde::de::DeserializeOwned>(path: &Path, what: &str) -> Result<T> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {what} {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("invalid {what} {}", path.display()))
}

/// Writes a file atomically (temp file + rename).
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    Ok(report::files::write_atomic(path, bytes)?)
}

/// Writes pretty JSON to a file atomically.
pub fn write_json<T: serde::Serialize>(path: &Path, v: &T) -> Result<()> {
    write_file(path, serde_json::to_string_pretty(v)?.as_bytes())
}

/// The error as one line: the real cause first, a study option named by its flag.
pub fn describe(e: &anyhow::Error) -> String {
    let study = e
        .downcast_ref::<StudyError>()
        .or_else(|| match e.downcast_ref::<report::ReportError>() {
            Some(report::ReportError::Study(s)) => Some(s),
            _ => None,
        });
    if let Some(StudyError::InvalidArgument { name, value, allowed }) = study {
        return compact_numbers(&format!(
            "invalid --{} {value}: allowed {allowed}",
            name.replace('_', "-")
        ));
    }
    // An option checked by a library crate, named by its field: a bare name (no section, no
    // dot) is the flag's (CIN options, `--elements`); file fields are dotted paths.
    let flag = |field: &str, value: &str, allowed: &str| {
        field.chars().all(|c| c.is_ascii_lowercase() || c == '_').then(|| {
            compact_numbers(&format!(
                "invalid --{} {value}: allowed {allowed}",
                field.replace('_', "-")
            ))
        })
    };
    // (Directly or inside a study error: `#[error(transparent)]` hides it from the chain.)
    let cin = e.downcast_ref::<uncertainty::UncertaintyError>().or(match study {
        Some(StudyError::Uncertainty(u)) => Some(u),
        _ => None,
    });
    if let Some(uncertainty::UncertaintyError::InvalidParameter { field, value, allowed }) = cin {
        if let Some(t) = flag(field, value, allowed) {
            return t;
        }
    }
    let fe = e.downcast_ref::<rotor::RotorError>().or(match study {
        Some(StudyError::Rotor(r)) => Some(r),
        _ => None,
    });
    if let Some(rotor::RotorError::InvalidParameter { field, value, allowed }) = fe {
        if let Some(t) = flag(field, value, allowed) {
            return t;
        }
    }
    compact_numbers(&format!("{e:#}"))
}

/// One line with long numbers in short form: `1e308` for the 309 digits Rust's `Display`
/// writes for it (values given by the user are echoed in errors). Whitespace is collapsed.
pub fn compact_numbers(text: &str) -> String {
    text.split_whitespace()
        .map(|word| {
            // A number with trailing punctuation (`= 1e308:`) keeps the punctuation.
            let core = word.trim_end_matches([':', ',', ';', ')', '.']);
            let tail = &word[core.len()..];
            let lead = core.len() - core.trim_start_matches(['(', '[']).len();
            let (head, num) = core.split_at(lead);
            match num.parse::<f64>() {
                Ok(v)
                    if v.is_finite()
                        && num.len() > 16
                        && num.bytes().all(|b| b.is_ascii_digit() || b"-+.".contains(&b)) =>
                {
                    format!("{head}{}{tail}", short(v))
                }
                _ => word.to_string(),
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// A number in at most 7 significant digits: plain when moderate, else in exponent form.
pub fn short(v: f64) -> String {
    if v == 0.0 || (1e-4..1e7).contains(&v.abs()) {
        format!("{}", (v * 1e6).round() / 1e6)
    } else {
        let t = format!("{v:.6e}");
        let (m, e) = t.split_once('e').unwrap_or((&t, "0"));
        let m = if m.contains('.') {
            m.trim_end_matches('0').trim_end_matches('.')
        } else {
            m
        };
        format!("{m}e{e}")
    }
}

/// A progress bar on stderr (hidden when stderr is not a terminal).
pub struct Bar(indicatif::ProgressBar);

impl Default for Bar {
    fn default() -> Self {
        Self::new()
    }
}

impl Bar {
    /// A bar with nothing to show yet.
    pub fn new() -> Self {
        let bar = indicatif::ProgressBar::new(0);
        bar.set_style(
            indicatif::ProgressStyle::with_template("{spinner} {msg} {bar:30} {pos}/{len}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar.enable_steady_tick(std::time::Duration::from_millis(200));
        Bar(bar)
    }

    /// A spinner with a message, for work of unknown length.
    pub fn spinner(msg: &str) -> Self {
        let b = Self::new();
        report::Progress::begin(&b, msg, 0);
        b
    }

    /// Clears the bar.
    pub fn done(self) {
        self.0.finish_and_clear();
    }
}

impl report::Progress for Bar {
    fn begin(&self, what: &str, ticks: usize) {
        self.0.set_message(what.to_string());
        self.0.set_length(ticks as u64);
        self.0.set_position(0);
    }

    fn tick(&self) {
        self.0.inc(1);
    }
}
