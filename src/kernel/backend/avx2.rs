//! [`Lanes`] on one 256-bit AVX2 + FMA register: 8 points, one batch.
//!
//! Every operation is the single instruction `wide::f32x8` emits when the crate is built
//! with AVX2 and FMA enabled at compile time (`-C target-cpu=native` on such a machine), in
//! the same operand order, so a point shaded through this type gets bit-for-bit the colors
//! of that build.
//!
//! # Safety
//!
//! The intrinsics below are sound only on a CPU with AVX, AVX2 and FMA. `Avx2` can be
//! named only inside `kernel::backend` (this module is private to it), where the only code
//! that runs anything on it is `SupportedBackend::run`: a `#[target_feature(enable =
//! "avx2,fma")]` entry point reached only through a token that `Backend::check` makes after
//! `is_x86_feature_detected!` confirmed both features (and this module's tests, which
//! check the same first). Every method is inlined into such a function in optimized
//! builds; the `unsafe` blocks below all rely on this invariant ("module invariant").

use crate::kernel::lanes::Lanes;
use core::arch::x86_64::*;
use core::ops::{Add, BitAnd, Mul, Neg, Sub};
use wide::f32x8;

/// Eight f32 lanes in one `ymm` register.
#[derive(Clone, Copy)]
pub(super) struct Avx2(__m256);

macro_rules! binary_ops {
    ($($tr:ident $m:ident $intrinsic:ident),*) => {$(
        impl $tr for Avx2 {
            type Output = Avx2;
            #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
            fn $m(self, o: Avx2) -> Avx2 {
                // SAFETY: AVX is available (module invariant).
                Avx2(unsafe { $intrinsic(self.0, o.0) })
            }
        }
    )*};
}
binary_ops!(
    Add add _mm256_add_ps,
    Sub sub _mm256_sub_ps,
    Mul mul _mm256_mul_ps,
    BitAnd bitand _mm256_and_ps
);

impl Neg for Avx2 {
    type Output = Avx2;
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn neg(self) -> Avx2 {
        // Flipping the sign bit, as `wide` does: `0.0 - x` would turn -0.0 into +0.0.
        // SAFETY: AVX is available (module invariant).
        Avx2(unsafe { _mm256_xor_ps(self.0, _mm256_set1_ps(-0.0)) })
    }
}

/// The methods that are one intrinsic applied to `self` and the arguments, in that order.
macro_rules! direct_methods {
    ($($m:ident($($a:ident),*) $intrinsic:ident),* $(,)?) => {$(
        #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
        fn $m(self $(, $a: Self)*) -> Self {
            // SAFETY: AVX, AVX2 and FMA are available (module invariant).
            Avx2(unsafe { $intrinsic(self.0 $(, $a.0)*) })
        }
    )*};
}

/// Comparisons with the ordered, quiet predicates `wide` uses: false wherever a NaN is involved.
macro_rules! compare_methods {
    ($($m:ident $predicate:ident),* $(,)?) => {$(
        #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
        fn $m(self, o: Self) -> Self {
            // SAFETY: AVX is available (module invariant).
            Avx2(unsafe { _mm256_cmp_ps::<$predicate>(self.0, o.0) })
        }
    )*};
}

impl Lanes for Avx2 {
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn splat(x: f32) -> Self {
        // SAFETY: AVX is available (module invariant).
        Avx2(unsafe { _mm256_set1_ps(x) })
    }
    direct_methods!(
        mul_add(a, b) _mm256_fmadd_ps,
        // -(self·a) + b with one rounding: `wide`'s `mul_neg_add`.
        mul_neg_add(a, b) _mm256_fnmadd_ps,
        // maxps/minps return the second operand when either is NaN (and for ±0), so
        // `x.fast_max(0)` maps NaN to 0 exactly as `wide` does.
        fast_max(o) _mm256_max_ps,
        fast_min(o) _mm256_min_ps,
        sqrt() _mm256_sqrt_ps,
        recip_estimate() _mm256_rcp_ps,
        rsqrt_estimate() _mm256_rsqrt_ps,
    );
    compare_methods!(
        simd_ge _CMP_GE_OQ,
        simd_gt _CMP_GT_OQ,
        simd_le _CMP_LE_OQ,
        simd_lt _CMP_LT_OQ,
        simd_eq _CMP_EQ_OQ,
    );
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn select(self, t: Self, f: Self) -> Self {
        // SAFETY: AVX is available (module invariant).
        Avx2(unsafe { _mm256_blendv_ps(f.0, t.0, self.0) })
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn all(self) -> bool {
        // The sign bits, as `wide`'s `all` reads them.
        // SAFETY: AVX is available (module invariant).
        unsafe { _mm256_movemask_ps(self.0) == 0xFF }
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn exponent_mantissa(self) -> (Self, Self) {
        // The same bit tricks as the `f32x8` impl, so the results match it for every input.
        // SAFETY: AVX and AVX2 are available (module invariant).
        unsafe {
            let bits = _mm256_castps_si256(self.0);
            let exponent = _mm256_or_si256(
                _mm256_srli_epi32::<23>(bits),
                _mm256_set1_epi32(0x4B00_0000),
            );
            let exponent =
                _mm256_sub_ps(_mm256_castsi256_ps(exponent), _mm256_set1_ps(8_388_608.0));
            let mantissa = _mm256_or_si256(
                _mm256_and_si256(bits, _mm256_set1_epi32(0x007F_FFFF)),
                _mm256_set1_epi32(0x3F80_0000),
            );
            (Avx2(exponent), Avx2(_mm256_castsi256_ps(mantissa)))
        }
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn two_to_the(shifted: Self) -> Self {
        // SAFETY: AVX and AVX2 are available (module invariant).
        unsafe {
            let biased = _mm256_add_epi32(_mm256_castps_si256(shifted.0), _mm256_set1_epi32(127));
            Avx2(_mm256_castsi256_ps(_mm256_slli_epi32::<23>(biased)))
        }
    }
    const BATCHES: usize = 1;
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn from_batches(get: impl Fn(usize) -> f32x8) -> Self {
        let lanes = get(0).to_array();
        // SAFETY: AVX is available (module invariant); `lanes` is 8 readable f32s.
        Avx2(unsafe { _mm256_loadu_ps(lanes.as_ptr()) })
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn batch(self, k: usize) -> f32x8 {
        debug_assert_eq!(k, 0);
        let mut lanes = [0.0f32; 8];
        // SAFETY: AVX is available (module invariant); `lanes` is 8 writable f32s.
        unsafe { _mm256_storeu_ps(lanes.as_mut_ptr(), self.0) };
        f32x8::from(lanes)
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    unsafe fn load4(ptr: *const u8, stride: usize) -> [Self; 4] {
        // SAFETY: the caller's guarantee.
        let [x, y, z, w] = unsafe { load4(ptr, stride) };
        [Avx2(x), Avx2(y), Avx2(z), Avx2(w)]
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    unsafe fn load_vertices(ptr: *const u8) -> [Self; 6] {
        // SAFETY: the caller's guarantee.
        let [a, b, c, d, e, f] = unsafe { load_vertices(ptr) };
        [Avx2(a), Avx2(b), Avx2(c), Avx2(d), Avx2(e), Avx2(f)]
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    unsafe fn load_planar(ptr: *const f32) -> Self {
        // SAFETY: AVX is available (module invariant); the caller's guarantee: 8 readable
        // floats at `ptr`, loaded unaligned.
        Avx2(unsafe { _mm256_loadu_ps(ptr) })
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    unsafe fn store4([r, g, b, a]: [Self; 4], ptr: *mut u8, stride: usize) {
        // SAFETY: the caller's guarantee.
        unsafe { store4([r.0, g.0, b.0, a.0], ptr, stride) }
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    unsafe fn store_planar(self, ptr: *mut f32) {
        // SAFETY: AVX is available (module invariant); the caller's guarantee: 8 writable
        // floats at `ptr`, stored unaligned.
        unsafe { _mm256_storeu_ps(ptr, self.0) }
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    unsafe fn store_rgba8([r, g, b, a]: [Self; 4], ptr: *mut u8, stride: usize) {
        // SAFETY: the caller's guarantee.
        unsafe { store_rgba8([r.0, g.0, b.0, a.0], ptr, stride) }
    }
}

// The drivers' layout moves (see `Lanes::load4`), shared with the AVX-512 backend, whose
// entry points enable AVX2 and FMA as well. No intrinsic inside a closure: a closure does
// not inherit its caller's target features, so it would stay an out-of-line call.

/// Eight 16-byte rows, row i at `ptr + i * stride`, as their four columns. Row i goes to
/// the low 128-bit half and row i + 4 to the high one, so that in-half 4 x 4 transposes
/// (`unpck*`, which work within halves) finish the job: 8 loads, 4 inserts, 8 shuffles.
///
/// # Safety
///
/// AVX is available (module invariant) and the 16 bytes at each `ptr + i * stride`
/// (i < 8) are readable.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
pub(super) unsafe fn load4(ptr: *const u8, stride: usize) -> [__m256; 4] {
    // SAFETY: the caller's guarantee; `_mm256_loadu2_m128` is two unaligned 16-byte loads.
    unsafe {
        let row = |i: usize| ptr.add(i * stride).cast::<f32>();
        let a0 = _mm256_loadu2_m128(row(4), row(0));
        let a1 = _mm256_loadu2_m128(row(5), row(1));
        let a2 = _mm256_loadu2_m128(row(6), row(2));
        let a3 = _mm256_loadu2_m128(row(7), row(3));
        let t0 = _mm256_castps_pd(_mm256_unpacklo_ps(a0, a1));
        let t1 = _mm256_castps_pd(_mm256_unpackhi_ps(a0, a1));
        let t2 = _mm256_castps_pd(_mm256_unpacklo_ps(a2, a3));
        let t3 = _mm256_castps_pd(_mm256_unpackhi_ps(a2, a3));
        [
            _mm256_castpd_ps(_mm256_unpacklo_pd(t0, t2)),
            _mm256_castpd_ps(_mm256_unpackhi_pd(t0, t2)),
            _mm256_castpd_ps(_mm256_unpacklo_pd(t1, t3)),
            _mm256_castpd_ps(_mm256_unpackhi_pd(t1, t3)),
        ]
    }
}

/// Eight interleaved vertices (24 bytes each) as their six components: (px, py, pz, nx)
/// are `load4`'s rows at stride 24, and (ny, nz) are an 8-byte load per vertex, vertex i
/// in the low 128-bit half and i + 4 in the high one, finished by 4 in-half shuffles.
///
/// # Safety
///
/// AVX is available (module invariant) and the 192 bytes at `ptr` are readable.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
pub(super) unsafe fn load_vertices(ptr: *const u8) -> [__m256; 6] {
    // SAFETY: the caller's guarantee: `load4` reads bytes 24i .. 24i + 16 and `normal_tail`
    // bytes 24i + 16 .. 24i + 24 (i < 8), all inside the 192 bytes at `ptr`.
    unsafe {
        let [px, py, pz, nx] = load4(ptr, 24);
        let u0 = _mm256_castps_pd(_mm256_unpacklo_ps(normal_tail(ptr, 0), normal_tail(ptr, 1)));
        let u1 = _mm256_castps_pd(_mm256_unpacklo_ps(normal_tail(ptr, 2), normal_tail(ptr, 3)));
        [
            px,
            py,
            pz,
            nx,
            _mm256_castpd_ps(_mm256_unpacklo_pd(u0, u1)),
            _mm256_castpd_ps(_mm256_unpackhi_pd(u0, u1)),
        ]
    }
}

/// (ny, nz, 0, 0) of vertex i in the low half and of vertex i + 4 in the high one.
///
/// # Safety
///
/// AVX is available (module invariant) and bytes `24i + 16 .. 24i + 24` and `24(i + 4) +
/// 16 .. 24(i + 4) + 24` from `ptr` are readable.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
unsafe fn normal_tail(ptr: *const u8, i: usize) -> __m256 {
    // SAFETY: the caller's guarantee; `_mm_loadu_si64` is an unaligned 8-byte load.
    unsafe {
        let low = _mm_loadu_si64(ptr.add(24 * i + 16));
        let high = _mm_loadu_si64(ptr.add(24 * (i + 4) + 16));
        _mm256_set_m128(_mm_castsi128_ps(high), _mm_castsi128_ps(low))
    }
}

/// The inverse of `load4`: in-half 4 x 4 transposes give rows i and i + 4 in one
/// register; packed rows (stride 16) pair neighbours with a cross-half permute and store
/// 32 bytes at a time.
///
/// # Safety
///
/// AVX is available (module invariant) and the 16 bytes at each `ptr + i * stride`
/// (i < 8) are writable.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
pub(super) unsafe fn store4([r, g, b, a]: [__m256; 4], ptr: *mut u8, stride: usize) {
    // SAFETY: the caller's guarantee; every store is unaligned. With stride 16 the four
    // 32-byte stores cover rows 0 .. 8 exactly.
    unsafe {
        let t0 = _mm256_castps_pd(_mm256_unpacklo_ps(r, g));
        let t1 = _mm256_castps_pd(_mm256_unpackhi_ps(r, g));
        let t2 = _mm256_castps_pd(_mm256_unpacklo_ps(b, a));
        let t3 = _mm256_castps_pd(_mm256_unpackhi_ps(b, a));
        // Rows (0, 4), (1, 5), (2, 6), (3, 7).
        let c04 = _mm256_castpd_ps(_mm256_unpacklo_pd(t0, t2));
        let c15 = _mm256_castpd_ps(_mm256_unpackhi_pd(t0, t2));
        let c26 = _mm256_castpd_ps(_mm256_unpacklo_pd(t1, t3));
        let c37 = _mm256_castpd_ps(_mm256_unpackhi_pd(t1, t3));
        let row = |i: usize| ptr.add(i * stride).cast::<f32>();
        if stride == 16 {
            _mm256_storeu_ps(row(0), _mm256_permute2f128_ps::<0x20>(c04, c15));
            _mm256_storeu_ps(row(2), _mm256_permute2f128_ps::<0x20>(c26, c37));
            _mm256_storeu_ps(row(4), _mm256_permute2f128_ps::<0x31>(c04, c15));
            _mm256_storeu_ps(row(6), _mm256_permute2f128_ps::<0x31>(c26, c37));
        } else {
            _mm256_storeu2_m128(row(4), row(0), c04);
            _mm256_storeu2_m128(row(5), row(1), c15);
            _mm256_storeu2_m128(row(6), row(2), c26);
            _mm256_storeu2_m128(row(7), row(3), c37);
        }
    }
}

/// The portable pack's operations in the same order (`maxps`/`minps` operand order
/// included, so NaN still becomes 0), on 256-bit registers.
///
/// # Safety
///
/// AVX2 is available (module invariant) and the 4 bytes at each `ptr + i * stride`
/// (i < 8) are writable.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
pub(super) unsafe fn store_rgba8([r, g, b, a]: [__m256; 4], ptr: *mut u8, stride: usize) {
    // SAFETY: AVX and AVX2 are available (module invariant), and FMA where used (module
    // invariant); the caller's guarantee for the stores, all unaligned. With stride 4 the
    // one 32-byte store covers rows 0 .. 8 exactly.
    unsafe {
        let packed = _mm256_or_si256(
            _mm256_or_si256(unorm8(r), _mm256_slli_epi32::<8>(unorm8(g))),
            _mm256_or_si256(
                _mm256_slli_epi32::<16>(unorm8(b)),
                _mm256_slli_epi32::<24>(unorm8(a)),
            ),
        );
        // x86 is little-endian: lane i's word in memory is its RGBA bytes.
        if stride == 4 {
            _mm256_storeu_si256(ptr.cast(), packed);
        } else {
            let low = _mm256_castsi256_si128(packed);
            let high = _mm256_extracti128_si256::<1>(packed);
            let row = |i: usize| ptr.add(i * stride);
            _mm_storeu_si32(row(0), low);
            _mm_storeu_si32(row(1), _mm_shuffle_epi32::<0b01>(low));
            _mm_storeu_si32(row(2), _mm_shuffle_epi32::<0b10>(low));
            _mm_storeu_si32(row(3), _mm_shuffle_epi32::<0b11>(low));
            _mm_storeu_si32(row(4), high);
            _mm_storeu_si32(row(5), _mm_shuffle_epi32::<0b01>(high));
            _mm_storeu_si32(row(6), _mm_shuffle_epi32::<0b10>(high));
            _mm_storeu_si32(row(7), _mm_shuffle_epi32::<0b11>(high));
        }
    }
}

/// One channel of `store_rgba8`, in [0, 255] as 32-bit integers.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn unorm8(v: __m256) -> __m256i {
    // SAFETY: AVX is available, and FMA where used (module invariant).
    unsafe {
        let v = _mm256_min_ps(_mm256_max_ps(v, _mm256_setzero_ps()), _mm256_set1_ps(1.0));
        // `wide::f32x8::mul_add` fuses only where the build enables FMA.
        let v = if cfg!(target_feature = "fma") {
            _mm256_fmadd_ps(v, _mm256_set1_ps(255.0), _mm256_set1_ps(0.5))
        } else {
            _mm256_add_ps(_mm256_mul_ps(v, _mm256_set1_ps(255.0)), _mm256_set1_ps(0.5))
        };
        _mm256_cvttps_epi32(v)
    }
}

#[cfg(test)]
mod tests {
    use super::Avx2;
    use crate::kernel::backend::testing;

    #[test]
    fn avx2_matches_wide() {
        if !(is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma")) {
            eprintln!("skipped: the CPU lacks AVX2 or FMA");
            return;
        }
        #[target_feature(enable = "avx2,fma")]
        fn run() {
            testing::check_exact_ops::<Avx2>();
            testing::check_estimates::<Avx2>(1.5 / 4096.0, true);
            testing::check_math::<Avx2>();
            testing::check_layout_moves::<Avx2>();
        }
        // SAFETY: both features were detected above.
        unsafe { run() }
    }
}
