//! The term comparison: one point's per-term breakdown against the reference's
//! ([`compare_terms`], [`check_terms`]).

use super::VerifyError;
use super::ranges::*;
use super::rules::*;
use crate::reference::{self, LightTerms, Terms};
use crate::state::{Face, LightingState};
use core::fmt;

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
