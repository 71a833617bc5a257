//! Synthetic runs for the unit tests of the bounds calibrated on whole runs (compiled for
//! tests only).

/// Grid, samples per run, and the true `(m, s)` per frequency.
pub type Synthetic = (Vec<f64>, Vec<Vec<f64>>, Vec<(f64, f64)>);

/// `n` runs on 60 log-spaced frequencies (5 Hz - 1 kHz): at grid point `i`,
/// `log10 e ~ N(m_i, spread(i))` with `m` a gentle slope and a narrow 30 dB peak at point 30.
pub fn runs(n: usize, seed: u64, spread: fn(usize) -> f64) -> Synthetic {
    let freqs: Vec<f64> = (0..60).map(|i| 5.0 * 200f64.powf(i as f64 / 59.0)).collect();
    let truth: Vec<(f64, f64)> = (0..60)
        .map(|i| {
            let peak = if i == 30 { 1.5 } else { 0.0 };
            (-3.0 + 0.01 * i as f64 + peak, spread(i))
        })
        .collect();
    let mut rng = lti::rng::Xorshift64::new(seed);
    let samples = (0..n)
        .map(|_| truth.iter().map(|(m, s)| 10f64.powf(m + s * rng.normal())).collect())
        .collect();
    (freqs, samples, truth)
}

/// Fraction of the samples of `runs` inside `upper(i, f)` (an upper bound of `log10 e` at
/// grid point `i`, frequency `f`).
pub fn coverage(runs: &[Vec<f64>], freqs: &[f64], upper: impl Fn(usize, f64) -> f64) -> f64 {
    let (mut n, mut inside) = (0usize, 0usize);
    for s in runs {
        for (i, e) in s.iter().enumerate() {
            n += 1;
            inside += usize::from(e.log10() <= upper(i, freqs[i]));
        }
    }
    inside as f64 / n.max(1) as f64
}
