#!/usr/bin/env bash
# The soft engine's speed against the event-driven one at the thesis' scale (gas-m-3-6:
# N = L = 1000, model M, γ = 1e-4, walls 3 | 6) and against the C event-driven peer's
# collisions per second, all timed from outside as a user types the commands, medians of
# REPEATS runs, interleaved. Soft step dt = t0/20, at the thesis' t0 and at a dilute one.
# Usage: scripts/bench-gas-soft.sh [REPEATS]
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
PEERS=${PEERS:-$ROOT/../shared/peers}
REPEATS=${1:-3}
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
gcc -O3 -march=native -ffp-contract=off -o "$OUT/gas_event" "$PEERS/gas_event.c" -lm
# GL=path/to/grainline skips the build (a binary built elsewhere from this checkout).
if [ -z "${GL:-}" ]; then
  cargo build --release --quiet
  GL=${CARGO_TARGET_DIR:-target}/release/grainline
fi
python3 - "$GL" "$OUT/gas_event" "$REPEATS" <<'PY'
import json, subprocess, sys, time, statistics
gl, peer, reps = sys.argv[1], sys.argv[2], int(sys.argv[3])
t0 = 3.141592653589793 / (2 - 1e-8) ** 0.5
base = f"{gl} run gas-m-3-6 --headless --json --no-record".split()
cases = {
    "C peer (event), 2e6 collisions": [peer, "1000", "2000000", "--seed", "1"],
    "grainline event, t = 2000": base + ["--set", "run.t_end=2000"],
    "grainline soft, t0 = 2.22, t = 50": base + ["--set", "integrator.method=soft",
        "--set", f"integrator.dt={t0/20}", "--set", "run.t_end=50"],
    "grainline soft, t0 = 0.0111, t = 2": base + ["--set", "integrator.method=soft",
        "--set", "gas.t0=0.0111", "--set", f"integrator.dt={0.0111/20}", "--set", "run.t_end=2"],
}
res = {k: [] for k in cases}
for _ in range(reps):
    for k, cmd in cases.items():
        a = time.perf_counter()
        out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
        w = time.perf_counter() - a
        try:
            j = json.loads(out)
        except json.JSONDecodeError:
            j = json.loads(out.strip().splitlines()[-1])
        sim_t = j.get("time")
        res[k].append((w, j["collisions"], sim_t))
print(f"{'run':<38} {'wall s':>8} {'collisions':>11} {'coll/s':>10} {'wall s/unit t':>14}")
rows = {}
for k, r in res.items():
    w = statistics.median(x[0] for x in r)
    c = r[0][1]
    t = r[0][2]
    rows[k] = (w, c, t)
    per = f"{w / t:14.3e}" if t else f"{'-':>14}"
    print(f"{k:<38} {w:8.3f} {c:11d} {c / w:10.3e} {per}")
c_peer = rows["C peer (event), 2e6 collisions"]
ev = rows["grainline event, t = 2000"]
for k in list(rows)[2:]:
    w, c, t = rows[k]
    print(f"{k}: wall per unit time {w / t / (ev[0] / ev[2]):.0f}x the event engine's; "
          f"collisions/s {c / w / (c_peer[1] / c_peer[0]):.4f}x the C peer's")
print(f"(medians of {reps}; load {open('/proc/loadavg').read().split()[0]})")
PY
