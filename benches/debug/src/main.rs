//! gl-lighting-debug-probe: times every public driver of gl-lighting from a downstream
//! crate, in whatever profile it is built with, and checks that each one writes the right
//! colors and does not crash.
//!
//! The scenario is spot8 from `ScenarioFile::benchmark()`, on the first 65,536 points of its
//! vertex generator. Each driver runs in a child process of its own (this same binary with
//! `--only NAME`), so that a driver that aborts (a stack overflow is an abort, not a panic)
//! is reported as a crash while the others still run.
//!
//! ```text
//! gl-lighting-debug-probe [--check] [--reps N] [--min-ms MS] [--jobs N] [--only NAME] [--list]
//! ```
//!
//! - no option: every driver, timed as the fastest of `--reps` repetitions (default 5),
//!   each at least `--min-ms` of CPU time long (default 50 ms); a table, then one
//!   machine-readable line per driver: `probe<TAB>name<TAB>cpu<TAB>wall<TAB>status`, in ns
//!   per point.
//!
//! Two times are taken per repetition: the CPU time of all of the process's threads
//! (`clock_gettime(CLOCK_PROCESS_CPUTIME_ID)`: time on a CPU, in nanoseconds), which a busy
//! machine's other processes hardly change, and the wall time. For a single-threaded driver
//! the CPU time is its time alone on a core; for `shade_par` it is the work of all threads,
//! and the wall time is the one that shows the speed-up. Where that clock is missing, the
//! CPU column is the wall time.
//! - `--check`: every driver once, on a thread with a 2 MiB stack (rayon's pool too), with
//!   the output check, and no timing.
//! - `--jobs N`: run N drivers at once (default 1), each in its own process. The CPU times
//!   hardly change, the wall times do; it is for a quick run.
//! - `--only NAME`: one driver in this process (what the parent runs).
//! - `--list`: the drivers' names.
//!
//! The exit status is non-zero when any driver crashed, failed or wrote wrong colors.

mod cases;

use cases::{Data, POINTS, Reference, SCENARIO, Sources, on_small_stack};
use std::process::{Command, ExitCode, Stdio};
use std::time::{Duration, Instant};

/// What to run, from the command line.
struct Options {
    /// Run every driver once on a small stack, without timing.
    check: bool,
    /// Repetitions of each timing; the fastest counts.
    reps: u32,
    /// The least duration of one repetition.
    min: Duration,
    /// Run only this driver, in this process.
    only: Option<String>,
    /// Print the drivers' names.
    list: bool,
    /// How many drivers run at once, each in its own process.
    jobs: usize,
}

impl Options {
    /// Parses the command line.
    fn parse() -> Result<Self, String> {
        let mut o = Options {
            check: false,
            reps: 5,
            min: Duration::from_millis(50),
            only: None,
            list: false,
            jobs: 1,
        };
        let mut args = std::env::args().skip(1);
        while let Some(arg) = args.next() {
            let mut value = |what: &str| args.next().ok_or(format!("{what} needs a value"));
            match arg.as_str() {
                "--check" => o.check = true,
                "--list" => o.list = true,
                "--reps" => {
                    o.reps = value("--reps")?
                        .parse()
                        .map_err(|e| format!("--reps: {e}"))?;
                    if o.reps == 0 {
                        return Err("--reps must be at least 1".into());
                    }
                }
                "--min-ms" => {
                    let ms: u64 = value("--min-ms")?
                        .parse()
                        .map_err(|e| format!("--min-ms: {e}"))?;
                    o.min = Duration::from_millis(ms);
                }
                "--only" => o.only = Some(value("--only")?),
                "--jobs" => {
                    o.jobs = value("--jobs")?
                        .parse()
                        .map_err(|e| format!("--jobs: {e}"))?;
                    if o.jobs == 0 {
                        return Err("--jobs must be at least 1".into());
                    }
                }
                "-h" | "--help" => {
                    return Err(
                        "usage: gl-lighting-debug-probe [--check] [--reps N] [--min-ms MS] \
                         [--jobs N] [--only NAME] [--list]"
                            .into(),
                    );
                }
                other => return Err(format!("unknown argument {other:?} (try --help)")),
            }
        }
        Ok(o)
    }
}

/// A driver's time per point, in nanoseconds.
#[derive(Clone, Copy, Debug)]
struct Times {
    /// The fastest repetition's CPU time, all threads.
    cpu: f64,
    /// The fastest repetition's wall time.
    wall: f64,
}

/// How one driver did.
#[derive(Clone, Debug)]
struct Outcome {
    /// Its times, when it was timed.
    times: Option<Times>,
    /// `ok`, or what went wrong.
    status: String,
}

impl Outcome {
    /// A driver that could not be run.
    fn failed(status: String) -> Self {
        Self {
            times: None,
            status,
        }
    }

    /// The times as two tab-separated fields, `-` for a time not measured.
    fn fields(&self) -> String {
        match self.times {
            Some(t) => format!("{:.2}\t{:.2}", t.cpu, t.wall),
            None => "-\t-".to_owned(),
        }
    }
}

/// The CPU time all of this process's threads have used so far, in nanoseconds
/// (`CLOCK_PROCESS_CPUTIME_ID`), or `None` where that clock is not available. Unlike the
/// per-thread `schedstat` files, which show a running thread's time only as of its last
/// tick, it counts the running threads up to the moment it is read.
fn process_cpu_ns() -> Option<u64> {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `t` is a valid, writable timespec; the call writes only it.
    let status = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut t) };
    (status == 0).then(|| t.tv_sec as u64 * 1_000_000_000 + t.tv_nsec as u64)
}

/// A point in time on both clocks.
struct Stamp {
    wall: Instant,
    cpu: Option<u64>,
}

impl Stamp {
    fn now() -> Self {
        Self {
            cpu: process_cpu_ns(),
            wall: Instant::now(),
        }
    }

    /// Seconds since this stamp: (CPU, wall); the CPU time is the wall time where it is
    /// not available.
    fn elapsed(&self) -> (f64, f64) {
        let wall = self.wall.elapsed().as_secs_f64();
        let cpu = match (self.cpu, process_cpu_ns()) {
            (Some(a), Some(b)) => b.saturating_sub(a) as f64 * 1e-9,
            _ => wall,
        };
        (cpu, wall)
    }
}

/// The line a child prints for its parent.
const RESULT_TAG: &str = "result";

/// Times `pass` as the fastest of `reps` repetitions, each a whole number of passes lasting
/// at least `min` of CPU time, in nanoseconds per point; the fastest CPU time and the
/// fastest wall time are taken separately.
fn best_times(
    reps: u32,
    min: Duration,
    pass: &mut dyn FnMut() -> Result<(), String>,
) -> Result<Times, String> {
    let start = Stamp::now();
    pass()?;
    // The longer clock: a pass that waited for a CPU must not make the repetitions short.
    let (cpu_once, wall_once) = start.elapsed();
    let once = cpu_once.max(wall_once).max(1e-9);
    let iterations = (min.as_secs_f64() / once).ceil().max(1.0) as u32;
    let (mut cpu, mut wall) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..reps {
        let start = Stamp::now();
        for _ in 0..iterations {
            pass()?;
        }
        let (c, w) = start.elapsed();
        cpu = cpu.min(c / f64::from(iterations));
        wall = wall.min(w / f64::from(iterations));
    }
    let per_point = 1e9 / POINTS as f64;
    Ok(Times {
        cpu: cpu * per_point,
        wall: wall * per_point,
    })
}

/// Runs the driver `name` in this process: one pass and its check, then (unless
/// `check`) the timing and the check again.
fn run_one(data: &Data, name: &str, o: &Options) -> Result<Option<Times>, String> {
    let sources = Sources::new(data);
    let mut cases = cases::all(data, &sources);
    let case = cases
        .iter_mut()
        .find(|c| c.name == name)
        .ok_or_else(|| format!("no driver {name:?} (see --list)"))?;
    let reference = Reference::new(data, case.space, case.needs_back)?;
    let run = &mut case.run;
    run.pass().map_err(|e| format!("error: {e}"))?;
    run.verify(&reference)
        .map_err(|e| format!("wrong colors: {e}"))?;
    if o.check {
        return Ok(None);
    }
    let times = best_times(o.reps, o.min, &mut || {
        run.pass().map_err(|e| format!("error: {e}"))
    })?;
    run.verify(&reference)
        .map_err(|e| format!("wrong colors after timing: {e}"))?;
    Ok(Some(times))
}

/// The child's side: one driver, reported on stdout as a [`RESULT_TAG`] line.
fn child(name: &str, o: &Options) -> ExitCode {
    let result = Data::new().and_then(|data| {
        if o.check {
            // Everything, the reference included, on a thread with Rust's default stack.
            on_small_stack(|| run_one(&data, name, o))
        } else {
            run_one(&data, name, o)
        }
    });
    let (outcome, code) = match result {
        Ok(times) => (
            Outcome {
                times,
                status: "ok".to_owned(),
            },
            ExitCode::SUCCESS,
        ),
        Err(e) => (Outcome::failed(e), ExitCode::FAILURE),
    };
    println!(
        "{RESULT_TAG}\t{name}\t{}\t{}",
        outcome.fields(),
        outcome.status.replace(['\t', '\n'], " ")
    );
    code
}

/// Runs one driver in a child process and reads its result line; a child killed by a
/// signal (a stack overflow aborts) is a crash.
fn spawn(name: &str, o: &Options) -> Outcome {
    let exe = match std::env::current_exe() {
        Ok(exe) => exe,
        Err(e) => return Outcome::failed(format!("cannot find this executable: {e}")),
    };
    let mut command = Command::new(exe);
    command.args(["--only", name]);
    command.args(["--reps", &o.reps.to_string()]);
    command.args(["--min-ms", &o.min.as_millis().to_string()]);
    command.stdin(Stdio::null());
    if o.check {
        command.arg("--check");
    }
    let output = match command.stderr(Stdio::inherit()).output() {
        Ok(output) => output,
        Err(e) => return Outcome::failed(format!("cannot run the child: {e}")),
    };
    let stdout = String::from_utf8_lossy(&output.stdout);
    let line = stdout
        .lines()
        .find_map(|l| l.strip_prefix(RESULT_TAG)?.strip_prefix('\t'));
    let Some(line) = line else {
        return Outcome::failed(crash_status(&output.status));
    };
    let fields: Vec<&str> = line.splitn(4, '\t').collect();
    let time = |i: usize| fields.get(i).and_then(|t| t.parse().ok());
    let times = time(1).zip(time(2)).map(|(cpu, wall)| Times { cpu, wall });
    let status = fields.get(3).copied().unwrap_or("no status").to_owned();
    if status == "ok" && !output.status.success() {
        // It reported success and then died.
        return Outcome::failed(crash_status(&output.status));
    }
    Outcome { times, status }
}

/// How a child that printed no result ended.
fn crash_status(status: &std::process::ExitStatus) -> String {
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        if let Some(signal) = status.signal() {
            let name = match signal {
                6 => " (SIGABRT: an abort, e.g. a stack overflow)",
                11 => " (SIGSEGV)",
                _ => "",
            };
            return format!("crash: signal {signal}{name}");
        }
    }
    format!("crash: {status}")
}

/// The parent's side: every driver in a child process, a table, the machine-readable
/// lines.
fn parent(o: &Options) -> ExitCode {
    let data = match Data::new() {
        Ok(data) => data,
        Err(e) => {
            eprintln!("gl-lighting-debug-probe: {e}");
            return ExitCode::FAILURE;
        }
    };
    let sources = Sources::new(&data);
    let names: Vec<String> = cases::all(&data, &sources)
        .into_iter()
        .map(|c| c.name)
        .collect();
    if o.list {
        for name in &names {
            println!("{name}");
        }
        return ExitCode::SUCCESS;
    }
    println!(
        "gl-lighting-debug-probe: scenario {SCENARIO}, {POINTS} points, backend {:?} ({}), \
         this crate's debug assertions {}",
        data.shader.backend(),
        gl_lighting::instruction_set(),
        if cfg!(debug_assertions) { "on" } else { "off" },
    );
    if o.check {
        println!("mode: check (every driver once, 2 MiB stacks, colors checked)");
    } else {
        println!(
            "mode: timing (fastest of {} repetitions of at least {} ms)",
            o.reps,
            o.min.as_millis()
        );
    }
    let width = names.iter().map(String::len).max().unwrap_or(0);
    println!(
        "{:width$}  {:>10}  {:>10}  status",
        "driver", "cpu ns/pt", "wall ns/pt"
    );
    let mut results = Vec::new();
    for chunk in names.chunks(o.jobs) {
        let outcomes: Vec<Outcome> = std::thread::scope(|s| {
            let running: Vec<_> = chunk
                .iter()
                .map(|name| s.spawn(move || spawn(name, o)))
                .collect();
            running
                .into_iter()
                .map(|r| r.join().expect("a child's thread does not panic"))
                .collect()
        });
        for (name, outcome) in chunk.iter().zip(outcomes) {
            let (cpu, wall) = outcome.times.map_or_else(
                || ("-".to_owned(), "-".to_owned()),
                |t| (format!("{:.2}", t.cpu), format!("{:.2}", t.wall)),
            );
            println!("{name:width$}  {cpu:>10}  {wall:>10}  {}", outcome.status);
            results.push((name, outcome));
        }
    }
    let failed = results.iter().filter(|(_, r)| r.status != "ok").count();
    for (name, r) in &results {
        println!("probe\t{name}\t{}\t{}", r.fields(), r.status);
    }
    println!(
        "{} drivers, {} ok, {failed} failed",
        results.len(),
        results.len() - failed
    );
    if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}

fn main() -> ExitCode {
    match Options::parse() {
        Ok(o) => match &o.only {
            Some(name) => child(name, &o),
            None => parent(&o),
        },
        Err(e) => {
            eprintln!("gl-lighting-debug-probe: {e}");
            ExitCode::from(2)
        }
    }
}
