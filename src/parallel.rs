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
use core::mem;
use core::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::thread::{self, Thread};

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
    /// [`MIN_TASK_NANOS`] of estimated work, and no larger than
    /// [`DEFAULT_MAX_POINTS_PER_TASK`] where there are enough points for that. An input of
    /// less than two such tasks runs on the calling thread (the result is `n`): waking a
    /// helper costs the caller a system call, which only two tasks' work pays back.
    #[must_use]
    pub fn task_points(&self, n: usize) -> usize {
        let per_point = self.prepared.estimated_ns_per_point();
        let smallest = (MIN_TASK_NANOS / per_point).ceil() as usize;
        // Measured on 4096 points of eight directional lights (about 1.2 tasks' worth): cut
        // into a task and a short rest, `shade_par` took 1.06-1.16 times as long as `shade`
        // in three runs and 0.88 in two, as the other core was busy or idle.
        if n < 2 * smallest {
            return n;
        }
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
            let mut sinks = Sinks::new();
            sinks.push(chunk);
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
    /// The calling thread starts on the first range at once and never waits for a helper
    /// that has not started: when it finds the ranges taken, it closes the call, waits for
    /// the helpers already inside (each at most one range from done) and returns; a helper
    /// that starts later finds the call closed and returns without touching it. So the call
    /// takes at most the serial time plus the last helper range, however late the pool's
    /// threads wake. Two earlier forms waited for every helper job: `rayon::join` put the
    /// caller to sleep until a worker had done the whole call (3-5x slower than `shade` on
    /// 4096 points of eight lights, on a 2-vCPU virtual machine), and a scope of jobs made
    /// the caller wait for a worker's wake-up even when it had shaded every range itself
    /// (with the machine's other core busy, 1.5-2.7x slower than `shade` on 4096 points of
    /// eight lights, against 1.04-1.15x now; see docs/performance.md).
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
        let helpers = rayon::current_num_threads()
            .saturating_sub(1)
            .min(n / grain);
        let call = Arc::new(Call {
            next: AtomicUsize::new(0),
            inside: AtomicUsize::new(0),
            caller: thread::current(),
        });
        // Declared before any helper exists, so that the caller waits for the helpers
        // inside however it leaves (an unwinding pass included) while `pass` and what it
        // borrows are still alive.
        let _close = CloseOnDrop(&call);
        let pass: &(dyn Fn(usize, usize) + Sync) = &pass;
        // SAFETY: only the lifetime of the borrow is changed (the same fat pointer). A
        // helper dereferences it only between entering the call while it is open and
        // leaving it, and `_close` does not let this function return (or unwind) before
        // every helper that entered has left, so `pass` outlives every use.
        let erased = ErasedPass(unsafe {
            mem::transmute::<
                *const (dyn Fn(usize, usize) + Sync + '_),
                *const (dyn Fn(usize, usize) + Sync + 'static),
            >(pass)
        });
        for _ in 0..helpers {
            let call = Arc::clone(&call);
            rayon::spawn(move || {
                // The whole wrapper, which is `Send`: a closure would otherwise capture
                // only its raw-pointer field, which is not.
                let erased = erased;
                let Some(_inside) = Inside::enter(&call) else {
                    return;
                };
                // SAFETY: the call is open and this helper is counted inside it, so the
                // caller is still in `shade_range` and `pass` alive (see `erased`).
                let pass = unsafe { &*erased.0 };
                claim_and_shade(&call.next, pass, n, grain);
            });
        }
        claim_and_shade(&call.next, pass, n, grain);
    }
}

/// Claims ranges of `grain` rows from `next` and shades them until the rows run out.
fn claim_and_shade(
    next: &AtomicUsize,
    pass: &(dyn Fn(usize, usize) + Sync),
    n: usize,
    grain: usize,
) {
    loop {
        // Every claim past `n` leaves `next` at most `n + threads · grain`, far from
        // overflow for any slice length.
        let start = next.fetch_add(grain, Ordering::Relaxed);
        if start >= n {
            break;
        }
        pass(start, (start + grain).min(n));
    }
}

/// What one `shade_range` call shares with its helper jobs, which may outlive it.
struct Call {
    /// The first row of the next unclaimed range.
    next: AtomicUsize,
    /// The helpers inside the call, plus [`CLOSED`] once the caller has closed it.
    inside: AtomicUsize,
    /// The calling thread, woken by the last helper to leave a closed call.
    caller: Thread,
}

/// The flag of a closed call in [`Call::inside`].
const CLOSED: usize = 1 << (usize::BITS - 1);

/// A helper's count in [`Call::inside`], taken only while the call is open.
struct Inside<'c>(&'c Call);

impl<'c> Inside<'c> {
    /// Enters `call`, or `None` when the caller has closed it (the helper then must not
    /// touch the call's borrowed data).
    fn enter(call: &'c Call) -> Option<Self> {
        // Counted in first, so that a caller closing at the same moment waits for it.
        let entered = Inside(call);
        (call.inside.fetch_add(1, Ordering::Acquire) & CLOSED == 0).then_some(entered)
    }
}

impl Drop for Inside<'_> {
    fn drop(&mut self) {
        // Release: the helper's reads and writes of the call's data happen before the
        // caller sees the count drop. The last one out of a closed call wakes the caller,
        // also when it entered after the close (the caller may have seen that count and
        // gone to sleep), so the caller can get an unpark after it has left; `thread::park`
        // allows spurious wake-ups, so no code may give an unpark any other meaning.
        if self.0.inside.fetch_sub(1, Ordering::Release) == CLOSED + 1 {
            self.0.caller.unpark();
        }
    }
}

/// Closes the call and waits for the helpers inside, when the caller leaves
/// `shade_range`.
struct CloseOnDrop<'c>(&'c Call);

impl Drop for CloseOnDrop<'_> {
    fn drop(&mut self) {
        let mut inside = self.0.inside.fetch_or(CLOSED, Ordering::Acquire);
        while inside & !CLOSED != 0 {
            // A spurious wake-up (or an unpark meant for an earlier call) only goes round
            // the loop again.
            thread::park();
            inside = self.0.inside.load(Ordering::Acquire);
        }
    }
}

/// The call's range pass with its lifetime erased, sent to the helper jobs.
#[derive(Clone, Copy)]
struct ErasedPass(*const (dyn Fn(usize, usize) + Sync + 'static));

// SAFETY: the pointee is `Sync`, so using it from another thread is sound; when that
// use may happen is the protocol of `Call` (see `shade_range`).
unsafe impl Send for ErasedPass {}
