#!/usr/bin/env bash
# Simulation throughput with the TUI attached (tmux, 80x24, pace max) against the same run
# headless, for the big systems a view must not slow down: a 10^6-grain chain and a
# 10^5-grain gas, each with recording off and with every step (event) recorded. steps/s is
# steps / the controller's wall time (headless: `--json`; TUI: the table `grainline run`
# prints when it is quit), runs alternate headless / TUI; the ratio is
# median(TUI) / median(headless). Also printed: the UI thread's CPU time over the simulation
# thread's, steps per CPU second of the simulation thread on both sides (sampled from /proc:
# what a loaded machine's scheduling does not move), and how often the screen changed per second (polled at 20 Hz for 3 s; the TUI
# draws at most --fps, default 15, times a second).
# Usage: scripts/bench-tui.sh [path/to/grainline] [runs]   (default target/release/grainline, 3)
# CHAIN_TEND (default 250000: a fifth of the 10^6-grain crossing, 2.5e7 steps at dt 0.01)
# and GAS_COLLISIONS (default 3e7) set the work of each run.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=$(realpath "${1:-${CARGO_TARGET_DIR:-target}/release/grainline}")
RUNS=${2:-3}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
export BIN RUNS TMP CHAIN_TEND=${CHAIN_TEND:-250000} GAS_COLLISIONS=${GAS_COLLISIONS:-30000000}
echo "load before: $(uptime)"
python3 - <<'EOF'
import os, statistics, sys
sys.path.insert(0, "scripts")
import tui_runs

binary, runs, tmp = os.environ["BIN"], int(os.environ["RUNS"]), os.environ["TMP"]
cases = [
    ("chain 1e6", "chain", ["chain.grains=1000000", "integrator.dt=0.01",
                            f"run.t_end={os.environ['CHAIN_TEND']}"]),
    ("gas 1e5", "gas-m-3-6", ["gas.grains=100000", "gas.length=100000",
                              f"run.collisions={os.environ['GAS_COLLISIONS']}"]),
]
for name, scene, sets in cases:
    for record in (False, True):
        h, t, ui, fps, hc, tc = [], [], [], [], [], []
        for i in range(runs):
            rec = f"{tmp}/run.mcap" if record else None
            # Headless runs in a tmux session of its own as well (same scheduling group).
            r = tui_runs.headless(binary, scene, sets, rec)
            h.append(r["rate"])
            hc.append(r["cpu_rate"] or float("nan"))
            if rec:
                os.remove(rec)
            r = tui_runs.tui(binary, scene, sets, rec, fps_probe=3.0 if i == 0 else 0.0)
            if rec:
                os.remove(rec)
            t.append(r["rate"])
            tc.append(r["cpu_rate"] or float("nan"))
            ui.append(r["ui_over_sim_cpu"])
            if r["screen_changes_per_s"] is not None:
                fps.append(r["screen_changes_per_s"])
        mh, mt = statistics.median(h), statistics.median(t)
        label = f"{name}, {'every step recorded' if record else 'recording off'}"
        print(f"{label}:")
        print(f"  headless steps/s {' '.join(f'{x:.4g}' for x in h)}")
        print(f"  tui      steps/s {' '.join(f'{x:.4g}' for x in t)}")
        print(f"  median: headless {mh:.4g}, tui {mt:.4g}, tui/headless = {mt / mh:.3f}")
        ch, ct = statistics.median(hc), statistics.median(tc)
        print(f"  per CPU second of the simulation thread (the view's own cost, whatever the "
              f"load): headless {ch:.4g}, tui {ct:.4g}, tui/headless = {ct / ch:.3f}")
        print(f"  UI thread CPU / simulation thread CPU (median) {statistics.median(ui):.4f}; "
              f"screen changes/s {' '.join(f'{x:.1f}' for x in fps)}", flush=True)
EOF
echo "load after:  $(uptime)"
