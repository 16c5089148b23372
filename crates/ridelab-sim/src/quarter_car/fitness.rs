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
//! It covers the loops whose measurement is the state and whose command is applied as
//! computed (ideal sensors and command path, any force actuator, with or without a
//! reference); for the others [`Simulator::fitness_lanes`] returns `None` and the
//! caller uses the recording loop.

use ridelab_control::lanes::PackedLanes;
use ridelab_control::Reference;

use super::{Kernel, Simulator, Stage};
use crate::comfort::Comfort;
use crate::indicators::{ExtraSums, Fitness, FitnessSums, Indicators};
use crate::simd::{lanes_of, Vector};
use crate::DIVERGENCE_LIMIT;
use ridelab_model::QuarterCar;

/// Each lane's fitness (`None`: diverged) and sums beyond ψ1–ψ5 (zero unless asked for).
type Lanes<const L: usize> = ([Option<Fitness>; L], [ExtraSums<f64>; L]);

/// The per-sample commands and accelerations that ψ4 and ψ5 need (`n·L` of each),
/// kept between runs so that a tuning run allocates them once per thread.
#[derive(Clone, Debug, Default)]
pub struct FitnessBuffers<const L: usize> {
    u: Vec<[f64; L]>,
    acc: Vec<[f64; L]>,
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
        self.sums_lanes::<C, L, false>(controllers, buffers)
            .map(|(fitness, _)| fitness)
    }

    /// Every [`Indicators`] of `L` closed loops but the comfort ones (NaN), bit for bit
    /// those of the recording loop with an [`crate::IndicatorLanes`]: the fitness-only
    /// loop also adding [`ExtraSums`] from its block of samples. `None` when the loop is
    /// not one the fitness-only loop covers, or has the comfort filter (whose state the
    /// loop does not advance); a lane whose loop diverged is `None`.
    pub fn indicator_lanes<C: PackedLanes<L>, const L: usize>(
        &self,
        controllers: &C,
        buffers: &mut FitnessBuffers<L>,
    ) -> Option<[Option<Indicators>; L]> {
        if self.has_comfort_filter() {
            return None;
        }
        let static_load = self.plant.car().static_tire_load();
        self.sums_lanes::<C, L, true>(controllers, buffers)
            .map(|(fitness, extra)| {
                core::array::from_fn(|l| {
                    fitness[l].map(|f| extra[l].indicators(f, self.n, static_load, Comfort::NAN))
                })
            })
    }

    fn sums_lanes<C: PackedLanes<L>, const L: usize, const EXTRA: bool>(
        &self,
        controllers: &C,
        buffers: &mut FitnessBuffers<L>,
    ) -> Option<Lanes<L>> {
        if !(self.sensors.is_ideal()
            && self.sensing.is_none()
            && self.path.is_ideal()
            && self.damper.is_none())
        {
            return None;
        }
        if buffers.u.len() < self.n {
            buffers.u.resize(self.n, [0.0; L]);
            buffers.acc.resize(self.n, [0.0; L]);
        }
        let (u, acc) = (&mut buffers.u[..self.n], &mut buffers.acc[..self.n]);
        Some(match &self.kernel {
            Kernel::Four(s) => self.fitness_dispatch::<C, 4, L, EXTRA>(s, controllers, u, acc),
            Kernel::Five(s) => self.fitness_dispatch::<C, 5, L, EXTRA>(s, controllers, u, acc),
        })
    }

    fn fitness_dispatch<C: PackedLanes<L>, const N: usize, const L: usize, const EXTRA: bool>(
        &self,
        stage: &Stage<N>,
        controllers: &C,
        u: &mut [[f64; L]],
        acc: &mut [[f64; L]],
    ) -> Lanes<L> {
        #[cfg(target_arch = "x86_64")]
        {
            if L.is_multiple_of(8) && std::is_x86_feature_detected!("avx512f") {
                // SAFETY: the processor supports AVX-512F, checked just above.
                return unsafe {
                    self.fitness_avx512::<C, N, L, EXTRA>(stage, controllers, u, acc)
                };
            }
            if L.is_multiple_of(4)
                && std::is_x86_feature_detected!("avx2")
                && std::is_x86_feature_detected!("fma")
            {
                // SAFETY: the processor supports AVX2 and FMA, checked just above.
                return unsafe { self.fitness_avx2::<C, N, L, EXTRA>(stage, controllers, u, acc) };
            }
        }
        self.fitness_kernel::<f64, C, N, L, EXTRA>(stage, controllers, u, acc)
    }

    /// [`Self::fitness_kernel`] on eight lanes per AVX-512 register.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,fma")]
    fn fitness_avx512<C: PackedLanes<L>, const N: usize, const L: usize, const EXTRA: bool>(
        &self,
        stage: &Stage<N>,
        controllers: &C,
        u: &mut [[f64; L]],
        acc: &mut [[f64; L]],
    ) -> Lanes<L> {
        self.fitness_kernel::<crate::simd::F64x8, C, N, L, EXTRA>(stage, controllers, u, acc)
    }

    /// [`Self::fitness_kernel`] on four lanes per AVX2 register.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn fitness_avx2<C: PackedLanes<L>, const N: usize, const L: usize, const EXTRA: bool>(
        &self,
        stage: &Stage<N>,
        controllers: &C,
        u: &mut [[f64; L]],
        acc: &mut [[f64; L]],
    ) -> Lanes<L> {
        self.fitness_kernel::<crate::simd::F64x4, C, N, L, EXTRA>(stage, controllers, u, acc)
    }

    #[inline(always)]
    fn fitness_kernel<
        V: Vector,
        C: PackedLanes<L>,
        const N: usize,
        const L: usize,
        const EXTRA: bool,
    >(
        &self,
        stage: &Stage<N>,
        bank: &C,
        u_record: &mut [[f64; L]],
        acc_record: &mut [[f64; L]],
    ) -> Lanes<L> {
        // the zero reference as a constant: its operations fold away; and the law's
        // nominal suspension force is the plant's when the nominal model has the plant's
        // bs and ks (the same operations on the same values): then computed once. (Two
        // instances for the zero reference, where tuning spends its time, one otherwise.)
        let car = self.plant.car().params();
        let shared = bank.nominal().is_some_and(|m| {
            m.suspension_damping.to_bits() == car.suspension_damping.to_bits()
                && m.suspension_stiffness.to_bits() == car.suspension_stiffness.to_bits()
        });
        match (self.reference.is_empty(), shared) {
            (true, true) => self
                .fitness_passes::<V, C, N, L, true, true, EXTRA>(stage, bank, u_record, acc_record),
            (true, false) => self.fitness_passes::<V, C, N, L, true, false, EXTRA>(
                stage, bank, u_record, acc_record,
            ),
            (false, _) => self.fitness_passes::<V, C, N, L, false, false, EXTRA>(
                stage, bank, u_record, acc_record,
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
    >(
        &self,
        stage: &Stage<N>,
        bank: &C,
        u_record: &mut [[f64; L]],
        acc_record: &mut [[f64; L]],
    ) -> Lanes<L> {
        let mut flags = [0.0f64; L];
        let mut sums = [FitnessSums::<f64>::zero(); L];
        let mut extra = [ExtraSums::<f64>::zero(); L];
        let mut deviations = [[0.0f64; 2]; L];
        // vectors of 8 lanes side by side, at most 16 lanes per pass (more would not
        // fit the registers)
        let per_pass = (16 / V::W).max(1) * V::W;
        let mut first = 0;
        // one pass of `G` vectors of type `T` from lane `first`
        macro_rules! pass {
            ($t:ty, $g:literal) => {
                self.fitness_pass::<$t, C, N, L, $g, ZREF, SHARED, EXTRA>(
                    stage,
                    bank,
                    first,
                    u_record,
                    acc_record,
                    &mut sums,
                    &mut extra,
                    &mut deviations,
                    &mut flags,
                )
            };
        }
        while first < L {
            let width = per_pass.min(L - first);
            let done = match width / V::W {
                16 => pass!(V, 16),
                8 => pass!(V, 8),
                4 => pass!(V, 4),
                2 => pass!(V, 2),
                // one vector at a time for what is left, then lane by lane
                _ if L - first >= V::W => pass!(V, 1),
                _ => pass!(f64, 1),
            };
            first += done;
        }
        let psi = FitnessSums::finish_with(&sums, self.n, deviations);
        (
            core::array::from_fn(|l| (flags[l] == 0.0).then_some(psi[l])),
            extra,
        )
    }

    /// One pass over the samples for lanes `first .. first + G·W` of the bank: `G`
    /// vectors advanced side by side. Returns `G·W`, the lanes done. Inlined into the
    /// instruction set's kernel when optimised; a function of its own otherwise, so that
    /// an unoptimised kernel's frame stays small (build.rs).
    #[cfg_attr(not(unoptimized), inline(always))]
    #[cfg_attr(unoptimized, inline(never))]
    #[allow(clippy::too_many_arguments)]
    fn fitness_pass<
        V: Vector,
        C: PackedLanes<L>,
        const N: usize,
        const L: usize,
        const G: usize,
        const ZREF: bool,
        const SHARED: bool,
        const EXTRA: bool,
    >(
        &self,
        stage: &Stage<N>,
        bank: &C,
        first: usize,
        u_record: &mut [[f64; L]],
        acc_record: &mut [[f64; L]],
        sums_out: &mut [FitnessSums<f64>; L],
        extra_out: &mut [ExtraSums<f64>; L],
        deviations_out: &mut [[f64; 2]; L],
        flags_out: &mut [f64; L],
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
        // a non-finite command is found through the state it makes non-finite
        assert!(
            stage.gamma.iter().any(|g| *g != 0.0),
            "the command moves the state"
        );
        let mut packed: [C::Packed<V>; G] =
            core::array::from_fn(|g| bank.pack(|a: &[f64; L]| V::load(&a[at(g)..])));
        let mut x: [[V; N]; G] = [core::array::from_fn(|i| V::splat(stage.x0[i])); G];
        let mut u_prev = [V::splat(0.0); G];
        let mut sums = [FitnessSums::<V>::zero(); G];
        let mut extra = [ExtraSums::<V>::zero(); G];
        let kt = V::splat(car.params().tire_stiffness);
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
        // Blocks of samples: the loop proper keeps only what the dependency chain needs
        // in registers (states, controller states, flags) and writes `ū`, `ÿs` and `ys`
        // out; a second loop then adds the block to the sums, reading it back from L1.
        // (All in one loop, the sums of two vectors side by side crowd the states out of
        // the registers, and every step then waits on reloading them.)
        const BLOCK: usize = 64;
        let mut ys_block = [[V::splat(0.0); G]; BLOCK];
        // `yus` too when the indicators beyond ψ1–ψ5 are wanted
        let mut yus_block = [[V::splat(0.0); G]; BLOCK];
        let mut k0 = 0;
        while k0 < n {
            let k1 = (k0 + BLOCK).min(n);
            for k in k0..k1 {
                let r = reference(k);
                let d = V::splat(disturbance[k]);
                for g in 0..G {
                    let xs = &x[g];
                    let meas = [xs[0], xs[1], xs[2], xs[3]];
                    let (u, law_suspension) =
                        C::packed_commands(&mut packed[g], &meas, &r, self.ts);
                    let force = if N > 4 { xs[4] } else { u };
                    let suspension = match law_suspension {
                        Some(s) if SHARED => s,
                        _ => car.suspension_force_of(meas),
                    };
                    let a = QuarterCar::sprung_acceleration_given(suspension, force, d, inv_ms);
                    ys_block[k - k0][g] = xs[0];
                    if EXTRA {
                        yus_block[k - k0][g] = xs[2];
                    }
                    u.store(&mut u_record[k][at(g)..]);
                    a.store(&mut acc_record[k][at(g)..]);
                    if k + 1 < n {
                        // the state step of `StepLanes::advance`, on vectors
                        let w = &forcing[k];
                        // a loop, not `array::from_fn`: its closure was not inlined,
                        // and every fma of the step became a call
                        let mut next = [V::splat(0.0); N];
                        for i in 0..N {
                            next[i] = crate::step_row(&phi[i], &[gamma[i]], w[i], xs, &[u]);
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
            for k in k0..k1 {
                let x1r = (!ZREF).then(|| self.reference[k].position);
                for g in 0..G {
                    let u = V::load(&u_record[k][at(g)..]);
                    let a = V::load(&acc_record[k][at(g)..]);
                    let u_dot = crate::rate_of(k, u, u_prev[g], inv_ts);
                    sums[g].add(x1r, ys_block[k - k0][g], u, u_dot, a);
                    if EXTRA {
                        let y0 = V::splat(road[k]);
                        let (ys, yus) = (ys_block[k - k0][g], yus_block[k - k0][g]);
                        extra[g].add(kt, ys, yus, y0, u, a);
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
                (u_record, centres.map(|c| c[0])),
                (acc_record, centres.map(|c| c[1])),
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
                    extra_out[at(g) + l] = ExtraSums::from_fields(extra_lanes[l]);
                }
            }
            for l in 0..V::W {
                let [du, da, flag] = other[l];
                sums_out[at(g) + l] = FitnessSums::from_fields(sums_lanes[l]);
                deviations_out[at(g) + l] = [du, da];
                flags_out[at(g) + l] = flag;
            }
        }
        G * V::W
    }
}
