//! [`Shader`]: a validated lighting state, prepared once for the kernel, and the backend
//! that runs it. Its batch entry points ([`Shader::shade_batch`], [`Shader::terms_batch`])
//! live here; the slice drivers are in [`drivers`](crate::drivers).

use crate::data::{BatchColors, PointBatch};
use crate::kernel::Points;
use crate::kernel::backend::{
    Backend, BackendError, LaneTask, MAX_GROUP_BATCHES, SupportedBackend,
};
use crate::kernel::lanes::Lanes;
use crate::kernel::prepared::Prepared;
use crate::reference::Terms;
use crate::state::{LightingState, StateError};

/// A validated lighting state, prepared for the SIMD kernel and the slice drivers.
///
/// Preparing is cheap (validation builds no string unless a field is bad; a few hundred
/// nanoseconds for eight lights), so a GL emulation layer can make one per state change.
/// A `Shader` is immutable, `Send` and `Sync`: one can shade from many threads at once.
///
/// ```
/// use gl_lighting::{Backend, Light, LightingState, Shader};
/// let shader = Shader::new(&LightingState::with_lights([Light::light0()])).unwrap();
/// assert_eq!(shader.state().lights.len(), 1);
/// // The same colors on every machine: the portable backend.
/// let portable = shader.with_backend(Backend::Portable).unwrap();
/// assert_eq!(portable.backend(), Backend::Portable);
/// ```
#[derive(Clone, Debug)]
pub struct Shader {
    state: LightingState,
    pub(crate) prepared: Prepared,
    backend: SupportedBackend,
}

const _: () = {
    const fn send_sync<T: Send + Sync>() {}
    send_sync::<Shader>();
};

impl Shader {
    /// Validates `state` ([`LightingState::validate`]) and prepares it, for the backend
    /// [`Backend::selected`] (`GL_LIGHTING_BACKEND`, else the fastest this CPU has).
    pub fn new(state: &LightingState) -> Result<Self, StateError> {
        state.validate()?;
        let mut shader = Self {
            state: state.clone(),
            prepared: Prepared::without_lights(state),
            backend: SupportedBackend::selected(),
        };
        shader.prepared.prepare_lights(state);
        Ok(shader)
    }

    /// A copy of this shader on `backend`; an error when this CPU cannot run it.
    pub fn with_backend(&self, backend: Backend) -> Result<Self, BackendError> {
        Ok(Self {
            backend: backend.check()?,
            ..self.clone()
        })
    }

    /// The backend this shader runs on.
    #[must_use]
    pub fn backend(&self) -> Backend {
        self.backend.backend()
    }

    /// The state this shader was prepared from.
    #[must_use]
    pub fn state(&self) -> &LightingState {
        &self.state
    }

    /// True when the state uses per-point colors (`GL_COLOR_MATERIAL` is enabled).
    #[must_use]
    pub fn uses_point_colors(&self) -> bool {
        self.prepared.color_material
    }

    /// Runs a task on this shader's backend.
    #[inline]
    pub(crate) fn run<T: LaneTask>(&self, task: T) -> T::Output {
        self.backend.run(task)
    }

    /// Lights 8 points at once.
    #[must_use]
    pub fn shade_batch(&self, batch: &PointBatch) -> BatchColors {
        struct One<'a>(&'a Prepared, &'a PointBatch);
        impl LaneTask for One<'_> {
            type Output = BatchColors;
            #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
            fn run<G: Lanes, U: Lanes>(self) -> BatchColors {
                let mut colors = BatchColors::default();
                // A unit of several batches shades copies of this one beside it.
                let batches = [*self.1; MAX_GROUP_BATCHES];
                let points = Points::<U>::from_batches(&batches[..U::BATCHES]);
                self.0.shade_group::<U>(&points, None, true, |k, c| {
                    if k == 0 {
                        colors = c;
                    }
                });
                colors
            }
        }
        self.run(One(&self.prepared, batch))
    }

    /// The per-term breakdown of [`Shader::shade_batch`], lane by lane, computed by the same
    /// kernel code on the same backend. Meant for tests and verification; it allocates.
    #[must_use]
    pub fn terms_batch(&self, batch: &PointBatch) -> [Terms; 8] {
        struct TermsOf<'a>(&'a Prepared, &'a PointBatch);
        impl LaneTask for TermsOf<'_> {
            type Output = [Terms; 8];
            #[cfg_attr(not(gl_lighting_unoptimized), inline(always))]
            fn run<G: Lanes, U: Lanes>(self) -> [Terms; 8] {
                self.0.terms::<U>(self.1)
            }
        }
        self.run(TermsOf(&self.prepared, batch))
    }
}

/// The instruction set of the backend new shaders use ([`Backend::selected`]): `avx512f`,
/// `avx2+fma`, or for the portable backend what the build compiled `wide` to (`sse2` in a
/// default x86-64 build).
#[must_use]
pub fn instruction_set() -> &'static str {
    Backend::selected().instruction_set()
}
