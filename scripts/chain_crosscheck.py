#!/usr/bin/env python3
"""chain_crosscheck.py -- independent tight-tolerance reference for grainline's chain pulse speed.

Setup (Python 3.11):  pip install numpy scipy mpmath
Run (shared 2-core machine: ~2.5 min CPU, ~7 min wall when the cores are busy):
    nice python3 scripts/chain_crosscheck.py            # all cases -> scripts/chain_crosscheck.json
    nice python3 scripts/chain_crosscheck.py --case sonic-b4 --no-write

Model (PHYSICS.md section 2, written again here; 0-based grains, grain 0 struck with v = 1):
    u_k  displacement of grain k from its static position, +x from grain 0 towards grain N-1
    d_j  = delta_j + u_j - u_{j+1}       compression of contact j (grains j, j+1), j = 0..N-2
    F(d) = d^{3/2} + B d^6 for d > 0, else 0 (no tension)
    G_j  = F(d_j) - F(delta_j)           exact static state: the end forces f = F(delta)
                                         (precompression) or the weights g (gravity) cancel
                                         the static contact forces exactly and are removed
    u_k'' = G_{k-1} - G_k                (G_{-1} = 0; G_{N-1} = 0, or the wall below)
  sonic vacuum:   delta_j = 0
  precompression: delta_j = delta, held by F(delta) inward at both ends
  gravity g:      weight g on every grain (+x), contact j carries (j+1) g statically,
                  F(delta_j) = (j+1) g; grain N-1 rests on a rigid wall through the same
                  contact law, d_wall = delta_wall + u_{N-1}, F(delta_wall) = N g.
Energy (conserved, E = 1/2 at t = 0):  sum v^2/2 + sum_j [V(d_j) - V(delta_j) - F(delta_j)(d_j - delta_j)],
    V(d) = (2/5) d^{5/2} + (B/7) d^7.

Integration: scipy.integrate.DOP853 (rtol 1e-11, atol 1e-13), stepped by hand. Arrival time at
grain k = time of the maximum of v_k: after each step, grains whose acceleration changed from
> 0 to <= 0 are located by brentq on a_k(t) evaluated from the step's dense interpolant; the
largest such maximum of v_k is kept. Pulse speed = least-squares slope of grain index vs
arrival time over grains [skip, N - tail), skip = min(20, N/5), tail = min(10, N/10) (also
reported: 1/slope of arrival time vs grain index). Gravity: also local speeds over sliding
10-grain windows, against the BCA arrival times fitted the same way.

BCA speeds come from scripts/bca_reference.py (mpmath tanh-sinh, 30 digits), a code
independent of grainline's Rust BCA. rel_error = |c_bca - c_sim| / c_bca (PHYSICS.md).
"""
import argparse
import json
import os
import platform
import sys
import time

try:
    import numpy as np
    import scipy
    from scipy.integrate import DOP853
    from scipy.optimize import brentq
    import mpmath as mp
except ImportError as exc:  # pragma: no cover
    sys.exit("chain_crosscheck.py needs numpy, scipy and mpmath: pip install numpy scipy mpmath"
             " (%s)" % exc)

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bca_reference as ref  # noqa: E402

SCRIPT_VERSION = "1.0"
RTOL, ATOL = 1e-11, 1e-13
WINDOW = 10

# name, N, B, delta, g
CASES = [
    ("sonic-b1e-5", 200, 1e-5, 0.0, 0.0),
    ("sonic-b4", 200, 4.0, 0.0, 0.0),
    ("sonic-b20", 200, 20.0, 0.0, 0.0),
    ("precomp-b1e-5-d0.05", 200, 1e-5, 0.05, 0.0),
    ("precomp-b1e-5-d0.2", 200, 1e-5, 0.2, 0.0),
    ("precomp-b4-d0.05", 200, 4.0, 0.05, 0.0),
    ("precomp-b4-d0.2", 200, 4.0, 0.2, 0.0),
    ("gravity-b1e-5-g1e-3", 100, 1e-5, 0.0, 1e-3),
]
# the same sonic/precompressed cases on N = 1000 (fit window [20, 990)): shows how much the
# N = 200 window still feels the start-up transient
CASES += [(n + "-n1000", 1000, b, d, g) for (n, N, b, d, g) in CASES if g == 0.0]
# beyond the required cases: where the thesis' bounds stop holding (PHYSICS.md, last section)
REQUIRED = len(CASES)
CASES += [
    ("precomp-b1e-5-d1", 200, 1e-5, 1.0, 0.0),
    ("precomp-b1e-5-d3", 200, 1e-5, 3.0, 0.0),
    ("gravity-b1e-5-g1e-2", 100, 1e-5, 0.0, 1e-2),
]
COARSE_RTOL = 1e-9  # every case is rerun at this tolerance: sensitivity of the pulse speed
# thesis claims on the BCA error (PHYSICS.md section 2)
CLAIMS = {"sonic": 0.025, "precomp": 0.08, "gravity": 0.10}


def force(d, B):
    dp = np.maximum(d, 0.0)
    d3 = dp * dp * dp
    return dp * np.sqrt(dp) + B * d3 * d3


def potential(d, B):
    dp = np.maximum(d, 0.0)
    return 0.4 * dp * dp * np.sqrt(dp) + (B / 7.0) * dp ** 7


def static_overlap(B, load):
    """F(d) = load in double precision (for the chain's static state)."""
    return float(ref.static_overlap(B, load)) if load > 0 else 0.0


class Chain:
    def __init__(self, N, B, delta, g):
        self.N, self.B = N, B
        self.wall = g > 0
        if self.wall:
            loads = [(j + 1) * g for j in range(N)]  # contact j below grain j; j = N-1: wall
            dl = np.array([static_overlap(B, L) for L in loads])
            self.delta_c, self.delta_w = dl[:-1], dl[-1]
            self.f0_w = float(force(np.array(self.delta_w), B))
        else:
            self.delta_c = np.full(N - 1, float(delta))
            self.delta_w = self.f0_w = 0.0
        self.f0_c = force(self.delta_c, B)
        self.v0_c = potential(self.delta_c, B)
        if self.wall:
            self.v0_w = float(potential(np.array(self.delta_w), B))
        self.nfev = 0

    def accel(self, u):
        G = force(self.delta_c + u[:-1] - u[1:], self.B) - self.f0_c
        a = np.zeros(self.N)
        a[:-1] -= G
        a[1:] += G
        if self.wall:
            a[-1] -= force(self.delta_w + u[-1], self.B) - self.f0_w
        return a

    def accel_one(self, u, k):
        """Acceleration of grain k alone (for the root finder)."""
        a = 0.0
        if k > 0:
            a += force(self.delta_c[k - 1] + u[k - 1] - u[k], self.B) - self.f0_c[k - 1]
        if k < self.N - 1:
            a -= force(self.delta_c[k] + u[k] - u[k + 1], self.B) - self.f0_c[k]
        elif self.wall:
            a -= force(self.delta_w + u[k], self.B) - self.f0_w
        return float(a)

    def rhs(self, t, y):
        self.nfev += 1
        return np.concatenate((y[self.N:], self.accel(y[:self.N])))

    def energy(self, y):
        u, v = y[:self.N], y[self.N:]
        d = self.delta_c + u[:-1] - u[1:]
        e = 0.5 * float(v @ v) + float(np.sum(potential(d, self.B) - self.v0_c
                                              - self.f0_c * (d - self.delta_c)))
        if self.wall:
            dw = self.delta_w + u[-1]
            e += float(potential(np.array(dw), self.B)) - self.v0_w - self.f0_w * (dw - self.delta_w)
        return e


def fit_window(N):
    skip, tail = min(20, N // 5), min(10, N // 10)
    return skip, N - tail


def slope(k, t):
    """Least-squares slope of grain index k vs arrival time t, and 1/slope of t vs k."""
    k, t = np.asarray(k, float), np.asarray(t, float)
    c_kt = np.polyfit(t, k, 1)[0]
    c_tk = 1.0 / np.polyfit(k, t, 1)[0]
    return float(c_kt), float(c_tk)


def simulate(chain, t_guess, last_grain, rtol=RTOL, atol=ATOL):
    N = chain.N
    y0 = np.zeros(2 * N)
    y0[N] = 1.0
    e0 = chain.energy(y0)
    solver = DOP853(chain.rhs, 0.0, y0, t_bound=4.0 * t_guess, rtol=rtol, atol=atol)
    a_prev = chain.accel(y0[:N])
    arrival = np.full(N, np.nan)
    vmax = np.zeros(N)
    arrival[0], vmax[0] = 0.0, 1.0  # the struck grain: its velocity is largest at t = 0
    t_stop = np.inf
    steps = 0
    while solver.status == "running" and solver.t < t_stop:
        solver.step()
        steps += 1
        a_now = solver.f[N:]
        v_now = solver.y[N:]
        cand = np.nonzero((a_prev > 0.0) & (a_now <= 0.0) & (v_now > 0.25 * v_now.max()))[0]
        if cand.size:
            dense = solver.dense_output()
            t0, t1 = solver.t_old, solver.t
            for k in cand:
                fa = lambda t: chain.accel_one(dense(t)[:N], k)
                lo, hi = fa(t0), fa(t1)
                if not (lo > 0.0 and hi <= 0.0):  # interpolant disagrees at the ends (round-off)
                    tk = t1 if hi <= 0.0 else t0
                else:
                    tk = brentq(fa, t0, t1, xtol=1e-14, rtol=1e-15, maxiter=200)
                vk = float(dense(tk)[N + k])
                if vk > vmax[k]:
                    vmax[k], arrival[k] = vk, tk
            if not np.isnan(arrival[last_grain]) and t_stop == np.inf:
                # a few grain-passage times more, so the maximum at last_grain is final
                t_stop = arrival[last_grain] + 3.0 * arrival[last_grain] / max(last_grain, 1)
        a_prev = a_now.copy()
    if solver.status == "failed":
        raise RuntimeError("DOP853 failed at t=%g" % solver.t)
    drift = (chain.energy(solver.y) - e0) / e0
    return arrival, vmax, dict(steps=steps, nfev=chain.nfev, t_end=float(solver.t),
                               energy_drift=float(drift))


def bca_times(B, delta, g, N):
    """Independent BCA (mpmath): arrival times at grains 0..N-1 and the residence times."""
    if g > 0:
        res = []
        for j in range(N):
            load = (j + 1) * g  # the contact below grain j
            dj = ref.static_overlap(B, load)
            res.append(float(ref.collision(B, dj, mp.mpf(load), check=False)[0]))
        res = np.array(res)
    else:
        t = float(ref.collision(B, delta, ref.force(mp.mpf(B), mp.mpf(delta)), check=False)[0])
        res = np.full(N, t)
    arrival = np.concatenate(([0.0], np.cumsum(res)[:-1]))
    return arrival, res


def run_case(name, N, B, delta, g, rtol=RTOL, coarse_rtol=COARSE_RTOL):
    kind = name.split("-")[0]
    required = name in [c[0] for c in CASES[:REQUIRED]]
    w0 = time.perf_counter()
    bca_arr, bca_res = bca_times(B, delta, g, N)
    bca_wall = time.perf_counter() - w0
    skip, stop = fit_window(N)
    chain = Chain(N, B, delta, g)
    w0 = time.perf_counter()
    arrival, vmax, info = simulate(chain, bca_arr[stop - 1] * 1.2 + 10.0, stop - 1, rtol=rtol)
    wall = time.perf_counter() - w0
    ks = np.arange(skip, stop)
    if np.isnan(arrival[ks]).any():
        raise RuntimeError("%s: no arrival at grains %s" % (name, ks[np.isnan(arrival[ks])]))
    if not np.all(np.diff(arrival[:stop]) > 0):
        raise RuntimeError("%s: arrival times not increasing" % name)
    c_sim, c_sim_tk = slope(ks, arrival[ks])
    c_bca, c_bca_tk = slope(ks, bca_arr[ks])
    resid = arrival[ks] - np.polyval(np.polyfit(ks, arrival[ks], 1), ks)
    coarse = None
    if coarse_rtol:
        arr2, _, info2 = simulate(Chain(N, B, delta, g), bca_arr[stop - 1] * 1.2 + 10.0,
                                  stop - 1, rtol=coarse_rtol)
        c2, _ = slope(ks, arr2[ks])
        coarse = dict(rtol=coarse_rtol, pulse_speed=c2, rel_diff=abs(c2 - c_sim) / c_sim,
                      max_arrival_diff=float(np.max(np.abs(arr2[ks] - arrival[ks]))),
                      energy_drift=info2["energy_drift"])
    out = dict(case=name, kind=kind, required=required, N=N, b=B, delta=delta, g=g,
               pulse_speed=c_sim, pulse_speed_t_vs_k=c_sim_tk,
               fit_window=[int(skip), int(stop)], bca_speed=c_bca, bca_speed_t_vs_k=c_bca_tk,
               rel_error=abs(c_bca - c_sim) / c_bca, claim=CLAIMS[kind],
               fit_rms_residual=float(np.sqrt(np.mean(resid ** 2))), tolerance_check=coarse,
               rtol=rtol, atol=ATOL, wall_s=wall, bca_wall_s=bca_wall, **info)
    if g > 0:
        local = []
        for j in range(0, stop - WINDOW + 1):
            kk = np.arange(j, j + WINDOW)
            cs, _ = slope(kk, arrival[kk])
            cb, _ = slope(kk, bca_arr[kk])
            local.append(dict(first=j, center=j + (WINDOW - 1) / 2, sim=cs, bca=cb,
                              rel_error=abs(cb - cs) / cb))
        out["local_window"] = WINDOW
        out["local_speeds"] = local
        inner = [r["rel_error"] for r in local if r["first"] >= skip]
        out["local_rel_error_max"] = max(inner)
        out["local_rel_error_median"] = float(np.median(inner))
    out["arrival_first_last"] = [float(arrival[skip]), float(arrival[stop - 1])]
    return out


def table(results):
    lines = ["", "BCA vs simulation (DOP853 rtol %.0e), relative error |c_bca - c_sim| / c_bca"
             % RTOL,
             "%-26s %5s %11s %11s %9s %8s  %s" % ("case", "N", "c_sim", "c_bca", "error",
                                                  "claim", "claim holds?")]
    for r in results:
        holds = "yes" if r["rel_error"] < r["claim"] else "NO"
        lines.append("%-26s %5d %11.7f %11.7f %8.3f%% %7.1f%%  %s%s"
                     % (r["case"], r["N"], r["pulse_speed"], r["bca_speed"],
                        100 * r["rel_error"], 100 * r["claim"], holds,
                        "" if r["required"] else "   (extra case: beyond the issue's list)"))
        if "local_speeds" in r:
            ls = [x for x in r["local_speeds"] if x["first"] >= r["fit_window"][0]]
            lines.append("%-26s local %d-grain windows from grain %d: error median %.3f%%, max %.3f%%"
                         " (window centre %.1f); all < 10%%: %s; mostly (median) < 5%%: %s"
                         % ("", r["local_window"], r["fit_window"][0],
                            100 * r["local_rel_error_median"], 100 * r["local_rel_error_max"],
                            max(ls, key=lambda x: x["rel_error"])["center"],
                            "yes" if r["local_rel_error_max"] < 0.10 else "NO",
                            "yes" if r["local_rel_error_median"] < 0.05 else "NO"))
    lines.append("thesis claims (PHYSICS.md section 2): < 2.5% sonic vacuum, < 8% precompressed,"
                 " < 10% (mostly < 5%) under gravity")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--case", action="append", help="run only these cases (repeatable)")
    ap.add_argument("--rtol", type=float, default=RTOL)
    ap.add_argument("--no-coarse", action="store_true",
                    help="skip the rerun at rtol %g (tolerance sensitivity)" % COARSE_RTOL)
    ap.add_argument("--no-write", action="store_true", help="do not write chain_crosscheck.json")
    ap.add_argument("--table", action="store_true",
                    help="print the table from the stored chain_crosscheck.json and exit")
    a = ap.parse_args()
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "chain_crosscheck.json")
    if a.table:
        print(table(json.load(open(path))["cases"]))
        return
    mp.mp.dps = 30
    cases = [c for c in CASES if not a.case or c[0] in a.case]
    if not cases:
        sys.exit("unknown case; known: " + ", ".join(c[0] for c in CASES))
    results = []
    w0 = time.perf_counter()
    for c in cases:
        r = run_case(*c, rtol=a.rtol, coarse_rtol=None if a.no_coarse else COARSE_RTOL)
        results.append(r)
        brief = {k: v for k, v in r.items() if k != "local_speeds"}
        print(json.dumps(brief), flush=True)
    summary = dict(summary=True, cases=len(results), total_wall_s=time.perf_counter() - w0,
                   max_rel_error_required={k: max([r["rel_error"] for r in results
                                                   if r["kind"] == k and r["required"]],
                                                  default=None) for k in CLAIMS},
                   claims_hold_required=all(r["rel_error"] < r["claim"] for r in results
                                            if r["required"]),
                   claims_fail=[r["case"] for r in results if r["rel_error"] >= r["claim"]],
                   max_energy_drift=max(abs(r["energy_drift"]) for r in results),
                   max_rtol_sensitivity=max((r["tolerance_check"]["rel_diff"] for r in results
                                             if r["tolerance_check"]), default=None))
    print(json.dumps(summary))
    print(table(results))
    if not a.no_write:
        doc = dict(script="scripts/chain_crosscheck.py", script_version=SCRIPT_VERSION,
                   python=platform.python_version(), numpy=np.__version__,
                   scipy=scipy.__version__, mpmath=mp.__version__,
                   created=time.strftime("%Y-%m-%dT%H:%M:%S%z"), rtol=a.rtol, atol=ATOL,
                   fit="slope of grain index vs arrival time over [skip, N - tail),"
                       " skip = min(20, N/5), tail = min(10, N/10)",
                   arrival="time of the maximum of grain k's velocity",
                   cases=results, summary=summary)
        with open(path, "w") as fh:
            json.dump(doc, fh, indent=1)
            fh.write("\n")
        print("wrote", os.path.relpath(path))


if __name__ == "__main__":
    main()
