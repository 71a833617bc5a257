//! The resonances of an error bound that a W_delta fit's denominator sections are placed at
//! (see [`super::fit_overbound`]): the bound's peaks, their frequencies and damping from the
//! grid.

/// Peaks of `b` on the normalised grid `wn`: `(w_r, zeta)` standing 3 dB above the minima
/// within 0.3 decade on both sides, the most prominent first, located and sized as `shape`
/// says; `zeta` from the half-power width (`(w_right - w_left) / (2 w_r)`, clamped to
/// 0.01..=0.5).
///
/// A gap in the grid (a step more than [`GAP_STEPS`] median steps: a rotor harmonic left
/// unmeasured) may hide the dip between two modes, as the rig's first bending pair either side
/// of 1x: each side of a gap is then a peak of its own when it is the local maximum on its
/// side, with the half-power width measured on that side only.
pub(super) fn peaks(wn: &[f64], b: &[f64], shape: PeakShape) -> Vec<(f64, f64)> {
    let n = wn.len();
    let mut steps: Vec<f64> = wn.windows(2).map(|p| p[1] / p[0]).collect();
    steps.sort_by(f64::total_cmp);
    let gap = steps.get(steps.len() / 2).map_or(f64::INFINITY, |m| m.powf(GAP_STEPS));
    let gap_before = |i: usize| i > 0 && wn[i] / wn[i - 1] > gap;
    let gap_after = |i: usize| i + 1 < n && wn[i + 1] / wn[i] > gap;
    let mut out: Vec<(f64, f64, f64)> = Vec::new();
    for i in 1..n.saturating_sub(1) {
        let rises = b[i] > b[i - 1] || gap_before(i);
        let falls = b[i] >= b[i + 1] || gap_after(i);
        if !(rises && falls) {
            continue;
        }
        let near = |j: usize| (wn[j] / wn[i]).log10().abs() <= 0.3;
        let left = (0..i).filter(|&j| near(j)).map(|j| b[j]).fold(f64::INFINITY, f64::min);
        let right = (i + 1..n)
            .filter(|&j| near(j))
            .map(|j| b[j])
            .fold(f64::INFINITY, f64::min);
        let prominence = b[i] / left.max(right);
        if !(prominence >= 2f64.sqrt()) {
            continue;
        }
        let half = b[i] / 2f64.sqrt();
        // The half-power crossing between the last grid point above half power (`a`) and the
        // first below (`o`): that first point itself, or linear in log |b| over log w.
        let cross = |a: usize, o: usize| match shape {
            PeakShape::GridPoints => wn[o],
            PeakShape::Interpolated(_) => wn[a] * (wn[o] / wn[a]).powf((b[a] / half).ln() / (b[a] / b[o]).ln()),
        };
        let l = (0..i).rev().find(|&j| b[j] < half).map(|j| cross(j + 1, j));
        let r = (i + 1..n).find(|&j| b[j] < half).map(|j| cross(j - 1, j));
        let zeta = match (l, r) {
            (_, Some(r)) if gap_before(i) => (r - wn[i]) / wn[i],
            (Some(l), _) if gap_after(i) => (wn[i] - l) / wn[i],
            (Some(l), Some(r)) => (r - l) / (2.0 * wn[i]),
            _ => 0.2,
        };
        let scale = match shape {
            PeakShape::GridPoints => 1.0,
            PeakShape::Interpolated(f) => f,
        };
        // The peak itself: the vertex of the parabola through the three points in log-log
        // (the later passes), the grid point where a gap is next to it.
        let centre = match shape {
            PeakShape::Interpolated(_) if !gap_before(i) && !gap_after(i) => {
                let (x0, x1, x2) = (wn[i - 1].ln(), wn[i].ln(), wn[i + 1].ln());
                let (y0, y1, y2) = (b[i - 1].ln(), b[i].ln(), b[i + 1].ln());
                let (d0, d1) = ((y1 - y0) / (x1 - x0), (y2 - y1) / (x2 - x1));
                let curv = (d1 - d0) / (x2 - x0);
                if curv < 0.0 {
                    (0.5 * (x0 + x1) - d0 / (2.0 * curv)).clamp(x0, x2).exp()
                } else {
                    wn[i]
                }
            }
            _ => wn[i],
        };
        out.push((centre, (zeta * scale).clamp(0.01, 0.5), prominence));
    }
    out.sort_by(|a, b| b.2.total_cmp(&a.2));
    out.into_iter().map(|(w, z, _)| (w, z)).collect()
}

/// How [`peaks`] measures a peak's frequency and half-power width.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum PeakShape {
    /// The peak at its grid point, the width from the first grid point below half power on
    /// each side (the first search pass).
    GridPoints,
    /// The peak at the vertex of the parabola through its three points in log |b| over log w,
    /// the width from the half-power crossings interpolated between grid points (linear in
    /// log |b| over log w), the damping then scaled by the factor: on a grid of 5 % steps the
    /// first point below half power puts a lightly damped peak's width at a step or more
    /// (the error bound's peaks are the rotor's lightly damped bending modes).
    Interpolated(f64),
}

/// A grid step larger than this many median steps is a gap (see [`peaks`]).
const GAP_STEPS: f64 = 2.5;

#[cfg(test)]
mod tests {
    use super::{peaks, PeakShape};

    #[test]
    fn interpolated_half_power_crossings_and_vertex_measure_a_peak_narrower_than_the_grid_step() {
        // One mode, zeta 0.02 (half-power width 4 %), on 94 log points over 0.1..10 (5 %
        // steps), between two grid points.
        let wn: Vec<f64> = (0..94).map(|k| 10f64.powf(-1.0 + 2.0 * k as f64 / 93.0)).collect();
        let wr = 1.01;
        let b: Vec<f64> = wn
            .iter()
            .map(|&w| {
                let x = w / wr;
                1.0 / ((1.0 - x * x).powi(2) + (0.04 * x).powi(2)).sqrt()
            })
            .collect();
        let zeta = |shape| peaks(&wn, &b, shape)[0].1;
        let (grid, interpolated) = (zeta(PeakShape::GridPoints), zeta(PeakShape::Interpolated(1.0)));
        // Measured: 0.050 from the grid points, 0.028 interpolated (the log-linear crossing
        // lies outside the true one on a resonance's convex flank).
        assert!(
            (interpolated - 0.02).abs() < 0.5 * (grid - 0.02).abs(),
            "zeta 0.02: grid points {grid}, interpolated {interpolated}"
        );
        assert!((zeta(PeakShape::Interpolated(0.5)) - 0.5 * interpolated).abs() < 1e-12);
        // The peak's frequency: the grid point nearest, or the log-log parabola's vertex.
        let centre = |shape| peaks(&wn, &b, shape)[0].0;
        let (at_grid, at_vertex) = (centre(PeakShape::GridPoints), centre(PeakShape::Interpolated(1.0)));
        assert!(
            (at_vertex / wr).ln().abs() < 0.5 * (at_grid / wr).ln().abs(),
            "peak at {wr}: grid point {at_grid}, vertex {at_vertex}"
        );
    }

    /// `|sum of two lightly damped resonances|` at `w`.
    fn two_modes(w: f64) -> f64 {
        let mode = |wr: f64, z: f64| {
            let x = w / wr;
            1.0 / ((1.0 - x * x).powi(2) + (2.0 * z * x).powi(2)).sqrt()
        };
        mode(0.95, 0.03) + mode(1.07, 0.03)
    }

    #[test]
    fn each_side_of_a_grid_gap_is_a_peak_of_its_own() {
        // 60 log points over 0.1..10 with the stretch 0.9..1.12 left unmeasured (a rotor
        // harmonic): both modes (0.95, 1.07) and the dip between them lie in the gap, as the
        // rig's first bending pair either side of 1x.
        let wn: Vec<f64> = (0..60)
            .map(|k| 10f64.powf(-1.0 + 2.0 * k as f64 / 59.0))
            .filter(|w| !(0.9..1.12).contains(w))
            .collect();
        let b: Vec<f64> = wn.iter().map(|&w| two_modes(w)).collect();
        let before = wn.iter().rposition(|&w| w < 0.9).unwrap();
        let found = peaks(&wn, &b, PeakShape::GridPoints);
        // Both edges of the gap are the maxima of their sides (the curve rises towards the gap
        // from both sides): two peaks, one each side, with widths measured on their own side.
        for edge in [wn[before], wn[before + 1]] {
            let p = found.iter().find(|(w, _)| *w == edge);
            assert!(p.is_some(), "gap edge {edge} not a peak: {found:?}");
            let z = p.unwrap().1;
            assert!(z > 0.01 && z < 0.5, "gap edge {edge}: zeta {z} at a clamp");
        }
    }
}
