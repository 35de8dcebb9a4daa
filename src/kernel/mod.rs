//! The structure-of-arrays SIMD kernel: the whole lighting sum for a group of points at
//! once, one point per lane, reading only the [`Prepared`] state.
//!
//! The kernel is written once, generic over its [`Lanes`] type (the backends, in
//! `backend`, each supply one) and over a [`Sink`] that receives the base color and every
//! light's terms as they are computed. The colors path uses a sink that only accumulates
//! (after monomorphization and inlining the unused terms are dead code, so the fast path
//! pays nothing for them); the terms path uses one that records every term per lane in
//! the reference path's [`Terms`] layout, so the property tests compare the very code that
//! renders. Branches depend only on state (light kind, viewer mode, color-material
//! tracking), which is uniform across lanes; lane-varying decisions (the f_i gate, the spot
//! cone, zero vectors, flushed factors) are masks.
//!
//! Everything here and in the backends is `#[inline(always)]`, so that an optimized build
//! compiles the whole pass inside each backend's `#[target_feature]` entry point, except in
//! unoptimized builds (`cfg(gl_lighting_unoptimized)`, set by the build script): there every
//! inlined temporary would get a stack slot of its own, and a driver's frame took over a
//! MiB with AVX-512 groups; as calls, no driver needs more than 96 KiB (`tests/stack.rs`).
//! Only this crate's own optimization level decides: every driver's per-point code is
//! compiled here, never in a caller's crate, so a caller's debug assertions or opt-level
//! change nothing of it.

pub(crate) mod backend;
pub(crate) mod lanes;
pub(crate) mod math;
pub(crate) mod prepared;

use crate::data::{BatchColors, ColorOutput, ColorX8, FaceColorsX8, PointBatch, Vec3Lanes};
use crate::reference::{FACTOR_LIMIT, FLUSH_LIMIT, FaceTerms, LightTerms, Terms};
use crate::state::ColorMaterialMode;
use glam::Vec3;
use lanes::Lanes;
use prepared::{Attenuation, Cone, LightGeometry, Prepared, PreparedFace, PreparedLight};
use wide::f32x8;

/// The kernel's 3-vectors (and RGB colors): the public [`Vec3Lanes`](crate::Vec3Lanes)
/// on a backend's lane type.
pub(crate) type V3<L> = Vec3Lanes<L>;

/// `v` in every lane.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
pub(crate) fn splat3<L: Lanes>(v: Vec3) -> V3<L> {
    V3 {
        x: L::splat(v.x),
        y: L::splat(v.y),
        z: L::splat(v.z),
    }
}

/// The kernel's vector arithmetic on any lane type. A trait rather than inherent methods:
/// `Vec3x8` has public inherent methods of the same names, which a generic impl would
/// duplicate.
pub(crate) trait VectorOps<L>: Sized {
    /// Lane-wise dot product, `z·z' + (y·y' + x·x')`, fused.
    fn dot(self, o: Self) -> L;
    /// Every component times `s`.
    fn scale(self, s: L) -> Self;
    /// Component-wise sum.
    fn add(self, o: Self) -> Self;
    /// Component-wise difference.
    fn sub(self, o: Self) -> Self;
    /// Every component clamped to [lo, hi].
    fn clamp(self, lo: f32, hi: f32) -> Self;
    /// `acc + k * self`, lane-wise fused.
    fn mul_add_to(self, k: L, acc: Self) -> Self;
}

impl<L: Lanes> VectorOps<L> for V3<L> {
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn dot(self, o: Self) -> L {
        self.z.mul_add(o.z, self.y.mul_add(o.y, self.x * o.x))
    }

    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn scale(self, s: L) -> Self {
        Self {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }

    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn add(self, o: Self) -> Self {
        Self {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }

    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn sub(self, o: Self) -> Self {
        Self {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }

    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn clamp(self, lo: f32, hi: f32) -> Self {
        Self {
            x: clamp_lanes(self.x, lo, hi),
            y: clamp_lanes(self.y, lo, hi),
            z: clamp_lanes(self.z, lo, hi),
        }
    }

    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn mul_add_to(self, k: L, acc: Self) -> Self {
        Self {
            x: k.mul_add(self.x, acc.x),
            y: k.mul_add(self.y, acc.y),
            z: k.mul_add(self.z, acc.z),
        }
    }
}

/// The per-point inputs in lanes of `L`: position, normal, current color (RGBA).
#[derive(Clone, Copy)]
pub(crate) struct Points<L> {
    pub position: V3<L>,
    pub normal: V3<L>,
    pub rgb: V3<L>,
    pub alpha: L,
}

impl<L: Lanes> Points<L> {
    /// The points of `L::BATCHES` batches (`batches.len()` must be `L::BATCHES`).
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    pub(crate) fn from_batches(batches: &[PointBatch]) -> Self {
        debug_assert_eq!(batches.len(), L::BATCHES);
        #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
        fn lanes<L: Lanes>(b: &[PointBatch], f: impl Fn(&PointBatch) -> f32x8) -> L {
            L::from_batches(|k| f(&b[k]))
        }
        Self {
            position: V3 {
                x: lanes(batches, |b| b.position.x),
                y: lanes(batches, |b| b.position.y),
                z: lanes(batches, |b| b.position.z),
            },
            normal: V3 {
                x: lanes(batches, |b| b.normal.x),
                y: lanes(batches, |b| b.normal.y),
                z: lanes(batches, |b| b.normal.z),
            },
            rgb: V3 {
                x: lanes(batches, |b| b.color.r),
                y: lanes(batches, |b| b.color.g),
                z: lanes(batches, |b| b.color.b),
            },
            alpha: lanes(batches, |b| b.color.a),
        }
    }
}

/// What receives a group's colors from `shade_group`. Drivers implement it on a struct
/// rather than passing a closure: a closure does not inherit the backend's target
/// features, so intrinsics it calls would stay out-of-line calls.
pub(crate) trait Emit {
    /// Takes the group's colors.
    fn emit<L: Lanes>(&mut self, colors: &GroupColors<L>);
}

/// A closure takes the colors batch by batch: `(k, batch k's colors)`.
impl<F: FnMut(usize, BatchColors)> Emit for F {
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn emit<L: Lanes>(&mut self, colors: &GroupColors<L>) {
        for k in 0..L::BATCHES {
            self(k, colors.batch(k));
        }
    }
}

/// The colors of a group of points, in lanes.
pub(crate) struct GroupColors<L> {
    front: FaceOut<L>,
    back: FaceOut<L>,
    two_sided: bool,
}

impl<L: Lanes> GroupColors<L> {
    /// One output's colors (r, g, b, a); the back face's are zero unless lighting is
    /// two-sided.
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    pub(crate) fn output(&self, which: ColorOutput) -> [L; 4] {
        if which.is_back() && !self.two_sided {
            return [L::splat(0.0); 4];
        }
        let face = if which.is_back() {
            &self.back
        } else {
            &self.front
        };
        let (rgb, a) = match which {
            ColorOutput::Primary | ColorOutput::BackPrimary => face.primary,
            ColorOutput::Secondary | ColorOutput::BackSecondary => face.secondary,
            _ => face.color,
        };
        [rgb.x, rgb.y, rgb.z, a]
    }

    /// Batch `k`'s colors, the back face's zero unless lighting is two-sided.
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    pub(crate) fn batch(&self, k: usize) -> BatchColors {
        BatchColors {
            front: self.front.batch(k),
            back: if self.two_sided {
                self.back.batch(k)
            } else {
                FaceColorsX8::default()
            },
        }
    }
}

/// One light's terms for one face, in lanes.
pub(crate) struct LightLanes<L> {
    pub attenuation: L,
    pub spot: L,
    /// All-ones where f_i = 1.
    pub gate: L,
    pub n_dot_vp: L,
    pub n_dot_h: L,
    /// att·spot, the factor of the ambient product.
    pub ambient_coefficient: L,
    /// att·spot·(n⊙VP).
    pub diffuse_coefficient: L,
    /// att·spot·f_i·(n⊙ĥ)^s.
    pub specular_coefficient: L,
    /// f_i·(n⊙ĥ)^s.
    pub specular_factor: L,
    pub ambient_product: V3<L>,
    pub diffuse_product: V3<L>,
    pub specular_product: V3<L>,
    pub n_dot_vp_signed: L,
    pub spot_cone_margin: L,
    pub half_length: L,
}

/// Receives what the kernel computes. Face 0 is the front, face 1 the back.
pub(crate) trait Sink<L> {
    /// The face's emission + scene ambient, and its alpha.
    fn base(&mut self, face: usize, rgb: V3<L>, alpha: L);
    /// Light `index`'s terms for `face`.
    fn light(&mut self, face: usize, index: usize, terms: &LightLanes<L>);
}

/// The fast path's sink: fused multiply-adds into the primary and secondary sums.
struct Accumulate<L> {
    separate_specular: bool,
    primary: [V3<L>; 2],
    secondary: [V3<L>; 2],
    alpha: [L; 2],
}

impl<L: Lanes> Sink<L> for Accumulate<L> {
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn base(&mut self, face: usize, rgb: V3<L>, alpha: L) {
        self.primary[face] = rgb;
        self.alpha[face] = alpha;
    }

    /// att·spot is factored out of the light's bracket, as in the GL equation: two
    /// multiplies fewer than adding the three terms one by one. Every factor is saturated
    /// at 2⁴⁰, so the bracket stays below 3·2⁸⁰ and the term below 3·2¹²⁰.
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn light(&mut self, face: usize, _index: usize, t: &LightLanes<L>) {
        let bracket = t.diffuse_product.mul_add_to(t.n_dot_vp, t.ambient_product);
        if self.separate_specular {
            self.secondary[face] = t
                .specular_product
                .mul_add_to(t.specular_coefficient, self.secondary[face]);
            self.primary[face] = bracket.mul_add_to(t.ambient_coefficient, self.primary[face]);
        } else {
            let bracket = t.specular_product.mul_add_to(t.specular_factor, bracket);
            self.primary[face] = bracket.mul_add_to(t.ambient_coefficient, self.primary[face]);
        }
    }
}

/// One face's final colors in lanes: primary, secondary, color sum, each (rgb, alpha).
struct FaceOut<L> {
    primary: (V3<L>, L),
    secondary: (V3<L>, L),
    color: (V3<L>, L),
}

/// Clamps every channel to [lo, hi] (a sum that overflowed to ±∞ becomes ±`f32::MAX` when
/// the bounds are ±`f32::MAX`).
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn limit<L: Lanes>(c: (V3<L>, L), lo: f32, hi: f32) -> (V3<L>, L) {
    (c.0.clamp(lo, hi), clamp_lanes(c.1, lo, hi))
}

#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn clamp_lanes<L: Lanes>(v: L, lo: f32, hi: f32) -> L {
    v.fast_max(L::splat(lo)).fast_min(L::splat(hi))
}

/// The final clamp: [0, 1] with `GL_CLAMP_VERTEX_COLOR`, else saturation at ±`f32::MAX`
/// (the reference's rule), so that finite input never gives an infinite color.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn clamp_or_saturate<L: Lanes>(c: (V3<L>, L), clamp: bool) -> (V3<L>, L) {
    if clamp {
        limit(c, 0.0, 1.0)
    } else {
        limit(c, f32::MIN, f32::MAX)
    }
}

/// 0 in the lanes where every component of `a` and `b` is finite, NaN elsewhere: x·0 is ±0
/// for finite x and NaN for an infinity or a NaN, fused into one sum.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn finite_sum<L: Lanes>(a: V3<L>, b: V3<L>) -> L {
    let zero = L::splat(0.0);
    // Loops, not closures: the kernel's code must inline into the backends'
    // `#[target_feature]` entry points, and a closure is a function of its own that LLVM
    // may leave out of line, compiled without the backend's instructions.
    let mut sum = a.x * zero;
    for x in [a.y, a.z, b.x, b.y, b.z] {
        sum = x.mul_add(zero, sum);
    }
    sum
}

/// All-ones in the lanes where every component of `a` and `b` is finite.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
pub(crate) fn finite_vectors<L: Lanes>(a: V3<L>, b: V3<L>) -> L {
    finite_sum(a, b).simd_eq(L::splat(0.0))
}

/// All-ones in lanes whose position and normal (and, when it is used, color) are finite,
/// by the fused sum of [`finite_sum`]. `known` is that mask for the position and normal
/// when the caller has it already (the front end tests the object-space input, which its
/// saturated eye coordinates no longer show), so that only the color is tested here.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn finite_input<L: Lanes>(p: &Points<L>, color_matters: bool, known: Option<L>) -> L {
    let zero = L::splat(0.0);
    let mut sum = match known {
        Some(_) => zero,
        None => finite_sum(p.position, p.normal),
    };
    if color_matters {
        for x in [p.rgb.x, p.rgb.y, p.rgb.z, p.alpha] {
            sum = x.mul_add(zero, sum);
        }
    }
    match known {
        Some(mask) if !color_matters => mask,
        Some(mask) => mask & sum.simd_eq(zero),
        None => sum.simd_eq(zero),
    }
}

impl<L: Lanes> Accumulate<L> {
    fn new(separate_specular: bool) -> Self {
        let zero = splat3(Vec3::ZERO);
        Self {
            separate_specular,
            primary: [zero; 2],
            secondary: [zero; 2],
            alpha: [L::splat(0.0); 2],
        }
    }

    /// The face's colors; lanes outside `finite` (non-finite input) are NaN in every channel.
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn finish(&self, face: usize, clamp: bool, finite: L) -> FaceOut<L> {
        let primary = clamp_or_saturate((self.primary[face], self.alpha[face]), clamp);
        let secondary = clamp_or_saturate((self.secondary[face], L::splat(0.0)), clamp);
        let color = if self.separate_specular {
            clamp_or_saturate((primary.0.add(secondary.0), primary.1), clamp)
        } else {
            primary
        };
        // After the clamps, so that NaN does not depend on how min/max treat it.
        FaceOut {
            primary: poison(finite, primary),
            secondary: poison(finite, secondary),
            color: poison(finite, color),
        }
    }
}

/// `c` where `finite` is set, NaN in every channel elsewhere.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn poison<L: Lanes>(finite: L, (rgb, a): (V3<L>, L)) -> (V3<L>, L) {
    let nan = L::splat(f32::NAN);
    (
        V3 {
            x: finite.select(rgb.x, nan),
            y: finite.select(rgb.y, nan),
            z: finite.select(rgb.z, nan),
        },
        finite.select(a, nan),
    )
}

/// Batch `k` of a color in lanes.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn color_batch<L: Lanes>((rgb, a): (V3<L>, L), k: usize) -> ColorX8 {
    ColorX8 {
        r: rgb.x.batch(k),
        g: rgb.y.batch(k),
        b: rgb.z.batch(k),
        a: a.batch(k),
    }
}

impl<L: Lanes> FaceOut<L> {
    /// Batch `k`'s colors.
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn batch(&self, k: usize) -> FaceColorsX8 {
        FaceColorsX8 {
            primary: color_batch(self.primary, k),
            secondary: color_batch(self.secondary, k),
            color: color_batch(self.color, k),
        }
    }
}

/// The test path's sink: every term of every lane of the first batch, in the reference's
/// layout.
struct Record {
    /// Each light's terms with its index: the kernel visits the lights by kind, not in order.
    faces: [Vec<(usize, [LightTerms; 8])>; 2],
    base: [(Vec3, f32); 2 * 8],
}

/// Lane `i` of the first batch of `v`.
fn lane<L: Lanes>(v: L, i: usize) -> f32 {
    v.batch(0).as_array()[i]
}

impl<L: Lanes> Sink<L> for Record {
    fn base(&mut self, face: usize, rgb: V3<L>, alpha: L) {
        for i in 0..8 {
            self.base[face * 8 + i] = (
                Vec3::new(lane(rgb.x, i), lane(rgb.y, i), lane(rgb.z, i)),
                lane(alpha, i),
            );
        }
    }

    fn light(&mut self, face: usize, index: usize, t: &LightLanes<L>) {
        let rgb = |k: L, c: &V3<L>, i: usize| {
            lane(k, i) * Vec3::new(lane(c.x, i), lane(c.y, i), lane(c.z, i))
        };
        self.faces[face].push((
            index,
            core::array::from_fn(|i| LightTerms {
                attenuation: lane(t.attenuation, i),
                spot: lane(t.spot, i),
                specular_gate: lane(t.gate & L::splat(1.0), i),
                n_dot_vp: lane(t.n_dot_vp, i),
                n_dot_h: lane(t.n_dot_h, i),
                ambient: rgb(t.ambient_coefficient, &t.ambient_product, i),
                diffuse: rgb(t.diffuse_coefficient, &t.diffuse_product, i),
                specular: rgb(t.specular_coefficient, &t.specular_product, i),
                n_dot_vp_signed: lane(t.n_dot_vp_signed, i),
                spot_cone_margin: lane(t.spot_cone_margin, i),
                half_length: lane(t.half_length, i),
            }),
        ));
    }
}

/// `v / |v|` in every lane, or zero where |v|² is not a normal, finite f32 (the reference
/// path's rule). Also returns |v|² and 1/|v| (0 where the vector was treated as zero).
/// A vector with an infinite component gives NaN (∞ · 0), not zero: callers whose vector
/// can overflow mask the result (see `positional_geometry`).
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
pub(crate) fn normalize_or_zero<L: Lanes>(v: V3<L>) -> (V3<L>, L, L) {
    let len2 = v.dot(v);
    let normal = len2.simd_ge(L::splat(f32::MIN_POSITIVE)) & len2.simd_le(L::splat(f32::MAX));
    let inv = math::rsqrt(len2) & normal;
    (v.scale(inv), len2, inv)
}

/// What a light's position makes of a point: VP, attenuation, spot factor and the halfway
/// vector, plus the diagnostics the step-function tests need.
struct Geometry<L> {
    vp: V3<L>,
    attenuation: L,
    spot: L,
    /// The halfway vector, unit length unless `h_scale` is given: then ĥ = h · h_scale,
    /// which the kernel applies to n·h (one multiply instead of three).
    h: V3<L>,
    h_scale: Option<L>,
    spot_cone_margin: L,
    half_length: L,
}

/// The geometry of a directional light: VP, the spot factor and (with an infinite viewer)
/// ĥ are the prepared constants; only a local viewer's halfway vector is per point.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn directional_geometry<L: Lanes>(
    vp: Vec3,
    h_infinite: Vec3,
    half_length: f32,
    spot: f32,
    spot_cone_margin: f32,
    toward_eye: Option<V3<L>>,
) -> Geometry<L> {
    let vp_lanes = splat3(vp);
    let (h, h_scale, half_length) = match toward_eye {
        Some(e) => {
            let (h, len2, inv) = halfway(vp_lanes, e);
            (h, Some(inv), len2.sqrt())
        }
        None => (splat3(h_infinite), None, L::splat(half_length)),
    };
    Geometry {
        vp: vp_lanes,
        attenuation: L::splat(1.0),
        spot: L::splat(spot),
        h,
        h_scale,
        spot_cone_margin: L::splat(spot_cone_margin),
        half_length,
    }
}

/// The geometry of a positional light at `position`, for points at `v`.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn positional_geometry<L: Lanes>(
    position: Vec3,
    attenuation: &Attenuation,
    cone: &Option<Cone>,
    v: V3<L>,
    toward_eye: Option<V3<L>>,
) -> Geometry<L> {
    let to_light = splat3(position).sub(v);
    let (vp, len2, inv) = normalize_or_zero(to_light);
    let max = L::splat(f32::MAX);
    // P - V overflows to infinity for far-apart finite points (or a light whose
    // xyz / w overflowed): mask the unit vector so that it is zero, not ∞ · 0 = NaN.
    let in_range = len2.simd_le(max);
    let vp = V3 {
        x: vp.x & in_range,
        y: vp.y & in_range,
        z: vp.z & in_range,
    };
    let attenuation = match *attenuation {
        Attenuation::Constant(a) => L::splat(a),
        Attenuation::Distance { k0, k1, k2 } => {
            // The correctly rounded sqrt, as the reference takes it, also where |v|²
            // is subnormal (|len2 · inv| would be 0 there); it saturates like d².
            let d = len2.sqrt().fast_min(max);
            let d2 = len2.fast_min(max);
            let denominator = L::splat(k2).mul_add(d2, L::splat(k1).mul_add(d, L::splat(k0)));
            // Attenuations below FLUSH_LIMIT (a denominator above 2^63) are flushed
            // to 0, so the reciprocal never sees a denominator it would turn
            // into a subnormal.
            let flush = L::splat(1.0 / FLUSH_LIMIT);
            let kept = denominator.simd_le(flush);
            let denominator = denominator
                .fast_max(L::splat(1.0 / FACTOR_LIMIT))
                .fast_min(flush);
            math::recip(denominator) & kept
        }
    };
    let (spot, spot_cone_margin) = match cone {
        None => (L::splat(1.0), L::splat(f32::INFINITY)),
        Some(cone) => {
            // The cone test compares u = (-(P - V)).ŝ with cos·|P - V| instead of
            // t = u/|P - V| with cos: the correctly rounded sqrt keeps the exact cases
            // exact (a point on the axis of a 0° cone, t = 0 at 90°), which the
            // rsqrt estimate in t would miss by an ulp. A point at the light (VP = 0)
            // takes the reference's t = 0.
            let u = -to_light.dot(splat3(cone.direction));
            let t = u * inv;
            let cos = L::splat(cone.cos_cutoff);
            let cos_d = cos * len2.sqrt();
            let at_light = inv.simd_eq(L::splat(0.0));
            let inside = at_light.select(cos.simd_le(L::splat(0.0)), u.simd_ge(cos_d));
            let margin = at_light.select(-cos, (u - cos_d) * inv);
            let power = cone.exponent.pow_cosine(t);
            (power & inside, margin)
        }
    };
    let (h, hlen2, inv) = halfway(vp, toward_eye.unwrap_or(splat3(Vec3::Z)));
    Geometry {
        vp,
        attenuation,
        spot,
        h,
        h_scale: Some(inv),
        spot_cone_margin,
        half_length: hlen2.sqrt(),
    }
}

/// The halfway vector VP + e (not normalized), |VP + e|² and 1/|VP + e| (0 where it is
/// treated as zero, see [`normalize_or_zero`]). VP and e are unit or zero vectors, so
/// |VP + e|² <= 4 needs no overflow test.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn halfway<L: Lanes>(vp: V3<L>, e: V3<L>) -> (V3<L>, L, L) {
    let h = vp.add(e);
    let len2 = h.dot(h);
    let normal = len2.simd_ge(L::splat(f32::MIN_POSITIVE));
    (h, len2, math::rsqrt(len2) & normal)
}

/// A per-point color product saturated to ±`FACTOR_LIMIT`, as the reference's are.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn saturate_product<L: Lanes>(c: V3<L>) -> V3<L> {
    c.clamp(-FACTOR_LIMIT, FACTOR_LIMIT)
}

/// The material × light products of `light` for face `f` (ambient, diffuse, specular):
/// precomputed constants, or built per lane from the point colors for a property that
/// color material tracks. `COLOR_MATERIAL = false` compiles the tracking out entirely.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn products<L: Lanes, const COLOR_MATERIAL: bool>(
    face: &PreparedFace,
    f: usize,
    light: &PreparedLight,
    rgb: V3<L>,
) -> [V3<L>; 3] {
    // Written out rather than with array::from_fn or a closure (see `finite_input`).
    [
        product::<L, COLOR_MATERIAL>(face, f, light, rgb, 0),
        product::<L, COLOR_MATERIAL>(face, f, light, rgb, 1),
        product::<L, COLOR_MATERIAL>(face, f, light, rgb, 2),
    ]
}

/// Product `k` (ambient, diffuse, specular) of [`products`].
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn product<L: Lanes, const COLOR_MATERIAL: bool>(
    face: &PreparedFace,
    f: usize,
    light: &PreparedLight,
    rgb: V3<L>,
    k: usize,
) -> V3<L> {
    if COLOR_MATERIAL && face.tracked[k] {
        let c = light.color[k];
        saturate_product(V3 {
            x: rgb.x * L::splat(c.x),
            y: rgb.y * L::splat(c.y),
            z: rgb.z * L::splat(c.z),
        })
    } else {
        splat3(light.products[f][k])
    }
}

/// The face's emission + scene ambient and alpha, with color material applied.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn base<L: Lanes>(face: &PreparedFace, rgb: V3<L>, alpha: L) -> (V3<L>, L) {
    let material_alpha = L::splat(face.material.diffuse.w);
    match face.tracks {
        None | Some(ColorMaterialMode::Specular) => (splat3(face.base), material_alpha),
        Some(ColorMaterialMode::Emission) => {
            (rgb.add(splat3(face.ambient_times_scene)), material_alpha)
        }
        Some(ColorMaterialMode::Ambient) => (emission_plus(face, rgb), material_alpha),
        Some(ColorMaterialMode::Diffuse) => (splat3(face.base), alpha),
        Some(ColorMaterialMode::AmbientAndDiffuse) => (emission_plus(face, rgb), alpha),
    }
}

/// emission + rgb · scene ambient, with the reference's rounding (product, then sum).
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn emission_plus<L: Lanes>(face: &PreparedFace, rgb: V3<L>) -> V3<L> {
    splat3(face.emission).add(saturate_product(V3 {
        x: rgb.x * L::splat(face.scene_ambient.x),
        y: rgb.y * L::splat(face.scene_ambient.y),
        z: rgb.z * L::splat(face.scene_ambient.z),
    }))
}

/// What both faces' passes of one light read: its geometry, att·spot and the front
/// face's dot products.
struct FaceLight<'a, L> {
    index: usize,
    light: &'a PreparedLight,
    g: &'a Geometry<L>,
    /// n⊙VP and n⊙ĥ for the front face (the back face negates them).
    n_dot_vp: L,
    n_dot_h: L,
    /// att·spot.
    scale: L,
}

impl Prepared {
    /// The kernel: lights one group of points, handing every term to `sink`. `FACES` (1, or
    /// 2 with two-sided lighting) is a constant and each face of a light is a call of its
    /// own, so the face index is a constant and the sink's per-face accumulators stay in
    /// registers; `COLOR_MATERIAL` compiles the per-point material products out of the
    /// common case.
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    pub(crate) fn run<L: Lanes, S: Sink<L>, const FACES: usize, const COLOR_MATERIAL: bool>(
        &self,
        p: &Points<L>,
        sink: &mut S,
    ) {
        let v = p.position;
        let n = if self.normalize {
            normalize_or_zero(p.normal).0
        } else {
            p.normal
        };
        for f in 0..FACES {
            let (rgb, alpha) = base(&self.faces[f], p.rgb, p.alpha);
            sink.base(f, rgb, alpha);
        }
        let toward_eye = if self.local_viewer {
            Some(normalize_or_zero(splat3(Vec3::ZERO).sub(v)).0)
        } else {
            None
        };
        // Positional lights first, then directional ones, each kind in a loop of its own:
        // the second loop's body has no positional code, so the points' positions are dead
        // there and free their registers (16 on `avx2` cannot hold a pair of batches'
        // positions, normals and sums), and neither loop branches on the light's kind.
        for (index, light) in self.lights.iter().enumerate() {
            if let LightGeometry::Positional {
                position,
                attenuation,
                cone,
            } = &light.geometry
            {
                let g = positional_geometry(*position, attenuation, cone, v, toward_eye);
                self.light::<L, S, FACES, COLOR_MATERIAL>(index, light, &g, n, p, sink);
            }
        }
        for (index, light) in self.lights.iter().enumerate() {
            if let LightGeometry::Directional {
                vp,
                h_infinite,
                half_length,
                spot,
                spot_cone_margin,
            } = &light.geometry
            {
                let g = directional_geometry(
                    *vp,
                    *h_infinite,
                    *half_length,
                    *spot,
                    *spot_cone_margin,
                    toward_eye,
                );
                self.light::<L, S, FACES, COLOR_MATERIAL>(index, light, &g, n, p, sink);
            }
        }
    }

    /// Light `index`'s terms, both faces, from its geometry at the points.
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn light<L: Lanes, S: Sink<L>, const FACES: usize, const COLOR_MATERIAL: bool>(
        &self,
        index: usize,
        light: &PreparedLight,
        g: &Geometry<L>,
        n: V3<L>,
        p: &Points<L>,
        sink: &mut S,
    ) {
        let n_dot_vp_front = n.dot(g.vp);
        let n_dot_h_front = match g.h_scale {
            Some(scale) => n.dot(g.h) * scale,
            None => n.dot(g.h),
        };
        let scale = g.attenuation * g.spot;
        // A call per face, not a loop over 0..FACES: LLVM left that loop rolled (its body
        // is large), so two-sided lighting kept the accumulators in memory, indexed at
        // run time, and issued a third more instructions per point.
        let front = FaceLight {
            index,
            light,
            g,
            n_dot_vp: n_dot_vp_front,
            n_dot_h: n_dot_h_front,
            scale,
        };
        self.light_face::<L, S, COLOR_MATERIAL>(0, &front, p, sink);
        if FACES == 2 {
            self.light_face::<L, S, COLOR_MATERIAL>(1, &front, p, sink);
        }
    }

    /// One light's terms for face `f` (0 front, 1 back), handed to `sink`.
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn light_face<L: Lanes, S: Sink<L>, const COLOR_MATERIAL: bool>(
        &self,
        f: usize,
        t: &FaceLight<'_, L>,
        p: &Points<L>,
        sink: &mut S,
    ) {
        let (g, light, index) = (t.g, t.light, t.index);
        let face = &self.faces[f];
        // The back face lights -n: both dot products change sign.
        let (n_dot_vp_signed, n_dot_h_signed) = if f == 0 {
            (t.n_dot_vp, t.n_dot_h)
        } else {
            (-t.n_dot_vp, -t.n_dot_h)
        };
        let zero = L::splat(0.0);
        let gate = n_dot_vp_signed.simd_gt(zero);
        let n_dot_vp = n_dot_vp_signed
            .fast_max(zero)
            .fast_min(L::splat(FACTOR_LIMIT));
        let n_dot_h = n_dot_h_signed.fast_max(zero);
        let specular_factor = face.shininess.pow(n_dot_h) & gate;
        let [ambient_product, diffuse_product, specular_product] =
            products::<L, COLOR_MATERIAL>(face, f, light, p.rgb);
        sink.light(
            f,
            index,
            &LightLanes {
                attenuation: g.attenuation,
                spot: g.spot,
                gate,
                n_dot_vp,
                n_dot_h,
                ambient_coefficient: t.scale,
                diffuse_coefficient: t.scale * n_dot_vp,
                specular_coefficient: t.scale * specular_factor,
                specular_factor,
                ambient_product,
                diffuse_product,
                specular_product,
                n_dot_vp_signed,
                spot_cone_margin: g.spot_cone_margin,
                half_length: g.half_length,
            },
        );
    }

    /// The accumulated colors of one group of points, all faces. Inlined into the driver
    /// pass, so unread colors are never stored: left a call, it would be compiled without
    /// the backend's target features and run every lane operation as a call (60x slower,
    /// measured). The inlining depends only on this crate's own opt-level: every caller
    /// of the kernel is compiled here, so a user's build settings never reach it.
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn accumulate<L: Lanes, const FACES: usize, const COLOR_MATERIAL: bool>(
        &self,
        p: &Points<L>,
        finite_geometry: Option<L>,
    ) -> [FaceOut<L>; 2] {
        let mut acc = Accumulate::new(self.separate_specular);
        self.run::<L, _, FACES, COLOR_MATERIAL>(p, &mut acc);
        let finite = finite_input(p, COLOR_MATERIAL, finite_geometry);
        [
            acc.finish(0, self.clamp_vertex_color, finite),
            acc.finish(FACES - 1, self.clamp_vertex_color, finite),
        ]
    }

    /// Lights a group of points (`L::BATCHES` batches) in one pass of the kernel,
    /// interleaving their dependency chains (see `kernel::lanes`), and hands the colors to
    /// `emit`; each batch gets bit-for-bit what the backend's smallest unit gives it alone.
    /// Inlined into each driver, so the colors an output does not read are never stored.
    ///
    /// `finite_geometry` is the mask of the lanes whose position and normal count as finite
    /// when the caller decides it (the front end: its object-space input); `None` has the
    /// kernel test `p`'s. `light_back` says whether `emit` reads the back face's colors:
    /// without it a two-sided state lights the front face alone, and the back colors `emit`
    /// sees are zero, so only a caller that stores none may pass `false`.
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    pub(crate) fn shade_group<L: Lanes>(
        &self,
        p: &Points<L>,
        finite_geometry: Option<L>,
        light_back: bool,
        mut emit: impl Emit,
    ) {
        let f = finite_geometry;
        let two_sided = self.two_sided && light_back;
        let [front, back] = match (two_sided, self.color_material) {
            (true, true) => self.accumulate::<_, 2, true>(p, f),
            (true, false) => self.accumulate::<_, 2, false>(p, f),
            (false, true) => self.accumulate::<_, 1, true>(p, f),
            (false, false) => self.accumulate::<_, 1, false>(p, f),
        };
        emit.emit(&GroupColors {
            front,
            back,
            two_sided,
        });
    }

    /// The per-term breakdown of one batch, lane by lane, computed by the same kernel code
    /// as its colors (run on `L`, the batch in every batch of it). It allocates.
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    pub(crate) fn terms<L: Lanes>(&self, batch: &PointBatch) -> [Terms; 8] {
        let mut rec = Record {
            faces: [Vec::new(), Vec::new()],
            base: [(Vec3::ZERO, 0.0); 16],
        };
        let batches = [*batch; backend::MAX_GROUP_BATCHES];
        let p = Points::<L>::from_batches(&batches[..L::BATCHES]);
        match self.two_sided {
            true => self.run::<_, _, 2, true>(&p, &mut rec),
            false => self.run::<_, _, 1, true>(&p, &mut rec),
        }
        for face in &mut rec.faces {
            face.sort_by_key(|(index, _)| *index);
        }
        let face = |f: usize, i: usize| FaceTerms {
            base: rec.base[f * 8 + i].0,
            alpha: rec.base[f * 8 + i].1,
            lights: rec.faces[f].iter().map(|(_, l)| l[i]).collect(),
        };
        core::array::from_fn(|i| Terms {
            front: face(0, i),
            back: self.two_sided.then(|| face(1, i)),
            separate_specular: self.separate_specular,
            clamp_vertex_color: self.clamp_vertex_color,
        })
    }
}
