//! `amb reproduce`: every stage of the study into an HTML report.

use crate::output::{print_json, say, Bar, ConfigOpt, JsonOpt};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

/// `amb reproduce`.
#[derive(Args)]
pub struct ReproduceArgs {
    /// Report folder: created, or replaced when it holds an earlier amb report (anything
    /// else is refused). Written under a temporary name and renamed into place when the run
    /// completes.
    #[arg(long, default_value = "amb-report")]
    out: PathBuf,
    #[command(flatten)]
    config: ConfigOpt,
    /// Print the manifest (stages, files written, headline figures) as JSON.
    #[command(flatten)]
    json: JsonOpt,
}

/// Runs `amb reproduce`.
pub fn reproduce(a: &ReproduceArgs) -> Result<()> {
    let study = a.config.study()?;
    // Interrupted (Ctrl-C, SIGTERM, SIGHUP): remove the partial folder, leave any previous
    // report as it was, and exit 130 as a shell does.
    let out = a.out.clone();
    let _ = ctrlc::set_handler(move || {
        report::files::abandon(&out);
        eprintln!(
            "\ninterrupted: the unfinished report was removed; {} is as it was",
            out.display()
        );
        std::process::exit(130);
    });
    let bar = Bar::new();
    let result = report::reproduce(&study, &a.out, &a.config.label(), &bar);
    bar.done();
    let (manifest, path) = result?;
    if a.json.json {
        return print_json(&manifest);
    }
    let times: Vec<String> = manifest
        .stages
        .iter()
        .map(|s| format!("{} {:.1} s", s.name, s.elapsed_s))
        .collect();
    say(&format!(
        "report written to {}/index.html (stages: {}; total {:.1} s)",
        path.display(),
        times.join(", "),
        manifest.stages.iter().map(|s| s.elapsed_s).sum::<f64>()
    ))
}
