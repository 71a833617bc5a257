//! Tapered (conical) Timoshenko shaft elements, one bending plane, DOF `[w1, phi1, w2, phi2]`
//! as in [`super::element`]: outer and inner radii linear along the element.
//!
//! Source: Genta & Gugliotta, "A conical element for finite element rotor dynamics",
//! J. Sound Vib. 120 (1988) 175-182, in the form ROSS 2.3.0's `ShaftElement` assembles it
//! (its `M`, `K` and `G` with `idl, odl, idr, odr`): the area and second moment along the
//! element are polynomials in `xi = z / L` with the geometric coefficients `a1, b1` (area) and
//! `a2, b2, gamma, delta` (second moment) of the left section; the shear parameter `Phi` is
//! taken at the mid-length section, the Cowper coefficient at the mean diameters. With equal
//! ends every coefficient vanishes and the matrices are the uniform ones (Friswell et al.
//! 2010, Eq. 5.89-5.90), which the tests check.

use super::element::{Mat4, ShearCoefficient};
use std::f64::consts::PI;

/// A conical element: length, diameters at both ends and material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaperedSection {
    /// Element length (m).
    pub length: f64,
    /// Outer and inner diameter at the left node (m).
    pub left: (f64, f64),
    /// Outer and inner diameter at the right node (m).
    pub right: (f64, f64),
    /// Young's modulus (Pa).
    pub e: f64,
    /// Shear modulus (Pa).
    pub g: f64,
    /// Density (kg/m^3).
    pub rho: f64,
}

/// One plane's element matrices of a conical element and its polar moment of inertia.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaperMatrices {
    /// Bending stiffness.
    pub k: Mat4,
    /// Translational mass.
    pub mt: Mat4,
    /// Rotary-inertia mass (the gyroscopic coupling is `2 mr`, as for uniform elements).
    pub mr: Mat4,
    /// Polar moment of inertia of the element (kg m^2).
    pub polar: f64,
}

/// Geometric coefficients of Genta & Gugliotta (1988): `A(xi) = A_l (1 + a1 xi + b1 xi^2)`,
/// `I(xi) = I_l (1 + a2 xi + b2 xi^2 + gamma xi^3 + delta xi^4)`.
struct Shape {
    a_l: f64,
    i_l: f64,
    a1: f64,
    b1: f64,
    a2: f64,
    b2: f64,
    gamma: f64,
    delta: f64,
}

impl TaperedSection {
    fn shape(&self) -> Shape {
        let (roj, rij) = (self.left.0 / 2.0, self.left.1 / 2.0);
        let (rok, rik) = (self.right.0 / 2.0, self.right.1 / 2.0);
        let a_l = PI * (self.left.0.powi(2) - self.left.1.powi(2)) / 4.0;
        let i_l = PI * (self.left.0.powi(4) - self.left.1.powi(4)) / 64.0;
        let (dro, dri) = (rok - roj, rik - rij);
        Shape {
            a_l,
            i_l,
            a1: 2.0 * PI * (roj * dro - rij * dri) / a_l,
            b1: PI * (dro * dro - dri * dri) / a_l,
            a2: PI * (roj.powi(3) * dro - rij.powi(3) * dri) / i_l,
            b2: 3.0 * PI * (roj * roj * dro * dro - rij * rij * dri * dri) / (2.0 * i_l),
            gamma: PI * (roj * dro.powi(3) - rij * dri.powi(3)) / i_l,
            delta: PI * (dro.powi(4) - dri.powi(4)) / (4.0 * i_l),
        }
    }

    /// Whether the diameters are valid: positive length, `0 <= inner < outer` at both ends.
    pub fn is_valid(&self) -> bool {
        let end = |(o, i): (f64, f64)| o > 0.0 && i >= 0.0 && i < o;
        self.length > 0.0 && end(self.left) && end(self.right)
    }

    /// The element matrices with the given shear model.
    pub fn matrices(&self, shear: ShearCoefficient) -> TaperMatrices {
        let s = self.shape();
        let l = self.length;
        // Mid-length area and second moment (xi = 1/2).
        let area = s.a_l * (1.0 + s.a1 * 0.5 + s.b1 * 0.25);
        let ie = s.i_l * (1.0 + s.a2 * 0.5 + s.b2 * 0.25 + s.gamma * 0.125 + s.delta * 0.0625);
        let phi = match shear {
            ShearCoefficient::EulerBernoulli => 0.0,
            ShearCoefficient::Cowper => {
                let nu = self.e / (2.0 * self.g) - 1.0;
                let r = (self.left.1 + self.right.1) / (self.left.0 + self.right.0);
                let (r2, r12) = (r * r, (1.0 + r * r).powi(2));
                let kappa = 6.0 * r12 * (1.0 + nu) / (r12 * (7.0 + 6.0 * nu) + r2 * (20.0 + 12.0 * nu));
                12.0 * self.e * ie / (self.g * kappa * area * l * l)
            }
        };
        let (ro, ri) = (
            [self.left.0 / 2.0, self.right.0 / 2.0],
            [self.left.1 / 2.0, self.right.1 / 2.0],
        );
        let quartic = |r: [f64; 2]| {
            let (j, k) = (r[0], r[1]);
            j.powi(4) + j.powi(3) * k + j * j * k * k + j * k.powi(3) + k.powi(4)
        };
        TaperMatrices {
            k: stiffness(&s, l, phi, ie / area, self.e),
            mt: translational_mass(&s, l, phi, self.rho),
            mr: rotary_mass(&s, l, phi, self.rho),
            // Polar moment of a truncated hollow cone: rho pi L / 10 (sum of r^4 terms).
            polar: PI * l * self.rho / 10.0 * (quartic(ro) - quartic(ri)),
        }
    }
}

/// `[[d0, d1, -d0, d2], [d1, d3, -d1, d4], [-d0, -d1, d0, -d2], [d2, d4, -d2, d5]]`: the
/// pattern shared by the bending stiffness and the rotary mass.
fn bending_pattern(d: [f64; 6]) -> Mat4 {
    let [a, b, c, e, f, g] = d;
    [[a, b, -a, c], [b, e, -b, f], [-a, -b, a, -c], [c, f, -c, g]]
}

fn scale(c: f64, m: Mat4) -> Mat4 {
    m.map(|row| row.map(|v| c * v))
}

/// Bending stiffness: the flexural part plus the shear part scaled by `I_mid / A_mid`.
fn stiffness(s: &Shape, l: f64, phi: f64, i_over_a_mid: f64, e: f64) -> Mat4 {
    let (a1, b1, a2, b2, gm, dl) = (s.a1, s.b1, s.a2, s.b2, s.gamma, s.delta);
    let p2 = phi * phi;
    let shear = phi * (105.0 * a2 + 105.0 * b2 + 94.5 * gm + 84.0 * dl);
    let k1 = 1260.0 + 630.0 * a2 + 504.0 * b2 + 441.0 * gm + 396.0 * dl;
    let k2 = (630.0 + 210.0 * a2 + 147.0 * b2 + 126.0 * gm + 114.0 * dl - shear) * l;
    let k3 = (630.0 + 420.0 * a2 + 357.0 * b2 + 315.0 * gm + 282.0 * dl + shear) * l;
    let k4 = (420.0
        + 210.0 * phi
        + 105.0 * p2
        + a2 * (105.0 + 52.5 * p2)
        + b2 * (56.0 - 35.0 * phi + 35.0 * p2)
        + gm * (42.0 - 42.0 * phi + 26.25 * p2)
        + dl * (36.0 - 42.0 * phi + 21.0 * p2))
        * l
        * l;
    let k5 = (210.0 - 210.0 * phi - 105.0 * p2
        + a2 * (105.0 - 105.0 * phi - 52.5 * p2)
        + b2 * (91.0 - 70.0 * phi - 35.0 * p2)
        + gm * (84.0 - 52.5 * phi - 26.25 * p2)
        + dl * (78.0 - 42.0 * phi - 21.0 * p2))
        * l
        * l;
    let k6 = (420.0
        + 210.0 * phi
        + 105.0 * p2
        + a2 * (315.0 + 210.0 * phi + 52.5 * p2)
        + b2 * (266.0 + 175.0 * phi + 35.0 * p2)
        + gm * (231.0 + 147.0 * phi + 26.25 * p2)
        + dl * (204.0 + 126.0 * phi + 21.0 * p2))
        * l
        * l;
    let k7 = 12.0 + 6.0 * a1 + 4.0 * b1;
    let k8 = (6.0 + 3.0 * a1 + 2.0 * b1) * l;
    let k9 = (3.0 + 1.5 * a1 + b1) * l * l;
    let flexural = scale(s.i_l / 105.0, bending_pattern([k1, k2, k3, k4, k5, k6]));
    // The shear part: I_mid phi A_l / A_mid.
    let sh = scale(i_over_a_mid * phi * s.a_l, bending_pattern([k7, k8, k8, k9, k9, k9]));
    let c = e / (l.powi(3) * (1.0 + phi).powi(2));
    let mut k = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            k[i][j] = c * (flexural[i][j] + sh[i][j]);
        }
    }
    k
}

/// Translational mass.
fn translational_mass(s: &Shape, l: f64, phi: f64, rho: f64) -> Mat4 {
    let (a1, b1, p) = (s.a1, s.b1, phi);
    let q = |c: [f64; 3]| c[0] + c[1] * p + c[2] * p * p;
    let t = |u: [f64; 3], a: [f64; 3], b: [f64; 3]| q(u) + a1 * q(a) + b1 * q(b);
    let m1 = t([468.0, 882.0, 420.0], [108.0, 210.0, 105.0], [38.0, 78.0, 42.0]);
    let m2 = t([66.0, 115.5, 52.5], [21.0, 40.5, 21.0], [8.5, 18.0, 10.5]) * l;
    let m3 = t([162.0, 378.0, 210.0], [81.0, 189.0, 105.0], [46.0, 111.0, 63.0]);
    let m4 = t([39.0, 94.5, 52.5], [18.0, 40.5, 21.0], [9.5, 21.0, 10.5]) * l;
    let m5 = t([12.0, 21.0, 10.5], [4.5, 9.0, 5.25], [2.0, 4.5, 3.0]) * l * l;
    let m6 = t([39.0, 94.5, 52.5], [21.0, 54.0, 31.5], [12.5, 34.5, 21.0]) * l;
    let m7 = t([9.0, 21.0, 10.5], [4.5, 10.5, 5.25], [2.5, 6.0, 3.0]) * l * l;
    let m8 = t([468.0, 882.0, 420.0], [360.0, 672.0, 315.0], [290.0, 540.0, 252.0]);
    let m9 = t([66.0, 115.5, 52.5], [45.0, 75.0, 31.5], [32.5, 52.5, 21.0]) * l;
    let m10 = t([12.0, 21.0, 10.5], [7.5, 12.0, 5.25], [5.0, 7.5, 3.0]) * l * l;
    scale(
        rho * s.a_l * l / (1260.0 * (1.0 + p).powi(2)),
        [
            [m1, m2, m3, -m4],
            [m2, m5, m6, -m7],
            [m3, m6, m8, -m9],
            [-m4, -m7, -m9, m10],
        ],
    )
}

/// Rotary-inertia mass.
fn rotary_mass(s: &Shape, l: f64, phi: f64, rho: f64) -> Mat4 {
    let (a2, b2, gm, dl, p) = (s.a2, s.b2, s.gamma, s.delta, phi);
    let p2 = p * p;
    let m11 = 252.0 + 126.0 * a2 + 72.0 * b2 + 45.0 * gm + 30.0 * dl;
    let m12 = (21.0 - 105.0 * p
        + a2 * (21.0 - 42.0 * p)
        + b2 * (15.0 - 21.0 * p)
        + gm * (10.5 - 12.0 * p)
        + dl * (7.5 - 7.5 * p))
        * l;
    let m13 =
        (21.0 - 105.0 * p - 63.0 * a2 * p - b2 * (6.0 + 42.0 * p) - gm * (7.5 + 30.0 * p) - dl * (7.5 + 22.5 * p)) * l;
    let m14 = (28.0
        + 35.0 * p
        + 70.0 * p2
        + a2 * (7.0 - 7.0 * p + 17.5 * p2)
        + b2 * (4.0 - 7.0 * p + 7.0 * p2)
        + gm * (2.75 - 5.0 * p + 3.5 * p2)
        + dl * (2.0 - 3.5 * p + 2.0 * p2))
        * l
        * l;
    let m15 = (7.0 + 35.0 * p - 35.0 * p2
        + a2 * (3.5 + 17.5 * p - 17.5 * p2)
        + b2 * (3.0 + 10.5 * p - 10.5 * p2)
        + gm * (2.75 + 7.0 * p - 7.0 * p2)
        + dl * (2.5 + 5.0 * p - 5.0 * p2))
        * l
        * l;
    let m16 = (28.0
        + 35.0 * p
        + 70.0 * p2
        + a2 * (21.0 + 42.0 * p + 52.5 * p2)
        + b2 * (18.0 + 42.0 * p + 42.0 * p2)
        + gm * (16.25 + 40.0 * p + 35.0 * p2)
        + dl * (15.0 + 37.5 * p + 30.0 * p2))
        * l
        * l;
    // The rotary mass has the bending pattern with the (2,4) entry of opposite sign.
    scale(
        rho * s.i_l / (210.0 * l * (1.0 + p).powi(2)),
        [
            [m11, m12, -m11, m13],
            [m12, m14, -m12, -m15],
            [-m11, -m12, m11, -m13],
            [m13, -m15, -m13, m16],
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::super::element::{rotary_mass, stiffness, translational_mass, BeamSection};
    use super::*;

    /// Equal ends: the conical element is the uniform one (Friswell et al. 2010,
    /// Eq. 5.89-5.90) to rounding (the two forms scale the same numbers differently).
    #[test]
    fn equal_ends_give_the_uniform_element() {
        for (od, id) in [(0.05, 0.0), (0.08, 0.03)] {
            let t = TaperedSection {
                length: 0.12,
                left: (od, id),
                right: (od, id),
                e: 211e9,
                g: 81.2e9,
                rho: 7810.0,
            };
            let b = BeamSection {
                length: 0.12,
                outer_diameter: od,
                inner_diameter: id,
                e: 211e9,
                g: 81.2e9,
                rho: 7810.0,
            };
            for shear in [ShearCoefficient::Cowper, ShearCoefficient::EulerBernoulli] {
                let phi = b.phi(shear);
                let m = t.matrices(shear);
                let pairs = [
                    (m.k, stiffness(&b, phi)),
                    (m.mt, translational_mass(b.rho * b.area(), b.length, phi)),
                    (m.mr, rotary_mass(b.rho * b.inertia(), b.length, phi)),
                ];
                for (which, (a, u)) in pairs.iter().enumerate() {
                    let big = u.iter().flatten().fold(0.0_f64, |s, v| s.max(v.abs()));
                    for i in 0..4 {
                        for j in 0..4 {
                            assert!(
                                (a[i][j] - u[i][j]).abs() <= 1e-13 * big,
                                "Genta & Gugliotta 1988 vs Friswell Eq. 5.89-5.90: matrix {which} ({od}/{id}, {shear:?}) entry ({i},{j}): {} vs {}",
                                a[i][j],
                                u[i][j]
                            );
                        }
                    }
                }
                let polar = 2.0 * b.rho * b.inertia() * b.length;
                assert!(
                    (m.polar - polar).abs() <= 1e-13 * polar,
                    "polar moment {} vs {polar}",
                    m.polar
                );
            }
        }
    }
}
