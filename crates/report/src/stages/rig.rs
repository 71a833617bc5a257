//! Stage 3: the virtual rig (seed Sec. 2.3 and 3.3): what the rig is made of and how it
//! deviates from the design, the seed's PID swept 0-10 krpm without and with the 1 g test
//! mass (Table 3.1 layout, Fig. 3.5, Figs. 3.6-3.11 style orbits), the linear stability of
//! the sampled PID loop over speed, and the identification data set.

use crate::error::Result;
use crate::figures::sweep_plots;
use crate::stage::{Stage, StageContext};
use crate::tables::{sweep_table, SWEEP_HEADER};
use study::experiments::{sweep_rows, ID_DURATION_S, ID_EXCITATION_A};
use study::rig_study::run;

/// The stage.
pub struct Rig;

impl Stage for Rig {
    fn name(&self) -> &'static str {
        "rig"
    }

    fn title(&self) -> &'static str {
        "virtual rig"
    }

    fn run(&self, cx: &mut StageContext<'_>) -> Result<serde_json::Value> {
        let study = cx.study;
        let cfg = study.config();
        let vr = &cfg.virtual_rig;
        let plant = study.plant()?;
        let speeds = cfg.rig.max_speed_rpm / study::experiments::SWEEP_STEP_RPM + 1.0;
        let progress = cx.progress;
        let s = run(study, &|what| progress.begin(what, speeds as usize), &|| {
            progress.tick()
        })?;
        let page = &mut *cx.page;
        page.heading("3. Virtual MBRotor rig (seed Sec. 2.3, 3.3)");
        page.para(&format!(
            "No hardware exists here, so a simulated rig plays the MBRotor: the FE rotor on a {}-element mesh as \
             built, {} modes up to {} Hz with {}% modal damping, gyroscopics at the instantaneous speed, nonlinear \
             differential bias-current AMBs (gap {} mm), {} Hz current amplifiers saturating at {} A, sensors 20 \
             mm-outboard with a {} Hz anti-alias filter, {} um runout, {} um noise and {} um ADC steps, touchdown \
             bearings at {} um with contact stiffness {:.1e} N/m and friction {}, residual unbalance G{} and a \
             computation delay of {} sample(s) at {} s.",
            vr.fe_elements,
            plant.modes(),
            vr.max_mode_hz,
            100.0 * vr.modal_damping,
            vr.air_gap_m * 1e3,
            plant.amplifier_bandwidth_hz,
            vr.amplifier_limit_a,
            vr.anti_alias_hz,
            vr.runout_m * 1e6,
            vr.sensor_noise_m * 1e6,
            vr.adc_resolution_m * 1e6,
            vr.touchdown_clearance_m * 1e6,
            vr.contact_stiffness_n_per_m,
            vr.contact_friction,
            vr.unbalance_grade_mm_s,
            vr.delay_samples,
            cfg.rig.sample_time_s
        ));
        let ab = &cfg.as_built;
        page.table(
            "As built vs as designed ([as_built] in rigs/mbrotor.toml): the deviations every design model misses",
            &["quantity", "as built / nominal"],
            &[
                vec!["actuator ks factor (A, B)".into(), format!("{:?}", ab.ks_factor)],
                vec!["actuator ki factor (A, B)".into(), format!("{:?}", ab.ki_factor)],
                vec![
                    "sensor gains (A x, B x, A y, B y)".into(),
                    format!("{:?}", ab.sensor_gain),
                ],
                vec!["sensor axial offsets (m)".into(), format!("{:?}", ab.sensor_offset_m)],
                vec!["disk axial offsets (m)".into(), format!("{:?}", ab.disk_offset_m)],
                vec!["coupling stiffness factor".into(), format!("{}", ab.coupling_factor)],
                vec![
                    "amplifier bandwidth factor".into(),
                    format!("{}", ab.amplifier_bandwidth_factor),
                ],
            ],
        );
        let (d, c) = (study::calibration::DRAWING, study::calibration::Parameters::of(cfg)?);
        let row = |q: &str, a: f64, b: f64, range: &str| {
            vec![q.to_string(), format!("{a:.5}"), format!("{b:.5}"), range.to_string()]
        };
        page.table(
            "Calibration of the rig to the seed's levitated measurements (amb rig calibrate; \
             crates/study/src/calibration): each fitted parameter beside its drawing value (the reconstruction \
             fitted to the analytic model and the impact test only) and its allowed range",
            &["parameter", "drawing", "calibrated", "allowed"],
            &[
                row(
                    "effective air gap / data sheet",
                    d.air_gap_factor,
                    c.air_gap_factor,
                    "0.9-1.3 (ks, ki ~ g^-3, g^-2)",
                ),
                row(
                    "actuator A position (m)",
                    d.actuator_a_m,
                    c.actuator_a_m,
                    "on the shaft",
                ),
                row(
                    "actuator B position (m)",
                    d.actuator_b_m,
                    c.actuator_b_m,
                    "on the shaft",
                ),
                row(
                    "journal outer diameter (m)",
                    d.journal_od_m,
                    c.journal_od_m,
                    "0.025-0.05",
                ),
                row("disk 1 position (m)", d.disk1.0, c.disk1.0, "clear of the journals"),
                row("disk 1 outer diameter (m)", d.disk1.1, c.disk1.1, "0.02-0.08"),
                row("disk 2 position (m)", d.disk2.0, c.disk2.0, "clear of the journals"),
                row("disk 2 outer diameter (m)", d.disk2.1, c.disk2.1, "0.02-0.08"),
                row(
                    "coupling stiffness (N/m)",
                    d.coupling_n_per_m,
                    c.coupling_n_per_m,
                    "1e3-5e4",
                ),
                row(
                    "first-bending damping",
                    d.bending_damping,
                    c.bending_damping,
                    "0.005-0.10",
                ),
            ],
        );
        let stab_rows: Vec<Vec<String>> = s
            .pid_spectral_radius
            .iter()
            .map(|(rpm, rho)| {
                vec![
                    format!("{rpm}"),
                    format!("{rho:.6}"),
                    if *rho < 1.0 { "stable" } else { "UNSTABLE" }.to_string(),
                ]
            })
            .collect();
        page.table(
            "Seed PID on the rig's sampled linearisation (ZOH, computation delay): spectral radius of the closed loop",
            &["speed (rpm)", "max |z|", "verdict"],
            &stab_rows,
        );
        let folder = cx.dir.folder("rig")?;
        let sensors: Vec<String> = cfg.fe.sensors.iter().map(|x| x.name.clone()).collect();
        for f in sweep_plots(
            &folder,
            &sensors,
            &[("PID", &s.pid_sweep), ("PID + 1 g", &s.pid_sweep_test_mass)],
        )? {
            cx.dir.record(&format!("rig/{f}"));
        }
        let page = &mut *cx.page;
        page.table(
            "Seed PID swept 0-10 krpm on the rig (Table 3.1 layout; SSE per rotor cycle, seed Eq. 3.3, 20 recorded \
             cycles after 0.5 s settling, residual unbalance G2.5)",
            &SWEEP_HEADER,
            &sweep_table(&s.pid_sweep),
        );
        page.table(
            &format!(
                "The same with the seed's 1 g test mass at {} mm on {}",
                vr.test_mass_radius_m * 1e3,
                vr.balancing_disk
            ),
            &SWEEP_HEADER,
            &sweep_table(&s.pid_sweep_test_mass),
        );
        page.figure(
            "rig/sse.svg",
            "SSE per cycle versus speed, seed PID, without and with the 1 g test mass (seed Fig. 3.5 format). The SSE \
             sums over the samples of one cycle, so a constant orbit gives an SSE falling as 1/speed.",
        );
        page.figure(
            "rig/orbits_PID.svg",
            "Orbits at the two sensors at four speeds, seed PID.",
        );
        page.figure(
            "rig/orbit3d_PID___1_g_A.svg",
            "Orbit versus rotor speed at sensor A with the 1 g test mass (seed Figs. 3.6-3.11 format).",
        );
        cx.dir.write(
            "rig/sweep_pid.json",
            serde_json::to_string_pretty(&sweep_rows(&s.pid_sweep))?.as_bytes(),
        )?;
        cx.dir.write(
            "rig/sweep_pid_1g.json",
            serde_json::to_string_pretty(&sweep_rows(&s.pid_sweep_test_mass))?.as_bytes(),
        )?;
        let design = cfg.rig.design_speed_rpm;
        let run = study.identification_run()?;
        let hash = rig::log::config_hash(&cfg.source_text);
        let comment = vec![format!(
            "identification experiment: seed PID at {design} rpm, uniform excitation +-{ID_EXCITATION_A} A on every \
             control current, {ID_DURATION_S} s"
        )];
        cx.dir.write(
            "rig/identification_6krpm.csv",
            rig::log::to_csv(run, &hash, &comment)
                .map_err(study::StudyError::from)?
                .as_bytes(),
        )?;
        cx.dir.write(
            "rig/true_linearisation_6krpm.json",
            serde_json::to_string(&s.truth)?.as_bytes(),
        )?;
        cx.page.para(&format!(
            "Identification data set (rig/identification_6krpm.csv, {} samples at 10 kHz): the seed's PID at {design} \
             rpm with uniform noise of +-{ID_EXCITATION_A} A added to every control current; columns t, u1..u4 (A), \
             y1..y4 (m), r1..r4 (the excitation, A). Peak displacement {:.2} um. The rig's true small-signal model at \
             {design} rpm (currents to sensor readings, {} states) is in rig/true_linearisation_6krpm.json for the \
             identification stage to compare against.",
            run.samples(),
            rig::metrics::peak_radius(run, 0) * 1e6,
            s.truth.order()
        ));
        let sse6 = s.pid_sweep.iter().find(|p| p.rpm == design).and_then(|p| p.sse_sum);
        Ok(serde_json::json!({
            "modes": plant.modes(),
            "pid_max_closed_loop_spectral_radius": s.worst_pid_radius(),
            "pid_all_speeds_levitated": s.all_levitated(),
            "pid_sse_sum_at_design_speed_m2": sse6,
            "identification_samples": run.samples(),
        }))
    }
}
