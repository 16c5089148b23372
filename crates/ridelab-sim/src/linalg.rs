//! Small dense matrices and the matrix exponential, for the exact discretisation.
//!
//! The exponential uses scaling and squaring with a truncated Taylor series:
//! `exp(M) = (exp(M/2^s))^(2^s)` with `s` chosen so that `‖M/2^s‖₁ ≤ 1/4`, and the
//! series summed to 20 terms, whose truncation error is below `(1/4)^21/21! ≈ 4·10⁻³³`
//! relative — far below rounding. Rounding grows at most like `2^s·ε` through the
//! squarings; for the plants here (`‖A·Ts‖₁` of order 1–100) that is ≤ 10⁻¹³.
//!
//! A matrix with a non-finite entry (NaN or ±∞), or whose norm overflows, has no
//! exponential here: the result is NaN everywhere, which the loop reports as diverged at
//! its first step. (Scaling by `2^s` with `s = log2(∞)` would square the matrix
//! `u32::MAX` times: a hang.)

/// A dense square matrix, row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Mat {
    n: usize,
    a: Vec<f64>,
}

impl Mat {
    /// The `n × n` zero matrix.
    pub fn zeros(n: usize) -> Self {
        Self {
            n,
            a: vec![0.0; n * n],
        }
    }

    /// The `n × n` identity.
    pub fn identity(n: usize) -> Self {
        let mut m = Self::zeros(n);
        for i in 0..n {
            m[(i, i)] = 1.0;
        }
        m
    }

    /// Dimension `n`.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// `self · other`.
    pub fn mul(&self, other: &Mat) -> Mat {
        self.mul_ranged(other, &other.row_ranges())
    }

    /// Per row, the columns from its first to past its last nonzero (`(0, 0)`: none).
    fn row_ranges(&self) -> Vec<(usize, usize)> {
        let n = self.n;
        if n == 0 {
            return Vec::new();
        }
        self.a
            .chunks_exact(n)
            .map(|row| match row.iter().position(|v| *v != 0.0) {
                Some(first) => (
                    first,
                    n - row.iter().rev().position(|v| *v != 0.0).unwrap_or(0),
                ),
                None => (0, 0),
            })
            .collect()
    }

    /// `self · other`, given `other`'s [`Self::row_ranges`] (for the exponential's
    /// series, which multiplies by one matrix twenty times).
    fn mul_ranged(&self, other: &Mat, ranges: &[(usize, usize)]) -> Mat {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor supports AVX2, checked just above.
            return unsafe { self.mul_avx2(other, ranges) };
        }
        self.mul_portable(other, ranges)
    }

    /// [`Self::mul_portable`] compiled for AVX2 (four columns a register; the same
    /// unfused operations, so the same bits).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn mul_avx2(&self, other: &Mat, ranges: &[(usize, usize)]) -> Mat {
        self.mul_portable(other, ranges)
    }

    #[inline(always)]
    fn mul_portable(&self, other: &Mat, ranges: &[(usize, usize)]) -> Mat {
        let n = self.n;
        assert_eq!(n, other.n);
        let mut c = Mat::zeros(n);
        if n == 0 {
            return c;
        }
        assert_eq!(ranges.len(), n, "one range per row of `other`");
        // Row i of c += a_ik · row k of other, for k ascending: each entry is summed in
        // the order k = 0, 1, … (the order of a dot product). Rows are slices, so that
        // the inner loop has no bounds checks and is vectorised across j; and only the
        // columns from a row's first to its last nonzero are added — the exponentials'
        // block matrices are mostly zeros. Leaving out `a_ik · 0` changes no entry: a
        // sum that starts at +0 never becomes −0, and adding ±0 leaves it as it is (for a
        // finite `a_ik`; an infinite one, in a product that has overflowed already,
        // would have made NaN of an entry this leaves as it is).
        for (crow, arow) in c.a.chunks_exact_mut(n).zip(self.a.chunks_exact(n)) {
            for ((&aik, brow), &(j0, j1)) in arow.iter().zip(other.a.chunks_exact(n)).zip(ranges) {
                if aik != 0.0 {
                    for (cij, &bkj) in crow[j0..j1].iter_mut().zip(&brow[j0..j1]) {
                        *cij += aik * bkj;
                    }
                }
            }
        }
        c
    }

    /// `self · s`.
    pub fn scaled(&self, s: f64) -> Mat {
        Mat {
            n: self.n,
            a: self.a.iter().map(|v| v * s).collect(),
        }
    }

    /// Maximum absolute column sum `‖·‖₁`.
    pub fn norm1(&self) -> f64 {
        (0..self.n)
            .map(|j| (0..self.n).map(|i| self[(i, j)].abs()).sum::<f64>())
            .fold(0.0, f64::max)
    }

    /// The `N × N` block with top-left corner `(i0, j0)`, as a fixed-size array.
    pub fn block<const N: usize>(&self, i0: usize, j0: usize) -> [[f64; N]; N] {
        core::array::from_fn(|i| core::array::from_fn(|j| self[(i0 + i, j0 + j)]))
    }

    /// `exp(self)`; NaN everywhere if an entry or `‖self‖₁` is not finite (module docs).
    pub fn exp(&self) -> Mat {
        let norm = self.norm1();
        if !(norm.is_finite() && self.a.iter().all(|v| v.is_finite())) {
            return Mat {
                n: self.n,
                a: vec![f64::NAN; self.n * self.n],
            };
        }
        let mut s = 0u32;
        if norm > 0.25 {
            // past f64::MAX/4, norm/0.25 overflows (and s = log2(∞) would be u32::MAX
            // squarings): log2(norm) + 2 there, so s ≤ 1026
            let log2 = if norm <= f64::MAX / 4.0 {
                (norm / 0.25).log2()
            } else {
                norm.log2() + 2.0
            };
            s = log2.ceil() as u32;
        }
        let m = self.scaled(0.5f64.powi(s as i32));
        // Taylor: E = I + M + M²/2! + … + M^20/20!, Horner-free accumulation
        let mut e = Mat::identity(self.n);
        let mut term = Mat::identity(self.n);
        let ranges = m.row_ranges();
        for k in 1..=20 {
            // `term·m` scaled in place (the products of `scaled`, without a copy)
            term = term.mul_ranged(&m, &ranges);
            let s = 1.0 / k as f64;
            term.a.iter_mut().for_each(|v| *v *= s);
            for (ei, ti) in e.a.iter_mut().zip(&term.a) {
                *ei += ti;
            }
        }
        for _ in 0..s {
            e = e.mul(&e);
        }
        e
    }
}

impl std::ops::Index<(usize, usize)> for Mat {
    type Output = f64;
    fn index(&self, (i, j): (usize, usize)) -> &f64 {
        &self.a[i * self.n + j]
    }
}

impl std::ops::IndexMut<(usize, usize)> for Mat {
    fn index_mut(&mut self, (i, j): (usize, usize)) -> &mut f64 {
        &mut self.a[i * self.n + j]
    }
}

/// `m · v` for a fixed `N × N` matrix, each row summed left to right.
#[inline(always)]
pub fn mv<const N: usize>(m: &[[f64; N]; N], v: &[f64; N]) -> [f64; N] {
    core::array::from_fn(|i| dot(&m[i], v))
}

/// `a · b`, summed left to right from `a[0]·b[0]` (no leading `0.0 +`, so that a sum
/// of zeros keeps its sign, as a hand-written expression would).
#[inline(always)]
pub fn dot<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    let mut s = a[0] * b[0];
    for j in 1..N {
        s += a[j] * b[j];
    }
    s
}

/// `a + s·b` for `N`-vectors.
#[inline(always)]
pub fn axpy<const N: usize>(a: &mut [f64; N], s: f64, b: &[f64; N]) {
    for i in 0..N {
        a[i] += s * b[i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The product by its definition: `c_ij = Σ_k a_ik·b_kj`, summed for k = 0, 1, …
    /// from +0 — what `mul` computes, bit for bit, while it skips zero rows and columns.
    #[test]
    fn mul_is_the_definitions_sum_bit_for_bit() {
        // a generator of values with zeros, zero rows and zero columns, negative zeros
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        for n in [1, 2, 5, 13, 39] {
            for _ in 0..20 {
                let mut m = || {
                    let mut a = Mat::zeros(n);
                    let (zero_row, zero_col) =
                        (next() as usize % (n + 1), next() as usize % (n + 1));
                    for i in 0..n {
                        for j in 0..n {
                            let r = next();
                            a.a[i * n + j] = match r % 5 {
                                _ if i == zero_row || j == zero_col => 0.0,
                                0 => 0.0,
                                1 => -0.0,
                                _ => (r >> 11) as f64 / (1u64 << 53) as f64 - 0.5,
                            };
                        }
                    }
                    a
                };
                let (a, b) = (m(), m());
                let c = a.mul(&b);
                for i in 0..n {
                    for j in 0..n {
                        let mut s = 0.0;
                        for k in 0..n {
                            s += a[(i, k)] * b[(k, j)];
                        }
                        assert_eq!(c[(i, j)].to_bits(), s.to_bits(), "n {n}, ({i}, {j})");
                    }
                }
            }
        }
    }

    #[test]
    fn exp_of_a_non_finite_matrix_is_nan_at_once() {
        for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
            let mut m = Mat::identity(3);
            m[(1, 2)] = bad;
            assert!(m.exp().a.iter().all(|v| v.is_nan()), "{bad}");
        }
        // finite entries whose column sum overflows
        let mut m = Mat::identity(2);
        m[(0, 1)] = f64::MAX;
        m[(1, 1)] = f64::MAX;
        assert!(m.exp().a.iter().all(|v| v.is_nan()));
        // finite but huge: a bounded number of squarings (1026), whatever it overflows to
        // (norm/0.25 = ∞ once gave u32::MAX of them)
        m[(1, 1)] = 0.0;
        let _ = m.exp();
    }

    #[test]
    fn exp_of_rotation_generator_is_rotation() {
        // exp([[0, −θ], [θ, 0]]) = [[cos θ, −sin θ], [sin θ, cos θ]]
        for theta in [0.0, 1e-3, 0.7, 3.0, 40.0] {
            let mut m = Mat::zeros(2);
            m[(0, 1)] = -theta;
            m[(1, 0)] = theta;
            let e = m.exp();
            let tol = 1e-14 * (1.0 + theta);
            assert!((e[(0, 0)] - theta.cos()).abs() < tol, "{theta}");
            assert!((e[(0, 1)] + theta.sin()).abs() < tol);
            assert!((e[(1, 0)] - theta.sin()).abs() < tol);
            assert!((e[(1, 1)] - theta.cos()).abs() < tol);
        }
    }

    #[test]
    fn exp_of_jordan_block() {
        // exp([[λ, 1], [0, λ]]·t) = e^{λt}[[1, t], [0, 1]]
        let (l, t) = (-3.0f64, 0.8f64);
        let mut m = Mat::zeros(2);
        m[(0, 0)] = l * t;
        m[(1, 1)] = l * t;
        m[(0, 1)] = t;
        let e = m.exp();
        let g = (l * t).exp();
        assert!((e[(0, 0)] - g).abs() < 1e-15);
        assert!((e[(0, 1)] - g * t).abs() < 1e-15);
        assert!(e[(1, 0)].abs() < 1e-300);
    }

    /// Against nalgebra's Padé-13 exponential (an independent implementation). The
    /// tolerance is 1e-14·2^s, the rounding growth of `s` squarings (s = 4 at Ts = 1e-3,
    /// 12 at h = 0.3); at h = 0.3 the (1,0) entry was checked against mpmath at 50 digits:
    /// 12.366856455262253, which nalgebra matches to 1e-16.
    #[test]
    fn exp_matches_nalgebra_on_the_quarter_car() {
        let car = ridelab_model::QuarterCar::new(Default::default()).unwrap();
        let a = car.linear_model().a;
        for h in [1e-4, 1e-3, 2e-2, 0.3] {
            let mut m = Mat::zeros(4);
            let mut na = nalgebra::Matrix4::<f64>::zeros();
            for i in 0..4 {
                for j in 0..4 {
                    m[(i, j)] = a[i][j] * h;
                    na[(i, j)] = a[i][j] * h;
                }
            }
            let e = m.exp();
            let en = na.exp();
            for i in 0..4 {
                for j in 0..4 {
                    let scale = en.abs().max().max(1.0);
                    let squarings = (m.norm1() / 0.25).log2().ceil().max(0.0);
                    assert!(
                        (e[(i, j)] - en[(i, j)]).abs() < 1e-14 * 2f64.powf(squarings) * scale,
                        "h={h} ({i},{j}): {} vs {}",
                        e[(i, j)],
                        en[(i, j)]
                    );
                }
            }
        }
    }
}
