//! Lane-wise math for the kernel: refined reciprocal and reciprocal square root, and a
//! power function specialised to the lighting equation's domain.
//!
//! The backends' reciprocal and reciprocal square root are hardware estimates (12-bit
//! `rcpps` / `rsqrtps`, or AVX-512's 14-bit `vrcp14ps` / `vrsqrt14ps`); one Newton-Raphson
//! step brings the reciprocal to about 2⁻²², and one step brings the reciprocal square root
//! to about one ulp (a second-order step from 12 bits, Newton's from 14; the measured worst
//! cases are in the tests below and in the README). [`pow`] is
//! a dedicated `exp2(s·log2 x)` for x >= 0 and a uniform exponent s > 0, built on Cephes'
//! `logf` and `exp2f` polynomials, and whole exponents use repeated squaring. Every power
//! flushes results below `FLUSH_LIMIT` to 0 at the base, so no subnormal number ever
//! enters the arithmetic. Everything is generic over [`Lanes`].

use super::lanes::Lanes;
use crate::reference::{FACTOR_LIMIT, FLUSH_LIMIT};

/// `1 / sqrt(x)` to within about one ulp, for normal, finite `x > 0`.
///
/// One Newton step on the 12-bit estimate leaves an error of up to 2e-7 that is always
/// negative (Newton converges from below here), so unit vectors would come out one or two ulps
/// short, and a power like (n·ĥ)^128 amplifies a systematic bias. So the 12-bit estimate y
/// takes one second-order step instead, y·(1 + e/2 + 3e²/8) with e = 1 - x·y² (the series
/// of (1 - e)^(-1/2)): it leaves 5|e|³/16 < 2⁻³² before rounding, no bias, and costs five
/// operations on the multiply ports where two Newton steps cost seven (spot8 on the `avx2`
/// backend ran 1.04–1.08x as fast on a Zen 3 core; worst error 9.98e-8 against 1.09e-7).
/// AVX-512's 14-bit estimate takes the Newton step alone, in correction form
/// `y + y·(0.5 - 0.5·x·y²)`: from 2⁻¹⁴ it leaves 1.5·2⁻²⁸ before rounding.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
pub(crate) fn rsqrt<L: Lanes>(x: L) -> L {
    let y = x.rsqrt_estimate();
    if L::RSQRT_ESTIMATE_BITS < 14 {
        // x·y first: y·y then x would round y² and lose an ulp in e (measured 1.16e-7).
        let e = (x * y).mul_neg_add(y, L::splat(1.0));
        let q = e * e.mul_add(L::splat(0.375), L::splat(0.5));
        return y.mul_add(q, y);
    }
    let half_x = L::splat(0.5) * x;
    let correction = (half_x * y).mul_neg_add(y, L::splat(0.5));
    y.mul_add(correction, y)
}

/// `1 / x` to about 2⁻²² relative, for normal, finite `x` with |x| <= `f32::MAX`.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
pub(crate) fn recip<L: Lanes>(x: L) -> L {
    let y = x.recip_estimate();
    // Newton step y' = y (2 - x y).
    y * x.mul_neg_add(y, L::splat(2.0))
}

/// Cephes `logf` minimax coefficients for ln(1 + f) = f - f²/2 + f³ P(f), |f| <= 0.414;
/// `LOG_P[i]` is the coefficient of f^(8-i) in P.
const LOG_P: [f32; 9] = [
    7.037_683_6e-2,
    -1.151_461_1e-1,
    1.167_699_9e-1,
    -1.242_014_1e-1,
    1.424_932_3e-1,
    -1.666_805_8e-1,
    2.000_071_5e-1,
    -2.499_999_4e-1,
    3.333_333e-1,
];

/// Cephes `exp2f` coefficients: 2^f = 1 + f P(f), |f| <= 0.5; `EXP2_P[i]` is the
/// coefficient of f^(5-i) in P.
const EXP2_P: [f32; 6] = [
    1.535_336_2e-4,
    1.339_887_4e-3,
    9.618_437e-3,
    5.550_332_5e-2,
    2.402_264_8e-1,
    6.931_472e-1,
];

/// `log2(x)` for normal, finite `x > 0`.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn log2<L: Lanes>(x: L) -> L {
    let (biased, m) = x.exponent_mantissa();
    // Fold the mantissa to [sqrt(1/2), sqrt(2)) so |f| stays small.
    let big = m.simd_gt(L::splat(core::f32::consts::SQRT_2));
    let m = big.select(m * L::splat(0.5), m);
    let e = biased + (big & L::splat(1.0)) - L::splat(127.0);
    let f = m - L::splat(1.0);
    let z = f * f;
    // P(f) by Estrin's scheme: half the dependency chain of Horner's, and the kernel is
    // latency-bound on exactly this chain.
    // A macro, not a closure: see `kernel::finite_input`.
    macro_rules! c {
        ($i:expr) => {
            L::splat(LOG_P[$i])
        };
    }
    let z2 = z * z;
    let low = c!(5).mul_add(f, c!(6)).mul_add(z, c!(7).mul_add(f, c!(8)));
    let high = c!(1).mul_add(f, c!(2)).mul_add(z, c!(3).mul_add(f, c!(4)));
    let p = c!(0).mul_add(z2 * z2, high.mul_add(z2, low));
    let y = (f * z).mul_add(p, L::splat(-0.5) * z);
    // ln(m) = f + y; log2 = ln(m)·log2(e) + e, adding the small parts first.
    let log2e = L::splat(core::f32::consts::LOG2_E);
    y.mul_add(log2e, f.mul_add(log2e, e))
}

/// `2^x` for x in [-64, 41]: every result is a normal f32, so no subnormal ever enters the
/// arithmetic (callers flush what would be smaller, see [`Exponent`]).
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn exp2<L: Lanes>(x: L) -> L {
    // Adding 1.5·2²³ rounds x to the nearest integer n and leaves n in the low mantissa bits.
    let magic = L::splat(12_582_912.0);
    let shifted = x + magic;
    let f = x - (shifted - magic);
    // 1 + f P(f) by Estrin's scheme; c(i) is the coefficient of f^(6-i).
    macro_rules! c {
        ($i:expr) => {
            L::splat(EXP2_P[$i])
        };
    }
    let f2 = f * f;
    let low = c!(3)
        .mul_add(f, c!(4))
        .mul_add(f2, c!(5).mul_add(f, L::splat(1.0)));
    let high = c!(0).mul_add(f2, c!(1).mul_add(f, c!(2)));
    high.mul_add(f2 * f2, low) * L::two_to_the(shifted)
}

/// `x^s` for x >= 0 and a uniform exponent s > 0 (callers handle s = 0, where 0^0 = 1),
/// with `x < floor` flushed to 0 (`floor` = [`flush_floor`]`(s)`).
///
/// Subnormal x (when the floor lets it through, for s < 0.43) is rescaled so it stays
/// exact; results saturate at [`FACTOR_LIMIT`] (the reference path's rule).
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
pub(crate) fn pow<L: Lanes>(x: L, s: f32, floor: f32) -> L {
    let kept = x.simd_ge(L::splat(floor));
    let tiny = x.simd_lt(L::splat(f32::MIN_POSITIVE));
    let x_scaled = tiny.select(x * L::splat(16_777_216.0), x);
    let log = log2(x_scaled) - (tiny & L::splat(24.0));
    // Anything from 2^41 up saturates, so the exponent need not go higher; a kept x has
    // s·log2(x) >= -63 (up to rounding), and a flushed one is masked below.
    let e = (log * L::splat(s))
        .fast_max(L::splat(-64.0))
        .fast_min(L::splat(41.0));
    exp2(e).fast_min(L::splat(FACTOR_LIMIT)) & kept
}

/// The base below which x^s is flushed to 0: the largest f32 `floor` with floor^s below
/// [`FLUSH_LIMIT`] rounded up to the next f32, i.e. x < floor implies x^s < `FLUSH_LIMIT`,
/// which is what the verification rules allow to be 0. Never 0 itself, so that 0^s = 0 is
/// a flushed lane too.
pub(crate) fn flush_floor(s: f32) -> f32 {
    const _: () = assert!(FLUSH_LIMIT == 1.0 / 9_223_372_036_854_775_808.0);
    // FLUSH_LIMIT^(1/s) = 2^(-63/s): exp2 costs less than powf when shaders are made often.
    let exact = (-63.0 / f64::from(s)).exp2();
    let mut floor = exact as f32;
    // Rounded to nearest, the f32 may lie above the exact root: step down so that every
    // flushed x is below it.
    if f64::from(floor) > exact {
        floor = floor.next_down();
    }
    floor.max(f32::from_bits(1))
}

/// [`flush_floor`]`(n)` for n = 1 ..= 128, as f32 bits: a whole exponent's floor without
/// `flush_floor`'s `exp2` (the test `integer_flush_floors_are_flush_floor` checks every one).
const INTEGER_FLUSH_FLOORS: [u32; 128] = [
    0x20000000, 0x2fb504f3, 0x35000000, 0x379837f0, 0x3928e5a2, 0x3a3504f3, 0x3b000000, 0x3b8b95c1,
    0x3c000000, 0x3c4fefc5, 0x3c9aa2ac, 0x3cd744fc, 0x3d0e676e, 0x3d3504f3, 0x3d5edc66, 0x3d85aac3,
    0x3d9cf1fc, 0x3db504f3, 0x3dcdac5b, 0x3de6b859, 0x3e000000, 0x3e0cb054, 0x3e195ea3, 0x3e25fed6,
    0x3e3286f5, 0x3e3eeedc, 0x3e4b2ff5, 0x3e5744fc, 0x3e6329d0, 0x3e6edb40, 0x3e7a56e7, 0x3e82cd86,
    0x3e885344, 0x3e8dbc53, 0x3e93088c, 0x3e9837f0, 0x3e9d4aa2, 0x3ea240e1, 0x3ea71b01, 0x3eabd96a,
    0x3eb07c90, 0x3eb504f3, 0x3eb9731c, 0x3ebdc799, 0x3ec20300, 0x3ec625e5, 0x3eca30e0, 0x3ece248c,
    0x3ed2017f, 0x3ed5c852, 0x3ed9799a, 0x3edd15ec, 0x3ee09dd9, 0x3ee411f0, 0x3ee772bc, 0x3eeac0c6,
    0x3eedfc95, 0x3ef126a9, 0x3ef43f81, 0x3ef7479a, 0x3efa3f6a, 0x3efd2766, 0x3f000000, 0x3f0164d1,
    0x3f02c25e, 0x3f0418d8, 0x3f056873, 0x3f06b15e, 0x3f07f3c8, 0x3f092fdf, 0x3f0a65cf, 0x3f0b95c1,
    0x3f0cbfe1, 0x3f0de455, 0x3f0f0343, 0x3f101cd3, 0x3f113127, 0x3f124062, 0x3f134aa8, 0x3f145018,
    0x3f1550d2, 0x3f164cf6, 0x3f1744a1, 0x3f1837f0, 0x3f1926ff, 0x3f1a11e9, 0x3f1af8c9, 0x3f1bdbb7,
    0x3f1cbacd, 0x3f1d9623, 0x3f1e6dd0, 0x3f1f41ea, 0x3f201287, 0x3f20dfbd, 0x3f21a99f, 0x3f227043,
    0x3f2333ba, 0x3f23f418, 0x3f24b16f, 0x3f256bd1, 0x3f26234f, 0x3f26d7f9, 0x3f2789e0, 0x3f283913,
    0x3f28e5a2, 0x3f298f9c, 0x3f2a370e, 0x3f2adc08, 0x3f2b7e96, 0x3f2c1ec6, 0x3f2cbca4, 0x3f2d583e,
    0x3f2df1a0, 0x3f2e88d4, 0x3f2f1de8, 0x3f2fb0e5, 0x3f3041d8, 0x3f30d0ca, 0x3f315dc6, 0x3f31e8d7,
    0x3f327205, 0x3f32f95a, 0x3f337ee1, 0x3f3402a1, 0x3f3484a4, 0x3f3504f3, 0x3f358395, 0x3f360093,
];

/// [`flush_floor`]`(n as f32)` for a whole exponent n in 1 ..= 128, from the table.
fn integer_flush_floor(n: u32) -> f32 {
    f32::from_bits(INTEGER_FLUSH_FLOORS[n as usize - 1])
}

/// A uniform exponent (shininess or spot exponent), classified once when the state is
/// prepared so the kernel runs the cheapest exact-enough power for it.
///
/// Every power flushes bases whose result would be below [`FLUSH_LIMIT`] to 0 (a rule of
/// the verification toolkit): with the base at least `floor`, every intermediate of the
/// squaring chain and every product the result enters is a normal number, so the kernel
/// never takes a subnormal-operand microcode assist on ordinary data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Exponent {
    /// x^0 = 1, including 0^0 (the crate's decided rule).
    Zero,
    /// A whole exponent: repeated squaring, a handful of multiplies instead of a log/exp pair.
    Integer {
        /// The exponent.
        n: u32,
        /// Bases below it are flushed ([`flush_floor`]).
        floor: f32,
    },
    /// Anything else in (0, 128]: [`pow`].
    General {
        /// The exponent.
        s: f32,
        /// Bases below it are flushed ([`flush_floor`]).
        floor: f32,
    },
}

impl Exponent {
    /// Classifies `s` (in [0, 128], as validation guarantees).
    pub(crate) fn new(s: f32) -> Self {
        // In [0, 128], `s as u32` is exact for a whole s and `n as f32 == s` tests what
        // `s.fract() == 0.0` does, without `fract`'s library call (`truncf` without SSE4.1).
        let n = s as u32;
        if s == 0.0 {
            Exponent::Zero
        } else if n as f32 == s && n <= 128 {
            Exponent::Integer {
                n,
                floor: integer_flush_floor(n),
            }
        } else {
            Exponent::General {
                s,
                floor: flush_floor(s),
            }
        }
    }

    /// `x^s` for a cosine `x` (at most 1 plus rounding), with negative `x` flushed to 0
    /// like small ones: the spot factor, whose power needs no saturation.
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    pub(crate) fn pow_cosine<L: Lanes>(self, x: L) -> L {
        match self {
            Exponent::Zero => L::splat(1.0),
            Exponent::Integer { n, floor } => squarings(x & x.simd_ge(L::splat(floor)), n),
            Exponent::General { s, floor } => pow(x, s, floor),
        }
    }

    /// `x^s` for x >= 0, saturating at [`FACTOR_LIMIT`], flushed to 0 below [`FLUSH_LIMIT`].
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    pub(crate) fn pow<L: Lanes>(self, x: L) -> L {
        let power = self.pow_cosine(x);
        // Of the three, only the squaring chain can exceed the limit: x^0 is 1 and the
        // general power saturates itself.
        match self {
            Exponent::Integer { .. } => power.fast_min(L::splat(FACTOR_LIMIT)),
            Exponent::Zero | Exponent::General { .. } => power,
        }
    }
}

/// `x^n` (n in 1 ..= 128) by repeated squaring, unsaturated. Its relative error is at most
/// about n/2 ulp, inside the n·2.4e-7 the accuracy rules allow a power term. Callers flush
/// small bases first, so that no square in the chain is subnormal.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn squarings<L: Lanes>(x: L, n: u32) -> L {
    // The trailing zero bits first, so the common powers of two are pure squaring: their
    // count (at most 7 for n <= 128) in binary, three tests of a constant in place of a
    // loop whose control cost five scalar instructions per squaring.
    let zeros = n.trailing_zeros();
    let mut base = x;
    if zeros & 4 != 0 {
        base = base * base;
        base = base * base;
        base = base * base;
        base = base * base;
    }
    if zeros & 2 != 0 {
        base = base * base;
        base = base * base;
    }
    if zeros & 1 != 0 {
        base = base * base;
    }
    let mut n = n >> zeros;
    let mut acc = base;
    n >>= 1;
    while n != 0 {
        base = base * base;
        if n & 1 == 1 {
            acc = acc * base;
        }
        n >>= 1;
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;
    use wide::f32x8;

    fn lanes(f: impl Fn(f32x8) -> f32x8, x: f32) -> f32 {
        f(f32x8::splat(x)).to_array()[3]
    }

    fn rel(a: f64, b: f64) -> f64 {
        if b == 0.0 {
            a.abs()
        } else {
            ((a - b) / b).abs()
        }
    }

    #[test]
    fn rsqrt_and_recip_are_refined() {
        let (mut worst_rsqrt, mut worst_recip) = (0.0f64, 0.0f64);
        let mut x = f32::MIN_POSITIVE;
        while x < 1e37 {
            let xd = f64::from(x);
            worst_rsqrt = worst_rsqrt.max(rel(f64::from(lanes(rsqrt, x)), 1.0 / xd.sqrt()));
            worst_recip = worst_recip.max(rel(f64::from(lanes(recip, x)), 1.0 / xd));
            x *= 1.000_37;
        }
        println!("rsqrt {worst_rsqrt:.2e}, recip {worst_recip:.2e}");
        assert!(
            worst_rsqrt < 1.15e-7,
            "rsqrt worst relative error {worst_rsqrt:e}"
        );
        assert!(
            worst_recip < 4e-7,
            "recip worst relative error {worst_recip:e}"
        );
    }

    /// Worst errors of [`pow`] against f64 over x in [0, 1] (10⁵ steps) and s in (0, 128]:
    /// `(relative error where x^s >= 0.05, relative error where x^s >= 1e-6, absolute error
    /// below 1e-6)`.
    fn pow_errors() -> (f64, f64, f64) {
        let (mut near_one, mut visible, mut tiny) = (0.0f64, 0.0f64, 0.0f64);
        let exponents = (1..=512).map(|i| i as f32 / 4.0).chain([0.01, 0.1, 0.3]);
        for s in exponents {
            for i in 0..=100_000 {
                let x = i as f32 / 100_000.0;
                let exact = f64::from(x).powf(f64::from(s));
                let got = f64::from(lanes(|v| pow(v, s, flush_floor(s)), x));
                if exact >= 0.05 {
                    near_one = near_one.max(rel(got, exact));
                } else if exact >= 1e-6 {
                    visible = visible.max(rel(got, exact));
                } else {
                    tiny = tiny.max((got - exact).abs());
                }
            }
        }
        (near_one, visible.max(near_one), tiny)
    }

    #[test]
    fn pow_matches_f64_over_the_lighting_domain() {
        let (near_one, visible, tiny) = pow_errors();
        println!(
            "pow: rel {near_one:.2e} (>= 0.05), rel {visible:.2e} (>= 1e-6), abs {tiny:.2e} (< 1e-6)"
        );
        // The error grows like |ln(x^s)| * 1.2e-7: the f32 rounding of log2(x) and of
        // s*log2(x), amplified by exp2. That is the "s x 2.4e-7" widening the property tests
        // allow for power terms; the README quotes the measured figures.
        assert!(
            near_one < 1.0e-6,
            "pow relative error {near_one:e} for results >= 0.05"
        );
        assert!(
            visible < 3e-6,
            "pow relative error {visible:e} for results >= 1e-6"
        );
        assert!(
            tiny < 1e-7,
            "pow absolute error {tiny:e} for results < 1e-6"
        );
    }

    #[test]
    fn integer_powers_match_f64() {
        let (mut worst, mut worst_scaled) = (0.0f64, 0.0f64);
        for n in 1..=128u32 {
            for i in 0..=20_000 {
                let x = i as f32 / 20_000.0;
                let exact = f64::from(x).powi(n as i32);
                let got = f64::from(lanes(|v| Exponent::new(n as f32).pow(v), x));
                let err = if exact < 1e-6 {
                    (got - exact).abs()
                } else {
                    rel(got, exact)
                };
                worst = worst.max(err);
                // Against the widening the accuracy rules allow a power term: n x 2.4e-7.
                worst_scaled = worst_scaled.max(err / (f64::from(n) * 2.4e-7));
            }
        }
        println!("integer powers: worst {worst:.2e}, worst / (n x 2.4e-7) = {worst_scaled:.2}");
        assert!(
            worst_scaled < 1.0,
            "integer power error {worst:e} exceeds n x 2.4e-7"
        );
        assert_eq!(lanes(|v| Exponent::new(128.0).pow(v), 2.0), FACTOR_LIMIT);
        assert_eq!(lanes(|v| Exponent::new(39.0).pow(v), 2.0), 2f32.powi(39));
        assert_eq!(Exponent::new(0.0), Exponent::Zero);
        assert!(matches!(
            Exponent::new(32.0),
            Exponent::Integer { n: 32, .. }
        ));
        assert!(matches!(Exponent::new(2.5), Exponent::General { s, .. } if s == 2.5));
    }

    #[test]
    fn pow_edges() {
        assert_eq!(lanes(|v| pow(v, 5.0, flush_floor(5.0)), 0.0), 0.0);
        assert_eq!(lanes(|v| pow(v, 0.01, flush_floor(0.01)), 0.0), 0.0);
        assert_eq!(lanes(|v| pow(v, 128.0, flush_floor(128.0)), 1.0), 1.0);
        // Subnormal bases stay accurate even with a tiny exponent.
        let x = 1e-40f32;
        let exact = f64::from(x).powf(0.01);
        assert!(
            rel(
                f64::from(lanes(|v| pow(v, 0.01, flush_floor(0.01)), x)),
                exact
            ) < 1e-6
        );
        // Large results saturate at FACTOR_LIMIT; just below it the result is still exact.
        assert_eq!(
            lanes(|v| pow(v, 128.0, flush_floor(128.0)), 1e3),
            FACTOR_LIMIT
        );
        assert_eq!(
            lanes(|v| pow(v, 40.5, flush_floor(40.5)), 2.0),
            FACTOR_LIMIT
        );
        let (x, s) = (1.3f32, 105.5f32);
        let exact = f64::from(x).powf(f64::from(s));
        assert!(exact < f64::from(FACTOR_LIMIT) && exact > 1e12);
        assert!(rel(f64::from(lanes(|v| pow(v, s, flush_floor(s)), x)), exact) < 1e-5);
    }

    /// The table of whole exponents' floors holds exactly what [`flush_floor`] computes.
    #[test]
    fn integer_flush_floors_are_flush_floor() {
        for n in 1..=128u32 {
            assert_eq!(
                integer_flush_floor(n).to_bits(),
                flush_floor(n as f32).to_bits(),
                "n = {n}"
            );
            assert_eq!(
                Exponent::new(n as f32),
                Exponent::Integer {
                    n,
                    floor: flush_floor(n as f32)
                }
            );
        }
        for s in [0.5, 1.5, 31.999_998, 32.000_004, 127.5, 127.999_99] {
            assert_eq!(
                Exponent::new(s),
                Exponent::General {
                    s,
                    floor: flush_floor(s)
                },
                "{s}"
            );
        }
    }

    /// The flush floor by hand: 2^-63 = (2^-1)^63 = (2^-0.5)^126, so for s = 63 the floor is
    /// 0.5 and for s = 126 it is the largest f32 not above sqrt(1/2).
    #[test]
    fn flush_floors() {
        assert_eq!(flush_floor(63.0), 0.5);
        assert_eq!(flush_floor(1.0), FLUSH_LIMIT);
        let root_half = core::f32::consts::FRAC_1_SQRT_2;
        let expected = if f64::from(root_half) > 0.5f64.sqrt() {
            root_half.next_down()
        } else {
            root_half
        };
        assert_eq!(flush_floor(126.0), expected);
        // Below 63/149 the root underflows: the floor is the smallest subnormal, so only 0
        // is flushed.
        assert_eq!(flush_floor(0.01), f32::from_bits(1));
    }

    /// Every power is 0 or at least about FLUSH_LIMIT: never subnormal, for any base in
    /// [0, 1] and any exponent; and a base just below the floor is flushed while the
    /// floor itself is kept.
    #[test]
    fn powers_are_never_subnormal() {
        let exponents = (1..=512).map(|i| i as f32 / 4.0).chain([0.3, 0.5, 1.5]);
        for s in exponents {
            let e = Exponent::new(s);
            let floor = flush_floor(s);
            let kept = lanes(|v| e.pow(v), floor);
            assert!(kept >= FLUSH_LIMIT * 0.99, "s = {s}: floor^s = {kept:e}");
            assert_eq!(lanes(|v| e.pow(v), floor.next_down()), 0.0, "s = {s}");
            let mut x = 0.0f32;
            while x <= 1.0 {
                let got = lanes(|v| e.pow(v), x);
                assert!(got == 0.0 || got >= f32::MIN_POSITIVE, "{x}^{s} = {got:e}");
                x += 1.0 / 4096.0;
            }
        }
    }

    /// The spot factor's power: the same bits as `pow` on [0, 1] (only the saturation,
    /// which a cosine never reaches, is left out), 0 for a negative cosine (where the cone
    /// test alone would not mask it: a 90° cutoff's cosine is not exactly 0), and no
    /// saturation just above 1.
    #[test]
    fn cosine_powers() {
        for s in [0.0, 1.0, 2.0, 7.0, 20.0, 128.0, 0.3, 2.5, 127.5] {
            let e = Exponent::new(s);
            for i in 0..=4096 {
                let x = i as f32 / 4096.0;
                let (got, want) = (lanes(|v| e.pow_cosine(v), x), lanes(|v| e.pow(v), x));
                assert_eq!(got.to_bits(), want.to_bits(), "{x}^{s}");
            }
            if s != 0.0 {
                for x in [-0.0, -1e-30, -4.4e-8, -0.5, -1.0] {
                    assert_eq!(lanes(|v| e.pow_cosine(v), x), 0.0, "({x})^{s}");
                }
            }
        }
        // One ulp above 1, (1 + 2^-23)^128 = 1 + 2^-16 to first order.
        let above = 1.0f32.next_up();
        let got = lanes(|v| Exponent::new(128.0).pow_cosine(v), above);
        assert!(
            (f64::from(got) - (1.0 + 2f64.powi(-16))).abs() < 1e-6,
            "{got}"
        );
        assert_eq!(lanes(|v| Exponent::new(0.0).pow_cosine(v), -1.0), 1.0);
    }
}
