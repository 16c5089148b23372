//! Numbers as the reports write them: significant digits, percentages, relative changes,
//! seconds, and powers of ten.
//!
//! Text uses a true minus sign (U+2212) only in percentages and tick labels; [`sig`] and
//! [`short`] keep the ASCII hyphen, so that a table cell can be parsed back as a number.

/// `x` with `digits` significant digits: fixed notation for `1e-3 ≤ |x| < 1e6`,
/// scientific (`1.50e-5`) otherwise; trailing zeros are kept (they are significant).
/// Non-finite values as `NaN`, `inf`, `-inf`.
pub fn sig(x: f64, digits: usize) -> String {
    if !x.is_finite() {
        return non_finite(x).into();
    }
    if x == 0.0 {
        return "0".into();
    }
    let e = x.abs().log10().floor() as i32;
    // rounding may carry into the next decade (9.9996 → 10.00)
    let rounded: f64 = format!("{:.*e}", digits.saturating_sub(1), x)
        .parse()
        .unwrap_or(x);
    let e = if rounded.abs() >= 10f64.powi(e + 1) {
        e + 1
    } else {
        e
    };
    if (-3..6).contains(&e) {
        let decimals = (digits as i32 - 1 - e).max(0) as usize;
        format!("{:.*}", decimals, x)
    } else {
        format!("{:.*e}", digits.saturating_sub(1), x)
    }
}

fn non_finite(x: f64) -> &'static str {
    if x.is_nan() {
        "NaN"
    } else if x > 0.0 {
        "inf"
    } else {
        "-inf"
    }
}

/// [`sig`] without trailing zeros (`0.5500` → `0.55`), for gains and parameters.
pub fn short(x: f64, digits: usize) -> String {
    let s = sig(x, digits);
    match s.split_once('e') {
        None if s.contains('.') => s.trim_end_matches('0').trim_end_matches('.').to_string(),
        None => s,
        Some((m, e)) if m.contains('.') => {
            format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
        }
        Some(_) => s,
    }
}

/// A fraction as a percentage with 3 significant digits (at least one decimal); `+`
/// shown only when `signed`, a true minus sign always.
pub fn pct(x: f64, signed: bool) -> String {
    if !x.is_finite() {
        return "—".into();
    }
    let p = 100.0 * x;
    let a = p.abs();
    let decimals = if a >= 10.0 || a == 0.0 {
        1
    } else if a >= 1.0 {
        2
    } else {
        3
    };
    let s = format!("{:.*}", decimals, a);
    let zero = s.chars().all(|c| c == '0' || c == '.');
    let sign = match (zero, p < 0.0, signed) {
        (true, _, _) => "",
        (false, true, _) => "−",
        (false, false, true) => "+",
        (false, false, false) => "",
    };
    format!("{sign}{s} %")
}

/// A relative change `new/old − 1` as `+12.3 %` (`—` when `old` is 0 or either is not
/// finite).
pub fn change(new: f64, old: f64) -> String {
    if old == 0.0 || !old.is_finite() || !new.is_finite() {
        return "—".into();
    }
    pct(new / old - 1.0, true)
}

/// Seconds with three significant digits at most.
pub fn secs(s: f64) -> String {
    if s >= 10.0 {
        format!("{s:.1}")
    } else if s >= 0.1 {
        format!("{s:.2}")
    } else {
        format!("{s:.3}")
    }
}

/// `10ⁿ` with superscript digits.
pub fn power_of_ten(n: i32) -> String {
    format!("10{}", superscript(n))
}

/// An integer in superscript digits, with a superscript minus.
pub fn superscript(n: i32) -> String {
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if n < 0 {
        s.push('⁻');
    }
    for d in n.unsigned_abs().to_string().chars() {
        s.push(SUP[d.to_digit(10).unwrap_or(0) as usize]);
    }
    s
}

/// An ordinal list in prose: `a`, `a and b`, `a, b and c`.
pub fn and_list<S: AsRef<str>>(items: &[S]) -> String {
    match items {
        [] => String::new(),
        [a] => a.as_ref().to_string(),
        [init @ .., last] => format!(
            "{} and {}",
            init.iter()
                .map(|s| s.as_ref())
                .collect::<Vec<_>>()
                .join(", "),
            last.as_ref()
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn significant_digits() {
        assert_eq!(sig(0.55, 4), "0.5500");
        assert_eq!(sig(1958.04, 4), "1958");
        assert_eq!(sig(44.3123, 3), "44.3");
        assert_eq!(sig(9.99996, 4), "10.00");
        assert_eq!(sig(-0.0123456, 3), "-0.0123");
        assert_eq!(sig(1.5e-5, 3), "1.50e-5");
        assert_eq!(sig(2.5e7, 2), "2.5e7");
        assert_eq!(sig(0.0, 4), "0");
        assert_eq!(sig(123456.0, 3), "123456");
        assert_eq!(sig(f64::NAN, 3), "NaN");
        assert_eq!(short(0.55, 4), "0.55");
        assert_eq!(short(9.69, 4), "9.69");
        assert_eq!(short(3.937063, 4), "3.937");
        assert_eq!(short(1.5e-5, 3), "1.5e-5");
        assert_eq!(short(10.0, 4), "10");
    }

    #[test]
    fn percentages_and_changes() {
        assert_eq!(change(0.5, 1.0), "−50.0 %");
        assert_eq!(change(1.5, 1.0), "+50.0 %");
        assert_eq!(change(1.0, 0.0), "—");
        assert_eq!(pct(0.977, false), "97.7 %");
        assert_eq!(pct(0.0123, true), "+1.23 %");
        assert_eq!(pct(0.0, true), "0.0 %");
        assert_eq!(pct(-0.0557, false), "−5.57 %");
        assert_eq!(pct(f64::NAN, false), "—");
    }

    #[test]
    fn powers_and_lists() {
        assert_eq!(power_of_ten(-4), "10⁻⁴");
        assert_eq!(power_of_ten(12), "10¹²");
        assert_eq!(and_list(&["a"]), "a");
        assert_eq!(and_list(&["a", "b", "c"]), "a, b and c");
        assert_eq!(and_list::<&str>(&[]), "");
    }
}
