//! Assembly from an explicit element list (node-numbered, as ROSS describes a rotor): shaft
//! elements between consecutive nodes (several may share a node pair: a sleeve modelled as
//! a second, parallel element), rigid inertias at nodes and bearings with speed-dependent
//! coefficients. The element matrices are those of [`super::element`] (Friswell et al.
//! 2010, Sec. 5.4); shaft damping is proportional per element, `C_e = alpha M_e + beta K_e`
//! (ROSS's `ShaftElement.C`).

use super::assembly::{add4, add4_cross, dof, FeRotor, TX, TY, X, Y};
use super::config::bad;
use super::element::{rotary_mass, stiffness, translational_mass, BeamSection, Mat4, ShearCoefficient};
use super::table::{SpeedBearing, TableRange};
use super::taper::TaperedSection;
use crate::error::Result;
use lti::Mat;

/// A shaft element between nodes `node` and `node + 1`: uniform, or conical when `taper`
/// gives the right end's diameters (then `section` holds the left end's).
#[derive(Debug, Clone, PartialEq)]
pub struct ShaftElement {
    /// Name (for errors).
    pub name: String,
    /// Left node.
    pub node: usize,
    /// Geometry and material (of the left end for a conical element).
    pub section: BeamSection,
    /// Outer and inner diameter (m) at the right end of a conical element
    /// ([`super::taper`]); `None` for a uniform element.
    pub taper: Option<(f64, f64)>,
    /// Shear deformation.
    pub shear: ShearCoefficient,
    /// Whether the rotary inertia `M_R` is included.
    pub rotary_inertia: bool,
    /// Whether the gyroscopic coupling is included.
    pub gyroscopic: bool,
    /// Mass-proportional damping (1/s).
    pub alpha: f64,
    /// Stiffness-proportional damping (s).
    pub beta: f64,
}

/// A rigid inertia (disk) at a node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NodeInertia {
    /// Node.
    pub node: usize,
    /// Mass (kg).
    pub mass: f64,
    /// Diametral moment of inertia (kg m^2).
    pub id: f64,
    /// Polar moment of inertia (kg m^2).
    pub ip: f64,
}

/// One plane's stiffness, translational and rotary mass of an element, and its polar
/// moment of inertia: Friswell's uniform element or the conical one of [`super::taper`].
fn element_matrices(el: &ShaftElement) -> (Mat4, Mat4, Mat4, f64) {
    let bs = &el.section;
    match el.taper {
        None => {
            let phi = bs.phi(el.shear);
            (
                stiffness(bs, phi),
                translational_mass(bs.rho * bs.area(), bs.length, phi),
                rotary_mass(bs.rho * bs.inertia(), bs.length, phi),
                2.0 * bs.rho * bs.inertia() * bs.length,
            )
        }
        Some(right) => {
            let t = TaperedSection {
                length: bs.length,
                left: (bs.outer_diameter, bs.inner_diameter),
                right,
                e: bs.e,
                g: bs.g,
                rho: bs.rho,
            };
            let m = t.matrices(el.shear);
            (m.k, m.mt, m.mr, m.polar)
        }
    }
}

impl FeRotor {
    /// Assembles a rotor from node positions (m, increasing) and elements; every shaft
    /// element's length must be its node spacing, every node index in range.
    pub fn from_elements(
        nodes: Vec<f64>,
        shaft: &[ShaftElement],
        disks: &[NodeInertia],
        bearings: Vec<SpeedBearing>,
        table_range: TableRange,
    ) -> Result<Self> {
        let nn = nodes.len();
        if nn < 2 || nn - 1 > super::assembly::MAX_ELEMENTS {
            return Err(bad(
                "nodes".into(),
                nn,
                format!("2..={} nodes", super::assembly::MAX_ELEMENTS + 1),
            ));
        }
        let nd = 4 * nn;
        let z = || Mat::<f64>::zeros(nd, nd);
        let (mut m, mut k, mut g, mut c) = (z(), z(), z(), z());
        let mut polar = 0.0;
        for el in shaft {
            let e = el.node;
            if e + 1 >= nn {
                return Err(bad(
                    format!("{}.n", el.name),
                    e,
                    format!("0..={} (a node pair)", nn - 2),
                ));
            }
            let span = nodes[e + 1] - nodes[e];
            if (el.section.length - span).abs() > 1e-9 * span.abs().max(1e-3) {
                return Err(bad(
                    format!("{}.L", el.name),
                    el.section.length,
                    format!("the spacing of nodes {e} and {} ({span} m)", e + 1),
                ));
            }
            let (ke, mt, mr, el_polar) = element_matrices(el);
            let xd = [dof(e, X), dof(e, TX), dof(e + 1, X), dof(e + 1, TX)];
            let yd = [dof(e, Y), dof(e, TY), dof(e + 1, Y), dof(e + 1, TY)];
            for d in [xd, yd] {
                add4(&mut k, d, &ke, 1.0);
                add4(&mut m, d, &mt, 1.0);
                add4(&mut c, d, &mt, el.alpha);
                add4(&mut c, d, &ke, el.beta);
                if el.rotary_inertia {
                    add4(&mut m, d, &mr, 1.0);
                    add4(&mut c, d, &mr, el.alpha);
                }
            }
            if el.gyroscopic {
                // Friswell Eq. (5.91): G couples the planes with 2 M_R.
                add4_cross(&mut g, xd, yd, &mr, 2.0);
                add4_cross(&mut g, yd, xd, &mr, -2.0);
            }
            polar += el_polar;
        }
        for d in disks {
            if d.node >= nn {
                return Err(bad("disk.n".into(), d.node, format!("0..={}", nn - 1)));
            }
            let n = d.node;
            for (t, r) in [(X, TX), (Y, TY)] {
                m[(dof(n, t), dof(n, t))] += d.mass;
                m[(dof(n, r), dof(n, r))] += d.id;
            }
            g[(dof(n, TX), dof(n, TY))] += d.ip;
            g[(dof(n, TY), dof(n, TX))] -= d.ip;
            polar += d.ip;
        }
        if let Some(b) = bearings.iter().find(|b| b.node >= nn) {
            return Err(bad(format!("{}.n", b.name), b.node, format!("0..={}", nn - 1)));
        }
        Ok(FeRotor {
            nodes,
            m,
            k_shaft: k,
            g,
            k_bearings: z(),
            c_bearings: z(),
            k_coupling: z(),
            k_actuators: z(),
            b_current: Mat::zeros(nd, 0),
            c_sensors: Mat::zeros(0, nd),
            polar_inertia: polar,
            c_shaft: c,
            speed_bearings: bearings,
            table_range,
        })
    }

    /// Mass, stiffness and damping of the supported rotor at `omega` (rad/s): the shaft,
    /// the constant bearings and coupling, and the speed-dependent bearings at that speed.
    pub fn supported_at(&self, omega: f64) -> Result<(Mat<f64>, Mat<f64>, Mat<f64>)> {
        let mut m = self.m.clone();
        let mut k = &self.k_shaft + &self.k_bearings + &self.k_coupling;
        let mut c = &self.c_shaft + &self.c_bearings;
        for b in &self.speed_bearings {
            let (kb, cb, mb) = b.at(omega, self.table_range)?;
            let (x, y) = (dof(b.node, X), dof(b.node, Y));
            for (mat, v) in [(&mut k, kb), (&mut c, cb), (&mut m, mb)] {
                mat[(x, x)] += v[0];
                mat[(x, y)] += v[1];
                mat[(y, x)] += v[2];
                mat[(y, y)] += v[3];
            }
        }
        Ok((m, k, c))
    }

    /// Makes the AMBs actuators (ks on both axes, ki as the current gain) with collocated
    /// sensors, replacing any actuators and sensors: the open-loop AMB plant.
    pub fn set_ambs(&mut self, ambs: &[super::ross_amb::RossAmb]) {
        let (nd, na) = (self.ndof(), ambs.len());
        self.k_actuators = Mat::zeros(nd, nd);
        self.b_current = Mat::zeros(nd, 2 * na);
        self.c_sensors = Mat::zeros(2 * na, nd);
        for (i, a) in ambs.iter().enumerate() {
            for (axis, col) in [(X, i), (Y, na + i)] {
                let d = dof(a.node, axis);
                self.k_actuators[(d, d)] += a.ks();
                self.b_current[(d, col)] = a.ki();
                self.c_sensors[(col, d)] = 1.0;
            }
        }
    }

    /// Whether anything holds the rotor (bearings or coupling).
    pub fn is_supported(&self) -> bool {
        self.k_bearings.norm_max() > 0.0 || self.k_coupling.norm_max() > 0.0 || !self.speed_bearings.is_empty()
    }
}
