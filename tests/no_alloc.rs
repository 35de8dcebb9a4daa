//! Zero allocation in the hot path: once a `Shader` is prepared and the inputs and outputs
//! exist, shading allocates nothing, for every driver, every backend this CPU runs, full
//! batches and a partial last batch alike. A counting global allocator records each
//! thread's allocations, so tests running in parallel do not see each other's.
//!
//! `shade_par` is left out on purpose: rayon may allocate (job queues, the lazily built
//! global pool), which is not the crate's hot path.

#![cfg(feature = "serde")]

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use gl_lighting::scenarios::{ScenarioFile, SoaVertices, VertexGenerator};
use gl_lighting::{AosPoints, ColorOutput, LightingState, Outputs, Shader, SoaColorsMut, Vertex};
use glam::{Vec3, Vec4};

thread_local! {
    // A const initializer and a type without `Drop`: reading it never allocates or
    // registers a destructor, which would recurse into the allocator.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

struct Counting;

impl Counting {
    fn count() {
        // `try_with`: a thread being torn down may still free or allocate after its
        // locals are gone.
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
    }
}

// SAFETY: every call is forwarded unchanged to `System`; the counter has no effect on
// the memory handed out.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        Self::count();
        // SAFETY: the caller's guarantees for this call, passed on unchanged.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        Self::count();
        // SAFETY: the caller's guarantees for this call, passed on unchanged.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        Self::count();
        // SAFETY: the caller's guarantees for this call, passed on unchanged.
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: the caller's guarantees for this call, passed on unchanged.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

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
    let vertices: Vec<Vertex> = VertexGenerator::BENCH.vertices(n);
    let soa = SoaVertices::from_vertices(&vertices);
    let position: Vec<Vec3> = vertices.iter().map(|v| Vec3::from(v.position)).collect();
    let normal: Vec<Vec3> = vertices.iter().map(|v| Vec3::from(v.normal)).collect();
    let color = vec![Vec4::new(0.5, 0.25, 1.0, 0.75); n];
    let mut channels = [vec![0.0f32; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    let mut vec4s = vec![Vec4::ZERO; n];
    let mut rgba8 = vec![[0u8; 4]; n];
    let mut streams = vec![vec![Vec4::ZERO; n]; ColorOutput::ALL.len()];

    let assert_none = |driver: &str, f: &mut dyn FnMut()| {
        // Twice: a first call that set something up lazily would pass as "once", but a
        // per-call allocation shows in either.
        for call in 1..=2 {
            let count = allocations_in(&mut *f);
            assert_eq!(
                count, 0,
                "{state_name}, {backend}, n = {n}, {driver}: call {call} allocated {count} times"
            );
        }
    };

    assert_none("shade SoA -> SoA colors", &mut || {
        let [r, g, b, a] = &mut channels;
        shader
            .shade(&soa.points(), &mut SoaColorsMut { r, g, b, a })
            .expect("equal lengths");
    });
    assert_none("shade_soa", &mut || {
        let [r, g, b, a] = &mut channels;
        let p = soa.points();
        shader
            .shade_soa(p.position, p.normal, &mut SoaColorsMut { r, g, b, a })
            .expect("equal lengths");
    });
    assert_none("shade_aos", &mut || {
        shader
            .shade_aos(&position, &normal, &mut vec4s)
            .expect("equal lengths");
    });
    assert_none("shade AoS with colors -> Vec4", &mut || {
        let points = AosPoints {
            position: &position,
            normal: &normal,
            color: Some(&color),
        };
        shader
            .shade(&points, &mut vec4s[..])
            .expect("equal lengths");
    });
    assert_none("shade_vertices", &mut || {
        shader
            .shade_vertices(&vertices, &mut vec4s)
            .expect("equal lengths");
    });
    assert_none("shade [Vertex] -> RGBA8", &mut || {
        shader
            .shade(&vertices[..], &mut rgba8[..])
            .expect("equal lengths");
    });
    assert_none("shade SoA -> RGBA8", &mut || {
        shader
            .shade(&soa.points(), &mut rgba8[..])
            .expect("equal lengths");
    });

    // Building an `Outputs` boxes its targets, so it is built outside the counted call;
    // only shading through it must not allocate.
    let mut outputs = Outputs::new();
    for (o, s) in ColorOutput::ALL.iter().zip(streams.iter_mut()) {
        outputs = outputs.with(*o, s.as_mut_slice());
    }
    assert_none("shade [Vertex] -> Outputs (all six)", &mut || {
        shader
            .shade(&vertices[..], &mut outputs)
            .expect("equal lengths");
    });
    drop(outputs);

    // Shading really wrote something: an all-zero result would also come from a driver
    // that returned early.
    assert!(
        streams[0].iter().any(|c| *c != Vec4::ZERO) && rgba8.iter().any(|c| *c != [0; 4]),
        "{state_name}, {backend}, n = {n}: nothing was shaded"
    );
}
