//! The identification stage of `amb reproduce` (seed Sec. 2.3, Eq. 2.22, Table 2.2, Figs.
//! 3.1-3.2): the eighth-order model from the rig's identification experiment, its
//! eigenvalues against the rig's true linearisation, k-step-ahead validation of the
//! analytic, FE and identified models on held-out data, the model comparison table and a
//! singular-value overlay of the three models and the rig.

use crate::config::RigConfig;
use crate::ident_commands::orbit_panel;
use crate::output::ReportDir;
use crate::plot::{line_panels_svg, Panel, Series};
use crate::report::Report;
use crate::reproduce::StageSummary;
use crate::reproduce_rig::identification_run;
use crate::rig_commands::plant;
use anyhow::Result;
use ident::arx::Disturbances;
use ident::data::IoData;
use ident::realize::{continuous_poles, identify, lowpass, IdentOptions};
use ident::validate::predict;
use lti::{Complex64, StateSpace};
use rotor::rpm_to_rad_s;
use std::f64::consts::PI;

/// Samples used for estimation; the rest of the record validates.
const TRAIN: usize = 20_000;
/// Validation band (Hz): both signals low-passed here (the eighth-order models hold no
/// dynamics above it; the plant between the filtered signals is unchanged).
const VALIDATION_LOWPASS_HZ: f64 = 400.0;

fn hz(z: &Complex64) -> f64 {
    z.norm() / (2.0 * PI)
}

/// Unstable poles (Hz, ascending) and the lowest lightly damped pair (Hz) of a model.
fn signature(poles: &[Complex64]) -> (Vec<f64>, Option<f64>) {
    // Undamped design models put the bending pair on the axis: "unstable" needs a real part
    // above rounding.
    let tol = |z: &Complex64| 1e-6 * z.norm();
    let mut un: Vec<f64> = poles.iter().filter(|z| z.re > tol(z)).map(hz).collect();
    un.sort_by(f64::total_cmp);
    let bend = poles
        .iter()
        .filter(|z| z.im > 0.0 && z.re <= tol(z) && z.re.abs() < 0.2 * z.norm())
        .map(hz)
        .fold(None, |m: Option<f64>, f| Some(m.map_or(f, |m| m.min(f))));
    (un, bend)
}

/// Runs the stage.
pub fn ident_stage(cfg: &RigConfig, dir: &ReportDir, report: &mut Report) -> Result<StageSummary> {
    let dt = cfg.rig.sample_time_s;
    let w = rpm_to_rad_s(cfg.rig.design_speed_rpm);
    let sync = Some(cfg.rig.design_speed_rpm / 60.0);
    let plant = plant(cfg)?;
    let run = identification_run(cfg, &plant)?;
    let data = IoData::new(dt, run.actuators, run.sensors, run.u, run.y)?;
    let (train, test) = (data.slice(0, TRAIN), data.slice(TRAIN, data.len()));
    let opt = IdentOptions {
        disturbances: Disturbances {
            offset: true,
            sync_hz: sync,
        },
        ..IdentOptions::default()
    };
    let id = identify(&train, &opt)?;
    dir.write(
        "ident/sysid_model.json",
        serde_json::to_string_pretty(&id.reduced)?.as_bytes(),
    )?;
    let mut files = vec!["ident/sysid_model.json".to_string()];
    report.heading("4. System identification (seed Sec. 2.3, Eq. 2.17-2.23, Table 2.2, Figs. 3.1-3.2)");
    report.para(&format!(
        "Data: the rig stage's identification experiment ({} samples; the first {TRAIN} estimate, the rest validate). Method: both signals through the same 4th-order Butterworth anti-alias filter and decimated by {}, MIMO ARX p = q = {} by batch least squares (QR) with an offset and once-per-revolution ({:.0} Hz) terms in the regression, realised in observable canonical form, modal truncation to the {} lowest-frequency modes with the unstable poles kept, inverse-ZOH to continuous time, sampled again at {dt} s with an input delay of {} samples chosen by the 10-step prediction error on the estimation data. Why: at 10 kHz the regressors are nearly collinear and 0.1 um of sensor noise biases the unstable poles by up to 40%; the deterministic terms absorb the gravity offset, unbalance response and runout exactly; balanced truncation would keep the lightly damped 92-100 Hz bending pair instead of the stable rigid-body poles (crates/ident/src/realize.rs); the delay restores the lag of the discarded fast dynamics (amplifier, sensor, computation delay).",
        data.len(), opt.decimation, opt.orders.p, sync.unwrap_or(0.0), opt.order, id.input_delay_samples
    ));
    let truth = plant.linearisation(w)?;
    let fe_rotor = rotor::fe::FeRotor::new(&cfg.fe)?;
    let fe_model = rotor::reduction::ReducedPlant::new(&fe_rotor, rotor::reduction::DEFAULT_MODES)?.state_space(w)?;
    let analytic = rotor::AnalyticModel::new(&cfg.analytic)?.state_space(w)?;
    let sys_poles = continuous_poles(&id)?;
    let rows: Vec<Vec<String>> = sys_poles
        .iter()
        .map(|z| vec![format!("{:.1}", z.re), format!("{:+.1}", z.im)])
        .collect();
    report.table("Eigenvalues of the identified eighth-order model (s-plane, rad/s; compare seed Eq. 2.22: -30.8 +- 670i, -315, -317, -325, 323, 324, 332)", &["Re", "Im"], &rows);
    // Table 2.2.
    let sig = |p: &[Complex64]| signature(p);
    let (t_un, t_bend) = sig(&lti::analysis::poles(&truth)?);
    let (a_un, a_bend) = sig(&lti::analysis::poles(&analytic)?);
    let (f_un, f_bend) = sig(&lti::analysis::poles(&fe_model)?);
    let (s_un, s_bend) = sig(&sys_poles);
    let rig_rotor = rotor::fe::FeRotor::with_elements(&cfg.fe, cfg.virtual_rig.fe_elements)?;
    let impact = rotor::modal::free_free_hz(&rig_rotor)?.into_iter().find(|&f| f > 1.0);
    let fmt = |v: &[f64]| v.iter().map(|f| format!("{f:.1}")).collect::<Vec<_>>().join(" / ");
    let opt_hz = |v: Option<f64>| v.map_or("-".to_string(), |f| format!("{f:.1}"));
    report.table(
        "Table 2.2 on the rig: natural frequencies by model (Hz). 'Impact test' = the rig's fine-mesh free-free FE (nominal geometry); 'rig' = the rig's true linearisation as built at the design speed. Actuator frequency = the unstable poles; first bending = the lowest lightly damped pair of the levitated (uncontrolled) rotor.",
        &["", "impact test", "analytic", "FE", "SysId", "rig (true)"],
        &[
            vec!["rigid body".into(), "0".into(), "0".into(), "0".into(), "0".into(), "0".into()],
            vec!["actuator frequency".into(), "-".into(), fmt(&a_un), fmt(&f_un), fmt(&s_un), fmt(&t_un)],
            vec!["first bending".into(), opt_hz(impact), opt_hz(a_bend), opt_hz(f_bend), opt_hz(s_bend), opt_hz(t_bend)],
        ],
    );
    report.para("The seed's Table 2.2 printed the actuator frequency as 55.9 (analytic), 50.6 (FEA), 52.8 (SysId) Hz; its bending row is cut off. Here the rig is built from the FE description, so FE and rig agree closely by construction (the as-built deviations are the difference), and the analytic rigid-body model shares the rig's mass and inertia.");
    // k-step validation.
    let test_f = lowpass(&test, VALIDATION_LOWPASS_HZ, 1)?;
    let noise = ident::validate::PredictorNoise::for_data(&test_f, sync);
    let zoh = |m: &StateSpace| lti::discretize::c2d(m, dt, lti::discretize::Discretization::Zoh);
    let rig_delay = cfg.virtual_rig.delay_samples;
    let sysid_name = format!("SysId (8 states, {}-sample input delay)", id.input_delay_samples);
    let models: Vec<(String, StateSpace)> = vec![
        ("analytic".into(), zoh(&analytic)?),
        (
            format!("analytic + the rig's {rig_delay}-sample computation delay"),
            lti::discretize::input_delay(&zoh(&analytic)?, rig_delay)?,
        ),
        ("FE (12 states)".into(), zoh(&fe_model)?),
        (sysid_name.clone(), id.reduced.clone()),
        (
            "rig linearisation (true)".into(),
            plant.sampled_linearisation(w, dt, rig_delay)?,
        ),
    ];
    let mut rows = Vec::new();
    let mut json_fit = serde_json::Map::new();
    let mut sysid_preds = Vec::new();
    let mut k10 = Vec::new();
    for (name, m) in &models {
        let p10 = predict(m, &test_f, 10, &noise)?;
        let p20 = predict(m, &test_f, 20, &noise)?;
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        rows.push(vec![
            name.to_string(),
            p10.nrmse
                .iter()
                .map(|v| format!("{v:.3}"))
                .collect::<Vec<_>>()
                .join(" "),
            format!("{:.3}", mean(&p10.nrmse)),
            p20.nrmse
                .iter()
                .map(|v| format!("{v:.3}"))
                .collect::<Vec<_>>()
                .join(" "),
            format!("{:.3}", mean(&p20.nrmse)),
        ]);
        json_fit.insert(
            name.to_string(),
            serde_json::json!({"k10": mean(&p10.nrmse), "k20": mean(&p20.nrmse)}),
        );
        k10.push(mean(&p10.nrmse));
        if name.starts_with("SysId") || *name == "analytic" {
            sysid_preds.push((name.to_string(), p10, p20));
        }
    }
    report.table(&format!("k-step-ahead prediction on held-out data (NRMSE per output A x, B x, A y, B y and mean; both signals low-passed at {VALIDATION_LOWPASS_HZ} Hz; Kalman predictor with the same noise and 1x-disturbance assumptions for every model)"), &["model", "k = 10", "mean", "k = 20", "mean"], &rows);
    let (an, an_d, fe, sy, tr) = (k10[0], k10[1], k10[2], k10[3], k10[4]);
    let verdict = if sy < an && sy < fe {
        "holds on this rig"
    } else {
        "does not hold on this rig"
    };
    report.para(&format!(
        "Finding: the seed reports that the identified model tracks better than the analytic one; this {verdict}. Mean k = 10 NRMSE: SysId {sy:.3}, analytic {an:.3}, FE {fe:.3}, rig linearisation {tr:.3}. Part of the gain is the lag the identified model carries and the analytic one does not: with the rig's computation delay added the analytic model reaches {an_d:.3}. The unstable poles, which matter for control, are compared in Table 2.2 above."
    ));
    for (name, p10, p20) in &sysid_preds {
        let tag = if name == "analytic" { "analytic" } else { "sysid" };
        let panels = vec![
            orbit_panel(&format!("{name}, sensor A"), &test_f, &[p10, p20], 0, 2, 600),
            orbit_panel(&format!("{name}, sensor B"), &test_f, &[p10, p20], 1, 3, 600),
        ];
        let f = format!("ident/prediction_orbits_{tag}.svg");
        line_panels_svg(&dir.file(&f)?, &panels, 1100, 520)?;
        report.figure(&f, &format!("Measured orbit vs 10- and 20-step-ahead predictions, {name} model (seed Figs. 3.1-3.2), last 0.06 s of the validation data."));
        files.push(f);
    }
    // Singular values of the three models and the rig.
    let freqs = lti::freq::logspace(0.0, 3.0, 200);
    let omegas: Vec<f64> = freqs.iter().map(|f| 2.0 * PI * f).collect();
    let mut series = Vec::new();
    for (name, m) in [
        ("analytic", &analytic),
        ("FE", &fe_model),
        ("SysId", &id.continuous),
        ("rig (true)", &truth),
    ] {
        let s = lti::freq::sigma(m, &omegas)?;
        series.push(Series {
            label: name.to_string(),
            points: freqs
                .iter()
                .zip(&s)
                .map(|(f, sv)| (f.log10(), 20.0 * sv[0].log10()))
                .collect(),
        });
    }
    let f = "ident/sigma_overlay.svg";
    line_panels_svg(
        &dir.file(f)?,
        &[Panel {
            title: "Largest singular value, currents to displacements".into(),
            x_label: "log10 frequency (Hz)".into(),
            y_label: "dB (m/A)".into(),
            series,
        }],
        900,
        500,
    )?;
    report.figure(f, "Largest singular value of the analytic, FE and identified models and of the rig's true linearisation at the design speed.");
    files.push(f.to_string());
    Ok(StageSummary {
        name: "ident".into(),
        files,
        figures: serde_json::json!({
            "sysid_unstable_poles_hz": s_un,
            "rig_unstable_poles_hz": t_un,
            "analytic_unstable_poles_hz": a_un,
            "fe_unstable_poles_hz": f_un,
            "k_step_mean_nrmse": json_fit,
            "sysid_input_delay_samples": id.input_delay_samples,
        }),
    })
}
