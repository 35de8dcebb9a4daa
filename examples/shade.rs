//! Shades the vertices of a JSON scene and prints their colors as JSON; compares another
//! implementation's colors with the reference; writes random scenes.
//!
//! ```text
//! cargo run --release --example shade -- SCENE.json [--path simd|reference] [-o OUT.json]
//! cargo run --release --example shade -- --compare OTHER.json SCENE.json
//! cargo run --release --all-features --example shade -- --random-scene SEED [--lights N] [--vertices N]
//! ```
//!
//! `--compare` reads another implementation's output for SCENE.json (the output format) and
//! prints the verification report of `gl_lighting::verify`: exit 0 when it passes, 1 on a real
//! mismatch. `--random-scene` (feature `proptest`) writes a random valid scene from
//! `gl_lighting::strategies`, the same for the same seed. The scene and output formats are
//! described in the README. Errors (unreadable file, invalid JSON, invalid GL state, bad
//! arguments) print one line and exit with code 2.

use gl_lighting::scene::{Scene, ShadeOutput};
use gl_lighting::{Backend, ColorOutput, Outputs, Point, PointColumns, Shader, reference, verify};
use glam::Vec4;
use std::io::Write;
use std::process::ExitCode;

const USAGE: &str = "usage: shade SCENE.json [--path simd|reference] [-o OUT.json] | \
                     shade --compare OTHER.json SCENE.json | \
                     shade --random-scene SEED [--lights N] [--vertices N]";

#[derive(Clone, Copy, PartialEq)]
enum Path {
    Simd,
    Reference,
}

enum Command {
    Help,
    Shade {
        scene: String,
        path: Path,
        out: Option<String>,
    },
    Compare {
        other: String,
        scene: String,
    },
    RandomScene {
        seed: u64,
        lights: Option<usize>,
        vertices: usize,
    },
}

fn number<T: std::str::FromStr>(flag: &str, value: Option<String>) -> Result<T, String> {
    let v = value.ok_or_else(|| format!("{flag} needs a value"))?;
    v.parse()
        .map_err(|_| format!("{flag}: `{v}` is not a non-negative integer"))
}

fn parse_args(mut args: impl Iterator<Item = String>) -> Result<Command, String> {
    let (mut files, mut path, mut out) = (Vec::new(), Path::Simd, None);
    let (mut compare, mut seed, mut lights, mut vertices) = (false, None, None, 64);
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
            "--compare" => compare = true,
            "--random-scene" => seed = Some(number("--random-scene", args.next())?),
            "--lights" => lights = Some(number("--lights", args.next())?),
            "--vertices" => vertices = number("--vertices", args.next())?,
            "-h" | "--help" => return Ok(Command::Help),
            s if s.starts_with('-') => return Err(format!("unknown option `{s}`; {USAGE}")),
            s => files.push(s.to_string()),
        }
    }
    match (seed, compare, files.as_slice()) {
        (Some(seed), false, []) => Ok(Command::RandomScene {
            seed,
            lights,
            vertices,
        }),
        (None, true, [other, scene]) => Ok(Command::Compare {
            other: other.clone(),
            scene: scene.clone(),
        }),
        (None, false, [scene]) => Ok(Command::Shade {
            scene: scene.clone(),
            path,
            out,
        }),
        _ => Err(USAGE.into()),
    }
}

/// Shades every vertex through the SIMD slice drivers, all outputs in one pass.
fn shade_simd(scene: &Scene) -> Result<ShadeOutput, String> {
    // An unusable GL_LIGHTING_BACKEND is an error here, not a fallback: the caller asked.
    gl_lighting::Backend::from_env().map_err(|e| e.to_string())?;
    let shader = Shader::new(&scene.state).map_err(|e| e.to_string())?;
    // On stderr, so that the JSON on stdout stays clean. The library says nothing of an
    // unusable GL_LIGHTING_BACKEND (it falls back to the detected backend): this tool does.
    if let Err(e) = Backend::from_env() {
        eprintln!("shade: {e}; using {}", Backend::detect().name());
    }
    eprintln!(
        "shade: backend {} ({})",
        shader.backend().name(),
        shader.backend().instruction_set()
    );
    let n = scene.vertices.len();
    let points: PointColumns = scene.vertices.iter().map(|&v| Point::from(v)).collect();
    let mut streams: [Vec<Vec4>; 6] = Default::default();
    for s in &mut streams {
        s.resize(n, Vec4::ZERO);
    }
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

fn read_scene(path: &str) -> Result<Scene, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    Scene::from_json(&text).map_err(|e| format!("{path}: {e}"))
}

fn shade(
    scene_path: &str,
    path: Path,
    out: Option<&str>,
    stdout: &mut dyn Write,
) -> Result<(), String> {
    let scene = read_scene(scene_path)?;
    let output = match path {
        Path::Simd => shade_simd(&scene)?,
        Path::Reference => shade_reference(&scene),
    };
    let json = output.to_json();
    match out {
        Some(file) => std::fs::write(file, json).map_err(|e| format!("{file}: {e}"))?,
        None => write_out(stdout, &json)?,
    }
    Ok(())
}

fn write_out(stdout: &mut dyn Write, text: &str) -> Result<(), String> {
    stdout
        .write_all(text.as_bytes())
        .map_err(|e| format!("stdout: {e}"))
}

/// Prints the verification report; `Ok(false)` on a real mismatch.
fn compare(other_path: &str, scene_path: &str, stdout: &mut dyn Write) -> Result<bool, String> {
    let scene = read_scene(scene_path)?;
    let text = std::fs::read_to_string(other_path).map_err(|e| format!("{other_path}: {e}"))?;
    let other = ShadeOutput::from_json(&text).map_err(|e| format!("{other_path}: {e}"))?;
    if other.colors.len() != scene.vertices.len() {
        return Err(format!(
            "{other_path}: colors has {} entries, but {scene_path} has {} vertices",
            other.colors.len(),
            scene.vertices.len()
        ));
    }
    let report = verify::compare_shade_output(&scene, &other);
    write_out(stdout, &report.to_string())?;
    Ok(report.passed())
}

#[cfg(feature = "proptest")]
fn random_scene(seed: u64, lights: Option<usize>, vertices: usize) -> Result<String, String> {
    use gl_lighting::strategies::{self, Config};
    let config = match lights {
        Some(n) => Config::default().with_lights(n),
        None => Config::default(),
    };
    let scene = strategies::random_scene(seed, &config, vertices).map_err(|e| e.to_string())?;
    Ok(scene.to_json() + "\n")
}

#[cfg(not(feature = "proptest"))]
fn random_scene(_: u64, _: Option<usize>, _: usize) -> Result<String, String> {
    Err("--random-scene needs the `proptest` feature: cargo run --all-features --example shade -- ...".into())
}

/// Runs the command line; `Ok(false)` is a real mismatch of `--compare`.
fn run(args: impl Iterator<Item = String>, stdout: &mut dyn Write) -> Result<bool, String> {
    match parse_args(args)? {
        // Asked for, so not an error: on stdout, exit 0 (as `render --help`).
        Command::Help => write_out(stdout, &format!("{USAGE}\n")).map(|()| true),
        Command::Shade { scene, path, out } => {
            shade(&scene, path, out.as_deref(), stdout).map(|()| true)
        }
        Command::Compare { other, scene } => compare(&other, &scene, stdout),
        Command::RandomScene {
            seed,
            lights,
            vertices,
        } => {
            write_out(stdout, &random_scene(seed, lights, vertices)?)?;
            Ok(true)
        }
    }
}

/// The exit code: 0 on success, 1 on a real mismatch, 2 on an error (after its message).
fn exit_code(result: &Result<bool, String>) -> u8 {
    match result {
        Ok(true) => 0,
        Ok(false) => 1,
        Err(_) => 2,
    }
}

fn main() -> ExitCode {
    let result = run(std::env::args().skip(1), &mut std::io::stdout().lock());
    if let Err(e) = &result {
        eprintln!("shade: {e}");
    }
    ExitCode::from(exit_code(&result))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run_with(args: &[&str]) -> (Result<bool, String>, String) {
        let mut stdout = Vec::new();
        let result = run(args.iter().map(|a| a.to_string()), &mut stdout);
        (result, String::from_utf8(stdout).expect("UTF-8 output"))
    }

    #[test]
    fn help_is_the_usage_on_stdout_and_exit_code_0() {
        for flag in ["--help", "-h"] {
            let (result, stdout) = run_with(&[flag]);
            assert_eq!(result, Ok(true), "{flag}");
            assert_eq!(exit_code(&result), 0);
            assert_eq!(
                stdout,
                "usage: shade SCENE.json [--path simd|reference] [-o OUT.json] | \
                 shade --compare OTHER.json SCENE.json | \
                 shade --random-scene SEED [--lights N] [--vertices N]\n"
            );
        }
        // Help wins over whatever else is on the line, as with render.
        assert_eq!(run_with(&["scene.json", "--help"]).0, Ok(true));
    }

    #[test]
    fn bad_arguments_are_errors_with_exit_code_2_and_nothing_on_stdout() {
        let (result, stdout) = run_with(&["--path", "gpu", "scene.json"]);
        assert_eq!(
            result,
            Err("--path: unknown path `gpu` (simd or reference)".to_string())
        );
        assert_eq!(exit_code(&result), 2);
        assert_eq!(stdout, "");
        assert_eq!(run_with(&[]).0, Err(USAGE.to_string()));
    }
}
