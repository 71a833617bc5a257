//! Stage 2: the FE rotor (seed Sec. 2.2, Table 2.1): geometry fit, mesh study, modal
//! reduction against the full model, Campbell diagram with critical speeds.

use crate::error::Result;
use crate::figures::campbell_svg;
use crate::stage::{Stage, StageContext};
use study::fe::{run, IMPACT_TEST_HZ};

/// The stage.
pub struct Fe;

fn pct(a: f64, b: f64) -> String {
    format!("{:+.2}%", 100.0 * (a - b) / b)
}

impl Stage for Fe {
    fn name(&self) -> &'static str {
        "fe"
    }

    fn title(&self) -> &'static str {
        "finite-element rotor"
    }

    fn run(&self, cx: &mut StageContext<'_>) -> Result<serde_json::Value> {
        let cfg = cx.study.config();
        let s = run(cx.study)?;
        let (rb, bend, (la, lb)) = (&s.rigid_body, &s.free_free_bending_hz, s.la_lb_m);
        let page = &mut *cx.page;
        page.heading("2. Finite-element rotor (seed Sec. 2.2, Table 2.1)");
        page.para(&format!(
            "Timoshenko beam elements ({:?} shear coefficient) with journals and disks as added inertia, {} elements, \
             {} DOF. The seed gives no drawing: the geometry in rigs/mbrotor.toml was fitted \
             (crates/rotor/examples/fit_mbrotor.rs) to the analytic model's rigid-body parameters and the impact test.",
            cfg.fe.shear, s.elements, s.dofs
        ));
        let a = &cfg.analytic;
        let f = |k: usize| bend.get(k).copied().unwrap_or(f64::NAN);
        let row = |q: &str, v: String, t: String, d: String, tol: &str| vec![q.to_string(), v, t, d, tol.to_string()];
        let rows = vec![
            row(
                "mass (kg)",
                format!("{:.4}", rb.mass),
                "1.54-1.549".into(),
                pct(rb.mass, 1.545),
                "3%",
            ),
            row(
                "transverse inertia about CoM (kg m^2)",
                format!("{:.4e}", rb.transverse_inertia),
                format!("{:.3e}", a.iy_kg_m2),
                pct(rb.transverse_inertia, a.iy_kg_m2),
                "3%",
            ),
            row(
                "polar inertia (kg m^2)",
                format!("{:.4e}", rb.polar_inertia),
                format!("{:.3e}", a.iz_kg_m2),
                pct(rb.polar_inertia, a.iz_kg_m2),
                "3%",
            ),
            row(
                "la (m)",
                format!("{la:.4}"),
                format!("{}", a.la_m),
                pct(la, a.la_m),
                "3%",
            ),
            row(
                "lb (m)",
                format!("{lb:.4}"),
                format!("{}", a.lb_m),
                pct(lb, a.lb_m),
                "3%",
            ),
            row(
                "1st free-free bending (Hz)",
                format!("{:.2}", f(0)),
                "107.5".into(),
                pct(f(0), 107.5),
                "3%",
            ),
            row(
                "2nd free-free bending (Hz)",
                format!("{:.2}", f(1)),
                "293.0".into(),
                pct(f(1), 293.0),
                "8%",
            ),
            row(
                "3rd free-free bending (Hz)",
                format!("{:.2}", f(2)),
                "527.5".into(),
                pct(f(2), 527.5),
                "15%",
            ),
        ];
        page.table(
            "Geometry fit: FE model vs targets (analytic parameters, seed Sec. 2.1; impact test, Table 2.1)",
            &["quantity", "FE model", "target", "difference", "tolerance"],
            &rows,
        );
        page.para(
            "The fitted layout is asymmetric (bearing A 103 mm from the left end, B 31 mm from the driven end): with \
             symmetric hardware the third free-free mode comes out 15-25% high while the other targets hold \
             (SEED-DIGEST feasibility note). The 4th and 5th impact-test modes were not fitted; the beam model puts \
             them where the mesh study shows.",
        );
        let mut rows = Vec::new();
        let mut csv_header = vec!["mode".to_string(), "impact_test_hz".to_string()];
        csv_header.extend(s.mesh_study.iter().map(|(ne, _)| format!("target_{ne}_elements_hz")));
        let mut csv = crate::csv_table::CsvTable::new("fe/mesh_study.csv", csv_header);
        for (k, imp) in IMPACT_TEST_HZ.iter().enumerate() {
            let mut row = vec![format!("bending pair {}", k + 1), format!("{imp}")];
            let mut csv_row = vec![(k + 1).to_string(), imp.to_string()];
            for (_, c) in &s.mesh_study {
                // A mesh that found fewer modes leaves the field empty.
                let f = c.get(k).copied();
                row.push(f.map_or("n/a".into(), |f| format!("{f:.1} ({})", pct(f, *imp))));
                csv_row.push(f.map_or(String::new(), |f| f.to_string()));
            }
            csv.row(csv_row);
            rows.push(row);
        }
        let mut header = vec!["mode".to_string(), "impact test (Hz)".to_string()];
        header.extend(s.mesh_study.iter().map(|(n, _)| format!("~{n} elements")));
        let hdr: Vec<&str> = header.iter().map(String::as_str).collect();
        page.table(
            "Mesh study (the analogue of Table 2.1): free-free frequencies vs target element count",
            &hdr,
            &rows,
        );
        cx.dir.write("fe/mesh_study.csv", &csv.to_bytes()?)?;
        page.para(
            "Unlike the seed's ANSYS solid meshes (Table 2.1: 439 Hz at 187 nodes down to 114 Hz at 2496 nodes), \
             beam elements converge from above within a few elements; the mesh also has a node at every disk, \
             journal edge, actuator, sensor and the coupling, so the actual element count is a little above the \
             target.",
        );
        let rows: Vec<Vec<String>> = s
            .reduction
            .iter()
            .map(|r| {
                let show: Vec<String> = r
                    .eigenvalues
                    .iter()
                    .filter(|p| p.im >= 0.0)
                    .map(|p| format!("{:.2}{:+.2}i", p.re, p.im))
                    .collect();
                vec![
                    format!("{} ({} states)", r.model, r.states),
                    r.speed.to_string(),
                    show.join(", "),
                    format!("{:.2e}", r.max_relative_error),
                ]
            })
            .collect();
        for (count, model) in &s.reduced_models {
            cx.dir.write(
                &format!("fe/reduced_{count}_modes_design_speed.json"),
                serde_json::to_string_pretty(model)?.as_bytes(),
            )?;
        }
        let page = &mut *cx.page;
        page.table(
            "Modal reduction (seed Eq. 2.12-2.16): reduced-model eigenvalues (upper half plane) and their largest \
             relative distance to the full FE model",
            &["model", "speed", "eigenvalues (1/s)", "max rel. error vs full"],
            &rows,
        );
        page.para(&format!(
            "The basis is the lowest open-loop modes (AMB negative stiffness and coupling included), so the retained \
             eigenvalues are exact at standstill; at speed the gyroscopic coupling to the truncated modes is lost, \
             which the last column measures; the two-point basis adds the design-speed mode shapes and is exact at \
             both speeds, at three times the order. The unstable 'actuator' pair of the FE design model lies at \
             {:.1} Hz (seed Table 2.2: analytic 55.9 Hz, FEA 50.6 Hz, SysId 52.8 Hz).",
            s.actuator_hz
        ));
        campbell_svg(&s.campbell, &cx.dir.file("fe/campbell.svg")?)?;
        cx.dir.write(
            "fe/campbell.json",
            serde_json::to_string_pretty(&s.campbell)?.as_bytes(),
        )?;
        cx.page.figure(
            "fe/campbell.svg",
            "Campbell diagram of the FE rotor on the PID-equivalent bearings (rigs/mbrotor.toml [[fe.bearings]]), 0 \
             to max speed, with the 1x line.",
        );
        let rows: Vec<Vec<String>> = s
            .campbell
            .critical_speeds
            .iter()
            .map(|c| {
                vec![
                    format!("{:.0}", c.speed_rpm),
                    format!("{}", c.mode + 1),
                    format!("{:?}", c.whirl),
                ]
            })
            .collect();
        cx.page.table(
            "Critical speeds (crossings of the damped natural frequency with 1x)",
            &["speed (rpm)", "mode", "whirl"],
            &rows,
        );
        let summary: Vec<serde_json::Value> = s
            .reduction
            .iter()
            .map(|r| {
                serde_json::json!({"model": r.model, "states": r.states, "speed": r.speed,
                    "max_relative_eigenvalue_error": r.max_relative_error})
            })
            .collect();
        Ok(serde_json::json!({
            "free_free_bending_hz": &bend[..5.min(bend.len())],
            "mass_kg": rb.mass,
            "reduction": summary,
            "critical_speeds_rpm": s.campbell.critical_speeds.iter().map(|x| x.speed_rpm).collect::<Vec<_>>(),
        }))
    }
}
