//! `amb reproduce`: runs every stage of the study and writes the report folder (`index.html`,
//! figures, data, `manifest.json`). The folder appears only when the whole run succeeded
//! ([`crate::files::ReportDir`]).

use crate::error::Result;
use crate::files::{ReportDir, MANIFEST};
use crate::html::Page;
use crate::stage::{Progress, Shared, StageContext, StageSummary};
use serde::Serialize;
use std::path::{Path, PathBuf};
use study::Study;

/// `manifest.json`: what a complete run wrote.
#[derive(Debug, Clone, Serialize)]
pub struct Manifest {
    /// amb's version.
    pub amb_version: &'static str,
    /// The rig's name.
    pub rig: String,
    /// Every stage's summary.
    pub stages: Vec<StageSummary>,
    /// True: only complete runs write a manifest.
    pub complete: bool,
}

/// Runs the study into `out` (replacing an earlier amb report there); `config_label` names
/// the rig config in the report. Returns the manifest and the report's path.
pub fn reproduce(
    study: &Study,
    out: &Path,
    config_label: &str,
    progress: &dyn Progress,
) -> Result<(Manifest, PathBuf)> {
    let cfg = study.config();
    let dir = ReportDir::create(out)?;
    let mut page = Page::new(&format!("amb reproduce — {}", cfg.rig.name));
    page.para(&format!(
        "Rig config: {config_label}. Design speed {} rpm, speed range 0-{} rpm, controller sample time {} s.",
        cfg.rig.design_speed_rpm, cfg.rig.max_speed_rpm, cfg.rig.sample_time_s
    ));
    let mut stages = Vec::new();
    let mut shared = Shared::default();
    for stage in crate::stages::all() {
        progress.begin(stage.title(), 0);
        let mut cx = StageContext {
            study,
            dir: &dir,
            page: &mut page,
            progress,
            shared: &mut shared,
        };
        let t0 = std::time::Instant::now();
        let figures = stage.run(&mut cx)?;
        stages.push(StageSummary {
            name: stage.name().to_string(),
            files: dir.take_written(),
            figures,
            elapsed_s: t0.elapsed().as_secs_f64(),
        });
    }
    dir.write("index.html", page.html().as_bytes())?;
    let manifest = Manifest {
        amb_version: env!("CARGO_PKG_VERSION"),
        rig: cfg.rig.name.clone(),
        stages,
        complete: true,
    };
    dir.write(MANIFEST, serde_json::to_string_pretty(&manifest)?.as_bytes())?;
    let path = dir.finish()?;
    Ok((manifest, path))
}
