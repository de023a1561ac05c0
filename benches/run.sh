#!/usr/bin/env bash
# The performance comparison of docs/performance.md, in one run on this machine:
#   1. a Python venv with numpy and scipy from PyPI (target/bench-venv, made once),
#   2. the Rust benchmarks (`cargo bench --bench walk`: CPU time and wall time of
#      one simulated second free-running and in 1 ms co-simulation steps, and of
#      the initialisation),
#   3. the scipy peer (benches/peer_scipy.py) on the same gait, at the Rust
#      walker's own tolerances (rtol 1e-10, atol 1e-12) and at rtol 1e-9,
#   4. a summary with the Rust-vs-scipy ratio: target/bench/summary.txt (and .json).
#
# Usage: bash benches/run.sh            (about 3 minutes)
#        BENCH_QUICK=1 bash benches/run.sh   (shorter measurements, noisier)
# Respects CARGO_TARGET_DIR and CRITERION_HOME. Leaves OPENBLAS_CORETYPE and the
# rest of the environment alone.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
TARGET=${CARGO_TARGET_DIR:-$ROOT/target}
CRITERION_DIR=${CRITERION_HOME:-$TARGET/criterion}
OUT=$ROOT/target/bench
VENV=$ROOT/target/bench-venv
mkdir -p "$OUT"

if [[ -n "${BENCH_QUICK:-}" ]]; then
    CRITERION_ARGS=(--warm-up-time 1 --measurement-time 2)
    REPEAT=3
else
    CRITERION_ARGS=()
    REPEAT=10
fi

echo "== Python venv ($VENV)"
if [[ ! -x "$VENV/bin/python" ]]; then
    python3 -m venv "$VENV"
fi
if ! "$VENV/bin/python" -c "import numpy, scipy" 2>/dev/null; then
    "$VENV/bin/python" -m pip install --quiet --upgrade pip
    "$VENV/bin/python" -m pip install --quiet numpy scipy
fi
"$VENV/bin/python" -c "import numpy, scipy, sys; print('numpy', numpy.__version__, 'scipy', scipy.__version__, 'Python', sys.version.split()[0])"

LOAD_START=$(cut -d' ' -f1-3 /proc/loadavg)

echo "== the gait for the peer (examples/orbit_json.rs)"
cargo run --quiet --release --example orbit_json > "$OUT/orbit.json"

echo "== cargo bench --bench walk"
# Stale estimates must not pass for this run's.
rm -rf "$CRITERION_DIR/cpu" "$CRITERION_DIR/wall"
cargo bench --bench walk -- "${CRITERION_ARGS[@]}" 2>&1 | tee "$OUT/criterion.log"

echo "== scipy peer"
for rtol in 1e-10 1e-9; do
    echo "-- rtol $rtol"
    "$VENV/bin/python" benches/peer_scipy.py --json "$OUT/orbit.json" --rtol "$rtol" --atol 1e-12 \
        --repeat "$REPEAT" --out "$OUT/peer_rtol$rtol.json" | tee "$OUT/peer_rtol$rtol.log"
done

LOAD_END=$(cut -d' ' -f1-3 /proc/loadavg)

echo "== summary"
"$VENV/bin/python" - "$CRITERION_DIR" "$OUT" "$LOAD_START" "$LOAD_END" <<'EOF'
import json, os, subprocess, sys

crit, out, load_start, load_end = sys.argv[1:5]

def estimate(group, bench):
    with open(os.path.join(crit, group, bench, "new", "estimates.json")) as f:
        e = json.load(f)
    med = e["median"]
    return med["point_estimate"], med["confidence_interval"]["lower_bound"], med["confidence_interval"]["upper_bound"]

def sh(*cmd):
    try:
        return subprocess.run(cmd, capture_output=True, text=True, check=True).stdout.strip()
    except Exception:
        return "?"

cpu_model = "?"
with open("/proc/cpuinfo") as f:
    for line in f:
        if line.startswith("model name"):
            cpu_model = line.split(":", 1)[1].strip()
            break
rev = sh("git", "rev-parse", "--short", "HEAD")
dirty = sh("git", "status", "--porcelain", "--untracked-files=no")
rust = {}
for clock in ("cpu", "wall"):
    for bench in ("run_1s", "advance_1ms_x1000", "walker_new"):
        rust[f"{clock}/{bench}"] = estimate(clock, bench)
peers = {}
for rtol in ("1e-10", "1e-9"):
    with open(os.path.join(out, f"peer_rtol{rtol}.json")) as f:
        peers[rtol] = json.load(f)

ms = lambda ns: ns / 1e6
lines = []
lines.append(f"machine: {sh('nproc')} cores, {cpu_model}; load average {load_start} at start, {load_end} at end")
lines.append(f"code: git {rev}{' + uncommitted changes' if dirty else ''}; {sh('rustc', '--version')}")
lines.append("Rust (criterion medians [95% CI of the median]), per simulated second unless noted:")
labels = {
    "run_1s": "(a) free-running run(1 s, 1 kHz samples)",
    "advance_1ms_x1000": "(b) 1000 x advance(1 ms), moving deck",
    "walker_new": "(c) Walker::new (per walker, not per second)",
}
for bench, label in labels.items():
    c, w = rust[f"cpu/{bench}"], rust[f"wall/{bench}"]
    lines.append(f"  {label:46s} CPU {ms(c[0]):8.4f} ms [{ms(c[1]):.4f}, {ms(c[2]):.4f}]   wall {ms(w[0]):8.4f} ms")
lines.append("  targets: (a) <= 0.1 ms, (b) <= 0.5 ms of CPU per simulated second")
lines.append("scipy peer (solve_ivp DOP853, events, 1 kHz t_eval; CPU median of the walks), per simulated second:")
for rtol, p in peers.items():
    a = p["agreement_bw"]
    lines.append(
        f"  rtol {rtol:5s} atol {p['atol']:g}: CPU {p['cpu_per_sim_second'] * 1e3:8.3f} ms "
        f"(fastest walk {p['cpu_per_sim_second_min'] * 1e3:.3f}); "
        f"{p['accepted_steps_per_s']:.0f} steps/s, {p['rhs_per_s']:.0f} rhs/s; max |dGRF| vs Rust "
        f"{a['per_foot_all_axes_2s_bw']:.1e} BW (first 2 s), {a['per_foot_all_axes_full_bw']:.1e} BW (10 s)"
    )
a_cpu = rust["cpu/run_1s"][0] / 1e9
b_cpu = rust["cpu/advance_1ms_x1000"][0] / 1e9
ratio = {r: p["cpu_per_sim_second"] / a_cpu for r, p in peers.items()}
lines.append(
    f"ratio scipy / Rust (a), like for like at rtol 1e-10: {ratio['1e-10']:.0f}x "
    f"(scipy at rtol 1e-9: {ratio['1e-9']:.0f}x); scipy free-running / Rust (b): "
    f"{peers['1e-10']['cpu_per_sim_second'] / b_cpu:.1f}x"
)
text = "\n".join(lines)
print(text)
with open(os.path.join(out, "summary.txt"), "w") as f:
    f.write(text + "\n")
with open(os.path.join(out, "summary.json"), "w") as f:
    json.dump({"rust_ns_median_ci": rust, "peer": peers, "ratio_scipy_over_rust_a": ratio,
               "machine": {"nproc": sh("nproc"), "cpu": cpu_model, "load_start": load_start, "load_end": load_end},
               "git": rev, "dirty": bool(dirty)}, f, indent=1)
print(f"(written to {os.path.join(out, 'summary.txt')})")
EOF
