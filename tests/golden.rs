//! Golden tests: hand-derivable expected values, each with its arithmetic beside it.
//!
//! Every case runs through three paths against the same expectation:
//!
//! - `reference`: [`reference::shade_colored`] (and [`reference::terms_colored`]);
//! - `kernel`: [`Shader::shade_batch`] (and [`Shader::terms_batch`]) with the point in lane
//!   [`BATCH_LANE`] and a different filler point in every other lane, so that a lane mix-up
//!   shows;
//! - `driver`: the slice driver [`Shader::shade`] over [`DRIVER_LEN`] points with the point at
//!   index [`DRIVER_INDEX`] (a lane other than 0 of the last, partial batch), filling all six
//!   [`ColorOutput`]s at once.
//!
//! Inputs are chosen so the arithmetic is short: unit axes, the 3-4-5 triangle (a vector
//! (3, 0, 4) normalizes to (0.6, 0, 0.8)), powers of two. Where every operation on the way
//! is exact in f32 (sums and products of short binary fractions, precomputed state
//! constants, masks) the comparison is exact ([`EXACT`]); where the kernel's refined
//! reciprocal, reciprocal square root or `pow` is involved it is within [`TOL`], relative
//! for values above 1. Each rule in the "Decided behaviour" list of `src/reference.rs` has a
//! test here, named after it.

mod common;

use common::{close, close3, close4};
use gl_lighting::reference::{self, FaceColors, FaceTerms, LightTerms, Shaded, Terms};
use gl_lighting::{
    AosPoints, ColorControl, ColorMaterial, ColorMaterialMode, ColorOutput, Face, FaceColorsX8,
    Light, LightingState, Material, Outputs, PointBatch, Shader, Vec3x8,
};
use glam::{Vec3, Vec4, Vec4Swizzles};

/// Tolerance for values of order 1 (relative above 1): the kernel's refined `rsqrt`/`recip`
/// are good to about 3e-7 relative and its `pow` to about 7e-7.
const TOL: f32 = 1e-6;
/// For cases where every operation on the way is exact in f32.
const EXACT: f32 = 0.0;

/// The lane of the batch that holds the point under test.
const BATCH_LANE: usize = 5;
/// The driver input length: one full batch and a partial one of 5.
const DRIVER_LEN: usize = 13;
/// The point under test in the driver input: lane 2 of the partial batch.
const DRIVER_INDEX: usize = 10;

/// What every other lane and slot holds: finite, and different from every test point.
const FILLER_POSITION: Vec3 = Vec3::new(0.5, -0.25, -3.0);
const FILLER_NORMAL: Vec3 = Vec3::new(0.0, 0.6, 0.8);
const FILLER_COLOR: Vec4 = Vec4::new(0.1, 0.2, 0.3, 0.4);

/// OpenGL's initial current color, what a point without a color tracks.
const WHITE: Vec4 = Vec4::ONE;
/// The "off" color of GL state: black, alpha 1.
const BLACK: Vec4 = Vec4::new(0.0, 0.0, 0.0, 1.0);

// ---------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------

fn rgb(r: f32, g: f32, b: f32) -> Vec4 {
    Vec4::new(r, g, b, 1.0)
}

fn gray(v: f32) -> Vec4 {
    rgb(v, v, v)
}

/// A state where nothing contributes: no scene ambient, a black material (alpha 1), no
/// lights. Tests switch on only the term they are about.
fn dark() -> LightingState {
    let mut s = LightingState::default();
    s.light_model.ambient = BLACK;
    s.material = Material {
        ambient: BLACK,
        diffuse: BLACK,
        specular: BLACK,
        emission: BLACK,
        shininess: 0.0,
    };
    s
}

fn dark_with(lights: impl IntoIterator<Item = Light>) -> LightingState {
    let mut s = dark();
    s.lights = lights.into_iter().collect();
    s
}

/// A light that gives nothing (black ambient, diffuse and specular) shining from +z.
fn black_light() -> Light {
    Light::default()
}

/// One face's expected colors with `GL_SINGLE_COLOR`: the primary is the color, the
/// secondary is zero.
fn single(color: Vec4) -> FaceColors {
    FaceColors {
        primary: color,
        secondary: Vec4::ZERO,
        color,
    }
}

fn lane_face(c: &FaceColorsX8, i: usize) -> FaceColors {
    FaceColors {
        primary: c.primary.lane(i),
        secondary: c.secondary.lane(i),
        color: c.color.lane(i),
    }
}

/// A batch with the point in `BATCH_LANE` and the filler everywhere else.
fn batch(position: Vec3, normal: Vec3, color: Vec4) -> PointBatch {
    let mut p = [FILLER_POSITION; 8];
    let mut n = [FILLER_NORMAL; 8];
    let mut c = [FILLER_COLOR; 8];
    p[BATCH_LANE] = position;
    n[BATCH_LANE] = normal;
    c[BATCH_LANE] = color;
    PointBatch::from_points(p, n, c)
}

/// The point lit by the reference, the kernel and the slice driver, each labelled.
fn shade_paths(
    state: &LightingState,
    position: Vec3,
    normal: Vec3,
    color: Vec4,
) -> [(&'static str, Shaded); 3] {
    let shader = Shader::new(state).expect("valid state");
    let two_side = state.light_model.two_side;

    let reference = reference::shade_colored(state, position, normal, color);

    let b = shader.shade_batch(&batch(position, normal, color));
    let kernel = Shaded {
        front: lane_face(&b.front, BATCH_LANE),
        back: two_side.then(|| lane_face(&b.back, BATCH_LANE)),
    };

    let mut positions = vec![FILLER_POSITION; DRIVER_LEN];
    let mut normals = vec![FILLER_NORMAL; DRIVER_LEN];
    let mut colors = vec![FILLER_COLOR; DRIVER_LEN];
    positions[DRIVER_INDEX] = position;
    normals[DRIVER_INDEX] = normal;
    colors[DRIVER_INDEX] = color;
    let mut streams = [(); 6].map(|_| vec![Vec4::splat(f32::NAN); DRIVER_LEN]);
    {
        let mut outputs = Outputs::new();
        for (which, stream) in ColorOutput::ALL.into_iter().zip(&mut streams) {
            outputs = outputs.with(which, stream.as_mut_slice());
        }
        let points = AosPoints {
            position: &positions,
            normal: &normals,
            color: Some(&colors),
        };
        shader.shade(&points, &mut outputs).expect("lengths agree");
    }
    let at = |k: usize| streams[k][DRIVER_INDEX];
    let driver = Shaded {
        front: FaceColors {
            color: at(0),
            primary: at(1),
            secondary: at(2),
        },
        back: two_side.then(|| FaceColors {
            color: at(3),
            primary: at(4),
            secondary: at(5),
        }),
    };

    [
        ("reference", reference),
        ("kernel", kernel),
        ("driver", driver),
    ]
}

fn check_face(what: &str, got: &FaceColors, want: &FaceColors, tol: f32) {
    close4(&format!("{what}.primary"), got.primary, want.primary, tol);
    close4(
        &format!("{what}.secondary"),
        got.secondary,
        want.secondary,
        tol,
    );
    close4(&format!("{what}.color"), got.color, want.color, tol);
}

/// Checks every path against the expected front (and back, with two-sided lighting) colors.
fn check_shaded(
    state: &LightingState,
    position: Vec3,
    normal: Vec3,
    color: Vec4,
    front: FaceColors,
    back: Option<FaceColors>,
    tol: f32,
) {
    for (path, got) in shade_paths(state, position, normal, color) {
        check_face(&format!("{path} front"), &got.front, &front, tol);
        match (&got.back, &back) {
            (Some(g), Some(w)) => check_face(&format!("{path} back"), g, w, tol),
            (None, None) => {}
            _ => panic!("{path}: back face presence differs from the expectation"),
        }
    }
}

/// The common case: one face, `GL_SINGLE_COLOR`, no color material.
fn check(state: &LightingState, position: Vec3, normal: Vec3, front: Vec4, tol: f32) {
    check_shaded(state, position, normal, WHITE, single(front), None, tol);
}

/// Two-sided, `GL_SINGLE_COLOR`.
fn check_two_sided(
    state: &LightingState,
    position: Vec3,
    normal: Vec3,
    color: Vec4,
    front: Vec4,
    back: Vec4,
    tol: f32,
) {
    check_shaded(
        state,
        position,
        normal,
        color,
        single(front),
        Some(single(back)),
        tol,
    );
}

/// The per-term breakdown from the reference and from the kernel's lane `BATCH_LANE`.
fn terms_paths(
    state: &LightingState,
    position: Vec3,
    normal: Vec3,
    color: Vec4,
) -> [(&'static str, Terms); 2] {
    let shader = Shader::new(state).expect("valid state");
    let reference = reference::terms_colored(state, position, normal, color);
    let kernel = shader.terms_batch(&batch(position, normal, color))[BATCH_LANE].clone();
    [("reference", reference), ("kernel", kernel)]
}

/// The hand values of one light's terms.
#[derive(Clone, Copy, Debug)]
struct Want {
    attenuation: f32,
    spot: f32,
    gate: f32,
    n_dot_vp: f32,
    n_dot_h: f32,
    ambient: Vec3,
    diffuse: Vec3,
    specular: Vec3,
}

fn check_light_terms(what: &str, got: &LightTerms, want: &Want, tol: f32) {
    close(
        &format!("{what} attenuation"),
        got.attenuation,
        want.attenuation,
        tol,
    );
    close(&format!("{what} spot"), got.spot, want.spot, tol);
    // The gate is a step: always exact.
    close(
        &format!("{what} specular_gate"),
        got.specular_gate,
        want.gate,
        EXACT,
    );
    close(
        &format!("{what} n_dot_vp"),
        got.n_dot_vp,
        want.n_dot_vp,
        tol,
    );
    close(&format!("{what} n_dot_h"), got.n_dot_h, want.n_dot_h, tol);
    close3(&format!("{what} ambient"), got.ambient, want.ambient, tol);
    close3(&format!("{what} diffuse"), got.diffuse, want.diffuse, tol);
    close3(
        &format!("{what} specular"),
        got.specular,
        want.specular,
        tol,
    );
}

/// Checks the front face's light terms in both the reference and the kernel breakdown.
fn check_terms(state: &LightingState, position: Vec3, normal: Vec3, want: &[Want], tol: f32) {
    for (path, terms) in terms_paths(state, position, normal, WHITE) {
        assert_eq!(terms.front.lights.len(), want.len(), "{path}: light count");
        for (i, (got, w)) in terms.front.lights.iter().zip(want).enumerate() {
            check_light_terms(&format!("{path} front light {i}"), got, w, tol);
        }
    }
}

// ---------------------------------------------------------------------------------------
// The GL default state
// ---------------------------------------------------------------------------------------

#[test]
fn gl_default_state_with_light0() {
    // LightingState::default() + GL_LIGHT0: scene ambient 0.2, material ambient 0.2,
    // diffuse 0.8, specular 0; light 0 is white, directional from +z, ambient 0.
    let state = LightingState::with_lights([Light::light0()]);
    let v = Vec3::new(0.0, 0.0, -5.0);
    // n = +z: 0.2*0.2 + 0*0.2 + (n.VP = 1)*0.8*1 + 1*1^0*0*1 = 0.04 + 0.8 = 0.84, alpha 1.
    check(&state, v, Vec3::Z, Vec4::new(0.84, 0.84, 0.84, 1.0), TOL);
    // n = (0.6, 0, 0.8): n.VP = 0.8, so 0.04 + 0.8*0.8 = 0.68.
    check(&state, v, Vec3::new(0.6, 0.0, 0.8), gray(0.68), TOL);
    // n = -z: only the scene ambient, 0.04.
    check(&state, v, -Vec3::Z, gray(0.04), TOL);
    // Terms for n = +z: h = normalize(VP + z) = z, so n.h = 1; the specular product is 0.
    check_terms(
        &state,
        v,
        Vec3::Z,
        &[Want {
            attenuation: 1.0,
            spot: 1.0,
            gate: 1.0,
            n_dot_vp: 1.0,
            n_dot_h: 1.0,
            ambient: Vec3::ZERO,
            diffuse: Vec3::splat(0.8),
            specular: Vec3::ZERO,
        }],
        TOL,
    );
}

// ---------------------------------------------------------------------------------------
// Every term alone
// ---------------------------------------------------------------------------------------

#[test]
fn emission_alone() {
    // No lights, no scene ambient: c = e_cm = (0.25, 0.5, 0.75); alpha = d_cm.a = 1.
    let mut state = dark();
    state.material.emission = Vec4::new(0.25, 0.5, 0.75, 0.5);
    check(
        &state,
        Vec3::new(1.0, 2.0, -3.0),
        Vec3::Z,
        rgb(0.25, 0.5, 0.75),
        EXACT,
    );
    // A light whose products with this (black) material are zero adds nothing.
    state.lights.push(Light::light0());
    check(
        &state,
        Vec3::new(1.0, 2.0, -3.0),
        Vec3::Z,
        rgb(0.25, 0.5, 0.75),
        EXACT,
    );
}

#[test]
fn scene_ambient_alone() {
    // c = a_cm * a_cs = (0.5, 0.25, 1) * (0.5, 0.5, 0.25) = (0.25, 0.125, 0.25),
    // whichever way the normal points.
    let mut state = dark();
    state.light_model.ambient = rgb(0.5, 0.5, 0.25);
    state.material.ambient = rgb(0.5, 0.25, 1.0);
    for n in [Vec3::Z, -Vec3::Z, Vec3::X] {
        check(
            &state,
            Vec3::new(0.0, 0.0, -2.0),
            n,
            rgb(0.25, 0.125, 0.25),
            EXACT,
        );
    }
}

#[test]
fn light_ambient_alone() {
    // A directional light with only an ambient color: att = spot = 1, so
    // c = a_cm * a_cl = (0.5, 0.5, 0.5) * (0.5, 1, 0.25) = (0.25, 0.5, 0.125).
    // The normal faces away from the light (n.VP = -1): ambient does not depend on it.
    let mut state = dark_with([Light {
        ambient: rgb(0.5, 1.0, 0.25),
        ..black_light()
    }]);
    state.material.ambient = gray(0.5);
    let v = Vec3::new(0.0, 0.0, -2.0);
    check(&state, v, -Vec3::Z, rgb(0.25, 0.5, 0.125), EXACT);
    check_terms(
        &state,
        v,
        -Vec3::Z,
        &[Want {
            attenuation: 1.0,
            spot: 1.0,
            gate: 0.0,
            n_dot_vp: 0.0,
            // h = z, n.h = -1, clamped to 0.
            n_dot_h: 0.0,
            ambient: Vec3::new(0.25, 0.5, 0.125),
            diffuse: Vec3::ZERO,
            specular: Vec3::ZERO,
        }],
        EXACT,
    );
}

#[test]
fn directional_diffuse_scales_with_n_dot_vp() {
    // Light from (3, 0, 4): VP = (0.6, 0, 0.8). d_cm = (1, 0.5, 0.25), d_cl = 1.
    let mut state = dark_with([Light::directional(Vec3::new(3.0, 0.0, 4.0), Vec4::ONE)]);
    state.material.diffuse = rgb(1.0, 0.5, 0.25);
    let v = Vec3::new(0.0, 0.0, -10.0);
    // n = z: n.VP = 0.8 -> (0.8, 0.4, 0.2).
    check(&state, v, Vec3::Z, rgb(0.8, 0.4, 0.2), TOL);
    // n = x: n.VP = 0.6 -> (0.6, 0.3, 0.15).
    check(&state, v, Vec3::X, rgb(0.6, 0.3, 0.15), TOL);
    // n = VP: n.VP = 1 -> d_cm.
    check(
        &state,
        v,
        Vec3::new(0.6, 0.0, 0.8),
        rgb(1.0, 0.5, 0.25),
        TOL,
    );
    // n = -x: n.VP = -0.6, clamped to 0.
    check(&state, v, -Vec3::X, rgb(0.0, 0.0, 0.0), EXACT);
    // Terms for n = z: h = normalize((0.6, 0, 1.8)), |h|^2 = 0.36 + 3.24 = 3.6, so
    // n.h = 1.8 / sqrt(3.6) = sqrt(0.9) = 0.9486833; the specular product is 0.
    check_terms(
        &state,
        v,
        Vec3::Z,
        &[Want {
            attenuation: 1.0,
            spot: 1.0,
            gate: 1.0,
            n_dot_vp: 0.8,
            n_dot_h: 0.9_f32.sqrt(),
            ambient: Vec3::ZERO,
            diffuse: Vec3::new(0.8, 0.4, 0.2),
            specular: Vec3::ZERO,
        }],
        TOL,
    );
}

#[test]
fn terms_stay_in_light_order_whatever_the_kinds() {
    // The kernel visits positional lights before directional ones; the breakdown and the
    // sum must not care. Lights: directional from +z (d_cl 0.5), a point light at (0, 0, 4)
    // with linear attenuation 1 (d_cl 1), directional from +x (d_cl 0.25). The point is at
    // the origin with n = z, d_cm = 1, no ambient or specular: light 0 has n.VP = 1 and
    // diffuse 0.5; light 1 has VP = z, n.VP = 1, att = 1/(1 + 4) = 0.2, diffuse 0.2;
    // light 2 has n.VP = 0, diffuse 0, and h = normalize(x + z), n.h = sqrt(0.5).
    // Color: 0.5 + 0.2 + 0 = 0.7.
    let mut point = Light::point(Vec3::new(0.0, 0.0, 4.0), Vec4::ONE);
    point.linear_attenuation = 1.0;
    point.constant_attenuation = 1.0;
    let mut state = dark_with([
        Light::directional(Vec3::Z, gray(0.5)),
        point,
        Light::directional(Vec3::X, gray(0.25)),
    ]);
    state.material.diffuse = Vec4::ONE;
    let (v, n) = (Vec3::ZERO, Vec3::Z);
    check(&state, v, n, rgb(0.7, 0.7, 0.7), TOL);
    let lit = |attenuation: f32, n_dot_vp: f32, n_dot_h: f32, diffuse: f32| Want {
        attenuation,
        spot: 1.0,
        gate: if n_dot_vp > 0.0 { 1.0 } else { 0.0 },
        n_dot_vp,
        n_dot_h,
        ambient: Vec3::ZERO,
        diffuse: Vec3::splat(diffuse),
        specular: Vec3::ZERO,
    };
    check_terms(
        &state,
        v,
        n,
        &[
            lit(1.0, 1.0, 1.0, 0.5),
            lit(0.2, 1.0, 1.0, 0.2),
            lit(1.0, 0.0, 0.5_f32.sqrt(), 0.0),
        ],
        TOL,
    );
}

/// A specular-only state: s_cm = (1, 0.5, 0.25), shininess 2, white light, no diffuse.
fn specular_state(light: Light, local_viewer: bool) -> LightingState {
    let mut state = dark_with([light]);
    state.material.specular = rgb(1.0, 0.5, 0.25);
    state.material.shininess = 2.0;
    state.light_model.local_viewer = local_viewer;
    state
}

#[test]
fn specular_with_infinite_viewer() {
    // The point sits at V = (-3, 0, -4), with n = z. Both lights have VP = (0.6, 0, 0.8) at
    // that point: the directional one from (3, 0, 4), the positional one at the origin
    // (0 - V = (3, 0, 4), d = 5, no attenuation).
    // h = VP + (0, 0, 1) = (0.6, 0, 1.8), |h|^2 = 3.6, n.h = 1.8/sqrt(3.6);
    // (n.h)^2 = 3.24/3.6 = 0.9 -> 0.9 * (1, 0.5, 0.25) = (0.9, 0.45, 0.225).
    let v = Vec3::new(-3.0, 0.0, -4.0);
    for light in [
        Light::directional(Vec3::new(3.0, 0.0, 4.0), Vec4::ONE),
        Light::point(Vec3::ZERO, Vec4::ONE),
    ] {
        let state = specular_state(light, false);
        check(&state, v, Vec3::Z, rgb(0.9, 0.45, 0.225), TOL);
        check_terms(
            &state,
            v,
            Vec3::Z,
            &[Want {
                attenuation: 1.0,
                spot: 1.0,
                gate: 1.0,
                n_dot_vp: 0.8,
                n_dot_h: 0.9_f32.sqrt(),
                ambient: Vec3::ZERO,
                diffuse: Vec3::ZERO,
                specular: Vec3::new(0.9, 0.45, 0.225),
            }],
            TOL,
        );
    }
}

#[test]
fn specular_with_local_viewer() {
    // Same geometry, local viewer: normalize(-V) = (3, 0, 4)/5 = (0.6, 0, 0.8) = VP, so
    // h = 2 VP, h_hat = (0.6, 0, 0.8), n.h = 0.8, 0.8^2 = 0.64 -> (0.64, 0.32, 0.16),
    // against 0.9 with the infinite viewer above.
    let v = Vec3::new(-3.0, 0.0, -4.0);
    for light in [
        Light::directional(Vec3::new(3.0, 0.0, 4.0), Vec4::ONE),
        Light::point(Vec3::ZERO, Vec4::ONE),
    ] {
        let state = specular_state(light, true);
        check(&state, v, Vec3::Z, rgb(0.64, 0.32, 0.16), TOL);
        check_terms(
            &state,
            v,
            Vec3::Z,
            &[Want {
                attenuation: 1.0,
                spot: 1.0,
                gate: 1.0,
                n_dot_vp: 0.8,
                n_dot_h: 0.8,
                ambient: Vec3::ZERO,
                diffuse: Vec3::ZERO,
                specular: Vec3::new(0.64, 0.32, 0.16),
            }],
            TOL,
        );
        for (path, terms) in terms_paths(&state, v, Vec3::Z, WHITE) {
            // |h| = |2 VP| = 2.
            close(
                &format!("{path} half_length"),
                terms.front.lights[0].half_length,
                2.0,
                TOL,
            );
        }
    }
}

// ---------------------------------------------------------------------------------------
// Attenuation
// ---------------------------------------------------------------------------------------

/// A positional white light at (3, 0, 0) and a point at (0, 0, -4) with n = z: the light is
/// at (3, 0, 4) from the point, d = 5, d^2 = 25, VP = (0.6, 0, 0.8), n.VP = 0.8. With
/// d_cm = 1 the color is 0.8 * att.
fn attenuation_case(k0: f32, k1: f32, k2: f32, attenuation: f32) {
    let mut state = dark_with([Light {
        constant_attenuation: k0,
        linear_attenuation: k1,
        quadratic_attenuation: k2,
        ..Light::point(Vec3::new(3.0, 0.0, 0.0), Vec4::ONE)
    }]);
    state.material.diffuse = gray(1.0);
    let v = Vec3::new(0.0, 0.0, -4.0);
    check(&state, v, Vec3::Z, gray(0.8 * attenuation), TOL);
    check_terms(
        &state,
        v,
        Vec3::Z,
        &[Want {
            attenuation,
            spot: 1.0,
            gate: 1.0,
            n_dot_vp: 0.8,
            // h = (0.6, 0, 1.8) as in the specular tests.
            n_dot_h: 0.9_f32.sqrt(),
            ambient: Vec3::ZERO,
            diffuse: Vec3::splat(0.8 * attenuation),
            specular: Vec3::ZERO,
        }],
        TOL,
    );
}

#[test]
fn attenuation_constant_alone() {
    // 1 / k0 = 1 / 4 = 0.25 -> color 0.2.
    attenuation_case(4.0, 0.0, 0.0, 0.25);
}

#[test]
fn attenuation_linear_alone() {
    // 1 / (k1 d) = 1 / (0.5 * 5) = 0.4 -> color 0.32.
    attenuation_case(0.0, 0.5, 0.0, 0.4);
}

#[test]
fn attenuation_quadratic_alone() {
    // 1 / (k2 d^2) = 1 / (0.25 * 25) = 0.16 -> color 0.128.
    attenuation_case(0.0, 0.0, 0.25, 0.16);
}

#[test]
fn attenuation_all_three() {
    // 1 / (1.25 + 0.5*5 + 0.25*25) = 1 / (1.25 + 2.5 + 6.25) = 1/10 -> color 0.08.
    attenuation_case(1.25, 0.5, 0.25, 0.1);
}

// ---------------------------------------------------------------------------------------
// Spotlights
// ---------------------------------------------------------------------------------------

/// A white spotlight at the origin pointing down -z, with d_cm = 1.
fn spot_state(cutoff: f32, exponent: f32) -> LightingState {
    let mut state = dark_with([Light {
        spot_cutoff: cutoff,
        spot_exponent: exponent,
        ..Light::point(Vec3::ZERO, Vec4::ONE)
    }]);
    state.material.diffuse = gray(1.0);
    state
}

#[test]
fn spot_inside_the_cone_is_t_to_the_exponent() {
    // Point (3, 0, -4): VP = (-3, 0, 4)/5 = (-0.6, 0, 0.8), t = (-VP).(0, 0, -1) = 0.8, and
    // cos 45 = 0.7071 <= 0.8: inside. The normal is VP itself (n.VP = 1), so color = t^e.
    let v = Vec3::new(3.0, 0.0, -4.0);
    let n = Vec3::new(-0.6, 0.0, 0.8);
    // e = 0 -> 1; 0.5 -> sqrt(0.8) = 0.8944272; 1 -> 0.8; 2 -> 0.64; 3 -> 0.512.
    for (e, spot) in [
        (0.0, 1.0),
        (0.5, 0.8_f32.sqrt()),
        (1.0, 0.8),
        (2.0, 0.64),
        (3.0, 0.512),
    ] {
        let state = spot_state(45.0, e);
        check(&state, v, n, gray(spot), TOL);
        check_terms(
            &state,
            v,
            n,
            &[Want {
                attenuation: 1.0,
                spot,
                gate: 1.0,
                n_dot_vp: 1.0,
                // h = VP + z = (-0.6, 0, 1.8), n.h = (0.36 + 1.44)/sqrt(3.6) = 1.8/sqrt(3.6).
                n_dot_h: 0.9_f32.sqrt(),
                ambient: Vec3::ZERO,
                diffuse: Vec3::splat(spot),
                specular: Vec3::ZERO,
            }],
            TOL,
        );
        for (path, terms) in terms_paths(&state, v, n, WHITE) {
            // t - cos 45 = 0.8 - 0.70710678 = 0.09289322.
            close(
                &format!("{path} spot_cone_margin"),
                terms.front.lights[0].spot_cone_margin,
                0.8 - std::f32::consts::FRAC_1_SQRT_2,
                TOL,
            );
        }
    }
}

#[test]
fn spot_outside_the_cone_is_zero() {
    // Point (4, 0, -3): VP = (-0.8, 0, 0.6), t = 0.6 < cos 45 = 0.7071: outside, spot = 0,
    // even with exponent 0 (which would give 1 inside). n = VP would otherwise give 1.
    let state = spot_state(45.0, 0.0);
    let v = Vec3::new(4.0, 0.0, -3.0);
    let n = Vec3::new(-0.8, 0.0, 0.6);
    check(&state, v, n, gray(0.0), EXACT);
    for (path, terms) in terms_paths(&state, v, n, WHITE) {
        let l = &terms.front.lights[0];
        assert_eq!(l.spot, 0.0, "{path} spot");
        assert_eq!(l.diffuse, Vec3::ZERO, "{path} diffuse");
        // t - cos 45 = 0.6 - 0.70710678 = -0.10710678.
        close(
            &format!("{path} spot_cone_margin"),
            l.spot_cone_margin,
            0.6 - std::f32::consts::FRAC_1_SQRT_2,
            TOL,
        );
    }
}

#[test]
fn spot_boundary_is_inclusive_and_90_degrees_is_the_half_space() {
    // Cutoff 90: cos 90 is taken as exactly 0, so the cone is the half-space t >= 0.
    // Point (2, 0, 0): VP = (-1, 0, 0), t = (1, 0, 0).(0, 0, -1) = 0 exactly (every product
    // has a zero factor), which is on the boundary: inside. With exponent 0 the factor is
    // 0^0 = 1; the normal is VP (n.VP = 1), so the color is 1.
    let state = spot_state(90.0, 0.0);
    let on_boundary = Vec3::new(2.0, 0.0, 0.0);
    check(&state, on_boundary, -Vec3::X, gray(1.0), TOL);
    for (path, terms) in terms_paths(&state, on_boundary, -Vec3::X, WHITE) {
        let l = &terms.front.lights[0];
        assert_eq!(
            l.spot_cone_margin, 0.0,
            "{path}: t - cos 90 must be exactly 0"
        );
        assert_eq!(l.spot, 1.0, "{path}: 0^0 = 1 on the boundary");
    }
    // Point (3, 0, -4), in front of the light: t = 0.8 -> inside, 0.8^0 = 1.
    check(
        &state,
        Vec3::new(3.0, 0.0, -4.0),
        Vec3::new(-0.6, 0.0, 0.8),
        gray(1.0),
        TOL,
    );
    // Point (4, 0, 3), behind it: VP = (-0.8, 0, -0.6), t = -0.6 < 0: outside, 0.
    check(
        &state,
        Vec3::new(4.0, 0.0, 3.0),
        Vec3::new(-0.8, 0.0, -0.6),
        gray(0.0),
        EXACT,
    );
    // On the boundary with exponent 1 the point is inside but t^1 = 0^1 = 0.
    check(
        &spot_state(90.0, 1.0),
        on_boundary,
        -Vec3::X,
        gray(0.0),
        EXACT,
    );
}

#[test]
fn spot_boundary_at_60_degrees_is_exact_for_a_directional_light() {
    // cos(60 deg) computed in f32 need not be 0.5; the crate computes cos(cutoff) in f64,
    // cos(pi/3) = 0.5000000000000001, and rounds to f32, which gives exactly 0.5:
    assert_eq!(60f64.to_radians().cos() as f32, 0.5);
    // The light: directional from +z, VP = (0, 0, 1). The spot direction s = (sqrt 3, 0, -1)
    // with sqrt 3 rounded to f32 (1.7320508): its square, 2.9999999, rounds to 3, so
    // |s|^2 = 4 exactly and s_hat.z = -1/2 exactly. t = (-VP).s_hat = 0.5 = cos 60: on the
    // boundary, exactly, in both paths (a directional light's spot factor is a state
    // constant the kernel takes from the same scalar code).
    let sqrt3 = 3f32.sqrt();
    assert_eq!(sqrt3 * sqrt3 + 1.0, 4.0);
    let light = |cutoff: f32, exponent: f32| Light {
        spot_direction: Vec3::new(sqrt3, 0.0, -1.0),
        spot_cutoff: cutoff,
        spot_exponent: exponent,
        ..Light::light0()
    };
    let v = Vec3::new(0.0, 0.0, -2.0);
    for (cutoff, exponent, spot) in [
        // On the boundary: inside, 0.5^1 = 0.5 and 0.5^2 = 0.25.
        (60.0, 1.0, 0.5),
        (60.0, 2.0, 0.25),
        // cos 61 = 0.4848 < 0.5: inside. cos 59 = 0.5150 > 0.5: outside.
        (61.0, 1.0, 0.5),
        (59.0, 1.0, 0.0),
    ] {
        let mut state = dark_with([light(cutoff, exponent)]);
        state.material.diffuse = gray(1.0);
        // n = z: n.VP = 1, so the color is the spot factor.
        check(&state, v, Vec3::Z, gray(spot), EXACT);
        for (path, terms) in terms_paths(&state, v, Vec3::Z, WHITE) {
            let l = &terms.front.lights[0];
            assert_eq!(l.spot, spot, "{path} cutoff {cutoff} exponent {exponent}");
            if cutoff == 60.0 {
                assert_eq!(
                    l.spot_cone_margin, 0.0,
                    "{path}: t must equal cos 60 exactly"
                );
            }
        }
    }
}

#[test]
fn spot_cone_applies_to_directional_lights() {
    // A directional light from +z (VP = z) with a 30-degree cone.
    // Spot direction -z: t = (-VP).(-z) = 1 >= cos 30: inside, 1^0 = 1 -> diffuse 1.
    // Spot direction +x: t = 0 < cos 30 = 0.866: outside -> 0.
    // Cutoff 0 along the axis: t = 1 >= cos 0 = 1 exactly: inside -> 1.
    for (direction, cutoff, color) in [
        (-Vec3::Z, 30.0, 1.0),
        (Vec3::X, 30.0, 0.0),
        (-Vec3::Z, 0.0, 1.0),
    ] {
        let mut state = dark_with([Light {
            spot_direction: direction,
            spot_cutoff: cutoff,
            ..Light::light0()
        }]);
        state.material.diffuse = gray(1.0);
        check(
            &state,
            Vec3::new(0.0, 0.0, -2.0),
            Vec3::Z,
            gray(color),
            EXACT,
        );
    }
}

#[test]
fn spot_cutoff_0_lights_a_point_on_the_axis_of_a_positional_light() {
    // Light at the origin pointing down -z, cutoff 0 (cos 0 = 1 exactly), exponent 0. The
    // point (0, 0, -2) is exactly on the axis: VP = (0, 0, 2)/2 = (0, 0, 1) with no rounding,
    // t = 1 >= 1: on the (inclusive) boundary, inside, spot = 1; n = z gives n.VP = 1,
    // color 1. Off the axis, (1, 0, -2): t = 2/sqrt 5 < 1, outside.
    let state = spot_state(0.0, 0.0);
    let on_axis = Vec3::new(0.0, 0.0, -2.0);
    for (path, terms) in terms_paths(&state, on_axis, Vec3::Z, WHITE) {
        let l = &terms.front.lights[0];
        assert_eq!(
            l.spot_cone_margin, 0.0,
            "{path}: t - cos 0 must be exactly 0 on the axis"
        );
        assert_eq!(l.spot, 1.0, "{path} spot");
    }
    check(&state, on_axis, Vec3::Z, gray(1.0), TOL);
    check(&state, Vec3::new(1.0, 0.0, -2.0), Vec3::Z, gray(0.0), EXACT);
}

#[test]
fn cosines_under_a_power_are_rounded_once() {
    // The spot cosine. Light at the origin pointing along (1, 1, 0): s_hat = (r, r, 0) with
    // r = f32(1/sqrt 2) = 0.70710677 (0.7071067690849304, below 1/sqrt 2). The point
    // (2, 2, 0) is on the axis: t = (2r + 2r)/sqrt 8 = r sqrt 2 = 0.99999998 exactly
    // (1 - 2.3e-8), whose nearest f32 is 1 (the f32 below 1 is 1 - 6e-8). A float32
    // normalize-then-dot gives VP = -(r, r, 0) and t = r² + r² = 0.99999994 instead.
    // Exponent 1, so spot = t, and the cone (cutoff 45) holds the point:
    // t - cos 45 = 1 - 0.70710677 = 0.29289323.
    let mut state = spot_state(45.0, 1.0);
    state.lights[0].spot_direction = Vec3::new(1.0, 1.0, 0.0);
    let v = Vec3::new(2.0, 2.0, 0.0);
    let [(_, reference), (_, kernel)] = terms_paths(&state, v, Vec3::Z, WHITE);
    let r = &reference.front.lights[0];
    assert_eq!(r.spot, 1.0, "reference spot");
    assert_eq!(r.spot_cone_margin, 1.0 - std::f32::consts::FRAC_1_SQRT_2);
    close("kernel spot", kernel.front.lights[0].spot, 1.0, TOL);

    // n.h_hat. A directional light along +x and the infinite viewer: VP = (1, 0, 0),
    // h = VP + z = (1, 0, 1), and n = (3, 0, 4) (GL_NORMALIZE off). n.h_hat = 7/sqrt 2 =
    // 4.94974747 exactly, whose nearest f32 is 4.9497476 (the spacing there is 4.8e-7). A
    // float32 normalize-then-dot gives h_hat = (r, 0, r) and 3r + 4r = 4.949747 instead.
    let state = dark_with([Light::directional(Vec3::X, Vec4::ONE)]);
    let n = Vec3::new(3.0, 0.0, 4.0);
    let [(_, reference), (_, kernel)] = terms_paths(&state, Vec3::new(0.0, 0.0, -5.0), n, WHITE);
    assert_eq!(
        reference.front.lights[0].n_dot_h, 4.949_747_6,
        "reference n.h"
    );
    close(
        "kernel n.h",
        kernel.front.lights[0].n_dot_h,
        4.949_747_6,
        TOL,
    );
}

// ---------------------------------------------------------------------------------------
// Faces and color control
// ---------------------------------------------------------------------------------------

#[test]
fn two_sided_back_face_uses_back_material_and_minus_n() {
    // Light 0 (white, directional from +z), scene ambient 0.25, shininess 0 on both faces.
    // Front: a = 0, d = (0.5, 0, 0), s = 0.25.  Back: a = 1, d = (0, 0, 0.5), s = (0, 0.5, 0),
    // diffuse alpha 0.5.
    let mut state = dark_with([Light::light0()]);
    state.light_model.two_side = true;
    state.light_model.ambient = gray(0.25);
    state.material.diffuse = rgb(0.5, 0.0, 0.0);
    state.material.specular = gray(0.25);
    state.back_material = Some(Material {
        ambient: gray(1.0),
        diffuse: Vec4::new(0.0, 0.0, 0.5, 0.5),
        specular: rgb(0.0, 0.5, 0.0),
        emission: BLACK,
        shininess: 0.0,
    });
    let v = Vec3::new(0.0, 0.0, -3.0);
    // n = -z (facing away). Front: n.VP = -1: no diffuse, f = 0: no specular -> (0, 0, 0, 1).
    // Back: -n = z, n.VP = 1, n.h = 1: 1*0.25 + (0, 0, 0.5) + 1^0*(0, 0.5, 0)
    // = (0.25, 0.75, 0.75), alpha 0.5.
    check_two_sided(
        &state,
        v,
        -Vec3::Z,
        WHITE,
        rgb(0.0, 0.0, 0.0),
        Vec4::new(0.25, 0.75, 0.75, 0.5),
        EXACT,
    );
    // n = +z. Front: (0.5, 0, 0) + 0.25 = (0.75, 0.25, 0.25), alpha 1. Back: -n = -z is
    // unlit: only 1*0.25 -> (0.25, 0.25, 0.25, 0.5).
    check_two_sided(
        &state,
        v,
        Vec3::Z,
        WHITE,
        rgb(0.75, 0.25, 0.25),
        Vec4::new(0.25, 0.25, 0.25, 0.5),
        EXACT,
    );
    // The back face's terms for n = -z: n.VP = 1, gate 1, n.h = 1.
    for (path, terms) in terms_paths(&state, v, -Vec3::Z, WHITE) {
        let back = terms.back.as_ref().expect("two-sided");
        check_light_terms(
            &format!("{path} back light 0"),
            &back.lights[0],
            &Want {
                attenuation: 1.0,
                spot: 1.0,
                gate: 1.0,
                n_dot_vp: 1.0,
                n_dot_h: 1.0,
                ambient: Vec3::ZERO,
                diffuse: Vec3::new(0.0, 0.0, 0.5),
                specular: Vec3::new(0.0, 0.5, 0.0),
            },
            EXACT,
        );
        close3(
            &format!("{path} back base"),
            back.base,
            Vec3::splat(0.25),
            EXACT,
        );
        assert_eq!(back.alpha, 0.5, "{path} back alpha");
    }
}

#[test]
fn separate_specular_moves_specular_to_the_secondary_color() {
    // Light 0 from +z, n = z: n.VP = 1, n.h = 1, shininess 0.
    // d_cm = (0.5, 0.25, 0.125, alpha 0.75), s_cm = (0.25, 0.5, 0.125).
    let mut state = dark_with([Light::light0()]);
    state.material.diffuse = Vec4::new(0.5, 0.25, 0.125, 0.75);
    state.material.specular = rgb(0.25, 0.5, 0.125);
    let v = Vec3::new(0.0, 0.0, -3.0);
    // Single color: primary = color = (0.75, 0.75, 0.25, 0.75), secondary = 0.
    check_shaded(
        &state,
        v,
        Vec3::Z,
        WHITE,
        single(Vec4::new(0.75, 0.75, 0.25, 0.75)),
        None,
        EXACT,
    );
    // Separate: primary = diffuse (0.5, 0.25, 0.125, 0.75); secondary = specular with alpha 0;
    // color = the sum (0.75, 0.75, 0.25) with the primary's alpha.
    state.light_model.color_control = ColorControl::SeparateSpecularColor;
    check_shaded(
        &state,
        v,
        Vec3::Z,
        WHITE,
        FaceColors {
            primary: Vec4::new(0.5, 0.25, 0.125, 0.75),
            secondary: Vec4::new(0.25, 0.5, 0.125, 0.0),
            color: Vec4::new(0.75, 0.75, 0.25, 0.75),
        },
        None,
        EXACT,
    );
    // With d_cm = 0.75 and s_cm = 0.5 each part stays below 1 but the sum, 1.25, is clamped:
    // primary 0.75, secondary 0.5, color 1.
    state.material.diffuse = Vec4::new(0.75, 0.75, 0.75, 0.75);
    state.material.specular = gray(0.5);
    check_shaded(
        &state,
        v,
        Vec3::Z,
        WHITE,
        FaceColors {
            primary: Vec4::new(0.75, 0.75, 0.75, 0.75),
            secondary: Vec4::new(0.5, 0.5, 0.5, 0.0),
            color: Vec4::new(1.0, 1.0, 1.0, 0.75),
        },
        None,
        EXACT,
    );
}

// ---------------------------------------------------------------------------------------
// The decided edge cases of src/reference.rs
// ---------------------------------------------------------------------------------------

#[test]
fn zero_to_the_zero_is_one_for_shininess() {
    // Light from +x: VP = (1, 0, 0); infinite viewer: h_hat = normalize(1, 0, 1) = (c, 0, c)
    // with c = 0.70710677. n = (c, 0, -c): n.VP = c > 0 (f = 1) and n.h = c*c - c*c = 0.
    // Shininess 0: 0^0 = 1, the full specular s_cm * s_cl = 1; no diffuse material.
    let c = std::f32::consts::FRAC_1_SQRT_2;
    let n = Vec3::new(c, 0.0, -c);
    let v = Vec3::new(0.0, 0.0, -3.0);
    let mut state = dark_with([Light::directional(Vec3::X, Vec4::ONE)]);
    state.material.specular = gray(1.0);
    check(&state, v, n, gray(1.0), EXACT);
    check_terms(
        &state,
        v,
        n,
        &[Want {
            attenuation: 1.0,
            spot: 1.0,
            gate: 1.0,
            n_dot_vp: c,
            // Exactly 0 in the reference; the kernel's fused dot product may leave the
            // rounding error of c*c, about 1e-8.
            n_dot_h: 0.0,
            ambient: Vec3::ZERO,
            diffuse: Vec3::ZERO,
            specular: Vec3::ONE,
        }],
        TOL,
    );
    // Shininess 1 in the same geometry: 0^1 = 0.
    state.material.shininess = 1.0;
    check(&state, v, n, gray(0.0), TOL);
}

#[test]
fn zero_to_the_zero_is_one_for_the_spot_exponent() {
    // Cutoff 90, exponent 0, t = 0 exactly on the boundary: spot = 0^0 = 1 (and with
    // exponent 1, 0^1 = 0), as in the boundary test above; here through the light's ambient
    // so that no dot product is involved: c = att * spot * a_cm * a_cl = 1 * 1 * 0.5 * 1.
    let v = Vec3::new(2.0, 0.0, 0.0);
    for (exponent, color) in [(0.0, 0.5), (1.0, 0.0)] {
        let mut state = dark_with([Light {
            ambient: gray(1.0),
            diffuse: BLACK,
            specular: BLACK,
            position: Vec4::new(0.0, 0.0, 0.0, 1.0),
            spot_cutoff: 90.0,
            spot_exponent: exponent,
            ..Light::default()
        }]);
        state.material.ambient = gray(0.5);
        check(&state, v, Vec3::Z, gray(color), TOL);
    }
}

#[test]
fn specular_gate_is_strict_at_grazing_light() {
    // Light from +x (VP = (1, 0, 0)), n = z: n.VP = 0 exactly, so f = 0: no specular even
    // though n.h = c = 0.7071 > 0 and shininess 0 would make (n.h)^0 = 1. No diffuse either.
    let mut state = dark_with([Light::directional(Vec3::X, Vec4::ONE)]);
    state.material.specular = gray(1.0);
    state.material.diffuse = gray(1.0);
    let v = Vec3::new(0.0, 0.0, -3.0);
    check(&state, v, Vec3::Z, gray(0.0), EXACT);
    check_terms(
        &state,
        v,
        Vec3::Z,
        &[Want {
            attenuation: 1.0,
            spot: 1.0,
            gate: 0.0,
            n_dot_vp: 0.0,
            n_dot_h: std::f32::consts::FRAC_1_SQRT_2,
            ambient: Vec3::ZERO,
            diffuse: Vec3::ZERO,
            specular: Vec3::ZERO,
        }],
        TOL,
    );
    // Tilting the normal a little toward the light, n = (0.0625, 0, 1): n.VP = 0.0625 > 0,
    // f = 1, and the full specular 1 appears (diffuse 0.0625 on top, clamped to 1).
    check(&state, v, Vec3::new(0.0625, 0.0, 1.0), gray(1.0), EXACT);
}

#[test]
fn homogeneous_light_position_is_divided_by_w() {
    // (1, 0, 0, 1), (2, 0, 0, 2) and (-1, 0, 0, -1) are all the light at (1, 0, 0).
    // Point (1, 0, -2): to the light (0, 0, 2), d^2 = 4, k2 = 1: att = 1/4; VP = z,
    // n = z: n.VP = 1 -> color 0.25.
    // Not dividing (2, 0, 0, 2) would put the light at (2, 0, 0): to it (1, 0, 2),
    // d^2 = 5, n.VP = 2/sqrt 5, color (2/sqrt 5)/5 = 0.1788854; that light is checked too.
    let v = Vec3::new(1.0, 0.0, -2.0);
    for (position, color) in [
        (Vec4::new(1.0, 0.0, 0.0, 1.0), 0.25),
        (Vec4::new(2.0, 0.0, 0.0, 2.0), 0.25),
        (Vec4::new(-1.0, 0.0, 0.0, -1.0), 0.25),
        (Vec4::new(2.0, 0.0, 0.0, 1.0), 2.0 / 5f32.sqrt() / 5.0),
    ] {
        let mut state = dark_with([Light {
            position,
            constant_attenuation: 0.0,
            quadratic_attenuation: 1.0,
            ..Light::light0()
        }]);
        state.material.diffuse = gray(1.0);
        check(&state, v, Vec3::Z, gray(color), TOL);
    }
}

#[test]
fn directional_light_has_no_attenuation() {
    // w = 0 with k = (2, 3, 4): att = 1 regardless. n = z, VP = z -> color 1.
    let light = Light {
        constant_attenuation: 2.0,
        linear_attenuation: 3.0,
        quadratic_attenuation: 4.0,
        ..Light::light0()
    };
    let mut state = dark_with([light]);
    state.material.diffuse = gray(1.0);
    let v = Vec3::new(0.0, 0.0, -1.0);
    check(&state, v, Vec3::Z, gray(1.0), EXACT);
    for (path, terms) in terms_paths(&state, v, Vec3::Z, WHITE) {
        assert_eq!(terms.front.lights[0].attenuation, 1.0, "{path}");
    }
    // The same light at w = 1, at the origin: d = 1, att = 1/(2 + 3 + 4) = 1/9.
    state.lights[0].position = Vec4::new(0.0, 0.0, 0.0, 1.0);
    check(&state, v, Vec3::Z, gray(1.0 / 9.0), TOL);
}

#[test]
fn point_at_a_positional_light_gets_only_ambient() {
    // The point is exactly at the light, (-3, 0, -4): VP = normalize(0) = 0, so n.VP = 0:
    // no diffuse, f = 0: no specular (even with shininess 0). The ambient remains, scaled by
    // att = 1/(k0 + k1*0) = 1/2: 0.5 * a_cm * a_cl = 0.5 * 0.5 * 1 = 0.25.
    let v = Vec3::new(-3.0, 0.0, -4.0);
    for k1 in [0.0, 1.0] {
        for local_viewer in [false, true] {
            let mut state = dark_with([Light {
                ambient: gray(1.0),
                constant_attenuation: 2.0,
                linear_attenuation: k1,
                ..Light::point(v, Vec4::ONE)
            }]);
            state.light_model.local_viewer = local_viewer;
            state.material.ambient = gray(0.5);
            state.material.diffuse = gray(1.0);
            state.material.specular = gray(1.0);
            check(&state, v, Vec3::Z, gray(0.25), TOL);
            // h = VP + e = e: the infinite viewer's z (n.h = 1), or the local viewer's
            // normalize(-V) = (3, 0, 4)/5 (n.h = 0.8); |h| = 1 either way.
            let n_dot_h = if local_viewer { 0.8 } else { 1.0 };
            check_terms(
                &state,
                v,
                Vec3::Z,
                &[Want {
                    attenuation: 0.5,
                    spot: 1.0,
                    gate: 0.0,
                    n_dot_vp: 0.0,
                    n_dot_h,
                    ambient: Vec3::splat(0.25),
                    diffuse: Vec3::ZERO,
                    specular: Vec3::ZERO,
                }],
                TOL,
            );
            for (path, terms) in terms_paths(&state, v, Vec3::Z, WHITE) {
                let l = &terms.front.lights[0];
                assert_eq!(l.n_dot_vp_signed, 0.0, "{path}: VP must be the zero vector");
                close(&format!("{path} half_length"), l.half_length, 1.0, TOL);
            }
        }
    }
}

#[test]
fn point_at_a_light_with_k0_zero_is_finite() {
    // k0 = 0, k1 = 1 and d = 0: the denominator 0 is clamped to 1 / FACTOR_LIMIT = 2^-40,
    // so att = 2^40 = 1.0995116e12, finite. Ambient: 2^40 * 0.5 * 1 = 2^39, clamped to 1;
    // unclamped it stays 2^39 = 5.497558e11.
    let v = Vec3::new(1.0, 2.0, -3.0);
    let mut state = dark_with([Light {
        ambient: gray(1.0),
        constant_attenuation: 0.0,
        linear_attenuation: 1.0,
        ..Light::point(v, Vec4::ONE)
    }]);
    state.material.ambient = gray(0.5);
    check(&state, v, Vec3::Z, gray(1.0), EXACT);
    state.clamp_vertex_color = false;
    check(&state, v, Vec3::Z, gray(2f32.powi(39)), TOL);
    for (path, terms) in terms_paths(&state, v, Vec3::Z, WHITE) {
        close(
            &format!("{path} attenuation"),
            terms.front.lights[0].attenuation,
            2f32.powi(40),
            TOL,
        );
    }
}

#[test]
fn normals_are_used_as_given() {
    // Light 0 from +z (VP = h = z); d_cm = 0.125, s_cm = 0.0625, shininess 3.
    let mut state = dark_with([Light::light0()]);
    state.material.diffuse = gray(0.125);
    state.material.specular = gray(0.0625);
    state.material.shininess = 3.0;
    let v = Vec3::new(0.0, 0.0, -3.0);
    let n = Vec3::new(0.0, 0.0, 2.0);
    // |n| = 2: n.VP = 2 -> diffuse 2 * 0.125 = 0.25; n.h = 2 -> 2^3 * 0.0625 = 0.5.
    // Sum 0.75.
    check(&state, v, n, gray(0.75), TOL);
    check_terms(
        &state,
        v,
        n,
        &[Want {
            attenuation: 1.0,
            spot: 1.0,
            gate: 1.0,
            n_dot_vp: 2.0,
            n_dot_h: 2.0,
            ambient: Vec3::ZERO,
            diffuse: Vec3::splat(0.25),
            specular: Vec3::splat(0.5),
        }],
        TOL,
    );
    // GL_NORMALIZE: n becomes z, 0.125 + 1^3 * 0.0625 = 0.1875.
    state.normalize = true;
    check(&state, v, n, gray(0.1875), TOL);
}

#[test]
fn attenuation_and_spot_scale_the_light_ambient_only() {
    // Emission 0.125 and scene ambient 0.25 * a_cm are never scaled:
    // base = 0.125 + 0.25 * (1, 0.5, 0.25) = (0.375, 0.25, 0.1875).
    // The light: at the origin, down -z, cutoff 45, exponent 1, k0 = 2, ambient 1 only.
    // Point (3, 0, -4): t = 0.8 (inside), spot = 0.8, att = 0.5: its ambient is
    // 0.5 * 0.8 * (1, 0.5, 0.25) = (0.4, 0.2, 0.1). Total (0.775, 0.45, 0.2875).
    let mut state = dark_with([Light {
        ambient: gray(1.0),
        position: Vec4::new(0.0, 0.0, 0.0, 1.0),
        spot_cutoff: 45.0,
        spot_exponent: 1.0,
        constant_attenuation: 2.0,
        ..Light::default()
    }]);
    state.light_model.ambient = gray(0.25);
    state.material.ambient = rgb(1.0, 0.5, 0.25);
    state.material.emission = gray(0.125);
    let v = Vec3::new(3.0, 0.0, -4.0);
    check(&state, v, Vec3::Z, rgb(0.775, 0.45, 0.2875), TOL);
    check_terms(
        &state,
        v,
        Vec3::Z,
        &[Want {
            attenuation: 0.5,
            spot: 0.8,
            gate: 1.0,
            // VP = (-0.6, 0, 0.8): n.VP = 0.8; h = (-0.6, 0, 1.8): n.h = sqrt(0.9).
            n_dot_vp: 0.8,
            n_dot_h: 0.9_f32.sqrt(),
            ambient: Vec3::new(0.4, 0.2, 0.1),
            diffuse: Vec3::ZERO,
            specular: Vec3::ZERO,
        }],
        TOL,
    );
    // Point (4, 0, -3): t = 0.6, outside the cone: the light's ambient is gone, the base stays.
    check(
        &state,
        Vec3::new(4.0, 0.0, -3.0),
        Vec3::Z,
        rgb(0.375, 0.25, 0.1875),
        EXACT,
    );
}

#[test]
fn no_term_is_clamped_only_the_sum() {
    // Three lights from +z on d_cm = 1 (alpha 1.5), n = z: diffuse 1, 1 and -1.5.
    let negative = Light {
        diffuse: Vec4::new(-1.5, -1.5, -1.5, 1.0),
        ..Light::light0()
    };
    let mut state = dark_with([Light::light0(), Light::light0(), negative]);
    state.material.diffuse = Vec4::new(1.0, 1.0, 1.0, 1.5);
    let v = Vec3::new(0.0, 0.0, -3.0);
    // 1 + 1 - 1.5 = 0.5, where clamping each term (1 + 1 + 0) or the running sum
    // (1, 1, 0) would not give 0.5. Alpha 1.5 is clamped to 1.
    check(&state, v, Vec3::Z, gray(0.5), EXACT);
    // In the other order the running sum goes negative first: -1.5 + 1 + 1 = 0.5.
    state.lights.rotate_right(1);
    check(&state, v, Vec3::Z, gray(0.5), EXACT);
    // Two white lights: 2, clamped to 1 at the end.
    state.lights.truncate(2);
    state.lights[0] = Light::light0();
    check(&state, v, Vec3::Z, gray(1.0), EXACT);
    // GL_CLAMP_VERTEX_COLOR off: 2, alpha 1.5, and the negative light alone gives -1.5.
    state.clamp_vertex_color = false;
    check(&state, v, Vec3::Z, Vec4::new(2.0, 2.0, 2.0, 1.5), EXACT);
    state.lights = vec![negative];
    check(&state, v, Vec3::Z, Vec4::new(-1.5, -1.5, -1.5, 1.5), EXACT);
}

#[test]
fn alpha_is_the_diffuse_alpha_of_the_face_material() {
    // Every other alpha differs: ambient 0.5, specular 0.75, emission 0.125, the light's
    // diffuse and specular 0. Light 0 from +z, n = z, d_cm = 0.5: color (0.5, 0.5, 0.5, 0.25).
    let mut state = dark_with([Light {
        diffuse: Vec4::new(1.0, 1.0, 1.0, 0.0),
        specular: Vec4::new(1.0, 1.0, 1.0, 0.0),
        ..Light::light0()
    }]);
    state.material = Material {
        ambient: Vec4::new(0.0, 0.0, 0.0, 0.5),
        diffuse: Vec4::new(0.5, 0.5, 0.5, 0.25),
        specular: Vec4::new(0.0, 0.0, 0.0, 0.75),
        emission: Vec4::new(0.0, 0.0, 0.0, 0.125),
        shininess: 0.0,
    };
    // Two-sided, the back material's diffuse alpha 0.625; the back face (-n = -z) is unlit.
    state.light_model.two_side = true;
    state.back_material = Some(Material {
        diffuse: Vec4::new(0.5, 0.5, 0.5, 0.625),
        ..state.material
    });
    check_two_sided(
        &state,
        Vec3::new(0.0, 0.0, -3.0),
        Vec3::Z,
        WHITE,
        Vec4::new(0.5, 0.5, 0.5, 0.25),
        Vec4::new(0.0, 0.0, 0.0, 0.625),
        EXACT,
    );
}

// ---------------------------------------------------------------------------------------
// Color material
// ---------------------------------------------------------------------------------------

/// Scene ambient 0.25; material a = 0.25, d = 0.75, s = 0, e = 0; one light from +z with
/// ambient 0.25, diffuse 0.25, specular 0.5; shininess 0. With n = z, n.VP = n.h = 1.
/// Without color material: 0.25*0.25 + 0.25*0.25 + 0.75*0.25 = 0.3125, alpha 1.
fn color_material_state(mode: Option<ColorMaterialMode>) -> LightingState {
    let mut state = dark_with([Light {
        ambient: gray(0.25),
        diffuse: gray(0.25),
        specular: gray(0.5),
        ..Light::default()
    }]);
    state.light_model.ambient = gray(0.25);
    state.material.ambient = gray(0.25);
    state.material.diffuse = gray(0.75);
    state.color_material = mode.map(|mode| ColorMaterial {
        face: Face::FrontAndBack,
        mode,
    });
    state
}

/// The point's color in the color material tests.
const POINT_COLOR: Vec4 = Vec4::new(0.5, 0.25, 0.125, 0.5);

fn check_color_material(mode: Option<ColorMaterialMode>, want: Vec4) {
    let state = color_material_state(mode);
    let v = Vec3::new(0.0, 0.0, -3.0);
    check_shaded(&state, v, Vec3::Z, POINT_COLOR, single(want), None, EXACT);
}

#[test]
fn color_material_off_ignores_the_point_color() {
    // 0.0625 + 0.0625 + 0.1875 = 0.3125.
    check_color_material(None, gray(0.3125));
}

#[test]
fn color_material_ambient_and_diffuse() {
    // a = d = c: c*0.25 (scene) + c*0.25 (light ambient) + c*0.25 (diffuse) = 0.75 c
    // = (0.375, 0.1875, 0.09375); alpha = c.a = 0.5.
    check_color_material(
        Some(ColorMaterialMode::AmbientAndDiffuse),
        Vec4::new(0.375, 0.1875, 0.09375, 0.5),
    );
}

#[test]
fn color_material_ambient() {
    // a = c: c*0.5 + 0.75*0.25 = (0.25, 0.125, 0.0625) + 0.1875 = (0.4375, 0.3125, 0.25);
    // alpha = material d.a = 1.
    check_color_material(Some(ColorMaterialMode::Ambient), rgb(0.4375, 0.3125, 0.25));
}

#[test]
fn color_material_diffuse() {
    // d = c: 0.25*0.5 + c*0.25 = 0.125 + (0.125, 0.0625, 0.03125)
    // = (0.25, 0.1875, 0.15625); alpha = c.a = 0.5.
    check_color_material(
        Some(ColorMaterialMode::Diffuse),
        Vec4::new(0.25, 0.1875, 0.15625, 0.5),
    );
}

#[test]
fn color_material_emission() {
    // e = c: c + 0.3125 = (0.8125, 0.5625, 0.4375); alpha = material d.a = 1.
    check_color_material(
        Some(ColorMaterialMode::Emission),
        rgb(0.8125, 0.5625, 0.4375),
    );
}

#[test]
fn color_material_specular() {
    // s = c: 0.3125 + 1^0 * c * 0.5 = 0.3125 + (0.25, 0.125, 0.0625)
    // = (0.5625, 0.4375, 0.375); alpha = material d.a = 1.
    check_color_material(
        Some(ColorMaterialMode::Specular),
        rgb(0.5625, 0.4375, 0.375),
    );
}

#[test]
fn color_material_tracks_only_the_chosen_face() {
    // Two-sided; diffuse tracking; d_cm = 0.75 on both faces, nothing else. Light 1 from +z
    // lights the front (n = z), light 2 from -z lights the back (-n = -z), diffuse 1 each.
    // Untracked face: 0.75 * 1 = (0.75, 0.75, 0.75, 1); tracked face: c * 1 = c.
    let mut state = dark_with([
        Light::directional(Vec3::Z, Vec4::ONE),
        Light::directional(-Vec3::Z, Vec4::ONE),
    ]);
    state.light_model.two_side = true;
    state.material.diffuse = gray(0.75);
    let v = Vec3::new(0.0, 0.0, -3.0);
    let untracked = gray(0.75);
    for (face, front, back) in [
        (Face::Back, untracked, POINT_COLOR),
        (Face::Front, POINT_COLOR, untracked),
        (Face::FrontAndBack, POINT_COLOR, POINT_COLOR),
    ] {
        state.color_material = Some(ColorMaterial {
            face,
            mode: ColorMaterialMode::Diffuse,
        });
        check_two_sided(&state, v, Vec3::Z, POINT_COLOR, front, back, EXACT);
    }
}

// ---------------------------------------------------------------------------------------
// Distance saturation
// ---------------------------------------------------------------------------------------

#[test]
fn distance_saturates_far_from_a_positional_light() {
    // Point (0, 0, -1e20): |V|^2 = 1e40 overflows f32. d and d^2 saturate at f32::MAX, so
    // with k2 > 0 (or k1 > 0) att = 1/(1 + MAX) = 1/MAX = 2.9e-39, zero to any tolerance,
    // and the ambient 1 * 1 * att is too. VP (from a vector too long for f32 to square)
    // normalizes to zero: no diffuse, whatever the normal.
    let v = Vec3::new(0.0, 0.0, -1e20);
    for (k1, k2) in [(0.0, 1.0), (1.0, 0.0), (1.0, 1.0)] {
        let mut state = dark_with([Light {
            ambient: gray(1.0),
            linear_attenuation: k1,
            quadratic_attenuation: k2,
            ..Light::point(Vec3::ZERO, Vec4::ONE)
        }]);
        state.material.ambient = gray(1.0);
        state.material.diffuse = gray(1.0);
        check(&state, v, Vec3::Z, gray(0.0), TOL);
        for (path, terms) in terms_paths(&state, v, Vec3::Z, WHITE) {
            let l = &terms.front.lights[0];
            assert!(
                (0.0..=3e-39).contains(&l.attenuation),
                "{path}: attenuation {:e}",
                l.attenuation
            );
            assert_eq!(l.n_dot_vp, 0.0, "{path}: VP must be the zero vector");
        }
    }
    // Without distance attenuation (k0 = 2 only) the ambient stays: 0.5 * 1 * 1, still no
    // diffuse.
    let mut state = dark_with([Light {
        ambient: gray(1.0),
        constant_attenuation: 2.0,
        ..Light::point(Vec3::ZERO, Vec4::ONE)
    }]);
    state.material.ambient = gray(1.0);
    state.material.diffuse = gray(1.0);
    check(&state, v, Vec3::Z, gray(0.5), EXACT);
}

// ---------------------------------------------------------------------------------------
// shade is the clamped sum of terms
// ---------------------------------------------------------------------------------------

/// Adds up one face's terms as the equation says, written out here independently of
/// `FaceTerms::colors`.
fn sum_face(t: &FaceTerms, separate_specular: bool, clamp: bool) -> (FaceColors, Vec4) {
    let mut primary = t.base;
    let mut secondary = Vec3::ZERO;
    for l in &t.lights {
        primary += l.ambient;
        primary += l.diffuse;
        if separate_specular {
            secondary += l.specular;
        } else {
            primary += l.specular;
        }
    }
    let unclamped = primary.extend(t.alpha);
    let clamp01 = |c: Vec4| {
        if clamp {
            c.clamp(Vec4::ZERO, Vec4::ONE)
        } else {
            c
        }
    };
    let primary = clamp01(primary.extend(t.alpha));
    let secondary = clamp01(secondary.extend(0.0));
    let color = clamp01((primary.xyz() + secondary.xyz()).extend(primary.w));
    (
        FaceColors {
            primary,
            secondary,
            color,
        },
        unclamped,
    )
}

#[test]
fn shade_is_the_clamped_sum_of_terms() {
    let mut state = LightingState::default();
    state.light_model.ambient = rgb(0.1, 0.2, 0.3);
    state.light_model.local_viewer = true;
    state.light_model.two_side = true;
    state.material = Material {
        ambient: rgb(0.3, 0.2, 0.1),
        diffuse: Vec4::new(0.9, 0.6, 0.3, 0.8),
        specular: rgb(0.7, 0.8, 0.9),
        emission: rgb(0.05, 0.1, 0.02),
        shininess: 12.0,
    };
    state.back_material = Some(Material {
        ambient: rgb(0.2, 0.2, 0.4),
        diffuse: Vec4::new(0.3, 0.7, 0.5, 0.6),
        specular: rgb(0.5, 0.5, 0.2),
        emission: rgb(0.1, 0.0, 0.0),
        shininess: 3.0,
    });
    state.lights = vec![
        Light {
            ambient: gray(0.1),
            ..Light::directional(Vec3::new(1.0, 2.0, 3.0), Vec4::ONE)
        },
        Light {
            ambient: rgb(0.2, 0.1, 0.3),
            diffuse: rgb(1.5, 1.2, 0.4),
            specular: gray(0.8),
            spot_direction: Vec3::new(-2.0, 1.0, -4.0),
            spot_cutoff: 40.0,
            spot_exponent: 3.0,
            constant_attenuation: 1.0,
            linear_attenuation: 0.1,
            quadratic_attenuation: 0.02,
            ..Light::point(Vec3::new(2.0, -1.0, 1.0), Vec4::ONE)
        },
        Light {
            diffuse: rgb(-0.3, 0.5, 0.5),
            specular: rgb(0.5, 0.5, 1.5),
            constant_attenuation: 0.5,
            ..Light::point(Vec3::new(0.0, 1.0, -6.0), Vec4::ONE)
        },
    ];
    let positions: [Vec3; 8] = core::array::from_fn(|i| {
        let i = i as f32;
        Vec3::new(0.3 * i - 1.0, 0.2 * i - 0.5, -3.0 - 0.1 * i)
    });
    let normals = [
        Vec3::Z,
        -Vec3::Z,
        Vec3::new(0.6, 0.0, 0.8),
        Vec3::new(0.0, -0.8, -0.6),
        Vec3::new(0.3, 0.4, 1.2), // not unit
        Vec3::new(1.0, 2.0, 2.0) / 3.0,
        Vec3::new(-2.0, 1.0, 2.0) / 3.0,
        Vec3::new(0.0, 0.6, -0.8),
    ];
    for color_control in [
        ColorControl::SeparateSpecularColor,
        ColorControl::SingleColor,
    ] {
        state.light_model.color_control = color_control;
        let separate = color_control == ColorControl::SeparateSpecularColor;
        let shader = Shader::new(&state).unwrap();
        let batch = PointBatch::new(Vec3x8::from_vecs(positions), Vec3x8::from_vecs(normals));
        let kernel_colors = shader.shade_batch(&batch);
        let kernel_terms = shader.terms_batch(&batch);
        let mut exceeded_one = false;
        let mut back_specular = false;
        for i in 0..8 {
            let shaded = reference::shade(&state, positions[i], normals[i]);
            let terms = reference::terms(&state, positions[i], normals[i]);
            let kernel = Shaded {
                front: lane_face(&kernel_colors.front, i),
                back: Some(lane_face(&kernel_colors.back, i)),
            };
            for (path, terms, shaded) in [
                ("reference", &terms, &shaded),
                ("kernel", &kernel_terms[i], &kernel),
            ] {
                let back_terms = terms.back.as_ref().expect("two-sided");
                for (face, t, got) in [
                    ("front", &terms.front, &shaded.front),
                    ("back", back_terms, shaded.back.as_ref().expect("two-sided")),
                ] {
                    let (want, unclamped) = sum_face(t, separate, true);
                    exceeded_one |= unclamped.xyz().max_element() > 1.0;
                    back_specular |=
                        face == "back" && t.lights.iter().any(|l| l.specular != Vec3::ZERO);
                    check_face(&format!("{path} lane {i} {face}"), got, &want, TOL);
                }
            }
        }
        // The points are chosen so that the clamp and the back face's specular matter.
        assert!(exceeded_one, "no sum above 1: the clamp is not exercised");
        assert!(back_specular, "no back-face specular");
    }
}
