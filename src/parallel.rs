//! Multi-core slice driver (feature `rayon`).
//!
//! [`Shader::shade_par`] cuts the points into ranges whose boundaries are multiples of 8
//! and shades them on rayon's thread pool, each range through the single-threaded driver
//! [`Shader::shade`]. Since the batches are then exactly the batches of a single-threaded
//! run (the same 8 points, the same padding of the one partial batch at the end), the
//! colors are bit-for-bit those of [`Shader::shade`].
//!
//! Inputs need no splitting: every [`PointSource`] loads by absolute index, so the ranges
//! share one `&P`. Outputs are written in place, so each range needs its own disjoint
//! `&mut` part: [`SplitOutput`] is the output that can be cut in two, implemented for
//! `&mut [Vec4]`, `&mut [[u8; 4]]` and [`SoaColorsMut`]. ([`Outputs`](crate::Outputs) holds
//! `dyn` targets that are neither `Send` nor splittable; shade into the single targets
//! instead.)
//!
//! The work runs on the current rayon pool: inside `ThreadPool::install` it uses that pool,
//! elsewhere the global one.
//!
//! ```
//! use gl_lighting::{Light, LightingState, Shader, Vertex};
//! use glam::Vec4;
//!
//! let shader = Shader::new(&LightingState::with_lights([Light::light0()]))?;
//! let points = vec![Vertex { position: [0.0, 0.0, -5.0], normal: [0.0, 0.0, 1.0] }; 10_000];
//! let mut par = vec![Vec4::ZERO; points.len()];
//! shader.shade_par(&points[..], &mut par[..])?;
//! let mut seq = vec![Vec4::ZERO; points.len()];
//! shader.shade(&points[..], &mut seq[..])?;
//! assert_eq!(par, seq);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::PointBatch;
use crate::drivers::{ColorTarget, LANES, Output, PointSource, ShadeError, SoaColorsMut};
use crate::shader::Shader;

/// The default task size: ranges longer than this are halved, so a task shades between
/// half of it and all of it.
///
/// Measured (docs/performance.md) at about 7 ns per point for the cheapest benchmark
/// scenario (one directional light) and 70 ns for eight lights on one core, so a task
/// takes 7 to 140 µs: long against rayon's cost of handing a task to another thread
/// (microseconds), and short enough that a 4096-point array already keeps two cores busy.
pub const DEFAULT_MAX_POINTS_PER_TASK: usize = 2048;

/// The least estimated work, in nanoseconds, that [`Shader::shade_par`] hands to a task:
/// 20 µs, several times what waking a rayon worker and joining it costs.
pub const MIN_TASK_NANOS: f32 = 20_000.0;

/// A driver output that can be cut into two disjoint outputs, so that threads can fill
/// its parts at once.
pub trait SplitOutput: Send + Sized {
    /// The output the single-threaded driver writes.
    type Target: Output + ?Sized;

    /// The number of colors it holds (for a mismatched SoA output, its shortest channel,
    /// which the length check then rejects).
    fn len(&self) -> usize;

    /// True when it holds no colors.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Colors `0 .. mid` and `mid ..`; `mid <= len()`.
    fn split_at(self, mid: usize) -> (Self, Self);

    /// The part as an output for [`Shader::shade`].
    fn target(&mut self) -> &mut Self::Target;
}

impl<T: Send> SplitOutput for &mut [T]
where
    [T]: Output,
{
    type Target = [T];

    fn len(&self) -> usize {
        <[T]>::len(self)
    }

    fn split_at(self, mid: usize) -> (Self, Self) {
        self.split_at_mut(mid)
    }

    fn target(&mut self) -> &mut [T] {
        self
    }
}

impl SplitOutput for SoaColorsMut<'_> {
    type Target = Self;

    fn len(&self) -> usize {
        ColorTarget::len(self)
    }

    fn split_at(self, mid: usize) -> (Self, Self) {
        let (r0, r1) = self.r.split_at_mut(mid);
        let (g0, g1) = self.g.split_at_mut(mid);
        let (b0, b1) = self.b.split_at_mut(mid);
        let (a0, a1) = self.a.split_at_mut(mid);
        (
            SoaColorsMut {
                r: r0,
                g: g0,
                b: b0,
                a: a0,
            },
            SoaColorsMut {
                r: r1,
                g: g1,
                b: b1,
                a: a1,
            },
        )
    }

    fn target(&mut self) -> &mut Self {
        self
    }
}

/// Points `start .. start + len` of a source, indexed from 0.
struct Window<'a, P: ?Sized> {
    points: &'a P,
    start: usize,
    len: usize,
}

impl<P: PointSource + ?Sized> PointSource for Window<'_, P> {
    fn len(&self) -> Result<usize, ShadeError> {
        Ok(self.len)
    }

    #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
    fn load(&self, start: usize, count: usize) -> PointBatch {
        self.points.load(self.start + start, count)
    }
}

impl Shader {
    /// Shades every point of `points` into `out` on the current rayon pool, with the same
    /// bits as [`Shader::shade`].
    ///
    /// Fails, before writing anything, when the input slices disagree in length or the
    /// output's length differs from the input's.
    pub fn shade_par<P, O>(&self, points: &P, out: O) -> Result<(), ShadeError>
    where
        P: PointSource + Sync + ?Sized,
        O: SplitOutput,
    {
        let n = points.len()?;
        self.shade_par_with(points, out, self.task_points(n))
    }

    /// The task size [`Shader::shade_par`] uses for `n` points: tasks of at least
    /// [`MIN_TASK_NANOS`] of estimated work (so an input cheaper than that runs on the
    /// calling thread, where handing work to a sleeping thread would cost more than it
    /// saves), and no larger than [`DEFAULT_MAX_POINTS_PER_TASK`] where there are enough
    /// points for that.
    #[must_use]
    pub fn task_points(&self, n: usize) -> usize {
        let per_point = self.prepared.estimated_ns_per_point();
        let smallest = (MIN_TASK_NANOS / per_point).ceil() as usize;
        smallest.max(DEFAULT_MAX_POINTS_PER_TASK.min(n / 8))
    }

    /// [`Shader::shade_par`] with a chosen task size: ranges longer than
    /// `max_points_per_task` (rounded up to a multiple of 8) are halved at a batch boundary,
    /// so an input no longer than that runs on the calling thread.
    pub fn shade_par_with<P, O>(
        &self,
        points: &P,
        mut out: O,
        max_points_per_task: usize,
    ) -> Result<(), ShadeError>
    where
        P: PointSource + Sync + ?Sized,
        O: SplitOutput,
    {
        let n = points.len()?;
        out.target().check_len(n)?;
        let grain = max_points_per_task.max(1).next_multiple_of(LANES);
        self.shade_range(points, 0, out, grain)
    }

    /// Shades `points[start .. start + out.len()]` into `out`, halving the range at a
    /// multiple of 8 until it is at most `grain` long.
    fn shade_range<P, O>(
        &self,
        points: &P,
        start: usize,
        mut out: O,
        grain: usize,
    ) -> Result<(), ShadeError>
    where
        P: PointSource + Sync + ?Sized,
        O: SplitOutput,
    {
        let len = out.len();
        if len <= grain {
            return self.shade(&Window { points, start, len }, out.target());
        }
        // Half, rounded up to whole batches: len > grain >= 8 gives 8 <= mid < len, and
        // `start + mid` stays a multiple of 8.
        let mid = (len / 2).next_multiple_of(LANES);
        let (head, tail) = out.split_at(mid);
        let (a, b) = rayon::join(
            || self.shade_range(points, start, head, grain),
            || self.shade_range(points, start + mid, tail, grain),
        );
        a.and(b)
    }
}
