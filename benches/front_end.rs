//! The cost of the vertex front end: the same lighting from eye-space and from object-space
//! input.
//!
//! Ids: `front_end/{scenario}/{n}/{path}` for the five scenarios of
//! `scenarios::BENCHMARK_SCENARIOS`, n = 4096 (input and output stay in L2), and paths
//!
//! - `vertices`: the eye-space points as `[Vertex]`, `Shader::shade_vertices` (`Vec4` out);
//! - `object_vertices`: the object-space points as `[Vertex]`, `Shader::shade_object_vertices`;
//! - `eye`: the scenario's eye-space points, `Shader::shade_soa` (SoA in, SoA colors out);
//! - `object`: the same points in object space through a modelview, `Shader::shade_object_soa`
//!   (modelview and normal matrix applied in lanes, fused with lighting);
//! - `object_clip`: as `object`, plus clip coordinates into a `[Vec4]` by
//!   `Shader::shade_front_end` (the pass a renderer runs).
//!
//! The modelview is T(0.5, -0.25, -1) · R(0.6 rad about (1, 2, 3)) · S(1.5) with
//! `GL_RESCALE_NORMAL`, and the object points are its exact (f64) inverse applied to the
//! generated eye points, with normals mapped by Mᵀ and normalized. The object path thus
//! lights (to rounding) the same eye-space points with unit normals as the eye path, so the
//! difference between the two is the front end's cost. Throughput in points.
//!
//! `paired/{n}` first runs `vertices` and `object_vertices` of every scenario in turn, pass
//! after pass, and prints each one's fastest pass and the ratio of the two: on a shared
//! machine the slow spells then hit both alike, so the ratio is steadier than that of two
//! criterion groups timed one after the other.
//!
//! `GL_LIGHTING_BENCH_QUICK=1` (or criterion's `--quick`) shortens the run.

use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, Criterion, Throughput, criterion_group, criterion_main};
use gl_lighting::glam;
use gl_lighting::scenarios::{ScenarioFile, SoaVertices};
use gl_lighting::transform::{Transform, TransformState, VertexOutputs};
use gl_lighting::{Shader, SoaColorsMut, Vertex, instruction_set};
use glam::{Mat3, Mat4, Quat, Vec3, Vec4};
use std::hint::black_box;
use std::time::Duration;

const SCENARIOS: [&str; 5] = ["dir1", "dir8", "point1", "spot8", "full8"];
const N: usize = 4096;

fn quick() -> bool {
    std::env::var_os("GL_LIGHTING_BENCH_QUICK").is_some_and(|v| v == "1")
}

fn configure(group: &mut BenchmarkGroup<'_, WallTime>) {
    if quick() {
        group
            .sample_size(10)
            .warm_up_time(Duration::from_millis(300))
            .measurement_time(Duration::from_secs(1));
    }
}

fn modelview() -> Mat4 {
    Mat4::from_translation(Vec3::new(0.5, -0.25, -1.0))
        * Mat4::from_quat(Quat::from_axis_angle(
            Vec3::new(1.0, 2.0, 3.0).normalize(),
            0.6,
        ))
        * Mat4::from_scale(Vec3::splat(1.5))
}

/// The eye-space vertices mapped back to object space: positions by MV⁻¹ (in f64), normals
/// by Mᵀ (since n_eye ∝ M⁻ᵀ n_object), normalized.
fn to_object(mv: Mat4, eye: &[Vertex]) -> Vec<Vertex> {
    let inverse = mv.as_dmat4().inverse();
    let transpose = Mat3::from_mat4(mv).transpose();
    eye.iter()
        .map(|v| Vertex {
            position: (inverse * Vec3::from(v.position).as_dvec3().extend(1.0))
                .truncate()
                .as_vec3()
                .to_array(),
            normal: (transpose * Vec3::from(v.normal)).normalize().to_array(),
        })
        .collect()
}

struct Out {
    soa: [Vec<f32>; 4],
    clip: Vec<Vec4>,
}

impl Out {
    fn colors(&mut self) -> SoaColorsMut<'_> {
        let [r, g, b, a] = &mut self.soa;
        SoaColorsMut { r, g, b, a }
    }
}

/// Largest per-channel difference of two SoA color sets.
fn max_difference(a: &[Vec<f32>; 4], b: &[Vec<f32>; 4]) -> f32 {
    a.iter()
        .zip(b)
        .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs()))
        .fold(0.0, f32::max)
}

/// `paired/{N}`: `shade_vertices` and `shade_object_vertices` in turn, 200 rounds (2 with
/// `--test`), the fastest pass of each.
fn paired(_: &mut Criterion) {
    let file = ScenarioFile::benchmark();
    let mv = modelview();
    let transform = Transform::new(&TransformState {
        modelview: mv,
        projection: Mat4::IDENTITY,
        rescale_normal: true,
    })
    .expect("the bench modelview is invertible");
    let eye = file.generator.vertices(N);
    let object = to_object(mv, &eye);
    let mut out = vec![Vec4::ZERO; N];
    let rounds = if std::env::args().any(|a| a == "--test") {
        2
    } else {
        200
    };
    eprintln!(
        "paired/{N} on {} (fastest of {rounds} passes, M points/s):",
        instruction_set()
    );
    for name in SCENARIOS {
        let scenario = file.scenario(name).expect("scenario in the file");
        let shader = Shader::new(&scenario.state).expect("the bench states are valid");
        let (mut eye_best, mut object_best) = (Duration::MAX, Duration::MAX);
        for _ in 0..rounds {
            let t = std::time::Instant::now();
            shader.shade_vertices(black_box(&eye), &mut out).unwrap();
            eye_best = eye_best.min(t.elapsed());
            let t = std::time::Instant::now();
            shader
                .shade_object_vertices(&transform, black_box(&object), &mut out)
                .unwrap();
            object_best = object_best.min(t.elapsed());
        }
        black_box(&out);
        let rate = |d: Duration| N as f64 / d.as_secs_f64() / 1e6;
        eprintln!(
            "  {name:<7} vertices {:>7.1}  object_vertices {:>7.1}  object / eye {:.3}",
            rate(eye_best),
            rate(object_best),
            rate(object_best) / rate(eye_best)
        );
    }
}

fn front_end(c: &mut Criterion) {
    eprintln!("gl-lighting kernel instruction set: {}", instruction_set());
    let file = ScenarioFile::benchmark();
    let mv = modelview();
    let transform = Transform::new(&TransformState {
        modelview: mv,
        projection: glam::camera::rh::proj::opengl::perspective(1.0, 1.0, 1.0, 20.0),
        rescale_normal: true,
    })
    .expect("the bench modelview is invertible");
    let eye_vertices = file.generator.vertices(N);
    let eye = SoaVertices::from_vertices(&eye_vertices);
    let object_vertices = to_object(mv, &eye_vertices);
    let object = SoaVertices::from_vertices(&object_vertices);
    let mut colors = vec![Vec4::ZERO; N];
    let new_out = || Out {
        soa: core::array::from_fn(|_| vec![0.0; N]),
        clip: vec![Vec4::ZERO; N],
    };
    let (mut out, mut check) = (new_out(), new_out());

    for name in SCENARIOS {
        let scenario = file.scenario(name).expect("scenario in the file");
        let shader = Shader::new(&scenario.state).expect("the bench states are valid");
        // The two inputs must describe the same lit points, or the comparison is moot.
        let p = eye.points();
        shader
            .shade_soa(p.position, p.normal, &mut out.colors())
            .unwrap();
        let p = object.points();
        shader
            .shade_object_soa(&transform, p.position, p.normal, &mut check.colors())
            .unwrap();
        let difference = max_difference(&out.soa, &check.soa);
        eprintln!("{name}: largest eye/object color difference {difference:e}");
        assert!(
            difference < 1e-3,
            "{name}: the object-space input is not the same scene"
        );

        let mut group = c.benchmark_group(format!("front_end/{name}/{N}"));
        group.throughput(Throughput::Elements(N as u64));
        configure(&mut group);
        group.bench_function("vertices", |b| {
            b.iter(|| {
                shader
                    .shade_vertices(black_box(&eye_vertices), &mut colors)
                    .unwrap()
            })
        });
        group.bench_function("object_vertices", |b| {
            b.iter(|| {
                shader
                    .shade_object_vertices(&transform, black_box(&object_vertices), &mut colors)
                    .unwrap()
            })
        });
        group.bench_function("eye", |b| {
            let p = eye.points();
            b.iter(|| {
                shader
                    .shade_soa(
                        black_box(p.position),
                        black_box(p.normal),
                        &mut out.colors(),
                    )
                    .unwrap()
            })
        });
        group.bench_function("object", |b| {
            let p = object.points();
            b.iter(|| {
                shader
                    .shade_object_soa(
                        &transform,
                        black_box(p.position),
                        black_box(p.normal),
                        &mut out.colors(),
                    )
                    .unwrap()
            })
        });
        group.bench_function("object_clip", |b| {
            let p = object.points();
            b.iter(|| {
                let Out { soa, clip } = &mut out;
                let [r, g, b, a] = soa;
                shader
                    .shade_front_end(
                        &transform,
                        black_box(&p),
                        &mut SoaColorsMut { r, g, b, a },
                        &mut VertexOutputs {
                            clip: Some(clip),
                            ..VertexOutputs::default()
                        },
                    )
                    .unwrap()
            })
        });
        group.finish();
    }
}

criterion_group!(benches, paired, front_end);
criterion_main!(benches);
