//! Compares the colors printed by the C example (`interleaved --dump`) with the Rust
//! reference under the crate's verify rules, for the state the C program builds. Exit
//! status 0 when every value agrees.
//!
//! `cargo run -p gl-lighting-capi --example compare_c_output -- FILE`

use gl_lighting::glam::{Vec3, Vec4};
use gl_lighting::verify::compare_colors;
use gl_lighting::{AosPoints, ColorOutput, Light, LightingState, Material};
use std::process::ExitCode;

/// The state of `capi/examples/interleaved.c`: light 0 at its defaults, the default light
/// model, an orange diffuse, a dim specular, shininess 2.
fn c_example_state() -> LightingState {
    let mut state = LightingState::with_lights([Light::light0()]);
    state.material = Material {
        diffuse: Vec4::new(0.8, 0.6, 0.4, 1.0),
        specular: Vec4::new(0.25, 0.25, 0.25, 1.0),
        shininess: 2.0,
        ..Material::default()
    };
    state
}

fn main() -> ExitCode {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: compare_c_output FILE (the output of `interleaved --dump`)");
        return ExitCode::from(2);
    };
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("{path}: {e}");
            return ExitCode::from(2);
        }
    };
    let (mut positions, mut normals, mut colors) = (Vec::new(), Vec::new(), Vec::new());
    // The first line is the C program's summary; every other line is one vertex.
    for (i, line) in text.lines().enumerate().skip(1) {
        let values: Result<Vec<f32>, _> = line.split_whitespace().map(str::parse).collect();
        match values.as_deref() {
            Ok([px, py, pz, nx, ny, nz, r, g, b, a]) => {
                positions.push(Vec3::new(*px, *py, *pz));
                normals.push(Vec3::new(*nx, *ny, *nz));
                colors.push(Vec4::new(*r, *g, *b, *a));
            }
            _ => {
                eprintln!("{path}:{}: not 10 numbers: {line}", i + 1);
                return ExitCode::from(2);
            }
        }
    }
    if positions.is_empty() {
        eprintln!("{path}: no vertices (run the C example with --dump)");
        return ExitCode::from(2);
    }
    let points = AosPoints {
        position: &positions,
        normal: &normals,
        color: None,
    };
    let report = compare_colors(
        &c_example_state(),
        &points,
        &[(ColorOutput::Color, &colors)],
    );
    print!("C example against the Rust reference: {report}");
    if report.passed() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
