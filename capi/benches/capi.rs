//! Throughput through the C API against the Rust driver, in one run, on the same points.
//!
//! Ids `shade/{scenario}/1048576/{path}` (scenarios `spot8` and `dir1` of
//! `scenarios::BENCHMARK_SCENARIOS`, the first 2^20 points of its generator), throughput in points:
//!
//! - `aos`: the Rust `[Vertex]` (interleaved, 24 bytes) in, `[Vec4]` out, as in
//!   `benches/shade.rs`;
//! - `capi`: `gl_lighting_shade` on the same `Vertex` array given as strided position and
//!   normal streams (stride 24) into a separate float RGBA array (stride 16);
//! - `capi_struct32`: `gl_lighting_shade` from a C-style `{ position, normal, pad[2] }`
//!   array (stride 32) into a separate float RGBA array: the strided read path;
//! - `capi_in_place`: `gl_lighting_shade` from `{ position, normal, color }` (stride 40)
//!   writing the color into the same structs: the strided read and write paths.
//!
//! `paired/spot8/1048576` alternates the `aos` and `capi` passes and prints the fastest of
//! each and their ratio.
//!
//! `GL_LIGHTING_BENCH_QUICK=1` shortens warm-up and measurement;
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
use std::time::Duration;

const N: usize = 1 << 20;

fn quick() -> bool {
    std::env::var_os("GL_LIGHTING_BENCH_QUICK").is_some_and(|v| v == "1")
}

#[derive(Clone, Copy, Default)]
#[repr(C)]
struct Struct32 {
    position: [f32; 3],
    normal: [f32; 3],
    pad: [f32; 2],
}

#[derive(Clone, Copy, Default)]
#[repr(C)]
struct Struct40 {
    position: [f32; 3],
    normal: [f32; 3],
    color: [f32; 4],
}

fn points(position: *const f32, normal: *const f32, stride: usize) -> GlLightingPoints {
    GlLightingPoints {
        count: N,
        position: position.cast(),
        position_stride: stride,
        normal: normal.cast(),
        normal_stride: stride,
        color: ptr::null(),
        color_stride: 0,
    }
}

fn output(data: *mut f32, stride: usize) -> GlLightingOutput {
    GlLightingOutput {
        stream: GL_LIGHTING_STREAM_COLOR,
        format: GL_LIGHTING_FORMAT_RGBA32F,
        data: data.cast(),
        stride,
        count: N,
    }
}

fn shade_c(shader: *const GlLightingShader, p: &GlLightingPoints, o: &GlLightingOutput) {
    // SAFETY: the streams point into live arrays of N elements at their strides.
    let status = unsafe { gl_lighting_shade(shader, p, o, 1) };
    assert_eq!(status, GlLightingStatus::Ok);
}

fn shade(c: &mut Criterion) {
    let file = ScenarioFile::benchmark();
    eprintln!("gl-lighting backend: {}", Backend::selected().name());
    let vertices = file.generator.vertices(N);
    let mut s32: Vec<Struct32> = vertices
        .iter()
        .map(|v| Struct32 {
            position: v.position,
            normal: v.normal,
            pad: [0.0; 2],
        })
        .collect();
    let mut s40: Vec<Struct40> = vertices
        .iter()
        .map(|v| Struct40 {
            position: v.position,
            normal: v.normal,
            color: [0.0; 4],
        })
        .collect();
    let mut out = vec![Vec4::ZERO; N];
    for name in ["spot8", "dir1"] {
        let scenario = file.scenario(name).expect("the scenario exists");
        let rust = Shader::new(&scenario.state).expect("valid");
        let state = OwnedState::new(&scenario.state);
        let mut shader = ptr::null_mut();
        // SAFETY: a valid state whose lights live in `state`; a valid out pointer.
        let status = unsafe { gl_lighting_shader_new(state.get(), &mut shader) };
        assert_eq!(status, GlLightingStatus::Ok);

        let mut group = c.benchmark_group(format!("shade/{name}/{N}"));
        group.throughput(Throughput::Elements(N as u64));
        group.sample_size(10).sampling_mode(SamplingMode::Flat);
        if quick() {
            group
                .warm_up_time(Duration::from_millis(300))
                .measurement_time(Duration::from_secs(1));
        }
        group.bench_function("aos", |b| {
            b.iter(|| rust.shade(black_box(&vertices[..]), &mut out[..]))
        });
        let v: &[Vertex] = &vertices;
        let p = points(v[0].position.as_ptr(), v[0].normal.as_ptr(), 24);
        let o = output(out.as_mut_ptr().cast(), 16);
        group.bench_function("capi", |b| b.iter(|| shade_c(shader, black_box(&p), &o)));
        let p = points(s32[0].position.as_ptr(), s32[0].normal.as_ptr(), 32);
        group.bench_function("capi_struct32", |b| {
            b.iter(|| shade_c(shader, black_box(&p), &o))
        });
        // Input and output pointers into the same structs, all derived from one raw
        // pointer, so that none invalidates another.
        let base = s40.as_mut_ptr();
        // SAFETY: field projections of element 0 of a live array; no reference is created.
        let (pos, nor, col) = unsafe {
            (
                &raw mut (*base).position,
                &raw mut (*base).normal,
                &raw mut (*base).color,
            )
        };
        let p = points(pos.cast(), nor.cast(), 40);
        let o40 = output(col.cast(), 40);
        group.bench_function("capi_in_place", |b| {
            b.iter(|| shade_c(shader, black_box(&p), &o40))
        });
        group.finish();
        // SAFETY: made above, freed once, no longer used.
        unsafe { gl_lighting_shader_free(shader) };
    }
    black_box((&out, &mut s32, &mut s40));
}

/// `paired/spot8/1048576`: the `aos` and `capi` passes alternated, 60 of each, and the
/// fastest of each printed with their ratio. On a shared machine the other load slows
/// both sides of a pair alike, and the fastest pass is the one least disturbed, so the
/// ratio of minima is steadier than that of two separately timed criterion groups.
fn paired(_: &mut Criterion) {
    let file = ScenarioFile::benchmark();
    let scenario = file.scenario("spot8").expect("the scenario exists");
    let vertices = file.generator.vertices(N);
    let mut out = vec![Vec4::ZERO; N];
    let rust = Shader::new(&scenario.state).expect("valid");
    let state = OwnedState::new(&scenario.state);
    let mut shader = ptr::null_mut();
    // SAFETY: a valid state whose lights live in `state`; a valid out pointer.
    let status = unsafe { gl_lighting_shader_new(state.get(), &mut shader) };
    assert_eq!(status, GlLightingStatus::Ok);
    let p = points(
        vertices[0].position.as_ptr(),
        vertices[0].normal.as_ptr(),
        24,
    );
    let o = output(out.as_mut_ptr().cast(), 16);
    let (mut aos, mut capi) = (Duration::MAX, Duration::MAX);
    for _ in 0..60 {
        let t = std::time::Instant::now();
        rust.shade(black_box(&vertices[..]), &mut out[..])
            .expect("equal lengths");
        aos = aos.min(t.elapsed());
        let t = std::time::Instant::now();
        shade_c(shader, black_box(&p), &o);
        capi = capi.min(t.elapsed());
    }
    black_box(&out);
    // SAFETY: made above, freed once, no longer used.
    unsafe { gl_lighting_shader_free(shader) };
    let rate = |d: Duration| N as f64 / d.as_secs_f64() / 1e6;
    eprintln!(
        "paired/spot8/{N}: aos {:.1} Mpoints/s, capi {:.1} Mpoints/s (fastest of 60 \
         alternated passes each), capi / aos = {:.3}",
        rate(aos),
        rate(capi),
        rate(capi) / rate(aos)
    );
}

criterion_group!(benches, paired, shade);
criterion_main!(benches);
