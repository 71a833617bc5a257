//! `amb rig run`: one run of the rig, its summary, plots and the rate check of a
//! rate-bounded controller.

use super::{controller_spec, RunArgs};
use crate::output::{print_json, say, write_file, Bar};
use anyhow::{Context, Result};
use serde::Serialize;
use study::experiments::{orbit_plot_samples, read_speed_table, run_once, RunRequest};

/// The speed profile's rate against a rate-bounded controller's design bound (issue 17: a
/// rate above the bound is logged, never silently run).
#[derive(Serialize, Clone, Copy)]
struct RateCheck {
    /// Largest rate of change of the speed over the run (rad/s^2).
    profile_max_rate_rad_s2: f64,
    /// The controller's design bound (rad/s^2), if it has one.
    rate_bound_rad_s2: Option<f64>,
    /// Whether the run's speed changes faster than the bound.
    rate_bound_exceeded: bool,
}

impl RateCheck {
    fn new(bound: Option<f64>, max_rate: f64) -> Self {
        RateCheck {
            profile_max_rate_rad_s2: max_rate,
            rate_bound_rad_s2: bound,
            // 1e-9 relative: a ramp at exactly the bound is inside it.
            rate_bound_exceeded: bound.is_some_and(|b| max_rate > b * (1.0 + 1e-9)),
        }
    }
}

/// `amb rig run --json`: the run's summary and the rate check.
#[derive(Serialize)]
struct RunOut<'a> {
    #[serde(flatten)]
    summary: &'a study::experiments::RunSummary,
    #[serde(flatten)]
    rate: RateCheck,
}

pub(super) fn run(a: &RunArgs) -> Result<()> {
    let study = a.config.study()?;
    let cfg = study.config();
    let ramp_to = crate::commands::rpm_of(a.ramp_to_rpm, a.ramp_to_rad_s);
    let profile = match (&a.speed_table, crate::commands::rpm_of(a.speed_rpm, a.speed_rad_s)) {
        (Some(path), _) => read_speed_table(path)?,
        (None, Some(rpm)) => RunRequest::speeds(cfg, rpm, ramp_to, a.duration)?,
        (None, None) => anyhow::bail!("give --speed-rpm, --speed-rad-s or --speed-table"),
    };
    let max_rate = profile.max_rate_rad_s2();
    let req = RunRequest {
        profile,
        duration_s: a.duration,
        test_mass_g: a.imbalance_g,
        excitation_a: a.excitation_a,
        stream: a.stream,
    };
    let controller = controller_spec(&a.controller, cfg).with_context(|| format!("--controller {}", a.controller))?;
    let bar = Bar::spinner(&format!("simulating {} s on the virtual rig", a.duration));
    let result = run_once(cfg, study.plant()?, &controller, &req);
    bar.done();
    let (log, _spec, summary) = result?;
    let rate = RateCheck::new(controller.rate_bound_rad_s2(), max_rate);
    if let Some(path) = &a.out {
        let comment = vec![format!(
            "speed {} rpm at t = 0, {} rpm at the end; duration {} s; test mass {} g; excitation {} A; noise stream {}",
            summary.from_rpm, summary.to_rpm, a.duration, a.imbalance_g, a.excitation_a, a.stream
        )];
        write_file(path, rig::log::to_csv(&log, &summary.config_hash, &comment)?.as_bytes())?;
    }
    if let Some(path) = &a.plot {
        let orbits = rig::metrics::orbit(&log, orbit_plot_samples(&log, summary.to_rpm));
        let sensors: Vec<String> = cfg.fe.sensors.iter().map(|s| s.name.clone()).collect();
        report::figures::run_orbit_svg(path, &sensors, &orbits, &format!("{} rpm", summary.to_rpm))?;
    }
    if let Some(stop) = &summary.stopped {
        // A run that stopped (diverged, non-finite command) has no metrics to report; its log
        // up to the stop is kept.
        if a.json.json {
            print_json(&RunOut {
                summary: &summary,
                rate,
            })?;
        }
        anyhow::bail!(
            "the run stopped after {} samples ({:.4} s): {stop}{}",
            summary.samples,
            summary.samples as f64 * log.dt,
            a.out
                .as_ref()
                .map_or(String::new(), |p| format!("; the log up to then is in {}", p.display()))
        );
    }
    if a.json.json {
        return print_json(&RunOut {
            summary: &summary,
            rate,
        });
    }
    let mut t = format!(
        "{} samples ({:.3} s); second half: peak radial displacement {:.3e} m (ISO 14839-2 zone {:?}), RMS control \
         current {:.3e} A",
        summary.samples,
        summary.samples as f64 * log.dt,
        summary.peak_radius_m,
        summary.iso_14839_2_zone,
        summary.rms_current_a
    );
    if let (Some(per), Some(sum)) = (&summary.sse_per_cycle_m2, summary.sse_per_cycle_sum_m2) {
        let per: Vec<String> = per.iter().map(|v| format!("{v:.3e}")).collect();
        t += &format!(
            "\nSSE per cycle (seed Eq. 3.3): [{}] m^2 per bearing, {sum:.3e} m^2 total",
            per.join(", ")
        );
    }
    if let Some(bound) = rate.rate_bound_rad_s2.filter(|_| rate.rate_bound_exceeded) {
        t += &format!(
            "\nRATE BOUND EXCEEDED: the speed changes at up to {max_rate:.0} rad/s^2, the controller's \
             guarantee covers {bound:.0} rad/s^2"
        );
    }
    if let Some(td) = summary.touchdowns.first() {
        t += &format!(
            "\nTOUCHDOWN: {} contact events, first at t = {:.4} s at bearing {} (radius {:.3e} m); in contact \
                during {} \
             samples",
            summary.touchdowns.len(),
            td.t_s,
            td.actuator,
            td.peak_radius_m,
            summary.contact_samples
        );
    }
    say(&t)
}
