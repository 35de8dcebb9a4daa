//! The scene-file comparison (feature `serde`): another implementation's output file
//! against a scene file.

use super::colors::*;
use crate::drivers::{AosPoints, ColorOutput};
use crate::reference;
use glam::{Vec3, Vec4};

/// [`compare_colors`] for a scene file and another implementation's output file (feature
/// `serde`): the streams present in `other` are compared, and the others the state produces
/// are listed in [`Report::not_compared`] (an implementation may only be able to read back
/// the front color sum).
#[cfg(feature = "serde")]
pub fn compare_shade_output(
    scene: &crate::scene::Scene,
    other: &crate::scene::ShadeOutput,
) -> Report {
    let position: Vec<Vec3> = scene.vertices.iter().map(|v| v.position).collect();
    let normal: Vec<Vec3> = scene.vertices.iter().map(|v| v.normal).collect();
    let color: Vec<Vec4> = scene
        .vertices
        .iter()
        .map(|v| v.color.unwrap_or(reference::DEFAULT_COLOR))
        .collect();
    let streams: Vec<(ColorOutput, Vec<Vec4>)> = [
        (ColorOutput::Color, Some(&other.colors)),
        (ColorOutput::Primary, other.primary.as_ref()),
        (ColorOutput::Secondary, other.secondary.as_ref()),
        (ColorOutput::BackColor, other.back_colors.as_ref()),
        (ColorOutput::BackPrimary, other.back_primary.as_ref()),
        (ColorOutput::BackSecondary, other.back_secondary.as_ref()),
    ]
    .into_iter()
    .filter_map(|(o, s)| s.map(|s| (o, s.iter().map(|&c| Vec4::from_array(c)).collect())))
    .collect();
    let outputs: Vec<(ColorOutput, &[Vec4])> =
        streams.iter().map(|(o, s)| (*o, s.as_slice())).collect();
    compare_streams(
        &scene.state,
        &AosPoints {
            position: &position,
            normal: &normal,
            color: Some(&color),
        },
        &outputs,
        false,
    )
}
