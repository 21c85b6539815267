#!/usr/bin/env bash
# What streaming to Rerun costs: the same scene run headless without a stream, with
# `--rerun save=FILE.rrd`, and with `--rerun connect=` to a local `rerun --serve-grpc`, all
# recording MCAP, alternating, REPS times each; prints the median throughput of each and the
# relative cost (the target is ≤ 10% at the default rate).
#   usage: scripts/bench-rerun.sh [chain|gas] [extra --set args...]
set -euo pipefail
cd "$(dirname "$0")/.."
KIND=${1:-chain}; shift || true
REPS=${REPS:-3}
RATE=${RATE:-30}
VENV=${RERUN_VENV:-target/rerun-venv}
BIN=target/release/grainline
[[ -x $BIN ]] || nice -n 19 cargo build --release --features rerun
if [[ $KIND == chain ]]; then
    SETS=(--set chain.grains=1000 --set run.t_end=200 "$@"); KEY=grain_steps_per_s
else
    SETS=(--set gas.grains=1000 --set run.collisions=20000000 "$@"); KEY=events_per_s
fi
TMP=$(mktemp -d)
SERVER=
cleanup() { [[ -n $SERVER ]] && kill "$SERVER" 2>/dev/null; rm -rf "$TMP"; }
trap cleanup EXIT

MODES=(none save)
if [[ -x $VENV/bin/rerun ]]; then
    "$VENV/bin/rerun" analytics disable >/dev/null
    "$VENV/bin/rerun" --serve-grpc --bind 127.0.0.1 --port 9877 --server-memory-limit 512MB \
        >"$TMP/server.log" 2>&1 &
    SERVER=$!
    for _ in $(seq 50); do (echo >/dev/tcp/127.0.0.1/9877) 2>/dev/null && break; sleep 0.1; done
    MODES+=(connect)
else
    echo "bench-rerun: no $VENV/bin/rerun (scripts/check-rerun.sh installs it): skipping connect" >&2
fi

run_one() {
    local mode=$1 i=$2 extra=()
    case $mode in
        save) extra=(--rerun "save=$TMP/run-$i.rrd" --rerun-rate "$RATE") ;;
        connect) extra=(--rerun connect=127.0.0.1:9877 --rerun-rate "$RATE") ;;
    esac
    "$BIN" run "$KIND" --headless --json "${SETS[@]}" --record "$TMP/run-$i.mcap" "${extra[@]}" \
        2>/dev/null | python3 -c "import json,sys; print(json.load(sys.stdin)['$KEY'])"
    rm -f "$TMP/run-$i.mcap" "$TMP/run-$i.rrd"
}

declare -A RESULTS
for i in $(seq "$REPS"); do
    for mode in "${MODES[@]}"; do
        v=$(run_one "$mode" "$i")
        RESULTS[$mode]+="$v "
        echo "rep $i $mode: $KEY = $v" >&2
    done
done
python3 - "$KEY" "$RATE" "${MODES[@]}" <<PY
import statistics, sys
key, rate, modes = sys.argv[1], sys.argv[2], sys.argv[3:]
res = {m: [float(x) for x in r.split()] for m, r in zip(modes, """$(for m in "${MODES[@]}"; do echo "${RESULTS[$m]}"; done)""".strip().split("\n"))}
base = statistics.median(res["none"])
print(f"{'mode':<8} {key:>20} {'cost':>8}   (median of {len(res['none'])}, rate {rate}/s)")
for m in modes:
    med = statistics.median(res[m])
    print(f"{m:<8} {med:>20.4g} {100 * (1 - med / base):>7.1f}%")
PY
