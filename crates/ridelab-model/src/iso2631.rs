//! ISO 2631-1 frequency weighting `Wk` (vertical whole-body vibration) and the comfort
//! reactions of its Annex C.
//!
//! # The weighting
//!
//! The weighted acceleration `a_w` (m/s²) is the output of the continuous filter
//! `Wk(s) = H_h·H_l·H_t·H_s` driven by an acceleration `a` (m/s²), with `ω_i = 2π·f_i`
//! (rad/s) and `s` the Laplace variable (1/s):
//!
//! ```text
//! H_h = s² / (s² + ω1·s/Q1 + ω1²)                             high-pass (band limit)
//! H_l = ω2² / (s² + ω2·s/Q2 + ω2²)                            low-pass (band limit)
//! H_t = (1 + s/ω3) / (1 + s/(Q4·ω4) + s²/ω4²)                 acceleration-velocity transition
//! H_s = (ω5/ω6)² · (1 + s/(Q5·ω5) + s²/ω5²) / (1 + s/(Q6·ω6) + s²/ω6²)       upward step
//! ```
//!
//! | symbol | value | unit | | symbol | value | unit |
//! |---|---|---|---|---|---|---|
//! | `f1` | 0.4 | Hz | | `Q1` | 1/√2 | – |
//! | `f2` | 100 | Hz | | `Q2` | 1/√2 | – |
//! | `f3` | 12.5 | Hz | | | | |
//! | `f4` | 12.5 | Hz | | `Q4` | 0.63 | – |
//! | `f5` | 2.37 | Hz | | `Q5` | 0.91 | – |
//! | `f6` | 3.35 | Hz | | `Q6` | 0.91 | – |
//!
//! `|Wk(j2πf)|` reproduces the values of ISO 2631-1 Table 3 (0.418 at 0.5 Hz, 1.054 at
//! 6.3 Hz, 0.186 at 63 Hz, …) to better than 0.1 %. [`wk_response`] evaluates the
//! rational form above directly (complex arithmetic).
//!
//! # State-space realisation
//!
//! Every factor is a second-order section written over a monic denominator,
//!
//! ```text
//! H(s) = (n2·s² + n1·s + n0) / (s² + (ω/Q)·s + ω²)
//! ```
//!
//! | section | `ω` | `Q` | `n0` (rad²/s²) | `n1` (rad/s) | `n2` (–) |
//! |---|---|---|---|---|---|
//! | `H_h` | `ω1` | `Q1` | 0 | 0 | 1 |
//! | `H_l` | `ω2` | `Q2` | `ω2²` | 0 | 0 |
//! | `H_t` | `ω4` | `Q4` | `ω4²` | `ω4²/ω3` | 0 |
//! | `H_s` | `ω6` | `Q6` | `ω5²` | `ω5/Q5` | 1 |
//!
//! (`H_s`'s gain `(ω5/ω6)²` cancels against the normalisation of both quadratics.) Each
//! section is realised in controllable canonical form with its first state scaled by `ω`:
//! with `v` the solution of `v̈ + (ω/Q)·v̇ + ω²·v = u`, the state is `x = [ω·v, v̇]`, and
//!
//! ```text
//! ẋ = A_i·x + b_i·u,   y = c_iᵀ·x + d_i·u
//! A_i = [  0     ω   ]    b_i = [0]    c_i = [ (n0 − n2·ω²)/ω ]    d_i = n2
//!       [ −ω   −ω/Q  ]          [1]          [  n1 − n2·ω/Q   ]
//! ```
//!
//! so that `c_iᵀ(sI − A_i)⁻¹b_i + d_i = H(s)`. The scaling keeps every entry of `A_i` of
//! the order of `ω` (not `ω²`, as the plain canonical form would), which helps the
//! matrix exponential of an augmented plant.
//!
//! The sections are connected in series in the order `H_h → H_l → H_t → H_s` (input `a`
//! into `H_h`, output `a_w` out of `H_s`), each section's input being the previous one's
//! output. With the stacked state `z = [x_h, x_l, x_t, x_s]` (8 states) and the sections
//! numbered `1…4` in that order, the series formula is
//!
//! ```text
//! A_w[i][i] = A_i,        A_w[i][j] = b_i·(Π_{j<m<i} d_m)·c_jᵀ   (j < i),   A_w[i][j] = 0 (j > i)
//! b_w[i]    = b_i·Π_{m<i} d_m,        c_w[j] = (Π_{m>j} d_m)·c_j,        d_w = Π_m d_m
//! ```
//!
//! With `d_h = d_s = 1` and `d_l = d_t = 0` this gives (blocks of 2)
//!
//! ```text
//! A_w = [ A_h      0        0        0   ]    b_w = [b_h]    c_w = [ 0  ]    d_w = 0
//!       [ b_l·c_hᵀ A_l      0        0   ]          [b_l]          [ 0  ]
//!       [ 0        b_t·c_lᵀ A_t      0   ]          [ 0 ]          [c_t ]
//!       [ 0        0        b_s·c_tᵀ A_s ]          [ 0 ]          [c_s ]
//! ```
//!
//! The filter is strictly proper (`H_l` and `H_t` are), so `d_w = 0`: `a_w` is a function
//! of the filter state alone, `a_w = c_wᵀ·z`, and the filter is at rest for `z = 0`.
//!
//! # Comfort reactions (ISO 2631-1 Annex C)
//!
//! [`comfort_reactions`] lists every band of Annex C that contains a weighted r.m.s.
//! acceleration (the bands overlap). Each band is the half-open interval
//! `lower ≤ a_w,rms < upper` (m/s²):
//!
//! | band (m/s²) | reaction |
//! |---|---|
//! | `[0, 0.315)` | not uncomfortable |
//! | `[0.315, 0.63)` | a little uncomfortable |
//! | `[0.5, 1)` | fairly uncomfortable |
//! | `[0.8, 1.6)` | uncomfortable |
//! | `[1.25, 2.5)` | very uncomfortable |
//! | `[2, ∞)` | extremely uncomfortable |
//!
//! The lower bound is inclusive and the upper bound exclusive for every band, so the
//! bands cover `[0, ∞)` without a gap and each value lies in one or two of them. This
//! follows the standard's "less than 0.315 m/s²" exactly; its "greater than 2 m/s²"
//! includes 2 m/s² itself here (a boundary of measure zero). A negative or NaN value
//! lies in no band.

use core::f64::consts::{FRAC_1_SQRT_2, TAU};

/// High-pass corner `f1` (Hz).
pub const F1: f64 = 0.4;
/// High-pass quality factor `Q1` (–).
pub const Q1: f64 = FRAC_1_SQRT_2;
/// Low-pass corner `f2` (Hz).
pub const F2: f64 = 100.0;
/// Low-pass quality factor `Q2` (–).
pub const Q2: f64 = FRAC_1_SQRT_2;
/// Transition zero `f3` (Hz).
pub const F3: f64 = 12.5;
/// Transition pole pair `f4` (Hz).
pub const F4: f64 = 12.5;
/// Transition quality factor `Q4` (–).
pub const Q4: f64 = 0.63;
/// Upward-step zero pair `f5` (Hz).
pub const F5: f64 = 2.37;
/// Upward-step zero quality factor `Q5` (–).
pub const Q5: f64 = 0.91;
/// Upward-step pole pair `f6` (Hz).
pub const F6: f64 = 3.35;
/// Upward-step pole quality factor `Q6` (–).
pub const Q6: f64 = 0.91;

/// Number of states of the `Wk` realisation.
pub const WK_STATES: usize = 8;

/// A continuous second-order section `(n2·s² + n1·s + n0) / (s² + (ω/Q)·s + ω²)`
/// (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SecondOrderSection {
    /// Natural angular frequency `ω` of the poles (rad/s).
    pub omega: f64,
    /// Quality factor `Q` of the poles (–).
    pub q: f64,
    /// Numerator `[n0, n1, n2]` in ascending powers of `s` (rad²/s², rad/s, –), so that
    /// the section is dimensionless.
    pub num: [f64; 3],
}

impl SecondOrderSection {
    /// The scaled controllable canonical realisation `(A_i, b_i, c_i, d_i)` of the module
    /// docs: `A_i` in 1/s, `b_i` in –, `c_i` in 1/s, `d_i` in –, for an input and output
    /// acceleration (m/s²) and states in m/s.
    pub fn realisation(&self) -> ([[f64; 2]; 2], [f64; 2], [f64; 2], f64) {
        let (w, q) = (self.omega, self.q);
        let [n0, n1, n2] = self.num;
        (
            [[0.0, w], [-w, -w / q]],
            [0.0, 1.0],
            [(n0 - n2 * w * w) / w, n1 - n2 * w / q],
            n2,
        )
    }
}

/// The four sections of `Wk` in series order `[H_h, H_l, H_t, H_s]` (module docs).
pub fn wk_sections() -> [SecondOrderSection; 4] {
    let (w1, w2, w3, w4, w5, w6) = (TAU * F1, TAU * F2, TAU * F3, TAU * F4, TAU * F5, TAU * F6);
    [
        SecondOrderSection {
            omega: w1,
            q: Q1,
            num: [0.0, 0.0, 1.0],
        },
        SecondOrderSection {
            omega: w2,
            q: Q2,
            num: [w2 * w2, 0.0, 0.0],
        },
        SecondOrderSection {
            omega: w4,
            q: Q4,
            num: [w4 * w4, w4 * w4 / w3, 0.0],
        },
        SecondOrderSection {
            omega: w6,
            q: Q6,
            num: [w5 * w5, w5 / Q5, 1.0],
        },
    ]
}

/// The `Wk` filter as an 8-state continuous system `ż = A·z + b·a`, `a_w = cᵀ·z + d·a`,
/// for an input acceleration `a` (m/s²) and the weighted acceleration `a_w` (m/s²).
/// The state is the stacked section states `[x_h, x_l, x_t, x_s]` of the module docs,
/// each in m/s (an acceleration integrated once; only `a_w` has a physical meaning).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WkFilter {
    /// State matrix `A_w` (1/s), row-major, block lower-triangular.
    pub a: [[f64; WK_STATES]; WK_STATES],
    /// Input vector `b_w` (–: m/s² of `ż` per m/s² of input).
    pub b: [f64; WK_STATES],
    /// Output vector `c_w` (1/s: `a_w` per unit state).
    pub c: [f64; WK_STATES],
    /// Direct feed-through `d_w` (–); exactly 0 (the filter is strictly proper).
    pub d: f64,
}

impl Default for WkFilter {
    fn default() -> Self {
        Self::new()
    }
}

impl WkFilter {
    /// The series connection of [`wk_sections`] (module docs' formula).
    pub fn new() -> Self {
        let mut a = [[0.0; WK_STATES]; WK_STATES];
        let mut b = [0.0; WK_STATES];
        // The signal entering the next section, as `row·z + feed·a`.
        let mut row = [0.0; WK_STATES];
        let mut feed = 1.0;
        for (i, sec) in wk_sections().iter().enumerate() {
            let (ai, bi, ci, di) = sec.realisation();
            let o = 2 * i;
            for r in 0..2 {
                for k in 0..2 {
                    a[o + r][o + k] = ai[r][k];
                }
                if bi[r] != 0.0 {
                    // (a zero row of b_i leaves exact +0 entries, not −0)
                    for (j, &rj) in row.iter().enumerate().take(o) {
                        a[o + r][j] = bi[r] * rj;
                    }
                }
                b[o + r] = bi[r] * feed;
            }
            // This section's output: ci·x_i + di·(row·z + feed·a).
            if di == 0.0 {
                row = [0.0; WK_STATES];
            } else {
                row.iter_mut().for_each(|v| *v *= di);
            }
            row[o] = ci[0];
            row[o + 1] = ci[1];
            feed *= di;
        }
        Self {
            a,
            b,
            c: row,
            d: feed,
        }
    }

    /// The same transfer function in parallel form: `Wk(s) = Σ_i (p_i·s + q_i) / D_i(s)`
    /// over the sections' monic denominators `D_i(s) = s² + (ω_i/Q_i)·s + ω_i²`, each
    /// term realised as its section is (module docs: `A_i`, `b_i = [0, 1]`, `c_i = [q_i/ω_i,
    /// p_i]`), so that `A` is block diagonal: the blocks `A_i` and exact zeros elsewhere.
    /// A simulation's update of `z` then takes 2 of each row's 8 terms in `A`'s
    /// exponential, where the series form's is block lower triangular (24 of 64 zero).
    ///
    /// The partial fractions exist because `Wk` is strictly proper and its four pole pairs
    /// are distinct and complex (every `Q_i > ½`): with `λ_i` the root of `D_i` of
    /// positive imaginary part, `p_i·λ_i + q_i = N(λ_i) / Π_{m≠i} D_m(λ_i)`, `N` the
    /// product of the sections' numerators, which fixes the real `p_i` and `q_i`.
    pub fn parallel() -> Self {
        let sections = wk_sections();
        let at = |c: [f64; 3], s: Cx| {
            Cx::new(c[0], 0.0)
                .add(Cx::new(c[1], 0.0).mul(s))
                .add(Cx::new(c[2], 0.0).mul(s.mul(s)))
        };
        let den = |sec: &SecondOrderSection| [sec.omega * sec.omega, sec.omega / sec.q, 1.0];
        let mut a = [[0.0; WK_STATES]; WK_STATES];
        let mut b = [0.0; WK_STATES];
        let mut c = [0.0; WK_STATES];
        for (i, sec) in sections.iter().enumerate() {
            debug_assert!(sec.q > 0.5, "complex poles");
            let (w, q) = (sec.omega, sec.q);
            let root = Cx::new(-w / (2.0 * q), w * (1.0 - 1.0 / (4.0 * q * q)).sqrt());
            let mut r = Cx::new(1.0, 0.0);
            for (m, other) in sections.iter().enumerate() {
                r = r.mul(at(other.num, root));
                if m != i {
                    r = r.div(at(den(other), root));
                }
            }
            let p = r.im / root.im;
            let q0 = r.re - p * root.re;
            let (ai, bi, _, _) = SecondOrderSection {
                omega: w,
                q,
                num: [q0, p, 0.0],
            }
            .realisation();
            let o = 2 * i;
            for row in 0..2 {
                a[o + row][o..o + 2].copy_from_slice(&ai[row]);
                b[o + row] = bi[row];
            }
            c[o] = q0 / w;
            c[o + 1] = p;
        }
        Self { a, b, c, d: 0.0 }
    }

    /// `ż = A_w·z + b_w·a` for the state `z` and the input acceleration `a` (m/s²).
    #[inline]
    pub fn derivative(&self, z: &[f64; WK_STATES], a: f64) -> [f64; WK_STATES] {
        core::array::from_fn(|i| {
            let mut s = self.b[i] * a;
            for (aij, zj) in self.a[i].iter().zip(z) {
                s += aij * zj;
            }
            s
        })
    }

    /// The weighted acceleration `a_w = c_wᵀ·z + d_w·a` (m/s²).
    #[inline]
    pub fn output(&self, z: &[f64; WK_STATES], a: f64) -> f64 {
        let mut s = self.d * a;
        for (ci, zi) in self.c.iter().zip(z) {
            s += ci * zi;
        }
        s
    }
}

/// A complex number `re + j·im`, for the rational form without `std`.
#[derive(Clone, Copy)]
struct Cx {
    re: f64,
    im: f64,
}

impl Cx {
    const fn new(re: f64, im: f64) -> Self {
        Self { re, im }
    }
    fn add(self, o: Self) -> Self {
        Self::new(self.re + o.re, self.im + o.im)
    }
    fn mul(self, o: Self) -> Self {
        Self::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
    /// `self / o` (Smith's algorithm, no overflow for large `|o|`).
    fn div(self, o: Self) -> Self {
        if o.re.abs() >= o.im.abs() {
            let r = o.im / o.re;
            let den = o.re + o.im * r;
            Self::new((self.re + self.im * r) / den, (self.im - self.re * r) / den)
        } else {
            let r = o.re / o.im;
            let den = o.re * r + o.im;
            Self::new((self.re * r + self.im) / den, (self.im * r - self.re) / den)
        }
    }
}

/// `c0 + c1·s + c2·s²` at `s = j·w`.
fn quadratic(c0: f64, c1: f64, c2: f64, w: f64) -> Cx {
    Cx::new(c0 - c2 * w * w, c1 * w)
}

/// `Wk(j·2π·f)` as `(re, im)` (–) for the frequency `f_hz` (Hz), evaluated from the
/// rational form of the module docs, factor by factor.
pub fn wk_response(f_hz: f64) -> (f64, f64) {
    let w = TAU * f_hz;
    let (w1, w2, w3, w4, w5, w6) = (TAU * F1, TAU * F2, TAU * F3, TAU * F4, TAU * F5, TAU * F6);
    let h_h = quadratic(0.0, 0.0, 1.0, w).div(quadratic(w1 * w1, w1 / Q1, 1.0, w));
    let h_l = quadratic(w2 * w2, 0.0, 0.0, w).div(quadratic(w2 * w2, w2 / Q2, 1.0, w));
    let h_t =
        quadratic(1.0, 1.0 / w3, 0.0, w).div(quadratic(1.0, 1.0 / (Q4 * w4), 1.0 / (w4 * w4), w));
    let g = (w5 / w6) * (w5 / w6);
    let h_s = quadratic(g, g / (Q5 * w5), g / (w5 * w5), w).div(quadratic(
        1.0,
        1.0 / (Q6 * w6),
        1.0 / (w6 * w6),
        w,
    ));
    let h = h_h.mul(h_l).mul(h_t).mul(h_s);
    (h.re, h.im)
}

/// `|Wk(j·2π·f)|` (–) for the frequency `f_hz` (Hz).
pub fn wk_magnitude(f_hz: f64) -> f64 {
    let (re, im) = wk_response(f_hz);
    libm::hypot(re, im)
}

/// One band of ISO 2631-1 Annex C: `lower ≤ a_w,rms < upper` (m/s²).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ComfortBand {
    /// Inclusive lower bound (m/s²).
    pub lower: f64,
    /// Exclusive upper bound (m/s²); `∞` for the last band.
    pub upper: f64,
    /// The likely reaction, as worded by the standard.
    pub reaction: &'static str,
}

impl ComfortBand {
    /// Whether the weighted r.m.s. acceleration `aw_rms` (m/s²) lies in the band
    /// (`+∞` lies in the last band; NaN in none).
    pub fn contains(&self, aw_rms: f64) -> bool {
        self.lower <= aw_rms && (aw_rms < self.upper || self.upper == f64::INFINITY)
    }
}

/// The six overlapping bands of ISO 2631-1 Annex C, from the mildest.
pub const COMFORT_BANDS: [ComfortBand; 6] = [
    ComfortBand {
        lower: 0.0,
        upper: 0.315,
        reaction: "not uncomfortable",
    },
    ComfortBand {
        lower: 0.315,
        upper: 0.63,
        reaction: "a little uncomfortable",
    },
    ComfortBand {
        lower: 0.5,
        upper: 1.0,
        reaction: "fairly uncomfortable",
    },
    ComfortBand {
        lower: 0.8,
        upper: 1.6,
        reaction: "uncomfortable",
    },
    ComfortBand {
        lower: 1.25,
        upper: 2.5,
        reaction: "very uncomfortable",
    },
    ComfortBand {
        lower: 2.0,
        upper: f64::INFINITY,
        reaction: "extremely uncomfortable",
    },
];

/// The reactions of every Annex C band containing the weighted r.m.s. acceleration
/// `aw_rms` (m/s²), mildest first: one or two for `aw_rms ≥ 0`, none for a negative or
/// NaN value. E.g. 0.55 m/s² gives "a little uncomfortable" and "fairly uncomfortable".
pub fn comfort_reactions(aw_rms: f64) -> impl Iterator<Item = &'static str> {
    COMFORT_BANDS
        .iter()
        .filter(move |b| b.contains(aw_rms))
        .map(|b| b.reaction)
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec::Vec;

    /// ISO 2631-1 Table 3, `Wk`: (frequency Hz, weighting factor).
    const TABLE3: [(f64, f64); 13] = [
        (0.5, 0.418),
        (1.0, 0.482),
        (2.0, 0.531),
        (4.0, 0.967),
        (5.0, 1.039),
        (6.3, 1.054),
        (8.0, 1.036),
        (10.0, 0.988),
        (12.5, 0.902),
        (16.0, 0.769),
        (20.0, 0.636),
        (31.5, 0.405),
        (63.0, 0.186),
    ];

    type C = (f64, f64);

    fn cmul(a: C, b: C) -> C {
        (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
    }
    fn cdiv(a: C, b: C) -> C {
        let n = b.0 * b.0 + b.1 * b.1;
        ((a.0 * b.0 + a.1 * b.1) / n, (a.1 * b.0 - a.0 * b.1) / n)
    }
    fn csub(a: C, b: C) -> C {
        (a.0 - b.0, a.1 - b.1)
    }
    fn cabs(a: C) -> f64 {
        libm::hypot(a.0, a.1)
    }

    /// Solve `M·x = r` for a complex `n × n` matrix by Gaussian elimination with partial
    /// pivoting (an independent check, no structure assumed).
    #[allow(clippy::needless_range_loop)] // matrix algebra reads best with indices
    fn solve(mut m: Vec<Vec<C>>, mut r: Vec<C>) -> Vec<C> {
        let n = r.len();
        for col in 0..n {
            let p = (col..n)
                .max_by(|&i, &j| cabs(m[i][col]).total_cmp(&cabs(m[j][col])))
                .unwrap();
            m.swap(col, p);
            r.swap(col, p);
            for i in col + 1..n {
                let f = cdiv(m[i][col], m[col][col]);
                for j in col..n {
                    let v = cmul(f, m[col][j]);
                    m[i][j] = csub(m[i][j], v);
                }
                let v = cmul(f, r[col]);
                r[i] = csub(r[i], v);
            }
        }
        let mut x = alloc::vec![(0.0, 0.0); n];
        for i in (0..n).rev() {
            let mut s = r[i];
            for j in i + 1..n {
                s = csub(s, cmul(m[i][j], x[j]));
            }
            x[i] = cdiv(s, m[i][i]);
        }
        x
    }

    /// `c(jωI − A)⁻¹b + d` of the 8-state realisation at `f` Hz.
    fn state_space_response(f: &WkFilter, f_hz: f64) -> C {
        let w = TAU * f_hz;
        let n = WK_STATES;
        let m: Vec<Vec<C>> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| (-f.a[i][j], if i == j { w } else { 0.0 }))
                    .collect()
            })
            .collect();
        let r: Vec<C> = f.b.iter().map(|&v| (v, 0.0)).collect();
        let x = solve(m, r);
        let mut y = (f.d, 0.0);
        for (ci, xi) in f.c.iter().zip(&x) {
            y = (y.0 + ci * xi.0, y.1 + ci * xi.1);
        }
        y
    }

    #[test]
    fn strictly_proper() {
        let f = WkFilter::new();
        assert_eq!(f.d, 0.0);
        // a_w depends on the state only
        assert_eq!(f.output(&[0.0; 8], 1.0), 0.0);
    }

    #[test]
    fn block_structure() {
        let f = WkFilter::new();
        for i in 0..8 {
            for j in 0..8 {
                let (bi, bj) = (i / 2, j / 2);
                // block lower bidiagonal: diagonal blocks and the one below only
                if bj > bi || bi > bj + 1 {
                    assert_eq!(f.a[i][j], 0.0, "A[{i}][{j}]");
                }
            }
        }
        assert_eq!(f.b, [0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(&f.c[..4], &[0.0; 4]);
    }

    #[test]
    fn sections_realise_their_rational_form() {
        for sec in wk_sections() {
            let (a, b, c, d) = sec.realisation();
            for f_hz in [0.1, 1.0, 3.0, 12.5, 100.0, 500.0] {
                let w = TAU * f_hz;
                // (jωI − A)⁻¹b for the 2×2 case by Cramer's rule
                let m = [
                    [(-a[0][0], w), (-a[0][1], 0.0)],
                    [(-a[1][0], 0.0), (-a[1][1], w)],
                ];
                let det = csub(cmul(m[0][0], m[1][1]), cmul(m[0][1], m[1][0]));
                let x0 = cdiv(
                    csub(cmul((b[0], 0.0), m[1][1]), cmul(m[0][1], (b[1], 0.0))),
                    det,
                );
                let x1 = cdiv(
                    csub(cmul(m[0][0], (b[1], 0.0)), cmul((b[0], 0.0), m[1][0])),
                    det,
                );
                let ss = (c[0] * x0.0 + c[1] * x1.0 + d, c[0] * x0.1 + c[1] * x1.1);
                let [n0, n1, n2] = sec.num;
                let num = (n0 - n2 * w * w, n1 * w);
                let den = (sec.omega * sec.omega - w * w, sec.omega / sec.q * w);
                let h = cdiv(num, den);
                let err = cabs(csub(ss, h));
                assert!(err <= 1e-13 * cabs(h).max(1e-3), "{f_hz} Hz: {err}");
            }
        }
    }

    #[test]
    fn state_space_equals_rational_form() {
        let f = WkFilter::new();
        let mut freqs: Vec<f64> = TABLE3.iter().map(|&(f, _)| f).collect();
        freqs.extend([0.01, 0.1, 0.4, 2.37, 3.35, 100.0, 250.0, 1000.0]);
        for f_hz in freqs {
            let ss = state_space_response(&f, f_hz);
            let h = wk_response(f_hz);
            let err = cabs(csub(ss, h));
            assert!(
                err <= 1e-12 * cabs(h),
                "{f_hz} Hz: state space {ss:?}, rational {h:?}, error {err:e}"
            );
        }
    }

    #[test]
    fn parallel_form_is_block_diagonal_and_the_same_filter() {
        let f = WkFilter::parallel();
        for i in 0..8 {
            for j in 0..8 {
                if i / 2 != j / 2 {
                    assert_eq!(f.a[i][j].to_bits(), 0, "A[{i}][{j}] exactly +0");
                }
            }
        }
        assert_eq!(f.b, [0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0]);
        assert_eq!(f.d, 0.0);
        let series = WkFilter::new();
        let mut freqs: Vec<f64> = TABLE3.iter().map(|&(f, _)| f).collect();
        freqs.extend([0.01, 0.1, 0.4, 2.37, 3.35, 100.0, 250.0, 1000.0]);
        // Absolute errors, |Wk| being at most 1.06 (its peak, near 6 Hz): where |Wk| is
        // small (3e-4 at 0.01 Hz) the four terms cancel, and the relative error of the sum
        // grows as 1/|Wk| (2.6e-12 there) while the absolute one stays at rounding, which
        // is what a simulated `a_w` sees (docs/model.md §10: accuracy relative to
        // max |a_w|). Observed ≤ 1e-15; asserted 1e-14.
        let mut worst: f64 = 0.0;
        for f_hz in freqs {
            let h = wk_response(f_hz);
            let pf = state_space_response(&f, f_hz);
            let err = cabs(csub(pf, h));
            worst = worst.max(err);
            assert!(
                err <= 1e-14,
                "{f_hz} Hz: parallel {pf:?}, rational {h:?}, {err:e}"
            );
            let se = state_space_response(&series, f_hz);
            assert!(
                cabs(csub(pf, se)) <= 1e-14,
                "{f_hz} Hz: against the series form"
            );
        }
        assert!(worst > 0.0, "the comparison ran");
    }

    #[test]
    fn magnitudes_match_iso_table_3() {
        let mut worst: f64 = 0.0;
        for (f_hz, v) in TABLE3 {
            let m = wk_magnitude(f_hz);
            let rel = (m / v - 1.0).abs();
            worst = worst.max(rel);
            assert!(rel < 5e-3, "{f_hz} Hz: |Wk| = {m}, table {v}");
        }
        // the table is rounded to 3 digits; the filter is within 0.1 % of it
        assert!(worst < 1e-3, "{worst}");
    }

    #[test]
    fn limits() {
        // high-pass at 0 Hz, low-pass above 100 Hz, real and positive DC phase limit
        assert_eq!(wk_magnitude(0.0), 0.0);
        assert!(wk_magnitude(1e4) < 1e-3);
        let (re, im) = wk_response(-5.0);
        let (re2, im2) = wk_response(5.0);
        assert_eq!((re, -im), (re2, im2));
    }

    fn reactions(a: f64) -> Vec<&'static str> {
        comfort_reactions(a).collect()
    }

    #[test]
    fn comfort_bands_and_boundaries() {
        assert_eq!(reactions(0.0), ["not uncomfortable"]);
        assert_eq!(reactions(0.3), ["not uncomfortable"]);
        assert_eq!(reactions(0.315), ["a little uncomfortable"]);
        assert_eq!(reactions(0.4), ["a little uncomfortable"]);
        assert_eq!(
            reactions(0.5),
            ["a little uncomfortable", "fairly uncomfortable"]
        );
        assert_eq!(
            reactions(0.55),
            ["a little uncomfortable", "fairly uncomfortable"]
        );
        assert_eq!(reactions(0.63), ["fairly uncomfortable"]);
        assert_eq!(reactions(0.8), ["fairly uncomfortable", "uncomfortable"]);
        assert_eq!(reactions(1.0), ["uncomfortable"]);
        assert_eq!(reactions(1.25), ["uncomfortable", "very uncomfortable"]);
        assert_eq!(reactions(1.6), ["very uncomfortable"]);
        assert_eq!(
            reactions(2.0),
            ["very uncomfortable", "extremely uncomfortable"]
        );
        assert_eq!(reactions(2.5), ["extremely uncomfortable"]);
        assert_eq!(reactions(100.0), ["extremely uncomfortable"]);
        assert_eq!(reactions(f64::INFINITY), ["extremely uncomfortable"]);
        assert!(reactions(-0.1).is_empty());
        assert!(reactions(f64::NAN).is_empty());
        // just below each boundary
        let below = |x: f64| x - x * f64::EPSILON;
        assert_eq!(reactions(below(0.315)), ["not uncomfortable"]);
        assert_eq!(
            reactions(below(0.63)),
            ["a little uncomfortable", "fairly uncomfortable"]
        );
        assert_eq!(reactions(below(0.5)), ["a little uncomfortable"]);
        assert_eq!(reactions(below(2.0)), ["very uncomfortable"]);
        assert_eq!(
            reactions(below(2.5)),
            ["very uncomfortable", "extremely uncomfortable"]
        );
    }

    #[test]
    fn every_non_negative_value_has_one_or_two_reactions() {
        for i in 0..=3000 {
            let a = i as f64 * 1e-3;
            let n = comfort_reactions(a).count();
            assert!((1..=2).contains(&n), "{a}: {n}");
        }
    }
}
