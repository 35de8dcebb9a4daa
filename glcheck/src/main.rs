//! `glcheck`: runs scenes through a real OpenGL implementation, Mesa's software drivers
//! through OSMesa, and judges the lit colors with `gl_lighting::verify`, as
//! `shade --compare` does.
//!
//! ```text
//! glcheck scene SCENE.json [-o OUT.json] [--driver llvmpipe|softpipe]
//! glcheck random SEED [--lights N] [--vertices N] [--driver D] [--save SCENE.json] [-o OUT.json]
//! glcheck campaign [--scenes N] [--seed S] [--vertices N] [--drivers llvmpipe,softpipe]
//! glcheck campaign-driver [--scenes N] [--seed S] [--vertices N] [--dump 1]
//! glcheck bench [--n N] [--driver D] [--repeat R]
//! glcheck shader VERTEX.glsl [--mapping MAP.json] [--scenes N] [--seed S] [--vertices N] [--driver D]
//! glcheck shader VERTEX.glsl [--mapping MAP.json] scene SCENE.json|random SEED [-o OUT.json] [--driver D]
//! ```
//!
//! `scene` and `random` draw every vertex through fixed-function lighting (see `draw.rs`
//! for the method), write the colors in the crate's output format (`-o`) and print the
//! verification report: exit 0 on pass, 1 on a real mismatch, 2 on an error (OSMesa missing
//! included). `campaign` runs many random scenes on each driver, each in a child process
//! (the driver is chosen when the library loads), and prints every systematic deviation
//! with a minimal scene that reproduces it; `campaign-driver` is one such child, on the
//! driver `GALLIUM_DRIVER` names (`--dump 1` prints every vertex no class explains). `bench`
//! times Mesa's fixed-function lighting on the benchmark scenarios. `shader` judges a user's
//! fixed-function emulation shader the same way (`shader.rs`). The FFI is in `gl.rs` (the
//! loader) and the GL calls of `draw.rs`, `shader.rs` and `bench.rs`.

mod bench;
mod boundary;
mod campaign;
mod draw;
mod gl;
mod shader;

use gl_lighting::scene::Scene;
use gl_lighting::strategies::{self, Config};
use gl_lighting::verify;
use std::process::ExitCode;

pub const USAGE: &str = "usage: glcheck scene SCENE.json [-o OUT.json] [--driver D] | \
    glcheck random SEED [--lights N] [--vertices N] [--save SCENE.json] [-o OUT.json] [--driver D] | \
    glcheck campaign [--scenes N] [--seed S] [--vertices N] [--drivers llvmpipe,softpipe] | \
    glcheck bench [--n N] [--repeat R] [--driver D] | \
    glcheck shader VERTEX.glsl [--mapping MAP.json] [--scenes N] [--seed S] [--vertices N] [--driver D] | \
    glcheck shader VERTEX.glsl [--mapping MAP.json] scene SCENE.json|random SEED [-o OUT.json] [--driver D]";

/// Parsed `--flag value` options and positional arguments.
pub struct Args {
    pub positional: Vec<String>,
    pub options: Vec<(String, String)>,
}

impl Args {
    fn parse(args: impl Iterator<Item = String>) -> Result<Self, String> {
        let mut a = Args {
            positional: Vec::new(),
            options: Vec::new(),
        };
        let mut args = args.peekable();
        while let Some(s) = args.next() {
            if let Some(flag) = s.strip_prefix("--").or_else(|| s.strip_prefix('-')) {
                let v = args.next().ok_or_else(|| format!("{s} needs a value"))?;
                a.options.push((flag.to_string(), v));
            } else {
                a.positional.push(s);
            }
        }
        Ok(a)
    }

    /// The last value of `--name` (or `-name`).
    pub fn get(&self, name: &str) -> Option<&str> {
        self.options
            .iter()
            .rev()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }

    /// `--name` as a number, or `default`.
    pub fn number<T: std::str::FromStr>(&self, name: &str, default: T) -> Result<T, String> {
        match self.get(name) {
            None => Ok(default),
            Some(v) => v
                .parse()
                .map_err(|_| format!("--{name}: `{v}` is not a non-negative integer")),
        }
    }

    pub fn check_known(&self, known: &[&str]) -> Result<(), String> {
        match self
            .options
            .iter()
            .find(|(k, _)| !known.contains(&k.as_str()))
        {
            Some((k, _)) => Err(format!("unknown option --{k}; {USAGE}")),
            None => Ok(()),
        }
    }
}

/// Selects the Gallium driver for this process. Mesa reads `GALLIUM_DRIVER` when the
/// library loads, so this must run before [`draw::Renderer::new`].
pub fn select_driver(driver: Option<&str>) -> Result<(), String> {
    if let Some(d) = driver {
        if !matches!(d, "llvmpipe" | "softpipe") {
            return Err(format!("--driver: `{d}` is not llvmpipe or softpipe"));
        }
        // SAFETY: called from main before any other thread exists and before Mesa is
        // loaded, so nothing reads the environment concurrently.
        unsafe { std::env::set_var("GALLIUM_DRIVER", d) };
    }
    Ok(())
}

pub fn read_scene(path: &str) -> Result<Scene, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    Scene::from_json(&text).map_err(|e| format!("{path}: {e}"))
}

/// Renders `scene`, writes the output (`out`), prints the report; `Ok(false)` on a real
/// mismatch.
fn check_scene(scene: &Scene, out: Option<&str>) -> Result<bool, String> {
    let renderer = draw::Renderer::new()?;
    eprintln!("glcheck: {}", renderer.describe());
    let rendered = renderer.render(scene, true)?;
    if let Some(path) = out {
        std::fs::write(path, rendered.output.to_json()).map_err(|e| format!("{path}: {e}"))?;
    }
    print_method_check(&rendered);
    let report = verify::compare_shade_output(scene, &rendered.output);
    print!("{report}");
    Ok(report.passed() && rendered.method_mismatches.is_empty())
}

fn print_method_check(rendered: &draw::Rendered) {
    if rendered.method_mismatches.is_empty() {
        println!(
            "method check: {} values read two ways agree bit for bit",
            rendered.method_values
        );
    } else {
        println!(
            "method check FAILED: {} of {} values differ between two readings",
            rendered.method_mismatches.len(),
            rendered.method_values
        );
        for m in rendered.method_mismatches.iter().take(10) {
            println!("  {m}");
        }
    }
}

/// The random scene of `seed`, as `shade --random-scene SEED --lights N --vertices N` writes
/// it.
pub fn random_scene(seed: u64, lights: Option<usize>, vertices: usize) -> Result<Scene, String> {
    let config = match lights {
        Some(n) => Config::default().with_lights(n),
        None => Config::default(),
    };
    strategies::random_scene(seed, &config, vertices).map_err(|e| e.to_string())
}

fn run(args: Args) -> Result<bool, String> {
    let command = args.positional.first().map(String::as_str);
    match command {
        Some("scene") => {
            args.check_known(&["o", "out", "driver"])?;
            let [_, path] = args.positional.as_slice() else {
                return Err(USAGE.into());
            };
            select_driver(args.get("driver"))?;
            let scene = read_scene(path)?;
            check_scene(&scene, args.get("o").or(args.get("out")))
        }
        Some("random") => {
            args.check_known(&["lights", "vertices", "driver", "save", "o", "out"])?;
            let [_, seed] = args.positional.as_slice() else {
                return Err(USAGE.into());
            };
            let seed: u64 = seed
                .parse()
                .map_err(|_| format!("random: `{seed}` is not a seed"))?;
            select_driver(args.get("driver"))?;
            let lights = match args.get("lights") {
                Some(_) => Some(args.number("lights", 0)?),
                None => None,
            };
            let scene = random_scene(seed, lights, args.number("vertices", 64)?)?;
            if let Some(path) = args.get("save") {
                std::fs::write(path, scene.to_json() + "\n").map_err(|e| format!("{path}: {e}"))?;
            }
            check_scene(&scene, args.get("o").or(args.get("out")))
        }
        Some("campaign") => campaign::main(&args),
        Some("campaign-driver") => campaign::driver_main(&args),
        Some("bench") => bench::main(&args),
        Some("shader") => shader::main(&args),
        Some("help") | None => {
            println!("{USAGE}");
            Ok(true)
        }
        Some(c) => Err(format!("unknown command `{c}`; {USAGE}")),
    }
}

fn main() -> ExitCode {
    let result = Args::parse(std::env::args().skip(1)).and_then(run);
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("glcheck: {e}");
            ExitCode::from(2)
        }
    }
}
