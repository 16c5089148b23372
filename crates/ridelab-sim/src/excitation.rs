//! The plant's exogenous inputs — road and disturbance — sampled and integrated once
//! per scenario.
//!
//! The road (`y0`, `ẏ0`) and the disturbance `d` do not depend on the controller, so
//! their exact contribution to the state over each sample interval,
//!
//! ```text
//! w_k = ∫_{t_k}^{t_{k+1}} e^{A(t_{k+1}−s)}·[b·d(s) + e_y·y0(s) + e_v·ẏ0(s)] ds,
//! ```
//!
//! is computed here once (with the matrices of [`crate::discrete`]), after which every
//! closed-loop run is `x_{k+1} = Φ·x_k + Γ·ū_k + w_k`. This also makes tuning cheap: one
//! scenario, thousands of controllers.
//!
//! **Breakpoints** (a bump's ends, a step, table knots) split an interval into pieces,
//! each integrated with its own closed form and carried to `t_{k+1}` with
//! `e^{A(t_{k+1}−b)}`; no formula is used across a breakpoint. A breakpoint within
//! `10⁻⁹·Ts` of a sample instant counts as on it: it does not split an interval, and the
//! sampled value at that instant is the one after the breakpoint.
//!
//! [`ExcitationStream`] generates the same samples and forcing a block at a time (the
//! quarter car's long runs, [`crate::quarter_car`]); [`Excitation::new`] is that generator
//! run over all the samples, so both give the same bits.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};
use std::sync::Arc;

use ridelab_model::{Channel, Piece, Signal};

use crate::discrete::{harmonic_responses, step_matrices, transition, Matrix, StepMatrices};
use crate::linalg::{axpy, mv};

/// Sampled and integrated exogenous inputs of one scenario, for a plant of `N` states.
#[derive(Clone, Debug, PartialEq)]
pub struct Excitation<const N: usize> {
    /// `samples[c][k]`: input `c` at `t_k` (its unit), `k = 0 … n−1`, in the order the
    /// inputs were given.
    pub samples: Vec<Vec<f64>>,
    /// `w_k` (state units), `k = 0 … n−2`: the inputs' contribution to `x(t_{k+1})`.
    pub forcing: Vec<[f64; N]>,
}

/// One exogenous input of a plant: the signal and how it enters (`value·y + rate·ẏ`).
#[derive(Clone, Copy)]
pub struct Input<'s, const N: usize> {
    /// The signal `y(t)`.
    pub signal: &'s dyn Signal,
    /// Its input vectors.
    pub channel: Channel<N>,
}

/// The relative tolerance (of `Ts`) within which a breakpoint counts as on a sample.
pub const BREAKPOINT_TOLERANCE: f64 = 1e-9;

/// A channel's response at the end of a step of length `h` to `1` and `s`:
/// `J0·e_val`, `J0·e_rate`, `J1·e_val`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PolyResponse<const N: usize> {
    pub(crate) j0v: [f64; N],
    pub(crate) j0r: [f64; N],
    pub(crate) j1v: [f64; N],
}

impl<const N: usize> PolyResponse<N> {
    fn new(m: &StepMatrices<N>, c: &Channel<N>) -> Self {
        Self {
            j0v: mv(&m.j0, &c.value),
            j0r: mv(&m.j0, &c.rate),
            j1v: mv(&m.j1, &c.value),
        }
    }

    /// The full-step responses of each of `channels` from the [`step_matrices`] `m`.
    pub(crate) fn of_channels(m: &StepMatrices<N>, channels: &[Channel<N>]) -> Vec<Self> {
        channels.iter().map(|c| Self::new(m, c)).collect()
    }
}

/// A channel's response at the end of a step to `cos ωs` and `sin ωs`:
/// `Jc·e_val`, `Jc·e_rate`, `Js·e_val`, `Js·e_rate`.
#[derive(Clone, Copy)]
struct HarmonicResponse<const N: usize> {
    cv: [f64; N],
    cr: [f64; N],
    sv: [f64; N],
    sr: [f64; N],
}

impl<const N: usize> HarmonicResponse<N> {
    /// Over a step `h` (s) at `omega` (rad/s) of the plant `a`
    /// ([`harmonic_responses`]).
    fn new(a: &Matrix<N>, omega: f64, h: f64, c: &Channel<N>) -> Self {
        let [[cv, sv], [cr, sr]] = harmonic_responses(a, omega, h, &[c.value, c.rate]);
        Self { cv, cr, sv, sr }
    }
}

/// Hashes an `f64`'s bits with one multiplication (Fibonacci hashing): the keys are a
/// few frequencies, looked up once per harmonic per sample.
#[derive(Default)]
struct BitsHasher(u64);

impl Hasher for BitsHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 = (self.0 ^ u64::from(*b)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        }
    }
    fn write_u64(&mut self, v: u64) {
        self.0 = (v ^ (v >> 29)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    }
}

/// Exact `sin`/`cos` are recomputed at least this often (in samples) while phases are
/// advanced by rotation in between: the rotation's rounding (about an ulp per step)
/// stays below 10⁻¹⁴ relative.
const REANCHOR: usize = 64;

/// The phases `(sin ω_iτ, cos ω_iτ)` of a piece's harmonics at the start of sample
/// interval `k`, advanced from one full interval to the next by the rotation through
/// `ω_i·Ts` instead of fresh `sin`/`cos` calls.
#[derive(Default)]
struct Phases {
    /// The piece they belong to: (origin bits, harmonics address, count).
    key: Option<(u64, usize, usize)>,
    /// The interval they are for, and the one of the last exact evaluation.
    k: usize,
    anchor: usize,
    /// `(sin, cos)` of each harmonic's phase, and of its advance `ω_i·Ts`.
    now: Vec<(f64, f64)>,
    step: Vec<(f64, f64)>,
}

impl Phases {
    /// The phases of `piece` at `a` (`τ = a − t_ref`), the start of full interval `k`
    /// (`None`: a partial interval, always exact).
    fn at(&mut self, piece: &Piece<'_>, tau: f64, k: Option<usize>, ts: f64) -> &[(f64, f64)] {
        let key = (
            piece.origin.to_bits(),
            piece.harmonics.as_ptr() as usize,
            piece.harmonics.len(),
        );
        let rotate = match k {
            Some(k) => self.key == Some(key) && self.k + 1 == k && k - self.anchor < REANCHOR,
            None => false,
        };
        if rotate {
            for (p, st) in self.now.iter_mut().zip(&self.step) {
                let (s, c) = *p;
                *p = (s * st.1 + c * st.0, c * st.1 - s * st.0);
            }
        } else {
            if self.key != Some(key) {
                self.step.clear();
                self.step.extend(
                    piece
                        .harmonics
                        .iter()
                        .map(|h| ridelab_model::signal::sin_cos(h.omega * ts)),
                );
            }
            self.now.clear();
            self.now.extend(
                piece
                    .harmonics
                    .iter()
                    .map(|h| ridelab_model::signal::sin_cos(h.omega * tau)),
            );
            self.anchor = k.unwrap_or(0);
        }
        match k {
            Some(k) => {
                self.key = Some(key);
                self.k = k;
            }
            None => self.key = None,
        }
        &self.now
    }
}

/// The response of `channel` to `cos ωs`, `sin ωs` over a step `h`: cached in `cache`
/// for full steps (`h == ts`), computed afresh for partial ones.
type HarmonicCache<const N: usize> =
    HashMap<u64, HarmonicResponse<N>, BuildHasherDefault<BitsHasher>>;

fn harmonic_response<const N: usize>(
    cache: &mut HarmonicCache<N>,
    (a, ts, channel): (&Matrix<N>, f64, &Channel<N>),
    omega: f64,
    h: f64,
) -> HarmonicResponse<N> {
    if h == ts {
        *cache
            .entry(omega.to_bits())
            .or_insert_with(|| HarmonicResponse::new(a, omega, h, channel))
    } else {
        HarmonicResponse::new(a, omega, h, channel)
    }
}

/// Full-step responses of one channel, the harmonic ones cached per frequency.
struct ChannelCache<'m, const N: usize> {
    a: &'m Matrix<N>,
    ts: f64,
    channel: Channel<N>,
    full: PolyResponse<N>,
    harmonics: HarmonicCache<N>,
    phases: Phases,
}

impl<'m, const N: usize> ChannelCache<'m, N> {
    fn new(a: &'m Matrix<N>, ts: f64, full: PolyResponse<N>, channel: Channel<N>) -> Self {
        Self {
            a,
            ts,
            channel,
            full,
            harmonics: HashMap::default(),
            phases: Phases::default(),
        }
    }

    /// Add to `acc` the response at `a + h` of the plant to the input
    /// `e_val·y(a + s) + e_rate·ẏ(a + s)`, `s ∈ [0, h]`, with `y` given by `piece`, and
    /// return `y(a)`. `poly` is `None` for full interval `k` (cached responses, phases
    /// by rotation), else the partial interval's matrices.
    /// `full` holds the full-step responses of the piece's harmonics, in their order
    /// (resolved once per span, [`Span`]); `None` looks them up (a partial interval's
    /// are computed afresh).
    /// `note(coefficient, response)` is told each axpy of a full interval, in order (a
    /// [`ExcitationPlan`]'s recording; else a no-op).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn add_piece(
        &mut self,
        acc: &mut [f64; N],
        poly: Option<&StepMatrices<N>>,
        k: usize,
        piece: &Piece<'_>,
        full: Option<&[HarmonicResponse<N>]>,
        (a, h): (f64, f64),
        note: &mut impl FnMut(f64, Response),
    ) -> f64 {
        // Local expansion around a: y(a + s) = q0 + q1·s + Σ [α cos ωs + β sin ωs],
        // so the input is e_val·q0 + e_rate·q1 + e_val·q1·s + Σ [...], and y(a) = q0 + Σα
        let tau = a - piece.origin;
        let q0 = piece.offset + piece.slope * tau;
        let q1 = piece.slope;
        if q0 != 0.0 || q1 != 0.0 {
            let p = match poly {
                None => self.full,
                Some(m) => PolyResponse::new(m, &self.channel),
            };
            axpy(acc, q0, &p.j0v);
            axpy(acc, q1, &p.j0r);
            axpy(acc, q1, &p.j1v);
            note(q0, Response::J0Value);
            note(q1, Response::J0Rate);
            note(q1, Response::J1Value);
        }
        let mut y = q0;
        if piece.harmonics.is_empty() {
            return y;
        }
        let full_k = poly.is_none().then_some(k);
        let ctx = (self.a, self.ts, &self.channel);
        let now = self.phases.at(piece, tau, full_k, self.ts);
        debug_assert!(full.is_none_or(|r| r.len() == piece.harmonics.len()));
        for (i, (hm, &(s, c))) in piece.harmonics.iter().zip(now).enumerate() {
            let alpha = hm.cos * c + hm.sin * s;
            let beta = hm.sin * c - hm.cos * s;
            y += alpha;
            // y: α cos + β sin ;  ẏ: ω(β cos − α sin)
            let fresh;
            let r = match full {
                Some(r) => &r[i],
                None => {
                    fresh = harmonic_response(&mut self.harmonics, ctx, hm.omega, h);
                    &fresh
                }
            };
            let (cr, sr) = (hm.omega * beta, -hm.omega * alpha);
            axpy(acc, alpha, &r.cv);
            axpy(acc, cr, &r.cr);
            axpy(acc, beta, &r.sv);
            axpy(acc, sr, &r.sr);
            let w = hm.omega.to_bits();
            note(alpha, Response::CosValue(w));
            note(cr, Response::CosRate(w));
            note(beta, Response::SinValue(w));
            note(sr, Response::SinRate(w));
        }
        y
    }
}

/// The first breakpoint of any of the signals strictly after `t`.
fn next_breakpoint<const N: usize>(inputs: &[Input<'_, N>], t: f64) -> Option<f64> {
    inputs
        .iter()
        .filter_map(|i| i.signal.next_breakpoint(t))
        .reduce(f64::min)
}

/// `y(t_k)`, where a breakpoint within `tol` of `t_k` counts as on it.
fn sample(signal: &dyn Signal, t: f64, tol: f64) -> f64 {
    match signal.next_breakpoint(t - tol) {
        Some(b) if b <= t + tol => signal.value(b.max(t)),
        _ => signal.value(t),
    }
}

/// The pieces of every input on a span of time without a breakpoint of any input: from
/// the midpoint `from` of the whole interval where they were taken up to `until`, the
/// first breakpoint after it. Every whole interval whose midpoint lies in
/// `[from, until)` has these pieces (a piece holds up to the next breakpoint,
/// [`Signal::piece`]), so they and their harmonics' full-step responses are looked up
/// once per span rather than once per sample.
struct Span<'s, const N: usize> {
    from: f64,
    until: Option<f64>,
    pieces: Vec<Piece<'s>>,
    /// Per input, the full-step responses of its piece's harmonics.
    responses: Vec<Vec<HarmonicResponse<N>>>,
}

impl<const N: usize> Span<'_, N> {
    fn holds_at(&self, mid: f64) -> bool {
        self.from <= mid && self.until.is_none_or(|u| mid < u)
    }
}

/// [`Excitation`] generated sample by sample: its caches and the next sample `k`, so
/// that a long run's inputs can be produced a block at a time ([`Self::fill`]) into
/// buffers of the block's size. [`Excitation::new`] is this generator run over all `n`
/// samples at once: both give the same bits (the same operations in the same order,
/// whatever the blocks).
pub struct ExcitationStream<'s, const N: usize> {
    a: &'s Matrix<N>,
    inputs: Vec<Input<'s, N>>,
    ts: f64,
    tol: f64,
    n: usize,
    /// The next sample.
    k: usize,
    caches: Vec<ChannelCache<'s, N>>,
    cuts: Vec<f64>,
    /// `next_breakpoint(inputs, at)` for the last `at` asked: `(at, result)`. It is
    /// also the answer for any later `t < result` (no breakpoint lies in between).
    next: Option<(f64, Option<f64>)>,
    span: Option<Span<'s, N>>,
    /// Whole intervals from their span (always, but in the tests that compare it with
    /// the general path, which looks the pieces up afresh).
    spans: bool,
    /// The coefficients being recorded for an [`ExcitationPlan`] (`None`: not recording).
    recording: Option<Recording>,
}

impl<'s, const N: usize> ExcitationStream<'s, N> {
    /// The generator of [`Excitation::new`]`(a, inputs, ts, n)`, at sample 0.
    pub fn new(a: &'s Matrix<N>, inputs: &[Input<'s, N>], ts: f64, n: usize) -> Self {
        Self::with_step(a, &step_matrices(a, ts), inputs, ts, n)
    }

    /// [`Self::new`] given `full`, the [`step_matrices`]`(a, ts)` that the caller has
    /// already computed (for the plant's Φ and Γ): the same generator, one block
    /// exponential fewer.
    pub fn with_step(
        a: &'s Matrix<N>,
        full: &StepMatrices<N>,
        inputs: &[Input<'s, N>],
        ts: f64,
        n: usize,
    ) -> Self {
        let channels: Vec<Channel<N>> = inputs.iter().map(|i| i.channel).collect();
        Self::with_responses(
            a,
            &PolyResponse::of_channels(full, &channels),
            inputs,
            ts,
            n,
        )
    }

    /// [`Self::new`] given the full-step responses `poly` of each input's channel to
    /// `1` and `s` (`J0·e_val`, `J0·e_rate`, `J1·e_val`), however computed.
    pub(crate) fn with_responses(
        a: &'s Matrix<N>,
        poly: &[PolyResponse<N>],
        inputs: &[Input<'s, N>],
        ts: f64,
        n: usize,
    ) -> Self {
        assert_eq!(poly.len(), inputs.len(), "one response per input");
        Self {
            a,
            caches: inputs
                .iter()
                .zip(poly)
                .map(|(i, &p)| ChannelCache::new(a, ts, p, i.channel))
                .collect(),
            inputs: inputs.to_vec(),
            ts,
            tol: BREAKPOINT_TOLERANCE * ts,
            n,
            k: 0,
            cuts: Vec::new(),
            next: None,
            span: None,
            spans: true,
            recording: None,
        }
    }

    /// `next_breakpoint(inputs, t)`, from the last answer while it still holds.
    fn next_breakpoint(&mut self, t: f64) -> Option<f64> {
        match self.next {
            Some((at, b)) if at <= t && b.is_none_or(|b| t < b) => b,
            _ => {
                let b = next_breakpoint(&self.inputs, t);
                self.next = Some((t, b));
                b
            }
        }
    }

    /// The span of the whole interval with midpoint `mid` (made afresh when the last
    /// one does not hold there).
    fn span_at(&mut self, mid: f64) -> &Span<'s, N> {
        if !self.span.as_ref().is_some_and(|s| s.holds_at(mid)) {
            let pieces: Vec<Piece<'s>> = self.inputs.iter().map(|i| i.signal.piece(mid)).collect();
            let (a, ts) = (self.a, self.ts);
            let responses = pieces
                .iter()
                .zip(&mut self.caches)
                .map(|(p, cache)| {
                    let ctx = (a, ts, &cache.channel);
                    p.harmonics
                        .iter()
                        .map(|hm| harmonic_response(&mut cache.harmonics, ctx, hm.omega, ts))
                        .collect()
                })
                .collect();
            let until = next_breakpoint(&self.inputs, mid);
            self.span = Some(Span {
                from: mid,
                until,
                pieces,
                responses,
            });
        }
        self.span.as_ref().expect("set just above")
    }

    /// The next sample `k` (`n` when every sample was generated).
    pub fn position(&self) -> usize {
        self.k
    }

    /// Append the next `len` samples (fewer at the end of the run), `samples[c]` for
    /// input `c`, and their forcing `w_k` to `forcing` (none for the last sample
    /// `k = n−1`, which no interval follows).
    pub fn fill(&mut self, samples: &mut [Vec<f64>], forcing: &mut Vec<[f64; N]>, len: usize) {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor supports AVX2, checked just above.
            return unsafe { self.fill_avx2(samples, forcing, len) };
        }
        self.fill_portable(samples, forcing, len)
    }

    /// [`Self::fill_portable`] compiled for AVX2: the axpys of the responses in 256-bit
    /// registers. The same IEEE operations (no fused multiply-add is formed: none is
    /// asked for), so the same bits as the portable build.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn fill_avx2(&mut self, samples: &mut [Vec<f64>], forcing: &mut Vec<[f64; N]>, len: usize) {
        self.fill_portable(samples, forcing, len)
    }

    #[inline(always)]
    fn fill_portable(&mut self, samples: &mut [Vec<f64>], forcing: &mut Vec<[f64; N]>, len: usize) {
        assert_eq!(
            samples.len(),
            self.inputs.len(),
            "one sample buffer per input"
        );
        let end = self.k.saturating_add(len).min(self.n);
        while self.k < end {
            let k = self.k;
            if k + 1 < self.n {
                forcing.push(self.interval(k, samples));
            } else {
                let t = k as f64 * self.ts;
                for (input, out) in self.inputs.iter().zip(samples.iter_mut()) {
                    out.push(sample(input.signal, t, self.tol));
                }
            }
            self.k += 1;
        }
    }

    /// `w_k` of interval `k`, pushing `y(t_k)` of each input to `samples`.
    #[inline(always)]
    fn interval(&mut self, k: usize, samples: &mut [Vec<f64>]) -> [f64; N] {
        let (a, ts, tol) = (self.a, self.ts, self.tol);
        let time = |k: usize| k as f64 * ts;
        let (t0, t1) = (time(k), time(k + 1));
        let mut cuts = std::mem::take(&mut self.cuts);
        cuts.clear();
        cuts.push(t0);
        let mut s = t0 + tol;
        while let Some(b) = self.next_breakpoint(s) {
            if b >= t1 - tol {
                break;
            }
            cuts.push(b);
            s = b + tol;
        }
        cuts.push(t1);
        let whole = cuts.len() == 2;
        if whole && self.spans {
            // the common case: one piece per input over the whole interval, those of
            // the span it lies in
            self.cuts = cuts;
            let mid = 0.5 * (t0 + t1);
            self.span_at(mid);
            let span = self.span.as_ref().expect("set by span_at");
            let mut part = [0.0; N];
            let rec = &mut self.recording;
            for (c, (((piece, full), cache), out)) in span
                .pieces
                .iter()
                .zip(&span.responses)
                .zip(&mut self.caches)
                .zip(samples.iter_mut())
                .enumerate()
            {
                let mut note = |coef, response| {
                    if let Some(r) = rec.as_mut() {
                        r.note(c, coef, response);
                    }
                };
                out.push(cache.add_piece(
                    &mut part,
                    None,
                    k,
                    piece,
                    Some(full),
                    (t0, ts),
                    &mut note,
                ));
            }
            if let Some(r) = rec.as_mut() {
                r.ends.push(r.coefficients.len() as u32);
            }
            // as the pieces' sum below: `0 + part`, which makes a −0 a +0
            let mut w = [0.0; N];
            axpy(&mut w, 1.0, &part);
            return w;
        }
        if let Some(r) = self.recording.as_mut() {
            r.splits.push(k);
            r.ends.push(r.coefficients.len() as u32);
        }
        let mut w = [0.0; N];
        for (j, seg) in cuts.windows(2).enumerate() {
            let (a0, b) = (seg[0], seg[1]);
            let (h, part_m) = if whole {
                (ts, None)
            } else {
                (b - a0, Some(step_matrices(a, b - a0)))
            };
            // the piece after any breakpoint within tol of a0: that of the midpoint
            let mid = 0.5 * (a0 + b);
            let mut part = [0.0; N];
            for ((input, cache), out) in self
                .inputs
                .iter()
                .zip(&mut self.caches)
                .zip(samples.iter_mut())
            {
                let piece = input.signal.piece(mid);
                let y = cache.add_piece(
                    &mut part,
                    part_m.as_ref(),
                    k,
                    &piece,
                    None,
                    (a0, h),
                    &mut |_, _| {},
                );
                if j == 0 {
                    // y(t_k) on the piece that starts at (or within tol of) t_k
                    out.push(y);
                }
            }
            if b < t1 {
                part = mv(&transition(a, t1 - b), &part);
            }
            axpy(&mut w, 1.0, &part);
        }
        self.cuts = cuts;
        w
    }
}

/// Which full-step response of an input a coefficient of a whole interval multiplies:
/// `J0·e_val`, `J0·e_rate`, `J1·e_val`, or a harmonic's `Jc·e_val`, `Jc·e_rate`,
/// `Js·e_val`, `Js·e_rate` (its `ω` (rad/s) by its bits).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Response {
    J0Value,
    J0Rate,
    J1Value,
    CosValue(u64),
    CosRate(u64),
    SinValue(u64),
    SinRate(u64),
}

/// The coefficients of an [`ExcitationPlan`], as a generator records them.
#[derive(Default)]
struct Recording {
    /// The responses noted, `(input, response)`, each once.
    slots: Vec<(usize, Response)>,
    coefficients: Vec<f64>,
    /// `coefficients[j]` multiplies `slots[which[j]]`.
    which: Vec<u16>,
    /// The end in `coefficients` of interval `k`'s (`ends[k]`).
    ends: Vec<u32>,
    /// The intervals that a breakpoint splits, ascending.
    splits: Vec<usize>,
}

impl Recording {
    fn note(&mut self, input: usize, coefficient: f64, response: Response) {
        let slot = (input, response);
        let at = match self.slots.iter().position(|s| *s == slot) {
            Some(at) => at,
            None => {
                self.slots.push(slot);
                self.slots.len() - 1
            }
        };
        self.coefficients.push(coefficient);
        self.which
            .push(u16::try_from(at).expect("fewer than 65536 responses"));
    }
}

/// The plant-independent part of an excitation, for many plants on the same inputs (a
/// robustness study's samples): the inputs' samples `y_c(t_k)` and, for every whole
/// interval, the coefficients of the input responses whose sum is `w_k`,
///
/// ```text
/// w_k = 0 + Σ_j c_{k,j}·r_j          (r_j: J0·e_val, J0·e_rate, J1·e_val, Jc·e_val, …)
/// ```
///
/// in the order the generator adds them — so that a plant's forcing is that sum over its
/// own responses `r_j` ([`Self::forcing`]): the bits of [`ExcitationStream`], without
/// looking pieces up, advancing phases and finding breakpoints again for every plant.
/// The few intervals that a breakpoint splits are integrated per plant as the generator
/// does (their pieces' matrices depend on the plant).
pub struct ExcitationPlan {
    signals: Vec<Arc<dyn Signal + Send + Sync>>,
    ts: f64,
    n: usize,
    samples: Vec<Vec<f64>>,
    slots: Vec<(usize, Response)>,
    coefficients: Vec<f64>,
    which: Vec<u16>,
    ends: Vec<u32>,
    splits: Vec<usize>,
}

impl std::fmt::Debug for ExcitationPlan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ExcitationPlan")
            .field("inputs", &self.signals.len())
            .field("ts", &self.ts)
            .field("n", &self.n)
            .field("coefficients", &self.coefficients.len())
            .field("splits", &self.splits.len())
            .finish_non_exhaustive()
    }
}

impl ExcitationPlan {
    /// The plan of `signals` sampled on `t_k = k·ts` (s), `k = 0 … n−1`; `None` when a
    /// signal cannot be owned ([`Signal::to_owned_signal`]).
    pub fn new(signals: &[&dyn Signal], ts: f64, n: usize) -> Option<Self> {
        let signals: Vec<Arc<dyn Signal + Send + Sync>> = signals
            .iter()
            .map(|s| s.to_owned_signal().map(Arc::from))
            .collect::<Option<_>>()?;
        // The coefficients and samples do not depend on the plant: any plant records
        // them (one state, the cheapest).
        let a = [[-1.0]];
        let inputs: Vec<Input<'_, 1>> = signals
            .iter()
            .map(|s| Input {
                signal: s.as_ref(),
                channel: Channel {
                    value: [1.0],
                    rate: [1.0],
                },
            })
            .collect();
        let mut g = ExcitationStream::new(&a, &inputs, ts, n);
        g.recording = Some(Recording::default());
        let mut samples: Vec<Vec<f64>> = inputs.iter().map(|_| Vec::with_capacity(n)).collect();
        g.fill(
            &mut samples,
            &mut Vec::with_capacity(n.saturating_sub(1)),
            n,
        );
        let r = g.recording.take().expect("set above");
        drop(g);
        drop(inputs);
        Some(Self {
            signals,
            ts,
            n,
            samples,
            slots: r.slots,
            coefficients: r.coefficients,
            which: r.which,
            ends: r.ends,
            splits: r.splits,
        })
    }

    /// The sample time (s).
    pub fn sample_time(&self) -> f64 {
        self.ts
    }

    /// The number of samples `n`.
    pub fn samples(&self) -> usize {
        self.n
    }

    /// The signals, owned.
    pub fn signals(&self) -> Vec<&dyn Signal> {
        self.signals
            .iter()
            .map(|s| s.as_ref() as &dyn Signal)
            .collect()
    }

    /// `y_c(t_k)` of input `c`, `k = 0 … n−1` (as [`Excitation::samples`]).
    pub fn input_samples(&self, c: usize) -> &[f64] {
        &self.samples[c]
    }

    /// Append to `out` the rows `row0 … row0 + R − 1` of the forcing `w_k`, `k = 0 …
    /// n−2`, of the plant `ẋ = a·x + Σ_c (value_c·y_c + rate_c·ẏ_c)` with `poly` the
    /// channels' full-step responses: the bits of [`ExcitationStream::with_responses`]
    /// on the plan's signals with these `channels` (rows are independent sums).
    pub(crate) fn forcing<const N: usize, const R: usize>(
        &self,
        (a, poly): (&Matrix<N>, &[PolyResponse<N>]),
        channels: &[Channel<N>],
        row0: usize,
        out: &mut Vec<[f64; R]>,
    ) {
        assert_eq!(channels.len(), self.signals.len(), "one channel per input");
        assert!(row0 + R <= N, "rows of the state");
        let rows = |v: &[f64; N]| -> [f64; R] { core::array::from_fn(|i| v[row0 + i]) };
        assert_eq!(poly.len(), channels.len(), "one response per channel");
        let mut harmonics: Vec<((u64, usize), HarmonicResponse<N>)> = Vec::new();
        let responses: Vec<[f64; R]> = self
            .slots
            .iter()
            .map(|&(c, r)| {
                let mut harmonic = |w: u64| match harmonics.iter().find(|(k, _)| *k == (w, c)) {
                    Some((_, m)) => *m,
                    None => {
                        let m = HarmonicResponse::new(a, f64::from_bits(w), self.ts, &channels[c]);
                        harmonics.push(((w, c), m));
                        m
                    }
                };
                rows(&match r {
                    Response::J0Value => poly[c].j0v,
                    Response::J0Rate => poly[c].j0r,
                    Response::J1Value => poly[c].j1v,
                    Response::CosValue(w) => harmonic(w).cv,
                    Response::CosRate(w) => harmonic(w).cr,
                    Response::SinValue(w) => harmonic(w).sv,
                    Response::SinRate(w) => harmonic(w).sr,
                })
            })
            .collect();
        // the split intervals, by the generator itself (its general path keeps nothing
        // from one interval to the next that changes a result)
        let inputs: Vec<Input<'_, N>> = self
            .signals
            .iter()
            .zip(channels)
            .map(|(s, &channel)| Input {
                signal: s.as_ref(),
                channel,
            })
            .collect();
        let mut general = (!self.splits.is_empty())
            .then(|| ExcitationStream::with_responses(a, poly, &inputs, self.ts, self.n));
        let mut scratch: Vec<Vec<f64>> = inputs.iter().map(|_| Vec::new()).collect();
        let mut split = |k: usize| {
            let g = general.as_mut().expect("made when an interval is split");
            scratch.iter_mut().for_each(Vec::clear);
            rows(&g.interval(k, &mut scratch))
        };
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor supports AVX2, checked just above.
            return unsafe { self.sums_avx2(&responses, &mut split, out) };
        }
        self.sums_portable(&responses, &mut split, out)
    }

    /// [`Self::sums_portable`] compiled for AVX2 (the same unfused operations, so the
    /// same bits).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn sums_avx2<const R: usize>(
        &self,
        responses: &[[f64; R]],
        split: &mut impl FnMut(usize) -> [f64; R],
        out: &mut Vec<[f64; R]>,
    ) {
        self.sums_portable(responses, split, out)
    }

    /// `w_k = 0 + Σ_j c_{k,j}·r_j` of every whole interval, `split(k)` of the others,
    /// appended to `out`.
    #[inline(always)]
    fn sums_portable<const R: usize>(
        &self,
        responses: &[[f64; R]],
        split: &mut impl FnMut(usize) -> [f64; R],
        out: &mut Vec<[f64; R]>,
    ) {
        let mut splits = self.splits.iter().peekable();
        out.reserve(self.ends.len());
        let mut start = 0;
        for (k, &end) in self.ends.iter().enumerate() {
            let end = end as usize;
            if splits.next_if_eq(&&k).is_some() {
                out.push(split(k));
            } else {
                let mut part = [0.0; R];
                for (&c, &j) in self.coefficients[start..end]
                    .iter()
                    .zip(&self.which[start..end])
                {
                    axpy(&mut part, c, &responses[j as usize]);
                }
                // `0 + part`, as the generator (a −0 becomes a +0)
                let mut w = [0.0; R];
                axpy(&mut w, 1.0, &part);
                out.push(w);
            }
            start = end;
        }
    }
}

impl<const N: usize> Excitation<N> {
    /// Sample and integrate `inputs` for the plant `ẋ = a·x + Σ (value·y + rate·ẏ)` on
    /// `t_k = k·ts`, `k = 0 … n−1`. The inputs' contributions are added in the order
    /// given. ([`ExcitationStream`] over all `n` samples.)
    pub fn new(a: &Matrix<N>, inputs: &[Input<'_, N>], ts: f64, n: usize) -> Self {
        let mut samples: Vec<Vec<f64>> = inputs.iter().map(|_| Vec::with_capacity(n)).collect();
        let mut forcing = Vec::with_capacity(n.saturating_sub(1));
        ExcitationStream::new(a, inputs, ts, n).fill(&mut samples, &mut forcing, n);
        Self { samples, forcing }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ridelab_model::road::{Bump, Table};
    use ridelab_model::{
        Delayed, Disturbance, QuarterCar, QuarterCarParams, QuarterCarPlant, Road,
    };

    /// Whole intervals taken from their span give the bits of the general path, which
    /// looks every piece and every harmonic response up afresh: on roads with
    /// breakpoints on and off the sample instants, harmonics, a table's knots, a delayed
    /// road, and the disturbance's sine; for the plant and for the plant with the lag.
    #[test]
    fn spans_give_the_general_paths_bits() {
        let table = Road::Table(
            Table::new(
                vec![0.0, 0.0123, 0.05, 0.0505, 0.1, 0.2337],
                vec![0.0, 0.01, -0.004, 0.002, 0.0, 0.003],
            )
            .unwrap(),
        );
        let roads = [
            Road::Bump(Bump::new(0.02, 0.0314, 0.0717).unwrap()),
            Road::Bump(Bump::new(0.02, 0.05, 0.1).unwrap()),
            Road::sine(0.01, 7.0).unwrap(),
            Road::step(0.01, 0.0421).unwrap(),
            table.clone(),
        ];
        let delayed = Delayed::new(&table, 0.0137).unwrap();
        let dist = Disturbance::sine(1.0, 3.0).unwrap();
        let plant = QuarterCarPlant::new(
            QuarterCar::new(QuarterCarParams::PAPER).unwrap(),
            ridelab_model::ActuatorModel::Ideal,
        )
        .unwrap();
        let lp = plant.linear::<4>().unwrap();
        let (ts, n) = (1e-3, 300);
        let mut signals: Vec<[&dyn Signal; 2]> =
            roads.iter().map(|r| [r as &dyn Signal, &dist]).collect();
        signals.push([&delayed, &dist]);
        for [road, d] in signals {
            let inputs = [
                Input {
                    signal: road,
                    channel: lp.inputs[0],
                },
                Input {
                    signal: d,
                    channel: lp.inputs[1],
                },
            ];
            let run = |spans: bool| {
                let mut g = ExcitationStream::new(&lp.a, &inputs, ts, n);
                g.spans = spans;
                let (mut samples, mut forcing) = (vec![Vec::new(), Vec::new()], Vec::new());
                g.fill(&mut samples, &mut forcing, n);
                (samples, forcing)
            };
            let (fast, general) = (run(true), run(false));
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            for c in 0..2 {
                assert_eq!(bits(&fast.0[c]), bits(&general.0[c]));
            }
            assert_eq!(fast.1.len(), n - 1);
            for (a, b) in fast.1.iter().zip(&general.1) {
                assert_eq!(bits(a), bits(b));
            }
        }
    }
}
