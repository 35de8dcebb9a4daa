//! [`Lanes`] on one 512-bit AVX-512 register: 16 points, two batches (lanes 0..8 are
//! batch 0, lanes 8..16 batch 1).
//!
//! Only AVX-512F is used. Where DQ has a float-domain form of an operation (`vandps`,
//! `vxorps`, `vpmovm2d`) the F form is the same single instruction in the integer domain,
//! and LLVM may substitute the DQ form where the calling function enables DQ.
//! Exact operations give the bits `wide::f32x8` gives; the estimates are the 14-bit
//! `vrcp14ps`/`vrsqrt14ps`, so results after the Newton steps may differ from the
//! 256-bit backends in the last bit.
//!
//! Masks are all-ones/all-zero float lanes, as [`Lanes`] requires, not `k` registers: a
//! comparison is `vcmpps` into a `k` register expanded with a zero-masked move, and `select`
//! is one bitwise `vpternlogd`.
//!
//! # Safety
//!
//! The intrinsics below are sound only on a CPU with AVX-512F. `Avx512` can be named only
//! inside `kernel::backend` (this module is private to it), where the only code that runs
//! anything on it is `SupportedBackend::run`: a `#[target_feature(enable =
//! "avx512f,avx2,fma")]` entry point reached only through a token that `Backend::check`
//! makes after `is_x86_feature_detected!` confirmed the features (and this module's tests,
//! which check the same first). Every method is inlined into such a function in optimized
//! builds; the `unsafe` blocks below all rely on this invariant ("module invariant").

use crate::kernel::backend::avx2;
use crate::kernel::lanes::Lanes;
use core::arch::x86_64::*;
use core::ops::{Add, BitAnd, Mul, Neg, Sub};
use wide::f32x8;

/// Sixteen f32 lanes in one `zmm` register.
#[derive(Clone, Copy)]
pub(super) struct Avx512(__m512);

/// The register's bits, for the integer-domain forms of bitwise operations.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn bits(a: Avx512) -> __m512i {
    // SAFETY: AVX-512F is available (module invariant).
    unsafe { _mm512_castps_si512(a.0) }
}

/// A register from its bits.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn from_bits(a: __m512i) -> Avx512 {
    // SAFETY: AVX-512F is available (module invariant).
    Avx512(unsafe { _mm512_castsi512_ps(a) })
}

macro_rules! binary_ops {
    ($($tr:ident $m:ident $intrinsic:ident),*) => {$(
        impl $tr for Avx512 {
            type Output = Avx512;
            #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
            fn $m(self, o: Avx512) -> Avx512 {
                // SAFETY: AVX-512F is available (module invariant).
                Avx512(unsafe { $intrinsic(self.0, o.0) })
            }
        }
    )*};
}
binary_ops!(Add add _mm512_add_ps, Sub sub _mm512_sub_ps, Mul mul _mm512_mul_ps);

impl BitAnd for Avx512 {
    type Output = Avx512;
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn bitand(self, o: Avx512) -> Avx512 {
        // SAFETY: AVX-512F is available (module invariant).
        from_bits(unsafe { _mm512_and_si512(bits(self), bits(o)) })
    }
}

impl Neg for Avx512 {
    type Output = Avx512;
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn neg(self) -> Avx512 {
        // Flipping the sign bit, as `wide` does: `0.0 - x` would turn -0.0 into +0.0.
        // SAFETY: AVX-512F is available (module invariant).
        from_bits(unsafe { _mm512_xor_si512(bits(self), _mm512_set1_epi32(i32::MIN)) })
    }
}

/// The methods that are one intrinsic applied to `self` and the arguments, in that order.
macro_rules! direct_methods {
    ($($m:ident($($a:ident),*) $intrinsic:ident),* $(,)?) => {$(
        #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
        fn $m(self $(, $a: Self)*) -> Self {
            // SAFETY: AVX-512F is available (module invariant).
            Avx512(unsafe { $intrinsic(self.0 $(, $a.0)*) })
        }
    )*};
}

/// Comparisons with the ordered, quiet predicates `wide` uses: false wherever a NaN is
/// involved. The `k` mask is widened to all-ones lanes by a zero-masked move of all-ones,
/// one instruction (`vpternlogd` with a zeroing mask).
macro_rules! compare_methods {
    ($($m:ident $predicate:ident),* $(,)?) => {$(
        #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
        fn $m(self, o: Self) -> Self {
            // SAFETY: AVX-512F is available (module invariant).
            Avx512(unsafe {
                let k = _mm512_cmp_ps_mask::<$predicate>(self.0, o.0);
                _mm512_castsi512_ps(_mm512_maskz_mov_epi32(k, _mm512_set1_epi32(-1)))
            })
        }
    )*};
}

impl Lanes for Avx512 {
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn splat(x: f32) -> Self {
        // SAFETY: AVX-512F is available (module invariant).
        Avx512(unsafe { _mm512_set1_ps(x) })
    }
    direct_methods!(
        mul_add(a, b) _mm512_fmadd_ps,
        // -(self·a) + b with one rounding: `wide`'s `mul_neg_add`.
        mul_neg_add(a, b) _mm512_fnmadd_ps,
        // vmaxps/vminps return the second operand when either is NaN (and for ±0), as the
        // SSE and AVX forms do, so `x.fast_max(0)` maps NaN to 0 exactly as `wide` does.
        fast_max(o) _mm512_max_ps,
        fast_min(o) _mm512_min_ps,
        sqrt() _mm512_sqrt_ps,
        recip_estimate() _mm512_rcp14_ps,
        rsqrt_estimate() _mm512_rsqrt14_ps,
    );
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn saturate(self) -> Self {
        // One `vfixupimmps` in place of `vmaxps` + `vminps`, with the same result for
        // every input: it classifies each lane and replaces it by the token its class's
        // nibble of the table names (class: 0 QNaN, 1 SNaN, 2 zero, 3 +1, 4 -inf, 5 +inf,
        // 6 negative, 7 positive; token: 1 the lane itself, 14 +f32::MAX, 15 -f32::MAX).
        // Without DAZ a subnormal classes as negative or positive, so it stays, as do
        // signed zeros; the immediate 0 reports no exceptions.
        const TABLE: i32 = 0x11EF_11FF;
        // SAFETY: AVX-512F is available (module invariant).
        Avx512(unsafe { _mm512_fixupimm_ps::<0>(self.0, self.0, _mm512_set1_epi32(TABLE)) })
    }
    compare_methods!(
        simd_ge _CMP_GE_OQ,
        simd_gt _CMP_GT_OQ,
        simd_le _CMP_LE_OQ,
        simd_lt _CMP_LT_OQ,
        simd_eq _CMP_EQ_OQ,
    );
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn select(self, t: Self, f: Self) -> Self {
        // Truth table 0xCA is `mask ? t : f` per bit. Unlike `blendvps`, which reads only
        // the sign bit, this needs a true all-ones/all-zero mask, which is all the kernel
        // passes (comparisons and ANDs of them).
        // SAFETY: AVX-512F is available (module invariant).
        from_bits(unsafe { _mm512_ternarylogic_epi32::<0xCA>(bits(self), bits(t), bits(f)) })
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn all(self) -> bool {
        // The sign bits, as `wide`'s `all` reads them (`vpcmpd` against zero: F, not DQ's
        // `vpmovd2m`).
        // SAFETY: AVX-512F is available (module invariant).
        unsafe { _mm512_cmplt_epi32_mask(bits(self), _mm512_setzero_si512()) == 0xFFFF }
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn exponent_mantissa(self) -> (Self, Self) {
        // The same bit tricks as the `f32x8` impl, so the results match it for every input.
        // SAFETY: AVX-512F is available (module invariant).
        unsafe {
            let bits = _mm512_castps_si512(self.0);
            let exponent = _mm512_or_si512(
                _mm512_srli_epi32::<23>(bits),
                _mm512_set1_epi32(0x4B00_0000),
            );
            let exponent =
                _mm512_sub_ps(_mm512_castsi512_ps(exponent), _mm512_set1_ps(8_388_608.0));
            let mantissa = _mm512_or_si512(
                _mm512_and_si512(bits, _mm512_set1_epi32(0x007F_FFFF)),
                _mm512_set1_epi32(0x3F80_0000),
            );
            (Avx512(exponent), Avx512(_mm512_castsi512_ps(mantissa)))
        }
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn two_to_the(shifted: Self) -> Self {
        // SAFETY: AVX-512F is available (module invariant).
        from_bits(unsafe {
            _mm512_slli_epi32::<23>(_mm512_add_epi32(bits(shifted), _mm512_set1_epi32(127)))
        })
    }
    const BATCHES: usize = 2;
    const RSQRT_ESTIMATE_BITS: u32 = 14;
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn from_batches(get: impl Fn(usize) -> f32x8) -> Self {
        let (low, high) = (get(0).to_array(), get(1).to_array());
        // SAFETY: AVX-512F is available (module invariant); `low` and `high` are 8 readable
        // f32s each.
        unsafe {
            join(
                _mm256_loadu_ps(low.as_ptr()),
                _mm256_loadu_ps(high.as_ptr()),
            )
        }
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn batch(self, k: usize) -> f32x8 {
        debug_assert!(k < 2);
        let (low, high) = split(self);
        let mut lanes = [0.0f32; 8];
        // SAFETY: AVX-512F is available (module invariant); `lanes` is 8 writable f32s.
        unsafe { _mm256_storeu_ps(lanes.as_mut_ptr(), if k == 0 { low } else { high }) };
        f32x8::from(lanes)
    }
    // The layout moves work per batch, on the AVX2 backend's 256-bit code (valid here:
    // AVX-512F implies AVX2 and FMA, and the entry point enables them), and join or split
    // the halves: batch 1's rows start 8 rows after batch 0's.
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    unsafe fn load4(ptr: *const u8, stride: usize) -> [Self; 4] {
        // SAFETY: the caller's guarantee covers rows 0 .. 16, the halves' rows 0 .. 8.
        let (low, high) = unsafe {
            (
                avx2::load4(ptr, stride),
                avx2::load4(ptr.add(8 * stride), stride),
            )
        };
        [
            join(low[0], high[0]),
            join(low[1], high[1]),
            join(low[2], high[2]),
            join(low[3], high[3]),
        ]
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    unsafe fn load_vertices(ptr: *const u8) -> [Self; 6] {
        // SAFETY: the caller's guarantee covers vertices 0 .. 16, the halves' 0 .. 8.
        let (low, high) = unsafe {
            (
                avx2::load_vertices(ptr),
                avx2::load_vertices(ptr.add(24 * 8)),
            )
        };
        [
            join(low[0], high[0]),
            join(low[1], high[1]),
            join(low[2], high[2]),
            join(low[3], high[3]),
            join(low[4], high[4]),
            join(low[5], high[5]),
        ]
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    unsafe fn load_planar(ptr: *const f32) -> Self {
        // SAFETY: AVX-512F is available (module invariant); the caller's guarantee: 16
        // readable floats at `ptr`, loaded unaligned.
        Avx512(unsafe { _mm512_loadu_ps(ptr) })
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    unsafe fn store4([r, g, b, a]: [Self; 4], ptr: *mut u8, stride: usize) {
        let (r, g, b, a) = (split(r), split(g), split(b), split(a));
        // SAFETY: the caller's guarantee covers rows 0 .. 16, the halves' rows 0 .. 8.
        unsafe {
            avx2::store4([r.0, g.0, b.0, a.0], ptr, stride);
            avx2::store4([r.1, g.1, b.1, a.1], ptr.add(8 * stride), stride);
        }
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    unsafe fn store_planar(self, ptr: *mut f32) {
        // SAFETY: AVX-512F is available (module invariant); the caller's guarantee: 16
        // writable floats at `ptr`, stored unaligned.
        unsafe { _mm512_storeu_ps(ptr, self.0) }
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    unsafe fn store_rgba8([r, g, b, a]: [Self; 4], ptr: *mut u8, stride: usize) {
        let (r, g, b, a) = (split(r), split(g), split(b), split(a));
        // SAFETY: the caller's guarantee covers rows 0 .. 16, the halves' rows 0 .. 8.
        unsafe {
            avx2::store_rgba8([r.0, g.0, b.0, a.0], ptr, stride);
            avx2::store_rgba8([r.1, g.1, b.1, a.1], ptr.add(8 * stride), stride);
        }
    }
}

/// One register from two halves, `low` in lanes 0..8.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn join(low: __m256, high: __m256) -> Avx512 {
    // SAFETY: AVX-512F is available (module invariant). The 64-bit-lane insert is F (the
    // 32-bit-lane one is DQ) and moves the same 256 bits.
    Avx512(unsafe {
        _mm512_castpd_ps(_mm512_insertf64x4::<1>(
            _mm512_castpd256_pd512(_mm256_castps_pd(low)),
            _mm256_castps_pd(high),
        ))
    })
}

/// The two halves of a register, lanes 0..8 first.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn split(v: Avx512) -> (__m256, __m256) {
    // SAFETY: AVX-512F is available (module invariant).
    unsafe {
        (
            _mm512_castps512_ps256(v.0),
            _mm256_castpd_ps(_mm512_extractf64x4_pd::<1>(_mm512_castps_pd(v.0))),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::Avx512;
    use crate::kernel::backend::testing;

    /// The checks, compiled once for AVX-512F alone and once with the DQ/BW/VL forms LLVM
    /// may substitute.
    #[test]
    fn avx512_matches_wide() {
        if !is_x86_feature_detected!("avx512f") {
            eprintln!("skipped: the CPU lacks AVX-512F");
            return;
        }
        #[target_feature(enable = "avx512f")]
        fn run_f() {
            testing::check_exact_ops::<Avx512>();
            testing::check_estimates::<Avx512>(1.0 / 16384.0, false);
            testing::check_math::<Avx512>();
            testing::check_layout_moves::<Avx512>();
        }
        // SAFETY: AVX-512F was detected above.
        unsafe { run_f() }

        if !(is_x86_feature_detected!("avx512dq")
            && is_x86_feature_detected!("avx512bw")
            && is_x86_feature_detected!("avx512vl"))
        {
            eprintln!("skipped the DQ/BW/VL build: the CPU lacks one of them");
            return;
        }
        #[target_feature(enable = "avx512f,avx512dq,avx512bw,avx512vl")]
        fn run_dq() {
            testing::check_exact_ops::<Avx512>();
            testing::check_estimates::<Avx512>(1.0 / 16384.0, false);
        }
        // SAFETY: all four features were detected above.
        unsafe { run_dq() }
    }
}
