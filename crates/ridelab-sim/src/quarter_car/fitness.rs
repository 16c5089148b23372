//! The fitness-only loop: ψ1–ψ5 (eqs. 38–42) of `L` lockstep lanes and nothing else —
//! what a tuning run asks of every candidate, several times faster than the recording
//! loop ([`Simulator::run_lanes`]).
//!
//! It is the same loop made of the same parts — the controllers' law (written once over
//! [`Real`], see [`PackedLanes`]), [`ridelab_model::QuarterCar::sprung_acceleration_of`]
//! for `ÿs` (in its two halves: the suspension force `bs(ẏs − ẏus) + ks(ys − yus)` is
//! the one the law's equivalent control computed when its nominal model has the
//! plant's `bs` and `ks` — the same operations on the same values, done once), the
//! control rate, the state step `x_{k+1} = Φ·x_k + Γ·ū_k + w_k` in the fused form of
//! [`crate::Simulator::run_lanes`] and [`FitnessSums`] — so each lane's ψ1–ψ5 are bit
//! for bit those of the recording loop with an [`crate::IndicatorLanes`] (tested). The
//! lanes are packed in SIMD vectors ([`crate::simd`]: eight per AVX-512 register, four
//! per AVX2 register, one without either), and a bank of several vectors advances them
//! side by side, so that the processor overlaps their dependency chains (state → `σ` →
//! `√|σ|` → command → state).
//!
//! What it leaves out is what makes the recording loop slow: a sample record per step,
//! the divergence bookkeeping per step (it keeps each lane's largest `|x|²` instead, and
//! compares it with the limit at the end: a lane is diverged if its command was ever
//! non-finite or its state ever outside [`crate::DIVERGENCE_LIMIT`] — the recording
//! loop's verdict, without the sample at which it happened), and every indicator beyond
//! ψ1–ψ5.
//!
//! It covers the loops with any force actuator, with or without a reference, and with
//! the realistic loop's parts written over the same vectors (docs/model.md §8–§10): the
//! sensors' noise, quantisation and differenced velocities, the command path's
//! saturation, rate limit and delay, and the comfort filter with the ISO 2631 indicators
//! of its `a_w` (`ComfortLanes`). For the loops it does not cover (a car's
//! sensors and estimator, a semi-active damper) [`Simulator::fitness_lanes`] returns
//! `None` and the caller uses the recording loop.
//!
//! The realistic parts are one more instance of the kernel (`REAL`), taken when the loop
//! has any of them, so that the ideal loop's instance stays as it was. In it:
//! - the law reads the sensors' measurement `m_k` ([`crate::sensors`]), and `ÿs` is
//!   formed from the true state (the law's suspension force is then not shared);
//! - the command `c_k` goes through the path ([`crate::chain`]): the rate-limited value
//!   `r_k` is written straight into the record of the applied commands at `k + D`, and
//!   `ū_k` is read back from it (zero for `k < D`), so the delay line is the record
//!   itself;
//! - a lane is diverged as soon as its `c_k` is not finite (the recording loop's verdict:
//!   a saturated infinite command would otherwise go unseen);
//! - the comfort filter's state `z` (which never feeds back into the loop) is advanced
//!   in the second loop over each block, from the block's states and commands, and its
//!   `a_w` goes to the lanes' comfort sums there.
//!
//! **Lanes on plants of their own** ([`Simulator::indicator_plants`], `PLANTS`: a
//! robustness study's batch of plants, one per lane, on one loop). Each vector's lanes
//! take their plant's Φ, Γ, `x0`, `1/ms`, `bs`, `ks`, `kt` and comfort filter
//! (`Φ_zz`, `Φ_zx`, `Γ_z`) loaded lane by lane once, and its forcing `w_k` and filter
//! forcing `w_{z,k}` gathered lane by lane at each step; what the plants share (the road
//! and disturbance samples, the sensors' noise, the command path, the law's nominal
//! model) is read as for one plant. Every lane then does its own plant's operations in
//! the one-plant order, so it is bit for bit that plant run alone; the law's suspension
//! force is never shared (the same value: see above).

use ridelab_control::lanes::PackedLanes;
use ridelab_control::Reference;

use super::{Inputs, Kernel, Simulator, Stage};
use crate::comfort::{window_len, Comfort, ComfortLanes};
use crate::indicators::{ExtraSums, Fitness, FitnessSums, Indicators};
use crate::simd::{lanes_of, Vector};
use crate::{Velocity, DIVERGENCE_LIMIT};
use ridelab_model::QuarterCar;

/// Each lane's fitness (`None`: diverged), sums beyond ψ1–ψ5 (zero unless asked for)
/// and comfort indicators ([`Comfort::NAN`] unless asked for).
type Lanes<const L: usize> = ([Option<Fitness>; L], [ExtraSums<f64>; L], [Comfort; L]);

/// The per-sample commands and accelerations that ψ4 and ψ5 need (`n·L` of each), and
/// with the comfort filter the MTVV window's buffer (`N_w·L`), kept between runs so that
/// a tuning run allocates them once per thread.
#[derive(Clone, Debug, Default)]
pub struct FitnessBuffers<const L: usize> {
    u: Vec<[f64; L]>,
    acc: Vec<[f64; L]>,
    window: Vec<[f64; L]>,
}

impl<const L: usize> FitnessBuffers<L> {
    /// The two sample buffers, for a recorder that keeps the same samples
    /// ([`crate::IndicatorLanes::reusing`]): memory already touched is cheaper than
    /// fresh pages.
    pub(crate) fn into_parts(self) -> (Vec<[f64; L]>, Vec<[f64; L]>) {
        (self.u, self.acc)
    }
}

impl Simulator {
    /// ψ1–ψ5 of `L` closed loops controlled by the lanes of `controllers` (from their
    /// reset state; the bank itself is not changed), or `None` when this simulator's
    /// loop is not one the fitness-only loop covers (see the module docs). A lane whose
    /// loop diverged is `None`.
    pub fn fitness_lanes<C: PackedLanes<L>, const L: usize>(
        &self,
        controllers: &C,
        buffers: &mut FitnessBuffers<L>,
    ) -> Option<[Option<Fitness>; L]> {
        self.sums_lanes::<C, L, false, false>(&[self; L], controllers, buffers)
            .map(|(fitness, _, _)| fitness)
    }

    /// Every [`Indicators`] of `L` closed loops, bit for bit those of the recording loop
    /// with an [`crate::IndicatorLanes`] (with its comfort accumulators when this
    /// simulator has the comfort filter; NaN comfort without): the fitness-only loop also
    /// adding [`ExtraSums`] from its block of samples. `None` when the loop is not one
    /// the fitness-only loop covers; a lane whose loop diverged is `None`.
    pub fn indicator_lanes<C: PackedLanes<L>, const L: usize>(
        &self,
        controllers: &C,
        buffers: &mut FitnessBuffers<L>,
    ) -> Option<[Option<Indicators>; L]> {
        let static_load = self.plant.car().static_tire_load();
        self.sums_lanes::<C, L, true, false>(&[self; L], controllers, buffers)
            .map(|(fitness, extra, comfort)| {
                core::array::from_fn(|l| {
                    fitness[l].map(|f| extra[l].indicators(f, self.n, static_load, comfort[l]))
                })
            })
    }

    /// [`Self::indicator_lanes`] with every lane on its own plant: lane `l` is lane `l`
    /// of `controllers` on `plants[l]`, bit for bit that lane run alone on
    /// `plants[l].indicator_lanes` (the same operations on its own Φ, Γ, forcing, car and
    /// comfort filter, loaded lane by lane). `None` when the loop is not one the
    /// fitness-only loop covers, or the simulators differ in more than their plant's
    /// parameters: the samples, sample time, road and disturbance samples, sensors,
    /// command path, comfort filter and state count must be the same, with no reference
    /// and the inputs precomputed (robustness's plants: [`Self::with_plan`]).
    pub fn indicator_plants<C: PackedLanes<L>, const L: usize>(
        plants: &[&Simulator; L],
        controllers: &C,
        buffers: &mut FitnessBuffers<L>,
    ) -> Option<[Option<Indicators>; L]> {
        let first = plants.first()?;
        let same = |s: &Simulator| {
            s.n == first.n
                && s.ts.to_bits() == first.ts.to_bits()
                && s.reference.is_empty()
                && s.plant.states() == first.plant.states()
                && s.sensors == first.sensors
                && s.path == first.path
                && s.has_comfort_filter() == first.has_comfort_filter()
                && s.stream.is_none()
                && s.road() == first.road()
                && s.disturbance() == first.disturbance()
        };
        if !plants.iter().all(|s| same(s)) {
            return None;
        }
        first
            .sums_lanes::<C, L, true, true>(plants, controllers, buffers)
            .map(|(fitness, extra, comfort)| {
                core::array::from_fn(|l| {
                    let static_load = plants[l].plant.car().static_tire_load();
                    fitness[l].map(|f| extra[l].indicators(f, first.n, static_load, comfort[l]))
                })
            })
    }

    /// The fitness-only loop's sums, with the [`ExtraSums`] (`EXTRA`) and the comfort
    /// indicators (`EXTRA` and the comfort filter); `None` for a loop it does not cover.
    fn sums_lanes<C: PackedLanes<L>, const L: usize, const EXTRA: bool, const PLANTS: bool>(
        &self,
        plants: &[&Simulator; L],
        controllers: &C,
        buffers: &mut FitnessBuffers<L>,
    ) -> Option<Lanes<L>> {
        if self.sensing.is_some() || self.damper.is_some() {
            return None;
        }
        let comfort = EXTRA && self.has_comfort_filter();
        let real = comfort || !(self.sensors.is_ideal() && self.path.is_ideal());
        if buffers.u.len() < self.n {
            buffers.u.resize(self.n, [0.0; L]);
            buffers.acc.resize(self.n, [0.0; L]);
        }
        let nw = if comfort { window_len(self.ts) } else { 0 };
        if buffers.window.len() < nw {
            buffers.window.resize(nw, [0.0; L]);
        }
        let n = self.n;
        let records = Records {
            u: &mut buffers.u[..n],
            acc: &mut buffers.acc[..n],
            window: &mut buffers.window[..nw],
        };
        // the realistic loop's instance has the extra sums whatever `EXTRA` (one instance
        // for both; they cost little beside its other parts)
        Some(match (&self.kernel, real) {
            (Kernel::Four(s), false) => self.fitness_dispatch::<C, 4, L, EXTRA, false, PLANTS>(
                s,
                plants,
                controllers,
                records,
            ),
            (Kernel::Five(s), false) => self.fitness_dispatch::<C, 5, L, EXTRA, false, PLANTS>(
                s,
                plants,
                controllers,
                records,
            ),
            (Kernel::Four(s), true) => self.fitness_dispatch::<C, 4, L, true, true, PLANTS>(
                s,
                plants,
                controllers,
                records,
            ),
            (Kernel::Five(s), true) => self.fitness_dispatch::<C, 5, L, true, true, PLANTS>(
                s,
                plants,
                controllers,
                records,
            ),
        })
    }

    fn fitness_dispatch<
        C: PackedLanes<L>,
        const N: usize,
        const L: usize,
        const EXTRA: bool,
        const REAL: bool,
        const PLANTS: bool,
    >(
        &self,
        stage: &Stage<N>,
        plants: &[&Simulator; L],
        controllers: &C,
        records: Records<'_, L>,
    ) -> Lanes<L> {
        #[cfg(target_arch = "x86_64")]
        {
            // (`Can::…::BANK` first: the instruction set's kernel is compiled only for
            // banks of its whole vectors)
            if Can::<crate::simd::F64x8, 1, L>::BANK && std::is_x86_feature_detected!("avx512f") {
                // SAFETY: the processor supports AVX-512F, checked just above.
                return unsafe {
                    self.fitness_avx512::<C, N, L, EXTRA, REAL, PLANTS>(
                        stage,
                        plants,
                        controllers,
                        records,
                    )
                };
            }
            if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
                // SAFETY: the processor supports AVX2 and FMA, checked just above.
                return unsafe {
                    if Can::<crate::simd::F64x4, 1, L>::BANK {
                        self.fitness_avx2::<crate::simd::F64x4, C, N, L, EXTRA, REAL, PLANTS>(
                            stage,
                            plants,
                            controllers,
                            records,
                        )
                    } else {
                        self.fitness_avx2::<f64, C, N, L, EXTRA, REAL, PLANTS>(
                            stage,
                            plants,
                            controllers,
                            records,
                        )
                    }
                };
            }
        }
        self.fitness_kernel::<f64, C, N, L, EXTRA, REAL, PLANTS>(
            stage,
            plants,
            controllers,
            records,
        )
    }

    /// [`Self::fitness_kernel`] on eight lanes per AVX-512 register.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,fma")]
    fn fitness_avx512<
        C: PackedLanes<L>,
        const N: usize,
        const L: usize,
        const EXTRA: bool,
        const REAL: bool,
        const PLANTS: bool,
    >(
        &self,
        stage: &Stage<N>,
        plants: &[&Simulator; L],
        controllers: &C,
        records: Records<'_, L>,
    ) -> Lanes<L> {
        self.fitness_kernel::<crate::simd::F64x8, C, N, L, EXTRA, REAL, PLANTS>(
            stage,
            plants,
            controllers,
            records,
        )
    }

    /// [`Self::fitness_kernel`] compiled for AVX2 and FMA: on four lanes per register
    /// (`V` = `F64x4`), or lane by lane (`f64`: a bank that is not whole vectors, of 1, 2
    /// or 3 lanes) with its fused multiply-adds as single instructions, where the
    /// portable build calls the C library's `fma` for each. The same bits.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn fitness_avx2<
        V: Vector,
        C: PackedLanes<L>,
        const N: usize,
        const L: usize,
        const EXTRA: bool,
        const REAL: bool,
        const PLANTS: bool,
    >(
        &self,
        stage: &Stage<N>,
        plants: &[&Simulator; L],
        controllers: &C,
        records: Records<'_, L>,
    ) -> Lanes<L> {
        self.fitness_kernel::<V, C, N, L, EXTRA, REAL, PLANTS>(stage, plants, controllers, records)
    }

    #[inline(always)]
    fn fitness_kernel<
        V: Vector,
        C: PackedLanes<L>,
        const N: usize,
        const L: usize,
        const EXTRA: bool,
        const REAL: bool,
        const PLANTS: bool,
    >(
        &self,
        stage: &Stage<N>,
        plants: &[&Simulator; L],
        bank: &C,
        records: Records<'_, L>,
    ) -> Lanes<L> {
        // the zero reference as a constant: its operations fold away; and the law's
        // nominal suspension force is the plant's when the nominal model has the plant's
        // bs and ks (the same operations on the same values): then computed once. (Two
        // instances for the zero reference, where tuning spends its time, one otherwise;
        // the realistic loop's law reads measurements, not the state: never shared.)
        let car = self.plant.car().params();
        // (lanes on plants of their own: never, whatever the first plant's)
        let shared = !PLANTS
            && bank.nominal().is_some_and(|m| {
                m.suspension_damping.to_bits() == car.suspension_damping.to_bits()
                    && m.suspension_stiffness.to_bits() == car.suspension_stiffness.to_bits()
            });
        let zref = self.reference.is_empty();
        if REAL {
            return match zref {
                true => self.fitness_passes::<V, C, N, L, true, false, true, true, PLANTS>(
                    stage, plants, bank, records,
                ),
                false => self.fitness_passes::<V, C, N, L, false, false, true, true, PLANTS>(
                    stage, plants, bank, records,
                ),
            };
        }
        match (zref, shared) {
            (true, true) => self.fitness_passes::<V, C, N, L, true, true, EXTRA, false, PLANTS>(
                stage, plants, bank, records,
            ),
            (true, false) => self.fitness_passes::<V, C, N, L, true, false, EXTRA, false, PLANTS>(
                stage, plants, bank, records,
            ),
            (false, _) => self.fitness_passes::<V, C, N, L, false, false, EXTRA, false, PLANTS>(
                stage, plants, bank, records,
            ),
        }
    }

    #[inline(always)]
    fn fitness_passes<
        V: Vector,
        C: PackedLanes<L>,
        const N: usize,
        const L: usize,
        const ZREF: bool,
        const SHARED: bool,
        const EXTRA: bool,
        const REAL: bool,
        const PLANTS: bool,
    >(
        &self,
        stage: &Stage<N>,
        plants: &[&Simulator; L],
        bank: &C,
        records: Records<'_, L>,
    ) -> Lanes<L> {
        let Records { u, acc, window } = records;
        let mut out = Out {
            u_record: u,
            acc_record: acc,
            window,
            comfort: [Comfort::NAN; L],
            sums: [FitnessSums::<f64>::zero(); L],
            extra: [ExtraSums::<f64>::zero(); L],
            deviations: [[0.0f64; 2]; L],
            flags: [0.0f64; L],
        };
        // vectors of 8 lanes side by side, at most 16 lanes per pass (more would not
        // fit the registers)
        let per_pass = (16 / V::W).max(1) * V::W;
        let mut first = 0;
        // one pass of `G` vectors of type `T` from lane `first`
        macro_rules! pass {
            ($t:ty, $g:literal) => {
                self.fitness_pass::<$t, C, N, L, $g, ZREF, SHARED, EXTRA, REAL, PLANTS>(
                    stage, plants, bank, first, &mut out,
                )
            };
        }
        while first < L {
            let width = per_pass.min(L - first);
            // (each test of `Can` first: a pass that cannot occur is not compiled)
            let g = width / V::W;
            let done = if Can::<V, 16, L>::PASS && g == 16 {
                pass!(V, 16)
            } else if Can::<V, 8, L>::PASS && g == 8 {
                pass!(V, 8)
            } else if Can::<V, 4, L>::PASS && g == 4 {
                pass!(V, 4)
            } else if Can::<V, 2, L>::PASS && g == 2 {
                pass!(V, 2)
            } else if Can::<V, 1, L>::PASS && L - first >= V::W {
                // one vector at a time for what is left, then lane by lane
                pass!(V, 1)
            } else if Can::<V, 1, L>::TAIL {
                pass!(f64, 1)
            } else {
                unreachable!("a bank of whole vectors has no tail")
            };
            first += done;
        }
        let psi = FitnessSums::finish_with(&out.sums, self.n, out.deviations);
        let flags = out.flags;
        (
            core::array::from_fn(|l| (flags[l] == 0.0).then_some(psi[l])),
            out.extra,
            out.comfort,
        )
    }

    /// One pass over the samples for lanes `first .. first + G·W` of the bank: `G`
    /// vectors advanced side by side. Returns `G·W`, the lanes done. Inlined into the
    /// instruction set's kernel when optimised; a function of its own otherwise, so that
    /// an unoptimised kernel's frame stays small (build.rs).
    #[cfg_attr(not(unoptimized), inline(always))]
    #[cfg_attr(unoptimized, inline(never))]
    fn fitness_pass<
        V: Vector,
        C: PackedLanes<L>,
        const N: usize,
        const L: usize,
        const G: usize,
        const ZREF: bool,
        const SHARED: bool,
        const EXTRA: bool,
        const REAL: bool,
        const PLANTS: bool,
    >(
        &self,
        stage: &Stage<N>,
        plants: &[&Simulator; L],
        bank: &C,
        first: usize,
        out: &mut Out<'_, L>,
    ) -> usize {
        let n = self.n;
        // the whole run's inputs at once (computed on demand for a run whose inputs are
        // otherwise generated block by block: see `Simulator::whole`)
        let inputs = self.whole(stage);
        let road = &inputs.samples[ridelab_model::plant::ROAD][..];
        let disturbance = &inputs.samples[ridelab_model::plant::DISTURBANCE][..];
        let forcing = &inputs.forcing[..];
        let at = |g: usize| first + g * V::W;
        let car = self.plant.car();
        let inv_ts = V::splat(1.0 / self.ts);
        let inv_ms = V::splat(self.plant.inv_sprung_mass());
        let lim2 = DIVERGENCE_LIMIT * DIVERGENCE_LIMIT;
        let phi: [[V; N]; N] =
            core::array::from_fn(|i| core::array::from_fn(|j| V::splat(stage.phi[i][j])));
        let gamma: [V; N] = core::array::from_fn(|i| V::splat(stage.gamma[i]));
        // Lanes on plants of their own (`PLANTS`): lane `first + j`'s simulator, stage
        // and inputs (this simulator's in every lane otherwise), and per vector `g` its
        // lanes' Φ, Γ, x0, 1/ms, (bs, ks), kt and comfort filter, loaded lane by lane.
        let lane_sim = |j: usize| {
            if PLANTS && first + j < L {
                plants[first + j]
            } else {
                self
            }
        };
        let lane_stage = |j: usize| -> &Stage<N> {
            if PLANTS {
                lane_sim(j)
                    .stage_of::<N>()
                    .expect("plants of one state count")
            } else {
                stage
            }
        };
        let lane_inputs: [&Inputs<N>; 16] = core::array::from_fn(|j| {
            if PLANTS {
                lane_sim(j).whole(lane_stage(j))
            } else {
                inputs
            }
        });
        let per_lane = |g: usize, f: &dyn Fn(&Simulator, &Stage<N>) -> f64| -> V {
            let mut a = [0.0; 16];
            for (l, v) in a.iter_mut().enumerate().take(V::W) {
                let j = g * V::W + l;
                *v = f(lane_sim(j), lane_stage(j));
            }
            V::load(&a[..])
        };
        let (plant_phi, plant_gamma): ([[[V; N]; N]; G], [[V; N]; G]) = if PLANTS {
            (
                core::array::from_fn(|g| {
                    core::array::from_fn(|i| {
                        core::array::from_fn(|j| per_lane(g, &|_, s| s.phi[i][j]))
                    })
                }),
                core::array::from_fn(|g| core::array::from_fn(|i| per_lane(g, &|_, s| s.gamma[i]))),
            )
        } else {
            // (unused: this simulator's Φ and Γ are read directly)
            ([[[V::splat(0.0); N]; N]; G], [[V::splat(0.0); N]; G])
        };
        let plant_car: [(V, (V, V), V); G] = core::array::from_fn(|g| {
            if PLANTS {
                let p = |f: fn(&ridelab_model::QuarterCarParams) -> f64| {
                    per_lane(g, &|s, _| f(s.plant.car().params()))
                };
                (
                    per_lane(g, &|s, _| s.plant.inv_sprung_mass()),
                    (p(|c| c.suspension_damping), p(|c| c.suspension_stiffness)),
                    p(|c| c.tire_stiffness),
                )
            } else {
                let c = car.params();
                (
                    inv_ms,
                    (
                        V::splat(c.suspension_damping),
                        V::splat(c.suspension_stiffness),
                    ),
                    V::splat(c.tire_stiffness),
                )
            }
        });
        // a non-finite command is found through the state it makes non-finite
        assert!(
            (0..G * V::W).all(|j| lane_stage(j).gamma.iter().any(|g| *g != 0.0)),
            "the command moves the state"
        );
        let Out {
            u_record,
            acc_record,
            window,
            ..
        } = out;
        let mut packed: [C::Packed<V>; G] =
            core::array::from_fn(|g| bank.pack(|a: &[f64; L]| V::load(&a[at(g)..])));
        let mut x: [[V; N]; G] =
            core::array::from_fn(|g| core::array::from_fn(|i| per_lane(g, &|_, s| s.x0[i])));
        let mut u_prev = [V::splat(0.0); G];
        let mut sums = [FitnessSums::<V>::zero(); G];
        let mut extra = [ExtraSums::<V>::zero(); G];
        let mut flags = [V::splat(0.0); G];
        // the largest |x|² so far, per lane
        let mut peaks = [V::splat(0.0); G];
        let reference = |k: usize| {
            if ZREF {
                // the zero reference with negative zeros: `−0 − x` is `−x` and `x + (−0)`
                // is `x` bit for bit, so the compiler folds those operations away, where
                // `+0 − x` and `x + (+0)` differ from them in the sign of a zero result.
                // A zero's sign never changes a nonzero value in the laws (no division
                // by, or copying the sign of, a reference-derived zero), and ψ1–ψ5 are
                // sums of magnitudes, counts of products `< 0` and a square root of a
                // sum of squares: the lanes' fitness is bit for bit that of the
                // recording loop's `+0` reference (tested).
                Reference {
                    position: -0.0,
                    velocity: -0.0,
                    acceleration: -0.0,
                }
            } else {
                self.reference[k]
            }
        };
        // The realistic loop (`REAL`): the sensors (docs/model.md §9: `m_i = Q_i(s_i +
        // σ_i·n_i)`, differenced velocities from the previous measured positions), the
        // command path (§8: saturation, rate limit from `r_{k−1}`, delay `D` through the
        // record of `ū`) and the comfort filter (§10), each as its scalar stage does it
        // (`SensorLanes::measure_with`, `PathLanes::apply`, `FilterStage`), on vectors.
        let sensors = &self.sensors;
        let ideal_sensors = sensors.is_ideal();
        let difference = sensors.velocity == Velocity::Difference;
        let noise = &inputs.noise[..];
        let quantization = sensors.quantization;
        let ts = V::splat(self.ts);
        let mut positions = [[V::splat(0.0); 2]; G];
        let ideal_path = self.path.is_ideal();
        let force_limit = V::splat(self.path.force_limit);
        let rate_step = V::splat(self.path.rate_limit * self.ts);
        let delay = self.path.delay_samples;
        let mut r_prev = [V::splat(0.0); G];
        if REAL && !ideal_path {
            // `ū_k = 0` for `k < D`: those records are read before any is written
            for row in u_record.iter_mut().take(delay.min(n)) {
                for g in 0..G {
                    V::splat(0.0).store(&mut row[at(g)..]);
                }
            }
        }
        let filter = match &stage.filter {
            Some(f) if REAL && !window.is_empty() => Some(f),
            _ => None,
        };
        let filter_forcing = &inputs.filter[..];
        // each lane's filter, by vector (`PLANTS`)
        let plant_filter: [Option<crate::augment::FilterLanes<V, N, 1>>; G] =
            core::array::from_fn(|g| {
                (PLANTS && filter.is_some()).then(|| {
                    let stages: [&crate::FilterStage<N, 1>; 16] = core::array::from_fn(|l| {
                        let j = (g * V::W + l).min(G * V::W - 1);
                        lane_stage(j)
                            .filter
                            .as_ref()
                            .expect("plants with the filter")
                    });
                    crate::FilterStage::lanes::<V>(&stages[..V::W])
                })
            });
        // one plant's filter (`!PLANTS`): its coefficients splat once, so that the update
        // reads them as vectors (a multiplication with a memory operand) rather than
        // broadcasting each one every sample (a load and a multiplication): the same
        // operations on the same values
        let shared_filter: Option<crate::augment::FilterLanes<V, N, 1>> = match filter {
            Some(f) if !PLANTS => Some(crate::FilterStage::lanes::<V>(&[f; 16][..V::W])),
            _ => None,
        };
        // (every lane's `Φ_zz` block diagonal, or the full update for all)
        let plant_blocks = PLANTS
            && (0..G * V::W).all(|j| lane_stage(j).filter.as_ref().is_some_and(|f| f.blocks));
        let mut z = [[V::splat(0.0); 8]; G];
        let mut comfort = [ComfortLanes::<V>::new(window.len()); G];
        // Blocks of samples: the loop proper keeps only what the dependency chain needs
        // in registers (states, controller states, flags) and writes `ū`, `ÿs` and `ys`
        // out; a second loop then adds the block to the sums, reading it back from L1,
        // one vector at a time over the whole block, so that its sums and its comfort
        // filter's states stay in registers (the same additions in the same order).
        // (All in one loop, the sums of two vectors side by side crowd the states out of
        // the registers, and every step then waits on reloading them.) The realistic
        // loop also keeps the block's states, for its comfort filter: its blocks are
        // shorter, so that they stay in L1.
        const BLOCK: usize = 64;
        const REAL_BLOCK: usize = 32;
        let block = if REAL { REAL_BLOCK } else { BLOCK };
        let mut ys_block = [[V::splat(0.0); G]; BLOCK];
        // `yus` too when the indicators beyond ψ1–ψ5 are wanted
        let mut yus_block = [[V::splat(0.0); G]; BLOCK];
        let mut x_block = [[[V::splat(0.0); N]; G]; REAL_BLOCK];
        let mut k0 = 0;
        while k0 < n {
            let k1 = (k0 + block).min(n);
            for k in k0..k1 {
                let r = reference(k);
                let d = V::splat(disturbance[k]);
                for g in 0..G {
                    let xs = &x[g];
                    let state = [xs[0], xs[1], xs[2], xs[3]];
                    let meas = if REAL && !ideal_sensors {
                        let mut m = [V::splat(0.0); 4];
                        for i in 0..4 {
                            // `+ n` also without noise (`+ 0`), as the scalar stage: it
                            // turns a −0 into +0
                            let w = V::splat(noise.get(k).map_or(0.0, |w| w[i]));
                            let s = state[i] + w;
                            let q = quantization[i];
                            m[i] = if q > 0.0 {
                                let q = V::splat(q);
                                q * (s / q).round()
                            } else {
                                s
                            };
                        }
                        if difference {
                            for (j, p) in [0, 2].into_iter().enumerate() {
                                let pos = m[p];
                                m[p + 1] = if k == 0 {
                                    V::splat(0.0)
                                } else {
                                    (pos - positions[g][j]) / ts
                                };
                                positions[g][j] = pos;
                            }
                        }
                        m
                    } else {
                        state
                    };
                    let (command, law_suspension) =
                        C::packed_commands(&mut packed[g], &meas, &r, self.ts);
                    let u = if REAL && !ideal_path {
                        // the recording loop's verdict on the controller's own output
                        flags[g] = command.flag_unless_finite(flags[g]);
                        let s = command.clamp_sym(force_limit);
                        let r = s.clamp_between(r_prev[g] - rate_step, r_prev[g] + rate_step);
                        r_prev[g] = r;
                        if delay == 0 {
                            r
                        } else {
                            if k + delay < n {
                                r.store(&mut u_record[k + delay][at(g)..]);
                            }
                            V::load(&u_record[k][at(g)..])
                        }
                    } else {
                        command
                    };
                    let force = if N > 4 { xs[4] } else { u };
                    let (inv_ms, coefficients, _) = plant_car[g];
                    let suspension = match law_suspension {
                        Some(s) if SHARED => s,
                        _ if PLANTS => QuarterCar::suspension_force_given(coefficients, state),
                        _ => car.suspension_force_of(state),
                    };
                    let a = QuarterCar::sprung_acceleration_given(suspension, force, d, inv_ms);
                    ys_block[k - k0][g] = xs[0];
                    if EXTRA {
                        yus_block[k - k0][g] = xs[2];
                    }
                    if REAL {
                        x_block[k - k0][g] = *xs;
                    }
                    u.store(&mut u_record[k][at(g)..]);
                    a.store(&mut acc_record[k][at(g)..]);
                    if k + 1 < n {
                        // the state step of `StepLanes::advance`, on vectors
                        let w = &forcing[k];
                        let (phi, gamma) = if PLANTS {
                            (&plant_phi[g], &plant_gamma[g])
                        } else {
                            (&phi, &gamma)
                        };
                        // a loop, not `array::from_fn`: its closure was not inlined,
                        // and every fma of the step became a call
                        let mut next = [V::splat(0.0); N];
                        for i in 0..N {
                            let w = if PLANTS {
                                let mut a = [0.0; 16];
                                for (l, v) in a.iter_mut().enumerate().take(V::W) {
                                    *v = lane_inputs[g * V::W + l].forcing[k][i];
                                }
                                V::load(&a[..])
                            } else {
                                V::splat(w[i])
                            };
                            next[i] = crate::step_row(&phi[i], &[gamma[i]], w, xs, &[u]);
                        }
                        // `in_range` of every state, on vectors, as the running maximum
                        // of |x|², compared with the limit once at the end: a state
                        // that is NaN stays NaN (every row of the step reads every
                        // component, and 0·NaN is NaN), which `peak` keeps, and one
                        // beyond the limit keeps the maximum beyond it. A non-finite
                        // command makes the next state non-finite (Γ ≠ 0), so this
                        // also catches it.
                        peaks[g] = crate::norm2(&next).peak(peaks[g]);
                        x[g] = next;
                    } else {
                        // the last command, which no state follows
                        flags[g] = u.flag_unless_finite(flags[g]);
                    }
                }
            }
            for g in 0..G {
                for k in k0..k1 {
                    let x1r = (!ZREF).then(|| self.reference[k].position);
                    let u = V::load(&u_record[k][at(g)..]);
                    let a = V::load(&acc_record[k][at(g)..]);
                    let u_dot = crate::rate_of(k, u, u_prev[g], inv_ts);
                    sums[g].add(x1r, ys_block[k - k0][g], u, u_dot, a);
                    if EXTRA {
                        let y0 = V::splat(road[k]);
                        let (ys, yus) = (ys_block[k - k0][g], yus_block[k - k0][g]);
                        extra[g].add(plant_car[g].2, ys, yus, y0, u, a);
                    }
                    if let Some(f) = filter {
                        // `a_w(t_k)` from `z_k`, then `z_{k+1}` from `z_k`, `x_k`, `ū_k`
                        comfort[g].push(f.output(&z[g]), window, at(g));
                        if k + 1 < n {
                            let xs = &x_block[k - k0][g];
                            z[g] = match &plant_filter[g] {
                                Some((phi_zz, phi_zx, gamma_z)) => {
                                    let mut wz = [[0.0; 16]; 8];
                                    for l in 0..V::W {
                                        let w = &lane_inputs[g * V::W + l].filter[k];
                                        for i in 0..8 {
                                            wz[i][l] = w[i];
                                        }
                                    }
                                    crate::augment::filter_step(
                                        (
                                            |i| V::load(&wz[i][..]),
                                            |m, i| gamma_z[m][i],
                                            |i, j| phi_zz[i][j],
                                            |i, j| phi_zx[i][j],
                                        ),
                                        plant_blocks,
                                        &z[g],
                                        xs,
                                        &[u],
                                    )
                                }
                                None => match &shared_filter {
                                    Some((phi_zz, phi_zx, gamma_z)) => {
                                        let wz = &filter_forcing[k];
                                        crate::augment::filter_step(
                                            (
                                                |i| V::splat(wz[i]),
                                                |m, i| gamma_z[m][i],
                                                |i, j| phi_zz[i][j],
                                                |i, j| phi_zx[i][j],
                                            ),
                                            f.blocks,
                                            &z[g],
                                            xs,
                                            &[u],
                                        )
                                    }
                                    None => f.advance_with(&filter_forcing[k], &z[g], xs, &[u]),
                                },
                            };
                        }
                    }
                    u_prev[g] = u;
                }
            }
            k0 = k1;
        }
        // ψ4 and ψ5 need the mean magnitudes of the whole run: a second pass over the
        // records, on this pass's vectors (the compiler's own vectorisation of the lane
        // arrays mixed scalar, 128-, 256- and 512-bit pieces here)
        let centres: [[V; 2]; G] = core::array::from_fn(|g| sums[g].mean_magnitudes(n));
        let [dev_u, dev_acc] = crate::indicators::deviation_sums::<V, L, G, 2>(
            [
                (&**u_record, centres.map(|c| c[0])),
                (&**acc_record, centres.map(|c| c[1])),
            ],
            first,
        );
        for g in 0..G {
            flags[g] = peaks[g].flag_unless_at_most(lim2, flags[g]);
            let sums_lanes = lanes_of(sums[g].fields());
            let other = lanes_of([dev_u[g], dev_acc[g], flags[g]]);
            if EXTRA {
                let extra_lanes = lanes_of(extra[g].fields());
                for l in 0..V::W {
                    out.extra[at(g) + l] = ExtraSums::from_fields(extra_lanes[l]);
                }
            }
            if filter.is_some() {
                let c = comfort[g].finish(self.ts);
                out.comfort[at(g)..at(g) + V::W].copy_from_slice(&c[..V::W]);
            }
            for l in 0..V::W {
                let [du, da, flag] = other[l];
                out.sums[at(g) + l] = FitnessSums::from_fields(sums_lanes[l]);
                out.deviations[at(g) + l] = [du, da];
                out.flags[at(g) + l] = flag;
            }
        }
        G * V::W
    }
}

/// Which kernels and passes a bank of `L` lanes can take with vectors of `V`, as
/// constants: a branch on one is decided when the kernel is instantiated, so that what
/// cannot run is not compiled (most of the instances' code).
struct Can<V, const G: usize, const L: usize>(core::marker::PhantomData<V>);

impl<V: Vector, const G: usize, const L: usize> Can<V, G, L> {
    /// The bank is whole vectors of `V` (the instruction set's kernel runs it).
    const BANK: bool = L.is_multiple_of(V::W);
    /// A pass of `G` vectors side by side: at most 16 lanes (`fitness_passes`), and at
    /// most the bank.
    const PASS: bool = G * V::W <= 16 && G * V::W <= L;
    /// Lanes left over after the whole vectors, run one by one.
    const TAIL: bool = !Self::BANK;
}

/// A kernel's per-sample records, `n` long — the applied commands `ū` and the
/// accelerations `ÿs` (ψ4, ψ5) — and the MTVV window's buffer, `N_w` long (empty: the
/// comfort filter is not run).
struct Records<'r, const L: usize> {
    u: &'r mut [[f64; L]],
    acc: &'r mut [[f64; L]],
    window: &'r mut [[f64; L]],
}

/// What the passes over a bank's lanes fill in: the records and each lane's sums.
struct Out<'r, const L: usize> {
    u_record: &'r mut [[f64; L]],
    acc_record: &'r mut [[f64; L]],
    window: &'r mut [[f64; L]],
    comfort: [Comfort; L],
    sums: [FitnessSums<f64>; L],
    extra: [ExtraSums<f64>; L],
    deviations: [[f64; 2]; L],
    flags: [f64; L],
}
