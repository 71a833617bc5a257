//! The weight affine in a scheduling coordinate (`uncertainty::weight::fit_affine`) on bounds
//! that are themselves the magnitudes of an affine family, `W(s, l) = ((1 - l) n0(s) + l n1(s))
//! / d(s)`: the fit must lie above each segment's target (the larger of its ends' bounds) at
//! every `l` of the segment on the check grid, within a few dB of it at the coordinates, and
//! be tighter at the low coordinate than the base weight that covers them all.

use lti::freq::FrequencyEvaluator;
use lti::{Mat, StateSpace};
use uncertainty::weight::{fit_affine, SlicedBound};

/// A family resonant at 300 Hz, `(s^2 + (1e3 + 4e3 l) s + 2e5) / (s^2 + 2 z w s + w^2)`: the
/// same high-frequency gain at every `l` (the fit's `d` is common), the resonance 14 dB
/// higher at `l = 1` than at `l = 0`.
fn family(l: f64, f_hz: f64) -> f64 {
    let s = lti::Complex64::new(0.0, 2.0 * std::f64::consts::PI * f_hz);
    let (wr, z) = (2.0 * std::f64::consts::PI * 300.0, 0.05);
    let den = s * s + 2.0 * z * wr * s + wr * wr;
    ((s * s + s * (1e3 + 4e3 * l) + 2e5) / den).norm()
}

/// A base weight with the family's poles that overbounds every member: the `l = 1` member,
/// lifted by 1.5.
fn base() -> StateSpace {
    let wr = 2.0 * std::f64::consts::PI * 300.0;
    let z = 0.05;
    // Controllable canonical form of (s^2 + 5e3 s + 2e5) / (s^2 + 2 z wr s + wr^2), times 1.5.
    let (a1, a0) = (2.0 * z * wr, wr * wr);
    let (n2, n1, n0) = (1.0, 5e3, 2e5);
    let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
        (0, 1) => 1.0,
        (1, 0) => -a0,
        (1, 1) => -a1,
        _ => 0.0,
    });
    let b = Mat::from_fn(2, 1, |i, _| if i == 1 { 1.0 } else { 0.0 });
    let c = Mat::from_fn(1, 2, |_, j| 1.5 * if j == 0 { n0 - n2 * a0 } else { n1 - n2 * a1 });
    let d = Mat::from_fn(1, 1, |_, _| 1.5 * n2);
    StateSpace::continuous(a, b, c, d).unwrap()
}

fn magnitude(w: &StateSpace, f_hz: f64) -> f64 {
    FrequencyEvaluator::new(w)
        .unwrap()
        .sigma_max(2.0 * std::f64::consts::PI * f_hz)
        .unwrap()
}

#[test]
fn affine_weight_covers_every_segment_and_is_tighter_than_the_base() {
    let fit_hz = lti::freq::logspace(1.0, 3.0, 60);
    let check_hz = lti::freq::logspace(1.0, 3.0, 600);
    let coords = [0.0, 0.5, 1.0];
    let on = |hz: &[f64]| -> Vec<Vec<f64>> {
        coords
            .iter()
            .map(|&l| hz.iter().map(|&f| family(l, f)).collect())
            .collect()
    };
    let (fit_b, check_b) = (on(&fit_hz), on(&check_hz));
    let base = base();
    for (i, &f) in check_hz.iter().enumerate() {
        for (k, row) in check_b.iter().enumerate() {
            assert!(
                magnitude(&base, f) >= row[i],
                "the base must cover coordinate {k} at {f} Hz"
            );
        }
    }
    let fit = fit_affine(
        &base,
        &SlicedBound {
            freqs_hz: &fit_hz,
            coords: &coords,
            bounds: &fit_b,
        },
        &SlicedBound {
            freqs_hz: &check_hz,
            coords: &coords,
            bounds: &check_b,
        },
    )
    .unwrap();
    // Each segment's target is the larger of its ends' bounds (nothing is known between
    // them); a node's the larger of its two segments'.
    let target = |k: usize, i: usize| -> f64 {
        let near = &check_b[k.saturating_sub(1)..(k + 2).min(coords.len())];
        near.iter().map(|r| r[i]).fold(0.0, f64::max)
    };
    for (k, &l) in coords.iter().enumerate() {
        let w = fit.weight.at(l).unwrap();
        let mut worst = 0.0f64;
        for (i, &f) in check_hz.iter().enumerate() {
            let m = magnitude(&w, f);
            assert!(m >= target(k, i) * (1.0 - 1e-9), "l = {l}, {f} Hz: below the target");
            worst = worst.max(20.0 * (m / target(k, i)).log10());
        }
        // The family is representable on the base's poles with a common `d`, so what is left
        // is the anchoring's slack (at most 0.97 dB, `|Im| <= Re / 2`), the gain set on the
        // whole segments and the segments' targets themselves; 3 dB leaves margin.
        assert!(
            worst <= 3.0,
            "l = {l}: {worst:.2} dB above the target at worst, expected <= 3 dB"
        );
    }
    // Inside each segment: above the larger of its ends' bounds at every check frequency,
    // for every l (checked on 20 points per segment; the gain is set on the exact minimum).
    for k in 0..coords.len() - 1 {
        for j in 0..=20 {
            let l = coords[k] + (coords[k + 1] - coords[k]) * j as f64 / 20.0;
            let w = fit.weight.at(l).unwrap();
            for (i, &f) in check_hz.iter().enumerate() {
                let t = check_b[k][i].max(check_b[k + 1][i]);
                assert!(
                    magnitude(&w, f) >= t * (1.0 - 1e-9),
                    "l = {l}, {f} Hz: below the segment's target"
                );
            }
        }
    }
    // Tighter than the base at l = 0, whose bound is far below the base near the resonance.
    let base_mean: f64 = check_hz
        .iter()
        .zip(&check_b[0])
        .map(|(&f, b)| 20.0 * (magnitude(&base, f) / b).log10())
        .sum::<f64>()
        / check_hz.len() as f64;
    assert!(
        fit.excess[0].mean_excess_db < base_mean - 3.0,
        "at l = 0 the affine weight's mean excess {:.2} dB should be well below the base's {base_mean:.2} dB",
        fit.excess[0].mean_excess_db
    );
    assert!(fit.weight.at(1.5).is_err(), "a coordinate outside [0, 1] is refused");
}
