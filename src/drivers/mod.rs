//! Slice drivers: shade whole arrays of points, in any layout and any length, through the
//! 8-lane kernel.
//!
//! A driver reads a [`Source`] (interleaved [`Vertex`] records, glam arrays, SoA slices,
//! strided bytes, or a user's [`PointSource`]) and writes an [`Output`]: one [`Target`]
//! (`Vec4`s, RGBA8, SoA channels, strided bytes, or a user's [`ColorTarget`]), or several
//! at once ([`Outputs`]), each receiving one of a point's colors ([`ColorOutput`]). The
//! generic entry points ([`Shader::shade`], [`Shader::shade_object`]) only name the layouts;
//! the pass itself is compiled once in this crate per backend, loads and stores each
//! group of points with the backend's own instructions, and runs at this crate's
//! optimization level whatever the caller's. The last, partial batch is padded with
//! [`Point::PADDING`](crate::Point::PADDING), run through the same kernel, and only its
//! valid lanes are stored: no scalar tail loop, so every point gets bit-for-bit what it
//! would get in a full batch, and nothing is read or written out of bounds. Mismatched
//! lengths are a [`ShadeError`], reported before anything is written.
//!
//! - `sources`: [`Source`], [`AsSource`], [`PointSource`] and the built-in input layouts.
//! - `targets`: [`Target`], [`Output`], [`ColorTarget`] and the built-in output layouts.
//! - `drive`: the pass, for every layout and backend.
//! - `front_end`: the object-space drivers, the vertex front end fused into the pass.

mod drive;
mod front_end;
mod sources;
mod targets;

#[cfg(feature = "rayon")]
pub(crate) use drive::{FrontEnd, Input, MAX_SINKS, Pass, Sinks, check_targets};
pub use sources::{
    AosPoints, AosVector, AsSource, PointColumns, PointSource, RawStream, SoaPoints, Source,
    StridedPoints,
};
pub use targets::{
    ColorFormat, ColorTarget, Output, Outputs, SoaColorsMut, StridedColors, Target, rgba8,
};

use crate::data::{ColorOutput, Vertex};
use crate::shader::Shader;
use core::fmt;
use glam::Vec4;

/// A slice driver's error: the input and output disagree, or a strided layout does not fit
/// its memory. New kinds may be added, so matches need a wildcard arm.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum ShadeError {
    /// Two slices that must be equally long are not.
    LengthMismatch {
        /// The slice whose length is wrong, e.g. `normals.y`.
        what: &'static str,
        /// The length of the point input.
        expected: usize,
        /// Its actual length.
        found: usize,
    },
    /// A strided stream's stride is smaller than its element, so elements would overlap.
    StrideTooSmall {
        /// The stream, e.g. `normal`.
        what: &'static str,
        /// Its stride in bytes.
        stride: usize,
        /// Its element's size in bytes.
        element: usize,
    },
    /// A strided stream's last element ends past the bytes it was given.
    OutOfBounds {
        /// The stream, e.g. `position`.
        what: &'static str,
        /// The bytes its elements span, from the buffer's start.
        needed: usize,
        /// The buffer's length.
        available: usize,
    },
    /// A strided stream spans more than `isize::MAX` bytes.
    TooLarge {
        /// The stream.
        what: &'static str,
        /// Its element count.
        count: usize,
        /// Its stride in bytes.
        stride: usize,
    },
}

impl fmt::Display for ShadeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ShadeError::LengthMismatch {
                what,
                expected,
                found,
            } => write!(
                f,
                "{what} has {found} elements, but the input has {expected} points"
            ),
            ShadeError::StrideTooSmall {
                what,
                stride,
                element,
            } => write!(
                f,
                "{what}: stride {stride} is smaller than the element ({element} bytes), so \
                 elements would overlap"
            ),
            ShadeError::OutOfBounds {
                what,
                needed,
                available,
            } => write!(
                f,
                "{what}: the elements span {needed} bytes, but the buffer has {available}"
            ),
            ShadeError::TooLarge {
                what,
                count,
                stride,
            } => write!(
                f,
                "{what}: {count} elements at stride {stride} span more than isize::MAX bytes"
            ),
        }
    }
}

impl std::error::Error for ShadeError {}

impl Shader {
    /// Shades every point of `points` into `out`, 8 at a time.
    ///
    /// Fails, before writing anything, when the input slices disagree in length or an
    /// output's length differs from the input's.
    #[inline]
    pub fn shade<P, O>(&self, points: &P, out: &mut O) -> Result<(), ShadeError>
    where
        P: AsSource + ?Sized,
        O: Output + ?Sized,
    {
        let source = points.source();
        out.with_targets(|targets| self.shade_targets(source, targets))
    }

    /// [`Shader::shade`] with its layouts spelled out: `source` into every target, each
    /// receiving its output. Not generic, so a caller's crate compiles nothing of it.
    pub fn shade_targets(
        &self,
        source: Source<'_>,
        targets: &mut [(ColorOutput, Target<'_>)],
    ) -> Result<(), ShadeError> {
        self.drive(source, targets, None)
    }

    /// Shades SoA positions and normals into SoA colors (the front color sum).
    pub fn shade_soa(
        &self,
        position: [&[f32]; 3],
        normal: [&[f32]; 3],
        out: &mut SoaColorsMut<'_>,
    ) -> Result<(), ShadeError> {
        let points = SoaPoints::new(position, normal);
        self.shade_targets(
            Source::Soa(points),
            &mut [(ColorOutput::Color, Target::Soa(out.reborrow()))],
        )
    }

    /// Shades glam positions and normals ([`Vec3`](glam::Vec3) or [`Vec3A`](glam::Vec3A))
    /// into `Vec4` colors (the front color sum).
    #[inline]
    pub fn shade_aos<V: AosVector>(
        &self,
        position: &[V],
        normal: &[V],
        out: &mut [Vec4],
    ) -> Result<(), ShadeError> {
        let points = AosPoints::new(position, normal);
        self.shade_targets(
            points.source(),
            &mut [(ColorOutput::Color, Target::Vec4(out))],
        )
    }

    /// Shades interleaved vertices into `Vec4` colors (the front color sum).
    pub fn shade_vertices(&self, vertices: &[Vertex], out: &mut [Vec4]) -> Result<(), ShadeError> {
        self.shade_targets(
            Source::Vertices(vertices),
            &mut [(ColorOutput::Color, Target::Vec4(out))],
        )
    }
}
