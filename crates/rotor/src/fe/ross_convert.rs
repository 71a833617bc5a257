//! A ROSS rotor file as amb's own `[fe]` description (`amb model convert`): the file's mesh
//! as `nodes_m`, one shaft section per node pair, disks as lumped inertias, bearings and
//! seals with their constant coefficients or tables over speed.
//!
//! A second element on the same node pair (ROSS's way of adding a sleeve) becomes an added
//! mass modelled as an element of its own (`as_element`), which is what ROSS assembles. What
//! `[fe]` cannot say is refused with an error naming the element: proportional shaft
//! damping, elements without rotary inertia or gyroscopics, mixed shear models, bearing mass
//! coefficients.

use super::config::{
    Actuator, AddedMass, Bearing, BearingTable, Disk, FeRotorConfig, Lumped, Material, Sensor, ShaftSection,
};
use super::ross::{list, parse, BEARING_TYPES};
use crate::error::{Result, RotorError};
use toml::Value;

fn refuse(name: &str, reason: &str) -> RotorError {
    RotorError::Unsupported {
        what: name.to_string(),
        reason: format!("{reason}; amb's [fe] cannot describe it (read the file with --ross instead)"),
    }
}

/// The `[fe]` description of a ROSS rotor file's text, and notes on what was approximated.
pub fn to_fe_config(text: &str) -> Result<(FeRotorConfig, Vec<String>)> {
    let p = parse(text)?;
    let mut notes = Vec::new();
    let shear = p.shaft[0].shear;
    let mut materials: Vec<Material> = Vec::new();
    let mut material = |e: &super::elements::ShaftElement| -> String {
        let s = &e.section;
        if let Some(m) = materials
            .iter()
            .find(|m| m.e_pa == s.e && m.rho_kg_m3 == s.rho && m.g_pa == Some(s.g))
        {
            return m.name.clone();
        }
        let name = format!("material {}", materials.len() + 1);
        materials.push(Material {
            name: name.clone(),
            e_pa: s.e,
            rho_kg_m3: s.rho,
            nu: None,
            g_pa: Some(s.g),
        });
        name
    };
    let (mut shaft, mut added) = (Vec::new(), Vec::new());
    for n in 0..p.nodes.len() - 1 {
        let mut here: Vec<_> = p.shaft.iter().filter(|e| e.node == n).collect();
        for e in &here {
            if e.alpha != 0.0 || e.beta != 0.0 {
                return Err(refuse(&e.name, "proportional shaft damping (alpha, beta)"));
            }
            if !e.rotary_inertia || !e.gyroscopic {
                return Err(refuse(&e.name, "an element without rotary inertia or gyroscopic terms"));
            }
            if e.taper.is_some() {
                return Err(refuse(
                    &e.name,
                    "a conical element (the [fe] shaft sections are uniform)",
                ));
            }
            if e.shear != shear {
                return Err(refuse(&e.name, "shear effects on some elements and not on others"));
            }
        }
        // The stiffest element is the shaft; the others are sleeves.
        here.sort_by(|a, b| (b.section.e * b.section.inertia()).total_cmp(&(a.section.e * a.section.inertia())));
        let main = here[0];
        shaft.push(ShaftSection {
            length_m: main.section.length,
            outer_diameter_m: main.section.outer_diameter,
            inner_diameter_m: main.section.inner_diameter,
            material: material(main),
        });
        for sleeve in &here[1..] {
            notes.push(format!(
                "{} (node {n}) is an added mass modelled as an element of its own, beside {}",
                sleeve.name, main.name
            ));
            added.push(AddedMass {
                name: sleeve.name.trim_matches('"').to_string(),
                start_m: p.nodes[n],
                end_m: p.nodes[n + 1],
                outer_diameter_m: sleeve.section.outer_diameter,
                inner_diameter_m: sleeve.section.inner_diameter,
                material: material(sleeve),
                as_element: true,
            });
        }
    }
    let disks = p
        .disks
        .iter()
        .zip(&p.disk_names)
        .map(|(d, name)| Disk {
            name: name.clone(),
            position_m: p.nodes[d.node],
            annulus: None,
            lumped: Some(Lumped {
                mass_kg: d.mass,
                id_kg_m2: d.id,
                ip_kg_m2: d.ip,
            }),
        })
        .collect();
    let mut bearings = Vec::new();
    for (name, v) in &p.doc {
        let Value::Table(t) = v else { continue };
        if !BEARING_TYPES.contains(&name.split('_').next().unwrap_or("")) {
            continue;
        }
        let get = |k: &str| list(t, name, k);
        for k in ["mxx", "mxy", "myx", "myy"] {
            if get(k)?.iter().any(|v| *v != 0.0) {
                return Err(refuse(&format!("\"{name}\""), "bearing mass coefficients"));
            }
        }
        let node = p.bearings.iter().find(|b| &b.name == name).map_or(0, |b| b.node);
        let freq = if t.contains_key("frequency") {
            get("frequency")?
        } else {
            Vec::new()
        };
        let c = |k: &str| -> Result<Vec<f64>> { get(k) };
        let (kxx, kxy, kyx, kyy) = (c("kxx")?, c("kxy")?, c("kyx")?, c("kyy")?);
        let (cxx, cxy, cyx, cyy) = (c("cxx")?, c("cxy")?, c("cyx")?, c("cyy")?);
        let all = [&kxx, &kxy, &kyx, &kyy, &cxx, &cxy, &cyx, &cyy];
        let constant = all.iter().all(|v| v.len() == 1);
        let first = |v: &Vec<f64>| if constant { v[0] } else { 0.0 };
        // A constant in a table (one value for every speed) is written as that many values.
        let table_of = |v: &Vec<f64>| {
            if v.len() == 1 {
                vec![v[0]; freq.len()]
            } else {
                v.clone()
            }
        };
        bearings.push(Bearing {
            name: name.clone(),
            position_m: p.nodes[node],
            kxx: first(&kxx),
            kyy: first(&kyy),
            kxy: first(&kxy),
            kyx: first(&kyx),
            cxx: first(&cxx),
            cyy: first(&cyy),
            cxy: first(&cxy),
            cyx: first(&cyx),
            table: (!constant).then(|| BearingTable {
                speeds_rad_s: freq.clone(),
                kxx: table_of(&kxx),
                kxy: table_of(&kxy),
                kyx: table_of(&kyx),
                kyy: table_of(&kyy),
                cxx: table_of(&cxx),
                cxy: table_of(&cxy),
                cyx: table_of(&cyx),
                cyy: table_of(&cyy),
            }),
        });
    }
    // Magnetic bearings: their equivalent tables stay bearings (the modes, as ROSS), and
    // their electromagnets become actuators with collocated sensors (the AMB plant).
    let mut actuators = Vec::new();
    let mut sensors = Vec::new();
    for a in &p.summary.ambs {
        actuators.push(Actuator {
            name: a.name.clone(),
            position_m: p.nodes[a.node],
            ks_n_per_m: a.ks(),
            ki_n_per_a: a.ki(),
        });
        sensors.push(Sensor {
            name: a.name.clone(),
            position_m: p.nodes[a.node],
        });
        notes.push(format!(
            "{}: the PID (kp {}, ki {}, kd {}, n_f {} rad/s, k_amp {}, k_sense {}) is a controller, not part of [fe]; \
             `amb model fe --ross` closes the loop with it",
            a.name, a.kp, a.ki_pid, a.kd, a.n_f, a.k_amp, a.k_sense
        ));
    }
    let cfg = FeRotorConfig {
        shear,
        elements: p.nodes.len() - 1,
        nodes_m: Some(p.nodes.clone()),
        materials,
        shaft,
        disks,
        added_masses: added,
        bearings,
        actuators,
        sensors,
        coupling: None,
        table_range: Default::default(),
    };
    cfg.validate("fe")?;
    Ok((cfg, notes))
}
