//! The rayon driver gives the single-threaded driver's bits, for every layout it supports
//! and for lengths around the batch size and the task size.
#![cfg(feature = "rayon")]

mod common;

use common::bits;

use gl_lighting::scenarios::{SoaVertices, VertexGenerator};
use gl_lighting::{
    AosPoints, ColorMaterial, Light, LightingState, Material, ShadeError, Shader, SoaColorsMut,
    SoaPoints, Vertex,
};
use glam::{Vec3, Vec4};

const TASK: usize = gl_lighting::parallel::DEFAULT_MAX_POINTS_PER_TASK;

/// Lengths around one batch (8), at and past the default task size, and one that splits
/// into several tasks with a partial batch at the end.
const LENGTHS: [usize; 12] = [
    0,
    1,
    7,
    8,
    9,
    15,
    16,
    17,
    1003,
    TASK,
    TASK + 1,
    3 * TASK + 5,
];

/// Task sizes: every batch its own task, an odd size that is rounded up, the largest size
/// there is (one task; rounding it up must not overflow), and the default.
const GRAINS: [Option<usize>; 5] = [Some(1), Some(8), Some(27), Some(usize::MAX), None];

/// Eight spot lights, local viewer, two-sided with separate specular: every kernel path.
fn full_state() -> LightingState {
    let mut state = LightingState::with_lights((0..8).map(|i| {
        let angle = i as f32 * 0.785;
        let position = Vec3::new(4.0 * angle.cos(), 4.0 * angle.sin(), -3.0);
        Light {
            spot_direction: Vec3::new(0.0, 0.0, -6.0) - position,
            spot_cutoff: 30.0 + 4.0 * i as f32,
            spot_exponent: 2.0 * i as f32,
            linear_attenuation: 0.05,
            quadratic_attenuation: 0.01,
            ..Light::point(position, Vec4::ONE)
        }
    }));
    state.light_model.local_viewer = true;
    state.light_model.two_side = true;
    state.light_model.color_control = gl_lighting::ColorControl::SeparateSpecularColor;
    state.material.specular = Vec4::ONE;
    state.material.shininess = 32.0;
    state.back_material = Some(Material {
        diffuse: Vec4::new(0.3, 0.5, 0.8, 1.0),
        ..Material::default()
    });
    state
}

fn shaders() -> Vec<Shader> {
    let mut color_material = full_state();
    color_material.color_material = Some(ColorMaterial::default());
    [full_state(), color_material]
        .iter()
        .map(|s| Shader::new(s).unwrap())
        .collect()
}

fn par<P, O>(
    shader: &Shader,
    points: &P,
    out: &mut O,
    grain: Option<usize>,
) -> Result<(), ShadeError>
where
    P: gl_lighting::AsSource + ?Sized,
    O: gl_lighting::Output + ?Sized,
{
    match grain {
        Some(g) => shader.shade_par_with(points, out, g),
        None => shader.shade_par(points, out),
    }
}

/// Four SoA channels, each filled with a sentinel that no lit color equals.
fn soa_channels(n: usize) -> [Vec<f32>; 4] {
    core::array::from_fn(|_| vec![-7.0; n])
}

fn soa_out(c: &mut [Vec<f32>; 4]) -> SoaColorsMut<'_> {
    let [r, g, b, a] = c;
    SoaColorsMut { r, g, b, a }
}

fn channel_bits(c: &[Vec<f32>; 4]) -> Vec<u32> {
    c.iter().flatten().map(|x| x.to_bits()).collect()
}

#[test]
fn soa_in_soa_out_matches_the_single_threaded_driver() {
    for shader in shaders() {
        for n in LENGTHS {
            let soa = SoaVertices::from_vertices(&VertexGenerator::BENCH.vertices(n));
            // Per-point colors, used by the color-material shader; ignored by the other.
            let colors: [Vec<f32>; 4] = core::array::from_fn(|ch| {
                (0..n)
                    .map(|i| ((i * 7 + ch * 3) % 11) as f32 / 10.0)
                    .collect()
            });
            let points = SoaPoints {
                color: Some(colors.each_ref().map(Vec::as_slice)),
                ..soa.points()
            };
            let mut expected = soa_channels(n);
            shader.shade(&points, &mut soa_out(&mut expected)).unwrap();
            for grain in GRAINS {
                let mut got = soa_channels(n);
                par(&shader, &points, &mut soa_out(&mut got), grain).unwrap();
                assert_eq!(
                    channel_bits(&got),
                    channel_bits(&expected),
                    "n = {n}, grain = {grain:?}"
                );
            }
        }
    }
}

#[test]
fn vertices_in_vec4_and_rgba8_out_match_the_single_threaded_driver() {
    let shader = &shaders()[0];
    for n in LENGTHS {
        let vertices = VertexGenerator::BENCH.vertices(n);
        let mut expected = vec![Vec4::splat(-7.0); n];
        shader.shade(&vertices[..], &mut expected[..]).unwrap();
        let mut expected8 = vec![[1u8, 2, 3, 4]; n];
        shader.shade(&vertices[..], &mut expected8[..]).unwrap();
        for grain in GRAINS {
            let mut got = vec![Vec4::splat(-7.0); n];
            par(shader, &vertices[..], &mut got[..], grain).unwrap();
            assert_eq!(bits(&got), bits(&expected), "n = {n}, grain = {grain:?}");
            let mut got8 = vec![[1u8, 2, 3, 4]; n];
            par(shader, &vertices[..], &mut got8[..], grain).unwrap();
            assert_eq!(got8, expected8, "n = {n}, grain = {grain:?}");
        }
    }
}

#[test]
fn glam_aos_in_vec4_out_matches_the_single_threaded_driver() {
    let shader = &shaders()[1];
    for n in LENGTHS {
        let vertices = VertexGenerator::BENCH.vertices(n);
        let position: Vec<Vec3> = vertices.iter().map(|v| Vec3::from(v.position)).collect();
        let normal: Vec<Vec3> = vertices.iter().map(|v| Vec3::from(v.normal)).collect();
        let color: Vec<Vec4> = (0..n)
            .map(|i| Vec4::new(1.0, (i % 5) as f32 / 4.0, 0.5, 1.0))
            .collect();
        let points = AosPoints {
            position: &position,
            normal: &normal,
            color: Some(&color),
        };
        let mut expected = vec![Vec4::splat(-7.0); n];
        shader.shade(&points, &mut expected[..]).unwrap();
        for grain in GRAINS {
            let mut got = vec![Vec4::splat(-7.0); n];
            par(shader, &points, &mut got[..], grain).unwrap();
            assert_eq!(bits(&got), bits(&expected), "n = {n}, grain = {grain:?}");
        }
    }
}

#[test]
fn runs_on_the_pool_it_is_installed_in() {
    // Three threads on any machine, so the ranges really run concurrently.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(3)
        .build()
        .unwrap();
    let shader = &shaders()[0];
    let vertices = VertexGenerator::BENCH.vertices(10_003);
    let mut expected = vec![Vec4::ZERO; vertices.len()];
    shader.shade(&vertices[..], &mut expected[..]).unwrap();
    let mut got = vec![Vec4::ZERO; vertices.len()];
    pool.install(|| shader.shade_par_with(&vertices[..], &mut got[..], 64))
        .unwrap();
    assert_eq!(bits(&got), bits(&expected));
}

#[test]
fn length_mismatches_are_errors_and_write_nothing() {
    let shader = &shaders()[0];
    let vertices = vec![Vertex::default(); 100];
    // Output one short.
    let mut out = vec![Vec4::splat(-7.0); 99];
    assert_eq!(
        shader.shade_par_with(&vertices[..], &mut out[..], 8),
        Err(ShadeError::LengthMismatch {
            what: "output",
            expected: 100,
            found: 99
        })
    );
    assert!(out.iter().all(|&c| c == Vec4::splat(-7.0)));

    // One SoA output channel short: the error names the channel.
    let soa = SoaVertices::from_vertices(&vertices);
    let mut channels = soa_channels(100);
    channels[2].pop();
    assert_eq!(
        shader.shade_par_with(&soa.points(), &mut soa_out(&mut channels), 8),
        Err(ShadeError::LengthMismatch {
            what: "output.b",
            expected: 100,
            found: 99
        })
    );
    assert!(channels.iter().flatten().all(|&x| x == -7.0));

    // One SoA input slice short.
    let short = &soa.normal[1][..50];
    let points = SoaPoints {
        normal: [&soa.normal[0], short, &soa.normal[2]],
        ..soa.points()
    };
    let mut out = vec![Vec4::splat(-7.0); 100];
    assert_eq!(
        shader.shade_par(&points, &mut out[..]),
        Err(ShadeError::LengthMismatch {
            what: "normal.y",
            expected: 100,
            found: 50
        })
    );
    assert!(out.iter().all(|&c| c == Vec4::splat(-7.0)));
}

/// A call never waits for a helper job that has not started: with every thread of the
/// global pool held busy, `shade_par` from outside the pool shades every range itself and
/// returns the single-threaded bits (a form that waits for its helper jobs would block
/// until a pool thread is free). The held threads are released afterwards either way.
#[test]
fn does_not_wait_for_helpers_that_have_not_started() {
    use std::sync::mpsc;
    use std::time::Duration;
    let (started_tx, started) = mpsc::channel();
    let release: Vec<mpsc::Sender<()>> = (0..rayon::current_num_threads())
        .map(|_| {
            let (release_tx, released) = mpsc::channel::<()>();
            let started_tx = started_tx.clone();
            rayon::spawn(move || {
                started_tx.send(()).unwrap();
                // Until the test sends or drops its end.
                let _ = released.recv();
            });
            release_tx
        })
        .collect();
    for _ in &release {
        started
            .recv_timeout(Duration::from_secs(60))
            .expect("every pool thread takes a holding job");
    }
    let shader = shaders().swap_remove(0);
    let vertices = VertexGenerator::BENCH.vertices(3 * TASK + 5);
    let mut expected = vec![Vec4::ZERO; vertices.len()];
    shader.shade(&vertices[..], &mut expected[..]).unwrap();
    let (done_tx, done) = mpsc::channel();
    let caller = std::thread::spawn(move || {
        let mut got = vec![Vec4::ZERO; vertices.len()];
        // Ranges of one batch: one helper job per other pool thread, none of which runs.
        let result = shader.shade_par_with(&vertices[..], &mut got[..], 8);
        done_tx.send((result, got)).unwrap();
    });
    let finished = done.recv_timeout(Duration::from_secs(60));
    drop(release);
    caller.join().unwrap();
    let (result, got) = finished.expect("shade_par returned while every pool thread was busy");
    result.unwrap();
    assert_eq!(bits(&got), bits(&expected));
}

/// Eight directional lights are estimated at 2.8 + 8 · 0.4 = 6 ns a point, so a task of
/// `MIN_TASK_NANOS` (20 µs) is ceil(20000 / 6) = 3334 points: below two such tasks
/// (6668 points) the call stays on the calling thread, from there on it is cut into tasks
/// of 3334 points (`DEFAULT_MAX_POINTS_PER_TASK`, 2048, bounds only the tasks of points
/// estimated above 20000 / 2048 = 9.8 ns).
#[test]
fn an_input_of_less_than_two_tasks_stays_on_the_calling_thread() {
    let lights = (0..8).map(|i| Light::directional(Vec3::new(1.0, i as f32, 1.0), Vec4::ONE));
    let shader = Shader::new(&LightingState::with_lights(lights)).unwrap();
    assert_eq!(shader.task_points(4096), 4096);
    assert_eq!(shader.task_points(6667), 6667);
    assert_eq!(shader.task_points(6668), 3334);
    assert_eq!(shader.task_points(65536), 3334);
    assert_eq!(shader.task_points(1 << 20), 3334);
}
