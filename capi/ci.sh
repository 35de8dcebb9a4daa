#!/usr/bin/env bash
# CI of the C API: builds the libraries and the header (build.sh), checks that the
# committed header is what cbindgen generates from the Rust declarations, compiles the C
# example as C99 and as C++17 with warnings as errors, links it against the static and the
# shared library, runs each, compares its colors with the Rust reference under the verify
# rules, and runs the example and the misuse test under AddressSanitizer. (The Rust side
# is not ASan-instrumented: ASan checks the C programs' memory and every access the
# library makes through the C heap's interceptors, not Rust's own stack accesses.)
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"
target_dir="${CARGO_TARGET_DIR:-$root/target}"
out="$target_dir/capi/ci"
rm -rf "$out"
mkdir -p "$out"

cc="${CC:-cc}"
cxx="${CXX:-c++}"
lib="$target_dir/capi/lib"
# The static library's own dependencies (rustc --print native-static-libs on Linux).
static_libs=(-lpthread -ldl -lm)
cflags=(-Wall -Wextra -Werror -pedantic -I capi/include)

echo "--- build the libraries and the header (into $out, to compare)"
bash capi/build.sh --header "$out/gl_lighting.h"

echo "--- the committed header is what cbindgen generates from the Rust declarations"
if ! diff -u capi/include/gl_lighting.h "$out/gl_lighting.h"; then
    echo "capi/include/gl_lighting.h is stale: run bash capi/build.sh and commit it" >&2
    exit 1
fi

echo "--- compile: C99 and C++17, static and shared"
for prog in examples/interleaved tests/misuse; do
    name="$(basename "$prog")"
    "$cc" -std=c99 "${cflags[@]}" -O2 "capi/$prog.c" "$lib/libgl_lighting.a" \
        "${static_libs[@]}" -o "$out/$name-static"
    "$cc" -std=c99 "${cflags[@]}" -O2 "capi/$prog.c" -L "$lib" -lgl_lighting -lm \
        -Wl,-rpath,"$lib" -o "$out/$name-shared"
    "$cxx" -std=c++17 "${cflags[@]}" -x c++ -O2 "capi/$prog.c" -x none \
        "$lib/libgl_lighting.a" "${static_libs[@]}" -o "$out/$name-cxx"
    "$cc" -std=c99 "${cflags[@]}" -g -O1 -fsanitize=address -fno-omit-frame-pointer \
        "capi/$prog.c" "$lib/libgl_lighting.a" "${static_libs[@]}" -o "$out/$name-asan"
    "$cc" -std=c99 "${cflags[@]}" -g -O1 -fsanitize=address -fno-omit-frame-pointer \
        "capi/$prog.c" -L "$lib" -lgl_lighting -lm -Wl,-rpath,"$lib" -o "$out/$name-asan-shared"
done
# The shared build must load the library by its installed name.
if ! readelf -d "$out/interleaved-shared" | grep -q 'NEEDED.*\[libgl_lighting\.so\]'; then
    echo "interleaved-shared does not depend on libgl_lighting.so" >&2
    exit 1
fi

echo "--- run"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:halt_on_error=1"
for build in static shared cxx asan asan-shared; do
    echo "interleaved-$build:"
    "$out/interleaved-$build"
    echo "misuse-$build:"
    "$out/misuse-$build" >"$out/misuse-$build.log" || {
        cat "$out/misuse-$build.log"
        exit 1
    }
    tail -n 1 "$out/misuse-$build.log"
done

echo "--- the C example's colors against the Rust reference (verify rules)"
"$out/interleaved-static" --dump >"$out/interleaved.txt"
cargo run --release -q -p gl-lighting-capi --example compare_c_output -- "$out/interleaved.txt"
echo "C API: all checks passed"
