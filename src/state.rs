//! Lighting state and its validation: the values set by `glLight`, `glMaterial`,
//! `glLightModel`, `glColorMaterial` and `glEnable(GL_NORMALIZE / GL_CLAMP_VERTEX_COLOR)`.
//!
//! Every type starts at OpenGL's defaults (light 0 white diffuse and specular, the others
//! black; the material's ambient 0.2, diffuse 0.8; scene ambient 0.2), and
//! [`LightingState::validate`] rejects exactly what OpenGL rejects with `GL_INVALID_VALUE`
//! plus the values OpenGL leaves undefined (NaN, infinities, a positional light whose
//! attenuation is identically zero, a spotlight with no direction). Errors name the field
//! the way a scene file spells it, so `lights[2].spot_cutoff: 95 is not in [0, 90] and is
//! not 180` points straight at the offending number.

use core::fmt;
use glam::{Vec3, Vec4};

/// One light source: the parameters of `glLightfv(GL_LIGHTi, ...)`, in eye coordinates.
///
/// [`Light::default`] is OpenGL's default for `GL_LIGHT1` .. `GL_LIGHT7` (black diffuse and
/// specular); [`Light::light0`] is the default of `GL_LIGHT0` (white diffuse and specular).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// `GL_AMBIENT`, default (0, 0, 0, 1).
    pub ambient: Vec4,
    /// `GL_DIFFUSE`, default (0, 0, 0, 1), or (1, 1, 1, 1) for light 0.
    pub diffuse: Vec4,
    /// `GL_SPECULAR`, default (0, 0, 0, 1), or (1, 1, 1, 1) for light 0.
    pub specular: Vec4,
    /// `GL_POSITION` in eye coordinates, homogeneous. `w = 0` is a directional light shining
    /// along `-xyz`; otherwise the light sits at `xyz / w`. Default (0, 0, 1, 0).
    pub position: Vec4,
    /// `GL_SPOT_DIRECTION` in eye coordinates, default (0, 0, -1). Need not be unit length.
    pub spot_direction: Vec3,
    /// `GL_SPOT_EXPONENT` in [0, 128], default 0.
    pub spot_exponent: f32,
    /// `GL_SPOT_CUTOFF` in degrees: [0, 90], or 180 for "not a spotlight" (the default).
    pub spot_cutoff: f32,
    /// `GL_CONSTANT_ATTENUATION` (k0), default 1.
    pub constant_attenuation: f32,
    /// `GL_LINEAR_ATTENUATION` (k1), default 0.
    pub linear_attenuation: f32,
    /// `GL_QUADRATIC_ATTENUATION` (k2), default 0.
    pub quadratic_attenuation: f32,
}

impl Default for Light {
    /// OpenGL's default for every light except light 0: black diffuse and specular.
    fn default() -> Self {
        Self {
            ambient: Vec4::new(0.0, 0.0, 0.0, 1.0),
            diffuse: Vec4::new(0.0, 0.0, 0.0, 1.0),
            specular: Vec4::new(0.0, 0.0, 0.0, 1.0),
            position: Vec4::new(0.0, 0.0, 1.0, 0.0),
            spot_direction: Vec3::new(0.0, 0.0, -1.0),
            spot_exponent: 0.0,
            spot_cutoff: 180.0,
            constant_attenuation: 1.0,
            linear_attenuation: 0.0,
            quadratic_attenuation: 0.0,
        }
    }
}

impl Light {
    /// OpenGL's default for `GL_LIGHT0`: like [`Light::default`] but with white diffuse and
    /// specular, so that enabling light 0 alone lights a scene.
    #[must_use]
    pub fn light0() -> Self {
        Self {
            diffuse: Vec4::ONE,
            specular: Vec4::ONE,
            ..Self::default()
        }
    }

    /// A directional light: `GL_POSITION = (to_light, 0)`, infinitely far away in the
    /// direction `to_light` (any nonzero length), shining along `-to_light`, with
    /// `GL_DIFFUSE` and `GL_SPECULAR` = `color` and the other parameters at their defaults.
    ///
    /// ```
    /// use gl_lighting::glam::{Vec3, Vec4};
    /// use gl_lighting::Light;
    ///
    /// // The light above the scene shines down: GL_POSITION (0, 1, 0, 0).
    /// let sun = Light::directional(Vec3::Y, Vec4::new(1.0, 0.9, 0.8, 1.0));
    /// assert_eq!(sun.position, Vec4::new(0.0, 1.0, 0.0, 0.0));
    /// assert!(sun.is_directional() && !sun.is_spot());
    /// ```
    #[must_use]
    pub fn directional(to_light: Vec3, color: Vec4) -> Self {
        Self {
            position: to_light.extend(0.0),
            diffuse: color,
            specular: color,
            ..Self::default()
        }
    }

    /// A point light at `position`: `GL_POSITION = (position, 1)`, shining in every
    /// direction, with `GL_DIFFUSE` and `GL_SPECULAR` = `color`, no attenuation (k0 = 1,
    /// k1 = k2 = 0: see [`with_attenuation`](Self::with_attenuation)) and no cone.
    ///
    /// ```
    /// use gl_lighting::glam::{Vec3, Vec4};
    /// use gl_lighting::{reference, Light, LightingState};
    ///
    /// // 2 units above a point facing it, with k0 = 1, k1 = 0.5: att = 1 / (1 + 0.5 * 2).
    /// let bulb = Light::point(Vec3::new(0.0, 0.0, 2.0), Vec4::ONE).with_attenuation(1.0, 0.5, 0.0);
    /// let mut state = LightingState::with_lights([bulb]);
    /// state.light_model.ambient = Vec4::ZERO;
    /// let terms = reference::terms(&state, Vec3::ZERO, Vec3::Z);
    /// assert_eq!(terms.front.lights[0].attenuation, 0.5);
    /// // The default material's diffuse 0.8, halved.
    /// let lit = reference::shade(&state, Vec3::ZERO, Vec3::Z);
    /// assert!((lit.front.color - Vec4::new(0.4, 0.4, 0.4, 1.0)).abs().max_element() < 1e-7);
    /// ```
    #[must_use]
    pub fn point(position: Vec3, color: Vec4) -> Self {
        Self {
            position: position.extend(1.0),
            diffuse: color,
            specular: color,
            ..Self::default()
        }
    }

    /// A spotlight at `position` (`GL_POSITION = (position, 1)`) whose cone has the axis
    /// `spot_direction` (`GL_SPOT_DIRECTION`, any nonzero length), the half-angle
    /// `spot_cutoff` in degrees (`GL_SPOT_CUTOFF`: 0 to 90) and the falloff `spot_exponent`
    /// (`GL_SPOT_EXPONENT`: 0 to 128), with `GL_DIFFUSE` and `GL_SPECULAR` = `color` and no
    /// attenuation. The values are checked where every state is, by
    /// [`LightingState::validate`] (and so by `Shader::new`).
    ///
    /// ```
    /// use gl_lighting::glam::{Vec3, Vec4};
    /// use gl_lighting::{reference, Light, LightingState};
    ///
    /// // One unit above the origin, pointing down, a 45° cone, exponent 2.
    /// let spot = Light::spot(Vec3::Z, -Vec3::Z, 2.0, 45.0, Vec4::ONE);
    /// let state = LightingState::with_lights([spot]);
    /// let spot_factor = |x: f32| {
    ///     let p = Vec3::new(x, 0.0, 0.0);
    ///     reference::terms(&state, p, Vec3::Z).front.lights[0].spot
    /// };
    /// assert_eq!(spot_factor(0.0), 1.0); // on the axis: t = 1
    /// // At x = 0.5, t = cos(angle off the axis) = 1 / sqrt(1.25), and t² = 0.8.
    /// assert!((spot_factor(0.5) - 0.8).abs() < 1e-6);
    /// // At x = 2, t = 1 / sqrt(5) < cos 45°: outside the cone.
    /// assert_eq!(spot_factor(2.0), 0.0);
    /// ```
    #[must_use]
    pub fn spot(
        position: Vec3,
        spot_direction: Vec3,
        spot_exponent: f32,
        spot_cutoff: f32,
        color: Vec4,
    ) -> Self {
        Self {
            spot_direction,
            spot_exponent,
            spot_cutoff,
            ..Self::point(position, color)
        }
    }

    /// The light with `GL_CONSTANT_ATTENUATION`, `GL_LINEAR_ATTENUATION` and
    /// `GL_QUADRATIC_ATTENUATION` set: a positional light at distance d is scaled by
    /// 1 / (constant + linear d + quadratic d²). Directional lights ignore it.
    #[must_use]
    pub fn with_attenuation(self, constant: f32, linear: f32, quadratic: f32) -> Self {
        Self {
            constant_attenuation: constant,
            linear_attenuation: linear,
            quadratic_attenuation: quadratic,
            ..self
        }
    }

    /// The light with `GL_AMBIENT` set (the constructors leave it black, OpenGL's default).
    #[must_use]
    pub fn with_ambient(self, ambient: Vec4) -> Self {
        Self { ambient, ..self }
    }

    /// True when `GL_POSITION.w` is zero: the light is infinitely far away and has no
    /// attenuation.
    pub fn is_directional(&self) -> bool {
        self.position.w == 0.0
    }

    /// True when `GL_SPOT_CUTOFF` is not 180, i.e. the spot cone applies.
    pub fn is_spot(&self) -> bool {
        self.spot_cutoff != 180.0
    }
}

/// A surface material: the parameters of `glMaterialfv(face, ...)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// `GL_AMBIENT`, default (0.2, 0.2, 0.2, 1).
    pub ambient: Vec4,
    /// `GL_DIFFUSE`, default (0.8, 0.8, 0.8, 1). Its alpha is the alpha of the lit color.
    pub diffuse: Vec4,
    /// `GL_SPECULAR`, default (0, 0, 0, 1).
    pub specular: Vec4,
    /// `GL_EMISSION`, default (0, 0, 0, 1).
    pub emission: Vec4,
    /// `GL_SHININESS` in [0, 128], default 0.
    pub shininess: f32,
}

impl Default for Material {
    /// OpenGL's default material, the same for the front and the back face.
    fn default() -> Self {
        Self {
            ambient: Vec4::new(0.2, 0.2, 0.2, 1.0),
            diffuse: Vec4::new(0.8, 0.8, 0.8, 1.0),
            specular: Vec4::new(0.0, 0.0, 0.0, 1.0),
            emission: Vec4::new(0.0, 0.0, 0.0, 1.0),
            shininess: 0.0,
        }
    }
}

/// `GL_LIGHT_MODEL_COLOR_CONTROL`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ColorControl {
    /// `GL_SINGLE_COLOR` (the default): specular is added into the primary color.
    #[default]
    SingleColor,
    /// `GL_SEPARATE_SPECULAR_COLOR`: specular goes to the secondary color, added after
    /// texturing.
    SeparateSpecularColor,
}

/// The light model: the parameters of `glLightModel`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightModel {
    /// `GL_LIGHT_MODEL_AMBIENT`, the scene ambient, default (0.2, 0.2, 0.2, 1).
    pub ambient: Vec4,
    /// `GL_LIGHT_MODEL_LOCAL_VIEWER`, default false (the viewer is at infinity along +z).
    pub local_viewer: bool,
    /// `GL_LIGHT_MODEL_TWO_SIDE`, default false.
    pub two_side: bool,
    /// `GL_LIGHT_MODEL_COLOR_CONTROL`, default [`ColorControl::SingleColor`].
    pub color_control: ColorControl,
}

impl Default for LightModel {
    fn default() -> Self {
        Self {
            ambient: Vec4::new(0.2, 0.2, 0.2, 1.0),
            local_viewer: false,
            two_side: false,
            color_control: ColorControl::SingleColor,
        }
    }
}

impl LightModel {
    /// True with `GL_SEPARATE_SPECULAR_COLOR`.
    pub fn separate_specular(&self) -> bool {
        self.color_control == ColorControl::SeparateSpecularColor
    }
}

/// A polygon face, as `glColorMaterial`'s `face` argument.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Face {
    /// `GL_FRONT`.
    Front,
    /// `GL_BACK`.
    Back,
    /// `GL_FRONT_AND_BACK` (the default).
    #[default]
    FrontAndBack,
}

impl Face {
    /// True when this face selection includes the front face.
    pub fn includes_front(self) -> bool {
        matches!(self, Face::Front | Face::FrontAndBack)
    }

    /// True when this face selection includes the back face.
    pub fn includes_back(self) -> bool {
        matches!(self, Face::Back | Face::FrontAndBack)
    }
}

/// Which material property follows the current color under `GL_COLOR_MATERIAL`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ColorMaterialMode {
    /// `GL_EMISSION`.
    Emission,
    /// `GL_AMBIENT`.
    Ambient,
    /// `GL_DIFFUSE`.
    Diffuse,
    /// `GL_SPECULAR`.
    Specular,
    /// `GL_AMBIENT_AND_DIFFUSE` (the default).
    #[default]
    AmbientAndDiffuse,
}

/// `glColorMaterial(face, mode)` while `GL_COLOR_MATERIAL` is enabled.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct ColorMaterial {
    /// The face(s) whose material tracks the color.
    pub face: Face,
    /// The property that tracks the color.
    pub mode: ColorMaterialMode,
}

impl ColorMaterial {
    /// Applies the tracking to `material` of face `front_face` (true = front): returns the
    /// material with the tracked property replaced by `color`. Shininess never tracks.
    pub fn apply(&self, material: &Material, front_face: bool, color: Vec4) -> Material {
        let tracks = if front_face {
            self.face.includes_front()
        } else {
            self.face.includes_back()
        };
        let mut m = *material;
        if tracks {
            match self.mode {
                ColorMaterialMode::Emission => m.emission = color,
                ColorMaterialMode::Ambient => m.ambient = color,
                ColorMaterialMode::Diffuse => m.diffuse = color,
                ColorMaterialMode::Specular => m.specular = color,
                ColorMaterialMode::AmbientAndDiffuse => {
                    m.ambient = color;
                    m.diffuse = color;
                }
            }
        }
        m
    }
}

/// The complete fixed-function lighting state, with `GL_LIGHTING` enabled.
///
/// `LightingState::default()` is OpenGL's initial state with no light enabled; push
/// [`Light::light0`] to get the classic "one white light" default.
#[derive(Clone, Debug, PartialEq)]
pub struct LightingState {
    /// `glLightModel` parameters.
    pub light_model: LightModel,
    /// The front material (`GL_FRONT`).
    pub material: Material,
    /// The back material (`GL_BACK`); `None` means the same as the front material. Used only
    /// with two-sided lighting.
    pub back_material: Option<Material>,
    /// The enabled lights, in order. Any number works.
    pub lights: Vec<Light>,
    /// `GL_COLOR_MATERIAL`: `None` when disabled (the default).
    pub color_material: Option<ColorMaterial>,
    /// `GL_NORMALIZE`: normalize each normal before lighting. Default false: normals are used
    /// as given, so a non-unit normal scales diffuse by |n| and specular by |n|^shininess.
    pub normalize: bool,
    /// `GL_CLAMP_VERTEX_COLOR`: clamp the primary and secondary colors to [0, 1] after
    /// summing. Default true.
    pub clamp_vertex_color: bool,
}

impl Default for LightingState {
    fn default() -> Self {
        Self {
            light_model: LightModel::default(),
            material: Material::default(),
            back_material: None,
            lights: Vec::new(),
            color_material: None,
            normalize: false,
            clamp_vertex_color: true,
        }
    }
}

impl LightingState {
    /// A state with OpenGL's defaults and the given lights enabled.
    pub fn with_lights(lights: impl IntoIterator<Item = Light>) -> Self {
        Self {
            lights: lights.into_iter().collect(),
            ..Self::default()
        }
    }

    /// The material of the back face: the back material if set, else the front one.
    pub fn back(&self) -> &Material {
        self.back_material.as_ref().unwrap_or(&self.material)
    }

    /// Checks every value against OpenGL's rules; see [`StateError`] for what is rejected.
    pub fn validate(&self) -> Result<(), StateError> {
        // The common case, a good state, is recognised in one branch-free pass that names
        // no field; anything it does not accept (every bad state among them) is checked
        // field by field, which finds the first bad field and its value.
        if self.plainly_valid() {
            return Ok(());
        }
        self.validate_fields()
    }

    /// True only for a state that [`validate_fields`](Self::validate_fields) accepts (it
    /// may say false for a good one, which is then checked field by field): every number
    /// finite, every range and rule held. A finite x has x·0 = ±0 and an infinity or NaN
    /// gives NaN, so a sum of such products is 0 exactly when every term is finite; the
    /// range tests are false for NaN.
    fn plainly_valid(&self) -> bool {
        let zero = |v: Vec4| v * 0.0;
        let material = |m: &Material| {
            let z = zero(m.ambient) + zero(m.diffuse) + zero(m.specular) + zero(m.emission);
            z.cmpeq(Vec4::ZERO).all() & (0.0..=128.0).contains(&m.shininess)
        };
        // The light's scalars in two vectors, so that their range tests are vector compares:
        // the compiled loop takes 74 instructions per light, against 92 with each scalar
        // tested on its own.
        let light = |l: &Light| {
            let d = l.spot_direction;
            let z = zero(l.ambient)
                + zero(l.diffuse)
                + zero(l.specular)
                + zero(l.position)
                + zero(d.extend(l.spot_cutoff));
            let exponent_and_k = Vec4::new(
                l.spot_exponent,
                l.constant_attenuation,
                l.linear_attenuation,
                l.quadratic_attenuation,
            );
            let in_range = exponent_and_k.cmpge(Vec4::ZERO)
                & exponent_and_k.cmple(Vec4::new(128.0, f32::MAX, f32::MAX, f32::MAX));
            // The three attenuation factors, not the exponent.
            let k_nonzero = exponent_and_k.cmpne(Vec4::ZERO).bitmask() & 0b1110 != 0;
            z.cmpeq(Vec4::ZERO).all()
                & in_range.all()
                & ((0.0..=90.0).contains(&l.spot_cutoff) | (l.spot_cutoff == 180.0))
                & (l.is_directional() | k_nonzero)
                & (!l.is_spot() | (d != Vec3::ZERO))
        };
        zero(self.light_model.ambient).cmpeq(Vec4::ZERO).all()
            & material(&self.material)
            & self.back_material.as_ref().is_none_or(material)
            & self.lights.iter().fold(true, |ok, l| ok & light(l))
    }

    /// [`validate`](Self::validate) field by field, in the order a scene file lists them:
    /// the first bad field is the error.
    fn validate_fields(&self) -> Result<(), StateError> {
        check_vec4(
            &FieldPath::Name("light_model.ambient"),
            self.light_model.ambient,
        )?;
        check_material(&FieldPath::Name("material"), &self.material)?;
        if let Some(back) = &self.back_material {
            check_material(&FieldPath::Name("back_material"), back)?;
        }
        for (i, light) in self.lights.iter().enumerate() {
            check_light(&FieldPath::Light(i), light)?;
        }
        Ok(())
    }
}

/// What is wrong with a rejected value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum StateErrorKind {
    /// NaN or an infinity.
    NotFinite,
    /// Shininess or spot exponent outside [0, 128].
    OutOfRange,
    /// Spot cutoff outside [0, 90] and not 180.
    BadSpotCutoff,
    /// A negative attenuation factor.
    NegativeAttenuation,
    /// All three attenuation factors zero on a positional light (infinite light).
    ZeroAttenuation,
    /// A zero spot direction on a light whose cutoff is not 180 (no cone axis).
    ZeroSpotDirection,
}

/// A rejected lighting state: which field, its value, and why.
///
/// Its `Display` is one line, for example
/// `lights[2].spot_cutoff: 95 is not in [0, 90] and is not 180`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StateError {
    /// The field path as a scene file spells it, e.g. `lights[2].spot_cutoff`.
    pub field: String,
    /// The offending value as written in the message.
    pub value: String,
    /// The rule it breaks.
    pub kind: StateErrorKind,
}

impl fmt::Display for StateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let why = match self.kind {
            StateErrorKind::NotFinite => "is not a finite number",
            StateErrorKind::OutOfRange => "is not in [0, 128]",
            StateErrorKind::BadSpotCutoff => "is not in [0, 90] and is not 180",
            StateErrorKind::NegativeAttenuation => "is negative",
            StateErrorKind::ZeroAttenuation => "is all zero on a positional light",
            StateErrorKind::ZeroSpotDirection => {
                "is the zero vector on a spotlight (spot_cutoff is not 180)"
            }
        };
        write!(f, "{}: {} {}", self.field, self.value, why)
    }
}

impl std::error::Error for StateError {}

/// Where a checked value sits, as a scene file spells it (`lights[2].spot_cutoff`), formatted
/// only when the value is rejected: validating a good state builds no string.
#[derive(Clone, Copy, Debug)]
enum FieldPath<'a> {
    /// A top-level name such as `material`.
    Name(&'static str),
    /// `lights[i]`.
    Light(usize),
    /// `parent.name`.
    Member(&'a FieldPath<'a>, &'static str),
    /// `parent[i]`, a vector component.
    Component(&'a FieldPath<'a>, usize),
}

impl<'a> FieldPath<'a> {
    fn member(&'a self, name: &'static str) -> Self {
        FieldPath::Member(self, name)
    }
}

impl fmt::Display for FieldPath<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FieldPath::Name(name) => f.write_str(name),
            FieldPath::Light(i) => write!(f, "lights[{i}]"),
            FieldPath::Member(parent, name) => write!(f, "{parent}.{name}"),
            FieldPath::Component(parent, i) => write!(f, "{parent}[{i}]"),
        }
    }
}

/// A rejected number as the message writes it. `{}` writes out every digit of a very large
/// or very small f32 (`340282350000000000000000000000000000000`); those are written in
/// exponent form instead (`3.4028235e38`), the shortest that reads back as the same f32, as
/// a scene file would write them.
struct Number(f32);

impl fmt::Display for Number {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let magnitude = self.0.abs();
        if magnitude.is_finite() && magnitude != 0.0 && !(1e-4..1e16).contains(&magnitude) {
            write!(f, "{:e}", self.0)
        } else {
            write!(f, "{}", self.0)
        }
    }
}

#[cold]
fn error(field: &FieldPath<'_>, value: impl fmt::Display, kind: StateErrorKind) -> StateError {
    StateError {
        field: field.to_string(),
        value: value.to_string(),
        kind,
    }
}

fn check_finite(field: &FieldPath<'_>, value: f32) -> Result<(), StateError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(error(field, Number(value), StateErrorKind::NotFinite))
    }
}

/// Checks every component of a vector, naming the first non-finite one.
fn check_components(field: &FieldPath<'_>, components: &[f32]) -> Result<(), StateError> {
    if components.iter().all(|c| c.is_finite()) {
        return Ok(());
    }
    for (i, &c) in components.iter().enumerate() {
        check_finite(&FieldPath::Component(field, i), c)?;
    }
    Ok(())
}

fn check_vec4(field: &FieldPath<'_>, v: Vec4) -> Result<(), StateError> {
    check_components(field, &v.to_array())
}

fn check_vec3(field: &FieldPath<'_>, v: Vec3) -> Result<(), StateError> {
    check_components(field, &v.to_array())
}

fn check_0_128(field: &FieldPath<'_>, value: f32) -> Result<(), StateError> {
    check_finite(field, value)?;
    if (0.0..=128.0).contains(&value) {
        Ok(())
    } else {
        Err(error(field, Number(value), StateErrorKind::OutOfRange))
    }
}

fn check_material(path: &FieldPath<'_>, m: &Material) -> Result<(), StateError> {
    check_vec4(&path.member("ambient"), m.ambient)?;
    check_vec4(&path.member("diffuse"), m.diffuse)?;
    check_vec4(&path.member("specular"), m.specular)?;
    check_vec4(&path.member("emission"), m.emission)?;
    check_0_128(&path.member("shininess"), m.shininess)
}

fn check_light(path: &FieldPath<'_>, l: &Light) -> Result<(), StateError> {
    check_vec4(&path.member("ambient"), l.ambient)?;
    check_vec4(&path.member("diffuse"), l.diffuse)?;
    check_vec4(&path.member("specular"), l.specular)?;
    check_vec4(&path.member("position"), l.position)?;
    check_vec3(&path.member("spot_direction"), l.spot_direction)?;
    check_0_128(&path.member("spot_exponent"), l.spot_exponent)?;
    let cutoff_field = path.member("spot_cutoff");
    check_finite(&cutoff_field, l.spot_cutoff)?;
    if !((0.0..=90.0).contains(&l.spot_cutoff) || l.spot_cutoff == 180.0) {
        return Err(error(
            &cutoff_field,
            Number(l.spot_cutoff),
            StateErrorKind::BadSpotCutoff,
        ));
    }
    let k = [
        ("constant_attenuation", l.constant_attenuation),
        ("linear_attenuation", l.linear_attenuation),
        ("quadratic_attenuation", l.quadratic_attenuation),
    ];
    for (name, value) in k {
        let field = path.member(name);
        check_finite(&field, value)?;
        if value < 0.0 {
            return Err(error(
                &field,
                Number(value),
                StateErrorKind::NegativeAttenuation,
            ));
        }
    }
    if !l.is_directional() && k.iter().all(|&(_, v)| v == 0.0) {
        return Err(error(
            path,
            "attenuation (0, 0, 0)",
            StateErrorKind::ZeroAttenuation,
        ));
    }
    if l.is_spot() && l.spot_direction == Vec3::ZERO {
        return Err(error(
            &path.member("spot_direction"),
            "[0, 0, 0]",
            StateErrorKind::ZeroSpotDirection,
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_opengls() {
        let l = Light::default();
        assert_eq!(l.diffuse, Vec4::new(0.0, 0.0, 0.0, 1.0));
        assert_eq!(l.specular, Vec4::new(0.0, 0.0, 0.0, 1.0));
        assert_eq!(l.position, Vec4::new(0.0, 0.0, 1.0, 0.0));
        assert_eq!(l.spot_direction, Vec3::new(0.0, 0.0, -1.0));
        assert_eq!(l.spot_cutoff, 180.0);
        assert_eq!(
            (
                l.constant_attenuation,
                l.linear_attenuation,
                l.quadratic_attenuation
            ),
            (1.0, 0.0, 0.0)
        );
        let l0 = Light::light0();
        assert_eq!(l0.diffuse, Vec4::ONE);
        assert_eq!(l0.specular, Vec4::ONE);
        assert_eq!(l0.ambient, Vec4::new(0.0, 0.0, 0.0, 1.0));
        let m = Material::default();
        assert_eq!(m.ambient, Vec4::new(0.2, 0.2, 0.2, 1.0));
        assert_eq!(m.diffuse, Vec4::new(0.8, 0.8, 0.8, 1.0));
        assert_eq!(m.specular, Vec4::new(0.0, 0.0, 0.0, 1.0));
        assert_eq!(m.shininess, 0.0);
        let s = LightingState::default();
        assert_eq!(s.light_model.ambient, Vec4::new(0.2, 0.2, 0.2, 1.0));
        assert!(!s.light_model.local_viewer && !s.light_model.two_side);
        assert!(s.color_material.is_none() && !s.normalize && s.clamp_vertex_color);
        assert!(s.lights.is_empty());
    }

    #[test]
    fn constructors_set_exactly_the_gl_parameters_they_name() {
        let red = Vec4::new(1.0, 0.0, 0.0, 1.0);
        let black = Vec4::new(0.0, 0.0, 0.0, 1.0);
        let d = Light::directional(Vec3::new(0.0, 0.6, 0.8), red);
        assert_eq!(
            d,
            Light {
                position: Vec4::new(0.0, 0.6, 0.8, 0.0),
                diffuse: red,
                specular: red,
                ..Light::default()
            }
        );
        assert_eq!(d.ambient, black);
        assert!(d.is_directional());

        let p = Light::point(Vec3::new(1.0, 2.0, 3.0), Vec4::ONE);
        assert_eq!(p.position, Vec4::new(1.0, 2.0, 3.0, 1.0));
        assert!(!p.is_directional() && !p.is_spot());
        assert_eq!(
            (p.diffuse, p.specular, p.ambient, p.spot_cutoff),
            (Vec4::ONE, Vec4::ONE, black, 180.0)
        );
        assert_eq!(
            (
                p.constant_attenuation,
                p.linear_attenuation,
                p.quadratic_attenuation
            ),
            (1.0, 0.0, 0.0)
        );

        let s = Light::spot(Vec3::Z, Vec3::new(0.0, 0.0, -2.0), 16.0, 30.0, red)
            .with_attenuation(0.5, 0.25, 0.125)
            .with_ambient(Vec4::splat(0.1));
        assert_eq!(
            s,
            Light {
                ambient: Vec4::splat(0.1),
                diffuse: red,
                specular: red,
                position: Vec4::new(0.0, 0.0, 1.0, 1.0),
                spot_direction: Vec3::new(0.0, 0.0, -2.0),
                spot_exponent: 16.0,
                spot_cutoff: 30.0,
                constant_attenuation: 0.5,
                linear_attenuation: 0.25,
                quadratic_attenuation: 0.125,
            }
        );
        assert!(s.is_spot());
        // Every constructed light above is valid; the constructors themselves check nothing.
        assert_eq!(LightingState::with_lights([d, p, s]).validate(), Ok(()));
        let wide_cone = Light::spot(Vec3::Z, -Vec3::Z, 0.0, 95.0, red);
        assert_eq!(
            LightingState::with_lights([wide_cone])
                .validate()
                .unwrap_err()
                .to_string(),
            "lights[0].spot_cutoff: 95 is not in [0, 90] and is not 180"
        );
        let no_falloff = Light::point(Vec3::Z, red).with_attenuation(0.0, 0.0, 0.0);
        assert_eq!(
            LightingState::with_lights([no_falloff])
                .validate()
                .unwrap_err()
                .to_string(),
            "lights[0]: attenuation (0, 0, 0) is all zero on a positional light"
        );
    }

    fn rejected(f: impl FnOnce(&mut LightingState)) -> String {
        let mut s =
            LightingState::with_lights([Light::light0(), Light::default(), Light::default()]);
        f(&mut s);
        s.validate().unwrap_err().to_string()
    }

    #[test]
    fn error_messages_name_field_and_value() {
        assert_eq!(
            rejected(|s| s.lights[2].spot_cutoff = 95.0),
            "lights[2].spot_cutoff: 95 is not in [0, 90] and is not 180"
        );
        assert_eq!(
            rejected(|s| s.material.shininess = 128.5),
            "material.shininess: 128.5 is not in [0, 128]"
        );
        assert_eq!(
            rejected(|s| s.lights[1].spot_exponent = -1.0),
            "lights[1].spot_exponent: -1 is not in [0, 128]"
        );
        assert_eq!(
            rejected(|s| s.lights[0].linear_attenuation = -0.5),
            "lights[0].linear_attenuation: -0.5 is negative"
        );
        assert_eq!(
            rejected(|s| s.light_model.ambient.z = f32::NAN),
            "light_model.ambient[2]: NaN is not a finite number"
        );
        assert_eq!(
            rejected(|s| s.back_material = Some(Material {
                emission: Vec4::new(0.0, f32::INFINITY, 0.0, 1.0),
                ..Material::default()
            })),
            "back_material.emission[1]: inf is not a finite number"
        );
        assert_eq!(
            rejected(|s| {
                s.lights[1].position.w = 1.0;
                s.lights[1].constant_attenuation = 0.0;
            }),
            "lights[1]: attenuation (0, 0, 0) is all zero on a positional light"
        );
        // The spot exponent, next to the attenuation factors, does not count as one.
        assert_eq!(
            rejected(|s| {
                s.lights[1].position.w = 1.0;
                s.lights[1].constant_attenuation = 0.0;
                s.lights[1].spot_exponent = 2.0;
            }),
            "lights[1]: attenuation (0, 0, 0) is all zero on a positional light"
        );
        assert_eq!(
            rejected(|s| {
                s.lights[0].spot_cutoff = 45.0;
                s.lights[0].spot_direction = Vec3::ZERO;
            }),
            "lights[0].spot_direction: [0, 0, 0] is the zero vector on a spotlight (spot_cutoff is not 180)"
        );
        assert_eq!(
            rejected(|s| s.lights[0].spot_cutoff = f32::NAN),
            "lights[0].spot_cutoff: NaN is not a finite number"
        );
        // Very large and very small numbers in exponent form, not digit by digit.
        assert_eq!(
            rejected(|s| s.material.shininess = f32::MAX),
            "material.shininess: 3.4028235e38 is not in [0, 128]"
        );
        assert_eq!(
            rejected(|s| s.lights[2].quadratic_attenuation = -1e-30),
            "lights[2].quadratic_attenuation: -1e-30 is negative"
        );
        assert_eq!(
            rejected(|s| s.lights[1].spot_cutoff = 1e16),
            "lights[1].spot_cutoff: 1e16 is not in [0, 90] and is not 180"
        );
        assert_eq!(
            rejected(|s| s.lights[1].spot_cutoff = 9.9e15),
            "lights[1].spot_cutoff: 9900000000000000 is not in [0, 90] and is not 180"
        );
        assert_eq!(
            rejected(|s| s.material.shininess = -0.0001),
            "material.shininess: -0.0001 is not in [0, 128]"
        );
    }

    #[test]
    fn boundary_values_are_accepted() {
        let mut s = LightingState::with_lights([Light::light0()]);
        for (cutoff, exponent, shininess) in
            [(0.0, 0.0, 0.0), (90.0, 128.0, 128.0), (180.0, 1.0, 1.0)]
        {
            s.lights[0].spot_cutoff = cutoff;
            s.lights[0].spot_exponent = exponent;
            s.material.shininess = shininess;
            assert_eq!(s.validate(), Ok(()), "cutoff {cutoff}");
        }
        // A zero spot direction is harmless when the cone is off, and a directional light
        // needs no attenuation at all.
        s.lights[0].spot_cutoff = 180.0;
        s.lights[0].spot_direction = Vec3::ZERO;
        s.lights[0].constant_attenuation = 0.0;
        assert_eq!(s.validate(), Ok(()));
    }

    /// Good states pass the one-pass check, not only the field-by-field one: a fast path
    /// that rejected them would still give the right answer, only slower, so nothing else
    /// would show it.
    #[test]
    fn good_states_pass_the_one_pass_check() {
        for s in &crate::scenarios::ScenarioFile::benchmark().scenarios {
            assert!(s.state.plainly_valid(), "{}", s.name);
        }
        let mut s = LightingState::with_lights([Light::light0(), Light::light0()]);
        s.lights[1].position.w = 1.0;
        for (cutoff, exponent, shininess, k) in [
            (0.0, 0.0, 0.0, [1.0, 0.0, 0.0]),
            (90.0, 128.0, 128.0, [0.0, f32::MAX, 0.0]),
            (180.0, 1.0, 1.0, [-0.0, 0.0, f32::MIN_POSITIVE]),
        ] {
            for l in &mut s.lights {
                l.spot_cutoff = cutoff;
                l.spot_exponent = exponent;
                [
                    l.constant_attenuation,
                    l.linear_attenuation,
                    l.quadratic_attenuation,
                ] = k;
            }
            s.material.shininess = shininess;
            assert!(
                s.plainly_valid(),
                "cutoff {cutoff}, exponent {exponent}, k {k:?}"
            );
            assert_eq!(s.validate_fields(), Ok(()));
        }
    }

    #[test]
    fn cutoff_between_90_and_180_is_rejected() {
        for c in [90.001, 179.9, 180.1, -0.001] {
            let e = LightingState::with_lights([Light {
                spot_cutoff: c,
                ..Light::light0()
            }])
            .validate()
            .unwrap_err();
            assert_eq!(e.kind, StateErrorKind::BadSpotCutoff, "{c}");
        }
    }
}
