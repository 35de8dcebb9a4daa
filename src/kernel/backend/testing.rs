//! Checks shared by the backends' tests: every [`Lanes`] operation of a backend against
//! `wide::f32x8` (bit for bit where the operation is exact), on edge and random inputs.
//!
//! The helpers are `#[inline(always)]` so that a backend's test, a `#[target_feature]`
//! function, compiles them (and the backend's intrinsics) with its features, as the kernel's
//! entry points will.

use crate::data::ColorX8;
use crate::kernel::lanes::Lanes;
use crate::kernel::math::{self, Exponent};
use crate::reference::FACTOR_LIMIT;
use wide::f32x8;

/// xorshift64*: reproducible inputs without a dependency.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u32 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 32) as u32
    }

    /// Uniform over bit patterns half the time (every class: NaNs, infinities, subnormals),
    /// else a float of moderate magnitude, where the kernel's values live.
    fn float(&mut self) -> f32 {
        let r = self.next();
        if r & 1 == 0 {
            f32::from_bits(self.next())
        } else {
            let exponent = (r >> 1) % 48;
            let mantissa = 1.0 + (self.next() >> 9) as f32 / 8_388_608.0;
            let sign = if r & (1 << 31) == 0 { 1.0 } else { -1.0 };
            sign * mantissa * 2f32.powi(exponent as i32 - 24)
        }
    }
}

/// Where behaviour changes: signed zeros, subnormals, infinities, NaNs (quiet, signalling,
/// negative, with a payload), the extremes, and the kernel's thresholds with their
/// neighbours.
fn edges() -> Vec<f32> {
    let mut v = vec![
        0.0,
        -0.0,
        f32::from_bits(1),
        -f32::from_bits(1),
        1e-40,
        -1e-40,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NAN,
        -f32::NAN,
        f32::from_bits(0x7F80_0001),
        f32::from_bits(0xFFC1_2345),
        -1.0,
        0.5,
        1.5,
        -150.0,
        41.0,
        FACTOR_LIMIT,
        1.0 / FACTOR_LIMIT,
        crate::reference::FLUSH_LIMIT,
        8_388_608.0,
    ];
    for x in [
        f32::MIN_POSITIVE,
        f32::MAX,
        1.0,
        2.0,
        core::f32::consts::SQRT_2,
        2f32.powi(126),
        12_582_912.0,
    ] {
        v.extend([x, x.next_up(), x.next_down(), -x]);
    }
    v
}

/// Every combination of `N` edge values, then `random` rows of random values.
fn rows<const N: usize>(random: usize) -> Vec<[f32; N]> {
    let edges = edges();
    let mut rows = Vec::new();
    let mut index = [0usize; N];
    'all: loop {
        rows.push(index.map(|i| edges[i]));
        for slot in index.iter_mut() {
            *slot += 1;
            if *slot < edges.len() {
                continue 'all;
            }
            *slot = 0;
        }
        break;
    }
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    rows.extend((0..random).map(|_| core::array::from_fn(|_| rng.float())));
    rows
}

/// The rows as lanes: argument j of rows 8i..8i+8 is `args[i][j]`, padded with row 0 to a
/// whole number of `batches`-batch groups.
fn pack<const N: usize>(mut rows: Vec<[f32; N]>, batches: usize) -> Vec<[f32x8; N]> {
    let group = 8 * batches;
    let padded = rows.len().div_ceil(group) * group;
    rows.resize(padded, rows[0]);
    rows.chunks(8)
        .map(|chunk| core::array::from_fn(|j| f32x8::from(core::array::from_fn(|i| chunk[i][j]))))
        .collect()
}

/// `f` applied to each group of `L::BATCHES` batches of `args`, as batches.
#[inline(always)]
fn apply<L: Lanes, const N: usize>(args: &[[f32x8; N]], f: impl Fn([L; N]) -> L) -> Vec<f32x8> {
    let mut out = Vec::with_capacity(args.len());
    for group in args.chunks(L::BATCHES) {
        let mut lanes = [L::splat(0.0); N];
        for (j, lane) in lanes.iter_mut().enumerate() {
            *lane = L::from_batches(|k| group[k][j]);
        }
        let result = f(lanes);
        for k in 0..L::BATCHES {
            out.push(result.batch(k));
        }
    }
    out
}

/// Runs `check(index, arguments, result)` on every lane; an `Err` fails with its message.
fn each_lane<const N: usize>(
    name: &str,
    args: &[[f32x8; N]],
    got: &[f32x8],
    mut check: impl FnMut(usize, [f32; N], f32) -> Result<(), String>,
) {
    assert_eq!(args.len(), got.len());
    for (i, (arg, got)) in args.iter().zip(got).enumerate() {
        let arg = arg.map(|a| a.to_array());
        for (lane, got) in got.to_array().into_iter().enumerate() {
            let x = arg.map(|a| a[lane]);
            if let Err(why) = check(8 * i + lane, x, got) {
                panic!("{name}{x:?} = {got:e} ({:#010x}): {why}", got.to_bits());
            }
        }
    }
}

/// Equal bits, or with `any_nan` both NaN (the payload is then not compared).
fn same_bits(got: f32, want: f32, any_nan: bool) -> Result<(), String> {
    if got.to_bits() == want.to_bits() || (any_nan && got.is_nan() && want.is_nan()) {
        Ok(())
    } else {
        Err(format!("want {want:e} ({:#010x})", want.to_bits()))
    }
}

fn lanes_of(v: &[f32x8]) -> Vec<f32> {
    v.iter().flat_map(|v| v.to_array()).collect()
}

/// `$L` gives the bits `f32x8` gives for `$body` on every row of `$args`. With a leading
/// `arithmetic`, a NaN result only has to be a NaN: Rust leaves the sign and payload of an
/// arithmetic operation's NaN unspecified, and LLVM may commute `x + y` or `x * y`, which on
/// x86 changes which operand's NaN comes out (seen in the nightly AddressSanitizer build).
/// The bitwise operations keep every bit, NaNs included.
macro_rules! same_as_wide {
    (arithmetic $L:ty, $name:expr, $args:expr, |$($a:ident),*| $body:expr) => {
        same_as_wide!(@ $L, $name, $args, true, |$($a),*| $body)
    };
    ($L:ty, $name:expr, $args:expr, |$($a:ident),*| $body:expr) => {
        same_as_wide!(@ $L, $name, $args, false, |$($a),*| $body)
    };
    (@ $L:ty, $name:expr, $args:expr, $any_nan:expr, |$($a:ident),*| $body:expr) => {{
        let args = $args;
        let want = lanes_of(&apply::<f32x8, _>(&args, |[$($a),*]| $body));
        let got = apply::<$L, _>(&args, |[$($a),*]| $body);
        each_lane($name, &args, &got, |i, _, got| same_bits(got, want[i], $any_nan));
    }};
}

/// Every exact operation of `L` against `f32x8`, bit for bit; the fused ones against the
/// scalar fused multiply-add, since the default build's `f32x8` does not fuse.
#[inline(always)]
pub(super) fn check_exact_ops<L: Lanes>() {
    let b = L::BATCHES;
    let one = || pack(rows::<1>(4096), b);
    let two = || pack(rows::<2>(8192), b);

    same_as_wide!(arithmetic L, "add", two(), |x, y| x + y);
    same_as_wide!(arithmetic L, "sub", two(), |x, y| x - y);
    same_as_wide!(arithmetic L, "mul", two(), |x, y| x * y);
    same_as_wide!(L, "and", two(), |x, y| x & y);
    same_as_wide!(L, "neg", one(), |x| -x);
    same_as_wide!(L, "fast_max", two(), |x, y| Lanes::fast_max(x, y));
    same_as_wide!(L, "fast_min", two(), |x, y| Lanes::fast_min(x, y));
    same_as_wide!(L, "saturate", one(), |x| Lanes::saturate(x));
    same_as_wide!(L, "simd_ge", two(), |x, y| Lanes::simd_ge(x, y));
    same_as_wide!(L, "simd_gt", two(), |x, y| Lanes::simd_gt(x, y));
    same_as_wide!(L, "simd_le", two(), |x, y| Lanes::simd_le(x, y));
    same_as_wide!(L, "simd_lt", two(), |x, y| Lanes::simd_lt(x, y));
    same_as_wide!(L, "simd_eq", two(), |x, y| Lanes::simd_eq(x, y));
    same_as_wide!(L, "select on x < y", two(), |x, y| {
        Lanes::simd_lt(x, y).select(x, y)
    });
    same_as_wide!(L, "select on a mask AND", two(), |x, y| {
        let mask = Lanes::simd_ge(x, Lanes::splat(0.0)) & Lanes::simd_eq(y, y);
        mask.select(y, -x)
    });
    same_as_wide!(arithmetic L, "sqrt", one(), |x| Lanes::sqrt(x));
    same_as_wide!(L, "exponent", one(), |x| Lanes::exponent_mantissa(x).0);
    same_as_wide!(L, "mantissa", one(), |x| Lanes::exponent_mantissa(x).1);
    same_as_wide!(L, "two_to_the on any bits", one(), |x| Lanes::two_to_the(x));
    same_as_wide!(L, "from_batches/batch", one(), |x| x);

    // two_to_the over its documented domain, where it is exactly 2^n.
    let domain = (-127..=128).map(|n| [n as f32 + 12_582_912.0]).collect();
    let args = pack(domain, b);
    let got = apply::<L, 1>(&args, |[x]| L::two_to_the(x));
    each_lane("two_to_the", &args, &got, |_, [x], got| {
        let n = (x - 12_582_912.0) as i32;
        same_bits(got, if n == -127 { 0.0 } else { 2f32.powi(n) }, false)
    });

    // The fused forms, on rows that include near-cancellations, where fusing shows.
    let mut three = rows::<3>(8192);
    let mut rng = Rng(7);
    for _ in 0..8192 {
        let (x, y) = (rng.float(), rng.float());
        three.extend([[x, y, -(x * y)], [x, y, (x * y).next_up()]]);
    }
    let args = pack(three, b);
    let got = apply::<L, 3>(&args, |[x, y, z]| x.mul_add(y, z));
    each_lane("mul_add", &args, &got, |_, [x, y, z], got| {
        same_bits(got, x.mul_add(y, z), true)
    });
    let got = apply::<L, 3>(&args, |[x, y, z]| x.mul_neg_add(y, z));
    each_lane("mul_neg_add", &args, &got, |_, [x, y, z], got| {
        same_bits(got, (-x).mul_add(y, z), true)
    });
}

/// The estimates: relative error below `bound` where the input and the exact result are
/// normal, the exact result where that is 0, an infinity or NaN, and with `wide_bits` the
/// bits of `wide`'s estimate (the same instruction family, so the same hardware table).
#[inline(always)]
pub(super) fn check_estimates<L: Lanes>(bound: f64, wide_bits: bool) {
    let args = pack(rows::<1>(1 << 16), L::BATCHES);
    for (name, rsqrt) in [("recip_estimate", false), ("rsqrt_estimate", true)] {
        let got = if rsqrt {
            apply::<L, 1>(&args, |[x]| x.rsqrt_estimate())
        } else {
            apply::<L, 1>(&args, |[x]| x.recip_estimate())
        };
        let mut worst = 0.0f64;
        each_lane(name, &args, &got, |_, [x], got| {
            let exact = if rsqrt { 1.0 / x.sqrt() } else { 1.0 / x };
            // The 12-bit estimates flush results below 2^-126 to 0: the bound starts at 2^-125.
            if x.is_normal() && exact.is_finite() && exact.abs() >= 2.0 * f32::MIN_POSITIVE {
                let exact = if rsqrt {
                    1.0 / f64::from(x).sqrt()
                } else {
                    1.0 / f64::from(x)
                };
                worst = worst.max((f64::from(got) / exact - 1.0).abs());
                Ok(())
            } else if x.is_nan() || x.is_infinite() || x == 0.0 || (x.is_normal() && exact.is_nan())
            {
                same_bits(got, exact, true)
            } else {
                // Subnormal inputs or (near-)subnormal results: the 12-bit estimates flush
                // them, the 14-bit ones do not; the kernel avoids both.
                Ok(())
            }
        });
        assert!(
            worst < bound,
            "{name}: relative error {worst:e} >= {bound:e}"
        );
    }
    if wide_bits {
        same_as_wide!(
            arithmetic L,
            "recip_estimate",
            args.clone(),
            |x| Lanes::recip_estimate(x)
        );
        same_as_wide!(arithmetic L, "rsqrt_estimate", args, |x| Lanes::rsqrt_estimate(x));
    }
}

/// `math`'s refined functions on `L` meet the bounds `math`'s own tests set for `f32x8`.
#[inline(always)]
pub(super) fn check_math<L: Lanes>() {
    fn rel(got: f32, exact: f64) -> f64 {
        (f64::from(got) / exact - 1.0).abs()
    }
    let mut x = vec![];
    let mut v = f32::MIN_POSITIVE;
    while v < 1e37 {
        x.push([v]);
        v *= 1.000_37;
    }
    let args = pack(x, L::BATCHES);
    let got = apply::<L, 1>(&args, |[x]| math::rsqrt(x));
    each_lane("math::rsqrt", &args, &got, |_, [x], got| {
        // About one ulp (1.19e-7) on every backend, 12-bit estimate or 14-bit.
        let err = rel(got, 1.0 / f64::from(x).sqrt());
        if err < 1.15e-7 {
            Ok(())
        } else {
            Err(format!("relative error {err:e}"))
        }
    });
    let got = apply::<L, 1>(&args, |[x]| math::recip(x));
    each_lane("math::recip", &args, &got, |_, [x], got| {
        let err = rel(got, 1.0 / f64::from(x));
        if err < 4e-7 {
            Ok(())
        } else {
            Err(format!("relative error {err:e}"))
        }
    });

    // math's bounds: for pow 1e-6 relative from 0.05, 3e-6 from 1e-6 and 1e-7 absolute
    // below; for whole exponents n x 2.4e-7 (relative, absolute below 1e-6).
    let args = pack(
        (0..=20_000).map(|i| [i as f32 / 20_000.0]).collect(),
        L::BATCHES,
    );
    for s in [0.3, 2.5, 17.25, 127.5, 5.0, 128.0] {
        let exponent = Exponent::new(s);
        let got = apply::<L, 1>(&args, |[x]| exponent.pow(x));
        each_lane("Exponent::pow", &args, &got, |_, [x], got| {
            let exact = f64::from(x).powf(f64::from(s));
            let (err, bound) = match (exponent, exact) {
                (Exponent::Integer { n, .. }, 1e-6..) => (rel(got, exact), f64::from(n) * 2.4e-7),
                (Exponent::Integer { n, .. }, _) => {
                    ((f64::from(got) - exact).abs(), f64::from(n) * 2.4e-7)
                }
                (_, 0.05..) => (rel(got, exact), 1e-6),
                (_, 1e-6..) => (rel(got, exact), 3e-6),
                _ => ((f64::from(got) - exact).abs(), 1e-7),
            };
            if err < bound {
                Ok(())
            } else {
                Err(format!("error {err:e} for s = {s}"))
            }
        });
    }
}

/// The layout moves of `L` (`load4`, `load_vertices`, `load_planar`, `store4`,
/// `store_rgba8`) against plain scalar code, bit for bit, on edge values, RGBA8 rounding
/// boundaries and random bit patterns.
#[inline(always)]
pub(super) fn check_layout_moves<L: Lanes>() {
    let mut values = edges();
    for k in 0..=255 {
        let boundary = (k as f32 + 0.5) / 255.0;
        values.extend([boundary, boundary.next_up(), boundary.next_down()]);
    }
    let mut rng = Rng(0x2545_F491_4F6C_DD1D);
    values.extend((0..4096).map(|_| rng.float()));
    let mut next = {
        let mut i = 0;
        move || {
            i += 1;
            values[(i - 1) % values.len()]
        }
    };
    let same = |a: f32, b: f32| a.to_bits() == b.to_bits();
    // The portable pack's rule lane by lane: `maxps(x, 0)` is 0 unless x > 0 (so NaN is
    // 0), `minps(m, 1)` is 1 unless m < 1.
    let unorm8 = |x: f32| {
        let m = if x > 0.0 { x } else { 0.0 };
        let m = if m < 1.0 { m } else { 1.0 };
        let y = if cfg!(target_feature = "fma") {
            m.mul_add(255.0, 0.5)
        } else {
            m * 255.0 + 0.5
        };
        y as u8
    };
    let width = 8 * L::BATCHES;
    let float_at = |bytes: &[u8], at: usize| {
        f32::from_ne_bytes(bytes[at..at + 4].try_into().expect("4 bytes"))
    };
    for round in 0..256 {
        // Strides of packed 3-vectors, Vec3A / Vec4 rows, interleaved vertices and odd,
        // unaligned C structs; rows start at an odd byte offset in half the rounds.
        for stride in [12, 16, 20, 24, 28, 32, 45] {
            let offset = round % 2 * 3;
            let len = offset + (width - 1) * stride + 16;
            let bytes: Vec<u8> = (0..len.div_ceil(4))
                .flat_map(|_| next().to_ne_bytes())
                .take(len)
                .collect();
            // SAFETY: the 16 bytes of every row, `offset + i * stride`, i < width, are
            // inside `bytes`; the backend's features are enabled by the caller.
            let got = unsafe { L::load4(bytes[offset..].as_ptr(), stride) };
            for i in 0..width {
                for (k, lanes) in got.iter().enumerate() {
                    let want = float_at(&bytes, offset + i * stride + 4 * k);
                    let got = lanes.batch(i / 8).as_array()[i % 8];
                    assert!(
                        same(got, want),
                        "load4, stride {stride}: component {k} lane {i}: {got:?} for {want:?}"
                    );
                }
            }
            if stride == 24 {
                // Exactly the vertices' bytes, so that a read past them is caught under
                // AddressSanitizer.
                let vertices: Vec<u8> = bytes[..offset + (width - 1) * 24 + 16]
                    .iter()
                    .copied()
                    .chain((0..8).map(|k| next().to_ne_bytes()[k % 4]))
                    .collect();
                // SAFETY: the `24 * width` bytes from `offset` are inside `vertices`.
                let got = unsafe { L::load_vertices(vertices[offset..].as_ptr()) };
                for i in 0..width {
                    for (k, lanes) in got.iter().enumerate() {
                        let want = float_at(&vertices, offset + i * 24 + 4 * k);
                        let got = lanes.batch(i / 8).as_array()[i % 8];
                        assert!(
                            same(got, want),
                            "load_vertices: component {k} lane {i}: {got:?} for {want:?}"
                        );
                    }
                }
            }
            // SAFETY: `width` floats from `offset` are inside `bytes`.
            let planar = unsafe { L::load_planar(bytes[offset..].as_ptr().cast()) };
            for i in 0..width {
                let want = float_at(&bytes, offset + 4 * i);
                let got = planar.batch(i / 8).as_array()[i % 8];
                assert!(
                    same(got, want),
                    "load_planar: lane {i}: {got:?} for {want:?}"
                );
            }
        }

        let colors: Vec<ColorX8> = (0..L::BATCHES)
            .map(|_| ColorX8 {
                r: f32x8::from(core::array::from_fn::<f32, 8, _>(|_| next())),
                g: f32x8::from(core::array::from_fn::<f32, 8, _>(|_| next())),
                b: f32x8::from(core::array::from_fn::<f32, 8, _>(|_| next())),
                a: f32x8::from(core::array::from_fn::<f32, 8, _>(|_| next())),
            })
            .collect();
        let c = [
            L::from_batches(|k| colors[k].r),
            L::from_batches(|k| colors[k].g),
            L::from_batches(|k| colors[k].b),
            L::from_batches(|k| colors[k].a),
        ];
        // Each store writes exactly its rows' bytes: the guard bytes around and between
        // them keep their value.
        const GUARD: u8 = 0xA5;
        for (stride, rgba8) in [
            (16, false),
            (20, false),
            (45, false),
            (4, true),
            (7, true),
            (16, true),
        ] {
            let size = if rgba8 { 4 } else { 16 };
            let offset = 1 + round % 3;
            let mut bytes = vec![GUARD; offset + (width - 1) * stride + size + 5];
            // SAFETY: every row `offset + i * stride` and its `size` bytes are inside
            // `bytes`.
            unsafe {
                let row = bytes[offset..].as_mut_ptr();
                if rgba8 {
                    L::store_rgba8(c, row, stride);
                } else {
                    L::store4(c, row, stride);
                }
            }
            for (at, &byte) in bytes.iter().enumerate() {
                let in_row =
                    at >= offset && (at - offset) / stride < width && (at - offset) % stride < size;
                if !in_row {
                    assert_eq!(
                        byte, GUARD,
                        "stride {stride}: byte {at} outside the rows written"
                    );
                    continue;
                }
                let (i, k) = ((at - offset) / stride, (at - offset) % stride);
                let want = colors[i / 8].lane(i % 8);
                if rgba8 {
                    assert_eq!(
                        byte,
                        unorm8(want[k]),
                        "store_rgba8, stride {stride}: lane {i} of {want:?}"
                    );
                } else if k % 4 == 0 {
                    let got = float_at(&bytes, at);
                    assert!(
                        same(got, want[k / 4]),
                        "store4, stride {stride}: lane {i}: {got:?} for {want:?}"
                    );
                }
            }
        }
        let mut planar = vec![-7.0f32; width + 1];
        // SAFETY: `width` floats fit in `planar`.
        unsafe { c[2].store_planar(planar.as_mut_ptr()) };
        for i in 0..width {
            let want = colors[i / 8].lane(i % 8).z;
            assert!(
                same(planar[i], want),
                "store_planar: lane {i}: {} for {want}",
                planar[i]
            );
        }
        assert_eq!(planar[width], -7.0, "store_planar wrote past its lanes");
    }
}

/// The portable backend's layout moves (the `wide` code) against the scalar code.
#[test]
fn portable_layout_moves_match_scalar() {
    check_layout_moves::<f32x8>();
    check_layout_moves::<crate::kernel::lanes::Pair<f32x8>>();
}
