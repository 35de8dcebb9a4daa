//! The lighting state: the `#[repr(C)]` structs a C program fills as it would call
//! `glLightfv` / `glMaterialfv` / `glLightModelfv` / `glColorMaterial` ([`GlLightingState`]
//! and its parts, the `GL_LIGHTING_*` enumerants, [`GlLightingTransform`]), their
//! conversions to and from the crate's types, OpenGL's defaults and the entry points that
//! fill them, and the shader's life: [`gl_lighting_shader_new`] checks the enumerants and
//! the light array, lets the crate validate the values, and boxes a [`GlLightingShader`];
//! [`gl_lighting_shader_free`] frees it. [`OwnedState`] is the Rust-side helper of the tests
//! and benchmarks.

use crate::status::{Failure, GlLightingStatus, arg, guard, put};
use core::ffi::c_char;
use gl_lighting::glam::{Mat4, Vec3, Vec4};
use gl_lighting::transform::TransformState;
use gl_lighting::{
    Backend, ColorControl, ColorMaterial, ColorMaterialMode, Face, Light, LightModel,
    LightingState, Material, Shader,
};
use std::ffi::CStr;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// `glColorMaterial` face `GL_FRONT`, 0x0404. Each of these GL constants has the value of
/// OpenGL's enumerant of the same name, so a GL layer can pass its arguments through.
pub const GL_LIGHTING_FRONT: u32 = 0x0404;
/// `glColorMaterial` face `GL_BACK`, 0x0405.
pub const GL_LIGHTING_BACK: u32 = 0x0405;
/// `glColorMaterial` face `GL_FRONT_AND_BACK` (the default), 0x0408.
pub const GL_LIGHTING_FRONT_AND_BACK: u32 = 0x0408;
/// `glColorMaterial` mode `GL_EMISSION`, 0x1600.
pub const GL_LIGHTING_EMISSION: u32 = 0x1600;
/// `glColorMaterial` mode `GL_AMBIENT`, 0x1200.
pub const GL_LIGHTING_AMBIENT: u32 = 0x1200;
/// `glColorMaterial` mode `GL_DIFFUSE`, 0x1201.
pub const GL_LIGHTING_DIFFUSE: u32 = 0x1201;
/// `glColorMaterial` mode `GL_SPECULAR`, 0x1202.
pub const GL_LIGHTING_SPECULAR: u32 = 0x1202;
/// `glColorMaterial` mode `GL_AMBIENT_AND_DIFFUSE` (the default), 0x1602.
pub const GL_LIGHTING_AMBIENT_AND_DIFFUSE: u32 = 0x1602;
/// `GL_LIGHT_MODEL_COLOR_CONTROL` value `GL_SINGLE_COLOR` (the default), 0x81F9.
pub const GL_LIGHTING_SINGLE_COLOR: u32 = 0x81F9;
/// `GL_LIGHT_MODEL_COLOR_CONTROL` value `GL_SEPARATE_SPECULAR_COLOR`, 0x81FA.
pub const GL_LIGHTING_SEPARATE_SPECULAR_COLOR: u32 = 0x81FA;

/// One light: the parameters of `glLightfv(GL_LIGHTi, ...)`, in eye coordinates (see
/// `gl_lighting_light_place` to place one through a modelview as `glLightfv` does).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GlLightingLight {
    /// `GL_AMBIENT`, default (0, 0, 0, 1).
    pub ambient: [f32; 4],
    /// `GL_DIFFUSE`, default (0, 0, 0, 1), or (1, 1, 1, 1) for light 0.
    pub diffuse: [f32; 4],
    /// `GL_SPECULAR`, default (0, 0, 0, 1), or (1, 1, 1, 1) for light 0.
    pub specular: [f32; 4],
    /// `GL_POSITION`, homogeneous; w = 0 is a directional light. Default (0, 0, 1, 0).
    pub position: [f32; 4],
    /// `GL_SPOT_DIRECTION`, default (0, 0, -1).
    pub spot_direction: [f32; 3],
    /// `GL_SPOT_EXPONENT` in [0, 128], default 0.
    pub spot_exponent: f32,
    /// `GL_SPOT_CUTOFF` in degrees: [0, 90], or 180 (the default: no cone).
    pub spot_cutoff: f32,
    /// `GL_CONSTANT_ATTENUATION`, default 1.
    pub constant_attenuation: f32,
    /// `GL_LINEAR_ATTENUATION`, default 0.
    pub linear_attenuation: f32,
    /// `GL_QUADRATIC_ATTENUATION`, default 0.
    pub quadratic_attenuation: f32,
}

/// A material: the parameters of `glMaterialfv(face, ...)`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GlLightingMaterial {
    /// `GL_AMBIENT`, default (0.2, 0.2, 0.2, 1).
    pub ambient: [f32; 4],
    /// `GL_DIFFUSE`, default (0.8, 0.8, 0.8, 1); its alpha is the lit color's alpha.
    pub diffuse: [f32; 4],
    /// `GL_SPECULAR`, default (0, 0, 0, 1).
    pub specular: [f32; 4],
    /// `GL_EMISSION`, default (0, 0, 0, 1).
    pub emission: [f32; 4],
    /// `GL_SHININESS` in [0, 128], default 0.
    pub shininess: f32,
}

/// The light model: the parameters of `glLightModelfv` / `glLightModeli`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GlLightingLightModel {
    /// `GL_LIGHT_MODEL_AMBIENT`, default (0.2, 0.2, 0.2, 1).
    pub ambient: [f32; 4],
    /// `GL_LIGHT_MODEL_LOCAL_VIEWER`: nonzero is true. Default 0.
    pub local_viewer: i32,
    /// `GL_LIGHT_MODEL_TWO_SIDE`: nonzero is true. Default 0.
    pub two_side: i32,
    /// `GL_LIGHT_MODEL_COLOR_CONTROL`: `GL_LIGHTING_SINGLE_COLOR` (the default) or
    /// `GL_LIGHTING_SEPARATE_SPECULAR_COLOR`.
    pub color_control: u32,
}

/// `glEnable(GL_COLOR_MATERIAL)` and `glColorMaterial(face, mode)`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GlLightingColorMaterial {
    /// `GL_COLOR_MATERIAL` enabled: nonzero is true. Default 0. When enabled, each point's
    /// color (`GlLightingPoints.color`, white when NULL) replaces the tracked property.
    pub enabled: i32,
    /// `GL_LIGHTING_FRONT`, `GL_LIGHTING_BACK` or `GL_LIGHTING_FRONT_AND_BACK` (the
    /// default). Checked only when `enabled`.
    pub face: u32,
    /// `GL_LIGHTING_EMISSION`, `GL_LIGHTING_AMBIENT`, `GL_LIGHTING_DIFFUSE`,
    /// `GL_LIGHTING_SPECULAR` or `GL_LIGHTING_AMBIENT_AND_DIFFUSE` (the default). Checked
    /// only when `enabled`.
    pub mode: u32,
}

/// The complete lighting state, with `GL_LIGHTING` enabled. `gl_lighting_state_defaults`
/// fills OpenGL's initial state with no light enabled.
///
/// The shader copies everything it needs: once `gl_lighting_shader_new` returns, the state
/// and its light array may be changed or freed.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct GlLightingState {
    /// The light model.
    pub light_model: GlLightingLightModel,
    /// The front material (`GL_FRONT`).
    pub material: GlLightingMaterial,
    /// The back material (`GL_BACK`), used with two-sided lighting only.
    pub back_material: GlLightingMaterial,
    /// The enabled lights, in order: `light_count` of them. May be NULL when
    /// `light_count` is 0. Any number of lights works, not only OpenGL's 8.
    pub lights: *const GlLightingLight,
    /// The number of lights at `lights`.
    pub light_count: usize,
    /// `GL_COLOR_MATERIAL`.
    pub color_material: GlLightingColorMaterial,
    /// `GL_NORMALIZE`: nonzero normalizes each normal before lighting. Default 0.
    pub normalize: i32,
    /// `GL_CLAMP_VERTEX_COLOR`: nonzero clamps the colors to [0, 1]. Default 1.
    pub clamp_vertex_color: i32,
}

/// The vertex transformation state of the object-space entry point: `glLoadMatrixf`'s
/// matrices (column-major, 16 floats, as OpenGL stores them) and `GL_RESCALE_NORMAL`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GlLightingTransform {
    /// `GL_MODELVIEW`, column-major. Default identity. Its upper 3x3 must be invertible.
    pub modelview: [f32; 16],
    /// `GL_PROJECTION`, column-major. Default identity. Not used for lighting.
    pub projection: [f32; 16],
    /// `GL_RESCALE_NORMAL`: nonzero rescales normals by the modelview's scale. Default 0.
    pub rescale_normal: i32,
}

/// A prepared shader: a validated copy of a lighting state, ready to shade. Opaque; made
/// by `gl_lighting_shader_new`, freed by `gl_lighting_shader_free`.
///
/// A shader is immutable: any number of threads may shade with one shader at the same
/// time, each into its own outputs. It must not be freed while any thread uses it.
pub struct GlLightingShader {
    pub(crate) shader: Shader,
}

fn v4(v: [f32; 4]) -> Vec4 {
    Vec4::from_array(v)
}

impl From<Light> for GlLightingLight {
    fn from(l: Light) -> Self {
        Self {
            ambient: l.ambient.to_array(),
            diffuse: l.diffuse.to_array(),
            specular: l.specular.to_array(),
            position: l.position.to_array(),
            spot_direction: l.spot_direction.to_array(),
            spot_exponent: l.spot_exponent,
            spot_cutoff: l.spot_cutoff,
            constant_attenuation: l.constant_attenuation,
            linear_attenuation: l.linear_attenuation,
            quadratic_attenuation: l.quadratic_attenuation,
        }
    }
}

impl From<GlLightingLight> for Light {
    fn from(l: GlLightingLight) -> Self {
        Self {
            ambient: v4(l.ambient),
            diffuse: v4(l.diffuse),
            specular: v4(l.specular),
            position: v4(l.position),
            spot_direction: Vec3::from_array(l.spot_direction),
            spot_exponent: l.spot_exponent,
            spot_cutoff: l.spot_cutoff,
            constant_attenuation: l.constant_attenuation,
            linear_attenuation: l.linear_attenuation,
            quadratic_attenuation: l.quadratic_attenuation,
        }
    }
}

impl From<Material> for GlLightingMaterial {
    fn from(m: Material) -> Self {
        Self {
            ambient: m.ambient.to_array(),
            diffuse: m.diffuse.to_array(),
            specular: m.specular.to_array(),
            emission: m.emission.to_array(),
            shininess: m.shininess,
        }
    }
}

impl From<GlLightingMaterial> for Material {
    fn from(m: GlLightingMaterial) -> Self {
        Self {
            ambient: v4(m.ambient),
            diffuse: v4(m.diffuse),
            specular: v4(m.specular),
            emission: v4(m.emission),
            shininess: m.shininess,
        }
    }
}

impl Default for GlLightingLightModel {
    fn default() -> Self {
        let m = LightModel::default();
        Self {
            ambient: m.ambient.to_array(),
            local_viewer: m.local_viewer.into(),
            two_side: m.two_side.into(),
            color_control: GL_LIGHTING_SINGLE_COLOR,
        }
    }
}

impl Default for GlLightingColorMaterial {
    fn default() -> Self {
        Self {
            enabled: 0,
            face: GL_LIGHTING_FRONT_AND_BACK,
            mode: GL_LIGHTING_AMBIENT_AND_DIFFUSE,
        }
    }
}

impl Default for GlLightingState {
    fn default() -> Self {
        let s = LightingState::default();
        Self {
            light_model: GlLightingLightModel::default(),
            material: s.material.into(),
            back_material: s.material.into(),
            lights: core::ptr::null(),
            light_count: 0,
            color_material: GlLightingColorMaterial::default(),
            normalize: s.normalize.into(),
            clamp_vertex_color: s.clamp_vertex_color.into(),
        }
    }
}

impl Default for GlLightingTransform {
    fn default() -> Self {
        let t = TransformState::default();
        Self {
            modelview: t.modelview.to_cols_array(),
            projection: t.projection.to_cols_array(),
            rescale_normal: t.rescale_normal.into(),
        }
    }
}

fn bad_enum(field: &str, value: u32, allowed: &str) -> Failure {
    Failure::new(
        GlLightingStatus::InvalidEnum,
        format!("{field}: {value:#06x} is not {allowed}"),
    )
}

fn color_control(value: u32) -> Result<ColorControl, Failure> {
    match value {
        GL_LIGHTING_SINGLE_COLOR => Ok(ColorControl::SingleColor),
        GL_LIGHTING_SEPARATE_SPECULAR_COLOR => Ok(ColorControl::SeparateSpecularColor),
        _ => Err(bad_enum(
            "light_model.color_control",
            value,
            "GL_SINGLE_COLOR (0x81f9) or GL_SEPARATE_SPECULAR_COLOR (0x81fa)",
        )),
    }
}

fn color_material(c: &GlLightingColorMaterial) -> Result<Option<ColorMaterial>, Failure> {
    if c.enabled == 0 {
        return Ok(None);
    }
    let face = match c.face {
        GL_LIGHTING_FRONT => Face::Front,
        GL_LIGHTING_BACK => Face::Back,
        GL_LIGHTING_FRONT_AND_BACK => Face::FrontAndBack,
        other => {
            return Err(bad_enum(
                "color_material.face",
                other,
                "GL_FRONT (0x0404), GL_BACK (0x0405) or GL_FRONT_AND_BACK (0x0408)",
            ));
        }
    };
    let mode = match c.mode {
        GL_LIGHTING_EMISSION => ColorMaterialMode::Emission,
        GL_LIGHTING_AMBIENT => ColorMaterialMode::Ambient,
        GL_LIGHTING_DIFFUSE => ColorMaterialMode::Diffuse,
        GL_LIGHTING_SPECULAR => ColorMaterialMode::Specular,
        GL_LIGHTING_AMBIENT_AND_DIFFUSE => ColorMaterialMode::AmbientAndDiffuse,
        other => {
            return Err(bad_enum(
                "color_material.mode",
                other,
                "GL_EMISSION (0x1600), GL_AMBIENT (0x1200), GL_DIFFUSE (0x1201), \
                 GL_SPECULAR (0x1202) or GL_AMBIENT_AND_DIFFUSE (0x1602)",
            ));
        }
    };
    Ok(Some(ColorMaterial { face, mode }))
}

/// The Rust state of a C state, with the enumerants and the light array checked (the
/// values are checked by `Shader::new`).
///
/// # Safety
///
/// `s.lights` is NULL or points to `s.light_count` readable lights.
unsafe fn lighting_state(s: &GlLightingState) -> Result<LightingState, Failure> {
    let n = s.light_count;
    if s.lights.is_null() && n > 0 {
        return Err(Failure::new(
            GlLightingStatus::NullPointer,
            format!("state.lights is NULL but state.light_count is {n}"),
        ));
    }
    let size = core::mem::size_of::<GlLightingLight>();
    if n.checked_mul(size)
        .is_none_or(|bytes| bytes > isize::MAX as usize)
    {
        return Err(Failure::new(
            GlLightingStatus::SizeOverflow,
            format!(
                "state.light_count: {n} lights of {size} bytes do not fit in the address space"
            ),
        ));
    }
    let lights = (0..n)
        .map(|i| {
            // SAFETY: the caller's contract: `lights` holds `n` lights (non-NULL when n > 0,
            // checked above), and i < n. Unaligned reads accept any address.
            Light::from(unsafe { s.lights.add(i).read_unaligned() })
        })
        .collect();
    Ok(LightingState {
        light_model: LightModel {
            ambient: v4(s.light_model.ambient),
            local_viewer: s.light_model.local_viewer != 0,
            two_side: s.light_model.two_side != 0,
            color_control: color_control(s.light_model.color_control)?,
        },
        material: s.material.into(),
        back_material: Some(s.back_material.into()),
        lights,
        color_material: color_material(&s.color_material)?,
        normalize: s.normalize != 0,
        clamp_vertex_color: s.clamp_vertex_color != 0,
    })
}

/// Fills `*out` with OpenGL's default for light `index`: `GL_LIGHT0` has white diffuse and
/// specular, every other light black ones.
///
/// Returns `GL_LIGHTING_STATUS_NULL_POINTER` when `out` is NULL.
///
/// # Safety
///
/// `out` is NULL or valid for writing one `GlLightingLight`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gl_lighting_light_defaults(
    index: u32,
    out: *mut GlLightingLight,
) -> GlLightingStatus {
    let light = if index == 0 {
        Light::light0()
    } else {
        Light::default()
    };
    // SAFETY: `out` is NULL or writable, the caller's contract.
    guard(|| unsafe { put(out, "out", light.into()) })
}

/// Fills `*out` with OpenGL's default material (the same for front and back).
///
/// # Safety
///
/// `out` is NULL or valid for writing one `GlLightingMaterial`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gl_lighting_material_defaults(
    out: *mut GlLightingMaterial,
) -> GlLightingStatus {
    // SAFETY: `out` is NULL or writable, the caller's contract.
    guard(|| unsafe { put(out, "out", Material::default().into()) })
}

/// Fills `*out` with OpenGL's default light model.
///
/// # Safety
///
/// `out` is NULL or valid for writing one `GlLightingLightModel`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gl_lighting_light_model_defaults(
    out: *mut GlLightingLightModel,
) -> GlLightingStatus {
    // SAFETY: `out` is NULL or writable, the caller's contract.
    guard(|| unsafe { put(out, "out", GlLightingLightModel::default()) })
}

/// Fills `*out` with OpenGL's default color material: disabled,
/// `GL_FRONT_AND_BACK`, `GL_AMBIENT_AND_DIFFUSE`.
///
/// # Safety
///
/// `out` is NULL or valid for writing one `GlLightingColorMaterial`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gl_lighting_color_material_defaults(
    out: *mut GlLightingColorMaterial,
) -> GlLightingStatus {
    // SAFETY: `out` is NULL or writable, the caller's contract.
    guard(|| unsafe { put(out, "out", GlLightingColorMaterial::default()) })
}

/// Fills `*out` with OpenGL's initial lighting state: default light model and materials,
/// no lights (`lights` NULL, `light_count` 0), color material disabled, `normalize` 0,
/// `clamp_vertex_color` 1.
///
/// # Safety
///
/// `out` is NULL or valid for writing one `GlLightingState`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gl_lighting_state_defaults(out: *mut GlLightingState) -> GlLightingStatus {
    // SAFETY: `out` is NULL or writable, the caller's contract.
    guard(|| unsafe { put(out, "out", GlLightingState::default()) })
}

/// Fills `*out` with OpenGL's default transform: identity matrices, rescale off.
///
/// # Safety
///
/// `out` is NULL or valid for writing one `GlLightingTransform`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gl_lighting_transform_defaults(
    out: *mut GlLightingTransform,
) -> GlLightingStatus {
    // SAFETY: `out` is NULL or writable, the caller's contract.
    guard(|| unsafe { put(out, "out", GlLightingTransform::default()) })
}

/// Places `*light` through `modelview` (16 floats, column-major) as
/// `glLightfv(GL_POSITION)` and `glLightfv(GL_SPOT_DIRECTION)` do with that modelview
/// current: the light's `position` and `spot_direction` are read as the values passed to
/// `glLightfv` and replaced by their eye-space values (the position by the full matrix,
/// the direction by its upper 3x3).
///
/// # Safety
///
/// `light` is NULL or valid for reading and writing one `GlLightingLight`; `modelview` is
/// NULL or points to 16 readable floats.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gl_lighting_light_place(
    light: *mut GlLightingLight,
    modelview: *const f32,
) -> GlLightingStatus {
    guard(|| {
        // SAFETY: NULL or 16 readable floats, the caller's contract.
        let m = unsafe { arg(modelview.cast::<[f32; 16]>(), "modelview") }?;
        let m = Mat4::from_cols_array(&m);
        if light.is_null() {
            return Err(Failure::new(GlLightingStatus::NullPointer, "light is NULL"));
        }
        // SAFETY: not NULL, and readable and writable by the caller's contract.
        let l = Light::from(unsafe { light.read_unaligned() });
        // SAFETY: as above.
        unsafe { light.write_unaligned(l.placed(&m).into()) };
        Ok(())
    })
}

/// # Safety
///
/// `state.lights` is NULL or points to `state.light_count` readable lights.
unsafe fn prepare(state: &GlLightingState, backend: Option<&CStr>) -> Result<Shader, Failure> {
    // SAFETY: the light array's contract, forwarded.
    let state = unsafe { lighting_state(state) }?;
    let shader = Shader::new(&state)
        .map_err(|e| Failure::new(GlLightingStatus::InvalidState, e.to_string()))?;
    let Some(name) = backend else {
        return Ok(shader);
    };
    let bad = |e: gl_lighting::BackendError| {
        Failure::new(GlLightingStatus::InvalidBackend, format!("backend: {e}"))
    };
    let name = name.to_str().map_err(|_| {
        Failure::new(
            GlLightingStatus::InvalidBackend,
            "backend: not UTF-8 (use portable, avx2 or avx512)",
        )
    })?;
    shader
        .with_backend(Backend::from_name(name).map_err(bad)?)
        .map_err(bad)
}

/// Validates `*state` and prepares a shader from it, stored in `*out` (to be freed with
/// `gl_lighting_shader_free`). The backend is the fastest this CPU runs (or the one the
/// `GL_LIGHTING_BACKEND` environment variable names).
///
/// On failure `*out` is set to NULL (when `out` is not NULL) and the status says why:
/// `GL_LIGHTING_STATUS_INVALID_STATE` with a message naming the field and its value
/// (`lights[2].spot_cutoff: 95 is not in [0, 90] and is not 180`),
/// `GL_LIGHTING_STATUS_INVALID_ENUM`, `GL_LIGHTING_STATUS_NULL_POINTER`.
///
/// # Safety
///
/// `state` is NULL or points to a valid `GlLightingState` whose `lights` points to
/// `light_count` readable lights (or is NULL); `out` is NULL or valid for writing one
/// pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gl_lighting_shader_new(
    state: *const GlLightingState,
    out: *mut *mut GlLightingShader,
) -> GlLightingStatus {
    // SAFETY: the caller's contract, forwarded.
    unsafe { shader_new(state, None, out) }
}

/// `gl_lighting_shader_new` on a named backend: `"portable"`, `"avx2"` or `"avx512"`.
/// Fails with `GL_LIGHTING_STATUS_INVALID_BACKEND` on an unknown name or one this CPU
/// cannot run. Every backend's colors agree within the crate's verification rules;
/// `"portable"` gives the same bits on every x86-64 machine.
///
/// # Safety
///
/// As `gl_lighting_shader_new`; `backend` is NULL or a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gl_lighting_shader_new_with_backend(
    state: *const GlLightingState,
    backend: *const c_char,
    out: *mut *mut GlLightingShader,
) -> GlLightingStatus {
    if backend.is_null() {
        return guard(|| {
            if !out.is_null() {
                // SAFETY: not NULL, and writable by the caller's contract.
                unsafe { out.write_unaligned(core::ptr::null_mut()) };
            }
            Err(Failure::new(
                GlLightingStatus::NullPointer,
                "backend is NULL",
            ))
        });
    }
    // SAFETY: not NULL, and NUL-terminated by the caller's contract.
    let name = unsafe { CStr::from_ptr(backend) };
    // SAFETY: the caller's contract, forwarded.
    unsafe { shader_new(state, Some(name), out) }
}

/// # Safety
///
/// As `gl_lighting_shader_new`.
unsafe fn shader_new(
    state: *const GlLightingState,
    backend: Option<&CStr>,
    out: *mut *mut GlLightingShader,
) -> GlLightingStatus {
    guard(|| {
        if out.is_null() {
            return Err(Failure::new(GlLightingStatus::NullPointer, "out is NULL"));
        }
        // SAFETY: not NULL, and writable by the caller's contract. Cleared first, so that a
        // failure leaves no stale pointer behind.
        unsafe { out.write_unaligned(core::ptr::null_mut()) };
        // SAFETY: NULL or a valid state, the caller's contract.
        let state = unsafe { arg(state, "state") }?;
        // SAFETY: the light array's contract, forwarded.
        let shader = unsafe { prepare(&state, backend) }?;
        let boxed = Box::into_raw(Box::new(GlLightingShader { shader }));
        // SAFETY: as above.
        unsafe { out.write_unaligned(boxed) };
        Ok(())
    })
}

/// Frees a shader made by `gl_lighting_shader_new`. NULL is accepted and does nothing.
///
/// # Safety
///
/// `shader` is NULL or a pointer returned by `gl_lighting_shader_new` that has not been
/// freed, and no other thread is using it.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gl_lighting_shader_free(shader: *mut GlLightingShader) {
    if shader.is_null() {
        return;
    }
    // A panic in a destructor must not unwind into C either.
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: made by Box::into_raw in shader_new and not freed yet, the caller's
        // contract.
        drop(unsafe { Box::from_raw(shader) });
    }));
}

/// The name of the backend a shader runs on (`"portable"`, `"avx2"` or `"avx512"`), a
/// static string; `""` for NULL.
///
/// # Safety
///
/// `shader` is NULL or a live shader.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gl_lighting_shader_backend(
    shader: *const GlLightingShader,
) -> *const c_char {
    // SAFETY: NULL or a live shader, the caller's contract.
    let name = match unsafe { shader.as_ref() }.map(|s| s.shader.backend()) {
        Some(Backend::Portable) => c"portable",
        Some(Backend::Avx2) => c"avx2",
        Some(Backend::Avx512) => c"avx512",
        // A backend added to the crate after this version of the C API.
        Some(_) => c"unknown",
        None => c"",
    };
    name.as_ptr()
}

/// Not part of the C API: a Rust [`LightingState`] as a [`GlLightingState`] together with
/// the light array it points to, for Rust code (the tests and benchmarks) that calls the C
/// entry points.
#[derive(Debug)]
pub struct OwnedState {
    state: GlLightingState,
    // Read through `state.lights`; a boxed slice never moves its elements.
    _lights: Box<[GlLightingLight]>,
}

impl OwnedState {
    /// The C form of `s`, every field kept (a missing back material becomes a copy of the
    /// front one, which lights the same).
    pub fn new(s: &LightingState) -> Self {
        let lights: Box<[GlLightingLight]> = s.lights.iter().map(|&l| l.into()).collect();
        let cm = s.color_material.unwrap_or_default();
        let state = GlLightingState {
            light_model: GlLightingLightModel {
                ambient: s.light_model.ambient.to_array(),
                local_viewer: s.light_model.local_viewer.into(),
                two_side: s.light_model.two_side.into(),
                color_control: match s.light_model.color_control {
                    ColorControl::SingleColor => GL_LIGHTING_SINGLE_COLOR,
                    ColorControl::SeparateSpecularColor => GL_LIGHTING_SEPARATE_SPECULAR_COLOR,
                },
            },
            material: s.material.into(),
            back_material: (*s.back()).into(),
            lights: lights.as_ptr(),
            light_count: lights.len(),
            color_material: GlLightingColorMaterial {
                enabled: s.color_material.is_some().into(),
                face: match cm.face {
                    Face::Front => GL_LIGHTING_FRONT,
                    Face::Back => GL_LIGHTING_BACK,
                    Face::FrontAndBack => GL_LIGHTING_FRONT_AND_BACK,
                },
                mode: match cm.mode {
                    ColorMaterialMode::Emission => GL_LIGHTING_EMISSION,
                    ColorMaterialMode::Ambient => GL_LIGHTING_AMBIENT,
                    ColorMaterialMode::Diffuse => GL_LIGHTING_DIFFUSE,
                    ColorMaterialMode::Specular => GL_LIGHTING_SPECULAR,
                    ColorMaterialMode::AmbientAndDiffuse => GL_LIGHTING_AMBIENT_AND_DIFFUSE,
                },
            },
            normalize: s.normalize.into(),
            clamp_vertex_color: s.clamp_vertex_color.into(),
        };
        Self {
            state,
            _lights: lights,
        }
    }

    /// The C state, valid while `self` lives.
    pub fn get(&self) -> &GlLightingState {
        &self.state
    }
}
