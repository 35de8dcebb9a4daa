//! Runs a user's vertex shader, a fixed-function emulation written in GLSL, on the scenes
//! the campaign generates, and reads its colors back as the output format.
//!
//! The state reaches the shader one of two ways ([`Interface`]): through OpenGL's built-in
//! state (a compatibility-profile shader reading `gl_LightSource[]`, `gl_FrontMaterial`, ...,
//! plus the `glcheck_*` uniforms of [`BUILTIN_UNIFORMS`] for what GLSL has no built-in for),
//! or through uniforms, attributes and varyings of the shader's own naming, which a
//! [`Mapping`] file names. The shader's `gl_Position` is not used: its `main` is renamed and
//! a `main` of glcheck's calls it, then puts the vertex on its own pixel, so that any
//! shader, whatever its transform uniforms, draws vertex i on pixel i. The colors are read
//! by a generated fragment shader into `GL_RGBA32F` attachments with every GL clamp off:
//! the clamp, like the rest of the model, is the shader's job (`glcheck_clamp`). Back colors
//! of the built-in way come from clockwise triangles inside one pixel with
//! `GL_VERTEX_PROGRAM_TWO_SIDE` on (GL picks `gl_BackColor` for them); mapped varyings are
//! read directly, from points.

use crate::draw::{Target, build_program, read_attachment};
use crate::gl::*;
use gl_lighting::reference;
use gl_lighting::scene::{Scene, ShadeOutput};
use gl_lighting::state::{ColorMaterialMode, Face, Light, LightingState, Material};
use glam::{Vec3, Vec4};
use serde_json::Value;
use std::collections::BTreeMap;
use std::ffi::CString;

/// The uniforms a built-in-state shader may declare for what GLSL has no built-in for,
/// with their GLSL types. Each is optional: a shader that does not declare one does not
/// get it. Booleans may also be declared `int` or `float` (0 or 1).
pub const BUILTIN_UNIFORMS: [(&str, &str, &str); 11] = [
    (
        "glcheck_light_enabled[8]",
        "bool",
        "light i is enabled (`glEnable(GL_LIGHTi)`); the scene's lights are 0..n-1",
    ),
    ("glcheck_light_count", "int", "the number of enabled lights"),
    (
        "glcheck_local_viewer",
        "bool",
        "`GL_LIGHT_MODEL_LOCAL_VIEWER`",
    ),
    ("glcheck_two_side", "bool", "`GL_LIGHT_MODEL_TWO_SIDE`"),
    (
        "glcheck_separate_specular",
        "bool",
        "`GL_LIGHT_MODEL_COLOR_CONTROL` is `GL_SEPARATE_SPECULAR_COLOR`",
    ),
    ("glcheck_color_material", "bool", "`GL_COLOR_MATERIAL`"),
    (
        "glcheck_color_material_face",
        "int",
        "its face: `GL_FRONT` (0x0404), `GL_BACK` (0x0405) or `GL_FRONT_AND_BACK` (0x0408)",
    ),
    (
        "glcheck_color_material_mode",
        "int",
        "its mode: `GL_EMISSION` (0x1600), `GL_AMBIENT` (0x1200), `GL_DIFFUSE` (0x1201), \
         `GL_SPECULAR` (0x1202) or `GL_AMBIENT_AND_DIFFUSE` (0x1602)",
    ),
    ("glcheck_normalize", "bool", "`GL_NORMALIZE`"),
    (
        "glcheck_clamp",
        "bool",
        "`GL_CLAMP_VERTEX_COLOR`: clamp the primary and secondary colors to [0, 1]",
    ),
    (
        "glcheck_pixel",
        "attribute",
        "reserved: glcheck's own attribute placing each vertex on its pixel",
    ),
];

/// The state keys a mapping file's `uniforms` may name. Keys starting with `light_` are per
/// light: their uniform name must contain `{i}`, replaced by the light's index 0..7.
pub const UNIFORM_KEYS: [&str; 37] = [
    "light_enabled",
    "light_ambient",
    "light_diffuse",
    "light_specular",
    "light_position",
    "light_spot_direction",
    "light_spot_exponent",
    "light_spot_cutoff",
    "light_spot_cos_cutoff",
    "light_constant_attenuation",
    "light_linear_attenuation",
    "light_quadratic_attenuation",
    "light_attenuation",
    "light_count",
    "scene_ambient",
    "local_viewer",
    "two_side",
    "separate_specular",
    "color_material",
    "color_material_face",
    "color_material_mode",
    "normalize",
    "clamp",
    "front_ambient",
    "front_diffuse",
    "front_specular",
    "front_emission",
    "front_shininess",
    "back_ambient",
    "back_diffuse",
    "back_specular",
    "back_emission",
    "back_shininess",
    "modelview",
    "projection",
    "modelview_projection",
    "normal_matrix",
];

/// The input keys of a mapping file's `attributes`.
pub const ATTRIBUTE_KEYS: [&str; 3] = ["position", "normal", "color"];
/// The output keys of a mapping file's `varyings`.
pub const VARYING_KEYS: [&str; 4] = [
    "front_primary",
    "front_secondary",
    "back_primary",
    "back_secondary",
];

/// Which names of the shader hold the state, the inputs and the outputs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mapping {
    /// State key ([`UNIFORM_KEYS`]) to uniform name (with `{i}` for per-light keys).
    pub uniforms: BTreeMap<String, String>,
    /// Input key ([`ATTRIBUTE_KEYS`]) to attribute name.
    pub attributes: BTreeMap<String, String>,
    /// Output key ([`VARYING_KEYS`]) to varying name.
    pub varyings: BTreeMap<String, String>,
}

impl Mapping {
    /// Parses a mapping file: `{"uniforms": {...}, "attributes": {...}, "varyings": {...}}`,
    /// each an object of key to name. Unknown keys, names that are not GLSL identifiers
    /// (array indices and struct fields aside) and a missing required key are errors that
    /// name the field.
    pub fn from_json(text: &str) -> Result<Self, String> {
        let v: Value = serde_json::from_str(text).map_err(|e| format!("not JSON: {e}"))?;
        let Value::Object(top) = v else {
            return Err("the mapping must be a JSON object".into());
        };
        let mut m = Mapping::default();
        for (section, map) in &top {
            let (keys, target): (&[&str], &mut BTreeMap<String, String>) = match section.as_str() {
                "uniforms" => (&UNIFORM_KEYS, &mut m.uniforms),
                "attributes" => (&ATTRIBUTE_KEYS, &mut m.attributes),
                "varyings" => (&VARYING_KEYS, &mut m.varyings),
                _ => {
                    return Err(format!(
                        "unknown section `{section}` (expected uniforms, attributes, varyings)"
                    ));
                }
            };
            let Value::Object(map) = map else {
                return Err(format!("`{section}` must be an object of key to name"));
            };
            for (key, name) in map {
                if !keys.contains(&key.as_str()) {
                    return Err(format!(
                        "{section}.{key}: unknown key (expected one of {})",
                        keys.join(", ")
                    ));
                }
                let Value::String(name) = name else {
                    return Err(format!("{section}.{key}: `{name}` is not a string"));
                };
                let per_light =
                    section == "uniforms" && key.starts_with("light_") && key != "light_count";
                if per_light != name.contains("{i}") {
                    return Err(if per_light {
                        format!(
                            "{section}.{key}: `{name}` needs `{{i}}` where the light's index goes"
                        )
                    } else {
                        format!(
                            "{section}.{key}: `{name}` has `{{i}}` but the key is not per light"
                        )
                    });
                }
                let plain = name.replace("{i}", "0");
                if !is_uniform_name(&plain) || (section != "uniforms" && !is_identifier(&plain)) {
                    return Err(format!("{section}.{key}: `{name}` is not a GLSL name"));
                }
                target.insert(key.clone(), name.clone());
            }
        }
        for key in ["position", "normal"] {
            if !m.attributes.contains_key(key) {
                return Err(format!(
                    "attributes.{key}: missing (the {key} input is required)"
                ));
            }
        }
        if !m.varyings.contains_key("front_primary") {
            return Err("varyings.front_primary: missing (the front color is required)".into());
        }
        for (a, b) in [
            ("back_secondary", "back_primary"),
            ("back_secondary", "front_secondary"),
        ] {
            if m.varyings.contains_key(a) && !m.varyings.contains_key(b) {
                return Err(format!("varyings.{a}: given without varyings.{b}"));
            }
        }
        Ok(m)
    }
}

fn is_identifier(s: &str) -> bool {
    let mut c = s.chars();
    c.next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && c.all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !s.starts_with("gl_")
}

/// An identifier with optional `[N]` indices and `.field`s: what `glGetUniformLocation`
/// takes.
fn is_uniform_name(s: &str) -> bool {
    s.split('.').all(|part| {
        let base = part.split('[').next().unwrap_or("");
        let indices_ok = part[base.len()..].split_inclusive(']').all(|ix| {
            ix.len() > 2
                && ix.starts_with('[')
                && ix.ends_with(']')
                && ix[1..ix.len() - 1].bytes().all(|b| b.is_ascii_digit())
        });
        is_identifier(base) && indices_ok
    })
}

/// How the shader receives the state.
#[derive(Clone, Debug, PartialEq)]
pub enum Interface {
    /// GL's built-in state and `gl_FrontColor` & co. (compatibility profile).
    Builtin,
    /// Names of the shader's own, as a mapping file gives them.
    Mapped(Mapping),
}

/// The `#version` of a source: the number and whether it is GLSL ES. GLSL's default is
/// 1.10.
fn version_of(source: &str) -> (u32, bool, String) {
    for line in source.lines() {
        let t = line.trim();
        if let Some(rest) = t.strip_prefix("#version") {
            let mut words = rest.split_whitespace();
            let n = words.next().and_then(|w| w.parse().ok()).unwrap_or(110);
            let profile = words.next().unwrap_or("");
            return (n, n == 100 || profile == "es", t.to_string());
        }
    }
    (110, false, String::new())
}

/// Whether `word` occurs in `source` as a whole identifier.
fn mentions(source: &str, word: &str) -> bool {
    source.match_indices(word).any(|(i, _)| {
        let before = source[..i].chars().next_back();
        let after = source[i + word.len()..].chars().next();
        let ident = |c: Option<char>| c.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_');
        !ident(before) && !ident(after)
    })
}

/// The shader with its `main` renamed and glcheck's `main` appended (see the module docs).
/// Whole-word replacement keeps the line numbers of the driver's log the user's own.
fn wrap_vertex(source: &str, version: u32, es: bool) -> String {
    let mut out = String::with_capacity(source.len() + 256);
    let mut rest = source;
    while let Some(i) = rest.find("main") {
        let before = rest[..i].chars().next_back();
        let after = rest[i + 4..].chars().next();
        let ident = |c: Option<char>| c.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_');
        out += &rest[..i];
        out += if ident(before) || ident(after) {
            "main"
        } else {
            "glcheck_user_main"
        };
        rest = &rest[i + 4..];
    }
    out += rest;
    let input = if (es && version >= 300) || (!es && version >= 130) {
        "in"
    } else {
        "attribute"
    };
    out += &format!(
        "\n{input} vec4 glcheck_pixel;\nvoid main() {{\n    glcheck_user_main();\n    \
         gl_Position = glcheck_pixel;\n    gl_PointSize = 1.0;\n}}\n"
    );
    out
}

/// A fragment shader that writes `inputs` (varyings, or `gl_Color` and
/// `gl_SecondaryColor`) to the draw buffers, in the vertex shader's language version.
fn fragment_for(version_line: &str, version: u32, es: bool, varying: Option<&str>) -> String {
    let mut s = String::new();
    if !version_line.is_empty() {
        s += version_line;
        s += "\n";
    }
    match varying {
        None => {
            s += "void main() {\n    gl_FragData[0] = gl_Color;\n    gl_FragData[1] = gl_SecondaryColor;\n}\n"
        }
        Some(v) if es && version >= 300 => {
            s += &format!(
                "precision highp float;\nin vec4 {v};\nout vec4 glcheck_out;\nvoid main() {{ glcheck_out = {v}; }}\n"
            )
        }
        Some(v) if es => {
            s += &format!(
                "precision highp float;\nvarying vec4 {v};\nvoid main() {{ gl_FragColor = {v}; }}\n"
            )
        }
        Some(v) if version >= 130 => {
            s += &format!(
                "in vec4 {v};\nout vec4 glcheck_out;\nvoid main() {{ glcheck_out = {v}; }}\n"
            )
        }
        Some(v) => s += &format!("varying vec4 {v};\nvoid main() {{ gl_FragData[0] = {v}; }}\n"),
    }
    s
}

/// One linked program and what it reads out.
struct Program {
    id: GLuint,
    /// Active uniforms: name (a trailing `[0]` removed) to type.
    uniforms: BTreeMap<String, GLenum>,
    /// The mapped varying it writes to attachment 0, or `None` for the built-in pair.
    varying: Option<String>,
    pixel: GLint,
    attributes: Vec<(String, GLint)>,
}

/// A user's shader, compiled and linked, ready to shade scenes.
pub struct ShaderRunner {
    interface: Interface,
    source: String,
    programs: Vec<Program>,
}

/// A uniform's value, before it meets the uniform's declared type.
#[derive(Clone, Copy, Debug)]
enum Val {
    Bool(bool),
    Int(i32),
    Float(f32),
    V3(Vec3),
    V4(Vec4),
    /// A color or vector whose alpha may be dropped for a `vec3` uniform.
    Color(Vec4),
    Identity,
}

impl ShaderRunner {
    /// Compiles `source` (the file name `name` for messages) for `interface` in the current
    /// context. A compile or link error returns the driver's log.
    pub fn new(gl: &Gl, name: &str, source: &str, interface: Interface) -> Result<Self, String> {
        let (version, es, version_line) = version_of(source);
        if mentions(source, "glcheck_pixel") {
            return Err(format!(
                "{name}: `glcheck_pixel` is reserved for glcheck's own attribute"
            ));
        }
        if !mentions(source, "main") {
            return Err(format!("{name}: no `main` function"));
        }
        if es && interface == Interface::Builtin {
            return Err(format!(
                "{name}: a GLSL ES shader has no built-in lighting state: give a mapping file (--mapping)"
            ));
        }
        let vertex = wrap_vertex(source, version, es);
        let varyings: Vec<Option<String>> = match &interface {
            Interface::Builtin => vec![None],
            Interface::Mapped(m) => VARYING_KEYS
                .iter()
                .filter_map(|k| m.varyings.get(*k).cloned().map(Some))
                .collect(),
        };
        let mut programs = Vec::new();
        for varying in varyings {
            let fragment = fragment_for(&version_line, version, es, varying.as_deref());
            let id = build_program(
                gl,
                &[(GL_VERTEX_SHADER, &vertex), (GL_FRAGMENT_SHADER, &fragment)],
            )
            .map_err(|e| format!("{name}: {e}"))?;
            let uniforms = active_uniforms(gl, id);
            let attr = |n: &str| {
                let c = CString::new(n).expect("identifiers have no NUL");
                // SAFETY: the context is current; `c` is NUL-terminated.
                unsafe { (gl.f.glGetAttribLocation)(id, c.as_ptr()) }
            };
            let pixel = attr("glcheck_pixel");
            let mut attributes = Vec::new();
            if let Interface::Mapped(m) = &interface {
                for key in ATTRIBUTE_KEYS {
                    if let Some(n) = m.attributes.get(key) {
                        let loc = attr(n);
                        if loc < 0 && !mentions(source, n) {
                            return Err(format!(
                                "attributes.{key}: `{n}` is not an attribute of {name}"
                            ));
                        }
                        attributes.push((key.to_string(), loc));
                    }
                }
            }
            programs.push(Program {
                id,
                uniforms,
                varying,
                pixel,
                attributes,
            });
        }
        let runner = Self {
            interface,
            source: source.to_string(),
            programs,
        };
        runner.check_builtin_uniforms(name)?;
        runner.check_mapping(name)?;
        Ok(runner)
    }

    /// A built-in-state shader's `glcheck_*` uniforms must be among [`BUILTIN_UNIFORMS`]:
    /// a misspelt one (`glcheck_two_sided`) would otherwise silently stay 0, and the shader
    /// be judged on a state it never saw.
    fn check_builtin_uniforms(&self, name: &str) -> Result<(), String> {
        if self.interface != Interface::Builtin {
            return Ok(());
        }
        let known: Vec<&str> = BUILTIN_UNIFORMS
            .iter()
            .filter(|(_, ty, _)| *ty != "attribute")
            .map(|(n, _, _)| n.split('[').next().unwrap_or(n))
            .collect();
        for p in &self.programs {
            for u in p.uniforms.keys() {
                let base = u.split(['[', '.']).next().unwrap_or(u);
                if base.starts_with("glcheck_") && !known.contains(&base) {
                    return Err(format!(
                        "{name}: `{base}` is not one of glcheck's uniforms ({})",
                        known.join(", ")
                    ));
                }
            }
        }
        Ok(())
    }

    /// Every mapped uniform name must be an active uniform, or at least appear in the source
    /// (the compiler drops uniforms a shader does not use): a misspelt name is an error.
    fn check_mapping(&self, name: &str) -> Result<(), String> {
        let Interface::Mapped(m) = &self.interface else {
            return Ok(());
        };
        for (key, template) in &m.uniforms {
            let n = template.replace("{i}", "0");
            let base = n.split(['[', '.']).next().unwrap_or("");
            let active = self
                .programs
                .iter()
                .any(|p| lookup(&p.uniforms, &n).is_some());
            if !active && !mentions(&self.source, base) {
                return Err(format!(
                    "uniforms.{key}: `{template}` is not a uniform of {name}"
                ));
            }
        }
        for (key, v) in &m.varyings {
            if !mentions(&self.source, v) {
                return Err(format!("varyings.{key}: `{v}` is not a varying of {name}"));
            }
        }
        Ok(())
    }

    /// Shades every vertex of `scene`: the streams in the output format (the front and,
    /// with two-sided lighting, back primary, secondary and color sum).
    pub fn shade(&self, gl: &Gl, scene: &Scene) -> Result<ShadeOutput, String> {
        let state = &scene.state;
        let n = scene.vertices.len();
        let target = Target::new(gl, n)?;
        // The built-in state, without GL_COLOR_MATERIAL: enabling it would copy the current
        // color into gl_FrontMaterial; color material is the shader's job.
        let mut fixed = state.clone();
        fixed.color_material = None;
        crate::draw::set_state(gl, &fixed);
        // SAFETY: the context is current.
        unsafe {
            (gl.f.glClampColor)(GL_CLAMP_VERTEX_COLOR, GL_FALSE as GLenum);
            (gl.f.glClampColor)(GL_CLAMP_FRAGMENT_COLOR, GL_FALSE as GLenum);
            (gl.f.glEnable)(GL_VERTEX_PROGRAM_TWO_SIDE);
            (gl.f.glMatrixMode)(GL_PROJECTION);
            (gl.f.glLoadIdentity)();
            (gl.f.glMatrixMode)(GL_MODELVIEW);
            (gl.f.glLoadIdentity)();
        }
        gl.check("setting the built-in state")?;
        let two_side = state.light_model.two_side;
        let mut front = Streams::default();
        let mut back = Streams::default();
        for p in &self.programs {
            self.set_uniforms(gl, p, state)?;
            match p.varying.as_deref() {
                None => {
                    let [pri, sec] = draw(gl, p, scene, &target, false)?;
                    front = Streams {
                        primary: Some(pri),
                        secondary: Some(sec),
                    };
                    if two_side {
                        let [pri, sec] = draw(gl, p, scene, &target, true)?;
                        back = Streams {
                            primary: Some(pri),
                            secondary: Some(sec),
                        };
                    }
                }
                Some(v) => {
                    let [c, _] = draw(gl, p, scene, &target, false)?;
                    let Interface::Mapped(m) = &self.interface else {
                        unreachable!()
                    };
                    let key = m
                        .varyings
                        .iter()
                        .find(|(_, name)| *name == v)
                        .map(|(k, _)| k.as_str());
                    match key {
                        Some("front_primary") => front.primary = Some(c),
                        Some("front_secondary") => front.secondary = Some(c),
                        Some("back_primary") if two_side => back.primary = Some(c),
                        Some("back_secondary") if two_side => back.secondary = Some(c),
                        _ => {}
                    }
                }
            }
        }
        target.delete(gl);
        // SAFETY: the context is current.
        unsafe {
            (gl.f.glUseProgram)(0);
            (gl.f.glDisable)(GL_VERTEX_PROGRAM_TWO_SIDE);
        }
        gl.check("shading")?;
        let clamp = state.clamp_vertex_color;
        let (colors, primary, secondary) = front.finish(n, clamp);
        let mut out = ShadeOutput {
            colors,
            primary,
            secondary,
            ..ShadeOutput::default()
        };
        if two_side {
            if back.primary.is_none() {
                return Err(
                    "the scene is two-sided, but the mapping has no varyings.back_primary".into(),
                );
            }
            let (c, p, s) = back.finish(n, clamp);
            out.back_colors = Some(c);
            out.back_primary = p;
            out.back_secondary = s;
        }
        Ok(out)
    }

    fn set_uniforms(&self, gl: &Gl, p: &Program, state: &LightingState) -> Result<(), String> {
        // SAFETY: the context is current; the program was linked in it.
        unsafe { (gl.f.glUseProgram)(p.id) };
        let values = state_values(state);
        match &self.interface {
            Interface::Builtin => {
                for (key, name) in BUILTIN_KEYS {
                    for (i, v) in values_of(&values, key) {
                        let n = name.replace("{i}", &i.to_string());
                        set_uniform(gl, p, &n, v).map_err(|e| format!("{n}: {e}"))?;
                    }
                }
            }
            Interface::Mapped(m) => {
                for (key, template) in &m.uniforms {
                    for (i, v) in values_of(&values, key) {
                        let n = template.replace("{i}", &i.to_string());
                        match set_uniform(gl, p, &n, v) {
                            Err(e) => return Err(format!("uniforms.{key} (`{n}`): {e}")),
                            Ok(false)
                                if i < state.lights.len()
                                    && template.contains("{i}")
                                    && lookup(&p.uniforms, &template.replace("{i}", "0"))
                                        .is_some() =>
                            {
                                return Err(format!(
                                    "uniforms.{key}: the scene has {} lights but the shader has no `{n}`",
                                    state.lights.len()
                                ));
                            }
                            Ok(_) => {}
                        }
                    }
                }
            }
        }
        gl.check("setting the uniforms")
    }
}

/// The built-in way's uniforms, as mapping keys.
const BUILTIN_KEYS: [(&str, &str); 10] = [
    ("light_enabled", "glcheck_light_enabled[{i}]"),
    ("light_count", "glcheck_light_count"),
    ("local_viewer", "glcheck_local_viewer"),
    ("two_side", "glcheck_two_side"),
    ("separate_specular", "glcheck_separate_specular"),
    ("color_material", "glcheck_color_material"),
    ("color_material_face", "glcheck_color_material_face"),
    ("color_material_mode", "glcheck_color_material_mode"),
    ("normalize", "glcheck_normalize"),
    ("clamp", "glcheck_clamp"),
];

#[derive(Default)]
struct Streams {
    primary: Option<Vec<[f32; 4]>>,
    secondary: Option<Vec<[f32; 4]>>,
}

impl Streams {
    /// The color sum (as GL's fragment stage forms it: primary + secondary RGB, primary
    /// alpha, clamped when the scene clamps), and the primary and secondary streams. Without
    /// a secondary output the primary is the color sum itself.
    #[allow(clippy::type_complexity)]
    fn finish(
        self,
        n: usize,
        clamp: bool,
    ) -> (Vec<[f32; 4]>, Option<Vec<[f32; 4]>>, Option<Vec<[f32; 4]>>) {
        let primary = self.primary.unwrap_or_else(|| vec![[0.0; 4]; n]);
        match self.secondary {
            None => (primary, None, None),
            Some(sec) => {
                let sum = primary
                    .iter()
                    .zip(&sec)
                    .map(|(p, s)| {
                        let c = Vec4::new(p[0] + s[0], p[1] + s[1], p[2] + s[2], p[3]);
                        if clamp {
                            c.clamp(Vec4::ZERO, Vec4::ONE).to_array()
                        } else {
                            c.to_array()
                        }
                    })
                    .collect();
                (sum, Some(primary), Some(sec))
            }
        }
    }
}

/// Every state key's values: one for global keys, (light index, value) for per-light keys
/// (all 8 lights; those past the scene's get OpenGL's defaults, disabled).
fn state_values(state: &LightingState) -> BTreeMap<&'static str, Vec<(usize, Val)>> {
    let mut m: BTreeMap<&'static str, Vec<(usize, Val)>> = BTreeMap::new();
    let mut put = |k: &'static str, i: usize, v: Val| m.entry(k).or_default().push((i, v));
    for i in 0..8 {
        let default = Light {
            diffuse: Vec4::new(0.0, 0.0, 0.0, 1.0),
            specular: Vec4::new(0.0, 0.0, 0.0, 1.0),
            ..Light::light0()
        };
        let l =
            state
                .lights
                .get(i)
                .copied()
                .unwrap_or(if i == 0 { Light::light0() } else { default });
        put("light_enabled", i, Val::Bool(i < state.lights.len()));
        put("light_ambient", i, Val::Color(l.ambient));
        put("light_diffuse", i, Val::Color(l.diffuse));
        put("light_specular", i, Val::Color(l.specular));
        put("light_position", i, Val::V4(l.position));
        put("light_spot_direction", i, Val::V3(l.spot_direction));
        put("light_spot_exponent", i, Val::Float(l.spot_exponent));
        put("light_spot_cutoff", i, Val::Float(l.spot_cutoff));
        let cos = if l.spot_cutoff == 180.0 {
            -1.0
        } else {
            reference::cos_cutoff(l.spot_cutoff)
        };
        put("light_spot_cos_cutoff", i, Val::Float(cos));
        put(
            "light_constant_attenuation",
            i,
            Val::Float(l.constant_attenuation),
        );
        put(
            "light_linear_attenuation",
            i,
            Val::Float(l.linear_attenuation),
        );
        put(
            "light_quadratic_attenuation",
            i,
            Val::Float(l.quadratic_attenuation),
        );
        put(
            "light_attenuation",
            i,
            Val::V3(Vec3::new(
                l.constant_attenuation,
                l.linear_attenuation,
                l.quadratic_attenuation,
            )),
        );
    }
    let lm = &state.light_model;
    put("light_count", 0, Val::Int(state.lights.len() as i32));
    put("scene_ambient", 0, Val::Color(lm.ambient));
    put("local_viewer", 0, Val::Bool(lm.local_viewer));
    put("two_side", 0, Val::Bool(lm.two_side));
    put("separate_specular", 0, Val::Bool(lm.separate_specular()));
    let cm = state.color_material;
    put("color_material", 0, Val::Bool(cm.is_some()));
    let cm = cm.unwrap_or_default();
    let face = match cm.face {
        Face::Front => GL_FRONT,
        Face::Back => GL_BACK,
        Face::FrontAndBack => GL_FRONT_AND_BACK,
    };
    let mode = match cm.mode {
        ColorMaterialMode::Emission => GL_EMISSION,
        ColorMaterialMode::Ambient => GL_AMBIENT,
        ColorMaterialMode::Diffuse => GL_DIFFUSE,
        ColorMaterialMode::Specular => GL_SPECULAR,
        ColorMaterialMode::AmbientAndDiffuse => GL_AMBIENT_AND_DIFFUSE,
    };
    put("color_material_face", 0, Val::Int(face as i32));
    put("color_material_mode", 0, Val::Int(mode as i32));
    put("normalize", 0, Val::Bool(state.normalize));
    put("clamp", 0, Val::Bool(state.clamp_vertex_color));
    let mut material = |prefix: [&'static str; 5], mat: &Material| {
        put(prefix[0], 0, Val::Color(mat.ambient));
        put(prefix[1], 0, Val::Color(mat.diffuse));
        put(prefix[2], 0, Val::Color(mat.specular));
        put(prefix[3], 0, Val::Color(mat.emission));
        put(prefix[4], 0, Val::Float(mat.shininess));
    };
    material(
        [
            "front_ambient",
            "front_diffuse",
            "front_specular",
            "front_emission",
            "front_shininess",
        ],
        &state.material,
    );
    material(
        [
            "back_ambient",
            "back_diffuse",
            "back_specular",
            "back_emission",
            "back_shininess",
        ],
        state.back(),
    );
    for k in [
        "modelview",
        "projection",
        "modelview_projection",
        "normal_matrix",
    ] {
        put(k, 0, Val::Identity);
    }
    m
}

fn values_of(values: &BTreeMap<&'static str, Vec<(usize, Val)>>, key: &str) -> Vec<(usize, Val)> {
    values.get(key).cloned().unwrap_or_default()
}

fn active_uniforms(gl: &Gl, program: GLuint) -> BTreeMap<String, GLenum> {
    let f = &gl.f;
    let mut count = 0;
    let mut m = BTreeMap::new();
    // SAFETY: the context is current; out-pointers are locals; the name buffer holds 256
    // bytes, as the call is told.
    unsafe {
        (f.glGetProgramiv)(program, GL_ACTIVE_UNIFORMS, &mut count);
        for i in 0..count.max(0) as GLuint {
            let mut buf = [0u8; 256];
            let (mut len, mut size, mut ty) = (0, 0, 0);
            (f.glGetActiveUniform)(
                program,
                i,
                256,
                &mut len,
                &mut size,
                &mut ty,
                buf.as_mut_ptr().cast(),
            );
            let name = String::from_utf8_lossy(&buf[..len.max(0) as usize]).into_owned();
            m.insert(name.strip_suffix("[0]").unwrap_or(&name).to_string(), ty);
        }
    }
    m
}

/// The type of uniform `name` (an element `a[3]` of an active array `a`, or a field of one).
fn lookup(uniforms: &BTreeMap<String, GLenum>, name: &str) -> Option<GLenum> {
    if let Some(t) = uniforms.get(name) {
        return Some(*t);
    }
    let trimmed = name
        .strip_suffix(']')
        .and_then(|s| s.rsplit_once('['))
        .map(|(b, _)| b)?;
    uniforms.get(trimmed).copied()
}

/// Sets uniform `name` to `v` as its declared type takes it; `Ok(false)` if the program
/// has no such active uniform. A value the type cannot hold is an error.
fn set_uniform(gl: &Gl, p: &Program, name: &str, v: Val) -> Result<bool, String> {
    let Some(ty) = lookup(&p.uniforms, name) else {
        return Ok(false);
    };
    let c = CString::new(name).map_err(|_| "NUL in the name".to_string())?;
    let f = &gl.f;
    // SAFETY: the context is current and the program in use; matrices are 9 or 16 floats.
    unsafe {
        let loc = (f.glGetUniformLocation)(p.id, c.as_ptr());
        if loc < 0 {
            return Ok(false);
        }
        match (ty, v) {
            (GL_BOOL | GL_INT | GL_UNSIGNED_INT, Val::Bool(b)) => (f.glUniform1i)(loc, b as GLint),
            (GL_BOOL | GL_INT | GL_UNSIGNED_INT, Val::Int(i)) => (f.glUniform1i)(loc, i),
            (GL_FLOAT, Val::Bool(b)) => (f.glUniform1f)(loc, b as u8 as f32),
            (GL_FLOAT, Val::Int(i)) => (f.glUniform1f)(loc, i as f32),
            (GL_FLOAT, Val::Float(x)) => (f.glUniform1f)(loc, x),
            (GL_FLOAT_VEC3, Val::V3(a)) => (f.glUniform3f)(loc, a.x, a.y, a.z),
            (GL_FLOAT_VEC3, Val::Color(a)) => (f.glUniform3f)(loc, a.x, a.y, a.z),
            (GL_FLOAT_VEC4, Val::V4(a) | Val::Color(a)) => (f.glUniform4f)(loc, a.x, a.y, a.z, a.w),
            (GL_FLOAT_VEC4, Val::V3(a)) => (f.glUniform4f)(loc, a.x, a.y, a.z, 0.0),
            (GL_FLOAT_MAT3, Val::Identity) => (f.glUniformMatrix3fv)(
                loc,
                1,
                GL_FALSE,
                glam::Mat3::IDENTITY.to_cols_array().as_ptr(),
            ),
            (GL_FLOAT_MAT4, Val::Identity) => (f.glUniformMatrix4fv)(
                loc,
                1,
                GL_FALSE,
                glam::Mat4::IDENTITY.to_cols_array().as_ptr(),
            ),
            (ty, v) => return Err(format!("a uniform of GL type 0x{ty:04x} cannot hold {v:?}")),
        }
    }
    Ok(true)
}

/// Draws every vertex of `scene` with `p` (points, or with `back` clockwise triangles
/// inside the vertex's pixel) and reads both attachments.
fn draw(
    gl: &Gl,
    p: &Program,
    scene: &Scene,
    target: &Target,
    back: bool,
) -> Result<[Vec<[f32; 4]>; 2], String> {
    let f = &gl.f;
    let (w, h) = (target.width, target.height);
    let (px, py) = (2.0 / w as f32, 2.0 / h as f32);
    let per = if back { 3 } else { 1 };
    let n = scene.vertices.len();
    let mut pos = Vec::with_capacity(n * per * 3);
    let mut nrm = Vec::with_capacity(n * per * 3);
    let mut col = Vec::with_capacity(n * per * 4);
    let mut pix = Vec::with_capacity(n * per * 4);
    for (i, v) in scene.vertices.iter().enumerate() {
        let cx = ((i % w) as f32 + 0.5) * px - 1.0;
        let cy = ((i / w) as f32 + 0.5) * py - 1.0;
        // Clockwise around the pixel's center, well inside the pixel: exactly one fragment,
        // and flat shading makes it the vertices' (equal) colors unchanged.
        let corners: &[(f32, f32)] = if back {
            &[(-0.3, -0.3), (0.0, 0.3), (0.3, -0.3)]
        } else {
            &[(0.0, 0.0)]
        };
        let c = v.color.unwrap_or(reference::DEFAULT_COLOR);
        for (dx, dy) in corners {
            pos.extend(v.position.to_array());
            nrm.extend(v.normal.to_array());
            col.extend(c.to_array());
            pix.extend([cx + dx * px, cy + dy * py, 0.0, 1.0]);
        }
    }
    let attachments = [GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT0 + 1];
    let builtin = p.varying.is_none();
    // SAFETY: the context is current; every array pointer is to a Vec that outlives the
    // draw, holding `n * per` elements of the size given; no buffer object is bound, so the
    // pointers are client memory.
    unsafe {
        (f.glBindBuffer)(GL_ARRAY_BUFFER, 0);
        (f.glBindFramebuffer)(GL_FRAMEBUFFER, target.fbo);
        (f.glDrawBuffers)(if builtin { 2 } else { 1 }, attachments.as_ptr());
        (f.glViewport)(0, 0, w as GLsizei, h as GLsizei);
        (f.glDisable)(GL_SCISSOR_TEST);
        (f.glClearColor)(
            crate::draw::SENTINEL,
            crate::draw::SENTINEL,
            crate::draw::SENTINEL,
            crate::draw::SENTINEL,
        );
        (f.glClear)(GL_COLOR_BUFFER_BIT);
        (f.glShadeModel)(GL_FLAT);
        (f.glFrontFace)(GL_CCW);
        (f.glEnableClientState)(GL_VERTEX_ARRAY);
        if builtin {
            (f.glVertexPointer)(3, GL_FLOAT, 0, pos.as_ptr().cast());
            (f.glEnableClientState)(GL_NORMAL_ARRAY);
            (f.glNormalPointer)(GL_FLOAT, 0, nrm.as_ptr().cast());
            (f.glEnableClientState)(GL_COLOR_ARRAY);
            (f.glColorPointer)(4, GL_FLOAT, 0, col.as_ptr().cast());
        } else {
            // Compatibility GL draws only with a position array: give it the pixels.
            (f.glVertexPointer)(4, GL_FLOAT, 0, pix.as_ptr().cast());
        }
        let mut enabled = Vec::new();
        if p.pixel >= 0 {
            (f.glEnableVertexAttribArray)(p.pixel as GLuint);
            (f.glVertexAttribPointer)(
                p.pixel as GLuint,
                4,
                GL_FLOAT,
                GL_FALSE,
                0,
                pix.as_ptr().cast(),
            );
            enabled.push(p.pixel as GLuint);
        }
        for (key, loc) in &p.attributes {
            if *loc < 0 {
                continue;
            }
            let (size, data) = match key.as_str() {
                "position" => (3, &pos),
                "normal" => (3, &nrm),
                _ => (4, &col),
            };
            (f.glEnableVertexAttribArray)(*loc as GLuint);
            (f.glVertexAttribPointer)(
                *loc as GLuint,
                size,
                GL_FLOAT,
                GL_FALSE,
                0,
                data.as_ptr().cast(),
            );
            enabled.push(*loc as GLuint);
        }
        (f.glDrawArrays)(
            if back { GL_TRIANGLES } else { GL_POINTS },
            0,
            (n * per) as GLsizei,
        );
        for loc in enabled {
            (f.glDisableVertexAttribArray)(loc);
        }
        (f.glDisableClientState)(GL_VERTEX_ARRAY);
        (f.glDisableClientState)(GL_NORMAL_ARRAY);
        (f.glDisableClientState)(GL_COLOR_ARRAY);
        (f.glShadeModel)(GL_SMOOTH);
    }
    gl.check("drawing with the shader")?;
    let what = if back { "back triangles" } else { "points" };
    let a = read_attachment(gl, target, 0, n, what)?;
    let b = if builtin {
        read_attachment(gl, target, 1, n, what)?
    } else {
        Vec::new()
    };
    Ok([a, b])
}

/// The class names of a shader's deviations: the output stream and the channels.
const SHADER_CLASSES: [[&str; 2]; 6] = [
    ["colors.rgb", "colors.alpha"],
    ["primary.rgb", "primary.alpha"],
    ["secondary.rgb", "secondary.alpha"],
    ["back_colors.rgb", "back_colors.alpha"],
    ["back_primary.rgb", "back_primary.alpha"],
    ["back_secondary.rgb", "back_secondary.alpha"],
];

/// A user's shader on the driver this process loaded, as the campaign judges it.
pub struct ShaderSubject {
    renderer: crate::draw::Renderer,
    runner: ShaderRunner,
}

impl ShaderSubject {
    /// Loads OSMesa and compiles the shader at `path` with `interface`.
    pub fn new(path: &str, interface: Interface) -> Result<Self, String> {
        let source = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
        let renderer = crate::draw::Renderer::new()?;
        let runner = ShaderRunner::new(&renderer.gl, path, &source, interface)?;
        Ok(Self { renderer, runner })
    }

    /// The scene's colors, in the output format.
    pub fn shade(&self, scene: &Scene) -> Result<ShadeOutput, String> {
        self.runner.shade(&self.renderer.gl, scene)
    }
}

impl crate::campaign::Subject for ShaderSubject {
    fn outputs(&mut self, scene: &Scene) -> Result<(crate::campaign::Outputs, usize), String> {
        Ok((crate::draw::streams(&self.shade(scene)?), 0))
    }

    fn classify(
        &self,
        _: &LightingState,
        _: &gl_lighting::scene::SceneVertex,
        c: &gl_lighting::verify::ColorCheck,
        _: &reference::Terms,
    ) -> &'static str {
        let i = gl_lighting::ColorOutput::ALL
            .iter()
            .position(|o| *o == c.output)
            .unwrap_or(0);
        SHADER_CLASSES[i][usize::from(c.channel == 3)]
    }

    fn describe(&self) -> String {
        self.renderer.describe()
    }
}

/// `glcheck shader VERTEX.glsl [--mapping MAP.json] ...`: the campaign on the shader (each
/// driver in a child process unless `--driver` names one), or one scene (`scene FILE`,
/// `random SEED`).
pub fn main(args: &crate::Args) -> Result<bool, String> {
    args.check_known(&[
        "mapping", "scenes", "seed", "vertices", "driver", "lights", "save", "o", "out",
    ])?;
    let Some(path) = args.positional.get(1) else {
        return Err(format!("shader: no vertex shader given; {}", crate::USAGE));
    };
    let interface = match args.get("mapping") {
        None => Interface::Builtin,
        Some(m) => {
            let text = std::fs::read_to_string(m).map_err(|e| format!("{m}: {e}"))?;
            Interface::Mapped(Mapping::from_json(&text).map_err(|e| format!("{m}: {e}"))?)
        }
    };
    let form = args.positional.get(2).map(String::as_str);
    if form.is_some() || args.get("driver").is_some() {
        crate::select_driver(args.get("driver"))?;
    }
    match (form, args.positional.get(3)) {
        (Some("scene"), Some(file)) if args.positional.len() == 4 => {
            let scene = crate::read_scene(file)?;
            one_scene(path, interface, &scene, args)
        }
        (Some("random"), Some(seed)) if args.positional.len() == 4 => {
            let seed: u64 = seed
                .parse()
                .map_err(|_| format!("random: `{seed}` is not a seed"))?;
            let lights = match args.get("lights") {
                Some(_) => Some(args.number("lights", 0)?),
                None => None,
            };
            let scene = crate::random_scene(seed, lights, args.number("vertices", 64)?)?;
            if let Some(p) = args.get("save") {
                std::fs::write(p, scene.to_json() + "\n").map_err(|e| format!("{p}: {e}"))?;
            }
            one_scene(path, interface, &scene, args)
        }
        (None, _) => {
            let first: u64 = args.number("seed", 1)?;
            let count: u64 = args.number("scenes", 1000)?;
            let vertices: usize = args.number("vertices", 64)?;
            if args.get("driver").is_some() {
                let mut subject = ShaderSubject::new(path, interface)?;
                println!("shader: {path}");
                return crate::campaign::run(&mut subject, first, count, vertices, false, &|_| {
                    false
                });
            }
            // Each driver in a child: Mesa picks it when the library loads.
            let exe = std::env::current_exe().map_err(|e| e.to_string())?;
            let mut ok = true;
            for d in crate::campaign::DRIVERS {
                println!("=== {d}");
                let mut child: Vec<String> =
                    vec!["shader".into(), path.clone(), "--driver".into(), d.into()];
                for k in ["mapping", "seed", "scenes", "vertices"] {
                    if let Some(v) = args.get(k) {
                        child.extend([format!("--{k}"), v.to_string()]);
                    }
                }
                let status = std::process::Command::new(&exe)
                    .args(&child)
                    .status()
                    .map_err(|e| format!("{}: {e}", exe.display()))?;
                match status.code() {
                    Some(0) => {}
                    Some(1) => ok = false,
                    _ => return Err(format!("{d}: the shader campaign failed ({status})")),
                }
            }
            Ok(ok)
        }
        _ => Err(format!(
            "shader: expected `scene FILE` or `random SEED` after the shader; {}",
            crate::USAGE
        )),
    }
}

fn one_scene(
    path: &str,
    interface: Interface,
    scene: &Scene,
    args: &crate::Args,
) -> Result<bool, String> {
    let subject = ShaderSubject::new(path, interface)?;
    eprintln!("glcheck: {}", subject.renderer.describe());
    let output = subject.shade(scene)?;
    if let Some(p) = args.get("o").or(args.get("out")) {
        std::fs::write(p, output.to_json()).map_err(|e| format!("{p}: {e}"))?;
    }
    let report = gl_lighting::verify::compare_shade_output(scene, &output);
    print!("{report}");
    Ok(report.passed())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mapping_errors_name_the_field() {
        let ok = r#"{"attributes": {"position": "a_pos", "normal": "a_n"},
                     "varyings": {"front_primary": "v_c"},
                     "uniforms": {"light_position": "u_light[{i}].position", "two_side": "u_two"}}"#;
        let m = Mapping::from_json(ok).unwrap();
        assert_eq!(m.uniforms["light_position"], "u_light[{i}].position");
        let cases = [
            (
                r#"{"attributes": {"position": "a", "normal": "b"}}"#,
                "varyings.front_primary: missing",
            ),
            (
                r#"{"attributes": {"normal": "b"}, "varyings": {"front_primary": "c"}}"#,
                "attributes.position: missing",
            ),
            (
                r#"{"uniforms": {"light_pos": "x{i}"}}"#,
                "uniforms.light_pos: unknown key",
            ),
            (
                r#"{"uniforms": {"light_position": "u_pos"}}"#,
                "needs `{i}`",
            ),
            (
                r#"{"uniforms": {"two_side": "u[{i}]"}}"#,
                "is not per light",
            ),
            (
                r#"{"uniforms": {"two_side": "2u"}}"#,
                "`2u` is not a GLSL name",
            ),
            (
                r#"{"uniforms": {"two_side": 3}}"#,
                "uniforms.two_side: `3` is not a string",
            ),
            (r#"{"colors": {}}"#, "unknown section `colors`"),
            (r#"[1]"#, "must be a JSON object"),
            (r#"{"#, "not JSON"),
        ];
        for (text, message) in cases {
            let e = Mapping::from_json(text).unwrap_err();
            assert!(e.contains(message), "{text}: {e}");
        }
    }

    #[test]
    fn main_is_renamed_as_a_whole_word_only() {
        let s = wrap_vertex(
            "#version 120\n// main\nvoid main() { float mainly = 1.0; }\n",
            120,
            false,
        );
        assert!(s.contains("// glcheck_user_main\nvoid glcheck_user_main() { float mainly"));
        assert!(s.contains("attribute vec4 glcheck_pixel;"));
        let es3 = wrap_vertex("#version 300 es\nvoid main(){}", 300, true);
        assert!(es3.contains("in vec4 glcheck_pixel;"));
        assert_eq!(version_of("// x\n#version 300 es\n").0, 300);
        assert!(version_of("#version 100\n").1);
        assert_eq!(version_of("void main(){}").0, 110);
    }

    #[test]
    fn the_documented_uniforms_are_the_ones_set() {
        let documented: Vec<String> = BUILTIN_UNIFORMS
            .iter()
            .map(|(n, _, _)| n.replace("[8]", "[{i}]"))
            .collect();
        for (_, name) in BUILTIN_KEYS {
            assert!(
                documented.iter().any(|d| d == name),
                "{name} is not documented"
            );
        }
        assert_eq!(
            documented.len(),
            BUILTIN_KEYS.len() + 1,
            "glcheck_pixel aside"
        );
    }

    #[test]
    fn uniform_names() {
        assert!(is_uniform_name("u_lights[3].position"));
        assert!(is_uniform_name("a.b.c"));
        assert!(!is_uniform_name("u[x]"));
        assert!(!is_uniform_name("gl_Foo"));
        assert!(!is_uniform_name("u[]"));
        let mut m = BTreeMap::new();
        m.insert("u_e".to_string(), GL_BOOL);
        assert_eq!(lookup(&m, "u_e[5]"), Some(GL_BOOL));
        assert_eq!(lookup(&m, "u_f[5]"), None);
    }
}
