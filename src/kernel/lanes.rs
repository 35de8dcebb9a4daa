//! The seam between the kernel and its SIMD types: the [`Lanes`] trait, implemented by
//! `wide::f32x8` (one batch of 8 points) and by [`Pair`] (two groups side by side).
//!
//! The kernel is latency-bound: one light's term is a dependency chain of about 120 cycles
//! (normalize, cone, halfway vector, power), longer than the reorder window can hide with the
//! ~230 instructions a light costs. Running the same code on two independent batches at
//! once gives the core independent chains to overlap. `Pair` applies every operation to both
//! halves with exactly the `f32x8` instruction, so a point gets bit-for-bit the same color
//! whether it was shaded in a group or alone.

use core::ops::{Add, BitAnd, Mul, Neg, Sub};
use wide::{f32x8, i32x8, u32x8};

/// The operations the kernel needs from a vector of f32 lanes. Comparisons return masks
/// (all bits set where true) in the same type.
pub(crate) trait Lanes:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Neg<Output = Self>
    + BitAnd<Output = Self>
{
    fn splat(x: f32) -> Self;
    fn mul_add(self, a: Self, b: Self) -> Self;
    fn mul_neg_add(self, a: Self, b: Self) -> Self;
    fn fast_max(self, o: Self) -> Self;
    fn fast_min(self, o: Self) -> Self;
    /// Clamps to ±`f32::MAX`, NaN to -`f32::MAX`: ±∞ become ±`f32::MAX`, finite values
    /// (signed zeros and subnormals included) stay as they are. The front end saturates
    /// its transformed coordinates with it.
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn saturate(self) -> Self {
        // `maxps` returns its second operand when either is NaN, on every backend.
        self.fast_max(Self::splat(-f32::MAX))
            .fast_min(Self::splat(f32::MAX))
    }
    fn simd_ge(self, o: Self) -> Self;
    fn simd_gt(self, o: Self) -> Self;
    fn simd_le(self, o: Self) -> Self;
    fn simd_lt(self, o: Self) -> Self;
    fn simd_eq(self, o: Self) -> Self;
    /// `self` is a mask: `t` where set, `f` elsewhere.
    fn select(self, t: Self, f: Self) -> Self;
    /// `self` is a mask: every lane is set.
    fn all(self) -> bool;
    fn sqrt(self) -> Self;
    /// The hardware reciprocal estimate (about 12 bits).
    fn recip_estimate(self) -> Self;
    /// The hardware reciprocal square root estimate (about 12 bits).
    fn rsqrt_estimate(self) -> Self;
    /// How many bits `rsqrt_estimate` gets right: 12 for `rsqrtps`, 14 for AVX-512's
    /// `vrsqrt14ps`, which one Newton step takes to within float rounding.
    const RSQRT_ESTIMATE_BITS: u32 = 12;
    /// For normal positive x: (biased exponent as a float, mantissa in [1, 2)).
    fn exponent_mantissa(self) -> (Self, Self);
    /// For `shifted` = n + 1.5·2²³ (n an integer in [-127, 128]): 2^n, with -127 giving 0
    /// and 128 infinity.
    fn two_to_the(shifted: Self) -> Self;

    /// How many 8-lane batches a value holds.
    const BATCHES: usize;
    /// Builds a value from `BATCHES` batches, `get(k)` giving batch k.
    fn from_batches(get: impl Fn(usize) -> f32x8) -> Self;
    /// Batch `k` of the value.
    fn batch(self, k: usize) -> f32x8;

    // The drivers' moves between memory and lanes. They are here, and not in the drivers,
    // because `wide` picks its instructions when the crate is compiled: its shuffles are
    // SSE2 in a default build even inside a backend's `#[target_feature]` entry point,
    // while a backend's own code uses its instructions. They take and give `Self`, not
    // batches of `f32x8`: in a default build a batch is two SSE halves, and the round trip
    // through them costs shuffles that, with one light, are the loop's bottleneck. Each
    // moves bits only (the RGBA8 pack computes exactly what `wide` computes), so a point's
    // colors do not depend on the layout it came in or went out through. They take raw
    // pointers because a C caller's input and output streams may share one interleaved
    // array: no reference is ever formed over memory another stream writes.

    /// Lane i (of `8 * BATCHES`) from the four floats at `ptr + i * stride`, unaligned, as
    /// (x, y, z, w). A 3-vector stream reads its fourth float and ignores it.
    ///
    /// # Safety
    ///
    /// For every lane i, the 16 bytes at `ptr + i * stride` are readable.
    unsafe fn load4(ptr: *const u8, stride: usize) -> [Self; 4];

    /// Lane i (of `8 * BATCHES`) from the interleaved 24-byte vertex (px, py, pz, nx, ny,
    /// nz) at `ptr + 24 * i`, unaligned, as its six components. The `[Vertex]` layout has
    /// a move of its own: one pass over the records, against two `load4`s at stride 24,
    /// which read every vertex twice and transpose twice (measured: 4 instructions per
    /// point more, an eighth of dir1's).
    ///
    /// # Safety
    ///
    /// The `24 * 8 * BATCHES` bytes at `ptr` are readable.
    unsafe fn load_vertices(ptr: *const u8) -> [Self; 6];

    /// `8 * BATCHES` consecutive floats from `ptr`, unaligned.
    ///
    /// # Safety
    ///
    /// The `8 * BATCHES` floats at `ptr` are readable.
    unsafe fn load_planar(ptr: *const f32) -> Self;

    /// Lane i of the color `c` (r, g, b, a) as the four floats at `ptr + i * stride`.
    ///
    /// # Safety
    ///
    /// For every lane i, the 16 bytes at `ptr + i * stride` are writable.
    unsafe fn store4(c: [Self; 4], ptr: *mut u8, stride: usize);

    /// The lanes as `8 * BATCHES` consecutive floats at `ptr`, unaligned.
    ///
    /// # Safety
    ///
    /// The `8 * BATCHES` floats at `ptr` are writable.
    unsafe fn store_planar(self, ptr: *mut f32);

    /// Lane i of the color `c` as the RGBA8 bytes at `ptr + i * stride`: each channel
    /// clamped to [0, 1], then `trunc(c * 255 + 0.5)` (one rounding where the build has
    /// FMA, as `wide` does).
    ///
    /// # Safety
    ///
    /// For every lane i, the 4 bytes at `ptr + i * stride` are writable.
    unsafe fn store_rgba8(c: [Self; 4], ptr: *mut u8, stride: usize);
}

/// 2²³ as bits: OR-ing an integer k < 2²³ into its mantissa gives the float 2²³ + k.
const TWO_POW_23_BITS: u32 = 0x4B00_0000;

impl Lanes for f32x8 {
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn splat(x: f32) -> Self {
        f32x8::splat(x)
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn mul_add(self, a: Self, b: Self) -> Self {
        f32x8::mul_add(self, a, b)
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn mul_neg_add(self, a: Self, b: Self) -> Self {
        f32x8::mul_neg_add(self, a, b)
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn fast_max(self, o: Self) -> Self {
        f32x8::fast_max(self, o)
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn fast_min(self, o: Self) -> Self {
        f32x8::fast_min(self, o)
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn simd_ge(self, o: Self) -> Self {
        f32x8::simd_ge(self, o)
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn simd_gt(self, o: Self) -> Self {
        f32x8::simd_gt(self, o)
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn simd_le(self, o: Self) -> Self {
        f32x8::simd_le(self, o)
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn simd_lt(self, o: Self) -> Self {
        f32x8::simd_lt(self, o)
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn simd_eq(self, o: Self) -> Self {
        f32x8::simd_eq(self, o)
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn select(self, t: Self, f: Self) -> Self {
        f32x8::select(self, t, f)
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn all(self) -> bool {
        f32x8::all(self)
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn sqrt(self) -> Self {
        f32x8::sqrt(self)
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn recip_estimate(self) -> Self {
        f32x8::recip(self)
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn rsqrt_estimate(self) -> Self {
        f32x8::recip_sqrt(self)
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn exponent_mantissa(self) -> (Self, Self) {
        let bits = self.to_bits();
        // The biased exponent as a float without an int->float conversion (which `wide`
        // vectorises only with AVX2): (2²³ | e) - 2²³ = e.
        let exponent = f32x8::from_bits((bits >> 23) | u32x8::splat(TWO_POW_23_BITS))
            - f32x8::splat(8_388_608.0);
        let mantissa =
            f32x8::from_bits((bits & u32x8::splat(0x007F_FFFF)) | u32x8::splat(0x3F80_0000));
        (exponent, mantissa)
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn two_to_the(shifted: Self) -> Self {
        // The low mantissa bits of n + 1.5·2²³ hold n (two's complement), so (bits + 127)
        // << 23 is the float 2^n; the bits of 1.5·2²³ above bit 8 shift out.
        f32x8::from_bits((shifted.to_bits() + u32x8::splat(127)) << 23)
    }
    const BATCHES: usize = 1;
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn from_batches(get: impl Fn(usize) -> f32x8) -> Self {
        get(0)
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn batch(self, _k: usize) -> f32x8 {
        self
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    unsafe fn load4(ptr: *const u8, stride: usize) -> [f32x8; 4] {
        // SAFETY: the caller's guarantee: 16 readable bytes at each `ptr + i * stride`;
        // any bits are a valid f32, and the read is unaligned.
        let rows: [[f32; 4]; 8] = core::array::from_fn(|i| unsafe {
            ptr.add(i * stride).cast::<[f32; 4]>().read_unaligned()
        });
        [
            f32x8::from(rows.map(|r| r[0])),
            f32x8::from(rows.map(|r| r[1])),
            f32x8::from(rows.map(|r| r[2])),
            f32x8::from(rows.map(|r| r[3])),
        ]
    }

    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    unsafe fn load_vertices(ptr: *const u8) -> [f32x8; 6] {
        // SAFETY: the caller's guarantee: 24 readable bytes at each `ptr + 24 * i`; any
        // bits are a valid f32, and the read is unaligned.
        let rows: [[f32; 6]; 8] = core::array::from_fn(|i| unsafe {
            ptr.add(24 * i).cast::<[f32; 6]>().read_unaligned()
        });
        // Each vertex as a row (px, py, pz, nx, ny, nz, 0, 0), then an 8 x 8 transpose.
        let [px, py, pz, nx, ny, nz, _, _] = f32x8::transpose(
            rows.map(|[a, b, c, d, e, f]| f32x8::from([a, b, c, d, e, f, 0.0, 0.0])),
        );
        [px, py, pz, nx, ny, nz]
    }

    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    unsafe fn load_planar(ptr: *const f32) -> f32x8 {
        // SAFETY: the caller's guarantee: 8 readable floats at `ptr`.
        f32x8::from(unsafe { ptr.cast::<[f32; 8]>().read_unaligned() })
    }

    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    unsafe fn store4([r, g, b, a]: [f32x8; 4], ptr: *mut u8, stride: usize) {
        // The upper half of each transposed row is a copy that is never read.
        let rows = f32x8::transpose([r, g, b, a, r, g, b, a]);
        for (i, row) in rows.iter().enumerate() {
            let row = row.as_array();
            // SAFETY: the caller's guarantee: 16 writable bytes at `ptr + i * stride`.
            unsafe {
                ptr.add(i * stride)
                    .cast::<[f32; 4]>()
                    .write_unaligned([row[0], row[1], row[2], row[3]]);
            }
        }
    }

    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    unsafe fn store_planar(self, ptr: *mut f32) {
        // SAFETY: the caller's guarantee: 8 writable floats at `ptr`.
        unsafe { ptr.cast::<[f32; 8]>().write_unaligned(self.to_array()) }
    }

    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    unsafe fn store_rgba8([r, g, b, a]: [f32x8; 4], ptr: *mut u8, stride: usize) {
        let unorm8 = |v: f32x8| {
            v.fast_max(f32x8::ZERO)
                .fast_min(f32x8::ONE)
                .mul_add(f32x8::splat(255.0), f32x8::splat(0.5))
                .fast_trunc_int()
        };
        // Each channel is in [0, 255] by the clamp, so the shifts and ors build the
        // little-endian RGBA word of every point at once.
        let packed: i32x8 = unorm8(r) | (unorm8(g) << 8) | (unorm8(b) << 16) | (unorm8(a) << 24);
        for (i, word) in packed.to_array().into_iter().enumerate() {
            // SAFETY: the caller's guarantee: 4 writable bytes at `ptr + i * stride`.
            unsafe {
                ptr.add(i * stride)
                    .cast::<[u8; 4]>()
                    .write_unaligned((word as u32).to_le_bytes());
            }
        }
    }
}

/// Two groups of batches processed side by side (see the module docs): `Pair<f32x8>` is
/// 16 points, `Pair<Pair<f32x8>>` 32.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Pair<L>(pub L, pub L);

macro_rules! pair_binary_ops {
    ($($tr:ident $m:ident),*) => {$(
        impl<L: Lanes> $tr for Pair<L> {
            type Output = Pair<L>;
            #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
            fn $m(self, o: Pair<L>) -> Pair<L> {
                Pair(self.0.$m(o.0), self.1.$m(o.1))
            }
        }
    )*};
}
pair_binary_ops!(Add add, Sub sub, Mul mul, BitAnd bitand);

impl<L: Lanes> Neg for Pair<L> {
    type Output = Pair<L>;
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn neg(self) -> Pair<L> {
        Pair(-self.0, -self.1)
    }
}

macro_rules! pair_methods {
    ($($m:ident($($a:ident),*)),* $(,)?) => {$(
        #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
        fn $m(self $(, $a: Self)*) -> Self {
            Pair(Lanes::$m(self.0 $(, $a.0)*), Lanes::$m(self.1 $(, $a.1)*))
        }
    )*};
}

impl<L: Lanes> Lanes for Pair<L> {
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn splat(x: f32) -> Self {
        Pair(L::splat(x), L::splat(x))
    }
    pair_methods!(
        mul_add(a, b),
        mul_neg_add(a, b),
        fast_max(o),
        fast_min(o),
        saturate(),
        simd_ge(o),
        simd_gt(o),
        simd_le(o),
        simd_lt(o),
        simd_eq(o),
        select(t, f),
        sqrt(),
        recip_estimate(),
        rsqrt_estimate(),
    );
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn exponent_mantissa(self) -> (Self, Self) {
        let (e0, m0) = self.0.exponent_mantissa();
        let (e1, m1) = self.1.exponent_mantissa();
        (Pair(e0, e1), Pair(m0, m1))
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn all(self) -> bool {
        self.0.all() & self.1.all()
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn two_to_the(shifted: Self) -> Self {
        Pair(L::two_to_the(shifted.0), L::two_to_the(shifted.1))
    }
    const BATCHES: usize = 2 * L::BATCHES;
    const RSQRT_ESTIMATE_BITS: u32 = L::RSQRT_ESTIMATE_BITS;
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn from_batches(get: impl Fn(usize) -> f32x8) -> Self {
        Pair(
            L::from_batches(&get),
            L::from_batches(|k| get(k + L::BATCHES)),
        )
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn batch(self, k: usize) -> f32x8 {
        if k < L::BATCHES {
            self.0.batch(k)
        } else {
            self.1.batch(k - L::BATCHES)
        }
    }
    // The second half of a pair is the lanes from `8 * L::BATCHES` on. Written out: a
    // closure does not inherit the backend's target features.
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    unsafe fn load4(ptr: *const u8, stride: usize) -> [Self; 4] {
        // SAFETY: the caller's guarantee covers lanes 0 .. 16 * L::BATCHES, which are the
        // halves' lanes 0 .. 8 * L::BATCHES from `ptr` and from `high`.
        let ([a, b, c, d], [e, f, g, h]) = unsafe {
            let high = ptr.add(8 * L::BATCHES * stride);
            (L::load4(ptr, stride), L::load4(high, stride))
        };
        [Pair(a, e), Pair(b, f), Pair(c, g), Pair(d, h)]
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    unsafe fn load_vertices(ptr: *const u8) -> [Self; 6] {
        // SAFETY: the caller's guarantee covers both halves' vertices.
        let ([a, b, c, d, e, f], [g, h, i, j, k, l]) = unsafe {
            (
                L::load_vertices(ptr),
                L::load_vertices(ptr.add(24 * 8 * L::BATCHES)),
            )
        };
        [
            Pair(a, g),
            Pair(b, h),
            Pair(c, i),
            Pair(d, j),
            Pair(e, k),
            Pair(f, l),
        ]
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    unsafe fn load_planar(ptr: *const f32) -> Self {
        // SAFETY: the caller's guarantee covers both halves' floats.
        unsafe { Pair(L::load_planar(ptr), L::load_planar(ptr.add(8 * L::BATCHES))) }
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    unsafe fn store4([r, g, b, a]: [Self; 4], ptr: *mut u8, stride: usize) {
        // SAFETY: the caller's guarantee covers both halves' lanes (see `load4`).
        unsafe {
            L::store4([r.0, g.0, b.0, a.0], ptr, stride);
            L::store4(
                [r.1, g.1, b.1, a.1],
                ptr.add(8 * L::BATCHES * stride),
                stride,
            );
        }
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    unsafe fn store_planar(self, ptr: *mut f32) {
        // SAFETY: the caller's guarantee covers both halves' floats.
        unsafe {
            self.0.store_planar(ptr);
            self.1.store_planar(ptr.add(8 * L::BATCHES));
        }
    }
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    unsafe fn store_rgba8([r, g, b, a]: [Self; 4], ptr: *mut u8, stride: usize) {
        // SAFETY: the caller's guarantee covers both halves' lanes (see `load4`).
        unsafe {
            L::store_rgba8([r.0, g.0, b.0, a.0], ptr, stride);
            L::store_rgba8(
                [r.1, g.1, b.1, a.1],
                ptr.add(8 * L::BATCHES * stride),
                stride,
            );
        }
    }
}
