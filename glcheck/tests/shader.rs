//! `glcheck shader` on the shipped emulation shaders and on seeded one-line mutants of
//! `shaders/fixed_function.vert`: the reference shader must pass on llvmpipe and softpipe
//! (built-in state, and its GLSL ES port through a mapping file), and every mutant, a
//! mistake fixed-function emulations are known to make, must be caught (exit 1) with a
//! minimal scene printed. One mutant, the exclusive cone edge, is accepted on purpose: it
//! differs from the reference only where t = cos(cutoff) exactly, and the verify rules accept
//! either side of the cone within `STEP_EPSILON` (1e-6) of its edge, because float32
//! implementations round t and cos(cutoff) differently (the unmutated shader itself lands
//! on the other side there; Mesa's own fixed-function program tests the edge strictly). The
//! test requires the campaign to reach the edge: the mutant has more values accepted at the
//! cone than the reference shader on the same scenes.
//!
//! Sized for CI: 100 scenes of 64 vertices per driver for the shipped shaders, 20 for each
//! mutant on llvmpipe (the shader's mistakes do not depend on the driver).

mod common;

use common::{glcheck, skip_without_osmesa};
use std::path::PathBuf;

const SHADER: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/shaders/fixed_function.vert");
const ES_SHADER: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/shaders/fixed_function_es.vert"
);
const ES_MAPPING: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/shaders/fixed_function_es.json"
);

/// The mutants: name, the line's text in the shader, its replacement.
const MUTANTS: [(&str, &str, &str); 18] = [
    (
        "specular not gated by n.VP",
        "float f = n_dot_vp_signed > 0.0 ? 1.0 : 0.0;",
        "float f = 1.0;",
    ),
    (
        "half vector built from an unnormalized VP",
        "vec3 h = VP + eye_dir;",
        "vec3 h = to_light + eye_dir;",
    ),
    (
        "attenuation applied to directional lights",
        "float att = positional ? 1.0 / max(denominator, 1.0 / FACTOR_LIMIT) : 1.0;",
        "float att = 1.0 / max(denominator, 1.0 / FACTOR_LIMIT);",
    ),
    (
        "spot cutoff compared in degrees",
        "float cos_cutoff = cutoff == 90.0 ? 0.0 : cos(radians(cutoff));",
        "float cos_cutoff = cutoff;",
    ),
    (
        "each light clamped before summing",
        "pri += amb + diff;",
        "pri += clamp(amb + diff, 0.0, 1.0);",
    ),
    (
        "secondary alpha at 1",
        "secondary = vec4(sec, 0.0);",
        "secondary = vec4(sec, 1.0);",
    ),
    (
        "back face without a negated normal",
        "face(material(false), V, -n, primary, secondary);",
        "face(material(false), V, n, primary, secondary);",
    ),
    (
        "local viewer ignored",
        "vec3 eye_dir = glcheck_local_viewer ? unit(-V) : vec3(0.0, 0.0, 1.0);",
        "vec3 eye_dir = vec3(0.0, 0.0, 1.0);",
    ),
    (
        "color material applied to the wrong face",
        "bool tracks = front ? (face != 0x0405) : (face != 0x0404);",
        "bool tracks = front ? (face != 0x0404) : (face != 0x0405);",
    ),
    (
        "emission in the secondary color",
        "vec3 pri = emission + ambient_base; vec3 sec = vec3(0.0);",
        "vec3 pri = ambient_base; vec3 sec = emission;",
    ),
    (
        "specular kept in the primary under separate specular",
        "if (glcheck_separate_specular) sec += spec; else pri += spec;",
        "if (glcheck_separate_specular) sec += spec; pri += spec;",
    ),
    (
        "linear and quadratic attenuation swapped",
        "float denominator = k0 + k1 * min(d, FLT_MAX) + k2 * min(d2, FLT_MAX);",
        "float denominator = k0 + k2 * min(d, FLT_MAX) + k1 * min(d2, FLT_MAX);",
    ),
    (
        "0^0 taken as 0",
        "if (y == 0.0) return 1.0;",
        "if (y < 0.0) return 1.0;",
    ),
    (
        "normalize of a zero vector unguarded",
        "return l2 >= FLT_MIN && l2 <= FLT_MAX ? v / sqrt(l2) : vec3(0.0);",
        "return normalize(v);",
    ),
    (
        "no spot cone on directional lights",
        "if (cutoff != 180.0) {",
        "if (cutoff != 180.0 && positional) {",
    ),
    (
        "GL_NORMALIZE ignored",
        "if (glcheck_normalize) n = unit(n);",
        "n = n;",
    ),
    (
        "alpha from the ambient material",
        "primary = vec4(pri, m.diffuse.a);",
        "primary = vec4(pri, m.ambient.a);",
    ),
    (
        "the spot cone's edge exclusive (accepted: a step)",
        "spot = margin >= 0.0 ?",
        "spot = margin > 0.0 ?",
    ),
];

fn text(out: &std::process::Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// The number of values the run accepted at the spot cone's edge (its "accepted at a step"
/// line).
fn accepted_at_cone(out: &std::process::Output) -> usize {
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .find_map(|l| l.strip_prefix("accepted at a step: "))
        .and_then(|l| {
            l.split(", ")
                .find_map(|s| s.strip_suffix(" at the spot cone boundary"))
        })
        .and_then(|k| k.parse().ok())
        .unwrap_or(0)
}

fn classes(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .find_map(|l| l.strip_prefix("classes: "))
        .unwrap_or("(no classes line)")
        .to_string()
}

#[test]
fn the_reference_shaders_pass_on_both_drivers() {
    for driver in ["llvmpipe", "softpipe"] {
        let runs: [&[&str]; 2] = [
            &["shader", SHADER, "--driver", driver, "--scenes", "100"],
            &[
                "shader",
                ES_SHADER,
                "--mapping",
                ES_MAPPING,
                "--driver",
                driver,
                "--scenes",
                "100",
            ],
        ];
        for args in runs {
            let out = glcheck(args, driver);
            if skip_without_osmesa(&out, "the emulation shaders") {
                return;
            }
            let all = text(&out);
            assert_eq!(out.status.code(), Some(0), "{args:?}:\n{all}");
            assert_eq!(classes(&out), "", "{args:?}:\n{all}");
            assert!(all.contains(&format!("driver: {driver}")), "{all}");
            assert!(
                all.contains("100 scenes (seeds 1..100), 64 vertices each"),
                "{all}"
            );
            assert!(all.contains("edge-case coverage (100 scenes"), "{all}");
        }
    }
}

#[test]
fn every_mutant_is_caught_with_a_minimal_scene() {
    let source = std::fs::read_to_string(SHADER).expect("the shader");
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("glcheck-mutants");
    std::fs::create_dir_all(&dir).expect("a scratch directory");
    let campaign = ["--driver", "llvmpipe", "--scenes", "20"];
    let reference = glcheck(&[&["shader", SHADER][..], &campaign].concat(), "llvmpipe");
    if skip_without_osmesa(&reference, "the mutants") {
        return;
    }
    assert_eq!(reference.status.code(), Some(0), "{}", text(&reference));
    let mut caught = 0;
    for (k, (name, from, to)) in MUTANTS.iter().enumerate() {
        assert_eq!(
            source.matches(from).count(),
            1,
            "mutant `{name}`: `{from}` must occur exactly once in the shader"
        );
        let path = dir.join(format!("mutant-{k}.vert"));
        std::fs::write(&path, source.replacen(from, to, 1)).expect("the mutant");
        let path = path.to_str().expect("a UTF-8 path");
        let out = glcheck(&[&["shader", path][..], &campaign].concat(), "llvmpipe");
        let all = text(&out);
        if name.contains("(accepted") {
            assert_eq!(out.status.code(), Some(0), "`{name}` is a step:\n{all}");
            assert!(
                accepted_at_cone(&out) > accepted_at_cone(&reference),
                "`{name}` must show at the cone's edge:\n{all}\nthe reference shader:\n{}",
                text(&reference)
            );
            continue;
        }
        assert_eq!(
            out.status.code(),
            Some(1),
            "mutant `{name}` was not caught:\n{all}"
        );
        assert!(
            all.contains("minimal scene:"),
            "mutant `{name}`: no minimal scene:\n{all}"
        );
        // The minimal scene is printed as a scene file of a single vertex.
        assert!(all.contains("\"vertices\": [\n"), "{all}");
        caught += 1;
    }
    assert_eq!(caught, MUTANTS.len() - 1);
}

#[test]
fn a_compile_error_exits_2_with_the_drivers_log() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let path = dir.join("broken.vert");
    std::fs::write(
        &path,
        "#version 120\nvoid main() {\n    gl_FrontColor = vec4(undeclared);\n}\n",
    )
    .expect("the file");
    let out = glcheck(
        &["shader", path.to_str().unwrap(), "random", "1"],
        "softpipe",
    );
    if skip_without_osmesa(&out, "the compile error") {
        return;
    }
    let all = text(&out);
    assert_eq!(out.status.code(), Some(2), "{all}");
    assert!(all.contains("vertex shader does not compile"), "{all}");
    assert!(
        all.contains("undeclared"),
        "the driver's log names the identifier: {all}"
    );
}

#[test]
fn bad_mappings_exit_2_naming_the_field() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let mapping = std::fs::read_to_string(ES_MAPPING).expect("the mapping");
    let cases = [
        (
            mapping.replacen("\"u_two_side\"", "\"u_two_sided\"", 1),
            "uniforms.two_side: `u_two_sided` is not a uniform",
        ),
        (
            mapping.replacen("\"two_side\"", "\"two_sided\"", 1),
            "uniforms.two_sided: unknown key",
        ),
        (
            mapping.replacen("\"a_normal\"", "\"a_norm\"", 1),
            "attributes.normal: `a_norm` is not an attribute",
        ),
    ];
    for (k, (text_, message)) in cases.iter().enumerate() {
        assert_ne!(text_, &mapping, "case {k} changed nothing");
        let path = dir.join(format!("bad-mapping-{k}.json"));
        std::fs::write(&path, text_).expect("the file");
        let out = glcheck(
            &[
                "shader",
                ES_SHADER,
                "--mapping",
                path.to_str().unwrap(),
                "random",
                "1",
            ],
            "softpipe",
        );
        if skip_without_osmesa(&out, "the mapping errors") {
            return;
        }
        let all = text(&out);
        assert_eq!(out.status.code(), Some(2), "{all}");
        assert!(all.contains(message), "expected `{message}`:\n{all}");
    }
}

#[test]
fn a_misspelt_glcheck_uniform_exits_2() {
    let source = std::fs::read_to_string(SHADER).expect("the shader");
    let misspelt = source.replace("glcheck_two_side", "glcheck_two_sided");
    let path = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("misspelt.vert");
    std::fs::write(&path, misspelt).expect("the file");
    let out = glcheck(
        &["shader", path.to_str().unwrap(), "random", "1"],
        "softpipe",
    );
    if skip_without_osmesa(&out, "the misspelt uniform") {
        return;
    }
    let all = text(&out);
    assert_eq!(out.status.code(), Some(2), "{all}");
    assert!(
        all.contains("`glcheck_two_sided` is not one of glcheck's uniforms"),
        "{all}"
    );
}
