//! Rotors saved by ROSS (`Rotor.save`, TOML; ross-rotordynamics 2.3): one table per
//! element named `"<Type>_<tag>"`. Read here: `ShaftElement` (uniform or conical, [`super::taper`]; `L, idl, odl, idr,
//! odr, n`, a `material` table `rho, E, G_s`, proportional damping `alpha, beta`, the shear,
//! rotary-inertia and gyroscopic switches), `DiskElement` (`n, m, Id, Ip`), and
//! `BearingElement`, `SealElement`, `BallBearingElement`, `RollerBearingElement` and
//! `MagneticBearingElement` by their saved coefficients (`kxx .. myy`, scalars or tables
//! over `frequency`, rad/s; ROSS reads them back "as-is without recomputation" too, and
//! evaluates them at the rotor speed); a magnetic bearing's electromagnet and PID
//! parameters also make it an AMB actuator and collocated sensor ([`super::ross_amb`]). Only lateral motion is modelled: ROSS's axial and
//! torsional DOFs (`kzz, czz, mzz`, and the modes they give) have no counterpart.
//!
//! Refused with an error naming the element: axial load or torque,
//! a shear method other than Cowper's, bearings linked to another node (`n_link`), element
//! types amb does not model, and node numbering with gaps or disagreeing lengths.

use super::element::{BeamSection, ShearCoefficient};
use super::elements::{NodeInertia, ShaftElement};
use super::ross_amb::RossAmb;
use super::table::{Coefficient, SpeedBearing, TableRange};
use super::taper::TaperedSection;
use super::FeRotor;
use crate::error::{Result, RotorError};
use toml::{Table, Value};

/// Bearing-like element types read by their saved coefficients.
pub(crate) const BEARING_TYPES: [&str; 5] = [
    "BearingElement",
    "SealElement",
    "BallBearingElement",
    "RollerBearingElement",
    "MagneticBearingElement",
];

/// What an import read.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct RossSummary {
    /// ROSS version of the file, if it says.
    pub ross_version: Option<String>,
    /// Shaft elements.
    pub shaft_elements: usize,
    /// Disks.
    pub disks: usize,
    /// Bearings (all bearing-like types).
    pub bearings: usize,
    /// Of which seals.
    pub seals: usize,
    /// Of which magnetic bearings (modal analysis by their saved equivalent coefficients,
    /// as ROSS; the AMB plant and the closed loop from their parameters, `ambs`).
    pub magnetic_bearings: usize,
    /// The magnetic bearings' electromagnet and PID parameters, where the file has them.
    pub ambs: Vec<RossAmb>,
    /// Nodes.
    pub nodes: usize,
}

fn invalid(field: String, value: impl ToString, allowed: &str) -> RotorError {
    RotorError::InvalidParameter {
        field,
        value: value.to_string(),
        allowed: allowed.into(),
    }
}

/// A number (integer or float) field of `t`.
fn num(t: &Table, el: &str, key: &str) -> Result<f64> {
    match t.get(key) {
        Some(Value::Float(v)) if v.is_finite() => Ok(*v),
        Some(Value::Integer(v)) => Ok(*v as f64),
        Some(v) => Err(invalid(format!("\"{el}\".{key}"), v, "a finite number")),
        None => Err(invalid(format!("\"{el}\".{key}"), "missing", "a number")),
    }
}

fn num_or(t: &Table, el: &str, key: &str, default: f64) -> Result<f64> {
    if t.contains_key(key) {
        num(t, el, key)
    } else {
        Ok(default)
    }
}

fn flag(t: &Table, el: &str, key: &str) -> Result<bool> {
    match t.get(key) {
        None => Ok(true),
        Some(Value::Boolean(b)) => Ok(*b),
        Some(v) => Err(invalid(format!("\"{el}\".{key}"), v, "true or false")),
    }
}

fn node(t: &Table, el: &str) -> Result<usize> {
    match t.get("n") {
        Some(Value::Integer(n)) if *n >= 0 => Ok(*n as usize),
        Some(v) => Err(invalid(format!("\"{el}\".n"), v, "a node index >= 0")),
        None => Err(invalid(format!("\"{el}\".n"), "missing", "a node index")),
    }
}

/// A coefficient: a number, or a list of numbers (one per `frequency`).
pub(crate) fn list(t: &Table, el: &str, key: &str) -> Result<Vec<f64>> {
    match t.get(key) {
        None => Ok(vec![0.0]),
        Some(Value::Array(a)) => a
            .iter()
            .map(|v| match v {
                Value::Float(x) => Ok(*x),
                Value::Integer(x) => Ok(*x as f64),
                other => Err(invalid(format!("\"{el}\".{key}"), other, "numbers")),
            })
            .collect(),
        Some(_) => Ok(vec![num(t, el, key)?]),
    }
}

fn shaft_element(name: &str, t: &Table) -> Result<ShaftElement> {
    let f = |k: &str| num(t, name, k);
    let (l, idl, odl, idr, odr) = (f("L")?, f("idl")?, f("odl")?, f("idr")?, f("odr")?);
    for key in ["axial_force", "torque"] {
        let v = num_or(t, name, key, 0.0)?;
        if v != 0.0 {
            return Err(invalid(
                format!("\"{name}\".{key}"),
                v,
                "0 (axial load and torque are not modelled)",
            ));
        }
    }
    let ends = TaperedSection {
        length: l,
        left: (odl, idl),
        right: (odr, idr),
        e: 1.0,
        g: 1.0,
        rho: 1.0,
    };
    if !ends.is_valid() {
        return Err(invalid(
            format!("\"{name}\".L/idl/odl/idr/odr"),
            format!("{l}/{idl}/{odl}/{idr}/{odr}"),
            "L > 0, 0 <= idl < odl, 0 <= idr < odr",
        ));
    }
    let shear = if flag(t, name, "shear_effects")? {
        match t.get("shear_method_calc").and_then(Value::as_str) {
            None | Some("cowper") => ShearCoefficient::Cowper,
            Some(other) => {
                return Err(invalid(format!("\"{name}\".shear_method_calc"), other, "\"cowper\""));
            }
        }
    } else {
        ShearCoefficient::EulerBernoulli
    };
    let mat = match t.get("material") {
        Some(Value::Table(m)) => m,
        _ => {
            return Err(invalid(
                format!("\"{name}\".material"),
                "missing",
                "a table with rho, E, G_s",
            ))
        }
    };
    let mname = format!("{name}.material");
    let (rho, e, g) = (
        num(mat, &mname, "rho")?,
        num(mat, &mname, "E")?,
        num(mat, &mname, "G_s")?,
    );
    if !(rho > 0.0 && e > 0.0 && g > 0.0) {
        return Err(invalid(
            format!("\"{mname}\""),
            format!("rho {rho}, E {e}, G_s {g}"),
            "all > 0",
        ));
    }
    Ok(ShaftElement {
        name: format!("\"{name}\""),
        node: node(t, name)?,
        section: BeamSection {
            length: l,
            outer_diameter: odl,
            inner_diameter: idl,
            e,
            g,
            rho,
        },
        taper: (idl != idr || odl != odr).then_some((odr, idr)),
        shear,
        rotary_inertia: flag(t, name, "rotary_inertia")?,
        gyroscopic: flag(t, name, "gyroscopic")?,
        alpha: num_or(t, name, "alpha", 0.0)?,
        beta: num_or(t, name, "beta", 0.0)?,
    })
}

fn bearing(name: &str, t: &Table) -> Result<SpeedBearing> {
    if t.contains_key("n_link") {
        return Err(RotorError::Unsupported {
            what: format!("\"{name}\""),
            reason: "a bearing linked to another node (n_link): amb's bearings connect a node to ground".into(),
        });
    }
    let freq = if t.contains_key("frequency") {
        list(t, name, "frequency")?
    } else {
        Vec::new()
    };
    let coef = |key: &str| -> Result<Coefficient> {
        let y = list(t, name, key)?;
        Coefficient::table(&format!("\"{name}\".{key} over frequency"), &freq, &y)
    };
    let four = |p: &str| -> Result<[Coefficient; 4]> {
        Ok([
            coef(&format!("{p}xx"))?,
            coef(&format!("{p}xy"))?,
            coef(&format!("{p}yx"))?,
            coef(&format!("{p}yy"))?,
        ])
    };
    Ok(SpeedBearing {
        name: name.to_string(),
        node: node(t, name)?,
        k: four("k")?,
        c: four("c")?,
        m: four("m")?,
    })
}

/// A ROSS file read into amb's elements.
pub(crate) struct Parsed {
    /// The TOML document.
    pub doc: Table,
    /// Shaft elements, sorted by node.
    pub shaft: Vec<ShaftElement>,
    /// Disks.
    pub disks: Vec<NodeInertia>,
    /// Disk tags, in `disks` order.
    pub disk_names: Vec<String>,
    /// Bearings.
    pub bearings: Vec<SpeedBearing>,
    /// Node positions (m).
    pub nodes: Vec<f64>,
    /// What was read.
    pub summary: RossSummary,
}

/// Reads a ROSS rotor file's text into an FE rotor; `range` is what a speed outside a
/// coefficient table does.
pub fn from_toml(text: &str, range: TableRange) -> Result<(FeRotor, RossSummary)> {
    let p = parse(text)?;
    let mut rotor = FeRotor::from_elements(p.nodes, &p.shaft, &p.disks, p.bearings, range)?;
    rotor.set_ambs(&p.summary.ambs);
    Ok((rotor, p.summary))
}

/// Reads and checks a ROSS rotor file's text.
pub(crate) fn parse(text: &str) -> Result<Parsed> {
    let doc: Table = text.parse().map_err(|e: toml::de::Error| {
        invalid(
            "ROSS file".into(),
            e.message().replace('\n', " "),
            "a TOML file written by ROSS's Rotor.save",
        )
    })?;
    let mut summary = RossSummary {
        ross_version: doc.get("ross_version").and_then(Value::as_str).map(str::to_string),
        ..RossSummary::default()
    };
    let (mut shaft, mut disks, mut bearings) = (Vec::new(), Vec::new(), Vec::new());
    let mut disk_names = Vec::new();
    for (name, v) in &doc {
        let Value::Table(t) = v else { continue };
        if name == "parameters" {
            continue;
        }
        let kind = name.split('_').next().unwrap_or("");
        match kind {
            "ShaftElement" => shaft.push(shaft_element(name, t)?),
            "DiskElement" => {
                let d = NodeInertia {
                    node: node(t, name)?,
                    mass: num(t, name, "m")?,
                    id: num(t, name, "Id")?,
                    ip: num(t, name, "Ip")?,
                };
                if !(d.mass >= 0.0 && d.id >= 0.0 && d.ip >= 0.0) {
                    return Err(invalid(
                        format!("\"{name}\".m/Id/Ip"),
                        format!("{}/{}/{}", d.mass, d.id, d.ip),
                        ">= 0",
                    ));
                }
                disks.push(d);
                disk_names.push(name.clone());
            }
            k if BEARING_TYPES.contains(&k) => {
                let b = bearing(name, t)?;
                let amb = RossAmb::from_table(name, b.node, t)?;
                summary.seals += usize::from(k == "SealElement");
                summary.magnetic_bearings += usize::from(k == "MagneticBearingElement" || amb.is_some());
                summary.ambs.extend(amb);
                bearings.push(b);
            }
            other => {
                return Err(RotorError::Unsupported {
                    what: format!("\"{name}\""),
                    reason: format!(
                        "element type {other} is not modelled by amb (read: ShaftElement, DiskElement, {})",
                        BEARING_TYPES.join(", ")
                    ),
                })
            }
        }
    }
    if shaft.is_empty() {
        return Err(invalid(
            "ROSS file".into(),
            "no ShaftElement",
            "at least one shaft element",
        ));
    }
    shaft.sort_by_key(|e| e.node);
    let last = shaft[shaft.len() - 1].node;
    let mut nodes = vec![0.0];
    for n in 0..=last {
        let here: Vec<&ShaftElement> = shaft.iter().filter(|e| e.node == n).collect();
        let Some(first) = here.first() else {
            return Err(invalid(
                format!("shaft elements at node {n}"),
                "none",
                &format!("consecutive node numbers 0..={last} (no gaps)"),
            ));
        };
        let l = first.section.length;
        if let Some(odd) = here.iter().find(|e| (e.section.length - l).abs() > 1e-12 * l) {
            return Err(invalid(
                format!("{}.L", odd.name),
                odd.section.length,
                &format!("{l} m, the length of {} on the same node pair", first.name),
            ));
        }
        nodes.push(nodes[n] + l);
    }
    summary.shaft_elements = shaft.len();
    summary.disks = disks.len();
    summary.bearings = bearings.len();
    summary.nodes = nodes.len();
    Ok(Parsed {
        doc,
        shaft,
        disks,
        disk_names,
        bearings,
        nodes,
        summary,
    })
}
