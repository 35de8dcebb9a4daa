//! Prepared state: everything that depends only on the lighting state, computed once when
//! a [`Shader`](crate::Shader) is made, as Mesa's TnL does on a state change. The kernel
//! reads nothing else.
//!
//! Per light and face: the material × light color products (saturated at ±`FACTOR_LIMIT`,
//! as the reference's are). Per face: emission + material ambient × scene ambient, and the
//! shininess. Per light: its position divided by w, its kind (directional or positional),
//! its attenuation (a constant when the linear and quadratic factors are zero), its
//! normalized spot direction and cos(cutoff), and for a directional light the constant VP,
//! spot factor and, with an infinite viewer, the constant halfway vector. Constant factors
//! below `FLUSH_LIMIT` are flushed here as the kernel flushes the per-point ones.

use super::math::Exponent;
use crate::inline_list::InlineList;
use crate::reference::{
    FACTOR_LIMIT, FLUSH_LIMIT, cos_cutoff, dot_unit, normalize_or_zero, saturate_product,
};
use crate::state::{ColorMaterialMode, Light, LightingState, Material};
use glam::{Vec3, Vec4Swizzles};

/// A lighting state prepared for the kernel (the state must be valid).
#[derive(Clone, Debug)]
pub(crate) struct Prepared {
    pub lights: PreparedLights,
    /// The front face, then the back face (a copy of the front without two-sided lighting).
    pub faces: [PreparedFace; 2],
    pub two_sided: bool,
    /// `GL_COLOR_MATERIAL` is enabled: the kernel reads the point colors.
    pub color_material: bool,
    pub local_viewer: bool,
    pub separate_specular: bool,
    pub clamp_vertex_color: bool,
    pub normalize: bool,
    /// The kernel reads the eye-space positions: a local viewer or a positional light.
    /// Without either it lights from normals alone, and the front end leaves the
    /// positions untransformed.
    pub reads_position: bool,
}

/// How many prepared lights a [`Prepared`] holds inline: OpenGL's minimum `GL_MAX_LIGHTS`.
const INLINE_LIGHTS: usize = 8;

/// The prepared lights, in the state's order, read as a slice: up to [`INLINE_LIGHTS`] of
/// them inline, so that preparing such a state allocates nothing for them (an allocation
/// of eight prepared lights, 1.4 KB, is too large for the allocator's fast path); more in
/// a `Vec`.
///
/// The inline slots past the count are left uninitialized: filling them with a placeholder
/// light, as an earlier form did, cost a 168-byte copy per slot on every preparation
/// (callgrind: 11 `memcpy` calls per `Shader::new` for one light).
#[derive(Clone, Debug)]
#[expect(
    clippy::large_enum_variant,
    reason = "the inline variant is the point: no allocation for up to eight lights"
)]
pub(crate) enum PreparedLights {
    Inline(InlineList<PreparedLight, INLINE_LIGHTS>),
    Heap(Vec<PreparedLight>),
}

impl PreparedLights {
    /// No lights.
    #[inline(always)]
    fn new() -> Self {
        Self::Inline(InlineList::new())
    }

    /// Sets these to the prepared form of each of `lights`, in order: written in place when
    /// they fit inline, else collected into a `Vec`.
    #[inline(always)]
    fn set(&mut self, lights: &[Light], prepare: impl Fn(&Light) -> PreparedLight) {
        match self {
            Self::Inline(inline) if lights.len() <= INLINE_LIGHTS => {
                inline.clear();
                inline.extend_map(lights, prepare);
            }
            _ => *self = Self::Heap(lights.iter().map(prepare).collect()),
        }
    }
}

impl core::ops::Deref for PreparedLights {
    type Target = [PreparedLight];

    fn deref(&self) -> &[PreparedLight] {
        match self {
            Self::Inline(lights) => lights,
            Self::Heap(lights) => lights,
        }
    }
}

#[derive(Clone, Debug)]
pub(crate) struct PreparedFace {
    pub material: Material,
    /// The property that follows the point color under color material, if any.
    pub tracks: Option<ColorMaterialMode>,
    /// Whether the ambient, diffuse and specular products follow the point color.
    pub tracked: [bool; 3],
    /// emission + ambient × scene ambient.
    pub base: Vec3,
    pub emission: Vec3,
    pub scene_ambient: Vec3,
    pub ambient_times_scene: Vec3,
    pub shininess: Exponent,
}

#[derive(Clone, Copy, Debug)]
pub(crate) struct PreparedLight {
    pub geometry: LightGeometry,
    /// The light's ambient, diffuse and specular RGB.
    pub color: [Vec3; 3],
    /// Per face: material × light ambient, diffuse and specular.
    pub products: [[Vec3; 3]; 2],
}

#[derive(Clone, Copy, Debug)]
pub(crate) enum LightGeometry {
    /// w = 0: VP is the same for every point, and so is the spot factor.
    Directional {
        vp: Vec3,
        /// normalize(VP + (0, 0, 1)), used with an infinite viewer.
        h_infinite: Vec3,
        /// |VP + (0, 0, 1)|.
        half_length: f32,
        spot: f32,
        spot_cone_margin: f32,
    },
    /// w != 0: the light sits at `position` (already divided by w).
    Positional {
        position: Vec3,
        attenuation: Attenuation,
        cone: Option<Cone>,
    },
}

#[derive(Clone, Copy, Debug)]
pub(crate) enum Attenuation {
    /// k1 = k2 = 0: att = 1 / k0 everywhere.
    Constant(f32),
    Distance {
        k0: f32,
        k1: f32,
        k2: f32,
    },
}

#[derive(Clone, Copy, Debug)]
pub(crate) struct Cone {
    /// The unit spot direction ŝ.
    pub direction: Vec3,
    pub cos_cutoff: f32,
    /// The spot exponent.
    pub exponent: Exponent,
    /// The same, for computing the constant spot factor of a directional light.
    pub exponent_value: f32,
}

impl Prepared {
    /// A rough cost of one point, in nanoseconds on one core of a current x86 CPU with the
    /// AVX-512 backend, from the light kinds (fitted to the benchmark scenarios: 3.5 ns for
    /// one directional light, 5.5 for eight, 14 for eight spotlights). It sizes parallel
    /// tasks, nothing else.
    #[cfg(feature = "rayon")]
    pub(crate) fn estimated_ns_per_point(&self) -> f32 {
        let lights: f32 = self
            .lights
            .iter()
            .map(|l| match &l.geometry {
                LightGeometry::Directional { .. } => 0.4,
                LightGeometry::Positional { cone: None, .. } => 1.0,
                LightGeometry::Positional { cone: Some(_), .. } => 1.4,
            })
            .sum();
        let faces = if self.two_sided { 1.25 } else { 1.0 };
        2.8 + lights * faces
    }

    /// Prepares all of `state` but its lights, which [`Prepared::prepare_lights`] adds; the
    /// state must be one that [`LightingState::validate`] accepted.
    ///
    /// Two steps, so that the lights are written where the caller keeps them: built here
    /// and moved, as an earlier form did, they took two more copies (1.6 KB) per
    /// `Shader::new`.
    #[inline(always)]
    pub(crate) fn without_lights(state: &LightingState) -> Self {
        let two_side = state.light_model.two_side;
        let scene_ambient = state.light_model.ambient.xyz();
        let face = |index: usize| {
            let material = if index == 0 {
                state.material
            } else {
                *state.back()
            };
            let tracks = state.color_material.and_then(|cm| {
                let on = if index == 0 {
                    cm.face.includes_front()
                } else {
                    cm.face.includes_back()
                };
                on.then_some(cm.mode)
            });
            let tracked = match tracks {
                None | Some(ColorMaterialMode::Emission) => [false; 3],
                Some(ColorMaterialMode::Ambient) => [true, false, false],
                Some(ColorMaterialMode::Diffuse) => [false, true, false],
                Some(ColorMaterialMode::Specular) => [false, false, true],
                Some(ColorMaterialMode::AmbientAndDiffuse) => [true, true, false],
            };
            PreparedFace {
                material,
                tracks,
                tracked,
                base: material.emission.xyz()
                    + saturate_product(material.ambient.xyz() * scene_ambient),
                emission: material.emission.xyz(),
                scene_ambient,
                ambient_times_scene: saturate_product(material.ambient.xyz() * scene_ambient),
                shininess: Exponent::new(material.shininess),
            }
        };
        let front = face(0);
        let faces = [front.clone(), if two_side { face(1) } else { front }];
        Self {
            color_material: state.color_material.is_some(),
            lights: PreparedLights::new(),
            faces,
            two_sided: two_side,
            local_viewer: state.light_model.local_viewer,
            separate_specular: state.light_model.separate_specular(),
            clamp_vertex_color: state.clamp_vertex_color,
            normalize: state.normalize,
            reads_position: state.light_model.local_viewer
                || state.lights.iter().any(|l| !l.is_directional()),
        }
    }

    /// Prepares the lights of `state` (the state [`Prepared::without_lights`] prepared),
    /// replacing any there were.
    #[inline(always)]
    pub(crate) fn prepare_lights(&mut self, state: &LightingState) {
        let faces = &self.faces;
        self.lights.set(&state.lights, |l| prepare_light(l, faces));
    }
}

/// One light of a valid state, prepared for `faces` (the front face, then the back face).
#[inline(always)]
fn prepare_light(l: &Light, faces: &[PreparedFace; 2]) -> PreparedLight {
    let color = [l.ambient.xyz(), l.diffuse.xyz(), l.specular.xyz()];
    let product = |m: &Material| {
        [
            saturate_product(m.ambient.xyz() * color[0]),
            saturate_product(m.diffuse.xyz() * color[1]),
            saturate_product(m.specular.xyz() * color[2]),
        ]
    };
    let cone = l.is_spot().then(|| Cone {
        direction: normalize_or_zero(l.spot_direction),
        cos_cutoff: cone_cos_cutoff(l.spot_cutoff),
        exponent: Exponent::new(l.spot_exponent),
        exponent_value: l.spot_exponent,
    });
    let geometry = if l.is_directional() {
        let vp = normalize_or_zero(l.position.xyz());
        let h = vp + Vec3::Z;
        let (spot, spot_cone_margin) = match cone {
            None => (1.0, f32::INFINITY),
            Some(c) => {
                let t = dot_unit(-c.direction, l.position.xyz());
                let margin = t - c.cos_cutoff;
                let spot = if margin >= 0.0 {
                    flushed(t.max(0.0).powf(c.exponent_value))
                } else {
                    0.0
                };
                (spot, margin)
            }
        };
        LightGeometry::Directional {
            vp,
            h_infinite: normalize_or_zero(h),
            half_length: h.length(),
            spot,
            spot_cone_margin,
        }
    } else {
        let attenuation = if l.linear_attenuation == 0.0 && l.quadratic_attenuation == 0.0 {
            Attenuation::Constant(flushed(
                1.0 / l.constant_attenuation.max(1.0 / FACTOR_LIMIT),
            ))
        } else {
            Attenuation::Distance {
                k0: l.constant_attenuation,
                k1: l.linear_attenuation,
                k2: l.quadratic_attenuation,
            }
        };
        LightGeometry::Positional {
            position: l.position.xyz() / l.position.w,
            attenuation,
            cone,
        }
    };
    PreparedLight {
        geometry,
        color,
        products: [product(&faces[0].material), product(&faces[1].material)],
    }
}

/// A factor below [`FLUSH_LIMIT`] taken as 0, as the kernel takes the factors it computes
/// per point.
fn flushed(x: f32) -> f32 {
    if x < FLUSH_LIMIT { 0.0 } else { x }
}

/// [`cos_cutoff`]`(d)` for the whole cutoffs d = 0 ..= 90 degrees, as f32 bits (the test
/// `whole_degree_cosines_are_cos_cutoff` checks every one).
const WHOLE_DEGREE_COSINES: [u32; 91] = [
    0x3f800000, 0x3f7ff605, 0x3f7fd814, 0x3f7fa62f, 0x3f7f605c, 0x3f7f069e, 0x3f7e98fd, 0x3f7e1781,
    0x3f7d8235, 0x3f7cd925, 0x3f7c1c5c, 0x3f7b4beb, 0x3f7a67e2, 0x3f797051, 0x3f78654d, 0x3f7746ea,
    0x3f76153f, 0x3f74d063, 0x3f737871, 0x3f720d81, 0x3f708fb2, 0x3f6eff20, 0x3f6d5bec, 0x3f6ba635,
    0x3f69de1d, 0x3f6803ca, 0x3f66175e, 0x3f641901, 0x3f6208da, 0x3f5fe714, 0x3f5db3d7, 0x3f5b6f51,
    0x3f5919ae, 0x3f56b31d, 0x3f543bce, 0x3f51b3f3, 0x3f4f1bbd, 0x3f4c7360, 0x3f49bb13, 0x3f46f30a,
    0x3f441b7d, 0x3f4134a6, 0x3f3e3ebd, 0x3f3b39ff, 0x3f3826a7, 0x3f3504f3, 0x3f31d522, 0x3f2e9772,
    0x3f2b4c25, 0x3f27f37c, 0x3f248dbb, 0x3f211b24, 0x3f1d9bfe, 0x3f1a108d, 0x3f167918, 0x3f12d5e8,
    0x3f0f2744, 0x3f0b6d77, 0x3f07a8ca, 0x3f03d989, 0x3f000000, 0x3ef838f7, 0x3ef05e94, 0x3ee87171,
    0x3ee0722f, 0x3ed8616c, 0x3ed03fc9, 0x3ec80de9, 0x3ebfcc6f, 0x3eb77c01, 0x3eaf1d44, 0x3ea6b0df,
    0x3e9e377a, 0x3e95b1be, 0x3e8d2057, 0x3e8483ee, 0x3e77ba60, 0x3e665992, 0x3e54e6cd, 0x3e43636f,
    0x3e31d0d4, 0x3e20305b, 0x3e0e8365, 0x3df996a2, 0x3dd61305, 0x3db27eb6, 0x3d8edc7b, 0x3d565e3a,
    0x3d0ef2c6, 0x3c8ef859, 0x00000000,
];

/// [`cos_cutoff`] of a spotlight's cutoff (in [0, 90], as validation guarantees): a whole
/// number of degrees from the table, any other through `cos_cutoff`'s f64 `cos`.
fn cone_cos_cutoff(degrees: f32) -> f32 {
    let whole = degrees as u32;
    match WHOLE_DEGREE_COSINES.get(whole as usize) {
        Some(&bits) if whole as f32 == degrees => f32::from_bits(bits),
        _ => cos_cutoff(degrees),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec4;

    /// Inline storage up to eight lights and the heap beyond: every count reads back the
    /// state's lights, in order, and nothing more (with ASan, a read of an uninitialized
    /// slot past `len` would also show).
    #[test]
    fn prepared_lights_read_back_every_light_in_order() {
        for count in 0..=INLINE_LIGHTS + 2 {
            let state = LightingState::with_lights(
                (0..count).map(|i| Light::point(Vec3::new(i as f32, 1.0, 2.0), Vec4::ONE)),
            );
            let mut prepared = Prepared::without_lights(&state);
            assert!(prepared.lights.is_empty());
            prepared.prepare_lights(&state);
            assert_eq!(prepared.lights.len(), count);
            for (i, light) in prepared.lights.iter().enumerate() {
                match light.geometry {
                    LightGeometry::Positional { position, .. } => {
                        assert_eq!(
                            position,
                            Vec3::new(i as f32, 1.0, 2.0),
                            "light {i} of {count}"
                        );
                    }
                    LightGeometry::Directional { .. } => {
                        panic!("light {i} of {count} is directional")
                    }
                }
            }
            let copy = prepared.lights.clone();
            assert_eq!(copy.len(), count);
        }
    }

    #[test]
    fn whole_degree_cosines_are_cos_cutoff() {
        for d in 0..=90u32 {
            let degrees = d as f32;
            assert_eq!(
                cone_cos_cutoff(degrees).to_bits(),
                cos_cutoff(degrees).to_bits(),
                "{d} degrees"
            );
        }
        for degrees in [-0.0, 0.5, 29.999_998, 30.000_002, 44.5, 89.999_99] {
            assert_eq!(
                cone_cos_cutoff(degrees).to_bits(),
                cos_cutoff(degrees).to_bits(),
                "{degrees} degrees"
            );
        }
    }
}
