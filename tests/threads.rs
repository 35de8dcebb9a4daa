//! One prepared shader, many threads: a `Shader` is shared by reference between threads,
//! so every driver called on the same `&Shader` from several threads at once must give the
//! same bits as one call on one thread, for every backend this CPU runs. The same holds for
//! `shade_par`, whether it runs on a private rayon pool or is called from several plain
//! threads that share the global pool.

#![cfg(feature = "serde")]

mod common;

use gl_lighting::scenarios::{ScenarioFile, SoaVertices};
use gl_lighting::{AosPoints, Shader, SoaColorsMut, Vertex};
use glam::{Vec3, Vec4};

/// Not a multiple of 8 or 16, so every driver also shades a partial last batch.
const N: usize = 20_003;

const THREADS: usize = 8;

/// `spot8` has eight spot lights; `full8` is two-sided, so the back outputs carry
/// values of their own rather than zeros.
const SCENARIOS: [&str; 2] = ["spot8", "full8"];

/// One input in every layout the drivers read.
struct Input {
    vertices: Vec<Vertex>,
    soa: SoaVertices,
    position: Vec<Vec3>,
    normal: Vec<Vec3>,
}

impl Input {
    fn new(file: &ScenarioFile, n: usize) -> Self {
        let vertices = file.generator.vertices(n);
        Self {
            soa: SoaVertices::from_vertices(&vertices),
            position: vertices.iter().map(|v| Vec3::from(v.position)).collect(),
            normal: vertices.iter().map(|v| Vec3::from(v.normal)).collect(),
            vertices,
        }
    }
}

/// The bits every driver wrote for one input.
#[derive(PartialEq)]
struct Results {
    soa: [Vec<u32>; 4],
    aos: Vec<[u32; 4]>,
    vertices: Vec<[u32; 4]>,
    rgba8: Vec<[u8; 4]>,
    outputs: Vec<Vec<[u32; 4]>>,
}

fn f32_bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn shade_every_driver(shader: &Shader, input: &Input) -> Results {
    let n = input.vertices.len();
    let backend = shader.backend().name();

    let mut channels = [
        vec![f32::NAN; n],
        vec![f32::NAN; n],
        vec![f32::NAN; n],
        vec![f32::NAN; n],
    ];
    {
        let [r, g, b, a] = &mut channels;
        let mut out = SoaColorsMut { r, g, b, a };
        shader
            .shade(&input.soa.points(), &mut out)
            .unwrap_or_else(|e| panic!("{backend} SoA -> SoA colors: {e}"));
    }

    let mut aos = vec![Vec4::NAN; n];
    shader
        .shade(
            &AosPoints {
                position: &input.position,
                normal: &input.normal,
                color: None,
            },
            &mut aos[..],
        )
        .unwrap_or_else(|e| panic!("{backend} AoS -> Vec4: {e}"));

    let mut vertices = vec![Vec4::NAN; n];
    shader
        .shade_vertices(&input.vertices, &mut vertices)
        .unwrap_or_else(|e| panic!("{backend} [Vertex] -> Vec4: {e}"));

    // Prefilled with a value the color sum cannot round to everywhere, so a point left
    // unwritten shows up as a difference.
    let mut rgba8 = vec![[0x5a; 4]; n];
    shader
        .shade(&input.vertices[..], &mut rgba8[..])
        .unwrap_or_else(|e| panic!("{backend} [Vertex] -> RGBA8: {e}"));

    let outputs = common::shade_all_outputs(shader, &input.vertices[..], n, Vec4::NAN);

    Results {
        soa: channels.each_ref().map(|c| f32_bits(c)),
        aos: common::bits(&aos),
        vertices: common::bits(&vertices),
        rgba8,
        outputs: outputs.iter().map(|s| common::bits(s)).collect(),
    }
}

/// Names the first driver whose result differs, and the first point where it does.
fn assert_same(what: &str, got: &Results, want: &Results) {
    fn first_diff<T: PartialEq + std::fmt::Debug>(what: &str, driver: &str, got: &[T], want: &[T]) {
        assert_eq!(got.len(), want.len(), "{what}, {driver}: length");
        if let Some(i) = (0..got.len()).find(|&i| got[i] != want[i]) {
            panic!(
                "{what}, {driver}: point {i} is {:?}, single-threaded {:?}",
                got[i], want[i]
            );
        }
    }
    for (k, channel) in ["r", "g", "b", "a"].iter().enumerate() {
        first_diff(
            what,
            &format!("SoA -> SoA colors ({channel})"),
            &got.soa[k],
            &want.soa[k],
        );
    }
    first_diff(what, "AoS -> Vec4", &got.aos, &want.aos);
    first_diff(what, "[Vertex] -> Vec4", &got.vertices, &want.vertices);
    first_diff(what, "[Vertex] -> RGBA8", &got.rgba8, &want.rgba8);
    for (k, o) in gl_lighting::ColorOutput::ALL.iter().enumerate() {
        first_diff(
            what,
            &format!("Outputs ({})", o.name()),
            &got.outputs[k],
            &want.outputs[k],
        );
    }
    // The field-by-field checks above cover everything; this guards a field added later.
    assert!(got == want, "{what}: results differ");
}

/// Runs `f` on `threads` threads at once and collects what each returned, in thread order.
fn on_threads<T: Send>(threads: usize, f: impl Fn() -> T + Sync) -> Vec<T> {
    std::thread::scope(|s| {
        // Spawn every thread before joining any, so that they really run together.
        let handles: Vec<_> = (0..threads).map(|_| s.spawn(&f)).collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a thread panicked"))
            .collect()
    })
}

#[test]
fn every_driver_gives_the_same_bits_from_many_threads_sharing_one_shader() {
    let file = ScenarioFile::benchmark();
    let input = Input::new(&file, N);
    for name in SCENARIOS {
        let state = &file.scenario(name).expect("a bench scenario").state;
        for shader in common::shaders(state) {
            let backend = shader.backend().name();
            let want = shade_every_driver(&shader, &input);
            // The two-sided scenario must actually light the back, or its back outputs
            // would compare equal without testing anything.
            if state.light_model.two_side {
                assert!(
                    want.outputs[3].iter().any(|c| c.iter().any(|&b| b != 0)),
                    "{name}, {backend}: the back color sum is all zero"
                );
            }
            let got = on_threads(THREADS, || shade_every_driver(&shader, &input));
            for (t, got) in got.iter().enumerate() {
                assert_same(
                    &format!("{name}, {backend}, thread {t} of {THREADS}"),
                    got,
                    &want,
                );
            }
        }
    }
}

#[cfg(feature = "rayon")]
mod par {
    use super::*;

    /// The single-threaded colors of `vertices`.
    fn serial(shader: &Shader, vertices: &[Vertex]) -> Vec<[u32; 4]> {
        let mut out = vec![Vec4::NAN; vertices.len()];
        shader
            .shade(vertices, &mut out[..])
            .unwrap_or_else(|e| panic!("{}: {e}", shader.backend().name()));
        common::bits(&out)
    }

    /// `shade_par` with its own task size, and with tasks small enough that the input is
    /// certainly split between threads (and at a point that is not a multiple of 16).
    fn parallel(shader: &Shader, vertices: &[Vertex]) -> [Vec<[u32; 4]>; 2] {
        let backend = shader.backend().name();
        let mut default = vec![Vec4::NAN; vertices.len()];
        shader
            .shade_par(vertices, &mut default[..])
            .unwrap_or_else(|e| panic!("{backend} shade_par: {e}"));
        let mut small = vec![Vec4::NAN; vertices.len()];
        shader
            .shade_par_with(vertices, &mut small[..], 1_000)
            .unwrap_or_else(|e| panic!("{backend} shade_par_with: {e}"));
        [common::bits(&default), common::bits(&small)]
    }

    fn assert_par(what: &str, got: &[Vec<[u32; 4]>; 2], want: &[[u32; 4]]) {
        for (variant, got) in ["shade_par", "shade_par_with(1000)"].iter().zip(got) {
            assert_eq!(got.len(), want.len(), "{what}, {variant}: length");
            if let Some(i) = (0..got.len()).find(|&i| got[i] != want[i]) {
                panic!(
                    "{what}, {variant}: point {i} is {:?}, shade gives {:?}",
                    got[i], want[i]
                );
            }
        }
    }

    #[test]
    fn shade_par_matches_shade_on_a_private_pool_and_from_plain_threads() {
        let file = ScenarioFile::benchmark();
        let vertices = file.generator.vertices(N);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .expect("a rayon pool");
        for name in SCENARIOS {
            let state = &file.scenario(name).expect("a bench scenario").state;
            for shader in common::shaders(state) {
                let backend = shader.backend().name();
                let want = serial(&shader, &vertices);

                let got = pool.install(|| parallel(&shader, &vertices));
                assert_par(&format!("{name}, {backend}, 3-thread pool"), &got, &want);

                let got = on_threads(4, || parallel(&shader, &vertices));
                for (t, got) in got.iter().enumerate() {
                    assert_par(
                        &format!("{name}, {backend}, caller thread {t} of 4"),
                        got,
                        &want,
                    );
                }
            }
        }
    }
}
