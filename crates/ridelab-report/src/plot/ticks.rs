//! Tick positions and labels.
//!
//! A linear axis gets the most ticks (steps 1, 2, 2.5 or 5 × 10ⁿ, at most
//! [`MAX_LABELS`]) whose labels still fit side by side (horizontal axis: 8 px between
//! neighbouring labels; vertical axis: [`VERTICAL_SPACING`] font sizes between their centres). A
//! logarithmic axis gets a major tick and a grid line at every decade, labelled `10ⁿ`
//! (every second or third decade only when the labels would collide); when the range
//! spans fewer than three decades, the multiples 2 and 5 (or else 3) are labelled too
//! where they fit, so that the axis shows more than two values; a range within one
//! decade gets linear ticks.
//! Minor grid lines: five per linear step, 2…9 × 10ⁿ on a log axis.
//!
//! The labels of one axis share one notation: plain decimals with a common number of
//! decimals (and a true minus sign), or `a×10ⁿ` when the values are below 10⁻³ or from
//! 10⁵ on; a log axis labelled at its decades only uses `10ⁿ`.

use crate::format::{power_of_ten, superscript};
use crate::metrics::text_width;

/// At most this many labels on a linear axis.
pub const MAX_LABELS: usize = 10;

/// Distance between the centres of labels on a vertical axis, in label font sizes.
pub const VERTICAL_SPACING: f64 = 2.4;

/// Ticks of one axis.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Ticks {
    /// Major tick values (grid lines), increasing.
    pub major: Vec<f64>,
    /// Their labels (`""`: a tick without a label).
    pub labels: Vec<String>,
    /// Minor grid lines.
    pub minor: Vec<f64>,
}

impl Ticks {
    /// The label of the major tick nearest to `v` (for plotters' formatter).
    pub fn label_of(&self, v: f64) -> String {
        self.major
            .iter()
            .zip(&self.labels)
            .min_by(|a, b| (a.0 - v).abs().total_cmp(&(b.0 - v).abs()))
            .map(|(_, l)| l.clone())
            .unwrap_or_default()
    }

    /// The widest label (px) at `font` px.
    pub fn widest(&self, font: f64) -> f64 {
        self.labels
            .iter()
            .map(|l| text_width(l, font, false))
            .fold(0.0, f64::max)
    }
}

/// How the labels of an axis are laid out, for the fit test.
#[derive(Clone, Copy, Debug)]
pub struct Layout {
    /// Horizontal axis (labels side by side) or vertical (stacked).
    pub horizontal: bool,
    /// Label font size (px).
    pub font: f64,
    /// `value → px` along the axis.
    pub map: fn(f64, (f64, f64), (f64, f64)) -> f64,
    /// The axis' value range.
    pub range: (f64, f64),
    /// Its pixel range.
    pub px: (f64, f64),
}

impl Layout {
    fn pos(&self, v: f64) -> f64 {
        (self.map)(v, self.range, self.px)
    }

    /// Whether labels at `values` fit (empty labels take no room).
    fn fits(&self, values: &[f64], labels: &[String]) -> bool {
        let placed: Vec<(f64, f64)> = values
            .iter()
            .zip(labels)
            .filter(|(_, l)| !l.is_empty())
            .map(|(v, l)| (self.pos(*v), text_width(l, self.font, false)))
            .collect();
        placed.windows(2).all(|w| {
            let gap = (w[1].0 - w[0].0).abs();
            if self.horizontal {
                gap >= 0.5 * (w[0].1 + w[1].1) + 8.0
            } else {
                gap >= VERTICAL_SPACING * self.font
            }
        })
    }
}

/// `value → px` on a linear axis.
pub fn map_linear(v: f64, range: (f64, f64), px: (f64, f64)) -> f64 {
    px.0 + (v - range.0) / (range.1 - range.0) * (px.1 - px.0)
}

/// `value → px` on a logarithmic axis (`range` positive).
pub fn map_log(v: f64, range: (f64, f64), px: (f64, f64)) -> f64 {
    let (a, b) = (range.0.log10(), range.1.log10());
    px.0 + (v.log10() - a) / (b - a) * (px.1 - px.0)
}

/// Ticks of a linear axis over `layout.range`.
pub fn linear(layout: &Layout) -> Ticks {
    let (lo, hi) = ordered(layout.range);
    let span = hi - lo;
    if span <= 0.0 || !span.is_finite() {
        return Ticks {
            major: vec![lo],
            labels: plain_labels(&[lo], 0),
            minor: vec![],
        };
    }
    let base = 10f64.powf((span / 40.0).log10().floor());
    let mut candidates = Vec::new();
    for e in 0..4 {
        for m in [1.0, 2.0, 2.5, 5.0] {
            candidates.push(m * base * 10f64.powi(e));
        }
    }
    let mut best: Option<(Vec<f64>, f64)> = None;
    for &step in &candidates {
        let values = multiples(lo, hi, step);
        if values.len() > MAX_LABELS {
            continue;
        }
        if values.len() < 2 && best.is_some() {
            break;
        }
        let labels = labels_for_step(&values, step);
        let ok = layout.fits(&values, &labels);
        if best.is_none() || ok {
            best = Some((values, step));
        }
        if ok {
            break;
        }
    }
    let (values, step) = best.unwrap_or((vec![lo, hi], span));
    let labels = labels_for_step(&values, step);
    let mantissa = step / 10f64.powf(step.log10().floor());
    let minor_step = step
        / if (mantissa - 2.0).abs() < 1e-9 {
            4.0
        } else {
            5.0
        };
    let minor = multiples(lo, hi, minor_step)
        .into_iter()
        .filter(|m| !values.iter().any(|v| (v - m).abs() < 1e-9 * step))
        .collect();
    Ticks {
        major: values,
        labels,
        minor,
    }
}

/// Ticks of a logarithmic axis over `layout.range` (positive).
pub fn log(layout: &Layout) -> Ticks {
    let (lo, hi) = ordered(layout.range);
    let (a, b) = (lo.log10(), hi.log10());
    let first = (a - 1e-9).ceil() as i32;
    let last = (b + 1e-9).floor() as i32;
    let decades: Vec<i32> = (first..=last).collect();
    let inside = |v: f64| v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9);
    if decades.is_empty() {
        // within one decade: linear ticks, minor lines at the integers × 10ⁿ
        let mut t = linear(layout);
        t.minor.clear();
        return t;
    }
    let mut minor = Vec::new();
    for e in (first - 1)..=last {
        for m in 2..=9 {
            let v = f64::from(m) * 10f64.powi(e);
            if inside(v) {
                minor.push(v);
            }
        }
    }
    let decade_values: Vec<f64> = decades.iter().map(|&e| 10f64.powi(e)).collect();
    // 1. with few decades, the 2 and 5 (else 3) multiples too
    if decades.len() < 3 {
        for mantissas in [&[1.0, 2.0, 5.0][..], &[1.0, 3.0][..]] {
            let mut values: Vec<f64> = Vec::new();
            for e in (first - 1)..=last {
                for m in mantissas {
                    let v = m * 10f64.powi(e);
                    if inside(v) {
                        values.push(v);
                    }
                }
            }
            let labels = mixed_labels(&values);
            if values.len() >= 3 && layout.fits(&values, &labels) {
                let minor = minor
                    .iter()
                    .copied()
                    .filter(|m| !values.iter().any(|v| (v / m - 1.0).abs() < 1e-9))
                    .collect();
                return Ticks {
                    major: values,
                    labels,
                    minor,
                };
            }
        }
    }
    // 2. every decade, labelled every `every`-th decade so that the labels fit
    for every in 1..=decades.len().max(1) {
        let labels: Vec<String> = decades
            .iter()
            .map(|&e| {
                if (e - decades[0]).rem_euclid(every as i32) == 0 {
                    power_of_ten(e)
                } else {
                    String::new()
                }
            })
            .collect();
        if layout.fits(&decade_values, &labels) || every == decades.len() {
            return Ticks {
                major: decade_values,
                labels,
                minor,
            };
        }
    }
    unreachable!("the last spacing leaves one label")
}

fn ordered(r: (f64, f64)) -> (f64, f64) {
    if r.0 <= r.1 {
        r
    } else {
        (r.1, r.0)
    }
}

/// The multiples of `step` in `[lo, hi]` (a value within 1e-9 steps of the range counts).
fn multiples(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let k0 = (lo / step - 1e-9).ceil() as i64;
    let k1 = (hi / step + 1e-9).floor() as i64;
    if k1 - k0 > 10_000 {
        return Vec::new();
    }
    (k0..=k1)
        .map(|k| {
            let v = k as f64 * step;
            // print 0.30000000000000004 as 0.3
            if v.abs() < 1e-12 * step {
                0.0
            } else {
                v
            }
        })
        .collect()
}

/// The decimals that show every multiple of `step` exactly.
fn decimals_of(step: f64) -> usize {
    (0..=12)
        .find(|&d| {
            let s = step * 10f64.powi(d);
            (s - s.round()).abs() < 1e-6 * s.max(1.0)
        })
        .unwrap_or(12) as usize
}

/// Labels of linear ticks `values` spaced `step`.
fn labels_for_step(values: &[f64], step: f64) -> Vec<String> {
    let big = values.iter().fold(0f64, |m, v| m.max(v.abs()));
    if big >= 1e5 || (step < 1e-3 && big < 1e-2) {
        let e = big.log10().floor() as i32;
        let scaled = step / 10f64.powi(e);
        let d = decimals_of(scaled);
        return values
            .iter()
            .map(|v| {
                if *v == 0.0 {
                    "0".into()
                } else {
                    format!(
                        "{}×10{}",
                        minus(&format!("{:.*}", d, v / 10f64.powi(e))),
                        superscript(e)
                    )
                }
            })
            .collect();
    }
    plain_labels(values, decimals_of(step))
}

fn plain_labels(values: &[f64], decimals: usize) -> Vec<String> {
    values
        .iter()
        .map(|v| minus(&format!("{:.*}", decimals, v)))
        .collect()
}

/// Labels of `1, 2, 5 × 10ⁿ` values: plain decimals when all lie in `[1e-3, 1e5)`, else
/// `a×10ⁿ` (`10ⁿ` for `a = 1`).
fn mixed_labels(values: &[f64]) -> Vec<String> {
    let plain = values.iter().all(|v| (1e-3..1e5).contains(v));
    values
        .iter()
        .map(|&v| {
            let e = v.log10().floor() as i32;
            if plain {
                let d = (-e).max(0) as usize;
                format!("{:.*}", d, v)
            } else {
                let m = (v / 10f64.powi(e)).round();
                if m == 1.0 {
                    power_of_ten(e)
                } else {
                    format!("{m}×{}", power_of_ten(e))
                }
            }
        })
        .collect()
}

/// A true minus sign; `-0` shown as `0`.
fn minus(s: &str) -> String {
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        return s.trim_start_matches('-').to_string();
    }
    s.replace('-', "\u{2212}")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layout(range: (f64, f64), px: f64, horizontal: bool, log: bool) -> Layout {
        Layout {
            horizontal,
            font: 12.0,
            map: if log { map_log } else { map_linear },
            range,
            px: (0.0, px),
        }
    }

    #[test]
    fn linear_ticks_are_round_and_fit() {
        let t = linear(&layout((0.0, 10.0), 600.0, true, false));
        assert_eq!(t.major, [0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
        assert!(t.labels.iter().all(|l| !l.contains('.')), "{t:?}");
        // a narrow axis gets fewer, still round
        let t = linear(&layout((0.0, 10.0), 120.0, true, false));
        assert!(t.major.len() >= 2 && t.major.len() <= 6, "{t:?}");
        // decimals shared, minus signs true
        let t = linear(&layout((-0.52, 0.52), 300.0, false, false));
        assert!(
            t.labels.contains(&"\u{2212}0.4".to_string())
                || t.labels.contains(&"\u{2212}0.50".to_string()),
            "{t:?}"
        );
        assert!(
            t.labels.contains(&"0".to_string())
                || t.labels.contains(&"0.0".to_string())
                || t.labels.contains(&"0.00".to_string()),
            "{t:?}"
        );
        // large values in a×10ⁿ
        let t = linear(&layout((0.0, 2e5), 300.0, false, false));
        assert!(t.labels.iter().any(|l| l.contains("×10⁵")), "{t:?}");
    }

    #[test]
    fn log_ticks_mark_every_decade() {
        let t = log(&layout((2e1, 3e5), 300.0, false, true));
        assert_eq!(t.major, [1e2, 1e3, 1e4, 1e5]);
        assert_eq!(t.labels, ["10²", "10³", "10⁴", "10⁵"]);
        // crowded: every decade ticked, labels thinned
        let t = log(&layout((1e-8, 1e4), 60.0, false, true));
        assert_eq!(t.major.len(), 13);
        assert!(t.labels.iter().any(|l| l.is_empty()), "{t:?}");
        assert_eq!(t.labels[0], "10⁻⁸");
        // two decades: 1, 2, 5 labelled in plain decimals
        let t = log(&layout((1.5, 80.0), 300.0, false, true));
        assert_eq!(t.labels, ["2", "5", "10", "20", "50"]);
        // within a decade: linear ticks
        let t = log(&layout((2.0, 8.0), 300.0, false, true));
        assert!(t.major.len() >= 3, "{t:?}");
    }

    #[test]
    fn labels_never_show_minus_zero() {
        assert_eq!(minus("-0.00"), "0.00");
        assert_eq!(minus("-1.5"), "\u{2212}1.5");
    }
}
