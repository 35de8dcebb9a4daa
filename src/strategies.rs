//! Proptest strategies for lighting states and shading points (feature `proptest`).
//!
//! They generate what the kernel-versus-reference property tests need, and what any other
//! implementation of the lighting equation can be tested with: every [`LightingState`]
//! passes [`LightingState::validate`], and the points are generated *relative to a state*,
//! so that the places where the equation is delicate are hit on purpose, not by luck:
//!
//! - points exactly at a positional light (VP is the zero vector, the attenuation is
//!   1/k0 or its `f32::MIN_POSITIVE` clamp),
//! - grazing points, whose normal is perpendicular to VP for one light (the f_i gate),
//! - points facing away from the viewer, and the light behind them (two-sided lighting),
//! - points where the light is opposite the viewer, so the halfway vector h = VP + VP_e is
//!   zero or nearly so,
//! - the point at the eye (VP_e is the zero vector with a local viewer),
//! - points on the cone of a spotlight (t = cos(cutoff), the cone's step), and on its
//!   axis (t = 1, where t^exponent is steepest),
//! - normals at the peak of a highlight (n along ĥ, where (n·ĥ)^shininess is steepest),
//! - non-unit normals when `GL_NORMALIZE` is off.
//!
//! Values include the boundaries exactly: spot cutoffs 0, 90 and 180, spot exponents and
//! shininess 0 and 128, zero attenuation factors (never all three on a positional light,
//! which [`LightingState::validate`] rejects), and, when [`Config::unusual_colors`] is on,
//! occasional colors outside [0, 1].
//!
//! A [`Config`] restricts what is generated: the number of lights, the light kinds, the
//! light-model features and the value ranges.
//!
//! ```
//! use gl_lighting::strategies::{state_and_points, Config};
//! use proptest::strategy::{Strategy, ValueTree};
//! use proptest::test_runner::TestRunner;
//!
//! let mut runner = TestRunner::deterministic();
//! let (state, points) = state_and_points(&Config::default(), 8)
//!     .new_tree(&mut runner)
//!     .unwrap()
//!     .current();
//! assert!(state.validate().is_ok());
//! assert_eq!(points.len(), 8);
//! ```
//!
//! # Why normal lengths are capped by the shininess
//!
//! Without `GL_NORMALIZE` the specular term grows like |n|^shininess, and a normal of
//! length 4 with shininess 128 gives 4^128 = 2^256, far past `f32::MAX` (about 2^128). At
//! that point the reference saturates at `f32::MAX` and the kernel's power saturates in
//! its own way; neither is a meaningful lighting result. The point strategies therefore
//! keep |n|^s <= [`Config::normal_power_limit`] (2^16 by default) for the largest
//! shininess of the state, so overflow is never confused with an accuracy problem. Set the
//! limit to `f32::INFINITY` to generate the full [`Config::normal_length`] range anyway.

use crate::state::{
    ColorControl, ColorMaterial, ColorMaterialMode, Face, Light, LightModel, LightingState,
    Material,
};
use crate::verify::Point;
use glam::{Vec3, Vec4, Vec4Swizzles};
use proptest::prelude::*;
use proptest::strategy::{BoxedStrategy, Just, Union};

/// What the strategies generate. [`Config::default`] enables everything.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// The number of enabled lights, at least (inclusive).
    pub min_lights: usize,
    /// The number of enabled lights, at most (inclusive). Default 8, OpenGL's guaranteed
    /// minimum of `GL_MAX_LIGHTS`.
    pub max_lights: usize,
    /// Generate directional lights (`GL_POSITION.w = 0`).
    pub directional: bool,
    /// Generate positional lights (`GL_POSITION.w != 0`, including w other than 1).
    pub positional: bool,
    /// Generate spotlights (cutoff in [0, 90]) as well as cutoff 180. Applies to both kinds,
    /// since OpenGL applies the cone to directional lights too.
    pub spot: bool,
    /// Allow `GL_LIGHT_MODEL_LOCAL_VIEWER`.
    pub local_viewer: bool,
    /// Allow `GL_LIGHT_MODEL_TWO_SIDE` (and a separate back material).
    pub two_side: bool,
    /// Allow `GL_SEPARATE_SPECULAR_COLOR`.
    pub separate_specular: bool,
    /// Allow `GL_COLOR_MATERIAL`, with every face and mode.
    pub color_material: bool,
    /// Allow `GL_NORMALIZE`.
    pub normalize: bool,
    /// Allow `GL_CLAMP_VERTEX_COLOR` to be off (it is on by default in OpenGL).
    pub unclamped: bool,
    /// Occasionally generate color channels in [-0.5, 1.5] instead of [0, 1].
    pub unusual_colors: bool,
    /// The kinds of points to generate, with relative weights. The default,
    /// [`Config::ALL_POINT_KINDS`], is free points about a third of the time and every
    /// special kind of the module docs the rest.
    pub point_kinds: Vec<(u32, PointKind)>,
    /// `GL_SPOT_EXPONENT` range, inclusive, within [0, 128]; both ends are generated
    /// exactly as well as values between.
    pub spot_exponent: (f32, f32),
    /// `GL_SHININESS` range, inclusive, within [0, 128]; both ends are generated exactly.
    pub shininess: (f32, f32),
    /// Point coordinates and light positions lie in [-extent, extent].
    pub extent: f32,
    /// The range of normal lengths when they are not unit (GL_NORMALIZE off); default
    /// [0.25, 4]. About half the normals are exactly unit length.
    pub normal_length: (f32, f32),
    /// Upper bound of |n|^shininess for generated normals (see the module docs).
    pub normal_power_limit: f32,
    /// Attenuation factors lie in [0, max_attenuation] (or are exactly 0 or, for k0, 1).
    pub max_attenuation: f32,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            min_lights: 0,
            max_lights: 8,
            directional: true,
            positional: true,
            spot: true,
            local_viewer: true,
            two_side: true,
            separate_specular: true,
            color_material: true,
            normalize: true,
            unclamped: true,
            unusual_colors: true,
            point_kinds: Self::ALL_POINT_KINDS.to_vec(),
            spot_exponent: (0.0, 128.0),
            shininess: (0.0, 128.0),
            extent: 10.0,
            normal_length: (0.25, 4.0),
            normal_power_limit: 65536.0,
            max_attenuation: 2.0,
        }
    }
}

impl Config {
    /// Every point kind, with the default weights.
    pub const ALL_POINT_KINDS: [(u32, PointKind); 9] = [
        (8, PointKind::Free),
        (2, PointKind::BackFacing),
        (3, PointKind::Grazing),
        (2, PointKind::AtLight),
        (2, PointKind::OppositeViewer),
        (1, PointKind::AtEye),
        (2, PointKind::ConeEdge),
        (2, PointKind::SpotAxis),
        (3, PointKind::Highlight),
    ];

    /// OpenGL's default light model and settings only: no local viewer, one-sided, single
    /// color, no color material, no normalize, clamped, colors in [0, 1]. Lights, materials
    /// and points still vary.
    pub fn basic() -> Self {
        Self {
            local_viewer: false,
            two_side: false,
            separate_specular: false,
            color_material: false,
            normalize: false,
            unclamped: false,
            unusual_colors: false,
            ..Self::default()
        }
    }

    /// The same configuration with the number of lights fixed to `n`.
    pub fn with_lights(self, n: usize) -> Self {
        Self {
            min_lights: n,
            max_lights: n,
            ..self
        }
    }
}

/// A boolean that is `false` unless `allowed`, else either value.
fn flag(allowed: bool) -> BoxedStrategy<bool> {
    if allowed {
        any::<bool>().boxed()
    } else {
        Just(false).boxed()
    }
}

/// A float in [lo, hi] (both ends reachable) on a grid of 2^24 steps, shrinking toward
/// `lo`.
///
/// Built from an integer because proptest 1.12's own float range sampler can trip a
/// debug assertion (`self.low - result < initial.step`) on some seeds.
pub fn uniform(lo: f32, hi: f32) -> BoxedStrategy<f32> {
    const STEPS: u32 = 1 << 24;
    if lo >= hi {
        return Just(lo).boxed();
    }
    (0..=STEPS)
        .prop_map(move |i| {
            if i == STEPS {
                hi
            } else {
                (lo + (hi - lo) * (i as f32 / STEPS as f32)).min(hi)
            }
        })
        .boxed()
}

/// One color channel: mostly in [0, 1] (exactly 0 and 1 included), occasionally in
/// [-0.5, 1.5] when `unusual` is set.
fn channel(unusual: bool) -> BoxedStrategy<f32> {
    let usual = prop_oneof![
        6 => uniform(0.0, 1.0),
        1 => Just(0.0f32),
        1 => Just(1.0f32),
    ];
    if unusual {
        prop_oneof![9 => usual, 1 => uniform(-0.5, 1.5)].boxed()
    } else {
        usual.boxed()
    }
}

/// An RGBA color as [`Config::unusual_colors`] allows.
pub fn color(config: &Config) -> BoxedStrategy<Vec4> {
    let c = channel(config.unusual_colors);
    (c.clone(), c.clone(), c.clone(), c)
        .prop_map(|(r, g, b, a)| Vec4::new(r, g, b, a))
        .boxed()
}

/// A `GL_SPOT_EXPONENT` or `GL_SHININESS` in `range` (within [0, 128]): both ends exactly,
/// some integers, fractional values below 1 (where x^s is steepest near x = 0) when the
/// range reaches them, and values between.
pub fn exponent(range: (f32, f32)) -> BoxedStrategy<f32> {
    let lo = range.0.clamp(0.0, 128.0);
    let hi = range.1.clamp(lo, 128.0);
    if lo == hi {
        return Just(lo).boxed();
    }
    let mut options: Vec<(u32, BoxedStrategy<f32>)> = vec![
        (4, uniform(lo, hi)),
        (1, Just(lo).boxed()),
        (1, Just(hi).boxed()),
        (1, uniform(lo, hi.min(lo + 1.0))),
    ];
    let (first, last) = (lo.ceil() as u8, hi.floor() as u8);
    if first <= last {
        options.push((1, (first..=last).prop_map(f32::from).boxed()));
    }
    Union::new_weighted(options).boxed()
}

/// A vector with coordinates in [-extent, extent].
fn coordinates(extent: f32) -> BoxedStrategy<Vec3> {
    // Sign and magnitude, so that coordinates shrink toward 0.
    let c = (any::<bool>(), uniform(0.0, extent)).prop_map(|(neg, x)| if neg { -x } else { x });
    (c.clone(), c.clone(), c)
        .prop_map(|(x, y, z)| Vec3::new(x, y, z))
        .boxed()
}

/// A unit vector in a random direction (not uniformly distributed on the sphere, which no
/// test here needs).
fn direction() -> BoxedStrategy<Vec3> {
    coordinates(1.0)
        .prop_map(|v| v.try_normalize().unwrap_or(Vec3::Z))
        .boxed()
}

/// A spot cutoff in degrees for a light that is a spotlight: [0, 90] with exactly 0 and 90.
fn spot_cutoff() -> BoxedStrategy<f32> {
    prop_oneof![
        4 => uniform(0.0, 90.0),
        1 => Just(0.0f32),
        1 => Just(90.0f32),
    ]
    .boxed()
}

/// How a generated light treats the spot cone.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Cone {
    /// A cutoff in [0, 90].
    On,
    /// Either, as [`Config::spot`] allows.
    Any,
}

/// The attenuation factors (k0, k1, k2), each sometimes exactly zero.
fn attenuation(max: f32) -> BoxedStrategy<(f32, f32, f32)> {
    let k0 = prop_oneof![2 => Just(1.0f32), 1 => Just(0.0f32), 3 => uniform(0.0, max)];
    let k = || prop_oneof![1 => Just(0.0f32), 2 => uniform(0.0, max)];
    (k0, k(), k()).boxed()
}

fn light_of(config: &Config, positional: bool, cone: Cone) -> BoxedStrategy<Light> {
    let extent = config.extent;
    let cone_on: BoxedStrategy<bool> = match cone {
        Cone::On => Just(true).boxed(),
        Cone::Any if config.spot => prop_oneof![1 => Just(false), 2 => Just(true)].boxed(),
        Cone::Any => Just(false).boxed(),
    };
    // GL_POSITION: a positional light at `at` (w = 1 mostly, also other w, negative too);
    // a directional light from a random direction, the default +z, -z (opposite the
    // infinite viewer: h = 0 everywhere), or the zero vector (VP = 0 everywhere).
    let position: BoxedStrategy<Vec4> = if positional {
        let w = prop_oneof![6 => Just(1.0f32), 2 => uniform(0.25, 4.0), 1 => Just(-1.0f32)];
        (coordinates(extent), w)
            .prop_map(|(at, w)| (at * w).extend(w))
            .boxed()
    } else {
        let d = prop_oneof![
            8 => (direction(), uniform(0.25, 4.0)).prop_map(|(d, k)| d * k),
            1 => Just(Vec3::Z),
            1 => Just(Vec3::NEG_Z),
            1 => Just(Vec3::ZERO),
        ];
        d.prop_map(|d| d.extend(0.0)).boxed()
    };
    // The cone axis points into the scene (toward a target near the origin) with some
    // jitter, so that a useful fraction of points is inside the cone.
    let aim = (coordinates(extent * 0.5), direction(), uniform(0.0, 0.5));
    let c = || color(config);
    (
        (c(), c(), c()),
        position,
        (cone_on, spot_cutoff(), exponent(config.spot_exponent), aim),
        attenuation(config.max_attenuation),
    )
        .prop_map(
            move |((ambient, diffuse, specular), position, (cone, cutoff, x, aim), k)| {
                let (target, jitter, amount) = aim;
                let axis = if position.w != 0.0 {
                    target - position.xyz() / position.w
                } else {
                    -position.xyz()
                } + jitter * amount * (1.0 + target.length());
                let spot_direction = if axis.length_squared() > 1e-6 {
                    axis
                } else {
                    Vec3::NEG_Z
                };
                let (mut k0, k1, k2) = k;
                if position.w != 0.0 && k0 == 0.0 && k1 == 0.0 && k2 == 0.0 {
                    // All-zero attenuation is invalid on a positional light.
                    k0 = 1.0;
                }
                Light {
                    ambient,
                    diffuse,
                    specular,
                    position,
                    spot_direction,
                    spot_exponent: x,
                    spot_cutoff: if cone { cutoff } else { 180.0 },
                    constant_attenuation: k0,
                    linear_attenuation: k1,
                    quadratic_attenuation: k2,
                }
            },
        )
        .boxed()
}

/// A directional light (w = 0), a spotlight or not as [`Config::spot`] allows.
pub fn directional_light(config: &Config) -> BoxedStrategy<Light> {
    light_of(config, false, Cone::Any)
}

/// A positional light (w != 0), a spotlight or not as [`Config::spot`] allows.
pub fn positional_light(config: &Config) -> BoxedStrategy<Light> {
    light_of(config, true, Cone::Any)
}

/// A spotlight (cutoff in [0, 90]), positional or directional as the config allows.
pub fn spot_light(config: &Config) -> BoxedStrategy<Light> {
    light_kinds(config, Cone::On)
}

/// Any light the config allows. With neither [`Config::directional`] nor
/// [`Config::positional`] set, directional lights are generated.
pub fn light(config: &Config) -> BoxedStrategy<Light> {
    light_kinds(config, Cone::Any)
}

/// Positional and/or directional lights with the given cone, as the config allows
/// (directional when it allows neither).
fn light_kinds(config: &Config, cone: Cone) -> BoxedStrategy<Light> {
    let mut kinds = Vec::new();
    if config.positional {
        kinds.push(light_of(config, true, cone));
    }
    if config.directional || kinds.is_empty() {
        kinds.push(light_of(config, false, cone));
    }
    Union::new(kinds).boxed()
}

/// A material: colors as [`color`], shininess as [`exponent`].
pub fn material(config: &Config) -> BoxedStrategy<Material> {
    let c = || color(config);
    (c(), c(), c(), c(), exponent(config.shininess))
        .prop_map(
            |(ambient, diffuse, specular, emission, shininess)| Material {
                ambient,
                diffuse,
                specular,
                emission,
                shininess,
            },
        )
        .boxed()
}

/// A light model: scene ambient, and local viewer, two-sided lighting and separate
/// specular each on or off as the config allows.
pub fn light_model(config: &Config) -> BoxedStrategy<LightModel> {
    (
        color(config),
        flag(config.local_viewer),
        flag(config.two_side),
        flag(config.separate_specular),
    )
        .prop_map(|(ambient, local_viewer, two_side, separate)| LightModel {
            ambient,
            local_viewer,
            two_side,
            color_control: if separate {
                ColorControl::SeparateSpecularColor
            } else {
                ColorControl::SingleColor
            },
        })
        .boxed()
}

/// `GL_COLOR_MATERIAL`: off, or any face with any mode (off only, unless the config
/// allows it).
pub fn color_material(config: &Config) -> BoxedStrategy<Option<ColorMaterial>> {
    if !config.color_material {
        return Just(None).boxed();
    }
    let face = prop_oneof![
        Just(Face::Front),
        Just(Face::Back),
        Just(Face::FrontAndBack)
    ];
    let mode = prop_oneof![
        Just(ColorMaterialMode::Emission),
        Just(ColorMaterialMode::Ambient),
        Just(ColorMaterialMode::Diffuse),
        Just(ColorMaterialMode::Specular),
        Just(ColorMaterialMode::AmbientAndDiffuse),
    ];
    prop_oneof![
        1 => Just(None),
        2 => (face, mode).prop_map(|(face, mode)| Some(ColorMaterial { face, mode })),
    ]
    .boxed()
}

/// A whole lighting state with [`Config::min_lights`] ..= [`Config::max_lights`] lights.
pub fn lighting_state(config: &Config) -> BoxedStrategy<LightingState> {
    let lights = proptest::collection::vec(
        light(config),
        config.min_lights..=config.max_lights.max(config.min_lights),
    );
    let back_material = if config.two_side {
        proptest::option::of(material(config)).boxed()
    } else {
        Just(None).boxed()
    };
    (
        light_model(config),
        material(config),
        back_material,
        lights,
        color_material(config),
        flag(config.normalize),
        flag(config.unclamped),
    )
        .prop_map(
            |(
                light_model,
                material,
                back_material,
                lights,
                color_material,
                normalize,
                unclamped,
            )| {
                LightingState {
                    light_model,
                    material,
                    back_material,
                    lights,
                    color_material,
                    normalize,
                    clamp_vertex_color: !unclamped,
                }
            },
        )
        .boxed()
}

/// Where a generated point sits relative to the state (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PointKind {
    /// Anywhere in the extent, with a random normal.
    Free,
    /// The normal points away from the viewer (n · VP_e < 0).
    BackFacing,
    /// The normal is perpendicular to VP for one light (up to rounding).
    Grazing,
    /// Exactly at a positional light: VP is the zero vector.
    AtLight,
    /// The light is opposite the viewer: VP ≈ -VP_e, so h ≈ 0 (exactly 0 sometimes).
    OppositeViewer,
    /// At the eye, the origin: VP_e is the zero vector with a local viewer.
    AtEye,
    /// On the cone of a positional spotlight: t = cos(cutoff) up to rounding.
    ConeEdge,
    /// On the axis of a positional spotlight: t = 1, where t^exponent is steepest.
    SpotAxis,
    /// The normal along the halfway vector of one light: n.ĥ = |n|, the peak of the
    /// highlight, where (n.ĥ)^shininess is steepest.
    Highlight,
}

/// What the point builder needs of a light: its position divided by w, or its direction.
#[derive(Clone, Copy, Debug)]
enum Source {
    At(Vec3),
    Toward(Vec3),
}

/// A positional spotlight's apex, unit axis and cutoff angle, for points on its cone.
#[derive(Clone, Copy, Debug)]
struct SpotCone {
    apex: Vec3,
    axis: Vec3,
    cutoff_radians: f32,
}

/// The state facts that the point builder needs, captured once per state.
#[derive(Clone, Debug)]
struct Layout {
    sources: Vec<Source>,
    cones: Vec<SpotCone>,
    local_viewer: bool,
    /// The largest normal length the shininess allows (see the module docs).
    max_length: f32,
}

impl Layout {
    fn new(state: &LightingState, config: &Config) -> Self {
        let shininess = state.material.shininess.max(state.back().shininess);
        let (lo, hi) = config.normal_length;
        let cap = if shininess > 0.0 {
            config.normal_power_limit.powf(1.0 / shininess)
        } else {
            f32::INFINITY
        };
        Self {
            sources: state
                .lights
                .iter()
                .map(|l| {
                    if l.position.w != 0.0 {
                        // The same expression as the reference path and the shader, so a
                        // point placed here is bit-exactly at the light.
                        Source::At(l.position.xyz() / l.position.w)
                    } else {
                        Source::Toward(l.position.xyz())
                    }
                })
                .collect(),
            cones: state
                .lights
                .iter()
                .filter(|l| l.is_spot() && !l.is_directional())
                .filter_map(|l| {
                    Some(SpotCone {
                        apex: l.position.xyz() / l.position.w,
                        axis: l.spot_direction.try_normalize()?,
                        cutoff_radians: l.spot_cutoff.to_radians(),
                    })
                })
                .collect(),
            local_viewer: state.light_model.local_viewer,
            max_length: hi.min(cap).max(lo.min(hi)),
        }
    }

    /// Raw random draws to a point of `kind`.
    fn build(&self, kind: PointKind, draw: Draw, config: &Config) -> Point {
        let (lo, _) = config.normal_length;
        let lo = lo.min(self.max_length);
        let length = if draw.unit_length {
            1.0
        } else {
            // Log-uniform in [lo, max_length].
            lo * (self.max_length / lo).powf(draw.length_fraction)
        };
        let free_normal = draw.direction * length;
        let free = Point {
            position: draw.position,
            normal: free_normal,
            color: draw.color,
        };
        let source = if self.sources.is_empty() {
            None
        } else {
            Some(self.sources[draw.light.index(self.sources.len())])
        };
        let toward_eye = |v: Vec3| {
            if self.local_viewer {
                (-v).try_normalize().unwrap_or(Vec3::ZERO)
            } else {
                Vec3::Z
            }
        };
        match (kind, source) {
            (PointKind::Free, _) => free,
            (PointKind::BackFacing, _) => {
                let away = -toward_eye(draw.position) + 0.5 * draw.direction;
                Point {
                    normal: away.try_normalize().unwrap_or(Vec3::NEG_Z) * length,
                    ..free
                }
            }
            (PointKind::Grazing, Some(source)) => {
                let vp = match source {
                    Source::At(p) => p - draw.position,
                    Source::Toward(d) => d,
                };
                let Some(vp) = vp.try_normalize() else {
                    return free;
                };
                let across = vp
                    .cross(draw.direction)
                    .try_normalize()
                    .unwrap_or_else(|| vp.any_orthonormal_vector());
                Point {
                    normal: across * length,
                    ..free
                }
            }
            (PointKind::AtLight, Some(Source::At(p))) => Point {
                position: p,
                ..free
            },
            (PointKind::OppositeViewer, Some(source)) => {
                // Put the point where VP = -VP_e, then nudge it by 0 or up to 1e-3.
                let exact = match (source, self.local_viewer) {
                    // VP_e = +z: the point is straight in front of the light (along +z).
                    (Source::At(p), false) => p + Vec3::Z * draw.distance * config.extent,
                    // VP_e = -V/|V|: the point lies between the eye and the light.
                    (Source::At(p), true) => p * draw.fraction,
                    // VP = d̂: the eye sees the point from the light's side.
                    (Source::Toward(d), true) => {
                        d.try_normalize().unwrap_or(Vec3::Z) * draw.distance * config.extent
                    }
                    // h = d̂ + z depends only on the state: nothing to do per point.
                    (Source::Toward(_), false) => return free,
                };
                Point {
                    position: exact + draw.direction * draw.nudge,
                    ..free
                }
            }
            (PointKind::ConeEdge, _) if !self.cones.is_empty() => {
                // t = -VP.ŝ = cos(cutoff) up to rounding: on the cone's surface.
                let c = self.cones[draw.light.index(self.cones.len())];
                let across = c
                    .axis
                    .cross(draw.direction)
                    .try_normalize()
                    .unwrap_or_else(|| c.axis.any_orthonormal_vector());
                let (sin, cos) = c.cutoff_radians.sin_cos();
                let along = c.axis * cos + across * sin;
                Point {
                    position: c.apex + along * (draw.distance * config.extent),
                    ..free
                }
            }
            (PointKind::SpotAxis, _) if !self.cones.is_empty() => {
                let c = self.cones[draw.light.index(self.cones.len())];
                Point {
                    position: c.apex + c.axis * (draw.distance * config.extent),
                    ..free
                }
            }
            (PointKind::Highlight, Some(source)) => {
                let vp = match source {
                    Source::At(p) => p - draw.position,
                    Source::Toward(d) => d,
                };
                let h = vp.try_normalize().unwrap_or(Vec3::ZERO) + toward_eye(draw.position);
                Point {
                    normal: h.try_normalize().unwrap_or(Vec3::Z) * length,
                    ..free
                }
            }
            (PointKind::AtEye, _) => Point {
                position: Vec3::ZERO,
                ..free
            },
            // No light to be relative to: a free point.
            _ => free,
        }
    }
}

/// The random inputs of one point, drawn before its kind-specific construction so that
/// every kind shrinks the same way.
#[derive(Clone, Copy, Debug)]
struct Draw {
    position: Vec3,
    direction: Vec3,
    unit_length: bool,
    length_fraction: f32,
    light: prop::sample::Index,
    distance: f32,
    fraction: f32,
    nudge: f32,
    color: Vec4,
}

fn draw(config: &Config) -> BoxedStrategy<Draw> {
    (
        coordinates(config.extent),
        direction(),
        any::<bool>(),
        uniform(0.0, 1.0),
        any::<prop::sample::Index>(),
        (uniform(0.05, 1.0), uniform(0.05, 0.95)),
        prop_oneof![Just(0.0f32), uniform(0.0, 1e-3)],
        color(config),
    )
        .prop_map(
            |(
                position,
                direction,
                unit_length,
                length_fraction,
                light,
                (distance, fraction),
                nudge,
                color,
            )| Draw {
                position,
                direction,
                unit_length,
                length_fraction,
                light,
                distance,
                fraction,
                nudge,
                color,
            },
        )
        .boxed()
}

/// One point of the given kind, relative to `state`. Kinds that need a light fall back to
/// [`PointKind::Free`] when the state has none (and [`PointKind::AtLight`] when the chosen
/// light is directional, [`PointKind::ConeEdge`] and [`PointKind::SpotAxis`] without a
/// positional spotlight).
pub fn point_of_kind(
    state: &LightingState,
    config: &Config,
    kind: PointKind,
) -> BoxedStrategy<Point> {
    let layout = Layout::new(state, config);
    let config = config.clone();
    draw(&config)
        .prop_map(move |d| layout.build(kind, d, &config))
        .boxed()
}

/// One point relative to `state`, of the kinds [`Config::point_kinds`] lists (free points
/// only when it is empty).
pub fn point(state: &LightingState, config: &Config) -> BoxedStrategy<Point> {
    let kinds: Vec<_> = config
        .point_kinds
        .iter()
        .filter(|(w, _)| *w > 0)
        .map(|&(w, k)| (w, Just(k)))
        .collect();
    let kind = if kinds.is_empty() {
        Just(PointKind::Free).boxed()
    } else {
        Union::new_weighted(kinds).boxed()
    };
    let layout = Layout::new(state, config);
    let config = config.clone();
    (kind, draw(&config))
        .prop_map(move |(kind, d)| layout.build(kind, d, &config))
        .boxed()
}

/// `count` points relative to `state`.
pub fn points(state: &LightingState, config: &Config, count: usize) -> BoxedStrategy<Vec<Point>> {
    proptest::collection::vec(point(state, config), count).boxed()
}

/// A state and `count` points relative to it.
pub fn state_and_points(
    config: &Config,
    count: usize,
) -> BoxedStrategy<(LightingState, Vec<Point>)> {
    let config = config.clone();
    lighting_state(&config)
        .prop_flat_map(move |state| {
            let p = points(&state, &config, count);
            (Just(state), p)
        })
        .boxed()
}

/// A random valid scene of `vertices` points from a seed, the same for the same seed and
/// configuration (feature `serde` as well): the state from [`lighting_state`], then each
/// point from [`point`], drawn one at a time with one ChaCha generator keyed by the seed.
/// This is what `shade --random-scene` writes; other tools replaying random scenes use it so
/// that a seed names the same scene everywhere. Vertices carry a color only while color
/// material uses it, as the scene format asks.
#[cfg(feature = "serde")]
pub fn random_scene(
    seed: u64,
    config: &Config,
    vertices: usize,
) -> Result<crate::scene::Scene, proptest::test_runner::Reason> {
    use crate::scene::{Scene, SceneVertex};
    use proptest::strategy::ValueTree;
    use proptest::test_runner::{RngAlgorithm, TestRng, TestRunner};

    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &key);
    let mut runner = TestRunner::new_with_rng(Default::default(), rng);
    let state = lighting_state(config).new_tree(&mut runner)?.current();
    // One point at a time: a value tree of the whole vector keeps every element's shrink
    // state, which took 15 GiB and 78 s for 10^6 vertices.
    let point = point(&state, config);
    let colored = state.color_material.is_some();
    let mut scene_vertices = Vec::with_capacity(vertices);
    for _ in 0..vertices {
        let p = point.new_tree(&mut runner)?.current();
        scene_vertices.push(SceneVertex {
            position: p.position,
            normal: p.normal,
            color: colored.then_some(p.color),
        });
    }
    Ok(Scene {
        vertices: scene_vertices,
        state,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(feature = "serde")]
    #[test]
    fn random_scenes_are_a_function_of_the_seed() {
        let config = Config::default().with_lights(3);
        let a = random_scene(7, &config, 50).unwrap();
        assert_eq!(a.vertices.len(), 50);
        assert_eq!(a.state.lights.len(), 3);
        assert_eq!(a.state.validate(), Ok(()));
        // Colors exactly when color material reads them.
        let colored = a.state.color_material.is_some();
        assert!(a.vertices.iter().all(|v| v.color.is_some() == colored));
        assert_eq!(a, random_scene(7, &config, 50).unwrap());
        assert_ne!(a, random_scene(8, &config, 50).unwrap());
    }
    use crate::reference;
    use proptest::test_runner::{Config as RunnerConfig, TestRunner};

    fn runner() -> TestRunner {
        TestRunner::new(RunnerConfig {
            cases: 256,
            failure_persistence: None,
            ..RunnerConfig::default()
        })
    }

    #[test]
    fn every_state_validates_and_respects_the_config() {
        let config = Config::default();
        runner()
            .run(&lighting_state(&config), |s| {
                prop_assert_eq!(s.validate(), Ok(()));
                prop_assert!(s.lights.len() <= 8);
                Ok(())
            })
            .unwrap();
        let basic = Config::basic().with_lights(3);
        runner()
            .run(&lighting_state(&basic), |s| {
                prop_assert_eq!(s.validate(), Ok(()));
                prop_assert_eq!(s.lights.len(), 3);
                let m = s.light_model;
                prop_assert!(!m.local_viewer && !m.two_side && !m.separate_specular());
                prop_assert!(s.color_material.is_none() && !s.normalize && s.clamp_vertex_color);
                for c in [s.material.ambient, s.material.diffuse, s.material.emission] {
                    prop_assert!(c.cmpge(Vec4::ZERO).all() && c.cmple(Vec4::ONE).all());
                }
                Ok(())
            })
            .unwrap();
    }

    #[test]
    fn spot_only_config_gives_spotlights() {
        let config = Config {
            directional: false,
            ..Config::default()
        };
        runner()
            .run(&spot_light(&config), |l| {
                prop_assert!(l.is_spot() && !l.is_directional());
                prop_assert!((0.0..=90.0).contains(&l.spot_cutoff));
                Ok(())
            })
            .unwrap();
    }

    /// One state with a positional light at (1, 2, -3) and a directional light along +x,
    /// exponent-free, to test the special points against.
    fn two_lights() -> LightingState {
        LightingState::with_lights([
            Light::point(Vec3::new(1.0, 2.0, -3.0), Vec4::ONE),
            Light::directional(Vec3::X, Vec4::ONE),
        ])
    }

    #[test]
    fn special_points_are_where_they_claim() {
        let state = two_lights();
        let config = Config::default();
        let mut r = runner();
        r.run(&point_of_kind(&state, &config, PointKind::AtLight), |p| {
            // Either at the positional light (VP = 0 exactly, so n.VP is exactly 0) or a
            // free point when the directional light was picked.
            if p.position == Vec3::new(1.0, 2.0, -3.0) {
                let t = reference::terms(&state, p.position, p.normal);
                prop_assert_eq!(t.front.lights[0].n_dot_vp_signed, 0.0);
            }
            Ok(())
        })
        .unwrap();
        r.run(&point_of_kind(&state, &config, PointKind::Grazing), |p| {
            // Perpendicular to VP of one of the two lights, up to rounding: |cos| < 1e-6.
            let t = reference::terms(&state, p.position, p.normal);
            let len = p.normal.length();
            let grazing = t
                .front
                .lights
                .iter()
                .any(|l| l.n_dot_vp_signed.abs() <= 1e-6 * len);
            prop_assert!(grazing, "{:?}", p);
            Ok(())
        })
        .unwrap();
        r.run(
            &point_of_kind(&state, &config, PointKind::BackFacing),
            |p| {
                // Infinite viewer: facing away means n.z < 0.
                prop_assert!(p.normal.z < 0.0);
                Ok(())
            },
        )
        .unwrap();
        // The light opposite the viewer: one positional light at (1, 2, -3), so the kind
        // always applies. Infinite viewer: the point is p + (0, 0, c) with c >= 0.05 * 10
        // plus a nudge of at most 1e-3, so VP = -z up to 1e-3 / 0.5 and |h| <= 2e-3 + rounding.
        // Local viewer: the point is t p (t in [0.05, 0.95]) plus the nudge; |p| = 3.74, so
        // the nudge turns VP and VP_e by at most 1e-3 / (0.05 * 3.74) each: |h| <= 0.011.
        let mut one =
            LightingState::with_lights([Light::point(Vec3::new(1.0, 2.0, -3.0), Vec4::ONE)]);
        for (local_viewer, bound) in [(false, 2.1e-3), (true, 0.011)] {
            one.light_model.local_viewer = local_viewer;
            r.run(
                &point_of_kind(&one, &config, PointKind::OppositeViewer),
                |p| {
                    let t = reference::terms(&one, p.position, p.normal);
                    let h = t.front.lights[0].half_length;
                    prop_assert!(
                        h <= bound,
                        "local viewer {}: |h| = {} at {:?}",
                        local_viewer,
                        h,
                        p
                    );
                    Ok(())
                },
            )
            .unwrap();
        }
    }

    #[test]
    fn cone_edge_points_are_on_the_cone() {
        // A 30° spotlight at (1, 2, -3) aimed along -z. The point is built at
        // t = cos 30° exactly; float32 rounding of the position (|p| <= 13, so about 1e-6)
        // moves t by at most about 1e-6 / distance (>= 0.5): the margin stays below 1e-5.
        let mut light = Light::point(Vec3::new(1.0, 2.0, -3.0), Vec4::ONE);
        light.spot_cutoff = 30.0;
        light.spot_direction = Vec3::NEG_Z;
        let state = LightingState::with_lights([light]);
        runner()
            .run(
                &point_of_kind(&state, &Config::default(), PointKind::ConeEdge),
                |p| {
                    let t = reference::terms(&state, p.position, p.normal);
                    let margin = t.front.lights[0].spot_cone_margin;
                    prop_assert!(margin.abs() < 1e-5, "margin {} at {:?}", margin, p);
                    Ok(())
                },
            )
            .unwrap();
    }

    #[test]
    fn normal_lengths_respect_the_power_limit() {
        let mut state = two_lights();
        state.material.shininess = 128.0;
        let config = Config::default();
        runner()
            .run(&point(&state, &config), |p| {
                // 2^16 limit at shininess 128: |n| <= 2^(16/128) = 1.0905.
                let len = p.normal.length();
                prop_assert!(len <= 1.0905 * (1.0 + 1e-6), "{}", len);
                prop_assert!(len >= 0.25 * (1.0 - 1e-6), "{}", len);
                Ok(())
            })
            .unwrap();
    }
}
