#!/usr/bin/env python3
"""How fast a gas scene forgets its initial state: the wall fluxes and the kinetic energy per
time block, averaged over the seeds of a sweep folder, with standard errors.

Usage: scripts/gas-relaxation.py SWEEP_DIR [--coarse K]
  SWEEP_DIR: a folder written by `grainline sweep SCENE --seeds S` (one point).

Reads `energy_series` (cumulative wall energies, E_dis and E_kin at the first sample of each
time block) of every task, merges neighbouring blocks K at a time, and prints per interval the
ensemble means ± s.e. of Q_hot, Q_cold, the dissipation rate (per unit time) and E_kin/N at
the interval's start. The plateau is the mean over the last half of the run; the warm-up
printed at the end is the start of the first interval from which every later interval agrees
with the plateau within 3 combined standard errors, for all four quantities.
"""
import json
import math
import os
import sys


def mean_se(xs):
    n = len(xs)
    m = sum(xs) / n
    v = sum((x - m) ** 2 for x in xs) / (n - 1) if n > 1 else 0.0
    return m, math.sqrt(v / n)


def main():
    args = sys.argv[1:]
    coarse = 8
    if "--coarse" in args:
        i = args.index("--coarse")
        coarse = int(args[i + 1])
        del args[i : i + 2]
    if len(args) != 1:
        sys.exit(__doc__)
    tasks = os.path.join(args[0], "tasks")
    runs = []
    for name in sorted(os.listdir(tasks)):
        if name.endswith(".json"):
            s = json.load(open(os.path.join(tasks, name)))["summary"]
            runs.append(s)
    if len(runs) < 2:
        sys.exit(f"{tasks}: need at least 2 finished tasks")
    n_grains = runs[0]["grains"]
    series = [r["energy_series"] for r in runs]
    nb = min(len(s) for s in series)
    times = [p["t"] for p in series[0][:nb]]
    for s in series:
        if any(abs(p["t"] - t) > 1e-9 * max(1.0, t) for p, t in zip(s, times)):
            sys.exit("tasks have different block times (different scenes or run lengths?)")
    # Points every `coarse` blocks, plus the end of the run.
    idx = list(range(0, nb, coarse))

    def point(r, s, i):
        if i is None:
            return r["time"], {
                "qh": r["e_inj_hot"] - r["e_abs_hot"],
                "qc": r["e_abs_cold"] - r["e_inj_cold"],
                "dis": r["e_dis"],
                "ek": r["e_kin"],
            }
        p = s[i]
        return p["t"], {
            "qh": p["e_inj_hot"] - p["e_abs_hot"],
            "qc": p["e_abs_cold"] - p["e_inj_cold"],
            "dis": p["e_dis"],
            "ek": p["e_kin"],
        }

    marks = idx + [None]
    rows = []
    for a, b in zip(marks[:-1], marks[1:]):
        per = {"qh": [], "qc": [], "dis": [], "ek": []}
        for r, s in zip(runs, series):
            ta, pa = point(r, s, a)
            tb, pb = point(r, s, b)
            dt = tb - ta
            for k in ("qh", "qc", "dis"):
                per[k].append((pb[k] - pa[k]) / dt)
            per["ek"].append(pa["ek"] / n_grains)
        rows.append((ta, tb, {k: mean_se(v) for k, v in per.items()}, per))
    t_end = rows[-1][1]
    # Plateau: per seed, the average over the last half (rates from the cumulative energies;
    # E_kin/N as the mean of the interval starts there).
    late = [r for r in rows if r[0] >= 0.5 * t_end]
    plateau = {}
    for k in ("qh", "qc", "dis"):
        plateau[k] = mean_se(
            [sum(r[3][k][j] * (r[1] - r[0]) for r in late) / sum(r[1] - r[0] for r in late)
             for j in range(len(runs))]
        )
    plateau["ek"] = mean_se(
        [sum(r[3]["ek"][j] for r in late) / len(late) for j in range(len(runs))]
    )
    names = {"qh": "Q_hot", "qc": "Q_cold", "dis": "dis rate", "ek": "E_kin/N"}
    print(f"{len(runs)} seeds, N = {n_grains}, run to t = {t_end:g}; intervals of {coarse} blocks")
    print(f"{'t_from':>8} {'t_to':>8} " + " ".join(f"{names[k]:>19}" for k in names))

    def ok(r, k):
        (m, s), (pm, ps) = r[2][k], plateau[k]
        return abs(m - pm) <= 3.0 * math.hypot(s, ps)

    for r in rows:
        cells = []
        for k in names:
            m, s = r[2][k]
            cells.append(f"{m:9.4f} ±{s:7.4f}{' ' if ok(r, k) else '*'}")
        print(f"{r[0]:8.1f} {r[1]:8.1f} " + " ".join(cells))
    print("plateau  (last half) " + " ".join(f"{plateau[k][0]:9.4f} ±{plateau[k][1]:7.4f} " for k in names))
    print("* = differs from the plateau by more than 3 combined standard errors")
    warm = None
    for i in range(len(rows)):
        if all(ok(r, k) for r in rows[i:] for k in names):
            warm = rows[i][0]
            break
    print(f"warm-up (every later interval within 3 s.e. of the plateau): t = {warm}")


if __name__ == "__main__":
    main()
