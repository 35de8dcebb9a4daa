//! Non-finite input and extreme magnitudes, on both paths.
//!
//! **Non-finite lanes** (the decided behaviour, in the reference module's docs). A lane
//! whose position or normal (or, with `GL_COLOR_MATERIAL`, color) holds NaN or an infinity
//! is NaN in every channel of every output, clamped or not, on both paths; and it leaves
//! the other seven lanes of its batch bitwise as they are when it holds an ordinary point
//! instead. NaN is what IEEE arithmetic gives for such input and what a GPU outputs; it
//! costs the kernel one input mask per batch and one select per output channel, no work
//! per light.
//!
//! **Magnitudes.** |P - V|² overflows f32 at |P - V| ≈ 1.8e19: beyond it a positional light
//! no longer reaches the point (VP = 0, only its attenuated ambient remains), on both paths
//! alike; below that and up to `f32::MAX` every finite position gives finite colors that
//! agree under the `verify` rules. Normals without `GL_NORMALIZE` scale diffuse by |n| and
//! specular by |n|^shininess; the attenuation, n⊙VP, the power and the color products
//! saturate at `FACTOR_LIMIT` (2⁴⁰) and unclamped sums at ±`f32::MAX`, so finite input
//! always gives finite colors (the tests at the end).

// The shared checks (tests/fuzz_checks) include the scene loader's checks.
#![cfg(feature = "serde")]

#[path = "fuzz_checks/mod.rs"]
#[allow(dead_code)]
mod checks;

use checks::common::{Columns, SOA_NAMES, close_rel, same_color, shade_all_outputs};
use checks::{ORDINARY, reference_colors};
use gl_lighting::verify::{self, Point, lane_colors};
use gl_lighting::{
    ColorControl, ColorMaterial, ColorOutput, Light, LightingState, Outputs, PointBatch, Shader,
    Vec3x8,
    reference::{self, FACTOR_LIMIT},
    rgba8,
};
use glam::{Vec3, Vec4};

/// States that take every branch of the kernel: directional and positional lights, spot
/// cones on both, attenuation, local viewer, two-sided lighting, separate specular, color
/// material, `GL_NORMALIZE`, and clamping on and off.
fn states() -> Vec<(&'static str, LightingState)> {
    let spot = Light {
        position: Vec4::new(1.0, 2.0, 3.0, 1.0),
        spot_direction: Vec3::new(-1.0, -2.0, -4.0),
        spot_cutoff: 40.0,
        spot_exponent: 3.5,
        linear_attenuation: 0.1,
        quadratic_attenuation: 0.01,
        ..Light::light0()
    };
    let directional_spot = Light {
        position: Vec4::new(0.0, 1.0, 1.0, 0.0),
        spot_direction: Vec3::new(0.0, -1.0, -1.0),
        spot_cutoff: 30.0,
        ..Light::light0()
    };
    let positional = Light {
        position: Vec4::new(-2.0, 0.0, 1.0, 0.5),
        quadratic_attenuation: 0.5,
        ..Light::light0()
    };
    let mut everything =
        LightingState::with_lights([Light::light0(), spot, directional_spot, positional]);
    everything.light_model.local_viewer = true;
    everything.light_model.two_side = true;
    everything.light_model.color_control = ColorControl::SeparateSpecularColor;
    everything.material.specular = Vec4::new(0.5, 0.6, 0.7, 1.0);
    everything.material.shininess = 12.5;
    everything.color_material = Some(ColorMaterial::default());
    everything.normalize = true;
    let mut unclamped = everything.clone();
    unclamped.clamp_vertex_color = false;
    unclamped.normalize = false;
    unclamped.color_material = None;
    unclamped.material.shininess = 7.0;
    vec![
        ("light 0", LightingState::with_lights([Light::light0()])),
        ("spotlight", LightingState::with_lights([spot])),
        ("every feature, clamped", everything),
        ("every feature, unclamped", unclamped),
    ]
}

/// Eight different ordinary points in front of the eye, facing it.
fn ordinary_points() -> [Point; 8] {
    core::array::from_fn(|i| {
        let t = i as f32;
        Point {
            position: Vec3::new(0.5 - 0.2 * t, 0.1 * t - 0.3, -3.0 - 0.25 * t),
            normal: Vec3::new(0.1 * t - 0.35, 0.6, 0.8).normalize(),
            color: Vec4::new(0.9, 0.5, 0.1 * t, 1.0),
        }
    })
}

/// Every way to make one input number non-finite: the field and component it sits in
/// (position x/y/z, normal x/y/z, color r/g/b/a) and the value.
fn corruptions() -> impl Iterator<Item = (usize, f32)> {
    (0..10).flat_map(|c| [f32::NAN, f32::INFINITY, f32::NEG_INFINITY].map(|v| (c, v)))
}

fn corrupt(mut p: Point, component: usize, value: f32) -> Point {
    match component {
        0..=2 => p.position[component] = value,
        3..=5 => p.normal[component - 3] = value,
        _ => p.color[component - 6] = value,
    }
    p
}

/// NaN, infinite or finite, per channel of every output.
fn class(colors: &[Vec4; 6]) -> [[char; 4]; 6] {
    colors.map(|c| {
        c.to_array().map(|x| match x {
            x if x.is_nan() => 'N',
            x if x.is_infinite() => 'I',
            _ => 'f',
        })
    })
}

fn name(component: usize) -> &'static str {
    SOA_NAMES[component]
}

/// How many backends this CPU runs (each test below runs every one).
fn backends() -> usize {
    gl_lighting::Backend::ALL
        .into_iter()
        .filter(|b| b.is_supported())
        .count()
}

#[test]
fn a_non_finite_lane_gets_the_same_class_of_colors_on_both_paths() {
    let mut checked = 0;
    for (state_name, state) in states() {
        for shader in checks::common::shaders(&state) {
            for (component, value) in corruptions() {
                for lane in 0..8 {
                    let mut points = ordinary_points();
                    points[lane] = corrupt(points[lane], component, value);
                    let p = points[lane];
                    let kernel = lane_colors(&shader.shade_batch(&PointBatch::from(points)), lane);
                    let reference = reference_colors(&reference::shade_colored(
                        &state, p.position, p.normal, p.color,
                    ));
                    assert_eq!(
                        class(&kernel),
                        class(&reference),
                        "{state_name}, {} = {value}, lane {lane}: kernel {kernel:?}, reference {reference:?}",
                        name(component)
                    );
                    checked += 1;
                }
            }
        }
    }
    // 4 states x 30 corruptions x 8 lanes, on every backend.
    assert_eq!(checked, 4 * 30 * 8 * backends());
}

#[test]
fn a_non_finite_lane_leaves_the_other_lanes_bitwise_unchanged() {
    for (state_name, state) in states() {
        for shader in checks::common::shaders(&state) {
            let clean_points = ordinary_points();
            let clean = shader.shade_batch(&PointBatch::from(clean_points));
            let clean_terms = shader.terms_batch(&PointBatch::from(clean_points));
            for (component, value) in corruptions() {
                for lane in 0..8 {
                    let mut points = clean_points;
                    points[lane] = corrupt(points[lane], component, value);
                    let colors = shader.shade_batch(&PointBatch::from(points));
                    let terms = shader.terms_batch(&PointBatch::from(points));
                    for other in (0..8).filter(|&i| i != lane) {
                        let (got, want) = (lane_colors(&colors, other), lane_colors(&clean, other));
                        assert!(
                            got.iter().zip(&want).all(|(a, b)| same_color(*a, *b)),
                            "{state_name}, {} = {value} in lane {lane} changed lane {other}: {got:?} != {want:?}",
                            name(component)
                        );
                        // Debug prints every f32 exactly; equal text is equal bits (up to NaN
                        // payloads).
                        assert_eq!(
                            format!("{:?}", terms[other]),
                            format!("{:?}", clean_terms[other]),
                            "{state_name}, {} = {value} in lane {lane} changed lane {other}'s terms",
                            name(component)
                        );
                    }
                }
            }
        }
    }
}

/// The same through the slice driver, whose long inputs go through several batches at a
/// time: one bad point among 40 changes no other point's colors.
#[test]
fn a_non_finite_point_leaves_the_other_points_of_a_slice_unchanged() {
    let (_, state) = states().swap_remove(2);
    let shader = Shader::new(&state).expect("a valid state");
    let base: Vec<Point> = (0..40).map(|i| ordinary_points()[i % 8]).collect();
    let shade = |points: &[Point]| {
        let columns = Columns::new(points);
        let (mut front, mut back) = (vec![Vec4::ZERO; 40], vec![Vec4::ZERO; 40]);
        let mut out = Outputs::new()
            .with(ColorOutput::Color, front.as_mut_slice())
            .with(ColorOutput::BackSecondary, back.as_mut_slice());
        shader
            .shade(&columns.source(), &mut out)
            .expect("equal lengths");
        drop(out);
        (front, back)
    };
    let clean = shade(&base);
    for bad in [0, 7, 8, 23, 31, 39] {
        for (component, value) in corruptions() {
            let mut points = base.clone();
            points[bad] = corrupt(points[bad], component, value);
            let got = shade(&points);
            for i in (0..40).filter(|&i| i != bad) {
                assert!(
                    same_color(got.0[i], clean.0[i]) && same_color(got.1[i], clean.1[i]),
                    "{} = {value} at point {bad} changed point {i}",
                    name(component)
                );
            }
        }
    }
}

/// The decision: a lane with a non-finite position or normal (or color, with color
/// material) is NaN in every channel of every output, on both paths, clamped or not, in
/// every lane of the batch.
#[test]
fn a_non_finite_lane_is_nan_in_every_output() {
    let mut checked = 0;
    for (state_name, state) in states() {
        for shader in checks::common::shaders(&state) {
            let clean = shader.shade_batch(&PointBatch::from(ordinary_points()));
            for (component, value) in corruptions() {
                for lane in 0..8 {
                    let mut points = ordinary_points();
                    points[lane] = corrupt(points[lane], component, value);
                    let p = points[lane];
                    let colors = shader.shade_batch(&PointBatch::from(points));
                    let kernel = lane_colors(&colors, lane);
                    if component >= 6 && state.color_material.is_none() {
                        // Without color material the point's color is not an input at all.
                        assert!(
                            kernel
                                .iter()
                                .zip(&lane_colors(&clean, lane))
                                .all(|(a, b)| same_color(*a, *b)),
                            "{state_name}: an unused color changed the lane"
                        );
                        continue;
                    }
                    let reference = reference_colors(&reference::shade_colored(
                        &state, p.position, p.normal, p.color,
                    ));
                    let two_side = state.light_model.two_side;
                    for (path, colors) in [("kernel", kernel), ("reference", reference)] {
                        // Without two-sided lighting the back outputs stay zero.
                        let outputs = if two_side { &colors[..] } else { &colors[..3] };
                        assert!(
                            outputs.iter().all(|c| c.is_nan_mask().all()),
                            "{state_name}, {} = {value}, lane {lane}: {path} {colors:?}",
                            name(component)
                        );
                    }
                    // In 8 bits a NaN channel is 0, on both paths.
                    assert_eq!(rgba8(kernel[0]), [0; 4]);
                    let mut bytes = [[9u8; 4]; 8];
                    shader
                        .shade(&Columns::new(&points).source(), bytes.as_mut_slice())
                        .expect("equal lengths");
                    assert_eq!(bytes[lane], [0; 4], "{state_name}: RGBA8 of a NaN lane");
                    checked += 1;
                }
            }
        }
    }
    // 18 position or normal corruptions x 8 lanes per state, plus the 12 color ones for the
    // states with color material.
    let with_colors = states()
        .iter()
        .filter(|(_, s)| s.color_material.is_some())
        .count();
    assert!(with_colors > 0);
    assert_eq!(checked, (4 * 18 + with_colors * 12) * 8 * backends());
}

// ---------------------------------------------------------------------------------------
// Magnitudes
// ---------------------------------------------------------------------------------------

fn front_color(shader: &Shader, v: Vec3, n: Vec3) -> (Vec4, Vec4) {
    let kernel = shader
        .shade_batch(&PointBatch::new(Vec3x8::splat(v), Vec3x8::splat(n)))
        .front
        .color
        .lane(0);
    let reference = reference::shade(shader.state(), v, n).front.color;
    (kernel, reference)
}

/// |P - V|² overflows f32 (`f32::MAX` ≈ 3.4e38) once |P - V| > 1.84e19. A white light at
/// the origin, no attenuation, the default material, a point at (0, 0, -d) facing it:
/// n·VP = 1, so color = scene ambient × material ambient + diffuse = 0.2·0.2 + 0.8·1 = 0.84.
/// At d = 1.9e19, d² = 3.6e38 overflows, VP normalizes to zero, and only 0.04 remains.
#[test]
fn a_positional_light_stops_reaching_points_where_the_squared_distance_overflows() {
    let shader = Shader::new(&LightingState::with_lights([Light::point(
        Vec3::ZERO,
        Vec4::ONE,
    )]))
    .expect("a valid state");
    for (d, expected) in [
        (1.0, 0.84),
        (1e18, 0.84),
        (1.8e19, 0.84),
        (1.9e19, 0.04),
        (3e38, 0.04),
    ] {
        let (kernel, reference) = front_color(&shader, Vec3::new(0.0, 0.0, -d), Vec3::Z);
        for c in [kernel, reference] {
            assert!(
                (c.truncate() - Vec3::splat(expected)).abs().max_element() < 1e-6 && c.w == 1.0,
                "d = {d:e}: kernel {kernel}, reference {reference}, expected {expected}"
            );
        }
    }
}

/// Every state above, points from |V| = 1 to `f32::MAX` along several directions with unit
/// normals: all inside the overflow domain, so both paths give finite colors (in [0, 1]
/// with clamping), and they agree under the `verify` rules at every magnitude. Positions
/// cancel catastrophically against the light positions here (|V| = 1e30 against |P| ~ 3),
/// but both paths subtract the same f32 numbers, so P - V is identical in both.
#[test]
fn finite_positions_of_any_magnitude_give_finite_agreeing_colors() {
    let directions = [
        Vec3::new(0.0, 0.0, -1.0),
        Vec3::new(0.6, -0.48, -0.64),
        Vec3::new(-1.0, 0.0, 0.0),
        Vec3::new(0.0, 0.6, 0.8),
    ];
    let magnitudes: Vec<f32> = (0..=38)
        .map(|k| 10f32.powi(k))
        .chain([1.8e19, 1.85e19, 1.9e19, f32::MAX])
        .collect();
    for (state_name, state) in states() {
        let shader = Shader::new(&state).expect("a valid state");
        let mut points = Vec::new();
        for d in &directions {
            for &m in &magnitudes {
                let normal = Vec3::new(0.2, 0.3, 0.9).normalize();
                points.push(Point::new(*d * m, normal));
                points.push(Point::new(*d * m, -normal));
            }
        }
        for p in &points {
            assert!(
                checks::must_be_finite(&state, p) && checks::comparable(&state, p),
                "{state_name}: {p:?} is outside the checked domain (bound {:e})",
                checks::magnitude_bound(&state, p)
            );
        }
        // Shade through the driver and check finiteness, range and agreement.
        let columns = Columns::new(&points);
        let source = columns.source();
        let streams = shade_all_outputs(&shader, &source, points.len(), Vec4::ZERO);
        for (k, s) in streams.iter().enumerate() {
            for (i, c) in s.iter().enumerate() {
                assert!(
                    c.is_finite(),
                    "{state_name}: {:?} of {:?} is {c}",
                    ColorOutput::ALL[k],
                    points[i]
                );
                if state.clamp_vertex_color {
                    assert!(c.cmpge(Vec4::ZERO).all() && c.cmple(Vec4::ONE).all());
                }
            }
        }
        let outputs: Vec<(ColorOutput, &[Vec4])> = ColorOutput::ALL
            .iter()
            .zip(&streams)
            .map(|(o, s)| (*o, s.as_slice()))
            .collect();
        let report = verify::compare_colors(&state, &source, &outputs);
        assert!(report.passed(), "{state_name}: {report}");
        assert_eq!(report.values, points.len() * 6 * 4);
    }
}

/// Unit-length normals are not the limit: without `GL_NORMALIZE`, the grid of normal
/// lengths 1e-30 .. 1e30 gives finite colors on both paths wherever the overflow domain
/// says it must, and the domain holds a known fraction of the grid: for the light-0 state
/// (shininess 0, so specular is off and diffuse ∝ |n|) every length up to 1e30.
#[test]
fn finite_normals_inside_the_overflow_domain_give_finite_colors() {
    for (state_name, state) in states() {
        if state.normalize {
            continue;
        }
        let shader = Shader::new(&state).expect("a valid state");
        let mut inside = 0;
        for k in -30..=30 {
            let len = 10f32.powi(k);
            for d in [
                Vec3::Z,
                Vec3::new(0.6, 0.0, 0.8),
                Vec3::new(0.0, -0.6, -0.8),
            ] {
                let p = Point::new(Vec3::new(0.3, -0.2, -4.0), d * len);
                if !checks::must_be_finite(&state, &p) {
                    continue;
                }
                inside += 1;
                let (kernel, reference) = front_color(&shader, p.position, p.normal);
                assert!(
                    kernel.is_finite() && reference.is_finite(),
                    "{state_name}, |n| = {len:e}: kernel {kernel}, reference {reference}"
                );
            }
        }
        if state_name == "light 0" {
            assert_eq!(inside, 61 * 3, "{state_name}");
        }
    }
}

/// Relative agreement for the hand-computed values below: both paths are exact or within a
/// few ulps here.
const HAND_COMPUTED: f32 = 1e-6;

/// A coefficient that would overflow: one light at (0, 0, 1) with k0 = 0.5 (att = 2), a
/// point at the origin with normal (0, 0, 3e38), unclamped. n·VP = 3e38 saturates at
/// 2⁴⁰, so the diffuse coefficient is 2·2⁴⁰ = 2⁴¹ and red = green =
/// 0.2·0.2 + 2⁴¹·0.8 = 1.759e12; blue, whose diffuse product is 0, stays 0.04. (Before the
/// saturation rules, 2·3e38 overflowed and ∞·0 made blue NaN.)
#[test]
fn finite_input_gives_finite_output_even_when_a_coefficient_overflows() {
    let light = Light {
        position: Vec4::new(0.0, 0.0, 1.0, 1.0),
        constant_attenuation: 0.5,
        ..Light::light0()
    };
    let mut state = LightingState::with_lights([light]);
    state.clamp_vertex_color = false;
    state.material.diffuse = Vec4::new(0.8, 0.8, 0.0, 1.0);
    let shader = Shader::new(&state).expect("a valid state");
    let (kernel, reference) = front_color(&shader, Vec3::ZERO, Vec3::new(0.0, 0.0, 3e38));
    let lit = 0.04 + 2f32.powi(41) * 0.8;
    let want = Vec4::new(lit, lit, 0.04, 1.0);
    assert!(
        close_rel(kernel, want, HAND_COMPUTED) && close_rel(reference, want, HAND_COMPUTED),
        "kernel {kernel}, reference {reference}, want {want}"
    );
}

/// Terms of opposite signs that would overflow: two white lights from +z, one with specular
/// (2, 2, 2), one with (-2, -2, -2), material specular 1, shininess 128, no ambient or
/// diffuse, normal (0, 0, 2), unclamped. Each power 2^128 saturates at 2⁴⁰, the terms are
/// ±2⁴¹, and they cancel exactly: black. (Before, each was ±∞ and their sum NaN.)
#[test]
fn finite_input_gives_finite_output_even_when_terms_overflow_with_opposite_signs() {
    let a = Light {
        specular: Vec4::new(2.0, 2.0, 2.0, 1.0),
        ..Light::light0()
    };
    let b = Light {
        specular: Vec4::new(-2.0, -2.0, -2.0, 1.0),
        ..Light::light0()
    };
    let mut state = LightingState::with_lights([a, b]);
    state.clamp_vertex_color = false;
    state.material.ambient = Vec4::new(0.0, 0.0, 0.0, 1.0);
    state.material.diffuse = Vec4::new(0.0, 0.0, 0.0, 1.0);
    state.material.specular = Vec4::ONE;
    state.material.shininess = 128.0;
    let shader = Shader::new(&state).expect("a valid state");
    let (kernel, reference) =
        front_color(&shader, Vec3::new(0.0, 0.0, -1.0), Vec3::new(0.0, 0.0, 2.0));
    let want = Vec4::new(0.0, 0.0, 0.0, 1.0);
    assert!(
        kernel == want && reference == want,
        "kernel {kernel}, reference {reference}"
    );
}

/// A sum that overflows saturates: emission `f32::MAX`, and one term of 2¹²⁰ (att 2⁴⁰ from
/// k0 = 1e-20, n⊙VP saturated at 2⁴⁰ by the normal (0, 0, 1e30), diffuse product
/// 2²⁰·2²⁰ = 2⁴⁰). `f32::MAX` + 2¹²⁰ rounds to infinity, and the unclamped color is
/// `f32::MAX` on both paths; the negated colors give -`f32::MAX`.
#[test]
fn an_overflowing_unclamped_sum_saturates_at_f32_max() {
    for sign in [1.0f32, -1.0] {
        let big = 2f32.powi(20);
        let light = Light {
            position: Vec4::new(0.0, 0.0, 1.0, 1.0),
            constant_attenuation: 1e-20,
            diffuse: Vec4::new(big, big, big, 1.0),
            ..Light::light0()
        };
        let mut state = LightingState::with_lights([light]);
        state.clamp_vertex_color = false;
        state.material.emission = Vec4::new(f32::MAX, f32::MAX, 0.0, 0.0) * sign;
        state.material.diffuse = (Vec3::splat(big) * sign).extend(1.0);
        state.material.ambient = Vec4::new(0.0, 0.0, 0.0, 1.0);
        let shader = Shader::new(&state).expect("a valid state");
        let (kernel, reference) = front_color(&shader, Vec3::ZERO, Vec3::new(0.0, 0.0, 1e30));
        // Blue has no emission: 2^120 exactly.
        let want =
            Vec4::new(f32::MAX, f32::MAX, 2f32.powi(120), 1.0) * Vec4::new(sign, sign, sign, 1.0);
        assert!(
            close_rel(kernel, want, HAND_COMPUTED) && close_rel(reference, want, HAND_COMPUTED),
            "sign {sign}: kernel {kernel}, reference {reference}, want {want}"
        );
    }
}

/// A point-to-light vector that overflows for finite input: light at (2e38, 0, 0), point at
/// (-2e38, 0, 0). Both paths take VP as the zero vector (n·VP = 0). The kernel used to scale
/// by a masked 1/|v| alone, so inf · 0 made its n·VP and |h| NaN.
#[test]
fn an_overflowing_point_to_light_vector_normalizes_to_zero() {
    let state = LightingState::with_lights([Light::point(Vec3::new(2e38, 0.0, 0.0), Vec4::ONE)]);
    let shader = Shader::new(&state).expect("a valid state");
    let v = Vec3::new(-2e38, 0.0, 0.0);
    let batch = PointBatch::from([Point::new(v, Vec3::X); 8]);
    let kernel = &shader.terms_batch(&batch)[0].front.lights[0];
    let reference = &reference::terms(&state, v, Vec3::X).front.lights[0];
    assert_eq!(reference.n_dot_vp_signed, 0.0);
    assert_eq!(kernel.n_dot_vp_signed, 0.0, "kernel {kernel:?}");
    assert_eq!(
        kernel.half_length, reference.half_length,
        "kernel {kernel:?}"
    );
}

/// `verify` used to compute |n| in f32, so its dot-product widening (|n| · 2.4e-7) became
/// infinite once |n|² overflowed f32 (|n| > 1.8e19) and every n·VP was accepted. A
/// directional light with VP nearly perpendicular to n = s·(1, 1, 1) (n·VP = 0.0071·s,
/// saturated at `FACTOR_LIMIT`), and diffuse colors k with k²·(n⊙VP) = 0.5: changing n·VP
/// by 3e-5 relative (the rules allow |n|·2.4e-7 / (n·VP) = 5.9e-5) must be accepted at
/// every scale, and tripling it must be rejected. (Below |n| ~ 1e-19, where |n|² underflows,
/// every term is below the absolute tolerance whatever the colors, because the products
/// saturate at 2⁴⁰: the rules cannot go wrong there.)
#[test]
fn the_verify_rules_hold_for_huge_normals() {
    for scale in [1e-10f32, 1.0, 1e20, 1e30] {
        let direction = Vec3::new(1.0, -0.99, 0.0);
        let vp = direction.normalize();
        let n_dot_vp = (scale * (vp.x + vp.y + vp.z)).min(FACTOR_LIMIT);
        let k = (0.5 / f64::from(n_dot_vp)).sqrt() as f32;
        let mut light = Light::directional(direction, Vec4::ONE);
        light.diffuse = Vec4::new(k, k, k, 1.0);
        light.specular = Vec4::ZERO;
        let mut state = LightingState::with_lights([light]);
        state.material.diffuse = Vec4::new(k, k, k, 1.0);
        state.light_model.ambient = Vec4::ZERO;
        let p = Point::new(Vec3::new(0.0, 0.0, -1.0), Vec3::ONE * scale);
        let reference = reference::terms(&state, p.position, p.normal);
        let l = &reference.front.lights[0];
        assert!(
            (l.diffuse.x - 0.5).abs() < 1e-5,
            "s = {scale:e}: the diffuse term is {}",
            l.diffuse.x
        );
        // Another implementation whose n·VP is `factor` times the reference's.
        let scaled = |factor: f32| {
            let mut t = reference.clone();
            let l = &mut t.front.lights[0];
            let was = l.n_dot_vp;
            l.n_dot_vp_signed *= factor;
            l.n_dot_vp = l.n_dot_vp_signed.clamp(0.0, FACTOR_LIMIT);
            l.diffuse *= l.n_dot_vp / was;
            verify::compare_terms(&state, &p, &t)
        };
        assert!(
            scaled(1.0 + 3e-5).is_ok(),
            "s = {scale:e}: {:?}",
            scaled(1.0 + 3e-5)
        );
        assert!(scaled(3.0).is_err(), "s = {scale:e}: tripled n·VP accepted");
    }
}

#[test]
fn the_ordinary_replacement_point_is_ordinary() {
    // checks::ORDINARY stands in for non-finite lanes in the fuzz targets' isolation check;
    // it must itself be finite and inside the domain for every state.
    for (state_name, state) in states() {
        assert!(checks::must_be_finite(&state, &ORDINARY), "{state_name}");
    }
}
