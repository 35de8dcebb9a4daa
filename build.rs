//! Tells the crate whether it is compiled without optimization (`--cfg
//! gl_lighting_unoptimized`). The kernel forces its pieces inline so that optimized builds
//! compile them inside each backend's `#[target_feature]` entry point; unoptimized code
//! gives every inlined temporary a stack slot of its own, so there the large pieces stay
//! calls, which keeps a debug build's driver frames small (see `tests/stack.rs`).

fn main() {
    println!("cargo::rustc-check-cfg=cfg(gl_lighting_unoptimized)");
    println!("cargo::rerun-if-changed=build.rs");
    if std::env::var("OPT_LEVEL").is_ok_and(|level| level == "0") {
        println!("cargo::rustc-cfg=gl_lighting_unoptimized");
    }
}
