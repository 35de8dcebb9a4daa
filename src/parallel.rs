//! Multi-core slice driver (feature `rayon`).
//!
//! [`Shader::shade_par`] cuts the points into ranges whose boundaries are multiples of 8
//! and shades them on rayon's thread pool, each range through the same pass as
//! [`Shader::shade`], compiled in this crate. Since the batches are then exactly the
//! batches of a single-threaded run (the same 8 points, the same padding of the one partial
//! batch at the end), the colors are bit-for-bit those of [`Shader::shade`], for every
//! built-in layout (with the backend's own loads and stores) and for [`Outputs`](crate::Outputs)
//! with several targets.
//!
//! Every range reads the shared input by absolute index and writes its own rows of the
//! outputs, which the call borrows exclusively. A user's [`ColorTarget`](crate::ColorTarget)
//! cannot be cut into parts, so an output that contains one is shaded on the calling
//! thread (the same bits, one core).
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

use crate::data::{ColorOutput, LANES};
use crate::drivers::{
    AsSource, FrontEnd, Input, MAX_SINKS, Output, Pass, ShadeError, Sinks, Source, Target,
    check_targets,
};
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

impl Shader {
    /// Shades every point of `points` into `out` on the current rayon pool, with the same
    /// bits as [`Shader::shade`].
    ///
    /// Fails, before writing anything, when the input slices disagree in length or an
    /// output's length differs from the input's.
    #[inline]
    pub fn shade_par<P, O>(&self, points: &P, out: &mut O) -> Result<(), ShadeError>
    where
        P: AsSource + ?Sized,
        O: Output + ?Sized,
    {
        let source = points.source();
        out.with_targets(|targets| self.shade_par_targets(source, targets, None))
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
    #[inline]
    pub fn shade_par_with<P, O>(
        &self,
        points: &P,
        out: &mut O,
        max_points_per_task: usize,
    ) -> Result<(), ShadeError>
    where
        P: AsSource + ?Sized,
        O: Output + ?Sized,
    {
        let source = points.source();
        out.with_targets(|targets| {
            self.shade_par_targets(source, targets, Some(max_points_per_task))
        })
    }

    /// [`Shader::shade_par`] with its layouts spelled out (not generic); `None` for the
    /// task size is [`Shader::task_points`].
    pub fn shade_par_targets(
        &self,
        source: Source<'_>,
        targets: &mut [(ColorOutput, Target<'_>)],
        max_points_per_task: Option<usize>,
    ) -> Result<(), ShadeError> {
        let input = Input::new(source)?;
        let n = input.len();
        check_targets(targets, n)?;
        let grain = max_points_per_task
            .unwrap_or_else(|| self.task_points(n))
            .max(1)
            .next_multiple_of(LANES);
        for chunk in targets.chunks_mut(MAX_SINKS) {
            let sinks = Sinks::new(chunk);
            if sinks.has_custom() {
                // A user's target is only ever used from the calling thread.
                self.shade_range(&input, &sinks, 0, n, usize::MAX);
            } else {
                self.shade_range(&input, &sinks, 0, n, grain);
            }
        }
        Ok(())
    }

    /// Shades rows `start .. end`, halving the range at a multiple of 8 until it is at most
    /// `grain` long.
    fn shade_range(
        &self,
        input: &Input<'_>,
        sinks: &Sinks<'_>,
        start: usize,
        end: usize,
        grain: usize,
    ) {
        let len = end - start;
        if len <= grain {
            self.run(Pass {
                prepared: &self.prepared,
                input,
                sinks,
                front_end: None::<&FrontEnd<'_>>,
                start,
                end,
            });
            return;
        }
        // Half, rounded up to whole batches: len > grain >= 8 gives 8 <= mid < len, and
        // `start + mid` stays a multiple of 8.
        let mid = start + (len / 2).next_multiple_of(LANES);
        rayon::join(
            || self.shade_range(input, sinks, start, mid, grain),
            || self.shade_range(input, sinks, mid, end, grain),
        );
    }
}
