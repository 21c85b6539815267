#!/usr/bin/env python3
"""wave_cost.py -- what an exact wave and a prediction cost, through the commands a user
types: median wall time of `grainline wave ...` and `grainline bca ...` (process included)
over 7 runs, next to the baseline `grainline --version` run the same way, and the times the
commands report themselves (`wall_ms`, `prediction.cost_ms`).

    python3 scripts/wave_cost.py        # uses $CARGO_TARGET_DIR/release/grainline or target/
"""
import json, os, statistics, subprocess, sys, time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXE = os.path.join(os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target")),
                   "release", "grainline")


def timed(args, n=7):
    walls, outs = [], []
    for _ in range(n):
        t = time.perf_counter()
        out = subprocess.run([EXE] + args, check=True, capture_output=True, text=True).stdout
        walls.append(time.perf_counter() - t)
        outs.append(out)
    return statistics.median(walls) * 1e3, outs


base, _ = timed(["--version"])
print("baseline `grainline --version`: %.1f ms (load %.1f)" % (base, os.getloadavg()[0]))
print("%-52s %10s %10s %12s" % ("command", "wall ms", "- base", "reported ms"))
waves = [["--b", "0", "--amplitude", "1"], ["--b", "4", "--amplitude", "1"],
         ["--b", "20", "--amplitude", "0.5"], ["--b", "1e-5", "--delta", "0.2", "--amplitude", "0.2"],
         ["--b", "1e-5", "--delta", "1", "--amplitude", "0.5"],
         ["--b", "1e-5", "--delta", "0.05", "--amplitude", "0.005"]]
for w in waves:
    ms, outs = timed(["wave"] + w + ["--json"])
    rep = statistics.median(json.loads(o)["wall_ms"] for o in outs)
    print("%-52s %10.1f %10.1f %12.1f" % ("wave " + " ".join(w), ms, ms - base, rep))
preds = [["--b", "1e-5"], ["--b", "4"], ["--b", "20"], ["--b", "1e-5", "--delta", "0.2"],
         ["--b", "1e-5", "--delta", "0.5"], ["--b", "1e-5", "--delta", "1"],
         ["--b", "1e-5", "--delta", "3"], ["--b", "4", "--delta", "1"], ["--b", "4", "--delta", "3"],
         ["--b", "1e-5", "--delta", "3", "--grains", "600"],
         ["--b", "1e-5", "--g", "1e-3", "--grains", "100"],
         ["--b", "1e-5", "--g", "1e-2", "--grains", "100"],
         ["--b", "4", "--g", "1e-3", "--grains", "100"], ["--b", "4", "--g", "1e-2", "--grains", "100"]]
for p in preds:
    ms, outs = timed(["bca"] + p + ["--json"])
    rep = statistics.median(json.loads(o)["prediction"]["cost_ms"] for o in outs)
    print("%-52s %10.1f %10.1f %12.1f" % ("bca " + " ".join(p), ms, ms - base, rep))
# the simulation the prediction replaces, run the same way
for scene in ["chain-sonic-b1e-5", "chain-precomp-d3-b1e-5", "chain-gravity-b1e-5"]:
    ms, _ = timed(["run", scene, "--headless", "--json"], n=3)
    print("%-52s %10.1f %10.1f" % ("run %s --headless --json" % scene, ms, ms - base))
