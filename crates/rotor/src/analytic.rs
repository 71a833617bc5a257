//! The seed's analytic rigid-rotor AMB model, Eq. (2.1)-(2.2).
//!
//! State `x = [zB; zB']` with `zB = [xa, xb, ya, yb]` the rotor displacements at bearings
//! a and b; inputs are the four control currents, outputs `zB`. With the centre-of-mass
//! coordinates `v = [x, beta, y, alpha] = TZ zB` and the force map `TF`,
//!
//! ```text
//! TZ = 1/(la+lb) [[lb, la, 0, 0], [1, -1, 0, 0], [0, 0, lb, la], [0, 0, -1, 1]]
//! TF = [[1, 1, 0, 0], [la, -lb, 0, 0], [0, 0, 1, 1], [0, 0, -la, lb]]
//! M = diag(m, Iy, m, Ix),  G = Omega [[0,0,0,0], [0,0,0,-Iz], [0,0,0,0], [0,Iz,0,0]]
//! MB = TF^-1 M TZ,  GB = TF^-1 G TZ,  Ks = diag(ks, ks -/+ kc, ks, ks -/+ kc),  Ki = ki I
//! A = [[0, I], [-MB^-1 Ks, -MB^-1 GB]],  B = [[0], [MB^-1 Ki]],  C = [I, 0],  D = 0
//! ```
//!
//! Sign convention: `ks < 0` is the AMB's negative position stiffness; the coupling
//! stiffness `kc` of the drive acts at bearing b. The dump of the seed lost the sign in
//! `ks - kc`; [`CouplingSign`] keeps it a parameter. With `Subtract` (the default, and the
//! reading of `reference/p1-amb-mixsyn.json`) the eigenvalue magnitudes are 354.5 and 464.4
//! rad/s at 6 krpm; the seed's rounded Eq. (2.4) prints 351 and 471.

use crate::error::{check_range, Result};
use lti::matrix::{block, diag, eye, inverse, zeros};
use lti::{Mat, StateSpace};
use serde::{Deserialize, Serialize};

/// How the coupling stiffness enters the bearing-b stiffness: `ks - kc` or `ks + kc`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CouplingSign {
    /// `Ks = diag(ks, ks - kc, ks, ks - kc)`.
    Subtract,
    /// `Ks = diag(ks, ks + kc, ks, ks + kc)`.
    Add,
}

/// Parameters of the analytic model (seed Sec. 2.1; the defaults are the seed's values).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnalyticParams {
    /// Rotor mass m (kg); seed: 1.54.
    pub mass_kg: f64,
    /// Transverse inertia about x, Ix (kg m^2); seed: 2.39e-2.
    pub ix_kg_m2: f64,
    /// Transverse inertia about y, Iy (kg m^2); seed: 2.39e-2.
    pub iy_kg_m2: f64,
    /// Polar inertia Iz (kg m^2); seed: 4.12e-4.
    pub iz_kg_m2: f64,
    /// Distance from the centre of mass to bearing a, la (m); seed: 0.153.
    pub la_m: f64,
    /// Distance from the centre of mass to bearing b, lb (m); seed: 0.170.
    pub lb_m: f64,
    /// Position stiffness ks (N/m), negative for an AMB; seed: -96.5e3.
    pub ks_n_per_m: f64,
    /// Current gain ki (N/A); seed: 29.9.
    pub ki_n_per_a: f64,
    /// Drive coupling stiffness kc at bearing b (N/m); seed: 2.6e3.
    pub kc_n_per_m: f64,
    /// Sign of kc in Ks (the seed's dump lost it).
    pub coupling: CouplingSign,
}

impl Default for AnalyticParams {
    fn default() -> Self {
        AnalyticParams {
            mass_kg: 1.54,
            ix_kg_m2: 2.39e-2,
            iy_kg_m2: 2.39e-2,
            iz_kg_m2: 4.12e-4,
            la_m: 0.153,
            lb_m: 0.170,
            ks_n_per_m: -96.5e3,
            ki_n_per_a: 29.9,
            kc_n_per_m: 2.6e3,
            coupling: CouplingSign::Subtract,
        }
    }
}

impl AnalyticParams {
    /// Checks every parameter; `section` prefixes field names in errors (e.g. "analytic").
    pub fn validate(&self, section: &str) -> Result<()> {
        let f = |n: &str| format!("{section}.{n}");
        check_range(&f("mass_kg"), self.mass_kg, 1e-6, 1e6, "0 < m <= 1e6 kg")?;
        for (n, v) in [("ix_kg_m2", self.ix_kg_m2), ("iy_kg_m2", self.iy_kg_m2)] {
            check_range(&f(n), v, 1e-12, 1e6, "0 < I <= 1e6 kg m^2")?;
        }
        check_range(&f("iz_kg_m2"), self.iz_kg_m2, 0.0, 1e6, "0 <= Iz <= 1e6 kg m^2")?;
        check_range(&f("la_m"), self.la_m, 1e-6, 100.0, "0 < la <= 100 m")?;
        check_range(&f("lb_m"), self.lb_m, 1e-6, 100.0, "0 < lb <= 100 m")?;
        check_range(&f("ks_n_per_m"), self.ks_n_per_m, -1e12, 1e12, "|ks| <= 1e12 N/m")?;
        check_range(&f("ki_n_per_a"), self.ki_n_per_a, 1e-9, 1e9, "0 < ki <= 1e9 N/A")?;
        check_range(&f("kc_n_per_m"), self.kc_n_per_m, 0.0, 1e12, "0 <= kc <= 1e12 N/m")?;
        Ok(())
    }
}

/// The analytic model with its speed-independent and speed-proportional parts.
#[derive(Debug, Clone)]
pub struct AnalyticModel {
    /// The parameters it was built from.
    pub params: AnalyticParams,
    /// `A0`: the model at standstill.
    pub a0: Mat<f64>,
    /// `A1`: `A(Omega) = A0 + Omega A1` (gyroscopic term per rad/s).
    pub a1: Mat<f64>,
    /// Input matrix (speed independent).
    pub b: Mat<f64>,
    /// Output matrix `[I, 0]`.
    pub c: Mat<f64>,
    /// Bearing-coordinate mass matrix `MB = TF^-1 M TZ` (seed Eq. 2.2).
    pub mb: Mat<f64>,
}

impl AnalyticModel {
    /// Builds the model (seed Eq. (2.1)-(2.2)) after validating the parameters.
    pub fn new(p: &AnalyticParams) -> Result<Self> {
        p.validate("analytic")?;
        let (la, lb) = (p.la_m, p.lb_m);
        let l = la + lb;
        let tz = Mat::from_fn(4, 4, |i, j| {
            [
                [lb / l, la / l, 0.0, 0.0],
                [1.0 / l, -1.0 / l, 0.0, 0.0],
                [0.0, 0.0, lb / l, la / l],
                [0.0, 0.0, -1.0 / l, 1.0 / l],
            ][i][j]
        });
        let tf = Mat::from_fn(4, 4, |i, j| {
            [
                [1.0, 1.0, 0.0, 0.0],
                [la, -lb, 0.0, 0.0],
                [0.0, 0.0, 1.0, 1.0],
                [0.0, 0.0, -la, lb],
            ][i][j]
        });
        let m = diag(&[p.mass_kg, p.iy_kg_m2, p.mass_kg, p.ix_kg_m2]);
        // seed Eq. (2.1): gyroscopic matrix per unit speed
        let mut g1 = zeros(4, 4);
        g1[(1, 3)] = -p.iz_kg_m2;
        g1[(3, 1)] = p.iz_kg_m2;
        let tfi = inverse("TF", tf.as_ref())?;
        let mb = &tfi * &m * &tz;
        let gb1 = &tfi * &g1 * &tz;
        let kb = match p.coupling {
            CouplingSign::Subtract => p.ks_n_per_m - p.kc_n_per_m,
            CouplingSign::Add => p.ks_n_per_m + p.kc_n_per_m,
        };
        let ks = diag(&[p.ks_n_per_m, kb, p.ks_n_per_m, kb]);
        let mbi = inverse("MB", mb.as_ref())?;
        // seed Eq. (2.2)
        let a0 = block(&[
            vec![Some(zeros(4, 4).as_ref()), Some(eye(4).as_ref())],
            vec![Some((-(&mbi * &ks)).as_ref()), Some(zeros(4, 4).as_ref())],
        ])?;
        let a1 = block(&[
            vec![Some(zeros(4, 4).as_ref()), Some(zeros(4, 4).as_ref())],
            vec![Some(zeros(4, 4).as_ref()), Some((-(&mbi * &gb1)).as_ref())],
        ])?;
        let b = block(&[
            vec![Some(zeros(4, 4).as_ref())],
            vec![Some((&mbi * lti::matrix::scale(p.ki_n_per_a)).as_ref())],
        ])?;
        let c = block(&[vec![Some(eye(4).as_ref()), Some(zeros(4, 4).as_ref())]])?;
        Ok(AnalyticModel {
            params: p.clone(),
            a0,
            a1,
            b,
            c,
            mb,
        })
    }

    /// `A(Omega) = A0 + Omega A1`.
    pub fn a(&self, omega_rad_s: f64) -> Mat<f64> {
        &self.a0 + &self.a1 * lti::matrix::scale(omega_rad_s)
    }

    /// The continuous state-space model at speed `omega_rad_s`, with signal names.
    pub fn state_space(&self, omega_rad_s: f64) -> Result<StateSpace> {
        let names = lti::SignalNames {
            inputs: ["ia_x", "ib_x", "ia_y", "ib_y"].map(String::from).to_vec(),
            outputs: ["xa", "xb", "ya", "yb"].map(String::from).to_vec(),
            states: ["xa", "xb", "ya", "yb", "dxa", "dxb", "dya", "dyb"]
                .map(String::from)
                .to_vec(),
        };
        Ok(
            StateSpace::continuous(self.a(omega_rad_s), self.b.clone(), self.c.clone(), Mat::zeros(4, 4))?
                .with_names(names)?,
        )
    }
}
