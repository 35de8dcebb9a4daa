//! The scene-file comparison (feature `serde`): another implementation's output file
//! against a scene file.

use super::batch::as_outputs;
use super::colors::*;
use super::rules::Point;
use crate::data::ColorOutput;
use crate::drivers::PointColumns;
use crate::reference;
use crate::scene::SceneVertex;
use glam::Vec4;

/// [`compare_colors`] for a scene file and another implementation's output file (feature
/// `serde`): the streams present in `other` are compared, and the others the state produces
/// are listed in [`Report::not_compared`] (an implementation may only be able to read back
/// the front color sum).
#[cfg(feature = "serde")]
pub fn compare_shade_output(
    scene: &crate::scene::Scene,
    other: &crate::scene::ShadeOutput,
) -> Report {
    let points: Vec<Point> = scene.vertices.iter().map(|&v| v.into()).collect();
    let columns = PointColumns::new(&points);
    let streams: Vec<(ColorOutput, Vec<Vec4>)> = other
        .streams()
        .into_iter()
        .filter_map(|(o, s)| s.map(|s| (o, s.iter().map(|&c| Vec4::from_array(c)).collect())))
        .collect();
    compare_streams(
        &scene.state,
        &columns.points(),
        &as_outputs(&streams),
        false,
    )
}

impl From<SceneVertex> for Point {
    /// The vertex as a point to light; without a color it has OpenGL's initial current
    /// color, white.
    fn from(v: SceneVertex) -> Self {
        Point {
            position: v.position,
            normal: v.normal,
            color: v.color.unwrap_or(reference::DEFAULT_COLOR),
        }
    }
}
