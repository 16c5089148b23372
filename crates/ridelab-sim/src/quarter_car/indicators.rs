//! The quarter car's performance indicators and fitness functions (paper eqs. 38–46,
//! docs/model.md §5).
//!
//! With `mean` over all `n` samples and `rms(z) = sqrt(mean(z²))`:
//!
//! | name | definition | unit | paper |
//! |---|---|---|---|
//! | `rci` | `rms(ÿs)` | m/s² | eq. 43 |
//! | `rhi` | `rms(kt·(yus − y0))` | N | eq. 44 |
//! | `cei` | `rms(ū)` | N | eq. 45 |
//! | `ci` | `rms(u̇)` | N/s | eq. 46 |
//! | `psi1` | `Σ_k \|x1r_k − ys_k\|` (a sum: scales with 1/Ts) | m | eq. 38 |
//! | `psi2` | `rms(u̇)` | N/s | eq. 39 |
//! | `psi3` | number of `k ≥ 1` with `ÿs_k·ÿs_{k−1} < 0` | — | eq. 40 |
//! | `psi4` | `mean(\|ū_k − mean(\|ū\|)\|)` | N | eq. 41 |
//! | `psi5` | `mean(\|ÿs_k − mean(\|ÿs\|)\|)` | m/s² | eq. 42 |
//!
//! `ū` is the controller's command without the disturbance; `u̇_0 = 0` is included in
//! the mean. `psi4` and `psi5` are the deviations from the mean *magnitude*, as printed
//! in the paper. Beyond the paper, [`Indicators`] also carries what engineers look at:
//! the maximum and RMS suspension travel, the maximum dynamic tire force relative to the
//! static tire load, and the maximum `|ū|` and `|ÿs|`.

// Lane loops index several arrays by the same lane: clearest as index loops.
#![allow(clippy::needless_range_loop)]

use ridelab_model::QuarterCar;

use ridelab_control::lanes::Lanes;
use ridelab_control::Real;

use super::{LaneRecorder, LaneSample, Recorder, Sample, Trace};
use crate::comfort::{Comfort, ComfortAccumulator};
use crate::indicators::deviation_sums;

/// Reads one indicator of an [`Indicators`].
pub type Getter = fn(&Indicators) -> f64;

/// The indicators of one run (units in the module table).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Indicators {
    /// Ride comfort `rms(ÿs)` (m/s²).
    pub rci: f64,
    /// Road holding `rms(kt(yus − y0))` (N).
    pub rhi: f64,
    /// Control effort `rms(ū)` (N).
    pub cei: f64,
    /// Chattering `rms(u̇)` (N/s).
    pub ci: f64,
    /// ψ1 (m).
    pub psi1: f64,
    /// ψ2 (N/s).
    pub psi2: f64,
    /// ψ3 (count).
    pub psi3: u64,
    /// ψ4 (N).
    pub psi4: f64,
    /// ψ5 (m/s²).
    pub psi5: f64,
    /// `max |ys − yus|` (m).
    pub max_suspension_travel: f64,
    /// `rms(ys − yus)` (m).
    pub rms_suspension_travel: f64,
    /// `max |kt(yus − y0)| / ((ms + mus)·g)` (dimensionless; ≥ 1 means the tire lifts).
    pub max_tire_force_ratio: f64,
    /// `max |ū|` (N).
    pub max_abs_u: f64,
    /// `max |ÿs|` (m/s²).
    pub max_abs_ys_ddot: f64,
    /// ISO 2631-1 comfort of the weighted acceleration `a_w` (docs/model.md §10): r.m.s.
    /// (m/s²), VDV (m/s^1.75), MTVV (m/s²), crest factor (–). NaN when the run had no
    /// comfort filter.
    pub comfort: Comfort,
}

impl Indicators {
    /// The five fitness functions `[ψ1, …, ψ5]` as objectives to minimise.
    pub fn objectives(&self) -> [f64; 5] {
        [self.psi1, self.psi2, self.psi3 as f64, self.psi4, self.psi5]
    }

    /// Every numeric indicator: its `indicators.json` name and how to read it, in a fixed
    /// order — the one table of names (`psi3` as a number here).
    pub const FIELDS: [(&'static str, Getter); 18] = [
        ("rci", |i| i.rci),
        ("rhi", |i| i.rhi),
        ("cei", |i| i.cei),
        ("ci", |i| i.ci),
        ("psi1", |i| i.psi1),
        ("psi2", |i| i.psi2),
        ("psi3", |i| i.psi3 as f64),
        ("psi4", |i| i.psi4),
        ("psi5", |i| i.psi5),
        ("max_suspension_travel", |i| i.max_suspension_travel),
        ("rms_suspension_travel", |i| i.rms_suspension_travel),
        ("max_tire_force_ratio", |i| i.max_tire_force_ratio),
        ("max_abs_u", |i| i.max_abs_u),
        ("max_abs_ys_ddot", |i| i.max_abs_ys_ddot),
        ("aw_rms", |i| i.comfort.aw_rms),
        ("vdv", |i| i.comfort.vdv),
        ("mtvv", |i| i.comfort.mtvv),
        ("crest_factor", |i| i.comfort.crest_factor),
    ];

    /// The names of [`Self::FIELDS`].
    pub const NAMES: [&'static str; 18] = {
        let mut names = [""; 18];
        let mut i = 0;
        while i < 18 {
            names[i] = Self::FIELDS[i].0;
            i += 1;
        }
        names
    };

    /// Every numeric indicator with its name, in the order of [`Self::FIELDS`].
    pub fn named(&self) -> [(&'static str, f64); 18] {
        Self::FIELDS.map(|(n, f)| (n, f(self)))
    }

    /// How to read the indicator called `name` (see [`Self::NAMES`]).
    pub fn getter(name: &str) -> Option<Getter> {
        Self::FIELDS.iter().find(|(n, _)| *n == name).map(|p| p.1)
    }

    /// The indicator called `name` (see [`Self::NAMES`]).
    pub fn get(&self, name: &str) -> Option<f64> {
        Self::getter(name).map(|f| f(self))
    }

    /// Whether `name` needs the comfort filter (`a_w`).
    pub fn needs_comfort(name: &str) -> bool {
        matches!(name, "aw_rms" | "vdv" | "mtvv" | "crest_factor")
    }

    /// Compute the indicators of `trace`, recorded on `car`, with the zero reference;
    /// the comfort indicators from its `a_w` column when `sample_time` is given.
    pub fn from_trace(trace: &Trace, car: &QuarterCar, sample_time: Option<f64>) -> Self {
        let mut acc = IndicatorRecorder::new(car);
        if let Some(ts) = sample_time {
            acc = acc.with_comfort(ts);
        }
        Recorder::start(&mut acc, trace.len());
        for k in 0..trace.len() {
            Recorder::record(
                &mut acc,
                &Sample {
                    k,
                    t: trace.t[k],
                    x: [trace.ys[k], trace.ys_dot[k], trace.yus[k], trace.yus_dot[k]],
                    y0: trace.y0[k],
                    x1r: 0.0,
                    u: trace.u[k],
                    u_cmd: trace.u[k],
                    f_act: trace.u[k],
                    d: trace.d[k],
                    ys_ddot: trace.ys_ddot[k],
                    u_dot: trace.u_dot[k],
                    meas: [0.0; 4],
                    car_meas: [0.0; super::MAX_SIGNALS],
                    a_w: trace.a_w.get(k).copied().unwrap_or(0.0),
                    signals: Default::default(),
                },
            );
        }
        acc.finish()
    }
}

/// The five fitness functions of one run (eqs. 38–42; units in the module table).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fitness {
    /// ψ1 (m).
    pub psi1: f64,
    /// ψ2 (N/s).
    pub psi2: f64,
    /// ψ3 (count).
    pub psi3: u64,
    /// ψ4 (N).
    pub psi4: f64,
    /// ψ5 (m/s²).
    pub psi5: f64,
}

impl Fitness {
    /// The [`Indicators`] of a run of which only the fitness functions were computed:
    /// `ci` (the same quantity as `ψ2`) is set, every other indicator is NaN.
    pub fn indicators(&self) -> Indicators {
        let nan = f64::NAN;
        Indicators {
            rci: nan,
            rhi: nan,
            cei: nan,
            ci: self.psi2,
            psi1: self.psi1,
            psi2: self.psi2,
            psi3: self.psi3,
            psi4: self.psi4,
            psi5: self.psi5,
            max_suspension_travel: nan,
            rms_suspension_travel: nan,
            max_tire_force_ratio: nan,
            max_abs_u: nan,
            max_abs_ys_ddot: nan,
            comfort: Comfort::NAN,
        }
    }

    /// Whether the indicator `name` is one of what [`Fitness::indicators`] sets.
    pub fn covers(name: &str) -> bool {
        matches!(name, "psi1" | "psi2" | "psi3" | "psi4" | "psi5" | "ci")
    }
}

/// The running sums behind ψ1–ψ5 — the one implementation of their formulas, for any
/// [`Real`]: `f64` per lane in [`IndicatorLanes`], lanes packed in SIMD vectors in the
/// fitness-only loop ([`crate::Simulator::fitness_lanes`]). ψ4 and ψ5 also need every
/// `ū_k` and `ÿs_k`, which the caller keeps.
#[derive(Clone, Copy, Debug)]
pub struct FitnessSums<V> {
    sum_abs_ys: V,
    sum_udot2: V,
    /// ψ3 as a floating-point count (exact up to 2⁵³ samples).
    crossings: V,
    prev_acc: V,
    sum_abs_u: V,
    sum_abs_acc: V,
}

impl<V: Real> FitnessSums<V> {
    /// Nothing recorded yet.
    #[inline(always)]
    pub fn zero() -> Self {
        Self::from_fields([V::splat(0.0); 6])
    }

    /// Add a sample: reference `x1r` (m; `None` for the zero reference), `ys` (m), `ū`
    /// (N), `u̇` (N/s), `ÿs` (m/s²).
    #[inline(always)]
    pub fn add(&mut self, x1r: Option<f64>, ys: V, u: V, u_dot: V, acc: V) {
        // ψ1 = Σ|x1r − ys|; |0 − ys| is |ys| bit for bit (0 − ys differs from −ys only
        // in the sign of a zero, which |·| clears)
        let error = match x1r {
            Some(r) => (V::splat(r) - ys).abs(),
            None => ys.abs(),
        };
        self.sum_abs_ys = self.sum_abs_ys + error;
        self.sum_udot2 = u_dot.mul_add(u_dot, self.sum_udot2);
        self.sum_abs_u = self.sum_abs_u + u.abs();
        self.sum_abs_acc = self.sum_abs_acc + acc.abs();
        // ψ3 counts k ≥ 1 with ÿs_k·ÿs_{k−1} < 0: the first sample meets the initial
        // 0, and a product with 0 is never < 0
        self.crossings = (acc * self.prev_acc).count_negative(self.crossings);
        self.prev_acc = acc;
    }

    /// `mean |ū|` and `mean |ÿs|` over `n` samples: the centres of ψ4 and ψ5.
    #[inline(always)]
    pub(crate) fn mean_magnitudes(&self, n: usize) -> [V; 2] {
        let n = V::splat(n.max(1) as f64);
        [self.sum_abs_u / n, self.sum_abs_acc / n]
    }

    #[inline(always)]
    pub(crate) fn fields(&self) -> [V; 6] {
        [
            self.sum_abs_ys,
            self.sum_udot2,
            self.crossings,
            self.prev_acc,
            self.sum_abs_u,
            self.sum_abs_acc,
        ]
    }

    #[inline(always)]
    pub(crate) fn from_fields(f: [V; 6]) -> Self {
        Self {
            sum_abs_ys: f[0],
            sum_udot2: f[1],
            crossings: f[2],
            prev_acc: f[3],
            sum_abs_u: f[4],
            sum_abs_acc: f[5],
        }
    }
}

impl FitnessSums<f64> {
    /// ψ1–ψ5 of `L` lanes, given their `n` recorded commands `u[k][l]` and accelerations
    /// `acc[k][l]` (ψ4 and ψ5 about the mean magnitudes, in one pass over both).
    #[inline(always)]
    pub fn finish<const L: usize>(
        lanes: &[Self; L],
        u: &[[f64; L]],
        acc: &[[f64; L]],
    ) -> [Fitness; L] {
        let centres = lanes.map(|s| s.mean_magnitudes(u.len()));
        let [du, da] = deviation_sums::<f64, L, L, 2>(
            [(u, centres.map(|c| c[0])), (acc, centres.map(|c| c[1]))],
            0,
        );
        Self::finish_with(lanes, u.len(), core::array::from_fn(|l| [du[l], da[l]]))
    }

    /// ψ1–ψ5 of `L` lanes over `n` samples, given each lane's `Σ|ū_k − mean|ū||` and
    /// `Σ|ÿs_k − mean|ÿs||` ([`deviation_sums`]).
    #[inline(always)]
    pub(crate) fn finish_with<const L: usize>(
        lanes: &[Self; L],
        n: usize,
        deviations: [[f64; 2]; L],
    ) -> [Fitness; L] {
        let n = n.max(1) as f64;
        core::array::from_fn(|l| Fitness {
            psi1: lanes[l].sum_abs_ys,
            psi2: (lanes[l].sum_udot2 / n).sqrt(),
            psi3: lanes[l].crossings as u64,
            psi4: deviations[l][0] / n,
            psi5: deviations[l][1] / n,
        })
    }
}

/// The running sums and maxima behind the indicators beyond ψ1–ψ5 (`rci`, `rhi`, `cei`,
/// the suspension travel's, the tire force's, `max |ū|`, `max |ÿs|`) — the one
/// implementation of their formulas, for any [`Real`]: `f64` per lane in
/// [`IndicatorLanes`], lanes packed in SIMD vectors in the fitness-only loop
/// ([`crate::Simulator::indicator_lanes`]). Sums of squares are a product then a sum (no
/// fused multiply-add), maxima of magnitudes keep the running value against a NaN.
#[derive(Clone, Copy, Debug)]
pub struct ExtraSums<V> {
    sum_acc2: V,
    sum_tire2: V,
    sum_u2: V,
    sum_travel2: V,
    max_travel: V,
    max_tire: V,
    max_u: V,
    max_acc: V,
}

impl<V: Real> ExtraSums<V> {
    /// Nothing recorded yet.
    #[inline(always)]
    pub fn zero() -> Self {
        Self::from_fields([V::splat(0.0); 8])
    }

    /// Add a sample: tire stiffness `kt` (N/m), `ys`, `yus`, road `y0` (m), `ū` (N),
    /// `ÿs` (m/s²).
    #[inline(always)]
    pub fn add(&mut self, kt: V, ys: V, yus: V, y0: V, u: V, acc: V) {
        let tire = kt * (yus - y0);
        let travel = ys - yus;
        self.sum_acc2 = self.sum_acc2 + acc * acc;
        self.sum_tire2 = self.sum_tire2 + tire * tire;
        self.sum_u2 = self.sum_u2 + u * u;
        self.sum_travel2 = self.sum_travel2 + travel * travel;
        // `m.peak(x)` is `x` where `x > m`, else `m`: a NaN `x` leaves `m`
        self.max_travel = self.max_travel.peak(travel.abs());
        self.max_tire = self.max_tire.peak(tire.abs());
        self.max_u = self.max_u.peak(u.abs());
        self.max_acc = self.max_acc.peak(acc.abs());
    }

    #[inline(always)]
    pub(crate) fn fields(&self) -> [V; 8] {
        [
            self.sum_acc2,
            self.sum_tire2,
            self.sum_u2,
            self.sum_travel2,
            self.max_travel,
            self.max_tire,
            self.max_u,
            self.max_acc,
        ]
    }

    #[inline(always)]
    pub(crate) fn from_fields(f: [V; 8]) -> Self {
        Self {
            sum_acc2: f[0],
            sum_tire2: f[1],
            sum_u2: f[2],
            sum_travel2: f[3],
            max_travel: f[4],
            max_tire: f[5],
            max_u: f[6],
            max_acc: f[7],
        }
    }
}

impl ExtraSums<f64> {
    /// The [`Indicators`] of a run of `n` samples with fitness functions `f`, these sums
    /// and static tire load `static_load` (N), and comfort indicators `comfort`.
    pub(crate) fn indicators(
        &self,
        f: Fitness,
        n: usize,
        static_load: f64,
        comfort: Comfort,
    ) -> Indicators {
        let n = n.max(1) as f64;
        Indicators {
            rci: (self.sum_acc2 / n).sqrt(),
            rhi: (self.sum_tire2 / n).sqrt(),
            cei: (self.sum_u2 / n).sqrt(),
            max_suspension_travel: self.max_travel,
            rms_suspension_travel: (self.sum_travel2 / n).sqrt(),
            max_tire_force_ratio: self.max_tire / static_load,
            max_abs_u: self.max_u,
            max_abs_ys_ddot: self.max_acc,
            comfort,
            // ψ1–ψ5 and `ci` where `Fitness::indicators` puts them
            ..f.indicators()
        }
    }
}

/// `L` lanes of a record of `F` numbers, stored field by field (a structure of arrays):
/// a loop over the lanes that reads a lane's record, updates it and writes it back then
/// vectorises across the lanes, which an array of records does not.
#[derive(Clone, Copy, Debug)]
struct FieldLanes<const F: usize, const L: usize>([[f64; L]; F]);

impl<const F: usize, const L: usize> FieldLanes<F, L> {
    /// The record of lane `l`.
    #[inline(always)]
    fn lane(&self, l: usize) -> [f64; F] {
        let mut record = [0.0; F];
        for (f, field) in self.0.iter().enumerate() {
            record[f] = field[l];
        }
        record
    }

    /// Store `record` as lane `l`'s.
    #[inline(always)]
    fn set_lane(&mut self, l: usize, record: [f64; F]) {
        for (field, v) in self.0.iter_mut().zip(record) {
            field[l] = v;
        }
    }
}

/// A recorder that computes the [`Indicators`] of `L` lockstep lanes as the run goes —
/// the one implementation of the formulas, in structure-of-arrays form so the lane
/// loop vectorises. It keeps only `ū` and `ÿs` per sample (ψ4 and ψ5 need the mean
/// magnitude first); reuse one across runs to avoid allocation.
#[derive(Clone, Debug)]
pub struct IndicatorLanes<const L: usize> {
    kt: f64,
    static_load: f64,
    n: usize,
    /// The [`FitnessSums`] of every lane, field by field.
    fitness: FieldLanes<6, L>,
    /// The [`ExtraSums`] of every lane, field by field (so that the lane loop vectorises).
    extra: FieldLanes<8, L>,
    u: Vec<[f64; L]>,
    acc: Vec<[f64; L]>,
    /// One accumulator per lane when the comfort indicators are wanted.
    comfort: Vec<ComfortAccumulator>,
}

/// The single-run indicator recorder: a [`Recorder`].
pub type IndicatorRecorder = IndicatorLanes<1>;

impl<const L: usize> IndicatorLanes<L> {
    /// A recorder for runs of `car`.
    pub fn new(car: &QuarterCar) -> Self {
        Self {
            kt: car.params().tire_stiffness,
            static_load: car.static_tire_load(),
            ..Self::zeroed()
        }
    }

    /// This recorder with the sample buffers of a fitness loop's
    /// [`crate::FitnessBuffers`] (the same `ū`, `ÿs` per sample and lane): a thread that
    /// ran the fitness loop then records without allocating fresh memory, whose first
    /// touch (a page fault per 4 KiB) costs about as much as a run.
    pub fn reusing(mut self, buffers: crate::FitnessBuffers<L>) -> Self {
        (self.u, self.acc) = buffers.into_parts();
        self
    }

    /// Also accumulate the comfort indicators of `a_w` sampled every `ts` (s).
    pub fn with_comfort(mut self, ts: f64) -> Self {
        self.comfort = (0..L).map(|_| ComfortAccumulator::new(ts)).collect();
        self
    }

    /// The indicators of lane `l` over the samples recorded since the last `start`.
    pub fn lane(&self, l: usize) -> Indicators {
        self.all()[l]
    }

    /// The indicators of every lane (ψ4 and ψ5 computed for all lanes in one pass).
    pub fn all(&self) -> [Indicators; L] {
        let fitness = core::array::from_fn(|l| FitnessSums::from_fields(self.fitness.lane(l)));
        let psi = FitnessSums::finish(&fitness, &self.u[..self.n], &self.acc[..self.n]);
        core::array::from_fn(|l| {
            let comfort = self.comfort.get(l).map_or(Comfort::NAN, |c| c.finish());
            ExtraSums::from_fields(self.extra.lane(l)).indicators(
                psi[l],
                self.n,
                self.static_load,
                comfort,
            )
        })
    }

    fn restart(&mut self, n: usize) {
        let mut fresh = Self {
            u: std::mem::take(&mut self.u),
            acc: std::mem::take(&mut self.acc),
            comfort: std::mem::take(&mut self.comfort),
            ..Self {
                kt: self.kt,
                static_load: self.static_load,
                ..Self::zeroed()
            }
        };
        // Only grow the sample buffers: every sample up to `n` is written before it is
        // read (`all` reads the first `n` recorded), so what a previous run left beyond
        // is never seen — and not re-zeroing 2·n·L values per run saves a memset of
        // about a megabyte per 8-lane batch.
        if fresh.u.len() < n {
            fresh.u.resize(n, [0.0; L]);
            fresh.acc.resize(n, [0.0; L]);
        }
        fresh.comfort.iter_mut().for_each(ComfortAccumulator::reset);
        *self = fresh;
    }

    fn zeroed() -> Self {
        Self {
            kt: 0.0,
            static_load: 0.0,
            n: 0,
            fitness: FieldLanes([[0.0; L]; 6]),
            extra: FieldLanes([[0.0; L]; 8]),
            u: Vec::new(),
            acc: Vec::new(),
            comfort: Vec::new(),
        }
    }

    #[inline(always)]
    fn add(&mut self, s: &LaneSample<L>) {
        let k = self.n;
        self.n += 1;
        for l in 0..L {
            let (ys, yus) = (s.x[0][l], s.x[2][l]);
            let (a, u) = (s.ys_ddot[l], s.u[l]);
            let mut extra = ExtraSums::from_fields(self.extra.lane(l));
            extra.add(self.kt, ys, yus, s.y0, u, a);
            self.extra.set_lane(l, extra.fields());
            let mut fitness = FitnessSums::from_fields(self.fitness.lane(l));
            fitness.add(Some(s.x1r), ys, u, s.u_dot[l], a);
            self.fitness.set_lane(l, fitness.fields());
        }
        // sized by `start` (the loop records exactly the `n` samples it announced; the
        // sample-by-sample `Recorder` grows them first if more come): no call here, so
        // that the sums can stay in registers
        self.u[k] = s.u;
        self.acc[k] = s.ys_ddot;
        for (l, c) in self.comfort.iter_mut().enumerate() {
            c.push(s.a_w[l]);
        }
    }
}

impl IndicatorLanes<1> {
    /// The indicators of the samples recorded since the last `start`.
    pub fn finish(&self) -> Indicators {
        self.lane(0)
    }
}

impl<const L: usize> LaneRecorder<L> for IndicatorLanes<L> {
    /// The recorder itself, moved into the loop for the run and back by `finish`.
    type Run = Self;
    fn start(&mut self, n: usize) -> Self {
        self.restart(n);
        let empty = Self {
            u: Vec::new(),
            acc: Vec::new(),
            comfort: Vec::new(),
            ..*self
        };
        std::mem::replace(self, empty)
    }
    #[inline(always)]
    fn record<C: Lanes<L>>(&mut self, run: &mut Self, s: &LaneSample<L>, _: &C) {
        run.add(s);
    }
    fn finish(&mut self, run: Self) {
        *self = run;
    }
}

impl Recorder for IndicatorLanes<1> {
    fn start(&mut self, n: usize) {
        self.restart(n);
    }
    #[inline]
    fn record(&mut self, s: &Sample) {
        // grow only if more samples come than announced
        if self.n >= self.u.len() {
            self.u.resize(self.n + 1, [0.0; 1]);
            self.acc.resize(self.n + 1, [0.0; 1]);
        }
        self.add(&LaneSample {
            k: s.k,
            t: s.t,
            x: s.x.map(|v| [v]),
            y0: s.y0,
            x1r: s.x1r,
            d: s.d,
            u: [s.u],
            u_cmd: [s.u_cmd],
            f_act: [s.f_act],
            ys_ddot: [s.ys_ddot],
            u_dot: [s.u_dot],
            meas: s.meas.map(|v| [v]),
            car_meas: s.car_meas.map(|v| [v]),
            a_w: [s.a_w],
            alive: [true],
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Indicators of a hand-made trace of the paper car (kt = 2500 N/m, static load
    /// 3.45·9.80665 N); columns not given are zero.
    fn of(cols: &[(&str, &[f64])]) -> Indicators {
        let n = cols[0].1.len();
        let mut tr = Trace {
            t: (0..n).map(|k| k as f64 * 1e-3).collect(),
            ..Default::default()
        };
        let zero = vec![0.0; n];
        for c in [
            &mut tr.ys,
            &mut tr.ys_dot,
            &mut tr.yus,
            &mut tr.yus_dot,
            &mut tr.y0,
            &mut tr.u,
            &mut tr.d,
            &mut tr.ys_ddot,
            &mut tr.u_dot,
        ] {
            *c = zero.clone();
        }
        for (name, v) in cols {
            let c = match *name {
                "ys" => &mut tr.ys,
                "yus" => &mut tr.yus,
                "y0" => &mut tr.y0,
                "u" => &mut tr.u,
                "ys_ddot" => &mut tr.ys_ddot,
                "u_dot" => &mut tr.u_dot,
                _ => unreachable!(),
            };
            *c = v.to_vec();
        }
        Indicators::from_trace(&tr, &QuarterCar::new(Default::default()).unwrap(), None)
    }

    // One test per formula of docs/model.md §5, each on a small array computed by hand.

    #[test]
    fn rci_is_rms_of_sprung_acceleration() {
        // sqrt((1 + 4 + 4)/3) = sqrt(3)
        let i = of(&[("ys_ddot", &[1.0, -2.0, 2.0])]);
        assert!((i.rci - 3f64.sqrt()).abs() < 1e-15);
        assert_eq!(i.max_abs_ys_ddot, 2.0);
    }

    #[test]
    fn rhi_is_rms_of_dynamic_tire_force() {
        // kt(yus − y0) = 2500·[0, 0.001, −0.002] = [0, 2.5, −5]; rms = sqrt(31.25/3)
        let i = of(&[("yus", &[0.0, 0.002, 0.001]), ("y0", &[0.0, 0.001, 0.003])]);
        assert!((i.rhi - (31.25f64 / 3.0).sqrt()).abs() < 1e-12);
        assert!((i.max_tire_force_ratio - 5.0 / (3.45 * 9.806_65)).abs() < 1e-12);
    }

    #[test]
    fn cei_is_rms_of_the_command() {
        // sqrt((0 + 4 + 1)/3)
        let i = of(&[("u", &[0.0, 2.0, -1.0])]);
        assert!((i.cei - (5.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert_eq!(i.max_abs_u, 2.0);
    }

    #[test]
    fn ci_and_psi2_are_rms_of_the_control_rate_including_the_first_zero() {
        // u̇ = [0, 2000, −3000]: sqrt(13e6/3) — the leading 0 counts in the mean
        let i = of(&[("u_dot", &[0.0, 2000.0, -3000.0])]);
        assert!((i.ci - (13e6f64 / 3.0).sqrt()).abs() < 1e-9);
        assert_eq!(i.psi2, i.ci);
    }

    #[test]
    fn psi1_is_a_sum_not_a_mean() {
        // |0 − 0.01| + |0 + 0.02| + |0 − 0| = 0.03
        let i = of(&[("ys", &[0.01, -0.02, 0.0])]);
        assert!((i.psi1 - 0.03).abs() < 1e-16);
    }

    #[test]
    fn psi3_counts_strict_sign_changes() {
        // + − − + 0 − + : (+,−), (−,+), and (−,+) at the end = 3; through 0 not counted
        let i = of(&[("ys_ddot", &[1.0, -1.0, -2.0, 3.0, 0.0, -1.0, 2.0])]);
        assert_eq!(i.psi3, 3);
        assert_eq!(of(&[("ys_ddot", &[0.0, 0.0, 1.0])]).psi3, 0);
        assert_eq!(of(&[("ys_ddot", &[5.0])]).psi3, 0);
    }

    #[test]
    fn psi4_is_the_deviation_from_the_mean_magnitude_of_the_command() {
        // u = [0, 2, −1]: mean|u| = 1; (|0−1| + |2−1| + |−1−1|)/3 = 4/3
        let i = of(&[("u", &[0.0, 2.0, -1.0])]);
        assert!((i.psi4 - 4.0 / 3.0).abs() < 1e-15);
        // [−1, −1]: mean|u| = 1, |−1 − 1| = 2: not the mean absolute deviation (0)
        assert_eq!(of(&[("u", &[-1.0, -1.0])]).psi4, 2.0);
    }

    #[test]
    fn psi5_is_the_deviation_from_the_mean_magnitude_of_the_acceleration() {
        // ÿs = [1, −2, 2]: mean|.| = 5/3; (2/3 + 11/3 + 1/3)/3 = 14/9
        let i = of(&[("ys_ddot", &[1.0, -2.0, 2.0])]);
        assert!((i.psi5 - 14.0 / 9.0).abs() < 1e-15);
    }

    #[test]
    fn suspension_travel() {
        // ys − yus = [0.01, −0.03, 0]: max 0.03, rms sqrt(0.001/3)
        let i = of(&[("ys", &[0.01, -0.02, 0.0]), ("yus", &[0.0, 0.01, 0.0])]);
        assert!((i.max_suspension_travel - 0.03).abs() < 1e-16);
        assert!((i.rms_suspension_travel - (0.001f64 / 3.0).sqrt()).abs() < 1e-16);
    }

    #[test]
    fn a_recorder_reused_across_runs_forgets_the_previous_run() {
        let car = QuarterCar::new(Default::default()).unwrap();
        let mut r = IndicatorRecorder::new(&car);
        let s = |k, a: f64| Sample {
            k,
            t: 0.0,
            x: [0.0; 4],
            y0: 0.0,
            x1r: 0.0,
            u: a,
            u_cmd: a,
            f_act: a,
            d: 0.0,
            ys_ddot: a,
            u_dot: 0.0,
            meas: [0.0; 4],
            car_meas: [0.0; crate::quarter_car::MAX_SIGNALS],
            a_w: 0.0,
            signals: Default::default(),
        };
        Recorder::start(&mut r, 2);
        Recorder::record(&mut r, &s(0, 1.0));
        Recorder::record(&mut r, &s(1, -1.0));
        assert_eq!(r.finish().psi3, 1);
        Recorder::start(&mut r, 2);
        Recorder::record(&mut r, &s(0, -1.0));
        Recorder::record(&mut r, &s(1, -1.0));
        let i = r.finish();
        assert_eq!(i.psi3, 0);
        assert_eq!(i.psi4, 2.0);
    }
}
