//! Stage 1: the analytic rigid-rotor model (seed Sec. 2.1, Eq. 2.1-2.4).

use crate::error::Result;
use crate::plot::{line_panels_svg, Panel, Series};
use crate::stage::{Stage, StageContext};
use crate::tables::matrix_text;
use study::analytic::{run, SEED_OMEGA};

/// The stage.
pub struct Analytic;

impl Stage for Analytic {
    fn name(&self) -> &'static str {
        "analytic"
    }

    fn title(&self) -> &'static str {
        "analytic rigid-rotor model"
    }

    fn run(&self, cx: &mut StageContext<'_>) -> Result<serde_json::Value> {
        let cfg = cx.study.config();
        let s = run(cx.study)?;
        let a = &cfg.analytic;
        let sign = if a.coupling == rotor::CouplingSign::Subtract {
            "-"
        } else {
            "+"
        };
        let page = &mut *cx.page;
        page.heading("1. Analytic rigid-rotor model (seed Sec. 2.1, Eq. 2.1-2.4)");
        page.para(&format!(
            "Ks = diag(ks, ks {sign} kc, ks, ks {sign} kc) (the dump lost this sign; see rigs/mbrotor.toml). \
             Parameters: m = {} kg, Ix = Iy = {} kg m^2, Iz = {} kg m^2, la = {} m, lb = {} m, ks = {} N/m, \
             ki = {} N/A, kc = {} N/m.",
            a.mass_kg, a.ix_kg_m2, a.iz_kg_m2, a.la_m, a.lb_m, a.ks_n_per_m, a.ki_n_per_a, a.kc_n_per_m
        ));
        let rows: Vec<Vec<String>> = s
            .eigenvalues
            .iter()
            .map(|r| {
                vec![
                    format!("{:.3}", r.amb.re),
                    format!("{:+.4}", r.amb.im),
                    format!("{}", r.seed.0),
                    format!("{:+}", r.seed.1),
                    format!("{:.2}%", 100.0 * r.relative_real_error),
                ]
            })
            .collect();
        page.table(
            &format!("Eigenvalues at Omega = {SEED_OMEGA} rad/s (the seed's 6.0 krpm) vs the seed's rounded Eq. (2.4)"),
            &["Re (amb)", "Im (amb)", "Re (seed 2.4)", "Im (seed 2.4)", "|dRe|/|Re|"],
            &rows,
        );
        page.para(&format!(
            "Real parts agree with the printed Eq. (2.4) within {:.2}%. The printed imaginary parts (3.6, 0.006) do \
             not follow from the printed parameters: evaluating Eq. (2.1)-(2.2) exactly gives {:.3} and {:.4} (an \
             independent numpy evaluation in reference/p1-amb-mixsyn.json agrees to 1e-12).",
            100.0 * s.worst_real_error,
            s.eigenvalues[1].amb.im.abs(),
            s.eigenvalues[3].amb.im.abs()
        ));
        page.subheading("State-space matrices at Omega = 627 rad/s (compare the seed's rounded Eq. 2.3)");
        page.pre(&format!(
            "A =\n{}\nB =\n{}",
            matrix_text(s.at_seed_speed.a()),
            matrix_text(s.at_seed_speed.b())
        ));
        page.para(
            "Seed Eq. (2.3) prints the stiffness block as about [[1.7e5, -5.0e4], [-5.0e4, 1.8e5]] per plane and the \
             input block as about [[49, -15], [-15, 55]]; the exact evaluation above gives [[1.57e5, -4.35e4], \
             [-4.24e4, 1.84e5]] and [[48.7, -13.1], [-13.1, 55.6]].",
        );
        cx.dir.write(
            "analytic/model_design_speed.json",
            serde_json::to_string_pretty(&s.at_design_speed)?.as_bytes(),
        )?;
        let mut csv = crate::csv_table::CsvTable::new(
            "analytic/poles_vs_speed.csv",
            ["speed_rpm", "pole", "re", "im"].map(String::from).to_vec(),
        );
        let n = s.poles_vs_speed.first().map_or(0, |p| p.1.len());
        let mut re: Vec<Series> = (0..n)
            .map(|k| Series {
                label: format!("pole {}", k + 1),
                points: vec![],
            })
            .collect();
        let mut im: Vec<Series> = (0..n)
            .map(|k| Series {
                label: format!("pole {}", k + 1),
                points: vec![],
            })
            .collect();
        for (rpm, poles) in &s.poles_vs_speed {
            for (k, z) in poles.iter().enumerate() {
                csv.row(vec![rpm.to_string(), k.to_string(), z.re.to_string(), z.im.to_string()]);
                re[k].points.push((*rpm, z.re));
                im[k].points.push((*rpm, z.im));
            }
        }
        cx.dir.write("analytic/poles_vs_speed.csv", &csv.to_bytes()?)?;
        let panels = [
            Panel {
                title: "Real part of the poles".into(),
                x_label: "rotor speed (rpm)".into(),
                log_x: false,
                y_label: "Re (rad/s)".into(),
                series: re,
            },
            Panel {
                title: "Imaginary part (gyroscopic split)".into(),
                x_label: "rotor speed (rpm)".into(),
                log_x: false,
                y_label: "Im (rad/s)".into(),
                series: im,
            },
        ];
        line_panels_svg(&cx.dir.file("analytic/poles_vs_speed.svg")?, &panels, 1100, 450)?;
        cx.page.figure(
            "analytic/poles_vs_speed.svg",
            "Analytic-model poles versus rotor speed, 0 to max speed: only the gyroscopic term depends on speed, so \
             the real parts barely move and the imaginary parts grow linearly from zero.",
        );
        Ok(serde_json::json!({
            "eigenvalues_at_627_rad_s": s.eigenvalues.iter().map(|r| [r.amb.re, r.amb.im]).collect::<Vec<_>>(),
            "max_relative_real_part_deviation_from_seed_eq_2_4": s.worst_real_error,
        }))
    }
}
