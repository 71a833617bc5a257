//! Mesh generation and assembly of the FE rotor matrices `M`, `K`, `C`, `G`, with
//! `M q'' + (C + Omega G) q' + K q = B_u u` (Friswell et al. 2010, Sec. 5.5).
//!
//! Degrees of freedom, node-major: node `i` has `[x, theta_x, y, theta_y]` at `4i..4i+4`,
//! `theta_x` the section rotation in the x-z plane (positive as dx/dz) and `theta_y` the one
//! in the y-z plane (positive as dy/dz). In these coordinates the gyroscopic matrix of a
//! disk with polar inertia `Ip` is `G[theta_x, theta_y] = Ip`, `G[theta_y, theta_x] = -Ip`,
//! the same convention as the seed's Eq. (2.1) (`alpha = -theta_y`, `beta = theta_x`).

use super::config::FeRotorConfig;
use super::element::{annulus_inertia, rotary_mass, stiffness, translational_mass, BeamSection, Mat4};
use super::table::{SpeedBearing, TableRange};

use crate::error::{Result, RotorError};
use lti::Mat;

/// Index of a DOF.
pub fn dof(node: usize, k: usize) -> usize {
    4 * node + k
}
/// Local DOF offsets.
pub const X: usize = 0;
/// Rotation in the x-z plane.
pub const TX: usize = 1;
/// y displacement.
pub const Y: usize = 2;
/// Rotation in the y-z plane.
pub const TY: usize = 3;

/// An assembled FE rotor.
#[derive(Debug, Clone)]
pub struct FeRotor {
    /// Node positions (m).
    pub nodes: Vec<f64>,
    /// Mass matrix (shaft, sleeves, disks).
    pub m: Mat<f64>,
    /// Shaft bending stiffness.
    pub k_shaft: Mat<f64>,
    /// Gyroscopic matrix per rad/s of spin (skew-symmetric).
    pub g: Mat<f64>,
    /// Linear bearings' stiffness.
    pub k_bearings: Mat<f64>,
    /// Linear bearings' damping.
    pub c_bearings: Mat<f64>,
    /// Drive coupling stiffness.
    pub k_coupling: Mat<f64>,
    /// AMB negative position stiffness (ks at the actuator nodes).
    pub k_actuators: Mat<f64>,
    /// Current-to-force input matrix (ndof x 2 n_act): columns `[a1 x, a2 x, .., a1 y, a2 y, ..]`,
    /// scaled by each actuator's ki.
    pub b_current: Mat<f64>,
    /// Sensor output matrix (2 n_sens x ndof): rows `[s1 x, s2 x, .., s1 y, s2 y, ..]`.
    pub c_sensors: Mat<f64>,
    /// Total polar moment of inertia (kg m^2).
    pub polar_inertia: f64,
    /// Shaft damping (proportional, `alpha M_e + beta K_e` per element; zero for the
    /// `[fe]` description, which has none).
    pub c_shaft: Mat<f64>,
    /// Bearings and seals whose coefficients depend on speed (imported rotors); the
    /// constant bearings are in `k_bearings`, `c_bearings`.
    pub speed_bearings: Vec<SpeedBearing>,
    /// What a speed outside a coefficient table's range does.
    pub table_range: TableRange,
}

/// Rigid-body properties derived from the mass matrix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidBody {
    /// Total mass (kg).
    pub mass: f64,
    /// Axial position of the centre of mass (m).
    pub z_cm: f64,
    /// Transverse moment of inertia about the centre of mass (kg m^2).
    pub transverse_inertia: f64,
    /// Polar moment of inertia (kg m^2).
    pub polar_inertia: f64,
}

fn node_at(nodes: &[f64], z: f64, field: &str) -> Result<usize> {
    let len = nodes.last().copied().unwrap_or(1.0);
    nodes
        .iter()
        .position(|&n| (n - z).abs() <= 1e-9 * len.max(1.0))
        .ok_or_else(|| RotorError::InvalidParameter {
            field: field.to_string(),
            value: z.to_string(),
            allowed: "a position on the shaft".into(),
        })
}

pub(crate) fn add4(m: &mut Mat<f64>, dofs: [usize; 4], e: &Mat4, s: f64) {
    for (a, &i) in dofs.iter().enumerate() {
        for (b, &j) in dofs.iter().enumerate() {
            m[(i, j)] += s * e[a][b];
        }
    }
}

pub(crate) fn add4_cross(m: &mut Mat<f64>, rows: [usize; 4], cols: [usize; 4], e: &Mat4, s: f64) {
    for (a, &i) in rows.iter().enumerate() {
        for (b, &j) in cols.iter().enumerate() {
            m[(i, j)] += s * e[a][b];
        }
    }
}

/// Largest shaft mesh (elements) the dense FE model takes: 2004 DOF, about 0.2 GB of
/// matrices and seconds per eigensolution on a laptop; beam elements converge within a few
/// dozen elements (the mesh study), so more buys nothing.
pub const MAX_ELEMENTS: usize = 500;

impl FeRotor {
    /// Meshes and assembles `cfg` with its own mesh (`nodes_m`, else its target element
    /// count).
    pub fn new(cfg: &FeRotorConfig) -> Result<Self> {
        match &cfg.nodes_m {
            Some(nodes) => {
                cfg.validate("fe")?;
                Self::assemble(cfg, nodes.clone())
            }
            None => Self::with_elements(cfg, cfg.elements),
        }
    }

    /// Meshes with a given target element count (for mesh studies; `nodes_m` is not used)
    /// and assembles.
    pub fn with_elements(cfg: &FeRotorConfig, elements: usize) -> Result<Self> {
        cfg.validate("fe")?;
        if !(1..=MAX_ELEMENTS).contains(&elements) {
            // Dense 4 (N + 1) DOF matrices and O(n^3) eigensolutions: say what a larger mesh
            // would cost before allocating anything.
            let n = 4.0 * (elements as f64 + 1.0);
            return Err(RotorError::InvalidParameter {
                field: "elements".into(),
                value: elements.to_string(),
                allowed: format!(
                    "1..={MAX_ELEMENTS} (a mesh of {elements} elements needs about {:.1} GB of dense matrices and \
                     {:.0e} flops per eigensolution)",
                    6.0 * n * n * 8.0 / 1e9,
                    10.0 * n * n * n
                ),
            });
        }
        Self::assemble(cfg, super::mesh::mesh(cfg, elements))
    }

    /// Assembles `cfg` on the mesh `nodes` (a node at every feature).
    fn assemble(cfg: &FeRotorConfig, nodes: Vec<f64>) -> Result<Self> {
        let nn = nodes.len();
        let nd = 4 * nn;
        let z = || Mat::<f64>::zeros(nd, nd);
        let (mut m, mut k, mut g) = (z(), z(), z());
        let mut polar = 0.0;
        // Shaft sections: element e spans nodes e, e+1; its section is the one holding its midpoint.
        let mut bounds = Vec::new();
        let mut acc = 0.0;
        for s in &cfg.shaft {
            bounds.push((acc, acc + s.length_m, s));
            acc += s.length_m;
        }
        for e in 0..nn - 1 {
            let (z0, z1) = (nodes[e], nodes[e + 1]);
            let mid = 0.5 * (z0 + z1);
            let sec = bounds
                .iter()
                .find(|(a, b, _)| mid >= *a && mid <= *b)
                .map(|t| t.2)
                .unwrap_or(cfg.shaft.last().unwrap());
            let mat = cfg.material("shaft.material", &sec.material)?;
            let bs = BeamSection {
                length: z1 - z0,
                outer_diameter: sec.outer_diameter_m,
                inner_diameter: sec.inner_diameter_m,
                e: mat.e_pa,
                g: mat.shear_modulus(),
                rho: mat.rho_kg_m3,
            };
            let phi = bs.phi(cfg.shear);
            let xd = [dof(e, X), dof(e, TX), dof(e + 1, X), dof(e + 1, TX)];
            let yd = [dof(e, Y), dof(e, TY), dof(e + 1, Y), dof(e + 1, TY)];
            let ke = stiffness(&bs, phi);
            let mut add_inertia = |rho_a: f64, rho_i: f64, phi: f64| {
                let mt = translational_mass(rho_a, bs.length, phi);
                let mr = rotary_mass(rho_i, bs.length, phi);
                for d in [xd, yd] {
                    add4(&mut m, d, &mt, 1.0);
                    add4(&mut m, d, &mr, 1.0);
                }
                // Friswell Eq. (5.91): G couples the planes with 2 M_R (Ip = 2 I per length).
                add4_cross(&mut g, xd, yd, &mr, 2.0);
                add4_cross(&mut g, yd, xd, &mr, -2.0);
                2.0 * rho_i * bs.length
            };
            polar += add_inertia(bs.rho * bs.area(), bs.rho * bs.inertia(), phi);
            for sl in &cfg.added_masses {
                if mid > sl.start_m && mid < sl.end_m {
                    let sm = cfg.material("added_masses.material", &sl.material)?;
                    let sb = BeamSection {
                        outer_diameter: sl.outer_diameter_m,
                        inner_diameter: sl.inner_diameter_m,
                        e: sm.e_pa,
                        g: sm.shear_modulus(),
                        rho: sm.rho_kg_m3,
                        ..bs
                    };
                    if sl.as_element {
                        // A Timoshenko element of its own (ROSS's second element on a node
                        // pair): its own shear parameter and bending stiffness.
                        let sphi = sb.phi(cfg.shear);
                        polar += add_inertia(sb.rho * sb.area(), sb.rho * sb.inertia(), sphi);
                        for d in [xd, yd] {
                            add4(&mut k, d, &stiffness(&sb, sphi), 1.0);
                        }
                    } else {
                        polar += add_inertia(sb.rho * sb.area(), sb.rho * sb.inertia(), phi);
                    }
                }
            }
            for d in [xd, yd] {
                add4(&mut k, d, &ke, 1.0);
            }
        }
        for (i, d) in cfg.disks.iter().enumerate() {
            let n = node_at(&nodes, d.position_m, &format!("fe.disks[{i}].position_m"))?;
            let (mass, id, ip) = match (&d.annulus, &d.lumped) {
                (Some(a), _) => annulus_inertia(
                    cfg.material("disks.annulus.material", &a.material)?.rho_kg_m3,
                    a.outer_diameter_m,
                    a.inner_diameter_m,
                    a.width_m,
                ),
                (_, Some(l)) => (l.mass_kg, l.id_kg_m2, l.ip_kg_m2),
                _ => unreachable!("validated: exactly one of annulus and lumped"),
            };
            for (t, r) in [(X, TX), (Y, TY)] {
                m[(dof(n, t), dof(n, t))] += mass;
                m[(dof(n, r), dof(n, r))] += id;
            }
            g[(dof(n, TX), dof(n, TY))] += ip;
            g[(dof(n, TY), dof(n, TX))] -= ip;
            polar += ip;
        }
        let (mut kb, mut cb, mut kc, mut ka) = (z(), z(), z(), z());
        let mut speed_bearings = Vec::new();
        for (i, b) in cfg.bearings.iter().enumerate() {
            let n = node_at(&nodes, b.position_m, &format!("fe.bearings[{i}].position_m"))?;
            if let Some(t) = &b.table {
                speed_bearings.push(t.speed_bearing(&b.name, n, &format!("fe.bearings[{i}] ({})", b.name))?);
                continue;
            }
            let (x, y) = (dof(n, X), dof(n, Y));
            for (mm, vals) in [
                (&mut kb, [b.kxx, b.kxy, b.kyx, b.kyy]),
                (&mut cb, [b.cxx, b.cxy, b.cyx, b.cyy]),
            ] {
                mm[(x, x)] += vals[0];
                mm[(x, y)] += vals[1];
                mm[(y, x)] += vals[2];
                mm[(y, y)] += vals[3];
            }
        }
        if let Some(c) = &cfg.coupling {
            let n = node_at(&nodes, c.position_m, "fe.coupling.position_m")?;
            kc[(dof(n, X), dof(n, X))] += c.k_n_per_m;
            kc[(dof(n, Y), dof(n, Y))] += c.k_n_per_m;
        }
        let na = cfg.actuators.len();
        let mut bu = Mat::<f64>::zeros(nd, 2 * na);
        for (i, a) in cfg.actuators.iter().enumerate() {
            let n = node_at(&nodes, a.position_m, &format!("fe.actuators[{i}].position_m"))?;
            ka[(dof(n, X), dof(n, X))] += a.ks_n_per_m;
            ka[(dof(n, Y), dof(n, Y))] += a.ks_n_per_m;
            bu[(dof(n, X), i)] = a.ki_n_per_a;
            bu[(dof(n, Y), na + i)] = a.ki_n_per_a;
        }
        let ns = cfg.sensors.len();
        let mut cs = Mat::<f64>::zeros(2 * ns, nd);
        for (i, s) in cfg.sensors.iter().enumerate() {
            let n = node_at(&nodes, s.position_m, &format!("fe.sensors[{i}].position_m"))?;
            cs[(i, dof(n, X))] = 1.0;
            cs[(ns + i, dof(n, Y))] = 1.0;
        }
        Ok(FeRotor {
            nodes,
            m,
            k_shaft: k,
            g,
            k_bearings: kb,
            c_bearings: cb,
            k_coupling: kc,
            k_actuators: ka,
            b_current: bu,
            c_sensors: cs,
            polar_inertia: polar,
            c_shaft: Mat::zeros(nd, nd),
            speed_bearings,
            table_range: cfg.table_range,
        })
    }

    /// Number of degrees of freedom.
    pub fn ndof(&self) -> usize {
        self.m.nrows()
    }

    /// Rigid-body properties from the mass matrix (x plane).
    pub fn rigid_body(&self) -> RigidBody {
        let nd = self.ndof();
        let vec = |f: &dyn Fn(usize) -> (f64, f64)| {
            Mat::from_fn(nd, 1, |i, _| {
                let (node, k) = (i / 4, i % 4);
                let (x, t) = f(node);
                match k {
                    X => x,
                    TX => t,
                    _ => 0.0,
                }
            })
        };
        let q = |a: &Mat<f64>, b: &Mat<f64>| (a.transpose() * &self.m * b)[(0, 0)];
        let t = vec(&|_| (1.0, 0.0));
        let zr = vec(&|n| (self.nodes[n], 1.0));
        let mass = q(&t, &t);
        let z_cm = q(&t, &zr) / mass;
        let r = vec(&|n| (self.nodes[n] - z_cm, 1.0));
        RigidBody {
            mass,
            z_cm,
            transverse_inertia: q(&r, &r),
            polar_inertia: self.polar_inertia,
        }
    }

    /// Node index at an axial position (must be a mesh node).
    pub fn node_at(&self, z: f64) -> Result<usize> {
        node_at(&self.nodes, z, "position")
    }
}
