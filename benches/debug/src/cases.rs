//! The probe's cases: every public driver of gl-lighting, each bound to the benchmark
//! points and to an output buffer of its own, with a check of what it wrote.
//!
//! The generic drivers (`Shader::shade`, `shade_object`, `shade_front_end`, `shade_par`)
//! are called here with concrete sources and targets, so they are instantiated in this
//! crate, at this crate's opt-level, exactly as in a user's program.

use gl_lighting::glam::{Mat4, Quat, Vec3, Vec3A, Vec4};
use gl_lighting::scenarios::{ScenarioFile, SoaVertices};
use gl_lighting::transform::{Transform, TransformState, VertexOutputs};
use gl_lighting::{
    AosPoints, AsSource, BatchColors, ColorOutput, Outputs, PointBatch, ShadeError, Shader,
    SoaColorsMut, SoaPoints, Vertex, reference, rgba8, transform,
};

/// The stack size of the threads the probe starts, and of its rayon pool: Rust's and
/// rayon's default for spawned threads.
pub const STACK: usize = 2 << 20;

/// The scenario every case shades.
pub const SCENARIO: &str = "spot8";

/// The number of points: the first ones of the benchmark vertex generator.
pub const POINTS: usize = 65_536;

/// How far the optimized colors may be from the scalar reference in the sanity check of
/// the references (any component, absolute). The check is against gross errors only: the
/// drivers are compared with the references bit for bit.
const SANITY_TOLERANCE: f32 = 1e-3;

/// The number of points the sanity check compares with the scalar reference.
const SANITY_POINTS: usize = 256;

/// The benchmark input in every layout the drivers take, and what the cases share.
pub struct Data {
    /// The spot8 scenario's shader.
    pub shader: Shader,
    /// The transform of the front-end cases: a rotation about the view axis and a shift,
    /// which keeps the points in front of the eye.
    pub transform: Transform,
    /// The state `transform` was prepared from.
    pub transform_state: TransformState,
    /// Interleaved points.
    pub vertices: Vec<Vertex>,
    /// The same points, structure of arrays.
    pub soa: SoaVertices,
    /// Per-point colors, structure of arrays (spot8 has no color material, so they must not
    /// change the result: the sources with colors are checked against the same reference).
    pub soa_colors: [Vec<f32>; 4],
    /// Positions as `Vec3`.
    pub position3: Vec<Vec3>,
    /// Normals as `Vec3`.
    pub normal3: Vec<Vec3>,
    /// Positions as `Vec3A`.
    pub position3a: Vec<Vec3A>,
    /// Normals as `Vec3A`.
    pub normal3a: Vec<Vec3A>,
    /// Per-point colors, the same as `soa_colors`.
    pub colors: Vec<Vec4>,
    /// The points as batches of 8 (eye space), for `shade_batch`.
    pub batches: Vec<PointBatch>,
    /// A rayon pool of 2 threads with [`STACK`]-byte stacks.
    pub pool: rayon::ThreadPool,
}

impl Data {
    /// The benchmark scenario and the first [`POINTS`] points of its generator.
    pub fn new() -> Result<Self, String> {
        let file = ScenarioFile::benchmark();
        let scenario = file
            .scenario(SCENARIO)
            .ok_or_else(|| format!("the benchmark file has no scenario {SCENARIO:?}"))?;
        let shader = scenario.shader().map_err(|e| e.to_string())?;
        let vertices = file.generator.vertices(POINTS);
        let soa = SoaVertices::from_vertices(&vertices);
        let colors: Vec<Vec4> = (0..POINTS)
            .map(|i| {
                let t = i as f32 / POINTS as f32;
                Vec4::new(t, 1.0 - t, 0.5, 1.0)
            })
            .collect();
        let soa_colors = [0, 1, 2, 3].map(|c| colors.iter().map(|v| v[c]).collect());
        let position3: Vec<Vec3> = vertices.iter().map(|v| v.position.into()).collect();
        let normal3: Vec<Vec3> = vertices.iter().map(|v| v.normal.into()).collect();
        let position3a = position3.iter().copied().map(Vec3A::from).collect();
        let normal3a = normal3.iter().copied().map(Vec3A::from).collect();
        let batches = position3
            .chunks_exact(8)
            .zip(normal3.chunks_exact(8))
            .zip(colors.chunks_exact(8))
            .map(|((p, n), c)| {
                let array = |s: &[_]| s.try_into().expect("a chunk of 8");
                PointBatch::from_points(array(p), array(n), c.try_into().expect("8 colors"))
            })
            .collect();
        let transform_state = TransformState {
            modelview: Mat4::from_rotation_translation(
                Quat::from_rotation_z(0.5),
                Vec3::new(0.25, -0.5, 0.0),
            ),
            ..TransformState::default()
        };
        let transform = Transform::new(&transform_state).map_err(|e| e.to_string())?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .stack_size(STACK)
            .build()
            .map_err(|e| e.to_string())?;
        Ok(Self {
            shader,
            transform,
            transform_state,
            vertices,
            soa,
            soa_colors,
            position3,
            normal3,
            position3a,
            normal3a,
            colors,
            batches,
            pool,
        })
    }

    /// The points as SoA, with or without the per-point colors.
    fn soa_points(&self, with_colors: bool) -> SoaPoints<'_> {
        let mut points = self.soa.points();
        if with_colors {
            points.color = Some(self.soa_colors.each_ref().map(Vec::as_slice));
        }
        points
    }
}

/// Whether a case lights the points as they are (eye space) or through the transform.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Space {
    /// The points are eye-space input.
    Eye,
    /// The points are object-space input, through [`Data::transform`].
    Object,
}

/// The colors a case must write, bit for bit.
pub struct Reference {
    /// The front color sum per point.
    pub front: Vec<Vec4>,
    /// The back color sum per point.
    pub back: Vec<Vec4>,
}

impl Reference {
    /// The reference colors of `space`, from non-generic library code: `shade_vertices`
    /// (or `shade_object_vertices`) for the front colors and, when `back` is set,
    /// `shade_batch` for the back ones (else `back` is empty). The front colors are first
    /// checked against the scalar reference path, so a driver that agrees with them is
    /// right, not merely consistent.
    pub fn new(data: &Data, space: Space, back: bool) -> Result<Self, String> {
        let shader = &data.shader;
        let mut front = vec![Vec4::ZERO; POINTS];
        let batches: Vec<PointBatch> = match space {
            Space::Eye => {
                shader
                    .shade_vertices(&data.vertices, &mut front)
                    .map_err(|e| e.to_string())?;
                if back {
                    data.batches.clone()
                } else {
                    Vec::new()
                }
            }
            Space::Object => {
                shader
                    .shade_object_vertices(&data.transform, &data.vertices, &mut front)
                    .map_err(|e| e.to_string())?;
                data.batches
                    .iter()
                    .take(if back { data.batches.len() } else { 0 })
                    .map(|b| data.transform.eye_coordinates(b))
                    .collect()
            }
        };
        let back = batches
            .iter()
            .flat_map(|b| {
                let c = shader.shade_batch(b);
                (0..8).map(move |i| c.back.color.lane(i))
            })
            .collect();
        let state = shader.state();
        for (i, v) in data.vertices.iter().take(SANITY_POINTS).enumerate() {
            let (position, normal) = (Vec3::from(v.position), Vec3::from(v.normal));
            let scalar = match space {
                Space::Eye => reference::shade(state, position, normal),
                Space::Object => transform::reference_shade(
                    state,
                    &data.transform_state,
                    position,
                    normal,
                    Vec4::ONE,
                ),
            };
            let (got, want) = (front[i], scalar.front.color);
            if (got - want).abs().max_element() > SANITY_TOLERANCE {
                return Err(format!(
                    "{space:?} reference: point {i} is {got} but the scalar reference path \
                     gives {want}"
                ));
            }
        }
        Ok(Self { front, back })
    }
}

/// An output buffer that knows what it should hold.
trait Buffer {
    /// Compares the buffer with the reference, bit for bit.
    fn verify(&self, reference: &Reference) -> Result<(), String>;
}

/// The first point where `got` and `want` differ, as an error.
fn compare<T: PartialEq + std::fmt::Debug>(
    what: &str,
    got: impl IntoIterator<Item = T>,
    want: impl IntoIterator<Item = T>,
) -> Result<(), String> {
    let mut got = got.into_iter();
    for (i, w) in want.into_iter().enumerate() {
        match got.next() {
            Some(g) if g == w => {}
            Some(g) => return Err(format!("{what}: point {i} is {g:?}, expected {w:?}")),
            None => return Err(format!("{what}: only {i} points written")),
        }
    }
    match got.next() {
        None => Ok(()),
        Some(_) => Err(format!("{what}: more points than the input")),
    }
}

/// The bits of a color, so that the comparison is exact (and -0.0 differs from 0.0).
fn bits(c: Vec4) -> [u32; 4] {
    c.to_array().map(f32::to_bits)
}

/// Colors as `Vec4`.
struct Vec4s(Vec<Vec4>);

impl Buffer for Vec4s {
    fn verify(&self, r: &Reference) -> Result<(), String> {
        compare(
            "colors",
            self.0.iter().copied().map(bits),
            r.front.iter().copied().map(bits),
        )
    }
}

/// Colors as RGBA8.
struct Rgba8s(Vec<[u8; 4]>);

impl Buffer for Rgba8s {
    fn verify(&self, r: &Reference) -> Result<(), String> {
        compare(
            "rgba8",
            self.0.iter().copied(),
            r.front.iter().copied().map(rgba8),
        )
    }
}

/// Colors as four channel arrays.
struct SoaColors([Vec<f32>; 4]);

impl SoaColors {
    /// The channels as a driver target.
    fn target(&mut self) -> SoaColorsMut<'_> {
        let [r, g, b, a] = &mut self.0;
        SoaColorsMut { r, g, b, a }
    }
}

impl Buffer for SoaColors {
    fn verify(&self, r: &Reference) -> Result<(), String> {
        let [cr, cg, cb, ca] = &self.0;
        let got = (0..cr.len().max(cg.len()).max(cb.len()).max(ca.len())).map(|i| {
            let at = |c: &Vec<f32>| c.get(i).copied().unwrap_or(f32::NAN);
            bits(Vec4::new(at(cr), at(cg), at(cb), at(ca)))
        });
        compare("soa colors", got, r.front.iter().copied().map(bits))
    }
}

/// Two targets of one [`Outputs`]: the front color sum as `Vec4`, the back color sum as
/// RGBA8.
struct TwoOutputs {
    color: Vec<Vec4>,
    back: Vec<[u8; 4]>,
}

impl TwoOutputs {
    /// Both targets as one output.
    fn outputs(&mut self) -> Outputs<'_> {
        Outputs::new()
            .with(ColorOutput::Color, &mut self.color[..])
            .with(ColorOutput::BackColor, &mut self.back[..])
    }
}

impl Buffer for TwoOutputs {
    fn verify(&self, r: &Reference) -> Result<(), String> {
        compare(
            "outputs[Color]",
            self.color.iter().copied().map(bits),
            r.front.iter().copied().map(bits),
        )?;
        compare(
            "outputs[BackColor] (rgba8)",
            self.back.iter().copied(),
            r.back.iter().copied().map(rgba8),
        )
    }
}

/// The colors and vertex outputs of `shade_front_end`; only the colors are checked.
struct FrontEnd {
    colors: Vec<Vec4>,
    clip: Vec<Vec4>,
    eye_position: Vec<Vec3>,
    eye_normal: Vec<Vec3>,
}

impl Buffer for FrontEnd {
    fn verify(&self, r: &Reference) -> Result<(), String> {
        compare(
            "colors",
            self.colors.iter().copied().map(bits),
            r.front.iter().copied().map(bits),
        )
    }
}

/// Whole batch results, as `shade_batch` returns them.
struct Batches(Vec<BatchColors>);

impl Buffer for Batches {
    fn verify(&self, r: &Reference) -> Result<(), String> {
        let front = self
            .0
            .iter()
            .flat_map(|c| (0..8).map(|i| bits(c.front.color.lane(i))));
        compare("batch colors", front, r.front.iter().copied().map(bits))
    }
}

/// One pass of a driver over all points, and the check of its output.
pub trait Runnable {
    /// Shades every point once.
    fn pass(&mut self) -> Result<(), ShadeError>;
    /// Compares what the last pass wrote with the reference.
    fn verify(&self, reference: &Reference) -> Result<(), String>;
}

/// A driver call bound to its output buffer.
struct Bound<T, F> {
    out: T,
    call: F,
}

impl<T: Buffer, F: FnMut(&mut T) -> Result<(), ShadeError>> Runnable for Bound<T, F> {
    fn pass(&mut self) -> Result<(), ShadeError> {
        (self.call)(&mut self.out)
    }

    fn verify(&self, reference: &Reference) -> Result<(), String> {
        self.out.verify(reference)
    }
}

/// One case: a driver, the space of its input, and the bound call.
pub struct Case<'a> {
    /// The case's name in the table, without spaces or tabs.
    pub name: String,
    /// Which reference it is checked against.
    pub space: Space,
    /// Whether its check needs the back colors.
    pub needs_back: bool,
    /// The bound call.
    pub run: Box<dyn Runnable + 'a>,
}

/// A case from a name, a space, an output buffer and the call that fills it.
fn case<'a, T: Buffer + 'a>(
    name: impl Into<String>,
    space: Space,
    out: T,
    call: impl FnMut(&mut T) -> Result<(), ShadeError> + 'a,
) -> Case<'a> {
    Case {
        name: name.into(),
        space,
        needs_back: false,
        run: Box::new(Bound { out, call }),
    }
}

/// Output buffers of `POINTS` elements.
fn vec4s() -> Vec4s {
    Vec4s(vec![Vec4::ZERO; POINTS])
}

fn rgba8s() -> Rgba8s {
    Rgba8s(vec![[0; 4]; POINTS])
}

fn soa_colors() -> SoaColors {
    SoaColors([0, 1, 2, 3].map(|_| vec![0.0; POINTS]))
}

fn two_outputs() -> TwoOutputs {
    TwoOutputs {
        color: vec![Vec4::ZERO; POINTS],
        back: vec![[0; 4]; POINTS],
    }
}

/// The built-in targets, by name.
const TARGETS: [&str; 4] = ["vec4", "rgba8", "soa", "outputs2"];

/// `Shader::shade` (or, through the transform, `Shader::shade_object`) from `points` into
/// the built-in target `target`.
fn generic<'a, P: AsSource + ?Sized>(
    data: &'a Data,
    space: Space,
    source: &str,
    points: &'a P,
    target: &str,
) -> Case<'a> {
    let shader = &data.shader;
    let t = &data.transform;
    let object = space == Space::Object;
    let driver = if object { "shade_object" } else { "shade" };
    let name = format!("{driver}({source}->{target})");
    match (target, object) {
        ("vec4", false) => case(name, space, vec4s(), move |o| {
            shader.shade(points, &mut o.0)
        }),
        ("vec4", true) => case(name, space, vec4s(), move |o| {
            shader.shade_object(t, points, &mut o.0)
        }),
        ("rgba8", false) => case(name, space, rgba8s(), move |o| {
            shader.shade(points, &mut o.0)
        }),
        ("rgba8", true) => case(name, space, rgba8s(), move |o| {
            shader.shade_object(t, points, &mut o.0)
        }),
        ("soa", false) => case(name, space, soa_colors(), move |o| {
            shader.shade(points, &mut o.target())
        }),
        ("soa", true) => case(name, space, soa_colors(), move |o| {
            shader.shade_object(t, points, &mut o.target())
        }),
        ("outputs2", false) => Case {
            needs_back: true,
            ..case(name, space, two_outputs(), move |o| {
                shader.shade(points, &mut o.outputs())
            })
        },
        ("outputs2", true) => Case {
            needs_back: true,
            ..case(name, space, two_outputs(), move |o| {
                shader.shade_object(t, points, &mut o.outputs())
            })
        },
        _ => unreachable!("unknown target {target}"),
    }
}

/// `Shader::shade` (or `shade_object`) from `points` into every built-in target.
fn generic_all<'a, P: AsSource + ?Sized>(
    cases: &mut Vec<Case<'a>>,
    data: &'a Data,
    space: Space,
    source: &str,
    points: &'a P,
) {
    for target in TARGETS {
        cases.push(generic(data, space, source, points, target));
    }
}

/// Runs `f` on a new thread with a [`STACK`]-byte stack and waits for it.
pub fn on_small_stack<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    std::thread::scope(|s| {
        std::thread::Builder::new()
            .stack_size(STACK)
            .spawn_scoped(s, f)
            .expect("spawn a thread")
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
    })
}

/// Every case, in table order. Sources and point structs borrow `data` and `holder`.
pub fn all<'a>(data: &'a Data, holder: &'a Sources<'a>) -> Vec<Case<'a>> {
    let shader = &data.shader;
    let t = &data.transform;
    let (eye, object) = (Space::Eye, Space::Object);
    let mut cases = vec![
        case("shade_vertices", eye, vec4s(), move |o| {
            shader.shade_vertices(&data.vertices, &mut o.0)
        }),
        case("shade_aos<Vec3>", eye, vec4s(), move |o| {
            shader.shade_aos(&data.position3, &data.normal3, &mut o.0)
        }),
        case("shade_aos<Vec3A>", eye, vec4s(), move |o| {
            shader.shade_aos(&data.position3a, &data.normal3a, &mut o.0)
        }),
        case("shade_soa", eye, soa_colors(), move |o| {
            let s = &data.soa;
            let position = s.position.each_ref().map(Vec::as_slice);
            let normal = s.normal.each_ref().map(Vec::as_slice);
            shader.shade_soa(position, normal, &mut o.target())
        }),
    ];
    generic_all(&mut cases, data, eye, "vertices", &data.vertices[..]);
    generic_all(&mut cases, data, eye, "aos<Vec3>", &holder.aos3);
    generic_all(
        &mut cases,
        data,
        eye,
        "aos<Vec3>+colors",
        &holder.aos3_colors,
    );
    generic_all(&mut cases, data, eye, "aos<Vec3A>", &holder.aos3a);
    generic_all(
        &mut cases,
        data,
        eye,
        "aos<Vec3A>+colors",
        &holder.aos3a_colors,
    );
    generic_all(&mut cases, data, eye, "soa", &holder.soa);
    generic_all(&mut cases, data, eye, "soa+colors", &holder.soa_colors);
    cases.extend([
        case("shade_object_vertices", object, vec4s(), move |o| {
            shader.shade_object_vertices(t, &data.vertices, &mut o.0)
        }),
        case("shade_object_aos<Vec3>", object, vec4s(), move |o| {
            shader.shade_object_aos(t, &data.position3, &data.normal3, &mut o.0)
        }),
        case("shade_object_aos<Vec3A>", object, vec4s(), move |o| {
            shader.shade_object_aos(t, &data.position3a, &data.normal3a, &mut o.0)
        }),
        case("shade_object_soa", object, soa_colors(), move |o| {
            let s = &data.soa;
            let position = s.position.each_ref().map(Vec::as_slice);
            let normal = s.normal.each_ref().map(Vec::as_slice);
            shader.shade_object_soa(t, position, normal, &mut o.target())
        }),
        generic(data, object, "vertices", &data.vertices[..], "rgba8"),
        generic(
            data,
            object,
            "aos<Vec3A>+colors",
            &holder.aos3a_colors,
            "vec4",
        ),
        generic(data, object, "soa", &holder.soa, "soa"),
        generic(data, object, "vertices", &data.vertices[..], "outputs2"),
        case(
            "shade_front_end(vertices->vec4)",
            object,
            vec4s(),
            move |o| {
                let mut none = VertexOutputs::default();
                shader.shade_front_end(t, &data.vertices[..], &mut o.0, &mut none)
            },
        ),
        case(
            "shade_front_end(vertices->vec4+clip+eye)",
            object,
            FrontEnd {
                colors: vec![Vec4::ZERO; POINTS],
                clip: vec![Vec4::ZERO; POINTS],
                eye_position: vec![Vec3::ZERO; POINTS],
                eye_normal: vec![Vec3::ZERO; POINTS],
            },
            move |o| {
                let mut vertex = VertexOutputs {
                    clip: Some(&mut o.clip),
                    eye_position: Some(&mut o.eye_position),
                    eye_normal: Some(&mut o.eye_normal),
                };
                shader.shade_front_end(t, &data.vertices[..], &mut o.colors, &mut vertex)
            },
        ),
        case(
            "shade_batch",
            eye,
            Batches(vec![BatchColors::default(); POINTS / 8]),
            move |o| {
                for (batch, colors) in data.batches.iter().zip(&mut o.0) {
                    *colors = shader.shade_batch(batch);
                }
                Ok(())
            },
        ),
        case("shade_par(vertices->vec4)@main", eye, vec4s(), move |o| {
            shader.shade_par(&data.vertices[..], &mut o.0[..])
        }),
        case("shade_par(soa->soa)@main", eye, soa_colors(), move |o| {
            shader.shade_par(&holder.soa, &mut o.target())
        }),
        case(
            "shade_par(aos<Vec3>->rgba8)@main",
            eye,
            rgba8s(),
            move |o| shader.shade_par(&holder.aos3, &mut o.0[..]),
        ),
        case("shade_par(vertices->vec4)@pool", eye, vec4s(), move |o| {
            data.pool
                .install(move || shader.shade_par(&data.vertices[..], &mut o.0[..]))
        }),
        case("shade_par(vertices->vec4)@thread", eye, vec4s(), move |o| {
            on_small_stack(move || shader.shade_par(&data.vertices[..], &mut o.0[..]))
        }),
    ]);
    cases
}

/// The point structs the generic cases borrow.
pub struct Sources<'a> {
    aos3: AosPoints<'a, Vec3>,
    aos3_colors: AosPoints<'a, Vec3>,
    aos3a: AosPoints<'a, Vec3A>,
    aos3a_colors: AosPoints<'a, Vec3A>,
    soa: SoaPoints<'a>,
    soa_colors: SoaPoints<'a>,
}

impl<'a> Sources<'a> {
    /// Every built-in source over `data`'s points.
    pub fn new(data: &'a Data) -> Self {
        let aos = |position, normal, color| AosPoints {
            position,
            normal,
            color,
        };
        Self {
            aos3: aos(&data.position3, &data.normal3, None),
            aos3_colors: aos(&data.position3, &data.normal3, Some(&data.colors)),
            aos3a: AosPoints {
                position: &data.position3a,
                normal: &data.normal3a,
                color: None,
            },
            aos3a_colors: AosPoints {
                position: &data.position3a,
                normal: &data.normal3a,
                color: Some(&data.colors),
            },
            soa: data.soa_points(false),
            soa_colors: data.soa_points(true),
        }
    }
}
