//! Lane types on `core::arch` for the CPUs detected at run time.

#[cfg(target_arch = "x86_64")]
#[cfg_attr(
    not(test),
    allow(dead_code, reason = "constructed by the run-time dispatch")
)]
pub(crate) mod avx2;
#[cfg(target_arch = "x86_64")]
#[cfg_attr(
    not(test),
    allow(dead_code, reason = "constructed by the run-time dispatch")
)]
pub(crate) mod avx512;
#[cfg(all(test, target_arch = "x86_64"))]
mod testing;
