//! Where the drivers write: [`Target`], the closed list of built-in color layouts (`Vec4`
//! and RGBA8 slices, structure-of-arrays channels, strided bytes), which the backends
//! store with their own instructions, plus [`ColorTarget`], the trait a user's own layout
//! implements. [`Output`] is what a driver's output argument is: one target (which
//! receives the front color sum) or several, each with the [`ColorOutput`] it receives
//! ([`Outputs`]).

use super::ShadeError;
use super::sources::{check, check_fits, check_stride, extent};
use crate::data::{ColorOutput, ColorX8};
use core::fmt;
use core::marker::PhantomData;
use glam::Vec4;

/// A place for colors that a user defines: the drivers call [`ColorTarget::store`] for
/// each batch of 8.
pub trait ColorTarget {
    /// The number of colors it holds.
    fn len(&self) -> usize;
    /// True when it holds no colors.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Stores lanes `0 .. count` of `c` at `start ..`; the drivers guarantee bounds.
    fn store(&mut self, start: usize, count: usize, c: &ColorX8);
}

/// How a strided target encodes a color.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ColorFormat {
    /// Four floats, r, g, b, a (16 bytes).
    #[default]
    Float,
    /// Four bytes, r, g, b, a, by [`rgba8`]'s rule.
    Rgba8,
}

impl ColorFormat {
    /// The bytes one color takes.
    #[must_use]
    pub fn size(self) -> usize {
        match self {
            ColorFormat::Float => 16,
            ColorFormat::Rgba8 => 4,
        }
    }
}

/// The RGBA8 value of one color, by the same rule as the RGBA8 driver output: each channel
/// clamped to [0, 1], then rounded to nearest (`floor(c * 255 + 0.5)`), as a GL driver
/// writes an 8-bit framebuffer.
#[must_use]
pub fn rgba8(c: Vec4) -> [u8; 4] {
    let q = |x: f32| (x.clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
    [q(c.x), q(c.y), q(c.z), q(c.w)]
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

impl SoaColorsMut<'_> {
    /// The same channels, borrowed again.
    #[must_use]
    pub fn reborrow(&mut self) -> SoaColorsMut<'_> {
        SoaColorsMut {
            r: &mut *self.r,
            g: &mut *self.g,
            b: &mut *self.b,
            a: &mut *self.a,
        }
    }
}

/// Colors at any byte stride, as floats or RGBA8, unaligned: the color field of a C struct
/// array, for example.
///
/// Made from a byte slice ([`StridedColors::new`]) or, for memory that an input stream of
/// the same call may read (a C caller's in-place update), from a raw pointer
/// ([`StridedColors::from_raw`]): the drivers write it through raw pointers only, each
/// color's bytes and nothing between them.
#[derive(Debug)]
pub struct StridedColors<'a> {
    pub(crate) ptr: *mut u8,
    pub(crate) count: usize,
    pub(crate) stride: usize,
    pub(crate) format: ColorFormat,
    borrow: PhantomData<&'a mut [u8]>,
}

// SAFETY: a `StridedColors` is an exclusive view of memory writable for 'a, like the
// `&'a mut [u8]` it stands for, which is `Send` and `Sync`: `new` borrows one, and
// `from_raw`'s caller promises as much.
unsafe impl Send for StridedColors<'_> {}
// SAFETY: as for `Send`; a shared `&StridedColors` gives no access to the colors.
unsafe impl Sync for StridedColors<'_> {}

impl<'a> StridedColors<'a> {
    /// `count` colors in `bytes`, the first at byte `offset`, `stride` bytes apart.
    ///
    /// Fails when the stride is smaller than a color or the last color ends past `bytes`
    /// (zero colors need no bytes, at any offset).
    pub fn new(
        bytes: &'a mut [u8],
        count: usize,
        offset: usize,
        stride: usize,
        format: ColorFormat,
    ) -> Result<Self, ShadeError> {
        let what = "colors";
        check_stride(what, stride, format.size())?;
        check_fits(what, count, stride, format.size(), offset, bytes.len())?;
        let available = bytes.len();
        Ok(Self {
            ptr: bytes[offset.min(available)..].as_mut_ptr(),
            count,
            stride,
            format,
            borrow: PhantomData,
        })
    }

    /// `count` colors at `ptr`, `stride` bytes apart.
    ///
    /// Fails when the stride is smaller than a color or the colors span more than
    /// `isize::MAX` bytes.
    ///
    /// # Safety
    ///
    /// For `'a`, the `count` colors (`ptr + i * stride`, [`ColorFormat::size`] bytes each)
    /// are writable, and nothing else reads or writes them except the input streams of the
    /// driver call they are passed to.
    pub unsafe fn from_raw(
        ptr: *mut u8,
        count: usize,
        stride: usize,
        format: ColorFormat,
    ) -> Result<Self, ShadeError> {
        let what = "colors";
        check_stride(what, stride, format.size())?;
        extent(count, stride, format.size()).ok_or(ShadeError::TooLarge {
            what,
            count,
            stride,
        })?;
        Ok(Self {
            ptr,
            count,
            stride,
            format,
            borrow: PhantomData,
        })
    }

    /// The number of colors.
    #[must_use]
    pub fn len(&self) -> usize {
        self.count
    }

    /// True when it holds no colors.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// The same colors, borrowed again.
    #[must_use]
    pub fn reborrow(&mut self) -> StridedColors<'_> {
        StridedColors {
            borrow: PhantomData,
            ..*self
        }
    }
}

/// The colors a driver writes: one of the built-in layouts, or a user's [`ColorTarget`].
/// New layouts may be added, so matches need a wildcard arm.
#[non_exhaustive]
pub enum Target<'a> {
    /// `Vec4` colors.
    Vec4(&'a mut [Vec4]),
    /// RGBA8 colors (see [`rgba8`]).
    Rgba8(&'a mut [[u8; 4]]),
    /// One slice per channel.
    Soa(SoaColorsMut<'a>),
    /// Colors at any byte stride.
    Strided(StridedColors<'a>),
    /// A user's layout.
    Custom(&'a mut dyn ColorTarget),
}

impl fmt::Debug for Target<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Target::Vec4(s) => f.debug_tuple("Vec4").field(&s.len()).finish(),
            Target::Rgba8(s) => f.debug_tuple("Rgba8").field(&s.len()).finish(),
            Target::Soa(s) => f.debug_tuple("Soa").field(&s.r.len()).finish(),
            Target::Strided(s) => f.debug_tuple("Strided").field(s).finish(),
            Target::Custom(t) => f.debug_tuple("Custom").field(&t.len()).finish(),
        }
    }
}

impl Target<'_> {
    /// The same target, borrowed again.
    #[must_use]
    pub fn reborrow(&mut self) -> Target<'_> {
        match self {
            Target::Vec4(s) => Target::Vec4(s),
            Target::Rgba8(s) => Target::Rgba8(s),
            Target::Soa(s) => Target::Soa(s.reborrow()),
            Target::Strided(s) => Target::Strided(s.reborrow()),
            Target::Custom(t) => Target::Custom(&mut **t),
        }
    }

    /// Checks that it holds exactly `n` colors (every channel, for SoA); `what` names it in
    /// the error.
    pub fn check_len(&self, what: &'static str, n: usize) -> Result<(), ShadeError> {
        match self {
            Target::Vec4(s) => check(what, n, s.len()),
            Target::Rgba8(s) => check(what, n, s.len()),
            Target::Soa(s) => {
                check("output.r", n, s.r.len())?;
                check("output.g", n, s.g.len())?;
                check("output.b", n, s.b.len())?;
                check("output.a", n, s.a.len())
            }
            Target::Strided(s) => check(what, n, s.count),
            Target::Custom(t) => check(what, n, t.len()),
        }
    }
}

impl<'a> From<&'a mut [Vec4]> for Target<'a> {
    fn from(s: &'a mut [Vec4]) -> Self {
        Target::Vec4(s)
    }
}

impl<'a> From<&'a mut Vec<Vec4>> for Target<'a> {
    fn from(s: &'a mut Vec<Vec4>) -> Self {
        Target::Vec4(s)
    }
}

impl<'a> From<&'a mut [[u8; 4]]> for Target<'a> {
    fn from(s: &'a mut [[u8; 4]]) -> Self {
        Target::Rgba8(s)
    }
}

impl<'a> From<&'a mut Vec<[u8; 4]>> for Target<'a> {
    fn from(s: &'a mut Vec<[u8; 4]>) -> Self {
        Target::Rgba8(s)
    }
}

impl<'a> From<SoaColorsMut<'a>> for Target<'a> {
    fn from(s: SoaColorsMut<'a>) -> Self {
        Target::Soa(s)
    }
}

impl<'a> From<&'a mut SoaColorsMut<'_>> for Target<'a> {
    fn from(s: &'a mut SoaColorsMut<'_>) -> Self {
        Target::Soa(s.reborrow())
    }
}

impl<'a> From<&'a mut StridedColors<'_>> for Target<'a> {
    fn from(s: &'a mut StridedColors<'_>) -> Self {
        Target::Strided(s.reborrow())
    }
}

impl<'a> From<StridedColors<'a>> for Target<'a> {
    fn from(s: StridedColors<'a>) -> Self {
        Target::Strided(s)
    }
}

impl<'a, T: ColorTarget> From<&'a mut T> for Target<'a> {
    fn from(t: &'a mut T) -> Self {
        Target::Custom(t)
    }
}

/// What a driver writes to: it lends its [`Target`]s, each with the [`ColorOutput`] it
/// receives, for the duration of the call. One target receives the front color sum.
pub trait Output {
    /// Calls `f` with this output's targets.
    fn with_targets<R>(&mut self, f: impl FnOnce(&mut [(ColorOutput, Target<'_>)]) -> R) -> R;
}

/// One target, the front color sum.
fn one<R>(t: Target<'_>, f: impl FnOnce(&mut [(ColorOutput, Target<'_>)]) -> R) -> R {
    f(&mut [(ColorOutput::Color, t)])
}

impl Output for [Vec4] {
    #[inline]
    fn with_targets<R>(&mut self, f: impl FnOnce(&mut [(ColorOutput, Target<'_>)]) -> R) -> R {
        one(Target::Vec4(self), f)
    }
}

impl Output for Vec<Vec4> {
    #[inline]
    fn with_targets<R>(&mut self, f: impl FnOnce(&mut [(ColorOutput, Target<'_>)]) -> R) -> R {
        one(Target::Vec4(self), f)
    }
}

impl<const N: usize> Output for [Vec4; N] {
    #[inline]
    fn with_targets<R>(&mut self, f: impl FnOnce(&mut [(ColorOutput, Target<'_>)]) -> R) -> R {
        one(Target::Vec4(self), f)
    }
}

impl<const N: usize> Output for [[u8; 4]; N] {
    #[inline]
    fn with_targets<R>(&mut self, f: impl FnOnce(&mut [(ColorOutput, Target<'_>)]) -> R) -> R {
        one(Target::Rgba8(self), f)
    }
}

impl Output for [[u8; 4]] {
    #[inline]
    fn with_targets<R>(&mut self, f: impl FnOnce(&mut [(ColorOutput, Target<'_>)]) -> R) -> R {
        one(Target::Rgba8(self), f)
    }
}

impl Output for Vec<[u8; 4]> {
    #[inline]
    fn with_targets<R>(&mut self, f: impl FnOnce(&mut [(ColorOutput, Target<'_>)]) -> R) -> R {
        one(Target::Rgba8(self), f)
    }
}

impl Output for SoaColorsMut<'_> {
    #[inline]
    fn with_targets<R>(&mut self, f: impl FnOnce(&mut [(ColorOutput, Target<'_>)]) -> R) -> R {
        one(Target::Soa(self.reborrow()), f)
    }
}

impl Output for StridedColors<'_> {
    #[inline]
    fn with_targets<R>(&mut self, f: impl FnOnce(&mut [(ColorOutput, Target<'_>)]) -> R) -> R {
        one(Target::Strided(self.reborrow()), f)
    }
}

impl Output for Target<'_> {
    #[inline]
    fn with_targets<R>(&mut self, f: impl FnOnce(&mut [(ColorOutput, Target<'_>)]) -> R) -> R {
        one(self.reborrow(), f)
    }
}

impl<T: ColorTarget> Output for T {
    #[inline]
    fn with_targets<R>(&mut self, f: impl FnOnce(&mut [(ColorOutput, Target<'_>)]) -> R) -> R {
        one(Target::Custom(self), f)
    }
}

/// A slice of targets, each with its output, is an output: what a caller that must not
/// allocate (the C API) builds on the stack.
impl Output for [(ColorOutput, Target<'_>)] {
    #[inline]
    fn with_targets<R>(&mut self, f: impl FnOnce(&mut [(ColorOutput, Target<'_>)]) -> R) -> R {
        f(self)
    }
}

/// A set of color targets filled in one pass, each with the output it receives.
///
/// ```
/// use gl_lighting::glam::{Vec3, Vec4};
/// use gl_lighting::{AosPoints, ColorOutput, LightingState, Outputs, Shader};
///
/// let shader = Shader::new(&LightingState::default())?;
/// let (mut colors, mut rgba8) = (vec![Vec4::ZERO; 1], vec![[0u8; 4]; 1]);
/// let mut outputs = Outputs::new()
///     .with(ColorOutput::Color, &mut colors)
///     .with(ColorOutput::Primary, &mut rgba8);
/// let (position, normal) = ([Vec3::new(0.0, 0.0, -1.0)], [Vec3::Z]);
/// let points = AosPoints::new(&position, &normal);
/// shader.shade(&points, &mut outputs)?;
/// # Ok::<(), gl_lighting::Error>(())
/// ```
#[derive(Debug, Default)]
pub struct Outputs<'a> {
    targets: Vec<(ColorOutput, Target<'a>)>,
}

impl<'a> Outputs<'a> {
    /// No targets yet.
    #[must_use]
    pub fn new() -> Self {
        Self {
            targets: Vec::new(),
        }
    }

    /// Adds `target` (for example a `&mut [Vec4]`), which receives `output`.
    #[must_use]
    pub fn with(mut self, output: ColorOutput, target: impl Into<Target<'a>>) -> Self {
        self.targets.push((output, target.into()));
        self
    }

    /// Adds `target`, which receives `output`.
    pub fn push(&mut self, output: ColorOutput, target: impl Into<Target<'a>>) {
        self.targets.push((output, target.into()));
    }

    /// The number of targets.
    #[must_use]
    pub fn len(&self) -> usize {
        self.targets.len()
    }

    /// True when there are no targets.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.targets.is_empty()
    }
}

impl Output for Outputs<'_> {
    #[inline]
    fn with_targets<R>(&mut self, f: impl FnOnce(&mut [(ColorOutput, Target<'_>)]) -> R) -> R {
        f(&mut self.targets)
    }
}
