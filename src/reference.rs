//! The scalar reference path: the crate's definition of correct.
//!
//! A direct, one-point-at-a-time transcription of the OpenGL lighting equation in plain
//! `f32` with glam (except the two bases of powers, t and n·ĥ, which it rounds once from
//! f64: see the decided behaviour below), written to be read next to the specification
//! rather than to be fast.
//! It shares no math with the SIMD kernel, so that testing one against the other proves
//! something. [`terms`] returns every term of the equation separately ([`Terms`]);
//! [`shade`] is exactly [`Terms::colors`] of those terms (for finite input).
//!
//! For a point at eye-space position V with normal n, each face computes
//!
//! ```text
//! c = e_cm + a_cm*a_cs + sum_i att_i * spot_i * [a_cm*a_cli + (n.VP_i) d_cm*d_cli
//!                                                + f_i (n.h_i)^s_rm s_cm*s_cli]
//! ```
//!
//! # Decided behaviour
//!
//! Where the specification is silent or undefined, this crate decides as follows (every
//! rule is covered by a test in `tests/golden.rs`):
//!
//! - **0^0 = 1** for both the spot exponent and the shininess (IEEE `powf`, as Mesa's
//!   shader path does). A light with shininess 0 gives its full specular wherever
//!   n.VP > 0.
//! - **The f_i gate is strict**: f_i = 1 only when n.VP > 0, so a grazing light
//!   (n.VP = 0) gives no specular.
//! - **The spot cone includes its boundary**: with t = (-VP).s_hat (unclamped, s_hat the
//!   normalized spot direction) the light is inside when t >= cos(cutoff), with cos(90°)
//!   taken as exactly 0, so a 90° cutoff lights exactly the front half-space. Inside, the
//!   factor is max(t, 0)^exponent. The cone applies to directional lights too.
//! - **The cosines under a power are rounded once**: t = (-s_hat).VP and n.h_hat are
//!   computed in f64 from the f32 vectors (P - V or a directional light's xyz, s_hat; n and
//!   h = VP + e) and rounded to f32 once, so each is the nearest f32 to the exact value for
//!   those vectors, and t^exponent or (n.h_hat)^shininess near 1 carries no error of the
//!   reference's own into a comparison.
//! - **Homogeneous light positions**: w != 0 positions are divided by w; w = 0 lights have
//!   no attenuation (att = 1).
//! - **Zero vectors normalize to zero**: a vector whose squared length is below
//!   `f32::MIN_POSITIVE` (|v| < 1.1e-19), or overflows f32 (|v| > 1.8e19), normalizes to
//!   the zero vector. So a point exactly at a light has VP = 0 (ambient only, and
//!   h = VP_e for the halfway vector), and finite input never yields NaN.
//! - **Distances saturate**: d and d² enter the attenuation clamped to `f32::MAX`, and the
//!   attenuation denominator is clamped below at 1 / [`FACTOR_LIMIT`], so a point at a
//!   light with k0 = 0 gets the large finite attenuation 2⁴⁰ instead of an infinity.
//! - **Factors saturate at [`FACTOR_LIMIT`]** (2⁴⁰ ≈ 1.1e12): the attenuation (above),
//!   n⊙VP and the specular power (n⊙ĥ)^shininess (which exceed 1 for a non-unit normal),
//!   and every color product (material × light, material ambient × scene ambient, to
//!   ±2⁴⁰). So each term is below 2¹²⁰ in magnitude and finite, no sum can be
//!   ∞ − ∞, and finite input always gives finite colors: without clamping, a sum that
//!   overflows saturates at ±`f32::MAX`. No realistic scene comes near these limits (a
//!   normal 1.2 long raised to shininess 128 gives 1.3e10).
//! - **Tiny factors may be flushed** (this path never does): an implementation may take
//!   an attenuation, a spot factor or a specular power below [`FLUSH_LIMIT`] (2⁻⁶³ ≈
//!   1.1e-19) as exactly 0. The SIMD kernel does, so that no product of two factors is
//!   ever a subnormal number (each costs a ~100-cycle microcode assist on x86 cores).
//!   The change to a term is below 2⁻⁶³ times the product of its other factors: below
//!   1.1e-19 in any scene whose colors, attenuation and normal length are at most 1.
//! - **Non-finite input gives NaN**: a point whose position or normal (or, with color
//!   material, color) holds a NaN or an infinity gets NaN in every channel of every color
//!   [`shade`] returns, clamped or not (its [`terms`] are unspecified). In the slice
//!   drivers' 8-bit output a NaN channel is 0. Other points are never affected.
//! - **Normals are used as given** unless `normalize` (GL_NORMALIZE) is set: a non-unit
//!   normal scales diffuse by |n| and specular by |n|^shininess.
//! - **Attenuation and spot scale the per-light ambient too**; emission and scene ambient
//!   never.
//! - **No term is clamped**, only the final primary and secondary sums (when
//!   `clamp_vertex_color` is on); negative colors subtract.
//! - **Alpha** is the diffuse alpha of the face's material (after color material); the
//!   secondary color's alpha is 0.
//! - **Two-sided lighting** computes the back face with the back material and -n in every
//!   term; which face a polygon shows is decided later, at rasterization.
//! - **Color material** replaces the tracked property of the tracked face(s) by the point's
//!   color; a point without a color has OpenGL's initial current color, (1, 1, 1, 1).

use crate::state::{Light, LightingState, Material};
use glam::{Vec3, Vec4, Vec4Swizzles};

/// The colors of one face, as the lighting stage outputs them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaceColors {
    /// The primary color c_pri (alpha = the material's diffuse alpha).
    pub primary: Vec4,
    /// The secondary color c_sec: the specular sum with `GL_SEPARATE_SPECULAR_COLOR`, else
    /// zero. Its alpha is 0.
    pub secondary: Vec4,
    /// OpenGL's color sum, what a pixel would show: RGB = primary + secondary, alpha = the
    /// primary's alpha, clamped to [0, 1] when `clamp_vertex_color` is on.
    pub color: Vec4,
}

/// The lit result for one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shaded {
    /// The front face (front material, +n). Also the color of points and lines.
    pub front: FaceColors,
    /// The back face (back material, -n), present only with two-sided lighting.
    pub back: Option<FaceColors>,
}

/// Every quantity of one light's term for one face, as the equation defines it.
///
/// The three colors are already multiplied by attenuation and spot factor, so a face's
/// color is its `base` plus the sum of these, then clamped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightTerms {
    /// att_i: 1 / (k0 + k1 d + k2 d²) for a positional light (at most [`FACTOR_LIMIT`]), 1
    /// for a directional one.
    pub attenuation: f32,
    /// spot_i: 1 with cutoff 180, else max(t, 0)^exponent inside the cone and 0 outside.
    pub spot: f32,
    /// f_i: 1 when n.VP > 0, else 0.
    pub specular_gate: f32,
    /// n⊙VP = max(n.VP, 0), saturated at [`FACTOR_LIMIT`].
    pub n_dot_vp: f32,
    /// n⊙ĥ = max(n.ĥ, 0).
    pub n_dot_h: f32,
    /// att·spot·a_cm·a_cli.
    pub ambient: Vec3,
    /// att·spot·(n⊙VP)·d_cm·d_cli.
    pub diffuse: Vec3,
    /// att·spot·f_i·(n⊙ĥ)^s_rm·s_cm·s_cli, the power saturated at [`FACTOR_LIMIT`].
    pub specular: Vec3,
    /// n.VP before clamping: where it is near 0 the f_i gate is a step function.
    pub n_dot_vp_signed: f32,
    /// t - cos(cutoff) for a spotlight (the cone test passes when it is >= 0), `f32::INFINITY`
    /// when the cutoff is 180.
    pub spot_cone_margin: f32,
    /// |h| before normalization: near 0 the halfway direction is ill-conditioned.
    pub half_length: f32,
}

/// All terms of one face.
#[derive(Clone, Debug, PartialEq)]
pub struct FaceTerms {
    /// e_cm + a_cm·a_cs: emission plus scene ambient.
    pub base: Vec3,
    /// The face's alpha: its material's diffuse alpha.
    pub alpha: f32,
    /// One entry per enabled light, in order.
    pub lights: Vec<LightTerms>,
}

/// The per-term breakdown of one point: what [`shade`] sums.
#[derive(Clone, Debug, PartialEq)]
pub struct Terms {
    /// The front face.
    pub front: FaceTerms,
    /// The back face, with two-sided lighting.
    pub back: Option<FaceTerms>,
    /// Whether specular goes to the secondary color (`GL_SEPARATE_SPECULAR_COLOR`).
    pub separate_specular: bool,
    /// Whether the sums are clamped to [0, 1] (`GL_CLAMP_VERTEX_COLOR`).
    pub clamp_vertex_color: bool,
}

impl FaceTerms {
    /// Sums the terms into the face's colors, with the given color control and clamping.
    pub fn colors(&self, separate_specular: bool, clamp_vertex_color: bool) -> FaceColors {
        let mut primary = self.base;
        let mut secondary = Vec3::ZERO;
        for l in &self.lights {
            primary += l.ambient + l.diffuse;
            if separate_specular {
                secondary += l.specular;
            } else {
                primary += l.specular;
            }
        }
        let mut primary = primary.extend(self.alpha);
        let mut secondary = secondary.extend(0.0);
        // Unclamped sums saturate rather than overflow (see the module docs).
        let limit = |c: Vec4| {
            if clamp_vertex_color {
                c.clamp(Vec4::ZERO, Vec4::ONE)
            } else {
                saturate_sum(c)
            }
        };
        primary = limit(primary);
        secondary = limit(secondary);
        let color = limit((primary.xyz() + secondary.xyz()).extend(primary.w));
        FaceColors {
            primary,
            secondary,
            color,
        }
    }
}

impl Terms {
    /// The lit colors these terms add up to.
    pub fn colors(&self) -> Shaded {
        let face = |t: &FaceTerms| t.colors(self.separate_specular, self.clamp_vertex_color);
        Shaded {
            front: face(&self.front),
            back: self.back.as_ref().map(face),
        }
    }
}

/// OpenGL's initial current color, used for color material when a point has no color.
pub const DEFAULT_COLOR: Vec4 = Vec4::ONE;

/// Where the equation's factors saturate (see the module docs): 2⁴⁰ ≈ 1.1e12. The
/// attenuation, n⊙VP and the specular power never exceed it, nor a color product its
/// magnitude, so every term stays below 2¹²⁰ and finite.
pub const FACTOR_LIMIT: f32 = 1_099_511_627_776.0;

/// The flush limit, 2⁻⁶³ ≈ 1.08e-19: an implementation may take an attenuation, spot
/// factor or specular power below it as 0 (see the module docs). It is the largest power of
/// two whose square, 2⁻¹²⁶, is still a normal f32, so the product of two factors that were
/// not flushed is never subnormal.
pub const FLUSH_LIMIT: f32 = 1.0 / 9_223_372_036_854_775_808.0;

/// A color product saturated to ±[`FACTOR_LIMIT`] (it may have overflowed to ±∞).
pub(crate) fn saturate_product(c: Vec3) -> Vec3 {
    c.clamp(Vec3::splat(-FACTOR_LIMIT), Vec3::splat(FACTOR_LIMIT))
}

/// A final, unclamped sum saturated to ±`f32::MAX` (it may have overflowed to ±∞).
fn saturate_sum(c: Vec4) -> Vec4 {
    c.clamp(Vec4::splat(f32::MIN), Vec4::splat(f32::MAX))
}

/// Lights one point (eye-space `position` and `normal`) with `state`.
///
/// The state is taken as valid ([`LightingState::validate`]); an invalid one gives
/// meaningless colors but never panics. Color material, if enabled, tracks
/// [`DEFAULT_COLOR`]; use [`shade_colored`] to give the point a color.
pub fn shade(state: &LightingState, position: Vec3, normal: Vec3) -> Shaded {
    shade_colored(state, position, normal, DEFAULT_COLOR)
}

/// Like [`shade`], with the point's current color for `GL_COLOR_MATERIAL`.
pub fn shade_colored(state: &LightingState, position: Vec3, normal: Vec3, color: Vec4) -> Shaded {
    let color_matters = state.color_material.is_some();
    if !(position.is_finite() && normal.is_finite() && (color.is_finite() || !color_matters)) {
        let nan = FaceColors {
            primary: Vec4::NAN,
            secondary: Vec4::NAN,
            color: Vec4::NAN,
        };
        return Shaded {
            front: nan,
            back: state.light_model.two_side.then_some(nan),
        };
    }
    terms_colored(state, position, normal, color).colors()
}

/// The per-term breakdown of [`shade`] (for finite input: a point with a non-finite position,
/// normal or tracked color has unspecified terms).
pub fn terms(state: &LightingState, position: Vec3, normal: Vec3) -> Terms {
    terms_colored(state, position, normal, DEFAULT_COLOR)
}

/// The per-term breakdown of [`shade_colored`].
pub fn terms_colored(state: &LightingState, position: Vec3, normal: Vec3, color: Vec4) -> Terms {
    let normal = if state.normalize {
        normalize_or_zero(normal)
    } else {
        normal
    };
    let material = |front: bool| {
        let m = if front { &state.material } else { state.back() };
        match &state.color_material {
            Some(cm) => cm.apply(m, front, color),
            None => *m,
        }
    };
    let front = face_terms(state, &material(true), position, normal);
    let back = state
        .light_model
        .two_side
        .then(|| face_terms(state, &material(false), position, -normal));
    Terms {
        front,
        back,
        separate_specular: state.light_model.separate_specular(),
        clamp_vertex_color: state.clamp_vertex_color,
    }
}

fn face_terms(state: &LightingState, m: &Material, v: Vec3, n: Vec3) -> FaceTerms {
    FaceTerms {
        base: m.emission.xyz()
            + saturate_product(m.ambient.xyz() * state.light_model.ambient.xyz()),
        alpha: m.diffuse.w,
        lights: state
            .lights
            .iter()
            .map(|light| light_terms(state, m, light, v, n))
            .collect(),
    }
}

fn light_terms(state: &LightingState, m: &Material, light: &Light, v: Vec3, n: Vec3) -> LightTerms {
    // VP: the unit vector from the point toward the light, and the attenuation.
    let to_light = if light.position.w != 0.0 {
        light.position.xyz() / light.position.w - v
    } else {
        light.position.xyz()
    };
    let (vp, attenuation) = if light.position.w != 0.0 {
        let d2 = to_light.length_squared();
        let d = d2.sqrt();
        let denominator = light.constant_attenuation
            + light.linear_attenuation * d.min(f32::MAX)
            + light.quadratic_attenuation * d2.min(f32::MAX);
        (
            normalize_or_zero(to_light),
            1.0 / denominator.max(1.0 / FACTOR_LIMIT),
        )
    } else {
        (normalize_or_zero(to_light), 1.0)
    };

    let (spot, spot_cone_margin) = if light.spot_cutoff == 180.0 {
        (1.0, f32::INFINITY)
    } else {
        let t = dot_unit(-normalize_or_zero(light.spot_direction), to_light);
        let margin = t - cos_cutoff(light.spot_cutoff);
        let spot = if margin >= 0.0 {
            t.max(0.0).powf(light.spot_exponent)
        } else {
            0.0
        };
        (spot, margin)
    };

    let n_dot_vp_signed = n.dot(vp);
    let n_dot_vp = n_dot_vp_signed.clamp(0.0, FACTOR_LIMIT);
    let specular_gate = if n_dot_vp_signed > 0.0 { 1.0 } else { 0.0 };

    let toward_eye = if state.light_model.local_viewer {
        normalize_or_zero(-v)
    } else {
        Vec3::Z
    };
    let h = vp + toward_eye;
    let n_dot_h = dot_unit(n, h).max(0.0);
    let specular_coefficient = if specular_gate > 0.0 {
        n_dot_h.powf(m.shininess).min(FACTOR_LIMIT)
    } else {
        0.0
    };

    let scale = attenuation * spot;
    LightTerms {
        attenuation,
        spot,
        specular_gate,
        n_dot_vp,
        n_dot_h,
        ambient: scale * saturate_product(m.ambient.xyz() * light.ambient.xyz()),
        diffuse: (scale * n_dot_vp) * saturate_product(m.diffuse.xyz() * light.diffuse.xyz()),
        specular: (scale * specular_coefficient)
            * saturate_product(m.specular.xyz() * light.specular.xyz()),
        n_dot_vp_signed,
        spot_cone_margin,
        half_length: h.length(),
    }
}

/// cos(cutoff) for a cutoff in degrees, computed in f64 and rounded once, with cos(90°)
/// exactly 0 so that a 90° cone is exactly a half-space: the value the cone test compares
/// t with ([`LightTerms::spot_cone_margin`] is t minus it). The prepared state and the
/// `verify` rules use it too, so state-only constants are bit-identical to the reference's.
#[must_use]
pub fn cos_cutoff(degrees: f32) -> f32 {
    if degrees == 90.0 {
        0.0
    } else {
        f64::from(degrees).to_radians().cos() as f32
    }
}

/// v · (u / |u|), computed in f64 from the f32 vectors and rounded once, or 0 where `u`
/// normalizes to zero ([`normalize_or_zero`]'s rule). The reference takes the two cosines
/// that a power amplifies this way: the spot cosine t = (-ŝ)·VP and n·ĥ.
///
/// So each is within half an ulp of the exact value for those vectors. A float32
/// normalize-then-dot lands up to about 2 ulp (2.4e-7 per unit of |v|) from it, on either
/// side: were the reference to take it so, an implementation as accurate as the reference
/// could differ from it by twice [`UNIT_VECTOR_ERROR`](crate::verify::UNIT_VECTOR_ERROR),
/// and near x = 1 a power x^128 amplifies every ulp of that. Shared with the prepared
/// state, whose directional spot factors must be the reference's.
pub(crate) fn dot_unit(v: Vec3, u: Vec3) -> f32 {
    if !normalizes(u.length_squared()) {
        return 0.0;
    }
    let u = u.as_dvec3();
    (v.as_dvec3().dot(u) / u.length()) as f32
}

/// `v / |v|`, or the zero vector when |v|² is not a normal, finite f32. Shared with the
/// prepared state and the scalar front end, which must normalize state-only vectors exactly
/// as the reference does.
pub(crate) fn normalize_or_zero(v: Vec3) -> Vec3 {
    let len2 = v.length_squared();
    if normalizes(len2) {
        v / len2.sqrt()
    } else {
        Vec3::ZERO
    }
}

/// Whether a vector of squared length `len2` has a direction: `len2` is a normal, finite
/// f32 ([`normalize_or_zero`]'s rule, which the `verify` ranges follow too).
pub(crate) fn normalizes(len2: f32) -> bool {
    (f32::MIN_POSITIVE..=f32::MAX).contains(&len2)
}
