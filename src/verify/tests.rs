//! The rules on hand-computed cases: each accepts what it must and rejects a seeded error.

use super::ranges::*;
use super::*;
use crate::data::{ColorOutput, LANES, PointBatch};
use crate::drivers::AosPoints;
use crate::reference::{self, Terms};
use crate::state::{Face, Light, LightingState};
use glam::{Vec3, Vec4};

/// One white directional light from +z, infinite viewer, white specular with
/// shininess 10, and the point at (0, 0, -5) with n = +z. Then VP = (0, 0, 1),
/// h = VP + (0, 0, 1) = (0, 0, 2), ĥ = (0, 0, 1), n.VP = n.ĥ = 1 exactly, and the
/// terms are: att 1, spot 1, f 1, ambient 0 (light 0's ambient is black), diffuse
/// 1 · 0.8 = 0.8, specular 1^10 · 1 = 1; base = 0.2 · 0.2 = 0.04.
fn lit() -> (LightingState, Point) {
    let mut state = LightingState::with_lights([Light::directional(Vec3::Z, Vec4::ONE)]);
    state.material.specular = Vec4::ONE;
    state.material.shininess = 10.0;
    (state, Point::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z))
}

fn terms(state: &LightingState, p: &Point) -> Terms {
    reference::terms_colored(state, p.position, p.normal, p.color)
}

fn mismatch(r: Result<TermsSummary, VerifyError>) -> TermCheck {
    match r {
        Err(VerifyError::Term(m)) => m.check,
        other => panic!("expected a term mismatch, got {other:?}"),
    }
}

#[test]
fn the_plain_rule() {
    // 1e-5 relative above 0.1, 1e-6 absolute below.
    assert_eq!(tolerance(1.0, 1.0), 1e-5);
    assert_eq!(tolerance(0.01, -0.02), 1e-6);
    assert!(within_tolerance(1.0, 1.000_009));
    assert!(!within_tolerance(1.0, 1.000_012));
    assert!(within_tolerance(0.0, 9e-7));
    assert!(!within_tolerance(0.0, 1.1e-6));
    assert!(within_tolerance(f32::INFINITY, f32::INFINITY));
    assert!(!within_tolerance(f32::INFINITY, f32::MAX));
    assert!(!within_tolerance(f32::NAN, f32::NAN));
}

#[test]
fn accepts_the_reference_itself() {
    let (state, p) = lit();
    let r = terms(&state, &p);
    let l = r.front.lights[0];
    assert_eq!(
        (l.n_dot_vp, l.n_dot_h, l.diffuse.x, l.specular.x),
        (1.0, 1.0, 0.8, 1.0)
    );
    // base (3) + alpha + 5 scalars + 3 colors x 3 channels + 3 diagnostics.
    assert_eq!(
        compare_terms(&state, &p, &r),
        Ok(TermsSummary {
            compared: 21,
            at_step: 0
        })
    );
}

#[test]
fn rejects_a_seeded_wrong_term() {
    let (state, p) = lit();
    let mut other = terms(&state, &p);
    // 0.8 (1 + 5e-6) is within 1e-5 relative; 0.8 (1 + 2e-5) is not, and nothing here
    // is ill-conditioned: n.VP = 1 can only widen the diffuse range by 0.8 · 2.4e-7.
    other.front.lights[0].diffuse.y = 0.8 * (1.0 + 5e-6);
    assert!(compare_terms(&state, &p, &other).is_ok());
    other.front.lights[0].diffuse.y = 0.8 * (1.0 + 2e-5);
    let c = mismatch(compare_terms(&state, &p, &other));
    assert_eq!(
        (c.face, c.light, c.quantity, c.channel),
        (Face::Front, Some(0), Quantity::Diffuse, Some(1))
    );
    assert_eq!((c.reference, c.other), (0.8, 0.8 * (1.0 + 2e-5)));
    // The bound: 1e-5 of 0.800016 plus the n.VP range, about 8.2e-6.
    assert!((8.0e-6..8.4e-6).contains(&c.bound), "{}", c.bound);
    let message = VerifyError::Term(TermMismatch { check: c }).to_string();
    assert!(
        message.starts_with("front face, light 0, diffuse.g: reference 8e-1"),
        "{message}"
    );

    // A wrong base, and the wrong number of lights.
    let mut other = terms(&state, &p);
    other.front.base.x += 1e-4;
    assert_eq!(
        mismatch(compare_terms(&state, &p, &other)).quantity,
        Quantity::Base
    );
    other.front.lights.clear();
    assert!(matches!(
        compare_terms(&state, &p, &other),
        Err(VerifyError::Shape(_))
    ));
}

#[test]
fn power_terms_widen_with_the_exponent() {
    // The same light as a spotlight aimed along -z: t = -VP.ŝ = 1 exactly, spot = 1.
    // With exponent 128 the range is (1 ± 2.4e-7)^128 = 1 ± 3.07e-5, so with the
    // 1e-5 tolerance a spot 3.5e-5 low is accepted and 4.5e-5 low is not; with
    // exponent 0 the spot is exactly 1 and 3.5e-5 is rejected. The terms scaled by the
    // spot must move with it (diffuse 0.8 spot, specular 1 spot).
    let (mut state, p) = lit();
    state.lights[0].spot_cutoff = 45.0;
    state.lights[0].spot_direction = Vec3::NEG_Z;
    let scaled = |state: &LightingState, k: f32| {
        let mut t = terms(state, &p);
        let l = &mut t.front.lights[0];
        l.spot *= k;
        l.diffuse *= k;
        l.specular *= k;
        t
    };
    for (exponent, k, ok) in [
        (128.0, 1.0 - 3.5e-5, true),
        (128.0, 1.0 - 4.5e-5, false),
        (0.0, 1.0 - 3.5e-5, false),
        (0.0, 1.0 - 0.5e-5, true),
    ] {
        state.lights[0].spot_exponent = exponent;
        assert_eq!(terms(&state, &p).front.lights[0].spot, 1.0);
        let r = compare_terms(&state, &p, &scaled(&state, k));
        assert_eq!(r.is_ok(), ok, "exponent {exponent}, factor {k}: {r:?}");
    }
    // The specular power: shininess 128 and n.ĥ = 1 with |h| = 2, where ĥ is uncertain
    // by exactly 2.4e-7 (sin(θ/2) = 0), so the specular may be off by
    // (1 + 2.4e-7)^128 - 1 = 3.07e-5 plus 1e-5 relative: 3.5e-5 passes, 4.5e-5 not.
    state.material.shininess = 128.0;
    let mut other = terms(&state, &p);
    other.front.lights[0].specular = Vec3::splat(1.0 - 3.5e-5);
    assert!(compare_terms(&state, &p, &other).is_ok());
    other.front.lights[0].specular = Vec3::splat(1.0 - 4.5e-5);
    assert_eq!(
        mismatch(compare_terms(&state, &p, &other)).quantity,
        Quantity::Specular
    );
}

/// A white directional light from +x and a normal tilted by `tilt` toward it from +z:
/// n = (tilt, 0, 1), so the reference's n.VP is exactly `tilt`; the specular base is
/// n.ĥ = (tilt + 1)/√2 with h = (1, 0, 1), so specular = 0.707 (shininess 1).
fn grazing(tilt: f32) -> (LightingState, Point) {
    let mut state = LightingState::with_lights([Light::directional(Vec3::X, Vec4::ONE)]);
    state.material.specular = Vec4::ONE;
    state.material.shininess = 1.0;
    (
        state,
        Point::new(Vec3::new(0.0, 0.0, -5.0), Vec3::new(tilt, 0.0, 1.0)),
    )
}

#[test]
fn the_gate_step_is_accepted_only_within_epsilon() {
    // The other implementation put the point on the dark side of the f_i gate: f = 0,
    // no specular. That is accepted at n.VP = 5e-7 (within 1e-6 of the step), not at
    // 2e-6, and never with an inconsistent specular.
    for (tilt, accepted) in [(5e-7, true), (-5e-7, true), (2e-6, false)] {
        let (state, p) = grazing(tilt);
        let r = terms(&state, &p);
        assert_eq!(r.front.lights[0].n_dot_vp_signed, tilt);
        let mut other = r.clone();
        let l = &mut other.front.lights[0];
        l.specular_gate = 1.0 - l.specular_gate;
        l.specular = if l.specular_gate > 0.0 {
            Vec3::splat((tilt.max(0.0) + 1.0) * core::f32::consts::FRAC_1_SQRT_2)
        } else {
            Vec3::ZERO
        };
        let result = compare_terms(&state, &p, &other);
        if accepted {
            // The gate and the three specular channels.
            assert_eq!(result.map(|s| s.at_step), Ok(4), "tilt {tilt}");
            let checks = check_terms(&state, &p, &other).unwrap();
            assert!(
                checks
                    .iter()
                    .any(|c| c.verdict == Verdict::AtStep(Step::SpecularGate))
            );
        } else {
            assert_eq!(
                mismatch(result).quantity,
                Quantity::SpecularGate,
                "tilt {tilt}"
            );
        }
        // Flipping the gate but keeping the specular is not the other side of anything.
        let mut inconsistent = r.clone();
        inconsistent.front.lights[0].specular_gate = 1.0 - r.front.lights[0].specular_gate;
        assert!(
            compare_terms(&state, &p, &inconsistent).is_err(),
            "tilt {tilt}"
        );
    }
}

#[test]
fn the_cone_step_is_accepted_only_within_epsilon() {
    // A directional spotlight from +z whose axis is 60° from -z: t = cos 60° = 0.5,
    // so with cutoff 60° the reference is within rounding of the cone's edge, and with
    // 60.1° it is 0.5 - cos 60.1° = 1.5e-3 inside. The other implementation claims the
    // opposite side: spot 0 and no diffuse (0.8) where the reference lights, or spot 1
    // and diffuse 0.8 where it does not.
    let (sin, cos) = 60f32.to_radians().sin_cos();
    for (cutoff, accepted) in [(60.0, true), (60.1, false)] {
        let mut state = LightingState::with_lights([Light::directional(Vec3::Z, Vec4::ONE)]);
        state.lights[0].spot_cutoff = cutoff;
        state.lights[0].spot_direction = Vec3::new(sin, 0.0, -cos);
        let p = Point::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z);
        let r = terms(&state, &p);
        let margin = r.front.lights[0].spot_cone_margin;
        assert!(
            if accepted {
                margin.abs() < 1e-7
            } else {
                margin > 1e-3
            },
            "{margin}"
        );
        let mut other = r.clone();
        let l = &mut other.front.lights[0];
        let inside = l.spot > 0.0;
        l.spot = if inside { 0.0 } else { 1.0 };
        l.diffuse = Vec3::splat(if inside { 0.0 } else { 0.8 });
        let result = compare_terms(&state, &p, &other);
        if accepted {
            assert_eq!(result.map(|s| s.at_step), Ok(4), "cutoff {cutoff}");
        } else {
            assert_eq!(mismatch(result).quantity, Quantity::Spot, "cutoff {cutoff}");
        }
    }
}

#[test]
fn the_zero_vector_step_is_accepted_only_at_the_threshold() {
    // A positional light at the origin and a point at x: |VP|² = x². At
    // x = sqrt(f32::MIN_POSITIVE) = 1.0842022e-19 the point is at the zero-vector
    // step; at 2x it is not (|VP|² = 4 MIN_POSITIVE), and VP is well defined.
    for (x, accepted) in [(1.084_202_2e-19f32, true), (2.2e-19, false)] {
        let state = LightingState::with_lights([Light::point(Vec3::ZERO, Vec4::ONE)]);
        let p = Point::new(Vec3::new(x, 0.0, 0.0), Vec3::NEG_X);
        let mut other = terms(&state, &p);
        other.front.lights[0].n_dot_vp = 0.25;
        other.front.lights[0].diffuse = Vec3::splat(0.2);
        let result = compare_terms(&state, &p, &other);
        if accepted {
            let checks = check_terms(&state, &p, &other).unwrap();
            let step = Verdict::AtStep(Step::ZeroVector(ZeroVector::ToLight));
            assert!(checks.iter().any(|c| c.verdict == step));
            assert!(result.is_ok());
        } else {
            assert_eq!(mismatch(result).quantity, Quantity::NDotVp);
        }
    }
}

#[test]
fn the_halfway_tolerance_grows_like_one_over_its_length() {
    // Local viewer, a light at (0, 0, -10) behind the point (0, 0, -5): VP = (0, 0, -1)
    // and VP_e = (0, 0, 1) cancel exactly, |h| = 0, and ĥ is undefined: any n.ĥ in
    // [0, |n|] is correct (the reference says 0).
    let mut state =
        LightingState::with_lights([Light::point(Vec3::new(0.0, 0.0, -10.0), Vec4::ONE)]);
    state.light_model.local_viewer = true;
    let p = Point::new(Vec3::new(0.0, 0.0, -5.0), Vec3::X);
    let mut other = terms(&state, &p);
    assert_eq!(other.front.lights[0].half_length, 0.0);
    other.front.lights[0].n_dot_h = 0.5;
    assert!(compare_terms(&state, &p, &other).is_ok());
    // Move the light off the axis: |h| grows to about 1e-3 (the angle between VP and
    // -VP_e is 0.005 / 5), and n.ĥ may differ by about 2.4e-7 (1 + 2 / 1e-3) = 4.8e-4
    // (sin(θ/2) = 1 to 1e-7) plus 1e-5 of itself; 0.9 times that passes, twice not.
    state.lights[0].position = Vec4::new(0.005, 0.0, -10.0, 1.0);
    let r = terms(&state, &p);
    let h = r.front.lights[0].half_length;
    assert!((0.9e-3..1.1e-3).contains(&h), "{h}");
    let allowed = halfway_error(h, 2.0) + tolerance(r.front.lights[0].n_dot_h, 1.0);
    assert!((4.3e-4..5.5e-4).contains(&allowed), "{allowed}");
    for (factor, ok) in [(0.9, true), (2.0, false)] {
        let mut other = r.clone();
        other.front.lights[0].n_dot_h += factor * allowed;
        assert_eq!(
            compare_terms(&state, &p, &other).is_ok(),
            ok,
            "factor {factor}"
        );
    }
}

#[test]
fn a_subnormal_dot_product_is_good_to_a_few_units_of_the_spacing() {
    // `lit()` with n = (0, 0, 38·2⁻¹⁴⁹): n.ĥ = n.VP = 38·2⁻¹⁴⁹ exactly (ĥ = VP = +z). With
    // shininess 0.1 and a specular product of 2⁴⁰ the specular term is
    // 2⁴⁰·exp(0.1·(ln 38 - 149 ln 2)) = 1.0995e12 · 4.7058e-5 = 5.174e7. A base one unit of
    // the spacing lower makes it 0.27% lower, far outside the plain 1e-5, but the base's
    // products underflowed, so it is as good as the reference's: n.ĥ may be up to
    // 3·2/|h| = 3 units away (and 1e-5 of itself, much less than a unit). n.ĥ itself is
    // always inside the plain rule's 1e-6 floor; the specular term tells the bases apart.
    let (mut state, _) = lit();
    state.material.shininess = 0.1;
    state.lights[0].specular = Vec4::splat(1_099_511_627_776.0);
    let unit = f32::from_bits(1);
    let p = Point::new(Vec3::new(0.0, 0.0, -5.0), Vec3::new(0.0, 0.0, 38.0 * unit));
    let r = terms(&state, &p);
    let l = r.front.lights[0];
    assert_eq!((l.n_dot_h, l.half_length), (38.0 * unit, 2.0));
    assert!((5.17e7..5.18e7).contains(&l.specular.x), "{}", l.specular.x);
    for (units, ok) in [(37.0, true), (35.0, true), (34.0, false)] {
        let mut other = r.clone();
        let o = &mut other.front.lights[0];
        o.n_dot_h = units * unit;
        o.specular = Vec3::splat(1_099_511_627_776.0 * o.n_dot_h.powf(0.1));
        let result = compare_terms(&state, &p, &other);
        if ok {
            assert!(result.is_ok(), "{units} units: {result:?}");
        } else {
            assert_eq!(
                mismatch(result).quantity,
                Quantity::Specular,
                "{units} units"
            );
        }
    }
    // The specular term alone is held to that base range: (35/38)^0.1 = 0.99181 of the
    // reference's is its low end, so 0.993 of it passes and 0.99 does not.
    for (factor, ok) in [(0.993, true), (0.99, false)] {
        let mut other = r.clone();
        other.front.lights[0].specular *= factor;
        let result = compare_terms(&state, &p, &other);
        if ok {
            assert!(result.is_ok(), "factor {factor}: {result:?}");
        } else {
            assert_eq!(mismatch(result).quantity, Quantity::Specular, "{factor}");
        }
    }
}

fn shade_all(state: &LightingState, points: &[Point]) -> Vec<reference::Shaded> {
    points
        .iter()
        .map(|p| reference::shade_colored(state, p.position, p.normal, p.color))
        .collect()
}

#[test]
fn compare_colors_accepts_the_reference_and_names_a_wrong_value() {
    let (mut state, _) = lit();
    state.light_model.two_side = true;
    let points = [
        Point::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z),
        Point::new(Vec3::new(1.0, 0.0, -5.0), Vec3::new(0.6, 0.0, 0.8)),
        Point::new(Vec3::new(0.0, 1.0, -5.0), Vec3::NEG_Z),
    ];
    let shaded = shade_all(&state, &points);
    let front: Vec<Vec4> = shaded.iter().map(|s| s.front.color).collect();
    let mut back: Vec<Vec4> = shaded.iter().map(|s| s.back.unwrap().color).collect();
    let position: Vec<Vec3> = points.iter().map(|p| p.position).collect();
    let normal: Vec<Vec3> = points.iter().map(|p| p.normal).collect();
    let aos = AosPoints {
        position: &position,
        normal: &normal,
        color: None,
    };
    let report = compare_colors(
        &state,
        &aos,
        &[
            (ColorOutput::Color, &front),
            (ColorOutput::BackColor, &back),
        ],
    );
    assert!(report.passed(), "{report}");
    assert_eq!(
        (report.values, report.at_step, report.failures),
        (2 * 3 * 4, 0, 0)
    );

    // The back face of point 1 lights -n: n.VP = -0.8, so it gets only the base
    // 0.2 * 0.2 (0.040000003 in f32; green channel); 0.0401 is 1e-4 off, far outside
    // 1e-6.
    assert_eq!(back[1].y, 0.2f32 * 0.2);
    back[1].y = 0.0401;
    let report = compare_colors(
        &state,
        &aos,
        &[
            (ColorOutput::Color, &front),
            (ColorOutput::BackColor, &back),
        ],
    );
    assert!(!report.passed());
    assert_eq!(report.failures, 1);
    let why = report.failure.as_deref().unwrap();
    assert!(
        why.starts_with("back_colors[1].g: reference 4.0000003e-2, other 4.01e-2"),
        "{why}"
    );
    let worst = report.streams[1].channels[1];
    assert_eq!(
        (worst.vertex, worst.reference, worst.other),
        (Some(1), 0.2f32 * 0.2, 0.0401)
    );
}

#[test]
fn compare_colors_reports_bad_input_instead_of_panicking() {
    let (mut state, p) = lit();
    let colors = [Vec4::ZERO; 2];
    let position = [p.position; 2];
    let normal = [p.normal; 1];
    let short = AosPoints {
        position: &position,
        normal: &normal,
        color: None,
    };
    let report = compare_colors(&state, &short, &[(ColorOutput::Color, &colors)]);
    assert!(report.failure.unwrap().contains("normal has 1 elements"));
    let normal = [p.normal; 2];
    let points = AosPoints {
        position: &position,
        normal: &normal,
        color: None,
    };
    let report = compare_colors(&state, &points, &[(ColorOutput::Color, &colors[..1])]);
    assert_eq!(
        report.failure.as_deref(),
        Some("colors has 1 colors, but there are 2 points")
    );
    state.light_model.two_side = true;
    let report = compare_colors(&state, &points, &[(ColorOutput::Color, &colors)]);
    assert!(
        report
            .failure
            .unwrap()
            .contains("missing output back_colors")
    );
    state.material.shininess = 200.0;
    let report = compare_colors(&state, &points, &[(ColorOutput::Color, &colors)]);
    assert!(
        report
            .failure
            .unwrap()
            .starts_with("invalid state: material.shininess")
    );
}

#[test]
fn the_clamp_does_not_pass_on_the_tolerance_of_the_terms() {
    // Diffuse 0.8 + base 0.04 with a second, identical light: 1.64 before the clamp,
    // so the color is exactly 1, and only the plain rule's 1e-5 of slack remains: the
    // 1e-5 of 1.64 the terms carry does not leak through the clamp. Without the clamp
    // 1.64 (1 - 5e-6) passes and 1.64 (1 - 2e-5) does not.
    let (mut state, p) = lit();
    state.lights.push(state.lights[0]);
    state.material.specular = Vec4::ZERO;
    let position = [p.position];
    let normal = [p.normal];
    let points = AosPoints {
        position: &position,
        normal: &normal,
        color: None,
    };
    let check = |state: &LightingState, v: f32| {
        let c = [Vec4::new(v, v, v, 1.0)];
        compare_colors(state, &points, &[(ColorOutput::Color, &c)]).passed()
    };
    assert!(check(&state, 1.0));
    assert!(check(&state, 1.0 - 0.9e-5));
    assert!(!check(&state, 1.0 - 1.2e-5));
    state.clamp_vertex_color = false;
    assert!(check(&state, 1.64 * (1.0 - 5e-6)));
    assert!(!check(&state, 1.64 * (1.0 - 2e-5)));
}

#[cfg(feature = "serde")]
#[test]
fn scene_outputs_compare_through_the_serde_wrapper() {
    let json = r#"{
        "material": { "specular": [1, 1, 1, 1], "shininess": 10 },
        "lights": [ { "position": [0, 0, 1, 0] } ],
        "vertices": [
            { "position": [0, 0, -5], "normal": [0, 0, 1] },
            { "position": [1, 0, -5], "normal": [0.6, 0, 0.8] }
        ]
    }"#;
    let scene = crate::scene::Scene::from_json(json).unwrap();
    let shaded: Vec<_> = scene
        .vertices
        .iter()
        .map(|v| reference::shade(&scene.state, v.position, v.normal))
        .collect();
    let mut out = crate::scene::ShadeOutput::from_shaded(&scene.state, &shaded);
    assert!(compare_shade_output(&scene, &out).passed());
    out.colors[0][0] -= 1e-3;
    assert!(!compare_shade_output(&scene, &out).passed());
}

/// Eight different points in front of a directional and a positional light, two-sided
/// with separate specular, so that all six outputs differ.
fn busy_batch() -> (LightingState, [Point; LANES]) {
    let mut state = LightingState::with_lights([
        Light::directional(Vec3::new(0.0, 0.6, 0.8), Vec4::ONE),
        Light::point(Vec3::new(1.0, 2.0, 0.0), Vec4::ONE),
    ]);
    state.material.specular = Vec4::splat(0.5);
    state.material.shininess = 12.0;
    state.light_model.two_side = true;
    state.light_model.color_control = crate::state::ColorControl::SeparateSpecularColor;
    let points = core::array::from_fn(|i| {
        let t = i as f32;
        Point::new(
            Vec3::new(0.3 * t - 1.0, 0.5 - 0.1 * t, -4.0 - 0.2 * t),
            Vec3::new(0.1 * t - 0.4, 0.5, 0.8).normalize(),
        )
    });
    (state, points)
}

#[test]
fn a_batch_is_built_lane_by_lane_from_points() {
    let (_, points) = busy_batch();
    let batch = PointBatch::from(points);
    for (i, p) in points.iter().enumerate() {
        assert_eq!(batch.position.lane(i), p.position);
        assert_eq!(batch.normal.lane(i), p.normal);
        assert_eq!(batch.color.lane(i), p.color);
    }
}

#[test]
fn compare_batch_passes_the_kernel_and_names_a_wrong_lane() {
    let (state, points) = busy_batch();
    let shader = crate::Shader::new(&state).unwrap();
    let mut colors = shader.shade_batch(&PointBatch::from(points));
    let report = compare_batch(&state, &points, &colors);
    assert!(report.passed(), "{report}");
    assert_eq!(report.values, LANES * 6 * 4);
    let checks = check_batch(&state, &points, &colors).unwrap();
    assert_eq!(checks.len(), LANES * 6 * 4);
    assert!(checks.iter().all(|c| c.verdict != Verdict::Outside));
    // Only the first points.len() lanes are compared: the others may hold anything.
    assert!(compare_batch(&state, &points[..5], &colors).passed());

    let mut g = colors.back.secondary.g.to_array();
    g[5] += 0.01;
    colors.back.secondary.g = crate::f32x8::from(g);
    let report = compare_batch(&state, &points, &colors);
    assert_eq!(report.failures, 1, "{report}");
    let failure = report.failure.unwrap();
    assert!(failure.starts_with("back_secondary[5].g"), "{failure}");
    assert!(compare_batch(&state, &points[..5], &colors).passed());
}

#[test]
fn compare_point_colors_reports_a_count_mismatch_instead_of_panicking() {
    let (state, points) = busy_batch();
    let shader = crate::Shader::new(&state).unwrap();
    let colors = shader.shade_batch(&PointBatch::from(points));
    let nine: Vec<Point> = points.iter().chain(&points[..1]).copied().collect();
    let report = compare_batch(&state, &nine, &colors);
    assert!(!report.passed());
    assert!(
        report
            .failure
            .as_deref()
            .is_some_and(|f| f.contains("has 8 colors, but there are 9 points")),
        "{report}"
    );
    assert!(check_batch(&state, &nine, &colors).is_err());
    let lanes: Vec<[Vec4; 6]> = (0..3).map(|i| lane_colors(&colors, i)).collect();
    assert!(!compare_point_colors(&state, &points[..4], &lanes).passed());
    assert!(compare_point_colors(&state, &points[..3], &lanes).passed());
}
