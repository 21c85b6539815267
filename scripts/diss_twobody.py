#!/usr/bin/env python3
"""Two-body damped collision (grain k at speed v hits k+1 at rest, no other grains):
transmitted speed φ(v), residence time τ(v) (touch to maximum compression) and contact time
(touch to the first zero of the force after it) from an independent scipy DOP853 run at
rtol 1e-13 with located events, against `grainline bca --dissipation ... --grains 2 --speed v`.
The unclipped force F + γ g w is integrated up to its zero (smooth up to the event)."""
import sys, os, json
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from diss_common import ensure_scipy, grainline
ensure_scipy()
import numpy as np
from scipy.integrate import solve_ivp


def collide(b, gamma, kk, v):
    def F(z):
        a = abs(z)
        return np.sign(z) * (a * np.sqrt(a) + b * a ** 6)

    def force(z, w):
        g = np.sqrt(abs(z)) if kk else 1.0
        return F(z) + gamma * g * w

    rhs = lambda t, y: [y[1], -2.0 * force(y[0], y[1])]
    tol = dict(method="DOP853", rtol=1e-13, atol=1e-16)
    top = lambda t, y: y[1]
    top.terminal, top.direction = True, -1
    s1 = solve_ivp(rhs, (0, 1e3), [0.0, v], events=top, **tol)
    tau, y1 = s1.t_events[0][0], s1.y_events[0][0]
    end = lambda t, y: force(y[0], y[1])
    end.terminal, end.direction = True, -1
    zero = lambda t, y: y[0]
    zero.terminal, zero.direction = True, -1
    s2 = solve_ivp(rhs, (tau, tau + 1e3), y1, events=[end, zero], **tol)
    hits = [(te[0], ye[0]) for te, ye in zip(s2.t_events, s2.y_events) if len(te)]
    t_end, y_end = min(hits, key=lambda h: h[0])
    return (v - y_end[1]) / 2.0, tau, t_end


def main():
    worst, rows = 0.0, []
    print(f"{'B':>6} {'gamma':>6} {'model':>14} {'v':>5} {'phi':>16} {'dphi':>9} {'tau':>14} {'dtau':>9} {'dcontact':>9}")
    for b in (1e-5, 4.0):
        for gamma in (1e-3, 1e-2, 1e-1):
            for model in ("viscous", "kuwabara-kono"):
                for v in (1.0, 0.1, 0.01):
                    phi, tau, tc = collide(b, gamma, model == "kuwabara-kono", v)
                    d = grainline("bca", "--b", str(b), "--dissipation", model, "--gamma", str(gamma),
                                  "--grains", "2", "--speed", str(v), "--json")
                    c = d["grains"][0]["collision"]
                    e = (abs(c["transmitted"] - phi), abs(c["residence"] - tau), abs(c["contact"] - tc))
                    worst = max(worst, e[0], e[1])
                    worst_c = max(globals().get("worst_c", 0.0), e[2])
                    globals()["worst_c"] = worst_c
                    rows.append(dict(b=b, gamma=gamma, model=model, v=v, phi=phi, tau=tau, contact=tc,
                                     d_phi=e[0], d_tau=e[1], d_contact=e[2]))
                    print(f"{b:>6g} {gamma:>6g} {model:>14} {v:>5g} {phi:>16.12f} {e[0]:>9.1e} {tau:>14.10f} {e[1]:>9.1e} {e[2]:>9.1e}")
    print(f"largest absolute difference of phi, tau: {worst:.2e} (target 1e-9); of the contact time: {globals().get('worst_c', 0.0):.2e}")
    with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "diss_twobody.json"), "w") as f:
        json.dump(dict(worst=worst, rows=rows), f, indent=1)
    sys.exit(0 if worst <= 1e-9 else 1)


main()
