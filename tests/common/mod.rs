//! Helpers shared by the integration tests and the fuzz checks (`tests/fuzz_checks/mod.rs`
//! includes this file by path, so it builds in the fuzz crate too: it uses only the crate's
//! public API and `glam`, with the default `serde` feature).
//!
//! What a user of the crate needs as well lives in the crate: [`ColorOutput::ALL`] is the
//! list of outputs, `gl_lighting::verify::{compare_batch, check_batch, lane_colors}`
//! compare a batch result, and `PointBatch::from_points` (or `From<[Point; 8]>`) builds a
//! batch. This file holds what only tests want: bitwise and approximate comparisons, owned
//! point columns, the names of the SoA input slices, and shading into every output.

// Every test binary uses a different part of this module.
#![allow(dead_code)]

use gl_lighting::verify::Point;
use gl_lighting::{
    AosPoints, AsSource, Backend, ColorOutput, LightingState, Outputs, PointBatch, Shader,
};
use glam::{Vec3, Vec4};

// ---------------------------------------------------------------------------------------
// Bitwise comparison
// ---------------------------------------------------------------------------------------

/// True when `a` and `b` are the same float bit for bit (so -0 differs from +0), except
/// that any NaN equals any NaN: NaN payloads are not part of any result.
pub fn same_float(a: f32, b: f32) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// [`same_float`] for every channel.
pub fn same_color(a: Vec4, b: Vec4) -> bool {
    (0..4).all(|i| same_float(a[i], b[i]))
}

/// [`same_color`] for every output of one point.
pub fn same_colors(a: &[Vec4; 6], b: &[Vec4; 6]) -> bool {
    a.iter().zip(b).all(|(a, b)| same_color(*a, *b))
}

/// Bit patterns of colors, for `assert_eq!` with a readable diff: -0.0 and 0.0 differ, and
/// NaNs with equal payloads compare equal.
pub fn bits(v: &[Vec4]) -> Vec<[u32; 4]> {
    v.iter().map(|c| c.to_array().map(f32::to_bits)).collect()
}

// ---------------------------------------------------------------------------------------
// Approximate comparison of hand-derived values
// ---------------------------------------------------------------------------------------

/// Asserts |got - want| <= tol · max(|want|, 1): relative for large values, absolute for
/// values below 1, so one tolerance serves colors (at most 1 when clamped) and factors.
pub fn close(what: &str, got: f32, want: f32, tol: f32) {
    let bound = tol * want.abs().max(1.0);
    assert!(
        (got - want).abs() <= bound,
        "{what}: got {got:e}, want {want:e} (tolerance {bound:e})"
    );
}

/// [`close`] for every channel.
pub fn close4(what: &str, got: Vec4, want: Vec4, tol: f32) {
    for i in 0..4 {
        close(
            &format!("{what}[{i}] ({got} vs {want})"),
            got[i],
            want[i],
            tol,
        );
    }
}

/// [`close`] for every component.
pub fn close3(what: &str, got: Vec3, want: Vec3, tol: f32) {
    close4(what, got.extend(0.0), want.extend(0.0), tol);
}

/// Asserts every component of `got` is within `tol` of `want`, absolutely, whatever their
/// magnitude (for transformed coordinates, whose rounding scales with the matrix, not the
/// result).
pub fn close_abs3(what: &str, got: Vec3, want: Vec3, tol: f32) {
    assert!(
        (got - want).abs().max_element() <= tol,
        "{what}: {got} vs {want}"
    );
}

/// [`close_abs3`] for 4-vectors.
pub fn close_abs4(what: &str, got: Vec4, want: Vec4, tol: f32) {
    assert!(
        (got - want).abs().max_element() <= tol,
        "{what}: {got} vs {want}"
    );
}

/// True when every channel of `got` is within `rel` of `want`, relative to `want` alone
/// (no absolute floor: an expected 0 must be exactly 0).
pub fn close_rel(got: Vec4, want: Vec4, rel: f32) -> bool {
    (got - want).abs().cmple(want.abs() * rel).all()
}

// ---------------------------------------------------------------------------------------
// Points and outputs
// ---------------------------------------------------------------------------------------

/// The SoA input slices in the order a `LengthMismatch` names them: position x, y, z,
/// normal x, y, z, color r, g, b, a.
///
/// Written out here rather than taken from the drivers: it is what the tests expect the
/// error messages to say, so it must not come from the code that writes them.
pub const SOA_NAMES: [&str; 10] = [
    "position.x",
    "position.y",
    "position.z",
    "normal.x",
    "normal.y",
    "normal.z",
    "color.r",
    "color.g",
    "color.b",
    "color.a",
];

/// Points as owned AoS columns, for the drivers and `verify::compare_colors`.
pub struct Columns {
    pub position: Vec<Vec3>,
    pub normal: Vec<Vec3>,
    pub color: Vec<Vec4>,
}

impl Columns {
    /// The columns of `points`.
    pub fn new(points: &[Point]) -> Self {
        Self {
            position: points.iter().map(|p| p.position).collect(),
            normal: points.iter().map(|p| p.normal).collect(),
            color: points.iter().map(|p| p.color).collect(),
        }
    }

    /// The columns as a point source, with the per-point colors.
    pub fn source(&self) -> AosPoints<'_> {
        AosPoints {
            position: &self.position,
            normal: &self.normal,
            color: Some(&self.color),
        }
    }
}

// ---------------------------------------------------------------------------------------
// Every backend
// ---------------------------------------------------------------------------------------

/// One shader for `state` per backend this CPU runs (portable first), so that a test
/// holds every backend to the same rules in one `cargo test`; panics if the state is
/// invalid. The backend is in each shader's `backend()`, for failure messages.
pub fn shaders(state: &LightingState) -> Vec<Shader> {
    let shader = Shader::new(state).unwrap_or_else(|e| panic!("a valid state, but {e}"));
    Backend::ALL
        .into_iter()
        .filter(|b| b.is_supported())
        .map(|b| shader.with_backend(b).expect("a supported backend"))
        .collect()
}

/// The 8 points of `points` as a kernel batch; panics unless there are exactly 8.
pub fn batch(points: &[Point]) -> PointBatch {
    let points: [Point; 8] = points.try_into().expect("8 points per batch");
    PointBatch::from(points)
}

/// Shades `source` into all six outputs through `Outputs` (every stream prefilled with
/// `fill`, to see what was written), one stream per entry of [`ColorOutput::ALL`].
pub fn shade_all_outputs<P: AsSource + ?Sized>(
    shader: &Shader,
    source: &P,
    n: usize,
    fill: Vec4,
) -> Vec<Vec<Vec4>> {
    let mut streams = vec![vec![fill; n]; ColorOutput::ALL.len()];
    {
        let mut outputs = Outputs::new();
        for (o, s) in ColorOutput::ALL.iter().zip(streams.iter_mut()) {
            outputs = outputs.with(*o, s.as_mut_slice());
        }
        shader
            .shade(source, &mut outputs)
            .unwrap_or_else(|e| panic!("equal lengths, but {e}"));
    }
    streams
}

/// Point `i` of every stream of [`shade_all_outputs`].
pub fn point_colors(streams: &[Vec<Vec4>], i: usize) -> [Vec4; 6] {
    core::array::from_fn(|k| streams[k][i])
}
