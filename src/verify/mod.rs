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
//! **1. Rounding of a dot product is relative to its inputs, not its result.** The bases of
//! the equation's powers and its diffuse factor are dot products with unit vectors computed
//! in float32: t = -VP·ŝ (the spot base), n·VP, and n·ĥ (the specular base). A float32
//! implementation may compute a unit vector about 2 ulp from the exact one
//! ([`UNIT_VECTOR_ERROR`] = 2.4e-7), so such a dot product may differ by
//! |n|·[`UNIT_VECTOR_ERROR`] *absolutely*. (The reference takes the two bases of powers, t
//! and n·ĥ, rounded once from f64, so that its own error does not use up that allowance.)
//! Every term downstream is then checked against the whole range of values the reference
//! formula takes over that interval of its bases (the formulas are monotone in each base,
//! so the ends suffice), and the 1e-5 / 1e-6 rule applies around that range. For a power
//! x^s with x near |n| this is exactly "x^s may add s·2.4e-7 relative" (float32 rounding of
//! the base amplified by the exponent): (1 + 2.4e-7)^s - 1 ≈ s·2.4e-7. It covers the spot
//! factor (exponent = spot exponent), the specular coefficient (exponent = shininess) and
//! everything downstream of them: the ambient and diffuse terms (scaled by the spot
//! factor), the specular term, and the final colors. For smaller bases it widens like
//! s·2.4e-7·|n|/x, which is what rounding does to a dot product near cancellation; for the
//! diffuse term, which is linear in n·VP, it only matters when att·|d_cm·d_cli|·|n| is
//! large.
//!
//! **Underflow** rounds absolutely: a float32 product below `f32::MIN_POSITIVE` is rounded
//! to a multiple of 2⁻¹⁴⁹, an error of up to 2⁻¹⁵⁰ however small the result. So n·VP and
//! n·ĥ may also differ by [`UNDERFLOW_ERROR`] = 3·2⁻¹⁴⁹ (n·ĥ by that times 2/|h|, for an
//! implementation that scales n·h by 1/|h| after the products). It only shows for normals
//! shorter than about 1e-38, whose dot products are subnormal: a specular base of 38 units
//! of 2⁻¹⁴⁹ is good to about 3%, and (n·ĥ)^s to about s·3%.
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
//!
//! # Where the rules live
//!
//! - `rules.rs`: the tolerances ([`RELATIVE_TOLERANCE`], [`ABSOLUTE_TOLERANCE`],
//!   [`UNIT_VECTOR_ERROR`], [`STEP_EPSILON`], [`ZERO_VECTOR_WINDOW`]; the flush limit is the
//!   reference's [`FLUSH_LIMIT`]), the plain rule ([`tolerance`]), and
//!   what a comparison speaks of: [`Point`], [`Quantity`], [`Step`], [`Verdict`].
//! - `ranges.rs`: rule 1 (the range of every quantity of a light over the uncertainty of
//!   its bases, the halfway vector's widening), rule 2 (which steps a point is at, and the
//!   reference on the other side of each) and rule 3 (flushed factors), and the judgement
//!   of a value against a range.
//! - `terms.rs`: the term comparison, [`compare_terms`] and [`check_terms`].
//! - `colors.rs`: the final-color rule (sums of ranges, then the clamp), [`check_colors`],
//!   [`compare_colors`] and the [`Report`].
//! - `batch.rs`: the same for a kernel-style batch result ([`compare_batch`],
//!   [`check_batch`], [`compare_point_colors`]), and `PointBatch::from([Point; 8])`.
//! - `scene.rs`: the scene-file comparison, [`compare_shade_output`] (feature `serde`).
//!
//! [`Terms`]: crate::reference::Terms
//! [`FLUSH_LIMIT`]: crate::reference::FLUSH_LIMIT
//! [`LightTerms::n_dot_vp_signed`]: crate::reference::LightTerms::n_dot_vp_signed
//! [`LightTerms::spot_cone_margin`]: crate::reference::LightTerms::spot_cone_margin

mod batch;
mod colors;
mod ranges;
mod rules;
#[cfg(feature = "serde")]
mod scene;
mod terms;
#[cfg(test)]
mod tests;

pub use batch::{check_batch, compare_batch, compare_point_colors, lane_colors};
pub use colors::{
    ColorCheck, Report, StreamReport, Worst, check_colors, compare_colors, required_streams,
};
pub use rules::{
    ABSOLUTE_TOLERANCE, Point, Quantity, RELATIVE_TOLERANCE, STEP_EPSILON, Step, UNDERFLOW_ERROR,
    UNIT_VECTOR_ERROR, Verdict, ZERO_VECTOR_WINDOW, ZeroVector, tolerance, within_tolerance,
};
#[cfg(feature = "serde")]
pub use scene::compare_shade_output;
pub use terms::{TermCheck, TermMismatch, TermsSummary, check_terms, compare_terms};

use crate::state::StateError;
use core::fmt;

/// Why a comparison could not pass.
#[derive(Clone, Debug, PartialEq)]
pub enum VerifyError {
    /// The state is not valid ([`LightingState::validate`](crate::LightingState::validate)).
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
