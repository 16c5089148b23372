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
//!
//! A semi-active damper ([`SemiActive`], docs/model.md §8.5) then maps the delayed command
//! to the nearest force it can give at the sample's relative velocity `v = ẏs − ẏus`:
//!
//! ```text
//! ū_k ← clamp(ū_k, min(a, b), max(a, b)),   a = −(c_min − bs)·v,   b = −(c_max − bs)·v
//! ```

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

/// A semi-active damper (docs/model.md §8.5): the suspension's damper, whose coefficient
/// the controller sets anywhere in `[c_min, c_max]` (N·s/m), the plant's `bs` being the
/// setting a zero command holds (`c_min ≤ bs ≤ c_max`). The command is a force beyond the
/// passive suspension's, as for an active actuator; the damper gives the achievable one
/// nearest to it, `−(c − bs)·v` for the relative velocity `v = ẏs − ẏus` (m/s) at the
/// sample, so the whole damper force `−c·v` only ever dissipates at the sample instants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SemiActive {
    /// `c_min − bs` (N·s/m), ≤ 0.
    below: f64,
    /// `c_max − bs` (N·s/m), ≥ 0.
    above: f64,
}

/// Why a semi-active damper was rejected.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum SemiActiveError {
    /// A coefficient is negative, NaN or infinite.
    #[error("damping_min and damping_max must be finite numbers >= 0 N·s/m, got {0} and {1}")]
    NotFinite(f64, f64),
    /// The passive setting `bs` lies outside `[c_min, c_max]`.
    #[error(
        "suspension_damping = {bs} N·s/m must lie in [damping_min, damping_max] = [{min}, {max}] \
         N·s/m: it is the setting a zero command holds (the passive car)"
    )]
    PassiveOutside {
        /// `bs` (N·s/m).
        bs: f64,
        /// `c_min` (N·s/m).
        min: f64,
        /// `c_max` (N·s/m).
        max: f64,
    },
}

impl SemiActive {
    /// The damper with coefficients in `[damping_min, damping_max]` (N·s/m) on a suspension
    /// whose passive damping is `bs` (N·s/m).
    pub fn new(damping_min: f64, damping_max: f64, bs: f64) -> Result<Self, SemiActiveError> {
        let ok = |c: f64| c.is_finite() && c >= 0.0;
        if !(ok(damping_min) && ok(damping_max)) {
            return Err(SemiActiveError::NotFinite(damping_min, damping_max));
        }
        if !(damping_min <= bs && bs <= damping_max) {
            return Err(SemiActiveError::PassiveOutside {
                bs,
                min: damping_min,
                max: damping_max,
            });
        }
        Ok(Self {
            below: damping_min - bs,
            above: damping_max - bs,
        })
    }

    /// The achievable force nearest to the command `u` (N) at relative velocity `v` (m/s).
    #[inline(always)]
    pub fn force(&self, u: f64, v: f64) -> f64 {
        let (a, b) = (-self.below * v, -self.above * v);
        let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
        // `max`/`min`, not `clamp` (which panics on NaN bounds: a diverged lane's v)
        u.max(lo).min(hi)
    }

    /// [`Self::force`] per lane, `v = ẏs − ẏus` from the state's velocities.
    #[inline(always)]
    pub(crate) fn apply<const L: usize>(
        &self,
        u: &[f64; L],
        ys_dot: &[f64; L],
        yus_dot: &[f64; L],
    ) -> [f64; L] {
        let mut f = [0.0; L];
        for l in 0..L {
            f[l] = self.force(u[l], ys_dot[l] - yus_dot[l]);
        }
        f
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

    /// Karnopp's clipped sky-hook, written from its definition (the semi-active damper's
    /// whole force `F_d = −c·v`): the sky-hook force `−c_sky·ẏs` when it dissipates and is
    /// within reach, else the nearest setting's, `c_min` when the wanted force would push.
    fn clipped_skyhook(c_sky: f64, ys_dot: f64, v: f64, cmin: f64, cmax: f64) -> f64 {
        if ys_dot * v > 0.0 {
            let c = (c_sky * ys_dot / v).clamp(cmin, cmax);
            -c * v
        } else {
            -cmin * v
        }
    }

    #[test]
    fn semi_active_gives_clipped_skyhook() {
        // the whole damper force is −bs·v + ū; a law commanding −c_sky·ẏs + bs·v (sky-hook
        // in place of the passive damper) must get Karnopp's clipped sky-hook
        let (bs, cmin, cmax) = (1500.0, 300.0, 4000.0);
        let d = SemiActive::new(cmin, cmax, bs).unwrap();
        let c_sky = 2500.0;
        for &ys_dot in &[-0.7, -0.1, 0.0, 0.05, 0.4] {
            for &yus_dot in &[-1.2, -0.3, 0.0, 0.02, 0.1, 0.9] {
                let v: f64 = ys_dot - yus_dot;
                let whole = -bs * v + d.force(-c_sky * ys_dot + bs * v, v);
                let want = clipped_skyhook(c_sky, ys_dot, v, cmin, cmax);
                assert!(
                    (whole - want).abs() <= 1e-12 * (1.0 + want.abs()),
                    "ẏs {ys_dot} ẏus {yus_dot}: {whole} vs {want}"
                );
                // and it dissipates
                assert!(whole * v <= 0.0);
            }
        }
    }

    #[test]
    fn semi_active_zero_command_is_the_passive_car() {
        let d = SemiActive::new(300.0, 4000.0, 1500.0).unwrap();
        for &v in &[-2.0, -1e-9, 0.0, 1e-9, 3.0] {
            assert_eq!(d.force(0.0, v), 0.0);
        }
        // at v = 0 no force is achievable
        assert_eq!(d.force(123.0, 0.0), 0.0);
        // the extremes: c_max and c_min
        assert_eq!(d.force(-1e9, 1.0), -2500.0);
        assert_eq!(d.force(1e9, 1.0), 1200.0);
    }

    #[test]
    fn semi_active_rejects_a_passive_setting_out_of_range() {
        assert!(matches!(
            SemiActive::new(300.0, 1000.0, 1500.0),
            Err(SemiActiveError::PassiveOutside { .. })
        ));
        assert!(SemiActive::new(-1.0, 1000.0, 0.0).is_err());
        assert!(SemiActive::new(0.0, f64::INFINITY, 0.0).is_err());
        assert!(SemiActive::new(1500.0, 1500.0, 1500.0).is_ok());
    }

    #[test]
    fn rejects_non_positive_limits() {
        assert!(CommandPath::new(0.0, 1.0, 0).is_err());
        assert!(CommandPath::new(1.0, -1.0, 0).is_err());
        assert!(CommandPath::new(f64::NAN, 1.0, 0).is_err());
    }
}
