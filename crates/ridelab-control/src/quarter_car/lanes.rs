//! The quarter car's laws stepped in lockstep ("lanes"), for batch evaluation.
//!
//! A tuning run simulates thousands of controllers of one kind on one scenario. Their
//! closed loops are independent, so `L` of them can advance together: [`Lanes`] is the
//! interface the quarter car's loop drives — its measurement `[ys, ẏs, yus, ẏus]`, a
//! sprung-mass reference, one command per lane, and the laws' internal signals (σ, `v`,
//! equivalent and switching parts) for its trace: the quarter car's (and each corner's)
//! own shape. Any array `[C; L]` of [`Controller`]s is one (each lane stepped in turn);
//! [`SuperTwistingLanes`], [`SmcLanes`], [`SkyhookLanes`] and [`LqrLanes`] keep gains and
//! states in structure-of-arrays form, so that the lane loop compiles to SIMD
//! instructions. All of them call the same scalar law (`hosmc::law`, `smc::law`,
//! `skyhook::law`, `lqr::law`), lane by lane, so every lane gives bit for bit the command
//! the scalar controller gives.
//!
//! In the loop of any shape the same banks are [`crate::mimo::MultiLanes`] banks of 4
//! signals and 1 command (with the zero reference), and per corner of a car in
//! [`crate::mimo::PerCorner`]; [`LqrLanes`] is one of `N` signals.

// Lane loops index several arrays by the same lane: clearest as index loops.
#![allow(clippy::needless_range_loop)]

use super::{feedback_signals, hosmc, skyhook, smc};
use crate::{
    lqr, Controller, Lqr, Measurement, NominalModel, ParamError, Passive, Real, Reference, Signals,
    Skyhook, Smc, SuperTwisting, Switching,
};

/// `L` controllers advanced together, one command per lane per sample.
pub trait Lanes<const L: usize> {
    /// Return every lane to its initial state.
    fn reset(&mut self);
    /// The commands `ū_k` (N) of all lanes for the measured states `x[i][l]` (component
    /// `i`, lane `l`, as in [`Measurement::state`]) and the sprung-mass `reference`
    /// shared by the lanes; `dt` = `Ts` (s).
    fn commands(&mut self, x: &[[f64; L]; 4], reference: &Reference, dt: f64) -> [f64; L];
    /// Internal signals of lane `lane` after the last [`Lanes::commands`].
    fn signals(&self, lane: usize) -> Signals;
}

/// A bank whose law can also run with its lanes packed in vectors (a [`Real`] such as
/// the simulator's SIMD types): the fast loops evaluate `W` lanes per instruction with
/// the law written once, over [`Real`], so each lane gives the bits [`Lanes::commands`]
/// gives it. Only the commands are computed (no [`Lanes::signals`]).
pub trait PackedLanes<const L: usize>: Lanes<L> {
    /// The bank's gains and controller state for the lanes of one vector.
    type Packed<V: Real>: Copy;
    /// The lanes that `load` reads from each per-lane array (`[f64; L]`), packed, with
    /// the controller state reset.
    fn pack<V: Real>(&self, load: impl Fn(&[f64; L]) -> V) -> Self::Packed<V>;
    /// The commands `ū_k` (N) of the packed lanes for the measured states `x` (component
    /// by component), `reference` shared; advances the packed state. `dt` = `Ts` (s).
    /// Also, for a law with an equivalent control, the nominal suspension force
    /// `bs(x2 − x4) + ks(x1 − x3)` (N) it computed with the model of [`Self::nominal`]
    /// (a simulator whose plant has that model's `bs` and `ks` needs the same value).
    fn packed_commands<V: Real>(
        p: &mut Self::Packed<V>,
        x: &[V; 4],
        reference: &Reference,
        dt: f64,
    ) -> (V, Option<V>);
    /// The nominal model the law computes with, if it has one.
    fn nominal(&self) -> Option<NominalModel> {
        None
    }
}

/// [`SuperTwistingLanes`] packed: gains and the integral state `v` per lane (and the
/// force limit of the conditioned integrator where `AW`).
#[derive(Clone, Copy, Debug)]
pub struct PackedSuperTwisting<V, const AW: bool = false> {
    model: NominalModel,
    alpha: V,
    k1: V,
    k2: V,
    limit: V,
    v: V,
}

impl<const L: usize, const AW: bool> PackedLanes<L> for SuperTwistingLanes<L, AW> {
    type Packed<V: Real> = PackedSuperTwisting<V, AW>;
    fn pack<V: Real>(&self, load: impl Fn(&[f64; L]) -> V) -> PackedSuperTwisting<V, AW> {
        PackedSuperTwisting {
            model: self.model,
            alpha: load(&self.alpha),
            k1: load(&self.k1),
            k2: load(&self.k2),
            limit: V::splat(self.limit),
            v: V::splat(0.0),
        }
    }
    #[inline(always)]
    fn packed_commands<V: Real>(
        p: &mut PackedSuperTwisting<V, AW>,
        x: &[V; 4],
        reference: &Reference,
        dt: f64,
    ) -> (V, Option<V>) {
        let gains = (p.alpha, p.k1, p.k2);
        // `AW` is a constant: each bank type has one law in its loop
        let (_, e, w, suspension) = if AW {
            hosmc::conditioned_law_of(&p.model, gains, &mut p.v, x, reference, dt, p.limit)
        } else {
            hosmc::law_and_suspension_of(&p.model, gains, &mut p.v, x, reference, dt)
        };
        (e + w, Some(suspension))
    }
    fn nominal(&self) -> Option<NominalModel> {
        Some(self.model)
    }
}

/// [`SmcLanes`] packed: gains per lane.
#[derive(Clone, Copy, Debug)]
pub struct PackedSmc<V> {
    model: NominalModel,
    switching: Switching,
    alpha: V,
    k: V,
}

impl<const L: usize> PackedLanes<L> for SmcLanes<L> {
    type Packed<V: Real> = PackedSmc<V>;
    fn pack<V: Real>(&self, load: impl Fn(&[f64; L]) -> V) -> PackedSmc<V> {
        PackedSmc {
            model: self.model,
            switching: self.switching,
            alpha: load(&self.alpha),
            k: load(&self.k),
        }
    }
    #[inline(always)]
    fn packed_commands<V: Real>(
        p: &mut PackedSmc<V>,
        x: &[V; 4],
        reference: &Reference,
        _dt: f64,
    ) -> (V, Option<V>) {
        // `smc::law_of` without its closure argument, which the compiler does not always
        // inline into the caller's instruction set (then every vector operation of the
        // switching function becomes a call)
        let (sigma, e, suspension) =
            crate::sliding_equivalent_and_suspension_of(&p.model, p.alpha, x, reference);
        (
            e + smc::switching_part(&p.model, p.k, p.switching.eval_of(sigma)),
            Some(suspension),
        )
    }
    fn nominal(&self) -> Option<NominalModel> {
        Some(self.model)
    }
}

/// [`SkyhookLanes`] packed: the two gains per lane.
#[derive(Clone, Copy, Debug)]
pub struct PackedSkyhook<V> {
    c_sky: V,
    c_ground: V,
}

impl<const L: usize> PackedLanes<L> for SkyhookLanes<L> {
    type Packed<V: Real> = PackedSkyhook<V>;
    fn pack<V: Real>(&self, load: impl Fn(&[f64; L]) -> V) -> PackedSkyhook<V> {
        PackedSkyhook {
            c_sky: load(&self.c_sky),
            c_ground: load(&self.c_ground),
        }
    }
    #[inline(always)]
    fn packed_commands<V: Real>(
        p: &mut PackedSkyhook<V>,
        x: &[V; 4],
        _reference: &Reference,
        _dt: f64,
    ) -> (V, Option<V>) {
        (skyhook::law_of((p.c_sky, p.c_ground), x), None)
    }
}

/// [`LqrLanes`] packed: the gain per lane.
#[derive(Clone, Copy, Debug)]
pub struct PackedLqr<V, const N: usize> {
    gain: [V; N],
}

impl<const N: usize, const L: usize> LqrLanes<N, L> {
    fn packed<V: Real>(&self, load: impl Fn(&[f64; L]) -> V) -> PackedLqr<V, N> {
        PackedLqr {
            gain: core::array::from_fn(|i| load(&self.gain[i])),
        }
    }
}

impl<const L: usize> PackedLanes<L> for LqrLanes<4, L> {
    type Packed<V: Real> = PackedLqr<V, 4>;
    fn pack<V: Real>(&self, load: impl Fn(&[f64; L]) -> V) -> PackedLqr<V, 4> {
        self.packed(load)
    }
    #[inline(always)]
    fn packed_commands<V: Real>(
        p: &mut PackedLqr<V, 4>,
        x: &[V; 4],
        _reference: &Reference,
        _dt: f64,
    ) -> (V, Option<V>) {
        (lqr::law_of(&p.gain, x), None)
    }
}

impl<const N: usize, const L: usize> crate::mimo::PackedMultiLanes<N, 1, L> for LqrLanes<N, L> {
    type Packed<V: Real> = PackedLqr<V, N>;
    fn pack<V: Real>(&self, load: impl Fn(&[f64; L]) -> V) -> PackedLqr<V, N> {
        self.packed(load)
    }
    #[inline(always)]
    fn packed_commands<V: Real>(p: &mut PackedLqr<V, N>, m: &[V; N], _dt: f64) -> [V; 1] {
        [lqr::law_of(&p.gain, m)]
    }
}

#[inline(always)]
fn lane_state<const L: usize>(x: &[[f64; L]; 4], reference: &Reference, l: usize) -> Measurement {
    Measurement {
        state: [x[0][l], x[1][l], x[2][l], x[3][l]],
        reference: *reference,
    }
}

impl<C: Controller, const L: usize> Lanes<L> for [C; L] {
    fn reset(&mut self) {
        self.iter_mut().for_each(Controller::reset);
    }
    #[inline(always)]
    fn commands(&mut self, x: &[[f64; L]; 4], reference: &Reference, dt: f64) -> [f64; L] {
        core::array::from_fn(|l| self[l].step(&lane_state(x, reference, l), dt))
    }
    fn signals(&self, lane: usize) -> Signals {
        self[lane].signals()
    }
}

/// Signals of the last step of every lane (structure of arrays).
#[derive(Clone, Copy, Debug, PartialEq)]
struct SignalLanes<const L: usize> {
    sigma: [f64; L],
    integral: [f64; L],
    equivalent: [f64; L],
    switching: [f64; L],
}

impl<const L: usize> SignalLanes<L> {
    const ZERO: Self = Self {
        sigma: [0.0; L],
        integral: [0.0; L],
        equivalent: [0.0; L],
        switching: [0.0; L],
    };
    fn get(&self, l: usize) -> Signals {
        Signals {
            sigma: self.sigma[l],
            integral: self.integral[l],
            equivalent: self.equivalent[l],
            switching: self.switching[l],
            command: self.equivalent[l] + self.switching[l],
        }
    }
}

fn same_model(models: impl Iterator<Item = NominalModel>) -> Result<NominalModel, ParamError> {
    let mut it = models;
    let first = it.next().ok_or(ParamError::LaneMismatch("no lanes"))?;
    if it.any(|m| m != first) {
        return Err(ParamError::LaneMismatch(
            "the controllers must share one nominal model",
        ));
    }
    Ok(first)
}

/// `L` super-twisting controllers sharing one nominal model: the plain law, or with
/// `AW = true` the conditioned one (anti-windup, [`SuperTwisting::with_anti_windup`]) with
/// one force limit for the bank. The law is the bank's type, so its loop has no branch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SuperTwistingLanes<const L: usize, const AW: bool = false> {
    model: NominalModel,
    alpha: [f64; L],
    k1: [f64; L],
    k2: [f64; L],
    /// The conditioned integrator's force limit (N; unused, `∞`, unless `AW`).
    limit: f64,
    v: [f64; L],
    last: SignalLanes<L>,
}

/// The banks' laws share one reference per sample; a law with a reference model (each
/// lane its own reference, docs/model.md §17) runs as an array of scalar laws instead.
const NO_REFERENCE_MODEL: &str =
    "a law with a reference model runs as scalar laws ([C; L]), not in a bank";

impl<const L: usize> SuperTwistingLanes<L> {
    /// Gather `L` validated controllers of the plain law (they must share one nominal
    /// model).
    pub fn new(lanes: &[SuperTwisting; L]) -> Result<Self, ParamError> {
        Self::gather(lanes)
    }
}

impl<const L: usize> SuperTwistingLanes<L, true> {
    /// Gather `L` validated controllers of the conditioned law (one nominal model and one
    /// anti-windup force limit).
    pub fn conditioned(lanes: &[SuperTwisting; L]) -> Result<Self, ParamError> {
        Self::gather(lanes)
    }
}

impl<const L: usize, const AW: bool> SuperTwistingLanes<L, AW> {
    fn gather(lanes: &[SuperTwisting; L]) -> Result<Self, ParamError> {
        if lanes.iter().any(|c| c.reference_model().is_some()) {
            return Err(ParamError::LaneMismatch(NO_REFERENCE_MODEL));
        }
        let model = same_model(lanes.iter().map(|c| c.parts().0))?;
        let p: [(NominalModel, f64, f64, f64); L] = core::array::from_fn(|l| lanes[l].parts());
        let first = lanes[0].anti_windup();
        if lanes.iter().any(|c| c.anti_windup() != first) || first.is_some() != AW {
            return Err(ParamError::LaneMismatch(if AW {
                "the controllers must share one anti-windup force limit"
            } else {
                "the plain bank takes controllers without anti-windup"
            }));
        }
        let limit = first.unwrap_or(f64::INFINITY);
        Ok(Self {
            model,
            alpha: p.map(|p| p.1),
            k1: p.map(|p| p.2),
            k2: p.map(|p| p.3),
            limit,
            v: [0.0; L],
            last: SignalLanes::ZERO,
        })
    }
}

impl<const L: usize, const AW: bool> Lanes<L> for SuperTwistingLanes<L, AW> {
    fn reset(&mut self) {
        self.v = [0.0; L];
        self.last = SignalLanes::ZERO;
    }
    #[inline(always)]
    fn commands(&mut self, x: &[[f64; L]; 4], reference: &Reference, dt: f64) -> [f64; L] {
        let mut u = [0.0; L];
        for l in 0..L {
            self.last.integral[l] = self.v[l];
            let gains = (self.alpha[l], self.k1[l], self.k2[l]);
            let m = lane_state(x, reference, l);
            let (s, e, w) = if AW {
                let (s, e, w, _) = hosmc::conditioned_law_of(
                    &self.model,
                    gains,
                    &mut self.v[l],
                    &m.state,
                    &m.reference,
                    dt,
                    self.limit,
                );
                (s, e, w)
            } else {
                hosmc::law(&self.model, gains, &mut self.v[l], &m, dt)
            };
            self.last.sigma[l] = s;
            self.last.equivalent[l] = e;
            self.last.switching[l] = w;
            u[l] = e + w;
        }
        u
    }
    fn signals(&self, lane: usize) -> Signals {
        self.last.get(lane)
    }
}

/// `L` first-order SMC controllers sharing one nominal model and switching function.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmcLanes<const L: usize> {
    model: NominalModel,
    switching: Switching,
    alpha: [f64; L],
    k: [f64; L],
    last: SignalLanes<L>,
}

impl<const L: usize> SmcLanes<L> {
    /// Gather `L` validated controllers (one nominal model and one switching function).
    pub fn new(lanes: &[Smc; L]) -> Result<Self, ParamError> {
        if lanes.iter().any(|c| c.reference_model().is_some()) {
            return Err(ParamError::LaneMismatch(NO_REFERENCE_MODEL));
        }
        let model = same_model(lanes.iter().map(|c| c.parts().0))?;
        let p: [(NominalModel, Switching, f64, f64); L] =
            core::array::from_fn(|l| lanes[l].parts());
        let switching = p[0].1;
        if p.iter().any(|q| q.1 != switching) {
            return Err(ParamError::LaneMismatch(
                "the controllers must share one switching function",
            ));
        }
        Ok(Self {
            model,
            switching,
            alpha: p.map(|p| p.2),
            k: p.map(|p| p.3),
            last: SignalLanes::ZERO,
        })
    }
}

impl<const L: usize> SmcLanes<L> {
    #[inline(always)]
    fn lanes_with(
        &mut self,
        x: &[[f64; L]; 4],
        reference: &Reference,
        s: impl Fn(f64) -> f64 + Copy,
    ) -> [f64; L] {
        let mut u = [0.0; L];
        for l in 0..L {
            let (sg, e, w) = smc::law(
                &self.model,
                s,
                (self.alpha[l], self.k[l]),
                &lane_state(x, reference, l),
            );
            self.last.sigma[l] = sg;
            self.last.equivalent[l] = e;
            self.last.switching[l] = w;
            u[l] = e + w;
        }
        u
    }
}

impl<const L: usize> Lanes<L> for SmcLanes<L> {
    fn reset(&mut self) {
        self.last = SignalLanes::ZERO;
    }
    #[inline(always)]
    fn commands(&mut self, x: &[[f64; L]; 4], reference: &Reference, _dt: f64) -> [f64; L] {
        // one loop per switching function, so that none of them branches per lane
        match self.switching {
            sw @ Switching::Sign => self.lanes_with(x, reference, move |v| sw.eval(v)),
            sw @ Switching::Saturation { .. } => self.lanes_with(x, reference, move |v| sw.eval(v)),
            sw @ Switching::Sigmoid { .. } => self.lanes_with(x, reference, move |v| sw.eval(v)),
        }
    }
    fn signals(&self, lane: usize) -> Signals {
        self.last.get(lane)
    }
}

/// `L` passive cars: every command is 0 N, as [`Passive`]'s (so that every kind has a
/// bank).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PassiveLanes<const L: usize>;

impl<const L: usize> PassiveLanes<L> {
    /// Gather `L` passive cars.
    pub fn new(_: &[Passive; L]) -> Self {
        Self
    }
}

impl<const L: usize> Lanes<L> for PassiveLanes<L> {
    fn reset(&mut self) {}
    #[inline(always)]
    fn commands(&mut self, _: &[[f64; L]; 4], _: &Reference, _: f64) -> [f64; L] {
        [0.0; L]
    }
    fn signals(&self, _: usize) -> Signals {
        Signals::default()
    }
}

impl<const L: usize> PackedLanes<L> for PassiveLanes<L> {
    type Packed<V: Real> = ();
    fn pack<V: Real>(&self, _: impl Fn(&[f64; L]) -> V) {}
    #[inline(always)]
    fn packed_commands<V: Real>(_: &mut (), _: &[V; 4], _: &Reference, _: f64) -> (V, Option<V>) {
        (V::splat(0.0), None)
    }
}

/// `L` sky-hook (and ground-hook) dampers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkyhookLanes<const L: usize> {
    c_sky: [f64; L],
    c_ground: [f64; L],
    last: [f64; L],
}

impl<const L: usize> SkyhookLanes<L> {
    /// Gather `L` validated controllers.
    pub fn new(lanes: &[Skyhook; L]) -> Self {
        Self {
            c_sky: lanes.map(|c| c.gains().0),
            c_ground: lanes.map(|c| c.gains().1),
            last: [0.0; L],
        }
    }
}

impl<const L: usize> Lanes<L> for SkyhookLanes<L> {
    fn reset(&mut self) {
        self.last = [0.0; L];
    }
    #[inline(always)]
    fn commands(&mut self, x: &[[f64; L]; 4], reference: &Reference, _dt: f64) -> [f64; L] {
        for l in 0..L {
            self.last[l] = skyhook::law(
                (self.c_sky[l], self.c_ground[l]),
                &lane_state(x, reference, l).state,
            );
        }
        self.last
    }
    fn signals(&self, lane: usize) -> Signals {
        feedback_signals(self.last[lane])
    }
}

/// `L` state-feedback (LQR) laws `ū = −K·x` of `N` states, the gains in
/// structure-of-arrays form (`gain[i][l]`: component `i` of lane `l`'s gain). The quarter
/// car's bank (`N = 4`) is a [`Lanes`] bank; any is a [`crate::mimo::MultiLanes`] bank of
/// `N` signals and one command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LqrLanes<const N: usize, const L: usize> {
    gain: [[f64; L]; N],
    last: [f64; L],
}

impl<const N: usize, const L: usize> LqrLanes<N, L> {
    /// Gather `L` validated controllers.
    pub fn new(lanes: &[Lqr<N>; L]) -> Self {
        Self {
            gain: core::array::from_fn(|i| lanes.map(|c| c.gain()[i])),
            last: [0.0; L],
        }
    }

    /// The commands of every lane for the measurements `x[i][l]`, kept for the signals.
    #[inline(always)]
    fn commands_of(&mut self, x: &[[f64; L]; N]) -> [f64; L] {
        for l in 0..L {
            let k: [f64; N] = core::array::from_fn(|i| self.gain[i][l]);
            let m: [f64; N] = core::array::from_fn(|i| x[i][l]);
            self.last[l] = lqr::law(&k, &m);
        }
        self.last
    }
}

impl<const L: usize> Lanes<L> for LqrLanes<4, L> {
    fn reset(&mut self) {
        self.last = [0.0; L];
    }
    #[inline(always)]
    fn commands(&mut self, x: &[[f64; L]; 4], _reference: &Reference, _dt: f64) -> [f64; L] {
        self.commands_of(x)
    }
    fn signals(&self, lane: usize) -> Signals {
        feedback_signals(self.last[lane])
    }
}

impl<const N: usize, const L: usize> crate::mimo::MultiLanes<N, 1, L> for LqrLanes<N, L> {
    #[inline(always)]
    fn commands(&mut self, m: &[[f64; L]; N], _dt: f64) -> [[f64; L]; 1] {
        [self.commands_of(m)]
    }
    fn reset(&mut self) {
        self.last = [0.0; L];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn states(k: usize) -> [[f64; 4]; 4] {
        // four lanes of varied states, changing with k
        let t = k as f64 * 0.37;
        [
            [0.01 * t.sin(), -0.02, 0.0, 0.03 * t.cos()],
            [0.2 * t.cos(), 0.1, -0.3, 0.0],
            [0.001, 0.004 * t.sin(), 0.002, -0.001],
            [0.5, -0.5 * t.cos(), 0.25, 0.0],
        ]
    }

    #[test]
    fn structure_of_arrays_lanes_equal_scalar_controllers_bit_for_bit() {
        let m = NominalModel::PAPER;
        let st: [SuperTwisting; 4] = [
            SuperTwisting::new(m, 10.0, 1.43, 9.69).unwrap(),
            SuperTwisting::new(m, 5.0, 4.0, 30.0).unwrap(),
            SuperTwisting::new(m, 20.0, 0.1, 0.5).unwrap(),
            SuperTwisting::new(m, 1.0, 9.0, 0.0).unwrap(),
        ];
        let mut soa = SuperTwistingLanes::new(&st).unwrap();
        let mut aos = st;
        let sw = Switching::Saturation {
            boundary_layer: 0.05,
        };
        let sm: [Smc; 4] =
            core::array::from_fn(|l| Smc::new(m, 10.0 - l as f64, 0.5 * l as f64, sw).unwrap());
        let mut smc_soa = SmcLanes::new(&sm).unwrap();
        let mut smc_aos = sm;
        for k in 0..50 {
            let x = states(k);
            assert_eq!(
                soa.commands(&x, &Reference::default(), 1e-3),
                aos.commands(&x, &Reference::default(), 1e-3)
            );
            assert_eq!(
                smc_soa.commands(&x, &Reference::default(), 1e-3),
                smc_aos.commands(&x, &Reference::default(), 1e-3)
            );
            for l in 0..4 {
                assert_eq!(soa.signals(l), aos.signals(l));
                assert_eq!(smc_soa.signals(l), smc_aos.signals(l));
            }
        }
        soa.reset();
        aos.reset();
        assert_eq!(
            soa.commands(&states(0), &Reference::default(), 1e-3),
            aos.commands(&states(0), &Reference::default(), 1e-3)
        );
    }

    /// Like the SMC test, but compared through `to_bits` (so `−0.0` against `+0.0` or
    /// a NaN would fail too), with states that include zeros of both signs.
    #[test]
    fn skyhook_and_lqr_lanes_equal_scalar_controllers_bit_for_bit() {
        let sky: [Skyhook; 4] = [
            Skyhook::default(),
            Skyhook::new(0.0, 0.0).unwrap(),
            Skyhook::new(120.5, 33.3).unwrap(),
            Skyhook::new(1e-3, 7.0).unwrap(),
        ];
        let lqr: [Lqr<4>; 4] = [
            Lqr::new([0.0; 4]).unwrap(),
            Lqr::new([112.3, 48.7, -950.1, 3.25]).unwrap(),
            Lqr::new([-1e4, 1e-3, 7.7e2, -0.0]).unwrap(),
            Lqr::new([1.0, 2.0, 3.0, 4.0]).unwrap(),
        ];
        let mut sky_soa = SkyhookLanes::new(&sky);
        let mut sky_aos = sky;
        let mut lqr_soa = LqrLanes::new(&lqr);
        let mut lqr_aos = lqr;
        let bits = |u: [f64; 4]| u.map(f64::to_bits);
        for k in 0..50 {
            let mut x = states(k);
            if k % 7 == 0 {
                x[1] = [0.0, -0.0, -1e-300, 0.0];
                x[3] = [-0.0, -0.0, 0.0, 1e-300];
            }
            for (soa, aos) in [
                (
                    sky_soa.commands(&x, &Reference::default(), 1e-3),
                    sky_aos.commands(&x, &Reference::default(), 1e-3),
                ),
                (
                    lqr_soa.commands(&x, &Reference::default(), 1e-3),
                    lqr_aos.commands(&x, &Reference::default(), 1e-3),
                ),
            ] {
                assert_eq!(bits(soa), bits(aos), "k = {k}");
            }
            for l in 0..4 {
                assert_eq!(sky_soa.signals(l), sky_aos.signals(l));
                assert_eq!(lqr_soa.signals(l), lqr_aos.signals(l));
                assert_eq!(
                    sky_soa.signals(l).command.to_bits(),
                    sky_aos.signals(l).command.to_bits()
                );
                assert_eq!(
                    lqr_soa.signals(l).command.to_bits(),
                    lqr_aos.signals(l).command.to_bits()
                );
            }
        }
        sky_soa.reset();
        sky_aos.reset();
        lqr_soa.reset();
        lqr_aos.reset();
        for l in 0..4 {
            assert_eq!(sky_soa.signals(l), Signals::default());
            assert_eq!(lqr_soa.signals(l), lqr_aos.signals(l));
        }
    }

    #[test]
    fn lanes_must_share_the_model() {
        let mut other = NominalModel::PAPER;
        other.sprung_mass = 3.0;
        let a = SuperTwisting::new(NominalModel::PAPER, 10.0, 1.0, 1.0).unwrap();
        let b = SuperTwisting::new(other, 10.0, 1.0, 1.0).unwrap();
        assert!(SuperTwistingLanes::new(&[a, b]).is_err());
        let s1 = Smc::new(NominalModel::PAPER, 10.0, 1.0, Switching::Sign).unwrap();
        let s2 = Smc::new(
            NominalModel::PAPER,
            10.0,
            1.0,
            Switching::Sigmoid {
                boundary_layer: 0.1,
            },
        )
        .unwrap();
        assert!(SmcLanes::new(&[s1, s2]).is_err());
    }
}
