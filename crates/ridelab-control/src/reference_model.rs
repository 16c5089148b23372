//! A reference model for the sliding-mode laws: the ideal sky-hook body on the measured
//! wheel (docs/model.md §17), so that [`Smc`](crate::Smc) and
//! [`SuperTwisting`](crate::SuperTwisting) track a sky-hook body instead of the paper's
//! `x1r = 0`.
//!
//! # The ideal body
//!
//! The reference body is the sprung mass of the controller's nominal model on the
//! *measured* wheel, with a sky-hook damper in place of the actuator:
//!
//! ```text
//! ms·z̈ = −ks(z − yus) − bs(ż − ẏus) − c_sky·ż
//! ```
//!
//! To be free of the frame of the positions (a car estimates `yus − y0`, not `yus`), its
//! state is the reference *travel* and the reference body's *absolute* velocity,
//! `r = [ρ, ż]` with `ρ = z − yus`, and its input is the wheel velocity `w = ẏus`:
//!
//! ```text
//! ρ̇     = ż − w
//! ms·z̈  = −ks·ρ − bs(ż − w) − c_sky·ż
//!
//! ṙ = Ar·r + br·w,   Ar = [[0, 1], [−ks/ms, −(bs + c_sky)/ms]],   br = [−1, bs/ms]
//! ```
//!
//! | symbol | meaning | unit |
//! |---|---|---|
//! | `ms`, `ks`, `bs` | the controller's nominal sprung mass, spring, damper (docs/model.md §4, §11) | kg, N/m, N·s/m |
//! | `c_sky` | the reference's sky-hook damping (≥ 0) | N·s/m |
//! | `ρ` | reference travel `z − yus` | m |
//! | `ż` | reference body's absolute velocity | m/s |
//! | `w` | wheel velocity `ẏus` (the measured `m4`) | m/s |
//! | `Φr` | `e^{Ar·Ts}`, the discrete state matrix | rows `[–, s]`, `[1/s, –]` |
//! | `Γr` | `∫₀^Ts e^{Ar·s} ds·br`, the discrete input vector | `[s, –]` |
//! | `Ts` | sample period | s |
//!
//! # The reference handed to the law
//!
//! At `t_k`, from the state `r_k = [ρ_k, ż_k]` and the measurement
//! `m = [m1, m2, m3, m4] = [ys, ẏs, yus, ẏus]` (in Rust `m[0..4]`, positions in whatever
//! frame the measurement is):
//!
//! ```text
//! x1r = ρ_k + m3                                                    [m]
//! ẋ1r = ż_k                                                         [m/s]
//! ẍ1r = (−ks·ρ_k − bs(ż_k − m4) − c_sky·ż_k)/ms                     [m/s²]
//! ```
//!
//! The law's sliding variable and equivalent control (docs/model.md §4) then read
//!
//! ```text
//! σ      = α(ρ + yus − ys) + (ż − ẏs)
//! ms·φ   = ms·α(ż − ẏs) + ks(ys − yus − ρ) + bs(ẏs − ż) − c_sky·ż
//! ```
//!
//! Both depend on positions only through differences (`yus − ys`, `ρ`): the same command
//! in any frame, to rounding (the sums `ρ + m3` and the law's `x1r − x1` are rounded in
//! the frame given). On the reference trajectory itself (`ys = z`, `ẏs = ż`) `σ = 0` and
//! `ms·φ = −c_sky·ż`: the law commands the sky-hook force.
//!
//! # Discretisation and initial state
//!
//! The wheel velocity measured at `t_k` is held on `[t_k, t_{k+1})` (zero-order hold), so
//! the discrete model is exact for that input:
//!
//! ```text
//! r_{k+1} = Φr·r_k + Γr·w_k,    Φr = e^{Ar·Ts},   Γr = ∫₀^Ts e^{Ar·s} ds·br,   w_k = m4(t_k)
//! r_0     = [0, 0]
//! ```
//!
//! (`ridelab_design::skyhook_reference` computes `Φr`, `Γr`.) The reference starts at
//! rest with zero travel: the car starts at static equilibrium (docs/model.md §1,
//! `x(0) = [y0(0), 0, y0(0), 0]`), where the real travel is 0 and the body at rest, so
//! the reference starts on the real body and `σ_0 = 0`. A fixed `r_0` also keeps
//! [`SkyhookReference::reset`] independent of any measurement, and keeps a noisy first
//! sample from being built into the reference. A car started off equilibrium starts with
//! `σ_0 = α(yus − ys) − ẏs`: the regulation law's `−α·ys − ẏs` with the travel in place
//! of the body's height.
//!
//! # Evaluation order
//!
//! Fixed, with fused multiply-adds ([`crate::mul_add`], one rounding each), so the bits
//! are the same with or without `std`:
//!
//! ```text
//! x1r = ρ + m3
//! ẋ1r = ż
//! ẍ1r = −fma(ks, ρ, fma(bs, ż − m4, c_sky·ż)) / ms
//! r_{k+1,i} = fma(Γr_i, w, fma(Φr_{i,1}, ż, fma(Φr_{i,0}, ρ, 0)))      (i = 0, 1)
//! ```
//!
//! # Use
//!
//! [`Smc::with_reference_model`](crate::Smc::with_reference_model) and
//! [`SuperTwisting::with_reference_model`](crate::SuperTwisting::with_reference_model)
//! give a law a model: at each sample the law computes the reference from the
//! measurement (the one the measurement carries is replaced), runs on it, then advances
//! the model with the measured wheel velocity. The law's nominal model should be the
//! reference's `(ms, ks, bs)` and the model discretised at the loop's `Ts` (not checked:
//! `step` never fails).

use crate::{check_non_negative, check_positive, mul_add, Measurement, ParamError, Reference};

/// The ideal sky-hook body on the measured wheel, discretised (module docs): the state
/// `[ρ, ż]` (m, m/s) and the reference it hands to a sliding-mode law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkyhookReference {
    phi: [[f64; 2]; 2],
    gamma: [f64; 2],
    ms: f64,
    ks: f64,
    bs: f64,
    c_sky: f64,
    state: [f64; 2],
}

impl SkyhookReference {
    /// A reference model with the discrete matrices `Φr = phi` (row-major, –) and
    /// `Γr = gamma` (s, –) of the module docs, normally from
    /// `ridelab_design::skyhook_reference`, for the nominal sprung mass `ms` (kg, > 0),
    /// spring `ks` (N/m, ≥ 0), damper `bs` (N·s/m, ≥ 0) and the sky damping `c_sky`
    /// (N·s/m, ≥ 0), all finite; checked here so that the model never fails. The state
    /// starts at `[0, 0]`.
    ///
    /// `Φr`, `Γr` are taken as given: that they discretise these parameters at the loop's
    /// `Ts` is the caller's to ensure.
    pub fn new(
        phi: [[f64; 2]; 2],
        gamma: [f64; 2],
        ms: f64,
        ks: f64,
        bs: f64,
        c_sky: f64,
    ) -> Result<Self, ParamError> {
        if let Some(i) = phi.iter().flatten().position(|v| !v.is_finite()) {
            return Err(ParamError::NotFiniteEntry("phi", i));
        }
        if let Some(i) = gamma.iter().position(|v| !v.is_finite()) {
            return Err(ParamError::NotFiniteEntry("gamma", i));
        }
        check_positive("sprung_mass", ms)?;
        check_non_negative("suspension_stiffness", ks)?;
        check_non_negative("suspension_damping", bs)?;
        check_non_negative("c_sky", c_sky)?;
        Ok(Self {
            phi,
            gamma,
            ms,
            ks,
            bs,
            c_sky,
            state: [0.0; 2],
        })
    }

    /// Back to the initial state `r_0 = [0, 0]` (at rest, zero travel).
    pub fn reset(&mut self) {
        self.state = [0.0; 2];
    }

    /// The reference at this sample from the current state `[ρ, ż]` and the measurement
    /// `m = [ys, ẏs, yus, ẏus]` (m, m/s, m, m/s): `x1r = ρ + yus` (m), `ẋ1r = ż` (m/s),
    /// `ẍ1r = (−ks·ρ − bs(ż − ẏus) − c_sky·ż)/ms` (m/s²), in the evaluation order of the
    /// module docs. Reads `m[2]` and `m[3]` only.
    #[inline]
    pub fn reference(&self, m: &[f64; 4]) -> Reference {
        let [rho, zdot] = self.state;
        let damping = mul_add(self.bs, zdot - m[3], self.c_sky * zdot);
        let force = mul_add(self.ks, rho, damping);
        Reference {
            position: rho + m[2],
            velocity: zdot,
            acceleration: -force / self.ms,
        }
    }

    /// Advance the state over one sample with the wheel velocity `wheel_velocity` (m/s,
    /// the measured `ẏus` at `t_k`) held: `r_{k+1} = Φr·r_k + Γr·w_k`.
    #[inline]
    pub fn advance(&mut self, wheel_velocity: f64) {
        let x = self.state;
        self.state = core::array::from_fn(|i| {
            let row = &self.phi[i];
            let acc = mul_add(row[1], x[1], mul_add(row[0], x[0], 0.0));
            mul_add(self.gamma[i], wheel_velocity, acc)
        });
    }

    /// The state `[ρ, ż]` (m, m/s) the next [`SkyhookReference::reference`] uses.
    pub fn state(&self) -> [f64; 2] {
        self.state
    }

    /// The sky damping `c_sky` (N·s/m).
    pub fn sky_damping(&self) -> f64 {
        self.c_sky
    }

    /// The nominal `(ms, ks, bs)` (kg, N/m, N·s/m) of the reference body.
    pub fn nominal(&self) -> (f64, f64, f64) {
        (self.ms, self.ks, self.bs)
    }

    /// The discrete matrices `(Φr, Γr)` (row-major).
    pub fn matrices(&self) -> ([[f64; 2]; 2], [f64; 2]) {
        (self.phi, self.gamma)
    }
}

/// The measurement a sliding-mode law runs on: with a reference model, its reference in
/// place of the one the measurement carries ([`SkyhookReference::reference`]); without,
/// the measurement as it is. The one place [`Smc`](crate::Smc) and
/// [`SuperTwisting`](crate::SuperTwisting) read their model, before the law; after it they
/// [`advance`] it.
#[inline]
pub(crate) fn tracked(model: &Option<SkyhookReference>, m: &Measurement) -> Measurement {
    match model {
        Some(r) => Measurement {
            state: m.state,
            reference: r.reference(&m.state),
        },
        None => *m,
    }
}

/// Advance the reference model, if any, with the measured wheel velocity `m.state[3]`.
#[inline]
pub(crate) fn advance(model: &mut Option<SkyhookReference>, m: &Measurement) {
    if let Some(r) = model {
        r.advance(m.state[3]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Controller, NominalModel, Signals, Smc, SuperTwisting, Switching};

    /// `Φr`, `Γr` of the paper's nominal model (`ms = 2.45 kg`, `ks = 900 N/m`,
    /// `bs = 7.5 N·s/m`) with `c_sky = 60 N·s/m` at `Ts = 1 ms`, as printed by
    /// `ridelab_design::skyhook_reference` (whose tests check them against the closed
    /// form). The properties tested here hold for any `(Φr, Γr)`; these make the
    /// trajectories realistic.
    const PHI: [[f64; 2]; 2] = [
        [0.999_818_007_334_310_3, 0.000_986_289_746_083_992],
        [-0.362_310_518_969_629_6, 0.972_644_718_411_588_1],
    ];
    const GAMMA: [f64; 2] = [-0.000_998_422_590_463_314_6, 0.003_201_246_990_436_756_5];

    fn paper_model(c_sky: f64) -> SkyhookReference {
        SkyhookReference::new(PHI, GAMMA, 2.45, 900.0, 7.5, c_sky).unwrap()
    }

    /// A deterministic wander of the measurement through both signs of every term.
    fn wander(k: usize) -> [f64; 4] {
        let t = k as f64 * 1e-3;
        [
            0.012 * (5.0 * t).sin() + 0.003 * (31.0 * t).cos(),
            0.06 * (5.0 * t).cos() - 0.093 * (31.0 * t).sin(),
            0.004 * (23.0 * t).sin(),
            0.092 * (23.0 * t).cos(),
        ]
    }

    /// Dyadic numbers, so every operation is exact and the check is `==`.
    #[test]
    fn reference_and_advance_follow_their_formulas_by_hand() {
        let phi = [[0.5, 0.25], [-0.125, 0.75]];
        let gamma = [-0.5, 2.0];
        let mut r = SkyhookReference::new(phi, gamma, 2.0, 8.0, 4.0, 2.0).unwrap();
        let m = [0.375, -1.0, 0.25, 1.5];
        // at rest: x1r = 0 + 0.25; ẍ1r = −(8·0 + 4(0 − 1.5) + 2·0)/2 = 3
        assert_eq!(
            r.reference(&m),
            Reference {
                position: 0.25,
                velocity: 0.0,
                acceleration: 3.0
            }
        );
        r.advance(1.5);
        // r_1 = Φ·0 + Γ·1.5 = [−0.75, 3]
        assert_eq!(r.state(), [-0.75, 3.0]);
        // x1r = −0.75 + 0.25; ẋ1r = 3; ẍ1r = −(8(−0.75) + 4(3 − 1.5) + 2·3)/2 = −3
        assert_eq!(
            r.reference(&m),
            Reference {
                position: -0.5,
                velocity: 3.0,
                acceleration: -3.0
            }
        );
        r.advance(-1.0);
        // r_2 = [0.5(−0.75) + 0.25·3 + 0.5, −0.125(−0.75) + 0.75·3 − 2]
        assert_eq!(r.state(), [0.875, 0.34375]);
        r.reset();
        assert_eq!(r.state(), [0.0, 0.0]);
    }

    #[test]
    fn rejects_bad_parameters() {
        let ok = |phi, gamma, ms, ks, bs, c| SkyhookReference::new(phi, gamma, ms, ks, bs, c);
        let mut phi = PHI;
        phi[1][0] = f64::NAN;
        assert_eq!(
            ok(phi, GAMMA, 2.45, 900.0, 7.5, 60.0),
            Err(ParamError::NotFiniteEntry("phi", 2))
        );
        assert_eq!(
            ok(PHI, [0.0, f64::INFINITY], 2.45, 900.0, 7.5, 60.0),
            Err(ParamError::NotFiniteEntry("gamma", 1))
        );
        assert_eq!(
            ok(PHI, GAMMA, 0.0, 900.0, 7.5, 60.0),
            Err(ParamError::NotPositive("sprung_mass"))
        );
        assert_eq!(
            ok(PHI, GAMMA, f64::NAN, 900.0, 7.5, 60.0),
            Err(ParamError::NotFinite("sprung_mass"))
        );
        assert_eq!(
            ok(PHI, GAMMA, 2.45, -1.0, 7.5, 60.0),
            Err(ParamError::Negative("suspension_stiffness"))
        );
        assert_eq!(
            ok(PHI, GAMMA, 2.45, 900.0, -0.1, 60.0),
            Err(ParamError::Negative("suspension_damping"))
        );
        assert_eq!(
            ok(PHI, GAMMA, 2.45, 900.0, 7.5, -1e-9),
            Err(ParamError::Negative("c_sky"))
        );
        assert_eq!(
            ok(PHI, GAMMA, 2.45, 900.0, 7.5, f64::INFINITY),
            Err(ParamError::NotFinite("c_sky"))
        );
        // zero spring, damper and sky damping are allowed
        assert!(ok(PHI, GAMMA, 2.45, 0.0, 0.0, 0.0).is_ok());
    }

    /// A law with a model is the law run on the model's reference, the model then advanced with
    /// `m[3]`: bit for bit; the measurement's own reference is ignored; `reset` resets both.
    #[test]
    fn tracking_runs_the_law_on_the_models_reference() {
        let model = paper_model(60.0);
        let smc = Smc::new(NominalModel::PAPER, 10.0, 0.55, Switching::Sign).unwrap();
        let sta = SuperTwisting::new(NominalModel::PAPER, 10.0, 1.43, 9.69).unwrap();
        let (mut t_smc, mut t_sta) = (
            smc.with_reference_model(model),
            sta.with_reference_model(model),
        );
        let (mut smc, mut sta, mut model) = (smc, sta, model);
        for k in 0..500 {
            let x = wander(k);
            let mut given = Measurement::regulate(x);
            given.reference.position = 1.0; // replaced by the model's
            let m = Measurement {
                state: x,
                reference: model.reference(&x),
            };
            let u = smc.step(&m, 1e-3);
            let v = sta.step(&m, 1e-3);
            model.advance(x[3]);
            assert_eq!(t_smc.step(&given, 1e-3).to_bits(), u.to_bits());
            assert_eq!(t_sta.step(&given, 1e-3).to_bits(), v.to_bits());
            assert_eq!(t_smc.signals(), smc.signals());
            assert_eq!(t_sta.signals(), sta.signals());
            assert_eq!(t_sta.integral(), sta.integral());
            assert_eq!(t_smc.reference_model().unwrap().state(), model.state());
        }
        assert_ne!(t_sta.reference_model().unwrap().state(), [0.0; 2]);
        t_sta.reset();
        assert_eq!(t_sta.reference_model().unwrap().state(), [0.0; 2]);
        assert_eq!(t_sta.integral(), 0.0);
        assert_eq!(t_sta.signals(), Signals::default());
        // after the reset, a step is the first step of a new controller
        let fresh = SuperTwisting::new(NominalModel::PAPER, 10.0, 1.43, 9.69).unwrap();
        let mut new = fresh.with_reference_model(paper_model(60.0));
        let m0 = Measurement::regulate(wander(7));
        assert_eq!(
            t_sta.step(&m0, 1e-3).to_bits(),
            new.step(&m0, 1e-3).to_bits()
        );
        assert_eq!(
            t_sta.reference_model().unwrap().state(),
            new.reference_model().unwrap().state()
        );
    }

    /// Frame-freeness: a constant offset `d` on the positions `m[0]`, `m[2]` (as in a
    /// road-relative frame) leaves every command of SMC (sat and sign) and
    /// super-twisting with a model the same, to rounding. Not bit for bit: the sums
    /// `x1r = ρ + (m3 + d)`, `x1r − (m1 + d)` and the law's own `ks(x1 − x3)` are rounded
    /// at the size of the positions with the offset (≤ 0.4 m, half an ulp `3e-17 m`
    /// each), so `x1r − x1` moves by ≲ 2e-16 m and `σ` by `δσ` ≲ 2e-15 m/s (`α = 10 1/s`).
    /// On the command: `ks·2e-16` ≈ 2e-13 N, the sat switching `ms·k/ε·δσ` ≈ 3e-13 N, the
    /// super-twisting `ms·k1·δσ/(2√|σ|)` ≤ 4e-12 N while `|σ| ≥ 1e-6 m/s` (asserted; it
    /// also keeps `sign σ` the same, so the integral `v` must agree exactly). Commands
    /// reach 15–19 N, so the tolerance `1e-12·max|ū|` (≈ 1.5e-11 N) covers these bounds
    /// with a margin of 4 or more; measured ≤ 1e-13 N.
    #[test]
    fn commands_are_frame_free_to_rounding() {
        let d = 0.37;
        let smc = Smc::new(
            NominalModel::PAPER,
            10.0,
            0.55,
            Switching::Saturation {
                boundary_layer: 0.01,
            },
        )
        .unwrap();
        let sign = Smc::new(NominalModel::PAPER, 10.0, 0.55, Switching::Sign).unwrap();
        let sta = SuperTwisting::new(NominalModel::PAPER, 10.0, 1.43, 9.69).unwrap();
        let model = paper_model(60.0);
        let mut a = (
            smc.with_reference_model(model),
            sign.with_reference_model(model),
            sta.with_reference_model(model),
        );
        let mut b = a;
        let n = 3000;
        let (mut us, mut du, mut min_sigma) = ([0.0f64; 3], [0.0f64; 3], f64::INFINITY);
        for k in 0..n {
            let x = wander(k);
            let y = [x[0] + d, x[1], x[2] + d, x[3]];
            let (mx, my) = (Measurement::regulate(x), Measurement::regulate(y));
            let ua = [
                a.0.step(&mx, 1e-3),
                a.1.step(&mx, 1e-3),
                a.2.step(&mx, 1e-3),
            ];
            let ub = [
                b.0.step(&my, 1e-3),
                b.1.step(&my, 1e-3),
                b.2.step(&my, 1e-3),
            ];
            for i in 0..3 {
                us[i] = us[i].max(ua[i].abs());
                du[i] = du[i].max((ua[i] - ub[i]).abs());
            }
            let sigma = a.2.signals().sigma;
            min_sigma = min_sigma.min(sigma.abs());
            assert_eq!(sigma.signum(), b.2.signals().sigma.signum());
            assert_eq!(a.2.integral(), b.2.integral());
            assert_eq!(
                a.2.reference_model().unwrap().state(),
                b.2.reference_model().unwrap().state()
            );
        }
        #[cfg(feature = "std")]
        for i in 0..3 {
            std::println!("law {i}: max |Δū| {:.1e} N, max |ū| {:.1} N", du[i], us[i]);
        }
        #[cfg(feature = "std")]
        std::println!("min |σ| {min_sigma:.1e} m/s");
        assert!(min_sigma >= 1e-6, "min |σ| = {min_sigma:e}");
        for i in 0..3 {
            assert!(
                du[i] <= 1e-12 * us[i],
                "law {i}: |Δū| = {:e}, max |ū| = {}",
                du[i],
                us[i]
            );
        }
    }

    /// The laws see the reference: with the measured body on the reference body's own
    /// trajectory (`ys = ρ + yus`, `ẏs = ż`, any wheel motion), `σ = 0` at every sample,
    /// exactly (`x1r − x1` and `ẋ1r − x2` are differences of equal numbers), and the
    /// command is the sky-hook force `−c_sky·ż`: `ms·φ = ks(ys − yus − ρ) + bs(ẏs − ż)
    /// − c_sky·ż` with the first two terms zero up to the rounding of `ys − yus`
    /// (`ks·eps·|yus|` ≈ 1e-15 N) and of `ms·(ẍ1r)` (a few ulps of the forces, ~10 N):
    /// tolerance 1e-13 N.
    #[test]
    fn on_the_reference_trajectory_sigma_is_zero_and_the_command_is_skyhook() {
        let c_sky = 60.0;
        let smc = Smc::new(NominalModel::PAPER, 10.0, 0.55, Switching::Sign).unwrap();
        let sta = SuperTwisting::new(NominalModel::PAPER, 10.0, 1.43, 9.69).unwrap();
        let (mut a, mut b) = (
            smc.with_reference_model(paper_model(c_sky)),
            sta.with_reference_model(paper_model(c_sky)),
        );
        let (mut moved, mut worst) = (0.0f64, 0.0f64);
        for k in 0..3000 {
            let wheel = wander(k);
            let [rho, zdot] = a.reference_model().unwrap().state();
            moved = moved.max(rho.abs());
            let m = Measurement::regulate([rho + wheel[2], zdot, wheel[2], wheel[3]]);
            let (ua, ub) = (a.step(&m, 1e-3), b.step(&m, 1e-3));
            assert_eq!(a.signals().sigma, 0.0);
            assert_eq!(b.signals().sigma, 0.0);
            assert_eq!(b.integral(), 0.0);
            let sky = -c_sky * zdot;
            worst = worst.max((ua - sky).abs());
            assert!((ua - sky).abs() <= 1e-13, "k = {k}: {ua} vs {sky}");
            assert_eq!(ua.to_bits(), ub.to_bits());
        }
        #[cfg(feature = "std")]
        std::println!("max |ū + c_sky·ż| {worst:.1e} N, max |ρ| {moved:.1e} m");
        assert!(moved > 1e-3, "the reference moved: max |ρ| = {moved}");
    }
}
