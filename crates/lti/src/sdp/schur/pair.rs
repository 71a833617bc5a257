//! The eight products of a term pair's factors with `X` and `Zi` and the kernels that form
//! the pair's traces `T_cd` from them ([`super::add_schur`]).

use crate::Mat;

/// The eight products of a term pair's factors with `X` and `Zi` ([`super::add_schur`]),
/// each column-indexed by `g`'s `(c, d)` and contiguous in `f`'s `(a, b)`.
pub(super) struct Pair {
    pub(super) qxp: Dense,
    pub(super) qxq: Dense,
    pub(super) pxp: Dense,
    pub(super) pxq: Dense,
    pub(super) pzq: Dense,
    pub(super) pzp: Dense,
    pub(super) qzq: Dense,
    pub(super) qzp: Dense,
}

impl Pair {
    /// `T_cd(a, b)`.
    #[inline(always)]
    pub(super) fn at(&self, a: usize, b: usize, c: usize, d: usize) -> f64 {
        self.qxp.at(b, c) * self.pzq.at(a, d)
            + self.qxq.at(b, d) * self.pzp.at(a, c)
            + self.pxp.at(a, c) * self.qzq.at(b, d)
            + self.pxq.at(a, d) * self.qzp.at(b, c)
    }

    /// `out[j (j + 1) / 2 + i] += k (T(i, j) + T(j, i))` for `i < j` and `k T(j, j)` on the
    /// diagonal, `T` the sum of `T_cd` over the places `(c, d)` (`r1 = r2 = r`, a whole
    /// symmetric variable of `f`, [`super::Layout::Packed`]): the gather of the scattered layout
    /// done in the variables' order. `T(j, i)` as a function of `i` is the same four
    /// products with the roles of the columns and the scalars exchanged. The same operations
    /// in the same order with 4-wide vectors where the CPU has AVX2 (bit for bit the same
    /// result: no fused multiply-add).
    pub(super) fn add_packed(&self, places: &[(usize, usize)], r: usize, k: f64, out: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked above), the one requirement of the
            // `target_feature` function; its body is the safe generic one.
            unsafe { self.add_packed_avx2(places, r, k, out) };
            return;
        }
        self.add_packed_generic(places, r, k, out);
    }

    /// [`Self::add_packed_generic`] compiled for AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn add_packed_avx2(&self, places: &[(usize, usize)], r: usize, k: f64, out: &mut [f64]) {
        self.add_packed_generic(places, r, k, out);
    }

    /// See [`Self::add_packed`].
    #[inline(always)]
    fn add_packed_generic(&self, places: &[(usize, usize)], r: usize, k: f64, out: &mut [f64]) {
        for j in 0..r {
            let dst = &mut out[j * (j + 1) / 2..j * (j + 1) / 2 + j + 1];
            for &(c, d) in places {
                let (zq_d, zp_c, xp_c, xq_d) = (self.pzq.col(d), self.pzp.col(c), self.pxp.col(c), self.pxq.col(d));
                let (xp_c2, xq_d2, zq_d2, zp_c2) = (self.qxp.col(c), self.qxq.col(d), self.qzq.col(d), self.qzp.col(c));
                // T(i, j) = k1 zq_d[i] + k2 zp_c[i] + xp_c[i] k3 + xq_d[i] k4, and
                // T(j, i) = xp_c2[i] h1 + xq_d2[i] h2 + h3 zq_d2[i] + h4 zp_c2[i].
                let (k1, k2, k3, k4) = (xp_c2[j], xq_d2[j], zq_d2[j], zp_c2[j]);
                let (h1, h2, h3, h4) = (zq_d[j], zp_c[j], xp_c[j], xq_d[j]);
                let upper = dst.len() - 1;
                for (i, o) in dst[..upper].iter_mut().enumerate() {
                    let t_ij = k1 * zq_d[i] + k2 * zp_c[i] + xp_c[i] * k3 + xq_d[i] * k4;
                    let t_ji = xp_c2[i] * h1 + xq_d2[i] * h2 + h3 * zq_d2[i] + h4 * zp_c2[i];
                    *o += k * (t_ij + t_ji);
                }
                dst[upper] += k * (k1 * h1 + k2 * h2 + h3 * k3 + h4 * k4);
            }
        }
    }

    /// `out += k T`, `T` the sum of `T_cd` over the places `(c, d)`, `r1 x r2` column-major
    /// (`out.len() = r1 r2`); 4-wide where the CPU has AVX2, as [`Self::add_packed`].
    pub(super) fn add_column_major(&self, places: &[(usize, usize)], r1: usize, k: f64, out: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: as in `add_packed`.
            unsafe { self.add_column_major_avx2(places, r1, k, out) };
            return;
        }
        self.add_column_major_generic(places, r1, k, out);
    }

    /// [`Self::add_column_major_generic`] compiled for AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn add_column_major_avx2(&self, places: &[(usize, usize)], r1: usize, k: f64, out: &mut [f64]) {
        self.add_column_major_generic(places, r1, k, out);
    }

    /// See [`Self::add_column_major`].
    #[inline(always)]
    fn add_column_major_generic(&self, places: &[(usize, usize)], r1: usize, k: f64, out: &mut [f64]) {
        for &(c, d) in places {
            let (zq_d, zp_c, xp_c, xq_d) = (self.pzq.col(d), self.pzp.col(c), self.pxp.col(c), self.pxq.col(d));
            let (xp_c2, xq_d2, zq_d2, zp_c2) = (self.qxp.col(c), self.qxq.col(d), self.qzq.col(d), self.qzp.col(c));
            for (bb, t) in out.chunks_exact_mut(r1).enumerate() {
                let (k1, k2, k3, k4) = (xp_c2[bb], xq_d2[bb], zq_d2[bb], zp_c2[bb]);
                for (a, ta) in t.iter_mut().enumerate() {
                    *ta += k * (k1 * zq_d[a] + k2 * zp_c[a] + xp_c[a] * k3 + xq_d[a] * k4);
                }
            }
        }
    }
}

/// A small matrix as a column-major slice, for the Schur loop's indexing.
pub(super) struct Dense {
    data: Vec<f64>,
    rows: usize,
}

impl Dense {
    pub(super) fn of(m: Mat<f64>) -> Self {
        let rows = m.nrows();
        let data = (0..m.ncols())
            .flat_map(|j| (0..rows).map(move |i| (i, j)))
            .map(|(i, j)| m[(i, j)])
            .collect();
        Dense { data, rows }
    }

    #[inline(always)]
    pub(super) fn at(&self, i: usize, j: usize) -> f64 {
        self.data[i + j * self.rows]
    }

    /// Column `j`.
    fn col(&self, j: usize) -> &[f64] {
        &self.data[j * self.rows..(j + 1) * self.rows]
    }
}
