//! Stack use: every public driver, on every backend this CPU runs, works from a thread with
//! a 512 KiB stack, in whatever build runs the test. CI also runs it unoptimized
//! (`cargo test --profile dev --test stack`), the build where a user's debug binary calls
//! the crate: there every inlined temporary gets its own stack slot.
//!
//! A stack overflow aborts the process, so each driver runs in a child process (this test
//! binary, run again with `STACK_PROBE` set): first on a 512 KiB thread, which must work,
//! then in a search for the smallest stack, to 16 KiB, that it needs, which the test prints.

#![cfg(feature = "serde")]

mod common;

use std::process::Command;

use gl_lighting::scenarios::{ScenarioFile, SoaVertices, VertexGenerator};
use gl_lighting::transform::{Transform, TransformState, VertexOutputs};
use gl_lighting::{
    AosPoints, Backend, ColorMaterial, ColorMaterialMode, ColorOutput, Face, LightingState,
    Outputs, PointBatch, Shader, SoaColorsMut, Vertex,
};
use glam::{Mat4, Vec3, Vec4};

/// The budget every driver must fit, whatever the build.
const BUDGET: usize = 512 * 1024;
/// The search's resolution.
const STEP: usize = 16 * 1024;
/// Whole 16-point groups, a partial group and a partial batch.
const N: usize = 1003;

const DRIVERS: [&str; 13] = [
    "shade_batch",
    "terms_batch",
    "shade SoA -> SoA colors",
    "shade_soa",
    "shade_aos",
    "shade AoS with colors -> Vec4",
    "shade_vertices",
    "shade [Vertex] -> RGBA8",
    "shade [Vertex] -> Outputs (all six)",
    "shade_par_with (on the calling thread)",
    "shade_object_vertices",
    "shade_object_aos",
    "shade_front_end (every vertex output)",
];

/// The heaviest kernel variant: eight spot lights, two-sided with separate specular (the
/// bench scenario full8), and color material on both faces.
fn state() -> LightingState {
    let file = ScenarioFile::benchmark();
    let mut state = file.scenario("full8").expect("full8").state.clone();
    state.color_material = Some(ColorMaterial {
        face: Face::FrontAndBack,
        mode: ColorMaterialMode::AmbientAndDiffuse,
    });
    state
}

/// Runs driver `name` once on `N` points: the child process's work.
fn run(shader: &Shader, name: &str) {
    let vertices: Vec<Vertex> = VertexGenerator::BENCH.vertices(N);
    let soa = SoaVertices::from_vertices(&vertices);
    let position: Vec<Vec3> = vertices.iter().map(|v| Vec3::from(v.position)).collect();
    let normal: Vec<Vec3> = vertices.iter().map(|v| Vec3::from(v.normal)).collect();
    let color = vec![Vec4::new(0.5, 0.25, 1.0, 0.75); N];
    let mut channels = [vec![0.0f32; N], vec![0.0; N], vec![0.0; N], vec![0.0; N]];
    let mut vec4s = vec![Vec4::ZERO; N];
    let mut rgba8 = vec![[0u8; 4]; N];
    let transform = Transform::new(&TransformState {
        modelview: Mat4::from_translation(Vec3::new(0.0, 0.0, -1.0)),
        ..TransformState::default()
    })
    .expect("an invertible modelview");
    let [r, g, b, a] = &mut channels;
    let soa_out = &mut SoaColorsMut { r, g, b, a };
    let result = match name {
        "shade_batch" => {
            let batch = first_batch(&position, &normal, &color);
            std::hint::black_box(shader.shade_batch(&batch));
            Ok(())
        }
        "terms_batch" => {
            let batch = first_batch(&position, &normal, &color);
            std::hint::black_box(shader.terms_batch(&batch));
            Ok(())
        }
        "shade SoA -> SoA colors" => shader.shade(&soa.points(), soa_out),
        "shade_soa" => {
            let p = soa.points();
            shader.shade_soa(p.position, p.normal, soa_out)
        }
        "shade_aos" => shader.shade_aos(&position, &normal, &mut vec4s),
        "shade AoS with colors -> Vec4" => {
            let points = AosPoints {
                position: &position,
                normal: &normal,
                color: Some(&color),
            };
            shader.shade(&points, &mut vec4s[..])
        }
        "shade_vertices" => shader.shade_vertices(&vertices, &mut vec4s),
        "shade [Vertex] -> RGBA8" => shader.shade(&vertices[..], &mut rgba8[..]),
        "shade [Vertex] -> Outputs (all six)" => {
            let mut streams = vec![vec![Vec4::ZERO; N]; ColorOutput::ALL.len()];
            let mut outputs = Outputs::new();
            for (o, s) in ColorOutput::ALL.iter().zip(streams.iter_mut()) {
                outputs = outputs.with(*o, s.as_mut_slice());
            }
            shader.shade(&vertices[..], &mut outputs)
        }
        "shade_par_with (on the calling thread)" => {
            shader.shade_par_with(&vertices[..], &mut vec4s[..], N)
        }
        "shade_object_vertices" => shader.shade_object_vertices(&transform, &vertices, &mut vec4s),
        "shade_object_aos" => shader.shade_object_aos(&transform, &position, &normal, &mut vec4s),
        "shade_front_end (every vertex output)" => {
            let mut clip = vec![Vec4::ZERO; N];
            let mut eye_position = vec![Vec3::ZERO; N];
            let mut eye_normal = vec![Vec3::ZERO; N];
            let mut vertex = VertexOutputs {
                clip: Some(&mut clip),
                eye_position: Some(&mut eye_position),
                eye_normal: Some(&mut eye_normal),
            };
            shader.shade_front_end(&transform, &vertices[..], &mut vec4s[..], &mut vertex)
        }
        // Not a driver: the probe's check that an overflow is detected.
        "1 MiB on the stack" => {
            one_mib_on_the_stack();
            Ok(())
        }
        _ => panic!("unknown driver {name:?}"),
    };
    result.expect("equal lengths");
    std::hint::black_box((&vec4s, &rgba8, &channels));
}

// Not inlined: its array would otherwise be in `run`'s frame for every driver.
#[inline(never)]
fn one_mib_on_the_stack() {
    let big = std::hint::black_box([1u8; 1 << 20]);
    assert_eq!(std::hint::black_box(&big)[12345], 1);
}

fn first_batch(position: &[Vec3], normal: &[Vec3], color: &[Vec4]) -> PointBatch {
    let eight = |v: &[Vec3]| -> [Vec3; 8] { v[..8].try_into().expect("8 points") };
    let colors: [Vec4; 8] = color[..8].try_into().expect("8 colors");
    PointBatch::from_points(eight(position), eight(normal), colors)
}

/// Whether driver `name` on `backend` runs on a thread with a `bytes` stack, in a child
/// process (an overflow aborts it).
fn fits(name: &str, backend: Backend, bytes: usize) -> bool {
    let status = Command::new(std::env::current_exe().expect("the test binary's path"))
        .args(["--exact", "stack_probe", "--nocapture", "--test-threads=1"])
        .env("STACK_PROBE", format!("{}|{name}|{bytes}", backend.name()))
        .output()
        .expect("the test binary runs again");
    status.status.success()
}

/// The child process's side: runs one driver on a thread with the stack it was given, and
/// does nothing when the test binary runs normally.
#[test]
fn stack_probe() {
    let Ok(probe) = std::env::var("STACK_PROBE") else {
        return;
    };
    let mut parts = probe.split('|');
    let (backend, name, bytes) = (
        parts.next().expect("a backend"),
        parts.next().expect("a driver").to_owned(),
        parts.next().expect("a size").parse().expect("a size"),
    );
    let backend = Backend::from_name(backend).expect("a backend name");
    let shader = Shader::new(&state())
        .expect("a valid state")
        .with_backend(backend)
        .expect("a supported backend");
    std::thread::Builder::new()
        .stack_size(bytes)
        .spawn(move || run(&shader, &name))
        .expect("a thread")
        .join()
        .expect("the driver ran");
}

#[test]
fn every_driver_fits_in_512_kib_of_stack() {
    let shader = Shader::new(&state()).expect("a valid state");
    let backends: Vec<Backend> = common::shaders(shader.state())
        .iter()
        .map(Shader::backend)
        .collect();
    // The probe itself works: an overflow is seen as one, and "fits" cannot come from a
    // child that never ran its work.
    assert!(fits("1 MiB on the stack", Backend::Portable, 16 << 20));
    assert!(!fits("1 MiB on the stack", Backend::Portable, BUDGET));
    let mut too_big = vec![];
    for backend in backends {
        for name in DRIVERS {
            if !fits(name, backend, BUDGET) {
                too_big.push(format!("{} / {name}", backend.name()));
            }
            // The smallest multiple of STEP that works, for the record.
            let (mut lo, mut hi) = (0, 8 * BUDGET / STEP);
            while hi - lo > 1 {
                let mid = (lo + hi) / 2;
                if fits(name, backend, mid * STEP) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            println!(
                "{:>8} {name:<40} needs <= {:>4} KiB",
                backend.name(),
                hi * STEP / 1024
            );
        }
    }
    assert!(
        too_big.is_empty(),
        "these overflow a 512 KiB stack: {too_big:?}"
    );
}
