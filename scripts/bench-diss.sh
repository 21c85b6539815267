#!/usr/bin/env bash
# Cost of damped contacts, measured through `grainline run` as a user types it (headless,
# recording off), interleaved, medians of REPS runs, as ratios in this one run:
#  1. the conservative chain before this work (BASE_BIN, built from BASE_REV) vs now;
#  2. the damped chain (each model, γ = 0.01) vs the conservative one, same N, dt, method,
#     per grain-step integrated, in three regimes. The cost is the run's stepping time: the
#     wall time of its run loop that the run reports tenth by tenth (`phases.wall_s`, summed),
#     so a run's fixed costs (start-up, the wave prediction, the BCA tables, which depend on
#     t_end and differ between damped and conservative scenes) stay out of it; the runs
#     are long enough (closed and vacuum: 4e5 steps) that the noise of one is a few %:
#     - closed: precompression δ = 1, every contact stays closed, active region off;
#     - vacuum: sonic vacuum, active region off (every grain integrated, most contacts open);
#     - vacuum-active: sonic vacuum with the active region on (the default): a damped chain
#       keeps contacts closed behind its pulse, so it integrates more grains; the ratio is
#       per grain actually integrated, and the ratio of integrated grain-steps is shown.
#    Next to it, from the run's sampled contact census (`active.closed_contact_steps`,
#    `active.evaluated_contact_steps`: every `active.census_every` steps, from the positions),
#    the contacts carrying force per grain-step (conservative → damped) and the cost ratio
#    per closed contact-step and per evaluated contact-step (those in the lanes of 8 the
#    sonic-vacuum kernels compute; every contact with a precompression).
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
NEW=$T/release/grainline BASE=$BASE_T/release/grainline REPS=${REPS:-3} \
  METHODS=${METHODS:-gear6 verlet rk4} python3 - <<'PY'
import os, subprocess, json, statistics
new, base, reps = os.environ["NEW"], os.environ["BASE"], int(os.environ["REPS"])
regimes = {
    "closed": ["--set", "chain.grains=1000", "--set", "run.t_end=400", "--set",
               "effects.precompression.delta=1", "--set", "integrator.active_region=false"],
    "vacuum": ["--set", "chain.grains=1000", "--set", "run.t_end=400", "--set",
               "integrator.active_region=false"],
    "vacuum-active": ["--set", "chain.grains=2000", "--set", "run.t_end=1000"],
}
def one(binary, extra):
    """(stepping s per grain-step, grain-steps, stepping s, stepping s per closed
    contact-step, per evaluated contact-step, closed contacts per grain-step) of one run."""
    out = subprocess.run([binary, "run", "chain", "--headless", "--json", "--no-record", *extra],
                         check=True, capture_output=True, text=True).stdout
    d = json.loads(out)
    a = d["active"]
    step_s = sum(d["phases"]["wall_s"])
    g = max(a["grain_steps"], 1)
    # a base binary without the census reports none: 0
    k = a.get("closed_contact_steps") or 0.0
    e = a.get("evaluated_contact_steps") or 0.0
    return (step_s / g, g, step_s, step_s / max(k, 1.0), step_s / max(e, 1.0), k / g)
diss = lambda m: ["--set", f"effects.dissipation.model={m}", "--set", "effects.dissipation.gamma=0.01"]
worst = 0.0
for regime, reg in regimes.items():
    for method in os.environ["METHODS"].split():
        meth = reg + ["--set", f"integrator.method={method}"]
        cases = {"conservative": (new, meth), "viscous": (new, meth + diss("viscous")),
                 "kuwabara-kono": (new, meth + diss("kuwabara-kono"))}
        if regime == "closed":
            cases["base conservative"] = (base, meth)
        res = {k: [] for k in cases}
        for _ in range(reps):
            for k, (b, e) in cases.items():
                res[k].append(one(b, e))
        med = {k: [statistics.median(x[i] for x in v) for i in range(6)] for k, v in res.items()}
        per = {k: m[0] for k, m in med.items()}
        c = per["conservative"]
        line = (f"{regime:>13} {method:>6}: conservative {c*1e9:6.2f} ns/grain-step, "
                f"{med['conservative'][5]:.4f} closed contacts/grain-step")
        if "base conservative" in per:
            line += f" (now/before {c/per['base conservative']:.3f})"
        print(line)
        for m in ("viscous", "kuwabara-kono"):
            r = per[m] / c
            worst = max(worst, r)
            print(f"{'':>13} {'':>6}  {m:>13}: {r:.3f}x per grain-step, "
                  f"{med[m][1]/med['conservative'][1]:.2f}x the grain-steps, "
                  f"stepping {med[m][2]/med['conservative'][2]:.2f}x; "
                  f"{med[m][5]:.4f} closed contacts/grain-step, "
                  f"{med[m][3]/med['conservative'][3]:.3f}x per closed contact-step, "
                  f"{med[m][4]/med['conservative'][4]:.3f}x per evaluated contact-step",
                  flush=True)
print(f"largest damped/conservative cost per grain-step: {worst:.3f}x (target 1.3x)")
PY
