#!/usr/bin/env bash
# Cost of damped contacts, measured through `grainline run` as a user types it (headless,
# recording off, active region off so every run integrates the same grains), interleaved:
#  1. the conservative chain before this work (BASE_BIN, built from BASE_REV) vs now;
#  2. the damped chain (each model) vs the conservative one, same N, dt, method.
# Reports wall-clock medians and grain-steps per second (from the run's JSON) as ratios.
# Usage: scripts/bench-diss.sh [BASE_REV] (default: the merge base with main)
set -euo pipefail
cd "$(dirname "$0")/.."
T=${CARGO_TARGET_DIR:-target}
BASE_REV=${1:-$(git merge-base HEAD main)}
BASE_SRC=${BASE_SRC:-$T-basesrc}
BASE_T=${BASE_T:-$T-base}
[ -n "${SKIP_BUILD:-}" ] || cargo build --release --bin grainline >/dev/null
if [ ! -x "$BASE_T/release/grainline" ]; then
  [ -d "$BASE_SRC" ] || git worktree add -f "$BASE_SRC" "$BASE_REV" >/dev/null
  (cd "$BASE_SRC" && CARGO_TARGET_DIR="$BASE_T" cargo build --release --bin grainline >/dev/null)
fi
NEW=$T/release/grainline BASE=$BASE_T/release/grainline REPS=${REPS:-5} python3 - <<'PY'
import os, subprocess, json, time, statistics
new, base, reps = os.environ["NEW"], os.environ["BASE"], int(os.environ["REPS"])
common = ["run", "chain", "--headless", "--json", "--no-record", "--set", "chain.grains=1000",
          "--set", "run.t_end=200", "--set", "integrator.active_region=false"]
def one(binary, extra):
    t0 = time.perf_counter()
    out = subprocess.run([binary, *common, *extra], check=True, capture_output=True, text=True).stdout
    wall = time.perf_counter() - t0
    return wall, json.loads(out)["grain_steps_per_s"]
diss = lambda m: ["--set", f"effects.dissipation.model={m}", "--set", "effects.dissipation.gamma=0.01"]
for method in ("gear6", "verlet", "rk4"):
    meth = ["--set", f"integrator.method={method}"]
    cases = {"base conservative": (base, meth), "conservative": (new, meth),
             "viscous": (new, meth + diss("viscous")), "kuwabara-kono": (new, meth + diss("kuwabara-kono"))}
    res = {k: [] for k in cases}
    for _ in range(reps):
        for k, (b, e) in cases.items():
            res[k].append(one(b, e))
    med = {k: (statistics.median(w for w, _ in v), statistics.median(g for _, g in v)) for k, v in res.items()}
    c = med["conservative"]
    print(f"{method}: conservative now/before wall {c[0]/med['base conservative'][0]:.3f}, grain-steps/s {c[1]/med['base conservative'][1]:.3f}")
    for m in ("viscous", "kuwabara-kono"):
        print(f"{method}: {m} cost per grain-step vs conservative: wall {med[m][0]/c[0]:.3f}x, from grain-steps/s {c[1]/med[m][1]:.3f}x")
PY
