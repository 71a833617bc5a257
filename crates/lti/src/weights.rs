//! Transfer functions to state space, and the weighting functions of mixed-sensitivity
//! design: first- and second-order sections, MATLAB-style `makeweight`, diagonal MIMO weights.
//!
//! Realisation: controllable canonical form (Kailath, *Linear Systems*, 1980, Sec. 2.1).

use crate::connect::diagonal;
use crate::error::{LtiError, Result};
use crate::ss::{StateSpace, TimeDomain};
use faer::Mat;

/// SISO proper rational transfer function `num(s)/den(s)`, coefficients highest power first.
pub fn tf(num: &[f64], den: &[f64], domain: TimeDomain) -> Result<StateSpace> {
    let den: Vec<f64> = den.iter().copied().skip_while(|&x| x == 0.0).collect();
    let num: Vec<f64> = num.iter().copied().skip_while(|&x| x == 0.0).collect();
    if den.is_empty() {
        return Err(LtiError::invalid(
            "transfer function denominator",
            "all zeros",
            "a nonzero polynomial",
        ));
    }
    if num.iter().chain(&den).any(|x| !x.is_finite()) {
        return Err(LtiError::invalid(
            "transfer function coefficients",
            "non-finite",
            "finite numbers",
        ));
    }
    let n = den.len() - 1;
    if num.len() > den.len() {
        return Err(LtiError::invalid(
            "transfer function",
            format!(
                "numerator degree {} > denominator degree {n}",
                num.len().saturating_sub(1)
            ),
            "a proper transfer function",
        ));
    }
    let a0 = den[0];
    let a: Vec<f64> = den.iter().map(|x| x / a0).collect(); // monic: a[0] = 1
    let mut b = vec![0.0; n + 1]; // padded numerator, b[0] multiplies s^n
    for (k, v) in num.iter().enumerate() {
        b[n + 1 - num.len() + k] = v / a0;
    }
    let d0 = b[0];
    // Controllable canonical form: x_n' = -a_n x_1 - ... - a_1 x_n + u.
    let am = Mat::from_fn(n, n, |i, j| {
        if i + 1 < n {
            if j == i + 1 {
                1.0
            } else {
                0.0
            }
        } else {
            -a[n - j]
        }
    });
    let bm = Mat::from_fn(n, 1, |i, _| if i + 1 == n { 1.0 } else { 0.0 });
    let cm = Mat::from_fn(1, n, |_, j| b[n - j] - a[n - j] * d0);
    let dm = Mat::from_fn(1, 1, |_, _| d0);
    StateSpace::new(am, bm, cm, dm, domain)
}

/// First-order section `(b1 s + b0) / (a1 s + a0)` in continuous time.
pub fn first_order(b1: f64, b0: f64, a1: f64, a0: f64) -> Result<StateSpace> {
    tf(&[b1, b0], &[a1, a0], TimeDomain::Continuous)
}

/// Second-order section `k wn^2 / (s^2 + 2 zeta wn s + wn^2)`.
pub fn second_order_lowpass(k: f64, wn: f64, zeta: f64) -> Result<StateSpace> {
    if !(wn > 0.0 && wn.is_finite()) {
        return Err(LtiError::invalid("natural frequency wn", wn, "> 0 rad/s"));
    }
    tf(&[k * wn * wn], &[1.0, 2.0 * zeta * wn, wn * wn], TimeDomain::Continuous)
}

/// MATLAB-style `makeweight(dc, [wc, mag], hf, 0, order)`: a continuous weight of the given
/// order with gain `dc` at 0, `hf` at infinity and `|W(j wc)| = mag`, built as the `order`-th
/// power of the first-order section `(hf^(1/n) s + w0 dc^(1/n)) / (s + w0)` with
/// `w0 = wc sqrt((mag^(2/n) - hf^(2/n)) / (dc^(2/n) - mag^(2/n)))`.
/// `mag` must lie strictly between `dc` and `hf`.
pub fn makeweight(dc: f64, wc: f64, mag: f64, hf: f64, order: usize) -> Result<StateSpace> {
    for (name, v) in [
        ("dc gain", dc),
        ("crossover frequency", wc),
        ("crossover magnitude", mag),
        ("high-frequency gain", hf),
    ] {
        if !(v > 0.0 && v.is_finite()) {
            return Err(LtiError::invalid(
                format!("makeweight {name}"),
                v,
                "a finite number > 0",
            ));
        }
    }
    if order == 0 {
        return Err(LtiError::invalid("makeweight order", 0, ">= 1"));
    }
    let between = (dc < mag && mag < hf) || (hf < mag && mag < dc);
    if !between {
        return Err(LtiError::invalid(
            "makeweight crossover magnitude",
            mag,
            format!("strictly between the dc gain {dc} and the high-frequency gain {hf}"),
        ));
    }
    let e = 2.0 / order as f64;
    let w0 = wc * ((mag.powf(e) - hf.powf(e)) / (dc.powf(e) - mag.powf(e))).sqrt();
    let r = 1.0 / order as f64;
    let sec = first_order(hf.powf(r), w0 * dc.powf(r), 1.0, w0)?;
    let mut w = sec.clone();
    for _ in 1..order {
        w = crate::connect::series(&w, &sec)?;
    }
    Ok(w)
}

/// Diagonal MIMO weight `diag(w, ..., w)` with `n` channels.
pub fn diagonal_weight(w: &StateSpace, n: usize) -> Result<StateSpace> {
    if w.inputs() != 1 || w.outputs() != 1 {
        return Err(LtiError::dims(
            "diagonal weight: SISO weight",
            "1x1",
            format!("{}x{}", w.outputs(), w.inputs()),
        ));
    }
    diagonal(w, n)
}
