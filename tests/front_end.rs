//! The vertex front end (`gl_lighting::transform`): light placement, the normal matrix and
//! `GL_RESCALE_NORMAL`, setup errors, the object-space drivers at every tail length, and
//! property tests of the SIMD front end against the scalar one: eye-space and clip
//! coordinates to 4 ulps, colors by the crate's comparison rules (`gl_lighting::verify`).

mod common;

use common::{close_abs3, close_abs4};
use gl_lighting::transform::{
    EyeVertex, SINGULAR_LIMIT, Transform, TransformError, TransformState, VertexOutputs,
    reference_shade, reference_vertex,
};
use gl_lighting::{
    AosPoints, ColorControl, ColorMaterial, ColorMaterialMode, ColorOutput, Face, Light,
    LightModel, LightingState, Material, Outputs, ShadeError, Shader, SoaColorsMut, Vertex, verify,
};
use glam::camera::rh::{proj::opengl::perspective, view::look_at_mat4};
use glam::{Mat3, Mat4, Quat, Vec3, Vec3A, Vec4};
use proptest::prelude::*;

fn transform(modelview: Mat4) -> Transform {
    Transform::new(&TransformState {
        modelview,
        ..TransformState::default()
    })
    .expect("valid modelview")
}

/// A white light with no ambient, on an unlit-ambient scene with a white diffuse material,
/// so that a color is exactly n⊙VP (times attenuation and spot).
fn diffuse_only(lights: impl IntoIterator<Item = Light>) -> LightingState {
    let mut s = LightingState::with_lights(lights);
    s.light_model.ambient = Vec4::ZERO;
    s.material = Material {
        ambient: Vec4::ZERO,
        diffuse: Vec4::ONE,
        ..Material::default()
    };
    s
}

// ---------------------------------------------------------------------------------------
// Light placement: glLight transforms a position (4x4, w included) and a spot direction
// (upper 3x3) by the modelview current at the call, and lighting uses the result as stored
// ---------------------------------------------------------------------------------------

/// gluLookAt(eye = (4, 0, 3), center = 0, up = +y), worked by hand:
/// f = normalize(center - eye) = (-0.8, 0, -0.6); s = f × up = (0.6, 0, -0.8);
/// u = s × f = (0, 1, 0). Eye coordinates of a world point p are
/// (s·(p - e), u·(p - e), -f·(p - e)) with -f = (0.8, 0, 0.6).
fn look_at_4_0_3() -> Mat4 {
    look_at_mat4(Vec3::new(4.0, 0.0, 3.0), Vec3::ZERO, Vec3::Y)
}

#[test]
fn light_placed_after_look_at_is_the_hand_computed_eye_light() {
    let view = look_at_4_0_3();
    // Positional light at world (4, 2, -3): p - e = (0, 2, -6),
    // x = 0.6*0 + (-0.8)(-6) = 4.8, y = 2, z = 0.8*0 + 0.6*(-6) = -3.6.
    let mut light = Light::light0();
    light.set_position(Vec4::new(4.0, 2.0, -3.0, 1.0), &view);
    close_abs4(
        "w = 1",
        light.position,
        Vec4::new(4.8, 2.0, -3.6, 1.0),
        2e-6,
    );
    // The same point written with w = 2: the full 4x4 scales the translation by w, giving
    // 2 * (4.8, 2, -3.6, 1).
    light.set_position(Vec4::new(8.0, 4.0, -6.0, 2.0), &view);
    close_abs4(
        "w = 2",
        light.position,
        Vec4::new(9.6, 4.0, -7.2, 2.0),
        4e-6,
    );
    // Directional light from world (4, 0, 3), i.e. from behind the camera: no translation,
    // x = 0.6*4 - 0.8*3 = 0, z = 0.8*4 + 0.6*3 = 5, w stays 0.
    light.set_position(Vec4::new(4.0, 0.0, 3.0, 0.0), &view);
    close_abs4("w = 0", light.position, Vec4::new(0.0, 0.0, 5.0, 0.0), 2e-6);
    assert_eq!(light.position.w, 0.0);
    // Spot direction (-4, -2, 3), rotation only: x = 0.6*(-4) + (-0.8)*3 = -4.8, y = -2,
    // z = 0.8*(-4) + 0.6*3 = -1.4 (length sqrt(29) either way).
    light.set_spot_direction(Vec3::new(-4.0, -2.0, 3.0), &view);
    close_abs3(
        "spot",
        light.spot_direction,
        Vec3::new(-4.8, -2.0, -1.4),
        2e-6,
    );
}

#[test]
fn placed_light_lights_a_world_space_vertex_as_in_world_coordinates() {
    // World vertex at the origin with normal +y, lit by a light at world (4, 2, -3) whose
    // spot (cutoff 10°, exponent 2) points from the light at the origin, all through the
    // look-at above. Diffuse is rotation-invariant: n·VP = (0, 1, 0)·(4, 2, -3)/sqrt(29)
    // = 2/sqrt(29) = 0.371390676; t = (-VP)·ŝ = 1, so spot = 1.
    let view = look_at_4_0_3();
    let light = Light {
        position: Vec4::new(4.0, 2.0, -3.0, 1.0),
        spot_direction: Vec3::new(-4.0, -2.0, 3.0),
        spot_cutoff: 10.0,
        spot_exponent: 2.0,
        ..Light::light0()
    }
    .placed(&view);
    let shader = Shader::new(&diffuse_only([light])).unwrap();
    let mut colors = [Vec4::ZERO; 1];
    shader
        .shade_object_aos(&transform(view), &[Vec3::ZERO], &[Vec3::Y], &mut colors)
        .unwrap();
    let expected = 2.0 / 29f32.sqrt();
    assert!((2.0 / 29f64.sqrt() - 0.371_390_676).abs() < 1e-9);
    close_abs4(
        "lit",
        colors[0],
        Vec4::new(expected, expected, expected, 1.0),
        2e-6,
    );

    // Placed without the view (the classic bug: glLightfv before gluLookAt), the same
    // world numbers are taken as eye coordinates and the spot misses the vertex.
    let unplaced = Light {
        position: Vec4::new(4.0, 2.0, -3.0, 1.0),
        spot_direction: Vec3::new(-4.0, -2.0, 3.0),
        spot_cutoff: 10.0,
        spot_exponent: 2.0,
        ..Light::light0()
    };
    let shader = Shader::new(&diffuse_only([unplaced])).unwrap();
    shader
        .shade_object_aos(&transform(view), &[Vec3::ZERO], &[Vec3::Y], &mut colors)
        .unwrap();
    assert_eq!(colors[0], Vec4::new(0.0, 0.0, 0.0, 1.0));
}

#[test]
fn spot_direction_uses_the_matrix_itself_not_its_inverse_transpose() {
    // Under scale (2, 1, 1), (1, 1, 0) becomes (2, 1, 0); the inverse-transpose would give
    // (0.5, 1, 0). The translation does not apply to a direction.
    let mv = Mat4::from_translation(Vec3::new(1.0, 2.0, 3.0))
        * Mat4::from_scale(Vec3::new(2.0, 1.0, 1.0));
    let mut light = Light::default();
    light.set_spot_direction(Vec3::new(1.0, 1.0, 0.0), &mv);
    assert_eq!(light.spot_direction, Vec3::new(2.0, 1.0, 0.0));
    // Position (1, 1, 1, 2): linear part (2, 1, 1) plus w times the translation (2, 4, 6).
    light.set_position(Vec4::new(1.0, 1.0, 1.0, 2.0), &mv);
    assert_eq!(light.position, Vec4::new(4.0, 5.0, 7.0, 2.0));
    // The default light, directional along (0, 0, 1, 0) with spot (0, 0, -1), keeps both:
    // w = 0 drops the translation and S(2, 1, 1) leaves the z axis alone.
    let placed = Light::light0().placed(&mv);
    assert_eq!(placed.position, Vec4::new(0.0, 0.0, 1.0, 0.0));
    assert_eq!(placed.spot_direction, Vec3::new(0.0, 0.0, -1.0));
}

// ---------------------------------------------------------------------------------------
// Normals: the inverse-transpose, GL_RESCALE_NORMAL, GL_NORMALIZE
// ---------------------------------------------------------------------------------------

/// Shades one object-space vertex and returns (color, eye normal).
fn shade_one(shader: &Shader, t: &Transform, p: Vec3, n: Vec3) -> (Vec4, Vec3) {
    let mut color = [Vec4::ZERO; 1];
    let mut normal = [Vec3::ZERO; 1];
    shader
        .shade_front_end(
            t,
            &AosPoints {
                position: &[p],
                normal: &[n],
                color: None,
            },
            &mut color[..],
            &mut VertexOutputs {
                eye_normal: Some(&mut normal),
                ..VertexOutputs::default()
            },
        )
        .unwrap();
    (color[0], normal[0])
}

#[test]
fn rescale_normal_with_uniform_scale_2_gives_unit_normals() {
    // MV = T(0, 0, -5) Rz(90°) S(2): M = 2 Rz, M^-T = Rz / 2, so the object normal +x
    // becomes (0, 0.5, 0). The third row of M^-1 = Rz^T / 2 has length 1/2: k = 2, and the
    // rescaled normal is (0, 1, 0). A directional light from +y then gives n.VP = 1 (color =
    // white diffuse 1) with rescaling and 0.5 without.
    let mv = Mat4::from_translation(Vec3::new(0.0, 0.0, -5.0))
        * Mat4::from_rotation_z(core::f32::consts::FRAC_PI_2)
        * Mat4::from_scale(Vec3::splat(2.0));
    let shader = Shader::new(&diffuse_only([Light::directional(Vec3::Y, Vec4::ONE)])).unwrap();
    let off = transform(mv);
    let on = Transform::new(&TransformState {
        modelview: mv,
        rescale_normal: true,
        ..TransformState::default()
    })
    .unwrap();
    assert_eq!(on.rescale_factor(), 2.0);

    let (color, normal) = shade_one(&shader, &on, Vec3::new(1.0, 2.0, 3.0), Vec3::X);
    assert!((normal.length() - 1.0).abs() <= 2e-7, "{normal}");
    close_abs3("rescaled", normal, Vec3::Y, 2e-7);
    close_abs4("rescaled color", color, Vec4::ONE, 1e-6);

    let (color, normal) = shade_one(&shader, &off, Vec3::new(1.0, 2.0, 3.0), Vec3::X);
    close_abs3("plain", normal, Vec3::new(0.0, 0.5, 0.0), 1e-7);
    close_abs4("plain color", color, Vec4::new(0.5, 0.5, 0.5, 1.0), 1e-6);

    // Random unit normals stay unit under rescaling (uniform scale 2 and a rotation).
    for n in [
        Vec3::new(0.6, 0.0, 0.8),
        Vec3::new(-0.48, 0.6, 0.64),
        Vec3::new(0.0, -1.0, 0.0),
    ] {
        let (_, normal) = shade_one(&shader, &on, Vec3::ZERO, n);
        assert!((normal.length() - 1.0).abs() <= 3e-7, "{n} -> {normal}");
    }
}

#[test]
fn rescale_factor_comes_from_the_third_row_of_the_inverse() {
    // MV = S(1, 1, 4): M^-1 = diag(1, 1, 1/4), third row (0, 0, 1/4), k = 4 (the first row
    // would give 1). k is a single number, exact only for uniform scale: the normal +z
    // becomes (0, 0, 1/4) * 4 = +z, but +x becomes (1, 0, 0) * 4 = (4, 0, 0).
    let state = TransformState {
        modelview: Mat4::from_scale(Vec3::new(1.0, 1.0, 4.0)),
        rescale_normal: true,
        ..TransformState::default()
    };
    let t = Transform::new(&state).unwrap();
    assert_eq!(t.rescale_factor(), 4.0);
    assert_eq!(
        t.normal_matrix(),
        Mat3::from_diagonal(Vec3::new(1.0, 1.0, 0.25))
    );
    let shader = Shader::new(&diffuse_only([Light::directional(Vec3::Z, Vec4::ONE)])).unwrap();
    assert_eq!(shade_one(&shader, &t, Vec3::ZERO, Vec3::Z).1, Vec3::Z);
    assert_eq!(
        shade_one(&shader, &t, Vec3::ZERO, Vec3::X).1,
        Vec3::new(4.0, 0.0, 0.0)
    );
    assert_eq!(
        reference_vertex(&state, false, Vec3::ZERO, Vec3::X).normal,
        Vec3::new(4.0, 0.0, 0.0)
    );
}

#[test]
fn normalize_overrides_rescale_normal() {
    // Same S(1, 1, 4) with GL_NORMALIZE on as well: +x now comes out unit, (1, 0, 0), and a
    // normal (1, 0, 1) becomes normalize((1, 0, 1/4)) = (4, 0, 1)/sqrt(17).
    let state = TransformState {
        modelview: Mat4::from_scale(Vec3::new(1.0, 1.0, 4.0)),
        rescale_normal: true,
        ..TransformState::default()
    };
    let t = Transform::new(&state).unwrap();
    let mut lighting = diffuse_only([Light::directional(Vec3::X, Vec4::ONE)]);
    lighting.normalize = true;
    let shader = Shader::new(&lighting).unwrap();
    let (color, n) = shade_one(&shader, &t, Vec3::ZERO, Vec3::X);
    close_abs3("x", n, Vec3::X, 2e-7);
    close_abs4("x color", color, Vec4::ONE, 1e-6);
    let (color, n) = shade_one(&shader, &t, Vec3::ZERO, Vec3::new(1.0, 0.0, 1.0));
    let expected = Vec3::new(4.0, 0.0, 1.0) / 17f32.sqrt();
    close_abs3("(1, 0, 1)", n, expected, 2e-7);
    // n.VP with VP = +x: 4/sqrt(17) = 0.970142500.
    close_abs4(
        "color",
        color,
        Vec4::new(0.970_142_5, 0.970_142_5, 0.970_142_5, 1.0),
        1e-6,
    );
    let r = reference_vertex(&state, true, Vec3::ZERO, Vec3::new(1.0, 0.0, 1.0));
    close_abs3("reference", r.normal, expected, 2e-7);
}

#[test]
fn normals_use_the_inverse_transpose() {
    // MV = S(2, 1, 1): a surface x + y = const has object normal (1, 1, 0); scaled, it is
    // x/2 + y = const with normal (1/2, 1, 0) = M^-T (1, 1, 0). The plain M would give
    // (2, 1, 0).
    let t = transform(Mat4::from_scale(Vec3::new(2.0, 1.0, 1.0)));
    let shader = Shader::new(&diffuse_only([Light::directional(Vec3::Y, Vec4::ONE)])).unwrap();
    let (color, n) = shade_one(&shader, &t, Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0));
    assert_eq!(n, Vec3::new(0.5, 1.0, 0.0));
    // Not normalized (GL_NORMALIZE off): n.VP = 1.
    close_abs4("color", color, Vec4::ONE, 1e-6);
    // A mirroring modelview (det < 0) flips the normal with the geometry: S(-1, 1, 1) maps
    // the object normal +x to -x.
    let t = transform(Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0)));
    assert_eq!(shade_one(&shader, &t, Vec3::ZERO, Vec3::X).1, -Vec3::X);
}

// ---------------------------------------------------------------------------------------
// Setup errors
// ---------------------------------------------------------------------------------------

fn rejected(state: TransformState) -> TransformError {
    Transform::new(&state).expect_err("must be rejected")
}

#[test]
fn singular_modelview_is_an_error() {
    let e = rejected(TransformState {
        modelview: Mat4::from_scale(Vec3::new(1.0, 0.0, 1.0)),
        ..TransformState::default()
    });
    assert_eq!(
        e,
        TransformError::Singular {
            determinant: 0.0,
            relative: 0.0
        }
    );
    assert_eq!(
        e.to_string(),
        "modelview: the upper 3x3 is singular (determinant 0e0, |det| / (|c0| |c1| |c2|) = \
         0e0 <= 2^-20), so normals have no inverse-transpose"
    );
    // Nonzero columns that are coplanar: c2 = c0 + c1. The f64 determinant of these exact
    // small integers is exactly 0.
    let coplanar = Mat3::from_cols(
        Vec3::new(1.0, 2.0, 3.0),
        Vec3::new(-2.0, 0.5, 1.0),
        Vec3::new(-1.0, 2.5, 4.0),
    );
    assert!(matches!(
        rejected(TransformState {
            modelview: Mat4::from_mat3(coplanar),
            ..TransformState::default()
        }),
        TransformError::Singular { relative, .. } if relative <= SINGULAR_LIMIT
    ));
    // The light-placement and drivers never see such a transform; the error is a value.
    let e: Box<dyn std::error::Error> = Box::new(e);
    assert!(
        e.to_string()
            .starts_with("modelview: the upper 3x3 is singular")
    );
}

#[test]
fn non_finite_entries_are_errors_naming_the_entry() {
    let mut m = Mat4::IDENTITY;
    m.w_axis.y = f32::INFINITY;
    let e = rejected(TransformState {
        modelview: m,
        ..TransformState::default()
    });
    assert_eq!(
        e,
        TransformError::NotFinite {
            matrix: "modelview",
            column: 3,
            row: 1,
            value: f32::INFINITY
        }
    );
    assert_eq!(
        e.to_string(),
        "modelview.col(3)[1]: inf is not a finite number"
    );

    let mut p = Mat4::IDENTITY;
    p.z_axis.w = f32::NAN;
    let e = rejected(TransformState {
        projection: p,
        ..TransformState::default()
    });
    assert_eq!(
        e.to_string(),
        "projection.col(2)[3]: NaN is not a finite number"
    );
    // NaN in the upper 3x3 is reported as not finite, not as singular.
    let mut m = Mat4::IDENTITY;
    m.x_axis.x = f32::NAN;
    assert!(matches!(
        rejected(TransformState {
            modelview: m,
            ..TransformState::default()
        }),
        TransformError::NotFinite {
            column: 0,
            row: 0,
            ..
        }
    ));
}

#[test]
fn a_normal_matrix_that_overflows_is_an_error() {
    // S(1e-39, 1, 1) is well shaped (orthogonal axes, relative determinant 1) but its
    // inverse has the entry 1e39 > f32::MAX = 3.4e38.
    let e = rejected(TransformState {
        modelview: Mat4::from_scale(Vec3::new(1e-39, 1.0, 1.0)),
        ..TransformState::default()
    });
    match e {
        TransformError::NormalMatrixOverflow { value } => {
            assert!((value / 1e39 - 1.0).abs() < 1e-3, "{value}")
        }
        e => panic!("{e}"),
    }
    // Uniform scale 1e-10 is fine: M^-T = 1e10 I, and with rescaling k = 1e-10 folds it
    // back to I.
    let t = Transform::new(&TransformState {
        modelview: Mat4::from_scale(Vec3::splat(1e-10)),
        rescale_normal: true,
        ..TransformState::default()
    })
    .unwrap();
    assert!((t.rescale_factor() / 1e-10 - 1.0).abs() < 1e-6);
    let shader = Shader::new(&diffuse_only([Light::directional(Vec3::Z, Vec4::ONE)])).unwrap();
    close_abs3(
        "unit",
        shade_one(&shader, &t, Vec3::ZERO, Vec3::Z).1,
        Vec3::Z,
        2e-7,
    );
}

#[test]
fn finite_input_that_overflows_never_gives_nan() {
    // Columns (1e30, 1e30, 0) and (-1e30, 1e30, 0): the point (1e10, 1e10, 0) gives the
    // products ±1e40 = ±inf in x, whose sum is NaN, and +inf in y. The front end saturates
    // to ±f32::MAX, so every output is finite.
    let m = Mat4::from_cols(
        Vec4::new(1e30, 1e30, 0.0, 0.0),
        Vec4::new(-1e30, 1e30, 0.0, 0.0),
        Vec4::new(0.0, 0.0, 1e30, 0.0),
        Vec4::W,
    );
    let t = Transform::new(&TransformState {
        modelview: m,
        projection: perspective(1.0, 1.5, 0.1, 100.0),
        rescale_normal: false,
    })
    .unwrap();
    let mut lighting = LightingState::with_lights([
        Light::point(Vec3::new(1.0, 2.0, -3.0), Vec4::ONE),
        Light {
            spot_cutoff: 30.0,
            linear_attenuation: 0.5,
            ..Light::point(Vec3::ZERO, Vec4::ONE)
        },
    ]);
    lighting.light_model.local_viewer = true;
    lighting.material.specular = Vec4::ONE;
    lighting.material.shininess = 10.0;
    for normalize in [false, true] {
        lighting.normalize = normalize;
        let shader = Shader::new(&lighting).unwrap();
        let p = [
            Vec3::new(1e10, 1e10, 0.0),
            Vec3::splat(3e38),
            Vec3::new(-3e38, 3e38, 1.0),
        ];
        let n = [Vec3::new(1e10, 1e10, 0.0), Vec3::splat(3e38), Vec3::Z];
        let (mut colors, mut clip, mut eye, mut normal) = (
            [Vec4::ZERO; 3],
            [Vec4::ZERO; 3],
            [Vec3::ZERO; 3],
            [Vec3::ZERO; 3],
        );
        shader
            .shade_front_end(
                &t,
                &AosPoints {
                    position: &p,
                    normal: &n,
                    color: None,
                },
                &mut colors[..],
                &mut VertexOutputs {
                    clip: Some(&mut clip),
                    eye_position: Some(&mut eye),
                    eye_normal: Some(&mut normal),
                },
            )
            .unwrap();
        assert!(colors.iter().all(|c| c.is_finite()), "{colors:?}");
        assert!(clip.iter().all(|c| c.is_finite()), "{clip:?}");
        assert!(
            eye.iter().chain(&normal).all(|v| v.is_finite()),
            "{eye:?} {normal:?}"
        );
        assert_eq!(eye[0].y, f32::MAX);
    }
}

fn nan3(v: Vec3) -> bool {
    v.to_array().iter().all(|x| x.is_nan())
}

fn nan4(v: Vec4) -> bool {
    v.to_array().iter().all(|x| x.is_nan())
}

/// Makes a point's position or normal non-finite.
type Spoil = fn(&mut Vec3, &mut Vec3);

#[test]
fn non_finite_object_input_is_nan_and_leaves_its_neighbours_alone() {
    // Saturation would make ±f32::MAX of these (NaN to -f32::MAX), and light them as
    // finite points: the rule is instead that of eye space, NaN in every output. A group
    // with a bad point takes the front end's saturating path and the same group without
    // it the unsaturated one, so the bitwise neighbours hold the two paths to one result.
    let (p, n, _) = scatter(37);
    let bad: [(usize, Spoil); 4] = [
        (3, |p, _| p.x = f32::NAN),
        (12, |_, n| n.y = f32::INFINITY),
        (20, |p, _| p.z = f32::NEG_INFINITY),
        (36, |p, n| (p.y, n.z) = (f32::NAN, f32::NAN)),
    ];
    let (mut p_bad, mut n_bad) = (p.clone(), n.clone());
    for (i, spoil) in bad {
        spoil(&mut p_bad[i], &mut n_bad[i]);
    }
    let t = busy_transform();
    let points = |p: &[Vec3], n: &[Vec3]| -> Vec<(Vec3, Vec3, Vec4)> {
        p.iter().zip(n).map(|(&p, &n)| (p, n, Vec4::ONE)).collect()
    };
    let (good_points, bad_points) = (points(&p, &n), points(&p_bad, &n_bad));
    let bits3 = |v: Vec3| v.to_array().map(f32::to_bits);
    for normalize in [false, true] {
        let mut state = busy_state();
        state.normalize = normalize;
        for shader in common::shaders(&state) {
            let good = run_front_end(&shader, &t, &good_points);
            let spoilt = run_front_end(&shader, &t, &bad_points);
            let b = shader.backend();
            for i in 0..37 {
                if bad.iter().any(|&(k, _)| k == i) {
                    for (o, colors) in ColorOutput::ALL.iter().zip(&spoilt.colors) {
                        assert!(nan4(colors[i]), "{b:?} {o:?} {i}: {:?}", colors[i]);
                    }
                    assert!(nan4(spoilt.clip[i]), "{b:?} clip {i}: {:?}", spoilt.clip[i]);
                    assert!(nan3(spoilt.eye[i]), "{b:?} eye {i}: {:?}", spoilt.eye[i]);
                    assert!(
                        nan3(spoilt.normal[i]),
                        "{b:?} normal {i}: {:?}",
                        spoilt.normal[i]
                    );
                } else {
                    // Bitwise: the neighbours of a bad point are shaded as without it.
                    for (colors, expected) in spoilt.colors.iter().zip(&good.colors) {
                        assert_eq!(common::bits(&colors[i..=i]), common::bits(&expected[i..=i]));
                    }
                    assert_eq!(
                        common::bits(&spoilt.clip[i..=i]),
                        common::bits(&good.clip[i..=i])
                    );
                    assert_eq!(bits3(spoilt.eye[i]), bits3(good.eye[i]));
                    assert_eq!(bits3(spoilt.normal[i]), bits3(good.normal[i]));
                }
            }
        }
        // The scalar definition says the same.
        for (i, _) in bad {
            let v = reference_vertex(t.state(), normalize, p_bad[i], n_bad[i]);
            assert!(nan3(v.position) && nan3(v.normal) && nan4(v.clip));
            let c = reference_shade(&state, t.state(), p_bad[i], n_bad[i], Vec4::ONE);
            for face in [c.front, c.back.unwrap()] {
                assert!(nan4(face.color), "reference color {i}: {:?}", face.color);
            }
        }
    }
}

#[test]
fn batch_transforms_follow_the_non_finite_rule() {
    // Lane 2 has a NaN position, lane 5 an infinite normal, lane 7 a position that
    // overflows (saturated, finite); the others are ordinary points.
    let t = busy_transform();
    let points: [gl_lighting::Point; 8] = core::array::from_fn(|i| gl_lighting::Point {
        position: match i {
            2 => Vec3::new(f32::NAN, 0.0, 0.0),
            7 => Vec3::splat(3e38),
            _ => Vec3::new(i as f32, 1.0, -2.0),
        },
        normal: if i == 5 {
            Vec3::new(0.0, f32::INFINITY, 0.0)
        } else {
            Vec3::Z
        },
        color: Vec4::ONE,
    });
    let batch = gl_lighting::PointBatch::from(points);
    let eye = t.eye_coordinates(&batch);
    let clip = t.clip_coordinates(&batch.position);
    for i in 0..8 {
        let (position, normal) = (eye.position.lane(i), eye.normal.lane(i));
        let clip = Vec4::from_array(clip.map(|c| c.as_array()[i]));
        match i {
            2 => assert!(nan3(position) && nan3(normal) && nan4(clip), "lane 2"),
            // Only the normal is bad: the clip coordinates depend on the position alone.
            5 => assert!(nan3(position) && nan3(normal) && clip.is_finite(), "lane 5"),
            _ => assert!(
                position.is_finite() && normal.is_finite() && clip.is_finite(),
                "lane {i}"
            ),
        }
    }
    assert!(eye.position.lane(7).abs().max_element() == f32::MAX);
}

// ---------------------------------------------------------------------------------------
// Drivers: identity, tails, lengths, outputs
// ---------------------------------------------------------------------------------------

/// A deterministic scatter of points and normals (no two alike) for the driver tests.
fn scatter(n: usize) -> (Vec<Vec3>, Vec<Vec3>, Vec<Vec4>) {
    let f = |i: usize, k: f32| ((i as f32 + 1.0) * k).sin();
    let p = (0..n)
        .map(|i| Vec3::new(3.0 * f(i, 0.7), 3.0 * f(i, 1.3), -6.0 + 3.0 * f(i, 2.9)))
        .collect();
    let nrm = (0..n)
        .map(|i| Vec3::new(f(i, 0.37), f(i, 0.91), 1.2 + f(i, 1.7)).normalize())
        .collect();
    let c = (0..n)
        .map(|i| {
            Vec4::new(
                f(i, 0.5).abs(),
                f(i, 0.8).abs(),
                f(i, 1.1).abs(),
                0.5 + 0.5 * f(i, 0.3).abs(),
            )
        })
        .collect();
    (p, nrm, c)
}

/// A state that uses every kernel path: positional spot with attenuation, directional,
/// local viewer, two-sided, separate specular.
fn busy_state() -> LightingState {
    let mut s = LightingState::with_lights([
        Light {
            position: Vec4::new(2.0, 3.0, 1.0, 1.0),
            spot_direction: Vec3::new(-0.3, -0.5, -1.0),
            spot_cutoff: 60.0,
            spot_exponent: 3.0,
            linear_attenuation: 0.05,
            quadratic_attenuation: 0.01,
            ambient: Vec4::new(0.1, 0.1, 0.1, 1.0),
            ..Light::light0()
        },
        Light {
            diffuse: Vec4::new(0.3, 0.5, 0.9, 1.0),
            specular: Vec4::new(0.5, 0.5, 0.5, 1.0),
            ..Light::directional(Vec3::new(-1.0, 0.5, 0.8), Vec4::ONE)
        },
    ]);
    s.light_model = LightModel {
        local_viewer: true,
        two_side: true,
        color_control: ColorControl::SeparateSpecularColor,
        ..LightModel::default()
    };
    s.material.specular = Vec4::new(0.9, 0.9, 0.9, 1.0);
    s.material.shininess = 20.0;
    s.back_material = Some(Material {
        diffuse: Vec4::new(0.2, 0.7, 0.3, 0.5),
        ..Material::default()
    });
    s
}

fn busy_transform() -> Transform {
    let mv = Mat4::from_translation(Vec3::new(0.5, -0.25, -1.0))
        * Mat4::from_quat(Quat::from_axis_angle(
            Vec3::new(1.0, 2.0, 3.0).normalize(),
            0.7,
        ))
        * Mat4::from_scale(Vec3::new(1.5, 0.75, -1.25));
    Transform::new(&TransformState {
        modelview: mv,
        projection: perspective(1.0, 1.25, 0.5, 50.0),
        rescale_normal: false,
    })
    .unwrap()
}

#[test]
fn identity_transform_is_bit_for_bit_the_eye_space_driver() {
    // MV = I: x*1 + 0, then + y*0 and + z*0, are exact, and so is the identity normal
    // matrix, so the object-space path feeds the kernel exactly the eye-space input.
    let shader = Shader::new(&busy_state()).unwrap();
    let t = Transform::new(&TransformState::default()).unwrap();
    let (p, n, _) = scatter(29);
    let (mut eye, mut object) = (vec![Vec4::ZERO; 29], vec![Vec4::ZERO; 29]);
    shader.shade_aos(&p, &n, &mut eye).unwrap();
    shader.shade_object_aos(&t, &p, &n, &mut object).unwrap();
    assert_eq!(eye, object);
}

/// Runs the full front end on `p`, `n`, `c` repeated 8 times (one full batch) and returns
/// point 0's color, clip position, eye position and eye normal: what a driver must store
/// for that point wherever it sits in its input.
fn full_batch(
    shader: &Shader,
    t: &Transform,
    p: Vec3,
    n: Vec3,
    c: Vec4,
) -> (Vec4, Vec4, Vec3, Vec3) {
    let (mut colors, mut clip, mut eye, mut normal) = (
        [Vec4::ZERO; 8],
        [Vec4::ZERO; 8],
        [Vec3::ZERO; 8],
        [Vec3::ZERO; 8],
    );
    shader
        .shade_front_end(
            t,
            &AosPoints {
                position: &[p; 8],
                normal: &[n; 8],
                color: Some(&[c; 8]),
            },
            &mut colors[..],
            &mut VertexOutputs {
                clip: Some(&mut clip),
                eye_position: Some(&mut eye),
                eye_normal: Some(&mut normal),
            },
        )
        .unwrap();
    (colors[0], clip[0], eye[0], normal[0])
}

#[test]
fn object_space_drivers_handle_every_tail_length() {
    for normalize in [false, true] {
        tails(normalize);
    }
}

fn tails(normalize: bool) {
    let mut state = busy_state();
    state.normalize = normalize;
    state.color_material = Some(ColorMaterial {
        face: Face::Front,
        mode: ColorMaterialMode::AmbientAndDiffuse,
    });
    let shader = Shader::new(&state).unwrap();
    let t = busy_transform();
    for len in 0..=17 {
        let (p, n, c) = scatter(len);
        let vertices: Vec<Vertex> = p
            .iter()
            .zip(&n)
            .map(|(p, n)| Vertex {
                position: p.to_array(),
                normal: n.to_array(),
            })
            .collect();
        let soa = |v: &[Vec3], k: usize| v.iter().map(|v| v[k]).collect::<Vec<f32>>();
        let (px, py, pz) = (soa(&p, 0), soa(&p, 1), soa(&p, 2));
        let (nx, ny, nz) = (soa(&n, 0), soa(&n, 1), soa(&n, 2));

        // Colorless drivers (color material then tracks white).
        let mut aos = vec![Vec4::ZERO; len];
        shader.shade_object_aos(&t, &p, &n, &mut aos).unwrap();
        let (pa, na): (Vec<Vec3A>, Vec<Vec3A>) = p
            .iter()
            .zip(&n)
            .map(|(&p, &n)| (Vec3A::from(p), Vec3A::from(n)))
            .unzip();
        let mut aligned = vec![Vec4::ZERO; len];
        shader.shade_object_aos(&t, &pa, &na, &mut aligned).unwrap();
        let mut from_vertices = vec![Vec4::ZERO; len];
        shader
            .shade_object_vertices(&t, &vertices, &mut from_vertices)
            .unwrap();
        let (mut r, mut g, mut b, mut a) = (
            vec![0.0; len],
            vec![0.0; len],
            vec![0.0; len],
            vec![0.0; len],
        );
        shader
            .shade_object_soa(
                &t,
                [&px, &py, &pz],
                [&nx, &ny, &nz],
                &mut SoaColorsMut {
                    r: &mut r,
                    g: &mut g,
                    b: &mut b,
                    a: &mut a,
                },
            )
            .unwrap();
        // The front end with colors and every extra output.
        let (mut colored, mut clip, mut eye, mut normal) = (
            vec![Vec4::ZERO; len],
            vec![Vec4::ZERO; len],
            vec![Vec3::ZERO; len],
            vec![Vec3::ZERO; len],
        );
        shader
            .shade_front_end(
                &t,
                &AosPoints {
                    position: &p,
                    normal: &n,
                    color: Some(&c),
                },
                &mut colored[..],
                &mut VertexOutputs {
                    clip: Some(&mut clip),
                    eye_position: Some(&mut eye),
                    eye_normal: Some(&mut normal),
                },
            )
            .unwrap();

        for i in 0..len {
            let white = full_batch(&shader, &t, p[i], n[i], Vec4::ONE);
            let tinted = full_batch(&shader, &t, p[i], n[i], c[i]);
            let at = format!("normalize {normalize}, len {len}, point {i}");
            assert_eq!(aos[i], white.0, "aos {at}");
            assert_eq!(aligned[i], white.0, "aos Vec3A {at}");
            assert_eq!(from_vertices[i], white.0, "vertices {at}");
            assert_eq!(Vec4::new(r[i], g[i], b[i], a[i]), white.0, "soa {at}");
            assert_eq!(colored[i], tinted.0, "front end {at}");
            assert_eq!(clip[i], tinted.1, "clip {at}");
            assert_eq!(eye[i], tinted.2, "eye {at}");
            assert_eq!(normal[i], tinted.3, "normal {at}");
            // And the scalar front end agrees (a tolerance, not bits: different arithmetic).
            let expected = reference_shade(&state, t.state(), p[i], n[i], c[i])
                .front
                .color;
            close_abs4(&at, colored[i], expected, 2e-5);
        }
    }
}

#[test]
fn mismatched_lengths_are_errors_before_anything_is_written() {
    let shader = Shader::new(&busy_state()).unwrap();
    let t = busy_transform();
    let (p, n, _) = scatter(9);
    let mut out = vec![Vec4::splat(7.0); 9];
    assert_eq!(
        shader.shade_object_aos(&t, &p, &n[..8], &mut out),
        Err(ShadeError::LengthMismatch {
            what: "normal",
            expected: 9,
            found: 8
        })
    );
    let xs = vec![0.0; 9];
    let short = vec![0.0; 5];
    let (mut r, mut g, mut b, mut a) = (vec![0.0; 9], vec![0.0; 9], vec![0.0; 9], vec![0.0; 9]);
    assert_eq!(
        shader.shade_object_soa(
            &t,
            [&xs, &xs, &xs],
            [&xs, &short, &xs],
            &mut SoaColorsMut {
                r: &mut r,
                g: &mut g,
                b: &mut b,
                a: &mut a
            }
        ),
        Err(ShadeError::LengthMismatch {
            what: "normal.y",
            expected: 9,
            found: 5
        })
    );
    let mut clip = vec![Vec4::ZERO; 8];
    let mut eye = vec![Vec3::ZERO; 10];
    let points = AosPoints {
        position: &p,
        normal: &n,
        color: None,
    };
    let e = shader.shade_front_end(
        &t,
        &points,
        &mut out[..],
        &mut VertexOutputs {
            clip: Some(&mut clip),
            ..VertexOutputs::default()
        },
    );
    assert_eq!(
        e,
        Err(ShadeError::LengthMismatch {
            what: "clip",
            expected: 9,
            found: 8
        })
    );
    let e = shader.shade_front_end(
        &t,
        &points,
        &mut out[..],
        &mut VertexOutputs {
            eye_position: Some(&mut eye),
            ..VertexOutputs::default()
        },
    );
    assert_eq!(
        e.unwrap_err().to_string(),
        "eye_position has 10 elements, but the input has 9 points"
    );
    assert!(out.iter().all(|&c| c == Vec4::splat(7.0)));
    assert!(clip.iter().all(|&c| c == Vec4::ZERO));
}

#[test]
fn object_space_with_several_outputs_equals_the_front_end_driver() {
    // `Shader::shade_object` with several color outputs is the same pass as
    // `shade_front_end`, bit for bit.
    let shader = Shader::new(&busy_state()).unwrap();
    let t = busy_transform();
    let (p, n, _) = scatter(21);
    let points = AosPoints {
        position: &p,
        normal: &n,
        color: None,
    };
    let (mut front, mut back) = (vec![Vec4::ZERO; 21], vec![Vec4::ZERO; 21]);
    {
        let mut outputs = Outputs::new()
            .with(ColorOutput::Color, &mut front[..])
            .with(ColorOutput::BackColor, &mut back[..]);
        shader.shade_object(&t, &points, &mut outputs).unwrap();
    }
    let mut driver = vec![Vec4::ZERO; 21];
    shader
        .shade_front_end(&t, &points, &mut driver[..], &mut VertexOutputs::default())
        .unwrap();
    assert_eq!(front, driver);
    assert_ne!(front, back);
}

#[test]
fn positions_are_transformed_exactly_when_lighting_or_an_output_reads_them() {
    // With only directional lights and an infinite viewer the kernel lights from normals
    // alone, and the front end leaves the positions untransformed unless `eye_position` is
    // stored. With a local viewer (VE = -V) or a positional light (VP = P - V) lighting
    // needs them. In every case the colors are the bits of the run that stores every
    // output (which transforms every position), they pass the scalar comparison, and the
    // stored eye coordinates match the scalar front end's.
    let directional = {
        let mut s = busy_state();
        s.lights.remove(0);
        s.light_model.local_viewer = false;
        s
    };
    let local_viewer = {
        let mut s = directional.clone();
        s.light_model.local_viewer = true;
        s
    };
    let t = busy_transform();
    let (p, n, c) = scatter(37);
    let points: Vec<(Vec3, Vec3, Vec4)> = (0..37).map(|i| (p[i], n[i], c[i])).collect();
    let color = ColorOutput::ALL
        .iter()
        .position(|&o| o == ColorOutput::Color)
        .unwrap();
    for (name, s) in [
        ("directional lights, infinite viewer", directional),
        ("directional lights, local viewer", local_viewer),
        (
            "positional and directional lights, local viewer",
            busy_state(),
        ),
    ] {
        for shader in common::shaders(&s) {
            let b = shader.backend();
            let all = run_front_end(&shader, &t, &points);
            let report = compare_with_scalar(&s, t.state(), &points, &all.colors);
            assert!(report.passed(), "{b:?}, {name}: {report}");
            if let Err(e) = check_eye_space(&s, &t, &points, &all) {
                panic!("{b:?}, {name}: {e}");
            }
            let mut colors = vec![Vec4::ZERO; 37];
            shader.shade_object_aos(&t, &p, &n, &mut colors).unwrap();
            assert_eq!(colors, all.colors[color], "{b:?}, {name}");
        }
    }
}

// ---------------------------------------------------------------------------------------
// Property tests: the SIMD front end against the scalar one
// ---------------------------------------------------------------------------------------

#[derive(Clone, Copy, Debug, PartialEq)]
enum NormalMode {
    /// Neither GL_RESCALE_NORMAL nor GL_NORMALIZE.
    AsIs,
    Rescale,
    Normalize,
    /// Both on: GL_NORMALIZE wins.
    Both,
}

/// The SIMD front end's outputs for a set of object-space points.
struct Run {
    /// One color stream per entry of [`ColorOutput::ALL`].
    colors: Vec<Vec<Vec4>>,
    clip: Vec<Vec4>,
    eye: Vec<Vec3>,
    normal: Vec<Vec3>,
}

fn run_front_end(shader: &Shader, t: &Transform, points: &[(Vec3, Vec3, Vec4)]) -> Run {
    let len = points.len();
    let p: Vec<Vec3> = points.iter().map(|v| v.0).collect();
    let n: Vec<Vec3> = points.iter().map(|v| v.1).collect();
    let c: Vec<Vec4> = points.iter().map(|v| v.2).collect();
    let mut run = Run {
        colors: vec![vec![Vec4::ZERO; len]; ColorOutput::ALL.len()],
        clip: vec![Vec4::ZERO; len],
        eye: vec![Vec3::ZERO; len],
        normal: vec![Vec3::ZERO; len],
    };
    let mut out = Outputs::new();
    for (o, target) in ColorOutput::ALL.iter().zip(run.colors.iter_mut()) {
        out = out.with(*o, &mut target[..]);
    }
    shader
        .shade_front_end(
            t,
            &AosPoints {
                position: &p,
                normal: &n,
                color: Some(&c),
            },
            &mut out,
            &mut VertexOutputs {
                clip: Some(&mut run.clip),
                eye_position: Some(&mut run.eye),
                eye_normal: Some(&mut run.normal),
            },
        )
        .expect("lengths agree");
    drop(out);
    run
}

/// The eye-space and clip outputs against the scalar front end, to 4 ulps of the sum of
/// the magnitudes of the products (the scale at which f32 rounds each result); a normalized
/// normal also gets the refined reciprocal square root's 2^-21.
fn check_eye_space(
    s: &LightingState,
    t: &Transform,
    points: &[(Vec3, Vec3, Vec4)],
    run: &Run,
) -> Result<(), TestCaseError> {
    const ULPS: f32 = 4.0 * f32::EPSILON;
    let state = t.state();
    let rescale = if state.rescale_normal {
        t.rescale_factor()
    } else {
        1.0
    };
    for (i, &(p, n, _)) in points.iter().enumerate() {
        let r = reference_vertex(state, s.normalize, p, n);
        let p1 = p.extend(1.0).abs();
        let eye_scale = state.modelview.abs() * p1;
        let clip_scale = state.projection.abs() * eye_scale;
        let normal_scale = rescale * (t.normal_matrix().abs() * n.abs());
        for k in 0..3 {
            prop_assert!(
                (run.eye[i][k] - r.position[k]).abs() <= ULPS * eye_scale[k],
                "eye position {i}: SIMD {} vs scalar {}",
                run.eye[i],
                r.position
            );
            let normal_bound = if s.normalize {
                let length = rescale * (t.normal_matrix() * n).length();
                ULPS * normal_scale.length() / length + 2f32.powi(-21)
            } else {
                ULPS * normal_scale[k]
            };
            prop_assert!(
                (run.normal[i][k] - r.normal[k]).abs() <= normal_bound,
                "eye normal {i}: SIMD {} vs scalar {}",
                run.normal[i],
                r.normal
            );
        }
        for k in 0..4 {
            prop_assert!(
                (run.clip[i][k] - r.clip[k]).abs() <= 2.0 * ULPS * clip_scale[k],
                "clip {i}: SIMD {} vs scalar {}",
                run.clip[i],
                r.clip
            );
        }
    }
    Ok(())
}

/// The colors against the scalar front end by the crate's comparison rules
/// (`gl_lighting::verify`: 1e-5 relative with a 1e-6 floor; a power x^s widened by its
/// base's float32 rounding, which is s * 2.4e-7 relative near x = 1; a step within rounding
/// accepted only as far as it explains the difference): the reference lighting of the
/// scalar front end's eye-space points, with normals before GL_NORMALIZE, which the
/// reference applies.
fn compare_with_scalar(
    s: &LightingState,
    state: &TransformState,
    points: &[(Vec3, Vec3, Vec4)],
    colors: &[Vec<Vec4>],
) -> verify::Report {
    // GL: with GL_NORMALIZE the rescale is not applied (it would not change the direction).
    let before_normalize = TransformState {
        rescale_normal: state.rescale_normal && !s.normalize,
        ..*state
    };
    let scalar: Vec<EyeVertex> = points
        .iter()
        .map(|&(p, n, _)| reference_vertex(&before_normalize, false, p, n))
        .collect();
    let position: Vec<Vec3> = scalar.iter().map(|v| v.position).collect();
    let normal: Vec<Vec3> = scalar.iter().map(|v| v.normal).collect();
    let color: Vec<Vec4> = points.iter().map(|v| v.2).collect();
    let streams: Vec<(ColorOutput, &[Vec4])> = ColorOutput::ALL
        .iter()
        .zip(colors)
        .map(|(o, c)| (*o, c.as_slice()))
        .collect();
    verify::compare_colors(
        s,
        &AosPoints {
            position: &position,
            normal: &normal,
            color: Some(&color),
        },
        &streams,
    )
}

fn front_end_matches_scalar(
    mut s: LightingState,
    modelview: Mat4,
    projection: Mat4,
    mode: NormalMode,
    points: &[(Vec3, Vec3, Vec4)],
) -> Result<verify::Report, TestCaseError> {
    s.normalize = matches!(mode, NormalMode::Normalize | NormalMode::Both);
    let state = TransformState {
        modelview,
        projection,
        rescale_normal: matches!(mode, NormalMode::Rescale | NormalMode::Both),
    };
    let t = Transform::new(&state).map_err(|e| TestCaseError::fail(e.to_string()))?;
    let shader = Shader::new(&s).map_err(|e| TestCaseError::fail(e.to_string()))?;
    let run = run_front_end(&shader, &t, points);
    check_eye_space(&s, &t, points, &run)?;
    let report = compare_with_scalar(&s, &state, points, &run.colors);
    prop_assert!(report.passed(), "{}", report);
    Ok(report)
}

/// The generators and the properties: they use the crate's public strategies (feature
/// `proptest`).
#[cfg(feature = "proptest")]
mod properties {
    use super::*;
    use gl_lighting::strategies::{self, Config};

    /// Uniform on the unit sphere: z uniform in [-1, 1] and a uniform azimuth (Archimedes).
    fn unit_vector() -> impl Strategy<Value = Vec3> {
        (-1.0f32..=1.0, 0.0f32..core::f32::consts::TAU).prop_map(|(z, phi)| {
            let r = (1.0 - z * z).max(0.0).sqrt();
            Vec3::new(r * phi.cos(), r * phi.sin(), z)
        })
    }

    /// Uniform over rotations (Shoemake's subgroup algorithm).
    fn rotation() -> impl Strategy<Value = Quat> {
        (
            0.0f32..=1.0,
            0.0f32..core::f32::consts::TAU,
            0.0f32..core::f32::consts::TAU,
        )
            .prop_map(|(u, a, b)| {
                let (r1, r2) = ((1.0 - u).sqrt(), u.sqrt());
                Quat::from_xyzw(r1 * a.sin(), r1 * a.cos(), r2 * b.sin(), r2 * b.cos()).normalize()
            })
    }

    /// A random affine modelview R1 · S · R2 + t, which is every affine map: the singular values
    /// |s_i| lie in [0.5, 2] (condition number <= 4, "reasonably conditioned": the two front
    /// ends' eye-space data differ by a few ulps of the products' magnitudes, and an
    /// ill-conditioned matrix would turn that into unit-vector errors beyond what the lighting
    /// comparison allows), each s_i has a random sign (an odd number of negative signs
    /// mirrors, det < 0), and `uniform` makes |s_i| equal (the case GL_RESCALE_NORMAL is exact
    /// for).
    fn modelview(uniform: bool) -> impl Strategy<Value = Mat4> {
        (
            rotation(),
            rotation(),
            prop::array::uniform3((0.5f32..2.0, any::<bool>())),
            prop::array::uniform3(-3.0f32..3.0),
        )
            .prop_map(move |(r1, r2, s, t)| {
                let magnitude = |i: usize| if uniform { s[0].0 } else { s[i].0 };
                let scale = Vec3::from_array(core::array::from_fn(|i| {
                    if s[i].1 { -magnitude(i) } else { magnitude(i) }
                }));
                Mat4::from_translation(Vec3::from_array(t))
                    * Mat4::from_quat(r1)
                    * Mat4::from_scale(scale)
                    * Mat4::from_quat(r2)
            })
    }

    fn color(lo: f32, hi: f32) -> impl Strategy<Value = Vec4> {
        prop::array::uniform4(lo..hi).prop_map(Vec4::from_array)
    }

    /// The public strategies with 1 to 3 lights (the front end's work is per point, not per
    /// light) and shininess up to 60, not 128: the generated normal matrices lengthen normals
    /// by up to 4 (with GL_RESCALE_NORMAL under non-uniform scale), and (n.h)^s must stay below
    /// f32::MAX (4^64 = 2^128): past it both paths saturate and the comparison of the colors
    /// says nothing about the front end. Spot exponents take the whole [0, 128]: their base is
    /// at most 1. GL_NORMALIZE is set by each test's [`NormalMode`].
    fn lighting() -> impl Strategy<Value = LightingState> {
        strategies::lighting_state(&Config {
            min_lights: 1,
            max_lights: 3,
            shininess: (0.0, 60.0),
            normalize: false,
            ..Config::default()
        })
    }

    /// One object-space point: eye-space position drawn in the benchmark box, mapped back to
    /// object space through the exact (f64) inverse modelview, so that lights and points keep a
    /// meaningful arrangement whatever the matrix; an object-space unit normal; a color.
    fn points(mv: Mat4, n: usize) -> impl Strategy<Value = Vec<(Vec3, Vec3, Vec4)>> {
        let to_object = mv.as_dmat4().inverse();
        prop::collection::vec(
            (
                (-4.0f32..4.0, -4.0f32..4.0, -10.0f32..-2.0),
                unit_vector(),
                color(0.0, 1.0),
            ),
            n,
        )
        .prop_map(move |v| {
            v.into_iter()
                .map(|((x, y, z), normal, c)| {
                    let eye = glam::DVec4::new(x.into(), y.into(), z.into(), 1.0);
                    let object = (to_object * eye).truncate().as_vec3();
                    (object, normal, c)
                })
                .collect()
        })
    }

    fn scene() -> impl Strategy<Value = (LightingState, Mat4, Mat4, Vec<(Vec3, Vec3, Vec4)>)> {
        (
            lighting(),
            prop_oneof![modelview(false), modelview(true)],
            prop_oneof![
                Just(Mat4::IDENTITY),
                (0.3f32..2.0, 0.5f32..2.0)
                    .prop_map(|(fov, aspect)| perspective(fov, aspect, 0.5, 50.0)),
            ],
        )
            .prop_flat_map(|(s, mv, projection)| {
                (Just(s), Just(mv), Just(projection), points(mv, 19))
            })
    }

    // One property per normal mode, alike but for the mode, rather than a mode drawn by
    // proptest: a failure names the mode, and every mode gets its 256 cases.
    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

        #[test]
        fn simd_front_end_equals_scalar_without_normal_scaling(
            (s, mv, projection, pts) in scene()
        ) {
            front_end_matches_scalar(s, mv, projection, NormalMode::AsIs, &pts)?;
        }

        #[test]
        fn simd_front_end_equals_scalar_with_rescale_normal(
            (s, mv, projection, pts) in scene()
        ) {
            front_end_matches_scalar(s, mv, projection, NormalMode::Rescale, &pts)?;
        }

        #[test]
        fn simd_front_end_equals_scalar_with_normalize(
            (s, mv, projection, pts) in scene()
        ) {
            front_end_matches_scalar(s, mv, projection, NormalMode::Normalize, &pts)?;
        }

        #[test]
        fn simd_front_end_equals_scalar_with_normalize_and_rescale(
            (s, mv, projection, pts) in scene()
        ) {
            front_end_matches_scalar(s, mv, projection, NormalMode::Both, &pts)?;
        }
    }
}

/// The busy scene's points in object space through its mirroring, non-uniform modelview.
fn busy_points(n: usize) -> Vec<(Vec3, Vec3, Vec4)> {
    let to_object = busy_transform().state().modelview.as_dmat4().inverse();
    let (eye, normal, color) = scatter(n);
    (0..n)
        .map(|i| {
            let p = (to_object * eye[i].as_dvec3().extend(1.0))
                .truncate()
                .as_vec3();
            (p, normal[i], color[i])
        })
        .collect()
}

#[test]
fn the_property_comparison_is_strict_on_a_fixed_scene() {
    // Few values are accepted at a step, so the comparison is not vacuous...
    let mv = busy_transform().state().modelview;
    assert!(mv.determinant() < 0.0, "a mirroring modelview");
    let points = busy_points(64);
    for mode in [
        NormalMode::AsIs,
        NormalMode::Rescale,
        NormalMode::Normalize,
        NormalMode::Both,
    ] {
        let report =
            front_end_matches_scalar(busy_state(), mv, Mat4::IDENTITY, mode, &points).unwrap();
        assert_eq!(report.values, 64 * 6 * 4);
        assert!(report.at_step <= 16, "{mode:?}: {report}");
    }
    // ...and it rejects a front end that transforms normals by M instead of M^-T (for this
    // S(1.5, 0.75, -1.25) the two differ in length and direction).
    let s = busy_state();
    let shader = Shader::new(&s).unwrap();
    let m = Mat3::from_mat4(mv);
    let eye: Vec<Vec3> = points
        .iter()
        .map(|&(p, _, _)| mv.transform_point3(p))
        .collect();
    let wrong: Vec<Vec3> = points.iter().map(|&(_, n, _)| m * n).collect();
    let color: Vec<Vec4> = points.iter().map(|v| v.2).collect();
    let mut colors = vec![vec![Vec4::ZERO; points.len()]; ColorOutput::ALL.len()];
    {
        let mut out = Outputs::new();
        for (o, target) in ColorOutput::ALL.iter().zip(colors.iter_mut()) {
            out = out.with(*o, &mut target[..]);
        }
        let points = AosPoints {
            position: &eye,
            normal: &wrong,
            color: Some(&color),
        };
        shader.shade(&points, &mut out).unwrap();
    }
    let report = compare_with_scalar(&s, busy_transform().state(), &points, &colors);
    assert!(!report.passed());
    assert!(report.failures > 100, "{report}");
}
