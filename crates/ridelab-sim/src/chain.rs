//! The command path between the controller and the actuator (docs/model.md §8):
//! saturation, rate limit and delay, in this order, per lane.
//!
//! ```text
//! s_k = clamp(c_k, −F_max, F_max)                       force_limit  F_max (N)
//! r_k = clamp(s_k, r_{k−1} − R·Ts, r_{k−1} + R·Ts)      rate_limit   R (N/s),  r_{−1} = 0
//! ū_k = r_{k−D} for k ≥ D, 0 for k < D                  delay_samples D
//! ```
//!
//! With `F_max = R = ∞` and `D = 0` (the defaults) `ū_k = c_k` exactly, and the stage
//! is skipped altogether.

// Lane and matrix loops index several arrays by one index: clearest as index loops.
#![allow(clippy::needless_range_loop)]

/// Limits and delay of the command path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CommandPath {
    /// Saturation `F_max` (N), > 0; `∞` for none.
    pub force_limit: f64,
    /// Rate limit `R` (N/s), > 0; `∞` for none.
    pub rate_limit: f64,
    /// Delay `D` in samples.
    pub delay_samples: usize,
}

impl Default for CommandPath {
    fn default() -> Self {
        Self::IDEAL
    }
}

/// Why a command path was rejected.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum CommandPathError {
    /// `force_limit` is not > 0 (or NaN).
    #[error("force_limit must be > 0 N (inf for none), got {0}")]
    ForceLimit(f64),
    /// `rate_limit` is not > 0 (or NaN).
    #[error("rate_limit must be > 0 N/s (inf for none), got {0}")]
    RateLimit(f64),
}

impl CommandPath {
    /// No limits, no delay.
    pub const IDEAL: Self = Self {
        force_limit: f64::INFINITY,
        rate_limit: f64::INFINITY,
        delay_samples: 0,
    };

    /// Validate the limits (`> 0`, `∞` allowed).
    pub fn new(
        force_limit: f64,
        rate_limit: f64,
        delay_samples: usize,
    ) -> Result<Self, CommandPathError> {
        if force_limit.is_nan() || force_limit <= 0.0 {
            return Err(CommandPathError::ForceLimit(force_limit));
        }
        if rate_limit.is_nan() || rate_limit <= 0.0 {
            return Err(CommandPathError::RateLimit(rate_limit));
        }
        Ok(Self {
            force_limit,
            rate_limit,
            delay_samples,
        })
    }

    /// Whether the path changes anything.
    pub fn is_ideal(&self) -> bool {
        *self == Self::IDEAL
    }
}

/// The per-lane state of the path during one run: `r_{k−1}` and the delay line.
#[derive(Clone, Debug)]
pub(crate) struct PathLanes<const L: usize> {
    path: CommandPath,
    /// `±R·Ts` (N).
    step: f64,
    prev: [f64; L],
    /// `ring[j]`: the rate-limited value `D` samples old once written; all zero first.
    ring: Vec<[f64; L]>,
    head: usize,
}

impl<const L: usize> PathLanes<L> {
    pub(crate) fn new(path: CommandPath, ts: f64) -> Self {
        Self {
            path,
            step: path.rate_limit * ts,
            prev: [0.0; L],
            ring: vec![[0.0; L]; path.delay_samples],
            head: 0,
        }
    }

    /// `ū_k` of every lane from the controllers' outputs `c`.
    #[inline(always)]
    pub(crate) fn apply(&mut self, c: &[f64; L]) -> [f64; L] {
        let fmax = self.path.force_limit;
        let mut r = [0.0; L];
        for l in 0..L {
            let s = c[l].clamp(-fmax, fmax);
            // clamp panics on NaN bounds; they are finite or ±∞ here (prev is finite or
            // the lane diverged and is discarded)
            let (lo, hi) = (self.prev[l] - self.step, self.prev[l] + self.step);
            r[l] = if s < lo {
                lo
            } else if s > hi {
                hi
            } else {
                s
            };
        }
        self.prev = r;
        if self.ring.is_empty() {
            return r;
        }
        let out = self.ring[self.head];
        self.ring[self.head] = r;
        self.head = (self.head + 1) % self.ring.len();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(path: CommandPath, ts: f64, c: &[f64]) -> Vec<f64> {
        let mut p = PathLanes::<1>::new(path, ts);
        c.iter().map(|&v| p.apply(&[v])[0]).collect()
    }

    #[test]
    fn ideal_path_is_the_identity() {
        let c = [1.0, -3.5, 1e9, -0.0, 7.0];
        assert_eq!(run(CommandPath::IDEAL, 1e-3, &c), c);
    }

    #[test]
    fn saturation_clamps() {
        let p = CommandPath::new(2.0, f64::INFINITY, 0).unwrap();
        assert_eq!(
            run(p, 1e-3, &[1.0, 3.0, -5.0, -2.0, 2.0]),
            [1.0, 2.0, -2.0, -2.0, 2.0]
        );
    }

    #[test]
    fn rate_limit_by_hand() {
        // R·Ts = 100 N/s · 0.01 s = 1 N per sample, from r_{−1} = 0
        let p = CommandPath::new(f64::INFINITY, 100.0, 0).unwrap();
        assert_eq!(
            run(p, 0.01, &[5.0, 5.0, 1.5, -3.0, -3.0, -3.0, -3.0]),
            [1.0, 2.0, 1.5, 0.5, -0.5, -1.5, -2.5]
        );
    }

    #[test]
    fn saturation_then_rate_limit_then_delay() {
        // F_max = 3, R·Ts = 2, D = 2: s = [3, 3, −3, 1], r = [2, 3, 1, 1], ū = [0, 0, 2, 3]
        let p = CommandPath::new(3.0, 200.0, 2).unwrap();
        assert_eq!(run(p, 0.01, &[10.0, 4.0, -9.0, 1.0]), [0.0, 0.0, 2.0, 3.0]);
    }

    #[test]
    fn delay_shifts_by_exactly_d_samples() {
        let c: Vec<f64> = (0..20).map(|k| (k as f64 * 0.7).sin()).collect();
        for d in 0..5 {
            let p = CommandPath::new(f64::INFINITY, f64::INFINITY, d).unwrap();
            let u = run(p, 1e-3, &c);
            for k in 0..c.len() {
                assert_eq!(u[k], if k < d { 0.0 } else { c[k - d] }, "D={d} k={k}");
            }
        }
    }

    #[test]
    fn rejects_non_positive_limits() {
        assert!(CommandPath::new(0.0, 1.0, 0).is_err());
        assert!(CommandPath::new(1.0, -1.0, 0).is_err());
        assert!(CommandPath::new(f64::NAN, 1.0, 0).is_err());
    }
}
