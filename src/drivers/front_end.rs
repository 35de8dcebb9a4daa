//! The object-space drivers: the vertex front end ([`Transform`]) fused into the driver
//! pass, so each group of points is loaded in object space, transformed in the backend's
//! lanes and lit without eye-space data going through memory.

use super::{
    AosPoints, AosVector, AsSource, Output, ShadeError, SoaColorsMut, SoaPoints, Source, Target,
};
use crate::data::{ColorOutput, Vertex};
use crate::shader::Shader;
use crate::transform::{Transform, VertexOutputs};
use glam::Vec4;

impl Shader {
    /// Shades object-space `points` through `transform` into `out`: the whole front end,
    /// 8 points at a time, without writing eye-space data.
    #[inline]
    pub fn shade_object<P, O>(
        &self,
        transform: &Transform,
        points: &P,
        out: &mut O,
    ) -> Result<(), ShadeError>
    where
        P: AsSource + ?Sized,
        O: Output + ?Sized,
    {
        let source = points.source();
        out.with_targets(|targets| self.shade_object_targets(transform, source, targets))
    }

    /// [`Shader::shade_object`] with its layouts spelled out (not generic).
    pub fn shade_object_targets(
        &self,
        transform: &Transform,
        source: Source<'_>,
        targets: &mut [(ColorOutput, Target<'_>)],
    ) -> Result<(), ShadeError> {
        self.drive(
            source,
            targets,
            Some((transform, &mut VertexOutputs::default())),
        )
    }

    /// Shades object-space SoA positions and normals into SoA colors (the front color sum).
    pub fn shade_object_soa(
        &self,
        transform: &Transform,
        position: [&[f32]; 3],
        normal: [&[f32]; 3],
        out: &mut SoaColorsMut<'_>,
    ) -> Result<(), ShadeError> {
        let points = SoaPoints::new(position, normal);
        self.shade_object_targets(
            transform,
            Source::Soa(points),
            &mut [(ColorOutput::Color, Target::Soa(out.reborrow()))],
        )
    }

    /// Shades object-space glam positions and normals ([`Vec3`](glam::Vec3) or
    /// [`Vec3A`](glam::Vec3A)) into `Vec4` colors (the front color sum).
    #[inline]
    pub fn shade_object_aos<V: AosVector>(
        &self,
        transform: &Transform,
        position: &[V],
        normal: &[V],
        out: &mut [Vec4],
    ) -> Result<(), ShadeError> {
        let points = AosPoints::new(position, normal);
        self.shade_object_targets(
            transform,
            points.source(),
            &mut [(ColorOutput::Color, Target::Vec4(out))],
        )
    }

    /// Shades interleaved object-space vertices into `Vec4` colors (the front color sum).
    pub fn shade_object_vertices(
        &self,
        transform: &Transform,
        vertices: &[Vertex],
        out: &mut [Vec4],
    ) -> Result<(), ShadeError> {
        self.shade_object_targets(
            transform,
            Source::Vertices(vertices),
            &mut [(ColorOutput::Color, Target::Vec4(out))],
        )
    }

    /// The front end with its optional outputs: shades object-space `points` through
    /// `transform` into `colors`, and in the same pass writes the clip coordinates and the
    /// eye-space positions and normals that `vertex` asks for.
    ///
    /// Fails, before writing anything, when an input or output length differs from the
    /// input's.
    #[inline]
    pub fn shade_front_end<P, O>(
        &self,
        transform: &Transform,
        points: &P,
        colors: &mut O,
        vertex: &mut VertexOutputs<'_>,
    ) -> Result<(), ShadeError>
    where
        P: AsSource + ?Sized,
        O: Output + ?Sized,
    {
        let source = points.source();
        colors.with_targets(|targets| self.drive(source, targets, Some((transform, vertex))))
    }
}
