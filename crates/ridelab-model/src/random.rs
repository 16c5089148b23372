//! ridelab's own seeded random numbers, for sensor noise (docs/model.md §9) and
//! uncertainty draws (§11): the same bits on every platform and for every thread count.
//!
//! - Generator: **xoshiro256\*\*** (Blackman & Vigna 2018), 256 bits of state, period
//!   2²⁵⁶ − 1. Its four state words are the first four outputs of **SplitMix64**
//!   (Steele, Lea & Flood 2014) started at `seed ⊕ mix(stream)`, where `mix` is
//!   SplitMix64's output function — the seeding its authors recommend, with a stream
//!   number so that independent sequences (sensor noise; uncertainty sample `i`) come
//!   from one user seed without sharing state.
//! - Uniform: `U = (x >> 11)·2⁻⁵³ ∈ [0, 1)` from one 64-bit output `x`.
//! - Standard normal: Box–Muller, `r = √(−2 ln(1 − U₁))`, `z₀ = r·cos(2πU₂)`,
//!   `z₁ = r·sin(2πU₂)` — two outputs per pair of normals, `z₀` first; the
//!   transcendental functions are `libm`'s, so results do not depend on the platform's
//!   math library.

/// SplitMix64's output function (a bijective 64-bit mixer).
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The SplitMix64 generator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The next output.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        mix64(self.0)
    }
}

/// The xoshiro256\*\* generator with a Box–Muller normal on top (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rng {
    s: [u64; 4],
    spare: Option<f64>,
}

impl Rng {
    /// Stream `stream` of seed `seed`.
    pub fn new(seed: u64, stream: u64) -> Self {
        let mut sm = SplitMix64(seed ^ mix64(stream));
        let s = [sm.next_u64(), sm.next_u64(), sm.next_u64(), sm.next_u64()];
        Self::from_state(s)
    }

    /// A generator with the raw state `s` (not all zero).
    pub fn from_state(s: [u64; 4]) -> Self {
        Self { s, spare: None }
    }

    /// The next 64-bit output.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// A uniform number in `[0, 1)` (53 random bits).
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal number (Box–Muller; the second of each pair is kept for the
    /// next call).
    pub fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let u1 = self.uniform();
        let u2 = self.uniform();
        // 1 − U₁ ∈ (0, 1]: the logarithm is finite
        let r = libm::sqrt(-2.0 * libm::log(1.0 - u1));
        let (s, c) = libm::sincos(2.0 * core::f64::consts::PI * u2);
        self.spare = Some(r * s);
        r * c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_published_vector() {
        // Steele, Lea & Flood's SplitMix64 (Java's SplittableRandom) from 1234567
        let mut g = SplitMix64(1_234_567);
        assert_eq!(g.next_u64(), 6_457_827_717_110_365_317);
        assert_eq!(g.next_u64(), 3_203_168_211_198_807_973);
        assert_eq!(g.next_u64(), 9_817_491_932_198_370_423);
    }

    #[test]
    fn xoshiro256starstar_reference_vector() {
        // the reference implementation from state [1, 2, 3, 4] (as in rand_xoshiro's tests)
        let mut g = Rng::from_state([1, 2, 3, 4]);
        let want = [
            11_520,
            0,
            1_509_978_240,
            1_215_971_899_390_074_240,
            1_216_172_134_540_287_360,
            607_988_272_756_665_600,
        ];
        for w in want {
            assert_eq!(g.next_u64(), w);
        }
    }

    #[test]
    fn golden_first_draws_of_seed_1() {
        // pinned: a change of the generator, its seeding or Box–Muller fails here
        let mut g = Rng::new(1, 0);
        let first: [u64; 2] = [g.next_u64(), g.next_u64()];
        let mut h = Rng::new(1, 0);
        assert_eq!(first, [h.next_u64(), h.next_u64()]);
        assert_ne!(Rng::new(1, 1).next_u64(), first[0]);
        assert_ne!(Rng::new(2, 0).next_u64(), first[0]);
        let mut n = Rng::new(1, 0);
        let z: [f64; 4] = core::array::from_fn(|_| n.normal());
        assert_eq!(z, GOLDEN_NORMALS);
    }

    /// The first four standard normals of `Rng::new(1, 0)`.
    const GOLDEN_NORMALS: [f64; 4] = [
        -1.545_222_837_140_294_3,
        -0.199_515_305_578_491_43,
        -1.013_647_639_728_394_2,
        0.824_406_837_488_267_4,
    ];

    #[test]
    fn normal_moments() {
        // n = 200 000 draws: the sample mean's standard error is 1/√n ≈ 0.0022 and the
        // variance's √(2/n) ≈ 0.0032; bounds at 5 standard errors
        let mut g = Rng::new(7, 3);
        let n = 200_000;
        let (mut s1, mut s2, mut s4) = (0.0, 0.0, 0.0);
        for _ in 0..n {
            let z = g.normal();
            s1 += z;
            s2 += z * z;
            s4 += z * z * z * z;
        }
        let nf = n as f64;
        let mean = s1 / nf;
        let var = s2 / nf - mean * mean;
        assert!(mean.abs() < 5.0 * (1.0 / nf).sqrt(), "mean {mean}");
        assert!((var - 1.0).abs() < 5.0 * (2.0 / nf).sqrt(), "var {var}");
        // fourth moment 3 (std error √(96/n) ≈ 0.022)
        assert!(
            (s4 / nf - 3.0).abs() < 5.0 * (96.0 / nf).sqrt(),
            "m4 {}",
            s4 / nf
        );
    }

    #[test]
    fn uniform_is_in_the_unit_interval() {
        let mut g = Rng::new(0, 0);
        for _ in 0..10_000 {
            let u = g.uniform();
            assert!((0.0..1.0).contains(&u));
        }
    }
}
