//! Structure-of-arrays lane types: 8 shading points, or 8 colors, one per SIMD lane.

use glam::{Vec3, Vec4};
use wide::f32x8;

/// Eight 3-vectors in structure-of-arrays form: lane `i` is `(x[i], y[i], z[i])`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vec3x8 {
    /// The x components.
    pub x: f32x8,
    /// The y components.
    pub y: f32x8,
    /// The z components.
    pub z: f32x8,
}

impl Vec3x8 {
    /// All lanes equal to `v`.
    #[must_use]
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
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

    /// Lane-wise dot product.
    #[must_use]
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    pub fn dot(self, o: Self) -> f32x8 {
        self.z.mul_add(o.z, self.y.mul_add(o.y, self.x * o.x))
    }

    /// Lane-wise `self * s`.
    #[must_use]
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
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
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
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
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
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
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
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
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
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
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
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
