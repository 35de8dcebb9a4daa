//! Names the tests that a build without some optional feature leaves out, as ignored tests,
//! so that `cargo test` reports them (`... ignored, needs feature ...`) instead of compiling
//! those suites to nothing.
//!
//! In the repository every feature the tests need is on for every test build (the crate's
//! dev-dependency on itself, in `Cargo.toml`), so these show up only with
//! `--no-default-features` or in the published package, which has no dev-dependency on
//! itself: there, `cargo test --all-features` runs everything.

#[cfg(not(feature = "proptest"))]
#[test]
#[ignore = "needs feature `proptest`: the property tests (tests/kernel_vs_reference.rs, \
            tests/drivers.rs, tests/verify_mutants.rs, the front end properties in \
            tests/front_end.rs) and the strategies' unit tests were not built; run \
            `cargo test --all-features`"]
fn property_tests_need_feature_proptest() {}

#[cfg(not(feature = "rayon"))]
#[test]
#[ignore = "needs feature `rayon`: the parallel driver's tests (tests/parallel.rs) were \
            not built; run `cargo test --all-features`"]
fn parallel_tests_need_feature_rayon() {}

#[cfg(not(feature = "serde"))]
#[test]
#[ignore = "needs feature `serde` (a default feature): the scene format's tests, the \
            non-finite input tests (tests/non_finite.rs), the fuzz corpus replay \
            (tests/fuzz_corpus.rs) and the scenario file tests were not built; run \
            `cargo test --all-features`"]
fn scene_tests_need_feature_serde() {}
