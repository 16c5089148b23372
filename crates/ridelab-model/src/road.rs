//! Road profiles `y0(t)` (m) and their rates `ẏ0(t)` (m/s) (docs/model.md §2).
//!
//! | kind | `y0(t)` | breakpoints |
//! |---|---|---|
//! | [`Road::Flat`] | `0` | — |
//! | [`Road::Bump`] | `h/2·(1 − cos(2π(t − t0)/L))` on `[t0, t0 + L]`, else 0 | `t0`, `t0 + L` |
//! | [`Road::Sine`] | `a·sin(2πft)` | — |
//! | [`Road::Step`] | `h` for `t ≥ t0`, else 0 (`ẏ0 = 0` everywhere) | `t0` |
//! | [`Road::Table`] | linear between knots, constant outside (files are read by the CLI crate) | every knot |
//! | [`Road::Iso8608`] | random profile of an ISO 8608 class, see [`Iso8608`] | — |
//!
//! Rates are right-continuous: on `[t_j, t_{j+1})` a table's rate is the slope of
//! segment `j`, and 0 outside the knots' span.
//!
//! Every kind is defined at negative times too, by the same formulas (docs/model.md §14:
//! the half car's rear road [`Delayed`](crate::Delayed) by `τ` evaluates `y0(t − τ)`,
//! negative for `t < τ`): `flat` 0; a bump or a step 0 before its start; a table its first
//! height before its first knot (with rate 0); `sine` and `iso8608` their formulas.

use alloc::{format, vec::Vec};

use crate::signal::{sine_harmonic, sine_piece};
use crate::{finite, non_negative, positive, Harmonic, ModelError, Piece, Signal};

/// A cosine bump of height `h` (m), starting at `t0` (s), of duration `L` (s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bump {
    height: f64,
    start: f64,
    length: f64,
    harmonic: [Harmonic; 1],
}

impl Bump {
    /// The default of docs/model.md §2: `h = 0.02 m`, `t0 = 1 s`, `L = 0.25 s`.
    pub fn paper() -> Self {
        Self::new(0.02, 1.0, 0.25).expect("valid constants")
    }

    /// A bump; `height` finite, `start` ≥ 0, `length` > 0.
    pub fn new(height: f64, start: f64, length: f64) -> Result<Self, ModelError> {
        finite("height", height)?;
        non_negative("start", start)?;
        positive("length", length)?;
        Ok(Self {
            height,
            start,
            length,
            harmonic: [Harmonic {
                omega: 2.0 * core::f64::consts::PI / length,
                cos: -height / 2.0,
                sin: 0.0,
            }],
        })
    }

    /// `(height, start, length)` in (m, s, s).
    pub fn params(&self) -> (f64, f64, f64) {
        (self.height, self.start, self.length)
    }
}

/// A tabulated road: knots `(t_j, y_j)` with strictly increasing times.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    times: Vec<f64>,
    heights: Vec<f64>,
}

impl Table {
    /// A table from knots; at least two, finite, with strictly increasing times.
    pub fn new(times: Vec<f64>, heights: Vec<f64>) -> Result<Self, ModelError> {
        if times.len() != heights.len() {
            return Err(ModelError::Table(format!(
                "{} times but {} heights",
                times.len(),
                heights.len()
            )));
        }
        if times.len() < 2 {
            return Err(ModelError::Table(format!(
                "a table road needs at least two rows, found {}",
                times.len()
            )));
        }
        for (j, (&t, &y)) in times.iter().zip(&heights).enumerate() {
            if !t.is_finite() || !y.is_finite() {
                return Err(ModelError::Table(format!("row {} is not finite", j + 1)));
            }
            if j > 0 && t <= times[j - 1] {
                return Err(ModelError::Table(format!(
                    "row {}: time {t} is not greater than the previous time {}",
                    j + 1,
                    times[j - 1]
                )));
            }
        }
        Ok(Self { times, heights })
    }

    /// Knot times (s).
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Knot heights (m).
    pub fn heights(&self) -> &[f64] {
        &self.heights
    }
}

/// ISO 8608 road roughness class.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IsoClass {
    /// Very good.
    A,
    /// Good.
    B,
    /// Average.
    C,
    /// Poor.
    D,
    /// Very poor.
    E,
    /// Class F.
    F,
    /// Class G.
    G,
    /// Class H.
    H,
}

impl IsoClass {
    /// The class's geometric-mean displacement PSD at `n0 = 0.1 cycle/m`:
    /// `Gd(n0) = 16·4^k·10⁻⁶ m³` for class index `k` (A = 0 … H = 7).
    pub fn gd_n0(self) -> f64 {
        16e-6 * libm::pow(4.0, self as u8 as f64)
    }

    /// Parse `"A"` … `"H"` (case-insensitive).
    pub fn parse(s: &str) -> Option<Self> {
        Some(match s.to_ascii_uppercase().as_str() {
            "A" => Self::A,
            "B" => Self::B,
            "C" => Self::C,
            "D" => Self::D,
            "E" => Self::E,
            "F" => Self::F,
            "G" => Self::G,
            "H" => Self::H,
            _ => return None,
        })
    }
}

/// Settings of an ISO 8608 random road.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IsoSettings {
    /// Roughness class.
    pub class: IsoClass,
    /// Vehicle speed `v` (m/s), > 0.
    pub speed: f64,
    /// Seed of the phase generator (SplitMix64).
    pub seed: u64,
    /// Number of cosines `N`, ≥ 1.
    pub harmonics: usize,
    /// Lowest spatial frequency `n_min` (cycle/m), > 0.
    pub min_spatial_frequency: f64,
    /// Highest spatial frequency `n_max` (cycle/m), > `n_min`.
    pub max_spatial_frequency: f64,
}

impl Default for IsoSettings {
    fn default() -> Self {
        Self {
            class: IsoClass::C,
            speed: 20.0,
            seed: 1,
            harmonics: 200,
            min_spatial_frequency: 0.011,
            max_spatial_frequency: 2.83,
        }
    }
}

/// An ISO 8608 random road as a sum of cosines with random phases.
///
/// With waviness `w = 2` the displacement PSD is `Gd(n) = Gd(n0)·(n/n0)^−2`,
/// `n0 = 0.1 cycle/m`. The band `[n_min, n_max]` is cut into `N` equal cells of width
/// `Δn`, centred at `n_i`; then
///
/// ```text
/// y0(t) = Σ_i A_i·cos(2π·n_i·v·t + φ_i),    A_i = sqrt(2·Gd(n_i)·Δn)
/// ```
///
/// so the profile's variance is `Σ A_i²/2 ≈ ∫ Gd(n) dn` over the band. The phases `φ_i`
/// are uniform on `[0, 2π)`, drawn from SplitMix64 seeded with `seed`: the same seed
/// gives the same road on every machine.
#[derive(Clone, Debug, PartialEq)]
pub struct Iso8608 {
    settings: IsoSettings,
    harmonics: Vec<Harmonic>,
}

impl Iso8608 {
    /// Generate the road.
    pub fn new(settings: IsoSettings) -> Result<Self, ModelError> {
        positive("speed", settings.speed)?;
        positive("min_spatial_frequency", settings.min_spatial_frequency)?;
        positive("max_spatial_frequency", settings.max_spatial_frequency)?;
        if settings.max_spatial_frequency <= settings.min_spatial_frequency {
            return Err(ModelError::NotPositive(
                "max_spatial_frequency - min_spatial_frequency",
            ));
        }
        if settings.harmonics == 0 {
            return Err(ModelError::NotPositive("harmonics"));
        }
        let n = settings.harmonics;
        let dn = (settings.max_spatial_frequency - settings.min_spatial_frequency) / n as f64;
        let gd0 = settings.class.gd_n0();
        let mut rng = SplitMix64(settings.seed);
        let harmonics = (0..n)
            .map(|i| {
                let ni = settings.min_spatial_frequency + (i as f64 + 0.5) * dn;
                let r = 0.1 / ni;
                let gd = gd0 * r * r; // Gd(n0)·(n/n0)^−2
                let amp = libm::sqrt(2.0 * gd * dn);
                let phase = 2.0 * core::f64::consts::PI * rng.next_f64();
                let (s, c) = libm::sincos(phase);
                // A cos(ωt + φ) = A cos φ cos ωt − A sin φ sin ωt
                Harmonic {
                    omega: 2.0 * core::f64::consts::PI * ni * settings.speed,
                    cos: amp * c,
                    sin: -amp * s,
                }
            })
            .collect();
        Ok(Self {
            settings,
            harmonics,
        })
    }

    /// The settings.
    pub fn settings(&self) -> &IsoSettings {
        &self.settings
    }

    /// The cosines of the profile.
    pub fn harmonics(&self) -> &[Harmonic] {
        &self.harmonics
    }
}

/// SplitMix64 (Steele, Lea, Flood 2014): a tiny, well-mixed 64-bit generator.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform on `[0, 1)` with 53 random bits.
    fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// A road profile.
#[derive(Clone, Debug, PartialEq)]
pub enum Road {
    /// `y0 = 0`.
    Flat,
    /// A cosine bump.
    Bump(Bump),
    /// `a·sin(2πft)`.
    Sine {
        /// Amplitude `a` (m).
        amplitude: f64,
        /// Frequency `f` (Hz).
        frequency: f64,
        /// The harmonic of the closed form (derived).
        harmonic: [Harmonic; 1],
    },
    /// A step of `height` (m) at `start` (s).
    Step {
        /// Height `h` (m).
        height: f64,
        /// Time of the step `t0` (s).
        start: f64,
    },
    /// A tabulated road.
    Table(Table),
    /// An ISO 8608 random road.
    Iso8608(Iso8608),
}

impl Road {
    /// `a·sin(2πft)` with amplitude (m) finite and frequency (Hz) ≥ 0.
    pub fn sine(amplitude: f64, frequency: f64) -> Result<Self, ModelError> {
        Ok(Self::Sine {
            amplitude,
            frequency,
            harmonic: sine_harmonic(amplitude, frequency)?,
        })
    }

    /// A step of `height` (m, finite) at `start` (s, ≥ 0).
    pub fn step(height: f64, start: f64) -> Result<Self, ModelError> {
        finite("height", height)?;
        non_negative("start", start)?;
        Ok(Self::Step { height, start })
    }
}

impl Signal for Road {
    fn piece(&self, t: f64) -> Piece<'_> {
        match self {
            Road::Flat => Piece::constant(0.0),
            Road::Bump(b) => {
                if t >= b.start && t < b.start + b.length {
                    Piece {
                        origin: b.start,
                        offset: b.height / 2.0,
                        slope: 0.0,
                        harmonics: &b.harmonic,
                    }
                } else {
                    Piece::constant(0.0)
                }
            }
            Road::Sine {
                frequency,
                harmonic,
                ..
            } => sine_piece(*frequency, harmonic),
            Road::Step { height, start } => {
                Piece::constant(if t >= *start { *height } else { 0.0 })
            }
            Road::Table(tab) => {
                let (ts, ys) = (&tab.times, &tab.heights);
                let last = ts.len() - 1;
                if t < ts[0] {
                    Piece::constant(ys[0])
                } else if t >= ts[last] {
                    Piece::constant(ys[last])
                } else {
                    // j with ts[j] <= t < ts[j+1]
                    let j = ts.partition_point(|&tj| tj <= t) - 1;
                    Piece {
                        origin: ts[j],
                        offset: ys[j],
                        slope: (ys[j + 1] - ys[j]) / (ts[j + 1] - ts[j]),
                        harmonics: &[],
                    }
                }
            }
            Road::Iso8608(r) => Piece {
                origin: 0.0,
                offset: 0.0,
                slope: 0.0,
                harmonics: &r.harmonics,
            },
        }
    }

    fn next_breakpoint(&self, t: f64) -> Option<f64> {
        match self {
            Road::Flat | Road::Sine { .. } | Road::Iso8608(_) => None,
            Road::Bump(b) => [b.start, b.start + b.length].into_iter().find(|&x| x > t),
            Road::Step { start, .. } => (*start > t).then_some(*start),
            Road::Table(tab) => {
                let i = tab.times.partition_point(|&tj| tj <= t);
                tab.times.get(i).copied()
            }
        }
    }

    fn value(&self, t: f64) -> f64 {
        match self {
            // exact at the knots, whatever the rounding of the slope
            Road::Table(tab) => {
                let ts = &tab.times;
                let i = ts.partition_point(|&tj| tj <= t);
                if i > 0 && ts[i - 1] == t {
                    tab.heights[i - 1]
                } else {
                    self.piece(t).value(t)
                }
            }
            _ => self.piece(t).value(t),
        }
    }

    fn to_owned_signal(&self) -> Option<alloc::boxed::Box<dyn Signal + Send + Sync>> {
        Some(alloc::boxed::Box::new(self.clone()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec;

    #[test]
    fn bump_shape() {
        let r = Road::Bump(Bump::paper());
        assert_eq!(r.value(0.999), 0.0);
        assert_eq!(r.value(1.0), 0.0);
        assert!((r.value(1.125) - 0.02).abs() < 1e-15);
        assert!(r.value(1.25).abs() < 1e-18);
        assert_eq!(r.value(2.0), 0.0);
        // ẏ0 = h/2·(2π/L)·sin(2π(t−t0)/L): max at quarter
        let peak = 0.01 * 2.0 * core::f64::consts::PI / 0.25;
        assert!((r.rate(1.0625) - peak).abs() < 1e-12);
        assert_eq!(r.next_breakpoint(0.0), Some(1.0));
        assert_eq!(r.next_breakpoint(1.0), Some(1.25));
        assert_eq!(r.next_breakpoint(1.25), None);
    }

    #[test]
    fn step_and_sine() {
        let s = Road::step(0.02, 1.0).unwrap();
        assert_eq!(s.value(0.9999), 0.0);
        assert_eq!(s.value(1.0), 0.02);
        assert_eq!(s.rate(1.0), 0.0);
        let w = Road::sine(0.01, 2.0).unwrap();
        assert!((w.value(0.125) - 0.01).abs() < 1e-16);
        assert!((w.rate(0.0) - 0.04 * core::f64::consts::PI).abs() < 1e-15);
    }

    #[test]
    fn table_interpolation_and_rate() {
        let t = Road::Table(Table::new(vec![1.0, 2.0, 4.0], vec![0.0, 0.1, -0.1]).unwrap());
        assert_eq!(t.value(0.0), 0.0);
        assert!((t.value(1.5) - 0.05).abs() < 1e-16);
        assert_eq!(t.value(2.0), 0.1);
        assert!((t.value(3.0) - 0.0).abs() < 1e-16);
        assert_eq!(t.value(5.0), -0.1);
        assert_eq!(t.rate(0.5), 0.0);
        assert!((t.rate(1.0) - 0.1).abs() < 1e-16);
        assert!((t.rate(2.0) + 0.1).abs() < 1e-16);
        assert_eq!(t.rate(4.0), 0.0);
        assert_eq!(t.next_breakpoint(0.0), Some(1.0));
        assert_eq!(t.next_breakpoint(2.0), Some(4.0));
        assert_eq!(t.next_breakpoint(4.0), None);
    }

    #[test]
    fn iso_road_variance_matches_psd_integral() {
        // Σ A_i²/2 = Σ Gd(n_i)Δn ≈ ∫ Gd(n0)(n0/n)² dn = Gd(n0)·n0²·(1/n_min − 1/n_max)
        let s = IsoSettings {
            harmonics: 4000,
            ..IsoSettings::default()
        };
        let r = Iso8608::new(s).unwrap();
        let var: f64 = r
            .harmonics()
            .iter()
            .map(|h| (h.cos * h.cos + h.sin * h.sin) / 2.0)
            .sum();
        let exact = IsoClass::C.gd_n0() * 0.01 * (1.0 / 0.011 - 1.0 / 2.83);
        // midpoint rule on a 1/n² integrand: relative error well under 1 %
        assert!((var / exact - 1.0).abs() < 1e-2, "{var} vs {exact}");
        // reproducible from the seed, different for another seed
        assert_eq!(Iso8608::new(s).unwrap(), r);
        let other = Iso8608::new(IsoSettings { seed: 2, ..s }).unwrap();
        assert_ne!(other.harmonics()[0], r.harmonics()[0]);
        assert_eq!(IsoClass::A.gd_n0(), 16e-6);
        assert_eq!(IsoClass::parse("h"), Some(IsoClass::H));
    }
}
