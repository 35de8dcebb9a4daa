//! `bench`: the throughput of Mesa's whole fixed-function vertex lighting on the five
//! benchmark scenarios (`gl_lighting::scenarios::BENCHMARK_SCENARIOS`), on the first n points of their
//! deterministic generator, in lit vertices per second.
//!
//! The points are drawn as `GL_POINTS` from a vertex buffer (positions and normals
//! interleaved, 24 bytes a vertex, as the generator lays them out) with the scenario's
//! lighting state, through the fixed-function fragment stage (so the lit colors are live),
//! after a projection that puts every point outside the clip volume: each vertex is
//! transformed and lit, then clipped, so nothing is rasterized. The time is from
//! `glDrawArrays` to the end of `glFinish`, the median of several draws after one that
//! compiles the program. llvmpipe runs vertex processing in the calling thread; its
//! rasterizer threads are set to none (`LP_NUM_THREADS=0`) so that the process uses one
//! core.

use crate::Args;
use crate::draw::{Renderer, set_state};
use crate::gl::*;
use gl_lighting::scenarios::ScenarioFile;
use std::time::Instant;

pub fn main(args: &Args) -> Result<bool, String> {
    args.check_known(&["n", "repeat", "driver"])?;
    crate::select_driver(args.get("driver"))?;
    if std::env::var_os("LP_NUM_THREADS").is_none() {
        // SAFETY: main's thread only, before Mesa is loaded (as in select_driver).
        unsafe { std::env::set_var("LP_NUM_THREADS", "0") };
    }
    let file = ScenarioFile::benchmark();
    let n: usize = args.number("n", file.n_default)?;
    let repeat: usize = args.number("repeat", 5)?.max(1);
    let vertices = file.generator.vertices(n);
    let data: Vec<f32> = vertices
        .iter()
        .flat_map(|v| v.position.into_iter().chain(v.normal))
        .collect();
    let renderer = Renderer::new()?;
    let gl = &renderer.gl;
    let f = &gl.f;
    println!("driver: {}", renderer.describe());
    println!("n = {n}, median of {repeat} draws; million lit vertices per second:");
    let mut buffer = 0;
    // SAFETY: the context is current; `data` is n*6 floats, copied by glBufferData; the
    // attribute pointers are offsets into the bound buffer, within its 24*n bytes.
    unsafe {
        (f.glGenBuffers)(1, &mut buffer);
        (f.glBindBuffer)(GL_ARRAY_BUFFER, buffer);
        (f.glBufferData)(
            GL_ARRAY_BUFFER,
            (data.len() * 4) as isize,
            data.as_ptr().cast(),
            GL_STATIC_DRAW,
        );
        (f.glEnableClientState)(GL_VERTEX_ARRAY);
        (f.glEnableClientState)(GL_NORMAL_ARRAY);
        (f.glVertexPointer)(3, GL_FLOAT, 24, core::ptr::null());
        (f.glNormalPointer)(GL_FLOAT, 24, 12 as *const _);
        (f.glViewport)(0, 0, 1, 1);
    }
    for scenario in &file.scenarios {
        set_state(gl, &scenario.state);
        // Every point at clip (3, 0, 0, 1), outside the volume: lit, then clipped.
        let m = [
            0.0f32, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 3.0, 0.0, 0.0, 1.0,
        ];
        let mut times = Vec::with_capacity(repeat);
        for k in 0..=repeat {
            let start = Instant::now();
            // SAFETY: the context is current; the arrays set above hold n vertices.
            unsafe {
                (f.glMatrixMode)(GL_PROJECTION);
                (f.glLoadMatrixf)(m.as_ptr());
                (f.glDrawArrays)(GL_POINTS, 0, n as GLsizei);
                (f.glFinish)();
            }
            // The first draw compiles the lighting program for this state.
            if k > 0 {
                times.push(start.elapsed().as_secs_f64());
            }
        }
        gl.check("drawing")?;
        times.sort_by(f64::total_cmp);
        let t = times[times.len() / 2];
        println!(
            "  {:<8} {:8.1}  ({:.1} ms a draw)",
            scenario.name,
            n as f64 / t / 1e6,
            t * 1e3
        );
    }
    // SAFETY: the context is current; the buffer was generated above.
    unsafe {
        (f.glDisableClientState)(GL_VERTEX_ARRAY);
        (f.glDisableClientState)(GL_NORMAL_ARRAY);
        (f.glBindBuffer)(GL_ARRAY_BUFFER, 0);
        (f.glDeleteBuffers)(1, &buffer);
    }
    Ok(true)
}
