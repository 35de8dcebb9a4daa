//! The benchmark scenarios and their deterministic vertex generator.
//!
//! The crate's benchmarks light the points of one fixed, portable sequence so that their
//! numbers compare with other implementations run on the same scenes and points. The
//! sequence and the scenes are defined by one scenario file, [`BENCHMARK_SCENARIOS`]
//! (format `gl-lighting-bench-scenarios-1`, built into the crate so that anything that
//! compares with the benchmarks reads the same file); this module implements both halves:
//!
//! - [`VertexGenerator`]: the `splitmix64-box-rejection-v1` generator. Every step is exact
//!   or a single correctly rounded IEEE f32 operation (no fused multiply-add, no libm), so
//!   any language reproduces the same bits; [`vertex_fnv1a64`] is the file's check hash.
//! - [`SoaVertices`]: the same points as structure-of-arrays slices, for [`SoaPoints`].
//! - [`ScenarioFile`] (feature `serde`): the scenario list with each scene parsed by
//!   [`Scene::from_json`](crate::scene::Scene::from_json), and the generator's parameters
//!   and check values read from the file.
//!
//! ```
//! use gl_lighting::scenarios::{vertex_fnv1a64, VertexGenerator};
//!
//! let points = VertexGenerator::BENCH.vertices(1000);
//! // Positions lie in the generator's box; normals are unit length to within rounding.
//! let v = points[0];
//! assert!((-4.0..4.0).contains(&v.position[0]) && (-10.0..-2.0).contains(&v.position[2]));
//! let n2: f32 = v.normal.iter().map(|c| c * c).sum();
//! assert!((n2 - 1.0).abs() < 1e-6);
//! // The sequence is a pure function of the seed.
//! assert_eq!(vertex_fnv1a64(&points), vertex_fnv1a64(&VertexGenerator::BENCH.vertices(1000)));
//! ```

use crate::data::Vertex;
use crate::drivers::SoaPoints;

/// The benchmark scenario file, as JSON: the five scenes `dir1`, `dir8`, `point1`, `spot8`
/// and `full8`, the vertex generator's parameters and its check values. Parse it with
/// `ScenarioFile::benchmark` (feature `serde`).
pub const BENCHMARK_SCENARIOS: &str = include_str!("scenarios.json");

/// The `format` value of a scenario file this module reads.
pub const FORMAT: &str = "gl-lighting-bench-scenarios-1";

/// The generator algorithm [`VertexGenerator`] implements, as the scenario file names it.
pub const ALGORITHM: &str = "splitmix64-box-rejection-v1";

/// Vigna's SplitMix64: a 64-bit state advanced by a Weyl constant, then mixed.
///
/// Chosen for the benchmark sequence because it is a few lines of wrapping integer
/// arithmetic that every language has, with no platform-dependent step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator whose state starts at `seed`.
    pub const fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform f32 in [0, 1): the top 24 bits times 2^-24.
    ///
    /// Both steps are exact (a 24-bit integer fits f32's significand, and 2^-24 is a power
    /// of two), so the value is the same on every platform.
    #[inline]
    pub fn next_unit_f32(&mut self) -> f32 {
        const TWO_POW_MINUS_24: f32 = 1.0 / 16_777_216.0;
        (self.next_u64() >> 40) as f32 * TWO_POW_MINUS_24
    }
}

/// The parameters of the benchmark vertex generator (`splitmix64-box-rejection-v1`).
///
/// Each vertex takes, in order: three uniforms for the position, `min + (max - min) * u`
/// per axis; then a normal by rejection: three uniforms mapped to [-1, 1) until the point
/// (a, b, c) has `normal_min_r2 <= r2 <= 1` with `r2 = (a*a + b*b) + c*c`, scaled by
/// `1 / sqrt(r2)`. The rejection makes the directions uniform on the sphere, and the lower
/// bound keeps the scaling well conditioned.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VertexGenerator {
    /// The initial SplitMix64 state.
    pub seed: u64,
    /// The position box's lower corner (eye coordinates).
    pub position_min: [f32; 3],
    /// The position box's upper corner.
    pub position_max: [f32; 3],
    /// The smallest accepted squared length of a normal candidate.
    pub normal_min_r2: f32,
}

impl VertexGenerator {
    /// The parameters of [`BENCHMARK_SCENARIOS`]: seed 20240601, positions in
    /// [-4, 4] x [-4, 4] x [-10, -2] (in front of the eye), `normal_min_r2` = 0.01.
    pub const BENCH: Self = Self {
        seed: 20_240_601,
        position_min: [-4.0, -4.0, -10.0],
        position_max: [4.0, 4.0, -2.0],
        normal_min_r2: 0.01,
    };

    /// The endless vertex sequence.
    pub fn iter(&self) -> Vertices {
        Vertices {
            rng: SplitMix64::new(self.seed),
            params: *self,
        }
    }

    /// The first `n` vertices, interleaved.
    pub fn vertices(&self, n: usize) -> Vec<Vertex> {
        self.iter().take(n).collect()
    }

    /// The first `n` vertices as structure-of-arrays slices.
    pub fn soa(&self, n: usize) -> SoaVertices {
        SoaVertices::from_vertices(&self.vertices(n))
    }
}

impl Default for VertexGenerator {
    /// [`VertexGenerator::BENCH`].
    fn default() -> Self {
        Self::BENCH
    }
}

/// The vertex sequence of a [`VertexGenerator`]; it never ends.
#[derive(Clone, Debug)]
pub struct Vertices {
    rng: SplitMix64,
    params: VertexGenerator,
}

impl Iterator for Vertices {
    type Item = Vertex;

    fn next(&mut self) -> Option<Vertex> {
        let VertexGenerator {
            position_min: min,
            position_max: max,
            normal_min_r2,
            ..
        } = self.params;
        // Rust never contracts `a + b * c` into a fused multiply-add, so each operation
        // below rounds once, as the definition requires.
        let position: [f32; 3] = core::array::from_fn(|axis| {
            min[axis] + (max[axis] - min[axis]) * self.rng.next_unit_f32()
        });
        let (a, b, c, r2) = loop {
            let a = 2.0 * self.rng.next_unit_f32() - 1.0;
            let b = 2.0 * self.rng.next_unit_f32() - 1.0;
            let c = 2.0 * self.rng.next_unit_f32() - 1.0;
            let r2 = (a * a + b * b) + c * c;
            if (normal_min_r2..=1.0).contains(&r2) {
                break (a, b, c, r2);
            }
        };
        // Two correctly rounded operations (not a reciprocal square root estimate), so the
        // bits are portable.
        let inv = 1.0 / r2.sqrt();
        Some(Vertex {
            position,
            normal: [a * inv, b * inv, c * inv],
        })
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        (usize::MAX, None)
    }
}

/// FNV-1a, 64-bit (offset basis 0xcbf29ce484222325, prime 0x100000001b3), over `bytes`.
pub fn fnv1a64(bytes: impl IntoIterator<Item = u8>) -> u64 {
    bytes.into_iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01B3)
    })
}

/// The scenario file's check hash: [`fnv1a64`] over the little-endian bytes of the
/// interleaved `[px, py, pz, nx, ny, nz]` f32 array, whatever the host's byte order.
pub fn vertex_fnv1a64(vertices: &[Vertex]) -> u64 {
    fnv1a64(
        vertices
            .iter()
            .flat_map(|v| v.position.into_iter().chain(v.normal))
            .flat_map(f32::to_le_bytes),
    )
}

/// Points as six owned coordinate arrays, the storage behind a [`SoaPoints`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SoaVertices {
    /// Position x, y, z.
    pub position: [Vec<f32>; 3],
    /// Normal x, y, z.
    pub normal: [Vec<f32>; 3],
}

impl SoaVertices {
    /// Splits interleaved vertices into coordinate arrays.
    pub fn from_vertices(vertices: &[Vertex]) -> Self {
        let axis = |f: &dyn Fn(&Vertex) -> f32| vertices.iter().map(f).collect::<Vec<f32>>();
        Self {
            position: [
                axis(&|v| v.position[0]),
                axis(&|v| v.position[1]),
                axis(&|v| v.position[2]),
            ],
            normal: [
                axis(&|v| v.normal[0]),
                axis(&|v| v.normal[1]),
                axis(&|v| v.normal[2]),
            ],
        }
    }

    /// The number of points.
    pub fn len(&self) -> usize {
        self.position[0].len()
    }

    /// True when there are no points.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The points as a driver input, without per-point colors.
    pub fn points(&self) -> SoaPoints<'_> {
        SoaPoints::new(
            self.position.each_ref().map(Vec::as_slice),
            self.normal.each_ref().map(Vec::as_slice),
        )
    }
}

#[cfg(feature = "serde")]
pub use file::{GeneratorCheck, Scenario, ScenarioError, ScenarioFile};

#[cfg(feature = "serde")]
mod file {
    use super::{ALGORITHM, FORMAT, VertexGenerator};
    use crate::data::Vertex;
    use crate::scene::{Scene, SceneError};
    use crate::shader::Shader;
    use crate::state::{LightingState, StateError};
    use core::fmt;
    use serde::Deserialize;

    // Unknown keys are ignored: the file carries prose (`definition`, `note`, ...) meant
    // for people, and a later revision may add more. What must match is checked
    // explicitly: the format, the algorithm, and every scene (strictly, by the scene
    // format's own parser).
    #[derive(Deserialize)]
    struct FileDoc {
        format: String,
        #[serde(default)]
        description: String,
        vertex_generator: GeneratorDoc,
        scenarios: Vec<ScenarioDoc>,
    }

    #[derive(Deserialize)]
    struct GeneratorDoc {
        algorithm: String,
        seed: u64,
        n_default: usize,
        position_min: [f32; 3],
        position_max: [f32; 3],
        normal_min_r2: f32,
        check: CheckDoc,
        first_vertices: FirstVerticesDoc,
    }

    #[derive(Deserialize)]
    struct CheckDoc {
        n: usize,
        fnv1a64: String,
    }

    #[derive(Deserialize)]
    struct FirstVerticesDoc {
        values: Vec<[f32; 6]>,
    }

    #[derive(Deserialize)]
    struct ScenarioDoc {
        name: String,
        #[serde(default)]
        description: String,
        scene: serde_json::Value,
    }

    /// One benchmark scenario: a named lighting state.
    #[derive(Clone, Debug, PartialEq)]
    pub struct Scenario {
        /// The short name used in benchmark ids, e.g. `spot8`.
        pub name: String,
        /// What the scenario exercises.
        pub description: String,
        /// The lighting state, validated.
        pub state: LightingState,
    }

    impl Scenario {
        /// Prepares the scenario's state for the kernel.
        pub fn shader(&self) -> Result<Shader, StateError> {
            Shader::new(&self.state)
        }
    }

    /// The generator's check values from the scenario file.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub struct GeneratorCheck {
        /// The number of vertices hashed.
        pub n: usize,
        /// The expected [`vertex_fnv1a64`](super::vertex_fnv1a64) of the first `n` vertices.
        pub fnv1a64: u64,
    }

    /// A parsed scenario file, such as [`BENCHMARK_SCENARIOS`](super::BENCHMARK_SCENARIOS).
    #[derive(Clone, Debug, PartialEq)]
    pub struct ScenarioFile {
        /// The file's description.
        pub description: String,
        /// The vertex generator's parameters.
        pub generator: VertexGenerator,
        /// The number of points a benchmark uses by default.
        pub n_default: usize,
        /// The hash of the first `check.n` vertices.
        pub check: GeneratorCheck,
        /// The first vertices of the sequence, as printed in the file.
        pub first_vertices: Vec<Vertex>,
        /// The scenarios, in file order.
        pub scenarios: Vec<Scenario>,
    }

    /// Why a scenario file was rejected.
    #[derive(Debug)]
    pub enum ScenarioError {
        /// Not JSON, or a required key is missing or has the wrong type (message with its
        /// path).
        Parse(String),
        /// The `format` or `vertex_generator.algorithm` is not one this module implements.
        Unsupported {
            /// The key, e.g. `format`.
            what: &'static str,
            /// The value found.
            found: String,
        },
        /// `check.fnv1a64` is not a `0x`-prefixed 64-bit hexadecimal number.
        BadHash(String),
        /// A scenario's scene was rejected by the scene format.
        Scene {
            /// The scenario's index in the list.
            index: usize,
            /// Its name.
            name: String,
            /// The scene parser's error.
            error: SceneError,
        },
    }

    impl fmt::Display for ScenarioError {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            match self {
                ScenarioError::Parse(m) => f.write_str(m),
                ScenarioError::Unsupported { what, found } => {
                    write!(f, "{what}: unsupported value {found:?}")
                }
                ScenarioError::BadHash(s) => write!(
                    f,
                    "vertex_generator.check.fnv1a64: {s:?} is not a 0x-prefixed 64-bit hex number"
                ),
                ScenarioError::Scene { index, name, error } => {
                    write!(f, "scenarios[{index}] ({name}).scene: {error}")
                }
            }
        }
    }

    impl std::error::Error for ScenarioError {
        fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
            match self {
                ScenarioError::Scene { error, .. } => Some(error),
                _ => None,
            }
        }
    }

    fn parse_hash(s: &str) -> Result<u64, ScenarioError> {
        s.strip_prefix("0x")
            .filter(|h| !h.is_empty() && h.len() <= 16)
            .and_then(|h| u64::from_str_radix(h, 16).ok())
            .ok_or_else(|| ScenarioError::BadHash(s.to_owned()))
    }

    impl ScenarioFile {
        /// The benchmark scenarios, [`BENCHMARK_SCENARIOS`](super::BENCHMARK_SCENARIOS),
        /// parsed.
        #[must_use]
        pub fn benchmark() -> Self {
            // The file is part of the crate and its tests parse it: an error here is a bug
            // in the crate, not bad input.
            Self::from_json(super::BENCHMARK_SCENARIOS).expect("the built-in scenario file parses")
        }

        /// Parses a scenario file and every scene in it.
        pub fn from_json(json: &str) -> Result<Self, ScenarioError> {
            let de = &mut serde_json::Deserializer::from_str(json);
            let doc: FileDoc = serde_path_to_error::deserialize(de).map_err(|e| {
                let path = e.path().to_string();
                ScenarioError::Parse(format!("{path}: {}", e.into_inner()))
            })?;
            if doc.format != FORMAT {
                return Err(ScenarioError::Unsupported {
                    what: "format",
                    found: doc.format,
                });
            }
            let g = doc.vertex_generator;
            if g.algorithm != ALGORITHM {
                return Err(ScenarioError::Unsupported {
                    what: "vertex_generator.algorithm",
                    found: g.algorithm,
                });
            }
            let scenarios = doc
                .scenarios
                .into_iter()
                .enumerate()
                .map(|(index, s)| {
                    // A scene is an ordinary scene-format document; its own parser applies
                    // the defaults, the unknown-key check and validation.
                    let scene = Scene::from_json(&s.scene.to_string()).map_err(|error| {
                        ScenarioError::Scene {
                            index,
                            name: s.name.clone(),
                            error,
                        }
                    })?;
                    Ok(Scenario {
                        name: s.name,
                        description: s.description,
                        state: scene.state,
                    })
                })
                .collect::<Result<Vec<_>, _>>()?;
            Ok(Self {
                description: doc.description,
                generator: VertexGenerator {
                    seed: g.seed,
                    position_min: g.position_min,
                    position_max: g.position_max,
                    normal_min_r2: g.normal_min_r2,
                },
                n_default: g.n_default,
                check: GeneratorCheck {
                    n: g.check.n,
                    fnv1a64: parse_hash(&g.check.fnv1a64)?,
                },
                first_vertices: g
                    .first_vertices
                    .values
                    .iter()
                    .map(|v| Vertex {
                        position: [v[0], v[1], v[2]],
                        normal: [v[3], v[4], v[5]],
                    })
                    .collect(),
                scenarios,
            })
        }

        /// The scenario called `name`.
        pub fn scenario(&self, name: &str) -> Option<&Scenario> {
            self.scenarios.iter().find(|s| s.name == name)
        }
    }
}
