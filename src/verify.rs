//! Verification: compare another implementation's terms or colors with the
//! [`reference`](mod@crate::reference) path under the crate's tolerance rules.
//!
//! The crate's own property tests use this module to compare the SIMD kernel with the
//! reference path; it is public so that fuzz targets and other implementations of the
//! lighting equation (a GPU shader, another crate, a GL driver replaying a scene file) can
//! be held to the same rules. [`compare_terms`] checks one point term by term
//! ([`Terms`]); [`compare_colors`] checks the final colors of many points and returns a
//! [`Report`] with the worst error of every output and channel.
//!
//! # The rules
//!
//! A value `b` agrees with the reference's `a` when
//!
//! ```text
//! |a - b| <= max(RELATIVE_TOLERANCE * max(|a|, |b|), ABSOLUTE_TOLERANCE)
//!          = max(1e-5 * max(|a|, |b|), 1e-6)
//! ```
//!
//! ("1e-5 relative with a 1e-6 absolute floor"), with exactly two kinds of exception, both
//! derived from float32 rounding rather than tuned, and both applied only where the
//! reference's own value says the quantity is sensitive:
//!
//! **1. Rounding of a dot product is relative to its inputs, not its result.** The bases
//! of the equation's powers and its diffuse factor are dot products with unit vectors
//! computed in float32: t = -VP·ŝ (the spot base), n·VP, and n·ĥ (the specular base). Two
//! float32 implementations may compute a unit vector differently by about 2 ulp
//! ([`UNIT_VECTOR_ERROR`] = 2.4e-7), so such a dot product may differ by
//! |n|·[`UNIT_VECTOR_ERROR`] *absolutely*. Every term downstream is then checked against
//! the whole range of values the reference formula takes over that interval of its
//! bases (the formulas are monotone in each base, so the ends suffice), and the 1e-5 /
//! 1e-6 rule applies around that range. For a power x^s with x near |n| this is exactly
//! "x^s may add s·2.4e-7 relative" (float32 rounding of the base amplified by the
//! exponent): (1 + 2.4e-7)^s - 1 ≈ s·2.4e-7. It covers the spot factor (exponent = spot
//! exponent), the specular coefficient (exponent = shininess) and everything downstream of
//! them: the ambient and diffuse terms (scaled by the spot factor), the specular term, and
//! the final colors. For smaller bases it widens like s·2.4e-7·|n|/x, which is what
//! rounding does to a dot product near cancellation; for the diffuse term, which is linear
//! in n·VP, it only matters when att·|d_cm·d_cli|·|n| is large.
//!
//! This applies to every light, including the values a renderer computes once per state
//! (the VP, spot factor and halfway vector of a directional light): the rules do not
//! assume that the other implementation precomputes them as the reference does.
//!
//! **The halfway vector** h = VP + VP_e is the sum of two unit vectors and is
//! ill-conditioned when they nearly cancel (the light opposite the viewer): an error δ
//! across ĥ in either vector turns ĥ = h/|h| by δ/|h|. So n·ĥ and the specular term are
//! checked over the range of ĥ within
//!
//! ```text
//! δĥ = UNIT_VECTOR_ERROR · (1 + k · sqrt(1 - |h|²/4) / |h|)
//! ```
//!
//! with k the number of computed unit vectors in h (1, VP, with an infinite viewer, whose
//! VP_e = (0, 0, 1) is exact; 2 with a local viewer). The 1 is ĥ's own normalization; a
//! unit vector's error along itself (the reciprocal square root's length error, the
//! dominant one) turns h only through its component across ĥ, sin(θ/2) = sqrt(1 - |h|²/4)
//! for vectors θ apart. At the peak of a highlight (|h| = 2) this is exactly the power
//! rule's s·2.4e-7; as |h| -> 0 it grows like k·2.4e-7/|h|. It is continuous
//! and needs no threshold: at |h| = 0 (where the direction is undefined, and the reference
//! takes ĥ = 0) it accepts any n·ĥ in [0, |n|], and at |h| = 1e-3 it still rejects a wrong
//! term. The alternative, accepting anything below some |h|, would either reject correct
//! values just above the threshold or accept wrong ones below it.
//!
//! **2. Step functions.** Three parts of the equation are discontinuous, and a value
//! within rounding of the step may fall on either side in a correct implementation. A
//! disagreement there is accepted, *only* when the reference's own quantity is within
//! [`STEP_EPSILON`] of the step, and only to the extent that the step explains it: the
//! other value must match the reference evaluated on the other side of the step (for the
//! final colors, any combination of the sides of the stepping lights).
//!
//! - the f_i gate (specular on iff n·VP > 0): the reference's
//!   [`LightTerms::n_dot_vp_signed`] within [`STEP_EPSILON`]·max(|n|, 1) of 0 (the step
//!   is in the angle; for a non-unit normal n·VP = |n|·cos θ);
//! - the spot cone (inside iff t >= cos(cutoff)): the reference's
//!   [`LightTerms::spot_cone_margin`] within [`STEP_EPSILON`] of 0;
//! - zero vectors (a vector whose squared length is below `f32::MIN_POSITIVE`, or above
//!   `f32::MAX`, normalizes to zero): the squared length of the point-to-light vector, the
//!   point-to-eye vector (local viewer) or the normal (`GL_NORMALIZE`), computed exactly,
//!   within a factor 1 ± [`ZERO_VECTOR_WINDOW`] of those limits. There the unit vector is
//!   either undefined or a full unit vector, so every quantity of the affected lights (the
//!   halfway-derived ones only, for the eye vector) is accepted. This band is about 1e-19
//!   wide around a light or the eye; the strategies never land in it by chance.
//!
//! Every check reports which rule it used ([`Verdict::Within`] or [`Verdict::AtStep`]), and
//! [`Report::at_step`] counts the values accepted at a step.
//!
//! **3. Flushed factors.** An attenuation, a spot factor or a specular power that may be
//! below [`FLUSH_LIMIT`] (the low end of its range is) may also be exactly 0, and the
//! terms downstream are checked with that factor's range reaching down to 0. It lets an
//! implementation keep subnormal numbers out of its arithmetic (the crate's kernel does).
//!
//! **Final colors.** A color channel is a sum, base + Σ_i terms, then clamped. Each term
//! contributes its range (above) widened by 1e-5 of its magnitude, so under cancellation
//! (negative colors) the relative tolerance applies to the magnitudes summed, as it must
//! for terms that are each within 1e-5. The clamp is applied to the range itself, so the
//! slack of a large unclamped sum does not leak through it: a reference value clamped to
//! exactly 1 gets only the plain rule's 1e-5. The plain 1e-5 / 1e-6 rule between the two
//! final values is always accepted.
//!
//! Non-finite values: an infinite reference value (overflow) is matched only by the same
//! infinity, and NaN never agrees with anything.

use crate::drivers::{AosPoints, ColorOutput, LANES, PointSource};
use crate::kernel::lanes::{BatchColors, PointBatch};
use crate::reference::{
    self, FACTOR_LIMIT, FLUSH_LIMIT, FaceColors, FaceTerms, LightTerms, Terms,
    saturate_product,
};
use crate::state::{Face, Light, LightingState, Material, StateError};
use core::fmt;
use glam::{Vec3, Vec4, Vec4Swizzles};

/// The relative tolerance of every term and final color channel: 1e-5.
pub const RELATIVE_TOLERANCE: f32 = 1e-5;

/// The absolute floor of the tolerance, for values near zero: 1e-6.
pub const ABSOLUTE_TOLERANCE: f32 = 1e-6;

/// How far two float32 implementations' unit vectors may differ, so how far a dot product
/// n·u with one may differ per unit of |n|: 2.4e-7, about 2 ulp at 1 (2⁻²³ = 1.19e-7).
///
/// It is the base error of every power in the equation (t^spot_exponent and
/// (n·ĥ)^shininess), which makes x^s near x = 1 differ by up to s·2.4e-7 relative, and the
/// error of ĥ grows from it like 1/|h| (see the module docs).
///
/// A reciprocal square root refined by one Newton step does not meet it (relative error up
/// to 2.9e-7, always short: at the steepest points, t or n·ĥ = 1 with exponent 128, its
/// base can be 1 - 2⁻²² where a correctly rounded one is 1 + 2⁻²³, 3.6e-7 apart); the
/// crate's kernel takes a second step, which removes the bias, and
/// `tests/kernel_vs_reference.rs` keeps those points as tests.
pub const UNIT_VECTOR_ERROR: f32 = 2.4e-7;

/// How close the reference's quantity must be to a step (the f_i gate, the spot cone) for
/// a disagreement about the side to be accepted: 1e-6.
pub const STEP_EPSILON: f32 = 1e-6;

/// The relative window around `f32::MIN_POSITIVE` and `f32::MAX` in which a squared length
/// counts as at the zero-vector step: 1e-5.
pub const ZERO_VECTOR_WINDOW: f64 = 1e-5;

/// The tolerance between `a` and `b`: max([`RELATIVE_TOLERANCE`]·max(|a|, |b|),
/// [`ABSOLUTE_TOLERANCE`]).
pub fn tolerance(a: f32, b: f32) -> f32 {
    (RELATIVE_TOLERANCE * finite_max(a.abs(), b.abs())).max(ABSOLUTE_TOLERANCE)
}

/// True when `a` and `b` agree under the plain rule (no widening): equal, or
/// |a - b| <= [`tolerance`]`(a, b)`. NaN never agrees.
pub fn within_tolerance(a: f32, b: f32) -> bool {
    a == b || (a - b).abs() <= tolerance(a, b)
}

/// The larger of two magnitudes, ignoring infinities (so that a tolerance stays finite).
fn finite_max(a: f32, b: f32) -> f32 {
    match (a.is_finite(), b.is_finite()) {
        (true, true) => a.max(b),
        (true, false) => a,
        (false, true) => b,
        (false, false) => 0.0,
    }
}

/// A point to light: eye-space position and normal, and the current color that
/// `GL_COLOR_MATERIAL` tracks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    /// Eye-space position V.
    pub position: Vec3,
    /// Eye-space normal n, as given (before `GL_NORMALIZE`).
    pub normal: Vec3,
    /// The current color (OpenGL's initial one is white, [`reference::DEFAULT_COLOR`]).
    pub color: Vec4,
}

impl Point {
    /// A point with OpenGL's initial current color, white.
    pub fn new(position: Vec3, normal: Vec3) -> Self {
        Self {
            position,
            normal,
            color: reference::DEFAULT_COLOR,
        }
    }
}

/// One quantity of [`Terms`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// [`FaceTerms::base`]: emission + scene ambient.
    Base,
    /// [`FaceTerms::alpha`].
    Alpha,
    /// [`LightTerms::attenuation`].
    Attenuation,
    /// [`LightTerms::spot`].
    Spot,
    /// [`LightTerms::specular_gate`] (f_i).
    SpecularGate,
    /// [`LightTerms::n_dot_vp`].
    NDotVp,
    /// [`LightTerms::n_dot_h`].
    NDotH,
    /// [`LightTerms::ambient`].
    Ambient,
    /// [`LightTerms::diffuse`].
    Diffuse,
    /// [`LightTerms::specular`].
    Specular,
    /// [`LightTerms::n_dot_vp_signed`].
    NDotVpSigned,
    /// [`LightTerms::spot_cone_margin`].
    SpotConeMargin,
    /// [`LightTerms::half_length`].
    HalfLength,
}

impl Quantity {
    /// Every quantity, in [`Terms`] order.
    pub const ALL: [Quantity; 13] = [
        Quantity::Base,
        Quantity::Alpha,
        Quantity::Attenuation,
        Quantity::Spot,
        Quantity::SpecularGate,
        Quantity::NDotVp,
        Quantity::NDotH,
        Quantity::Ambient,
        Quantity::Diffuse,
        Quantity::Specular,
        Quantity::NDotVpSigned,
        Quantity::SpotConeMargin,
        Quantity::HalfLength,
    ];

    /// The field name in [`FaceTerms`] / [`LightTerms`].
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Base => "base",
            Quantity::Alpha => "alpha",
            Quantity::Attenuation => "attenuation",
            Quantity::Spot => "spot",
            Quantity::SpecularGate => "specular_gate",
            Quantity::NDotVp => "n_dot_vp",
            Quantity::NDotH => "n_dot_h",
            Quantity::Ambient => "ambient",
            Quantity::Diffuse => "diffuse",
            Quantity::Specular => "specular",
            Quantity::NDotVpSigned => "n_dot_vp_signed",
            Quantity::SpotConeMargin => "spot_cone_margin",
            Quantity::HalfLength => "half_length",
        }
    }

    /// True for the quantities that depend on the halfway vector.
    fn uses_halfway(self) -> bool {
        matches!(
            self,
            Quantity::NDotH | Quantity::Specular | Quantity::HalfLength
        )
    }
}

/// The unit vector whose zero-vector step a point is at.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ZeroVector {
    /// VP of a positional light: the point is (nearly) at the light.
    ToLight,
    /// VP_e with a local viewer: the point is (nearly) at the eye.
    ToEye,
    /// The normal with `GL_NORMALIZE`.
    Normal,
}

/// A step function of the equation, at which a disagreement may be accepted.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Step {
    /// The f_i gate: n·VP within [`STEP_EPSILON`]·max(|n|, 1) of 0.
    SpecularGate,
    /// The spot cone: t - cos(cutoff) within [`STEP_EPSILON`] of 0.
    SpotCone,
    /// A vector at the zero-vector threshold.
    ZeroVector(ZeroVector),
}

impl fmt::Display for Step {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Step::SpecularGate => f.write_str("the f_i gate (n.VP = 0)"),
            Step::SpotCone => f.write_str("the spot cone boundary"),
            Step::ZeroVector(ZeroVector::ToLight) => f.write_str("a zero VP (point at the light)"),
            Step::ZeroVector(ZeroVector::ToEye) => f.write_str("a zero VP_e (point at the eye)"),
            Step::ZeroVector(ZeroVector::Normal) => f.write_str("a zero normal"),
        }
    }
}

/// How a compared value fared.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Verdict {
    /// Within the tolerance of the reference.
    Within,
    /// Outside it, but accepted: the reference is at this step and the value matches the
    /// other side.
    AtStep(Step),
    /// Outside the tolerance: a mismatch.
    Outside,
}

/// One compared value of [`check_terms`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TermCheck {
    /// The face ([`Face::Front`] or [`Face::Back`]).
    pub face: Face,
    /// The light index, or `None` for [`Quantity::Base`] and [`Quantity::Alpha`].
    pub light: Option<usize>,
    /// Which quantity.
    pub quantity: Quantity,
    /// The color channel (0 = red, 1 = green, 2 = blue) of a color quantity.
    pub channel: Option<usize>,
    /// The reference's value.
    pub reference: f32,
    /// The other implementation's value.
    pub other: f32,
    /// How far `other` may be from `reference` on its side (infinite where the reference is
    /// ill-conditioned without limit, e.g. n·ĥ at |h| = 0).
    pub bound: f32,
    /// The outcome.
    pub verdict: Verdict,
}

impl TermCheck {
    /// |other - reference|.
    pub fn error(&self) -> f32 {
        (self.other - self.reference).abs()
    }
}

/// A term outside the tolerance: where, which, both values and the bound.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TermMismatch {
    /// The failed check.
    pub check: TermCheck,
}

impl fmt::Display for TermMismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let c = &self.check;
        let face = if c.face == Face::Back {
            "back"
        } else {
            "front"
        };
        write!(f, "{face} face, ")?;
        if let Some(i) = c.light {
            write!(f, "light {i}, ")?;
        }
        write!(f, "{}", c.quantity.name())?;
        if let Some(ch) = c.channel {
            write!(f, ".{}", ['r', 'g', 'b'][ch.min(2)])?;
        }
        write!(
            f,
            ": reference {:e}, other {:e}, |difference| {:e} > bound {:e}",
            c.reference,
            c.other,
            c.error(),
            c.bound
        )
    }
}

/// Why a comparison could not pass.
#[derive(Clone, Debug, PartialEq)]
pub enum VerifyError {
    /// The state is not valid ([`LightingState::validate`]).
    InvalidState(StateError),
    /// The other terms have a different shape: number of lights, faces or flags.
    Shape(String),
    /// A term outside the tolerance.
    Term(TermMismatch),
}

impl fmt::Display for VerifyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            VerifyError::InvalidState(e) => write!(f, "invalid state: {e}"),
            VerifyError::Shape(s) => f.write_str(s),
            VerifyError::Term(m) => m.fmt(f),
        }
    }
}

impl std::error::Error for VerifyError {}

/// What [`compare_terms`] found when every term agreed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TermsSummary {
    /// The number of values compared.
    pub compared: usize,
    /// How many of them disagreed but were accepted at a step.
    pub at_step: usize,
}

/// Compares `other`, another implementation's per-term breakdown for `point`, with the
/// reference's ([`reference::terms_colored`]) under the module's rules.
///
/// Returns the first term outside the tolerance, naming the face, light, term and channel
/// with both values and the bound.
pub fn compare_terms(
    state: &LightingState,
    point: &Point,
    other: &Terms,
) -> Result<TermsSummary, VerifyError> {
    let checks = check_terms(state, point, other)?;
    let mut summary = TermsSummary {
        compared: checks.len(),
        at_step: 0,
    };
    for c in checks {
        match c.verdict {
            Verdict::Within => {}
            Verdict::AtStep(_) => summary.at_step += 1,
            Verdict::Outside => return Err(VerifyError::Term(TermMismatch { check: c })),
        }
    }
    Ok(summary)
}

/// Like [`compare_terms`], but returns every comparison (face base and alpha, then every
/// quantity of every light, front face first), for measuring errors.
///
/// Fails only when the state is invalid or `other` has the wrong shape; values outside
/// the tolerance are returned with [`Verdict::Outside`].
pub fn check_terms(
    state: &LightingState,
    point: &Point,
    other: &Terms,
) -> Result<Vec<TermCheck>, VerifyError> {
    state.validate().map_err(VerifyError::InvalidState)?;
    let reference = reference::terms_colored(state, point.position, point.normal, point.color);
    check_shape(&reference, other)?;
    let ctx = PointContext::new(state, point);
    let mut out = Vec::new();
    let faces = [
        (Face::Front, Some(&reference.front), Some(&other.front)),
        (Face::Back, reference.back.as_ref(), other.back.as_ref()),
    ];
    for (face, r, o) in faces {
        let (Some(r), Some(o)) = (r, o) else { continue };
        let fc = FaceContext::new(state, face, point.color);
        for ch in 0..3 {
            out.push(check_value(
                face,
                None,
                Quantity::Base,
                Some(ch),
                r.base[ch],
                o.base[ch],
                Range::exact(r.base[ch]),
            ));
        }
        out.push(check_value(
            face,
            None,
            Quantity::Alpha,
            None,
            r.alpha,
            o.alpha,
            Range::exact(r.alpha),
        ));
        for (index, (rl, ol)) in r.lights.iter().zip(&o.lights).enumerate() {
            let lc = LightContext::new(state, index, &ctx);
            check_light(face, index, rl, ol, &lc, &fc, &ctx, &mut out);
        }
    }
    Ok(out)
}

fn check_shape(r: &Terms, o: &Terms) -> Result<(), VerifyError> {
    let shape = |s: String| Err(VerifyError::Shape(s));
    if r.separate_specular != o.separate_specular {
        return shape(format!(
            "separate_specular is {} in the reference, {} in the other terms",
            r.separate_specular, o.separate_specular
        ));
    }
    if r.clamp_vertex_color != o.clamp_vertex_color {
        return shape(format!(
            "clamp_vertex_color is {} in the reference, {} in the other terms",
            r.clamp_vertex_color, o.clamp_vertex_color
        ));
    }
    if r.back.is_some() != o.back.is_some() {
        return shape(format!(
            "the reference {} a back face (two-sided lighting), the other terms {}",
            if r.back.is_some() { "has" } else { "has no" },
            if o.back.is_some() {
                "have one"
            } else {
                "do not"
            }
        ));
    }
    let faces = [
        ("front", Some(&r.front), Some(&o.front)),
        ("back", r.back.as_ref(), o.back.as_ref()),
    ];
    for (name, rf, of) in faces {
        if let (Some(rf), Some(of)) = (rf, of)
            && rf.lights.len() != of.lights.len()
        {
            return shape(format!(
                "the {name} face has {} lights in the other terms, {} in the state",
                of.lights.len(),
                rf.lights.len()
            ));
        }
    }
    Ok(())
}

/// An interval of values. Ends may be infinite (an unbounded uncertainty); a NaN end makes
/// every comparison fail, as a NaN reference value must.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Range {
    lo: f32,
    hi: f32,
}

/// `a * b` for non-negative factors, with 0 · ∞ = 0 (a zero factor is exact; an infinite
/// one is an unbounded uncertainty of something it does not multiply).
fn mul0(a: f32, b: f32) -> f32 {
    if a == 0.0 || b == 0.0 { 0.0 } else { a * b }
}

impl Range {
    const UNBOUNDED: Range = Range {
        lo: f32::NEG_INFINITY,
        hi: f32::INFINITY,
    };

    fn exact(v: f32) -> Self {
        Self { lo: v, hi: v }
    }

    fn around(v: f32, d: f32) -> Self {
        if d == 0.0 {
            Self::exact(v)
        } else {
            Self {
                lo: v - d,
                hi: v + d,
            }
        }
    }

    fn hull(self, o: Range) -> Self {
        Self {
            lo: self.lo.min(o.lo),
            hi: self.hi.max(o.hi),
        }
    }

    fn max0(self) -> Self {
        Self {
            lo: self.lo.max(0.0),
            hi: self.hi.max(0.0),
        }
    }

    /// The product of two non-negative ranges.
    fn mul(self, o: Range) -> Self {
        Self {
            lo: mul0(self.lo, o.lo),
            hi: mul0(self.hi, o.hi),
        }
    }

    /// A non-negative range times a signed constant.
    fn scale(self, k: f32) -> Self {
        if k >= 0.0 {
            Self {
                lo: mul0(self.lo, k),
                hi: mul0(self.hi, k),
            }
        } else {
            Self {
                lo: -mul0(self.hi, -k),
                hi: -mul0(self.lo, -k),
            }
        }
    }

    /// x^s over a non-negative range (monotone; powf's 0^0 = 1, as the reference).
    fn pow(self, s: f32) -> Self {
        Self {
            lo: self.lo.powf(s),
            hi: self.hi.powf(s),
        }
    }

    /// Both ends saturated at [`FACTOR_LIMIT`], as the reference's factors are.
    fn saturate(self) -> Self {
        Self {
            lo: self.lo.min(FACTOR_LIMIT),
            hi: self.hi.min(FACTOR_LIMIT),
        }
    }

    /// Reaching down to 0 where the low end is below [`FLUSH_LIMIT`] (rule 3): a factor
    /// that small may be flushed.
    fn or_flushed(self) -> Self {
        Self {
            lo: if self.lo < FLUSH_LIMIT {
                self.lo.min(0.0)
            } else {
                self.lo
            },
            hi: self.hi,
        }
    }

    fn add(self, o: Range) -> Self {
        Self {
            lo: self.lo + o.lo,
            hi: self.hi + o.hi,
        }
    }

    /// The largest finite magnitude of an end.
    fn magnitude(self) -> f32 {
        finite_max(self.lo.abs(), self.hi.abs())
    }

    /// Widened by the relative tolerance of its own magnitude.
    fn widen_relative(self) -> Self {
        let t = RELATIVE_TOLERANCE * self.magnitude();
        Self {
            lo: self.lo - t,
            hi: self.hi + t,
        }
    }

    fn clamp01(self) -> Self {
        Self {
            lo: self.lo.clamp(0.0, 1.0),
            hi: self.hi.clamp(0.0, 1.0),
        }
    }

    fn contains(self, v: f32) -> bool {
        self.lo <= v && v <= self.hi
    }
}

/// Whether `other` is within the tolerance of the range, and the bound on its side of
/// `reference`.
fn judge(range: Range, reference: f32, other: f32) -> (bool, f32) {
    let t =
        (RELATIVE_TOLERANCE * finite_max(other.abs(), range.magnitude())).max(ABSOLUTE_TOLERANCE);
    judge_widened(range, t, reference, other)
}

/// Whether `other` is within `range` widened by `t` on both sides (or equal to `reference`),
/// and the bound on its side of `reference`.
fn judge_widened(range: Range, t: f32, reference: f32, other: f32) -> (bool, f32) {
    let accepted = Range {
        lo: range.lo - t,
        hi: range.hi + t,
    };
    let ok = other == reference || accepted.contains(other);
    let bound = if other >= reference {
        accepted.hi - reference
    } else {
        reference - accepted.lo
    };
    (ok, bound)
}

fn check_value(
    face: Face,
    light: Option<usize>,
    quantity: Quantity,
    channel: Option<usize>,
    reference: f32,
    other: f32,
    range: Range,
) -> TermCheck {
    let (ok, bound) = judge(range, reference, other);
    TermCheck {
        face,
        light,
        quantity,
        channel,
        reference,
        other,
        bound,
        verdict: if ok {
            Verdict::Within
        } else {
            Verdict::Outside
        },
    }
}

/// What depends on the point alone.
struct PointContext {
    /// |n| as the equation uses it (1 or 0 with `GL_NORMALIZE`).
    normal_length: f32,
    /// The normal is at the zero-vector step (`GL_NORMALIZE` only).
    normal_step: bool,
    /// VP_e is at the zero-vector step (local viewer only).
    eye_step: bool,
    position: Vec3,
    local_viewer: bool,
}

/// True when a squared length, computed exactly, is within [`ZERO_VECTOR_WINDOW`] of the
/// normalization limits `f32::MIN_POSITIVE` and `f32::MAX`.
fn at_zero_vector_step(v: Vec3) -> bool {
    let len2 = v.as_dvec3().length_squared();
    let near = |limit: f64| (len2 - limit).abs() <= ZERO_VECTOR_WINDOW * limit;
    near(f64::from(f32::MIN_POSITIVE)) || near(f64::from(f32::MAX))
}

impl PointContext {
    fn new(state: &LightingState, point: &Point) -> Self {
        let n = point.normal;
        let normal_length = if state.normalize {
            let len2 = n.length_squared();
            if (f32::MIN_POSITIVE..=f32::MAX).contains(&len2) {
                1.0
            } else {
                0.0
            }
        } else {
            // In f64: |n|² in f32 underflows below |n| ~ 1e-19 and overflows above ~1.8e19.
            n.as_dvec3().length() as f32
        };
        Self {
            normal_length,
            normal_step: state.normalize && at_zero_vector_step(n),
            eye_step: state.light_model.local_viewer && at_zero_vector_step(point.position),
            position: point.position,
            local_viewer: state.light_model.local_viewer,
        }
    }
}

/// What depends on the face alone: its material after color material.
struct FaceContext {
    material: Material,
}

impl FaceContext {
    fn new(state: &LightingState, face: Face, color: Vec4) -> Self {
        let front = face != Face::Back;
        let m = if front { &state.material } else { state.back() };
        Self {
            material: match &state.color_material {
                Some(cm) => cm.apply(m, front, color),
                None => *m,
            },
        }
    }
}

/// What depends on one light and the point.
struct LightContext<'a> {
    light: &'a Light,
    cos_cutoff: f32,
    /// The number of computed unit vectors in h: VP, and VP_e with a local viewer.
    halfway_vectors: f32,
    /// The zero-vector step this light is at, if any (VP or the normal).
    zero_step: Option<ZeroVector>,
    /// VP_e is at the zero-vector step (affects the halfway quantities only).
    eye_step: bool,
}

impl<'a> LightContext<'a> {
    fn new(state: &'a LightingState, index: usize, p: &PointContext) -> Self {
        let light = &state.lights[index];
        let positional = !light.is_directional();
        let to_light_step =
            positional && at_zero_vector_step(light.position.xyz() / light.position.w - p.position);
        let zero_step = if p.normal_step {
            Some(ZeroVector::Normal)
        } else if to_light_step {
            Some(ZeroVector::ToLight)
        } else {
            None
        };
        Self {
            light,
            cos_cutoff: reference::cos_cutoff(light.spot_cutoff),
            halfway_vectors: 1.0 + f32::from(u8::from(p.local_viewer)),
            zero_step,
            eye_step: p.eye_step,
        }
    }

    /// Whether a quantity is accepted unconditionally because of a zero-vector step.
    fn zero_step_for(&self, q: Quantity) -> Option<ZeroVector> {
        self.zero_step.or(if self.eye_step && q.uses_halfway() {
            Some(ZeroVector::ToEye)
        } else {
            None
        })
    }
}

/// The uncertainty of ĥ = h/|h| for h the sum of `k` computed unit vectors (VP, and VP_e
/// with a local viewer) θ apart, |h| = 2 cos(θ/2), to first order: ĥ's own normalization,
/// [`UNIT_VECTOR_ERROR`], plus each unit vector's error taken along the vector (the
/// reciprocal square root's length error dominates), which turns h only through its
/// component across ĥ: [`UNIT_VECTOR_ERROR`] · sin(θ/2) / |h|, sin(θ/2) = sqrt(1 - |h|²/4).
///
/// At the highlight's peak (|h| = 2) this is exactly [`UNIT_VECTOR_ERROR`], so (n·ĥ)^s gets
/// the power rule's s·2.4e-7 relative; as |h| -> 0 it grows like k·2.4e-7/|h|, and is unbounded at
/// |h| = 0, where ĥ is undefined.
fn halfway_error(half_length: f32, k: f32) -> f32 {
    let sin = (1.0 - 0.25 * half_length * half_length).max(0.0).sqrt();
    UNIT_VECTOR_ERROR * (1.0 + k * sin / half_length)
}

/// The material × light color products of one light for one face.
fn products(fc: &FaceContext, light: &Light) -> [Vec3; 3] {
    let m = &fc.material;
    [
        saturate_product(m.ambient.xyz() * light.ambient.xyz()),
        saturate_product(m.diffuse.xyz() * light.diffuse.xyz()),
        saturate_product(m.specular.xyz() * light.specular.xyz()),
    ]
}

/// The reference's terms for one light on one side of its steps, with whether the point
/// is inside the spot cone there.
#[derive(Clone, Copy)]
struct Candidate {
    terms: LightTerms,
    inside: bool,
}

impl Candidate {
    fn actual(t: &LightTerms, light: &Light) -> Self {
        Self {
            terms: *t,
            inside: !light.is_spot() || t.spot_cone_margin >= 0.0,
        }
    }

    /// The reference's terms with the f_i gate and/or the cone flipped, recomputed from
    /// the scalar factors with the reference's formulas and rounding order.
    fn flipped(self, gate: bool, cone: bool, lc: &LightContext, fc: &FaceContext) -> Self {
        let r = self.terms;
        let light = lc.light;
        let inside = self.inside != cone;
        let spot = if !cone {
            r.spot
        } else if inside {
            (r.spot_cone_margin + lc.cos_cutoff)
                .max(0.0)
                .powf(light.spot_exponent)
        } else {
            0.0
        };
        let specular_gate = if gate {
            1.0 - r.specular_gate
        } else {
            r.specular_gate
        };
        let coefficient = if specular_gate > 0.0 {
            r.n_dot_h.powf(fc.material.shininess)
        } else {
            0.0
        };
        let [pa, pd, ps] = products(fc, light);
        let scale = r.attenuation * spot;
        Self {
            terms: LightTerms {
                spot,
                specular_gate,
                ambient: scale * pa,
                diffuse: (scale * r.n_dot_vp) * pd,
                specular: (scale * coefficient) * ps,
                ..r
            },
            inside,
        }
    }
}

/// The range of every quantity of one light over the uncertainty of its bases.
struct LightRanges {
    attenuation: Range,
    spot: Range,
    specular_gate: Range,
    n_dot_vp: Range,
    n_dot_h: Range,
    ambient: [Range; 3],
    diffuse: [Range; 3],
    specular: [Range; 3],
    n_dot_vp_signed: Range,
    spot_cone_margin: Range,
    half_length: Range,
}

impl LightRanges {
    fn new(c: &Candidate, lc: &LightContext, fc: &FaceContext, p: &PointContext) -> Self {
        let r = &c.terms;
        let n = p.normal_length;
        let light = lc.light;
        let spot = if !light.is_spot() || !c.inside {
            Range::exact(r.spot)
        } else {
            let t = r.spot_cone_margin + lc.cos_cutoff;
            Range::around(t, UNIT_VECTOR_ERROR)
                .max0()
                .pow(light.spot_exponent)
                .hull(Range::exact(r.spot))
        }
        .or_flushed();
        let n_dot_vp_signed = Range::around(r.n_dot_vp_signed, mul0(n, UNIT_VECTOR_ERROR));
        let n_dot_vp = n_dot_vp_signed
            .max0()
            .saturate()
            .hull(Range::exact(r.n_dot_vp));
        // ĥ is uncertain by UNIT_VECTOR_ERROR (its own normalization) plus the error of the
        // per-point unit vectors in h, turned by up to 1/|h|.
        let halfway = halfway_error(r.half_length, lc.halfway_vectors);
        let n_dot_h = Range::around(r.n_dot_h, mul0(n, halfway))
            .max0()
            .hull(Range::exact(r.n_dot_h));
        let shininess = fc.material.shininess;
        let power = if r.specular_gate == 0.0 {
            Range::exact(0.0)
        } else if shininess == 0.0 {
            Range::exact(1.0)
        } else {
            n_dot_h.pow(shininess).saturate().or_flushed()
        };
        let attenuation = Range::exact(r.attenuation).or_flushed();
        let scale = attenuation.mul(spot);
        let [pa, pd, ps] = products(fc, light);
        let colored = |k: Range, p: Vec3, got: Vec3| {
            [0, 1, 2].map(|ch| k.scale(p[ch]).hull(Range::exact(got[ch])))
        };
        LightRanges {
            attenuation,
            spot,
            specular_gate: Range::exact(r.specular_gate),
            n_dot_vp,
            n_dot_h,
            ambient: colored(scale, pa, r.ambient),
            diffuse: colored(scale.mul(n_dot_vp), pd, r.diffuse),
            specular: colored(scale.mul(power), ps, r.specular),
            n_dot_vp_signed,
            spot_cone_margin: if light.is_spot() {
                Range::around(r.spot_cone_margin, UNIT_VECTOR_ERROR)
            } else {
                Range::exact(r.spot_cone_margin)
            },
            half_length: Range::around(r.half_length, UNIT_VECTOR_ERROR * lc.halfway_vectors),
        }
    }

    /// Every (quantity, channel, range, value accessor) of a light, in [`Quantity::ALL`]
    /// order.
    fn each(
        &self,
        mut f: impl FnMut(Quantity, Option<usize>, Range, fn(&LightTerms, usize) -> f32),
    ) {
        f(Quantity::Attenuation, None, self.attenuation, |t, _| {
            t.attenuation
        });
        f(Quantity::Spot, None, self.spot, |t, _| t.spot);
        f(Quantity::SpecularGate, None, self.specular_gate, |t, _| {
            t.specular_gate
        });
        f(Quantity::NDotVp, None, self.n_dot_vp, |t, _| t.n_dot_vp);
        f(Quantity::NDotH, None, self.n_dot_h, |t, _| t.n_dot_h);
        for ch in 0..3 {
            f(Quantity::Ambient, Some(ch), self.ambient[ch], |t, c| {
                t.ambient[c]
            });
        }
        for ch in 0..3 {
            f(Quantity::Diffuse, Some(ch), self.diffuse[ch], |t, c| {
                t.diffuse[c]
            });
        }
        for ch in 0..3 {
            f(Quantity::Specular, Some(ch), self.specular[ch], |t, c| {
                t.specular[c]
            });
        }
        f(
            Quantity::NDotVpSigned,
            None,
            self.n_dot_vp_signed,
            |t, _| t.n_dot_vp_signed,
        );
        f(
            Quantity::SpotConeMargin,
            None,
            self.spot_cone_margin,
            |t, _| t.spot_cone_margin,
        );
        f(Quantity::HalfLength, None, self.half_length, |t, _| {
            t.half_length
        });
    }
}

/// The steps this light is at, from the reference's quantities.
fn steps_at(r: &LightTerms, lc: &LightContext, p: &PointContext) -> (bool, bool) {
    let gate = r.n_dot_vp_signed.abs() <= STEP_EPSILON * p.normal_length.max(1.0);
    let cone = lc.light.is_spot() && r.spot_cone_margin.abs() <= STEP_EPSILON;
    (gate, cone)
}

/// The sides of the gate and cone steps to try besides the actual one.
fn flips(gate: bool, cone: bool) -> impl Iterator<Item = (bool, bool)> {
    [(true, false), (false, true), (true, true)]
        .into_iter()
        .filter(move |&(g, c)| (g || c) && (!g || gate) && (!c || cone))
}

#[allow(clippy::too_many_arguments)]
fn check_light(
    face: Face,
    index: usize,
    r: &LightTerms,
    o: &LightTerms,
    lc: &LightContext,
    fc: &FaceContext,
    p: &PointContext,
    out: &mut Vec<TermCheck>,
) {
    let actual = Candidate::actual(r, lc.light);
    let ranges = LightRanges::new(&actual, lc, fc, p);
    let start = out.len();
    ranges.each(|q, ch, range, get| {
        let ch_ = ch.unwrap_or(0);
        let mut check = check_value(face, Some(index), q, ch, get(r, ch_), get(o, ch_), range);
        if check.verdict == Verdict::Outside
            && let Some(z) = lc.zero_step_for(q)
        {
            check.verdict = Verdict::AtStep(Step::ZeroVector(z));
        }
        out.push(check);
    });
    if out[start..].iter().all(|c| c.verdict != Verdict::Outside) {
        return;
    }
    // Some value is outside: accept it only if the whole light matches the reference on
    // another side of the steps the reference is at.
    let (gate, cone) = steps_at(r, lc, p);
    for (flip_gate, flip_cone) in flips(gate, cone) {
        let candidate = actual.flipped(flip_gate, flip_cone, lc, fc);
        let ranges = LightRanges::new(&candidate, lc, fc, p);
        let mut all = true;
        let mut i = start;
        ranges.each(|_, ch, range, get| {
            // Every value must match this side (the zero-vector exemptions stand).
            let c = &out[i];
            let exempt = matches!(c.verdict, Verdict::AtStep(Step::ZeroVector(_)));
            let ok = exempt || judge(range, get(&candidate.terms, ch.unwrap_or(0)), c.other).0;
            all &= ok;
            i += 1;
        });
        if all {
            let step = if flip_cone {
                Step::SpotCone
            } else {
                Step::SpecularGate
            };
            for c in &mut out[start..] {
                if c.verdict == Verdict::Outside {
                    c.verdict = Verdict::AtStep(step);
                }
            }
            return;
        }
    }
}

/// The per-point ranges of one face's final colors.
struct FaceRanges {
    /// Primary, secondary and color sum, RGBA: without accepting any step, and accepting
    /// every step the reference is at.
    strict: [[Range; 4]; 3],
    stepped: [[Range; 4]; 3],
    /// The first step a light of this face is at, if any.
    step: Option<Step>,
}

/// The unclamped contributions of one light to the primary and secondary RGB, each term
/// widened by the relative tolerance of its own magnitude.
fn contributions(ranges: &LightRanges, separate: bool) -> [[Range; 3]; 2] {
    let mut primary = [Range::exact(0.0); 3];
    let mut secondary = [Range::exact(0.0); 3];
    for ch in 0..3 {
        let a = ranges.ambient[ch].widen_relative();
        let d = ranges.diffuse[ch].widen_relative();
        let s = ranges.specular[ch].widen_relative();
        primary[ch] = a.add(d);
        if separate {
            secondary[ch] = s;
        } else {
            primary[ch] = primary[ch].add(s);
        }
    }
    [primary, secondary]
}

fn face_ranges(
    state: &LightingState,
    terms: &FaceTerms,
    face: Face,
    point: &Point,
    p: &PointContext,
) -> FaceRanges {
    let fc = FaceContext::new(state, face, point.color);
    let separate = state.light_model.separate_specular();
    let base = terms
        .base
        .to_array()
        .map(|b| Range::exact(b).widen_relative());
    let mut strict = [base, [Range::exact(0.0); 3]];
    let mut stepped = strict;
    let mut step = None;
    for (index, r) in terms.lights.iter().enumerate() {
        let lc = LightContext::new(state, index, p);
        let actual = Candidate::actual(r, lc.light);
        let own = contributions(&LightRanges::new(&actual, &lc, &fc, p), separate);
        let mut hull = own;
        if let Some(z) = lc.zero_step {
            hull = [[Range::UNBOUNDED; 3]; 2];
            step.get_or_insert(Step::ZeroVector(z));
        } else {
            let (gate, cone) = steps_at(r, &lc, p);
            for (g, c) in flips(gate, cone) {
                let flipped = actual.flipped(g, c, &lc, &fc);
                let theirs = contributions(&LightRanges::new(&flipped, &lc, &fc, p), separate);
                for k in 0..2 {
                    for ch in 0..3 {
                        hull[k][ch] = hull[k][ch].hull(theirs[k][ch]);
                    }
                }
                step.get_or_insert(if c {
                    Step::SpotCone
                } else {
                    Step::SpecularGate
                });
            }
            if lc.eye_step {
                // Only the specular part depends on VP_e.
                hull[usize::from(separate)] = [Range::UNBOUNDED; 3];
                step.get_or_insert(Step::ZeroVector(ZeroVector::ToEye));
            }
        }
        for k in 0..2 {
            for ch in 0..3 {
                strict[k][ch] = strict[k][ch].add(own[k][ch]);
                stepped[k][ch] = stepped[k][ch].add(hull[k][ch]);
            }
        }
    }
    let finish = |[primary, secondary]: [[Range; 3]; 2]| {
        let clamp = |r: Range| {
            if state.clamp_vertex_color {
                r.clamp01()
            } else {
                r
            }
        };
        let alpha = clamp(Range::exact(terms.alpha));
        let primary = primary.map(clamp);
        let secondary = secondary.map(clamp);
        // The terms carry their own relative tolerance; the one addition's rounding is far
        // below it.
        let color = [0, 1, 2].map(|ch| clamp(primary[ch].add(secondary[ch])));
        [
            [primary[0], primary[1], primary[2], alpha],
            [secondary[0], secondary[1], secondary[2], Range::exact(0.0)],
            [color[0], color[1], color[2], alpha],
        ]
    };
    FaceRanges {
        strict: finish(strict),
        stepped: finish(stepped),
        step,
    }
}

/// Whether a final value is within its range widened by the absolute floor (the relative
/// part is already in the range), and the bound on its side of `reference`.
fn judge_final(range: Range, reference: f32, other: f32) -> (bool, f32) {
    judge_widened(range, ABSOLUTE_TOLERANCE, reference, other)
}

/// The outputs a state produces, as [`ColorOutput`]s: the front color sum always; primary
/// and secondary with separate specular; the back ones with two-sided lighting. The same
/// streams as the scene output format writes.
pub fn required_streams(state: &LightingState) -> Vec<ColorOutput> {
    let separate = state.light_model.separate_specular();
    let two_side = state.light_model.two_side;
    let mut v = vec![ColorOutput::Color];
    if separate {
        v.extend([ColorOutput::Primary, ColorOutput::Secondary]);
    }
    if two_side {
        v.push(ColorOutput::BackColor);
        if separate {
            v.extend([ColorOutput::BackPrimary, ColorOutput::BackSecondary]);
        }
    }
    v
}

/// One compared final color value of [`check_colors`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColorCheck {
    /// Which output stream.
    pub output: ColorOutput,
    /// The vertex (point) index.
    pub vertex: usize,
    /// The channel: 0 = red, 1 = green, 2 = blue, 3 = alpha.
    pub channel: usize,
    /// The reference's value.
    pub reference: f32,
    /// The other implementation's value.
    pub other: f32,
    /// How far `other` may be from `reference` on its side, without steps.
    pub bound: f32,
    /// The outcome.
    pub verdict: Verdict,
}

impl ColorCheck {
    /// |other - reference|.
    pub fn error(&self) -> f32 {
        (self.other - self.reference).abs()
    }
}

impl fmt::Display for ColorCheck {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}[{}].{}: reference {:e}, other {:e}, |difference| {:e} > bound {:e}",
            self.output.name(),
            self.vertex,
            ['r', 'g', 'b', 'a'][self.channel.min(3)],
            self.reference,
            self.other,
            self.error(),
            self.bound
        )
    }
}

/// Every final color value of `outputs` against the reference's, for measuring errors;
/// [`compare_colors`] summarizes the same checks.
///
/// `outputs` pairs each stream the other implementation produced with its colors, one per
/// point; only those streams are compared (use [`compare_colors`] to require every stream
/// the state produces). Any stream may be given: the primary color without separate
/// specular equals the color sum, and back streams without two-sided lighting are compared
/// with zero, as the slice drivers and the scene output write them. Points without colors
/// light with white.
///
/// Fails, without panicking, on an invalid state, input slices of different lengths or an
/// output of the wrong length.
pub fn check_colors(
    state: &LightingState,
    points: &AosPoints<'_>,
    outputs: &[(ColorOutput, &[Vec4])],
) -> Result<Vec<ColorCheck>, VerifyError> {
    state.validate().map_err(VerifyError::InvalidState)?;
    let n = points
        .len()
        .map_err(|e| VerifyError::Shape(format!("points: {e}")))?;
    for (o, values) in outputs {
        if values.len() != n {
            return Err(VerifyError::Shape(format!(
                "{} has {} colors, but there are {n} points",
                o.name(),
                values.len()
            )));
        }
    }
    let mut out = Vec::with_capacity(n * outputs.len() * 4);
    for i in 0..n {
        let point = Point {
            position: points.position[i],
            normal: points.normal[i],
            color: points.color.map_or(reference::DEFAULT_COLOR, |c| c[i]),
        };
        let terms = reference::terms_colored(state, point.position, point.normal, point.color);
        let shaded = terms.colors();
        let ctx = PointContext::new(state, &point);
        let front = face_ranges(state, &terms.front, Face::Front, &point, &ctx);
        let back = terms
            .back
            .as_ref()
            .map(|t| face_ranges(state, t, Face::Back, &point, &ctx));
        let none = FaceColors {
            primary: Vec4::ZERO,
            secondary: Vec4::ZERO,
            color: Vec4::ZERO,
        };
        for &(output, values) in outputs {
            let (colors, ranges) = match output {
                ColorOutput::Color | ColorOutput::Primary | ColorOutput::Secondary => {
                    (shaded.front, Some(&front))
                }
                _ => (shaded.back.unwrap_or(none), back.as_ref()),
            };
            let which = match output {
                ColorOutput::Primary | ColorOutput::BackPrimary => 0,
                ColorOutput::Secondary | ColorOutput::BackSecondary => 1,
                ColorOutput::Color | ColorOutput::BackColor => 2,
            };
            let reference = [colors.primary, colors.secondary, colors.color][which];
            for ch in 0..4 {
                let (r, o) = (reference[ch], values[i][ch]);
                let (strict, stepped, step) = match ranges {
                    Some(fr) => (fr.strict[which][ch], fr.stepped[which][ch], fr.step),
                    None => (Range::exact(0.0), Range::exact(0.0), None),
                };
                let (ok, bound) = judge_final(strict, r, o);
                let bound = bound.max(tolerance(r, o));
                let verdict = if ok || within_tolerance(r, o) {
                    Verdict::Within
                } else {
                    match step {
                        Some(step) if judge_final(stepped, r, o).0 => Verdict::AtStep(step),
                        _ => Verdict::Outside,
                    }
                };
                out.push(ColorCheck {
                    output,
                    vertex: i,
                    channel: ch,
                    reference: r,
                    other: o,
                    bound,
                    verdict,
                });
            }
        }
    }
    Ok(out)
}

/// The worst error of one channel of one output.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Worst {
    /// The largest |other - reference| not accepted at a step.
    pub error: f32,
    /// The bound at that value, on its side.
    pub bound: f32,
    /// The vertex where it occurred (`None` when nothing was compared).
    pub vertex: Option<usize>,
    /// The reference's value there.
    pub reference: f32,
    /// The other value there.
    pub other: f32,
}

/// The worst errors of one output stream, per channel (r, g, b, a).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StreamReport {
    /// Which output.
    pub output: ColorOutput,
    /// The worst error of each channel.
    pub channels: [Worst; 4],
}

/// The result of [`compare_colors`].
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    /// One entry per compared output, in the order given.
    pub streams: Vec<StreamReport>,
    /// The number of vertices.
    pub vertices: usize,
    /// The number of channel values compared.
    pub values: usize,
    /// How many values disagreed but were accepted at a step.
    pub at_step: usize,
    /// How many values were outside the tolerance.
    pub failures: usize,
    /// `None` when everything agreed; else why not: the first value outside the
    /// tolerance, or a length, stream or state problem.
    pub failure: Option<String>,
    /// Outputs the state produces that were not given, when the comparison allows that
    /// ([`compare_shade_output`]); [`compare_colors`] requires them all.
    pub not_compared: Vec<ColorOutput>,
}

impl Report {
    /// True when every value agreed.
    pub fn passed(&self) -> bool {
        self.failure.is_none()
    }
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.failure {
            None => writeln!(
                f,
                "PASS: {} vertices, {} values, {} accepted at a step",
                self.vertices, self.values, self.at_step
            )?,
            Some(why) => writeln!(f, "FAIL: {why}")?,
        }
        for s in &self.streams {
            write!(f, "  {:<15}", s.output.name())?;
            for (ch, w) in ['r', 'g', 'b', 'a'].iter().zip(&s.channels) {
                match w.vertex {
                    Some(v) => write!(f, " {ch} {:.2e} (#{v})", w.error)?,
                    None => write!(f, " {ch} -")?,
                }
            }
            writeln!(f)?;
        }
        if !self.not_compared.is_empty() {
            let names: Vec<&str> = self.not_compared.iter().map(|o| o.name()).collect();
            writeln!(f, "  not compared (absent): {}", names.join(", "))?;
        }
        Ok(())
    }
}

/// Compares another implementation's final colors of `points` with the reference's and
/// summarizes: the worst error of every output and channel, where it occurred, how many
/// values were accepted at a step, and the verdict with its reason.
///
/// The arguments are those of [`check_colors`], and every stream of [`required_streams`]
/// must be among the outputs. Never panics: an invalid state, input slices of different
/// lengths, a missing stream or an output of the wrong length give a failing report that
/// says so.
pub fn compare_colors(
    state: &LightingState,
    points: &AosPoints<'_>,
    outputs: &[(ColorOutput, &[Vec4])],
) -> Report {
    compare_streams(state, points, outputs, true)
}

/// [`compare_colors`], optionally accepting that some of the state's outputs are missing
/// (they are listed in [`Report::not_compared`]).
fn compare_streams(
    state: &LightingState,
    points: &AosPoints<'_>,
    outputs: &[(ColorOutput, &[Vec4])],
    require_all: bool,
) -> Report {
    let mut report = Report {
        streams: outputs
            .iter()
            .map(|&(output, _)| StreamReport {
                output,
                channels: [Worst::default(); 4],
            })
            .collect(),
        vertices: points.position.len(),
        values: 0,
        at_step: 0,
        failures: 0,
        failure: None,
        not_compared: Vec::new(),
    };
    if let Err(e) = state.validate() {
        report.failure = Some(VerifyError::InvalidState(e).to_string());
        return report;
    }
    report.not_compared = required_streams(state)
        .into_iter()
        .filter(|r| !outputs.iter().any(|(o, _)| o == r))
        .collect();
    if let (true, Some(missing)) = (require_all, report.not_compared.first()) {
        report.failure = Some(format!(
            "missing output {}, which this state produces",
            missing.name()
        ));
        return report;
    }
    let checks = match check_colors(state, points, outputs) {
        Ok(c) => c,
        Err(e) => {
            report.failure = Some(e.to_string());
            return report;
        }
    };
    let mut first = None;
    for (k, c) in checks.iter().enumerate() {
        report.values += 1;
        match c.verdict {
            Verdict::AtStep(_) => {
                report.at_step += 1;
                continue;
            }
            Verdict::Outside => {
                report.failures += 1;
                first.get_or_insert(c);
            }
            Verdict::Within => {}
        }
        // Checks come vertex by vertex, stream by stream, channel by channel.
        let worst = &mut report.streams[(k / 4) % outputs.len()].channels[c.channel];
        let error = c.error();
        if worst.vertex.is_none() || error > worst.error || error.is_nan() {
            *worst = Worst {
                error,
                bound: c.bound,
                vertex: Some(c.vertex),
                reference: c.reference,
                other: c.other,
            };
        }
    }
    if let Some(first) = first {
        report.failure = Some(if report.failures > 1 {
            format!(
                "{first} (and {} more values outside the tolerance)",
                report.failures - 1
            )
        } else {
            first.to_string()
        });
    }
    report
}

/// [`compare_colors`] for a scene file and another implementation's output file (feature
/// `serde`): the streams present in `other` are compared, and the others the state produces
/// are listed in [`Report::not_compared`] (an implementation may only be able to read back
/// the front color sum).
#[cfg(feature = "serde")]
pub fn compare_shade_output(
    scene: &crate::scene::Scene,
    other: &crate::scene::ShadeOutput,
) -> Report {
    let position: Vec<Vec3> = scene.vertices.iter().map(|v| v.position).collect();
    let normal: Vec<Vec3> = scene.vertices.iter().map(|v| v.normal).collect();
    let color: Vec<Vec4> = scene
        .vertices
        .iter()
        .map(|v| v.color.unwrap_or(reference::DEFAULT_COLOR))
        .collect();
    let streams: Vec<(ColorOutput, Vec<Vec4>)> = [
        (ColorOutput::Color, Some(&other.colors)),
        (ColorOutput::Primary, other.primary.as_ref()),
        (ColorOutput::Secondary, other.secondary.as_ref()),
        (ColorOutput::BackColor, other.back_colors.as_ref()),
        (ColorOutput::BackPrimary, other.back_primary.as_ref()),
        (ColorOutput::BackSecondary, other.back_secondary.as_ref()),
    ]
    .into_iter()
    .filter_map(|(o, s)| s.map(|s| (o, s.iter().map(|&c| Vec4::from_array(c)).collect())))
    .collect();
    let outputs: Vec<(ColorOutput, &[Vec4])> =
        streams.iter().map(|(o, s)| (*o, s.as_slice())).collect();
    compare_streams(
        &scene.state,
        &AosPoints {
            position: &position,
            normal: &normal,
            color: Some(&color),
        },
        &outputs,
        false,
    )
}

/// Every output of lane `lane` of a batch result, in the order of [`ColorOutput::ALL`]
/// (the form [`compare_point_colors`] takes).
#[must_use]
pub fn lane_colors(colors: &BatchColors, lane: usize) -> [Vec4; 6] {
    ColorOutput::ALL.map(|o| o.select(colors).lane(lane))
}

/// [`compare_colors`] for points that each come with all six outputs, in the order of
/// [`ColorOutput::ALL`] (e.g. [`lane_colors`] of a batch, or one entry per point of an
/// implementation that lights points one at a time). `colors` must have one entry per
/// point; a different count gives a failing report that says so.
pub fn compare_point_colors(
    state: &LightingState,
    points: &[Point],
    colors: &[[Vec4; 6]],
) -> Report {
    let (columns, streams) = columns_and_streams(points, colors);
    compare_colors(state, &columns.source(), &as_outputs(&streams))
}

/// [`compare_colors`] for a batch result: lane `i` of every output against `points[i]`, for
/// the first `points.len()` lanes (at most 8; the other lanes are padding and not compared).
pub fn compare_batch(state: &LightingState, points: &[Point], colors: &BatchColors) -> Report {
    compare_point_colors(state, points, &batch_lanes(points, colors))
}

/// [`check_colors`] for a batch result, as [`compare_batch`] reads it: every value of
/// every output of the first `points.len()` lanes (at most 8).
pub fn check_batch(
    state: &LightingState,
    points: &[Point],
    colors: &BatchColors,
) -> Result<Vec<ColorCheck>, VerifyError> {
    let (columns, streams) = columns_and_streams(points, &batch_lanes(points, colors));
    check_colors(state, &columns.source(), &as_outputs(&streams))
}

/// The colors of the first `points.len()` lanes; more than 8 points keep only 8 entries, so
/// that the comparison reports the count mismatch instead of panicking.
fn batch_lanes(points: &[Point], colors: &BatchColors) -> Vec<[Vec4; 6]> {
    (0..points.len().min(LANES))
        .map(|i| lane_colors(colors, i))
        .collect()
}

/// Points as the AoS columns [`check_colors`] reads.
struct Columns {
    position: Vec<Vec3>,
    normal: Vec<Vec3>,
    color: Vec<Vec4>,
}

impl Columns {
    fn source(&self) -> AosPoints<'_> {
        AosPoints {
            position: &self.position,
            normal: &self.normal,
            color: Some(&self.color),
        }
    }
}

/// The points' columns, and per-point colors turned into one stream per output.
fn columns_and_streams(
    points: &[Point],
    colors: &[[Vec4; 6]],
) -> (Columns, Vec<(ColorOutput, Vec<Vec4>)>) {
    let columns = Columns {
        position: points.iter().map(|p| p.position).collect(),
        normal: points.iter().map(|p| p.normal).collect(),
        color: points.iter().map(|p| p.color).collect(),
    };
    let streams = ColorOutput::ALL
        .iter()
        .enumerate()
        .map(|(k, &o)| (o, colors.iter().map(|c| c[k]).collect()))
        .collect();
    (columns, streams)
}

fn as_outputs(streams: &[(ColorOutput, Vec<Vec4>)]) -> Vec<(ColorOutput, &[Vec4])> {
    streams.iter().map(|(o, s)| (*o, s.as_slice())).collect()
}

impl From<[Point; LANES]> for PointBatch {
    /// Lane `i` is point `i`.
    fn from(points: [Point; LANES]) -> Self {
        PointBatch::from_points(
            points.map(|p| p.position),
            points.map(|p| p.normal),
            points.map(|p| p.color),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::state::Light;

    /// One white directional light from +z, infinite viewer, white specular with
    /// shininess 10, and the point at (0, 0, -5) with n = +z. Then VP = (0, 0, 1),
    /// h = VP + (0, 0, 1) = (0, 0, 2), ĥ = (0, 0, 1), n.VP = n.ĥ = 1 exactly, and the
    /// terms are: att 1, spot 1, f 1, ambient 0 (light 0's ambient is black), diffuse
    /// 1 · 0.8 = 0.8, specular 1^10 · 1 = 1; base = 0.2 · 0.2 = 0.04.
    fn lit() -> (LightingState, Point) {
        let mut state = LightingState::with_lights([Light::directional(Vec3::Z)]);
        state.material.specular = Vec4::ONE;
        state.material.shininess = 10.0;
        (state, Point::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z))
    }

    fn terms(state: &LightingState, p: &Point) -> Terms {
        reference::terms_colored(state, p.position, p.normal, p.color)
    }

    fn mismatch(r: Result<TermsSummary, VerifyError>) -> TermCheck {
        match r {
            Err(VerifyError::Term(m)) => m.check,
            other => panic!("expected a term mismatch, got {other:?}"),
        }
    }

    #[test]
    fn the_plain_rule() {
        // 1e-5 relative above 0.1, 1e-6 absolute below.
        assert_eq!(tolerance(1.0, 1.0), 1e-5);
        assert_eq!(tolerance(0.01, -0.02), 1e-6);
        assert!(within_tolerance(1.0, 1.000_009));
        assert!(!within_tolerance(1.0, 1.000_012));
        assert!(within_tolerance(0.0, 9e-7));
        assert!(!within_tolerance(0.0, 1.1e-6));
        assert!(within_tolerance(f32::INFINITY, f32::INFINITY));
        assert!(!within_tolerance(f32::INFINITY, f32::MAX));
        assert!(!within_tolerance(f32::NAN, f32::NAN));
    }

    #[test]
    fn accepts_the_reference_itself() {
        let (state, p) = lit();
        let r = terms(&state, &p);
        let l = r.front.lights[0];
        assert_eq!(
            (l.n_dot_vp, l.n_dot_h, l.diffuse.x, l.specular.x),
            (1.0, 1.0, 0.8, 1.0)
        );
        // base (3) + alpha + 5 scalars + 3 colors x 3 channels + 3 diagnostics.
        assert_eq!(
            compare_terms(&state, &p, &r),
            Ok(TermsSummary {
                compared: 21,
                at_step: 0
            })
        );
    }

    #[test]
    fn rejects_a_seeded_wrong_term() {
        let (state, p) = lit();
        let mut other = terms(&state, &p);
        // 0.8 (1 + 5e-6) is within 1e-5 relative; 0.8 (1 + 2e-5) is not, and nothing here
        // is ill-conditioned: n.VP = 1 can only widen the diffuse range by 0.8 · 2.4e-7.
        other.front.lights[0].diffuse.y = 0.8 * (1.0 + 5e-6);
        assert!(compare_terms(&state, &p, &other).is_ok());
        other.front.lights[0].diffuse.y = 0.8 * (1.0 + 2e-5);
        let c = mismatch(compare_terms(&state, &p, &other));
        assert_eq!(
            (c.face, c.light, c.quantity, c.channel),
            (Face::Front, Some(0), Quantity::Diffuse, Some(1))
        );
        assert_eq!((c.reference, c.other), (0.8, 0.8 * (1.0 + 2e-5)));
        // The bound: 1e-5 of 0.800016 plus the n.VP range, about 8.2e-6.
        assert!((8.0e-6..8.4e-6).contains(&c.bound), "{}", c.bound);
        let message = VerifyError::Term(TermMismatch { check: c }).to_string();
        assert!(
            message.starts_with("front face, light 0, diffuse.g: reference 8e-1"),
            "{message}"
        );

        // A wrong base, and the wrong number of lights.
        let mut other = terms(&state, &p);
        other.front.base.x += 1e-4;
        assert_eq!(
            mismatch(compare_terms(&state, &p, &other)).quantity,
            Quantity::Base
        );
        other.front.lights.clear();
        assert!(matches!(
            compare_terms(&state, &p, &other),
            Err(VerifyError::Shape(_))
        ));
    }

    #[test]
    fn power_terms_widen_with_the_exponent() {
        // The same light as a spotlight aimed along -z: t = -VP.ŝ = 1 exactly, spot = 1.
        // With exponent 128 the range is (1 ± 2.4e-7)^128 = 1 ± 3.07e-5, so with the
        // 1e-5 tolerance a spot 3.5e-5 low is accepted and 4.5e-5 low is not; with
        // exponent 0 the spot is exactly 1 and 3.5e-5 is rejected. The terms scaled by the
        // spot must move with it (diffuse 0.8 spot, specular 1 spot).
        let (mut state, p) = lit();
        state.lights[0].spot_cutoff = 45.0;
        state.lights[0].spot_direction = Vec3::NEG_Z;
        let scaled = |state: &LightingState, k: f32| {
            let mut t = terms(state, &p);
            let l = &mut t.front.lights[0];
            l.spot *= k;
            l.diffuse *= k;
            l.specular *= k;
            t
        };
        for (exponent, k, ok) in [
            (128.0, 1.0 - 3.5e-5, true),
            (128.0, 1.0 - 4.5e-5, false),
            (0.0, 1.0 - 3.5e-5, false),
            (0.0, 1.0 - 0.5e-5, true),
        ] {
            state.lights[0].spot_exponent = exponent;
            assert_eq!(terms(&state, &p).front.lights[0].spot, 1.0);
            let r = compare_terms(&state, &p, &scaled(&state, k));
            assert_eq!(r.is_ok(), ok, "exponent {exponent}, factor {k}: {r:?}");
        }
        // The specular power: shininess 128 and n.ĥ = 1 with |h| = 2, where ĥ is uncertain
        // by exactly 2.4e-7 (sin(θ/2) = 0), so the specular may be off by
        // (1 + 2.4e-7)^128 - 1 = 3.07e-5 plus 1e-5 relative: 3.5e-5 passes, 4.5e-5 not.
        state.material.shininess = 128.0;
        let mut other = terms(&state, &p);
        other.front.lights[0].specular = Vec3::splat(1.0 - 3.5e-5);
        assert!(compare_terms(&state, &p, &other).is_ok());
        other.front.lights[0].specular = Vec3::splat(1.0 - 4.5e-5);
        assert_eq!(
            mismatch(compare_terms(&state, &p, &other)).quantity,
            Quantity::Specular
        );
    }

    /// A white directional light from +x and a normal tilted by `tilt` toward it from +z:
    /// n = (tilt, 0, 1), so the reference's n.VP is exactly `tilt`; the specular base is
    /// n.ĥ = (tilt + 1)/√2 with h = (1, 0, 1), so specular = 0.707 (shininess 1).
    fn grazing(tilt: f32) -> (LightingState, Point) {
        let mut state = LightingState::with_lights([Light::directional(Vec3::X)]);
        state.material.specular = Vec4::ONE;
        state.material.shininess = 1.0;
        (
            state,
            Point::new(Vec3::new(0.0, 0.0, -5.0), Vec3::new(tilt, 0.0, 1.0)),
        )
    }

    #[test]
    fn the_gate_step_is_accepted_only_within_epsilon() {
        // The other implementation put the point on the dark side of the f_i gate: f = 0,
        // no specular. That is accepted at n.VP = 5e-7 (within 1e-6 of the step), not at
        // 2e-6, and never with an inconsistent specular.
        for (tilt, accepted) in [(5e-7, true), (-5e-7, true), (2e-6, false)] {
            let (state, p) = grazing(tilt);
            let r = terms(&state, &p);
            assert_eq!(r.front.lights[0].n_dot_vp_signed, tilt);
            let mut other = r.clone();
            let l = &mut other.front.lights[0];
            l.specular_gate = 1.0 - l.specular_gate;
            l.specular = if l.specular_gate > 0.0 {
                Vec3::splat((tilt.max(0.0) + 1.0) * core::f32::consts::FRAC_1_SQRT_2)
            } else {
                Vec3::ZERO
            };
            let result = compare_terms(&state, &p, &other);
            if accepted {
                // The gate and the three specular channels.
                assert_eq!(result.map(|s| s.at_step), Ok(4), "tilt {tilt}");
                let checks = check_terms(&state, &p, &other).unwrap();
                assert!(
                    checks
                        .iter()
                        .any(|c| c.verdict == Verdict::AtStep(Step::SpecularGate))
                );
            } else {
                assert_eq!(
                    mismatch(result).quantity,
                    Quantity::SpecularGate,
                    "tilt {tilt}"
                );
            }
            // Flipping the gate but keeping the specular is not the other side of anything.
            let mut inconsistent = r.clone();
            inconsistent.front.lights[0].specular_gate = 1.0 - r.front.lights[0].specular_gate;
            assert!(
                compare_terms(&state, &p, &inconsistent).is_err(),
                "tilt {tilt}"
            );
        }
    }

    #[test]
    fn the_cone_step_is_accepted_only_within_epsilon() {
        // A directional spotlight from +z whose axis is 60° from -z: t = cos 60° = 0.5,
        // so with cutoff 60° the reference is within rounding of the cone's edge, and with
        // 60.1° it is 0.5 - cos 60.1° = 1.5e-3 inside. The other implementation claims the
        // opposite side: spot 0 and no diffuse (0.8) where the reference lights, or spot 1
        // and diffuse 0.8 where it does not.
        let (sin, cos) = 60f32.to_radians().sin_cos();
        for (cutoff, accepted) in [(60.0, true), (60.1, false)] {
            let mut state = LightingState::with_lights([Light::directional(Vec3::Z)]);
            state.lights[0].spot_cutoff = cutoff;
            state.lights[0].spot_direction = Vec3::new(sin, 0.0, -cos);
            let p = Point::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z);
            let r = terms(&state, &p);
            let margin = r.front.lights[0].spot_cone_margin;
            assert!(
                if accepted {
                    margin.abs() < 1e-7
                } else {
                    margin > 1e-3
                },
                "{margin}"
            );
            let mut other = r.clone();
            let l = &mut other.front.lights[0];
            let inside = l.spot > 0.0;
            l.spot = if inside { 0.0 } else { 1.0 };
            l.diffuse = Vec3::splat(if inside { 0.0 } else { 0.8 });
            let result = compare_terms(&state, &p, &other);
            if accepted {
                assert_eq!(result.map(|s| s.at_step), Ok(4), "cutoff {cutoff}");
            } else {
                assert_eq!(mismatch(result).quantity, Quantity::Spot, "cutoff {cutoff}");
            }
        }
    }

    #[test]
    fn the_zero_vector_step_is_accepted_only_at_the_threshold() {
        // A positional light at the origin and a point at x: |VP|² = x². At
        // x = sqrt(f32::MIN_POSITIVE) = 1.0842022e-19 the point is at the zero-vector
        // step; at 2x it is not (|VP|² = 4 MIN_POSITIVE), and VP is well defined.
        for (x, accepted) in [(1.084_202_2e-19f32, true), (2.2e-19, false)] {
            let state = LightingState::with_lights([Light::positional(Vec3::ZERO)]);
            let p = Point::new(Vec3::new(x, 0.0, 0.0), Vec3::NEG_X);
            let mut other = terms(&state, &p);
            other.front.lights[0].n_dot_vp = 0.25;
            other.front.lights[0].diffuse = Vec3::splat(0.2);
            let result = compare_terms(&state, &p, &other);
            if accepted {
                let checks = check_terms(&state, &p, &other).unwrap();
                let step = Verdict::AtStep(Step::ZeroVector(ZeroVector::ToLight));
                assert!(checks.iter().any(|c| c.verdict == step));
                assert!(result.is_ok());
            } else {
                assert_eq!(mismatch(result).quantity, Quantity::NDotVp);
            }
        }
    }

    #[test]
    fn the_halfway_tolerance_grows_like_one_over_its_length() {
        // Local viewer, a light at (0, 0, -10) behind the point (0, 0, -5): VP = (0, 0, -1)
        // and VP_e = (0, 0, 1) cancel exactly, |h| = 0, and ĥ is undefined: any n.ĥ in
        // [0, |n|] is correct (the reference says 0).
        let mut state = LightingState::with_lights([Light::positional(Vec3::new(0.0, 0.0, -10.0))]);
        state.light_model.local_viewer = true;
        let p = Point::new(Vec3::new(0.0, 0.0, -5.0), Vec3::X);
        let mut other = terms(&state, &p);
        assert_eq!(other.front.lights[0].half_length, 0.0);
        other.front.lights[0].n_dot_h = 0.5;
        assert!(compare_terms(&state, &p, &other).is_ok());
        // Move the light off the axis: |h| grows to about 1e-3 (the angle between VP and
        // -VP_e is 0.005 / 5), and n.ĥ may differ by about 2.4e-7 (1 + 2 / 1e-3) = 4.8e-4
        // (sin(θ/2) = 1 to 1e-7) plus 1e-5 of itself; 0.9 times that passes, twice not.
        state.lights[0].position = Vec4::new(0.005, 0.0, -10.0, 1.0);
        let r = terms(&state, &p);
        let h = r.front.lights[0].half_length;
        assert!((0.9e-3..1.1e-3).contains(&h), "{h}");
        let allowed = halfway_error(h, 2.0) + tolerance(r.front.lights[0].n_dot_h, 1.0);
        assert!((4.3e-4..5.5e-4).contains(&allowed), "{allowed}");
        for (factor, ok) in [(0.9, true), (2.0, false)] {
            let mut other = r.clone();
            other.front.lights[0].n_dot_h += factor * allowed;
            assert_eq!(
                compare_terms(&state, &p, &other).is_ok(),
                ok,
                "factor {factor}"
            );
        }
    }

    fn shade_all(state: &LightingState, points: &[Point]) -> Vec<reference::Shaded> {
        points
            .iter()
            .map(|p| reference::shade_colored(state, p.position, p.normal, p.color))
            .collect()
    }

    #[test]
    fn compare_colors_accepts_the_reference_and_names_a_wrong_value() {
        let (mut state, _) = lit();
        state.light_model.two_side = true;
        let points = [
            Point::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z),
            Point::new(Vec3::new(1.0, 0.0, -5.0), Vec3::new(0.6, 0.0, 0.8)),
            Point::new(Vec3::new(0.0, 1.0, -5.0), Vec3::NEG_Z),
        ];
        let shaded = shade_all(&state, &points);
        let front: Vec<Vec4> = shaded.iter().map(|s| s.front.color).collect();
        let mut back: Vec<Vec4> = shaded.iter().map(|s| s.back.unwrap().color).collect();
        let position: Vec<Vec3> = points.iter().map(|p| p.position).collect();
        let normal: Vec<Vec3> = points.iter().map(|p| p.normal).collect();
        let aos = AosPoints {
            position: &position,
            normal: &normal,
            color: None,
        };
        let report = compare_colors(
            &state,
            &aos,
            &[
                (ColorOutput::Color, &front),
                (ColorOutput::BackColor, &back),
            ],
        );
        assert!(report.passed(), "{report}");
        assert_eq!(
            (report.values, report.at_step, report.failures),
            (2 * 3 * 4, 0, 0)
        );

        // The back face of point 1 lights -n: n.VP = -0.8, so it gets only the base
        // 0.2 * 0.2 (0.040000003 in f32; green channel); 0.0401 is 1e-4 off, far outside
        // 1e-6.
        assert_eq!(back[1].y, 0.2f32 * 0.2);
        back[1].y = 0.0401;
        let report = compare_colors(
            &state,
            &aos,
            &[
                (ColorOutput::Color, &front),
                (ColorOutput::BackColor, &back),
            ],
        );
        assert!(!report.passed());
        assert_eq!(report.failures, 1);
        let why = report.failure.as_deref().unwrap();
        assert!(
            why.starts_with("back_colors[1].g: reference 4.0000003e-2, other 4.01e-2"),
            "{why}"
        );
        let worst = report.streams[1].channels[1];
        assert_eq!(
            (worst.vertex, worst.reference, worst.other),
            (Some(1), 0.2f32 * 0.2, 0.0401)
        );
    }

    #[test]
    fn compare_colors_reports_bad_input_instead_of_panicking() {
        let (mut state, p) = lit();
        let colors = [Vec4::ZERO; 2];
        let position = [p.position; 2];
        let normal = [p.normal; 1];
        let short = AosPoints {
            position: &position,
            normal: &normal,
            color: None,
        };
        let report = compare_colors(&state, &short, &[(ColorOutput::Color, &colors)]);
        assert!(report.failure.unwrap().contains("normal has 1 elements"));
        let normal = [p.normal; 2];
        let points = AosPoints {
            position: &position,
            normal: &normal,
            color: None,
        };
        let report = compare_colors(&state, &points, &[(ColorOutput::Color, &colors[..1])]);
        assert_eq!(
            report.failure.as_deref(),
            Some("colors has 1 colors, but there are 2 points")
        );
        state.light_model.two_side = true;
        let report = compare_colors(&state, &points, &[(ColorOutput::Color, &colors)]);
        assert!(
            report
                .failure
                .unwrap()
                .contains("missing output back_colors")
        );
        state.material.shininess = 200.0;
        let report = compare_colors(&state, &points, &[(ColorOutput::Color, &colors)]);
        assert!(
            report
                .failure
                .unwrap()
                .starts_with("invalid state: material.shininess")
        );
    }

    #[test]
    fn the_clamp_does_not_pass_on_the_tolerance_of_the_terms() {
        // Diffuse 0.8 + base 0.04 with a second, identical light: 1.64 before the clamp,
        // so the color is exactly 1, and only the plain rule's 1e-5 of slack remains: the
        // 1e-5 of 1.64 the terms carry does not leak through the clamp. Without the clamp
        // 1.64 (1 - 5e-6) passes and 1.64 (1 - 2e-5) does not.
        let (mut state, p) = lit();
        state.lights.push(state.lights[0]);
        state.material.specular = Vec4::ZERO;
        let position = [p.position];
        let normal = [p.normal];
        let points = AosPoints {
            position: &position,
            normal: &normal,
            color: None,
        };
        let check = |state: &LightingState, v: f32| {
            let c = [Vec4::new(v, v, v, 1.0)];
            compare_colors(state, &points, &[(ColorOutput::Color, &c)]).passed()
        };
        assert!(check(&state, 1.0));
        assert!(check(&state, 1.0 - 0.9e-5));
        assert!(!check(&state, 1.0 - 1.2e-5));
        state.clamp_vertex_color = false;
        assert!(check(&state, 1.64 * (1.0 - 5e-6)));
        assert!(!check(&state, 1.64 * (1.0 - 2e-5)));
    }

    #[cfg(feature = "serde")]
    #[test]
    fn scene_outputs_compare_through_the_serde_wrapper() {
        let json = r#"{
            "material": { "specular": [1, 1, 1, 1], "shininess": 10 },
            "lights": [ { "position": [0, 0, 1, 0] } ],
            "vertices": [
                { "position": [0, 0, -5], "normal": [0, 0, 1] },
                { "position": [1, 0, -5], "normal": [0.6, 0, 0.8] }
            ]
        }"#;
        let scene = crate::scene::Scene::from_json(json).unwrap();
        let shaded: Vec<_> = scene
            .vertices
            .iter()
            .map(|v| reference::shade(&scene.state, v.position, v.normal))
            .collect();
        let mut out = crate::scene::ShadeOutput::from_shaded(&scene.state, &shaded);
        assert!(compare_shade_output(&scene, &out).passed());
        out.colors[0][0] -= 1e-3;
        assert!(!compare_shade_output(&scene, &out).passed());
    }

    /// Eight different points in front of a directional and a positional light, two-sided
    /// with separate specular, so that all six outputs differ.
    fn busy_batch() -> (LightingState, [Point; LANES]) {
        let mut state = LightingState::with_lights([
            Light::directional(Vec3::new(0.0, 0.6, 0.8)),
            Light::positional(Vec3::new(1.0, 2.0, 0.0)),
        ]);
        state.material.specular = Vec4::splat(0.5);
        state.material.shininess = 12.0;
        state.light_model.two_side = true;
        state.light_model.color_control = crate::state::ColorControl::SeparateSpecularColor;
        let points = core::array::from_fn(|i| {
            let t = i as f32;
            Point::new(
                Vec3::new(0.3 * t - 1.0, 0.5 - 0.1 * t, -4.0 - 0.2 * t),
                Vec3::new(0.1 * t - 0.4, 0.5, 0.8).normalize(),
            )
        });
        (state, points)
    }

    #[test]
    fn a_batch_is_built_lane_by_lane_from_points() {
        let (_, points) = busy_batch();
        let batch = PointBatch::from(points);
        for (i, p) in points.iter().enumerate() {
            assert_eq!(batch.position.lane(i), p.position);
            assert_eq!(batch.normal.lane(i), p.normal);
            assert_eq!(batch.color.lane(i), p.color);
        }
    }

    #[test]
    fn compare_batch_passes_the_kernel_and_names_a_wrong_lane() {
        let (state, points) = busy_batch();
        let shader = crate::Shader::new(&state).unwrap();
        let mut colors = shader.shade_batch(&PointBatch::from(points));
        let report = compare_batch(&state, &points, &colors);
        assert!(report.passed(), "{report}");
        assert_eq!(report.values, LANES * 6 * 4);
        let checks = check_batch(&state, &points, &colors).unwrap();
        assert_eq!(checks.len(), LANES * 6 * 4);
        assert!(checks.iter().all(|c| c.verdict != Verdict::Outside));
        // Only the first points.len() lanes are compared: the others may hold anything.
        assert!(compare_batch(&state, &points[..5], &colors).passed());

        let mut g = colors.back.secondary.g.to_array();
        g[5] += 0.01;
        colors.back.secondary.g = crate::f32x8::new(g);
        let report = compare_batch(&state, &points, &colors);
        assert_eq!(report.failures, 1, "{report}");
        let failure = report.failure.unwrap();
        assert!(failure.starts_with("back_secondary[5].g"), "{failure}");
        assert!(compare_batch(&state, &points[..5], &colors).passed());
    }

    #[test]
    fn compare_point_colors_reports_a_count_mismatch_instead_of_panicking() {
        let (state, points) = busy_batch();
        let shader = crate::Shader::new(&state).unwrap();
        let colors = shader.shade_batch(&PointBatch::from(points));
        let nine: Vec<Point> = points.iter().chain(&points[..1]).copied().collect();
        let report = compare_batch(&state, &nine, &colors);
        assert!(!report.passed());
        assert!(
            report
                .failure
                .as_deref()
                .is_some_and(|f| f.contains("has 8 colors, but there are 9 points")),
            "{report}"
        );
        assert!(check_batch(&state, &nine, &colors).is_err());
        let lanes: Vec<[Vec4; 6]> = (0..3).map(|i| lane_colors(&colors, i)).collect();
        assert!(!compare_point_colors(&state, &points[..4], &lanes).passed());
        assert!(compare_point_colors(&state, &points[..3], &lanes).passed());
    }
}
