//! Fuzz target `capi`: the C entry points (`gl_lighting_shader_new*`, `gl_lighting_shade`,
//! `gl_lighting_shade_object`) called as a C program would, with everything a C program
//! controls taken from the input: the state struct (any bit patterns in its floats and
//! enumerants, up to 9 lights, a NULL light array), the backend name, the transform, the
//! point count (up to 100, or one whose byte extent overflows), and the streams: positions,
//! normals, colors and up to 18 outputs at random offsets and strides (any stride, odd
//! ones included, or too small) inside ONE arena, so they overlap each other at random.
//! The arena is exactly as long as the furthest extent, and the output descriptors sit at
//! an odd address, so AddressSanitizer sees any read or write past what a call may touch.
//!
//! The oracle, for each call:
//! - no crash, no sanitizer report, never `GL_LIGHTING_STATUS_PANIC`;
//! - the status is `OK` exactly when the call is valid by the header's rules (checked here
//!   independently: NULLs, strides, extents, counts, enumerants, 1 to 16 outputs, the
//!   transform), and otherwise one of the statuses its faults call for, with a message;
//! - on an error, no byte of the arena changed; on success, no byte outside the outputs'
//!   color elements changed (the bytes between elements are never written);
//! - on success, where no output element overlaps an input element or another output's,
//!   every color is, bit for bit (any NaN equal to any NaN), what the crate's own driver
//!   gives for the same points on the same backend (`AosPoints` in, `Vec4` out, RGBA8 by
//!   `rgba8`): the crate promises the same bits for every layout and in every group;
//! - there, for eye-space points with finite inputs, every float color is finite, and in
//!   [0, 1] when `clamp_vertex_color` is on (the crate saturates instead of overflowing).

#![no_main]

use gl_lighting::glam::{Mat4, Vec3, Vec4};
use gl_lighting::transform::{Transform, TransformState};
use gl_lighting::{
    AosPoints, Backend, ColorControl, ColorMaterial, ColorMaterialMode, ColorOutput, Face, Light,
    LightModel, LightingState, Material, Outputs, Shader, rgba8,
};
use gl_lighting_capi::*;
use std::ffi::{CStr, CString};
use std::ptr;

/// The input, read past its end as zeros.
struct Input<'a> {
    data: &'a [u8],
    at: usize,
}

impl Input<'_> {
    fn u8(&mut self) -> u8 {
        let b = self.data.get(self.at).copied().unwrap_or(0);
        self.at += 1;
        b
    }

    fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }

    fn bool(&mut self) -> bool {
        self.u8() & 1 == 1
    }

    /// A float: a boundary value, a moderate value or raw bits, by a tag byte.
    fn f32(&mut self) -> f32 {
        const BOUNDARY: [f32; 20] = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5,
            90.0,
            180.0,
            128.0,
            128.5,
            -1e-3,
            f32::MIN_POSITIVE,
            1e-45,
            f32::MAX,
            -f32::MAX,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            1e-19,
            1.8e19,
            2.0,
        ];
        match self.u8() {
            t @ 0..=19 => BOUNDARY[t as usize],
            20..=39 => f32::from_bits(self.u32()),
            _ => (self.u8() as i8) as f32 / 16.0,
        }
    }

    fn f32s<const N: usize>(&mut self) -> [f32; N] {
        core::array::from_fn(|_| self.f32())
    }

    /// An enumerant: one of `valid`, or any value.
    fn choice(&mut self, valid: &[u32]) -> u32 {
        let t = self.u8() as usize;
        if t < 224 {
            valid[t % valid.len()]
        } else {
            self.u32()
        }
    }

    /// An `i32` flag: 0, 1 or any value.
    fn flag(&mut self) -> i32 {
        match self.u8() {
            0..=119 => 0,
            120..=239 => 1,
            _ => self.u32() as i32,
        }
    }

    /// A stride for elements of `size` bytes: mostly at least `size` (a multiple of 4 or
    /// any), sometimes too small.
    fn stride(&mut self, size: usize) -> usize {
        match self.u8() {
            0..=15 => (self.u8() as usize) % size,
            16..=127 => size + 4 * (self.u8() as usize % 16),
            _ => size + self.u8() as usize % 80,
        }
    }
}

fn light(input: &mut Input) -> GlLightingLight {
    let mut l = GlLightingLight::from(if input.bool() {
        Light::light0()
    } else {
        Light::default()
    });
    // Each field kept, set to a moderate value or to any float, by a mask byte.
    let mask = input.u8();
    if mask & 1 != 0 {
        l.ambient = input.f32s();
    }
    if mask & 2 != 0 {
        l.diffuse = input.f32s();
        l.specular = input.f32s();
    }
    if mask & 4 != 0 {
        l.position = input.f32s();
    }
    if mask & 8 != 0 {
        l.spot_direction = input.f32s();
    }
    if mask & 16 != 0 {
        l.spot_exponent = input.f32();
        l.spot_cutoff = input.f32();
    }
    if mask & 32 != 0 {
        l.constant_attenuation = input.f32();
        l.linear_attenuation = input.f32();
        l.quadratic_attenuation = input.f32();
    }
    l
}

fn material(input: &mut Input) -> GlLightingMaterial {
    let mut m = GlLightingMaterial::from(Material::default());
    let mask = input.u8();
    if mask & 1 != 0 {
        m.ambient = input.f32s();
        m.diffuse = input.f32s();
    }
    if mask & 2 != 0 {
        m.specular = input.f32s();
        m.emission = input.f32s();
    }
    if mask & 4 != 0 {
        m.shininess = input.f32();
    }
    m
}

/// The Rust state of a C state the C API accepted (its enumerants are then valid).
fn rust_state(s: &GlLightingState, lights: &[GlLightingLight]) -> LightingState {
    let cm = &s.color_material;
    let color_material = (cm.enabled != 0).then(|| ColorMaterial {
        face: match cm.face {
            GL_LIGHTING_FRONT => Face::Front,
            GL_LIGHTING_BACK => Face::Back,
            _ => Face::FrontAndBack,
        },
        mode: match cm.mode {
            GL_LIGHTING_EMISSION => ColorMaterialMode::Emission,
            GL_LIGHTING_AMBIENT => ColorMaterialMode::Ambient,
            GL_LIGHTING_DIFFUSE => ColorMaterialMode::Diffuse,
            GL_LIGHTING_SPECULAR => ColorMaterialMode::Specular,
            _ => ColorMaterialMode::AmbientAndDiffuse,
        },
    });
    LightingState {
        light_model: LightModel {
            ambient: Vec4::from_array(s.light_model.ambient),
            local_viewer: s.light_model.local_viewer != 0,
            two_side: s.light_model.two_side != 0,
            color_control: if s.light_model.color_control == GL_LIGHTING_SEPARATE_SPECULAR_COLOR {
                ColorControl::SeparateSpecularColor
            } else {
                ColorControl::SingleColor
            },
        },
        material: s.material.into(),
        back_material: Some(s.back_material.into()),
        lights: lights[..s.light_count].iter().map(|&l| l.into()).collect(),
        color_material,
        normalize: s.normalize != 0,
        clamp_vertex_color: s.clamp_vertex_color != 0,
    }
}

/// One stream as the harness chose it: where in the arena (or NULL, or a pointer near the
/// end of the address space), its stride and element size.
#[derive(Clone, Copy, Debug)]
enum Place {
    Null,
    /// Byte offset in the arena.
    Arena(usize),
    /// `usize::MAX - k`: any extent of a point or more wraps around the address space.
    End(usize),
}

#[derive(Clone, Copy, Debug)]
struct Stream {
    place: Place,
    stride: usize,
    size: usize,
}

/// The bytes `n` elements of `size` bytes span at `stride`, within `PTRDIFF_MAX`.
fn extent(n: usize, stride: usize, size: usize) -> Option<usize> {
    match n {
        0 => Some(0),
        n => (n - 1)
            .checked_mul(stride)
            .and_then(|b| b.checked_add(size))
            .filter(|&b| b <= isize::MAX as usize),
    }
}

impl Stream {
    fn choose(input: &mut Input, size: usize, nullable: bool) -> Stream {
        let place = match input.u8() {
            0..=5 if nullable => Place::Null,
            6 => Place::End(input.u8() as usize % 8),
            t if t < 160 => Place::Arena(4 * (input.u8() as usize)),
            _ => Place::Arena(input.u8() as usize + 256 * (input.u8() as usize % 4)),
        };
        Stream {
            place,
            stride: input.stride(size),
            size,
        }
    }

    /// The status this stream calls for with `n` elements, or `None` when it is valid.
    fn fault(&self, n: usize) -> Option<GlLightingStatus> {
        if matches!(self.place, Place::Null) {
            return Some(GlLightingStatus::NullPointer);
        }
        if self.stride < self.size {
            return Some(GlLightingStatus::InvalidStride);
        }
        let Some(bytes) = extent(n, self.stride, self.size) else {
            return Some(GlLightingStatus::SizeOverflow);
        };
        match self.place {
            Place::End(k) if bytes > k => Some(GlLightingStatus::SizeOverflow),
            _ => None,
        }
    }

    /// The arena bytes its `n` elements end at, when it is in the arena and valid.
    fn end(&self, n: usize) -> usize {
        match (self.place, self.fault(n)) {
            (Place::Arena(offset), None) => offset + extent(n, self.stride, self.size).unwrap(),
            _ => 0,
        }
    }

    fn ptr(&self, arena: *mut u8) -> *mut u8 {
        match self.place {
            Place::Null => ptr::null_mut(),
            Place::Arena(offset) => arena.wrapping_add(offset),
            Place::End(k) => ptr::without_provenance_mut(usize::MAX - k),
        }
    }

    /// The byte range of element `i` in the arena.
    fn element(&self, i: usize) -> core::ops::Range<usize> {
        match self.place {
            Place::Arena(offset) => {
                let start = offset + i * self.stride;
                start..start + self.size
            }
            _ => 0..0,
        }
    }

    fn floats<const N: usize>(&self, arena: &[u8], i: usize) -> [f32; N] {
        let start = self.element(i).start;
        core::array::from_fn(|k| {
            f32::from_ne_bytes(arena[start + 4 * k..start + 4 * k + 4].try_into().unwrap())
        })
    }
}

/// An output as chosen: its descriptor values and where its colors go.
#[derive(Clone, Copy, Debug)]
struct Out {
    stream: u32,
    format: u32,
    data: Stream,
    count: usize,
}

/// Fills the arena with mostly moderate floats (as a C program's vertices), from a seed.
fn fill(arena: &mut [u8], mut seed: u64, raw: bool) {
    for word in arena.chunks_mut(4) {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        let f = if raw && seed % 8 == 0 {
            f32::from_bits((seed >> 32) as u32)
        } else {
            ((seed >> 40) as i16) as f32 / 4096.0
        };
        let bytes = f.to_ne_bytes();
        word.copy_from_slice(&bytes[..word.len()]);
    }
}

fn same_bits(a: f32, b: f32) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

fn last_error() -> String {
    // SAFETY: a NUL-terminated string valid until the next failing call on this thread.
    unsafe { CStr::from_ptr(gl_lighting_last_error()) }
        .to_string_lossy()
        .into_owned()
}

fn run(data: &[u8]) {
    let mut input = Input { data, at: 0 };

    // The state, with any bit patterns.
    let mut state = GlLightingState::default();
    state.light_model.ambient = if input.bool() {
        input.f32s()
    } else {
        state.light_model.ambient
    };
    state.light_model.local_viewer = input.flag();
    state.light_model.two_side = input.flag();
    state.light_model.color_control = input.choice(&[
        GL_LIGHTING_SINGLE_COLOR,
        GL_LIGHTING_SEPARATE_SPECULAR_COLOR,
    ]);
    state.material = material(&mut input);
    state.back_material = material(&mut input);
    state.color_material = GlLightingColorMaterial {
        enabled: input.flag(),
        face: input.choice(&[
            GL_LIGHTING_FRONT,
            GL_LIGHTING_BACK,
            GL_LIGHTING_FRONT_AND_BACK,
        ]),
        mode: input.choice(&[
            GL_LIGHTING_EMISSION,
            GL_LIGHTING_AMBIENT,
            GL_LIGHTING_DIFFUSE,
            GL_LIGHTING_SPECULAR,
            GL_LIGHTING_AMBIENT_AND_DIFFUSE,
        ]),
    };
    state.normalize = input.flag();
    state.clamp_vertex_color = input.flag();
    let light_count = input.u8() as usize % 10;
    let lights: Vec<GlLightingLight> = (0..light_count).map(|_| light(&mut input)).collect();
    state.lights = if light_count > 0 && input.u8() == 0 {
        ptr::null()
    } else {
        lights.as_ptr()
    };
    state.light_count = light_count;

    // The shader, on a backend chosen by name (or by the default rule).
    let names = ["portable", "avx2", "avx512", "sse9"];
    let backend = input.u8() as usize % 6;
    let mut shader: *mut GlLightingShader = ptr::NonNull::dangling().as_ptr();
    // The state struct at an odd address: no alignment is required.
    let mut state_bytes = vec![0u8; 1 + size_of::<GlLightingState>()];
    let state_ptr = state_bytes[1..].as_mut_ptr().cast::<GlLightingState>();
    // SAFETY: the buffer holds a GlLightingState's bytes from its second byte.
    unsafe { state_ptr.write_unaligned(state) };
    let status = if backend < names.len() {
        let name = CString::new(names[backend]).unwrap();
        // SAFETY: a valid state (its lights in `lights`), a NUL-terminated name, a valid
        // out pointer.
        unsafe { gl_lighting_shader_new_with_backend(state_ptr, name.as_ptr(), &mut shader) }
    } else {
        // SAFETY: as above.
        unsafe { gl_lighting_shader_new(state_ptr, &mut shader) }
    };
    use GlLightingStatus as S;
    if status != S::Ok {
        assert!(
            matches!(
                status,
                S::NullPointer | S::InvalidState | S::InvalidEnum | S::InvalidBackend
            ),
            "gl_lighting_shader_new: status {status:?} ({})",
            last_error()
        );
        assert!(shader.is_null(), "a failed gl_lighting_shader_new leaves *out NULL");
        assert!(!last_error().is_empty());
        if status == S::InvalidBackend {
            let name = names[backend];
            assert!(
                Backend::from_name(name).is_err_and(|_| name == "sse9")
                    || !Backend::from_name(name).unwrap().is_supported(),
                "{name} refused: {}",
                last_error()
            );
        }
        return;
    }
    assert!(!shader.is_null());
    // The crate agrees that the state is valid, and the shader is on the backend asked for.
    // SAFETY: a live shader.
    let backend_name = unsafe { CStr::from_ptr(gl_lighting_shader_backend(shader)) };
    let backend_used = Backend::from_name(backend_name.to_str().unwrap()).unwrap();
    if backend < 3 {
        assert_eq!(backend_used.name(), names[backend]);
    }
    assert!(!state.lights.is_null() || light_count == 0);
    let rust = Shader::new(&rust_state(&state, &lights))
        .expect("the crate accepts what the C API accepted")
        .with_backend(backend_used)
        .expect("the same backend");

    // Several calls per input on the same shader.
    for _ in 0..1 + input.u8() % 3 {
        call(&mut input, shader, &rust, &state);
    }
    // SAFETY: made above, freed once.
    unsafe { gl_lighting_shader_free(shader) };
}

fn call(input: &mut Input, shader: *mut GlLightingShader, rust: &Shader, state: &GlLightingState) {
    use GlLightingStatus as S;
    let huge = input.u8() < 8;
    let n = if huge {
        // A count whose extents overflow (or not, for a stride of 1).
        [usize::MAX, usize::MAX / 12, isize::MAX as usize / 16 + 1, usize::MAX / 2][input.u8() as usize % 4]
    } else {
        input.u8() as usize % 101
    };
    let mut position = Stream::choose(input, 12, true);
    if huge {
        // Then the position stream's extent overflows whatever the count (if it is not
        // refused for another reason first), so the call never reads the points.
        position.stride = position.stride.max(32);
    }
    let normal = Stream::choose(input, 12, true);
    let color = Stream::choose(input, 16, true);
    let output_count = match input.u8() {
        0..=3 => 0,
        4..=7 => 17 + input.u8() as usize % 2,
        8 => usize::MAX / 4,
        t => 1 + t as usize % 6 + if t > 240 { 10 } else { 0 },
    };
    let described = output_count.min(18);
    let outs: Vec<Out> = (0..described)
        .map(|_| {
            let stream = input.choice(&[0, 1, 2, 3, 4, 5]);
            let format = input.choice(&[GL_LIGHTING_FORMAT_RGBA32F, GL_LIGHTING_FORMAT_RGBA8]);
            let size = if format == GL_LIGHTING_FORMAT_RGBA8 { 4 } else { 16 };
            let data = Stream::choose(input, size, true);
            let count = match input.u8() {
                0..=5 => n.wrapping_add(1),
                6..=9 => n.wrapping_sub(1),
                _ => n,
            };
            Out {
                stream,
                format,
                data,
                count,
            }
        })
        .collect();
    let object = input.bool();
    let transform = object.then(|| {
        let mut t = GlLightingTransform {
            modelview: Mat4::IDENTITY.to_cols_array(),
            projection: Mat4::IDENTITY.to_cols_array(),
            rescale_normal: input.flag(),
        };
        let mask = input.u8();
        for k in 0..16 {
            if mask & 1 != 0 && input.u8() < 64 {
                t.modelview[k] = input.f32();
            }
            if mask & 2 != 0 && input.u8() < 16 {
                t.projection[k] = input.f32();
            }
        }
        t
    });
    let null_transform = object && input.u8() < 4;
    let null_points = input.u8() == 255;

    // The arena: exactly as long as the furthest valid extent (at least a byte; with a
    // huge count the call is refused unread, and the arena is any size).
    let mut streams = vec![position, normal];
    let colors_read = rust.uses_point_colors() && !matches!(color.place, Place::Null);
    if !matches!(color.place, Place::Null) {
        streams.push(color);
    }
    let len = if huge {
        4096
    } else {
        streams
            .iter()
            .chain(outs.iter().map(|o| &o.data))
            .map(|s| s.end(n))
            .max()
            .unwrap_or(0)
            .max(1)
    };
    let mut arena = vec![0u8; len];
    let seed = u64::from(input.u32()) | 1;
    fill(&mut arena, seed, input.bool());
    let before = arena.clone();
    let base = arena.as_mut_ptr();

    // The descriptors, at odd addresses.
    let points = GlLightingPoints {
        count: n,
        position: position.ptr(base).cast_const().cast(),
        position_stride: position.stride,
        normal: normal.ptr(base).cast_const().cast(),
        normal_stride: normal.stride,
        color: color.ptr(base).cast_const().cast(),
        color_stride: color.stride,
    };
    let mut descriptors = vec![0u8; 1 + described * size_of::<GlLightingOutput>()];
    let outputs_ptr = descriptors[1..].as_mut_ptr().cast::<GlLightingOutput>();
    for (i, o) in outs.iter().enumerate() {
        let d = GlLightingOutput {
            stream: o.stream,
            format: o.format,
            data: o.data.ptr(base).cast(),
            stride: o.data.stride,
            count: o.count,
        };
        // SAFETY: the buffer holds `described` descriptors from its second byte.
        unsafe { outputs_ptr.add(i).write_unaligned(d) };
    }
    let mut points_bytes = vec![0u8; 1 + size_of::<GlLightingPoints>()];
    let points_ptr = points_bytes[1..].as_mut_ptr().cast::<GlLightingPoints>();
    // SAFETY: the buffer holds one GlLightingPoints from its second byte.
    unsafe { points_ptr.write_unaligned(points) };
    let mut transform_bytes = vec![0u8; 1 + size_of::<GlLightingTransform>()];
    let transform_ptr = transform_bytes[1..].as_mut_ptr().cast::<GlLightingTransform>();
    if let Some(t) = transform {
        // SAFETY: the buffer holds one GlLightingTransform from its second byte.
        unsafe { transform_ptr.write_unaligned(t) };
    }

    // The faults the call has, by the header's rules, each with the status it calls for.
    let mut faults: Vec<S> = Vec::new();
    let rust_transform = transform.map(|t| {
        Transform::new(&TransformState {
            modelview: Mat4::from_cols_array(&t.modelview),
            projection: Mat4::from_cols_array(&t.projection),
            rescale_normal: t.rescale_normal != 0,
        })
    });
    if null_transform {
        faults.push(S::NullPointer);
    } else if let Some(Err(_)) = &rust_transform {
        faults.push(S::InvalidTransform);
    }
    if null_points {
        faults.push(S::NullPointer);
    }
    match output_count {
        0 => faults.push(S::LengthMismatch),
        c if c > usize::MAX / 64 => faults.push(S::SizeOverflow),
        c if c > GL_LIGHTING_MAX_OUTPUTS => faults.push(S::LengthMismatch),
        _ => {}
    }
    for s in &streams {
        faults.extend(s.fault(n));
    }
    for o in &outs {
        if o.stream > 5 || o.format > 1 {
            faults.push(S::InvalidEnum);
        }
        if o.count != n {
            faults.push(S::LengthMismatch);
        }
        faults.extend(o.data.fault(n));
    }

    let shader_arg = if input.u8() == 255 {
        faults.push(S::NullPointer);
        ptr::null()
    } else {
        shader.cast_const()
    };
    let points_arg = if null_points {
        ptr::null()
    } else {
        points_ptr.cast_const()
    };
    let status = if object {
        let t = if null_transform {
            ptr::null()
        } else {
            transform_ptr.cast_const()
        };
        // SAFETY: every pointer is NULL, points into live buffers over the extents the
        // header asks for, or is one the checks above expect the call to refuse unread.
        unsafe { gl_lighting_shade_object(shader_arg, t, points_arg, outputs_ptr, output_count) }
    } else {
        // SAFETY: as above.
        unsafe { gl_lighting_shade(shader_arg, points_arg, outputs_ptr, output_count) }
    };
    let message = last_error();

    if status != S::Ok {
        assert_ne!(status, S::Panic, "internal error: {message}");
        assert!(
            faults.contains(&status),
            "status {status:?} ({message}), but the faults are {faults:?}"
        );
        assert!(!message.is_empty());
        assert!(arena == before, "a failed call wrote to the arena ({message})");
        return;
    }
    assert!(
        faults.is_empty(),
        "a call with faults {faults:?} succeeded: n {n}, streams {streams:?}, outputs {outs:?}"
    );

    // Only the outputs' color elements changed.
    let mut inputs = vec![position, normal];
    if colors_read {
        inputs.push(color);
    }
    // How many output elements hold each byte, and whether an input element does.
    let (mut written, mut read) = (vec![0u8; len], vec![false; len]);
    for i in 0..n {
        for o in &outs {
            for b in o.data.element(i) {
                written[b] = written[b].saturating_add(1);
            }
        }
        for s in &inputs {
            for b in s.element(i) {
                read[b] = true;
            }
        }
    }
    for (b, (&now, &was)) in arena.iter().zip(&before).enumerate() {
        assert!(
            written[b] > 0 || now == was,
            "byte {b} changed, but no output's element holds it"
        );
    }

    // Where nothing overlaps (an output element's bytes are in no input element and no
    // other output's element), the crate's own colors, bit for bit.
    let clean = (0..len).all(|b| written[b] == 0 || (written[b] == 1 && !read[b]));
    if !clean {
        return;
    }
    let pos: Vec<Vec3> = (0..n).map(|i| Vec3::from_array(position.floats(&before, i))).collect();
    let nor: Vec<Vec3> = (0..n).map(|i| Vec3::from_array(normal.floats(&before, i))).collect();
    let col: Vec<Vec4> = (0..n)
        .map(|i| {
            if colors_read {
                Vec4::from_array(color.floats(&before, i))
            } else {
                Vec4::ONE
            }
        })
        .collect();
    let aos = AosPoints {
        position: &pos,
        normal: &nor,
        color: Some(&col),
    };
    let mut expected: Vec<Vec<Vec4>> = vec![vec![Vec4::ZERO; n]; 6];
    {
        let mut outputs = Outputs::new();
        for (o, buf) in ColorOutput::ALL.into_iter().zip(expected.iter_mut()) {
            outputs = outputs.with(o, &mut buf[..]);
        }
        match &rust_transform {
            Some(Ok(t)) => rust.shade_object(t, &aos, &mut outputs),
            _ => rust.shade(&aos, &mut outputs),
        }
        .expect("equal lengths");
    }
    // What the crate documents: a finite input (what the state reads of a point) gives
    // finite colors. Eye space only: a finite object-space point may overflow the
    // modelview.
    let finite_input = |i: usize| {
        !object
            && pos[i].is_finite()
            && nor[i].is_finite()
            && (!rust.uses_point_colors() || col[i].is_finite())
    };
    let clamp = state.clamp_vertex_color != 0;
    for (k, o) in outs.iter().enumerate() {
        for i in 0..n {
            let want = expected[o.stream as usize][i];
            let e = o.data.element(i);
            if o.format == GL_LIGHTING_FORMAT_RGBA8 {
                assert_eq!(arena[e], rgba8(want), "outputs[{k}] #{i}");
            } else {
                let got = o.data.floats::<4>(&arena, i);
                let ok = (0..4).all(|c| same_bits(got[c], want[c]));
                assert!(ok, "outputs[{k}] #{i}: {got:?}, the crate gives {want}");
                if finite_input(i) {
                    assert!(
                        got.iter().all(|c| c.is_finite()),
                        "outputs[{k}] #{i}: {got:?} from finite input"
                    );
                    if clamp {
                        assert!(
                            got.iter().all(|&c| (0.0..=1.0).contains(&c)),
                            "outputs[{k}] #{i}: {got:?} with clamping"
                        );
                    }
                }
            }
        }
    }
}

libfuzzer_sys::fuzz_target!(|data: &[u8]| run(data));
