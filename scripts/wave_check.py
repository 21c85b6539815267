#!/usr/bin/env python3
"""wave_check.py -- independent check of `grainline wave`: a long chain launched from the
computed solitary wave, integrated by scipy, must carry the pulse at the computed speed c(A)
and keep its shape.

Setup: a venv with numpy and scipy (the script makes one under $CARGO_TARGET_DIR or target/
when they are missing:  scripts/wave_check.py re-executes itself there).
Run:   python3 scripts/wave_check.py [--quick] [--out scripts/wave_check.json]

Model (PHYSICS.md section 2, written again; 0-based grains): u_k displacement, contact j
between grains j and j+1 has compression d_j = delta + u_j - u_{j+1}; F(d) = d^{3/2} + B d^6
(d > 0), 0 otherwise; u_k'' = G_{k-1} - G_k with G_j = F(d_j) - F(delta) (end forces F(delta)
cancel the static load; G_{-1} = G_{N-1} = 0).

Initial state from the wave's CSV profile (xi, strain r, grain velocity V on a grid of step
1/16): with the wave centred at k0, d_j(0) = r(j - k0) and v_k(0) = V(k - k0) (integer xi
are grid points). Integrated with scipy DOP853 (rtol 1e-12, atol 1e-15) for a travel of
`travel` grains (t_end = travel / c). The speed measured: the least-squares slope of grain
index against the time of each grain's velocity maximum (located by brentq on the
acceleration from the dense output), the same observable as grainline's pulse_speed. The
shape: max_j |d_j(t_end) - r(j - k0 - travel)| / A.
"""
import argparse, json, os, subprocess, sys, tempfile, time

try:
    import numpy as np
    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq
except ImportError:
    here = os.path.dirname(os.path.abspath(__file__))
    target = os.environ.get("CARGO_TARGET_DIR", os.path.join(here, "..", "target"))
    venv = os.path.join(target, "venv")
    py = os.path.join(venv, "bin", "python")
    if os.path.abspath(sys.executable) == os.path.abspath(py):
        sys.exit("wave_check.py needs numpy and scipy (pip install numpy scipy)")
    if not os.path.exists(py):
        subprocess.check_call([sys.executable, "-m", "venv", venv])
    subprocess.check_call([py, "-m", "pip", "install", "-q", "numpy", "scipy"])
    os.execv(py, [py] + sys.argv)

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def grainline():
    target = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
    exe = os.path.join(target, "release", "grainline")
    if not os.path.exists(exe):
        subprocess.check_call(["cargo", "build", "--release"], cwd=ROOT)
    return exe


def wave(exe, b, delta, amp):
    with tempfile.TemporaryDirectory() as d:
        csv = os.path.join(d, "w.csv")
        out = subprocess.run([exe, "wave", "--b", repr(b), "--delta", repr(delta),
                              "--amplitude", repr(amp), "--json", "--profile", csv],
                             check=True, capture_output=True, text=True).stdout
        prof = np.loadtxt(csv, delimiter=",", skiprows=1)
    return json.loads(out), prof


def check(exe, b, delta, amp, travel):
    w, prof = wave(exe, b, delta, amp)
    c = w["speed"]
    xi, r, vel = prof[:, 0], prof[:, 1], prof[:, 2]
    per = int(round(1.0 / (xi[1] - xi[0])))
    ints = np.where(np.abs(xi - np.round(xi)) < 1e-9)[0]
    xi_i, r_i, v_i = np.round(xi[ints]).astype(int), r[ints], vel[ints]
    half = int(max(-xi_i.min(), xi_i.max()))
    k0 = half + 2
    n = k0 + travel + half + 2
    F = lambda d: np.where(d > 0, np.maximum(d, 0) ** 1.5 + b * np.maximum(d, 0) ** 6, 0.0)
    F0 = delta ** 1.5 + b * delta ** 6
    d0 = np.full(n - 1, delta)
    v0 = np.zeros(n)
    d0[xi_i + k0] = r_i          # contact j = k0 + xi
    v0[xi_i + k0] = v_i          # grain k = k0 + xi
    u0 = np.concatenate([[0.0], -np.cumsum(d0 - delta)])

    def G(u):
        g = F(delta + u[:-1] - u[1:]) - F0
        return g

    def rhs(t, y):
        u, v = y[:n], y[n:]
        g = G(u)
        a = np.zeros(n)
        a[1:] += g
        a[:-1] -= g
        return np.concatenate([v, a])

    t_end = travel / c
    t0 = time.time()
    sol = solve_ivp(rhs, (0.0, t_end), np.concatenate([u0, v0]), method="DOP853",
                    rtol=1e-12, atol=1e-15, dense_output=True)
    wall = time.time() - t0
    # velocity maxima of grains k0+2 .. k0+travel-2: zero of the acceleration of grain k
    ts = np.linspace(0, t_end, max(2000, 40 * travel))
    Y = sol.sol(ts)
    points = []
    for k in range(k0 + 3, k0 + travel - 2):
        vk = Y[n + k]
        i = int(np.argmax(vk))
        if i == 0 or i == len(ts) - 1:
            continue

        def acc(t, k=k):
            u = sol.sol(t)[:n]
            g = G(u[k - 1:k + 2])
            return g[0] - g[1]
        tk = brentq(acc, ts[i - 1], ts[i + 1], xtol=1e-14, rtol=1e-15)
        points.append((tk, k))
    t, k = np.array(points).T
    slope = np.polyfit(t, k, 1)[0]
    d_end = delta + sol.y[:n, -1][:-1] - sol.y[:n, -1][1:]
    expect = np.full(n - 1, delta)
    expect[xi_i + k0 + travel] = r_i
    shape = float(np.max(np.abs(d_end - expect)) / amp)
    e = sol.y[n:, -1]
    return {"b": b, "delta": delta, "amplitude": amp, "wave_speed": c,
            "simulated_speed": float(slope), "rel_diff": float(abs(slope - c) / c),
            "shape_error": shape, "grains": n, "travel": travel, "fit_points": len(points),
            "wave_energy": w["energy"], "wave_refinement_spread": w["refinement_spread"],
            "scipy_wall_s": wall, "nfev": int(sol.nfev)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="three cases only")
    ap.add_argument("--out", default=os.path.join(HERE, "wave_check.json"))
    ap.add_argument("--travel", type=int, default=60)
    a = ap.parse_args()
    exe = grainline()
    cases = [(0.0, 0.0, 1.0)]
    cases += [(b, 0.0, A) for b in (1e-5, 4.0, 20.0) for A in (0.1, 0.3, 1.0)]
    cases += [(1e-5, d, q * d) for d in (0.05, 0.2, 1.0) for q in (0.1, 0.5, 1.0, 5.0)]
    cases += [(4.0, 0.2, 0.2), (4.0, 1.0, 1.0)]
    if a.quick:
        cases = [cases[0], cases[4], cases[12]]
    rows = []
    for b, d, A in cases:
        row = check(exe, b, d, A, a.travel)
        rows.append(row)
        print("B=%-6g delta=%-5g A=%-7g c_wave=%.12f c_sim=%.12f rel=%.1e shape=%.1e (%d grains, %.0f s)"
              % (b, d, A, row["wave_speed"], row["simulated_speed"], row["rel_diff"],
                 row["shape_error"], row["grains"], row["scipy_wall_s"]), flush=True)
    worst = max(r["rel_diff"] for r in rows)
    hertz = rows[0]["simulated_speed"] / rows[0]["amplitude"] ** 0.25
    out = {"script": "scripts/wave_check.py", "rtol": 1e-12, "atol": 1e-15,
           "cases": rows, "worst_rel_diff": worst,
           "hertz_prefactor_simulated": hertz,
           "hertz_prefactor_wave": rows[0]["wave_speed"]}
    print("worst relative difference %.2e; pure-Hertz prefactor c/A^(1/4): wave %.12f, simulated %.12f"
          % (worst, rows[0]["wave_speed"], hertz))
    if not a.quick:
        with open(a.out, "w") as f:
            json.dump(out, f, indent=1)
    sys.exit(0 if worst <= 1e-6 else 1)


if __name__ == "__main__":
    main()
