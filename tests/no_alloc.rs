//! Zero allocation in the hot path: once a `Shader` is prepared and the inputs and outputs
//! exist, shading allocates nothing, for every driver, every backend this CPU runs, full
//! batches and a partial last batch alike. A counting global allocator records each
//! thread's allocations, so tests running in parallel do not see each other's.
//!
//! Every driver of `tests/common/drivers.rs` is checked except two, on purpose, neither of
//! them the crate's hot path: `shade_par_with`, since rayon may allocate (job queues, the
//! lazily built global pool), and `terms_batch`, whose per-term breakdown holds one `Vec`
//! of terms per face and point.

#![cfg(feature = "serde")]

mod common;
#[path = "common/counting_alloc.rs"]
mod counting_alloc;
#[path = "common/drivers.rs"]
mod drivers;

use counting_alloc::allocations;
use drivers::{Inputs, Targets};
use gl_lighting::scenarios::ScenarioFile;
use gl_lighting::{LightingState, Shader};
use glam::Vec4;

/// How many allocations `f` made on this thread.
fn allocations_in(f: impl FnOnce()) -> usize {
    let before = allocations();
    f();
    allocations() - before
}

/// 1000 is whole 8-point batches (but not whole 16-point groups); 1003 and 7 end in a
/// partial batch, and 7 is nothing but one.
const SIZES: [usize; 3] = [1000, 1003, 7];

/// One directional light, eight spot lights, and the two-sided eight-light scenario, so
/// that the kernel's optional paths run too.
fn states() -> Vec<(&'static str, LightingState)> {
    let file = ScenarioFile::benchmark();
    ["dir1", "spot8", "full8"]
        .into_iter()
        .map(|name| {
            let scenario = file.scenario(name).expect("a bench scenario");
            (name, scenario.state.clone())
        })
        .collect()
}

#[test]
fn the_counter_sees_allocations() {
    // Without this, a counter that never counts would pass every other test.
    let n = allocations_in(|| drop(std::hint::black_box(vec![0u8; 16])));
    assert_eq!(n, 1, "the counting allocator must count a Vec allocation");
}

#[test]
fn shading_allocates_nothing() {
    for (state_name, state) in states() {
        for shader in common::shaders(&state) {
            for n in SIZES {
                check(&shader, state_name, n);
            }
        }
    }
}

fn check(shader: &Shader, state_name: &str, n: usize) {
    let backend = shader.backend().name();
    let inputs = Inputs::bench(n);
    let mut targets = Targets::new(n);
    // Building an `Outputs` boxes its targets, so it is built outside the counted calls;
    // only shading through it must not allocate.
    let mut streams = drivers::streams(n);
    let mut outputs = drivers::every_output(&mut streams);
    for driver in drivers::drivers().filter(|&d| d != drivers::PAR && d != "terms_batch") {
        // Twice: a first call that set something up lazily would pass as "once", but a
        // per-call allocation shows in either.
        for call in 1..=2 {
            let count = allocations_in(|| {
                drivers::run(shader, driver, &inputs, &mut targets, &mut outputs)
                    .expect("equal lengths");
            });
            assert_eq!(
                count, 0,
                "{state_name}, {backend}, n = {n}, {driver}: call {call} allocated {count} times"
            );
        }
    }
    drop(outputs);

    // Shading really wrote something: an all-zero result would also come from a driver
    // that returned early.
    assert!(
        streams[0].iter().any(|c| *c != Vec4::ZERO)
            && targets.rgba8.iter().any(|c| *c != [0; 4])
            && targets.clip.iter().any(|c| *c != Vec4::ZERO),
        "{state_name}, {backend}, n = {n}: nothing was shaded"
    );
}
