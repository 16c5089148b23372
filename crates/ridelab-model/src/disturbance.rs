//! Disturbance force added to the control signal (paper §IV, docs/model.md §1).
//!
//! `d(t) = D·sin(2π·f·t)` (N), default `D = 1 N`, `f = 1 Hz`; or none. It acts on every
//! controller, the passive car included.

use crate::signal::{sine_harmonic, sine_piece};
use crate::{Harmonic, ModelError, Piece, Signal};

/// A disturbance force signal `d(t)` (N).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Disturbance {
    /// `d = 0`.
    None,
    /// `d = amplitude·sin(2π·frequency·t)`.
    Sine {
        /// Amplitude `D` (N).
        amplitude: f64,
        /// Frequency `f` (Hz).
        frequency: f64,
        /// The harmonic of the closed form (derived).
        harmonic: [Harmonic; 1],
    },
}

impl Disturbance {
    /// The paper's 1 N, 1 Hz sine.
    pub fn paper() -> Self {
        Self::sine(1.0, 1.0).expect("valid constants")
    }

    /// `amplitude·sin(2π·frequency·t)`, amplitude (N) finite, frequency (Hz) ≥ 0.
    pub fn sine(amplitude: f64, frequency: f64) -> Result<Self, ModelError> {
        Ok(Self::Sine {
            amplitude,
            frequency,
            harmonic: sine_harmonic(amplitude, frequency)?,
        })
    }

    /// A bound `D` (N) on `|d(t)|`: the amplitude's magnitude.
    pub fn bound(&self) -> f64 {
        match self {
            Self::None => 0.0,
            Self::Sine {
                amplitude,
                frequency,
                ..
            } => {
                if *frequency == 0.0 {
                    0.0
                } else {
                    amplitude.abs()
                }
            }
        }
    }
}

impl Signal for Disturbance {
    fn piece(&self, _t: f64) -> Piece<'_> {
        match self {
            Self::None => Piece::constant(0.0),
            Self::Sine {
                frequency,
                harmonic,
                ..
            } => sine_piece(*frequency, harmonic),
        }
    }

    fn next_breakpoint(&self, _t: f64) -> Option<f64> {
        None
    }

    fn to_owned_signal(&self) -> Option<alloc::boxed::Box<dyn Signal + Send + Sync>> {
        Some(alloc::boxed::Box::new(*self))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_disturbance() {
        let d = Disturbance::paper();
        assert_eq!(d.value(0.0), 0.0);
        assert!((d.value(0.25) - 1.0).abs() < 1e-15);
        assert!((d.value(0.75) + 1.0).abs() < 1e-15);
        assert!((d.rate(0.0) - 2.0 * core::f64::consts::PI).abs() < 1e-14);
        assert_eq!(d.bound(), 1.0);
        assert_eq!(Disturbance::None.value(0.3), 0.0);
    }
}
