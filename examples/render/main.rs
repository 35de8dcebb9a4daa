//! Renders the OpenGL Programming Guide's lighting plates with the crate and writes a PNG.
//!
//! ```text
//! cargo run --release --example render -- [--scene NAME] [--size WxH]
//!                                         [--path reference|simd] [--out FILE]
//! ```
//!
//! Scenes: `material` (the default: the Red Book's `material.c` plate), `spot`, `two-sided`,
//! `separate-specular`. The image is RGBA8, written as the lighting equation outputs it:
//! no gamma conversion, as OpenGL writes an 8-bit framebuffer.
//!
//! Besides the image, it prints the throughput of the lighting stage on both paths, measured
//! in the same run on the same hits: only the shading (the lighting equation and the RGBA8
//! conversion of every hit pixel) is timed, not the ray casting, the texturing or the PNG
//! encoding.

mod plates;

use plates::{Cast, Colors, Path, Plate};
use std::ffi::OsString;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

const USAGE: &str = "usage: render [--scene material|spot|two-sided|separate-specular] \
                     [--size WxH] [--path reference|simd] [--out FILE]";

/// The largest width or height accepted by `--size`.
const MAX_SIDE: u32 = 4096;

struct Args {
    plate: Plate,
    width: u32,
    height: u32,
    path: Path,
    out: PathBuf,
}

/// Parses the command line; `Ok(None)` asks for the usage message.
fn parse_args(args: impl Iterator<Item = OsString>) -> Result<Option<Args>, String> {
    let mut args = args.map(|a| {
        a.into_string()
            .map_err(|a| format!("argument {a:?} is not valid UTF-8"))
    });
    let (width, height) = plates::DEFAULT_SIZE;
    let mut parsed = Args {
        plate: Plate::Material,
        width,
        height,
        path: Path::Simd,
        out: PathBuf::from("render.png"),
    };
    while let Some(flag) = args.next() {
        let flag = flag?;
        if flag == "--help" || flag == "-h" {
            return Ok(None);
        }
        let mut value = || {
            args.next()
                .unwrap_or_else(|| Err(format!("{flag} needs a value")))
        };
        match flag.as_str() {
            "--scene" => {
                let name = value()?;
                parsed.plate = Plate::from_name(&name).ok_or_else(|| {
                    let names: Vec<&str> = Plate::ALL.iter().map(|p| p.name()).collect();
                    format!(
                        "unknown scene {name:?}; the scenes are {}",
                        names.join(", ")
                    )
                })?;
            }
            "--size" => (parsed.width, parsed.height) = parse_size(&value()?)?,
            "--path" => {
                let name = value()?;
                parsed.path = Path::from_name(&name)
                    .ok_or_else(|| format!("unknown path {name:?}; use reference or simd"))?;
            }
            "--out" => parsed.out = PathBuf::from(value()?),
            _ => return Err(format!("unknown argument {flag:?}")),
        }
    }
    Ok(Some(parsed))
}

/// `WxH`, both in 1 ..= MAX_SIDE.
fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("--size {s:?} is not WxH with W and H in 1..={MAX_SIDE}, e.g. 600x450");
    let (w, h) = s.split_once('x').ok_or_else(bad)?;
    let side = |v: &str| match v.parse::<u32>() {
        Ok(n) if (1..=MAX_SIDE).contains(&n) => Ok(n),
        _ => Err(bad()),
    };
    Ok((side(w)?, side(h)?))
}

/// Runs `f` at least 5 times and for at least half a second; returns the fastest run and
/// the number of runs. The fastest run is the one least disturbed by other processes.
fn fastest<E>(mut f: impl FnMut() -> Result<(), E>) -> Result<(Duration, usize), E> {
    let started = Instant::now();
    let mut best = Duration::MAX;
    let mut runs = 0;
    while runs < 5 || started.elapsed() < Duration::from_millis(500) {
        let t = Instant::now();
        f()?;
        best = best.min(t.elapsed());
        runs += 1;
    }
    Ok((best, runs))
}

fn write_png(image: &plates::Image, out: &std::path::Path) -> Result<(), png::EncodingError> {
    let mut encoder = png::Encoder::new(
        BufWriter::new(File::create(out)?),
        image.width,
        image.height,
    );
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    // No gAMA or sRGB chunk: the values are the framebuffer's, unconverted.
    let mut writer = encoder.write_header()?;
    writer.write_image_data(image.pixels.as_flattened())?;
    writer.finish()
}

fn megapixels_per_second(pixels: usize, time: Duration) -> f64 {
    pixels as f64 / time.as_secs_f64() / 1e6
}

fn run(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let cast: Cast = plates::cast(args.plate, args.width, args.height);
    let shaders = cast.shaders()?;
    let mut simd = Colors::new(&cast);
    let mut reference = Colors::new(&cast);
    let (simd_time, simd_runs) = fastest(|| plates::shade_simd(&cast, &shaders, &mut simd))?;
    let (reference_time, reference_runs) = fastest(|| {
        plates::shade_reference(&cast, &mut reference);
        Ok::<(), std::convert::Infallible>(())
    })?;

    let simd_image = plates::compose(&cast, &simd);
    let reference_image = plates::compose(&cast, &reference);
    let image = match args.path {
        Path::Simd => &simd_image,
        Path::Reference => &reference_image,
    };
    write_png(image, &args.out).map_err(|e| format!("cannot write {}: {e}", args.out.display()))?;
    let shown = std::fs::canonicalize(&args.out).unwrap_or_else(|_| args.out.clone());
    // writeln! rather than println!, so that a closed pipe is an error and not a panic.
    let mut stdout = std::io::stdout().lock();
    writeln!(
        stdout,
        "wrote {} ({}x{}, scene {}, {} path)",
        shown.display(),
        args.width,
        args.height,
        args.plate.name(),
        args.path.name()
    )?;

    let lit = cast.lit_pixels();
    writeln!(
        stdout,
        "shading throughput, {lit} lit pixels in {} point sets (timed: lighting equation + RGBA8 \
         conversion; not ray casting, texturing or PNG encoding; fastest run):",
        cast.sets.len()
    )?;
    let rows = [
        (
            format!(
                "simd ({}, {})",
                gl_lighting::Backend::selected().name(),
                gl_lighting::instruction_set()
            ),
            simd_time,
            simd_runs,
        ),
        ("reference".to_string(), reference_time, reference_runs),
    ];
    for (label, time, runs) in rows {
        writeln!(
            stdout,
            "  {:<16} {:8.2} Mpixel/s  ({:.3} ms, {runs} runs)",
            format!("{label}:"),
            megapixels_per_second(lit, time),
            time.as_secs_f64() * 1e3
        )?;
    }
    let (differ, max) = simd_image
        .pixels
        .iter()
        .zip(&reference_image.pixels)
        .filter(|(a, b)| a != b)
        .fold((0, 0), |(n, max), (a, b)| {
            let d = (0..4).map(|c| a[c].abs_diff(b[c])).max().unwrap_or(0);
            (n + 1, max.max(d))
        });
    writeln!(
        stdout,
        "  paths differ in {differ} of {lit} lit pixels, by at most {max}/255"
    )?;
    Ok(())
}

fn main() -> ExitCode {
    let args = match parse_args(std::env::args_os().skip(1)) {
        Ok(Some(args)) => args,
        Ok(None) => {
            let _ = writeln!(std::io::stdout(), "{USAGE}");
            return ExitCode::SUCCESS;
        }
        Err(message) => {
            let _ = writeln!(std::io::stderr(), "render: {message}");
            return ExitCode::from(2);
        }
    };
    // An unusable GL_LIGHTING_BACKEND is an error here, not a fallback: the caller asked.
    if let Err(e) = gl_lighting::Backend::from_env() {
        let _ = writeln!(std::io::stderr(), "render: {e}");
        return ExitCode::from(2);
    }
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let _ = writeln!(std::io::stderr(), "render: {e}");
            ExitCode::FAILURE
        }
    }
}
