//! Lighting throughput on the benchmark scenarios, per path, and the machine's copy
//! bandwidth for comparison.
//!
//! Ids: `shade/{scenario}/{n}/{path}` with the five scenarios of `scenarios::BENCHMARK_SCENARIOS`,
//! n = 4096 and 1048576 (the first n points of its vertex generator), and paths
//!
//! - `reference`: `reference::shade` per point, interleaved input, colors into a `Vec<Vec4>`;
//! - `soa`: `SoaPoints` in, `SoaColorsMut` out;
//! - `aos`: `[Vertex]` (interleaved, 24 bytes) in, `[Vec4]` out;
//! - `rgba8`: `SoaPoints` in, `[[u8; 4]]` out;
//! - `par`: `Shader::shade_par`, `SoaPoints` in, `SoaColorsMut` out, on
//!   rayon's global pool (one thread per core);
//! - `aos_both_faces` (two-sided scenarios only): `[Vertex]` in, the front and the back
//!   face's colors into two `[Vec4]` through `Outputs`, so that both faces are lit (the
//!   other paths store the front face only, and the kernel skips what no output reads);
//!
//! throughput in points. `parallel/{scenario}/{n}/{serial,par}` (n = 256, 4096, 65536)
//! puts `shade` and `shade_par` side by side on SoA input and output. `memory/copy/{bytes}`
//! copies a buffer as large as the input plus output of a shading pass of 4096 and of
//! 1048576 points (40 bytes per point), throughput in bytes copied (each byte is read once
//! and written once).
//!
//! `cargo bench --all-features --bench shade -- --test` runs every benchmark once;
//! `GL_LIGHTING_BENCH_QUICK=1` shortens warm-up and measurement for a fast real run. See
//! `docs/performance.md`.

use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, BenchmarkId, Criterion, SamplingMode, Throughput};
use criterion::{criterion_group, criterion_main};
use gl_lighting::glam;
use gl_lighting::scenarios::{ScenarioFile, SoaVertices};
use gl_lighting::{
    Backend, ColorOutput, Outputs, Shader, SoaColorsMut, Vertex, instruction_set, reference,
};
use glam::{Vec3, Vec4};
use std::hint::black_box;
use std::time::Duration;

/// Points per pass: one that stays in the L2 cache (4096 * 40 bytes = 160 KiB) and the
/// scenario file's default.
const SIZES: [usize; 2] = [4096, 1 << 20];

/// Input plus output bytes per point of the f32 paths: 24 in, 16 out.
const BYTES_PER_POINT: usize = 24 + 16;

fn quick() -> bool {
    std::env::var_os("GL_LIGHTING_BENCH_QUICK").is_some_and(|v| v == "1")
}

/// Timing settings: criterion's defaults (3 s warm-up, 5 s, 100 samples) for small
/// passes; for passes of a million points, 10 flat samples, since one iteration already
/// takes milliseconds (the reference path: most of a second).
fn configure(group: &mut BenchmarkGroup<'_, WallTime>, n: usize) {
    if n > 100_000 {
        group.sample_size(10).sampling_mode(SamplingMode::Flat);
    }
    if quick() {
        group
            .sample_size(10)
            .warm_up_time(Duration::from_millis(300))
            .measurement_time(Duration::from_secs(1));
    }
}

/// The input of one size, in both layouts.
struct Input {
    vertices: Vec<Vertex>,
    soa: SoaVertices,
}

/// Output buffers of one size, reused by every benchmark of that size.
struct Colors {
    soa: [Vec<f32>; 4],
    vec4: Vec<Vec4>,
    back_vec4: Vec<Vec4>,
    rgba8: Vec<[u8; 4]>,
}

impl Colors {
    fn new(n: usize) -> Self {
        Self {
            soa: core::array::from_fn(|_| vec![0.0; n]),
            vec4: vec![Vec4::ZERO; n],
            back_vec4: vec![Vec4::ZERO; n],
            rgba8: vec![[0; 4]; n],
        }
    }

    fn soa_mut(&mut self) -> SoaColorsMut<'_> {
        let [r, g, b, a] = &mut self.soa;
        SoaColorsMut { r, g, b, a }
    }
}

fn reference_pass(state: &gl_lighting::LightingState, vertices: &[Vertex], out: &mut [Vec4]) {
    for (v, out) in vertices.iter().zip(out) {
        *out = reference::shade(state, Vec3::from(v.position), Vec3::from(v.normal))
            .front
            .color;
    }
}

fn shade(c: &mut Criterion) {
    eprintln!(
        "gl-lighting backend: {} ({})",
        Backend::selected().name(),
        instruction_set()
    );
    let file = ScenarioFile::benchmark();
    let shaders: Vec<Shader> = file
        .scenarios
        .iter()
        .map(|s| s.shader().expect("the bench states are valid"))
        .collect();
    // Generated once: every size is a prefix of the same sequence.
    let all = file.generator.vertices(SIZES[SIZES.len() - 1]);
    for n in SIZES {
        let input = Input {
            vertices: all[..n].to_vec(),
            soa: SoaVertices::from_vertices(&all[..n]),
        };
        let mut out = Colors::new(n);
        for (scenario, shader) in file.scenarios.iter().zip(&shaders) {
            let mut group = c.benchmark_group(format!("shade/{}/{n}", scenario.name));
            group.throughput(Throughput::Elements(n as u64));
            configure(&mut group, n);
            group.bench_function("reference", |b| {
                b.iter(|| {
                    reference_pass(&scenario.state, black_box(&input.vertices), &mut out.vec4)
                })
            });
            group.bench_function("soa", |b| {
                b.iter(|| shader.shade(black_box(&input.soa.points()), &mut out.soa_mut()))
            });
            group.bench_function("aos", |b| {
                b.iter(|| shader.shade(black_box(&input.vertices[..]), &mut out.vec4[..]))
            });
            group.bench_function("rgba8", |b| {
                b.iter(|| shader.shade(black_box(&input.soa.points()), &mut out.rgba8[..]))
            });
            group.bench_function("par", |b| {
                b.iter(|| shader.shade_par(black_box(&input.soa.points()), &mut out.soa_mut()))
            });
            if scenario.state.light_model.two_side {
                group.bench_function("aos_both_faces", |b| {
                    b.iter(|| {
                        let mut outputs = Outputs::new()
                            .with(ColorOutput::Color, &mut out.vec4[..])
                            .with(ColorOutput::BackColor, &mut out.back_vec4[..]);
                        shader.shade(black_box(&input.vertices[..]), &mut outputs)
                    })
                });
            }
            group.finish();
        }
        black_box(&out.soa);
        black_box(&out.vec4);
        black_box(&out.back_vec4);
        black_box(&out.rgba8);
    }
}

fn memory(c: &mut Criterion) {
    let mut group = c.benchmark_group("memory");
    for n in SIZES {
        let bytes = n * BYTES_PER_POINT;
        // Written, not calloc'ed: untouched zero pages would all map to one physical page
        // and the reads would hit the cache.
        let src: Vec<u8> = (0..bytes).map(|i| i as u8).collect();
        let mut dst = vec![0xa5u8; bytes];
        group.throughput(Throughput::Bytes(bytes as u64));
        configure(&mut group, n);
        group.bench_with_input(BenchmarkId::new("copy", bytes), &src, |b, src| {
            b.iter(|| dst.copy_from_slice(black_box(src)))
        });
        black_box(&dst);
    }
    group.finish();
}

/// The generator's points of one scenario with every point removed whose reference terms
/// hold a factor or product in (0, 2^-40): with every nonzero factor at least 2^-40, no
/// kernel without flushing produces a subnormal on them (the powers' squaring chains
/// included), so the set shows the speed of the kernel's instructions alone.
fn smooth_points(state: &gl_lighting::LightingState, n: usize) -> Vec<Vertex> {
    let tiny = |x: f32| x != 0.0 && x.abs() < 1.0 / (1u64 << 40) as f32;
    let shininess = state.material.shininess;
    gl_lighting::scenarios::VertexGenerator::BENCH
        .iter()
        .filter(|v| {
            let t = reference::terms(state, Vec3::from(v.position), Vec3::from(v.normal));
            let faces = core::iter::once(&t.front).chain(t.back.as_ref());
            !faces.flat_map(|f| &f.lights).any(|l| {
                let products = [l.ambient, l.diffuse, l.specular];
                [l.attenuation, l.spot, l.n_dot_vp, l.n_dot_h.powf(shininess)]
                    .into_iter()
                    .chain(products.iter().flat_map(|p| p.to_array()))
                    .any(tiny)
            })
        })
        .take(n)
        .collect()
}

/// `data/{scenario}/4096/{generator,smooth}`: the same driver on the generator's points
/// and on [`smooth_points`]; equal speeds show the kernel's cost does not depend on the
/// data (no subnormal arithmetic).
fn data(c: &mut Criterion) {
    let file = ScenarioFile::benchmark();
    let n = 4096;
    let generator = file.generator.vertices(n);
    let mut out = vec![Vec4::ZERO; n];
    for scenario in &file.scenarios {
        let shader = scenario.shader().expect("the bench states are valid");
        let smooth = smooth_points(&scenario.state, n);
        let mut group = c.benchmark_group(format!("data/{}/{n}", scenario.name));
        group.throughput(Throughput::Elements(n as u64));
        configure(&mut group, n);
        for (name, points) in [("generator", &generator), ("smooth", &smooth)] {
            group.bench_function(name, |b| {
                b.iter(|| shader.shade(black_box(&points[..]), &mut out[..]))
            });
        }
        group.finish();
    }
    black_box(&out);
}

/// `prepare/{scenario}`: `Shader::new` (validation and preparation); `small/{scenario}/{n}`
/// for n = 4, 16, 64: a fresh `Shader` and one draw of n points, as a GL emulation layer
/// does when the state changes between small draws; `draw/{scenario}/{n}`: the draw alone,
/// on a shader made beforehand (a driver call's fixed cost shows here).
fn prepare(c: &mut Criterion) {
    let file = ScenarioFile::benchmark();
    let vertices = file.generator.vertices(64);
    let mut out = vec![Vec4::ZERO; 64];
    let mut group = c.benchmark_group("prepare");
    if quick() {
        configure(&mut group, 0);
    }
    for scenario in &file.scenarios {
        group.bench_function(&scenario.name, |b| {
            b.iter(|| Shader::new(black_box(&scenario.state)))
        });
    }
    group.finish();
    for scenario in &file.scenarios {
        let mut group = c.benchmark_group(format!("small/{}", scenario.name));
        configure(&mut group, 0);
        for n in [4, 16, 64] {
            group.throughput(Throughput::Elements(n as u64));
            group.bench_function(n.to_string(), |b| {
                b.iter(|| {
                    let shader = Shader::new(black_box(&scenario.state)).expect("valid");
                    shader.shade(&vertices[..n], &mut out[..n])
                })
            });
        }
        group.finish();
    }
    for scenario in &file.scenarios {
        let shader = Shader::new(&scenario.state).expect("valid");
        let mut group = c.benchmark_group(format!("draw/{}", scenario.name));
        configure(&mut group, 0);
        for n in [4, 16, 64] {
            group.throughput(Throughput::Elements(n as u64));
            group.bench_function(n.to_string(), |b| {
                b.iter(|| shader.shade(black_box(&vertices[..n]), &mut out[..n]))
            });
        }
        group.finish();
    }
    black_box(&out);
}

/// `backend/{name}/{scenario}/4096`: the `aos` path on every backend this CPU runs, side by
/// side in one run.
fn backends(c: &mut Criterion) {
    let file = ScenarioFile::benchmark();
    let n = 4096;
    let vertices = file.generator.vertices(n);
    let mut out = vec![Vec4::ZERO; n];
    for backend in Backend::ALL.into_iter().filter(|b| b.is_supported()) {
        let mut group = c.benchmark_group(format!("backend/{}", backend.name()));
        group.throughput(Throughput::Elements(n as u64));
        configure(&mut group, n);
        for scenario in &file.scenarios {
            let shader = scenario
                .shader()
                .expect("the bench states are valid")
                .with_backend(backend)
                .expect("the backend is supported");
            group.bench_function(format!("{}/{n}", scenario.name), |b| {
                b.iter(|| shader.shade(black_box(&vertices[..]), &mut out[..]))
            });
        }
        group.finish();
    }
    black_box(&out);
}

/// `parallel/{scenario}/{n}/{serial,par}` for n = 256, 4096 and 65536: `Shader::shade` and
/// `Shader::shade_par` side by side on the same SoA input and output, so that a `par` slower
/// than `serial` at any n shows in one run.
fn parallel(c: &mut Criterion) {
    let file = ScenarioFile::benchmark();
    let all = file.generator.vertices(65536);
    for n in [256, 4096, 65536] {
        let soa = SoaVertices::from_vertices(&all[..n]);
        let mut out = Colors::new(n);
        for scenario in &file.scenarios {
            let shader = scenario.shader().expect("the bench states are valid");
            let mut group = c.benchmark_group(format!("parallel/{}/{n}", scenario.name));
            group.throughput(Throughput::Elements(n as u64));
            configure(&mut group, n);
            group.bench_function("serial", |b| {
                b.iter(|| shader.shade(black_box(&soa.points()), &mut out.soa_mut()))
            });
            group.bench_function("par", |b| {
                b.iter(|| shader.shade_par(black_box(&soa.points()), &mut out.soa_mut()))
            });
            group.finish();
        }
        black_box(&out.soa);
    }
}

criterion_group!(benches, shade, data, prepare, backends, memory, parallel);
criterion_main!(benches);
