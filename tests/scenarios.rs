//! The benchmark vertex generator against the scenario file's check values, and the
//! scenario file loader.

use gl_lighting::Vertex;
use gl_lighting::scenarios::{SoaVertices, SplitMix64, VertexGenerator, fnv1a64, vertex_fnv1a64};

#[cfg(feature = "serde")]
use gl_lighting::scenarios::BENCHMARK_SCENARIOS as SCENARIOS_JSON;

fn bits(v: &Vertex) -> [u32; 6] {
    let [px, py, pz] = v.position;
    let [nx, ny, nz] = v.normal;
    [px, py, pz, nx, ny, nz].map(f32::to_bits)
}

#[test]
fn splitmix64_matches_the_published_sequence() {
    // Vigna's reference splitmix64.c started at state 0.
    let mut rng = SplitMix64::new(0);
    assert_eq!(rng.next_u64(), 0xe220_a839_7b1d_cdaf);
    assert_eq!(rng.next_u64(), 0x6e78_9e6a_a1b9_65f4);
    assert_eq!(rng.next_u64(), 0x06c4_5d18_8009_454f);
}

#[test]
fn unit_f32_is_the_top_24_bits_scaled_exactly() {
    // First output from state 0 is 0xe220a8397b1dcdaf; its top 24 bits are 0xe220a8 =
    // 14819496, and 14819496 * 2^-24 is exact in f32.
    let mut rng = SplitMix64::new(0);
    assert_eq!(rng.next_unit_f32(), 14_819_496.0 / 16_777_216.0);
    // The second: 0x6e789e = 7239838.
    assert_eq!(rng.next_unit_f32(), 7_239_838.0 / 16_777_216.0);
}

#[test]
fn fnv1a64_matches_the_published_test_vectors() {
    // From the FNV reference test suite: "" is the offset basis itself.
    assert_eq!(fnv1a64(*b""), 0xcbf2_9ce4_8422_2325);
    assert_eq!(fnv1a64(*b"a"), 0xaf63_dc4c_8601_ec8c);
    assert_eq!(fnv1a64(*b"foobar"), 0x8594_4171_f739_67e8);
}

#[test]
fn vertex_hash_reads_the_interleaved_array_little_endian() {
    // 1.0f32 = 0x3f800000 -> bytes 00 00 80 3f; -2.0f32 = 0xc0000000 -> 00 00 00 c0;
    // 0.0 -> four zero bytes. Order: px py pz nx ny nz.
    let v = Vertex {
        position: [1.0, 0.0, 0.0],
        normal: [0.0, 0.0, -2.0],
    };
    let mut bytes = vec![0x00, 0x00, 0x80, 0x3f];
    bytes.extend([0u8; 16]);
    bytes.extend([0x00, 0x00, 0x00, 0xc0]);
    assert_eq!(vertex_fnv1a64(&[v]), fnv1a64(bytes));
    // Swapping position and normal must change the hash (order matters).
    let swapped = Vertex {
        position: v.normal,
        normal: v.position,
    };
    assert_ne!(vertex_fnv1a64(&[swapped]), vertex_fnv1a64(&[v]));
}

#[test]
// The values are the file's, verbatim, with nine significant digits.
#[allow(clippy::excessive_precision)]
fn first_vertices_are_the_specified_ones() {
    // `first_vertices.values` of the scenario file (%.9g, so they read back as the exact
    // f32s).
    let expected = [
        Vertex {
            position: [-3.795_972_35, 1.072_707_18, -9.933_540_34],
            normal: [-0.513_759_494, -0.458_964_705, 0.724_846_601],
        },
        Vertex {
            position: [-1.983_762_74, 2.102_378_37, -8.748_325_35],
            normal: [-0.926_080_287, 0.225_124_553, -0.302_810_729],
        },
    ];
    let got = VertexGenerator::BENCH.vertices(2);
    assert_eq!(
        got.iter().map(bits).collect::<Vec<_>>(),
        expected.iter().map(bits).collect::<Vec<_>>()
    );
}

#[test]
fn hash_of_the_default_sequence_is_the_specified_one() {
    let vertices = VertexGenerator::BENCH.vertices(1_048_576);
    assert_eq!(vertex_fnv1a64(&vertices), 0xd33d_83ed_13ee_34fb);
}

#[test]
fn generated_points_lie_in_the_box_with_unit_normals() {
    let g = VertexGenerator::BENCH;
    for v in g.vertices(10_000) {
        for axis in 0..3 {
            // u in [0, 1) and (max - min) * u rounds to at most max - min.
            assert!((g.position_min[axis]..=g.position_max[axis]).contains(&v.position[axis]));
        }
        // One rounding in 1/sqrt(r2) and one per product: |n|^2 within a few ulps of 1.
        let n2: f32 = v.normal.iter().map(|c| c * c).sum();
        assert!((n2 - 1.0).abs() < 4.0 * f32::EPSILON, "{v:?}");
    }
}

#[test]
fn soa_vertices_hold_the_same_points() {
    let v = VertexGenerator::BENCH.vertices(37);
    let soa = SoaVertices::from_vertices(&v);
    assert_eq!(soa.len(), 37);
    assert_eq!(soa, VertexGenerator::BENCH.soa(37));
    let p = soa.points();
    for (i, v) in v.iter().enumerate() {
        for axis in 0..3 {
            assert_eq!(p.position[axis][i].to_bits(), v.position[axis].to_bits());
            assert_eq!(p.normal[axis][i].to_bits(), v.normal[axis].to_bits());
        }
    }
    assert!(p.color.is_none());
    assert!(SoaVertices::from_vertices(&[]).is_empty());
}

#[cfg(feature = "serde")]
mod file {
    use super::*;
    use gl_lighting::scenarios::{ScenarioError, ScenarioFile};
    use gl_lighting::{ColorControl, Shader};
    use glam::Vec4;

    fn load() -> ScenarioFile {
        ScenarioFile::from_json(SCENARIOS_JSON).expect("the bench scenario file parses")
    }

    #[test]
    fn generator_parameters_and_first_vertices_match_the_file() {
        let file = load();
        assert_eq!(file.generator, VertexGenerator::BENCH);
        assert_eq!(file.n_default, 1_048_576);
        assert_eq!(file.first_vertices.len(), 2);
        let got = file.generator.vertices(2);
        assert_eq!(
            got.iter().map(bits).collect::<Vec<_>>(),
            file.first_vertices.iter().map(bits).collect::<Vec<_>>()
        );
    }

    #[test]
    fn hash_matches_the_files_check() {
        let file = load();
        assert_eq!(file.check.n, 1_048_576);
        assert_eq!(file.check.fnv1a64, 0xd33d_83ed_13ee_34fb);
        let vertices = file.generator.vertices(file.check.n);
        assert_eq!(vertex_fnv1a64(&vertices), file.check.fnv1a64);
    }

    #[test]
    fn the_five_scenarios_load_and_build_shaders() {
        let file = load();
        let names: Vec<&str> = file.scenarios.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(names, ["dir1", "dir8", "point1", "spot8", "full8"]);
        for s in &file.scenarios {
            let shader: Shader = s.shader().expect("a valid bench state");
            assert_eq!(shader.state(), &s.state);
            assert!(!s.description.is_empty());
        }
        let lights = |name: &str| file.scenario(name).unwrap().state.lights.len();
        assert_eq!(
            ["dir1", "dir8", "point1", "spot8", "full8"].map(lights),
            [1, 8, 1, 8, 8]
        );

        // Spot-check that values come from the file, not from defaults.
        let dir1 = &file.scenario("dir1").unwrap().state;
        assert_eq!(dir1.lights[0].position, Vec4::new(0.3, 0.5, 1.0, 0.0));
        assert_eq!(dir1.material.shininess, 32.0);
        let point1 = &file.scenario("point1").unwrap().state;
        assert_eq!(point1.lights[0].linear_attenuation, 0.05);
        let spot8 = &file.scenario("spot8").unwrap().state;
        assert!(spot8.light_model.local_viewer && !spot8.light_model.two_side);
        assert_eq!(spot8.lights[7].spot_cutoff, 38.0);
        let full8 = &file.scenario("full8").unwrap().state;
        assert!(full8.light_model.two_side);
        assert_eq!(
            full8.light_model.color_control,
            ColorControl::SeparateSpecularColor
        );
        assert_eq!(
            full8.back_material.unwrap().diffuse,
            Vec4::new(0.3, 0.5, 0.8, 1.0)
        );
        assert!(file.scenario("nope").is_none());
    }

    fn edited(from: &str, to: &str) -> String {
        assert!(SCENARIOS_JSON.contains(from), "{from:?} not in the file");
        SCENARIOS_JSON.replacen(from, to, 1)
    }

    #[test]
    fn unknown_format_and_algorithm_are_rejected() {
        let e = ScenarioFile::from_json(&edited(
            "gl-lighting-bench-scenarios-1",
            "gl-lighting-bench-scenarios-2",
        ))
        .unwrap_err();
        assert!(
            matches!(e, ScenarioError::Unsupported { what: "format", .. }),
            "{e}"
        );
        let e = ScenarioFile::from_json(&edited("splitmix64-box-rejection-v1", "xorshift"))
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "vertex_generator.algorithm: unsupported value \"xorshift\""
        );
    }

    #[test]
    fn an_invalid_scene_names_its_scenario() {
        // The first `"spot_cutoff": 30.0` is spot8's light 0; 100 degrees is outside
        // [0, 90] and not 180.
        let e = ScenarioFile::from_json(&edited("\"spot_cutoff\": 30.0", "\"spot_cutoff\": 100.0"))
            .unwrap_err();
        match &e {
            ScenarioError::Scene { index, name, .. } => {
                assert_eq!((*index, name.as_str()), (3, "spot8"));
            }
            other => panic!("wrong error: {other}"),
        }
        assert!(
            e.to_string()
                .starts_with("scenarios[3] (spot8).scene: lights[0].spot_cutoff"),
            "{e}"
        );
        // An unknown key inside a scene is the scene format's error.
        let e = ScenarioFile::from_json(&edited("\"normalize\": false", "\"normalise\": false"))
            .unwrap_err();
        assert!(matches!(&e, ScenarioError::Scene { index: 0, .. }), "{e}");
    }

    #[test]
    fn malformed_files_are_errors() {
        let e =
            ScenarioFile::from_json(&edited("0xd33d83ed13ee34fb", "d33d83ed13ee34fb")).unwrap_err();
        assert!(matches!(e, ScenarioError::BadHash(_)), "{e}");
        let e = ScenarioFile::from_json(&edited("\"seed\": 20240601", "\"seed\": -1")).unwrap_err();
        assert!(e.to_string().starts_with("vertex_generator.seed:"), "{e}");
        assert!(matches!(
            ScenarioFile::from_json("not json"),
            Err(ScenarioError::Parse(_))
        ));
    }
}
