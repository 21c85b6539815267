#!/usr/bin/env python3
"""Interleaved timing of whole commands: the `grainline` command a user types next to the
benchmark harness and the C / Python peers, in one run, with ratios against a baseline.

Usage (from the bench-*.sh scripts):
  bench_commands.py REPS BASELINE_LABEL WORK_UNITS 'label|||cmd arg arg' ...

Each command runs REPS times, the commands taking turns (so a drift of the machine's speed
hits all of them alike); wall and CPU time (user + sys of the child) are measured here from
outside, so start-up, scene loading, progress lines and recording are all in. WORK_UNITS
(steps or collisions) turns times into a rate. Prints medians and each command's speed
relative to the baseline (> 1: faster than the baseline).
"""
import os, resource, shlex, statistics, subprocess, sys, time


def timed(argv):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def main():
    reps, base, units = int(sys.argv[1]), sys.argv[2], float(sys.argv[3])
    cases = []
    for spec in sys.argv[4:]:
        label, cmd = spec.split("|||", 1)
        cases.append((label, shlex.split(cmd)))
    walls = {l: [] for l, _ in cases}
    cpus = {l: [] for l, _ in cases}
    for _ in range(reps):
        for label, argv in cases:
            w, c = timed(argv)
            walls[label].append(w)
            cpus[label].append(c)
    mw = {l: statistics.median(v) for l, v in walls.items()}
    mc = {l: statistics.median(v) for l, v in cpus.items()}
    width = max(len(l) for l, _ in cases)
    print(f"  {'command':<{width}} {'wall s':>9} {'cpu s':>9} {'units/s':>10} "
          f"{'vs ' + base + ' (wall)':>16} {'(cpu)':>7}")
    for label, _ in cases:
        print(f"  {label:<{width}} {mw[label]:9.3f} {mc[label]:9.3f} {units / mw[label]:10.3e} "
              f"{mw[base] / mw[label]:16.3f} {mc[base] / mc[label]:7.3f}")
    print(f"  (medians of {reps}, interleaved; load {open('/proc/loadavg').read().split()[0]})")


if __name__ == "__main__":
    main()
