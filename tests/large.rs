//! Very large inputs: 2²⁷ points (134 million) through `shade_par` into `Vec4` colors (a
//! 2 GiB output, so byte offsets pass 2³¹) and through the RGBA8 driver, single-threaded and
//! in parallel. The points come from a source that computes each one from its index, so
//! the input takes no memory and any index error shows as a wrong point.
#![cfg(feature = "rayon")]

use gl_lighting::{Light, LightingState, PointBatch, PointSource, ShadeError, Shader};
use glam::{Vec3, Vec4};
use std::time::Instant;

const N: usize = 1 << 27;

/// Point `i` of a deterministic scatter: a position in front of the eye and a unit-ish
/// normal, both from a hash of `i` (every index gives a different point).
fn point(i: usize) -> (Vec3, Vec3) {
    let mut h = (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xD1B5_4A32_D192_ED03;
    let mut next = || {
        h ^= h >> 29;
        h = h.wrapping_mul(0xBF58_476D_1CE4_E5B9);
        h ^= h >> 32;
        (h >> 40) as f32 / (1u64 << 24) as f32
    };
    let position = Vec3::new(8.0 * next() - 4.0, 8.0 * next() - 4.0, -2.0 - 8.0 * next());
    let normal = Vec3::new(2.0 * next() - 1.0, 2.0 * next() - 1.0, next() + 0.1);
    (position, normal)
}

/// Points `first .. first + len` computed on demand.
struct Generated {
    first: usize,
    len: usize,
}

const ALL: Generated = Generated { first: 0, len: N };

impl PointSource for Generated {
    fn len(&self) -> Result<usize, ShadeError> {
        Ok(self.len)
    }

    fn load(&self, start: usize, count: usize) -> PointBatch {
        let mut position = [Vec3::ZERO; 8];
        let mut normal = [Vec3::Z; 8];
        for k in 0..count {
            (position[k], normal[k]) = point(self.first + start + k);
        }
        PointBatch::from_points(position, normal, [Vec4::ONE; 8])
    }
}

fn shader() -> Shader {
    let mut state = LightingState::with_lights([
        Light::directional(Vec3::new(0.3, 0.5, 1.0), Vec4::ONE),
        Light::spot(
            Vec3::new(2.0, 2.0, 0.0),
            Vec3::new(-2.0, -2.0, -6.0),
            4.0,
            40.0,
            Vec4::new(0.9, 0.2, 0.2, 1.0),
        )
        .with_attenuation(1.0, 0.05, 0.01),
    ]);
    state.material.specular = Vec4::ONE;
    state.material.shininess = 32.0;
    Shader::new(&state).expect("a valid state")
}

/// Indices to check against `shade_batch`: both ends, around every power of two (where an
/// index computed in a narrower type would wrap) and a stride through the middle.
fn samples() -> Vec<usize> {
    let mut s: Vec<usize> = (0..40).chain(N - 40..N).collect();
    for bit in 3..27 {
        let p = 1usize << bit;
        s.extend(p.saturating_sub(9)..p + 9);
    }
    s.extend((0..N).step_by(1_000_003));
    s
}

/// Point `i` shaded alone, into a one-element output.
fn alone<T: Copy>(shader: &Shader, i: usize, init: T) -> T
where
    [T]: gl_lighting::Output,
{
    let mut out = [init];
    shader
        .shade(&Generated { first: i, len: 1 }, &mut out[..])
        .expect("equal lengths");
    out[0]
}

#[test]
fn two_to_the_27_points_in_parallel_and_as_rgba8() {
    let shader = shader();
    let started = Instant::now();
    let mut colors = vec![Vec4::splat(-1.0); N];
    shader
        .shade_par(&ALL, &mut colors[..])
        .expect("equal lengths");
    let par = started.elapsed();
    for i in samples() {
        let want = alone(&shader, i, Vec4::ZERO);
        assert_eq!(
            colors[i].to_array().map(f32::to_bits),
            want.to_array().map(f32::to_bits),
            "shade_par, point {i}"
        );
    }
    drop(colors);

    let started = Instant::now();
    let mut rgba8 = vec![[0u8; 4]; N];
    shader.shade(&ALL, &mut rgba8[..]).expect("equal lengths");
    let single = started.elapsed();
    let mut rgba8_par = vec![[0u8; 4]; N];
    shader
        .shade_par(&ALL, &mut rgba8_par[..])
        .expect("equal lengths");
    assert!(rgba8 == rgba8_par, "RGBA8: shade_par differs from shade");
    for i in samples() {
        let want = alone(&shader, i, [0u8; 4]);
        assert_eq!(rgba8[i], want, "RGBA8, point {i}");
    }
    // For the record (speed is measured in benchmarks, not asserted): the cost per point
    // at 2^27 against 2^20, which a quadratic step would set far apart.
    let small = Generated {
        first: 0,
        len: 1 << 20,
    };
    let started = Instant::now();
    shader
        .shade(&small, &mut rgba8[..1 << 20])
        .expect("equal lengths");
    let per_point = |t: std::time::Duration, n: usize| t.as_secs_f64() * 1e9 / n as f64;
    println!(
        "2^27 points: shade_par -> Vec4 {:.2} s; shade -> RGBA8 {:.2} s, {:.2} ns per point \
         ({:.2} at 2^20)",
        par.as_secs_f64(),
        single.as_secs_f64(),
        per_point(single, N),
        per_point(started.elapsed(), 1 << 20),
    );
}
