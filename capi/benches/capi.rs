//! Throughput through the C API at every stride, against the Rust driver, in one run, on
//! the same points (the first 2^20 points of `scenarios::BENCHMARK_SCENARIOS`' generator).
//!
//! Layouts, each `gl_lighting_shade` into a separate float RGBA array (stride 16), except
//! `aos`:
//!
//! - `aos`: the Rust driver, `[Vertex]` in, `[Vec4]` out, as in `benches/shade.rs`;
//! - `capi_stride24`: a packed `{ position, normal }` array (the `Vertex` layout);
//! - `capi_stride32`: `{ position, normal, pad[2] }`;
//! - `capi_stride45`: 45-byte records (position at byte 0, normal at 12), so no element
//!   is 4-byte aligned;
//! - `capi_separate`: separate position and normal arrays, 12 bytes apart each;
//! - `capi_in_place`: `{ position, normal, color }` (stride 40) writing the color into the
//!   same structs.
//!
//! `paired/spot8/1048576` runs the layouts in turn, round after round, and prints each
//! one's fastest pass in M points/s and its ratio to `capi_stride24` (the target:
//! every stride within 5% of it). On a shared machine the other load slows the passes of a
//! round alike, and the fastest pass is the one least disturbed, so the ratios of minima
//! are steadier than those of separately timed criterion groups. Then the criterion groups
//! `shade/{spot8,dir1}/1048576/{layout}` time each layout on its own.
//!
//! `GL_LIGHTING_CAPI_POINTS=n` runs the paired part on the first n points (rounds scaled
//! up to the same work), to separate the loads from the memory traffic.
//!
//! `GL_LIGHTING_BENCH_QUICK=1` (or criterion's `--quick`) shortens the criterion groups;
//! `cargo bench -p gl-lighting-capi --bench capi -- --test` runs each once.

use criterion::{Criterion, SamplingMode, Throughput, criterion_group, criterion_main};
use gl_lighting::glam::Vec4;
use gl_lighting::scenarios::ScenarioFile;
use gl_lighting::{Backend, Shader, Vertex};
use gl_lighting_capi::{
    GL_LIGHTING_FORMAT_RGBA32F, GL_LIGHTING_STREAM_COLOR, GlLightingOutput, GlLightingPoints,
    GlLightingShader, GlLightingStatus, OwnedState, gl_lighting_shade, gl_lighting_shader_free,
    gl_lighting_shader_new,
};
use std::hint::black_box;
use std::ptr;
use std::time::{Duration, Instant};

const N: usize = 1 << 20;

fn quick() -> bool {
    std::env::var_os("GL_LIGHTING_BENCH_QUICK").is_some_and(|v| v == "1")
}

/// The points in every layout, and the outputs.
struct Layouts {
    vertices: Vec<Vertex>,
    /// `{ position, normal, pad[2] }`.
    s32: Vec<[f32; 8]>,
    /// 45-byte records, from byte 1 of the buffer (so no float is aligned).
    s45: Vec<u8>,
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    /// `{ position, normal, color }`.
    s40: Vec<[f32; 10]>,
    out: Vec<Vec4>,
}

impl Layouts {
    fn new(vertices: Vec<Vertex>) -> Self {
        let n = vertices.len();
        let mut s45 = vec![0u8; 1 + 45 * n];
        for (i, v) in vertices.iter().enumerate() {
            let floats = v.position.iter().chain(&v.normal);
            for (k, f) in floats.enumerate() {
                s45[1 + 45 * i + 4 * k..][..4].copy_from_slice(&f.to_ne_bytes());
            }
        }
        let s32 = vertices
            .iter()
            .map(|v| {
                let [px, py, pz] = v.position;
                let [nx, ny, nz] = v.normal;
                [px, py, pz, nx, ny, nz, 0.0, 0.0]
            })
            .collect();
        let s40 = vertices
            .iter()
            .map(|v| {
                let [px, py, pz] = v.position;
                let [nx, ny, nz] = v.normal;
                [px, py, pz, nx, ny, nz, 0.0, 0.0, 0.0, 0.0]
            })
            .collect();
        Self {
            positions: vertices.iter().map(|v| v.position).collect(),
            normals: vertices.iter().map(|v| v.normal).collect(),
            s32,
            s45,
            s40,
            vertices,
            out: vec![Vec4::ZERO; n],
        }
    }

    /// The C API's points and output for a layout (`capi_*` without the prefix).
    fn c_call(&mut self, layout: &str) -> (GlLightingPoints, GlLightingOutput) {
        let out = self.out.as_mut_ptr().cast::<u8>();
        let (position, normal, stride, normal_stride, out, out_stride): (
            *const u8,
            *const u8,
            usize,
            usize,
            *mut u8,
            usize,
        ) = match layout {
            "stride24" => {
                let base = self.vertices.as_ptr().cast::<u8>();
                (base, base.wrapping_add(12), 24, 24, out, 16)
            }
            "stride32" => {
                let base = self.s32.as_ptr().cast::<u8>();
                (base, base.wrapping_add(12), 32, 32, out, 16)
            }
            "stride45" => {
                let base = self.s45.as_ptr().wrapping_add(1);
                (base, base.wrapping_add(12), 45, 45, out, 16)
            }
            "separate" => (
                self.positions.as_ptr().cast(),
                self.normals.as_ptr().cast(),
                12,
                12,
                out,
                16,
            ),
            "in_place" => {
                // Input and output pointers into the same structs, all derived from one
                // raw pointer, so that none invalidates another.
                let base = self.s40.as_mut_ptr().cast::<u8>();
                (
                    base,
                    base.wrapping_add(12),
                    40,
                    40,
                    base.wrapping_add(24),
                    40,
                )
            }
            other => panic!("no layout {other}"),
        };
        let n = self.vertices.len();
        let points = GlLightingPoints {
            count: n,
            position: position.cast(),
            position_stride: stride,
            normal: normal.cast(),
            normal_stride,
            color: ptr::null(),
            color_stride: 0,
        };
        let output = GlLightingOutput {
            stream: GL_LIGHTING_STREAM_COLOR,
            format: GL_LIGHTING_FORMAT_RGBA32F,
            data: out.cast(),
            stride: out_stride,
            count: n,
        };
        (points, output)
    }
}

fn shade_c(shader: *const GlLightingShader, p: &GlLightingPoints, o: &GlLightingOutput) {
    // SAFETY: the streams point into live arrays of `count` elements at their strides.
    let status = unsafe { gl_lighting_shade(shader, p, o, 1) };
    assert_eq!(status, GlLightingStatus::Ok);
}

/// A C shader of a scenario, freed when dropped.
struct CShader(*mut GlLightingShader);

impl CShader {
    fn new(state: &gl_lighting::LightingState) -> Self {
        let state = OwnedState::new(state);
        let mut shader = ptr::null_mut();
        // SAFETY: a valid state whose lights live in `state`; a valid out pointer.
        let status = unsafe { gl_lighting_shader_new(state.get(), &mut shader) };
        assert_eq!(status, GlLightingStatus::Ok);
        Self(shader)
    }
}

impl Drop for CShader {
    fn drop(&mut self) {
        // SAFETY: made by gl_lighting_shader_new, freed once, no longer used.
        unsafe { gl_lighting_shader_free(self.0) };
    }
}

const C_LAYOUTS: [&str; 5] = ["stride24", "stride32", "stride45", "separate", "in_place"];

/// `paired/spot8/1048576`: every layout in turn, 30 rounds (2 with `--test`), the fastest
/// pass of each printed with its ratio to stride 24.
///
/// `GL_LIGHTING_CAPI_POINTS=n` runs it on the first `n` points instead, with the rounds
/// scaled up to the same total work: at a size whose records and colors stay in the
/// cache, the ratios show the layouts' loads without the memory traffic of 1M points
/// (45-byte records are 1.9 times the bytes of 24-byte ones).
fn paired(_: &mut Criterion) {
    let file = ScenarioFile::benchmark();
    let scenario = file.scenario("spot8").expect("the scenario exists");
    let n = match std::env::var("GL_LIGHTING_CAPI_POINTS") {
        Err(_) => N,
        Ok(v) => v
            .parse::<usize>()
            .ok()
            .filter(|n| (1..=N).contains(n))
            .unwrap_or_else(|| panic!("GL_LIGHTING_CAPI_POINTS={v:?}: expected 1 ..= {N}")),
    };
    let mut layouts = Layouts::new(file.generator.vertices(n));
    let rust = Shader::new(&scenario.state).expect("valid");
    let shader = CShader::new(&scenario.state);
    let rounds = if std::env::args().any(|a| a == "--test") {
        2
    } else {
        30 * (N / n).min(1024)
    };
    let mut aos = Duration::MAX;
    let mut fastest = [Duration::MAX; C_LAYOUTS.len()];
    for _ in 0..rounds {
        let t = Instant::now();
        rust.shade(black_box(&layouts.vertices[..]), &mut layouts.out[..])
            .expect("equal lengths");
        aos = aos.min(t.elapsed());
        for (k, layout) in C_LAYOUTS.iter().enumerate() {
            let (p, o) = layouts.c_call(layout);
            let t = Instant::now();
            shade_c(shader.0, black_box(&p), &o);
            fastest[k] = fastest[k].min(t.elapsed());
        }
    }
    black_box(&layouts.out);
    let rate = |d: Duration| n as f64 / d.as_secs_f64() / 1e6;
    let packed = rate(fastest[0]);
    eprintln!(
        "paired/spot8/{n} on {} (fastest of {rounds} rounds, M points/s, ratio to stride 24):",
        Backend::selected().name()
    );
    eprintln!(
        "  {:<10} {:>7.1}  {:.3}",
        "aos",
        rate(aos),
        rate(aos) / packed
    );
    for (layout, d) in C_LAYOUTS.iter().zip(fastest) {
        eprintln!("  {layout:<10} {:>7.1}  {:.3}", rate(d), rate(d) / packed);
    }
}

fn shade(c: &mut Criterion) {
    let file = ScenarioFile::benchmark();
    eprintln!("gl-lighting backend: {}", Backend::selected().name());
    let mut layouts = Layouts::new(file.generator.vertices(N));
    for name in ["spot8", "dir1"] {
        let scenario = file.scenario(name).expect("the scenario exists");
        let rust = Shader::new(&scenario.state).expect("valid");
        let shader = CShader::new(&scenario.state);
        let mut group = c.benchmark_group(format!("shade/{name}/{N}"));
        group.throughput(Throughput::Elements(N as u64));
        group.sample_size(10).sampling_mode(SamplingMode::Flat);
        if quick() {
            group
                .warm_up_time(Duration::from_millis(300))
                .measurement_time(Duration::from_secs(1));
        }
        group.bench_function("aos", |b| {
            b.iter(|| rust.shade(black_box(&layouts.vertices[..]), &mut layouts.out[..]))
        });
        for layout in C_LAYOUTS {
            let (p, o) = layouts.c_call(layout);
            group.bench_function(format!("capi_{layout}"), |b| {
                b.iter(|| shade_c(shader.0, black_box(&p), &o))
            });
        }
        group.finish();
    }
    black_box(&layouts);
}

criterion_group!(benches, paired, shade);
criterion_main!(benches);
