//! The structure-of-arrays SIMD kernel: the whole lighting sum for 8 points at once, one
//! point per `wide::f32x8` lane.
//!
//! The kernel is written once, generic over a [`Sink`] that receives the base color and
//! every light's terms as they are computed. [`Shader::shade_batch`] uses a sink that only
//! accumulates (after monomorphization and inlining the unused terms are dead code, so the
//! fast path pays nothing for them); [`Shader::terms_batch`] uses one that records every
//! term per lane in the reference path's [`Terms`] layout, so the property tests compare
//! the very code that renders. Branches depend only on state (light kind, viewer mode,
//! color-material tracking), which is uniform across lanes; lane-varying decisions (the
//! f_i gate, the spot cone, zero vectors) are masks.

pub(crate) mod lanes;
pub(crate) mod math;

use crate::reference::{FaceTerms, LightTerms, Terms};
use crate::shader::{Attenuation, LightGeometry, PreparedFace, PreparedLight, Shader};
use crate::state::ColorMaterialMode;
use glam::Vec3;
use lanes::{BatchColors, ColorX8, FaceColorsX8, PointBatch, Vec3x8};
use wide::f32x8;

/// One light's terms for one face, in lanes. Colors are RGB in a [`Vec3x8`].
pub(crate) struct LightLanes {
    pub attenuation: f32x8,
    pub spot: f32x8,
    /// All-ones where f_i = 1.
    pub gate: f32x8,
    pub n_dot_vp: f32x8,
    pub n_dot_h: f32x8,
    /// att·spot, the factor of the ambient product.
    pub ambient_coefficient: f32x8,
    /// att·spot·(n⊙VP).
    pub diffuse_coefficient: f32x8,
    /// att·spot·f_i·(n⊙ĥ)^s.
    pub specular_coefficient: f32x8,
    pub ambient_product: Vec3x8,
    pub diffuse_product: Vec3x8,
    pub specular_product: Vec3x8,
    pub n_dot_vp_signed: f32x8,
    pub spot_cone_margin: f32x8,
    pub half_length: f32x8,
}

/// Receives what the kernel computes. Face 0 is the front, face 1 the back.
pub(crate) trait Sink {
    /// The face's emission + scene ambient, and its alpha.
    fn base(&mut self, face: usize, rgb: Vec3x8, alpha: f32x8);
    /// Light `index`'s terms for `face`.
    fn light(&mut self, face: usize, index: usize, terms: &LightLanes);
}

/// The fast path's sink: fused multiply-adds into the primary and secondary sums.
struct Accumulate {
    separate_specular: bool,
    primary: [Vec3x8; 2],
    secondary: [Vec3x8; 2],
    alpha: [f32x8; 2],
}

#[inline(always)]
fn fma3(k: f32x8, c: Vec3x8, acc: Vec3x8) -> Vec3x8 {
    Vec3x8 {
        x: k.mul_add(c.x, acc.x),
        y: k.mul_add(c.y, acc.y),
        z: k.mul_add(c.z, acc.z),
    }
}

impl Sink for Accumulate {
    #[inline(always)]
    fn base(&mut self, face: usize, rgb: Vec3x8, alpha: f32x8) {
        self.primary[face] = rgb;
        self.alpha[face] = alpha;
    }

    #[inline(always)]
    fn light(&mut self, face: usize, _index: usize, t: &LightLanes) {
        let p = fma3(t.ambient_coefficient, t.ambient_product, self.primary[face]);
        let p = fma3(t.diffuse_coefficient, t.diffuse_product, p);
        if self.separate_specular {
            self.secondary[face] = fma3(
                t.specular_coefficient,
                t.specular_product,
                self.secondary[face],
            );
            self.primary[face] = p;
        } else {
            self.primary[face] = fma3(t.specular_coefficient, t.specular_product, p);
        }
    }
}

impl Accumulate {
    #[inline(always)]
    fn finish(&self, face: usize, clamp: bool) -> FaceColorsX8 {
        let p = self.primary[face];
        let s = self.secondary[face];
        let mut primary = ColorX8 {
            r: p.x,
            g: p.y,
            b: p.z,
            a: self.alpha[face],
        };
        let mut secondary = ColorX8 {
            r: s.x,
            g: s.y,
            b: s.z,
            a: f32x8::ZERO,
        };
        if clamp {
            primary = primary.clamp01();
            secondary = secondary.clamp01();
        }
        let mut color = if self.separate_specular {
            ColorX8 {
                r: primary.r + secondary.r,
                g: primary.g + secondary.g,
                b: primary.b + secondary.b,
                a: primary.a,
            }
        } else {
            primary
        };
        if clamp && self.separate_specular {
            color = color.clamp01();
        }
        FaceColorsX8 {
            primary,
            secondary,
            color,
        }
    }
}

/// The test path's sink: every term of every lane, in the reference's layout.
struct Record {
    faces: [Vec<[LightTerms; 8]>; 2],
    base: [(Vec3x8, f32x8); 2],
}

impl Sink for Record {
    fn base(&mut self, face: usize, rgb: Vec3x8, alpha: f32x8) {
        self.base[face] = (rgb, alpha);
    }

    fn light(&mut self, face: usize, _index: usize, t: &LightLanes) {
        let lane = |v: f32x8, i: usize| v.as_array()[i];
        let rgb = |k: f32x8, c: &Vec3x8, i: usize| lane(k, i) * c.lane(i);
        self.faces[face].push(core::array::from_fn(|i| LightTerms {
            attenuation: lane(t.attenuation, i),
            spot: lane(t.spot, i),
            specular_gate: lane(t.gate & f32x8::ONE, i),
            n_dot_vp: lane(t.n_dot_vp, i),
            n_dot_h: lane(t.n_dot_h, i),
            ambient: rgb(t.ambient_coefficient, &t.ambient_product, i),
            diffuse: rgb(t.diffuse_coefficient, &t.diffuse_product, i),
            specular: rgb(t.specular_coefficient, &t.specular_product, i),
            n_dot_vp_signed: lane(t.n_dot_vp_signed, i),
            spot_cone_margin: lane(t.spot_cone_margin, i),
            half_length: lane(t.half_length, i),
        }));
    }
}

/// `v / |v|` in every lane, or zero where |v|² is not a normal, finite f32 (the reference
/// path's rule). Also returns |v|² and 1/|v| (0 where the vector was treated as zero).
#[inline(always)]
fn normalize_or_zero(v: Vec3x8) -> (Vec3x8, f32x8, f32x8) {
    let len2 = v.dot(v);
    let normal =
        len2.simd_ge(f32x8::splat(f32::MIN_POSITIVE)) & len2.simd_le(f32x8::splat(f32::MAX));
    let inv = math::rsqrt(len2) & normal;
    (v.scale(inv), len2, inv)
}

/// What a light's position makes of a point: VP, attenuation, spot factor and the halfway
/// vector, plus the diagnostics the step-function tests need.
struct Geometry {
    vp: Vec3x8,
    attenuation: f32x8,
    spot: f32x8,
    h_hat: Vec3x8,
    spot_cone_margin: f32x8,
    half_length: f32x8,
}

#[inline(always)]
fn geometry(light: &PreparedLight, v: Vec3x8, toward_eye: Option<Vec3x8>) -> Geometry {
    let z = Vec3x8::splat(Vec3::Z);
    match &light.geometry {
        LightGeometry::Directional {
            vp,
            h_infinite,
            half_length,
            spot,
            spot_cone_margin,
        } => {
            let vp_lanes = Vec3x8::splat(*vp);
            let (h_hat, half_length) = match toward_eye {
                Some(e) => {
                    let h = vp_lanes + e;
                    let (h_hat, len2, _) = normalize_or_zero(h);
                    (h_hat, len2.sqrt())
                }
                None => (Vec3x8::splat(*h_infinite), f32x8::splat(*half_length)),
            };
            Geometry {
                vp: vp_lanes,
                attenuation: f32x8::ONE,
                spot: f32x8::splat(*spot),
                h_hat,
                spot_cone_margin: f32x8::splat(*spot_cone_margin),
                half_length,
            }
        }
        LightGeometry::Positional {
            position,
            attenuation,
            cone,
        } => {
            let to_light = Vec3x8::splat(*position) - v;
            let (vp, len2, inv) = normalize_or_zero(to_light);
            let attenuation = match *attenuation {
                Attenuation::Constant(a) => f32x8::splat(a),
                Attenuation::Distance { k0, k1, k2 } => {
                    let max = f32x8::splat(f32::MAX);
                    // d = |v|²/|v|; where |v|² overflowed (inv = 0) d saturates like d².
                    let finite = len2.simd_le(max);
                    let d = finite.select(len2 * inv, max);
                    let d2 = len2.fast_min(max);
                    let denominator =
                        f32x8::splat(k2).mul_add(d2, f32x8::splat(k1).mul_add(d, f32x8::splat(k0)));
                    math::recip(denominator.fast_clamp(f32x8::splat(f32::MIN_POSITIVE), max))
                }
            };
            let (spot, spot_cone_margin) = match cone {
                None => (f32x8::ONE, f32x8::splat(f32::INFINITY)),
                Some(cone) => {
                    // The cone test compares u = (-(P - V)).ŝ with cos·|P - V| instead of
                    // t = u/|P - V| with cos: the correctly rounded sqrt keeps the exact cases
                    // exact (a point on the axis of a 0° cone, t = 0 at 90°), which the
                    // rsqrt estimate in t would miss by an ulp. A point at the light (VP = 0)
                    // takes the reference's t = 0.
                    let u = -to_light.dot(Vec3x8::splat(cone.direction));
                    let t = u * inv;
                    let cos = f32x8::splat(cone.cos_cutoff);
                    let cos_d = cos * len2.sqrt();
                    let at_light = inv.simd_eq(f32x8::ZERO);
                    let inside = at_light.select(cos.simd_le(f32x8::ZERO), u.simd_ge(cos_d));
                    let margin = at_light.select(-cos, (u - cos_d) * inv);
                    let power = cone.exponent.pow(t.fast_max(f32x8::ZERO));
                    (power & inside, margin)
                }
            };
            let h = vp + toward_eye.unwrap_or(z);
            let (h_hat, hlen2, _) = normalize_or_zero(h);
            Geometry {
                vp,
                attenuation,
                spot,
                h_hat,
                spot_cone_margin,
                half_length: hlen2.sqrt(),
            }
        }
    }
}

/// The material products of `light` for `face`: precomputed constants, or built per lane
/// from the point colors for the tracked property under color material.
#[inline(always)]
fn products(face: &PreparedFace, light: &PreparedLight, color: &ColorX8) -> [Vec3x8; 3] {
    let mut out = face_products(face, light);
    if let Some(mode) = face.tracks {
        let rgb = Vec3x8 {
            x: color.r,
            y: color.g,
            z: color.b,
        };
        let times = |c: Vec3| Vec3x8 {
            x: rgb.x * f32x8::splat(c.x),
            y: rgb.y * f32x8::splat(c.y),
            z: rgb.z * f32x8::splat(c.z),
        };
        match mode {
            ColorMaterialMode::Emission => {}
            ColorMaterialMode::Ambient => out[0] = times(light.color[0]),
            ColorMaterialMode::Diffuse => out[1] = times(light.color[1]),
            ColorMaterialMode::Specular => out[2] = times(light.color[2]),
            ColorMaterialMode::AmbientAndDiffuse => {
                out[0] = times(light.color[0]);
                out[1] = times(light.color[1]);
            }
        }
    }
    out
}

#[inline(always)]
fn face_products(face: &PreparedFace, light: &PreparedLight) -> [Vec3x8; 3] {
    let p = &light.products[face.index];
    [
        Vec3x8::splat(p[0]),
        Vec3x8::splat(p[1]),
        Vec3x8::splat(p[2]),
    ]
}

/// The face's emission + scene ambient and alpha, with color material applied.
#[inline(always)]
fn base(face: &PreparedFace, color: &ColorX8) -> (Vec3x8, f32x8) {
    let rgb = Vec3x8 {
        x: color.r,
        y: color.g,
        z: color.b,
    };
    let m = &face.material;
    let constant = Vec3x8::splat(face.base);
    match face.tracks {
        None | Some(ColorMaterialMode::Specular) => (constant, f32x8::splat(m.diffuse.w)),
        Some(ColorMaterialMode::Emission) => {
            let ambient = Vec3x8::splat(face.ambient_times_scene);
            (rgb + ambient, f32x8::splat(m.diffuse.w))
        }
        Some(ColorMaterialMode::Ambient) => (
            emission_plus_ambient(rgb, face.scene_ambient, face.emission),
            f32x8::splat(m.diffuse.w),
        ),
        Some(ColorMaterialMode::Diffuse) => (constant, color.a),
        Some(ColorMaterialMode::AmbientAndDiffuse) => (
            emission_plus_ambient(rgb, face.scene_ambient, face.emission),
            color.a,
        ),
    }
}

/// `emission + rgb * scene_ambient`, lane-wise, with the reference's rounding order
/// (product first, then the sum).
#[inline(always)]
fn emission_plus_ambient(rgb: Vec3x8, scene_ambient: Vec3, emission: Vec3) -> Vec3x8 {
    Vec3x8 {
        x: f32x8::splat(emission.x) + rgb.x * f32x8::splat(scene_ambient.x),
        y: f32x8::splat(emission.y) + rgb.y * f32x8::splat(scene_ambient.y),
        z: f32x8::splat(emission.z) + rgb.z * f32x8::splat(scene_ambient.z),
    }
}

impl Shader {
    /// The kernel: lights one batch, handing every term to `sink`. `FACES` (1, or 2 with
    /// two-sided lighting) is a constant so the face loops unroll and the sink's per-face
    /// accumulators stay in registers.
    #[inline(always)]
    pub(crate) fn run<S: Sink, const FACES: usize>(&self, batch: &PointBatch, sink: &mut S) {
        let v = batch.position;
        let n = if self.normalize {
            normalize_or_zero(batch.normal).0
        } else {
            batch.normal
        };
        let faces = &self.faces[..FACES];
        for face in faces {
            let (rgb, alpha) = base(face, &batch.color);
            sink.base(face.index, rgb, alpha);
        }
        let toward_eye = self.local_viewer.then(|| normalize_or_zero(-v).0);
        for (index, light) in self.lights.iter().enumerate() {
            let g = geometry(light, v, toward_eye);
            let n_dot_vp_front = n.dot(g.vp);
            let n_dot_h_front = n.dot(g.h_hat);
            let scale = g.attenuation * g.spot;
            for face in faces {
                // The back face lights -n: both dot products change sign.
                let (n_dot_vp_signed, n_dot_h_signed) = if face.index == 0 {
                    (n_dot_vp_front, n_dot_h_front)
                } else {
                    (-n_dot_vp_front, -n_dot_h_front)
                };
                let gate = n_dot_vp_signed.simd_gt(f32x8::ZERO);
                let n_dot_vp = n_dot_vp_signed.fast_max(f32x8::ZERO);
                let n_dot_h = n_dot_h_signed.fast_max(f32x8::ZERO);
                let power = face.shininess.pow(n_dot_h);
                let [ambient_product, diffuse_product, specular_product] =
                    products(face, light, &batch.color);
                sink.light(
                    face.index,
                    index,
                    &LightLanes {
                        attenuation: g.attenuation,
                        spot: g.spot,
                        gate,
                        n_dot_vp,
                        n_dot_h,
                        ambient_coefficient: scale,
                        diffuse_coefficient: scale * n_dot_vp,
                        specular_coefficient: scale * (power & gate),
                        ambient_product,
                        diffuse_product,
                        specular_product,
                        n_dot_vp_signed,
                        spot_cone_margin: g.spot_cone_margin,
                        half_length: g.half_length,
                    },
                );
            }
        }
    }

    /// Lights 8 points at once.
    #[inline]
    pub fn shade_batch(&self, batch: &PointBatch) -> BatchColors {
        if self.faces.len() == 2 {
            self.shade_faces::<2>(batch)
        } else {
            self.shade_faces::<1>(batch)
        }
    }

    #[inline(always)]
    fn shade_faces<const FACES: usize>(&self, batch: &PointBatch) -> BatchColors {
        let mut acc = Accumulate {
            separate_specular: self.separate_specular,
            primary: [Vec3x8::default(); 2],
            secondary: [Vec3x8::default(); 2],
            alpha: [f32x8::ZERO; 2],
        };
        self.run::<_, FACES>(batch, &mut acc);
        BatchColors {
            front: acc.finish(0, self.clamp_vertex_color),
            back: if FACES == 2 {
                acc.finish(1, self.clamp_vertex_color)
            } else {
                FaceColorsX8::default()
            },
        }
    }

    /// The per-term breakdown of [`Shader::shade_batch`], lane by lane, computed by the same
    /// kernel code. Meant for tests and verification; it allocates.
    pub fn terms_batch(&self, batch: &PointBatch) -> [Terms; 8] {
        let mut rec = Record {
            faces: [Vec::new(), Vec::new()],
            base: [(Vec3x8::default(), f32x8::ZERO); 2],
        };
        if self.faces.len() == 2 {
            self.run::<_, 2>(batch, &mut rec);
        } else {
            self.run::<_, 1>(batch, &mut rec);
        }
        let face = |f: usize, i: usize| FaceTerms {
            base: rec.base[f].0.lane(i),
            alpha: rec.base[f].1.as_array()[i],
            lights: rec.faces[f].iter().map(|l| l[i]).collect(),
        };
        core::array::from_fn(|i| Terms {
            front: face(0, i),
            back: (self.faces.len() > 1).then(|| face(1, i)),
            separate_specular: self.separate_specular,
            clamp_vertex_color: self.clamp_vertex_color,
        })
    }
}
