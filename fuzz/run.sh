#!/usr/bin/env bash
# Builds every fuzz target and runs each for a bounded time; exits non-zero on a finding.
#
# Usage: fuzz/run.sh [SECONDS_PER_TARGET]    (default 30)
#
# Needs a nightly toolchain (installed with rustup if missing) and cargo-fuzz (installed with
# `cargo install cargo-fuzz --locked` if missing). Each target starts from its committed
# corpus, tests/fuzz_corpus/<target>/, and writes new inputs to a temporary directory, so a
# run never changes the committed corpus. A crashing input is left in
# fuzz/artifacts/<target>/; see fuzz/README.md for how to reproduce and explain it.
set -euo pipefail

seconds="${1:-30}"
if ! [[ "$seconds" =~ ^[0-9]+$ ]] || [ "$seconds" -eq 0 ]; then
    echo "usage: $0 [SECONDS_PER_TARGET]" >&2
    exit 2
fi
cd "$(dirname "${BASH_SOURCE[0]}")"

if ! cargo +nightly --version >/dev/null 2>&1; then
    rustup toolchain install nightly --profile minimal
fi
if ! cargo fuzz --version >/dev/null 2>&1; then
    cargo install cargo-fuzz --locked
fi

cargo +nightly fuzz build
mapfile -t targets < <(cargo +nightly fuzz list)

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
failed=()
for target in "${targets[@]}"; do
    mkdir -p "$work/$target"
    echo "== $target: ${seconds}s"
    # A target without a committed corpus (capi) starts from its own inputs only.
    corpus=()
    if [ -d "../tests/fuzz_corpus/$target" ]; then
        corpus=("../tests/fuzz_corpus/$target")
    fi
    if cargo +nightly fuzz run "$target" "$work/$target" "${corpus[@]}" -- \
        -max_total_time="$seconds" -timeout=30 -rss_limit_mb=2048 >"$work/$target.log" 2>&1; then
        # libFuzzer's final line: "Done N runs in S second(s)".
        grep -E '^Done [0-9]+ runs' "$work/$target.log" || tail -n 3 "$work/$target.log"
    else
        failed+=("$target")
        echo "FINDING in $target:"
        # The panic message (the check names the property and the decoded input), or the
        # sanitizer's report.
        grep -E -A 8 "panicked at|ERROR: AddressSanitizer" "$work/$target.log" | head -n 40 || true
        grep -E "Test unit written to|artifact_prefix" "$work/$target.log" || tail -n 20 "$work/$target.log"
    fi
done

if [ "${#failed[@]}" -ne 0 ]; then
    echo "fuzzing found problems in: ${failed[*]}" >&2
    exit 1
fi
echo "all ${#targets[@]} targets ran ${seconds}s each without a finding"
