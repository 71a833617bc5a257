//! The FE-rotor stage of `amb reproduce` (seed Sec. 2.2, Table 2.1): geometry fit, mesh
//! study, modal reduction against the full model, Campbell diagram with critical speeds.

use crate::config::RigConfig;
use crate::fe_commands::{campbell_of, campbell_svg};
use crate::output::ReportDir;
use crate::report::Report;
use crate::reproduce::StageSummary;
use anyhow::Result;
use rotor::fe::FeRotor;
use rotor::modal::free_free_hz;
use rotor::reduction::{ReducedPlant, DEFAULT_MODES, SEED_EIGHTH_ORDER_MODES};
use rotor::rpm_to_rad_s;

/// The seed's impact test, Table 2.1 (Hz), modes 7-8, 9-10, 12-13, 14-15, 17-18.
pub const IMPACT_TEST_HZ: [f64; 5] = [107.5, 293.0, 527.5, 946.5, 1182.0];

fn pct(a: f64, b: f64) -> String {
    format!("{:+.2}%", 100.0 * (a - b) / b)
}

/// Runs the stage.
pub fn fe_stage(cfg: &RigConfig, dir: &ReportDir, report: &mut Report) -> Result<StageSummary> {
    let rotor = FeRotor::new(&cfg.fe)?;
    let rb = rotor.rigid_body();
    let bend: Vec<f64> = free_free_hz(&rotor)?.into_iter().filter(|&f| f > 1.0).collect();
    let (za, zb) = match cfg.fe.actuators.as_slice() {
        [a, b, ..] => (a.position_m, b.position_m),
        _ => anyhow::bail!("the FE stage needs two actuators in [[fe.actuators]]"),
    };
    report.heading("2. Finite-element rotor (seed Sec. 2.2, Table 2.1)");
    report.para(&format!(
        "Timoshenko beam elements ({:?} shear coefficient) with journals and disks as added inertia, {} elements, {} DOF. The seed gives no drawing: the geometry in rigs/mbrotor.toml was fitted (crates/rotor/examples/fit_mbrotor.rs) to the analytic model's rigid-body parameters and the impact test.",
        cfg.fe.shear,
        rotor.nodes.len() - 1,
        rotor.ndof()
    ));
    let a = &cfg.analytic;
    let rows = vec![
        vec![
            "mass (kg)".into(),
            format!("{:.4}", rb.mass),
            "1.54-1.549".into(),
            pct(rb.mass, 1.545),
            "3%".into(),
        ],
        vec![
            "transverse inertia about CoM (kg m^2)".into(),
            format!("{:.4e}", rb.transverse_inertia),
            format!("{:.3e}", a.iy_kg_m2),
            pct(rb.transverse_inertia, a.iy_kg_m2),
            "3%".into(),
        ],
        vec![
            "polar inertia (kg m^2)".into(),
            format!("{:.4e}", rb.polar_inertia),
            format!("{:.3e}", a.iz_kg_m2),
            pct(rb.polar_inertia, a.iz_kg_m2),
            "3%".into(),
        ],
        vec![
            "la (m)".into(),
            format!("{:.4}", rb.z_cm - za),
            format!("{}", a.la_m),
            pct(rb.z_cm - za, a.la_m),
            "3%".into(),
        ],
        vec![
            "lb (m)".into(),
            format!("{:.4}", zb - rb.z_cm),
            format!("{}", a.lb_m),
            pct(zb - rb.z_cm, a.lb_m),
            "3%".into(),
        ],
        vec![
            "1st free-free bending (Hz)".into(),
            format!("{:.2}", bend[0]),
            "107.5".into(),
            pct(bend[0], 107.5),
            "3%".into(),
        ],
        vec![
            "2nd free-free bending (Hz)".into(),
            format!("{:.2}", bend[1]),
            "293.0".into(),
            pct(bend[1], 293.0),
            "8%".into(),
        ],
        vec![
            "3rd free-free bending (Hz)".into(),
            format!("{:.2}", bend[2]),
            "527.5".into(),
            pct(bend[2], 527.5),
            "15%".into(),
        ],
    ];
    report.table(
        "Geometry fit: FE model vs targets (analytic parameters, seed Sec. 2.1; impact test, Table 2.1)",
        &["quantity", "FE model", "target", "difference", "tolerance"],
        &rows,
    );
    report.para("The fitted layout is asymmetric (bearing A 103 mm from the left end, B 31 mm from the driven end): with symmetric hardware the third free-free mode comes out 15-25% high while the other targets hold (SEED-DIGEST feasibility note). The 4th and 5th impact-test modes were not fitted; the beam model puts them where the mesh study shows.");
    // Mesh study.
    let meshes = [6usize, 12, 24, 48, 96];
    let mut cols: Vec<Vec<f64>> = Vec::new();
    for &ne in &meshes {
        let r = FeRotor::with_elements(&cfg.fe, ne)?;
        cols.push(free_free_hz(&r)?.into_iter().filter(|&f| f > 1.0).take(5).collect());
    }
    let mut rows = Vec::new();
    let mut csv = String::from("mode,impact_test_hz");
    for ne in &meshes {
        csv += &format!(",target_{ne}_elements_hz");
    }
    csv.push('\n');
    for (k, imp) in IMPACT_TEST_HZ.iter().enumerate() {
        let mut row = vec![format!("bending pair {}", k + 1), format!("{imp}")];
        csv += &format!("{},{imp}", k + 1);
        for c in &cols {
            let f = c.get(k).copied().unwrap_or(f64::NAN);
            row.push(format!("{f:.1} ({})", pct(f, *imp)));
            csv += &format!(",{f}");
        }
        csv.push('\n');
        rows.push(row);
    }
    let mut header = vec!["mode".to_string(), "impact test (Hz)".to_string()];
    header.extend(meshes.iter().map(|n| format!("~{n} elements")));
    let hdr: Vec<&str> = header.iter().map(String::as_str).collect();
    report.table(
        "Mesh study (the analogue of Table 2.1): free-free frequencies vs target element count",
        &hdr,
        &rows,
    );
    dir.write("fe/mesh_study.csv", csv.as_bytes())?;
    report.para("Unlike the seed's ANSYS solid meshes (Table 2.1: 439 Hz at 187 nodes down to 114 Hz at 2496 nodes), beam elements converge from above within a few elements; the mesh also has a node at every disk, journal edge, actuator, sensor and the coupling, so the actual element count is a little above the target.");
    // Reduced model vs full model.
    let full_poles = |w: f64| -> Result<Vec<lti::Complex64>> {
        let k = &rotor.k_shaft + &rotor.k_actuators + &rotor.k_coupling;
        let a = rotor::modal::first_order(&rotor.m, &k, &(&rotor.g * lti::matrix::scale(w)))?;
        Ok(lti::lapack::eigenvalues(a.as_ref())?)
    };
    let wd = rpm_to_rad_s(cfg.rig.design_speed_rpm);
    let mut rows = Vec::new();
    let mut summary = Vec::new();
    let models = [
        (
            format!("{SEED_EIGHTH_ORDER_MODES} modes"),
            SEED_EIGHTH_ORDER_MODES,
            ReducedPlant::new(&rotor, SEED_EIGHTH_ORDER_MODES)?,
        ),
        (
            format!("{DEFAULT_MODES} modes"),
            DEFAULT_MODES,
            ReducedPlant::new(&rotor, DEFAULT_MODES)?,
        ),
        (
            format!("{SEED_EIGHTH_ORDER_MODES} modes, two-point basis (0 rpm + design speed)"),
            SEED_EIGHTH_ORDER_MODES,
            ReducedPlant::two_point(&rotor, SEED_EIGHTH_ORDER_MODES, wd)?,
        ),
    ];
    for (name, count, red) in &models {
        let (count, red) = (*count, red);
        let retained_one = ReducedPlant::new(&rotor, count)?;
        for (label, w) in [("0 rpm", 0.0), ("design speed", wd)] {
            let full = full_poles(w)?;
            let zall = lti::analysis::poles(&red.state_space(w)?)?;
            // The retained modes are those of the fixed-basis model; find each in this model.
            let mut z: Vec<lti::Complex64> = lti::analysis::poles(&retained_one.state_space(w)?)?
                .iter()
                .map(|t| {
                    *zall
                        .iter()
                        .min_by(|a, b| (*a - t).norm().total_cmp(&(*b - t).norm()))
                        .unwrap_or(t)
                })
                .collect();
            z.sort_by(|a, b| b.re.total_cmp(&a.re).then(a.im.total_cmp(&b.im)));
            let err = z
                .iter()
                .map(|p| {
                    full.iter()
                        .map(|q| (p - q).norm() / q.norm())
                        .fold(f64::INFINITY, f64::min)
                })
                .fold(0.0, f64::max);
            let show: Vec<String> = z
                .iter()
                .filter(|p| p.im >= 0.0)
                .map(|p| format!("{:.2}{:+.2}i", p.re, p.im))
                .collect();
            rows.push(vec![
                format!("{name} ({} states)", red.a0.nrows()),
                label.to_string(),
                show.join(", "),
                format!("{err:.2e}"),
            ]);
            summary.push(serde_json::json!({"model": name, "states": red.a0.nrows(), "speed": label, "max_relative_eigenvalue_error": err}));
        }
    }
    for (_, count, red) in models.iter().take(2) {
        let state = red.state_space(wd)?;
        dir.write(
            &format!("fe/reduced_{count}_modes_design_speed.json"),
            serde_json::to_string_pretty(&state)?.as_bytes(),
        )?;
    }
    report.table(
        "Modal reduction (seed Eq. 2.12-2.16): reduced-model eigenvalues (upper half plane) and their largest relative distance to the full FE model",
        &["model", "speed", "eigenvalues (1/s)", "max rel. error vs full"],
        &rows,
    );
    report.para("The basis is the lowest open-loop modes (AMB negative stiffness and coupling included), so the retained eigenvalues are exact at standstill; at speed the gyroscopic coupling to the truncated modes is lost, which the last column measures; the two-point basis adds the design-speed mode shapes and is exact at both speeds, at three times the order. The unstable 'actuator' pair of the FE model lies at about 62 Hz against the analytic model's 56 Hz (seed Table 2.2: analytic 55.9 Hz, FEA 50.6 Hz): the flexible shaft and the coupling at the shaft end change it.");
    // Campbell diagram.
    let c = campbell_of(cfg, 0.0, cfg.rig.max_speed_rpm, 41, 8)?;
    campbell_svg(&c, &dir.file("fe/campbell.svg")?)?;
    dir.write("fe/campbell.json", serde_json::to_string_pretty(&c)?.as_bytes())?;
    report.figure("fe/campbell.svg", "Campbell diagram of the FE rotor on the PID-equivalent bearings (rigs/mbrotor.toml [[fe.bearings]]), 0 to max speed, with the 1x line.");
    let rows: Vec<Vec<String>> = c
        .critical_speeds
        .iter()
        .map(|cs| {
            vec![
                format!("{:.0}", cs.speed_rpm),
                format!("{}", cs.mode + 1),
                format!("{:?}", cs.whirl),
            ]
        })
        .collect();
    report.table(
        "Critical speeds (crossings of the damped natural frequency with 1x)",
        &["speed (rpm)", "mode", "whirl"],
        &rows,
    );
    Ok(StageSummary {
        name: "fe".into(),
        files: vec![
            "fe/mesh_study.csv".into(),
            "fe/reduced_4_modes_design_speed.json".into(),
            "fe/reduced_6_modes_design_speed.json".into(),
            "fe/campbell.svg".into(),
            "fe/campbell.json".into(),
        ],
        figures: serde_json::json!({
            "free_free_bending_hz": &bend[..5.min(bend.len())],
            "mass_kg": rb.mass,
            "reduction": summary,
            "critical_speeds_rpm": c.critical_speeds.iter().map(|x| x.speed_rpm).collect::<Vec<_>>(),
        }),
    })
}
