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

/// Real sections of a root set closed under conjugation, each of degree one or two and
/// scaled to unit value at `s = 0` (a root at the origin stays monic): one quadratic per
/// conjugate pair, real roots paired by magnitude into quadratics, at most one linear left.
/// Ascending coefficients, with the section's root magnitude; sorted by magnitude.
fn sections(roots: &[num_complex::Complex64], what: &str) -> Result<Vec<(Vec<f64>, f64)>> {
    let mut out = Vec::new();
    let mut real = Vec::new();
    let (mut up, mut down) = (0usize, 0usize);
    for z in roots {
        if !(z.re.is_finite() && z.im.is_finite()) {
            return Err(LtiError::invalid(what, format!("{z}"), "finite roots"));
        }
        if z.im.abs() <= 1e-9 * z.norm() {
            real.push(z.re);
        } else if z.im > 0.0 {
            up += 1;
            let m2 = z.norm_sqr();
            out.push((vec![1.0, -2.0 * z.re / m2, 1.0 / m2], z.norm()));
        } else {
            down += 1;
        }
    }
    if up != down {
        return Err(LtiError::invalid(
            what,
            "complex roots without their conjugates",
            "a set closed under conjugation",
        ));
    }
    let linear = |r: f64| if r == 0.0 { vec![0.0, 1.0] } else { vec![1.0, -1.0 / r] };
    real.sort_by(|a, b| a.abs().total_cmp(&b.abs()));
    for pair in real.chunks(2) {
        match *pair {
            [a, b] => {
                let (p, q) = (linear(a), linear(b));
                out.push((
                    vec![p[0] * q[0], p[0] * q[1] + p[1] * q[0], p[1] * q[1]],
                    (a * b).abs().sqrt(),
                ));
            }
            [a] => out.push((linear(a), a.abs())),
            _ => {}
        }
    }
    out.sort_by(|a, b| a.1.total_cmp(&b.1));
    Ok(out)
}

/// `k prod (s - z_i) / prod (s - p_j)` as a cascade of first- and second-order sections (so
/// the realised poles and zeros are the given ones to rounding, however many there are):
/// every factor is scaled to unit gain at `s = 0` (roots at the origin stay monic), so `k`
/// is the gain of the product of those scaled factors. Zeros and poles must be closed under
/// conjugation, at most as many zeros as poles (proper).
pub fn zpk(zeros: &[num_complex::Complex64], poles: &[num_complex::Complex64], k: f64) -> Result<StateSpace> {
    if !k.is_finite() {
        return Err(LtiError::invalid("zpk gain", k, "a finite number"));
    }
    if zeros.len() > poles.len() {
        return Err(LtiError::invalid(
            "zpk",
            format!("{} zeros, {} poles", zeros.len(), poles.len()),
            "a proper system",
        ));
    }
    let num = sections(zeros, "zpk zeros")?;
    let den = sections(poles, "zpk poles")?;
    // Quadratic numerators go with quadratic denominators in order of magnitude; a linear
    // numerator with the linear denominator, or else with the first quadratic left without a
    // numerator (one exists: the degrees add up).
    let mut paired: Vec<Option<Vec<f64>>> = vec![None; den.len()];
    let mut free_quadratic = den.iter().enumerate().filter(|(_, d)| d.0.len() == 3).map(|(i, _)| i);
    let mut linear_num = None;
    for (n, _) in &num {
        if n.len() == 3 {
            let i = free_quadratic
                .next()
                .ok_or_else(|| LtiError::invalid("zpk", "more zero pairs than pole pairs", "a proper system"))?;
            paired[i] = Some(n.clone());
        } else {
            linear_num = Some(n.clone());
        }
    }
    if let Some(n) = linear_num {
        let i = den
            .iter()
            .position(|d| d.0.len() == 2)
            .or_else(|| free_quadratic.next())
            .ok_or_else(|| LtiError::invalid("zpk", "a real zero without a section", "a proper system"))?;
        paired[i] = Some(n);
    }
    let rev = |v: &[f64]| v.iter().rev().copied().collect::<Vec<_>>();
    let mut sys = StateSpace::gain(Mat::from_fn(1, 1, |_, _| k), TimeDomain::Continuous)?;
    for ((d, _), n) in den.iter().zip(paired) {
        let n = n.unwrap_or_else(|| vec![1.0]);
        sys = crate::connect::series(&sys, &tf(&rev(&n), &rev(d), TimeDomain::Continuous)?)?;
    }
    Ok(sys)
}

#[cfg(test)]
mod zpk_tests {
    use super::*;
    use num_complex::Complex64 as C;

    #[test]
    fn zpk_realises_the_given_poles_zeros_and_gain() {
        let z = [C::new(-10.0, 0.0), C::new(-1.0, 30.0), C::new(-1.0, -30.0)];
        let p = [
            C::new(-2.0, 0.0),
            C::new(-5.0, 100.0),
            C::new(-5.0, -100.0),
            C::new(-1e4, 0.0),
        ];
        let g = zpk(&z, &p, 3.0).unwrap();
        assert_eq!(g.order(), 4);
        // DC gain is k (unit-DC factors).
        let h0 = crate::freq::freqresp(&g, &[0.0]).unwrap()[0][(0, 0)];
        assert!((h0.re - 3.0).abs() < 1e-12 && h0.im.abs() < 1e-12, "{h0}");
        let mut poles = crate::analysis::poles(&g).unwrap();
        poles.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
        for (got, want) in poles.iter().zip([p[0], p[1], p[2], p[3]]) {
            assert!(
                (got - want).norm() < 1e-9 * want.norm() || (got - want.conj()).norm() < 1e-9 * want.norm(),
                "{got} vs {want}"
            );
        }
        // A zero pair over two real poles: the poles share one section.
        let g = zpk(&z[1..], &[C::new(-2.0, 0.0), C::new(-1e4, 0.0)], 1.0).unwrap();
        let h = crate::freq::freqresp(&g, &[30.0]).unwrap()[0][(0, 0)];
        let want = (C::new(0.0, 30.0) - z[1]) * (C::new(0.0, 30.0) - z[2])
            / (z[1] * z[2])
            / ((C::new(0.0, 30.0) + 2.0) / 2.0 * (C::new(0.0, 30.0) + 1e4) / 1e4);
        assert!((h - want).norm() < 1e-9 * want.norm(), "{h} vs {want}");
        assert!(
            zpk(&[C::new(1.0, 1.0)], &p, 1.0).is_err(),
            "a complex zero without its conjugate"
        );
        assert!(zpk(&p, &z, 1.0).is_err(), "improper");
    }
}
