//! Slice drivers: shade whole arrays of points, in any layout and any length, through the
//! 8-lane kernel.
//!
//! One generic loop ([`Shader::shade`]) walks the input 8 points at a time (two batches per
//! kernel pass where it can, for instruction-level parallelism). A
//! [`PointSource`] loads each batch from its layout (structure-of-arrays slices, glam
//! vectors, or interleaved [`Vertex`] records) and an [`Output`] stores it (SoA channels,
//! `Vec4`s, or packed RGBA8). The last, partial batch is padded with a harmless point, run
//! through the same kernel, and only its valid lanes are stored: no scalar tail loop, so every
//! point gets bit-for-bit what it would get in a full batch, and nothing is read or written
//! out of bounds. Mismatched lengths are a [`ShadeError`], never a panic.

use crate::batch::{BatchColors, ColorX8, FaceColorsX8, PointBatch, Vec3x8};
use crate::kernel::backend::{LaneTask, MAX_GROUP_BATCHES};
use crate::kernel::lanes::Lanes;
use crate::kernel::prepared::Prepared;
use crate::kernel::{Emit, GroupColors, Points};
use crate::shader::Shader;
use core::fmt;
use glam::{Vec3, Vec3A, Vec4};
use wide::f32x8;

/// Points per batch: the kernel's lane count.
pub const LANES: usize = 8;

/// A slice driver's error.
#[derive(Clone, Debug, PartialEq, Eq)]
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
        }
    }
}

impl std::error::Error for ShadeError {}

fn check(what: &'static str, expected: usize, found: usize) -> Result<(), ShadeError> {
    if expected == found {
        Ok(())
    } else {
        Err(ShadeError::LengthMismatch {
            what,
            expected,
            found,
        })
    }
}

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

/// Where the padding lanes of a partial batch come from: a point in front of the eye with a
/// unit normal, so every padding lane computes finite values.
const PAD_POSITION: Vec3 = Vec3::new(0.0, 0.0, -1.0);
const PAD_NORMAL: Vec3 = Vec3::Z;

/// A layout of input points that the drivers can read in batches of 8.
pub trait PointSource {
    /// The number of points, or an error when the parts of the input disagree.
    fn len(&self) -> Result<usize, ShadeError>;
    /// True when there are no points (or the parts disagree).
    fn is_empty(&self) -> bool {
        !matches!(self.len(), Ok(n) if n > 0)
    }
    /// Loads points `start .. start + count` (`count` <= 8, in bounds) into a batch; lanes
    /// from `count` on are padding.
    fn load(&self, start: usize, count: usize) -> PointBatch;

    /// Not part of the API: which built-in layout this is, if any. The drivers load the
    /// built-in layouts with the backend's own instructions (see [`BuiltinSource`]);
    /// other sources keep the default, `BuiltinSource::None`, and are read through
    /// [`PointSource::load`].
    #[doc(hidden)]
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn builtin(&self) -> BuiltinSource<'_> {
        BuiltinSource::None
    }
}

/// Not part of the API: a built-in layout the drivers move with the backend's
/// instructions. `wide` picks its instructions when the crate is compiled, so the built-in
/// `load`/`store` code is SSE2 in a default x86-64 build even when the kernel runs AVX
/// code; the drivers use these variants to reach the backend's own code instead. Both
/// paths move the same bits.
#[doc(hidden)]
#[derive(Debug)]
pub enum BuiltinSource<'a> {
    /// Interleaved vertices.
    Vertices(&'a [Vertex]),
    /// Any other source.
    None,
}

/// Not part of the API: a built-in color target the drivers store with the backend's
/// instructions (see [`BuiltinSource`]).
#[doc(hidden)]
#[derive(Debug)]
pub enum BuiltinTarget<'a> {
    /// `Vec4` colors.
    Vec4s(&'a mut [Vec4]),
    /// RGBA8 colors.
    Rgba8(&'a mut [[u8; 4]]),
    /// Any other target.
    None,
}

/// Copies `s[start .. start + count]` into 8 lanes, padding with `pad` from `count` on. A
/// full batch is one bounds check and a plain copy, which the compiler turns into vector
/// loads and shuffles.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn gather<T: Copy>(s: &[T], start: usize, count: usize, pad: T) -> [T; LANES] {
    if count == LANES {
        s[start..start + LANES]
            .try_into()
            .expect("a full batch is 8 lanes")
    } else {
        core::array::from_fn(|i| if i < count { s[start + i] } else { pad })
    }
}

/// Loads 8 floats from `s[start..]`, padding with `pad` past `count`.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn load_f32(s: &[f32], start: usize, count: usize, pad: f32) -> f32x8 {
    f32x8::from(gather(s, start, count, pad))
}

/// Structure-of-arrays points: one slice per coordinate, optional per-point colors.
#[derive(Clone, Copy, Debug)]
pub struct SoaPoints<'a> {
    /// Position x, y, z slices.
    pub position: [&'a [f32]; 3],
    /// Normal x, y, z slices.
    pub normal: [&'a [f32]; 3],
    /// Color r, g, b, a slices, for `GL_COLOR_MATERIAL`; `None` means white.
    pub color: Option<[&'a [f32]; 4]>,
}

impl PointSource for SoaPoints<'_> {
    fn len(&self) -> Result<usize, ShadeError> {
        let n = self.position[0].len();
        const NAMES: [&str; 6] = [
            "position.x",
            "position.y",
            "position.z",
            "normal.x",
            "normal.y",
            "normal.z",
        ];
        for (name, s) in NAMES.iter().zip(self.position.iter().chain(&self.normal)) {
            check(name, n, s.len())?;
        }
        if let Some(c) = &self.color {
            for (name, s) in ["color.r", "color.g", "color.b", "color.a"].iter().zip(c) {
                check(name, n, s.len())?;
            }
        }
        Ok(n)
    }

    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn load(&self, start: usize, count: usize) -> PointBatch {
        let [px, py, pz] = self.position;
        let [nx, ny, nz] = self.normal;
        let position = Vec3x8 {
            x: load_f32(px, start, count, PAD_POSITION.x),
            y: load_f32(py, start, count, PAD_POSITION.y),
            z: load_f32(pz, start, count, PAD_POSITION.z),
        };
        let normal = Vec3x8 {
            x: load_f32(nx, start, count, PAD_NORMAL.x),
            y: load_f32(ny, start, count, PAD_NORMAL.y),
            z: load_f32(nz, start, count, PAD_NORMAL.z),
        };
        let mut batch = PointBatch::new(position, normal);
        if let Some([r, g, b, a]) = self.color {
            batch.color = ColorX8 {
                r: load_f32(r, start, count, 1.0),
                g: load_f32(g, start, count, 1.0),
                b: load_f32(b, start, count, 1.0),
                a: load_f32(a, start, count, 1.0),
            };
        }
        batch
    }
}

/// A glam 3-vector an [`AosPoints`] source can hold: [`Vec3`] (12 bytes) or [`Vec3A`]
/// (16 bytes, 16-byte aligned: what glam users keep their vertices in for SIMD).
///
/// Both read the same three floats, so `Vec3` and `Vec3A` input give the same colors, bit for
/// bit. The trait is sealed: the drivers know how to load exactly these two.
pub trait AosVector: Copy + sealed::Sealed {
    /// The vector as a [`Vec3`].
    fn to_vec3(self) -> Vec3;
    /// The vector with these components (the padding point of a partial batch).
    fn from_vec3(v: Vec3) -> Self;
}

mod sealed {
    /// Keeps [`super::AosVector`] to glam's two 3-vectors.
    pub trait Sealed {}
    impl Sealed for glam::Vec3 {}
    impl Sealed for glam::Vec3A {}
}

impl AosVector for Vec3 {
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn to_vec3(self) -> Vec3 {
        self
    }

    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn from_vec3(v: Vec3) -> Self {
        v
    }
}

impl AosVector for Vec3A {
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn to_vec3(self) -> Vec3 {
        Vec3::from(self)
    }

    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn from_vec3(v: Vec3) -> Self {
        Vec3A::from(v)
    }
}

/// Array-of-structures points: glam positions and normals ([`Vec3`] by default, or
/// [`Vec3A`]: see [`AosVector`]), optional colors.
///
/// ```
/// use gl_lighting::glam::{Vec3, Vec3A, Vec4};
/// use gl_lighting::{AosPoints, LightingState, Shader};
///
/// let shader = Shader::new(&LightingState::default())?;
/// let (position, normal) = (vec![Vec3A::new(0.0, 0.0, -2.0)], vec![Vec3A::Z]);
/// let mut colors = vec![Vec4::ZERO];
/// shader.shade(&AosPoints { position: &position, normal: &normal, color: None }, &mut colors)?;
///
/// // The same point as `Vec3` gets the same bits.
/// let mut from_vec3 = vec![Vec4::ZERO];
/// shader.shade_aos(&[Vec3::new(0.0, 0.0, -2.0)], &[Vec3::Z], &mut from_vec3)?;
/// assert_eq!(colors, from_vec3);
/// # Ok::<(), gl_lighting::Error>(())
/// ```
#[derive(Clone, Copy, Debug)]
pub struct AosPoints<'a, V: AosVector = Vec3> {
    /// Eye-space positions.
    pub position: &'a [V],
    /// Eye-space normals.
    pub normal: &'a [V],
    /// Per-point colors for `GL_COLOR_MATERIAL`; `None` means white.
    pub color: Option<&'a [Vec4]>,
}

impl<V: AosVector> PointSource for AosPoints<'_, V> {
    fn len(&self) -> Result<usize, ShadeError> {
        let n = self.position.len();
        check("normal", n, self.normal.len())?;
        if let Some(c) = self.color {
            check("color", n, c.len())?;
        }
        Ok(n)
    }

    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn load(&self, start: usize, count: usize) -> PointBatch {
        let vectors = |s: &[V], pad: Vec3| {
            Vec3x8::from_vecs(gather(s, start, count, V::from_vec3(pad)).map(V::to_vec3))
        };
        let mut batch = PointBatch::new(
            vectors(self.position, PAD_POSITION),
            vectors(self.normal, PAD_NORMAL),
        );
        if let Some(c) = self.color {
            batch.color = ColorX8::from_vecs(gather(c, start, count, Vec4::ONE));
        }
        batch
    }
}

impl PointSource for [Vertex] {
    fn len(&self) -> Result<usize, ShadeError> {
        Ok(<[Vertex]>::len(self))
    }

    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn load(&self, start: usize, count: usize) -> PointBatch {
        let [px, py, pz, nx, ny, nz] = load_vertices::<f32x8>(self, start, count);
        PointBatch::new(
            Vec3x8 {
                x: px,
                y: py,
                z: pz,
            },
            Vec3x8 {
                x: nx,
                y: ny,
                z: nz,
            },
        )
    }

    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn builtin(&self) -> BuiltinSource<'_> {
        BuiltinSource::Vertices(self)
    }
}

/// The padding vertex.
const PAD_VERTEX: Vertex = Vertex {
    position: PAD_POSITION.to_array(),
    normal: PAD_NORMAL.to_array(),
};

/// Vertices `start .. start + count` (`count` at most `L`'s width) as components in
/// lanes of `L`, moved by `L`'s code; lanes from `count` on are padding.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn load_vertices<L: Lanes>(s: &[Vertex], start: usize, count: usize) -> [L; 6] {
    let width = L::BATCHES * LANES;
    if count == width {
        L::load_vertices(&s[start..start + width])
    } else {
        let mut padded = [PAD_VERTEX; MAX_GROUP_BATCHES * LANES];
        padded[..count].copy_from_slice(&s[start..start + count]);
        L::load_vertices(&padded[..width])
    }
}

/// Which of a batch's colors an output receives.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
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

    /// Picks this output's colors from a batch result.
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    pub fn select(self, c: &BatchColors) -> &ColorX8 {
        let face: &FaceColorsX8 = match self {
            ColorOutput::Color | ColorOutput::Primary | ColorOutput::Secondary => &c.front,
            _ => &c.back,
        };
        match self {
            ColorOutput::Color | ColorOutput::BackColor => &face.color,
            ColorOutput::Primary | ColorOutput::BackPrimary => &face.primary,
            ColorOutput::Secondary | ColorOutput::BackSecondary => &face.secondary,
        }
    }
}

/// A place to store colors, 8 lanes at a time.
pub trait ColorTarget {
    /// The number of colors it holds.
    fn len(&self) -> usize;
    /// True when it holds no colors.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Checks that it holds exactly `n` colors; `what` names it in the error.
    fn check_len(&self, what: &'static str, n: usize) -> Result<(), ShadeError> {
        check(what, n, self.len())
    }
    /// Stores lanes `0 .. count` of `c` at `start ..`; the drivers guarantee bounds.
    fn store(&mut self, start: usize, count: usize, c: &ColorX8);

    /// Not part of the API: which built-in target this is, if any (see
    /// [`BuiltinSource`]); other targets keep the default, `BuiltinTarget::None`, and are
    /// written through [`ColorTarget::store`].
    #[doc(hidden)]
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn builtin(&mut self) -> BuiltinTarget<'_> {
        BuiltinTarget::None
    }
}

impl<T: ColorTarget + ?Sized> ColorTarget for &mut T {
    fn len(&self) -> usize {
        (**self).len()
    }

    fn check_len(&self, what: &'static str, n: usize) -> Result<(), ShadeError> {
        (**self).check_len(what, n)
    }

    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn store(&mut self, start: usize, count: usize, c: &ColorX8) {
        (**self).store(start, count, c);
    }

    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn builtin(&mut self) -> BuiltinTarget<'_> {
        (**self).builtin()
    }
}

/// Structure-of-arrays color output: one slice per channel.
#[derive(Debug)]
pub struct SoaColorsMut<'a> {
    /// Red.
    pub r: &'a mut [f32],
    /// Green.
    pub g: &'a mut [f32],
    /// Blue.
    pub b: &'a mut [f32],
    /// Alpha.
    pub a: &'a mut [f32],
}

#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn store_f32(s: &mut [f32], start: usize, count: usize, v: f32x8) {
    s[start..start + count].copy_from_slice(&v.as_array()[..count]);
}

impl ColorTarget for SoaColorsMut<'_> {
    /// The shortest channel's length.
    fn len(&self) -> usize {
        self.r
            .len()
            .min(self.g.len())
            .min(self.b.len())
            .min(self.a.len())
    }

    /// Checks every channel, so that one too long is caught as well as one too short.
    fn check_len(&self, _what: &'static str, n: usize) -> Result<(), ShadeError> {
        check("output.r", n, self.r.len())?;
        check("output.g", n, self.g.len())?;
        check("output.b", n, self.b.len())?;
        check("output.a", n, self.a.len())
    }

    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn store(&mut self, start: usize, count: usize, c: &ColorX8) {
        store_f32(self.r, start, count, c.r);
        store_f32(self.g, start, count, c.g);
        store_f32(self.b, start, count, c.b);
        store_f32(self.a, start, count, c.a);
    }
}

impl ColorTarget for [Vec4] {
    fn len(&self) -> usize {
        <[Vec4]>::len(self)
    }

    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn store(&mut self, start: usize, count: usize, c: &ColorX8) {
        store_lanes::<f32x8, _>(self, start, count, [c.r, c.g, c.b, c.a]);
    }

    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn builtin(&mut self) -> BuiltinTarget<'_> {
        BuiltinTarget::Vec4s(self)
    }
}

/// An element of a built-in target, which `L` stores a whole value at a time. A trait
/// rather than a function argument: a function passed as `impl Fn` is called through a
/// shim compiled without the backend's target features, where its intrinsics stay
/// out-of-line calls.
trait StoreLanes: Copy + Default {
    fn store_lanes<L: Lanes>(c: [L; 4], out: &mut [Self]);
}

impl StoreLanes for Vec4 {
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn store_lanes<L: Lanes>(c: [L; 4], out: &mut [Vec4]) {
        L::store_vec4s(c, out);
    }
}

impl StoreLanes for [u8; 4] {
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn store_lanes<L: Lanes>(c: [L; 4], out: &mut [[u8; 4]]) {
        L::store_rgba8(c, out);
    }
}

/// Stores lanes `0 .. count` of the color `c` at `s[start ..]` with `L`'s code, which
/// writes all of `L`'s lanes: in place when they fit, else through a buffer.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn store_lanes<L: Lanes, T: StoreLanes>(s: &mut [T], start: usize, count: usize, c: [L; 4]) {
    let width = L::BATCHES * LANES;
    if count == width {
        T::store_lanes::<L>(c, &mut s[start..start + width]);
    } else {
        let mut lanes = [T::default(); MAX_GROUP_BATCHES * LANES];
        T::store_lanes::<L>(c, &mut lanes[..width]);
        s[start..start + count].copy_from_slice(&lanes[..count]);
    }
}

/// The RGBA8 value of one color, by the same rule as the RGBA8 driver output.
pub fn rgba8(c: Vec4) -> [u8; 4] {
    let q = |x: f32| (x.clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
    [q(c.x), q(c.y), q(c.z), q(c.w)]
}

impl ColorTarget for [[u8; 4]] {
    fn len(&self) -> usize {
        <[[u8; 4]]>::len(self)
    }

    /// Converts each channel as a GL driver writes an 8-bit framebuffer: clamp to [0, 1],
    /// then round to nearest (`floor(c * 255 + 0.5)`).
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn store(&mut self, start: usize, count: usize, c: &ColorX8) {
        store_lanes::<f32x8, _>(self, start, count, [c.r, c.g, c.b, c.a]);
    }

    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn builtin(&mut self) -> BuiltinTarget<'_> {
        BuiltinTarget::Rgba8(self)
    }
}

/// A `Vec` of colors is the slice it holds, so `&mut Vec<Vec4>` and `&mut Vec<[u8; 4]>`
/// work wherever their slices do (a generic driver argument is not coerced to a slice).
impl<T> ColorTarget for Vec<T>
where
    [T]: ColorTarget,
{
    fn len(&self) -> usize {
        ColorTarget::len(self.as_slice())
    }

    fn check_len(&self, what: &'static str, n: usize) -> Result<(), ShadeError> {
        ColorTarget::check_len(self.as_slice(), what, n)
    }

    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn store(&mut self, start: usize, count: usize, c: &ColorX8) {
        ColorTarget::store(self.as_mut_slice(), start, count, c);
    }

    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn builtin(&mut self) -> BuiltinTarget<'_> {
        ColorTarget::builtin(self.as_mut_slice())
    }
}

/// A set of color targets filled in one pass, each with the output it receives.
pub struct Outputs<'a> {
    targets: Vec<(ColorOutput, Box<dyn ColorTarget + 'a>)>,
}

impl fmt::Debug for Outputs<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list()
            .entries(self.targets.iter().map(|(o, _)| o))
            .finish()
    }
}

impl<'a> Outputs<'a> {
    /// No targets yet.
    pub fn new() -> Self {
        Self {
            targets: Vec::new(),
        }
    }

    /// Adds `target` (for example a `&mut [Vec4]`), which receives `output`.
    pub fn with(mut self, output: ColorOutput, target: impl ColorTarget + 'a) -> Self {
        self.targets.push((output, Box::new(target)));
        self
    }
}

impl Default for Outputs<'_> {
    fn default() -> Self {
        Self::new()
    }
}

/// Where a driver writes a batch: a single [`ColorTarget`] receives the front color sum;
/// [`Outputs`] fills several targets at once.
pub trait Output {
    /// Checks every target against the input length `n`.
    fn check_len(&self, n: usize) -> Result<(), ShadeError>;
    /// Stores lanes `0 .. count` of `c` at `start ..`.
    fn store(&mut self, start: usize, count: usize, c: &BatchColors);

    /// Not part of the API: the built-in target that receives the front color sum, when
    /// this output is one target (see [`BuiltinSource`]).
    #[doc(hidden)]
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn builtin(&mut self) -> BuiltinTarget<'_> {
        BuiltinTarget::None
    }
}

impl<T: ColorTarget + ?Sized> Output for T {
    fn check_len(&self, n: usize) -> Result<(), ShadeError> {
        ColorTarget::check_len(self, "output", n)
    }

    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn store(&mut self, start: usize, count: usize, c: &BatchColors) {
        ColorTarget::store(self, start, count, &c.front.color);
    }

    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn builtin(&mut self) -> BuiltinTarget<'_> {
        ColorTarget::builtin(self)
    }
}

impl Output for Outputs<'_> {
    fn check_len(&self, n: usize) -> Result<(), ShadeError> {
        for (which, t) in &self.targets {
            t.check_len(which.name(), n)?;
        }
        Ok(())
    }

    fn store(&mut self, start: usize, count: usize, c: &BatchColors) {
        for (which, t) in &mut self.targets {
            t.store(start, count, which.select(c));
        }
    }
}

/// One pass of a driver over `n` points: groups of batches while they last, then the
/// backend's smallest unit, whose lanes past the end are padding.
struct Drive<'a, P: ?Sized, O: ?Sized> {
    prepared: &'a Prepared,
    points: &'a P,
    out: &'a mut O,
    n: usize,
}

impl<P: PointSource + ?Sized, O: Output + ?Sized> LaneTask for Drive<'_, P, O> {
    type Output = ();

    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn run<G: Lanes, U: Lanes>(self) {
        let Drive {
            prepared,
            points,
            out,
            n,
        } = self;
        let mut start = 0;
        // Full groups: bit-for-bit the same colors as one unit at a time, with independent
        // work for the core to overlap.
        let width = G::BATCHES * LANES;
        while n - start >= width {
            let p = load::<G, P>(points, start, width);
            prepared.shade_group::<G>(
                &p,
                StoreGroup::<O> {
                    out,
                    start,
                    count: width,
                },
            );
            start += width;
        }
        let width = U::BATCHES * LANES;
        while start < n {
            let count = (n - start).min(width);
            let p = load::<U, P>(points, start, count);
            prepared.shade_group::<U>(&p, StoreGroup::<O> { out, start, count });
            start += width;
        }
    }
}

/// Stores the first `count` points of a group from `start`, built-in targets with the
/// backend's moves.
struct StoreGroup<'a, O: ?Sized> {
    out: &'a mut O,
    start: usize,
    count: usize,
}

impl<O: Output + ?Sized> Emit for StoreGroup<'_, O> {
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn emit<L: Lanes>(&mut self, colors: &GroupColors<L>) {
        let (start, count) = (self.start, self.count);
        match self.out.builtin() {
            BuiltinTarget::Vec4s(s) => store_lanes(s, start, count, colors.front_color()),
            BuiltinTarget::Rgba8(s) => store_lanes(s, start, count, colors.front_color()),
            BuiltinTarget::None => {
                for k in 0..L::BATCHES {
                    let first = k * LANES;
                    if first < count {
                        let c = colors.batch(k);
                        self.out
                            .store(start + first, (count - first).min(LANES), &c);
                    }
                }
            }
        }
    }
}

/// Loads the first `count` points of a group from `start` (the rest is padding), a
/// built-in layout with `L`'s moves. `builtin` is a constant for a concrete source, so
/// the match folds away.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn load<L: Lanes, P: PointSource + ?Sized>(points: &P, start: usize, count: usize) -> Points<L> {
    match points.builtin() {
        BuiltinSource::Vertices(v) => Points::from_components(load_vertices::<L>(v, start, count)),
        BuiltinSource::None => {
            let mut batches = [pad_batch(); MAX_GROUP_BATCHES];
            for (k, batch) in batches[..L::BATCHES].iter_mut().enumerate() {
                let first = k * LANES;
                if first < count {
                    *batch = points.load(start + first, (count - first).min(LANES));
                }
            }
            Points::from_batches(&batches[..L::BATCHES])
        }
    }
}

/// A batch of padding points only.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
fn pad_batch() -> PointBatch {
    PointBatch::new(Vec3x8::splat(PAD_POSITION), Vec3x8::splat(PAD_NORMAL))
}

impl Shader {
    /// Shades every point of `points` into `out`, 8 at a time.
    ///
    /// Fails, before writing anything, when the input slices disagree in length or an
    /// output's length differs from the input's.
    #[inline]
    pub fn shade<P, O>(&self, points: &P, out: &mut O) -> Result<(), ShadeError>
    where
        P: PointSource + ?Sized,
        O: Output + ?Sized,
    {
        let n = points.len()?;
        out.check_len(n)?;
        self.run(Drive {
            prepared: &self.prepared,
            points,
            out,
            n,
        });
        Ok(())
    }

    /// Shades SoA positions and normals into SoA colors (the front color sum).
    pub fn shade_soa(
        &self,
        position: [&[f32]; 3],
        normal: [&[f32]; 3],
        out: &mut SoaColorsMut<'_>,
    ) -> Result<(), ShadeError> {
        self.shade(
            &SoaPoints {
                position,
                normal,
                color: None,
            },
            out,
        )
    }

    /// Shades glam positions and normals ([`Vec3`] or [`Vec3A`]) into `Vec4` colors (the
    /// front color sum).
    pub fn shade_aos<V: AosVector>(
        &self,
        position: &[V],
        normal: &[V],
        out: &mut [Vec4],
    ) -> Result<(), ShadeError> {
        self.shade(
            &AosPoints {
                position,
                normal,
                color: None,
            },
            out,
        )
    }

    /// Shades interleaved vertices into `Vec4` colors (the front color sum).
    pub fn shade_vertices(&self, vertices: &[Vertex], out: &mut [Vec4]) -> Result<(), ShadeError> {
        self.shade(vertices, out)
    }
}
