//! The C entry points called from Rust: the colors they write are bit-for-bit those of the
//! crate's own drivers on the same points (every layout, stream and format), the state
//! conversion keeps every field, and misuse gets the status and message it should.

use gl_lighting::glam::{Mat4, Vec3, Vec4};
use gl_lighting::scenarios::ScenarioFile;
use gl_lighting::transform::{Transform, TransformState};
use gl_lighting::{
    AosPoints, ColorControl, ColorMaterial, ColorMaterialMode, ColorOutput, Face, Light,
    LightingState, Material, Outputs, Shader, Vertex, rgba8,
};
use gl_lighting_capi::*;
use std::ffi::CStr;
use std::ptr;

fn scenarios() -> ScenarioFile {
    ScenarioFile::benchmark()
}

fn last_error() -> String {
    // SAFETY: gl_lighting_last_error returns a NUL-terminated string valid until the next
    // failing call on this thread; it is copied at once.
    unsafe { CStr::from_ptr(gl_lighting_last_error()) }
        .to_string_lossy()
        .into_owned()
}

/// Frees the shader when dropped.
struct CShader(*mut GlLightingShader);

impl Drop for CShader {
    fn drop(&mut self) {
        // SAFETY: made by gl_lighting_shader_new, freed once.
        unsafe { gl_lighting_shader_free(self.0) };
    }
}

// SAFETY: the header's contract: a shader may be used from many threads at once.
unsafe impl Send for CShader {}
// SAFETY: as above.
unsafe impl Sync for CShader {}

fn c_shader(s: &LightingState, backend: &CStr) -> CShader {
    let state = OwnedState::new(s);
    let mut shader = ptr::null_mut();
    // SAFETY: valid state (its lights alive in `state`), valid out pointer.
    let status =
        unsafe { gl_lighting_shader_new_with_backend(state.get(), backend.as_ptr(), &mut shader) };
    assert_eq!(status, GlLightingStatus::Ok, "{}", last_error());
    assert!(!shader.is_null());
    CShader(shader)
}

/// The vertex a C renderer might keep: inputs and outputs in one 56-byte struct.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C)]
struct CVertex {
    position: [f32; 3],
    normal: [f32; 3],
    color_in: [f32; 4],
    color_out: [f32; 4],
    rgba8: [u8; 4],
}

/// The points of `n` `CVertex`es at `base`. Every pointer is derived from `base` without
/// forming a reference, so outputs into the same structs (derived from the same base)
/// alias nothing.
fn points_of(base: *const CVertex, n: usize, with_color: bool) -> GlLightingPoints {
    let stride = size_of::<CVertex>();
    // SAFETY (all three): field projections of element 0 of a live array; no reference
    // is created.
    let (position, normal, color) = unsafe {
        (
            &raw const (*base).position,
            &raw const (*base).normal,
            &raw const (*base).color_in,
        )
    };
    GlLightingPoints {
        count: n,
        position: position.cast(),
        position_stride: stride,
        normal: normal.cast(),
        normal_stride: stride,
        color: if with_color {
            color.cast()
        } else {
            ptr::null()
        },
        color_stride: stride,
    }
}

fn output(
    stream: u32,
    format: u32,
    data: *mut u8,
    stride: usize,
    count: usize,
) -> GlLightingOutput {
    GlLightingOutput {
        stream,
        format,
        data: data.cast(),
        stride,
        count,
    }
}

fn shade(shader: &CShader, points: &GlLightingPoints, outputs: &[GlLightingOutput]) {
    // SAFETY: every pointer points into live buffers sized for points.count.
    let status = unsafe { gl_lighting_shade(shader.0, points, outputs.as_ptr(), outputs.len()) };
    assert_eq!(status, GlLightingStatus::Ok, "{}", last_error());
}

fn c_vertices(v: &[Vertex], colors: Option<&[Vec4]>) -> Vec<CVertex> {
    v.iter()
        .enumerate()
        .map(|(i, v)| CVertex {
            position: v.position,
            normal: v.normal,
            color_in: colors.map_or([1.0; 4], |c| c[i].to_array()),
            color_out: [f32::NAN; 4],
            rgba8: [7; 4],
        })
        .collect()
}

/// 1003 points: not a multiple of 8 or 16, so partial batches and groups are covered.
const N: usize = 1003;

#[test]
fn every_layout_gives_the_drivers_bits_on_every_scenario_and_backend() {
    let file = scenarios();
    let vertices = file.generator.vertices(N);
    for backend in gl_lighting::Backend::ALL
        .into_iter()
        .filter(|b| b.is_supported())
    {
        let name = std::ffi::CString::new(backend.name()).unwrap();
        for scenario in &file.scenarios {
            let rust = Shader::new(&scenario.state)
                .unwrap()
                .with_backend(backend)
                .unwrap();
            let mut expected = vec![Vec4::ZERO; N];
            rust.shade(&vertices[..], &mut expected[..]).unwrap();
            let shader = c_shader(&scenario.state, &name);

            // Packed Vertex records and a separate Vec4 array.
            let mut packed = vec![Vec4::NAN; N];
            let points = GlLightingPoints {
                count: N,
                position: vertices.as_ptr().cast(),
                position_stride: 24,
                normal: vertices[0].normal.as_ptr().cast(),
                normal_stride: 24,
                color: ptr::null(),
                color_stride: 0,
            };
            let out = output(
                0,
                GL_LIGHTING_FORMAT_RGBA32F,
                packed.as_mut_ptr().cast(),
                16,
                N,
            );
            shade(&shader, &points, &[out]);

            // In place, in one interleaved struct.
            let mut v = c_vertices(&vertices, None);
            let vbase = v.as_mut_ptr();
            let base = vbase.cast::<u8>();
            let stride = size_of::<CVertex>();
            let points = points_of(vbase, N, false);
            let outs = [
                // SAFETY (pointer arithmetic): offsets within the first element.
                output(
                    0,
                    GL_LIGHTING_FORMAT_RGBA32F,
                    unsafe { base.add(40) },
                    stride,
                    N,
                ),
                output(
                    0,
                    GL_LIGHTING_FORMAT_RGBA8,
                    unsafe { base.add(56) },
                    stride,
                    N,
                ),
            ];
            shade(&shader, &points, &outs);

            let what = format!("{} on {}", scenario.name, backend.name());
            for i in 0..N {
                assert_eq!(
                    packed[i].to_array().map(f32::to_bits),
                    expected[i].to_array().map(f32::to_bits),
                    "{what}: packed #{i}"
                );
                assert_eq!(
                    v[i].color_out.map(f32::to_bits),
                    expected[i].to_array().map(f32::to_bits),
                    "{what}: in place #{i}"
                );
                assert_eq!(v[i].rgba8, rgba8(expected[i]), "{what}: rgba8 #{i}");
                assert_eq!(
                    (v[i].position, v[i].normal),
                    (vertices[i].position, vertices[i].normal),
                    "{what}: input #{i} untouched"
                );
            }
        }
    }
}

/// A state that produces every stream: two-sided, separate specular, a back material,
/// color material on the back face only, a local viewer.
fn every_stream_state() -> LightingState {
    let mut s = LightingState::with_lights([
        Light::light0(),
        Light::spot(
            Vec3::new(0.0, 2.0, 0.0),
            Vec3::new(0.0, -1.0, -1.0),
            8.0,
            40.0,
            Vec4::new(1.0, 0.5, 0.25, 1.0),
        )
        .with_attenuation(1.0, 0.1, 0.01)
        .with_ambient(Vec4::new(0.1, 0.1, 0.2, 1.0)),
    ]);
    s.light_model.two_side = true;
    s.light_model.local_viewer = true;
    s.light_model.color_control = ColorControl::SeparateSpecularColor;
    s.material.specular = Vec4::new(0.5, 0.5, 0.5, 1.0);
    s.material.shininess = 20.0;
    s.back_material = Some(Material {
        diffuse: Vec4::new(0.1, 0.7, 0.3, 0.5),
        emission: Vec4::new(0.05, 0.0, 0.0, 1.0),
        ..Material::default()
    });
    s.color_material = Some(ColorMaterial {
        face: Face::Back,
        mode: ColorMaterialMode::Diffuse,
    });
    s.normalize = true;
    s
}

#[test]
fn every_stream_with_point_colors_matches_the_outputs_driver() {
    let state = every_stream_state();
    let vertices = scenarios().generator.vertices(N);
    let colors: Vec<Vec4> = (0..N)
        .map(|i| Vec4::new((i % 7) as f32 / 6.0, (i % 11) as f32 / 10.0, 0.5, 1.0))
        .collect();
    let positions: Vec<Vec3> = vertices.iter().map(|v| Vec3::from(v.position)).collect();
    let normals: Vec<Vec3> = vertices.iter().map(|v| Vec3::from(v.normal)).collect();
    let aos = AosPoints {
        position: &positions,
        normal: &normals,
        color: Some(&colors),
    };
    let rust = Shader::new(&state)
        .unwrap()
        .with_backend(gl_lighting::Backend::Portable)
        .unwrap();
    let mut expected: Vec<Vec<Vec4>> = vec![vec![Vec4::ZERO; N]; 6];
    {
        let mut outputs = Outputs::new();
        for (o, buf) in ColorOutput::ALL.into_iter().zip(expected.iter_mut()) {
            outputs = outputs.with(o, &mut buf[..]);
        }
        rust.shade(&aos, &mut outputs).unwrap();
    }
    let shader = c_shader(&state, c"portable");
    let v = c_vertices(&vertices, Some(&colors));
    let points = points_of(v.as_ptr(), v.len(), true);
    // Six outputs, interleaved with each other in one array of 6 colors per point.
    let mut got = vec![[f32::NAN; 4]; 6 * N];
    let base = got.as_mut_ptr().cast::<u8>();
    let outs: Vec<GlLightingOutput> = (0..6)
        // SAFETY (pointer arithmetic): offset k * 16 lies within the first record.
        .map(|k| {
            output(
                k,
                GL_LIGHTING_FORMAT_RGBA32F,
                unsafe { base.add(16 * k as usize) },
                96,
                N,
            )
        })
        .collect();
    shade(&shader, &points, &outs);
    for (k, o) in ColorOutput::ALL.into_iter().enumerate() {
        for i in 0..N {
            assert_eq!(
                got[6 * i + k].map(f32::to_bits),
                expected[k][i].to_array().map(f32::to_bits),
                "{} #{i}",
                o.name()
            );
        }
    }
    // The streams differ from each other (the test would not notice a swap otherwise).
    assert_ne!(expected[1], expected[2]);
    assert_ne!(expected[0], expected[3]);
}

#[test]
fn object_space_matches_shade_object() {
    let state = LightingState::with_lights([Light::point(Vec3::new(1.0, 1.0, 1.0), Vec4::ONE)
        .placed(&Mat4::from_translation(Vec3::new(0.0, 0.0, -3.0)))]);
    let mv = Mat4::from_translation(Vec3::new(0.5, 0.0, -4.0))
        * Mat4::from_rotation_y(0.7)
        * Mat4::from_scale(Vec3::new(2.0, 2.0, 2.0));
    for rescale in [false, true] {
        let ts = TransformState {
            modelview: mv,
            rescale_normal: rescale,
            ..TransformState::default()
        };
        let transform = Transform::new(&ts).unwrap();
        let vertices = scenarios().generator.vertices(N);
        let rust = Shader::new(&state)
            .unwrap()
            .with_backend(gl_lighting::Backend::Portable)
            .unwrap();
        let mut expected = vec![Vec4::ZERO; N];
        rust.shade_object(&transform, &vertices[..], &mut expected[..])
            .unwrap();

        let shader = c_shader(&state, c"portable");
        let t = GlLightingTransform {
            modelview: mv.to_cols_array(),
            projection: Mat4::IDENTITY.to_cols_array(),
            rescale_normal: rescale.into(),
        };
        let v = c_vertices(&vertices, None);
        let points = points_of(v.as_ptr(), v.len(), false);
        let mut got = vec![[0u8; 4]; N];
        let mut got_f = vec![[0f32; 4]; N];
        let outs = [
            output(0, GL_LIGHTING_FORMAT_RGBA8, got.as_mut_ptr().cast(), 4, N),
            output(
                0,
                GL_LIGHTING_FORMAT_RGBA32F,
                got_f.as_mut_ptr().cast(),
                16,
                N,
            ),
        ];
        // SAFETY: live buffers of N elements.
        let status = unsafe { gl_lighting_shade_object(shader.0, &t, &points, outs.as_ptr(), 2) };
        assert_eq!(status, GlLightingStatus::Ok, "{}", last_error());
        for i in 0..N {
            assert_eq!(
                got_f[i].map(f32::to_bits),
                expected[i].to_array().map(f32::to_bits),
                "rescale {rescale} #{i}"
            );
            assert_eq!(got[i], rgba8(expected[i]), "rescale {rescale} #{i}");
        }
        // Not every point is black (the comparison would pass on a dead light).
        assert!(expected.iter().filter(|c| c.x > 0.1).count() > N / 10);
    }
}

#[test]
fn defaults_and_placement_are_the_crates() {
    let mut l = GlLightingLight::from(Light::default());
    // SAFETY: valid out pointers.
    unsafe {
        assert_eq!(gl_lighting_light_defaults(0, &mut l), GlLightingStatus::Ok);
        assert_eq!(Light::from(l), Light::light0());
        assert_eq!(gl_lighting_light_defaults(5, &mut l), GlLightingStatus::Ok);
        assert_eq!(Light::from(l), Light::default());
    }
    assert_eq!(l.diffuse, [0.0, 0.0, 0.0, 1.0]);
    let mut m = GlLightingMaterial::from(Material {
        shininess: 5.0,
        ..Material::default()
    });
    // SAFETY: valid out pointer.
    assert_eq!(
        unsafe { gl_lighting_material_defaults(&mut m) },
        GlLightingStatus::Ok
    );
    assert_eq!(Material::from(m), Material::default());
    let mut s = GlLightingState {
        normalize: 1,
        clamp_vertex_color: 0,
        ..GlLightingState::default()
    };
    // SAFETY: valid out pointer.
    assert_eq!(
        unsafe { gl_lighting_state_defaults(&mut s) },
        GlLightingStatus::Ok
    );
    assert_eq!(
        (s.normalize, s.clamp_vertex_color, s.light_count),
        (0, 1, 0)
    );
    assert!(s.lights.is_null());
    assert_eq!(s.light_model.ambient, [0.2, 0.2, 0.2, 1.0]);
    assert_eq!(s.light_model.color_control, 0x81F9);
    assert_eq!(s.back_material.diffuse, [0.8, 0.8, 0.8, 1.0]);
    assert_eq!(
        (
            s.color_material.enabled,
            s.color_material.face,
            s.color_material.mode
        ),
        (0, 0x0408, 0x1602)
    );

    // A spotlight at (1, 0, 0) pointing along -x, placed through a 90° turn about z and a
    // translation by (0, 0, -5): it lands at (0, 1, -5), pointing along -y.
    let mv = Mat4::from_translation(Vec3::new(0.0, 0.0, -5.0))
        * Mat4::from_rotation_z(core::f32::consts::FRAC_PI_2);
    let mut spot = GlLightingLight::from(Light::spot(Vec3::X, -Vec3::X, 1.0, 30.0, Vec4::ONE));
    // SAFETY: valid light, 16 floats.
    assert_eq!(
        unsafe { gl_lighting_light_place(&mut spot, mv.to_cols_array().as_ptr()) },
        GlLightingStatus::Ok
    );
    let p = Vec4::from_array(spot.position);
    let d = Vec3::from_array(spot.spot_direction);
    assert!(
        (p - Vec4::new(0.0, 1.0, -5.0, 1.0)).abs().max_element() < 1e-6,
        "{p}"
    );
    assert!(
        (d - Vec3::new(0.0, -1.0, 0.0)).abs().max_element() < 1e-6,
        "{d}"
    );
}

#[test]
fn a_directional_light_gives_the_hand_computed_color() {
    // 0.2 * 0.2 scene ambient + n.VP (0.8) * diffuse + (n.h)^2 (0.64) * 0.25 specular.
    let mut state = LightingState::with_lights([Light::light0()]);
    state.material.diffuse = Vec4::new(0.8, 0.6, 0.4, 1.0);
    state.material.specular = Vec4::new(0.25, 0.25, 0.25, 1.0);
    state.material.shininess = 2.0;
    let shader = c_shader(&state, c"portable");
    let mut v = vec![CVertex {
        position: [0.0, 0.0, -5.0],
        normal: [0.0, 0.6, 0.8],
        ..CVertex::default()
    }];
    let vbase = v.as_mut_ptr();
    let base = vbase.cast::<u8>();
    // SAFETY (pointer arithmetic): offsets within the element.
    let outs = [
        output(
            0,
            GL_LIGHTING_FORMAT_RGBA32F,
            unsafe { base.add(40) },
            60,
            1,
        ),
        output(0, GL_LIGHTING_FORMAT_RGBA8, unsafe { base.add(56) }, 60, 1),
    ];
    shade(&shader, &points_of(vbase, 1, false), &outs);
    let c = Vec4::from_array(v[0].color_out);
    assert!(
        (c - Vec4::new(0.84, 0.68, 0.52, 1.0)).abs().max_element() < 1e-6,
        "{c}"
    );
    assert_eq!(v[0].rgba8, [214, 173, 133, 255]);
}

fn status_and_message(f: impl FnOnce() -> GlLightingStatus) -> (GlLightingStatus, String) {
    let status = f();
    (status, last_error())
}

#[test]
fn invalid_states_name_the_field_as_the_rust_error_does() {
    let mut s = LightingState::with_lights([Light::light0(), Light::default(), Light::default()]);
    s.lights[2].spot_cutoff = 95.0;
    let owned = OwnedState::new(&s);
    let state = *owned.get();
    let mut shader = ptr::NonNull::<GlLightingShader>::dangling().as_ptr();
    // SAFETY: valid state and out pointer.
    let got = status_and_message(|| unsafe { gl_lighting_shader_new(&state, &mut shader) });
    assert_eq!(
        got,
        (
            GlLightingStatus::InvalidState,
            "lights[2].spot_cutoff: 95 is not in [0, 90] and is not 180".to_owned()
        )
    );
    assert!(shader.is_null(), "a failed call leaves *out NULL");

    let mut state = state;
    state.color_material.enabled = 1;
    state.color_material.mode = 0x1234;
    // SAFETY: as above.
    let got = status_and_message(|| unsafe { gl_lighting_shader_new(&state, &mut shader) });
    assert_eq!(got.0, GlLightingStatus::InvalidEnum);
    assert!(
        got.1
            .starts_with("color_material.mode: 0x1234 is not GL_EMISSION"),
        "{}",
        got.1
    );
}

#[test]
fn misuse_of_the_streams_is_reported_before_anything_is_written() {
    let shader = c_shader(&LightingState::with_lights([Light::light0()]), c"portable");
    let vertices = scenarios().generator.vertices(16);
    let v = c_vertices(&vertices, None);
    let mut out = vec![[-7.0f32; 4]; 16];
    let good_out = output(0, 0, out.as_mut_ptr().cast(), 16, 16);
    let cases: Vec<(GlLightingPoints, GlLightingOutput, GlLightingStatus, &str)> = vec![
        (
            GlLightingPoints {
                position_stride: 0,
                ..points_of(v.as_ptr(), v.len(), false)
            },
            good_out,
            GlLightingStatus::InvalidStride,
            "points.position_stride: 0 is smaller than the element (12 bytes), so elements would overlap",
        ),
        (
            GlLightingPoints {
                normal: ptr::null(),
                ..points_of(v.as_ptr(), v.len(), false)
            },
            good_out,
            GlLightingStatus::NullPointer,
            "points.normal is NULL",
        ),
        (
            points_of(v.as_ptr(), v.len(), false),
            GlLightingOutput {
                stride: 15,
                ..good_out
            },
            GlLightingStatus::InvalidStride,
            "outputs[0].stride: 15 is smaller than the element (16 bytes), so elements would overlap",
        ),
        (
            points_of(v.as_ptr(), v.len(), false),
            GlLightingOutput {
                count: 15,
                ..good_out
            },
            GlLightingStatus::LengthMismatch,
            "outputs[0].count: 15 is not points.count (16)",
        ),
        (
            GlLightingPoints {
                count: usize::MAX / 8,
                ..points_of(v.as_ptr(), v.len(), false)
            },
            GlLightingOutput {
                count: usize::MAX / 8,
                ..good_out
            },
            GlLightingStatus::SizeOverflow,
            "points.count: 2305843009213693951 elements at points.position_stride 60 span more than PTRDIFF_MAX bytes",
        ),
        (
            points_of(v.as_ptr(), v.len(), false),
            GlLightingOutput {
                format: 9,
                ..good_out
            },
            GlLightingStatus::InvalidEnum,
            "outputs[0].format: 9 is not GL_LIGHTING_FORMAT_RGBA32F (0) or GL_LIGHTING_FORMAT_RGBA8 (1)",
        ),
        // A non-NULL color stream is checked even though color material is off (the
        // header's rule), so a wrong stride is caught before it is ever read.
        (
            GlLightingPoints {
                color_stride: 8,
                ..points_of(v.as_ptr(), v.len(), true)
            },
            good_out,
            GlLightingStatus::InvalidStride,
            "points.color_stride: 8 is smaller than the element (16 bytes), so elements would overlap",
        ),
        (
            GlLightingPoints {
                count: usize::MAX / 40,
                position_stride: 12,
                normal_stride: 12,
                color_stride: 80,
                ..points_of(v.as_ptr(), v.len(), true)
            },
            GlLightingOutput {
                count: usize::MAX / 40,
                ..good_out
            },
            GlLightingStatus::SizeOverflow,
            "points.count: 461168601842738790 elements at points.color_stride 80 span more than PTRDIFF_MAX bytes",
        ),
    ];
    for (points, out_desc, status, message) in cases {
        // SAFETY: every pointer is live or NULL; the API checks before reading.
        let got =
            status_and_message(|| unsafe { gl_lighting_shade(shader.0, &points, &out_desc, 1) });
        assert_eq!(got, (status, message.to_owned()));
    }
    assert!(out.iter().all(|c| *c == [-7.0; 4]), "nothing was written");

    // Up to GL_LIGHTING_MAX_OUTPUTS outputs in one call, one more is refused.
    let many = vec![good_out; GL_LIGHTING_MAX_OUTPUTS + 1];
    let points = points_of(v.as_ptr(), v.len(), false);
    // SAFETY: as above.
    let got = status_and_message(|| unsafe {
        gl_lighting_shade(shader.0, &points, many.as_ptr(), many.len())
    });
    assert_eq!(
        got,
        (
            GlLightingStatus::LengthMismatch,
            "output_count: 17 is more than GL_LIGHTING_MAX_OUTPUTS (16), the most outputs one \
             call fills in one pass"
                .to_owned()
        )
    );
    assert!(out.iter().all(|c| *c == [-7.0; 4]), "nothing was written");
    shade(&shader, &points, &many[..GL_LIGHTING_MAX_OUTPUTS]);
    assert!(out.iter().all(|c| c[3] == 1.0), "16 outputs are shaded");
}

/// Points in one byte buffer: `n` records of `stride` bytes with the position at byte
/// `offsets[0]`, the normal at `offsets[1]` and the color at `offsets[2]` of each (the
/// buffer itself starts one byte past an aligned address, so no element is aligned).
struct Records {
    bytes: Vec<u8>,
    stride: usize,
}

impl Records {
    fn new(stride: usize, points: &[(Vec3, Vec3, Vec4)], offsets: [usize; 3]) -> Self {
        let mut bytes = vec![0xA5u8; 1 + points.len() * stride + 16];
        for (i, (p, n, c)) in points.iter().enumerate() {
            let record = 1 + i * stride;
            let put = |bytes: &mut Vec<u8>, at: usize, floats: &[f32]| {
                for (k, f) in floats.iter().enumerate() {
                    bytes[record + at + 4 * k..][..4].copy_from_slice(&f.to_ne_bytes());
                }
            };
            put(&mut bytes, offsets[0], &p.to_array());
            put(&mut bytes, offsets[1], &n.to_array());
            if offsets[2] + 16 <= stride {
                put(&mut bytes, offsets[2], &c.to_array());
            }
        }
        Self { bytes, stride }
    }

    fn at(&mut self, offset: usize) -> *mut u8 {
        // SAFETY (pointer arithmetic): within the buffer, one past its first byte.
        unsafe { self.bytes.as_mut_ptr().add(1 + offset) }
    }

    fn floats(&self, i: usize, offset: usize) -> [u32; 4] {
        let at = 1 + i * self.stride + offset;
        core::array::from_fn(|k| {
            u32::from_ne_bytes(self.bytes[at + 4 * k..][..4].try_into().unwrap())
        })
    }

    fn bytes4(&self, i: usize, offset: usize) -> [u8; 4] {
        let at = 1 + i * self.stride + offset;
        self.bytes[at..at + 4].try_into().unwrap()
    }
}

/// Every stride (the packed 24, 32, an odd 45, separate 12-byte arrays, different strides
/// per stream), every partial length, every backend, with and without color material:
/// the C API's colors are the crate's own driver's, bit for bit, whether the outputs are
/// separate or in the same records as the inputs.
#[test]
fn every_stride_gives_the_drivers_bits() {
    let file = scenarios();
    let spot8 = file.scenario("spot8").unwrap().state.clone();
    let vertices = file.generator.vertices(1003);
    let all: Vec<(Vec3, Vec3, Vec4)> = vertices
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let c = Vec4::new((i % 7) as f32 / 6.0, (i % 11) as f32 / 10.0, 0.5, 1.0);
            (Vec3::from(v.position), Vec3::from(v.normal), c)
        })
        .collect();
    for backend in gl_lighting::Backend::ALL
        .into_iter()
        .filter(|b| b.is_supported())
    {
        let name = std::ffi::CString::new(backend.name()).unwrap();
        for state in [&spot8, &every_stream_state()] {
            let rust = Shader::new(state).unwrap().with_backend(backend).unwrap();
            let shader = c_shader(state, &name);
            for n in [1, 7, 8, 9, 15, 16, 17, 31, 33, 1003] {
                let pts = &all[..n];
                let (position, normal, color): (Vec<Vec3>, Vec<Vec3>, Vec<Vec4>) = (
                    pts.iter().map(|p| p.0).collect(),
                    pts.iter().map(|p| p.1).collect(),
                    pts.iter().map(|p| p.2).collect(),
                );
                let aos = AosPoints {
                    position: &position,
                    normal: &normal,
                    color: Some(&color),
                };
                // Front color and back primary, with the points' colors and without.
                let expected = |color| {
                    let (mut front, mut back) = (vec![Vec4::ZERO; n], vec![Vec4::ZERO; n]);
                    let points = AosPoints { color, ..aos };
                    rust.shade(
                        &points,
                        &mut Outputs::new()
                            .with(ColorOutput::Color, &mut front)
                            .with(ColorOutput::BackPrimary, &mut back),
                    )
                    .unwrap();
                    (front, back)
                };
                let (colored, white) = (expected(Some(&color[..])), expected(None));
                let (front, _) = &colored;
                // (stride, offsets of position, normal, color; the in-place RGBA8 output)
                let layouts: [(usize, [usize; 3], usize); 4] = [
                    (24, [0, 12, 24], 0),
                    (32, [0, 12, 32], 24),
                    (45, [0, 12, 24], 40),
                    (48, [28, 0, 12], 40),
                ];
                for (stride, offsets, rgba8_at) in layouts {
                    let mut r = Records::new(stride, pts, offsets);
                    let has_color = offsets[2] + 16 <= stride;
                    let mut sep = vec![[f32::NAN; 5]; n];
                    let points = GlLightingPoints {
                        count: n,
                        position: r.at(offsets[0]).cast(),
                        position_stride: stride,
                        normal: r.at(offsets[1]).cast(),
                        normal_stride: stride,
                        color: if has_color {
                            r.at(offsets[2]).cast()
                        } else {
                            ptr::null()
                        },
                        color_stride: stride,
                    };
                    let mut outs = vec![output(
                        GL_LIGHTING_STREAM_BACK_PRIMARY,
                        GL_LIGHTING_FORMAT_RGBA32F,
                        // SAFETY (pointer arithmetic): within the first 20-byte row.
                        unsafe { sep.as_mut_ptr().cast::<u8>().add(3) },
                        20,
                        n,
                    )];
                    if rgba8_at > 0 {
                        outs.push(output(
                            GL_LIGHTING_STREAM_COLOR,
                            GL_LIGHTING_FORMAT_RGBA8,
                            r.at(rgba8_at),
                            stride,
                            n,
                        ));
                    }
                    shade(&shader, &points, &outs);
                    let what = format!("{} stride {stride} n {n}", backend.name());
                    let (front, back) = if has_color { &colored } else { &white };
                    for i in 0..n {
                        let got: [f32; 4] = core::array::from_fn(|k| {
                            // SAFETY: reads 4 floats of the 20-byte row at byte offset 3.
                            unsafe {
                                sep.as_ptr()
                                    .cast::<u8>()
                                    .add(20 * i + 3 + 4 * k)
                                    .cast::<f32>()
                                    .read_unaligned()
                            }
                        });
                        assert_eq!(
                            got.map(f32::to_bits),
                            back[i].to_array().map(f32::to_bits),
                            "{what}: back primary #{i}"
                        );
                        if rgba8_at > 0 {
                            assert_eq!(r.bytes4(i, rgba8_at), rgba8(front[i]), "{what} #{i}");
                        }
                        assert_eq!(
                            r.floats(i, offsets[0])[..3],
                            pts[i].0.to_array().map(f32::to_bits),
                            "{what}: input #{i} untouched"
                        );
                    }
                }

                // Separate position and normal arrays, 12 bytes apart each, colors packed.
                let mut sep = vec![[f32::NAN; 4]; n];
                let points = GlLightingPoints {
                    count: n,
                    position: position.as_ptr().cast(),
                    position_stride: 12,
                    normal: normal.as_ptr().cast(),
                    normal_stride: 12,
                    color: color.as_ptr().cast(),
                    color_stride: 16,
                };
                let o = output(
                    GL_LIGHTING_STREAM_COLOR,
                    GL_LIGHTING_FORMAT_RGBA32F,
                    sep.as_mut_ptr().cast(),
                    16,
                    n,
                );
                shade(&shader, &points, &[o]);
                for i in 0..n {
                    assert_eq!(
                        sep[i].map(f32::to_bits),
                        front[i].to_array().map(f32::to_bits),
                        "{} separate n {n} #{i}",
                        backend.name()
                    );
                }
            }
        }
    }
}

#[test]
fn one_shader_shades_from_many_threads_at_once() {
    let file = scenarios();
    let state = file.scenario("spot8").unwrap().state.clone();
    let shader = c_shader(&state, c"portable");
    let vertices = file.generator.vertices(4 * N);
    let mut expected = vec![Vec4::ZERO; 4 * N];
    Shader::new(&state)
        .unwrap()
        .with_backend(gl_lighting::Backend::Portable)
        .unwrap()
        .shade(&vertices[..], &mut expected[..])
        .unwrap();
    let results: Vec<Vec<[f32; 4]>> = std::thread::scope(|scope| {
        let handles: Vec<_> = vertices
            .chunks(N)
            .map(|chunk| {
                let shader = &shader;
                scope.spawn(move || {
                    let v = c_vertices(chunk, None);
                    let mut out = vec![[0f32; 4]; chunk.len()];
                    let o = output(0, 0, out.as_mut_ptr().cast(), 16, chunk.len());
                    for _ in 0..20 {
                        shade(shader, &points_of(v.as_ptr(), v.len(), false), &[o]);
                    }
                    out
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let got: Vec<[f32; 4]> = results.concat();
    for i in 0..4 * N {
        assert_eq!(got[i], expected[i].to_array(), "#{i}");
    }
}

#[test]
fn the_last_error_is_per_thread() {
    // SAFETY: NULL is checked.
    assert_eq!(
        unsafe { gl_lighting_state_defaults(ptr::null_mut()) },
        GlLightingStatus::NullPointer
    );
    assert_eq!(last_error(), "out is NULL");
    let other = std::thread::spawn(|| {
        let before = last_error();
        // SAFETY: NULL is checked.
        unsafe { gl_lighting_shade(ptr::null(), ptr::null(), ptr::null(), 0) };
        (before, last_error())
    })
    .join()
    .unwrap();
    assert_eq!(other, (String::new(), "shader is NULL".to_owned()));
    assert_eq!(last_error(), "out is NULL");
}
