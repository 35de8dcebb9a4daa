//! Shading: the point and output descriptions ([`GlLightingPoints`], [`GlLightingOutput`],
//! the `GL_LIGHTING_STREAM_*` and `GL_LIGHTING_FORMAT_*` values), their validation, and the
//! two entry points [`gl_lighting_shade`] and [`gl_lighting_shade_object`]. Every stream is
//! checked up front (NULL, stride, byte extent against `PTRDIFF_MAX` and the end of the
//! address space, counts, enumerants), before a point is read or a color written; the
//! validated streams become the crate's [`StridedPoints`] and [`StridedColors`], which its
//! pass reads and writes through raw pointers only (so inputs and outputs may share one
//! interleaved C struct) with the backends' own strided loads and stores. The targets are
//! a stack array of at most [`GL_LIGHTING_MAX_OUTPUTS`]: a successful call allocates
//! nothing; only a failure formats its message.

use crate::state::{GlLightingShader, GlLightingTransform};
use crate::status::{Failure, GlLightingStatus, arg};
use core::ffi::c_void;
use gl_lighting::glam::Mat4;
use gl_lighting::transform::{Transform, TransformState};
use gl_lighting::{ColorFormat, ColorOutput, RawStream, StridedColors, StridedPoints, Target};
use std::borrow::Cow;

/// Output stream: the front color sum, what a pixel shows (0, so a zeroed output is it).
pub const GL_LIGHTING_STREAM_COLOR: u32 = 0;
/// Output stream: the front primary color.
pub const GL_LIGHTING_STREAM_PRIMARY: u32 = 1;
/// Output stream: the front secondary color (zero unless separate specular is on).
pub const GL_LIGHTING_STREAM_SECONDARY: u32 = 2;
/// Output stream: the back color sum (zero unless two-sided lighting is on).
pub const GL_LIGHTING_STREAM_BACK_COLOR: u32 = 3;
/// Output stream: the back primary color.
pub const GL_LIGHTING_STREAM_BACK_PRIMARY: u32 = 4;
/// Output stream: the back secondary color.
pub const GL_LIGHTING_STREAM_BACK_SECONDARY: u32 = 5;

/// Output format: 4 floats r, g, b, a (16 bytes per element; 0, the default).
pub const GL_LIGHTING_FORMAT_RGBA32F: u32 = 0;
/// Output format: 4 bytes r, g, b, a, each channel clamped to [0, 1] and rounded as
/// `floor(c * 255 + 0.5)`, as a GL driver writes an 8-bit framebuffer.
pub const GL_LIGHTING_FORMAT_RGBA8: u32 = 1;

/// The most outputs one `gl_lighting_shade` call fills: all of them in one pass over the
/// points, each group of points read before any of its colors is stored, which is what
/// makes an in-place update (outputs in the same structs as the inputs) work. More is
/// `GL_LIGHTING_STATUS_LENGTH_MISMATCH`. (Six streams in two formats each are 12.)
pub const GL_LIGHTING_MAX_OUTPUTS: usize = 16;

/// The points to light: `count` points, each stream read at `pointer + i * stride` (bytes).
///
/// A position and a normal are 3 floats (12 bytes), a color 4 floats (16 bytes). Strides
/// are in bytes, so the streams of an interleaved vertex struct are
/// `&v[0].position, sizeof v[0]`, `&v[0].normal, sizeof v[0]`, without copying. No
/// alignment is required, and every stride runs within a few percent of the packed one (an
/// odd stride whose rows cross cache lines costs the most: about 6% at 45 bytes with
/// AVX-512). Every stride must
/// be at least its element's size (0 is rejected): elements of one stream never overlap.
/// Streams may overlap each other.
///
/// A stream is read anywhere from its pointer to the end of its last element, the bytes
/// between elements included (the loads move 16 bytes where a position or normal has
/// 12): all of them must be readable, and no other thread may write them during the call.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct GlLightingPoints {
    /// The number of points.
    pub count: usize,
    /// Eye-space positions (object-space for `gl_lighting_shade_object`), 3 floats each.
    /// Never NULL, even when `count` is 0.
    pub position: *const c_void,
    /// Bytes from one position to the next, at least 12.
    pub position_stride: usize,
    /// Normals, 3 floats each, used as given unless `normalize` is set. Never NULL.
    pub normal: *const c_void,
    /// Bytes from one normal to the next, at least 12.
    pub normal_stride: usize,
    /// The per-point current color, 4 floats each, read only when `GL_COLOR_MATERIAL` is
    /// enabled; NULL means white, OpenGL's initial current color.
    pub color: *const c_void,
    /// Bytes from one color to the next: when `color` is not NULL, at least 16 and checked
    /// like the other strides whether or not color material is enabled; ignored when
    /// `color` is NULL.
    pub color_stride: usize,
}

/// One output stream: `count` colors written at `data + i * stride` (bytes).
///
/// A zeroed struct asks for the front color sum as floats (`GL_LIGHTING_STREAM_COLOR`,
/// `GL_LIGHTING_FORMAT_RGBA32F`). No alignment is required. Only each color's own bytes
/// are written, never the bytes between them.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct GlLightingOutput {
    /// Which colors: a `GL_LIGHTING_STREAM_*` value.
    pub stream: u32,
    /// How they are stored: `GL_LIGHTING_FORMAT_RGBA32F` (16 bytes) or
    /// `GL_LIGHTING_FORMAT_RGBA8` (4 bytes).
    pub format: u32,
    /// Where the first color goes. Never NULL.
    pub data: *mut c_void,
    /// Bytes from one color to the next, at least the format's size.
    pub stride: usize,
    /// The number of colors the caller expects to be written: must equal the points'
    /// `count` (a check that the caller sized this output for this draw).
    pub count: usize,
}

/// Which stream a check is about, named in its message only when it fails (so the success
/// path formats nothing).
#[derive(Clone, Copy, Debug)]
enum Field {
    Position,
    Normal,
    Color,
    /// `outputs[i]`.
    Output(usize),
}

impl Field {
    /// The pointer's name, e.g. `points.position` or `outputs[2].data`.
    fn pointer(self) -> Cow<'static, str> {
        match self {
            Field::Position => "points.position".into(),
            Field::Normal => "points.normal".into(),
            Field::Color => "points.color".into(),
            Field::Output(i) => format!("outputs[{i}].data").into(),
        }
    }

    /// The stride's name, e.g. `points.position_stride` or `outputs[2].stride`.
    fn stride(self) -> Cow<'static, str> {
        match self {
            Field::Position => "points.position_stride".into(),
            Field::Normal => "points.normal_stride".into(),
            Field::Color => "points.color_stride".into(),
            Field::Output(i) => format!("outputs[{i}].stride").into(),
        }
    }

    /// Another field of `outputs[i]`, e.g. `outputs[2].format`.
    fn output_field(i: usize, name: &str) -> String {
        format!("outputs[{i}].{name}")
    }
}

/// The bytes `n` elements of `size` bytes span at `stride`: `(n - 1) * stride + size`, or
/// `None` past `PTRDIFF_MAX` (where Rust's pointer offsets end).
fn extent(n: usize, stride: usize, size: usize) -> Option<usize> {
    match n {
        0 => Some(0),
        n => (n - 1)
            .checked_mul(stride)
            .and_then(|b| b.checked_add(size))
            .filter(|&b| b <= isize::MAX as usize),
    }
}

/// A validated stream: `n` elements of `size` bytes from `ptr`, `stride` bytes apart.
#[derive(Clone, Copy, Debug)]
struct Checked {
    ptr: *const u8,
    stride: usize,
    size: usize,
    n: usize,
}

impl Checked {
    /// The invariants the crate's strided loads and stores rely on: not NULL, elements
    /// that do not overlap each other, and an extent within `PTRDIFF_MAX` that does not
    /// wrap around the address space.
    fn debug_assert_valid(&self) {
        debug_assert!(!self.ptr.is_null());
        debug_assert!(self.stride >= self.size);
        debug_assert!(
            extent(self.n, self.stride, self.size)
                .is_some_and(|bytes| (self.ptr as usize).checked_add(bytes).is_some())
        );
    }
}

/// Checks one stream of `n` elements of `size` bytes at `ptr`, `stride` bytes apart.
fn check(
    field: Field,
    ptr: *const c_void,
    stride: usize,
    size: usize,
    n: usize,
) -> Result<Checked, Failure> {
    if ptr.is_null() {
        return Err(Failure::new(
            GlLightingStatus::NullPointer,
            format!("{} is NULL", field.pointer()),
        ));
    }
    if stride < size {
        return Err(Failure::new(
            GlLightingStatus::InvalidStride,
            format!(
                "{}: {stride} is smaller than the element ({size} bytes), so elements would \
                 overlap",
                field.stride()
            ),
        ));
    }
    let Some(bytes) = extent(n, stride, size) else {
        return Err(Failure::new(
            GlLightingStatus::SizeOverflow,
            format!(
                "points.count: {n} elements at {} {stride} span more than PTRDIFF_MAX bytes",
                field.stride()
            ),
        ));
    };
    if (ptr as usize).checked_add(bytes).is_none() {
        return Err(Failure::new(
            GlLightingStatus::SizeOverflow,
            format!(
                "{}: {n} elements at stride {stride} run past the end of memory",
                field.pointer()
            ),
        ));
    }
    let checked = Checked {
        ptr: ptr.cast(),
        stride,
        size,
        n,
    };
    checked.debug_assert_valid();
    Ok(checked)
}

fn stream(value: u32, i: usize) -> Result<ColorOutput, Failure> {
    Ok(match value {
        GL_LIGHTING_STREAM_COLOR => ColorOutput::Color,
        GL_LIGHTING_STREAM_PRIMARY => ColorOutput::Primary,
        GL_LIGHTING_STREAM_SECONDARY => ColorOutput::Secondary,
        GL_LIGHTING_STREAM_BACK_COLOR => ColorOutput::BackColor,
        GL_LIGHTING_STREAM_BACK_PRIMARY => ColorOutput::BackPrimary,
        GL_LIGHTING_STREAM_BACK_SECONDARY => ColorOutput::BackSecondary,
        other => {
            return Err(Failure::new(
                GlLightingStatus::InvalidEnum,
                format!(
                    "{}: {other} is not a GL_LIGHTING_STREAM_* value (0 to 5)",
                    Field::output_field(i, "stream")
                ),
            ));
        }
    })
}

fn format(value: u32, i: usize) -> Result<ColorFormat, Failure> {
    match value {
        GL_LIGHTING_FORMAT_RGBA32F => Ok(ColorFormat::Float),
        GL_LIGHTING_FORMAT_RGBA8 => Ok(ColorFormat::Rgba8),
        other => Err(Failure::new(
            GlLightingStatus::InvalidEnum,
            format!(
                "{}: {other} is not GL_LIGHTING_FORMAT_RGBA32F (0) or \
                 GL_LIGHTING_FORMAT_RGBA8 (1)",
                Field::output_field(i, "format")
            ),
        )),
    }
}

/// A crate error after the C API's own checks passed: they check at least as much, so this
/// is an internal error.
fn internal(e: gl_lighting::ShadeError) -> Failure {
    Failure::new(GlLightingStatus::Panic, format!("internal error: {e}"))
}

/// The points of `p`, validated: position and normal always, the color stream whenever it
/// is not NULL (the header's rule), but handed to the crate only when `colors` (the state
/// tracks them), since only then is it read.
///
/// # Safety
///
/// Each non-NULL stream pointer of `p` is readable from the pointer to the end of its last
/// element for `'a`, and nothing but the outputs of the same call writes those bytes.
unsafe fn points<'a>(p: &GlLightingPoints, colors: bool) -> Result<StridedPoints<'a>, Failure> {
    let n = p.count;
    let position = check(Field::Position, p.position, p.position_stride, 12, n)?;
    let normal = check(Field::Normal, p.normal, p.normal_stride, 12, n)?;
    let color = if p.color.is_null() {
        None
    } else {
        Some(check(Field::Color, p.color, p.color_stride, 16, n)?)
    };
    let raw = |s: Checked| RawStream {
        ptr: s.ptr,
        stride: s.stride,
    };
    // SAFETY: every stream was checked above (not NULL, stride at least its element,
    // extent within PTRDIFF_MAX and the address space); the caller's contract makes each
    // readable over that extent for 'a, written by nothing but this call's outputs, which
    // is what `from_raw` asks.
    let points = unsafe {
        StridedPoints::from_raw(
            n,
            raw(position),
            raw(normal),
            color.filter(|_| colors).map(raw),
        )
    }
    .map_err(internal)?;
    debug_assert_eq!(points.len(), n);
    Ok(points)
}

/// Output `i` of a call on `n` points, validated.
///
/// # Safety
///
/// `o.data`, if not NULL, is writable over its extent for `'a`, and nothing but this
/// call's inputs (which it may overlap) reads or writes those bytes.
unsafe fn target<'a>(
    o: &GlLightingOutput,
    i: usize,
    n: usize,
) -> Result<(ColorOutput, Target<'a>), Failure> {
    let which = stream(o.stream, i)?;
    let format = format(o.format, i)?;
    if o.count != n {
        return Err(Failure::new(
            GlLightingStatus::LengthMismatch,
            format!(
                "{}: {} is not points.count ({n})",
                Field::output_field(i, "count"),
                o.count
            ),
        ));
    }
    let data = check(Field::Output(i), o.data, o.stride, format.size(), n)?;
    // SAFETY: checked above (not NULL, stride at least the format's size, extent within
    // PTRDIFF_MAX and the address space); the caller's contract makes the colors
    // writable for 'a and accessed by nothing but this call's streams.
    let colors = unsafe { StridedColors::from_raw(data.ptr.cast_mut(), n, data.stride, format) }
        .map_err(internal)?;
    debug_assert_eq!(colors.len(), n);
    Ok((which, Target::Strided(colors)))
}

/// The shared body of the two shading entry points.
///
/// # Safety
///
/// The contract of `gl_lighting_shade`.
unsafe fn shade(
    shader: *const GlLightingShader,
    transform: Option<*const GlLightingTransform>,
    points: *const GlLightingPoints,
    outputs: *const GlLightingOutput,
    output_count: usize,
) -> Result<(), Failure> {
    // SAFETY: NULL or a live shader for the call, the caller's contract (made by
    // `Box::into_raw`, so aligned).
    let shader = &unsafe { shader.as_ref() }
        .ok_or_else(|| Failure::new(GlLightingStatus::NullPointer, "shader is NULL"))?
        .shader;
    let transform = match transform {
        None => None,
        Some(t) => {
            // SAFETY: NULL or a valid `GlLightingTransform`, the caller's contract.
            let t = unsafe { arg(t, "transform") }?;
            let state = TransformState {
                modelview: Mat4::from_cols_array(&t.modelview),
                projection: Mat4::from_cols_array(&t.projection),
                rescale_normal: t.rescale_normal != 0,
            };
            Some(
                Transform::new(&state)
                    .map_err(|e| Failure::new(GlLightingStatus::InvalidTransform, e.to_string()))?,
            )
        }
    };
    // SAFETY: NULL or a valid `GlLightingPoints`, the caller's contract.
    let points = unsafe { arg(points, "points") }?;
    if outputs.is_null() {
        return Err(Failure::new(
            GlLightingStatus::NullPointer,
            "outputs is NULL",
        ));
    }
    if output_count == 0 {
        return Err(Failure::new(
            GlLightingStatus::LengthMismatch,
            "output_count is 0: there is nothing to write",
        ));
    }
    let size = size_of::<GlLightingOutput>();
    if output_count
        .checked_mul(size)
        .is_none_or(|bytes| bytes > isize::MAX as usize)
    {
        return Err(Failure::new(
            GlLightingStatus::SizeOverflow,
            format!("output_count: {output_count} outputs do not fit in the address space"),
        ));
    }
    if output_count > GL_LIGHTING_MAX_OUTPUTS {
        return Err(Failure::new(
            GlLightingStatus::LengthMismatch,
            format!(
                "output_count: {output_count} is more than GL_LIGHTING_MAX_OUTPUTS \
                 ({GL_LIGHTING_MAX_OUTPUTS}), the most outputs one call fills in one pass"
            ),
        ));
    }
    let n = points.count;
    // SAFETY: the stream pointers are valid for their extents, the caller's contract.
    let source = unsafe { self::points(&points, shader.uses_point_colors()) }?;
    // The unused slots hold empty targets, never passed to the crate.
    let mut targets: [(ColorOutput, Target<'_>); GL_LIGHTING_MAX_OUTPUTS] =
        core::array::from_fn(|_| (ColorOutput::Color, Target::Vec4(&mut [])));
    for (i, slot) in targets[..output_count].iter_mut().enumerate() {
        // SAFETY: `outputs` is not NULL and holds `output_count` elements by the caller's
        // contract, and i < output_count; unaligned reads accept any address.
        let o = unsafe { outputs.add(i).read_unaligned() };
        // SAFETY: `data` is valid for writes over its extent, the caller's contract.
        *slot = unsafe { target(&o, i, n) }?;
    }
    let targets = &mut targets[..output_count];
    debug_assert!(!targets.is_empty() && targets.len() <= GL_LIGHTING_MAX_OUTPUTS);
    let source = gl_lighting::Source::Strided(source);
    // Every length was checked above; a crate error here would be an internal error.
    match transform {
        None => shader.shade_targets(source, targets),
        Some(t) => shader.shade_object_targets(&t, source, targets),
    }
    .map_err(internal)
}

/// Lights `points->count` eye-space points and writes the colors each output asks for.
///
/// Everything is checked before any point is read or any color written: NULL pointers
/// (`GL_LIGHTING_STATUS_NULL_POINTER`), strides smaller than their element
/// (`GL_LIGHTING_STATUS_INVALID_STRIDE`), byte extents that overflow
/// (`GL_LIGHTING_STATUS_SIZE_OVERFLOW`), an output `count` that is not `points->count`, no
/// outputs or more than `GL_LIGHTING_MAX_OUTPUTS` (`GL_LIGHTING_STATUS_LENGTH_MISMATCH`),
/// unknown stream or format values (`GL_LIGHTING_STATUS_INVALID_ENUM`). On failure nothing
/// has been written. A call that succeeds allocates no memory.
///
/// Aliasing: input streams may overlap each other, and outputs may live in the same
/// interleaved structs as the inputs (a `{ position, normal, color }` vertex written in
/// place) as long as no output element overlaps the bytes of an input element or of
/// another output's element. Overlapping bytes are not undefined behaviour, but the colors
/// written there are unspecified.
///
/// Thread safety: any number of threads may call this with the same shader at once; the
/// caller must not modify the input (the bytes between its elements included) or touch the
/// output memory from another thread during the call.
///
/// # Safety
///
/// `shader` is NULL or a live shader; `points` is NULL or a valid `GlLightingPoints` whose
/// non-NULL stream pointers are readable over `(count - 1) * stride + element size`
/// bytes; `outputs` is NULL or points to `output_count` readable `GlLightingOutput`s whose
/// `data` is writable over `(count - 1) * stride + format size` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gl_lighting_shade(
    shader: *const GlLightingShader,
    points: *const GlLightingPoints,
    outputs: *const GlLightingOutput,
    output_count: usize,
) -> GlLightingStatus {
    // SAFETY: the caller's contract, forwarded.
    crate::status::guard(|| unsafe { shade(shader, None, points, outputs, output_count) })
}

/// `gl_lighting_shade` for object-space points: positions through the modelview, normals
/// through its inverse-transpose (rescaled under `GL_RESCALE_NORMAL`), then lit, in one
/// pass. The lights stay in eye space (place them with `gl_lighting_light_place`).
/// A rejected transform (non-finite entry, singular modelview) gives
/// `GL_LIGHTING_STATUS_INVALID_TRANSFORM`.
///
/// # Safety
///
/// As `gl_lighting_shade`; `transform` is NULL or a valid `GlLightingTransform`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gl_lighting_shade_object(
    shader: *const GlLightingShader,
    transform: *const GlLightingTransform,
    points: *const GlLightingPoints,
    outputs: *const GlLightingOutput,
    output_count: usize,
) -> GlLightingStatus {
    // SAFETY: the caller's contract, forwarded.
    crate::status::guard(|| unsafe {
        shade(shader, Some(transform), points, outputs, output_count)
    })
}
