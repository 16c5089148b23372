//! Controllers of plants with several commands (docs/model.md §14): a vector of `P`
//! measured signals in, `M` commands out, every sample.
//!
//! | law | commands | measurements |
//! |---|---|---|
//! | [`PerCorner`] | one quarter-car law ([`Controller`]) per corner `i`: `ūi = Cᵢ(mᵢ)` | corner `i`'s `mᵢ = [zbᵢ, żbᵢ, zᵢ, żᵢ]` (m, m/s, m, m/s), the signals `4i … 4i+3` |
//! | [`StateFeedback`] | `c = −K·x̂`, `x̂ = T·m` | any: `T` recovers the state from them |
//!
//! For the half car (`P = 8`, `M = 2`) the corners are front and rear, and `T` is the
//! map of docs/model.md §14, `z = (b·zbf + a·zbr)/(a + b)`, `θ = (zbf − zbr)/(a + b)`
//! (the same for the rates), the wheels read directly. The laws allocate nothing.

use crate::{Controller, Measurement};

/// A controller of `M` commands from `P` measured signals.
pub trait MultiController<const P: usize, const M: usize> {
    /// The commands `c_k` (N) from the measurements at `t_k`; `dt` (s) is the sample period
    /// `Ts` over which they are held. Never fails.
    fn commands(&mut self, measurement: &[f64; P], dt: f64) -> [f64; M];
    /// Return to the initial state (integral states zero).
    fn reset(&mut self);
}

/// One quarter-car law per corner (`K` corners; each reads its 4 signals of `m`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PerCorner<C, const K: usize> {
    /// The corners' laws, in the order of the commands.
    pub corners: [C; K],
}

impl<C: Controller> PerCorner<C, 2> {
    /// Corner `i`'s four signals of `m`.
    #[inline(always)]
    fn corner(m: &[f64; 8], i: usize) -> Measurement {
        Measurement::regulate([m[4 * i], m[4 * i + 1], m[4 * i + 2], m[4 * i + 3]])
    }
}

impl<C: Controller> MultiController<8, 2> for PerCorner<C, 2> {
    #[inline]
    fn commands(&mut self, m: &[f64; 8], dt: f64) -> [f64; 2] {
        let front = self.corners[0].step(&Self::corner(m, 0), dt);
        let rear = self.corners[1].step(&Self::corner(m, 1), dt);
        [front, rear]
    }

    fn reset(&mut self) {
        self.corners.iter_mut().for_each(Controller::reset);
    }
}

/// Linear state feedback `c = −K·(T·m)` of `N` states from `P` signals, `M` commands.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateFeedback<const P: usize, const N: usize, const M: usize> {
    /// `T`: the state from the measurements (rows: states).
    pub recover: [[f64; P]; N],
    /// `K` (rows: commands; N per state unit).
    pub gain: [[f64; N]; M],
}

impl<const P: usize, const N: usize, const M: usize> MultiController<P, M>
    for StateFeedback<P, N, M>
{
    #[inline]
    fn commands(&mut self, m: &[f64; P], _dt: f64) -> [f64; M] {
        let mut x = [0.0; N];
        for (xi, row) in x.iter_mut().zip(&self.recover) {
            *xi = row.iter().zip(m).map(|(t, v)| t * v).sum();
        }
        let mut c = [0.0; M];
        for (ci, row) in c.iter_mut().zip(&self.gain) {
            *ci = -row.iter().zip(&x).map(|(k, v)| k * v).sum::<f64>();
        }
        c
    }

    fn reset(&mut self) {}
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Passive, Skyhook};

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
}
