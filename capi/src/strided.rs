//! Strided C arrays as the crate's [`PointSource`] and [`ColorTarget`].
//!
//! Input and output may share one interleaved C struct array (a vertex with a position, a
//! normal and an output color), so no Rust reference is ever formed over C memory that
//! another stream touches: elements are read and written through raw pointers
//! (`read_unaligned` / `write_unaligned`), which is defined for any overlap. Only a stream
//! whose bytes no other stream touches, laid out exactly as the crate's built-in types
//! (`[Vertex]` in, `[Vec4]` or `[[u8; 4]]` out), is borrowed as a slice, so that the drivers
//! move it with the backend's own instructions.

use crate::{Failure, GlLightingPoints, GlLightingStatus};
use core::ffi::c_void;
use core::ops::Range;
use gl_lighting::glam::{Vec3, Vec4};
use gl_lighting::{
    BuiltinSource, BuiltinTarget, ColorTarget, ColorX8, PointBatch, PointSource, ShadeError,
    Vec3x8, Vertex, rgba8,
};

/// The padding point of a partial batch (the drivers' own choice): in front of the eye,
/// unit normal, so its lanes compute finite values that are never stored.
const PAD_POSITION: Vec3 = Vec3::new(0.0, 0.0, -1.0);
const PAD_NORMAL: Vec3 = Vec3::Z;

/// Checks one stream of `n` elements of `size` bytes at `ptr`, `stride` bytes apart, and
/// returns the bytes it spans. `field` names the pointer (`points.position`), `stride_field`
/// its stride.
fn span(
    field: &str,
    stride_field: &str,
    ptr: *const c_void,
    stride: usize,
    size: usize,
    n: usize,
) -> Result<Range<usize>, Failure> {
    if ptr.is_null() {
        return Err(Failure::new(
            GlLightingStatus::NullPointer,
            format!("{field} is NULL"),
        ));
    }
    if stride < size {
        return Err(Failure::new(
            GlLightingStatus::InvalidStride,
            format!(
                "{stride_field}: {stride} is smaller than the element ({size} bytes), so \
                 elements would overlap"
            ),
        ));
    }
    let extent = match n {
        0 => Some(0),
        n => (n - 1)
            .checked_mul(stride)
            .and_then(|b| b.checked_add(size)),
    };
    let start = ptr as usize;
    match extent {
        Some(bytes) if bytes <= isize::MAX as usize => match start.checked_add(bytes) {
            Some(end) => Ok(start..end),
            None => Err(Failure::new(
                GlLightingStatus::SizeOverflow,
                format!("{field}: {n} elements at stride {stride} run past the end of memory"),
            )),
        },
        _ => Err(Failure::new(
            GlLightingStatus::SizeOverflow,
            format!(
                "points.count: {n} elements at {stride_field} {stride} span more than \
                 PTRDIFF_MAX bytes"
            ),
        )),
    }
}

fn disjoint(a: &Range<usize>, b: &Range<usize>) -> bool {
    a.is_empty() || b.is_empty() || a.end <= b.start || b.end <= a.start
}

/// One validated input stream.
#[derive(Clone, Copy, Debug)]
struct Stream {
    ptr: *const u8,
    stride: usize,
}

impl Stream {
    /// Reads `N` floats of element `i`.
    ///
    /// # Safety
    ///
    /// `i` is below the stream's validated count.
    #[cfg_attr(not(debug_assertions), inline(always))]
    unsafe fn read<const N: usize>(self, i: usize) -> [f32; N] {
        // SAFETY: element i < n lies within the extent validated by `span`, which the
        // caller promised is readable; any bit pattern is a valid f32, and unaligned
        // reads accept any address. The read goes through a raw pointer, so another
        // stream writing the same bytes elsewhere in the call is not undefined behaviour.
        unsafe {
            self.ptr
                .add(i * self.stride)
                .cast::<[f32; N]>()
                .read_unaligned()
        }
    }
}

/// The points of a `GlLightingPoints`, validated.
#[derive(Debug)]
pub(crate) struct StridedSource<'a> {
    n: usize,
    position: Stream,
    normal: Stream,
    color: Option<Stream>,
    /// The bytes each read stream spans.
    spans: Vec<Range<usize>>,
    /// The same points as a `[Vertex]` slice, when the layout is exactly that and no
    /// output touches it.
    vertices: Option<&'a [Vertex]>,
}

impl<'a> StridedSource<'a> {
    /// Validates the streams of `p`; the color stream only when `colors` (the state uses
    /// per-point colors), since it is not read otherwise.
    ///
    /// # Safety
    ///
    /// Each non-NULL stream pointer of `p` is readable over its extent for `'a`, and stays
    /// unmodified (except through the outputs of the same call) for `'a`.
    pub(crate) unsafe fn new(p: &GlLightingPoints, colors: bool) -> Result<Self, Failure> {
        let n = p.count;
        let mut spans = vec![
            span(
                "points.position",
                "points.position_stride",
                p.position,
                p.position_stride,
                12,
                n,
            )?,
            span(
                "points.normal",
                "points.normal_stride",
                p.normal,
                p.normal_stride,
                12,
                n,
            )?,
        ];
        let color = if colors && !p.color.is_null() {
            spans.push(span(
                "points.color",
                "points.color_stride",
                p.color,
                p.color_stride,
                16,
                n,
            )?);
            Some(Stream {
                ptr: p.color.cast(),
                stride: p.color_stride,
            })
        } else {
            None
        };
        Ok(Self {
            n,
            position: Stream {
                ptr: p.position.cast(),
                stride: p.position_stride,
            },
            normal: Stream {
                ptr: p.normal.cast(),
                stride: p.normal_stride,
            },
            color,
            spans,
            vertices: None,
        })
    }

    /// The bytes the source reads.
    pub(crate) fn bytes(&self) -> impl Iterator<Item = Range<usize>> + '_ {
        self.spans.iter().cloned()
    }

    /// Borrows the points as `[Vertex]` when they are laid out as one (position at the
    /// start of a 24-byte, 4-aligned record, the normal right after it, no colors read) and
    /// none of `written` touches them.
    pub(crate) fn with_fast_path(self, written: impl Iterator<Item = Range<usize>>) -> Self {
        let size = core::mem::size_of::<Vertex>();
        let start = self.position.ptr as usize;
        let records = start..start + self.n * size;
        let layout = self.color.is_none()
            && self.position.stride == size
            && self.normal.stride == size
            && self.normal.ptr as usize == start + 12
            && start.is_multiple_of(core::mem::align_of::<Vertex>())
            && self.n > 0;
        let mut written = written;
        let vertices = if layout && written.all(|w| disjoint(&w, &records)) {
            // SAFETY: `records` is the union of the position and normal extents (validated,
            // at most PTRDIFF_MAX bytes, readable by the caller's contract), 4-aligned as
            // `Vertex` requires, and every bit pattern is a valid `Vertex` (six f32). No
            // output of this call writes these bytes (checked just above) and the caller
            // does not modify them during the call, so the shared borrow is not aliased by
            // a write. The source lives no longer than `'a`, the span
            // `new`'s caller vouched for.
            Some(unsafe { core::slice::from_raw_parts(self.position.ptr.cast::<Vertex>(), self.n) })
        } else {
            None
        };
        StridedSource {
            n: self.n,
            position: self.position,
            normal: self.normal,
            color: self.color,
            spans: self.spans,
            vertices,
        }
    }
}

impl PointSource for StridedSource<'_> {
    fn len(&self) -> Result<usize, ShadeError> {
        Ok(self.n)
    }

    #[cfg_attr(not(debug_assertions), inline(always))]
    fn load(&self, start: usize, count: usize) -> PointBatch {
        let mut position = [PAD_POSITION; 8];
        let mut normal = [PAD_NORMAL; 8];
        for i in 0..count {
            // SAFETY: the drivers ask for `start .. start + count` within `0 .. n`.
            position[i] = Vec3::from_array(unsafe { self.position.read::<3>(start + i) });
            // SAFETY: as above.
            normal[i] = Vec3::from_array(unsafe { self.normal.read::<3>(start + i) });
        }
        let mut batch = PointBatch::new(Vec3x8::from_vecs(position), Vec3x8::from_vecs(normal));
        if let Some(c) = self.color {
            let mut color = [Vec4::ONE; 8];
            for (i, slot) in color.iter_mut().enumerate().take(count) {
                // SAFETY: as above.
                *slot = Vec4::from_array(unsafe { c.read::<4>(start + i) });
            }
            batch.color = ColorX8::from_vecs(color);
        }
        batch
    }

    #[cfg_attr(not(debug_assertions), inline(always))]
    fn builtin(&self) -> BuiltinSource<'_> {
        match self.vertices {
            Some(v) => BuiltinSource::Vertices(v),
            None => BuiltinSource::None,
        }
    }
}

/// An output's element format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Format {
    /// 4 floats.
    Rgba32f,
    /// 4 bytes.
    Rgba8,
}

impl Format {
    fn size(self) -> usize {
        match self {
            Format::Rgba32f => 16,
            Format::Rgba8 => 4,
        }
    }
}

/// One output of a `gl_lighting_shade` call, validated.
#[derive(Debug)]
pub(crate) struct StridedTarget<'a> {
    n: usize,
    ptr: *mut u8,
    stride: usize,
    format: Format,
    span: Range<usize>,
    vec4s: Option<&'a mut [Vec4]>,
    rgba8: Option<&'a mut [[u8; 4]]>,
}

impl<'a> StridedTarget<'a> {
    /// Validates an output of `n` colors.
    ///
    /// # Safety
    ///
    /// `data`, if not NULL, is writable over its extent for `'a`.
    pub(crate) unsafe fn new(
        field: &str,
        data: *mut c_void,
        stride: usize,
        n: usize,
        format: Format,
    ) -> Result<Self, Failure> {
        let stride_field = field.replace(".data", ".stride");
        let span = span(field, &stride_field, data, stride, format.size(), n)?;
        Ok(Self {
            n,
            ptr: data.cast(),
            stride,
            format,
            span,
            vec4s: None,
            rgba8: None,
        })
    }

    /// The bytes the target writes.
    pub(crate) fn bytes(&self) -> Range<usize> {
        self.span.clone()
    }

    /// Borrows the output as `[Vec4]` or `[[u8; 4]]` when it is laid out as one (packed,
    /// aligned) and none of `others` (the inputs and the other outputs) touches it.
    pub(crate) fn with_fast_path(self, others: impl Iterator<Item = Range<usize>>) -> Self {
        let start = self.ptr as usize;
        let packed = self.stride == self.format.size() && self.n > 0;
        let mut others = others;
        let alone = packed && others.all(|o| disjoint(&o, &self.span));
        let (mut vec4s, mut rgba8) = (None, None);
        match self.format {
            Format::Rgba32f if alone && start.is_multiple_of(core::mem::align_of::<Vec4>()) => {
                // SAFETY: the span is n packed 16-byte elements (validated, at most
                // PTRDIFF_MAX bytes, writable by the caller's contract), aligned as `Vec4`
                // requires; no input or other output of this call touches these bytes
                // (checked above) and the caller does not during the call, so the
                // exclusive borrow is unaliased. Any bits already there are valid f32s.
                // The target lives no longer than `'a`, the span `new`'s caller vouched for.
                vec4s = Some(unsafe {
                    core::slice::from_raw_parts_mut(self.ptr.cast::<Vec4>(), self.n)
                });
            }
            Format::Rgba8 if alone => {
                // SAFETY: as for `Vec4`, with 4-byte elements of alignment 1.
                rgba8 = Some(unsafe {
                    core::slice::from_raw_parts_mut(self.ptr.cast::<[u8; 4]>(), self.n)
                });
            }
            _ => {}
        }
        StridedTarget {
            n: self.n,
            ptr: self.ptr,
            stride: self.stride,
            format: self.format,
            span: self.span,
            vec4s,
            rgba8,
        }
    }
}

impl ColorTarget for StridedTarget<'_> {
    fn len(&self) -> usize {
        self.n
    }

    #[cfg_attr(not(debug_assertions), inline(always))]
    fn store(&mut self, start: usize, count: usize, c: &ColorX8) {
        let (r, g, b, a) = (
            c.r.to_array(),
            c.g.to_array(),
            c.b.to_array(),
            c.a.to_array(),
        );
        for i in 0..count {
            let color = [r[i], g[i], b[i], a[i]];
            // SAFETY: the drivers store `start .. start + count` within `0 .. n`, so the
            // element lies within the extent validated by `span`, writable by the caller's
            // contract. Unaligned raw writes accept any address and any overlap with the
            // inputs' bytes.
            let dst = unsafe { self.ptr.add((start + i) * self.stride) };
            match self.format {
                // SAFETY: as above, 16 bytes.
                Format::Rgba32f => unsafe { dst.cast::<[f32; 4]>().write_unaligned(color) },
                // SAFETY: as above, 4 bytes.
                Format::Rgba8 => unsafe {
                    dst.cast::<[u8; 4]>()
                        .write_unaligned(rgba8(Vec4::from_array(color)))
                },
            }
        }
    }

    #[cfg_attr(not(debug_assertions), inline(always))]
    fn builtin(&mut self) -> BuiltinTarget<'_> {
        if let Some(s) = self.vec4s.as_deref_mut() {
            BuiltinTarget::Vec4s(s)
        } else if let Some(s) = self.rgba8.as_deref_mut() {
            BuiltinTarget::Rgba8(s)
        } else {
            BuiltinTarget::None
        }
    }
}
