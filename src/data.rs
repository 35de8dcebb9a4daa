//! The data the crate moves: one point ([`Point`], the interleaved [`Vertex`]), eight points
//! or colors in structure-of-arrays lanes (the batch types, [`PointBatch`], [`Vec3x8`],
//! [`ColorX8`], [`BatchColors`]), the lane count [`LANES`], the padding point of a partial
//! batch, and which of a lit point's six colors an output receives ([`ColorOutput`]).
//!
//! Everything here is plain data with no dependency on how it is shaded, so the kernel, its
//! backends, the drivers and the verification toolkit all build on it and none of them on
//! each other through it.

use glam::{Vec3, Vec4};
use wide::f32x8;

/// Points per batch: the kernel's lane count.
pub const LANES: usize = 8;

/// An interleaved vertex: eye-space position and normal, 24 bytes, the layout of the
/// benchmark generator (`[px, py, pz, nx, ny, nz]`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct Vertex {
    /// Eye-space position.
    pub position: [f32; 3],
    /// Eye-space normal.
    pub normal: [f32; 3],
}

// The backends' loads read a `Vertex` as six packed floats and store a `Vec4` as four.
const _: () = {
    assert!(core::mem::size_of::<Vertex>() == 24);
    assert!(core::mem::align_of::<Vertex>() == 4);
    assert!(core::mem::offset_of!(Vertex, normal) == 12);
    assert!(core::mem::size_of::<Vec3>() == 12);
    assert!(core::mem::size_of::<glam::Vec3A>() == 16);
    assert!(core::mem::size_of::<Vec4>() == 16);
    assert!(core::mem::size_of::<[u8; 4]>() == 4);
};

/// A point to light: eye-space position and normal, and the current color that
/// `GL_COLOR_MATERIAL` tracks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    /// Eye-space position V.
    pub position: Vec3,
    /// Eye-space normal n, as given (before `GL_NORMALIZE`).
    pub normal: Vec3,
    /// The current color (OpenGL's initial one is white, [`crate::reference::DEFAULT_COLOR`]).
    pub color: Vec4,
}

impl Point {
    /// What the drivers light in the lanes of a partial batch past the input's end: a point
    /// in front of the eye with a unit normal, so every padding lane computes finite values.
    /// Its colors are never stored.
    pub const PADDING: Point = Point {
        position: Vec3::new(0.0, 0.0, -1.0),
        normal: Vec3::Z,
        color: crate::reference::DEFAULT_COLOR,
    };

    /// A point with OpenGL's initial current color, white.
    #[must_use]
    pub fn new(position: Vec3, normal: Vec3) -> Self {
        Self {
            position,
            normal,
            color: crate::reference::DEFAULT_COLOR,
        }
    }

    /// The point with current color `color`.
    #[must_use]
    pub fn with_color(self, color: Vec4) -> Self {
        Self { color, ..self }
    }
}

impl From<Vertex> for Point {
    /// The vertex's position and normal, with the initial current color.
    fn from(v: Vertex) -> Self {
        Point::new(Vec3::from(v.position), Vec3::from(v.normal))
    }
}

/// A 3-vector (or an RGB color) in lanes of `L`: lane `i` is `(x[i], y[i], z[i])`.
///
/// With `L` = [`f32x8`] this is the public [`Vec3x8`]; the kernel runs the same type on each
/// backend's own lane type.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vec3Lanes<L> {
    /// The x components.
    pub x: L,
    /// The y components.
    pub y: L,
    /// The z components.
    pub z: L,
}

/// Eight 3-vectors in structure-of-arrays form: lane `i` is `(x[i], y[i], z[i])`.
pub type Vec3x8 = Vec3Lanes<f32x8>;

impl Vec3x8 {
    /// All lanes equal to `v`.
    #[must_use]
    #[inline]
    pub fn splat(v: Vec3) -> Self {
        Self {
            x: f32x8::splat(v.x),
            y: f32x8::splat(v.y),
            z: f32x8::splat(v.z),
        }
    }

    /// Builds the lanes from 8 vectors.
    #[must_use]
    #[inline]
    pub fn from_vecs(v: [Vec3; 8]) -> Self {
        Self {
            x: f32x8::from(v.map(|v| v.x)),
            y: f32x8::from(v.map(|v| v.y)),
            z: f32x8::from(v.map(|v| v.z)),
        }
    }

    /// Lane `i` as a glam vector; panics unless `i < 8`.
    #[must_use]
    #[inline]
    pub fn lane(&self, i: usize) -> Vec3 {
        Vec3::new(
            self.x.as_array()[i],
            self.y.as_array()[i],
            self.z.as_array()[i],
        )
    }

    /// Lane-wise dot product, `z·z' + (y·y' + x·x')` fused as the kernel computes it.
    #[must_use]
    #[inline]
    pub fn dot(self, o: Self) -> f32x8 {
        self.z.mul_add(o.z, self.y.mul_add(o.y, self.x * o.x))
    }

    /// Lane-wise `self * s`.
    #[must_use]
    #[inline]
    pub fn scale(self, s: f32x8) -> Self {
        Self {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
}

impl core::ops::Add for Vec3x8 {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Self {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
}

impl core::ops::Sub for Vec3x8 {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        Self {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
}

impl core::ops::Neg for Vec3x8 {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Self {
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }
}

/// Eight RGBA colors in structure-of-arrays form.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ColorX8 {
    /// Red.
    pub r: f32x8,
    /// Green.
    pub g: f32x8,
    /// Blue.
    pub b: f32x8,
    /// Alpha.
    pub a: f32x8,
}

impl ColorX8 {
    /// All lanes equal to `c`.
    #[must_use]
    #[inline]
    pub fn splat(c: Vec4) -> Self {
        Self {
            r: f32x8::splat(c.x),
            g: f32x8::splat(c.y),
            b: f32x8::splat(c.z),
            a: f32x8::splat(c.w),
        }
    }

    /// Builds the lanes from 8 colors.
    #[must_use]
    #[inline]
    pub fn from_vecs(c: [Vec4; 8]) -> Self {
        Self {
            r: f32x8::from(c.map(|c| c.x)),
            g: f32x8::from(c.map(|c| c.y)),
            b: f32x8::from(c.map(|c| c.z)),
            a: f32x8::from(c.map(|c| c.w)),
        }
    }

    /// Lane `i` as a glam vector (r, g, b, a); panics unless `i < 8`.
    #[must_use]
    #[inline]
    pub fn lane(&self, i: usize) -> Vec4 {
        Vec4::new(
            self.r.as_array()[i],
            self.g.as_array()[i],
            self.b.as_array()[i],
            self.a.as_array()[i],
        )
    }

    /// Every channel clamped to [0, 1].
    #[must_use]
    #[inline]
    pub fn clamp01(self) -> Self {
        let c = |v: f32x8| v.fast_max(f32x8::ZERO).fast_min(f32x8::ONE);
        Self {
            r: c(self.r),
            g: c(self.g),
            b: c(self.b),
            a: c(self.a),
        }
    }
}

/// Eight shading points: eye-space positions and normals, and the current color that
/// `GL_COLOR_MATERIAL` tracks (ignored when it is disabled).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PointBatch {
    /// Eye-space positions V.
    pub position: Vec3x8,
    /// Eye-space normals n (used as given unless `GL_NORMALIZE` is on).
    pub normal: Vec3x8,
    /// The per-point current color.
    pub color: ColorX8,
}

impl PointBatch {
    /// A batch with the given positions and normals and OpenGL's initial current color,
    /// white.
    #[must_use]
    #[inline]
    pub fn new(position: Vec3x8, normal: Vec3x8) -> Self {
        Self {
            position,
            normal,
            color: ColorX8::splat(crate::reference::DEFAULT_COLOR),
        }
    }

    /// A batch from 8 points given as positions, normals and current colors (lane `i` is
    /// point `i`): the way to light points one has as glam vectors.
    #[must_use]
    #[inline]
    pub fn from_points(position: [Vec3; 8], normal: [Vec3; 8], color: [Vec4; 8]) -> Self {
        Self {
            position: Vec3x8::from_vecs(position),
            normal: Vec3x8::from_vecs(normal),
            color: ColorX8::from_vecs(color),
        }
    }

    /// A batch of [`Point::PADDING`] in every lane.
    #[must_use]
    #[inline]
    pub fn padding() -> Self {
        let p = Point::PADDING;
        Self {
            position: Vec3x8::splat(p.position),
            normal: Vec3x8::splat(p.normal),
            color: ColorX8::splat(p.color),
        }
    }
}

impl From<[Point; LANES]> for PointBatch {
    /// Lane `i` is point `i`.
    fn from(points: [Point; LANES]) -> Self {
        PointBatch::from_points(
            points.map(|p| p.position),
            points.map(|p| p.normal),
            points.map(|p| p.color),
        )
    }
}

/// The colors of one face for 8 points (see [`crate::reference::FaceColors`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FaceColorsX8 {
    /// The primary color c_pri.
    pub primary: ColorX8,
    /// The secondary color c_sec (zero unless separate specular is on).
    pub secondary: ColorX8,
    /// The color sum a pixel shows.
    pub color: ColorX8,
}

/// The lit result of one batch.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BatchColors {
    /// The front face.
    pub front: FaceColorsX8,
    /// The back face; all zero unless two-sided lighting is on.
    pub back: FaceColorsX8,
}

/// Which of a lit point's colors an output receives.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ColorOutput {
    /// The front color sum (what a pixel shows): the usual choice.
    #[default]
    Color,
    /// The front primary color.
    Primary,
    /// The front secondary color.
    Secondary,
    /// The back color sum (two-sided lighting).
    BackColor,
    /// The back primary color.
    BackPrimary,
    /// The back secondary color.
    BackSecondary,
}

impl ColorOutput {
    /// Every output, in the order of the scene output format.
    pub const ALL: [ColorOutput; 6] = [
        ColorOutput::Color,
        ColorOutput::Primary,
        ColorOutput::Secondary,
        ColorOutput::BackColor,
        ColorOutput::BackPrimary,
        ColorOutput::BackSecondary,
    ];

    /// The output's name in the scene output format (`colors`, `primary`, `secondary`,
    /// `back_colors`, `back_primary`, `back_secondary`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            ColorOutput::Color => "colors",
            ColorOutput::Primary => "primary",
            ColorOutput::Secondary => "secondary",
            ColorOutput::BackColor => "back_colors",
            ColorOutput::BackPrimary => "back_primary",
            ColorOutput::BackSecondary => "back_secondary",
        }
    }

    /// True for the back face's outputs.
    #[must_use]
    pub fn is_back(self) -> bool {
        matches!(
            self,
            ColorOutput::BackColor | ColorOutput::BackPrimary | ColorOutput::BackSecondary
        )
    }

    /// Picks this output's colors from a batch result.
    #[must_use]
    #[inline]
    pub fn select(self, c: &BatchColors) -> &ColorX8 {
        let face = if self.is_back() { &c.back } else { &c.front };
        match self {
            ColorOutput::Color | ColorOutput::BackColor => &face.color,
            ColorOutput::Primary | ColorOutput::BackPrimary => &face.primary,
            ColorOutput::Secondary | ColorOutput::BackSecondary => &face.secondary,
        }
    }
}
