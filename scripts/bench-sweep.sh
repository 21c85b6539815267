#!/usr/bin/env bash
# Sweep scaling: the same sweep with --jobs 1 and --jobs 2, alternating, REPEATS times each,
# fresh output folders every time; prints the median wall times, the throughput ratio
# (target ≥ 1.8 on 2 cores) and the load average before and after each case.
# Two sweeps: tasks of equal size (wall temperatures × seeds) and of unequal size (a length
# series, N = L from 100 to 1000: the largest task is 10× the smallest).
# Usage: scripts/bench-sweep.sh [REPEATS]   (run it when `uptime` shows a quiet machine)
set -euo pipefail
cd "$(dirname "$0")/.."
REPEATS=${1:-5}
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
nice -n 15 cargo build --release -q
BIN=$PWD/target/release/grainline

bench() { # name, sweep arguments…
  local name=$1
  shift
  echo "case $name: grainline sweep $*"
  echo "  load before: $(uptime | sed 's/.*load average: //')"
  : >"$OUT/$name.j1"
  : >"$OUT/$name.j2"
  for r in $(seq "$REPEATS"); do
    for j in 1 2; do
      local dir="$OUT/$name-j$j-r$r"
      local t0 t1
      t0=$(date +%s.%N)
      "$BIN" sweep "$@" --jobs "$j" --out "$dir" >/dev/null 2>&1
      t1=$(date +%s.%N)
      awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }' >>"$OUT/$name.j$j"
      rm -rf "$dir"
    done
  done
  echo "  load after:  $(uptime | sed 's/.*load average: //')"
  python3 - "$OUT/$name.j1" "$OUT/$name.j2" <<'PY'
import statistics, sys
j1 = [float(x) for x in open(sys.argv[1])]
j2 = [float(x) for x in open(sys.argv[2])]
m1, m2 = statistics.median(j1), statistics.median(j2)
print(f"  jobs 1: median {m1:.3f} s  (all: {', '.join(f'{x:.2f}' for x in j1)})")
print(f"  jobs 2: median {m2:.3f} s  (all: {', '.join(f'{x:.2f}' for x in j2)})")
print(f"  throughput ratio jobs 2 / jobs 1: {m1 / m2:.2f}  (target ≥ 1.8)")
PY
}

bench equal gas-m-3-6 --vary effects.walls.t_right=6:21:6 --seeds 4
bench unequal gas-m-length-100 --vary gas.grains+gas.length=100,200,400,600,800,1000 --seeds 2
