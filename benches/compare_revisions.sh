#!/usr/bin/env bash
# The cost of one 1 ms fmi2DoStep of an earlier revision's FMU beside the current
# one's, in one run (docs/performance.md, "Before and after"):
#   bash benches/compare_revisions.sh [REV]      (REV defaults to 761b8b8, the last
#                                                 commit before the crates by role)
# Builds REV's FMUs once in a worktree under target/revisions/ (with its own
# fmu_build), the current FMUs, then runs the dostep_ab example (CPU time, median of
# 400 rounds of 1000 steps per build, interleaved), with and without the host's 13
# output reads, and valgrind callgrind's instructions per fmi2DoStep of each build.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
REV=${1:-761b8b8}
TARGET=${CARGO_TARGET_DIR:-$ROOT/target}
OLD_SRC=$ROOT/target/revisions/src-$REV
OLD_TARGET=$ROOT/target/revisions/target-$REV
if [[ ! -f "$OLD_TARGET/fmu/walker3d-fmi2.fmu" ]]; then
    bash fmu_import/need-libclang.sh # an older fmu_build may need the fmi crate
    [[ -d "$OLD_SRC" ]] || git worktree add -f --detach "$OLD_SRC" "$REV"
    (cd "$OLD_SRC" && CARGO_TARGET_DIR=$OLD_TARGET cargo run --release -q -p fmu_build)
fi
cargo run --release -q -p fmu_build
cargo build --release -q -p walker3d_fmu --example dostep_ab
AB=$TARGET/release/examples/dostep_ab
FMUS=("$OLD_TARGET/fmu/walker3d-fmi2.fmu" "$TARGET/fmu/walker3d-fmi2.fmu")
"$AB" "${FMUS[@]}"
"$AB" "${FMUS[@]}" --read
if ! command -v valgrind >/dev/null; then
    apt-get update -qq && apt-get install -y -qq valgrind
fi
echo "instructions per call (valgrind callgrind, 2000 + 20000 steps):"
for k in 0 1; do
    for read in "" --read; do
        out=$(mktemp)
        valgrind --tool=callgrind --toggle-collect=fmi2DoStep --toggle-collect=fmi2GetReal \
            --callgrind-out-file="$out" "$AB" "${FMUS[@]}" --rounds 20 --only $k $read >/dev/null 2>&1
        total=$(grep -m1 '^summary:' "$out" | awk '{print $2}')
        echo "  $(awk -v t="$total" 'BEGIN{printf "%.0f", t/22000}') per step${read:+ with the reads}  ${FMUS[$k]}"
        rm -f "$out"
    done
done
