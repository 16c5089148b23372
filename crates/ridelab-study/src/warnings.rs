//! Warnings: inputs and results that ridelab accepts but that cannot be what the user
//! meant — a wheel that leaves the road, suspension travel of metres, a road in
//! millimetres, a sample time coarser than the car's dynamics, a sliding mode that the
//! sampled loop does not keep although the stability conditions say "met".
//!
//! Each [`Warning`] has a stable `code`, a sentence saying what was found (with the
//! numbers), and what to check. `simulate` and `tune` print them on standard error and
//! write them into `indicators.json` / `compromise.json` (`warnings`); `check` prints the
//! scenario-only ones ([`scenario`]). A warning never changes a result or the exit status.
//!
//! | code | fires when | threshold and why |
//! |---|---|---|
//! | `wheel_leaves_road` | `max_tire_force_ratio > 1` | by definition: the dynamic tire force exceeds the static load, so a real tire would lift; the linear tire model of docs/model.md §1 pulls the wheel down instead |
//! | `travel_of_metres` | `max_suspension_travel >` [`MAX_TRAVEL`] (0.5 m) | a car's suspension travels about 0.1–0.3 m, the paper's rig centimetres |
//! | `road_of_metres` | a road height above [`MAX_ROAD_HEIGHT`] (1 m): a csv road's largest `\|height_m\|`, a bump's or step's height, a sine's amplitude, an iso8608 road's largest sampled `\|y0\|` | a road's unevenness is centimetres (a speed bump ≈ 0.1 m); heights of metres are millimetres read as metres |
//! | `csv_road_ends_early` | a csv road's last knot before the end of the run | the road then holds its last height (docs/model.md §2): the rest of the run sees a flat road |
//! | `csv_road_starts_late` | a csv road's first knot at or after the end of the run | the run sees only the first height: a flat road |
//! | `input_after_run` | a bump or step starting at or after the end of the run | the run sees a flat road |
//! | `sample_time_vs_car` | `Ts > 1/(10·f_max)`, `f_max = max\|λ(A)\|/2π` over the plant's eigenvalues (the wheel-hop mode, 9.4 Hz for the paper's car) | fewer than [`SAMPLES_PER_PERIOD`] (10) samples per period of the fastest mode: the held command cannot act on it and the sampled indicators miss it (the usual rule for digital control is 10–30 samples per period) |
//! | `sample_time_vs_input` | a bump's length `L < 10·Ts`; a sine road's or the disturbance's period `< 10·Ts`; an iso8608 road's highest temporal frequency `n_max·v > 1/(2·Ts)` | the same 10 samples per period for the inputs; for the random road's top harmonics the Nyquist limit (their amplitudes are small) |
//! | `disturbance_bound_below_amplitude` | `[tuning] disturbance_bound < \|amplitude\|` of a sine disturbance | the stability conditions (docs/model.md §4) are then checked for a bound the disturbance exceeds |
//! | `sliding_not_kept` | the stability conditions are met but `\|σ\|` is above [`BAND_FACTOR`]·`b` (10 times the sampled loop's quasi-sliding band `b`) on more than [`BAND_FRACTION`] (1 %) of the samples after it first stayed inside for [`REACHED_S`] (0.1 s), or never does | see [`sliding_band`]: the conditions are continuous-time and assume an exact model, no delay and an ideal actuator; the band is what an ideal sampled loop keeps |
//! | `force_saturated` | `\|u_cmd\| > force_limit` on at least [`SATURATED_FRACTION`] (50 %) of the samples | the command is then mostly `±force_limit`, a bang-bang controller: its gains are not what acts |
//! | `rate_limited` | `\|u̇\|` at `rate_limit` on at least 50 % of the samples | likewise for the rate limit |
//! | `sensor_blind` | a measured channel is 0 at every sample while its true state is not (quantisation coarser than twice the signal), or its noise's standard deviation exceeds the signal's largest magnitude | the controller then acts on quantisation or noise, not on the car |
//! | `gains_for_another_car` | a `skyhook` or `lqr` controller's largest feedback coefficient is below 5 % or above 100 times the car's own suspension ([`FEEDBACK_SCALE`]: position gains over `ks`, velocity gains over the body's critical damping `2·√(ks·ms)`; the LQR's `K` as designed) | below, the controller is the passive car in effect (the defaults on the paper's rig give 64 % for sky-hook and 82 % for LQR, and scale with the car, docs/model.md §12; the rig's gains written out on a 400 kg car with `ks` = 20 kN/m give 1.1 % and 0.14 %: `tests/car_scale.rs`); above, it dwarfs the suspension it acts beside. SMC and HOSMC gains are per unit of mass and scale with the car |
//! | `tire_softer_than_spring`, `wheel_heavier_than_body`, `modes_out_of_order`, `body_mode_out_of_range` | a corner's numbers look like a unit slip or its modes are in the wrong order | [`crate::plausibility`] |
//! | `gain_on_bound` (tune) | a tuned parameter of the compromise lies on a bound of its search interval (within 0.1 % of the interval's width) | the best value may lie outside: widen `[tuning.bounds]` |
//!
//! A half car's run ([`half_car_run`]) is checked for `wheel_leaves_road` per axle (the
//! axle's dynamic tire force against its static load `(ms·b/(a+b) + mus_f)·g`,
//! `(ms·a/(a+b) + mus_r)·g`), `travel_of_metres`, `road_of_metres` and `force_saturated`
//! (a sample counts when either axle's command exceeds the limit).
//!
//! A run that diverges is an error, not a warning; when the stability conditions were met,
//! its message says that they do not cover the sampled loop ([`diverged_note`]).

use ridelab_model::half_car::{FRONT, REAR};
use ridelab_model::{Disturbance, Road};
use ridelab_sim::{Indicators, Recorder, Sample};
use serde::Serialize;

use crate::scenario::{ControllerSpec, Scenario};

/// Largest `max_suspension_travel` (m) without a warning.
pub const MAX_TRAVEL: f64 = 0.5;
/// Largest road height (m) without a warning.
pub const MAX_ROAD_HEIGHT: f64 = 1.0;
/// Fewest samples per period of the car's fastest mode or of an input.
pub const SAMPLES_PER_PERIOD: f64 = 10.0;
/// `|σ|` above this multiple of the quasi-sliding band counts as out of the sliding mode.
pub const BAND_FACTOR: f64 = 10.0;
/// Largest fraction of samples (after first reaching the band) out of the sliding mode.
pub const BAND_FRACTION: f64 = 0.01;
/// How long (s, at least 10 samples) `|σ|` must stay inside the band to count as having
/// reached it.
pub const REACHED_S: f64 = 0.1;
/// Fraction of samples at a force or rate limit from which the warning fires.
pub const SATURATED_FRACTION: f64 = 0.5;
/// The range of a controller's largest feedback relative to the car's own suspension
/// outside which its gains look sized for another car (`gains_for_another_car`).
pub const FEEDBACK_SCALE: (f64, f64) = (0.05, 100.0);

/// One warning, as the `warnings` list of a document writes it (`code`, `message`,
/// `check`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Warning {
    /// A stable identifier of the class (the table of the module docs).
    pub code: &'static str,
    /// What was found, with its numbers and units.
    pub message: String,
    /// What to check.
    pub check: String,
}

impl Warning {
    pub(crate) fn new(code: &'static str, message: String, check: impl Into<String>) -> Self {
        Self {
            code,
            message,
            check: check.into(),
        }
    }
}

/// The fastest natural frequency of the plant, `max |λ(A)| / 2π` (Hz), over the
/// eigenvalues of the state matrix of docs/model.md §1 (for the paper's car the wheel-hop
/// mode, 9.4 Hz), or of the half car's (§14) for a half-car scenario.
pub fn fastest_frequency(scenario: &Scenario) -> f64 {
    if let Some(h) = scenario.half_car() {
        let Ok(car) = ridelab_model::HalfCar::new(h.car) else {
            return 0.0;
        };
        let a = car.linear_model().a;
        // nalgebra's Schur iteration does not converge on a zero diagonal (an undamped
        // car): take the eigenvalues of A + σI and shift them back
        let sigma = a
            .iter()
            .flatten()
            .fold(0.0f64, |m, v| m.max(v.abs()))
            .sqrt();
        let m = nalgebra::DMatrix::from_fn(8, 8, |i, j| a[i][j] + if i == j { sigma } else { 0.0 });
        return m
            .complex_eigenvalues()
            .iter()
            .map(|l| (l - sigma).norm())
            .fold(0.0, f64::max)
            / (2.0 * std::f64::consts::PI);
    }
    let a = scenario.car().linear_model().a;
    let m = nalgebra::Matrix4::from_fn(|i, j| a[i][j]);
    m.complex_eigenvalues()
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max)
        / (2.0 * std::f64::consts::PI)
}

/// Warnings about the scenario alone (before any run): its road, its sampling, its
/// disturbance bound.
pub fn scenario(s: &Scenario) -> Vec<Warning> {
    let mut w = Vec::new();
    let ts = s.sample_time();
    let duration = s.duration();
    let file = s.file_name();

    // the road
    let height = |what: &str, h: f64, w: &mut Vec<Warning>| {
        if h.abs() > MAX_ROAD_HEIGHT {
            w.push(Warning::new(
                "road_of_metres",
                format!(
                    "{file}: [road] {what} is {h} m, more than {MAX_ROAD_HEIGHT} m: road heights are in metres"
                ),
                "the unit: a height given in millimetres must be divided by 1000",
            ));
        }
    };
    let after_run = |what: &str, start: f64, w: &mut Vec<Warning>| {
        if start >= duration {
            w.push(Warning::new(
                "input_after_run",
                format!(
                    "{file}: [road] the {what} starts at {start} s, at or after the end of the run ({duration} s): the run sees a flat road"
                ),
                "[road] start against [simulation] duration",
            ));
        }
    };
    match s.road() {
        Road::Flat => {}
        Road::Bump(b) => {
            let (h, start, length) = b.params();
            height("height of the bump", h, &mut w);
            after_run("bump", start, &mut w);
            if length < SAMPLES_PER_PERIOD * ts {
                w.push(Warning::new(
                    "sample_time_vs_input",
                    format!(
                        "{file}: the bump lasts {length} s, fewer than {SAMPLES_PER_PERIOD} samples of Ts = {ts} s: the controller acts on it {} time(s) and the sampled indicators miss its shape",
                        (length / ts).floor() as u64 + 1
                    ),
                    format!("[simulation] sample_time ≤ {} s (length/10), or a longer [road] length", length / SAMPLES_PER_PERIOD),
                ));
            }
        }
        Road::Sine {
            amplitude,
            frequency,
            ..
        } => {
            height("amplitude of the sine", *amplitude, &mut w);
            period_check(&mut w, &file, "the sine road", *frequency, ts);
        }
        Road::Step { height: h, start } => {
            height("height of the step", *h, &mut w);
            after_run("step", *start, &mut w);
        }
        Road::Table(t) => {
            let csv = s
                .road_spec()
                .csv_source()
                .map(|c| c.resolved.display().to_string())
                .unwrap_or_else(|| "the tabulated road".into());
            let peak = t.heights().iter().fold(0.0f64, |m, h| m.max(h.abs()));
            if peak > MAX_ROAD_HEIGHT {
                w.push(Warning::new(
                    "road_of_metres",
                    format!(
                        "{csv}: the road's heights reach {peak} m (more than {MAX_ROAD_HEIGHT} m): they look like millimetres, while the column height_m is read in metres"
                    ),
                    "the file's unit: divide heights in millimetres by 1000",
                ));
            }
            let (first, last) = (t.times()[0], *t.times().last().expect("two knots"));
            if first >= duration {
                w.push(Warning::new(
                    "csv_road_starts_late",
                    format!(
                        "{csv}: the road's first knot is at {first} s, at or after the end of the run ({duration} s): the run sees only the first height, a flat road"
                    ),
                    "the file's time column (in seconds, from the start of the run)",
                ));
            } else if last < duration {
                w.push(Warning::new(
                    "csv_road_ends_early",
                    format!(
                        "{csv}: the road ends at {last} s, before the end of the run ({duration} s): from then on y0 holds the last height, {} m (docs/model.md §2)",
                        t.heights().last().expect("two knots")
                    ),
                    "extend the file to the run's duration, or shorten [simulation] duration",
                ));
            }
        }
        Road::Iso8608(r) => {
            let st = r.settings();
            let f = st.max_spatial_frequency * st.speed;
            if f > 0.5 / ts {
                w.push(Warning::new(
                    "sample_time_vs_input",
                    format!(
                        "{file}: the iso8608 road reaches {f} Hz (max_spatial_frequency × speed), above the Nyquist frequency 1/(2·Ts) = {} Hz: the sampled indicators alias it",
                        0.5 / ts
                    ),
                    format!("[simulation] sample_time ≤ {} s, or a lower [road] max_spatial_frequency", 0.5 / f),
                ));
            }
        }
    }

    // the disturbance
    if let Disturbance::Sine {
        amplitude,
        frequency,
        ..
    } = s.disturbance()
    {
        period_check(&mut w, &file, "the disturbance", *frequency, ts);
        let d = s.tuning().disturbance_bound();
        if *frequency > 0.0 && d < amplitude.abs() {
            w.push(Warning::new(
                "disturbance_bound_below_amplitude",
                format!(
                    "{file}: [tuning] disturbance_bound = {d} N is below the disturbance's amplitude {} N: the stability conditions (docs/model.md §4) are checked for a bound the disturbance exceeds",
                    amplitude.abs()
                ),
                "[tuning] disturbance_bound ≥ [disturbance] amplitude (its default)",
            ));
        }
    }

    // the car's own numbers: units and modes (crate::plausibility)
    w.extend(crate::plausibility::warnings(s));
    if s.half_car().is_none() {
        let scale = s
            .controller()
            .feedback_scale(s.vehicle(), &s.nominal_vehicle(), ts);
        if let Some(r) = scale.filter(|r| r.is_finite()) {
            let kind = s.controller().kind().name();
            let (what, size) = if r < FEEDBACK_SCALE.0 {
                ("acts as the passive car", "a much lighter car")
            } else {
                ("overwhelms the car's own suspension", "a much heavier car")
            };
            if !(FEEDBACK_SCALE.0..=FEEDBACK_SCALE.1).contains(&r) {
                w.push(Warning::new(
                    "gains_for_another_car",
                    format!(
                        "{file}: the {kind} controller's largest feedback is {r:.3e} of the car's own suspension (position gains over ks, velocity gains over the critical damping 2·√(ks·ms)): it {what}; its gains look sized for {size}"
                    ),
                    format!("the [controller] gains (leave them out for defaults scaled to this car, docs/model.md §12), or tune them: ridelab tune --controller {kind}"),
                ));
            }
        }
    }

    // the sampling against the car
    let f = fastest_frequency(s);
    if f > 0.0 && ts > 1.0 / (SAMPLES_PER_PERIOD * f) {
        w.push(Warning::new(
            "sample_time_vs_car",
            format!(
                "{file}: Ts = {ts} s is coarser than a tenth of the period of the car's fastest mode ({f:.3} Hz, max |λ|/2π of the plant's eigenvalues, the wheel hop): {:.1} samples per period",
                1.0 / (f * ts)
            ),
            format!(
                "[simulation] sample_time ≤ {:.3e} s (1/(10·f))",
                1.0 / (SAMPLES_PER_PERIOD * f)
            ),
        ));
    }
    w
}

fn period_check(w: &mut Vec<Warning>, file: &str, what: &str, frequency: f64, ts: f64) {
    if frequency > 0.0 && 1.0 / frequency < SAMPLES_PER_PERIOD * ts {
        w.push(Warning::new(
            "sample_time_vs_input",
            format!(
                "{file}: {what} has a period of {} s ({frequency} Hz), fewer than {SAMPLES_PER_PERIOD} samples of Ts = {ts} s",
                1.0 / frequency
            ),
            format!(
                "[simulation] sample_time ≤ {} s (period/10), or a lower frequency",
                1.0 / (frequency * SAMPLES_PER_PERIOD)
            ),
        ));
    }
}

/// The quasi-sliding band `b` (m/s) that an ideal sampled loop keeps `|σ|` in once it
/// has reached it, for the controllers with a sliding variable (`None` otherwise), with
/// `Δ = D/ms` and the sample time `Ts`:
///
/// - `smc`, `sign`: `b = (k + Δ)·Ts`, one sample of `σ̇ = −k·sign σ − d/ms` (with an
///   exact model the equivalent control cancels everything else at the samples);
/// - `smc`, `sat`: `b = ε·Δ/k + (k + Δ)·Ts`, the continuous loop's bound inside the
///   boundary layer (`k·σ/ε = Δ`) plus one sample;
/// - `smc`, `sigmoid`: `b = ε·Δ/(k − Δ) + (k + Δ)·Ts`, likewise (`k·σ/(|σ| + ε) = Δ`);
/// - `hosmc`: `b = 2·(k2 + L)·Ts² + ((k2 + L)·Ts/k1)²` with `L = 2π·f_d·Δ` the bound of
///   the disturbance's rate `ḋ/ms`: the integral state `v` is off by up to
///   `(k2 + L)·Ts` per sample, which `k1·|σ|^½` balances at `|σ| = ((k2 + L)·Ts/k1)²`,
///   and `σ` moves by about twice `(k2 + L)·Ts²` a sample (the `O(Ts²)` accuracy of
///   sampled super-twisting, Levant 2007).
///
/// On the paper scenario the observed largest `|σ|` is 0.96·10⁻³ m/s for SMC (`b` =
/// 0.96·10⁻³) and 1.4·10⁻⁴ m/s for HOSMC (`b` = 0.98·10⁻⁴); [`BAND_FACTOR`] leaves a
/// factor of 10 for inter-sample effects the band ignores.
pub fn sliding_band(
    spec: &ControllerSpec,
    delta: f64,
    disturbance_hz: f64,
    ts: f64,
) -> Option<f64> {
    spec.sliding_band(delta, disturbance_hz, ts)
}

/// `nominal_samples`: a robustness study of a scenario without `[uncertainty.*]`
/// distributions, whose every sample is the nominal plant.
pub fn nominal_samples(s: &Scenario) -> Warning {
    Warning::new(
        "nominal_samples",
        format!(
            "{} has no [uncertainty.*] distributions: every sample is the nominal plant",
            s.file_name()
        ),
        "[uncertainty.vehicle], [uncertainty.actuator] or [uncertainty.disturbance] (docs/model.md §11)",
    )
}

/// Warnings about one run on `scenario`: [`scenario`]'s, then those of the indicators
/// and of the samples ([`RunChecks`] of the run's controller, recorded during the run).
pub fn run(s: &Scenario, checks: &RunChecks, i: &Indicators) -> Vec<Warning> {
    let mut w = scenario(s);
    w.extend(of_run(s, checks, i));
    w
}

/// The warnings of a run only (not [`scenario`]'s).
pub fn of_run(s: &Scenario, c: &RunChecks, i: &Indicators) -> Vec<Warning> {
    let mut w = Vec::new();
    let n = c.samples.max(1) as f64;
    let pct = |count: usize| 100.0 * count as f64 / n;
    wheel_leaves_road(&mut w, "", i.max_tire_force_ratio);
    travel_of_metres(&mut w, i.max_suspension_travel);
    iso_road_of_metres(&mut w, s, c.road_peak);

    // the sliding mode the stability conditions promise
    if let Some(band) = &c.band {
        let (b, limit) = (band.band, band.limit);
        let problem = match band.reached() {
            None => Some(format!(
                "|σ| never stays within {BAND_FACTOR} times the band ({limit:.3e} m/s) for {REACHED_S} s (largest |σ| {:.3e} m/s)",
                band.peak
            )),
            Some(after) => (after.out as f64 > BAND_FRACTION * after.len as f64).then(|| {
                format!(
                    "after settling within {BAND_FACTOR} times the band ({limit:.3e} m/s) at t = {} s, |σ| leaves it on {} of {} samples ({:.1} %; largest |σ| then {:.3e} m/s)",
                    after.t,
                    after.out,
                    after.len,
                    100.0 * after.out as f64 / after.len as f64,
                    after.peak
                )
            }),
        };
        if let Some(p) = problem {
            w.push(Warning::new(
                "sliding_not_kept",
                format!(
                    "the stability conditions (docs/model.md §4) are met, but the sampled loop does not keep the sliding mode: {p}, where b = {b:.3e} m/s is the quasi-sliding band of an ideal sampled loop at Ts = {} s",
                    s.sample_time()
                ),
                "the conditions are continuous-time and assume an exact model, an ideal actuator and no delay: check Ts, [actuator] (time_constant, limits, delay_samples), [controller.nominal], the sensors, and the road's roughness",
            ));
        }
    }

    // limits that act all the time
    c.force.warn(&mut w, s);
    let a = s.actuator();
    if a.rate_limit.is_finite() && c.rate_limited as f64 >= SATURATED_FRACTION * n {
        w.push(Warning::new(
            "rate_limited",
            format!(
                "the command moves at [actuator] rate_limit = {} N/s on {} of {} samples ({:.1} %): the rate limit, not the gains, shapes the command",
                a.rate_limit,
                c.rate_limited,
                c.samples,
                pct(c.rate_limited)
            ),
            "the gains or the rate limit",
        ));
    }

    // sensors that see nothing of the car
    let se = s.sensors();
    let names = ["ys", "ys_dot", "yus", "yus_dot"];
    for (ch, name) in names.iter().enumerate() {
        let peak = c.state_peak[ch];
        if peak == 0.0 {
            continue;
        }
        if se.quantization[ch] > 0.0 && c.read_zero[ch] {
            w.push(Warning::new(
                "sensor_blind",
                format!(
                    "[sensors] quantization of {name} ({}) is coarser than twice its largest magnitude ({peak:.4e}): the controller read 0 at every sample",
                    se.quantization[ch]
                ),
                "[sensors] quantization (same units as the state: m, m/s, m, m/s)",
            ));
        } else if se.noise[ch] > peak {
            w.push(Warning::new(
                "sensor_blind",
                format!(
                    "[sensors] noise of {name} (standard deviation {}) exceeds its largest magnitude ({peak:.4e}): the controller mostly acts on noise",
                    se.noise[ch]
                ),
                "[sensors] noise (same units as the state: m, m/s, m, m/s)",
            ));
        }
    }
    w
}

/// What [`of_run`] checks of a quarter-car run, gathered sample by sample as the run goes
/// (a [`Recorder`]: no trace is kept, so a run of any length checks in constant memory).
#[derive(Clone, Debug)]
pub struct RunChecks {
    /// Samples recorded.
    samples: usize,
    /// Largest `|y0|` (m) (`road_of_metres` of an iso8608 road).
    road_peak: f64,
    /// The sliding band's check, when the stability conditions are met and the kind has a
    /// band.
    band: Option<BandCheck>,
    /// `|u_cmd|` against the force limit.
    force: Saturation,
    /// `|u̇|` at the rate limit (to a relative 10⁻⁹).
    rate_at: f64,
    /// Samples with `|u̇| ≥ rate_at`.
    rate_limited: usize,
    /// Largest `|x_i|` of each state.
    state_peak: [f64; 4],
    /// Whether the law read 0 for state `i` at every sample.
    read_zero: [bool; 4],
}

impl RunChecks {
    /// The checks of a run of `spec` on `s`.
    pub fn new(s: &Scenario, spec: &ControllerSpec) -> Self {
        let band = s.stability(spec).filter(|st| st.satisfied).and_then(|st| {
            let f_d = match s.disturbance() {
                Disturbance::Sine { frequency, .. } => *frequency,
                Disturbance::None => 0.0,
            };
            sliding_band(spec, st.delta, f_d, s.sample_time()).map(|b| BandCheck {
                band: b,
                limit: BAND_FACTOR * b,
                // reached: the first sample from which |σ| stays inside for REACHED_S (a
                // super-twisting reaching phase spirals through σ = 0 before it settles)
                hold: ((REACHED_S / s.sample_time()).round() as usize).max(10),
                ..BandCheck::default()
            })
        });
        let rate_limit = s.actuator().rate_limit;
        Self {
            samples: 0,
            road_peak: 0.0,
            band,
            force: Saturation::new(s.actuator().force_limit),
            rate_at: if rate_limit.is_finite() {
                rate_limit * (1.0 - 1e-9)
            } else {
                f64::INFINITY
            },
            rate_limited: 0,
            state_peak: [0.0; 4],
            read_zero: [true; 4],
        }
    }

    /// Samples recorded.
    pub fn samples(&self) -> usize {
        self.samples
    }
}

impl Recorder for RunChecks {
    fn record(&mut self, s: &Sample) {
        self.samples += 1;
        self.road_peak = self.road_peak.max(s.y0.abs());
        if let Some(b) = &mut self.band {
            b.record(s.t, s.signals.sigma);
        }
        self.force.add([s.u_cmd]);
        if s.u_dot.abs() >= self.rate_at {
            self.rate_limited += 1;
        }
        for i in 0..4 {
            self.state_peak[i] = self.state_peak[i].max(s.x[i].abs());
            self.read_zero[i] &= s.meas[i] == 0.0;
        }
    }
}

/// The sliding band's check, sample by sample: `|σ| ≤ limit` counts as inside; the band
/// is reached at the first sample from which `|σ|` stays inside for `hold` samples (or
/// until the run ends); after that, the samples outside are counted.
#[derive(Clone, Debug, Default)]
struct BandCheck {
    /// The quasi-sliding band `b` ([`sliding_band`], m/s).
    band: f64,
    /// [`BAND_FACTOR`] times the band (m/s).
    limit: f64,
    /// Samples `|σ|` must stay inside to count as reached.
    hold: usize,
    /// The current stretch of samples inside: its length, start time (s) and largest `|σ|`.
    stretch: usize,
    stretch_t: f64,
    stretch_peak: f64,
    /// Largest `|σ|` of the run (m/s).
    peak: f64,
    /// From the sample the band was reached on.
    after: Option<After>,
}

/// The samples from the one where the band was reached.
#[derive(Clone, Copy, Debug, PartialEq)]
struct After {
    /// `t` of that sample (s).
    t: f64,
    /// Samples from it on, and of them outside the band.
    len: usize,
    out: usize,
    /// Largest `|σ|` from it on (m/s).
    peak: f64,
}

impl BandCheck {
    fn record(&mut self, t: f64, sigma: f64) {
        let x = sigma.abs();
        self.peak = self.peak.max(x);
        let inside = x <= self.limit;
        if let Some(a) = &mut self.after {
            a.len += 1;
            a.out += usize::from(!inside);
            a.peak = a.peak.max(x);
            return;
        }
        if inside {
            if self.stretch == 0 {
                self.stretch_t = t;
                self.stretch_peak = 0.0;
            }
            self.stretch += 1;
            self.stretch_peak = self.stretch_peak.max(x);
            if self.stretch >= self.hold {
                self.after = Some(self.stretch_after());
            }
        } else {
            self.stretch = 0;
        }
    }

    /// The current stretch as the samples after reaching the band (all inside).
    fn stretch_after(&self) -> After {
        After {
            t: self.stretch_t,
            len: self.stretch,
            out: 0,
            peak: self.stretch_peak,
        }
    }

    /// The samples from where the band was reached: a stretch of `hold` inside, or the
    /// stretch the run ended in.
    fn reached(&self) -> Option<After> {
        self.after
            .or_else(|| (self.stretch > 0).then(|| self.stretch_after()))
    }
}

/// Commands (N) counted against the force limit, sample by sample: a sample counts when
/// any of its commands exceeds the limit (`force_saturated`).
#[derive(Clone, Copy, Debug)]
struct Saturation {
    limit: f64,
    samples: usize,
    over: usize,
    largest: f64,
}

impl Saturation {
    fn new(limit: f64) -> Self {
        Self {
            limit,
            samples: 0,
            over: 0,
            largest: 0.0,
        }
    }

    fn add<const M: usize>(&mut self, commands: [f64; M]) {
        self.samples += 1;
        self.over += usize::from(commands.iter().any(|c| c.abs() > self.limit));
        self.largest = commands.iter().fold(self.largest, |m, c| m.max(c.abs()));
    }

    /// `force_saturated` when a command exceeds `[actuator] force_limit` on at least
    /// [`SATURATED_FRACTION`] of the samples.
    fn warn(&self, w: &mut Vec<Warning>, s: &Scenario) {
        let (count, len) = (self.over, self.samples);
        if !self.limit.is_finite() || len == 0 || (count as f64) < SATURATED_FRACTION * len as f64 {
            return;
        }
        w.push(Warning::new(
            "force_saturated",
            format!(
                "the controller's output exceeds [actuator] force_limit = {} N on {count} of {len} samples ({:.1} %): the car is driven by ±force_limit, not by the gains (largest |u_cmd| {:.4e} N)",
                s.actuator().force_limit,
                100.0 * count as f64 / len as f64,
                self.largest
            ),
            "the gains (smaller ones, or tune them with this limit) or the force limit",
        ));
    }
}

/// `wheel_leaves_road` when the dynamic tire force exceeds the static load (`ratio > 1`);
/// `axle` is `""` for the quarter car, `" front"` or `" rear"` for a half car's axle.
fn wheel_leaves_road(w: &mut Vec<Warning>, axle: &str, ratio: f64) {
    if ratio > 1.0 {
        w.push(Warning::new(
            "wheel_leaves_road",
            format!(
                "the dynamic tire force{axle} reaches {ratio:.3} times the static load (max_tire_force_ratio > 1): the wheel would leave the road, which the linear tire model (docs/model.md §1) does not represent — it pulls the wheel down instead, so the results after the first lift are not physical"
            ),
            "the road's roughness and speed ([road]), the tire stiffness and the masses ([vehicle]), or a controller with better road holding (rhi)",
        ));
    }
}

/// `travel_of_metres` when the largest suspension travel (m) exceeds [`MAX_TRAVEL`].
fn travel_of_metres(w: &mut Vec<Warning>, travel: f64) {
    if travel > MAX_TRAVEL {
        w.push(Warning::new(
            "travel_of_metres",
            format!(
                "the suspension travels up to {travel:.4} m (max_suspension_travel > {MAX_TRAVEL} m): no suspension has a stroke that long"
            ),
            "the road's unit (heights in m, not mm), the controller's gains, and [actuator] force_limit",
        ));
    }
}

/// `road_of_metres` for an iso8608 road whose largest sampled `|y0|` (m, over every
/// wheel path) exceeds [`MAX_ROAD_HEIGHT`] (the other roads are checked from the
/// scenario).
fn iso_road_of_metres(w: &mut Vec<Warning>, s: &Scenario, peak: f64) {
    if matches!(s.road(), Road::Iso8608(_)) && peak > MAX_ROAD_HEIGHT {
        w.push(Warning::new(
            "road_of_metres",
            format!(
                "the iso8608 road reaches {peak:.4} m (more than {MAX_ROAD_HEIGHT} m): not a road's unevenness"
            ),
            "[road] class, speed and min_spatial_frequency",
        ));
    }
}

/// Warnings about one half-car run (docs/model.md §14): [`scenario`]'s, then the run's —
/// a wheel that leaves the road (per axle: the dynamic tire force against the axle's
/// static load `(ms·b/(a+b) + mus_f)·g`, `(ms·a/(a+b) + mus_r)·g`), travel of metres,
/// an iso8608 road of metres and a saturated force. The quarter car's sliding-band and
/// sensor checks read its one sliding variable and four states; the half car's laws are
/// per axle, and these checks are not made for it yet.
pub fn half_car_run(s: &Scenario, run: &crate::half_car::HalfCarRun) -> Vec<Warning> {
    let mut w = scenario(s);
    let tr = &run.trace;
    if let Some(h) = s.half_car() {
        if let Ok(car) = ridelab_model::HalfCar::new(h.car) {
            let corners = car.corner_quarter_cars();
            for (axle, (name, p)) in [" front", " rear"].iter().zip(corners).enumerate() {
                let Some(force) = crate::half_car::OUTPUTS
                    .iter()
                    .position(|o| *o == ["tire_force_front", "tire_force_rear"][axle])
                else {
                    continue;
                };
                let load = (p.sprung_mass + p.unsprung_mass) * ridelab_model::GRAVITY;
                let peak = tr.y[force].iter().fold(0.0f64, |m, f| m.max(f.abs()));
                wheel_leaves_road(&mut w, name, peak / load);
            }
        }
    }
    travel_of_metres(&mut w, run.indicators.max_suspension_travel);
    let road_peak = tr.w[0]
        .iter()
        .chain(&tr.w[1])
        .fold(0.0f64, |m, y| m.max(y.abs()));
    iso_road_of_metres(&mut w, s, road_peak);
    let mut force = Saturation::new(s.actuator().force_limit);
    for k in 0..tr.u_cmd[FRONT].len() {
        force.add([tr.u_cmd[FRONT][k], tr.u_cmd[REAR][k]]);
    }
    force.warn(&mut w, s);
    w
}

/// The note added to a diverged run's error when the stability conditions were met:
/// they are continuous-time sufficient conditions and say nothing of the sampled loop.
pub fn diverged_note(s: &Scenario, spec: &ControllerSpec) -> Option<String> {
    let st = s.stability(spec).filter(|st| st.satisfied)?;
    let alpha_ts = spec
        .alpha()
        .map_or(f64::NAN, |alpha| alpha * s.sample_time());
    Some(format!(
        "the stability conditions (docs/model.md §4, Δ = {:.6} m/s²) are met, yet the sampled loop diverged: they are sufficient conditions for the continuous-time loop and say nothing about sampling at Ts = {} s; check α·Ts (= {alpha_ts:.3}), Ts against the car's fastest mode ({:.3} Hz), [actuator] and [controller.nominal]",
        st.delta,
        s.sample_time(),
        fastest_frequency(s)
    ))
}
