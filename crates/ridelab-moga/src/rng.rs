//! Random draws used by the operators, on one [`Rng`] (ChaCha8) owned by the driver thread.
//!
//! Everything between the `u64` seed and the numbers the algorithms see is written here,
//! so that a dependency upgrade cannot change a run's results or break the resumption of
//! a checkpoint unnoticed:
//!
//! * **seed → key**: the 256-bit ChaCha key is eight words of PCG32 (O'Neill 2014; the
//!   XSH-RR output, multiplier 6364136223846793005, increment 11634580027462260723, state
//!   advanced before each output) started from the `u64` seed, each word little-endian —
//!   the same expansion as `rand_core`'s `SeedableRng::seed_from_u64`, written out;
//! * **key → words**: ChaCha with 8 rounds (Bernstein 2008), stream 0, as implemented by
//!   `rand_chacha`; a `u64` is two consecutive 32-bit words, the first the low half;
//! * **words → numbers**: `uniform(rng)` = `(next_u64 >> 11) · 2⁻⁵³`, uniform on `[0, 1)`
//!   with 53 random bits; `below(rng, n)` = Lemire's multiply-and-reject method (unbiased)
//!   on `next_u64`; `shuffle` = Fisher–Yates from the last element down;
//! * **state**: a checkpoint stores the generator as [`RngState`] — algorithm name, key,
//!   stream and position in 32-bit words — not as any crate's serde layout.
//!
//! The first draws for seed 1 are pinned in this module's tests (`golden_draws_seed_1`).

use rand_chacha::ChaCha8Rng;
use rand_core::{Rng as _, SeedableRng};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// The generator of every run: ChaCha with 8 rounds, keyed from a `u64` seed (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Rng(ChaCha8Rng);

impl Rng {
    /// The generator for `seed`: key from PCG32 (module docs), stream 0, position 0.
    pub fn seed_from_u64(seed: u64) -> Self {
        const MUL: u64 = 6364136223846793005;
        const INC: u64 = 11634580027462260723;
        let mut state = seed;
        let mut key = [0u8; 32];
        for chunk in key.chunks_exact_mut(4) {
            state = state.wrapping_mul(MUL).wrapping_add(INC);
            let xorshifted = (((state >> 18) ^ state) >> 27) as u32;
            let rot = (state >> 59) as u32;
            chunk.copy_from_slice(&xorshifted.rotate_right(rot).to_le_bytes());
        }
        Rng(ChaCha8Rng::from_seed(key))
    }

    /// The next 64 random bits (two 32-bit words of the stream, the first the low half).
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }

    /// The generator's complete state.
    pub fn state(&self) -> RngState {
        RngState {
            algorithm: RngState::ALGORITHM.to_string(),
            key: self.0.get_seed(),
            stream: self.0.get_stream(),
            word_pos: self.0.get_word_pos(),
        }
    }

    /// The generator at `state` (the next draw is the one that followed when it was taken).
    pub fn from_state(state: &RngState) -> Result<Self, String> {
        if state.algorithm != RngState::ALGORITHM {
            return Err(format!(
                "generator {:?} (this version has {:?})",
                state.algorithm,
                RngState::ALGORITHM
            ));
        }
        let mut r = ChaCha8Rng::from_seed(state.key);
        r.set_stream(state.stream);
        r.set_word_pos(state.word_pos);
        Ok(Rng(r))
    }
}

/// The state of an [`Rng`] as checkpoints store it: `{"algorithm": "ChaCha8", "key": "<64
/// hex digits>", "stream": <u64>, "word_pos": <u128>}` — the ChaCha key, the stream (nonce)
/// and the offset from the start of the stream in 32-bit words.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RngState {
    /// `"ChaCha8"`.
    pub algorithm: String,
    /// The 256-bit key.
    pub key: [u8; 32],
    /// The stream number.
    pub stream: u64,
    /// Offset from the start of the stream, in 32-bit words.
    pub word_pos: u128,
}

impl RngState {
    /// The algorithm name written in checkpoints.
    pub const ALGORITHM: &'static str = "ChaCha8";
}

/// What is written: the key as hex, every other field as itself.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawState {
    algorithm: String,
    key: String,
    stream: u64,
    word_pos: u128,
}

impl Serialize for Rng {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let st = self.state();
        RawState {
            algorithm: st.algorithm,
            key: st.key.iter().map(|b| format!("{b:02x}")).collect(),
            stream: st.stream,
            word_pos: st.word_pos,
        }
        .serialize(s)
    }
}

impl<'de> Deserialize<'de> for Rng {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let raw = RawState::deserialize(d)?;
        let bad_key = || {
            D::Error::custom(format!(
                "generator key: expected 64 hex digits, found {:?}",
                raw.key
            ))
        };
        if raw.key.len() != 64 || !raw.key.is_ascii() {
            return Err(bad_key());
        }
        let mut key = [0u8; 32];
        for (i, b) in key.iter_mut().enumerate() {
            *b = u8::from_str_radix(&raw.key[2 * i..2 * i + 2], 16).map_err(|_| bad_key())?;
        }
        Rng::from_state(&RngState {
            algorithm: raw.algorithm.clone(),
            key,
            stream: raw.stream,
            word_pos: raw.word_pos,
        })
        .map_err(D::Error::custom)
    }
}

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

    #[test]
    fn seed_expansion_is_rand_cores() {
        for seed in [0, 1, 42, u64::MAX] {
            assert_eq!(Rng::seed_from_u64(seed).0, ChaCha8Rng::seed_from_u64(seed));
        }
    }

    #[test]
    fn state_round_trips_at_odd_and_even_positions() {
        let mut a = Rng::seed_from_u64(3);
        for n in 0..40 {
            let json = serde_json::to_string(&a).unwrap();
            let mut b: Rng = serde_json::from_str(&json).unwrap();
            assert_eq!(a.state(), b.state(), "after {n} draws");
            assert_eq!(a.next_u64(), b.next_u64(), "after {n} draws");
            if n % 3 == 0 {
                a.0.next_u32(); // an odd word position
            }
        }
        // a large position survives the JSON number
        let mut s = a.state();
        s.word_pos = (1u128 << 67) + 5;
        let c = Rng::from_state(&s).unwrap();
        let back: Rng = serde_json::from_str(&serde_json::to_string(&c).unwrap()).unwrap();
        assert_eq!(back.state().word_pos, (1u128 << 67) + 5);
    }

    #[test]
    fn state_layout_is_explicit() {
        let json = serde_json::to_string(&Rng::seed_from_u64(1)).unwrap();
        assert_eq!(
            json,
            r#"{"algorithm":"ChaCha8","key":"ead81d725d26104e899c3bf842ce782ebad303da9997d2c2120256ac7366fb1b","stream":0,"word_pos":0}"#
        );
        for bad in [
            r#"{"algorithm":"ChaCha20","key":"ead81d725d26104e899c3bf842ce782ebad303da9997d2c2120256ac7366fb1b","stream":0,"word_pos":0}"#,
            r#"{"algorithm":"ChaCha8","key":"ead8","stream":0,"word_pos":0}"#,
            r#"{"seed":[1,2],"stream":0,"word_pos":0}"#,
        ] {
            assert!(serde_json::from_str::<Rng>(bad).is_err(), "{bad}");
        }
    }

    /// Golden values: the first draws of the engine's generator for seed 1 — the raw
    /// `next_u64` words, then `uniform` and `below` as the operators use them. These are
    /// exact: any change (a `rand_chacha` or `rand_core` upgrade that changes the stream,
    /// a change of the seed expansion or of the mappings above) fails here.
    ///
    /// To change them deliberately, run
    /// `cargo test -p ridelab-moga golden_draws_seed_1 -- --nocapture`, which prints the
    /// values now produced, paste them here and say in the commit that results changed.
    #[test]
    fn golden_draws_seed_1() {
        let mut rng = Rng::seed_from_u64(1);
        let words: Vec<u64> = (0..4).map(|_| rng.next_u64()).collect();
        let u: Vec<f64> = (0..4).map(|_| uniform(&mut rng)).collect();
        let b: Vec<usize> = (0..4).map(|_| below(&mut rng, 10)).collect();
        println!("words {words:#018x?}\nuniform {u:?}\nbelow(10) {b:?}");
        assert_eq!(words, GOLDEN_WORDS);
        assert_eq!(u, GOLDEN_UNIFORM);
        assert_eq!(b, GOLDEN_BELOW);
    }

    // Produced by this test with rand_chacha 0.10.0 / rand_core 0.10.1, and identical with
    // rand_chacha 0.3.1 / rand_core 0.6.4 (checked before the upgrade).
    const GOLDEN_WORDS: [u64; 4] = [
        0x67094cea8ca40db1,
        0x149406d8fc0e8e6b,
        0x98b82b0336070665,
        0x3825a7dc63080d42,
    ];
    const GOLDEN_UNIFORM: [f64; 4] = [
        0.28369059130373764,
        0.7106102236811087,
        0.46108817320691575,
        0.15265269640601276,
    ];
    const GOLDEN_BELOW: [usize; 4] = [8, 7, 4, 5];
}
