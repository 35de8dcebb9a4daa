//! Every committed fuzz corpus file (`tests/fuzz_corpus/<target>/*`), fed to the same check
//! the fuzz target runs (`tests/fuzz_checks/mod.rs`), so that `cargo test` covers what the
//! fuzzer found without needing nightly or cargo-fuzz.
//!
//! The corpus lives under `tests/`, not `fuzz/`, because cargo never packages `fuzz/` (it is
//! a package of its own): the published crate's tests replay the corpus too.

#![cfg(feature = "serde")]

#[path = "fuzz_checks/mod.rs"]
mod checks;

use std::path::Path;

/// Runs `check` on every file of `tests/fuzz_corpus/<target>/`, reporting every failing file.
fn replay(target: &str, check: fn(&[u8])) {
    let dir = corpus_dir().join(target);
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|entry| entry.expect("a readable directory entry").path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    assert!(!files.is_empty(), "{}: no corpus files", dir.display());
    let failures: Vec<String> = files
        .iter()
        .filter_map(|path| {
            let data = std::fs::read(path).expect("a readable corpus file");
            std::panic::catch_unwind(|| check(&data)).err().map(|e| {
                let why = e
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                format!("{}: {why}", path.display())
            })
        })
        .collect();
    assert!(
        failures.is_empty(),
        "{} of {} corpus files of {target} fail:\n{}",
        failures.len(),
        files.len(),
        failures.join("\n\n")
    );
}

#[test]
fn scene_json_corpus() {
    replay("scene_json", checks::check_scene_json);
}

#[test]
fn state_validate_corpus() {
    replay("state_validate", checks::check_state_validate);
}

#[test]
fn kernel_vs_reference_corpus() {
    replay("kernel_vs_reference", checks::check_kernel_vs_reference);
}

#[test]
fn slices_corpus() {
    replay("slices", checks::check_slices);
}

fn corpus_dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz_corpus")
}

/// Every target has a test above and a corpus, and every corpus belongs to a target.
#[test]
fn every_target_is_replayed() {
    let names: Vec<&str> = checks::TARGETS.iter().map(|(n, _)| *n).collect();
    assert_eq!(
        names,
        [
            "scene_json",
            "state_validate",
            "kernel_vs_reference",
            "slices"
        ]
    );
    let mut corpora: Vec<String> = std::fs::read_dir(corpus_dir())
        .expect("the corpus directory")
        .map(|entry| entry.expect("a readable directory entry"))
        .filter(|entry| entry.path().is_dir())
        .map(|entry| entry.file_name().to_string_lossy().into_owned())
        .collect();
    corpora.sort();
    let mut sorted = names.clone();
    sorted.sort();
    assert_eq!(corpora, sorted);
}

/// Every target is a fuzz target of `fuzz/`. A packaged crate never contains `fuzz/`
/// (cargo leaves out directories holding another package), and cargo adds `Cargo.toml.orig`
/// to every package it builds, so the check runs wherever the fuzz targets can exist.
#[test]
fn every_target_has_a_fuzz_target() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    if root.join("Cargo.toml.orig").is_file() {
        eprintln!("a packaged crate has no fuzz/ directory: fuzz targets not checked");
        return;
    }
    for (name, _) in checks::TARGETS {
        assert!(
            root.join("fuzz/fuzz_targets")
                .join(format!("{name}.rs"))
                .is_file(),
            "no fuzz target {name}"
        );
    }
}

// The checking library's own rules, on hand-made inputs.

use gl_lighting::{Light, LightingState, StateErrorKind as Kind};
use glam::{Vec3, Vec4};

fn violations(f: impl FnOnce(&mut LightingState)) -> Vec<(String, Kind)> {
    let mut s = LightingState::with_lights([Light::light0(), Light::default()]);
    f(&mut s);
    checks::rule_violations(&s)
}

fn one(field: &str, kind: Kind) -> Vec<(String, Kind)> {
    vec![(field.to_string(), kind)]
}

#[test]
fn the_restated_rules_accept_opengl_defaults_and_limits() {
    assert_eq!(violations(|_| {}), []);
    assert_eq!(
        violations(|s| {
            s.material.shininess = 128.0;
            s.lights[0].spot_exponent = 0.0;
            s.lights[0].spot_cutoff = 90.0;
            s.lights[1].spot_cutoff = 0.0;
            // -0 is not negative, and a directional light needs no attenuation.
            s.lights[1].linear_attenuation = -0.0;
            s.lights[1].constant_attenuation = 0.0;
        }),
        []
    );
    // No cone: the spot direction is not used, so zero is fine.
    assert_eq!(violations(|s| s.lights[0].spot_direction = Vec3::ZERO), []);
}

#[test]
fn the_restated_rules_name_each_broken_rule() {
    assert_eq!(
        violations(|s| s.lights[1].spot_cutoff = 95.0),
        one("lights[1].spot_cutoff", Kind::BadSpotCutoff)
    );
    assert_eq!(
        violations(|s| s.lights[0].spot_cutoff = 180.000_02),
        one("lights[0].spot_cutoff", Kind::BadSpotCutoff)
    );
    // A NaN cutoff is not finite; its range is not judged.
    assert_eq!(
        violations(|s| s.lights[0].spot_cutoff = f32::NAN),
        one("lights[0].spot_cutoff", Kind::NotFinite)
    );
    assert_eq!(
        violations(|s| s.material.shininess = 128.000_02),
        one("material.shininess", Kind::OutOfRange)
    );
    assert_eq!(
        violations(|s| s.lights[1].spot_exponent = -1e-45),
        one("lights[1].spot_exponent", Kind::OutOfRange)
    );
    assert_eq!(
        violations(|s| s.light_model.ambient.z = f32::INFINITY),
        one("light_model.ambient[2]", Kind::NotFinite)
    );
    assert_eq!(
        violations(|s| s.lights[0].quadratic_attenuation = -1.0),
        one("lights[0].quadratic_attenuation", Kind::NegativeAttenuation)
    );
    // All three factors zero (one of them -0) on a positional light.
    assert_eq!(
        violations(|s| {
            s.lights[1].position = Vec4::new(1.0, 2.0, 3.0, -1.0);
            s.lights[1].constant_attenuation = -0.0;
        }),
        one("lights[1]", Kind::ZeroAttenuation)
    );
    assert_eq!(
        violations(|s| {
            s.lights[0].spot_cutoff = 0.0;
            s.lights[0].spot_direction = Vec3::new(-0.0, 0.0, -0.0);
        }),
        one("lights[0].spot_direction", Kind::ZeroSpotDirection)
    );
    // Several broken rules are all reported.
    assert_eq!(
        violations(|s| {
            s.back_material = Some(gl_lighting::Material {
                emission: Vec4::new(f32::NAN, 0.0, f32::NEG_INFINITY, 1.0),
                ..Default::default()
            });
            s.lights[1].spot_cutoff = -1.0;
        }),
        [
            ("back_material.emission[0]".to_string(), Kind::NotFinite),
            ("back_material.emission[2]".to_string(), Kind::NotFinite),
            ("lights[1].spot_cutoff".to_string(), Kind::BadSpotCutoff),
        ]
    );
}

#[test]
fn the_overflow_domain_bounds_the_normal_power() {
    // One white light from +z, shininess 128, white specular: the specular term is
    // (n·ĥ)^128 ≤ |n|^128, so |n| = 1 is far inside the domain and |n| = 2 (2^128 > f32::MAX)
    // is outside it.
    let mut state = LightingState::with_lights([Light::light0()]);
    state.material.specular = Vec4::ONE;
    state.material.shininess = 128.0;
    let at = |len: f32| {
        checks::magnitude_bound(
            &state,
            &gl_lighting::verify::Point::new(Vec3::new(0.0, 0.0, -1.0), Vec3::Z * len),
        )
    };
    assert!(at(1.0) < 2.0, "{}", at(1.0));
    assert!(at(2.0) > checks::OVERFLOW_LIMIT, "{}", at(2.0));
    // The boundary: OVERFLOW_LIMIT = f32::MAX / 2 ≈ 2^127 = |n|^128 at |n| = 2^(127/128) ≈ 1.989
    // (the bound's 1.001 slack on |n| moves it to about 1.987).
    assert!(at(1.98) < checks::OVERFLOW_LIMIT && at(1.995) > checks::OVERFLOW_LIMIT);
}

/// Prints what a corpus file or fuzz artifact decodes to, with both paths' terms and colors:
/// `FUZZ_EXPLAIN=path cargo test --test fuzz_corpus explain -- --ignored --nocapture`
/// (a path containing `slices` is decoded as a `slices` input, any other as
/// `kernel_vs_reference`).
#[test]
#[ignore = "a tool: set FUZZ_EXPLAIN to a file"]
fn explain() {
    let path = std::env::var("FUZZ_EXPLAIN").expect("FUZZ_EXPLAIN=path of an input");
    let data = std::fs::read(&path).expect("a readable file");
    if path.contains("slices") {
        checks::explain_slices(&data);
    } else {
        checks::explain_kernel_vs_reference(&data);
    }
}
