#!/usr/bin/env bash
# What streaming to Rerun costs. The same scene is run headless, recording MCAP, without a
# stream, with `--rerun save=FILE.rrd` and with `--rerun connect=` to a local
# `rerun --serve-grpc`, alternating, REPS times each; prints the median throughput and peak
# RSS of each mode and the throughput ratio to the no-stream run (target: cost ≤ 10% at the
# default rate of 30 updates/s).
#   usage: scripts/bench-rerun.sh chain|gas|long [extra --set args...]
#   `long`: a 10^7-step chain run (and a 10^6-step one) with and without `save=`, no MCAP:
#   peak RSS must not grow with the number of steps.
# GRAINLINE_BIN=path uses that binary (built with --features rerun) instead of building.
set -euo pipefail
cd "$(dirname "$0")/.."
KIND=${1:-chain}; shift || true
REPS=${REPS:-5}
RATE=${RATE:-30}
VENV=${RERUN_VENV:-target/rerun-venv}
BIN=${GRAINLINE_BIN:-target/release/grainline}
if [[ -z ${GRAINLINE_BIN:-} ]]; then nice -n 15 cargo build --release --features rerun; fi
echo "machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)" >&2
TMP=$(mktemp -d)
SERVER=
# The venv's `rerun` is a Python wrapper that starts the real server as its child: stop both.
cleanup() {
    if [[ -n $SERVER ]]; then kill $(pgrep -P "$SERVER") "$SERVER" 2>/dev/null || true; fi
    rm -rf "$TMP"
}
trap cleanup EXIT

# One run: prints "<throughput> <peak RSS in KB> <rrd bytes>".
run_one() {
    local key=$1 mode=$2; shift 2
    local extra=()
    case $mode in
        save) extra=(--rerun "save=$TMP/run.rrd" --rerun-rate "$RATE") ;;
        connect) extra=(--rerun connect=127.0.0.1:9877 --rerun-rate "$RATE") ;;
    esac
    /usr/bin/time -f '%M' -o "$TMP/rss" "$BIN" run "$@" "${extra[@]}" --headless --json \
        >"$TMP/out.json" 2>"$TMP/err" || { cat "$TMP/err" >&2; exit 1; }
    local bytes=0
    [[ -f $TMP/run.rrd ]] && bytes=$(stat -c %s "$TMP/run.rrd")
    python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" \
        "$TMP/out.json" "$key" | tr '\n' ' '
    echo "$(tail -1 "$TMP/rss") $bytes"
    rm -f "$TMP/run.rrd" "$TMP/run.mcap"
}

summarise() {  # key: reads "mode value rss bytes" lines from $TMP/results
    python3 - "$1" "$TMP/results" <<'PY'
import statistics, sys
key, path = sys.argv[1], sys.argv[2]
res = {}
for line in open(path):
    mode, v, rss, b = line.split()
    res.setdefault(mode, []).append((float(v), int(rss), int(b)))
bases = {m: statistics.median(v for v, _, _ in rows) for m, rows in res.items()}
print("%-12s %20s %7s %7s %10s %10s   (medians of %d runs each)"
      % ("mode", key, "ratio", "cost", "peak RSS", ".rrd", len(next(iter(res.values())))))
for m, rows in res.items():
    base = bases[m.rsplit("-", 1)[0] + "-none" if "-" in m else "none"]
    med = bases[m]
    rss = statistics.median(r for _, r, _ in rows) / 1024
    size = statistics.median(b for _, _, b in rows) / 1e6
    print("%-12s %20.4g %7.3f %6.1f%% %8.1fMB %8.2fMB"
          % (m, med, med / base, 100 * (1 - med / base), rss, size))
PY
}

if [[ $KIND == long ]]; then
    # dt = 1e-3: t_end = 1000 → 10^6 steps, 10000 → 10^7 steps.
    for steps in 1000000 10000000; do
        t_end=$((steps / 1000))
        for mode in none save; do
            r=$(run_one grain_steps_per_s "$mode" chain --set chain.grains=100 \
                --set run.t_end="$t_end" --no-record "$@")
            echo "$steps-$mode $r" >>"$TMP/results"
            echo "steps $steps $mode: $r" >&2
        done
    done
    summarise grain_steps_per_s
    exit 0
fi

if [[ $KIND == chain ]]; then
    SETS=(--set chain.grains=1000 --set run.t_end=1000 "$@"); KEY=grain_steps_per_s
else
    SETS=(--set gas.grains=1000 --set run.t_end=1e9 --set run.collisions=5000000 "$@")
    KEY=events_per_s
fi
MODES=(none save)
if [[ -x $VENV/bin/rerun ]]; then
    "$VENV/bin/rerun" analytics disable >/dev/null 2>&1 || true
    "$VENV/bin/rerun" --serve-grpc --bind 127.0.0.1 --port 9877 --server-memory-limit 512MB \
        >"$TMP/server.log" 2>&1 &
    SERVER=$!
    for _ in $(seq 100); do (echo >/dev/tcp/127.0.0.1/9877) 2>/dev/null && break; sleep 0.1; done
    MODES+=(connect)
else
    echo "bench-rerun: no $VENV/bin/rerun (scripts/check-rerun.sh installs it): skipping connect" >&2
fi
for i in $(seq "$REPS"); do
    for mode in "${MODES[@]}"; do
        r=$(run_one "$KEY" "$mode" "$KIND" "${SETS[@]}" --record "$TMP/run.mcap" --force)
        echo "$mode $r" >>"$TMP/results"
        echo "rep $i $mode: $r" >&2
    done
done
summarise "$KEY"
