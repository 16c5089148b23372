//! Lanes packed in SIMD registers for the fitness-only loop ([`crate::fitness`]):
//! [`F64x8`] (AVX-512F, eight `f64`) and [`F64x4`] (AVX2 with FMA, four), besides plain
//! `f64` (one lane, any processor). Each implements [`Real`] with the IEEE 754 operation
//! the scalar code performs (`+ − × ÷`, `√`, one-rounding `fma`, the same comparisons),
//! so a law written over [`Real`] gives every lane the bits of the scalar law.
//!
//! Why explicit vectors: the compiler's own vectorisation of the lane arrays (`[f64; L]`)
//! is fragile — depending on the surroundings it vectorises the state step across the
//! state components instead of the lanes, with shuffles on the critical path. With these
//! types the lanes are the vector dimension by construction.
//!
//! # Safety
//! Values of [`F64x8`] and [`F64x4`] are only made inside functions compiled for (and
//! entered after runtime detection of) their instruction sets, so their methods' use of
//! the intrinsics is sound: the types are private to this crate, and their only
//! constructors (`splat`, `load`) are called from those functions alone.
#![allow(unsafe_code)]
// Lane loops index several arrays by the same lane: clearest as index loops.
#![allow(clippy::needless_range_loop)]

use ridelab_control::Real;

/// What the fitness-only loop needs of a packed vector beyond [`Real`].
pub(crate) trait Vector: Real + From<f64> {
    /// Lanes per vector.
    const W: usize;
    /// The first `W` values of `s`.
    fn load(s: &[f64]) -> Self;
    /// Write the lanes to the first `W` values of `s`.
    fn store(self, s: &mut [f64]);
    /// `flags` with `1` where `!(self ≤ bound)` (NaN included).
    fn flag_unless_at_most(self, bound: f64, flags: Self) -> Self;
    /// `flags` with `1` where `self` is not finite.
    fn flag_unless_finite(self, flags: Self) -> Self;
    /// Whether any lane is nonzero (NaN included): whether any flag is set.
    fn any_nonzero(self) -> bool;
    /// `f64::round`: the nearest integer, halves away from zero (NaN and ±∞ kept, the
    /// sign of a zero result kept) — the sensors' quantiser (docs/model.md §9).
    fn round(self) -> Self;
    /// `lo` where `self < lo`, else `hi` where `self > hi`, else `self` (ordered
    /// comparisons: a NaN `self` stays NaN, NaN bounds are ignored) — the command path's
    /// rate limit (docs/model.md §8).
    fn clamp_between(self, lo: Self, hi: Self) -> Self;
    /// `self` where `self > running` or `self` is NaN, else `running`: a running maximum
    /// that a NaN takes over and keeps (the comfort window's, `WindowState::push`).
    fn larger_or_nan(self, running: Self) -> Self;
}

/// The lanes of `F` vectors, lane by lane: row `l` holds lane `l` of every vector, in
/// the vectors' order (rows `V::W..16` stay zero). How a bank's packed sums become one
/// record per lane. Inlined, so that it is compiled for the instruction set of its caller.
#[inline(always)]
pub(crate) fn lanes_of<V: Vector, const F: usize>(vectors: [V; F]) -> [[f64; F]; 16] {
    let mut lanes = [[0.0; F]; 16];
    for (f, v) in vectors.into_iter().enumerate() {
        let mut tmp = [0.0; 16];
        v.store(&mut tmp);
        for l in 0..V::W {
            lanes[l][f] = tmp[l];
        }
    }
    lanes
}

impl Vector for f64 {
    const W: usize = 1;
    #[inline(always)]
    fn load(s: &[f64]) -> Self {
        s[0]
    }
    #[inline(always)]
    fn store(self, s: &mut [f64]) {
        s[0] = self;
    }
    #[inline(always)]
    fn flag_unless_at_most(self, bound: f64, flags: Self) -> Self {
        if self <= bound {
            flags
        } else {
            1.0
        }
    }
    #[inline(always)]
    fn flag_unless_finite(self, flags: Self) -> Self {
        if self.is_finite() {
            flags
        } else {
            1.0
        }
    }
    #[inline(always)]
    fn any_nonzero(self) -> bool {
        self != 0.0
    }
    #[inline(always)]
    fn round(self) -> Self {
        f64::round(self)
    }
    #[inline(always)]
    fn clamp_between(self, lo: Self, hi: Self) -> Self {
        if self < lo {
            lo
        } else if self > hi {
            hi
        } else {
            self
        }
    }
    #[inline(always)]
    fn larger_or_nan(self, running: Self) -> Self {
        if self > running || self.is_nan() {
            self
        } else {
            running
        }
    }
}

/// `L` lanes as a plain array, operated on lane by lane (a loop over the lanes per
/// operation, which the compiler vectorises): a formula written over [`Real`] applied to
/// whole lane arrays, each lane getting the scalar operations of `f64`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LaneArray<const L: usize>(pub [f64; L]);

macro_rules! lanewise {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const L: usize> core::ops::$tr for LaneArray<L> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                let mut r = [0.0; L];
                for l in 0..L {
                    r[l] = self.0[l] $op o.0[l];
                }
                Self(r)
            }
        }
    };
}

lanewise!(Add, add, +);
lanewise!(Sub, sub, -);
lanewise!(Mul, mul, *);
lanewise!(Div, div, /);

impl<const L: usize> core::ops::Neg for LaneArray<L> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(|x| -x)
    }
}

impl<const L: usize> LaneArray<L> {
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let mut r = [0.0; L];
        for l in 0..L {
            r[l] = f(self.0[l]);
        }
        Self(r)
    }
}

impl<const L: usize> Real for LaneArray<L> {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Self([x; L])
    }
    #[inline(always)]
    fn abs(self) -> Self {
        self.map(Real::abs)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(Real::sqrt)
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        let mut r = [0.0; L];
        for l in 0..L {
            r[l] = Real::mul_add(self.0[l], b.0[l], c.0[l]);
        }
        Self(r)
    }
    #[inline(always)]
    fn sign(self) -> Self {
        self.map(Real::sign)
    }
    #[inline(always)]
    fn clamp_unit(self) -> Self {
        self.map(Real::clamp_unit)
    }
    #[inline(always)]
    fn clamp_sym(self, limit: Self) -> Self {
        let mut r = [0.0; L];
        for l in 0..L {
            r[l] = self.0[l].clamp_sym(limit.0[l]);
        }
        Self(r)
    }
    #[inline(always)]
    fn count_negative(self, count: Self) -> Self {
        let mut r = [0.0; L];
        for l in 0..L {
            r[l] = self.0[l].count_negative(count.0[l]);
        }
        Self(r)
    }
    #[inline(always)]
    fn peak(self, running: Self) -> Self {
        let mut r = [0.0; L];
        for l in 0..L {
            r[l] = self.0[l].peak(running.0[l]);
        }
        Self(r)
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) use x86::{F64x4, F64x8};

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::{Real, Vector};
    use core::arch::x86_64::*;
    use core::ops::{Add, Div, Mul, Neg, Sub};

    /// Eight `f64` lanes in an AVX-512 register.
    #[derive(Clone, Copy, Debug)]
    pub(crate) struct F64x8(__m512d);

    /// Four `f64` lanes in an AVX register (arithmetic with AVX2 and FMA).
    #[derive(Clone, Copy, Debug)]
    pub(crate) struct F64x4(__m256d);

    /// `_mm256_blendv_pd(a, b, mask)` (`b` where the mask's sign bit is set, else `a`) as
    /// an instruction the optimiser cannot see through. Where the result goes back to
    /// where `a` was loaded from (a running flag or maximum kept in memory between
    /// samples), LLVM turns the plain intrinsic's select into a masked store
    /// (`vmaskmovpd`), which AMD's processors execute slowly and whose value a later load
    /// of the same address cannot take from the store buffer: a stall of tens of cycles
    /// on a chain that runs every sample. The same operation, so the same bits.
    ///
    /// # Safety
    /// The processor supports AVX (see the module docs).
    #[target_feature(enable = "avx")]
    #[inline]
    unsafe fn blendv_opaque(a: __m256d, b: __m256d, mask: __m256d) -> __m256d {
        let r: __m256d;
        // SAFETY: a register-only instruction of AVX, which the caller guarantees
        unsafe {
            core::arch::asm!(
                "vblendvpd {r}, {a}, {b}, {m}",
                r = lateout(ymm_reg) r,
                a = in(ymm_reg) a,
                b = in(ymm_reg) b,
                m = in(ymm_reg) mask,
                options(pure, nomem, nostack, preserves_flags),
            );
        }
        r
    }

    macro_rules! binary {
        ($t:ident, $tr:ident, $f:ident, $op:ident) => {
            impl $tr for $t {
                type Output = $t;
                #[inline(always)]
                fn $f(self, o: $t) -> $t {
                    // SAFETY: see the module docs (the instruction set is present)
                    $t(unsafe { $op(self.0, o.0) })
                }
            }
        };
    }

    binary!(F64x8, Add, add, _mm512_add_pd);
    binary!(F64x8, Sub, sub, _mm512_sub_pd);
    binary!(F64x8, Mul, mul, _mm512_mul_pd);
    binary!(F64x8, Div, div, _mm512_div_pd);
    binary!(F64x4, Add, add, _mm256_add_pd);
    binary!(F64x4, Sub, sub, _mm256_sub_pd);
    binary!(F64x4, Mul, mul, _mm256_mul_pd);
    binary!(F64x4, Div, div, _mm256_div_pd);

    impl Neg for F64x8 {
        type Output = F64x8;
        #[inline(always)]
        fn neg(self) -> F64x8 {
            // SAFETY: see the module docs. Flips the sign bit, as `-x` does for f64.
            unsafe {
                let sign = _mm512_set1_epi64(i64::MIN);
                F64x8(_mm512_castsi512_pd(_mm512_xor_si512(
                    _mm512_castpd_si512(self.0),
                    sign,
                )))
            }
        }
    }

    impl Neg for F64x4 {
        type Output = F64x4;
        #[inline(always)]
        fn neg(self) -> F64x4 {
            // SAFETY: see the module docs. Flips the sign bit, as `-x` does for f64.
            F64x4(unsafe { _mm256_xor_pd(self.0, _mm256_set1_pd(-0.0)) })
        }
    }

    impl From<f64> for F64x8 {
        #[inline(always)]
        fn from(x: f64) -> Self {
            Self::splat(x)
        }
    }

    impl From<f64> for F64x4 {
        #[inline(always)]
        fn from(x: f64) -> Self {
            Self::splat(x)
        }
    }

    impl Real for F64x8 {
        #[inline(always)]
        fn splat(x: f64) -> Self {
            // SAFETY: see the module docs
            F64x8(unsafe { _mm512_set1_pd(x) })
        }
        #[inline(always)]
        fn abs(self) -> Self {
            // SAFETY: see the module docs (clears the sign bit, as f64::abs)
            F64x8(unsafe { _mm512_abs_pd(self.0) })
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            // SAFETY: see the module docs (correctly rounded, as f64::sqrt)
            F64x8(unsafe { _mm512_sqrt_pd(self.0) })
        }
        #[inline(always)]
        fn mul_add(self, b: Self, c: Self) -> Self {
            // SAFETY: see the module docs (one rounding, as f64::mul_add)
            F64x8(unsafe { _mm512_fmadd_pd(self.0, b.0, c.0) })
        }
        #[inline(always)]
        fn sign(self) -> Self {
            // SAFETY: see the module docs. `x > 0` and `x < 0` are ordered comparisons,
            // false for NaN, as in `ridelab_control::sign`.
            unsafe {
                let zero = _mm512_setzero_pd();
                let pos = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(self.0, zero);
                let neg = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(self.0, zero);
                let r = _mm512_mask_blend_pd(pos, zero, _mm512_set1_pd(1.0));
                F64x8(_mm512_mask_blend_pd(neg, r, _mm512_set1_pd(-1.0)))
            }
        }
        #[inline(always)]
        fn clamp_unit(self) -> Self {
            // SAFETY: see the module docs. `x < −1` then `x > 1`, as f64::clamp.
            unsafe {
                let lo = _mm512_set1_pd(-1.0);
                let hi = _mm512_set1_pd(1.0);
                let below = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(self.0, lo);
                let above = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(self.0, hi);
                let r = _mm512_mask_blend_pd(below, self.0, lo);
                F64x8(_mm512_mask_blend_pd(above, r, hi))
            }
        }
        #[inline(always)]
        fn clamp_sym(self, limit: Self) -> Self {
            // SAFETY: see the module docs. `x < −l` then `x > l`, as `f64::clamp_sym`.
            unsafe {
                let hi = limit.0;
                let lo = _mm512_sub_pd(_mm512_setzero_pd(), hi);
                let below = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(self.0, lo);
                let above = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(self.0, hi);
                let r = _mm512_mask_blend_pd(below, self.0, lo);
                F64x8(_mm512_mask_blend_pd(above, r, hi))
            }
        }
        #[inline(always)]
        fn count_negative(self, count: Self) -> Self {
            // SAFETY: see the module docs (`x < 0` ordered: false for NaN; one masked
            // addition)
            unsafe {
                let neg = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(self.0, _mm512_setzero_pd());
                F64x8(_mm512_mask_add_pd(
                    count.0,
                    neg,
                    count.0,
                    _mm512_set1_pd(1.0),
                ))
            }
        }
        #[inline(always)]
        fn peak(self, running: Self) -> Self {
            // SAFETY: see the module docs. `maxpd(a, b)` is `a > b ? a : b`, as `peak`.
            F64x8(unsafe { _mm512_max_pd(running.0, self.0) })
        }
    }

    impl Vector for F64x8 {
        const W: usize = 8;
        #[inline(always)]
        fn load(s: &[f64]) -> Self {
            assert!(s.len() >= 8);
            // SAFETY: see the module docs; eight values are there (checked)
            F64x8(unsafe { _mm512_loadu_pd(s.as_ptr()) })
        }
        #[inline(always)]
        fn store(self, s: &mut [f64]) {
            assert!(s.len() >= 8);
            // SAFETY: see the module docs; eight values are there (checked)
            unsafe { _mm512_storeu_pd(s.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        fn flag_unless_at_most(self, bound: f64, flags: Self) -> Self {
            // SAFETY: see the module docs. `≤` ordered: false for NaN.
            unsafe {
                let ok = _mm512_cmp_pd_mask::<_CMP_LE_OQ>(self.0, _mm512_set1_pd(bound));
                F64x8(_mm512_mask_blend_pd(ok, _mm512_set1_pd(1.0), flags.0))
            }
        }
        #[inline(always)]
        fn flag_unless_finite(self, flags: Self) -> Self {
            // SAFETY: see the module docs. |x| < ∞ ordered: false for ±∞ and NaN.
            unsafe {
                let ok = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(
                    _mm512_abs_pd(self.0),
                    _mm512_set1_pd(f64::INFINITY),
                );
                F64x8(_mm512_mask_blend_pd(ok, _mm512_set1_pd(1.0), flags.0))
            }
        }
        #[inline(always)]
        fn any_nonzero(self) -> bool {
            // SAFETY: see the module docs. `≠ 0` unordered: true for NaN.
            unsafe { _mm512_cmp_pd_mask::<_CMP_NEQ_UQ>(self.0, _mm512_setzero_pd()) != 0 }
        }
        #[inline(always)]
        fn round(self) -> Self {
            // SAFETY: see the module docs. `t = trunc(x)` (keeps NaN, ±∞ and the sign
            // of a zero), `x − t` is exact, and `t ± 1` (|t| < 2⁵² there) too: `t`, or
            // `t` moved one away from zero where `|x − t| ≥ ½` (false for NaN).
            unsafe {
                let t = _mm512_roundscale_pd::<{ _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC }>(self.0);
                let d = _mm512_abs_pd(_mm512_sub_pd(self.0, t));
                let up = _mm512_cmp_pd_mask::<_CMP_GE_OQ>(d, _mm512_set1_pd(0.5));
                let neg = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(self.0, _mm512_setzero_pd());
                let one = _mm512_mask_blend_pd(neg, _mm512_set1_pd(1.0), _mm512_set1_pd(-1.0));
                F64x8(_mm512_mask_blend_pd(up, t, _mm512_add_pd(t, one)))
            }
        }
        #[inline(always)]
        fn clamp_between(self, lo: Self, hi: Self) -> Self {
            // SAFETY: see the module docs. `x < lo` first, then `x > hi` (ordered).
            unsafe {
                let below = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(self.0, lo.0);
                let above = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(self.0, hi.0);
                let r = _mm512_mask_blend_pd(above, self.0, hi.0);
                F64x8(_mm512_mask_blend_pd(below, r, lo.0))
            }
        }
        #[inline(always)]
        fn larger_or_nan(self, running: Self) -> Self {
            // SAFETY: see the module docs. `x > r` ordered, or `x` unordered with itself.
            unsafe {
                let take = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(self.0, running.0)
                    | _mm512_cmp_pd_mask::<_CMP_UNORD_Q>(self.0, self.0);
                F64x8(_mm512_mask_blend_pd(take, running.0, self.0))
            }
        }
    }

    impl Real for F64x4 {
        #[inline(always)]
        fn splat(x: f64) -> Self {
            // SAFETY: see the module docs
            F64x4(unsafe { _mm256_set1_pd(x) })
        }
        #[inline(always)]
        fn abs(self) -> Self {
            // SAFETY: see the module docs (clears the sign bit, as f64::abs)
            F64x4(unsafe { _mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0) })
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            // SAFETY: see the module docs (correctly rounded, as f64::sqrt)
            F64x4(unsafe { _mm256_sqrt_pd(self.0) })
        }
        #[inline(always)]
        fn mul_add(self, b: Self, c: Self) -> Self {
            // SAFETY: see the module docs (one rounding, as f64::mul_add)
            F64x4(unsafe { _mm256_fmadd_pd(self.0, b.0, c.0) })
        }
        #[inline(always)]
        fn sign(self) -> Self {
            // SAFETY: see the module docs (ordered comparisons, false for NaN)
            unsafe {
                let zero = _mm256_setzero_pd();
                let pos = _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, zero);
                let neg = _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, zero);
                let r = _mm256_blendv_pd(zero, _mm256_set1_pd(1.0), pos);
                F64x4(_mm256_blendv_pd(r, _mm256_set1_pd(-1.0), neg))
            }
        }
        #[inline(always)]
        fn clamp_unit(self) -> Self {
            // SAFETY: see the module docs. `x < −1` then `x > 1`, as f64::clamp.
            unsafe {
                let lo = _mm256_set1_pd(-1.0);
                let hi = _mm256_set1_pd(1.0);
                let below = _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, lo);
                let above = _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, hi);
                let r = _mm256_blendv_pd(self.0, lo, below);
                F64x4(_mm256_blendv_pd(r, hi, above))
            }
        }
        #[inline(always)]
        fn clamp_sym(self, limit: Self) -> Self {
            // SAFETY: see the module docs. `x < −l` then `x > l`, as `f64::clamp_sym`.
            unsafe {
                let hi = limit.0;
                let lo = _mm256_sub_pd(_mm256_setzero_pd(), hi);
                let below = _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, lo);
                let above = _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, hi);
                let r = _mm256_blendv_pd(self.0, lo, below);
                F64x4(_mm256_blendv_pd(r, hi, above))
            }
        }
        #[inline(always)]
        fn count_negative(self, count: Self) -> Self {
            // SAFETY: see the module docs (`x < 0` ordered: false for NaN)
            unsafe {
                let neg = _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, _mm256_setzero_pd());
                F64x4(_mm256_add_pd(
                    count.0,
                    _mm256_and_pd(neg, _mm256_set1_pd(1.0)),
                ))
            }
        }
        #[inline(always)]
        fn peak(self, running: Self) -> Self {
            // SAFETY: see the module docs. `maxpd(a, b)` is `a > b ? a : b`, as `peak`.
            F64x4(unsafe { _mm256_max_pd(running.0, self.0) })
        }
    }

    impl Vector for F64x4 {
        const W: usize = 4;
        #[inline(always)]
        fn load(s: &[f64]) -> Self {
            assert!(s.len() >= 4);
            // SAFETY: see the module docs; four values are there (checked)
            F64x4(unsafe { _mm256_loadu_pd(s.as_ptr()) })
        }
        #[inline(always)]
        fn store(self, s: &mut [f64]) {
            assert!(s.len() >= 4);
            // SAFETY: see the module docs; four values are there (checked)
            unsafe { _mm256_storeu_pd(s.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        fn flag_unless_at_most(self, bound: f64, flags: Self) -> Self {
            // SAFETY: see the module docs. `≤` ordered: false for NaN.
            unsafe {
                let ok = _mm256_cmp_pd::<_CMP_LE_OQ>(self.0, _mm256_set1_pd(bound));
                F64x4(blendv_opaque(_mm256_set1_pd(1.0), flags.0, ok))
            }
        }
        #[inline(always)]
        fn flag_unless_finite(self, flags: Self) -> Self {
            // SAFETY: see the module docs. |x| < ∞ ordered: false for ±∞ and NaN.
            unsafe {
                let ok = _mm256_cmp_pd::<_CMP_LT_OQ>(self.abs().0, _mm256_set1_pd(f64::INFINITY));
                F64x4(blendv_opaque(_mm256_set1_pd(1.0), flags.0, ok))
            }
        }
        #[inline(always)]
        fn any_nonzero(self) -> bool {
            // SAFETY: see the module docs. `≠ 0` unordered: true for NaN.
            unsafe {
                _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_NEQ_UQ>(self.0, _mm256_setzero_pd())) != 0
            }
        }
        #[inline(always)]
        fn round(self) -> Self {
            // SAFETY: see the module docs; the method of `F64x8::round`.
            unsafe {
                let t = _mm256_round_pd::<{ _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC }>(self.0);
                let d = F64x4(_mm256_sub_pd(self.0, t)).abs().0;
                let up = _mm256_cmp_pd::<_CMP_GE_OQ>(d, _mm256_set1_pd(0.5));
                let neg = _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, _mm256_setzero_pd());
                let one = _mm256_blendv_pd(_mm256_set1_pd(1.0), _mm256_set1_pd(-1.0), neg);
                F64x4(_mm256_blendv_pd(t, _mm256_add_pd(t, one), up))
            }
        }
        #[inline(always)]
        fn clamp_between(self, lo: Self, hi: Self) -> Self {
            // SAFETY: see the module docs. `x < lo` first, then `x > hi` (ordered).
            unsafe {
                let below = _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, lo.0);
                let above = _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, hi.0);
                let r = _mm256_blendv_pd(self.0, hi.0, above);
                F64x4(_mm256_blendv_pd(r, lo.0, below))
            }
        }
        #[inline(always)]
        fn larger_or_nan(self, running: Self) -> Self {
            // SAFETY: see the module docs. `x > r` ordered, or `x` unordered with itself.
            unsafe {
                let take = _mm256_or_pd(
                    _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, running.0),
                    _mm256_cmp_pd::<_CMP_UNORD_Q>(self.0, self.0),
                );
                F64x4(blendv_opaque(running.0, self.0, take))
            }
        }
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;

    /// Halves, their neighbours, zeros of both signs, large values (where every double
    /// is an integer, and just below: 2⁵¹ + ½), ±∞, NaN, and a spread of others.
    fn values() -> Vec<f64> {
        let mut v = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.5,
            -1.5,
            2.5,
            -2.5,
            0.49999999999999994,
            -0.49999999999999994,
            0.5000000000000001,
            1.0 - f64::EPSILON / 2.0,
            4503599627370495.5,
            -4503599627370495.5,
            2251799813685247.5,
            4503599627370497.0,
            9007199254740993.0,
            1e300,
            -1e300,
            f64::MIN_POSITIVE,
            -5e-324,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        // a deterministic spread over many scales
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
        for _ in 0..4000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let m = (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            let e = ((x & 63) as i32) - 20;
            v.push(m * 2f64.powi(e));
        }
        while !v.len().is_multiple_of(8) {
            v.push(0.25);
        }
        v
    }

    #[target_feature(enable = "avx512f")]
    fn avx512(x: &[f64], lo: &[f64], hi: &[f64]) -> ([f64; 8], [f64; 8], [f64; 8]) {
        let (mut r, mut c, mut m) = ([0.0; 8], [0.0; 8], [0.0; 8]);
        let v = F64x8::load(x);
        v.round().store(&mut r);
        v.clamp_between(F64x8::load(lo), F64x8::load(hi))
            .store(&mut c);
        v.larger_or_nan(F64x8::load(lo)).store(&mut m);
        (r, c, m)
    }

    #[target_feature(enable = "avx2,fma")]
    fn avx2(x: &[f64], lo: &[f64], hi: &[f64]) -> ([f64; 4], [f64; 4], [f64; 4]) {
        let (mut r, mut c, mut m) = ([0.0; 4], [0.0; 4], [0.0; 4]);
        let v = F64x4::load(x);
        v.round().store(&mut r);
        v.clamp_between(F64x4::load(lo), F64x4::load(hi))
            .store(&mut c);
        v.larger_or_nan(F64x4::load(lo)).store(&mut m);
        (r, c, m)
    }

    #[test]
    fn vector_round_clamp_and_maximum_are_the_scalar_ones_bit_for_bit() {
        let x = values();
        // bounds around the values, some NaN and infinite, as a rate limit's are
        let lo: Vec<f64> = (0..x.len())
            .map(|i| match i % 5 {
                0 => f64::NEG_INFINITY,
                1 => f64::NAN,
                _ => x[(i * 7) % x.len()] - 0.5,
            })
            .collect();
        let hi: Vec<f64> = (0..x.len())
            .map(|i| match i % 7 {
                0 => f64::INFINITY,
                1 => f64::NAN,
                _ => lo[i] + 1.0,
            })
            .collect();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let want_round: Vec<f64> = x.iter().map(|v| Vector::round(*v)).collect();
        let want_clamp: Vec<f64> = (0..x.len())
            .map(|i| x[i].clamp_between(lo[i], hi[i]))
            .collect();
        let want_max: Vec<f64> = (0..x.len()).map(|i| x[i].larger_or_nan(lo[i])).collect();
        // the scalar forms are f64::round and the path's if-chain
        assert_eq!(Vector::round(-0.3f64).to_bits(), (-0.0f64).to_bits());
        assert_eq!(Vector::round(2.5f64), 3.0);
        let mut checked = 0usize;
        for i in (0..x.len()).step_by(8) {
            let s = i..i + 8;
            if std::is_x86_feature_detected!("avx512f") {
                // SAFETY: the processor supports AVX-512F, checked just above.
                let (r, c, m) = unsafe { avx512(&x[s.clone()], &lo[s.clone()], &hi[s.clone()]) };
                assert_eq!(bits(&r), bits(&want_round[s.clone()]), "round at {i}");
                assert_eq!(bits(&c), bits(&want_clamp[s.clone()]), "clamp at {i}");
                assert_eq!(bits(&m), bits(&want_max[s.clone()]), "maximum at {i}");
                checked += 1;
            }
            if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
                for h in [i, i + 4] {
                    let s = h..h + 4;
                    // SAFETY: the processor supports AVX2 and FMA, checked just above.
                    let (r, c, m) = unsafe { avx2(&x[s.clone()], &lo[s.clone()], &hi[s.clone()]) };
                    assert_eq!(bits(&r), bits(&want_round[s.clone()]), "round at {h}");
                    assert_eq!(bits(&c), bits(&want_clamp[s.clone()]), "clamp at {h}");
                    assert_eq!(bits(&m), bits(&want_max[s.clone()]), "maximum at {h}");
                }
                checked += 1;
            }
        }
        // (a processor without either checks the scalar forms above only)
        let _ = checked;
    }
}
