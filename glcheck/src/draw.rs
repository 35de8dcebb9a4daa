//! Draws a scene's vertices through OpenGL fixed-function lighting and reads the lit colors
//! back as floats, one vertex per pixel.
//!
//! Vertex i lands on pixel (i mod W, i div W) of two `GL_RGBA32F` color attachments; every
//! clamp of the read path is off (`GL_CLAMP_READ_COLOR`), the vertex clamp is the scene's,
//! and the fragment clamp follows it too, so that the color sum is clamped exactly when the
//! reference clamps it. Nothing is interpolated:
//!
//! - **Points** (`GL_POINTS`, size 1) give the front colors. Before each vertex the
//!   projection is loaded with a zero upper 3×3 and a translation to the pixel's center in
//!   normalized device coordinates, so every position lands on its own pixel; the
//!   projection takes no part in lighting (the modelview is the identity).
//! - **Flat-shaded triangles** give the back colors: points are always front-facing, so each
//!   vertex is the provoking (last) vertex of a clockwise triangle whose other two vertices
//!   only place it over the pixel, with the scissor box on that one pixel. With
//!   `GL_FLAT` the fragment takes the provoking vertex's color unchanged. The same
//!   triangles counter-clockwise give the front colors a second way, which must agree with
//!   the points bit for bit, and the back colors a third way under `glFrontFace(GL_CW)`,
//!   which must agree with the clockwise ones.
//! - **The secondary color**: a program with only a GLSL fragment shader (vertex processing
//!   stays fixed-function in the compatibility profile) writes `gl_Color` and
//!   `gl_SecondaryColor` to the two attachments; the fixed-function fragment stage writes
//!   the color sum. Where both exist they must agree bit for bit as well (primary +
//!   secondary, clamped as the scene says, equals the sum).

use crate::gl::*;
use gl_lighting::scene::{Scene, ShadeOutput};
use gl_lighting::state::{ColorMaterialMode, Face, LightingState, Material};
use gl_lighting::{ColorOutput, reference};
use glam::Vec4;

/// Pixels per row of the target.
const WIDTH: usize = 256;
/// What the target is cleared to: a pixel that still holds it was never drawn.
pub const SENTINEL: f32 = -12345.0;

const FRAGMENT_SHADER: &str = "#version 120\n\
    void main() {\n\
        gl_FragData[0] = gl_Color;\n\
        gl_FragData[1] = gl_SecondaryColor;\n\
    }\n";

/// How the vertices are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Primitive {
    /// One `GL_POINTS` vertex per pixel (front colors only).
    Points,
    /// Counter-clockwise flat triangles (front colors).
    FrontTriangles,
    /// Clockwise flat triangles (back colors).
    BackTriangles,
    /// Counter-clockwise flat triangles with `glFrontFace(GL_CW)`: the back colors a second
    /// way.
    BackByFrontFace,
}

/// Which fragment stage writes the pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fragment {
    /// Fixed function: the color sum, to attachment 0.
    FixedFunction,
    /// The GLSL shader: `gl_Color` to attachment 0, `gl_SecondaryColor` to attachment 1.
    Shader,
}

/// A context prepared for drawing scenes: the fragment shader and nothing else.
pub struct Renderer {
    pub gl: Gl,
    program: GLuint,
}

/// The colors of a scene and the method's own consistency checks.
pub struct Rendered {
    /// The streams the scene's state produces, in the output format.
    pub output: ShadeOutput,
    /// Values where two ways of reading the same color disagreed (none if the method adds
    /// no error), each as a description.
    pub method_mismatches: Vec<String>,
    /// The number of values the consistency checks compared.
    pub method_values: usize,
}

/// Whether two readings agree: bit for bit, except that 0 and -0 are the same value (the
/// sign of a zero sum is not part of the lighting result; Mesa's two primitives differ
/// there) and NaN matches NaN.
fn same(a: [f32; 4], b: [f32; 4]) -> bool {
    a.iter()
        .zip(&b)
        .all(|(x, y)| x.to_bits() == y.to_bits() || x == y || x.is_nan() && y.is_nan())
}

impl Renderer {
    /// Loads OSMesa and compiles the fragment shader.
    pub fn new() -> Result<Self, String> {
        let gl = Gl::load()?;
        let program = compile_program(&gl)?;
        Ok(Self { gl, program })
    }

    /// `GL_RENDERER` and `GL_VERSION`.
    pub fn describe(&self) -> String {
        format!(
            "{} / {} / {}",
            self.gl.string(GL_RENDERER),
            self.gl.string(GL_VERSION),
            self.gl.string(GL_VENDOR)
        )
    }

    /// Draws every vertex of `scene` and reads back each stream its state produces; with
    /// `self_check`, also the second readings of the front colors that check the method.
    pub fn render(&self, scene: &Scene, self_check: bool) -> Result<Rendered, String> {
        let n = scene.vertices.len();
        let state = &scene.state;
        let separate = state.light_model.separate_specular();
        let two_side = state.light_model.two_side;
        let target = Target::new(&self.gl, n)?;
        set_state(&self.gl, state);
        self.gl.check("setting the lighting state")?;

        let mut out = ShadeOutput {
            colors: Vec::new(),
            primary: None,
            secondary: None,
            back_colors: None,
            back_primary: None,
            back_secondary: None,
        };
        let [colors, _] = self.pass(scene, &target, Primitive::Points, Fragment::FixedFunction)?;
        out.colors = colors;
        let mut mismatches = Vec::new();
        let mut values = 0;
        let mut compare = |what: &str, a: &[[f32; 4]], b: &[[f32; 4]]| {
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                values += 4;
                if !same(*x, *y) {
                    mismatches.push(format!("{what}: vertex {i}: {x:?} vs {y:?}"));
                }
            }
        };
        if separate || self_check {
            let [pri, sec] = self.pass(scene, &target, Primitive::Points, Fragment::Shader)?;
            if self_check {
                let sum: Vec<[f32; 4]> = pri
                    .iter()
                    .zip(&sec)
                    .map(|(p, s)| {
                        let c = Vec4::new(p[0] + s[0], p[1] + s[1], p[2] + s[2], p[3]);
                        let c = if state.clamp_vertex_color {
                            c.clamp(Vec4::ZERO, Vec4::ONE)
                        } else {
                            c
                        };
                        c.to_array()
                    })
                    .collect();
                compare(
                    "fixed-function color sum vs shader primary + secondary (points)",
                    &out.colors,
                    &sum,
                );
                let [tri, _] = self.pass(
                    scene,
                    &target,
                    Primitive::FrontTriangles,
                    Fragment::FixedFunction,
                )?;
                compare(
                    "front color sum: points vs flat triangles",
                    &out.colors,
                    &tri,
                );
                let [tpri, tsec] =
                    self.pass(scene, &target, Primitive::FrontTriangles, Fragment::Shader)?;
                compare("front primary: points vs flat triangles", &pri, &tpri);
                compare("front secondary: points vs flat triangles", &sec, &tsec);
            }
            if separate {
                out.primary = Some(pri);
                out.secondary = Some(sec);
            }
        }
        if two_side {
            let [back, _] = self.pass(
                scene,
                &target,
                Primitive::BackTriangles,
                Fragment::FixedFunction,
            )?;
            // Where color material tracks only the back face, Mesa's back colors are partly
            // garbage that changes with the draw (the campaign's back-color-material class):
            // no second reading can agree there.
            let garbage = state
                .color_material
                .is_some_and(|cm| cm.face == Face::Back && cm.mode != ColorMaterialMode::Emission);
            if self_check && !garbage {
                let [again, _] = self.pass(
                    scene,
                    &target,
                    Primitive::BackByFrontFace,
                    Fragment::FixedFunction,
                )?;
                compare(
                    "back color sum: clockwise triangles vs glFrontFace(GL_CW)",
                    &back,
                    &again,
                );
            }
            out.back_colors = Some(back);
            if separate {
                let [bpri, bsec] =
                    self.pass(scene, &target, Primitive::BackTriangles, Fragment::Shader)?;
                out.back_primary = Some(bpri);
                out.back_secondary = Some(bsec);
            }
        }
        target.delete(&self.gl);
        Ok(Rendered {
            output: out,
            method_mismatches: mismatches,
            method_values: values,
        })
    }

    /// One pass: every vertex drawn as `primitive`, both attachments read back.
    fn pass(
        &self,
        scene: &Scene,
        target: &Target,
        primitive: Primitive,
        fragment: Fragment,
    ) -> Result<[Vec<[f32; 4]>; 2], String> {
        let f = &self.gl.f;
        let n = scene.vertices.len();
        let (w, h) = (target.width, target.height);
        let attachments = [GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT0 + 1];
        // SAFETY: the context is current; `attachments` outlives the call.
        unsafe {
            (f.glBindFramebuffer)(GL_FRAMEBUFFER, target.fbo);
            (f.glDrawBuffers)(2, attachments.as_ptr());
            (f.glViewport)(0, 0, w as GLsizei, h as GLsizei);
            (f.glDisable)(GL_SCISSOR_TEST);
            (f.glClearColor)(SENTINEL, SENTINEL, SENTINEL, SENTINEL);
            (f.glClear)(GL_COLOR_BUFFER_BIT);
            (f.glUseProgram)(match fragment {
                Fragment::FixedFunction => 0,
                Fragment::Shader => self.program,
            });
            if fragment == Fragment::FixedFunction {
                // The fixed-function stage writes only the first draw buffer.
                (f.glDrawBuffers)(1, attachments.as_ptr());
            }
            match primitive {
                Primitive::Points => (f.glShadeModel)(GL_SMOOTH),
                _ => {
                    (f.glShadeModel)(GL_FLAT);
                    (f.glEnable)(GL_SCISSOR_TEST);
                }
            }
            (f.glFrontFace)(if primitive == Primitive::BackByFrontFace {
                GL_CW
            } else {
                GL_CCW
            });
            (f.glMatrixMode)(GL_PROJECTION);
        }
        // Pixel sizes in normalized device coordinates.
        let (px, py) = (2.0 / w as f32, 2.0 / h as f32);
        // The other two triangle vertices sit this far from the provoking one (eye units,
        // mapped 1:1 to NDC): several pixels in both directions.
        let d = 8.0 * px.max(py);
        for (i, v) in scene.vertices.iter().enumerate() {
            let (x, y) = (i % w, i / w);
            let cx = (x as f32 + 0.5) * px - 1.0;
            let cy = (y as f32 + 0.5) * py - 1.0;
            let c = v.color.unwrap_or(reference::DEFAULT_COLOR);
            let (p, nrm) = (v.position, v.normal);
            // SAFETY: the context is current; the matrix is 16 floats on the stack; every
            // call between glBegin and glEnd is one GL allows there.
            unsafe {
                match primitive {
                    Primitive::Points => {
                        let m = [
                            0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, cx, cy,
                            0.0, 1.0,
                        ];
                        (f.glLoadMatrixf)(m.as_ptr());
                        (f.glBegin)(GL_POINTS);
                        (f.glColor4f)(c.x, c.y, c.z, c.w);
                        (f.glNormal3f)(nrm.x, nrm.y, nrm.z);
                        (f.glVertex3f)(p.x, p.y, p.z);
                        (f.glEnd)();
                    }
                    Primitive::FrontTriangles
                    | Primitive::BackTriangles
                    | Primitive::BackByFrontFace => {
                        (f.glScissor)(x as GLint, y as GLint, 1, 1);
                        // clip = (x, y) + (a, b): the provoking vertex two pixels below and
                        // left of the pixel's center, the others d to the right and above.
                        let a = (cx - 2.0 * px) - p.x;
                        let b = (cy - 2.0 * py) - p.y;
                        let m = [
                            1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, a, b, 0.0,
                            1.0,
                        ];
                        (f.glLoadMatrixf)(m.as_ptr());
                        let right = (p.x + d, p.y);
                        let up = (p.x, p.y + d);
                        let (first, second) = if primitive != Primitive::BackTriangles {
                            (right, up)
                        } else {
                            (up, right)
                        };
                        (f.glBegin)(GL_TRIANGLES);
                        (f.glColor4f)(c.x, c.y, c.z, c.w);
                        (f.glNormal3f)(nrm.x, nrm.y, nrm.z);
                        (f.glVertex3f)(first.0, first.1, p.z);
                        (f.glVertex3f)(second.0, second.1, p.z);
                        (f.glVertex3f)(p.x, p.y, p.z);
                        (f.glEnd)();
                    }
                }
            }
        }
        // SAFETY: the context is current.
        unsafe { (f.glFrontFace)(GL_CCW) };
        self.gl.check("drawing")?;
        let mut result = [Vec::new(), Vec::new()];
        let reads = match fragment {
            Fragment::FixedFunction => 1,
            Fragment::Shader => 2,
        };
        for (k, out) in result.iter_mut().enumerate().take(reads) {
            let mut buf = vec![0f32; w * h * 4];
            // SAFETY: the context is current; `buf` holds w*h RGBA floats, exactly what
            // glReadPixels writes with the default pack alignment (4 divides 16).
            unsafe {
                (f.glReadBuffer)(attachments[k]);
                (f.glReadPixels)(
                    0,
                    0,
                    w as GLsizei,
                    h as GLsizei,
                    GL_RGBA,
                    GL_FLOAT,
                    buf.as_mut_ptr().cast(),
                );
            }
            self.gl.check("reading the pixels")?;
            *out = buf
                .chunks_exact(4)
                .take(n)
                .map(|c| [c[0], c[1], c[2], c[3]])
                .collect();
            if let Some(i) = out.iter().position(|c| c.contains(&SENTINEL)) {
                return Err(format!(
                    "{primitive:?}/{fragment:?}: vertex {i} wrote no pixel (or wrote {SENTINEL})"
                ));
            }
        }
        Ok(result)
    }
}

/// Sets the whole fixed-function lighting state of `state`.
pub fn set_state(gl: &Gl, state: &LightingState) {
    let f = &gl.f;
    let bool_enum = |b: bool| if b { GL_TRUE } else { GL_FALSE } as GLenum;
    // SAFETY: the context is current; every pointer is to an array of the length the
    // call reads (4 floats, 3 for the spot direction), alive for the call.
    unsafe {
        (f.glDisable)(GL_DITHER);
        (f.glDisable)(GL_CULL_FACE);
        (f.glDisable)(GL_DEPTH_TEST);
        (f.glFrontFace)(GL_CCW);
        (f.glProvokingVertex)(GL_LAST_VERTEX_CONVENTION);
        (f.glPointSize)(1.0);
        // Lights' positions and directions are transformed by the modelview when set:
        // with the identity they are the scene's eye coordinates.
        (f.glMatrixMode)(GL_MODELVIEW);
        (f.glLoadIdentity)();
        (f.glEnable)(GL_LIGHTING);
        let m = &state.light_model;
        (f.glLightModelfv)(GL_LIGHT_MODEL_AMBIENT, m.ambient.to_array().as_ptr());
        (f.glLightModeli)(GL_LIGHT_MODEL_LOCAL_VIEWER, m.local_viewer as GLint);
        (f.glLightModeli)(GL_LIGHT_MODEL_TWO_SIDE, m.two_side as GLint);
        (f.glLightModeli)(
            GL_LIGHT_MODEL_COLOR_CONTROL,
            if m.separate_specular() {
                GL_SEPARATE_SPECULAR_COLOR
            } else {
                GL_SINGLE_COLOR
            } as GLint,
        );
        (f.glDisable)(GL_COLOR_MATERIAL);
        let material = |face: GLenum, mat: &Material| {
            (f.glMaterialfv)(face, GL_AMBIENT, mat.ambient.to_array().as_ptr());
            (f.glMaterialfv)(face, GL_DIFFUSE, mat.diffuse.to_array().as_ptr());
            (f.glMaterialfv)(face, GL_SPECULAR, mat.specular.to_array().as_ptr());
            (f.glMaterialfv)(face, GL_EMISSION, mat.emission.to_array().as_ptr());
            (f.glMaterialf)(face, GL_SHININESS, mat.shininess);
        };
        material(GL_FRONT, &state.material);
        material(GL_BACK, state.back());
        for i in 0..8u32 {
            let id = GL_LIGHT0 + i;
            let Some(l) = state.lights.get(i as usize) else {
                (f.glDisable)(id);
                continue;
            };
            (f.glEnable)(id);
            (f.glLightfv)(id, GL_AMBIENT, l.ambient.to_array().as_ptr());
            (f.glLightfv)(id, GL_DIFFUSE, l.diffuse.to_array().as_ptr());
            (f.glLightfv)(id, GL_SPECULAR, l.specular.to_array().as_ptr());
            (f.glLightfv)(id, GL_POSITION, l.position.to_array().as_ptr());
            (f.glLightfv)(id, GL_SPOT_DIRECTION, l.spot_direction.to_array().as_ptr());
            (f.glLightf)(id, GL_SPOT_EXPONENT, l.spot_exponent);
            (f.glLightf)(id, GL_SPOT_CUTOFF, l.spot_cutoff);
            (f.glLightf)(id, GL_CONSTANT_ATTENUATION, l.constant_attenuation);
            (f.glLightf)(id, GL_LINEAR_ATTENUATION, l.linear_attenuation);
            (f.glLightf)(id, GL_QUADRATIC_ATTENUATION, l.quadratic_attenuation);
        }
        if state.normalize {
            (f.glEnable)(GL_NORMALIZE);
        } else {
            (f.glDisable)(GL_NORMALIZE);
        }
        (f.glClampColor)(GL_CLAMP_VERTEX_COLOR, bool_enum(state.clamp_vertex_color));
        (f.glClampColor)(GL_CLAMP_FRAGMENT_COLOR, bool_enum(state.clamp_vertex_color));
        (f.glClampColor)(GL_CLAMP_READ_COLOR, GL_FALSE as GLenum);
        if let Some(cm) = &state.color_material {
            let face = match cm.face {
                Face::Front => GL_FRONT,
                Face::Back => GL_BACK,
                Face::FrontAndBack => GL_FRONT_AND_BACK,
            };
            let mode = match cm.mode {
                ColorMaterialMode::Emission => GL_EMISSION,
                ColorMaterialMode::Ambient => GL_AMBIENT,
                ColorMaterialMode::Diffuse => GL_DIFFUSE,
                ColorMaterialMode::Specular => GL_SPECULAR,
                ColorMaterialMode::AmbientAndDiffuse => GL_AMBIENT_AND_DIFFUSE,
            };
            (f.glColorMaterial)(face, mode);
            (f.glEnable)(GL_COLOR_MATERIAL);
        }
    }
}

/// The two float color attachments.
pub struct Target {
    /// The framebuffer object.
    pub fbo: GLuint,
    textures: [GLuint; 2],
    /// Pixels per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
}

impl Target {
    /// Two `GL_RGBA32F` attachments with room for `n` vertices, one per pixel.
    pub fn new(gl: &Gl, n: usize) -> Result<Self, String> {
        let f = &gl.f;
        let width = n.clamp(1, WIDTH);
        let height = n.div_ceil(WIDTH).max(1);
        let mut t = Target {
            fbo: 0,
            textures: [0; 2],
            width,
            height,
        };
        // SAFETY: the context is current; the out-pointers are to fields of `t`; the
        // texture data pointer is NULL (storage only).
        let status = unsafe {
            (f.glGenFramebuffers)(1, &mut t.fbo);
            (f.glBindFramebuffer)(GL_FRAMEBUFFER, t.fbo);
            (f.glGenTextures)(2, t.textures.as_mut_ptr());
            for (k, &tex) in t.textures.iter().enumerate() {
                (f.glBindTexture)(GL_TEXTURE_2D, tex);
                (f.glTexParameteri)(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
                (f.glTexParameteri)(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
                (f.glTexImage2D)(
                    GL_TEXTURE_2D,
                    0,
                    GL_RGBA32F,
                    width as GLsizei,
                    height as GLsizei,
                    0,
                    GL_RGBA,
                    GL_FLOAT,
                    core::ptr::null(),
                );
                (f.glFramebufferTexture2D)(
                    GL_FRAMEBUFFER,
                    GL_COLOR_ATTACHMENT0 + k as GLenum,
                    GL_TEXTURE_2D,
                    tex,
                    0,
                );
            }
            (f.glBindTexture)(GL_TEXTURE_2D, 0);
            (f.glCheckFramebufferStatus)(GL_FRAMEBUFFER)
        };
        gl.check("creating the RGBA32F framebuffer")?;
        if status != GL_FRAMEBUFFER_COMPLETE {
            t.delete(gl);
            return Err(format!(
                "RGBA32F framebuffer incomplete: status 0x{status:04x}"
            ));
        }
        Ok(t)
    }

    /// Deletes the framebuffer and its textures.
    pub fn delete(&self, gl: &Gl) {
        // SAFETY: the context is current; the names were generated by `new`.
        unsafe {
            (gl.f.glBindFramebuffer)(GL_FRAMEBUFFER, 0);
            (gl.f.glDeleteFramebuffers)(1, &self.fbo);
            (gl.f.glDeleteTextures)(2, self.textures.as_ptr());
        }
    }
}

fn compile_program(gl: &Gl) -> Result<GLuint, String> {
    build_program(gl, &[(GL_FRAGMENT_SHADER, FRAGMENT_SHADER)])
}

/// Compiles and links `stages` (type, source) into a program; a compile or link error
/// returns the driver's log.
pub fn build_program(gl: &Gl, stages: &[(GLenum, &str)]) -> Result<GLuint, String> {
    let f = &gl.f;
    let log = |get: unsafe extern "C" fn(GLuint, GLsizei, *mut GLsizei, *mut core::ffi::c_char),
               id| {
        let mut log = vec![0u8; 16384];
        let mut len = 0;
        // SAFETY: the context is current; the buffer holds as many bytes as the call is
        // told.
        unsafe { get(id, log.len() as GLsizei, &mut len, log.as_mut_ptr().cast()) };
        String::from_utf8_lossy(&log[..len.max(0) as usize])
            .trim_end()
            .to_string()
    };
    // SAFETY: the context is current; each source is one NUL-terminated string (length
    // NULL) alive for the call; the status out-pointers are locals.
    unsafe {
        let program = (f.glCreateProgram)();
        let mut shaders = Vec::new();
        for &(kind, source) in stages {
            let src = std::ffi::CString::new(source)
                .map_err(|_| "the shader source holds a NUL byte".to_string())?;
            let ptr = src.as_ptr();
            let shader = (f.glCreateShader)(kind);
            (f.glShaderSource)(shader, 1, &ptr, core::ptr::null());
            (f.glCompileShader)(shader);
            let mut ok = 0;
            (f.glGetShaderiv)(shader, GL_COMPILE_STATUS, &mut ok);
            let stage = if kind == GL_VERTEX_SHADER {
                "vertex"
            } else {
                "fragment"
            };
            if ok == 0 {
                let message = format!(
                    "{stage} shader does not compile:\n{}",
                    log(f.glGetShaderInfoLog, shader)
                );
                (f.glDeleteShader)(shader);
                for s in shaders {
                    (f.glDeleteShader)(s);
                }
                (f.glDeleteProgram)(program);
                return Err(message);
            }
            (f.glAttachShader)(program, shader);
            shaders.push(shader);
        }
        (f.glLinkProgram)(program);
        // Flagged for deletion; they go with the program.
        for s in shaders {
            (f.glDeleteShader)(s);
        }
        let mut ok = 0;
        (f.glGetProgramiv)(program, GL_LINK_STATUS, &mut ok);
        if ok == 0 {
            let message = format!(
                "the program does not link:\n{}",
                log(f.glGetProgramInfoLog, program)
            );
            (f.glDeleteProgram)(program);
            return Err(message);
        }
        gl.check("compiling the program")?;
        Ok(program)
    }
}

/// Reads attachment `k` of `target`: the first `n` pixels, one RGBA float each; an error
/// names `what` if a pixel was never drawn.
pub fn read_attachment(
    gl: &Gl,
    target: &Target,
    k: usize,
    n: usize,
    what: &str,
) -> Result<Vec<[f32; 4]>, String> {
    let (w, h) = (target.width, target.height);
    let mut buf = vec![0f32; w * h * 4];
    // SAFETY: the context is current; `buf` holds w*h RGBA floats, exactly what
    // glReadPixels writes with the default pack alignment (4 divides 16).
    unsafe {
        (gl.f.glReadBuffer)(GL_COLOR_ATTACHMENT0 + k as GLenum);
        (gl.f.glReadPixels)(
            0,
            0,
            w as GLsizei,
            h as GLsizei,
            GL_RGBA,
            GL_FLOAT,
            buf.as_mut_ptr().cast(),
        );
    }
    gl.check("reading the pixels")?;
    let out: Vec<[f32; 4]> = buf
        .chunks_exact(4)
        .take(n)
        .map(|c| [c[0], c[1], c[2], c[3]])
        .collect();
    if let Some(i) = out.iter().position(|c| c.contains(&SENTINEL)) {
        return Err(format!(
            "{what}: vertex {i} wrote no pixel (or wrote {SENTINEL})"
        ));
    }
    Ok(out)
}

/// The streams of `output` with their outputs, as `verify::check_colors` takes them.
pub fn streams(output: &ShadeOutput) -> Vec<(ColorOutput, Vec<Vec4>)> {
    output
        .streams()
        .into_iter()
        .filter_map(|(o, s)| s.map(|s| (o, s.iter().map(|&c| Vec4::from_array(c)).collect())))
        .collect()
}
