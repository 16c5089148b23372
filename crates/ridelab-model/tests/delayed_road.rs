//! `Delayed`: the half car's rear road `yr(t) = y0(t − τ)` (docs/model.md §14), tested
//! against the inner road at `t − τ` and against §2's formulas, for every road kind and
//! several delays.
//!
//! Tolerances (ε = `f64::EPSILON` = 2⁻⁵²):
//! - away from breakpoints the delayed value and rate are the inner road's at `t − τ` (as
//!   rounded) **bit for bit** — `Delayed` evaluates the inner road there;
//! - against §2's formulas (independent code, `std` `sin`/`cos`): `8ε·Σ|terms|` of the
//!   value (resp. rate), i.e. a few ulps of the magnitudes summed;
//! - a delayed piece evaluated anywhere on its interval differs from the inner piece at
//!   `t − τ` only through the rounding of its shifted origin: `|Δσ| ≤ 4ε·(|t| + τ + |t_ref|)`,
//!   times the largest rate (resp. second derivative), plus `8ε` of the terms summed;
//! - breakpoints, pieces' coefficients and values at breakpoints: exact.

use ridelab_model::road::{Bump, Iso8608, IsoSettings, Table};
use ridelab_model::{
    Delayed, Disturbance, HalfCar, HalfCarParams, ModelError, Piece, Road, Signal,
};

use std::f64::consts::PI;

const EPS: f64 = f64::EPSILON;

/// The window of times of the tests (s): negative times included.
const T_MIN: f64 = -3.0;
const T_MAX: f64 = 14.0;

/// The delay that puts shifted breakpoints off a 1 ms sample grid.
const OFF_GRID: f64 = 0.012_345_678_9;

fn roads() -> Vec<(&'static str, Road)> {
    vec![
        ("flat", Road::Flat),
        ("bump", Road::Bump(Bump::paper())),
        ("bump at 0", Road::Bump(Bump::new(-0.03, 0.0, 0.1).unwrap())),
        ("sine", Road::sine(0.01, 1.0).unwrap()),
        ("sine 7.3 Hz", Road::sine(-0.004, 7.3).unwrap()),
        ("sine 0 Hz", Road::sine(0.01, 0.0).unwrap()),
        ("step", Road::step(0.02, 1.0).unwrap()),
        ("step at 0", Road::step(-0.015, 0.0).unwrap()),
        (
            "csv",
            Road::Table(
                Table::new(vec![1.0, 1.2, 1.7, 3.0], vec![0.01, 0.05, -0.02, 0.03]).unwrap(),
            ),
        ),
        (
            "csv with negative knots",
            Road::Table(
                Table::new(
                    vec![-0.5, 0.0, 0.3, 0.31, 1.0, 2.5],
                    vec![0.02, -0.01, 0.0, 0.04, 0.04, -0.03],
                )
                .unwrap(),
            ),
        ),
        (
            "iso8608",
            Road::Iso8608(Iso8608::new(IsoSettings::default()).unwrap()),
        ),
    ]
}

/// `τ` (s): 0, off the sample grid, 0.14 s, the default half car at 20 m/s (computed), and
/// one longer than a bump's start.
fn delays() -> Vec<f64> {
    let half_car = HalfCar::new(HalfCarParams::default())
        .unwrap()
        .rear_delay(20.0)
        .unwrap();
    vec![0.0, OFF_GRID, 0.14, half_car, 2.5]
}

/// SplitMix64, for reproducible random times.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        lo + (hi - lo) * ((z >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// The breakpoints of `s` in `(from, to]`, by repeated queries.
fn breakpoints(s: &dyn Signal, from: f64, to: f64) -> Vec<f64> {
    let mut out = Vec::new();
    let mut t = from;
    while let Some(b) = s.next_breakpoint(t) {
        assert!(b > t, "next_breakpoint({t}) = {b} is not after it");
        if b > to {
            break;
        }
        out.push(b);
        t = b;
    }
    out
}

/// The inner road's breakpoints over the test window, and their shifts `b + τ`.
fn inner_and_shifted(road: &Road, tau: f64) -> (Vec<f64>, Vec<f64>) {
    let inner = breakpoints(road, T_MIN - tau - 1.0, T_MAX + 1.0);
    let shifted = inner.iter().map(|&b| b + tau).collect();
    (inner, shifted)
}

/// A time inside the inner interval `[b_j, b_{j+1})` that holds at `s`, chosen as its
/// midpoint (independently of `Delayed`'s own search).
fn interval_point(inner: &[f64], j: Option<usize>) -> f64 {
    match (j, inner.len()) {
        (_, 0) => 0.0,
        (None, _) => inner[0] - 1.0,
        (Some(j), n) if j + 1 == n => inner[j] + 1.0,
        (Some(j), _) => 0.5 * (inner[j] + inner[j + 1]),
    }
}

/// The index of the last shifted breakpoint `≤ t`.
fn interval_of(shifted: &[f64], t: f64) -> Option<usize> {
    shifted.iter().rposition(|&b| b <= t)
}

/// docs/model.md §2's `(y0(s), ẏ0(s))` (right-continuous rate), written independently of
/// `road.rs`, and the magnitudes summed `(Σ|y terms|, Σ|ẏ terms|)` for the tolerance.
fn formula(road: &Road, s: f64) -> ((f64, f64), (f64, f64)) {
    match road {
        Road::Flat => ((0.0, 0.0), (0.0, 0.0)),
        Road::Bump(b) => {
            let (h, t0, l) = b.params();
            if s >= t0 && s < t0 + l {
                let x = 2.0 * PI * (s - t0) / l;
                let w = 2.0 * PI / l;
                (
                    (h / 2.0 * (1.0 - x.cos()), h / 2.0 * w * x.sin()),
                    (h.abs(), (h / 2.0 * w).abs()),
                )
            } else {
                ((0.0, 0.0), (h.abs(), 0.0))
            }
        }
        Road::Sine {
            amplitude,
            frequency,
            ..
        } => {
            let w = 2.0 * PI * frequency;
            (
                (amplitude * (w * s).sin(), amplitude * w * (w * s).cos()),
                (amplitude.abs(), (amplitude * w).abs()),
            )
        }
        Road::Step { height, start } => (
            (if s >= *start { *height } else { 0.0 }, 0.0),
            (height.abs(), 0.0),
        ),
        Road::Table(tab) => {
            let (ts, ys) = (tab.times(), tab.heights());
            let scale = ys.iter().fold(0.0f64, |m, y| m.max(y.abs()));
            let n = ts.len();
            if s < ts[0] {
                ((ys[0], 0.0), (scale, 0.0))
            } else if s >= ts[n - 1] {
                ((ys[n - 1], 0.0), (scale, 0.0))
            } else {
                let j = (0..n - 1).find(|&j| ts[j] <= s && s < ts[j + 1]).unwrap();
                let slope = (ys[j + 1] - ys[j]) / (ts[j + 1] - ts[j]);
                (
                    (ys[j] + slope * (s - ts[j]), slope),
                    (scale + (slope * (s - ts[j])).abs(), slope.abs()),
                )
            }
        }
        Road::Iso8608(r) => {
            let (mut y, mut dy, mut sy, mut sdy) = (0.0, 0.0, 0.0, 0.0);
            for h in r.harmonics() {
                let (c, sn) = ((h.omega * s).cos(), (h.omega * s).sin());
                y += h.cos * c + h.sin * sn;
                dy += h.omega * (h.sin * c - h.cos * sn);
                sy += h.cos.abs() + h.sin.abs();
                sdy += h.omega * (h.cos.abs() + h.sin.abs());
            }
            ((y, dy), (sy, sdy))
        }
    }
}

/// Bounds of a piece at `t`: (Σ|value terms|, Σ|rate terms|, Σ|second-derivative terms|).
fn piece_scales(p: &Piece<'_>, t: f64) -> (f64, f64, f64) {
    let mut y = p.offset.abs() + (p.slope * (t - p.origin)).abs();
    let mut r = p.slope.abs();
    let mut r2 = 0.0;
    for h in p.harmonics {
        let m = h.cos.abs() + h.sin.abs();
        y += m;
        r += h.omega * m;
        r2 += h.omega * h.omega * m;
    }
    (y, r, r2)
}

/// `|a − b| ≤ tol`, with a message.
fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol,
        "{what}: {a} vs {b} (|Δ| = {:e} > {tol:e})",
        (a - b).abs()
    );
}

/// `t` moved by `k` ulps.
fn ulps(t: f64, k: i32) -> f64 {
    let mut t = t;
    for _ in 0..k.abs() {
        t = if k > 0 { t.next_up() } else { t.next_down() };
    }
    t
}

/// Whether an inner breakpoint lies within `1e-9` s of `s` (there the side of the
/// breakpoint, not the formula, decides; tested separately).
fn near_breakpoint(inner: &[f64], s: f64) -> bool {
    inner.iter().any(|&b| (b - s).abs() < 1e-9)
}

#[test]
fn delayed_is_the_inner_road_at_t_minus_tau_at_random_times() {
    // Away from breakpoints: bit for bit the inner road at t − τ (as rounded), and within
    // 8ε of the magnitudes summed of §2's formulas there.
    let mut rng = Rng(7);
    for (name, road) in roads() {
        for tau in delays() {
            let d = Delayed::new(&road, tau).unwrap();
            let (inner, _) = inner_and_shifted(&road, tau);
            for _ in 0..2000 {
                let t = rng.uniform(T_MIN, T_MAX);
                let s = t - tau;
                if near_breakpoint(&inner, s) {
                    continue;
                }
                let what = format!("{name}, τ = {tau}, t = {t}");
                assert_eq!(
                    d.value(t).to_bits(),
                    road.value(s).to_bits(),
                    "value {what}"
                );
                assert_eq!(d.rate(t).to_bits(), road.rate(s).to_bits(), "rate {what}");
                let ((y, dy), (sy, sdy)) = formula(&road, s);
                close(
                    d.value(t),
                    y,
                    8.0 * EPS * sy,
                    &format!("value vs §2, {what}"),
                );
                close(
                    d.rate(t),
                    dy,
                    8.0 * EPS * sdy,
                    &format!("rate vs §2, {what}"),
                );
            }
        }
    }
}

#[test]
fn breakpoints_are_the_inner_ones_shifted_none_lost_or_invented() {
    let mut rng = Rng(11);
    for (name, road) in roads() {
        for tau in delays() {
            let d = Delayed::new(&road, tau).unwrap();
            let (inner, shifted) = inner_and_shifted(&road, tau);
            // enumerated by repeated queries: exactly the shifted list (b + τ as rounded)
            let got = breakpoints(&d, T_MIN - 1.0, T_MAX + 1.0 + tau);
            assert_eq!(got, shifted, "{name}, τ = {tau}");
            // any query: the first shifted breakpoint strictly after it, exactly
            let mut queries: Vec<f64> = (0..500).map(|_| rng.uniform(T_MIN, T_MAX)).collect();
            for (&b, &bs) in inner.iter().zip(&shifted) {
                for k in -4..=4 {
                    queries.push(ulps(bs, k));
                    queries.push(ulps(b, k));
                }
                queries.extend([bs - 1e-9, bs + 1e-9, bs - 1e-12, bs + 1e-12]);
            }
            for q in queries {
                let expected = shifted.iter().copied().find(|&b| b > q);
                assert_eq!(
                    d.next_breakpoint(q),
                    expected,
                    "{name}, τ = {tau}, query {q}"
                );
            }
            // after the last: none
            if let Some(&last) = shifted.last() {
                assert_eq!(d.next_breakpoint(last), None, "{name}, τ = {tau}");
            }
        }
    }
}

#[test]
fn piece_reproduces_the_inner_closed_form_over_its_whole_interval() {
    // The piece at t, evaluated over [t, next breakpoint), is the inner road's piece of
    // the corresponding inner interval at s − τ (to the rounding of the shifted origin),
    // and agrees with the delayed value and rate there.
    let mut rng = Rng(13);
    for (name, road) in roads() {
        for tau in delays() {
            let d = Delayed::new(&road, tau).unwrap();
            let (inner, shifted) = inner_and_shifted(&road, tau);
            let mut starts: Vec<f64> = (0..60).map(|_| rng.uniform(T_MIN, T_MAX)).collect();
            for &bs in &shifted {
                starts.extend([bs, bs.next_down(), bs.next_up()]);
            }
            for t in starts {
                let p = d.piece(t);
                let end = d.next_breakpoint(t).unwrap_or(t + 3.0);
                let j = interval_of(&shifted, t);
                let q = road.piece(interval_point(&inner, j));
                assert_eq!(
                    (p.offset, p.slope, p.harmonics),
                    (q.offset, q.slope, q.harmonics)
                );
                assert_eq!(p.origin, if tau == 0.0 { q.origin } else { q.origin + tau });
                for i in 0..=40 {
                    // s in [t, end): the interval's last float included
                    let s = (t + (end - t) * i as f64 / 40.0)
                        .min(end.next_down())
                        .max(t);
                    let (sy, sr, sr2) = piece_scales(&p, s);
                    let dsigma = 4.0 * EPS * (s.abs() + tau + q.origin.abs());
                    let tol_y = 8.0 * EPS * sy + sr * dsigma;
                    let tol_r = 8.0 * EPS * sr + sr2 * dsigma;
                    let what = format!("{name}, τ = {tau}, piece at {t}, s = {s}");
                    close(
                        p.value(s),
                        q.value(s - tau),
                        tol_y,
                        &format!("value {what}"),
                    );
                    close(
                        p.derivative(s),
                        q.derivative(s - tau),
                        tol_r,
                        &format!("rate {what}"),
                    );
                    close(
                        p.value(s),
                        d.value(s),
                        tol_y,
                        &format!("piece vs value {what}"),
                    );
                    close(
                        p.derivative(s),
                        d.rate(s),
                        tol_r,
                        &format!("piece vs rate {what}"),
                    );
                }
            }
        }
    }
}

#[test]
fn breakpoint_adjacent_times_take_the_side_they_are_on() {
    // Within a few ulps of a shifted breakpoint B = b + τ the rounded t − τ may fall on
    // the other side of b: the piece must still be that of the interval containing t,
    // and the value at B exactly the inner value at b (right-continuous).
    for (name, road) in roads() {
        for tau in delays() {
            let d = Delayed::new(&road, tau).unwrap();
            let (inner, shifted) = inner_and_shifted(&road, tau);
            for (i, (&b, &bs)) in inner.iter().zip(&shifted).enumerate() {
                assert_eq!(
                    d.value(bs).to_bits(),
                    road.value(b).to_bits(),
                    "{name} {tau}"
                );
                assert_eq!(d.rate(bs).to_bits(), road.rate(b).to_bits(), "{name} {tau}");
                for k in -6..=6 {
                    let t = ulps(bs, k);
                    let j = if k >= 0 { Some(i) } else { i.checked_sub(1) };
                    let q = road.piece(interval_point(&inner, j));
                    let p = d.piece(t);
                    let what = format!("{name}, τ = {tau}, B = {bs}, {k} ulps");
                    assert_eq!(
                        (p.offset, p.slope, p.harmonics),
                        (q.offset, q.slope, q.harmonics),
                        "{what}"
                    );
                    let (sy, sr, sr2) = piece_scales(&p, t);
                    let dsigma = 4.0 * EPS * (t.abs() + tau + q.origin.abs());
                    close(
                        d.value(t),
                        q.value(t - tau),
                        8.0 * EPS * sy + sr * dsigma,
                        &what,
                    );
                    close(
                        d.rate(t),
                        q.derivative(t - tau),
                        8.0 * EPS * sr + sr2 * dsigma,
                        &what,
                    );
                }
            }
        }
    }
    // the jumps themselves, exactly
    for tau in delays() {
        let step = Delayed::new(Road::step(0.02, 1.0).unwrap(), tau).unwrap();
        let bs = step.next_breakpoint(0.0).unwrap();
        assert_eq!(bs, if tau == 0.0 { 1.0 } else { 1.0 + tau });
        assert_eq!(step.value(bs.next_down()), 0.0);
        assert_eq!(step.value(bs), 0.02);
        let tab = Table::new(vec![1.0, 1.2, 1.7], vec![0.01, 0.05, -0.02]).unwrap();
        let csv = Delayed::new(Road::Table(tab.clone()), tau).unwrap();
        for (&tj, &yj) in tab.times().iter().zip(tab.heights()) {
            assert_eq!(csv.value(if tau == 0.0 { tj } else { tj + tau }), yj);
        }
    }
}

#[test]
fn shifted_breakpoints_on_and_off_the_sample_grid() {
    // At τ = 0.14 s (and the default half car at 20 m/s) the paper bump's and step's
    // shifted breakpoints count as on the 1 ms grid (within 1e-9·Ts, SPEC §2); at the
    // off-grid delay they are far from it.
    let ts = 1e-3;
    let grid_distance = |b: f64| (b - (b / ts).round() * ts).abs();
    for road in [Road::Bump(Bump::paper()), Road::step(0.02, 1.0).unwrap()] {
        for tau in delays() {
            let d = Delayed::new(&road, tau).unwrap();
            for b in breakpoints(&d, 0.0, 20.0) {
                if tau == OFF_GRID {
                    assert!(grid_distance(b) > 0.3 * ts, "{b}");
                } else if tau != 2.5 {
                    assert!(grid_distance(b) <= 1e-9 * ts, "{b} at τ = {tau}");
                }
            }
        }
    }
}

#[test]
fn negative_times_per_kind() {
    // docs/model.md §14: a bump or step 0 before its start; csv its first height (rate 0)
    // before the first knot; sine and iso8608 their formulas.
    let mut rng = Rng(17);
    let negatives: Vec<f64> = (0..500)
        .map(|_| rng.uniform(-50.0, 0.0))
        .chain([-0.0, -1e-300, -1e-12, -0.14, -1.0, -1.25])
        .collect();
    for (name, road) in roads() {
        for &t in &negatives {
            let (y, r) = (road.value(t), road.rate(t));
            let what = format!("{name} at {t}");
            match &road {
                Road::Flat => assert_eq!((y, r), (0.0, 0.0), "{what}"),
                Road::Bump(_) | Road::Step { .. } if t < 0.0 => {
                    assert_eq!((y, r), (0.0, 0.0), "{what}");
                    assert_eq!(road.piece(t), Piece::constant(0.0), "{what}");
                }
                Road::Table(tab) if t < tab.times()[0] => {
                    assert_eq!((y, r), (tab.heights()[0], 0.0), "{what}");
                }
                _ => {
                    // sine, iso8608, tables with negative knots, t = −0.0: §2's formula
                    let ((fy, fr), (sy, sr)) = formula(&road, t);
                    close(y, fy, 8.0 * EPS * sy, &what);
                    close(r, fr, 8.0 * EPS * sr, &what);
                }
            }
        }
    }
    // the formulas at negative times are the analytic continuation: a sine is odd, the
    // iso8608 cosines' even part is Σ a_i·cos(ω_i t)
    let sine = Road::sine(0.01, 1.0).unwrap();
    let iso = Iso8608::new(IsoSettings::default()).unwrap();
    let iso_road = Road::Iso8608(iso.clone());
    let sum_a: f64 = iso
        .harmonics()
        .iter()
        .map(|h| h.cos.abs() + h.sin.abs())
        .sum();
    for _ in 0..200 {
        let t = rng.uniform(0.0, 50.0);
        close(sine.value(-t), -sine.value(t), 1e-17, "sine odd");
        let even: f64 = iso
            .harmonics()
            .iter()
            .map(|h| h.cos * (h.omega * t).cos())
            .sum();
        close(
            iso_road.value(t) + iso_road.value(-t),
            2.0 * even,
            16.0 * EPS * sum_a,
            "iso even part",
        );
    }
    // so the delayed road before τ sees the road before 0
    let tau = 0.14;
    let at0 = |road: Road| Delayed::new(road, tau).unwrap().value(0.0);
    assert_eq!(at0(Road::step(0.02, 0.0).unwrap()), 0.0);
    assert_eq!(at0(Road::Bump(Bump::new(0.02, 0.0, 0.25).unwrap())), 0.0);
    let tab = Table::new(vec![0.0, 1.0], vec![0.03, 0.0]).unwrap();
    assert_eq!(at0(Road::Table(tab)), 0.03);
    close(
        at0(Road::sine(0.01, 1.0).unwrap()),
        0.01 * (-2.0 * PI * tau).sin(),
        1e-17,
        "delayed sine at 0",
    );
}

#[test]
fn zero_delay_is_the_inner_signal_bit_for_bit() {
    let mut rng = Rng(19);
    for (name, road) in roads() {
        for zero in [0.0, -0.0] {
            let d = Delayed::new(&road, zero).unwrap();
            assert_eq!(d.delay().to_bits(), 0.0f64.to_bits());
            let mut times: Vec<f64> = (0..1000).map(|_| rng.uniform(T_MIN, T_MAX)).collect();
            for b in breakpoints(&road, T_MIN, T_MAX) {
                times.extend((-3..=3).map(|k| ulps(b, k)));
            }
            times.extend([0.0, -0.0, -1e-300, 1e-300]);
            for t in times {
                let what = format!("{name} at {t}");
                assert_eq!(d.value(t).to_bits(), road.value(t).to_bits(), "{what}");
                assert_eq!(d.rate(t).to_bits(), road.rate(t).to_bits(), "{what}");
                assert_eq!(
                    d.next_breakpoint(t).map(f64::to_bits),
                    road.next_breakpoint(t).map(f64::to_bits),
                    "{what}"
                );
                let (p, q) = (d.piece(t), road.piece(t));
                assert_eq!(p.origin.to_bits(), q.origin.to_bits(), "{what}");
                assert_eq!(p.offset.to_bits(), q.offset.to_bits(), "{what}");
                assert_eq!(p.slope.to_bits(), q.slope.to_bits(), "{what}");
                // the same harmonics, borrowed from the road (no copy)
                assert!(std::ptr::eq(p.harmonics, q.harmonics), "{what}");
            }
        }
    }
}

#[test]
fn invalid_delays_are_refused() {
    let road = Road::Bump(Bump::paper());
    for (delay, err) in [
        (-1e-12, ModelError::Negative("delay")),
        (-0.14, ModelError::Negative("delay")),
        (f64::NAN, ModelError::NotFinite("delay")),
        (f64::INFINITY, ModelError::NotFinite("delay")),
        (f64::NEG_INFINITY, ModelError::NotFinite("delay")),
    ] {
        let e = Delayed::new(&road, delay).unwrap_err();
        assert_eq!(e, err, "{delay}");
        assert!(e.to_string().contains("`delay`"), "{e}");
    }
    assert!(Delayed::new(&road, 0.0).is_ok());
    assert!(Delayed::new(&road, 1e6).is_ok());
}

#[test]
fn owned_borrowed_and_dyn_inner_signals_agree() {
    // Delayed<Road>, Delayed<&Road> and Delayed<&dyn Signal> are one signal; any Signal
    // can be delayed (a disturbance too), and the piece's harmonics are the inner's,
    // borrowed (no allocation).
    let mut rng = Rng(23);
    let iso = Road::Iso8608(Iso8608::new(IsoSettings::default()).unwrap());
    let dist = Disturbance::paper();
    let tau = 0.14;
    let owned = Delayed::new(iso.clone(), tau).unwrap();
    let borrowed = Delayed::new(&iso, tau).unwrap();
    let dynamic = Delayed::new(&iso as &dyn Signal, tau).unwrap();
    let delayed_dist = Delayed::new(dist, tau).unwrap();
    assert_eq!(borrowed.inner(), &&iso);
    assert_eq!(owned.delay(), tau);
    for _ in 0..200 {
        let t = rng.uniform(T_MIN, T_MAX);
        assert_eq!(owned.value(t), borrowed.value(t));
        assert_eq!(owned.value(t), dynamic.value(t));
        assert_eq!(owned.piece(t), dynamic.piece(t));
        assert!(std::ptr::eq(
            borrowed.piece(t).harmonics,
            iso.piece(0.0).harmonics
        ));
        assert_eq!(delayed_dist.value(t), dist.value(t - tau));
        assert_eq!(delayed_dist.next_breakpoint(t), None);
    }
    assert_eq!(owned.into_inner(), iso);
}
