#!/usr/bin/env bash
# Side-by-side event-driven gas throughput: C peer, Python peer, grainline, on the same problem
# (model M, γ = 1e-4, walls 3 | 6, T0 = 1, L = N), N = 1000 and N = 1e5, same collision counts.
# Medians of REPEATS runs (Python: PY_REPEATS). Usage: scripts/bench-gas.sh [COLLISIONS]
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
PEERS=${PEERS:-$ROOT/../shared/peers}
COLL=${1:-2000000}
REPEATS=${REPEATS:-5}
PY_REPEATS=${PY_REPEATS:-3}
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT

gcc -O3 -march=native -ffp-contract=off -o "$OUT/gas_event" "$PEERS/gas_event.c" -lm
cargo build --release --bench gas -q 2>/dev/null || cargo bench --bench gas --no-run -q
BENCH=$(ls -t ${CARGO_TARGET_DIR:-target}/release/deps/gas-* | grep -v '\.d$' | head -1)

# What users run, timed from outside next to the C peer and the harness (same problem, same
# collision count): `grainline run` headless with progress lines, every event recorded.
cargo build --release --quiet
GL=${CARGO_TARGET_DIR:-target}/release/grainline
if [ -z "${SKIP_COMMANDS:-}" ]; then
  for N in 1000 100000; do
    RUN="run gas-m-3-6 --headless --json --set gas.grains=$N --set gas.length=$N --set run.collisions=$COLL"
    echo "command path: N=$N, $COLL collisions (model M, γ = 1e-4, walls 3 | 6, T0 = 1)"
    python3 scripts/bench_commands.py "$REPEATS" "C peer" "$COLL" \
      "C peer|||$OUT/gas_event $N $COLL --seed 1" \
      "harness|||$BENCH $N $COLL 1" \
      "grainline run --no-record|||$GL $RUN --no-record" \
      "grainline run, every event recorded|||sh -c 'rm -f $OUT/g.mcap; exec $GL $RUN --record $OUT/g.mcap'"
  done
fi

for N in 1000 100000; do
  for r in $(seq "$REPEATS"); do "$OUT/gas_event" "$N" "$COLL" --seed "$r" >> "$OUT/c_$N.jsonl"; done
  "$BENCH" "$N" "$COLL" "$REPEATS" >> "$OUT/rs_$N.jsonl"
  for r in $(seq "$PY_REPEATS"); do python3 "$PEERS/gas_event.py" "$N" "$COLL" --seed "$r" >> "$OUT/py_$N.jsonl"; done
done

python3 - "$OUT" "$COLL" <<'PY'
import json, statistics, sys, os
out, coll = sys.argv[1], int(sys.argv[2])
def med(f):
    rows = [json.loads(l) for l in open(os.path.join(out, f))]
    return statistics.median(r["collisions_per_s"] for r in rows), len(rows)
print(f"collisions per run: {coll}")
print(f"{'N':>7} {'C coll/s':>11} {'Py coll/s':>11} {'grainline':>11} {'vs C':>6} {'vs Py':>7}")
for n in (1000, 100000):
    c, nc = med(f"c_{n}.jsonl"); p, npy = med(f"py_{n}.jsonl"); g, ng = med(f"rs_{n}.jsonl")
    print(f"{n:>7} {c:11.3e} {p:11.3e} {g:11.3e} {g/c:6.2f} {g/p:7.1f}   (medians of {nc}/{npy}/{ng})")
PY
