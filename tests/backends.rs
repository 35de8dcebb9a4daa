//! The backend choice: names, errors, `GL_LIGHTING_BACKEND`, and that every backend the CPU
//! runs gives the same colors as the others within the verification rules on a fixed
//! scene. (Every other test that shades runs each backend through `common::shaders`.)

mod common;

use gl_lighting::{Backend, BackendError, Light, LightingState, Shader, instruction_set};
use glam::{Vec3, Vec4};
use std::process::Command;

#[test]
fn names_round_trip_and_unknown_names_are_errors() {
    for b in Backend::ALL {
        assert_eq!(Backend::from_name(b.name()), Ok(b));
    }
    let e = Backend::from_name("sse9").unwrap_err();
    assert_eq!(e, BackendError::UnknownName("sse9".into()));
    assert_eq!(
        e.to_string(),
        "GL_LIGHTING_BACKEND=\"sse9\" names no backend (portable, avx2 or avx512)"
    );
    let missing = BackendError::Unsupported {
        backend: Backend::Avx512,
        missing: "avx512f",
    };
    assert_eq!(
        missing.to_string(),
        "backend avx512 needs the CPU feature avx512f, which this CPU does not have"
    );
}

#[test]
fn the_portable_backend_runs_everywhere_and_detection_picks_a_supported_one() {
    assert!(Backend::Portable.is_supported());
    assert!(Backend::detect().is_supported());
    // Detection picks the last (fastest) supported backend.
    let fastest = Backend::ALL.into_iter().rev().find(|b| b.is_supported());
    assert_eq!(Some(Backend::detect()), fastest);
    assert_eq!(instruction_set(), Backend::selected().instruction_set());
}

#[test]
fn with_backend_refuses_what_the_cpu_lacks_and_keeps_the_rest() {
    let shader = Shader::new(&LightingState::with_lights([Light::light0()])).unwrap();
    for b in Backend::ALL {
        match (b.check(), shader.with_backend(b)) {
            (Ok(token), Ok(s)) => {
                assert_eq!(token.backend(), b);
                assert_eq!(s.backend(), b);
                // The copy keeps the state, and the original its backend.
                assert_eq!(s.state(), shader.state());
                assert_eq!(shader.backend(), Backend::selected());
            }
            (Err(want), Err(got)) => assert_eq!(got, want),
            (check, made) => panic!("{b:?}: check {check:?} but with_backend {made:?}"),
        }
    }
}

/// A hand-derived point on every backend: white light from +z, red diffuse 1, a normal
/// 60° off the light: n.VP = cos 60° = 0.5, so the color is (0.5, 0, 0, 1) to within the
/// rounding of cos.
#[test]
fn every_backend_lights_a_hand_computed_point() {
    let mut state = LightingState::with_lights([Light::directional(Vec3::Z, Vec4::ONE)]);
    state.light_model.ambient = Vec4::ZERO;
    state.material.ambient = Vec4::ZERO;
    state.material.specular = Vec4::ZERO;
    state.material.diffuse = Vec4::new(1.0, 0.0, 0.0, 1.0);
    let tilted = Vec3::new(60f32.to_radians().sin(), 0.0, 60f32.to_radians().cos());
    let positions = [Vec3::new(0.0, 0.0, -5.0); 37];
    let normals = [tilted; 37];
    for shader in common::shaders(&state) {
        let mut colors = [Vec4::ZERO; 37];
        shader.shade_aos(&positions, &normals, &mut colors).unwrap();
        for c in colors {
            assert!((c.x - 0.5).abs() < 1e-6, "{:?}: {c}", shader.backend());
            assert_eq!((c.y, c.z, c.w), (0.0, 0.0, 1.0), "{:?}", shader.backend());
        }
    }
}

/// The environment variable is read once per process, so each case runs this test binary
/// again with it set and asks the child which backend a new shader got.
#[test]
fn the_environment_variable_chooses_the_backend() {
    if let Ok(expected) = std::env::var("GL_LIGHTING_TEST_CHILD") {
        let shader = Shader::new(&LightingState::default()).unwrap();
        assert_eq!(shader.backend().name(), expected);
        return;
    }
    let run = |value: &str, expected: Backend| {
        let out = Command::new(std::env::current_exe().unwrap())
            .args([
                "--exact",
                "the_environment_variable_chooses_the_backend",
                "--nocapture",
            ])
            .env("GL_LIGHTING_BACKEND", value)
            .env("GL_LIGHTING_TEST_CHILD", expected.name())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        assert!(out.status.success(), "{value}: {stderr}");
        stderr
    };
    for b in Backend::ALL.into_iter().filter(|b| b.is_supported()) {
        run(b.name(), b);
    }
    // An unknown name falls back to detection, silently: the library prints nothing
    // (a program asks `Backend::from_env` for the reason, as the child below does).
    let stderr = run("sse9", Backend::detect());
    assert!(
        !stderr.contains("gl-lighting:"),
        "the library printed: {stderr}"
    );
}

#[test]
fn an_unusable_environment_variable_is_reported_by_from_env() {
    if std::env::var("GL_LIGHTING_TEST_CHILD").is_ok() {
        let err = Backend::from_env().expect_err("sse9 names no backend");
        assert_eq!(
            err.to_string(),
            "GL_LIGHTING_BACKEND=\"sse9\" names no backend (portable, avx2 or avx512)"
        );
        assert_eq!(Backend::selected(), Backend::detect());
        return;
    }
    let out = Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "an_unusable_environment_variable_is_reported_by_from_env",
            "--nocapture",
        ])
        .env("GL_LIGHTING_BACKEND", "sse9")
        .env("GL_LIGHTING_TEST_CHILD", "1")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
