//! Measures points per second against the number of lights, for the reference path and the
//! SoA SIMD driver, and draws it as an SVG.
//!
//! ```text
//! RUSTFLAGS="-C target-cpu=native" cargo run --release --example plot_lights -- [--out FILE.svg]
//! ```
//!
//! The plot goes to `lights.svg` in the build's output directory (`target/release/` for the
//! command above), so that a run never overwrites the committed `docs/lights.svg`; pass
//! `--out docs/lights.svg` to replace that one.
//!
//! The lights are the first k lights of the `spot8` benchmark scenario (spotlights with
//! attenuation, local viewer) and of `dir8` (directional lights, infinite viewer), k = 0..8,
//! on the first 4096 points of the benchmark generator. Each figure is the best of 7 timed
//! runs of at least 50 ms each, so a busy machine lowers it less.

use gl_lighting::scenarios::ScenarioFile;
use gl_lighting::{LightingState, Shader, SoaColorsMut, instruction_set, reference};
use glam::Vec3;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

const USAGE: &str = "usage: plot_lights [--out FILE.svg]";

const N: usize = 4096;

/// Points per second of `f` shading N points per call: the best of 7 runs.
fn rate(mut f: impl FnMut()) -> f64 {
    (0..7)
        .map(|_| {
            let start = Instant::now();
            let mut calls = 0u32;
            while start.elapsed().as_secs_f64() < 0.05 {
                f();
                calls += 1;
            }
            f64::from(calls) * N as f64 / start.elapsed().as_secs_f64()
        })
        .fold(0.0, f64::max)
}

/// (reference, soa) points per second for each light count 0..=8 of `scenario`.
fn measure(file: &ScenarioFile, scenario: &str) -> Vec<(f64, f64)> {
    let full = &file
        .scenario(scenario)
        .expect("the scenario is in the file")
        .state;
    let vertices = file.generator.vertices(N);
    let soa = file.generator.soa(N);
    let (mut r, mut g, mut b, mut a) = (vec![0.0; N], vec![0.0; N], vec![0.0; N], vec![0.0; N]);
    (0..=full.lights.len())
        .map(|k| {
            let state = LightingState {
                lights: full.lights[..k].to_vec(),
                ..full.clone()
            };
            let shader = Shader::new(&state).expect("a benchmark state is valid");
            let mut out = vec![glam::Vec4::ZERO; N];
            let reference = rate(|| {
                for (o, v) in out.iter_mut().zip(&vertices) {
                    let lit =
                        reference::shade(&state, Vec3::from(v.position), Vec3::from(v.normal));
                    *o = lit.front.color;
                }
                std::hint::black_box(&out);
            });
            let simd = rate(|| {
                let mut target = SoaColorsMut {
                    r: &mut r,
                    g: &mut g,
                    b: &mut b,
                    a: &mut a,
                };
                shader
                    .shade(&soa.points(), &mut target)
                    .expect("lengths match");
                std::hint::black_box(&r);
            });
            println!("{scenario} {k} lights: reference {reference:.3e} soa {simd:.3e} points/s");
            (reference, simd)
        })
        .collect()
}

/// A log-scale line chart of the four series.
fn svg(series: &[(&str, &str, Vec<f64>)]) -> String {
    let (w, h, left, bottom, top, right) = (640.0, 400.0, 70.0, 50.0, 40.0, 150.0);
    let (lo, hi) = (6.0f64, 10.0f64); // 1e6 .. 1e10 points/s
    let x = |k: usize| left + (w - left - right) * k as f64 / 8.0;
    let y = |v: f64| h - bottom - (h - bottom - top) * ((v.log10() - lo) / (hi - lo));
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" \
         font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" \
         fill=\"white\"/>\n<text x=\"{left}\" y=\"22\" font-size=\"14\">gl-lighting: points/s \
         against lights ({}, 4096 points)</text>\n",
        instruction_set()
    );
    for e in 6..=10 {
        let yy = y(10f64.powi(e));
        s += &format!(
            "<line x1=\"{left}\" y1=\"{yy}\" x2=\"{}\" y2=\"{yy}\" stroke=\"#ddd\"/>\
             <text x=\"{}\" y=\"{}\" text-anchor=\"end\">1e{e}</text>\n",
            w - right,
            left - 6.0,
            yy + 4.0
        );
    }
    for k in 0..=8 {
        s += &format!(
            "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{k}</text>\n",
            x(k),
            h - bottom + 18.0
        );
    }
    s += &format!(
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">lights</text>\n",
        (left + w - right) / 2.0,
        h - 12.0
    );
    for (i, (name, color, values)) in series.iter().enumerate() {
        let points: Vec<String> = values
            .iter()
            .enumerate()
            .map(|(k, &v)| format!("{:.1},{:.1}", x(k), y(v)))
            .collect();
        s += &format!(
            "<polyline fill=\"none\" stroke=\"{color}\" stroke-width=\"2\" points=\"{}\"/>\n\
             <text x=\"{}\" y=\"{}\" fill=\"{color}\">{name}</text>\n",
            points.join(" "),
            w - right + 10.0,
            top + 20.0 + 18.0 * i as f64
        );
    }
    s + "</svg>\n"
}

/// The output file: `--out FILE`, else `lights.svg` in the directory of the build's output,
/// found from the executable (`<target>/<profile>/examples/plot_lights`); `Ok(None)` asks
/// for the usage message.
fn parse_args(
    mut args: impl Iterator<Item = String>,
    exe: Option<&Path>,
) -> Result<Option<PathBuf>, String> {
    let mut out = None;
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "-h" | "--help" => return Ok(None),
            "-o" | "--out" => {
                out = Some(PathBuf::from(args.next().ok_or("--out needs a file name")?));
            }
            other => return Err(format!("unexpected argument `{other}`; {USAGE}")),
        }
    }
    match out {
        Some(out) => Ok(Some(out)),
        None => exe
            .and_then(Path::parent)
            .and_then(Path::parent)
            .map(|profile_dir| Some(profile_dir.join("lights.svg")))
            .ok_or_else(|| "cannot find the build's output directory: give --out FILE".into()),
    }
}

fn main() -> ExitCode {
    let exe = std::env::current_exe().ok();
    let out = match parse_args(std::env::args().skip(1), exe.as_deref()) {
        Ok(Some(out)) => out,
        Ok(None) => {
            println!("{USAGE}");
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!("plot_lights: {e}");
            return ExitCode::from(2);
        }
    };
    let file = ScenarioFile::benchmark();
    let spot = measure(&file, "spot8");
    let dir = measure(&file, "dir8");
    let column = |m: &[(f64, f64)], simd: bool| -> Vec<f64> {
        m.iter().map(|&(r, s)| if simd { s } else { r }).collect()
    };
    let chart = svg(&[
        ("soa, dir8 lights", "#1f77b4", column(&dir, true)),
        ("soa, spot8 lights", "#ff7f0e", column(&spot, true)),
        ("reference, dir8", "#2ca02c", column(&dir, false)),
        ("reference, spot8", "#d62728", column(&spot, false)),
    ]);
    match std::fs::write(&out, chart) {
        Ok(()) => {
            println!("wrote {}", out.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("plot_lights: {}: {e}", out.display());
            ExitCode::from(2)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(args: &[&str]) -> Result<Option<PathBuf>, String> {
        let exe = Path::new("target/release/examples/plot_lights");
        parse_args(args.iter().map(|a| a.to_string()), Some(exe))
    }

    #[test]
    fn the_plot_goes_to_the_build_directory_unless_told_otherwise() {
        assert_eq!(
            parse(&[]),
            Ok(Some(PathBuf::from("target/release/lights.svg")))
        );
        assert_eq!(
            parse(&["--out", "docs/lights.svg"]),
            Ok(Some(PathBuf::from("docs/lights.svg")))
        );
        assert_eq!(parse(&["-h"]), Ok(None));
        assert_eq!(
            parse(&["docs/lights.svg"]),
            Err(
                "unexpected argument `docs/lights.svg`; usage: plot_lights [--out FILE.svg]".into()
            )
        );
        assert_eq!(parse(&["--out"]), Err("--out needs a file name".into()));
        assert_eq!(
            parse_args(std::iter::empty(), None),
            Err("cannot find the build's output directory: give --out FILE".into())
        );
    }
}
