//! Fuzz target `slices`: the property is `checks::check_slices` (tests/fuzz_checks/mod.rs),
//! which `tests/fuzz_corpus.rs` also runs over the committed corpus.

#![no_main]

#[path = "../../tests/fuzz_checks/mod.rs"]
#[allow(dead_code)]
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| checks::check_slices(data));
