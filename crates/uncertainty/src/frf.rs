//! Frequency response of a plant in closed loop from one experiment, unbiased by the
//! feedback: with the excitation `r` injected at the plant input (uncorrelated with the
//! noise), `G(jw) = S_yr(w) S_ur(w)^-1`, the cross spectra from `r` to the plant output and
//! to the plant input (Ljung 1999, Sec. 13.5, the indirect/joint input-output view; Pintelon
//! & Schoukens, *System Identification: A Frequency Domain Approach*, 2012, Sec. 2.6).
//! Welch averaging: Hann-windowed segments with 50% overlap; the DFT is evaluated directly at
//! the requested frequencies (a log grid for uncertainty weights), one complex sum per
//! segment, channel and frequency, a block of frequencies per pass over the segment.

use crate::error::{Result, UncertaintyError};
use lti::matrix::{complex_right_divide, CMat};
use lti::Complex64;

/// Signals of one experiment, sample-major (`u[k * nu + i]`).
#[derive(Debug, Clone, Copy)]
pub struct Record<'a> {
    /// Sample time (s).
    pub dt: f64,
    /// Plant inputs (the commands), `nu` per sample.
    pub u: &'a [f64],
    /// Plant outputs, `ny` per sample.
    pub y: &'a [f64],
    /// Excitation, `nu` per sample.
    pub r: &'a [f64],
    /// Inputs per sample.
    pub nu: usize,
    /// Outputs per sample.
    pub ny: usize,
}

/// Channel `c` of `x` (stride `ch`: `(ch, c)`) over samples `from..from + len`, its
/// least-squares line removed and Hann-windowed, written to `out[k * stride]`: the bias
/// currents and static offsets stand ~60 dB above the excitation's response, and the
/// window's side lobes (-31 dB at 2.5 bins) would leak them into the lowest grid
/// frequencies (2-3 bins at 5-7 Hz).
fn detrend_window(x: &[f64], (ch, c): (usize, usize), from: usize, window: &[f64], out: &mut [f64], stride: usize) {
    let len = window.len();
    // Least-squares line over the segment, centred time t = k - (len - 1) / 2.
    let mid = (len as f64 - 1.0) / 2.0;
    let (mut sx, mut stx, mut stt) = (0.0, 0.0, 0.0);
    for k in 0..len {
        let t = k as f64 - mid;
        let v = x[(from + k) * ch + c];
        sx += v;
        stx += t * v;
        stt += t * t;
    }
    let (mean, slope) = (sx / len as f64, stx / stt);
    for k in 0..len {
        let trend = mean + slope * (k as f64 - mid);
        out[k * stride] = window[k] * (x[(from + k) * ch + c] - trend);
    }
}

/// Frequencies transformed together in one pass over a segment: the segments (5.8 MB for a
/// 3 s record of 12 channels) are read once per block instead of once per frequency, and
/// the block's accumulators stay in the first-level cache.
const FREQ_BLOCK: usize = 8;

/// The DFT at the normalised angular frequencies `ws` (`w = -2 pi f dt`, at most
/// [`FREQ_BLOCK`]) of every channel of one prepared segment (`seg`: sample-major, `nch`
/// channels), into `re` and `im` (`ws.len() x nch`, frequency-major).
fn segment_dft(seg: &[f64], nch: usize, ws: &[f64], re: &mut [f64], im: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU reports AVX2.
            return unsafe { segment_dft_avx2(seg, nch, ws, re, im) };
        }
    }
    segment_dft_impl(seg, nch, ws, re, im)
}

/// [`segment_dft_impl`] compiled for AVX2: four channels per instruction. Multiplies and
/// adds stay separate (no fused multiply-add), so the sums are the portable kernel's to the
/// last bit.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn segment_dft_avx2(seg: &[f64], nch: usize, ws: &[f64], re: &mut [f64], im: &mut [f64]) {
    segment_dft_impl(seg, nch, ws, re, im)
}

/// The block in tiles of [`DFT_TILE_FREQS`] frequencies by [`DFT_TILE_CHANNELS`] channels
/// (then narrower tiles for what is left), each tile's sums in registers over the whole
/// segment: per sample the tile loads its channels once and stores nothing.
#[inline(always)]
fn segment_dft_impl(seg: &[f64], nch: usize, ws: &[f64], re: &mut [f64], im: &mut [f64]) {
    let mut f0 = 0;
    while f0 < ws.len() {
        let q = (ws.len() - f0).min(DFT_TILE_FREQS);
        let mut c0 = 0;
        while c0 < nch {
            let width = nch - c0;
            let out = (&mut *re, &mut *im);
            c0 += match (q, width) {
                (DFT_TILE_FREQS, DFT_TILE_CHANNELS..) => {
                    dft_tile::<DFT_TILE_FREQS, DFT_TILE_CHANNELS>(seg, nch, (f0, c0), ws, out)
                }
                (DFT_TILE_FREQS, 4..) => dft_tile::<DFT_TILE_FREQS, 4>(seg, nch, (f0, c0), ws, out),
                (DFT_TILE_FREQS, _) => dft_tile::<DFT_TILE_FREQS, 1>(seg, nch, (f0, c0), ws, out),
                (_, DFT_TILE_CHANNELS..) => dft_tile::<1, DFT_TILE_CHANNELS>(seg, nch, (f0, c0), ws, out),
                (_, 4..) => dft_tile::<1, 4>(seg, nch, (f0, c0), ws, out),
                _ => dft_tile::<1, 1>(seg, nch, (f0, c0), ws, out),
            };
        }
        f0 += q;
    }
}

/// Frequencies of a full tile.
const DFT_TILE_FREQS: usize = 2;
/// Channels of a full tile (three AVX2 vectors).
const DFT_TILE_CHANNELS: usize = 12;

/// One tile: frequencies `f0..f0 + Q` of `ws`, channels `c0..c0 + C`, into `re`, `im`
/// (`ws.len() x nch`, frequency-major). Each sum is the one-frequency recurrence
/// `acc += rot v; rot *= e^{jw}`, re-anchored every 256 samples against drift. Returns `C`.
#[inline(always)]
fn dft_tile<const Q: usize, const C: usize>(
    seg: &[f64],
    nch: usize,
    (f0, c0): (usize, usize),
    ws: &[f64],
    (re, im): (&mut [f64], &mut [f64]),
) -> usize {
    let w: [f64; Q] = std::array::from_fn(|q| ws[f0 + q]);
    let step: [Complex64; Q] = std::array::from_fn(|q| Complex64::from_polar(1.0, w[q]));
    let mut rot = [Complex64::new(1.0, 0.0); Q];
    let (mut ar, mut ai) = ([[0.0f64; C]; Q], [[0.0f64; C]; Q]);
    for (k, row) in seg.chunks_exact(nch).enumerate() {
        let v: &[f64; C] = row[c0..c0 + C].try_into().expect("tile inside the row");
        for q in 0..Q {
            for c in 0..C {
                ar[q][c] += rot[q].re * v[c];
                ai[q][c] += rot[q].im * v[c];
            }
        }
        for q in 0..Q {
            rot[q] *= step[q];
            if k % 256 == 255 {
                rot[q] = Complex64::from_polar(1.0, w[q] * (k + 1) as f64); // re-anchor against drift
            }
        }
    }
    for q in 0..Q {
        let at = (f0 + q) * nch + c0;
        re[at..at + C].copy_from_slice(&ar[q]);
        im[at..at + C].copy_from_slice(&ai[q]);
    }
    C
}

/// `G(jw)` (ny x nu) at each frequency (Hz) from a closed-loop record, Welch segments of
/// `segment` samples.
pub fn closed_loop_frf(rec: &Record<'_>, freqs_hz: &[f64], segment: usize) -> Result<Vec<CMat>> {
    let (nu, ny) = (rec.nu, rec.ny);
    let n = rec.y.len() / ny.max(1);
    if rec.u.len() != n * nu || rec.r.len() != n * nu {
        return Err(UncertaintyError::BadData {
            what: "u, y, r lengths disagree".into(),
        });
    }
    if segment < 16 || segment > n {
        return Err(UncertaintyError::NotEnoughData {
            what: format!("Welch segments of {segment} samples"),
            needed: segment.max(16),
            have: n,
        });
    }
    for &f in freqs_hz {
        if !(f > 0.0 && f < 0.5 / rec.dt) || f * segment as f64 * rec.dt < 2.0 {
            return Err(UncertaintyError::InvalidParameter {
                field: "frequency".into(),
                value: f.to_string(),
                allowed: format!(
                    "{} Hz (two periods per segment) to Nyquist {} Hz",
                    2.0 / (segment as f64 * rec.dt),
                    0.5 / rec.dt
                ),
            });
        }
    }
    let window: Vec<f64> = (0..segment)
        .map(|k| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / segment as f64).cos())
        .collect();
    let starts: Vec<usize> = (0..)
        .map(|s| s * segment / 2)
        .take_while(|&s| s + segment <= n)
        .collect();
    // Every segment of every channel detrended and windowed once (channels r, y, u side by
    // side per sample), then transformed at each frequency.
    let nch = 2 * nu + ny;
    let mut segs = vec![0.0; starts.len() * segment * nch];
    for (seg, &s) in segs.chunks_exact_mut(segment * nch).zip(&starts) {
        for (offset, x, ch) in [(0, rec.r, nu), (nu, rec.y, ny), (nu + ny, rec.u, nu)] {
            for c in 0..ch {
                detrend_window(x, (ch, c), s, &window, &mut seg[offset + c..], nch);
            }
        }
    }
    let (mut re, mut im) = (vec![0.0; FREQ_BLOCK * nch], vec![0.0; FREQ_BLOCK * nch]);
    let mut out = Vec::with_capacity(freqs_hz.len());
    for block in freqs_hz.chunks(FREQ_BLOCK) {
        let ws: Vec<f64> = block.iter().map(|f| -2.0 * std::f64::consts::PI * f * rec.dt).collect();
        // S_xr = sum over segments of X R^H, per frequency.
        let mut syr = vec![CMat::zeros(ny, nu); block.len()];
        let mut sur = vec![CMat::zeros(nu, nu); block.len()];
        for seg in segs.chunks_exact(segment * nch) {
            let (re, im) = (&mut re[..block.len() * nch], &mut im[..block.len() * nch]);
            segment_dft(seg, nch, &ws, re, im);
            for (f, (syr, sur)) in syr.iter_mut().zip(sur.iter_mut()).enumerate() {
                let x = |c: usize| Complex64::new(re[f * nch + c], im[f * nch + c]);
                for j in 0..nu {
                    let rj = x(j).conj();
                    for i in 0..ny {
                        syr[(i, j)] += x(nu + i) * rj;
                    }
                    for i in 0..nu {
                        sur[(i, j)] += x(nu + ny + i) * rj;
                    }
                }
            }
        }
        // G = S_yr S_ur^-1.
        for (syr, sur) in syr.iter().zip(&sur) {
            out.push(complex_right_divide(
                "excitation cross-spectrum S_ur",
                syr.as_ref(),
                sur.as_ref(),
            )?);
        }
    }
    Ok(out)
}

/// Removes the least-squares sinusoid at each of `freqs_hz` from every channel of `x`
/// (sample-major, `ch` channels, sample time `dt`): the rotor's synchronous response to
/// unbalance is deterministic at the known harmonics of a constant speed and stands tens of
/// dB above the excitation's response, so subtracting it over the whole record (resolution
/// `1 / T`, 0.33 Hz for 3 s) lets the FRF be estimated a few Hz from the harmonics
/// (harmonic removal before spectral estimation: Pintelon & Schoukens 2012, Sec. 2.4).
/// Each frequency is fitted on its own (2 x 2 normal equations), adequate when the
/// frequencies are many resolution bins apart; frequencies at or above Nyquist are skipped.
/// For many records of one length, tabulate once with [`Harmonics`].
pub fn remove_harmonics(x: &mut [f64], ch: usize, dt: f64, freqs_hz: &[f64]) {
    Harmonics::new(x.len() / ch.max(1), dt, freqs_hz).remove(x, ch);
}

/// The sinusoids of [`remove_harmonics`] tabulated for records of one length, with their
/// 2 x 2 normal matrices: one table for every record and channel (the runs of one speed).
#[derive(Debug, Clone)]
pub struct Harmonics {
    samples: usize,
    dt: f64,
    freqs_hz: Vec<f64>,
    fits: Vec<Sinusoid>,
}

/// One frequency's `(sin, cos)` per sample and the normal matrix `[cc cs; cs ss]`.
#[derive(Debug, Clone)]
struct Sinusoid {
    table: Vec<(f64, f64)>,
    cc: f64,
    cs: f64,
    ss: f64,
}

impl Harmonics {
    /// The table for records of `samples` samples, sample time `dt`.
    pub fn new(samples: usize, dt: f64, freqs_hz: &[f64]) -> Self {
        let mut fits = Vec::with_capacity(freqs_hz.len());
        for &f in freqs_hz {
            if !(f > 0.0 && f < 0.5 / dt) {
                continue;
            }
            let w = 2.0 * std::f64::consts::PI * f * dt;
            let (mut cc, mut cs, mut ss) = (0.0, 0.0, 0.0);
            let table: Vec<(f64, f64)> = (0..samples)
                .map(|k| {
                    let (s, c) = (w * k as f64).sin_cos();
                    cc += c * c;
                    cs += c * s;
                    ss += s * s;
                    (s, c)
                })
                .collect();
            if cc * ss - cs * cs > 0.0 {
                fits.push(Sinusoid { table, cc, cs, ss });
            }
        }
        Harmonics {
            samples,
            dt,
            freqs_hz: freqs_hz.to_vec(),
            fits,
        }
    }

    /// Samples per record this table is for.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Removes the sinusoids from every channel of `x` (sample-major, `ch` channels); a
    /// record of another length gets a table of its own.
    pub fn remove(&self, x: &mut [f64], ch: usize) {
        let n = x.len() / ch.max(1);
        if n != self.samples {
            return Harmonics::new(n, self.dt, &self.freqs_hz).remove(x, ch);
        }
        for fit in &self.fits {
            let (cc, cs, ss) = (fit.cc, fit.cs, fit.ss);
            let det = cc * ss - cs * cs;
            for c in 0..ch {
                let (mut xc, mut xs) = (0.0, 0.0);
                for (row, &(s, co)) in x.chunks_exact(ch).zip(&fit.table) {
                    xc += row[c] * co;
                    xs += row[c] * s;
                }
                let a = (ss * xc - cs * xs) / det;
                let b = (cc * xs - cs * xc) / det;
                for (row, &(s, co)) in x.chunks_exact_mut(ch).zip(&fit.table) {
                    row[c] -= a * co + b * s;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{segment_dft_impl, FREQ_BLOCK};
    use lti::Complex64;

    /// Every tile shape (2 or 1 frequencies by 12, 4 or 1 channels) gives the one-frequency
    /// recurrence's sums to the last bit: the same operations in the same order per sum.
    #[test]
    fn tiles_sum_as_the_one_frequency_recurrence() {
        let mut rng = lti::rng::Xorshift64::new(3);
        for nch in [1, 3, 5, 12, 13, 17, 30] {
            let len = 700;
            let seg: Vec<f64> = (0..len * nch).map(|_| rng.normal()).collect();
            for nf in 1..=FREQ_BLOCK {
                let ws: Vec<f64> = (0..nf).map(|f| -0.01 - 0.3 * f as f64).collect();
                let (mut re, mut im) = (vec![f64::NAN; nf * nch], vec![f64::NAN; nf * nch]);
                segment_dft_impl(&seg, nch, &ws, &mut re, &mut im);
                for (f, &w) in ws.iter().enumerate() {
                    let step = Complex64::from_polar(1.0, w);
                    let mut rot = Complex64::new(1.0, 0.0);
                    let mut want = vec![Complex64::new(0.0, 0.0); nch];
                    for (k, row) in seg.chunks_exact(nch).enumerate() {
                        for (a, v) in want.iter_mut().zip(row) {
                            *a += rot * v;
                        }
                        rot *= step;
                        if k % 256 == 255 {
                            rot = Complex64::from_polar(1.0, w * (k + 1) as f64);
                        }
                    }
                    for (c, a) in want.iter().enumerate() {
                        let got = (re[f * nch + c], im[f * nch + c]);
                        assert_eq!(got, (a.re, a.im), "{nch} channels, {nf} frequencies, f {f}, c {c}");
                    }
                }
            }
        }
    }
}
