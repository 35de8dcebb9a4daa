#!/usr/bin/env bash
# Builds and runs the debug-build probe (this directory's crate) in three setups and prints
# one table: ns per point per driver in each, and each setup's ratio to release.
#
#   release  `cargo run --release`
#   recipe   `cargo run`: the dev profile with this crate's Cargo.toml as it is, i.e. the
#            dependencies (gl-lighting included) at opt-level 3, debug assertions on
#   plain    `cargo run` with the recipe overridden (`--config
#            'profile.dev.package."*".opt-level=0'`): everything at opt-level 0
#
# Usage:
#   ./run.sh                 the three setups, timed (a few minutes on 2 cores, plus builds)
#   ./run.sh --check         only the no-crash pass: the recipe setup (unoptimized probe over
#                            the optimized library), every driver once on 2 MiB stacks
#   ./run.sh --rounds N      the three setups in turn, N times over (default 3), keeping
#                            each driver's fastest time per setup: the machine's slow
#                            spells then hit every setup alike instead of one of them
#   ./run.sh -- ARGS         ARGS go to the probe (e.g. -- --reps 3 --min-ms 100)
#
# Each setup builds in its own target directory under ./target (or under
# $CARGO_TARGET_DIR when that is set). The exit status is non-zero when any driver crashed
# or wrote wrong colors in any setup.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
cd "$here"
targets=${CARGO_TARGET_DIR:-$here/target}
unset CARGO_TARGET_DIR

check=false
rounds=3
probe_args=()
while [[ $# -gt 0 ]]; do
    case $1 in
        --check) check=true ;;
        --rounds) shift; rounds=${1:?--rounds needs a number} ;;
        --) shift; probe_args=("$@"); break ;;
        -h|--help) sed -n '2,23p' "$0"; exit 0 ;;
        *) echo "run.sh: unknown argument $1 (try --help)" >&2; exit 2 ;;
    esac
    shift
done

# The cargo arguments of each setup.
declare -A setup_args=(
    [release]="--release"
    [recipe]=""
    [plain]="--config profile.dev.package.\"*\".opt-level=0"
)

# run_setup NAME [PROBE ARGS...]: builds and runs the probe in setup NAME; its output goes to
# $out/NAME.txt and to the terminal. Returns the probe's exit status.
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
run_setup() {
    local name=$1
    shift
    local -a cargo_args
    read -r -a cargo_args <<<"${setup_args[$name]}"
    echo "== $name: cargo run ${setup_args[$name]}" >&2
    local start=$SECONDS
    cargo build --quiet --target-dir "$targets/$name" "${cargo_args[@]}"
    echo "== $name: built in $((SECONDS - start)) s; load: $(uptime | sed 's/.*load/load/')" >&2
    local status=0
    cargo run --quiet --target-dir "$targets/$name" "${cargo_args[@]}" -- "$@" \
        | tee -a "$out/$name.txt" || status=$?
    echo "== $name: ran in $((SECONDS - start)) s in all" >&2
    return "$status"
}

if $check; then
    # The pairing that must not crash: this crate unoptimized, gl-lighting optimized.
    run_setup recipe --check "${probe_args[@]}"
    exit
fi

grep -m1 'model name' /proc/cpuinfo || true
echo "avx512f: $(grep -c avx512f /proc/cpuinfo || true) of $(grep -c ^processor /proc/cpuinfo) cpus"
echo "load before: $(uptime)"
failed=0
for round in $(seq 1 "$rounds"); do
    echo "== round $round of $rounds" >&2
    for name in release recipe plain; do
        run_setup "$name" "${probe_args[@]}" || failed=1
    done
done
echo "load after: $(uptime)"

# One table per clock from the probe's machine-readable lines:
# probe<TAB>name<TAB>cpu ns<TAB>wall ns<TAB>status.
table() {
    awk -F'\t' -v col="$1" '
        { setup = FILENAME; sub(/.*\//, "", setup); sub(/\.txt$/, "", setup) }
        $1 == "probe" {
            if (!($2 in seen)) { seen[$2] = 1; order[++n] = $2 }
            # The fastest round that ran; a failure in any round is shown.
            if ($5 != "ok") status[setup, $2] = $5
            else if (!((setup, $2) in status)) status[setup, $2] = "ok"
            if ($5 == "ok" && (!((setup, $2) in ns) || $col + 0 < ns[setup, $2] + 0))
                ns[setup, $2] = $col
        }
        function cell(setup, name,    v) {
            if (!((setup, name) in status)) return "missing"
            if (status[setup, name] != "ok") {
                v = status[setup, name]; sub(/:.*/, "", v); return v
            }
            v = ns[setup, name]
            if (setup != "release" && ns["release", name] > 0 && status["release", name] == "ok")
                return sprintf("%s (%.1fx)", v, v / ns["release", name])
            return v
        }
        END {
            printf "| driver | release | dev + recipe | plain dev |\n"
            printf "| --- | ---: | ---: | ---: |\n"
            for (i = 1; i <= n; i++)
                printf "| `%s` | %s | %s | %s |\n", order[i], cell("release", order[i]),
                    cell("recipe", order[i]), cell("plain", order[i])
        }
    ' "$out/release.txt" "$out/recipe.txt" "$out/plain.txt"
}

echo
echo "CPU time, ns per point (ratio to release); spot8, 65,536 points"
echo "(all threads' CPU time: for shade_par the work of every thread, not its latency)"
table 3
echo
echo "Wall time, ns per point (ratio to release)"
table 4

# The statuses that were not ok, in full.
grep -h -P '^probe\t' "$out"/*.txt | awk -F'\t' '$5 != "ok"' | sort -u | sed 's/^/not ok: /' || true
exit "$failed"
