//! Controllers of plants with several commands (docs/model.md §14): a vector of `P`
//! measured signals in, `M` commands out, every sample — one controller
//! ([`MultiController`]) or `L` of them in lockstep lanes ([`MultiLanes`]).
//!
//! | law | commands | measurements |
//! |---|---|---|
//! | [`PerCorner`] | one quarter-car law per corner `i`: `ūi = Cᵢ(mᵢ)` | corner `i`'s `mᵢ = [zbᵢ, żbᵢ, zᵢ, żᵢ]` (m, m/s, m, m/s), the signals `4i … 4i+3` |
//! | [`StateFeedback`] | `c = −K·x̂`, `x̂ = T·m` | any: `T` recovers the state from them |
//!
//! For the half car (`P = 8`, `M = 2`) the corners are front and rear, and `T` is the
//! map of docs/model.md §14, `z = (b·zbf + a·zbr)/(a + b)`, `θ = (zbf − zbr)/(a + b)`
//! (the same for the rates), the wheels read directly; the full car has four corners
//! (`P = 16`, `M = 4`). Each corner law regulates its corner to rest (the zero
//! reference of docs/model.md §4).
//!
//! The quarter car's laws ([`crate::Smc`], [`crate::SuperTwisting`], [`crate::Skyhook`],
//! [`crate::Passive`], [`crate::AnyController`], [`crate::Lqr`]) and their banks are also
//! controllers of this shape, of 4 signals and 1 command, with the zero reference.
//!
//! Lanes: any array `[C; L]` of [`MultiController`]s is a [`MultiLanes`] bank (each lane
//! stepped in turn); [`PerCorner`] of the quarter car's structure-of-arrays banks
//! ([`crate::lanes::SmcLanes`], [`crate::lanes::SuperTwistingLanes`],
//! [`crate::lanes::SkyhookLanes`], `[Passive; L]`) runs each corner's `L` laws together,
//! and [`StateFeedbackLanes`] `L` gains `K` on one recovery `T`. They call the scalar
//! laws' one implementation lane by lane, so every lane's commands are bit for bit those
//! of the scalar controller. The laws allocate nothing.
//!
//! Arithmetic of the state feedback: `x̂_i = Σ_j T_ij·m_j` and `c_m = −Σ_i K_mi·x̂_i`, each
//! sum of rounded products taken left to right ([`crate::lqr::dot_of`]).

// Lane loops index several arrays by the same lane: clearest as index loops.
#![allow(clippy::needless_range_loop)]

use crate::lanes::{Lanes, PackedLanes};
use crate::{lqr, Controller, Measurement, ParamError, Real, Reference};

/// A controller of `M` commands from `P` measured signals.
pub trait MultiController<const P: usize, const M: usize> {
    /// The commands `c_k` (N) from the measurements at `t_k`; `dt` (s) is the sample period
    /// `Ts` over which they are held. Never fails.
    fn commands(&mut self, measurement: &[f64; P], dt: f64) -> [f64; M];
    /// Return to the initial state (integral states zero).
    fn reset(&mut self);
}

/// `L` controllers of `M` commands from `P` measured signals, advanced together.
pub trait MultiLanes<const P: usize, const M: usize, const L: usize> {
    /// The commands `c[j][l]` (N; command `j`, lane `l`) of every lane from its
    /// measurements `m[i][l]` (signal `i`, lane `l`) at `t_k`; `dt` = `Ts` (s).
    fn commands(&mut self, m: &[[f64; L]; P], dt: f64) -> [[f64; L]; M];
    /// Return every lane to its initial state.
    fn reset(&mut self);
}

impl<C: MultiController<P, M>, const P: usize, const M: usize, const L: usize> MultiLanes<P, M, L>
    for [C; L]
{
    #[inline(always)]
    fn commands(&mut self, m: &[[f64; L]; P], dt: f64) -> [[f64; L]; M] {
        let mut c = [[0.0; L]; M];
        for l in 0..L {
            let mut ml = [0.0; P];
            for i in 0..P {
                ml[i] = m[i][l];
            }
            let cl = self[l].commands(&ml, dt);
            for j in 0..M {
                c[j][l] = cl[j];
            }
        }
        c
    }

    fn reset(&mut self) {
        self.iter_mut().for_each(MultiController::reset);
    }
}

/// A bank whose law can also run with its lanes packed in vectors (a [`Real`] such as
/// the simulator's SIMD types): the fast loop evaluates `W` lanes per instruction with the
/// law written once, over [`Real`], so each lane gives the bits [`MultiLanes::commands`]
/// gives it. The loop of any shape's counterpart of [`PackedLanes`].
pub trait PackedMultiLanes<const P: usize, const M: usize, const L: usize>:
    MultiLanes<P, M, L>
{
    /// The bank's gains and controller state for the lanes of one vector.
    type Packed<V: Real>: Copy;
    /// The lanes that `load` reads from each per-lane array (`[f64; L]`), packed, with
    /// the controller state reset.
    fn pack<V: Real>(&self, load: impl Fn(&[f64; L]) -> V) -> Self::Packed<V>;
    /// The commands (N) of the packed lanes for their measurements `m` (signal by
    /// signal); advances the packed state. `dt` = `Ts` (s).
    fn packed_commands<V: Real>(p: &mut Self::Packed<V>, m: &[V; P], dt: f64) -> [V; M];
}

/// One quarter-car law per corner (`K` corners; each reads its 4 signals of `m`): a
/// [`Controller`] per corner, or a [`Lanes`] bank per corner for `L` lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PerCorner<C, const K: usize> {
    /// The corners' laws, in the order of the commands.
    pub corners: [C; K],
}

/// `PerCorner` of `$k` corners, `$p = 4·$k` signals (a const expression cannot be a
/// generic argument, so one instance per car).
macro_rules! per_corner {
    ($k:literal, $p:literal) => {
        impl<C: Controller> MultiController<$p, $k> for PerCorner<C, $k> {
            #[inline]
            fn commands(&mut self, m: &[f64; $p], dt: f64) -> [f64; $k] {
                core::array::from_fn(|i| {
                    let corner = [m[4 * i], m[4 * i + 1], m[4 * i + 2], m[4 * i + 3]];
                    self.corners[i].step(&Measurement::regulate(corner), dt)
                })
            }

            fn reset(&mut self) {
                self.corners.iter_mut().for_each(Controller::reset);
            }
        }

        impl<B: Lanes<L>, const L: usize> MultiLanes<$p, $k, L> for PerCorner<B, $k> {
            #[inline(always)]
            fn commands(&mut self, m: &[[f64; L]; $p], dt: f64) -> [[f64; L]; $k] {
                let zero = Reference::default();
                let mut c = [[0.0; L]; $k];
                for i in 0..$k {
                    let corner = [m[4 * i], m[4 * i + 1], m[4 * i + 2], m[4 * i + 3]];
                    c[i] = self.corners[i].commands(&corner, &zero, dt);
                }
                c
            }

            fn reset(&mut self) {
                self.corners.iter_mut().for_each(Lanes::reset);
            }
        }

        impl<B: PackedLanes<L>, const L: usize> PackedMultiLanes<$p, $k, L> for PerCorner<B, $k> {
            type Packed<V: Real> = [B::Packed<V>; $k];
            fn pack<V: Real>(&self, load: impl Fn(&[f64; L]) -> V) -> Self::Packed<V> {
                core::array::from_fn(|i| self.corners[i].pack(&load))
            }
            #[inline(always)]
            fn packed_commands<V: Real>(p: &mut Self::Packed<V>, m: &[V; $p], dt: f64) -> [V; $k] {
                // the zero reference of the scalar corner laws (`Measurement::regulate`)
                let zero = Reference::default();
                let mut c = [V::splat(0.0); $k];
                for i in 0..$k {
                    let corner = [m[4 * i], m[4 * i + 1], m[4 * i + 2], m[4 * i + 3]];
                    c[i] = B::packed_commands(&mut p[i], &corner, &zero, dt).0;
                }
                c
            }
        }
    };
}

per_corner!(2, 8);
per_corner!(4, 16);

/// A quarter car's law (or a bank of them) as a controller of any shape: its four
/// signals `[ys, ẏs, yus, ẏus]` in, its one command out, with the zero reference of
/// docs/model.md §4 (the bits of [`Controller::step`] with [`Measurement::regulate`], and
/// of [`Lanes::commands`] with [`Reference::default`]).
macro_rules! quarter_car_law {
    ($($law:ty),*) => {$(
        impl MultiController<4, 1> for $law {
            #[inline]
            fn commands(&mut self, m: &[f64; 4], dt: f64) -> [f64; 1] {
                [Controller::step(self, &Measurement::regulate(*m), dt)]
            }
            fn reset(&mut self) {
                Controller::reset(self);
            }
        }
    )*};
}

quarter_car_law!(
    crate::Passive,
    crate::Smc,
    crate::SuperTwisting,
    crate::Skyhook,
    crate::AnyController
);

macro_rules! quarter_car_bank {
    ($($bank:ident),*) => {$(
        impl<const L: usize> MultiLanes<4, 1, L> for crate::lanes::$bank<L> {
            #[inline(always)]
            fn commands(&mut self, m: &[[f64; L]; 4], dt: f64) -> [[f64; L]; 1] {
                [Lanes::commands(self, m, &Reference::default(), dt)]
            }
            fn reset(&mut self) {
                Lanes::reset(self);
            }
        }

        impl<const L: usize> PackedMultiLanes<4, 1, L> for crate::lanes::$bank<L> {
            type Packed<V: Real> = <Self as PackedLanes<L>>::Packed<V>;
            fn pack<V: Real>(&self, load: impl Fn(&[f64; L]) -> V) -> Self::Packed<V> {
                PackedLanes::pack(self, load)
            }
            #[inline(always)]
            fn packed_commands<V: Real>(p: &mut Self::Packed<V>, m: &[V; 4], dt: f64) -> [V; 1] {
                [<Self as PackedLanes<L>>::packed_commands(p, m, &Reference::default(), dt).0]
            }
        }
    )*};
}

quarter_car_bank!(SmcLanes, SuperTwistingLanes, SkyhookLanes);

/// Linear state feedback `c = −K·(T·m)` of `N` states from `P` signals, `M` commands.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateFeedback<const P: usize, const N: usize, const M: usize> {
    /// `T`: the state from the measurements (rows: states).
    pub recover: [[f64; P]; N],
    /// `K` (rows: commands; N per state unit).
    pub gain: [[f64; N]; M],
}

/// The law of [`StateFeedback`] for any [`Real`] — its one implementation, shared with
/// [`StateFeedbackLanes`]: `x̂ = T·m`, then `c_j = −K_j·x̂` ([`lqr::law_of`]).
#[inline(always)]
pub fn state_feedback_of<V: Real, const P: usize, const N: usize, const M: usize>(
    recover: &[[f64; P]; N],
    gain: &[[V; N]; M],
    m: &[V; P],
) -> [V; M] {
    let mut x = [V::splat(0.0); N];
    for i in 0..N {
        let mut t = [V::splat(0.0); P];
        for j in 0..P {
            t[j] = V::splat(recover[i][j]);
        }
        x[i] = lqr::dot_of(&t, m);
    }
    let mut c = [V::splat(0.0); M];
    for j in 0..M {
        c[j] = lqr::law_of(&gain[j], &x);
    }
    c
}

impl<const P: usize, const N: usize, const M: usize> MultiController<P, M>
    for StateFeedback<P, N, M>
{
    #[inline]
    fn commands(&mut self, m: &[f64; P], _dt: f64) -> [f64; M] {
        state_feedback_of(&self.recover, &self.gain, m)
    }

    fn reset(&mut self) {}
}

/// `L` state-feedback laws `c = −K_l·(T·m)` sharing the recovery `T`, the gains in
/// structure-of-arrays form (`gain[j][i][l]`: command `j`, state `i`, lane `l`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateFeedbackLanes<const P: usize, const N: usize, const M: usize, const L: usize> {
    recover: [[f64; P]; N],
    gain: [[[f64; L]; N]; M],
}

impl<const P: usize, const N: usize, const M: usize, const L: usize>
    StateFeedbackLanes<P, N, M, L>
{
    /// Gather `L` laws (they must share one recovery `T`).
    pub fn new(lanes: &[StateFeedback<P, N, M>; L]) -> Result<Self, ParamError> {
        let first = lanes.first().ok_or(ParamError::LaneMismatch("no lanes"))?;
        if lanes.iter().any(|f| f.recover != first.recover) {
            return Err(ParamError::LaneMismatch(
                "the state-feedback laws must share one state recovery",
            ));
        }
        Ok(Self {
            recover: first.recover,
            gain: core::array::from_fn(|j| {
                core::array::from_fn(|i| core::array::from_fn(|l| lanes[l].gain[j][i]))
            }),
        })
    }

    /// The recovery `T` shared by the lanes.
    pub fn recover(&self) -> &[[f64; P]; N] {
        &self.recover
    }

    /// Lane `l`'s gain `K` (rows: commands).
    pub fn gain(&self, l: usize) -> [[f64; N]; M] {
        core::array::from_fn(|j| core::array::from_fn(|i| self.gain[j][i][l]))
    }
}

impl<const P: usize, const N: usize, const M: usize, const L: usize> MultiLanes<P, M, L>
    for StateFeedbackLanes<P, N, M, L>
{
    #[inline(always)]
    fn commands(&mut self, m: &[[f64; L]; P], _dt: f64) -> [[f64; L]; M] {
        let mut c = [[0.0; L]; M];
        for l in 0..L {
            let mut ml = [0.0; P];
            for i in 0..P {
                ml[i] = m[i][l];
            }
            let gain: [[f64; N]; M] =
                core::array::from_fn(|j| core::array::from_fn(|i| self.gain[j][i][l]));
            let cl = state_feedback_of(&self.recover, &gain, &ml);
            for j in 0..M {
                c[j][l] = cl[j];
            }
        }
        c
    }

    fn reset(&mut self) {}
}

/// [`StateFeedbackLanes`] packed: the recovery and the gains of one vector's lanes.
#[derive(Clone, Copy, Debug)]
pub struct PackedStateFeedback<V, const P: usize, const N: usize, const M: usize> {
    recover: [[f64; P]; N],
    gain: [[V; N]; M],
}

impl<const P: usize, const N: usize, const M: usize, const L: usize> PackedMultiLanes<P, M, L>
    for StateFeedbackLanes<P, N, M, L>
{
    type Packed<V: Real> = PackedStateFeedback<V, P, N, M>;
    fn pack<V: Real>(&self, load: impl Fn(&[f64; L]) -> V) -> Self::Packed<V> {
        PackedStateFeedback {
            recover: self.recover,
            gain: core::array::from_fn(|j| core::array::from_fn(|i| load(&self.gain[j][i]))),
        }
    }
    #[inline(always)]
    fn packed_commands<V: Real>(p: &mut Self::Packed<V>, m: &[V; P], _dt: f64) -> [V; M] {
        state_feedback_of(&p.recover, &p.gain, m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lanes::{SkyhookLanes, SmcLanes, SuperTwistingLanes};
    use crate::{NominalModel, Passive, Skyhook, Smc, SuperTwisting, Switching};

    #[test]
    fn per_corner_laws_read_their_own_corner() {
        let sky = Skyhook::new(100.0, 10.0).unwrap();
        let mut c = PerCorner {
            corners: [sky, sky],
        };
        let m = [0.0, 0.5, 0.0, -0.2, 0.0, 0.25, 0.0, 0.1];
        let u = c.commands(&m, 1e-3);
        // c_k = −c_sky·żb + c_ground·żw per corner
        assert_eq!(u, [-100.0 * 0.5 + 10.0 * -0.2, -100.0 * 0.25 + 10.0 * 0.1]);
        let mut p = PerCorner {
            corners: [Passive; 2],
        };
        assert_eq!(p.commands(&m, 1e-3), [0.0, 0.0]);
        // four corners: corner i reads signals 4i … 4i+3
        let mut four = PerCorner { corners: [sky; 4] };
        let m16: [f64; 16] = core::array::from_fn(|i| 0.1 * i as f64);
        let u4 = four.commands(&m16, 1e-3);
        for i in 0..4 {
            assert_eq!(u4[i], -100.0 * m16[4 * i + 1] + 10.0 * m16[4 * i + 3]);
        }
    }

    #[test]
    fn state_feedback_recovers_then_multiplies() {
        // T: x = [m0 + m1, m1], K = [[2, 0], [0, 3]] → c = −[2(m0 + m1), 3·m1]
        let mut f = StateFeedback {
            recover: [[1.0, 1.0], [0.0, 1.0]],
            gain: [[2.0, 0.0], [0.0, 3.0]],
        };
        assert_eq!(f.commands(&[1.0, 2.0], 1e-3), [-6.0, -6.0]);
    }

    /// Eight corner measurements per lane, varied with `k` and the lane, with zeros of
    /// both signs now and then.
    fn corners<const L: usize>(k: usize) -> [[f64; L]; 8] {
        core::array::from_fn(|i| {
            core::array::from_fn(|l| {
                let t = k as f64 * 0.37 + l as f64 * 1.1 + i as f64 * 0.3;
                match (k + i + l) % 11 {
                    0 => 0.0,
                    1 => -0.0,
                    _ => 0.02 * t.sin() * (1.0 + i as f64),
                }
            })
        })
    }

    /// Every lane's commands of `bank` equal those of the scalar `laws`, compared by
    /// their bits, over 200 samples (the integral states advancing), then after a reset.
    fn same_bits<B: MultiLanes<8, 2, L>, C: MultiController<8, 2> + Copy, const L: usize>(
        bank: &mut B,
        laws: [C; L],
    ) {
        let mut scalar = laws;
        for round in 0..2 {
            for k in 0..200 {
                let m = corners::<L>(k);
                let got = bank.commands(&m, 1e-3);
                for l in 0..L {
                    let ml: [f64; 8] = core::array::from_fn(|i| m[i][l]);
                    let want = scalar[l].commands(&ml, 1e-3);
                    for j in 0..2 {
                        assert_eq!(
                            got[j][l].to_bits(),
                            want[j].to_bits(),
                            "round {round} k {k} lane {l} command {j}"
                        );
                    }
                }
            }
            bank.reset();
            scalar.iter_mut().for_each(MultiController::reset);
        }
    }

    /// A bank's packed law on `f64` (one lane per "vector") gives, lane by lane, the bits
    /// of its lane arrays.
    fn packed_same_bits<B: PackedMultiLanes<8, 2, L> + Clone, const L: usize>(bank: &B) {
        let mut lanes = bank.clone();
        lanes.reset();
        let mut packed: [B::Packed<f64>; L] = core::array::from_fn(|l| bank.pack(|a| a[l]));
        for k in 0..200 {
            let m = corners::<L>(k);
            let want = lanes.commands(&m, 1e-3);
            for l in 0..L {
                let ml: [f64; 8] = core::array::from_fn(|i| m[i][l]);
                let got = B::packed_commands(&mut packed[l], &ml, 1e-3);
                for j in 0..2 {
                    assert_eq!(got[j].to_bits(), want[j][l].to_bits(), "k {k} lane {l}");
                }
            }
        }
    }

    fn models() -> [NominalModel; 2] {
        [
            NominalModel {
                sprung_mass: 370.0,
                suspension_stiffness: 18e3,
                suspension_damping: 1e3,
            },
            NominalModel {
                sprung_mass: 320.0,
                suspension_stiffness: 22e3,
                suspension_damping: 1.1e3,
            },
        ]
    }

    #[test]
    fn per_corner_banks_equal_scalar_corner_laws_bit_for_bit() {
        let [mf, mr] = models();
        for sw in [
            Switching::Sign,
            Switching::Saturation {
                boundary_layer: 0.01,
            },
            Switching::Sigmoid {
                boundary_layer: 0.02,
            },
        ] {
            let f: [Smc; 4] =
                core::array::from_fn(|l| Smc::new(mf, 5.0 + l as f64, 0.3 * l as f64, sw).unwrap());
            let r: [Smc; 4] =
                core::array::from_fn(|l| Smc::new(mr, 12.0 - l as f64, 0.7, sw).unwrap());
            let mut bank = PerCorner {
                corners: [SmcLanes::new(&f).unwrap(), SmcLanes::new(&r).unwrap()],
            };
            packed_same_bits(&bank);
            same_bits(
                &mut bank,
                core::array::from_fn(|l| PerCorner {
                    corners: [f[l], r[l]],
                }),
            );
        }
        let f: [SuperTwisting; 3] = core::array::from_fn(|l| {
            SuperTwisting::new(mf, 10.0, 1.43 + l as f64, 9.69 * (l + 1) as f64).unwrap()
        });
        let r: [SuperTwisting; 3] =
            core::array::from_fn(|l| SuperTwisting::new(mr, 4.0 + l as f64, 3.0, 20.0).unwrap());
        let mut bank = PerCorner {
            corners: [
                SuperTwistingLanes::new(&f).unwrap(),
                SuperTwistingLanes::new(&r).unwrap(),
            ],
        };
        packed_same_bits(&bank);
        same_bits(
            &mut bank,
            core::array::from_fn(|l| PerCorner {
                corners: [f[l], r[l]],
            }),
        );
        let f: [Skyhook; 4] =
            core::array::from_fn(|l| Skyhook::new(100.0 * l as f64, 5.0).unwrap());
        let r: [Skyhook; 4] = core::array::from_fn(|l| Skyhook::new(30.0, l as f64).unwrap());
        let mut bank = PerCorner {
            corners: [SkyhookLanes::new(&f), SkyhookLanes::new(&r)],
        };
        packed_same_bits(&bank);
        same_bits(
            &mut bank,
            core::array::from_fn(|l| PerCorner {
                corners: [f[l], r[l]],
            }),
        );
        let mut bank = PerCorner {
            corners: [[Passive; 2], [Passive; 2]],
        };
        same_bits(
            &mut bank,
            [PerCorner {
                corners: [Passive; 2],
            }; 2],
        );
    }

    #[test]
    fn arrays_of_controllers_are_banks_bit_for_bit() {
        let [mf, mr] = models();
        let laws: [PerCorner<SuperTwisting, 2>; 2] = core::array::from_fn(|l| PerCorner {
            corners: [
                SuperTwisting::new(mf, 10.0, 2.0 + l as f64, 9.0).unwrap(),
                SuperTwisting::new(mr, 10.0, 1.0, 4.0 * l as f64).unwrap(),
            ],
        });
        let mut bank = laws;
        same_bits(&mut bank, laws);
    }

    #[test]
    fn state_feedback_lanes_equal_the_scalar_law_bit_for_bit() {
        // a half car's recovery T (a = 1.3, b = 1.5) and four gains
        let (a, b) = (1.3, 1.5);
        let mut t = [[0.0; 8]; 8];
        for r in 0..2 {
            // z, θ and their rates from the body corners (signals 0, 4 and 1, 5)
            t[r][r] = b / (a + b);
            t[r][4 + r] = a / (a + b);
            t[2 + r][r] = 1.0 / (a + b);
            t[2 + r][4 + r] = -1.0 / (a + b);
        }
        for (i, j) in [(4, 2), (5, 3), (6, 6), (7, 7)] {
            t[i][j] = 1.0;
        }
        let laws: [StateFeedback<8, 8, 2>; 4] = core::array::from_fn(|l| StateFeedback {
            recover: t,
            gain: core::array::from_fn(|j| {
                core::array::from_fn(|i| {
                    ((i + 3 * j + l) as f64 * 0.77).sin() * 1e3 * if l == 2 { -0.0 } else { 1.0 }
                })
            }),
        });
        let mut bank = StateFeedbackLanes::new(&laws).unwrap();
        for l in 0..4 {
            assert_eq!(bank.gain(l), laws[l].gain);
        }
        assert_eq!(bank.recover(), &t);
        packed_same_bits(&bank);
        same_bits(&mut bank, laws);
        let mut other = laws;
        other[3].recover[0][0] = 0.5;
        assert!(StateFeedbackLanes::new(&other).is_err());
    }

    #[test]
    fn state_feedback_sums_left_to_right_from_the_first_product() {
        // 1e16 − 1e16 + 1 is 1 left to right and 0 right to left (−1e16 + 1 rounds to
        // −1e16)
        let mut f = StateFeedback {
            recover: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            gain: [[1e16, -1e16, 1.0]],
        };
        assert_eq!(f.commands(&[1.0, 1.0, 1.0], 1e-3), [-1.0]);
        // zeros keep the signs of a sum that starts from −0 (Iterator::sum's start): all
        // products −0 give −0, so x̂ = −0 and c = −(K·x̂) = −(+1e16·−0 + …) = +0 here
        let x = f.commands(&[-0.0, -0.0, -0.0], 1e-3)[0];
        let by_sum = -[1e16f64, -1e16, 1.0]
            .iter()
            .map(|k| k * [1.0f64, 0.0, 0.0].iter().map(|t| t * -0.0).sum::<f64>())
            .sum::<f64>();
        assert_eq!(x.to_bits(), by_sum.to_bits());
    }
}
