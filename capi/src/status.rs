//! Statuses and errors: [`GlLightingStatus`], what every fallible entry point returns; the
//! per-thread last-error message behind [`gl_lighting_last_error`]; and [`guard`], which
//! runs an entry point's body, turns its [`Failure`] into a status and a stored message, and
//! stops a Rust panic at the C boundary. A failure's message is built only when the call
//! fails, so a successful call allocates nothing here; [`arg`] and [`put`] check the
//! pointer arguments every entry point takes.

use core::ffi::c_char;
use std::borrow::Cow;
use std::cell::RefCell;
use std::ffi::CString;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// The result of every fallible entry point. `GL_LIGHTING_STATUS_OK` is 0; every other
/// value is a failure, and `gl_lighting_last_error()` then returns its message.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GlLightingStatus {
    /// Success.
    Ok = 0,
    /// A required pointer argument or field is NULL.
    NullPointer = 1,
    /// The lighting state breaks one of OpenGL's rules (the message names the field and
    /// value, e.g. `lights[2].spot_cutoff: 95 is not in [0, 90] and is not 180`).
    InvalidState = 2,
    /// An enumerant field holds a value it does not accept (e.g. `color_material.face`).
    InvalidEnum = 3,
    /// A stride smaller than its element (0 included): elements of one stream would
    /// overlap.
    InvalidStride = 4,
    /// A count whose byte extent, `(count - 1) * stride + element size`, does not fit in
    /// the address space (or in `PTRDIFF_MAX`).
    SizeOverflow = 5,
    /// An output's `count` differs from the points' `count`, or there are no outputs, or
    /// more than `GL_LIGHTING_MAX_OUTPUTS`.
    LengthMismatch = 6,
    /// The transform state is rejected (a non-finite entry, a singular modelview).
    InvalidTransform = 7,
    /// The backend name is unknown, or this CPU cannot run it.
    InvalidBackend = 8,
    /// An internal error (a Rust panic, caught at the boundary). Please report it.
    Panic = 9,
}

/// A failed call: the status it returns and the message `gl_lighting_last_error` gives.
#[derive(Debug)]
pub(crate) struct Failure {
    pub(crate) status: GlLightingStatus,
    pub(crate) message: Cow<'static, str>,
}

impl Failure {
    /// A failure with `status` and `message` (a static string or a formatted one).
    pub(crate) fn new(status: GlLightingStatus, message: impl Into<Cow<'static, str>>) -> Self {
        Self {
            status,
            message: message.into(),
        }
    }
}

thread_local! {
    /// The message of the last failed call on this thread. Per thread, so that the
    /// message a thread reads is always that of its own call, with no locking.
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

fn set_last_error(message: &str) {
    let bytes: Vec<u8> = message.bytes().filter(|&b| b != 0).collect();
    let message = CString::new(bytes).unwrap_or_default();
    // `try_with`: during thread teardown the slot may be gone; the status still reports
    // the failure.
    let _ = LAST_ERROR.try_with(|slot| {
        if let Ok(mut slot) = slot.try_borrow_mut() {
            *slot = message;
        }
    });
}

/// Runs an entry point's body: converts its failure into a status and a stored message,
/// and stops a panic at the boundary.
pub(crate) fn guard(body: impl FnOnce() -> Result<(), Failure>) -> GlLightingStatus {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => GlLightingStatus::Ok,
        Ok(Err(failure)) => {
            set_last_error(&failure.message);
            failure.status
        }
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown".to_owned());
            set_last_error(&format!("internal error (Rust panic): {what}"));
            GlLightingStatus::Panic
        }
    }
}

/// Checks an argument pointer and reads the struct it points to (at any alignment: the
/// header requires none).
///
/// # Safety
///
/// `ptr` is NULL or points to a valid, initialized `T`.
pub(crate) unsafe fn arg<T: Copy>(ptr: *const T, name: &'static str) -> Result<T, Failure> {
    if ptr.is_null() {
        return Err(Failure::new(
            GlLightingStatus::NullPointer,
            format!("{name} is NULL"),
        ));
    }
    // SAFETY: not NULL, and a valid `T` by the caller's contract; an unaligned read
    // accepts any address, and every `T` here is plain data (`Copy`).
    Ok(unsafe { ptr.read_unaligned() })
}

/// Writes `value` to an output argument.
///
/// # Safety
///
/// `ptr` is NULL or valid for a write of a `T` (alignment not required).
pub(crate) unsafe fn put<T>(ptr: *mut T, name: &'static str, value: T) -> Result<(), Failure> {
    if ptr.is_null() {
        return Err(Failure::new(
            GlLightingStatus::NullPointer,
            format!("{name} is NULL"),
        ));
    }
    // SAFETY: not NULL, and valid for a write by the caller's contract; unaligned writes
    // accept any address.
    unsafe { ptr.write_unaligned(value) };
    Ok(())
}

/// The message of the last call on this thread that failed, one line naming the argument
/// or field and its value; `""` when none has failed. The string belongs to the library:
/// it stays valid until the next failing call on the same thread.
#[unsafe(no_mangle)]
pub extern "C" fn gl_lighting_last_error() -> *const c_char {
    LAST_ERROR
        .try_with(|slot| slot.try_borrow().map(|s| s.as_ptr()).ok())
        .ok()
        .flatten()
        .unwrap_or(c"".as_ptr())
}
