//! The kernel's backends and the one place that chooses among them, at run time.
//!
//! The kernel is written once, generic over [`Lanes`]; a backend is a lane type and the
//! instruction set it is compiled for:
//!
//! | backend | lanes | group per pass | needs |
//! | --- | --- | --- | --- |
//! | [`Backend::Portable`] | `wide::f32x8` (two SSE2 halves in a default x86-64 build; NEON, WASM SIMD or AVX2 where the build enables them) | 2 batches (4 where the build enables AVX-512) | nothing |
//! | [`Backend::Avx2`] | one 256-bit `ymm` register ([`avx2::Avx2`]) | 2 batches | AVX2, FMA |
//! | [`Backend::Avx512`] | one 512-bit `zmm` register holding two batches ([`avx512::Avx512`]) | 4 batches | AVX-512F |
//!
//! A task (a driver pass, one batch, one batch's terms) implements [`LaneTask`]: code
//! generic over the lane types of a group and of the smallest unit. [`Backend::run`]
//! instantiates it for the backend inside a `#[target_feature]` entry point, so the whole
//! pass, kernel and driver, inlines into one function compiled for that instruction set.
//! Which backend a [`Shader`](crate::Shader) uses is decided when it is made:
//! `GL_LIGHTING_BACKEND` if set, else the fastest the CPU has (detected once per process),
//! or [`Shader::with_backend`](crate::Shader::with_backend).

// The lane types run their instructions from safe methods, so they must never be made
// where the CPU lacks them: the modules are private, and the only code that instantiates
// anything on their types is `SupportedBackend::run` below, which takes a token only
// `Backend::check` can make.
#[cfg(target_arch = "x86_64")]
mod avx2;
#[cfg(target_arch = "x86_64")]
mod avx512;
#[cfg(all(test, target_arch = "x86_64"))]
mod testing;

use super::lanes::{Lanes, Pair};
use core::fmt;
use std::sync::OnceLock;
use wide::f32x8;

/// A SIMD backend of the kernel (see [`Shader::with_backend`](crate::Shader::with_backend)).
///
/// Every backend computes the same equation under the same rules; their colors agree
/// within the [`verify`](crate::verify) rules, and each is bitwise deterministic: a point's
/// colors do not depend on where it sits in a slice or which driver shaded it. More
/// backends (other instruction sets) may be added, so matches need a wildcard arm.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Backend {
    /// `wide::f32x8`, whatever the build targets: SSE2 in a default x86-64 build.
    Portable,
    /// 256-bit AVX2 with fused multiply-add.
    Avx2,
    /// 512-bit AVX-512F, sixteen lanes (two batches) per register.
    Avx512,
}

/// Why a backend cannot be used.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum BackendError {
    /// The CPU lacks a feature the backend needs.
    Unsupported {
        /// The backend asked for.
        backend: Backend,
        /// The first missing CPU feature, e.g. `avx512f`.
        missing: &'static str,
    },
    /// A backend name (from `GL_LIGHTING_BACKEND`) that names no backend.
    UnknownName(String),
}

impl fmt::Display for BackendError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BackendError::Unsupported { backend, missing } => write!(
                f,
                "backend {} needs the CPU feature {missing}, which this CPU does not have",
                backend.name()
            ),
            BackendError::UnknownName(name) => write!(
                f,
                "{ENV_VAR}={name:?} names no backend (portable, avx2 or avx512)"
            ),
        }
    }
}

impl std::error::Error for BackendError {}

/// The environment variable that chooses the backend of every new shader.
pub const ENV_VAR: &str = "GL_LIGHTING_BACKEND";

impl Backend {
    /// Every backend, slowest first.
    pub const ALL: [Backend; 3] = [Backend::Portable, Backend::Avx2, Backend::Avx512];

    /// The name `GL_LIGHTING_BACKEND` takes: `portable`, `avx2` or `avx512`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Backend::Portable => "portable",
            Backend::Avx2 => "avx2",
            Backend::Avx512 => "avx512",
        }
    }

    /// The backend named `name` (as [`Backend::name`] spells it).
    pub fn from_name(name: &str) -> Result<Backend, BackendError> {
        Backend::ALL
            .into_iter()
            .find(|b| b.name() == name)
            .ok_or_else(|| BackendError::UnknownName(name.to_owned()))
    }

    /// The instructions the backend runs, e.g. `sse2` for the portable backend of a default
    /// x86-64 build, `avx2+fma`, `avx512f`.
    #[must_use]
    pub fn instruction_set(self) -> &'static str {
        match self {
            Backend::Portable => portable_instruction_set(),
            Backend::Avx2 => "avx2+fma",
            Backend::Avx512 => "avx512f",
        }
    }

    /// Whether this CPU can run the backend: the proof that it can, or an error naming the
    /// first missing feature.
    pub fn check(self) -> Result<SupportedBackend, BackendError> {
        let missing = |missing| {
            Err(BackendError::Unsupported {
                backend: self,
                missing,
            })
        };
        let supported = Ok(SupportedBackend(self));
        match self {
            Backend::Portable => supported,
            #[cfg(target_arch = "x86_64")]
            Backend::Avx2 => {
                if !std::arch::is_x86_feature_detected!("avx2") {
                    missing("avx2")
                } else if !std::arch::is_x86_feature_detected!("fma") {
                    missing("fma")
                } else {
                    supported
                }
            }
            #[cfg(target_arch = "x86_64")]
            Backend::Avx512 => {
                if !std::arch::is_x86_feature_detected!("avx512f") {
                    missing("avx512f")
                } else {
                    Backend::Avx2
                        .check()
                        .map(|_| SupportedBackend(self))
                        .map_err(|_| BackendError::Unsupported {
                            backend: self,
                            missing: "avx2",
                        })
                }
            }
            #[cfg(not(target_arch = "x86_64"))]
            Backend::Avx2 | Backend::Avx512 => missing("x86_64"),
        }
    }

    /// True when this CPU can run the backend.
    #[must_use]
    pub fn is_supported(self) -> bool {
        self.check().is_ok()
    }

    /// The fastest backend this CPU runs (detected once per process).
    #[must_use]
    pub fn detect() -> Backend {
        SupportedBackend::detect().backend()
    }

    /// The backend `GL_LIGHTING_BACKEND` asks for, read once per process: `Ok(None)` when
    /// it is not set, an error when it names no backend or one this CPU lacks.
    pub fn from_env() -> Result<Option<Backend>, BackendError> {
        static FROM_ENV: OnceLock<Result<Option<Backend>, BackendError>> = OnceLock::new();
        FROM_ENV
            .get_or_init(|| match std::env::var(ENV_VAR) {
                Err(_) => Ok(None),
                Ok(name) => {
                    let backend = Backend::from_name(name.trim())?;
                    backend.check()?;
                    Ok(Some(backend))
                }
            })
            .clone()
    }

    /// The backend a new [`Shader`](crate::Shader) uses: the one `GL_LIGHTING_BACKEND`
    /// names, else [`Backend::detect`]. When the variable is set but unusable, the
    /// detected backend is used; the library prints nothing, so programs that must report
    /// or refuse that call [`Backend::from_env`] themselves.
    #[must_use]
    pub fn selected() -> Backend {
        SupportedBackend::selected().backend()
    }
}

/// The proof that this CPU runs a backend: only [`Backend::check`] makes one (and
/// [`Shader`](crate::Shader) holds one), so a backend's instructions never run where the
/// CPU lacks them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SupportedBackend(Backend);

impl SupportedBackend {
    /// The backend this token proves.
    #[must_use]
    pub fn backend(self) -> Backend {
        self.0
    }

    /// The fastest backend this CPU runs (detected once per process).
    pub(crate) fn detect() -> SupportedBackend {
        static DETECTED: OnceLock<SupportedBackend> = OnceLock::new();
        *DETECTED.get_or_init(|| {
            Backend::ALL
                .into_iter()
                .rev()
                .find_map(|b| b.check().ok())
                .unwrap_or(SupportedBackend(Backend::Portable))
        })
    }

    /// [`Backend::selected`] with its proof.
    pub(crate) fn selected() -> SupportedBackend {
        match Backend::from_env() {
            // `from_env` checked it.
            Ok(Some(backend)) => SupportedBackend(backend),
            Ok(None) | Err(_) => SupportedBackend::detect(),
        }
    }

    /// Runs `task` with this backend's lane types, inside a function compiled for its
    /// instruction set.
    #[inline]
    pub(crate) fn run<T: LaneTask>(self, task: T) -> T::Output {
        match self.0 {
            Backend::Portable => task.run::<PortableGroup, f32x8>(),
            // SAFETY: the CPU has AVX2 and FMA: `self` exists, so `Backend::check` found
            // them.
            #[cfg(target_arch = "x86_64")]
            Backend::Avx2 => unsafe { run_avx2(task) },
            // SAFETY: the CPU has AVX-512F, AVX2 and FMA (`Backend::check`, as above).
            #[cfg(target_arch = "x86_64")]
            Backend::Avx512 => unsafe { run_avx512(task) },
            #[cfg(not(target_arch = "x86_64"))]
            Backend::Avx2 | Backend::Avx512 => unreachable!("no x86-64 backend is supported here"),
        }
    }
}

/// Work generic over lanes: `G` holds a group of batches shaded in one pass (independent
/// dependency chains for the core to overlap), `U` the backend's smallest unit, for the
/// rest. `G` is always `Pair`s of `U`, so a point gets the same bits in either.
pub(crate) trait LaneTask {
    /// What the task returns.
    type Output;
    /// Runs the task; called inside the backend's `#[target_feature]` entry point, into
    /// which it must inline (`#[cfg_attr(not(gl_lighting_unoptimized), inline(always))]`).
    fn run<G: Lanes, U: Lanes>(self) -> Self::Output;
}

/// The portable backend's group: four batches where AVX-512's 32 vector registers hold
/// their dependency chains, two elsewhere (measured: with 16 registers the spills of four
/// cost more than the overlap gains).
#[cfg(target_feature = "avx512f")]
type PortableGroup = Pair<Pair<f32x8>>;
#[cfg(not(target_feature = "avx512f"))]
type PortableGroup = Pair<f32x8>;

/// The most batches any backend's group holds.
pub(crate) const MAX_GROUP_BATCHES: usize = 4;

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn run_avx2<T: LaneTask>(task: T) -> T::Output {
    task.run::<Pair<avx2::Avx2>, avx2::Avx2>()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
unsafe fn run_avx512<T: LaneTask>(task: T) -> T::Output {
    task.run::<Pair<avx512::Avx512>, avx512::Avx512>()
}

/// What `wide` compiles `f32x8` to in this build.
fn portable_instruction_set() -> &'static str {
    if cfg!(all(target_feature = "avx2", target_feature = "fma")) {
        "avx2+fma"
    } else if cfg!(target_feature = "avx") {
        "avx"
    } else if cfg!(target_feature = "sse2") {
        "sse2"
    } else if cfg!(target_feature = "neon") {
        "neon"
    } else if cfg!(target_feature = "simd128") {
        "wasm-simd128"
    } else {
        "scalar"
    }
}
