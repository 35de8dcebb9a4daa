//! Names the shared library `libgl_lighting.so` in its ELF soname: cargo writes it as
//! `libgl_lighting_capi.so` and `capi/build.sh` installs it as `libgl_lighting.so`, and a
//! program linked against it must record (and later look up) the installed name.

fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    if os == "linux" || os == "android" || os.ends_with("bsd") {
        println!("cargo::rustc-cdylib-link-arg=-Wl,-soname,libgl_lighting.so");
    }
}
