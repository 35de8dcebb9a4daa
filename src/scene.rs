//! The JSON scene format (feature `serde`): a whole lighting state plus the points to shade,
//! and the output format for their colors.
//!
//! [`Scene::from_json`] parses, applies OpenGL's defaults and validates, reporting the first
//! problem in one line that names the field; [`ShadeOutput`] is the output format. The state
//! types implement `Serialize` / `Deserialize` in the same format; serialization writes every
//! key explicitly, and numbers in their shortest form that reads back as the same f32. The
//! specification follows; it is also `docs/scene-format.md` in the repository.
//!
#![doc = include_str!("../docs/scene-format.md")]

use crate::data::ColorOutput;
use crate::reference::Shaded;
use crate::state::{
    ColorControl, ColorMaterial, ColorMaterialMode, Face, Light, LightModel, LightingState,
    Material, StateError,
};
use core::fmt;
use glam::{Vec3, Vec4};
use serde::de::{self, MapAccess, Visitor, value::MapAccessDeserializer};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// A number of the format, read as an f32. serde's own `f32` rounds a number beyond
/// `f32::MAX` to infinity, which validation would then report as `inf` rather than as the
/// number in the file; this rejects it where it is read, with its path. JSON has no NaN or
/// infinity, so every number read from a JSON scene is finite.
#[derive(Clone, Copy, Default)]
struct F32(f32);

impl Serialize for F32 {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_f32(self.0)
    }
}

impl<'de> Deserialize<'de> for F32 {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct F32Visitor;
        impl Visitor<'_> for F32Visitor {
            type Value = F32;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("f32")
            }
            fn visit_f32<E: de::Error>(self, v: f32) -> Result<F32, E> {
                Ok(F32(v))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<F32, E> {
                let rounded = v as f32;
                if rounded.is_infinite() && v.is_finite() {
                    // `{:e}` is the shortest form that reads back as `v`: what the file
                    // says, also for a number written out in full.
                    Err(E::custom(format_args!("{v:e} is out of range for f32")))
                } else {
                    Ok(F32(rounded))
                }
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<F32, E> {
                Ok(F32(v as f32))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<F32, E> {
                Ok(F32(v as f32))
            }
        }
        deserializer.deserialize_f32(F32Visitor)
    }
}

fn to_f32s<const N: usize>(a: [F32; N]) -> [f32; N] {
    a.map(|x| x.0)
}

fn from_f32s<const N: usize>(a: [f32; N]) -> [F32; N] {
    a.map(F32)
}

#[derive(Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, expecting = "a light_model object")]
struct LightModelDoc {
    #[serde(skip_serializing_if = "Option::is_none")]
    ambient: Option<[F32; 4]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    local_viewer: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    two_side: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    separate_specular: Option<bool>,
}

#[derive(Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, expecting = "a material object")]
struct MaterialDoc {
    #[serde(skip_serializing_if = "Option::is_none")]
    ambient: Option<[F32; 4]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    diffuse: Option<[F32; 4]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    specular: Option<[F32; 4]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    emission: Option<[F32; 4]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    shininess: Option<F32>,
}

#[derive(Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, expecting = "a light object")]
struct LightDoc {
    #[serde(skip_serializing_if = "Option::is_none")]
    ambient: Option<[F32; 4]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    diffuse: Option<[F32; 4]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    specular: Option<[F32; 4]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    position: Option<[F32; 4]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    spot_direction: Option<[F32; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    spot_exponent: Option<F32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    spot_cutoff: Option<F32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    constant_attenuation: Option<F32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    linear_attenuation: Option<F32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    quadratic_attenuation: Option<F32>,
}

#[derive(Serialize, Deserialize, Clone, Copy)]
#[serde(rename_all = "snake_case")]
enum FaceDoc {
    Front,
    Back,
    FrontAndBack,
}

#[derive(Serialize, Deserialize, Clone, Copy)]
#[serde(rename_all = "snake_case")]
enum ModeDoc {
    Emission,
    Ambient,
    Diffuse,
    Specular,
    AmbientAndDiffuse,
}

#[derive(Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, expecting = "a color_material object")]
struct ColorMaterialDoc {
    #[serde(skip_serializing_if = "Option::is_none")]
    face: Option<FaceDoc>,
    #[serde(skip_serializing_if = "Option::is_none")]
    mode: Option<ModeDoc>,
}

#[derive(Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, expecting = "a scene object")]
struct StateDoc {
    #[serde(skip_serializing_if = "Option::is_none")]
    light_model: Option<LightModelDoc>,
    #[serde(skip_serializing_if = "Option::is_none")]
    material: Option<MaterialDoc>,
    #[serde(skip_serializing_if = "Option::is_none")]
    back_material: Option<MaterialDoc>,
    #[serde(skip_serializing_if = "Option::is_none")]
    color_material: Option<ColorMaterialDoc>,
    #[serde(skip_serializing_if = "Option::is_none")]
    normalize: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    clamp_vertex_color: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    lights: Option<Vec<LightDoc>>,
    /// The points of a scene file; a bare state ignores them.
    #[serde(skip_serializing_if = "Option::is_none")]
    vertices: Option<Vec<VertexDoc>>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a vertex object")]
struct VertexDoc {
    #[serde(default)]
    position: [F32; 3],
    #[serde(default = "default_normal")]
    normal: [F32; 3],
    #[serde(skip_serializing_if = "Option::is_none")]
    color: Option<[F32; 4]>,
}

fn default_normal() -> [F32; 3] {
    from_f32s([0.0, 0.0, 1.0])
}

fn v4(a: Option<[F32; 4]>, default: Vec4) -> Vec4 {
    a.map_or(default, |a| Vec4::from_array(to_f32s(a)))
}

fn num(a: Option<F32>, default: f32) -> f32 {
    a.map_or(default, |x| x.0)
}

impl LightModelDoc {
    fn to_state(&self) -> LightModel {
        let d = LightModel::default();
        LightModel {
            ambient: v4(self.ambient, d.ambient),
            local_viewer: self.local_viewer.unwrap_or(d.local_viewer),
            two_side: self.two_side.unwrap_or(d.two_side),
            color_control: match self.separate_specular {
                Some(true) => ColorControl::SeparateSpecularColor,
                Some(false) => ColorControl::SingleColor,
                None => d.color_control,
            },
        }
    }

    fn from_state(m: &LightModel) -> Self {
        Self {
            ambient: Some(from_f32s(m.ambient.to_array())),
            local_viewer: Some(m.local_viewer),
            two_side: Some(m.two_side),
            separate_specular: Some(m.separate_specular()),
        }
    }
}

impl MaterialDoc {
    fn to_state(&self, d: Material) -> Material {
        Material {
            ambient: v4(self.ambient, d.ambient),
            diffuse: v4(self.diffuse, d.diffuse),
            specular: v4(self.specular, d.specular),
            emission: v4(self.emission, d.emission),
            shininess: num(self.shininess, d.shininess),
        }
    }

    fn from_state(m: &Material) -> Self {
        Self {
            ambient: Some(from_f32s(m.ambient.to_array())),
            diffuse: Some(from_f32s(m.diffuse.to_array())),
            specular: Some(from_f32s(m.specular.to_array())),
            emission: Some(from_f32s(m.emission.to_array())),
            shininess: Some(F32(m.shininess)),
        }
    }
}

impl LightDoc {
    fn to_state(&self, d: Light) -> Light {
        Light {
            ambient: v4(self.ambient, d.ambient),
            diffuse: v4(self.diffuse, d.diffuse),
            specular: v4(self.specular, d.specular),
            position: v4(self.position, d.position),
            spot_direction: self
                .spot_direction
                .map_or(d.spot_direction, |a| Vec3::from_array(to_f32s(a))),
            spot_exponent: num(self.spot_exponent, d.spot_exponent),
            spot_cutoff: num(self.spot_cutoff, d.spot_cutoff),
            constant_attenuation: num(self.constant_attenuation, d.constant_attenuation),
            linear_attenuation: num(self.linear_attenuation, d.linear_attenuation),
            quadratic_attenuation: num(self.quadratic_attenuation, d.quadratic_attenuation),
        }
    }

    fn from_state(l: &Light) -> Self {
        Self {
            ambient: Some(from_f32s(l.ambient.to_array())),
            diffuse: Some(from_f32s(l.diffuse.to_array())),
            specular: Some(from_f32s(l.specular.to_array())),
            position: Some(from_f32s(l.position.to_array())),
            spot_direction: Some(from_f32s(l.spot_direction.to_array())),
            spot_exponent: Some(F32(l.spot_exponent)),
            spot_cutoff: Some(F32(l.spot_cutoff)),
            constant_attenuation: Some(F32(l.constant_attenuation)),
            linear_attenuation: Some(F32(l.linear_attenuation)),
            quadratic_attenuation: Some(F32(l.quadratic_attenuation)),
        }
    }
}

impl ColorMaterialDoc {
    fn to_state(&self) -> ColorMaterial {
        let d = ColorMaterial::default();
        ColorMaterial {
            face: self.face.map_or(d.face, |f| match f {
                FaceDoc::Front => Face::Front,
                FaceDoc::Back => Face::Back,
                FaceDoc::FrontAndBack => Face::FrontAndBack,
            }),
            mode: self.mode.map_or(d.mode, |m| match m {
                ModeDoc::Emission => ColorMaterialMode::Emission,
                ModeDoc::Ambient => ColorMaterialMode::Ambient,
                ModeDoc::Diffuse => ColorMaterialMode::Diffuse,
                ModeDoc::Specular => ColorMaterialMode::Specular,
                ModeDoc::AmbientAndDiffuse => ColorMaterialMode::AmbientAndDiffuse,
            }),
        }
    }

    fn from_state(c: &ColorMaterial) -> Self {
        Self {
            face: Some(match c.face {
                Face::Front => FaceDoc::Front,
                Face::Back => FaceDoc::Back,
                Face::FrontAndBack => FaceDoc::FrontAndBack,
            }),
            mode: Some(match c.mode {
                ColorMaterialMode::Emission => ModeDoc::Emission,
                ColorMaterialMode::Ambient => ModeDoc::Ambient,
                ColorMaterialMode::Diffuse => ModeDoc::Diffuse,
                ColorMaterialMode::Specular => ModeDoc::Specular,
                ColorMaterialMode::AmbientAndDiffuse => ModeDoc::AmbientAndDiffuse,
            }),
        }
    }
}

impl StateDoc {
    /// Applies OpenGL's defaults; light 0 defaults to white, the others to black.
    fn to_state(&self) -> LightingState {
        let d = LightingState::default();
        LightingState {
            light_model: self
                .light_model
                .as_ref()
                .map_or(d.light_model, LightModelDoc::to_state),
            material: self
                .material
                .as_ref()
                .map_or(d.material, |m| m.to_state(Material::default())),
            back_material: self
                .back_material
                .as_ref()
                .map(|m| m.to_state(Material::default())),
            lights: self
                .lights
                .iter()
                .flatten()
                .enumerate()
                .map(|(i, l)| {
                    l.to_state(if i == 0 {
                        Light::light0()
                    } else {
                        Light::default()
                    })
                })
                .collect(),
            color_material: self.color_material.as_ref().map(ColorMaterialDoc::to_state),
            normalize: self.normalize.unwrap_or(d.normalize),
            clamp_vertex_color: self.clamp_vertex_color.unwrap_or(d.clamp_vertex_color),
        }
    }

    fn from_state(s: &LightingState) -> Self {
        Self {
            light_model: Some(LightModelDoc::from_state(&s.light_model)),
            material: Some(MaterialDoc::from_state(&s.material)),
            back_material: s.back_material.as_ref().map(MaterialDoc::from_state),
            color_material: s.color_material.as_ref().map(ColorMaterialDoc::from_state),
            normalize: Some(s.normalize),
            clamp_vertex_color: Some(s.clamp_vertex_color),
            lights: Some(s.lights.iter().map(LightDoc::from_state).collect()),
            vertices: None,
        }
    }
}

macro_rules! serde_via_doc {
    ($ty:ty, $doc:ty, |$d:ident| $to:expr, |$s:ident| $from:expr) => {
        impl Serialize for $ty {
            fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
                let $s = self;
                let doc: $doc = $from;
                doc.serialize(serializer)
            }
        }
        impl<'de> Deserialize<'de> for $ty {
            fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                let $d = <$doc>::deserialize(deserializer)?;
                Ok($to)
            }
        }
    };
}

serde_via_doc!(LightModel, LightModelDoc, |d| d.to_state(), |s| {
    LightModelDoc::from_state(s)
});
serde_via_doc!(
    Material,
    MaterialDoc,
    |d| d.to_state(Material::default()),
    |s| { MaterialDoc::from_state(s) }
);
serde_via_doc!(Light, LightDoc, |d| d.to_state(Light::default()), |s| {
    LightDoc::from_state(s)
});
serde_via_doc!(ColorMaterial, ColorMaterialDoc, |d| d.to_state(), |s| {
    ColorMaterialDoc::from_state(s)
});

impl Serialize for LightingState {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        StateDoc::from_state(self).serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for LightingState {
    /// Reads a state and validates it: an invalid one is an error naming the field.
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let state = StateDoc::deserialize(deserializer)?.to_state();
        state.validate().map_err(serde::de::Error::custom)?;
        Ok(state)
    }
}

/// One point of a scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneVertex {
    /// Eye-space position (default the origin).
    pub position: Vec3,
    /// Eye-space normal (default OpenGL's initial normal, (0, 0, 1)).
    pub normal: Vec3,
    /// The current color; required while color material is enabled.
    pub color: Option<Vec4>,
}

/// A lighting state and the points to shade with it.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Scene {
    /// The state.
    pub state: LightingState,
    /// The points, in order.
    pub vertices: Vec<SceneVertex>,
}

/// Why a scene file was rejected.
#[derive(Debug)]
pub enum SceneError {
    /// Not JSON, or not the scene format (an unknown field, a wrong type or array length).
    Parse(String),
    /// A value OpenGL rejects.
    Invalid(StateError),
    /// A vertex lacks the color that color material needs.
    MissingColor {
        /// The vertex index.
        vertex: usize,
    },
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SceneError::Parse(m) => f.write_str(m),
            SceneError::Invalid(e) => e.fmt(f),
            SceneError::MissingColor { vertex } => write!(
                f,
                "vertices[{vertex}].color: missing, but color_material is enabled"
            ),
        }
    }
}

impl std::error::Error for SceneError {}

/// A document whose top level must be a JSON object. serde's derived structs also accept an
/// array of their fields in order, so `[{...}]` would read as a scene whose `light_model` is
/// `{...}`, and its errors would point inside that misreading.
struct TopLevel<T>(T);

impl<'de, T: Deserialize<'de>> Deserialize<'de> for TopLevel<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct ObjectVisitor<T>(core::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for ObjectVisitor<T> {
            type Value = T;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a JSON object at the top level")
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<T, A::Error> {
                T::deserialize(MapAccessDeserializer::new(map))
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, _: A) -> Result<T, A::Error> {
                Err(de::Error::custom(
                    "the top level is an array, but must be a JSON object",
                ))
            }
        }
        deserializer
            .deserialize_any(ObjectVisitor(core::marker::PhantomData))
            .map(TopLevel)
    }
}

/// Reads one JSON object, and nothing after it.
fn parse<'a, T: Deserialize<'a>>(json: &'a str) -> Result<T, SceneError> {
    let de = &mut serde_json::Deserializer::from_str(json);
    let TopLevel(value) = serde_path_to_error::deserialize(&mut *de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        SceneError::Parse(if path == "." || path.is_empty() {
            inner.to_string()
        } else {
            format!("{path}: {inner}")
        })
    })?;
    de.end().map_err(|e| {
        SceneError::Parse(format!(
            "unexpected data after the JSON object at line {} column {}",
            e.line(),
            e.column()
        ))
    })?;
    Ok(value)
}

impl Scene {
    /// Parses a scene, applies OpenGL's defaults and validates it.
    pub fn from_json(json: &str) -> Result<Self, SceneError> {
        let doc: StateDoc = parse(json)?;
        let state = doc.to_state();
        state.validate().map_err(SceneError::Invalid)?;
        let mut vertices = Vec::with_capacity(doc.vertices.as_ref().map_or(0, Vec::len));
        // The numbers are finite: `F32` rejects what overflows, JSON cannot write the rest.
        for (i, v) in doc.vertices.iter().flatten().enumerate() {
            let vertex = SceneVertex {
                position: Vec3::from_array(to_f32s(v.position)),
                normal: Vec3::from_array(to_f32s(v.normal)),
                color: v.color.map(|c| Vec4::from_array(to_f32s(c))),
            };
            if state.color_material.is_some() && vertex.color.is_none() {
                return Err(SceneError::MissingColor { vertex: i });
            }
            vertices.push(vertex);
        }
        Ok(Self { state, vertices })
    }

    /// Writes the scene with every key explicit.
    pub fn to_json(&self) -> String {
        let doc = StateDoc {
            vertices: Some(
                self.vertices
                    .iter()
                    .map(|v| VertexDoc {
                        position: from_f32s(v.position.to_array()),
                        normal: from_f32s(v.normal.to_array()),
                        color: v.color.map(|c| from_f32s(c.to_array())),
                    })
                    .collect(),
            ),
            ..StateDoc::from_state(&self.state)
        };
        serde_json::to_string_pretty(&doc).expect("a scene always serializes")
    }
}

/// The colors of a shaded scene, in the output format (see the [module docs](self)).
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShadeOutput {
    /// The front color sum of each vertex.
    pub colors: Vec<[f32; 4]>,
    /// Front primary colors, with separate specular.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub primary: Option<Vec<[f32; 4]>>,
    /// Front secondary colors, with separate specular.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub secondary: Option<Vec<[f32; 4]>>,
    /// Back color sums, with two-sided lighting.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub back_colors: Option<Vec<[f32; 4]>>,
    /// Back primary colors, with two-sided lighting and separate specular.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub back_primary: Option<Vec<[f32; 4]>>,
    /// Back secondary colors, with two-sided lighting and separate specular.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub back_secondary: Option<Vec<[f32; 4]>>,
}

impl ShadeOutput {
    /// Collects per-vertex results, with the streams `state` calls for.
    pub fn from_shaded(state: &LightingState, shaded: &[Shaded]) -> Self {
        let separate = state.light_model.separate_specular();
        let two_side = state.light_model.two_side;
        let front = |f: fn(&Shaded) -> Vec4| shaded.iter().map(|s| f(s).to_array()).collect();
        let back = |f: fn(&crate::reference::FaceColors) -> Vec4| -> Vec<[f32; 4]> {
            shaded
                .iter()
                .map(|s| s.back.as_ref().map_or(Vec4::ZERO, f).to_array())
                .collect()
        };
        Self {
            colors: front(|s| s.front.color),
            primary: separate.then(|| front(|s| s.front.primary)),
            secondary: separate.then(|| front(|s| s.front.secondary)),
            back_colors: two_side.then(|| back(|f| f.color)),
            back_primary: (two_side && separate).then(|| back(|f| f.primary)),
            back_secondary: (two_side && separate).then(|| back(|f| f.secondary)),
        }
    }

    /// Parses an output file (for comparing another implementation's colors).
    pub fn from_json(json: &str) -> Result<Self, SceneError> {
        parse(json)
    }

    /// Every stream with its output, in the order of [`ColorOutput::ALL`] (each output's
    /// [`name`](ColorOutput::name) is its key); `None` where the file has no such stream.
    #[must_use]
    pub fn streams(&self) -> [(ColorOutput, Option<&Vec<[f32; 4]>>); 6] {
        [
            (ColorOutput::Color, Some(&self.colors)),
            (ColorOutput::Primary, self.primary.as_ref()),
            (ColorOutput::Secondary, self.secondary.as_ref()),
            (ColorOutput::BackColor, self.back_colors.as_ref()),
            (ColorOutput::BackPrimary, self.back_primary.as_ref()),
            (ColorOutput::BackSecondary, self.back_secondary.as_ref()),
        ]
    }

    /// Writes the output as JSON, one color per line.
    pub fn to_json(&self) -> String {
        let mut out = String::from("{\n");
        let mut first = true;
        for (output, stream) in self.streams() {
            let name = output.name();
            let Some(stream) = stream else { continue };
            if !first {
                out.push_str(",\n");
            }
            first = false;
            out.push_str(&format!("  \"{name}\": ["));
            for (i, c) in stream.iter().enumerate() {
                out.push_str(if i == 0 { "\n    " } else { ",\n    " });
                out.push_str(&serde_json::to_string(c).expect("finite numbers serialize"));
            }
            out.push_str(if stream.is_empty() { "]" } else { "\n  ]" });
        }
        out.push_str("\n}\n");
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference;

    fn output(two_side: bool, separate: bool) -> ShadeOutput {
        let mut state = LightingState::with_lights([Light::light0()]);
        state.light_model.two_side = two_side;
        if separate {
            state.light_model.color_control = ColorControl::SeparateSpecularColor;
        }
        state.material.specular = Vec4::splat(0.5);
        let shaded: Vec<Shaded> = [Vec3::Z, Vec3::new(0.6, 0.0, 0.8)]
            .map(|n| reference::shade(&state, Vec3::new(0.0, 0.0, -3.0), n))
            .to_vec();
        ShadeOutput::from_shaded(&state, &shaded)
    }

    fn rejected(json: &str) -> String {
        Scene::from_json(json).unwrap_err().to_string()
    }

    #[test]
    fn a_number_beyond_f32_is_reported_as_written_where_it_is() {
        assert_eq!(
            rejected(r#"{"material": {"shininess": 1e40}}"#),
            "material.shininess: 1e40 is out of range for f32 at line 1 column 31"
        );
        // Written out in full, it is reported in the shortest form that reads back.
        assert_eq!(
            rejected(
                r#"{"lights": [{}, {"spot_cutoff": -400000000000000000000000000000000000000}]}"#
            ),
            "lights[1].spot_cutoff: -4e38 is out of range for f32 at line 1 column 72"
        );
        assert_eq!(
            rejected(r#"{"vertices": [{"normal": [1e40, 0, 0]}]}"#),
            "vertices[0].normal[0]: 1e40 is out of range for f32 at line 1 column 30"
        );
        assert_eq!(
            rejected(r#"{"vertices": [{}, {"color": [0, 0, 0, -3.5e38]}]}"#),
            "vertices[1].color[3]: -3.5e38 is out of range for f32 at line 1 column 45"
        );
        // f32::MAX and what rounds to it are numbers like any other, checked by validation.
        assert_eq!(
            rejected(r#"{"material": {"shininess": 3.40282356e38}}"#),
            "material.shininess: 3.4028235e38 is not in [0, 128]"
        );
        let scene = Scene::from_json(r#"{"vertices": [{"position": [3.4028235e38, 0, 0]}]}"#);
        assert_eq!(scene.unwrap().vertices[0].position.x, f32::MAX);
    }

    #[test]
    fn anything_after_the_scene_is_an_error() {
        assert_eq!(
            rejected(r#"{"vertices": []} xyz"#),
            "unexpected data after the JSON object at line 1 column 18"
        );
        assert_eq!(
            rejected("{}\n{}"),
            "unexpected data after the JSON object at line 2 column 1"
        );
        assert!(Scene::from_json("  {\"vertices\": []}\n\n").is_ok());
    }

    #[test]
    fn the_top_level_must_be_an_object() {
        assert_eq!(
            rejected(r#"[{"ambient": [1, 1, 1, 1]}]"#),
            "the top level is an array, but must be a JSON object at line 1 column 1"
        );
        assert_eq!(
            rejected(r#""scene""#),
            "invalid type: string \"scene\", expected a JSON object at the top level at line 1 column 7"
        );
        assert_eq!(
            ShadeOutput::from_json("[[[1, 0, 0, 1]]]")
                .unwrap_err()
                .to_string(),
            "the top level is an array, but must be a JSON object at line 1 column 1"
        );
        // Objects below the top level keep their own names in errors.
        assert_eq!(
            rejected(r#"{"light_model": 5}"#),
            "light_model: invalid type: integer `5`, expected a light_model object at line 1 column 17"
        );
    }

    #[test]
    fn an_output_file_has_the_streams_of_its_state_in_order_and_reads_back() {
        let all = output(true, true);
        let json = all.to_json();
        let names = [
            "\"colors\"",
            "\"primary\"",
            "\"secondary\"",
            "\"back_colors\"",
            "\"back_primary\"",
            "\"back_secondary\"",
        ];
        let at: Vec<usize> = names
            .iter()
            .map(|n| {
                json.find(n)
                    .unwrap_or_else(|| panic!("{n} missing:\n{json}"))
            })
            .collect();
        assert!(at.windows(2).all(|w| w[0] < w[1]), "{json}");
        assert_eq!(ShadeOutput::from_json(&json).unwrap(), all);

        let front = output(false, false);
        let json = front.to_json();
        assert!(json.contains("\"colors\""));
        assert!(names[1..].iter().all(|n| !json.contains(n)), "{json}");
        assert_eq!(ShadeOutput::from_json(&json).unwrap(), front);
        assert_eq!(
            front.streams().map(|(_, s)| s.is_some()),
            [true, false, false, false, false, false]
        );
    }
}
