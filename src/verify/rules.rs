//! The tolerances, and the vocabulary of a comparison: points, quantities, steps and
//! verdicts.

use core::fmt;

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
/// crate's kernel takes a second-order step instead (or, from AVX-512's 14-bit estimate, a
/// Newton step in correction form), which has no such bias, and
/// `tests/kernel_vs_reference.rs` keeps those points as tests. For the same reason the
/// reference rounds t and n·ĥ once from f64: two float32 values of t, each within 2 ulp but
/// on opposite sides of the exact value, were found 3 ulps apart on the axis of an
/// exponent-128 spotlight, so the rule bounds an implementation's own error only when the
/// reference has next to none.
pub const UNIT_VECTOR_ERROR: f32 = 2.4e-7;

/// How far a dot product n·u with a unit vector may differ *absolutely* where its products
/// underflow: 3·2⁻¹⁴⁹ = 4.2e-45, three units of the subnormal spacing.
///
/// A float32 product whose exact value is below `f32::MIN_POSITIVE` is rounded to a multiple
/// of 2⁻¹⁴⁹ (IEEE 754's gradual underflow), so its error is up to 2⁻¹⁵⁰ however small the
/// result, not a fraction of it; a sum of subnormals is exact. One evaluation of n·u's three
/// products carries up to 1.5·2⁻¹⁴⁹ of it, so two may differ by 3·2⁻¹⁴⁹. It matters where
/// |n|·[`UNIT_VECTOR_ERROR`] is below the spacing, for normals shorter than about 1e-38:
/// a subnormal n·ĥ of 38 units is only good to a unit or so, and (n·ĥ)^s with it.
///
/// For n·ĥ the allowance is this times 2/|h|, since an implementation may take the
/// products with the unnormalized h and scale the sum by 1/|h| (the crate's kernel does).
pub const UNDERFLOW_ERROR: f32 = f32::from_bits(3);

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
pub(super) fn finite_max(a: f32, b: f32) -> f32 {
    match (a.is_finite(), b.is_finite()) {
        (true, true) => a.max(b),
        (true, false) => a,
        (false, true) => b,
        (false, false) => 0.0,
    }
}

pub use crate::data::Point;

/// One quantity of [`Terms`](crate::reference::Terms).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// [`FaceTerms::base`](crate::reference::FaceTerms::base): emission + scene ambient.
    Base,
    /// [`FaceTerms::alpha`](crate::reference::FaceTerms::alpha).
    Alpha,
    /// [`LightTerms::attenuation`](crate::reference::LightTerms::attenuation).
    Attenuation,
    /// [`LightTerms::spot`](crate::reference::LightTerms::spot).
    Spot,
    /// [`LightTerms::specular_gate`](crate::reference::LightTerms::specular_gate) (f_i).
    SpecularGate,
    /// [`LightTerms::n_dot_vp`](crate::reference::LightTerms::n_dot_vp).
    NDotVp,
    /// [`LightTerms::n_dot_h`](crate::reference::LightTerms::n_dot_h).
    NDotH,
    /// [`LightTerms::ambient`](crate::reference::LightTerms::ambient).
    Ambient,
    /// [`LightTerms::diffuse`](crate::reference::LightTerms::diffuse).
    Diffuse,
    /// [`LightTerms::specular`](crate::reference::LightTerms::specular).
    Specular,
    /// [`LightTerms::n_dot_vp_signed`](crate::reference::LightTerms::n_dot_vp_signed).
    NDotVpSigned,
    /// [`LightTerms::spot_cone_margin`](crate::reference::LightTerms::spot_cone_margin).
    SpotConeMargin,
    /// [`LightTerms::half_length`](crate::reference::LightTerms::half_length).
    HalfLength,
}

impl Quantity {
    /// Every quantity, in [`Terms`](crate::reference::Terms) order.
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

    /// The field name in [`FaceTerms`](crate::reference::FaceTerms) /
    /// [`LightTerms`](crate::reference::LightTerms).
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
    pub(super) fn uses_halfway(self) -> bool {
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
