//! Comfort indicators of ISO 2631-1 over a sampled weighted acceleration (docs/model.md §10).
//!
//! The input is `a_w(t_k)` (m/s²), `k = 0 … n−1`, the sprung acceleration weighted by
//! `Wk` (see `ridelab_model::iso2631`) and sampled every `Ts` (s). With
//! `N_w = round(1 s / Ts)` (at least 1) samples in one second:
//!
//! ```text
//! aw_rms       = sqrt( (1/n)·Σ_k a_w(t_k)² )                               m/s²
//! vdv          = ( Ts·Σ_k a_w(t_k)⁴ )^¼                                   m/s^1.75
//! mtvv         = max_{k ≥ N_w−1} sqrt( (1/N_w)·Σ_{i=k−N_w+1}^{k} a_w(t_i)² )   m/s²
//!                (= aw_rms when n < N_w: the rms over all samples)
//! crest_factor = max_k |a_w(t_k)| / aw_rms        (0 when aw_rms = 0)      –
//! ```
//!
//! Every indicator is 0 for no samples (`n = 0`). A NaN sample makes `aw_rms`, `vdv`,
//! `mtvv` and `crest_factor` NaN.
//!
//! # MTVV in O(n) without drift
//!
//! A running sum of squares updated by `+a_k² − a_{k−N_w}²` is O(n) but accumulates
//! rounding, and after a large burst leaves the window it subtracts two large numbers to
//! get a small one (catastrophic cancellation). Instead, the samples are cut into blocks
//! of `N_w`, and the window ending at offset `j` of a block is split into the tail of the
//! previous block and the head of the current one (van Herk / Gil–Werman):
//!
//! ```text
//! S(k) = Suf_prev[j+1] + Pre_cur[j],   Suf[i] = Σ_{m ≥ i} a_m² (within the block),
//!                                      Pre[j] = Σ_{m ≤ j} a_m² (within the block)
//! ```
//!
//! Both parts are sums of non-negative terms, each computed once per block by a single
//! pass (suffix sums backwards when a block is complete, prefix sums as samples arrive),
//! so every window sum has a relative error of at most about `N_w·ε` with no subtraction
//! at all, and the work is three additions per sample. One buffer of `N_w` values holds
//! the previous block's suffix sums, and is overwritten in place by the current block's
//! squares as the suffix values stop being needed (offset `j` frees slot `j`).
//!
//! The slice functions and [`ComfortAccumulator`] share this code and the order of every
//! sum, so they give the same values bit for bit. [`ComfortLanes`] is the same
//! accumulator for the lanes of a SIMD vector (the fitness-only loop's), every lane
//! doing the scalar operations in the scalar order: the same bits again (tested).

use crate::simd::{lanes_of, Vector};

/// `N_w = round(1 s / Ts)`, at least 1: the number of samples in the one-second MTVV
/// window for the sample time `ts` (s).
///
/// # Panics
/// If `ts` is not a finite number > 0.
pub fn window_len(ts: f64) -> usize {
    assert!(
        ts.is_finite() && ts > 0.0,
        "sample time must be a finite number > 0 s, got {ts}"
    );
    ((1.0 / ts).round() as usize).max(1)
}

/// `sqrt(Σ a² / n)` (m/s²) over all samples `a` (m/s²); 0 for no samples.
pub fn aw_rms(a: &[f64]) -> f64 {
    let mut s2 = 0.0;
    for &v in a {
        s2 += v * v;
    }
    rms_of(s2, a.len())
}

/// The vibration dose value `(Ts·Σ a⁴)^¼` (m/s^1.75) of the samples `a` (m/s²) taken
/// every `ts` (s); 0 for no samples.
pub fn vdv(a: &[f64], ts: f64) -> f64 {
    let mut s4 = 0.0;
    for &v in a {
        let v2 = v * v;
        s4 += v2 * v2;
    }
    fourth_root(ts * s4)
}

/// The maximum transient vibration value (m/s²): the largest rms of `a` (m/s²) over
/// `N_w` = [`window_len`]`(ts)` consecutive samples (ending at any `k ≥ N_w − 1`), or the
/// rms over all samples if there are fewer than `N_w`. O(n) time, `N_w` values of memory
/// (module docs).
///
/// # Panics
/// If `ts` is not a finite number > 0.
pub fn mtvv(a: &[f64], ts: f64) -> f64 {
    let nw = window_len(ts);
    if a.len() < nw {
        return aw_rms(a);
    }
    let mut w = WindowSums::new(nw, nw);
    for &v in a {
        w.push(v * v);
    }
    w.mtvv()
}

/// `max |a| / aw_rms(a)` (–) of the samples `a` (m/s²); 0 when `aw_rms` is 0.
pub fn crest_factor(a: &[f64]) -> f64 {
    let mut peak: f64 = 0.0;
    for &v in a {
        peak = peak.max(v.abs());
    }
    crest_of(peak, aw_rms(a))
}

/// The four comfort indicators of one signal (module docs). Equality is bit for bit
/// (so that "not computed", NaN, equals itself).
#[derive(Clone, Copy, Debug, Default)]
pub struct Comfort {
    /// Weighted r.m.s. acceleration (m/s²).
    pub aw_rms: f64,
    /// Vibration dose value (m/s^1.75).
    pub vdv: f64,
    /// Maximum transient vibration value, over 1 s windows (m/s²).
    pub mtvv: f64,
    /// Crest factor `max|a_w| / aw_rms` (–).
    pub crest_factor: f64,
}

impl PartialEq for Comfort {
    fn eq(&self, o: &Self) -> bool {
        let bits = |c: &Self| [c.aw_rms, c.vdv, c.mtvv, c.crest_factor].map(f64::to_bits);
        bits(self) == bits(o)
    }
}

impl Comfort {
    /// Not computed (the run had no comfort filter).
    pub const NAN: Self = Self {
        aw_rms: f64::NAN,
        vdv: f64::NAN,
        mtvv: f64::NAN,
        crest_factor: f64::NAN,
    };

    /// The indicators of the samples `a` (m/s²) taken every `ts` (s), by the slice
    /// functions.
    ///
    /// # Panics
    /// If `ts` is not a finite number > 0.
    pub fn from_samples(a: &[f64], ts: f64) -> Self {
        Self {
            aw_rms: aw_rms(a),
            vdv: vdv(a, ts),
            mtvv: mtvv(a, ts),
            crest_factor: crest_factor(a),
        }
    }
}

/// The comfort indicators computed one sample at a time: the same values, bit for bit,
/// as the slice functions over the samples pushed so far. Its only allocation is the MTVV
/// window buffer, which grows during the first `N_w` pushes to at most `min(n, N_w)`
/// values (so a tiny `Ts` with few samples costs no more than the samples) and is kept
/// by [`ComfortAccumulator::reset`].
#[derive(Clone, Debug)]
pub struct ComfortAccumulator {
    ts: f64,
    n: usize,
    sum2: f64,
    sum4: f64,
    peak: f64,
    window: WindowSums,
}

impl ComfortAccumulator {
    /// An empty accumulator for samples taken every `ts` (s).
    ///
    /// # Panics
    /// If `ts` is not a finite number > 0.
    pub fn new(ts: f64) -> Self {
        Self {
            ts,
            n: 0,
            sum2: 0.0,
            sum4: 0.0,
            peak: 0.0,
            window: WindowSums::new(window_len(ts), 0),
        }
    }

    /// Forget every sample (keeps the window's memory).
    pub fn reset(&mut self) {
        self.n = 0;
        self.sum2 = 0.0;
        self.sum4 = 0.0;
        self.peak = 0.0;
        self.window.reset();
    }

    /// Add the next sample `a_w(t_k)` (m/s²).
    #[inline]
    pub fn push(&mut self, a: f64) {
        let a2 = a * a;
        self.n += 1;
        self.sum2 += a2;
        self.sum4 += a2 * a2;
        self.peak = self.peak.max(a.abs());
        self.window.push(a2);
    }

    /// Number of samples pushed.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether no sample was pushed.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// `N_w`, the MTVV window (samples).
    pub fn window_len(&self) -> usize {
        self.window.state.nw
    }

    /// The indicators of the samples pushed so far (the accumulator can go on).
    pub fn finish(&self) -> Comfort {
        let w = &self.window.state;
        Comfort::of_sums(
            self.ts,
            self.n,
            w.nw,
            [self.sum2, self.sum4, self.peak, w.max],
        )
    }
}

impl Comfort {
    /// The indicators from `n` samples' sums, every `ts` (s): `[Σa², Σa⁴, max|a|, the
    /// largest sum over `nw` samples]` (the last read only if `n ≥ nw`).
    fn of_sums(ts: f64, n: usize, nw: usize, [sum2, sum4, peak, max]: [f64; 4]) -> Self {
        let rms = rms_of(sum2, n);
        Comfort {
            aw_rms: rms,
            vdv: fourth_root(ts * sum4),
            mtvv: if n < nw { rms } else { mtvv_of(max, nw) },
            crest_factor: crest_of(peak, rms),
        }
    }
}

/// [`ComfortAccumulator`] for the `V::W` lanes of a vector: each lane's sums, window
/// sums and maximum, with the window's bookkeeping (`j`, whether a block was seen)
/// shared by the lanes, which take their samples together. Its window buffer is the
/// caller's (`N_w` rows of `L` lanes, the vector's lanes at one offset of them), so that
/// a run allocates nothing.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ComfortLanes<V> {
    n: usize,
    sum2: V,
    sum4: V,
    peak: V,
    window: WindowState<V>,
}

impl<V: Vector> ComfortLanes<V> {
    /// An empty accumulator with windows of `nw` samples ([`window_len`]).
    #[inline(always)]
    pub(crate) fn new(nw: usize) -> Self {
        let zero = V::splat(0.0);
        Self {
            n: 0,
            sum2: zero,
            sum4: zero,
            peak: zero,
            window: WindowState::new(nw),
        }
    }

    /// Add the next samples `a` (m/s²) of the lanes `lane … lane + V::W` of `window` (at
    /// least `nw` rows): [`ComfortAccumulator::push`], lane by lane.
    #[inline(always)]
    pub(crate) fn push<const L: usize>(&mut self, a: V, window: &mut [[f64; L]], lane: usize) {
        let a2 = a * a;
        self.n += 1;
        self.sum2 = self.sum2 + a2;
        self.sum4 = self.sum4 + a2 * a2;
        // `f64::max(peak, |a|)`, for the finite `a` where the two differ from `peak`'s
        // maxpd only for a NaN `a` (whose sum of squares is NaN, and so every indicator)
        self.peak = a.abs().peak(self.peak);
        self.window.push(a2, &mut Rows { rows: window, lane });
    }

    /// Each lane's indicators of the samples pushed, taken every `ts` (s).
    #[inline(always)]
    pub(crate) fn finish(&self, ts: f64) -> [Comfort; 16] {
        let w = &self.window;
        let sums = lanes_of([self.sum2, self.sum4, self.peak, w.max]);
        sums.map(|s| Comfort::of_sums(ts, self.n, w.nw, s))
    }
}

fn rms_of(sum2: f64, n: usize) -> f64 {
    if n == 0 {
        0.0
    } else {
        (sum2 / n as f64).sqrt()
    }
}

/// `sqrt(max / nw)`: the MTVV of the largest window sum `max` of `nw` samples.
fn mtvv_of(max: f64, nw: usize) -> f64 {
    (max / nw as f64).sqrt()
}

fn fourth_root(x: f64) -> f64 {
    x.sqrt().sqrt()
}

fn crest_of(peak: f64, rms: f64) -> f64 {
    if rms == 0.0 {
        0.0
    } else {
        peak / rms
    }
}

/// The block algorithm of the window sums (module docs) for the lanes of `V`, which
/// take their samples together: the bookkeeping (`j`, whether a block was seen) and,
/// per lane, the current block's prefix sum and the largest window sum. The buffer is
/// apart ([`WindowSlots`]): the scalar accumulator's own, or rows of a bank's.
#[derive(Clone, Copy, Debug)]
struct WindowState<V> {
    nw: usize,
    /// Offset of the next sample in its block.
    j: usize,
    /// Sum of the current block's squares so far.
    prefix: V,
    /// Whether a whole block has been seen (windows can start in the previous block).
    primed: bool,
    /// Largest window sum so far (NaN once a window is NaN); −∞ before the first.
    max: V,
}

/// The `nw` slots of a window buffer: slots `> j` the previous block's suffix sums,
/// slots `< j` the current block's squares.
trait WindowSlots<V> {
    fn get(&self, i: usize) -> V;
    /// Slot `i` set to `v`; in the first block, `i` is the number of slots set so far.
    fn set(&mut self, i: usize, v: V);
}

impl<V: Vector> WindowState<V> {
    #[inline(always)]
    fn new(nw: usize) -> Self {
        Self {
            nw,
            j: 0,
            prefix: V::splat(0.0),
            primed: false,
            max: V::splat(f64::NEG_INFINITY),
        }
    }

    /// Add the next squares; returns the sums over the `nw` samples ending here, once
    /// there are `nw` samples.
    #[inline(always)]
    fn push(&mut self, a2: V, buf: &mut impl WindowSlots<V>) -> Option<V> {
        let j = self.j;
        self.prefix = self.prefix + a2;
        let sum = if j + 1 == self.nw {
            Some(self.prefix)
        } else if self.primed {
            Some(buf.get(j + 1) + self.prefix)
        } else {
            None
        };
        // (suffix sum j was last needed by offset j − 1)
        buf.set(j, a2);
        if let Some(s) = sum {
            self.max = s.larger_or_nan(self.max);
        }
        self.j += 1;
        if self.j == self.nw {
            // the block is complete: its squares become suffix sums, in place
            for i in (0..self.nw - 1).rev() {
                let v = buf.get(i) + buf.get(i + 1);
                buf.set(i, v);
            }
            self.j = 0;
            self.prefix = V::splat(0.0);
            self.primed = true;
        }
        sum
    }
}

/// The scalar accumulator's buffer: filled during the first block, growing
/// geometrically, never beyond `nw`.
#[derive(Clone, Debug)]
struct Grown {
    buf: Vec<f64>,
    nw: usize,
}

impl WindowSlots<f64> for Grown {
    #[inline]
    fn get(&self, i: usize) -> f64 {
        self.buf[i]
    }
    #[inline]
    fn set(&mut self, i: usize, v: f64) {
        if i < self.buf.len() {
            self.buf[i] = v;
        } else {
            // first block: buf.len() == i
            if self.buf.len() == self.buf.capacity() {
                let len = self.buf.len();
                self.buf.reserve_exact(len.max(256).min(self.nw - len));
            }
            self.buf.push(v);
        }
    }
}

/// Lanes `lane … lane + V::W` of a bank's window rows.
struct Rows<'w, const L: usize> {
    rows: &'w mut [[f64; L]],
    lane: usize,
}

impl<V: Vector, const L: usize> WindowSlots<V> for Rows<'_, L> {
    #[inline(always)]
    fn get(&self, i: usize) -> V {
        V::load(&self.rows[i][self.lane..])
    }
    #[inline(always)]
    fn set(&mut self, i: usize, v: V) {
        v.store(&mut self.rows[i][self.lane..]);
    }
}

/// Sums of squares over every window of `nw` consecutive samples, by blocks (module
/// docs), and their maximum.
#[derive(Clone, Debug)]
struct WindowSums {
    state: WindowState<f64>,
    buf: Grown,
}

impl WindowSums {
    /// Window of `nw` samples, memory reserved for `capacity` of them (≤ `nw`).
    fn new(nw: usize, capacity: usize) -> Self {
        Self {
            state: WindowState::new(nw),
            buf: Grown {
                buf: Vec::with_capacity(capacity.min(nw)),
                nw,
            },
        }
    }

    fn reset(&mut self) {
        self.buf.buf.clear();
        self.state = WindowState::new(self.state.nw);
    }

    /// Add the next square; returns the sum over the `nw` samples ending here, once there
    /// are `nw` samples.
    #[inline]
    fn push(&mut self, a2: f64) -> Option<f64> {
        self.state.push(a2, &mut self.buf)
    }

    /// `sqrt(max window sum / nw)`; meaningful once `nw` samples were pushed.
    fn mtvv(&self) -> f64 {
        mtvv_of(self.state.max, self.state.nw)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic pseudo-random sequence in [−1, 1) (64-bit LCG, Knuth's MMIX).
    fn noise(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        (0..n)
            .map(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
            })
            .collect()
    }

    /// MTVV by its definition: every window summed from scratch, O(n·N_w).
    fn naive_mtvv(a: &[f64], ts: f64) -> f64 {
        let nw = window_len(ts);
        if a.len() < nw {
            return aw_rms(a);
        }
        (nw - 1..a.len())
            .map(|k| aw_rms(&a[k + 1 - nw..=k]))
            .fold(f64::NEG_INFINITY, f64::max)
    }

    fn rel(x: f64, y: f64) -> f64 {
        (x - y).abs() / y.abs()
    }

    #[test]
    fn window_len_rounds_one_second() {
        assert_eq!(window_len(1e-3), 1000);
        assert_eq!(window_len(1.0 / 256.0), 256);
        assert_eq!(window_len(0.3), 3); // 3.33 → 3
        assert_eq!(window_len(0.4), 3); // 2.5 → 3 (half away from zero)
        assert_eq!(window_len(1.0), 1);
        assert_eq!(window_len(5.0), 1); // at least one sample
    }

    #[test]
    #[should_panic(expected = "sample time")]
    fn window_len_rejects_zero() {
        window_len(0.0);
    }

    #[test]
    fn empty_and_zero() {
        let c = Comfort::from_samples(&[], 1e-3);
        assert_eq!(c, Comfort::default());
        let z = [0.0; 2500];
        let c = Comfort::from_samples(&z, 1e-3);
        assert_eq!(c, Comfort::default()); // crest factor 0 when aw_rms = 0
        assert_eq!(ComfortAccumulator::new(1e-3).finish(), Comfort::default());
    }

    #[test]
    fn constant() {
        // 2.5 s of a constant 0.7 m/s² at Ts = 1 ms: rms = mtvv = |c|, vdv = |c|·(n·Ts)^¼.
        // Sums of 2501 equal terms: tolerance 1e-13 relative.
        let (c, ts, n) = (-0.7, 1e-3, 2501);
        let a = vec![c; n];
        let r = Comfort::from_samples(&a, ts);
        assert!(rel(r.aw_rms, 0.7) < 1e-13, "{r:?}");
        assert!(rel(r.mtvv, 0.7) < 1e-13, "{r:?}");
        assert!(
            rel(r.vdv, 0.7 * (n as f64 * ts).powf(0.25)) < 1e-13,
            "{r:?}"
        );
        assert!(rel(r.crest_factor, 1.0) < 1e-13, "{r:?}");
    }

    #[test]
    fn square_wave_exact() {
        // ±0.5 m/s², Ts = 1/256 s (N_w = 256), 4096 samples (16 s): every sum is exact in
        // binary, so rms = mtvv = 0.5, vdv = 0.5·16^¼ = 1, crest = 1 exactly.
        let ts = 1.0 / 256.0;
        let a: Vec<f64> = (0..4096)
            .map(|k| if (k / 8) % 2 == 0 { 0.5 } else { -0.5 })
            .collect();
        let r = Comfort::from_samples(&a, ts);
        assert_eq!(
            r,
            Comfort {
                aw_rms: 0.5,
                vdv: 1.0,
                mtvv: 0.5,
                crest_factor: 1.0
            }
        );
    }

    #[test]
    fn asymmetric_square_wave() {
        // period of 4 samples: +2, +2, +2, −1 (m/s²); N_w = 100 holds 25 whole periods, so
        // every window has rms sqrt(13/4) (exact sums). vdv = (Ts·n/4·49)^¼.
        let ts = 0.01;
        let a: Vec<f64> = (0..1000)
            .map(|k| if k % 4 == 3 { -1.0 } else { 2.0 })
            .collect();
        let r = Comfort::from_samples(&a, ts);
        let rms = 3.25f64.sqrt();
        assert_eq!(r.aw_rms, rms);
        assert_eq!(r.mtvv, rms);
        assert!(rel(r.vdv, (ts * 250.0 * 49.0).powf(0.25)) < 1e-15);
        assert_eq!(r.crest_factor, 2.0 / rms);
    }

    #[test]
    fn shorter_than_a_window() {
        // n = 3 < N_w = 100: mtvv is the rms over all samples.
        let (a, ts) = ([1.0, -2.0, 3.0], 0.01);
        let r = Comfort::from_samples(&a, ts);
        let rms = (14.0f64 / 3.0).sqrt();
        assert_eq!(r.aw_rms, rms);
        assert_eq!(r.mtvv, rms);
        assert!(rel(r.vdv, (0.01f64 * 98.0).powf(0.25)) < 1e-15);
        assert_eq!(r.crest_factor, 3.0 / rms);
        // exactly one window: n = N_w
        let b = [1.0, -2.0, 3.0, 0.0];
        assert_eq!(mtvv(&b, 0.25), aw_rms(&b));
    }

    #[test]
    fn max_window_in_the_middle() {
        // Ts = 0.1 s (N_w = 10), 35 samples of 1 m/s² with a burst of 10 samples of 3
        // at k = 12…21: the window ending at k = 21 holds the burst alone, rms = 3; it
        // straddles two blocks (10…19 | 20…29). Integer sums: exact.
        let mut a = vec![1.0; 35];
        a[12..22].iter_mut().for_each(|v| *v = 3.0);
        assert_eq!(mtvv(&a, 0.1), 3.0);
        // a shorter burst of 5 at 14…17 in 1's: any window holding it has
        // sum 4·25 + 6·1 = 106
        let mut b = vec![1.0; 35];
        b[14..18].iter_mut().for_each(|v| *v = 5.0);
        assert_eq!(mtvv(&b, 0.1), 10.6f64.sqrt());
        assert_eq!(naive_mtvv(&b, 0.1), 10.6f64.sqrt());
    }

    #[test]
    fn mtvv_matches_naive() {
        // random data, lengths around block boundaries; relative 1e-12 (each window sum is
        // a sum of ≤ 1000 non-negative terms in both, in different orders: ~1e-13)
        for (n, ts, seed) in [
            (5000, 1e-3, 1),
            (1000, 1e-3, 2),
            (1001, 1e-3, 3),
            (1999, 1e-3, 4),
            (2000, 1e-3, 5),
            (777, 0.01, 6),
            (50, 0.3, 7),
        ] {
            let mut a = noise(n, seed);
            // a slow envelope so that the max window is somewhere particular
            for (k, v) in a.iter_mut().enumerate() {
                *v *= 1.0 + (k as f64 * 0.003).sin();
            }
            let (fast, slow) = (mtvv(&a, ts), naive_mtvv(&a, ts));
            assert!(rel(fast, slow) < 1e-12, "n {n}: {fast} vs {slow}");
        }
    }

    #[test]
    fn every_window_sum_is_accurate_after_a_burst() {
        // 1e6 m/s² for 300 samples amid 1e-3: a running sum updated by `+a_k² − a_{k−N_w}²`
        // carries an absolute error of order ε·3e13 ≈ 1e-2 into the later windows, whose
        // true sum is about 3e-5 (a relative error of hundreds, tried); here each window
        // is within 1e-13 relative of its from-scratch sum.
        let nw = 100;
        let mut a = noise(1000, 9);
        for (k, v) in a.iter_mut().enumerate() {
            *v *= if (200..500).contains(&k) { 1e6 } else { 1e-3 };
        }
        let mut w = WindowSums::new(nw, 0);
        for (k, &v) in a.iter().enumerate() {
            let got = w.push(v * v);
            if k + 1 < nw {
                assert_eq!(got, None);
                continue;
            }
            let mut exact = 0.0;
            for &x in &a[k + 1 - nw..=k] {
                exact += x * x;
            }
            let got = got.unwrap();
            assert!(rel(got, exact) < 1e-13, "k {k}: {got} vs {exact}");
        }
    }

    #[test]
    fn lanes_are_the_accumulators_bit_for_bit() {
        // one lane (`f64`) of a window buffer of three lanes, at its middle lane: the
        // other lanes' values are left alone
        for (n, ts, seed) in [
            (0, 1e-3, 1),
            (999, 1e-3, 3),
            (1000, 1e-3, 4),
            (2501, 1e-3, 6),
            (333, 0.1, 7),
            (7, 2.0, 8),
        ] {
            let mut a: Vec<f64> = noise(n, seed).iter().map(|v| 3.0 * v).collect();
            if n > 1500 {
                // a burst, and a NaN only at the very end (it takes over every indicator)
                a[1200] = 40.0;
            }
            let mut acc = ComfortAccumulator::new(ts);
            let nw = window_len(ts);
            let mut window = vec![[7.0; 3]; nw];
            let mut lanes = ComfortLanes::<f64>::new(nw);
            for &v in &a {
                acc.push(v);
                lanes.push(v, &mut window, 1);
            }
            assert_eq!(lanes.finish(ts)[0], acc.finish(), "n {n}");
            assert!(window.iter().all(|w| w[0] == 7.0 && w[2] == 7.0));
            acc.push(f64::NAN);
            lanes.push(f64::NAN, &mut window, 1);
            assert_eq!(lanes.finish(ts)[0], acc.finish(), "n {n} and a NaN");
        }
    }

    #[test]
    fn accumulator_is_bit_identical_to_slices() {
        for (n, ts, seed) in [
            (0, 1e-3, 1),
            (1, 1e-3, 2),
            (999, 1e-3, 3),
            (1000, 1e-3, 4),
            (1001, 1e-3, 5),
            (10_001, 1e-3, 6),
            (333, 0.1, 7),
            (7, 2.0, 8),
        ] {
            let a: Vec<f64> = noise(n, seed).iter().map(|v| 3.0 * v).collect();
            let mut acc = ComfortAccumulator::new(ts);
            for &v in &a {
                acc.push(v);
            }
            assert_eq!(acc.len(), n);
            let (s, f) = (Comfort::from_samples(&a, ts), acc.finish());
            for (x, y, name) in [
                (s.aw_rms, f.aw_rms, "aw_rms"),
                (s.vdv, f.vdv, "vdv"),
                (s.mtvv, f.mtvv, "mtvv"),
                (s.crest_factor, f.crest_factor, "crest_factor"),
            ] {
                assert_eq!(x.to_bits(), y.to_bits(), "n {n} {name}: {x} vs {y}");
            }
            // reset, then the same again
            acc.reset();
            assert!(acc.is_empty());
            a.iter().for_each(|&v| acc.push(v));
            assert_eq!(acc.finish(), f);
        }
    }

    #[test]
    fn tiny_sample_time_costs_only_the_samples() {
        // Ts = 1 ns: N_w = 1e9 (8 GB if allocated up front); 10 samples use 10 slots
        let mut acc = ComfortAccumulator::new(1e-9);
        assert_eq!(acc.window_len(), 1_000_000_000);
        let a = [0.3, -0.1, 0.2, 0.0, 0.5, -0.4, 0.1, 0.2, -0.3, 0.6];
        a.iter().for_each(|&v| acc.push(v));
        assert!(acc.window.buf.buf.capacity() <= 256);
        assert_eq!(acc.finish(), Comfort::from_samples(&a, 1e-9));
        assert_eq!(acc.finish().mtvv, aw_rms(&a));
    }

    #[test]
    fn nan_propagates() {
        let mut a = vec![0.1; 3000];
        a[1500] = f64::NAN;
        let r = Comfort::from_samples(&a, 1e-3);
        assert!(r.aw_rms.is_nan() && r.vdv.is_nan() && r.mtvv.is_nan());
        assert!(r.crest_factor.is_nan());
        let mut acc = ComfortAccumulator::new(1e-3);
        a.iter().for_each(|&v| acc.push(v));
        assert!(acc.finish().mtvv.is_nan());
    }

    #[test]
    fn sine_vdv_and_crest() {
        // a·sin over whole periods, 64 samples per period: mean of sin² = 1/2 and of
        // sin⁴ = 3/8 exactly (up to rounding), so rms = a/√2, vdv = a·(3T/8)^¼,
        // crest = √2 (the samples hit the peak).
        let (amp, ts, n) = (0.8, 1.0 / 64.0, 64 * 10);
        let a: Vec<f64> = (0..n)
            .map(|k| amp * (core::f64::consts::TAU * k as f64 / 64.0).sin())
            .collect();
        let r = Comfort::from_samples(&a, ts);
        let t = n as f64 * ts;
        assert!(rel(r.aw_rms, amp / 2f64.sqrt()) < 1e-14);
        assert!(rel(r.mtvv, amp / 2f64.sqrt()) < 1e-14);
        assert!(rel(r.vdv, amp * (3.0 * t / 8.0).powf(0.25)) < 1e-14);
        assert!(rel(r.crest_factor, 2f64.sqrt()) < 1e-14);
    }
}
