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
//!
//! # Delayed signals
//!
//! [`Delayed`] is a signal seen a fixed time later: `y_τ(t) = y(t − τ)`, `ẏ_τ(t) = ẏ(t − τ)`
//! with the delay `τ` in s, finite and `≥ 0` (the half car's rear road,
//! `yr(t) = y0(t − τ)`, `τ = (a + b)/V`, docs/model.md §14). Its breakpoints are those of
//! `y` shifted by `τ`, `B_i = b_i + τ` (rounded to the nearest `f64`), and between two of
//! them it is `y`'s piece with its origin moved from `t_ref` to `t_ref + τ`:
//!
//! ```text
//! y_τ(t) = c0 + c1·σ + Σ_i [ a_i·cos(ω_i σ) + b_i·sin(ω_i σ) ],   σ = t − (t_ref + τ) = (t − τ) − t_ref
//! ```
//!
//! — the same coefficients and frequencies (no harmonic phase changes), so the closed form
//! stays exact. `y` is evaluated at `t − τ`, so for `t < τ` at negative times: every
//! signal must be defined there (each road is, see [`crate::road`]).
//!
//! Rounding: `t − τ` and `b + τ` are rounded, so within a few ulps of a breakpoint the
//! computed `t − τ` may fall on the other side of `b` than `t` falls of `B`. [`Delayed`]
//! then evaluates `y` at the nearest time on the correct side (at `b` itself when
//! `t = B`), so that it is right-continuous at its own breakpoints and consistent with
//! [`Signal::next_breakpoint`]; elsewhere it evaluates `y` at `t − τ` exactly as
//! rounded. A delay of 0 is the inner signal bit for bit.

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
    /// An owned copy of this signal, the same function of time to the bit, that can be
    /// kept and shared across threads — for a consumer that must evaluate the signal
    /// again later (ridelab-sim regenerates a long run's inputs block by block). `None`
    /// (the default) when the signal cannot make one: the consumer then evaluates it
    /// once, while it is borrowed.
    fn to_owned_signal(&self) -> Option<alloc::boxed::Box<dyn Signal + Send + Sync>> {
        None
    }
}

/// A shared reference to a signal is the signal (so that [`Delayed`] can borrow one).
impl<S: Signal + ?Sized> Signal for &S {
    #[inline]
    fn piece(&self, t: f64) -> Piece<'_> {
        (**self).piece(t)
    }
    #[inline]
    fn next_breakpoint(&self, t: f64) -> Option<f64> {
        (**self).next_breakpoint(t)
    }
    #[inline]
    fn value(&self, t: f64) -> f64 {
        (**self).value(t)
    }
    #[inline]
    fn rate(&self, t: f64) -> f64 {
        (**self).rate(t)
    }
    fn to_owned_signal(&self) -> Option<alloc::boxed::Box<dyn Signal + Send + Sync>> {
        (**self).to_owned_signal()
    }
}

/// The signal `inner` delayed by `delay = τ` (s): `y_τ(t) = inner(t − τ)` (see the module
/// docs). `S` may be a signal or a reference to one (`Delayed<&Road>`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Delayed<S> {
    inner: S,
    delay: f64,
}

impl<S: Signal> Delayed<S> {
    /// `inner` delayed by `delay` (s), finite and `≥ 0` (else an error naming `delay`;
    /// `-0.0` is taken as `0`).
    pub fn new(inner: S, delay: f64) -> Result<Self, crate::ModelError> {
        crate::non_negative("delay", delay)?;
        Ok(Self {
            inner,
            // -0.0 + 0.0 = +0.0: a zero delay is +0.0
            delay: delay + 0.0,
        })
    }

    /// The delay `τ` (s).
    pub fn delay(&self) -> f64 {
        self.delay
    }

    /// The undelayed signal.
    pub fn inner(&self) -> &S {
        &self.inner
    }

    /// The undelayed signal, by value.
    pub fn into_inner(self) -> S {
        self.inner
    }

    /// An inner time shifted to the delayed signal's time: `b + τ` (`b` itself, with its
    /// sign of zero, when `τ = 0`).
    #[inline]
    fn shift(&self, b: f64) -> f64 {
        if self.delay == 0.0 {
            b
        } else {
            b + self.delay
        }
    }

    /// `(u, b)`: the inner time `u ≈ t − τ` at which to evaluate the inner signal for the
    /// delayed one at `t`, and the inner breakpoint `b` whose shift is the delayed
    /// signal's first breakpoint strictly after `t`.
    ///
    /// `u` is `t − τ` as rounded unless an inner breakpoint `b` lies within a few ulps of
    /// it: then `u` is put on the side of `b` that `t` is of `b + τ` (and is `b` itself
    /// when `t = b + τ`), so that the piece, value and rate at `t` are those of the
    /// interval `[B_j, B_{j+1})` that contains `t`.
    #[inline]
    fn locate(&self, t: f64) -> (f64, Option<f64>) {
        let d = self.delay;
        if d == 0.0 {
            return (t, self.inner.next_breakpoint(t));
        }
        let u = t - d;
        // Outside [u − slack, u + slack] an inner breakpoint's shift b + τ is on the same
        // side of t as b is of u: |fl(t − τ) − (t − τ)| ≤ ε(|t| + τ) and the shift's own
        // rounding is as small (ε = 2⁻⁵³; the slack is 8ε(|t| + τ)).
        let slack = 4.0 * f64::EPSILON * (t.abs() + d);
        let mut next = self.inner.next_breakpoint(u - slack);
        match next {
            None => return (u, None),
            Some(b) if b > u + slack => return (u, next),
            Some(_) => {}
        }
        // An inner breakpoint near u: walk the breakpoints whose shift is not after t.
        let mut prev = None;
        while let Some(b) = next {
            if self.shift(b) > t {
                break;
            }
            prev = Some(b);
            next = self.inner.next_breakpoint(b);
        }
        let u = match (prev, next) {
            (Some(bp), _) if self.shift(bp) == t || u < bp => bp,
            (_, Some(bn)) if u >= bn => bn.next_down(),
            _ => u,
        };
        (u, next)
    }
}

impl<S: Signal> Signal for Delayed<S> {
    #[inline]
    fn piece(&self, t: f64) -> Piece<'_> {
        let p = self.inner.piece(self.locate(t).0);
        Piece {
            origin: self.shift(p.origin),
            ..p
        }
    }

    #[inline]
    fn next_breakpoint(&self, t: f64) -> Option<f64> {
        self.locate(t).1.map(|b| self.shift(b))
    }

    #[inline]
    fn value(&self, t: f64) -> f64 {
        self.inner.value(self.locate(t).0)
    }

    #[inline]
    fn rate(&self, t: f64) -> f64 {
        self.inner.rate(self.locate(t).0)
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
