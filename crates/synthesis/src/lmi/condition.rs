//! Conditioning of the plant for the LMI solver (the AMB plant's time constants span 1 to
//! 3e5 rad/s), one transformation for all vertices of a polytope so that common Lyapunov
//! variables stay common: controls and measurements scaled to unit-norm columns of `D12`
//! and rows of `D21` (the largest over the vertices), time scaled by `omega0` (geometric
//! mean of the extreme pole magnitudes over all vertices: `s = omega0 s'`, `A' = A / omega0`,
//! `B' = B / sqrt(omega0)`, `C' = C / sqrt(omega0)`, norm unchanged), and the states balanced
//! (`lti::StateSpace::balance_states`) on the vertices' mean.

use crate::error::{Result, SynthesisError};
use crate::plant::{Blocks, GeneralizedPlant};
use faer::Scale;
use lti::connect::{feedback, FeedbackSign};
use lti::{Mat, StateSpace, TimeDomain};

/// Plants prepared for the LMI solver and the maps back.
pub(crate) struct Conditioned {
    /// The vertices in conditioned coordinates (`D22` removed, loop-shifted back afterwards).
    pub blocks: Vec<Blocks>,
    /// `D22` in scaled coordinates (common to the vertices).
    pub d22: Mat<f64>,
    /// The time scale: `A' = A / omega0` (conditioned time `t' = omega0 t`).
    pub omega0: f64,
    u_scale: Vec<f64>,
    y_scale: Vec<f64>,
}

/// Norm of control column `j`: of `D12` where it is non-zero, of `B2` otherwise (the size of
/// that control in the cost, or in the dynamics).
fn control_norm(b: &Blocks, j: usize) -> f64 {
    let (n, _, _, p1, _) = b.dims();
    let d = (0..p1).map(|i| b.d12[(i, j)].powi(2)).sum::<f64>().sqrt();
    if d > 0.0 {
        d
    } else {
        (0..n).map(|i| b.b2[(i, j)].powi(2)).sum::<f64>().sqrt()
    }
}

/// Norm of measurement row `i`: of `D21` where it is non-zero, of `C2` otherwise.
fn measurement_norm(b: &Blocks, i: usize) -> f64 {
    let (n, m1, _, _, _) = b.dims();
    let d = (0..m1).map(|j| b.d21[(i, j)].powi(2)).sum::<f64>().sqrt();
    if d > 0.0 {
        d
    } else {
        (0..n).map(|j| b.c2[(i, j)].powi(2)).sum::<f64>().sqrt()
    }
}

/// Time scale `omega0` of a plant from its pole magnitudes: the geometric mean of the
/// smallest and largest non-zero one (1 when all are zero).
fn time_scale(magnitudes: &[f64]) -> f64 {
    let nz = magnitudes.iter().cloned().filter(|&w| w > 0.0);
    let (lo, hi) = nz.fold((f64::INFINITY, 0.0f64), |(lo, hi), w| (lo.min(w), hi.max(w)));
    if hi > 0.0 {
        (lo * hi).sqrt()
    } else {
        1.0
    }
}

/// Conditions the vertices (one for an LTI plant; module documentation). The vertices must
/// have the same dimensions and `D22` (checked by the caller for polytopes).
pub(crate) fn condition(vertices: &[GeneralizedPlant]) -> Result<Conditioned> {
    if vertices.iter().any(|v| !v.system().domain().is_continuous()) {
        return Err(SynthesisError::assumption(
            crate::error::Assumption::ContinuousTime,
            "the plant has a sample time",
        ));
    }
    let blocks: Vec<Blocks> = vertices.iter().map(|v| v.blocks()).collect();
    let (n, _, m2, _, p2) = blocks[0].dims();
    let inverse_or_one = |c: f64| if c > 0.0 { 1.0 / c } else { 1.0 };
    let largest = |f: &dyn Fn(&Blocks) -> f64| blocks.iter().map(f).fold(0.0, f64::max);
    let u_scale: Vec<f64> = (0..m2)
        .map(|j| inverse_or_one(largest(&|b| control_norm(b, j))))
        .collect();
    let y_scale: Vec<f64> = (0..p2)
        .map(|i| inverse_or_one(largest(&|b| measurement_norm(b, i))))
        .collect();
    let su = lti::matrix::diag(&u_scale);
    let sy = lti::matrix::diag(&y_scale);
    let mut mags = Vec::new();
    for b in &blocks {
        mags.extend(lti::eig::eigenvalues(b.a.as_ref())?.iter().map(|z| z.norm()));
    }
    let omega0 = time_scale(&mags);
    let (ka, kb) = (1.0 / omega0, 1.0 / omega0.sqrt());
    let scaled: Vec<Blocks> = blocks
        .iter()
        .map(|b| Blocks {
            a: &b.a * Scale(ka),
            b1: &b.b1 * Scale(kb),
            b2: &b.b2 * &su * Scale(kb),
            c1: &b.c1 * Scale(kb),
            c2: &sy * &b.c2 * Scale(kb),
            d11: b.d11.clone(),
            d12: &b.d12 * &su,
            d21: &sy * &b.d21,
            d22: Mat::zeros(p2, m2),
        })
        .collect();
    let d22 = &sy * &blocks[0].d22 * &su;
    // One diagonal state scaling for all vertices, from their mean.
    let k = 1.0 / scaled.len() as f64;
    let avg = |f: fn(&Blocks) -> &Mat<f64>| {
        let mut acc = f(&scaled[0]) * Scale(k);
        for b in &scaled[1..] {
            acc += f(b) * Scale(k);
        }
        acc
    };
    let mean = Blocks {
        a: avg(|b| &b.a),
        b1: avg(|b| &b.b1),
        c1: avg(|b| &b.c1),
        d11: avg(|b| &b.d11),
        ..scaled[0].clone()
    };
    let (_, d) = GeneralizedPlant::from_blocks(mean, TimeDomain::Continuous)?
        .system()
        .balance_states()?;
    let t = lti::matrix::diag(&d);
    let blocks = scaled
        .into_iter()
        .map(|b| {
            let sys = GeneralizedPlant::from_blocks(b, TimeDomain::Continuous)?
                .system()
                .transform(&t)?;
            Ok(GeneralizedPlant::new(sys, p2, m2)?.blocks())
        })
        .collect::<Result<Vec<_>>>()?;
    debug_assert_eq!(blocks[0].a.nrows(), n);
    Ok(Conditioned {
        blocks,
        d22,
        omega0,
        u_scale,
        y_scale,
    })
}

/// Controller of the conditioned plant back to the original: loop shift for `D22`, time
/// scaling `K(s) = K'(s / omega0)`, control / measurement scalings.
pub(crate) fn uncondition(c: &Conditioned, k: &StateSpace) -> Result<StateSpace> {
    let k = if c.d22.norm_max() == 0.0 {
        k.clone()
    } else {
        feedback(k, &StateSpace::gain(c.d22.clone(), k.domain())?, FeedbackSign::Negative)?
    };
    let (a, b, cc, d) = k.into_parts();
    let w = c.omega0;
    let su = lti::matrix::diag(&c.u_scale);
    let sy = lti::matrix::diag(&c.y_scale);
    Ok(StateSpace::continuous(
        &a * Scale(w),
        &b * &sy * Scale(w.sqrt()),
        &su * &cc * Scale(w.sqrt()),
        &su * &d * &sy,
    )?)
}
