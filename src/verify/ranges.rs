//! The ranges behind the rules: how far each quantity of one light may be from the
//! reference's, given the uncertainty of its bases (rule 1), the steps it is at (rule 2)
//! and the factors that may be flushed (rule 3), and the judgement of a value against a
//! range.

use super::rules::*;
use crate::reference::{self, FACTOR_LIMIT, FLUSH_LIMIT, LightTerms, normalizes, saturate_product};
use crate::state::{Face, Light, LightingState, Material};
use glam::{Vec3, Vec4, Vec4Swizzles};

/// An interval of values. Ends may be infinite (an unbounded uncertainty); a NaN end makes
/// every comparison fail, as a NaN reference value must.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Range {
    pub(super) lo: f32,
    pub(super) hi: f32,
}

/// `a * b` for non-negative factors, with 0 · ∞ = 0 (a zero factor is exact; an infinite
/// one is an unbounded uncertainty of something it does not multiply).
pub(super) fn mul0(a: f32, b: f32) -> f32 {
    if a == 0.0 || b == 0.0 { 0.0 } else { a * b }
}

impl Range {
    pub(super) const UNBOUNDED: Range = Range {
        lo: f32::NEG_INFINITY,
        hi: f32::INFINITY,
    };

    pub(super) fn exact(v: f32) -> Self {
        Self { lo: v, hi: v }
    }

    pub(super) fn around(v: f32, d: f32) -> Self {
        if d == 0.0 {
            Self::exact(v)
        } else {
            Self {
                lo: v - d,
                hi: v + d,
            }
        }
    }

    pub(super) fn hull(self, o: Range) -> Self {
        Self {
            lo: self.lo.min(o.lo),
            hi: self.hi.max(o.hi),
        }
    }

    pub(super) fn max0(self) -> Self {
        Self {
            lo: self.lo.max(0.0),
            hi: self.hi.max(0.0),
        }
    }

    /// The product of two non-negative ranges.
    pub(super) fn mul(self, o: Range) -> Self {
        Self {
            lo: mul0(self.lo, o.lo),
            hi: mul0(self.hi, o.hi),
        }
    }

    /// A non-negative range times a signed constant.
    pub(super) fn scale(self, k: f32) -> Self {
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
    pub(super) fn pow(self, s: f32) -> Self {
        Self {
            lo: self.lo.powf(s),
            hi: self.hi.powf(s),
        }
    }

    /// Both ends saturated at [`FACTOR_LIMIT`], as the reference's factors are.
    pub(super) fn saturate(self) -> Self {
        Self {
            lo: self.lo.min(FACTOR_LIMIT),
            hi: self.hi.min(FACTOR_LIMIT),
        }
    }

    /// Reaching down to 0 where the low end is below [`FLUSH_LIMIT`] (rule 3): a factor
    /// that small may be flushed.
    pub(super) fn or_flushed(self) -> Self {
        Self {
            lo: if self.lo < FLUSH_LIMIT {
                self.lo.min(0.0)
            } else {
                self.lo
            },
            hi: self.hi,
        }
    }

    pub(super) fn add(self, o: Range) -> Self {
        Self {
            lo: self.lo + o.lo,
            hi: self.hi + o.hi,
        }
    }

    /// The largest finite magnitude of an end.
    pub(super) fn magnitude(self) -> f32 {
        finite_max(self.lo.abs(), self.hi.abs())
    }

    /// Widened by the relative tolerance of its own magnitude.
    pub(super) fn widen_relative(self) -> Self {
        let t = RELATIVE_TOLERANCE * self.magnitude();
        Self {
            lo: self.lo - t,
            hi: self.hi + t,
        }
    }

    pub(super) fn clamp01(self) -> Self {
        Self {
            lo: self.lo.clamp(0.0, 1.0),
            hi: self.hi.clamp(0.0, 1.0),
        }
    }

    pub(super) fn contains(self, v: f32) -> bool {
        self.lo <= v && v <= self.hi
    }
}

/// Whether `other` is within the tolerance of the range, and the bound on its side of
/// `reference`.
pub(super) fn judge(range: Range, reference: f32, other: f32) -> (bool, f32) {
    let t =
        (RELATIVE_TOLERANCE * finite_max(other.abs(), range.magnitude())).max(ABSOLUTE_TOLERANCE);
    judge_widened(range, t, reference, other)
}

/// Whether `other` is within `range` widened by `t` on both sides (or equal to `reference`),
/// and the bound on its side of `reference`.
pub(super) fn judge_widened(range: Range, t: f32, reference: f32, other: f32) -> (bool, f32) {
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

/// What depends on the point alone.
pub(super) struct PointContext {
    /// |n| as the equation uses it (1 or 0 with `GL_NORMALIZE`).
    pub(super) normal_length: f32,
    /// The normal is at the zero-vector step (`GL_NORMALIZE` only).
    pub(super) normal_step: bool,
    /// VP_e is at the zero-vector step (local viewer only).
    pub(super) eye_step: bool,
    pub(super) position: Vec3,
    pub(super) local_viewer: bool,
}

/// True when a squared length, computed exactly, is within [`ZERO_VECTOR_WINDOW`] of the
/// normalization limits `f32::MIN_POSITIVE` and `f32::MAX`.
pub(super) fn at_zero_vector_step(v: Vec3) -> bool {
    let len2 = v.as_dvec3().length_squared();
    let near = |limit: f64| (len2 - limit).abs() <= ZERO_VECTOR_WINDOW * limit;
    near(f64::from(f32::MIN_POSITIVE)) || near(f64::from(f32::MAX))
}

impl PointContext {
    pub(super) fn new(state: &LightingState, point: &Point) -> Self {
        let n = point.normal;
        let normal_length = if state.normalize {
            if normalizes(n.length_squared()) {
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
pub(super) struct FaceContext {
    pub(super) material: Material,
}

impl FaceContext {
    pub(super) fn new(state: &LightingState, face: Face, color: Vec4) -> Self {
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
pub(super) struct LightContext<'a> {
    pub(super) light: &'a Light,
    pub(super) cos_cutoff: f32,
    /// The number of computed unit vectors in h: VP, and VP_e with a local viewer.
    pub(super) halfway_vectors: f32,
    /// The zero-vector step this light is at, if any (VP or the normal).
    pub(super) zero_step: Option<ZeroVector>,
    /// VP_e is at the zero-vector step (affects the halfway quantities only).
    pub(super) eye_step: bool,
}

impl<'a> LightContext<'a> {
    pub(super) fn new(state: &'a LightingState, index: usize, p: &PointContext) -> Self {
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
    pub(super) fn zero_step_for(&self, q: Quantity) -> Option<ZeroVector> {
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
/// At the highlight's peak (|h| = 2) this is exactly [`UNIT_VECTOR_ERROR`], so (n·ĥ)^s
/// gets the power rule's s·2.4e-7 relative; as |h| -> 0 it grows like k·2.4e-7/|h|, and
/// is unbounded at |h| = 0, where ĥ is undefined.
pub(super) fn halfway_error(half_length: f32, k: f32) -> f32 {
    let sin = (1.0 - 0.25 * half_length * half_length).max(0.0).sqrt();
    UNIT_VECTOR_ERROR * (1.0 + k * sin / half_length)
}

/// The uncertainty of a dot product n·u with |n| = `n`: `n` · `relative` from the unit
/// vector's error, plus [`UNDERFLOW_ERROR`] · `underflow_scale` from products that may
/// underflow (rounded absolutely, which the relative part does not cover: for |n| below
/// about 1e-38 it even rounds to 0 in f32). Exactly 0 for n = 0, whose products are exact
/// zeros.
pub(super) fn dot_error(n: f32, relative: f32, underflow_scale: f32) -> f32 {
    if n == 0.0 {
        0.0
    } else {
        mul0(n, relative) + UNDERFLOW_ERROR * underflow_scale
    }
}

/// The material × light color products of one light for one face.
pub(super) fn products(fc: &FaceContext, light: &Light) -> [Vec3; 3] {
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
pub(super) struct Candidate {
    pub(super) terms: LightTerms,
    pub(super) inside: bool,
}

impl Candidate {
    pub(super) fn actual(t: &LightTerms, light: &Light) -> Self {
        Self {
            terms: *t,
            inside: !light.is_spot() || t.spot_cone_margin >= 0.0,
        }
    }

    /// The reference's terms with the f_i gate and/or the cone flipped, recomputed from
    /// the scalar factors with the reference's formulas and rounding order.
    pub(super) fn flipped(
        self,
        gate: bool,
        cone: bool,
        lc: &LightContext,
        fc: &FaceContext,
    ) -> Self {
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
pub(super) struct LightRanges {
    pub(super) attenuation: Range,
    pub(super) spot: Range,
    pub(super) specular_gate: Range,
    pub(super) n_dot_vp: Range,
    pub(super) n_dot_h: Range,
    pub(super) ambient: [Range; 3],
    pub(super) diffuse: [Range; 3],
    pub(super) specular: [Range; 3],
    pub(super) n_dot_vp_signed: Range,
    pub(super) spot_cone_margin: Range,
    pub(super) half_length: Range,
}

impl LightRanges {
    pub(super) fn new(
        c: &Candidate,
        lc: &LightContext,
        fc: &FaceContext,
        p: &PointContext,
    ) -> Self {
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
        let n_dot_vp_signed =
            Range::around(r.n_dot_vp_signed, dot_error(n, UNIT_VECTOR_ERROR, 1.0));
        let n_dot_vp = n_dot_vp_signed
            .max0()
            .saturate()
            .hull(Range::exact(r.n_dot_vp));
        // ĥ is uncertain by UNIT_VECTOR_ERROR (its own normalization) plus the error of the
        // per-point unit vectors in h, turned by up to 1/|h|.
        let halfway = halfway_error(r.half_length, lc.halfway_vectors);
        let n_dot_h = Range::around(r.n_dot_h, dot_error(n, halfway, 2.0 / r.half_length))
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
    pub(super) fn each(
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
pub(super) fn steps_at(r: &LightTerms, lc: &LightContext, p: &PointContext) -> (bool, bool) {
    let gate = r.n_dot_vp_signed.abs() <= STEP_EPSILON * p.normal_length.max(1.0);
    let cone = lc.light.is_spot() && r.spot_cone_margin.abs() <= STEP_EPSILON;
    (gate, cone)
}

/// The sides of the gate and cone steps to try besides the actual one.
pub(super) fn flips(gate: bool, cone: bool) -> impl Iterator<Item = (bool, bool)> {
    [(true, false), (false, true), (true, true)]
        .into_iter()
        .filter(move |&(g, c)| (g || c) && (!g || gate) && (!c || cone))
}
