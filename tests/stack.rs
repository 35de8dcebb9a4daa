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
#[path = "common/drivers.rs"]
mod drivers;

use std::process::Command;

use drivers::{Inputs, Targets};
use gl_lighting::scenarios::ScenarioFile;
use gl_lighting::{Backend, ColorMaterial, ColorMaterialMode, Face, LightingState, Shader};

/// The budget every driver must fit, whatever the build.
const BUDGET: usize = 512 * 1024;
/// The search's resolution.
const STEP: usize = 16 * 1024;
/// Whole 16-point groups, a partial group and a partial batch.
const N: usize = 1003;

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
    // Not a driver: the probe's check that an overflow is detected.
    if name == "1 MiB on the stack" {
        one_mib_on_the_stack();
        return;
    }
    let inputs = Inputs::bench(N);
    let mut targets = Targets::new(N);
    let mut streams = drivers::streams(N);
    let mut outputs = drivers::every_output(&mut streams);
    drivers::run(shader, name, &inputs, &mut targets, &mut outputs).expect("equal lengths");
    drop(outputs);
    std::hint::black_box((&targets.vec4s, &targets.rgba8, &streams));
}

// Not inlined: its array would otherwise be in `run`'s frame for every driver.
#[inline(never)]
fn one_mib_on_the_stack() {
    let big = std::hint::black_box([1u8; 1 << 20]);
    assert_eq!(std::hint::black_box(&big)[12345], 1);
}

/// Whether driver `name` on `backend` runs on a thread with a `bytes` stack, in a child
/// process (an overflow aborts it).
fn fits(name: &str, backend: Backend, bytes: usize) -> bool {
    Command::new(std::env::current_exe().expect("the test binary's path"))
        .args(["--exact", "stack_probe", "--nocapture", "--test-threads=1"])
        .env("STACK_PROBE", format!("{}|{name}|{bytes}", backend.name()))
        .output()
        .expect("the test binary runs again")
        .status
        .success()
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
        for name in drivers::drivers() {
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
