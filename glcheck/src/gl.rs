//! The OpenGL entry points the tool uses, loaded from libOSMesa at run time.
//!
//! The library is opened with `dlopen` (through `libloading`) and every GL function comes
//! from `OSMesaGetProcAddress`, so the workspace builds and its tests run on a machine
//! without Mesa: [`Gl::load`] then returns an error that says what is missing. This module
//! holds the loading; the GL calls (the rest of the `unsafe` code) are in `draw.rs`,
//! `shader.rs` and `bench.rs`.

use core::ffi::{c_char, c_int, c_uint, c_void};
use std::ffi::CStr;

pub type GLenum = c_uint;
pub type GLuint = c_uint;
pub type GLint = c_int;
pub type GLsizei = c_int;
pub type GLfloat = f32;
pub type GLboolean = u8;

pub const GL_FALSE: GLboolean = 0;
pub const GL_TRUE: GLboolean = 1;
pub const GL_NO_ERROR: GLenum = 0;
pub const GL_UNSIGNED_BYTE: GLenum = 0x1401;
pub const GL_FLOAT: GLenum = 0x1406;
pub const GL_RGBA: GLenum = 0x1908;
pub const GL_VENDOR: GLenum = 0x1F00;
pub const GL_RENDERER: GLenum = 0x1F01;
pub const GL_VERSION: GLenum = 0x1F02;
pub const GL_POINTS: GLenum = 0x0000;
pub const GL_TRIANGLES: GLenum = 0x0004;
pub const GL_MODELVIEW: GLenum = 0x1700;
pub const GL_PROJECTION: GLenum = 0x1701;
pub const GL_LIGHTING: GLenum = 0x0B50;
pub const GL_LIGHT0: GLenum = 0x4000;
pub const GL_NORMALIZE: GLenum = 0x0BA1;
pub const GL_COLOR_MATERIAL: GLenum = 0x0B57;
pub const GL_SCISSOR_TEST: GLenum = 0x0C11;
pub const GL_CULL_FACE: GLenum = 0x0B44;
pub const GL_DEPTH_TEST: GLenum = 0x0B71;
pub const GL_DITHER: GLenum = 0x0BD0;
pub const GL_FLAT: GLenum = 0x1D00;
pub const GL_SMOOTH: GLenum = 0x1D01;
pub const GL_FRONT: GLenum = 0x0404;
pub const GL_BACK: GLenum = 0x0405;
pub const GL_FRONT_AND_BACK: GLenum = 0x0408;
pub const GL_CW: GLenum = 0x0900;
pub const GL_CCW: GLenum = 0x0901;
pub const GL_AMBIENT: GLenum = 0x1200;
pub const GL_DIFFUSE: GLenum = 0x1201;
pub const GL_SPECULAR: GLenum = 0x1202;
pub const GL_POSITION: GLenum = 0x1203;
pub const GL_SPOT_DIRECTION: GLenum = 0x1204;
pub const GL_SPOT_EXPONENT: GLenum = 0x1205;
pub const GL_SPOT_CUTOFF: GLenum = 0x1206;
pub const GL_CONSTANT_ATTENUATION: GLenum = 0x1207;
pub const GL_LINEAR_ATTENUATION: GLenum = 0x1208;
pub const GL_QUADRATIC_ATTENUATION: GLenum = 0x1209;
pub const GL_EMISSION: GLenum = 0x1600;
pub const GL_SHININESS: GLenum = 0x1601;
pub const GL_AMBIENT_AND_DIFFUSE: GLenum = 0x1602;
pub const GL_LIGHT_MODEL_LOCAL_VIEWER: GLenum = 0x0B51;
pub const GL_LIGHT_MODEL_TWO_SIDE: GLenum = 0x0B52;
pub const GL_LIGHT_MODEL_AMBIENT: GLenum = 0x0B53;
pub const GL_LIGHT_MODEL_COLOR_CONTROL: GLenum = 0x81F8;
pub const GL_SINGLE_COLOR: GLenum = 0x81F9;
pub const GL_SEPARATE_SPECULAR_COLOR: GLenum = 0x81FA;
pub const GL_CLAMP_VERTEX_COLOR: GLenum = 0x891A;
pub const GL_CLAMP_FRAGMENT_COLOR: GLenum = 0x891B;
pub const GL_CLAMP_READ_COLOR: GLenum = 0x891C;
pub const GL_TEXTURE_2D: GLenum = 0x0DE1;
pub const GL_TEXTURE_MIN_FILTER: GLenum = 0x2801;
pub const GL_TEXTURE_MAG_FILTER: GLenum = 0x2800;
pub const GL_NEAREST: GLint = 0x2600;
pub const GL_RGBA32F: GLint = 0x8814;
pub const GL_FRAMEBUFFER: GLenum = 0x8D40;
pub const GL_FRAMEBUFFER_COMPLETE: GLenum = 0x8CD5;
pub const GL_COLOR_ATTACHMENT0: GLenum = 0x8CE0;
pub const GL_COLOR_BUFFER_BIT: GLenum = 0x4000;
pub const GL_FRAGMENT_SHADER: GLenum = 0x8B30;
pub const GL_COMPILE_STATUS: GLenum = 0x8B81;
pub const GL_LINK_STATUS: GLenum = 0x8B82;
pub const GL_LAST_VERTEX_CONVENTION: GLenum = 0x8E4E;
pub const GL_VERTEX_ARRAY: GLenum = 0x8074;
pub const GL_NORMAL_ARRAY: GLenum = 0x8075;
pub const GL_ARRAY_BUFFER: GLenum = 0x8892;
pub const GL_STATIC_DRAW: GLenum = 0x88E4;
pub const GL_VERTEX_SHADER: GLenum = 0x8B31;
pub const GL_COLOR_ARRAY: GLenum = 0x8076;
pub const GL_VERTEX_PROGRAM_TWO_SIDE: GLenum = 0x8643;
pub const GL_ACTIVE_UNIFORMS: GLenum = 0x8B86;
pub const GL_INT: GLenum = 0x1404;
pub const GL_UNSIGNED_INT: GLenum = 0x1405;
pub const GL_FLOAT_VEC3: GLenum = 0x8B51;
pub const GL_FLOAT_VEC4: GLenum = 0x8B52;
pub const GL_BOOL: GLenum = 0x8B56;
pub const GL_FLOAT_MAT3: GLenum = 0x8B5B;
pub const GL_FLOAT_MAT4: GLenum = 0x8B5C;

pub const OSMESA_FORMAT: c_int = 0x22;
pub const OSMESA_DEPTH_BITS: c_int = 0x30;
pub const OSMESA_STENCIL_BITS: c_int = 0x31;
pub const OSMESA_ACCUM_BITS: c_int = 0x32;
pub const OSMESA_PROFILE: c_int = 0x33;
pub const OSMESA_COMPAT_PROFILE: c_int = 0x35;
pub const OSMESA_CONTEXT_MAJOR_VERSION: c_int = 0x36;
pub const OSMESA_CONTEXT_MINOR_VERSION: c_int = 0x37;

/// The library names tried, in order (`GL_LIGHTING_OSMESA` overrides them).
pub const LIBRARY_NAMES: [&str; 2] = ["libOSMesa.so.8", "libOSMesa.so"];

type OSMesaContext = *mut c_void;
type CreateContextAttribs = unsafe extern "C" fn(*const c_int, OSMesaContext) -> OSMesaContext;
type MakeCurrent =
    unsafe extern "C" fn(OSMesaContext, *mut c_void, GLenum, GLsizei, GLsizei) -> GLboolean;
type DestroyContext = unsafe extern "C" fn(OSMesaContext);
type GetProcAddress = unsafe extern "C" fn(*const c_char) -> *const c_void;

macro_rules! gl_functions {
    ($($name:ident : fn($($arg:ty),*) $(-> $ret:ty)?;)*) => {
        /// The GL entry points, as function pointers of the current OSMesa context.
        #[allow(non_snake_case)]
        pub struct Fns {
            $(pub $name: unsafe extern "C" fn($($arg),*) $(-> $ret)?,)*
        }

        impl Fns {
            fn load(get: GetProcAddress) -> Result<Self, String> {
                Ok(Self {
                    $($name: {
                        let name = concat!(stringify!($name), "\0");
                        // SAFETY: `get` is OSMesaGetProcAddress from the loaded library,
                        // called with a NUL-terminated name.
                        let p = unsafe { get(name.as_ptr().cast()) };
                        if p.is_null() {
                            return Err(format!(
                                "OSMesaGetProcAddress({}) returned NULL",
                                stringify!($name)
                            ));
                        }
                        // SAFETY: the pointer is the named GL entry point, whose C
                        // signature is the one declared here (from gl.h / glext.h).
                        unsafe {
                            core::mem::transmute::<
                                *const c_void,
                                unsafe extern "C" fn($($arg),*) $(-> $ret)?,
                            >(p)
                        }
                    },)*
                })
            }
        }
    };
}

gl_functions! {
    glGetString: fn(GLenum) -> *const u8;
    glGetError: fn() -> GLenum;
    glViewport: fn(GLint, GLint, GLsizei, GLsizei);
    glScissor: fn(GLint, GLint, GLsizei, GLsizei);
    glEnable: fn(GLenum);
    glDisable: fn(GLenum);
    glMatrixMode: fn(GLenum);
    glLoadIdentity: fn();
    glLoadMatrixf: fn(*const GLfloat);
    glLightfv: fn(GLenum, GLenum, *const GLfloat);
    glLightf: fn(GLenum, GLenum, GLfloat);
    glLightModelfv: fn(GLenum, *const GLfloat);
    glLightModeli: fn(GLenum, GLint);
    glMaterialfv: fn(GLenum, GLenum, *const GLfloat);
    glMaterialf: fn(GLenum, GLenum, GLfloat);
    glColorMaterial: fn(GLenum, GLenum);
    glShadeModel: fn(GLenum);
    glFrontFace: fn(GLenum);
    glProvokingVertex: fn(GLenum);
    glPointSize: fn(GLfloat);
    glBegin: fn(GLenum);
    glEnd: fn();
    glVertex3f: fn(GLfloat, GLfloat, GLfloat);
    glNormal3f: fn(GLfloat, GLfloat, GLfloat);
    glColor4f: fn(GLfloat, GLfloat, GLfloat, GLfloat);
    glClampColor: fn(GLenum, GLenum);
    glClearColor: fn(GLfloat, GLfloat, GLfloat, GLfloat);
    glClear: fn(GLenum);
    glFinish: fn();
    glGenTextures: fn(GLsizei, *mut GLuint);
    glDeleteTextures: fn(GLsizei, *const GLuint);
    glBindTexture: fn(GLenum, GLuint);
    glTexParameteri: fn(GLenum, GLenum, GLint);
    glTexImage2D: fn(GLenum, GLint, GLint, GLsizei, GLsizei, GLint, GLenum, GLenum, *const c_void);
    glGenFramebuffers: fn(GLsizei, *mut GLuint);
    glDeleteFramebuffers: fn(GLsizei, *const GLuint);
    glBindFramebuffer: fn(GLenum, GLuint);
    glFramebufferTexture2D: fn(GLenum, GLenum, GLenum, GLuint, GLint);
    glCheckFramebufferStatus: fn(GLenum) -> GLenum;
    glDrawBuffers: fn(GLsizei, *const GLenum);
    glReadBuffer: fn(GLenum);
    glReadPixels: fn(GLint, GLint, GLsizei, GLsizei, GLenum, GLenum, *mut c_void);
    glCreateShader: fn(GLenum) -> GLuint;
    glShaderSource: fn(GLuint, GLsizei, *const *const c_char, *const GLint);
    glCompileShader: fn(GLuint);
    glGetShaderiv: fn(GLuint, GLenum, *mut GLint);
    glGetShaderInfoLog: fn(GLuint, GLsizei, *mut GLsizei, *mut c_char);
    glCreateProgram: fn() -> GLuint;
    glAttachShader: fn(GLuint, GLuint);
    glLinkProgram: fn(GLuint);
    glGetProgramiv: fn(GLuint, GLenum, *mut GLint);
    glGetProgramInfoLog: fn(GLuint, GLsizei, *mut GLsizei, *mut c_char);
    glUseProgram: fn(GLuint);
    glEnableClientState: fn(GLenum);
    glDisableClientState: fn(GLenum);
    glVertexPointer: fn(GLint, GLenum, GLsizei, *const c_void);
    glNormalPointer: fn(GLenum, GLsizei, *const c_void);
    glDrawArrays: fn(GLenum, GLint, GLsizei);
    glGenBuffers: fn(GLsizei, *mut GLuint);
    glBindBuffer: fn(GLenum, GLuint);
    glBufferData: fn(GLenum, isize, *const c_void, GLenum);
    glDeleteBuffers: fn(GLsizei, *const GLuint);
    glDeleteShader: fn(GLuint);
    glDeleteProgram: fn(GLuint);
    glGetAttribLocation: fn(GLuint, *const c_char) -> GLint;
    glGetUniformLocation: fn(GLuint, *const c_char) -> GLint;
    glGetActiveUniform: fn(GLuint, GLuint, GLsizei, *mut GLsizei, *mut GLint, *mut GLenum, *mut c_char);
    glUniform1i: fn(GLint, GLint);
    glUniform1f: fn(GLint, GLfloat);
    glUniform3f: fn(GLint, GLfloat, GLfloat, GLfloat);
    glUniform4f: fn(GLint, GLfloat, GLfloat, GLfloat, GLfloat);
    glUniformMatrix3fv: fn(GLint, GLsizei, GLboolean, *const GLfloat);
    glUniformMatrix4fv: fn(GLint, GLsizei, GLboolean, *const GLfloat);
    glVertexAttribPointer: fn(GLuint, GLint, GLenum, GLboolean, GLsizei, *const c_void);
    glEnableVertexAttribArray: fn(GLuint);
    glDisableVertexAttribArray: fn(GLuint);
    glColorPointer: fn(GLint, GLenum, GLsizei, *const c_void);
}

/// A current OSMesa compatibility-profile context and its GL functions.
pub struct Gl {
    pub f: Fns,
    ctx: OSMesaContext,
    destroy: DestroyContext,
    // The context renders into FBOs; this 1x1 buffer only makes it current, and must live
    // as long as the context.
    _buffer: Box<[u8; 4]>,
    // Keeps the library mapped while the function pointers are in use.
    _lib: libloading::Library,
}

impl Gl {
    /// Opens libOSMesa (the name in `GL_LIGHTING_OSMESA`, else [`LIBRARY_NAMES`]), creates
    /// a compatibility-profile context (the highest version Mesa gives without asking for
    /// one) and makes it current on this thread. `GALLIUM_DRIVER` must already be set.
    pub fn load() -> Result<Self, String> {
        let names: Vec<String> = match std::env::var("GL_LIGHTING_OSMESA") {
            Ok(n) => vec![n],
            Err(_) => LIBRARY_NAMES.iter().map(|s| s.to_string()).collect(),
        };
        let mut errors = Vec::new();
        let lib = names
            .iter()
            .find_map(|n| {
                // SAFETY: loading libOSMesa runs its initializers, which have no
                // preconditions on our side; nothing else in this process loads GL.
                match unsafe { libloading::Library::new(n) } {
                    Ok(l) => Some((n, l)),
                    Err(e) => {
                        errors.push(format!("{n}: {e}"));
                        None
                    }
                }
            })
            .ok_or_else(|| format!("cannot load OSMesa ({})", errors.join("; ")))?;
        let (name, lib) = lib;
        // A second handle, never closed, keeps Mesa mapped until the process exits: Mesa
        // leaves allocations alive at exit, and LeakSanitizer (AddressSanitizer builds)
        // reads the stacks of leaks after `Gl` is dropped; with the library unmapped their
        // frames are `<unknown module>` and `lsan.supp` cannot tell Mesa's leaks from ours.
        // A handle is no heap memory, and unmapping Mesa at exit gains nothing.
        // SAFETY: the same library, already loaded: dlopen only counts it again.
        if let Ok(again) = unsafe { libloading::Library::new(name) } {
            std::mem::forget(again);
        }
        // SAFETY: the symbols are OSMesa's documented entry points (osmesa.h) with these
        // signatures; the copies do not outlive `lib`, which `Gl` owns.
        let (create, make_current, destroy, get) = unsafe {
            let create = *lib
                .get::<CreateContextAttribs>(b"OSMesaCreateContextAttribs\0")
                .map_err(|e| e.to_string())?;
            let make_current = *lib
                .get::<MakeCurrent>(b"OSMesaMakeCurrent\0")
                .map_err(|e| e.to_string())?;
            let destroy = *lib
                .get::<DestroyContext>(b"OSMesaDestroyContext\0")
                .map_err(|e| e.to_string())?;
            let get = *lib
                .get::<GetProcAddress>(b"OSMesaGetProcAddress\0")
                .map_err(|e| e.to_string())?;
            (create, make_current, destroy, get)
        };
        let attribs = [
            OSMESA_FORMAT,
            GL_RGBA as c_int,
            OSMESA_DEPTH_BITS,
            0,
            OSMESA_STENCIL_BITS,
            0,
            OSMESA_ACCUM_BITS,
            0,
            OSMESA_PROFILE,
            OSMESA_COMPAT_PROFILE,
            OSMESA_CONTEXT_MAJOR_VERSION,
            3,
            OSMESA_CONTEXT_MINOR_VERSION,
            0,
            0,
        ];
        // SAFETY: a zero-terminated attribute list, no share context.
        let ctx = unsafe { create(attribs.as_ptr(), core::ptr::null_mut()) };
        if ctx.is_null() {
            return Err("OSMesaCreateContextAttribs failed (compatibility profile 3.0)".into());
        }
        let mut buffer = Box::new([0u8; 4]);
        // SAFETY: `buffer` is 1x1 RGBA8, as declared, and lives in `Gl` with the context.
        let ok = unsafe { make_current(ctx, buffer.as_mut_ptr().cast(), GL_UNSIGNED_BYTE, 1, 1) };
        if ok == GL_FALSE {
            // SAFETY: the context was created above and is not current.
            unsafe { destroy(ctx) };
            return Err("OSMesaMakeCurrent failed".into());
        }
        let f = match Fns::load(get) {
            Ok(f) => f,
            Err(e) => {
                // SAFETY: as above; nothing uses the context after this.
                unsafe { destroy(ctx) };
                return Err(e);
            }
        };
        Ok(Self {
            f,
            ctx,
            destroy,
            _buffer: buffer,
            _lib: lib,
        })
    }

    /// `glGetString(name)`, or an empty string.
    pub fn string(&self, name: GLenum) -> String {
        // SAFETY: the context is current; glGetString returns NULL or a static
        // NUL-terminated string.
        unsafe {
            let p = (self.f.glGetString)(name);
            if p.is_null() {
                String::new()
            } else {
                CStr::from_ptr(p.cast()).to_string_lossy().into_owned()
            }
        }
    }

    /// Fails with `what` if GL recorded an error.
    pub fn check(&self, what: &str) -> Result<(), String> {
        // SAFETY: the context is current.
        let e = unsafe { (self.f.glGetError)() };
        if e == GL_NO_ERROR {
            Ok(())
        } else {
            Err(format!("{what}: GL error 0x{e:04x}"))
        }
    }
}

impl Drop for Gl {
    fn drop(&mut self) {
        // SAFETY: the context was created by this `Gl` and is destroyed once; the library
        // is still loaded (fields drop after this).
        unsafe { (self.destroy)(self.ctx) };
    }
}
