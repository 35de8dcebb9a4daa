//! The slice drivers: every input layout (SoA, AoS with and without colors, interleaved
//! `[Vertex]`) and every output (`[Vec4]`, `SoaColorsMut`, RGBA8, `Outputs` with several
//! `ColorOutput`s), at every length from 0 to 40, so every tail length 0..8 is covered
//! several times.
//!
//! - Every value is within `gl_lighting::verify`'s tolerance of the reference path,
//!   called point by point.
//! - RGBA8 equals `rgba8(reference color)`, except that a difference of one step is allowed
//!   where the reference's tolerance interval straddles a rounding boundary
//!   (c · 255 + 0.5 an integer): there a correct float value may round either way.
//! - A point's colors do not depend on where it sits in the slice: they are bitwise equal
//!   to shading it alone (which puts it in lane 0 of a batch padded with 7 other points).
//! - Mismatched lengths return `ShadeError::LengthMismatch` naming the slice, and write
//!   nothing.
//!
//! States and points come from `gl_lighting::strategies` with a fixed seed, so the file
//! is deterministic; the special points (at a light, grazing, ...) are included.

#![cfg(feature = "proptest")]

mod common;

use common::{Columns, SOA_NAMES, bits};
use gl_lighting::strategies::{self, Config};
use gl_lighting::verify::{self, Point, Verdict};
use gl_lighting::{
    AosPoints, ColorFormat, ColorMaterial, ColorMaterialMode, ColorOutput, Face, LightingState,
    Outputs, RawStream, ShadeError, Shader, SoaColorsMut, SoaPoints, StridedColors, StridedPoints,
    Target, Vertex, rgba8,
};
use glam::{Vec3, Vec3A, Vec4};
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::TestRunner;

const MAX_LENGTH: usize = 40;

fn generate<T>(runner: &mut TestRunner, strategy: impl Strategy<Value = T>) -> T {
    strategy
        .new_tree(runner)
        .expect("the strategies never reject")
        .current()
}

/// Random states, then the same states with the features the drivers must route forced
/// on: per-point colors (color material on both faces), two-sided lighting with separate
/// specular (six distinct outputs), and no clamping.
fn states(runner: &mut TestRunner) -> Vec<LightingState> {
    let mut states: Vec<LightingState> = (0..4)
        .map(|_| generate(runner, strategies::lighting_state(&Config::default())))
        .collect();
    let mut s = generate(runner, strategies::lighting_state(&Config::default()));
    s.color_material = Some(ColorMaterial {
        face: Face::FrontAndBack,
        mode: ColorMaterialMode::AmbientAndDiffuse,
    });
    s.light_model.two_side = true;
    s.light_model.color_control = gl_lighting::ColorControl::SeparateSpecularColor;
    states.push(s.clone());
    s.clamp_vertex_color = false;
    states.push(s);
    for s in &states {
        assert_eq!(s.validate(), Ok(()));
    }
    states
}

/// Input slices of one point set, in every layout.
struct Input {
    points: Vec<Point>,
    position: Vec<Vec3>,
    normal: Vec<Vec3>,
    /// The same positions and normals as `Vec3A`.
    position_a: Vec<Vec3A>,
    normal_a: Vec<Vec3A>,
    color: Vec<Vec4>,
    vertices: Vec<Vertex>,
    soa: [Vec<f32>; 10],
}

impl Input {
    fn new(points: Vec<Point>) -> Self {
        let Columns {
            position,
            normal,
            color,
        } = Columns::new(&points);
        let vertices = points
            .iter()
            .map(|p| Vertex {
                position: p.position.to_array(),
                normal: p.normal.to_array(),
            })
            .collect();
        let column = |f: &dyn Fn(&Point) -> f32| points.iter().map(f).collect::<Vec<f32>>();
        let soa = [
            column(&|p| p.position.x),
            column(&|p| p.position.y),
            column(&|p| p.position.z),
            column(&|p| p.normal.x),
            column(&|p| p.normal.y),
            column(&|p| p.normal.z),
            column(&|p| p.color.x),
            column(&|p| p.color.y),
            column(&|p| p.color.z),
            column(&|p| p.color.w),
        ];
        Self {
            points,
            position_a: position.iter().copied().map(Vec3A::from).collect(),
            normal_a: normal.iter().copied().map(Vec3A::from).collect(),
            position,
            normal,
            color,
            vertices,
            soa,
        }
    }

    fn aos(&self, with_color: bool) -> AosPoints<'_> {
        AosPoints {
            position: &self.position,
            normal: &self.normal,
            color: with_color.then_some(self.color.as_slice()),
        }
    }

    fn aos_a(&self, with_color: bool) -> AosPoints<'_, Vec3A> {
        AosPoints {
            position: &self.position_a,
            normal: &self.normal_a,
            color: with_color.then_some(self.color.as_slice()),
        }
    }

    fn soa(&self) -> SoaPoints<'_> {
        let s = &self.soa;
        SoaPoints {
            position: [&s[0], &s[1], &s[2]],
            normal: [&s[3], &s[4], &s[5]],
            color: Some([&s[6], &s[7], &s[8], &s[9]]),
        }
    }

    /// Point `i` alone, as a one-point input.
    fn single(&self, i: usize) -> Input {
        Input::new(vec![self.points[i]])
    }
}

/// Structure-of-arrays color storage.
#[derive(Clone, Debug, PartialEq)]
struct SoaColors([Vec<f32>; 4]);

impl SoaColors {
    fn new(n: usize, fill: f32) -> Self {
        Self([vec![fill; n], vec![fill; n], vec![fill; n], vec![fill; n]])
    }

    fn target(&mut self) -> SoaColorsMut<'_> {
        let [r, g, b, a] = &mut self.0;
        SoaColorsMut { r, g, b, a }
    }

    fn to_vec4(&self) -> Vec<Vec4> {
        let [r, g, b, a] = &self.0;
        (0..r.len())
            .map(|i| Vec4::new(r[i], g[i], b[i], a[i]))
            .collect()
    }
}

/// Asserts every value of `outputs` within the tolerance of the reference (steps
/// accepted), naming the driver.
fn assert_matches_reference(
    state: &LightingState,
    points: &AosPoints<'_>,
    outputs: &[(ColorOutput, &[Vec4])],
    driver: &str,
) {
    let checks =
        verify::check_colors(state, points, outputs).unwrap_or_else(|e| panic!("{driver}: {e}"));
    assert_eq!(checks.len(), points.position.len() * outputs.len() * 4);
    if let Some(bad) = checks.iter().find(|c| c.verdict == Verdict::Outside) {
        panic!("{driver}, {} points: {bad}", points.position.len());
    }
}

/// Asserts the RGBA8 colors equal `rgba8` of the reference, or lie within the rounding of
/// the reference's tolerance interval: `rgba8` is monotone, so the bytes of the interval's
/// ends bracket every correct value. For a plain-tolerance value (bound < 1/255) that
/// allows a difference of 1 exactly where the interval straddles a rounding boundary.
/// Values accepted at a step (the f_i gate, the spot cone) may legitimately be far from the
/// reference; they must match the same kernel's float output instead. `floats` are that
/// output, from the same shader.
fn assert_rgba8_matches(
    state: &LightingState,
    points: &AosPoints<'_>,
    output: ColorOutput,
    floats: &[Vec4],
    bytes: &[[u8; 4]],
) -> usize {
    let checks = verify::check_colors(state, points, &[(output, floats)]).expect("same shapes");
    let byte = |v: f32| rgba8(Vec4::splat(v))[0];
    let mut off_by_one = 0;
    for c in &checks {
        let got = bytes[c.vertex][c.channel];
        let (center, bound) = match c.verdict {
            Verdict::AtStep(_) => (c.other, verify::ABSOLUTE_TOLERANCE),
            _ => (c.reference, c.bound),
        };
        let want = byte(center);
        if got == want {
            continue;
        }
        let (lo, hi) = (byte(center - bound), byte(center + bound));
        assert!(
            (lo..=hi).contains(&got),
            "{output:?}[{}] channel {}: rgba8 {got}, value {center} -> {want}, interval {lo}..={hi}",
            c.vertex,
            c.channel,
        );
        off_by_one += usize::from(got.abs_diff(want) == 1);
    }
    off_by_one
}

/// The floats of `v` as bytes, in memory order.
fn bytes_of(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|f| f.to_ne_bytes()).collect()
}

/// `points` as `stride`-byte records in one buffer: the position's floats at byte
/// `offsets[0]`, the normal's at `offsets[1]`, the color's at `offsets[2]` (none when it is
/// 0), and the guard float 1234.5 everywhere else.
fn records(points: &[Point], stride: usize, offsets: [usize; 3]) -> Vec<u8> {
    let mut bytes = bytes_of(&vec![1234.5; (points.len() * stride).div_ceil(4)]);
    bytes.truncate(points.len() * stride);
    for (i, p) in points.iter().enumerate() {
        let fields = [
            (offsets[0], p.position.to_array().to_vec()),
            (offsets[1], p.normal.to_array().to_vec()),
            (offsets[2], p.color.to_array().to_vec()),
        ];
        for (offset, floats) in fields.into_iter().take(if offsets[2] == 0 { 2 } else { 3 }) {
            let at = i * stride + offset;
            bytes[at..at + 4 * floats.len()].copy_from_slice(&bytes_of(&floats));
        }
    }
    bytes
}

/// Every strided layout against the AoS results (`aos` without colors, `aos_colored` with).
fn check_strided(
    shader: &Shader,
    input: &Input,
    colored: &AosPoints<'_>,
    aos: &[Vec4],
    aos_colored: &[Vec4],
) {
    let n = input.points.len();
    // Packed {position, normal} records, records with a gap and odd, unaligned records
    // with a color.
    for (stride, offsets) in [(24, [0, 12, 0]), (32, [4, 16, 0]), (45, [1, 13, 25])] {
        let bytes = records(&input.points, stride, offsets);
        let with_color = offsets[2] != 0;
        let points = StridedPoints::interleaved(
            &bytes,
            n,
            stride,
            offsets[0],
            offsets[1],
            with_color.then_some(offsets[2]),
        )
        .expect("in bounds");
        let mut got = vec![Vec4::NAN; n];
        shader.shade(&points, &mut got).unwrap();
        let want = if with_color { aos_colored } else { aos };
        assert_eq!(bits(&got), bits(want), "stride {stride}, {n} points");
    }
    // Separate position and normal arrays, read through raw pointers.
    let position = bytes_of(
        &input
            .position
            .iter()
            .flat_map(|v| v.to_array())
            .collect::<Vec<_>>(),
    );
    let normal = bytes_of(
        &input
            .normal
            .iter()
            .flat_map(|v| v.to_array())
            .collect::<Vec<_>>(),
    );
    // SAFETY: each buffer holds `n` 12-byte elements at stride 12, unwritten during the
    // call.
    let points = unsafe {
        StridedPoints::from_raw(
            n,
            RawStream {
                ptr: position.as_ptr(),
                stride: 12,
            },
            RawStream {
                ptr: normal.as_ptr(),
                stride: 12,
            },
            None,
        )
    }
    .expect("valid strides");
    let mut got = vec![Vec4::NAN; n];
    shader.shade(&points, &mut got).unwrap();
    assert_eq!(bits(&got), bits(aos), "separate arrays, {n} points");

    // Strided outputs at an offset, with guard bytes around and between the colors.
    let mut packed8 = vec![[0u8; 4]; n];
    shader.shade(colored, packed8.as_mut_slice()).unwrap();
    for (stride, format) in [
        (16, ColorFormat::Float),
        (20, ColorFormat::Float),
        (45, ColorFormat::Float),
        (4, ColorFormat::Rgba8),
        (7, ColorFormat::Rgba8),
    ] {
        const GUARD: u8 = 0x5A;
        let size = format.size();
        let mut bytes = vec![GUARD; 3 + n * stride + 2];
        {
            let mut out = StridedColors::new(&mut bytes, n, 3, stride, format).expect("in bounds");
            shader.shade(colored, &mut out).unwrap();
        }
        for i in 0..n {
            let at = 3 + i * stride;
            let row = &bytes[at..at + size];
            match format {
                ColorFormat::Float => {
                    let got: Vec<u32> = row
                        .chunks(4)
                        .map(|b| u32::from_ne_bytes(b.try_into().unwrap()))
                        .collect();
                    let want = aos_colored[i].to_array().map(f32::to_bits);
                    assert_eq!(got, want, "strided Vec4 output, stride {stride}, point {i}");
                }
                _ => assert_eq!(row, packed8[i], "strided RGBA8, stride {stride}, point {i}"),
            }
            let gap = &bytes[at + size..(at + stride).min(bytes.len())];
            assert!(
                gap.iter().all(|&b| b == GUARD),
                "stride {stride}: wrote between colors"
            );
        }
        assert!(
            bytes[..3].iter().all(|&b| b == GUARD),
            "stride {stride}: wrote before"
        );
    }
}

#[test]
fn strided_layouts_reject_what_does_not_fit() {
    let bytes = vec![0u8; 100];
    // A reader needs only the last element's 12 bytes, not a whole last record: positions
    // from byte 17 end at 17 + 3 · 24 + 12 = 101 > 100.
    assert_eq!(
        StridedPoints::interleaved(&bytes, 4, 24, 17, 0, None).unwrap_err(),
        ShadeError::OutOfBounds {
            what: "position",
            needed: 101,
            available: 100
        }
    );
    // Five records: 4 · 24 + 12 = 108 > 100 even from byte 0.
    assert_eq!(
        StridedPoints::interleaved(&bytes, 5, 24, 0, 12, None).unwrap_err(),
        ShadeError::OutOfBounds {
            what: "position",
            needed: 108,
            available: 100
        }
    );
    // Normals from byte 17: the last ends at 17 + 3 · 24 + 12 = 101 > 100.
    assert_eq!(
        StridedPoints::interleaved(&bytes, 4, 24, 0, 17, None).unwrap_err(),
        ShadeError::OutOfBounds {
            what: "normal",
            needed: 101,
            available: 100
        }
    );
    // From byte 16 the last normal ends at exactly 100, overlapping the next record's
    // position (which a reader allows).
    assert!(StridedPoints::interleaved(&bytes, 4, 24, 0, 16, None).is_ok());
    assert!(StridedPoints::interleaved(&bytes, 4, 24, 0, 12, None).is_ok());
    assert_eq!(
        StridedPoints::interleaved(&bytes, 4, 11, 0, 12, None).unwrap_err(),
        ShadeError::StrideTooSmall {
            what: "position",
            stride: 11,
            element: 12
        }
    );
    // Colors are 16 bytes: a 12-byte stride fits positions and normals but not colors.
    assert_eq!(
        StridedPoints::interleaved(&bytes, 2, 12, 0, 0, Some(0)).unwrap_err(),
        ShadeError::StrideTooSmall {
            what: "color",
            stride: 12,
            element: 16
        }
    );
    assert_eq!(
        StridedPoints::interleaved(&bytes, usize::MAX / 2, 24, 0, 12, None).unwrap_err(),
        ShadeError::TooLarge {
            what: "position",
            count: usize::MAX / 2,
            stride: 24
        }
    );
    // An empty input or output needs no bytes at all, wherever its streams start.
    assert!(StridedPoints::interleaved(&[], 0, 24, 0, 12, None).is_ok());
    assert!(StridedPoints::interleaved(&[0; 8], 0, 24, 100, 112, Some(200)).is_ok());
    assert!(StridedColors::new(&mut [], 0, 0, 16, ColorFormat::Float).is_ok());
    assert!(StridedColors::new(&mut [0; 8], 0, 100, 16, ColorFormat::Rgba8).is_ok());
    // One color past the end is still an error.
    assert_eq!(
        StridedColors::new(&mut [0; 8], 1, 100, 16, ColorFormat::Rgba8).unwrap_err(),
        ShadeError::OutOfBounds {
            what: "colors",
            needed: 104,
            available: 8
        }
    );

    let mut out = vec![0u8; 64];
    // Four RGBA8 colors at stride 16 from byte 4: 4 + 3 · 16 + 4 = 56 <= 64.
    assert!(StridedColors::new(&mut out, 4, 4, 16, ColorFormat::Rgba8).is_ok());
    // Four float colors: 4 + 3 · 16 + 16 = 68 > 64.
    assert_eq!(
        StridedColors::new(&mut out, 4, 4, 16, ColorFormat::Float).unwrap_err(),
        ShadeError::OutOfBounds {
            what: "colors",
            needed: 68,
            available: 64
        }
    );
    assert_eq!(
        StridedColors::new(&mut out, 2, 0, 8, ColorFormat::Float).unwrap_err(),
        ShadeError::StrideTooSmall {
            what: "colors",
            stride: 8,
            element: 16
        }
    );
    // The messages name the stream and the numbers.
    assert_eq!(
        ShadeError::StrideTooSmall {
            what: "normal",
            stride: 8,
            element: 12
        }
        .to_string(),
        "normal: stride 8 is smaller than the element (12 bytes), so elements would overlap"
    );
}

#[test]
fn every_layout_and_output_matches_the_reference_at_every_length() {
    let mut runner = TestRunner::deterministic();
    // RGBA8 values one step from rgba8(reference), at a rounding boundary.
    let mut rounding = 0;
    for state in states(&mut runner) {
        for shader in common::shaders(&state) {
            for n in 0..=MAX_LENGTH {
                let input = Input::new(generate(
                    &mut runner,
                    strategies::points(&state, &Config::default(), n),
                ));
                let white = input.aos(false);
                let colored = input.aos(true);

                // AoS without colors, AoS with colors, interleaved vertices: [Vec4] output.
                let mut aos = vec![Vec4::NAN; n];
                shader.shade(&white, aos.as_mut_slice()).unwrap();
                assert_matches_reference(&state, &white, &[(ColorOutput::Color, &aos)], "AoS");
                let mut aos_colored = vec![Vec4::NAN; n];
                shader.shade(&colored, aos_colored.as_mut_slice()).unwrap();
                assert_matches_reference(
                    &state,
                    &colored,
                    &[(ColorOutput::Color, &aos_colored)],
                    "AoS with colors",
                );
                // Vec3A input reads the same floats: the same bits, with and without colors.
                let mut aligned = vec![Vec4::NAN; n];
                shader.shade(&input.aos_a(true), &mut aligned).unwrap();
                assert_eq!(
                    bits(&aligned),
                    bits(&aos_colored),
                    "Vec3A vs Vec3, {n} points"
                );
                shader
                    .shade_aos(&input.position_a, &input.normal_a, &mut aligned)
                    .unwrap();
                assert_eq!(
                    bits(&aligned),
                    bits(&aos),
                    "shade_aos Vec3A vs Vec3, {n} points"
                );
                let mut interleaved = vec![Vec4::NAN; n];
                shader
                    .shade_vertices(&input.vertices, &mut interleaved)
                    .unwrap();
                assert_matches_reference(
                    &state,
                    &white,
                    &[(ColorOutput::Color, &interleaved)],
                    "[Vertex]",
                );
                // The same points in the same lanes give the same bits whatever the layout.
                assert_eq!(
                    bits(&interleaved),
                    bits(&aos),
                    "[Vertex] vs AoS, {n} points"
                );

                // SoA input (with colors) into SoA output.
                let mut soa = SoaColors::new(n, f32::NAN);
                shader.shade(&input.soa(), &mut soa.target()).unwrap();
                let soa = soa.to_vec4();
                assert_matches_reference(&state, &colored, &[(ColorOutput::Color, &soa)], "SoA");
                assert_eq!(bits(&soa), bits(&aos_colored), "SoA vs AoS, {n} points");

                // Strided input and output: the same bits as AoS and RGBA8 whatever the
                // stride, with nothing written between the colors.
                check_strided(&shader, &input, &colored, &aos, &aos_colored);

                // RGBA8.
                let mut bytes = vec![[7u8; 4]; n];
                shader.shade(&colored, bytes.as_mut_slice()).unwrap();
                rounding += assert_rgba8_matches(
                    &state,
                    &colored,
                    ColorOutput::Color,
                    &aos_colored,
                    &bytes,
                );

                // Outputs: all six streams, in every kind of target, plus a second RGBA8 copy
                // of the color sum.
                let mut color = vec![Vec4::NAN; n];
                let mut primary = SoaColors::new(n, f32::NAN);
                let mut secondary = vec![Vec4::NAN; n];
                let mut back_color = vec![Vec4::NAN; n];
                let mut back_primary = SoaColors::new(n, f32::NAN);
                let mut back_secondary = vec![Vec4::NAN; n];
                let mut back_bytes = vec![[7u8; 4]; n];
                let mut color_bytes = vec![[7u8; 4]; n];
                {
                    let mut p = primary.target();
                    let mut bp = back_primary.target();
                    let mut outputs = Outputs::new()
                        .with(ColorOutput::Color, color.as_mut_slice())
                        .with(ColorOutput::Primary, &mut p)
                        .with(ColorOutput::Secondary, secondary.as_mut_slice())
                        .with(ColorOutput::BackColor, back_color.as_mut_slice())
                        .with(ColorOutput::BackPrimary, &mut bp)
                        .with(ColorOutput::BackSecondary, back_secondary.as_mut_slice())
                        .with(ColorOutput::BackColor, back_bytes.as_mut_slice())
                        .with(ColorOutput::Color, color_bytes.as_mut_slice());
                    shader.shade(&colored, &mut outputs).unwrap();
                }
                let (primary, back_primary) = (primary.to_vec4(), back_primary.to_vec4());
                let streams: [(ColorOutput, &[Vec4]); 6] = [
                    (ColorOutput::Color, &color),
                    (ColorOutput::Primary, &primary),
                    (ColorOutput::Secondary, &secondary),
                    (ColorOutput::BackColor, &back_color),
                    (ColorOutput::BackPrimary, &back_primary),
                    (ColorOutput::BackSecondary, &back_secondary),
                ];
                assert_matches_reference(&state, &colored, &streams, "Outputs");
                assert_eq!(
                    bits(&color),
                    bits(&aos_colored),
                    "Outputs vs AoS, {n} points"
                );
                assert_eq!(color_bytes, bytes, "RGBA8 in Outputs vs alone, {n} points");
                // Front outputs alone (no back face to light, even when two-sided): the same
                // bits as beside the back ones.
                let mut front_primary = vec![Vec4::NAN; n];
                let mut front_secondary = vec![Vec4::NAN; n];
                shader
                    .shade(
                        &colored,
                        &mut Outputs::new()
                            .with(ColorOutput::Primary, front_primary.as_mut_slice())
                            .with(ColorOutput::Secondary, front_secondary.as_mut_slice()),
                    )
                    .unwrap();
                assert_eq!(
                    (bits(&front_primary), bits(&front_secondary)),
                    (bits(&primary), bits(&secondary)),
                    "front outputs alone vs beside the back ones, {n} points"
                );
                rounding += assert_rgba8_matches(
                    &state,
                    &colored,
                    ColorOutput::BackColor,
                    &back_color,
                    &back_bytes,
                );

                // Every point alone: lane 0 of a padded batch, bitwise the same colors.
                for i in 0..n {
                    let one = input.single(i);
                    let mut alone = [Vec4::NAN; 1];
                    shader.shade(&one.aos(false), alone.as_mut_slice()).unwrap();
                    assert_eq!(bits(&alone), bits(&aos[i..=i]), "AoS point {i} of {n}");
                    let mut alone = [Vec4::NAN; 6];
                    {
                        let [a, b, c, d, e, f] = &mut alone;
                        let (a, b, c) = (
                            core::slice::from_mut(a),
                            core::slice::from_mut(b),
                            core::slice::from_mut(c),
                        );
                        let (d, e, f) = (
                            core::slice::from_mut(d),
                            core::slice::from_mut(e),
                            core::slice::from_mut(f),
                        );
                        let mut outputs = Outputs::new();
                        for (o, t) in ColorOutput::ALL.iter().zip([a, b, c, d, e, f]) {
                            outputs = outputs.with(*o, t);
                        }
                        shader.shade(&one.aos(true), &mut outputs).unwrap();
                    }
                    let along: Vec<Vec4> = streams.iter().map(|(_, s)| s[i]).collect();
                    assert_eq!(bits(&alone), bits(&along), "all outputs, point {i} of {n}");
                }
            }
        }
    }
    println!("RGBA8 values one step off at a rounding boundary: {rounding}");
}

/// Checks that `shade` fails with a length mismatch naming `what`, and leaves `out`
/// untouched.
fn assert_mismatch<T: PartialEq + core::fmt::Debug + Clone>(
    result: Result<(), ShadeError>,
    what: &'static str,
    expected: usize,
    found: usize,
    before: &T,
    after: &T,
) {
    assert_eq!(
        result,
        Err(ShadeError::LengthMismatch {
            what,
            expected,
            found,
        })
    );
    assert_eq!(before, after, "{what}: something was written");
}

#[test]
fn mismatched_lengths_are_errors_that_write_nothing() {
    let mut runner = TestRunner::deterministic();
    let state = generate(&mut runner, strategies::lighting_state(&Config::default()));
    let shader = Shader::new(&state).expect("valid");
    let n = 13;
    let input = Input::new(generate(
        &mut runner,
        strategies::points(&state, &Config::default(), n),
    ));
    let sentinel = vec![Vec4::splat(-7.0); n];

    // Each SoA slice one short, in turn.
    for (k, name) in SOA_NAMES.iter().enumerate() {
        let mut soa = input.soa.clone();
        soa[k].pop();
        let points = SoaPoints {
            position: [&soa[0], &soa[1], &soa[2]],
            normal: [&soa[3], &soa[4], &soa[5]],
            color: Some([&soa[6], &soa[7], &soa[8], &soa[9]]),
        };
        let mut out = sentinel.clone();
        let r = shader.shade(&points, out.as_mut_slice());
        // position.x sets the length, so the others are measured against it.
        let (expected, found) = if k == 0 { (n - 1, n) } else { (n, n - 1) };
        let name = if k == 0 { "position.y" } else { name };
        assert_mismatch(r, name, expected, found, &sentinel, &out);
    }

    // AoS: a short normal slice, a short color slice.
    let mut out = sentinel.clone();
    let short = AosPoints {
        normal: &input.normal[1..],
        ..input.aos(false)
    };
    let r = shader.shade(&short, out.as_mut_slice());
    assert_mismatch(r, "normal", n, n - 1, &sentinel, &out);
    let r = shader.shade_aos(&input.position_a, &input.normal_a[1..], out.as_mut_slice());
    assert_mismatch(r, "normal", n, n - 1, &sentinel, &out);
    let short = AosPoints {
        color: Some(&input.color[..n - 2]),
        ..input.aos(true)
    };
    let r = shader.shade(&short, out.as_mut_slice());
    assert_mismatch(r, "color", n, n - 2, &sentinel, &out);

    // Outputs of the wrong length: [Vec4], RGBA8, a short SoA channel, one of several
    // targets of an Outputs.
    let points = input.aos(true);
    let mut long = vec![Vec4::splat(-7.0); n + 1];
    let before = long.clone();
    let r = shader.shade(&points, long.as_mut_slice());
    assert_mismatch(r, "output", n, n + 1, &before, &long);
    let mut bytes = vec![[7u8; 4]; n - 1];
    let before = bytes.clone();
    let r = shader.shade(&points, bytes.as_mut_slice());
    assert_mismatch(r, "output", n, n - 1, &before, &bytes);
    let mut soa = SoaColors::new(n, -7.0);
    soa.0[2].pop();
    let before = soa.clone();
    let r = shader.shade(&points, &mut soa.target());
    assert_mismatch(r, "output.b", n, n - 1, &before, &soa);
    // A channel too long is as wrong as one too short.
    let mut soa = SoaColors::new(n, -7.0);
    soa.0[3].push(-7.0);
    let before = soa.clone();
    let r = shader.shade(&points, &mut soa.target());
    assert_mismatch(r, "output.a", n, n + 1, &before, &soa);
    let mut good = sentinel.clone();
    let mut bad = vec![Vec4::splat(-7.0); n - 3];
    let r = {
        let mut outputs = Outputs::new()
            .with(ColorOutput::Color, good.as_mut_slice())
            .with(ColorOutput::Primary, bad.as_mut_slice());
        shader.shade(&points, &mut outputs)
    };
    // The target is named by the output it receives.
    assert_mismatch(r, "primary", n, n - 3, &sentinel, &good);
    assert_eq!(bad, vec![Vec4::splat(-7.0); n - 3]);

    // The Display names the slice and both lengths.
    let e = shader.shade(&short, out.as_mut_slice()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "color has 11 elements, but the input has 13 points"
    );
}

#[test]
fn empty_input_is_fine_everywhere() {
    let mut runner = TestRunner::deterministic();
    let state = generate(&mut runner, strategies::lighting_state(&Config::default()));
    let shader = Shader::new(&state).expect("valid");
    let input = Input::new(Vec::new());
    let mut out: [Vec4; 0] = [];
    let mut bytes: [[u8; 4]; 0] = [];
    assert_eq!(shader.shade(&input.aos(true), out.as_mut_slice()), Ok(()));
    assert_eq!(shader.shade(&input.soa(), bytes.as_mut_slice()), Ok(()));
    assert_eq!(shader.shade_vertices(&[], &mut out), Ok(()));
    let mut soa = SoaColors::new(0, 0.0);
    assert_eq!(
        shader.shade_soa([&[], &[], &[]], [&[], &[], &[]], &mut soa.target()),
        Ok(())
    );
    assert_eq!(Target::from(soa.target()).check_len("output", 0), Ok(()));
}

/// A `Vec` is an output like its slice. With no lights and GL's default material and light
/// model, every point gets a_cm · a_cs = 0.2 · 0.2 = 0.04 and the diffuse alpha 1, which is
/// RGBA8 (10, 10, 10, 255): 0.04 · 255 + 0.5 = 10.7.
#[test]
fn vecs_are_outputs() {
    let shader = Shader::new(&LightingState::default()).expect("valid");
    let vertices = vec![
        Vertex {
            position: [0.0, 0.0, -1.0],
            normal: [0.0, 0.0, 1.0],
        };
        11
    ];
    let mut colors: Vec<Vec4> = vec![Vec4::splat(-1.0); 11];
    shader
        .shade(&vertices[..], &mut colors)
        .expect("equal lengths");
    for c in &colors {
        assert!(
            (*c - Vec4::new(0.04, 0.04, 0.04, 1.0)).abs().max_element() < 1e-7,
            "{c}"
        );
    }
    let mut bytes: Vec<[u8; 4]> = vec![[0; 4]; 11];
    shader
        .shade(&vertices[..], &mut bytes)
        .expect("equal lengths");
    assert_eq!(bytes, vec![[10, 10, 10, 255]; 11]);

    let mut short: Vec<[u8; 4]> = vec![[0; 4]; 10];
    assert_eq!(
        shader.shade(&vertices[..], &mut short),
        Err(ShadeError::LengthMismatch {
            what: "output",
            expected: 11,
            found: 10
        })
    );
    assert_eq!(short, vec![[0; 4]; 10], "nothing is written on an error");
}

/// More targets than one pass stores (a pass holds sixteen): every target still receives
/// its output, bitwise equal to shading that output alone, whether it falls in the first
/// pass or a later one, and with `shade_par_targets` as well.
#[test]
fn more_targets_than_one_pass_holds() {
    let mut runner = TestRunner::deterministic();
    let mut state = generate(&mut runner, strategies::lighting_state(&Config::default()));
    state.light_model.two_side = true;
    state.light_model.color_control = gl_lighting::ColorControl::SeparateSpecularColor;
    let shader = Shader::new(&state).expect("valid");
    let points = generate(
        &mut runner,
        strategies::points(&state, &Config::default(), 21),
    );
    let vertices: Vec<Vertex> = points
        .iter()
        .map(|p| Vertex {
            position: p.position.to_array(),
            normal: p.normal.to_array(),
        })
        .collect();
    let alone = |which: ColorOutput| {
        let mut out = vec![Vec4::splat(-1.0); vertices.len()];
        shader
            .shade_targets(
                gl_lighting::Source::Vertices(&vertices),
                &mut [(which, Target::Vec4(&mut out))],
            )
            .expect("equal lengths");
        out
    };
    let expected: Vec<Vec<Vec4>> = ColorOutput::ALL.iter().map(|&w| alone(w)).collect();
    // Every output differs from the others somewhere, so a target given the wrong one fails.
    for (i, a) in expected.iter().enumerate() {
        for b in &expected[i + 1..] {
            assert_ne!(bits(a), bits(b), "outputs {i} and a later one agree");
        }
    }
    let count = 2 * ColorOutput::ALL.len() + 9;
    let which = |k: usize| ColorOutput::ALL[(k * 5) % ColorOutput::ALL.len()];
    for parallel in [false, true] {
        let mut outs = vec![vec![Vec4::splat(-1.0); vertices.len()]; count];
        let mut targets: Vec<(ColorOutput, Target<'_>)> = outs
            .iter_mut()
            .enumerate()
            .map(|(k, out)| (which(k), Target::Vec4(out)))
            .collect();
        let source = gl_lighting::Source::Vertices(&vertices);
        if parallel {
            #[cfg(feature = "rayon")]
            shader
                .shade_par_targets(source, &mut targets, Some(8))
                .expect("equal lengths");
            #[cfg(not(feature = "rayon"))]
            continue;
        } else {
            shader
                .shade_targets(source, &mut targets)
                .expect("equal lengths");
        }
        drop(targets);
        for (k, out) in outs.iter().enumerate() {
            let w = which(k);
            let index = ColorOutput::ALL
                .iter()
                .position(|&a| a == w)
                .expect("listed");
            assert_eq!(
                bits(out),
                bits(&expected[index]),
                "target {k} ({w:?}), parallel {parallel}"
            );
        }
    }
}
