//! The color comparison: the final colors of many points against the reference's
//! ([`check_colors`]), summarized in a [`Report`] ([`compare_colors`]).

use super::VerifyError;
use super::ranges::*;
use super::rules::*;
use crate::data::ColorOutput;
use crate::drivers::AosPoints;
use crate::reference::{self, FaceColors, FaceTerms};
use crate::state::{Face, LightingState};
use core::fmt;
use glam::Vec4;

/// The per-point ranges of one face's final colors.
pub(super) struct FaceRanges {
    /// Primary, secondary and color sum, RGBA: without accepting any step, and accepting
    /// every step the reference is at.
    strict: [[Range; 4]; 3],
    stepped: [[Range; 4]; 3],
    /// The first step a light of this face is at, if any.
    step: Option<Step>,
}

/// The unclamped contributions of one light to the primary and secondary RGB, each term
/// widened by the relative tolerance of its own magnitude.
pub(super) fn contributions(ranges: &LightRanges, separate: bool) -> [[Range; 3]; 2] {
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

pub(super) fn face_ranges(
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
pub(super) fn judge_final(range: Range, reference: f32, other: f32) -> (bool, f32) {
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
    /// ([`compare_shade_output`](super::compare_shade_output)); [`compare_colors`] requires
    /// them all.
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
pub(super) fn compare_streams(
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
