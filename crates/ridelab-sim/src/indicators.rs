//! Statistics of recorded signals, the one implementation of each formula (docs/model.md
//! §5, §14): with `mean` over all `n` samples, `rms(z) = sqrt(mean(z²))`, `max |z|`, and
//! ψ4/ψ5's deviation from the mean magnitude `mean(|z_k − mean(|z|)|)`, sums taken in
//! sample order. The quarter car's indicators built on them are in
//! [`crate::quarter_car::indicators`] (re-exported here).

// Lane loops index several arrays by the same lane: clearest as index loops.
#![allow(clippy::needless_range_loop)]

use crate::simd::Vector;

pub use crate::quarter_car::indicators::{
    ExtraSums, Fitness, FitnessSums, Getter, IndicatorLanes, IndicatorRecorder, Indicators,
};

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

/// ψ4/ψ5: `mean(|z_k − mean(|z|)|)` (eqs. 41–42).
pub fn deviation_from_mean_magnitude(z: &[f64]) -> f64 {
    if z.is_empty() {
        return 0.0;
    }
    let m = z.iter().map(|v| v.abs()).sum::<f64>() / z.len() as f64;
    z.iter().map(|v| (v - m).abs()).sum::<f64>() / z.len() as f64
}

/// [`deviation_from_mean_magnitude`] of every lane of `z` (`z[k][l]`: sample `k`, lane
/// `l`), the lanes side by side so that their sums run in parallel. Each lane's sums are
/// taken in the same order as the scalar function's, so the results are bit for bit the
/// same.
pub fn deviation_lanes<const L: usize>(z: &[[f64; L]]) -> [f64; L] {
    if z.is_empty() {
        return [0.0; L];
    }
    let n = z.len() as f64;
    let mut m = [0.0; L];
    for v in z {
        for l in 0..L {
            m[l] += v[l].abs();
        }
    }
    deviations_about([(z, m.map(|s| s / n))])[0]
}

/// `mean(|z_k − m|)` of every lane, for `A` arrays at once (one pass over the samples,
/// the sums in index order as in [`deviation_from_mean_magnitude`]).
#[inline(always)]
pub(crate) fn deviations_about<const L: usize, const A: usize>(
    zs: [(&[[f64; L]], [f64; L]); A],
) -> [[f64; L]; A] {
    let n = zs[0].0.len().max(1) as f64;
    deviation_sums::<f64, L, L, A>(zs, 0).map(|row| row.map(|x| x / n))
}

/// `Σ_k |z_k − m|` for the `G·W` lanes of every `z` from lane `first` on, `W` lanes per
/// vector `V` and `G` vectors side by side (`m` per vector): each lane's sum is taken in
/// sample order from 0, as in [`deviation_from_mean_magnitude`], so the bits do not
/// depend on `V` or `G`. Inlined, so that it is compiled for the instruction set of its
/// caller's loop.
#[inline(always)]
pub(crate) fn deviation_sums<V: Vector, const L: usize, const G: usize, const A: usize>(
    zs: [(&[[f64; L]], [V; G]); A],
    first: usize,
) -> [[V; G]; A] {
    let n = zs[0].0.len();
    let mut d = [[V::splat(0.0); G]; A];
    for k in 0..n {
        for a in 0..A {
            let (z, m) = &zs[a];
            for g in 0..G {
                let v = V::load(&z[k][first + g * V::W..]);
                d[a][g] = d[a][g] + (v - m[g]).abs();
            }
        }
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deviation_lanes_equal_the_scalar_function() {
        let z: Vec<[f64; 3]> = (0..101)
            .map(|k| {
                let t = k as f64 * 0.1;
                [t.sin(), -t * t, (3.0 * t).cos() - 0.2]
            })
            .collect();
        let d = deviation_lanes(&z);
        for l in 0..3 {
            let col: Vec<f64> = z.iter().map(|v| v[l]).collect();
            assert_eq!(d[l], deviation_from_mean_magnitude(&col));
        }
    }

    #[test]
    fn utilities() {
        assert_eq!(rms(&[3.0, -4.0, 0.0, 0.0]), 2.5);
        assert_eq!(rms(&[]), 0.0);
        assert_eq!(mean(&[1.0, 2.0]), 1.5);
        assert_eq!(max_abs(&[1.0, -3.0]), 3.0);
        assert_eq!(deviation_from_mean_magnitude(&[1.0, -3.0, 2.0]), 2.0);
    }
}
