//! The common interface of the reproduce stages.

use crate::error::Result;
use crate::files::ReportDir;
use crate::html::Page;
use serde::Serialize;
use study::Study;

/// Progress of a long run: a front end shows it (the library never prints).
pub trait Progress: Sync {
    /// A step of work starts (a stage, a sweep, a batch of runs), with its size in ticks.
    fn begin(&self, what: &str, ticks: usize);
    /// One tick of the current step is done (may be called from any thread).
    fn tick(&self);
}

/// Progress that shows nothing.
pub struct Quiet;

impl Progress for Quiet {
    fn begin(&self, _: &str, _: usize) {}
    fn tick(&self) {}
}

/// Results a later stage reuses instead of recomputing them.
#[derive(Default)]
pub struct Shared {
    /// The uncertainty identification against every design model (the uncertainty stage's).
    pub uncertainty: Option<study::uncertainty::ModelResults>,
    /// The location-scale bounds the uncertainty stage computed (analytic model).
    pub location_scale: study::uncertainty::ModelResults,
}

/// What a stage works with.
pub struct StageContext<'a> {
    /// The study.
    pub study: &'a Study,
    /// The report folder (records every file written).
    pub dir: &'a ReportDir,
    /// The HTML page.
    pub page: &'a mut Page,
    /// Progress.
    pub progress: &'a dyn Progress,
    /// What earlier stages left for later ones.
    pub shared: &'a mut Shared,
}

/// One stage of `amb reproduce`.
pub trait Stage {
    /// Short name (the manifest's key, e.g. `fe`).
    fn name(&self) -> &'static str;
    /// What it covers, for progress messages.
    fn title(&self) -> &'static str;
    /// Runs the study of the stage, writes its figures and data, adds its section to the
    /// page; returns the headline numbers.
    fn run(&self, cx: &mut StageContext<'_>) -> Result<serde_json::Value>;
}

/// Summary of one stage (for `manifest.json` and `--json`).
#[derive(Debug, Clone, Serialize)]
pub struct StageSummary {
    /// Stage name.
    pub name: String,
    /// Files written, relative to the report folder.
    pub files: Vec<String>,
    /// Headline numbers.
    pub figures: serde_json::Value,
    /// Wall-clock time of the stage (s), for the run's own record: it varies with the
    /// machine and its load, and nothing is decided by it.
    pub elapsed_s: f64,
}
