//! A linear filter driven by one continuous plant output, integrated exactly with the
//! plant (docs/model.md §10): the ISO 2631-1 weighting of the sprung acceleration.
//!
//! The filter `ż = A_f·z + b_f·y(t)`, `a = c_f·z`, is driven by the plant output
//! `y = c·x + d·ū + Σ_c f_c·w_c` (for `ÿs`: the continuous acceleration, not its samples).
//! Series connection gives one linear system of `N + M` states,
//!
//! ```text
//! d/dt [x; z] = [[A, 0], [b_f·c, A_f]]·[x; z] + [b; b_f·d]·ū + Σ_c [e_c; b_f·f_c]·w_c + [r_c; 0]·ẇ_c
//! ```
//!
//! whose exact discretisation (the same block exponentials and input integrals as the
//! plant's, [`crate::discrete`], [`crate::excitation`]) has the lower block rows
//!
//! ```text
//! z_{k+1} = Φ_zz·z_k + Φ_zx·x_k + Γ_z·ū_k + w_{z,k}
//! ```
//!
//! The plant's own update is untouched (its rows of the augmented system are the
//! plant's, but computed separately so that the plant's bits do not depend on whether a
//! filter is attached). The filter starts at rest, `z_0 = 0`.

// Lane and matrix loops index several arrays by one index: clearest as index loops.
#![allow(clippy::needless_range_loop)]

use ridelab_model::plant::OutputRow;
use ridelab_model::{LinearPlant, Signal};

use crate::discrete::{step_matrices, Matrix};
use crate::excitation::{Excitation, Input};
use crate::linalg::mv;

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
    /// The ISO 2631-1 vertical weighting `Wk` ([`ridelab_model::iso2631::WkFilter`],
    /// strictly proper).
    pub fn iso2631_wk() -> Self {
        let w = ridelab_model::iso2631::WkFilter::new();
        debug_assert_eq!(w.d, 0.0, "Wk is strictly proper");
        Self {
            a: w.a,
            b: w.b,
            c: w.c,
        }
    }
}

/// The filter's discrete update for a plant of `N` states.
#[derive(Clone, Debug, PartialEq)]
pub struct FilterStage<const N: usize, const M: usize> {
    /// `Φ_zz`.
    pub phi_zz: [[f64; M]; M],
    /// `Φ_zx`.
    pub phi_zx: [[f64; N]; M],
    /// `Γ_z`.
    pub gamma: [f64; M],
    /// `c_f`.
    pub c: [f64; M],
    /// `w_{z,k}`, `k = 0 … n−2`.
    pub forcing: Vec<[f64; M]>,
}

impl<const N: usize, const M: usize> FilterStage<N, M> {
    /// Discretise `filter` driven by `output` of `plant` whose inputs are `signals` (in
    /// the plant's input order), at `ts` for `n` samples. `NM` must be `N + M`.
    pub fn new<const NM: usize>(
        plant: &LinearPlant<N>,
        output: &OutputRow<N>,
        filter: &LinearFilter<M>,
        signals: &[&dyn Signal],
        ts: f64,
        n: usize,
    ) -> Self {
        assert_eq!(NM, N + M, "the augmented system has N + M states");
        assert_eq!(signals.len(), plant.inputs.len());
        let mut a: Matrix<NM> = [[0.0; NM]; NM];
        for i in 0..N {
            a[i][..N].copy_from_slice(&plant.a[i]);
        }
        for i in 0..M {
            for j in 0..N {
                a[N + i][j] = filter.b[i] * output.state[j];
            }
            a[N + i][N..].copy_from_slice(&filter.a[i]);
        }
        let widen = |top: &[f64; N], low: &dyn Fn(usize) -> f64| -> [f64; NM] {
            core::array::from_fn(|i| if i < N { top[i] } else { low(i - N) })
        };
        let command = widen(&plant.command, &|i| filter.b[i] * output.command);
        let inputs: Vec<Input<'_, NM>> = plant
            .inputs
            .iter()
            .zip(signals)
            .zip(&output.inputs)
            .map(|((ch, &signal), &f)| Input {
                signal,
                channel: ridelab_model::Channel {
                    value: widen(&ch.value, &|i| filter.b[i] * f),
                    rate: widen(&ch.rate, &|_| 0.0),
                },
            })
            .collect();
        let m = step_matrices(&a, ts);
        let gamma = mv(&m.j0, &command);
        let exc = Excitation::new(&a, &inputs, ts, n);
        Self {
            phi_zz: core::array::from_fn(|i| core::array::from_fn(|j| m.phi[N + i][N + j])),
            phi_zx: core::array::from_fn(|i| core::array::from_fn(|j| m.phi[N + i][j])),
            gamma: core::array::from_fn(|i| gamma[N + i]),
            c: filter.c,
            forcing: exc
                .forcing
                .iter()
                .map(|w| core::array::from_fn(|i| w[N + i]))
                .collect(),
        }
    }
}
