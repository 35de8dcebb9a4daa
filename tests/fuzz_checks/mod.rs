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

#[path = "../common/mod.rs"]
pub mod common;

use self::common::{Columns, same_color, same_colors, shade_all_outputs};
use gl_lighting::LANES;
use gl_lighting::reference::{self, Shaded, Terms};
use gl_lighting::scene::Scene;
use gl_lighting::verify::{self, Point, lane_colors};
use gl_lighting::{
    AosPoints, Backend, BatchColors, ColorControl, ColorMaterial, ColorMaterialMode, ColorOutput,
    Face, Light, LightModel, LightingState, Material, Outputs, PointBatch, ShadeError, Shader,
    SoaColorsMut, SoaPoints, StateErrorKind, Vertex, rgba8,
};
use glam::{Vec3, Vec4};

/// A fuzz target's property: panics on a violation.
pub type Check = fn(&[u8]);

/// The fuzz targets, by name, with their checks: the corpus of target `name` is in
/// `tests/fuzz_corpus/<name>/`.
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
/// from the documentation of `src/state.rs` and `docs/scene-format.md` rather than from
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

/// Every color of a reference result, in the order of [`ColorOutput::ALL`]; the back colors are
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

/// Panics unless every channel of every color is finite, and in [0, 1] with clamping on.
fn assert_colors_in_range(
    what: &str,
    colors: &[Vec4; 6],
    clamp: bool,
    context: &dyn Fn() -> String,
) {
    for (o, c) in ColorOutput::ALL.iter().zip(colors) {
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
    let points: Vec<Point> = scene.vertices.iter().map(|&v| Point::from(v)).collect();
    check_points(&shader, &points, &|| format!("scene {text:?}"));
}

/// Shades `points` through the `Outputs` slice driver (all six outputs), and checks them
/// against `shade_batch` per point (bitwise) and against the reference (finite, in range,
/// within the `verify` rules where [`comparable`] holds).
fn check_points(shader: &Shader, points: &[Point], context: &dyn Fn() -> String) {
    let state = shader.state();
    let columns = Columns::new(points);
    let streams = shade_all_outputs(shader, &columns.source(), points.len(), Vec4::NAN);
    let driven: Vec<[Vec4; 6]> = (0..points.len())
        .map(|i| common::point_colors(&streams, i))
        .collect();
    for (i, (p, driven)) in points.iter().zip(&driven).enumerate() {
        let kernel = lane_colors(&shader.shade_batch(&splat_batch(p)), 0);
        assert!(
            same_colors(driven, &kernel),
            "point {i}: the slice driver gives {driven:?}, shade_batch {kernel:?}\n{}",
            context()
        );
        let r = reference::shade_colored(state, p.position, p.normal, p.color);
        let ctx = || format!("point {i} {p:?}\n{}", context());
        if !must_be_finite(state, p) {
            assert_nan_everywhere(state, "slice driver", driven, &ctx);
            assert_nan_everywhere(state, "reference", &reference_colors(&r), &ctx);
        } else {
            assert_colors_in_range("kernel", driven, state.clamp_vertex_color, &ctx);
            assert_colors_in_range(
                "reference",
                &reference_colors(&r),
                state.clamp_vertex_color,
                &ctx,
            );
        }
    }
    let keep: Vec<usize> = (0..points.len())
        .filter(|&i| comparable(state, &points[i]))
        .collect();
    let report = verify::compare_point_colors(state, &pick(points, &keep), &pick(&driven, &keep));
    assert!(report.passed(), "{report}\n{}", context());
}

/// The elements of `v` at the indices `keep`.
fn pick<T: Copy>(v: &[T], keep: &[usize]) -> Vec<T> {
    keep.iter().map(|&i| v[i]).collect()
}

/// A batch with `p` in every lane.
fn splat_batch(p: &Point) -> PointBatch {
    PointBatch::from([*p; LANES])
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
    let _ = shader.shade_batch(&PointBatch::from(points));
    let _ = shader.terms_batch(&PointBatch::from(points));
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
    for shader in common::shaders(&state) {
        let points: [Point; LANES] = core::array::from_fn(|_| decode_point(&mut input));
        let batch = PointBatch::from(points);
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
        let lanes: Vec<[Vec4; 6]> = keep.iter().map(|&i| lane_colors(&colors, i)).collect();
        let report = verify::compare_point_colors(&state, &pick(&points, &keep), &lanes);
        assert!(report.passed(), "{report}\n{}", context());
        check_lane_isolation(&shader, &points, &colors);
    }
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
    let clean = shader.shade_batch(&PointBatch::from(replaced));
    let clean_terms = shader.terms_batch(&PointBatch::from(replaced));
    let terms = shader.terms_batch(&PointBatch::from(*points));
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
    println!("{state:?}");
    // As in the check: one set of 8 points per backend, in the same order.
    for shader in common::shaders(&state) {
        let points: [Point; LANES] = core::array::from_fn(|_| decode_point(&mut input));
        println!("backend {:?}", shader.backend());
        explain(&shader, &points);
    }
}

/// Prints, for every point, the magnitude bound and both paths' terms and colors (the
/// kernel's from a batch with the point in every lane).
pub fn explain(shader: &Shader, points: &[Point]) {
    let state = shader.state();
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
        println!(
            "  {}",
            verify::compare_point_colors(state, &[*p], &[kernel])
        );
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
    /// `Outputs` with the given subset of [`ColorOutput::ALL`] (a bit mask), each a `[Vec4]`,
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
    run_slices(&decode_slices(data));
}

/// Prints a `slices` input's state and points (see [`explain`]).
pub fn explain_slices(data: &[u8]) {
    let case = decode_slices(data);
    println!("{}", case.describe());
    println!("{:?}", case.shader.state());
    explain(&case.shader, &case.shaded_points());
}

/// One decoded `slices` input.
pub struct SlicesCase {
    shader: Shader,
    /// The points, `n` of them; the slices are built from them.
    points: Vec<Point>,
    layout: Layout,
    sink: Sink,
    /// Whether the input has per-point colors (not possible with [`Layout::Vertices`]).
    use_colors: bool,
    /// Whether to call the convenience wrapper where one exists for the combination.
    wrapper: bool,
    mismatch: Option<Mismatch>,
}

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
    // The backend comes last, so that inputs decoded before backends existed still mean
    // what they meant (reading past the end gives 0: the portable backend).
    let backends: Vec<Backend> = Backend::ALL
        .into_iter()
        .filter(|b| b.is_supported())
        .collect();
    let backend = backends[usize::from(input.byte()) % backends.len()];
    let shader = shader.with_backend(backend).expect("a supported backend");
    SlicesCase {
        shader,
        points,
        layout,
        sink,
        use_colors,
        wrapper,
        mismatch,
    }
}

impl SlicesCase {
    /// The case's parameters, for a failure message.
    fn describe(&self) -> String {
        format!(
            "backend {}, n {}, {:?}, {:?}, colors {}, wrapper {}, {:?}",
            self.shader.backend().name(),
            self.points.len(),
            self.layout,
            self.sink,
            self.use_colors,
            self.wrapper,
            self.mismatch
        )
    }

    /// Whether the driver reads the per-point colors.
    fn colors_used(&self) -> bool {
        self.use_colors && !matches!(self.layout, Layout::Vertices)
    }

    /// The points as the driver shades them.
    fn shaded_points(&self) -> Vec<Point> {
        as_shaded(&self.points, self.colors_used())
    }

    /// How many input slices the layout has: the ones a mismatch can pick before the outputs.
    fn input_slices(&self) -> usize {
        match self.layout {
            Layout::Soa => 6 + if self.use_colors { 4 } else { 0 },
            Layout::Aos => 2 + usize::from(self.use_colors),
            Layout::Vertices => 1,
        }
    }

    /// How many output slices the sink has.
    fn output_slices(&self) -> usize {
        match self.sink {
            Sink::Vec4s | Sink::Rgba8 => 1,
            Sink::SoaColors => 4,
            Sink::Many(mask) => (mask & 0x3F).count_ones() as usize + 1,
        }
    }

    /// The length of slice `i`, counting the inputs first, then the outputs: `n`, except the
    /// mismatched one.
    fn len(&self, i: usize) -> usize {
        let n = self.points.len();
        match self.mismatch {
            Some(m) if usize::from(m.which) % (self.input_slices() + self.output_slices()) == i => {
                n.saturating_add_signed(m.delta)
            }
            _ => n,
        }
    }

    /// Whether some slice's length differs from the point count (a delta that saturates at
    /// 0 on an empty input changes nothing).
    fn mismatched(&self) -> bool {
        let slices = self.input_slices() + self.output_slices();
        (0..slices).any(|i| self.len(i) != self.points.len())
    }

    /// The first `k` points, cycling (a longer slice repeats them; an empty input gives
    /// [`ORDINARY`] points).
    fn cycled(&self, k: usize) -> Vec<Point> {
        let n = self.points.len();
        (0..k)
            .map(|i| if n == 0 { ORDINARY } else { self.points[i % n] })
            .collect()
    }
}

/// The input slices of a case, in every layout, at the lengths the case asks for.
struct SliceInputs {
    /// Position x, y, z, normal x, y, z, color r, g, b, a.
    soa: Vec<Vec<f32>>,
    aos_position: Vec<Vec3>,
    aos_normal: Vec<Vec3>,
    aos_color: Vec<Vec4>,
    vertices: Vec<Vertex>,
}

impl SliceInputs {
    fn new(case: &SlicesCase) -> Self {
        let inputs = case.input_slices();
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
        // Slices the layout does not have keep the point count.
        let soa = coords
            .iter()
            .enumerate()
            .map(|(i, f)| {
                let k = if i < inputs {
                    case.len(i)
                } else {
                    case.points.len()
                };
                case.cycled(k).iter().map(f).collect()
            })
            .collect();
        Self {
            soa,
            aos_position: case
                .cycled(case.len(0))
                .iter()
                .map(|p| p.position)
                .collect(),
            aos_normal: case.cycled(case.len(1)).iter().map(|p| p.normal).collect(),
            aos_color: case.cycled(case.len(2)).iter().map(|p| p.color).collect(),
            vertices: case
                .cycled(case.len(0))
                .iter()
                .map(|p| Vertex {
                    position: p.position.to_array(),
                    normal: p.normal.to_array(),
                })
                .collect(),
        }
    }

    fn soa_points(&self, use_colors: bool) -> SoaPoints<'_> {
        let s = &self.soa;
        SoaPoints {
            position: [&s[0], &s[1], &s[2]],
            normal: [&s[3], &s[4], &s[5]],
            color: use_colors.then(|| [&s[6][..], &s[7], &s[8], &s[9]]),
        }
    }

    fn aos_points(&self, use_colors: bool) -> AosPoints<'_> {
        AosPoints {
            position: &self.aos_position,
            normal: &self.aos_normal,
            color: use_colors.then_some(&self.aos_color[..]),
        }
    }

    /// The point count the driver sees: the length of the layout's first slice.
    fn source_len(&self, layout: Layout) -> usize {
        match layout {
            Layout::Soa => self.soa[0].len(),
            Layout::Aos => self.aos_position.len(),
            Layout::Vertices => self.vertices.len(),
        }
    }
}

/// A value no correct driver writes, to see what a call wrote.
const SENTINEL: f32 = -7.25;
const SENTINEL8: [u8; 4] = [0xA5; 4];

/// Every output slice of every sink kind, prefilled with the sentinels, at the lengths the
/// case asks for; the call uses those of its sink.
struct SliceOutputs {
    vec4s: Vec<Vec4>,
    rgba: Vec<[u8; 4]>,
    soa: Vec<Vec<f32>>,
    /// The outputs of `Sink::Many`, each a `[Vec4]`, then one RGBA8 color sum.
    many_outputs: Vec<ColorOutput>,
    many: Vec<Vec<Vec4>>,
    many_rgba: Vec<[u8; 4]>,
}

impl SliceOutputs {
    fn new(case: &SlicesCase) -> Self {
        let out_len = |j: usize| case.len(case.input_slices() + j);
        let many_outputs: Vec<ColorOutput> = match case.sink {
            Sink::Many(mask) => ColorOutput::ALL
                .iter()
                .enumerate()
                .filter(|(k, _)| mask & (1 << k) != 0)
                .map(|(_, o)| *o)
                .collect(),
            _ => Vec::new(),
        };
        Self {
            vec4s: vec![Vec4::splat(SENTINEL); out_len(0)],
            rgba: vec![SENTINEL8; out_len(0)],
            soa: (0..4).map(|j| vec![SENTINEL; out_len(j)]).collect(),
            many: (0..many_outputs.len())
                .map(|j| vec![Vec4::splat(SENTINEL); out_len(j)])
                .collect(),
            many_rgba: vec![SENTINEL8; out_len(many_outputs.len())],
            many_outputs,
        }
    }

    /// True when no output was written.
    fn untouched(&self) -> bool {
        self.vec4s.iter().all(|c| *c == Vec4::splat(SENTINEL))
            && self.rgba.iter().all(|c| *c == SENTINEL8)
            && self.soa.iter().flatten().all(|c| *c == SENTINEL)
            && self
                .many
                .iter()
                .flatten()
                .all(|c| *c == Vec4::splat(SENTINEL))
            && self.many_rgba.iter().all(|c| *c == SENTINEL8)
    }
}

/// The case's input in its layout, borrowed for one call.
struct Source<'a> {
    layout: Layout,
    soa: SoaPoints<'a>,
    aos: AosPoints<'a>,
    vertices: &'a [Vertex],
}

impl Source<'_> {
    /// `Shader::shade` from the layout's input into `out`.
    fn shade<O: gl_lighting::Output + ?Sized>(
        &self,
        shader: &Shader,
        out: &mut O,
    ) -> Result<(), ShadeError> {
        match self.layout {
            Layout::Soa => shader.shade(&self.soa, out),
            Layout::Aos => shader.shade(&self.aos, out),
            Layout::Vertices => shader.shade(self.vertices, out),
        }
    }
}

/// Calls the driver the case names, with its sink and layout.
fn call_driver(
    case: &SlicesCase,
    inputs: &SliceInputs,
    out: &mut SliceOutputs,
) -> Result<(), ShadeError> {
    let shader = &case.shader;
    let use_colors = case.use_colors;
    let source = Source {
        layout: case.layout,
        soa: inputs.soa_points(use_colors),
        aos: inputs.aos_points(use_colors),
        vertices: &inputs.vertices,
    };
    let [r, g, b, a] = &mut out.soa[..] else {
        unreachable!("four channels")
    };
    let mut soa_colors = SoaColorsMut { r, g, b, a };
    match (case.sink, case.layout) {
        (Sink::Many(_), _) => {
            let mut outputs = Outputs::new();
            for (o, s) in out.many_outputs.iter().zip(out.many.iter_mut()) {
                outputs = outputs.with(*o, s.as_mut_slice());
            }
            outputs = outputs.with(ColorOutput::Color, out.many_rgba.as_mut_slice());
            source.shade(shader, &mut outputs)
        }
        // The convenience wrappers, where one exists for this combination.
        (Sink::SoaColors, Layout::Soa) if case.wrapper && !use_colors => {
            shader.shade_soa(source.soa.position, source.soa.normal, &mut soa_colors)
        }
        (Sink::Vec4s, Layout::Aos) if case.wrapper && !use_colors => {
            shader.shade_aos(&inputs.aos_position, &inputs.aos_normal, &mut out.vec4s)
        }
        (Sink::Vec4s, Layout::Vertices) if case.wrapper => {
            shader.shade_vertices(&inputs.vertices, &mut out.vec4s)
        }
        (Sink::Vec4s, _) => source.shade(shader, out.vec4s.as_mut_slice()),
        (Sink::Rgba8, _) => source.shade(shader, out.rgba.as_mut_slice()),
        (Sink::SoaColors, _) => source.shade(shader, &mut soa_colors),
    }
}

fn run_slices(case: &SlicesCase) {
    let inputs = SliceInputs::new(case);
    let mut out = SliceOutputs::new(case);
    let result = call_driver(case, &inputs, &mut out);
    let context = || format!("{}\n{:#?}", case.describe(), case.shader.state());
    if case.mismatched() {
        check_rejected(result, inputs.source_len(case.layout), &out, &context);
        return;
    }
    assert_eq!(result, Ok(()), "{}", context());
    let shaded = case.shaded_points();
    check_written(case, &out, &shaded, &context);
    // And against the reference, through the same checks as a scene's vertices.
    check_points(&case.shader, &shaded, &context);
}

/// A call with a mismatched length: `LengthMismatch`, expecting the point count the driver
/// sees and naming a slice of another length, with nothing written.
fn check_rejected(
    result: Result<(), ShadeError>,
    source_len: usize,
    out: &SliceOutputs,
    context: &dyn Fn() -> String,
) {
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
        Err(e) => panic!("a length mismatch reported as {e:?}\n{}", context()),
    }
    assert!(out.untouched(), "a failed call wrote output\n{}", context());
}

/// Every point of the sink's outputs is bitwise `shade_batch` with the point in every lane
/// (RGBA8: `rgba8()` of it).
fn check_written(
    case: &SlicesCase,
    out: &SliceOutputs,
    shaded: &[Point],
    context: &dyn Fn() -> String,
) {
    for (i, &p) in shaded.iter().enumerate() {
        let batch = case.shader.shade_batch(&splat_batch(&p));
        let expect = batch.front.color.lane(0);
        let ctx = || format!("point {i} {p:?}\n{}", context());
        match case.sink {
            Sink::Vec4s => assert!(
                same_color(out.vec4s[i], expect),
                "{} != {expect}\n{}",
                out.vec4s[i],
                ctx()
            ),
            Sink::Rgba8 => assert_eq!(out.rgba[i], rgba8(expect), "{}", ctx()),
            Sink::SoaColors => {
                let s = &out.soa;
                let got = Vec4::new(s[0][i], s[1][i], s[2][i], s[3][i]);
                assert!(same_color(got, expect), "{got} != {expect}\n{}", ctx());
            }
            Sink::Many(_) => {
                for (o, s) in out.many_outputs.iter().zip(&out.many) {
                    let e = o.select(&batch).lane(0);
                    assert!(same_color(s[i], e), "{o:?}: {} != {e}\n{}", s[i], ctx());
                }
                assert_eq!(out.many_rgba[i], rgba8(expect), "{}", ctx());
            }
        }
    }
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
