//! Performance indicators and fitness functions (paper eqs. 38–46, SPEC §5).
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

use ridelab_model::QuarterCar;

use crate::Trace;

/// `sqrt(mean(z²))`; 0 for an empty slice.
pub fn rms(z: &[f64]) -> f64 {
    if z.is_empty() {
        return 0.0;
    }
    (z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64).sqrt()
}

/// `mean(z)`; 0 for an empty slice.
pub fn mean(z: &[f64]) -> f64 {
    if z.is_empty() {
        return 0.0;
    }
    z.iter().sum::<f64>() / z.len() as f64
}

/// `max |z|`; 0 for an empty slice.
pub fn max_abs(z: &[f64]) -> f64 {
    z.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// ψ1 = `Σ |r_k − y_k|` (eq. 38) for a reference `r` and output `y`.
pub fn tracking_sum(reference: impl IntoIterator<Item = f64>, y: &[f64]) -> f64 {
    reference
        .into_iter()
        .zip(y)
        .map(|(r, v)| (r - v).abs())
        .sum()
}

/// ψ3: the number of `k ≥ 1` with `z_k·z_{k−1} < 0` (eq. 40); a pass through an exact
/// zero is not counted.
pub fn sign_changes(z: &[f64]) -> u64 {
    z.windows(2).filter(|w| w[0] * w[1] < 0.0).count() as u64
}

/// ψ4/ψ5: `mean(|z_k − mean(|z|)|)` (eqs. 41–42).
pub fn deviation_from_mean_magnitude(z: &[f64]) -> f64 {
    if z.is_empty() {
        return 0.0;
    }
    let m = z.iter().map(|v| v.abs()).sum::<f64>() / z.len() as f64;
    z.iter().map(|v| (v - m).abs()).sum::<f64>() / z.len() as f64
}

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
}

impl Indicators {
    /// The five fitness functions `[ψ1, …, ψ5]` as objectives to minimise.
    pub fn objectives(&self) -> [f64; 5] {
        [self.psi1, self.psi2, self.psi3 as f64, self.psi4, self.psi5]
    }

    /// Compute the indicators of `trace`, recorded on `car`, with the zero reference.
    pub fn from_trace(trace: &Trace, car: &QuarterCar) -> Self {
        let kt = car.params().tire_stiffness;
        let tire: Vec<f64> = trace
            .yus
            .iter()
            .zip(&trace.y0)
            .map(|(yus, y0)| kt * (yus - y0))
            .collect();
        let travel = trace.suspension_travel();
        let ci = rms(&trace.u_dot);
        Self {
            rci: rms(&trace.ys_ddot),
            rhi: rms(&tire),
            cei: rms(&trace.u),
            ci,
            psi1: tracking_sum(core::iter::repeat(0.0), &trace.ys),
            psi2: ci,
            psi3: sign_changes(&trace.ys_ddot),
            psi4: deviation_from_mean_magnitude(&trace.u),
            psi5: deviation_from_mean_magnitude(&trace.ys_ddot),
            max_suspension_travel: max_abs(&travel),
            rms_suspension_travel: rms(&travel),
            max_tire_force_ratio: max_abs(&tire) / car.static_tire_load(),
            max_abs_u: max_abs(&trace.u),
            max_abs_ys_ddot: max_abs(&trace.ys_ddot),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Each formula on a small array computed by hand.

    #[test]
    fn rms_by_hand() {
        // sqrt((9 + 16 + 0 + 0)/4) = 2.5
        assert_eq!(rms(&[3.0, -4.0, 0.0, 0.0]), 2.5);
        assert_eq!(rms(&[]), 0.0);
    }

    #[test]
    fn psi1_is_a_sum_not_a_mean() {
        // |0 − 0.1| + |0 + 0.2| + |0 − 0| = 0.3
        let v = tracking_sum(core::iter::repeat(0.0), &[0.1, -0.2, 0.0]);
        assert!((v - 0.3).abs() < 1e-16);
        // with a reference: |1 − 0.5| + |2 − 3| = 1.5
        assert_eq!(tracking_sum([1.0, 2.0], &[0.5, 3.0]), 1.5);
    }

    #[test]
    fn psi3_counts_strict_sign_changes() {
        // + − − + 0 − + : changes at (+,−), (−,+), (−,+) = 3; the pass through 0 is not counted
        assert_eq!(sign_changes(&[1.0, -1.0, -2.0, 3.0, 0.0, -1.0, 2.0]), 3);
        assert_eq!(sign_changes(&[1.0]), 0);
        assert_eq!(sign_changes(&[]), 0);
        assert_eq!(sign_changes(&[0.0, 0.0, 1.0]), 0);
    }

    #[test]
    fn psi4_psi5_deviation_from_mean_magnitude() {
        // z = [1, −3, 2]: mean|z| = 2; |1−2| + |−3−2| + |2−2| = 6 → 6/3 = 2
        assert_eq!(deviation_from_mean_magnitude(&[1.0, -3.0, 2.0]), 2.0);
        // all positive constant → 0
        assert_eq!(deviation_from_mean_magnitude(&[4.0, 4.0]), 0.0);
        // [−1, −1]: mean|z| = 1; |−1 − 1| = 2 each → 2 (not the mean absolute deviation)
        assert_eq!(deviation_from_mean_magnitude(&[-1.0, -1.0]), 2.0);
    }

    #[test]
    fn indicators_from_a_hand_made_trace() {
        let car = QuarterCar::new(Default::default()).unwrap();
        let tr = Trace {
            t: vec![0.0, 0.001, 0.002],
            ys: vec![0.0, 0.01, -0.02],
            ys_dot: vec![0.0; 3],
            yus: vec![0.0, 0.002, 0.001],
            yus_dot: vec![0.0; 3],
            y0: vec![0.0, 0.001, 0.003],
            u: vec![0.0, 2.0, -1.0],
            d: vec![0.0; 3],
            ys_ddot: vec![1.0, -2.0, 2.0],
            u_dot: vec![0.0, 2000.0, -3000.0],
            sigma: vec![0.0; 3],
            integral: vec![0.0; 3],
            u_equivalent: vec![0.0; 3],
            u_switching: vec![0.0; 3],
        };
        let i = Indicators::from_trace(&tr, &car);
        assert!((i.rci - 3.0f64.sqrt()).abs() < 1e-15); // (1+4+4)/3 = 3
                                                        // tire forces 2500·[0, 0.001, −0.002] = [0, 2.5, −5] → rms = sqrt(31.25/3)
        assert!((i.rhi - (31.25f64 / 3.0).sqrt()).abs() < 1e-12);
        assert!((i.cei - (5.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert!((i.ci - (13e6f64 / 3.0).sqrt()).abs() < 1e-9);
        assert_eq!(i.psi2, i.ci);
        assert!((i.psi1 - 0.03).abs() < 1e-16);
        assert_eq!(i.psi3, 2);
        // u: mean|u| = 1; |0−1| + |2−1| + |−1−1| = 4 → 4/3
        assert!((i.psi4 - 4.0 / 3.0).abs() < 1e-15);
        // ÿs: mean|.| = 5/3; |1−5/3| + |−2−5/3| + |2−5/3| = 2/3 + 11/3 + 1/3 = 14/3 → 14/9
        assert!((i.psi5 - 14.0 / 9.0).abs() < 1e-15);
        assert!((i.max_suspension_travel - 0.021).abs() < 1e-15);
        assert!((i.max_tire_force_ratio - 5.0 / (3.45 * 9.806_65)).abs() < 1e-12);
        assert_eq!(i.max_abs_u, 2.0);
        assert_eq!(i.objectives()[2], 2.0);
    }
}
