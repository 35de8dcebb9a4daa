#!/usr/bin/env bash
# Measures how long a downstream crate takes to build gl-lighting: `cargo build --release`
# of a minimal crate that depends on this repository's gl-lighting by path (default
# features), from an empty target directory each time, with the registry already cached.
# Prints the wall time, the CPU time (user + system, all processes: steadier than the wall
# time on a busy machine) and the peak memory (largest resident set of any one process) of
# each run, from /usr/bin/time -v.
#
# Usage: ./compile-time.sh [RUNS]   (default 3)
#
# The crate is written to a temporary directory; its main shades a few points with
# `shade_vertices` and with the generic `Shader::shade`, as a user's program would.
# Dependency versions are those of the repository's Cargo.lock.
set -euo pipefail

runs=${1:-3}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
unset CARGO_TARGET_DIR CARGO_BUILD_TARGET_DIR

mkdir -p "$work/crate/src"
cat >"$work/crate/Cargo.toml" <<EOF
[package]
name = "gl-lighting-compile-time"
version = "0.0.0"
edition = "2024"
publish = false

[dependencies]
gl-lighting = { path = "$repo" }

[workspace]
EOF
cat >"$work/crate/src/main.rs" <<'EOF'
//! A minimal downstream program: one scenario, a few points, two drivers.
use gl_lighting::glam::Vec4;
use gl_lighting::scenarios::ScenarioFile;

fn main() {
    let file = ScenarioFile::benchmark();
    let shader = file.scenario("spot8").unwrap().shader().unwrap();
    let points = file.generator.vertices(1000);
    let mut colors = vec![Vec4::ZERO; points.len()];
    shader.shade_vertices(&points, &mut colors).unwrap();
    let mut rgba = vec![[0u8; 4]; points.len()];
    shader.shade(&points[..], &mut rgba[..]).unwrap();
    println!("{:?} {:?}", colors[0], rgba[0]);
}
EOF
cp "$repo/Cargo.lock" "$work/crate/Cargo.lock"

echo "crate: gl-lighting at $repo ($(git -C "$repo" rev-parse --short HEAD 2>/dev/null || echo 'not a git checkout'))"
echo "$(cargo --version); $(rustc --version)"
grep -m1 'model name' /proc/cpuinfo || true
echo "cpus: $(nproc)"
# Fill the registry cache (sources already downloaded are not fetched again), so that the
# timed builds download nothing.
(cd "$work/crate" && cargo fetch --quiet)

for i in $(seq 1 "$runs"); do
    rm -rf "$work/target"
    echo "run $i: load before: $(uptime | sed 's/.*load/load/')"
    (cd "$work/crate" && /usr/bin/time -v -o "$work/time.txt" \
        cargo build --release --quiet --target-dir "$work/target")
    wall=$(sed -n 's/.*Elapsed (wall clock) time.*: //p' "$work/time.txt")
    peak=$(sed -n 's/.*Maximum resident set size (kbytes): //p' "$work/time.txt")
    user=$(sed -n 's/.*User time (seconds): //p' "$work/time.txt")
    sys=$(sed -n 's/.*System time (seconds): //p' "$work/time.txt")
    cpu=$(awk -v u="$user" -v s="$sys" 'BEGIN { printf "%.1f", u + s }')
    echo "run $i: wall $wall, CPU ${cpu} s (user $user + sys $sys), peak RSS $((peak / 1024)) MiB"
    echo "run $i: load after: $(uptime | sed 's/.*load/load/')"
done
