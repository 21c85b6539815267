#!/usr/bin/env python3
"""Scaling of the user paths (`grainline run` headless with recording off and on, and with
the TUI attached in tmux at 80x24, pace max, recording off): wall time per step (chain) and
per event (gas) against N, and within one long run (each tenth against the first).

Usage: scaling.py BIN OUT_DIR SVG   (scripts/scaling.sh sets them up)
Environment: REPS (default 1) runs per point (the median is kept); QUICK=1 shrinks the work.

What each curve should be:
- chain: a step integrates the active region only, so wall per step ∝ mean active width
  (summary `active.grain_steps / steps`) and wall per active grain-step is flat in N; in
  sonic vacuum the region is the few dozen grains around the front (grains behind it are
  frozen), so per step is flat in N too.
- gas: an event pops and pushes the event heap, so wall per event ≈ a + b·log N.
- within a run: flat (the last tenth within 20 % of the first).
"""
import json, os, statistics, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tui_runs

BIN, OUT, SVG = sys.argv[1], sys.argv[2], sys.argv[3]
REPS = int(os.environ.get("REPS", "1"))
QUICK = os.environ.get("QUICK") == "1"
os.makedirs(OUT, exist_ok=True)
REC = os.path.join(OUT, "run.mcap")
MODES = ("off", "rec", "tui")
LABEL = {"off": "headless, recording off", "rec": "headless, every step recorded",
         "tui": "TUI attached (tmux 80x24), recording off"}


def one(mode, scene, sets):
    if mode == "tui":
        r = tui_runs.tui(BIN, scene, sets, None)
    else:
        r = tui_runs.headless(BIN, scene, sets, REC if mode == "rec" else None)
        if mode == "rec":
            os.remove(REC)
    r["summary"] = {"active": r["summary"].get("active")}
    return r


def median_run(mode, scene, sets):
    runs = [one(mode, scene, sets) for _ in range(REPS)]
    runs.sort(key=lambda r: r["wall_s"] / r["steps"])
    return runs[len(runs) // 2]


def chain_dt(n):
    # dt = 0.01 for every N (a crossing is 125 N steps; 10^3 grains then time a short run,
    # fixed costs included). At dt = 1e-3 the tail behind the front stops freezing (the
    # active region's back end stays near grain 50), so the width, and the cost per step,
    # grow with the run: that is a property of the active region, not of the paths here.
    return 0.01


def chain_sets(n, t_end):
    return [f"chain.grains={n}", f"integrator.dt={chain_dt(n)}", f"run.t_end={t_end}"]


def gas_sets(n, coll):
    # t_end far enough (≥ ~0.5 N collisions per unit time) that the collisions stop the run.
    return [f"gas.grains={n}", f"gas.length={n}", f"run.collisions={coll}",
            f"run.t_end={20 * coll / n:g}"]


results = {"chain_n": [], "gas_n": [], "chain_tenths": {}, "gas_tenths": {}}
# FROM_JSON=OUT/scaling.json redraws the table and figure of an earlier run.
FROM = os.environ.get("FROM_JSON")
if FROM:
    results = json.load(open(FROM))

# Chain against N: a crossing (t = 1.25 N at speed ~0.84; dt = 0.01: 125 N steps), the
# largest sizes a fixed fraction of it.
chain_sizes = [1000, 10000, 100000] if QUICK else [1000, 10000, 100000, 1000000]
for n in chain_sizes if not FROM else []:
    frac = 1.0 if n <= 100000 else 0.2
    if QUICK:
        frac = min(frac, 0.1)
    t_end = 1.25 * n * frac
    for mode in MODES:
        r = median_run(mode, "chain", chain_sets(n, t_end))
        print(f"chain N={n:>8} {mode}: {r['wall_s'] / r['steps'] * 1e9:8.1f} ns/step "
              f"({r['steps']:.3g} steps, {frac:g} of the crossing)", flush=True)
        results["chain_n"].append({"n": n, "mode": mode, "fraction": frac, **r})

# Mean active width: grain-steps per step of the run's summary (every path runs the same
# trajectory).
widths = {int(k): v for k, v in results.get("widths", {}).items()}
for r in results["chain_n"]:
    if r["mode"] == "off":
        a = r["summary"]["active"]
        widths[r["n"]] = a["grain_steps"] / r["steps"]

# Gas against N: a fixed number of collisions.
gas_sizes = [100, 1000, 10000, 100000] if QUICK else [100, 1000, 10000, 100000, 1000000]
coll = 2_000_000 if QUICK else 10_000_000
for n in gas_sizes if not FROM else []:
    for mode in MODES:
        r = median_run(mode, "gas-m-3-6", gas_sets(n, coll))
        print(f"gas   N={n:>8} {mode}: {r['wall_s'] / r['steps'] * 1e9:8.1f} ns/event "
              f"({r['steps']:.3g} events)", flush=True)
        results["gas_n"].append({"n": n, "mode": mode, **r})

# Within one run: chain 10^5 to its crossing, gas 10^4 over 10^8 collisions.
long_chain = chain_sets(100000, 12500 if QUICK else 125000)
long_coll = 10_000_000 if QUICK else int(float(os.environ.get("GAS_LONG", "1e8")))
long_gas = gas_sets(10000, long_coll)
for mode in MODES if not FROM else []:
    for key, scene, sets in (("chain_tenths", "chain", long_chain),
                             ("gas_tenths", "gas-m-3-6", long_gas)):
        r = one(mode, scene, sets)
        p = r["phases"]
        per = [w / max(s, 1) for w, s in zip(p["wall_s"], p["steps"])]
        results[key][mode] = {"per_step": per, "last_over_first": p["last_over_first"],
                              "steps": r["steps"], "wall_s": r["wall_s"]}
        print(f"{key} {mode}: last tenth / first tenth per step = {p['last_over_first']:.3f} "
              f"({r['steps']:.3g} steps in {r['wall_s']:.1f} s)", flush=True)

results["widths"] = widths
if not FROM:
    json.dump(results, open(os.path.join(OUT, "scaling.json"), "w"), indent=1)

# The table for the README.
lines = ["| N | chain ns/step: off / rec / TUI | mean active width | ns per active grain-step (off) "
         "| gas ns/event: off / rec / TUI |", "|---|---|---|---|---|"]
for n in sorted(set(chain_sizes) | set(gas_sizes)):
    c = {r["mode"]: r for r in results["chain_n"] if r["n"] == n}
    g = {r["mode"]: r for r in results["gas_n"] if r["n"] == n}
    cs = " / ".join(f"{c[m]['wall_s'] / c[m]['steps'] * 1e9:.0f}" for m in MODES) if c else "—"
    if c and c["off"]["fraction"] < 1:
        cs += f" ({c['off']['fraction']:g} of the crossing)"
    w = f"{widths[n]:.1f}" if n in widths else "—"
    pg = f"{c['off']['wall_s'] / c['off']['steps'] / widths[n] * 1e9:.1f}" if c else "—"
    gs = " / ".join(f"{g[m]['wall_s'] / g[m]['steps'] * 1e9:.0f}" for m in MODES) if g else "—"
    lines.append(f"| 10^{len(str(n)) - 1} | {cs} | {w} | {pg} | {gs} |")
lines += ["", "| one long run: last tenth / first tenth, per step | headless off | headless rec | TUI |",
          "|---|---|---|---|"]
for key, what in (("chain_tenths", "chain 10^5 to its crossing (1.25e7 steps)"),
                  ("gas_tenths", f"gas 10^4, {long_coll:.0e} collisions")):
    lines.append(f"| {what} | " + " | ".join(
        f"{results[key][m]['last_over_first']:.3f}" for m in MODES) + " |")
open(os.path.join(OUT, "scaling.md"), "w").write("\n".join(lines) + "\n")
print("\n".join(lines))

# The figure.
import math
import matplotlib
matplotlib.use("svg")
import matplotlib.pyplot as plt

plt.rcParams["svg.hashsalt"] = "grainline"
fig, ax = plt.subplots(2, 2, figsize=(11, 8))
style = {"off": ("C0", "o"), "rec": ("C3", "s"), "tui": ("C2", "^")}
a = ax[0][0]
for m in MODES:
    pts = [(r["n"], r["wall_s"] / r["steps"] * 1e9) for r in results["chain_n"] if r["mode"] == m]
    a.plot(*zip(*pts), marker=style[m][1], color=style[m][0], label=LABEL[m])
off = {r["n"]: r for r in results["chain_n"] if r["mode"] == "off"}
k = statistics.median(off[n]["wall_s"] / off[n]["steps"] / widths[n] for n in chain_sizes)
a.plot(chain_sizes, [k * widths[n] * 1e9 for n in chain_sizes], "k--", lw=1,
       label="∝ mean active width (fit to recording off)")
a.set(xscale="log", yscale="log", xlabel="grains N", ylabel="wall ns per step",
      title="chain, dt = 0.01, to the crossing (10^6: first fifth)")
a.legend(fontsize=7)
a = ax[0][1]
for m in MODES:
    pts = [(r["n"], r["wall_s"] / r["steps"] * 1e9) for r in results["gas_n"] if r["mode"] == m]
    a.plot(*zip(*pts), marker=style[m][1], color=style[m][0], label=LABEL[m])
# Least squares a + b log N to recording off.
xs = [math.log(r["n"]) for r in results["gas_n"] if r["mode"] == "off"]
ys = [r["wall_s"] / r["steps"] * 1e9 for r in results["gas_n"] if r["mode"] == "off"]
mx, my = statistics.mean(xs), statistics.mean(ys)
b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
a.plot(gas_sizes, [my + b * (math.log(n) - mx) for n in gas_sizes], "k--", lw=1,
       label=f"a + b·ln N fit to recording off (b = {b:.1f} ns)")
a.set(xscale="log", xlabel="grains N", ylabel="wall ns per event",
      title=f"gas model M, {coll:.0e} collisions per run")
a.legend(fontsize=7)
for a, key, what in ((ax[1][0], "chain_tenths", "chain 10^5 to its crossing"),
                     (ax[1][1], "gas_tenths", f"gas 10^4, {long_coll:.0e} collisions")):
    for m in MODES:
        per = results[key][m]["per_step"]
        a.plot(range(1, 11), [p / per[0] for p in per], marker=style[m][1], color=style[m][0],
               label=f"{LABEL[m]}: last/first {results[key][m]['last_over_first']:.2f}")
    a.axhspan(0.8, 1.2, color="0.9", zorder=0)
    a.set(xlabel="tenth of the run", ylabel="wall per step / first tenth's", title=what,
          ylim=(0, 2))
    a.legend(fontsize=7)
fig.tight_layout()
fig.savefig(SVG, metadata={"Date": None})
print(f"wrote {SVG}")
