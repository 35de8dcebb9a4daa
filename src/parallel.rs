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
use core::sync::atomic::{AtomicUsize, Ordering};

/// The default task size: the points are cut into ranges of this many (the last one
/// shorter), which the calling thread and the pool's threads take in turn.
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

    /// [`Shader::shade_par`] with a chosen task size: the points are cut into ranges of
    /// `max_points_per_task` (rounded up to a multiple of 8, the last range shorter), so an
    /// input no longer than that runs on the calling thread.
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
        // Any task size at least `n` means one range; capping it there keeps the rounding
        // up from overflowing for a size near `usize::MAX`.
        let grain = max_points_per_task
            .unwrap_or_else(|| self.task_points(n))
            .clamp(1, n.max(1))
            .next_multiple_of(LANES);
        for chunk in targets.chunks_mut(MAX_SINKS) {
            let sinks = Sinks::new(chunk);
            if sinks.has_custom() {
                // A user's target is only ever used from the calling thread.
                self.shade_range(&input, &sinks, n, usize::MAX);
            } else {
                self.shade_range(&input, &sinks, n, grain);
            }
        }
        Ok(())
    }

    /// Shades rows `0 .. n` in ranges of `grain` rows (a multiple of 8), claimed from a
    /// shared counter by the calling thread and by one job per other thread of the pool;
    /// an input no longer than `grain` runs on the calling thread alone.
    ///
    /// The calling thread starts on the first range at once. An earlier form halved the
    /// range with `rayon::join`, which from outside the pool hands the whole call to a
    /// worker and puts the caller to sleep until it is done: two thread wake-ups on the
    /// critical path, which on a 2-vCPU virtual machine cost about 90 µs and made
    /// `shade_par` 3-5x slower than `shade` on 4096 points of eight lights (measured in
    /// `parallel/*`). Now a worker that wakes late finds the ranges taken and returns, so
    /// the call waits at most for that wake-up, never for a sleeping caller.
    fn shade_range(&self, input: &Input<'_>, sinks: &Sinks<'_>, n: usize, grain: usize) {
        let pass = |start: usize, end: usize| {
            self.run(Pass {
                prepared: &self.prepared,
                input,
                sinks,
                front_end: None::<&FrontEnd<'_>>,
                start,
                end,
            })
        };
        if n <= grain {
            pass(0, n);
            return;
        }
        let next = AtomicUsize::new(0);
        // Every claim past `n` leaves `next` at most `n + threads · grain`, far from overflow
        // for any slice length.
        let claim_and_shade = || {
            loop {
                let start = next.fetch_add(grain, Ordering::Relaxed);
                if start >= n {
                    break;
                }
                pass(start, (start + grain).min(n));
            }
        };
        let helpers = rayon::current_num_threads()
            .saturating_sub(1)
            .min(n / grain);
        rayon::in_place_scope(|scope| {
            for _ in 0..helpers {
                scope.spawn(|_| claim_and_shade());
            }
            claim_and_shade();
        });
    }
}
