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
//! - [`state`]: the GL state types with OpenGL's defaults, and validation.
//! - [`reference`](mod@reference): the scalar reference path with its per-term breakdown.
//! - [`Shader`]: the prepared state (everything that depends only on state, computed once)
//!   and the 8-lane kernel ([`Shader::shade_batch`], [`Shader::terms_batch`]).
//! - [`drivers`]: slice drivers for SoA, AoS and interleaved input, `f32`, `Vec4` and RGBA8
//!   output.
//! - `scene` (feature `serde`): the JSON scene format.
//!
//! ## Example
//!
//! ```
//! use gl_lighting::{reference, Light, LightingState, Material, Shader};
//! use glam::{Vec3, Vec4};
//!
//! // One white directional light from +z, a red diffuse material, no scene ambient.
//! let mut state = LightingState::with_lights([Light::directional(Vec3::Z)]);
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
//! let shader = Shader::new(&state)?;
//! let positions = [Vec3::new(0.0, 0.0, -5.0); 3];
//! let tilted = Vec3::new(60f32.to_radians().sin(), 0.0, 60f32.to_radians().cos());
//! let normals = [Vec3::Z, tilted, -Vec3::Z];
//! let mut colors = [Vec4::ZERO; 3];
//! shader.shade_aos(&positions, &normals, &mut colors)?;
//! assert_eq!(colors[0], Vec4::new(1.0, 0.0, 0.0, 1.0));
//! assert!((colors[1].x - 0.5).abs() < 1e-6);
//! assert_eq!(colors[2], Vec4::new(0.0, 0.0, 0.0, 1.0)); // facing away: black, alpha 1
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! ## Speed
//!
//! `wide` picks its instructions at compile time: build with
//! `RUSTFLAGS="-C target-cpu=native"` to get 256-bit AVX2 with FMA instead of two SSE2
//! halves; [`instruction_set`] reports which one a build uses.

#![deny(missing_docs)]

pub mod drivers;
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

pub use drivers::{
    AosPoints, ColorOutput, ColorTarget, Output, Outputs, PointSource, ShadeError, SoaColorsMut,
    SoaPoints, Vertex, rgba8,
};
pub use kernel::lanes::{BatchColors, ColorX8, FaceColorsX8, PointBatch, Vec3x8};
pub use shader::{Shader, instruction_set};
pub use state::{
    ColorControl, ColorMaterial, ColorMaterialMode, Face, Light, LightModel, LightingState,
    Material, StateError, StateErrorKind,
};
pub use wide::f32x8;

// The README's Rust examples are compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
