//! Special functions the tests and intervals need: the complementary error function, the
//! standard normal CDF, `ln Γ`, the regularised incomplete beta function and Student's `t`
//! distribution (CDF and quantile). `f64`, no tables beyond the Lanczos coefficients.
//!
//! # Formulas
//!
//! - **erfc** (Abramowitz & Stegun 1964, *Handbook of Mathematical Functions*, 7.1.6 and
//!   7.1.14): for `0 ≤ x < 0.75` the series with positive terms
//!
//!   ```text
//!   erf x = (2/√π)·e^{−x²}·Σ_{n≥0} 2ⁿ·x^{2n+1} / (1·3·5···(2n+1)),   erfc x = 1 − erf x,
//!   ```
//!
//!   and for `x ≥ 0.75` the continued fraction, evaluated by the modified Lentz method
//!   (Press et al., *Numerical Recipes*, 3rd ed., 2007, §5.2)
//!
//!   ```text
//!   erfc x = e^{−x²}/√π · 1/(x + (1/2)/(x + 1/(x + (3/2)/(x + 2/(x + …))))),
//!   ```
//!
//!   and `erfc(−x) = 2 − erfc x`. Relative error ≲ 2e-15 (checked against 40-digit
//!   values in the tests); `1 − erf x` loses at most a factor 2.5 to cancellation below
//!   the switch.
//! - **Standard normal CDF**: `Φ(z) = ½·erfc(−z/√2)`.
//! - **ln Γ** (Lanczos 1964, *SIAM J. Numer. Anal.* B 1, 86–96; the `g = 7`, 9-term
//!   coefficients of P. Godfrey): `Γ(x) = √(2π)·t^{x−½}·e^{−t}·A_g(x)`, `t = x + g − ½`,
//!   with the reflection `Γ(x)Γ(1−x) = π/sin(πx)` below ½. Relative error ~1e-15 for
//!   `x ≥ ½`.
//! - **ln B(a, b)** `= ln Γ(a) + ln Γ(b) − ln Γ(a+b)`; for a large argument the large
//!   terms are cancelled analytically (as R's `lbeta`, after Didonato & Morris 1992,
//!   *ACM TOMS* 18, 360–373) with Stirling's remainder
//!   `ω(x) = ln Γ(x) − (x−½)·ln x + x − ½·ln 2π = Σ_k B_{2k}/(2k(2k−1)·x^{2k−1})`
//!   (A&S 6.1.40; 8 terms, `x ≥ 10`): with `p ≤ q`,
//!
//!   ```text
//!   p ≥ 10:  ln B = −½ ln q + ½ ln 2π + ω(p) + ω(q) − ω(p+q)
//!                   + (p − ½)·ln(p/(p+q)) + q·ln(1 − p/(p+q)),
//!   q ≥ 10:  ln B = ln Γ(p) + ω(q) − ω(p+q) + p − p·ln(p+q) + (q − ½)·ln(1 − p/(p+q)).
//!   ```
//! - **Regularised incomplete beta** `I_x(a, b) = B(x; a, b)/B(a, b)` (A&S 26.5.8; Numerical
//!   Recipes §6.4): `I_x(a,b) = x^a·(1−x)^b / (a·B(a,b)) · 1/(1+ d₁/(1+ d₂/(1+ …)))` with
//!   `d_{2m+1} = −(a+m)(a+b+m)x / ((a+2m)(a+2m+1))`, `d_{2m} = m(b−m)x / ((a+2m−1)(a+2m))`,
//!   used for `x < (a+1)/(a+b+2)`, else through `I_x(a,b) = 1 − I_{1−x}(b,a)`; the smaller
//!   of `I` and `1 − I` is computed directly, so neither loses digits to cancellation.
//!   Relative error ~1e-15 for moderate `a, b`; up to ~3e-13 for `a ~ 10⁴` next to the
//!   switch (the continued fraction's own conditioning there).
//! - **Student's t** with `ν` degrees of freedom (A&S 26.7.1 with 26.5.27):
//!   `P(|T| > t) = I_{ν/(ν+t²)}(ν/2, ½)`; the quantile `t_{p,ν}` solves `F(t) = p` by
//!   bisection on a doubling bracket to the last bit.

use core::f64::consts::{FRAC_2_SQRT_PI, PI, SQRT_2};

/// The complementary error function `erfc x = (2/√π)·∫ₓ^∞ e^{−s²} ds` (see the module docs).
pub fn erfc(x: f64) -> f64 {
    if x.is_nan() {
        f64::NAN
    } else if x < 0.0 {
        2.0 - erfc(-x)
    } else if x < 0.75 {
        1.0 - erf_series(x)
    } else {
        erfc_continued_fraction(x)
    }
}

/// `erf x` for `0 ≤ x < 0.75` by A&S 7.1.6 (positive terms: no cancellation).
fn erf_series(x: f64) -> f64 {
    let x2 = x * x;
    let mut term = x;
    let mut sum = x;
    for n in 1..200 {
        term *= 2.0 * x2 / (2 * n + 1) as f64;
        sum += term;
        if term <= sum * 1e-17 {
            break;
        }
    }
    FRAC_2_SQRT_PI * (-x2).exp() * sum
}

/// `erfc x` for `x ≥ 0.75` by A&S 7.1.14, modified Lentz (343 terms at 0.75, 39 at
/// 2.5, 18 at 5).
fn erfc_continued_fraction(x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let e = (-x * x).exp();
    if e == 0.0 {
        return 0.0;
    }
    // f = b₀ + a₁/(b₁ + a₂/(b₂ + …)), b_j = x, a_j = j/2
    let mut f = x;
    let mut c = f;
    let mut d = 0.0;
    for j in 1..2000 {
        let a = j as f64 * 0.5;
        d = x + a * d;
        if d == 0.0 {
            d = TINY;
        }
        c = x + a / c;
        if c == 0.0 {
            c = TINY;
        }
        d = 1.0 / d;
        let delta = c * d;
        f *= delta;
        if (delta - 1.0).abs() < 1e-16 {
            break;
        }
    }
    e / (f * PI.sqrt())
}

/// The standard normal CDF `Φ(z) = ½·erfc(−z/√2)`.
pub fn normal_cdf(z: f64) -> f64 {
    0.5 * erfc(-z / SQRT_2)
}

/// `ln Γ(x)` for `x > 0` (Lanczos, see the module docs); NaN for `x ≤ 0` or NaN.
pub fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    // as published (more digits than an f64 holds; the nearest f64 is meant)
    #[allow(clippy::excessive_precision)]
    const COEF: [f64; 9] = [
        0.999_999_999_999_809_93,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_13,
        -176.615_029_162_140_59,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_571_6e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x.is_nan() || x <= 0.0 {
        return f64::NAN;
    }
    if x.is_infinite() {
        return f64::INFINITY;
    }
    if x < 0.5 {
        // Γ(x)·Γ(1 − x) = π / sin(πx), sin(πx) > 0 on (0, ½)
        return (PI / (PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = COEF[0];
    for (i, c) in COEF.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    let t = x + G + 0.5;
    0.5 * (2.0 * PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Stirling's remainder `ω(x) = ln Γ(x) − (x − ½)·ln x + x − ½·ln 2π` for `x ≥ 10`
/// (A&S 6.1.40, eight terms: the ninth is below 1e-17 at `x = 10`).
fn stirling_remainder(x: f64) -> f64 {
    // B_{2k} / (2k(2k − 1)), k = 1 … 8
    const C: [f64; 8] = [
        1.0 / 12.0,
        -1.0 / 360.0,
        1.0 / 1260.0,
        -1.0 / 1680.0,
        1.0 / 1188.0,
        -691.0 / 360_360.0,
        1.0 / 156.0,
        -3617.0 / 122_400.0,
    ];
    let r = 1.0 / (x * x);
    let mut sum = 0.0;
    for c in C.iter().rev() {
        sum = sum * r + c;
    }
    sum / x
}

/// `ln B(a, b) = ln Γ(a) + ln Γ(b) − ln Γ(a + b)` for `a, b > 0`, without the cancellation
/// of large terms (module docs); NaN otherwise.
pub fn ln_beta(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() || a <= 0.0 || b <= 0.0 {
        return f64::NAN;
    }
    let (p, q) = if a <= b { (a, b) } else { (b, a) };
    let ln_sqrt_2pi = 0.5 * (2.0 * PI).ln();
    let s = p + q;
    if p >= 10.0 {
        let corr = stirling_remainder(p) + stirling_remainder(q) - stirling_remainder(s);
        -0.5 * q.ln() + ln_sqrt_2pi + corr + (p - 0.5) * (p / s).ln() + q * (-p / s).ln_1p()
    } else if q >= 10.0 {
        let corr = stirling_remainder(q) - stirling_remainder(s);
        ln_gamma(p) + corr + p - p * s.ln() + (q - 0.5) * (-p / s).ln_1p()
    } else {
        ln_gamma(p) + ln_gamma(q) - ln_gamma(s)
    }
}

/// The regularised incomplete beta function as the pair `(I_x(a, b), 1 − I_x(a, b))`, with
/// `y = 1 − x` given by the caller (so that it carries no rounding of `1 − x`), `a, b > 0`,
/// `x, y ∈ [0, 1]`. The smaller member of the pair is computed directly.
pub fn beta_inc_pair(a: f64, b: f64, x: f64, y: f64) -> (f64, f64) {
    if a.is_nan() || b.is_nan() || x.is_nan() || y.is_nan() || a <= 0.0 || b <= 0.0 {
        return (f64::NAN, f64::NAN);
    }
    if x <= 0.0 {
        return (0.0, 1.0);
    }
    if y <= 0.0 {
        return (1.0, 0.0);
    }
    // ln x = ln(1 − y) through ln_1p when x is near 1 (y then carries the digits)
    let ln_x = if x > 0.5 { (-y).ln_1p() } else { x.ln() };
    let ln_y = if y > 0.5 { (-x).ln_1p() } else { y.ln() };
    let ln_front = a * ln_x + b * ln_y - ln_beta(a, b);
    let front = ln_front.exp();
    if x < (a + 1.0) / (a + b + 2.0) {
        let i = front * beta_continued_fraction(a, b, x) / a;
        (i, 1.0 - i)
    } else {
        let j = front * beta_continued_fraction(b, a, y) / b;
        (1.0 - j, j)
    }
}

/// The regularised incomplete beta function `I_x(a, b)`, `a, b > 0`, `x ∈ [0, 1]`.
pub fn beta_inc(a: f64, b: f64, x: f64) -> f64 {
    beta_inc_pair(a, b, x, 1.0 - x).0
}

/// The continued fraction of `I_x(a, b)` (Numerical Recipes `betacf`, modified Lentz).
fn beta_continued_fraction(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    const EPS: f64 = 1e-16;
    let fix = |v: f64| if v.abs() < TINY { TINY } else { v };
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 / fix(1.0 - qab * x / qap);
    let mut h = d;
    // O(√max(a, b)) iterations are needed (Numerical Recipes §6.4)
    for m in 1..100_000 {
        let m = m as f64;
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 / fix(1.0 + aa * d);
        c = fix(1.0 + aa / c);
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 / fix(1.0 + aa * d);
        c = fix(1.0 + aa / c);
        let delta = d * c;
        h *= delta;
        if (delta - 1.0).abs() < EPS {
            break;
        }
    }
    h
}

/// The upper tail `P(T > t)` of Student's t with `nu > 0` degrees of freedom.
pub fn student_t_sf(t: f64, nu: f64) -> f64 {
    if t.is_nan() || nu.is_nan() || nu <= 0.0 {
        return f64::NAN;
    }
    let t2 = t * t;
    // P(|T| > |t|) = I_{ν/(ν+t²)}(ν/2, ½)
    let two_sided = if t2.is_infinite() {
        0.0
    } else {
        let s = nu + t2;
        beta_inc_pair(0.5 * nu, 0.5, nu / s, t2 / s).0
    };
    if t >= 0.0 {
        0.5 * two_sided
    } else {
        1.0 - 0.5 * two_sided
    }
}

/// The CDF `P(T ≤ t)` of Student's t with `nu > 0` degrees of freedom.
pub fn student_t_cdf(t: f64, nu: f64) -> f64 {
    student_t_sf(-t, nu)
}

/// The quantile `t_{p,ν}` of Student's t: `P(T ≤ t_{p,ν}) = p`, `p ∈ (0, 1)`, `nu > 0`
/// (`±∞` at `p = 0, 1`; NaN outside). Bisection to the last representable bit.
pub fn student_t_quantile(p: f64, nu: f64) -> f64 {
    if p.is_nan() || nu.is_nan() || nu <= 0.0 || !(0.0..=1.0).contains(&p) {
        return f64::NAN;
    }
    if p == 0.5 {
        return 0.0;
    }
    if p == 0.0 || p == 1.0 {
        return if p == 1.0 {
            f64::INFINITY
        } else {
            f64::NEG_INFINITY
        };
    }
    // solve P(T > t) = tail for t > 0
    let tail = if p > 0.5 { 1.0 - p } else { p };
    let mut lo = 0.0_f64;
    let mut hi = 1.0_f64;
    while student_t_sf(hi, nu) > tail {
        lo = hi;
        hi *= 2.0;
        if hi.is_infinite() {
            return if p > 0.5 { hi } else { -hi };
        }
    }
    for _ in 0..2000 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if student_t_sf(mid, nu) > tail {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let t = 0.5 * (lo + hi);
    if p > 0.5 {
        t
    } else {
        -t
    }
}

#[cfg(test)]
// reference values are written as their source printed them (beyond f64's 17 digits)
#[allow(clippy::excessive_precision)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    // reference values: mpmath 1.3 at 40 significant digits (erfc, ncdf, loggamma, and
    // betainc with findroot for the t quantiles)

    #[test]
    fn erfc_against_reference() {
        let cases = [
            (0.0, 1.0),
            (0.1, 0.887_537_083_981_715_107_8),
            (0.3, 0.671_373_240_540_872_572_361_1),
            (0.7499, 0.288_908_664_275_414_181_823_3),
            (0.75, 0.288_844_366_346_484_868_401_1),
            (1.5, 0.033_894_853_524_689_272_933_02),
            (0.5, 0.479_500_122_186_953_462_32),
            (1.0, 0.157_299_207_050_285_130_66),
            (2.0, 0.004_677_734_981_047_265_837_9),
            (2.4999, 0.000_407_169_900_333_450_921_2),
            (2.5, 0.000_406_952_017_444_958_939_56),
            (3.0, 2.209_049_699_858_544_137_3e-5),
            (5.0, 1.537_459_794_428_034_850_2e-12),
            (10.0, 2.088_487_583_762_544_757e-45),
            (26.0, 5.663_192_408_856_142_846_5e-296),
        ];
        for (x, want) in cases {
            let got = erfc(x);
            // ≤ 1.4e-15 observed
            assert!(rel(got, want) < 4e-15, "erfc({x}) = {got:e}, want {want:e}");
            assert!((erfc(-x) - (2.0 - want)).abs() < 4e-16, "erfc(-{x})");
        }
        assert_eq!(erfc(30.0), 0.0);
        assert_eq!(erfc(f64::INFINITY), 0.0);
        assert_eq!(erfc(f64::NEG_INFINITY), 2.0);
        assert!(erfc(f64::NAN).is_nan());
    }

    #[test]
    fn normal_cdf_against_reference() {
        let cases = [
            (0.0, 0.5),
            (1.0, 0.841_344_746_068_542_948_59),
            (-1.0, 0.158_655_253_931_457_051_41),
            (-1.96, 0.024_997_895_148_220_434_137),
            (-3.0, 0.001_349_898_031_630_094_526_7),
            (-5.0, 2.866_515_718_791_939_116_7e-7),
            (-10.0, 7.619_853_024_160_526_066e-24),
            (-20.0, 2.753_624_118_606_233_695_1e-89),
        ];
        for (z, want) in cases {
            let got = normal_cdf(z);
            // the argument −z/√2 is rounded: relative error up to ~z²·ε in the far tail
            // (2.9e-14 observed at z = −20, ≤ 7e-16 for |z| ≤ 3)
            let tol = 4e-15 * z.abs().max(1.0).powi(2);
            assert!(rel(got, want) < tol, "Φ({z}) = {got:e}, want {want:e}");
        }
    }

    #[test]
    fn ln_gamma_against_reference() {
        let cases = [
            (0.5, 0.572_364_942_924_700_087_071_7),
            (1.5, -0.120_782_237_635_245_222_345_5),
            (3.0, core::f64::consts::LN_2),
            (10.0, 12.801_827_480_081_469_611_21),
            (100.0, 359.134_205_369_575_398_776),
            (1000.5, 5_908.674_175_848_677_488_684),
        ];
        for (x, want) in cases {
            let got = ln_gamma(x);
            assert!(
                (got - want).abs() < 1e-13 * want.abs().max(1.0),
                "lnΓ({x}) = {got}"
            );
        }
        assert!(ln_gamma(1.0).abs() < 1e-15);
        assert!(ln_gamma(2.0).abs() < 1e-15);
        // reflection branch: Γ(0.25) = 3.625609908221908…
        assert!((ln_gamma(0.25) - 3.625_609_908_221_908_f64.ln()).abs() < 1e-14);
    }

    #[test]
    fn ln_beta_and_beta_inc_against_reference() {
        let cases = [
            (150.0, 150.0, -209.183_126_359_756_931_271_5),
            (5000.0, 0.5, -3.686_206_652_783_460_292_922),
            (12.0, 30.0, -25.274_864_968_419_808_383_56),
            (0.5, 0.5, 1.144_729_885_849_400_174_143),
            (3.0, 4.0, -4.094_344_562_222_100_684_83),
            (0.5, 10.5, -0.591_422_410_747_051_574_992_8),
            (2.5, 1e6, -34.254_095_399_436_516_101_81),
        ];
        for (a, b, want) in cases {
            let got = ln_beta(a, b);
            assert!(
                (got - want).abs() < 4e-15 * want.abs().max(1.0),
                "lnB({a}, {b}) = {got}"
            );
            assert_eq!(got, ln_beta(b, a));
        }
        let cases = [
            (5000.0, 0.5, 0.999, 0.001_561_579_160_289_283_278_788),
            (2.5, 7.5, 0.2, 0.401_238_698_247_191_634_107_2),
            (150.0, 150.0, 0.45, 0.041_374_001_627_040_350_908_72),
            (0.5, 0.5, 0.01, 0.063_768_560_858_519_848_582_79),
        ];
        for (a, b, x, want) in cases {
            let got = beta_inc(a, b, x);
            // 2.2e-13 observed at (5000, ½, 0.999), next to the switch x = (a+1)/(a+b+2):
            // the continued fraction's own conditioning there
            assert!(rel(got, want) < 1e-12, "I_{x}({a}, {b}) = {got}");
        }
    }

    #[test]
    fn beta_inc_closed_forms() {
        // I_x(1, 1) = x; I_x(a, 1) = x^a; I_x(1, b) = 1 − (1 − x)^b; I_½(a, a) = ½
        for &x in &[0.01, 0.3, 0.5, 0.9, 0.999] {
            assert!((beta_inc(1.0, 1.0, x) - x).abs() < 1e-15);
            assert!(rel(beta_inc(3.5, 1.0, x), f64::powf(x, 3.5)) < 1e-13);
            let want = 1.0 - f64::powf(1.0 - x, 2.5);
            assert!(rel(beta_inc(1.0, 2.5, x), want) < 1e-13);
        }
        for &a in &[0.5, 2.0, 7.3, 150.0] {
            assert!((beta_inc(a, a, 0.5) - 0.5).abs() < 1e-13, "a = {a}");
        }
        assert_eq!(beta_inc(2.0, 3.0, 0.0), 0.0);
        assert_eq!(beta_inc(2.0, 3.0, 1.0), 1.0);
    }

    #[test]
    fn student_t_quantiles_against_reference() {
        // (ν, p, t_{p,ν})
        let cases = [
            (1.0, 0.975, 12.706_204_736_174_704_646),
            (1.0, 0.995, 63.656_741_162_871_580_995),
            (2.0, 0.975, 4.302_652_729_749_463_852_3),
            (3.0, 0.95, 2.353_363_434_801_823_877_7),
            (5.0, 0.975, 2.570_581_835_636_315_514_7),
            (10.0, 0.995, 3.169_272_672_616_951_234_6),
            (29.0, 0.975, 2.045_229_642_132_704_298_2),
            (39.0, 0.975, 2.022_690_920_036_761_135_6),
            (100.0, 0.95, 1.660_234_326_085_339_555_5),
            (999.0, 0.975, 1.962_341_461_133_449_978_7),
            (10_000.0, 0.975, 1.960_201_239_890_626_257_8),
        ];
        for (nu, p, want) in cases {
            let got = student_t_quantile(p, nu);
            // ≤ 1.4e-15 observed up to ν = 999, 4.3e-14 at ν = 10⁴ (the incomplete beta's
            // continued fraction for large a)
            assert!(rel(got, want) < 2e-13, "t({p}, {nu}) = {got}, want {want}");
            assert!(rel(-student_t_quantile(1.0 - p, nu), want) < 2e-13);
            assert!((student_t_cdf(got, nu) - p).abs() < 1e-13);
        }
        // ν = 1 is the Cauchy distribution: F(t) = ½ + atan(t)/π
        for &t in &[-30.0, -1.0, 0.3, 4.0] {
            let want = 0.5 + f64::atan(t) / PI;
            assert!((student_t_cdf(t, 1.0) - want).abs() < 1e-15);
        }
        assert_eq!(student_t_quantile(0.5, 4.0), 0.0);
        assert!(student_t_quantile(1.5, 4.0).is_nan());
    }
}
