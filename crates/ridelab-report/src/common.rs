//! What the reports of `reproduce` and `compare` share on top of the report builder
//! [`ridelab_report`] (documents, writers, plots): the indicator rows of their tables,
//! the names, colours and symbols of the controllers, and writing a document's files
//! atomically.

pub use crate::format::{change, pct, secs, short, sig};
pub use crate::plot::Color;
pub use crate::{plot, Block, Document, Figure, Table};
use ridelab_sim::Indicators;
pub use ridelab_study::labels::{controller_label, gains_text};

use ridelab_study::scenario::{ControllerKind, Scenario};

/// The rows of the indicator tables: key, label, unit, scale from SI to the unit shown.
pub const INDICATOR_ROWS: &[(&str, &str, &str, f64)] = &[
    ("rci", "RCI = rms(ÿs)", "m/s²", 1.0),
    ("rhi", "RHI = rms(kt·(yus − y0))", "N", 1.0),
    ("cei", "CEI = rms(ū)", "N", 1.0),
    ("ci", "CI = rms(u̇)", "N/s", 1.0),
    ("max_suspension_travel", "max |ys − yus|", "mm", 1e3),
    (
        "max_tire_force_ratio",
        "max |kt·(yus − y0)| / ((ms + mus)·g)",
        "–",
        1.0,
    ),
    ("max_abs_u", "max |ū|", "N", 1.0),
    ("max_abs_ys_ddot", "max |ÿs|", "m/s²", 1.0),
];

/// The ISO 2631-1 rows (docs/model.md §10) added where the comfort filter ran.
pub const COMFORT_ROWS: &[(&str, &str, &str, f64)] = &[
    ("aw_rms", "aw = rms(Wk-weighted ÿs)", "m/s²", 1.0),
    ("vdv", "VDV = (Ts·Σ aw⁴)^¼", "m/s^1.75", 1.0),
    ("mtvv", "MTVV (1 s running rms of aw)", "m/s²", 1.0),
];

/// Significant digits of the reports' tables.
pub const DIGITS: usize = 4;

/// An indicator by its `indicators.json` key.
///
/// # Panics
/// On a key that is not an indicator (a programming error).
pub fn indicator(i: &Indicators, key: &str) -> f64 {
    i.named()
        .iter()
        .find(|(k, _)| *k == key)
        .map(|(_, v)| *v)
        .unwrap_or_else(|| panic!("no indicator {key}"))
}

/// An axis tick label: up to four significant digits, plain between 10⁻³ and 10⁴
/// (`0.0125`, `30`, `4000`), else the shortest exponent form (`1e5`, `2.5e-5`) — never
/// `1.0e2` on a log axis's decade.
pub fn axis_tick(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || a < 1e-12 {
        return "0".into();
    }
    if (1e-3..1e4).contains(&a) {
        let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.decimals$}");
        return if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
    }
    let s = format!("{v:.3e}");
    let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
    let m = if m.contains('.') {
        m.trim_end_matches('0').trim_end_matches('.')
    } else {
        m
    };
    format!("{m}e{e}")
}

/// A value as the reports' tables show it ([`DIGITS`] significant digits).
pub fn cell(x: f64) -> String {
    sig(x, DIGITS)
}

/// Colours of the controllers' families, in the order of [`ControllerKind::ALL`]: the
/// paper's or default gains, then the tuned ones in a lighter shade; kinds beyond the palette
/// reuse it from the start.
const FAMILIES: [(Color, Color); 5] = [
    (Color(120, 120, 120), Color(120, 120, 120)),
    (Color(214, 39, 40), Color(255, 127, 14)),
    (Color(31, 119, 180), Color(44, 160, 44)),
    (Color(148, 103, 189), Color(197, 148, 229)),
    (Color(140, 86, 75), Color(227, 119, 194)),
];

/// Colours of `compare`'s `[compare.cases]`, in the order of their names, as
/// [`FAMILIES`]; cases beyond the palette reuse it from the start.
const CASE_FAMILIES: [(Color, Color); 3] = [
    (Color(23, 190, 207), Color(158, 218, 229)),
    (Color(188, 189, 34), Color(219, 219, 141)),
    (Color(0, 0, 0), Color(127, 127, 127)),
];

/// The colour of the `i`-th `[compare.cases]` case (a tuned one lighter).
pub fn case_color(i: usize, tuned: bool) -> Color {
    let (plain, light) = CASE_FAMILIES[i % CASE_FAMILIES.len()];
    if tuned {
        light
    } else {
        plain
    }
}

/// The colour of a controller (a tuned one in a lighter shade of its family).
pub fn controller_color(kind: ControllerKind, tuned: bool) -> Color {
    let index = ControllerKind::ALL
        .iter()
        .position(|&k| k == kind)
        .unwrap_or(0);
    let (plain, light) = FAMILIES[index % FAMILIES.len()];
    if tuned {
        light
    } else {
        plain
    }
}

/// Road, references, text.
pub const INK: Color = Color::INK;
/// The disturbance.
pub const PURPLE: Color = Color(148, 103, 189);

/// The symbols and units of a controller's gains for tables and axes, in one notation
/// (Unicode superscripts; `k1`'s unit `m^½/s^1.5` written `√(m/s³)`); the LQR weights
/// have none (only their ratios matter, docs/model.md §12).
pub fn gain_unit(name: &str) -> &'static str {
    match name {
        "k" => "m/s²",
        "k1" => "√(m/s³)",
        "k2" => "m/s³",
        "alpha" => "1/s",
        "boundary_layer" => "m/s",
        "c_sky" | "c_ground" => "N·s/m",
        _ => "",
    }
}

/// The loop of `[actuator]` and `[sensors]` in words (docs/model.md §8–§9), e.g. "a
/// first-order actuator with `τ = 0.005 s` and a force limit of ±39 N".
pub fn loop_text(s: &Scenario) -> String {
    use ridelab_study::scenario::{ActuatorKind, VelocitySource};
    let a = s.actuator();
    let mut parts = Vec::new();
    match a.kind {
        ActuatorKind::FirstOrder { time_constant } => parts.push(format!(
            "a first-order actuator with `τ = {time_constant} s`"
        )),
        ActuatorKind::Ideal => parts.push("an ideal actuator".into()),
        ActuatorKind::SemiActive {
            damping_min,
            damping_max,
        } => parts.push(format!(
            "a semi-active damper set between {damping_min} and {damping_max} N·s/m"
        )),
    }
    if a.force_limit.is_finite() {
        parts.push(format!("a force limit of ±{} N", a.force_limit));
    }
    if a.rate_limit.is_finite() {
        parts.push(format!("a rate limit of {} N/s", a.rate_limit));
    }
    if a.delay_samples > 0 {
        parts.push(format!("a {}-sample delay", a.delay_samples));
    }
    let se = s.sensors();
    let q = se.quantization;
    if q[0] > 0.0 && q[0] == q[2] {
        parts.push(format!(
            "both positions measured by encoders quantised to {} mm",
            q[0] * 1e3
        ));
    } else if q[0] > 0.0 || q[2] > 0.0 {
        parts.push(format!(
            "positions quantised to {} mm (body) and {} mm (wheel)",
            q[0] * 1e3,
            q[2] * 1e3
        ));
    }
    if se.velocity == VelocitySource::Difference {
        parts.push(format!(
            "velocities from backward differences of the measured positions, so in steps of `q/Ts = {} m/s`",
            sig(q[0] / s.sample_time(), 3)
        ));
    }
    if se.noise.iter().any(|n| *n > 0.0) {
        parts.push("additive sensor noise".into());
    }
    if let Some(car) = s.car_sensors() {
        let signals: Vec<String> = car
            .signals
            .iter()
            .map(|g| format!("`{}`", g.name()))
            .collect();
        parts.push(format!(
            "the controller on a Kalman filter's estimate of the state from {} (docs/model.md §16)",
            crate::format::and_list(&signals)
        ));
    }
    if parts.len() == 1 && a.kind == ActuatorKind::Ideal && s.car_sensors().is_none() {
        "an ideal actuator and the exact state (the paper's loop)".into()
    } else {
        crate::format::and_list(&parts)
    }
}

/// The warnings of the cases (docs: [`ridelab_study::warnings`]) as sentences, one per distinct
/// warning, naming the cases it concerns ("every case" when it concerns all), with what
/// to check; empty when there is none.
pub fn warning_items(cases: &[(String, Vec<ridelab_study::warnings::Warning>)]) -> Vec<String> {
    let mut seen: Vec<(&ridelab_study::warnings::Warning, Vec<&str>)> = Vec::new();
    for (label, ws) in cases {
        for w in ws {
            match seen
                .iter_mut()
                .find(|(x, _)| x.code == w.code && x.message == w.message)
            {
                Some((_, labels)) => labels.push(label),
                None => seen.push((w, vec![label])),
            }
        }
    }
    seen.into_iter()
        .map(|(w, labels)| {
            let who = if labels.len() == cases.len() && cases.len() > 1 {
                "every case".to_string()
            } else {
                crate::format::and_list(&labels)
            };
            format!(
                "**{who}** (`{}`): {} Check: {}",
                w.code,
                end(&w.message),
                end(&w.check)
            )
        })
        .collect()
}

/// A sentence with its final full stop.
fn end(s: &str) -> String {
    let t = s.trim_end();
    if t.ends_with('.') {
        t.to_string()
    } else {
        format!("{t}.")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_ticks_are_short() {
        assert_eq!(axis_tick(30.0), "30");
        assert_eq!(axis_tick(-2.5), "-2.5");
        assert_eq!(axis_tick(0.0125), "0.0125");
        assert_eq!(axis_tick(4000.0), "4000");
        assert_eq!(axis_tick(100.0), "100");
        assert_eq!(axis_tick(1e-5), "1e-5");
        assert_eq!(axis_tick(2.5e-5), "2.5e-5");
        assert_eq!(axis_tick(1e5), "1e5");
        assert_eq!(axis_tick(1.25e6), "1.25e6");
        assert_eq!(axis_tick(0.0), "0");
    }
}
