//! The vertex front end: object-space points through the modelview and normal matrices,
//! `GL_RESCALE_NORMAL`, clip coordinates, and lights placed as `glLight` places them.
//!
//! OpenGL lights in eye coordinates: positions, normals and light positions are all
//! transformed by the modelview before the lighting equation sees them. This module holds
//! the prepared [`Transform`] and the scalar definition of the front end; the object-space
//! drivers ([`Shader::shade_object`](crate::Shader::shade_object) and its kin, in
//! [`drivers`](crate::drivers)) load each group of points from any layout, transform it
//! in the backend's SIMD lanes and hand it straight to the kernel in the same pass, so
//! eye-space data never goes through memory.
//!
//! ```text
//! V_eye = (MV (x, y, z, 1)).xyz        n_eye = k M^-T n          clip = (P MV) (x, y, z, 1)
//! ```
//!
//! where M is the upper-left 3×3 of the modelview MV, P the projection, and k the
//! `GL_RESCALE_NORMAL` factor (1 when it is off).
//!
//! # Setup
//!
//! [`Transform::new`] validates a [`TransformState`] (the matrices, and the
//! `GL_RESCALE_NORMAL` enable) and prepares it once, in f64, rounding each prepared matrix
//! to f32 once: M^-T (the inverse-transpose, GL's row-vector `n M^-1`), the rescale factor
//! folded into it, and the product P·MV, which is what Mesa's TnL also transforms vertices
//! by (`_ModelProjectMatrix`). Rejected, as a [`TransformError`] naming the entry or the
//! determinant:
//!
//! - a NaN or infinite entry in either matrix;
//! - a modelview whose upper 3×3 is singular *to f32 precision*: |det M| <=
//!   [`SINGULAR_LIMIT`] · |c0| |c1| |c2|, with c_i the columns of M (the images of the
//!   object axes). The ratio is 1 for orthogonal axes of any lengths and 0 for coplanar
//!   ones; it does not change when an axis is scaled, so a tiny but well-shaped matrix
//!   (uniform scale 1e-10) is accepted while one whose axes are within a few f32 rounding
//!   errors of coplanar (at the precision of its own entries, indistinguishable from a
//!   singular matrix) is not;
//! - an inverse-transpose (times the rescale factor) with an entry that overflows f32.
//!
//! # Decisions
//!
//! - **Eye w is ignored**, as in Mesa (which never divides the eye vertex by w): lighting uses `(MV v).xyz`. Clip coordinates come from P·MV and
//!   are correct for any modelview, projective ones included.
//! - **`GL_RESCALE_NORMAL`** multiplies the transformed normal by
//!   k = 1 / sqrt(m31² + m32² + m33²) from the third row of M^-1 (exact for a uniform scale
//!   times a rotation; for a non-uniform scale it is just that number, as GL specifies).
//!   The fast path folds k into the normal matrix at setup, so it costs nothing per point.
//! - **`GL_NORMALIZE` overrides `GL_RESCALE_NORMAL`**. `GL_NORMALIZE` is the lighting state's
//!   [`LightingState::normalize`] and the kernel applies it after this stage; k is a
//!   positive uniform factor, so normalize(k n) = normalize(n) up to one rounding, and having
//!   both on is the same as `GL_NORMALIZE` alone. The scalar [`reference_vertex`] follows the
//!   GL text literally and skips k when normalizing.
//! - **Eye and clip coordinates saturate at ±`f32::MAX`**: a finite point that overflows f32
//!   when transformed (or whose products overflow with opposite signs, inf − inf) gets
//!   ±`f32::MAX` instead of an infinity or NaN, so finite input never produces NaN colors.
//!   Setup also computes a bound B from the matrices (at most 2^60) below which no input
//!   can overflow; a group of points whose components are all within it, which is every
//!   group of ordinary input, skips the saturation, since it would change nothing.
//! - **A non-finite point stays non-finite**: a point whose object-space position or normal
//!   holds NaN or an infinity gets NaN eye and clip coordinates, eye normal and colors, as
//!   non-finite input does in eye space (not the ±`f32::MAX` saturation would make of it).
//! - **Light placement** ([`Light::placed`], [`Light::set_position`],
//!   [`Light::set_spot_direction`]) is a one-time transform, as `glLightfv`: the position by
//!   the full 4×4 modelview (w included, so a w = 0 light stays directional under an affine
//!   modelview), the spot direction by M itself (not its inverse-transpose; Mesa's
//!   `TRANSFORM_DIRECTION`). Later modelview changes do not move a placed light.
//!
//! # Example
//!
//! ```
//! use gl_lighting::transform::{Transform, TransformState};
//! use gl_lighting::{Light, LightingState, Shader};
//! use glam::{Mat4, Vec3, Vec4};
//!
//! // gluLookAt from (0, 0, 5) toward the origin, then glLightfv(GL_POSITION, (0, 0, 5, 1)):
//! // the light sits at the eye.
//! let view = glam::camera::rh::view::look_at_mat4(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Vec3::Y);
//! let light = Light::point(Vec3::new(0.0, 0.0, 5.0), Vec4::ONE).placed(&view);
//! assert_eq!(light.position, Vec4::new(0.0, 0.0, 0.0, 1.0));
//!
//! let mut lighting = LightingState::with_lights([light]);
//! lighting.light_model.ambient = Vec4::ZERO;
//! let shader = Shader::new(&lighting)?;
//! let transform = Transform::new(&TransformState { modelview: view, ..Default::default() })?;
//!
//! // An object-space point at the origin facing +z faces the light: full diffuse, 0.8.
//! let mut colors = [Vec4::ZERO; 1];
//! shader.shade_object_aos(&transform, &[Vec3::ZERO], &[Vec3::Z], &mut colors)?;
//! assert!((colors[0] - Vec4::new(0.8, 0.8, 0.8, 1.0)).abs().max_element() < 1e-6);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::data::{PointBatch, Vec3x8};
use crate::kernel::lanes::Lanes;
use crate::kernel::{V3, finite_vectors};
use crate::reference::{self, Shaded};
use crate::state::{Light, LightingState};
use core::fmt;
use glam::{DMat3, Mat3, Mat4, Vec3, Vec4};
use wide::f32x8;

impl Light {
    /// This light with its position and spot direction placed through `modelview`, as
    /// `glLightfv(GL_POSITION, ...)` and `glLightfv(GL_SPOT_DIRECTION, ...)` place them when
    /// `modelview` is current: `self.position` and `self.spot_direction` are read as the
    /// values passed to `glLightfv`, and the result holds them in eye coordinates.
    ///
    /// ```
    /// use gl_lighting::Light;
    /// use glam::{Mat4, Vec3, Vec4};
    /// // Moving the scene 5 units away moves a positional light with it, not a directional
    /// // one (w = 0 ignores the translation).
    /// let mv = Mat4::from_translation(Vec3::new(0.0, 0.0, -5.0));
    /// assert_eq!(Light::point(Vec3::Z, Vec4::ONE).placed(&mv).position, Vec4::new(0.0, 0.0, -4.0, 1.0));
    /// assert_eq!(Light::directional(Vec3::Z, Vec4::ONE).placed(&mv).position, Vec4::new(0.0, 0.0, 1.0, 0.0));
    /// ```
    #[must_use]
    pub fn placed(self, modelview: &Mat4) -> Self {
        let mut light = self;
        light.set_position(self.position, modelview);
        light.set_spot_direction(self.spot_direction, modelview);
        light
    }

    /// `glLightfv(GL_POSITION, position)` with `modelview` current: stores the position
    /// transformed by the full 4×4 matrix, w included.
    pub fn set_position(&mut self, position: Vec4, modelview: &Mat4) {
        self.position = modelview.mul_vec4(position);
    }

    /// `glLightfv(GL_SPOT_DIRECTION, direction)` with `modelview` current: stores the
    /// direction transformed by the upper-left 3×3 (not its inverse-transpose).
    pub fn set_spot_direction(&mut self, direction: Vec3, modelview: &Mat4) {
        self.spot_direction = modelview.transform_vector3(direction);
    }
}

/// The transformation state the front end reads: the matrices of `glMatrixMode` /
/// `glLoadMatrix` and the `GL_RESCALE_NORMAL` enable. Defaults are OpenGL's: identity
/// matrices, rescale off.
///
/// `GL_NORMALIZE` is [`LightingState::normalize`], applied by the lighting kernel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TransformState {
    /// `GL_MODELVIEW`: object to eye coordinates.
    pub modelview: Mat4,
    /// `GL_PROJECTION`: eye to clip coordinates. Used only for clip-coordinate output.
    pub projection: Mat4,
    /// `GL_RESCALE_NORMAL`.
    pub rescale_normal: bool,
}

impl Default for TransformState {
    fn default() -> Self {
        Self {
            modelview: Mat4::IDENTITY,
            projection: Mat4::IDENTITY,
            rescale_normal: false,
        }
    }
}

/// [`Transform::new`] rejects a modelview whose upper 3×3 has
/// |det M| <= `SINGULAR_LIMIT` · |c0| |c1| |c2| (columns c_i): 2⁻²⁰ ≈ 9.5e-7, 8 f32 ulps of 1.
/// The matrix's axes are then coplanar to within the rounding of its own entries, so its
/// computed inverse, and every transformed normal, would be noise.
pub const SINGULAR_LIMIT: f64 = 1.0 / (1u32 << 20) as f64;

/// A rejected [`TransformState`]. New kinds may be added, so matches need a wildcard arm.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum TransformError {
    /// A matrix entry is NaN or infinite.
    NotFinite {
        /// `"modelview"` or `"projection"`.
        matrix: &'static str,
        /// The column (glam's `col(column)`), 0 to 3.
        column: usize,
        /// The row within the column, 0 to 3.
        row: usize,
        /// The entry.
        value: f32,
    },
    /// The modelview's upper 3×3 is singular to f32 precision (see [`SINGULAR_LIMIT`]):
    /// normals have no inverse-transpose.
    Singular {
        /// det M, computed in f64 from the f32 entries.
        determinant: f64,
        /// |det M| / (|c0| |c1| |c2|), 0 when a column is zero.
        relative: f64,
    },
    /// An entry of the normal matrix (M^-T, times the rescale factor when
    /// `rescale_normal` is on) does not fit in f32: M is invertible but too small.
    NormalMatrixOverflow {
        /// The largest entry's magnitude, in f64.
        value: f64,
    },
}

impl fmt::Display for TransformError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TransformError::NotFinite {
                matrix,
                column,
                row,
                value,
            } => write!(
                f,
                "{matrix}.col({column})[{row}]: {value} is not a finite number"
            ),
            TransformError::Singular {
                determinant,
                relative,
            } => write!(
                f,
                "modelview: the upper 3x3 is singular (determinant {determinant:e}, \
                 |det| / (|c0| |c1| |c2|) = {relative:e} <= 2^-20), so normals have no \
                 inverse-transpose"
            ),
            TransformError::NormalMatrixOverflow { value } => write!(
                f,
                "modelview: the normal matrix (inverse-transpose of the upper 3x3) has an \
                 entry {value:e} that overflows f32"
            ),
        }
    }
}

impl std::error::Error for TransformError {}

/// The matrices the SIMD front end multiplies by, as `[column][row]` f32 entries
/// (column-major like glam: `modelview[c][r]` is row r of column c), splatted into lanes
/// where they are used.
#[derive(Clone, Copy)]
struct LaneMatrices {
    /// Rows x, y, z of the modelview (eye w is not used by lighting).
    modelview: [[f32; 3]; 4],
    /// The normal matrix, rescale factor folded in.
    normal: [[f32; 3]; 3],
    /// P·MV.
    clip: [[f32; 4]; 4],
    /// B²: an input point whose position and normal components are all at most B in
    /// magnitude cannot overflow the modelview or the normal matrix (see [`input_bound`]).
    bound2: f32,
}

/// A validated [`TransformState`], prepared for the SIMD front end (see the
/// [module docs](self)).
#[derive(Clone)]
pub struct Transform {
    state: TransformState,
    normal_matrix: Mat3,
    rescale_factor: f32,
    modelview_projection: Mat4,
    lanes: LaneMatrices,
}

impl fmt::Debug for Transform {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Transform")
            .field("state", &self.state)
            .field("normal_matrix", &self.normal_matrix)
            .field("rescale_factor", &self.rescale_factor)
            .field("modelview_projection", &self.modelview_projection)
            .finish_non_exhaustive()
    }
}

fn check_finite(matrix: &'static str, m: &Mat4) -> Result<(), TransformError> {
    for column in 0..4 {
        for row in 0..4 {
            let value = m.col(column)[row];
            if !value.is_finite() {
                return Err(TransformError::NotFinite {
                    matrix,
                    column,
                    row,
                    value,
                });
            }
        }
    }
    Ok(())
}

/// Rounds `m` to f32, or reports the largest entry if one overflows.
fn to_f32_normal_matrix(m: DMat3) -> Result<Mat3, TransformError> {
    let rounded = m.as_mat3();
    if rounded.is_finite() {
        Ok(rounded)
    } else {
        let value = m.to_cols_array().iter().fold(0.0f64, |a, v| a.max(v.abs()));
        Err(TransformError::NormalMatrixOverflow { value })
    }
}

impl Transform {
    /// Validates `state` and prepares it (see the [module docs](self) for what is
    /// rejected).
    pub fn new(state: &TransformState) -> Result<Self, TransformError> {
        check_finite("modelview", &state.modelview)?;
        check_finite("projection", &state.projection)?;
        let modelview = state.modelview.as_dmat4();
        let m = DMat3::from_mat4(modelview);
        let determinant = m.determinant();
        let axes = m.x_axis.length() * m.y_axis.length() * m.z_axis.length();
        let relative = if axes > 0.0 {
            determinant.abs() / axes
        } else {
            0.0
        };
        if relative <= SINGULAR_LIMIT {
            return Err(TransformError::Singular {
                determinant,
                relative,
            });
        }
        let inverse = m.inverse();
        let normal = inverse.transpose();
        let rescale = 1.0 / inverse.row(2).length();
        let normal_matrix = to_f32_normal_matrix(normal)?;
        let lane_normal = if state.rescale_normal {
            to_f32_normal_matrix(normal * rescale)?
        } else {
            normal_matrix
        };
        // Finite: both factors are finite and P·MV entries are sums of 4 products of f32s.
        let modelview_projection = (state.projection.as_dmat4() * modelview).as_mat4();
        let mv = &state.modelview;
        let lanes = LaneMatrices {
            modelview: core::array::from_fn(|c| core::array::from_fn(|r| mv.col(c)[r])),
            normal: core::array::from_fn(|c| core::array::from_fn(|r| lane_normal.col(c)[r])),
            clip: core::array::from_fn(|c| {
                core::array::from_fn(|r| modelview_projection.col(c)[r])
            }),
            bound2: input_bound(mv, &lane_normal).powi(2) as f32,
        };
        Ok(Self {
            state: *state,
            normal_matrix,
            rescale_factor: rescale as f32,
            modelview_projection,
            lanes,
        })
    }

    /// The state this transform was prepared from.
    #[must_use]
    pub fn state(&self) -> &TransformState {
        &self.state
    }

    /// The normal matrix M^-T (the inverse-transpose of the modelview's upper 3×3), without
    /// the rescale factor.
    #[must_use]
    pub fn normal_matrix(&self) -> Mat3 {
        self.normal_matrix
    }

    /// The `GL_RESCALE_NORMAL` factor 1 / sqrt(m31² + m32² + m33²) from the third row of
    /// M^-1, whether or not rescaling is enabled.
    #[must_use]
    pub fn rescale_factor(&self) -> f32 {
        self.rescale_factor
    }

    /// P·MV, the matrix clip coordinates are computed with.
    #[must_use]
    pub fn modelview_projection(&self) -> Mat4 {
        self.modelview_projection
    }

    /// Transforms a batch of object-space points to eye space in lanes: positions by the
    /// modelview, normals by the (rescaled) normal matrix; colors pass through. A finite
    /// point's coordinates saturate at ±`f32::MAX`; a point whose position or normal is
    /// not finite gets NaN in both. The object-space drivers compute the same on their
    /// backend's lanes.
    #[must_use]
    pub fn eye_coordinates(&self, object: &PointBatch) -> PointBatch {
        let eye = self.eye_lanes(object.position, object.normal, true);
        PointBatch {
            position: nan_outside(eye.position, eye.finite),
            normal: nan_outside(eye.normal, eye.finite),
            color: object.color,
        }
    }

    /// Clip coordinates (x, y, z, w) of 8 object-space positions, by P·MV, saturated at
    /// ±`f32::MAX`; NaN for a position that is not finite.
    #[must_use]
    pub fn clip_coordinates(&self, object_position: &Vec3x8) -> [f32x8; 4] {
        let p = *object_position;
        self.clip_lanes(p, finite_vectors(p, p))
    }

    /// [`Transform::eye_coordinates`] on any lane type: the eye-space position and normal,
    /// saturated, and the mask of the lanes whose object-space position and normal are
    /// finite (which saturation hides: NaN becomes -`f32::MAX`). The drivers hand that
    /// mask to the kernel in place of its own finite test of the eye coordinates: the same
    /// six fused operations, on the object-space input instead. With `positions` false the
    /// position stays as it came, untransformed: for a state that lights from normals
    /// alone (directional lights, an infinite viewer), whose kernel never reads it.
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    pub(crate) fn eye_lanes<L: Lanes>(&self, p: V3<L>, n: V3<L>, positions: bool) -> EyeLanes<L> {
        let m = &self.lanes.modelview;
        let k = &self.lanes.normal;
        let mut position = if positions {
            V3 {
                x: affine_row(p, m, 0),
                y: affine_row(p, m, 1),
                z: affine_row(p, m, 2),
            }
        } else {
            p
        };
        let mut normal = V3 {
            x: linear_row(n, k, 0),
            y: linear_row(n, k, 1),
            z: linear_row(n, k, 2),
        };
        // |p|² + |n|² <= B² in every lane: finite input that cannot overflow, so the
        // coordinates need no saturation (it would leave them as they are). The same six
        // fused operations as the finite test, which only a group with a lane outside
        // the bound (non-finite or huge input, so rare) goes on to run.
        let sum = n.z.mul_add(
            n.z,
            n.y.mul_add(
                n.y,
                n.x.mul_add(n.x, p.z.mul_add(p.z, p.y.mul_add(p.y, p.x * p.x))),
            ),
        );
        let bounded = sum.simd_le(L::splat(self.lanes.bound2));
        let finite = if bounded.all() {
            bounded
        } else {
            if positions {
                position = saturate3(position);
            }
            normal = saturate3(normal);
            finite_vectors(p, n)
        };
        EyeLanes {
            position,
            normal,
            finite,
        }
    }

    /// [`Transform::clip_coordinates`] on any lane type: NaN outside the lanes `finite`
    /// keeps (the caller's finite test of the object-space point).
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    pub(crate) fn clip_lanes<L: Lanes>(&self, p: V3<L>, finite: L) -> [L; 4] {
        let c = &self.lanes.clip;
        let nan = L::splat(f32::NAN);
        [
            finite.select(affine_row(p, c, 0).saturate(), nan),
            finite.select(affine_row(p, c, 1).saturate(), nan),
            finite.select(affine_row(p, c, 2).saturate(), nan),
            finite.select(affine_row(p, c, 3).saturate(), nan),
        ]
    }
}

/// Row `r` of the matrix `m` (columns x, y, z, translation) applied to (x, y, z, 1),
/// unsaturated. Written out rather than with closures (here and in [`linear_row`]): this
/// runs inside the backends' `#[target_feature]` entry points, which a closure would not
/// inherit.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn affine_row<L: Lanes, const R: usize>(p: V3<L>, m: &[[f32; R]; 4], r: usize) -> L {
    let s = L::splat;
    p.z.mul_add(
        s(m[2][r]),
        p.y.mul_add(s(m[1][r]), p.x.mul_add(s(m[0][r]), s(m[3][r]))),
    )
}

/// Each component of `v` clamped to ±`f32::MAX`, NaN to -`f32::MAX` ([`Lanes::saturate`]).
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn saturate3<L: Lanes>(v: V3<L>) -> V3<L> {
    V3 {
        x: v.x.saturate(),
        y: v.y.saturate(),
        z: v.z.saturate(),
    }
}

/// The largest B (at most 2^60) such that an input point whose position and normal
/// components are all at most B in magnitude overflows neither `modelview`'s rows x, y, z
/// nor `normal`'s: each result is then at most f32::MAX / 4, which leaves room for the
/// rounding of the four fused steps. 0 when a translation alone exceeds that.
fn input_bound(modelview: &Mat4, normal: &Mat3) -> f64 {
    let quarter = f64::from(f32::MAX) / 4.0;
    let mut bound = 2f64.powi(60);
    for r in 0..3 {
        let linear: f64 = (0..3).map(|c| f64::from(modelview.col(c)[r].abs())).sum();
        let translation = f64::from(modelview.col(3)[r].abs());
        let normal_row: f64 = (0..3).map(|c| f64::from(normal.col(c)[r].abs())).sum();
        if translation > quarter {
            return 0.0;
        }
        // A zero row bounds nothing: x / 0 = ∞.
        bound = bound
            .min((quarter - translation) / linear)
            .min(quarter / normal_row);
    }
    bound
}

/// Row `r` of the 3×3 matrix `m` (columns x, y, z) applied to `n`, unsaturated.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn linear_row<L: Lanes>(n: V3<L>, m: &[[f32; 3]; 3], r: usize) -> L {
    let s = L::splat;
    n.z.mul_add(s(m[2][r]), n.y.mul_add(s(m[1][r]), n.x * s(m[0][r])))
}

/// `v` where `keep` is set, NaN elsewhere.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
pub(crate) fn nan_outside<L: Lanes>(v: V3<L>, keep: L) -> V3<L> {
    let nan = L::splat(f32::NAN);
    V3 {
        x: keep.select(v.x, nan),
        y: keep.select(v.y, nan),
        z: keep.select(v.z, nan),
    }
}

/// A group's eye-space coordinates, from [`Transform::eye_lanes`].
#[derive(Clone, Copy)]
pub(crate) struct EyeLanes<L> {
    pub position: V3<L>,
    pub normal: V3<L>,
    /// All-ones in the lanes whose object-space position and normal are finite.
    pub finite: L,
}

/// Per-vertex outputs that a renderer needs besides the colors, filled by
/// [`Shader::shade_front_end`](crate::Shader::shade_front_end) in the same pass. `None`
/// skips an output.
#[derive(Debug, Default)]
pub struct VertexOutputs<'a> {
    /// Clip coordinates, (P·MV) (x, y, z, 1).
    pub clip: Option<&'a mut [Vec4]>,
    /// Eye-space positions, as lighting used them.
    pub eye_position: Option<&'a mut [Vec3]>,
    /// Eye-space normals, as lighting used them: transformed, rescaled, and normalized when
    /// the lighting state has `normalize` (`GL_NORMALIZE`).
    pub eye_normal: Option<&'a mut [Vec3]>,
}

/// One vertex through the scalar front end ([`reference_vertex`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EyeVertex {
    /// The eye-space position, `(MV (x, y, z, 1)).xyz`.
    pub position: Vec3,
    /// The eye-space normal that lighting uses (after rescale or normalize).
    pub normal: Vec3,
    /// The clip coordinates, `P (MV (x, y, z, 1))`.
    pub clip: Vec4,
}

/// The scalar front end for one vertex, written as the GL specification states it with
/// glam, sharing nothing with the prepared [`Transform`]: every result is computed in f64
/// from `state` on each call and rounded once to f32, so it is the exact transform of the
/// f32 input, whatever order another implementation evaluates it in. `normalize` is
/// `GL_NORMALIZE` ([`LightingState::normalize`]); when it is on, the rescale factor is not
/// applied, as GL specifies, and the normal is normalized by the reference path's rule.
///
/// The state is taken as valid ([`Transform::new`]); a singular modelview gives
/// meaningless normals.
pub fn reference_vertex(
    state: &TransformState,
    normalize: bool,
    position: Vec3,
    normal: Vec3,
) -> EyeVertex {
    let mut eye = reference_eye(state, normalize, position, normal);
    if normalize && eye.normal.is_finite() {
        eye.normal = crate::reference::normalize_or_zero(eye.normal);
    }
    eye
}

/// [`reference_vertex`] before `GL_NORMALIZE`, which [`reference::shade_colored`] applies.
fn reference_eye(
    state: &TransformState,
    normalize: bool,
    position: Vec3,
    normal: Vec3,
) -> EyeVertex {
    if !(position.is_finite() && normal.is_finite()) {
        return EyeVertex {
            position: Vec3::NAN,
            normal: Vec3::NAN,
            clip: Vec4::NAN,
        };
    }
    // In f64, each result rounded once to f32: the exact front end, so that the definition
    // does not depend on an evaluation order (the f32 cofactors of an inverse alone are off
    // by a few ulps). f64's range holds every product and sum of f32 values, so nothing
    // overflows before the final rounding.
    let modelview = state.modelview.as_dmat4();
    let eye = modelview * position.as_dvec3().extend(1.0);
    let clip = state.projection.as_dmat4() * eye;
    let inverse = DMat3::from_mat4(modelview).inverse();
    // n M^-1 with n a row vector, i.e. M^-T n.
    let mut normal = inverse.transpose() * normal.as_dvec3();
    if state.rescale_normal && !normalize {
        normal *= 1.0 / inverse.row(2).length();
    }
    // Beyond f32 the conversion gives an infinity, saturated like the SIMD path.
    EyeVertex {
        position: eye.truncate().as_vec3().max(Vec3::MIN).min(Vec3::MAX),
        normal: normal.as_vec3().max(Vec3::MIN).min(Vec3::MAX),
        clip: clip.as_vec4().max(Vec4::MIN).min(Vec4::MAX),
    }
}

/// The scalar equivalent of the SIMD front end for one object-space vertex:
/// [`reference_vertex`], then [`reference::shade_colored`] with the eye-space position and
/// normal. This is the definition the object-space drivers are tested against.
pub fn reference_shade(
    lighting: &LightingState,
    transform: &TransformState,
    position: Vec3,
    normal: Vec3,
    color: Vec4,
) -> Shaded {
    let eye = reference_eye(transform, lighting.normalize, position, normal);
    reference::shade_colored(lighting, eye.position, eye.normal, color)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn input_bound_keeps_every_transformed_component_within_a_quarter_of_f32_max() {
        let quarter = f64::from(f32::MAX) / 4.0;
        // The identity: the cap, 2^60, far below f32::MAX / 4.
        assert_eq!(input_bound(&Mat4::IDENTITY, &Mat3::IDENTITY), 2f64.powi(60));
        // Every entry 1e30: a row of three sums to 3e30, so B = (f32::MAX / 4) / 3e30,
        // and the normal matrix (entries 1e-30) bounds nothing tighter.
        let big = Mat4::from_cols_array(&[1e30; 16]);
        let big3 = Mat3::from_mat4(big);
        let b = input_bound(&big, &Mat3::from_cols_array(&[1e-30; 9]));
        let row = 3.0 * f64::from(1e30f32);
        assert_eq!(b, (quarter - f64::from(1e30f32)) / row);
        // A point at the bound in every component lands at f32::MAX / 4, finite.
        let at = Vec3::splat(b as f32);
        assert!((big3 * at).abs().max_element() <= 1.01 * quarter as f32);
        // The normal matrix bounds it when it is the larger: 1e30 entries there.
        let b = input_bound(&Mat4::IDENTITY, &big3);
        assert_eq!(b, quarter / row);
        // A translation beyond f32::MAX / 4 leaves no room: every group saturates.
        let far = Mat4::from_translation(Vec3::new(0.0, 1e38, 0.0));
        assert_eq!(input_bound(&far, &Mat3::IDENTITY), 0.0);
    }

    #[test]
    fn identity_has_identity_normal_matrix_and_unit_rescale() {
        let t = Transform::new(&TransformState::default()).unwrap();
        assert_eq!(t.normal_matrix(), Mat3::IDENTITY);
        assert_eq!(t.rescale_factor(), 1.0);
        assert_eq!(t.modelview_projection(), Mat4::IDENTITY);
    }

    #[test]
    fn singular_limit_is_applied_relative_to_the_axes() {
        // Uniform scale 1e-10: det 1e-30 but the axes are orthogonal, ratio 1.
        let tiny = TransformState {
            modelview: Mat4::from_scale(Vec3::splat(1e-10)),
            ..Default::default()
        };
        assert!(Transform::new(&tiny).is_ok());
        // Axes (1, 0, 0), (0, 1, 0), (1, 1, 1e-7): det = 1e-7, |c2| = sqrt(2), ratio
        // 7.07e-8 < 2^-20.
        let flat = TransformState {
            modelview: Mat4::from_mat3(Mat3::from_cols(
                Vec3::X,
                Vec3::Y,
                Vec3::new(1.0, 1.0, 1e-7),
            )),
            ..Default::default()
        };
        assert!(matches!(
            Transform::new(&flat),
            Err(TransformError::Singular { relative, .. }) if relative < 1e-7 && relative > 7e-8
        ));
        // (1, 1, 1e-5): det 1e-5, ratio 7.07e-6, accepted.
        let thin = TransformState {
            modelview: Mat4::from_mat3(Mat3::from_cols(
                Vec3::X,
                Vec3::Y,
                Vec3::new(1.0, 1.0, 1e-5),
            )),
            ..Default::default()
        };
        assert!(Transform::new(&thin).is_ok());
    }
}
