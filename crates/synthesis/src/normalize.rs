//! Checks of the standing assumptions and the normalisation of a generalized plant for the
//! Riccati formulas: `D12 = [0; I]`, `D21 = [0, I]`, `D22` removed by a loop shift, states
//! balanced.
//!
//! Zhou, Doyle & Glover, *Robust and Optimal Control* (1996), Sec. 17.2 ("the general
//! case"): with SVDs `D12 = U12 [0; S12] V12^T` and `D21 = U21 [0, S21] V21^T` the
//! substitutions `z <- U12^T z`, `w <- V21 w`, `u <- V12 S12^-1 u`, `y <- S21^-1 U21^T y`
//! give the normalised plant; the rotations of `w` and `z` leave every closed-loop norm
//! unchanged, the scalings of `u` and `y` are undone in the controller. `D22 != 0` is
//! handled by designing for `D22 = 0` and closing `K = K0 (I + D22 K0)^-1` (ZDG Sec. 17.2,
//! "D22 != 0"). The states are scaled as SLICOT `TB01ID` does
//! (`lti::StateSpace::balance_states`).

use crate::error::{Assumption, Result, SynthesisError};
use crate::plant::{Blocks, GeneralizedPlant};
use lti::matrix::{block, complex_singular_values, norm_fro, CMat};
use lti::{Complex64, Mat};

/// A plant in normal form and the maps back to the original controls and measurements.
#[derive(Debug, Clone)]
pub(crate) struct Normalized {
    /// Blocks with `D12 = [0; I]`, `D21 = [0, I]` and `D22 = 0`.
    pub blocks: Blocks,
    /// `D22` in normalised coordinates (put back by the loop shift).
    pub d22: Mat<f64>,
    /// `u = u_map u~` (`V12 S12^-1`).
    pub u_map: Mat<f64>,
    /// `y~ = y_map y` (`S21^-1 U21^T`).
    pub y_map: Mat<f64>,
}

/// Rank tolerance for `D12` and `D21`: singular values below `RANK_TOL * max(1, ||D||)` count
/// as zero. `sqrt(eps)`: a `D12` this small makes the control weight numerically absent.
const RANK_TOL: f64 = 1.5e-8;

/// Checks the assumptions of the Riccati method and normalises the plant.
pub(crate) fn normalize(plant: &GeneralizedPlant) -> Result<Normalized> {
    if !plant.system().domain().is_continuous() {
        return Err(SynthesisError::assumption(
            Assumption::ContinuousTime,
            "the plant has a sample time; discretise the controller instead",
        ));
    }
    let (bal, _) = plant.system().balance_states()?;
    let bp = GeneralizedPlant::new(bal, plant.nmeas(), plant.ncon())?.blocks();
    let (_, m1, m2, p1, p2) = bp.dims();
    check_stabilisable(&bp.a, &bp.b2, Assumption::Stabilisable)?;
    check_stabilisable(
        &bp.a.transpose().to_owned(),
        &bp.c2.transpose().to_owned(),
        Assumption::Detectable,
    )?;
    let dscale = norm_fro(plant.system().d().as_ref()).max(1.0);
    if p1 < m2 {
        return Err(SynthesisError::assumption(
            Assumption::D12FullColumnRank,
            format!("D12 is {p1}x{m2}: fewer performance outputs than controls"),
        ));
    }
    if m1 < p2 {
        return Err(SynthesisError::assumption(
            Assumption::D21FullRowRank,
            format!("D21 is {p2}x{m1}: fewer disturbances than measurements"),
        ));
    }
    // D12 = U [S; 0] V^T -> Uq = [U_(m2..), U_(0..m2)] so that Uq^T D12 = [0; S V^T].
    let svd12 = bp.d12.as_ref().svd().map_err(|_| lti::LtiError::Decomposition {
        what: "SVD of D12".into(),
    })?;
    let s12: Vec<f64> = (0..m2).map(|i| svd12.S().column_vector()[i]).collect();
    if s12[m2 - 1] <= RANK_TOL * dscale {
        return Err(SynthesisError::assumption(
            Assumption::D12FullColumnRank,
            format!(
                "smallest singular value of D12 is {:.3e} (tolerance {:.1e})",
                s12[m2 - 1],
                RANK_TOL * dscale
            ),
        ));
    }
    let u12 = svd12.U();
    let uq = Mat::from_fn(p1, p1, |i, j| {
        if j < p1 - m2 {
            u12[(i, m2 + j)]
        } else {
            u12[(i, j - (p1 - m2))]
        }
    });
    let u_map = Mat::from_fn(m2, m2, |i, j| svd12.V()[(i, j)] / s12[j]);
    let svd21 = bp.d21.as_ref().svd().map_err(|_| lti::LtiError::Decomposition {
        what: "SVD of D21".into(),
    })?;
    let s21: Vec<f64> = (0..p2).map(|i| svd21.S().column_vector()[i]).collect();
    if s21[p2 - 1] <= RANK_TOL * dscale {
        return Err(SynthesisError::assumption(
            Assumption::D21FullRowRank,
            format!(
                "smallest singular value of D21 is {:.3e} (tolerance {:.1e})",
                s21[p2 - 1],
                RANK_TOL * dscale
            ),
        ));
    }
    let v21 = svd21.V();
    let wq = Mat::from_fn(m1, m1, |i, j| {
        if j < m1 - p2 {
            v21[(i, p2 + j)]
        } else {
            v21[(i, j - (m1 - p2))]
        }
    });
    let y_map = Mat::from_fn(p2, p2, |i, j| svd21.U()[(j, i)] / s21[i]);
    let uqt = uq.transpose();
    let blocks = Blocks {
        a: bp.a.clone(),
        b1: &bp.b1 * &wq,
        b2: &bp.b2 * &u_map,
        c1: uqt * &bp.c1,
        c2: &y_map * &bp.c2,
        d11: uqt * &bp.d11 * &wq,
        d12: Mat::from_fn(
            p1,
            m2,
            |i, j| if i >= p1 - m2 && i - (p1 - m2) == j { 1.0 } else { 0.0 },
        ),
        d21: Mat::from_fn(
            p2,
            m1,
            |i, j| if j >= m1 - p2 && j - (m1 - p2) == i { 1.0 } else { 0.0 },
        ),
        d22: Mat::zeros(p2, m2),
    };
    let d22 = &y_map * &bp.d22 * &u_map;
    check_axis_zeros(&blocks)?;
    Ok(Normalized {
        blocks,
        d22,
        u_map,
        y_map,
    })
}

/// PBH test `rank [A - lambda I, B] = n` at every eigenvalue with `Re lambda >= 0`
/// (Zhou, Doyle & Glover 1996, Thm 3.2). `which` names the assumption (the detectability
/// test is called on the transposes). Only the unstable modes matter, so the test runs on
/// the unstable part of `(A, B)` (the additive split of `lti::balred::spectral_split`),
/// with the tolerance scaled to that part: on a stiff plant (an FE rotor with modes to
/// 30 kHz) the norm of the whole `A` would set a tolerance that rejects well-observable
/// unstable rigid-body modes.
fn check_stabilisable(a: &Mat<f64>, b: &Mat<f64>, which: Assumption) -> Result<()> {
    let full_scale = norm_fro(a.as_ref()).max(1.0);
    let sys = lti::StateSpace::continuous(a.clone(), b.clone(), Mat::zeros(1, a.nrows()), Mat::zeros(1, b.ncols()))?;
    let (unstable, _) = lti::balred::spectral_split(&sys, |z| z.re >= -1e-12 * full_scale)?;
    let (a, b) = (unstable.a(), unstable.b());
    let n = a.nrows();
    let scale = norm_fro(a.as_ref()).max(norm_fro(b.as_ref())).max(1.0);
    let missing = match which {
        Assumption::Detectable => "not observable from the measurements",
        _ => "not reachable from the controls",
    };
    for lam in lti::eig::eigenvalues(a.as_ref())? {
        if lam.im < 0.0 {
            continue;
        }
        // PBH matrix [A - lambda I, B].
        let m = CMat::from_fn(n, n + b.ncols(), |i, j| {
            if j < n {
                Complex64::new(a[(i, j)], 0.0) - if i == j { lam } else { Complex64::new(0.0, 0.0) }
            } else {
                Complex64::new(b[(i, j - n)], 0.0)
            }
        });
        let s = complex_singular_values(m.as_ref())?;
        let smin = s.get(n - 1).copied().unwrap_or(0.0);
        if smin <= 1e-10 * scale {
            return Err(SynthesisError::assumption(
                which,
                format!("the mode at {lam:.6e} is {missing} (smallest singular value of the PBH matrix {smin:.3e})"),
            ));
        }
    }
    Ok(())
}

/// Zeros of `P12` / `P21` on the imaginary axis show up as imaginary-axis eigenvalues of
/// the H2 Hamiltonians of the normalised plant (ZDG 1996, Sec. 13.2 and Cor. 13.10):
/// `[A - B2 C1b, -B2 B2^T; -C1a^T C1a, -(A - B2 C1b)^T]` with `C1 = [C1a; C1b]` split as
/// `D12 = [0; I]`, and its dual.
fn check_axis_zeros(b: &Blocks) -> Result<()> {
    let (_, m1, m2, p1, p2) = b.dims();
    let c1a = b.c1.as_ref().subrows(0, p1 - m2);
    let c1b = b.c1.as_ref().subrows(p1 - m2, m2);
    let b1a = b.b1.as_ref().subcols(0, m1 - p2);
    let b1b = b.b1.as_ref().subcols(m1 - p2, p2);
    let ax = &b.a - &b.b2 * c1b;
    let ay = &b.a - b1b * &b.c2;
    let cases = [
        (
            Assumption::NoImaginaryAxisZerosP12,
            ax.clone(),
            &b.b2 * b.b2.transpose(),
            c1a.transpose() * c1a,
        ),
        (
            Assumption::NoImaginaryAxisZerosP21,
            ay.transpose().to_owned(),
            b.c2.transpose() * &b.c2,
            b1a * b1a.transpose(),
        ),
    ];
    for (which, a, g, q) in cases {
        let h = block(&[
            vec![Some(a.as_ref()), Some((-&g).as_ref())],
            vec![Some((-&q).as_ref()), Some((-a.transpose().to_owned()).as_ref())],
        ])?;
        // Balanced first (dgebal scaling): the tolerance is a relative damping of 1e-10 plus
        // 1e3 eps ||H||, the rounding level of the eigenvalues of the balanced matrix.
        let d = lti::eig::balance_scaling(h.as_ref())?;
        let hb = Mat::from_fn(h.nrows(), h.ncols(), |i, j| h[(i, j)] * d[j] / d[i]);
        let hn = norm_fro(hb.as_ref());
        if let Some(z) = lti::eig::eigenvalues(hb.as_ref())?
            .into_iter()
            .find(|z| z.re.abs() <= 1e-10 * z.norm() + 1e3 * f64::EPSILON * hn)
        {
            return Err(SynthesisError::assumption(
                which,
                format!("a zero (or an unreachable / unobservable mode) at {z:.6e} on the imaginary axis"),
            ));
        }
    }
    Ok(())
}
