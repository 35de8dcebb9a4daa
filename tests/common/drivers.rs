//! Every public driver by name, on one set of inputs: the list that the stack test
//! (`tests/stack.rs`) and the allocation test (`tests/no_alloc.rs`) both walk, so that a new
//! driver is added to both in one place.

use gl_lighting::scenarios::{SoaVertices, VertexGenerator};
use gl_lighting::transform::{Transform, TransformState, VertexOutputs};
use gl_lighting::{
    AosPoints, ColorOutput, Outputs, PointBatch, ShadeError, Shader, SoaColorsMut, Vertex,
};
use glam::{Mat4, Vec3, Vec3A, Vec4};

/// The driver that needs feature `rayon`.
pub const PAR: &str = "shade_par_with (on the calling thread)";

/// The drivers this build has, by the names [`run`] takes.
pub fn drivers() -> impl Iterator<Item = &'static str> {
    DRIVERS
        .into_iter()
        .filter(|&d| cfg!(feature = "rayon") || d != PAR)
}

/// Every driver, by the names [`run`] takes.
const DRIVERS: [&str; 14] = [
    "shade_batch",
    "terms_batch",
    "shade SoA -> SoA colors",
    "shade_soa",
    "shade_aos",
    "shade_aos (Vec3A)",
    "shade AoS with colors -> Vec4",
    "shade_vertices",
    "shade [Vertex] -> RGBA8",
    "shade [Vertex] -> Outputs (all six)",
    "shade_par_with (on the calling thread)",
    "shade_object_vertices",
    "shade_object_aos",
    "shade_front_end (every vertex output)",
];

/// The first `n` benchmark points in every input layout, and a modelview for the front end.
pub struct Inputs {
    pub vertices: Vec<Vertex>,
    pub soa: SoaVertices,
    pub position: Vec<Vec3>,
    pub normal: Vec<Vec3>,
    pub position_a: Vec<Vec3A>,
    pub normal_a: Vec<Vec3A>,
    pub color: Vec<Vec4>,
    pub transform: Transform,
}

impl Inputs {
    pub fn bench(n: usize) -> Self {
        let vertices: Vec<Vertex> = VertexGenerator::BENCH.vertices(n);
        let position: Vec<Vec3> = vertices.iter().map(|v| Vec3::from(v.position)).collect();
        let normal: Vec<Vec3> = vertices.iter().map(|v| Vec3::from(v.normal)).collect();
        Self {
            soa: SoaVertices::from_vertices(&vertices),
            position_a: position.iter().copied().map(Vec3A::from).collect(),
            normal_a: normal.iter().copied().map(Vec3A::from).collect(),
            position,
            normal,
            color: vec![Vec4::new(0.5, 0.25, 1.0, 0.75); n],
            transform: Transform::new(&TransformState {
                modelview: Mat4::from_translation(Vec3::new(0.0, 0.0, -1.0)),
                ..TransformState::default()
            })
            .expect("an invertible modelview"),
            vertices,
        }
    }

    /// The first 8 points as one batch (repeated when there are fewer; at least one).
    pub fn first_batch(&self) -> PointBatch {
        fn eight<T: Copy>(v: &[T]) -> [T; 8] {
            core::array::from_fn(|i| v[i % v.len()])
        }
        PointBatch::from_points(
            eight(&self.position),
            eight(&self.normal),
            eight(&self.color),
        )
    }
}

/// Where the drivers write, `n` of each.
pub struct Targets {
    pub channels: [Vec<f32>; 4],
    pub vec4s: Vec<Vec4>,
    pub rgba8: Vec<[u8; 4]>,
    pub clip: Vec<Vec4>,
    pub eye_position: Vec<Vec3>,
    pub eye_normal: Vec<Vec3>,
}

impl Targets {
    pub fn new(n: usize) -> Self {
        Self {
            channels: [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            vec4s: vec![Vec4::ZERO; n],
            rgba8: vec![[0; 4]; n],
            clip: vec![Vec4::ZERO; n],
            eye_position: vec![Vec3::ZERO; n],
            eye_normal: vec![Vec3::ZERO; n],
        }
    }
}

/// One `Vec4` stream per [`ColorOutput`], `n` each, for [`every_output`].
pub fn streams(n: usize) -> Vec<Vec<Vec4>> {
    vec![vec![Vec4::ZERO; n]; ColorOutput::ALL.len()]
}

/// An [`Outputs`] writing every [`ColorOutput`], each into its stream of `streams`.
pub fn every_output(streams: &mut [Vec<Vec4>]) -> Outputs<'_> {
    ColorOutput::ALL
        .iter()
        .zip(streams)
        .fold(Outputs::new(), |outputs, (o, s)| {
            outputs.with(*o, s.as_mut_slice())
        })
}

/// Runs driver `name` on `inputs` into `targets`; the `Outputs` driver writes into
/// `outputs`, which the caller builds (building one allocates, shading through it must not).
pub fn run(
    shader: &Shader,
    name: &str,
    inputs: &Inputs,
    targets: &mut Targets,
    outputs: &mut Outputs<'_>,
) -> Result<(), ShadeError> {
    let Targets {
        channels: [r, g, b, a],
        vec4s,
        rgba8,
        clip,
        eye_position,
        eye_normal,
    } = targets;
    let soa_out = &mut SoaColorsMut { r, g, b, a };
    let transform = &inputs.transform;
    let (position, normal) = (&inputs.position, &inputs.normal);
    match name {
        "shade_batch" => {
            std::hint::black_box(shader.shade_batch(&inputs.first_batch()));
            Ok(())
        }
        "terms_batch" => {
            std::hint::black_box(shader.terms_batch(&inputs.first_batch()));
            Ok(())
        }
        "shade SoA -> SoA colors" => shader.shade(&inputs.soa.points(), soa_out),
        "shade_soa" => {
            let p = inputs.soa.points();
            shader.shade_soa(p.position, p.normal, soa_out)
        }
        "shade_aos" => shader.shade_aos(position, normal, vec4s),
        "shade_aos (Vec3A)" => shader.shade_aos(&inputs.position_a, &inputs.normal_a, vec4s),
        "shade AoS with colors -> Vec4" => {
            let points = AosPoints {
                position,
                normal,
                color: Some(&inputs.color),
            };
            shader.shade(&points, &mut vec4s[..])
        }
        "shade_vertices" => shader.shade_vertices(&inputs.vertices, vec4s),
        "shade [Vertex] -> RGBA8" => shader.shade(&inputs.vertices[..], &mut rgba8[..]),
        "shade [Vertex] -> Outputs (all six)" => shader.shade(&inputs.vertices[..], outputs),
        #[cfg(feature = "rayon")]
        "shade_par_with (on the calling thread)" => {
            let n = inputs.vertices.len();
            shader.shade_par_with(&inputs.vertices[..], &mut vec4s[..], n)
        }
        "shade_object_vertices" => shader.shade_object_vertices(transform, &inputs.vertices, vec4s),
        "shade_object_aos" => shader.shade_object_aos(transform, position, normal, vec4s),
        "shade_front_end (every vertex output)" => {
            let mut vertex = VertexOutputs {
                clip: Some(clip),
                eye_position: Some(eye_position),
                eye_normal: Some(eye_normal),
            };
            shader.shade_front_end(transform, &inputs.vertices[..], &mut vec4s[..], &mut vertex)
        }
        _ => panic!("unknown driver {name:?}"),
    }
}
