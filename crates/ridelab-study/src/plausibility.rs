//! Plausibility of a car's numbers: warnings for a vehicle that ridelab can simulate but
//! that is unlikely to be what the user meant — a value in the wrong unit (a stiffness in
//! N/mm typed as N/m, a mass in grams), or modes in the wrong order. Part of
//! [`crate::warnings::scenario`]; what cannot be a car at all (a mass ≤ 0, a tire
//! stiffness ≤ 0) is refused when the scenario is read.
//!
//! Each check looks at one *corner*: a body mass `m_s` on a spring `k_s`, an unsprung
//! mass `m_u` on a tire `k_t` — the quarter car of docs/model.md §1, or one axle of the
//! half car of §14 with its corner mass (`m_s·b/(a+b)` front, `m_s·a/(a+b)` rear). Its
//! undamped modes solve `det(K − ω²M) = 0` with `M = diag(m_s, m_u)` and
//! `K = [[k_s, −k_s], [−k_s, k_s + k_t]]` ([`modes`]):
//!
//! ```text
//! m_s·m_u·ω⁴ − (k_s·m_u + (k_s + k_t)·m_s)·ω² + k_s·k_t = 0
//! ```
//!
//! For a car the lower is the body mode (1–1.5 Hz; 2.58 Hz for the paper's rig), the upper
//! the wheel hop (10–15 Hz; 9.42 Hz for the rig). Which is which is read from the usual
//! uncoupled estimates (Gillespie, *Fundamentals of Vehicle Dynamics*, 1992, §5): the
//! body on its ride rate `k_s·k_t/(k_s + k_t)`, `f_body = √(k_s·k_t/((k_s + k_t)·m_s))/2π`,
//! and the wheel between spring and tire, `f_hop = √((k_s + k_t)/m_u)/2π` (rig: 2.62 and
//! 9.28 Hz).
//!
//! | code | fires when | why |
//! |---|---|---|
//! | `tire_softer_than_spring` | `k_t < k_s` | a tire is 5–15 times stiffer than the suspension spring (the rig's 2.8 times): a tire stiffness in N/mm typed as N/m is 1000 times too small |
//! | `wheel_heavier_than_body` | `m_u ≥ m_s` | a wheel weighs about a tenth of its corner of the body (the rig's 0.41): a mass in grams is 1000 times too large |
//! | `modes_out_of_order` | `f_hop < f_body` | the wheel hop below the body mode: the masses or the stiffnesses are swapped or in the wrong unit |
//! | `body_mode_out_of_range` | the lower mode outside [`BODY_MODE_HZ`] (0.3–10 Hz), unless one of the above fired | cars have 1–1.5 Hz, stiff sports cars and trucks up to 3 Hz, the rig 2.58 Hz; a mass or stiffness off by 1000 moves the mode by a factor √1000 ≈ 32, out of the band |

use crate::scenario::Scenario;
use crate::warnings::Warning;

/// The band of body-mode frequencies (Hz) without a warning.
pub const BODY_MODE_HZ: (f64, f64) = (0.3, 10.0);

/// One corner of a car, with the names its values have in the scenario file.
#[derive(Clone, Copy, Debug)]
pub struct Corner {
    /// Body mass carried by the corner `m_s` (kg).
    pub sprung_mass: f64,
    /// Unsprung mass `m_u` (kg).
    pub unsprung_mass: f64,
    /// Suspension spring `k_s` (N/m).
    pub suspension_stiffness: f64,
    /// Tire stiffness `k_t` (N/m).
    pub tire_stiffness: f64,
    /// How the file names each of them, in the order above, and the table.
    pub names: [&'static str; 4],
    /// `[vehicle]` or `[controller.nominal]`.
    pub table: &'static str,
}

/// The undamped natural frequencies of a corner (Hz), lower first; `None` without a
/// suspension spring (`k_s = 0`: the body is not held, no body mode).
pub fn modes(c: &Corner) -> Option<[f64; 2]> {
    let (ms, mu, ks, kt) = (
        c.sprung_mass,
        c.unsprung_mass,
        c.suspension_stiffness,
        c.tire_stiffness,
    );
    if !(ks > 0.0 && kt > 0.0 && ms > 0.0 && mu > 0.0) {
        return None;
    }
    let (a, b, cc) = (ms * mu, ks * mu + (ks + kt) * ms, ks * kt);
    // b² − 4ac = (k_s·m_u − (k_s + k_t)·m_s)² + 4·k_s²·m_s·m_u > 0: two real roots; the
    // smaller from c/(a·ω_2²) to avoid cancellation
    let root = (b * b - 4.0 * a * cc).max(0.0).sqrt();
    let w2_high = (b + root) / (2.0 * a);
    let w2_low = cc / (a * w2_high);
    let hz = |w2: f64| w2.sqrt() / (2.0 * std::f64::consts::PI);
    Some([hz(w2_low), hz(w2_high)])
}

/// The uncoupled estimates `(f_body, f_hop)` (Hz) of the module docs.
pub fn uncoupled(c: &Corner) -> (f64, f64) {
    let (ms, mu, ks, kt) = (
        c.sprung_mass,
        c.unsprung_mass,
        c.suspension_stiffness,
        c.tire_stiffness,
    );
    let two_pi = 2.0 * std::f64::consts::PI;
    (
        (ks * kt / ((ks + kt) * ms)).sqrt() / two_pi,
        ((ks + kt) / mu).sqrt() / two_pi,
    )
}

/// The warnings about one corner; `file` and `which` ("", "the front corner: ") say where.
pub fn corner(file: &str, which: &str, c: &Corner) -> Vec<Warning> {
    let mut w: Vec<Warning> = Vec::new();
    let [ms_name, mu_name, ks_name, kt_name] = c.names;
    let table = c.table;
    if c.tire_stiffness < c.suspension_stiffness {
        w.push(Warning::new(
            "tire_softer_than_spring",
            format!(
                "{file}: [{table}] {which}{kt_name} = {} N/m is below {ks_name} = {} N/m: a tire is 5 to 15 times stiffer than the suspension spring",
                c.tire_stiffness, c.suspension_stiffness
            ),
            format!("the unit of {kt_name}: N/m (a stiffness in N/mm must be multiplied by 1000)"),
        ));
    }
    if c.unsprung_mass >= c.sprung_mass {
        w.push(Warning::new(
            "wheel_heavier_than_body",
            format!(
                "{file}: [{table}] {which}{mu_name} = {} kg is at least the body mass it carries ({ms_name}: {} kg): a wheel weighs about a tenth of its corner of the body",
                c.unsprung_mass, c.sprung_mass
            ),
            format!("the unit of {mu_name} and {ms_name}: kg (a mass in grams must be divided by 1000)"),
        ));
    }
    let (f_body, f_hop) = uncoupled(c);
    if f_hop < f_body {
        w.push(Warning::new(
            "modes_out_of_order",
            format!(
                "{file}: [{table}] {which}the wheel hops at {f_hop:.3} Hz (√((k_s + k_t)/m_u)/2π), below the body's {f_body:.3} Hz (on its ride rate k_s·k_t/(k_s + k_t)): in a car the wheel hop is about ten times the body mode"
            ),
            format!("{ms_name}, {mu_name}, {ks_name} and {kt_name} and their units (kg, N/m)"),
        ));
    }
    if let Some([f_low, _]) = modes(c) {
        // after a warning above, the mode is off for the reason it names
        if w.is_empty() && !(BODY_MODE_HZ.0..=BODY_MODE_HZ.1).contains(&f_low) {
            w.push(Warning::new(
                "body_mode_out_of_range",
                format!(
                    "{file}: [{table}] {which}the body mode is at {f_low:.4} Hz, outside {} to {} Hz (cars have 1 to 1.5 Hz, the paper's rig 2.58 Hz)",
                    BODY_MODE_HZ.0, BODY_MODE_HZ.1
                ),
                format!("the units of {ms_name} and {mu_name} (kg, not g) and of {ks_name} and {kt_name} (N/m, not N/mm)"),
            ));
        }
    }
    w
}

/// The corners of a scenario's plant and, if it differs, of the controller's model.
pub fn corners(s: &Scenario) -> Vec<(&'static str, Corner)> {
    let mut out = Vec::new();
    match s.half_car() {
        None => {
            let quarter = |p: &ridelab_model::QuarterCarParams, table| Corner {
                sprung_mass: p.sprung_mass,
                unsprung_mass: p.unsprung_mass,
                suspension_stiffness: p.suspension_stiffness,
                tire_stiffness: p.tire_stiffness,
                names: [
                    "sprung_mass",
                    "unsprung_mass",
                    "suspension_stiffness",
                    "tire_stiffness",
                ],
                table,
            };
            out.push(("", quarter(s.vehicle(), "vehicle")));
            let n = s.nominal_vehicle();
            if n != *s.vehicle() {
                out.push(("", quarter(&n, "controller.nominal")));
            }
        }
        Some(h) => {
            let half = |p: &ridelab_model::HalfCarParams, table| {
                let l = p.front_distance + p.rear_distance;
                [
                    (
                        "the front corner: ",
                        Corner {
                            sprung_mass: p.sprung_mass * p.rear_distance / l,
                            unsprung_mass: p.front_unsprung_mass,
                            suspension_stiffness: p.front_suspension_stiffness,
                            tire_stiffness: p.front_tire_stiffness,
                            names: [
                                "sprung_mass (its front share, ms·b/(a+b))",
                                "front_unsprung_mass",
                                "front_suspension_stiffness",
                                "front_tire_stiffness",
                            ],
                            table,
                        },
                    ),
                    (
                        "the rear corner: ",
                        Corner {
                            sprung_mass: p.sprung_mass * p.front_distance / l,
                            unsprung_mass: p.rear_unsprung_mass,
                            suspension_stiffness: p.rear_suspension_stiffness,
                            tire_stiffness: p.rear_tire_stiffness,
                            names: [
                                "sprung_mass (its rear share, ms·a/(a+b))",
                                "rear_unsprung_mass",
                                "rear_suspension_stiffness",
                                "rear_tire_stiffness",
                            ],
                            table,
                        },
                    ),
                ]
            };
            out.extend(half(&h.car, "vehicle"));
            if h.nominal != h.car {
                out.extend(half(&h.nominal, "controller.nominal"));
            }
        }
    }
    out
}

/// The plausibility warnings of `s` (see the module docs).
pub fn warnings(s: &Scenario) -> Vec<Warning> {
    let file = s.file_name();
    corners(s)
        .iter()
        .flat_map(|(which, c)| corner(&file, which, c))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn car(ms: f64, mu: f64, ks: f64, kt: f64) -> Corner {
        Corner {
            sprung_mass: ms,
            unsprung_mass: mu,
            suspension_stiffness: ks,
            tire_stiffness: kt,
            names: ["ms", "mu", "ks", "kt"],
            table: "vehicle",
        }
    }

    fn codes(s: &Scenario) -> Vec<&'static str> {
        warnings(s).iter().map(|w| w.code).collect()
    }

    fn scenario(toml: &str) -> Scenario {
        Scenario::parse(toml, "t.toml", None).expect("a valid scenario")
    }

    #[test]
    fn modes_are_the_eigenpairs_of_the_two_mass_system() {
        // truth: the symmetric eigenproblem M^-1/2 K M^-1/2 (nalgebra), and the second row
        // of (K − ω²M)·[1, r] = 0, which the closed form does not use
        for (ms, mu, ks, kt) in [
            (2.45, 1.0, 900.0, 2500.0),
            (350.0, 40.0, 20_000.0, 200_000.0),
            (350.0, 40.0, 20_000.0, 180.0),
            (40.0, 350.0, 200_000.0, 20_000.0),
        ] {
            let f = modes(&car(ms, mu, ks, kt)).unwrap();
            let (s, u) = (ms.sqrt(), mu.sqrt());
            let a = nalgebra::Matrix2::new(ks / ms, -ks / (s * u), -ks / (s * u), (ks + kt) / mu);
            let mut w2: Vec<f64> = a.symmetric_eigen().eigenvalues.iter().copied().collect();
            w2.sort_by(f64::total_cmp);
            let two_pi = 2.0 * std::f64::consts::PI;
            for (f, w2) in f.iter().zip(&w2) {
                let w = f * two_pi;
                // rounding of a 2×2 eigenproblem: ~1e-15 relative, 1e-12 allowed
                assert!((w * w - w2).abs() <= 1e-12 * w2, "{w2} vs {}", w * w);
            }
        }
        // the paper's rig: body 2.58 Hz, wheel hop 9.42 Hz (the 9.4 Hz of
        // warnings::fastest_frequency, which has the dampers); the uncoupled estimates
        // within 2 % of them (2.62 and 9.28 Hz)
        let rig = car(2.45, 1.0, 900.0, 2500.0);
        let [f1, f2] = modes(&rig).unwrap();
        assert!(
            (f1 - 2.58).abs() < 0.005 && (f2 - 9.42).abs() < 0.005,
            "{f1} {f2}"
        );
        let (body, hop) = uncoupled(&rig);
        assert!(
            (body / f1 - 1.0).abs() < 0.02 && (hop / f2 - 1.0).abs() < 0.02,
            "{body} {hop}"
        );
        assert!(modes(&car(2.45, 1.0, 0.0, 2500.0)).is_none());
    }

    #[test]
    fn the_shipped_scenarios_are_plausible() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
        let mut seen = 0;
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "toml") {
                let s = Scenario::load_with(Some(&p), &[]).unwrap();
                assert_eq!(codes(&s), Vec::<&str>::new(), "{}", p.display());
                seen += 1;
            }
        }
        assert!(seen >= 10, "{seen} scenarios");
        assert!(codes(&Scenario::paper()).is_empty());
    }

    #[test]
    fn unit_slips_are_named() {
        let realistic = "[vehicle]\nsprung_mass = 350.0\nunsprung_mass = 40.0\n\
                         suspension_stiffness = 20000.0\nsuspension_damping = 1500.0\n\
                         tire_stiffness = 200000.0\n[simulation]\nsample_time = 0.0005\n";
        assert!(codes(&scenario(realistic)).is_empty());
        // the tire in N/mm
        let s = scenario(&realistic.replace("tire_stiffness = 200000.0", "tire_stiffness = 180.0"));
        assert_eq!(codes(&s), ["tire_softer_than_spring"]);
        let w = &warnings(&s)[0];
        assert!(
            w.message.contains(
                "[vehicle] tire_stiffness = 180 N/m is below suspension_stiffness = 20000 N/m"
            ),
            "{}",
            w.message
        );
        assert!(w.check.contains("N/mm"));
        // every mass in grams
        let s = scenario(
            &realistic
                .replace("sprung_mass = 350.0", "sprung_mass = 350000.0")
                .replace("unsprung_mass = 40.0", "unsprung_mass = 40000.0"),
        );
        assert_eq!(codes(&s), ["body_mode_out_of_range"]);
        assert!(warnings(&s)[0]
            .message
            .contains("the body mode is at 0.0363 Hz"));
        // only the wheel in grams: heavier than the body, the wheel-hop mode below
        let s = scenario(&realistic.replace("unsprung_mass = 40.0", "unsprung_mass = 40000.0"));
        assert_eq!(codes(&s), ["wheel_heavier_than_body", "modes_out_of_order"]);
        // the controller's model is checked too, under its own table
        let s = scenario(&format!(
            "{realistic}[controller]\nkind = \"smc\"\n[controller.nominal]\ntire_stiffness = 200.0\n"
        ));
        let w = warnings(&s);
        assert_eq!(w.len(), 1);
        assert!(w[0]
            .message
            .contains("[controller.nominal] tire_stiffness = 200 N/m"));
    }

    #[test]
    fn the_half_car_is_checked_corner_by_corner() {
        let base = std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/half-car.toml"),
        )
        .unwrap();
        assert!(codes(&scenario(&base)).is_empty());
        let s = scenario(&base.replace(
            "rear_tire_stiffness = 200000.0",
            "rear_tire_stiffness = 200.0",
        ));
        let w = warnings(&s);
        assert_eq!(w.len(), 1, "{w:?}");
        assert_eq!(w[0].code, "tire_softer_than_spring");
        assert!(
            w[0].message.contains("[vehicle] the rear corner: rear_tire_stiffness = 200 N/m is below rear_suspension_stiffness"),
            "{}",
            w[0].message
        );
        let s = scenario(&base.replace(
            "front_unsprung_mass = 40.0",
            "front_unsprung_mass = 40000.0",
        ));
        assert_eq!(codes(&s), ["wheel_heavier_than_body", "modes_out_of_order"]);
        assert!(warnings(&s)[0]
            .message
            .contains("the front corner: front_unsprung_mass"));
    }

    #[test]
    fn what_cannot_be_a_car_is_refused() {
        let e = Scenario::parse("[vehicle]\ntire_stiffness = 0.0\n", "t.toml", None).unwrap_err();
        assert_eq!(
            e.0,
            "t.toml: [vehicle] tire_stiffness: expected a number > 0 (N/m), found 0"
        );
        let e = Scenario::parse(
            "[actuator]\ndelay_samples = 2001\n[simulation]\nduration = 2.0\n",
            "t.toml",
            None,
        )
        .unwrap_err();
        assert_eq!(
            e.0,
            "t.toml: [actuator] delay_samples: expected fewer samples than the run has (2001: [simulation] duration / sample_time), found 2001: no command would reach the car"
        );
        assert!(Scenario::parse(
            "[actuator]\ndelay_samples = 2000\n[simulation]\nduration = 2.0\n",
            "t.toml",
            None
        )
        .is_ok());
        let e = Scenario::parse(
            "[uncertainty.vehicle]\ntire_stiffness = { uniform = [0.0, 3000.0] }\n",
            "t.toml",
            None,
        )
        .unwrap_err();
        assert!(e.0.contains("the low end must be > 0"), "{}", e.0);
    }
}
