//! What the drivers read: [`Source`], the closed list of built-in point layouts
//! (interleaved [`Vertex`] records, glam arrays, structure-of-arrays slices, strided bytes),
//! which the backends load with their own instructions, plus [`PointSource`], the trait a
//! user's own layout implements and the drivers call batch by batch.
//!
//! A driver's generic argument only names its layout ([`AsSource`]); matching the layout
//! and everything per point happen in this crate's compiled code, so a caller's build
//! settings never decide how fast a point is shaded.

use super::ShadeError;
use crate::data::{Point, PointBatch, Vertex};
use core::fmt;
use core::marker::PhantomData;
use glam::{Vec3, Vec3A, Vec4};

/// A layout of input points a user defines: the drivers call [`PointSource::load`] for
/// each batch of 8 (in this crate's optimized code, but through a `dyn` call, so the
/// built-in layouts of [`Source`] are faster where one fits).
pub trait PointSource {
    /// The number of points, or an error when the parts of the input disagree.
    fn len(&self) -> Result<usize, ShadeError>;
    /// True when there are no points (or the parts disagree).
    fn is_empty(&self) -> bool {
        !matches!(self.len(), Ok(n) if n > 0)
    }
    /// Loads points `start .. start + count` (`count` <= 8, in bounds) into a batch; lanes
    /// from `count` on are padding (the drivers never store them).
    fn load(&self, start: usize, count: usize) -> PointBatch;
}

/// The points a driver reads: one of the built-in layouts, or a user's [`PointSource`].
///
/// Every layout gives a point the same bits of color: the drivers only move the floats.
/// New layouts may be added, so matches need a wildcard arm.
#[derive(Clone, Copy)]
#[non_exhaustive]
pub enum Source<'a> {
    /// Interleaved 24-byte vertices.
    Vertices(&'a [Vertex]),
    /// glam [`Vec3`] arrays.
    Aos(AosPoints<'a, Vec3>),
    /// glam [`Vec3A`] arrays.
    AosAligned(AosPoints<'a, Vec3A>),
    /// One slice per coordinate.
    Soa(SoaPoints<'a>),
    /// Streams at any byte stride, such as the fields of a C struct array.
    Strided(StridedPoints<'a>),
    /// A user's layout.
    Custom(&'a (dyn PointSource + Sync)),
}

impl fmt::Debug for Source<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Source::Vertices(v) => f.debug_tuple("Vertices").field(&v.len()).finish(),
            Source::Aos(p) => f.debug_tuple("Aos").field(p).finish(),
            Source::AosAligned(p) => f.debug_tuple("AosAligned").field(p).finish(),
            Source::Soa(p) => f.debug_tuple("Soa").field(p).finish(),
            Source::Strided(p) => f.debug_tuple("Strided").field(p).finish(),
            Source::Custom(_) => f.write_str("Custom(..)"),
        }
    }
}

impl Source<'_> {
    /// The number of points, or an error naming the first part whose length disagrees.
    pub fn len(&self) -> Result<usize, ShadeError> {
        match self {
            Source::Vertices(v) => Ok(v.len()),
            Source::Aos(p) => p.len(),
            Source::AosAligned(p) => p.len(),
            Source::Soa(p) => p.len(),
            Source::Strided(p) => Ok(p.count),
            Source::Custom(p) => p.len(),
        }
    }

    /// True when there are no points (or the parts disagree).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        !matches!(self.len(), Ok(n) if n > 0)
    }
}

/// What the drivers accept as points: anything that names its [`Source`]. Implemented for
/// the built-in layouts and, through [`PointSource`], for every user layout that is `Sync`.
pub trait AsSource {
    /// The layout of these points.
    fn source(&self) -> Source<'_>;
}

impl AsSource for Source<'_> {
    #[inline]
    fn source(&self) -> Source<'_> {
        *self
    }
}

impl AsSource for [Vertex] {
    #[inline]
    fn source(&self) -> Source<'_> {
        Source::Vertices(self)
    }
}

impl AsSource for Vec<Vertex> {
    #[inline]
    fn source(&self) -> Source<'_> {
        Source::Vertices(self)
    }
}

impl<T: PointSource + Sync> AsSource for T {
    #[inline]
    fn source(&self) -> Source<'_> {
        Source::Custom(self)
    }
}

pub(crate) fn check(what: &'static str, expected: usize, found: usize) -> Result<(), ShadeError> {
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

impl<'a> SoaPoints<'a> {
    /// Positions and normals, lit as white (no per-point colors).
    #[must_use]
    pub const fn new(position: [&'a [f32]; 3], normal: [&'a [f32]; 3]) -> Self {
        Self {
            position,
            normal,
            color: None,
        }
    }

    /// The same points with per-point colors (r, g, b, a slices) for `GL_COLOR_MATERIAL`.
    ///
    /// ```
    /// use gl_lighting::SoaPoints;
    ///
    /// let (zero, one) = ([0.0f32; 4], [1.0f32; 4]);
    /// let points = SoaPoints::new([&zero, &zero, &zero], [&zero, &zero, &one])
    ///     .with_color([&one, &zero, &zero, &one]);
    /// assert_eq!(points.len()?, 4);
    /// assert_eq!(points.color, Some([&one[..], &zero[..], &zero[..], &one[..]]));
    /// # Ok::<(), gl_lighting::ShadeError>(())
    /// ```
    #[must_use]
    pub const fn with_color(self, color: [&'a [f32]; 4]) -> Self {
        Self {
            color: Some(color),
            ..self
        }
    }

    /// The number of points, or an error naming the first slice whose length disagrees.
    pub fn len(&self) -> Result<usize, ShadeError> {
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

    /// True when there are no points (or the slices disagree).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        !matches!(self.len(), Ok(n) if n > 0)
    }
}

impl AsSource for SoaPoints<'_> {
    #[inline]
    fn source(&self) -> Source<'_> {
        Source::Soa(*self)
    }
}

/// A glam 3-vector an [`AosPoints`] source can hold: [`Vec3`] (12 bytes) or [`Vec3A`]
/// (16 bytes, 16-byte aligned: what glam users keep their vertices in for SIMD).
///
/// Both read the same three floats, so `Vec3` and `Vec3A` input give the same colors, bit for
/// bit. The trait is sealed: the drivers know how to load exactly these two.
pub trait AosVector: Copy + sealed::Sealed {
    /// The [`Source`] of points held in this vector type.
    fn source(points: AosPoints<'_, Self>) -> Source<'_>;
}

mod sealed {
    /// Keeps [`super::AosVector`] to glam's two 3-vectors.
    pub trait Sealed {}
    impl Sealed for glam::Vec3 {}
    impl Sealed for glam::Vec3A {}
}

impl AosVector for Vec3 {
    #[inline]
    fn source(points: AosPoints<'_, Self>) -> Source<'_> {
        Source::Aos(points)
    }
}

impl AosVector for Vec3A {
    #[inline]
    fn source(points: AosPoints<'_, Self>) -> Source<'_> {
        Source::AosAligned(points)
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
/// shader.shade(&AosPoints::new(&position, &normal), &mut colors)?;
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

impl<'a, V: AosVector> AosPoints<'a, V> {
    /// Positions and normals, lit as white (no per-point colors).
    #[must_use]
    pub const fn new(position: &'a [V], normal: &'a [V]) -> Self {
        Self {
            position,
            normal,
            color: None,
        }
    }

    /// The same points with per-point colors for `GL_COLOR_MATERIAL`.
    #[must_use]
    pub const fn with_color(self, color: &'a [Vec4]) -> Self {
        Self {
            color: Some(color),
            ..self
        }
    }

    /// The number of points, or an error naming the first slice whose length disagrees.
    pub fn len(&self) -> Result<usize, ShadeError> {
        let n = self.position.len();
        check("normal", n, self.normal.len())?;
        if let Some(c) = self.color {
            check("color", n, c.len())?;
        }
        Ok(n)
    }

    /// True when there are no points (or the slices disagree).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        !matches!(self.len(), Ok(n) if n > 0)
    }
}

impl<V: AosVector> AsSource for AosPoints<'_, V> {
    #[inline]
    fn source(&self) -> Source<'_> {
        V::source(*self)
    }
}

/// Where one stream of a [`StridedPoints`] lives in memory: its first element and the
/// bytes from one element to the next.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RawStream {
    /// The first element's first float (any alignment).
    pub ptr: *const u8,
    /// Bytes from one element to the next: at least the element's size (12 for a
    /// position or normal, 16 for an RGBA color).
    pub stride: usize,
}

/// One validated stream: `tail` is how many bytes are readable from the last element's
/// start (at least the element's size), which decides where a backend's 16-byte loads
/// may read the whole group in place.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Stream {
    pub(crate) ptr: *const u8,
    pub(crate) stride: usize,
    pub(crate) tail: usize,
}

/// Points in streams at any byte stride: positions and normals as three floats each and
/// optional RGBA colors as four, each stream with a stride of its own, unaligned. A C
/// struct array `{ float position[3]; float normal[3]; float color[4]; }` is 40-byte
/// records with the streams at offsets 0, 12 and 24.
///
/// Made from a byte slice ([`StridedPoints::interleaved`]) or, for memory that other
/// streams of the same call may write (a C caller's in-place update), from raw pointers
/// ([`StridedPoints::from_raw`]): the drivers read it through raw pointers only.
///
/// ```
/// use gl_lighting::{Light, LightingState, Shader, StridedPoints};
/// use gl_lighting::glam::{Vec3, Vec4};
///
/// // Two 28-byte records: position, normal, then a float the shader does not read.
/// let floats: [f32; 14] = [0.0, 0.0, -5.0, 0.0, 0.0, 1.0, 7.0, 1.0, 0.0, -5.0, 0.0, 0.0, -1.0, 7.0];
/// let bytes: Vec<u8> = floats.iter().flat_map(|f| f.to_ne_bytes()).collect();
/// let points = StridedPoints::interleaved(&bytes, 2, 28, 0, 12, None)?;
///
/// let shader = Shader::new(&LightingState::with_lights([Light::light0()]))?;
/// let mut colors = [Vec4::ZERO; 2];
/// shader.shade(&points, &mut colors[..])?;
/// let mut expected = [Vec4::ZERO; 2];
/// let positions = [Vec3::new(0.0, 0.0, -5.0), Vec3::new(1.0, 0.0, -5.0)];
/// let normals = [Vec3::Z, Vec3::NEG_Z];
/// shader.shade_aos(&positions, &normals, &mut expected)?;
/// assert_eq!(colors, expected);
/// # Ok::<(), gl_lighting::Error>(())
/// ```
#[derive(Clone, Copy, Debug)]
pub struct StridedPoints<'a> {
    pub(crate) count: usize,
    pub(crate) position: Stream,
    pub(crate) normal: Stream,
    pub(crate) color: Option<Stream>,
    borrow: PhantomData<&'a [u8]>,
}

// SAFETY: a `StridedPoints` is a read-only view of memory that stays readable and unwritten
// (except through the outputs of the same call) for 'a, like the `&'a [u8]` it stands for,
// which is `Send` and `Sync`: `interleaved` borrows one, and `from_raw`'s caller promises
// as much.
unsafe impl Send for StridedPoints<'_> {}
// SAFETY: as for `Send`.
unsafe impl Sync for StridedPoints<'_> {}

/// The bytes `count` elements of `size` bytes span at `stride`, if that fits in `isize`.
pub(crate) fn extent(count: usize, stride: usize, size: usize) -> Option<usize> {
    match count {
        0 => Some(0),
        n => (n - 1)
            .checked_mul(stride)
            .and_then(|b| b.checked_add(size))
            .filter(|&b| b <= isize::MAX as usize),
    }
}

/// Fails when `count` elements of `size` bytes, `stride` apart from byte `offset`, do not
/// fit in `available` bytes (or their extent does not fit in `isize`). No elements need no
/// bytes, wherever their offset: the rule of every strided stream, input or output.
pub(crate) fn check_fits(
    what: &'static str,
    count: usize,
    stride: usize,
    size: usize,
    offset: usize,
    available: usize,
) -> Result<(), ShadeError> {
    let needed = match count {
        0 => Some(0),
        _ => extent(count, stride, size).and_then(|e| e.checked_add(offset)),
    }
    .ok_or(ShadeError::TooLarge {
        what,
        count,
        stride,
    })?;
    if needed > available {
        return Err(ShadeError::OutOfBounds {
            what,
            needed,
            available,
        });
    }
    Ok(())
}

/// Fails when elements of `size` bytes at `stride` would overlap.
pub(crate) fn check_stride(
    what: &'static str,
    stride: usize,
    size: usize,
) -> Result<(), ShadeError> {
    if stride < size {
        Err(ShadeError::StrideTooSmall {
            what,
            stride,
            element: size,
        })
    } else {
        Ok(())
    }
}

impl<'a> StridedPoints<'a> {
    /// `count` records `stride` bytes apart in `bytes`, each with the position's three
    /// floats at byte `position` of the record, the normal's at `normal` and, if given, an
    /// RGBA color's four floats at `color`.
    ///
    /// Fails when the stride is smaller than a stream's element or a stream's last element
    /// ends past `bytes` (zero records need no bytes, at any offsets).
    pub fn interleaved(
        bytes: &'a [u8],
        count: usize,
        stride: usize,
        position: usize,
        normal: usize,
        color: Option<usize>,
    ) -> Result<Self, ShadeError> {
        let stream = |what: &'static str, offset: usize, size: usize| {
            check_stride(what, stride, size)?;
            check_fits(what, count, stride, size, offset, bytes.len())?;
            // For an empty input, the end of `bytes` (never read); else the last element
            // starts in bounds, as `needed` shows.
            let (start, tail) = match count {
                0 => (bytes.len(), size),
                n => (offset, bytes.len() - (offset + (n - 1) * stride)),
            };
            Ok(Stream {
                ptr: bytes[start..].as_ptr(),
                stride,
                tail,
            })
        };
        Ok(Self {
            count,
            position: stream("position", position, 12)?,
            normal: stream("normal", normal, 12)?,
            color: color.map(|c| stream("color", c, 16)).transpose()?,
            borrow: PhantomData,
        })
    }

    /// `count` points whose streams are at `position`, `normal` and `color` (optional).
    ///
    /// Fails when a stride is smaller than its element (12 bytes for a position or normal,
    /// 16 for a color) or a stream spans more than `isize::MAX` bytes.
    ///
    /// # Safety
    ///
    /// For `'a`, each stream's bytes from `ptr` to the end of its last element
    /// (`(count - 1) * stride` + 12 bytes, or + 16 for colors) are readable, and nothing
    /// writes them except the outputs of the driver call they are passed to. The drivers
    /// read every input of a group of points before they store its colors, so an output
    /// may update a stream in place, as long as the call has at most 16 targets (a call
    /// with more runs several passes over the input).
    pub unsafe fn from_raw(
        count: usize,
        position: RawStream,
        normal: RawStream,
        color: Option<RawStream>,
    ) -> Result<Self, ShadeError> {
        let stream = |what: &'static str, s: RawStream, size: usize| {
            check_stride(what, s.stride, size)?;
            extent(count, s.stride, size).ok_or(ShadeError::TooLarge {
                what,
                count,
                stride: s.stride,
            })?;
            Ok(Stream {
                ptr: s.ptr,
                stride: s.stride,
                tail: size,
            })
        };
        Ok(Self {
            count,
            position: stream("position", position, 12)?,
            normal: stream("normal", normal, 12)?,
            color: color.map(|c| stream("color", c, 16)).transpose()?,
            borrow: PhantomData,
        })
    }

    /// The number of points.
    #[must_use]
    pub fn len(&self) -> usize {
        self.count
    }

    /// True when there are no points.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }
}

impl AsSource for StridedPoints<'_> {
    #[inline]
    fn source(&self) -> Source<'_> {
        Source::Strided(*self)
    }
}

/// Points as columns of glam vectors, with their colors: the one way to turn a list of
/// [`Point`]s (a scene's vertices, a test's cases) into driver input.
///
/// ```
/// use gl_lighting::{LightingState, Point, PointColumns, Shader};
/// use gl_lighting::glam::{Vec3, Vec4};
///
/// let points = [Point::new(Vec3::new(0.0, 0.0, -2.0), Vec3::Z).with_color(Vec4::ONE)];
/// let columns = PointColumns::new(&points);
/// let mut colors = vec![Vec4::ZERO; columns.len()];
/// Shader::new(&LightingState::default())?.shade(&columns, &mut colors)?;
/// # Ok::<(), gl_lighting::Error>(())
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PointColumns {
    position: Vec<Vec3>,
    normal: Vec<Vec3>,
    color: Vec<Vec4>,
}

impl PointColumns {
    /// The columns of `points`.
    #[must_use]
    pub fn new(points: &[Point]) -> Self {
        points.iter().copied().collect()
    }

    /// The number of points.
    #[must_use]
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// True when there are no points.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// The columns as driver input, colors included.
    #[must_use]
    pub fn points(&self) -> AosPoints<'_> {
        AosPoints::new(&self.position, &self.normal).with_color(&self.color)
    }
}

impl FromIterator<Point> for PointColumns {
    fn from_iter<I: IntoIterator<Item = Point>>(points: I) -> Self {
        let mut columns = PointColumns::default();
        for p in points {
            columns.position.push(p.position);
            columns.normal.push(p.normal);
            columns.color.push(p.color);
        }
        columns
    }
}

impl AsSource for PointColumns {
    #[inline]
    fn source(&self) -> Source<'_> {
        Source::Aos(self.points())
    }
}
