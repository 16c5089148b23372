//! Frequency response of the closed loop to sine roads (docs/model.md §13).
//!
//! For each frequency of the grid `f_j = f_min·(f_max/f_min)^(j/(P−1))`, `j = 0…P−1`
//! (`f_{P−1} = f_max` exactly), one simulation with the road `y0 = a·sin(2πf t)`. With
//!
//! ```text
//! M   = max(10, ceil(2 s · f))            whole periods measured
//! N_s = ceil(max(5 s, 10/f) / Ts)          settling samples
//! N_m = round(M / (f·Ts))                  measured samples (the last N_m of N_s + N_m)
//! A(z) = (2/N_m)·|Σ_{k∈W} z_k·e^{−i·2πf·t_k}|,   t_k = k·Ts
//! ```
//!
//! the gain of a recorded signal `z` is `A(z)/a`. In `ceil` and `round` a ratio within a
//! relative `1e-9` of an integer is that integer (so that `2 s · f` one ulp above
//! 20 Hz still gives `M = 40`).
//!
//! Accuracy of the sampled gain against the continuous transfer function (passive car):
//! the window holds `N_m·Ts·f ≈ M` periods, not exactly `M` when `M/(f·Ts)` is not an
//! integer, so the estimator leaks by up to about `1/N_m` relative; and what is left of
//! the start-up transient after `N_s` samples adds `e^{−ζω_n·N_s·Ts}` of the initial
//! transient's amplitude (the paper car's body mode decays at 0.835 1/s: after 5 s,
//! 1.5 %). Both are properties of the definition, shared by every implementation of it.
//!
//! [`passive_response`] gives the exact magnitudes `|H(j2πf)|` of the continuous
//! transfer functions from `y0` to the same signals, from the plant's state space and
//! output rows: `H = c·(jωI − A)⁻¹·(e_y + jω·e_v) + f_y`.

use ridelab_control::Controller;
use ridelab_model::plant::ROAD;
use ridelab_model::{QuarterCar, QuarterCarPlant, Road, Signal};

use crate::{LoopConfig, Recorder, Sample, SimError, Simulator};

/// The gains `A(z)/a` of one frequency: `[ys (–), ÿs (1/s²), ys − yus (–),
/// kt(yus − y0) (N/m), ū (N/m)]`.
pub type Gains = [f64; 5];

/// The signals whose gains are measured, as named in `frequency.csv`.
pub const SIGNALS: [&str; 5] = ["ys", "ys_ddot", "suspension_travel", "tire_force", "u"];

/// Why a frequency point could not be measured.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PointError {
    /// The simulation could not be set up.
    #[error(transparent)]
    Setup(#[from] SimError),
    /// The loop diverged.
    #[error(transparent)]
    Diverged(#[from] crate::Diverged),
    /// The road amplitude is not a finite number > 0, or the frequency not > 0.
    #[error("amplitude must be > 0 m and the frequency > 0 Hz, got {0} m at {1} Hz")]
    Input(f64, f64),
}

/// The five recorded signals of a run.
#[derive(Default)]
struct Signals5 {
    z: [Vec<f64>; 5],
    kt: f64,
}

impl Recorder for Signals5 {
    fn start(&mut self, n: usize) {
        self.z.iter_mut().for_each(|v| {
            v.clear();
            v.reserve(n)
        });
    }
    fn record(&mut self, s: &Sample) {
        let x = &s.x;
        for (v, value) in
            self.z
                .iter_mut()
                .zip([x[0], s.ys_ddot, x[0] - x[2], self.kt * (x[2] - s.y0), s.u])
        {
            v.push(value);
        }
    }
}

/// One point of the frequency response: `controller` in the loop `config` on `car`, the
/// road `a·sin(2πf t)` (`a` in m, `f` in Hz) and `disturbance`, sampled every `ts` (s),
/// with the counts of [`Counts::new`].
pub fn measure<C: Controller + Clone>(
    car: QuarterCar,
    config: &LoopConfig,
    disturbance: &dyn Signal,
    controller: &mut C,
    (a, f): (f64, f64),
    ts: f64,
) -> Result<Gains, PointError> {
    if !(a.is_finite() && a > 0.0 && f.is_finite() && f > 0.0) {
        return Err(PointError::Input(a, f));
    }
    let road = Road::sine(a, f).map_err(|_| PointError::Input(a, f))?;
    let counts = Counts::new(f, ts);
    let sim = Simulator::with_signals(car, &road, disturbance, ts, counts.samples(), config)?;
    let mut rec = Signals5 {
        kt: car.params().tire_stiffness,
        ..Default::default()
    };
    sim.run(controller, &mut rec)?;
    Ok(core::array::from_fn(|i| {
        first_harmonic(&rec.z[i], f, ts, counts.measure) / a
    }))
}

/// The relative distance within which a ratio counts as the integer it is near.
pub const INTEGER_TOLERANCE: f64 = 1e-9;

/// `ceil(x)`, where `x` within a relative `1e-9` of an integer is that integer.
pub fn ceil_tol(x: f64) -> f64 {
    let r = x.round();
    if (x - r).abs() <= INTEGER_TOLERANCE * x.abs().max(1.0) {
        r
    } else {
        x.ceil()
    }
}

/// `round(x)`, where `x` within a relative `1e-9` of an integer is that integer.
pub fn round_tol(x: f64) -> f64 {
    x.round()
}

/// The frequency grid (Hz): `points ≥ 2` values from `min` to `max`, geometric, the last
/// exactly `max`.
pub fn grid(min: f64, max: f64, points: usize) -> Vec<f64> {
    let p = points.max(2);
    (0..p)
        .map(|j| {
            if j + 1 == p {
                max
            } else {
                min * (max / min).powf(j as f64 / (p - 1) as f64)
            }
        })
        .collect()
}

/// The sample counts of the run at `f` (Hz) with sample time `ts` (s).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Counts {
    /// Whole periods measured, `M`.
    pub periods: usize,
    /// Settling samples `N_s`.
    pub settle: usize,
    /// Measured samples `N_m`.
    pub measure: usize,
}

impl Counts {
    /// The counts of the module docs.
    pub fn new(f: f64, ts: f64) -> Self {
        let periods = ceil_tol(2.0 * f).max(10.0);
        let settle = ceil_tol((5.0f64).max(10.0 / f) / ts);
        let measure = round_tol(periods / (f * ts));
        Self {
            periods: periods as usize,
            settle: settle as usize,
            measure: measure as usize,
        }
    }

    /// Samples of the run, `N_s + N_m`.
    pub fn samples(&self) -> usize {
        self.settle + self.measure
    }
}

/// The first-harmonic amplitude `A(z)` at `f` (Hz) of the samples `z` taken at
/// `t_k = k·ts`, over the window of the last `measure` samples.
pub fn first_harmonic(z: &[f64], f: f64, ts: f64, measure: usize) -> f64 {
    let start = z.len() - measure.min(z.len());
    let w = 2.0 * std::f64::consts::PI * f;
    let (mut re, mut im) = (0.0, 0.0);
    for (k, v) in z.iter().enumerate().skip(start) {
        let (s, c) = libm::sincos(w * (k as f64 * ts));
        re += v * c;
        im -= v * s;
    }
    2.0 / measure.max(1) as f64 * libm::hypot(re, im)
}

/// Exact magnitudes of the continuous transfer functions from the road `y0` to
/// `[ys (–), ÿs (1/s²), ys − yus (–), kt(yus − y0) (N/m)]` at `f` (Hz), with no command
/// and no disturbance.
pub fn passive_response(plant: &QuarterCarPlant, f: f64) -> [f64; 4] {
    match plant.states() {
        4 => passive_response_n::<4>(plant, f),
        _ => passive_response_n::<5>(plant, f),
    }
}

fn passive_response_n<const N: usize>(plant: &QuarterCarPlant, f: f64) -> [f64; 4] {
    let lp = plant.linear::<N>().expect("N is the plant's size");
    let rows = plant.output_matrices::<N>();
    let w = 2.0 * std::f64::consts::PI * f;
    // (jωI − A)·x = e_y + jω·e_v, complex Gaussian elimination with partial pivoting
    let mut m = vec![[0.0f64; 2]; N * (N + 1)];
    let at = |i: usize, j: usize| i * (N + 1) + j;
    let road = &lp.inputs[ROAD];
    for i in 0..N {
        for j in 0..N {
            m[at(i, j)] = [-lp.a[i][j], if i == j { w } else { 0.0 }];
        }
        m[at(i, N)] = [road.value[i], w * road.rate[i]];
    }
    let mul = |a: [f64; 2], b: [f64; 2]| [a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0]];
    let div = |a: [f64; 2], b: [f64; 2]| {
        let d = b[0] * b[0] + b[1] * b[1];
        [
            (a[0] * b[0] + a[1] * b[1]) / d,
            (a[1] * b[0] - a[0] * b[1]) / d,
        ]
    };
    let abs2 = |a: [f64; 2]| a[0] * a[0] + a[1] * a[1];
    for c in 0..N {
        let p = (c..N)
            .max_by(|&a, &b| abs2(m[at(a, c)]).total_cmp(&abs2(m[at(b, c)])))
            .unwrap_or(c);
        for j in 0..=N {
            m.swap(at(c, j), at(p, j));
        }
        for r in c + 1..N {
            let factor = div(m[at(r, c)], m[at(c, c)]);
            for j in c..=N {
                let t = mul(factor, m[at(c, j)]);
                m[at(r, j)][0] -= t[0];
                m[at(r, j)][1] -= t[1];
            }
        }
    }
    let mut x = [[0.0f64; 2]; N];
    for r in (0..N).rev() {
        let mut s = m[at(r, N)];
        for j in r + 1..N {
            let t = mul(m[at(r, j)], x[j]);
            s[0] -= t[0];
            s[1] -= t[1];
        }
        x[r] = div(s, m[at(r, r)]);
    }
    let out = |state: &[f64; N], feed: f64| {
        let mut s = [feed, 0.0];
        for j in 0..N {
            s[0] += state[j] * x[j][0];
            s[1] += state[j] * x[j][1];
        }
        abs2(s).sqrt()
    };
    let ys: [f64; N] = core::array::from_fn(|i| if i == 0 { 1.0 } else { 0.0 });
    [
        out(&ys, 0.0),
        out(&rows[0].state, rows[0].inputs[ROAD]),
        out(&rows[1].state, rows[1].inputs[ROAD]),
        out(&rows[2].state, rows[2].inputs[ROAD]),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use ridelab_model::{QuarterCar, QuarterCarParams};

    #[test]
    fn grid_ends_exactly_at_the_bounds() {
        let g = grid(0.5, 20.0, 30);
        assert_eq!(g.len(), 30);
        assert_eq!(g[0], 0.5);
        assert_eq!(g[29], 20.0);
        for w in g.windows(2) {
            assert!((w[1] / w[0] - 40f64.powf(1.0 / 29.0)).abs() < 1e-12);
        }
    }

    #[test]
    fn counts_follow_the_definition() {
        // 1 Hz at 1 ms: M = 10, N_s = ceil(10 s / 1 ms) = 10 000, N_m = 10 000
        assert_eq!(
            Counts::new(1.0, 1e-3),
            Counts {
                periods: 10,
                settle: 10_000,
                measure: 10_000
            }
        );
        // 20 Hz: M = 40, N_s = 5000, N_m = 2000; one ulp above 20 Hz still M = 40
        let c = Counts::new(20.0, 1e-3);
        assert_eq!((c.periods, c.settle, c.measure), (40, 5000, 2000));
        assert_eq!(
            Counts::new(f64::from_bits(20f64.to_bits() + 1), 1e-3).periods,
            40
        );
        // 3 Hz: M = 10, N_s = 5000, N_m = round(3333.33) = 3333
        let c = Counts::new(3.0, 1e-3);
        assert_eq!((c.periods, c.settle, c.measure), (10, 5000, 3333));
        assert_eq!(ceil_tol(5.000_000_000_1), 5.0);
        assert_eq!(ceil_tol(5.001), 6.0);
    }

    #[test]
    fn first_harmonic_of_a_pure_sine() {
        // 2.5·sin(2πft + 0.3) + 0.7 over 10 whole periods: amplitude 2.5 (the offset and
        // the phase do not leak over whole periods)
        let (f, ts) = (2.0, 1e-3);
        let z: Vec<f64> = (0..7000)
            .map(|k| 2.5 * (2.0 * std::f64::consts::PI * f * k as f64 * ts + 0.3).sin() + 0.7)
            .collect();
        let a = first_harmonic(&z, f, ts, 5000);
        assert!((a - 2.5).abs() < 1e-12, "{a}");
    }

    #[test]
    fn passive_response_limits() {
        let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
        let p = QuarterCarPlant::from(car);
        // at low frequency the car follows the road: |ys/y0| → 1, travel → 0
        let lo = passive_response(&p, 1e-4);
        assert!((lo[0] - 1.0).abs() < 1e-6, "{lo:?}");
        assert!(lo[2] < 1e-6);
        // ÿs/y0 = ω²·ys/y0 at every frequency (ÿs is the second derivative of ys)
        for f in [0.5, 2.6, 9.4, 20.0] {
            let r = passive_response(&p, f);
            let w = 2.0 * std::f64::consts::PI * f;
            assert!((r[1] - w * w * r[0]).abs() < 1e-10 * r[1], "{f}: {r:?}");
        }
    }
}
