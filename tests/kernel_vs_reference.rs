//! The SIMD kernel against the scalar reference path, under the tolerance rules of
//! `gl_lighting::verify`: every term of every lane of `Shader::terms_batch`, and every
//! output (front and back primary, secondary and color sum) of `Shader::shade_batch`.
//!
//! States and points come from `gl_lighting::strategies` (all features, 0..=8 lights, the
//! special points: at a light, grazing, facing away, light opposite the viewer, at the
//! eye). The default case count keeps this file quick in a debug build; set
//! `PROPTEST_CASES` for a longer run. Failing cases are saved to
//! `proptest-regressions/kernel_vs_reference.txt` and replayed first on every run.
//!
//! # The steepest points of the powers
//!
//! At exponent or shininess 128 with the base at 1, the power rule's allowance is smallest
//! relative to what rounding can do: the rule gives the base x of x^s a float32 budget of
//! 2.4e-7 (`UNIT_VECTOR_ERROR`), i.e. 4.07e-5 relative on x^128 with the plain 1e-5. A
//! kernel whose unit vectors come from one Newton step on the reciprocal square root
//! estimate, which converges from below, gets t = -VP.ŝ and (with GL_NORMALIZE) n.ĥ at
//! 1 - 2^-22 there while the reference's correctly rounded vectors give 1 + 2^-23: 3.6e-7
//! apart, 4.58e-5 on the power, outside the rule. The kernel's second Newton step (in
//! correction form) removes that bias; the two tests at the end of this file are the
//! minimal cases, kept so that a kernel that loses the accuracy fails here first.

#![cfg(feature = "proptest")]

mod common;

use common::batch;
use gl_lighting::strategies::{self, Config, PointKind};
use gl_lighting::verify::{self, Point};
use proptest::prelude::*;
use proptest::test_runner::{Config as ProptestConfig, FileFailurePersistence};

/// Cases per property by default (each case is one state and one batch of 8 points).
///
/// 1024 cases of the four properties take about 1 s with the crate's `[profile.test]`
/// (opt-level 2) and about 8 s unoptimized on 2 cores (3.7 ms per case and property,
/// measured).
const DEFAULT_CASES: u32 = 1024;

fn proptest_config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(DEFAULT_CASES);
    ProptestConfig {
        cases,
        // proptest's default location is derived from the source path and, for an
        // integration test, ends up next to it; keep the file in proptest-regressions/.
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/proptest-regressions/kernel_vs_reference.txt"
        )))),
        ..ProptestConfig::default()
    }
}

/// Where the spot factor t^128 amplifies rounding most: positional spotlights (a
/// directional light's spot factor is the same for every point) with exponent 128, and
/// points on their axes (t = 1).
fn spot_axes() -> Config {
    Config {
        min_lights: 1,
        max_lights: 2,
        directional: false,
        spot_exponent: (128.0, 128.0),
        point_kinds: vec![(1, PointKind::SpotAxis)],
        ..Config::default()
    }
}

/// Where the specular power (n.ĥ)^128 amplifies rounding most: shininess 128 and normals
/// along ĥ, the peak of the highlight.
fn highlight_peaks() -> Config {
    Config {
        min_lights: 1,
        max_lights: 2,
        spot_exponent: (0.0, 0.0),
        shininess: (128.0, 128.0),
        point_kinds: vec![(1, PointKind::Highlight)],
        ..Config::default()
    }
}

fn check_terms_of_batch(
    state: &gl_lighting::LightingState,
    points: &[Point],
) -> Result<(), String> {
    for shader in common::shaders(state) {
        let kernel = shader.terms_batch(&batch(points));
        for (lane, (point, terms)) in points.iter().zip(&kernel).enumerate() {
            verify::compare_terms(state, point, terms).map_err(|e| {
                let backend = shader.backend().name();
                format!("backend {backend}, lane {lane}, {point:?}: {e}")
            })?;
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(proptest_config())]

    /// Every term of every lane, as the kernel computes it, against the reference.
    #[test]
    fn every_term_matches_the_reference(
        (state, points) in strategies::state_and_points(&Config::default(), 8)
    ) {
        check_terms_of_batch(&state, &points).map_err(TestCaseError::fail)?;
    }

    /// The spot factor on the axis of an exponent-128 spotlight.
    #[test]
    fn terms_on_spot_axes_match_the_reference(
        (state, points) in strategies::state_and_points(&spot_axes(), 8)
    ) {
        check_terms_of_batch(&state, &points).map_err(TestCaseError::fail)?;
    }

    /// The specular term at the peak of a shininess-128 highlight.
    #[test]
    fn terms_at_highlight_peaks_match_the_reference(
        (state, points) in strategies::state_and_points(&highlight_peaks(), 8)
    ) {
        check_terms_of_batch(&state, &points).map_err(TestCaseError::fail)?;
    }

    /// Every output of the fast path, against the reference's colors.
    #[test]
    fn every_output_matches_the_reference(
        (state, points) in strategies::state_and_points(&Config::default(), 8)
    ) {
        for shader in common::shaders(&state) {
            let colors = shader.shade_batch(&batch(&points));
            let report = verify::compare_batch(&state, &points, &colors);
            prop_assert!(report.passed(), "backend {}: {}", shader.backend().name(), report);
            prop_assert_eq!(report.values, 8 * 6 * 4);
        }
    }
}

/// A positional spotlight with exponent 128 and a point on its axis, so t = 1 exactly: a
/// float32 normalize-then-dot (the reference's form before it rounded t once) computes
/// t = 1.0000001 (spot 1.0000153 = (1 + 2^-23)^128); a kernel with one Newton step
/// computed t = 0.99999976 (spot 0.9999695 = (1 - 2^-22)^128). That difference, 4.58e-5
/// relative, would be above the rule's 1e-5 + (1 + 2.4e-7)^128 - 1 = 4.07e-5.
#[test]
fn spot_factor_on_the_axis_of_an_exponent_128_spotlight() {
    use gl_lighting::{Light, LightingState};
    use glam::{Vec3, Vec4};
    let light = Light::spot(
        Vec3::new(-7.061_396_6, 3.260_916_5, -1.204_769_6),
        Vec3::new(0.601_433_46, -0.775_599, -0.191_634_88),
        128.0,
        30.0,
        Vec4::ONE,
    );
    let state = LightingState::with_lights([light]);
    let point = Point::new(
        Vec3::new(-4.440_605_6, -0.118_813_99, -2.039_832_8),
        Vec3::Z,
    );
    check_terms_of_batch(&state, &[point; 8]).unwrap();
}

/// A point on the axis of an exponent-128 spotlight whose VP lies near the x axis, so one
/// product dominates u and |P - V|²: the exact t is 1 + 4e-9. The kernel's t =
/// u · (1/|P - V|) from fused dot products is 1 - 2⁻²² on the avx512 backend; a float32
/// normalize-then-dot gives 1 + 2⁻²³, so when the reference took t that way the spot factors
/// were 0.9999695 against 1.0000153, 4.58e-5 apart, above the rule's 4.05e-5. The
/// reference now rounds t once from f64 (t = 1, 3.05e-5 from the kernel's factor).
#[test]
fn spot_factor_on_an_axis_near_a_coordinate_axis() {
    use gl_lighting::{Light, LightingState};
    use glam::{Vec3, Vec4};
    let mut light = Light::spot(
        Vec3::ZERO,
        Vec3::new(9.954_138, -0.188_048_84, -2.146_894_5),
        128.0,
        30.0,
        Vec4::ONE,
    );
    light.position = Vec4::new(-31.930_069, -9.137_923, 2.669_197_6, 3.848_273_5);
    let state = LightingState::with_lights([light]);
    let point = Point::new(Vec3::new(-6.137_68, -2.415_348_8, 0.227_837_18), Vec3::Z);
    check_terms_of_batch(&state, &[point; 8]).unwrap();
}

/// GL_NORMALIZE, shininess 128, one white light, and the normal along ĥ (at length 0.5):
/// n.ĥ = 1 exactly, and a float32 normalize-then-dot (the reference's earlier form)
/// computes 1.0000001 (specular 1.0000153); a kernel with one Newton step, which
/// normalizes n as well as VP and h, computed 0.99999976 (0.9999695): 4.58e-5 relative
/// against the rule's 4.07e-5. With that earlier reference, 400 000 batches at highlight
/// peaks (`PROPTEST_CASES=400000`) found one more case outside the rule, on the portable
/// backend; with n.ĥ rounded once from f64 none did, nor at spot axes.
#[test]
fn specular_at_a_normalized_highlight_peak_with_shininess_128() {
    use gl_lighting::{Light, LightingState};
    use glam::{Vec3, Vec4};
    let mut state = LightingState::with_lights([Light::point(
        Vec3::new(-7.462_758, 5.409_089, 8.722_227),
        Vec4::ONE,
    )]);
    state.material.specular = Vec4::ONE;
    state.material.shininess = 128.0;
    state.normalize = true;
    let point = Point::new(
        Vec3::new(-3.792_704_3, 9.157_008, -5.988_117),
        Vec3::new(-0.059_620_846, -0.060_885_787, 0.492_684_78),
    );
    check_terms_of_batch(&state, &[point; 8]).unwrap();
}
