#!/usr/bin/env python3
"""chain_time_to_accuracy.py -- wall time to a pulse speed accurate to 1e-6 relative:
grainline (cheapest setting found) vs ../shared/peers/chain_scipy.py (DOP853, numpy RHS).

Case: sonic vacuum, B = 1e-5, N = 200 (--grains), fit window [min(20, N/5), N - min(10, N/10)).
Reference speed c_ref: scripts/chain_crosscheck.json (scipy DOP853 rtol 1e-11, atol 1e-13,
arrival times by root finding on the dense output), cross-checked against grainline's own
dop853 at tolerance 1e-13.

grainline: each candidate setting (gear6 with small steps through the impact, dop853 at several
tolerances, verlet) is run by the benchmark runner (BIN, printed JSON: wall_s, pulse_speed);
the cheapest one whose |c - c_ref| / c_ref <= 1e-6 wins. Its wall time includes the pulse
tracking (arrival times are measured during the run).

scipy: for each rtol (atol = 1e-3 rtol), the pulse speed is computed exactly like
chain_crosscheck.py (same DOP853 step sequence, arrival times by brentq on the dense output);
the *time* charged to scipy is only that of the plain chain_scipy.py run (solve_ivp to the same
t_end, final state only) -- the cheapest possible cost of reaching that state, which favours
scipy. The cheapest rtol reaching 1e-6 wins. Ratio = scipy wall / grainline wall.

Usage: chain_time_to_accuracy.py BIN [--grains N] [--reps R] [--peers DIR]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
TARGET = 1e-6


def grainline(bin_, args, reps):
    walls, out = [], None
    for _ in range(reps):
        out = json.loads(subprocess.run([bin_] + args, check=True, capture_output=True,
                                        text=True).stdout)
        walls.append(out["wall_s"])
    out["wall_s"] = statistics.median(walls)
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("bin")
    ap.add_argument("--grains", type=int, default=200)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--peers", default=os.path.join(HERE, "..", "..", "shared", "peers"))
    a = ap.parse_args()
    n, b = a.grains, 1e-5
    sys.path.insert(0, a.peers)
    import chain_scipy  # noqa: E402  (the peer itself: its solve_ivp call is what is timed)
    import chain_crosscheck as cc  # noqa: E402

    ref = json.load(open(os.path.join(HERE, "chain_crosscheck.json")))
    name = "sonic-b1e-5" + ("" if n == 200 else "-n%d" % n)
    case = next(c for c in ref["cases"] if c["case"] == name)
    c_ref = case["pulse_speed"]
    # long enough for the last fitted grain's velocity maximum (as chain_crosscheck.py stops)
    skip, stop = cc.fit_window(n)
    t_end = case["arrival_first_last"][1] * (1.0 + 3.0 / (stop - 1)) + 1.0
    rel = lambda c: abs(c - c_ref) / c_ref  # noqa: E731
    print("case %s: N=%d, B=%g, fit window [%d, %d), t_end=%.2f, c_ref=%.16g (scipy rtol 1e-11)"
          % (name, n, b, skip, stop, t_end, c_ref))

    base = [str(n), "--tend", "%.6f" % t_end, "--b", str(b), "--active", "1"]
    g_ref = grainline(a.bin, ["dop853"] + base + ["--tol", "1e-13", "--dt", "1e-2"], 1)
    print("grainline dop853 tol 1e-13: c=%.16g  rel diff to scipy %.2e" %
          (g_ref["pulse_speed"], rel(g_ref["pulse_speed"])))
    cands = []
    for dt in (5e-2, 4e-2, 3e-2, 2e-2, 1e-2):
        for iu, idt in ((2.0, dt / 20), (2.0, dt / 10), (4.0, dt / 10)):
            cands.append(("gear6 dt=%g impact %g@%g" % (dt, iu, idt),
                          ["gear6"] + base + ["--dt", str(dt), "--impact-until", str(iu),
                                              "--impact-dt", str(idt)]))
    for tol in (1e-6, 1e-7, 1e-8, 1e-9, 1e-10):
        cands.append(("dop853 tol=%g" % tol, ["dop853"] + base + ["--tol", str(tol),
                                                                  "--dt", "1e-2"]))
    for dt in (2e-3, 1e-3):
        cands.append(("verlet dt=%g impact 2@%g" % (dt, dt / 10),
                      ["verlet"] + base + ["--dt", str(dt), "--impact-until", "2",
                                           "--impact-dt", str(dt / 10)]))
    best = None
    print("%-34s %12s %10s %10s" % ("grainline setting", "pulse speed", "rel err", "wall s"))
    for label, args in cands:
        r = grainline(a.bin, args, a.reps)
        e = rel(r["pulse_speed"])
        print("%-34s %12.10f %10.2e %10.5f%s" % (label, r["pulse_speed"], e, r["wall_s"],
                                                 "  ok" if e <= TARGET else ""))
        if e <= TARGET and (best is None or r["wall_s"] < best[2]):
            best = (label, e, r["wall_s"])

    sbest = None
    print("%-34s %12s %10s %10s" % ("scipy DOP853 (chain_scipy.py)", "pulse speed", "rel err",
                                    "wall s"))
    for rtol in (1e-5, 1e-6, 1e-7, 1e-8, 1e-9):
        atol = rtol * 1e-3
        arr, _, _ = cc.simulate(cc.Chain(n, b, 0.0, 0.0), t_end, stop - 1, rtol=rtol, atol=atol)
        import numpy as np
        ks = np.arange(skip, stop)
        if np.isnan(arr[ks]).any():
            print("rtol %g: missing arrivals" % rtol)
            continue
        c, _ = cc.slope(ks, arr[ks])
        walls = []
        for _ in range(a.reps):
            w0 = time.perf_counter()
            r = chain_scipy.run_solve_ivp(n, t_end, "DOP853", rtol, atol, b, False)
            walls.append(r["wall_s"])
            del w0
        w = statistics.median(walls)
        e = rel(c)
        print("%-34s %12.10f %10.2e %10.5f%s" % ("rtol=%g atol=%g" % (rtol, atol), c, e, w,
                                                 "  ok" if e <= TARGET else ""))
        if e <= TARGET and (sbest is None or w < sbest[2]):
            sbest = (rtol, e, w)
    if best is None or sbest is None:
        print("no setting reached %g" % TARGET)
        sys.exit(1)
    print("time to a pulse speed within %g relative: grainline %s %.5f s (err %.1e); "
          "scipy DOP853 rtol %g %.4f s (err %.1e); ratio scipy/grainline = %.1f"
          % (TARGET, best[0], best[2], best[1], sbest[0], sbest[2], sbest[1],
             sbest[2] / best[2]))


if __name__ == "__main__":
    main()
