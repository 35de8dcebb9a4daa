#!/usr/bin/env bash
# Builds the C API: target/capi/lib/libgl_lighting.a and libgl_lighting.so (release), and
# regenerates capi/include/gl_lighting.h with cbindgen, which it installs if missing.
#
#   bash capi/build.sh            build the libraries and the header
#   bash capi/build.sh --header F write the header to F instead (ci.sh compares it)
set -euo pipefail
cd "$(dirname "$0")/.."

# The cbindgen version the committed header was generated with: another version may
# format it differently, and the CI check compares the header byte for byte.
cbindgen_version="0.29.4"
header="capi/include/gl_lighting.h"
if [ "${1:-}" = "--header" ]; then
    header="$2"
fi

if ! cbindgen --version 2>/dev/null | grep -qx "cbindgen $cbindgen_version"; then
    cargo install cbindgen --version "$cbindgen_version" --locked
fi

target_dir="${CARGO_TARGET_DIR:-$PWD/target}"
cargo build --release -p gl-lighting-capi --lib
lib_dir="$target_dir/capi/lib"
mkdir -p "$lib_dir" "$target_dir/capi/include"
cp "$target_dir/release/libgl_lighting_capi.a" "$lib_dir/libgl_lighting.a"
cp "$target_dir/release/libgl_lighting_capi.so" "$lib_dir/libgl_lighting.so"

cbindgen --quiet --config capi/cbindgen.toml --crate gl-lighting-capi --output "$header" capi
if [ "${1:-}" != "--header" ]; then
    cp "$header" "$target_dir/capi/include/gl_lighting.h"
fi
echo "built $lib_dir/libgl_lighting.a, $lib_dir/libgl_lighting.so and $header"
