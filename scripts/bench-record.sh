#!/usr/bin/env bash
# Recording overhead, side by side in one run: the same scene recorded and with --no-record,
# interleaved, median of REPS runs each (wall time, and CPU time = user + sys of all threads),
# bytes per recorded step, and how long `grainline verify` takes against the run it checks
# (against the run without recording and against the recorded run), with its peak RSS.
# Targets: chain N=1000 <= 10 %, gas N=1000 (every event recorded) <= 50 %; verify no slower
# than the simulation (verify wall / run wall <= 1).
# Usage: [GRAINLINE_BIN=PATH] scripts/bench-record.sh [REPS] [GAS_T_END]
#        (defaults 5 and 6000: ~5 million gas events)
set -euo pipefail
cd "$(dirname "$0")/.."
REPS=${1:-5}
# GRAINLINE_BIN=PATH times another build (an older one, to compare) instead of this tree's.
if [ -n "${GRAINLINE_BIN:-}" ]; then
  BIN=$GRAINLINE_BIN
else
  nice -n 15 cargo build --release --quiet
  BIN=target/release/grainline
fi
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
echo "load before: $(uptime)"
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
timed() { # file-prefix command...: appends wall and cpu seconds
  local p=$1; shift
  # Each run writes a fresh file, and the page cache is flushed between runs (outside the
  # timing): the kernel writes a recording back to disk ~30 s after the run, which would
  # otherwise land on whichever later run is being timed.
  sync
  /usr/bin/time -f "%e %U %S %M" -o "$OUT/t" "$@" > /dev/null 2> "$OUT/err" || { cat "$OUT/err" >&2; exit 1; }
  awk '{print $1}' "$OUT/t" >> "$p.wall"
  awk '{print $2 + $3}' "$OUT/t" >> "$p.cpu"
  awk '{print $4}' "$OUT/t" >> "$p.rss"
}
bench() { # name scene sets...
  local name=$1 scene=$2; shift 2
  local sets=(); for s in "$@"; do sets+=(--set "$s"); done
  rm -f "$OUT"/*.wall "$OUT"/*.cpu "$OUT"/*.rss
  for _ in $(seq "$REPS"); do
    timed "$OUT/off" "$BIN" run "$scene" "${sets[@]}" --headless --json --no-record
    rm -f "$OUT/r.mcap"
    timed "$OUT/on" "$BIN" run "$scene" "${sets[@]}" --headless --json --record "$OUT/r.mcap"
    timed "$OUT/verify" "$BIN" verify "$OUT/r.mcap"
    timed "$OUT/straight" "$BIN" verify --straight "$OUT/r.mcap"
  done
  local steps bytes
  steps=$("$BIN" inspect --json "$OUT/r.mcap" | python3 -c 'import json,sys; print(json.load(sys.stdin)["frames"]["count"])')
  bytes=$(stat -c %s "$OUT/r.mcap")
  python3 - "$name" "$steps" "$bytes" \
    "$(median < "$OUT/off.wall")" "$(median < "$OUT/on.wall")" \
    "$(median < "$OUT/off.cpu")" "$(median < "$OUT/on.cpu")" \
    "$(median < "$OUT/verify.wall")" "$(median < "$OUT/straight.wall")" \
    "$(median < "$OUT/verify.cpu")" "$(median < "$OUT/verify.rss")" <<'PY'
import sys
name, steps, size = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
off, on, off_cpu, on_cpu, ver, straight, ver_cpu, ver_rss = map(float, sys.argv[4:])
print(f"{name}: {steps} steps recorded, {size / steps:.1f} bytes/step")
print(f"  wall  off {off:.3f} s  on {on:.3f} s  overhead {(on / off - 1) * 100:+.1f} %")
print(f"  cpu   off {off_cpu:.3f} s  on {on_cpu:.3f} s  overhead {(on_cpu / off_cpu - 1) * 100:+.1f} %")
print(f"  verify {ver:.3f} s = {ver / off:.2f} x the run without recording "
      f"(--straight {straight:.3f} s = {straight / off:.2f} x)")
print(f"  verify {ver / on:.2f} x the recorded run; cpu {ver_cpu:.3f} s, peak rss {ver_rss / 1024:.0f} MB")
PY
}
bench "chain N=1000" chain-sonic-b4 chain.grains=1000 run.t_end=1000
bench "gas N=1000 every event" gas-m-3-6 run.t_end="${2:-6000}"
echo "load after: $(uptime)"
