//! Fuzz target `scene_json`: the property is `checks::check_scene_json` (tests/fuzz_checks/mod.rs),
//! which `tests/fuzz_corpus.rs` also runs over the committed corpus.

#![no_main]

#[path = "../../tests/fuzz_checks/mod.rs"]
#[allow(dead_code)]
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| checks::check_scene_json(data));
