#!/usr/bin/env python3
"""predict_table.py -- the pulse-speed prediction from the scene alone (`grainline bca`'s
`prediction`) and the BCA, both against the converged simulated pulse speed of an
independent scipy DOP853 chain (the kicked chain of PHYSICS.md section 2, integrated by
scripts/chain_crosscheck.py's Chain and simulate, rtol 1e-11; BCA by scripts/bca_reference.py,
mpmath). The speed is the same fit as grainline's `pulse_speed`: least-squares slope of grain
index vs the time of each grain's velocity maximum over grains [skip, N - tail),
skip = min(20, N/5), tail = min(10, N/10). Gravity: local speeds over 10-grain windows.

    python3 scripts/predict_table.py --simulate   # scipy runs -> scripts/predict_table.json (~15 min)
    python3 scripts/predict_table.py              # the table: grainline's prediction and the BCA
                                                  # against the stored simulation

tests/wave_prediction.rs compares grainline's prediction against the stored simulated speeds.
"""
import argparse, json, os, subprocess, sys, time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
OUT = os.path.join(HERE, "predict_table.json")

# name, N, B, delta, g
CASES = [("sonic-b%s" % b, 200, float(b), 0.0, 0.0) for b in ("1e-5", "0.1", "1", "4", "20")]
CASES += [("precomp-b%s-d%s" % (b, d), 200, float(b), float(d), 0.0)
          for b in ("1e-5", "4") for d in ("0.01", "0.05", "0.2", "0.5", "1", "3")]
CASES += [("gravity-b%s-g%s" % (b, g), 100, float(b), 0.0, float(g))
          for b in ("1e-5", "4") for g in ("1e-3", "1e-2")]
# where the pulse is still forming at grain 200 the fitted speed depends on the chain's
# length: the same scenes on N = 600 (fit over grains 20..590) check that the prediction
# follows it rather than one chain length
CASES += [("precomp-b%s-d%s-n600" % (b, d), 600, float(b), float(d), 0.0)
          for (b, d) in (("1e-5", "1"), ("1e-5", "3"), ("4", "3"))]
WINDOW = 10


def simulate_all():
    import numpy as np
    import chain_crosscheck as cc
    rows = []
    for name, N, B, delta, g in CASES:
        w0 = time.perf_counter()
        arr_b, _ = cc.bca_times(B, delta, g, N)
        skip, stop = cc.fit_window(N)
        arrival, vmax, info = cc.simulate(cc.Chain(N, B, delta, g), arr_b[stop - 1] * 1.2 + 10.0,
                                          stop - 1)
        ks = np.arange(skip, stop)
        c_sim, _ = cc.slope(ks, arrival[ks])
        c_bca, _ = cc.slope(ks, arr_b[ks])
        row = dict(case=name, N=N, b=B, delta=delta, g=g, fit_window=[int(skip), int(stop)],
                   pulse_speed=c_sim, bca_speed=c_bca, arrival=[None if np.isnan(x) else float(x) for x in arrival],
                   vmax=[float(x) for x in vmax], wall_s=time.perf_counter() - w0, **info)
        if g > 0:
            row["local"] = []
            for j in range(skip, stop - WINDOW + 1):
                kk = np.arange(j, j + WINDOW)
                row["local"].append(dict(first=j, sim=cc.slope(kk, arrival[kk])[0],
                                         bca=cc.slope(kk, arr_b[kk])[0]))
        rows.append(row)
        print("%-22s c_sim %.10f c_bca %.10f (%.1f s)" % (name, c_sim, c_bca, row["wall_s"]),
              flush=True)
    with open(OUT, "w") as f:
        json.dump(dict(script="scripts/predict_table.py", rtol=cc.RTOL, window=WINDOW,
                       cases=rows), f, indent=0, allow_nan=False)


def grainline():
    target = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
    return os.path.join(target, "release", "grainline")


def table():
    data = json.load(open(OUT))
    exe = grainline()
    print("%-22s %12s %12s %12s %10s %10s %9s" % ("case", "c_sim", "c_pred", "c_bca",
                                                 "err_pred", "err_bca", "cost_ms"))
    worst = 0.0
    for row in data["cases"]:
        args = [exe, "bca", "--b", repr(row["b"]), "--json", "--grains", str(row["N"])]
        if row["g"] > 0:
            args += ["--g", repr(row["g"])]
        elif row["delta"] > 0:
            args += ["--delta", repr(row["delta"])]
        out = json.loads(subprocess.run(args, check=True, capture_output=True, text=True).stdout)
        p = out["prediction"]
        if row["g"] > 0:
            loc = {w["first"]: w for w in p["local"]}
            errs_p, errs_b = [], []
            for w in row["local"]:
                q = loc[w["first"]]
                errs_p.append(abs(q["speed"] - w["sim"]) / w["sim"])
                errs_b.append(abs(w["bca"] - w["sim"]) / w["bca"])
            ep, eb = max(errs_p), max(errs_b)
            print("%-22s %12s %12s %12s %10.2e %10.2e %9.2f  (max over %d local windows)"
                  % (row["case"], "local", "local", "local", ep, eb, p["cost_ms"], len(errs_p)))
        else:
            cs, cp, cb = row["pulse_speed"], p["speed"], row["bca_speed"]
            ep, eb = abs(cp - cs) / cs, abs(cb - cs) / cb
            print("%-22s %12.8f %12.8f %12.8f %10.2e %10.2e %9.2f" % (row["case"], cs, cp, cb,
                                                                     ep, eb, p["cost_ms"]))
        worst = max(worst, ep)
    print("worst prediction error %.2e (target < 5e-3)" % worst)
    return worst


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--simulate", action="store_true")
    a = ap.parse_args()
    if a.simulate:
        simulate_all()
    else:
        sys.exit(0 if table() < 5e-3 else 1)
