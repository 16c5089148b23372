//! Random draws used by the operators, on one [`ChaCha8Rng`] owned by the driver thread.
//!
//! Only `rand_core` is used, so the mapping from the generator's words to the numbers the
//! algorithms see is written here once and does not change with a dependency upgrade:
//!
//! * `uniform(rng)` = `(next_u64 >> 11) · 2⁻⁵³`, uniform on `[0, 1)` with 53 random bits;
//! * `below(rng, n)` = Lemire's multiply-and-reject method (unbiased) on `next_u64`;
//! * `shuffle` = Fisher–Yates from the last element down.

use rand_chacha::ChaCha8Rng;
use rand_core::RngCore;

/// The generator of every run: ChaCha with 8 rounds (Bernstein 2008), seeded from a `u64`
/// with `rand_core::SeedableRng::seed_from_u64`.
pub type Rng = ChaCha8Rng;

/// Uniform `f64` on `[0, 1)`.
#[inline]
pub(crate) fn uniform(rng: &mut Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Uniform integer on `0..n` (`n > 0`), unbiased.
#[inline]
pub(crate) fn below(rng: &mut Rng, n: usize) -> usize {
    debug_assert!(n > 0);
    let n = n as u64;
    loop {
        let m = (rng.next_u64() as u128) * (n as u128);
        let low = m as u64;
        if low >= n.wrapping_neg() % n {
            return (m >> 64) as usize;
        }
    }
}

/// Fisher–Yates shuffle.
pub(crate) fn shuffle<T>(rng: &mut Rng, v: &mut [T]) {
    for i in (1..v.len()).rev() {
        let j = below(rng, i + 1);
        v.swap(i, j);
    }
}

/// A uniformly random permutation of `0..n`.
pub(crate) fn permutation(rng: &mut Rng, n: usize) -> Vec<usize> {
    let mut p: Vec<usize> = (0..n).collect();
    shuffle(rng, &mut p);
    p
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_core::SeedableRng;

    #[test]
    fn uniform_in_unit_interval_and_below_in_range() {
        let mut rng = Rng::seed_from_u64(7);
        let mut counts = [0usize; 5];
        for _ in 0..10_000 {
            let u = uniform(&mut rng);
            assert!((0.0..1.0).contains(&u));
            counts[below(&mut rng, 5)] += 1;
        }
        for c in counts {
            assert!((1800..2200).contains(&c), "{counts:?}");
        }
    }

    #[test]
    fn permutation_is_a_permutation() {
        let mut rng = Rng::seed_from_u64(1);
        let mut p = permutation(&mut rng, 50);
        p.sort_unstable();
        assert_eq!(p, (0..50).collect::<Vec<_>>());
    }
}
