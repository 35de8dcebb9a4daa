//! # gl-lighting
//!
//! The OpenGL fixed-function lighting equation (`glLight`, `glMaterial`, `glLightModel`,
//! `glColorMaterial`), evaluated exactly and fast: a scalar [`reference`](mod@reference) path that is the
//! crate's definition of correct, and a structure-of-arrays SIMD kernel that lights 8 points
//! per batch in `wide::f32x8` lanes, with slice drivers for any length and layout.
//!
//! For each point (eye-space position V, normal n) and each face:
//!
//! ```text
//! c = e_cm + a_cm*a_cs + sum_i att_i * spot_i * [a_cm*a_cli + (n.VP_i) d_cm*d_cli
//!                                                + f_i (n.h_i)^s_rm s_cm*s_cli]
//! ```
//!
//! The decided edge cases (0^0 = 1, the strict f_i gate, the inclusive spot boundary, zero
//! vectors) are listed in the [`reference`](mod@reference) module docs.
//!
//! ## Layout
//!
//! The modules build on each other in this order; none depends on a later one.
//!
//! - [`state`]: the GL state types with OpenGL's defaults, and validation.
//! - [`reference`](mod@reference): the scalar reference path with its per-term breakdown,
//!   the crate's definition of correct, and the decided edge cases.
//! - The data types (private module `data`, re-exported here): one point ([`Point`], the
//!   interleaved [`Vertex`]), 8 points or colors in structure-of-arrays lanes
//!   ([`PointBatch`], [`Vec3x8`], [`ColorX8`], [`BatchColors`]), [`LANES`], and
//!   [`ColorOutput`].
//! - The kernel (private module `kernel`): the prepared state (everything that depends
//!   only on state, computed once, in `kernel::prepared`), the lighting sum written once
//!   over a lane type, and its backends (`kernel::backend`: [`Backend`], the run-time
//!   choice among `portable`, `avx2` and `avx512`, and each backend's private lane type,
//!   which only a [`SupportedBackend`] can run).
//! - [`Shader`]: a validated state, its prepared form and its backend, with the batch entry
//!   points [`Shader::shade_batch`] and [`Shader::terms_batch`].
//! - [`transform`]: the vertex front end's prepared [`Transform`](transform::Transform),
//!   its scalar definition, and lights placed as `glLight` places them.
//! - [`drivers`]: the slice drivers. A [`Source`] (interleaved, AoS, SoA, strided, or a
//!   user's [`PointSource`]) into an [`Output`] (one [`Target`] or several: `Vec4`, RGBA8,
//!   SoA, strided, or a user's [`ColorTarget`]), eye space or object space (the front end
//!   fused into the same pass), in one pass compiled once in this crate per backend.
//! - [`verify`]: the tolerance rules of the crate's own tests as a public toolkit, to hold
//!   another implementation's terms or colors to the reference.
//! - [`scenarios`]: the benchmark scenarios and their portable, deterministic vertex
//!   generator.
//! - `scene` (feature `serde`): the JSON scene format and its output format, specified in
//!   the module's documentation (and in `docs/scene-format.md` in the repository).
//! - `parallel` (feature `rayon`): `Shader::shade_par`, the slice drivers on all cores,
//!   bit-for-bit the single-threaded result.
//! - `strategies` (feature `proptest`): proptest strategies for valid lighting states and
//!   for the points where the equation is delicate.
//! - [`Error`]: every error type above in one, for `?` (each converts with `From`).
//!
//! Features: `serde` (default) for `scene` and the state types' `Serialize` /
//! `Deserialize`; `rayon` for `parallel`; `proptest` for `strategies`.
//!
//! ## Dependencies in the public API
//!
//! [`glam`]'s vectors and matrices are in almost every signature, and [`wide`]'s [`f32x8`]
//! is the lane type of the batch types ([`Vec3x8`], [`ColorX8`]), so both crates are part of
//! this crate's public API. Both are re-exported, as `gl_lighting::glam` and
//! `gl_lighting::wide`, so that code can name exactly the versions this crate uses without
//! depending on them itself:
//!
//! | crate | supported versions |
//! | --- | --- |
//! | `glam` | 0.34, from 0.34.3 (`>= 0.34.3, < 0.35`) |
//! | `wide` | 1, from 1.7.1 (`>= 1.7.1, < 2`) |
//!
//! Moving to a semver-incompatible version of either (glam 0.35, wide 2) is a breaking
//! release of this crate. The same holds, with their features, for `serde` 1 (the state
//! types' `Serialize` / `Deserialize`), `rayon` 1 and `proptest` 1 (the types of
//! `strategies`).
//!
//! ## Where to change what
//!
//! A change to the equation starts in [`reference`](mod@reference), which the tests treat as
//! the definition, then moves to the prepared state and the kernel (private modules
//! `kernel::prepared` and `kernel`), which must agree with it under the [`verify`] rules on
//! every backend. A new light
//! or material attribute touches, today: its field, default and validation in [`state`];
//! its key in `scene` (and `docs/scene-format.md`); its term in
//! [`reference`](mod@reference); its state-only constants in `kernel::prepared` and its lane
//! arithmetic in `kernel`; its range in [`verify`] (how far another implementation may
//! be off); its generator in `strategies`; and the fuzz checks' state decoder
//! (`tests/fuzz_checks/mod.rs`), which builds states from raw bytes. The drivers,
//! `transform` and `parallel` only move points and colors, and need no change. A new input
//! or output layout is a [`Source`] or [`Target`] variant, its conversion in
//! `drivers::drive`, and, if the backends need a new move for it, a method on the lane
//! trait in `kernel::lanes` with each backend's implementation.
//!
//! ## Example
//!
//! ```
//! use gl_lighting::glam::{Vec3, Vec4};
//! use gl_lighting::{reference, Light, LightingState, Material, Shader};
//!
//! // One white directional light from +z, a red diffuse material, no scene ambient.
//! let mut state = LightingState::with_lights([Light::directional(Vec3::Z, Vec4::ONE)]);
//! state.light_model.ambient = Vec4::ZERO;
//! state.material = Material {
//!     diffuse: Vec4::new(1.0, 0.0, 0.0, 1.0),
//!     ..Material::default()
//! };
//!
//! // The reference path, one point: a normal facing the light gets the full diffuse.
//! let lit = reference::shade(&state, Vec3::new(0.0, 0.0, -5.0), Vec3::Z);
//! assert_eq!(lit.front.color, Vec4::new(1.0, 0.0, 0.0, 1.0));
//!
//! // The SIMD path, any number of points: n.VP = cos 60° = 0.5 for the tilted normal.
//! // Each part has its own error type; all convert into gl_lighting::Error for `?`.
//! let shader = Shader::new(&state)?;
//! let positions = [Vec3::new(0.0, 0.0, -5.0); 3];
//! let tilted = Vec3::new(60f32.to_radians().sin(), 0.0, 60f32.to_radians().cos());
//! let normals = [Vec3::Z, tilted, -Vec3::Z];
//! let mut colors = [Vec4::ZERO; 3];
//! shader.shade_aos(&positions, &normals, &mut colors)?;
//! assert_eq!(colors[0], Vec4::new(1.0, 0.0, 0.0, 1.0));
//! assert!((colors[1].x - 0.5).abs() < 1e-6);
//! assert_eq!(colors[2], Vec4::new(0.0, 0.0, 0.0, 1.0)); // facing away: black, alpha 1
//! # Ok::<(), gl_lighting::Error>(())
//! ```
//!
//! ## Speed
//!
//! The backend is chosen at run time from the CPU's features ([`Backend::detect`]): 512-bit
//! AVX-512F, 256-bit AVX2 with FMA, or the portable `wide::f32x8` (two SSE2 halves in a
//! default x86-64 build). No `RUSTFLAGS` are needed. `GL_LIGHTING_BACKEND` or
//! [`Shader::with_backend`] choose one explicitly; [`instruction_set`] reports what new
//! shaders run. The kernel never produces a subnormal number on ordinary data (factors
//! below 2⁻⁶³ are flushed at their source, see [`reference::FLUSH_LIMIT`]), so its speed
//! does not depend on the points.

#![deny(missing_docs)]
#![deny(clippy::undocumented_unsafe_blocks)]
#![cfg_attr(docsrs, feature(doc_cfg))]

mod data;
pub mod drivers;
mod error;
mod inline_list;
mod kernel;
#[cfg(feature = "rayon")]
pub mod parallel;
pub mod reference;
pub mod scenarios;
#[cfg(feature = "serde")]
pub mod scene;
mod shader;
pub mod state;
#[cfg(feature = "proptest")]
pub mod strategies;
pub mod transform;
pub mod verify;

pub use data::{
    BatchColors, ColorOutput, ColorX8, FaceColorsX8, LANES, Point, PointBatch, Vec3Lanes, Vec3x8,
    Vertex,
};
pub use drivers::{
    AosPoints, AosVector, AsSource, ColorFormat, ColorTarget, Output, Outputs, PointColumns,
    PointSource, RawStream, ShadeError, SoaColorsMut, SoaPoints, Source, StridedColors,
    StridedPoints, Target, rgba8,
};
pub use error::Error;
pub use glam;
pub use kernel::backend::{Backend, BackendError, SupportedBackend};
pub use shader::{Shader, instruction_set};
pub use state::{
    ColorControl, ColorMaterial, ColorMaterialMode, Face, Light, LightModel, LightingState,
    Material, StateError, StateErrorKind,
};
pub use wide;
pub use wide::f32x8;

// The README's Rust examples are compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
