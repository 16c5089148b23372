//! Scalar excitation signals known in closed form between breakpoints.
//!
//! A [`Signal`] `y(t)` (a road height in m, a force in N) is piecewise smooth. Between two
//! consecutive *breakpoints* it is a [`Piece`]:
//!
//! ```text
//! y(t) = c0 + c1·τ + Σ_i [ a_i·cos(ω_i τ) + b_i·sin(ω_i τ) ],     τ = t − t_ref
//! ẏ(t) = c1 + Σ_i ω_i [ b_i·cos(ω_i τ) − a_i·sin(ω_i τ) ]
//! ```
//!
//! This is the form for which a linear plant driven by the signal can be integrated
//! exactly (see `ridelab-sim`). Pieces are right-continuous: at a breakpoint the piece
//! that starts there applies. The derivative is that of the piece, so a step has
//! `ẏ = 0` everywhere (no impulse).

/// One harmonic term `a·cos(ωτ) + b·sin(ωτ)` of a [`Piece`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Harmonic {
    /// Angular frequency `ω` (rad/s), > 0.
    pub omega: f64,
    /// Cosine coefficient `a` (unit of the signal).
    pub cos: f64,
    /// Sine coefficient `b` (unit of the signal).
    pub sin: f64,
}

/// The closed form of a signal on one smooth piece (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Piece<'a> {
    /// Reference time `t_ref` (s).
    pub origin: f64,
    /// Constant term `c0` (unit of the signal).
    pub offset: f64,
    /// Slope `c1` (unit per second).
    pub slope: f64,
    /// Harmonic terms.
    pub harmonics: &'a [Harmonic],
}

impl Piece<'_> {
    /// A constant piece.
    pub const fn constant(value: f64) -> Self {
        Piece {
            origin: 0.0,
            offset: value,
            slope: 0.0,
            harmonics: &[],
        }
    }

    /// `y(t)`.
    #[inline]
    pub fn value(&self, t: f64) -> f64 {
        let tau = t - self.origin;
        let mut y = self.offset + self.slope * tau;
        for h in self.harmonics {
            let (s, c) = sin_cos(h.omega * tau);
            y += h.cos * c + h.sin * s;
        }
        y
    }

    /// `ẏ(t)`.
    #[inline]
    pub fn derivative(&self, t: f64) -> f64 {
        let tau = t - self.origin;
        let mut y = self.slope;
        for h in self.harmonics {
            let (s, c) = sin_cos(h.omega * tau);
            y += h.omega * (h.sin * c - h.cos * s);
        }
        y
    }
}

/// The closed form of `a·sin(2π·f·t)` (amplitude `a` finite, frequency `f` ≥ 0 Hz):
/// one harmonic, shared by the sine road and the sine disturbance.
pub fn sine_harmonic(amplitude: f64, frequency: f64) -> Result<[Harmonic; 1], crate::ModelError> {
    crate::finite("amplitude", amplitude)?;
    crate::non_negative("frequency", frequency)?;
    Ok([Harmonic {
        omega: 2.0 * core::f64::consts::PI * frequency,
        cos: 0.0,
        sin: amplitude,
    }])
}

/// The piece of a sine of `frequency` (Hz) with closed form `harmonic` (one piece for
/// all time; a constant 0 at frequency 0).
pub fn sine_piece(frequency: f64, harmonic: &[Harmonic; 1]) -> Piece<'_> {
    if frequency == 0.0 {
        Piece::constant(0.0)
    } else {
        Piece {
            origin: 0.0,
            offset: 0.0,
            slope: 0.0,
            harmonics: harmonic,
        }
    }
}

/// `(sin x, cos x)` by `libm` (the same digits with or without `std`).
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// A piecewise closed-form scalar signal of time.
pub trait Signal {
    /// The piece that holds on `[t, next_breakpoint(t))` (right-continuous).
    fn piece(&self, t: f64) -> Piece<'_>;
    /// The first breakpoint strictly after `t` (s), if any.
    fn next_breakpoint(&self, t: f64) -> Option<f64>;
    /// `y(t)`.
    fn value(&self, t: f64) -> f64 {
        self.piece(t).value(t)
    }
    /// `ẏ(t)`, right-continuous.
    fn rate(&self, t: f64) -> f64 {
        self.piece(t).derivative(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn piece_value_and_derivative() {
        let h = [Harmonic {
            omega: 3.0,
            cos: 0.5,
            sin: -2.0,
        }];
        let p = Piece {
            origin: 1.0,
            offset: 0.25,
            slope: 4.0,
            harmonics: &h,
        };
        let t = 1.7;
        let tau: f64 = 0.7;
        let y = 0.25 + 4.0 * tau + 0.5 * (3.0 * tau).cos() - 2.0 * (3.0 * tau).sin();
        let dy = 4.0 - 1.5 * (3.0 * tau).sin() - 6.0 * (3.0 * tau).cos();
        assert!((p.value(t) - y).abs() < 1e-14);
        assert!((p.derivative(t) - dy).abs() < 1e-13);
        // central difference agrees with the analytic derivative
        let e = 1e-6;
        let fd = (p.value(t + e) - p.value(t - e)) / (2.0 * e);
        assert!((fd - dy).abs() < 1e-7);
    }
}
