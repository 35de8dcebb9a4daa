//! The properties the fuzz targets check, shared by `fuzz/fuzz_targets/*.rs` (libFuzzer) and
//! by `tests/fuzz_corpus.rs` (`cargo test` replays every committed corpus file through the
//! same functions).
//!
//! Every `check_*` function takes the fuzzer's raw bytes and panics, with a message that
//! names the decoded input, when a property fails. Inputs are decoded with [`Input`], which
//! reads past the end as zeros, so every byte string is a valid input. Numbers come from
//! [`Input::number`]: a table of boundary values (signed zeros, subnormals, `f32::MAX`,
//! NaN, infinities, the validation limits), moderate values, and raw bit patterns, so that
//! every float class occurs. The module only uses the crate's public API and `glam`, so it
//! builds in the fuzz crate and in the main crate's tests alike.

use gl_lighting::drivers::LANES;
use gl_lighting::reference::{self, Shaded, Terms};
use gl_lighting::scene::Scene;
use gl_lighting::verify::{self, Point};
use gl_lighting::{
    AosPoints, BatchColors, ColorControl, ColorMaterial, ColorMaterialMode, ColorOutput, ColorX8,
    Face, Light, LightModel, LightingState, Material, Outputs, PointBatch, ShadeError, Shader,
    SoaColorsMut, SoaPoints, StateErrorKind, Vec3x8, Vertex, rgba8,
};
use glam::{Vec3, Vec4};

/// A fuzz target's property: panics on a violation.
pub type Check = fn(&[u8]);

/// The fuzz targets, by name, with their checks: the corpus of target `name` is in
/// `fuzz/corpus/<name>/`.
pub const TARGETS: [(&str, Check); 4] = [
    ("scene_json", check_scene_json),
    ("state_validate", check_state_validate),
    ("kernel_vs_reference", check_kernel_vs_reference),
    ("slices", check_slices),
];

// ---------------------------------------------------------------------------------------
// Decoding
// ---------------------------------------------------------------------------------------

/// Boundary values that random bits would almost never produce: the signed zeros, the
/// smallest subnormal and normal numbers, the overflow limits of squared lengths
/// (|v| ~ 1.8e19) and of f32, the non-finite values, and the limits of the validation
/// rules just inside and outside.
const SPECIAL: [f32; 40] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.5,
    2.0,
    4.0,
    -4.0,
    10.0,
    0.25,
    90.0,
    180.0,
    128.0,
    45.0,
    f32::MIN_POSITIVE,
    -f32::MIN_POSITIVE,
    1e-45,
    -1e-45,
    1e-40,
    f32::MAX,
    f32::MIN,
    f32::INFINITY,
    f32::NEG_INFINITY,
    f32::NAN,
    -f32::NAN,
    1e-19,
    1.1e-19,
    1e18,
    1.8e19,
    1.9e19,
    1e30,
    -1e30,
    1e-30,
    89.999_99,
    90.000_01,
    179.999_98,
    180.000_02,
    127.999_99,
    128.000_02,
    -1e-7,
];

/// A reader of fuzz input. Reading past the end gives zeros, so every input decodes.
pub struct Input<'a> {
    data: &'a [u8],
}

impl<'a> Input<'a> {
    /// Reads `data` from the start.
    pub fn new(data: &'a [u8]) -> Self {
        Self { data }
    }

    /// The next byte, or 0 past the end.
    pub fn byte(&mut self) -> u8 {
        match self.data.split_first() {
            Some((&b, rest)) => {
                self.data = rest;
                b
            }
            None => 0,
        }
    }

    /// The next bit of a byte.
    pub fn flag(&mut self) -> bool {
        self.byte() & 1 == 1
    }

    /// A little-endian u16.
    pub fn u16(&mut self) -> u16 {
        u16::from_le_bytes([self.byte(), self.byte()])
    }

    /// A little-endian u32.
    pub fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.byte(), self.byte(), self.byte(), self.byte()])
    }

    /// A number of any float class. One tag byte chooses: a [`SPECIAL`] value, a moderate
    /// value (a multiple of 1/1024 in [-32, 32), from two more bytes), or the raw bits of
    /// the next four bytes (NaNs with payloads, subnormals, every magnitude).
    pub fn number(&mut self) -> f32 {
        let tag = self.byte() as usize;
        if tag < SPECIAL.len() {
            SPECIAL[tag]
        } else if tag < 144 {
            f32::from(self.u16() as i16) / 1024.0
        } else {
            f32::from_bits(self.u32())
        }
    }

    /// A finite number: non-finite values of [`Input::number`] become `fallback`.
    pub fn finite(&mut self, fallback: f32) -> f32 {
        let x = self.number();
        if x.is_finite() { x } else { fallback }
    }

    fn vec3(&mut self) -> Vec3 {
        Vec3::new(self.number(), self.number(), self.number())
    }

    fn vec4(&mut self) -> Vec4 {
        Vec4::new(self.number(), self.number(), self.number(), self.number())
    }

    fn finite_vec4(&mut self) -> Vec4 {
        Vec4::new(
            self.finite(0.0),
            self.finite(0.0),
            self.finite(0.0),
            self.finite(0.0),
        )
    }
}

/// How [`decode_state`] treats the numbers it reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Values {
    /// As read: any float, valid or not.
    Raw,
    /// Mapped into what validation accepts (finite, in range, the two cross-field rules),
    /// keeping the boundary values: the state is valid by construction.
    Valid,
}

/// `x` if it is a valid `GL_SPOT_EXPONENT` / `GL_SHININESS`, else a value in [0, 128)
/// derived from it (128 for a non-finite one).
fn exponent_from(x: f32) -> f32 {
    if (0.0..=128.0).contains(&x) {
        x
    } else if x.is_finite() {
        x.abs() % 128.0
    } else {
        128.0
    }
}

fn material(input: &mut Input, values: Values) -> Material {
    match values {
        Values::Raw => Material {
            ambient: input.vec4(),
            diffuse: input.vec4(),
            specular: input.vec4(),
            emission: input.vec4(),
            shininess: input.number(),
        },
        Values::Valid => Material {
            ambient: input.finite_vec4(),
            diffuse: input.finite_vec4(),
            specular: input.finite_vec4(),
            emission: input.finite_vec4(),
            shininess: exponent_from(input.number()),
        },
    }
}

fn light(input: &mut Input, values: Values) -> Light {
    let raw = Light {
        ambient: input.vec4(),
        diffuse: input.vec4(),
        specular: input.vec4(),
        position: input.vec4(),
        spot_direction: input.vec3(),
        spot_exponent: input.number(),
        spot_cutoff: input.number(),
        constant_attenuation: input.number(),
        linear_attenuation: input.number(),
        quadratic_attenuation: input.number(),
    };
    if values == Values::Raw {
        return raw;
    }
    let finite = |x: f32, fallback: f32| if x.is_finite() { x } else { fallback };
    let finite4 = |v: Vec4| Vec4::from_array(v.to_array().map(|x| finite(x, 0.0)));
    // One more byte decides the light's kind, so that the kinds are equally likely: a
    // directional light (w = 0), and a spotlight or not.
    let kind = input.byte();
    let mut position = finite4(raw.position);
    if kind & 1 == 0 {
        position.w = 0.0;
    } else if position.w == 0.0 {
        position.w = 1.0;
    }
    let spot_cutoff = if kind & 2 == 0 {
        180.0
    } else if (0.0..=90.0).contains(&raw.spot_cutoff) {
        raw.spot_cutoff
    } else {
        finite(raw.spot_cutoff, 90.0).abs() % 90.0
    };
    let mut spot_direction =
        Vec3::from_array(raw.spot_direction.to_array().map(|x| finite(x, 0.0)));
    if spot_cutoff != 180.0 && spot_direction == Vec3::ZERO {
        spot_direction = Vec3::NEG_Z;
    }
    let k = |x: f32| finite(x, 1.0).abs();
    let (mut k0, k1, k2) = (
        k(raw.constant_attenuation),
        k(raw.linear_attenuation),
        k(raw.quadratic_attenuation),
    );
    if position.w != 0.0 && k0 == 0.0 && k1 == 0.0 && k2 == 0.0 {
        k0 = 1.0;
    }
    Light {
        ambient: finite4(raw.ambient),
        diffuse: finite4(raw.diffuse),
        specular: finite4(raw.specular),
        position,
        spot_direction,
        spot_exponent: exponent_from(raw.spot_exponent),
        spot_cutoff,
        constant_attenuation: k0,
        linear_attenuation: k1,
        quadratic_attenuation: k2,
    }
}

/// A lighting state: one byte of flags, the light model ambient, the materials, up to
/// `max_lights` lights and the color material selection.
pub fn decode_state(input: &mut Input, values: Values, max_lights: usize) -> LightingState {
    let flags = input.byte();
    let bit = |i: u32| flags & (1 << i) != 0;
    let ambient = match values {
        Values::Raw => input.vec4(),
        Values::Valid => input.finite_vec4(),
    };
    let material_front = material(input, values);
    let back_material = bit(0).then(|| material(input, values));
    let count = usize::from(input.byte()) % (max_lights + 1);
    let lights = (0..count).map(|_| light(input, values)).collect();
    let color_material = bit(1).then(|| {
        let b = input.byte();
        ColorMaterial {
            face: [Face::Front, Face::Back, Face::FrontAndBack][usize::from(b & 3) % 3],
            mode: [
                ColorMaterialMode::Emission,
                ColorMaterialMode::Ambient,
                ColorMaterialMode::Diffuse,
                ColorMaterialMode::Specular,
                ColorMaterialMode::AmbientAndDiffuse,
            ][usize::from(b >> 2) % 5],
        }
    });
    LightingState {
        light_model: LightModel {
            ambient,
            local_viewer: bit(2),
            two_side: bit(3),
            color_control: if bit(4) {
                ColorControl::SeparateSpecularColor
            } else {
                ColorControl::SingleColor
            },
        },
        material: material_front,
        back_material,
        lights,
        color_material,
        normalize: bit(5),
        clamp_vertex_color: !bit(6),
    }
}

/// A point whose coordinates, normal and color are any floats ([`Input::number`]).
pub fn decode_point(input: &mut Input) -> Point {
    Point {
        position: input.vec3(),
        normal: input.vec3(),
        color: input.vec4(),
    }
}

/// The 8 points as one kernel batch.
pub fn batch_of(points: &[Point; LANES]) -> PointBatch {
    PointBatch {
        position: Vec3x8::from_vecs(points.map(|p| p.position)),
        normal: Vec3x8::from_vecs(points.map(|p| p.normal)),
        color: ColorX8::from_vecs(points.map(|p| p.color)),
    }
}

/// True when everything the state reads of `p` is finite: its position and normal, and its
/// color when color material is on.
pub fn input_is_finite(state: &LightingState, p: &Point) -> bool {
    p.position.is_finite()
        && p.normal.is_finite()
        && (state.color_material.is_none() || p.color.is_finite())
}

// ---------------------------------------------------------------------------------------
// The validation rules, restated
// ---------------------------------------------------------------------------------------

/// Every rule of `LightingState::validate` that `state` breaks, as (field, kind), restated
/// from the documentation of `src/state.rs` and `shared/scene-format.md` rather than from
/// the code:
///
/// - every number of the state is finite (NaN and infinities are rejected);
/// - shininess and spot exponents lie in [0, 128];
/// - a spot cutoff lies in [0, 90] or is exactly 180;
/// - attenuation factors are not negative (-0 is not negative);
/// - a positional light (w != 0) does not have all three attenuation factors zero;
/// - a spotlight (cutoff != 180) does not have the zero vector as its spot direction.
///
/// A non-finite value breaks only the finiteness rule (its range is meaningless), and the
/// two cross-field rules are judged on the values as given.
pub fn rule_violations(state: &LightingState) -> Vec<(String, StateErrorKind)> {
    let mut out = Vec::new();
    let mut finite = |field: String, values: &[f32]| {
        let mut ok = true;
        for (i, v) in values.iter().enumerate() {
            if !v.is_finite() {
                let name = if values.len() > 1 {
                    format!("{field}[{i}]")
                } else {
                    field.clone()
                };
                out.push((name, StateErrorKind::NotFinite));
                ok = false;
            }
        }
        ok
    };
    let mut ranged: Vec<(String, StateErrorKind)> = Vec::new();
    let exponent = |field: String, x: f32, finite_ok: bool, ranged: &mut Vec<_>| {
        if finite_ok && !(0.0..=128.0).contains(&x) {
            ranged.push((field, StateErrorKind::OutOfRange));
        }
    };
    finite(
        "light_model.ambient".into(),
        &state.light_model.ambient.to_array(),
    );
    let materials = std::iter::once(("material", &state.material))
        .chain(state.back_material.as_ref().map(|m| ("back_material", m)));
    for (path, m) in materials {
        for (name, c) in [
            ("ambient", m.ambient),
            ("diffuse", m.diffuse),
            ("specular", m.specular),
            ("emission", m.emission),
        ] {
            finite(format!("{path}.{name}"), &c.to_array());
        }
        let ok = finite(format!("{path}.shininess"), &[m.shininess]);
        exponent(format!("{path}.shininess"), m.shininess, ok, &mut ranged);
    }
    for (i, l) in state.lights.iter().enumerate() {
        let path = format!("lights[{i}]");
        for (name, c) in [
            ("ambient", l.ambient),
            ("diffuse", l.diffuse),
            ("specular", l.specular),
            ("position", l.position),
        ] {
            finite(format!("{path}.{name}"), &c.to_array());
        }
        finite(
            format!("{path}.spot_direction"),
            &l.spot_direction.to_array(),
        );
        let ok = finite(format!("{path}.spot_exponent"), &[l.spot_exponent]);
        exponent(
            format!("{path}.spot_exponent"),
            l.spot_exponent,
            ok,
            &mut ranged,
        );
        let cutoff = l.spot_cutoff;
        if finite(format!("{path}.spot_cutoff"), &[cutoff])
            && !((0.0..=90.0).contains(&cutoff) || cutoff == 180.0)
        {
            ranged.push((format!("{path}.spot_cutoff"), StateErrorKind::BadSpotCutoff));
        }
        let k = [
            ("constant_attenuation", l.constant_attenuation),
            ("linear_attenuation", l.linear_attenuation),
            ("quadratic_attenuation", l.quadratic_attenuation),
        ];
        for (name, x) in k {
            if finite(format!("{path}.{name}"), &[x]) && x < 0.0 {
                ranged.push((
                    format!("{path}.{name}"),
                    StateErrorKind::NegativeAttenuation,
                ));
            }
        }
        if l.position.w != 0.0 && k.iter().all(|&(_, x)| x == 0.0) {
            ranged.push((path.clone(), StateErrorKind::ZeroAttenuation));
        }
        if cutoff != 180.0 && l.spot_direction.to_array().iter().all(|&x| x == 0.0) {
            ranged.push((
                format!("{path}.spot_direction"),
                StateErrorKind::ZeroSpotDirection,
            ));
        }
    }
    out.extend(ranged);
    out
}

// ---------------------------------------------------------------------------------------
// Shading helpers
// ---------------------------------------------------------------------------------------

/// The six outputs of a batch, in the order of [`ColorOutput`].
pub const ALL_OUTPUTS: [ColorOutput; 6] = [
    ColorOutput::Color,
    ColorOutput::Primary,
    ColorOutput::Secondary,
    ColorOutput::BackColor,
    ColorOutput::BackPrimary,
    ColorOutput::BackSecondary,
];

/// Every color of one lane of a batch result: the six outputs of [`ALL_OUTPUTS`].
pub fn lane_colors(c: &BatchColors, lane: usize) -> [Vec4; 6] {
    ALL_OUTPUTS.map(|o| o.select(c).lane(lane))
}

/// Every color of a reference result, in the order of [`ALL_OUTPUTS`]; the back colors are
/// zero without two-sided lighting, as the kernel writes them.
pub fn reference_colors(s: &Shaded) -> [Vec4; 6] {
    let back = s.back.unwrap_or(reference::FaceColors {
        primary: Vec4::ZERO,
        secondary: Vec4::ZERO,
        color: Vec4::ZERO,
    });
    [
        s.front.color,
        s.front.primary,
        s.front.secondary,
        back.color,
        back.primary,
        back.secondary,
    ]
}

/// True when `a` and `b` are the same float bit for bit (so -0 differs from +0), except
/// that any NaN equals any NaN: NaN payloads are not part of any result.
pub fn same_float(a: f32, b: f32) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// [`same_float`] for every channel.
pub fn same_color(a: Vec4, b: Vec4) -> bool {
    (0..4).all(|i| same_float(a[i], b[i]))
}

/// [`same_color`] for every output.
fn same_colors(a: &[Vec4; 6], b: &[Vec4; 6]) -> bool {
    a.iter().zip(b).all(|(a, b)| same_color(*a, *b))
}

/// Panics unless every channel of every color is finite, and in [0, 1] with clamping on.
fn assert_colors_in_range(
    what: &str,
    colors: &[Vec4; 6],
    clamp: bool,
    context: &dyn Fn() -> String,
) {
    for (o, c) in ALL_OUTPUTS.iter().zip(colors) {
        assert!(
            c.is_finite(),
            "{what} {o:?} = {c} is not finite for finite input\n{}",
            context()
        );
        if clamp {
            assert!(
                c.cmpge(Vec4::ZERO).all() && c.cmple(Vec4::ONE).all(),
                "{what} {o:?} = {c} is outside [0, 1] with clamping on\n{}",
                context()
            );
        }
    }
}

// ---------------------------------------------------------------------------------------
// scene_json
// ---------------------------------------------------------------------------------------

/// `Scene::from_json` on arbitrary bytes (as UTF-8, invalid sequences replaced): it returns
/// a scene or an error, never panics; an accepted scene passes `validate()`, builds a
/// `Shader`, has only finite vertex numbers and a color on every vertex when color material
/// is on, reads back unchanged from its own `to_json()`, and its vertices shade on both
/// paths to the same colors (bitwise for the slice driver against `shade_batch`, within
/// the `verify` rules against the reference).
pub fn check_scene_json(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let scene = match Scene::from_json(&text) {
        Ok(scene) => scene,
        Err(e) => {
            assert!(
                !e.to_string().is_empty(),
                "an empty error message for {text:?}"
            );
            return;
        }
    };
    let state = &scene.state;
    assert_eq!(
        state.validate(),
        Ok(()),
        "an accepted scene is invalid: {text:?}"
    );
    let shader = Shader::new(state).unwrap_or_else(|e| panic!("accepted, but Shader::new: {e}"));
    for (i, v) in scene.vertices.iter().enumerate() {
        assert!(
            v.position.is_finite() && v.normal.is_finite() && v.color.is_none_or(|c| c.is_finite()),
            "vertices[{i}] of an accepted scene is not finite: {v:?}"
        );
        assert!(
            state.color_material.is_none() || v.color.is_some(),
            "vertices[{i}] has no color, but color material is on"
        );
    }
    let json = scene.to_json();
    match Scene::from_json(&json) {
        Ok(again) => assert_eq!(again, scene, "the scene changed through to_json:\n{json}"),
        Err(e) => panic!("to_json wrote a scene that does not read back: {e}\n{json}"),
    }
    let points: Vec<Point> = scene
        .vertices
        .iter()
        .map(|v| Point {
            position: v.position,
            normal: v.normal,
            color: v.color.unwrap_or(reference::DEFAULT_COLOR),
        })
        .collect();
    check_points(&shader, &points, &|| format!("scene {text:?}"));
}

/// Shades `points` through the `Outputs` slice driver (all six outputs), and checks them
/// against `shade_batch` per point (bitwise) and against the reference (finite, in range,
/// within the `verify` rules where [`comparable`] holds).
fn check_points(shader: &Shader, points: &[Point], context: &dyn Fn() -> String) {
    let state = shader.state();
    let n = points.len();
    let position: Vec<Vec3> = points.iter().map(|p| p.position).collect();
    let normal: Vec<Vec3> = points.iter().map(|p| p.normal).collect();
    let color: Vec<Vec4> = points.iter().map(|p| p.color).collect();
    let source = AosPoints {
        position: &position,
        normal: &normal,
        color: Some(&color),
    };
    let mut streams = vec![vec![Vec4::NAN; n]; ALL_OUTPUTS.len()];
    {
        let mut outputs = Outputs::new();
        for (o, s) in ALL_OUTPUTS.iter().zip(streams.iter_mut()) {
            outputs = outputs.with(*o, s.as_mut_slice());
        }
        shader
            .shade(&source, &mut outputs)
            .unwrap_or_else(|e| panic!("equal lengths, but {e}"));
    }
    for (i, p) in points.iter().enumerate() {
        let kernel = lane_colors(&shader.shade_batch(&splat_batch(p)), 0);
        let driven: [Vec4; 6] = core::array::from_fn(|k| streams[k][i]);
        assert!(
            same_colors(&driven, &kernel),
            "point {i}: the slice driver gives {driven:?}, shade_batch {kernel:?}\n{}",
            context()
        );
        let r = reference::shade_colored(state, p.position, p.normal, p.color);
        let ctx = || format!("point {i} {p:?}\n{}", context());
        if !must_be_finite(state, p) {
            assert_nan_everywhere(state, "slice driver", &driven, &ctx);
            assert_nan_everywhere(state, "reference", &reference_colors(&r), &ctx);
        } else {
            assert_colors_in_range("kernel", &driven, state.clamp_vertex_color, &ctx);
            assert_colors_in_range(
                "reference",
                &reference_colors(&r),
                state.clamp_vertex_color,
                &ctx,
            );
        }
    }
    let keep: Vec<usize> = (0..n).filter(|&i| comparable(state, &points[i])).collect();
    let picked: Vec<Vec<Vec4>> = streams.iter().map(|s| pick(s, &keep)).collect();
    let (kp, kn, kc) = (
        pick(&position, &keep),
        pick(&normal, &keep),
        pick(&color, &keep),
    );
    let outputs: Vec<(ColorOutput, &[Vec4])> = ALL_OUTPUTS
        .iter()
        .zip(&picked)
        .map(|(o, s)| (*o, s.as_slice()))
        .collect();
    let report = verify::compare_colors(
        state,
        &AosPoints {
            position: &kp,
            normal: &kn,
            color: Some(&kc),
        },
        &outputs,
    );
    assert!(report.passed(), "{report}\n{}", context());
}

/// The elements of `v` at the indices `keep`.
fn pick<T: Copy>(v: &[T], keep: &[usize]) -> Vec<T> {
    keep.iter().map(|&i| v[i]).collect()
}

/// A batch with `p` in every lane.
fn splat_batch(p: &Point) -> PointBatch {
    batch_of(&[*p; LANES])
}

// ---------------------------------------------------------------------------------------
// The overflow domain
// ---------------------------------------------------------------------------------------

/// The largest magnitude bound at which the kernel and the reference are compared under the
/// `verify` rules: half of `f32::MAX`, so that the rounding of the f32 computation cannot
/// push a representable value past the limit. (Finite colors are required everywhere.)
pub const OVERFLOW_LIMIT: f64 = f32::MAX as f64 / 2.0;

/// An upper bound, computed in f64, on the magnitude of every quantity the lighting sum at
/// `p` is built from, in the reference and in any implementation the `verify` rules accept:
/// each material × light color product, each coefficient (att·spot, att·spot·(n⊙VP),
/// att·spot·f·(n⊙ĥ)^s), each term, and each color's sum of term magnitudes.
///
/// The dot products n⊙VP and n⊙ĥ are bounded by |n| rather than taken from the reference,
/// because near h = 0 the rules accept any n⊙ĥ in [0, |n|]; the spot factor is bounded by 1
/// near the cone's step, and the f gate is taken as open near its step. When the bound is
/// at most [`OVERFLOW_LIMIT`], no step of an f32 evaluation can overflow and the `verify`
/// rules apply; above it the reference's saturation limits decide (both paths still give
/// finite colors), which the rules do not model.
pub fn magnitude_bound(state: &LightingState, p: &Point) -> f64 {
    // A zero factor is exact: spot = 0 outside the cone makes the term 0 whatever the
    // power, as in the f32 evaluation (where the power saturates at f32::MAX).
    let mul = |a: f64, b: f64| if a == 0.0 || b == 0.0 { 0.0 } else { a * b };
    // How much the attenuation, the spot factor and the length of a unit vector may exceed
    // the reference's in an accepted evaluation, with room to spare.
    const SLACK: f64 = 1.001;
    let terms = reference::terms_colored(state, p.position, p.normal, p.color);
    let n_len = if state.normalize {
        1.0
    } else {
        f64::from(p.normal.x)
            .hypot(f64::from(p.normal.y))
            .hypot(f64::from(p.normal.z))
    } * SLACK;
    let faces =
        std::iter::once((true, &terms.front)).chain(terms.back.as_ref().map(|t| (false, t)));
    // The dot products n·VP and n·ĥ themselves.
    let mut all = vec![n_len];
    for (front, face) in faces {
        let base = if front { &state.material } else { state.back() };
        let m = match &state.color_material {
            Some(cm) => cm.apply(base, front, p.color),
            None => *base,
        };
        let abs = |v: Vec4| v.to_array().map(|x| f64::from(x).abs());
        let product = |a: Vec4, b: Vec4| {
            let (a, b) = (abs(a), abs(b));
            [mul(a[0], b[0]), mul(a[1], b[1]), mul(a[2], b[2])]
        };
        let emission = abs(m.emission);
        let scene = product(m.ambient, state.light_model.ambient);
        all.extend(scene);
        let mut sum: [f64; 3] = core::array::from_fn(|c| emission[c] + scene[c]);
        for (light, t) in state.lights.iter().zip(&face.lights) {
            let near_cone_step = t.spot_cone_margin.abs() <= 10.0 * verify::STEP_EPSILON;
            let spot = if near_cone_step {
                1.0
            } else {
                f64::from(t.spot) * SLACK
            };
            let gate_open = f64::from(t.n_dot_vp_signed)
                > -10.0 * f64::from(verify::STEP_EPSILON) * n_len.max(1.0);
            let power = if gate_open {
                n_len.powf(f64::from(m.shininess))
            } else {
                0.0
            };
            let scale = mul(f64::from(t.attenuation) * SLACK, spot);
            let coefficients = [scale, mul(scale, n_len), mul(scale, power)];
            let products = [
                product(m.ambient, light.ambient),
                product(m.diffuse, light.diffuse),
                product(m.specular, light.specular),
            ];
            for (&k, prod) in coefficients.iter().zip(&products) {
                all.push(k);
                for c in 0..3 {
                    all.push(prod[c]);
                    sum[c] += mul(k, prod[c]);
                }
            }
        }
        all.extend(sum);
    }
    // NaN (from a non-finite f32 term of the reference) counts as out of range.
    all.into_iter().fold(0.0, |worst, x| {
        if x.is_nan() {
            f64::INFINITY
        } else {
            worst.max(x)
        }
    })
}

/// Whether both paths must give finite colors at `p`: whenever its input is finite (the
/// reference's saturation rules make every finite input give finite colors).
pub fn must_be_finite(state: &LightingState, p: &Point) -> bool {
    input_is_finite(state, p)
}

/// Whether the kernel's terms and colors can be held to the `verify` rules at this point: its
/// input is finite and inside the overflow domain.
pub fn comparable(state: &LightingState, p: &Point) -> bool {
    input_is_finite(state, p) && magnitude_bound(state, p) <= OVERFLOW_LIMIT
}

// ---------------------------------------------------------------------------------------
// state_validate
// ---------------------------------------------------------------------------------------

/// Arbitrary states from raw numbers: `validate()` accepts exactly the states that
/// [`rule_violations`] finds nothing wrong with, a rejection names one of the broken rules
/// (field and kind), `Shader::new` decides the same, and an accepted state shades 8
/// arbitrary points on both paths without panicking.
pub fn check_state_validate(data: &[u8]) {
    let mut input = Input::new(data);
    let state = decode_state(&mut input, Values::Raw, 9);
    let broken = rule_violations(&state);
    match state.validate() {
        Ok(()) => assert!(
            broken.is_empty(),
            "accepted, but it breaks {broken:?}\n{state:#?}"
        ),
        Err(e) => assert!(
            broken.contains(&(e.field.clone(), e.kind)),
            "rejected with `{e}` ({:?} {:?}), but the broken rules are {broken:?}\n{state:#?}",
            e.field,
            e.kind
        ),
    }
    let shader = match Shader::new(&state) {
        Ok(shader) => {
            assert!(broken.is_empty(), "Shader::new accepted an invalid state");
            shader
        }
        Err(e) => {
            assert_eq!(
                Err(e),
                state.validate(),
                "Shader::new and validate() disagree"
            );
            return;
        }
    };
    let points: [Point; LANES] = core::array::from_fn(|_| decode_point(&mut input));
    let _ = shader.shade_batch(&batch_of(&points));
    let _ = shader.terms_batch(&batch_of(&points));
    for p in &points {
        let _ = reference::terms_colored(&state, p.position, p.normal, p.color).colors();
    }
}

// ---------------------------------------------------------------------------------------
// kernel_vs_reference
// ---------------------------------------------------------------------------------------

/// Valid states (up to 8 lights) and 8 points from raw numbers: for every lane with finite
/// input, both paths give finite colors, in [0, 1] with clamping on, and the kernel's terms
/// (`terms_batch`) and colors (`shade_batch`) agree with the reference under the `verify`
/// rules where [`comparable`] holds. A lane with non-finite input leaves the other seven
/// lanes bitwise as they are with that lane replaced by an ordinary point.
pub fn check_kernel_vs_reference(data: &[u8]) {
    let mut input = Input::new(data);
    let state = decode_state(&mut input, Values::Valid, 8);
    let shader = Shader::new(&state)
        .unwrap_or_else(|e| panic!("a state valid by construction was rejected: {e}\n{state:#?}"));
    let points: [Point; LANES] = core::array::from_fn(|_| decode_point(&mut input));
    let batch = batch_of(&points);
    let terms = shader.terms_batch(&batch);
    let colors = shader.shade_batch(&batch);
    let context = || format!("{state:#?}\npoints {points:#?}");
    for (lane, p) in points.iter().enumerate() {
        let ctx = || format!("lane {lane}: {p:?}\n{}", context());
        if !must_be_finite(&state, p) {
            let reference = reference::shade_colored(&state, p.position, p.normal, p.color);
            assert_nan_everywhere(&state, "kernel", &lane_colors(&colors, lane), &ctx);
            assert_nan_everywhere(&state, "reference", &reference_colors(&reference), &ctx);
            continue;
        }
        let reference = reference::terms_colored(&state, p.position, p.normal, p.color);
        assert_colors_in_range(
            "kernel",
            &lane_colors(&colors, lane),
            state.clamp_vertex_color,
            &ctx,
        );
        assert_colors_in_range(
            "reference",
            &reference_colors(&reference.colors()),
            state.clamp_vertex_color,
            &ctx,
        );
        assert_colors_in_range(
            "kernel terms",
            &reference_colors(&terms[lane].colors()),
            state.clamp_vertex_color,
            &ctx,
        );
        if comparable(&state, p)
            && let Err(e) = verify::compare_terms(&state, p, &terms[lane])
        {
            panic!("{e}\n{}", ctx());
        }
    }
    let keep: Vec<usize> = (0..LANES)
        .filter(|&i| comparable(&state, &points[i]))
        .collect();
    let pick = |f: &dyn Fn(&Point) -> Vec3| keep.iter().map(|&i| f(&points[i])).collect::<Vec<_>>();
    let (kp, kn) = (pick(&|p| p.position), pick(&|p| p.normal));
    let kc: Vec<Vec4> = keep.iter().map(|&i| points[i].color).collect();
    let streams: Vec<Vec<Vec4>> = ALL_OUTPUTS
        .iter()
        .map(|o| keep.iter().map(|&i| o.select(&colors).lane(i)).collect())
        .collect();
    let outputs: Vec<(ColorOutput, &[Vec4])> = ALL_OUTPUTS
        .iter()
        .zip(&streams)
        .map(|(o, s)| (*o, s.as_slice()))
        .collect();
    let report = verify::compare_colors(
        &state,
        &AosPoints {
            position: &kp,
            normal: &kn,
            color: Some(&kc),
        },
        &outputs,
    );
    assert!(report.passed(), "{report}\n{}", context());
    check_lane_isolation(&shader, &points, &colors);
}

/// The decided result of a point with non-finite input: NaN in every channel of every output
/// (the back ones only exist with two-sided lighting).
pub fn assert_nan_everywhere(
    state: &LightingState,
    path: &str,
    colors: &[Vec4; 6],
    ctx: &dyn Fn() -> String,
) {
    let outputs = if state.light_model.two_side {
        &colors[..]
    } else {
        &colors[..3]
    };
    assert!(
        outputs.iter().all(|c| c.is_nan_mask().all()),
        "{path}: non-finite input must give NaN everywhere, got {colors:?}\n{}",
        ctx()
    );
}

/// An ordinary point to put in place of a non-finite lane.
pub const ORDINARY: Point = Point {
    position: Vec3::new(0.0, 0.0, -1.0),
    normal: Vec3::Z,
    color: Vec4::ONE,
};

/// The lanes with finite input are bitwise the same as in the batch where every lane with
/// non-finite input is replaced by [`ORDINARY`].
pub fn check_lane_isolation(shader: &Shader, points: &[Point; LANES], colors: &BatchColors) {
    let state = shader.state();
    if points.iter().all(|p| input_is_finite(state, p)) {
        return;
    }
    let replaced = points.map(|p| {
        if input_is_finite(state, &p) {
            p
        } else {
            ORDINARY
        }
    });
    let clean = shader.shade_batch(&batch_of(&replaced));
    let clean_terms = shader.terms_batch(&batch_of(&replaced));
    let terms = shader.terms_batch(&batch_of(points));
    for lane in (0..LANES).filter(|&i| input_is_finite(state, &points[i])) {
        assert!(
            same_colors(&lane_colors(colors, lane), &lane_colors(&clean, lane)),
            "lane {lane} changed because another lane is not finite: {points:#?}"
        );
        assert!(
            terms_bits_equal(&terms[lane], &clean_terms[lane]),
            "lane {lane}'s terms changed because another lane is not finite: {points:#?}"
        );
    }
}

fn terms_bits_equal(a: &Terms, b: &Terms) -> bool {
    // Debug output prints every f32 exactly (shortest round trip) and NaN as NaN.
    format!("{a:?}") == format!("{b:?}")
}

/// Decodes a `kernel_vs_reference` input and prints the state, and for every lane the
/// point, the magnitude bound, and both paths' terms and colors: for investigating a finding.
pub fn explain_kernel_vs_reference(data: &[u8]) {
    let mut input = Input::new(data);
    let state = decode_state(&mut input, Values::Valid, 8);
    let points: [Point; LANES] = core::array::from_fn(|_| decode_point(&mut input));
    explain(&state, &points);
}

/// Prints `state` and, for every point, the magnitude bound and both paths' terms and
/// colors (the kernel's from a batch with the point in every lane).
pub fn explain(state: &LightingState, points: &[Point]) {
    let shader = Shader::new(state).expect("a valid state");
    println!("{state:?}");
    for (i, p) in points.iter().enumerate() {
        let batch = splat_batch(p);
        let terms = &shader.terms_batch(&batch)[0];
        let r = reference::terms_colored(state, p.position, p.normal, p.color);
        println!(
            "point {i}: {p:?}\n  finite input {}, magnitude bound {:e}",
            input_is_finite(state, p),
            magnitude_bound(state, p)
        );
        println!("  reference {r:?}\n  kernel    {terms:?}");
        let kernel = lane_colors(&shader.shade_batch(&batch), 0);
        println!(
            "  reference colors {:?}\n  kernel colors    {:?}",
            reference_colors(&r.colors()),
            kernel
        );
        let outputs: Vec<(ColorOutput, &[Vec4])> = ALL_OUTPUTS
            .iter()
            .zip(&kernel)
            .map(|(o, c)| (*o, core::slice::from_ref(c)))
            .collect();
        let source = AosPoints {
            position: core::slice::from_ref(&p.position),
            normal: core::slice::from_ref(&p.normal),
            color: Some(core::slice::from_ref(&p.color)),
        };
        println!("  {}", verify::compare_colors(state, &source, &outputs));
        if let Err(e) = verify::compare_terms(state, p, terms) {
            println!("  terms: {e}");
        }
    }
}

// ---------------------------------------------------------------------------------------
// slices
// ---------------------------------------------------------------------------------------

/// The point layouts of the slice drivers.
#[derive(Clone, Copy, Debug)]
pub enum Layout {
    Soa,
    Aos,
    Vertices,
}

/// The output kinds of the slice drivers.
#[derive(Clone, Copy, Debug)]
pub enum Sink {
    Vec4s,
    Rgba8,
    SoaColors,
    /// `Outputs` with the given subset of [`ALL_OUTPUTS`] (a bit mask), each a `[Vec4]`,
    /// plus one RGBA8 target of the color sum.
    Many(u8),
}

/// Which slice gets a wrong length, and by how much.
#[derive(Clone, Copy, Debug)]
pub struct Mismatch {
    /// Which input or output slice.
    which: u8,
    /// The length difference: nonzero.
    delta: isize,
}

/// Arbitrary lengths (0 to 100) and layouts through `Shader::shade` (and `shade_soa`,
/// `shade_aos`, `shade_vertices`): with consistent lengths every output equals the
/// per-point `shade_batch` bitwise (RGBA8: `rgba8()` of it) and the reference within the
/// `verify` rules; with a mismatched length the call returns
/// `ShadeError::LengthMismatch` with the right lengths and writes nothing.
pub fn check_slices(data: &[u8]) {
    let (shader, points, layout, sink, use_colors, wrapper, mismatch) = decode_slices(data);
    run_slices(
        &shader, &points, layout, sink, use_colors, wrapper, mismatch,
    );
}

/// Prints a `slices` input's state and points (see [`explain`]).
pub fn explain_slices(data: &[u8]) {
    let (shader, points, layout, sink, use_colors, wrapper, mismatch) = decode_slices(data);
    println!("{layout:?} {sink:?} colors {use_colors} wrapper {wrapper} {mismatch:?}");
    let colors_used = use_colors && !matches!(layout, Layout::Vertices);
    explain(shader.state(), &as_shaded(&points, colors_used));
}

pub type SlicesCase = (
    Shader,
    Vec<Point>,
    Layout,
    Sink,
    bool,
    bool,
    Option<Mismatch>,
);

pub fn decode_slices(data: &[u8]) -> SlicesCase {
    let mut input = Input::new(data);
    let state = decode_state(&mut input, Values::Valid, 3);
    let shader = Shader::new(&state)
        .unwrap_or_else(|e| panic!("a state valid by construction was rejected: {e}"));
    let n = usize::from(input.byte()) % 101;
    let layout = [Layout::Soa, Layout::Aos, Layout::Vertices][usize::from(input.byte()) % 3];
    let sink_byte = input.byte();
    let sink = match sink_byte % 4 {
        0 => Sink::Vec4s,
        1 => Sink::Rgba8,
        2 => Sink::SoaColors,
        _ => Sink::Many(sink_byte >> 2),
    };
    let use_colors = input.flag();
    let wrapper = input.flag();
    let mismatch = {
        let b = input.byte();
        (b & 1 == 1).then(|| Mismatch {
            which: input.byte(),
            delta: match (b >> 1) % 4 {
                0 => -1,
                1 => 1,
                2 => -(isize::from(input.byte() % 9) + 1),
                _ => isize::from(input.byte() % 9) + 1,
            },
        })
    };
    // Points: a few distinct ones cycled, so that long inputs stay cheap to decode.
    let distinct = usize::from(input.byte() % 8) + 1;
    let pool: Vec<Point> = (0..distinct).map(|_| decode_point(&mut input)).collect();
    let points: Vec<Point> = (0..n).map(|i| pool[i % distinct]).collect();
    (shader, points, layout, sink, use_colors, wrapper, mismatch)
}

/// The length of slice `i` of `count` slices: `n`, except the mismatched one.
fn length(n: usize, i: usize, count: usize, mismatch: Option<Mismatch>) -> usize {
    match mismatch {
        Some(m) if usize::from(m.which) % count == i => n.saturating_add_signed(m.delta),
        _ => n,
    }
}

#[allow(clippy::too_many_arguments)]
fn run_slices(
    shader: &Shader,
    points: &[Point],
    layout: Layout,
    sink: Sink,
    use_colors: bool,
    wrapper: bool,
    mismatch: Option<Mismatch>,
) {
    let n = points.len();
    // Count the slices that can be mismatched: the inputs of the layout, then the outputs.
    let inputs = match layout {
        Layout::Soa => 6 + if use_colors { 4 } else { 0 },
        Layout::Aos => 2 + usize::from(use_colors),
        Layout::Vertices => 1,
    };
    let outputs = match sink {
        Sink::Vec4s | Sink::Rgba8 => 1,
        Sink::SoaColors => 4,
        Sink::Many(mask) => (mask & 0x3F).count_ones() as usize + 1,
    };
    let slices = inputs + outputs;
    // A mismatch of the point input itself (slice 0 of SoA, AoS positions, the vertices)
    // changes the point count; the others are checked against it.
    let len = |i: usize| length(n, i, slices, mismatch);
    let mismatched = mismatch.is_some_and(|_| (0..slices).any(|i| len(i) != n));
    // Cycle the points to the lengths asked for (a longer slice repeats them).
    let cycled = |k: usize| -> Vec<Point> {
        (0..k)
            .map(|i| if n == 0 { ORDINARY } else { points[i % n] })
            .collect()
    };
    let column = |k: usize, f: fn(&Point) -> f32| cycled(k).iter().map(f).collect::<Vec<f32>>();
    let coords: [fn(&Point) -> f32; 10] = [
        |p| p.position.x,
        |p| p.position.y,
        |p| p.position.z,
        |p| p.normal.x,
        |p| p.normal.y,
        |p| p.normal.z,
        |p| p.color.x,
        |p| p.color.y,
        |p| p.color.z,
        |p| p.color.w,
    ];
    let soa: Vec<Vec<f32>> = (0..10)
        .map(|i| column(if i < inputs { len(i) } else { n }, coords[i]))
        .collect();
    let aos_position: Vec<Vec3> = cycled(len(0)).iter().map(|p| p.position).collect();
    let aos_normal: Vec<Vec3> = cycled(len(1)).iter().map(|p| p.normal).collect();
    let aos_color: Vec<Vec4> = cycled(len(2)).iter().map(|p| p.color).collect();
    let vertices: Vec<Vertex> = cycled(len(0))
        .iter()
        .map(|p| Vertex {
            position: p.position.to_array(),
            normal: p.normal.to_array(),
        })
        .collect();
    // The point count the driver sees, and which colors it uses.
    let source_len = match layout {
        Layout::Soa => soa[0].len(),
        Layout::Aos => aos_position.len(),
        Layout::Vertices => vertices.len(),
    };
    let colors_used = use_colors && !matches!(layout, Layout::Vertices);

    // Outputs prefilled with a sentinel, to see what was written.
    const SENTINEL: f32 = -7.25;
    const SENTINEL8: [u8; 4] = [0xA5; 4];
    let out_len = |j: usize| len(inputs + j);
    let mut vec4s = vec![Vec4::splat(SENTINEL); out_len(0)];
    let mut rgba = vec![SENTINEL8; out_len(0)];
    let mut soa_out: Vec<Vec<f32>> = (0..4).map(|j| vec![SENTINEL; out_len(j)]).collect();
    let many_outputs: Vec<ColorOutput> = match sink {
        Sink::Many(mask) => ALL_OUTPUTS
            .iter()
            .enumerate()
            .filter(|(k, _)| mask & (1 << k) != 0)
            .map(|(_, o)| *o)
            .collect(),
        _ => Vec::new(),
    };
    let mut many: Vec<Vec<Vec4>> = many_outputs
        .iter()
        .enumerate()
        .map(|(j, _)| vec![Vec4::splat(SENTINEL); out_len(j)])
        .collect();
    let mut many_rgba = vec![SENTINEL8; out_len(many_outputs.len())];

    let result = {
        let soa_points = SoaPoints {
            position: [&soa[0], &soa[1], &soa[2]],
            normal: [&soa[3], &soa[4], &soa[5]],
            color: use_colors.then(|| [&soa[6][..], &soa[7], &soa[8], &soa[9]]),
        };
        let aos_points = AosPoints {
            position: &aos_position,
            normal: &aos_normal,
            color: use_colors.then_some(&aos_color[..]),
        };
        let [r, g, b, a] = &mut soa_out[..] else {
            unreachable!()
        };
        let mut soa_colors = SoaColorsMut { r, g, b, a };
        match (sink, layout) {
            (Sink::Many(_), _) => {
                let mut outputs = Outputs::new();
                for (o, s) in many_outputs.iter().zip(many.iter_mut()) {
                    outputs = outputs.with(*o, s.as_mut_slice());
                }
                outputs = outputs.with(ColorOutput::Color, many_rgba.as_mut_slice());
                match layout {
                    Layout::Soa => shader.shade(&soa_points, &mut outputs),
                    Layout::Aos => shader.shade(&aos_points, &mut outputs),
                    Layout::Vertices => shader.shade(vertices.as_slice(), &mut outputs),
                }
            }
            // The convenience wrappers, where one exists for this combination.
            (Sink::SoaColors, Layout::Soa) if wrapper && !use_colors => {
                shader.shade_soa(soa_points.position, soa_points.normal, &mut soa_colors)
            }
            (Sink::Vec4s, Layout::Aos) if wrapper && !use_colors => {
                shader.shade_aos(&aos_position, &aos_normal, &mut vec4s)
            }
            (Sink::Vec4s, Layout::Vertices) if wrapper => {
                shader.shade_vertices(&vertices, &mut vec4s)
            }
            (Sink::Vec4s, _) => shade_any(
                shader,
                layout,
                &soa_points,
                &aos_points,
                &vertices,
                vec4s.as_mut_slice(),
            ),
            (Sink::Rgba8, _) => shade_any(
                shader,
                layout,
                &soa_points,
                &aos_points,
                &vertices,
                rgba.as_mut_slice(),
            ),
            (Sink::SoaColors, _) => shade_any(
                shader,
                layout,
                &soa_points,
                &aos_points,
                &vertices,
                &mut soa_colors,
            ),
        }
    };
    let context = || {
        format!(
            "n {n}, {layout:?}, {sink:?}, colors {use_colors}, wrapper {wrapper}, {mismatch:?}\n{:#?}",
            shader.state()
        )
    };
    let untouched = vec4s.iter().all(|c| *c == Vec4::splat(SENTINEL))
        && rgba.iter().all(|c| *c == SENTINEL8)
        && soa_out.iter().flatten().all(|c| *c == SENTINEL)
        && many.iter().flatten().all(|c| *c == Vec4::splat(SENTINEL))
        && many_rgba.iter().all(|c| *c == SENTINEL8);
    if mismatched {
        match result {
            Err(ShadeError::LengthMismatch {
                what,
                expected,
                found,
            }) => {
                assert_eq!(
                    expected,
                    source_len,
                    "{what}: wrong expected length\n{}",
                    context()
                );
                assert_ne!(
                    found,
                    expected,
                    "{what}: no mismatch reported\n{}",
                    context()
                );
            }
            Ok(()) => panic!("mismatched lengths accepted\n{}", context()),
        }
        assert!(untouched, "a failed call wrote output\n{}", context());
        return;
    }
    assert_eq!(result, Ok(()), "{}", context());
    // Every point against shade_batch with the point in every lane.
    let shaded = as_shaded(points, colors_used);
    for (i, &p) in shaded.iter().enumerate() {
        let batch = shader.shade_batch(&splat_batch(&p));
        let expect = batch.front.color.lane(0);
        let ctx = || format!("point {i} {p:?}\n{}", context());
        match sink {
            Sink::Vec4s => assert!(
                same_color(vec4s[i], expect),
                "{} != {expect}\n{}",
                vec4s[i],
                ctx()
            ),
            Sink::Rgba8 => assert_eq!(rgba[i], rgba8(expect), "{}", ctx()),
            Sink::SoaColors => {
                let got = Vec4::new(soa_out[0][i], soa_out[1][i], soa_out[2][i], soa_out[3][i]);
                assert!(same_color(got, expect), "{got} != {expect}\n{}", ctx());
            }
            Sink::Many(_) => {
                for (o, s) in many_outputs.iter().zip(&many) {
                    let e = o.select(&batch).lane(0);
                    assert!(same_color(s[i], e), "{o:?}: {} != {e}\n{}", s[i], ctx());
                }
                assert_eq!(many_rgba[i], rgba8(expect), "{}", ctx());
            }
        }
    }
    // And against the reference, through the same checks as a scene's vertices.
    check_points(shader, &shaded, &context);
}

/// The points as the drivers shade them: without per-point colors, every point has OpenGL's
/// initial current color.
fn as_shaded(points: &[Point], colors_used: bool) -> Vec<Point> {
    points
        .iter()
        .map(|p| Point {
            color: if colors_used {
                p.color
            } else {
                reference::DEFAULT_COLOR
            },
            ..*p
        })
        .collect()
}

fn shade_any<O: gl_lighting::Output + ?Sized>(
    shader: &Shader,
    layout: Layout,
    soa: &SoaPoints<'_>,
    aos: &AosPoints<'_>,
    vertices: &[Vertex],
    out: &mut O,
) -> Result<(), ShadeError> {
    match layout {
        Layout::Soa => shader.shade(soa, out),
        Layout::Aos => shader.shade(aos, out),
        Layout::Vertices => shader.shade(vertices, out),
    }
}
