//! A successful `gl_lighting_shade` / `gl_lighting_shade_object` call allocates nothing,
//! validation included: one output or sixteen, packed or strided, in place, full and
//! partial groups, with and without color material. A counting global allocator records
//! each thread's allocations, so tests running in parallel do not see each other's. (A
//! failing call may allocate: its message is formatted.)

use gl_lighting::glam::{Vec3, Vec4};
use gl_lighting::scenarios::ScenarioFile;
use gl_lighting::{ColorMaterial, Light, LightingState};
use gl_lighting_capi::*;
use std::ptr;

#[path = "../../tests/common/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::allocations;

/// `{ position, normal, color_in, color_out, rgba8 }`: inputs and outputs in one struct.
#[derive(Clone, Copy, Default)]
#[repr(C)]
struct CVertex {
    position: [f32; 3],
    normal: [f32; 3],
    color_in: [f32; 4],
    color_out: [f32; 4],
    rgba8: [u8; 4],
}

#[test]
fn a_successful_call_allocates_nothing() {
    let file = ScenarioFile::benchmark();
    let mut cm = LightingState::with_lights([Light::light0()]);
    cm.color_material = Some(ColorMaterial::default());
    let states = [file.scenario("spot8").unwrap().state.clone(), cm];
    for state in &states {
        let owned = OwnedState::new(state);
        let mut shader = ptr::null_mut();
        // SAFETY: a valid state whose lights live in `owned`, a valid out pointer.
        let status = unsafe { gl_lighting_shader_new(owned.get(), &mut shader) };
        assert_eq!(status, GlLightingStatus::Ok);
        let mut t = GlLightingTransform {
            modelview: [0.0; 16],
            projection: [0.0; 16],
            rescale_normal: 0,
        };
        // SAFETY: a valid out pointer.
        assert_eq!(
            unsafe { gl_lighting_transform_defaults(&mut t) },
            GlLightingStatus::Ok
        );
        for n in [0usize, 1, 13, 16, 1000] {
            let mut v: Vec<CVertex> = file
                .generator
                .vertices(n)
                .iter()
                .map(|p| CVertex {
                    position: p.position,
                    normal: p.normal,
                    color_in: [0.5, 0.25, 1.0, 1.0],
                    ..CVertex::default()
                })
                .collect();
            let mut packed = vec![Vec4::ZERO; n];
            let positions: Vec<Vec3> = v.iter().map(|c| Vec3::from(c.position)).collect();
            let base = v.as_mut_ptr().cast::<u8>();
            let stride = size_of::<CVertex>();
            // Field offsets within the first record (or past an empty array's start,
            // never read).
            let at = |offset: usize| base.wrapping_add(offset);
            let points = GlLightingPoints {
                count: n,
                position: at(0).cast(),
                position_stride: stride,
                normal: at(12).cast(),
                normal_stride: stride,
                color: at(24).cast(),
                color_stride: stride,
            };
            let separate = GlLightingPoints {
                position: positions.as_ptr().cast(),
                position_stride: 12,
                ..points
            };
            let out = |stream, format, data: *mut u8, stride| GlLightingOutput {
                stream,
                format,
                data: data.cast(),
                stride,
                count: n,
            };
            let mut outputs = vec![
                out(
                    0,
                    GL_LIGHTING_FORMAT_RGBA32F,
                    packed.as_mut_ptr().cast(),
                    16,
                ),
                out(0, GL_LIGHTING_FORMAT_RGBA32F, at(40), stride),
                out(0, GL_LIGHTING_FORMAT_RGBA8, at(56), stride),
            ];
            for stream in 0..6 {
                outputs.push(out(stream, GL_LIGHTING_FORMAT_RGBA32F, at(40), stride));
                outputs.push(out(stream, GL_LIGHTING_FORMAT_RGBA8, at(56), stride));
            }
            outputs.push(out(0, GL_LIGHTING_FORMAT_RGBA8, at(56), stride));
            assert_eq!(outputs.len(), GL_LIGHTING_MAX_OUTPUTS);
            for p in [&points, &separate] {
                for k in [1, 3, GL_LIGHTING_MAX_OUTPUTS] {
                    let before = allocations();
                    // SAFETY: every stream points into live arrays of n elements.
                    let (a, b) = unsafe {
                        (
                            gl_lighting_shade(shader, p, outputs.as_ptr(), k),
                            gl_lighting_shade_object(shader, &t, p, outputs.as_ptr(), k),
                        )
                    };
                    let made = allocations() - before;
                    assert_eq!((a, b), (GlLightingStatus::Ok, GlLightingStatus::Ok));
                    assert_eq!(made, 0, "{n} points, {k} outputs: {made} allocations");
                }
            }
            assert!(n == 0 || packed[0].w > 0.0);
        }
        // SAFETY: made above, freed once.
        unsafe { gl_lighting_shader_free(shader) };
    }
}
