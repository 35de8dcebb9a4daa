//! # gl-lighting-capi
//!
//! The C ABI of [`gl_lighting`]: `libgl_lighting.a` / `libgl_lighting.so` and the header
//! `capi/include/gl_lighting.h`, generated from this crate by cbindgen (`capi/build.sh`
//! builds both). The header is the documentation a C programmer reads; every item here
//! carries its text.
//!
//! The C state types ([`GlLightingState`] and its parts) are plain `#[repr(C)]` structs filled
//! the way a program calls `glLightfv` / `glMaterialfv` / `glLightModelfv` /
//! `glColorMaterial`. [`gl_lighting_shader_new`] validates one and prepares a
//! [`GlLightingShader`]; [`gl_lighting_shade`] and [`gl_lighting_shade_object`] light `n`
//! points read from strided arrays into strided outputs; [`gl_lighting_shader_free`]
//! frees it.
//!
//! Every entry point checks its arguments before touching any point, returns a
//! [`GlLightingStatus`], and on failure stores a one-line message for
//! [`gl_lighting_last_error`]. No Rust panic unwinds into C: each entry point catches it and
//! returns [`GlLightingStatus::Panic`].
//!
//! - `status`: [`GlLightingStatus`], the per-thread last error, the panic guard.
//! - `state`: the `#[repr(C)]` state structs, their conversions and defaults, the shader's
//!   life.
//! - `shade`: the point and output descriptions, their validation, the shading entry points.

#![deny(missing_docs)]
#![deny(unsafe_op_in_unsafe_fn)]
#![deny(clippy::undocumented_unsafe_blocks)]

mod shade;
mod state;
mod status;

pub use shade::{
    GL_LIGHTING_FORMAT_RGBA8, GL_LIGHTING_FORMAT_RGBA32F, GL_LIGHTING_MAX_OUTPUTS,
    GL_LIGHTING_STREAM_BACK_COLOR, GL_LIGHTING_STREAM_BACK_PRIMARY,
    GL_LIGHTING_STREAM_BACK_SECONDARY, GL_LIGHTING_STREAM_COLOR, GL_LIGHTING_STREAM_PRIMARY,
    GL_LIGHTING_STREAM_SECONDARY, GlLightingOutput, GlLightingPoints, gl_lighting_shade,
    gl_lighting_shade_object,
};
pub use state::{
    GL_LIGHTING_AMBIENT, GL_LIGHTING_AMBIENT_AND_DIFFUSE, GL_LIGHTING_BACK, GL_LIGHTING_DIFFUSE,
    GL_LIGHTING_EMISSION, GL_LIGHTING_FRONT, GL_LIGHTING_FRONT_AND_BACK,
    GL_LIGHTING_SEPARATE_SPECULAR_COLOR, GL_LIGHTING_SINGLE_COLOR, GL_LIGHTING_SPECULAR,
    GlLightingColorMaterial, GlLightingLight, GlLightingLightModel, GlLightingMaterial,
    GlLightingShader, GlLightingState, GlLightingTransform, OwnedState,
    gl_lighting_color_material_defaults, gl_lighting_light_defaults,
    gl_lighting_light_model_defaults, gl_lighting_light_place, gl_lighting_material_defaults,
    gl_lighting_shader_backend, gl_lighting_shader_free, gl_lighting_shader_new,
    gl_lighting_shader_new_with_backend, gl_lighting_state_defaults,
    gl_lighting_transform_defaults,
};
pub use status::{GlLightingStatus, gl_lighting_last_error};
