#!/usr/bin/env bash
# Recording overhead, side by side: the same scene with the MCAP sink and without, median of
# REPS runs each, plus bytes per recorded step. Targets: chain N=1000 <= 10 %, gas N=1000
# (every event recorded) <= 50 %.
# Usage: scripts/bench-record.sh [REPS]   (needs `grainline run --record/--no-record`)
set -euo pipefail
cd "$(dirname "$0")/.."
REPS=${1:-5}
cargo build --release --quiet
BIN=target/release/grainline
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
bench() { # name scene sets...
  local name=$1 scene=$2; shift 2
  local sets=(); for s in "$@"; do sets+=(--set "$s"); done
  : > "$OUT/off"; : > "$OUT/on"
  for _ in $(seq "$REPS"); do
    /usr/bin/time -f %e -o "$OUT/t" "$BIN" run "$scene" "${sets[@]}" --headless --json --no-record > "$OUT/j"; cat "$OUT/t" >> "$OUT/off"
    /usr/bin/time -f %e -o "$OUT/t" "$BIN" run "$scene" "${sets[@]}" --headless --json --record "$OUT/r.mcap" > "$OUT/j"; cat "$OUT/t" >> "$OUT/on"
  done
  local off on steps bytes
  off=$(median < "$OUT/off"); on=$(median < "$OUT/on")
  steps=$("$BIN" inspect --json "$OUT/r.mcap" | python3 -c 'import json,sys; print(json.load(sys.stdin)["frames"]["count"])')
  bytes=$(stat -c %s "$OUT/r.mcap")
  python3 -c "print(f'$name: off {$off:.2f} s, on {$on:.2f} s, overhead {($on/$off-1)*100:.1f} %, {$bytes/$steps:.1f} bytes/step ({$steps} steps)')"
}
bench "chain N=1000" chain-sonic-b4 chain.grains=1000 run.t_end=100
bench "gas N=1000 every event" gas-m-3-6 run.t_end=2000
