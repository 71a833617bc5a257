//! Stage 4: system identification (seed Sec. 2.3, Eq. 2.22, Table 2.2, Figs. 3.1-3.2).

use crate::error::Result;
use crate::figures::orbit_panel;
use crate::plot::{line_panels_svg, Panel, Series};
use crate::stage::{Stage, StageContext};
use crate::tables::list_1;
use study::experiments::ID_ESTIMATION_SAMPLES;
use study::identification::{run, Validated, VALIDATION_LOWPASS_HZ};
use study::DesignModel;

/// The stage.
pub struct Ident;

fn nrmse_text(v: &[f64]) -> String {
    v.iter().map(|x| format!("{x:.3}")).collect::<Vec<_>>().join(" ")
}

impl Stage for Ident {
    fn name(&self) -> &'static str {
        "ident"
    }

    fn title(&self) -> &'static str {
        "system identification"
    }

    fn run(&self, cx: &mut StageContext<'_>) -> Result<serde_json::Value> {
        let study = cx.study;
        let cfg = study.config();
        let dt = cfg.rig.sample_time_s;
        let s = run(study)?;
        let opt = study.ident_options();
        cx.dir.write(
            "ident/sysid_model.json",
            serde_json::to_string_pretty(&s.model)?.as_bytes(),
        )?;
        let page = &mut *cx.page;
        page.heading("4. System identification (seed Sec. 2.3, Eq. 2.17-2.23, Table 2.2, Figs. 3.1-3.2)");
        page.para(&format!(
            "Data: the rig stage's identification experiment ({} samples; the first {ID_ESTIMATION_SAMPLES} estimate, \
             the rest validate). Method: both signals through the same 4th-order Butterworth anti-alias filter and \
             decimated by {}, MIMO ARX p = q = {} by batch least squares (QR) with an offset and \
             once-per-revolution ({:.0} Hz) terms in the regression, realised in observable canonical form, modal \
             truncation to the {} lowest-frequency modes with the unstable poles kept, inverse-ZOH to continuous \
             time, sampled again at {dt} s with an input delay of {} samples chosen by the 10-step prediction error \
             on the estimation data. Why: at 10 kHz the regressors are nearly collinear and 0.1 um of sensor noise \
             biases the unstable poles by up to 40%; the deterministic terms absorb the gravity offset, unbalance \
             response and runout exactly; the order (12) holds the four rigid-body modes and the first bending mode's \
             forward and backward pairs that the data resolve (order 8 keeps the rigid-body part only; \
             crates/ident/src/realize.rs); the delay restores the lag of the \
             discarded fast dynamics (amplifier, sensor, computation delay). This model is the SysId design model of \
             every later stage.",
            s.samples,
            opt.decimation,
            opt.orders.p,
            opt.disturbances.sync_hz.unwrap_or(0.0),
            opt.order,
            s.input_delay_samples
        ));
        let fmt = |z: Option<&lti::Complex64>| z.map_or(String::new(), |z| format!("{:.1} {:+.1}i", z.re, z.im));
        let rows: Vec<Vec<String>> = (0..s.poles.len().max(s.truth_poles.len()))
            .map(|k| vec![fmt(s.poles.get(k)), fmt(s.truth_poles.get(k))])
            .collect();
        page.table(
            "Eigenvalues of the identified model beside the rig's exact linearisation at the design speed (s-plane, \
             rad/s, below 2 kHz; compare seed Eq. 2.22: -30.8 +- 670i, -315, -317, -325, 323, 324, 332)",
            &["identified", "rig (exact)"],
            &rows,
        );
        let order = [
            Validated::Design(DesignModel::Analytic),
            Validated::Design(DesignModel::Fe),
            Validated::Design(DesignModel::SysId),
            Validated::RigTruth,
        ];
        let sig = |m: Validated| s.signature(m).cloned().unwrap_or_default();
        let opt_hz = |v: Option<f64>| v.map_or("-".to_string(), |f| format!("{f:.1}"));
        let mut actuator = vec!["actuator frequency".to_string(), "-".to_string()];
        let mut bending = vec!["first bending".to_string(), opt_hz(s.impact_first_bending_hz)];
        for m in order {
            actuator.push(list_1(&sig(m).unstable_hz));
            bending.push(opt_hz(sig(m).first_bending_hz));
        }
        page.table(
            "Table 2.2 on the rig: natural frequencies by model (Hz). 'Impact test' = the rig's fine-mesh free-free \
             FE (nominal geometry); 'rig' = the rig's true linearisation as built at the design speed. Actuator \
             frequency = the unstable poles; first bending = the lowest lightly damped pair of the levitated \
             (uncontrolled) rotor.",
            &["", "impact test", "analytic", "FE", "SysId", "rig (true)"],
            &[
                vec![
                    "rigid body".into(),
                    "0".into(),
                    "0".into(),
                    "0".into(),
                    "0".into(),
                    "0".into(),
                ],
                actuator,
                bending,
            ],
        );
        page.para(
            "The seed's Table 2.2 printed the actuator frequency as 55.9 (analytic), 50.6 (FEA), 52.8 (SysId) Hz; its \
             bending row is cut off. Here the rig is built from the FE description, so FE and rig agree closely by \
             construction (the as-built deviations are the difference); the analytic model keeps the seed's printed \
             parameters, whose stiffness, inertia and bearing distances differ from the calibrated reconstruction's \
             (the seed found it the least accurate model). The rig's and the identified model's first bending row is \
             the lower (backward-whirl) pair; the pair nearest the seed's 670 rad/s is the upper one (eigenvalue \
             table above).",
        );
        let rows: Vec<Vec<String>> = s
            .validation
            .iter()
            .map(|r| {
                vec![
                    r.label.clone(),
                    nrmse_text(&r.nrmse[0]),
                    format!("{:.3}", r.mean(0)),
                    nrmse_text(&r.nrmse[1]),
                    format!("{:.3}", r.mean(1)),
                ]
            })
            .collect();
        page.table(
            &format!(
                "k-step-ahead prediction on held-out data (NRMSE per output A x, B x, A y, B y and mean; both \
                 signals low-passed at {VALIDATION_LOWPASS_HZ} Hz; Kalman predictor with the same noise and \
                 1x-disturbance assumptions for every model)"
            ),
            &["model", "k = 10", "mean", "k = 20", "mean"],
            &rows,
        );
        let k10 = |m: Validated| s.row(m).map_or(f64::NAN, |r| r.mean(0));
        let (an, an_d, fe, sy, tr) = (
            k10(Validated::Design(DesignModel::Analytic)),
            k10(Validated::AnalyticWithDelay),
            k10(Validated::Design(DesignModel::Fe)),
            k10(Validated::Design(DesignModel::SysId)),
            k10(Validated::RigTruth),
        );
        let verdict = if sy < an && sy < fe {
            "holds on this rig"
        } else {
            "does not hold on this rig"
        };
        page.para(&format!(
            "Finding: the seed reports that the identified model tracks better than the analytic one; this {verdict}. \
             Mean k = 10 NRMSE: SysId {sy:.3}, analytic {an:.3}, FE {fe:.3}, rig linearisation {tr:.3}. Part of the \
             gain is the lag the identified model carries and the analytic one does not: with the rig's computation \
             delay added the analytic model reaches {an_d:.3}. The unstable poles, which matter for control, are \
             compared in Table 2.2 above."
        ));
        for (m, tag) in [
            (Validated::Design(DesignModel::Analytic), "analytic"),
            (Validated::Design(DesignModel::SysId), "sysid"),
        ] {
            let Some(r) = s.row(m) else { continue };
            let preds: Vec<_> = r.predictions.iter().collect();
            let data = &s.validation_data;
            let panels = vec![
                orbit_panel(&format!("{}, sensor A", r.label), data, &preds, 0, 2, 600),
                orbit_panel(&format!("{}, sensor B", r.label), data, &preds, 1, 3, 600),
            ];
            let f = format!("ident/prediction_orbits_{tag}.svg");
            line_panels_svg(&cx.dir.file(&f)?, &panels, 1100, 520)?;
            cx.page.figure(
                &f,
                &format!(
                    "Measured orbit vs 10- and 20-step-ahead predictions, {} model (seed Figs. 3.1-3.2), last 0.06 s \
                     of the validation data.",
                    r.label
                ),
            );
        }
        let label = |m: Validated| match m {
            Validated::Design(d) => d.label(),
            Validated::AnalyticWithDelay => "analytic + delay",
            Validated::RigTruth => "rig (true)",
        };
        let series: Vec<Series> = s
            .sigma_db
            .iter()
            .map(|(m, pts)| Series {
                label: label(*m).to_string(),
                points: pts.clone(),
            })
            .collect();
        let f = "ident/sigma_overlay.svg";
        let panel = Panel {
            title: "Largest singular value, currents to displacements".into(),
            x_label: "frequency (Hz)".into(),
            log_x: true,
            y_label: "dB (m/A)".into(),
            series,
        };
        line_panels_svg(&cx.dir.file(f)?, &[panel], 900, 500)?;
        cx.page.figure(
            f,
            "Largest singular value of the analytic, FE and identified models and of the rig's true linearisation at \
             the design speed.",
        );
        let fit: serde_json::Map<String, serde_json::Value> = s
            .validation
            .iter()
            .map(|r| (r.label.clone(), serde_json::json!({"k10": r.mean(0), "k20": r.mean(1)})))
            .collect();
        Ok(serde_json::json!({
            "sysid_unstable_poles_hz": sig(Validated::Design(DesignModel::SysId)).unstable_hz,
            "rig_unstable_poles_hz": sig(Validated::RigTruth).unstable_hz,
            "analytic_unstable_poles_hz": sig(Validated::Design(DesignModel::Analytic)).unstable_hz,
            "fe_unstable_poles_hz": sig(Validated::Design(DesignModel::Fe)).unstable_hz,
            "k_step_mean_nrmse": fit,
            "sysid_input_delay_samples": s.input_delay_samples,
        }))
    }
}
