#!/usr/bin/env python3
"""The dissipative BCA against the simulation (N = 100, sonic vacuum, RK4 dt 5e-4): relative
error of the peak velocity of grain 40 and of the arrival time at grain 80 (1-based) across
γ, B̃ and model, as a markdown table; cells under 5 % are marked."""
import sys, os, json
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from diss_common import grainline

rows = []
print("| B̃ | γ | model | v₄₀ sim | v₄₀ BCA | error | t₈₀ sim | t₈₀ BCA | error |")
print("|---|---|---|---|---|---|---|---|---|")
for b in (1e-5, 4.0):
    for gamma in (1e-4, 1e-3, 1e-2, 1e-1):
        for model in ("viscous", "kuwabara-kono"):
            d = grainline("run", "chain", "--headless", "--json", "--no-record",
                          "--set", "chain.grains=100", "--set", f"chain.b={b}", "--set", "run.t_end=300",
                          "--set", "integrator.method=rk4", "--set", "integrator.dt=5e-4",
                          "--set", f"effects.dissipation.model={model}",
                          "--set", f"effects.dissipation.gamma={gamma}")
            t = {r["grain"]: r for r in d["bca_dissipative"]["table"]}
            r40, r80 = t[40], t[80]
            mark = lambda e: "—" if e is None else (f"**{100*e:.2f} %**" if e < 0.05 else f"{100*e:.1f} %")
            f = lambda x: "—" if x is None else f"{x:.4g}"
            print(f"| {b:g} | {gamma:g} | {model} | {f(r40['sim_peak_velocity'])} | {f(r40['bca_peak_velocity'])} | {mark(r40['peak_rel_error'])} "
                  f"| {f(r80['sim_arrival'])} | {f(r80['bca_arrival'])} | {mark(r80['arrival_rel_error'])} |")
            rows.append(dict(b=b, gamma=gamma, model=model, g40=r40, g80=r80))
with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "diss_bca_table.json"), "w") as fh:
    json.dump(rows, fh, indent=1)
