//! The sensor stage between the plant and the controller (docs/model.md §9), for `P`
//! measured signals laid out in position–velocity pairs: `s_{2j}` a position and
//! `s_{2j+1}` its rate (the quarter car's `[ys, ẏs, yus, ẏus]`, `P = 4`; a half car's
//! corners `[zbf, żbf, zf, żf, zbr, żbr, zr, żr]`, `P = 8`; m, m/s). For each signal
//! `i = 1…P`:
//!
//! ```text
//! m_{i,k} = Q_i(s_i(t_k) + σ_i·n_{i,k}),     Q_i(z) = q_i·round(z/q_i)   (q_i = 0: Q_i(z) = z)
//! ```
//!
//! `round` is half away from zero. `n_{i,k}` are standard normal draws of
//! [`ridelab_model::random::Rng`] with the sensors' seed, stream 0, drawn in the order
//! `n_{1,0}, n_{2,0}, …, n_{P,0}, n_{1,1}, …` — `P` per sample, always, whatever `σ` is
//! zero, so that changing one sensor's noise leaves the others' draws alone. The noise
//! depends on the sample only, not on the lane: every controller of a tuning batch sees
//! the same noise sequence.
//!
//! With [`Velocity::Difference`] (encoders) the velocities are backward differences of
//! the measured positions, `m_{2j+1,k} = (m_{2j,k} − m_{2j,k−1})/Ts` (signals numbered from
//! 0: the quarter car's `m_{2,k} = (m_{1,k} − m_{1,k−1})/Ts` and `m_{4,k} = (m_{3,k} −
//! m_{3,k−1})/Ts` of §9) for `k ≥ 1` and 0 at `k = 0`; the velocities' `σ` and `q` must
//! then be 0.
//!
//! Indicators are always computed from the true state.

// Lane and matrix loops index several arrays by one index: clearest as index loops.
#![allow(clippy::needless_range_loop)]

use ridelab_model::random::Rng;

/// Where the controller's velocities come from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Velocity {
    /// Measured like the positions (noise and quantisation of their own).
    #[default]
    Measured,
    /// Backward differences of the measured positions.
    Difference,
}

/// The sensors' settings for `P` signals (the quarter car's are `Sensors<4>`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sensors<const P: usize> {
    /// Noise standard deviations `σ_i` (the signal's unit: m, m/s), ≥ 0.
    pub noise: [f64; P],
    /// Quantisation steps `q_i` (the signal's unit), ≥ 0 (0: none).
    pub quantization: [f64; P],
    /// Measured or differenced velocities.
    pub velocity: Velocity,
    /// Seed of the noise.
    pub seed: u64,
}

impl<const P: usize> Default for Sensors<P> {
    fn default() -> Self {
        Self::IDEAL
    }
}

/// Why sensor settings were rejected.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SensorError {
    /// A noise level or quantisation step is negative or not finite.
    #[error("{what}[{index}] must be a finite number >= 0, got {value}")]
    Invalid {
        /// `noise` or `quantization`.
        what: &'static str,
        /// 0-based index.
        index: usize,
        /// The value.
        value: f64,
    },
    /// Differenced velocities with velocity noise or quantisation.
    #[error("with velocity = \"difference\" the velocities are differenced positions: {what}[{index}] must be 0, got {value}")]
    DifferencedVelocity {
        /// `noise` or `quantization`.
        what: &'static str,
        /// An odd index (a velocity: 1 or 3 for the quarter car).
        index: usize,
        /// The value.
        value: f64,
    },
}

impl<const P: usize> Sensors<P> {
    /// Exact measurements: the controller reads the true signals.
    pub const IDEAL: Self = Self {
        noise: [0.0; P],
        quantization: [0.0; P],
        velocity: Velocity::Measured,
        seed: 1,
    };

    /// Validate the settings.
    pub fn new(
        noise: [f64; P],
        quantization: [f64; P],
        velocity: Velocity,
        seed: u64,
    ) -> Result<Self, SensorError> {
        for (what, v) in [("noise", noise), ("quantization", quantization)] {
            for (index, &value) in v.iter().enumerate() {
                if !(value.is_finite() && value >= 0.0) {
                    return Err(SensorError::Invalid { what, index, value });
                }
                if velocity == Velocity::Difference && index % 2 == 1 && value != 0.0 {
                    return Err(SensorError::DifferencedVelocity { what, index, value });
                }
            }
        }
        Ok(Self {
            noise,
            quantization,
            velocity,
            seed,
        })
    }

    /// The settings of `Q` signals repeated for each group of `Q` of the `P` (`P` a
    /// multiple of `Q`): a quarter car's four for each corner of a car, signal `i`
    /// taking `s[i mod Q]`'s noise and quantisation; the velocity source and the seed
    /// shared.
    pub fn tiled<const Q: usize>(s: &Sensors<Q>) -> Self {
        assert!(Q > 0 && P.is_multiple_of(Q), "{P} signals in groups of {Q}");
        Self {
            noise: core::array::from_fn(|i| s.noise[i % Q]),
            quantization: core::array::from_fn(|i| s.quantization[i % Q]),
            velocity: s.velocity,
            seed: s.seed,
        }
    }

    /// Whether the controller reads the true signals.
    pub fn is_ideal(&self) -> bool {
        self.noise == [0.0; P]
            && self.quantization == [0.0; P]
            && self.velocity == Velocity::Measured
    }

    /// The scaled noise `σ_i·n_{i,k}` of `n` samples (empty if every `σ_i` is 0):
    /// [`NoiseStream`] over all `n` samples.
    pub fn noise_samples(&self, n: usize) -> Vec<[f64; P]> {
        let mut out = Vec::new();
        let mut stream = NoiseStream::new(self);
        if stream.is_active() {
            out.reserve_exact(n);
            stream.fill(&mut out, n);
        }
        out
    }
}

/// The noise of [`Sensors::noise_samples`] generated a block at a time: the random
/// stream continues across blocks, so that blocks of any lengths give the same numbers
/// in the same order as one block of all the samples.
#[derive(Clone, Debug)]
pub struct NoiseStream<const P: usize> {
    noise: [f64; P],
    rng: Rng,
}

impl<const P: usize> NoiseStream<P> {
    /// The noise of `sensors`, at sample 0.
    pub fn new(sensors: &Sensors<P>) -> Self {
        Self {
            noise: sensors.noise,
            rng: Rng::new(sensors.seed, 0),
        }
    }

    /// Whether there is noise (some `σ_i > 0`); without, [`Self::fill`] adds nothing.
    pub fn is_active(&self) -> bool {
        self.noise != [0.0; P]
    }

    /// Append the scaled noise of the next `len` samples to `out` (nothing without noise).
    pub fn fill(&mut self, out: &mut Vec<[f64; P]>, len: usize) {
        if !self.is_active() {
            return;
        }
        let rng = &mut self.rng;
        let noise = self.noise;
        out.extend((0..len).map(|_| {
            let z: [f64; P] = core::array::from_fn(|_| rng.normal());
            core::array::from_fn(|i| noise[i] * z[i])
        }));
    }
}

/// `q·round(z/q)`, half away from zero; `z` itself when `q = 0`.
#[inline(always)]
pub fn quantize(z: f64, q: f64) -> f64 {
    if q > 0.0 {
        q * (z / q).round()
    } else {
        z
    }
}

/// The per-run state of the sensors of `P` signals for `L` lanes: §9 on the true signals
/// `s` (position–velocity pairs `s_{2j}`, `s_{2j+1}`), `m_i = Q_i(s_i + σ_i·n_i)`, and
/// with differenced velocities `m_{2j+1,k} = (m_{2j,k} − m_{2j,k−1})/Ts` (`0` at `k = 0`).
/// The one implementation of the sensors, for the quarter car (`P = 4`) and any plant.
#[derive(Clone, Debug)]
pub(crate) struct SensorLanes<'s, const P: usize, const L: usize> {
    quantization: [f64; P],
    velocity: Velocity,
    /// The scaled noise `σ_i·n_{i,k}` per sample (empty: none).
    noise: &'s [[f64; P]],
    ts: f64,
    /// The measured positions of the previous sample, at their own index.
    prev: [[f64; L]; P],
}

impl<'s, const P: usize, const L: usize> SensorLanes<'s, P, L> {
    /// The sensors `sensors` with their scaled noise `noise` ([`Sensors::noise_samples`]),
    /// sampled every `ts` (s).
    pub(crate) fn new(sensors: &Sensors<P>, noise: &'s [[f64; P]], ts: f64) -> Self {
        Self {
            quantization: sensors.quantization,
            velocity: sensors.velocity,
            noise,
            ts,
            prev: [[0.0; L]; P],
        }
    }

    /// `m_k` of every lane from the true signals `s` at sample `k`.
    #[inline(always)]
    pub(crate) fn measure(&mut self, k: usize, s: &[[f64; L]; P]) -> [[f64; L]; P] {
        let noise = self.noise.get(k);
        self.measure_with(k, s, noise)
    }

    /// [`Self::measure`] with the scaled noise of sample `k` given (`None`: none), for a
    /// run whose noise is generated block by block.
    #[inline(always)]
    pub(crate) fn measure_with(
        &mut self,
        k: usize,
        s: &[[f64; L]; P],
        noise: Option<&[f64; P]>,
    ) -> [[f64; L]; P] {
        let mut m = [[0.0; L]; P];
        for i in 0..P {
            let q = self.quantization[i];
            let n = noise.map_or(0.0, |w| w[i]);
            for l in 0..L {
                m[i][l] = quantize(s[i][l] + n, q);
            }
        }
        if self.velocity == Velocity::Difference {
            for v in (1..P).step_by(2) {
                let p = v - 1;
                for l in 0..L {
                    let pos = m[p][l];
                    m[v][l] = if k == 0 {
                        0.0
                    } else {
                        (pos - self.prev[p][l]) / self.ts
                    };
                    self.prev[p][l] = pos;
                }
            }
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantization_rounds_half_away_from_zero() {
        // q = 0.5: 0.25 → 0.5, −0.25 → −0.5, 0.74 → 0.5, 0.75 → 1.0, 0.2 → 0
        assert_eq!(quantize(0.25, 0.5), 0.5);
        assert_eq!(quantize(-0.25, 0.5), -0.5);
        assert_eq!(quantize(0.74, 0.5), 0.5);
        assert_eq!(quantize(0.75, 0.5), 1.0);
        assert_eq!(quantize(0.2, 0.5), 0.0);
        assert_eq!(quantize(-1.25, 0.5), -1.5);
        assert_eq!(quantize(0.123, 0.0), 0.123);
        // an encoder of 1/1024 m per count (exact in binary): 2.5 counts → 3
        let q = 1.0 / 1024.0;
        assert_eq!(quantize(2.5 * q, q), 3.0 * q);
        assert_eq!(quantize(-2.5 * q, q), -3.0 * q);
    }

    #[test]
    fn differenced_velocities_by_hand() {
        let s = Sensors::new([0.0; 4], [0.25, 0.0, 0.0, 0.0], Velocity::Difference, 1).unwrap();
        let mut lanes = SensorLanes::<4, 1>::new(&s, &[], 0.1);
        // ys on a 0.25 m grid: 0.1 → 0, 0.3 → 0.25, 0.4 → 0.5, 0.4 → 0.5
        let xs = [0.1, 0.3, 0.4, 0.4];
        let yus = [0.0, 0.01, 0.03, 0.06];
        let mut got = Vec::new();
        for k in 0..4 {
            let x = [[xs[k]], [99.0], [yus[k]], [-99.0]];
            got.push(lanes.measure(k, &x));
        }
        assert_eq!(got[0], [[0.0], [0.0], [0.0], [0.0]]);
        assert_eq!(got[1][0], [0.25]);
        assert!((got[1][1][0] - 2.5).abs() < 1e-15);
        assert_eq!(got[2][0], [0.5]);
        assert!((got[2][1][0] - 2.5).abs() < 1e-15);
        assert_eq!(got[3][1], [0.0]);
        // yus unquantised: (0.03 − 0.01)/0.1 = 0.2, (0.06 − 0.03)/0.1 = 0.3
        assert!((got[2][3][0] - 0.2).abs() < 1e-15);
        assert!((got[3][3][0] - 0.3).abs() < 1e-15);
    }

    #[test]
    fn any_number_of_signals_in_position_velocity_pairs() {
        // eight signals: every odd one is a velocity
        let mut q = [0.0; 8];
        q[5] = 0.1;
        let e = Sensors::new([0.0; 8], q, Velocity::Difference, 1).unwrap_err();
        assert_eq!(
            e,
            SensorError::DifferencedVelocity {
                what: "quantization",
                index: 5,
                value: 0.1
            }
        );
        q[5] = 0.0;
        q[4] = 0.1;
        assert!(Sensors::new([0.0; 8], q, Velocity::Difference, 1).is_ok());
        // a quarter car's settings for each of two corners
        let corner = Sensors::new(
            [1.0, 2.0, 3.0, 4.0],
            [0.5, 0.0, 0.25, 0.0],
            Velocity::Measured,
            9,
        )
        .unwrap();
        let car = Sensors::<8>::tiled(&corner);
        assert_eq!(car.noise, [1.0, 2.0, 3.0, 4.0, 1.0, 2.0, 3.0, 4.0]);
        assert_eq!(car.quantization, [0.5, 0.0, 0.25, 0.0, 0.5, 0.0, 0.25, 0.0]);
        assert_eq!((car.velocity, car.seed), (Velocity::Measured, 9));
        // P draws per sample in signal order: the first sample's eight draws, then the
        // second's, from one stream
        let n = car.noise_samples(2);
        let mut rng = Rng::new(9, 0);
        for w in &n {
            for (i, v) in w.iter().enumerate() {
                assert_eq!(*v, car.noise[i] * rng.normal());
            }
        }
        // differenced velocities of the second corner from its own positions
        let s = Sensors::new([0.0; 8], [0.0; 8], Velocity::Difference, 1).unwrap();
        let mut lanes = SensorLanes::<8, 1>::new(&s, &[], 0.5);
        let x = |k: f64| -> [[f64; 1]; 8] { core::array::from_fn(|i| [k * (i + 1) as f64]) };
        assert_eq!(lanes.measure(0, &x(1.0))[5], [0.0]);
        let m = lanes.measure(1, &x(2.0));
        // (2·5 − 1·5)/0.5 = 10 for signal 5 (position 4 is 5·k)
        assert_eq!(m[5], [10.0]);
        assert_eq!(m[4], [10.0]);
        assert_eq!(m[7], [14.0]);
    }

    #[test]
    fn difference_forbids_velocity_noise_and_quantisation() {
        assert!(Sensors::new([0.0, 0.1, 0.0, 0.0], [0.0; 4], Velocity::Difference, 1).is_err());
        assert!(Sensors::new([0.0; 4], [0.0, 0.0, 0.0, 0.1], Velocity::Difference, 1).is_err());
        assert!(Sensors::new([0.0, 0.1, 0.0, 0.0], [0.0; 4], Velocity::Measured, 1).is_ok());
        assert!(Sensors::new([-1.0, 0.0, 0.0, 0.0], [0.0; 4], Velocity::Measured, 1).is_err());
    }

    #[test]
    fn noise_is_seeded_and_has_the_stated_moments() {
        let s = Sensors::new([1e-3, 2e-2, 0.0, 5e-3], [0.0; 4], Velocity::Measured, 42).unwrap();
        let a = s.noise_samples(50_000);
        assert_eq!(a, s.noise_samples(50_000));
        let other = Sensors { seed: 43, ..s }.noise_samples(10);
        assert_ne!(a[..10], other[..]);
        // a zero σ gives exactly zero noise in its channel
        assert!(a.iter().all(|w| w[2] == 0.0));
        // mean within 5 standard errors σ/√n; std within 5·σ/√(2n)
        let n = a.len() as f64;
        for (i, &sigma) in s.noise.iter().enumerate() {
            if sigma == 0.0 {
                continue;
            }
            let mean = a.iter().map(|w| w[i]).sum::<f64>() / n;
            let var = a.iter().map(|w| (w[i] - mean).powi(2)).sum::<f64>() / (n - 1.0);
            assert!(mean.abs() < 5.0 * sigma / n.sqrt(), "{i}: mean {mean}");
            assert!(
                (var.sqrt() - sigma).abs() < 5.0 * sigma / (2.0 * n).sqrt(),
                "{i}"
            );
        }
    }
}
