//! Shades the vertices of a JSON scene and prints their colors as JSON.
//!
//! ```text
//! cargo run --release --example shade -- SCENE.json [--path simd|reference] [-o OUT.json]
//! ```
//!
//! The scene and output formats are described in the README. Errors (unreadable file,
//! invalid JSON, invalid GL state, bad arguments) print one line and exit with code 2.

use gl_lighting::scene::{Scene, ShadeOutput};
use gl_lighting::{AosPoints, ColorOutput, Outputs, Shader, reference};
use glam::Vec4;
use std::process::ExitCode;

const USAGE: &str = "usage: shade SCENE.json [--path simd|reference] [-o OUT.json]";

#[derive(Clone, Copy, PartialEq)]
enum Path {
    Simd,
    Reference,
}

struct Args {
    scene: String,
    path: Path,
    out: Option<String>,
}

fn parse_args(mut args: impl Iterator<Item = String>) -> Result<Args, String> {
    let (mut scene, mut path, mut out) = (None, Path::Simd, None);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--path" => {
                path = match args.next().as_deref() {
                    Some("simd") => Path::Simd,
                    Some("reference") => Path::Reference,
                    Some(p) => {
                        return Err(format!("--path: unknown path `{p}` (simd or reference)"));
                    }
                    None => return Err("--path needs a value (simd or reference)".into()),
                }
            }
            "-o" | "--out" => out = Some(args.next().ok_or("-o needs a file name")?),
            "-h" | "--help" => return Err(USAGE.into()),
            s if s.starts_with('-') => return Err(format!("unknown option `{s}`; {USAGE}")),
            s if scene.is_none() => scene = Some(s.to_string()),
            s => return Err(format!("unexpected argument `{s}`; {USAGE}")),
        }
    }
    Ok(Args {
        scene: scene.ok_or(USAGE)?,
        path,
        out,
    })
}

/// Shades every vertex through the SIMD slice drivers, all outputs in one pass.
fn shade_simd(scene: &Scene) -> Result<ShadeOutput, String> {
    let shader = Shader::new(&scene.state).map_err(|e| e.to_string())?;
    let n = scene.vertices.len();
    let position: Vec<_> = scene.vertices.iter().map(|v| v.position).collect();
    let normal: Vec<_> = scene.vertices.iter().map(|v| v.normal).collect();
    let color: Vec<_> = scene
        .vertices
        .iter()
        .map(|v| v.color.unwrap_or(reference::DEFAULT_COLOR))
        .collect();
    let mut streams: [Vec<Vec4>; 6] = Default::default();
    for s in &mut streams {
        s.resize(n, Vec4::ZERO);
    }
    let points = AosPoints {
        position: &position,
        normal: &normal,
        color: Some(&color),
    };
    {
        let mut outputs = Outputs::new();
        for (which, stream) in ColorOutput::ALL.into_iter().zip(&mut streams) {
            outputs = outputs.with(which, stream.as_mut_slice());
        }
        shader
            .shade(&points, &mut outputs)
            .map_err(|e| e.to_string())?;
    }
    let arrays = |v: &[Vec4]| v.iter().map(|c| c.to_array()).collect::<Vec<_>>();
    let light_model = &scene.state.light_model;
    let separate = light_model.separate_specular();
    let two_side = light_model.two_side;
    Ok(ShadeOutput {
        colors: arrays(&streams[0]),
        primary: separate.then(|| arrays(&streams[1])),
        secondary: separate.then(|| arrays(&streams[2])),
        back_colors: two_side.then(|| arrays(&streams[3])),
        back_primary: (two_side && separate).then(|| arrays(&streams[4])),
        back_secondary: (two_side && separate).then(|| arrays(&streams[5])),
    })
}

/// Shades every vertex with the scalar reference path, one at a time.
fn shade_reference(scene: &Scene) -> ShadeOutput {
    let shaded: Vec<_> = scene
        .vertices
        .iter()
        .map(|v| {
            let color = v.color.unwrap_or(reference::DEFAULT_COLOR);
            reference::shade_colored(&scene.state, v.position, v.normal, color)
        })
        .collect();
    ShadeOutput::from_shaded(&scene.state, &shaded)
}

fn run() -> Result<(), String> {
    let args = parse_args(std::env::args().skip(1))?;
    let text = std::fs::read_to_string(&args.scene).map_err(|e| format!("{}: {e}", args.scene))?;
    let scene = Scene::from_json(&text).map_err(|e| format!("{}: {e}", args.scene))?;
    let output = match args.path {
        Path::Simd => shade_simd(&scene)?,
        Path::Reference => shade_reference(&scene),
    };
    let json = output.to_json();
    match &args.out {
        Some(path) => std::fs::write(path, json).map_err(|e| format!("{path}: {e}"))?,
        None => print!("{json}"),
    }
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("shade: {e}");
            ExitCode::from(2)
        }
    }
}
