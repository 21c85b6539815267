#!/usr/bin/env python3
"""Damped chain, N = 100, sonic vacuum: arrival times and peak velocities of grains 5, 10,
20, 40, 80 (1-based) from an independent scipy DOP853 run (rtol 1e-10) of
  x_i'' = f_{i-1} - f_i,  f_j = max(0, F(d_j) + γ g(d_j) ḋ_j) for d_j = x_j - x_{j+1} > 0,
F(d) = d^{3/2} + B d^6, g = 1 (viscous) or √d (kuwabara-kono), grain 1 kicked with speed 1,
against `grainline run` (RK4, dt below). A peak is located as a zero of the grain's
acceleration (scipy's event location on its dense output); the arrival is the time of the
grain's largest velocity maximum. Usage: diss_crosscheck.py [--dt DT] [--quick]"""
import sys, os, json, time
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from diss_common import ensure_scipy, grainline
ensure_scipy()
import numpy as np
from scipy.integrate import solve_ivp

N, T_END = 100, 160.0
GRAINS = [5, 10, 20, 40, 80]


def forces(x, v, b, gamma, kk):
    d = x[:-1] - x[1:]
    dd = v[:-1] - v[1:]
    dp = np.where(d > 0, d, 0.0)
    F = dp * np.sqrt(dp) + b * dp ** 6
    g = np.sqrt(dp) if kk else 1.0
    f = np.where(d > 0, np.maximum(0.0, F + gamma * g * dd), 0.0)
    return f


def scipy_run(b, gamma, kk):
    def rhs(t, y):
        x, v = y[:N], y[N:]
        f = forces(x, v, b, gamma, kk)
        a = np.zeros(N)
        a[1:] += f
        a[:-1] -= f
        return np.concatenate([v, a])

    def ev(k):
        def e(t, y):
            x, v = y[:N], y[N:]
            lo = max(k - 1, 0)
            f = forces(x[lo:k + 2], v[lo:k + 2], b, gamma, kk)
            left = f[0] if k > 0 else 0.0
            right = f[-1] if k < N - 1 else 0.0
            return left - right
        e.direction = -1
        return e

    y0 = np.zeros(2 * N)
    y0[N] = 1.0
    events = [ev(k - 1) for k in GRAINS]
    sol = solve_ivp(rhs, (0, T_END), y0, method="DOP853", rtol=1e-10, atol=1e-13,
                    events=events, dense_output=False)
    out = {}
    for k, te, ye in zip(GRAINS, sol.t_events, sol.y_events):
        if len(te) == 0:
            out[k] = (None, None)
            continue
        vs = ye[:, N + k - 1]
        i = int(np.argmax(vs))
        out[k] = (te[i], vs[i])
    return out


def ours(b, gamma, model, dt):
    d = grainline("run", "chain", "--headless", "--json", "--no-record",
                  "--set", f"chain.grains={N}", "--set", f"chain.b={b}",
                  "--set", f"run.t_end={T_END}", "--set", "integrator.method=rk4",
                  "--set", f"integrator.dt={dt}",
                  "--set", f"effects.dissipation.model={model}",
                  "--set", f"effects.dissipation.gamma={gamma}")
    arr, peaks = d["arrival_times"], d["decay"]["peak_velocities"]
    return {k: (arr[k - 1], peaks[k - 1]) for k in GRAINS}


def main():
    dt = float(sys.argv[sys.argv.index("--dt") + 1]) if "--dt" in sys.argv else 2.5e-4
    quick = "--quick" in sys.argv
    rows, worst = [], 0.0
    cases = [(b, g, m) for b in (1e-5, 4.0) for g in (1e-3, 1e-2, 1e-1)
             for m in ("viscous", "kuwabara-kono")]
    if quick:
        cases = cases[:2]
    print(f"{'B':>6} {'gamma':>6} {'model':>14} {'grain':>5} {'t scipy':>14} {'rel dt':>9} {'v scipy':>14} {'rel dv':>9}")
    for b, g, m in cases:
        t0 = time.time()
        ref = scipy_run(b, g, m == "kuwabara-kono")
        mine = ours(b, g, m, dt)
        for k in GRAINS:
            (ts, vs), (tg, vg) = ref[k], mine[k]
            if ts is None or tg is None:
                print(f"{b:>6g} {g:>6g} {m:>14} {k:>5} not reached")
                rows.append(dict(b=b, gamma=g, model=m, grain=k, missing=True))
                worst = float("inf")
                continue
            et, ev = abs(tg - ts) / ts, abs(vg - vs) / vs
            worst = max(worst, et, ev)
            rows.append(dict(b=b, gamma=g, model=m, grain=k, t_scipy=ts, t_grainline=tg,
                             v_scipy=vs, v_grainline=vg, rel_t=et, rel_v=ev))
            print(f"{b:>6g} {g:>6g} {m:>14} {k:>5} {ts:>14.8f} {et:>9.2e} {vs:>14.10f} {ev:>9.2e}")
        print(f"   ({time.time() - t0:.1f} s)", file=sys.stderr)
    print(f"largest relative difference: {worst:.3e} (target 1e-5), grainline rk4 dt = {dt}")
    with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "diss_crosscheck.json"), "w") as f:
        json.dump(dict(dt=dt, worst=worst, rows=rows), f, indent=1)
    sys.exit(0 if worst <= 1e-5 else 1)


main()
