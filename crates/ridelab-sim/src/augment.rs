//! A linear filter driven by one continuous plant output, integrated exactly with the
//! plant (docs/model.md §10): the ISO 2631-1 weighting of a body acceleration, for a
//! plant of any shape (`N` states, `M` held commands; the quarter car is `M = 1`).
//!
//! The filter `ż = A_f·z + b_f·y(t)`, `a = c_f·z`, is driven by the plant output
//! `y = c·x + D·ū + Σ_c f_c·w_c` (for an acceleration: the continuous one, not its
//! samples). Series connection gives one linear system of `N + 8` states,
//!
//! ```text
//! d/dt [x; z] = [[A, 0], [b_f·c, A_f]]·[x; z] + Σ_m [b_m; b_f·d_m]·ū_m + Σ_c [e_c; b_f·f_c]·w_c + [r_c; 0]·ẇ_c
//! ```
//!
//! whose exact discretisation (the input integrals of [`crate::excitation`]; `Φ`, `Γ`
//! and the inputs' responses along their vectors from one block of
//! [`crate::discrete::step_responses`], a few states per vector rather than the `3·(N +
//! 8)` of the full `J0`, `J1`) has the lower block rows
//!
//! ```text
//! z_{k+1} = w_{z,k} + Σ_m Γ_{z,m}·ū_{m,k} + Φ_zx·x_k + Φ_zz·z_k        (each row summed in this order, unfused)
//! a_w(t_k) = 0 + Σ_j c_{f,j}·z_{j,k}
//! ```
//!
//! The plant's own update is untouched (its rows of the augmented system are the
//! plant's, but computed separately so that the plant's bits do not depend on whether a
//! filter is attached). The filter starts at rest, `z_0 = 0`.
//!
//! The forcing `w_{z,k}` is the lower rows of the augmented system's excitation,
//! generated in chunks of a few thousand samples (so that the `N + 8` states per sample
//! are a bounded transient), for all the samples at once ([`FilterStage::new`]) or block
//! by block during a long run of the quarter car: the same generator, the same bits.

// Lane and matrix loops index several arrays by one index: clearest as index loops.
#![allow(clippy::needless_range_loop)]

use ridelab_control::Real;
use ridelab_model::{Channel, MimoOutputRow, MimoPlant, Signal};

use crate::discrete::{step_responses, Matrix};
use crate::excitation::{ExcitationPlan, ExcitationStream, Input, PolyResponse};
use crate::SimError;

/// A strictly proper single-input single-output filter of `M` states.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearFilter<const M: usize> {
    /// `A_f` (1/s).
    pub a: [[f64; M]; M],
    /// `b_f`.
    pub b: [f64; M],
    /// `c_f`.
    pub c: [f64; M],
}

impl LinearFilter<8> {
    /// The ISO 2631-1 vertical weighting `Wk` (strictly proper), in the parallel form of
    /// [`ridelab_model::iso2631::WkFilter::parallel`]: its state matrix is block diagonal,
    /// and so is its exponential `Φ_zz` (exactly: the exponential's Taylor terms keep
    /// the zeros), which the update then skips ([`FilterStage`]).
    pub fn iso2631_wk() -> Self {
        let w = ridelab_model::iso2631::WkFilter::parallel();
        debug_assert_eq!(w.d, 0.0, "Wk is strictly proper");
        Self {
            a: w.a,
            b: w.b,
            c: w.c,
        }
    }
}

/// The discrete update of a filter of 8 states (the order of `Wk`) driven by one output
/// row of a plant of `N` states and `M` commands.
#[derive(Clone, Debug, PartialEq)]
pub struct FilterStage<const N: usize, const M: usize> {
    /// `Φ_zz`.
    pub phi_zz: [[f64; 8]; 8],
    /// `Φ_zx` (rows: filter states).
    pub phi_zx: [[f64; N]; 8],
    /// `Γ_{z,m}` (one column per command).
    pub gamma: [[f64; 8]; M],
    /// `c_f`.
    pub c: [f64; 8],
    /// `w_{z,k}`, `k = 0 … n−2`.
    pub forcing: Vec<[f64; 8]>,
    /// Whether `Φ_zz` is zero outside its 2 × 2 diagonal blocks (a filter of second-order
    /// sections in parallel, as [`LinearFilter::iso2631_wk`]): the update then takes only
    /// each row's two terms of its block.
    pub(crate) blocks: bool,
}

/// What regenerates a filter's forcing `w_{z,k}`: the augmented system of `N + 8` states
/// and its inputs' channels ([`FilterStage::streamed`]).
pub(crate) trait FilterForcing: Send + Sync + core::fmt::Debug {
    /// The generator of `w_{z,k}` on `signals` (in the plant's input order) at `ts` (s)
    /// for `n` samples, at sample 0.
    fn stream<'s>(
        &'s self,
        signals: &[&'s dyn Signal],
        ts: f64,
        n: usize,
    ) -> Box<dyn FilterForcingStream + 's>;

    /// Append `w_{z,k}` of the whole run of `plan` to `out` (the bits of
    /// [`Self::stream`] on the plan's signals, at its sample time and samples).
    fn planned(&self, plan: &ExcitationPlan, out: &mut Vec<[f64; 8]>);
}

/// A generator of a filter's forcing (see [`FilterForcing`]).
pub(crate) trait FilterForcingStream {
    /// Append `w_{z,k}` of the next `len` samples (none for the run's last sample).
    fn fill(&mut self, forcing: &mut Vec<[f64; 8]>, len: usize);
}

/// The augmented system of a filter on a plant of `N` states (`NM = N + 8`).
#[derive(Debug)]
struct Augmented<const N: usize, const NM: usize> {
    a: Matrix<NM>,
    /// The channels' full-step responses at `ts` ([`responses`]).
    poly: Vec<PolyResponse<NM>>,
    ts: f64,
    channels: Vec<Channel<NM>>,
}

/// `Φ`, the full-step responses of `channels` and `J0·b` for each of `commands`, over a
/// step `ts` (s) of the augmented system `a`: one block of [`step_responses`] (19 rows
/// for the quarter car with the lag, not the 39 of the full `J0`, `J1`).
fn responses<const NM: usize>(
    a: &Matrix<NM>,
    ts: f64,
    channels: &[Channel<NM>],
    commands: &[[f64; NM]],
) -> (Matrix<NM>, Vec<PolyResponse<NM>>, Vec<[f64; NM]>) {
    let values: Vec<[f64; NM]> = channels.iter().map(|c| c.value).collect();
    let rates: Vec<[f64; NM]> = channels
        .iter()
        .map(|c| c.rate)
        .chain(commands.iter().copied())
        .collect();
    let r = step_responses(a, ts, &values, &rates);
    let (phi, flat) = (r.phi, r.rates);
    let poly = r
        .values
        .iter()
        .zip(&flat)
        .map(|(&[j0v, j1v], &j0r)| PolyResponse { j0v, j0r, j1v })
        .collect();
    (phi, poly, flat[channels.len()..].to_vec())
}

/// The augmented system's excitation, generated in chunks of at most this many samples
/// (the transient of `N + 8` states per sample stays small).
const CHUNK: usize = 4096;

struct AugmentedStream<'s, const N: usize, const NM: usize> {
    exc: ExcitationStream<'s, NM>,
    samples: Vec<Vec<f64>>,
    forcing: Vec<[f64; NM]>,
}

impl<const N: usize, const NM: usize> FilterForcing for Augmented<N, NM> {
    fn stream<'s>(
        &'s self,
        signals: &[&'s dyn Signal],
        ts: f64,
        n: usize,
    ) -> Box<dyn FilterForcingStream + 's> {
        assert_eq!(signals.len(), self.channels.len(), "one signal per input");
        let inputs: Vec<Input<'s, NM>> = self
            .channels
            .iter()
            .zip(signals)
            .map(|(&channel, &signal)| Input { signal, channel })
            .collect();
        Box::new(AugmentedStream::<'s, N, NM> {
            exc: if ts.to_bits() == self.ts.to_bits() {
                ExcitationStream::with_responses(&self.a, &self.poly, &inputs, ts, n)
            } else {
                let (_, poly, _) = responses(&self.a, ts, &self.channels, &[]);
                ExcitationStream::with_responses(&self.a, &poly, &inputs, ts, n)
            },
            samples: vec![Vec::new(); inputs.len()],
            forcing: Vec::new(),
        })
    }

    fn planned(&self, plan: &ExcitationPlan, out: &mut Vec<[f64; 8]>) {
        if plan.sample_time().to_bits() == self.ts.to_bits() {
            plan.forcing((&self.a, &self.poly), &self.channels, N, out);
        } else {
            let (_, poly, _) = responses(&self.a, plan.sample_time(), &self.channels, &[]);
            plan.forcing((&self.a, &poly), &self.channels, N, out);
        }
    }
}

impl<const N: usize, const NM: usize> FilterForcingStream for AugmentedStream<'_, N, NM> {
    fn fill(&mut self, forcing: &mut Vec<[f64; 8]>, len: usize) {
        let mut left = len;
        while left > 0 {
            let chunk = left.min(CHUNK);
            self.samples.iter_mut().for_each(Vec::clear);
            self.forcing.clear();
            let before = self.exc.position();
            self.exc.fill(&mut self.samples, &mut self.forcing, chunk);
            forcing.extend(
                self.forcing
                    .iter()
                    .map(|w| core::array::from_fn::<f64, 8, _>(|i| w[N + i])),
            );
            if self.exc.position() == before {
                break;
            }
            left -= chunk;
        }
    }
}

impl<const N: usize, const M: usize> FilterStage<N, M> {
    /// Discretise `filter` driven by `output` of `plant`, whose inputs are `signals` (in
    /// the plant's input order), at `ts` (s) for `n` samples. The augmented system has
    /// `N + 8` states, one of the sizes the crate instantiates (the quarter, the half and
    /// the full car's: `N` = 4, 5, 8, 10, 14, 18); another is an error.
    pub fn new(
        plant: &MimoPlant<N, M>,
        output: &MimoOutputRow<N, M>,
        filter: &LinearFilter<8>,
        signals: &[&dyn Signal],
        ts: f64,
        n: usize,
    ) -> Result<Self, SimError> {
        let (mut stage, forcing) = Self::streamed(plant, output, filter, ts)?;
        stage.forcing.reserve_exact(n.saturating_sub(1));
        forcing.stream(signals, ts, n).fill(&mut stage.forcing, n);
        Ok(stage)
    }

    /// [`Self::new`] without the forcing (`forcing` empty), and what generates it: the
    /// forcing of [`Self::new`] is `stream(signals, ts, n)` run over the `n` samples, in
    /// one block or several (the same bits).
    pub(crate) fn streamed(
        plant: &MimoPlant<N, M>,
        output: &MimoOutputRow<N, M>,
        filter: &LinearFilter<8>,
        ts: f64,
    ) -> Result<(Self, std::sync::Arc<dyn FilterForcing>), SimError> {
        Ok(match N {
            4 => Self::augmented::<12>(plant, output, filter, ts),
            5 => Self::augmented::<13>(plant, output, filter, ts),
            8 => Self::augmented::<16>(plant, output, filter, ts),
            10 => Self::augmented::<18>(plant, output, filter, ts),
            14 => Self::augmented::<22>(plant, output, filter, ts),
            18 => Self::augmented::<26>(plant, output, filter, ts),
            _ => {
                return Err(SimError::Comfort(format!(
                    "not instantiated for a plant of {N} states (4, 5, 8, 10, 14 or 18)"
                )))
            }
        })
    }

    /// [`Self::streamed`] with `NM = N + 8`.
    fn augmented<const NM: usize>(
        plant: &MimoPlant<N, M>,
        output: &MimoOutputRow<N, M>,
        filter: &LinearFilter<8>,
        ts: f64,
    ) -> (Self, std::sync::Arc<dyn FilterForcing>) {
        assert_eq!(NM, N + 8, "the augmented system has N + 8 states");
        let mut a: Matrix<NM> = [[0.0; NM]; NM];
        for i in 0..N {
            a[i][..N].copy_from_slice(&plant.a[i]);
        }
        for i in 0..8 {
            for j in 0..N {
                a[N + i][j] = filter.b[i] * output.state[j];
            }
            a[N + i][N..].copy_from_slice(&filter.a[i]);
        }
        let widen = |top: &[f64; N], low: &dyn Fn(usize) -> f64| -> [f64; NM] {
            core::array::from_fn(|i| if i < N { top[i] } else { low(i - N) })
        };
        let commands: [[f64; NM]; M] = core::array::from_fn(|c| {
            widen(&plant.commands[c], &|i| filter.b[i] * output.command[c])
        });
        let channels: Vec<Channel<NM>> = plant
            .inputs
            .iter()
            .zip(&output.inputs)
            .map(|(ch, &f)| Channel {
                value: widen(&ch.value, &|i| filter.b[i] * f),
                rate: widen(&ch.rate, &|_| 0.0),
            })
            .collect();
        let (phi, poly, gamma) = responses(&a, ts, &channels, &commands);
        let phi_zz: [[f64; 8]; 8] =
            core::array::from_fn(|i| core::array::from_fn(|j| phi[N + i][N + j]));
        let blocks = (0..8).all(|i| (0..8).all(|j| i / 2 == j / 2 || phi_zz[i][j] == 0.0));
        (
            Self {
                phi_zz,
                phi_zx: core::array::from_fn(|i| core::array::from_fn(|j| phi[N + i][j])),
                gamma: core::array::from_fn(|c| core::array::from_fn(|i| gamma[c][N + i])),
                c: filter.c,
                forcing: Vec::new(),
                blocks,
            },
            std::sync::Arc::new(Augmented::<N, NM> {
                a,
                poly,
                ts,
                channels,
            }),
        )
    }

    /// `a_w = 0 + Σ_j c_j·z_j` for any [`Real`] (the one formula of the filter's output).
    #[inline(always)]
    pub(crate) fn output<V: Real>(&self, z: &[V; 8]) -> V {
        let mut a = V::splat(0.0);
        for j in 0..8 {
            a = a + V::splat(self.c[j]) * z[j];
        }
        a
    }

    /// `z_{k+1} = w_{z,k} + Σ_m Γ_{z,m}·ū_m + Φ_zx·x_k + Φ_zz·z_k`, each row summed in that
    /// order (unfused), for any [`Real`] (the one formula of the filter's update:
    /// [`filter_step`]).
    #[inline(always)]
    pub(crate) fn advance<V: Real>(&self, k: usize, z: &[V; 8], x: &[V; N], u: &[V; M]) -> [V; 8] {
        self.advance_with(&self.forcing[k], z, x, u)
    }

    /// [`Self::advance`] with `w_{z,k}` given (a run whose forcing is generated block by
    /// block).
    #[inline(always)]
    pub(crate) fn advance_with<V: Real>(
        &self,
        wz: &[f64; 8],
        z: &[V; 8],
        x: &[V; N],
        u: &[V; M],
    ) -> [V; 8] {
        filter_step(
            (
                |i| V::splat(wz[i]),
                |j, i| V::splat(self.gamma[j][i]),
                |i, j| V::splat(self.phi_zz[i][j]),
                |i, j| V::splat(self.phi_zx[i][j]),
            ),
            self.blocks,
            z,
            x,
            u,
        )
    }

    /// `Φ_zz`, `Φ_zx` and `Γ_z` on vectors: lane `l` of each entry that of `stages[l]`'s.
    pub(crate) fn lanes<V: crate::simd::Vector>(stages: &[&Self]) -> FilterLanes<V, N, M> {
        let lanes = |f: &dyn Fn(&Self) -> f64| {
            let mut a = [0.0; 16];
            for (l, s) in stages.iter().enumerate() {
                a[l] = f(s);
            }
            V::load(&a[..])
        };
        (
            core::array::from_fn(|i| core::array::from_fn(|j| lanes(&|s| s.phi_zz[i][j]))),
            core::array::from_fn(|i| core::array::from_fn(|j| lanes(&|s| s.phi_zx[i][j]))),
            core::array::from_fn(|m| core::array::from_fn(|i| lanes(&|s| s.gamma[m][i]))),
        )
    }
}

/// A filter's `Φ_zz`, `Φ_zx` and `Γ_z` on vectors ([`FilterStage::lanes`]).
pub(crate) type FilterLanes<V, const N: usize, const M: usize> =
    ([[V; 8]; 8], [[V; N]; 8], [[V; 8]; M]);

/// `z_{k+1} = w_{z,k} + Σ_m Γ_{z,m}·ū_m + Φ_zx·x_k + Φ_zz·z_k`, each row summed in that
/// order (unfused), with the coefficients `(w_z(i), Γ_z(m, i), Φ_zz(i, j), Φ_zx(i, j))`
/// given as vectors: the one formula of the filter's update. With `blocks` (`Φ_zz` zero
/// outside its 2 × 2 diagonal blocks, [`FilterStage`]) each row takes only its block's two
/// terms of `Φ_zz·z_k`: the zeros' products would add only zeros.
///
/// The order keeps the chain from `z_k` to `z_{k+1}`, which sets the pace of a run (the
/// filter never feeds back into the loop, so nothing else waits on it), to the last
/// terms: a multiplication and two additions with `blocks`.
#[inline(always)]
pub(crate) fn filter_step<V: Real, const N: usize, const M: usize>(
    (wz, gamma, phi_zz, phi_zx): (
        impl Fn(usize) -> V,
        impl Fn(usize, usize) -> V,
        impl Fn(usize, usize) -> V,
        impl Fn(usize, usize) -> V,
    ),
    blocks: bool,
    z: &[V; 8],
    x: &[V; N],
    u: &[V; M],
) -> [V; 8] {
    // Column by column: each row's sum takes its terms in the order above, so each row
    // is the same sequence of operations as summed on its own, but the eight rows'
    // additions of one term are independent and issue together. Row by row, each row is
    // a chain of dependent additions, and the processor's scheduler fills with the
    // waiting ones long before it has eight rows in flight.
    let mut s: [V; 8] = core::array::from_fn(wz);
    for j in 0..M {
        for i in 0..8 {
            s[i] = s[i] + gamma(j, i) * u[j];
        }
    }
    for j in 0..N {
        for i in 0..8 {
            s[i] = s[i] + phi_zx(i, j) * x[j];
        }
    }
    if blocks {
        for c in 0..2 {
            for i in 0..8 {
                let j = (i & !1) + c;
                s[i] = s[i] + phi_zz(i, j) * z[j];
            }
        }
    } else {
        for j in 0..8 {
            for i in 0..8 {
                s[i] = s[i] + phi_zz(i, j) * z[j];
            }
        }
    }
    s
}
