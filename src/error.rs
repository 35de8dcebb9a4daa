//! [`Error`]: every error of the crate in one type, for `?` across calls that fail in
//! different ways.

use crate::drivers::ShadeError;
use crate::kernel::backend::BackendError;
#[cfg(feature = "serde")]
use crate::scenarios::ScenarioError;
#[cfg(feature = "serde")]
use crate::scene::SceneError;
use crate::state::StateError;
use crate::transform::TransformError;
use crate::verify::VerifyError;
use core::fmt;

/// Any error of this crate: each variant wraps the error of one part, which every fallible
/// function returns itself; `From` converts each into this type, so that one `?` type covers
/// building a shader, shading slices and reading scenes.
///
/// `Display` is the wrapped error's message, unchanged (`lights[2].spot_cutoff: 95 is not
/// in [0, 90] and is not 180`), and [`source`](std::error::Error::source) is the wrapped
/// error's own source: the wrapper adds no message of its own, so an error report prints
/// each message once. Match on the variant to get the wrapped error.
///
/// ```
/// use gl_lighting::glam::{Vec3, Vec4};
/// use gl_lighting::{Error, Light, LightingState, Shader};
///
/// fn lit(state: &LightingState, normals: &[Vec3]) -> Result<Vec<Vec4>, Error> {
///     let shader = Shader::new(state)?; // a StateError
///     let positions = vec![Vec3::new(0.0, 0.0, -5.0); normals.len()];
///     let mut colors = vec![Vec4::ZERO; normals.len()];
///     shader.shade_aos(&positions, normals, &mut colors)?; // a ShadeError
///     Ok(colors)
/// }
///
/// let bad = LightingState::with_lights([Light::spot(Vec3::Z, -Vec3::Z, 0.0, 95.0, Vec4::ONE)]);
/// let e = lit(&bad, &[Vec3::Z]).unwrap_err();
/// assert!(matches!(e, Error::State(_)));
/// assert_eq!(e.to_string(), "lights[0].spot_cutoff: 95 is not in [0, 90] and is not 180");
/// ```
#[derive(Debug)]
#[non_exhaustive]
pub enum Error {
    /// An invalid lighting state ([`LightingState::validate`](crate::LightingState::validate),
    /// `Shader::new`).
    State(StateError),
    /// Slices of mismatched lengths given to a slice driver.
    Shade(ShadeError),
    /// A backend the CPU cannot run, or an unknown backend name.
    Backend(BackendError),
    /// An invalid transform state ([`Transform::new`](crate::transform::Transform::new)).
    Transform(TransformError),
    /// A comparison that could not pass ([`verify`](crate::verify)).
    Verify(VerifyError),
    /// A rejected scene file ([`Scene::from_json`](crate::scene::Scene::from_json)).
    #[cfg(feature = "serde")]
    Scene(SceneError),
    /// A rejected scenario file
    /// ([`ScenarioFile::from_json`](crate::scenarios::ScenarioFile::from_json)).
    #[cfg(feature = "serde")]
    Scenario(ScenarioError),
}

impl Error {
    /// The wrapped error.
    fn inner(&self) -> &(dyn std::error::Error + 'static) {
        match self {
            Error::State(e) => e,
            Error::Shade(e) => e,
            Error::Backend(e) => e,
            Error::Transform(e) => e,
            Error::Verify(e) => e,
            #[cfg(feature = "serde")]
            Error::Scene(e) => e,
            #[cfg(feature = "serde")]
            Error::Scenario(e) => e,
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self.inner(), f)
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.inner().source()
    }
}

macro_rules! from_error {
    ($($(#[$cfg:meta])* $variant:ident($ty:ty)),* $(,)?) => {
        $(
            $(#[$cfg])*
            impl From<$ty> for Error {
                fn from(e: $ty) -> Self {
                    Error::$variant(e)
                }
            }
        )*
    };
}

from_error!(
    State(StateError),
    Shade(ShadeError),
    Backend(BackendError),
    Transform(TransformError),
    Verify(VerifyError),
    #[cfg(feature = "serde")]
    Scene(SceneError),
    #[cfg(feature = "serde")]
    Scenario(ScenarioError),
);

#[cfg(test)]
mod tests {
    use super::*;
    use std::error::Error as _;

    #[test]
    fn every_error_converts_and_keeps_its_message() {
        let state = StateError {
            field: "material.shininess".into(),
            value: "129".into(),
            kind: crate::StateErrorKind::OutOfRange,
        };
        let e = Error::from(state.clone());
        assert!(matches!(&e, Error::State(s) if *s == state));
        assert_eq!(e.to_string(), "material.shininess: 129 is not in [0, 128]");
        assert!(e.source().is_none());

        let shade = Error::from(ShadeError::LengthMismatch {
            what: "normals",
            expected: 13,
            found: 12,
        });
        assert!(matches!(shade, Error::Shade(_)));
        assert_eq!(
            shade.to_string(),
            "normals has 12 elements, but the input has 13 points"
        );

        let backend = Error::from(BackendError::UnknownName("sse9".into()));
        assert!(matches!(backend, Error::Backend(_)));
        assert_eq!(
            backend.to_string(),
            "GL_LIGHTING_BACKEND=\"sse9\" names no backend (portable, avx2 or avx512)"
        );

        let verify = Error::from(VerifyError::Shape("2 lights, expected 1".into()));
        assert!(matches!(verify, Error::Verify(_)));
        assert_eq!(verify.to_string(), "2 lights, expected 1");

        let transform = Error::from(TransformError::NormalMatrixOverflow { value: 1e39 });
        assert!(matches!(transform, Error::Transform(_)));
        assert_eq!(
            transform.to_string(),
            "modelview: the normal matrix (inverse-transpose of the upper 3x3) has an entry \
             1e39 that overflows f32"
        );
    }

    #[cfg(feature = "serde")]
    #[test]
    fn scene_errors_convert_and_the_source_chain_is_the_wrapped_errors() {
        let scene =
            crate::scene::Scene::from_json(r#"{"material": {"shininess": 129}}"#).unwrap_err();
        let e = Error::from(scene);
        assert!(matches!(e, Error::Scene(_)));
        assert_eq!(e.to_string(), "material.shininess: 129 is not in [0, 128]");

        // A scenario's scene error is the scenario error's source: the wrapper passes the
        // chain through rather than adding itself to it.
        let scenario = ScenarioError::Scene {
            index: 3,
            name: "dir1".into(),
            error: crate::scene::Scene::from_json("[]").unwrap_err(),
        };
        let expected_source = scenario.source().map(ToString::to_string);
        let e = Error::from(scenario);
        assert!(matches!(e, Error::Scenario(_)));
        assert!(
            e.to_string().starts_with("scenarios[3] (dir1).scene: "),
            "{e}"
        );
        assert_eq!(e.source().map(ToString::to_string), expected_source);
        assert!(expected_source.is_some());
    }
}
