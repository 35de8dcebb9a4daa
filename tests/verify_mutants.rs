//! The verification toolkit catches the classic mistakes of a lighting implementation.
//!
//! `Other` is a small, independent implementation of the front-face, single-color lighting
//! equation, as a driver author might write it, with one switch per classic mistake. Unmutated
//! it must pass `verify::compare_colors` on random scenes; each mutation must fail on a scene
//! built to expose it, and the report must name the output stream and the vertex.
#![cfg(feature = "proptest")]

use gl_lighting::strategies::{self, Config};
use gl_lighting::verify::{self, Point};
use gl_lighting::{AosPoints, ColorOutput, Light, LightingState, Material};
use glam::{Vec3, Vec4, Vec4Swizzles};
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::TestRunner;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Mistake {
    None,
    /// k2 multiplies d instead of d².
    WrongAttenuation,
    /// Specular added even when n.VP <= 0.
    MissingGate,
    /// 0^0 taken as 0 (a pow that returns 0 for a zero base).
    ZeroToTheZeroIsZero,
    /// The spot cone test uses max(t, 0) instead of t.
    ClampedConeDot,
}

/// An independent front-face implementation (infinite or local viewer, no two-sided,
/// single color, clamped).
fn other(state: &LightingState, v: Vec3, n: Vec3, mistake: Mistake) -> Vec4 {
    let m = &state.material;
    let pow = |x: f32, s: f32| {
        if mistake == Mistake::ZeroToTheZeroIsZero && x == 0.0 {
            0.0
        } else {
            x.powf(s)
        }
    };
    let mut c = m.emission.xyz() + m.ambient.xyz() * state.light_model.ambient.xyz();
    for l in &state.lights {
        let (vp, att) = if l.position.w == 0.0 {
            (l.position.xyz().normalize_or_zero(), 1.0)
        } else {
            let d = l.position.xyz() / l.position.w - v;
            let dist = d.length();
            let quadratic = if mistake == Mistake::WrongAttenuation {
                dist
            } else {
                dist * dist
            };
            let k = l.constant_attenuation
                + l.linear_attenuation * dist
                + l.quadratic_attenuation * quadratic;
            // The crate's decided saturation: a point at a light with k0 = 0 stays finite.
            (d.normalize_or_zero(), 1.0 / k.max(f32::MIN_POSITIVE))
        };
        let spot = if l.spot_cutoff == 180.0 {
            1.0
        } else {
            let mut t = (-vp).dot(l.spot_direction.normalize_or_zero());
            if mistake == Mistake::ClampedConeDot {
                t = t.max(0.0);
            }
            let cos = if l.spot_cutoff == 90.0 {
                0.0
            } else {
                l.spot_cutoff.to_radians().cos()
            };
            if t >= cos {
                pow(t.max(0.0), l.spot_exponent)
            } else {
                0.0
            }
        };
        let n_vp = n.dot(vp);
        let eye = if state.light_model.local_viewer {
            (-v).normalize_or_zero()
        } else {
            Vec3::Z
        };
        let n_h = n.dot((vp + eye).normalize_or_zero()).max(0.0);
        let gate = n_vp > 0.0 || mistake == Mistake::MissingGate;
        let specular = if gate { pow(n_h, m.shininess) } else { 0.0 };
        c += att
            * spot
            * (m.ambient.xyz() * l.ambient.xyz()
                + n_vp.max(0.0) * m.diffuse.xyz() * l.diffuse.xyz()
                + specular * m.specular.xyz() * l.specular.xyz());
    }
    c.clamp(Vec3::ZERO, Vec3::ONE)
        .extend(m.diffuse.w.clamp(0.0, 1.0))
}

/// Runs `other` over the points and compares with the reference.
fn report(state: &LightingState, points: &[(Vec3, Vec3)], mistake: Mistake) -> verify::Report {
    let position: Vec<Vec3> = points.iter().map(|p| p.0).collect();
    let normal: Vec<Vec3> = points.iter().map(|p| p.1).collect();
    let colors: Vec<Vec4> = points
        .iter()
        .map(|&(v, n)| other(state, v, n, mistake))
        .collect();
    let aos = AosPoints {
        position: &position,
        normal: &normal,
        color: None,
    };
    verify::compare_colors(state, &aos, &[(ColorOutput::Color, &colors)])
}

/// Asserts the mistake is caught, at `vertex` of the `colors` stream, and the unmutated
/// implementation passes on the same scene.
fn assert_caught(state: &LightingState, points: &[(Vec3, Vec3)], mistake: Mistake, vertex: usize) {
    let clean = report(state, points, Mistake::None);
    assert!(clean.passed(), "the correct implementation fails:\n{clean}");
    let r = report(state, points, mistake);
    assert!(!r.passed(), "{mistake:?} was not caught:\n{r}");
    let why = r.failure.clone().unwrap_or_default();
    assert!(
        why.starts_with(&format!("colors[{vertex}]")),
        "{mistake:?}: the report should name colors[{vertex}]: {why}"
    );
}

fn white(light: Light) -> Light {
    Light {
        diffuse: Vec4::ONE,
        specular: Vec4::ONE,
        ..light
    }
}

fn matte() -> Material {
    Material {
        ambient: Vec4::new(0.1, 0.1, 0.1, 1.0),
        diffuse: Vec4::new(0.5, 0.5, 0.5, 1.0),
        specular: Vec4::new(0.5, 0.5, 0.5, 1.0),
        emission: Vec4::new(0.0, 0.0, 0.0, 1.0),
        shininess: 8.0,
    }
}

#[test]
fn the_correct_implementation_passes_on_random_scenes() {
    let mut runner = TestRunner::deterministic();
    let config = Config::basic();
    for _ in 0..64 {
        let state = strategies::lighting_state(&config)
            .new_tree(&mut runner)
            .unwrap()
            .current();
        let points: Vec<Point> = strategies::points(&state, &config, 16)
            .new_tree(&mut runner)
            .unwrap()
            .current();
        let points: Vec<(Vec3, Vec3)> = points.iter().map(|p| (p.position, p.normal)).collect();
        let r = report(&state, &points, Mistake::None);
        assert!(r.passed(), "{state:?}\n{r}");
    }
}

#[test]
fn a_wrong_attenuation_is_caught() {
    // A light 3 units away with k2 = 1: att is 1/9 correct, 1/3 with d instead of d².
    let mut state = LightingState::with_lights([white(Light {
        position: Vec4::new(0.0, 0.0, -2.0, 1.0),
        constant_attenuation: 0.0,
        quadratic_attenuation: 1.0,
        ..Light::default()
    })]);
    state.material = matte();
    let points = [
        (Vec3::new(0.0, 0.0, -3.0), Vec3::Z),
        (Vec3::new(0.0, 0.0, -5.0), Vec3::Z),
    ];
    assert_caught(&state, &points, Mistake::WrongAttenuation, 1);
}

#[test]
fn a_missing_specular_gate_is_caught() {
    // Light from +x, viewer at +z: for n = (-0.6, 0, 0.8), n.VP = -0.6 < 0 but
    // n.ĥ = n.(1, 0, 1)/sqrt 2 = 0.14 > 0, so without the gate specular leaks in.
    let mut state = LightingState::with_lights([Light::directional(Vec3::X, Vec4::ONE)]);
    state.material = Material {
        shininess: 1.0,
        ..matte()
    };
    let points = [
        (Vec3::new(0.0, 0.0, -5.0), Vec3::Z),
        (Vec3::new(0.0, 0.0, -5.0), Vec3::new(-0.6, 0.0, 0.8)),
    ];
    assert_caught(&state, &points, Mistake::MissingGate, 1);
}

#[test]
fn zero_to_the_zero_taken_as_zero_is_caught() {
    // Shininess 0: light along +x, viewer at +z, so ĥ = (1, 0, 1)/√2 with equal x and z in
    // f32 too. The normal (1, 0, -1) has n.ĥ = 0 exactly and n.VP = 1 > 0, so the specular
    // coefficient is 0^0 = 1: full specular 0.5 on top of diffuse 0.5 and ambient 0.04.
    let mut state = LightingState::with_lights([Light::directional(Vec3::X, Vec4::ONE)]);
    state.material = Material {
        shininess: 0.0,
        ..matte()
    };
    let points = [
        (Vec3::new(0.0, 0.0, -5.0), Vec3::Z),
        (Vec3::new(0.0, 0.0, -5.0), Vec3::new(1.0, 0.0, -1.0)),
    ];
    assert_caught(&state, &points, Mistake::ZeroToTheZeroIsZero, 1);

    // The spot exponent's 0^0 (t = 0 inside the cone) needs cos(cutoff) <= 0, i.e. a 90°
    // cutoff with the point on the cone's boundary: exactly at the cone step, where the
    // rules accept either side, so no comparison can tell that mistake apart.
}

#[test]
fn a_clamped_dot_in_the_cone_test_is_caught() {
    // A 90° spotlight at the origin facing -z lights the half-space z < 0 only. A point
    // behind it, (0, 0, 2), has t = -1 < cos 90 = 0: outside. Clamping t to 0 first puts
    // it on the boundary, inside, and lights it.
    let mut state = LightingState::with_lights([white(Light {
        position: Vec4::new(0.0, 0.0, 0.0, 1.0),
        spot_direction: Vec3::NEG_Z,
        spot_cutoff: 90.0,
        spot_exponent: 0.0,
        ..Light::default()
    })]);
    state.material = matte();
    let points = [
        (Vec3::new(0.0, 0.0, -2.0), Vec3::Z),
        (Vec3::new(0.0, 0.0, -3.0), Vec3::Z),
        (Vec3::new(0.0, 0.0, 2.0), Vec3::NEG_Z),
    ];
    assert_caught(&state, &points, Mistake::ClampedConeDot, 2);
}
