#!/usr/bin/env bash
# Instructions and L1 data-cache misses per env-step of the Rust batch, counted by cachegrind:
# the same build counts the same on every run, whatever else the machine is doing, so two builds
# can be compared on a shared host where timings move by a quarter.
#
#   bash benchmarks/instructions.sh [N] [ACTIONS] [RAYS] [STEPS] [DT]
#
# N environments (1024), ACTIONS `expert` (the COLREGs-APF expert's, the default) or `sine`,
# RAYS rangefinder rays (0), STEPS batch steps (40), DT the physics step (the default), one thread. The counts of a run that only
# builds the batch are subtracted from those of a run that also steps it, and the difference is
# divided by N x STEPS. Needs valgrind. To compare two commits, run it in a worktree of each.
set -euo pipefail
cd "$(dirname "$0")/.."
n="${1:-1024}"
actions="${2:-expert}"
rays="${3:-0}"
steps="${4:-40}"
dt=("${@:5:1}")
command -v valgrind > /dev/null || { echo "needs valgrind (apt install valgrind)" >&2; exit 2; }
cargo build --release --quiet -p asv-sim --example step_profile
bin="${CARGO_TARGET_DIR:-target}/release/examples/step_profile"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT

# Prints the instruction count and the L1 data-miss count of one run.
count() {
    RAYON_NUM_THREADS=1 valgrind --tool=cachegrind --cache-sim=yes \
        --cachegrind-out-file="$scratch/out" "$bin" "$n" "${1}steps" "$rays" "$actions" "${dt[@]}" 2>&1 \
        | awk '/I +refs:/ {gsub(",", "", $4); i = $4} /D1 +misses:/ {gsub(",", "", $4); d = $4} END {print i, d}'
}

read -r i0 d0 < <(count 0)
read -r i1 d1 < <(count "$steps")
awk -v i0="$i0" -v d0="$d0" -v i1="$i1" -v d1="$d1" -v n="$n" -v s="$steps" \
    -v what="N = $n, $actions actions, $rays rays${dt:+, physics step $dt s}" 'BEGIN {
        printf "%s: %.0f instructions, %.1f L1 data misses per env-step\n", what, (i1 - i0) / (n * s), (d1 - d0) / (n * s)
    }'
