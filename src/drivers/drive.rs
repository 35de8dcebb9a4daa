//! One driver pass, compiled once in this crate for each backend: groups of points loaded
//! from a [`Source`] with the backend's moves, through the optional front end, lit by the
//! kernel and stored to every [`Target`] with the backend's moves.
//!
//! The layouts are matched per group at run time, not made type parameters: a branch per
//! 8 to 32 points is noise beside the kernel, and it keeps the pass a single function per
//! backend, so the caller's crate instantiates nothing per point and this crate compiles
//! the kernel three times, not once per layout pair. Inputs and outputs are held as raw
//! pointers, so that a C caller's interleaved streams may share memory (each group reads
//! all its inputs before it stores a color) and threads can fill disjoint ranges of the
//! same outputs.

use super::ShadeError;
use super::sources::{PointSource, Source, Stream};
use super::targets::{ColorFormat, ColorTarget, Target};
use crate::data::{ColorOutput, ColorX8, LANES, Point, PointBatch, Vertex};
use crate::inline_list::InlineList;
use crate::kernel::backend::{LaneTask, MAX_GROUP_BATCHES};
use crate::kernel::lanes::Lanes;
use crate::kernel::prepared::Prepared;
use crate::kernel::{Emit, GroupColors, Points, V3, normalize_or_zero, splat3};
use crate::shader::Shader;
use crate::transform::{Transform, VertexOutputs, nan_outside};
use core::ptr;
use glam::{Vec3, Vec4};

/// The most points one group holds.
const MAX_GROUP: usize = MAX_GROUP_BATCHES * LANES;

/// The most targets one pass stores: more than any caller needs (six outputs, each in two
/// formats, and more); a call with more runs one pass per this many (the same colors,
/// computed again, so then the outputs must not overlap the inputs).
pub(crate) const MAX_SINKS: usize = 16;

/// One coordinate column set of the input: rows of `N` floats at a stride, or one slice
/// per component.
#[derive(Clone, Copy)]
enum Column<const N: usize> {
    Rows(Stream),
    Planar([*const f32; N]),
}

/// A validated input: `n` points as interleaved vertices, as columns, or a user's source.
#[derive(Clone, Copy)]
pub(crate) struct Input<'a> {
    n: usize,
    kind: InputKind<'a>,
}

#[derive(Clone, Copy)]
enum InputKind<'a> {
    /// Interleaved 24-byte vertices, read with the backend's vertex move.
    Vertices(*const u8),
    Columns {
        position: Column<3>,
        normal: Column<3>,
        color: Option<Column<4>>,
    },
    Custom(&'a (dyn PointSource + Sync)),
}

// SAFETY: the pointers of an `Input` come from shared borrows for 'a of slices (or from
// `StridedPoints::from_raw`, whose caller promises the same), and the drivers only read
// through them, so it may be shared and sent like those borrows.
unsafe impl Sync for Input<'_> {}
// SAFETY: as for `Sync`.
unsafe impl Send for Input<'_> {}

/// Rows of `size`-byte elements `stride` apart, all readable.
fn rows<T>(s: &[T], stride: usize, size: usize) -> Stream {
    Stream {
        ptr: s.as_ptr().cast(),
        stride,
        tail: size,
    }
}

impl<'a> Input<'a> {
    /// Validates `source`'s lengths.
    pub(crate) fn new(source: Source<'a>) -> Result<Self, ShadeError> {
        let n = source.len()?;
        let kind = match source {
            Source::Vertices(v) => InputKind::Vertices(v.as_ptr().cast()),
            Source::Aos(p) => InputKind::Columns {
                position: Column::Rows(rows(p.position, 12, 12)),
                normal: Column::Rows(rows(p.normal, 12, 12)),
                color: p.color.map(|c| Column::Rows(rows(c, 16, 16))),
            },
            Source::AosAligned(p) => InputKind::Columns {
                position: Column::Rows(rows(p.position, 16, 16)),
                normal: Column::Rows(rows(p.normal, 16, 16)),
                color: p.color.map(|c| Column::Rows(rows(c, 16, 16))),
            },
            Source::Soa(p) => InputKind::Columns {
                position: Column::Planar(p.position.map(<[f32]>::as_ptr)),
                normal: Column::Planar(p.normal.map(<[f32]>::as_ptr)),
                color: p.color.map(|c| Column::Planar(c.map(<[f32]>::as_ptr))),
            },
            Source::Strided(p) => InputKind::Columns {
                position: Column::Rows(p.position),
                normal: Column::Rows(p.normal),
                color: p.color.map(Column::Rows),
            },
            Source::Custom(p) => InputKind::Custom(p),
        };
        Ok(Self { n, kind })
    }

    /// The number of points.
    pub(crate) fn len(&self) -> usize {
        self.n
    }

    /// Points `start .. start + count` (`count` at most `L`'s width, `start + count <= n`)
    /// in lanes of `L`; lanes from `count` on are padding. The colors are read only when
    /// `colors` (the state tracks them).
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn load<L: Lanes>(&self, start: usize, count: usize, colors: bool) -> Points<L> {
        debug_assert!(count <= L::BATCHES * LANES && start + count <= self.n);
        let pad = Point::PADDING;
        match &self.kind {
            &InputKind::Vertices(records) => {
                let [px, py, pz, nx, ny, nz] = if count == L::BATCHES * LANES {
                    // SAFETY: vertices `start .. start + count` are below `n`, the length
                    // of the slice `records` comes from.
                    unsafe { L::load_vertices(records.add(24 * start)) }
                } else {
                    let mut buffer = [Vertex {
                        position: pad.position.to_array(),
                        normal: pad.normal.to_array(),
                    }; MAX_GROUP];
                    // SAFETY: as above for the `count` vertices read; the buffer holds
                    // `MAX_GROUP` >= width vertices and is not the source.
                    unsafe {
                        ptr::copy_nonoverlapping(
                            records.add(24 * start),
                            buffer.as_mut_ptr().cast::<u8>(),
                            24 * count,
                        );
                        L::load_vertices(buffer.as_ptr().cast())
                    }
                };
                Points {
                    position: V3 {
                        x: px,
                        y: py,
                        z: pz,
                    },
                    normal: V3 {
                        x: nx,
                        y: ny,
                        z: nz,
                    },
                    rgb: splat3(pad.color.truncate()),
                    alpha: L::splat(pad.color.w),
                }
            }
            InputKind::Columns {
                position,
                normal,
                color,
            } => {
                // SAFETY: rows `start .. start + count` are below `n`, the length every
                // column was validated for (`Input::new`).
                let (p, n) = unsafe {
                    (
                        load_column::<L, 3>(
                            position,
                            self.n,
                            start,
                            count,
                            pad.position.extend(0.0),
                        ),
                        load_column::<L, 3>(normal, self.n, start, count, pad.normal.extend(0.0)),
                    )
                };
                let (rgb, alpha) = match color {
                    Some(color) if colors => {
                        // SAFETY: as above.
                        let [r, g, b, a] =
                            unsafe { load_column::<L, 4>(color, self.n, start, count, pad.color) };
                        (V3 { x: r, y: g, z: b }, a)
                    }
                    _ => (splat3(pad.color.truncate()), L::splat(pad.color.w)),
                };
                Points {
                    position: V3 {
                        x: p[0],
                        y: p[1],
                        z: p[2],
                    },
                    normal: V3 {
                        x: n[0],
                        y: n[1],
                        z: n[2],
                    },
                    rgb,
                    alpha,
                }
            }
            InputKind::Custom(source) => {
                let mut batches = [PointBatch::padding(); MAX_GROUP_BATCHES];
                for (k, batch) in batches[..L::BATCHES].iter_mut().enumerate() {
                    let first = k * LANES;
                    if first < count {
                        *batch = source.load(start + first, (count - first).min(LANES));
                    }
                }
                Points::from_batches(&batches[..L::BATCHES])
            }
        }
    }
}

/// Rows `start .. start + count` of a column in lanes of `L` (`N` components; a 3-vector's
/// fourth is undefined), padded with `pad` from `count` on. A full group whose last row
/// has 16 readable bytes is read in place by the backend's 16-byte loads; otherwise the
/// rows are copied past a buffer first.
///
/// # Safety
///
/// The column holds at least `n` rows, `start + count <= n`, and `count` is at most `L`'s
/// width.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
unsafe fn load_column<L: Lanes, const N: usize>(
    column: &Column<N>,
    n: usize,
    start: usize,
    count: usize,
    pad: Vec4,
) -> [L; 4] {
    let width = L::BATCHES * LANES;
    match *column {
        Column::Rows(s) => {
            let last = start + width - 1;
            // Rows before the column's last end at least 4 bytes before the next row's
            // end (a stride is at least 12), so only the last row can lack 16 bytes.
            let in_place = count == width
                && (n - 1 - last)
                    .saturating_mul(s.stride)
                    .saturating_add(s.tail)
                    >= 16;
            if in_place {
                // SAFETY: rows `start .. start + width` are below `n`; each is followed by
                // readable bytes up to 16 (see above; the column's whole extent is
                // readable).
                unsafe { L::load4(s.ptr.add(start * s.stride), s.stride) }
            } else {
                let mut buffer = [pad.to_array(); MAX_GROUP];
                for (i, row) in buffer[..count].iter_mut().enumerate() {
                    // SAFETY: row `start + i` is below `n`, so its `4 * N` bytes are
                    // readable; the buffer row holds 16 bytes and is not the source.
                    unsafe {
                        ptr::copy_nonoverlapping(
                            s.ptr.add((start + i) * s.stride),
                            row.as_mut_ptr().cast::<u8>(),
                            4 * N,
                        );
                    }
                }
                // SAFETY: the buffer holds `MAX_GROUP` >= width rows of 16 bytes.
                unsafe { L::load4(buffer.as_ptr().cast(), 16) }
            }
        }
        Column::Planar(p) => {
            let mut out = [L::splat(0.0); 4];
            for k in 0..N {
                out[k] = if count == width {
                    // SAFETY: floats `start .. start + width` are below `n`.
                    unsafe { L::load_planar(p[k].add(start)) }
                } else {
                    let mut lanes = [pad[k]; MAX_GROUP];
                    // SAFETY: floats `start .. start + count` are below `n`; the buffer
                    // holds `MAX_GROUP` >= width floats and is not the source.
                    unsafe {
                        ptr::copy_nonoverlapping(p[k].add(start), lanes.as_mut_ptr(), count);
                        L::load_planar(lanes.as_ptr())
                    }
                };
            }
            out
        }
    }
}

/// One validated output, as raw pointers.
#[derive(Clone, Copy)]
pub(crate) enum Sink<'t> {
    Rows {
        ptr: *mut u8,
        stride: usize,
        format: ColorFormat,
    },
    Planar([*mut f32; 4]),
    Custom(*mut (dyn ColorTarget + 't)),
}

impl<'t> Sink<'t> {
    /// The target's colors as a sink: valid while the target stays borrowed.
    fn new(target: &mut Target<'t>) -> Self {
        match target {
            Target::Vec4(s) => Sink::Rows {
                ptr: s.as_mut_ptr().cast(),
                stride: 16,
                format: ColorFormat::Float,
            },
            Target::Rgba8(s) => Sink::Rows {
                ptr: s.as_mut_ptr().cast(),
                stride: 4,
                format: ColorFormat::Rgba8,
            },
            Target::Soa(s) => Sink::Planar([
                s.r.as_mut_ptr(),
                s.g.as_mut_ptr(),
                s.b.as_mut_ptr(),
                s.a.as_mut_ptr(),
            ]),
            Target::Strided(s) => Sink::Rows {
                ptr: s.ptr,
                stride: s.stride,
                format: s.format,
            },
            Target::Custom(t) => Sink::Custom(&mut **t),
        }
    }
}

/// Stores lanes `0 .. count` of the color `c` at rows `start ..` of `sink`.
///
/// # Safety
///
/// The sink holds at least `start + count` rows, writable, that nothing else accesses
/// during the call; `count` is at most `L`'s width.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
unsafe fn store<L: Lanes>(sink: Sink<'_>, start: usize, count: usize, c: [L; 4]) {
    let width = L::BATCHES * LANES;
    match sink {
        Sink::Rows {
            ptr,
            stride,
            format,
        } => {
            // SAFETY: the caller's guarantee: rows `start .. start + count` are writable,
            // `format.size()` bytes each, and a stride is at least that, so the backend's
            // stores (exactly those bytes per row) touch nothing else.
            unsafe {
                if count == width {
                    let row = ptr.add(start * stride);
                    match format {
                        ColorFormat::Float => L::store4(c, row, stride),
                        ColorFormat::Rgba8 => L::store_rgba8(c, row, stride),
                    }
                } else {
                    let mut buffer = [[0.0f32; 4]; MAX_GROUP];
                    let b = buffer.as_mut_ptr().cast::<u8>();
                    let size = format.size();
                    match format {
                        ColorFormat::Float => L::store4(c, b, size),
                        ColorFormat::Rgba8 => L::store_rgba8(c, b, size),
                    }
                    for i in 0..count {
                        ptr::copy_nonoverlapping(
                            b.add(i * size),
                            ptr.add((start + i) * stride),
                            size,
                        );
                    }
                }
            }
        }
        Sink::Planar(p) => {
            for (k, &channel) in c.iter().enumerate() {
                // SAFETY: the caller's guarantee: floats `start .. start + count` of each
                // channel are writable.
                unsafe {
                    if count == width {
                        channel.store_planar(p[k].add(start));
                    } else {
                        let mut lanes = [0.0f32; MAX_GROUP];
                        channel.store_planar(lanes.as_mut_ptr());
                        ptr::copy_nonoverlapping(lanes.as_ptr(), p[k].add(start), count);
                    }
                }
            }
        }
        Sink::Custom(target) => {
            for k in 0..L::BATCHES {
                let first = k * LANES;
                if first < count {
                    let color = ColorX8 {
                        r: c[0].batch(k),
                        g: c[1].batch(k),
                        b: c[2].batch(k),
                        a: c[3].batch(k),
                    };
                    // SAFETY: the caller's guarantee: the target is exclusively ours for
                    // the call (a user's target is never shared between threads).
                    unsafe { (*target).store(start + first, (count - first).min(LANES), &color) };
                }
            }
        }
    }
}

/// The sinks of up to [`MAX_SINKS`] targets, each with its output.
///
/// Held in an [`InlineList`], so the unused slots stay uninitialized and a pass's sinks are
/// written where they stay: filling all sixteen slots and moving the filled array into
/// place, as an earlier form did, took 27% to 39% of the time of a 16-point draw of one
/// light (measured in docs/performance.md).
pub(crate) struct Sinks<'t>(InlineList<(ColorOutput, Sink<'t>), MAX_SINKS>);

// SAFETY: the sinks point at outputs exclusively borrowed for the driver call; the
// parallel driver hands each thread a disjoint range of rows, and never shares a user's
// target (`Sinks::has_custom`), so no two threads touch the same bytes.
unsafe impl Sync for Sinks<'_> {}
// SAFETY: as for `Sync`.
unsafe impl Send for Sinks<'_> {}

impl<'t> Sinks<'t> {
    /// No sinks yet.
    pub(crate) fn new() -> Self {
        Self(InlineList::new())
    }

    /// Adds sinks of `targets` (at most [`MAX_SINKS`] in all), valid while the targets
    /// stay borrowed.
    #[inline(always)]
    pub(crate) fn push(&mut self, targets: &mut [(ColorOutput, Target<'t>)]) {
        assert!(
            self.0.len() + targets.len() <= MAX_SINKS,
            "at most MAX_SINKS targets per pass"
        );
        self.0
            .extend_map(targets, |(which, target)| (*which, Sink::new(target)));
    }

    fn as_slice(&self) -> &[(ColorOutput, Sink<'t>)] {
        self.0.as_slice()
    }

    /// True when there is no target.
    pub(crate) fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// True when one of them is a user's target, which only the calling thread may use.
    #[cfg(feature = "rayon")]
    pub(crate) fn has_custom(&self) -> bool {
        self.as_slice()
            .iter()
            .any(|(_, s)| matches!(s, Sink::Custom(_)))
    }
}

/// The front end's prepared transform and its optional outputs, as raw pointers.
pub(crate) struct FrontEnd<'a> {
    transform: &'a Transform,
    /// Transform the positions: lighting reads them or `eye_position` stores them.
    eye_positions: bool,
    clip: Option<*mut Vec4>,
    eye_position: Option<*mut Vec3>,
    eye_normal: Option<*mut Vec3>,
}

impl<'a> FrontEnd<'a> {
    /// The front end through `transform`, writing `vertex`'s outputs (checked against `n`
    /// points); valid while `vertex` stays borrowed.
    pub(crate) fn new(
        transform: &'a Transform,
        lighting_reads_position: bool,
        vertex: &mut VertexOutputs<'_>,
        n: usize,
    ) -> Result<Self, ShadeError> {
        let check = |what, len: Option<usize>| match len {
            Some(found) => super::sources::check(what, n, found),
            None => Ok(()),
        };
        check("clip", vertex.clip.as_deref().map(<[Vec4]>::len))?;
        check(
            "eye_position",
            vertex.eye_position.as_deref().map(<[Vec3]>::len),
        )?;
        check(
            "eye_normal",
            vertex.eye_normal.as_deref().map(<[Vec3]>::len),
        )?;
        Ok(Self {
            transform,
            eye_positions: lighting_reads_position || vertex.eye_position.is_some(),
            clip: vertex.clip.as_deref_mut().map(<[Vec4]>::as_mut_ptr),
            eye_position: vertex.eye_position.as_deref_mut().map(<[Vec3]>::as_mut_ptr),
            eye_normal: vertex.eye_normal.as_deref_mut().map(<[Vec3]>::as_mut_ptr),
        })
    }

    /// Only the transform.
    pub(crate) fn transform_only(transform: &'a Transform, lighting_reads_position: bool) -> Self {
        Self {
            transform,
            eye_positions: lighting_reads_position,
            clip: None,
            eye_position: None,
            eye_normal: None,
        }
    }

    /// Transforms the group `p` (object space, rows `start .. start + count`) to eye space
    /// and stores the vertex outputs (NaN for a point whose object-space position or normal
    /// is not finite). Returns the mask of the points whose input is finite, for the kernel.
    ///
    /// # Safety
    ///
    /// The outputs hold at least `start + count` rows that nothing else accesses during
    /// the call.
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    unsafe fn apply<L: Lanes>(
        &self,
        p: &mut Points<L>,
        start: usize,
        count: usize,
        normalize: bool,
    ) -> L {
        let object = p.position;
        let eye = self
            .transform
            .eye_lanes(p.position, p.normal, self.eye_positions);
        (p.position, p.normal) = (eye.position, eye.normal);
        if let Some(clip) = self.clip {
            let sink = Sink::Rows {
                ptr: clip.cast(),
                stride: 16,
                format: ColorFormat::Float,
            };
            let c = self.transform.clip_lanes(object, eye.finite);
            // SAFETY: the caller's guarantee.
            unsafe { store(sink, start, count, c) };
        }
        if let Some(out) = self.eye_position {
            let v = nan_outside(p.position, eye.finite);
            // SAFETY: the caller's guarantee.
            unsafe { store_vec3(out, start, count, v) };
        }
        if let Some(out) = self.eye_normal {
            let n = if normalize {
                normalize_or_zero(p.normal).0
            } else {
                p.normal
            };
            // SAFETY: the caller's guarantee.
            unsafe { store_vec3(out, start, count, nan_outside(n, eye.finite)) };
        }
        eye.finite
    }
}

// SAFETY: as for `Sinks`: the outputs are exclusively borrowed for the call and each
// thread writes a disjoint range of their rows.
unsafe impl Sync for FrontEnd<'_> {}
// SAFETY: as for `Sync`.
unsafe impl Send for FrontEnd<'_> {}

/// Stores lanes `0 .. count` of `v` as `Vec3`s at `out[start ..]` (through a buffer: a
/// 16-byte store per 12-byte row would overwrite the next row).
///
/// # Safety
///
/// `out` holds at least `start + count` writable rows; `count` is at most `L`'s width.
#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
unsafe fn store_vec3<L: Lanes>(out: *mut Vec3, start: usize, count: usize, v: V3<L>) {
    let mut buffer = [[0.0f32; 4]; MAX_GROUP];
    // SAFETY: the buffer holds `MAX_GROUP` >= width rows of 16 bytes; the caller's
    // guarantee covers the 12 bytes of each destination row.
    unsafe {
        L::store4([v.x, v.y, v.z, v.z], buffer.as_mut_ptr().cast(), 16);
        for (i, row) in buffer[..count].iter().enumerate() {
            ptr::copy_nonoverlapping(row.as_ptr(), out.add(start + i).cast::<f32>(), 3);
        }
    }
}

/// Rows `start .. end` of one pass, for one backend.
pub(crate) struct Pass<'p, 'a, 't> {
    pub(crate) prepared: &'p Prepared,
    pub(crate) input: &'p Input<'a>,
    pub(crate) sinks: &'p Sinks<'t>,
    pub(crate) front_end: Option<&'p FrontEnd<'p>>,
    pub(crate) start: usize,
    pub(crate) end: usize,
}

impl<'t> Pass<'_, '_, 't> {
    /// Loads, lights and stores one group of `count` points from `start`. `ONLY_COLOR`:
    /// every sink receives [`ColorOutput::Color`], so the other outputs (and the back face)
    /// are compiled out of the kernel; with an output chosen at run time, all six stay live
    /// in every group, which cost the cheap scenarios up to half their speed (measured:
    /// dir1 1.8x slower). `light_back`: some sink takes a back face's colors (otherwise a
    /// two-sided state lights the front face alone).
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn group<L: Lanes, const ONLY_COLOR: bool>(
        &self,
        input: &Input<'_>,
        single: Option<(ColorOutput, Sink<'t>)>,
        light_back: bool,
        start: usize,
        count: usize,
    ) {
        let mut p = input.load::<L>(start, count, self.prepared.color_material);
        // `if let`, not `Option::map`: a closure would not inherit the backend's target
        // features.
        let finite_geometry = if let Some(front_end) = self.front_end {
            // SAFETY: `start + count <= end`, within the rows this pass owns of outputs
            // checked for the input's length.
            Some(unsafe { front_end.apply(&mut p, start, count, self.prepared.normalize) })
        } else {
            None
        };
        self.prepared.shade_group::<L>(
            &p,
            finite_geometry,
            light_back,
            StoreGroup::<ONLY_COLOR> {
                single,
                sinks: self.sinks.as_slice(),
                start,
                count,
            },
        );
    }

    /// Full groups while they last, then the backend's smallest unit, as [`LaneTask::run`]
    /// describes.
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn rows<G: Lanes, U: Lanes, const ONLY_COLOR: bool>(&self, light_back: bool) {
        // The input and a single sink as locals: every store goes through a raw pointer
        // that might alias them for all LLVM knows, so read through `self` they would be
        // loaded again every group (measured: 7 instructions per group of 16 on avx2).
        let input = *self.input;
        let single = match *self.sinks.as_slice() {
            [one] => Some(one),
            _ => None,
        };
        let mut start = self.start;
        let width = G::BATCHES * LANES;
        while self.end - start >= width {
            self.group::<G, ONLY_COLOR>(&input, single, light_back, start, width);
            start += width;
        }
        let width = U::BATCHES * LANES;
        while start < self.end {
            let count = (self.end - start).min(width);
            self.group::<U, ONLY_COLOR>(&input, single, light_back, start, count);
            start += width;
        }
    }
}

impl LaneTask for Pass<'_, '_, '_> {
    type Output = ();

    /// Full groups while they last, then the backend's smallest unit, whose lanes past the
    /// end are padding: bit-for-bit the same colors as one unit at a time, with
    /// independent work for the core to overlap.
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn run<G: Lanes, U: Lanes>(self) {
        let sinks = self.sinks.as_slice();
        if sinks.iter().all(|(which, _)| *which == ColorOutput::Color) {
            self.rows::<G, U, true>(false);
        } else {
            let light_back = sinks.iter().any(|(which, _)| which.is_back());
            self.rows::<G, U, false>(light_back);
        }
    }
}

/// Stores a group's colors to every sink (each of which receives [`ColorOutput::Color`]
/// when `ONLY_COLOR`).
struct StoreGroup<'s, 't, const ONLY_COLOR: bool> {
    /// The one sink, when there is exactly one (then `sinks` is not read).
    single: Option<(ColorOutput, Sink<'t>)>,
    sinks: &'s [(ColorOutput, Sink<'t>)],
    start: usize,
    count: usize,
}

impl<const ONLY_COLOR: bool> Emit for StoreGroup<'_, '_, ONLY_COLOR> {
    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn emit<L: Lanes>(&mut self, colors: &GroupColors<L>) {
        // One sink, the common case, outside the loop: in a loop LLVM hoists the moves of
        // every sink kind (each a transpose of the colors) out of it and spills them, all
        // for the one that runs (measured: dir1 at 4096 points rose from 0.6x to 0.8x of
        // the tree before the single pass).
        if let Some((which, sink)) = self.single {
            let which = if ONLY_COLOR {
                ColorOutput::Color
            } else {
                which
            };
            // SAFETY: the sink holds the input's length in rows (checked by
            // `check_targets`), and this pass owns rows `start .. start + count` of it.
            unsafe { store(sink, self.start, self.count, colors.output(which)) };
            return;
        }
        for &(which, sink) in self.sinks {
            let which = if ONLY_COLOR {
                ColorOutput::Color
            } else {
                which
            };
            // SAFETY: the sinks hold the input's length in rows (checked by `check_targets`),
            // and this pass owns rows `start .. start + count` of them.
            unsafe { store(sink, self.start, self.count, colors.output(which)) };
        }
    }
}

/// Checks every target against the input's `n` points: one target is the `output`, several
/// are named by the output they receive.
pub(crate) fn check_targets(
    targets: &[(ColorOutput, Target<'_>)],
    n: usize,
) -> Result<(), ShadeError> {
    for (which, target) in targets {
        let what = if targets.len() == 1 {
            "output"
        } else {
            which.name()
        };
        target.check_len(what, n)?;
    }
    Ok(())
}

impl Shader {
    /// The single-threaded driver behind every slice driver: validates, then runs passes
    /// of up to [`MAX_SINKS`] targets.
    pub(crate) fn drive(
        &self,
        source: Source<'_>,
        targets: &mut [(ColorOutput, Target<'_>)],
        transform: Option<(&Transform, &mut VertexOutputs<'_>)>,
    ) -> Result<(), ShadeError> {
        let input = Input::new(source)?;
        let n = input.len();
        check_targets(targets, n)?;
        let front_end = match transform {
            Some((transform, vertex)) => Some(FrontEnd::new(
                transform,
                self.prepared.reads_position,
                vertex,
                n,
            )?),
            None => None,
        };
        // Passes after the first recompute the colors for more targets: the transform
        // again, the vertex outputs not.
        let later = front_end
            .as_ref()
            .map(|f| FrontEnd::transform_only(f.transform, self.prepared.reads_position));
        let mut rest = targets;
        let mut first = true;
        while first || !rest.is_empty() {
            let take = rest.len().min(MAX_SINKS);
            let (chunk, tail) = core::mem::take(&mut rest).split_at_mut(take);
            rest = tail;
            let mut sinks = Sinks::new();
            sinks.push(chunk);
            let front_end = if first {
                front_end.as_ref()
            } else {
                later.as_ref()
            };
            if !sinks.is_empty() || front_end.is_some_and(FrontEnd::has_outputs) {
                self.run(Pass {
                    prepared: &self.prepared,
                    input: &input,
                    sinks: &sinks,
                    front_end,
                    start: 0,
                    end: n,
                });
            }
            first = false;
        }
        Ok(())
    }
}

impl FrontEnd<'_> {
    /// True when it writes a vertex output.
    pub(crate) fn has_outputs(&self) -> bool {
        self.clip.is_some() || self.eye_position.is_some() || self.eye_normal.is_some()
    }
}
