//! Mesa's fixed-function lighting against the reference on a fixed set of random scenes, on
//! llvmpipe and softpipe: every value must pass the verify rules except in the deviation
//! classes the campaign documented (README, "Verifying an OpenGL implementation"), and
//! exactly those classes must show, so that a change in Mesa or in the toolkit fails here.
//!
//! Without libOSMesa the test installs it (`install-osmesa.sh`, the same script CI runs); if
//! that fails too, it fails with a banner, unless `GL_LIGHTING_ALLOW_NO_OSMESA=1` says that
//! a machine without Mesa is expected. Every glcheck it runs gets `lsan.supp` (Mesa's own
//! leaks at exit), so that the test also passes under AddressSanitizer.

mod common;

use common::{glcheck, skip_without_osmesa};

/// Seeds 1..=100, 64 vertices each: every class shows on both drivers.
const SCENES: &str = "100";

fn expected(driver: &str) -> &'static str {
    match driver {
        // softpipe computes 0^0 as 1, as the reference does.
        "softpipe" => {
            "back-color-material,point-at-eye,point-at-light,secondary-alpha,shininess-0-exponent-n.VP,specular-power-saturation"
        }
        _ => {
            "back-color-material,point-at-eye,point-at-light,secondary-alpha,shininess-0-exponent-n.VP,specular-power-saturation,zero-to-the-zero-specular"
        }
    }
}

fn run(driver: &str) -> Option<String> {
    let out = glcheck(
        &["campaign-driver", "--seed", "1", "--scenes", SCENES],
        driver,
    );
    if skip_without_osmesa(&out, &format!("Mesa's lighting ({driver})")) {
        return None;
    }
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        out.status.success(),
        "{driver}: glcheck failed ({}):\n{stdout}\n{stderr}",
        out.status
    );
    assert!(
        stdout.contains(&format!("driver: {driver}")),
        "{driver}: Mesa loaded another driver:\n{stdout}"
    );
    Some(stdout)
}

#[test]
fn mesa_passes_except_the_documented_deviations() {
    for driver in ["llvmpipe", "softpipe"] {
        let Some(stdout) = run(driver) else { continue };
        let classes = stdout
            .lines()
            .find_map(|l| l.strip_prefix("classes: "))
            .unwrap_or_else(|| panic!("{driver}: no classes line:\n{stdout}"));
        assert_eq!(
            classes,
            expected(driver),
            "{driver}: the deviations changed (Mesa or the toolkit did):\n{stdout}"
        );
        eprintln!("{driver}: {}", stdout.lines().nth(1).unwrap_or_default());
    }
}

/// The minimal scenes in `glcheck/deviations/`, one per class: each still shows its
/// deviation through Mesa (exit 1), except 0^0 on softpipe, which passes.
#[test]
fn each_minimal_scene_reproduces_its_deviation() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/deviations");
    let mut names: Vec<_> = std::fs::read_dir(dir)
        .expect("deviations/")
        .map(|e| e.expect("entry").path())
        .collect();
    names.sort();
    assert_eq!(names.len(), 7, "{names:?}");
    for path in names {
        let class = path.file_stem().unwrap().to_string_lossy().into_owned();
        for driver in ["llvmpipe", "softpipe"] {
            let out = glcheck(&["scene", path.to_str().expect("a UTF-8 path")], driver);
            if skip_without_osmesa(&out, "the minimal scenes") {
                return;
            }
            let stderr = String::from_utf8_lossy(&out.stderr);
            let expect = if class == "zero-to-the-zero-specular" && driver == "softpipe" {
                0
            } else {
                1
            };
            assert_eq!(
                out.status.code(),
                Some(expect),
                "{class} on {driver}:\n{}{stderr}",
                String::from_utf8_lossy(&out.stdout)
            );
        }
    }
}
