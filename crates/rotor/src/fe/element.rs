//! Timoshenko shaft element matrices for one bending plane, DOF `[w1, phi1, w2, phi2]`
//! (displacement and cross-section rotation, positive as the slope dw/dz).
//!
//! Source: Friswell, Penny, Garvey & Lees, *Dynamics of Rotating Machines* (2010), Sec. 5.4
//! (after Przemieniecki 1968 and Nelson 1980): with the shear parameter
//! `Phi = 12 E I / (kappa G A L^2)`, the stiffness `K_e`, translational mass `M_T`, rotary
//! inertia `M_R`, and the gyroscopic coupling between the two planes, which for a circular
//! section (`Ip = 2 I`) is `2 M_R` (Friswell Eq. 5.88-5.91).

use serde::{Deserialize, Serialize};

/// How the shear coefficient `kappa` of a circular (hollow) section is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShearCoefficient {
    /// Cowper (1966) for hollow circular sections, as Friswell (2010) Eq. (5.70):
    /// `kappa = 6 (1+nu)(1+r^2)^2 / ((7+6nu)(1+r^2)^2 + (20+12nu) r^2)`, `r = Di/Do`.
    Cowper,
    /// No shear deformation (Euler-Bernoulli bending, `Phi = 0`), rotary inertia kept.
    EulerBernoulli,
}

/// Geometric and material data of one shaft element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamSection {
    /// Element length (m).
    pub length: f64,
    /// Outer diameter (m).
    pub outer_diameter: f64,
    /// Inner diameter (m), 0 for a solid shaft.
    pub inner_diameter: f64,
    /// Young's modulus (Pa).
    pub e: f64,
    /// Shear modulus (Pa).
    pub g: f64,
    /// Density (kg/m^3).
    pub rho: f64,
}

impl BeamSection {
    /// Cross-section area.
    pub fn area(&self) -> f64 {
        std::f64::consts::PI / 4.0 * (self.outer_diameter.powi(2) - self.inner_diameter.powi(2))
    }
    /// Second moment of area about a diameter.
    pub fn inertia(&self) -> f64 {
        std::f64::consts::PI / 64.0 * (self.outer_diameter.powi(4) - self.inner_diameter.powi(4))
    }
    /// Poisson ratio implied by E and G.
    pub fn poisson(&self) -> f64 {
        self.e / (2.0 * self.g) - 1.0
    }
    /// Shear parameter `Phi` (Friswell Eq. 5.71).
    pub fn phi(&self, shear: ShearCoefficient) -> f64 {
        match shear {
            ShearCoefficient::EulerBernoulli => 0.0,
            ShearCoefficient::Cowper => {
                let nu = self.poisson();
                let r2 = (self.inner_diameter / self.outer_diameter).powi(2);
                let k = 6.0 * (1.0 + nu) * (1.0 + r2).powi(2)
                    / ((7.0 + 6.0 * nu) * (1.0 + r2).powi(2) + (20.0 + 12.0 * nu) * r2);
                12.0 * self.e * self.inertia() / (k * self.g * self.area() * self.length.powi(2))
            }
        }
    }
}

/// 4x4 element matrix for one plane.
pub type Mat4 = [[f64; 4]; 4];

/// Bending stiffness `K_e` (Friswell Eq. 5.89).
pub fn stiffness(s: &BeamSection, phi: f64) -> Mat4 {
    let l = s.length;
    let c = s.e * s.inertia() / ((1.0 + phi) * l.powi(3));
    let (a, b, d) = ((4.0 + phi) * l * l, (2.0 - phi) * l * l, 6.0 * l);
    scale(
        c,
        [[12.0, d, -12.0, d], [d, a, -d, b], [-12.0, -d, 12.0, -d], [d, b, -d, a]],
    )
}

/// Translational (consistent) mass `M_T` for mass per length `rho_a` (Friswell Eq. 5.90).
pub fn translational_mass(rho_a: f64, l: f64, phi: f64) -> Mat4 {
    let p = phi;
    let m1 = 312.0 + 588.0 * p + 280.0 * p * p;
    let m2 = (44.0 + 77.0 * p + 35.0 * p * p) * l;
    let m3 = 108.0 + 252.0 * p + 140.0 * p * p;
    let m4 = (26.0 + 63.0 * p + 35.0 * p * p) * l;
    let m5 = (8.0 + 14.0 * p + 7.0 * p * p) * l * l;
    let m6 = (6.0 + 14.0 * p + 7.0 * p * p) * l * l;
    let c = rho_a * l / (840.0 * (1.0 + p).powi(2));
    scale(
        c,
        [
            [m1, m2, m3, -m4],
            [m2, m5, m4, -m6],
            [m3, m4, m1, -m2],
            [-m4, -m6, -m2, m5],
        ],
    )
}

/// Rotary-inertia mass `M_R` for rotary inertia per length `rho_i` (Friswell Eq. 5.90).
/// The gyroscopic coupling of a circular section uses `2 M_R` with `rho_i` the diametral value.
pub fn rotary_mass(rho_i: f64, l: f64, phi: f64) -> Mat4 {
    let p = phi;
    let r1 = 36.0;
    let r2 = (3.0 - 15.0 * p) * l;
    let r3 = (4.0 + 5.0 * p + 10.0 * p * p) * l * l;
    let r4 = (1.0 + 5.0 * p - 5.0 * p * p) * l * l;
    let c = rho_i / (30.0 * (1.0 + p).powi(2) * l);
    scale(
        c,
        [
            [r1, r2, -r1, r2],
            [r2, r3, -r2, -r4],
            [-r1, -r2, r1, -r2],
            [r2, -r4, -r2, r3],
        ],
    )
}

fn scale(c: f64, m: Mat4) -> Mat4 {
    m.map(|row| row.map(|v| c * v))
}

/// Rigid-disk (or lumped) inertia: mass, diametral and polar moments of an annulus of
/// width `w` (Friswell Eq. 5.27): `Ip = m (Do^2 + Di^2) / 8`, `Id = Ip / 2 + m w^2 / 12`.
pub fn annulus_inertia(rho: f64, outer: f64, inner: f64, width: f64) -> (f64, f64, f64) {
    let m = rho * std::f64::consts::PI / 4.0 * (outer * outer - inner * inner) * width;
    let ip = m * (outer * outer + inner * inner) / 8.0;
    let id = ip / 2.0 + m * width * width / 12.0;
    (m, id, ip)
}
