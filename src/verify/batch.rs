//! Comparisons of batch results, and batches built from [`Point`]s.

use super::VerifyError;
use super::colors::*;
use super::rules::*;
use crate::data::{BatchColors, ColorOutput, LANES};
use crate::drivers::PointColumns;
use crate::state::LightingState;
use glam::Vec4;

/// Every output of lane `lane` of a batch result, in the order of [`ColorOutput::ALL`]
/// (the form [`compare_point_colors`] takes).
#[must_use]
pub fn lane_colors(colors: &BatchColors, lane: usize) -> [Vec4; 6] {
    ColorOutput::ALL.map(|o| o.select(colors).lane(lane))
}

/// [`compare_colors`] for points that each come with all six outputs, in the order of
/// [`ColorOutput::ALL`] (e.g. [`lane_colors`] of a batch, or one entry per point of an
/// implementation that lights points one at a time). `colors` must have one entry per
/// point; a different count gives a failing report that says so.
pub fn compare_point_colors(
    state: &LightingState,
    points: &[Point],
    colors: &[[Vec4; 6]],
) -> Report {
    let (columns, streams) = columns_and_streams(points, colors);
    compare_colors(state, &columns.points(), &as_outputs(&streams))
}

/// [`compare_colors`] for a batch result: lane `i` of every output against `points[i]`, for
/// the first `points.len()` lanes (at most 8; the other lanes are padding and not compared).
pub fn compare_batch(state: &LightingState, points: &[Point], colors: &BatchColors) -> Report {
    compare_point_colors(state, points, &batch_lanes(points, colors))
}

/// [`check_colors`] for a batch result, as [`compare_batch`] reads it: every value of
/// every output of the first `points.len()` lanes (at most 8).
pub fn check_batch(
    state: &LightingState,
    points: &[Point],
    colors: &BatchColors,
) -> Result<Vec<ColorCheck>, VerifyError> {
    let (columns, streams) = columns_and_streams(points, &batch_lanes(points, colors));
    check_colors(state, &columns.points(), &as_outputs(&streams))
}

/// The colors of the first `points.len()` lanes; more than 8 points keep only 8 entries, so
/// that the comparison reports the count mismatch instead of panicking.
fn batch_lanes(points: &[Point], colors: &BatchColors) -> Vec<[Vec4; 6]> {
    (0..points.len().min(LANES))
        .map(|i| lane_colors(colors, i))
        .collect()
}

/// The points' columns, and per-point colors turned into one stream per output.
fn columns_and_streams(
    points: &[Point],
    colors: &[[Vec4; 6]],
) -> (PointColumns, Vec<(ColorOutput, Vec<Vec4>)>) {
    let columns = PointColumns::new(points);
    let streams = ColorOutput::ALL
        .iter()
        .enumerate()
        .map(|(k, &o)| (o, colors.iter().map(|c| c[k]).collect()))
        .collect();
    (columns, streams)
}

pub(super) fn as_outputs(streams: &[(ColorOutput, Vec<Vec4>)]) -> Vec<(ColorOutput, &[Vec4])> {
    streams.iter().map(|(o, s)| (*o, s.as_slice())).collect()
}
